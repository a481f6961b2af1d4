//! What the report plots for each input: every method at its time and its error against the
//! most accurate truth for its filter, and the methods no other beats on both.

use super::{Row, SCENE_TRUTH};

/// The `exact` engine's verified bound on coverage: f32 storage rounding (the area is exact
/// in f64; `tests/suite/exact_reference.rs`). It is the error `exact` is plotted at when no
/// scene truth was rendered (it is its own coverage truth).
pub const EXACT_BOUND: f64 = 3e-8;

/// The scene truth's verified bound: within 1e-6 of closed forms and of the triangles'
/// colour across shared edges (`tests/suite/exact_scene.rs`). It is the error `exact-scene`
/// is plotted at (it is its own truth).
pub const SCENE_BOUND: f64 = 1e-6;

/// Where an error of exactly 0 is plotted.
pub const ZERO_FLOOR: f64 = 1e-9;

/// How a point's error was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// Measured against the truth for its filter (the scene truth for box methods, when
    /// there is one).
    Measured,
    /// A method that is its own truth, at its verified bound.
    Bound,
    /// The tolerance sweep: `exact` at a coarser flattening tolerance against the default.
    Sweep,
}

/// A plotted point.
#[derive(Clone, Debug)]
pub struct Point {
    /// Median time, ms.
    pub ms: f64,
    /// RMS error on premultiplied linear-light RGBA.
    pub err: f64,
    pub label: String,
    pub kind: Kind,
}

/// The points of one input, in row order. Check rows (`A vs B`) are table-only.
pub fn points(rows: &[Row], fixture: &str) -> Vec<Point> {
    let mut out = Vec::new();
    for r in rows
        .iter()
        .filter(|r| r.fixture == fixture && r.error.is_none())
    {
        if r.method.contains(" vs ") {
            continue;
        }
        let (err, kind, label) = if let Some(sweep) = r.method.strip_prefix("exact@") {
            (r.color.rms, Kind::Sweep, format!("tol {sweep}"))
        } else if r.method == SCENE_TRUTH {
            (SCENE_BOUND, Kind::Bound, format!("{} (bound)", r.method))
        } else if let Some(scene) = &r.scene {
            (scene.rms, Kind::Measured, r.method.clone())
        } else if r.method == "exact" && r.truth == "exact" {
            (EXACT_BOUND, Kind::Bound, "exact (bound)".to_string())
        } else {
            (r.color.rms, Kind::Measured, r.method.clone())
        };
        // A log–log plot has no place for 0 (a method equal to its truth): it goes on a
        // floor below every bound, labelled.
        let (err, label) = if err == 0.0 {
            (ZERO_FLOOR, format!("{label} (0)"))
        } else {
            (err, label)
        };
        if r.median_ms.is_finite() && r.median_ms > 0.0 && err.is_finite() {
            out.push(Point {
                ms: r.median_ms,
                err,
                label,
                kind,
            });
        }
    }
    out
}

/// The indices of the Pareto front among the methods (sweep points left out): those that no
/// other method matches or beats on both time and error, sorted by time.
pub fn pareto_front(points: &[Point]) -> Vec<usize> {
    let beats =
        |q: &Point, p: &Point| q.ms <= p.ms && q.err <= p.err && (q.ms < p.ms || q.err < p.err);
    let methods = || {
        points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.kind != Kind::Sweep)
    };
    let mut front: Vec<usize> = methods()
        .filter(|(_, p)| !methods().any(|(_, q)| beats(q, p)))
        .map(|(i, _)| i)
        .collect();
    front.sort_by(|&a, &b| points[a].ms.total_cmp(&points[b].ms));
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(ms: f64, err: f64, kind: Kind) -> Point {
        Point {
            ms,
            err,
            label: String::new(),
            kind,
        }
    }

    #[test]
    fn front_keeps_what_nothing_beats_on_both() {
        let p = [
            point(10.0, 1e-2, Kind::Measured), // fastest
            point(20.0, 1e-3, Kind::Measured), // front
            point(30.0, 2e-3, Kind::Measured), // beaten by 1
            point(20.0, 1e-3, Kind::Measured), // ties 1: neither beats the other
            point(50.0, 3e-8, Kind::Bound),    // most accurate
            point(5.0, 1e-9, Kind::Sweep),     // sweep points are not methods
        ];
        assert_eq!(pareto_front(&p), vec![0, 1, 3, 4]);
    }
}
