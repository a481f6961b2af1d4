//! Dashing only what can be seen.
//!
//! A dash pattern of period p turns a path of length L into L/p dashes; a path that runs far
//! off the canvas (a coordinate of 1e120 is valid SVG) would ask for an unbounded number. So
//! before dashing, each subpath is cut into the runs that can reach the visible rectangle
//! (the canvas in user space, grown by the stroke's reach) and the parts that cannot; the
//! runs are dashed with the pattern's phase advanced by the arc length before them, which
//! gives exactly the dashes the whole path would have inside the rectangle. A run's own
//! ends lie outside the rectangle, so the caps kurbo puts there are never seen.

use kurbo::{BezPath, ParamCurve, ParamCurveArclen, PathEl, PathSeg, Point, Rect, Shape};

/// The arc length of the parts of `path` that can reach `visible` (`(min, max)` in the
/// path's space), each segment's to about `accuracy`, and the number of runs they form: what
/// the dashes of a stroke are made along (see [`super::stroke_outline`]). Linear in the
/// path's size, with no allocation but the few pieces of one segment.
pub fn visible_length(
    path: &super::Path,
    visible: (glam::DVec2, glam::DVec2),
    accuracy: f64,
) -> (f64, usize) {
    use super::PathEl as E;
    let rect = Rect::new(visible.0.x, visible.0.y, visible.1.x, visible.1.y);
    let kp = |p: glam::DVec2| Point::new(p.x, p.y);
    let (mut start, mut current) = (Point::ZERO, Point::ZERO);
    let (mut length, mut runs, mut seen_last) = (0.0, 0, false);
    let mut pieces = Vec::new();
    for el in path.elements() {
        let seg = match *el {
            E::MoveTo(p) => {
                (start, current, seen_last) = (kp(p), kp(p), false);
                continue;
            }
            E::LineTo(p) => PathSeg::Line(kurbo::Line::new(current, kp(p))),
            E::QuadTo(c, p) => PathSeg::Quad(kurbo::QuadBez::new(current, kp(c), kp(p))),
            E::CubicTo(c1, c2, p) => {
                PathSeg::Cubic(kurbo::CubicBez::new(current, kp(c1), kp(c2), kp(p)))
            }
            E::Close => PathSeg::Line(kurbo::Line::new(current, start)),
        };
        pieces.clear();
        split_visible(seg, rect, 0, &mut pieces);
        for &(piece, seen) in &pieces {
            if seen {
                runs += usize::from(!seen_last);
                length += piece.arclen(accuracy);
            }
            seen_last = seen;
        }
        current = if matches!(el, E::Close) {
            start
        } else {
            seg.end()
        };
    }
    (length, runs)
}

/// A piece of a subpath that can reach the visible rectangle, and the arc length along its
/// subpath at which it starts.
pub(super) struct Run {
    pub path: BezPath,
    pub start: f64,
}

/// The runs of `path` that can reach `visible`, with arc lengths accurate to `accuracy`.
pub(super) fn visible_runs(path: &BezPath, visible: Rect, accuracy: f64) -> Vec<Run> {
    let mut runs = Vec::new();
    let mut run: Option<Run> = None;
    let (mut start, mut current, mut length) = (Point::ZERO, Point::ZERO, 0.0);
    // Whether the current subpath has been visible all along (then it stays closed).
    let mut whole = true;
    let finish = |run: &mut Option<Run>, runs: &mut Vec<Run>| {
        if let Some(r) = run.take() {
            runs.push(r);
        }
    };
    for el in path.elements() {
        let seg = match *el {
            PathEl::MoveTo(p) => {
                finish(&mut run, &mut runs);
                (start, current, length, whole) = (p, p, 0.0, true);
                continue;
            }
            PathEl::LineTo(p) => PathSeg::Line(kurbo::Line::new(current, p)),
            PathEl::QuadTo(c, p) => PathSeg::Quad(kurbo::QuadBez::new(current, c, p)),
            PathEl::CurveTo(c1, c2, p) => PathSeg::Cubic(kurbo::CubicBez::new(current, c1, c2, p)),
            PathEl::ClosePath => {
                if whole {
                    if let Some(r) = run.as_mut() {
                        r.path.close_path();
                    }
                    finish(&mut run, &mut runs);
                    current = start;
                    continue;
                }
                PathSeg::Line(kurbo::Line::new(current, start))
            }
        };
        let mut pieces = Vec::new();
        split_visible(seg, visible, 0, &mut pieces);
        for (piece, seen) in pieces {
            if seen {
                let r = run.get_or_insert_with(|| {
                    let mut path = BezPath::new();
                    path.move_to(piece.start());
                    Run {
                        path,
                        start: length,
                    }
                });
                match piece {
                    PathSeg::Line(l) => r.path.line_to(l.p1),
                    PathSeg::Quad(q) => r.path.quad_to(q.p1, q.p2),
                    PathSeg::Cubic(c) => r.path.curve_to(c.p1, c.p2, c.p3),
                }
            } else {
                whole = false;
                finish(&mut run, &mut runs);
            }
            length += piece.arclen(accuracy.max(1e-12 * length.abs()));
        }
        current = seg.end();
        if matches!(el, PathEl::ClosePath) {
            finish(&mut run, &mut runs);
            current = start;
        }
    }
    finish(&mut run, &mut runs);
    runs
}

/// Cut `seg` into pieces that can reach `visible` (`true`) and pieces that cannot, in order.
fn split_visible(seg: PathSeg, visible: Rect, depth: u32, out: &mut Vec<(PathSeg, bool)>) {
    let bounds = seg.bounding_box();
    if bounds.intersect(visible).is_zero_area() && !overlaps(bounds, visible) {
        out.push((seg, false));
        return;
    }
    let small = bounds.width().max(bounds.height()) <= 4.0 * visible.width().max(visible.height());
    if small || depth >= 200 {
        out.push((seg, true));
        return;
    }
    if let PathSeg::Line(line) = seg {
        // A long line: its part inside the rectangle, exactly.
        if let Some((t0, t1)) = clip_line(line, visible) {
            if t0 > 0.0 {
                out.push((seg.subsegment(0.0..t0), false));
            }
            out.push((seg.subsegment(t0..t1), true));
            if t1 < 1.0 {
                out.push((seg.subsegment(t1..1.0), false));
            }
        } else {
            out.push((seg, false));
        }
        return;
    }
    split_visible(seg.subsegment(0.0..0.5), visible, depth + 1, out);
    split_visible(seg.subsegment(0.5..1.0), visible, depth + 1, out);
}

/// Whether two rectangles share any point (also when one is degenerate).
fn overlaps(a: Rect, b: Rect) -> bool {
    a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1
}

/// The parameter interval of `line` inside `rect` (Liang–Barsky), if any.
pub(crate) fn clip_line(line: kurbo::Line, rect: Rect) -> Option<(f64, f64)> {
    let d = line.p1 - line.p0;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, line.p0.x - rect.x0),
        (d.x, rect.x1 - line.p0.x),
        (-d.y, line.p0.y - rect.y0),
        (d.y, rect.y1 - line.p0.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 < t1).then_some((t0, t1))
}

/// The outline of `path` (in kurbo's form) stroked with `stroke` and dashed with the even
/// `pattern` from `offset` (each subpath starts at `offset`, as kurbo does), to `tolerance`.
///
/// A dash of zero length has no direction of its own, and kurbo's stroker draws nothing for
/// a segment without length, so with round or square caps SVG's cap at every zero-length
/// dash (SVG 2 §13.5.6: a disc of diameter w, or a w × w square turned along the path) would
/// be drawn only where rounding happened to leave a sliver of length (and with butt caps a
/// sliver would be drawn where nothing should be). Here those dashes are taken out of the
/// pattern handed to kurbo (their gaps merged with the gaps before them,
/// which keeps every other dash where it was) and their caps are added exactly, at the
/// point s = z − offset + k·period along each subpath (z where the dash sits in the
/// pattern), oriented as kurbo's outlines are so that the nonzero fill unites them.
pub(super) fn stroke_dashed(
    path: &BezPath,
    stroke: &kurbo::Stroke,
    offset: f64,
    pattern: &[f64],
    tolerance: f64,
) -> BezPath {
    let zero_at = zero_dashes(pattern);
    if zero_at.is_empty() {
        let dashed = stroke.clone().with_dashes(offset, pattern.iter().copied());
        return kurbo::stroke(path, &dashed, &kurbo::StrokeOpts::default(), tolerance);
    }
    let period: f64 = pattern.iter().sum();
    let mut out = match without_zero_dashes(pattern) {
        Some((first, rest)) => {
            let dashed = stroke.clone().with_dashes(offset - first, rest);
            kurbo::stroke(path, &dashed, &kurbo::StrokeOpts::default(), tolerance)
        }
        None => BezPath::new(),
    };
    if stroke.end_cap == kurbo::Cap::Butt {
        return out;
    }
    let sign = outline_sign(tolerance);
    let mut sub = BezPath::new();
    // Subpath by subpath (a last move-to ends the last one).
    for el in path.elements().iter().chain([&PathEl::MoveTo(Point::ZERO)]) {
        if matches!(el, PathEl::MoveTo(_)) && has_length(&sub) {
            let first = offset.rem_euclid(period);
            for_each_position(&sub, &zero_at, first, period, tolerance, |p, tangent| {
                add_cap(&mut out, stroke, p, tangent, sign, tolerance)
            });
            sub = BezPath::new();
        }
        sub.push(*el);
    }
    out
}

/// Whether a subpath has a point other than its start (a subpath of zero length gets its
/// one cap from [`super::stroke_outline`], dashed or not).
fn has_length(sub: &BezPath) -> bool {
    let mut points = sub.elements().iter().flat_map(|el| match *el {
        PathEl::MoveTo(p) | PathEl::LineTo(p) => [Some(p), None, None],
        PathEl::QuadTo(c, p) => [Some(c), Some(p), None],
        PathEl::CurveTo(c1, c2, p) => [Some(c1), Some(c2), Some(p)],
        PathEl::ClosePath => [None, None, None],
    });
    let start = points.next().flatten();
    points.flatten().any(|p| Some(p) != start)
}

/// Where the zero-length on-entries of an even pattern start within its period.
fn zero_dashes(pattern: &[f64]) -> Vec<f64> {
    let mut at = 0.0;
    let mut zeros = Vec::new();
    for pair in pattern.chunks_exact(2) {
        if pair[0] == 0.0 {
            zeros.push(at);
        }
        at += pair[0] + pair[1];
    }
    zeros
}

/// The pattern without its zero-length dashes, rotated to start at its first dash of
/// length: `(where that dash starts in the original period, the new entries)`, with the
/// same period and every other dash at the same place; `None` when all dashes are zero.
fn without_zero_dashes(pattern: &[f64]) -> Option<(f64, Vec<f64>)> {
    let first = pattern.chunks_exact(2).position(|p| p[0] > 0.0)?;
    let start: f64 = pattern[..2 * first].iter().sum();
    let n = pattern.len() / 2;
    let mut out: Vec<f64> = Vec::with_capacity(pattern.len());
    for i in 0..n {
        let pair = &pattern[2 * ((first + i) % n)..][..2];
        if pair[0] > 0.0 {
            out.extend([pair[0], pair[1]]);
        } else if let Some(gap) = out.last_mut() {
            // A zero dash and its gap join the gap before it.
            *gap += pair[1];
        }
    }
    Some((start, out))
}

/// Call `f(point, tangent)` at every arc length s ∈ [0, length] of the subpath `sub` where
/// s + offset ≡ z (mod period) for some z in `zeros`: the zero-length dashes it holds. Each
/// segment takes the positions in [its start, its end), the last one its end too.
fn for_each_position(
    sub: &BezPath,
    zeros: &[f64],
    offset: f64,
    period: f64,
    accuracy: f64,
    mut f: impl FnMut(Point, kurbo::Vec2),
) {
    // Pattern positions are arc lengths plus the offset.
    let mut a = offset;
    let mut segments = sub.segments().peekable();
    while let Some(seg) = segments.next() {
        let len = seg.arclen(accuracy);
        let b = a + len;
        let last = segments.peek().is_none();
        // Whole periods k with k·period + z in [a, b] for some z in [0, period).
        let mut k = (a / period).floor() - 1.0;
        while k * period <= b {
            for &z in zeros {
                let at = k * period + z;
                if at >= a && (at < b || (last && at == b)) {
                    let t = seg.inv_arclen(at - a, accuracy.min(1e-9 * len.max(1.0)));
                    f(seg.eval(t), tangent_at(seg, t));
                }
            }
            k += 1.0;
        }
        a = b;
    }
}

/// The direction of `seg` at `t`: its derivative, or where that vanishes (a cusp or a
/// repeated control point) the chord, or the x axis for a segment without length.
fn tangent_at(seg: PathSeg, t: f64) -> kurbo::Vec2 {
    use kurbo::ParamCurveDeriv;
    let d = match seg {
        PathSeg::Line(l) => l.p1 - l.p0,
        PathSeg::Quad(q) => q.deriv().eval(t).to_vec2(),
        PathSeg::Cubic(c) => c.deriv().eval(t).to_vec2(),
    };
    let chord = seg.end() - seg.start();
    if d.hypot2() > 0.0 {
        d
    } else if chord.hypot2() > 0.0 {
        chord
    } else {
        kurbo::Vec2::new(1.0, 0.0)
    }
}

/// The sign of the area kurbo's stroker gives an outline (the same for every direction,
/// a rotation keeping orientation).
fn outline_sign(tolerance: f64) -> f64 {
    let mut line = BezPath::new();
    line.move_to((0.0, 0.0));
    line.line_to((1.0, 0.0));
    let o = kurbo::stroke(
        line,
        &kurbo::Stroke::new(1.0),
        &kurbo::StrokeOpts::default(),
        tolerance,
    );
    o.area().signum()
}

/// A zero-length dash's cap at `p`: a disc of radius w/2 for round caps, a w × w square
/// with sides along `tangent` for square caps, with the area sign `sign`.
fn add_cap(
    out: &mut BezPath,
    stroke: &kurbo::Stroke,
    p: Point,
    tangent: kurbo::Vec2,
    sign: f64,
    tolerance: f64,
) {
    let r = 0.5 * stroke.width;
    let cap = match stroke.end_cap {
        kurbo::Cap::Round => kurbo::Circle::new(p, r).to_path(tolerance),
        _ => {
            let u = tangent.normalize() * r;
            let n = kurbo::Vec2::new(-u.y, u.x);
            let mut sq = BezPath::new();
            sq.move_to(p + u + n);
            sq.line_to(p - u + n);
            sq.line_to(p - u - n);
            sq.line_to(p + u - n);
            sq.close_path();
            sq
        }
    };
    let cap = if cap.area().signum() == sign {
        cap
    } else {
        cap.reverse_subpaths()
    };
    out.extend(cap);
}
