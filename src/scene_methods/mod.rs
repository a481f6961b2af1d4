//! Renderers of the whole scene that composite per sample across items, so that shapes
//! sharing an edge leave no seam (DESIGN.md 3.7): the A-buffer (`abuffer:N:PATTERN`), true
//! supersampling (`ssaa:N:FILTER[:PATTERN]`), point sampling followed by FXAA (`fxaa`), and
//! the exact box-filtered scene (`exact-scene`: per pixel, the area of each region of one
//! covering set times the colour composited there).
//!
//! Each item is outlined and flattened once ([`prepare`]); then the bands of the canvas are
//! composited in parallel, each taking every item in paint order, so the pixels are the same
//! for any number of threads.

mod abuffer;
mod clip_masks;
mod exact_scene;
mod fxaa;
mod masks;
mod resolve;
mod ssaa;

pub(crate) use abuffer::ABuffer;
pub(crate) use exact_scene::ExactScene;
pub use fxaa::{fxaa, Fxaa, FXAA_PRESET};
pub(crate) use ssaa::Ssaa;

use crate::budget::Budget;
use crate::composite::Image;
use crate::edges::Edges;
use crate::engine::Filter;
use crate::geometry::{FillRule, Line};
use crate::pipeline::{
    canvas_size, device_outline, display_list, staircase, Command, RenderOptions,
};
use crate::scene::{BlendMode, MaskKind, Scene};
use crate::shading::Shading;
use crate::{ColorSpace, Error, Result};
use clip_masks::{BandClips, ClipLeaves};
use glam::DVec2;
use masks::{MaskSweep, Masks, SampleSet};
use resolve::{SampleCompositor, SamplePool};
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
    Pop(f32, BlendMode),
    /// Start a mask layer.
    PushMask,
    /// Apply the mask layer to the group below it.
    PopMask(MaskKind),
    Draw(usize),
}

/// An item outlined, flattened and clipped to the canvas.
#[derive(Debug)]
struct Item {
    /// Its segments, in path order (see [`prepare`]).
    lines: Vec<Line>,
    /// For items reaching more than [`UNFILED_BANDS`] bands, the segments filed by band:
    /// those of band `first_band + i` are `filed[starts[i]..starts[i + 1]]`.
    filed: Vec<Line>,
    starts: Vec<u32>,
    first_band: u32,
    rule: FillRule,
    /// Its paint: premultiplied in the blending space, per pixel for a gradient (the
    /// gradient's box average over the pixel, the same for every sample in it).
    shading: Shading,
    /// The rows its segments reach.
    rows: Range<u32>,
    /// Its clip: an index into the display list's clips.
    clip: Option<u32>,
}

/// The scene made ready for the bands.
#[derive(Debug)]
struct Prepared {
    width: u32,
    height: u32,
    steps: Vec<Step>,
    items: Vec<Item>,
    /// The clips of the items, for the sample renderers.
    clips: ClipLeaves,
}

/// Outline, flatten and clip every item (in parallel), an aliased one replaced by its
/// pixel-centre staircase ([`staircase`]: 0/1 in every pixel for these box-filter
/// methods), charging the segments to `budget`;
/// each item's segments kept in path order (the exact engine joins consecutive pieces of one
/// chain into one visit of a pixel, which spares it the resolve there; the sample sweeps
/// take them in any order).
fn prepare(
    scene: &Scene,
    options: &RenderOptions,
    budget: &std::sync::Arc<Budget>,
) -> Result<Prepared> {
    use rayon::prelude::*;
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(Error::InvalidNumber(format!(
            "tolerance {} (must be a positive number of pixels)",
            options.tolerance
        )));
    }
    let (w, h, scale) = canvas_size(scene, options)?;
    let display = display_list(scene, scale);
    let list = &display.commands;
    let mut steps = Vec::with_capacity(list.len());
    let mut draws = Vec::new();
    for c in list {
        match *c {
            Command::PushLayer => steps.push(Step::Push),
            Command::PopLayer(o, mode) => steps.push(Step::Pop(o, mode)),
            Command::PushMask => steps.push(Step::PushMask),
            Command::PopMask(kind) => steps.push(Step::PopMask(kind)),
            Command::Draw {
                shape,
                transform,
                clip,
            } => {
                steps.push(Step::Draw(draws.len()));
                draws.push((shape, transform, clip));
            }
        }
    }
    let canvas = DVec2::new(w as f64, h as f64);
    let items = draws
        .par_iter()
        .map_init(
            || Edges::with_budget(w, h, budget.clone()),
            |edges, &(shape, transform, clip)| {
                let outline = device_outline(shape, transform, options.tolerance, canvas);
                edges.reset(w, h);
                outline.flatten_into(options.tolerance, edges);
                if let Some(refusal) = edges.take_refusal() {
                    return Err(refusal);
                }
                if !shape.antialias {
                    staircase(edges, outline.rule, budget)?;
                }
                budget.charge(
                    "the segments of the scene",
                    std::mem::size_of_val(edges.lines()) as u64,
                )?;
                let lines = edges.lines().to_vec();
                let rows = match edges.y_range() {
                    Some((lo, hi)) => {
                        (lo.floor().max(0.0) as u32).min(h)..(hi.ceil().max(0.0) as u32).min(h)
                    }
                    None => 0..0,
                };
                let mut item = Item {
                    lines,
                    filed: Vec::new(),
                    starts: Vec::new(),
                    first_band: 0,
                    rule: outline.rule,
                    shading: Shading::new(&shape.paint, transform, options.color_space, budget)?,
                    rows,
                    clip,
                };
                item.file_by_band(budget)?;
                Ok(item)
            },
        )
        .collect::<Result<Vec<Item>>>()?;
    let clips = ClipLeaves::new(&display, (w, h), options.tolerance, budget)?;
    Ok(Prepared {
        width: w,
        height: h,
        steps,
        items,
        clips,
    })
}

/// Items reaching at most this many bands keep one list of segments for all of them.
const UNFILED_BANDS: u32 = 2;

impl Item {
    /// The bands segment `l` reaches, within `first..=last` (each once).
    fn bands_of(l: &Line, first: u32, last: u32) -> Range<u32> {
        // `as u32` takes a negative y to row 0.
        let band = |y: f64| (y as u32) / BAND_ROWS;
        let (lo, hi) = if l.p0.y < l.p1.y {
            (l.p0.y, l.p1.y)
        } else {
            (l.p1.y, l.p0.y)
        };
        band(lo).max(first)..(band(hi) + 1).min(last + 1)
    }

    /// File the segments by band when the item reaches many (a counting sort).
    fn file_by_band(&mut self, budget: &Budget) -> Result<()> {
        if self.rows.is_empty() {
            return Ok(());
        }
        let first = self.rows.start / BAND_ROWS;
        let last = (self.rows.end - 1) / BAND_ROWS;
        if last - first < UNFILED_BANDS {
            return Ok(());
        }
        let count = (last - first + 1) as usize;
        let mut starts = vec![0u32; count + 1];
        for l in &self.lines {
            for b in Item::bands_of(l, first, last) {
                starts[(b - first) as usize + 1] += 1;
            }
        }
        for i in 1..starts.len() {
            starts[i] += starts[i - 1];
        }
        let total = starts[count] as usize;
        budget.charge(
            "the segments filed by band",
            (total * size_of::<Line>() + starts.len() * 4) as u64,
        )?;
        let mut filed = vec![Line::new(DVec2::ZERO, DVec2::ZERO); total];
        let mut next = starts.clone();
        for l in &self.lines {
            for b in Item::bands_of(l, first, last) {
                let slot = &mut next[(b - first) as usize];
                filed[*slot as usize] = *l;
                *slot += 1;
            }
        }
        self.filed = filed;
        self.starts = starts;
        self.first_band = first;
        Ok(())
    }

    /// The last band with filed segments.
    fn last_band(&self) -> u32 {
        self.first_band + (self.starts.len() as u32).saturating_sub(2)
    }

    /// The segments that reach band `b`.
    fn lines_of(&self, b: u32) -> &[Line] {
        if self.starts.is_empty() {
            return &self.lines;
        }
        let i = (b - self.first_band) as usize;
        &self.filed[self.starts[i] as usize..self.starts[i + 1] as usize]
    }
}

/// Scratch of one band's worker.
#[derive(Default)]
struct Scratch {
    sweep: MaskSweep,
    masks: Masks,
    pool: SamplePool,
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
        let Scratch { sweep, masks, pool } = scratch;
        let mut comp = SampleCompositor::new(
            base,
            self.width,
            rows.clone(),
            space,
            set.full(),
            set.count(),
            budget,
            pool,
        );
        let mut clips = BandClips::new(&self.clips, self.width, rows.clone(), set, budget);
        for step in &self.steps {
            match *step {
                Step::Push => comp.push_layer(),
                Step::Pop(o, mode) => comp.pop_layer(o, mode)?,
                Step::PushMask => comp.push_layer(),
                Step::PopMask(kind) => comp.pop_mask(kind)?,
                Step::Draw(i) => {
                    let item = &self.items[i];
                    if item.rows.end <= rows.start || item.rows.start >= rows.end {
                        continue;
                    }
                    // Bands of the renderers are whole bands of BAND_ROWS, or extended
                    // (ssaa): take the segments of every band the rows meet.
                    let (b0, b1) = (rows.start / BAND_ROWS, (rows.end - 1) / BAND_ROWS);
                    if b0 == b1 || item.starts.is_empty() {
                        let lines = item.lines_of(b0.clamp(item.first_band, item.last_band()));
                        sweep.masks(lines, item.rule, self.width, rows.clone(), set, masks);
                    } else {
                        sweep.masks(&item.lines, item.rule, self.width, rows.clone(), set, masks);
                    }
                    if let Some(clip) = item.clip {
                        clips.composite(clip, masks, &item.shading, &mut comp)?;
                        continue;
                    }
                    for &(y, x0, x1) in &masks.spans {
                        shaded_span(&mut comp, y, x0, x1, &item.shading)?;
                    }
                    for &(y, x, m) in &masks.fragments {
                        comp.fragment(y, x, m, item.shading.at(x, y))?;
                    }
                }
            }
        }
        comp.finish()
    }
}

/// Full coverage of pixels `x0..x1` of row `y` by `shading`: one span when it is solid,
/// a pixel at a time (each its box-filtered colour) when it varies.
pub(crate) fn shaded_span(
    comp: &mut SampleCompositor<'_>,
    y: u32,
    x0: u32,
    x1: u32,
    shading: &Shading,
) -> Result<()> {
    match shading {
        Shading::Solid(paint) => comp.span(y, x0, x1, *paint),
        _ => (x0..x1).try_for_each(|x| comp.span(y, x, x + 1, shading.at(x, y))),
    }
}

/// The spec's `N`, a whole number.
fn parse_n(method: &str, n: &str) -> Result<u32> {
    n.parse()
        .map_err(|_| Error::Method(format!("{method}: N must be a whole number, not `{n}`")))
}
