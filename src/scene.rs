//! The scene: draw items in paint order, each a path with a style, a paint and a transform.
//!
//! A scene is what SVG input and API users build, before any rasterising. Geometry stays in
//! f64 in user space; the render stage maps it to device pixels (see [`crate::geometry`]).

mod paint;

use crate::geometry::Path;
pub use crate::geometry::{FillRule, LineCap, LineJoin, StrokeStyle, Style};
use glam::DAffine2;
pub use paint::{
    Gradient, GradientStop, ImageFilter, ImagePaint, Interpolation, LinearGradient, Paint,
    RadialGradient, SpreadMethod, Texels,
};
use std::sync::Arc;

/// A colour with straight (not premultiplied) alpha; components in [0, 1], sRGB-encoded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Color {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Alpha (opacity).
    pub a: f32,
}

impl Color {
    /// Opaque black.
    pub const BLACK: Color = Color::rgba(0.0, 0.0, 0.0, 1.0);
    /// Opaque white.
    pub const WHITE: Color = Color::rgba(1.0, 1.0, 1.0, 1.0);

    /// A colour from components in [0, 1].
    pub const fn rgba(r: f32, g: f32, b: f32, a: f32) -> Self {
        Color { r, g, b, a }
    }

    /// A colour from 8-bit components.
    pub fn rgba8(r: u8, g: u8, b: u8, a: u8) -> Self {
        let f = |v: u8| v as f32 / 255.0;
        Color::rgba(f(r), f(g), f(b), f(a))
    }

    /// The same colour with its alpha multiplied by `opacity`.
    pub fn with_opacity(self, opacity: f32) -> Self {
        Color {
            a: self.a * opacity.clamp(0.0, 1.0),
            ..self
        }
    }
}

/// The element an item came from, with its parameters in user units. Engines that know a
/// closed form for a kind (the cone filter for lines and circles) use it; all others use the
/// path.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[allow(missing_docs)] // Variants and fields are the SVG elements and attributes of their names.
#[non_exhaustive]
pub enum ElementKind {
    #[default]
    Path,
    Rect {
        x: f64,
        y: f64,
        width: f64,
        height: f64,
        rx: f64,
        ry: f64,
    },
    Circle {
        cx: f64,
        cy: f64,
        r: f64,
    },
    Ellipse {
        cx: f64,
        cy: f64,
        rx: f64,
        ry: f64,
    },
    Line {
        x1: f64,
        y1: f64,
        x2: f64,
        y2: f64,
    },
    Polyline,
    Polygon,
}

/// One draw item: a path filled or stroked with a paint (a colour or a gradient).
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// The geometry, in user space.
    pub path: Path,
    /// User space to the scene's canvas space (the SVG's own pixels).
    pub transform: DAffine2,
    /// Filled or stroked.
    pub style: Style,
    /// What it is painted with, fill- or stroke-opacity folded in; a gradient is in the
    /// item's user space.
    pub paint: Paint,
    /// The element it came from (provenance only: the pipeline recognises primitives from
    /// the geometry, see [`crate::Primitive`]).
    pub kind: ElementKind,
    /// Whether its edges are antialiased (the default). When `false` (SVG
    /// `shape-rendering="crispEdges"` or `optimizeSpeed`), every pixel is either wholly
    /// covered or not at all, by whether its centre `(x + ½, y + ½)` is inside under the fill
    /// rule: the pipeline replaces its device outline by that pixel-centre staircase, which
    /// every coverage engine (the cone included) and every box-filter scene method draws as
    /// 0/1. `fxaa` and `ssaa` with a filter wider than the pixel smooth its edges as they
    /// do all others.
    pub antialias: bool,
}

impl Shape {
    /// A filled path with the identity transform.
    pub fn fill(path: Path, rule: FillRule, paint: impl Into<Paint>) -> Self {
        Shape {
            path,
            transform: DAffine2::IDENTITY,
            style: Style::Fill(rule),
            paint: paint.into(),
            kind: ElementKind::Path,
            antialias: true,
        }
    }

    /// A stroked path with the identity transform.
    pub fn stroke(path: Path, stroke: StrokeStyle, paint: impl Into<Paint>) -> Self {
        Shape {
            style: Style::Stroke(stroke),
            ..Shape::fill(path, FillRule::NonZero, paint)
        }
    }
}

/// A node of the scene tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// A draw item.
    Shape(Shape),
    /// A group of nodes.
    Group(Group),
}

/// Children drawn in order. With `opacity < 1`, a blend mode other than normal, a mask, or
/// `isolated`, they are first composited into a layer of their own (transparent at the
/// start: an isolated group), which is then drawn onto what lies below with that opacity
/// and blend mode (SVG group opacity, CSS `mix-blend-mode` and `isolation`). With a `clip`,
/// every child is drawn only inside the clip's region (intersected with the clips of the
/// groups holding it).
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// Group opacity in [0, 1].
    pub opacity: f32,
    /// How the group's layer mixes with what lies below it.
    pub blend: BlendMode,
    /// Whether the group is composited on its own even at full opacity and normal blending
    /// (CSS `isolation: isolate`), so that blend modes inside it see only its content.
    pub isolated: bool,
    /// A mask the group's layer is multiplied by before it is drawn (SVG `mask`).
    pub mask: Option<Arc<Mask>>,
    /// The nodes, in paint order.
    pub children: Vec<Node>,
    /// The region the children are drawn in, if not everywhere.
    pub clip: Option<Arc<ClipPath>>,
}

impl Group {
    /// Whether the group needs a layer of its own (see [`Group`]).
    pub fn needs_layer(&self) -> bool {
        self.opacity < 1.0
            || self.blend != BlendMode::Normal
            || self.isolated
            || self.mask.is_some()
    }
}

/// What a mask's content gives at each point: SVG `mask-type`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MaskKind {
    /// The luminance of the content's colour times its alpha, with the weights resvg and
    /// tiny-skia use (0.2126 R + 0.7152 G + 0.0722 B, on premultiplied values in the
    /// blending space).
    #[default]
    Luminance,
    /// The content's alpha.
    Alpha,
}

/// A mask: its content is composited into a layer of its own (transparent at the start), the
/// layer is turned into one value per pixel by `kind`, and the masked group's layer is
/// multiplied by it (zero where the content draws nothing). The content group's own `mask`
/// masks the content first: the reader puts the mask's region (a rectangle, as an alpha
/// mask) and a `mask` on the mask element there. Pixel values are multiplied, so where a
/// mask's edge and the group's edge cross one pixel, their coverages are multiplied as well.
#[derive(Clone, Debug, PartialEq)]
pub struct Mask {
    /// Luminance or alpha.
    pub kind: MaskKind,
    /// The content, drawn in canvas space like any group.
    pub content: Group,
}

impl Default for Group {
    fn default() -> Self {
        Group {
            opacity: 1.0,
            blend: BlendMode::Normal,
            isolated: false,
            mask: None,
            children: Vec::new(),
            clip: None,
        }
    }
}

/// A clip region: the union of its shapes' regions, intersected with its own `clip`
/// (SVG `clipPath`, whose `clip-path` clips it in turn). Empty without shapes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClipPath {
    /// The shapes whose union is the region.
    pub shapes: Vec<ClipShape>,
    /// The region this one is intersected with, if any.
    pub clip: Option<Arc<ClipPath>>,
}

/// One shape of a clip region: the points of `path` (user space, mapped to canvas space by
/// `transform`) inside by `rule`, or, with a `stroke`, the points the pen covers (the
/// stroke's outline, nonzero, made at render time to the render's tolerance); intersected
/// with its own `clip` if any.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipShape {
    /// The geometry, in user space.
    pub path: Path,
    /// User space to the scene's canvas space.
    pub transform: DAffine2,
    /// The fill rule that decides its inside (SVG `clip-rule`).
    pub rule: FillRule,
    /// The region this shape is intersected with, if any.
    pub clip: Option<Arc<ClipPath>>,
    /// The pen whose stroke of `path` is the region (`rule` then does not apply).
    pub stroke: Option<StrokeStyle>,
}

impl ClipShape {
    /// A shape of a clip region with the identity transform and no clip of its own.
    pub fn new(path: Path, rule: FillRule) -> Self {
        ClipShape {
            path,
            transform: DAffine2::IDENTITY,
            rule,
            clip: None,
            stroke: None,
        }
    }
}

/// A blend mode of W3C Compositing and Blending Level 1 (§10), the function `B(Cb, Cs)` that
/// mixes a backdrop colour `Cb` with a source colour `Cs` where both are present.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[allow(missing_docs)] // The modes of the specification, by their CSS names.
pub enum BlendMode {
    #[default]
    Normal,
    Multiply,
    Screen,
    Overlay,
    Darken,
    Lighten,
    ColorDodge,
    ColorBurn,
    HardLight,
    SoftLight,
    Difference,
    Exclusion,
    Hue,
    Saturation,
    Color,
    Luminosity,
}

impl BlendMode {
    /// The mode of a CSS `mix-blend-mode` keyword.
    pub fn from_css(name: &str) -> Option<Self> {
        use BlendMode::*;
        Some(match name {
            "normal" => Normal,
            "multiply" => Multiply,
            "screen" => Screen,
            "overlay" => Overlay,
            "darken" => Darken,
            "lighten" => Lighten,
            "color-dodge" => ColorDodge,
            "color-burn" => ColorBurn,
            "hard-light" => HardLight,
            "soft-light" => SoftLight,
            "difference" => Difference,
            "exclusion" => Exclusion,
            "hue" => Hue,
            "saturation" => Saturation,
            "color" => Color,
            "luminosity" => Luminosity,
            _ => return None,
        })
    }
}

/// A picture: a canvas size in its own pixels and a tree of draw items.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// Canvas width in scene pixels (an SVG's own width).
    pub width: f64,
    /// Canvas height in scene pixels.
    pub height: f64,
    /// The top-level group.
    pub root: Group,
}

impl Scene {
    /// An empty scene of the given size.
    pub fn new(width: f64, height: f64) -> Self {
        Scene {
            width,
            height,
            root: Group::default(),
        }
    }

    /// Append a draw item at the top level.
    pub fn push(&mut self, shape: Shape) -> &mut Self {
        self.root.children.push(Node::Shape(shape));
        self
    }

    /// Every draw item, depth first in paint order.
    pub fn shapes(&self) -> Vec<&Shape> {
        fn walk<'a>(g: &'a Group, out: &mut Vec<&'a Shape>) {
            for n in &g.children {
                match n {
                    Node::Shape(s) => out.push(s),
                    Node::Group(g) => walk(g, out),
                }
            }
        }
        let mut out = Vec::new();
        walk(&self.root, &mut out);
        out
    }
}
