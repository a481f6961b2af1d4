//! Flattening: Bézier curves to line segments with lyon_geom, in f64.
//!
//! lyon_geom subdivides each curve so that the polyline stays within `tolerance` of the curve
//! (its parabola-approximation scheme after Raph Levien's "flattening quadratic Béziers").
//! Between a chord and its arc lies a sliver of area about ⅔·d·ℓ for deviation d over
//! length ℓ, so a pixel's coverage changes by about ⅔·d per pixel of arc inside it: ≈ 0.94·d
//! where an arc crosses a pixel (ℓ ≤ √2), up to ≈ 2.1·d for a disc of radius ½ px whose whole
//! perimeter (π px) lies in one pixel.
use super::{Line, LineSink};
use super::{Path, PathEl};
use glam::{DAffine2, DVec2};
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
    flatten_transformed(path, &DAffine2::IDENTITY, tolerance, out);
}

/// [`flatten`] of `path` mapped through `transform`, without a mapped copy of the path: each
/// point is mapped as it is read (exact for Béziers: the image of a curve under an affine map
/// is the curve of the mapped control points), so the lines are those of
/// `flatten(&path.transformed(transform), …)`, bit for bit.
pub fn flatten_transformed(
    path: &Path,
    transform: &DAffine2,
    tolerance: f64,
    out: &mut impl LineSink,
) {
    let tolerance = tolerance.max(1e-9);
    let m = |p: DVec2| transform.transform_point2(p);
    let mut start = DVec2::ZERO;
    let mut current = DVec2::ZERO;
    let mut open = false;
    let push = |out: &mut _, a: DVec2, b: DVec2| {
        if a != b {
            LineSink::push_line(out, Line { p0: a, p1: b });
        }
    };
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(p) => {
                let p = m(p);
                if open {
                    push(out, current, start);
                }
                start = p;
                current = p;
                open = true;
            }
            PathEl::LineTo(p) => {
                let p = m(p);
                push(out, current, p);
                current = p;
                open = true;
            }
            PathEl::QuadTo(c, p) => {
                let (c, p) = (m(c), m(p));
                curve(out, &[current, c, p], tolerance, 0);
                current = p;
                open = true;
            }
            PathEl::CubicTo(c1, c2, p) => {
                let (c1, c2, p) = (m(c1), m(c2), m(p));
                curve(out, &[current, c1, c2, p], tolerance, 0);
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

/// Flatten one Bézier curve (3 or 4 control points). Where the sink clips to a canvas, parts
/// of the curve whose control points all lie off the canvas become their chord (the loop of a
/// curve and its chord then lies off the canvas too, so no pixel's winding changes), and a
/// curve much larger than the canvas is split in halves first: work stays bounded by the
/// canvas, not by the curve (a control point at 1e16 px would otherwise ask for 1e9 chords).
fn curve(out: &mut impl LineSink, pts: &[DVec2], tolerance: f64, depth: u32) {
    let (first, last) = (pts[0], pts[pts.len() - 1]);
    if !pts.iter().all(|p| p.is_finite()) {
        // Geometry that overflowed has no place on any canvas.
        return;
    }
    if let Some((lo, hi)) = out.clip_rect() {
        let (min, max) = pts[1..]
            .iter()
            .fold((first, first), |(a, b), &p| (a.min(p), b.max(p)));
        if max.x < lo.x || min.x > hi.x || max.y < lo.y || min.y > hi.y {
            if first != last {
                out.push_line(Line {
                    p0: first,
                    p1: last,
                });
            }
            return;
        }
        let size = (max - min).max_element();
        if size > 2.0 * (hi - lo).max_element() + 64.0 {
            // Each halving shrinks the curve about twofold, and only the few pieces near the
            // canvas go on, so even a curve 1e300 px long takes about 2000 levels.
            if depth >= MAX_SPLITS {
                if first != last {
                    out.push_line(Line {
                        p0: first,
                        p1: last,
                    });
                }
                return;
            }
            let (a, b) = split_half(pts);
            curve(out, &a[..pts.len()], tolerance, depth + 1);
            curve(out, &b[..pts.len()], tolerance, depth + 1);
            return;
        }
    }
    let pt = |p: DVec2| point(p.x, p.y);
    if let [p0, c, p1] = *pts {
        let seg = QuadraticBezierSegment {
            from: pt(p0),
            ctrl: pt(c),
            to: pt(p1),
        };
        polyline(out, p0, p1, |mut f| {
            seg.for_each_flattened(tolerance, &mut f)
        });
    } else if let [p0, c1, c2, p1] = *pts {
        let seg = CubicBezierSegment {
            from: pt(p0),
            ctrl1: pt(c1),
            ctrl2: pt(c2),
            to: pt(p1),
        };
        polyline(out, p0, p1, |mut f| {
            seg.for_each_flattened(tolerance, &mut f)
        });
    }
}

/// Halvings of one curve at most: f64 spans 2^2098 from its smallest to its largest value.
const MAX_SPLITS: u32 = 2100;

/// De Casteljau at t = ½: the control points of both halves (the first `pts.len()` entries).
fn split_half(pts: &[DVec2]) -> ([DVec2; 4], [DVec2; 4]) {
    let mut work = [DVec2::ZERO; 4];
    work[..pts.len()].copy_from_slice(pts);
    let n = pts.len();
    let (mut left, mut right) = ([DVec2::ZERO; 4], [DVec2::ZERO; 4]);
    for level in 0..n {
        left[level] = work[0];
        right[n - 1 - level] = work[n - 1 - level];
        for i in 0..n - 1 - level {
            work[i] = 0.5 * (work[i] + work[i + 1]);
        }
    }
    (left, right)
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
