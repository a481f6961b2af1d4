//! The exact engine against closed forms computed here: half-planes, rectangles, triangles
//! and discs. Bounds are "the f32 rounding of the stored value (`storage_slack`) plus an
//! f64 term"; see tests/exact_reference.rs.

use crate::support;

use prefilter::DEFAULT_TOLERANCE;
use prefilter::{FillRule, Path};
use proptest::prelude::*;
use support::reference::{pixel_areas, Contour};
use support::{check_close, exact, exact_path, runner, Max};

const RULES: [FillRule; 2] = [FillRule::NonZero, FillRule::EvenOdd];

// ---------------------------------------------------------------------------------------
// Half-planes.

/// Area of the unit square at `(px, py)` where `n · p ≤ c`: the square clipped by the line
/// (one Sutherland–Hodgman step on its four corners), then the shoelace formula.
fn square_under_line(px: f64, py: f64, n: [f64; 2], c: f64) -> f64 {
    let sq = [
        [px, py],
        [px + 1.0, py],
        [px + 1.0, py + 1.0],
        [px, py + 1.0],
    ];
    let f = |p: [f64; 2]| n[0] * p[0] + n[1] * p[1] - c;
    let mut kept = Vec::with_capacity(5);
    for i in 0..4 {
        let (a, b) = (sq[i], sq[(i + 1) % 4]);
        let (fa, fb) = (f(a), f(b));
        if fa <= 0.0 {
            kept.push(a);
        }
        if (fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0) {
            let t = fa / (fa - fb);
            kept.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    let mut twice = 0.0;
    for i in 0..kept.len() {
        let (a, b) = (kept[i], kept[(i + 1) % kept.len()]);
        twice += (a[0] - px) * (b[1] - py) - (b[0] - px) * (a[1] - py);
    }
    0.5 * twice.abs()
}

#[test]
fn half_planes_at_many_angles_and_offsets() {
    const W: usize = 6;
    let centre = [3.0, 3.0];
    let big = 1e3;
    let mut worst = 0.0f64;
    let mut angles: Vec<f64> = (0..96)
        .map(|k| k as f64 * std::f64::consts::TAU / 96.0 + 0.0123)
        .collect();
    // Axis-aligned and diagonal edges, and edges a hair off them.
    for k in 0..8 {
        let a = k as f64 * std::f64::consts::FRAC_PI_4;
        angles.extend([a, a + 1e-9, a - 1e-7]);
    }
    for &theta in &angles {
        let n = [theta.cos(), theta.sin()];
        let d = [-n[1], n[0]];
        for c in [-4.4, -2.0, -1.3, -0.5, 0.0, 0.25, 0.77, 1.5, 2.9, 3.6] {
            // The half-plane n · (p − centre) ≤ c, as a 2000 px square with one side on the
            // line.
            let p = [centre[0] + c * n[0], centre[1] + c * n[1]];
            let quad: Contour = vec![
                [p[0] + big * d[0], p[1] + big * d[1]],
                [p[0] - big * d[0], p[1] - big * d[1]],
                [
                    p[0] - big * (d[0] + 2.0 * n[0]),
                    p[1] - big * (d[1] + 2.0 * n[1]),
                ],
                [
                    p[0] + big * (d[0] - 2.0 * n[0]),
                    p[1] + big * (d[1] - 2.0 * n[1]),
                ],
            ];
            let cc = c + n[0] * centre[0] + n[1] * centre[1];
            let want: Vec<f64> = (0..W * W)
                .map(|i| square_under_line((i % W) as f64, (i / W) as f64, n, cc))
                .collect();
            for rule in RULES {
                let got = exact(std::slice::from_ref(&quad), rule, W, W);
                // The quad's corners, 1e3 px out, are rounded to ~1e-13 px: 1e-11 covers it.
                let what = format!("θ = {theta}, c = {c}, {rule:?}");
                worst = worst.max(check_close(&got, &want, W, 1e-11, &what).unwrap());
            }
        }
    }
    println!("half-planes: max difference beyond f32 storage rounding {worst:.3e}");
}

// ---------------------------------------------------------------------------------------
// Rectangles and triangles.

fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

#[test]
fn axis_aligned_rectangles_at_fractional_positions() {
    const W: usize = 8;
    // Corners anywhere (off the canvas too), half of them snapped to 1/8 px so that edges
    // on pixel boundaries and rectangles inside one pixel or row are common.
    let coord =
        (-2.0..10.0f64, any::<bool>()).prop_map(
            |(v, snap)| {
                if snap {
                    (v * 8.0).round() / 8.0
                } else {
                    v
                }
            },
        );
    let strategy = (
        coord.clone(),
        coord.clone(),
        coord.clone(),
        coord,
        any::<bool>(),
    );
    let worst = Max::default();
    runner(256)
        .run(&strategy, |(a, b, c, d, reverse)| {
            let (x0, x1, y0, y1) = (a.min(b), a.max(b), c.min(d), c.max(d));
            prop_assume!(x0 < x1 && y0 < y1);
            let mut path = Path::rect(x0, y0, x1 - x0, y1 - y0);
            if reverse {
                path = Path::new();
                path.move_to(x0, y0)
                    .line_to(x0, y1)
                    .line_to(x1, y1)
                    .line_to(x1, y0)
                    .close();
            }
            let want: Vec<f64> = (0..W * W)
                .map(|i| {
                    let (px, py) = ((i % W) as f64, (i / W) as f64);
                    overlap(x0, x1, px, px + 1.0) * overlap(y0, y1, py, py + 1.0)
                })
                .collect();
            for rule in RULES {
                let got = exact_path(&path, rule, W, W, 1e-3);
                let what = format!("[{x0}, {x1}] × [{y0}, {y1}] reversed {reverse}, {rule:?}");
                let d = check_close(&got, &want, W, 1e-12, &what)?;
                worst.see(d, String::new);
            }
            Ok(())
        })
        .unwrap();
    println!(
        "rectangles: max difference beyond f32 storage rounding {:.3e}",
        worst.get()
    );
}

#[test]
fn triangles_match_their_clipped_areas() {
    const W: usize = 8;
    let pt = (-2.0..10.0f64, -2.0..10.0f64).prop_map(|(x, y)| [x, y]);
    let strategy = prop::collection::vec(pt, 3);
    let worst = Max::default();
    runner(256)
        .run(&strategy, |tri| {
            let want = pixel_areas(&tri, W, W);
            for rule in RULES {
                let got = exact(std::slice::from_ref(&tri), rule, W, W);
                let d = check_close(&got, &want, W, 1e-12, &format!("{tri:?} {rule:?}"))?;
                worst.see(d, String::new);
            }
            Ok(())
        })
        .unwrap();
    println!(
        "triangles: max difference beyond f32 storage rounding {:.3e}",
        worst.get()
    );
}

// ---------------------------------------------------------------------------------------
// Discs.

/// `F(x) = ∫₀ˣ √(r² − t²) dt = (x √(r² − x²) + r² asin(x / r)) / 2`, for |x| ≤ r.
fn f_circle(r: f64, x: f64) -> f64 {
    let x = x.clamp(-r, r);
    0.5 * (x * (r * r - x * x).max(0.0).sqrt() + r * r * (x / r).clamp(-1.0, 1.0).asin())
}

/// `∫ₐᵇ clamp(s(x), lo, hi) dx` with `s(x) = √(r² − x²)`, for `−r ≤ a ≤ b ≤ r`, `lo ≤ hi`:
/// split at the points where `s` crosses `lo` or `hi`; on each part the integrand is `lo`,
/// `hi` or `s` itself.
fn int_clamped_s(r: f64, a: f64, b: f64, lo: f64, hi: f64) -> f64 {
    let mut xs = vec![a, b];
    for v in [lo, hi] {
        if 0.0 < v && v < r {
            let x = (r * r - v * v).sqrt();
            xs.extend([-x, x]);
        }
    }
    xs.retain(|&x| a <= x && x <= b);
    xs.sort_by(f64::total_cmp);
    let mut sum = 0.0;
    for w in xs.windows(2) {
        let (u, v) = (w[0], w[1]);
        if v <= u {
            continue;
        }
        // Which of the three the integrand is on (u, v), judged at an inner point away
        // from x = 0 (where s = r could tie with lo or hi = r).
        let (p1, p2) = (u + (v - u) / 3.0, u + 2.0 * (v - u) / 3.0);
        let m = if p1.abs() > p2.abs() { p1 } else { p2 };
        let s = (r * r - m * m).max(0.0).sqrt();
        sum += if s <= lo {
            lo * (v - u)
        } else if s >= hi {
            hi * (v - u)
        } else {
            f_circle(r, v) - f_circle(r, u)
        };
    }
    sum
}

/// Area of the disc of radius `r` at `(cx, cy)` inside `[x0, x1] × [y0, y1]`: the integral
/// over x of the length of `[−s(x), s(x)] ∩ [y0 − cy, y1 − cy]`, which is
/// `clamp(s, lo, hi) − clamp(−s, lo, hi) = clamp(s, lo, hi) + clamp(s, −hi, −lo)`.
fn disc_in_rect(cx: f64, cy: f64, r: f64, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let (a, b) = ((x0 - cx).max(-r), (x1 - cx).min(r));
    if b <= a {
        return 0.0;
    }
    let (lo, hi) = (y0 - cy, y1 - cy);
    int_clamped_s(r, a, b, lo, hi) + int_clamped_s(r, a, b, -hi, -lo)
}

/// Coverage of pixel `(px, py)` by the disc: 0 or 1 without integrating when the pixel is
/// entirely outside or inside.
fn disc_pixel(cx: f64, cy: f64, r: f64, px: usize, py: usize) -> f64 {
    let (x0, y0) = (px as f64, py as f64);
    let near = |v0: f64, c: f64| (c - v0).clamp(0.0, 1.0) + v0 - c;
    let far = |v0: f64, c: f64| (v0 - c).abs().max((v0 + 1.0 - c).abs());
    let (nx, ny) = (near(x0, cx), near(y0, cy));
    if nx * nx + ny * ny >= r * r {
        return 0.0;
    }
    let (fx, fy) = (far(x0, cx), far(y0, cy));
    if fx * fx + fy * fy <= r * r {
        return 1.0;
    }
    disc_in_rect(cx, cy, r, x0, y0, x0 + 1.0, y0 + 1.0)
}

#[test]
fn disc_closed_form_is_consistent() {
    use std::f64::consts::PI;
    // Quarter discs: centred on a pixel corner, radius 0.5 ⇒ π/16 in each of four pixels.
    for (px, py) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let v = disc_in_rect(
            1.0,
            1.0,
            0.5,
            px as f64,
            py as f64,
            px as f64 + 1.0,
            py as f64 + 1.0,
        );
        assert!((v - PI / 16.0).abs() < 1e-15, "{v}");
    }
    // Half a disc, and one disc cut by a strip: the strip |y| ≤ h has area
    // 2(h√(r² − h²) + r² asin(h / r)).
    let v = disc_in_rect(0.0, 0.0, 3.0, -10.0, -10.0, 10.0, 0.0);
    assert!((v - 4.5 * PI).abs() < 1e-13, "{v}");
    let (r, h) = (2.0f64, 0.7f64);
    let v = disc_in_rect(0.3, 0.0, r, -5.0, -h, 5.0, h);
    let strip = 2.0 * (h * (r * r - h * h).sqrt() + r * r * (h / r).asin());
    assert!((v - strip).abs() < 1e-13, "{v} vs {strip}");
    // Pixel areas add up to πr².
    for (cx, cy, r) in [
        (5.3, 4.9, 3.7),
        (2.5, 2.5, 0.5),
        (3.01, 2.99, 1.0),
        (6.0, 6.0, 5.5),
    ] {
        let sum: f64 = (0..144)
            .map(|i| disc_pixel(cx, cy, r, i % 12, i / 12))
            .sum();
        assert!(
            (sum - PI * r * r).abs() < 1e-12,
            "r = {r}: Σ = {sum}, πr² = {}",
            PI * r * r
        );
    }
}

/// Largest |engine − closed form| over the pixels of a disc rendered at `tolerance`:
/// `(error, radius, centre offset, pixel)`.
fn disc_error(r: f64, offset: [f64; 2], tolerance: f64) -> (f64, f64, [f64; 2], (usize, usize)) {
    let w = (2.0 * r).ceil() as usize + 4;
    let (cx, cy) = (r + 2.0 + offset[0], r + 2.0 + offset[1]);
    let got = exact_path(&Path::circle(cx, cy, r), FillRule::NonZero, w, w, tolerance);
    let mut worst = (0.0, r, offset, (0, 0));
    for (i, &g) in got.iter().enumerate() {
        let (px, py) = (i % w, i / w);
        let d = (g - disc_pixel(cx, cy, r, px, py)).abs();
        if d > worst.0 {
            worst = (d, r, offset, (px, py));
        }
    }
    worst
}

const OFFSETS: [[f64; 2]; 5] = [
    [0.5, 0.5],
    [0.0, 0.0],
    [0.25, 0.75],
    [0.1, 0.37],
    [0.5, 0.0],
];

/// Radii from 0.5 to 200 px: dense below 4 px, where one pixel holds the most arc.
fn radii() -> Vec<f64> {
    let mut r: Vec<f64> = (0..=28).map(|k| 0.5 + k as f64 * 0.125).collect();
    let mut x = 4.0f64;
    while x < 200.0 {
        r.push(x);
        x *= 1.3;
    }
    r.push(200.0);
    r
}

fn max_disc_error(radii: &[f64], tolerance: f64) -> (f64, f64, [f64; 2], (usize, usize)) {
    let mut worst = (0.0, 0.0, [0.0; 2], (0, 0));
    for &r in radii {
        for off in OFFSETS {
            let e = disc_error(r, off, tolerance);
            if e.0 > worst.0 {
                worst = e;
            }
        }
    }
    worst
}

#[test]
fn discs_match_closed_form_at_fine_tolerance() {
    // At a tolerance of 1e-6 px the flattening leaves at most ~⅔·1e-6 px² per px of arc; the
    // 16-cubic circle of `Path::circle` is off the true circle by at most ~1e-7·r radially.
    // A pixel holds at most ~π px of arc (r = 0.5), so the per-pixel error stays below
    // 4·(1e-6 + 1e-7·r).
    let tolerance = 1e-6;
    for r in [0.5, 0.8, 1.3, 2.7, 6.1, 17.0, 40.0] {
        for off in OFFSETS {
            let (e, _, _, (px, py)) = disc_error(r, off, tolerance);
            let bound = 4.0 * (tolerance + 1e-7 * r);
            assert!(
                e <= bound,
                "disc r = {r} at offset {off:?}: error {e:.3e} at pixel ({px}, {py}) over {bound:.1e}"
            );
        }
    }
}

#[test]
fn flatten_tolerance_keeps_disc_error_below_third_step() {
    // The worst case is a disc smaller than a pixel: its whole perimeter (π px at r = ½)
    // lies in one pixel, and the chords lose about ⅔·tolerance per px of arc.
    let bound = 1.0 / (3.0 * 255.0);
    let radii = radii();
    let (e, r, off, px) = max_disc_error(&radii, DEFAULT_TOLERANCE);
    println!(
        "discs r = 0.5..200 at DEFAULT_TOLERANCE = {DEFAULT_TOLERANCE}: max per-pixel error \
         {e:.4e} (r = {r}, offset {off:?}, pixel {px:?}); bound 1/(3·255) = {bound:.4e}"
    );
    if e > bound {
        // Say which tolerance would do, for the report.
        let mut lines = Vec::new();
        for k in [11, 12] {
            let t = 2f64.powi(-k);
            let (et, rt, _, _) = max_disc_error(&radii, t);
            lines.push(format!("tolerance 2^-{k} gives {et:.4e} (at r = {rt})"));
        }
        panic!(
            "per-pixel disc error {e:.4e} at r = {r}, offset {off:?}, pixel {px:?} exceeds \
             1/(3·255) = {bound:.4e} at DEFAULT_TOLERANCE = {DEFAULT_TOLERANCE}; {}",
            lines.join("; ")
        );
    }
}
