//! Paths in f64: lines, quadratic and cubic Béziers, in contours that may be open or closed.
//!
//! Coordinates are in the path's own space (SVG user units or device pixels); an affine
//! transform maps Béziers exactly onto Béziers, so [`Path::transformed`] loses nothing but
//! f64 rounding (relative 2⁻⁵³ of the coordinate).
//!
//! The elements are shared between clones (copy on write): a scene that draws one path many
//! times — every instance of an SVG `use` — holds it once.

use glam::{DAffine2, DVec2};
use std::sync::Arc;

/// One drawing command of a [`Path`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathEl {
    /// Start a new contour at the point.
    MoveTo(DVec2),
    /// Straight line from the current point.
    LineTo(DVec2),
    /// Quadratic Bézier: control point, end point.
    QuadTo(DVec2, DVec2),
    /// Cubic Bézier: two control points, end point.
    CubicTo(DVec2, DVec2, DVec2),
    /// Close the contour with a line back to its start.
    Close,
}

/// A sequence of contours. Fills close every contour implicitly. Cloning is O(1): clones
/// share their elements until one of them is changed. Each element takes
/// `size_of::<PathEl>()` (56) bytes.
///
/// ```
/// use prefilter::Path;
/// let mut p = Path::new();
/// p.move_to(1.0, 1.0).line_to(9.0, 1.0).quad_to(9.0, 9.0, 1.0, 9.0).close();
/// assert_eq!(p.elements().len(), 4);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Path {
    els: Arc<Vec<PathEl>>,
}

impl Path {
    /// An empty path.
    pub fn new() -> Self {
        Self::default()
    }

    /// A path of these elements, in order (no copy).
    pub fn from_elements(els: Vec<PathEl>) -> Self {
        Path { els: Arc::new(els) }
    }

    /// The commands, in order.
    pub fn elements(&self) -> &[PathEl] {
        &self.els
    }

    /// Whether `self` and `other` share their elements (clones do until one is changed).
    pub fn shares_elements_with(&self, other: &Path) -> bool {
        Arc::ptr_eq(&self.els, &other.els)
    }

    /// Whether the path has no drawing command.
    pub fn is_empty(&self) -> bool {
        self.els.is_empty()
    }

    /// Append a raw element.
    pub fn push(&mut self, el: PathEl) -> &mut Self {
        Arc::make_mut(&mut self.els).push(el);
        self
    }

    /// Start a contour.
    pub fn move_to(&mut self, x: f64, y: f64) -> &mut Self {
        self.push(PathEl::MoveTo(DVec2::new(x, y)))
    }

    /// Line to a point.
    pub fn line_to(&mut self, x: f64, y: f64) -> &mut Self {
        self.push(PathEl::LineTo(DVec2::new(x, y)))
    }

    /// Quadratic Bézier to `(x, y)` with control point `(cx, cy)`.
    pub fn quad_to(&mut self, cx: f64, cy: f64, x: f64, y: f64) -> &mut Self {
        self.push(PathEl::QuadTo(DVec2::new(cx, cy), DVec2::new(x, y)))
    }

    /// Cubic Bézier to `(x, y)` with control points `(c1x, c1y)`, `(c2x, c2y)`.
    pub fn cubic_to(
        &mut self,
        c1x: f64,
        c1y: f64,
        c2x: f64,
        c2y: f64,
        x: f64,
        y: f64,
    ) -> &mut Self {
        self.push(PathEl::CubicTo(
            DVec2::new(c1x, c1y),
            DVec2::new(c2x, c2y),
            DVec2::new(x, y),
        ))
    }

    /// Close the current contour.
    pub fn close(&mut self) -> &mut Self {
        self.push(PathEl::Close)
    }

    /// An axis-aligned rectangle, clockwise in y-down coordinates.
    pub fn rect(x: f64, y: f64, w: f64, h: f64) -> Self {
        let mut p = Path::new();
        p.move_to(x, y)
            .line_to(x + w, y)
            .line_to(x + w, y + h)
            .line_to(x, y + h)
            .close();
        p
    }

    /// A rectangle with elliptical corners of radii `rx`, `ry` (clamped to half the sides,
    /// as SVG does), clockwise in y-down coordinates. Each corner is a quarter ellipse of four
    /// cubic arcs (radial error below 1e-7 of the radius, as [`Path::ellipse`]).
    pub fn rounded_rect(x: f64, y: f64, w: f64, h: f64, rx: f64, ry: f64) -> Self {
        let rx = rx.clamp(0.0, w / 2.0);
        let ry = ry.clamp(0.0, h / 2.0);
        if rx == 0.0 || ry == 0.0 {
            return Self::rect(x, y, w, h);
        }
        let (r, b) = (x + w, y + h);
        let mut p = Path::new();
        p.move_to(x + rx, y).line_to(r - rx, y);
        p.elliptic_arc(DVec2::new(r - rx, y + ry), rx, ry, 12, 4);
        p.line_to(r, b - ry);
        p.elliptic_arc(DVec2::new(r - rx, b - ry), rx, ry, 0, 4);
        p.line_to(x + rx, b);
        p.elliptic_arc(DVec2::new(x + rx, b - ry), rx, ry, 4, 4);
        p.line_to(x, y + ry);
        p.elliptic_arc(DVec2::new(x + rx, y + ry), rx, ry, 8, 4);
        p.close();
        p
    }

    /// An ellipse centred at `(cx, cy)`, clockwise in y-down coordinates, as 16 cubic arcs of
    /// 22.5° each; the radial error is below 1e-7 of the radius, far below any flattening
    /// tolerance in use.
    pub fn ellipse(cx: f64, cy: f64, rx: f64, ry: f64) -> Self {
        let mut p = Path::new();
        p.move_to(cx + rx, cy);
        p.elliptic_arc(DVec2::new(cx, cy), rx, ry, 0, 16);
        p.close();
        p
    }

    /// Append `arcs` cubic arcs of 22.5° each along the axis-aligned ellipse about `center`,
    /// from the direction `start` (in steps of 22.5°, y down) onwards; the current point must
    /// be there. Each arc uses the control distance 4/3·tan(θ/4).
    fn elliptic_arc(&mut self, center: DVec2, rx: f64, ry: f64, start: usize, arcs: usize) {
        let step = std::f64::consts::FRAC_PI_8;
        let k = 4.0 / 3.0 * (step / 4.0).tan();
        let map = |u: DVec2| center + DVec2::new(rx * u.x, ry * u.y);
        for i in start..start + arcs {
            let (u0, u1) = (unit_direction(i), unit_direction(i + 1));
            let t0 = DVec2::new(-u0.y, u0.x);
            let t1 = DVec2::new(-u1.y, u1.x);
            self.push(PathEl::CubicTo(map(u0 + k * t0), map(u1 - k * t1), map(u1)));
        }
    }

    /// A circle: see [`Path::ellipse`].
    pub fn circle(cx: f64, cy: f64, r: f64) -> Self {
        Self::ellipse(cx, cy, r, r)
    }

    /// The path with every point mapped through `t` (exact for Béziers).
    pub fn transformed(&self, t: &DAffine2) -> Path {
        let m = |p: DVec2| t.transform_point2(p);
        let els = self
            .els
            .iter()
            .map(|el| match *el {
                PathEl::MoveTo(p) => PathEl::MoveTo(m(p)),
                PathEl::LineTo(p) => PathEl::LineTo(m(p)),
                PathEl::QuadTo(c, p) => PathEl::QuadTo(m(c), m(p)),
                PathEl::CubicTo(c1, c2, p) => PathEl::CubicTo(m(c1), m(c2), m(p)),
                PathEl::Close => PathEl::Close,
            })
            .collect();
        Path::from_elements(els)
    }

    /// Whether every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.points().all(|p| p.is_finite())
    }

    /// Every point of the path, control points included.
    pub fn points(&self) -> impl Iterator<Item = DVec2> + '_ {
        self.els.iter().flat_map(|el| {
            let pts: [Option<DVec2>; 3] = match *el {
                PathEl::MoveTo(p) | PathEl::LineTo(p) => [Some(p), None, None],
                PathEl::QuadTo(c, p) => [Some(c), Some(p), None],
                PathEl::CubicTo(c1, c2, p) => [Some(c1), Some(c2), Some(p)],
                PathEl::Close => [None, None, None],
            };
            pts.into_iter().flatten()
        })
    }

    /// Bounding box of all points (control points included, so it contains the curve):
    /// `(min, max)`, or `None` for an empty path.
    pub fn bounds(&self) -> Option<(DVec2, DVec2)> {
        let mut it = self.points();
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }
}

/// The unit vector at `k` · 22.5° (y down), exact at quarter turns and mirror-symmetric, so
/// an ellipse's extreme points land exactly on its axes (a rounded sin π of 1.2e-16 would put
/// the leftmost point of a circle of radius 1e30 at y = 1.2e14).
fn unit_direction(k: usize) -> DVec2 {
    const C: [f64; 5] = [
        1.0,
        0.923_879_532_511_286_7,
        std::f64::consts::FRAC_1_SQRT_2,
        0.382_683_432_365_089_8,
        0.0,
    ];
    let k = k % 16;
    let (q, r) = (k / 4, k % 4);
    let (c, s) = (C[r], C[4 - r]);
    match q {
        0 => DVec2::new(c, s),
        1 => DVec2::new(-s, c),
        2 => DVec2::new(-c, -s),
        _ => DVec2::new(s, -c),
    }
}
