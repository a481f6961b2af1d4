//! The ground truth: point samples with exact winding numbers, weighted by a reconstruction
//! filter (`supersample:N:FILTER[:PATTERN]`).
//!
//! Inside a clip path its coverage is multiplied by the clip's where both are partial
//! ([`crate::clip`]): it hands on filtered values, not sample masks, so a shape and a clip
//! sharing an edge conflate there (`a²` for `a`). `ssaa` and `abuffer` clip per sample.
//!
//! # What it computes
//!
//! The samples are the points of a [`Pattern`] at `N`, repeated over the canvas (pixel units,
//! y down). A sample `s` is *inside* when its winding number satisfies the fill rule; the
//! winding number is exact: the signed count of the region's edges crossing the horizontal
//! ray from `s` to the left, each counted under the half-open rule `y₀ ≤ s.y < y₁` so a vertex
//! on the sample's row counts once, and a sample exactly on an edge counts as right of it.
//! The value of pixel `(x, y)`, centre `c = (x + ½, y + ½)`, is
//!
//! ```text
//!   v = Σ w(s − c)·inside(s) / Σ w(s − c)
//! ```
//!
//! over every sample of the canvas within the [`Filter`]'s support around `c` (so a filter
//! wider than a pixel shares samples with the neighbours, and the box takes the samples in
//! the closed pixel square). The weights are normalised per pixel, so a pixel whose support
//! is all inside is exactly 1 for every filter.
//!
//! **Canvas border.** The edges were clipped to the canvas (see [`crate::edges`]), so the
//! region beyond it is unknown: samples outside `[0, W) × [0, H)` are left out of both sums.
//! Near the border a wide filter is thus renormalised over the part of its support on the
//! canvas (a shape covering the canvas gives 1 everywhere, not a darkened rim). With the box
//! filter and a non-shared pattern no sample is ever outside.
//!
//! **Negative lobes.** Mitchell and Lanczos can give `v` slightly outside [0, 1] near edges.
//! [`Coverage`] promises values in [0, 1], so `v` is clamped by default (this loses a little
//! energy, which the relative-area metric shows); [`SupersampleEngine::unclamped`] keeps the
//! raw values for measurement.
//!
//! # How it runs (cost follows the edges)
//!
//! 1. **Touched pixels.** Every segment (horizontal ones too) is walked row by row; the pixels
//!    whose closed square it meets are dilated by `D = ⌈r − ½⌉` (r = filter radius) in x and
//!    y. These are exactly the pixels whose closed support can contain a point of an edge
//!    (shown in the code). Only they are sampled.
//! 2. **Sample scanlines.** The pattern's samples lie on a few distinct rows per tile (N per
//!    pixel row for `stratified`, `grid` and `checker`, 2N to 3N for the shared patterns, N²
//!    for the others). For each sample row a touched pixel needs, the crossings of the edges
//!    (an active-edge list swept top to bottom) are sorted once and turned into maximal
//!    *inside spans* `[x_a, x_b)` of that row.
//! 3. **Pixels.** A touched pixel's samples on one sample row are sorted by x with prefix
//!    sums of their weights (precomputed once per pattern and filter: the kernel), so the
//!    weight of the inside samples is a difference of two prefix sums per inside span that
//!    meets the pixel's window (span ends located by binary search in the window). Sample
//!    row by sample row, one left-to-right pass over the row's spans serves every touched
//!    pixel of the pixel row. The cost per touched pixel is `O(rows · log(samples per
//!    row))`, never `O(samples)`: for the box at N = 64, 64 rows of 64 samples.
//! 4. **Other pixels** have no edge in their support, so every sample there has the winding
//!    of the pixel centre: between touched runs the value is 0 or 1, read off the crossings
//!    of the row through the pixel centres, and written as a span.
//!
//! The engine runs on one thread; the pipeline runs one copy per worker ([`fork`] shares
//! the kernel) on bands of rows. A band gets the rows it asks for and no others: touched
//! pixels outside it are dropped before sampling.
//!
//! [`fork`]: CoverageEngine::fork
//!
//! # Error bound (box filter, one sample per stratum)
//!
//! For `stratified`, `grid`, `jittered` and `rgss` (each has exactly one sample in each of
//! the N×N strata of side `h = 1/N`) the box value is `Σ_strata inside(sample)·h²`, while the
//! exact coverage is `Σ_strata area(inside ∩ stratum)`. A stratum that no edge touches lies
//! wholly inside or outside, so its sample is exact; a stratum an edge touches errs by at
//! most `h²`. Hence, for every pixel,
//!
//! ```text
//!   |v − exact| ≤ (strata touched by edges) / N² ≤ (√2·L·N + 2k) / N²
//! ```
//!
//! where `L` is the length of edge inside the pixel and `k` the number of segments there (a
//! segment of extent `Δx, Δy` meets at most `(|Δx| + |Δy|)·N + 2` strata). One straight edge
//! across a pixel (`L ≤ √2`) gives at most `2/N + 2/N²`. This is a worst case whatever the
//! jitter. Measured (tests/supersample.rs) on polygons and the project's fixtures: max error
//! ≤ 1.07/N, mean over edge pixels 0.04/N to 0.36/N. The default `stratified` pattern has
//! only N distinct sample rows per pixel, so a *horizontal* edge errs like an ordered grid
//! (up to 1/N, about 1/(3N) on average), while slanted and vertical edges see independent
//! jitter and err about `0.4/N^1.5` (a vertical half-plane at N = 128: 5e-4). `jittered`,
//! `rooks` and `halton` have N² distinct rows (horizontal edges as good as vertical ones) at
//! about 20 times the cost. The other patterns are not stratified and carry no guarantee; the
//! shared ones give a boundary sample full weight in every pixel it bounds, which biases the
//! area by O(1/N) per edge pixel (measured ≤ 0.005 px² per edge pixel at N = 32). Rounding:
//! crossings are computed in f64 from the segment's end points, so only samples within
//! ~1e-15 px of an edge can fall on the wrong side; values are stored as f32.
//!
//! For the other filters the same argument bounds the error by the weight of the touched
//! strata over the total weight; the sample weights are point values of the filter, so the
//! estimate also carries an O(1/N) quadrature error (measured on filtered half-planes at
//! N = 128: cone 3.6e-4, tent, Gaussian, Mitchell and Lanczos ≤ 5e-4).
//!
//! Measured speed (Ghostscript tiger at 1024 px, 2 cores, whole render): `supersample:64:box`
//! 0.26 s, `supersample:256:box` 0.9 s, `supersample:64:mitchell` 2.2 s,
//! `supersample:64:lanczos3` 5.7 s, `supersample:64:box:jittered` 5.1 s.

mod filters;
mod kernel;
mod patterns;

pub use filters::Filter;
pub use patterns::Pattern;

use kernel::{Class, Kernel};

use super::{CoverageEngine, FillRegion};
use crate::coverage::{Cell, Coverage, Span};
use crate::geometry::{ActiveSegments, FillRule, Line};
use crate::{Error, Result};
use std::collections::VecDeque;
use std::sync::Arc;

/// The largest `N` accepted (N×N samples per pixel).
pub const MAX_N: u32 = 256;

/// The largest number of kernel entries (samples within one pixel's filter support, over the
/// pattern's tile classes): 2²³, about 130 MiB.
const MAX_KERNEL_ENTRIES: f64 = (1u64 << 23) as f64;

/// Supersampled, filtered coverage (see the module documentation).
#[derive(Debug, Clone)]
pub struct SupersampleEngine {
    n: u32,
    filter: Filter,
    pattern: Pattern,
    clamp: bool,
    /// Built on first use, so creating an engine is cheap.
    kernel: Option<Arc<Kernel>>,
    scratch: Scratch,
}

impl SupersampleEngine {
    /// An engine with `n × n` samples per pixel (`1 ≤ n ≤ 256`), weighted by `filter`, at
    /// the sample points of `pattern`. Refuses (with [`Error::Method`]) an `n` out of range
    /// and combinations whose kernel would be too large (more than 2²³ samples within one
    /// filter support, e.g. a wide Gaussian at n = 256).
    pub fn new(n: u32, filter: Filter, pattern: Pattern) -> Result<Self> {
        if !(1..=MAX_N).contains(&n) {
            return Err(Error::Method(format!(
                "supersample: N must be between 1 and {MAX_N}, not {n}"
            )));
        }
        if let Filter::Gaussian { sigma } = filter {
            let (lo, hi) = filters::SIGMA_RANGE;
            if !(lo..=hi).contains(&sigma) {
                return Err(Error::Method(format!(
                    "supersample: Gaussian σ must be between {lo} and {hi} px, not {sigma}"
                )));
            }
        }
        let side = 2.0 * filter.radius() + 1.0;
        let t = pattern.tile(n) as f64;
        let entries = side * side * pattern.density(n) * t * t;
        if entries > MAX_KERNEL_ENTRIES {
            return Err(Error::Method(format!(
                "supersample:{n}:{filter}:{pattern} needs about {entries:.0} samples per pixel \
                 support, over the limit of {MAX_KERNEL_ENTRIES}: use a smaller N"
            )));
        }
        Ok(SupersampleEngine {
            n,
            filter,
            pattern,
            clamp: true,
            kernel: None,
            scratch: Scratch::default(),
        })
    }

    /// The engine a spec's arguments after `supersample:` name: `N:FILTER[:PATTERN]`.
    pub fn from_args(args: &[&str]) -> Result<Self> {
        let (n, filter, pattern) = match *args {
            [n, f] => (n, f, None),
            [n, f, p] => (n, f, Some(p)),
            _ => {
                return Err(Error::Method(format!(
                    "`supersample:{}`: expected supersample:N:FILTER[:PATTERN]",
                    args.join(":")
                )))
            }
        };
        let n: u32 = n.parse().map_err(|_| {
            Error::Method(format!("supersample: N must be a whole number, not `{n}`"))
        })?;
        let filter: Filter = filter.parse()?;
        let pattern: Pattern = pattern.map_or(Ok(Pattern::default()), str::parse)?;
        SupersampleEngine::new(n, filter, pattern)
    }

    /// Keep filtered values outside [0, 1] (negative lobes of Mitchell and Lanczos) instead
    /// of clamping them. The [`Coverage`] then breaks its [0, 1] promise: for measurement.
    pub fn unclamped(mut self) -> Self {
        self.clamp = false;
        self
    }

    /// Samples per pixel side.
    pub fn n(&self) -> u32 {
        self.n
    }

    /// The reconstruction filter.
    pub fn filter(&self) -> Filter {
        self.filter
    }

    /// The sample pattern.
    pub fn pattern(&self) -> Pattern {
        self.pattern
    }

    fn kernel(&mut self) -> Arc<Kernel> {
        let (n, f, p) = (self.n, self.filter, self.pattern);
        self.kernel
            .get_or_insert_with(|| Arc::new(Kernel::build(n, f, p)))
            .clone()
    }
}

impl CoverageEngine for SupersampleEngine {
    fn name(&self) -> String {
        if self.pattern == Pattern::default() {
            format!("supersample:{}:{}", self.n, self.filter)
        } else {
            format!("supersample:{}:{}:{}", self.n, self.filter, self.pattern)
        }
    }

    fn filter(&self) -> Filter {
        self.filter
    }

    fn reach(&self) -> u32 {
        (self.filter.radius() - 0.5).max(0.0).ceil() as u32
    }

    fn prepare(&mut self) {
        self.kernel();
    }

    fn fork(&self) -> Box<dyn CoverageEngine> {
        Box::new(SupersampleEngine {
            scratch: Scratch::default(),
            ..self.clone()
        })
    }

    fn fill(&mut self, region: &FillRegion<'_>, out: &mut Coverage) {
        out.clear();
        let kernel = self.kernel();
        let (w, h) = (region.width, region.height);
        if w == 0 || h == 0 || region.lines().is_empty() {
            return;
        }
        let rows = region.rows.clone();
        self.scratch.fill(
            &kernel,
            region.lines(),
            (w, h, rows),
            region.rule,
            self.clamp,
            out,
        );
    }
}

/// An active-segment sweep over rows of increasing `y`, giving the inside spans of a row.
#[derive(Clone, Debug, Default)]
struct Sweep {
    active: ActiveSegments,
}

impl Sweep {
    /// The maximal intervals `[x_a, x_b)` of the row `y` where the fill rule holds (`x_b`
    /// may be +∞: parts right of the canvas were clipped away, so the last winding holds to
    /// the canvas edge). `edges` are sorted by `y0`; `y` must not decrease between calls.
    fn spans_at(
        &mut self,
        y: f64,
        rule: FillRule,
        crossings: &mut Vec<(f64, i32)>,
        out: &mut Vec<(f64, f64)>,
    ) {
        self.active.crossings(y, crossings);
        out.clear();
        let mut winding = 0;
        let mut start = 0.0;
        for &(x, d) in crossings.iter() {
            let was = rule.inside(winding);
            winding += d;
            let now = rule.inside(winding);
            if now && !was {
                // Re-open a span that closed at this very x (crossings sharing an x).
                match out.last() {
                    Some(&(a, b)) if b == x => {
                        out.pop();
                        start = a;
                    }
                    _ => start = x,
                }
            } else if was && !now && x > start {
                out.push((start, x));
            }
        }
        if rule.inside(winding) {
            out.push((start, f64::INFINITY));
        }
    }
}

/// Buffers reused from one region to the next.
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// Touched pixel runs `(row, x0, x1)` before merging.
    touched: Vec<(u32, u32, u32)>,
    /// The current row's merged touched runs.
    runs: Vec<(u32, u32)>,
    crossings: Vec<(f64, i32)>,
    samples: Sweep,
    centre: Sweep,
    centre_spans: Vec<(f64, f64)>,
    /// Inside spans of the sample rows with global index `base..base + rows.len()`.
    rows: VecDeque<Vec<(f64, f64)>>,
    base: Option<i64>,
    pool: Vec<Vec<(f64, f64)>>,
    /// Per class in the current row (by `ax`), per kernel row: the index into `rows`, or
    /// `u32::MAX` for a sample row off the canvas.
    slots: Vec<Vec<u32>>,
    /// The current row's touched pixels and their sums `Σ w·inside`, `Σ w`.
    xs: Vec<u32>,
    num: Vec<f64>,
    den: Vec<f64>,
}

impl Scratch {
    #[allow(clippy::too_many_arguments)]
    fn fill(
        &mut self,
        kernel: &Kernel,
        lines: &[Line],
        (w, h, rows): (u32, u32, std::ops::Range<u32>),
        rule: FillRule,
        clamp: bool,
        out: &mut Coverage,
    ) {
        self.samples
            .active
            .start(lines.iter().map(|l| (l.p0, l.p1)));
        if self.samples.active.is_empty() {
            // Horizontal segments alone change no winding number: nothing is inside.
            return;
        }
        // The same segments, sorted once.
        self.centre.active.start_like(&self.samples.active);
        // Only the requested rows are written.
        touched_runs(lines, (w, h), &rows, kernel.dilate, &mut self.touched);
        self.touched.sort_unstable();
        self.pool.extend(self.rows.drain(..));
        self.base = None;
        let t = kernel.tile;
        let wf = w as f64;
        let hf = h as f64;
        let r = kernel.radius;

        let mut i = 0;
        while i < self.touched.len() {
            let y = self.touched[i].0;
            // Merge this row's runs.
            self.runs.clear();
            while i < self.touched.len() && self.touched[i].0 == y {
                let (_, x0, x1) = self.touched[i];
                match self.runs.last_mut() {
                    Some(last) if x0 <= last.1 => last.1 = last.1.max(x1),
                    _ => self.runs.push((x0, x1)),
                }
                i += 1;
            }
            // Sample rows this pixel row needs, over the classes of the row.
            let ay = y % t;
            let tile_row = (y / t) as i64;
            let classes = &kernel.classes[(ay * t) as usize..((ay + 1) * t) as usize];
            let (mut lo, mut hi) = (i64::MAX, i64::MIN);
            for c in classes {
                if let (Some(a), Some(b)) = (c.rows.first(), c.rows.last()) {
                    lo = lo.min(kernel.gid(tile_row + a.dtile, a.l));
                    hi = hi.max(kernel.gid(tile_row + b.dtile, b.l));
                }
            }
            if lo > hi {
                continue;
            }
            self.ensure_rows(kernel, lo, hi, hf, rule);
            let base = self.base.unwrap_or(lo);
            self.slots.resize_with(t as usize, Vec::new);
            for (slots, c) in self.slots.iter_mut().zip(classes) {
                slots.clear();
                slots.extend(c.rows.iter().map(|kr| {
                    let gid = kernel.gid(tile_row + kr.dtile, kr.l);
                    let sy = (tile_row + kr.dtile) as f64 * t as f64 + kernel.yoffs[kr.l as usize];
                    if (0.0..hf).contains(&sy) {
                        (gid - base) as u32
                    } else {
                        u32::MAX
                    }
                }));
            }
            // The row through the pixel centres, for the pixels no edge reaches.
            let cy = y as f64 + 0.5;
            self.centre
                .spans_at(cy, rule, &mut self.crossings, &mut self.centre_spans);
            // The touched pixels of the row, and their weighted sums, sample row by sample
            // row: one pass over a row's spans serves all its pixels.
            self.xs.clear();
            for &(x0, x1) in &self.runs {
                self.xs.extend(x0..x1);
            }
            self.num.clear();
            self.num.resize(self.xs.len(), 0.0);
            self.den.clear();
            self.den.resize(self.xs.len(), 0.0);
            for (ax, (class, slots)) in classes.iter().zip(&self.slots).enumerate() {
                accumulate(
                    class,
                    slots,
                    &self.rows,
                    &self.xs,
                    (ax as u32, t),
                    (r, wf),
                    &mut self.num,
                    &mut self.den,
                );
            }
            let mut k = 0;
            let mut next_free = 0u32;
            for &(x0, x1) in &self.runs {
                self.untouched(next_free, x0, y, out);
                for x in x0..x1 {
                    let (num, den) = (self.num[k], self.den[k]);
                    k += 1;
                    let value = if den > 1e-12 {
                        num / den
                    } else {
                        inside_at(&self.centre_spans, x as f64 + 0.5) as u8 as f64
                    };
                    let value = if clamp { value.clamp(0.0, 1.0) } else { value };
                    if value != 0.0 {
                        out.cells.push(Cell {
                            x,
                            y,
                            value: value as f32,
                        });
                    }
                }
                next_free = x1;
            }
            self.untouched(next_free, w, y, out);
        }
    }

    /// Pixels `x0..x1` of row `y`, which no edge reaches: 0 or 1 by the winding at the first
    /// pixel's centre (constant along the run).
    fn untouched(&self, x0: u32, x1: u32, y: u32, out: &mut Coverage) {
        if x1 > x0 && inside_at(&self.centre_spans, x0 as f64 + 0.5) {
            out.spans.push(Span {
                x0,
                x1,
                y,
                value: 1.0,
            });
        }
    }

    /// Make the inside spans of sample rows `lo..=hi` available (rows below `lo` are
    /// dropped; `lo` and `hi` never decrease between calls for one region).
    fn ensure_rows(&mut self, kernel: &Kernel, lo: i64, hi: i64, hf: f64, rule: FillRule) {
        let mut base = self.base.unwrap_or(lo);
        while base < lo {
            match self.rows.pop_front() {
                Some(v) => self.pool.push(v),
                None => {
                    base = lo;
                    break;
                }
            }
            base += 1;
        }
        self.base = Some(base);
        while base + (self.rows.len() as i64) <= hi {
            let gid = base + self.rows.len() as i64;
            let sy = kernel.gid_y(gid);
            let mut spans = self.pool.pop().unwrap_or_default();
            spans.clear();
            if (0.0..hf).contains(&sy) {
                self.samples
                    .spans_at(sy, rule, &mut self.crossings, &mut spans);
            }
            self.rows.push_back(spans);
        }
    }
}

/// Whether `x` lies in one of the sorted, disjoint spans.
#[inline]
fn inside_at(spans: &[(f64, f64)], x: f64) -> bool {
    let k = spans.partition_point(|s| s.1 <= x);
    k < spans.len() && spans[k].0 <= x
}

/// Add, for every pixel `x` of `xs` (increasing) in the class `x % tile == ax`, the weights
/// of its samples on the canvas to `den` and those of its inside samples to `num`: for each
/// kernel row, one left-to-right pass over that sample row's inside spans.
#[allow(clippy::too_many_arguments)]
fn accumulate(
    class: &Class,
    slots: &[u32],
    rows: &VecDeque<Vec<(f64, f64)>>,
    xs: &[u32],
    (ax, tile): (u32, u32),
    (radius, w): (f64, f64),
    num: &mut [f64],
    den: &mut [f64],
) {
    for (kr, &slot) in class.rows.iter().zip(slots) {
        if slot == u32::MAX {
            continue;
        }
        let dx = &class.dx[kr.start as usize..(kr.start + kr.len) as usize];
        let p = &class.prefix[kr.pstart as usize..(kr.pstart + kr.len + 1) as usize];
        let spans = &rows[slot as usize][..];
        let mut cursor = 0;
        if let ([d], 1) = (dx, tile) {
            // One sample per pixel on this row (the patterns with N² distinct y).
            let (d, wgt) = (*d, p[1]);
            for (i, &x) in xs.iter().enumerate() {
                let sx = x as f64 + 0.5 + d;
                if !(0.0..w).contains(&sx) {
                    continue;
                }
                den[i] += wgt;
                while cursor < spans.len() && spans[cursor].1 <= sx {
                    cursor += 1;
                }
                if cursor < spans.len() && spans[cursor].0 <= sx {
                    num[i] += wgt;
                }
            }
            continue;
        }
        for (i, &x) in xs.iter().enumerate() {
            if tile > 1 && x % tile != ax {
                continue;
            }
            let cx = x as f64 + 0.5;
            let (lo, hi) = if cx - radius < 0.0 || cx + radius >= w {
                (
                    dx.partition_point(|&d| cx + d < 0.0),
                    dx.partition_point(|&d| cx + d < w),
                )
            } else {
                (0, dx.len())
            };
            if lo >= hi {
                continue;
            }
            den[i] += p[hi] - p[lo];
            // First and last sample of the window; spans ending before it are done with
            // (the window only moves right).
            let (xs0, xs1) = (cx + dx[lo], cx + dx[hi - 1]);
            while cursor < spans.len() && spans[cursor].1 <= xs0 {
                cursor += 1;
            }
            let window = &dx[lo..hi];
            let mut k = cursor;
            while k < spans.len() && spans[k].0 <= xs1 {
                let (a, b) = spans[k];
                let i0 = if a <= xs0 {
                    lo
                } else {
                    lo + window.partition_point(|&d| cx + d < a)
                };
                let i1 = if b > xs1 {
                    hi
                } else {
                    lo + window.partition_point(|&d| cx + d < b)
                };
                num[i] += p[i1] - p[i0];
                k += 1;
            }
        }
    }
}

/// The pixels whose closed filter support may contain a point of a segment, as runs
/// `(row, x0, x1)` (unsorted, overlapping).
///
/// For each segment and each pixel row whose closed band `[r, r + 1]` it meets, the pixels
/// whose closed square it meets are `⌈x_a⌉ − 1 ..= ⌊x_b⌋` (x_a, x_b its x extent in the band,
/// padded by 1e-9 against rounding); they are dilated by `d = ⌈r − ½⌉` both ways. Why that is
/// enough: a point `q` of the segment lies in the support of pixel `p` when
/// `|p + ½ − q| ≤ r` per axis. If `q` is not an integer, `c = ⌊q⌋` is a touched cell and
/// `p ∈ (c − ½ − r, c + ½ + r)`, so `|p − c| ≤ ⌈r + ½⌉ − 1 = d`; if `q = c` is an integer,
/// cells `c − 1` and `c` are both touched and `p` is within `d` of one of them.
///
/// Only runs in `rows` are made, and only cell rows within `d` of them are visited: a
/// segment down a tall canvas adds the rows of the band asked for, not all of its own.
fn touched_runs(
    lines: &[Line],
    (w, h): (u32, u32),
    rows: &std::ops::Range<u32>,
    d: i64,
    out: &mut Vec<(u32, u32, u32)>,
) {
    const PAD: f64 = 1e-9;
    out.clear();
    let (wi, hi) = (w as i64, h as i64);
    let (first, last) = (rows.start as i64, rows.end as i64 - 1);
    for l in lines {
        let (ymin, ymax) = (l.p0.y.min(l.p1.y), l.p0.y.max(l.p1.y));
        let r0 = (((ymin - PAD).ceil() as i64) - 1).max(0).max(first - d);
        let r1 = ((ymax + PAD).floor() as i64).min(hi - 1).min(last + d);
        for row in r0..=r1 {
            let (xa, xb) = if l.p0.y == l.p1.y {
                (l.p0.x.min(l.p1.x), l.p0.x.max(l.p1.x))
            } else {
                let ya = (row as f64).max(ymin);
                let yb = (row as f64 + 1.0).min(ymax);
                let x_at = |y: f64| {
                    let t = (y - l.p0.y) / (l.p1.y - l.p0.y);
                    l.p0.x + t * (l.p1.x - l.p0.x)
                };
                let (a, b) = (x_at(ya), x_at(yb));
                (a.min(b), a.max(b))
            };
            let c0 = (((xa - PAD).ceil() as i64) - 1 - d).max(0);
            let c1 = (((xb + PAD).floor() as i64) + d).min(wi - 1);
            if c0 > c1 {
                continue;
            }
            for rr in (row - d).max(first)..=(row + d).min(last) {
                out.push((rr as u32, c0 as u32, c1 as u32 + 1));
            }
        }
    }
}
