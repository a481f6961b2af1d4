//! Coverage masks: which samples of each pixel one item covers, as full-pixel spans and
//! partial-pixel fragments (a pixel and the bitmask of its covered samples).
//!
//! A sample at `(p + sx, y + sy)` is inside when the winding number there satisfies the fill
//! rule. The winding is the signed count of segment crossings of the sample's row at or left
//! of the sample (segments half-open in y, `top ≤ y < bottom`, as [`Segment::spans`] meets
//! them), so a sample exactly on an edge belongs to the side on its right, and one exactly on
//! a vertex's height to the segment below it. This is the rule of the point and supersample
//! engines. Two shapes that share an edge (the same end points) compute the same crossing,
//! bit for bit ([`crate::geometry::x_at`]), so each sample on it goes to exactly one of them.
//!
//! Cost follows the edges: every segment gives one crossing per sample row it meets; the
//! crossings of a pixel row are sorted by pixel and summed left to right into one winding
//! per sample, so a run of pixels with the same mask is one span or one fragment per pixel
//! and costs nothing per pixel ([`MaskSweep::masks`]). A segment inside one pixel column of
//! a pixel row (most are, flattened curves being short) costs a few table look-ups and
//! one `x` per sample it passes within the pixel, not one per sample row; consecutive
//! ones in a pixel add one pair of crossings to their row ([`Gather`]); and the windings
//! are summed 64 samples at a time, bit-sliced ([`Windings`]). Each shortcut gives the
//! crossing every sample would get from its own comparison, bit for bit.

use crate::geometry::{FillRule, Line, Segment};
use std::ops::Range;

mod samples;
mod windings;
pub(crate) use samples::SampleSet;
use windings::Windings;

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

/// One segment's crossings of the sample rows of one pixel row, grouped by pixel: the
/// samples `bits` of pixel `pixel` and of every pixel right of it have their winding
/// changed by `dir`.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    bits: u64,
    pixel: u32,
    dir: i32,
}

/// Crossings of consecutive segments gathered into one or two: those of one direction in
/// one pixel row (`row`, of the call) that change the winding from pixel `pixel` (samples
/// `at[0]`) or `pixel + 1` (`at[1]`). Crossings `(p, A, d)` and `(p, B, d)` with
/// `A ∩ B = ∅` change every sample's winding as `(p, A ∪ B, d)` does, so a chain of short
/// segments through a pixel adds one or two crossings to its row, not one per sample.
#[derive(Clone, Copy, Debug)]
struct Gather {
    row: usize,
    dir: i32,
    pixel: u32,
    at: [u64; 2],
}

impl Gather {
    /// Nothing gathered.
    const NONE: Gather = Gather {
        row: usize::MAX,
        dir: 0,
        pixel: 0,
        at: [0; 2],
    };

    /// Add the crossings of samples `at[k]` in row `row`, changing their winding by `dir`
    /// from pixel `p + k` on (`p + 1 < width` when `at[1]` is not empty); the crossings
    /// gathered so far go to `crossings` first when these cannot join them.
    #[inline]
    fn add_pair(
        &mut self,
        crossings: &mut [Vec<Crossing>],
        (row, dir, p): (usize, i32, u32),
        at: [u64; 2],
    ) {
        if row == self.row
            && dir == self.dir
            && p == self.pixel
            && (self.at[0] & at[0]) | (self.at[1] & at[1]) == 0
        {
            self.at = [self.at[0] | at[0], self.at[1] | at[1]];
            return;
        }
        self.flush(crossings);
        *self = Gather {
            row,
            dir,
            pixel: p,
            at,
        };
    }

    /// Add the gathered crossings to their row.
    #[inline]
    fn flush(&self, crossings: &mut [Vec<Crossing>]) {
        for (k, &bits) in self.at.iter().enumerate() {
            if bits != 0 {
                crossings[self.row].push(Crossing {
                    bits,
                    pixel: self.pixel + k as u32,
                    dir: self.dir,
                });
            }
        }
    }
}

/// The first pixel `p` (of `0..width`) whose sample at offset `sx` is at or right of `x`,
/// `p + sx ≥ x` (in f64, as [`first_at`] decides it), if there is one.
///
/// With `fast` (offsets at most `1 − 2⁻³⁰`, canvas below 2²⁰ pixels) and `0 ≤ x < width`,
/// `c = ⌊x⌋` decides it in one comparison: `c + 1 + sx ≥ c + 1 > x` always, and
/// `c − 1 + sx ≤ c − 2⁻³⁰` rounds to below `c ≤ x` (its ulp is at most 2⁻³²), so the
/// answer is `c` when `c + sx ≥ x` and `c + 1` otherwise.
#[inline]
fn pixel_from(x: f64, sx: f64, width: u32, fast: bool) -> Option<u32> {
    let p = if fast && x >= 0.0 && x < width as f64 {
        let c = x as u32;
        c + ((c as f64 + sx) < x) as u32
    } else {
        first_at(x, sx, width as i64).clamp(0, width as i64) as u32
    };
    (p < width).then_some(p)
}

/// The crossings `window[k]` of pixels `base + k` (changing winding by `dir`) added to `row`.
#[inline]
fn push_window(row: &mut Vec<Crossing>, base: u32, window: &[u64; 4], dir: i32) {
    for (k, &bits) in window.iter().enumerate() {
        if bits != 0 {
            row.push(Crossing {
                bits,
                pixel: base + k as u32,
                dir,
            });
        }
    }
}

/// Scratch for computing masks.
#[derive(Clone, Debug, Default)]
pub(crate) struct MaskSweep {
    /// Per pixel row of the call: its crossings.
    crossings: Vec<Vec<Crossing>>,
}

/// `⌈v⌉` for `v ≥ 0` (and 0 for NaN), without a libm call.
fn ceil_u32(v: f64) -> u32 {
    let t = v as u32;
    t + ((t as f64) < v) as u32
}

impl MaskSweep {
    /// The masks of the region `lines` (clipped to a `width`-wide canvas, in any order)
    /// under `rule`, in pixel rows `rows`, into `out` (replaced).
    ///
    /// Each segment is walked through the sample rows it meets (`top ≤ y < bottom`): where
    /// it crosses sample row `y` at `x`, the sample at offset `s` of pixel `p` is at or
    /// right of the crossing exactly when `p ≥ ⌈x − s⌉` ([`pixel_from`]), so the crossing
    /// changes the winding of that sample in pixel `⌈x − s⌉` and every pixel right of it.
    /// Per pixel row the crossings are sorted by pixel and summed left to right into one
    /// winding per sample; between two crossing pixels the mask is constant, so it becomes
    /// one span (every sample inside) or one fragment per pixel. Cost: one `x` per segment
    /// and sample row it meets, a sort of each pixel row's crossings (consecutive ones of
    /// one pixel gathered into one, [`Gather`]), and the runs — never the pixels of a run.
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
        let height = rows.len();
        if self.crossings.len() < height {
            self.crossings.resize_with(height, Vec::new);
        }
        let crossings = &mut self.crossings[..height];
        for row in crossings.iter_mut() {
            row.clear();
        }
        let (top_row, bottom_row) = (rows.start as f64, rows.end as f64);
        let fast = set.xs_clear_of_one && width < 1 << 20;
        let mut gather = Gather::NONE;
        let mut met_rows = MetRows::NONE;
        for l in lines {
            // Segments that end above the rows or start below them meet none.
            let (y0, y1) = (l.p0.y, l.p1.y);
            if (y0 <= top_row && y1 <= top_row) || (y0 >= bottom_row && y1 >= bottom_row) {
                continue;
            }
            let Some(seg) = Segment::new(l.p0, l.p1) else {
                continue;
            };
            // The pixel rows whose sample heights can meet `top ≤ y < bottom` (`as`
            // truncates, which is ⌊·⌋ here; a NaN end takes every row, as `f64::max`
            // and `f64::min` would).
            let r0 = if seg.top.y > top_row {
                seg.top.y
            } else {
                top_row
            } as u32;
            let r1 = ceil_u32(if seg.bottom.y < bottom_row {
                seg.bottom.y
            } else {
                bottom_row
            });
            if r1 == r0 + 1 {
                // The common case, a segment within one pixel row, without a loop.
                let ri = (r0 - rows.start) as usize;
                segment_row(
                    &seg,
                    (r0, ri),
                    set,
                    (width, fast),
                    crossings,
                    &mut gather,
                    &mut met_rows,
                );
            } else {
                for r in r0..r1 {
                    let ri = (r - rows.start) as usize;
                    segment_row(
                        &seg,
                        (r, ri),
                        set,
                        (width, fast),
                        crossings,
                        &mut gather,
                        &mut met_rows,
                    );
                }
            }
        }
        if gather.row != usize::MAX {
            gather.flush(crossings);
        }
        let mut winding = Windings::default();
        for (ry, crossings) in crossings.iter_mut().enumerate() {
            if crossings.is_empty() {
                continue;
            }
            let y = rows.start + ry as u32;
            crossings.sort_unstable_by_key(|c| c.pixel);
            winding.clear();
            // The run being built: its first pixel and its mask.
            let (mut run_x, mut mask) = (0u32, 0u64);
            let mut i = 0;
            while i < crossings.len() {
                let x = crossings[i].pixel;
                let mut m = mask;
                while i < crossings.len() && crossings[i].pixel == x {
                    let c = crossings[i];
                    i += 1;
                    if rule == FillRule::EvenOdd {
                        // Each crossing flips the parity of its samples.
                        m ^= c.bits;
                    } else {
                        winding.add(c.bits, c.dir);
                    }
                }
                if rule != FillRule::EvenOdd {
                    m = winding.nonzero();
                }
                if m != mask {
                    emit(y, run_x, x, mask, set.full, out);
                    (run_x, mask) = (x, m);
                }
            }
            // Parts right of the canvas were clipped away: inside up to its edge.
            emit(y, run_x, width, mask, set.full, out);
        }
    }
}

/// The sample rows `first..end` that the previous segment met in pixel row `r`, between
/// its ends' heights `top` and `bottom`.
#[derive(Clone, Copy, Debug)]
struct MetRows {
    r: u32,
    top: f64,
    bottom: f64,
    first: usize,
    end: usize,
}

impl MetRows {
    /// No previous segment.
    const NONE: MetRows = MetRows {
        r: u32::MAX,
        top: f64::NAN,
        bottom: f64::NAN,
        first: 0,
        end: 0,
    };
}

/// The crossings of `seg` with the sample rows of pixel row `r` (row `ri` of the call),
/// into `gather` or the row's `crossings` (see [`MaskSweep::masks`]), on a canvas `width`
/// wide (`fast`: [`pixel_from`]'s condition).
#[inline(always)]
fn segment_row(
    seg: &Segment,
    (r, ri): (u32, usize),
    set: &SampleSet,
    (width, fast): (u32, bool),
    crossings: &mut [Vec<Crossing>],
    gather: &mut Gather,
    met_rows: &mut MetRows,
) {
    let ys = &set.ys.values[..];
    let (y_first, y_last) = (ys[0], ys[ys.len() - 1]);
    // The sample rows met, `top ≤ r + y < bottom`: the offsets with
    // `r + y < top` are skipped and those with `r + y < bottom` end the range.
    // A segment through the whole pixel row meets them all, with no search
    // (the comparisons are monotone in the offset).
    // Consecutive segments of a chain share an end, whose look-up in the same pixel row
    // has the same answer: the previous segment's is taken.
    let rf = r as f64;
    let first = if seg.top.y <= rf + y_first {
        0
    } else if met_rows.r == r && met_rows.bottom == seg.top.y {
        met_rows.end
    } else {
        set.ys.first_not_below(rf, seg.top.y)
    };
    let end = if rf + y_last < seg.bottom.y {
        ys.len()
    } else if met_rows.r == r && met_rows.top == seg.bottom.y {
        met_rows.first
    } else {
        set.ys.first_not_below(rf, seg.bottom.y)
    };
    *met_rows = MetRows {
        r,
        top: seg.top.y,
        bottom: seg.bottom.y,
        first,
        end,
    };
    if first >= end {
        return;
    }
    // The crossings lie between the end points' x (`x_at` clamps to them);
    // and, `x_at` being monotone in y, between those of the first and the last
    // row met, closer when the segment goes on beyond the pixel row.
    let (lo, hi) = if seg.top.y >= rf && seg.bottom.y <= rf + 1.0 {
        (seg.top.x.min(seg.bottom.x), seg.top.x.max(seg.bottom.x))
    } else {
        let xa = seg.x_at(rf + ys[first]);
        let xb = seg.x_at(rf + ys[end - 1]);
        (xa.min(xb), xa.max(xb))
    };
    let c = lo as u32;
    if lo >= 0.0 && hi < (c + 1) as f64 && c < width {
        // All in pixel column c: a sample with c + s ≥ hi is at or right of its
        // crossing in pixel c, one with c + s < lo only from pixel c + 1 on (s < 1);
        // only the samples between need their row's crossing.
        let met = set.rows_before[end] & !set.rows_before[first];
        let cf = c as f64;
        // A few samples are tested one by one, more after the bracket's look-ups.
        let (mut at_c, mut between) = if met.count_ones() <= 3 {
            (0, met)
        } else {
            let at_c = met & set.at_or_right_of(cf, hi);
            (at_c, met & set.at_or_right_of(cf, lo) & !at_c)
        };
        while between != 0 {
            let i = between.trailing_zeros() as usize;
            between &= between - 1;
            if cf + set.sample_x[i] >= seg.x_at(rf + set.sample_y[i]) {
                at_c |= 1 << i;
            }
        }
        let right = if c + 1 < width { met & !at_c } else { 0 };
        gather.add_pair(crossings, (ri, seg.dir, c), [at_c, right]);
        return;
    }
    // Across pixel columns: each sample's own crossing, gathered in a window
    // of four pixels.
    let row = &mut crossings[ri];
    let (mut base, mut window) = (u32::MAX, [0u64; 4]);
    let samples = set.row_start[first] as usize..set.row_start[end] as usize;
    let (sy, sx, bits) = (
        &set.ys_of[samples.clone()],
        &set.xs[samples.clone()],
        &set.bits[samples],
    );
    for ((&sy, &sx), &bit) in sy.iter().zip(sx).zip(bits) {
        let Some(p) = pixel_from(seg.x_at(rf + sy), sx, width, fast) else {
            continue;
        };
        let k = p.wrapping_sub(base) as usize;
        if k < window.len() && base != u32::MAX {
            window[k] |= bit;
        } else {
            push_window(row, base, &window, seg.dir);
            (base, window) = (p, [bit, 0, 0, 0]);
        }
    }
    push_window(row, base, &window, seg.dir);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Pattern;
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

    /// Each sample's offsets, by its bit.
    fn points_of(set: &SampleSet) -> Vec<[f64; 2]> {
        let mut points = vec![[0.0; 2]; set.count as usize];
        for (j, &y) in set.ys.values.iter().enumerate() {
            for k in set.row_start[j] as usize..set.row_start[j + 1] as usize {
                points[set.bits[k].trailing_zeros() as usize] = [set.xs[k], y];
            }
        }
        points
    }

    /// The sweep's spans and fragments of `lines` in rows `2..h` of a `w × h` canvas
    /// against the winding of every sample counted directly (every segment, every
    /// sample: the crossings at or left of it), under both fill rules.
    fn check_every_sample(lines: &[Line], set: &SampleSet, (w, h): (u32, u32), what: &str) {
        let points = points_of(set);
        for rule in [FillRule::NonZero, FillRule::EvenOdd] {
            let (mut sweep, mut out) = (MaskSweep::default(), Masks::default());
            sweep.masks(lines, rule, w, 2..h, set, &mut out);
            let mut got = vec![0u64; (w * h) as usize];
            for &(y, x0, x1) in &out.spans {
                for x in x0..x1 {
                    got[(y * w + x) as usize] = set.full;
                }
            }
            for &(y, x, m) in &out.fragments {
                got[(y * w + x) as usize] = m;
            }
            for y in 0..h {
                for x in 0..w {
                    let mut want = 0u64;
                    for (i, &[sx, sy]) in points.iter().enumerate() {
                        let (px, py) = (x as f64 + sx, y as f64 + sy);
                        let winding: i32 = lines
                            .iter()
                            .filter_map(|l| Segment::new(l.p0, l.p1))
                            .filter(|s| s.spans(py) && s.x_at(py) <= px)
                            .map(|s| s.dir)
                            .sum();
                        if y >= 2 && rule.inside(winding) {
                            want |= 1 << i;
                        }
                    }
                    let at = (y * w + x) as usize;
                    assert_eq!(got[at], want, "{what} {rule:?} ({x}, {y})");
                }
            }
        }
    }

    fn xorshift(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn masks_agree_with_the_winding_of_every_sample() {
        let mut random = xorshift(0x2545_f491_4f6c_dd1d);
        let (w, h) = (12u32, 9u32);
        for pattern in [Pattern::Rgss, Pattern::Grid, Pattern::Rooks] {
            let set = SampleSet::for_pattern(pattern, 16, "t").unwrap();
            for case in 0..40 {
                // A closed random polygon, some vertices off the canvas's sides, some on
                // pixel corners.
                let n = 3 + case % 9;
                let vertex = |random: &mut dyn FnMut() -> f64| {
                    let (x, y) = (random() * (w + 4) as f64 - 2.0, random() * h as f64);
                    match case % 3 {
                        0 => DVec2::new(x.round(), y.round()),
                        _ => DVec2::new(x, y),
                    }
                };
                let vs: Vec<DVec2> = (0..n).map(|_| vertex(&mut random)).collect();
                let lines: Vec<Line> = (0..n).map(|i| Line::new(vs[i], vs[(i + 1) % n])).collect();
                check_every_sample(&lines, &set, (w, h), &format!("{pattern} case {case}"));
            }
        }
    }

    /// Chains of segments much shorter than a pixel (as flattened curves are, several to a
    /// pixel), wound once, twice, against each other and each segment doubled, and
    /// near-horizontal ones across many columns: where consecutive crossings are gathered
    /// and look-ups shared.
    #[test]
    fn fine_chains_agree_with_the_winding_of_every_sample() {
        let mut random = xorshift(0x9e37_79b9_7f4a_7c15);
        let (w, h) = (12u32, 9u32);
        for pattern in [
            Pattern::Rgss,
            Pattern::Grid,
            Pattern::Random,
            Pattern::Halton,
        ] {
            for n in [16, 64] {
                let Ok(set) = SampleSet::for_pattern(pattern, n, "t") else {
                    continue;
                };
                for case in 0..12 {
                    let (cx, cy) = (2.0 + random() * 8.0, 2.0 + random() * 5.0);
                    let (rx, ry) = (0.5 + random() * 4.0, 0.3 + random() * 3.0);
                    let steps = 40 + 40 * (case % 4);
                    // Turns: once, twice (winding 2), once backwards after once forwards.
                    let turns: &[f64] = match case % 3 {
                        0 => &[1.0],
                        1 => &[2.0],
                        _ => &[1.0, -1.0],
                    };
                    let mut lines = Vec::new();
                    for (k, &t) in turns.iter().enumerate() {
                        let wobble = 0.2 * k as f64;
                        let at = |i: usize| {
                            let a = t * std::f64::consts::TAU * i as f64 / steps as f64;
                            DVec2::new(cx + (rx + wobble) * a.cos(), cy + ry * a.sin())
                        };
                        let m = (steps as f64 * t.abs()) as usize;
                        lines.extend((0..m).map(|i| Line::new(at(i), at((i + 1) % m.max(1)))));
                    }
                    if case % 4 == 3 {
                        // Each segment twice in a row: crossings of the same samples, in
                        // one pixel, one after the other (kept apart, not gathered).
                        lines = lines.iter().flat_map(|&l| [l, l]).collect();
                    }
                    check_every_sample(&lines, &set, (w, h), &format!("{pattern}:{n} {case}"));
                }
            }
        }
    }

    /// The table look-up gives the count of offsets the comparison itself counts, for
    /// values on, next to and between the offsets, at small and large bases.
    #[test]
    fn offset_look_ups_count_as_the_comparisons_do() {
        let mut random = xorshift(0x1234_5678_9abc_def1);
        for pattern in [
            Pattern::Rgss,
            Pattern::Random,
            Pattern::Halton,
            Pattern::Grid,
        ] {
            let Ok(set) = SampleSet::for_pattern(pattern, 16, "t") else {
                continue;
            };
            let offsets = &set.ys.values;
            for base in [0.0, 1.0, 7.0, 1023.0, 65_535.0, 1_048_575.0, 3_000_000.0] {
                let mut probes: Vec<f64> = (0..200).map(|_| base + random() * 1.2 - 0.1).collect();
                for &s in offsets {
                    let v = base + s;
                    probes.extend([v, v.next_up(), v.next_down(), v + 1e-4, v - 1e-4]);
                }
                for v in probes {
                    let want = offsets.iter().filter(|&&s| base + s < v).count();
                    assert_eq!(
                        set.ys.first_not_below(base, v),
                        want,
                        "{pattern} {base} {v}"
                    );
                }
            }
        }
    }

    /// The bit-sliced counts against plain integer windings.
    #[test]
    fn bit_sliced_windings_match_integer_ones() {
        let mut random = xorshift(0x0bad_cafe_f00d_beef);
        let mut w = Windings::default();
        for round in 0..20 {
            w.clear();
            let mut want = [0i64; 64];
            for _ in 0..(50 + 40 * round) {
                let bits =
                    (random() * u64::MAX as f64) as u64 & (random() * u64::MAX as f64) as u64;
                let dir = if random() < 0.4 + 0.02 * round as f64 {
                    1
                } else {
                    -1
                };
                w.add(bits, dir);
                for (k, v) in want.iter_mut().enumerate() {
                    if bits >> k & 1 == 1 {
                        *v += dir as i64;
                    }
                }
                let nonzero = (0..64).fold(0u64, |m, k| m | ((want[k] != 0) as u64) << k);
                assert_eq!(w.nonzero(), nonzero, "round {round}");
            }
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
