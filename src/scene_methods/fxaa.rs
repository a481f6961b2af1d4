//! `fxaa`: point sampling (one sample at each pixel centre) followed by FXAA 3.11, the
//! post-process baseline (Lottes, "FXAA 3.11", NVIDIA 2011), quality preset 12
//! (`FXAA_QUALITY__PRESET 12`: 5 search steps of 1, 1.5, 2, 4 and 12 px) with the
//! published defaults: sub-pixel amount 0.75, edge threshold 0.166, minimum threshold
//! 0.0833. Written from the algorithm's description, not from its code.
//!
//! Per pixel, on luma (Rec. 601 weights of the premultiplied colour seen over white, so an
//! edge against a transparent background is seen):
//! 1. *Early exit*: the local contrast (max − min of the pixel and its four neighbours) below
//!    `max(0.0833, 0.166 · max)` leaves the pixel unchanged.
//! 2. *Sub-pixel aliasing*: the 3×3 low-pass (neighbours weighted 2, corners 1, over 12)
//!    against the centre, relative to the contrast, smoothstepped and squared, times 0.75.
//! 3. *Edge direction*: horizontal when the second differences across rows (weighted 1, 2, 1)
//!    outweigh those across columns; the neighbour across the edge is the one of larger
//!    gradient.
//! 4. *End search*: from the midpoint between the pixel and that neighbour, step both ways
//!    along the edge (preset 12's steps), reading bilinear luma, until the average luma of the
//!    pair differs from the local average by a quarter of the gradient.
//! 5. *Blend*: with the nearer end, the offset `½ − distance / span length` when the luma at
//!    that end has the other sign than the centre's (else 0), at least the sub-pixel amount;
//!    the pixel becomes the bilinear sample of the image that far across the edge.

use super::SceneRenderer;
use crate::composite::Image;
use crate::engine::{Filter, PointEngine};
use crate::pipeline::{render_parallel, RenderOptions};
use crate::scene::Scene;
use crate::Result;

/// The preset implemented: `FXAA_QUALITY__PRESET 12`.
pub const FXAA_PRESET: u32 = 12;

/// Preset 12's search steps along the edge, in pixels.
const STEPS: [f32; 5] = [1.0, 1.5, 2.0, 4.0, 12.0];
/// `fxaaQualitySubpix`.
const SUBPIX: f32 = 0.75;
/// `fxaaQualityEdgeThreshold`.
const EDGE_THRESHOLD: f32 = 0.166;
/// `fxaaQualityEdgeThresholdMin`.
const EDGE_THRESHOLD_MIN: f32 = 0.0833;

/// Point sampling, then [`fxaa`].
#[derive(Clone, Copy, Debug, Default)]
pub struct Fxaa;

impl SceneRenderer for Fxaa {
    fn spec(&self) -> String {
        "fxaa".into()
    }

    fn filter(&self) -> Filter {
        Filter::Box
    }

    fn render(&self, scene: &Scene, options: &RenderOptions) -> Result<Image> {
        let point = render_parallel(scene, &PointEngine::default(), options)?;
        Ok(fxaa(&point))
    }
}

/// The luma FXAA reads: Rec. 601 weights of the premultiplied colour over white.
fn luma(p: [f32; 4]) -> f32 {
    0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2] + (1.0 - p[3])
}

/// FXAA 3.11, quality preset 12, on a premultiplied image (see the module documentation).
/// Pixels beyond the border read as the nearest border pixel (clamp to edge).
pub fn fxaa(image: &Image) -> Image {
    use rayon::prelude::*;
    let (w, h) = (image.width as usize, image.height as usize);
    let lumas: Vec<f32> = image.data.iter().map(|&p| luma(p)).collect();
    let at = |x: i64, y: i64| -> usize {
        let x = x.clamp(0, w as i64 - 1) as usize;
        let y = y.clamp(0, h as i64 - 1) as usize;
        y * w + x
    };
    let l = |x: i64, y: i64| lumas[at(x, y)];
    // Bilinear reads at a point in pixel units (pixel centres at +½), clamped to the edge.
    let bilinear = |px: f32, py: f32, read: &dyn Fn(usize) -> [f32; 4]| -> [f32; 4] {
        let (fx, fy) = (px - 0.5, py - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let a = read(at(x0, y0));
        let b = read(at(x0 + 1, y0));
        let c = read(at(x0, y0 + 1));
        let d = read(at(x0 + 1, y0 + 1));
        let mut out = [0.0; 4];
        for i in 0..4 {
            let top = a[i] + (b[i] - a[i]) * tx;
            let bottom = c[i] + (d[i] - c[i]) * tx;
            out[i] = top + (bottom - top) * ty;
        }
        out
    };
    let luma_at = |px: f32, py: f32| bilinear(px, py, &|i| [lumas[i], 0.0, 0.0, 0.0])[0];
    let mut out = image.clone();
    out.data.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let (xi, yi) = (x as i64, y as i64);
            let m = l(xi, yi);
            let (n, s, e, wl) = (l(xi, yi - 1), l(xi, yi + 1), l(xi + 1, yi), l(xi - 1, yi));
            let max = m.max(n).max(s).max(e).max(wl);
            let min = m.min(n).min(s).min(e).min(wl);
            let range = max - min;
            if range < EDGE_THRESHOLD_MIN.max(max * EDGE_THRESHOLD) {
                continue;
            }
            let (nw, ne) = (l(xi - 1, yi - 1), l(xi + 1, yi - 1));
            let (sw, se) = (l(xi - 1, yi + 1), l(xi + 1, yi + 1));
            // Sub-pixel aliasing.
            let low_pass = (2.0 * (n + s + e + wl) + nw + ne + sw + se) / 12.0;
            let c = ((low_pass - m).abs() / range).clamp(0.0, 1.0);
            let smooth = (-2.0 * c + 3.0) * c * c;
            let subpix = smooth * smooth * SUBPIX;
            // Edge direction: a horizontal edge has large second differences down columns.
            let horizontal_edge = (-2.0 * wl + nw + sw).abs()
                + 2.0 * (-2.0 * m + n + s).abs()
                + (-2.0 * e + ne + se).abs();
            let vertical_edge = (-2.0 * n + nw + ne).abs()
                + 2.0 * (-2.0 * m + wl + e).abs()
                + (-2.0 * s + sw + se).abs();
            let horizontal = horizontal_edge >= vertical_edge;
            // The two neighbours across the edge, and the step across it.
            let (before, after) = if horizontal { (n, s) } else { (wl, e) };
            let (grad_before, grad_after) = ((before - m).abs(), (after - m).abs());
            let toward_before = grad_before >= grad_after;
            let gradient = grad_before.max(grad_after);
            let step_across: f32 = if toward_before { -1.0 } else { 1.0 };
            let pair = if toward_before { before } else { after };
            let pair_mean = 0.5 * (pair + m);
            // Start on the boundary between the pixel and that neighbour.
            let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
            let (mut bx, mut by) = (cx, cy);
            let (dx, dy) = if horizontal {
                by += 0.5 * step_across;
                (1.0, 0.0)
            } else {
                bx += 0.5 * step_across;
                (0.0, 1.0)
            };
            let threshold = gradient / 4.0;
            let centre_below = m - pair_mean < 0.0;
            let (mut nx, mut ny) = (bx - dx * STEPS[0], by - dy * STEPS[0]);
            let (mut qx, mut qy) = (bx + dx * STEPS[0], by + dy * STEPS[0]);
            let mut end_n = luma_at(nx, ny) - pair_mean;
            let mut end_p = luma_at(qx, qy) - pair_mean;
            let mut done_n = end_n.abs() >= threshold;
            let mut done_p = end_p.abs() >= threshold;
            for &step in &STEPS[1..] {
                if done_n && done_p {
                    break;
                }
                if !done_n {
                    nx -= dx * step;
                    ny -= dy * step;
                    end_n = luma_at(nx, ny) - pair_mean;
                    done_n = end_n.abs() >= threshold;
                }
                if !done_p {
                    qx += dx * step;
                    qy += dy * step;
                    end_p = luma_at(qx, qy) - pair_mean;
                    done_p = end_p.abs() >= threshold;
                }
            }
            let (dist_n, dist_p) = if horizontal {
                (cx - nx, qx - cx)
            } else {
                (cy - ny, qy - cy)
            };
            let nearer_n = dist_n < dist_p;
            let dist = dist_n.min(dist_p);
            let span = dist_n + dist_p;
            let end = if nearer_n { end_n } else { end_p };
            let good = (end < 0.0) != centre_below;
            let offset = if good { 0.5 - dist / span } else { 0.0 };
            let offset = offset.max(subpix);
            let (sx, sy) = if horizontal {
                (cx, cy + offset * step_across)
            } else {
                (cx + offset * step_across, cy)
            };
            *px = bilinear(sx, sy, &|i| image.data[i]);
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hard vertical edge: black left of column `edge`, white right of it.
    fn vertical_edge(w: u32, h: u32, edge: u32) -> Image {
        let mut img = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let v = if x < edge { 0.0 } else { 1.0 };
                img.data[(y * w + x) as usize] = [v, v, v, 1.0];
            }
        }
        img
    }

    #[test]
    fn flat_images_are_untouched() {
        let img = vertical_edge(8, 8, 0);
        assert_eq!(fxaa(&img), img);
    }

    #[test]
    fn a_straight_edge_blends_only_the_pixels_beside_it() {
        let img = vertical_edge(16, 16, 8);
        let out = fxaa(&img);
        for y in 0..16 {
            for x in 0..16 {
                let (a, b) = (img.pixel(x, y), out.pixel(x, y));
                if x == 7 || x == 8 {
                    assert!(a != b && b[0] > 0.0 && b[0] < 1.0, "{x},{y}: {b:?}");
                } else {
                    assert_eq!(a, b, "{x},{y}");
                }
            }
        }
    }
}
