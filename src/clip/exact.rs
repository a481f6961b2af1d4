//! The exact coverage of a formula in pixels where two or more of its leaves are partial:
//! the area, inside the pixel, of the points the formula holds at (DESIGN.md 3.7; Catmull
//! 1978). Every leaf's segments are walked to those pixels ([`PixelWalk`]); each pixel is
//! cut into trapezoids of constant covering set, one winding per leaf
//! ([`Resolver::area_where`]), and the areas of the sets the formula accepts are summed.
//! A leaf with no piece in a pixel covers it wholly or not at all: its coverage there
//! (0 or 1) stands in for its winding. Exact up to f64 rounding of the areas.

use super::formula::Formula;
use crate::area::trapezoids::{Partial, Piece, Resolver};
use crate::area::walk::{PixelWalk, NONE};
use crate::area::{group, room};
use crate::budget::Budget;
use crate::coverage::Coverage;
use crate::geometry::{FillRule, Line};
use crate::Result;
use std::sync::Arc;

/// A leaf of the formula with what the exact cut needs of it.
pub(crate) struct ExactLeaf<'a> {
    /// Its index in the formula.
    pub leaf: u32,
    /// Its segments in device pixels.
    pub lines: &'a [Line],
    pub rule: FillRule,
    /// Its coverage, in row order.
    pub coverage: &'a Coverage,
}

/// Scratch of the exact cut, reused; its growth charged to the budget.
pub(crate) struct ExactCut {
    budget: Arc<Budget>,
    charged: u64,
    walk: PixelWalk,
    resolver: Resolver,
    /// Pairs grouped by pixel, pieces and jumps grouped by pair.
    pair_at: Vec<u32>,
    by_pixel: Vec<u32>,
    piece_at: Vec<u32>,
    pieces: Vec<Piece>,
    jump_at: Vec<u32>,
    jumps: Vec<(f64, i32)>,
    /// One pixel's input to the resolver.
    local_pieces: Vec<Piece>,
    local_items: Vec<Partial>,
    local_jumps: Vec<(f64, u32, i32)>,
    /// Per leaf index: its place among the leaves given, or NONE.
    local_of: Vec<u32>,
}

impl Drop for ExactCut {
    fn drop(&mut self) {
        self.budget.release(self.charged);
    }
}

impl ExactCut {
    /// Empty scratch charging `budget`.
    pub fn new(budget: Arc<Budget>) -> ExactCut {
        ExactCut {
            walk: PixelWalk::new(budget.clone()),
            budget,
            charged: 0,
            resolver: Resolver::default(),
            pair_at: Vec::new(),
            by_pixel: Vec::new(),
            piece_at: Vec::new(),
            pieces: Vec::new(),
            jump_at: Vec::new(),
            jumps: Vec::new(),
            local_pieces: Vec::new(),
            local_items: Vec::new(),
            local_jumps: Vec::new(),
            local_of: Vec::new(),
        }
    }

    /// Replace the value of each of `pixels` (`(x, y, cell index)` in row-major order, on a
    /// canvas `w` wide) in `out.cells` with the exact area of `formula` there; `leaves` are
    /// every leaf the formula names.
    pub fn resolve(
        &mut self,
        pixels: &[(u32, u32, u32)],
        leaves: &[ExactLeaf<'_>],
        formula: &Formula,
        w: u32,
        out: &mut Coverage,
    ) -> Result<()> {
        let (Some(first), Some(last)) = (pixels.first(), pixels.last()) else {
            return Ok(());
        };
        let rows = first.1..last.1 + 1;
        let walk = &mut self.walk;
        walk.resolved.clear();
        for &(x, y, _) in pixels {
            walk.room_resolved()?;
            walk.resolved.push((y - rows.start) * w + x);
        }
        walk.index(w, rows.len())?;
        for (k, leaf) in leaves.iter().enumerate() {
            walk.walk_item(leaf.lines, leaf.rule, k as u32, w, &rows, u64::MAX)?;
        }
        let (budget, charged) = (&*self.budget, &mut self.charged);
        let tagged: Vec<(u32, u32)> = (0..walk.pairs.len() as u32)
            .map(|p| (walk.pairs[p as usize].pixel, p))
            .collect();
        group(
            &tagged,
            pixels.len(),
            &mut self.pair_at,
            &mut self.by_pixel,
            budget,
            charged,
        )?;
        let n = walk.pairs.len();
        group(
            &walk.pieces,
            n,
            &mut self.piece_at,
            &mut self.pieces,
            budget,
            charged,
        )?;
        group(
            &walk.jumps,
            n,
            &mut self.jump_at,
            &mut self.jumps,
            budget,
            charged,
        )?;
        self.local_of.clear();
        let most = leaves
            .iter()
            .map(|l| l.leaf as usize + 1)
            .max()
            .unwrap_or(0);
        room(&mut self.local_of, most, budget, charged)?;
        self.local_of.resize(most, NONE);
        for (k, leaf) in leaves.iter().enumerate() {
            self.local_of[leaf.leaf as usize] = k as u32;
        }
        for (j, &(x, y, cell)) in pixels.iter().enumerate() {
            let area = self.pixel(j, (x, y), leaves, formula)?;
            out.cells[cell as usize].value = area.clamp(0.0, 1.0) as f32;
        }
        Ok(())
    }

    /// The exact area of `formula` in resolved pixel `j` at `(x, y)`.
    fn pixel(
        &mut self,
        j: usize,
        (x, y): (u32, u32),
        leaves: &[ExactLeaf<'_>],
        formula: &Formula,
    ) -> Result<f64> {
        self.local_pieces.clear();
        self.local_items.clear();
        self.local_jumps.clear();
        // Every leaf an item of the cut, at its place: those without pieces here by their
        // constant coverage (winding 1 or 0 under nonzero).
        for leaf in leaves {
            let inside = coverage_at(leaf.coverage, x, y) >= 0.5;
            self.local_items.push(Partial {
                rule: FillRule::NonZero,
                carry: inside as u32 as f64,
            });
        }
        let range = |at: &[u32], i: usize| at[i] as usize..at[i + 1] as usize;
        for &p in &self.by_pixel[range(&self.pair_at, j)] {
            let pair = self.walk.pairs[p as usize];
            let k = pair.step;
            self.local_items[k as usize] = Partial {
                rule: pair.rule,
                carry: pair.carry,
            };
            let pieces = &self.pieces[range(&self.piece_at, p as usize)];
            self.local_pieces
                .extend(pieces.iter().map(|&piece| Piece { item: k, ..piece }));
            let jumps = &self.jumps[range(&self.jump_at, p as usize)];
            self.local_jumps
                .extend(jumps.iter().map(|&(y, d)| (y, k, d)));
        }
        let local_of = &self.local_of;
        let inside = |set: &[u64]| {
            formula.holds(&|leaf| {
                let k = local_of[leaf as usize] as usize;
                (set[k / 64] >> (k % 64)) & 1 == 1
            })
        };
        self.resolver.area_where(
            &self.local_pieces,
            &self.local_items,
            &self.local_jumps,
            inside,
            (x, y),
        )
    }
}

/// The coverage of pixel `(x, y)` in `c` (row order): 0 where it holds none.
pub(crate) fn coverage_at(c: &Coverage, x: u32, y: u32) -> f32 {
    let (cells, spans) = c.in_rows(y..y + 1);
    let cell = cells.iter().find(|c| c.x == x).map(|c| c.value);
    let span = || {
        spans
            .iter()
            .find(|s| s.x0 <= x && x < s.x1)
            .map(|s| s.value)
    };
    cell.or_else(span).unwrap_or(0.0)
}
