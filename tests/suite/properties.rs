//! Property tests (issue 4, item 2) of the exact engine through the whole pipeline
//! (`prefilter::render` on a scene, the item's transform applied in f64): random polygons
//! (self-intersecting ones included) under random affine transforms.
//!
//! - Translation by 2^k px, k = −3…6: for k ≥ 0 (whole pixels) the coverage moves with the
//!   shape, pixel for pixel; for every k the total is kept while the shape stays on canvas.
//! - Scaling by 2 multiplies the area by 4.
//! - Reversing a simple contour leaves its coverage unchanged (nonzero, and even-odd).
//! - The order of the contours does not change the coverage (even-odd, and nonzero).
//! - Every value is finite and in [0, 1], also under wild transforms.
//!
//! Bounds. Coverage is stored as f32, so two renders that agree in f64 can still differ by
//! the f32 rounding of each value: the per-pixel bound is the storage rounding of both values
//! (`storage_slack`) plus 1e-12, and the bound on a total is the sum of the per-pixel
//! storage roundings plus 1e-9 px². Shifting by whole pixels is not bit-exact: the crossings
//! of an edge with pixel boundaries are computed at the shifted magnitude and round
//! differently (about 1e-14 px); the test counts how often the values are bit-identical.

use crate::support;

use glam::{DAffine2, DVec2};
use prefilter::{Color, ElementKind, FillRule, Method, RenderOptions, Scene, Shape, Style};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::cell::Cell;
use support::reference::Contour;
use support::{runner, storage_slack, to_path};

/// Canvas side: room for a figure of radius ~13 px centred at 24 px, shifted by up to 64 px.
const SIDE: u32 = 112;
/// Where the figures are centred before any shift.
const CENTRE: f64 = 24.0;

const RULES: [FillRule; 2] = [FillRule::NonZero, FillRule::EvenOdd];

/// Render `contours` (user space) under `transform` with `rule`: the alpha channel, checked
/// to be finite and in [0, 1].
fn render(
    contours: &[Contour],
    transform: DAffine2,
    rule: FillRule,
) -> Result<Vec<f32>, TestCaseError> {
    let mut scene = Scene::new(SIDE as f64, SIDE as f64);
    scene.push(Shape {
        path: to_path(contours),
        transform,
        style: Style::Fill(rule),
        paint: Color::BLACK.into(),
        kind: ElementKind::Path,
        antialias: true,
    });
    let img = prefilter::render(&scene, &Method::exact(), &RenderOptions::default())
        .map_err(|e| TestCaseError::fail(format!("render: {e}")))?;
    let alpha: Vec<f32> = img.data.iter().map(|p| p[3]).collect();
    if let Some((i, v)) = alpha
        .iter()
        .enumerate()
        .find(|(_, v)| !(0.0..=1.0).contains(*v))
    {
        return Err(TestCaseError::fail(format!(
            "pixel ({}, {}) = {v}",
            i as u32 % SIDE,
            i as u32 / SIDE
        )));
    }
    Ok(alpha)
}

fn total(a: &[f32]) -> f64 {
    a.iter().map(|&v| v as f64).sum()
}

/// Σ of the storage rounding of every value.
fn total_slack(a: &[f32]) -> f64 {
    a.iter().map(|&v| storage_slack(v as f64)).sum()
}

/// A contour of 3–9 vertices in [−5, 5]² (self-intersecting in general); half the time on a
/// 1/8 px grid, which makes shared vertices, collinear and axis-aligned edges common.
fn contour() -> impl Strategy<Value = Contour> {
    (
        any::<bool>(),
        prop::collection::vec((-5.0..5.0f64, -5.0..5.0f64), 3..=9),
    )
        .prop_map(|(snap, pts)| {
            pts.into_iter()
                .map(|(x, y)| {
                    if snap {
                        [(x * 8.0).round() / 8.0, (y * 8.0).round() / 8.0]
                    } else {
                        [x, y]
                    }
                })
                .collect()
        })
}

fn contours() -> impl Strategy<Value = Vec<Contour>> {
    prop::collection::vec(contour(), 1..=3)
}

/// A simple (star-shaped) polygon: sorted angles, radii in [1.5, 6].
fn simple_polygon() -> impl Strategy<Value = Contour> {
    prop::collection::vec((0.0..1.0f64, 1.5..6.0f64), 3..=12).prop_map(|mut v| {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v.dedup_by(|a, b| a.0 == b.0);
        v.into_iter()
            .map(|(t, r)| {
                let a = t * std::f64::consts::TAU;
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    })
}

/// Figure space to the canvas: scale (0.6–1.3 per axis), shear (±0.3), rotation, then a
/// move to within a pixel of (CENTRE, CENTRE). Radius of the image of [−6, 6]² ≤ 14 px.
fn placement() -> impl Strategy<Value = DAffine2> {
    (
        0.6..1.3f64,
        0.6..1.3f64,
        -0.3..0.3f64,
        0.0..std::f64::consts::TAU,
        -1.0..1.0f64,
        -1.0..1.0f64,
    )
        .prop_map(|(sx, sy, sh, rot, dx, dy)| {
            DAffine2::from_translation(DVec2::new(CENTRE + dx, CENTRE + dy))
                * DAffine2::from_angle(rot)
                * DAffine2::from_cols_array(&[1.0, 0.0, sh, 1.0, 0.0, 0.0])
                * DAffine2::from_scale(DVec2::new(sx, sy))
        })
}

fn rule() -> impl Strategy<Value = FillRule> {
    prop::sample::select(RULES.to_vec())
}

/// Pixel-by-pixel agreement within the storage rounding of both values plus 1e-12; counts
/// bit-identical values into `same` (of `compared`).
fn assert_same_pixels(
    a: &[f32],
    b: &[f32],
    index_b: impl Fn(usize) -> Option<usize>,
    what: &str,
    same: &Cell<u64>,
    compared: &Cell<u64>,
) -> Result<(), TestCaseError> {
    for (i, &va) in a.iter().enumerate() {
        let vb = index_b(i).map_or(0.0, |j| b[j]);
        let d = (va as f64 - vb as f64).abs();
        let bound = storage_slack(va as f64) + storage_slack(vb as f64) + 1e-12;
        prop_assert!(
            d <= bound,
            "{what}: pixel ({}, {}) {va} vs {vb} (difference {d:.3e} > {bound:.3e})",
            i as u32 % SIDE,
            i as u32 / SIDE
        );
        if va != 0.0 || vb != 0.0 {
            compared.set(compared.get() + 1);
            if va.to_bits() == vb.to_bits() {
                same.set(same.get() + 1);
            }
        }
    }
    Ok(())
}

#[test]
fn translation_by_powers_of_two() {
    let (same, compared) = (Cell::new(0u64), Cell::new(0u64));
    let strategy = (
        contours(),
        placement(),
        rule(),
        -3i32..=6,
        prop::sample::select(vec![(1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]),
    );
    runner(256)
        .run(&strategy, |(c, place, rule, k, (ux, uy))| {
            let step = (k as f64).exp2();
            let (dx, dy) = (ux * step, uy * step);
            let moved = DAffine2::from_translation(DVec2::new(dx, dy)) * place;
            let base = render(&c, place, rule)?;
            let shifted = render(&c, moved, rule)?;
            let (tb, ts) = (total(&base), total(&shifted));
            let bound = total_slack(&base) + total_slack(&shifted) + 1e-9;
            prop_assert!(
                (tb - ts).abs() <= bound,
                "shift ({dx}, {dy}): total {tb} vs {ts} (difference {:.3e} > {bound:.3e})",
                (tb - ts).abs()
            );
            if k >= 0 {
                // Whole pixels: the coverage moves with the shape.
                let (sx, sy) = (dx as usize, dy as usize);
                let n = SIDE as usize;
                assert_same_pixels(
                    &base,
                    &shifted,
                    |i| {
                        let (x, y) = (i % n + sx, i / n + sy);
                        (x < n && y < n).then_some(y * n + x)
                    },
                    &format!("shift ({dx}, {dy})"),
                    &same,
                    &compared,
                )?;
            }
            Ok(())
        })
        .unwrap();
    eprintln!(
        "whole-pixel shifts: {} of {} covered pixels bit-identical",
        same.get(),
        compared.get()
    );
}

#[test]
fn scaling_by_two_multiplies_the_area_by_four() {
    runner(256)
        .run(&(contours(), placement(), rule()), |(c, place, rule)| {
            let base = render(&c, place, rule)?;
            let double = render(&c, DAffine2::from_scale(DVec2::splat(2.0)) * place, rule)?;
            let (tb, td) = (total(&base), total(&double));
            let bound = 4.0 * total_slack(&base) + total_slack(&double) + 1e-9;
            prop_assert!(
                (4.0 * tb - td).abs() <= bound,
                "4 × {tb} vs {td} (difference {:.3e} > {bound:.3e})",
                (4.0 * tb - td).abs()
            );
            Ok(())
        })
        .unwrap();
}

#[test]
fn reversing_a_simple_contour_keeps_its_coverage() {
    let (same, compared) = (Cell::new(0u64), Cell::new(0u64));
    let strategy = (simple_polygon(), placement(), rule(), 0usize..12);
    runner(256)
        .run(&strategy, |(poly, place, rule, start)| {
            let mut rev: Contour = poly.iter().rev().copied().collect();
            let len = rev.len();
            rev.rotate_left(start % len);
            let a = render(&[poly], place, rule)?;
            let b = render(&[rev], place, rule)?;
            assert_same_pixels(&a, &b, Some, "reversed", &same, &compared)
        })
        .unwrap();
    eprintln!(
        "reversed contours: {} of {} covered pixels bit-identical",
        same.get(),
        compared.get()
    );
}

#[test]
fn contour_order_does_not_change_the_coverage() {
    let (same, compared) = (Cell::new(0u64), Cell::new(0u64));
    let strategy = (
        prop::collection::vec(contour(), 2..=4),
        placement(),
        rule(),
        0usize..4,
    );
    runner(256)
        .run(&strategy, |(c, place, rule, rot)| {
            let mut permuted = c.clone();
            permuted.reverse();
            let len = permuted.len();
            permuted.rotate_left(rot % len);
            let a = render(&c, place, rule)?;
            let b = render(&permuted, place, rule)?;
            assert_same_pixels(&a, &b, Some, "contours permuted", &same, &compared)
        })
        .unwrap();
    eprintln!(
        "permuted contours: {} of {} covered pixels bit-identical",
        same.get(),
        compared.get()
    );
}

/// Wild transforms: scales from 1e-3 to 1e3 per axis, any rotation and shear, translations
/// that put the figure anywhere near (or far off) the canvas. Values stay finite in [0, 1]
/// (checked by `render`) and the total never exceeds the canvas.
#[test]
fn coverage_stays_in_the_unit_interval() {
    let wild = (
        -3.0..3.0f64,
        -3.0..3.0f64,
        -2.0..2.0f64,
        0.0..std::f64::consts::TAU,
        -200.0..300.0f64,
        -200.0..300.0f64,
    )
        .prop_map(|(lx, ly, sh, rot, tx, ty)| {
            DAffine2::from_translation(DVec2::new(tx, ty))
                * DAffine2::from_angle(rot)
                * DAffine2::from_cols_array(&[1.0, 0.0, sh, 1.0, 0.0, 0.0])
                * DAffine2::from_scale(DVec2::new(10f64.powf(lx), 10f64.powf(ly)))
        });
    runner(256)
        .run(&(contours(), wild, rule()), |(c, t, rule)| {
            let a = render(&c, t, rule)?;
            prop_assert!(total(&a) <= (SIDE * SIDE) as f64 * (1.0 + 1e-6));
            Ok(())
        })
        .unwrap();
}
