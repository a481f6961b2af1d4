//! The reference renderers: tiny-skia filling our own device-space outlines, and resvg
//! rendering the whole SVG with its own parser, stroker and tiny-skia.
//!
//! `tiny-skia` sees exactly the outlines the coverage engines see (curves included, in f32,
//! which is all tiny-skia takes) in the same paint order with the same group layers, so a
//! difference between it and `exact` comes from rasterising alone (and, for gradients and
//! images, from tiny-skia's one sample of the paint a pixel where we average it).

use crate::pipeline::{canvas_size, display_list, Command, RenderOptions};
use crate::scene::Scene;
use crate::{ColorSpace, Image};
use crate::{Error, Result};
use clip_masks::ClipMasks;
use items::{fill, item, Item, Textures};
use layers::{draw_group, layer_rects, matching_pop, peak_layer_bytes};
use tiny_skia as sk;

#[cfg(feature = "svg")]
mod clip_masks;
mod items;
mod layers;
#[cfg(feature = "svg")]
mod resvg;
mod resvg_bounds;
#[cfg(feature = "svg")]
pub use resvg::{render_resvg, render_resvg_with};
#[cfg(feature = "svg")]
pub use resvg_bounds::{
    ATTRIBUTE_BYTES_PER_ELEMENT, MAX_BLUR_STD_DEV, MAX_EMBEDDED_EXPANSION_DEPTH,
    MAX_EMBEDDED_IMAGE_BYTES, MAX_EXPANDED_ELEMENTS, MAX_EXPANSION_DEPTH, MAX_EXPANSION_EDGES,
    MAX_IMAGE_PIXELS, MAX_MASK_DEPTH, MAX_NESTED_SVG_DEPTH, MAX_PATTERN_TILE_PIXELS, MAX_WORK,
};

/// A tiny-skia premultiplied RGBA8 pixmap as an [`Image`].
pub(crate) fn image_from_pixmap(p: &sk::Pixmap) -> Image {
    let data = p
        .data()
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]].map(|v| v as f32 / 255.0))
        .collect();
    Image {
        width: p.width(),
        height: p.height(),
        data,
    }
}
/// The default byte budget of the reference renderers (2 GiB, the project's default for
/// `--max-memory`).
pub const DEFAULT_MAX_BYTES: u64 = 2 << 30;

/// What the reference renderers may spend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Bytes of pixel buffers alive at once: the canvas, group layers and (for resvg)
    /// masks, clip layers, filter results and pattern tiles; for tiny-skia also the
    /// outlines of the group being drawn. Checked before anything is allocated.
    pub max_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_bytes: DEFAULT_MAX_BYTES,
        }
    }
}

impl Limits {
    /// The limits a render with `options` has: its memory budget.
    pub fn of(options: &RenderOptions) -> Self {
        Limits {
            max_bytes: options.max_memory,
        }
    }
}
/// Render `scene` by filling our device-space outlines with tiny-skia, with the default
/// [`Limits`].
pub fn render_tiny_skia(scene: &Scene, options: &RenderOptions) -> Result<Image> {
    render_tiny_skia_with(scene, options, &Limits::of(options))
}

/// Render `scene` by filling our device-space outlines with tiny-skia, one pixmap per open
/// group layer, composited with tiny-skia's `draw_pixmap`.
///
/// A group layer covers the group's device bounds (the union of its items' outline bounds,
/// rounded out and clipped to the canvas), not the whole canvas, and is composited at its
/// offset. The pixels are the same as with canvas-sized layers: outside the bounds a layer
/// is transparent, which leaves the layer below unchanged; inside, items are translated by
/// whole pixels, exactly in f32. The one place translation could change tiny-skia's
/// rounding is where it clips an outline to the pixmap, so a layer holding such an item
/// starts at the canvas origin. (Canvases wider or taller than 8191 pixels are drawn by
/// tiny-skia in tiles of its own, and may differ in the last bit where tiles meet.)
///
/// The peak of the canvas, the layers alive at once and the outlines of the group being
/// drawn is charged against `limits.max_bytes` before anything is drawn.
pub fn render_tiny_skia_with(
    scene: &Scene,
    options: &RenderOptions,
    limits: &Limits,
) -> Result<Image> {
    let (w, h, scale) = canvas_size(scene, options)?;
    let space = match options.color_space {
        ColorSpace::Srgb => sk::ColorSpace::Linear,
        ColorSpace::Linear => sk::ColorSpace::FullSRGBGamma,
    };
    let base_bytes = 4 * w as u64 * h as u64;
    check_bytes(base_bytes, limits, || format!("a {w} × {h} canvas"))?;
    let mut base = sk::Pixmap::new(w, h).ok_or_else(|| Error::Canvas(format!("{w} × {h}")))?;
    let display = display_list(scene, scale);
    let list = &display.commands;
    let (texels, texture_bytes) = Textures::needed(list);
    let base_bytes = base_bytes + texture_bytes;
    check_bytes(base_bytes, limits, || {
        format!("a {w} × {h} canvas and {texture_bytes} bytes of images")
    })?;
    let textures = Textures::new(&texels);
    let on = ((w, h), options.tolerance);
    let mut masks = ClipMasks::new(&display.clips, display.device, on, base_bytes);
    let make = |shape, transform, clip| {
        item(
            shape,
            transform,
            clip,
            options.tolerance,
            (w, h),
            space,
            &textures,
        )
    };
    let mut i = 0;
    while i < list.len() {
        match list[i] {
            Command::Draw {
                shape,
                transform,
                clip,
            } => {
                if let Some(item) = make(shape, transform, clip) {
                    masks.others = base_bytes;
                    fill(&mut base, &item, (0, 0), &mut masks, limits)?;
                }
                i += 1;
            }
            Command::PushLayer => {
                let end = matching_pop(list, i);
                let group = &list[i..=end];
                let items: Vec<Option<Item>> = group
                    .iter()
                    .map(|c| match *c {
                        Command::Draw {
                            shape,
                            transform,
                            clip,
                        } => make(shape, transform, clip),
                        _ => None,
                    })
                    .collect();
                let layers = layer_rects(group, &items, (w, h));
                let outlines: u64 = items
                    .iter()
                    .flatten()
                    .map(|it| 8 * it.path.points().len() as u64 + it.path.verbs().len() as u64)
                    .sum();
                let peak = base_bytes + outlines + peak_layer_bytes(group, &layers);
                check_bytes(peak, limits, || {
                    let px = (peak - base_bytes - outlines) / 4;
                    format!("group layers of {px} pixels alive at once")
                })?;
                masks.others = peak;
                draw_group(group, &items, &layers, &mut base, &mut masks, limits)?;
                i = end + 1;
            }
            // Layers are balanced, every pop is consumed with its push; masks are inside
            // their group's layer.
            Command::PopLayer(..) | Command::PushMask | Command::PopMask(_) => i += 1,
        }
    }
    Ok(image_from_pixmap(&base))
}
/// Refuse `bytes` over the budget.
fn check_bytes(bytes: u64, limits: &Limits, what: impl Fn() -> String) -> Result<()> {
    if bytes > limits.max_bytes {
        return Err(Error::Canvas(format!(
            "{} would take tiny-skia's pixmaps to {} MiB, over the memory budget of {} MiB",
            what(),
            bytes.div_ceil(1 << 20),
            limits.max_bytes.div_ceil(1 << 20)
        )));
    }
    Ok(())
}
