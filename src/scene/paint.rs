//! What a draw item is painted with: a solid colour, a gradient or an image.
//!
//! Gradients are defined in a gradient space of their own, which [`Gradient::transform`]
//! maps to the item's user space (an SVG reader folds `gradientUnits="objectBoundingBox"`
//! and `gradientTransform` into it). They sit behind an [`Arc`], so that one gradient painted
//! on many items is not copied; the stops are shared the same way between gradients that
//! differ only in their transform.
//!
//! The renderers give each pixel the average of the gradient over the pixel's square (its
//! box-filtered value, see `crate::shading`), not a sample at its centre. An image's texels
//! are decoded once into tables ([`Texels`]) that every paint showing the image shares.

use super::Color;
use crate::composite::ColorSpace;
use crate::shading::{TexelTable, MAX_IMAGE_SIDE};
use glam::{DAffine2, DVec2};
use std::sync::Arc;

/// A paint: a solid colour, a gradient or an image, with straight (not premultiplied) alpha.
#[derive(Clone, Debug, PartialEq)]
pub enum Paint {
    /// One colour everywhere.
    Solid(Color),
    /// A linear gradient.
    LinearGradient(Arc<LinearGradient>),
    /// A radial (two-point conical) gradient.
    RadialGradient(Arc<RadialGradient>),
    /// An image (transparent outside its region).
    Image(Arc<ImagePaint>),
}

impl From<Color> for Paint {
    fn from(c: Color) -> Self {
        Paint::Solid(c)
    }
}

impl Paint {
    /// The colour of a solid paint; `None` for a gradient.
    pub fn solid(&self) -> Option<Color> {
        match self {
            Paint::Solid(c) => Some(*c),
            _ => None,
        }
    }

    /// The gradient's common part, if this is a gradient.
    pub fn gradient(&self) -> Option<&Gradient> {
        match self {
            Paint::Solid(_) | Paint::Image(_) => None,
            Paint::LinearGradient(g) => Some(&g.gradient),
            Paint::RadialGradient(g) => Some(&g.gradient),
        }
    }

    /// The same paint with its opacity multiplied by `opacity` (clamped to [0, 1]). A
    /// gradient is copied (its stops stay shared) only when the opacity changes it.
    pub fn with_opacity(self, opacity: f32) -> Paint {
        let o = opacity.clamp(0.0, 1.0);
        if o >= 1.0 {
            return self;
        }
        match self {
            Paint::Solid(c) => Paint::Solid(c.with_opacity(o)),
            Paint::LinearGradient(mut g) => {
                Arc::make_mut(&mut g).gradient.opacity *= o;
                Paint::LinearGradient(g)
            }
            Paint::RadialGradient(mut g) => {
                Arc::make_mut(&mut g).gradient.opacity *= o;
                Paint::RadialGradient(g)
            }
            Paint::Image(mut i) => {
                Arc::make_mut(&mut i).opacity *= o;
                Paint::Image(i)
            }
        }
    }

    /// Whether the paint can put any colour down: false for a transparent colour, and for a
    /// gradient of zero opacity or whose stops are all transparent.
    pub fn is_visible(&self) -> bool {
        match self {
            Paint::Solid(c) => c.a > 0.0,
            Paint::Image(i) => i.opacity > 0.0,
            _ => self
                .gradient()
                .is_some_and(|g| g.opacity > 0.0 && g.stops.iter().any(|s| s.color.a > 0.0)),
        }
    }
}

/// One colour stop of a gradient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradientStop {
    /// Where it sits on the gradient parameter, in [0, 1]; stops are in increasing order
    /// (equal offsets make a hard step).
    pub offset: f32,
    /// Its colour, with the stop's opacity folded into the alpha.
    pub color: Color,
}

/// What a gradient does with parameter values outside [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SpreadMethod {
    /// The end colours continue.
    #[default]
    Pad,
    /// The ramp runs back and forth (period 2).
    Reflect,
    /// The ramp starts again (period 1).
    Repeat,
}

/// The space colours are interpolated between stops in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    /// The sRGB-encoded values (SVG's default, `color-interpolation="sRGB"`).
    #[default]
    Srgb,
    /// Linear light (`color-interpolation="linearRGB"`).
    LinearRgb,
}

/// What linear and radial gradients share.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradient {
    /// The stops, at least two, in increasing offset (an SVG reader turns fewer into a
    /// solid paint or none); shared between gradients.
    pub stops: Arc<[GradientStop]>,
    /// Outside [0, 1].
    pub spread: SpreadMethod,
    /// Gradient space to the item's user space (invertible).
    pub transform: DAffine2,
    /// Where the stops are interpolated. The renderers interpolate in linear light when
    /// this says so or when they blend in linear light ([`crate::ColorSpace::Linear`]).
    pub interpolation: Interpolation,
    /// Multiplies every stop's alpha (fill or stroke opacity, and an opacity folded in).
    pub opacity: f32,
}

impl Gradient {
    /// A gradient of `stops` with the pad spread, the identity transform, sRGB
    /// interpolation and opacity 1.
    pub fn new(stops: Arc<[GradientStop]>) -> Self {
        Gradient {
            stops,
            spread: SpreadMethod::Pad,
            transform: DAffine2::IDENTITY,
            interpolation: Interpolation::Srgb,
            opacity: 1.0,
        }
    }
}

/// A linear gradient: the parameter is the position of a point's projection on the line
/// from `p1` (t = 0) to `p2` (t = 1), in gradient space.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearGradient {
    /// Stops, spread, transform.
    pub gradient: Gradient,
    /// Where t = 0.
    pub p1: DVec2,
    /// Where t = 1 (distinct from `p1`).
    pub p2: DVec2,
}

/// A two-point conical gradient (SVG 2 `radialGradient`): the point `p` gets the largest
/// t with `|p − c(t)| = r(t)` and `r(t) ≥ 0`, where the circle `(c(t), r(t))` runs linearly
/// from the focal circle `(f, fr)` at t = 0 to the end circle `(c, r)` at t = 1, extended
/// beyond. Where no such t exists the gradient is transparent.
#[derive(Clone, Debug, PartialEq)]
pub struct RadialGradient {
    /// Stops, spread, transform.
    pub gradient: Gradient,
    /// The end circle's centre (t = 1).
    pub c: DVec2,
    /// The end circle's radius (positive).
    pub r: f64,
    /// The focal circle's centre (t = 0).
    pub f: DVec2,
    /// The focal circle's radius (at least 0).
    pub fr: f64,
}

/// How an image is reconstructed between its texels (SVG `image-rendering`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ImageFilter {
    /// Each texel a square of constant colour (`optimizeSpeed`, `pixelated`, `crisp-edges`).
    Nearest,
    /// Bilinear interpolation between texel centres, the edge texels padded outwards
    /// (`auto`, `optimizeQuality`, `smooth`).
    #[default]
    Bilinear,
}

/// An image's texels, decoded once: their running sums along each row, premultiplied, for
/// sRGB and for linear-light blending (see `crate::shading`, 32 bytes a texel).
#[derive(Clone, Debug, PartialEq)]
pub struct Texels {
    width: u32,
    height: u32,
    opaque: bool,
    srgb: TexelTable,
    linear: TexelTable,
}

impl Texels {
    /// The widest and tallest image taken.
    pub const MAX_SIDE: u32 = MAX_IMAGE_SIDE;

    /// Texels from 8-bit sRGB-encoded RGBA with straight alpha, row-major; `None` unless
    /// `rgba` holds `width × height` texels and both sides are in `1..=MAX_SIDE`. Takes
    /// [`Texels::table_bytes`] bytes, which a caller with a budget charges first.
    pub fn from_rgba8(width: u32, height: u32, rgba: &[u8]) -> Option<Texels> {
        let sides = 1..=Self::MAX_SIDE;
        let len = (width as u64 * height as u64).checked_mul(4)?;
        if !sides.contains(&width) || !sides.contains(&height) || rgba.len() as u64 != len {
            return None;
        }
        Some(Texels {
            width,
            height,
            opaque: rgba.chunks_exact(4).all(|p| p[3] == 255),
            srgb: TexelTable::new(width, height, rgba, ColorSpace::Srgb),
            linear: TexelTable::new(width, height, rgba, ColorSpace::Linear),
        })
    }

    /// Bytes the texels of a `width × height` image take.
    pub fn table_bytes(width: u32, height: u32) -> u64 {
        2 * TexelTable::bytes(width, height)
    }

    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether every texel is opaque.
    pub fn is_opaque(&self) -> bool {
        self.opaque
    }

    /// The texels premultiplied in sRGB, 8 bits a channel, row-major (from the sRGB table,
    /// rounded: within 1/510 of the decoded values).
    pub fn premultiplied_rgba8(&self) -> Vec<u8> {
        self.srgb.premultiplied_rgba8()
    }

    /// The table for blending in linear light or in sRGB.
    pub(crate) fn table(&self, linear: bool) -> &TexelTable {
        if linear {
            &self.linear
        } else {
            &self.srgb
        }
    }
}

/// An image as a paint: its texels placed in the item's user space, where the item's
/// shape is the image's region (a draw item showing an image is that rectangle).
#[derive(Clone, Debug, PartialEq)]
pub struct ImagePaint {
    /// The texels, shared.
    pub texels: Arc<Texels>,
    /// Texel space (texel `(i, j)` covers `[i, i+1] × [j, j+1]`) to the item's user space
    /// (invertible).
    pub transform: DAffine2,
    /// The part of texel space drawn, `(lo, hi)` within `[0, W] × [0, H]`: the whole image,
    /// or less where a viewport cuts it. Pixels get the mean over their preimage inside it.
    pub region: (DVec2, DVec2),
    /// How texels are reconstructed.
    pub filter: ImageFilter,
    /// Multiplies the image's alpha.
    pub opacity: f32,
}
