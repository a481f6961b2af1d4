//! The cone engine against an independent truth: polar integration around each pixel centre
//! with exact ray–shape intersections, written here and sharing no code with the engine's
//! tables (nor with its own quadrature); and the closed forms of DESIGN 3.4.
//!
//! Truth: for a pixel centre `c`, `v = ∫₀^{2π} Σ_{[a,b] ⊂ ray ∩ shape} (K(b) − K(a)) dθ`,
//! with `K(s) = ∫₀^{min(s,R)} f(ρ) ρ dρ` in closed form and the inside intervals of each ray
//! found exactly (ray–segment and ray–circle intersections, the winding walked along the ray
//! from the centre's own winding for paths). The θ integral is the midpoint rule on
//! `RAYS` rays: the integrand is continuous with kinks and square-root ends, so its error is
//! below 1e-5 here (checked by `truth_converges`).

use glam::DVec2;
use prefilter::engine::{ConeEngine, CoverageEngine, PrimitiveRegion};
use prefilter::pipeline::coverage_map;
use prefilter::{Coverage, FillRule, LineCap, Method, Path, Primitive};
use std::f64::consts::PI;

const RAYS: usize = 6000;
/// The bound the engine states: max error against the filter's exact integral.
const BOUND: f64 = 1e-3;

/// The filter of the truth.
#[derive(Clone, Copy)]
enum F {
    Cone,
    /// Radial Gaussian σ, truncated at 4σ and renormalised.
    Gauss(f64),
}

impl F {
    fn radius(self) -> f64 {
        match self {
            F::Cone => 1.0,
            F::Gauss(s) => 4.0 * s,
        }
    }
    /// ∫₀^s f(ρ) ρ dρ.
    fn k(self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.radius());
        match self {
            F::Cone => 3.0 / PI * (s * s / 2.0 - s * s * s / 3.0),
            F::Gauss(sig) => {
                let z = 1.0 - (-8.0f64).exp();
                (1.0 - (-s * s / (2.0 * sig * sig)).exp()) / (2.0 * PI * z)
            }
        }
    }
}

/// A shape the truth can cut rays with.
enum Shape {
    /// Closed polygons under a fill rule.
    Polygons(Vec<Vec<DVec2>>, FillRule),
    /// The union of convex polygons and discs (a capsule, a line with caps).
    Union(Vec<Vec<DVec2>>, Vec<(DVec2, f64)>),
    /// `inner ≤ |p − q| ≤ outer`.
    Ring(DVec2, f64, f64),
}

/// Ray `c + ρd` against the circle: the ρ interval inside (may be empty).
fn circle_hit(c: DVec2, d: DVec2, q: DVec2, r: f64) -> Option<(f64, f64)> {
    let v = c - q;
    let b = v.dot(d);
    let disc = b * b - (v.length_squared() - r * r);
    if disc <= 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (a, e) = (-b - s, -b + s);
    (e > 0.0).then_some((a.max(0.0), e))
}

/// Ray against a convex polygon (either orientation): the ρ interval inside.
fn convex_hit(c: DVec2, d: DVec2, poly: &[DVec2]) -> Option<(f64, f64)> {
    let n = poly.len();
    let area: f64 = (0..n).map(|i| poly[i].perp_dot(poly[(i + 1) % n])).sum();
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        // Inside: area.signum() · cross(b − a, p − a) ≥ 0.
        let e = b - a;
        let g0 = area.signum() * e.perp_dot(c - a);
        let g1 = area.signum() * e.perp_dot(d);
        if g1 == 0.0 {
            if g0 < 0.0 {
                return None;
            }
            continue;
        }
        let t = -g0 / g1;
        if g1 > 0.0 {
            lo = lo.max(t);
        } else {
            hi = hi.min(t);
        }
    }
    (lo < hi).then_some((lo, hi))
}

/// Winding number of `p` (rightward ray, half-open in y).
fn winding(contours: &[Vec<DVec2>], p: DVec2) -> i32 {
    let mut w = 0;
    for c in contours {
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            if (a.y <= p.y) != (b.y <= p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if x > p.x {
                    w += if b.y > a.y { 1 } else { -1 };
                }
            }
        }
    }
    w
}

fn inside(rule: FillRule, w: i32) -> bool {
    match rule {
        FillRule::NonZero => w != 0,
        FillRule::EvenOdd => w % 2 != 0,
    }
}

/// The truth at pixel centre `c`.
fn truth(shape: &Shape, f: F, c: DVec2) -> f64 {
    truth_on(shape, f, c, None)
}

/// The truth at pixel centre `c` of the shape clipped to the canvas `[0, w] × [0, h]`
/// (when given) over the filter's mass on the canvas: each ray is cut where it leaves the
/// canvas (which is convex and holds `c`).
fn truth_on(shape: &Shape, f: F, c: DVec2, canvas: Option<(f64, f64)>) -> f64 {
    let exit = |d: DVec2| {
        let Some((w, h)) = canvas else {
            return f64::INFINITY;
        };
        let side = |p: f64, v: f64, hi: f64| {
            if v > 0.0 {
                (hi - p) / v
            } else if v < 0.0 {
                -p / v
            } else {
                f64::INFINITY
            }
        };
        side(c.x, d.x, w).min(side(c.y, d.y, h))
    };
    let mut mass = 0.0;
    let r = f.radius();
    let w0 = match shape {
        Shape::Polygons(cs, _) => winding(cs, c),
        _ => 0,
    };
    let mut total = 0.0;
    let mut hits: Vec<(f64, i32)> = Vec::new();
    for k in 0..RAYS {
        let th = 2.0 * PI * (k as f64 + 0.5) / RAYS as f64;
        let d = DVec2::new(th.cos(), th.sin());
        let limit = exit(d);
        let f = Clipped(f, limit);
        mass += f.k(r);
        let mut along = 0.0;
        match shape {
            Shape::Polygons(cs, rule) => {
                hits.clear();
                for poly in cs {
                    for i in 0..poly.len() {
                        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                        let e = b - a;
                        let den = d.perp_dot(e);
                        if den == 0.0 {
                            continue;
                        }
                        let rho = (a - c).perp_dot(e) / den;
                        let s = (a - c).perp_dot(d) / den;
                        if rho > 0.0 && (0.0..1.0).contains(&s) {
                            hits.push((rho, -(den.signum() as i32)));
                        }
                    }
                }
                hits.sort_by(|p, q| p.0.total_cmp(&q.0));
                let mut w = w0;
                let mut start = if inside(*rule, w) { Some(0.0) } else { None };
                for &(rho, dw) in &hits {
                    if rho > r {
                        break;
                    }
                    w += dw;
                    match (start, inside(*rule, w)) {
                        (Some(s0), false) => {
                            along += f.k(rho) - f.k(s0);
                            start = None;
                        }
                        (None, true) => start = Some(rho),
                        _ => {}
                    }
                }
                if let Some(s0) = start {
                    along += f.k(r) - f.k(s0);
                }
            }
            Shape::Union(polys, discs) => {
                let mut iv: Vec<(f64, f64)> = polys
                    .iter()
                    .filter_map(|p| convex_hit(c, d, p))
                    .chain(discs.iter().filter_map(|&(q, rr)| circle_hit(c, d, q, rr)))
                    .collect();
                iv.sort_by(|p, q| p.0.total_cmp(&q.0));
                let mut cur: Option<(f64, f64)> = None;
                for (a, b) in iv {
                    cur = match cur {
                        Some((x, y)) if a <= y => Some((x, y.max(b))),
                        Some((x, y)) => {
                            along += f.k(y) - f.k(x);
                            Some((a, b))
                        }
                        None => Some((a, b)),
                    };
                }
                if let Some((x, y)) = cur {
                    along += f.k(y) - f.k(x);
                }
            }
            Shape::Ring(q, inner, outer) => {
                if let Some((a, b)) = circle_hit(c, d, *q, *outer) {
                    along += f.k(b) - f.k(a);
                    if let Some((a, b)) = circle_hit(c, d, *q, *inner) {
                        along -= f.k(b) - f.k(a);
                    }
                }
            }
        }
        total += along;
    }
    match canvas {
        Some(_) => total / mass,
        None => total * 2.0 * PI / RAYS as f64,
    }
}

/// The filter's `K` with the ray cut at `limit`.
#[derive(Clone, Copy)]
struct Clipped(F, f64);

impl Clipped {
    fn k(self, s: f64) -> f64 {
        self.0.k(s.min(self.1))
    }
}

fn centre(i: usize, w: u32) -> DVec2 {
    DVec2::new((i % w as usize) as f64 + 0.5, (i / w as usize) as f64 + 0.5)
}

/// Max |engine − truth| over the pixels where either is nonzero, visiting every `step`-th.
fn worst(got: &[f64], shape: &Shape, f: F, w: u32, step: usize) -> (f64, usize) {
    let mut out = (0.0, 0);
    let mut n = 0;
    for (i, &g) in got.iter().enumerate() {
        let c = centre(i, w);
        // Candidates: engine nonzero, or a pixel next to one.
        if g == 0.0 && !near_nonzero(got, i, w) {
            continue;
        }
        n += 1;
        if n % step != 0 {
            continue;
        }
        let e = (g - truth(shape, f, c)).abs();
        if e > out.0 {
            out = (e, i);
        }
    }
    out
}

fn near_nonzero(got: &[f64], i: usize, w: u32) -> bool {
    let (w, h) = (w as i64, (got.len() as i64) / w as i64);
    let (x, y) = (i as i64 % w, i as i64 / w);
    (-2..=2).any(|dy| {
        (-2..=2).any(|dx| {
            let (a, b) = (x + dx, y + dy);
            a >= 0 && b >= 0 && a < w && b < h && got[(b * w + a) as usize] != 0.0
        })
    })
}

fn primitive(p: Primitive, w: u32, h: u32) -> Vec<f64> {
    let mut e = ConeEngine::new();
    e.prepare();
    let mut out = Coverage::default();
    e.fill_primitive(
        &PrimitiveRegion {
            primitive: p,
            width: w,
            height: h,
            rows: 0..h,
        },
        &mut out,
    );
    out.to_dense(w, h)
}

fn polygon_path(cs: &[Vec<DVec2>]) -> Path {
    let mut p = Path::new();
    for c in cs {
        p.move_to(c[0].x, c[0].y);
        for q in &c[1..] {
            p.line_to(q.x, q.y);
        }
        p.close();
    }
    p
}

fn general(
    engine: &mut dyn CoverageEngine,
    cs: &[Vec<DVec2>],
    rule: FillRule,
    w: u32,
    h: u32,
) -> Vec<f64> {
    coverage_map(engine, &polygon_path(cs), rule, w, h, 1e-3)
}

/// The corners of the butt (or square: `ext` = half width) band of a line.
fn band(p0: DVec2, p1: DVec2, width: f64, ext: f64) -> Vec<DVec2> {
    let u = (p1 - p0).normalize_or(DVec2::X);
    let n = DVec2::new(-u.y, u.x) * 0.5 * width;
    let (a, b) = (p0 - ext * u, p1 + ext * u);
    vec![a + n, b + n, b - n, a - n]
}

fn line_shape(p0: DVec2, p1: DVec2, width: f64, cap: LineCap) -> Shape {
    match cap {
        LineCap::Butt => Shape::Union(vec![band(p0, p1, width, 0.0)], vec![]),
        LineCap::Square => Shape::Union(vec![band(p0, p1, width, 0.5 * width)], vec![]),
        _ => Shape::Union(
            vec![band(p0, p1, width, 0.0)],
            vec![(p0, 0.5 * width), (p1, 0.5 * width)],
        ),
    }
}

#[test]
fn truth_converges() {
    // The truth itself: a half-plane against E(d), a disc against a finer rule.
    let half = Shape::Union(
        vec![vec![
            DVec2::new(10.25, -100.0),
            DVec2::new(200.0, -100.0),
            DVec2::new(200.0, 100.0),
            DVec2::new(10.25, 100.0),
        ]],
        vec![],
    );
    // E(0.25) = 0.27573 (DESIGN 3.4).
    let v = truth(&half, F::Cone, DVec2::new(10.0, 0.3));
    assert!((v - 0.27573).abs() < 1e-5, "{v}");
    let half = Shape::Polygons(
        vec![vec![
            DVec2::new(10.5, -100.0),
            DVec2::new(200.0, -100.0),
            DVec2::new(200.0, 100.0),
            DVec2::new(10.5, 100.0),
        ]],
        FillRule::NonZero,
    );
    let v = truth(&half, F::Cone, DVec2::new(10.0, 0.3));
    assert!((v - 0.11007).abs() < 1e-5, "{v}");
    let v = truth(&half, F::Gauss(0.5), DVec2::new(10.5 - 1e-9, 0.3));
    assert!((v - 0.5).abs() < 1e-5, "{v}");
}

#[test]
fn closed_forms_through_the_engine() {
    // E(0.25), E(0.5): the edge of a large rectangle 0.25 and 0.5 px from a pixel centre,
    // through the rectangle primitive (corner table) and the general route (edge table).
    let (w, h) = (30, 20);
    let mut cone = ConeEngine::new();
    for (d, want) in [(0.25, 0.27573), (0.5, 0.11007)] {
        let (min, max) = (DVec2::new(10.5 + d, -50.0), DVec2::new(100.0, 100.0));
        let p = primitive(Primitive::Rect { min, max }, w, h);
        let got = p[(10 * w + 10) as usize];
        assert!((got - want).abs() < 2e-5, "rect primitive E({d}) = {got}");
        let rect = vec![vec![
            min,
            DVec2::new(max.x, min.y),
            max,
            DVec2::new(min.x, max.y),
        ]];
        let g = general(&mut cone, &rect, FillRule::NonZero, w, h);
        let got = g[(10 * w + 10) as usize];
        assert!((got - want).abs() < 2e-5, "general E({d}) = {got}");
    }
    // Gupta–Sproull's unit-width line at distance 0: I(0) = 0.7799.
    let line = Primitive::Line {
        p0: DVec2::new(-5.0, 10.5),
        p1: DVec2::new(40.0, 10.5),
        width: 1.0,
        cap: LineCap::Butt,
    };
    let got = primitive(line, w, h)[(10 * w + 12) as usize];
    assert!((got - 0.7799).abs() < 5e-5, "I(0) = {got}");
}

#[test]
fn lines_at_100_angles_widths_caps_and_ends() {
    let (w, h) = (40, 40);
    let mut max_err: f64 = 0.0;
    let widths = [0.1, 0.37, 1.0, 2.5, 7.0, 20.0];
    let caps = [LineCap::Butt, LineCap::Square, LineCap::Round];
    for k in 0..100 {
        let a = 2.0 * PI * k as f64 / 100.0 + 0.013;
        let u = DVec2::new(a.cos(), a.sin());
        // Sub-pixel offsets from the angle; the line short enough to show both ends.
        let mid = DVec2::new(
            20.0 + 0.37 * (k % 7) as f64 / 7.0,
            20.0 + 0.61 * (k % 5) as f64 / 5.0,
        );
        let width = widths[k % widths.len()];
        let cap = caps[k % 3];
        let len = 3.0 + (k % 4) as f64 * 1.7;
        let (p0, p1) = (mid - 0.5 * len * u, mid + 0.5 * len * u);
        let got = primitive(Primitive::Line { p0, p1, width, cap }, w, h);
        let shape = line_shape(p0, p1, width, cap);
        let step = if width > 5.0 { 7 } else { 1 };
        let (e, i) = worst(&got, &shape, F::Cone, w, step);
        assert!(
            e <= BOUND,
            "angle {k} width {width} {cap:?}: error {e} at pixel {i}"
        );
        max_err = max_err.max(e);
    }
    eprintln!("lines: max error {max_err:.2e}");
}

#[test]
fn lines_across_the_canvas_border() {
    // Lines of every cap and width crossing a side or a corner of the canvas (or ending
    // just inside it): every pixel against the truth clipped to the canvas.
    let (w, h) = (24, 20);
    let mut max_err: f64 = 0.0;
    let widths = [0.2, 0.8, 1.0, 2.5, 6.0];
    let caps = [LineCap::Butt, LineCap::Square, LineCap::Round];
    let ends = [
        (DVec2::new(-3.0, 4.3), DVec2::new(9.1, 11.7)),
        (DVec2::new(21.3, 17.9), DVec2::new(26.5, 23.2)),
        (DVec2::new(12.2, 0.4), DVec2::new(17.7, 0.9)),
        (DVec2::new(0.6, 19.2), DVec2::new(8.0, 14.1)),
        (DVec2::new(5.5, -2.0), DVec2::new(5.9, 25.0)),
    ];
    for k in 0..45 {
        let (p0, p1) = ends[k % ends.len()];
        let width = widths[(k / 3) % widths.len()];
        let cap = caps[k % 3];
        let got = primitive(Primitive::Line { p0, p1, width, cap }, w, h);
        let shape = line_shape(p0, p1, width, cap);
        for (i, &g) in got.iter().enumerate() {
            let c = centre(i, w);
            if g == 0.0 && !near_nonzero(&got, i, w) {
                continue;
            }
            let want = truth_on(&shape, F::Cone, c, Some((w as f64, h as f64)));
            let e = (g - want).abs();
            assert!(
                e <= BOUND,
                "line {k} width {width} {cap:?}: error {e} at pixel {i}"
            );
            max_err = max_err.max(e);
        }
    }
    eprintln!("lines across the border: max error {max_err:.2e}");
}

#[test]
fn butt_and_square_lines_through_the_general_route() {
    let (w, h) = (32, 32);
    let mut cone = ConeEngine::new();
    for k in 0..24 {
        let a = PI * k as f64 / 24.0 + 0.05;
        let u = DVec2::new(a.cos(), a.sin());
        let mid = DVec2::new(16.13, 15.71);
        let width = [0.25, 1.0, 3.3][k % 3];
        let ext = if k % 2 == 0 { 0.0 } else { 0.5 * width };
        let poly = band(mid - 5.0 * u, mid + 5.0 * u, width, ext);
        let got = general(
            &mut cone,
            std::slice::from_ref(&poly),
            FillRule::NonZero,
            w,
            h,
        );
        let shape = Shape::Union(vec![poly], vec![]);
        let (e, i) = worst(&got, &shape, F::Cone, w, 1);
        assert!(e <= BOUND, "line {k}: error {e} at pixel {i}");
    }
}

#[test]
fn discs_and_rings_from_0_3_to_500_px() {
    let mut max_err: f64 = 0.0;
    let radii: [f64; 9] = [0.3, 0.7, 1.0, 1.6, 3.2, 9.7, 31.0, 120.0, 500.0];
    for (k, &r) in radii.iter().enumerate() {
        let size = (2.0 * r + 8.0).ceil() as u32;
        let q = DVec2::new(
            size as f64 / 2.0 + 0.137 * k as f64,
            size as f64 / 2.0 - 0.291,
        );
        let step = 1 + (r as usize) / 4;
        for inner in [0.0, 0.6 * r, (r - 0.4).max(0.0)] {
            let got = primitive(
                Primitive::Circle {
                    center: q,
                    inner,
                    outer: r,
                },
                size,
                size,
            );
            let (e, i) = worst(&got, &Shape::Ring(q, inner, r), F::Cone, size, step);
            assert!(e <= BOUND, "ring {inner}..{r}: error {e} at pixel {i}");
            max_err = max_err.max(e);
        }
    }
    eprintln!("discs and rings: max error {max_err:.2e}");
}

fn star(cx: f64, cy: f64, r: f64, points: usize, skip: usize) -> Vec<DVec2> {
    (0..points)
        .map(|k| {
            let a = 2.0 * PI * (k * skip) as f64 / points as f64 + 0.1;
            DVec2::new(cx + r * a.sin(), cy - r * a.cos())
        })
        .collect()
}

/// A regular polygon of `n` vertices (clockwise on screen).
fn ring(cx: f64, cy: f64, r: f64, n: usize) -> Vec<DVec2> {
    (0..n)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / n as f64 + 0.05;
            DVec2::new(cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

fn general_cases() -> Vec<(&'static str, Vec<Vec<DVec2>>)> {
    let sq = |x: f64, y: f64, s: f64| {
        vec![
            DVec2::new(x, y),
            DVec2::new(x + s, y),
            DVec2::new(x + s, y + s),
            DVec2::new(x, y + s),
        ]
    };
    vec![
        ("pentagram", vec![star(16.3, 15.8, 12.0, 5, 2)]),
        ("heptagram", vec![star(16.1, 16.2, 13.0, 7, 3)]),
        // Two squares overlapping, same orientation (winding 2 in the overlap).
        ("overlap", vec![sq(4.3, 5.1, 14.17), sq(11.7, 9.4, 13.07)]),
        // A thin sliver and a square drawn twice over.
        (
            "twice",
            vec![
                sq(6.2, 6.7, 9.27),
                sq(6.2, 6.7, 9.27),
                vec![
                    DVec2::new(2.1, 27.3),
                    DVec2::new(29.7, 25.1),
                    DVec2::new(29.8, 25.4),
                ],
            ],
        ),
        // A bow-tie: windings +1 and −1.
        (
            "bow-tie",
            vec![vec![
                DVec2::new(4.2, 5.3),
                DVec2::new(27.9, 26.1),
                DVec2::new(27.6, 4.9),
                DVec2::new(4.4, 25.7),
            ]],
        ),
        // Many edges through few pixels: a 40-point star with a tiny core.
        ("spiky", vec![star(16.05, 15.95, 11.0, 41, 20)]),
        // A square and the same square reversed (winding 0 everywhere), beside two squares
        // sharing an edge and a triangle sharing two edges with them (collinear pieces of
        // opposite and equal directions).
        (
            "retraced and shared",
            vec![
                sq(3.25, 3.75, 10.0),
                sq(3.25, 3.75, 10.0).into_iter().rev().collect(),
                sq(16.25, 4.75, 6.0),
                sq(22.25, 4.75, 6.0),
                vec![
                    DVec2::new(16.25, 10.75),
                    DVec2::new(22.25, 10.75),
                    DVec2::new(22.25, 16.75),
                ],
            ],
        ),
        // Finely flattened nested rings of one orientation, 0.35 px apart (windings up to 3,
        // some twenty segments within a pixel's reach), and a thin comb.
        (
            "fine rings",
            vec![
                ring(11.3, 20.7, 0.6, 90),
                ring(11.3, 20.7, 0.95, 90),
                ring(11.3, 20.7, 1.3, 90),
                (0..24)
                    .flat_map(|k| {
                        let x = 18.1 + 0.45 * k as f64;
                        let y = if k % 2 == 0 { 19.2 } else { 28.9 };
                        [DVec2::new(x, y), DVec2::new(x + 0.2, y)]
                    })
                    .collect(),
            ],
        ),
        // One contour spiralling three turns around a pixel centre within its reach, closed
        // by a straight line back across the turns (a chain that turns more than once).
        (
            "spiral",
            vec![(0..=216)
                .map(|k| {
                    let a = 2.0 * PI * k as f64 / 72.0 + 0.3;
                    let r = 0.15 + 0.25 * k as f64 / 72.0;
                    DVec2::new(25.5 + 0.013 + r * a.cos(), 24.5 + 0.007 + r * a.sin())
                })
                .collect()],
        ),
    ]
}

#[test]
fn general_paths_both_rules_self_overlapping() {
    let (w, h) = (32, 32);
    let mut cone = ConeEngine::new();
    let mut max_err: f64 = 0.0;
    for (name, cs) in general_cases() {
        for rule in [FillRule::NonZero, FillRule::EvenOdd] {
            let got = general(&mut cone, &cs, rule, w, h);
            let shape = Shape::Polygons(cs.clone(), rule);
            let (e, i) = worst(&got, &shape, F::Cone, w, 1);
            assert!(e <= BOUND, "{name} {rule:?}: error {e} at pixel {i}");
            max_err = max_err.max(e);
        }
    }
    eprintln!("general paths: max error {max_err:.2e}");
}

#[test]
fn gaussian_through_the_same_edge_machinery() {
    let (w, h) = (32, 32);
    let mut g = ConeEngine::gaussian(0.5).unwrap();
    assert!(!g.claims(prefilter::PrimitiveKind::Line));
    let mut max_err: f64 = 0.0;
    for (name, cs) in general_cases().into_iter().take(4) {
        for rule in [FillRule::NonZero, FillRule::EvenOdd] {
            let got = general(&mut g, &cs, rule, w, h);
            let shape = Shape::Polygons(cs.clone(), rule);
            let (e, i) = worst(&got, &shape, F::Gauss(0.5), w, 3);
            assert!(
                e <= BOUND,
                "gaussian {name} {rule:?}: error {e} at pixel {i}"
            );
            max_err = max_err.max(e);
        }
    }
    eprintln!("gaussian paths: max error {max_err:.2e}");
}

#[test]
fn against_supersampling_with_the_canvas_border() {
    // Shapes crossing the canvas border: both engines divide by the filter's mass on the
    // canvas there, so they agree within supersampling's error at N = 128.
    let (w, h) = (36, 30);
    let mut cone: Box<dyn CoverageEngine> = "cone".parse::<Method>().unwrap().engine().unwrap();
    let mut ss = "supersample:128:cone"
        .parse::<Method>()
        .unwrap()
        .engine()
        .unwrap();
    let disc = Path::circle(2.3, 14.6, 9.4);
    let a = coverage_map(&mut *cone, &disc, FillRule::NonZero, w, h, 1e-4);
    let b = coverage_map(&mut *ss, &disc, FillRule::NonZero, w, h, 1e-4);
    let err = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(
        err < 2.5e-3,
        "disc at the border vs supersample:128:cone: {err}"
    );
    // The disc primitive agrees with its general route, border pixels included.
    let p = primitive(
        Primitive::Circle {
            center: DVec2::new(2.3, 14.6),
            inner: 0.0,
            outer: 9.4,
        },
        w,
        h,
    );
    let err = a
        .iter()
        .zip(&p)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(
        err < 3e-4,
        "disc primitive vs general route at the border: {err}"
    );
    // A star across the top-right corner under even-odd.
    let s = polygon_path(&[star(30.2, 3.1, 14.0, 5, 2)]);
    let a = coverage_map(&mut *cone, &s, FillRule::EvenOdd, w, h, 1e-4);
    let b = coverage_map(&mut *ss, &s, FillRule::EvenOdd, w, h, 1e-4);
    let err = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(
        err < 2.5e-3,
        "star at the border vs supersample:128:cone: {err}"
    );
}

#[test]
fn far_offsets_tiny_and_huge_radii_zero_length_lines() {
    let (w, h) = (24, 24);
    // A disc of radius 1e6 whose centre is 1e6 + 12.3 px left of x = 0: its edge crosses
    // the canvas at x ≈ 12.3 (curvature 1e-6); the value is E of the distance.
    let q = DVec2::new(-1e6 + 12.3, 12.0);
    let got = primitive(
        Primitive::Circle {
            center: q,
            inner: 0.0,
            outer: 1e6,
        },
        w,
        h,
    );
    for x in 10..15u32 {
        let c = DVec2::new(x as f64 + 0.5, 12.5);
        let d = (c - q).length() - 1e6;
        let e = 1.0 - cone_e(-d);
        let v = got[(12 * w + x) as usize];
        assert!((v - e).abs() < 2e-4, "huge disc at x {x}: {v} vs {e}");
    }
    // A line from 1e7 px away to 1e7 px away, crossing the canvas.
    let line = Primitive::Line {
        p0: DVec2::new(-1e7, 11.8),
        p1: DVec2::new(1e7, 11.8),
        width: 1.0,
        cap: LineCap::Round,
    };
    let got = primitive(line, w, h);
    for y in 9..15u32 {
        let t = (y as f64 + 0.5 - 11.8).abs();
        let want = cone_e(t - 0.5) - cone_e(t + 0.5);
        let v = got[(y * w + 7) as usize];
        assert!((v - want).abs() < 1e-4, "far line row {y}: {v} vs {want}");
    }
    // The same band 1 px wide as a polygon through the general route (clipped to the
    // canvas by the pipeline, then boundary pieces in local coordinates).
    let band_1e7 = vec![vec![
        DVec2::new(-1e7, 11.3),
        DVec2::new(1e7, 11.3),
        DVec2::new(1e7, 12.3),
        DVec2::new(-1e7, 12.3),
    ]];
    let mut cone = ConeEngine::new();
    let got = general(&mut cone, &band_1e7, FillRule::NonZero, w, h);
    for y in 9..15u32 {
        let t = (y as f64 + 0.5 - 11.8).abs();
        let want = cone_e(t - 0.5) - cone_e(t + 0.5);
        let v = got[(y * w + 7) as usize];
        assert!((v - want).abs() < 1e-4, "far band row {y}: {v} vs {want}");
    }
    // A speck 0.02 px square through the general route, against the polar truth.
    let speck = vec![vec![
        DVec2::new(9.31, 8.77),
        DVec2::new(9.33, 8.77),
        DVec2::new(9.33, 8.79),
        DVec2::new(9.31, 8.79),
    ]];
    let got = general(&mut cone, &speck, FillRule::NonZero, w, h);
    let (e, _) = worst(
        &got,
        &Shape::Polygons(speck, FillRule::NonZero),
        F::Cone,
        w,
        1,
    );
    assert!(e < 1e-6, "speck: {e}");
    // Tiny radius: a disc of 0.01 px.
    let q = DVec2::new(11.3, 12.6);
    let got = primitive(
        Primitive::Circle {
            center: q,
            inner: 0.0,
            outer: 0.01,
        },
        w,
        h,
    );
    let (e, _) = worst(&got, &Shape::Ring(q, 0.0, 0.01), F::Cone, w, 1);
    assert!(e < 1e-6, "tiny disc: {e}");
    // Zero-length lines: butt draws nothing, round a disc, square a square.
    let p = DVec2::new(10.4, 12.2);
    let zero = |cap| {
        primitive(
            Primitive::Line {
                p0: p,
                p1: p,
                width: 3.0,
                cap,
            },
            w,
            h,
        )
    };
    assert!(zero(LineCap::Butt).iter().all(|v| *v == 0.0));
    let (e, _) = worst(
        &zero(LineCap::Round),
        &Shape::Ring(p, 0.0, 1.5),
        F::Cone,
        w,
        1,
    );
    assert!(e <= BOUND, "zero-length round: {e}");
    let sq = Shape::Union(
        vec![band(p - DVec2::X * 1.5, p + DVec2::X * 1.5, 3.0, 0.0)],
        vec![],
    );
    let (e, _) = worst(&zero(LineCap::Square), &sq, F::Cone, w, 1);
    assert!(e <= BOUND, "zero-length square: {e}");
}

/// E(d) of DESIGN 3.4, written out again here.
fn cone_e(d: f64) -> f64 {
    if d < 0.0 {
        return 1.0 - cone_e(-d);
    }
    if d >= 1.0 {
        return 0.0;
    }
    if d == 0.0 {
        return 0.5;
    }
    let s = (1.0 - d * d).sqrt();
    (d.acos() - 2.0 * d * s + d.powi(3) * ((1.0 + s) / d).ln()) / PI
}

#[test]
fn lattice_sum_of_the_cone() {
    // A speck of radius 0.02 px: the sum of its pixels is its area times the lattice sum
    // Σ f(c − p) (averaged over the speck), which is 3/π = 0.955 at a pixel centre and
    // 4·3/π·(1 − √½) = 1.119 at a corner (DESIGN 3.4): the cone does not sum to 1 over the
    // grid, so "sum of pixels = area" holds only on average over offsets.
    let (w, h) = (12, 12);
    let r = 0.02;
    let area = PI * r * r;
    for (p, lattice) in [
        (DVec2::new(6.5, 6.5), 3.0 / PI),
        (DVec2::new(6.0, 6.0), 12.0 / PI * (1.0 - 0.5f64.sqrt())),
    ] {
        let got = primitive(
            Primitive::Circle {
                center: p,
                inner: 0.0,
                outer: r,
            },
            w,
            h,
        );
        let sum: f64 = got.iter().sum();
        let want: f64 = (0..(w * h) as usize)
            .map(|i| centre(i, w))
            .filter(|c| (*c - p).length() < 1.1)
            .map(|c| truth(&Shape::Ring(p, 0.0, r), F::Cone, c))
            .sum();
        assert!(
            (sum - want).abs() < 1e-3 * area,
            "{p}: sum {sum} vs truth {want}"
        );
        assert!(
            (want / area - lattice).abs() < 0.02,
            "{p}: {} vs {lattice}",
            want / area
        );
    }
}

#[test]
fn primitives_through_the_pipeline_match_the_general_route() {
    // A stroked line and a stroked circle in a scene: the primitives (tables) against the
    // same items through the general route (flattened outline, edge table).
    use prefilter::{Color, RenderOptions, Scene, Shape as S, StrokeStyle};
    let mut scene = Scene::new(40.0, 40.0);
    let mut l = Path::new();
    l.move_to(5.3, 7.1).line_to(33.8, 29.4);
    for (path, cap) in [
        (l, LineCap::Square),
        (Path::circle(20.2, 19.7, 11.3), LineCap::Butt),
    ] {
        let pen = StrokeStyle {
            width: 2.3,
            cap,
            ..StrokeStyle::default()
        };
        scene.push(S::stroke(path, pen, Color::BLACK));
    }
    let m: Method = "cone".parse().unwrap();
    assert_eq!(m.claims().len(), 3);
    let img = prefilter::render(&scene, &m, &RenderOptions::default()).unwrap();
    // The general route for the same outlines.
    let mut cone = ConeEngine::new();
    let mut sum = vec![0.0; 1600];
    for item in [
        {
            let mut p = Path::new();
            let poly = band(DVec2::new(5.3, 7.1), DVec2::new(33.8, 29.4), 2.3, 1.15);
            p.move_to(poly[0].x, poly[0].y);
            for q in &poly[1..] {
                p.line_to(q.x, q.y);
            }
            p.close();
            p
        },
        Primitive::Circle {
            center: DVec2::new(20.2, 19.7),
            inner: 10.15,
            outer: 12.45,
        }
        .ring_outline()
        .unwrap()
        .0,
    ] {
        let c = coverage_map(&mut cone, &item, FillRule::NonZero, 40, 40, 1e-4);
        for (s, v) in sum.iter_mut().zip(c) {
            // Source-over of black coverage: alpha = 1 − (1 − a)(1 − b).
            *s = 1.0 - (1.0 - *s) * (1.0 - v);
        }
    }
    let mut worst_px: f64 = 0.0;
    for y in 0..40 {
        for x in 0..40 {
            let a = img.pixel(x, y)[3] as f64;
            worst_px = worst_px.max((a - sum[(y * 40 + x) as usize]).abs());
        }
    }
    assert!(
        worst_px < 1e-3,
        "pipeline primitives vs general route: {worst_px}"
    );
}
