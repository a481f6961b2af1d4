//! The walk of the exact pixel cut: every segment of an item, row by row through some
//! rows, clipped to a sorted set of chosen pixels (the *resolved* pixels). Per resolved
//! pixel and item it yields the pieces (local coordinates, top to bottom, with the
//! winding), the jumps of the winding along the pixel's left side, and the carry: the sum
//! of the covers of the item's pieces left of the pixel in its row, which is the mean
//! winding along that side. A segment lying on a pixel side belongs to the pixel on its
//! left, so its cover is carried into the pixel on its right.
//!
//! Cost: one step per row a segment crosses, plus a binary search in the row's resolved
//! pixels for rows that have some.

use super::room;
use super::trapezoids::Piece;
use crate::budget::Budget;
use crate::geometry::{x_at, y_at, FillRule, Line};
use crate::Result;
use glam::DVec2;
use std::ops::Range;
use std::sync::Arc;

/// No entry.
pub(crate) const NONE: u32 = u32::MAX;

/// `v` rounded towards −∞ as a pixel index, saturated.
fn floor_i(v: f64) -> i64 {
    v.floor() as i64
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
    /// Per resolved pixel: the current item's pair, or NONE.
    pair_of: Vec<u32>,
    pub pairs: Vec<Pair>,
    item_pairs: Vec<u32>,
    /// The current item's full covers `(first resolved pixel they reach, cover)`.
    events: Vec<(u32, f64)>,
    /// Pieces and jumps `(y, Δ)`, each with its pair.
    pub pieces: Vec<(u32, Piece)>,
    pub jumps: Vec<(u32, (f64, i32))>,
}

impl Drop for PixelWalk {
    fn drop(&mut self) {
        self.budget.release(self.charged);
    }
}

impl PixelWalk {
    /// An empty walk charging `budget`.
    pub fn new(budget: Arc<Budget>) -> PixelWalk {
        PixelWalk {
            budget,
            charged: 0,
            resolved: Vec::new(),
            row_start: Vec::new(),
            pair_of: Vec::new(),
            pairs: Vec::new(),
            item_pairs: Vec::new(),
            events: Vec::new(),
            pieces: Vec::new(),
            jumps: Vec::new(),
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
        let m = self.resolved.len();
        room(&mut self.pair_of, m, &self.budget, &mut self.charged)?;
        self.pair_of.clear();
        self.pair_of.resize(m, NONE);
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

    /// The pair of resolved pixel `j` and the current item, made on first use.
    fn pair(&mut self, j: u32, step: u32, rule: FillRule) -> Result<u32> {
        if self.pair_of[j as usize] == NONE {
            room(&mut self.pairs, 1, &self.budget, &mut self.charged)?;
            room(&mut self.item_pairs, 1, &self.budget, &mut self.charged)?;
            self.pair_of[j as usize] = self.pairs.len() as u32;
            self.item_pairs.push(self.pairs.len() as u32);
            self.pairs.push(Pair {
                pixel: j,
                step,
                rule,
                carry: 0.0,
            });
        }
        Ok(self.pair_of[j as usize])
    }

    /// Walk `lines`, the segments of one item filled by `rule`, through the rows `rows`
    /// (those the resolved pixels were indexed for) but the first 64 of them whose bit in
    /// `rows_walked` is clear: its pieces in resolved pixels, tagged `step`, its jumps on
    /// their left sides and its carries into them. A row left out gets no pairs for the
    /// item, so its carries there matter to no pixel.
    pub fn walk_item(
        &mut self,
        lines: &[Line],
        rule: FillRule,
        step: u32,
        w: u32,
        rows: &Range<u32>,
        rows_walked: u64,
    ) -> Result<()> {
        self.item_pairs.clear();
        self.events.clear();
        for l in lines {
            let (p0, p1) = (l.p0, l.p1);
            if p0.y == p1.y {
                self.horizontal(p0, p1, step, rule, w, rows)?;
                continue;
            }
            let (a, b, dir) = if p0.y < p1.y {
                (p0, p1, 1)
            } else {
                (p1, p0, -1)
            };
            let r0 = floor_i(a.y).max(rows.start as i64);
            let r1 = (b.y.ceil() as i64).min(rows.end as i64);
            for r in r0..r1 {
                let ry = (r - rows.start as i64) as u32;
                let skipped = rows_walked.checked_shr(ry).is_some_and(|m| m & 1 == 0);
                if skipped || self.row_start[ry as usize] == self.row_start[ry as usize + 1] {
                    continue;
                }
                let (ya, yb) = (a.y.max(r as f64), b.y.min(r as f64 + 1.0));
                if ya >= yb {
                    continue;
                }
                let at = |y: f64, end: DVec2| match y == end.y {
                    true => end,
                    false => DVec2::new(x_at(a, b, y), y),
                };
                let (ta, tb) = (at(ya, a), at(yb, b));
                self.portion(ta, tb, dir, ry, r as f64, step, rule, w)?;
            }
        }
        self.finish_carries(w);
        for &p in &self.item_pairs {
            self.pair_of[self.pairs[p as usize].pixel as usize] = NONE;
        }
        Ok(())
    }

    /// One segment's part `ta → tb` (top to bottom, winding `dir`) inside band row `ry`
    /// (canvas row `r`).
    #[allow(clippy::too_many_arguments)]
    fn portion(
        &mut self,
        ta: DVec2,
        tb: DVec2,
        dir: i32,
        ry: u32,
        r: f64,
        step: u32,
        rule: FillRule,
        w: u32,
    ) -> Result<()> {
        let cover = dir as f64 * (tb.y - ta.y);
        let (xmin, xmax) = (ta.x.min(tb.x), ta.x.max(tb.x));
        let row_end = self.row_start[ry as usize + 1];
        if xmin == xmax {
            // Vertical: in the pixel left of it when it lies on a pixel side.
            let col = xmin.ceil() as i64 - 1;
            let full = self.in_row(ry, col + 1, i64::MAX, w).start;
            if full < row_end {
                room(&mut self.events, 1, &self.budget, &mut self.charged)?;
                self.events.push((full, cover));
            }
            for j in self.in_row(ry, col, col + 1, w) {
                let origin = DVec2::new(col as f64, r);
                let piece = Piece {
                    top: ta - origin,
                    bottom: tb - origin,
                    wind: dir,
                    item: 0,
                };
                let p = self.pair(j, step, rule)?;
                room(&mut self.pieces, 1, &self.budget, &mut self.charged)?;
                self.pieces.push((p, piece));
            }
            return Ok(());
        }
        let touched = self.in_row(ry, floor_i(xmin), xmax.ceil() as i64, w);
        // The pixels from x = ⌈xmax⌉ on take the whole cover.
        if touched.end < row_end {
            room(&mut self.events, 1, &self.budget, &mut self.charged)?;
            self.events.push((touched.end, cover));
        }
        // The end at xmin, and where the part crosses x = X.
        let left_end = if ta.x < tb.x { ta } else { tb };
        let at_x = |x: f64| DVec2::new(x, y_at(ta, tb, x));
        // Going down past a piece's end on its pixel's left side, the winding along that
        // side changes by −sign(dx) of the segment.
        let jump = -(dir * (tb.x - ta.x).signum() as i32);
        for j in touched {
            let col = (self.resolved[j as usize] - ry * w) as f64;
            let (lo, hi) = (xmin.max(col), xmax.min(col + 1.0));
            if hi <= lo {
                continue;
            }
            let pl = if lo == xmin { left_end } else { at_x(lo) };
            let ph = if hi == xmax {
                if ta.x < tb.x {
                    tb
                } else {
                    ta
                }
            } else {
                at_x(hi)
            };
            let origin = DVec2::new(col, r);
            let (top, bottom) = if pl.y <= ph.y { (pl, ph) } else { (ph, pl) };
            let p = self.pair(j, step, rule)?;
            room(&mut self.pieces, 1, &self.budget, &mut self.charged)?;
            self.pieces.push((
                p,
                Piece {
                    top: top - origin,
                    bottom: bottom - origin,
                    wind: dir,
                    item: 0,
                },
            ));
            if col > xmin {
                // The part left of the pixel: its cover is carried in.
                self.pairs[p as usize].carry += dir as f64 * (pl.y - left_end.y).abs();
            }
            if col >= xmin {
                // The piece leaves through the pixel's left side.
                room(&mut self.jumps, 1, &self.budget, &mut self.charged)?;
                self.jumps.push((p, (pl.y - r, jump)));
            }
        }
        Ok(())
    }

    /// A horizontal segment: no cover, but it bounds slabs and, where it leaves a pixel's
    /// left side, changes the winding along that side.
    fn horizontal(
        &mut self,
        p0: DVec2,
        p1: DVec2,
        step: u32,
        rule: FillRule,
        w: u32,
        rows: &Range<u32>,
    ) -> Result<()> {
        let r = floor_i(p0.y);
        if r < rows.start as i64 || r >= rows.end as i64 {
            return Ok(());
        }
        let ry = (r - rows.start as i64) as u32;
        let (xmin, xmax) = (p0.x.min(p1.x), p0.x.max(p1.x));
        let jump = -((p1.x - p0.x).signum() as i32);
        for j in self.in_row(ry, floor_i(xmin), xmax.ceil() as i64, w) {
            let col = (self.resolved[j as usize] - ry * w) as f64;
            let (lo, hi) = (xmin.max(col), xmax.min(col + 1.0));
            if hi <= lo {
                continue;
            }
            let y = p0.y - r as f64;
            let p = self.pair(j, step, rule)?;
            room(&mut self.pieces, 1, &self.budget, &mut self.charged)?;
            self.pieces.push((
                p,
                Piece {
                    top: DVec2::new(lo - col, y),
                    bottom: DVec2::new(hi - col, y),
                    wind: 0,
                    item: 0,
                },
            ));
            if lo == col {
                room(&mut self.jumps, 1, &self.budget, &mut self.charged)?;
                self.jumps.push((p, (y, jump)));
            }
        }
        Ok(())
    }

    /// Add the current item's full covers to its pairs: the covers reaching resolved pixel
    /// `j` are the events of `j`'s row at or before `j`.
    fn finish_carries(&mut self, w: u32) {
        self.events.sort_unstable_by_key(|e| e.0);
        let pairs = &mut self.pairs;
        self.item_pairs
            .sort_unstable_by_key(|&p| pairs[p as usize].pixel);
        let (mut e, mut sum, mut row) = (0, 0.0, NONE);
        for &p in &self.item_pairs {
            let j = pairs[p as usize].pixel;
            let r = self.resolved[j as usize] / w;
            if r != row {
                (row, sum) = (r, 0.0);
                let start = self.row_start[r as usize];
                while e < self.events.len() && self.events[e].0 < start {
                    e += 1;
                }
            }
            while e < self.events.len() && self.events[e].0 <= j {
                sum += self.events[e].1;
                e += 1;
            }
            pairs[p as usize].carry += sum;
        }
    }
}
