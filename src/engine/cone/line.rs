//! Lines (Gupta & Sproull 1981) and rectangles: the filtered value of a band by its
//! perpendicular distance, with a second index along it near the ends.
//!
//! In the frame of a line of width `w` (`s` along it from `p0`, `t` across, px), a pixel
//! centre at `(s, t)` sees the butt-capped line `[0, L] × [−w/2, w/2]`. Far from the ends
//! (`R ≤ s ≤ L − R`) its value depends on `t` alone, Gupta and Sproull's table:
//!
//! ```text
//! I(t) = P(−w/2 − t) − P(w/2 − t),     P(y) = mass of the half-plane { v ≥ y } = E(y)
//! ```
//!
//! (`E` of DESIGN 3.4, `E(−y) = 1 − E(y)`; `I(0) = 0.7799` for `w = 1`), a 1-D table of `P`
//! for every width. Near the ends the second index is the position along the line: the
//! *corner table* `C(x, y)`, the filter's mass in the quadrant `{u ≥ x, v ≥ y}`, gives any
//! rectangle `[x₀, x₁] × [y₀, y₁]` (relative to the centre) by inclusion–exclusion,
//!
//! ```text
//! C(x₀, y₀) − C(x₁, y₀) − C(x₀, y₁) + C(x₁, y₁),
//! ```
//!
//! so butt caps (`s ∈ [0, L]`), square caps (`s ∈ [−w/2, L + w/2]`) and axis-aligned
//! rectangles ([`crate::geometry::Primitive::Rect`]) come from the same two tables. Round
//! caps add the outer half-discs, disjoint from the body: where a pixel's filter reaches
//! one, its mass is a 1-D integral of the cone's closed-form chords ([`cone_half_disc`]; a
//! half-disc has three parameters, too many for a table within budget), or the disc
//! table's value where the filter lies wholly beyond the cap's diameter
//! ([`cap_half_disc`]). Pixels whose filter reaches past the canvas border get the integral
//! over shape ∩ canvas divided by the filter's mass on the canvas, as in [`super::edge`]:
//! the body clipped to the canvas is a convex polygon, summed edge by edge from the edge
//! table ([`EdgeTable::convex`]); where the filter also reaches a round cap, the capsule ∩
//! canvas is integrated by [`super::rays`] (the capsule is convex: every ray meets it in
//! one interval). Cone only: the tables are built for radius 1.

use super::disc::{DiscTable, MIN_TABLE_RADIUS};
use super::edge::{clip_to_canvas, EdgeTable, NUDGE};
#[cfg(test)]
use super::filter::GL16;
use super::filter::{cone_half_plane, gauss_legendre, Radial, GL8};
use super::rays::{self, hull, meet, ray_disc, ray_slab, EMPTY};
use super::table::{Table1, Table2};
use crate::coverage::{Cell, Coverage, Span};
use glam::DVec2;
use std::f64::consts::PI;

/// Entries of the half-plane table `P(y)`, `y ∈ [−1, 1]` (8 KiB).
const NP: usize = 2048;
/// Grid size of the corner table in each direction: 128 × 128 `f32` = 64 KiB.
const NC: usize = 128;

/// `∫₀^v (1 − √(a² + s²)) ds = v − (v√(a² + v²) + a² asinh(v/|a|)) / 2`, with
/// `asinh(v/|a|) = ± ln((|v| + √(a² + v²)) / |a|)` (odd in `v`; the form without
/// cancellation for either sign).
#[inline]
fn cone_chord_primitive(a: f64, v: f64) -> f64 {
    let a = a.abs();
    let root = (a * a + v * v).sqrt();
    let log = if a == 0.0 {
        0.0
    } else {
        a * a * ((v.abs() + root) / a).ln().copysign(v)
    };
    v - 0.5 * (v * root + log)
}

/// `∫_{v₀}^{v₁} (1 − √(a² + s²)) ds`, the difference of [`cone_chord_primitive`] at the two
/// ends with one logarithm: `asinh(v₁/|a|) − asinh(v₀/|a|) = ln(g(v₁) / g(v₀))` with
/// `g(v) = v + √(a² + v²)`, taken as `a² / (√(a² + v²) − v)` for `v < 0` (no cancellation).
/// Below `|a| = 1e-150` the `a²` term (< 1e-297) is dropped.
#[inline]
fn cone_chord_between(a: f64, v0: f64, v1: f64) -> f64 {
    let a2 = a * a;
    let (r0, r1) = ((a2 + v0 * v0).sqrt(), (a2 + v1 * v1).sqrt());
    let g = |v: f64, r: f64| if v >= 0.0 { v + r } else { a2 / (r - v) };
    let log = if a.abs() < 1e-150 {
        0.0
    } else {
        a2 * (g(v1, r1) / g(v0, r0)).ln()
    };
    (v1 - v0) - 0.5 * (v1 * r1 - v0 * r0 + log)
}

/// The cone's mass on the vertical chord `u = a`, `v ∈ [y, √(1 − a²)]`.
fn cone_chord(a: f64, y: f64) -> f64 {
    let top = (1.0 - a * a).max(0.0).sqrt();
    let y = y.max(-top);
    if y >= top {
        return 0.0;
    }
    3.0 / PI * (cone_chord_primitive(a, top) - cone_chord_primitive(a, y))
}

/// The cone's mass in the quadrant `{u ≥ x, v ≥ y}`, by quadrature of the closed-form
/// chords (to check the corner table).
#[cfg(test)]
pub fn cone_quadrant(x: f64, y: f64) -> f64 {
    let x = x.clamp(-1.0, 1.0);
    let mut cuts = vec![x, 1.0, 0.0];
    if y.abs() < 1.0 {
        let k = (1.0 - y * y).sqrt();
        cuts.extend([k, -k]);
    }
    cuts.retain(|c| *c >= x && *c <= 1.0);
    cuts.sort_unstable_by(f64::total_cmp);
    cuts.dedup();
    let mut total = 0.0;
    for w in cuts.windows(2) {
        // Four pieces per interval keep the square-root ends at the circle accurate.
        let n = 8;
        for k in 0..n {
            let a = w[0] + (w[1] - w[0]) * k as f64 / n as f64;
            let b = w[0] + (w[1] - w[0]) * (k + 1) as f64 / n as f64;
            total += gauss_legendre(a, b, |u| cone_chord(u, y));
        }
    }
    total
}

/// The cone's mass on the outer half of a round cap: the half-disc `{(a, b) : a ≥ 0,
/// a² + b² ≤ h²}` of a cap of radius `h`, seen from a pixel centre at `(sc, tc)` in the cap's
/// frame (`a` outwards along the line from the cap's centre).
///
/// `∫_{a} ∫_{b} f = ∫ chord(a) da`, the chord of the cone along `a = const` in closed form
/// ([`cone_chord_primitive`], clipped to the cap and the filter's unit circle); the outer
/// integral by the Gauss–Legendre rule `nodes` (its positive nodes and their weights, as
/// [`super::filter::GL16`]) on the pieces between its kinks (the crossings of the cap's
/// circle with the filter's, the line through the centre), after
/// `a = a₀ + (a₁ − a₀)(3τ² − 2τ³)` to smooth the square-root ends.
pub fn cone_half_disc(sc: f64, tc: f64, h: f64, nodes: &[(f64, f64)]) -> f64 {
    let (lo, hi) = ((sc - 1.0).max(0.0), (sc + 1.0).min(h));
    // Nothing when the filter's disc misses the cap's strip or its disc.
    if lo >= hi || sc * sc + tc * tc >= (h + 1.0) * (h + 1.0) {
        return 0.0;
    }
    // The cone's kink (the line a = sc through the centre) is a cut too.
    let mut cuts = [lo, hi, hi, hi, sc.clamp(lo, hi)];
    let d = (sc * sc + tc * tc).sqrt();
    if d > (h - 1.0).abs() && d < h + 1.0 && d > 0.0 {
        // The two crossings of the circles: a-coordinates of m·e ± k·e⊥.
        let m = (d * d + h * h - 1.0) / (2.0 * d);
        let k = (h * h - m * m).max(0.0).sqrt();
        let (ex, ey) = (sc / d, tc / d);
        cuts[2] = (m * ex - k * ey).clamp(lo, hi);
        cuts[3] = (m * ex + k * ey).clamp(lo, hi);
    }
    cuts.sort_unstable_by(f64::total_cmp);
    let chord = |a: f64| {
        let (half_cap, x) = ((h * h - a * a).max(0.0).sqrt(), a - sc);
        let half_filter = (1.0 - x * x).max(0.0).sqrt();
        let (b0, b1) = (
            (-half_cap).max(tc - half_filter),
            half_cap.min(tc + half_filter),
        );
        if b0 >= b1 {
            0.0
        } else {
            3.0 / PI * cone_chord_between(x, b0 - tc, b1 - tc)
        }
    };
    let mut total = 0.0;
    for w in cuts.windows(2) {
        let (a0, len) = (w[0], w[1] - w[0]);
        if len <= 0.0 {
            continue;
        }
        for &(x, wt) in nodes {
            for tau in [0.5 - 0.5 * x, 0.5 + 0.5 * x] {
                let a = a0 + len * tau * tau * (3.0 - 2.0 * tau);
                total += 0.5 * wt * 6.0 * len * tau * (1.0 - tau) * chord(a);
            }
        }
    }
    total
}

/// [`cone_half_disc`] as lines draw it: where the filter lies wholly beyond the cap's
/// diameter (`sc ≥ 1`) the half-disc is the whole disc, from the disc table (radii ≥ 1 px,
/// error 6.3e-5); elsewhere the chords by 8-point Gauss–Legendre (3.4e-5 from 16
/// points) ([`tests::cap_half_disc_against_16_points`]).
#[inline]
pub fn cap_half_disc(disc: &DiscTable, sc: f64, tc: f64, h: f64) -> f64 {
    if sc <= -1.0 {
        return 0.0;
    }
    if sc >= 1.0 && h >= MIN_TABLE_RADIUS {
        return disc.table((sc * sc + tc * tc).sqrt() - h, DiscTable::g(h));
    }
    cone_half_disc(sc, tc, h, &GL8)
}

/// The line tables of the cone (see the module documentation).
#[derive(Clone, Debug)]
pub struct LineTables {
    half_plane: Table1,
    corner: Table2,
}

impl Default for LineTables {
    fn default() -> Self {
        Self::new()
    }
}

impl LineTables {
    /// Build both tables.
    pub fn new() -> Self {
        LineTables {
            half_plane: Table1::new(-1.0, 1.0, NP, cone_half_plane),
            corner: Table2::new((-1.0, 1.0, NC), (-1.0, 1.0, NC), |y, xs, out| {
                // C(x_i, y) = C(x_{i+1}, y) + ∫_{x_i}^{x_{i+1}} chord(u, y) du, from the right;
                // the chord's kinks (u = ±√(1 − y²), 0) split the grid intervals they fall in.
                let k = (1.0 - y * y).max(0.0).sqrt();
                let n = xs.len();
                out[n - 1] = 0.0;
                for i in (0..n - 1).rev() {
                    let (a, b) = (xs[i], xs[i + 1]);
                    let mut cuts = vec![a, b];
                    cuts.extend([-k, 0.0, k].into_iter().filter(|c| *c > a && *c < b));
                    cuts.sort_unstable_by(f64::total_cmp);
                    let piece: f64 = cuts
                        .windows(2)
                        .map(|w| gauss_legendre(w[0], w[1], |u| cone_chord(u, y)))
                        .sum();
                    out[i] = out[i + 1] + piece;
                }
            }),
        }
    }

    /// `P(y)`, the mass of the half-plane `{v ≥ y}`.
    #[inline]
    pub fn half_plane(&self, y: f64) -> f64 {
        if y >= 1.0 {
            0.0
        } else if y <= -1.0 {
            1.0
        } else {
            self.half_plane.at(y)
        }
    }

    /// The mass of the rectangle `[x0, x1] × [y0, y1]` relative to the centre.
    #[inline]
    pub fn rect(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
        if x0 <= -1.0 && x1 >= 1.0 {
            // Gupta–Sproull: the band across the whole filter (the common case, first; the
            // half-plane table saturates to 0 and 1 beyond ±1).
            return if y0 < y1 {
                self.half_plane(y0) - self.half_plane(y1)
            } else {
                0.0
            };
        }
        if x0 >= 1.0 || x1 <= -1.0 || y0 >= 1.0 || y1 <= -1.0 || x0 >= x1 || y0 >= y1 {
            return 0.0;
        }
        if y0 <= -1.0 && y1 >= 1.0 {
            return self.half_plane(x0) - self.half_plane(x1);
        }
        // C(x, y): 0 beyond the filter in either direction, the half-plane table where the
        // quadrant holds the filter's whole extent in one direction, the corner table
        // otherwise (a butt end of a thin line reads it twice, not four times).
        let c = |x: f64, y: f64| {
            if x >= 1.0 || y >= 1.0 {
                0.0
            } else if x <= -1.0 {
                self.half_plane(y)
            } else if y <= -1.0 {
                self.half_plane(x)
            } else {
                self.corner.at(x, y)
            }
        };
        c(x0, y0) - c(x1, y0) - c(x0, y1) + c(x1, y1)
    }

    /// The cone's mass on the canvas `[0, w] × [0, h]` around the centre `c` (the
    /// denominator at the border): the rectangle, from the half-plane table along a side
    /// and the corner table near a corner.
    #[inline]
    pub fn canvas_mass(&self, c: DVec2, w: f64, h: f64) -> f64 {
        self.rect(-c.x, w - c.x, -c.y, h - c.y)
    }

    /// Sizes in bytes of the half-plane and corner tables.
    pub fn bytes(&self) -> (usize, usize) {
        (self.half_plane.bytes(), self.corner.bytes())
    }
}

/// An oriented band `{o + s·u + t·n : s ∈ [s0, s1], t ∈ [t0, t1]}` (`u ⟂ n` unit vectors),
/// with, for round caps, discs of radius `(t1 − t0)/2` centred on its mid-line at
/// `s = 0` and `s = len`.
#[derive(Clone, Copy, Debug)]
pub struct Band {
    /// Origin of the frame.
    pub o: DVec2,
    /// Unit vector along.
    pub u: DVec2,
    /// Unit vector across.
    pub n: DVec2,
    /// Extent along.
    pub s: (f64, f64),
    /// Extent across.
    pub t: (f64, f64),
    /// Round caps at `s = 0` and `s = len`.
    pub round: bool,
    /// Length of the centre segment (for the caps).
    pub len: f64,
}

impl Band {
    fn caps(&self) -> [(DVec2, f64); 2] {
        let h = 0.5 * (self.t.1 - self.t.0);
        let mid = self.o + 0.5 * (self.t.0 + self.t.1) * self.n;
        [(mid, h), (mid + self.len * self.u, h)]
    }

    /// Extent along including the caps.
    fn reach_s(&self) -> (f64, f64) {
        if self.round {
            let h = 0.5 * (self.t.1 - self.t.0);
            (self.s.0.min(-h), self.s.1.max(self.len + h))
        } else {
            self.s
        }
    }

    /// The ray intervals of the band (with its caps).
    #[inline]
    fn ray(&self, c: DVec2, d: DVec2) -> rays::Interval {
        let (ou, on) = (self.o.dot(self.u), self.o.dot(self.n));
        let body = meet(
            ray_slab(c, d, self.u, ou + self.s.0, ou + self.s.1),
            ray_slab(c, d, self.n, on + self.t.0, on + self.t.1),
        );
        if !self.round {
            return body;
        }
        let [(q0, h), (q1, _)] = self.caps();
        hull(hull(body, ray_disc(c, d, q0, h)), ray_disc(c, d, q1, h))
    }

    /// Break angles of the band (corners, caps) and of its meeting with the canvas sides.
    /// The corners of the body (without round caps), in order round it.
    fn corners(&self) -> [DVec2; 4] {
        [
            (self.s.0, self.t.0),
            (self.s.1, self.t.0),
            (self.s.1, self.t.1),
            (self.s.0, self.t.1),
        ]
        .map(|(s, t)| self.o + s * self.u + t * self.n)
    }

    fn breaks(&self, c: DVec2, canvas: Option<(f64, f64)>, out: &mut Vec<f64>) {
        out.clear();
        let corners = self.corners();
        // Corners beyond the filter's radius are no breaks (rays are clamped there).
        out.extend(
            corners
                .iter()
                .filter(|&&p| (p - c).length_squared() < 1.0)
                .map(|&p| rays::angle(c, p)),
        );
        for i in 0..4 {
            rays::chord_breaks(c, corners[i], corners[(i + 1) % 4], 1.0, out);
        }
        let caps = self.caps();
        if self.round {
            for (q, h) in caps {
                rays::circle_breaks(c, q, h, 1.0, out);
            }
        }
        let Some((w, h)) = canvas else {
            return;
        };
        rays::canvas_breaks(c, w, h, 1.0, out);
        let sides = [
            (DVec2::X, 0.0),
            (DVec2::X, w),
            (DVec2::Y, 0.0),
            (DVec2::Y, h),
        ];
        for (n, k) in sides {
            if self.round {
                rays::line_breaks(c, (n, k), &caps, 1.0, out);
            }
            for i in 0..4 {
                let (a, b) = (corners[i], corners[(i + 1) % 4]);
                let (da, db) = (a.dot(n) - k, b.dot(n) - k);
                if (da < 0.0) != (db < 0.0) {
                    let p = a + (b - a) * (da / (da - db));
                    if (p - c).length_squared() < 1.0 {
                        out.push(rays::angle(c, p));
                    }
                }
            }
        }
    }

    /// `∫ f` over the band (with its caps) clipped to the canvas `[0, w] × [0, h]`, around
    /// `c`, by polar quadrature.
    fn on_canvas(&self, c: DVec2, (w, h): (f64, f64), breaks: &mut Vec<f64>) -> f64 {
        self.breaks(c, Some((w, h)), breaks);
        rays::integrate(Radial::Cone, breaks, |d| {
            [meet(self.ray(c, d), rays::canvas_ray(c, d, w, h)), EMPTY]
        })
    }

    /// Draw the band into `out` for `rows` of a `width × height` canvas.
    pub fn draw(
        &self,
        (tables, disc, edge): (&LineTables, &DiscTable, &EdgeTable),
        width: u32,
        height: u32,
        rows: std::ops::Range<u32>,
        breaks: &mut Vec<f64>,
        out: &mut Coverage,
    ) {
        let r = 1.0;
        let (sr, t) = (self.reach_s(), self.t);
        // Pixel rows the band's reach meets: the box of the expanded corners.
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in [sr.0 - r, sr.1 + r] {
            for tt in [t.0 - r, t.1 + r] {
                let y = self.o.y + s * self.u.y + tt * self.n.y;
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return;
        }
        let first = ((lo - 0.5).floor().max(0.0) as u32).max(rows.start);
        let last = ((hi + 0.5).ceil().max(0.0) as u32)
            .min(height)
            .min(rows.end);
        let (w, h) = (width as f64, height as f64);
        for y in first..last {
            let yc = y as f64 + 0.5;
            // Centres x of this row inside the expanded band, and inside the shrunk body.
            let outer = self.row_range(yc, (sr.0 - r, sr.1 + r), (t.0 - r, t.1 + r));
            let Some((xa, xb)) = outer else { continue };
            let ca = (xa - 0.5).ceil().max(0.0) as i64;
            let cb = ((xb - 0.5).floor() as i64).min(width as i64 - 1);
            if ca > cb {
                continue;
            }
            let inner = self
                .row_range(yc, (self.s.0 + r, self.s.1 - r), (t.0 + r, t.1 - r))
                .map(|(a, b)| ((a - 0.5).ceil() as i64, (b - 0.5).floor() as i64))
                .filter(|(a, b)| a <= b);
            let mut x = ca;
            while x <= cb {
                if let Some((ia, ib)) = inner {
                    if x >= ia && x <= ib {
                        let end = ib.min(cb);
                        out.spans.push(Span {
                            x0: x as u32,
                            x1: end as u32 + 1,
                            y,
                            value: 1.0,
                        });
                        x = end + 1;
                        continue;
                    }
                }
                let c = DVec2::new(x as f64 + 0.5, yc);
                let border = c.x - r < 0.0 || c.x + r > w || c.y - r < 0.0 || c.y + r > h;
                let rel = c - self.o;
                let (s, tt) = (rel.dot(self.u), rel.dot(self.n));
                // Whether the filter reaches a round cap.
                let caps = self.round && (s - r < 0.0 || s + r > self.len);
                let v = if border && !caps {
                    // The body clipped to the canvas, a convex polygon, by the edge table.
                    let mut clipped = [DVec2::ZERO; 8];
                    let m = clip_to_canvas(&self.corners(), c + NUDGE, (w, h, r), &mut clipped);
                    edge.convex(&clipped[..m]) / tables.canvas_mass(c, w, h)
                } else if border {
                    let num = self.on_canvas(c, (w, h), breaks);
                    num / tables.canvas_mass(c, w, h)
                } else if caps {
                    // Body from the corner table, plus the outer half-discs of the caps.
                    let hw = 0.5 * (t.1 - t.0);
                    let tm = tt - 0.5 * (t.0 + t.1);
                    tables.rect(self.s.0 - s, self.s.1 - s, t.0 - tt, t.1 - tt)
                        + cap_half_disc(disc, s - self.len, tm, hw)
                        + cap_half_disc(disc, -s, tm, hw)
                } else {
                    tables.rect(self.s.0 - s, self.s.1 - s, t.0 - tt, t.1 - tt)
                };
                if v > 0.0 {
                    out.cells.push(Cell {
                        x: x as u32,
                        y,
                        value: v.clamp(0.0, 1.0) as f32,
                    });
                }
                x += 1;
            }
        }
    }

    /// The x interval where the row `y = yc` lies in `{s ∈ sr, t ∈ tr}` of this frame.
    fn row_range(&self, yc: f64, sr: (f64, f64), tr: (f64, f64)) -> Option<(f64, f64)> {
        if sr.0 > sr.1 || tr.0 > tr.1 {
            return None;
        }
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        for (axis, (a, b)) in [(self.u, sr), (self.n, tr)] {
            // (x − o.x)·axis.x + (yc − o.y)·axis.y ∈ [a, b]
            let k = (yc - self.o.y) * axis.y - self.o.x * axis.x;
            if axis.x.abs() < 1e-300 {
                if k < a || k > b {
                    return None;
                }
                continue;
            }
            let (x0, x1) = ((a - k) / axis.x, (b - k) / axis.x);
            lo = lo.max(x0.min(x1));
            hi = hi.min(x0.max(x1));
        }
        (lo <= hi).then_some((lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn border_pixels_of_bands_against_quadrature() {
        // Lines of every cap across a side and a corner of a 20 × 16 canvas: each pixel
        // whose filter reaches past the border (the body clipped to the canvas by the edge
        // table, or polar quadrature near round caps) against polar quadrature of the band
        // clipped to the canvas, over the canvas's mass.
        let (w, h) = (20, 16);
        let (line, disc, edge) = (
            LineTables::new(),
            DiscTable::new(Radial::Cone),
            EdgeTable::new(Radial::Cone),
        );
        let (mut b, mut out) = (Vec::new(), Coverage::default());
        let (mut worst, mut seen): (f64, usize) = (0.0, 0);
        for k in 0..48 {
            let a = std::f64::consts::TAU * k as f64 / 48.0 + 0.07;
            let u = DVec2::new(a.cos(), a.sin());
            let half = [0.06, 0.2, 0.5, 1.3, 3.5][k % 5];
            let o = [
                DVec2::new(0.3, 8.2),
                DVec2::new(19.4, 15.1),
                DVec2::new(9.7, 0.8),
            ][k % 3];
            let len = [0.0, 0.7, 2.4, 9.0, 30.0][k % 5];
            for (s, round) in [
                ((0.0, len), false),
                ((-half, len + half), false),
                ((0.0, len), true),
            ] {
                let band = Band {
                    o: o - 0.5 * len * u,
                    u,
                    n: DVec2::new(-u.y, u.x),
                    s,
                    t: (-half, half),
                    round,
                    len,
                };
                out.clear();
                band.draw((&line, &disc, &edge), w, h, 0..h, &mut b, &mut out);
                let got = out.to_dense(w, h);
                for (i, &g) in got.iter().enumerate() {
                    let (x, y) = (i as u32 % w, i as u32 / w);
                    if x > 0 && y > 0 && x + 1 < w && y + 1 < h {
                        continue;
                    }
                    let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                    let (fw, fh) = (w as f64, h as f64);
                    let want = band.on_canvas(c, (fw, fh), &mut b) / line.canvas_mass(c, fw, fh);
                    worst = worst.max((g - want).abs());
                    seen += (want > 1e-3) as usize;
                }
            }
        }
        eprintln!("bands at the border ({seen} pixels): max error {worst:.2e}");
        assert!(seen > 800 && worst < 2e-4, "{seen} pixels, error {worst}");
    }

    #[test]
    fn cap_half_disc_against_16_points() {
        // The caps as lines draw them (disc table beyond the diameter, 8 points elsewhere)
        // against 16-point quadrature of the chords, over cap radii 0.05 to 24 px and
        // every centre within the filter's reach of the half-disc.
        let disc = DiscTable::new(Radial::Cone);
        let mut worst: f64 = 0.0;
        for hi in 0..40 {
            let h = 0.05 * 1.17f64.powi(hi);
            for i in 0..61 {
                let sc = -1.1 + (h + 2.2) * (i as f64 + 0.37) / 61.0;
                for j in 0..43 {
                    let tc = (h + 1.1) * (2.0 * (j as f64 + 0.19) / 43.0 - 1.0);
                    let e =
                        (cap_half_disc(&disc, sc, tc, h) - cone_half_disc(sc, tc, h, &GL16)).abs();
                    worst = worst.max(e);
                }
            }
        }
        eprintln!("round caps: max error {worst:.2e} against 16 points");
        assert!(worst < 1e-4, "round cap error {worst}");
    }

    #[test]
    fn line_tables_error_and_size() {
        let t = LineTables::new();
        let (a, b) = t.bytes();
        assert!(a <= 64 * 1024 && b <= 64 * 1024);
        let mut worst: f64 = 0.0;
        for i in 0..71 {
            for j in 0..67 {
                let x = -1.0 + 2.0 * (i as f64 + 0.31) / 71.0;
                let y = -1.0 + 2.0 * (j as f64 + 0.73) / 67.0;
                worst = worst.max((t.corner.at(x, y) - cone_quadrant(x, y)).abs());
            }
        }
        eprintln!("corner table max error {worst:.2e}");
        assert!(worst < 1e-4, "corner table error {worst}");
        let mut worst_p: f64 = 0.0;
        for i in 0..1000 {
            let y = -1.0 + 2.0 * (i as f64 + 0.5) / 1000.0;
            worst_p = worst_p.max((t.half_plane(y) - cone_half_plane(y)).abs());
        }
        eprintln!("half-plane table max error {worst_p:.2e}");
        assert!(worst_p < 1e-5, "half-plane table error {worst_p}");
        // Quadrants of the whole plane.
        assert!((cone_quadrant(-1.0, -1.0) - 1.0).abs() < 1e-8);
        assert!((cone_quadrant(0.0, 0.0) - 0.25).abs() < 1e-8);
        assert!((cone_quadrant(-1.0, 0.5) - cone_half_plane(0.5)).abs() < 1e-8);
        // Gupta–Sproull's unit line at distance 0.
        assert!((t.rect(-5.0, 5.0, -0.5, 0.5) - 0.7799).abs() < 1e-4);
    }
}
