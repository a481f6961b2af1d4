//! The box filter of an image: each pixel gets the average of the image's reconstruction over
//! the pixel's preimage, exactly (up to rounding), whatever the affine map.
//!
//! **Texel space.** Texel `(i, j)` covers `[i, i+1] × [j, j+1]`; the image is `W × H`. A
//! pixel's square maps to a parallelogram there (the inverse of image space → device). It is
//! clipped to the region the item draws (the image's rectangle, or less where a viewport
//! cuts it), a convex polygon `Q` of at most eight vertices; the pixel's colour is
//! `(1/|Q|) ∫∫_Q f`, the mean over the part of the pixel the item covers, so the
//! compositor's `α·Ĉ` (α the covered fraction) is the integral of the image over the
//! covered part of the pixel. Where the image is downscaled this averages texels by area
//! (not one sample per pixel); where it is magnified it integrates the reconstruction.
//!
//! **Reconstructions.** Nearest: `f(u, v) = t(⌊u⌋, ⌊v⌋)`. Bilinear: `f` interpolates the
//! texels at their centres `(i + ½, j + ½)` and is constant beyond the outer centres (the
//! edge texels padded, as tiny-skia's pad mode), so it is a bilinear polynomial on each cell
//! of the *dual* grid, whose lines are `u = k + ½`, `v = m + ½`.
//!
//! **Green's theorem** turns the area integral into one along the boundary:
//! `∫∫_Q f du dv = ∮_∂Q G dv` with `G(u, v) = ∫^u f(s, v) ds`. On one texel row `j` the
//! nearest reconstruction's `G` is the row's running sum `R_j(u) = P_j(i) + (u − i)·t(i, j)`
//! (`P_j(i) = Σ_{k<i} t(k, j)`, `i = ⌊u⌋`): linear in `u` inside a cell. The bilinear one's
//! row integral is `Q_j(u)`, piecewise quadratic with `Q_j(k + ½) = (P_j(k) + P_j(k+1))/2`,
//! and between rows `G = (1 − φ)·Q_m(u) + φ·Q_{m+1}(u)`, `φ = v − m − ½`. Each edge of `Q` is
//! cut where it crosses the grid lines (texel lines for nearest, dual lines for bilinear);
//! on each piece `G` is one polynomial in the edge's parameter, of degree 1 (nearest) or 3
//! (bilinear: φ linear times a quadratic), so Simpson's rule integrates it exactly. The
//! pixel's area `|Q|` comes from the same sum with `G = u`. Edges of constant `v` add
//! nothing. Any function of `v` alone can be subtracted from `G` without changing the
//! closed-contour integral (`∮ h(v) dv = 0`), so `G` is taken relative to a reference
//! column next to `Q`: its values stay of the size of `Q`'s width in texels, not of `W`.
//!
//! **Exactness and bounds.** The prefix sums are integers (premultiplied texel values in the
//! blending space, scaled by 2¹⁶ and rounded: an error below 2⁻¹⁷ per channel, 8·10⁻⁶), so
//! their differences are exact; the remaining rounding is f64 arithmetic on values of size
//! `w_Q + 1` (`w_Q` the width of `Q` in texels) over `n` pieces, a relative error of about
//! `n·ε·(w_Q + 1)·perimeter/|Q|` (ε = 2⁻⁵³): below 10⁻⁹ for a preimage of side 10⁻⁶ texel
//! and for any downscale. No split of the pixel is needed, rotated and sheared preimages
//! are exact as well. A pixel whose nearest preimage lies inside one texel takes that texel;
//! one whose bilinear preimage lies inside one dual cell takes the cell's polynomial at the
//! preimage's mean `α`, `β` and `αβ` (its moments, from the vertices: the same integral in
//! closed form).
//!
//! **Cost.** `O(pieces)` per pixel: the preimage's perimeter in texels plus its rows, about
//! `2·s` for a downscale by `s` (vertical edges only, when axis-aligned), two or three for
//! a magnified image. Over a render that is at most about `(W + H)` times the number of
//! canvas pixels along the image, since a pixel whose preimage is long is one of few.
//!
//! The tables take `4 · 4 · (W + 1) · H` bytes for each blending space (two), charged by
//! the reader before decoding ([`crate::scene::Texels::table_bytes`]).

use crate::composite::{srgb_to_linear, ColorSpace};
use crate::scene::{ImageFilter, ImagePaint};
use glam::{DAffine2, DVec2};
use std::sync::Arc;

/// Texel values are stored times this, rounded (so a row of up to [`MAX_SIDE`] texels of
/// value 1 sums below 2³²).
const SCALE: f64 = 65536.0;
/// The widest image a table holds.
pub const MAX_SIDE: u32 = 65535;

/// Running sums of one image's premultiplied texels along each row, in one blending space.
#[derive(Clone, Debug, PartialEq)]
pub struct TexelTable {
    width: u32,
    height: u32,
    /// Row `j`'s entry `i` (`0 ≤ i ≤ W`) is `Σ_{k<i} round(2¹⁶·t(k, j))`, per channel.
    prefix: Vec<[u32; 4]>,
}

impl TexelTable {
    /// The table of `rgba` (straight alpha, sRGB-encoded, 8 bits, row-major `width × height`),
    /// premultiplied in `space`. `width` at most [`MAX_SIDE`]; `rgba` of the right length.
    pub fn new(width: u32, height: u32, rgba: &[u8], space: ColorSpace) -> TexelTable {
        let w = width as usize;
        debug_assert!(width <= MAX_SIDE && rgba.len() == w * height as usize * 4);
        let decode: [f32; 256] = std::array::from_fn(|v| {
            let v = v as f32 / 255.0;
            match space {
                ColorSpace::Srgb => v,
                ColorSpace::Linear => srgb_to_linear(v),
            }
        });
        let mut prefix = Vec::with_capacity((w + 1) * height as usize);
        for row in rgba.chunks_exact(4 * w.max(1)).take(height as usize) {
            let mut acc = [0u32; 4];
            prefix.push(acc);
            for px in row.chunks_exact(4) {
                let a = px[3] as f64 / 255.0;
                let q = |v: f64| (v * SCALE).round() as u32;
                for c in 0..3 {
                    acc[c] += q(decode[px[c] as usize] as f64 * a);
                }
                acc[3] += q(a);
                prefix.push(acc);
            }
        }
        TexelTable {
            width,
            height,
            prefix,
        }
    }

    /// The texels, premultiplied, 8 bits a channel, row-major.
    pub fn premultiplied_rgba8(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.width as usize * self.height as usize * 4);
        for j in 0..self.height {
            for i in 0..self.width {
                let t = self.texel(i, j);
                out.extend(t.map(|v| (v / SCALE * 255.0).round().clamp(0.0, 255.0) as u8));
            }
        }
        out
    }

    /// Bytes a table of a `width × height` image takes.
    pub fn bytes(width: u32, height: u32) -> u64 {
        (width as u64 + 1) * height as u64 * 16
    }

    /// `P_j(i)`, per channel.
    #[inline]
    fn p(&self, i: u32, j: u32) -> [u32; 4] {
        self.prefix[j as usize * (self.width as usize + 1) + i as usize]
    }

    /// `P_j(i) − P_j(r)`, exact, as f64.
    #[inline]
    fn run(&self, i: u32, r: u32, j: u32) -> [f64; 4] {
        let (a, b) = (self.p(i, j), self.p(r, j));
        std::array::from_fn(|c| (a[c] as i64 - b[c] as i64) as f64)
    }

    /// Texel `(i, j)`, scaled.
    #[inline]
    fn texel(&self, i: u32, j: u32) -> [f64; 4] {
        self.run(i + 1, i, j)
    }
}

/// An image under a device transform, ready to give pixel averages.
#[derive(Clone, Debug)]
pub struct ImageShading {
    paint: Arc<ImagePaint>,
    /// Device pixels to texel space.
    to_texel: DAffine2,
    linear: bool,
}

/// A convex polygon of at most eight vertices (a parallelogram cut by four half-planes).
struct Polygon {
    v: [DVec2; 8],
    n: usize,
}

impl Polygon {
    /// Keep the part where `inside(p) ≥ 0` (`inside` affine): Sutherland–Hodgman.
    fn cut(&self, inside: impl Fn(DVec2) -> f64) -> Polygon {
        let mut out = Polygon {
            v: [DVec2::ZERO; 8],
            n: 0,
        };
        for k in 0..self.n {
            let (a, b) = (self.v[k], self.v[(k + 1) % self.n]);
            let (da, db) = (inside(a), inside(b));
            if da >= 0.0 && out.n < 8 {
                out.v[out.n] = a;
                out.n += 1;
            }
            if (da >= 0.0) != (db >= 0.0) && out.n < 8 {
                out.v[out.n] = a + (b - a) * (da / (da - db));
                out.n += 1;
            }
        }
        out
    }
}

impl ImageShading {
    /// `paint` with image space mapped to device pixels by `to_device`; `None` when that
    /// cannot be inverted.
    pub fn new(paint: &Arc<ImagePaint>, to_device: DAffine2, space: ColorSpace) -> Option<Self> {
        let to_texel = (to_device * paint.transform).inverse();
        to_texel.is_finite().then(|| ImageShading {
            paint: paint.clone(),
            to_texel,
            linear: space == ColorSpace::Linear,
        })
    }

    /// Whether every pixel it paints is opaque: only known for an opaque image at full
    /// opacity.
    pub fn is_opaque(&self) -> bool {
        self.paint.opacity >= 1.0 && self.paint.texels.is_opaque()
    }

    /// The premultiplied average of the image over pixel `(x, y)`'s preimage, clipped to
    /// the region drawn.
    pub fn pixel_average(&self, x: u32, y: u32) -> [f64; 4] {
        let (x, y) = (x as f64, y as f64);
        let mut poly = Polygon {
            v: [DVec2::ZERO; 8],
            n: 4,
        };
        for (k, (dx, dy)) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            poly.v[k] = self.to_texel.transform_point2(DVec2::new(x + dx, y + dy));
        }
        let (lo, hi) = self.paint.region;
        let inside = |p: &DVec2| p.cmpge(lo).all() && p.cmple(hi).all();
        if !poly.v[..4].iter().all(inside) {
            poly = poly
                .cut(|p| p.x - lo.x)
                .cut(|p| hi.x - p.x)
                .cut(|p| p.y - lo.y)
                .cut(|p| hi.y - p.y);
        }
        // A map so extreme that a corner overflows leaves no finite preimage to average.
        if poly.n < 3 || !poly.v[..poly.n].iter().all(|p| p.is_finite()) {
            return [0.0; 4];
        }
        let texels = &self.paint.texels;
        let table = texels.table(self.linear);
        let v = match self.paint.filter {
            ImageFilter::Nearest => nearest(table, &poly),
            ImageFilter::Bilinear => bilinear(table, &poly),
        };
        let k = self.paint.opacity as f64 / SCALE;
        v.map(|c| c * k)
    }
}

/// The bounding box of a polygon.
fn bounds(poly: &Polygon) -> (DVec2, DVec2) {
    let vs = &poly.v[..poly.n];
    let lo = vs.iter().fold(DVec2::INFINITY, |m, p| m.min(*p));
    let hi = vs.iter().fold(DVec2::NEG_INFINITY, |m, p| m.max(*p));
    (lo, hi)
}

/// `∮ G dv` over the polygon (shifted by `-origin`) and its area `∮ u dv`, each edge cut
/// at the grid lines `u = k + offset`, `v = m + offset` (integers `k`, `m`); `g(cell, p)`
/// is `G` at local point `p` on the piece whose midpoint lies in `cell` (the cell's lower
/// corner index, `⌊p − offset⌋` in local units). The mean, scaled, is their ratio.
fn green(
    poly: &Polygon,
    origin: DVec2,
    offset: f64,
    g: impl Fn((i64, i64), DVec2) -> [f64; 4],
) -> [f64; 4] {
    let mut sum = [0.0; 4];
    let mut area = 0.0;
    for k in 0..poly.n {
        let a = poly.v[k] - origin;
        let b = poly.v[(k + 1) % poly.n] - origin;
        let d = b - a;
        if d.y == 0.0 {
            continue;
        }
        area += (a.x + b.x) / 2.0 * d.y;
        // The pieces between the parameters where the edge meets a grid line, in order:
        // the two axes' crossings merged.
        let mut across = [
            Crossings::new(a.x, b.x, offset),
            Crossings::new(a.y, b.y, offset),
        ];
        let mut t0 = 0.0;
        while t0 < 1.0 {
            let t1 = across[0].peek().min(across[1].peek()).min(1.0);
            for c in &mut across {
                c.pass(t1);
            }
            if t1 <= t0 {
                continue;
            }
            let (p0, p1) = (a + d * t0, a + d * t1);
            let mid = (p0 + p1) / 2.0;
            let cell = (
                (mid.x - offset).floor() as i64,
                (mid.y - offset).floor() as i64,
            );
            // Simpson's rule: exact for G of degree ≤ 3 along the piece.
            let (ga, gm, gb) = (g(cell, p0), g(cell, mid), g(cell, p1));
            let dv = d.y * (t1 - t0) / 6.0;
            for c in 0..4 {
                sum[c] += dv * (ga[c] + 4.0 * gm[c] + gb[c]);
            }
            t0 = t1;
        }
    }
    if area == 0.0 || !area.is_finite() {
        return [0.0; 4];
    }
    sum.map(|s| s / area)
}

/// The parameters `t` in (0, 1), increasing, where the segment from `p0` to `p1` (one
/// coordinate) meets the lines `k + offset` strictly between its ends: `t₀ + k/|p1 − p0|`.
struct Crossings {
    first: f64,
    step: f64,
    passed: u64,
    count: u64,
}

impl Crossings {
    fn new(p0: f64, p1: f64, offset: f64) -> Crossings {
        let dp = p1 - p0;
        let (lo, hi) = (p0.min(p1), p0.max(p1));
        // The first line above `lo` and the last below `hi`.
        let above = (lo - offset).floor() + 1.0 + offset;
        let below = (hi - offset).ceil() - 1.0 + offset;
        let count = if dp != 0.0 && below >= above {
            (below - above) as u64 + 1
        } else {
            0
        };
        let start = if dp > 0.0 { above } else { below };
        Crossings {
            first: (start - p0) / dp,
            step: 1.0 / dp.abs(),
            passed: 0,
            count,
        }
    }

    /// The next crossing, or infinity.
    fn peek(&self) -> f64 {
        if self.passed < self.count {
            self.first + self.passed as f64 * self.step
        } else {
            f64::INFINITY
        }
    }

    /// Move past the crossings at or before `t`.
    fn pass(&mut self, t: f64) {
        while self.peek() <= t {
            self.passed += 1;
        }
    }
}

/// The mean of the nearest reconstruction over `poly` (scaled by 2¹⁶).
fn nearest(table: &TexelTable, poly: &Polygon) -> [f64; 4] {
    let (w, h) = (table.width as i64, table.height as i64);
    let (lo, hi) = bounds(poly);
    let (i0, j0) = (lo.x.floor() as i64, lo.y.floor() as i64);
    let clamp_i = |i: i64| i.clamp(0, w - 1) as u32;
    let clamp_j = |j: i64| j.clamp(0, h - 1) as u32;
    // Inside one texel: that texel.
    if hi.x <= (i0 + 1) as f64 && hi.y <= (j0 + 1) as f64 {
        return table.texel(clamp_i(i0), clamp_j(j0));
    }
    let origin = DVec2::new(i0 as f64, j0 as f64);
    let reference = clamp_i(i0);
    green(poly, origin, 0.0, |(ci, cj), p| {
        // R_j(u) − R_j(i₀) = P_j(i) − P_j(i₀) + (u − i)·t(i, j).
        let (i, j) = (clamp_i(ci + i0), clamp_j(cj + j0));
        let run = table.run(i, reference, j);
        let t = table.texel(i, j);
        let f = p.x - (i as i64 - i0) as f64;
        std::array::from_fn(|c| run[c] + f * t[c])
    })
}

/// The mean of the bilinear reconstruction over `poly` (scaled by 2¹⁶).
fn bilinear(table: &TexelTable, poly: &Polygon) -> [f64; 4] {
    let (w, h) = (table.width as i64, table.height as i64);
    let (lo, hi) = bounds(poly);
    // Local origin at the dual-grid line left of and above the polygon.
    let (k0, m0) = ((lo.x - 0.5).floor() as i64, (lo.y - 0.5).floor() as i64);
    if hi.x <= k0 as f64 + 1.5 && hi.y <= m0 as f64 + 1.5 {
        return in_one_cell(table, poly, (k0, m0));
    }
    let origin = DVec2::new(k0 as f64, m0 as f64);
    let reference = k0.clamp(0, w - 1) as u32;
    let last_column = (w - 1) as u32;
    // Q_r(u) − Q_r(k_ref + ½) on dual column k (−1 ≤ k ≤ W − 1), u local.
    let q = |r: u32, k: i64, u: f64| -> [f64; 4] {
        let kb = k.max(0) as u32;
        let kn = (k + 1).clamp(0, w - 1) as u32;
        let (n, nr) = (
            table.run(kb, reference, r),
            table.run(kb + 1, reference + 1, r),
        );
        let (a, b) = (table.texel(kb, r), table.texel(kn.min(last_column), r));
        let f = u - (kb as i64 - k0) as f64 - 0.5;
        std::array::from_fn(|c| (n[c] + nr[c]) / 2.0 + a[c] * f + (b[c] - a[c]) * f * f / 2.0)
    };
    green(poly, origin, 0.5, |(ck, cm), p| {
        let (k, m) = ((ck + k0).clamp(-1, w - 1), (cm + m0).clamp(-1, h - 1));
        let ra = m.max(0) as u32;
        let rb = (m + 1).min(h - 1) as u32;
        let qa = q(ra, k, p.x);
        if ra == rb {
            return qa;
        }
        let qb = q(rb, k, p.x);
        let phi = p.y - (m - m0) as f64 - 0.5;
        std::array::from_fn(|c| qa[c] + phi * (qb[c] - qa[c]))
    })
}

/// The mean over `poly`, which lies inside dual cell `(k, m)`, of the bilinear polynomial
/// there: with `α, β` the position in the cell (0 to 1 between the texel centres `k + ½`
/// and `k + 1½`, and `m + ½`, `m + 1½`), `f = t₀₀ + α·(t₁₀ − t₀₀) + β·(t₀₁ − t₀₀) +
/// αβ·(t₁₁ − t₁₀ − t₀₁ + t₀₀)`, whose mean takes the polygon's mean `α`, `β` and `αβ`
/// (its first and mixed moments, from the vertices).
fn in_one_cell(table: &TexelTable, poly: &Polygon, (k, m): (i64, i64)) -> [f64; 4] {
    let (w, h) = (table.width as i64, table.height as i64);
    let (ka, kb) = (k.clamp(0, w - 1) as u32, (k + 1).clamp(0, w - 1) as u32);
    let (ma, mb) = (m.clamp(0, h - 1) as u32, (m + 1).clamp(0, h - 1) as u32);
    let (t00, t10) = (table.texel(ka, ma), table.texel(kb, ma));
    let (t01, t11) = (table.texel(ka, mb), table.texel(kb, mb));
    let origin = DVec2::new(k as f64 + 0.5, m as f64 + 0.5);
    // Σ over edges of the cross product c and the moment terms (Green's theorem).
    let (mut area, mut sa, mut sb, mut sab) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..poly.n {
        let p = poly.v[i] - origin;
        let q = poly.v[(i + 1) % poly.n] - origin;
        let c = p.x * q.y - q.x * p.y;
        area += c;
        sa += c * (p.x + q.x);
        sb += c * (p.y + q.y);
        sab += c * (p.x * q.y + 2.0 * p.x * p.y + 2.0 * q.x * q.y + q.x * p.y);
    }
    if area == 0.0 || !area.is_finite() {
        return [0.0; 4];
    }
    // Means: ∫α = Σ/6, ∫β = Σ/6, ∫αβ = Σ/24, over the area Σc/2.
    let (a, b, ab) = (sa / (3.0 * area), sb / (3.0 * area), sab / (12.0 * area));
    std::array::from_fn(|c| {
        t00[c]
            + a * (t10[c] - t00[c])
            + b * (t01[c] - t00[c])
            + ab * (t11[c] - t10[c] - t01[c] + t00[c])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Texels;

    /// A 5 × 4 image of varied colours and alphas.
    fn texels() -> Arc<Texels> {
        let mut rgba = Vec::new();
        for j in 0..4u32 {
            for i in 0..5u32 {
                let v = (i * 53 + j * 97) as u8;
                rgba.extend_from_slice(&[v, 255 - v, (i * 60) as u8, (40 + j * 70) as u8]);
            }
        }
        Arc::new(Texels::from_rgba8(5, 4, &rgba).unwrap())
    }

    /// The reconstruction at texel-space point `p`, premultiplied sRGB (an independent
    /// evaluation: texels read from the table's differences, interpolated directly).
    fn reconstruct(table: &TexelTable, filter: ImageFilter, p: DVec2) -> [f64; 4] {
        let (w, h) = (table.width as f64, table.height as f64);
        match filter {
            ImageFilter::Nearest => {
                let i = p.x.floor().clamp(0.0, w - 1.0) as u32;
                let j = p.y.floor().clamp(0.0, h - 1.0) as u32;
                table.texel(i, j).map(|v| v / SCALE)
            }
            ImageFilter::Bilinear => {
                let u = (p.x - 0.5).clamp(0.0, w - 1.0);
                let v = (p.y - 0.5).clamp(0.0, h - 1.0);
                let (i, j) = (
                    (u.floor() as u32).min(table.width - 2),
                    (v.floor() as u32).min(table.height - 2),
                );
                let (fu, fv) = (u - i as f64, v - j as f64);
                let t = |a, b| table.texel(a, b);
                let (a, b, c, d) = (t(i, j), t(i + 1, j), t(i, j + 1), t(i + 1, j + 1));
                std::array::from_fn(|ch| {
                    let top = a[ch] + fu * (b[ch] - a[ch]);
                    let bottom = c[ch] + fu * (d[ch] - c[ch]);
                    (top + fv * (bottom - top)) / SCALE
                })
            }
        }
    }

    /// The mean over pixel `(x, y)` by an `n × n` midpoint grid of the part inside the
    /// region, and the fraction of the grid there.
    fn sampled(s: &ImageShading, x: u32, y: u32, n: u32) -> ([f64; 4], f64) {
        let table = s.paint.texels.table(false);
        let (lo, hi) = s.paint.region;
        let mut sum = [0.0; 4];
        let mut count = 0;
        for b in 0..n {
            for a in 0..n {
                let d = DVec2::new(
                    x as f64 + (a as f64 + 0.5) / n as f64,
                    y as f64 + (b as f64 + 0.5) / n as f64,
                );
                let p = s.to_texel.transform_point2(d);
                if p.cmplt(lo).any() || p.cmpgt(hi).any() {
                    continue;
                }
                count += 1;
                let v = reconstruct(table, s.paint.filter, p);
                for c in 0..4 {
                    sum[c] += v[c];
                }
            }
        }
        let mean = sum.map(|v| if count > 0 { v / count as f64 } else { 0.0 });
        (mean, count as f64 / (n * n) as f64)
    }

    fn paint(filter: ImageFilter, region: (DVec2, DVec2)) -> Arc<ImagePaint> {
        Arc::new(ImagePaint {
            texels: texels(),
            transform: DAffine2::IDENTITY,
            region,
            filter,
            opacity: 1.0,
        })
    }

    #[test]
    fn averages_match_dense_sampling_under_any_affine_map() {
        let whole = (DVec2::ZERO, DVec2::new(5.0, 4.0));
        let part = (DVec2::new(0.7, 0.4), DVec2::new(4.2, 3.5));
        let maps = [
            // Magnified 3.3×, rotated 30°, sheared.
            DAffine2::from_cols_array(&[2.86, 1.65, -1.65, 2.86, 9.0, 1.0]),
            DAffine2::from_cols_array(&[3.0, 0.0, 1.7, 2.5, 1.5, 0.25]),
            // Minified: about 2.4 texels a pixel, rotated.
            DAffine2::from_cols_array(&[0.35, 0.25, -0.25, 0.35, 3.0, 1.0]),
            // Axis-aligned at a fractional scale.
            DAffine2::from_cols_array(&[1.37, 0.0, 0.0, 0.61, 0.3, 0.8]),
        ];
        for filter in [ImageFilter::Nearest, ImageFilter::Bilinear] {
            for region in [whole, part] {
                for m in maps {
                    let s = ImageShading::new(&paint(filter, region), m, ColorSpace::Srgb).unwrap();
                    let mut worst = 0.0f64;
                    for y in 0..16 {
                        for x in 0..20 {
                            // Compared as the compositor uses them: times the covered
                            // fraction (a sliver's colour weighs as little as it covers).
                            let got = s.pixel_average(x, y);
                            let (want, covered) = sampled(&s, x, y, 200);
                            for c in 0..4 {
                                worst = worst.max((got[c] - want[c]).abs() * covered);
                            }
                        }
                    }
                    // The 200² grid's own error (a texel edge or the region's edge
                    // crossing its rows); measured up to 2.2·10⁻⁴.
                    assert!(worst < 1e-3, "{filter:?} {region:?} {m:?}: {worst}");
                }
            }
        }
    }

    #[test]
    fn an_aligned_downscale_is_the_mean_of_its_texels() {
        // A 4 × 4 block of a 16 × 16 checkerboard per pixel, away from the image's edge:
        // half each colour (for bilinear too: the tent weights on even and odd texels of
        // a block sum to the same).
        let mut rgba = Vec::new();
        for j in 0..16 {
            for i in 0..16 {
                let on = (i + j) % 2 == 0;
                rgba.extend_from_slice(if on {
                    &[255, 0, 0, 255]
                } else {
                    &[0, 0, 255, 128]
                });
            }
        }
        let texels = Arc::new(Texels::from_rgba8(16, 16, &rgba).unwrap());
        for filter in [ImageFilter::Nearest, ImageFilter::Bilinear] {
            let p = Arc::new(ImagePaint {
                texels: texels.clone(),
                transform: DAffine2::IDENTITY,
                region: (DVec2::ZERO, DVec2::splat(16.0)),
                filter,
                opacity: 0.5,
            });
            let quarter = DAffine2::from_scale(DVec2::splat(0.25));
            let s = ImageShading::new(&p, quarter, ColorSpace::Srgb).unwrap();
            let a = 128.0 / 255.0;
            let want = [0.5 * 0.5, 0.0, 0.5 * 0.5 * a, 0.5 * 0.5 * (1.0 + a)];
            for (x, y) in [(1, 1), (2, 1), (1, 2), (2, 2)] {
                let got = s.pixel_average(x, y);
                for c in 0..4 {
                    // The texels' rounding to 2⁻¹⁶.
                    assert!(
                        (got[c] - want[c]).abs() < 1e-5,
                        "{filter:?} {x},{y}: {got:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_tiny_preimage_keeps_its_precision() {
        // Magnified 10⁶ times over the corner of four texels: the four quarters.
        let p = paint(ImageFilter::Nearest, (DVec2::ZERO, DVec2::new(5.0, 4.0)));
        let m = DAffine2::from_scale(DVec2::splat(1e6))
            * DAffine2::from_translation(DVec2::new(-(2.0 - 5e-7), -(1.0 - 5e-7)));
        let s = ImageShading::new(&p, m, ColorSpace::Srgb).unwrap();
        let got = s.pixel_average(0, 0);
        let t = s.paint.texels.table(false);
        let want: [f64; 4] = std::array::from_fn(|c| {
            (t.texel(1, 0)[c] + t.texel(2, 0)[c] + t.texel(1, 1)[c] + t.texel(2, 1)[c])
                / 4.0
                / SCALE
        });
        for c in 0..4 {
            assert!((got[c] - want[c]).abs() < 1e-6, "{got:?} {want:?}");
        }
    }
}
