//! Radial filters and the closed forms the tables are built from.
//!
//! A radial filter is a weight `f(ρ)` of the distance `ρ` (px) from the pixel centre, zero
//! for `ρ > R` (its radius), with `∫∫ f = 2π ∫₀^R f(ρ) ρ dρ = 1`. Two are built:
//!
//! | filter | `f(ρ)` | `R` |
//! |---|---|---|
//! | cone | `3/π · (1 − ρ)` | 1 px |
//! | Gaussian σ | `exp(−ρ²/2σ²) / (2πσ² · (1 − e⁻⁸))` (truncated at 4σ, renormalised) | 4σ |
//!
//! The radial Gaussian truncated on the disc of radius 4σ differs from the separable one the
//! supersampling engine uses (truncated on the square `|dx|, |dy| ≤ 4σ`) by at most the mass
//! between the two supports, `e⁻⁸ = 3.4e-4` of the filter, in any pixel value.
//!
//! Everything the tables need reduces to the *radial mass* `M(ρ) = ∫₀^ρ f(s) s ds`, the mass
//! per radian within distance `ρ` (so `M(R) = 1/2π`), which has a closed form for both.

use std::f64::consts::PI;

/// `1 − e⁻⁸`: the mass of an untruncated 2-D Gaussian within radius 4σ.
const GAUSS_MASS_4SIGMA: f64 = 0.999_664_537_372_097_5;

/// A radial reconstruction filter (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Radial {
    /// The cone of radius 1 px, `3/π · (1 − ρ)`.
    Cone,
    /// The radial Gaussian with standard deviation `sigma` px, truncated at `4σ`.
    Gaussian {
        /// Standard deviation in pixels.
        sigma: f64,
    },
}

impl Radial {
    /// The support radius `R` in pixels.
    pub fn radius(&self) -> f64 {
        match *self {
            Radial::Cone => 1.0,
            Radial::Gaussian { sigma } => 4.0 * sigma,
        }
    }

    /// The weight `f(ρ)` at distance `ρ` px from the centre (px⁻²).
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn weight(&self, rho: f64) -> f64 {
        let rho = rho.abs();
        if rho > self.radius() {
            return 0.0;
        }
        match *self {
            Radial::Cone => 3.0 / PI * (1.0 - rho),
            Radial::Gaussian { sigma } => {
                (-0.5 * (rho / sigma).powi(2)).exp()
                    / (2.0 * PI * sigma * sigma * GAUSS_MASS_4SIGMA)
            }
        }
    }

    /// The radial mass `M(ρ) = ∫₀^min(ρ,R) f(s) s ds`, the filter's mass per radian within
    /// distance `ρ`; `M(R) = 1/2π`.
    pub fn radial_mass(&self, rho: f64) -> f64 {
        let r = rho.clamp(0.0, self.radius());
        match *self {
            // 3/π (ρ²/2 − ρ³/3)
            Radial::Cone => 3.0 / PI * (0.5 * r * r - r * r * r / 3.0),
            Radial::Gaussian { sigma } => {
                -(-0.5 * (r / sigma).powi(2)).exp_m1() / (2.0 * PI * GAUSS_MASS_4SIGMA)
            }
        }
    }
}

/// The cone's half-plane value (DESIGN 3.4): the filtered value at a pixel centre of the
/// half-plane whose edge is at distance `d ≥ 0` and which does not contain the centre,
///
/// ```text
/// E(d) = (1/π) [ arccos d − 2d√(1 − d²) + d³ ln((1 + √(1 − d²)) / d) ],  E(0) = ½, E(d ≥ 1) = 0,
/// ```
///
/// and `1 − E(−d)` for `d < 0` (the centre inside). Exact up to f64 rounding.
pub fn cone_half_plane(d: f64) -> f64 {
    if d < 0.0 {
        return 1.0 - cone_half_plane(-d);
    }
    if d >= 1.0 {
        return 0.0;
    }
    if d == 0.0 {
        return 0.5;
    }
    let s = (1.0 - d * d).sqrt();
    (d.acos() - 2.0 * d * s + d * d * d * ((1.0 + s) / d).ln()) / PI
}

/// Gauss–Legendre nodes and weights on `[−1, 1]`, 16 points.
pub(crate) const GL16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_8),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_9),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_1),
];

/// Gauss–Legendre nodes and weights on `[−1, 1]`, 8 points (exact for degree 15).
pub(crate) const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// `∫_a^b g` by 16-point Gauss–Legendre (exact for polynomials of degree 31): for building
/// tables from smooth pieces.
pub(crate) fn gauss_legendre(a: f64, b: f64, mut g: impl FnMut(f64) -> f64) -> f64 {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    GL16.iter()
        .map(|&(x, w)| w * (g(m - h * x) + g(m + h * x)))
        .sum::<f64>()
        * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_integrate_to_one() {
        for f in [
            Radial::Cone,
            Radial::Gaussian { sigma: 0.5 },
            Radial::Gaussian { sigma: 0.3 },
        ] {
            let r = f.radius();
            let m = 2.0 * PI * f.radial_mass(r);
            assert!((m - 1.0).abs() < 1e-14, "{f:?}: {m}");
            // The closed form of M against a quadrature of f(ρ)ρ.
            let n = 64;
            let q: f64 = (0..n)
                .map(|i| {
                    let (a, b) = (r * i as f64 / n as f64, r * (i + 1) as f64 / n as f64);
                    gauss_legendre(a, b, |s| f.weight(s) * s)
                })
                .sum();
            assert!((2.0 * PI * q - 1.0).abs() < 1e-12, "{f:?}: {q}");
        }
    }

    #[test]
    fn half_plane_closed_form() {
        // DESIGN 3.4: E(0.25) = 0.27573, E(0.5) = 0.11007; unit-width line I(0) = 0.7799.
        assert!((cone_half_plane(0.25) - 0.27573).abs() < 5e-6);
        assert!((cone_half_plane(0.5) - 0.11007).abs() < 5e-6);
        let i0 = cone_half_plane(-0.5) - cone_half_plane(0.5);
        assert!((i0 - 0.7799).abs() < 5e-5, "{i0}");
        assert_eq!(cone_half_plane(0.0), 0.5);
        assert_eq!(cone_half_plane(1.0), 0.0);
        assert!((cone_half_plane(-0.3) + cone_half_plane(0.3) - 1.0).abs() < 1e-15);
    }
}
