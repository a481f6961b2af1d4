//! `mask`: the element's content becomes a [`Mask`] on the group of what it masks.
//!
//! The mask's region (`x`, `y`, `width`, `height` in `maskUnits`, by default
//! −10%, −10%, 120%, 120% of the masked element's bounding box) becomes an alpha mask on the
//! content holding one opaque rectangle, and a `mask` on the mask element masks that
//! rectangle in turn (resvg's order). The content is laid out in `maskContentUnits`: the
//! masked element's user space, or its bounding box. Its properties inherit from the mask
//! element's ancestors, not from the element it masks (SVG 1.1 §14.4; resvg alike).

use super::clip::bounds;
use super::style;
use super::tree::{Ctx, Frame, Reader};
use super::units::{Axis, Length, Units};
use crate::geometry::{FillRule, Path};
use crate::scene::{Color, Group, Mask, MaskKind, Node, Shape};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use std::sync::Arc;

/// Masks nested inside the content of masks, at most (each level is a walk of its own).
const MAX_MASK_DEPTH: usize = 16;

impl Reader<'_, '_> {
    /// `nodes` (an element's items, in canvas space) masked as `ctx.style` asks.
    pub fn masked(&mut self, nodes: Vec<Node>, ctx: &Ctx) -> Result<Vec<Node>> {
        let Some(id) = ctx.style.mask.clone() else {
            return Ok(nodes);
        };
        if nodes.is_empty() {
            return Ok(nodes);
        }
        let bbox = bounds(&nodes, ctx.transform);
        let mask = self.mask(&id, ctx, bbox)?;
        Ok(match nodes.as_slice() {
            [Node::Group(g)] if g.mask.is_none() => {
                let mut nodes = nodes;
                if let Node::Group(g) = &mut nodes[0] {
                    g.mask = Some(mask);
                }
                nodes
            }
            _ => vec![Node::Group(Group {
                mask: Some(mask),
                children: nodes,
                ..Group::default()
            })],
        })
    }

    /// The mask `id` for an element of user space `ctx` whose bounding box there is `bbox`.
    /// A mask that cannot apply (a cycle, an empty box with box units) masks everything.
    fn mask(&mut self, id: &str, ctx: &Ctx, bbox: Option<(DVec2, DVec2)>) -> Result<Arc<Mask>> {
        let nothing = || {
            Arc::new(Mask {
                kind: MaskKind::Alpha,
                content: Group::default(),
            })
        };
        let Some(&node) = self.ids.get(id) else {
            return Ok(nothing());
        };
        if self.active.contains(&node.id()) {
            return Ok(nothing());
        }
        if self.masks >= MAX_MASK_DEPTH {
            return Err(Error::Svg(format!(
                "masks nested more than {MAX_MASK_DEPTH} deep"
            )));
        }
        // The content inherits from the mask's ancestors, as resvg's does.
        let own = self.defined_style(node, &ctx.units)?;
        let box_units = |attr: &str, default: &str| {
            node.attribute(attr).unwrap_or(default).trim() == "objectBoundingBox"
        };
        let (region_in_box, content_in_box) = (
            box_units("maskUnits", "objectBoundingBox"),
            box_units("maskContentUnits", "userSpaceOnUse"),
        );
        let size = match bbox {
            Some((lo, hi)) if hi.x > lo.x && hi.y > lo.y => Some((lo, hi - lo)),
            _ => None,
        };
        let Some(to_box) = (match size {
            Some((lo, s)) => Some(DAffine2::from_translation(lo) * DAffine2::from_scale(s)),
            None if region_in_box || content_in_box => None,
            None => Some(DAffine2::IDENTITY),
        }) else {
            return Ok(nothing());
        };
        // The region, in user space or in the box.
        let length = |name: &str, default: f64, axis: Axis| -> Result<f64> {
            let l = style::length_attr(node, name)?;
            Ok(if region_in_box {
                l.map_or(default, |l| match l.unit {
                    super::units::Unit::Percent => l.n / 100.0,
                    _ => l.n,
                })
            } else {
                ctx.units
                    .resolve(l.unwrap_or(Length::percent(default * 100.0)), axis)
            })
        };
        let (x, y) = (length("x", -0.1, Axis::X)?, length("y", -0.1, Axis::Y)?);
        let (w, h) = (
            length("width", 1.2, Axis::X)?,
            length("height", 1.2, Axis::Y)?,
        );
        if !(w > 0.0 && h > 0.0) {
            return Ok(nothing());
        }
        let region_space = match region_in_box {
            true => ctx.transform * to_box,
            false => ctx.transform,
        };
        let region = Shape {
            transform: region_space,
            ..Shape::fill(Path::rect(x, y, w, h), FillRule::NonZero, Color::WHITE)
        };
        // The content, walked in its own frame.
        let content_space = match content_in_box {
            true => ctx.transform * to_box,
            false => ctx.transform,
        };
        if !content_space.is_finite() || !region_space.is_finite() {
            return Err(Error::InvalidNumber("mask transform is not finite".into()));
        }
        // `mask-type` is a presentation attribute of `mask` only.
        let alpha = own.mask_alpha || node.attribute("mask-type").map(str::trim) == Some("alpha");
        let kind = match alpha {
            true => MaskKind::Alpha,
            false => MaskKind::Luminance,
        };
        let inner = own.mask.clone();
        // Mask content is expanded for every element it masks: its elements count with
        // those `use` expands, and share geometry as they do.
        self.masks += 1;
        self.uses += 1;
        let children = self.walk(Frame {
            next: node.first_element_child(),
            siblings: true,
            ctx: Ctx {
                transform: content_space,
                units: Units {
                    font_size: own.font_size,
                    ..ctx.units
                },
                style: own,
            },
            out: Vec::new(),
            owner: node.id(),
            use_size: None,
            layers: 0,
            viewport: None,
            clip_path: None,
        });
        let nested = match (&children, inner) {
            (Ok(_), Some(inner)) => {
                self.active.insert(node.id());
                let m = self.mask(&inner, ctx, bbox);
                self.active.remove(&node.id());
                Some(m)
            }
            _ => None,
        };
        self.masks -= 1;
        self.uses -= 1;
        let children = children?;
        let region_mask = Mask {
            kind: MaskKind::Alpha,
            content: Group {
                children: vec![Node::Shape(region)],
                mask: nested.transpose()?,
                ..Group::default()
            },
        };
        Ok(Arc::new(Mask {
            kind,
            content: Group {
                children,
                mask: Some(Arc::new(region_mask)),
                ..Group::default()
            },
        }))
    }
}
