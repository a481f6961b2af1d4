//! Primitives: draw items recognised, in device space, as a shape with a closed form.
//!
//! Before any stroking or flattening, the pipeline asks whether an item is exactly one of
//! these (from its geometry, never from the SVG element it came from):
//!
//! - an axis-aligned **rectangle** (a filled four-sided path whose sides are exactly
//!   horizontal and vertical in device space);
//! - a **circle**: a filled disc, or a stroked circle (a ring; a disc when the pen is wider
//!   than the diameter) — from any path made of circular arcs (see [`circle_of`]), under a
//!   similarity transform, without dashes;
//! - a **line**: a stroked two-point path with its width and cap, under a similarity
//!   transform, without dashes.
//!
//! An engine that claims a primitive draws it from its closed form; every other engine
//! takes the general route (outline → flatten → clip → fill) for the same item, with the
//! same result up to the bounds stated here.

use super::{FillRule, LineCap, Path, PathEl, Style};
use glam::{DAffine2, DVec2};

/// A draw item with a closed form, in device pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Primitive {
    /// The filled rectangle `[min.x, max.x] × [min.y, max.y]` (`min < max`), any fill rule.
    Rect {
        /// Top-left corner.
        min: DVec2,
        /// Bottom-right corner.
        max: DVec2,
    },
    /// The points whose distance from `center` lies in `[inner, outer]`: a disc when
    /// `inner` is 0, a ring otherwise.
    Circle {
        /// Centre.
        center: DVec2,
        /// Inner radius (0 for a disc).
        inner: f64,
        /// Outer radius.
        outer: f64,
    },
    /// The segment `p0 → p1` stroked with a pen `width` px wide and `cap` at both ends.
    Line {
        /// Start.
        p0: DVec2,
        /// End.
        p1: DVec2,
        /// Pen width in pixels.
        width: f64,
        /// End caps.
        cap: LineCap,
    },
}

/// The kinds of [`Primitive`], for engines to say which they claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PrimitiveKind {
    /// [`Primitive::Rect`].
    Rect,
    /// [`Primitive::Circle`].
    Circle,
    /// [`Primitive::Line`].
    Line,
}

/// Relative tolerance of the recognisers: coordinates that agree to 1e-9 of the radius are
/// the same point (f64 rounding of a transformed arc is near 1e-16 of it).
const SAME: f64 = 1e-9;

/// The largest arc accepted as a piece of a circle: 22.5°, whose standard cubic (control
/// distance 4/3·tan(θ/4)) stays within 1.1e-7 of the radius from the true circle.
const MAX_ARC: f64 = std::f64::consts::FRAC_PI_8 * (1.0 + 1e-9);

impl Primitive {
    /// The primitive `path` painted with `style` under `transform` (user space to device
    /// pixels) is, if any.
    pub fn recognise(path: &Path, style: &Style, transform: DAffine2) -> Option<Primitive> {
        match style {
            Style::Fill(_) => {
                // A rectangle is a move, at most four lines and a close; a circle is a move
                // and cubics only (told apart at its first arc that is not one, without a
                // mapped copy of the path).
                if path.elements().len() <= 6 {
                    if let Some((min, max)) = rect_of(&path.transformed(&transform)) {
                        return Some(Primitive::Rect { min, max });
                    }
                }
                mapped_circle_of(path, &transform).map(|(center, r)| Primitive::Circle {
                    center,
                    inner: 0.0,
                    outer: r,
                })
            }
            Style::Stroke(stroke) => {
                let scale = similarity_scale(transform)?;
                let solid = stroke.dashes.iter().all(|d| *d == 0.0);
                if !(solid && stroke.width > 0.0 && stroke.width.is_finite()) {
                    return None;
                }
                let half = 0.5 * stroke.width * scale;
                if let [PathEl::MoveTo(a), PathEl::LineTo(b)] = path.elements() {
                    let (p0, p1) = (
                        transform.transform_point2(*a),
                        transform.transform_point2(*b),
                    );
                    return (p0.is_finite() && p1.is_finite()).then_some(Primitive::Line {
                        p0,
                        p1,
                        width: 2.0 * half,
                        cap: stroke.cap,
                    });
                }
                let (c, r) = circle_of(path)?;
                let (center, r) = (transform.transform_point2(c), r * scale);
                Some(Primitive::Circle {
                    center,
                    inner: (r - half).max(0.0),
                    outer: r + half,
                })
            }
        }
    }

    /// Which kind it is.
    pub fn kind(&self) -> PrimitiveKind {
        match self {
            Primitive::Rect { .. } => PrimitiveKind::Rect,
            Primitive::Circle { .. } => PrimitiveKind::Circle,
            Primitive::Line { .. } => PrimitiveKind::Line,
        }
    }

    /// For the general route, an outline whose fill is exactly this primitive, where the
    /// stroker would not give it: a stroked circle is the ring between two circles (the
    /// offsets of a circle are circles), and a disc when the pen is wider than the diameter
    /// (the stroker would leave the inverted inner offset as a hole). `None` for the others,
    /// whose outline is the item's own path or the stroker's.
    pub fn ring_outline(&self) -> Option<(Path, FillRule)> {
        let Primitive::Circle {
            center,
            inner,
            outer,
        } = *self
        else {
            return None;
        };
        let mut path = Path::circle(center.x, center.y, outer);
        if inner > 0.0 {
            // The inner circle reversed: winding 0 inside it under nonzero.
            let hole = Path::circle(center.x, center.y, inner);
            let mut points: Vec<DVec2> = Vec::new();
            let mut rev = Vec::new();
            for el in hole.elements() {
                if let PathEl::CubicTo(c1, c2, p) = *el {
                    rev.push((c1, c2, p));
                } else if let PathEl::MoveTo(p) = *el {
                    points.push(p);
                }
            }
            let start = points[0];
            path.push(PathEl::MoveTo(start));
            for i in (0..rev.len()).rev() {
                let (c1, c2, _) = rev[i];
                let to = if i == 0 { start } else { rev[i - 1].2 };
                path.push(PathEl::CubicTo(c2, c1, to));
            }
            path.push(PathEl::Close);
        }
        Some((path, FillRule::NonZero))
    }
}

/// The uniform scale of `transform` when it is a similarity (rotation, reflection, uniform
/// scale, translation), within [`SAME`].
pub(crate) fn similarity_scale(transform: DAffine2) -> Option<f64> {
    let (a, b) = (transform.matrix2.x_axis, transform.matrix2.y_axis);
    let (la, lb) = (a.length(), b.length());
    let similar = la > 0.0
        && la.is_finite()
        && (la - lb).abs() <= SAME * la
        && a.dot(b).abs() <= SAME * la * lb
        && transform.translation.is_finite();
    similar.then_some(la)
}

/// `(min, max)` when `path` is exactly an axis-aligned rectangle of positive size: one
/// contour of four straight sides, each exactly horizontal or vertical, alternating.
pub fn rect_of(path: &Path) -> Option<(DVec2, DVec2)> {
    let els = path.elements();
    let PathEl::MoveTo(start) = *els.first()? else {
        return None;
    };
    if els.len() > 6 {
        return None;
    }
    let mut corners = vec![start];
    for el in &els[1..] {
        match *el {
            PathEl::LineTo(p) => corners.push(p),
            PathEl::Close => {}
            _ => return None,
        }
    }
    if matches!(els.last(), Some(PathEl::Close)) && els[..els.len() - 1].contains(&PathEl::Close) {
        return None;
    }
    if corners.len() == 5 && corners[4] == start {
        corners.pop();
    }
    let [p0, p1, p2, p3] = corners[..] else {
        return None;
    };
    let first_vertical = p0.x == p1.x && p1.y == p2.y && p2.x == p3.x && p3.y == p0.y;
    let first_horizontal = p0.y == p1.y && p1.x == p2.x && p2.y == p3.y && p3.x == p0.x;
    let (min, max) = (p0.min(p2), p0.max(p2));
    let proper = min.x < max.x && min.y < max.y && min.is_finite() && max.is_finite();
    ((first_vertical || first_horizontal) && proper).then_some((min, max))
}

/// `(center, radius)` when `path` is one closed contour of cubic circular arcs, each of at
/// most 22.5° in the standard form (control points at 4/3·tan(θ/4)·r along the tangents;
/// [`Path::circle`] and SVG arcs both make them), turning once around. Such a path lies
/// within 1.1e-7·r of the circle, so drawing the true circle instead changes a pixel's
/// coverage by at most about 1e-7·r px² per pixel of perimeter.
pub fn circle_of(path: &Path) -> Option<(DVec2, f64)> {
    mapped_circle_of(path, &DAffine2::IDENTITY)
}

/// [`circle_of`] for `path` mapped through `transform`, reading the points as it goes (no
/// mapped copy of the path: a long path that is no circle is told apart at its first arc).
fn mapped_circle_of(path: &Path, transform: &DAffine2) -> Option<(DVec2, f64)> {
    let m = |p: DVec2| transform.transform_point2(p);
    let els = path.elements();
    let PathEl::MoveTo(start) = *els.first()? else {
        return None;
    };
    let start = m(start);
    let body = match els.last() {
        Some(PathEl::Close) => &els[1..els.len() - 1],
        _ => &els[1..],
    };
    let n = body.len();
    let arc = |i: usize| match body[i] {
        PathEl::CubicTo(c1, c2, p) => Some((m(c1), m(c2), m(p))),
        _ => None,
    };
    if n < 16 {
        return None;
    }
    let end = |i: usize| arc(i).map(|a| a.2);
    let center = circumcenter(start, end(n / 3 - 1)?, end(2 * n / 3 - 1)?)?;
    let r = (start - center).length();
    if !(r > 0.0 && r.is_finite()) || (end(n - 1)? - start).length() > SAME * r {
        return None;
    }
    let perp = |v: DVec2| DVec2::new(-v.y, v.x);
    let mut a = start;
    let mut turned = 0.0;
    for i in 0..n {
        let (c1, c2, b) = arc(i)?;
        let (u, v) = (a - center, b - center);
        if (v.length() - r).abs() > SAME * r {
            return None;
        }
        let theta = u.perp_dot(v).atan2(u.dot(v));
        if theta.abs() > MAX_ARC || theta == 0.0 || theta * turned < 0.0 {
            return None;
        }
        let k = 4.0 / 3.0 * (theta / 4.0).tan();
        let near = |p: DVec2, q: DVec2| (p - q).length() <= SAME * r;
        if !near(c1, a + k * perp(u)) || !near(c2, b - k * perp(v)) {
            return None;
        }
        turned += theta;
        a = b;
    }
    let full = std::f64::consts::TAU;
    ((turned.abs() - full).abs() <= SAME * full).then_some((center, r))
}

/// The centre of the circle through three points, if they are not collinear.
fn circumcenter(a: DVec2, b: DVec2, c: DVec2) -> Option<DVec2> {
    let (ab, ac) = (b - a, c - a);
    let d = 2.0 * ab.perp_dot(ac);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let (lb, lc) = (ab.length_squared(), ac.length_squared());
    let off = DVec2::new(ac.y * lb - ab.y * lc, ab.x * lc - ac.x * lb) / d;
    Some(a + off)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::StrokeStyle;

    fn stroke(width: f64) -> Style {
        Style::Stroke(StrokeStyle {
            width,
            ..StrokeStyle::default()
        })
    }

    #[test]
    fn circles_are_recognised_under_similarities_only() {
        let c = Path::circle(10.0, 20.0, 5.0);
        let fill = Style::Fill(FillRule::NonZero);
        let t = DAffine2::from_scale_angle_translation(DVec2::splat(2.0), 0.3, DVec2::ONE);
        let Some(Primitive::Circle {
            center,
            inner,
            outer,
        }) = Primitive::recognise(&c, &fill, t)
        else {
            panic!("not recognised");
        };
        let want = t.transform_point2(DVec2::new(10.0, 20.0));
        assert!((center - want).length() < 1e-12 && inner == 0.0 && (outer - 10.0).abs() < 1e-12);
        let squash = DAffine2::from_scale(DVec2::new(1.0, 1.5));
        assert_eq!(Primitive::recognise(&c, &fill, squash), None);
        // Four quarter arcs deviate 2.7e-4·r from the circle: not exact, not recognised.
        let mut quarter = Path::new();
        let k = 0.552_284_749_830_793_4;
        quarter.move_to(1.0, 0.0).cubic_to(1.0, k, k, 1.0, 0.0, 1.0);
        quarter.cubic_to(-k, 1.0, -1.0, k, -1.0, 0.0);
        quarter.cubic_to(-1.0, -k, -k, -1.0, 0.0, -1.0);
        quarter.cubic_to(k, -1.0, 1.0, -k, 1.0, 0.0).close();
        assert_eq!(circle_of(&quarter), None);
    }

    #[test]
    fn stroked_circles_are_rings_or_discs() {
        let c = Path::circle(0.0, 0.0, 4.0);
        let t = DAffine2::from_scale(DVec2::splat(3.0));
        let ring = Primitive::recognise(&c, &stroke(2.0), t);
        assert!(matches!(ring, Some(Primitive::Circle { inner, outer, .. })
            if (inner - 9.0).abs() < 1e-12 && (outer - 15.0).abs() < 1e-12));
        let disc = Primitive::recognise(&c, &stroke(10.0), t);
        assert!(matches!(disc, Some(Primitive::Circle { inner, .. }) if inner == 0.0));
        let dashed = Style::Stroke(StrokeStyle {
            dashes: vec![1.0, 1.0].into(),
            ..StrokeStyle::default()
        });
        assert_eq!(Primitive::recognise(&c, &dashed, t), None);
    }

    #[test]
    fn ring_outline_has_the_ring_area() {
        let ring = Primitive::Circle {
            center: DVec2::new(50.0, 50.0),
            inner: 10.0,
            outer: 20.0,
        };
        let (path, _) = ring.ring_outline().unwrap();
        let mut lines = Vec::new();
        crate::geometry::flatten(&path, 1e-6, &mut lines);
        let area: f64 = lines.iter().map(|l| 0.5 * l.p0.perp_dot(l.p1)).sum();
        let want = std::f64::consts::PI * (400.0 - 100.0);
        assert!((area.abs() - want).abs() < 1e-3, "{area} vs {want}");
    }

    #[test]
    fn rects_and_lines() {
        let r = Path::rect(1.0, 2.0, 3.0, 4.0);
        let fill = Style::Fill(FillRule::EvenOdd);
        let quarter_turn = DAffine2::from_cols_array(&[0.0, 1.0, -1.0, 0.0, 10.0, 0.0]);
        assert_eq!(
            Primitive::recognise(&r, &fill, quarter_turn),
            Some(Primitive::Rect {
                min: DVec2::new(4.0, 1.0),
                max: DVec2::new(8.0, 4.0)
            })
        );
        let skew = DAffine2::from_cols_array(&[1.0, 0.0, 0.5, 1.0, 0.0, 0.0]);
        assert_eq!(Primitive::recognise(&r, &fill, skew), None);
        let mut diagonal = Path::new();
        diagonal.move_to(0.0, 0.0).line_to(9.0, 9.0);
        let line = Primitive::recognise(&diagonal, &stroke(2.0), DAffine2::IDENTITY);
        assert!(matches!(line, Some(Primitive::Line { width, .. }) if width == 2.0));
        assert_eq!(
            Primitive::recognise(&diagonal, &fill, DAffine2::IDENTITY),
            None
        );
    }
}
