//! Dashed strokes, planned when the scene is built: how many dashes a stroke will make, and
//! what to draw when its pattern is finer than the flattening tolerance.
//!
//! A pattern of period p along a visible length L makes about L/p dashes per on-entry pair,
//! each a few outline elements at render time: `stroke-dasharray="1e-9"` on a 100 px line
//! asks for 5·10¹⁰ of them. Two cases:
//!
//! - **Finer than the tolerance**: when one period is at most [`DEFAULT_TOLERANCE`] device
//!   pixels at the largest output the canvas limits allow (so for any `--width`/`--zoom`),
//!   the stroke is drawn solid with its colour's alpha multiplied by the fraction of the
//!   stroke the pattern covers ([`PatternFacts::mean_coverage`]). That is the box-filtered
//!   dashed stroke in the limit of a fine pattern; for a straight stroke the coverage of any
//!   pixel differs by at most p·d(1−d) ≤ p/4 (p in pixels, d the covered fraction): a
//!   quarter of the tolerance. (Refusing instead would turn away a well-defined picture.)
//! - **Otherwise** the dashes are made at render time, and their count, bounded from the
//!   stroke's visible length (only what can reach the canvas is dashed, see
//!   [`crate::geometry::stroke_outline`]; gaps the caps close are merged there and not
//!   counted), must fit the memory budget at [`dash_bytes`] each; past it the document is
//!   refused with [`crate::Error::Budget`].

use crate::budget::{bytes_of, Budget, Held};
use crate::geometry::{closing_gap, visible_length, Path, DEFAULT_TOLERANCE};
use crate::pipeline::{canvas_in_user_space, MAX_CANVAS_PIXELS, MAX_CANVAS_SIDE};
use crate::scene::{LineCap, StrokeStyle};
use crate::Result;
use glam::{DAffine2, DVec2};
use std::collections::HashMap;
use std::sync::Arc;

/// Bytes the render holds per dash while it outlines a stroke: the stroker's outline, its
/// copy in device space and the edges it becomes. Measured for a 2 px pen at the default
/// tolerance (peak resident memory over 43,000 dashes): 1.15 KiB with butt caps, 1.8 KiB
/// with square caps, 8.8 KiB with round caps (each cap is flattened into dozens of edges).
/// This is the reader's early estimate, made before the scene holds the stroke.
pub(crate) fn dash_bytes(cap: LineCap) -> u64 {
    match cap {
        LineCap::Butt => 1536,
        LineCap::Square => 2048,
        LineCap::Round => 10240,
    }
}

/// What a dashed stroke is drawn as.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Dashing {
    /// Its dashes, which fit the budget.
    Dashed,
    /// Solid, with the colour's alpha multiplied by this fraction in [0, 1].
    MeanCoverage(f32),
}

/// What a plan needs to know of a dash pattern, found once per shared array (a pattern
/// inherited by ten thousand strokes is read once, not ten thousand times).
pub(crate) struct PatternFacts {
    period: f64,
    /// On-entries per period.
    dashes_per_period: f64,
    /// The shortest dash plus the gap after it.
    shortest_pair: f64,
    /// The gaps in increasing order, and the sums of `gaps[i..]`.
    gaps: Vec<f64>,
    gap_sums_from: Vec<f64>,
}

impl PatternFacts {
    /// The facts of an even, valid pattern.
    fn new(pattern: &[f64]) -> Self {
        let mut gaps: Vec<f64> = pattern.chunks_exact(2).map(|p| p[1]).collect();
        gaps.sort_unstable_by(f64::total_cmp);
        let mut gap_sums_from = vec![0.0; gaps.len() + 1];
        for i in (0..gaps.len()).rev() {
            gap_sums_from[i] = gap_sums_from[i + 1] + gaps[i];
        }
        PatternFacts {
            period: pattern.iter().sum(),
            dashes_per_period: (pattern.len() / 2) as f64,
            shortest_pair: pattern
                .chunks_exact(2)
                .map(|p| p[0] + p[1])
                .fold(f64::INFINITY, f64::min),
            gaps,
            gap_sums_from,
        }
    }

    /// The bytes the facts of a pattern of `entries` take.
    fn bytes(entries: usize) -> u64 {
        bytes_of::<f64>(entries + 1) + 128
    }

    /// Σ max(0, gap − closed) over the gaps of one period.
    fn open_length(&self, closed: f64) -> f64 {
        let i = self.gaps.partition_point(|&g| g <= closed);
        self.gap_sums_from[i] - (self.gaps.len() - i) as f64 * closed
    }

    /// The fraction of a solid stroke of `width` that the pattern covers, in the limit of a
    /// fine pattern. Butt caps: the on-lengths over the period. Square caps extend each dash
    /// by half the width at both ends, closing gaps up to the width. Round caps add the
    /// half-discs' area (π·w/4 of length per dash), exactly while gaps are at least the
    /// width; narrower gaps count as closed once below π·w/4 (the discs then leave only
    /// slivers at the stroke's edges, a fraction below √(gap/width) of the gap).
    pub fn mean_coverage(&self, width: f64, cap: LineCap) -> f64 {
        let closed = match cap {
            LineCap::Butt => 0.0,
            LineCap::Square => width,
            LineCap::Round => std::f64::consts::FRAC_PI_4 * width,
        };
        (1.0 - self.open_length(closed) / self.period).clamp(0.0, 1.0)
    }

    /// At most how many dashes the pattern makes along `runs` stretches of total arc
    /// length `length` (the phase carried across them), when gaps up to `closed` are merged
    /// into the dashes around them (except at the ends of a run): the smaller of two bounds
    /// — whole periods plus two per run, times the gaps left open in a period, plus two per
    /// run; and the length over the shortest dash-and-gap pair plus two per run (dashes
    /// start at least that far apart).
    fn dash_count(&self, length: f64, runs: usize, closed: f64) -> f64 {
        let ends = 2.0 * runs as f64;
        let open = (self.gaps.len() - self.gaps.partition_point(|&g| g <= closed)) as f64;
        let by_period = (length / self.period + ends) * open.min(self.dashes_per_period) + ends;
        let by_pair = if self.shortest_pair > 0.0 {
            length / self.shortest_pair + ends
        } else {
            f64::INFINITY
        };
        by_period.min(by_pair).ceil()
    }
}

/// [`PatternFacts`] by shared array, held on the budget while the reader lives.
pub(crate) struct Patterns<'b> {
    /// Keyed by the array's address; the entry keeps the array alive, so the address stays
    /// its own.
    by_array: HashMap<usize, (Arc<[f64]>, PatternFacts)>,
    held: Held<'b>,
}

impl<'b> Patterns<'b> {
    pub fn new(budget: &'b Budget) -> Result<Self> {
        Ok(Patterns {
            by_array: HashMap::new(),
            held: budget.hold("dash patterns", 0)?,
        })
    }

    /// The facts of an even, valid pattern.
    pub fn facts(&mut self, pattern: &Arc<[f64]>) -> Result<&PatternFacts> {
        let key = pattern.as_ptr() as usize;
        if !self.by_array.contains_key(&key) {
            self.held
                .grow("dash patterns", PatternFacts::bytes(pattern.len()))?;
            self.by_array
                .insert(key, (pattern.clone(), PatternFacts::new(pattern)));
        }
        Ok(&self.by_array[&key].1)
    }
}

/// The plan for the stroke of element `name`: `path` in user space under `transform` (user
/// space to scene pixels) onto a `canvas` of scene pixels, with the facts of its pattern.
pub(crate) fn plan(
    name: &str,
    path: &Path,
    transform: DAffine2,
    stroke: &StrokeStyle,
    facts: &PatternFacts,
    canvas: DVec2,
    budget: &Budget,
) -> Result<Dashing> {
    let period = facts.period;
    // Device pixels per user unit, at most.
    let scale = largest_scale(transform) * largest_zoom(canvas);
    if period * scale <= DEFAULT_TOLERANCE {
        let fraction = facts.mean_coverage(stroke.width, stroke.cap);
        return Ok(Dashing::MeanCoverage(fraction as f32));
    }
    let Some((lo, hi)) = canvas_in_user_space(transform, canvas) else {
        // A singular transform draws nothing.
        return Ok(Dashing::Dashed);
    };
    // As far as a miter or a square cap reaches (as the stroker's own visible rectangle).
    let reach = 0.5 * stroke.width * stroke.miter_limit.max(std::f64::consts::SQRT_2);
    let grow = DVec2::splat(reach + period);
    let (length, runs) = visible_length(path, (lo - grow, hi + grow), 0.1 * period);
    // The gaps the stroker will merge: as it does at the default tolerance (half of it, in
    // user units, as the render asks for strokes) at the largest output. A finer
    // `--tolerance` merges fewer gaps of round caps than counted here.
    let closed = closing_gap(stroke, 0.5 * DEFAULT_TOLERANCE / scale);
    let dashes = facts.dash_count(length, runs, closed);
    let _check = budget.hold(
        &format!("the {dashes:.0} dashes of a <{name}> stroke"),
        (dashes * dash_bytes(stroke.cap) as f64).min(u64::MAX as f64) as u64,
    )?;
    Ok(Dashing::Dashed)
}

/// The largest factor by which the 2×2 part of `t` stretches a length (its largest singular
/// value).
pub(crate) fn largest_scale(t: DAffine2) -> f64 {
    let (a, b) = (t.matrix2.x_axis, t.matrix2.y_axis);
    let s = 0.5 * (a.length_squared() + b.length_squared());
    let d = 0.5 * (a.length_squared() - b.length_squared());
    (s + d.hypot(a.dot(b))).sqrt()
}

/// The largest device pixels per scene pixel the canvas limits allow for a `canvas` of
/// scene pixels (what `--width` or `--zoom` can ask for at most).
fn largest_zoom(canvas: DVec2) -> f64 {
    let side = MAX_CANVAS_SIDE as f64;
    let zoom = (side / canvas.x)
        .min(side / canvas.y)
        .min((MAX_CANVAS_PIXELS as f64 / (canvas.x * canvas.y)).sqrt());
    if zoom.is_finite() {
        zoom
    } else {
        side
    }
}
