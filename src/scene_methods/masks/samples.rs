//! The samples of a pixel for the A-buffer: their offsets by sample row, and a table that
//! finds in one look-up which samples a crossing passes.

use crate::engine::Pattern;
use crate::{Error, Result};

/// The samples of one pixel, at most 64, grouped by their sample row.
#[derive(Clone, Debug)]
pub(crate) struct SampleSet {
    pub(super) full: u64,
    pub(super) count: u32,
    /// The sample rows' `y` offsets (ascending), and `rows_before[j]`: the samples of the
    /// rows before row `j` (`rows + 1` masks).
    pub(super) ys: Offsets,
    pub(super) rows_before: Vec<u64>,
    /// Every sample's `x` offset, ascending, and `right_of[i]`: the samples from the `i`-th
    /// of them on (`count + 1` masks).
    pub(super) by_x: Offsets,
    pub(super) right_of: Vec<u64>,
    /// Each sample's offsets, by its bit.
    pub(super) sample_x: [f64; 64],
    pub(super) sample_y: [f64; 64],
    /// The samples of row `j` are `row_start[j]..row_start[j + 1]` of `xs` (their `x`
    /// offsets, ascending), `bits` (their masks) and `ys_of`.
    pub(super) row_start: Vec<u32>,
    pub(super) xs: Vec<f64>,
    pub(super) bits: Vec<u64>,
    /// The `y` offset of each of them.
    pub(super) ys_of: Vec<f64>,
    /// Whether every `x` offset is at most `1 − 2⁻³⁰`, which [`pixel_from`] needs.
    pub(super) xs_clear_of_one: bool,
}

/// Sample offsets in `[0, 1)`, ascending, with a table that finds where `base + offset`
/// passes a value in one look-up (or a step or two).
#[derive(Clone, Debug)]
pub(super) struct Offsets {
    pub(super) values: Vec<f64>,
    /// `table[k]` (`k ≤ STEPS`): how many offsets are below `k / STEPS`, with
    /// [`AMBIGUOUS`] set when an offset lies in the cells `k − 1 ..= k + 1` of width
    /// `1 / STEPS`.
    pub(super) table: Vec<u8>,
}

/// The resolution of [`Offsets::table`] (a power of two, so `(v − base) · STEPS` is exact).
pub(super) const STEPS: usize = 1024;
/// The flag of a table cell that needs the comparisons themselves.
pub(super) const AMBIGUOUS: u8 = 0x80;
/// Bases below this (pixel rows and columns) leave `base + offset` within `2⁻³²` of the
/// true sum, far less than a table cell.
pub(super) const BASE_LIMIT: f64 = (1u64 << 20) as f64;

impl Offsets {
    pub(super) fn new(values: Vec<f64>) -> Offsets {
        let mut table: Vec<u8> = (0..=STEPS)
            .map(|k| values.partition_point(|&v| v < k as f64 / STEPS as f64) as u8)
            .collect();
        for &v in &values {
            let k = (v * STEPS as f64) as usize;
            for cell in &mut table[k.saturating_sub(1)..(k + 2).min(STEPS + 1)] {
                *cell |= AMBIGUOUS;
            }
        }
        Offsets { values, table }
    }

    /// The number of offsets `s` with `base + s < v` (the comparison as written, in f64).
    ///
    /// With `d = v − base` in cell `k = ⌊d · STEPS⌋` (`d` exact up to 2⁻⁵³, the product
    /// exact) and no offset in cells `k − 1 ..= k + 1`, every offset is either below
    /// `d − 1/STEPS` or above `d + 1/STEPS`, farther than the rounding of `base + s`
    /// (below 2⁻³² for `base < 2²⁰`) can move it: the comparison holds exactly for the
    /// offsets below `k / STEPS`, the table's count. Otherwise the count is moved from
    /// the table's while the comparison disagrees (it is monotone in `s`, so the result is
    /// exact whatever the start).
    #[inline(always)]
    pub(super) fn first_not_below(&self, base: f64, v: f64) -> usize {
        let t = (v - base) * STEPS as f64;
        if t >= 0.0 && t < STEPS as f64 && base < BASE_LIMIT {
            // In range, so the conversion truncates: ⌊t⌋.
            let e = self.table[t as i32 as usize];
            if e & AMBIGUOUS == 0 {
                return e as usize;
            }
        }
        self.first_not_below_by_steps(base, v)
    }

    /// [`Offsets::first_not_below`] from the table's count, moved step by step.
    #[cold]
    #[inline(never)]
    pub(super) fn first_not_below_by_steps(&self, base: f64, v: f64) -> usize {
        let t = ((v - base) * STEPS as f64).clamp(0.0, STEPS as f64);
        let mut j = (self.table[t as usize] & !AMBIGUOUS) as usize;
        while j > 0 && base + self.values[j - 1] >= v {
            j -= 1;
        }
        while j < self.values.len() && base + self.values[j] < v {
            j += 1;
        }
        j
    }
}

impl SampleSet {
    /// The samples of `pattern` with exactly `count` (4, 8, 16, 32 or 64) in each pixel
    /// ([`Pattern::points_per_pixel`]: the supersample pattern's own points where its
    /// one-pixel tile holds `count`, the same construction with `count` samples for the
    /// patterns built on cells or from a count). Each point of `[0, 1)²` belongs to that
    /// pixel alone (a point on the pixel's left or top side is not shared with the
    /// neighbour, unlike the supersample engine's closed box). Refuses a pattern that
    /// cannot hold `count`, naming the counts it can.
    pub fn for_pattern(pattern: Pattern, count: u32, method: &str) -> Result<SampleSet> {
        if ![4, 8, 16, 32, 64].contains(&count) {
            return Err(Error::Method(format!(
                "{method}: N must be 4, 8, 16, 32 or 64 samples per pixel, not {count}"
            )));
        }
        let Some(points) = pattern.points_per_pixel(count) else {
            let can: Vec<String> = [4u32, 8, 16, 32, 64]
                .into_iter()
                .filter(|&c| pattern.points_per_pixel(c).is_some())
                .map(|c| c.to_string())
                .collect();
            let can = if can.is_empty() {
                "none of 4, 8, 16, 32, 64".to_string()
            } else {
                can.join(", ")
            };
            return Err(Error::Method(format!(
                "{method}: the {pattern} pattern cannot have {count} samples per pixel \
                 (it can have: {can})"
            )));
        };
        Ok(SampleSet::from_points(points))
    }

    /// The samples `points` (offsets in `[0, 1)²` from the pixel's corner, at most 64).
    pub fn from_points(points: Vec<[f64; 2]>) -> SampleSet {
        assert!(!points.is_empty() && points.len() <= 64, "1 to 64 samples");
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&a, &b| {
            let (p, q) = (points[a], points[b]);
            p[1].total_cmp(&q[1]).then(p[0].total_cmp(&q[0]))
        });
        let count = points.len() as u32;
        let (mut ys, mut rows_before, mut row_start) = (Vec::new(), vec![0u64], vec![0u32]);
        let (mut xs, mut bits, mut ys_of) = (Vec::new(), Vec::new(), Vec::new());
        for i in order {
            let [x, y] = points[i];
            if ys.last() != Some(&y) {
                ys.push(y);
                rows_before.push(rows_before[rows_before.len() - 1]);
                row_start.push(row_start[row_start.len() - 1]);
            }
            *rows_before.last_mut().expect("a row") |= 1 << i;
            *row_start.last_mut().expect("a row") += 1;
            xs.push(x);
            ys_of.push(y);
            bits.push(1u64 << i);
        }
        let mut by_x: Vec<usize> = (0..points.len()).collect();
        by_x.sort_by(|&a, &b| points[a][0].total_cmp(&points[b][0]));
        let mut right_of = vec![0u64; points.len() + 1];
        for k in (0..points.len()).rev() {
            right_of[k] = right_of[k + 1] | 1 << by_x[k];
        }
        let (mut sample_x, mut sample_y) = ([0.0; 64], [0.0; 64]);
        for (i, &[x, y]) in points.iter().enumerate() {
            (sample_x[i], sample_y[i]) = (x, y);
        }
        SampleSet {
            full: if count == 64 {
                u64::MAX
            } else {
                (1 << count) - 1
            },
            count,
            ys: Offsets::new(ys),
            rows_before,
            by_x: Offsets::new(by_x.iter().map(|&i| points[i][0]).collect()),
            right_of,
            sample_x,
            sample_y,
            row_start,
            xs_clear_of_one: xs.iter().all(|&x| x <= 1.0 - 2f64.powi(-30)),
            xs,
            bits,
            ys_of,
        }
    }

    /// The samples whose position `c + s` in pixel column `c` is at or right of `x`
    /// (the same float comparison as [`first_at`]'s).
    #[inline]
    pub(super) fn at_or_right_of(&self, c: f64, x: f64) -> u64 {
        self.right_of[self.by_x.first_not_below(c, x)]
    }

    /// The mask of every sample.
    pub fn full(&self) -> u64 {
        self.full
    }

    /// Samples per pixel.
    pub fn count(&self) -> u32 {
        self.count
    }
}
