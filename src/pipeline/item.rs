//! One draw item made ready for the bands: a primitive its engine claims, or its clipped
//! segments filed by band.

use super::display_list::outline;
use crate::budget::Budget;
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, FillRegion, PrimitiveRegion};
use crate::geometry::{flatten, FillRule, Line, Primitive};
use crate::scene::{Color, Shape};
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

/// What an item draws with.
#[derive(Debug)]
enum Geometry {
    /// Nothing: the slot holds no item.
    Nothing,
    /// A primitive the engine claims.
    Primitive(Primitive),
    /// The clipped segments in `Prepared::edges`, one list for every band it reaches.
    Lines,
    /// The clipped segments filed by band: those of band `bands.start + i` are
    /// `filed[starts[i]..starts[i + 1]]` (in path order; a segment reaching several bands is
    /// in each).
    Filed,
}

/// A draw item ready to be rasterised band by band. It is a slot: the pipeline keeps one per
/// item of a chunk and refills it for the next chunk, so its buffers are allocated once and
/// reused, never freed and faulted in again per item.
#[derive(Debug)]
pub(crate) struct Prepared {
    geometry: Geometry,
    rule: FillRule,
    pub color: Color,
    /// The bands it can write to.
    pub bands: Range<u32>,
    /// The item's clipped segments.
    edges: Edges,
    /// Segments filed by band, and where each band's begin (see [`Geometry::Filed`]).
    filed: Vec<Line>,
    starts: Vec<u32>,
    /// The coverage of all its bands, when made at once ([`Prepared::cover`]).
    early: Coverage,
    covered: bool,
}

impl Prepared {
    /// An empty slot for items on a `width × height` canvas, whose buffers are charged to
    /// `budget`.
    pub fn new(width: u32, height: u32, budget: &Arc<Budget>) -> Prepared {
        Prepared {
            geometry: Geometry::Nothing,
            rule: FillRule::NonZero,
            color: Color::BLACK,
            bands: 0..0,
            edges: Edges::with_budget(width, height, budget.clone()),
            filed: Vec::new(),
            starts: Vec::new(),
            early: Coverage::default(),
            covered: false,
        }
    }

    /// Hold no item.
    pub fn clear(&mut self) {
        self.geometry = Geometry::Nothing;
        self.bands = 0..0;
        self.covered = false;
    }

    /// Make the coverage of every band the item reaches now, in one call, when its
    /// segments allow it ([`Prepared::fills_bands_at_once`]); [`Prepared::covered`] then
    /// gives it. Done while items are prepared in parallel, this moves the engine's work
    /// for small items out of the bands, where a chunk of text lines would keep a few
    /// bands busy and the other threads idle.
    ///
    /// The coverage is kept until the slot is refilled, so its growth is charged to
    /// `budget` (after the fill, which writes at most the item's few bands: an overshoot of
    /// at most their cells before a refusal).
    pub fn cover(
        &mut self,
        bands: &Bands,
        width: u32,
        engine: &mut dyn CoverageEngine,
        budget: &Budget,
    ) -> Result<()> {
        if matches!(self.geometry, Geometry::Nothing) || !self.fills_bands_at_once() {
            return Ok(());
        }
        let held = |c: &Coverage| {
            c.cells.capacity() * size_of::<crate::Cell>()
                + c.spans.capacity() * size_of::<crate::Span>()
        };
        let mut out = std::mem::take(&mut self.early);
        let before = held(&out);
        self.coverage(self.bands.clone(), bands, width, engine, &mut out);
        let after = held(&out);
        self.early = out;
        if after > before {
            if let Err(refusal) =
                budget.charge("coverage kept for the bands", (after - before) as u64)
            {
                self.clear();
                return Err(refusal);
            }
        }
        self.covered = true;
        Ok(())
    }

    /// The coverage made by [`Prepared::cover`], if it was.
    pub fn covered(&self) -> Option<&Coverage> {
        self.covered.then_some(&self.early)
    }

    /// Outline, flatten, clip and file `shape` by band — or keep it whole as a primitive
    /// when `engine` claims it.
    pub fn prepare(
        &mut self,
        shape: &Shape,
        transform: DAffine2,
        engine: &dyn CoverageEngine,
        bands: &Bands,
        tolerance: f64,
        budget: &Budget,
    ) -> Result<()> {
        self.color = shape.color;
        self.covered = false;
        if let Some(primitive) = Primitive::recognise(&shape.path, &shape.style, transform)
            .filter(|p| engine.claims(p.kind()))
        {
            let (lo, hi) = primitive_y_range(&primitive);
            self.geometry = Geometry::Primitive(primitive);
            self.rule = FillRule::NonZero;
            self.bands = bands.reached(lo, hi);
            return Ok(());
        }
        let (w, h) = (self.edges.width(), self.edges.height());
        let canvas = DVec2::new(w as f64, h as f64);
        let outline = outline(&shape.path, &shape.style, transform, tolerance, canvas);
        self.edges.reset(w, h);
        flatten(&outline.path, tolerance, &mut self.edges);
        if let Some(refusal) = self.edges.take_refusal() {
            self.clear();
            return Err(refusal);
        }
        self.rule = outline.rule;
        self.file_by_band(bands, budget)
    }

    /// Find the bands the segments reach and, when they are many, file the segments by
    /// band (counting sort: one pass to count, one to place).
    fn file_by_band(&mut self, bands: &Bands, budget: &Budget) -> Result<()> {
        let Some((lo, hi)) = self.edges.y_range() else {
            self.clear();
            return Ok(());
        };
        let all = bands.reached(lo, hi);
        self.bands = all.clone();
        if all.len() <= UNFILED_BANDS {
            self.geometry = Geometry::Lines;
            return Ok(());
        }
        let lines = self.edges.lines();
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
        self.filed.resize(
            starts[all.len()] as usize,
            Line::new(DVec2::ZERO, DVec2::ZERO),
        );
        for l in lines {
            for b in reach(l) {
                let slot = &mut starts[(b - all.start) as usize];
                self.filed[*slot as usize] = *l;
                *slot += 1;
            }
        }
        starts.rotate_right(1);
        starts[0] = 0;
        self.geometry = Geometry::Filed;
        Ok(())
    }

    /// Whether one call of [`Prepared::coverage`] can cover several of its bands (its
    /// segments are not filed by band).
    pub fn fills_bands_at_once(&self) -> bool {
        !matches!(self.geometry, Geometry::Filed)
    }

    /// The item's coverage in the bands `reach` (within those it reaches; a single band
    /// unless [`Prepared::fills_bands_at_once`]), into `out`. Engines give the same value to
    /// a pixel whatever rows they are asked for, so one call for several bands gives what a
    /// call per band would.
    pub fn coverage(
        &self,
        reach: Range<u32>,
        bands: &Bands,
        width: u32,
        engine: &mut dyn CoverageEngine,
        out: &mut Coverage,
    ) {
        let b = reach.start;
        let rows = b * bands.rows..bands.rows_of(reach.end - 1).end;
        let height = bands.height;
        let lines = match &self.geometry {
            Geometry::Nothing => {
                out.clear();
                return;
            }
            Geometry::Primitive(primitive) => {
                let region = PrimitiveRegion {
                    primitive: *primitive,
                    width,
                    height,
                    rows,
                };
                engine.fill_primitive(&region, out);
                return;
            }
            Geometry::Lines => self.edges.lines(),
            Geometry::Filed => {
                debug_assert_eq!(reach.len(), 1, "filed segments are read one band at a time");
                let i = (b - self.bands.start) as usize;
                &self.filed[self.starts[i] as usize..self.starts[i + 1] as usize]
            }
        };
        let extent = self.edges.y_range();
        engine.fill(
            &FillRegion::part(lines, extent, width, height, self.rule, rows),
            out,
        );
    }
}

/// Items reaching at most this many bands keep one list of segments for all of them: each
/// band's engine passes over the segments outside its rows (a comparison or two each), which
/// costs less than counting and copying them into bands.
const UNFILED_BANDS: usize = 3;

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
