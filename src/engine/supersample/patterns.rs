//! Sample patterns for the supersampling engine, all generated from fixed seeds (the same
//! points on every run and platform).
//!
//! A pattern is a set of sample points repeated over the canvas with a period of `T × T`
//! pixels ([`Pattern::tile`]: 1, or 2 for the flip patterns at odd `N`). [`Pattern::points`]
//! lists the samples of one tile, each once, in `[0, T)²` (pixel units). Which samples a
//! pixel uses is decided by the filter: the box takes those in the closed pixel square, so a
//! sample on a pixel edge counts for both pixels and one on a corner for all four.
//!
//! # How `N` maps onto each pattern
//!
//! No pattern refuses an `N` in `1..=256`; each one is defined at any `N`:
//!
//! | pattern | samples per pixel | definition at `N` |
//! |---|---|---|
//! | `stratified` (default) | N² | one sample in each of the N×N strata: x jittered per stratum, y jittered per stratum *row* (so a pixel row has N distinct sample y, which keeps the scanline sweep cheap) |
//! | `grid` | N² | ordered grid, stratum centres `((i + ½)/N, (j + ½)/N)` |
//! | `checker` | ⌈N²/2⌉ | the stratum centres with `i + j` even (black squares of a checkerboard) |
//! | `rgss` | N² | rotated grid: `x = (i + (j + ½)/N)/N`, `y = (j + (N − 1 − i + ½)/N)/N`; the N×N grid turned by `atan(1/N)` so that every sample has its own of N² columns and N² rows (N = 2 is the classic 4-sample RGSS) |
//! | `quincunx` | 2N² unique, (N+1)² + N² seen | the pixel cut into N×N cells, a sample at each cell centre and each cell corner; corners are shared (N = 1 is the classic 5-sample quincunx; with the `tent` filter its weights are the classic ½ and ⅛) |
//! | `flipquad` | 2N² unique, 4N² seen (N = 1) | per cell, the four RGSS samples pushed onto the cell's edges at ⅓ and ⅔, mirrored in x in odd cell columns and in y in odd cell rows so neighbours share them: on the vertical line `x = k` a sample at `y = g + ⅔` if `k + g` is even, else `g + ⅓`; on the horizontal line `y = m` one at `x = g + ⅓` if `g + m` is even, else `g + ⅔` (cell units) |
//! | `fliptri` | 1.25·N² unique, 3 seen per cell | per cell, a triangle: the midpoints of two edges and the opposite corner, flipped like flipquad: midpoints on the lines `x = k` and `y = m` with `k`, `m` even, corners at odd `(k, m)`; each cell's closed square holds exactly three (Akenine-Möller's 1.25 samples per pixel) |
//! | `random` | N² | uniform, independent |
//! | `jittered` | N² | one sample per stratum, x and y jittered independently (N² distinct y per pixel) |
//! | `rooks` | N² | N²-rooks: sample k in column k and row π(k) of the N²×N² grid (π a fixed random permutation), jittered inside its fine cell |
//! | `halton` | N² | Halton points with indices 1..=N² in bases 2 and 3 |
//! | `poisson` | N² | Poisson disk by dart throwing on the unit torus (so tiles join without closer pairs), minimum distance [`Pattern::min_distance`] (0.7/N unless the throw stalls) |
//!
//! "Cell" is the 1/N sub-pixel square; the flip patterns repeat every two cells, so for odd
//! `N` their tile is 2×2 pixels. Coordinates are rounded to multiples of 2⁻²⁴ px so that every
//! sample position is exact in f64 at any pixel offset up to 2²⁸: the same sample seen from
//! two pixels is the same number. Points of the non-shared patterns lie strictly inside their
//! pixel.

use std::fmt;

/// Sample coordinates are multiples of this (2⁻²⁴ px).
const QUANTUM: f64 = 1.0 / (1u64 << 24) as f64;

/// A sample pattern (see the module documentation for the definitions).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[allow(missing_docs)] // Each is defined, with its name on the command line, in the module docs.
#[non_exhaustive]
pub enum Pattern {
    #[default]
    Stratified,
    Grid,
    Checker,
    Rgss,
    Quincunx,
    Flipquad,
    Fliptri,
    Random,
    Jittered,
    Rooks,
    Halton,
    Poisson,
}

impl Pattern {
    /// Every pattern.
    pub const ALL: [Pattern; 12] = [
        Pattern::Stratified,
        Pattern::Grid,
        Pattern::Checker,
        Pattern::Rgss,
        Pattern::Quincunx,
        Pattern::Flipquad,
        Pattern::Fliptri,
        Pattern::Random,
        Pattern::Jittered,
        Pattern::Rooks,
        Pattern::Halton,
        Pattern::Poisson,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Pattern::Stratified => "stratified",
            Pattern::Grid => "grid",
            Pattern::Checker => "checker",
            Pattern::Rgss => "rgss",
            Pattern::Quincunx => "quincunx",
            Pattern::Flipquad => "flipquad",
            Pattern::Fliptri => "fliptri",
            Pattern::Random => "random",
            Pattern::Jittered => "jittered",
            Pattern::Rooks => "rooks",
            Pattern::Halton => "halton",
            Pattern::Poisson => "poisson",
        }
    }

    /// Whether samples lie on pixel boundaries and are shared between pixels.
    pub fn is_shared(self) -> bool {
        matches!(
            self,
            Pattern::Quincunx | Pattern::Flipquad | Pattern::Fliptri
        )
    }

    /// The period `T` of the pattern in pixels: it repeats every `T × T` pixels.
    pub fn tile(self, n: u32) -> u32 {
        match self {
            Pattern::Flipquad | Pattern::Fliptri if n % 2 == 1 => 2,
            _ => 1,
        }
    }

    /// Unique samples per pixel of area (`points(n).len() / tile(n)²`).
    pub fn density(self, n: u32) -> f64 {
        let n2 = n as f64 * n as f64;
        match self {
            Pattern::Checker => (n2 / 2.0).ceil(),
            Pattern::Quincunx | Pattern::Flipquad => 2.0 * n2,
            Pattern::Fliptri => 1.25 * n2,
            _ => n2,
        }
    }

    /// The guaranteed minimum distance between samples in pixels, for `poisson` (measured on
    /// the torus, so it also holds between neighbouring pixels); `None` for other patterns.
    pub fn min_distance(self, n: u32) -> Option<f64> {
        (self == Pattern::Poisson).then(|| poisson(n.max(1)).1)
    }

    /// The samples of one tile, each once, in `[0, T)²` px (see the module documentation).
    pub fn points(self, n: u32) -> Vec<[f64; 2]> {
        let n = n.max(1);
        let nf = n as f64;
        let m = n as usize * n as usize;
        let mut rng = SplitMix::new(0x5eed_0000 ^ ((self as u64) << 32) ^ n as u64);
        let mut out = Vec::with_capacity(m);
        match self {
            Pattern::Stratified => {
                for j in 0..n {
                    let v = rng.open01();
                    for i in 0..n {
                        out.push(inner([(i as f64 + rng.open01()) / nf, (j as f64 + v) / nf]));
                    }
                }
            }
            Pattern::Grid | Pattern::Checker => {
                for j in 0..n {
                    for i in 0..n {
                        if self == Pattern::Checker && (i + j) % 2 == 1 {
                            continue;
                        }
                        out.push(inner([(i as f64 + 0.5) / nf, (j as f64 + 0.5) / nf]));
                    }
                }
            }
            Pattern::Rgss => {
                for j in 0..n {
                    for i in 0..n {
                        out.push(inner([
                            (i as f64 + (j as f64 + 0.5) / nf) / nf,
                            (j as f64 + ((n - 1 - i) as f64 + 0.5) / nf) / nf,
                        ]));
                    }
                }
            }
            Pattern::Quincunx => {
                for j in 0..n {
                    for i in 0..n {
                        out.push(shared([i as f64 / nf, j as f64 / nf], 1));
                        out.push(shared([(i as f64 + 0.5) / nf, (j as f64 + 0.5) / nf], 1));
                    }
                }
            }
            Pattern::Flipquad | Pattern::Fliptri => {
                let t = self.tile(n);
                let cells = t * n;
                for g in 0..cells {
                    for h in 0..cells {
                        // Cell (g, h) owns the samples on its left and top edges (and, for
                        // fliptri, its top-left corner).
                        let (x, y) = (g as f64, h as f64);
                        let cell = |p: [f64; 2]| shared([p[0] / nf, p[1] / nf], t);
                        if self == Pattern::Flipquad {
                            let fy = if (g + h) % 2 == 0 {
                                2.0 / 3.0
                            } else {
                                1.0 / 3.0
                            };
                            out.push(cell([x, y + fy]));
                            let fx = if (g + h) % 2 == 0 {
                                1.0 / 3.0
                            } else {
                                2.0 / 3.0
                            };
                            out.push(cell([x + fx, y]));
                        } else {
                            if g % 2 == 0 {
                                out.push(cell([x, y + 0.5]));
                            }
                            if h % 2 == 0 {
                                out.push(cell([x + 0.5, y]));
                            }
                            if g % 2 == 1 && h % 2 == 1 {
                                out.push(cell([x, y]));
                            }
                        }
                    }
                }
            }
            Pattern::Random => {
                for _ in 0..m {
                    out.push(inner([rng.open01(), rng.open01()]));
                }
            }
            Pattern::Jittered => {
                for j in 0..n {
                    for i in 0..n {
                        out.push(inner([
                            (i as f64 + rng.open01()) / nf,
                            (j as f64 + rng.open01()) / nf,
                        ]));
                    }
                }
            }
            Pattern::Rooks => out = rooks(m, &mut rng),
            Pattern::Halton => {
                for k in 1..=m as u64 {
                    out.push(inner([radical_inverse(k, 2), radical_inverse(k, 3)]));
                }
            }
            Pattern::Poisson => out = poisson(n).0,
        }
        out
    }
}

impl Pattern {
    /// The samples of the pattern with exactly `count` in the unit pixel `[0, 1)²`, each
    /// the pixel's own (the A-buffer's samples). The pattern's own [`Pattern::points`] at
    /// the `n` whose one-pixel tile holds `count`, when there is one; otherwise, for the
    /// patterns built on cells or from a count, the same construction with `count`
    /// samples: `grid`, `stratified` and `jittered` on `a × b` cells (`a` columns, the
    /// power of two at or above √count, `b = count / a` rows: 8 = 4 × 2, 32 = 8 × 4);
    /// `random`, `rooks` (count-rooks) and `halton` with `count` points in place of N²,
    /// `poisson` at distance 0.7/√count. `None` where the structure cannot hold `count`:
    /// rgss is a turned N × N grid (N² samples); checker, quincunx and flipquad hold
    /// ⌈N²/2⌉ and 2N², fliptri 1.25·N² (never whole in one pixel).
    pub fn points_per_pixel(self, count: u32) -> Option<Vec<[f64; 2]>> {
        let own = (1..=16).find(|&n| self.tile(n) == 1 && self.density(n) == count as f64);
        if let Some(n) = own {
            return Some(self.points(n));
        }
        if count == 0 {
            return None;
        }
        let m = count as usize;
        let a = 1u32 << count.ilog2().div_ceil(2);
        let b = count / a;
        let cells = a * b == count;
        let (af, bf) = (a as f64, b as f64);
        let mut rng = SplitMix::new(0x5eed_c000 ^ ((self as u64) << 32) ^ count as u64);
        let mut out = Vec::with_capacity(m);
        match self {
            Pattern::Grid | Pattern::Stratified | Pattern::Jittered if cells => {
                for j in 0..b {
                    let row = rng.open01();
                    for i in 0..a {
                        let (x, y) = match self {
                            Pattern::Grid => (0.5, 0.5),
                            Pattern::Stratified => (rng.open01(), row),
                            _ => (rng.open01(), rng.open01()),
                        };
                        out.push(inner([(i as f64 + x) / af, (j as f64 + y) / bf]));
                    }
                }
            }
            Pattern::Random => {
                for _ in 0..m {
                    out.push(inner([rng.open01(), rng.open01()]));
                }
            }
            Pattern::Rooks => out = rooks(m, &mut rng),
            Pattern::Halton => {
                for k in 1..=m as u64 {
                    out.push(inner([radical_inverse(k, 2), radical_inverse(k, 3)]));
                }
            }
            Pattern::Poisson => {
                let seed = 0x9015_c011 ^ count as u64;
                out = poisson_points(m, seed, 0.7 / (count as f64).sqrt()).0;
            }
            _ => return None,
        }
        Some(out)
    }
}

/// `m`-rooks: sample k in column k and row π(k) of the m × m grid (π a random permutation
/// from `rng`), jittered inside its fine cell.
fn rooks(m: usize, rng: &mut SplitMix) -> Vec<[f64; 2]> {
    let mut perm: Vec<usize> = (0..m).collect();
    for k in (1..m).rev() {
        perm.swap(k, rng.below(k as u64 + 1) as usize);
    }
    let mf = m as f64;
    perm.iter()
        .enumerate()
        .map(|(k, &row)| {
            inner([
                (k as f64 + rng.open01()) / mf,
                (row as f64 + rng.open01()) / mf,
            ])
        })
        .collect()
}

/// Round to the sample quantum, strictly inside `(0, 1)`.
fn inner(p: [f64; 2]) -> [f64; 2] {
    let q = |v: f64| {
        let k = (v / QUANTUM).round().clamp(1.0, 1.0 / QUANTUM - 1.0);
        k * QUANTUM
    };
    [q(p[0]), q(p[1])]
}

/// Round to the sample quantum, in `[0, t)`.
fn shared(p: [f64; 2], t: u32) -> [f64; 2] {
    let q = |v: f64| {
        let k = (v / QUANTUM).round();
        (k * QUANTUM).rem_euclid(t as f64)
    };
    [q(p[0]), q(p[1])]
}

/// The base-`b` radical inverse of `k` (van der Corput).
fn radical_inverse(mut k: u64, b: u64) -> f64 {
    let inv = 1.0 / b as f64;
    let mut f = inv;
    let mut r = 0.0;
    while k > 0 {
        r += (k % b) as f64 * f;
        k /= b;
        f *= inv;
    }
    r
}

/// N² Poisson-disk points on the unit torus by dart throwing, and their minimum distance.
///
/// Darts are thrown at distance `d = 0.7/N` (a disk packing density of about 0.38, below the
/// 0.547 at which random sequential adsorption saturates). Should a run of `64·N²` darts in a
/// row all miss, `d` shrinks by 2 % (points kept so far are further apart still); the `d`
/// returned is the one every pair satisfies.
fn poisson(n: u32) -> (Vec<[f64; 2]>, f64) {
    poisson_points(
        n as usize * n as usize,
        0x9015_5011 ^ n as u64,
        0.7 / n as f64,
    )
}

/// `m` Poisson-disk points on the unit torus by dart throwing from `seed`, starting at
/// distance `d` (see [`poisson`]), and the distance every pair satisfies.
fn poisson_points(m: usize, seed: u64, d: f64) -> (Vec<[f64; 2]>, f64) {
    let mut rng = SplitMix::new(seed);
    let mut d = d;
    // Background grid: cells of side ≤ d/√2 hold at most one point.
    let g = ((std::f64::consts::SQRT_2 / d).ceil() as usize).max(1);
    let mut grid: Vec<u32> = vec![u32::MAX; g * g];
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(m);
    let reach = |d: f64| ((d * g as f64).ceil() as isize).max(1);
    let mut misses = 0usize;
    while pts.len() < m {
        let p = inner([rng.open01(), rng.open01()]);
        let (cx, cy) = (
            ((p[0] * g as f64) as usize).min(g - 1),
            ((p[1] * g as f64) as usize).min(g - 1),
        );
        let r = reach(d);
        let mut ok = grid[cy * g + cx] == u32::MAX;
        'scan: for dy in -r..=r {
            for dx in -r..=r {
                if !ok {
                    break 'scan;
                }
                let x = (cx as isize + dx).rem_euclid(g as isize) as usize;
                let y = (cy as isize + dy).rem_euclid(g as isize) as usize;
                let k = grid[y * g + x];
                if k != u32::MAX && torus_distance(pts[k as usize], p) < d {
                    ok = false;
                }
            }
        }
        if ok {
            grid[cy * g + cx] = pts.len() as u32;
            pts.push(p);
            misses = 0;
        } else {
            misses += 1;
            if misses > 64 * m {
                d *= 0.98;
                misses = 0;
            }
        }
    }
    (pts, d)
}

/// Distance on the unit torus.
pub(crate) fn torus_distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let wrap = |v: f64| {
        let v = v.abs();
        v.min(1.0 - v)
    };
    let (dx, dy) = (wrap(a[0] - b[0]), wrap(a[1] - b[1]));
    (dx * dx + dy * dy).sqrt()
}

/// SplitMix64: a small, fixed, platform-independent generator.
struct SplitMix(u64);

impl SplitMix {
    fn new(seed: u64) -> Self {
        SplitMix(seed)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in the open interval (0, 1).
    fn open01(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Uniform in `0..k`.
    fn below(&mut self, k: u64) -> u64 {
        ((self.next() as u128 * k as u128) >> 64) as u64
    }
}

impl fmt::Display for Pattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Pattern {
    type Err = crate::Error;

    fn from_str(s: &str) -> crate::Result<Self> {
        Pattern::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Pattern::ALL.iter().map(|p| p.name()).collect();
                let hint = if s.parse::<f64>().is_ok() {
                    "; a Gaussian's σ goes right after its name, e.g. gaussian0.5"
                } else {
                    ""
                };
                crate::Error::Method(format!(
                    "unknown sample pattern `{s}` (expected one of {}){hint}",
                    names.join(", ")
                ))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Which of `count` cells of a `cols × rows` grid over the pixel each point falls in.
    fn cells(points: &[[f64; 2]], cols: u32, rows: u32) -> Vec<u32> {
        let mut n = vec![0; (cols * rows) as usize];
        for p in points {
            let (i, j) = ((p[0] * cols as f64) as u32, (p[1] * rows as f64) as u32);
            n[(j * cols + i) as usize] += 1;
        }
        n
    }

    #[test]
    fn points_per_pixel_hold_exactly_the_count() {
        for p in Pattern::ALL {
            for count in [4u32, 8, 16, 32, 64] {
                let Some(points) = p.points_per_pixel(count) else {
                    // Only the patterns whose structure fixes their counts refuse.
                    let square = count.isqrt().pow(2) == count;
                    let fixed = matches!(p, Pattern::Rgss if !square)
                        || matches!(p, Pattern::Checker | Pattern::Quincunx | Pattern::Flipquad if square)
                        || p == Pattern::Fliptri;
                    assert!(fixed, "{p} refuses {count}");
                    continue;
                };
                assert_eq!(points.len(), count as usize, "{p} at {count}");
                for q in &points {
                    assert!(
                        (0.0..1.0).contains(&q[0]) && (0.0..1.0).contains(&q[1]),
                        "{p}: {q:?}"
                    );
                }
                let mut sorted = points.clone();
                sorted.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
                sorted.dedup();
                assert_eq!(
                    sorted.len(),
                    points.len(),
                    "{p} at {count}: repeated samples"
                );
                // Stratified constructions: one sample in each of their cells.
                let cols = 1u32 << count.ilog2().div_ceil(2);
                if matches!(p, Pattern::Grid | Pattern::Stratified | Pattern::Jittered) {
                    assert!(
                        cells(&points, cols, count / cols).iter().all(|&c| c == 1),
                        "{p} at {count}"
                    );
                }
                if p == Pattern::Rooks {
                    assert!(
                        cells(&points, count, 1).iter().all(|&c| c == 1),
                        "rooks columns"
                    );
                    assert!(
                        cells(&points, 1, count).iter().all(|&c| c == 1),
                        "rooks rows"
                    );
                }
            }
        }
    }

    #[test]
    fn square_counts_are_the_patterns_own_points() {
        for p in [
            Pattern::Grid,
            Pattern::Rooks,
            Pattern::Halton,
            Pattern::Poisson,
            Pattern::Rgss,
        ] {
            for n in [2, 4, 8] {
                assert_eq!(p.points_per_pixel(n * n), Some(p.points(n)), "{p} at {n}²");
            }
        }
    }
}
