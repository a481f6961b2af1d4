//! The tree walk: containers, viewports, `use`, `switch`, with an explicit stack.

use super::clip::{clipped, viewport_clip, viewport_matters, ClipRequest};
use super::css::{declarations, Sheet};
use super::dashes::Patterns;
use super::gradient::{GradientCache, Gradients};
use super::style::{self, compute, ClipLink, Computed, StyleCache};
use super::units::{parse_aspect, parse_view_box, view_box_transform, Axis, Length, Units};
use super::{
    is_svg, layer, shapes, Document, ANIMATION, MAX_LAYER_DEPTH, MAX_USE_ELEMENTS, RENDERABLE,
    UNSUPPORTED, XLINK_NS,
};
use crate::budget::{bytes_of, Budget, Held};
use crate::geometry::Path;
use crate::scene::{ClipPath, ElementKind, Node, Scene};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use roxmltree::{Node as XNode, NodeId};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

/// What a built clip path depends on: its element, the user space it is used in and the
/// bounding box it is used with (as bits).
pub(super) type ClipKey = (NodeId, [u64; 6], Option<[u64; 4]>);

/// What children resolve against: transform to the canvas, lengths, inherited style.
#[derive(Clone, Debug)]
pub(super) struct Ctx {
    pub transform: DAffine2,
    pub units: Units,
    pub style: Computed,
}

/// `use` width and height, which size a referenced `svg` or `symbol`.
pub(super) type UseSize = (Option<Length>, Option<Length>);

/// A container being walked.
pub(super) struct Frame<'a, 'i> {
    /// Next child to visit.
    pub next: Option<XNode<'a, 'i>>,
    /// Whether the siblings of `next` follow it (false for `use` and `switch`).
    pub siblings: bool,
    pub ctx: Ctx,
    pub out: Vec<Node>,
    pub owner: NodeId,
    pub use_size: Option<UseSize>,
    /// Groups with opacity on the stack, this one included.
    pub layers: usize,
    /// The viewport a nested `svg` or `symbol` clips its content to.
    pub viewport: Option<Arc<ClipPath>>,
    /// The element's `clip-path`, resolved when its content is known.
    pub clip_path: Option<ClipRequest>,
}

enum Action<'a, 'i> {
    Skip,
    Draw(Vec<Node>),
    Enter(Box<Frame<'a, 'i>>),
}

pub(super) struct Reader<'a, 'i> {
    pub(super) doc: &'a roxmltree::Document<'i>,
    /// Gradients read so far (see [`super::gradient`]).
    gradients: GradientCache,
    /// Where everything the document makes us allocate is charged first.
    pub budget: &'a Budget,
    /// The canvas in scene pixels (the root's size), which bounds what a stroke's dashes
    /// can show.
    pub canvas: DVec2,
    pub ids: HashMap<&'a str, XNode<'a, 'i>>,
    sheet: Sheet,
    styles: StyleCache<'a>,
    /// What the reader's own tables (ids, style sheet) hold until it is done.
    tables: Held<'a>,
    unsupported: Vec<String>,
    /// Containers on the stack, to refuse `use` cycles.
    pub active: HashSet<NodeId>,
    /// `use` frames and masks being built; geometry is cached (shared) while inside one.
    pub uses: usize,
    /// Geometry of shapes drawn inside `use`, by element and the units it was resolved with:
    /// every instance shares one path.
    cache: HashMap<NodeId, (Units, Option<(Path, ElementKind)>)>,
    /// Elements visited inside `use` frames.
    pub(super) instances: usize,
    /// Masks being built (a mask's content may be masked in turn).
    pub masks: usize,
    /// Path elements checked against viewport clips (see [`super::clip::viewport_matters`]).
    pub(super) viewport_work: u64,
    /// Clip paths being built, to leave out references that close a cycle.
    pub(super) clip_active: HashSet<NodeId>,
    /// Clip paths built, by element, user space and bounding box: elements sharing them
    /// share one (whose coverage a render then makes once).
    pub(super) clip_cache: HashMap<ClipKey, Option<Arc<ClipPath>>>,
    /// Clip shapes built so far (see [`super::clip::MAX_CLIP_SHAPES`]).
    pub(super) clip_shapes: usize,
    pub(super) patterns: Patterns<'a>,
    /// Patterns whose content is being built, innermost last (see [`super::pattern`]).
    pub(super) pattern_stack: Vec<NodeId>,
    /// A marker's content is being built: it draws no markers itself, and its geometry is
    /// cached as inside `use`.
    pub in_marker: bool,
    /// The style the content of each marker and mask inherits (see `defined_style`).
    pub defined_styles: HashMap<NodeId, Computed>,
    /// What `<image>` may read, and the images decoded so far.
    pub(super) images: super::image::Images<'a>,
}

/// Bytes one scene item takes, with the slack of the vector it is pushed to.
pub(super) const ITEM_BYTES: u64 = 2 * std::mem::size_of::<Node>() as u64;

impl<'a, 'i> Reader<'a, 'i> {
    pub fn new(
        doc: &'a roxmltree::Document<'i>,
        budget: &'a Budget,
        images: super::image::Images<'a>,
    ) -> Result<Self> {
        let mut r = Reader {
            doc,
            gradients: GradientCache::default(),
            budget,
            canvas: DVec2::ZERO,
            ids: HashMap::new(),
            sheet: Sheet::default(),
            styles: StyleCache::new(budget),
            tables: budget.hold("the reader's tables", 0)?,
            unsupported: Vec::new(),
            active: HashSet::new(),
            uses: 0,
            cache: HashMap::new(),
            instances: 0,
            masks: 0,
            viewport_work: 0,
            clip_active: HashSet::new(),
            clip_cache: HashMap::new(),
            clip_shapes: 0,
            patterns: Patterns::new(budget)?,
            pattern_stack: Vec::new(),
            in_marker: false,
            defined_styles: HashMap::new(),
            images,
        };
        for n in doc.descendants().filter(|n| n.is_element()) {
            if let Some(id) = n.attribute("id") {
                if !r.ids.contains_key(id) {
                    r.tables.grow("the id table", 64)?;
                    r.ids.insert(id, n);
                }
            }
            if n.tag_name().name() == "style" && is_svg(n) {
                if !matches!(n.attribute("type"), None | Some("text/css") | Some("")) {
                    continue;
                }
                let len: usize = n.children().filter_map(|c| c.text()).map(str::len).sum();
                let _text = budget.hold("a style sheet", len as u64)?;
                let text: String = n.children().filter_map(|c| c.text()).collect();
                if !r.sheet.add(&text, &mut r.tables)? {
                    r.report("style element");
                }
            }
        }
        Ok(r)
    }

    pub fn report(&mut self, kind: &str) {
        note(&mut self.unsupported, kind);
    }

    pub fn style(&self, node: XNode, parent: &Ctx, units: &Units) -> Result<Computed> {
        let (decls, _held) = declarations(node, &self.sheet, self.budget)?;
        let tag_of = |id: &str| self.ids.get(id).map(|n| (n.id(), n.tag_name().name()));
        compute(&decls, &parent.style, units, &tag_of, &self.styles)
    }

    pub fn finish(self, scene: Scene) -> Document {
        Document {
            scene,
            unsupported: self.unsupported,
        }
    }

    /// Walk a container and everything below it with an explicit stack; its draw items.
    /// Each frame on the stack is charged while it is there, so nesting depth costs budget.
    pub fn walk(&mut self, top: Frame<'a, 'i>) -> Result<Vec<Node>> {
        let budget = self.budget;
        let frame_bytes = bytes_of::<Frame>(2);
        self.active.insert(top.owner);
        let mut stack = vec![top];
        let mut held = vec![budget.hold("the element stack", frame_bytes)?];
        loop {
            let f = stack.last_mut().expect("stack holds the top frame");
            if let Some(node) = f.next.take() {
                if f.siblings {
                    f.next = node.next_sibling_element();
                }
                let (use_size, layers) = (f.use_size, f.layers);
                let f = stack.last().expect("stack holds the top frame");
                match self.visit(node, &f.ctx, use_size)? {
                    Action::Skip => {}
                    Action::Draw(nodes) => {
                        budget.charge("scene items", ITEM_BYTES * nodes.len() as u64)?;
                        stack.last_mut().expect("frame").out.extend(nodes)
                    }
                    Action::Enter(mut frame) => {
                        frame.layers = layers + frame.ctx.style.needs_layer() as usize;
                        if frame.layers > MAX_LAYER_DEPTH {
                            return Err(Error::Svg(format!(
                                "nesting too deep: more than {MAX_LAYER_DEPTH} nested groups with opacity or blending"
                            )));
                        }
                        if frame.use_size.is_some() {
                            self.uses += 1;
                        }
                        self.active.insert(frame.owner);
                        held.push(budget.hold("the element stack", frame_bytes)?);
                        stack.push(*frame);
                    }
                }
                continue;
            }
            let done = stack.pop().expect("stack holds the top frame");
            held.pop();
            self.active.remove(&done.owner);
            if done.use_size.is_some() {
                self.uses -= 1;
            }
            let out = self.finish_frame(done)?;
            let Some(parent) = stack.last_mut() else {
                return Ok(out);
            };
            parent.out.extend(out);
        }
    }

    /// A container's items once its children are walked: in its layer of opacity, its
    /// viewport clip and its clip path.
    fn finish_frame(&mut self, done: Frame<'a, 'i>) -> Result<Vec<Node>> {
        // Items are clipped one by one, so the layer and the clips commute; the layer goes
        // first, to fold a lone item's opacity into its colour.
        let mut out = layer(&done.ctx.style, done.out);
        out = self.masked(out, &done.ctx)?;
        if let Some(viewport) = done.viewport {
            if viewport_matters(&viewport, &out, &mut self.viewport_work) {
                out = clipped(out, viewport);
            }
        }
        if let Some(request) = &done.clip_path {
            if let Some(clip) = self.resolve_clip(request, &out)? {
                out = clipped(out, clip);
            }
        }
        Ok(out)
    }

    /// Conditional processing, as resvg does it: `requiredExtensions` (none supported),
    /// `requiredFeatures` (each of the space-separated strings in [`FEATURES`]) and
    /// `systemLanguage` (a comma list; `en`, or a tag whose part before the first `-` is
    /// `en`).
    pub fn conditions(node: XNode) -> bool {
        if node.attribute("requiredExtensions").is_some() {
            return false;
        }
        if let Some(features) = node.attribute("requiredFeatures") {
            if !features.split(' ').all(|f| FEATURES.contains(&f)) {
                return false;
            }
        }
        match node.attribute("systemLanguage") {
            None => true,
            Some(langs) => langs.split(',').any(|l| {
                let l = l.trim();
                l == "en" || l.split_once('-').is_some_and(|(prefix, _)| prefix == "en")
            }),
        }
    }

    fn visit(
        &mut self,
        node: XNode<'a, 'i>,
        parent: &Ctx,
        use_size: Option<UseSize>,
    ) -> Result<Action<'a, 'i>> {
        if !is_svg(node) {
            return Ok(Action::Skip);
        }
        if self.uses > 0 || self.in_marker {
            self.instances += 1;
            if self.instances > MAX_USE_ELEMENTS {
                return Err(Error::Svg(format!(
                    "<use> references, masks and markers expand to more than {MAX_USE_ELEMENTS} elements"
                )));
            }
        }
        let name = node.tag_name().name();
        let known = matches!(name, "g" | "a" | "switch" | "svg" | "use" | "image")
            || shapes::SHAPES.contains(&name)
            || (name == "symbol" && use_size.is_some())
            || UNSUPPORTED.contains(&name)
            || ANIMATION.contains(&name);
        if !known || !Self::conditions(node) {
            return Ok(Action::Skip);
        }
        let style = self.style(node, parent, &parent.units)?;
        if style.display_none || style.opacity <= 0.0 || style.clip_path == ClipLink::Invalid {
            return Ok(Action::Skip);
        }
        if UNSUPPORTED.contains(&name) {
            self.report(name);
            return Ok(Action::Skip);
        }
        if ANIMATION.contains(&name) {
            self.report("animation");
            return Ok(Action::Skip);
        }
        for e in &style.effects {
            self.report(e);
        }
        let t = style.placed_transform(&parent.units, None);
        let units = Units {
            font_size: style.font_size,
            ..parent.units
        };
        let transform = parent.transform * t;
        // The element's clip path is in its user space, before a viewport's or a `use`'s
        // own placement.
        let clip_path = ClipRequest::of(&style.clip_path, transform, units);
        let frame = |next, siblings, ctx| {
            Box::new(Frame {
                next,
                siblings,
                ctx,
                out: Vec::new(),
                owner: node.id(),
                use_size: None,
                layers: 0,
                viewport: None,
                clip_path: clip_path.clone(),
            })
        };
        Ok(match name {
            "g" | "a" => Action::Enter(frame(
                node.first_element_child(),
                true,
                Ctx {
                    transform,
                    units,
                    style,
                },
            )),
            "switch" => {
                let pick = node.children().find(|c| {
                    is_svg(*c) && RENDERABLE.contains(&c.tag_name().name()) && Self::conditions(*c)
                });
                Action::Enter(frame(
                    pick,
                    false,
                    Ctx {
                        transform,
                        units,
                        style,
                    },
                ))
            }
            "svg" | "symbol" => {
                let at = |n: &str, axis| -> Result<f64> {
                    Ok(style::length_attr(node, n)?.map_or(0.0, |l| units.resolve(l, axis)))
                };
                let (x, y) = (at("x", Axis::X)?, at("y", Axis::Y)?);
                let (uw, uh) = use_size.unwrap_or((None, None));
                let full = Length::percent(100.0);
                let wl = match uw {
                    Some(l) => l,
                    None => style::length_attr(node, "width")?.unwrap_or(full),
                };
                let hl = match uh {
                    Some(l) => l,
                    None => style::length_attr(node, "height")?.unwrap_or(full),
                };
                let (w, h) = (units.resolve(wl, Axis::X), units.resolve(hl, Axis::Y));
                if !(w > 0.0 && h > 0.0) {
                    return Ok(Action::Skip);
                }
                let vb = match node.attribute("viewBox") {
                    Some(v) => parse_view_box(v)?,
                    None => None,
                };
                let (vt, viewport) = match vb {
                    Some(vb) => {
                        let par = parse_aspect(node.attribute("preserveAspectRatio"));
                        (
                            view_box_transform(vb, par, x, y, w, h),
                            DVec2::new(vb.w, vb.h),
                        )
                    }
                    None => (
                        DAffine2::from_translation(DVec2::new(x, y)),
                        DVec2::new(w, h),
                    ),
                };
                let outer = transform;
                let transform = transform * vt;
                if !transform.is_finite() {
                    return Err(Error::InvalidNumber(format!(
                        "<{name}> viewport transform is not finite"
                    )));
                }
                let units = Units { viewport, ..units };
                let (lo, hi) = (DVec2::new(x, y), DVec2::new(x + w, y + h));
                let viewport = (!style.overflow_visible).then(|| viewport_clip(lo, hi, outer));
                let mut f = frame(
                    node.first_element_child(),
                    true,
                    Ctx {
                        transform,
                        units,
                        style,
                    },
                );
                f.viewport = viewport;
                Action::Enter(f)
            }
            "use" => {
                let href = href(node).unwrap_or("").trim();
                let Some(id) = href.strip_prefix('#') else {
                    if !href.is_empty() {
                        self.report("external reference");
                    }
                    return Ok(Action::Skip);
                };
                let Some(&target) = self.ids.get(id) else {
                    return Ok(Action::Skip);
                };
                if target == node || self.active.contains(&target.id()) {
                    return Ok(Action::Skip);
                }
                let at = |n: &str, axis| -> Result<f64> {
                    Ok(style::length_attr(node, n)?.map_or(0.0, |l| units.resolve(l, axis)))
                };
                let (x, y) = (at("x", Axis::X)?, at("y", Axis::Y)?);
                let transform = transform * DAffine2::from_translation(DVec2::new(x, y));
                if !transform.is_finite() {
                    return Err(Error::InvalidNumber("<use> transform is not finite".into()));
                }
                let size = (
                    style::length_attr(node, "width")?,
                    style::length_attr(node, "height")?,
                );
                // The `use` element is the context element of its content.
                let mut style = style;
                style.context = Some(style.as_context());
                let mut f = frame(
                    Some(target),
                    false,
                    Ctx {
                        transform,
                        units,
                        style,
                    },
                );
                f.use_size = Some(size);
                Action::Enter(f)
            }
            "image" => {
                let ctx = Ctx {
                    transform,
                    units,
                    style,
                };
                let nodes = self.image(node, &ctx)?;
                self.finish_element(nodes, &ctx)?
            }
            _ => self.draw(
                node,
                Ctx {
                    transform,
                    units,
                    style,
                },
            )?,
        })
    }

    /// A shape element's draw items: fill then stroke (or the reverse with `paint-order`).
    fn draw(&mut self, node: XNode<'a, 'i>, ctx: Ctx) -> Result<Action<'a, 'i>> {
        let name = node.tag_name().name();
        // A shape is the same wherever a `use` puts it when its lengths resolve the same:
        // every instance then shares one path (clones of a path share its elements).
        let shared = self.uses > 0 || self.in_marker;
        let cached = match self.cache.get(&node.id()) {
            Some((units, g)) if shared && *units == ctx.units => Some(g.clone()),
            _ => None,
        };
        let geometry = match cached {
            Some(g) => g,
            None => {
                let g = shapes::geometry(node, &ctx.units, self.budget)?;
                if shared {
                    self.cache.insert(node.id(), (ctx.units, g.clone()));
                }
                g
            }
        };
        let Some((path, kind)) = geometry else {
            return Ok(Action::Skip);
        };
        let markers = self.markers(node, &path, kind, &ctx)?;
        let (servers, painted) = self.servers(name, &path, &ctx)?;
        let mut target = shapes::Target {
            canvas: self.canvas,
            budget: self.budget,
            patterns: &mut self.patterns,
            gradients: Gradients {
                doc: self.doc,
                ids: &self.ids,
                sheet: &self.sheet,
                budget: self.budget,
                units: ctx.units,
                cache: &mut self.gradients,
            },
            servers,
        };
        let (t, style) = (ctx.transform, painted.as_ref().unwrap_or(&ctx.style));
        let nodes = shapes::items(name, path, kind, t, style, &mut target, markers)?;
        self.finish_element(nodes, &ctx)
    }

    /// An element's draw items with its mask and clip path.
    fn finish_element(&mut self, nodes: Vec<Node>, ctx: &Ctx) -> Result<Action<'a, 'i>> {
        let nodes = self.masked(nodes, ctx)?;
        Ok(Action::Draw(
            match ClipRequest::of(&ctx.style.clip_path, ctx.transform, ctx.units) {
                Some(request) => match self.resolve_clip(&request, &nodes)? {
                    Some(clip) => clipped(nodes, clip),
                    None => nodes,
                },
                None => nodes,
            },
        ))
    }
}

/// An element's reference: `href` without a namespace wins over `xlink:href` (SVG 2), in
/// whichever order they come (roxmltree's lookup by a bare name would take the first of
/// either).
pub(super) fn href<'a>(node: XNode<'a, '_>) -> Option<&'a str> {
    let plain = node
        .attributes()
        .find(|a| a.namespace().is_none() && a.name() == "href");
    plain
        .map(|a| a.value())
        .or_else(|| node.attribute((XLINK_NS, "href")))
}

/// The SVG 1.1 feature strings `requiredFeatures` may name and still pass (those resvg
/// accepts).
const FEATURES: &[&str] = &[
    "http://www.w3.org/TR/SVG11/feature#SVGDOM-static",
    "http://www.w3.org/TR/SVG11/feature#SVG-static",
    "http://www.w3.org/TR/SVG11/feature#CoreAttribute",
    "http://www.w3.org/TR/SVG11/feature#Structure",
    "http://www.w3.org/TR/SVG11/feature#BasicStructure",
    "http://www.w3.org/TR/SVG11/feature#ContainerAttribute",
    "http://www.w3.org/TR/SVG11/feature#ConditionalProcessing",
    "http://www.w3.org/TR/SVG11/feature#Image",
    "http://www.w3.org/TR/SVG11/feature#Style",
    "http://www.w3.org/TR/SVG11/feature#Shape",
    "http://www.w3.org/TR/SVG11/feature#Text",
    "http://www.w3.org/TR/SVG11/feature#BasicText",
    "http://www.w3.org/TR/SVG11/feature#PaintAttribute",
    "http://www.w3.org/TR/SVG11/feature#BasicPaintAttribute",
    "http://www.w3.org/TR/SVG11/feature#OpacityAttribute",
    "http://www.w3.org/TR/SVG11/feature#GraphicsAttribute",
    "http://www.w3.org/TR/SVG11/feature#BasicGraphicsAttribute",
    "http://www.w3.org/TR/SVG11/feature#Marker",
    "http://www.w3.org/TR/SVG11/feature#Gradient",
    "http://www.w3.org/TR/SVG11/feature#Pattern",
    "http://www.w3.org/TR/SVG11/feature#Clip",
    "http://www.w3.org/TR/SVG11/feature#BasicClip",
    "http://www.w3.org/TR/SVG11/feature#Mask",
    "http://www.w3.org/TR/SVG11/feature#Filter",
    "http://www.w3.org/TR/SVG11/feature#BasicFilter",
    "http://www.w3.org/TR/SVG11/feature#XlinkAttribute",
];

/// Add `kind` to the unsupported kinds, once.
fn note(unsupported: &mut Vec<String>, kind: &str) {
    if !unsupported.iter().any(|k| k == kind) {
        unsupported.push(kind.to_string());
    }
}
