//! The exact box-filtered colour of one pixel where two or more items are partial
//! (DESIGN.md 3.7; Catmull 1978, the visible areas of a pixel).
//!
//! Input, in the pixel's local coordinates `[0, 1]²`: the pieces of every partial item (its
//! segments clipped to the pixel, each oriented top to bottom with its winding `±1`), the
//! item's mean winding `c` along the pixel's left side (the sum of the covers of its pieces
//! to the left in the row) and the places where its winding along the left side changes
//! (the *jumps*, at end points of its pieces on `x = 0`); and the pixel's display list
//! ([`Op`]), in which a partial item covers or not according to its winding.
//!
//! The pixel is cut into slabs in y at every end point of a piece and every crossing of two
//! pieces (found going down, among neighbours only: [`Resolver::sweep`]). Inside a slab `[y₀, y₁]` of height `h` the pieces are straight and do not cross,
//! so sorted by x at the slab's middle they bound trapezoids, the one between `x_a` and
//! `x_b` (at the middle) of area `h · (x_b − x_a)` exactly. Along the left side item `k`
//! has the winding `W_k + J_k(slab)`, `J_k` the sum of its jumps at or above the slab's top;
//! `c_k = Σ h · (W_k + J_k)` over the slabs gives the integer `W_k` (rounded: the sum is
//! exact up to f64 rounding). Walking a slab left to right, passing a piece adds its winding
//! to its item; the set of covering items (per item: its fill rule on its winding) is
//! constant in each trapezoid. The areas are summed per covering set; each set's colour is
//! the display list composited once; the pixel is `Σ area × colour` (in f64). Exact for
//! solid paints, up to rounding: the areas to a few ulps, the colours as the compositor's
//! f32 arithmetic.
//!
//! Work: counted as `n²` for the crossings and `S · n` for the slabs (`S ≤ 2n + k + 2`
//! slabs for `n` pieces and `k` crossings). A pixel whose work would pass
//! [`MAX_PIXEL_WORK`] is refused with an error naming it, so a dense pixel costs a bounded
//! time; so is a render whose pixels' work together would pass [`MAX_RENDER_WORK`]
//! ([`RenderWork`]), so a scene of many dense pixels does too.

use super::{greater, lesser};
use crate::composite::{blend, mask_value, over};
use crate::geometry::FillRule;
use crate::scene::{BlendMode, MaskKind};
use crate::{Error, Result};
use glam::DVec2;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// The most work (pair tests, then active pieces summed over the slabs) one pixel may take.
pub(crate) const MAX_PIXEL_WORK: u64 = 1 << 27;

/// The most work (counted as for [`MAX_PIXEL_WORK`]) all pixels of one render may take
/// together: 2³² steps (4.3·10⁹), about ten seconds of one core (a row of 128 pixels of
/// 6,000 pieces each takes 4.6·10⁹). The real scenes at 2048 px take far less: the tiger
/// 8.0·10⁶ steps (over 500× below), the paper 2.7·10⁵, the icons 2.6·10⁴.
pub(crate) const MAX_RENDER_WORK: u64 = 1 << 32;

/// The work of one render's resolves so far, shared by its workers.
#[derive(Debug)]
pub(crate) struct RenderWork {
    steps: AtomicU64,
    limit: u64,
}

impl Default for RenderWork {
    /// No work done yet, at most [`MAX_RENDER_WORK`] steps.
    fn default() -> Self {
        RenderWork {
            steps: AtomicU64::new(0),
            limit: MAX_RENDER_WORK,
        }
    }
}

impl RenderWork {
    /// No work done yet, at most `limit` steps.
    pub fn new(limit: u64) -> Arc<RenderWork> {
        Arc::new(RenderWork {
            steps: AtomicU64::new(0),
            limit,
        })
    }

    /// Count `work` more steps, or refuse, naming the limit, once the render's total would
    /// pass it.
    fn charge(&self, work: u64) -> Result<()> {
        let total = self
            .steps
            .fetch_add(work, Ordering::Relaxed)
            .saturating_add(work);
        if total <= self.limit {
            return Ok(());
        }
        Err(Error::Budget(format!(
            "exact-scene: the scene's dense pixels need over the work limit of {} steps per \
             render (render it with abuffer or ssaa)",
            self.limit
        )))
    }
}

/// A piece of a partial item inside the pixel, in local coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Piece {
    /// Top end (smaller y).
    pub top: DVec2,
    /// Bottom end.
    pub bottom: DVec2,
    /// `+1` when the segment goes down, `−1` up, `0` when horizontal (it then only bounds
    /// slabs).
    pub wind: i32,
    /// Index of its item among the pixel's partial items.
    pub item: u32,
}

/// A partial item of the pixel.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Partial {
    pub rule: FillRule,
    /// Mean winding along the pixel's left side.
    pub carry: f64,
}

/// What covers a drawn item has in the pixel.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Cover {
    /// The same alpha everywhere in the pixel (0 or 1 but for rounding).
    Constant(f32),
    /// Partial item `k`: covers where its fill rule holds.
    Partial(u32),
}

/// The pixel's display list.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Op {
    Push,
    Pop(f32, BlendMode),
    /// Multiply the layer below by the top layer's mask values, dropping the top layer.
    PopMask(MaskKind),
    /// Composite `paint` (premultiplied) through the cover.
    Draw([f32; 4], Cover),
}

/// A non-horizontal piece as the sweep takes it: `x(y) = x0 + (y − y0) · slope` for `y` in
/// `y0..y1`, clamped to the piece's x range `lo..hi` (within the pixel).
#[derive(Clone, Copy, Debug)]
struct Edge {
    y0: f64,
    y1: f64,
    x0: f64,
    slope: f64,
    lo: f64,
    hi: f64,
    item: u32,
    wind: i32,
}

impl Edge {
    #[inline]
    fn x_at(&self, y: f64) -> f64 {
        lesser(
            greater(self.x0 + (y - self.y0) * self.slope, self.lo),
            self.hi,
        )
    }
}

/// Where edges `a` and `b` cross, if they do: `x_a − x_b` is linear in y over the heights
/// both span, so a strict change of sign between its ends is one crossing (the same y
/// whichever of the two is `a`: the differences only change sign).
#[inline]
fn crossing(a: &Edge, b: &Edge) -> Option<f64> {
    let (lo, hi) = (greater(a.y0, b.y0), lesser(a.y1, b.y1));
    if lo >= hi || a.hi < b.lo || b.hi < a.lo {
        return None;
    }
    let f0 = a.x_at(lo) - b.x_at(lo);
    let f1 = a.x_at(hi) - b.x_at(hi);
    let crosses = (f0 < 0.0 && f1 > 0.0) || (f0 > 0.0 && f1 < 0.0);
    crosses.then(|| lo + (hi - lo) * (f0 / (f0 - f1)))
}

/// Scratch of the resolve, reused from pixel to pixel.
#[derive(Debug, Default)]
pub(crate) struct Resolver {
    /// The render's total work, charged with each pixel's.
    work: Arc<RenderWork>,
    /// Jumps `(y, item, Δ)` sorted by y.
    jumps: Vec<(f64, u32, i32)>,
    level: Vec<i32>,
    winding: Vec<i32>,
    shift: Vec<f64>,
    /// The non-horizontal pieces by their top.
    edges: Vec<Edge>,
    /// The edges spanning the current slab, by x at its middle (`x`, edge).
    active: Vec<(f64, u32)>,
    /// The covering set along the pixel's left side in the current slab, and across it.
    left: Vec<u64>,
    set: Vec<u64>,
    /// The current run of slabs of one structure: the `(item, winding)` of its edges left
    /// to right and its gaps' areas (the windings and covering set along its left side are
    /// `level` and `left`: a run ends before a jump changes them).
    run: Vec<(u32, i32)>,
    gaps: Vec<f64>,
    areas: SetAreas,
    stack: Vec<[f32; 4]>,
}

/// Sort `v` by `less`: by insertion for the few values of one pixel (in place, no call
/// into the general sort; about one step per value when nearly sorted), else by the
/// general sort.
#[inline]
fn sort_small<T: Copy>(v: &mut [T], less: impl Fn(&T, &T) -> bool) {
    if v.len() > 32 {
        v.sort_unstable_by(|a, b| match (less(a, b), less(b, a)) {
            (true, _) => std::cmp::Ordering::Less,
            (_, true) => std::cmp::Ordering::Greater,
            _ => std::cmp::Ordering::Equal,
        });
        return;
    }
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && less(&x, &v[j - 1]) {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

impl Resolver {
    /// Empty scratch, each pixel's work charged to `work`.
    pub fn new(work: Arc<RenderWork>) -> Resolver {
        Resolver {
            work,
            ..Resolver::default()
        }
    }

    /// The pixel's colour: `Σ area × colour` (premultiplied, in the blending space).
    /// `jumps` are `(y, item, Δ)`: item's winding along `x = 0` changes by `Δ` going down
    /// past `y`. `at` names the pixel in an error.
    pub fn resolve(
        &mut self,
        pieces: &[Piece],
        items: &[Partial],
        jumps: &[(f64, u32, i32)],
        ops: &[Op],
        at: (u32, u32),
    ) -> Result<[f32; 4]> {
        self.covering_sets(pieces, items, jumps, at)?;
        Ok(self.colour(ops))
    }

    /// The area of the pixel where `inside` holds of the covering set (a bit set of the
    /// items, item `k` at bit `k % 64` of word `k / 64`): the sum of the trapezoids' areas
    /// over the sets it accepts, exact up to f64 rounding. Arguments as for
    /// [`Resolver::resolve`].
    pub fn area_where(
        &mut self,
        pieces: &[Piece],
        items: &[Partial],
        jumps: &[(f64, u32, i32)],
        inside: impl Fn(&[u64]) -> bool,
        at: (u32, u32),
    ) -> Result<f64> {
        self.covering_sets(pieces, items, jumps, at)?;
        let sets = &self.areas;
        Ok((0..sets.areas.len())
            .filter(|&i| inside(sets.key(i)))
            .map(|i| sets.areas[i])
            .sum())
    }

    /// Cut the pixel and sum the trapezoids' areas per covering set, refusing a pixel over
    /// the work limit.
    fn covering_sets(
        &mut self,
        pieces: &[Piece],
        items: &[Partial],
        jumps: &[(f64, u32, i32)],
        at: (u32, u32),
    ) -> Result<()> {
        let n = pieces.len() as u64;
        check_work(n * n, pieces.len(), items.len(), at)?;
        self.work.charge(n * n)?;
        self.edges(pieces);
        self.left_windings(items, jumps);
        let slabs = self.sweep(items, (pieces.len(), at))?;
        self.work.charge(slabs * n)
    }

    /// The non-horizontal pieces as edges by their top, which the sweep takes in turn.
    fn edges(&mut self, pieces: &[Piece]) {
        self.edges.clear();
        self.edges
            .extend(pieces.iter().filter(|p| p.wind != 0).map(|p| Edge {
                y0: p.top.y,
                y1: p.bottom.y,
                x0: p.top.x,
                slope: (p.bottom.x - p.top.x) / (p.bottom.y - p.top.y),
                lo: p.top.x.min(p.bottom.x).max(0.0),
                hi: p.top.x.max(p.bottom.x).min(1.0),
                item: p.item,
                wind: p.wind,
            }));
        sort_small(&mut self.edges, |a, b| a.y0 < b.y0);
    }

    /// `W_k` of every item: `level[k]` is then the winding along the left side at the top
    /// slab, updated by the jumps as the sweep goes down. Item `k`'s mean winding along
    /// the side is `c_k = Σ_slabs h · (W_k + J_k(slab))` (module docs); a jump `Δ` at `y`
    /// counts in the slabs below `y`, of total height `1 − y` (every jump is at an end
    /// point, so a slab boundary), so `W_k = c_k − Σ Δ (1 − y)` over its jumps, rounded
    /// (the sum is exact up to f64 rounding).
    fn left_windings(&mut self, items: &[Partial], jumps: &[(f64, u32, i32)]) {
        self.jumps.clear();
        self.jumps.extend_from_slice(jumps);
        sort_small(&mut self.jumps, |a, b| {
            a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
        });
        self.shift.clear();
        self.shift.resize(items.len(), 0.0);
        for &(y, k, d) in &self.jumps {
            self.shift[k as usize] += d as f64 * (1.0 - y.clamp(0.0, 1.0));
        }
        self.level.clear();
        self.level.extend(
            items
                .iter()
                .zip(&self.shift)
                .map(|(item, shift)| (item.carry - shift).round() as i32),
        );
    }

    /// Cut the pixel into slabs from the top down and walk each left to right, summing the
    /// trapezoids' areas per covering set; the number of slabs. A slab ends at the first
    /// of: the pixel's bottom, the next edge's top, the bottom of an edge spanning it, the
    /// next jump, the first crossing of two edges spanning it. Only neighbours in x need
    /// testing for that crossing: edges `a` and `c` with `b` between them just below the
    /// slab's top cannot meet before `b` meets one of them or ends (Shamos and Hoey 1976,
    /// Bentley and Ottmann 1979). The edges' order at the slab's middle is then their order
    /// in the whole slab; it is kept from slab to slab, so sorting anew takes about one step
    /// per edge. The covering set along the left side changes only at jumps. A slab whose
    /// edges are of the items and windings, left to right, of the slab above (as where one
    /// piece of a path ends and the next begins), with no jump between, has the covering
    /// sets of that slab in its gaps: the gaps' areas of such a run of slabs are summed and
    /// given to the sets once ([`Resolver::end_run`]). `(pieces, at)` for the work limit.
    fn sweep(&mut self, items: &[Partial], (pieces, at): (usize, (u32, u32))) -> Result<u64> {
        let words = items.len().div_ceil(64).max(1);
        self.areas.clear(words);
        self.active.clear();
        self.left.clear();
        self.left.resize(words, 0);
        self.set.clear();
        self.set.resize(words, 0);
        self.winding.clear();
        self.winding.extend_from_slice(&self.level);
        self.run.clear();
        self.gaps.clear();
        let (mut next, mut entering, mut slabs) = (0, 0, 0u64);
        let mut y0 = 0.0;
        while y0 < 1.0 {
            let mut changed = slabs == 0;
            if self.jumps.get(next).is_some_and(|j| j.0 <= y0) {
                // The windings along the left side change: the run ends first.
                self.end_run(items);
            }
            while next < self.jumps.len() && self.jumps[next].0 <= y0 {
                let (_, k, d) = self.jumps[next];
                self.level[k as usize] += d;
                next += 1;
                changed = true;
            }
            if changed {
                self.left.fill(0);
                for (k, item) in items.iter().enumerate() {
                    if item.rule.inside(self.level[k]) {
                        self.left[k / 64] |= 1 << (k % 64);
                    }
                }
            }
            // The edges spanning the slab, and where it ends but for crossings.
            let edges = &self.edges;
            let mut kept = 0;
            for a in 0..self.active.len() {
                let e = self.active[a];
                if edges[e.1 as usize].y1 > y0 {
                    self.active[kept] = e;
                    kept += 1;
                }
            }
            self.active.truncate(kept);
            while entering < edges.len() && edges[entering].y0 <= y0 {
                if edges[entering].y1 > y0 {
                    self.active.push((0.0, entering as u32));
                }
                entering += 1;
            }
            let mut y1: f64 = 1.0;
            if let Some(e) = edges.get(entering) {
                y1 = lesser(y1, e.y0);
            }
            if let Some(j) = self.jumps.get(next) {
                y1 = lesser(y1, j.0);
            }
            for &(_, i) in &self.active {
                y1 = lesser(y1, edges[i as usize].y1);
            }
            // By x at the middle, the slab shortened to the first crossing of neighbours
            // (each shortening moves the middle up; the crossings are fixed values).
            loop {
                let mid = 0.5 * (y0 + y1);
                for a in self.active.iter_mut() {
                    a.0 = edges[a.1 as usize].x_at(mid);
                }
                sort_small(&mut self.active, |a, b| a.0 < b.0);
                let mut end = y1;
                for w in self.active.windows(2) {
                    let (a, b) = (&edges[w[0].1 as usize], &edges[w[1].1 as usize]);
                    if let Some(y) = crossing(a, b).filter(|&y| y > y0) {
                        end = lesser(end, y);
                    }
                }
                if end >= y1 {
                    break;
                }
                y1 = end;
            }
            slabs += 1;
            check_work(slabs * pieces as u64, pieces, items.len(), at)?;
            // The gaps between the edges, left to right: added to the run's when the slab
            // has its structure, else the run ends and this slab starts the next.
            let h = y1 - y0;
            let same = !changed
                && self.run.len() == self.active.len()
                && self
                    .active
                    .iter()
                    .zip(&self.run)
                    .all(|(&(_, i), &r)| (edges[i as usize].item, edges[i as usize].wind) == r);
            if !same {
                self.end_run(items);
                let edges = &self.edges;
                self.run.clear();
                self.run.extend(
                    self.active
                        .iter()
                        .map(|&(_, i)| (edges[i as usize].item, edges[i as usize].wind)),
                );
                self.gaps.clear();
                self.gaps.resize(self.active.len() + 1, 0.0);
            }
            let mut x = 0.0;
            for (g, &(xa, _)) in self.active.iter().enumerate() {
                self.gaps[g] += h * (xa - x);
                x = xa;
            }
            self.gaps[self.active.len()] += h * (1.0 - x);
            y0 = y1;
        }
        self.end_run(items);
        Ok(slabs)
    }

    /// Add the current run's gaps to their covering sets: left to right, the gap up to each
    /// edge is covered by `set`; passing the edge adds its winding to its item.
    fn end_run(&mut self, items: &[Partial]) {
        if self.gaps.is_empty() {
            return;
        }
        match (self.set.as_mut_slice(), self.left.as_slice()) {
            ([set], [left]) => *set = *left,
            (set, left) => set.copy_from_slice(left),
        }
        self.winding.copy_from_slice(&self.level);
        for (g, &area) in self.gaps.iter().enumerate() {
            if area > 0.0 {
                self.areas.add(&self.set, area);
            }
            let Some(&(k, wind)) = self.run.get(g) else {
                break;
            };
            let k = k as usize;
            self.winding[k] += wind;
            let bit = 1u64 << (k % 64);
            if items[k].rule.inside(self.winding[k]) {
                self.set[k / 64] |= bit;
            } else {
                self.set[k / 64] &= !bit;
            }
        }
        self.gaps.clear();
    }

    /// `Σ area × colour` over the covering sets, each set's colour the display list
    /// composited once.
    fn colour(&mut self, ops: &[Op]) -> [f32; 4] {
        let mut sum = [0.0f64; 4];
        for (i, &area) in self.areas.areas.iter().enumerate() {
            let set = self.areas.key(i);
            self.stack.clear();
            self.stack.push([0.0; 4]);
            for op in ops {
                match *op {
                    Op::Push => self.stack.push([0.0; 4]),
                    Op::PopMask(kind) => {
                        let v = mask_value(self.stack.pop().unwrap_or_default(), kind);
                        if let Some(dst) = self.stack.last_mut() {
                            *dst = dst.map(|c| c * v);
                        }
                    }
                    Op::Pop(o, mode) => {
                        let src = self.stack.pop().unwrap_or_default().map(|v| v * o);
                        if let Some(dst) = self.stack.last_mut() {
                            blend(dst, src, mode);
                        }
                    }
                    Op::Draw(paint, cover) => {
                        let alpha = match cover {
                            Cover::Constant(a) => a,
                            Cover::Partial(k) => {
                                let k = k as usize;
                                ((set[k / 64] >> (k % 64)) & 1) as f32
                            }
                        };
                        if alpha > 0.0 {
                            if let Some(dst) = self.stack.last_mut() {
                                over(dst, paint.map(|v| v * alpha));
                            }
                        }
                    }
                }
            }
            let c = self.stack[0];
            for i in 0..4 {
                sum[i] += area * c[i] as f64;
            }
        }
        let a = (sum[3] as f32).clamp(0.0, 1.0);
        [
            (sum[0] as f32).clamp(0.0, a),
            (sum[1] as f32).clamp(0.0, a),
            (sum[2] as f32).clamp(0.0, a),
            a,
        ]
    }
}

/// Covering sets met up to this many are found by a linear search, more through a map.
const LINEAR_SETS: usize = 16;

/// The summed areas of the covering sets (bit sets of `words` words), in the order first
/// met, so the sum over them is the same on every run.
#[derive(Debug, Default)]
struct SetAreas {
    words: usize,
    keys: Vec<u64>,
    areas: Vec<f64>,
    index: HashMap<Vec<u64>, usize>,
    last: usize,
}

impl SetAreas {
    fn clear(&mut self, words: usize) {
        self.words = words;
        self.keys.clear();
        self.areas.clear();
        if !self.index.is_empty() {
            self.index.clear();
        }
        self.last = 0;
    }

    fn key(&self, i: usize) -> &[u64] {
        &self.keys[i * self.words..(i + 1) * self.words]
    }

    /// Add `area` to the set `set`.
    #[inline(always)]
    fn add(&mut self, set: &[u64], area: f64) {
        // The set met last first: neighbouring trapezoids often share it.
        if self.words == 1 && self.keys.get(self.last) == set.first() {
            self.areas[self.last] += area;
            return;
        }
        self.add_other(set, area);
    }

    /// [`SetAreas::add`] but for the set met last.
    fn add_other(&mut self, set: &[u64], area: f64) {
        if self.words == 1 && self.areas.len() <= LINEAR_SETS {
            // One word (at most 64 items): the keys are the sets.
            let key = set[0];
            match self.keys.iter().position(|&k| k == key) {
                Some(i) => {
                    self.areas[i] += area;
                    self.last = i;
                }
                None => self.insert(set, area),
            }
            return;
        }
        self.add_words(set, area);
    }

    /// [`SetAreas::add`] for sets of any number of words.
    fn add_words(&mut self, set: &[u64], area: f64) {
        let n = self.areas.len();
        let same = |a: &[u64]| a.iter().zip(set).all(|(x, y)| x == y);
        let found = if self.last < n && same(self.key(self.last)) {
            Some(self.last)
        } else if n <= LINEAR_SETS {
            (0..n).find(|&i| same(self.key(i)))
        } else {
            self.index.get(set).copied()
        };
        match found {
            Some(i) => {
                self.areas[i] += area;
                self.last = i;
            }
            None => self.insert(set, area),
        }
    }

    /// A set not met before.
    fn insert(&mut self, set: &[u64], area: f64) {
        let n = self.areas.len();
        match set {
            [key] => self.keys.push(*key),
            _ => self.keys.extend_from_slice(set),
        }
        self.areas.push(area);
        self.last = n;
        if n + 1 > LINEAR_SETS {
            let first = if self.index.is_empty() { 0 } else { n };
            for i in first..=n {
                self.index.insert(self.key(i).to_vec(), i);
            }
        }
    }
}

/// Refuse a pixel whose work would pass [`MAX_PIXEL_WORK`].
fn check_work(work: u64, pieces: usize, items: usize, (x, y): (u32, u32)) -> Result<()> {
    if work <= MAX_PIXEL_WORK {
        return Ok(());
    }
    Err(Error::Budget(format!(
        "exact pixel cut: pixel ({x}, {y}) holds {pieces} pieces of {items} partial items, \
         over the work limit of {MAX_PIXEL_WORK} steps per pixel (render it with abuffer or \
         ssaa)"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(x0: f64, y0: f64, x1: f64, y1: f64, item: u32) -> Piece {
        let (a, b) = (DVec2::new(x0, y0), DVec2::new(x1, y1));
        let (top, bottom, wind) = if y0 < y1 { (a, b, 1) } else { (b, a, -1) };
        let wind = if y0 == y1 { 0 } else { wind };
        Piece {
            top,
            bottom,
            wind,
            item,
        }
    }

    fn partial(rule: FillRule, carry: f64) -> Partial {
        Partial { rule, carry }
    }

    const RED: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
    const BLUE: [f32; 4] = [0.0, 0.0, 1.0, 1.0];

    /// Two opaque rectangles abutting at x = 0.5 (left one [0, 0.5] drawn first, the right
    /// one [0.5, 1]): the pixel is exactly half red, half blue, no background.
    #[test]
    fn abutting_halves_give_the_mean_of_their_colours() {
        // Left item: its left side lies left of the pixel (carry 1, a vertical edge up at
        // x = 0 belongs to the pixel to the left), its right edge goes up at x = 0.5.
        // Right item: down at 0.5 (enters), its closing edge lies right of the pixel.
        let pieces = [piece(0.5, 1.0, 0.5, 0.0, 0), piece(0.5, 0.0, 0.5, 1.0, 1)];
        let items = [
            partial(FillRule::NonZero, 1.0),
            partial(FillRule::NonZero, 0.0),
        ];
        let ops = [
            Op::Draw(RED, Cover::Partial(0)),
            Op::Draw(BLUE, Cover::Partial(1)),
        ];
        let c = Resolver::default()
            .resolve(&pieces, &items, &[], &ops, (0, 0))
            .unwrap();
        assert_eq!(c, [0.5, 0.0, 0.5, 1.0]);
    }

    /// Two crossing diagonals of two items, even-odd and nonzero: the four triangles of the
    /// square, each ¼, covered by {1}, {0, 1}, {0}, {} in turn.
    #[test]
    fn crossing_pieces_cut_four_triangles() {
        // Item 0 covers right of the diagonal (0,0)–(1,1); item 1 left of (1,0)–(0,1).
        let pieces = [piece(0.0, 0.0, 1.0, 1.0, 0), piece(0.0, 1.0, 1.0, 0.0, 1)];
        // Item 1 goes up from (0, 1): winding 1 along the whole left side. Item 0's top on
        // x = 0 at y = 0 (and item 1's bottom at y = 1) are jumps at the pixel's side,
        // which change no slab: left out.
        let items = [
            partial(FillRule::EvenOdd, 0.0),
            partial(FillRule::NonZero, 1.0),
        ];
        let ops = [
            Op::Draw(RED, Cover::Partial(0)),
            Op::Draw([0.0, 0.0, 0.5, 0.5], Cover::Partial(1)),
        ];
        let mut r = Resolver::default();
        let c = r.resolve(&pieces, &items, &[], &ops, (0, 0)).unwrap();
        // Top triangle: both (red, then half blue over it); right: red; bottom: none;
        // left: half blue.
        let mut both = RED;
        over(&mut both, [0.0, 0.0, 0.5, 0.5]);
        let want: Vec<f32> = (0..4)
            .map(|i| 0.25 * (both[i] + RED[i] + [0.0, 0.0, 0.5, 0.5][i]))
            .collect();
        for i in 0..4 {
            assert!((c[i] - want[i]).abs() < 1e-7, "{c:?} vs {want:?}");
        }
    }

    /// Two diagonals and the vertical through their crossing, three items each covering
    /// right of its piece: the six regions of the square, by closed form ¼ (right and left
    /// triangles) and ⅛ (each half of the top and bottom ones). All three pieces meet at
    /// the centre, which only neighbours in x are tested for.
    #[test]
    fn a_triple_point_cuts_six_regions() {
        let pieces = [
            piece(0.0, 0.0, 1.0, 1.0, 0),
            piece(1.0, 0.0, 0.0, 1.0, 1),
            piece(0.5, 0.0, 0.5, 1.0, 2),
        ];
        let items = [partial(FillRule::NonZero, 0.0); 3];
        let mut r = Resolver::default();
        let regions = [
            (0b111, 0.25),
            (0b000, 0.25),
            (0b101, 0.125),
            (0b001, 0.125),
            (0b110, 0.125),
            (0b010, 0.125),
        ];
        for (set, want) in regions {
            let a = r
                .area_where(&pieces, &items, &[], |s| s[0] == set, (0, 0))
                .unwrap();
            assert!((a - want).abs() < 1e-12, "{set:03b}: {a} vs {want}");
        }
    }

    /// The render's total: pixels of 100 pieces (10⁴ pair tests, then their slabs) pass
    /// one by one until their sum would pass the limit; then the pixel is refused with an
    /// error naming the limit per render, and so is every later one.
    #[test]
    fn the_render_total_is_refused_once_past_its_limit() {
        let pieces: Vec<Piece> = (0..100)
            .map(|i| piece(i as f64 / 100.0, 0.0, 1.0 - i as f64 / 100.0, 1.0, i % 2))
            .collect();
        let items = [
            partial(FillRule::NonZero, 0.0),
            partial(FillRule::EvenOdd, 0.0),
        ];
        let ops = [
            Op::Draw(RED, Cover::Partial(0)),
            Op::Draw(BLUE, Cover::Partial(1)),
        ];
        // One pixel's work: its pair tests and its slabs times its pieces.
        let one = RenderWork::new(u64::MAX);
        let mut r = Resolver::new(one.clone());
        let want = r.resolve(&pieces, &items, &[], &ops, (0, 0)).unwrap();
        let per_pixel = one.steps.load(Ordering::Relaxed);
        assert!(per_pixel > 100 * 100, "{per_pixel}");
        // A limit of 3½ pixels: three pass, with the same colour; the fourth is refused.
        let work = RenderWork::new(7 * per_pixel / 2);
        let mut r = Resolver::new(work);
        for x in 0..3 {
            assert_eq!(r.resolve(&pieces, &items, &[], &ops, (x, 0)).unwrap(), want);
        }
        for x in 3..5 {
            let e = r.resolve(&pieces, &items, &[], &ops, (x, 0)).unwrap_err();
            let m = e.to_string();
            assert!(matches!(e, Error::Budget(_)), "{e:?}");
            assert!(m.contains("work limit") && m.contains("per render"), "{m}");
        }
    }

    #[test]
    fn dense_pixels_are_refused_with_a_named_limit() {
        let pieces: Vec<Piece> = (0..20_000)
            .map(|i| piece(i as f64 / 20_000.0, 0.0, 1.0 - i as f64 / 20_000.0, 1.0, 0))
            .collect();
        let items = [partial(FillRule::NonZero, 0.0)];
        let e = Resolver::default()
            .resolve(&pieces, &items, &[], &[], (3, 4))
            .unwrap_err();
        assert!(e.to_string().contains("pixel (3, 4)"), "{e}");
    }
}
