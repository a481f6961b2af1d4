//! Clip paths in the band pipeline: the coverage of every clip of a display list, made once
//! per render, and the coverage of a clipped item, `shape ∩ clip`.
//!
//! A clip is a [`Formula`] over filled paths (its leaves). Each leaf's coverage is the
//! engine's; the clip's and a clipped item's follow from them pixel by pixel
//! ([`combine`]): wherever one side is outside (0) or inside (1) wholly, the other side's
//! value is the answer exactly, and so where only one leaf is partial. Where two or more
//! are partial, the value is
//!
//! - with an engine computing exact areas ([`CoverageEngine::exact_area`], the exact
//!   engine): the exact area of the intersection (or union) in the pixel, cut from every
//!   leaf's segments ([`exact`]), to f64 rounding; a shape and a clip sharing an edge
//!   leave no seam;
//! - with the other engines: the product of the coverages (`Π vᵢ` for an intersection,
//!   `1 − Π (1 − vᵢ)` for a union), which counts the leaves as independent. It is exact
//!   for point sampling (every value 0 or 1) and conflates elsewhere: a pixel half covered
//!   by a shape and by a clip along the same edge gets ¼ instead of ½.
//!
//! Each item is clipped on its own (not the group's layer as a whole): items stacked on
//! top of each other across a clip's edge then composite their partial coverages there
//! as alpha, like any two items sharing an edge (`a + a(1 − a)` where both are `a`);
//! resvg, which masks the group's layer, gives `a` there but the product `a²` where a
//! shape and its clip share an edge.
//!
//! Items without a clip never come here and cost what they cost without clips.

mod combine;
mod exact;
mod formula;

pub(crate) use formula::Formula;

use crate::budget::{bytes_of, Budget};
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, FillRegion};
use crate::geometry::{flatten_transformed, FillRule, Line, Path};
use crate::pipeline::{outline, DisplayList};
use crate::scene::{ClipShape, Style};
use crate::{Error, Result};
use combine::{Combine, Operand};
use exact::{ExactCut, ExactLeaf};
use glam::{DAffine2, DVec2};
use std::ops::Range;
use std::sync::Arc;

/// The most shapes the clips of one render may hold, counted as each clip expands (a clip
/// path naming another from several of its shapes repeats it): past it the render is
/// refused.
pub(crate) const MAX_CLIP_LEAVES: usize = 1 << 16;

/// One filled path of the clips, in device pixels.
struct Leaf {
    lines: Vec<Line>,
    rule: FillRule,
    /// Its coverage on the whole canvas, in row order.
    coverage: Coverage,
}

/// One clip of the display list.
struct Region {
    /// The leaves it names, each once.
    leaves: Vec<u32>,
    /// `item ∩ formula`, the item as leaf [`Clips::item_leaf`].
    with_item: Formula,
    /// Its coverage on the whole canvas, in row order.
    coverage: Coverage,
}

/// The clips of one render, their coverage made once.
pub(crate) struct Clips {
    leaves: Vec<Leaf>,
    regions: Vec<Region>,
    exact: bool,
    width: u32,
}

/// A worker's scratch for clipped items.
pub(crate) struct ClipScratch {
    combine: Combine,
    mixed: Vec<(u32, u32, u32)>,
    cut: ExactCut,
    out: Coverage,
}

impl ClipScratch {
    /// Empty scratch charging `budget`.
    pub fn new(budget: Arc<Budget>) -> ClipScratch {
        ClipScratch {
            combine: Combine::default(),
            mixed: Vec::new(),
            cut: ExactCut::new(budget),
            out: Coverage::default(),
        }
    }
}

impl Clips {
    /// No clips.
    pub fn none() -> Clips {
        Clips {
            leaves: Vec::new(),
            regions: Vec::new(),
            exact: false,
            width: 0,
        }
    }

    /// The coverage of every clip of `list` on a `width × height` canvas, with `engine`
    /// (whose budget is set), paths flattened to `tolerance`; everything held charged to
    /// `budget`.
    pub fn new(
        list: &DisplayList<'_>,
        engine: &mut dyn CoverageEngine,
        (width, height): (u32, u32),
        tolerance: f64,
        budget: &Arc<Budget>,
    ) -> Result<Clips> {
        let mut clips = Clips {
            leaves: Vec::new(),
            regions: Vec::new(),
            exact: engine.exact_area(),
            width,
        };
        if list.clips.is_empty() {
            return Ok(clips);
        }
        let mut edges = Edges::with_budget(width, height, budget.clone());
        let mut scratch = ClipScratch::new(budget.clone());
        let mut leaves = Vec::new();
        let canvas = DVec2::new(width as f64, height as f64);
        let formulas = formulas(list, (tolerance, canvas), &mut |path, transform, rule| {
            let leaf = Leaf::new(path, transform, rule, &mut edges, engine, tolerance, budget)?;
            leaves.push(leaf);
            Ok(())
        })?;
        clips.leaves = leaves;
        for (formula, leaves) in formulas {
            let region = clips.region(formula, leaves, height, &mut scratch, budget)?;
            clips.regions.push(region);
        }
        Ok(clips)
    }

    /// The leaf index standing for a clipped item.
    fn item_leaf(&self) -> u32 {
        self.leaves.len() as u32
    }

    /// A clip of `formula` over `leaves`, its coverage made.
    fn region(
        &self,
        formula: Formula,
        leaves: Vec<u32>,
        height: u32,
        scratch: &mut ClipScratch,
        budget: &Budget,
    ) -> Result<Region> {
        let operands: Vec<Operand<'_>> = leaves
            .iter()
            .map(|&k| Operand {
                coverage: &self.leaves[k as usize].coverage,
                leaf: k,
            })
            .collect();
        let mut coverage = Coverage::default();
        let ClipScratch {
            combine,
            mixed,
            cut,
            ..
        } = scratch;
        combine.run(&operands, &formula, 0..height, &mut coverage, mixed, budget)?;
        if self.exact && !mixed.is_empty() {
            let exact: Vec<ExactLeaf<'_>> = leaves.iter().map(|&k| self.exact_leaf(k)).collect();
            cut.resolve(mixed, &exact, &formula, self.width, &mut coverage)?;
        }
        coverage.sort_by_row();
        let with_item = Formula::All(vec![Formula::Leaf(self.item_leaf()), formula]);
        Ok(Region {
            leaves,
            with_item,
            coverage,
        })
    }

    fn exact_leaf(&self, k: u32) -> ExactLeaf<'_> {
        let leaf = &self.leaves[k as usize];
        ExactLeaf {
            leaf: k,
            lines: &leaf.lines,
            rule: leaf.rule,
            coverage: &leaf.coverage,
        }
    }

    /// Replace `item` (an item's coverage in rows `rows`, in row order, from its device
    /// segments `lines` filled by `rule`) with its coverage inside clip `clip`: see the
    /// module documentation for where it is exact.
    #[allow(clippy::too_many_arguments)]
    pub fn clip_item(
        &self,
        clip: u32,
        item: &mut Coverage,
        (lines, rule): (&[Line], FillRule),
        rows: Range<u32>,
        scratch: &mut ClipScratch,
        budget: &Budget,
    ) -> Result<()> {
        let region = &self.regions[clip as usize];
        let (me, them) = (self.item_leaf(), self.item_leaf() + 1);
        let operands = [
            Operand {
                coverage: item,
                leaf: me,
            },
            Operand {
                coverage: &region.coverage,
                leaf: them,
            },
        ];
        let both = Formula::All(vec![Formula::Leaf(me), Formula::Leaf(them)]);
        let ClipScratch {
            combine,
            mixed,
            cut,
            out,
        } = scratch;
        combine.run(&operands, &both, rows, out, mixed, budget)?;
        if self.exact && !mixed.is_empty() {
            let mut exact = vec![ExactLeaf {
                leaf: me,
                lines,
                rule,
                coverage: item,
            }];
            exact.extend(region.leaves.iter().map(|&k| self.exact_leaf(k)));
            cut.resolve(mixed, &exact, &region.with_item, self.width, out)?;
        }
        out.sort_by_row();
        std::mem::swap(item, out);
        Ok(())
    }
}

/// The formula of every clip of `list` with the leaves it names (each once, sorted), the
/// leaves numbered in the order `leaf` is called for them: with each clip shape's path, its
/// transform to device pixels and its rule; a stroked clip shape gives its outline in
/// device pixels (the general route of [`outline`], to `tolerance` on a canvas of
/// `canvas` device pixels) with the identity. Refused past [`MAX_CLIP_LEAVES`] leaves.
pub(crate) fn formulas(
    list: &DisplayList<'_>,
    (tolerance, canvas): (f64, DVec2),
    leaf: &mut dyn FnMut(&Path, DAffine2, FillRule) -> Result<()>,
) -> Result<Vec<(Formula, Vec<u32>)>> {
    let mut out: Vec<(Formula, Vec<u32>)> = Vec::with_capacity(list.clips.len());
    let mut count = 0usize;
    for entry in &list.clips {
        let mut each = |shape: &ClipShape| -> Result<u32> {
            if count >= MAX_CLIP_LEAVES {
                return Err(Error::Budget(format!(
                    "the clip paths expand to more than {MAX_CLIP_LEAVES} shapes"
                )));
            }
            let transform = list.device * shape.transform;
            match &shape.stroke {
                None => leaf(&shape.path, transform, shape.rule)?,
                Some(pen) => {
                    let style = Style::Stroke(pen.clone());
                    let o = outline(&shape.path, &style, transform, tolerance, canvas);
                    leaf(&o.path, o.transform, o.rule)?
                }
            }
            count += 1;
            Ok(count as u32 - 1)
        };
        let own = Formula::of_clip_path(entry.path, &mut each)?;
        let formula = match entry.outer {
            Some(o) => Formula::All(vec![own, out[o as usize].0.clone()]),
            None => own,
        };
        let mut leaves = Vec::new();
        formula.leaves(&mut leaves);
        leaves.sort_unstable();
        leaves.dedup();
        out.push((formula, leaves));
    }
    Ok(out)
}

impl Leaf {
    /// A leaf of nothing.
    fn empty(rule: FillRule) -> Leaf {
        Leaf {
            lines: Vec::new(),
            rule,
            coverage: Coverage::default(),
        }
    }

    /// `path` under `transform` (user space to device pixels) filled by `rule`: its
    /// segments and its coverage, charged to `budget`.
    #[allow(clippy::too_many_arguments)]
    fn new(
        path: &Path,
        transform: DAffine2,
        rule: FillRule,
        edges: &mut Edges,
        engine: &mut dyn CoverageEngine,
        tolerance: f64,
        budget: &Budget,
    ) -> Result<Leaf> {
        if !(transform.is_finite() && transform.matrix2.determinant() != 0.0) {
            return Ok(Leaf::empty(rule));
        }
        let (w, h) = (edges.width(), edges.height());
        edges.reset(w, h);
        flatten_transformed(path, &transform, tolerance, edges);
        if let Some(refusal) = edges.take_refusal() {
            return Err(refusal);
        }
        let lines = edges.lines().to_vec();
        budget.charge("the segments of clip paths", bytes_of::<Line>(lines.len()))?;
        let mut coverage = Coverage::default();
        engine.fill(&FillRegion::whole(edges, rule), &mut coverage);
        if let Some(refusal) = engine.take_refusal() {
            return Err(refusal);
        }
        coverage.sort_by_row();
        let held = bytes_of::<crate::Cell>(coverage.cells.len())
            + bytes_of::<crate::Span>(coverage.spans.len());
        budget.charge("the coverage of clip paths", held)?;
        Ok(Leaf {
            lines,
            rule,
            coverage,
        })
    }
}
