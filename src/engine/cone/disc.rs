//! Discs and rings: a table of the filtered disc in (distance from the circle, radius).
//!
//! A disc of radius `ρ_d` seen from a pixel centre at distance `ρ` from its centre has a
//! value that depends only on `x = ρ − ρ_d` (signed distance from the circle, px) and
//! `ρ_d`: 1 for `x ≤ −R`, 0 for `x ≥ R`. [`DiscTable`] holds it for radii `ρ_d ≥ 1` on a
//! 256 × 64 grid in `(x, g)`, `g = ρ_d / (1 + ρ_d) ∈ [½, 1]`, whose last row `g = 1` is the
//! half-plane limit `E(x)` (the value's departure from it is `O(1/ρ_d)`, linear in `1 − g`
//! near `g = 1`). Entries are polar integrals with exact ray–circle intersections
//! ([`super::rays`]). A ring is the outer disc less the inner one; radii below 1 px (whose
//! few pixels are cheap) are integrated directly by [`super::rays`].

use super::filter::Radial;
use super::rays::{self, ray_disc, ray_slab, Interval, EMPTY};
use super::table::Table2;
use glam::DVec2;

/// Grid size in `x`.
const NX: usize = 256;
/// Grid size in `g`.
const NG: usize = 64;
/// The smallest radius the table covers, px; smaller discs are integrated directly.
pub const MIN_TABLE_RADIUS: f64 = 1.0;

/// The filtered disc of one radial filter (see the module documentation).
#[derive(Clone, Debug)]
pub struct DiscTable {
    filter: Radial,
    grid: Table2,
}

impl DiscTable {
    /// Build the table (256 × 64 `f32` = 64 KiB).
    pub fn new(filter: Radial) -> Self {
        let r = filter.radius();
        let g0 = MIN_TABLE_RADIUS / (1.0 + MIN_TABLE_RADIUS);
        // Both shapes are symmetric about the x axis through the evaluation point (the
        // origin): half the rays, doubled.
        let grid = Table2::new((-r, r, NX), (g0, 1.0, NG), |g, xs, out| {
            let mut breaks = Vec::new();
            for (o, &x) in out.iter_mut().zip(xs) {
                breaks.clear();
                *o = if g >= 1.0 - 1e-9 {
                    // The half-plane beyond distance x (x < 0: the centre inside).
                    let p = DVec2::new(x, 0.0);
                    rays::chord_breaks(DVec2::ZERO, p, p + DVec2::Y, r, &mut breaks);
                    rays::integrate_symmetric(filter, &mut breaks, |d| {
                        [ray_slab(DVec2::ZERO, d, DVec2::X, x, f64::INFINITY), EMPTY]
                    })
                } else {
                    let (rd, q) = (g / (1.0 - g), DVec2::new(x + g / (1.0 - g), 0.0));
                    rays::circle_breaks(DVec2::ZERO, q, rd, r, &mut breaks);
                    rays::integrate_symmetric(filter, &mut breaks, |d| {
                        [ray_disc(DVec2::ZERO, d, q, rd), EMPTY]
                    })
                };
            }
        });
        DiscTable { filter, grid }
    }

    /// The filtered value of the disc `(q, radius)` at the evaluation point `c`, for any
    /// radius (below [`MIN_TABLE_RADIUS`] by direct integration).
    pub fn disc(&self, c: DVec2, q: DVec2, radius: f64, breaks: &mut Vec<f64>) -> f64 {
        let r = self.filter.radius();
        if radius <= 0.0 {
            return 0.0;
        }
        let x = (c - q).length() - radius;
        if x >= r {
            return 0.0;
        }
        if x <= -r {
            return 1.0;
        }
        if radius < MIN_TABLE_RADIUS {
            return disc_integral(self.filter, c, q, radius, breaks);
        }
        self.table(x, Self::g(radius))
    }

    /// The table's second index `g = ρ_d / (1 + ρ_d)` of a disc of radius `ρ_d`.
    #[inline]
    pub fn g(radius: f64) -> f64 {
        radius / (1.0 + radius)
    }

    /// The table's value for a disc of radius `ρ_d ≥` [`MIN_TABLE_RADIUS`] (given by its
    /// [`DiscTable::g`]) whose circle is at signed distance `x` from the evaluation point
    /// (negative: the point inside).
    #[inline]
    pub fn table(&self, x: f64, g: f64) -> f64 {
        let r = self.filter.radius();
        if x >= r {
            0.0
        } else if x <= -r {
            1.0
        } else {
            self.grid.at(x, g)
        }
    }

    /// Size in bytes.
    pub fn bytes(&self) -> usize {
        self.grid.bytes()
    }
}

/// `∫ f` over the disc `(q, radius)` around `c`, by polar quadrature.
pub fn disc_integral(
    filter: Radial,
    c: DVec2,
    q: DVec2,
    radius: f64,
    breaks: &mut Vec<f64>,
) -> f64 {
    breaks.clear();
    rays::circle_breaks(c, q, radius, filter.radius(), breaks);
    rays::integrate(filter, breaks, |d| [ray_disc(c, d, q, radius), EMPTY])
}

/// The ray intervals of the ring (or disc, `inner = 0`) `(q, inner, outer)`.
#[inline]
pub fn ray_ring(c: DVec2, d: DVec2, q: DVec2, inner: f64, outer: f64) -> [Interval; 2] {
    let o = ray_disc(c, d, q, outer);
    if inner <= 0.0 || o.0 >= o.1 {
        return [o, EMPTY];
    }
    let i = ray_disc(c, d, q, inner);
    if i.0 >= i.1 {
        return [o, EMPTY];
    }
    [(o.0, i.0), (i.1, o.1)]
}

#[cfg(test)]
mod tests {
    use super::super::filter::cone_half_plane;
    use super::*;

    #[test]
    fn disc_table_error_and_size() {
        let t = DiscTable::new(Radial::Cone);
        assert!(t.bytes() <= 64 * 1024);
        let mut breaks = Vec::new();
        let mut worst: f64 = 0.0;
        // Off-grid radii from 1 to 1e6 and off-grid distances.
        let mut radius = 1.013;
        while radius < 1e6 {
            for i in 0..53 {
                let x = -1.0 + 2.0 * (i as f64 + 0.41) / 53.0;
                let c = DVec2::new(x + radius, 0.0);
                let got = t.disc(c, DVec2::ZERO, radius, &mut breaks);
                let want = disc_integral(Radial::Cone, c, DVec2::ZERO, radius, &mut breaks);
                worst = worst.max((got - want).abs());
            }
            radius *= 1.37;
        }
        eprintln!("disc table max error {worst:.2e}");
        assert!(worst < 1e-4, "disc table error {worst}");
        // The half-plane limit.
        let c = DVec2::new(1e7 + 0.25, 0.0);
        let v = t.disc(c, DVec2::ZERO, 1e7, &mut breaks);
        assert!((v - cone_half_plane(0.25)).abs() < 1e-4, "{v}");
    }
}
