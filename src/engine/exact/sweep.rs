//! The area where the fill rule holds inside one pixel, in one sweep down the pixel: Catmull's
//! measure (1978) of what the fill rule keeps, with the crossings of the pieces found on the
//! way as in Bentley & Ottmann (1979).
//!
//! # What is measured
//!
//! Pieces are segments in the pixel's local coordinates `[0, 1]²` (px), oriented top to bottom,
//! each with the winding step `dir` of crossing it left to right (+1 for a piece going down).
//! Horizontal pieces are left out: no horizontal line crosses them. At height `y` the winding
//! at `x` is
//!
//! ```text
//! w(x, y) = w_left(y) + Σ { dir(p) : piece p crosses height y left of x }
//! ```
//!
//! with `w_left` the winding along the pixel's left side: `k` at the top, stepping at the given
//! jumps. The result is the area (px²) of `{ (x, y) ∈ [0, 1]² : rule holds for w(x, y) }`.
//!
//! # The sweep
//!
//! A horizontal line moves down from `y = 0` to `y = 1`, holding the pieces it crosses in
//! left-to-right order (the active list, [`super::order`]). Each slot of the list holds a
//! piece and the winding of the *gap* to its right: the region between its piece (`x = 0`
//! for the head slot) and the next piece (`x = 1` after the last). The order changes only at
//! *events*: a piece starts or ends, two neighbours cross, the left side's winding jumps.
//!
//! The area is not summed gap by gap but piece by piece. With `I(g) ∈ {0, 1}` whether the
//! rule holds in gap `g`, the width where it holds at height `y` is `Σ_g I(g) (x_right(g) −
//! x_left(g))`; gathering the terms of each piece `p` (the right side of the gap left of it
//! and the left side of the gap right of it) gives
//!
//! ```text
//! Σ_p c(p) · x_p(y) + I(gap at the right side),   c(p) = I(left of p) − I(right of p),
//! ```
//!
//! `c(p) ∈ {−1, 0, 1}`. Between events `c(p)` is constant and `x_p` linear, so the term of
//! `p` from `since` down to `y` is, by the midpoint rule (exact for linear functions),
//!
//! ```text
//! c(p) · (y − since) · x_p(m),   m = (since + y) / 2,
//! ```
//!
//! and the right side's term is `(y − since)` where the rule holds along it: there the
//! winding is the left side's plus the steps of all active pieces, kept as one sum. A
//! slot's term is *closed* (added, and opened again from there) when an event touches the
//! slot or changes the windings on either side of its piece. All events at one height are
//! taken together; then windings are derived again left to right from each touched slot, by
//!
//! ```text
//! w(gap of s) = w(gap left of s) + dir(piece of s),
//! ```
//!
//! and the walk goes on past untouched gaps while it changes their winding (closing their
//! terms, and that of the first slot right of them, whose left winding changed): that is how
//! a horizontal piece at that height, which changes the winding of the gaps it spans, is
//! taken into account. So after every event height each gap holds the winding of its
//! inside and each slot its `c`, whether or not the pieces balance at every vertex; no slab
//! is ever walked across the whole pixel.
//!
//! Crossings (Bentley–Ottmann): two pieces that cross are neighbours in the list just above
//! the crossing, so it is enough to test each new pair of neighbours. If the right one is
//! left of the left one where the first of them ends, they cross at the zero of their x
//! difference (linear in `y`); that height is queued, and when the sweep gets there the two
//! swap places if they are still neighbours. A pair can swap only from the order it had when
//! it was queued to the other, so it swaps at most once and the sweep ends.
//!
//! # Cost
//!
//! With n pieces and k crossings between them (those with horizontal pieces included):
//!
//! - ordering the vertices of the chains by height (one event where a chain goes on down or
//!   up, so about n for n joined pieces): a bucket sort, O(n) for heights spread over the
//!   pixel, O(n log n) at worst ([`super::heights`]);
//! - placing a start: O(1) next to a hinted slot (where a piece ends, next to the start
//!   before it, or first), else one tree descent, O(log n) expected ([`super::order`]);
//! - each start, end and swap changes O(1) slots and O(1) expected tree rotations (none when
//!   a start takes the slot of a piece that ends there, the common chain vertex), and puts
//!   at most two pairs in the queue of crossings, O(log(n + k)) each;
//! - windings: each touched gap once, each gap a horizontal piece crosses once, and the
//!   touched runs of one height sorted by x.
//!
//! The common event of a chain, one piece ending where the next of the same direction
//! starts and nothing else at that height, changes no winding and no `c`: it closes the term
//! of the piece that ends, hands its slot to the next, and tests the two new pairs of
//! neighbours, and nothing more ([`Sweep::pass_vertex`]).
//!
//! In all O((n + k) log n) time and O(n + k) memory, against O(n (n + k)) for walking every
//! slab.
//!
//! # Error
//!
//! Topology comes from comparisons of positions computed from the pieces' own end points (the
//! same formula everywhere, exact at both ends, so pieces that meet at a vertex meet exactly),
//! never from an accumulated position. A crossing height off by rounding leaves two pieces in
//! the wrong order only while their x positions differ by rounding; a term is off by a few
//! ulp of 1 times its height. The area is exact up to about `(n + k) · 1e-16` px².

use super::charges::{growth, held, reserve, Charges};
use super::heights::Heights;
use super::order::{OrderedList, HEAD, NIL};
use crate::scene::FillRule;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::mem::take;
use std::ops::Range;

/// A piece oriented top to bottom (`y0 < y1`), in local pixel coordinates, with the winding
/// step `dir` of crossing it left to right (+1 for a piece going down, −1 going up).
#[derive(Clone, Copy, Debug)]
pub(super) struct Segment {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
    /// `(x1 − x0) / (y1 − y0)`, found once: the sweep asks for `x` a dozen times a piece, and
    /// a division takes several times as long as a multiplication.
    slope: f64,
    pub dir: i32,
}

impl Segment {
    /// The piece from `(x0, y0)` down to `(x1, y1)` (`y0 < y1`) with winding step `dir`.
    #[inline]
    pub(super) fn new(x0: f64, y0: f64, x1: f64, y1: f64, dir: i32) -> Self {
        let slope = (x1 - x0) / (y1 - y0);
        Segment {
            x0,
            y0,
            x1,
            y1,
            slope,
            dir,
        }
    }

    /// A horizontal piece, kept in its place along its chain but never in the sweep: no
    /// horizontal line crosses it.
    #[inline]
    fn horizontal(p: [f64; 4]) -> Self {
        Segment {
            x0: p[0],
            y0: p[1],
            x1: p[2],
            y1: p[3],
            slope: 0.0,
            dir: 0,
        }
    }

    /// The non-horizontal piece `[x0, y0, x1, y1]` oriented top to bottom: `dir` is +1 when
    /// it went down.
    #[inline]
    pub(super) fn downward(p: [f64; 4]) -> Self {
        if p[1] < p[3] {
            Segment::new(p[0], p[1], p[2], p[3], 1)
        } else {
            Segment::new(p[2], p[3], p[0], p[1], -1)
        }
    }

    /// `x` at height `y` in `[y0, y1]`: `x0 + (y − y0) · slope`, so `x0` exactly at the top,
    /// and `x1` exactly at the bottom. One formula of the piece's own numbers everywhere, so
    /// every comparison of the sweep sees the same position for it at a height.
    #[inline]
    pub(super) fn x_at(&self, y: f64) -> f64 {
        if y >= self.y1 {
            self.x1
        } else {
            self.x0 + (y - self.y0) * self.slope
        }
    }
}

/// Whether the active piece `old` is left of `new`, which starts at height `y`, just below
/// `y`: by x at `y`, and where they start together, by x where the first of them ends.
#[inline]
fn left_of(old: &Segment, new: &Segment, y: f64) -> bool {
    let (xo, xn) = (old.x_at(y), new.x0);
    if xo != xn {
        return xo < xn;
    }
    let e = old.y1.min(new.y1);
    old.x_at(e) <= new.x_at(e)
}

/// A queued crossing: pieces `a` (left) and `b` (right) swap at height `y`. The queue is a
/// max-heap, so the order is reversed: lowest `y` first, then by `a` and `b`. The height is
/// kept as the integer whose order is [`f64::total_cmp`]'s (its bits, with the magnitude
/// bits flipped for negative numbers), and the pair as one integer, so a comparison in the
/// heap is two integer comparisons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Crossing {
    key: i64,
    /// `a` in the high half, `b` in the low.
    pair: u64,
}

impl Crossing {
    fn new(y: f64, a: u32, b: u32) -> Self {
        Crossing {
            key: total_order_key(y.to_bits() as i64),
            pair: (a as u64) << 32 | b as u64,
        }
    }

    /// The pieces that cross, left one first above the crossing.
    #[inline]
    fn pieces(&self) -> (u32, u32) {
        ((self.pair >> 32) as u32, self.pair as u32)
    }

    /// The height of the crossing.
    #[inline]
    fn y(&self) -> f64 {
        f64::from_bits(total_order_key(self.key) as u64)
    }
}

/// The map of f64 bits to integers ordered as [`f64::total_cmp`] orders the numbers, its
/// own inverse: negative numbers (sign bit set) have their other bits flipped.
#[inline]
fn total_order_key(bits: i64) -> i64 {
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

impl Ord for Crossing {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        (other.key, other.pair).cmp(&(self.key, self.pair))
    }
}

impl PartialOrd for Crossing {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// A vertex of a chain, as an event of the sweep: the one or two non-horizontal pieces that
/// meet there (the one before first along the chain, NIL where there is none). Each piece
/// starts there if the vertex is its top (`y0` is the vertex's height, bit for bit), else it
/// ends there: where the chain goes on down or up, one ends and the other starts; at a turn
/// both start or both end.
pub(super) type Vertex = [u32; 2];

/// Append the pieces of one chain `raw` (each `[x0, y0, x1, y1]` in travel order) to
/// `pieces`, oriented top to bottom, and their vertices to `events` as `(height, vertex)` in
/// the order of the chain. Two pieces meet at a vertex where the end of one is the start of
/// the next, bit for bit; horizontal pieces are in `pieces` (so that indices follow the
/// chain) but in no vertex. At most `2 · raw.len()` vertices, and `raw.len() + 1` for a
/// chain of joined pieces. (Out of line, as is [`Sweep::sweep`]: inlined into
/// [`Sweep::area`] they execute more instructions, by callgrind.)
#[inline(never)]
fn chain_ends(raw: &[[f64; 4]], pieces: &mut Vec<Segment>, events: &mut Vec<(f64, Vertex)>) {
    let first = pieces.len() as u32;
    pieces.extend(raw.iter().map(|&p| {
        if p[1] == p[3] {
            Segment::horizontal(p)
        } else {
            Segment::downward(p)
        }
    }));
    // The far end of the piece before, `(height, piece)`, while the next may share it.
    let mut open: Option<(f64, u32)> = None;
    let mut far_end = [f64::NAN; 2];
    let alone = |(y, p): (f64, u32)| (y, [p, NIL]);
    for (id, p) in (first..).zip(raw) {
        if p[1] == p[3] {
            events.extend(open.take().map(alone));
            continue;
        }
        match open.take() {
            Some((y, before)) if far_end == [p[0], p[1]] => events.push((y, [before, id])),
            before => {
                events.extend(before.map(alone));
                events.push((p[1], [id, NIL]));
            }
        }
        open = Some((p[3], id));
        far_end = [p[2], p[3]];
    }
    events.extend(open.map(alone));
}

/// What a slot of the active list holds: its piece and the gap to its right.
#[derive(Clone, Copy, Debug)]
struct Gap {
    /// Height since which the piece's term is open.
    since: f64,
    /// The piece (index into the pieces), NIL for the head and for a slot that has left.
    piece: u32,
    /// Winding inside the gap.
    winding: i32,
    /// The piece's factor `c` since `since`: whether the rule holds left of it, less whether
    /// it holds right of it (−1, 0 or 1; 0 for the head).
    /// Event height (counter) at which the gap was last touched, and had its winding derived.
    touched: u32,
    derived: u32,
    factor: i32,
}

/// What the resolve's buffers are called in a refusal.
pub(super) const RESOLVE: &str = "the exact resolve's buffers";

/// Scratch buffers for [`Sweep::area`].
#[derive(Debug, Default)]
pub(super) struct Sweep {
    /// The budget the buffers are charged to.
    pub charges: Charges,
    /// The active list; each slot holds a [`Gap`]. Slot [`HEAD`] is the pixel's left side; a
    /// piece takes a slot when it starts (or the slot of a piece that ends where it starts).
    list: OrderedList<Gap>,
    /// Per piece: its slot while it is active, NIL before and after.
    slot: Vec<u32>,
    /// The pieces in the order of their chains (horizontal ones too, which never take part).
    pieces: Vec<Segment>,
    /// The vertices of the pieces by height, see [`Vertex`].
    events: Vec<(f64, Vertex)>,
    heights: Heights<Vertex>,
    /// The slots of the pieces ending at the current height, with those pieces.
    leaving: Vec<(u32, u32)>,
    crossings: BinaryHeap<Crossing>,
    /// Slots touched at the current event height, and (x, slot) to sort them.
    touched: Vec<u32>,
    by_x: Vec<(f64, u32)>,
    /// The current event height's counter.
    event: u32,
    /// The sum of the winding steps of the active pieces: the winding along the pixel's right
    /// side is the left side's plus this.
    steps: i32,
    /// Whether the rule holds along the right side, and since which height.
    right: (bool, f64),
    area: f64,
}

impl Sweep {
    /// The area (px²) where `rule` holds (see the module documentation), for the pieces
    /// `raw[r]` of each range `r` of `chains` (`[x0, y0, x1, y1]` in local coordinates, as
    /// the walk stores them, in either direction; horizontal ones are left out), the winding
    /// `k` at the top of the left side and its `jumps` `(height, step)` sorted by height.
    pub(super) fn area(
        &mut self,
        raw: &[[f64; 4]],
        chains: impl Iterator<Item = Range<usize>> + Clone,
        jumps: &[(f64, i32)],
        k: i32,
        rule: FillRule,
    ) -> f64 {
        if !self.make_room(chains.clone().map(|r| r.len()).sum()) {
            return 0.0;
        }
        // The pieces as they come (along their chains, so that the sweep visits its memory
        // mostly in order), and their ends sorted by height, ties kept in that order.
        let (mut pieces, mut events) = (take(&mut self.pieces), take(&mut self.events));
        pieces.clear();
        events.clear();
        for r in chains {
            chain_ends(&raw[r], &mut pieces, &mut events);
        }
        self.heights.sort(&mut events);
        let area = self.sweep(&pieces, &events, jumps, k, rule);
        (self.pieces, self.events) = (pieces, events);
        area
    }

    /// The bytes the buffers hold (what their growth was charged).
    pub(super) fn held(&self) -> u64 {
        held(&self.slot)
            + held(&self.pieces)
            + held(&self.events)
            + held(&self.leaving)
            + held(&self.touched)
            + held(&self.by_x)
            + crate::budget::bytes_of::<Crossing>(self.crossings.capacity())
            + self.heights.held()
            + self.list.held()
    }

    /// Room in every buffer for a pixel of `n` pieces (at most `2n` vertices), charged first (the
    /// crossings excepted: they grow as they are found). False when the budget refuses.
    fn make_room(&mut self, n: usize) -> bool {
        let bytes = growth::<(f64, Vertex)>(self.events.capacity(), 2 * n)
            + growth::<Segment>(self.pieces.capacity(), n)
            + growth::<u32>(self.slot.capacity(), n)
            + growth::<(u32, u32)>(self.leaving.capacity(), n)
            + growth::<u32>(self.touched.capacity(), n + 1)
            + growth::<(f64, u32)>(self.by_x.capacity(), n + 1)
            + self.heights.growth(2 * n)
            + self.list.growth(n + 1);
        if !self.charges.charge(RESOLVE, bytes) {
            return false;
        }
        reserve(&mut self.events, 2 * n);
        reserve(&mut self.pieces, n);
        reserve(&mut self.slot, n);
        reserve(&mut self.leaving, n);
        reserve(&mut self.touched, n + 1);
        reserve(&mut self.by_x, n + 1);
        self.heights.reserve(2 * n);
        self.list.reserve(n + 1);
        true
    }

    /// [`Self::area`] for `pieces` with their ends `events` sorted by height.
    #[inline(never)]
    fn sweep(
        &mut self,
        pieces: &[Segment],
        events: &[(f64, Vertex)],
        jumps: &[(f64, i32)],
        k: i32,
        rule: FillRule,
    ) -> f64 {
        let n = pieces.len();
        self.list.reset(Gap {
            since: 0.0,
            piece: NIL,
            winding: k,
            touched: 0,
            derived: 0,
            factor: 0,
        });
        self.slot.clear();
        self.slot.resize(n, NIL);
        self.crossings.clear();
        self.event = 0;
        self.steps = 0;
        self.right = (rule.inside(k), 0.0);
        self.area = 0.0;

        let (mut next, mut next_jump) = (0, 0);
        loop {
            // The next event height (every height is in [0, 1]).
            let mut y = f64::INFINITY;
            if let Some(e) = events.get(next) {
                y = e.0;
            }
            if let Some(j) = jumps.get(next_jump) {
                y = y.min(j.0);
            }
            if let Some(c) = self.crossings.peek() {
                y = y.min(c.y());
            }
            if y == f64::INFINITY {
                break;
            }
            if let Some(&(at, [a, b])) = events.get(next) {
                let lone = |next: Option<f64>| next != Some(y);
                if at == y
                    && b != NIL
                    && lone(events.get(next + 1).map(|e| e.0))
                    && lone(jumps.get(next_jump).map(|j| j.0))
                    && lone(self.crossings.peek().map(|c| c.y()))
                    && self.pass_vertex([a, b], y, pieces)
                {
                    next += 1;
                    continue;
                }
            }
            self.event += 1;
            self.touched.clear();

            // Neighbours that cross here swap places (if they still are neighbours).
            while let Some(c) = self.crossings.peek().copied().filter(|c| c.y() == y) {
                self.crossings.pop();
                let (a, b) = c.pieces();
                let (sa, sb) = (self.slot[a as usize], self.slot[b as usize]);
                if sa == NIL || sb == NIL || self.list.next(sa) != sb {
                    continue;
                }
                self.touch(sa, y, pieces);
                self.touch(sb, y, pieces);
                self.list[sa].piece = b;
                self.list[sb].piece = a;
                self.slot[a as usize] = sb;
                self.slot[b as usize] = sa;
            }
            // The winding along the left side steps.
            while let Some(&(_, step)) = jumps.get(next_jump).filter(|j| j.0 == y) {
                self.touch(HEAD, y, pieces);
                self.list[HEAD].winding += step;
                next_jump += 1;
            }
            // Pieces that end here leave (their slots once the starts are placed).
            let here = &events[next..];
            let here = &here[..here.iter().take_while(|e| e.0 == y).count()];
            next += here.len();
            self.leaving.clear();
            for &(_, [a, b]) in here {
                for p in [a, b] {
                    if p != NIL && pieces[p as usize].y0 != y {
                        self.leave(p, y, pieces);
                    }
                }
            }
            // Pieces that start here come in after the last piece left of them (one that
            // leaves here is at its end point).
            let mut last = NIL;
            for &(_, [a, b]) in here {
                for p in [a, b] {
                    if p != NIL && pieces[p as usize].y0 == y {
                        last = self.enter(p, last, y, pieces);
                    }
                }
            }
            // The slots of the pieces that ended and were not taken go.
            for &(s, p) in &self.leaving {
                if self.list[s].piece == p {
                    self.list.remove(s);
                    self.list[s].piece = NIL;
                }
            }

            self.settle(y, pieces, rule);
            self.close_right(y, rule);
        }
        // No piece is left: the right side's term runs to the bottom.
        self.close_right(1.0, rule);
        self.area
    }

    /// Piece `p` ends at height `y`: its term ends, and so does that of the piece right of it
    /// (its left neighbour changes); the slot goes once the starts of this height are placed
    /// (unless one of them takes it).
    fn leave(&mut self, p: u32, y: f64, pieces: &[Segment]) {
        let s = self.slot[p as usize];
        self.touch(s, y, pieces);
        self.touch(self.list.next(s), y, pieces);
        self.slot[p as usize] = NIL;
        self.steps -= pieces[p as usize].dir;
        self.leaving.push((s, p));
    }

    /// Piece `p` starts at height `y`, after the piece placed before it at this height in
    /// slot `last` (NIL if none): it comes in after the last piece left of it (one that
    /// leaves here is at its end point), and the term of the piece after it ends (its left
    /// neighbour changes). Returns its slot.
    fn enter(&mut self, p: u32, last: u32, y: f64, pieces: &[Segment]) -> u32 {
        // Where to look first: a piece mostly starts where another ends (the one before it
        // in its chain); or next to the one that started before it (where two start
        // together, or left to right); or first.
        let last_left = if last == NIL {
            NIL
        } else {
            self.list.prev(last)
        };
        let ending = self.leaving.last().map_or(NIL, |l| l.0);
        let pred = self.place(p, [ending, last, last_left, HEAD], y, pieces);
        self.steps += pieces[p as usize].dir;
        let leaves = pred != HEAD && self.slot[self.list[pred].piece as usize] != pred;
        let s = if leaves {
            // Right after a piece that ends here: instead of coming in after it and seeing
            // it go, take its slot (touched when that piece left).
            pred
        } else {
            let gap = Gap {
                since: y,
                piece: p,
                winding: 0,
                touched: 0,
                derived: 0,
                factor: 0,
            };
            let s = self.list.insert_after(pred, gap);
            self.touch(s, y, pieces);
            self.touch(self.list.next(s), y, pieces);
            s
        };
        self.list[s].piece = p;
        self.slot[p as usize] = s;
        s
    }

    /// The common event along a chain: at height `y` only the vertex `pair` of two pieces,
    /// of which one, `old`, ends and the other, `new`, starts (so with the same winding
    /// step). If `new` goes where `old` was (the place [`Self::place`] finds first), `new`
    /// takes the slot of `old`, and every winding and factor stays: only the term of `old`
    /// ends, and the two new pairs of neighbours are tested for crossings. What the general
    /// event does in that case, without its bookkeeping. Returns false, changing nothing,
    /// when the event is not of that kind.
    fn pass_vertex(&mut self, pair: Vertex, y: f64, pieces: &[Segment]) -> bool {
        let [a, b] = pair;
        let (old, new) = match (pieces[a as usize].y0 == y, pieces[b as usize].y0 == y) {
            (false, true) => (a, b),
            (true, false) => (b, a),
            _ => return false,
        };
        let (p_new, p_old) = (&pieces[new as usize], &pieces[old as usize]);
        let s = self.slot[old as usize];
        let next = self.list.next(s);
        // `old` is left of `new` just below `y` (`left_of` holds: both are at the vertex at
        // `y`, and `old` ends there), so `new` goes in its place unless the next piece is
        // left of it too (it passes through the vertex, on the side `new` leaves to).
        debug_assert!(p_new.dir == p_old.dir && left_of(p_old, p_new, y));
        let goes_here = next == NIL || !left_of(&pieces[self.list[next].piece as usize], p_new, y);
        if !goes_here {
            return false;
        }
        self.close(s, y, pieces);
        self.list[s].piece = new;
        self.slot[old as usize] = NIL;
        self.slot[new as usize] = s;
        let prev = self.list.prev(s);
        if prev != HEAD {
            self.queue_crossing(self.list[prev].piece, new, y, pieces);
        }
        if next != NIL {
            self.queue_crossing(new, self.list[next].piece, y, pieces);
        }
        true
    }

    /// The slot after which piece `p`, starting at height `y`, goes: the last active piece
    /// left of it (the head if none). The `hints` (slots, or NIL) are tried before searching.
    fn place(&mut self, p: u32, hints: [u32; 4], y: f64, pieces: &[Segment]) -> u32 {
        let new = &pieces[p as usize];
        let is_left = |s: u32| left_of(&pieces[self.list[s].piece as usize], new, y);
        for h in hints {
            let active = h == HEAD || (h != NIL && self.list[h].piece != NIL);
            if active && (h == HEAD || is_left(h)) {
                let next = self.list.next(h);
                if next == NIL || !is_left(next) {
                    return h;
                }
            }
        }
        self.list.build_tree();
        let is_left = |s: u32| left_of(&pieces[self.list[s].piece as usize], new, y);
        self.list.locate(is_left)
    }

    /// Touch slot `s` (nothing for NIL) at height `y`: end its piece's term, and remember the
    /// slot for [`Self::settle`] and for the crossing test of new neighbours.
    #[inline]
    fn touch(&mut self, s: u32, y: f64, pieces: &[Segment]) {
        if s == NIL {
            return;
        }
        self.close(s, y, pieces);
        let gap = &mut self.list[s];
        if gap.touched != self.event {
            gap.touched = self.event;
            self.touched.push(s);
        }
    }

    /// End the term of the piece of slot `s` at height `y` and open it again there: add
    /// `c · ∫ x dy` over the height since it opened (the midpoint rule, exact for the linear
    /// `x`).
    #[inline]
    fn close(&mut self, s: u32, y: f64, pieces: &[Segment]) {
        let gap = &mut self.list[s];
        let (since, factor) = (gap.since, gap.factor);
        gap.since = y;
        let h = y - since;
        if factor != 0 && h > 0.0 {
            let x = pieces[gap.piece as usize].x_at(since + 0.5 * h);
            self.area += factor as f64 * (h * x);
        }
    }

    /// End the right side's term at `y` (an event height, or the bottom), adding its height
    /// if the rule held there, and open it again with the winding there now.
    fn close_right(&mut self, y: f64, rule: FillRule) {
        let (inside, since) = self.right;
        if inside {
            self.area += y - since;
        }
        self.right = (rule.inside(self.list[HEAD].winding + self.steps), y);
    }

    /// After the events at height `y`: queue the crossings of new neighbours (every new pair
    /// of neighbours has a touched slot in it), then give every touched gap its winding below
    /// `y`, left to right: `w(gap of s) = w(gap left of s) + dir(s)`, walking on past
    /// untouched gaps while their winding changes, and give every slot whose neighbouring
    /// windings changed its factor again (ending its term first).
    fn settle(&mut self, y: f64, pieces: &[Segment], rule: FillRule) {
        let event = self.event;
        // Touched slots that are neighbours form runs, each derived in one walk from the gap
        // left of it. Runs are walked left to right, so that each starts from a settled gap.
        self.by_x.clear();
        for i in 0..self.touched.len() {
            let s = self.touched[i];
            let piece = self.list[s].piece;
            if s == HEAD {
                self.by_x.push((-1.0, s));
                continue;
            }
            if piece == NIL {
                continue; // gone
            }
            let (prev, next) = (self.list.prev(s), self.list.next(s));
            if self.list[prev].touched != event {
                self.by_x.push((pieces[piece as usize].x_at(y), s));
                if prev != HEAD {
                    self.queue_crossing(self.list[prev].piece, piece, y, pieces);
                }
            }
            if next != NIL {
                self.queue_crossing(piece, self.list[next].piece, y, pieces);
            }
        }
        self.by_x.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        for i in 0..self.by_x.len() {
            let mut s = self.by_x[i].1;
            // Whether the winding left of `s` changed (the head's, touched only by jumps,
            // stepped before the walk).
            let mut left_changed = false;
            while s != NIL {
                let gap = self.list[s];
                let (w, inside_left) = match gap.piece {
                    NIL => (gap.winding, false),
                    p => {
                        let left = self.list[self.list.prev(s)].winding;
                        (left + pieces[p as usize].dir, rule.inside(left))
                    }
                };
                let pending = gap.touched == event && gap.derived != event;
                let changed = gap.winding != w || s == HEAD;
                if !pending && !changed && !left_changed {
                    break;
                }
                // Its factor may change here: its term ends here.
                self.close(s, y, pieces);
                let factor = match gap.piece {
                    NIL => 0,
                    _ => inside_left as i32 - rule.inside(w) as i32,
                };
                let gap = &mut self.list[s];
                (gap.winding, gap.factor, gap.derived) = (w, factor, event);
                if !pending && !changed {
                    // Only the winding on its left changed: nothing right of it does.
                    break;
                }
                left_changed = changed;
                s = self.list.next(s);
            }
        }
    }

    /// Queue the crossing of neighbours `a` (left) and `b` (right) at height `y`, if they cross
    /// before the first of them ends: if `b` is left of `a` there. Where the first ends its
    /// `x` is its own `x1` (what [`Segment::x_at`] gives there), so the test takes one `x_at`.
    #[inline]
    fn queue_crossing(&mut self, a: u32, b: u32, y: f64, pieces: &[Segment]) {
        let (pa, pb) = (&pieces[a as usize], &pieces[b as usize]);
        let (end, xa, xb) = if pa.y1 <= pb.y1 {
            (pa.y1, pa.x1, pb.x_at(pa.y1))
        } else {
            (pb.y1, pa.x_at(pb.y1), pb.x1)
        };
        if end > y && xb < xa {
            self.push_crossing(a, b, y, end, xb - xa, pieces);
        }
    }

    /// Queue the crossing of `a` and `b`, whose `x` difference `d = x_b − x_a` is `d_end < 0`
    /// at `end`, at the zero of `d` (linear in y) below `y`.
    #[inline(never)]
    fn push_crossing(&mut self, a: u32, b: u32, y: f64, end: f64, d_end: f64, pieces: &[Segment]) {
        let (pa, pb) = (&pieces[a as usize], &pieces[b as usize]);
        // From `d_top` where both are active to `d_end`.
        let top = pa.y0.max(pb.y0);
        let d_top = pb.x_at(top) - pa.x_at(top);
        let at = if d_top > 0.0 {
            top + (end - top) * (d_top / (d_top - d_end))
        } else {
            top
        };
        let (len, cap) = (self.crossings.len(), self.crossings.capacity());
        if len == cap {
            // Crossings are found as the sweep goes: each growth charged first. Once refused,
            // no more are queued (the area is wrong, and the render fails).
            if !self.charges.charge(
                "the exact resolve's crossings",
                growth::<Crossing>(cap, len + 1),
            ) {
                return;
            }
            self.crossings
                .reserve_exact(super::charges::target(cap, len + 1) - len);
        }
        self.crossings.push(Crossing::new(at.clamp(y, end), a, b));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The area of the module documentation by brute force: slabs at every end point, jump
    /// and crossing, and in each the active pieces sorted at mid-height, walked left to right
    /// from the winding along the left side. O(n) slabs of O(n log n) each.
    fn slabs(pieces: &[Segment], jumps: &[(f64, i32)], k: i32, rule: FillRule) -> f64 {
        let mut ys = vec![0.0, 1.0];
        ys.extend(jumps.iter().map(|j| j.0));
        for (i, a) in pieces.iter().enumerate() {
            ys.extend([a.y0, a.y1]);
            for b in &pieces[i + 1..] {
                let (lo, hi) = (a.y0.max(b.y0), a.y1.min(b.y1));
                if hi <= lo {
                    continue;
                }
                let (f_lo, f_hi) = (a.x_at(lo) - b.x_at(lo), a.x_at(hi) - b.x_at(hi));
                if f_lo * f_hi < 0.0 {
                    ys.push(lo + (hi - lo) * f_lo / (f_lo - f_hi));
                }
            }
        }
        ys.sort_by(f64::total_cmp);
        ys.dedup();
        let mut area = 0.0;
        for slab in ys.windows(2) {
            let (h, mid) = (slab[1] - slab[0], 0.5 * (slab[0] + slab[1]));
            let mut winding = k + jumps.iter().filter(|j| j.0 < mid).map(|j| j.1).sum::<i32>();
            let mut xs: Vec<(f64, i32)> = pieces
                .iter()
                .filter(|p| p.y0 < mid && mid < p.y1)
                .map(|p| (p.x_at(mid), p.dir))
                .collect();
            xs.sort_by(|a, b| a.0.total_cmp(&b.0));
            xs.push((1.0, 0));
            let mut x_prev = 0.0;
            for (x, dir) in xs {
                if rule.inside(winding) {
                    area += h * (x - x_prev);
                }
                winding += dir;
                x_prev = x;
            }
        }
        area
    }

    struct Rng(u64);

    impl Rng {
        fn f64(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }

        /// In [0, 1], on the 1/4 grid a third of the time (shared end points, collinear and
        /// vertical pieces, pieces on the pixel's sides).
        fn coordinate(&mut self, snap: bool) -> f64 {
            let v = self.f64();
            if snap {
                (v * 4.0).round() / 4.0
            } else {
                v
            }
        }
    }

    fn segment(p: [f64; 2], q: [f64; 2]) -> [f64; 4] {
        [p[0], p[1], q[0], q[1]]
    }

    /// The sweep's area for `pieces` as one chain, and the brute-force slabs' for the same.
    fn both(
        sweep: &mut Sweep,
        pieces: &[[f64; 4]],
        jumps: &[(f64, i32)],
        k: i32,
        rule: FillRule,
    ) -> (f64, f64) {
        let got = sweep.area(pieces, std::iter::once(0..pieces.len()), jumps, k, rule);
        let oriented: Vec<Segment> = pieces
            .iter()
            .filter(|p| p[1] != p[3])
            .map(|&p| Segment::downward(p))
            .collect();
        (got, slabs(&oriented, jumps, k, rule))
    }

    /// Random pieces (loose ones and chains, balanced or not), jumps and `k`: the sweep gives
    /// the brute-force area up to f64 rounding, whatever the pieces.
    #[test]
    fn sweep_matches_brute_force_slabs() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let mut sweep = Sweep::default();
        let mut worst: f64 = 0.0;
        for case in 0..3000 {
            let snap = case % 3 == 0;
            let n = if case % 300 == 1 {
                400
            } else {
                1 + (rng.f64() * 40.0) as usize
            };
            let mut points = vec![[rng.coordinate(snap), rng.coordinate(snap)]];
            let mut pieces = Vec::new();
            for _ in 0..n {
                let q = [rng.coordinate(snap), rng.coordinate(snap)];
                // Half the time a chain (pieces joined end to start), closed at the end.
                let p = if case % 2 == 0 {
                    *points.last().unwrap()
                } else {
                    [rng.coordinate(snap), rng.coordinate(snap)]
                };
                pieces.push(segment(p, q));
                points.push(q);
            }
            if case % 2 == 0 {
                pieces.push(segment(*points.last().unwrap(), points[0]));
            }
            let mut jumps: Vec<(f64, i32)> = (0..(rng.f64() * 4.0) as usize)
                .map(|_| (rng.coordinate(snap), if rng.f64() < 0.5 { 1 } else { -1 }))
                .collect();
            jumps.sort_by(|a, b| a.0.total_cmp(&b.0));
            let k = (rng.f64() * 5.0) as i32 - 2;
            for rule in [FillRule::NonZero, FillRule::EvenOdd] {
                let (got, want) = both(&mut sweep, &pieces, &jumps, k, rule);
                let d = (got - want).abs();
                assert!(
                    d <= 1e-13 * (1.0 + n as f64 / 40.0),
                    "case {case} {rule:?}: sweep {got}, slabs {want}\n{pieces:?}\n{jumps:?} k {k}"
                );
                worst = worst.max(d);
            }
        }
        println!("sweep vs brute-force slabs: largest difference {worst:.3e}");
    }

    /// Many pieces through one point, and many copies of one piece.
    #[test]
    fn pieces_through_one_point_and_copies() {
        let mut sweep = Sweep::default();
        for m in [2, 3, 10, 101] {
            let c = [0.4, 0.6];
            let mut pieces = Vec::new();
            for i in 0..m {
                let t = std::f64::consts::PI * (i as f64 + 0.5) / m as f64;
                let (dx, dy) = (0.35 * t.cos(), 0.35 * t.sin());
                pieces.push(segment([c[0] - dx, c[1] - dy], [c[0] + dx, c[1] + dy]));
                // A copy in the same direction, and one the other way.
                pieces.push(segment([c[0] - dx, c[1] - dy], [c[0] + dx, c[1] + dy]));
                pieces.push(segment([c[0] + dx, c[1] + dy], [c[0] - dx, c[1] - dy]));
            }
            for rule in [FillRule::NonZero, FillRule::EvenOdd] {
                for k in -1..=1 {
                    let (got, want) = both(&mut sweep, &pieces, &[], k, rule);
                    assert!(
                        (got - want).abs() <= 1e-13,
                        "m {m} {rule:?} k {k}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
