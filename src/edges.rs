//! Edges stage: the line segments of one fill region in device pixels, clipped to the canvas.
//!
//! Clipping keeps the winding of everything inside the canvas unchanged:
//! - parts above `y = 0` or below `y = height` are dropped (they cover no pixel row);
//! - parts right of `x = width` are dropped (winding is carried left to right, so they touch
//!   no pixel of the canvas);
//! - parts left of `x = 0` are projected onto the line `x = 0`: a vertical edge there carries
//!   the same winding into every pixel to its right as the original did.
//!
//! Split points are computed from the segment's own end points (never by stepping), and a
//! split on a boundary lands exactly on it, so the pieces of one segment join without gaps.

use crate::budget::Budget;
use crate::geometry::{x_at, y_at};
pub use crate::geometry::{Line, LineSink};
use crate::Error;
use glam::DVec2;
use std::sync::Arc;

/// Beyond this coordinate magnitude (px) a segment is halved before it is clipped: f64's step
/// there is 1.5e-8 px.
const FAR: f64 = (1u64 << 26) as f64;

impl LineSink for Edges {
    /// Clip and keep.
    fn push_line(&mut self, line: Line) {
        self.push(line);
    }

    fn clip_rect(&self) -> Option<(DVec2, DVec2)> {
        Some((
            DVec2::ZERO,
            DVec2::new(self.width as f64, self.height as f64),
        ))
    }
}

/// The clipped edges of one fill region on a `width × height` canvas.
///
/// With a budget ([`Edges::with_budget`]) the list of segments grows only as far as the
/// budget allows: each growth of its allocation (doubling, from 64 segments) is charged
/// first; once refused, further segments are dropped and [`Edges::take_refusal`] returns the
/// error. The segments kept so far stay valid (the caller abandons them).
#[derive(Clone, Debug, Default)]
pub struct Edges {
    width: u32,
    height: u32,
    lines: Vec<Line>,
    /// The y extent of `lines`, kept as they are pushed.
    y_min: f64,
    y_max: f64,
    budget: Option<Arc<Budget>>,
    refusal: Option<Error>,
}

impl Edges {
    /// No edges, for a canvas of the given size.
    pub fn new(width: u32, height: u32) -> Self {
        Edges {
            width,
            height,
            lines: Vec::new(),
            y_min: f64::INFINITY,
            y_max: f64::NEG_INFINITY,
            budget: None,
            refusal: None,
        }
    }

    /// No edges, for a canvas of the given size, whose list of segments is charged to
    /// `budget` as it grows.
    pub fn with_budget(width: u32, height: u32, budget: Arc<Budget>) -> Self {
        Edges {
            budget: Some(budget),
            ..Edges::new(width, height)
        }
    }

    /// The budget's refusal, if a segment was dropped because the list could not grow.
    pub fn take_refusal(&mut self) -> Option<Error> {
        self.refusal.take()
    }

    /// Remove every edge and set the canvas size, keeping the allocation.
    pub fn reset(&mut self, width: u32, height: u32) {
        self.width = width;
        self.height = height;
        self.lines.clear();
        self.y_min = f64::INFINITY;
        self.y_max = f64::NEG_INFINITY;
        self.refusal = None;
    }

    /// The smallest and largest y of any segment, or `None` when there are none.
    pub fn y_range(&self) -> Option<(f64, f64)> {
        (!self.lines.is_empty()).then_some((self.y_min, self.y_max))
    }

    /// Append a segment that lies inside the canvas.
    #[inline]
    fn keep(&mut self, line: Line) {
        if self.lines.len() == self.lines.capacity() && !self.grow() {
            return;
        }
        // Both ends are finite here: plain comparisons, no NaN handling.
        for y in [line.p0.y, line.p1.y] {
            if y < self.y_min {
                self.y_min = y;
            }
            if y > self.y_max {
                self.y_max = y;
            }
        }
        self.lines.push(line);
    }

    /// Make room for more segments (double, at least 64), charging the budget first.
    /// Returns whether there is room.
    #[cold]
    fn grow(&mut self) -> bool {
        if self.refusal.is_some() {
            return false;
        }
        let more = self.lines.capacity().max(64);
        if let Some(budget) = &self.budget {
            let bytes = (more * size_of::<Line>()) as u64;
            if let Err(refusal) = budget.charge("the flattened segments", bytes) {
                self.refusal = Some(refusal);
                return false;
            }
        }
        self.lines.reserve_exact(more);
        true
    }

    /// Canvas width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Canvas height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The clipped segments, in path order. Every point lies in `[0, width] × [0, height]`.
    pub fn lines(&self) -> &[Line] {
        &self.lines
    }

    /// Whether there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Clip `line` to the canvas and append what is left. Non-finite segments are dropped.
    #[inline]
    pub fn push(&mut self, line: Line) {
        // The common case first: both ends on a canvas no wider than FAR, so near.
        if self.width as f64 <= FAR && self.height as f64 <= FAR && self.keep_inside(line) {
            return;
        }
        let far = line.p0.abs().max(line.p1.abs()).max_element();
        if far > FAR && far.is_finite() {
            self.push_far(line, 0);
            return;
        }
        self.push_near(line);
    }

    /// A segment with an end point far from the canvas: interpolating its crossing with a
    /// canvas side would lose the side's position in the rounding of the far coordinate
    /// (16 − 3e38 is −3e38). Halve it until its pieces near the canvas are short: each
    /// midpoint is rounded relative to its own size, so pieces near the canvas stay accurate
    /// to f64's step there. Pieces that cannot reach the canvas are clipped as they are.
    fn push_far(&mut self, line: Line, depth: u32) {
        let far = line.p0.abs().max(line.p1.abs()).max_element();
        let (lo, hi) = (line.p0.min(line.p1), line.p0.max(line.p1));
        let (w, h) = (self.width as f64, self.height as f64);
        let apart = hi.x < 0.0 || lo.x > w || hi.y < 0.0 || lo.y > h;
        if far <= FAR || apart || depth >= 2100 {
            self.push_near(line);
            return;
        }
        let mid = 0.5 * line.p0 + 0.5 * line.p1;
        self.push_far(Line::new(line.p0, mid), depth + 1);
        self.push_far(Line::new(mid, line.p1), depth + 1);
    }

    /// Keep `line` if both its ends are on the canvas (which also means finite), unless it is
    /// a point or lies along the bottom side (it touches no pixel); false, doing nothing, if
    /// an end is off the canvas.
    #[inline]
    fn keep_inside(&mut self, line: Line) -> bool {
        let Line { p0, p1 } = line;
        let (w, h) = (self.width as f64, self.height as f64);
        let inside = |p: DVec2| p.x >= 0.0 && p.x <= w && p.y >= 0.0 && p.y <= h;
        if !(inside(p0) && inside(p1)) {
            return false;
        }
        if p0 != p1 && !(p0.y == h && p1.y == h) {
            self.keep(line);
        }
        true
    }

    /// [`Edges::push`] for segments whose coordinates are all moderate.
    fn push_near(&mut self, line: Line) {
        if self.keep_inside(line) {
            return;
        }
        let Line { p0, p1 } = line;
        let (w, h) = (self.width as f64, self.height as f64);
        if !p0.is_finite() || !p1.is_finite() {
            return;
        }
        // Clip in y: keep [0, h].
        let (lo, hi) = (p0.y.min(p1.y), p0.y.max(p1.y));
        if hi < 0.0 || lo > h || (lo == hi && (lo == h)) {
            return;
        }
        let mut a = p0;
        let mut b = p1;
        if p0.y != p1.y {
            if a.y < 0.0 {
                a = DVec2::new(x_at(line.p0, line.p1, 0.0), 0.0);
            } else if a.y > h {
                a = DVec2::new(x_at(line.p0, line.p1, h), h);
            }
            if b.y < 0.0 {
                b = DVec2::new(x_at(line.p0, line.p1, 0.0), 0.0);
            } else if b.y > h {
                b = DVec2::new(x_at(line.p0, line.p1, h), h);
            }
        }
        self.push_x_clipped(Line::new(a, b), w);
    }

    /// Second half of clipping: split at `x = 0` and `x = w`, project the left part, drop the
    /// right part.
    fn push_x_clipped(&mut self, line: Line, w: f64) {
        let Line { p0, p1 } = line;
        if p0 == p1 {
            return;
        }
        // Cut points along the direction of travel, each with its x exact.
        let mut cuts: [Option<DVec2>; 2] = [None, None];
        let mut n = 0;
        let mut crossings = [0.0, w];
        if p1.x < p0.x {
            crossings.swap(0, 1);
        }
        for x in crossings {
            if (p0.x - x) * (p1.x - x) < 0.0 {
                cuts[n] = Some(DVec2::new(x, y_at(line.p0, line.p1, x)));
                n += 1;
            }
        }
        let mut start = p0;
        for end in cuts.into_iter().flatten().chain(std::iter::once(p1)) {
            self.push_piece(start, end, w);
            start = end;
        }
    }

    /// A piece that lies entirely on one side of `x = 0` and of `x = w`.
    fn push_piece(&mut self, a: DVec2, b: DVec2, w: f64) {
        if a == b {
            return;
        }
        let mid = 0.5 * (a.x + b.x);
        if mid > w {
            return;
        }
        if mid < 0.0 {
            // Left of the canvas: only its vertical extent matters.
            if a.y != b.y {
                self.keep(Line::new(DVec2::new(0.0, a.y), DVec2::new(0.0, b.y)));
            }
            return;
        }
        self.keep(Line::new(a, b));
    }
}
