//! The walk of the exact pixel cut: every segment of an item, row by row, clipped to the
//! item's *targets*, some of a sorted set of chosen pixels (the *resolved* pixels). Per
//! target it yields the item's pieces there (local coordinates, top to bottom, with the
//! winding), the jumps of the winding along the pixel's left side, and the carry: the sum
//! of the covers of the item's segment parts left of the pixel in its row, which is the
//! mean winding along that side. A segment lying on a pixel side belongs to the pixel on
//! its left, so its cover is carried into the pixel on its right.
//!
//! Carries are summed without a search per target: a part wholly left of the row's target
//! `t` (and so of every later target of the row) adds its cover `±(y_b − y_a)` once, to
//! `t`'s entry of a difference array, and the carries are its prefix sums along the row.
//!
//! Cost: one step per row a segment crosses in rows with targets (none for a segment right
//! of every target of the band), each a search among the row's targets (linear up to
//! [`LINEAR_TARGETS`], then binary); the segment is clipped only in rows where a target's
//! column meets its x range; plus one step per piece and per target.

use super::trapezoids::Piece;
use super::{greater, lesser, room};
use crate::budget::Budget;
use crate::geometry::{FillRule, Line};
use crate::Result;
use glam::DVec2;
use std::ops::Range;
use std::sync::Arc;

/// No entry.
pub(crate) const NONE: u32 = u32::MAX;

/// A row's targets up to this many are searched linearly, more by bisection.
const LINEAR_TARGETS: u32 = 16;

/// `⌊v⌋` as a pixel index, saturated, without a call to `floor`.
#[inline]
fn floor_i(v: f64) -> i64 {
    let t = v as i64;
    t - ((t as f64) > v) as i64
}

/// `⌈v⌉` as a pixel index, saturated.
#[inline]
fn ceil_i(v: f64) -> i64 {
    let t = v as i64;
    t + ((t as f64) < v) as i64
}

/// A partial item of a resolved pixel: the pixel (its index among the resolved pixels),
/// the item's tag (the caller's name for it), its fill rule and its mean winding along the
/// pixel's left side.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pair {
    pub pixel: u32,
    pub step: u32,
    pub rule: FillRule,
    pub carry: f64,
}

/// The pieces, jumps and carries of items in a set of resolved pixels; its growth charged
/// to the budget and given back when dropped.
pub(crate) struct PixelWalk {
    budget: Arc<Budget>,
    charged: u64,
    /// The resolved pixels as indices `(y − rows.start) · width + x`, row-major, and per
    /// row (from `rows.start`) the range of them.
    pub resolved: Vec<u32>,
    pub row_start: Vec<u32>,
    pub pairs: Vec<Pair>,
    /// Pieces and jumps `(y, Δ)`, each with its pair.
    pub pieces: Vec<(u32, Piece)>,
    pub jumps: Vec<(u32, (f64, i32))>,
    /// The current item's targets: per band row the first of them (`target_row`), their
    /// columns, and the covers carried into each and every later target of its row.
    target_row: Vec<u32>,
    cols: Vec<u32>,
    carried: Vec<f64>,
    /// Bit `r` set when band row `r` (of the first 64) has targets; rows past 64 are
    /// always walked.
    target_rows: u64,
}

impl Drop for PixelWalk {
    fn drop(&mut self) {
        self.budget.release(self.charged);
    }
}

/// One segment part inside a band row, top to bottom, as the walk clips it.
struct Part {
    ta: DVec2,
    tb: DVec2,
    dir: i32,
    /// The canvas row.
    r: f64,
}

impl PixelWalk {
    /// An empty walk charging `budget`.
    pub fn new(budget: Arc<Budget>) -> PixelWalk {
        PixelWalk {
            budget,
            charged: 0,
            resolved: Vec::new(),
            row_start: Vec::new(),
            pairs: Vec::new(),
            pieces: Vec::new(),
            jumps: Vec::new(),
            target_row: Vec::new(),
            cols: Vec::new(),
            carried: Vec::new(),
            target_rows: 0,
        }
    }

    /// Make room for one more resolved pixel.
    pub fn room_resolved(&mut self) -> Result<()> {
        room(&mut self.resolved, 1, &self.budget, &mut self.charged)
    }

    /// Index the resolved pixels (sorted, unique) of `rows` rows of width `w`: each row's
    /// range of them, and no pairs, pieces nor jumps yet.
    pub fn index(&mut self, w: u32, rows: usize) -> Result<()> {
        self.row_start.clear();
        room(
            &mut self.row_start,
            rows + 1,
            &self.budget,
            &mut self.charged,
        )?;
        self.row_start.resize(rows + 1, 0);
        for &p in &self.resolved {
            self.row_start[(p / w) as usize + 1] += 1;
        }
        for r in 0..rows {
            self.row_start[r + 1] += self.row_start[r];
        }
        self.pairs.clear();
        self.pieces.clear();
        self.jumps.clear();
        Ok(())
    }

    /// The resolved pixels of row `ry` (from `rows.start`) with columns in `lo..hi`, as indices.
    #[inline]
    pub fn in_row(&self, ry: u32, lo: i64, hi: i64, w: u32) -> Range<u32> {
        let (a, b) = (self.row_start[ry as usize], self.row_start[ry as usize + 1]);
        if a == b {
            return a..a;
        }
        let row = &self.resolved[a as usize..b as usize];
        let base = (ry * w) as i64;
        let (lo, hi) = (base.saturating_add(lo), base.saturating_add(hi));
        let first = row.partition_point(|&p| (p as i64) < lo);
        let end = first + row[first..].partition_point(|&p| (p as i64) < hi);
        a + first as u32..a + end as u32
    }

    /// A new pair of resolved pixel `j` and the item tagged `step`, filled by `rule`; its
    /// index.
    pub fn add_pair(&mut self, j: u32, step: u32, rule: FillRule) -> Result<u32> {
        room(&mut self.pairs, 1, &self.budget, &mut self.charged)?;
        self.pairs.push(Pair {
            pixel: j,
            step,
            rule,
            carry: 0.0,
        });
        Ok(self.pairs.len() as u32 - 1)
    }

    /// Walk `lines`, the segments of one item filled by `rule`, with every resolved pixel
    /// of the rows `rows` (those the resolved pixels were indexed for) as a target, but in
    /// the first 64 rows those whose bit in `rows_walked` is clear: a pair for each, tagged
    /// `step`, with its pieces, jumps and carry.
    pub fn walk_item(
        &mut self,
        lines: &[Line],
        rule: FillRule,
        step: u32,
        w: u32,
        rows: &Range<u32>,
        rows_walked: u64,
    ) -> Result<()> {
        let first = self.pairs.len() as u32;
        for ry in 0..rows.len() {
            let skipped = rows_walked
                .checked_shr(ry as u32)
                .is_some_and(|m| m & 1 == 0);
            if skipped {
                continue;
            }
            for j in self.row_start[ry]..self.row_start[ry + 1] {
                self.add_pair(j, step, rule)?;
            }
        }
        let targets = first..self.pairs.len() as u32;
        self.walk_pairs(lines, w, rows, targets)
    }

    /// Walk `lines`, the segments of the one item of the pairs `targets` (their pixels
    /// increasing), through the rows `rows` (those the resolved pixels were indexed for):
    /// its pieces and jumps in those pixels, and the carries into them added to the pairs.
    pub fn walk_pairs(
        &mut self,
        lines: &[Line],
        w: u32,
        rows: &Range<u32>,
        targets: Range<u32>,
    ) -> Result<()> {
        if targets.is_empty() {
            return Ok(());
        }
        self.index_targets(w, rows.len(), targets.clone())?;
        // Every segment right of this column lies right of every target.
        let right = self.cols.iter().max().map_or(0.0, |&c| c as f64 + 1.0);
        for l in lines {
            let (p0, p1) = (l.p0, l.p1);
            if lesser(p0.x, p1.x) > right {
                continue;
            }
            if p0.y == p1.y {
                self.horizontal(p0, p1, rows, targets.start)?;
                continue;
            }
            let (a, b, dir) = if p0.y < p1.y {
                (p0, p1, 1)
            } else {
                (p1, p0, -1)
            };
            let r0 = floor_i(a.y).max(rows.start as i64);
            let r1 = ceil_i(b.y).min(rows.end as i64);
            if r0 >= r1 || !self.meets_targets(r0 - rows.start as i64, r1 - rows.start as i64) {
                continue;
            }
            // The columns the segment can have pieces in (one more on the left, where a
            // vertical segment on a pixel side belongs).
            let (xl, xh) = (lesser(a.x, b.x), greater(a.x, b.x));
            let (c0, c1) = (ceil_i(xl) - 1, ceil_i(xh));
            // x at height y: a.x + (y − a.y) · dx/dy, within the segment's x range; the
            // same value for the rows on both sides of a row boundary.
            let dxdy = (b.x - a.x) / (b.y - a.y);
            for r in r0..r1 {
                let ry = (r - rows.start as i64) as u32;
                let (t0, t1) = self.row_targets(ry);
                if t0 == t1 {
                    continue;
                }
                let (ya, yb) = (greater(a.y, r as f64), lesser(b.y, r as f64 + 1.0));
                if ya >= yb {
                    continue;
                }
                let t = self.first_at(t0, t1, c0);
                if t == t1 || self.cols[t as usize] as i64 >= c1 {
                    // No target meets the segment: those from `t` on lie right of it and
                    // take its whole cover.
                    if t < t1 {
                        self.carried[t as usize] += dir as f64 * (yb - ya);
                    }
                    continue;
                }
                let at = |y: f64, end: DVec2| match y == end.y {
                    true => end,
                    false => DVec2::new(lesser(greater(a.x + (y - a.y) * dxdy, xl), xh), y),
                };
                let part = Part {
                    ta: at(ya, a),
                    tb: at(yb, b),
                    dir,
                    r: r as f64,
                };
                self.portion(&part, t..t1, targets.start)?;
            }
        }
        // The carries: prefix sums of the covers along each row's targets.
        for ry in 0..rows.len() as u32 {
            let (t0, t1) = self.row_targets(ry);
            let mut sum = 0.0;
            for t in t0..t1 {
                sum += self.carried[t as usize];
                self.pairs[(targets.start + t) as usize].carry += sum;
            }
        }
        Ok(())
    }

    /// Set up the targets of the pairs `targets` for a walk through `rows` rows of width `w`.
    fn index_targets(&mut self, w: u32, rows: usize, targets: Range<u32>) -> Result<()> {
        let (budget, charged) = (&*self.budget, &mut self.charged);
        let n = targets.len();
        self.target_row.clear();
        room(&mut self.target_row, rows + 1, budget, charged)?;
        self.target_row.resize(rows + 1, 0);
        self.cols.clear();
        room(&mut self.cols, n, budget, charged)?;
        self.carried.clear();
        room(&mut self.carried, n, budget, charged)?;
        self.carried.resize(n, 0.0);
        debug_assert!(
            self.pairs[targets.start as usize..targets.end as usize]
                .windows(2)
                .all(|p| p[0].pixel < p[1].pixel),
            "the targets' pixels increase"
        );
        for p in targets {
            let px = self.resolved[self.pairs[p as usize].pixel as usize];
            let ry = px / w;
            self.target_row[ry as usize + 1] += 1;
            self.cols.push(px - ry * w);
        }
        self.target_rows = 0;
        for r in 0..rows {
            if self.target_row[r + 1] > 0 && r < 64 {
                self.target_rows |= 1 << r;
            }
            self.target_row[r + 1] += self.target_row[r];
        }
        Ok(())
    }

    /// Whether some band row of `r0..r1` (`r0 < r1`, from the first band row) has a target.
    #[inline]
    fn meets_targets(&self, r0: i64, r1: i64) -> bool {
        if r1 > 64 {
            return true;
        }
        let span = (u64::MAX >> (64 - (r1 - r0))) << r0;
        self.target_rows & span != 0
    }

    /// The current item's targets in band row `ry`.
    #[inline]
    fn row_targets(&self, ry: u32) -> (u32, u32) {
        (
            self.target_row[ry as usize],
            self.target_row[ry as usize + 1],
        )
    }

    /// The first of the targets `t0..t1` (one row's) whose column is at least `col`.
    #[inline]
    fn first_at(&self, t0: u32, t1: u32, col: i64) -> u32 {
        let cols = &self.cols[t0 as usize..t1 as usize];
        let k = if t1 - t0 <= LINEAR_TARGETS {
            cols.iter()
                .position(|&c| c as i64 >= col)
                .unwrap_or(cols.len())
        } else {
            cols.partition_point(|&c| (c as i64) < col)
        };
        t0 + k as u32
    }

    /// Record piece `piece` (local to its pixel) of target `t` (pair `base + t`).
    #[inline]
    fn piece(&mut self, base: u32, t: u32, piece: Piece) -> Result<()> {
        room(&mut self.pieces, 1, &self.budget, &mut self.charged)?;
        self.pieces.push((base + t, piece));
        Ok(())
    }

    /// One segment's part inside a band row against that row's targets `ts` (pairs from
    /// `base`).
    fn portion(&mut self, part: &Part, ts: Range<u32>, base: u32) -> Result<()> {
        let Part { ta, tb, dir, r } = *part;
        let cover = dir as f64 * (tb.y - ta.y);
        let (xmin, xmax) = (lesser(ta.x, tb.x), greater(ta.x, tb.x));
        let piece = |top: DVec2, bottom: DVec2, col: f64| {
            let origin = DVec2::new(col, r);
            Piece {
                top: top - origin,
                bottom: bottom - origin,
                wind: dir,
                item: 0,
            }
        };
        if xmin == xmax {
            // Vertical: in the pixel left of it when it lies on a pixel side; the pixels
            // right of that one take the whole cover.
            let col = ceil_i(xmin) - 1;
            let mut t = self.first_at(ts.start, ts.end, col);
            if t < ts.end && self.cols[t as usize] as i64 == col {
                self.piece(base, t, piece(ta, tb, col as f64))?;
                t += 1;
            }
            if t < ts.end {
                self.carried[t as usize] += cover;
            }
            return Ok(());
        }
        let (lo_col, hi_col) = (floor_i(xmin), ceil_i(xmax));
        // The end at xmin, and where the part crosses x = X.
        let left_end = if ta.x < tb.x { ta } else { tb };
        let right_end = if ta.x < tb.x { tb } else { ta };
        // y at x: ta.y + (x − ta.x) · dy/dx, within the part's y range (the same value for
        // the pixels on both sides of a column boundary).
        let dydx = (tb.y - ta.y) / (tb.x - ta.x);
        let at_x = |x: f64| DVec2::new(x, lesser(greater(ta.y + (x - ta.x) * dydx, ta.y), tb.y));
        // Going down past a piece's end on its pixel's left side, the winding along that
        // side changes by −sign(dx) of the segment.
        let jump = -(dir * (tb.x - ta.x).signum() as i32);
        let mut t = self.first_at(ts.start, ts.end, lo_col);
        while t < ts.end && (self.cols[t as usize] as i64) < hi_col {
            let col = self.cols[t as usize] as f64;
            let (lo, hi) = (greater(xmin, col), lesser(xmax, col + 1.0));
            if hi > lo {
                let pl = if lo == xmin { left_end } else { at_x(lo) };
                let ph = if hi == xmax { right_end } else { at_x(hi) };
                let (top, bottom) = if pl.y <= ph.y { (pl, ph) } else { (ph, pl) };
                self.piece(base, t, piece(top, bottom, col))?;
                let p = (base + t) as usize;
                if col > xmin {
                    // The part left of the pixel: its cover is carried in.
                    self.pairs[p].carry += dir as f64 * (pl.y - left_end.y).abs();
                }
                if col >= xmin {
                    // The piece leaves through the pixel's left side.
                    room(&mut self.jumps, 1, &self.budget, &mut self.charged)?;
                    self.jumps.push((base + t, (pl.y - r, jump)));
                }
            }
            t += 1;
        }
        // The targets from x = ⌈xmax⌉ on take the whole cover.
        if t < ts.end {
            self.carried[t as usize] += cover;
        }
        Ok(())
    }

    /// A horizontal segment: no cover, but it bounds slabs and, where it leaves a pixel's
    /// left side, changes the winding along that side.
    fn horizontal(&mut self, p0: DVec2, p1: DVec2, rows: &Range<u32>, base: u32) -> Result<()> {
        let r = floor_i(p0.y);
        if r < rows.start as i64 || r >= rows.end as i64 {
            return Ok(());
        }
        let ry = (r - rows.start as i64) as u32;
        let (t0, t1) = self.row_targets(ry);
        let (xmin, xmax) = (p0.x.min(p1.x), p0.x.max(p1.x));
        let jump = -((p1.x - p0.x).signum() as i32);
        let hi_col = ceil_i(xmax);
        let mut t = self.first_at(t0, t1, floor_i(xmin));
        while t < t1 && (self.cols[t as usize] as i64) < hi_col {
            let col = self.cols[t as usize] as f64;
            let (lo, hi) = (xmin.max(col), xmax.min(col + 1.0));
            if hi > lo {
                let y = p0.y - r as f64;
                let piece = Piece {
                    top: DVec2::new(lo - col, y),
                    bottom: DVec2::new(hi - col, y),
                    wind: 0,
                    item: 0,
                };
                self.piece(base, t, piece)?;
                if lo == col {
                    room(&mut self.jumps, 1, &self.budget, &mut self.charged)?;
                    self.jumps.push((base + t, (y, jump)));
                }
            }
            t += 1;
        }
        Ok(())
    }
}
