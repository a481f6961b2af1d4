//! Paints made ready for one item of one render: a solid colour premultiplied in the
//! blending space, a gradient with its ramp and its parameter in device pixels, or an
//! image under its device transform, giving each pixel the box-filtered (area-averaged)
//! colour of the paint over its square.
//!
//! A linear gradient's average is exact in closed form ([`linear`]); a radial one is
//! integrated numerically with an adaptive split of the pixel ([`radial`]); an image's is
//! exact for any affine map, by Green's theorem over running sums of its texels ([`image`]). The compositor
//! draws it as `dst ← α·Ĉ + (1 − α·Ĉ_a)·dst`, with `α` the coverage and `Ĉ` the
//! premultiplied average over the whole pixel. In a partially covered pixel the right
//! colour is the average over the covered part; using the whole pixel's instead differs
//! from it by at most the gradient's variation across the pixel (`2(h_a + h_b)·S` for a
//! linear gradient of steepest ramp slope S, and at most 1 per channel at a hard stop or
//! where stripes are finer than the pixel, where both averages are still means over parts
//! of the same pixel).

mod image;
mod linear;
mod radial;
mod ramp;

pub(crate) use image::{TexelTable, MAX_SIDE as MAX_IMAGE_SIDE};

use crate::budget::Budget;
use crate::composite::{premultiplied, ColorSpace, Compositor};
use crate::coverage::Coverage;
use crate::scene::{LinearGradient, Paint};
use crate::Result;
use glam::DAffine2;
use image::ImageShading;
use radial::Conical;
use ramp::Ramp;

/// A paint ready to composite.
#[derive(Clone, Debug)]
pub(crate) enum Shading {
    /// Premultiplied, in the blending space.
    Solid([f32; 4]),
    /// `t = a·x + b·y + c₀` in device pixels.
    Linear { ramp: Ramp, a: f64, b: f64, c0: f64 },
    /// A two-point conical gradient.
    Radial { ramp: Ramp, conical: Conical },
    /// An image.
    Image(ImageShading),
    /// Nothing to draw (a gradient under a transform that cannot be inverted).
    None,
}

impl Shading {
    /// `paint` on an item whose user space maps to device pixels by `to_device`, blended in
    /// `space`. The ramp is charged to `budget`.
    pub fn new(
        paint: &Paint,
        to_device: DAffine2,
        space: ColorSpace,
        budget: &Budget,
    ) -> Result<Shading> {
        let gradient = match paint {
            Paint::Solid(c) => return Ok(Shading::Solid(premultiplied(*c, space))),
            // The texels were charged when they were decoded.
            Paint::Image(i) => {
                return Ok(
                    ImageShading::new(i, to_device, space).map_or(Shading::None, Shading::Image)
                )
            }
            _ => paint.gradient().expect("a gradient"),
        };
        let bytes = Ramp::pieces_for(gradient, space) * Ramp::PIECE_BYTES;
        budget.charge("a gradient's colour ramp", bytes as u64)?;
        let ramp = Ramp::new(gradient, space);
        let to_device = to_device * gradient.transform;
        Ok(match paint {
            Paint::LinearGradient(g) => match linear_parameter(g, to_device) {
                Some((a, b, c0)) => Shading::Linear { ramp, a, b, c0 },
                None => Shading::None,
            },
            Paint::RadialGradient(g) => match Conical::new(g, to_device) {
                Some(conical) => Shading::Radial { ramp, conical },
                None => Shading::None,
            },
            Paint::Solid(_) | Paint::Image(_) => unreachable!("handled above"),
        })
    }

    /// The bytes charged for it (its ramp), to release when it is dropped.
    pub fn bytes(&self) -> u64 {
        match self {
            Shading::Linear { ramp, .. } | Shading::Radial { ramp, .. } => ramp.bytes(),
            _ => 0,
        }
    }

    /// Whether every pixel it paints is opaque.
    pub fn is_opaque(&self) -> bool {
        match self {
            Shading::Solid(c) => c[3] >= 1.0,
            Shading::Linear { ramp, .. } => ramp.is_opaque(),
            Shading::Image(i) => i.is_opaque(),
            // Radial gradients are transparent where their cone does not reach.
            Shading::Radial { .. } | Shading::None => false,
        }
    }

    /// The premultiplied box-filtered colour of pixel `(x, y)`.
    #[inline]
    pub fn at(&self, x: u32, y: u32) -> [f32; 4] {
        let v = match self {
            Shading::Solid(c) => return *c,
            Shading::None => return [0.0; 4],
            Shading::Linear { ramp, a, b, c0 } => {
                let c = a * (x as f64 + 0.5) + b * (y as f64 + 0.5) + c0;
                linear::box_average(ramp, c, a.abs() / 2.0, b.abs() / 2.0)
            }
            Shading::Radial { ramp, conical } => conical.pixel_average(ramp, x, y),
            Shading::Image(i) => i.pixel_average(x, y),
        };
        // Rounding can leave a channel a hair outside [0, α]; a parameter that overflowed
        // (a gradient squeezed below 10⁻³⁰⁰ of a pixel) paints nothing.
        if v.iter().any(|c| !c.is_finite()) {
            return [0.0; 4];
        }
        let alpha = v[3].clamp(0.0, 1.0);
        [
            v[0].clamp(0.0, alpha) as f32,
            v[1].clamp(0.0, alpha) as f32,
            v[2].clamp(0.0, alpha) as f32,
            alpha as f32,
        ]
    }

    /// Composite through `coverage` onto `compositor`'s top layer: a solid colour by the
    /// compositor's own loop, a gradient pixel by pixel.
    pub fn fill(&self, compositor: &mut Compositor<'_>, coverage: &Coverage) -> Result<()> {
        match self {
            Shading::Solid(c) => compositor.fill_premultiplied(coverage, *c),
            Shading::None => Ok(()),
            _ => compositor.fill_with(coverage, |x, y| self.at(x, y)),
        }
    }
}

/// The linear gradient's parameter as `t = a·x + b·y + c₀` in device pixels, for gradient
/// space mapped to device pixels by `to_device`: with `g = M⁻¹x` the gradient-space point,
/// `t = (g − p₁)·w` for `w = (p₂ − p₁)/|p₂ − p₁|²`. `None` when `M` cannot be inverted.
fn linear_parameter(g: &LinearGradient, to_device: DAffine2) -> Option<(f64, f64, f64)> {
    let inv = to_device.inverse();
    let d = g.p2 - g.p1;
    let w = d / d.length_squared();
    if !inv.is_finite() || !w.is_finite() {
        return None;
    }
    let a = inv.matrix2.x_axis.dot(w);
    let b = inv.matrix2.y_axis.dot(w);
    let c0 = (inv.translation - g.p1).dot(w);
    [a, b, c0]
        .iter()
        .all(|v| v.is_finite())
        .then_some((a, b, c0))
}
