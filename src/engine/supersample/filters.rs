//! Reconstruction filters for the supersampling engine.
//!
//! Every filter is a weight `w(dx, dy)` over the offset (in pixels) from a pixel centre, zero
//! outside a support of [`Filter::radius`], normalised so that `∫∫ w = 1` over its support.
//! The engine divides by the sum of the sample weights anyway (`Σ w·inside / Σ w`), so the
//! normalisation only matters to callers who integrate the filter themselves.
//!
//! | name | `w(dx, dy)` | support | ∫ |
//! |---|---|---|---|
//! | `box` | `1` | the closed square `|dx|, |dy| ≤ ½` | 1 exactly |
//! | `tent` | `(1 − |dx|)(1 − |dy|)` | square, radius 1 | 1 exactly |
//! | `cone` | `3/(π r²)·(1 − ρ/r)`, `ρ = √(dx² + dy²)`, `r = 1` | disc, radius 1 | 1 exactly |
//! | `gaussianS` | `g(dx)·g(dy)`, `g(t) = exp(−t²/2σ²) / (σ√(2π)·erf(2√2))` | square, radius 4σ | 1 (truncated at 4σ and renormalised) |
//! | `mitchell` | `k(dx)·k(dy)`, Mitchell–Netravali with B = C = ⅓ | square, radius 2 | 1 exactly |
//! | `lanczos2`, `lanczos3` | `L(dx)·L(dy)`, `L(t) = sinc(t)·sinc(t/a) / ∫` | square, radius a | 1 (renormalised) |
//!
//! The box is closed so that samples lying on a pixel's boundary (the shared samples of the
//! quincunx, flipquad and fliptri patterns) count for every pixel they bound. Mitchell and
//! Lanczos have negative lobes: the filtered value of a shape can leave [0, 1] slightly.

use crate::{Error, Result};
use std::f64::consts::PI;
use std::fmt;

/// `erf(2√2)`: the mass of a unit Gaussian within ±4σ.
const ERF_2_SQRT_2: f64 = 0.999_936_657_516_333_8;
/// `∫_{−2}^{2} sinc(t)·sinc(t/2) dt`.
const LANCZOS2_MASS: f64 = 1.009_789_840_618_727_8;
/// `∫_{−3}^{3} sinc(t)·sinc(t/3) dt`.
const LANCZOS3_MASS: f64 = 0.997_055_345_954_322_2;

/// The Gaussian's default standard deviation in pixels (`gaussian` without a number).
pub const DEFAULT_SIGMA: f64 = 0.5;
/// The accepted range of σ, in pixels.
pub const SIGMA_RANGE: (f64, f64) = (0.125, 2.0);

/// A reconstruction filter (see the module documentation for the definitions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// Box over the pixel square.
    Box,
    /// Separable tent (bilinear), radius 1 px.
    Tent,
    /// Radial cone, radius 1 px: `3/(π r²)(1 − ρ/r)`.
    Cone,
    /// Separable Gaussian with standard deviation `sigma` px, truncated at 4σ.
    Gaussian {
        /// Standard deviation in pixels.
        sigma: f64,
    },
    /// Separable Mitchell–Netravali cubic, B = C = ⅓, radius 2 px.
    Mitchell,
    /// Separable Lanczos windowed sinc, a = 2.
    Lanczos2,
    /// Separable Lanczos windowed sinc, a = 3.
    Lanczos3,
}

impl Filter {
    /// Every filter with its default parameters.
    pub const ALL: [Filter; 7] = [
        Filter::Box,
        Filter::Tent,
        Filter::Cone,
        Filter::Gaussian {
            sigma: DEFAULT_SIGMA,
        },
        Filter::Mitchell,
        Filter::Lanczos2,
        Filter::Lanczos3,
    ];

    /// The support radius in pixels: `w` is zero where `|dx| > radius` or `|dy| > radius`
    /// (for the cone, where `ρ > radius`).
    pub fn radius(&self) -> f64 {
        match *self {
            Filter::Box => 0.5,
            Filter::Tent | Filter::Cone => 1.0,
            Filter::Gaussian { sigma } => 4.0 * sigma,
            Filter::Mitchell | Filter::Lanczos2 => 2.0,
            Filter::Lanczos3 => 3.0,
        }
    }

    /// Whether `w(dx, dy) = f(dx)·f(dy)` (every filter but the cone).
    pub fn is_separable(&self) -> bool {
        !matches!(self, Filter::Cone)
    }

    /// The one-dimensional factor `f` of a separable filter (`∫ f = 1` over
    /// `[−radius, radius]`); `None` for the cone.
    pub fn weight_1d(&self, t: f64) -> Option<f64> {
        let a = t.abs();
        let r = self.radius();
        if a > r {
            return Some(0.0);
        }
        Some(match *self {
            Filter::Box => 1.0,
            Filter::Tent => 1.0 - a,
            Filter::Cone => return None,
            Filter::Gaussian { sigma } => {
                (-0.5 * (t / sigma).powi(2)).exp() / (sigma * (2.0 * PI).sqrt() * ERF_2_SQRT_2)
            }
            Filter::Mitchell => mitchell(a),
            Filter::Lanczos2 => sinc(t) * sinc(t / 2.0) / LANCZOS2_MASS,
            Filter::Lanczos3 => sinc(t) * sinc(t / 3.0) / LANCZOS3_MASS,
        })
    }

    /// The weight at offset `(dx, dy)` px from the pixel centre (`∫∫ w = 1`).
    pub fn weight(&self, dx: f64, dy: f64) -> f64 {
        match self {
            Filter::Cone => {
                let rho = (dx * dx + dy * dy).sqrt();
                if rho > 1.0 {
                    0.0
                } else {
                    3.0 / PI * (1.0 - rho)
                }
            }
            f => f.weight_1d(dx).unwrap_or(0.0) * f.weight_1d(dy).unwrap_or(0.0),
        }
    }

    /// Whether the filter has negative lobes (values may leave [0, 1]).
    pub fn has_negative_lobes(&self) -> bool {
        matches!(self, Filter::Mitchell | Filter::Lanczos2 | Filter::Lanczos3)
    }
}

/// Mitchell–Netravali with B = C = ⅓ at `a = |t|`:
/// `(7a³ − 12a² + 16/3)/6` for `a < 1`, `(−7/3·a³ + 12a² − 20a + 32/3)/6` for `1 ≤ a < 2`.
fn mitchell(a: f64) -> f64 {
    if a < 1.0 {
        (7.0 * a * a * a - 12.0 * a * a + 16.0 / 3.0) / 6.0
    } else if a < 2.0 {
        (-7.0 / 3.0 * a * a * a + 12.0 * a * a - 20.0 * a + 32.0 / 3.0) / 6.0
    } else {
        0.0
    }
}

/// `sin(πt)/(πt)`.
fn sinc(t: f64) -> f64 {
    if t == 0.0 {
        1.0
    } else {
        let x = PI * t;
        x.sin() / x
    }
}

impl fmt::Display for Filter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Filter::Box => f.write_str("box"),
            Filter::Tent => f.write_str("tent"),
            Filter::Cone => f.write_str("cone"),
            Filter::Gaussian { sigma } => write!(f, "gaussian{sigma}"),
            Filter::Mitchell => f.write_str("mitchell"),
            Filter::Lanczos2 => f.write_str("lanczos2"),
            Filter::Lanczos3 => f.write_str("lanczos3"),
        }
    }
}

impl std::str::FromStr for Filter {
    type Err = Error;

    /// `box`, `tent`, `cone`, `gaussian` (σ = 0.5 px) or `gaussianS` with σ in pixels
    /// (`gaussian0.35`), `mitchell`, `lanczos2`, `lanczos3`.
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "box" => Filter::Box,
            "tent" => Filter::Tent,
            "cone" => Filter::Cone,
            "gaussian" => Filter::Gaussian {
                sigma: DEFAULT_SIGMA,
            },
            "mitchell" => Filter::Mitchell,
            "lanczos2" => Filter::Lanczos2,
            "lanczos3" => Filter::Lanczos3,
            _ => {
                let Some(num) = s.strip_prefix("gaussian") else {
                    return Err(Error::Method(format!(
                        "unknown filter `{s}` (expected box, tent, cone, gaussian, gaussianSIGMA \
                         such as gaussian0.5, mitchell, lanczos2 or lanczos3)"
                    )));
                };
                let sigma: f64 = num.parse().map_err(|_| {
                    Error::Method(format!(
                        "filter `{s}`: `{num}` is not a number (write the Gaussian's σ in \
                         pixels right after the name, e.g. gaussian0.5)"
                    ))
                })?;
                let (lo, hi) = SIGMA_RANGE;
                if !(lo..=hi).contains(&sigma) {
                    return Err(Error::Method(format!(
                        "filter `{s}`: σ must be between {lo} and {hi} px"
                    )));
                }
                Filter::Gaussian { sigma }
            }
        })
    }
}
