//! The scene flattened into paint order: what every renderer consumes.
//!
//! The walk over the scene tree yields layer pushes and pops (for group opacity) and the
//! draw items with their full device transform and their clip: an index into the list's
//! table of clips, each a clip region of the scene and the clip of the groups around it
//! (see [`ClipEntry`]), so every renderer can compute a clip's coverage once per render. Turning an item into a device-space outline
//! (stroking included) is [`device_outline`], which renderers call where it suits them — the
//! coverage engines call it on worker threads.

use crate::geometry::{
    flatten_transformed, stroke_outline, FillRule, LineSink, Path, Primitive, Style,
};
use crate::scene::{BlendMode, ClipPath, Group, Mask, MaskKind, Node, Scene, Shape};
use glam::{DAffine2, DVec2};
use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::Arc;

/// One step of painting.
#[derive(Clone, Copy, Debug)]
pub enum Command<'a> {
    /// Start a group whose children composite into a layer of their own.
    PushLayer,
    /// Composite the current layer with this opacity and blend mode.
    PopLayer(f32, BlendMode),
    /// Start a mask's content: a layer of its own above the masked group's.
    PushMask,
    /// Turn the mask layer into values by this kind, multiply the layer below by them, and
    /// drop the mask layer.
    PopMask(MaskKind),
    /// Draw an item with `transform` from its user space to device pixels, inside the
    /// clip `clip` (an index into [`DisplayList::clips`]) if any.
    Draw {
        /// The item.
        shape: &'a Shape,
        /// Its user space to device pixels.
        transform: DAffine2,
        /// Its clip, if it has one.
        clip: Option<u32>,
    },
}

/// One clip of a display list: the region of `path` intersected with that of the entry
/// `outer` (the clip of the groups around), if any. The clip's shapes are in canvas space;
/// [`DisplayList::device`] maps them to device pixels.
#[derive(Clone, Copy, Debug)]
pub struct ClipEntry<'a> {
    /// The clip region of the scene.
    pub path: &'a ClipPath,
    /// The entry it is intersected with.
    pub outer: Option<u32>,
}

/// The scene in paint order, with its clips.
#[derive(Clone, Debug, Default)]
pub struct DisplayList<'a> {
    /// The steps of painting.
    pub commands: Vec<Command<'a>>,
    /// The clips the draw commands name, an entry's `outer` always before it.
    pub clips: Vec<ClipEntry<'a>>,
    /// Canvas space to device pixels.
    pub device: DAffine2,
}

/// The commands that paint `scene` at `scale` device pixels per scene pixel. Invisible items
/// (transparent, or under a singular or non-finite transform) are left out.
pub fn display_list(scene: &Scene, scale: f64) -> DisplayList<'_> {
    let mut list = DisplayList {
        commands: Vec::new(),
        clips: Vec::new(),
        device: DAffine2::from_scale(DVec2::splat(scale)),
    };
    list.walk(&scene.root, None, &mut HashMap::new());
    list
}

impl<'a> DisplayList<'a> {
    /// Add the commands of `group`'s children inside clip `outer`; `known` finds the entry
    /// of a clip path (by identity) inside an outer entry, so that groups sharing one share
    /// its entry and its coverage is made once.
    fn walk(
        &mut self,
        group: &'a Group,
        outer: Option<u32>,
        known: &mut HashMap<(*const ClipPath, Option<u32>), u32>,
    ) {
        let clip = match &group.clip {
            Some(path) => {
                let key = (Arc::as_ptr(path), outer);
                let next = self.clips.len() as u32;
                let id = *known.entry(key).or_insert(next);
                if id == next {
                    self.clips.push(ClipEntry { path, outer });
                }
                Some(id)
            }
            None => outer,
        };
        for node in &group.children {
            match node {
                Node::Shape(shape) => {
                    let transform = self.device * shape.transform;
                    let visible = shape.paint.is_visible()
                        && transform.is_finite()
                        && transform.matrix2.determinant() != 0.0;
                    if visible {
                        self.commands.push(Command::Draw {
                            shape,
                            transform,
                            clip,
                        });
                    }
                }
                Node::Group(g) if !g.needs_layer() => self.walk(g, clip, known),
                Node::Group(g) if g.opacity > 0.0 => {
                    self.commands.push(Command::PushLayer);
                    self.walk(g, clip, known);
                    if let Some(mask) = &g.mask {
                        self.walk_mask(mask, clip, known);
                    }
                    self.commands.push(Command::PopLayer(g.opacity, g.blend));
                }
                Node::Group(_) => {}
            }
        }
    }

    /// A mask's commands: its content (masked in turn by the content's own mask) in a mask
    /// layer, inside the clip `outer` of the masked group.
    fn walk_mask(
        &mut self,
        mask: &'a Mask,
        outer: Option<u32>,
        known: &mut HashMap<(*const ClipPath, Option<u32>), u32>,
    ) {
        self.commands.push(Command::PushMask);
        self.walk(&mask.content, outer, known);
        if let Some(inner) = &mask.content.mask {
            self.walk_mask(inner, outer, known);
        }
        self.commands.push(Command::PopMask(mask.kind));
    }
}

/// A draw item as a filled outline: `path` mapped through `transform` is the outline in
/// device pixels. A fill keeps the item's own path (no copy is made: the transform is applied
/// while flattening, see [`Outline::flatten_into`]); a stroke holds its outline.
#[derive(Clone, Debug)]
pub struct Outline<'a> {
    /// The outline before `transform`.
    pub path: Cow<'a, Path>,
    /// The map to device pixels.
    pub transform: DAffine2,
    /// The rule it is filled with (nonzero for strokes).
    pub rule: FillRule,
}

impl Outline<'_> {
    /// Append the outline's lines in device pixels to `out` (see [`crate::flatten_transformed`]).
    pub fn flatten_into(&self, tolerance: f64, out: &mut impl LineSink) {
        flatten_transformed(&self.path, &self.transform, tolerance, out);
    }

    /// The outline as a path in device pixels (a copy, unless the transform is the identity).
    pub fn device_path(&self) -> Cow<'_, Path> {
        if self.transform == DAffine2::IDENTITY {
            Cow::Borrowed(&*self.path)
        } else {
            Cow::Owned(self.path.transformed(&self.transform))
        }
    }

    /// Whether every point is finite in device pixels.
    pub fn is_finite(&self) -> bool {
        let t = self.transform;
        self.path
            .points()
            .all(|p| t.transform_point2(p).is_finite())
    }
}

/// The device-space outline of `shape` under `transform`: see [`outline`].
pub fn device_outline(
    shape: &Shape,
    transform: DAffine2,
    tolerance: f64,
    canvas: DVec2,
) -> Outline<'_> {
    outline(&shape.path, &shape.style, transform, tolerance, canvas)
}

/// The device-space outline of `path` painted with `style` under `transform`: the general
/// route every item takes unless its engine claims it as a primitive.
///
/// Strokes are outlined in user space (so the pen follows the transform, as SVG requires)
/// to half of `tolerance` device pixels and filled with the nonzero rule; dashes are made
/// only where they can reach the `canvas` (its size in device pixels). A stroked circle
/// (recognised from its geometry, see [`Primitive`]) is the exact ring between two circles,
/// or a disc when the pen is wider than its diameter.
pub fn outline<'a>(
    path: &'a Path,
    style: &Style,
    transform: DAffine2,
    tolerance: f64,
    canvas: DVec2,
) -> Outline<'a> {
    match style {
        Style::Fill(rule) => Outline {
            path: Cow::Borrowed(path),
            transform,
            rule: *rule,
        },
        Style::Stroke(stroke) => {
            let ring = Primitive::recognise(path, style, transform).and_then(|p| p.ring_outline());
            if let Some((path, rule)) = ring {
                return Outline {
                    path: Cow::Owned(path),
                    transform: DAffine2::IDENTITY,
                    rule,
                };
            }
            let m = transform.matrix2;
            let max_scale = m.x_axis.length().max(m.y_axis.length());
            let visible = canvas_in_user_space(transform, canvas);
            let outline = stroke_outline(path, stroke, 0.5 * tolerance / max_scale, visible);
            Outline {
                path: Cow::Owned(outline),
                transform,
                rule: FillRule::NonZero,
            }
        }
    }
}

/// The bounding box `(min, max)` in user space of the canvas `[0, w] × [0, h]` under the
/// inverse of `transform`, or `None` when the transform cannot be inverted.
pub(crate) fn canvas_in_user_space(transform: DAffine2, canvas: DVec2) -> Option<(DVec2, DVec2)> {
    let inverse = transform.inverse();
    if !inverse.is_finite() {
        return None;
    }
    let corners = [
        DVec2::ZERO,
        DVec2::new(canvas.x, 0.0),
        DVec2::new(0.0, canvas.y),
        canvas,
    ]
    .map(|c| inverse.transform_point2(c));
    let lo = corners.iter().fold(corners[0], |a, &c| a.min(c));
    let hi = corners.iter().fold(corners[0], |a, &c| a.max(c));
    Some((lo, hi))
}
