//! Helpers for the exactness tests: the independent references (in [`reference`]), turning
//! polygons into paths, running the exact engine, and the rounding slack of its output.
#![allow(dead_code)]

pub mod catalogue;
pub mod reference;
pub mod run;

use prefilter::pipeline::coverage_map;
use prefilter::{ExactEngine, FillRule, Path};
use proptest::prop_assert;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use reference::{Contour, Pt};
use std::cell::{Cell, RefCell};
use std::sync::OnceLock;

/// A path of closed polygons.
pub fn to_path(contours: &[Contour]) -> Path {
    let mut p = Path::new();
    for c in contours {
        if let Some((first, rest)) = c.split_first() {
            p.move_to(first[0], first[1]);
            for q in rest {
                p.line_to(q[0], q[1]);
            }
            p.close();
        }
    }
    p
}

/// The exact engine's coverage of `path` on a `w × h` canvas.
pub fn exact_path(path: &Path, rule: FillRule, w: usize, h: usize, tolerance: f64) -> Vec<f64> {
    let mut engine = ExactEngine::new();
    coverage_map(&mut engine, path, rule, w as u32, h as u32, tolerance)
}

/// The exact engine's coverage of polygons on a `w × h` canvas.
pub fn exact(contours: &[Contour], rule: FillRule, w: usize, h: usize) -> Vec<f64> {
    exact_path(&to_path(contours), rule, w, h, 1e-3)
}

/// Whether the engine hands coverage out rounded to f32 (`Cell::value` is an `f32`). Found
/// by rendering a 0.1 px wide column: an f32-stored result is exactly `0.1f32`.
pub fn storage_is_f32() -> bool {
    static F32: OnceLock<bool> = OnceLock::new();
    *F32.get_or_init(|| {
        let v = exact_path(
            &Path::rect(0.0, 0.0, 0.1, 1.0),
            FillRule::NonZero,
            1,
            1,
            1e-3,
        )[0];
        assert!((v - 0.1).abs() < 1e-7, "0.1 px column has coverage {v}");
        v == 0.1f32 as f64
    })
}

/// The rounding that storing a coverage value `v` in [0, 1] may add: half a unit in the last
/// place of the storage type at `v` (the step above `v`, which is the larger one).
pub fn storage_slack(v: f64) -> f64 {
    let v = v.abs();
    if storage_is_f32() {
        let f = v as f32;
        0.5 * (f32::from_bits(f.to_bits() + 1) - f) as f64
    } else {
        0.5 * (f64::from_bits(v.to_bits() + 1) - v)
    }
}

/// A property-test runner with `cases` cases (or `PROPTEST_CASES` when set, for deeper
/// runs) that writes no regression files.
pub fn runner(cases: u32) -> TestRunner {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    TestRunner::new(Config {
        cases,
        max_global_rejects: 4 * cases.max(256),
        failure_persistence: None,
        ..Config::default()
    })
}

/// Tracks the largest value seen, with a note on where (shared by reference with the
/// `Fn` closures of the property-test runner).
#[derive(Debug, Default)]
pub struct Max {
    value: Cell<f64>,
    at: RefCell<String>,
}

impl Max {
    pub fn see(&self, v: f64, at: impl FnOnce() -> String) {
        if v > self.value.get() {
            self.value.set(v);
            *self.at.borrow_mut() = at();
        }
    }

    pub fn get(&self) -> f64 {
        self.value.get()
    }

    pub fn at(&self) -> String {
        self.at.borrow().clone()
    }
}

/// The point `p` moved by `(dx, dy)`.
pub fn shift(p: Pt, dx: f64, dy: f64) -> Pt {
    [p[0] + dx, p[1] + dy]
}

/// Index of the largest `|a − b|`, and that difference.
pub fn max_diff(a: &[f64], b: &[f64]) -> (usize, f64) {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .enumerate()
        .fold((0, 0.0), |m, (i, d)| if d > m.1 { (i, d) } else { m })
}

/// Fails unless `got[i]` is within `storage_slack(want[i]) + extra` of `want[i]` everywhere;
/// returns the largest difference beyond the storage rounding.
pub fn check_close(
    got: &[f64],
    want: &[f64],
    w: usize,
    extra: f64,
    what: &str,
) -> Result<f64, TestCaseError> {
    let mut worst: f64 = 0.0;
    for (i, (&g, &t)) in got.iter().zip(want).enumerate() {
        let d = (g - t).abs();
        prop_assert!(
            d <= storage_slack(t) + extra,
            "{what}: pixel ({}, {}) is {g:.17}, expected {t:.17} (difference {d:.3e})",
            i % w,
            i / w
        );
        worst = worst.max(d - storage_slack(t)).max(0.0);
    }
    Ok(worst)
}
