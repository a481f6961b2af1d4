//! Basic shapes and path data to [`Path`]s in user units, keeping each element's kind.

use super::style::length_attr;
use super::units::{has_overflow, overflow, parse_number_list, Axis, Units};
use crate::geometry::{Path, PathEl};
use crate::scene::ElementKind;
use crate::Result;
use glam::DVec2;
use std::f64::consts::{FRAC_PI_8, TAU};
use svgtypes::{PathParser, PathSegment};

/// Elements that draw a shape.
pub(crate) const SHAPES: &[&str] = &["rect", "circle", "ellipse", "line", "polyline", "polygon", "path"];

/// The path and kind of a shape element, or `None` when it does not render (zero or negative
/// size, too few points, empty path data).
pub(crate) fn geometry(node: roxmltree::Node, u: &Units) -> Result<Option<(Path, ElementKind)>> {
    let len = |name: &str, axis: Axis| -> Result<Option<f64>> {
        Ok(length_attr(node, name)?.map(|l| u.resolve(l, axis)))
    };
    let at = |name: &str, axis: Axis| -> Result<f64> { Ok(len(name, axis)?.unwrap_or(0.0)) };
    let out = match node.tag_name().name() {
        "rect" => {
            let (x, y) = (at("x", Axis::X)?, at("y", Axis::Y)?);
            let (w, h) = (at("width", Axis::X)?, at("height", Axis::Y)?);
            if !(w > 0.0 && h > 0.0) {
                return Ok(None);
            }
            // Negative radii are invalid, which makes them `auto`; `auto` takes the other
            // radius; both `auto` gives square corners. Clamping comes after resolving.
            let rx = len("rx", Axis::X)?.filter(|v| *v >= 0.0);
            let ry = len("ry", Axis::Y)?.filter(|v| *v >= 0.0);
            let (rx, ry) = match (rx, ry) {
                (None, None) => (0.0, 0.0),
                (Some(rx), None) => (rx, rx),
                (None, Some(ry)) => (ry, ry),
                (Some(rx), Some(ry)) => (rx, ry),
            };
            let (rx, ry) = (rx.min(w / 2.0), ry.min(h / 2.0));
            let (rx, ry) = if rx == 0.0 || ry == 0.0 { (0.0, 0.0) } else { (rx, ry) };
            let path = Path::rounded_rect(x, y, w, h, rx, ry);
            let kind = ElementKind::Rect {
                x,
                y,
                width: w,
                height: h,
                rx,
                ry,
            };
            (path, kind)
        }
        "circle" => {
            let (cx, cy, r) = (at("cx", Axis::X)?, at("cy", Axis::Y)?, at("r", Axis::Other)?);
            if !(r > 0.0) {
                return Ok(None);
            }
            (Path::circle(cx, cy, r), ElementKind::Circle { cx, cy, r })
        }
        "ellipse" => {
            let (cx, cy) = (at("cx", Axis::X)?, at("cy", Axis::Y)?);
            let rx = len("rx", Axis::X)?.filter(|v| *v >= 0.0);
            let ry = len("ry", Axis::Y)?.filter(|v| *v >= 0.0);
            let (rx, ry) = match (rx, ry) {
                (Some(rx), Some(ry)) => (rx, ry),
                (Some(r), None) | (None, Some(r)) => (r, r),
                (None, None) => return Ok(None),
            };
            if !(rx > 0.0 && ry > 0.0) {
                return Ok(None);
            }
            let kind = ElementKind::Ellipse { cx, cy, rx, ry };
            (Path::ellipse(cx, cy, rx, ry), kind)
        }
        "line" => {
            let (x1, y1) = (at("x1", Axis::X)?, at("y1", Axis::Y)?);
            let (x2, y2) = (at("x2", Axis::X)?, at("y2", Axis::Y)?);
            let mut p = Path::new();
            p.move_to(x1, y1).line_to(x2, y2);
            (p, ElementKind::Line { x1, y1, x2, y2 })
        }
        name @ ("polyline" | "polygon") => {
            let (mut v, _) = parse_number_list("points", node.attribute("points").unwrap_or(""))?;
            v.truncate(v.len() / 2 * 2);
            if v.len() < 4 {
                return Ok(None);
            }
            let mut p = Path::new();
            p.move_to(v[0], v[1]);
            for xy in v[2..].chunks_exact(2) {
                p.line_to(xy[0], xy[1]);
            }
            if name == "polygon" {
                p.close();
                (p, ElementKind::Polygon)
            } else {
                (p, ElementKind::Polyline)
            }
        }
        "path" => match parse_path_data(node.attribute("d").unwrap_or(""))? {
            Some(p) => (p, ElementKind::Path),
            None => return Ok(None),
        },
        _ => return Ok(None),
    };
    if !out.0.is_finite() {
        return Err(overflow(node.tag_name().name(), "coordinates overflow"));
    }
    Ok(Some(out))
}

/// Path data (`d`) to a path: every command, absolute and relative, implicit repetitions,
/// S/T reflections, arcs as cubics. Data after an error is dropped (SVG renders up to it);
/// an overflowing number is an error. `None` when nothing is drawn.
pub(crate) fn parse_path_data(d: &str) -> Result<Option<Path>> {
    let mut b = Builder::default();
    for seg in PathParser::from(d) {
        let seg = match seg {
            Ok(s) => s,
            Err(_) => {
                if has_overflow(d) {
                    return Err(overflow("d", d));
                }
                break;
            }
        };
        b.segment(seg);
    }
    let mut p = b.path;
    if matches!(p.elements().last(), Some(PathEl::MoveTo(_))) {
        let els = p.elements();
        let mut q = Path::new();
        for el in &els[..els.len() - 1] {
            q.push(*el);
        }
        p = q;
    }
    if !p.is_finite() {
        return Err(overflow("d", d));
    }
    Ok(if p.is_empty() { None } else { Some(p) })
}

#[derive(Default)]
struct Builder {
    path: Path,
    cur: DVec2,
    start: DVec2,
    /// Second control point of the previous cubic (for S).
    last_cubic: Option<DVec2>,
    /// Control point of the previous quadratic (for T).
    last_quad: Option<DVec2>,
    closed: bool,
}

impl Builder {
    fn last_is_move(&self) -> bool {
        matches!(self.path.elements().last(), Some(PathEl::MoveTo(_)))
    }

    fn move_to(&mut self, p: DVec2) {
        if self.last_is_move() {
            // A moveto that draws nothing is replaced by the next one.
            let els = self.path.elements();
            let mut q = Path::new();
            for el in &els[..els.len() - 1] {
                q.push(*el);
            }
            self.path = q;
        }
        self.path.push(PathEl::MoveTo(p));
        self.cur = p;
        self.start = p;
        self.closed = false;
    }

    fn segment(&mut self, seg: PathSegment) {
        use PathSegment as S;
        // A drawing command after a close starts a new subpath at the old start.
        if self.closed && !matches!(seg, S::MoveTo { .. } | S::ClosePath { .. }) {
            self.move_to(self.start);
        }
        let rel = |abs: bool, cur: DVec2, x: f64, y: f64| {
            if abs {
                DVec2::new(x, y)
            } else {
                cur + DVec2::new(x, y)
            }
        };
        let cur = self.cur;
        let (mut cubic, mut quad) = (None, None);
        match seg {
            S::MoveTo { abs, x, y } => self.move_to(rel(abs, cur, x, y)),
            S::LineTo { abs, x, y } => self.line(rel(abs, cur, x, y)),
            S::HorizontalLineTo { abs, x } => {
                self.line(DVec2::new(if abs { x } else { cur.x + x }, cur.y))
            }
            S::VerticalLineTo { abs, y } => {
                self.line(DVec2::new(cur.x, if abs { y } else { cur.y + y }))
            }
            S::CurveTo { abs, x1, y1, x2, y2, x, y } => {
                let c2 = rel(abs, cur, x2, y2);
                self.cubic(rel(abs, cur, x1, y1), c2, rel(abs, cur, x, y));
                cubic = Some(c2);
            }
            S::SmoothCurveTo { abs, x2, y2, x, y } => {
                let c1 = self.last_cubic.map_or(cur, |c| 2.0 * cur - c);
                let c2 = rel(abs, cur, x2, y2);
                self.cubic(c1, c2, rel(abs, cur, x, y));
                cubic = Some(c2);
            }
            S::Quadratic { abs, x1, y1, x, y } => {
                let c = rel(abs, cur, x1, y1);
                self.quad(c, rel(abs, cur, x, y));
                quad = Some(c);
            }
            S::SmoothQuadratic { abs, x, y } => {
                let c = self.last_quad.map_or(cur, |q| 2.0 * cur - q);
                self.quad(c, rel(abs, cur, x, y));
                quad = Some(c);
            }
            S::EllipticalArc {
                abs,
                rx,
                ry,
                x_axis_rotation,
                large_arc,
                sweep,
                x,
                y,
            } => {
                let to = rel(abs, cur, x, y);
                self.arc(rx, ry, x_axis_rotation, large_arc, sweep, to);
            }
            S::ClosePath { .. } => {
                if !self.closed && !self.path.is_empty() {
                    self.path.push(PathEl::Close);
                }
                self.cur = self.start;
                self.closed = true;
            }
        }
        self.last_cubic = cubic;
        self.last_quad = quad;
    }

    fn line(&mut self, p: DVec2) {
        self.path.push(PathEl::LineTo(p));
        self.cur = p;
    }

    fn cubic(&mut self, c1: DVec2, c2: DVec2, p: DVec2) {
        self.path.push(PathEl::CubicTo(c1, c2, p));
        self.cur = p;
    }

    fn quad(&mut self, c: DVec2, p: DVec2) {
        self.path.push(PathEl::QuadTo(c, p));
        self.cur = p;
    }

    /// An elliptical arc (SVG implementation notes B.2.4 and B.2.5) as cubics of at most
    /// 22.5° each, control distance 4/3·tan(θ/4): radial error below 1e-7 of the radius.
    fn arc(&mut self, rx: f64, ry: f64, rotation_deg: f64, large: bool, sweep: bool, to: DVec2) {
        let from = self.cur;
        if from == to {
            return;
        }
        let (mut rx, mut ry) = (rx.abs(), ry.abs());
        if rx == 0.0 || ry == 0.0 {
            self.line(to);
            return;
        }
        let (sin, cos) = rotation_deg.to_radians().sin_cos();
        let h = (from - to) / 2.0;
        let x1 = cos * h.x + sin * h.y;
        let y1 = -sin * h.x + cos * h.y;
        // Work with the half chord in radius units to stay clear of overflow in rx².
        let (mut a, mut b) = (x1 / rx, y1 / ry);
        let lambda = a * a + b * b;
        if !(lambda > 0.0) || !lambda.is_finite() {
            self.line(to);
            return;
        }
        let coef = if lambda >= 1.0 {
            let s = lambda.sqrt();
            rx *= s;
            ry *= s;
            a /= s;
            b /= s;
            0.0
        } else {
            let k = ((1.0 - lambda) / lambda).sqrt();
            if large == sweep {
                -k
            } else {
                k
            }
        };
        // Centre in the rotated frame, in radius units: (coef·b, −coef·a).
        let (ca, cb) = (coef * b, -coef * a);
        let centre_p = DVec2::new(ca * rx, cb * ry);
        let mid = (from + to) / 2.0;
        let centre = DVec2::new(cos * centre_p.x - sin * centre_p.y, sin * centre_p.x + cos * centre_p.y) + mid;
        let angle = |v: DVec2| v.y.atan2(v.x);
        let theta1 = angle(DVec2::new(a - ca, b - cb));
        let theta2 = angle(DVec2::new(-a - ca, -b - cb));
        let mut dtheta = theta2 - theta1;
        if sweep && dtheta < 0.0 {
            dtheta += TAU;
        } else if !sweep && dtheta > 0.0 {
            dtheta -= TAU;
        }
        let n = ((dtheta.abs() / FRAC_PI_8).ceil() as usize).max(1);
        let step = dtheta / n as f64;
        let k = 4.0 / 3.0 * (step / 4.0).tan();
        let map = |v: DVec2| centre + DVec2::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y);
        let point = |t: f64| map(DVec2::new(rx * t.cos(), ry * t.sin())) ;
        let tangent = |t: f64| {
            let v = DVec2::new(-rx * t.sin(), ry * t.cos());
            DVec2::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y)
        };
        let mut p0 = from;
        for i in 0..n {
            let t0 = theta1 + step * i as f64;
            let t1 = t0 + step;
            let p1 = if i + 1 == n { to } else { point(t1) };
            let c1 = p0 + k * tangent(t0);
            let c2 = p1 - k * tangent(t1);
            self.path.push(PathEl::CubicTo(c1, c2, p1));
            p0 = p1;
        }
        self.cur = to;
    }
}
