//! Markers (SVG 2 §13.7; SVG 1.1 §11.6): the content of a `marker` element drawn at the
//! vertices of a shape, expanded into ordinary scene items.
//!
//! A shape's vertices are the ends of its path data segments (an arc is one segment however
//! many cubics approximate it; a basic shape's are those of its SVG 2 equivalent path). The
//! first vertex takes `marker-start`, the last `marker-end`, every other one `marker-mid`,
//! closepath vertices included. At a vertex the marker's content is mapped by
//!
//! ```text
//! T(vertex) · R(θ) · S(k·sx, k·sy) · T(−refX, −refY)
//! ```
//!
//! where θ is the `orient` angle, k the shape's stroke width (`markerUnits="strokeWidth"`,
//! the default) or 1, and (sx, sy) the scale of the marker's viewBox into its
//! `markerWidth × markerHeight` viewport; the viewBox's translation cancels because the
//! reference point is pinned to the vertex. The viewport, `overflow` hidden by default, is a
//! clip that is not built: content reaching past it is reported (see `tree::Clip`).
//!
//! The content is built once per shape and marker property (its geometry cached as inside
//! `use`) and shared by every instance: an instance is a copy of the items with the
//! transform moved, its paths sharing their elements. The copies are charged to the budget
//! before they are made.
//!
//! The content inherits from the marker's own ancestors; its lengths resolve against the
//! referencing shape's viewport, and an invalid viewBox is ignored (as resvg does). Where
//! SVG and resvg 0.49 part ways, this follows SVG: a closed subpath's first and last
//! vertices bisect the closing and first segments (resvg takes one of them); closepath
//! vertices followed by another subpath take a mid marker (resvg draws none); an arc is one
//! vertex (resvg puts one at every cubic its arcs are cut into, past 90° or a radius of
//! about 367); zero-length segments take their neighbours' direction and a cubic's start
//! falls back to its second control point (resvg: angle 0, and the end point); the vertex
//! between a curve and a closepath bisects the two (resvg: the chord); and markers are not
//! drawn inside a marker's content (resvg only refuses the same marker again).

use super::clip::viewport_clip;
use super::path_data::parse_with_arcs;
use super::style::{length_attr, Computed};
use super::tree::{Ctx, Frame, Reader};
use super::units::{parse_aspect, parse_view_box, view_box_transform, Axis, Units};
use super::vertices::{bisector, inside_runs, quarter_arcs, vertices, Vertex};
use crate::budget::bytes_of;
use crate::geometry::{Path, PathEl};
use crate::scene::{ClipPath, ClipShape, ElementKind, Group, Mask, Node};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use roxmltree::Node as XNode;
use std::f64::consts::PI;
use std::ops::Range;
use std::sync::Arc;

/// The `orient` of a marker.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Orient {
    Auto,
    AutoStartReverse,
    /// A fixed angle, in radians.
    Angle(f64),
}

/// A marker element's viewport and placement attributes, in the referencing shape's units.
#[derive(Clone, Copy, Debug)]
struct View {
    reference: DVec2,
    stroke_units: bool,
    orient: Orient,
    /// The viewBox's scale into the viewport (1 without a viewBox).
    scale: DVec2,
    /// The viewport in content coordinates, when it clips (`overflow` hidden or scroll).
    clip: Option<(DVec2, DVec2)>,
}

impl View {
    /// The attributes of `marker`, or `None` when it draws nothing (`markerWidth` or
    /// `markerHeight` not positive).
    fn of(marker: XNode, u: &Units, clips: bool) -> Result<Option<View>> {
        let len = |name: &str, axis: Axis, default: f64| -> Result<f64> {
            Ok(length_attr(marker, name)?.map_or(default, |l| u.resolve(l, axis)))
        };
        let size = DVec2::new(
            len("markerWidth", Axis::X, 3.0)?,
            len("markerHeight", Axis::Y, 3.0)?,
        );
        if !(size.x > 0.0 && size.y > 0.0) {
            return Ok(None);
        }
        let reference = DVec2::new(len("refX", Axis::X, 0.0)?, len("refY", Axis::Y, 0.0)?);
        let orient = match marker.attribute("orient").map(str::trim) {
            Some("auto") => Orient::Auto,
            Some("auto-start-reverse") => Orient::AutoStartReverse,
            Some(v) => Orient::Angle(
                v.parse::<svgtypes::Angle>()
                    .map_or(0.0, |a| a.to_degrees().to_radians()),
            ),
            None => Orient::Angle(0.0),
        };
        // An invalid viewBox (or one of zero size) is ignored, as resvg does.
        let view_box = match marker.attribute("viewBox") {
            Some(v) => parse_view_box(v)?,
            None => None,
        };
        let into_viewport = match view_box {
            Some(vb) => {
                let par = parse_aspect(marker.attribute("preserveAspectRatio"));
                view_box_transform(vb, par, 0.0, 0.0, size.x, size.y)
            }
            None => DAffine2::IDENTITY,
        };
        let back = into_viewport.inverse();
        let (a, b) = (
            back.transform_point2(DVec2::ZERO),
            back.transform_point2(size),
        );
        Ok(Some(View {
            reference,
            stroke_units: marker.attribute("markerUnits") != Some("userSpaceOnUse"),
            orient,
            scale: DVec2::new(
                into_viewport.matrix2.x_axis.x,
                into_viewport.matrix2.y_axis.y,
            ),
            clip: clips.then(|| (a.min(b), a.max(b))),
        }))
    }

    /// The map from content coordinates to the shape's user space at `v`, for a marker
    /// `stroke` scale `k` (see the module docs); `start` for the first vertex, which
    /// `auto-start-reverse` turns around.
    fn placement(&self, v: &Vertex, k: f64, start: bool) -> DAffine2 {
        let direction = match (v.incoming, v.outgoing) {
            (Some(a), Some(b)) => bisector(a, b),
            (Some(d), None) | (None, Some(d)) => d.y.atan2(d.x),
            (None, None) => 0.0,
        };
        let angle = match self.orient {
            Orient::Auto => direction,
            Orient::AutoStartReverse if start => direction + PI,
            Orient::AutoStartReverse => direction,
            Orient::Angle(a) => a,
        };
        DAffine2::from_translation(v.at)
            * DAffine2::from_angle(angle)
            * DAffine2::from_scale(k * self.scale)
            * DAffine2::from_translation(-self.reference)
    }
}

/// Nodes and shapes in a tree of items (its size, as instances copy it).
pub(super) fn count(nodes: &[Node]) -> u64 {
    nodes
        .iter()
        .map(|n| match n {
            Node::Shape(_) => 1,
            Node::Group(g) => 1 + count(&g.children),
        })
        .sum()
}

/// A copy of `nodes` with every transform premultiplied by `by` (paths and dash arrays
/// shared with the original). An error when a transform becomes non-finite.
pub(super) fn moved(nodes: &[Node], by: DAffine2) -> Result<Vec<Node>> {
    nodes
        .iter()
        .map(|n| {
            Ok(match n {
                Node::Shape(s) => {
                    let mut s = s.clone();
                    s.transform = by * s.transform;
                    if !s.transform.is_finite() {
                        return Err(Error::InvalidNumber(
                            "<marker> or <pattern> instance transform is not finite".into(),
                        ));
                    }
                    Node::Shape(s)
                }
                Node::Group(g) => Node::Group(moved_group(g, by)?),
            })
        })
        .collect()
}

/// `g` moved by `by`, its clip and mask with it.
fn moved_group(g: &Group, by: DAffine2) -> Result<Group> {
    // Every field named, so that one added to groups is placed here too.
    Ok(Group {
        opacity: g.opacity,
        blend: g.blend,
        isolated: g.isolated,
        mask: match &g.mask {
            Some(m) => Some(Arc::new(Mask {
                kind: m.kind,
                content: moved_group(&m.content, by)?,
            })),
            None => None,
        },
        children: moved(&g.children, by)?,
        clip: g.clip.as_deref().map(|c| moved_clip(c, by)),
    })
}

/// `c` moved by `by`.
fn moved_clip(c: &ClipPath, by: DAffine2) -> Arc<ClipPath> {
    Arc::new(ClipPath {
        shapes: c
            .shapes
            .iter()
            .map(|s| ClipShape {
                transform: by * s.transform,
                clip: s.clip.as_deref().map(|c| moved_clip(c, by)),
                ..s.clone()
            })
            .collect(),
        clip: c.clip.as_deref().map(|c| moved_clip(c, by)),
    })
}

impl<'a, 'i> Reader<'a, 'i> {
    /// The items of the markers `ctx.style` asks for on `node`, whose geometry is `path` of
    /// `kind`: those of `marker-start`, then `marker-mid`, then `marker-end`. Nothing inside
    /// a marker's own content (markers are not drawn there), nor on a hidden shape.
    pub(super) fn markers(
        &mut self,
        node: XNode<'a, 'i>,
        path: &Path,
        kind: ElementKind,
        ctx: &Ctx,
    ) -> Result<Vec<Node>> {
        let refs = ctx.style.markers.clone();
        if self.in_marker || !ctx.style.visible || refs.iter().all(Option::is_none) {
            return Ok(Vec::new());
        }
        let budget = self.budget;
        let els = path.elements().len();
        let _vertices = budget.hold("marker vertices", bytes_of::<Vertex>(els))?;
        let list = match kind {
            ElementKind::Path => {
                // The path data again, for where its arcs are (this copy is dropped, and
                // its charge given back, once the vertices are known).
                let d = node.attribute("d").unwrap_or("");
                let (copy, runs) = parse_with_arcs(d, budget, true)?
                    .map_or((0, Vec::new()), |(p, r)| (p.elements().len(), r));
                let list = vertices(path, &|i| inside_runs(&runs, i));
                budget.release(bytes_of::<PathEl>(copy) + bytes_of::<Range<usize>>(runs.len()));
                list
            }
            ElementKind::Polyline | ElementKind::Polygon | ElementKind::Line { .. } => {
                vertices(path, &|_| false)
            }
            _ => vertices(path, &quarter_arcs(path)),
        };
        let n = list.len();
        let mut out = Vec::new();
        for (slot, id) in refs.iter().enumerate() {
            let Some(marker) = id.as_deref().and_then(|id| self.ids.get(id).copied()) else {
                continue;
            };
            let picks = match slot {
                0 => &list[..n.min(1)],
                1 => &list[n.min(1)..n.saturating_sub(1).max(n.min(1))],
                _ => &list[n.saturating_sub(1)..],
            };
            if !picks.is_empty() {
                self.instances(marker, picks, slot == 0, ctx, &mut out)?;
            }
        }
        Ok(out)
    }

    /// The instances of `marker` at `picks` (`start` for the start marker), appended to
    /// `out`: the content built once at the first vertex, then copied to the others, the
    /// copies charged first (every byte building the content charged, again per copy).
    fn instances(
        &mut self,
        marker: XNode<'a, 'i>,
        picks: &[Vertex],
        start: bool,
        ctx: &Ctx,
        out: &mut Vec<Node>,
    ) -> Result<()> {
        let s = &ctx.style;
        let mut style = self.defined_style(marker, &ctx.units)?;
        let Some(view) = View::of(marker, &ctx.units, !style.overflow_visible)? else {
            return Ok(());
        };
        let k = if view.stroke_units {
            s.stroke_width
        } else {
            1.0
        };
        if k.is_nan() || k <= 0.0 {
            return Ok(());
        }
        // Context paint resolves to the shape's own fill and stroke (SVG 2 §13.3.1).
        style.context = Some(s.as_context());
        let place = |v: &Vertex| ctx.transform * view.placement(v, k, start);
        let first = place(&picks[0]);
        if !first.is_finite() {
            return Err(Error::InvalidNumber(
                "<marker> transform is not finite".into(),
            ));
        }
        let viewport = view.clip.map(|(lo, hi)| viewport_clip(lo, hi, first));
        let frame = Frame {
            next: marker.first_element_child(),
            siblings: true,
            ctx: Ctx {
                transform: first,
                units: ctx.units,
                style,
            },
            out: Vec::new(),
            owner: marker.id(),
            use_size: None,
            layers: 0,
            viewport,
            clip_path: None,
        };
        let before = self.budget.used();
        self.in_marker = true;
        let content = self.walk(frame);
        self.in_marker = false;
        let content = content?;
        if content.is_empty() {
            return Ok(());
        }
        let built = self.budget.used().saturating_sub(before);
        let per_copy = built.max(count(&content) * super::tree::ITEM_BYTES);
        let copies = picks.len() as u64 - 1;
        self.budget
            .charge("marker instances", per_copy.saturating_mul(copies))?;
        let back = first.inverse();
        out.extend_from_slice(&content);
        for v in &picks[1..] {
            out.extend(moved(&content, place(v) * back)?);
        }
        Ok(())
    }

    /// The style the content of `node` inherits, for an element drawn where it is referenced
    /// (a marker, a mask): its own, computed down its ancestors from the root (properties
    /// inherit from where the element is, not from the element that references it), with
    /// `units`. Cached per element.
    pub(super) fn defined_style(&mut self, node: XNode<'a, 'i>, units: &Units) -> Result<Computed> {
        if let Some(s) = self.defined_styles.get(&node.id()) {
            return Ok(s.clone());
        }
        let chain: Vec<XNode> = node.ancestors().filter(|n| n.is_element()).collect();
        let _chain = self
            .budget
            .hold("an element's ancestors", bytes_of::<XNode>(chain.len()))?;
        let mut ctx = Ctx {
            transform: DAffine2::IDENTITY,
            units: *units,
            style: Computed::default(),
        };
        for n in chain.iter().rev() {
            ctx.style = self.style(*n, &ctx, units)?;
        }
        self.budget.charge("the table of defined styles", 512)?;
        self.defined_styles.insert(node.id(), ctx.style.clone());
        Ok(ctx.style)
    }
}
