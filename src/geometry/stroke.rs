//! Strokes to fill outlines in f64 with kurbo's stroker.
//!
//! The outline is computed in the item's user space (so a non-uniform transform deforms the
//! pen as SVG requires) and filled with the nonzero rule. kurbo approximates offset curves
//! with cubics within the tolerance it is given; the caller passes the device tolerance
//! divided by the transform's largest scale, so the error in device pixels stays within it.

use super::{Path, PathEl};
use super::{LineCap, LineJoin, StrokeStyle};
use glam::DVec2;
use kurbo::{BezPath, Cap, Join, PathEl as K, Point, Stroke, StrokeOpts};

/// The fill outline of `path` stroked with `style`, in the same space as `path`, accurate to
/// `tolerance` in that space. A stroke of zero or negative width has an empty outline.
/// `visible` (`(min, max)` in the same space), when given, is the only region the outline
/// will be looked at in: dashes are then made only where they can reach it (see
/// [`super::dash`]), which keeps the work bounded for paths that run far off it.
pub fn stroke_outline(
    path: &Path,
    style: &StrokeStyle,
    tolerance: f64,
    visible: Option<(DVec2, DVec2)>,
) -> Path {
    if style.width <= 0.0 || !style.width.is_finite() {
        return Path::new();
    }
    let kp = |p: DVec2| Point::new(p.x, p.y);
    let mut bez = BezPath::new();
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(p) => bez.move_to(kp(p)),
            PathEl::LineTo(p) => bez.line_to(kp(p)),
            PathEl::QuadTo(c, p) => bez.quad_to(kp(c), kp(p)),
            PathEl::CubicTo(c1, c2, p) => bez.curve_to(kp(c1), kp(c2), kp(p)),
            PathEl::Close => bez.close_path(),
        }
    }
    let stroke = Stroke::new(style.width)
        .with_caps(match style.cap {
            LineCap::Butt => Cap::Butt,
            LineCap::Round => Cap::Round,
            LineCap::Square => Cap::Square,
        })
        .with_join(match style.join {
            LineJoin::Miter => Join::Miter,
            LineJoin::Round => Join::Round,
            LineJoin::Bevel => Join::Bevel,
        })
        .with_miter_limit(style.miter_limit.max(1.0));
    let dashes_valid = !style.dashes.is_empty()
        && style.dashes.iter().all(|d| d.is_finite() && *d >= 0.0)
        && style.dashes.iter().sum::<f64>() > 0.0;
    let tolerance = tolerance.max(1e-9);
    let mut outlines = Vec::new();
    if dashes_valid {
        let mut pattern = style.dashes.clone();
        if pattern.len() % 2 == 1 {
            // SVG repeats an odd dash list to make it even.
            pattern.extend_from_within(..);
        }
        match visible {
            Some((lo, hi)) => {
                // Grow the rectangle by the farthest a miter or square cap reaches.
                let reach =
                    0.5 * style.width * style.miter_limit.max(std::f64::consts::SQRT_2) + tolerance;
                let rect = kurbo::Rect::new(lo.x, lo.y, hi.x, hi.y).inflate(reach, reach);
                for run in super::dash::visible_runs(&bez, rect, tolerance) {
                    let dashed = stroke
                        .clone()
                        .with_dashes(style.dash_offset + run.start, pattern.clone());
                    outlines.push(kurbo::stroke(
                        run.path,
                        &dashed,
                        &StrokeOpts::default(),
                        tolerance,
                    ));
                }
            }
            None => {
                let dashed = stroke.with_dashes(style.dash_offset, pattern);
                outlines.push(kurbo::stroke(
                    bez,
                    &dashed,
                    &StrokeOpts::default(),
                    tolerance,
                ));
            }
        }
    } else {
        outlines.push(kurbo::stroke(
            bez,
            &stroke,
            &StrokeOpts::default(),
            tolerance,
        ));
    }
    let dp = |p: Point| DVec2::new(p.x, p.y);
    let mut result = zero_length_caps(path, style);
    for el in outlines.iter().flat_map(|o| o.elements()) {
        result.push(match *el {
            K::MoveTo(p) => PathEl::MoveTo(dp(p)),
            K::LineTo(p) => PathEl::LineTo(dp(p)),
            K::QuadTo(c, p) => PathEl::QuadTo(dp(c), dp(p)),
            K::CurveTo(c1, c2, p) => PathEl::CubicTo(dp(c1), dp(c2), dp(p)),
            K::ClosePath => PathEl::Close,
        });
    }
    result
}

/// SVG draws a cap on a subpath of zero length when caps are round (a disc) or square (an
/// axis-aligned square), which the stroker leaves out.
fn zero_length_caps(path: &Path, style: &StrokeStyle) -> Path {
    let mut caps = Path::new();
    if style.cap == LineCap::Butt {
        return caps;
    }
    let r = 0.5 * style.width;
    let mut add = |p: DVec2| match style.cap {
        LineCap::Round => {
            for el in Path::circle(p.x, p.y, r).elements() {
                caps.push(*el);
            }
        }
        _ => {
            for el in Path::rect(p.x - r, p.y - r, 2.0 * r, 2.0 * r).elements() {
                caps.push(*el);
            }
        }
    };
    // Per subpath: its start, whether it has a segment, whether every point equals the start.
    let mut sub: Option<(DVec2, bool, bool)> = None;
    let mut finish = |sub: Option<(DVec2, bool, bool)>| {
        if let Some((p, true, true)) = sub {
            add(p);
        }
    };
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(p) => {
                finish(sub.take());
                sub = Some((p, false, true));
            }
            PathEl::LineTo(p) => {
                if let Some(s) = sub.as_mut() {
                    *s = (s.0, true, s.2 && p == s.0);
                }
            }
            PathEl::QuadTo(c, p) => {
                if let Some(s) = sub.as_mut() {
                    *s = (s.0, true, s.2 && p == s.0 && c == s.0);
                }
            }
            PathEl::CubicTo(c1, c2, p) => {
                if let Some(s) = sub.as_mut() {
                    *s = (s.0, true, s.2 && p == s.0 && c1 == s.0 && c2 == s.0);
                }
            }
            PathEl::Close => {}
        }
    }
    finish(sub);
    caps
}
