//! Clip paths for the tiny-skia reference, the way tiny-skia's users draw them: each clip
//! region as an 8-bit anti-aliased mask over the canvas, the item's coverage multiplied by
//! it. So the reference conflates at clip edges like every renderer that masks (resvg,
//! browsers); the exact methods measure `shape ∩ clip` instead ([`crate::clip`]).
//!
//! A region is the union of its shapes (each shape's mask composited source-over onto the
//! region's: `m + s − m·s`, as tiny-skia fills a mask), each shape first multiplied by its
//! own clip's mask, the whole multiplied by the region's own clip and by the clip of the
//! groups around (the display list's `outer`). Masks are made once per clip entry and kept
//! for the render; their bytes count against the reference's memory limit before each is
//! made.

use super::items::{to_skia_path, within_reach};
use super::{check_bytes, Limits};
use crate::pipeline::{outline, ClipEntry};
use crate::scene::ClipPath;
use crate::{FillRule, Result, Style};
use glam::{DAffine2, DVec2};
use tiny_skia as sk;

/// The masks of a display list's clip entries, made on first use.
pub(super) struct ClipMasks<'a> {
    entries: &'a [ClipEntry<'a>],
    device: DAffine2,
    size: (u32, u32),
    /// The flattening tolerance stroked clip shapes are outlined to (device pixels).
    tolerance: f64,
    masks: Vec<Option<sk::Mask>>,
    /// Bytes of pixmaps the render holds besides the masks (the canvas and the layers).
    pub others: u64,
}

impl<'a> ClipMasks<'a> {
    /// No masks yet for `entries` (canvas space mapped to device pixels by `device`) on a
    /// canvas of `size`, stroked clip shapes outlined to `tolerance`; the render holds
    /// `others` bytes of pixmaps besides.
    pub fn new(
        entries: &'a [ClipEntry<'a>],
        device: DAffine2,
        (size, tolerance): ((u32, u32), f64),
        others: u64,
    ) -> Self {
        ClipMasks {
            entries,
            device,
            size,
            tolerance,
            masks: (0..entries.len()).map(|_| None).collect(),
            others,
        }
    }

    /// The mask of clip entry `k`, made now if it was not yet.
    pub fn mask(&mut self, k: u32, limits: &Limits) -> Result<&sk::Mask> {
        let k = k as usize;
        if self.masks[k].is_none() {
            // The outer entry first, so that no mask of this one is alive meanwhile.
            if let Some(outer) = self.entries[k].outer {
                self.mask(outer, limits)?;
            }
            let mut mask = self.region(self.entries[k].path, limits, 0)?;
            if let Some(outer) = self.entries[k].outer {
                multiply(
                    &mut mask,
                    self.masks[outer as usize].as_ref().expect("made above"),
                );
            }
            self.masks[k] = Some(mask);
        }
        Ok(self.masks[k].as_ref().expect("made above"))
    }

    /// The mask of `clip`'s region (see the module documentation), with `alive` masks of
    /// the regions it is part of still being made.
    fn region(&self, clip: &ClipPath, limits: &Limits, alive: u64) -> Result<sk::Mask> {
        let mut region = self.blank(limits, alive + 1)?;
        for shape in &clip.shapes {
            let transform = self.device * shape.transform;
            let (w, h) = self.size;
            // A stroked clip shape is its pen's outline, made as the pipeline makes it.
            let (device, rule) = match &shape.stroke {
                None => (shape.path.transformed(&transform), shape.rule),
                Some(pen) => {
                    let style = Style::Stroke(pen.clone());
                    let canvas = DVec2::new(w as f64, h as f64);
                    let o = outline(&shape.path, &style, transform, self.tolerance, canvas);
                    (o.device_path().into_owned(), o.rule)
                }
            };
            let Some(path) = to_skia_path(&within_reach(&device, w as f64, h as f64)) else {
                continue;
            };
            let rule = match rule {
                FillRule::NonZero => sk::FillRule::Winding,
                FillRule::EvenOdd => sk::FillRule::EvenOdd,
            };
            match &shape.clip {
                None => region.fill_path(&path, rule, true, sk::Transform::identity()),
                Some(own) => {
                    let mut piece = self.blank(limits, alive + 2)?;
                    piece.fill_path(&path, rule, true, sk::Transform::identity());
                    multiply(&mut piece, &self.region(own, limits, alive + 2)?);
                    over(&mut region, &piece);
                }
            }
        }
        if let Some(own) = &clip.clip {
            multiply(&mut region, &self.region(own, limits, alive + 1)?);
        }
        Ok(region)
    }

    /// An empty mask, checked first against `limits` with `more` masks alive besides the
    /// ones kept (this one included).
    fn blank(&self, limits: &Limits, more: u64) -> Result<sk::Mask> {
        let (w, h) = self.size;
        let kept = self.masks.iter().flatten().count() as u64;
        let bytes = self.others + (kept + more) * w as u64 * h as u64;
        check_bytes(bytes, limits, || format!("{} clip masks", kept + more))?;
        sk::Mask::new(w, h).ok_or_else(|| crate::Error::Canvas(format!("{w} × {h}")))
    }
}

/// `a ← a · b` per pixel (8-bit, rounded as tiny-skia's `intersect_path` does).
fn multiply(a: &mut sk::Mask, b: &sk::Mask) {
    for (x, &y) in a.data_mut().iter_mut().zip(b.data()) {
        *x = mul_u8(*x, y);
    }
}

/// `a ← a + b − a · b` per pixel: `b` composited over `a`.
fn over(a: &mut sk::Mask, b: &sk::Mask) {
    for (x, &y) in a.data_mut().iter_mut().zip(b.data()) {
        *x = (*x as u32 + y as u32 - mul_u8(*x, y) as u32) as u8;
    }
}

/// `a · b / 255`, rounded to nearest.
fn mul_u8(a: u8, b: u8) -> u8 {
    let p = a as u32 * b as u32 + 128;
    ((p + (p >> 8)) >> 8) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_round_like_division_by_255() {
        for a in 0..=255u32 {
            for b in 0..=255u32 {
                let want = ((a * b) as f64 / 255.0).round() as u32;
                assert_eq!(mul_u8(a as u8, b as u8) as u32, want, "{a}·{b}");
                // The union never leaves [0, 255].
                let u = a + b - want;
                assert!(u <= 255);
            }
        }
    }
}
