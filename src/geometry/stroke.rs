//! Strokes to fill outlines in f64 with kurbo's stroker.
//!
//! The outline is computed in the item's user space (so a non-uniform transform deforms the
//! pen as SVG requires) and filled with the nonzero rule. kurbo approximates offset curves
//! with cubics within the tolerance it is given; the caller passes the device tolerance
//! divided by the transform's largest scale, so the error in device pixels stays within it.

use super::{LineCap, LineJoin, StrokeStyle};
use super::{Path, PathEl};
use glam::DVec2;
use kurbo::{BezPath, Cap, Join, ParamCurveArclen, PathEl as K, Point, Stroke, StrokeOpts};

/// The fill outline of `path` stroked with `style`, in the same space as `path`, accurate to
/// `tolerance` in that space. A stroke of zero or negative width has an empty outline.
/// `visible` (`(min, max)` in the same space), when given, is the only region the outline
/// will be looked at in: dashes are then made only where they can reach it (see
/// `dash`), which keeps the work bounded for paths that run far off it; a long
/// pattern is used only as far as each run reaches it, and neighbouring dashes whose caps
/// close the gap between them (`closing_gap`) are made as one dash.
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
    let tolerance = tolerance.max(1e-9);
    let mut outlines = Vec::new();
    let pattern = &style.dashes[..];
    let closing = closing_gap(style, tolerance);
    // Windows per run for long patterns (work follows what is drawn) and for patterns whose
    // caps close some gaps (closed gaps are merged, so overlapping dashes are not made one
    // by one); validity is then judged where the pattern is reached (see `window`).
    let windowed = pattern.len() > LONG_PATTERN
        || (closing > 0.0 && pattern.iter().skip(1).step_by(2).any(|&g| g <= closing));
    let dashed = if windowed {
        !pattern.is_empty()
    } else {
        !pattern.is_empty()
            && pattern.iter().all(|d| d.is_finite() && *d >= 0.0)
            && pattern.iter().sum::<f64>() > 0.0
    };
    let mut solid = !dashed;
    if dashed {
        match visible {
            Some((lo, hi)) => {
                // Grow the rectangle by the farthest a miter or square cap reaches.
                let reach =
                    0.5 * style.width * style.miter_limit.max(std::f64::consts::SQRT_2) + tolerance;
                let rect = kurbo::Rect::new(lo.x, lo.y, hi.x, hi.y).inflate(reach, reach);
                for run in super::dash::visible_runs(&bez, rect, tolerance) {
                    let phase = style.dash_offset + run.start;
                    let (offset, used) = if windowed {
                        let length: f64 = run.path.segments().map(|s| s.arclen(tolerance)).sum();
                        // Arc lengths err by at most the accuracy per segment.
                        let margin =
                            1e-9 * length + tolerance * (run.path.elements().len() + 1) as f64;
                        let run_end = (length - margin, length + margin);
                        match window(pattern, phase, run_end, closing) {
                            Some(w) => w,
                            None => {
                                solid = true;
                                break;
                            }
                        }
                    } else {
                        (phase, even(pattern).collect())
                    };
                    let dashed = super::dash::stroke_dashed;
                    outlines.push(dashed(&run.path, &stroke, offset, &used, tolerance));
                }
            }
            None => {
                let valid = pattern.iter().all(|d| d.is_finite() && *d >= 0.0)
                    && pattern.iter().sum::<f64>() > 0.0;
                if valid {
                    let used: Vec<f64> = even(pattern).collect();
                    let dashed = super::dash::stroke_dashed;
                    outlines.push(dashed(&bez, &stroke, style.dash_offset, &used, tolerance));
                } else {
                    solid = true;
                }
            }
        }
    }
    if solid {
        outlines.clear();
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

/// Patterns longer than this are handed to the stroker only as far as each run reaches them,
/// so a stroke costs what it draws, not the length of its pattern (one shared array of 10⁶
/// entries on ten thousand short strokes).
const LONG_PATTERN: usize = 64;

/// The pattern with an odd entry count repeated once (SVG), as the stroker takes it.
fn even(pattern: &[f64]) -> impl Iterator<Item = f64> + '_ {
    let times = 1 + pattern.len() % 2;
    pattern.iter().copied().cycle().take(times * pattern.len())
}

/// The longest gap between dashes that the caps of a pen of `style` close, to within
/// `tolerance`, in the path's space: square caps close gaps up to the width exactly (on a
/// straight stretch the two half-squares meet); round caps leave two slivers of area about
/// g³/(3w) at the pen's edges in a gap g, under `tolerance` per unit of length while
/// g² ≤ 3·w·tolerance; butt caps close nothing.
pub fn closing_gap(style: &StrokeStyle, tolerance: f64) -> f64 {
    match style.cap {
        LineCap::Butt => 0.0,
        LineCap::Square => style.width,
        LineCap::Round => (3.0 * style.width * tolerance).sqrt().min(style.width),
    }
}

/// The part of `pattern` (odd counts repeated, as SVG does) that a run uses, the run
/// starting at arc length `phase` along the pattern and ending somewhere in `run_end`
/// (`(at least, at most)` from its start): `(offset, entries)` to dash the run with, whose
/// period ends far past the run so that it never repeats. Gaps up to `closing` are merged
/// into the dashes around them, except where the run starts or may end (there the dashed
/// stroke's own ends show). Work and size follow the entries reached, plus one pass over
/// the pattern when the phase wraps around it. `None` when a reached entry is negative or
/// not finite, or the period is not positive: the stroke is then solid (as for an invalid
/// pattern).
fn window(
    pattern: &[f64],
    phase: f64,
    run_end: (f64, f64),
    closing: f64,
) -> Option<(f64, Vec<f64>)> {
    let n = pattern.len() * (1 + pattern.len() % 2);
    let entry = |i: usize| {
        let d = pattern[i % pattern.len()];
        (d.is_finite() && d >= 0.0).then_some(d)
    };
    let period = || -> Option<f64> {
        let mut sum = 0.0;
        for i in 0..n {
            sum += entry(i)?;
        }
        (sum > 0.0 && sum.is_finite()).then_some(sum)
    };
    let mut phase = if phase >= 0.0 && phase.is_finite() {
        phase
    } else {
        phase.rem_euclid(period()?)
    };
    // The dash-and-gap pair that holds the phase; `before` is where it starts.
    let (mut i, mut before) = (0, 0.0);
    loop {
        if i == n {
            // Past one period: wrap the phase (once; it is then below the period).
            phase = phase.rem_euclid(period()?);
            (i, before) = (0, 0.0);
            continue;
        }
        let pair = entry(i)? + entry(i + 1)?;
        if before + pair > phase {
            break;
        }
        before += pair;
        i += 2;
    }
    let offset = phase - before;
    // The run, measured from the start of the first pair.
    let (start, end_lo, end_hi) = (offset, offset + run_end.0, offset + run_end.1);
    let mut used = Vec::new();
    let (mut at, mut dash) = (0.0, 0.0);
    let mut j = i;
    while at <= end_hi {
        let (on, off) = (entry(j % n)?, entry((j + 1) % n)?);
        j += 2;
        if j - i >= 2 * n && at <= 0.0 {
            return None;
        }
        let gap = (at + on, at + on + off);
        at += on + off;
        dash += on;
        let at_an_end = (gap.0 <= start && start < gap.1) || (gap.0 <= end_hi && end_lo <= gap.1);
        if off <= closing && !at_an_end {
            dash += off;
        } else {
            used.extend([dash, off]);
            dash = 0.0;
        }
    }
    if dash > 0.0 || used.is_empty() {
        used.extend([dash, 0.0]);
    }
    *used.last_mut()? += run_end.1 + 1.0;
    Some((offset, used))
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
