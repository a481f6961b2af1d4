//! One draw item made ready for the bands: a primitive its engine claims, or its clipped
//! segments filed by band.

use super::display_list::outline;
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, FillRegion, PrimitiveRegion};
use crate::geometry::{flatten, FillRule, Line, Primitive};
use crate::scene::{Color, Shape};
use glam::{DAffine2, DVec2};
use std::ops::Range;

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
    /// A primitive the engine claims.
    Primitive(Primitive),
    /// Clipped segments, grouped by band: those of band `bands.start + i` are
    /// `lines[starts[i]..starts[i + 1]]` (in path order; a segment reaching several bands is
    /// in each). An item that reaches few bands has one list for all (`starts == [0, n]`).
    Lines {
        lines: Vec<Line>,
        starts: Vec<u32>,
        /// The y extent of all the segments.
        y_extent: Option<(f64, f64)>,
    },
}

/// A draw item ready to be rasterised band by band.
#[derive(Debug)]
pub(crate) struct Prepared {
    geometry: Geometry,
    rule: FillRule,
    pub color: Color,
    /// The bands it can write to.
    pub bands: Range<u32>,
}

impl Prepared {
    /// Outline, flatten, clip and file `shape` by band — or keep it whole as a primitive
    /// when `engine` claims it. `edges` is scratch.
    pub fn new(
        shape: &Shape,
        transform: DAffine2,
        engine: &dyn CoverageEngine,
        bands: &Bands,
        tolerance: f64,
        edges: &mut Edges,
    ) -> Prepared {
        let (w, h) = (edges.width(), edges.height());
        if let Some(primitive) = Primitive::recognise(&shape.path, &shape.style, transform)
            .filter(|p| engine.claims(p.kind()))
        {
            let (lo, hi) = primitive_y_range(&primitive);
            return Prepared {
                geometry: Geometry::Primitive(primitive),
                rule: FillRule::NonZero,
                color: shape.color,
                bands: bands.reached(lo, hi),
            };
        }
        let canvas = DVec2::new(w as f64, h as f64);
        let outline = outline(&shape.path, &shape.style, transform, tolerance, canvas);
        edges.reset(w, h);
        flatten(&outline.path, tolerance, edges);
        let (geometry, reached) = file_by_band(edges, bands);
        Prepared {
            geometry,
            rule: outline.rule,
            color: shape.color,
            bands: reached,
        }
    }

    /// The item's coverage in band `b` (which it reaches), into `out`.
    pub fn coverage(
        &self,
        b: u32,
        bands: &Bands,
        width: u32,
        engine: &mut dyn CoverageEngine,
        out: &mut Coverage,
    ) {
        let rows = bands.rows_of(b);
        match &self.geometry {
            Geometry::Primitive(primitive) => engine.fill_primitive(
                &PrimitiveRegion {
                    primitive: *primitive,
                    width,
                    height: bands.height,
                    rows,
                },
                out,
            ),
            Geometry::Lines {
                lines,
                starts,
                y_extent,
            } => {
                // One list for every band, or one per band.
                let i = if starts.len() == 2 {
                    0
                } else {
                    (b - self.bands.start) as usize
                };
                let lines = &lines[starts[i] as usize..starts[i + 1] as usize];
                let region =
                    FillRegion::part(lines, *y_extent, width, bands.height, self.rule, rows);
                engine.fill(&region, out);
            }
        }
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

/// Items reaching at most this many bands keep one list of segments for all of them: each
/// band's engine passes over the segments outside its rows (a comparison or two each), which
/// costs less than counting and copying them into bands.
const UNFILED_BANDS: usize = 3;

/// Take the segments out of `edges`, grouped by the bands each reaches (counting sort: one
/// pass to count, one to place). Most items reach few bands: their segments are moved as one
/// list, neither copied nor visited.
fn file_by_band(edges: &mut Edges, bands: &Bands) -> (Geometry, Range<u32>) {
    let Some((lo, hi)) = edges.y_range() else {
        let geometry = Geometry::Lines {
            lines: Vec::new(),
            starts: vec![0, 0],
            y_extent: None,
        };
        return (geometry, 0..0);
    };
    let all = bands.reached(lo, hi);
    if all.len() <= UNFILED_BANDS {
        let lines = edges.take_lines();
        let starts = vec![0, lines.len() as u32];
        let y_extent = Some((lo, hi));
        let geometry = Geometry::Lines {
            lines,
            starts,
            y_extent,
        };
        return (geometry, all);
    }
    let lines = edges.lines();
    let reach = |l: &Line| bands.reached(l.p0.y.min(l.p1.y), l.p0.y.max(l.p1.y));
    let mut starts = vec![0u32; all.len() + 1];
    for l in lines {
        for b in reach(l) {
            starts[(b - all.start) as usize + 1] += 1;
        }
    }
    for i in 1..starts.len() {
        starts[i] += starts[i - 1];
    }
    let mut next = starts.clone();
    let mut filed = vec![Line::new(DVec2::ZERO, DVec2::ZERO); starts[all.len()] as usize];
    for l in lines {
        for b in reach(l) {
            let slot = &mut next[(b - all.start) as usize];
            filed[*slot as usize] = *l;
            *slot += 1;
        }
    }
    (
        Geometry::Lines {
            lines: filed,
            starts,
            y_extent: Some((lo, hi)),
        },
        all,
    )
}
