//! Flattening: Bézier curves to line segments with lyon_geom, in f64.
//!
//! lyon_geom subdivides each curve so that the polyline stays within `tolerance` of the curve
//! (its parabola-approximation scheme after Raph Levien's "flattening quadratic Béziers").
//! Between a chord and its arc lies a sliver of area about ⅔·d·ℓ for deviation d over
//! length ℓ, so a pixel's coverage changes by about ⅔·d per pixel of arc inside it: ≈ 0.94·d
//! where an arc crosses a pixel (ℓ ≤ √2), up to ≈ 2.1·d for a disc of radius ½ px whose whole
//! perimeter (π px) lies in one pixel.
use super::{Path, PathEl};
use crate::edges::{Line, LineSink};
use glam::DVec2;
use lyon_geom::{point, CubicBezierSegment, LineSegment, QuadraticBezierSegment};

/// Default flattening tolerance in device pixels: 1/1024 px. The curve error of a pixel's
/// coverage stays below 1/(3·255), a third of one 8-bit step: about 1e-3 px² where an arc
/// crosses a pixel, 1.26e-3 at worst for a disc of radius ½ px whose whole perimeter lies in
/// one pixel. The test `flatten_tolerance_keeps_disc_error_below_third_step` measures it on
/// discs of radius 0.5 to 200 px at many sub-pixel offsets against their closed-form pixel
/// areas.
pub const DEFAULT_TOLERANCE: f64 = 1.0 / 1024.0;

/// Append the line segments of `path` to `out` (a `Vec<Line>`, or [`crate::edges::Edges`],
/// which clips them as they come), closing every contour (fill semantics). Segments of zero
/// length are kept out.
pub fn flatten(path: &Path, tolerance: f64, out: &mut impl LineSink) {
    let tolerance = tolerance.max(1e-9);
    let mut start = DVec2::ZERO;
    let mut current = DVec2::ZERO;
    let mut open = false;
    let push = |out: &mut _, a: DVec2, b: DVec2| {
        if a != b {
            LineSink::push_line(out, Line { p0: a, p1: b });
        }
    };
    let pt = |p: DVec2| point(p.x, p.y);
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(p) => {
                if open {
                    push(out, current, start);
                }
                start = p;
                current = p;
                open = true;
            }
            PathEl::LineTo(p) => {
                push(out, current, p);
                current = p;
                open = true;
            }
            PathEl::QuadTo(c, p) => {
                let seg = QuadraticBezierSegment {
                    from: pt(current),
                    ctrl: pt(c),
                    to: pt(p),
                };
                polyline(out, current, p, |mut f| {
                    seg.for_each_flattened(tolerance, &mut f)
                });
                current = p;
                open = true;
            }
            PathEl::CubicTo(c1, c2, p) => {
                let seg = CubicBezierSegment {
                    from: pt(current),
                    ctrl1: pt(c1),
                    ctrl2: pt(c2),
                    to: pt(p),
                };
                polyline(out, current, p, |mut f| {
                    seg.for_each_flattened(tolerance, &mut f)
                });
                current = p;
                open = true;
            }
            PathEl::Close => {
                if open {
                    push(out, current, start);
                }
                current = start;
                open = false;
            }
        }
    }
    if open {
        push(out, current, start);
    }
}

/// Append the chords a lyon_geom flattener yields, from `from` and landing exactly on `to` so
/// the next element joins without a gap.
fn polyline(
    out: &mut impl LineSink,
    from: DVec2,
    to: DVec2,
    flatten: impl FnOnce(&mut dyn FnMut(&LineSegment<f64>)),
) {
    let mut last = from;
    flatten(&mut |l| {
        let b = DVec2::new(l.to.x, l.to.y);
        if b != last {
            out.push_line(Line { p0: last, p1: b });
        }
        last = b;
    });
    if to != last {
        out.push_line(Line { p0: last, p1: to });
    }
}
