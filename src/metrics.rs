//! Error metrics of a render against its ground truth (DESIGN.md 3.5), on unquantised values.
//!
//! All metrics compare two arrays of the same length, `render` and `truth`, value by value:
//!
//! | field | definition |
//! |---|---|
//! | `max_abs` | `max |r − t|` |
//! | `mean_abs_edge` | mean of `|r − t|` over the *edge values*; 0 when there are none |
//! | `rms` | `√(Σ (r − t)² / n)` |
//! | `psnr` | `−10·log₁₀(MSE)` in dB for a peak of 1.0 (`+∞` when the arrays are equal) |
//! | `rel_area` | `|Σ r − Σ t| / Σ t`, the relative area (energy) error; [`signed_area_error`] keeps the sign |
//!
//! For coverage ([`compare`], [`compare_coverage`]) the edge values are those with
//! `0 < t < 1`: pixels the truth covers partly. For colour ([`compare_linear`]) a partly
//! covered pixel can have alpha 1 (where two opaque shapes meet), and interior colours lie
//! strictly between 0 and 1, so the edge pixels are instead those whose truth differs from
//! one of its eight neighbours or whose truth alpha lies in (0, 1); all four channels of an
//! edge pixel are edge values.
//!
//! Colour is compared in linear light: [`Image`] holds premultiplied sRGB-encoded values, so
//! each pixel is un-premultiplied, decoded with [`srgb_to_linear`] and premultiplied again.
//! A NaN anywhere makes every metric it enters NaN.

use crate::composite::{srgb_to_linear, Image};

/// The error of a render against the truth (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Errors {
    /// Largest absolute difference of any channel.
    pub max_abs: f64,
    /// Mean absolute difference over edge pixels (partial in the truth).
    pub mean_abs_edge: f64,
    /// Root mean square difference over all pixels.
    pub rms: f64,
    /// Peak signal-to-noise ratio in dB (peak 1).
    pub psnr: f64,
    /// Relative difference of the total coverage (energy).
    pub rel_area: f64,
}

/// Metrics of `render` against `truth`, with edge values where `0 < truth < 1`.
///
/// # Panics
/// If the lengths differ.
pub fn compare(render: &[f64], truth: &[f64]) -> Errors {
    let edge: Vec<bool> = truth.iter().map(|&t| t > 0.0 && t < 1.0).collect();
    compare_masked(render, truth, &edge)
}

/// Metrics of `render` against `truth`, with the edge values marked in `edge`.
///
/// # Panics
/// If the three lengths differ.
pub fn compare_masked(render: &[f64], truth: &[f64], edge: &[bool]) -> Errors {
    assert_eq!(render.len(), truth.len(), "render and truth differ in size");
    assert_eq!(
        edge.len(),
        truth.len(),
        "edge mask and truth differ in size"
    );
    let mut max_abs = 0.0f64;
    let (mut sq, mut edge_sum, mut edge_n) = (0.0f64, 0.0f64, 0usize);
    for ((&r, &t), &e) in render.iter().zip(truth).zip(edge) {
        let d = (r - t).abs();
        // `f64::max` would skip a NaN; keep it.
        max_abs = if d.is_nan() || max_abs.is_nan() {
            f64::NAN
        } else {
            max_abs.max(d)
        };
        sq += d * d;
        if e {
            edge_sum += d;
            edge_n += 1;
        }
    }
    let n = truth.len().max(1) as f64;
    let mse = sq / n;
    Errors {
        max_abs,
        mean_abs_edge: if edge_n == 0 {
            0.0
        } else {
            edge_sum / edge_n as f64
        },
        rms: mse.sqrt(),
        psnr: psnr_of_mse(mse),
        rel_area: signed_area_error(render, truth).abs(),
    }
}

/// `(Σ render − Σ truth) / Σ truth`: positive when the render has too much area. 0 when both
/// sums are 0; ±∞ when only the truth's is.
pub fn signed_area_error(render: &[f64], truth: &[f64]) -> f64 {
    let (r, t): (f64, f64) = (render.iter().sum(), truth.iter().sum());
    if r == t {
        0.0
    } else {
        (r - t) / t
    }
}

/// Peak signal-to-noise ratio in dB for a peak of 1.0: `−10·log₁₀(mse)`.
pub fn psnr_of_mse(mse: f64) -> f64 {
    if mse == 0.0 {
        f64::INFINITY
    } else {
        -10.0 * mse.log10()
    }
}

/// The alpha channel (coverage, for opaque shapes) of an image.
pub fn alpha(image: &Image) -> Vec<f64> {
    image.data.iter().map(|p| p[3] as f64).collect()
}

/// A premultiplied sRGB-encoded pixel in linear light, premultiplied: `[r, g, b, a]`.
pub fn to_linear_premultiplied(p: [f32; 4]) -> [f64; 4] {
    let a = p[3];
    if a <= 0.0 {
        return [0.0; 4];
    }
    let dec = |v: f32| srgb_to_linear((v / a).clamp(0.0, 1.0)) as f64 * a as f64;
    [dec(p[0]), dec(p[1]), dec(p[2]), a as f64]
}

/// Every pixel of an image in linear light (premultiplied), flattened as `r, g, b, a, r, …`.
pub fn linear_values(image: &Image) -> Vec<f64> {
    image
        .data
        .iter()
        .flat_map(|&p| to_linear_premultiplied(p))
        .collect()
}

/// Coverage metrics: the alpha channels of two images of the same size.
///
/// # Panics
/// If the sizes differ.
pub fn compare_coverage(render: &Image, truth: &Image) -> Errors {
    assert_same_size(render, truth);
    compare(&alpha(render), &alpha(truth))
}

/// Colour metrics in linear light over all four channels (see the module documentation for
/// the edge pixels).
///
/// # Panics
/// If the sizes differ.
pub fn compare_linear(render: &Image, truth: &Image) -> Errors {
    assert_same_size(render, truth);
    let edge: Vec<bool> = edge_pixels(truth)
        .into_iter()
        .flat_map(|e| [e; 4])
        .collect();
    compare_masked(&linear_values(render), &linear_values(truth), &edge)
}

/// Pixels whose value differs from one of their eight neighbours, or whose alpha lies in
/// (0, 1).
pub fn edge_pixels(image: &Image) -> Vec<bool> {
    let (w, h) = (image.width as i64, image.height as i64);
    let at = |x: i64, y: i64| image.data[(y * w + x) as usize];
    let mut out = Vec::with_capacity(image.data.len());
    for y in 0..h {
        for x in 0..w {
            let p = at(x, y);
            let partial = p[3] > 0.0 && p[3] < 1.0;
            let differs = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    (0..w).contains(&nx) && (0..h).contains(&ny) && at(nx, ny) != p
                })
            });
            out.push(partial || differs);
        }
    }
    out
}

fn assert_same_size(a: &Image, b: &Image) {
    assert_eq!(
        (a.width, a.height),
        (b.width, b.height),
        "render and truth differ in size"
    );
}
