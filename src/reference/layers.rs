//! Group layers for tiny-skia: each sized to what its group can show, composited with
//! tiny-skia's own blend modes, masks applied as tiny-skia masks.

use super::clip_masks::ClipMasks;
use super::items::{fill, Item, PixelRect};
use super::Limits;
use crate::pipeline::Command;
use crate::scene::{BlendMode, MaskKind};
use crate::Result;
use tiny_skia as sk;

/// The index of the `PopLayer` closing the `PushLayer` at `start`.
pub(super) fn matching_pop(list: &[Command], start: usize) -> usize {
    let mut depth = 0usize;
    for (i, c) in list.iter().enumerate().skip(start) {
        match c {
            Command::PushLayer | Command::PushMask => depth += 1,
            Command::PopLayer(..) | Command::PopMask(_) => {
                depth -= 1;
                if depth == 0 {
                    return i;
                }
            }
            Command::Draw { .. } => {}
        }
    }
    list.len() - 1
}

/// For each `PushLayer` of `group`, the canvas rectangle its layer covers (empty when
/// nothing in it can show; the whole `canvas` when an item drawn straight into it has a
/// clip path, whose mask covers the canvas).
pub(super) fn layer_rects(
    group: &[Command],
    items: &[Option<Item>],
    canvas: (u32, u32),
) -> Vec<PixelRect> {
    // (content bounds, whether an item drawn straight into this layer is clipped, index)
    let mut open: Vec<(PixelRect, bool, usize)> = Vec::new();
    let mut masked = vec![false; group.len()];
    let mut rects = vec![PixelRect::EMPTY; group.len()];
    for (i, c) in group.iter().enumerate() {
        match c {
            Command::PushLayer => open.push((PixelRect::EMPTY, false, i)),
            // A mask layer takes its group's rectangle (see `draw_group`); what the mask
            // content draws outside it never shows.
            Command::PushMask | Command::PopMask(_) => {}
            Command::Draw { .. } => {
                if let (Some(top), Some(item)) = (open.last_mut(), &items[i]) {
                    top.0 = top.0.union(item.pixels);
                    top.1 |= item.clipped && !item.pixels.is_empty();
                    masked[top.2] |= item.clip.is_some() && !item.pixels.is_empty();
                }
            }
            Command::PopLayer(..) => {
                let Some((bounds, clipped, at)) = open.pop() else {
                    continue;
                };
                rects[at] = match (bounds.is_empty(), clipped) {
                    (true, _) => PixelRect::EMPTY,
                    _ if masked[at] => PixelRect {
                        x0: 0,
                        y0: 0,
                        x1: canvas.0,
                        y1: canvas.1,
                    },
                    (false, true) => PixelRect {
                        x0: 0,
                        y0: 0,
                        ..bounds
                    },
                    (false, false) => bounds,
                };
                if let Some(parent) = open.last_mut() {
                    parent.0 = parent.0.union(bounds);
                }
            }
        }
    }
    rects
}

/// The most bytes of group layers alive at once while `group` is drawn.
pub(super) fn peak_layer_bytes(group: &[Command], layers: &[PixelRect]) -> u64 {
    let (mut live, mut peak, mut stack) = (0u64, 0u64, Vec::new());
    for (i, c) in group.iter().enumerate() {
        match c {
            Command::PushLayer => {
                let bytes = 4 * layers[i].pixels();
                live += bytes;
                peak = peak.max(live);
                stack.push(bytes);
            }
            Command::PushMask => {
                // The size of the group it masks.
                let bytes = stack.last().copied().unwrap_or(0);
                live += bytes;
                peak = peak.max(live);
                stack.push(bytes);
            }
            Command::PopLayer(..) | Command::PopMask(_) => live -= stack.pop().unwrap_or(0),
            Command::Draw { .. } => {}
        }
    }
    peak
}

/// tiny-skia's name for a blend mode.
fn blend_mode(mode: BlendMode) -> sk::BlendMode {
    use sk::BlendMode as S;
    use BlendMode as B;
    match mode {
        B::Normal => S::SourceOver,
        B::Multiply => S::Multiply,
        B::Screen => S::Screen,
        B::Overlay => S::Overlay,
        B::Darken => S::Darken,
        B::Lighten => S::Lighten,
        B::ColorDodge => S::ColorDodge,
        B::ColorBurn => S::ColorBurn,
        B::HardLight => S::HardLight,
        B::SoftLight => S::SoftLight,
        B::Difference => S::Difference,
        B::Exclusion => S::Exclusion,
        B::Hue => S::Hue,
        B::Saturation => S::Saturation,
        B::Color => S::Color,
        B::Luminosity => S::Luminosity,
    }
}

/// Draw one top-level group (from its `PushLayer` to its `PopLayer`) onto `base`.
pub(super) fn draw_group(
    group: &[Command],
    items: &[Option<Item>],
    layers: &[PixelRect],
    base: &mut sk::Pixmap,
    masks: &mut ClipMasks,
    limits: &Limits,
) -> Result<()> {
    // The open layers with their origin on the canvas; `None` for a layer nothing shows in.
    let mut open: Vec<Option<(sk::Pixmap, (u32, u32))>> = Vec::new();
    for (i, c) in group.iter().enumerate() {
        match *c {
            Command::PushLayer => {
                let r = layers[i];
                // No larger than the canvas, which tiny-skia did allocate.
                let layer = if r.is_empty() {
                    None
                } else {
                    sk::Pixmap::new(r.x1 - r.x0, r.y1 - r.y0).map(|p| (p, (r.x0, r.y0)))
                };
                open.push(layer);
            }
            Command::Draw { .. } => {
                if let (Some(Some((pixmap, origin))), Some(item)) = (open.last_mut(), &items[i]) {
                    fill(pixmap, item, *origin, masks, limits)?;
                }
            }
            Command::PushMask => {
                // The mask takes its group's rectangle.
                let layer = match open.last() {
                    Some(Some((group, origin))) => {
                        sk::Pixmap::new(group.width(), group.height()).map(|p| (p, *origin))
                    }
                    _ => None,
                };
                open.push(layer);
            }
            Command::PopMask(kind) => {
                let mask = open.pop().flatten();
                if let Some(Some((group, _))) = open.last_mut() {
                    match mask {
                        Some((mask, _)) => {
                            let kind = match kind {
                                MaskKind::Luminance => sk::MaskType::Luminance,
                                MaskKind::Alpha => sk::MaskType::Alpha,
                            };
                            group.apply_mask(&sk::Mask::from_pixmap(mask.as_ref(), kind));
                        }
                        None => group.fill(sk::Color::TRANSPARENT),
                    }
                }
            }
            Command::PopLayer(opacity, mode) => {
                let Some(Some((top, origin))) = open.pop() else {
                    continue;
                };
                let (below, at) = match open.last_mut() {
                    Some(Some((pixmap, at))) => (pixmap, *at),
                    // A parent's bounds hold its children's, so an empty parent has no
                    // drawn child; only the base remains.
                    Some(None) => continue,
                    None => (&mut *base, (0, 0)),
                };
                let paint = sk::PixmapPaint {
                    opacity,
                    blend_mode: blend_mode(mode),
                    ..Default::default()
                };
                let (dx, dy) = (origin.0 as i32 - at.0 as i32, origin.1 as i32 - at.1 as i32);
                below.draw_pixmap(
                    dx,
                    dy,
                    top.as_ref(),
                    &paint,
                    sk::Transform::identity(),
                    None,
                );
            }
        }
    }
    Ok(())
}
