//! Renderers of the whole scene that composite per sample across items, so that shapes
//! sharing an edge leave no seam (DESIGN.md 3.7): the A-buffer (`abuffer:N:PATTERN`), true
//! supersampling (`ssaa:N:FILTER[:PATTERN]`) and point sampling followed by FXAA (`fxaa`).
//!
//! Each item is outlined and flattened once ([`prepare`]); then the bands of the canvas are
//! composited in parallel, each taking every item in paint order, so the pixels are the same
//! for any number of threads.

mod abuffer;
mod fxaa;
mod masks;
mod resolve;
mod ssaa;

pub(crate) use abuffer::ABuffer;
pub use fxaa::{fxaa, Fxaa, FXAA_PRESET};
pub(crate) use ssaa::Ssaa;

use crate::budget::Budget;
use crate::composite::{premultiplied, Image};
use crate::edges::Edges;
use crate::engine::Filter;
use crate::geometry::{flatten, FillRule, Line};
use crate::pipeline::{canvas_size, device_outline, display_list, Command, RenderOptions};
use crate::scene::Scene;
use crate::{ColorSpace, Error, Result};
use glam::DVec2;
use masks::{MaskSweep, Masks, SampleSet};
use resolve::SampleCompositor;
use std::ops::Range;

/// A renderer of the whole scene with settings of its own (a registry entry's renderer).
pub(crate) trait SceneRenderer: Send + Sync {
    /// The spec, canonical.
    fn spec(&self) -> String;
    /// The filter its values integrate.
    fn filter(&self) -> Filter;
    /// Render `scene`.
    fn render(&self, scene: &Scene, options: &RenderOptions) -> Result<Image>;
}

/// Rows per band of the scene renderers.
const BAND_ROWS: u32 = 16;

/// One step of the display list, with items by index.
#[derive(Clone, Copy, Debug)]
enum Step {
    Push,
    Pop(f32),
    Draw(usize),
}

/// An item outlined, flattened and clipped to the canvas.
#[derive(Debug)]
struct Item {
    lines: Vec<Line>,
    rule: FillRule,
    /// Premultiplied, in the blending space.
    paint: [f32; 4],
    /// The rows its segments reach.
    rows: Range<u32>,
}

/// The scene made ready for the bands.
#[derive(Debug)]
struct Prepared {
    width: u32,
    height: u32,
    steps: Vec<Step>,
    items: Vec<Item>,
}

/// Outline, flatten and clip every item (in parallel), charging the segments to `budget`.
fn prepare(scene: &Scene, options: &RenderOptions, budget: &std::sync::Arc<Budget>) -> Result<Prepared> {
    use rayon::prelude::*;
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(Error::InvalidNumber(format!(
            "tolerance {} (must be a positive number of pixels)",
            options.tolerance
        )));
    }
    let (w, h, scale) = canvas_size(scene, options)?;
    let list = display_list(scene, scale);
    let mut steps = Vec::with_capacity(list.len());
    let mut draws = Vec::new();
    for c in &list {
        match *c {
            Command::PushLayer => steps.push(Step::Push),
            Command::PopLayer(o) => steps.push(Step::Pop(o)),
            Command::Draw { shape, transform } => {
                steps.push(Step::Draw(draws.len()));
                draws.push((shape, transform));
            }
        }
    }
    let canvas = DVec2::new(w as f64, h as f64);
    let items = draws
        .par_iter()
        .map(|&(shape, transform)| {
            let outline = device_outline(shape, transform, options.tolerance, canvas);
            let mut edges = Edges::with_budget(w, h, budget.clone());
            flatten(&outline.path, options.tolerance, &mut edges);
            if let Some(refusal) = edges.take_refusal() {
                return Err(refusal);
            }
            let rows = match edges.y_range() {
                Some((lo, hi)) => {
                    (lo.floor().max(0.0) as u32).min(h)..(hi.ceil().max(0.0) as u32).min(h)
                }
                None => 0..0,
            };
            Ok(Item {
                lines: edges.lines().to_vec(),
                rule: outline.rule,
                paint: premultiplied(shape.color, options.color_space),
                rows,
            })
        })
        .collect::<Result<Vec<Item>>>()?;
    Ok(Prepared {
        width: w,
        height: h,
        steps,
        items,
    })
}

/// Scratch of one band's worker.
#[derive(Default)]
struct Scratch {
    sweep: MaskSweep,
    masks: Masks,
}

impl Prepared {
    /// Composite every step onto `base` (rows `rows`) per sample of `set`; `space` decides
    /// whether the band is encoded from linear light at the end.
    fn composite(
        &self,
        set: &SampleSet,
        rows: Range<u32>,
        base: &mut [[f32; 4]],
        space: ColorSpace,
        budget: &Budget,
        scratch: &mut Scratch,
    ) -> Result<()> {
        let mut comp = SampleCompositor::new(
            base,
            self.width,
            rows.clone(),
            space,
            set.full(),
            set.count(),
            budget,
        );
        for step in &self.steps {
            match *step {
                Step::Push => comp.push_layer(),
                Step::Pop(o) => comp.pop_layer(o)?,
                Step::Draw(i) => {
                    let item = &self.items[i];
                    if item.rows.end <= rows.start || item.rows.start >= rows.end {
                        continue;
                    }
                    let Scratch { sweep, masks } = scratch;
                    sweep.masks(&item.lines, item.rule, self.width, rows.clone(), set, masks);
                    for &(y, x0, x1) in &masks.spans {
                        comp.span(y, x0, x1, item.paint)?;
                    }
                    for &(y, x, m) in &masks.fragments {
                        comp.fragment(y, x, m, item.paint)?;
                    }
                }
            }
        }
        comp.finish()
    }
}

/// The spec's `N`, a whole number.
fn parse_n(method: &str, n: &str) -> Result<u32> {
    n.parse()
        .map_err(|_| Error::Method(format!("{method}: N must be a whole number, not `{n}`")))
}
