//! Clip paths for the sample renderers (`abuffer`, `ssaa`): a clipped item covers a sample
//! where it covers it and its clip's formula holds there, the formula evaluated on the
//! leaves' sample masks (intersection as AND, union as OR). Exact per sample: the sample
//! renderers' value is then the same sample estimate of `shape ∩ clip` as of any shape.
//!
//! Per band and sample set, each clip used in the band is evaluated once into a dense mask
//! of the band's pixels (charged to the budget while it is held); a formula costs one
//! dense array per level of nesting and one mask sweep per leaf.

use super::masks::{MaskSweep, Masks, SampleSet};
use super::resolve::SampleCompositor;
use super::shaded_span;
use crate::budget::Budget;
use crate::clip::{formulas, Formula};
use crate::edges::Edges;
use crate::geometry::{flatten_transformed, FillRule, Line};
use crate::pipeline::DisplayList;
use crate::shading::Shading;
use crate::Result;
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

/// The clips of a display list as formulas over flattened leaves.
#[derive(Debug, Default)]
pub(super) struct ClipLeaves {
    /// Per leaf: its segments in device pixels (sorted by top) and its rule.
    leaves: Vec<(Vec<Line>, FillRule)>,
    /// Per clip of the list: its formula.
    formulas: Vec<Formula>,
}

impl ClipLeaves {
    /// The clips of `list` on a `w × h` canvas, flattened to `tolerance`, their segments
    /// charged to `budget`.
    pub fn new(
        list: &DisplayList<'_>,
        (w, h): (u32, u32),
        tolerance: f64,
        budget: &Arc<Budget>,
    ) -> Result<ClipLeaves> {
        let mut out = ClipLeaves::default();
        if list.clips.is_empty() {
            return Ok(out);
        }
        let mut edges = Edges::with_budget(w, h, budget.clone());
        let leaves = &mut out.leaves;
        let canvas = glam::DVec2::new(w as f64, h as f64);
        let made = formulas(list, (tolerance, canvas), &mut |path, transform, rule| {
            edges.reset(w, h);
            if transform.is_finite() && transform.matrix2.determinant() != 0.0 {
                flatten_transformed(path, &transform, tolerance, &mut edges);
            }
            if let Some(refusal) = edges.take_refusal() {
                return Err(refusal);
            }
            budget.charge(
                "the segments of clip paths",
                std::mem::size_of_val(edges.lines()) as u64,
            )?;
            let mut lines = edges.lines().to_vec();
            lines.sort_unstable_by(|a, b| a.p0.y.min(a.p1.y).total_cmp(&b.p0.y.min(b.p1.y)));
            leaves.push((lines, rule));
            Ok(())
        })?;
        out.formulas = made.into_iter().map(|(f, _)| f).collect();
        Ok(out)
    }
}

/// Per band and sample set: the dense masks of the clips used so far.
pub(super) struct BandClips<'a> {
    clips: &'a ClipLeaves,
    width: u32,
    rows: Range<u32>,
    set: &'a SampleSet,
    budget: &'a Budget,
    held: u64,
    dense: HashMap<u32, Vec<u64>>,
    sweep: MaskSweep,
    masks: Masks,
}

impl Drop for BandClips<'_> {
    fn drop(&mut self) {
        self.budget.release(self.held);
    }
}

impl<'a> BandClips<'a> {
    /// No clip evaluated yet, for rows `rows` of a `width`-wide canvas and samples `set`.
    pub fn new(
        clips: &'a ClipLeaves,
        width: u32,
        rows: Range<u32>,
        set: &'a SampleSet,
        budget: &'a Budget,
    ) -> Self {
        BandClips {
            clips,
            width,
            rows,
            set,
            budget,
            held: 0,
            dense: HashMap::new(),
            sweep: MaskSweep::default(),
            masks: Masks::default(),
        }
    }

    /// Composite an item's `masks` with `shading` into `comp`, inside clip `clip`.
    pub fn composite(
        &mut self,
        clip: u32,
        masks: &Masks,
        shading: &Shading,
        comp: &mut SampleCompositor<'_>,
    ) -> Result<()> {
        if !self.dense.contains_key(&clip) {
            let formula = &self.clips.formulas[clip as usize];
            let dense = self.eval(formula)?;
            self.dense.insert(clip, dense);
        }
        let region = &self.dense[&clip];
        let (w, y0, full) = (self.width as usize, self.rows.start, self.set.full());
        let at = |y: u32, x: u32| region[(y - y0) as usize * w + x as usize];
        for &(y, x0, x1) in &masks.spans {
            // Runs of wholly inside samples stay spans; the rest are fragments.
            let mut x = x0;
            while x < x1 {
                let m = at(y, x);
                if m == full {
                    let start = x;
                    while x < x1 && at(y, x) == full {
                        x += 1;
                    }
                    shaded_span(comp, y, start, x, shading)?;
                    continue;
                }
                if m != 0 {
                    comp.fragment(y, x, m, shading.at(x, y))?;
                }
                x += 1;
            }
        }
        for &(y, x, m) in &masks.fragments {
            match m & at(y, x) {
                0 => {}
                both if both == full => comp.span(y, x, x + 1, shading.at(x, y))?,
                both => comp.fragment(y, x, both, shading.at(x, y))?,
            }
        }
        Ok(())
    }

    /// The dense mask of `formula` over the band's pixels.
    fn eval(&mut self, formula: &Formula) -> Result<Vec<u64>> {
        let n = self.rows.len() * self.width as usize;
        let bytes = 8 * n as u64;
        self.budget.charge("the clip masks of a band", bytes)?;
        self.held += bytes;
        Ok(match formula {
            Formula::Leaf(k) => {
                let (lines, rule) = &self.clips.leaves[*k as usize];
                let (w, rows, set) = (self.width, self.rows.clone(), self.set);
                self.sweep
                    .masks(lines, *rule, w, rows, set, &mut self.masks);
                let mut dense = vec![0u64; n];
                let (y0, full) = (self.rows.start, self.set.full());
                for &(y, x0, x1) in &self.masks.spans {
                    let row = (y - y0) as usize * w as usize;
                    dense[row + x0 as usize..row + x1 as usize].fill(full);
                }
                for &(y, x, m) in &self.masks.fragments {
                    dense[(y - y0) as usize * w as usize + x as usize] = m;
                }
                dense
            }
            Formula::All(parts) | Formula::Any(parts) => {
                let all = matches!(formula, Formula::All(_));
                let mut acc = vec![if all { self.set.full() } else { 0 }; n];
                for p in parts {
                    let part = self.eval(p)?;
                    for (a, b) in acc.iter_mut().zip(&part) {
                        *a = if all { *a & b } else { *a | b };
                    }
                    self.budget.release(8 * n as u64);
                    self.held -= 8 * n as u64;
                }
                acc
            }
        })
    }
}
