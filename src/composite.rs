//! Compositing: premultiplied source-over in f32, in sRGB-encoded values (as resvg and
//! browsers blend) or in linear light, quantised only when the image is written.
//!
//! A draw item with colour `C` (premultiplied) and coverage `α` in a pixel composites as
//! `dst ← α·C + (1 − α·C_a)·dst`; a gradient's `C` varies from pixel to pixel (its box
//! average over the pixel, from `crate::shading`). Group opacity renders the group's children into a layer of
//! their own, which is then composited with the group's opacity as a whole (SVG semantics:
//! overlaps inside the group do not show through each other).

mod blend;

pub use blend::blend;

use crate::budget::Budget;
use crate::coverage::{Cell, Coverage, Span};
use crate::scene::{BlendMode, Color, MaskKind};
use crate::Result;
use std::ops::Range;

/// Where blending happens.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColorSpace {
    /// Blend the sRGB-encoded values, as resvg, tiny-skia and browsers do.
    #[default]
    Srgb,
    /// Blend in linear light; colours are decoded before and encoded after.
    Linear,
}

/// A rendered image: premultiplied RGBA in sRGB encoding, unquantised, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` pixels, row-major.
    pub data: Vec<[f32; 4]>,
}

impl Image {
    /// A transparent image.
    pub fn new(width: u32, height: u32) -> Self {
        Image {
            width,
            height,
            data: zeroed_pixels(width as usize * height as usize),
        }
    }

    /// The pixel at `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        self.data[y as usize * self.width as usize + x as usize]
    }

    /// Premultiplied RGBA8, rounding each channel once.
    pub fn to_rgba8_premultiplied(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.data.len() * 4);
        for p in &self.data {
            out.extend(p.map(|v| quantise(v, 255.0) as u8));
        }
        out
    }
}

/// `n` transparent pixels. A canvas of megabytes is first touched page by page as items
/// are drawn: on Linux it asks for transparent huge pages, so that it faults in 2 MiB at a
/// time rather than 4 KiB (a fault costs microseconds in a virtual machine, and a 1024²
/// canvas has 4,096 pages of 4 KiB).
fn zeroed_pixels(n: usize) -> Vec<[f32; 4]> {
    // Zeroed by the allocator (fresh pages from the kernel for a buffer this size), so pages
    // the render never writes are never made resident.
    let v = vec![[0.0; 4]; n];
    #[cfg(target_os = "linux")]
    if n * 16 >= 4 << 20 {
        // Whole pages inside the allocation.
        let page = 4096;
        let start = v.as_ptr() as usize;
        let first = start.next_multiple_of(page);
        let end = (start + n * 16) / page * page;
        if end > first {
            // SAFETY: the range lies inside `v`'s own allocation, which nothing else
            // references; MADV_HUGEPAGE only advises the kernel and changes no contents.
            unsafe {
                libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE);
            }
        }
    }
    v
}

/// An axis-aligned rectangle of pixels `x0..x1 × y0..y1` written to in a layer.
#[derive(Clone, Copy, Debug)]
struct Dirty {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

impl Dirty {
    const EMPTY: Dirty = Dirty {
        x0: u32::MAX,
        y0: u32::MAX,
        x1: 0,
        y1: 0,
    };

    fn add(&mut self, x0: u32, x1: u32, y: u32) {
        self.x0 = self.x0.min(x0);
        self.x1 = self.x1.max(x1);
        self.y0 = self.y0.min(y);
        self.y1 = self.y1.max(y + 1);
    }
}

/// A stack of layers over a band of rows of the canvas; layer 0 is the output.
///
/// The compositor draws into rows `rows` of a `width`-wide image, whose pixels it borrows
/// (`base`, row-major, `rows.len()` rows). Group layers cover the same band and are
/// allocated the first time something is drawn into them at their depth (a group that
/// draws nothing in this band costs nothing here), charged to the render's budget, and
/// reused; only the rectangle a layer's content touched is composited and cleared, so a
/// group costs its own extent.
#[derive(Debug)]
pub struct Compositor<'a> {
    width: u32,
    rows: Range<u32>,
    space: ColorSpace,
    base: &'a mut [[f32; 4]],
    /// The group layers by depth − 1; one not allocated yet is empty.
    layers: Vec<(Vec<[f32; 4]>, Dirty)>,
    depth: usize,
    budget: &'a Budget,
}

impl<'a> Compositor<'a> {
    /// A compositor over the pixels `base` of rows `rows` of a `width`-wide canvas, which it
    /// composites onto (start with transparent pixels for a new image). Its group layers are
    /// charged to `budget`.
    pub fn new(
        base: &'a mut [[f32; 4]],
        width: u32,
        rows: Range<u32>,
        space: ColorSpace,
        budget: &'a Budget,
    ) -> Self {
        assert_eq!(base.len(), width as usize * rows.len(), "band size");
        Compositor {
            width,
            rows,
            space,
            base,
            layers: Vec::new(),
            depth: 0,
            budget,
        }
    }

    /// Start a group layer.
    pub fn push_layer(&mut self) {
        self.depth += 1;
        if self.layers.len() < self.depth {
            self.layers.push((Vec::new(), Dirty::EMPTY));
        }
    }

    /// The pixels and dirty rectangle of the layer at `depth` (≥ 1), allocated (and charged)
    /// the first time.
    fn layer(&mut self, depth: usize) -> Result<(&mut [[f32; 4]], &mut Dirty)> {
        let (pixels, dirty) = &mut self.layers[depth - 1];
        if pixels.is_empty() {
            let bytes = std::mem::size_of_val(self.base);
            self.budget.charge("a group layer", bytes as u64)?;
            *pixels = vec![[0.0; 4]; self.base.len()];
        }
        Ok((&mut pixels[..], dirty))
    }

    /// Composite the top layer onto the one below with `opacity` and `mode` (see
    /// `blend`), and clear it.
    pub fn pop_layer(&mut self, opacity: f32, mode: BlendMode) -> Result<()> {
        assert!(self.depth > 0, "pop_layer without push_layer");
        let depth = self.depth;
        self.depth -= 1;
        let drawn = self.layers[depth - 1].1;
        if drawn.y0 >= drawn.y1 {
            return Ok(());
        }
        // The layer below: allocated now if nothing was drawn into it yet.
        if depth > 1 {
            self.layer(depth - 1)?;
        }
        let (below, top) = self.layers.split_at_mut(depth - 1);
        let (src, dirty) = &mut top[0];
        let (dst, dst_dirty) = match below.last_mut() {
            Some((layer, dirty)) if depth > 1 => (&mut layer[..], Some(dirty)),
            _ => (&mut self.base[..], None),
        };
        let w = self.width as usize;
        for y in dirty.y0..dirty.y1 {
            let row = y as usize * w;
            let (a, b) = (row + dirty.x0 as usize, row + dirty.x1 as usize);
            for (d, s) in dst[a..b].iter_mut().zip(&mut src[a..b]) {
                blend(d, s.map(|v| v * opacity), mode);
                *s = [0.0; 4];
            }
        }
        if let Some(dst_dirty) = dst_dirty {
            dst_dirty.add(dirty.x0, dirty.x1, dirty.y0);
            dst_dirty.add(dirty.x0, dirty.x1, dirty.y1 - 1);
        }
        *dirty = Dirty::EMPTY;
        Ok(())
    }

    /// Multiply the layer below the top one by the top layer's mask values (see
    /// `mask_value`), zero wherever the top layer is empty, and drop the top layer: the
    /// top layer holds a mask's content, the one below the masked group.
    pub fn pop_mask(&mut self, kind: MaskKind) -> Result<()> {
        assert!(self.depth > 1, "pop_mask without a group and a mask layer");
        let depth = self.depth;
        self.depth -= 1;
        // The group's layer: what it drew is all that can change.
        let target = self.layers[depth - 2].1;
        let (below, top) = self.layers.split_at_mut(depth - 1);
        let (mask, mask_dirty) = &mut top[0];
        let (group, _) = &mut below[depth - 2];
        let w = self.width as usize;
        if target.y0 < target.y1 {
            for y in target.y0..target.y1 {
                let row = y as usize * w;
                let (a, b) = (row + target.x0 as usize, row + target.x1 as usize);
                if mask.is_empty() {
                    group[a..b].fill([0.0; 4]);
                    continue;
                }
                for (g, m) in group[a..b].iter_mut().zip(&mask[a..b]) {
                    let v = mask_value(*m, kind);
                    *g = g.map(|c| c * v);
                }
            }
        }
        // Clear what the mask content drew.
        if mask_dirty.y0 < mask_dirty.y1 && !mask.is_empty() {
            for y in mask_dirty.y0..mask_dirty.y1 {
                let row = y as usize * w;
                mask[row + mask_dirty.x0 as usize..row + mask_dirty.x1 as usize].fill([0.0; 4]);
            }
        }
        *mask_dirty = Dirty::EMPTY;
        Ok(())
    }

    /// Composite a solid colour through `coverage` (cells and spans, absolute y, in row
    /// order: see [`Coverage::sort_by_row`]) onto the top layer. Only the compositor's own
    /// rows are read (found by binary search), so coverage made for several bands can be
    /// handed to each at no cost per band beyond its own pixels.
    pub fn fill(&mut self, coverage: &Coverage, color: Color) -> Result<()> {
        let paint = premultiplied(color, self.space);
        self.fill_premultiplied(coverage, paint)
    }

    /// [`Compositor::fill`] with the colour already premultiplied in the blending space.
    pub(crate) fn fill_premultiplied(
        &mut self,
        coverage: &Coverage,
        paint: [f32; 4],
    ) -> Result<()> {
        let (w, y0) = (self.width as usize, self.rows.start);
        let Some((cells, spans, layer, dirty)) = self.target(coverage)? else {
            return Ok(());
        };
        for c in cells {
            let at = (c.y - y0) as usize * w + c.x as usize;
            over(&mut layer[at], paint.map(|v| v * c.value));
        }
        for s in spans {
            let src = paint.map(|v| v * s.value);
            let row = &mut layer[(s.y - y0) as usize * w..][s.x0 as usize..s.x1 as usize];
            if src[3] >= 1.0 {
                // Opaque: source-over is a copy.
                row.fill(src);
            } else {
                row.iter_mut().for_each(|d| over(d, src));
            }
        }
        mark_dirty(dirty, cells, spans, y0);
        Ok(())
    }

    /// Composite a colour that varies from pixel to pixel through `coverage`:
    /// `dst ← α·C(x, y) + (1 − α·C_a(x, y))·dst` for coverage `α`, where `paint(x, y)` gives
    /// the premultiplied colour `C` of pixel `(x, y)` (absolute) in the blending space.
    pub(crate) fn fill_with(
        &mut self,
        coverage: &Coverage,
        mut paint: impl FnMut(u32, u32) -> [f32; 4],
    ) -> Result<()> {
        let (w, y0) = (self.width as usize, self.rows.start);
        let Some((cells, spans, layer, dirty)) = self.target(coverage)? else {
            return Ok(());
        };
        for c in cells {
            let at = (c.y - y0) as usize * w + c.x as usize;
            over(&mut layer[at], paint(c.x, c.y).map(|v| v * c.value));
        }
        for s in spans {
            let row = &mut layer[(s.y - y0) as usize * w..][s.x0 as usize..s.x1 as usize];
            for (x, d) in (s.x0..).zip(row) {
                over(d, paint(x, s.y).map(|v| v * s.value));
            }
        }
        mark_dirty(dirty, cells, spans, y0);
        Ok(())
    }

    /// The cells and spans of `coverage` in the compositor's rows, with the top layer's
    /// pixels and (for a group layer) its dirty rectangle; `None` when nothing is in them.
    #[allow(clippy::type_complexity)]
    fn target<'c>(
        &mut self,
        coverage: &'c Coverage,
    ) -> Result<Option<(&'c [Cell], &'c [Span], &mut [[f32; 4]], Option<&mut Dirty>)>> {
        let (cells, spans) = coverage.in_rows(self.rows.clone());
        if cells.is_empty() && spans.is_empty() {
            return Ok(None);
        }
        let (layer, dirty) = match self.depth {
            0 => (&mut self.base[..], None),
            d => {
                let (layer, dirty) = self.layer(d)?;
                (layer, Some(dirty))
            }
        };
        Ok(Some((cells, spans, layer, dirty)))
    }

    /// Close any open layer and encode the band as sRGB.
    pub fn finish(mut self) -> Result<()> {
        while self.depth > 0 {
            self.pop_layer(1.0, BlendMode::Normal)?;
        }
        if self.space == ColorSpace::Linear {
            for p in self.base.iter_mut() {
                *p = linear_to_srgb_premultiplied(*p);
            }
        }
        Ok(())
    }
}

/// Group layers composite only what was drawn; the base layer needs no bounds.
fn mark_dirty(dirty: Option<&mut Dirty>, cells: &[Cell], spans: &[Span], y0: u32) {
    if let Some(dirty) = dirty {
        for c in cells {
            dirty.add(c.x, c.x + 1, c.y - y0);
        }
        for s in spans {
            dirty.add(s.x0, s.x1, s.y - y0);
        }
    }
}

/// `round(v · max)` for `v` clamped to [0, 1] (NaN gives 0): the value `f32::round` gives,
/// without its libm call, so loops over pixels vectorise. The f32 product is widened to f64,
/// where adding ½ is exact, and truncated; for a non-negative value, rounding half away from
/// zero is rounding half up.
#[inline(always)]
pub fn quantise(v: f32, max: f32) -> u32 {
    ((v.clamp(0.0, 1.0) * max) as f64 + 0.5) as u32
}

/// The value a mask layer's premultiplied pixel `p` gives: its alpha, or its luminance
/// `0.2126 R + 0.7152 G + 0.0722 B` (Rec. 709 weights, as resvg and tiny-skia; premultiplied,
/// so the colour's luminance times alpha).
#[inline]
pub fn mask_value(p: [f32; 4], kind: MaskKind) -> f32 {
    match kind {
        MaskKind::Alpha => p[3],
        MaskKind::Luminance => 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2],
    }
    .clamp(0.0, 1.0)
}

/// The paint colour, premultiplied, in the blending space.
pub fn premultiplied(c: Color, space: ColorSpace) -> [f32; 4] {
    let a = c.a.clamp(0.0, 1.0);
    let decode = |v: f32| match space {
        ColorSpace::Srgb => v.clamp(0.0, 1.0),
        ColorSpace::Linear => srgb_to_linear(v.clamp(0.0, 1.0)),
    };
    [decode(c.r) * a, decode(c.g) * a, decode(c.b) * a, a]
}

/// Source-over of premultiplied `src` onto `dst`: `dst ← src + (1 − src_a)·dst`.
#[inline(always)]
pub fn over(dst: &mut [f32; 4], src: [f32; 4]) {
    let k = 1.0 - src[3];
    for i in 0..4 {
        dst[i] = src[i] + k * dst[i];
    }
}

/// The sRGB transfer function's inverse (IEC 61966-2-1).
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function (IEC 61966-2-1).
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// Re-encode a premultiplied linear-light pixel as premultiplied sRGB.
pub(crate) fn linear_to_srgb_premultiplied(p: [f32; 4]) -> [f32; 4] {
    let a = p[3];
    if a <= 0.0 {
        return [0.0; 4];
    }
    let enc = |v: f32| linear_to_srgb((v / a).clamp(0.0, 1.0)) * a;
    [enc(p[0]), enc(p[1]), enc(p[2]), a]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canvases_start_transparent_at_every_size() {
        // Below and above the size that asks for huge pages.
        for n in [0, 1, 1000, (4 << 20) / 16 - 1, (4 << 20) / 16, 3 << 18] {
            let v = zeroed_pixels(n);
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|p| *p == [0.0; 4]), "{n} pixels");
        }
    }

    #[test]
    fn quantise_rounds_like_f32_round() {
        // Every quantisation step and midpoint, and the f32 values just around each.
        for max in [255.0f32, 65535.0] {
            for step in 0..=max as u32 {
                for offset in [-0.5f32, 0.0, 0.5] {
                    let mut v = (step as f32 + offset) / max;
                    for _ in 0..4 {
                        v = v.next_down();
                    }
                    for _ in 0..9 {
                        let want = (v.clamp(0.0, 1.0) * max).round() as u32;
                        assert_eq!(quantise(v, max), want, "{v} × {max}");
                        v = v.next_up();
                    }
                }
            }
        }
        assert_eq!(quantise(f32::NAN, 255.0), 0);
        assert_eq!(quantise(-3.0, 255.0), 0);
        assert_eq!(quantise(7.0, 255.0), 255);
    }
}
