//! Coverage engines: from the clipped edges of one fill region to sparse coverage.
//!
//! Every engine implements [`CoverageEngine`]; a new engine is one new file here. Engines
//! write [`Coverage`]: partial cells as values and interior runs as spans, so the work that
//! follows (compositing) is proportional to the edges and spans, never to the canvas.

mod exact;
mod point;
mod supersample;

pub use exact::ExactEngine;
pub use point::PointEngine;
pub use supersample::{Filter, Pattern, SupersampleEngine};

use crate::edges::Edges;
use crate::scene::{ElementKind, FillRule};
use glam::DAffine2;

/// One region to fill: its device-space edges, the fill rule, and what it came from.
#[derive(Clone, Copy, Debug)]
pub struct FillRegion<'a> {
    pub edges: &'a Edges,
    pub rule: FillRule,
    /// The element kind, with parameters in user units (engines with closed forms use it).
    pub kind: ElementKind,
    /// User space to device pixels.
    pub transform: DAffine2,
}

/// A pixel with partial coverage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    pub x: u32,
    pub y: u32,
    /// Filtered coverage in [0, 1].
    pub value: f32,
}

/// A run of pixels `x0..x1` in row `y` with one coverage value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub x0: u32,
    pub x1: u32,
    pub y: u32,
    pub value: f32,
}

/// Sparse coverage of one region. A pixel appears at most once, in a cell or in a span;
/// pixels in neither have coverage 0.
#[derive(Clone, Debug, Default)]
pub struct Coverage {
    pub cells: Vec<Cell>,
    pub spans: Vec<Span>,
}

impl Coverage {
    /// Forget all cells and spans, keeping the allocations.
    pub fn clear(&mut self) {
        self.cells.clear();
        self.spans.clear();
    }

    /// The coverage as a dense row-major `width × height` array (for tests and metrics).
    pub fn to_dense(&self, width: u32, height: u32) -> Vec<f64> {
        let mut out = vec![0.0; width as usize * height as usize];
        let at = |x: u32, y: u32| y as usize * width as usize + x as usize;
        for c in &self.cells {
            out[at(c.x, c.y)] = c.value as f64;
        }
        for s in &self.spans {
            for x in s.x0..s.x1 {
                out[at(x, s.y)] = s.value as f64;
            }
        }
        out
    }

    /// The sum of coverage over all pixels: the filtered area in px².
    pub fn total(&self) -> f64 {
        let cells: f64 = self.cells.iter().map(|c| c.value as f64).sum();
        let spans: f64 = self
            .spans
            .iter()
            .map(|s| s.value as f64 * (s.x1 - s.x0) as f64)
            .sum();
        cells + spans
    }
}

/// A coverage engine: computes the filtered coverage of fill regions.
pub trait CoverageEngine: Send {
    /// The method name as the command line spells it.
    fn name(&self) -> String;

    /// Replace `out` with the coverage of `region`.
    fn fill(&mut self, region: &FillRegion<'_>, out: &mut Coverage);

    /// Whether each pixel row's coverage depends on that row's edges alone (box-filter
    /// engines), so a region may be rasterised in horizontal bands.
    fn rows_independent(&self) -> bool {
        false
    }
}
