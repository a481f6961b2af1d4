//! `pattern` paint servers, expanded into scene items the pipeline already draws exactly.
//!
//! A pattern paints a shape with copies of its content, one per cell of a lattice of tiles
//! (SVG 1.1 §13.3). In the shape's user space, the content of the cell (i, j) is placed by
//!
//! ```text
//! patternTransform · T(x + i·width, y + j·height) · V
//! ```
//!
//! where `x, y, width, height` is the tile in `patternUnits` (the shape's bounding box by
//! default, `lo + f·size`; or user space) and `V` maps content coordinates into the tile: the
//! `viewBox` with `preserveAspectRatio` onto `[0, width] × [0, height]`, else a scale by the
//! bounding box's size for `patternContentUnits="objectBoundingBox"`, else the identity. Each
//! copy shows only inside its tile (overflow is hidden, as resvg and browsers draw it).
//! Attributes the pattern lacks, and its content when it has no element children, come from
//! the pattern its `href` names, down the chain (cut at a cycle, which is reported, or after
//! [`MAX_CHAIN`] links); a `transform` property stands for `patternTransform` when no link
//! has the attribute. The content inherits from the pattern element's ancestors (as marker
//! content does) and is laid out against the shape's viewport.
//!
//! Two routes, chosen per painted shape from the cells that meet the shape's bounds (the
//! stroke's reach included) and, outside markers and other patterns, the canvas:
//!
//! - **Instances**, for at most [`MAX_PATTERN_TILES`] cells: the shape becomes a group
//!   clipped to its fill region (or to the stroke's outline, a stroked [`ClipShape`] the
//!   render outlines at its own tolerance), holding one copy of the content per cell (built
//!   once, its geometry shared, the copies charged to the budget before they are made). The
//!   pipeline intersects clips exactly (`exact`, `exact-scene`) or per sample, so this is the
//!   box-filtered pattern with no new math, at any output size. Content that stays inside
//!   its tile needs no tile clip; content reaching `k` cells past its tile is split into
//!   `(k + 1)²` classes of cells `k + 1` apart (at most [`MAX_TILE_CLASSES`]), each clipped
//!   to the union of its tiles (one path), so no copy shows in a neighbour's tile. The
//!   group is a layer when the paint's opacity is below 1 or the content blends (a tile is
//!   drawn on its own, so blend modes inside it see only the tile). Only the items of the
//!   content that reach past the tile take the tile clip, and copies in cells wholly inside
//!   the region (found on the lattice, see [`cells`]) are left out of the clip to it:
//!   `exact-scene` resolves unclipped items sharing a pixel exactly, while a clipped item
//!   composites as alpha with the others partial in its pixel (see
//!   `scene_methods::exact_scene`), so tiles finer than a pixel conflate only in the cells
//!   along the region's edge (and `exact`, compositing every item as alpha, everywhere).
//! - **Mean colour**, past [`MAX_PATTERN_TILES`] cells when a tile is at most
//!   [`MEAN_TILE_DIAMETER`] scene pixels across: the shape is filled with the tile's mean
//!   colour, the limit of the box filter over many periods. One tile's content is rendered
//!   with `exact-scene` into [`MEAN_SAMPLES`]² pixels spanning the tile (the pixels
//!   partition the tile, so their mean is the exact mean for solid paints and content
//!   without clips of its own) and averaged in
//!   premultiplied sRGB values (under `--linear` the mean of the linear values differs).
//!   Error: over a pixel square B of side 1, the cells wholly inside B contribute exactly
//!   their mean; the parts of the others lie within d (the tile's diameter in pixels) of
//!   B's edge, an area of at most 4d, so every channel is off by at most
//!   `4·d·max|C − C̄| ≤ 4d` (and by `a + b` for an axis-aligned lattice of cell sides a, b ≤ 1,
//!   whose whole periods fill B but for one strip per axis); a whole number of periods
//!   across B makes it exact. The route is decided at the scene's own size: zoomed in by Z
//!   the bound is 4·d·Z.
//! - Past [`MAX_PATTERN_TILES`] cells of coarser tiles the document is refused.
//!
//! A pattern whose tile is empty, that has no content, or that needs a bounding box the
//! shape lacks draws the paint's fallback (as resvg does). A pattern used inside its own
//! content paints nothing there (reported); patterns nested deeper than
//! [`MAX_PATTERN_DEPTH`] are refused.

mod cells;

use super::clip::{curve_bounds, painted_bounds, shapes_bounds};
use super::gradient::MAX_CHAIN;
use super::is_svg;
use super::markers::{count, moved};
use super::paint::{fallback_paint, resolve_context, Paint};
use super::shapes::pen;
use super::style::Computed;
use super::tree::{href, Ctx, Frame, Reader};
use super::units::{
    parse_aspect, parse_length, parse_transform, parse_view_box, view_box_transform, Axis, Length,
    Unit, Units, ViewBox,
};
use super::MAX_USE_ELEMENTS;
use crate::budget::bytes_of;
use crate::geometry::{FillRule, Path, PathEl};
use crate::pipeline::canvas_in_user_space;
use crate::scene::{
    BlendMode, ClipPath, ClipShape, Color, ElementKind, Group, Node, Scene, Shape, StrokeStyle,
    Style,
};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use roxmltree::{Node as XNode, NodeId};
use std::sync::Arc;
use svgtypes::AspectRatio;

/// Cells one painted shape may expand to; past it the mean colour is drawn (fine tiles) or
/// the document refused.
pub(crate) const MAX_PATTERN_TILES: u64 = 1 << 16;
/// The largest tile diameter, in scene pixels, drawn as its mean colour when the cells are
/// too many to expand (the error bound is 4× this, see the module docs).
pub(crate) const MEAN_TILE_DIAMETER: f64 = 0.25;
/// Pixels per side of the buffer a tile is rendered into for its mean colour.
pub(crate) const MEAN_SAMPLES: u32 = 16;
/// Patterns whose content paints with patterns, nested at most.
pub(crate) const MAX_PATTERN_DEPTH: usize = 64;
/// Classes of cells (one tile clip each) content overflowing its tile may need, at most.
pub(crate) const MAX_TILE_CLASSES: u64 = 256;

/// The items standing for a shape's fill and stroke, where patterns paint them.
pub(crate) type Servers = [Option<Vec<Node>>; 2];

/// A pattern element with its `href` chain resolved.
struct Definition<'a, 'i> {
    /// `patternUnits="userSpaceOnUse"`.
    user_space: bool,
    /// `patternContentUnits="objectBoundingBox"`.
    content_box: bool,
    /// `patternTransform`, if a link has it.
    transform: Option<DAffine2>,
    /// `x`, `y`, `width`, `height`.
    rect: [Option<Length>; 4],
    view_box: Option<ViewBox>,
    aspect: AspectRatio,
    /// The link whose children are the content.
    content: Option<XNode<'a, 'i>>,
}

/// What a pattern paints on a shape.
enum Drawn {
    /// These items (the clipped group of instances).
    Items(Vec<Node>),
    /// Its mean colour.
    Mean(Color),
    Nothing,
    /// It cannot paint (no content, an empty tile, no bounding box where one is needed):
    /// the paint's fallback is drawn, as resvg does.
    Invalid,
}

/// The region a pattern paints: a shape's fill (by `rule`) or its stroke (with `pen`).
struct Region<'p> {
    path: &'p Path,
    transform: DAffine2,
    rule: FillRule,
    pen: Option<StrokeStyle>,
}

/// A length in bounding-box units: a fraction of `size` from `lo` (percentages and plain
/// numbers; other units resolve as user lengths).
fn in_box(l: Length, lo: f64, size: f64, units: &Units, axis: Axis) -> f64 {
    match l.unit {
        Unit::Percent => lo + size * l.n / 100.0,
        Unit::None => lo + size * l.n,
        _ => lo + units.resolve(l, axis),
    }
}

/// Whether any group in `nodes` blends with what lies below it.
fn blends(nodes: &[Node]) -> bool {
    nodes.iter().any(|n| match n {
        Node::Shape(_) => false,
        Node::Group(g) => g.blend != BlendMode::Normal || blends(&g.children),
    })
}

/// The box of the image of `lo..hi` under `m`.
fn mapped_box(m: DAffine2, lo: DVec2, hi: DVec2) -> (DVec2, DVec2) {
    let c = [lo, DVec2::new(hi.x, lo.y), DVec2::new(lo.x, hi.y), hi].map(|p| m.transform_point2(p));
    let a = c.iter().fold(c[0], |a, &p| a.min(p));
    let b = c.iter().fold(c[0], |a, &p| a.max(p));
    (a, b)
}

/// How many tiles past its own content reaching `lo..hi` (tile space) extends along one
/// axis, for a tile of side `side`.
fn overflow_cells(lo: f64, hi: f64, side: f64) -> f64 {
    let past = (-lo).max(hi - side).max(0.0);
    (past / side).ceil()
}

impl<'a, 'i> Reader<'a, 'i> {
    /// The items of a shape's fill and stroke where a pattern paints them, and the style
    /// the rest of the shape is drawn with (its pattern paints replaced: by nothing where
    /// the items stand for them, by the mean colour or by nothing), or `None` when no
    /// pattern paints the shape. `name` is the element's, `path` its geometry.
    pub(super) fn servers(
        &mut self,
        name: &str,
        path: &Path,
        ctx: &Ctx,
    ) -> Result<(Servers, Option<Computed>)> {
        let s = &ctx.style;
        let t = ctx.transform;
        let paints = [
            resolve_context(s.fill, s.color, s.context),
            resolve_context(s.stroke, s.color, s.context),
        ];
        let wanted = [name != "line", s.stroke_width > 0.0];
        let any = (0..2).any(|k| wanted[k] && matches!(paints[k], Paint::Pattern(..)));
        if !any || !t.is_finite() || t.matrix2.determinant() == 0.0 || !s.visible {
            return Ok(([None, None], None));
        }
        let mut style = s.clone();
        let mut servers = [None, None];
        for k in 0..2 {
            let Paint::Pattern(id, fallback) = paints[k] else {
                continue;
            };
            if !wanted[k] {
                continue;
            }
            let (pen, opacity) = if k == 0 {
                (None, s.fill_opacity)
            } else {
                let on = (self.canvas, self.budget);
                let (pen, fraction) = pen(name, path, t, s, &mut self.patterns, on)?;
                (Some(pen), s.stroke_opacity * fraction)
            };
            let region = Region {
                path,
                transform: t,
                rule: s.fill_rule,
                pen,
            };
            let replacement = match self.doc.get_node(id) {
                None => fallback_paint(fallback),
                Some(node) => match self.pattern(node, &region, ctx.units, opacity)? {
                    Drawn::Items(nodes) => {
                        servers[k] = Some(nodes);
                        Paint::None
                    }
                    Drawn::Mean(c) => Paint::Color(c),
                    Drawn::Nothing => Paint::None,
                    Drawn::Invalid => fallback_paint(fallback),
                },
            };
            if k == 0 {
                style.fill = replacement;
            } else {
                style.stroke = replacement;
            }
        }
        Ok((servers, Some(style)))
    }

    /// Pattern `node` painted on `region` with `opacity`, lengths resolved with `units`.
    fn pattern(
        &mut self,
        node: XNode<'a, 'i>,
        region: &Region,
        units: Units,
        opacity: f32,
    ) -> Result<Drawn> {
        if self.pattern_stack.contains(&node.id()) {
            self.report("a pattern painting inside its own content (drawn as none)");
            return Ok(Drawn::Nothing);
        }
        if self.pattern_stack.len() >= MAX_PATTERN_DEPTH {
            return Err(Error::Svg(format!(
                "patterns nested more than {MAX_PATTERN_DEPTH} deep (each painting the next one's content)"
            )));
        }
        let def = self.definition(node)?;
        let Some(holder) = def.content else {
            return Ok(Drawn::Invalid);
        };
        // The tile, in pattern space.
        let (blo, bhi) = curve_bounds(region.path, DAffine2::IDENTITY);
        let size = bhi - blo;
        let has_box = size.x > 0.0 && size.y > 0.0 && size.is_finite();
        let needs_box = !def.user_space || (def.content_box && def.view_box.is_none());
        if needs_box && !has_box {
            return Ok(Drawn::Invalid);
        }
        let axes = [Axis::X, Axis::Y, Axis::X, Axis::Y];
        let mut v = [0.0; 4];
        for k in 0..4 {
            let (lo, side) = match k {
                0 => (blo.x, size.x),
                1 => (blo.y, size.y),
                2 => (0.0, size.x),
                _ => (0.0, size.y),
            };
            let l = def.rect[k].unwrap_or(Length {
                n: 0.0,
                unit: Unit::None,
            });
            v[k] = if def.user_space {
                units.resolve(l, axes[k])
            } else {
                in_box(l, lo, side, &units, axes[k])
            };
        }
        let [x, y, w, h] = v;
        if !(w > 0.0 && h > 0.0 && x.is_finite() && y.is_finite() && (w * h).is_finite()) {
            return Ok(Drawn::Invalid);
        }
        let (into_tile, units) = match def.view_box {
            Some(vb) => (
                view_box_transform(vb, def.aspect, 0.0, 0.0, w, h),
                Units {
                    viewport: DVec2::new(vb.w, vb.h),
                    ..units
                },
            ),
            None if def.content_box => (DAffine2::from_scale(size), units),
            None => (DAffine2::IDENTITY, units),
        };
        let transform = match def.transform {
            Some(t) => t,
            None => self
                .defined_style(node, &units)?
                .placed_transform(&units, None),
        };
        // Pattern space to the canvas.
        let space = region.transform * transform;
        let inverse = transform.inverse();
        if !space.is_finite() || space.matrix2.determinant() == 0.0 || !inverse.is_finite() {
            return Ok(Drawn::Nothing);
        }
        // The cells meeting what the shape can paint (of the canvas, where no copies of
        // these items are made elsewhere).
        let outline = Shape {
            path: region.path.clone(),
            transform: DAffine2::IDENTITY,
            style: match &region.pen {
                Some(p) => Style::Stroke(p.clone()),
                None => Style::Fill(region.rule),
            },
            paint: Color::BLACK.into(),
            kind: ElementKind::Path,
            antialias: true,
        };
        let (mut rlo, mut rhi) = painted_bounds(&outline, DAffine2::IDENTITY);
        if self.pattern_stack.is_empty() && !self.in_marker {
            if let Some((clo, chi)) = canvas_in_user_space(region.transform, self.canvas) {
                (rlo, rhi) = (rlo.max(clo), rhi.min(chi));
            }
        }
        if !(rlo.x <= rhi.x && rlo.y <= rhi.y) {
            return Ok(Drawn::Nothing);
        }
        let (plo, phi) = mapped_box(inverse, rlo, rhi);
        let first = DVec2::new(((plo.x - x) / w).floor(), ((plo.y - y) / h).floor());
        let end = DVec2::new(((phi.x - x) / w).ceil(), ((phi.y - y) / h).ceil());
        let cells = (end - first).max(DVec2::ONE);
        let place =
            |i: f64, j: f64| space * DAffine2::from_translation(DVec2::new(x + i * w, y + j * h));
        let m = space.matrix2;
        let (a, b) = (m * DVec2::new(w, 0.0), m * DVec2::new(0.0, h));
        let diameter = (a + b).length().max((a - b).length());
        let n = cells.x * cells.y;
        if n.is_nan() || n > MAX_PATTERN_TILES as f64 {
            if diameter <= MEAN_TILE_DIAMETER {
                let at = place(first.x, first.y);
                return self.mean(node, holder, at, into_tile, (w, h), units);
            }
            return Err(Error::Svg(format!(
                "a <pattern> needs {n:.0} tiles of {diameter:.3} px here: more than {MAX_PATTERN_TILES}, and too coarse to draw as their mean colour (at most {MEAN_TILE_DIAMETER} px)"
            )));
        }
        // The cells whose tile (in user space) meets the region.
        let (ni, nj) = (cells.x as u64, cells.y as u64);
        let mut lattice = Vec::new();
        self.budget
            .charge("pattern cells", bytes_of::<(u64, u64)>(n as usize))?;
        for j in 0..nj {
            for i in 0..ni {
                let at = DVec2::new(first.x + i as f64, first.y + j as f64);
                let (lo, hi) = mapped_box(
                    transform,
                    DVec2::new(x, y) + at * DVec2::new(w, h),
                    DVec2::new(x, y) + (at + 1.0) * DVec2::new(w, h),
                );
                if lo.x <= rhi.x && lo.y <= rhi.y && hi.x >= rlo.x && hi.y >= rlo.y {
                    lattice.push((i, j));
                }
            }
        }
        // The content, built in the first cell; the others take copies.
        let Some(&(i0, j0)) = lattice.first() else {
            return Ok(Drawn::Nothing);
        };
        let place0 = place(first.x + i0 as f64, first.y + j0 as f64);
        let before = self.budget.used();
        let content = self.content(node, holder, place0 * into_tile, units)?;
        if content.is_empty() {
            return Ok(Drawn::Nothing);
        }
        let built = self.budget.used().saturating_sub(before);
        let copies = lattice.len() as u64 - 1;
        let items = count(&content);
        self.instances = self
            .instances
            .saturating_add((items.saturating_mul(copies)).min(usize::MAX as u64) as usize);
        if self.instances > MAX_USE_ELEMENTS {
            return Err(Error::Svg(format!(
                "<use> references, masks, markers and patterns expand to more than {MAX_USE_ELEMENTS} elements"
            )));
        }
        let per_copy = built.max(items * super::tree::ITEM_BYTES);
        self.budget
            .charge("pattern instances", per_copy.saturating_mul(copies))?;
        // Items of the content that reach past its tile, and the classes of cells far
        // enough apart not to reach each other's tiles: each class's copies of those items
        // are clipped to the union of its tiles; the other items need no tile clip.
        let back = place0.inverse();
        let crossing: Vec<bool> = content
            .iter()
            .map(|n| {
                let (a, b) = shapes_bounds(std::slice::from_ref(n), back, &painted_bounds);
                !(a.x >= 0.0 && a.y >= 0.0 && b.x <= w && b.y <= h)
            })
            .collect();
        let (clo, chi) = content.iter().zip(&crossing).filter(|(_, c)| **c).fold(
            (DVec2::INFINITY, DVec2::NEG_INFINITY),
            |(lo, hi), (n, _)| {
                let (a, b) = shapes_bounds(std::slice::from_ref(n), back, &painted_bounds);
                (lo.min(a), hi.max(b))
            },
        );
        let reach = |lo: f64, hi: f64, side: f64, cells: f64| {
            let k = if lo <= hi {
                overflow_cells(lo, hi, side)
            } else {
                0.0
            };
            (k + 1.0).min(cells) as u64
        };
        let stride = (
            reach(clo.x, chi.x, w, cells.x),
            reach(clo.y, chi.y, h, cells.y),
        );
        let classes = stride.0 * stride.1;
        if classes > MAX_TILE_CLASSES {
            return Err(Error::Svg(format!(
                "a <pattern>'s content reaches {classes} tiles past its own, more than {MAX_TILE_CLASSES}"
            )));
        }
        let class_of = |i: u64, j: u64| ((j % stride.1) * stride.0 + i % stride.0) as usize;
        let corner = |i: u64, j: u64| {
            DVec2::new(x, y) + (first + DVec2::new(i as f64, j as f64)) * DVec2::new(w, h)
        };
        let mut clips = Vec::new();
        if crossing.iter().any(|c| *c) {
            self.budget
                .charge("pattern tile clips", bytes_of::<PathEl>(5 * lattice.len()))?;
            let mut tiles: Vec<Vec<PathEl>> = vec![Vec::new(); classes as usize];
            for &(i, j) in &lattice {
                let c = corner(i, j);
                let rect = Path::rect(c.x, c.y, w, h);
                tiles[class_of(i, j)].extend_from_slice(rect.elements());
            }
            self.clip_shapes += classes as usize;
            clips = tiles
                .into_iter()
                .map(|t| {
                    Arc::new(ClipPath {
                        shapes: vec![ClipShape {
                            transform: space,
                            ..ClipShape::new(Path::from_elements(t), FillRule::NonZero)
                        }],
                        clip: None,
                    })
                })
                .collect();
        }
        // Copies of cells wholly inside the region need no clip to it (and, unclipped,
        // `exact-scene` resolves them with their neighbours without conflation).
        let to_cells = DAffine2::from_scale(DVec2::new(1.0 / w, 1.0 / h))
            * DAffine2::from_translation(-corner(0, 0))
            * inverse;
        let inside = cells::interior(region, to_cells, (ni, nj), (rlo, rhi), self.budget);
        let (mut edge, mut inner) = (Vec::new(), Vec::new());
        for &(i, j) in &lattice {
            let (fi, fj) = (first.x + i as f64, first.y + j as f64);
            let by = if (i, j) == (i0, j0) {
                DAffine2::IDENTITY
            } else {
                place(fi, fj) * back
            };
            let out = match &inside {
                Some(v) if v[(j * ni + i) as usize] => &mut inner,
                _ => &mut edge,
            };
            // Runs of items in paint order, those past the tile clipped to its class.
            let mut k = 0;
            while k < content.len() {
                let run = crossing[k];
                let len = crossing[k..].iter().take_while(|c| **c == run).count();
                let copy = moved(&content[k..k + len], by)?;
                if run {
                    out.push(Node::Group(Group {
                        children: copy,
                        clip: Some(clips[class_of(i, j)].clone()),
                        ..Group::default()
                    }));
                } else {
                    out.extend(copy);
                }
                k += len;
            }
        }
        self.clip_shapes += 1;
        let clip = ClipShape {
            transform: region.transform,
            stroke: region.pen.clone(),
            ..ClipShape::new(region.path.clone(), region.rule)
        };
        let isolated = blends(&edge) || blends(&inner);
        let mut children = inner;
        if !edge.is_empty() {
            children.insert(
                0,
                Node::Group(Group {
                    clip: Some(Arc::new(ClipPath {
                        shapes: vec![clip],
                        clip: None,
                    })),
                    children: edge,
                    ..Group::default()
                }),
            );
        }
        Ok(Drawn::Items(vec![Node::Group(Group {
            opacity: opacity.clamp(0.0, 1.0),
            isolated,
            children,
            ..Group::default()
        })]))
    }

    /// The content of pattern `node` (its children are `holder`'s) drawn with content
    /// coordinates mapped to the canvas by `to_canvas`.
    fn content(
        &mut self,
        node: XNode<'a, 'i>,
        holder: XNode<'a, 'i>,
        to_canvas: DAffine2,
        units: Units,
    ) -> Result<Vec<Node>> {
        if !to_canvas.is_finite() {
            return Err(Error::InvalidNumber(
                "<pattern> transform is not finite".into(),
            ));
        }
        let style = self.defined_style(holder, &units)?;
        let frame = Frame {
            next: holder.first_element_child(),
            siblings: true,
            ctx: Ctx {
                transform: to_canvas,
                units,
                style,
            },
            out: Vec::new(),
            owner: holder.id(),
            use_size: None,
            layers: 0,
            viewport: None,
            clip_path: None,
        };
        // Inside, geometry is shared as inside `use` and elements are counted.
        self.pattern_stack.push(node.id());
        self.uses += 1;
        let content = self.walk(frame);
        self.uses -= 1;
        self.pattern_stack.pop();
        content
    }

    /// The mean colour of one tile of pattern `node`: its content (`holder`'s children,
    /// mapped into the tile by `into_tile`, the tile `w × h` placed on the canvas by
    /// `place`) rendered exactly into [`MEAN_SAMPLES`]² pixels spanning the tile, averaged.
    fn mean(
        &mut self,
        node: XNode<'a, 'i>,
        holder: XNode<'a, 'i>,
        place: DAffine2,
        into_tile: DAffine2,
        (w, h): (f64, f64),
        units: Units,
    ) -> Result<Drawn> {
        let content = self.content(node, holder, place * into_tile, units)?;
        if content.is_empty() {
            return Ok(Drawn::Nothing);
        }
        let k = MEAN_SAMPLES as f64;
        let to_buffer = DAffine2::from_scale(DVec2::new(k / w, k / h)) * place.inverse();
        let mut scene = Scene::new(k, k);
        scene.root.children = moved(&content, to_buffer)?;
        let options = crate::RenderOptions {
            max_memory: self.budget.remaining(),
            ..Default::default()
        };
        let method: crate::Method = "exact-scene".parse()?;
        let image = crate::render(&scene, &method, &options)?;
        // Premultiplied values, averaged.
        let sum = image.data.iter().fold([0.0f64; 4], |mut s, p| {
            for c in 0..4 {
                s[c] += p[c] as f64;
            }
            s
        });
        let count = image.data.len().max(1) as f64;
        let [r, g, b, a] = sum.map(|v| v / count);
        if a <= 0.0 {
            return Ok(Drawn::Nothing);
        }
        let straight = |v: f64| (v / a).clamp(0.0, 1.0) as f32;
        Ok(Drawn::Mean(Color::rgba(
            straight(r),
            straight(g),
            straight(b),
            a.clamp(0.0, 1.0) as f32,
        )))
    }

    /// Pattern `top` with its `href` chain resolved: each attribute, and the content, from
    /// the first link that has it.
    fn definition(&mut self, top: XNode<'a, 'i>) -> Result<Definition<'a, 'i>> {
        let mut d = Definition {
            user_space: false,
            content_box: false,
            transform: None,
            rect: [None; 4],
            view_box: None,
            aspect: parse_aspect(None),
            content: None,
        };
        let (mut units, mut content_units, mut aspect, mut view_box) = (None, None, None, None);
        let mut seen: Vec<NodeId> = Vec::new();
        let mut link = Some(top);
        while let Some(n) = link {
            if seen.contains(&n.id()) {
                self.report("a pattern href cycle (cut where it repeats)");
                break;
            }
            if seen.len() >= MAX_CHAIN || !is_svg(n) || n.tag_name().name() != "pattern" {
                break;
            }
            seen.push(n.id());
            let names = ["x", "y", "width", "height"];
            for (slot, name) in d.rect.iter_mut().zip(names) {
                if slot.is_none() {
                    if let Some(v) = n.attribute(name) {
                        *slot = parse_length(name, v)?;
                    }
                }
            }
            let flag = |name: &str| {
                n.attribute(name).and_then(|u| match u.trim() {
                    "userSpaceOnUse" => Some(true),
                    "objectBoundingBox" => Some(false),
                    _ => None,
                })
            };
            units = units.or_else(|| flag("patternUnits"));
            content_units = content_units.or_else(|| flag("patternContentUnits"));
            if d.transform.is_none() {
                if let Some(t) = n.attribute("patternTransform") {
                    d.transform = Some(parse_transform(t)?);
                }
            }
            if view_box.is_none() {
                if let Some(v) = n.attribute("viewBox") {
                    view_box = Some(parse_view_box(v)?);
                }
            }
            aspect = aspect.or(n.attribute("preserveAspectRatio"));
            if d.content.is_none() && n.children().any(|c| c.is_element()) {
                d.content = Some(n);
            }
            link = href(n)
                .and_then(|h| h.trim().strip_prefix('#'))
                .and_then(|id| self.ids.get(id).copied());
        }
        d.user_space = units.unwrap_or(false);
        d.content_box = content_units == Some(false);
        d.view_box = view_box.flatten();
        d.aspect = parse_aspect(aspect);
        Ok(d)
    }
}
