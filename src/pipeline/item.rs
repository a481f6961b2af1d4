//! One draw item made ready for the bands: its coverage for all of them, made at once, or
//! (a large item drawn in parallel) its clipped segments filed by band.

use super::display_list::outline;
use super::staircase::staircase;
use super::RenderOptions;
use crate::budget::Budget;
use crate::clip::{ClipScratch, Clips};
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, FillRegion, PointEngine, PrimitiveRegion};
use crate::geometry::{FillRule, Line, Primitive};
use crate::scene::Shape;
use crate::shading::Shading;
use crate::Result;
use glam::{DAffine2, DVec2};
use std::ops::Range;
use std::sync::Arc;

/// The bands of `rows` pixel rows a canvas is cut into.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bands {
    pub rows: u32,
    pub height: u32,
    /// Rows beyond its own an engine may write for an edge (see [`CoverageEngine::reach`]),
    /// plus one: a segment is filed under every band it comes this close to.
    pub margin: f64,
}

impl Bands {
    pub fn count(&self) -> u32 {
        self.height.div_ceil(self.rows)
    }

    /// The pixel rows of band `b`.
    pub fn rows_of(&self, b: u32) -> Range<u32> {
        b * self.rows..((b + 1) * self.rows).min(self.height)
    }

    /// The pixel rows of the bands `reach`.
    fn rows_of_all(&self, reach: &Range<u32>) -> Range<u32> {
        reach.start * self.rows..self.rows_of(reach.end - 1).end
    }

    /// The bands the y range `lo..=hi` (px) reaches, widened by the margin.
    fn reached(&self, lo: f64, hi: f64) -> Range<u32> {
        let last = self.count().saturating_sub(1);
        // `as u32` truncates toward zero and saturates (negative and NaN to 0): for the
        // values that survive the clamp it is ⌊y / rows⌋, without a libm call per segment.
        let per_row = 1.0 / self.rows as f64;
        let band = |y: f64| ((y * per_row) as u32).min(last);
        band(lo - self.margin)..band(hi + self.margin) + 1
    }
}

/// What a worker thread keeps for the whole render: its engine copy, the buffer an item is
/// flattened into, and a coverage buffer for one band. Reused item after item, they stay
/// in its cache.
pub(crate) struct Scratch {
    pub engine: Box<dyn CoverageEngine>,
    /// The engine of aliased items (see [`super::staircase`]).
    point: PointEngine,
    edges: Edges,
    pub coverage: Coverage,
    /// Scratch of clipped items.
    clip: ClipScratch,
}

impl Scratch {
    /// A fresh copy of `engine` and empty buffers for a `width × height` canvas, whose
    /// segment buffer and engine scratch are charged to `budget`.
    pub fn new(engine: &dyn CoverageEngine, width: u32, height: u32, budget: &Arc<Budget>) -> Self {
        let mut engine = engine.fork();
        engine.set_budget(budget.clone());
        Scratch {
            engine,
            point: PointEngine::default(),
            edges: Edges::with_budget(width, height, budget.clone()),
            coverage: Coverage::default(),
            clip: ClipScratch::new(budget.clone()),
        }
    }
}

/// What a slot holds of its item.
#[derive(Debug)]
enum Held {
    /// Nothing: the slot holds no item (or it draws nothing).
    Nothing,
    /// The coverage of all the bands it reaches, in `Prepared::early`.
    Coverage,
    /// The clipped segments filed by band: those of band `bands.start + i` are
    /// `filed[starts[i]..starts[i + 1]]` (in path order; a segment reaching several bands is
    /// in each), and their y extent.
    Filed { extent: (f64, f64) },
}

/// A draw item ready to be composited band by band. It is a slot: the pipeline keeps one per
/// item of a chunk and refills it for the next chunk, so its buffers are allocated once and
/// reused, never freed and faulted in again per item.
#[derive(Debug)]
pub(crate) struct Prepared {
    held: Held,
    rule: FillRule,
    /// Its paint in device pixels, charged to the render's budget while held.
    pub shading: Shading,
    /// The bands it can write to.
    pub bands: Range<u32>,
    /// Segments filed by band, and where each band's begin (see [`Held::Filed`]).
    filed: Vec<Line>,
    starts: Vec<u32>,
    /// The coverage of all its bands (see [`Held::Coverage`]).
    early: Coverage,
}

impl Prepared {
    /// An empty slot.
    pub fn new() -> Prepared {
        Prepared {
            held: Held::Nothing,
            rule: FillRule::NonZero,
            shading: Shading::None,
            bands: 0..0,
            filed: Vec::new(),
            starts: Vec::new(),
            early: Coverage::default(),
        }
    }

    /// Hold no item (its shading stays, released when the slot is refilled).
    pub fn clear(&mut self) {
        self.held = Held::Nothing;
        self.bands = 0..0;
    }

    /// The coverage made by [`Prepared::prepare`], if it was.
    pub fn covered(&self) -> Option<&Coverage> {
        matches!(self.held, Held::Coverage).then_some(&self.early)
    }

    /// Make `shape` ready for the bands: outline, flatten and clip it into the scratch's
    /// segment buffer, then get its coverage now, in one call of the engine for all the
    /// bands it reaches — done while items are prepared in parallel, this moves the
    /// engine's work out of the bands, where a chunk of text lines would keep a few bands
    /// busy and the other threads idle. With `file_large`, an item of many segments
    /// reaching many bands ([`Prepared::files`]) is filed by band instead, so that its
    /// bands are rasterised in parallel. A primitive the engine claims is always covered
    /// at once.
    ///
    /// What the slot keeps until it is refilled (coverage, filed segments) is charged to
    /// `budget` as it grows; coverage after the fill, which writes at most the item's few
    /// bands: an overshoot of at most their cells before a refusal.
    ///
    /// With a clip (the render's clips and the index of the item's), the item takes the
    /// general route and is covered at once, then intersected with the clip's coverage
    /// ([`Clips::clip_item`]).
    ///
    /// An aliased item ([`Shape::antialias`] `false`) takes the general route with its
    /// outline replaced by the pixel-centre staircase ([`staircase`]), covered at once by
    /// the point engine whatever the render's engine: 0/1 per pixel even for filters that
    /// reach past the pixel, and for the box-filter engines the very value they would give
    /// the staircase. A clip still cuts the staircase exactly.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        (shape, transform): (&Shape, DAffine2),
        clip: Option<(&Clips, u32)>,
        scratch: &mut Scratch,
        bands: &Bands,
        options: &RenderOptions,
        file_large: bool,
        budget: &Budget,
    ) -> Result<()> {
        let tolerance = options.tolerance;
        budget.release(self.shading.bytes());
        self.shading = Shading::None;
        self.held = Held::Nothing;
        self.shading = Shading::new(&shape.paint, transform, options.color_space, budget)?;
        let engine = &mut *scratch.engine;
        let (width, height) = (scratch.edges.width(), scratch.edges.height());
        if let Some(primitive) = Primitive::recognise(&shape.path, &shape.style, transform)
            .filter(|p| clip.is_none() && shape.antialias && engine.claims(p.kind()))
        {
            let (lo, hi) = primitive_y_range(&primitive);
            self.bands = bands.reached(lo, hi);
            let region = PrimitiveRegion {
                primitive,
                width,
                height,
                rows: bands.rows_of_all(&self.bands),
            };
            return self.keep_coverage(budget, engine, |e, out| e.fill_primitive(&region, out));
        }
        let canvas = DVec2::new(width as f64, height as f64);
        let outline = outline(&shape.path, &shape.style, transform, tolerance, canvas);
        let edges = &mut scratch.edges;
        edges.reset(width, height);
        outline.flatten_into(tolerance, edges);
        if let Some(refusal) = edges.take_refusal() {
            self.clear();
            return Err(refusal);
        }
        let engine: &mut dyn CoverageEngine = match shape.antialias {
            true => engine,
            false => {
                if let Err(refusal) = staircase(edges, outline.rule, budget) {
                    self.clear();
                    return Err(refusal);
                }
                &mut scratch.point
            }
        };
        self.rule = outline.rule;
        let Some(extent) = edges.y_range() else {
            self.clear();
            return Ok(());
        };
        self.bands = bands.reached(extent.0, extent.1);
        let files = clip.is_none() && file_large && shape.antialias;
        if files && Prepared::files(self.bands.len(), edges.lines().len()) {
            return self.file_by_band(edges.lines(), extent, bands, budget);
        }
        let rows = bands.rows_of_all(&self.bands);
        let region = FillRegion::part(
            edges.lines(),
            Some(extent),
            width,
            height,
            self.rule,
            rows.clone(),
        );
        self.keep_coverage(budget, engine, |e, out| e.fill(&region, out))?;
        if let Some((clips, c)) = clip {
            let item = (edges.lines(), self.rule);
            let clipped =
                clips.clip_item(c, &mut self.early, item, rows, &mut scratch.clip, budget);
            if let Err(refusal) = clipped {
                self.clear();
                return Err(refusal);
            }
        }
        Ok(())
    }

    /// Keep the coverage `fill` makes with `engine`, charging its buffers' growth to
    /// `budget`; the engine's own refusal (see [`CoverageEngine::take_refusal`]) fails it.
    fn keep_coverage(
        &mut self,
        budget: &Budget,
        engine: &mut dyn CoverageEngine,
        fill: impl FnOnce(&mut dyn CoverageEngine, &mut Coverage),
    ) -> Result<()> {
        let held = |c: &Coverage| {
            c.cells.capacity() * size_of::<crate::Cell>()
                + c.spans.capacity() * size_of::<crate::Span>()
        };
        let before = held(&self.early);
        fill(&mut *engine, &mut self.early);
        if let Some(refusal) = engine.take_refusal() {
            self.clear();
            return Err(refusal);
        }
        // Each band's compositor finds its rows by binary search.
        self.early.sort_by_row();
        let after = held(&self.early);
        if after > before {
            if let Err(refusal) =
                budget.charge("coverage kept for the bands", (after - before) as u64)
            {
                self.clear();
                return Err(refusal);
            }
        }
        self.held = Held::Coverage;
        Ok(())
    }

    /// File `lines` by band (counting sort: one pass to count, one to place).
    fn file_by_band(
        &mut self,
        lines: &[Line],
        extent: (f64, f64),
        bands: &Bands,
        budget: &Budget,
    ) -> Result<()> {
        let all = self.bands.clone();
        let reach = |l: &Line| bands.reached(l.p0.y.min(l.p1.y), l.p0.y.max(l.p1.y));
        let starts = &mut self.starts;
        starts.clear();
        starts.resize(all.len() + 1, 0);
        for l in lines {
            for b in reach(l) {
                starts[(b - all.start) as usize + 1] += 1;
            }
        }
        for i in 1..starts.len() {
            starts[i] += starts[i - 1];
        }
        let filed = starts[all.len()] as usize;
        if filed > self.filed.capacity() {
            let more = filed - self.filed.len();
            let bytes = (filed - self.filed.capacity()) * size_of::<Line>();
            if let Err(refusal) = budget.charge("the segments filed by band", bytes as u64) {
                self.clear();
                return Err(refusal);
            }
            self.filed.reserve_exact(more);
        }
        // Place each segment at its band's next free slot, counting in `starts[i]` (which
        // ends at band i + 1's start), then shift back.
        self.filed.clear();
        self.filed
            .resize(filed, Line::new(DVec2::ZERO, DVec2::ZERO));
        for l in lines {
            for b in reach(l) {
                let slot = &mut starts[(b - all.start) as usize];
                self.filed[*slot as usize] = *l;
                *slot += 1;
            }
        }
        starts.rotate_right(1);
        starts[0] = 0;
        self.held = Held::Filed { extent };
        Ok(())
    }

    /// The item's coverage in band `b` (one it reaches, see [`Prepared::bands`]) from its
    /// filed segments, into `out`; nothing unless it holds filed segments (when it holds
    /// coverage, [`Prepared::covered`] gives that). Engines give the same value to a pixel
    /// whatever rows they are asked for, so this gives what one call for all bands would.
    /// The engine's refusal (see [`CoverageEngine::take_refusal`]) is the error.
    pub fn band_coverage(
        &self,
        b: u32,
        bands: &Bands,
        width: u32,
        engine: &mut dyn CoverageEngine,
        out: &mut Coverage,
    ) -> Result<()> {
        let Held::Filed { extent } = self.held else {
            out.clear();
            return Ok(());
        };
        let i = (b - self.bands.start) as usize;
        let lines = &self.filed[self.starts[i] as usize..self.starts[i + 1] as usize];
        let rows = bands.rows_of(b);
        engine.fill(
            &FillRegion::part(lines, Some(extent), width, bands.height, self.rule, rows),
            out,
        );
        out.sort_by_row();
        engine.take_refusal().map_or(Ok(()), Err)
    }
}

impl Prepared {
    /// Whether an item reaching `bands` bands with `segments` segments is filed by band
    /// when items are prepared in parallel: when it is big enough for one thread covering
    /// it alone to hold up the others, and reaches enough bands to share out. Smaller
    /// items cost less covered at once than counted and copied into bands.
    fn files(bands: usize, segments: usize) -> bool {
        bands > 3 && segments >= 4096
    }
}

/// The y extent of a primitive, in device pixels.
fn primitive_y_range(p: &Primitive) -> (f64, f64) {
    match *p {
        Primitive::Rect { min, max } => (min.y, max.y),
        Primitive::Circle { center, outer, .. } => (center.y - outer, center.y + outer),
        Primitive::Line { p0, p1, width, .. } => {
            // A square cap reaches √2·w/2 from an end point.
            let reach = width * std::f64::consts::FRAC_1_SQRT_2;
            (p0.y.min(p1.y) - reach, p0.y.max(p1.y) + reach)
        }
    }
}
