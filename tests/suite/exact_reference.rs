//! The exact engine against independent references (tests/support/reference.rs) and against
//! properties that exact box-filter coverage must have.
//!
//! Bounds. The engine computes in f64 but hands coverage out as `Cell::value`, an `f32`, so
//! a value can be off by half an f32 step (`storage_slack`, up to 3e-8 near 1) whatever the
//! f64 arithmetic does. Every bound below is "the storage rounding of the values compared,
//! plus an f64 term" and the f64 term is what the test really measures: 1e-12 px² per pixel
//! unless stated. If `Cell::value` becomes an `f64`, `storage_slack` shrinks to f64 rounding
//! by itself and the bounds tighten with it.

use crate::support;

use prefilter::{FillRule, Path};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::cell::Cell;
use support::reference::{
    coverage_overlay, coverage_overlay_stats, coverage_slabs, pixel_areas, shoelace, Contour, Pt,
    Rule,
};
use support::{check_close, exact, exact_path, runner, storage_slack, Max};

const RULES: [FillRule; 2] = [FillRule::NonZero, FillRule::EvenOdd];

/// The f64 part of every per-pixel bound, in px².
const F64_SLACK: f64 = 1e-12;

// ---------------------------------------------------------------------------------------
// Strategies.

/// A contour of 3–12 vertices in `[lo, hi]²`; half the time snapped to a quarter-pixel grid,
/// which makes axis-aligned edges, edges on pixel boundaries, shared and collinear edges and
/// vertices on other edges common.
fn contour(lo: f64, hi: f64) -> impl Strategy<Value = Contour> {
    (
        any::<bool>(),
        prop::collection::vec((lo..hi, lo..hi), 3..=12),
    )
        .prop_map(|(snap, pts)| {
            pts.into_iter()
                .map(|(x, y)| {
                    if snap {
                        [(x * 4.0).round() / 4.0, (y * 4.0).round() / 4.0]
                    } else {
                        [x, y]
                    }
                })
                .collect()
        })
}

/// 1–3 contours, self-intersecting ones included, with some vertices off the canvas.
fn paths(lo: f64, hi: f64) -> impl Strategy<Value = Vec<Contour>> {
    prop::collection::vec(contour(lo, hi), 1..=3)
}

fn rule_name(rule: FillRule) -> &'static str {
    match rule {
        FillRule::NonZero => "nonzero",
        FillRule::EvenOdd => "even-odd",
    }
}

fn check_unit_interval(cov: &[f64]) -> Result<(), TestCaseError> {
    for (i, &v) in cov.iter().enumerate() {
        prop_assert!((0.0..=1.0).contains(&v), "pixel {i} has coverage {v}");
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// The two references against each other.

#[test]
fn references_agree_on_random_paths() {
    const W: usize = 12;
    let worst = Max::default();
    let (unsnapped, vertices, max_move_steps) = (Cell::new(0), Cell::new(0), Max::default());
    runner(128)
        .run(&paths(-3.0, 15.0), |contours| {
            for rule in RULES {
                let (a, stats) = coverage_overlay_stats(&contours, rule.into(), W, W);
                let b = coverage_slabs(&contours, rule.into(), W, W);
                vertices.set(vertices.get() + stats.vertices);
                unsnapped.set(unsnapped.get() + stats.unsnapped);
                max_move_steps.see(stats.max_move / stats.grid_step, String::new);
                for (i, (&x, &y)) in a.iter().zip(&b).enumerate() {
                    let d = (x - y).abs();
                    worst.see(d, || {
                        format!("{} pixel {i} of {contours:?}", rule_name(rule))
                    });
                    prop_assert!(
                        d <= F64_SLACK,
                        "{}: pixel ({}, {}): i_overlay reference {x}, slab reference {y}",
                        rule_name(rule),
                        i % W,
                        i / W
                    );
                    // Both are coverages, up to f64 rounding.
                    prop_assert!((-1e-12..=1.0 + 1e-12).contains(&y));
                }
            }
            Ok(())
        })
        .unwrap();
    println!(
        "references: max |i_overlay − slabs| = {:.3e} ({}); {} of {} output vertices not put \
         back; largest move {:.1} grid steps",
        worst.get(),
        worst.at(),
        unsnapped.get(),
        vertices.get(),
        max_move_steps.get()
    );
}

#[test]
fn references_agree_on_closed_forms() {
    // A unit square at a fractional position and a triangle: per-pixel areas by clipping.
    let square: Contour = vec![[0.25, 0.5], [1.25, 0.5], [1.25, 1.5], [0.25, 1.5]];
    let tri: Contour = vec![[0.3, 0.2], [2.7, 1.1], [1.1, 2.9]];
    for shape in [square, tri] {
        let truth = pixel_areas(&shape, 3, 3);
        for rule in [Rule::NonZero, Rule::EvenOdd] {
            for got in [
                coverage_overlay(std::slice::from_ref(&shape), rule, 3, 3),
                coverage_slabs(std::slice::from_ref(&shape), rule, 3, 3),
            ] {
                for (g, t) in got.iter().zip(&truth) {
                    assert!((g - t).abs() < 1e-14, "{got:?} vs {truth:?}");
                }
            }
        }
    }
    // The square covers exactly 0.375 of pixel (0, 0) (0.75 × 0.5) and 0.125 of (1, 0).
    let sq = pixel_areas(&[[0.25, 0.5], [1.25, 0.5], [1.25, 1.5], [0.25, 1.5]], 3, 3);
    assert_eq!(sq[0], 0.375);
    assert_eq!(sq[1], 0.125);
}

// ---------------------------------------------------------------------------------------
// The engine against the references.

#[test]
fn exact_matches_references_on_random_paths() {
    const W: usize = 12;
    let (vs_overlay, vs_slabs, raw) = (Max::default(), Max::default(), Max::default());
    runner(128)
        .run(&paths(-3.0, 15.0), |contours| {
            // Even-odd keeps a subset of what nonzero keeps (odd windings are non-zero).
            let (nz, eo) = (
                exact(&contours, FillRule::NonZero, W, W),
                exact(&contours, FillRule::EvenOdd, W, W),
            );
            for (i, (&a, &b)) in nz.iter().zip(&eo).enumerate() {
                prop_assert!(
                    b <= a + storage_slack(a) + storage_slack(b) + F64_SLACK,
                    "pixel {i}: even-odd {b} > nonzero {a}"
                );
            }
            for rule in RULES {
                let got = exact(&contours, rule, W, W);
                check_unit_interval(&got)?;
                let over = coverage_overlay(&contours, rule.into(), W, W);
                let slab = coverage_slabs(&contours, rule.into(), W, W);
                let what = format!("{} {contours:?}", rule_name(rule));
                let d = check_close(&got, &over, W, F64_SLACK, &format!("vs i_overlay, {what}"))?;
                vs_overlay.see(d, || what.clone());
                let d = check_close(&got, &slab, W, F64_SLACK, &format!("vs slabs, {what}"))?;
                vs_slabs.see(d, || what.clone());
                raw.see(support::max_diff(&got, &slab).1, String::new);
            }
            Ok(())
        })
        .unwrap();
    println!(
        "engine: max |exact − reference| = {:.3e} raw; beyond f32 storage rounding: \
         {:.3e} vs i_overlay, {:.3e} vs slabs",
        raw.get(),
        vs_overlay.get(),
        vs_slabs.get()
    );
}

/// Regression (found by this campaign, fixed in 5e89836): a horizontal edge that crosses
/// the left side of a pixel needing the exact resolve was not seen as a change of the
/// winding along that side; the winding carried in was then the rounded mean everywhere.
/// Here the rectangle's top and bottom edges cross into pixel 2, where a speck makes a third
/// chain: the rounded mean −0.6 → −1 filled the whole pixel (1.0 instead of 0.6 + speck).
/// The rectangle alone went wrong the same way before two-chain pixels got a fast path.
#[test]
fn horizontal_edges_crossing_into_a_resolved_pixel() {
    let mut path = Path::rect(0.5, 0.2, 3.0, 0.6);
    path.move_to(2.2, 0.85)
        .line_to(2.6, 0.85)
        .line_to(2.4, 0.95)
        .close();
    let speck = 0.5 * 0.4 * 0.1;
    let want = [0.3, 0.6, 0.6 + speck, 0.3, 0.0];
    for rule in RULES {
        let cov = exact_path(&path, rule, 5, 1, 1e-3);
        for (x, (&g, &t)) in cov.iter().zip(&want).enumerate() {
            assert!(
                (g - t).abs() <= storage_slack(t) + F64_SLACK,
                "{}: pixel ({x}, 0) = {g}, expected {t}; all: {cov:?}",
                rule_name(rule)
            );
        }
    }
    let cov = exact_path(
        &Path::rect(0.5, 0.2, 3.0, 0.6),
        FillRule::NonZero,
        5,
        1,
        1e-3,
    );
    assert_close(&cov, &[0.3, 0.6, 0.6, 0.3, 0.0], 5, "thin rectangle alone");
}

// ---------------------------------------------------------------------------------------
// Properties.

/// A simple polygon, star-shaped around `(cx, cy)`: vertex `k` of `n` at angle
/// `(k + jitter_k)·2π/n` with `jitter_k < 0.45`, so consecutive angles are less than π apart
/// and the centre stays in the polygon's kernel.
fn star_shaped(cx: f64, cy: f64, jitter: &[f64], radii: &[f64]) -> Contour {
    let n = jitter.len() as f64;
    jitter
        .iter()
        .zip(radii)
        .enumerate()
        .map(|(k, (&j, &r))| {
            let t = (k as f64 + j) * std::f64::consts::TAU / n;
            [cx + r * t.cos(), cy + r * t.sin()]
        })
        .collect()
}

#[test]
fn simple_polygon_inside_canvas_sums_to_its_area() {
    const W: usize = 12;
    let strategy = (
        3.0..9.0f64,
        3.0..9.0f64,
        prop::collection::vec(0.0..0.45f64, 3..=12),
        prop::collection::vec(0.05..2.95f64, 12),
        any::<bool>(),
    );
    let worst_rel = Max::default();
    runner(128)
        .run(&strategy, |(cx, cy, jitter, radii, reverse)| {
            let mut poly = star_shaped(cx, cy, &jitter, &radii);
            if reverse {
                poly.reverse();
            }
            let area = shoelace(&poly).abs();
            for rule in RULES {
                let cov = exact(std::slice::from_ref(&poly), rule, W, W);
                check_unit_interval(&cov)?;
                let sum: f64 = cov.iter().sum();
                let bound: f64 =
                    cov.iter().map(|&v| storage_slack(v)).sum::<f64>() + 1e-12 * (1.0 + area);
                prop_assert!(
                    (sum - area).abs() <= bound,
                    "{}: Σ coverage {sum} vs area {area} ({poly:?})",
                    rule_name(rule)
                );
                // The brief's looser requirement, stated for the record.
                prop_assert!((sum - area).abs() <= 1e-6 * area);
                worst_rel.see((sum - area).abs() / area, || format!("{poly:?}"));
            }
            Ok(())
        })
        .unwrap();
    println!(
        "simple polygons: max relative |Σ coverage − area| = {:.3e}",
        worst_rel.get()
    );
}

/// A convex polygon: points on an ellipse at sorted angles.
fn convex(cx: f64, cy: f64, rx: f64, ry: f64, angles: &[f64]) -> Contour {
    let mut a: Vec<f64> = angles.to_vec();
    a.sort_by(f64::total_cmp);
    a.dedup_by(|x, y| (*x - *y).abs() < 1e-3);
    a.iter()
        .map(|&t| [cx + rx * t.cos(), cy + ry * t.sin()])
        .collect()
}

#[test]
fn halves_split_by_a_chord_add_up_to_the_whole() {
    const W: usize = 12;
    let strategy = (
        (-1.0..13.0f64, -1.0..13.0f64, 0.3..5.0f64, 0.3..5.0f64),
        prop::collection::vec(0.0..std::f64::consts::TAU, 3..=10),
        (any::<prop::sample::Index>(), any::<prop::sample::Index>()),
        (0.0..1.0f64, 0.0..1.0f64),
    );
    let worst = Max::default();
    runner(128)
        .run(&strategy, |((cx, cy, rx, ry), angles, (ei, ej), (s, t))| {
            let poly = convex(cx, cy, rx, ry, &angles);
            let n = poly.len();
            prop_assume!(n >= 3);
            // Two different edges.
            let i = ei.index(n);
            let j = (i + 1 + ej.index(n - 1)) % n;
            // Chord from a point on edge i to a point on edge j (end points allowed).
            let on_edge = |k: usize, u: f64| -> Pt {
                let (a, b) = (poly[k], poly[(k + 1) % n]);
                [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
            };
            let (p, q) = (on_edge(i, s), on_edge(j, t));
            let walk = |from: usize, to: usize| -> Vec<Pt> {
                let mut v = Vec::new();
                let mut k = (from + 1) % n;
                loop {
                    v.push(poly[k]);
                    if k == to {
                        break;
                    }
                    k = (k + 1) % n;
                }
                v
            };
            let mut a = vec![p];
            a.extend(walk(i, j));
            a.push(q);
            let mut b = vec![q];
            b.extend(walk(j, i));
            b.push(p);
            for rule in RULES {
                let whole = exact(std::slice::from_ref(&poly), rule, W, W);
                let ca = exact(std::slice::from_ref(&a), rule, W, W);
                let cb = exact(std::slice::from_ref(&b), rule, W, W);
                // The whole against an independent truth first.
                check_close(&whole, &pixel_areas(&poly, W, W), W, F64_SLACK, "whole")?;
                for k in 0..W * W {
                    let d = (ca[k] + cb[k] - whole[k]).abs();
                    let bound = storage_slack(ca[k])
                        + storage_slack(cb[k])
                        + storage_slack(whole[k])
                        + F64_SLACK;
                    prop_assert!(
                        d <= bound,
                        "{}: pixel ({}, {}): {} + {} != {} (whole {poly:?}, halves {a:?} {b:?})",
                        rule_name(rule),
                        k % W,
                        k / W,
                        ca[k],
                        cb[k],
                        whole[k]
                    );
                    worst.see(d, String::new);
                }
            }
            Ok(())
        })
        .unwrap();
    println!("chord split: max |a + b − whole| = {:.3e}", worst.get());
}

#[test]
fn integer_translation_shifts_coverage() {
    const W: usize = 8;
    let strategy = (paths(-2.0, 10.0), -3i32..=3, -3i32..=3);
    let worst = Max::default();
    runner(128)
        .run(&strategy, |(contours, dx, dy)| {
            let moved: Vec<Contour> = contours
                .iter()
                .map(|c| c.iter().map(|p| support::shift(*p, dx as f64, dy as f64)).collect())
                .collect();
            for rule in RULES {
                let a = exact(&contours, rule, W, W);
                let b = exact(&moved, rule, W, W);
                for y in 0..W as i32 {
                    for x in 0..W as i32 {
                        let (sx, sy) = (x - dx, y - dy);
                        if !(0..W as i32).contains(&sx) || !(0..W as i32).contains(&sy) {
                            continue;
                        }
                        let (u, v) = (a[(sy * W as i32 + sx) as usize], b[(y * W as i32 + x) as usize]);
                        let d = (u - v).abs();
                        prop_assert!(
                            d <= 2.0 * storage_slack(u) + F64_SLACK,
                            "{}: shifted by ({dx}, {dy}): pixel ({x}, {y}) = {v}, source ({sx}, {sy}) = {u}; {contours:?}",
                            rule_name(rule)
                        );
                        worst.see(d, String::new);
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    println!("translation: max difference {:.3e}", worst.get());
}

#[test]
fn mirror_images_give_mirrored_coverage() {
    const W: usize = 12;
    let worst = Max::default();
    runner(128)
        .run(&paths(-3.0, 15.0), |contours| {
            let wf = W as f64;
            for (mx, my) in [(true, false), (false, true), (true, true)] {
                let m: Vec<Contour> = contours
                    .iter()
                    .map(|c| {
                        c.iter()
                            .map(|p| {
                                [
                                    if mx { wf - p[0] } else { p[0] },
                                    if my { wf - p[1] } else { p[1] },
                                ]
                            })
                            .collect()
                    })
                    .collect();
                for rule in RULES {
                    let a = exact(&contours, rule, W, W);
                    let b = exact(&m, rule, W, W);
                    for y in 0..W {
                        for x in 0..W {
                            let sx = if mx { W - 1 - x } else { x };
                            let sy = if my { W - 1 - y } else { y };
                            let (u, v) = (a[sy * W + sx], b[y * W + x]);
                            let d = (u - v).abs();
                            prop_assert!(
                                d <= 2.0 * storage_slack(u) + F64_SLACK,
                                "{}: mirror (x: {mx}, y: {my}): pixel ({x}, {y}) = {v}, source = {u}; {contours:?}",
                                rule_name(rule)
                            );
                            worst.see(d, String::new);
                        }
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    println!("mirror: max difference {:.3e}", worst.get());
}

/// Length of `[a0, a1] ∩ [b0, b1]`.
fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// Area of `[x0, x1] × [y0, y1]` inside pixel `(px, py)`.
fn rect_in_pixel(r: [f64; 4], px: usize, py: usize) -> f64 {
    let (px, py) = (px as f64, py as f64);
    overlap(r[0], r[2], px, px + 1.0) * overlap(r[1], r[3], py, py + 1.0)
}

fn rect_contour(r: [f64; 4], reverse: bool) -> Contour {
    let mut c = vec![[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]];
    if reverse {
        c.reverse();
    }
    c
}

#[test]
fn two_overlapping_rectangles_union_and_symmetric_difference() {
    const W: usize = 8;
    let rect = (-2.0..9.0f64, -2.0..9.0f64, 0.05..6.0f64, 0.05..6.0f64)
        .prop_map(|(x, y, w, h)| [x, y, x + w, y + h]);
    let strategy = (rect.clone(), rect, any::<bool>());
    runner(128)
        .run(&strategy, |(a, b, opposite)| {
            let i = [
                a[0].max(b[0]),
                a[1].max(b[1]),
                a[2].min(b[2]),
                a[3].min(b[3]),
            ];
            let contours = vec![rect_contour(a, false), rect_contour(b, opposite)];
            for rule in RULES {
                let got = exact(&contours, rule, W, W);
                let mut want = vec![0.0; W * W];
                for py in 0..W {
                    for px in 0..W {
                        let (ca, cb) = (rect_in_pixel(a, px, py), rect_in_pixel(b, px, py));
                        let ci = if i[0] < i[2] && i[1] < i[3] {
                            rect_in_pixel(i, px, py)
                        } else {
                            0.0
                        };
                        // Same direction: winding 2 in the intersection, which nonzero keeps;
                        // opposite: winding 0 there. Even-odd drops it either way.
                        want[py * W + px] = match (rule, opposite) {
                            (FillRule::NonZero, false) => ca + cb - ci,
                            _ => ca + cb - 2.0 * ci,
                        };
                    }
                }
                check_close(
                    &got,
                    &want,
                    W,
                    F64_SLACK,
                    &format!("{} {a:?} {b:?} opposite {opposite}", rule_name(rule)),
                )?;
            }
            Ok(())
        })
        .unwrap();
}

// ---------------------------------------------------------------------------------------
// The cases of DESIGN.md 3.2 and 3.6.

fn assert_close(got: &[f64], want: &[f64], w: usize, what: &str) {
    for (i, (&g, &t)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - t).abs() <= storage_slack(t) + F64_SLACK,
            "{what}: pixel ({}, {}) = {g:.17}, expected {t:.17}\n got {got:?}\nwant {want:?}",
            i % w,
            i / w
        );
    }
}

#[test]
fn stripes_overlapping_by_0_3_in_one_pixel() {
    // Vertical stripes [0.1, 0.6] and [0.3, 0.8] (+1 px) crossing every row of a 3 × 2 canvas.
    let v = |x0: f64, rev| rect_contour([1.0 + x0, -1.0, 1.5 + x0, 3.0], rev);
    // Horizontal stripes [0.1, 0.6] and [0.3, 0.8] in row 0, across a 4 px wide canvas and
    // beyond it on both sides.
    let h = |y0: f64, rev| rect_contour([-1.0, y0, 5.0, y0 + 0.5], rev);
    for opposite in [false, true] {
        let vs = vec![v(0.1, false), v(0.3, opposite)];
        let hs = vec![h(0.1, false), h(0.3, opposite)];
        for rule in RULES {
            // Mean winding 1.0 (same direction) or 0.0 (opposite), yet the coverage is
            // 0.7 (union) or 0.4 (symmetric difference).
            let c = match (rule, opposite) {
                (FillRule::NonZero, false) => 0.7,
                _ => 0.4,
            };
            let what = format!("{} opposite {opposite}", rule_name(rule));
            assert_close(
                &exact(&vs, rule, 3, 2),
                &[0.0, c, 0.0, 0.0, c, 0.0],
                3,
                &format!("vertical stripes, {what}"),
            );
            assert_close(
                &exact(&hs, rule, 4, 1),
                &[c, c, c, c],
                4,
                &format!("horizontal stripes, {what}"),
            );
        }
    }
}

#[test]
fn windings_plus_one_and_minus_one_meet_in_one_pixel() {
    // Left rectangle clockwise, right one anticlockwise, sharing the edge x = 1.5 inside
    // pixel (1, 1): winding −1 on one side, +1 on the other, mean 0 over the pixel part.
    let left = rect_contour([1.2, 1.25, 1.5, 1.75], false);
    let right = rect_contour([1.5, 1.25, 1.9, 1.75], true);
    let contours = vec![left.clone(), right.clone()];
    assert_eq!(
        support::reference::winding_at(&contours, [1.3, 1.5]),
        -support::reference::winding_at(&contours, [1.7, 1.5])
    );
    for rule in RULES {
        let got = exact(&contours, rule, 3, 3);
        let mut want = vec![0.0; 9];
        want[4] = 0.7 * 0.5;
        assert_close(&got, &want, 3, rule_name(rule));
    }
    // The same pair spread over the whole canvas, meeting at x = 1.5.
    let contours = vec![
        rect_contour([-1.0, -1.0, 1.5, 4.0], false),
        rect_contour([1.5, -1.0, 4.0, 4.0], true),
    ];
    for rule in RULES {
        assert_close(&exact(&contours, rule, 3, 3), &[1.0; 9], 3, rule_name(rule));
    }
}

/// The pentagram {5/2} with circumradius `r` around `(cx, cy)`, as one self-crossing contour.
fn pentagram(cx: f64, cy: f64, r: f64, phase: f64) -> Contour {
    (0..5)
        .map(|k| {
            let t = phase + std::f64::consts::TAU * (2 * k) as f64 / 5.0;
            [cx + r * t.cos(), cy + r * t.sin()]
        })
        .collect()
}

#[test]
fn pentagram_under_both_rules() {
    use std::f64::consts::PI;
    for (cx, cy, r, phase, w) in [
        (6.0, 6.0, 5.0, -PI / 2.0, 12),
        (6.3, 5.7, 4.1, 0.3, 12),
        (1.5, 1.5, 0.9, 0.1, 3),
        (1.37, 1.61, 0.45, 1.0, 3),
    ] {
        let star = vec![pentagram(cx, cy, r, phase)];
        // Inner pentagon's circumradius; the star (nonzero) is the decagon of radii r and
        // r_in; even-odd leaves out the inner pentagon.
        let r_in = r * (2.0 * PI / 5.0).cos() / (PI / 5.0).cos();
        let nonzero_area = 5.0 * r * r_in * (PI / 5.0).sin();
        let pentagon = 2.5 * r_in * r_in * (2.0 * PI / 5.0).sin();
        for (rule, area) in [
            (FillRule::NonZero, nonzero_area),
            (FillRule::EvenOdd, nonzero_area - pentagon),
        ] {
            let got = exact(&star, rule, w, w);
            let what = format!("{} star r = {r} at ({cx}, {cy})", rule_name(rule));
            assert_close(&got, &coverage_overlay(&star, rule.into(), w, w), w, &what);
            assert_close(&got, &coverage_slabs(&star, rule.into(), w, w), w, &what);
            let sum: f64 = got.iter().sum();
            let bound: f64 = got.iter().map(|&v| storage_slack(v)).sum::<f64>() + 1e-12;
            assert!(
                (sum - area).abs() <= bound,
                "{what}: Σ coverage {sum}, closed form {area}"
            );
        }
    }
}

#[test]
fn many_concentric_squares_in_one_pixel() {
    // 64 squares centred in pixel (2, 2), half-sides 0.45·k/64.
    let n = 64;
    let half = |k: usize| 0.45 * k as f64 / n as f64;
    for alternate in [false, true] {
        let contours: Vec<Contour> = (1..=n)
            .map(|k| {
                let s = half(k);
                rect_contour(
                    [2.5 - s, 2.5 - s, 2.5 + s, 2.5 + s],
                    alternate && k % 2 == 0,
                )
            })
            .collect();
        // Windings from the outside in: 1, 2, 3, … (same direction) or 1, 0, 1, 0, ….
        let ring = |k: usize| (2.0 * half(k)).powi(2) - (2.0 * half(k - 1)).powi(2);
        let odd_rings: f64 = (1..=n).filter(|k| (n - k) % 2 == 0).map(ring).sum();
        for rule in RULES {
            let want_centre = match (rule, alternate) {
                (FillRule::NonZero, false) => (2.0 * half(n)).powi(2),
                _ => odd_rings,
            };
            let mut want = vec![0.0; 25];
            want[12] = want_centre;
            assert_close(
                &exact(&contours, rule, 5, 5),
                &want,
                5,
                &format!("{} alternate {alternate}", rule_name(rule)),
            );
        }
    }
}

#[test]
fn many_random_contours_crossing_one_pixel() {
    // 8–40 triangles with a vertex in pixel (1, 1) of a 3 × 3 canvas, most reaching out
    // of it.
    let tri = (
        1.0..2.0f64,
        1.0..2.0f64,
        -0.5..3.5f64,
        -0.5..3.5f64,
        -0.5..3.5f64,
        -0.5..3.5f64,
    )
        .prop_map(|(a, b, c, d, e, f)| vec![[a, b], [c, d], [e, f]]);
    let strategy = prop::collection::vec(tri, 8..=40);
    let worst = Max::default();
    runner(64)
        .run(&strategy, |contours| {
            for rule in RULES {
                let got = exact(&contours, rule, 3, 3);
                check_unit_interval(&got)?;
                let want = coverage_slabs(&contours, rule.into(), 3, 3);
                let d = check_close(&got, &want, 3, F64_SLACK, rule_name(rule))?;
                worst.see(d, String::new);
                let over = coverage_overlay(&contours, rule.into(), 3, 3);
                check_close(&got, &over, 3, F64_SLACK, rule_name(rule))?;
            }
            Ok(())
        })
        .unwrap();
    println!(
        "many contours: max difference beyond storage rounding {:.3e}",
        worst.get()
    );
}

#[test]
fn specks_add_exactly_their_area() {
    // A triangle of area 1e-6 … 1e-2 px² (at most 0.45 px from its centre, so it stays on
    // the 4 × 4 canvas), inside one pixel or across pixel sides, of either orientation.
    let strategy = (
        0.5..3.5f64,
        0.5..3.5f64,
        -6.0..-2.0f64,
        prop::collection::vec(0.0..std::f64::consts::TAU, 3),
        any::<bool>(),
    );
    runner(256)
        .run(&strategy, |(cx, cy, log_area, angles, reverse)| {
            let target = 10f64.powf(log_area);
            let unit: Vec<Pt> = angles.iter().map(|t| [t.cos(), t.sin()]).collect();
            let a1 = shoelace(&unit).abs();
            prop_assume!(a1 > 0.05);
            let k = (target / a1).sqrt();
            let mut tri: Contour = unit
                .iter()
                .map(|u| [cx + k * u[0], cy + k * u[1]])
                .collect();
            if reverse {
                tri.reverse();
            }
            let area = shoelace(&tri).abs();
            for rule in RULES {
                let got = exact(std::slice::from_ref(&tri), rule, 4, 4);
                check_close(&got, &pixel_areas(&tri, 4, 4), 4, 1e-15, rule_name(rule))?;
                let sum: f64 = got.iter().sum();
                let bound = got.iter().map(|&v| storage_slack(v)).sum::<f64>() + 1e-15;
                prop_assert!(
                    (sum - area).abs() <= bound,
                    "speck of area {area}: Σ coverage {sum} ({tri:?})"
                );
            }
            Ok(())
        })
        .unwrap();
}

/// A parallelogram of vertical thickness `t` along `a → b`.
fn sliver(a: Pt, b: Pt, t: f64) -> Contour {
    vec![a, b, [b[0], b[1] + t], [a[0], a[1] + t]]
}

#[test]
fn thin_slivers_add_their_area() {
    // DESIGN.md 3.6: 1e-3 px wide across 250 px.
    let s = sliver([3.0, 1.2], [253.0, 1.9], 1e-3);
    let got = exact(std::slice::from_ref(&s), FillRule::NonZero, 256, 3);
    assert_close(&got, &pixel_areas(&s, 256, 3), 256, "sliver across 250 px");
    // The area is 250 × 1e-3; each of the ~500 cells may be off by its f32 rounding
    // (~6e-11 at 1e-3).
    let sum: f64 = got.iter().sum();
    let bound = got.iter().map(|&v| storage_slack(v)).sum::<f64>() + 1e-12;
    assert!(
        (sum - 0.25).abs() <= bound,
        "Σ coverage {sum}, area 0.25 (bound {bound:.2e})"
    );

    // Random slivers 1e-4 … 1e-2 px thick, at any angle, over a 64 × 8 canvas.
    let strategy = (
        (-2.0..66.0f64, -1.0..9.0f64, -2.0..66.0f64, -1.0..9.0f64),
        -4.0..-2.0f64,
        any::<bool>(),
    );
    runner(64)
        .run(&strategy, |((x0, y0, x1, y1), log_t, rev)| {
            let mut s = sliver([x0, y0], [x1, y1], 10f64.powf(log_t));
            if rev {
                s.reverse();
            }
            for rule in RULES {
                let got = exact(std::slice::from_ref(&s), rule, 64, 8);
                check_close(
                    &got,
                    &pixel_areas(&s, 64, 8),
                    64,
                    F64_SLACK,
                    rule_name(rule),
                )?;
            }
            Ok(())
        })
        .unwrap();
}
