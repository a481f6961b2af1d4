//! Dense pixels: thousands of segments inside one or a few pixels, where every pixel goes to
//! the exact resolve (the sweep of src/engine/exact/sweep.rs), against independent truths:
//!
//! - the slab reference of tests/suite/support/reference.rs (`coverage_slabs`, which shares
//!   no code with the engine), for random closed polygons, self-intersecting, under both
//!   rules;
//! - closed forms: a regular star polygon {p/q} (the regions of each winding are star
//!   polygons whose radii follow from the edges' distance to the centre), many copies of one
//!   square, fans of wedges that all meet in one point, axis-aligned rectangles on a grid
//!   (their coverage counted cell by cell), stacks of slivers.
//!
//! Bounds: as in exact_reference.rs, the storage rounding of each value plus an f64 term.
//! Here the f64 term grows with the work: the engine and the slab reference each add a few
//! ulp a trapezoid, and a dense pixel has one trapezoid per piece and per crossing, so the
//! term is `1e-12 + 1e-15 · (segments + crossings)` px² (a missed or misplaced crossing costs
//! orders of magnitude more). The largest difference found (f32 storage rounding included:
//! the engine hands out f32 values) is printed.

use crate::support;

use prefilter::FillRule;
use support::catalogue::Rng;
use support::reference::{coverage_slabs, Contour, Pt};
use support::{check_close, exact, storage_slack, Max};

const RULES: [FillRule; 2] = [FillRule::NonZero, FillRule::EvenOdd];

/// The f64 part of the bound for `work` segments and crossings (see the module docs).
fn f64_slack(work: usize) -> f64 {
    1e-12 + 1e-15 * work as f64
}

/// The number of crossings between the edges of `contours` (pairs of edges that cross at a
/// point inside both), to size the bound. O(e²), fine for the sizes here.
fn crossings(contours: &[Contour]) -> usize {
    let edges: Vec<(Pt, Pt)> = contours
        .iter()
        .flat_map(|c| (0..c.len()).map(move |i| (c[i], c[(i + 1) % c.len()])))
        .collect();
    let orient =
        |a: Pt, b: Pt, c: Pt| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let mut k = 0;
    for (i, &(a, b)) in edges.iter().enumerate() {
        for &(c, d) in &edges[i + 1..] {
            let (o1, o2) = (orient(a, b, c), orient(a, b, d));
            let (o3, o4) = (orient(c, d, a), orient(c, d, b));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                k += 1;
            }
        }
    }
    k
}

fn segments(contours: &[Contour]) -> usize {
    contours.iter().map(|c| c.len()).sum()
}

/// The engine against the slab reference under both rules, with the checks every coverage
/// must pass (values in [0, 1], even-odd at most nonzero). Returns the largest difference
/// (storage rounding included).
fn check_against_slabs(contours: &[Contour], w: usize, h: usize, what: &str) -> f64 {
    let slack = f64_slack(segments(contours) + crossings(contours));
    let mut worst: f64 = 0.0;
    let mut by_rule = Vec::new();
    for rule in RULES {
        let got = support::exact(contours, rule, w, h);
        for (i, &v) in got.iter().enumerate() {
            assert!((0.0..=1.0).contains(&v), "{what} {rule:?}: pixel {i} = {v}");
        }
        let want = coverage_slabs(contours, rule.into(), w, h);
        check_close(&got, &want, w, slack, &format!("{what} {rule:?}")).unwrap();
        worst = worst.max(support::max_diff(&got, &want).1);
        by_rule.push(got);
    }
    for (i, (&nz, &eo)) in by_rule[0].iter().zip(&by_rule[1]).enumerate() {
        assert!(
            eo <= nz + storage_slack(nz) + storage_slack(eo) + slack,
            "{what}: pixel {i}: even-odd {eo} > nonzero {nz}"
        );
    }
    worst
}

/// A closed random walk of `n` steps of length up to `step`, starting at a random point of
/// `[lo, hi]²` and reflected back into it at its sides.
fn random_walk(rng: &mut Rng, n: usize, lo: f64, hi: f64, step: f64) -> Contour {
    let reflect = |v: f64| {
        if v < lo {
            2.0 * lo - v
        } else if v > hi {
            2.0 * hi - v
        } else {
            v
        }
    };
    let mut p = [rng.range(lo, hi), rng.range(lo, hi)];
    (0..n)
        .map(|_| {
            let a = rng.range(0.0, std::f64::consts::TAU);
            let r = step * rng.f64();
            p = [reflect(p[0] + r * a.cos()), reflect(p[1] + r * a.sin())];
            p
        })
        .collect()
}

/// `n` points uniform in `[lo, hi]²`, as one closed polygon: nearly every pair of its edges
/// that can cross does (about n²/10 crossings).
fn random_polygon(rng: &mut Rng, n: usize, lo: f64, hi: f64) -> Contour {
    (0..n)
        .map(|_| [rng.range(lo, hi), rng.range(lo, hi)])
        .collect()
}

#[test]
fn random_walks_in_one_pixel_match_the_slab_reference() {
    // One to three closed random walks of 1000–3000 steps in the pixel of a 1 × 1 canvas,
    // some reaching its sides (vertices on the borders) and beyond (clipped there).
    let worst = Max::default();
    for seed in 0..8u64 {
        let mut rng = Rng::new(0xD15E_0000 + seed);
        let count = 1 + seed as usize % 3;
        let (lo, hi) = if seed % 4 == 3 {
            (-0.3, 1.3)
        } else {
            (0.0, 1.0)
        };
        let contours: Vec<Contour> = (0..count)
            .map(|_| {
                let n = 1000 + (rng.f64() * 2000.0) as usize;
                random_walk(&mut rng, n, lo, hi, 0.05)
            })
            .collect();
        let what = format!(
            "seed {seed}: {count} walks of {} steps",
            segments(&contours)
        );
        let d = check_against_slabs(&contours, 1, 1, &what);
        worst.see(d, || what.clone());
    }
    println!(
        "random walks in one pixel: largest difference {:.3e} ({})",
        worst.get(),
        worst.at()
    );
}

#[test]
fn random_polygons_with_many_crossings_match_the_slab_reference() {
    // 300–800 vertices uniform in the pixel: 10⁴–10⁵ crossings.
    let worst = Max::default();
    for (seed, n) in [(1u64, 300), (2, 500), (3, 800)] {
        let mut rng = Rng::new(0xC2055 + seed);
        let contours = vec![random_polygon(&mut rng, n, 0.0, 1.0)];
        let k = crossings(&contours);
        assert!(k > n * n / 20, "{n} vertices give only {k} crossings");
        let what = format!("{n} random vertices, {k} crossings");
        let d = check_against_slabs(&contours, 1, 1, &what);
        worst.see(d, || what.clone());
    }
    println!(
        "random polygons: largest difference {:.3e} ({})",
        worst.get(),
        worst.at()
    );
}

#[test]
fn random_walks_over_a_few_pixels_match_the_slab_reference() {
    // 3000-step walks over a 3 × 2 canvas: dense pixels next to dense pixels, so the winding
    // along a resolved pixel's left side steps many times.
    let worst = Max::default();
    for seed in 0..6u64 {
        let mut rng = Rng::new(0xF3E_0000 + seed);
        let contours = vec![
            random_walk(&mut rng, 3000, 0.0, 3.0, 0.08),
            random_walk(&mut rng, 1000, 0.5, 2.0, 0.2),
        ];
        let what = format!("seed {seed}");
        let d = check_against_slabs(&contours, 3, 2, &what);
        worst.see(d, || what.clone());
    }
    println!(
        "random walks over 3 × 2 pixels: largest difference {:.3e} ({})",
        worst.get(),
        worst.at()
    );
}

/// The regular star polygon {p/q} around `c` with outer radius `r`: vertex `k` at angle
/// `2πkq/p`, so each edge skips `q − 1` vertices.
fn star(c: Pt, r: f64, p: usize, q: usize) -> Contour {
    (0..p)
        .map(|k| {
            let t = std::f64::consts::TAU * (k * q % p) as f64 / p as f64 + 0.1;
            [c[0] + r * t.cos(), c[1] + r * t.sin()]
        })
        .collect()
}

/// Areas of {p/q} with outer radius `r` under nonzero and even-odd. Every edge lies on a line
/// at distance `d = r cos(πq/p)` from the centre, and two edge lines whose normals are
/// `2πm/p` apart meet at distance `ρ_m = d / cos(π(q − m)/p)`. The region of winding ≥ j is
/// the 2p-gon alternating between radii `ρ_{j−1}` and `ρ_j` at angles `π/p` apart, of area
/// `A_j = p ρ_{j−1} ρ_j sin(π/p)`; the winding is q at the centre.
fn star_areas(r: f64, p: usize, q: usize) -> (f64, f64) {
    let (pf, pi) = (p as f64, std::f64::consts::PI);
    let d = r * (pi * q as f64 / pf).cos();
    let rho = |m: usize| d / (pi * (q - m) as f64 / pf).cos();
    let at_least = |j: usize| {
        if j > q {
            0.0
        } else {
            pf * rho(j - 1) * rho(j) * (pi / pf).sin()
        }
    };
    let even_odd = (1..=q)
        .step_by(2)
        .map(|j| at_least(j) - at_least(j + 1))
        .sum();
    (at_least(1), even_odd)
}

#[test]
fn star_polygons_have_their_closed_form_areas() {
    let worst = Max::default();
    for (p, q) in [(5, 2), (7, 3), (101, 7), (1001, 3), (2001, 10)] {
        let shape = vec![star([0.5, 0.5], 0.45, p, q)];
        let (nonzero, even_odd) = star_areas(0.45, p, q);
        // Each edge crosses 2(q − 1) others.
        let slack = f64_slack(p + p * (q - 1));
        for (rule, want) in [(FillRule::NonZero, nonzero), (FillRule::EvenOdd, even_odd)] {
            let got = exact(&shape, rule, 1, 1);
            let what = format!("{{{p}/{q}}} {rule:?}");
            check_close(&got, &[want], 1, slack, &what).unwrap();
            worst.see((got[0] - want).abs(), || what.clone());
        }
        // The closed form, checked against the slab reference where that is quick.
        if p <= 101 {
            let slab = coverage_slabs(&shape, FillRule::NonZero.into(), 1, 1);
            assert!(
                (slab[0] - nonzero).abs() < 1e-12,
                "{{{p}/{q}}}: {slab:?} vs {nonzero}"
            );
            let slab = coverage_slabs(&shape, FillRule::EvenOdd.into(), 1, 1);
            assert!(
                (slab[0] - even_odd).abs() < 1e-12,
                "{{{p}/{q}}}: {slab:?} vs {even_odd}"
            );
        }
    }
    println!(
        "star polygons: largest difference {:.3e} ({})",
        worst.get(),
        worst.at()
    );
}

fn rect(r: [f64; 4], reverse: bool) -> Contour {
    let mut c = vec![[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]];
    if reverse {
        c.reverse();
    }
    c
}

#[test]
fn many_copies_of_one_square_cover_it_exactly() {
    // m copies of one square: every piece lies on m − 1 others. All turning the same way,
    // the winding inside is m; turning alternately, 1 or 0.
    for (square, w, h) in [
        ([0.2, 0.3, 0.7, 0.9], 1, 1),
        // Exactly pixel (1, 1): every piece on a pixel side.
        ([1.0, 1.0, 2.0, 2.0], 3, 3),
        // Across pixel sides, corners inside pixels.
        ([0.25, 0.5, 1.75, 1.125], 2, 2),
    ] {
        for m in [1000usize, 1001] {
            for alternate in [false, true] {
                let contours: Vec<Contour> = (0..m)
                    .map(|i| rect(square, alternate && i % 2 == 1))
                    .collect();
                let single = exact(&[rect(square, false)], FillRule::NonZero, w, h);
                let winding = if alternate { m % 2 } else { m };
                for rule in RULES {
                    let inside = match rule {
                        FillRule::NonZero => winding != 0,
                        FillRule::EvenOdd => winding % 2 == 1,
                    };
                    let want: Vec<f64> = single
                        .iter()
                        .map(|&v| if inside { v } else { 0.0 })
                        .collect();
                    let what = format!("{m} copies of {square:?}, alternate {alternate}, {rule:?}");
                    check_close(&exact(&contours, rule, w, h), &want, w, 1e-12, &what).unwrap();
                }
            }
        }
    }
}

#[test]
fn fans_of_wedges_through_one_point_add_their_areas() {
    // m bow-ties through the point c: A → A' → B' → B with A' = 2c − A, so 2m edges pass
    // through c. The wedges (angle α < π/m apart) are disjoint, one of winding +1 and one of
    // −1 in each bow-tie: under both rules the area is m r² sin α.
    let worst = Max::default();
    for (c, m, w) in [
        ([0.5, 0.5], 300usize, 1usize),
        ([0.313_717_9, 0.577_215_664_901_532_9], 500, 1),
        // The point on a pixel corner: four pixels share it.
        ([1.0, 1.0], 400, 2),
    ] {
        let r = 0.3;
        let alpha = 0.6 * std::f64::consts::PI / m as f64;
        let contours: Vec<Contour> = (0..m)
            .map(|k| {
                let t = std::f64::consts::PI * k as f64 / m as f64 + 0.05;
                let a = [c[0] + r * t.cos(), c[1] + r * t.sin()];
                let b = [c[0] + r * (t + alpha).cos(), c[1] + r * (t + alpha).sin()];
                let opposite = |p: Pt| [2.0 * c[0] - p[0], 2.0 * c[1] - p[1]];
                vec![a, opposite(a), opposite(b), b]
            })
            .collect();
        let want = m as f64 * r * r * alpha.sin();
        for rule in RULES {
            let got = exact(&contours, rule, w, w);
            let total = support::catalogue::sum(got.iter().copied());
            let slack = w as f64 * w as f64 * (f64_slack(4 * m) + 6e-8);
            let what = format!("{m} bow-ties through {c:?}, {rule:?}");
            assert!(
                (total - want).abs() <= slack,
                "{what}: total {total:.17}, expected {want:.17}"
            );
            worst.see((total - want).abs(), || what.clone());
            if w == 1 {
                check_close(&got, &[want], 1, f64_slack(4 * m), &what).unwrap();
            }
        }
        // Per pixel against the slab reference.
        check_against_slabs(&contours, w, w, &format!("{m} bow-ties through {c:?}"));
    }
    println!(
        "fans through one point: largest |total − closed form| {:.3e} ({})",
        worst.get(),
        worst.at()
    );
}

#[test]
fn grid_rectangles_match_their_counted_cells() {
    // Axis-aligned rectangles with corners on the 1/16 grid of a 2 × 2 canvas, of either
    // orientation: only vertical and horizontal pieces, most of them collinear with others
    // and many on pixel sides. The winding is constant on each grid cell, so the coverage is
    // the count of cells where the rule holds, times 1/256.
    const G: usize = 16;
    const W: usize = 2;
    for seed in 0..8u64 {
        let mut rng = Rng::new(0x9121D + seed);
        let n = 200 + 300 * seed as usize;
        let mut winding = vec![0i64; (W * G) * (W * G)];
        let mut contours = Vec::new();
        for _ in 0..n {
            let mut pick = || (rng.f64() * (W * G + 1) as f64) as usize;
            let (mut x0, mut x1, mut y0, mut y1) = (pick(), pick(), pick(), pick());
            if x0 == x1 || y0 == y1 {
                continue;
            }
            if x0 > x1 {
                std::mem::swap(&mut x0, &mut x1);
            }
            if y0 > y1 {
                std::mem::swap(&mut y0, &mut y1);
            }
            let reverse = rng.f64() < 0.5;
            let g = |v: usize| v as f64 / G as f64;
            contours.push(rect([g(x0), g(y0), g(x1), g(y1)], reverse));
            // Winding −1 inside a `rect` as it is (its left side goes up), +1 reversed.
            for y in y0..y1 {
                for x in x0..x1 {
                    winding[y * W * G + x] += if reverse { 1 } else { -1 };
                }
            }
        }
        for rule in RULES {
            let mut want = vec![0.0; W * W];
            for (i, &wn) in winding.iter().enumerate() {
                let inside = match rule {
                    FillRule::NonZero => wn != 0,
                    FillRule::EvenOdd => wn.rem_euclid(2) == 1,
                };
                if inside {
                    let (x, y) = (i % (W * G), i / (W * G));
                    want[(y / G) * W + x / G] += 1.0 / (G * G) as f64;
                }
            }
            let what = format!("seed {seed}: {} rectangles, {rule:?}", contours.len());
            check_close(&exact(&contours, rule, W, W), &want, W, 1e-12, &what).unwrap();
        }
    }
}

#[test]
fn stacks_of_slivers_add_their_areas() {
    // Thousands of disjoint triangles, each in its own band of height 1/n, nearly horizontal
    // (heights from 1e-4 down to 1e-13 of a pixel) or needle-like (widths down to 1e-13),
    // turning either way, interleaved in one pixel: pieces with dy or dx near f64's limits
    // next to each other. Under both rules the coverage is the sum of the triangle areas.
    let n = 3000;
    let mut rng = Rng::new(0x511E5);
    let mut contours = Vec::new();
    let mut want = 0.0;
    for i in 0..n {
        let band = 1.0 / n as f64;
        let (y0, y1) = (i as f64 * band, (i + 1) as f64 * band);
        let thin = band * 10f64.powf(-rng.range(0.0, 9.0));
        let (a, b) = (rng.range(0.0, 0.5), rng.range(0.5, 1.0));
        let tri: Contour = if i % 2 == 0 {
            // Nearly horizontal: base [a, b] at y0, apex just below.
            let apex = [rng.range(a, b), y0 + thin];
            vec![[a, y0], [b, y0], apex]
        } else {
            // A needle standing in the band: width `thin`.
            let x = rng.range(0.0, 1.0 - thin);
            vec![[x, y1], [x + thin, y1], [x + 0.5 * thin, y0]]
        };
        want += support::reference::shoelace(&tri).abs();
        let tri = if rng.f64() < 0.5 {
            tri.into_iter().rev().collect()
        } else {
            tri
        };
        contours.push(tri);
    }
    for rule in RULES {
        let got = exact(&contours, rule, 1, 1);
        check_close(
            &got,
            &[want],
            1,
            f64_slack(3 * n),
            &format!("slivers {rule:?}"),
        )
        .unwrap();
    }
}
