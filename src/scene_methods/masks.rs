//! Coverage masks: which samples of each pixel one item covers, as full-pixel spans and
//! partial-pixel fragments (a pixel and the bitmask of its covered samples).
//!
//! A sample at `(p + sx, y + sy)` is inside when the winding number there satisfies the fill
//! rule. The winding is the signed count of segment crossings of the sample's row at or left
//! of the sample (segments half-open in y, `top ≤ y < bottom`, as [`ActiveSegments`] meets
//! them), so a sample exactly on an edge belongs to the side on its right, and one exactly on
//! a vertex's height to the segment below it. This is the rule of the point and supersample
//! engines. Two shapes that share an edge (the same end points) compute the same crossing,
//! bit for bit ([`crate::geometry::x_at`]), so each sample on it goes to exactly one of them.
//!
//! Cost follows the edges: per pixel row and sample row, the inside intervals of the row
//! (one sweep of the active segments) become an interior run (one pair of events) and at most
//! two partial pixels at each end; the events of the pixel row are sorted and summed left to
//! right, so a run of pixels with the same mask is one span or one fragment per pixel.

use crate::engine::Pattern;
use crate::geometry::{ActiveSegments, FillRule, Line};
use crate::{Error, Result};
use std::ops::Range;

/// The samples of one pixel, at most 64, grouped by their sample row.
#[derive(Clone, Debug)]
pub(crate) struct SampleSet {
    rows: Vec<SampleRow>,
    full: u64,
    count: u32,
}

/// The samples sharing one `y` offset, sorted by `x`.
#[derive(Clone, Debug)]
struct SampleRow {
    y: f64,
    xs: Vec<f64>,
    bits: Vec<u64>,
    full: u64,
}

impl SampleRow {
    fn min(&self) -> f64 {
        self.xs[0]
    }
    fn max(&self) -> f64 {
        self.xs[self.xs.len() - 1]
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
        let mut rows: Vec<SampleRow> = Vec::new();
        for i in order {
            let [x, y] = points[i];
            let bit = 1u64 << i;
            match rows.last_mut() {
                Some(r) if r.y == y => {
                    r.xs.push(x);
                    r.bits.push(bit);
                    r.full |= bit;
                }
                _ => rows.push(SampleRow {
                    y,
                    xs: vec![x],
                    bits: vec![bit],
                    full: bit,
                }),
            }
        }
        let count = points.len() as u32;
        SampleSet {
            rows,
            full: if count == 64 {
                u64::MAX
            } else {
                (1 << count) - 1
            },
            count,
        }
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

/// One item's coverage in a band: full pixels as spans, partial ones with their masks.
#[derive(Clone, Debug, Default)]
pub(crate) struct Masks {
    /// `(y, x0, x1)`: pixels `x0..x1` of row `y` have every sample inside.
    pub spans: Vec<(u32, u32, u32)>,
    /// `(y, x, mask)`: pixel `(x, y)` has the samples of `mask` inside (neither none nor all).
    pub fragments: Vec<(u32, u32, u64)>,
}

/// The smallest integer `p` with `p + s ≥ x`, exactly (`p + s` is exact for sample offsets).
fn first_at(x: f64, s: f64, limit: i64) -> i64 {
    if x.is_nan() || x >= limit as f64 + 2.0 {
        return limit + 1;
    }
    // ⌈x − s⌉ without a libm call (x − s ≥ −s > −1 for clipped crossings), then corrected
    // so that the comparison with the exact sample position decides.
    let d = (x - s).max(-2.0);
    let t = d as i64 as f64;
    let mut p = if t < d { t + 1.0 } else { t };
    while (p - 1.0) + s >= x {
        p -= 1.0;
    }
    while p + s < x {
        p += 1.0;
    }
    p as i64
}

/// Scratch for computing masks.
#[derive(Clone, Debug, Default)]
pub(crate) struct MaskSweep {
    sweep: ActiveSegments,
    crossings: Vec<(f64, i32)>,
    intervals: Vec<(f64, f64)>,
    /// Per pixel of the row (and one past the end): the masks starting there minus those
    /// ending there. Zero outside `touched` between rows.
    diff: Vec<u64>,
}

impl MaskSweep {
    /// The masks of the region `lines` (clipped to a `width`-wide canvas) under `rule`, in
    /// pixel rows `rows`, into `out` (replaced).
    pub fn masks(
        &mut self,
        lines: &[Line],
        rule: FillRule,
        width: u32,
        rows: Range<u32>,
        set: &SampleSet,
        out: &mut Masks,
    ) {
        out.spans.clear();
        out.fragments.clear();
        let mut it = lines.iter().flat_map(|l| [l.p0.y, l.p1.y]);
        let Some(first) = it.next() else { return };
        let (lo, hi) = it.fold((first, first), |(a, b), y| (a.min(y), b.max(y)));
        let y0 = (lo.floor().max(0.0) as u32).max(rows.start);
        let y1 = (hi.ceil().max(0.0) as u32).min(rows.end);
        if y0 >= y1 {
            return;
        }
        let (top, bottom) = (y0 as f64, y1 as f64);
        self.sweep.start(
            lines
                .iter()
                .filter(|l| l.p0.y.max(l.p1.y) > top && l.p0.y.min(l.p1.y) < bottom)
                .map(|l| (l.p0, l.p1)),
        );
        if self.sweep.is_empty() {
            return;
        }
        let w = width as i64;
        if self.diff.len() < width as usize + 1 {
            self.diff.resize(width as usize + 1, 0);
        }
        for y in y0..y1 {
            let mut touched = (u32::MAX, 0u32);
            for row in &set.rows {
                self.sweep.crossings(y as f64 + row.y, &mut self.crossings);
                // The inside intervals [a, b) of this sample row, merged.
                self.intervals.clear();
                let mut winding = 0;
                let mut start = None;
                for &(x, dir) in &self.crossings {
                    winding += dir;
                    match (rule.inside(winding), start) {
                        (true, None) => start = Some(x),
                        (false, Some(a)) => {
                            self.intervals.push((a, x));
                            start = None;
                        }
                        _ => {}
                    }
                }
                if let Some(a) = start {
                    // Parts right of the canvas were clipped away: inside to its edge.
                    self.intervals.push((a, f64::INFINITY));
                }
                for &(a, b) in &self.intervals {
                    push_interval(a, b, row, w, &mut self.diff, &mut touched);
                }
            }
            if touched.0 >= touched.1 {
                continue;
            }
            // Masks of disjoint sample sets add without carries: the running sum is their
            // union. Runs of one mask become one span, or one fragment per pixel.
            let (t0, t1) = (touched.0 as usize, touched.1 as usize);
            let mut mask = 0u64;
            let mut run = (t0 as u32, 0u64);
            for x in t0..=t1 {
                let m = mask.wrapping_add(self.diff[x]);
                self.diff[x] = 0;
                if x == t0 || m != mask {
                    emit(y, run.0, x as u32, run.1, set.full, out);
                    run = (x as u32, m);
                }
                mask = m;
            }
            debug_assert_eq!(mask, 0);
        }
    }
}

/// The run of pixels `x0..x1` of row `y` with `mask`, as a span or fragments.
fn emit(y: u32, x0: u32, x1: u32, mask: u64, full: u64, out: &mut Masks) {
    if x0 >= x1 || mask == 0 {
        return;
    }
    if mask == full {
        out.spans.push((y, x0, x1));
    } else {
        out.fragments.extend((x0..x1).map(|x| (y, x, mask)));
    }
}

/// The events of the inside interval `[a, b)` of one sample row: a run of pixels whose every
/// sample of the row is inside, and the partial pixels at its ends.
fn push_interval(
    a: f64,
    b: f64,
    row: &SampleRow,
    w: i64,
    diff: &mut [u64],
    touched: &mut (u32, u32),
) {
    let any_lo = first_at(a, row.max(), w).max(0);
    let any_hi = first_at(b, row.min(), w).min(w);
    if any_lo >= any_hi {
        return;
    }
    touched.0 = touched.0.min(any_lo as u32);
    touched.1 = touched.1.max(any_hi as u32);
    let add = |p: i64, bits: u64, diff: &mut [u64]| {
        diff[p as usize] = diff[p as usize].wrapping_add(bits);
    };
    let full_lo = first_at(a, row.min(), w).max(any_lo);
    let full_hi = first_at(b, row.max(), w).min(any_hi);
    let partial = |p: i64, diff: &mut [u64]| {
        let pf = p as f64;
        let bits: u64 = row
            .xs
            .iter()
            .zip(&row.bits)
            .filter(|(&sx, _)| a <= pf + sx && pf + sx < b)
            .map(|(_, &bit)| bit)
            .sum();
        if bits != 0 {
            diff[p as usize] = diff[p as usize].wrapping_add(bits);
            diff[p as usize + 1] = diff[p as usize + 1].wrapping_sub(bits);
        }
    };
    if full_lo < full_hi {
        for p in any_lo..full_lo {
            partial(p, diff);
        }
        add(full_lo, row.full, diff);
        add(full_hi, row.full.wrapping_neg(), diff);
        for p in full_hi..any_hi {
            partial(p, diff);
        }
    } else {
        for p in any_lo..any_hi {
            partial(p, diff);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Line> {
        let p = [
            DVec2::new(x0, y0),
            DVec2::new(x1, y0),
            DVec2::new(x1, y1),
            DVec2::new(x0, y1),
        ];
        (0..4).map(|i| Line::new(p[i], p[(i + 1) % 4])).collect()
    }

    #[test]
    fn first_at_is_exact() {
        assert_eq!(first_at(3.5, 0.5, 100), 3);
        assert_eq!(first_at(3.5000001, 0.5, 100), 4);
        assert_eq!(first_at(0.0, 0.25, 100), 0);
        assert_eq!(first_at(f64::INFINITY, 0.25, 100), 101);
    }

    #[test]
    fn a_square_is_spans_inside_and_fragments_on_its_edges() {
        let set = SampleSet::for_pattern(Pattern::Grid, 16, "t").unwrap();
        let mut sweep = MaskSweep::default();
        let mut out = Masks::default();
        sweep.masks(
            &square(1.5, 1.0, 6.0, 4.0),
            FillRule::NonZero,
            10,
            0..10,
            &set,
            &mut out,
        );
        // Rows 1..4, pixel 1 half covered (the two right columns of the 4×4 grid), 2..6 full.
        assert_eq!(out.spans, vec![(1, 2, 6), (2, 2, 6), (3, 2, 6)]);
        assert_eq!(out.fragments.len(), 3);
        for &(_, x, m) in &out.fragments {
            assert_eq!(x, 1);
            assert_eq!(m.count_ones(), 8);
        }
    }

    #[test]
    fn patterns_that_cannot_have_n_are_refused() {
        let e = SampleSet::for_pattern(Pattern::Rgss, 8, "abuffer:8:rgss").unwrap_err();
        assert!(e.to_string().contains("4, 16, 64"), "{e}");
        assert!(SampleSet::for_pattern(Pattern::Rooks, 8, "x").is_ok());
        let e = SampleSet::for_pattern(Pattern::Fliptri, 16, "x").unwrap_err();
        assert!(e.to_string().contains("none of"), "{e}");
        assert!(SampleSet::for_pattern(Pattern::Checker, 32, "x").is_ok());
        assert!(SampleSet::for_pattern(Pattern::Quincunx, 8, "x").is_ok());
        assert!(SampleSet::for_pattern(Pattern::Flipquad, 32, "x").is_ok());
        assert!(SampleSet::for_pattern(Pattern::Grid, 12, "x").is_err());
    }
}
