//! Clipping: `clipPath` elements made into scene [`ClipPath`]s for the elements whose
//! `clip-path` names them, and the clip rectangles of nested viewports.
//!
//! As resvg reads them: a clip path's shapes are its shape children and its `use` children
//! that name a shape directly (`text` is not supported and is reported), each filled by its
//! own `clip-rule`, skipped when not displayed or not visible; `clipPathUnits` of
//! `objectBoundingBox` maps the unit square onto the referencing element's bounding box in
//! its user space (an element with an empty box is not drawn); the clip path's
//! `transform` comes before that mapping. `clip-path` on the clip path (and on its
//! children) intersects it with another clip path. A reference back to a clip path being
//! built (a cycle) is left out, as resvg does; a reference to no element draws the element
//! unclipped and one to an element that is not a `clipPath` does not draw it (see
//! [`ClipLink`]).

use super::dashes::largest_scale;
use super::style::ClipLink;
use super::tree::{href, Ctx, Reader};
use super::units::Units;
use super::{is_svg, shapes};
use crate::geometry::{FillRule, Path};
use crate::scene::{ClipPath, ClipShape, Group, LineCap, LineJoin, Node, Shape, Style};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use roxmltree::Node as XNode;
use std::sync::Arc;

/// Clip paths nested (one naming another in its `clip-path`) deeper than this are refused.
pub(crate) const MAX_CLIP_DEPTH: usize = 64;

/// Clip shapes built over a document, at most (clip paths naming others from several of
/// their shapes, each in another user space, would otherwise grow exponentially).
pub(crate) const MAX_CLIP_SHAPES: usize = 1 << 16;

/// A `clip-path` to resolve once the element's content is known: the clip path's id, the
/// element's user space (to canvas) and its lengths.
#[derive(Clone, Debug)]
pub(super) struct ClipRequest {
    pub id: String,
    pub space: DAffine2,
    pub units: Units,
}

impl ClipRequest {
    /// The request of an element with `link`, drawn in user space `space`.
    pub fn of(link: &ClipLink, space: DAffine2, units: Units) -> Option<ClipRequest> {
        match link {
            ClipLink::To(id) => Some(ClipRequest {
                id: id.clone(),
                space,
                units,
            }),
            _ => None,
        }
    }
}

/// `nodes` drawn inside `clip`.
pub(super) fn clipped(nodes: Vec<Node>, clip: Arc<ClipPath>) -> Vec<Node> {
    if nodes.is_empty() {
        return nodes;
    }
    vec![Node::Group(Group {
        children: nodes,
        clip: Some(clip),
        ..Group::default()
    })]
}

/// The clip of a viewport: the rectangle `lo..hi` in the space `space` maps to the canvas.
pub(super) fn viewport_clip(lo: DVec2, hi: DVec2, space: DAffine2) -> Arc<ClipPath> {
    let path = Path::rect(lo.x, lo.y, hi.x - lo.x, hi.y - lo.y);
    Arc::new(ClipPath {
        shapes: vec![ClipShape {
            transform: space,
            ..ClipShape::new(path, FillRule::NonZero)
        }],
        clip: None,
    })
}

/// Path elements checked against viewport rectangles over a document, at most; past it,
/// every viewport clip is kept (correct, only slower).
const MAX_VIEWPORT_WORK: u64 = 1 << 24;

/// Whether the viewport clip `viewport` (made by [`viewport_clip`]) can change what `nodes`
/// (canvas space) paint: false when all of it lies inside the rectangle, so the clip can be
/// left out with the same picture. Items count by their [`painted_bounds`]. `work` counts the path elements looked at over the document.
pub(super) fn viewport_matters(viewport: &ClipPath, nodes: &[Node], work: &mut u64) -> bool {
    let [rect] = viewport.shapes.as_slice() else {
        return true;
    };
    let (Some((lo, hi)), inverse) = (rect.path.bounds(), rect.transform.inverse()) else {
        return true;
    };
    if !inverse.is_finite() {
        return true;
    }
    let mut stack: Vec<&[Node]> = vec![nodes];
    while let Some(list) = stack.pop() {
        for n in list {
            let shape = match n {
                Node::Group(g) => {
                    stack.push(&g.children);
                    continue;
                }
                Node::Shape(s) => s,
            };
            *work += shape.path.elements().len() as u64;
            if *work > MAX_VIEWPORT_WORK {
                return true;
            }
            let (a, b) = painted_bounds(shape, inverse * shape.transform);
            if !(a.x >= lo.x && a.y >= lo.y && b.x <= hi.x && b.y <= hi.y) {
                return true;
            }
        }
    }
    false
}

/// A box holding what `shape` paints, in the space `m` maps its user space to: the exact
/// bounds of its curves, for a stroke grown by the pen's reach (half the width, times the
/// miter limit for miter joins or √2 for square caps, stretched by the map's largest
/// scale: an upper bound).
pub(super) fn painted_bounds(shape: &Shape, m: DAffine2) -> (DVec2, DVec2) {
    let reach = match &shape.style {
        Style::Fill(_) => 0.0,
        Style::Stroke(st) => {
            let join = match st.join {
                LineJoin::Miter => st.miter_limit.max(1.0),
                _ => 1.0,
            };
            let cap = match st.cap {
                LineCap::Square => std::f64::consts::SQRT_2,
                _ => 1.0,
            };
            0.5 * st.width * join.max(cap) * largest_scale(m)
        }
    };
    let (a, b) = curve_bounds(&shape.path, m);
    (a - reach, b + reach)
}

impl<'a, 'i> Reader<'a, 'i> {
    /// The clip path `request` names for an element drawing `nodes` (canvas space), or
    /// `None` when the reference closes a cycle (left out).
    pub(super) fn resolve_clip(
        &mut self,
        request: &ClipRequest,
        nodes: &[Node],
    ) -> Result<Option<Arc<ClipPath>>> {
        self.clip_in_box(request, bounds(nodes, request.space))
    }

    /// [`Reader::resolve_clip`] for an element whose bounding box in its user space is
    /// `bbox`.
    fn clip_in_box(
        &mut self,
        request: &ClipRequest,
        bbox: Option<(DVec2, DVec2)>,
    ) -> Result<Option<Arc<ClipPath>>> {
        let Some(&node) = self.ids.get(request.id.as_str()) else {
            return Ok(None);
        };
        if self.clip_active.contains(&node.id()) {
            return Ok(None);
        }
        if self.clip_active.len() >= MAX_CLIP_DEPTH {
            return Err(Error::Svg(format!(
                "clip paths nested too deep: more than {MAX_CLIP_DEPTH} naming one another"
            )));
        }
        let corners = bbox.map(|(lo, hi)| [lo.x, lo.y, hi.x, hi.y].map(f64::to_bits));
        let key = (node.id(), bits(request.space), corners);
        if let Some(known) = self.clip_cache.get(&key) {
            return Ok(known.clone());
        }
        self.clip_active.insert(node.id());
        let made = self.build_clip(node, request, bbox);
        self.clip_active.remove(&node.id());
        let made = made?;
        self.clip_cache.insert(key, made.clone());
        Ok(made)
    }

    /// The clip path of element `node` for `request`, the element's bounding box being
    /// `bbox` in its user space.
    fn build_clip(
        &mut self,
        node: XNode<'a, 'i>,
        request: &ClipRequest,
        bbox: Option<(DVec2, DVec2)>,
    ) -> Result<Option<Arc<ClipPath>>> {
        let units = request.units;
        let top = Ctx {
            transform: request.space,
            units,
            style: Default::default(),
        };
        let style = self.style(node, &top, &units)?;
        let mut space = request.space * style.placed_transform(&units, None);
        if node.attribute("clipPathUnits") == Some("objectBoundingBox") {
            let Some((lo, hi)) = bbox.filter(|(lo, hi)| hi.x > lo.x && hi.y > lo.y) else {
                return Ok(Some(Arc::new(ClipPath::default())));
            };
            space *= DAffine2::from_translation(lo) * DAffine2::from_scale(hi - lo);
        }
        // The clip path's own clip is in the element's user space, with its bounding box.
        let own = match &style.clip_path {
            ClipLink::Invalid => return Ok(Some(Arc::new(ClipPath::default()))),
            link => match ClipRequest::of(link, request.space, units) {
                Some(r) => self.clip_in_box(&r, bbox)?,
                None => None,
            },
        };
        let ctx = Ctx {
            transform: space,
            units,
            style,
        };
        let mut shapes = Vec::new();
        for child in node.children().filter(|c| is_svg(*c)) {
            if let Some(shape) = self.clip_child(child, &ctx)? {
                self.clip_shapes += 1;
                if self.clip_shapes > MAX_CLIP_SHAPES {
                    return Err(Error::Svg(format!(
                        "clip paths expand to more than {MAX_CLIP_SHAPES} shapes"
                    )));
                }
                self.budget
                    .charge("clip path shapes", std::mem::size_of::<ClipShape>() as u64)?;
                shapes.push(shape);
            }
        }
        Ok(Some(Arc::new(ClipPath { shapes, clip: own })))
    }

    /// One child of a clip path as a clip shape, if it is one that draws.
    fn clip_child(&mut self, child: XNode<'a, 'i>, ctx: &Ctx) -> Result<Option<ClipShape>> {
        let name = child.tag_name().name();
        if name == "text" {
            self.report("text");
            return Ok(None);
        }
        if !(shapes::SHAPES.contains(&name) || name == "use") || !Self::conditions(child) {
            return Ok(None);
        }
        let style = self.style(child, ctx, &ctx.units)?;
        if style.display_none || style.clip_path == ClipLink::Invalid {
            return Ok(None);
        }
        let mut transform = ctx.transform * style.placed_transform(&ctx.units, None);
        let (shape, shape_style) = if name == "use" {
            let Some(target) = href(child)
                .and_then(|h| h.trim().strip_prefix('#'))
                .and_then(|id| self.ids.get(id).copied())
            else {
                return Ok(None);
            };
            let target_name = target.tag_name().name();
            if target_name == "text" {
                self.report("text");
                return Ok(None);
            }
            if !is_svg(target) || !shapes::SHAPES.contains(&target_name) {
                return Ok(None);
            }
            let at =
                |n: &str, axis| -> Result<f64> {
                    Ok(super::style::length_attr(child, n)?
                        .map_or(0.0, |l| ctx.units.resolve(l, axis)))
                };
            let (x, y) = (
                at("x", super::units::Axis::X)?,
                at("y", super::units::Axis::Y)?,
            );
            transform *= DAffine2::from_translation(DVec2::new(x, y));
            let use_ctx = Ctx {
                transform,
                units: ctx.units,
                style: style.clone(),
            };
            let target_style = self.style(target, &use_ctx, &ctx.units)?;
            if target_style.display_none {
                return Ok(None);
            }
            transform *= target_style.placed_transform(&ctx.units, None);
            (target, target_style)
        } else {
            (child, style.clone())
        };
        if !shape_style.visible {
            return Ok(None);
        }
        if shape_style.aliased {
            // resvg aliases these; clip regions are drawn antialiased here.
            self.report(
                "shape-rendering crispEdges or optimizeSpeed in a clip path (drawn antialiased)",
            );
        }
        let Some((path, _)) = shapes::geometry(shape, &ctx.units, self.budget)? else {
            return Ok(None);
        };
        if !transform.is_finite() {
            return Err(Error::InvalidNumber(format!(
                "<{name}> transform in a clip path is not finite"
            )));
        }
        // The child's own clip path, in its user space and with its bounding box.
        let mut clip = None;
        if let Some(request) = ClipRequest::of(&style.clip_path, transform, ctx.units) {
            let (lo, hi) = curve_bounds(&path, DAffine2::IDENTITY);
            let bbox = (lo.x <= hi.x && lo.y <= hi.y).then_some((lo, hi));
            clip = self.clip_in_box(&request, bbox)?;
        }
        Ok(Some(ClipShape {
            path,
            transform,
            rule: shape_style.clip_rule,
            clip,
            stroke: None,
        }))
    }
}

/// The bits of an affine map, a key for the clip cache.
fn bits(m: DAffine2) -> [u64; 6] {
    m.to_cols_array().map(f64::to_bits)
}

/// The bounding box of the geometry of `nodes` (canvas space) in the user space `space`
/// maps to the canvas (the object bounding box: paths only, no stroke), or `None` when
/// they hold no point or `space` cannot be inverted.
pub(super) fn bounds(nodes: &[Node], space: DAffine2) -> Option<(DVec2, DVec2)> {
    let inverse = space.inverse();
    if !inverse.is_finite() {
        return None;
    }
    let (lo, hi) = shapes_bounds(nodes, inverse, &|s, m| curve_bounds(&s.path, m));
    (lo.x <= hi.x && lo.y <= hi.y).then_some((lo, hi))
}

/// The union of `each(shape, inverse · shape.transform)` over the shapes of `nodes`
/// (canvas space), groups entered: a box in the space `inverse` maps canvas space to,
/// inverted when there are no shapes.
pub(super) fn shapes_bounds(
    nodes: &[Node],
    inverse: DAffine2,
    each: &dyn Fn(&Shape, DAffine2) -> (DVec2, DVec2),
) -> (DVec2, DVec2) {
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    let mut stack: Vec<&[Node]> = vec![nodes];
    while let Some(list) = stack.pop() {
        for n in list {
            match n {
                Node::Group(g) => stack.push(&g.children),
                Node::Shape(s) => {
                    let (a, b) = each(s, inverse * s.transform);
                    (lo, hi) = (lo.min(a), hi.max(b));
                }
            }
        }
    }
    (lo, hi)
}

/// The bounding box of `path` under `m`, exact for its curves (an affine map takes a Bézier
/// to the Bézier of the mapped control points, and kurbo finds its extrema); empty paths
/// give an inverted box.
pub(super) fn curve_bounds(path: &Path, m: DAffine2) -> (DVec2, DVec2) {
    use crate::geometry::PathEl as E;
    use kurbo::{CubicBez, Line, ParamCurveExtrema, Point, QuadBez};
    let k = |p: DVec2| {
        let q = m.transform_point2(p);
        Point::new(q.x, q.y)
    };
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    let (mut start, mut current) = (Point::ZERO, Point::ZERO);
    for el in path.elements() {
        let b = match *el {
            E::MoveTo(p) => {
                (start, current) = (k(p), k(p));
                Line::new(current, current).bounding_box()
            }
            E::LineTo(p) => Line::new(current, k(p)).bounding_box(),
            E::QuadTo(c, p) => QuadBez::new(current, k(c), k(p)).bounding_box(),
            E::CubicTo(c1, c2, p) => CubicBez::new(current, k(c1), k(c2), k(p)).bounding_box(),
            E::Close => Line::new(current, start).bounding_box(),
        };
        current = match *el {
            E::MoveTo(p) | E::LineTo(p) | E::QuadTo(_, p) | E::CubicTo(_, _, p) => k(p),
            E::Close => start,
        };
        lo = lo.min(DVec2::new(b.x0, b.y0));
        hi = hi.max(DVec2::new(b.x1, b.y1));
    }
    (lo, hi)
}
