//! The sweep's left-to-right order of active pieces: a doubly linked list of *slots* for
//! O(1) neighbours, mirrored by a treap (Seidel & Aragon 1996) over the same slots for the
//! O(log n) search of where a new piece goes. Each slot also holds a value of the caller's.
//!
//! The list holds slot [`HEAD`] first, always: the pixel's left side, which is in the list
//! but not in the tree. The tree's in-order sequence is the list after `HEAD`. Two neighbours
//! exchange places by swapping what they hold, which leaves this structure as it is.
//!
//! The tree is built only when it is first searched (from the list, in one pass: the treap of
//! a sequence is fixed by the priorities), and kept from then on: a sweep whose new pieces
//! all go next to a known slot never pays for it. Its links live apart from the list's, so
//! that a list without a tree reads and writes 8 bytes of links a slot, not 24.
//!
//! Slots are handed out as pieces come in and taken back as they leave, so the list holds as
//! many slots as pieces are active at once, not as many as the sweep sees: a chain of 10⁵
//! pieces of which a few hundred cross any one height keeps a few hundred slots, in cache.
//!
//! Expected cost (over the priorities, fixed pseudo-random numbers of the slot index, so runs
//! are repeatable): O(log n) for [`OrderedList::locate`], O(1) rotations for
//! [`OrderedList::insert_after`] and [`OrderedList::remove`], for any order of operations;
//! O(n) once for building the tree.

use super::charges::{growth, held, reserve};
use std::ops::{Index, IndexMut};

/// No slot: past the right end of the list, or an empty link.
pub(super) const NIL: u32 = u32::MAX;
/// The first slot: the pixel's left side.
pub(super) const HEAD: u32 = 0;

/// A slot's place in the list, and its value.
#[derive(Clone, Copy, Debug)]
struct Node<T> {
    prev: u32,
    next: u32,
    value: T,
}

/// A slot's place in the tree.
#[derive(Clone, Copy, Debug)]
struct TreeNode {
    parent: u32,
    left: u32,
    right: u32,
    priority: u32,
}

impl TreeNode {
    /// Slot `s` in no tree.
    fn new(s: u32) -> Self {
        TreeNode {
            parent: NIL,
            left: NIL,
            right: NIL,
            priority: priority(s),
        }
    }
}

/// See the module documentation.
#[derive(Debug)]
pub(super) struct OrderedList<T> {
    nodes: Vec<Node<T>>,
    /// The tree's links of the slots (as many as `nodes` while the tree is kept).
    tree_nodes: Vec<TreeNode>,
    /// Slots taken out of the list, to be handed out again.
    free: Vec<u32>,
    /// Working memory of [`Self::build_tree`].
    spine: Vec<u32>,
    root: u32,
    /// Whether the tree mirrors the list (else it is built at the next search).
    tree: bool,
}

impl<T> Default for OrderedList<T> {
    fn default() -> Self {
        OrderedList {
            nodes: Vec::new(),
            tree_nodes: Vec::new(),
            free: Vec::new(),
            spine: Vec::new(),
            root: NIL,
            tree: false,
        }
    }
}

impl<T: Copy> OrderedList<T> {
    /// An empty list: only [`HEAD`], holding `head`.
    pub(super) fn reset(&mut self, head: T) {
        self.nodes.clear();
        self.tree_nodes.clear();
        self.free.clear();
        self.nodes.push(Node::new(head));
        self.root = NIL;
        self.tree = false;
    }

    /// The bytes the buffers must grow by to hold `slots` slots (see [`Self::reserve`]).
    pub(super) fn growth(&self, slots: usize) -> u64 {
        growth::<Node<T>>(self.nodes.capacity(), slots)
            + growth::<TreeNode>(self.tree_nodes.capacity(), slots)
            + growth::<u32>(self.free.capacity(), slots)
            + growth::<u32>(self.spine.capacity(), slots)
    }

    /// The bytes the buffers hold (see [`Self::growth`]).
    pub(super) fn held(&self) -> u64 {
        held(&self.nodes) + held(&self.tree_nodes) + held(&self.free) + held(&self.spine)
    }

    /// Room for `slots` slots, so that no operation allocates while at most that many are
    /// handed out.
    pub(super) fn reserve(&mut self, slots: usize) {
        reserve(&mut self.nodes, slots);
        reserve(&mut self.tree_nodes, slots);
        reserve(&mut self.free, slots);
        reserve(&mut self.spine, slots);
    }

    #[inline]
    pub(super) fn next(&self, s: u32) -> u32 {
        self.nodes[s as usize].next
    }

    #[inline]
    pub(super) fn prev(&self, s: u32) -> u32 {
        self.nodes[s as usize].prev
    }

    /// The last slot `s` (in list order) with `is_left(s)`, or [`HEAD`] if there is none:
    /// one descent of the tree, for an `is_left` that holds on a prefix of the list. Call
    /// [`Self::build_tree`] first.
    pub(super) fn locate(&self, mut is_left: impl FnMut(u32) -> bool) -> u32 {
        debug_assert!(self.tree);
        let (mut n, mut found) = (self.root, HEAD);
        while n != NIL {
            let node = &self.tree_nodes[n as usize];
            if is_left(n) {
                found = n;
                n = node.right;
            } else {
                n = node.left;
            }
        }
        found
    }

    /// Build the tree of the list as it is, if it is not there: along the list, each slot
    /// takes as left child the last of the slots it outranks on the right spine (Cartesian
    /// tree), so every slot is pushed and popped once.
    pub(super) fn build_tree(&mut self) {
        if self.tree {
            return;
        }
        self.tree = true;
        self.root = NIL;
        // Every slot handed out so far gets its tree node (those out of the list too, so
        // that slot `s` is at index `s`).
        let have = self.tree_nodes.len();
        self.tree_nodes
            .extend((have..self.nodes.len()).map(|s| TreeNode::new(s as u32)));
        let mut spine = std::mem::take(&mut self.spine);
        spine.clear();
        let mut s = self.next(HEAD);
        while s != NIL {
            let mut below = NIL;
            while let Some(&top) = spine.last() {
                if self.tree_nodes[top as usize].priority >= self.tree_nodes[s as usize].priority {
                    break;
                }
                below = spine.pop().unwrap_or(NIL);
            }
            let parent = spine.last().copied().unwrap_or(NIL);
            let node = &mut self.tree_nodes[s as usize];
            (node.left, node.right, node.parent) = (below, NIL, parent);
            if below != NIL {
                self.tree_nodes[below as usize].parent = s;
            }
            if parent == NIL {
                self.root = s;
            } else {
                self.tree_nodes[parent as usize].right = s;
            }
            spine.push(s);
            s = self.next(s);
        }
        self.spine = spine;
    }

    /// Put a new slot holding `value` right after `pred` (which may be [`HEAD`]), and return
    /// it: one taken out before, or else a fresh one.
    #[inline]
    pub(super) fn insert_after(&mut self, pred: u32, value: T) -> u32 {
        let succ = self.next(pred);
        let node = Node {
            prev: pred,
            next: succ,
            value,
        };
        let s = match self.free.pop() {
            Some(s) => {
                self.nodes[s as usize] = node;
                s
            }
            None => {
                self.nodes.push(node);
                (self.nodes.len() - 1) as u32
            }
        };
        self.nodes[pred as usize].next = s;
        if succ != NIL {
            self.nodes[succ as usize].prev = s;
        }
        if !self.tree {
            return s;
        }
        if s as usize == self.tree_nodes.len() {
            self.tree_nodes.push(TreeNode::new(s));
        }
        // In the tree, `s` becomes a leaf right after `pred`: the right child of `pred`, or
        // else the left child of `succ` (then the leftmost node of `pred`'s right subtree, or
        // the leftmost node of all when `pred` is the head).
        let t = &mut self.tree_nodes;
        (t[s as usize].left, t[s as usize].right) = (NIL, NIL);
        if succ == NIL && pred == HEAD {
            t[s as usize].parent = NIL;
            self.root = s;
            return s;
        }
        if pred != HEAD && t[pred as usize].right == NIL {
            t[pred as usize].right = s;
            t[s as usize].parent = pred;
        } else {
            t[succ as usize].left = s;
            t[s as usize].parent = succ;
        }
        // Restore the heap order of priorities.
        loop {
            let p = self.tree_nodes[s as usize].parent;
            if p == NIL
                || self.tree_nodes[p as usize].priority >= self.tree_nodes[s as usize].priority
            {
                break;
            }
            self.rotate_up(s);
        }
        s
    }

    /// Take slot `s` out of the list and the tree. It keeps its value until it is handed out
    /// again by a later [`Self::insert_after`].
    #[inline]
    pub(super) fn remove(&mut self, s: u32) {
        let Node { prev, next, .. } = self.nodes[s as usize];
        self.nodes[prev as usize].next = next;
        if next != NIL {
            self.nodes[next as usize].prev = prev;
        }
        (self.nodes[s as usize].prev, self.nodes[s as usize].next) = (NIL, NIL);
        self.free.push(s);
        if !self.tree {
            return;
        }
        // Rotate `s` down until it has at most one child, then splice it out.
        let t = |list: &Self, n: u32| list.tree_nodes[n as usize];
        loop {
            let TreeNode { left, right, .. } = t(self, s);
            if left == NIL || right == NIL {
                let child = if left == NIL { right } else { left };
                let parent = t(self, s).parent;
                if child != NIL {
                    self.tree_nodes[child as usize].parent = parent;
                }
                self.replace_child(parent, s, child);
                break;
            }
            let up = if t(self, left).priority > t(self, right).priority {
                left
            } else {
                right
            };
            self.rotate_up(up);
        }
        let node = &mut self.tree_nodes[s as usize];
        (node.parent, node.left, node.right) = (NIL, NIL, NIL);
    }

    /// Rotate `x` above its parent, keeping the in-order sequence.
    fn rotate_up(&mut self, x: u32) {
        let p = self.tree_nodes[x as usize].parent;
        let g = self.tree_nodes[p as usize].parent;
        if self.tree_nodes[p as usize].left == x {
            let b = self.tree_nodes[x as usize].right;
            self.tree_nodes[p as usize].left = b;
            if b != NIL {
                self.tree_nodes[b as usize].parent = p;
            }
            self.tree_nodes[x as usize].right = p;
        } else {
            let b = self.tree_nodes[x as usize].left;
            self.tree_nodes[p as usize].right = b;
            if b != NIL {
                self.tree_nodes[b as usize].parent = p;
            }
            self.tree_nodes[x as usize].left = p;
        }
        self.tree_nodes[p as usize].parent = x;
        self.tree_nodes[x as usize].parent = g;
        self.replace_child(g, p, x);
    }

    /// Make `new` the child of `parent` where `old` was (the root if `parent` is NIL).
    fn replace_child(&mut self, parent: u32, old: u32, new: u32) {
        if parent == NIL {
            self.root = new;
        } else if self.tree_nodes[parent as usize].left == old {
            self.tree_nodes[parent as usize].left = new;
        } else {
            self.tree_nodes[parent as usize].right = new;
        }
    }
}

impl<T> Node<T> {
    /// A slot in no list.
    fn new(value: T) -> Self {
        Node {
            prev: NIL,
            next: NIL,
            value,
        }
    }
}

/// The value slot `s` holds.
impl<T> Index<u32> for OrderedList<T> {
    type Output = T;

    #[inline]
    fn index(&self, s: u32) -> &T {
        &self.nodes[s as usize].value
    }
}

impl<T> IndexMut<u32> for OrderedList<T> {
    #[inline]
    fn index_mut(&mut self, s: u32) -> &mut T {
        &mut self.nodes[s as usize].value
    }
}

/// A fixed pseudo-random priority for slot `s` (a 32-bit integer hash).
fn priority(s: u32) -> u32 {
    let mut h = s.wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    h ^= h >> 16;
    h = h.wrapping_mul(0x7FEB_352D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846C_A68B);
    h ^ (h >> 16)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The list read through `next`, and the tree's in-order sequence, which must agree.
    fn check<T: Copy>(list: &OrderedList<T>) -> Vec<u32> {
        let mut seq = Vec::new();
        let mut s = list.next(HEAD);
        while s != NIL {
            assert_eq!(list.next(list.prev(s)), s);
            seq.push(s);
            s = list.next(s);
        }
        let mut inorder = Vec::new();
        let mut stack = Vec::new();
        let mut n = list.root;
        while n != NIL || !stack.is_empty() {
            while n != NIL {
                stack.push(n);
                n = list.tree_nodes[n as usize].left;
            }
            let top = stack.pop().unwrap();
            let node = list.tree_nodes[top as usize];
            for c in [node.left, node.right] {
                if c != NIL {
                    assert_eq!(list.tree_nodes[c as usize].parent, top);
                    assert!(list.tree_nodes[c as usize].priority <= node.priority);
                }
            }
            inorder.push(top);
            n = node.right;
        }
        assert_eq!(seq, inorder);
        seq
    }

    #[test]
    fn insert_locate_remove_against_a_vec() {
        // Slots hold keys; the list is kept sorted by key, like the sweep's pieces by x. The
        // tree is built after the first 500 insertions (before, places come from the model).
        // A third of the items leave again, so slots are handed out again.
        let n = 2000u32;
        let key = |i: u32| (i.wrapping_mul(7919) % 1009) as u64 * 4096 + i as u64;
        let mut list = OrderedList::default();
        list.reset(0);
        let mut model: Vec<u32> = Vec::new();
        let mut most = 0;
        for i in 1..=n {
            let at = model.partition_point(|&q| list[q] < key(i));
            let want = if at == 0 { HEAD } else { model[at - 1] };
            if i > 500 {
                list.build_tree();
                assert_eq!(list.locate(|q| list[q] < key(i)), want);
            }
            let s = list.insert_after(want, key(i));
            assert!(
                !model.contains(&s) && s != HEAD,
                "slot {s} handed out twice"
            );
            model.insert(at, s);
            most = most.max(model.len());
            if i % 3 == 0 {
                let gone = model.remove((i as usize * 31) % model.len());
                list.remove(gone);
            }
            if i == 500 || i == n {
                list.build_tree();
                assert_eq!(check(&list), model);
            }
        }
        // No more slots than items were in the list at once.
        assert_eq!(list.nodes.len(), most + 1);
        for gone in model.drain(..) {
            list.remove(gone);
        }
        assert_eq!(check(&list), Vec::<u32>::new());
        assert_eq!(list.next(HEAD), NIL);
    }
}
