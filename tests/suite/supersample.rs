//! The supersampling engine (the ground truth) against independent truths: the exact box
//! engine (area coverage), closed-form filtered half-planes, the stated per-pixel error bound
//! of stratified sampling, and the definitions of the filters and sample patterns.

use crate::common;

use prefilter::engine::{Filter, Pattern, SupersampleEngine};
use prefilter::metrics::{compare, compare_coverage, compare_linear};
use prefilter::pipeline::coverage_map;
use prefilter::{ExactEngine, FillRule, Image, Method, Path, RenderOptions};
use proptest::prelude::*;
use std::f64::consts::PI;

type Contour = Vec<(f64, f64)>;

fn path_of(contours: &[Contour]) -> Path {
    let mut p = Path::new();
    for c in contours {
        p.move_to(c[0].0, c[0].1);
        for &(x, y) in &c[1..] {
            p.line_to(x, y);
        }
        p.close();
    }
    p
}

fn engine(n: u32, filter: Filter, pattern: Pattern) -> SupersampleEngine {
    SupersampleEngine::new(n, filter, pattern).unwrap()
}

fn supersampled(
    path: &Path,
    rule: FillRule,
    w: u32,
    h: u32,
    n: u32,
    filter: Filter,
    pattern: Pattern,
) -> Vec<f64> {
    coverage_map(&mut engine(n, filter, pattern), path, rule, w, h, 1e-3)
}

fn exact(path: &Path, rule: FillRule, w: u32, h: u32) -> Vec<f64> {
    coverage_map(&mut ExactEngine::new(), path, rule, w, h, 1e-3)
}

/// For each pixel, how many of its N×N strata the polygons' edges touch (closed squares, so
/// a stratum an edge only grazes counts too): an upper bound, computed here from the
/// polygons alone, on the strata whose sample can disagree with the stratum's area.
fn touched_strata(contours: &[Contour], w: u32, h: u32, n: u32) -> Vec<u32> {
    let (gw, gh) = ((w * n) as i64, (h * n) as i64);
    let mut mark = vec![false; (gw * gh) as usize];
    let nf = n as f64;
    let pad = 1e-7;
    for c in contours {
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            let (ax, ay, bx, by) = (a.0 * nf, a.1 * nf, b.0 * nf, b.1 * nf);
            let (ylo, yhi) = (ay.min(by), ay.max(by));
            let k0 = ((ylo - pad).ceil() as i64 - 1).max(0);
            let k1 = ((yhi + pad).floor() as i64).min(gh - 1);
            for k in k0..=k1 {
                let (xa, xb) = if ay == by {
                    (ax.min(bx), ax.max(bx))
                } else {
                    let at = |y: f64| ax + (y - ay) / (by - ay) * (bx - ax);
                    let (p, q) = (at((k as f64).max(ylo)), at((k as f64 + 1.0).min(yhi)));
                    (p.min(q), p.max(q))
                };
                let j0 = ((xa - pad).ceil() as i64 - 1).max(0);
                let j1 = ((xb + pad).floor() as i64).min(gw - 1);
                for j in j0..=j1 {
                    mark[(k * gw + j) as usize] = true;
                }
            }
        }
    }
    let mut out = vec![0u32; (w * h) as usize];
    for k in 0..gh {
        for j in 0..gw {
            if mark[(k * gw + j) as usize] {
                out[((k / n as i64) * w as i64 + j / n as i64) as usize] += 1;
            }
        }
    }
    out
}

fn contour() -> impl Strategy<Value = Contour> {
    prop::collection::vec((-3.0f64..19.0, -3.0f64..19.0), 3..9)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// The theorem in the engine's documentation: with one sample per stratum, a pixel errs
    /// by at most (strata its edges touch)/N² against the exact area, whatever the jitter.
    #[test]
    fn stratified_box_error_is_bounded_by_touched_strata(
        contours in prop::collection::vec(contour(), 1..3),
        even_odd in any::<bool>(),
    ) {
        let rule = if even_odd { FillRule::EvenOdd } else { FillRule::NonZero };
        let (w, h) = (16, 16);
        let path = path_of(&contours);
        let truth = exact(&path, rule, w, h);
        for n in [1, 3, 8, 32] {
            let strata = touched_strata(&contours, w, h, n);
            for pattern in [Pattern::Stratified, Pattern::Grid, Pattern::Jittered, Pattern::Rgss] {
                let got = supersampled(&path, rule, w, h, n, Filter::Box, pattern);
                for i in 0..got.len() {
                    let bound = strata[i] as f64 / (n * n) as f64 + 1e-6;
                    prop_assert!(
                        (got[i] - truth[i]).abs() <= bound,
                        "{:?} N={} pixel {}: {} vs exact {} (bound {})",
                        pattern, n, i, got[i], truth[i], bound
                    );
                }
            }
        }
    }

    /// Every pattern, also the unstratified and shared ones, comes close to the exact area
    /// with the box filter at N = 31 or 32 (about a thousand samples per pixel).
    #[test]
    fn every_pattern_converges_to_the_exact_area(
        contours in prop::collection::vec(contour(), 1..3),
    ) {
        let (w, h) = (16, 16);
        let path = path_of(&contours);
        let truth = exact(&path, FillRule::NonZero, w, h);
        for pattern in Pattern::ALL {
            // Odd N for the flip patterns, whose tile is then 2×2 pixels.
            let n = if pattern.tile(31) == 2 { 31 } else { 32 };
            let got = supersampled(&path, FillRule::NonZero, w, h, n, Filter::Box, pattern);
            let e = compare(&got, &truth);
            // Measured over 300 cases: max ≤ 0.043 (random), mean over edge pixels ≤ 0.015,
            // |Σ error| ≤ 0.006 per edge pixel. Asserted with about twice the margin.
            let edge = truth.iter().filter(|&&t| t > 0.0 && t < 1.0).count() as f64;
            let area: f64 = got.iter().sum::<f64>() - truth.iter().sum::<f64>();
            prop_assert!(e.max_abs <= 0.08, "{:?}: max {}", pattern, e.max_abs);
            prop_assert!(e.mean_abs_edge <= 0.03, "{:?}: mean {}", pattern, e.mean_abs_edge);
            prop_assert!(area.abs() <= 0.012 * edge.max(1.0), "{:?}: area {}", pattern, area);
        }
    }
}

/// Fixed polygons for the measured constants: a star, a thin sliver, a self-overlapping
/// pentagram and an axis-aligned rectangle with sub-pixel corners.
fn fixed_shapes() -> Vec<(Vec<Contour>, FillRule)> {
    let star: Contour = (0..14)
        .map(|k| {
            let r = if k % 2 == 0 { 9.0 } else { 3.5 };
            let a = k as f64 * PI / 7.0 + 0.1;
            (12.0 + r * a.cos(), 12.0 + r * a.sin())
        })
        .collect();
    let sliver = vec![(1.3, 2.2), (22.7, 4.1), (22.9, 4.6), (1.1, 2.5)];
    let pentagram: Contour = (0..5)
        .map(|k| {
            let a = k as f64 * 4.0 * PI / 5.0 - PI / 2.0;
            (12.3 + 10.0 * a.cos(), 12.1 + 10.0 * a.sin())
        })
        .collect();
    let rect = vec![(3.3, 5.7), (20.6, 5.7), (20.6, 17.2), (3.3, 17.2)];
    vec![
        (vec![star], FillRule::NonZero),
        (vec![sliver], FillRule::NonZero),
        (vec![pentagram.clone()], FillRule::NonZero),
        (vec![pentagram], FillRule::EvenOdd),
        (vec![rect], FillRule::NonZero),
    ]
}

/// The stratified box against the exact area on fixed polygons, N = 4 … 128. Stated
/// constants: max per-pixel error ≤ 1.25/N (measured max·N: 1.07, the sliver at N = 8; the
/// proven worst case for one edge is 2/N + 2/N²), mean error over edge pixels ≤ 0.4/N
/// (measured 0.04 to 0.36; the largest on the axis-aligned rectangle, whose horizontal edges
/// meet only N distinct sample rows per pixel, so they err like an ordered grid).
#[test]
fn stratified_box_converges_like_one_over_n_on_polygons() {
    let (w, h) = (24, 24);
    for (contours, rule) in fixed_shapes() {
        let path = path_of(&contours);
        let truth = exact(&path, rule, w, h);
        for n in [4, 8, 16, 32, 64, 128] {
            let got = supersampled(&path, rule, w, h, n, Filter::Box, Pattern::Stratified);
            let e = compare(&got, &truth);
            let nf = n as f64;
            eprintln!(
                "polygon {rule:?} N={n}: max·N = {:.3}, mean_edge·N = {:.3}",
                e.max_abs * nf,
                e.mean_abs_edge * nf
            );
            assert!(e.max_abs <= 1.25 / nf, "N={n}: max {}", e.max_abs);
            assert!(
                e.mean_abs_edge <= 0.4 / nf,
                "N={n}: mean {}",
                e.mean_abs_edge
            );
        }
    }
}

fn render_fixture(name: &str, method: &Method) -> Image {
    let text = std::fs::read_to_string(common::project_fixture(name)).unwrap();
    let doc = prefilter::svg::parse(&text).unwrap();
    prefilter::render(&doc.scene, method, &RenderOptions::default()).unwrap()
}

/// Every fixture without clip paths or viewport clips: `supersample` multiplies a clipped
/// shape's coverage with its clip's where both are partial (its documented conflation,
/// measured in `clip_paths.rs`), which does not converge to the exact intersection where a
/// shape's edge and its clip's cross or meet in one pixel.
fn fixture_names() -> Vec<String> {
    // markers.svg: marker viewports are clips.
    const CLIPPED: [&str; 4] = [
        "clip-conflation.svg",
        "clip-paths.svg",
        "viewports.svg",
        "markers.svg",
    ];
    let dir = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/svg-fixtures"));
    // The top level: the patterns/ fixtures are all clipped.
    common::svg_files(&dir)
        .iter()
        .map(|p| p.strip_prefix(&dir).unwrap().to_string_lossy().into_owned())
        .filter(|name| !name.starts_with("patterns/"))
        .filter(|name| !CLIPPED.contains(&name.as_str()))
        .collect()
}

/// The project's fixtures (fills, strokes, curves, overlaps, opacity) through the whole
/// pipeline: `supersample:N:box` against `exact`, on alpha and on colour in linear light.
/// Several draw items composite into a pixel, so its error can add up over the items
/// meeting there, and decoding sRGB to linear light scales an error by up to 2.2 at full
/// intensity. Stated constants (measured maxima over all fixtures and N = 4, 16, 64 in
/// parentheses): alpha max ≤ 1.0/N (0.67/N), colour max ≤ 2.0/N (1.73/N, `showcase.svg` at
/// N = 4; 0.66/N at N = 64); mean over edge pixels, alpha ≤ 0.2/N (0.125/N), colour
/// ≤ 0.1/N (0.044/N); relative area ≤ 2/N² (1.5/N², the 40 px `overlaps.svg`; the others
/// ≤ 0.04/N²). Fixtures whose edges lie on multiples of 1/N of a pixel are exact.
#[test]
fn fixtures_converge_to_the_exact_engine() {
    for name in fixture_names() {
        let truth = render_fixture(&name, &Method::exact());
        for n in [4, 16, 64] {
            let method: Method = format!("supersample:{n}:box").parse().unwrap();
            let image = render_fixture(&name, &method);
            let nf = n as f64;
            for (what, e, max_c, mean_c) in [
                ("alpha", compare_coverage(&image, &truth), 1.0, 0.2),
                ("linear colour", compare_linear(&image, &truth), 2.0, 0.1),
            ] {
                eprintln!(
                    "{name} {what} N={n}: max·N = {:.3}, mean_edge·N = {:.3}, rel_area·N² = {:.3}",
                    e.max_abs * nf,
                    e.mean_abs_edge * nf,
                    e.rel_area * nf * nf
                );
                assert!(
                    e.max_abs <= max_c / nf,
                    "{name} {what} N={n}: max {}",
                    e.max_abs
                );
                assert!(
                    e.mean_abs_edge <= mean_c / nf,
                    "{name} {what} N={n}: mean {}",
                    e.mean_abs_edge
                );
                assert!(
                    e.rel_area <= 2.0 / (nf * nf),
                    "{name} {what} N={n}: area {}",
                    e.rel_area
                );
            }
        }
    }
}

#[test]
fn same_output_every_run() {
    for spec in [
        "supersample:16:box",
        "supersample:8:mitchell:poisson",
        "supersample:5:tent:fliptri",
    ] {
        let method: Method = spec.parse().unwrap();
        let a = render_fixture("showcase.svg", &method);
        let b = render_fixture("showcase.svg", &method);
        assert!(a == b, "{spec} differs between runs");
    }
    for p in Pattern::ALL {
        assert_eq!(p.points(7), p.points(7), "{p}");
    }
}

/// `E(d)` of DESIGN.md 3.4: the cone-filtered value (r = 1) of the half-plane not containing
/// the pixel centre, whose edge is at distance `d`.
fn cone_e(d: f64) -> f64 {
    if d >= 1.0 {
        return 0.0;
    }
    if d <= 0.0 {
        return 0.5;
    }
    let s = (1.0 - d * d).sqrt();
    (d.acos() - 2.0 * d * s + d.powi(3) * ((1.0 + s) / d).ln()) / PI
}

/// A half-plane `n·p ≥ k` as a big polygon over the canvas.
fn half_plane(angle: f64, k: f64) -> Path {
    let (nx, ny) = (angle.cos(), angle.sin());
    let (tx, ty) = (-ny, nx);
    let (bx, by) = (nx * k, ny * k);
    let far = 1000.0;
    let mut p = Path::new();
    p.move_to(bx + tx * far, by + ty * far)
        .line_to(bx + tx * far + nx * far, by + ty * far + ny * far)
        .line_to(bx - tx * far + nx * far, by - ty * far + ny * far)
        .line_to(bx - tx * far, by - ty * far)
        .close();
    p
}

/// A 1-D kernel or a filtered value as a function of distance.
type Tail = dyn Fn(f64) -> f64;

/// Simpson's rule for `f` over `[a, b]`.
fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let m = 4000;
    let h = (b - a) / m as f64;
    let mut s = f(a) + f(b);
    for i in 1..m {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

fn sinc(t: f64) -> f64 {
    if t == 0.0 {
        1.0
    } else {
        (PI * t).sin() / (PI * t)
    }
}

/// Filtered half-planes against closed forms and independent integrals: the cone's E(d) of
/// DESIGN.md 3.4 for a slanted edge; for the separable filters and a vertical edge, the
/// tail `∫_d^r f / ∫_{−r}^r f` of the textbook 1-D kernel, integrated here (tent
/// `1 − |t|`, Gaussian σ = ½, Mitchell–Netravali B = C = ⅓, Lanczos 2 and 3). Pixels at
/// least the filter radius from the canvas border; negative lobes kept (unclamped).
/// Measured max errors at N = 128: cone 3.6e-4, the separable filters 5e-4 (asserted 2e-3
/// and 1e-3).
#[test]
fn filtered_half_planes_match_closed_forms() {
    let (w, h) = (24u32, 24u32);
    let n = 128;
    let mitchell = |t: f64| {
        let a = t.abs();
        let (b, c) = (1.0 / 3.0, 1.0 / 3.0);
        if a < 1.0 {
            ((12.0 - 9.0 * b - 6.0 * c) * a.powi(3)
                + (-18.0 + 12.0 * b + 6.0 * c) * a * a
                + (6.0 - 2.0 * b))
                / 6.0
        } else if a < 2.0 {
            ((-b - 6.0 * c) * a.powi(3)
                + (6.0 * b + 30.0 * c) * a * a
                + (-12.0 * b - 48.0 * c) * a
                + (8.0 * b + 24.0 * c))
                / 6.0
        } else {
            0.0
        }
    };
    let kernels: [(Filter, &Tail); 5] = [
        (Filter::Tent, &|t: f64| 1.0 - t.abs().min(1.0)),
        (Filter::Gaussian { sigma: 0.5 }, &|t: f64| {
            (-2.0 * t * t).exp()
        }),
        (Filter::Mitchell, &mitchell),
        (Filter::Lanczos2, &|t: f64| sinc(t) * sinc(t / 2.0)),
        (Filter::Lanczos3, &|t: f64| sinc(t) * sinc(t / 3.0)),
    ];
    let check = |filter: Filter, angle: f64, k: f64, want: &dyn Fn(f64) -> f64, tol: f64| {
        let path = half_plane(angle, k);
        let mut eng = engine(n, filter, Pattern::Stratified).unclamped();
        let got = coverage_map(&mut eng, &path, FillRule::NonZero, w, h, 1e-3);
        let r = filter.radius().ceil() as u32 + 1;
        let mut worst: f64 = 0.0;
        for y in r..h - r {
            for x in r..w - r {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                // Signed distance of the centre from the edge (positive: inside).
                let d = cx * angle.cos() + cy * angle.sin() - k;
                let want = want(d);
                let got = got[(y * w + x) as usize];
                worst = worst.max((got - want).abs());
                assert!(
                    (got - want).abs() <= tol,
                    "{filter} at d = {d:.3}: {got} vs {want}"
                );
            }
        }
        eprintln!("{filter} half-plane k = {k}, N = {n}: max error {worst:.2e}");
    };
    let cone = |d: f64| {
        if d >= 0.0 {
            1.0 - cone_e(d)
        } else {
            cone_e(-d)
        }
    };
    check(
        Filter::Cone,
        0.37,
        12.0 * (0.37f64.cos() + 0.37f64.sin()) + 0.3,
        &cone,
        2e-3,
    );
    for (filter, f) in kernels {
        let r = filter.radius();
        let total = simpson(f, -r, r);
        // The filtered value at signed distance d: the mass of f beyond −d.
        let want = |d: f64| simpson(f, (-d).clamp(-r, r), r) / total;
        for k in [12.3, 12.05, 12.77] {
            check(filter, 0.0, k, &want, 1e-3);
        }
    }
}

/// Each filter's weights integrate to 1 over the support (midpoint rule on a 1200² grid).
#[test]
fn filters_integrate_to_one() {
    for f in Filter::ALL.into_iter().chain([
        Filter::Gaussian { sigma: 0.3 },
        Filter::Gaussian { sigma: 1.2 },
    ]) {
        let r = f.radius();
        let m = 1200;
        let step = 2.0 * r / m as f64;
        let mut sum = 0.0;
        for j in 0..m {
            let y = -r + (j as f64 + 0.5) * step;
            for i in 0..m {
                sum += f.weight(-r + (i as f64 + 0.5) * step, y);
            }
        }
        let integral = sum * step * step;
        assert!((integral - 1.0).abs() < 2e-5, "{f}: ∫ = {integral}");
        // Nothing outside the support.
        assert_eq!(f.weight(r + 1e-9, 0.0), 0.0, "{f}");
        assert_eq!(f.weight(0.0, -r - 1e-9), 0.0, "{f}");
    }
    // Mitchell–Netravali B = C = 1/3 at known points: k(0) = 8/9, k(1) = 1/18, k(2) = 0.
    let k = |t: f64| Filter::Mitchell.weight_1d(t).unwrap();
    assert!((k(0.0) - 8.0 / 9.0).abs() < 1e-15);
    assert!((k(1.0) - 1.0 / 18.0).abs() < 1e-15);
    assert!(k(2.0).abs() < 1e-15 && k(1.5) < 0.0);
}

/// A shape covering every sample gives exactly 1 with every filter, also at the canvas
/// border (samples off the canvas are left out, not counted as outside), and pixels away
/// from edges are written as spans of 1.
#[test]
fn full_coverage_is_exactly_one_and_untouched_pixels_are_spans() {
    let (w, h) = (12, 9);
    let path = Path::rect(-5.0, -5.0, 30.0, 30.0);
    for f in Filter::ALL {
        for p in [Pattern::Stratified, Pattern::Quincunx, Pattern::Flipquad] {
            let got = supersampled(&path, FillRule::NonZero, w, h, 4, f, p);
            assert!(got.iter().all(|&v| v == 1.0), "{f} {p}: {got:?}");
        }
    }
    // A rectangle well inside: its interior pixels come as spans of 1, nothing outside.
    let mut eng = engine(8, Filter::Mitchell, Pattern::Stratified);
    let edges = {
        let mut e = prefilter::edges::Edges::new(40, 40);
        for l in [
            ((10.5, 10.5), (30.5, 10.5)),
            ((30.5, 10.5), (30.5, 29.5)),
            ((30.5, 29.5), (10.5, 29.5)),
            ((10.5, 29.5), (10.5, 10.5)),
        ] {
            e.push(prefilter::edges::Line::new(l.0.into(), l.1.into()));
        }
        e
    };
    let region = prefilter::engine::FillRegion::whole(&edges, FillRule::NonZero);
    let mut cov = prefilter::Coverage::default();
    use prefilter::CoverageEngine;
    eng.fill(&region, &mut cov);
    // Mitchell's radius is 2: pixels 13..=27 of rows 13..=26 are 3 px from every edge.
    let dense = cov.to_dense(40, 40);
    for y in 13..27 {
        assert!(
            cov.spans
                .iter()
                .any(|s| s.y == y && s.x0 <= 13 && s.x1 >= 28),
            "row {y}"
        );
    }
    for (i, &v) in dense.iter().enumerate() {
        let (x, y) = (i % 40, i / 40);
        if !(7..=33).contains(&x) || !(7..=32).contains(&y) {
            assert_eq!(v, 0.0, "({x}, {y})");
        }
        assert!((0.0..=1.0).contains(&v));
    }
    // Unclamped, Mitchell's negative lobe shows: 1 px outside an edge the value is
    // ∫₁² k = −0.0139, 1 px inside it 1.0139.
    let mut raw = engine(8, Filter::Mitchell, Pattern::Stratified).unclamped();
    raw.fill(&region, &mut cov);
    let min = cov
        .cells
        .iter()
        .map(|c| c.value)
        .fold(f32::INFINITY, f32::min);
    let max = cov.cells.iter().map(|c| c.value).fold(0.0f32, f32::max);
    assert!(min < -0.01 && max > 1.01, "min {min}, max {max}");
}

/// The shared patterns share: a tiny square around one sample shows how many pixels see it
/// and with what weight.
#[test]
fn shared_samples_count_for_every_pixel_they_bound() {
    let tiny = |x: f64, y: f64| Path::rect(x - 0.05, y - 0.05, 0.1, 0.1);
    let at = |v: &[f64], x: usize, y: usize| v[y * 4 + x];
    // Quincunx at N = 1: a corner sample (2, 2) is seen by the four pixels around it, one
    // of 5 equally weighted samples under the box; the centre weighs ½ under the tent.
    let v = supersampled(
        &tiny(2.0, 2.0),
        FillRule::NonZero,
        4,
        4,
        1,
        Filter::Box,
        Pattern::Quincunx,
    );
    for (x, y) in [(1, 1), (2, 1), (1, 2), (2, 2)] {
        assert!(
            (at(&v, x, y) - 0.2).abs() < 1e-7,
            "quincunx ({x}, {y}): {v:?}"
        );
    }
    assert_eq!(v.iter().filter(|&&c| c > 0.0).count(), 4);
    let v = supersampled(
        &tiny(1.5, 1.5),
        FillRule::NonZero,
        4,
        4,
        1,
        Filter::Tent,
        Pattern::Quincunx,
    );
    assert!((at(&v, 1, 1) - 0.5).abs() < 1e-7, "{v:?}");
    let v = supersampled(
        &tiny(2.0, 2.0),
        FillRule::NonZero,
        4,
        4,
        1,
        Filter::Tent,
        Pattern::Quincunx,
    );
    assert!((at(&v, 1, 1) - 0.125).abs() < 1e-7, "{v:?}");
    // Flipquad at N = 1: the sample on the edge between pixels (0, 0) and (1, 0) is at
    // (1, ⅓); each of the two pixels sees it as one of 4.
    let v = supersampled(
        &tiny(1.0, 1.0 / 3.0),
        FillRule::NonZero,
        4,
        4,
        1,
        Filter::Box,
        Pattern::Flipquad,
    );
    assert!(
        (at(&v, 0, 0) - 0.25).abs() < 1e-7 && (at(&v, 1, 0) - 0.25).abs() < 1e-7,
        "{v:?}"
    );
    assert_eq!(v.iter().filter(|&&c| c > 0.0).count(), 2);
    // Fliptri at N = 1: the corner (1, 1) is one of 3 samples of the four pixels around it.
    let v = supersampled(
        &tiny(1.0, 1.0),
        FillRule::NonZero,
        4,
        4,
        1,
        Filter::Box,
        Pattern::Fliptri,
    );
    for (x, y) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        assert!(
            (at(&v, x, y) - 1.0 / 3.0).abs() < 1e-7,
            "fliptri ({x}, {y}): {v:?}"
        );
    }
}

/// The samples of `pattern` at `n` over `k × k` tiles, in pixels.
fn tiled(pattern: Pattern, n: u32, k: u32) -> Vec<[f64; 2]> {
    let t = pattern.tile(n) as f64;
    let pts = pattern.points(n);
    let mut out = Vec::new();
    for ty in 0..k {
        for tx in 0..k {
            out.extend(
                pts.iter()
                    .map(|p| [p[0] + tx as f64 * t, p[1] + ty as f64 * t]),
            );
        }
    }
    out
}

#[test]
fn patterns_have_their_counts_and_stratification() {
    for n in [1u32, 2, 3, 4, 7, 16] {
        let m = (n * n) as usize;
        let nf = n as f64;
        for p in Pattern::ALL {
            let t = p.tile(n) as f64;
            let pts = p.points(n);
            assert_eq!(pts.len() as f64, p.density(n) * t * t, "{p} at {n}");
            for q in &pts {
                assert!(
                    (0.0..t).contains(&q[0]) && (0.0..t).contains(&q[1]),
                    "{p}: {q:?}"
                );
                if !p.is_shared() {
                    assert!(
                        q[0] > 0.0 && q[1] > 0.0,
                        "{p}: a sample on the pixel border"
                    );
                }
            }
            let mut uniq = pts.clone();
            uniq.sort_by(|a, b| a.partial_cmp(b).unwrap());
            uniq.dedup();
            assert_eq!(uniq.len(), pts.len(), "{p} at {n}: repeated samples");
        }
        // One sample in each of the N×N strata.
        for p in [
            Pattern::Stratified,
            Pattern::Grid,
            Pattern::Jittered,
            Pattern::Rgss,
        ] {
            let mut seen = vec![0; m];
            for q in p.points(n) {
                seen[(q[1] * nf) as usize * n as usize + (q[0] * nf) as usize] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "{p} at {n}: {seen:?}");
        }
        // Stratified keeps N distinct sample rows per pixel (one y per stratum row).
        let mut ys: Vec<f64> = Pattern::Stratified.points(n).iter().map(|q| q[1]).collect();
        ys.sort_by(f64::total_cmp);
        ys.dedup();
        assert_eq!(ys.len(), n as usize);
        // Checker: the strata with i + j even.
        for q in Pattern::Checker.points(n) {
            let (i, j) = ((q[0] * nf) as u32, (q[1] * nf) as u32);
            assert_eq!((i + j) % 2, 0);
        }
        // N²-rooks (and the rotated grid): one sample per column and row of the N²×N² grid.
        for p in [Pattern::Rooks, Pattern::Rgss] {
            let (mut cols, mut rows) = (vec![0; m], vec![0; m]);
            for q in p.points(n) {
                cols[(q[0] * m as f64) as usize] += 1;
                rows[(q[1] * m as f64) as usize] += 1;
            }
            assert!(cols.iter().chain(&rows).all(|&c| c == 1), "{p} at {n}");
        }
        // Poisson: N² points, no two (also across tiles) closer than the stated distance.
        let pts = Pattern::Poisson.points(n);
        let d = Pattern::Poisson.min_distance(n).unwrap();
        assert!(d >= 0.6 / nf, "{d}");
        for i in 0..pts.len() {
            for j in 0..i {
                let (mut dx, mut dy) =
                    ((pts[i][0] - pts[j][0]).abs(), (pts[i][1] - pts[j][1]).abs());
                dx = dx.min(1.0 - dx);
                dy = dy.min(1.0 - dy);
                assert!((dx * dx + dy * dy).sqrt() >= d, "poisson at {n}: {i}, {j}");
            }
        }
    }
}

/// The shared patterns: how many samples each closed cell (1/N px square) sees.
#[test]
fn shared_patterns_see_their_samples() {
    for n in [1u32, 2, 3] {
        let nf = n as f64;
        for (p, per_cell) in [
            (Pattern::Quincunx, 5),
            (Pattern::Flipquad, 4),
            (Pattern::Fliptri, 3),
        ] {
            let pts = tiled(p, n, 4);
            let side = 4 * p.tile(n) * n;
            // Cells away from the tiled block's border.
            for cy in 1..side - 1 {
                for cx in 1..side - 1 {
                    let (x0, y0) = (cx as f64 / nf, cy as f64 / nf);
                    let (x1, y1) = ((cx + 1) as f64 / nf, (cy + 1) as f64 / nf);
                    let eps = 1e-6;
                    let count = pts
                        .iter()
                        .filter(|q| {
                            q[0] >= x0 - eps
                                && q[0] <= x1 + eps
                                && q[1] >= y0 - eps
                                && q[1] <= y1 + eps
                        })
                        .count();
                    assert_eq!(count, per_cell, "{p} at {n}, cell ({cx}, {cy})");
                }
            }
        }
    }
}

/// Star discrepancy (boxes anchored at the origin, corners at the points' coordinates).
fn star_discrepancy(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len() as f64;
    let mut xs: Vec<f64> = pts.iter().map(|p| p[0]).chain([1.0]).collect();
    let mut ys: Vec<f64> = pts.iter().map(|p| p[1]).chain([1.0]).collect();
    xs.sort_by(f64::total_cmp);
    ys.sort_by(f64::total_cmp);
    let mut worst: f64 = 0.0;
    for &x in &xs {
        for &y in &ys {
            let open = pts.iter().filter(|p| p[0] < x && p[1] < y).count() as f64;
            let closed = pts.iter().filter(|p| p[0] <= x && p[1] <= y).count() as f64;
            let vol = x * y;
            worst = worst.max(vol - open / n).max(closed / n - vol);
        }
    }
    worst
}

/// Halton is a low-discrepancy set: at 256 points its star discrepancy is a fraction of
/// that of independent random points, and under the classical bound's order (log n)²/n.
#[test]
fn halton_has_low_discrepancy() {
    let n = 16;
    let halton = star_discrepancy(&Pattern::Halton.points(n));
    let random = star_discrepancy(&Pattern::Random.points(n));
    let m = (n * n) as f64;
    eprintln!("star discrepancy at 256 points: halton {halton:.4}, random {random:.4}");
    assert!(halton <= 0.5 * m.ln().powi(2) / m, "{halton}");
    assert!(halton < 0.5 * random, "halton {halton}, random {random}");
}

#[test]
fn method_strings_parse() {
    let m: Method = "supersample:16:gaussian0.35:halton".parse().unwrap();
    assert_eq!(m.filter(), Filter::Gaussian { sigma: 0.35 });
    assert_eq!(
        m.engine().unwrap().name(),
        "supersample:16:gaussian0.35:halton"
    );
    let m: Method = "supersample:64:box".parse().unwrap();
    assert_eq!(m.engine().unwrap().name(), "supersample:64:box");
    for f in Filter::ALL {
        for p in Pattern::ALL {
            let s = format!("supersample:3:{f}:{p}");
            let m: Method = s.parse().unwrap();
            let name = m.engine().unwrap().name();
            assert_eq!(name.parse::<Method>().unwrap(), m, "{s}");
        }
    }
    for bad in [
        "supersample",
        "supersample:16",
        "supersample:0:box",
        "supersample:257:box",
        "supersample:x:box",
        "supersample:4:blur",
        "supersample:4:gaussian:0.5",
        "supersample:4:gaussianx",
        "supersample:4:gaussian0",
        "supersample:4:box:hexagon",
        "supersample:4:box:grid:extra",
    ] {
        match bad.parse::<Method>() {
            Err(prefilter::Error::Method(msg)) => assert!(!msg.is_empty()),
            other => panic!("{bad}: {other:?}"),
        }
    }
}

/// Work follows the edges, not the canvas: a small triangle on a 65536 × 65536 canvas with
/// a wide filter touches only the pixels near its edges, and the inside comes as spans.
#[test]
fn cost_follows_the_edges() {
    use prefilter::edges::{Edges, Line};
    use prefilter::engine::FillRegion;
    use prefilter::Coverage;
    use prefilter::CoverageEngine;
    let side = 65536;
    let mut edges = Edges::new(side, side);
    let (a, b, c) = ((40000.3, 30000.2), (40030.7, 30011.1), (40005.5, 30040.9));
    for (p, q) in [(a, b), (b, c), (c, a)] {
        edges.push(Line::new(p.into(), q.into()));
    }
    let region = FillRegion::whole(&edges, FillRule::NonZero);
    let mut cov = Coverage::default();
    let start = std::time::Instant::now();
    engine(16, Filter::Lanczos3, Pattern::Stratified).fill(&region, &mut cov);
    let took = start.elapsed();
    // Perimeter ≈ 96 px, dilated by 3 px each way: a few thousand cells at most.
    assert!(cov.cells.len() < 4000, "{} cells", cov.cells.len());
    assert!(!cov.spans.is_empty());
    for cell in &cov.cells {
        assert!((39990..40040).contains(&cell.x) && (29990..30050).contains(&cell.y));
    }
    // Area 1/2 |AB × AC| ≈ 587 px² (Lanczos keeps the area of large shapes to ~1e-3).
    let (ab, ac) = ((b.0 - a.0, b.1 - a.1), (c.0 - a.0, c.1 - a.1));
    let area = 0.5 * (ab.0 * ac.1 - ab.1 * ac.0).abs();
    assert!(
        (cov.total() - area).abs() < 0.01 * area,
        "{} vs {area}",
        cov.total()
    );
    assert!(took.as_secs_f64() < 5.0, "{took:?}");
}
