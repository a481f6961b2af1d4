//! The edge table for any radial filter (Feibush, Levoy & Cook 1980) and the exact
//! per-pixel evaluation it serves.
//!
//! # The edge function
//!
//! Put the pixel centre at the origin and take a segment on a line at distance `d` from it;
//! let `φ` be the angle of a ray from the line's normal (the direction of the foot of the
//! perpendicular). Writing `M(ρ)` for the filter's radial mass (see [`super::filter`]), the
//! mass of the filter *beyond the line*, between the normal and angle `φ`, is
//!
//! ```text
//! H(d, φ) = ∫₀^φ [ M(R) − M(d / cos θ) ] dθ          (odd in φ)
//! ```
//!
//! zero for `d ≥ R` and constant for `|φ| ≥ arccos(d/R)` (rays that meet the line beyond the
//! filter), where it is half the half-plane value: `H(d, arccos(d/R)) = E(d)/2`. This is the
//! Feibush–Levoy–Cook triangle table in complementary form: the filtered triangle
//! (centre, a, b) is `(φ_b − φ_a)/2π − (H(d, φ_b) − H(d, φ_a))`; using `H` instead makes the
//! contribution of every edge farther than `R` exactly zero, so only edges within the filter
//! radius are visited. [`EdgeTable`] holds `H` on a grid in `(d/R, φ / arccos(d/R))`.
//!
//! # The value of a pixel (exact for every fill rule)
//!
//! Along each ray from the centre the fill rule's indicator is piecewise constant: it starts
//! at `in(w₀)` (the winding number `w₀` at the centre) and changes where the ray crosses a
//! segment, the winding stepping by ±1. Hence
//!
//! ```text
//! v = in(w₀) + Σ_segments Σ_angular intervals Δ · [H(d, φ_end) − H(d, φ_start)]
//! ```
//!
//! where, on each angular interval in which the set of segments a ray crosses and their order
//! along it do not change (intervals cut at every end point and every crossing of two
//! segments), `Δ = in(w after) − in(w before)` at that segment's crossing, walking out from
//! the centre. This is the integral of the filter over the set where the fill rule holds,
//! for nonzero and even-odd alike, also where the path overlaps itself within the filter (a
//! winding-weighted sum of triangles would instead give `∫ f · w`, which is the nonzero
//! value only where the winding takes two neighbouring values `{0, 1}`). The only error is
//! the table's interpolation, summed over the segments' lookups.
//!
//! **Canvas border.** Edges come clipped to the canvas, so the scene beyond it is unknown;
//! like the supersampling ground truth, a pixel whose filter reaches past the border gets
//! `∫_{inside ∩ canvas} f / ∫_{canvas} f`. The canvas sides are segments across which the
//! indicator drops to 0 for good (the canvas is convex).
//!
//! **Degeneracies.** The evaluation point is the pixel centre moved by [`NUDGE`] (≈ 3e-9
//! px, which changes no value by more than 1e-8): no input vertex or edge then lies on it in
//! practice, so no segment is seen edge-on and every side test is well conditioned. The
//! winding at that point comes from the same segments' crossings of its row.

use super::fill::SCRATCH;
use super::filter::{gauss_legendre, Radial};
use super::table::Table2;
use crate::engine::charges::Charges;
use crate::geometry::FillRule;
use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// The offset of the evaluation point from the pixel centre, px (see the module docs).
pub const NUDGE: DVec2 = DVec2::new(2.718_281_8e-9, 1.414_213_5e-9);

/// Grid size of each half of the edge table: 128 (along) × 64 (distance) `f32`, 32 KiB
/// each, 64 KiB in all.
const NV: usize = 128;
const ND: usize = 64;
/// Where the two halves meet, in `δ = d/R`.
const SPLIT: f64 = 0.5;

/// `H(d, φ)` of one radial filter on two 128 × 64 grids (see the module documentation).
///
/// Both halves are indexed by `δ = d/R` and `v = t / √(R² − d²)`, the along-line position
/// `t = d·tan φ` over the half chord (beyond the chord, `v > 1`, `H` is constant):
///
/// - for `δ < ½` the grid holds the filtered right triangle (centre, foot of the
///   perpendicular, point `t`), `G(d, t) = ∫₀^φ M(d / cos θ) dθ` — the Feibush–Levoy–Cook
///   triangle — and `H = φ·M(R) − G`: `G` is smooth where `H` has a transition of width `~d`
///   near `t = 0` (the exact `φ·M(R)` carries it);
/// - for `δ ≥ ½` it holds `H` itself, which is small and smooth there, where `φ·M(R)` and
///   `G` would both vary like `√(1 − δ)` and cancel.
#[derive(Clone, Debug)]
pub struct EdgeTable {
    radius: f64,
    /// `M(R)`, the mass per radian (1/2π).
    per_radian: f64,
    /// `G` at `(v, δ)`, `δ ∈ [0, ½]`.
    near: Table2,
    /// `H` at `(v, δ)`, `δ ∈ [½, 1]`.
    far: Table2,
}

impl EdgeTable {
    /// Build the table of `filter` (16-point Gauss–Legendre between grid nodes).
    pub fn new(filter: Radial) -> Self {
        let r = filter.radius();
        let per_radian = filter.radial_mass(r);
        // Cumulative G along one row, at the nodes `vs`.
        let triangle = |delta: f64, vs: &[f64], out: &mut [f64]| {
            let d = delta * r;
            let half = (1.0 - delta * delta).max(0.0).sqrt();
            let (mut acc, mut prev) = (0.0, 0.0);
            for (o, &v) in out.iter_mut().zip(vs) {
                let phi = (v * half).atan2(delta);
                // M(d / cos θ): the mass within the triangle along the ray at θ.
                acc += gauss_legendre(prev, phi, |t| filter.radial_mass(d / t.cos()));
                *o = acc;
                prev = phi;
            }
        };
        let near = Table2::new((0.0, 1.0, NV), (0.0, SPLIT, ND), triangle);
        let far = Table2::new((0.0, 1.0, NV), (SPLIT, 1.0, ND), |delta, vs, out| {
            let d = delta * r;
            let half = (1.0 - delta * delta).max(0.0).sqrt();
            let (mut acc, mut prev) = (0.0, 0.0);
            for (o, &v) in out.iter_mut().zip(vs) {
                let phi = (v * half).atan2(delta);
                // M(R) − M(d / cos θ): the mass beyond the line along the ray at θ.
                acc += gauss_legendre(prev, phi, |t| per_radian - filter.radial_mass(d / t.cos()));
                *o = acc;
                prev = phi;
            }
        });
        EdgeTable {
            radius: r,
            per_radian,
            near,
            far,
        }
    }

    /// The filter radius `R`, px.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// `H(d, φ)` for `d ≥ 0`, `|φ| < π/2`: the filter mass beyond the line at distance `d`,
    /// between its normal and the ray at angle `φ` (negative for negative `φ`).
    #[inline]
    pub fn beyond(&self, d: f64, phi: f64) -> f64 {
        let delta = d / self.radius;
        if delta >= 1.0 {
            return 0.0;
        }
        let half = (1.0 - delta * delta).sqrt();
        let top = half.atan2(delta);
        // Angle and along-line position over the half chord, saturated beyond the chord.
        let a = phi.abs().min(top);
        let v = if a >= top {
            1.0
        } else {
            (delta * a.tan() / half).min(1.0)
        };
        let h = if delta < SPLIT {
            a * self.per_radian - self.near.at(v, delta)
        } else {
            self.far.at(v, delta)
        };
        h.copysign(phi)
    }

    /// `H` at the point `t` along the line (px, measured from the foot of the
    /// perpendicular in the direction of increasing angle): `beyond(d, atan2(t, d))`, the
    /// grid index `v = t / √(R² − d²)` read without trigonometry.
    #[inline]
    pub fn beyond_along(&self, d: f64, t: f64) -> f64 {
        let delta = d / self.radius;
        if delta >= 1.0 {
            return 0.0;
        }
        let half = self.radius * (1.0 - delta * delta).sqrt();
        let a = t.abs().min(half);
        let v = a / half;
        let h = if delta < SPLIT {
            atan2_pos(a, d) * self.per_radian - self.near.at(v, delta)
        } else {
            self.far.at(v, delta)
        };
        h.copysign(t)
    }

    /// `∫ f` over the convex polygon `poly` (either orientation, coordinates relative to
    /// the evaluation point, which must not lie on its boundary): the winding number at
    /// the point plus, for every edge, the mass beyond it over the edge's angular extent,
    /// `Σₑ σₑ |H(dₑ, t_b) − H(dₑ, t_a)|` with `σₑ = −1` where walking away from the point
    /// leaves the polygon across `e` and `+1` where it enters (Feibush, Levoy & Cook 1980;
    /// a ray meets a convex polygon in one interval, so winding and indicator agree).
    /// The error is the table's, two lookups per edge within the radius.
    pub fn convex(&self, poly: &[DVec2]) -> f64 {
        let n = poly.len();
        let area2: f64 = (0..n).map(|k| poly[k].perp_dot(poly[(k + 1) % n])).sum();
        if area2 == 0.0 {
            return 0.0;
        }
        let (mut inside, mut beyond) = (true, 0.0);
        for k in 0..n {
            let (p0, p1) = (poly[k], poly[(k + 1) % n]);
            let e = p1 - p0;
            // The point on the polygon's side of e: cross(e, 0 − p0) has the area's sign.
            let left = (e.perp_dot(-p0) * area2) > 0.0;
            inside &= left;
            let len = e.length();
            if len == 0.0 {
                continue;
            }
            let u = e / len;
            let d = u.perp_dot(p0).abs();
            if d >= self.radius {
                continue;
            }
            let dh = (self.beyond_along(d, p1.dot(u)) - self.beyond_along(d, p0.dot(u))).abs();
            beyond += if left { -dh } else { dh };
        }
        inside as u32 as f64 + beyond
    }

    /// Size in bytes (both halves).
    pub fn bytes(&self) -> usize {
        self.near.bytes() + self.far.bytes()
    }
}

/// The convex polygon `poly` clipped to the sides of the canvas `[0, w] × [0, h]` that come
/// within `r` of `c` (Sutherland–Hodgman; a quadrilateral gains at most one vertex per
/// side), into `out`, relative to `c`; its vertex count.
pub fn clip_to_canvas(
    poly: &[DVec2; 4],
    c: DVec2,
    (w, h, r): (f64, f64, f64),
    out: &mut [DVec2; 8],
) -> usize {
    let mut a = [DVec2::ZERO; 8];
    for (o, p) in a.iter_mut().zip(poly) {
        *o = *p - c;
    }
    let mut n = 4;
    // Sides as (normal, offset) in coordinates relative to c: inside where p·normal ≤ k.
    let sides = [
        (c.x - r < 0.0, DVec2::NEG_X, c.x),
        (c.x + r > w, DVec2::X, w - c.x),
        (c.y - r < 0.0, DVec2::NEG_Y, c.y),
        (c.y + r > h, DVec2::Y, h - c.y),
    ];
    for (near, normal, k) in sides {
        if !near || n == 0 {
            continue;
        }
        let mut m = 0;
        for i in 0..n {
            let (p, q) = (a[i], a[(i + 1) % n]);
            let (dp, dq) = (p.dot(normal) - k, q.dot(normal) - k);
            if dp <= 0.0 {
                out[m] = p;
                m += 1;
            }
            if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
                out[m] = p + (q - p) * (dp / (dp - dq));
                m += 1;
            }
        }
        a[..m].copy_from_slice(&out[..m]);
        n = m;
    }
    out[..n].copy_from_slice(&a[..n]);
    n
}

/// `atan2(y, x)` for `y, x ≥ 0` (not both 0), error below 2e-8 rad: the range is folded
/// to `|z| ≤ tan(π/8)` by `atan z = π/4 + atan((z − 1)/(z + 1))` and the Taylor series is
/// cut after `z¹⁵/15` (alternating: the error is below `tan(π/8)¹⁷/17 = 1.9e-8`).
#[inline]
pub fn atan2_pos(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let (lo, hi, flip) = if y <= x { (y, x, false) } else { (x, y, true) };
    let z = lo / hi;
    let (z, base) = if z > 0.414_213_562_373_095_1 {
        ((z - 1.0) / (z + 1.0), FRAC_PI_4)
    } else {
        (z, 0.0)
    };
    let z2 = z * z;
    // z − z³/3 + z⁵/5 − … − z¹⁵/15, by Horner in z².
    let mut p = -1.0 / 15.0;
    for k in [13.0, 11.0, 9.0, 7.0, 5.0, 3.0] {
        p = p * z2 + if k % 4.0 == 1.0 { 1.0 / k } else { -1.0 / k };
    }
    let a = base + z * (1.0 + z2 * p);
    if flip {
        FRAC_PI_2 - a
    } else {
        a
    }
}

/// One segment as seen from the evaluation point (local coordinates).
#[derive(Clone, Copy, Debug)]
struct Seen {
    a: DVec2,
    b: DVec2,
    /// Distance of its line.
    d: f64,
    /// Angle of the line's normal (towards the line).
    normal: f64,
    /// The angles from the normal of its two ends, `phi_a < phi_b`.
    phi_a: f64,
    phi_b: f64,
    /// The winding step of crossing it walking away from the centre; 0 for a canvas side.
    step: i32,
}

/// `x` wrapped into `(−π, π]`.
#[inline]
fn wrap(x: f64) -> f64 {
    let y = x.rem_euclid(TAU);
    if y > PI {
        y - TAU
    } else {
        y
    }
}

/// Scratch for the evaluation of one pixel (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct PixelSweep {
    seen: Vec<Seen>,
    events: Vec<f64>,
    crossed: Vec<(f64, u32)>,
    pub(super) charges: Charges,
}

impl PixelSweep {
    /// Forget the segments of the last pixel.
    pub fn clear(&mut self) {
        self.seen.clear();
    }

    /// Add the oriented segment `p0 → p1` (local coordinates: relative to the evaluation
    /// point) if it comes within the filter radius `r`; `side` marks a canvas side.
    pub fn add(&mut self, p0: DVec2, p1: DVec2, r: f64, side: bool) {
        let e = p1 - p0;
        let len2 = e.length_squared();
        if len2 == 0.0 || !len2.is_finite() {
            return;
        }
        // Nearest point of the segment to the origin.
        let t = (-p0.dot(e) / len2).clamp(0.0, 1.0);
        if (p0 + t * e).length_squared() >= r * r {
            return;
        }
        let u = e / len2.sqrt();
        // Crossing from the side with cross(e, p − p0) > 0 to the other adds +1 to the
        // winding (y down, winding counted along the ray to the left).
        let cross = e.x * -p0.y - e.y * -p0.x;
        let mut n = DVec2::new(-u.y, u.x);
        if n.dot(p0) < 0.0 {
            n = -n;
        }
        let d = n.dot(p0).max(0.0);
        // Along-line coordinates of the ends, in the direction n rotated by +90°.
        let along = DVec2::new(-n.y, n.x);
        let (ta, tb) = (p0.dot(along), p1.dot(along));
        let (phi_a, phi_b) = (ta.atan2(d), tb.atan2(d));
        let (a, b, phi_a, phi_b) = if phi_a <= phi_b {
            (p0, p1, phi_a, phi_b)
        } else {
            (p1, p0, phi_b, phi_a)
        };
        if !self.charges.room(&mut self.seen, 1, SCRATCH) {
            return;
        }
        self.seen.push(Seen {
            a,
            b,
            d,
            normal: n.y.atan2(n.x),
            phi_a,
            phi_b,
            step: if side {
                0
            } else if cross > 0.0 {
                1
            } else {
                -1
            },
        });
    }

    /// Whether no segment was kept.
    pub fn is_empty(&self) -> bool {
        self.seen.is_empty()
    }

    /// Whether a canvas side was kept.
    pub fn has_side(&self) -> bool {
        self.seen.iter().any(|s| s.step == 0)
    }

    /// `∫ f · [fill rule holds]` over the canvas part of the filter's support, for winding
    /// `w0` at the evaluation point (which must lie on the canvas). With `rule = None` the
    /// indicator is 1 everywhere: the filter's mass on the canvas.
    pub fn integral(&mut self, table: &EdgeTable, w0: i32, rule: Option<FillRule>) -> f64 {
        let inside = |w: i32| match rule {
            Some(rule) => rule.inside(w) as i32,
            None => 1,
        };
        let base = inside(w0) as f64;
        let seen = &self.seen;
        if seen.is_empty() {
            return base;
        }
        // One segment alone: one interval, Δ from the winding on either side.
        if seen.len() == 1 {
            let s = &seen[0];
            let delta = if s.step == 0 {
                -inside(w0)
            } else {
                inside(w0 + s.step) - inside(w0)
            };
            let h = table.beyond(s.d, s.phi_b) - table.beyond(s.d, s.phi_a);
            return base + delta as f64 * h;
        }
        // Event angles: every end, and every crossing of two segments.
        let events = &mut self.events;
        events.clear();
        self.crossed.clear();
        if !self.charges.room(events, 2 * seen.len(), SCRATCH)
            || !self.charges.room(&mut self.crossed, seen.len(), SCRATCH)
        {
            return base;
        }
        for s in seen {
            events.push(wrap(s.normal + s.phi_a));
            events.push(wrap(s.normal + s.phi_b));
        }
        for i in 0..seen.len() {
            for j in i + 1..seen.len() {
                if let Some(p) = crossing(seen[i].a, seen[i].b, seen[j].a, seen[j].b) {
                    if !self.charges.room(events, 1, SCRATCH) {
                        return base;
                    }
                    events.push(p.y.atan2(p.x));
                }
            }
        }
        events.sort_unstable_by(f64::total_cmp);
        events.dedup();
        let mut value = base;
        let m = events.len();
        for k in 0..m {
            let start = events[k];
            let end = if k + 1 < m {
                events[k + 1]
            } else {
                events[0] + TAU
            };
            if end <= start {
                continue;
            }
            let mid = 0.5 * (start + end);
            // The segments this interval's rays cross, by distance along the ray.
            self.crossed.clear();
            for (i, s) in seen.iter().enumerate() {
                let phi = wrap(mid - s.normal);
                if phi > s.phi_a && phi < s.phi_b {
                    self.crossed.push((s.d / phi.cos(), i as u32));
                }
            }
            // Ties (collinear segments, a side under an edge clipped onto it) give the same
            // H to both, so their order does not change the sum; sides go last.
            self.crossed.sort_unstable_by(|p, q| {
                p.0.total_cmp(&q.0)
                    .then((seen[p.1 as usize].step == 0).cmp(&(seen[q.1 as usize].step == 0)))
            });
            let (mut w, mut now) = (w0, inside(w0));
            for &(_, i) in &self.crossed {
                let s = &seen[i as usize];
                let next = if s.step == 0 {
                    0
                } else {
                    w += s.step;
                    inside(w)
                };
                let delta = next - now;
                now = next;
                if delta != 0 {
                    // H over this interval, the angles clamped to the segment's own.
                    let lo = wrap(start - s.normal).clamp(s.phi_a, s.phi_b);
                    let hi = wrap(end - s.normal).clamp(s.phi_a, s.phi_b);
                    let lo = if lo > hi { s.phi_a } else { lo };
                    value += delta as f64 * (table.beyond(s.d, hi) - table.beyond(s.d, lo));
                }
                if s.step == 0 {
                    break;
                }
            }
        }
        value
    }
}

/// The crossing point of segments `a0 a1` and `b0 b1`, if they cross at one point.
fn crossing(a0: DVec2, a1: DVec2, b0: DVec2, b1: DVec2) -> Option<DVec2> {
    let (ea, eb) = (a1 - a0, b1 - b0);
    let den = ea.perp_dot(eb);
    if den == 0.0 {
        return None;
    }
    let t = (b0 - a0).perp_dot(eb) / den;
    let s = (b0 - a0).perp_dot(ea) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s)).then(|| a0 + t * ea)
}

#[cfg(test)]
mod tests {
    use super::super::filter::cone_half_plane;
    use super::*;

    #[test]
    fn edge_table_limits_and_error() {
        let t = EdgeTable::new(Radial::Cone);
        assert!(t.bytes() <= 64 * 1024);
        // Half of the half-plane value at the saturation angle, for every distance.
        let mut worst: f64 = 0.0;
        for i in 0..=400 {
            let d = i as f64 / 400.0;
            let h = t.beyond(d, std::f64::consts::FRAC_PI_2 - 1e-12);
            worst = worst.max((2.0 * h - cone_half_plane(d)).abs());
        }
        assert!(worst < 2e-5, "half-plane from the edge table: {worst}");
        // At d = 0 the line passes through the centre: H = φ/2π.
        assert!((t.beyond(0.0, 0.7) - 0.7 / TAU).abs() < 1e-6);
        assert_eq!(t.beyond(1.0, 0.3), 0.0);
    }

    #[test]
    fn edge_table_max_error_against_quadrature() {
        // H at off-grid points against a fine quadrature of its definition.
        for filter in [Radial::Cone, Radial::Gaussian { sigma: 0.5 }] {
            let t = EdgeTable::new(filter);
            let r = filter.radius();
            let total = filter.radial_mass(r);
            let mut worst: f64 = 0.0;
            for i in 0..97 {
                let d = r * (i as f64 + 0.37) / 97.0;
                let top = (d / r).acos();
                for j in 0..61 {
                    let phi = top * (j as f64 + 0.61) / 61.0;
                    let n = 64;
                    let want: f64 = (0..n)
                        .map(|k| {
                            let (a, b) =
                                (phi * k as f64 / n as f64, phi * (k + 1) as f64 / n as f64);
                            gauss_legendre(a, b, |x| total - filter.radial_mass(d / x.cos()))
                        })
                        .sum();
                    worst = worst.max((t.beyond(d, phi) - want).abs());
                }
            }
            eprintln!("{filter:?}: edge table max error {worst:.2e}");
            assert!(worst < 2.5e-5, "{filter:?}: edge table error {worst}");
        }
    }

    #[test]
    fn atan2_pos_within_its_bound() {
        let mut worst: f64 = 0.0;
        for i in 0..=2000 {
            let phi = std::f64::consts::FRAC_PI_2 * i as f64 / 2000.0;
            for r in [1e-9, 0.3, 1.0, 7.0] {
                let (y, x) = (r * phi.sin(), r * phi.cos());
                worst = worst.max((atan2_pos(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 2e-8, "atan2_pos error {worst}");
        assert_eq!(atan2_pos(0.0, 1.0), 0.0);
        assert!((atan2_pos(1.0, 0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn square_and_overlap() {
        let t = EdgeTable::new(Radial::Cone);
        let mut s = PixelSweep::default();
        // A 10 px square around the centre, clockwise and twice over: nonzero gives 1,
        // even-odd 0, and each edge is far enough that nothing is kept.
        let sq = [(-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)];
        for k in 0..4 {
            let (p, q) = (sq[k], sq[(k + 1) % 4]);
            s.add(DVec2::from(p), DVec2::from(q), 1.0, false);
        }
        assert!(s.is_empty());
        // A half-plane edge through x = 0.25, inside to the left (winding 1 at the centre).
        s.clear();
        s.add(DVec2::new(0.25, 5.0), DVec2::new(0.25, -5.0), 1.0, false);
        let v = s.integral(&t, 1, Some(FillRule::NonZero));
        assert!((v - (1.0 - cone_half_plane(0.25))).abs() < 2e-5, "{v}");
        // The same edge twice over (winding 2 left of it, 0 right): nonzero still 1 − E;
        // even-odd keeps neither side.
        s.add(DVec2::new(0.25, 5.0), DVec2::new(0.25, -5.0), 1.0, false);
        let v = s.integral(&t, 2, Some(FillRule::NonZero));
        assert!((v - (1.0 - cone_half_plane(0.25))).abs() < 2e-5, "{v}");
        let v = s.integral(&t, 2, Some(FillRule::EvenOdd));
        assert!(v.abs() < 1e-12, "{v}");
    }
}
