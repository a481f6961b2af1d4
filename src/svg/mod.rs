//! SVG input in f64: roxmltree for the XML, svgtypes for the attribute grammars, and the
//! numbers kept in f64 from the text to the [`Scene`].
//!
//! The tree is walked with an explicit stack, so nesting depth costs heap, not call stack.
//! Groups become scene [`Group`]s only when they have an opacity below 1; otherwise their
//! shapes go straight into the parent, each with its full user-space → canvas transform.
//! Elements and features this reader does not draw are skipped and named once each in
//! [`Document::unsupported`], as are those it draws otherwise than SVG says, so that no
//! document renders wrong without a warning. Clip paths and the clips of nested viewports
//! are read in `clip`; `<image>` in `image`.

mod clip;
mod css;
mod dashes;
mod entities;
mod gradient;
mod image;
mod markers;
mod mask;
mod paint;
mod path_data;
mod pattern;
mod selector;
mod shapes;
mod style;
mod tree;
mod units;
mod vertices;

use crate::budget::{Budget, Held, DEFAULT_MAX_MEMORY};
use crate::scene::{BlendMode, Color, Group, Node, Scene};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use roxmltree::Node as XNode;
use style::Computed;
use tree::{Ctx, Frame, Reader};
use units::{parse_aspect, parse_view_box, view_box_transform, Axis, Length, Units};

pub use image::{MAX_DATA_URL_BYTES, MAX_IMAGE_DEPTH, MAX_NESTED_SVG_TEXT};

/// What the reader may read besides the document: files under a resources directory.
#[derive(Clone, Debug)]
pub struct Options {
    /// The directory `<image>` hrefs that are relative paths are read from (`--resources`).
    /// `None` (the default): no file is read; such images are skipped with a warning.
    /// Absolute paths, `file:` and network URLs are never read.
    pub resources: Option<std::path::PathBuf>,
    /// The largest file read from `resources` (`--max-input`).
    pub max_input: u64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            resources: None,
            max_input: crate::input::DEFAULT_MAX_INPUT,
        }
    }
}

pub(crate) const SVG_NS: &str = "http://www.w3.org/2000/svg";
pub(crate) const XLINK_NS: &str = "http://www.w3.org/1999/xlink";
/// Groups with opacity nested deeper than this are refused (each one is a compositing layer).
pub(crate) const MAX_LAYER_DEPTH: usize = 256;
/// Elements instantiated by `use` references, at most (a guard against reference bombs:
/// ten levels of ten uses each would otherwise make 10¹⁰ elements).
pub(crate) const MAX_USE_ELEMENTS: usize = 1_000_000;

/// A parsed document: the scene, and the element/feature kinds that were skipped (each named once).
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    /// What to draw.
    pub scene: Scene,
    /// Element and feature kinds that were skipped or are drawn otherwise than SVG says,
    /// each named once.
    pub unsupported: Vec<String>,
}

/// Bytes the XML tree takes per node and per attribute (roxmltree's records, with the slack
/// of the vectors they grow in).
const XML_NODE_BYTES: u64 = 128;
const XML_ATTRIBUTE_BYTES: u64 = 96;
/// Bytes per piece of text an entity reference adds before the pieces are merged.
const XML_PIECE_BYTES: u64 = 32;

/// Parse SVG text with the default memory budget ([`DEFAULT_MAX_MEMORY`]): see
/// [`parse_with`].
pub fn parse(text: &str) -> Result<Document> {
    parse_with(text, &Budget::new(DEFAULT_MAX_MEMORY))
}

/// Parse SVG text, charging to `budget` everything the document makes the reader allocate,
/// before it is allocated: the text entity references expand to (counted before the XML
/// parser expands anything), the XML tree, style sheet rules, the element stack, the scene's
/// items and paths (a path shared by `use` instances is charged once), dash arrays, and the
/// dashes a stroke will make. What the returned document holds stays charged (the render
/// that follows shares the budget); the reader's own tables are released when it returns.
///
/// Errors: [`Error::Budget`] when the document needs more than the budget; [`Error::Svg`] for
/// malformed XML, a root that is not `<svg>` or a broken structure;
/// [`Error::InvalidNumber`] for numbers that overflow f64 or geometry that becomes
/// non-finite.
pub fn parse_with(text: &str, budget: &Budget) -> Result<Document> {
    parse_with_options(text, budget, &Options::default())
}

/// [`parse_with`], reading `<image>` files as `options` allow (see [`Options`] for what is
/// read and what is charged: decoded images are charged from their header before they are
/// decoded, SVG images are parsed with the same budget).
pub fn parse_with_options(text: &str, budget: &Budget, options: &Options) -> Result<Document> {
    let nested = std::cell::Cell::new(0);
    read_document(text, budget, image::Images::new(options, 0, &nested), None)
}

/// Where a document read as an SVG image goes: the transform from its canvas (of the size
/// given) to the outer document's canvas, `None` when it draws nothing, and the outer canvas.
pub(crate) type Place<'p> = (&'p dyn Fn(DVec2) -> Option<DAffine2>, DVec2);

/// Parse a document, or an SVG image inside one (`place`).
fn read_document(
    text: &str,
    budget: &Budget,
    images: image::Images<'_>,
    place: Option<Place<'_>>,
) -> Result<Document> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(Error::Svg("empty document".into()));
    }
    // Entity expansion is counted and charged before roxmltree makes any of it: the pieces
    // an expansion makes and the string they are merged into (or an attribute's buffer and
    // its copy), plus the copies of text and attribute values that need normalising (line
    // ends, character references), which are at most the document's own size.
    let expansion = entities::expansion(text);
    let _expanded = budget.hold(
        "expanded XML text",
        expansion
            .bytes
            .saturating_mul(2)
            .saturating_add(expansion.references.saturating_mul(XML_PIECE_BYTES))
            .saturating_add(text.len() as u64),
    )?;
    let nodes_limit = (budget.remaining() / XML_NODE_BYTES).min(u32::MAX as u64) as u32;
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        nodes_limit,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => {
            // What the refused tree needs, at least: one more node than the limit.
            let needs = (nodes_limit as u64 + 1).saturating_mul(XML_NODE_BYTES);
            match budget.hold("the XML tree", needs) {
                Err(over) => over,
                Ok(_) => Error::Svg(format!("malformed XML: {e}")),
            }
        }
        e => Error::Svg(format!("malformed XML: {e}")),
    })?;
    let _tree = tree_charge(&doc, budget)?;
    let root = doc.root_element();
    if root.tag_name().name() != "svg" {
        return Err(Error::Svg(format!(
            "root element is <{}>, not <svg>",
            root.tag_name().name()
        )));
    }
    if !is_svg(root) {
        return Err(Error::Svg(format!(
            "root element <svg> is in namespace {}, not the SVG namespace",
            root.tag_name().namespace().unwrap_or("")
        )));
    }
    let reader = Reader::new(&doc, budget, images)?;
    read_root(reader, root, place)
}

/// Charge the XML tree's nodes and attributes, held while the tree lives. The node count is
/// bounded before parsing (roxmltree's node limit, from the budget); attributes each take
/// at least four bytes of text, so they are bounded by the text, which the caller holds.
fn tree_charge<'b>(doc: &roxmltree::Document, budget: &'b Budget) -> Result<Held<'b>> {
    let nodes = doc.descendants().count() as u64;
    let attributes: u64 = doc.descendants().map(|n| n.attributes().len() as u64).sum();
    budget.hold(
        "the XML tree",
        nodes * XML_NODE_BYTES + attributes * XML_ATTRIBUTE_BYTES,
    )
}

/// Read a file: [`Error::Io`] (with the path) if unreadable, not a regular file or over
/// [`crate::input::DEFAULT_MAX_INPUT`]; [`Error::Svg`] if empty, not UTF-8 (binary), or not SVG.
pub fn load(path: &std::path::Path) -> Result<Document> {
    parse(&read_text(path)?)
}

/// The text of an SVG file, with the checks of [`load`] before parsing: [`Error::Io`] (with
/// the path) if unreadable, not a regular file (a directory, device, FIFO or socket) or
/// larger than [`crate::input::DEFAULT_MAX_INPUT`]; [`Error::Svg`] if empty or not UTF-8 (a
/// binary file). [`crate::input::read_svg_text`] takes another cap.
pub fn read_text(path: &std::path::Path) -> Result<String> {
    crate::input::read_svg_text(path, crate::input::DEFAULT_MAX_INPUT)
}

/// Children composited as an element's `opacity`, `mix-blend-mode` and `isolation` ask.
/// One shape alone at normal blending takes the opacity into its alpha, and one group alone
/// merges with the layer (the same picture, one layer fewer: a group drawn alone into a
/// transparent layer composites as plain source-over, whatever its own blend mode).
pub(crate) fn layer(mix: &Computed, mut children: Vec<Node>) -> Vec<Node> {
    let group = Group {
        opacity: mix.opacity,
        blend: mix.blend,
        isolated: mix.isolated,
        mask: None,
        children: Vec::new(),
        clip: None,
    };
    if !group.needs_layer() || children.is_empty() {
        return children;
    }
    if children.len() == 1 {
        // A lone item takes the opacity in its colour (at normal blending), also inside a
        // few clip groups of one item (items are clipped one by one, so the two commute);
        // a lone group merges with the layer.
        let mut depth = 0;
        let mut lone = &children[0];
        while let Node::Group(g) = lone {
            if depth == 8 || g.needs_layer() || g.children.len() != 1 {
                break;
            }
            (lone, depth) = (&g.children[0], depth + 1);
        }
        let mut node = &mut children[0];
        for _ in 0..depth {
            if let Node::Group(g) = node {
                node = &mut g.children[0];
            }
        }
        match node {
            Node::Shape(s) if group.blend == BlendMode::Normal => {
                let paint = std::mem::replace(&mut s.paint, Color::BLACK.into());
                s.paint = paint.with_opacity(group.opacity);
                return children;
            }
            Node::Group(g) => {
                g.opacity *= group.opacity;
                g.blend = group.blend;
                g.isolated = true;
                return children;
            }
            Node::Shape(_) => {}
        }
    }
    vec![Node::Group(Group { children, ..group })]
}

pub(crate) fn is_svg(n: XNode) -> bool {
    n.is_element() && matches!(n.tag_name().namespace(), None | Some(SVG_NS))
}

/// Element kinds that would draw but are not supported: skipped and reported.
pub(crate) const UNSUPPORTED: &[&str] = &[
    "text",
    "foreignObject",
    "video",
    "audio",
    "iframe",
    "canvas",
];
pub(crate) const ANIMATION: &[&str] = &[
    "animate",
    "animateMotion",
    "animateTransform",
    "animateColor",
    "set",
];
/// Elements a `switch` may pick.
pub(crate) const RENDERABLE: &[&str] = &[
    "g",
    "a",
    "switch",
    "svg",
    "use",
    "text",
    "image",
    "foreignObject",
    "rect",
    "circle",
    "ellipse",
    "line",
    "polyline",
    "polygon",
    "path",
];

/// The root `<svg>`: canvas size, viewBox mapping and root style, then its content.
fn read_root<'a, 'i>(
    mut r: Reader<'a, 'i>,
    root: XNode<'a, 'i>,
    place: Option<Place<'_>>,
) -> Result<Document> {
    // The root's own style, first with a provisional viewport for its font size.
    let vb = match root.attribute("viewBox") {
        Some(v) => parse_view_box(v)?,
        None => None,
    };
    let vb_size = vb.map(|v| DVec2::new(v.w, v.h));
    let provisional = Units {
        viewport: vb_size.unwrap_or(DVec2::splat(100.0)),
        root: vb_size.unwrap_or(DVec2::splat(100.0)),
        font_size: 16.0,
    };
    let initial = Ctx {
        transform: DAffine2::IDENTITY,
        units: provisional,
        style: Computed::default(),
    };
    let pre = r.style(root, &initial, &provisional)?;
    let u = Units {
        font_size: pre.font_size,
        ..provisional
    };
    let size = |name: &str, axis: Axis, vb_dim: Option<f64>| -> Result<Option<f64>> {
        Ok(match style::length_attr(root, name)? {
            Some(l) if l.unit == units::Unit::Percent => {
                Some(vb_dim.unwrap_or(100.0) * l.n / 100.0)
            }
            Some(l) => Some(u.resolve(l, axis)),
            None => None,
        })
    };
    let w = size("width", Axis::X, vb.map(|v| v.w))?;
    let h = size("height", Axis::Y, vb.map(|v| v.h))?;
    let (w, h) = match (w, h, vb) {
        (Some(w), Some(h), _) => (w, h),
        (Some(w), None, Some(vb)) => (w, w * vb.h / vb.w),
        (None, Some(h), Some(vb)) => (h * vb.w / vb.h, h),
        (None, None, Some(vb)) => (vb.w, vb.h),
        (w, h, None) => (w.unwrap_or(100.0), h.unwrap_or(100.0)),
    };
    if !w.is_finite() || !h.is_finite() {
        return Err(Error::InvalidNumber(format!(
            "root size {w} × {h} is not finite"
        )));
    }
    if w < 0.0 || h < 0.0 {
        return Err(Error::Svg(format!("root size {w} × {h} is negative")));
    }
    let units = Units {
        viewport: vb_size.unwrap_or(DVec2::new(w, h)),
        root: DVec2::new(w, h),
        font_size: 16.0,
    };
    let style = r.style(root, &initial, &units)?;
    // The root's transform turns about the centre of its viewport unless told otherwise
    // (CSS's initial `transform-origin`, which resvg applies to the root only), and wraps
    // the viewBox mapping.
    let centre = Some((Length::percent(50.0), Length::percent(50.0)));
    let viewport = Units {
        viewport: DVec2::new(w, h),
        ..units
    };
    let mut t = style.placed_transform(&viewport, centre);
    if let Some(vb) = vb {
        let par = parse_aspect(root.attribute("preserveAspectRatio"));
        t *= view_box_transform(vb, par, 0.0, 0.0, w, h);
    }
    let mut scene = Scene::new(w, h);
    r.canvas = DVec2::new(w, h);
    if let Some((place, canvas)) = place {
        match place(DVec2::new(w, h)) {
            Some(outer) => t = outer * t,
            None => return Ok(r.finish(scene)),
        }
        r.canvas = canvas;
    }
    if !t.is_finite() {
        return Err(Error::InvalidNumber(
            "root viewBox transform is not finite".into(),
        ));
    }
    // A root that fails its conditions draws nothing on a canvas of its size (as resvg).
    if style.display_none || style.opacity <= 0.0 || !Reader::conditions(root) {
        return Ok(r.finish(scene));
    }
    for e in &style.effects {
        r.report(e);
    }
    let ctx = Ctx {
        transform: t,
        units: Units {
            font_size: style.font_size,
            ..units
        },
        style,
    };
    let children = r.walk(Frame {
        next: root.first_element_child(),
        siblings: true,
        ctx,
        out: Vec::new(),
        owner: root.id(),
        use_size: None,
        layers: 0,
        viewport: None,
        clip_path: None,
    })?;
    scene.root.children = children;
    Ok(r.finish(scene))
}
