//! The stress catalogue (issue 4, item 1): stiff and extreme scenes, each one black draw item
//! on a transparent canvas, with its expected coverage from an independent reference or a
//! closed form, and the bound the exact engine is held to.
//!
//! Every case is built here once and used three ways: through the API
//! ([`prefilter::render`] on [`Case::scene`]), as an SVG file through the binary
//! ([`Case::svg`], tests/stress_svg.rs), and through tiny-skia (measured, not bounded).
//!
//! # Truth
//!
//! The expected coverage is computed from the geometry the input really holds (the f64
//! values of the path and transform), in device space, by code that shares nothing with the
//! crate: [`super::reference`] (i_overlay's fill-rule resolve, then per-pixel clipping; or
//! clipping a simple polygon; or exact slabs where i_overlay's integer grid would merge
//! features; or a row-bucketed copy of its slab reference for finely sampled curves), or closed forms (discs, rectangles). Curves are flattened here, uniformly in t
//! with many points, and the engine renders them at a tolerance of 1e-6 px.
//!
//! # Bounds
//!
//! Unless a case says otherwise: max |exact − truth| ≤ 1e-5 per pixel and relative area
//! error |Σ exact − area| / area ≤ 1e-6 (for an empty truth: Σ exact ≤ 1e-6 px²). Cases with
//! a wider bound give the reason in [`Bound::why`].

use super::reference::{
    add_pixel_areas, coverage_overlay, coverage_slabs, shoelace, Contour, Pt, Rule,
};
use super::to_path;
use glam::{DAffine2, DVec2};
use prefilter::{Color, ElementKind, FillRule, Path, PathEl, RenderOptions, Scene, Shape};
use prefilter::{LineCap, LineJoin};
use prefilter::{StrokeStyle, Style};
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;

/// The campaign's per-pixel bound.
pub const MAX_ABS: f64 = 1e-5;
/// The campaign's relative area bound.
pub const REL_AREA: f64 = 1e-6;
/// Flattening tolerance for the cases with curves, in px.
pub const FINE: f64 = 1e-6;
/// Points per curve in the reference's own flattening (uniform in t).
const REF_STEPS: usize = 8192;

// ---------------------------------------------------------------------------------------
// Cases.

/// What a result is compared with.
#[derive(Clone, Debug)]
pub struct Truth {
    /// Expected coverage of the pixels where it is not zero, by `y · width + x`.
    pub pixels: HashMap<u64, f64>,
    /// The exact area of the fill region on the canvas, in px².
    pub area: f64,
    /// Where the truth comes from.
    pub source: &'static str,
}

impl Truth {
    /// From a dense row-major array over the whole canvas.
    pub fn dense(values: &[f64], area: f64, source: &'static str) -> Self {
        let pixels = values
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(i, v)| (i as u64, *v))
            .collect();
        Truth {
            pixels,
            area,
            source,
        }
    }

    /// From a dense array whose sum is the area.
    pub fn dense_summed(values: &[f64], source: &'static str) -> Self {
        let area = sum(values.iter().copied());
        Self::dense(values, area, source)
    }
}

/// The bound a case is held to.
#[derive(Clone, Debug)]
pub struct Bound {
    pub max_abs: f64,
    /// Relative area error, or the absolute one in px² when the truth is empty.
    pub rel_area: f64,
    /// Why the bound differs from the campaign's, if it does.
    pub why: String,
}

impl Default for Bound {
    fn default() -> Self {
        Bound {
            max_abs: MAX_ABS,
            rel_area: REL_AREA,
            why: String::new(),
        }
    }
}

/// One scene of the catalogue.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: &'static str,
    /// What it stresses.
    pub what: String,
    pub width: u32,
    pub height: u32,
    /// The draw item, in user space.
    pub path: Path,
    /// The element it stands for (a circle keeps its kind, as an SVG `<circle>` does).
    pub kind: ElementKind,
    pub transform: DAffine2,
    pub style: Style,
    /// Flattening tolerance in device pixels.
    pub tolerance: f64,
    pub truth: Truth,
    pub bound: Bound,
    /// `Err(reason)` when the case does not go through the command line.
    pub cli: Result<(), &'static str>,
    /// `Err(reason)` when the case does not go through tiny-skia.
    pub tiny_skia: Result<(), &'static str>,
    /// Whether the API run may allocate the canvas (`prefilter::render`); otherwise it
    /// uses the engine's sparse output directly.
    pub dense_api: bool,
}

impl Case {
    fn new(name: &'static str, what: impl Into<String>, w: u32, h: u32) -> Self {
        Case {
            name,
            what: what.into(),
            width: w,
            height: h,
            path: Path::new(),
            kind: ElementKind::Path,
            transform: DAffine2::IDENTITY,
            style: Style::Fill(FillRule::NonZero),
            tolerance: prefilter::DEFAULT_TOLERANCE,
            truth: Truth {
                pixels: HashMap::new(),
                area: 0.0,
                source: "",
            },
            bound: Bound::default(),
            cli: Ok(()),
            tiny_skia: Ok(()),
            dense_api: true,
        }
    }

    /// The draw item as a scene shape (black, opaque).
    pub fn shape(&self) -> Shape {
        Shape {
            path: self.path.clone(),
            transform: self.transform,
            style: self.style.clone(),
            paint: Color::BLACK.into(),
            kind: self.kind,
            antialias: true,
        }
    }

    /// The scene: one shape on a `width × height` canvas.
    pub fn scene(&self) -> Scene {
        let mut s = Scene::new(self.width as f64, self.height as f64);
        s.push(self.shape());
        s
    }

    /// Render options: the case's tolerance, everything else default.
    pub fn options(&self) -> RenderOptions {
        RenderOptions {
            tolerance: self.tolerance,
            ..RenderOptions::default()
        }
    }

    /// The command-line arguments after `render IN -o OUT`.
    pub fn cli_args(&self) -> Vec<String> {
        vec!["--tolerance".into(), format!("{:e}", self.tolerance)]
    }

    /// The same scene as SVG text. Every number is written so that it parses back to the
    /// same f64 (the shortest round-trip form), so the binary sees the API's geometry.
    pub fn svg(&self) -> String {
        let mut s = String::with_capacity(64 + 24 * self.path.elements().len());
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}">"#,
            self.width, self.height
        );
        if let ElementKind::Circle { cx, cy, r } = self.kind {
            let _ = write!(
                s,
                "\n<circle cx=\"{}\" cy=\"{}\" r=\"{}\"",
                num(cx),
                num(cy),
                num(r)
            );
        } else {
            s.push_str("\n<path d=\"");
            write_path_data(&mut s, &self.path);
            s.push('"');
        }
        if self.transform != DAffine2::IDENTITY {
            let m = self.transform.to_cols_array();
            s.push_str(" transform=\"matrix(");
            for (i, v) in m.iter().enumerate() {
                if i > 0 {
                    s.push(' ');
                }
                s.push_str(&num(*v));
            }
            s.push_str(")\"");
        }
        match &self.style {
            Style::Fill(rule) => {
                let rule = match rule {
                    FillRule::NonZero => "nonzero",
                    FillRule::EvenOdd => "evenodd",
                };
                let _ = write!(s, r#" fill="black" fill-rule="{rule}""#);
            }
            Style::Stroke(st) => {
                let cap = match st.cap {
                    LineCap::Butt => "butt",
                    LineCap::Round => "round",
                    LineCap::Square => "square",
                };
                let join = match st.join {
                    LineJoin::Miter => "miter",
                    LineJoin::Round => "round",
                    LineJoin::Bevel => "bevel",
                };
                let _ = write!(
                    s,
                    r#" fill="none" stroke="black" stroke-width="{}" stroke-linecap="{cap}" stroke-linejoin="{join}" stroke-miterlimit="{}""#,
                    num(st.width),
                    num(st.miter_limit)
                );
            }
        }
        s.push_str("/>\n</svg>\n");
        s
    }
}

/// The shortest text that parses back to `v` exactly (positional or exponent form).
pub fn num(v: f64) -> String {
    let a = format!("{v}");
    let b = format!("{v:e}");
    if a.len() <= b.len() {
        a
    } else {
        b
    }
}

/// SVG path data for `path`, absolute commands, repeated `L` letters left out.
fn write_path_data(s: &mut String, path: &Path) {
    let mut last_was_line = false;
    let pt = |s: &mut String, p: DVec2| {
        s.push_str(&num(p.x));
        s.push(' ');
        s.push_str(&num(p.y));
    };
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(p) => {
                s.push('M');
                pt(s, p);
                last_was_line = false;
            }
            PathEl::LineTo(p) => {
                s.push(if last_was_line { ' ' } else { 'L' });
                pt(s, p);
                last_was_line = true;
            }
            PathEl::QuadTo(c, p) => {
                s.push('Q');
                pt(s, c);
                s.push(' ');
                pt(s, p);
                last_was_line = false;
            }
            PathEl::CubicTo(c1, c2, p) => {
                s.push('C');
                pt(s, c1);
                s.push(' ');
                pt(s, c2);
                s.push(' ');
                pt(s, p);
                last_was_line = false;
            }
            PathEl::Close => {
                s.push('Z');
                last_was_line = false;
            }
        }
    }
}

/// A builder with its name. Each is a function so that a test builds only its own case.
pub type Builder = fn() -> Case;

/// Calls `$m! { name name … }` with every case of the catalogue: the one list that the
/// catalogue and the tests (one `#[test]` per case) are generated from.
#[macro_export]
macro_rules! for_each_stress_case {
    ($m:ident) => {
        $m! {
            sliver_h_1e_6 sliver_h_1e_9 sliver_h_1e_12
            sliver_v_1e_6 sliver_v_1e_9 sliver_v_1e_12
            tilted_h_1e_12 tilted_v_1e_12
            sliver_diagonal_1e_6_wide sliver_1e_3_across_250
            specks_1e_6 specks_1e_4 specks_1e_2 specks_1000_in_one_pixel
            crowd_nonzero crowd_evenodd stripe_fan_nonzero stripe_fan_evenodd
            huge_1e7 huge_1e7_rotated huge_1e15 huge_minus_1e15
            scale_1e_6 scale_1e6 scale_1e_6_circle
            star_nonzero star_evenodd stripes_nonzero stripes_evenodd
            cancel_exact_nonzero cancel_exact_evenodd cancel_shifted_1e_9 hole_opposite
            zero_length_repeated_nonzero zero_length_repeated_evenodd
            collinear_spikes_nonzero collinear_spikes_evenodd
            curve_coincident_controls curve_cusp curve_loop_nonzero curve_loop_evenodd
            curve_fold_back_collinear curve_fold_back_quad curve_hairpin
            circle_1e6_segments speck_on_8192_canvas speck_on_4096x64_canvas
            stroke_zero_width stroke_hairline_1e_9 stroke_very_wide stroke_wide_circle
            miter_spike miter_bevel miter_spike_2deg stroke_scale_1e6 stroke_scale_1e_6
            stroke_at_1e7
        }
    };
}

macro_rules! catalogue {
    ($($name:ident)*) => {
        /// Every case, by name, in catalogue order.
        pub const CASES: &[(&str, Builder)] = &[$((stringify!($name), $name as Builder)),*];
    };
}
crate::for_each_stress_case!(catalogue);

/// The case called `name`.
pub fn build(name: &str) -> Case {
    let (_, b) = CASES
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no stress case {name}"));
    let case = b();
    assert_eq!(case.name, name, "builder names its case");
    case
}

// ---------------------------------------------------------------------------------------
// Small tools.

/// A deterministic generator (SplitMix64), so every run builds the same scenes.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
}

/// A sum with compensation (Neumaier), for areas over many pixels.
pub fn sum(values: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for v in values {
        let t = s + v;
        c += if s.abs() >= v.abs() {
            (s - t) + v
        } else {
            (v - t) + s
        };
        s = t;
    }
    s + c
}

/// The spacing of f64 values at `v`.
fn ulp(v: f64) -> f64 {
    let v = v.abs();
    f64::from_bits(v.to_bits() + 1) - v
}

fn rule_of(r: FillRule) -> Rule {
    r.into()
}

fn rule_word(r: FillRule) -> &'static str {
    match r {
        FillRule::NonZero => "nonzero",
        FillRule::EvenOdd => "even-odd",
    }
}

/// `poly` with its orientation made positive (clockwise on screen).
fn positive(mut poly: Contour) -> Contour {
    if shoelace(&poly) < 0.0 {
        poly.reverse();
    }
    poly
}

/// Star polygon {n/k} centred at `c` with radius `r`.
fn star(c: Pt, r: f64, n: usize, k: usize, phase: f64) -> Contour {
    (0..n)
        .map(|i| {
            let a = phase + TAU * (i * k % n) as f64 / n as f64;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect()
}

/// A rectangle of length `len` and width `wid` centred at `c`, its long side at angle `a`.
fn stripe(c: Pt, len: f64, wid: f64, a: f64) -> Contour {
    let (d, n) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
    let (l, w) = (0.5 * len, 0.5 * wid);
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(u, v)| {
            [
                c[0] + u * l * d[0] + v * w * n[0],
                c[1] + u * l * d[1] + v * w * n[1],
            ]
        })
        .collect()
}

fn map(contours: &[Contour], f: impl Fn(Pt) -> Pt) -> Vec<Contour> {
    contours
        .iter()
        .map(|c| c.iter().map(|&p| f(p)).collect())
        .collect()
}

/// Per-pixel areas of disjoint simple polygons (each counted positive), on `w × h`.
fn disjoint_areas(polys: &[Contour], w: usize, h: usize) -> Vec<f64> {
    let mut acc = vec![0.0; w * h];
    for p in polys {
        add_pixel_areas(p, shoelace(p).signum(), w, h, &mut acc);
    }
    acc
}

/// i_overlay + clipping, with the area summed from the pixels.
fn overlay_truth(device: &[Contour], rule: FillRule, w: u32, h: u32) -> Truth {
    let v = coverage_overlay(device, rule_of(rule), w as usize, h as usize);
    Truth::dense_summed(&v, "i_overlay resolve + per-pixel clipping")
}

/// Set the case's item to filled polygons (user space) under `transform`.
fn fill_polygons(case: &mut Case, user: &[Contour], transform: DAffine2, rule: FillRule) {
    case.path = to_path(user);
    case.transform = transform;
    case.style = Style::Fill(rule);
}

/// The point of a cubic Bézier at `t` (Bernstein form, in f64).
fn cubic_at(p: [Pt; 4], t: f64) -> Pt {
    let s = 1.0 - t;
    let (b0, b1, b2, b3) = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t);
    [
        b0 * p[0][0] + b1 * p[1][0] + b2 * p[2][0] + b3 * p[3][0],
        b0 * p[0][1] + b1 * p[1][1] + b2 * p[2][1] + b3 * p[3][1],
    ]
}

/// `path` (lines and curves, user space = device space) as polygons: every curve sampled at
/// [`REF_STEPS`] uniform steps of t, independently of the crate's flattening.
fn reference_polygons(path: &Path) -> Vec<Contour> {
    let mut out: Vec<Contour> = Vec::new();
    let mut cur: Contour = Vec::new();
    let mut last = [0.0, 0.0];
    let v = |p: DVec2| [p.x, p.y];
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(p) => {
                if cur.len() > 1 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
                last = v(p);
                cur.push(last);
            }
            PathEl::LineTo(p) => {
                last = v(p);
                cur.push(last);
            }
            PathEl::QuadTo(c, p) => {
                // Degree elevation: the same curve as a cubic.
                let (c, p) = (v(c), v(p));
                let c1 = [
                    last[0] + 2.0 / 3.0 * (c[0] - last[0]),
                    last[1] + 2.0 / 3.0 * (c[1] - last[1]),
                ];
                let c2 = [
                    p[0] + 2.0 / 3.0 * (c[0] - p[0]),
                    p[1] + 2.0 / 3.0 * (c[1] - p[1]),
                ];
                let q = [last, c1, c2, p];
                cur.extend((1..REF_STEPS).map(|i| cubic_at(q, i as f64 / REF_STEPS as f64)));
                cur.push(p);
                last = p;
            }
            PathEl::CubicTo(c1, c2, p) => {
                let q = [last, v(c1), v(c2), v(p)];
                cur.extend((1..REF_STEPS).map(|i| cubic_at(q, i as f64 / REF_STEPS as f64)));
                cur.push(v(p));
                last = v(p);
            }
            PathEl::Close => {
                if cur.len() > 1 {
                    out.push(std::mem::take(&mut cur));
                }
                if let Some(&first) = out.last().and_then(|c| c.first()) {
                    last = first;
                }
            }
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

// ---------------------------------------------------------------------------------------
// Closed forms: discs and rectangles.

/// `∫₀ˣ √(r² − t²) dt = (x·s + r²·asin(x/r)) / 2` with `s = √(r² − x²)`, for |x| ≤ r.
/// `asin(x/r)` is taken as `atan2(x, s)` with `s = √((r − x)(r + x))`: `asin` near ±1 would
/// turn the rounding of `x/r` into an error of r²·√ε (2e-4 px² at r = 120).
fn f_circle(r: f64, x: f64) -> f64 {
    let x = x.clamp(-r, r);
    let s = ((r - x) * (r + x)).max(0.0).sqrt();
    0.5 * (x * s + r * r * x.atan2(s))
}

/// `∫ₐᵇ min(max(s(x), lo), hi) dx` with `s(x) = √(r² − x²)`: split where `s` crosses `lo`
/// or `hi`; on each part the integrand is `lo`, `hi` or `s`.
fn int_clamped(r: f64, a: f64, b: f64, lo: f64, hi: f64) -> f64 {
    let mut xs = vec![a, b];
    for v in [lo, hi] {
        if 0.0 < v && v < r {
            let x = (r * r - v * v).sqrt();
            xs.extend([-x, x]);
        }
    }
    xs.retain(|&x| a <= x && x <= b);
    xs.sort_by(f64::total_cmp);
    let mut total = 0.0;
    for w in xs.windows(2) {
        let (u, v) = (w[0], w[1]);
        if v <= u {
            continue;
        }
        let m = if (u + (v - u) / 3.0).abs() > (u + 2.0 * (v - u) / 3.0).abs() {
            u + (v - u) / 3.0
        } else {
            u + 2.0 * (v - u) / 3.0
        };
        let s = (r * r - m * m).max(0.0).sqrt();
        total += if s <= lo {
            lo * (v - u)
        } else if s >= hi {
            hi * (v - u)
        } else {
            f_circle(r, v) - f_circle(r, u)
        };
    }
    total
}

/// Area of the disc (centre `c`, radius `r`) inside `[x0, x1] × [y0, y1]`.
fn disc_in_rect(c: Pt, r: f64, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let (a, b) = ((x0 - c[0]).max(-r), (x1 - c[0]).min(r));
    if b <= a {
        return 0.0;
    }
    let (lo, hi) = (y0 - c[1], y1 - c[1]);
    // Length of [−s, s] ∩ [lo, hi] = clamp(s, lo, hi) − clamp(−s, lo, hi).
    int_clamped(r, a, b, lo, hi) + int_clamped(r, a, b, -hi, -lo)
}

/// Per-pixel coverage of a disc on `w × h`, as a sparse map.
fn disc_pixels(c: Pt, r: f64, w: u32, h: u32) -> HashMap<u64, f64> {
    let mut out = HashMap::new();
    let x_lo = (c[0] - r).floor().max(0.0) as u32;
    let x_hi = ((c[0] + r).ceil().max(0.0) as u32).min(w);
    let y_lo = (c[1] - r).floor().max(0.0) as u32;
    let y_hi = ((c[1] + r).ceil().max(0.0) as u32).min(h);
    for y in y_lo..y_hi {
        for x in x_lo..x_hi {
            let (x0, y0) = (x as f64, y as f64);
            let near = |v0: f64, cv: f64| (cv - v0).clamp(0.0, 1.0) + v0 - cv;
            let far = |v0: f64, cv: f64| (v0 - cv).abs().max((v0 + 1.0 - cv).abs());
            let (nx, ny) = (near(x0, c[0]), near(y0, c[1]));
            let v = if nx * nx + ny * ny >= r * r {
                0.0
            } else {
                let (fx, fy) = (far(x0, c[0]), far(y0, c[1]));
                if fx * fx + fy * fy <= r * r {
                    1.0
                } else {
                    disc_in_rect(c, r, x0, y0, x0 + 1.0, y0 + 1.0)
                }
            };
            if v != 0.0 {
                out.insert(y as u64 * w as u64 + x as u64, v);
            }
        }
    }
    out
}

/// The disc's area on the canvas (π r² when it lies inside).
fn disc_area_on_canvas(c: Pt, r: f64, w: u32, h: u32) -> f64 {
    disc_in_rect(c, r, 0.0, 0.0, w as f64, h as f64)
}

// ---------------------------------------------------------------------------------------
// Stroke regions, analytically.

/// The region a polyline stroke covers (butt caps; miter joins where the miter ratio
/// 1/sin(θ/2) is within `limit`, bevels otherwise): one rectangle per segment and one join
/// polygon per inner vertex, each oriented positive, to be united under nonzero.
fn stroke_region(pts: &[Pt], width: f64, limit: f64) -> Vec<Contour> {
    let h = 0.5 * width;
    let dir = |a: Pt, b: Pt| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l = dx.hypot(dy);
        [dx / l, dy / l]
    };
    let perp = |d: Pt| [-d[1], d[0]];
    let add = |p: Pt, v: Pt, s: f64| [p[0] + s * v[0], p[1] + s * v[1]];
    let mut out = Vec::new();
    for s in pts.windows(2) {
        let n = perp(dir(s[0], s[1]));
        out.push(positive(vec![
            add(s[0], n, h),
            add(s[1], n, h),
            add(s[1], n, -h),
            add(s[0], n, -h),
        ]));
    }
    for t in pts.windows(3) {
        let (d1, d2) = (dir(t[0], t[1]), dir(t[1], t[2]));
        let cross = d1[0] * d2[1] - d1[1] * d2[0];
        if cross == 0.0 {
            continue;
        }
        // The outer side is away from the turn.
        let side = -cross.signum();
        let (n1, n2) = (perp(d1), perp(d2));
        let (a, b) = (add(t[1], n1, side * h), add(t[1], n2, side * h));
        // Tip: a + u·d1 = b − v·d2.
        let (rx, ry) = (b[0] - a[0], b[1] - a[1]);
        let den = d1[0] * (-d2[1]) - d1[1] * (-d2[0]);
        let u = (rx * (-d2[1]) - ry * (-d2[0])) / den;
        let tip = add(a, d1, u);
        let cos_theta = -(d1[0] * d2[0] + d1[1] * d2[1]);
        let ratio = 1.0 / (0.5 * (1.0 - cos_theta)).sqrt();
        let join = if ratio <= limit {
            vec![t[1], a, tip, b]
        } else {
            vec![t[1], a, b]
        };
        out.push(positive(join));
    }
    out
}

fn polyline_path(pts: &[Pt]) -> Path {
    let mut p = Path::new();
    p.move_to(pts[0][0], pts[0][1]);
    for q in &pts[1..] {
        p.line_to(q[0], q[1]);
    }
    p
}

fn stroke_style(width: f64, join: LineJoin, limit: f64) -> Style {
    Style::Stroke(StrokeStyle {
        width,
        cap: LineCap::Butt,
        join,
        miter_limit: limit,
        dashes: Vec::new().into(),
        dash_offset: 0.0,
    })
}

// ---------------------------------------------------------------------------------------
// Slivers.

/// A wedge of slope `s` that crosses a pixel boundary halfway along its length `len`:
/// triangle A = (x0, m − sL/2), B = (x0 + L, m + sL/2), C = (x0 + L, m − sL/2), in
/// (along, across) coordinates; `vertical` swaps the axes.
fn sliver(name: &'static str, s: f64, vertical: bool) -> Case {
    let (x0, len, m) = (1.3, 61.9, 8.0);
    let e = 0.5 * s * len;
    let tri = vec![[x0, m - e], [x0 + len, m + e], [x0 + len, m - e]];
    let swap = |c: Contour| -> Contour {
        if vertical {
            c.into_iter().map(|p| [p[1], p[0]]).collect()
        } else {
            c
        }
    };
    let tri = swap(tri);
    let (w, h) = if vertical { (16, 64) } else { (64, 16) };
    let mut case = Case::new(
        name,
        format!(
            "near-{} wedge, slope {s:e} over {len} px, area {:.3e} px², crossing a pixel boundary",
            if vertical { "vertical" } else { "horizontal" },
            s * len * len / 2.0
        ),
        w,
        h,
    );
    let v = disjoint_areas(std::slice::from_ref(&tri), w as usize, h as usize);
    case.truth = Truth::dense(
        &v,
        shoelace(&tri).abs(),
        "per-pixel clipping of the triangle",
    );
    // f64 holds a coordinate near y = 8 to half a unit in the last place, 8.9e-16 px. Each
    // of the 62 pixel boundaries the slanted edge crosses is a rounded crossing (in the
    // engine and in the reference alike), which can move that pixel's area by up to
    // 8.9e-16 px × 1 px: against a wedge of 1.9e-9 px² that is 3e-5 in all.
    let resolution = 62.0 * 0.5 * ulp(m) / case.truth.area;
    if resolution > 0.1 * REL_AREA {
        case.bound.rel_area = REL_AREA + resolution;
        case.bound.why = format!(
            "f64 holds the edge near y = {m} to ±{:.1e} px: 62 rounded pixel-boundary \
             crossings of a {:.1e} px² wedge allow {resolution:.1e}",
            0.5 * ulp(m),
            case.truth.area
        );
    }
    fill_polygons(&mut case, &[tri], DAffine2::IDENTITY, FillRule::NonZero);
    case
}

fn sliver_h_1e_6() -> Case {
    sliver("sliver_h_1e_6", 1e-6, false)
}
fn sliver_h_1e_9() -> Case {
    sliver("sliver_h_1e_9", 1e-9, false)
}
fn sliver_h_1e_12() -> Case {
    sliver("sliver_h_1e_12", 1e-12, false)
}
fn sliver_v_1e_6() -> Case {
    sliver("sliver_v_1e_6", 1e-6, true)
}
fn sliver_v_1e_9() -> Case {
    sliver("sliver_v_1e_9", 1e-9, true)
}
fn sliver_v_1e_12() -> Case {
    sliver("sliver_v_1e_12", 1e-12, true)
}

/// A wide box whose top (or left) edge has slope 1e-12 and crosses a pixel boundary.
fn tilted(name: &'static str, vertical: bool) -> Case {
    let e = 0.5e-12 * 61.9;
    let mut quad = vec![[1.3, 8.0 - e], [63.2, 8.0 + e], [63.2, 13.7], [1.3, 13.7]];
    let (w, h) = if vertical { (16, 64) } else { (64, 16) };
    if vertical {
        quad = quad.into_iter().map(|p| [p[1], p[0]]).collect();
    }
    let mut case = Case::new(
        name,
        "wide box whose long edge has slope 1e-12 and crosses a pixel boundary",
        w,
        h,
    );
    let v = disjoint_areas(std::slice::from_ref(&quad), w as usize, h as usize);
    case.truth = Truth::dense(&v, shoelace(&quad).abs(), "per-pixel clipping of the box");
    fill_polygons(&mut case, &[quad], DAffine2::IDENTITY, FillRule::EvenOdd);
    case
}

fn tilted_h_1e_12() -> Case {
    tilted("tilted_h_1e_12", false)
}
fn tilted_v_1e_12() -> Case {
    tilted("tilted_v_1e_12", true)
}

fn sliver_diagonal_1e_6_wide() -> Case {
    let mut case = Case::new(
        "sliver_diagonal_1e_6_wide",
        "parallelogram 1e-6 px wide and 70 px long at 37°",
        64,
        64,
    );
    let s = stripe([31.7, 32.3], 70.0, 1e-6, 37f64.to_radians());
    let v = disjoint_areas(std::slice::from_ref(&s), 64, 64);
    case.truth = Truth::dense(&v, shoelace(&s).abs(), "per-pixel clipping");
    fill_polygons(&mut case, &[s], DAffine2::IDENTITY, FillRule::NonZero);
    case
}

fn sliver_1e_3_across_250() -> Case {
    let mut case = Case::new(
        "sliver_1e_3_across_250",
        "sliver 1e-3 px tall across 250 px, slope 8.4e-5 (DESIGN 3.6)",
        256,
        8,
    );
    let q = vec![
        [3.1, 3.9995],
        [253.1, 4.0205],
        [253.1, 4.0215],
        [3.1, 4.0005],
    ];
    let v = disjoint_areas(std::slice::from_ref(&q), 256, 8);
    case.truth = Truth::dense(&v, shoelace(&q).abs(), "per-pixel clipping");
    fill_polygons(&mut case, &[q], DAffine2::IDENTITY, FillRule::NonZero);
    case
}

// ---------------------------------------------------------------------------------------
// Specks.

/// Disjoint triangles of area `area`, one per cell of a unit lattice offset by half a pixel
/// (so many straddle pixel boundaries), random shape, rotation and orientation.
fn specks(name: &'static str, area: f64, rule: FillRule) -> Case {
    let n = 63usize;
    let mut rng = Rng::new(area.to_bits());
    let side = (4.0 * area / 3f64.sqrt()).sqrt();
    let mut polys = Vec::new();
    for j in 0..n {
        for i in 0..n {
            // An equilateral triangle of the given area, rotated; its circumradius is
            // side/√3, so it fits in a cell when placed within [r, 1 − r].
            let r = side / 3f64.sqrt();
            let c = [
                0.5 + i as f64 + rng.range(r, 1.0 - r),
                0.5 + j as f64 + rng.range(r, 1.0 - r),
            ];
            let mut tri = star(c, r, 3, 1, rng.range(0.0, TAU));
            if rng.f64() < 0.5 {
                tri.reverse();
            }
            polys.push(tri);
        }
    }
    let mut case = Case::new(
        name,
        format!(
            "{} disjoint specks of area {area:e} px² ({}), either orientation",
            n * n,
            rule_word(rule)
        ),
        64,
        64,
    );
    let v = disjoint_areas(&polys, 64, 64);
    let area_total = sum(polys.iter().map(|p| shoelace(p).abs()));
    case.truth = Truth::dense(&v, area_total, "per-pixel clipping of each speck");
    fill_polygons(&mut case, &polys, DAffine2::IDENTITY, rule);
    case
}

fn specks_1e_6() -> Case {
    specks("specks_1e_6", 1e-6, FillRule::NonZero)
}
fn specks_1e_4() -> Case {
    specks("specks_1e_4", 1e-4, FillRule::EvenOdd)
}
fn specks_1e_2() -> Case {
    specks("specks_1e_2", 1e-2, FillRule::NonZero)
}

fn specks_1000_in_one_pixel() -> Case {
    let mut rng = Rng::new(1000);
    let mut polys = Vec::new();
    // A 32 × 32 lattice inside pixel (5, 5); 1000 of its cells hold a square of 1e-6 px².
    let cell = 1.0 / 32.0;
    let side = 1e-3;
    for k in 0..1000 {
        let (i, j) = ((k % 32) as f64, (k / 32) as f64);
        let x = 5.0 + i * cell + rng.range(0.0, cell - side);
        let y = 5.0 + j * cell + rng.range(0.0, cell - side);
        let mut sq = vec![[x, y], [x + side, y], [x + side, y + side], [x, y + side]];
        if k % 3 == 0 {
            sq.reverse();
        }
        polys.push(sq);
    }
    let mut case = Case::new(
        "specks_1000_in_one_pixel",
        "1000 disjoint squares of 1e-6 px² inside one pixel, mixed orientation",
        12,
        12,
    );
    let v = disjoint_areas(&polys, 12, 12);
    let area = sum(polys.iter().map(|p| shoelace(p).abs()));
    case.truth = Truth::dense(&v, area, "per-pixel clipping of each square");
    fill_polygons(&mut case, &polys, DAffine2::IDENTITY, FillRule::NonZero);
    case
}

// ---------------------------------------------------------------------------------------
// Many contours through one pixel.

fn crowd(name: &'static str, rule: FillRule) -> Case {
    let mut rng = Rng::new(77);
    let tris: Vec<Contour> = (0..100)
        .map(|_| {
            (0..3)
                .map(|_| [rng.range(9.2, 11.8), rng.range(9.2, 11.8)])
                .collect()
        })
        .collect();
    let mut case = Case::new(
        name,
        format!(
            "100 random triangles within 2.6 px, both orientations ({})",
            rule_word(rule)
        ),
        24,
        24,
    );
    case.truth = overlay_truth(&tris, rule, 24, 24);
    fill_polygons(&mut case, &tris, DAffine2::IDENTITY, rule);
    case
}

fn crowd_nonzero() -> Case {
    crowd("crowd_nonzero", FillRule::NonZero)
}
fn crowd_evenodd() -> Case {
    crowd("crowd_evenodd", FillRule::EvenOdd)
}

fn stripe_fan(name: &'static str, rule: FillRule) -> Case {
    let c = [12.37, 12.61];
    let stripes: Vec<Contour> = (0..60)
        .map(|k| {
            let s = stripe(c, 20.0, 0.3, 0.01 + k as f64 * PI / 60.0);
            if k % 2 == 1 {
                s.into_iter().rev().collect()
            } else {
                s
            }
        })
        .collect();
    let mut case = Case::new(
        name,
        format!(
            "60 stripes 0.3 px wide crossing in one pixel, alternating orientation ({})",
            rule_word(rule)
        ),
        24,
        24,
    );
    case.truth = overlay_truth(&stripes, rule, 24, 24);
    fill_polygons(&mut case, &stripes, DAffine2::IDENTITY, rule);
    case
}

fn stripe_fan_nonzero() -> Case {
    stripe_fan("stripe_fan_nonzero", FillRule::NonZero)
}
fn stripe_fan_evenodd() -> Case {
    stripe_fan("stripe_fan_evenodd", FillRule::EvenOdd)
}

// ---------------------------------------------------------------------------------------
// Huge coordinates and extreme scales, brought onto the canvas by the transform.

/// The test figure of these cases, in device space on 32 × 32: a heptagram {7/3} and a
/// reversed pentagram overlapping it (windings from −1 to 3).
fn figure() -> Vec<Contour> {
    let mut p = star([15.3, 16.1], 13.7, 5, 2, 0.3);
    p.reverse();
    vec![star([16.2, 15.4], 14.3, 7, 3, 0.1), p]
}

/// Figure drawn at user coordinates `device + offset`, with `translate(−offset)`.
fn huge(name: &'static str, offset: [f64; 2], rule: FillRule, what: &str) -> Case {
    let user = map(&figure(), |p| [p[0] + offset[0], p[1] + offset[1]]);
    // The geometry the input holds: each user coordinate is the f64 nearest to the intended
    // one; subtracting the offset is exact (Sterbenz), as the engine's translation is.
    let device = map(&user, |p| [p[0] - offset[0], p[1] - offset[1]]);
    let mut case = Case::new(name, what, 32, 32);
    case.truth = overlay_truth(&device, rule, 32, 32);
    // How far the geometry the f64 values hold is from the intended figure.
    let intended = overlay_truth(&figure(), rule, 32, 32);
    let moved = intended
        .pixels
        .iter()
        .map(|(i, v)| (case.truth.pixels.get(i).copied().unwrap_or(0.0) - v).abs())
        .chain(
            case.truth
                .pixels
                .iter()
                .filter(|(i, _)| !intended.pixels.contains_key(i))
                .map(|(_, v)| v.abs()),
        )
        .fold(0.0, f64::max);
    let _ = write!(
        case.what,
        " (held vs intended figure: up to {moved:.1e} per pixel, area {:.1e})",
        ((case.truth.area - intended.area) / intended.area).abs()
    );
    fill_polygons(
        &mut case,
        &user,
        DAffine2::from_translation(DVec2::new(-offset[0], -offset[1])),
        rule,
    );
    case
}

fn huge_1e7() -> Case {
    huge(
        "huge_1e7",
        [1e7, -1e7],
        FillRule::NonZero,
        "star pair at (+1e7, −1e7), translate back (f64 spacing there 1.9e-9 px)",
    )
}

fn huge_1e15() -> Case {
    huge(
        "huge_1e15",
        [1e15, 1e15],
        FillRule::EvenOdd,
        "star pair at (1e15, 1e15), translate back; f64 spacing there is 0.125 px, so the \
         figure is the intended one rounded to 1/8 px: truth is the geometry the f64 holds",
    )
}

fn huge_minus_1e15() -> Case {
    huge(
        "huge_minus_1e15",
        [-1e15, -1e15],
        FillRule::NonZero,
        "star pair at (−1e15, −1e15), translate back (geometry rounded to 1/8 px, as held)",
    )
}

fn huge_1e7_rotated() -> Case {
    // device = R(30°) · (user − (1e7, 1e7)); the transform is composed in f64 by glam.
    let r = DAffine2::from_angle(30f64.to_radians());
    let t = r * DAffine2::from_translation(DVec2::new(-1e7, -1e7));
    let inv = t.inverse();
    let intended = figure();
    let user = map(&intended, |p| {
        let q = inv.transform_point2(DVec2::new(p[0], p[1]));
        [q.x, q.y]
    });
    let mut case = Case::new(
        "huge_1e7_rotated",
        "star pair at 1e7 under rotate(30°)·translate(−1e7): truth is the intended figure; the \
         f64 round trip through 1e7 moves vertices by ~1e-9 px",
        32,
        32,
    );
    case.truth = overlay_truth(&intended, FillRule::NonZero, 32, 32);
    fill_polygons(&mut case, &user, t, FillRule::NonZero);
    case
}

fn scaled(name: &'static str, s: f64, rule: FillRule) -> Case {
    let intended = figure();
    let user = map(&intended, |p| [p[0] / s, p[1] / s]);
    // What the transform makes of it, in f64 (the engine computes the same products).
    let device = map(&user, |p| [p[0] * s, p[1] * s]);
    let mut case = Case::new(
        name,
        format!(
            "star pair at user scale 1/{s:e}, scale({s:e}) back ({})",
            rule_word(rule)
        ),
        32,
        32,
    );
    case.truth = overlay_truth(&device, rule, 32, 32);
    fill_polygons(
        &mut case,
        &user,
        DAffine2::from_scale(DVec2::splat(s)),
        rule,
    );
    case
}

fn scale_1e_6() -> Case {
    scaled("scale_1e_6", 1e-6, FillRule::EvenOdd)
}
fn scale_1e6() -> Case {
    scaled("scale_1e6", 1e6, FillRule::NonZero)
}

fn scale_1e_6_circle() -> Case {
    let (c, r) = ([16.3, 15.8], 12.4);
    let mut case = Case::new(
        "scale_1e_6_circle",
        "disc of radius 1.24e7 user units under scale(1e-6), 16 cubic arcs, tolerance 1e-6",
        32,
        32,
    );
    case.path = Path::circle(c[0] * 1e6, c[1] * 1e6, r * 1e6);
    case.transform = DAffine2::from_scale(DVec2::splat(1e-6));
    case.style = Style::Fill(FillRule::NonZero);
    case.tolerance = FINE;
    case.truth = Truth {
        pixels: disc_pixels(c, r, 32, 32),
        area: PI * r * r,
        source: "closed form (disc)",
    };
    case.bound.why = "Path::circle's cubic arcs lie within 1e-7·r = 1.2e-6 px of the circle".into();
    case
}

// ---------------------------------------------------------------------------------------
// Stars, stripes, cancellation.

fn star_case(name: &'static str, rule: FillRule) -> Case {
    let mut case = Case::new(
        name,
        format!(
            "heptagram {{7/3}} and reversed pentagram, windings −1..3 ({})",
            rule_word(rule)
        ),
        32,
        32,
    );
    let f = figure();
    case.truth = overlay_truth(&f, rule, 32, 32);
    fill_polygons(&mut case, &f, DAffine2::IDENTITY, rule);
    case
}

fn star_nonzero() -> Case {
    star_case("star_nonzero", FillRule::NonZero)
}
fn star_evenodd() -> Case {
    star_case("star_evenodd", FillRule::EvenOdd)
}

fn stripes_case(name: &'static str, rule: FillRule) -> Case {
    let mut rng = Rng::new(12);
    let s: Vec<Contour> = (0..12)
        .map(|k| {
            let c = [rng.range(8.0, 24.0), rng.range(8.0, 24.0)];
            let st = stripe(c, 30.0, rng.range(0.4, 3.0), rng.range(0.0, PI));
            if k % 3 == 0 {
                st.into_iter().rev().collect()
            } else {
                st
            }
        })
        .collect();
    let mut case = Case::new(
        name,
        format!(
            "12 crossing stripes, a third reversed, reaching off canvas ({})",
            rule_word(rule)
        ),
        32,
        32,
    );
    case.truth = overlay_truth(&s, rule, 32, 32);
    fill_polygons(&mut case, &s, DAffine2::IDENTITY, rule);
    case
}

fn stripes_nonzero() -> Case {
    stripes_case("stripes_nonzero", FillRule::NonZero)
}
fn stripes_evenodd() -> Case {
    stripes_case("stripes_evenodd", FillRule::EvenOdd)
}

fn cancel_exact(name: &'static str, rule: FillRule) -> Case {
    let sq = vec![[3.3, 4.1], [27.9, 4.1], [27.9, 26.2], [3.3, 26.2]];
    let tri = vec![[5.15, 28.7], [30.6, 2.35], [14.4, 17.05]];
    // The same contours reversed, starting at another vertex.
    let rev = |c: &Contour| -> Contour {
        let mut r: Contour = c.iter().rev().copied().collect();
        r.rotate_left(1);
        r
    };
    let contours = vec![sq.clone(), tri.clone(), rev(&sq), rev(&tri)];
    let mut case = Case::new(
        name,
        format!(
            "square and triangle, each also reversed: windings cancel to 0 ({})",
            rule_word(rule)
        ),
        32,
        32,
    );
    case.truth = Truth {
        pixels: HashMap::new(),
        area: 0.0,
        source: "closed form (empty)",
    };
    fill_polygons(&mut case, &contours, DAffine2::IDENTITY, rule);
    case
}

fn cancel_exact_nonzero() -> Case {
    cancel_exact("cancel_exact_nonzero", FillRule::NonZero)
}
fn cancel_exact_evenodd() -> Case {
    cancel_exact("cancel_exact_evenodd", FillRule::EvenOdd)
}

fn cancel_shifted_1e_9() -> Case {
    let (x0, y0, x1, y1) = (3.3, 4.1, 27.9, 26.2);
    let (bx0, by0, bx1, by1) = (x0 + 1e-9, y0 + 2e-9, x1 + 1e-9, y1 + 2e-9);
    let a = vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    let b: Contour = vec![[bx0, by0], [bx0, by1], [bx1, by1], [bx1, by0]];
    // Windings +1 on A \ B, −1 on B \ A, 0 on A ∩ B: nonzero covers A Δ B, four strips
    // whose sides are differences of nearby f64 values (exact).
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    let strips = vec![
        rect(x0, y0, bx0, y1),
        rect(bx0, y0, x1, by0),
        rect(x1, by0, bx1, by1),
        rect(bx0, y1, x1, by1),
    ];
    let v = disjoint_areas(&strips, 32, 32);
    let area = (bx0 - x0) * (y1 - y0)
        + (x1 - bx0) * (by0 - y0)
        + (bx1 - x1) * (by1 - by0)
        + (x1 - bx0) * (by1 - y1);
    let mut case = Case::new(
        "cancel_shifted_1e_9",
        "rectangle and its reverse shifted by (1e-9, 2e-9): only slivers of A Δ B remain",
        32,
        32,
    );
    case.truth = Truth::dense(&v, area, "closed form (four strips, clipped per pixel)");
    fill_polygons(&mut case, &[a, b], DAffine2::IDENTITY, FillRule::NonZero);
    case
}

fn hole_opposite() -> Case {
    let outer = vec![[2.2, 3.3], [29.9, 2.7], [28.4, 29.1], [3.6, 27.7]];
    let inner: Contour = star([15.9, 16.2], 9.3, 9, 4, 0.2)
        .into_iter()
        .rev()
        .collect();
    let mut case = Case::new(
        "hole_opposite",
        "quad with a reversed {9/4} star inside: windings 1, 0, −1… (nonzero)",
        32,
        32,
    );
    let c = vec![outer, inner];
    case.truth = overlay_truth(&c, FillRule::NonZero, 32, 32);
    fill_polygons(&mut case, &c, DAffine2::IDENTITY, FillRule::NonZero);
    case
}

// ---------------------------------------------------------------------------------------
// Degenerate segments.

fn zero_length_repeated(name: &'static str, rule: FillRule) -> Case {
    let (a, b, c) = ([4.3, 5.1], [27.6, 9.4], [12.2, 28.8]);
    let mut path = Path::new();
    // Every vertex repeated, a back-and-forth along A→B, a zero-length closing segment.
    path.move_to(a[0], a[1])
        .line_to(a[0], a[1])
        .line_to(b[0], b[1])
        .line_to(a[0], a[1])
        .line_to(b[0], b[1])
        .line_to(b[0], b[1])
        .line_to(c[0], c[1])
        .line_to(c[0], c[1])
        .line_to(a[0], a[1])
        .close();
    // Degenerate subpaths: a point, a zero-length line, a line there and back.
    path.move_to(20.5, 20.5).close();
    path.move_to(21.5, 3.5).line_to(21.5, 3.5).close();
    path.move_to(2.0, 30.0).line_to(30.0, 30.5).close();
    // A quadrilateral traversed twice (winding 2).
    let q = [[18.1, 14.2], [29.3, 16.8], [26.7, 27.9], [17.4, 24.6]];
    path.move_to(q[0][0], q[0][1]);
    for p in q.iter().cycle().skip(1).take(8) {
        path.line_to(p[0], p[1]);
    }
    path.close();
    let mut case = Case::new(
        name,
        format!(
            "repeated points, back-and-forth and zero-length segments, empty subpaths, a \
             contour traversed twice ({})",
            rule_word(rule)
        ),
        32,
        32,
    );
    // The same region, as the reference sees it: the triangle (the back-and-forth adds
    // nothing) and the quadrilateral twice.
    let tri = vec![a, b, c];
    let quad2: Contour = q.iter().chain(q.iter()).copied().collect();
    case.truth = overlay_truth(&[tri, quad2], rule, 32, 32);
    case.path = path;
    case.style = Style::Fill(rule);
    case
}

fn zero_length_repeated_nonzero() -> Case {
    zero_length_repeated("zero_length_repeated_nonzero", FillRule::NonZero)
}
fn zero_length_repeated_evenodd() -> Case {
    zero_length_repeated("zero_length_repeated_evenodd", FillRule::EvenOdd)
}

fn collinear_spikes(name: &'static str, rule: FillRule) -> Case {
    let (x0, y0, x1, y1) = (4.3, 5.1, 27.7, 26.9);
    let mut p = Path::new();
    p.move_to(x0, y0)
        // Out of the top edge and back (outside), along a pixel boundary.
        .line_to(16.0, y0)
        .line_to(16.0, 0.7)
        .line_to(16.0, y0)
        // Into the interior and back.
        .line_to(21.35, y0)
        .line_to(21.35, 19.8)
        .line_to(21.35, y0)
        .line_to(x1, y0)
        // A diagonal spike out of the corner and back.
        .line_to(31.2, 1.6)
        .line_to(x1, y0)
        .line_to(x1, y1)
        // A spike along the bottom edge, past the corner, back over itself.
        .line_to(x0, y1)
        .line_to(1.1, y1)
        .line_to(x0, y1)
        // A diagonal spike inside a single pixel.
        .line_to(x0 + 0.3, y1 - 0.45)
        .line_to(x0, y1)
        .close();
    let mut case = Case::new(
        name,
        format!(
            "rectangle with zero-area spikes out, in, along an edge and inside one pixel ({})",
            rule_word(rule)
        ),
        32,
        32,
    );
    let ov = |a0: f64, a1: f64, b: f64| (a1.min(b + 1.0) - a0.max(b)).max(0.0);
    let v: Vec<f64> = (0..32 * 32)
        .map(|i| ov(x0, x1, (i % 32) as f64) * ov(y0, y1, (i / 32) as f64))
        .collect();
    case.truth = Truth::dense(&v, (x1 - x0) * (y1 - y0), "closed form (rectangle)");
    case.path = p;
    case.style = Style::Fill(rule);
    case
}

fn collinear_spikes_nonzero() -> Case {
    collinear_spikes("collinear_spikes_nonzero", FillRule::NonZero)
}
fn collinear_spikes_evenodd() -> Case {
    collinear_spikes("collinear_spikes_evenodd", FillRule::EvenOdd)
}

// ---------------------------------------------------------------------------------------
// Degenerate curves (tolerance 1e-6 px; the reference samples 8192 points per curve).

fn curve_case(name: &'static str, what: &str, path: Path, rule: FillRule) -> Case {
    let mut case = Case::new(name, what, 32, 32);
    let polys = reference_polygons(&path);
    let v = coverage_slabs(&polys, rule_of(rule), 32, 32);
    case.truth = Truth::dense_summed(&v, "curves sampled at 8192 points each, exact slabs");
    case.path = path;
    case.style = Style::Fill(rule);
    case.tolerance = FINE;
    case
}

fn curve_coincident_controls() -> Case {
    let mut p = Path::new();
    p.move_to(3.3, 28.2)
        // A straight line written as a cubic with coincident control points.
        .cubic_to(3.3, 28.2, 27.7, 4.8, 27.7, 4.8)
        // A curve of zero length: all four points the same.
        .cubic_to(27.7, 4.8, 27.7, 4.8, 27.7, 4.8)
        // A quadratic whose control point is its end point.
        .quad_to(28.9, 27.1, 28.9, 27.1)
        // First control point on the start, second on the end: a real curve.
        .cubic_to(28.9, 27.1, 9.6, 16.3, 9.6, 29.4)
        // A quadratic whose control point is its start.
        .quad_to(9.6, 29.4, 3.3, 28.2)
        .close();
    curve_case(
        "curve_coincident_controls",
        "cubics and quadratics with control points on their end points, a zero-length cubic",
        p,
        FillRule::NonZero,
    )
}

fn curve_cusp() -> Case {
    let mut p = Path::new();
    p.move_to(4.2, 28.1)
        .cubic_to(28.6, 3.7, 4.2, 3.7, 28.6, 28.1)
        .close();
    curve_case(
        "curve_cusp",
        "cubic with a cusp (its derivative vanishes at t = ½)",
        p,
        FillRule::NonZero,
    )
}

fn curve_loop(name: &'static str, rule: FillRule) -> Case {
    let mut p = Path::new();
    p.move_to(6.3, 27.4)
        .cubic_to(33.1, 2.2, -2.4, 2.2, 25.9, 27.4)
        .close();
    curve_case(
        name,
        &format!(
            "cubic with a self-intersecting loop, closed by a line ({})",
            rule_word(rule)
        ),
        p,
        rule,
    )
}

fn curve_loop_nonzero() -> Case {
    curve_loop("curve_loop_nonzero", FillRule::NonZero)
}
fn curve_loop_evenodd() -> Case {
    curve_loop("curve_loop_evenodd", FillRule::EvenOdd)
}

fn curve_fold_back_collinear() -> Case {
    let mut p = Path::new();
    p.move_to(5.5, 27.5)
        .line_to(5.5, 10.5)
        // All control points on y = 10.5, out of order: the curve runs out and back along
        // the edge (zero area).
        .cubic_to(31.0, 10.5, -3.0, 10.5, 26.5, 10.5)
        .line_to(26.5, 27.5)
        .close();
    let mut case = curve_case(
        "curve_fold_back_collinear",
        "rectangle whose top edge is a collinear cubic folding back over itself",
        p,
        FillRule::NonZero,
    );
    let ov = |a0: f64, a1: f64, b: f64| (a1.min(b + 1.0) - a0.max(b)).max(0.0);
    let v: Vec<f64> = (0..32 * 32)
        .map(|i| ov(5.5, 26.5, (i % 32) as f64) * ov(10.5, 27.5, (i / 32) as f64))
        .collect();
    case.truth = Truth::dense(&v, 21.0 * 17.0, "closed form (rectangle)");
    case
}

fn curve_fold_back_quad() -> Case {
    let mut p = Path::new();
    // The control point far beyond the ends: the curve turns sharply at its tip.
    p.move_to(4.1, 29.3).quad_to(58.7, 16.2, 4.1, 3.3).close();
    curve_case(
        "curve_fold_back_quad",
        "quadratic folding back sharply (control point 54 px beyond its ends)",
        p,
        FillRule::NonZero,
    )
}

fn curve_hairpin() -> Case {
    let mut p = Path::new();
    p.move_to(3.2, 15.9)
        .cubic_to(41.3, 15.7, 41.3, 16.1, 3.2, 16.3)
        .close();
    curve_case(
        "curve_hairpin",
        "cubic hairpin 0.4 px wide at its open end, turning within a pixel at its tip",
        p,
        FillRule::EvenOdd,
    )
}

// ---------------------------------------------------------------------------------------
// Size: a million segments, a huge canvas.

/// The vertices of the million-segment circle, rounded to 6 decimals (so the SVG stays
/// short and parses back to exactly these values).
fn million_points() -> Vec<Pt> {
    let (c, r, n) = ([128.3, 127.6], 119.7, 1_000_000usize);
    // k / 10⁶ is the f64 nearest to the decimal, which is what parsing it gives.
    let round = |v: f64| (v * 1e6).round() / 1e6;
    (0..n)
        .map(|i| {
            let a = TAU * i as f64 / n as f64;
            [round(c[0] + r * a.cos()), round(c[1] + r * a.sin())]
        })
        .collect()
}

fn circle_1e6_segments() -> Case {
    let (c, r) = ([128.3, 127.6], 119.7);
    let pts = million_points();
    let area = {
        // Shoelace about the centre, compensated.
        let n = pts.len();
        0.5 * sum((0..n).map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            (a[0] - c[0]) * (b[1] - c[1]) - (b[0] - c[0]) * (a[1] - c[1])
        }))
    };
    // The closed form of the regular polygon the vertices approximate, n/2 · r² · sin(2π/n):
    // rounding the vertices to 1e-6 px moves the area by far less than the bound.
    let n = pts.len() as f64;
    let regular = 0.5 * n * r * r * (TAU / n).sin();
    let mut case = Case::new(
        "circle_1e6_segments",
        format!(
            "polygon of 1,000,000 vertices on a circle of radius 119.7 (vertices to 1e-6 px; \
             its area is the regular polygon's n/2·r²·sin(2π/n) to {:.1e}, π r² to {:.1e})",
            ((area - regular) / regular).abs(),
            ((area - PI * r * r) / (PI * r * r)).abs()
        ),
        256,
        256,
    );
    case.truth = Truth {
        pixels: disc_pixels(c, r, 256, 256),
        area,
        source: "closed form (disc per pixel; shoelace of the vertices for the area)",
    };
    case.bound.why = "per pixel against the true disc: the polygon lies within 5e-7 px of the \
                      circle (vertex rounding; sagitta 2.4e-10 px)"
        .into();
    fill_polygons(&mut case, &[pts], DAffine2::IDENTITY, FillRule::NonZero);
    case
}

/// Two small triangles in opposite corners of a `w × h` canvas.
fn corner_specks(w: u32, h: u32) -> (Vec<Contour>, f64) {
    let (fw, fh) = (w as f64, h as f64);
    let a = vec![[0.3, 0.9], [1.7, 0.2], [1.1, 1.8]];
    let b = vec![
        [fw - 1.6, fh - 0.3],
        [fw - 0.2, fh - 1.7],
        [fw - 0.9, fh - 0.1],
    ];
    let area = shoelace(&a).abs() + shoelace(&b).abs();
    (vec![a, b], area)
}

/// Per-pixel truth of the corner specks without a canvas-sized array: each speck is
/// clipped on a small canvas around it (moved by whole pixels, which is exact here).
fn corner_truth(polys: &[Contour], w: u32) -> HashMap<u64, f64> {
    let mut out = HashMap::new();
    for p in polys {
        let ox = p.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min).floor();
        let oy = p.iter().map(|q| q[1]).fold(f64::INFINITY, f64::min).floor();
        let local: Contour = p.iter().map(|q| [q[0] - ox, q[1] - oy]).collect();
        let v = disjoint_areas(std::slice::from_ref(&local), 4, 4);
        for (i, &a) in v.iter().enumerate() {
            if a != 0.0 {
                let (x, y) = (ox as u64 + (i % 4) as u64, oy as u64 + (i / 4) as u64);
                *out.entry(y * w as u64 + x).or_insert(0.0) += a;
            }
        }
    }
    out
}

fn speck_on_8192_canvas() -> Case {
    let (w, h) = (8192, 8192);
    let (polys, area) = corner_specks(w, h);
    let mut case = Case::new(
        "speck_on_8192_canvas",
        "two specks in opposite corners of an 8192 × 8192 canvas (API only: sparse output)",
        w,
        h,
    );
    case.truth = Truth {
        pixels: corner_truth(&polys, w),
        area,
        source: "per-pixel clipping",
    };
    case.cli = Err("an 8192² .npy is 1 GiB: see speck_on_4096x64_canvas");
    case.tiny_skia = Err("an 8192² tiny-skia pixmap and its f32 image take 1.25 GiB");
    case.dense_api = false;
    fill_polygons(&mut case, &polys, DAffine2::IDENTITY, FillRule::NonZero);
    case
}

fn speck_on_4096x64_canvas() -> Case {
    let (w, h) = (4096, 64);
    let (polys, area) = corner_specks(w, h);
    let mut case = Case::new(
        "speck_on_4096x64_canvas",
        "two specks in opposite corners of a 4096 × 64 canvas",
        w,
        h,
    );
    case.truth = Truth {
        pixels: corner_truth(&polys, w),
        area,
        source: "per-pixel clipping",
    };
    fill_polygons(&mut case, &polys, DAffine2::IDENTITY, FillRule::NonZero);
    case
}

// ---------------------------------------------------------------------------------------
// Strokes.

fn stroke_zero_width() -> Case {
    let mut case = Case::new(
        "stroke_zero_width",
        "polyline stroked with width 0: draws nothing",
        32,
        32,
    );
    case.path = polyline_path(&[[3.5, 4.5], [28.2, 9.1], [6.6, 27.3]]);
    case.style = stroke_style(0.0, LineJoin::Miter, 4.0);
    case.truth = Truth {
        pixels: HashMap::new(),
        area: 0.0,
        source: "closed form (empty)",
    };
    case
}

fn stroke_hairline_1e_9() -> Case {
    let (a, b) = ([3.3, 5.7], [44.1, 40.2]);
    let mut case = Case::new(
        "stroke_hairline_1e_9",
        "segment stroked 1e-9 px wide, butt caps",
        48,
        48,
    );
    case.path = polyline_path(&[a, b]);
    case.style = stroke_style(1e-9, LineJoin::Miter, 4.0);
    let region = stroke_region(&[a, b], 1e-9, 4.0);
    let v = disjoint_areas(&region, 48, 48);
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    case.truth = Truth::dense(&v, len * 1e-9, "per-pixel clipping of the rectangle");
    case
}

fn stroke_very_wide() -> Case {
    let (a, b) = ([20.3, 22.1], [27.9, 25.4]);
    let mut case = Case::new(
        "stroke_very_wide",
        "segment 8.3 px long stroked 500 px wide: a band across the canvas, edges far off it",
        48,
        48,
    );
    case.path = polyline_path(&[a, b]);
    case.style = stroke_style(500.0, LineJoin::Miter, 4.0);
    let region = stroke_region(&[a, b], 500.0, 4.0);
    let v = disjoint_areas(&region, 48, 48);
    case.truth = Truth::dense_summed(&v, "per-pixel clipping of the rectangle");
    case
}

fn stroke_wide_circle() -> Case {
    let (c, r, w) = ([24.2, 23.9], 6.0, 30.0);
    let mut case = Case::new(
        "stroke_wide_circle",
        "circle of radius 6 stroked 30 px wide: the stroke covers the whole disc of radius 21 \
         (no hole: every point within 15 px of the circle)",
        48,
        48,
    );
    case.path = Path::circle(c[0], c[1], r);
    case.kind = ElementKind::Circle {
        cx: c[0],
        cy: c[1],
        r,
    };
    case.style = stroke_style(w, LineJoin::Miter, 4.0);
    case.tolerance = FINE;
    let big = r + 0.5 * w;
    case.truth = Truth {
        pixels: disc_pixels(c, big, 48, 48),
        area: disc_area_on_canvas(c, big, 48, 48),
        source: "closed form (disc of radius r + w/2)",
    };
    case.bound.why = "Path::circle's arcs lie within 1e-7·r of the circle".into();
    case
}

fn miter(name: &'static str, pts: &[Pt], width: f64, limit: f64, what: &str) -> Case {
    let mut case = Case::new(name, what, 48, 48);
    case.path = polyline_path(pts);
    case.style = stroke_style(width, LineJoin::Miter, limit);
    let region = stroke_region(pts, width, limit);
    case.truth = overlay_truth(&region, FillRule::NonZero, 48, 48);
    case.truth.source = "rectangles and join polygons, i_overlay union + clipping";
    case
}

/// A V of the given angle with arms of length `len`, apex at (34.3, 24.1).
fn v_points(angle_deg: f64, len: f64) -> Vec<Pt> {
    let apex = [34.3, 24.1];
    let half = 0.5 * angle_deg.to_radians();
    let a = PI + 0.07;
    vec![
        [
            apex[0] + len * (a - half).cos(),
            apex[1] + len * (a - half).sin(),
        ],
        apex,
        [
            apex[0] + len * (a + half).cos(),
            apex[1] + len * (a + half).sin(),
        ],
    ]
}

fn miter_spike() -> Case {
    miter(
        "miter_spike",
        &v_points(8.0, 34.0),
        1.6,
        20.0,
        "V of 8° stroked 1.6 px, miter limit 20 (ratio 14.3): a 11.5 px spike",
    )
}

fn miter_bevel() -> Case {
    miter(
        "miter_bevel",
        &v_points(8.0, 34.0),
        1.6,
        4.0,
        "the same V with miter limit 4: beveled",
    )
}

fn miter_spike_2deg() -> Case {
    miter(
        "miter_spike_2deg",
        &v_points(2.0, 34.0),
        1.6,
        100.0,
        "V of 2° stroked 1.6 px, miter limit 100 (ratio 57.3): a 46 px spike past the canvas; \
         the inner offsets do not meet within the segments",
    )
}

fn stroke_scaled(name: &'static str, s: f64) -> Case {
    let pts = vec![[4.2, 6.1], [27.3, 9.8], [9.9, 20.4], [29.1, 28.3]];
    let user: Vec<Pt> = pts.iter().map(|p| [p[0] / s, p[1] / s]).collect();
    let width = 1.5;
    let mut case = Case::new(
        name,
        format!("zigzag stroked 1.5 px (miter joins) at user scale 1/{s:e}, scale({s:e}) back"),
        32,
        32,
    );
    case.path = polyline_path(&user);
    case.transform = DAffine2::from_scale(DVec2::splat(s));
    case.style = stroke_style(width / s, LineJoin::Miter, 10.0);
    let region = stroke_region(&pts, width, 10.0);
    case.truth = overlay_truth(&region, FillRule::NonZero, 32, 32);
    case.truth.source = "rectangles and join polygons, i_overlay union + clipping";
    case
}

fn stroke_scale_1e6() -> Case {
    stroke_scaled("stroke_scale_1e6", 1e6)
}
fn stroke_scale_1e_6() -> Case {
    stroke_scaled("stroke_scale_1e_6", 1e-6)
}

fn stroke_at_1e7() -> Case {
    let pts = [[4.2, 6.1], [27.3, 9.8], [9.9, 20.4], [29.1, 28.3]];
    let off = 1e7;
    let user: Vec<Pt> = pts.iter().map(|p| [p[0] + off, p[1] - off]).collect();
    let mut case = Case::new(
        "stroke_at_1e7",
        "zigzag stroked 1.5 px at (+1e7, −1e7), translate back (stroker works at 1e7)",
        32,
        32,
    );
    case.path = polyline_path(&user);
    case.transform = DAffine2::from_translation(DVec2::new(-off, off));
    case.style = stroke_style(1.5, LineJoin::Miter, 10.0);
    let held: Vec<Pt> = user.iter().map(|p| [p[0] - off, p[1] + off]).collect();
    let region = stroke_region(&held, 1.5, 10.0);
    case.truth = overlay_truth(&region, FillRule::NonZero, 32, 32);
    case.truth.source = "rectangles and join polygons, i_overlay union + clipping";
    case.bound.why = "the stroker's offsets at 1e7 are rounded to 1.9e-9 px".into();
    case
}

// ---------------------------------------------------------------------------------------
// Measuring a result against the truth.

/// A result measured against its case's truth.
#[derive(Clone, Debug, Default)]
pub struct Measured {
    pub max_abs: f64,
    /// Where `max_abs` was found.
    pub at: (u64, u64),
    /// Σ of the result, px².
    pub total: f64,
    /// Relative area error (absolute Σ when the truth is empty).
    pub area_err: f64,
    /// Pixels that are NaN or outside [0, 1], with their values (first few).
    pub invalid: Vec<(u64, u64, f32)>,
    pub invalid_count: usize,
}

impl Measured {
    /// Compare `got` (every pixel whose value is not 0, as `(index, value)`) with `truth` on
    /// a canvas `width` wide.
    pub fn new(truth: &Truth, width: u32, got: impl Iterator<Item = (u64, f32)>) -> Self {
        let mut m = Measured::default();
        let w = width as u64;
        let mut seen: HashMap<u64, f64> = HashMap::new();
        for (i, v) in got {
            if !(0.0..=1.0).contains(&v) {
                m.invalid_count += 1;
                if m.invalid.len() < 8 {
                    m.invalid.push((i % w, i / w, v));
                }
            }
            if v != 0.0 {
                seen.insert(i, v as f64);
            }
        }
        m.total = sum(seen.values().copied());
        let mut see = |i: u64, d: f64| {
            if d > m.max_abs || d.is_nan() {
                m.max_abs = if d.is_nan() { f64::INFINITY } else { d };
                m.at = (i % w, i / w);
            }
        };
        for (&i, &t) in &truth.pixels {
            see(i, (seen.get(&i).copied().unwrap_or(0.0) - t).abs());
        }
        for (&i, &g) in &seen {
            if !truth.pixels.contains_key(&i) {
                see(i, g.abs());
            }
        }
        m.area_err = if truth.area > 0.0 {
            (m.total - truth.area).abs() / truth.area
        } else {
            m.total.abs()
        };
        if m.total.is_nan() {
            m.area_err = f64::INFINITY;
        }
        m
    }

    /// From a dense `(h · w)` coverage array.
    pub fn dense(truth: &Truth, width: u32, values: &[f32]) -> Self {
        Self::new(
            truth,
            width,
            values
                .iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .map(|(i, v)| (i as u64, *v)),
        )
    }

    /// `Err` with a full description unless the result is within the case's bound.
    pub fn check(&self, case: &Case, what: &str) -> Result<(), String> {
        let mut problems = Vec::new();
        if self.invalid_count > 0 {
            problems.push(format!(
                "{} pixels NaN or outside [0, 1], e.g. {:?}",
                self.invalid_count, self.invalid
            ));
        }
        if self.max_abs > case.bound.max_abs || self.max_abs.is_nan() {
            let (x, y) = self.at;
            let truth = case
                .truth
                .pixels
                .get(&(y * case.width as u64 + x))
                .copied()
                .unwrap_or(0.0);
            problems.push(format!(
                "max error {:.3e} > {:.0e} at pixel ({x}, {y}) (expected {truth:.12})",
                self.max_abs, case.bound.max_abs
            ));
        }
        if self.area_err > case.bound.rel_area || self.area_err.is_nan() {
            problems.push(format!(
                "area error {:.3e} > {:.1e} (Σ = {:.15e}, expected {:.15e})",
                self.area_err, case.bound.rel_area, self.total, case.truth.area
            ));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "{} ({what}): {}\n  case: {}\n  truth: {}",
                case.name,
                problems.join("; "),
                case.what,
                case.truth.source
            ))
        }
    }
}
