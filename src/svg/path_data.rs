//! Path data (the `d` attribute) to a [`Path`], in f64.

use super::units::{has_overflow, overflow};
use crate::budget::{bytes_of, Budget};
use crate::geometry::{Path, PathEl};
use crate::Result;
use glam::DVec2;
use std::f64::consts::{FRAC_PI_8, TAU};
use svgtypes::{PathParser, PathSegment};

/// Elements one path data segment can add: an arc makes up to 16 cubics, and a drawing
/// command after a close first repeats the move.
const MAX_ELEMENTS_PER_SEGMENT: usize = 17;

/// Path data (`d`) to a path: every command, absolute and relative, implicit repetitions,
/// S/T reflections, arcs as cubics. Data after an error is dropped (SVG renders up to it);
/// an overflowing number is an error. `None` when nothing is drawn.
///
/// The elements are built in place, in one vector whose growth is charged to `budget` before
/// it happens; the path keeps 56 bytes per element (the slack is given back at the end).
pub(crate) fn parse_path_data(d: &str, budget: &Budget) -> Result<Option<Path>> {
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
        b.reserve(budget)?;
        b.segment(seg);
    }
    let mut els = b.els;
    if matches!(els.last(), Some(PathEl::MoveTo(_))) {
        els.pop();
    }
    let slack = els.capacity() - els.len();
    els.shrink_to_fit();
    budget.release(bytes_of::<PathEl>(slack));
    let p = Path::from_elements(els);
    if !p.is_finite() {
        return Err(overflow("d", d));
    }
    Ok(if p.is_empty() { None } else { Some(p) })
}

#[derive(Default)]
struct Builder {
    els: Vec<PathEl>,
    cur: DVec2,
    start: DVec2,
    /// Second control point of the previous cubic (for S).
    last_cubic: Option<DVec2>,
    /// Control point of the previous quadratic (for T).
    last_quad: Option<DVec2>,
    closed: bool,
}

impl Builder {
    /// Room for one more segment, the growth charged to `budget` first (doubling, so the
    /// charges add up to at most twice the final size).
    fn reserve(&mut self, budget: &Budget) -> Result<()> {
        let (len, cap) = (self.els.len(), self.els.capacity());
        if len + MAX_ELEMENTS_PER_SEGMENT <= cap {
            return Ok(());
        }
        let grown = (2 * cap).max(len + MAX_ELEMENTS_PER_SEGMENT).max(64);
        budget.charge("path data", bytes_of::<PathEl>(grown - cap))?;
        self.els.reserve_exact(grown - len);
        Ok(())
    }

    fn move_to(&mut self, p: DVec2) {
        // A moveto that draws nothing is replaced by the next one.
        if matches!(self.els.last(), Some(PathEl::MoveTo(_))) {
            self.els.pop();
        }
        self.els.push(PathEl::MoveTo(p));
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
            S::CurveTo {
                abs,
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => {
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
                if !self.closed && !self.els.is_empty() {
                    self.els.push(PathEl::Close);
                }
                self.cur = self.start;
                self.closed = true;
            }
        }
        self.last_cubic = cubic;
        self.last_quad = quad;
    }

    fn line(&mut self, p: DVec2) {
        self.els.push(PathEl::LineTo(p));
        self.cur = p;
    }

    fn cubic(&mut self, c1: DVec2, c2: DVec2, p: DVec2) {
        self.els.push(PathEl::CubicTo(c1, c2, p));
        self.cur = p;
    }

    fn quad(&mut self, c: DVec2, p: DVec2) {
        self.els.push(PathEl::QuadTo(c, p));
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
        if lambda <= 0.0 || !lambda.is_finite() {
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
        let centre = DVec2::new(
            cos * centre_p.x - sin * centre_p.y,
            sin * centre_p.x + cos * centre_p.y,
        ) + mid;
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
        let point = |t: f64| map(DVec2::new(rx * t.cos(), ry * t.sin()));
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
            self.els.push(PathEl::CubicTo(c1, c2, p1));
            p0 = p1;
        }
        self.cur = to;
    }
}
