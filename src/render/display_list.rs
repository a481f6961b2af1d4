//! The scene flattened into paint order: what every renderer consumes.
//!
//! The walk over the scene tree yields layer pushes and pops (for group opacity) and the
//! draw items with their full device transform. Turning an item into a device-space outline
//! (stroking included) is [`device_outline`], which renderers call where it suits them — the
//! coverage engines call it on worker threads.

use crate::geometry::{stroke_outline, Path};
use crate::scene::{ElementKind, FillRule, Group, Node, Scene, Shape, Style};
use glam::{DAffine2, DVec2};

/// One step of painting.
#[derive(Clone, Copy, Debug)]
pub enum Command<'a> {
    /// Start a group whose children composite into a layer of their own.
    PushLayer,
    /// Composite the current layer with this opacity.
    PopLayer(f32),
    /// Draw an item with `transform` from its user space to device pixels.
    Draw {
        shape: &'a Shape,
        transform: DAffine2,
    },
}

/// The commands that paint `scene` at `scale` device pixels per scene pixel. Invisible items
/// (transparent, or under a singular or non-finite transform) are left out.
pub fn display_list(scene: &Scene, scale: f64) -> Vec<Command<'_>> {
    let device = DAffine2::from_scale(DVec2::splat(scale));
    let mut out = Vec::new();
    walk(&scene.root, device, &mut out);
    out
}

fn walk<'a>(group: &'a Group, device: DAffine2, out: &mut Vec<Command<'a>>) {
    for node in &group.children {
        match node {
            Node::Shape(shape) => {
                let transform = device * shape.transform;
                let visible = shape.color.a > 0.0
                    && transform.is_finite()
                    && transform.matrix2.determinant() != 0.0;
                if visible {
                    out.push(Command::Draw { shape, transform });
                }
            }
            Node::Group(g) if g.opacity >= 1.0 => walk(g, device, out),
            Node::Group(g) if g.opacity > 0.0 => {
                out.push(Command::PushLayer);
                walk(g, device, out);
                out.push(Command::PopLayer(g.opacity));
            }
            Node::Group(_) => {}
        }
    }
}

/// A draw item as a filled outline in device pixels.
#[derive(Clone, Debug)]
pub struct Outline {
    pub path: Path,
    pub rule: FillRule,
    pub kind: ElementKind,
    /// User space to device pixels.
    pub transform: DAffine2,
}

/// The device-space outline of `shape` under `transform`. Strokes are outlined in user space
/// (so the pen follows the transform, as SVG requires) to half of `tolerance` device pixels,
/// and filled with the nonzero rule; dashes are made only where they can reach the
/// `canvas` (its size in device pixels).
pub fn device_outline(
    shape: &Shape,
    transform: DAffine2,
    tolerance: f64,
    canvas: DVec2,
) -> Outline {
    let (path, rule) = match &shape.style {
        Style::Fill(rule) => (shape.path.transformed(&transform), *rule),
        Style::Stroke(style) => {
            if let ElementKind::Circle { cx, cy, r } = shape.kind {
                // A pen wider than the circle's diameter covers the whole disc of radius
                // r + w/2 (SVG's stroke is the union of the pen's normals); the stroker would
                // leave the inverted inner offset as a hole.
                if style.width >= 2.0 * r && style.dashes.iter().sum::<f64>() <= 0.0 {
                    let disc = Path::circle(cx, cy, r + 0.5 * style.width);
                    return Outline {
                        path: disc.transformed(&transform),
                        rule: FillRule::NonZero,
                        kind: shape.kind,
                        transform,
                    };
                }
            }
            let m = transform.matrix2;
            let max_scale = m.x_axis.length().max(m.y_axis.length());
            let visible = canvas_in_user_space(transform, canvas);
            let outline = stroke_outline(&shape.path, style, 0.5 * tolerance / max_scale, visible);
            (outline.transformed(&transform), FillRule::NonZero)
        }
    };
    Outline {
        path,
        rule,
        kind: shape.kind,
        transform,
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
