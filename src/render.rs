//! Rendering a scene: the canvas size, the walk over the scene tree in paint order, and the
//! stages each draw item goes through (device transform, stroke, flatten, clip, coverage,
//! composite).

use crate::composite::{ColorSpace, Compositor, Image};
use crate::edges::{Edges, Line};
use crate::engine::{Coverage, CoverageEngine, ExactEngine, FillRegion, PointEngine};
use crate::geometry::{flatten, stroke_outline, Path, DEFAULT_TOLERANCE};
use crate::scene::{Color, ElementKind, FillRule, Group, Node, Scene, Shape, Style};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};

/// The largest canvas accepted, in pixels (8192 × 8192). Checked before anything is
/// allocated; one f32 RGBA layer of this size takes 1 GiB.
pub const MAX_CANVAS_PIXELS: u64 = 1 << 26;

/// The largest side accepted, in pixels.
pub const MAX_CANVAS_SIDE: u32 = 1 << 16;

/// A rendering method, as spelt on the command line.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Exact box-filter area coverage (the default).
    Exact,
    /// One sample at each pixel centre.
    Point,
    /// Our device-space paths filled by tiny-skia's `fill_path`.
    TinySkia,
    /// The whole SVG rendered by resvg.
    Resvg,
}

impl std::str::FromStr for Method {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        let head = s.split(':').next().unwrap_or("");
        match (head, s) {
            (_, "exact") => Ok(Method::Exact),
            (_, "point") => Ok(Method::Point),
            (_, "tiny-skia") => Ok(Method::TinySkia),
            (_, "resvg") => Ok(Method::Resvg),
            ("abuffer" | "cone" | "supersample", _) => Err(Error::Method(format!(
                "`{s}` is not available in this build yet (available: exact, point, tiny-skia, resvg)"
            ))),
            _ => Err(Error::Method(format!(
                "unknown method `{s}` (expected exact, point, tiny-skia or resvg)"
            ))),
        }
    }
}

impl Method {
    /// A coverage engine for the methods that have one.
    pub fn engine(&self) -> Option<Box<dyn CoverageEngine>> {
        match self {
            Method::Exact => Some(Box::new(ExactEngine::new())),
            Method::Point => Some(Box::new(PointEngine::default())),
            Method::TinySkia | Method::Resvg => None,
        }
    }
}

/// Everything that decides the pixels besides the scene and the method.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Output width in pixels; the height follows the aspect ratio.
    pub width: Option<u32>,
    /// Scale factor on the scene's own size (ignored when `width` is set).
    pub zoom: Option<f64>,
    /// Flattening tolerance in device pixels.
    pub tolerance: f64,
    pub color_space: ColorSpace,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: None,
            zoom: None,
            tolerance: DEFAULT_TOLERANCE,
            color_space: ColorSpace::Srgb,
        }
    }
}

/// The canvas for `scene` under `options`: `(width, height, scale)` where `scale` maps scene
/// pixels to device pixels. Refuses empty, non-finite and over-limit canvases.
pub fn canvas_size(scene: &Scene, options: &RenderOptions) -> Result<(u32, u32, f64)> {
    let (w, h) = (scene.width, scene.height);
    if !w.is_finite() || !h.is_finite() {
        return Err(Error::InvalidNumber(format!("canvas size {w} × {h}")));
    }
    if w <= 0.0 || h <= 0.0 {
        return Err(Error::Canvas(format!("empty canvas ({w} × {h})")));
    }
    let scale = match (options.width, options.zoom) {
        (Some(0), _) => return Err(Error::Canvas("width must be at least 1".into())),
        (Some(px), _) => px as f64 / w,
        (None, Some(z)) if !(z.is_finite() && z > 0.0) => {
            return Err(Error::InvalidNumber(format!("zoom {z}")))
        }
        (None, Some(z)) => z,
        (None, None) => 1.0,
    };
    let (dw, dh) = ((w * scale).round(), (h * scale).round());
    let limit = format!(
        "{dw} × {dh} pixels is over the limit of {MAX_CANVAS_SIDE} per side and \
         {MAX_CANVAS_PIXELS} in all"
    );
    if !(dw <= MAX_CANVAS_SIDE as f64 && dh <= MAX_CANVAS_SIDE as f64) || dw * dh > MAX_CANVAS_PIXELS as f64 {
        return Err(Error::Canvas(limit));
    }
    let (dw, dh) = (dw.max(1.0) as u32, dh.max(1.0) as u32);
    Ok((dw, dh, scale))
}

/// Checks that a tolerance is usable.
fn check_tolerance(t: f64) -> Result<()> {
    if t.is_finite() && t > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidNumber(format!(
            "tolerance {t} (must be a positive number of pixels)"
        )))
    }
}

/// What the scene walk hands to a renderer: groups and filled device-space outlines.
pub trait Painter {
    /// Start a group whose children composite into a layer.
    fn push_layer(&mut self);
    /// Composite the current layer with `opacity`.
    fn pop_layer(&mut self, opacity: f32);
    /// Fill `outline` (device pixels; strokes are already outlines) with `color`.
    fn fill(&mut self, outline: &Path, rule: FillRule, color: Color, item: &ItemInfo);
}

/// Where a filled outline came from.
#[derive(Clone, Copy, Debug)]
pub struct ItemInfo {
    pub kind: ElementKind,
    /// User space to device pixels.
    pub transform: DAffine2,
    /// Whether the outline is a stroke's.
    pub stroked: bool,
}

/// Walk `scene` in paint order, mapping each item by `scale` into device pixels and stroking
/// with `tolerance` (device pixels).
pub fn paint_scene(scene: &Scene, scale: f64, tolerance: f64, painter: &mut dyn Painter) {
    let device = DAffine2::from_scale(DVec2::splat(scale));
    paint_group(&scene.root, device, tolerance, painter);
}

fn paint_group(group: &Group, device: DAffine2, tolerance: f64, painter: &mut dyn Painter) {
    for node in &group.children {
        match node {
            Node::Shape(shape) => paint_shape(shape, device, tolerance, painter),
            Node::Group(g) if g.opacity >= 1.0 => paint_group(g, device, tolerance, painter),
            Node::Group(g) if g.opacity > 0.0 => {
                painter.push_layer();
                paint_group(g, device, tolerance, painter);
                painter.pop_layer(g.opacity);
            }
            Node::Group(_) => {}
        }
    }
}

fn paint_shape(shape: &Shape, device: DAffine2, tolerance: f64, painter: &mut dyn Painter) {
    if shape.color.a <= 0.0 {
        return;
    }
    let transform = device * shape.transform;
    if !transform.is_finite() || transform.matrix2.determinant() == 0.0 {
        return;
    }
    let (outline, rule, stroked) = match &shape.style {
        Style::Fill(rule) => (shape.path.transformed(&transform), *rule, false),
        Style::Stroke(style) => {
            // Stroke in user space so the pen follows the transform; accurate to a quarter
            // of the tolerance in device pixels.
            let m = transform.matrix2;
            let max_scale = m.x_axis.length().max(m.y_axis.length());
            let user_tolerance = 0.25 * tolerance / max_scale;
            let outline = stroke_outline(&shape.path, style, user_tolerance);
            (outline.transformed(&transform), FillRule::NonZero, true)
        }
    };
    if outline.is_empty() {
        return;
    }
    let info = ItemInfo {
        kind: shape.kind,
        transform,
        stroked,
    };
    painter.fill(&outline, rule, shape.color, &info);
}

/// Flatten a device-space `outline` and clip it into `edges` (whose canvas size is kept);
/// `lines` is scratch space.
pub(crate) fn outline_edges(outline: &Path, tolerance: f64, lines: &mut Vec<Line>, edges: &mut Edges) {
    lines.clear();
    flatten(outline, tolerance, lines);
    edges.reset(edges.width(), edges.height());
    for &line in lines.iter() {
        edges.push(line);
    }
}

/// The painter of the coverage engines: flatten, clip, coverage, composite.
struct EnginePainter<'a> {
    engine: &'a mut dyn CoverageEngine,
    compositor: Compositor,
    tolerance: f64,
    lines: Vec<Line>,
    edges: Edges,
    coverage: Coverage,
}

impl Painter for EnginePainter<'_> {
    fn push_layer(&mut self) {
        self.compositor.push_layer();
    }

    fn pop_layer(&mut self, opacity: f32) {
        self.compositor.pop_layer(opacity);
    }

    fn fill(&mut self, outline: &Path, rule: FillRule, color: Color, item: &ItemInfo) {
        outline_edges(outline, self.tolerance, &mut self.lines, &mut self.edges);
        if self.edges.is_empty() {
            return;
        }
        let region = FillRegion {
            edges: &self.edges,
            rule,
            kind: item.kind,
            transform: item.transform,
        };
        self.engine.fill(&region, &mut self.coverage);
        self.compositor.fill(&self.coverage, color);
    }
}

/// Render `scene` with a coverage engine.
pub fn render_with_engine(
    scene: &Scene,
    engine: &mut dyn CoverageEngine,
    options: &RenderOptions,
) -> Result<Image> {
    check_tolerance(options.tolerance)?;
    let (w, h, scale) = canvas_size(scene, options)?;
    let mut painter = EnginePainter {
        engine,
        compositor: Compositor::new(w, h, options.color_space),
        tolerance: options.tolerance,
        lines: Vec::new(),
        edges: Edges::new(w, h),
        coverage: Coverage::default(),
    };
    paint_scene(scene, scale, options.tolerance, &mut painter);
    Ok(painter.compositor.finish())
}

/// Render `scene` with `method`. [`Method::Resvg`] needs the SVG text: see
/// [`crate::reference::render_resvg`].
pub fn render(scene: &Scene, method: &Method, options: &RenderOptions) -> Result<Image> {
    if let Some(mut engine) = method.engine() {
        return render_with_engine(scene, engine.as_mut(), options);
    }
    match method {
        #[cfg(feature = "tiny-skia")]
        Method::TinySkia => crate::reference::render_tiny_skia(scene, options),
        _ => Err(Error::Method(format!(
            "method {method:?} needs the SVG text or a feature this build lacks"
        ))),
    }
}

/// The coverage of one path in device pixels on a `width × height` canvas, as a dense
/// row-major array: a convenience for tests and for callers that want coverage alone.
pub fn coverage_map(
    engine: &mut dyn CoverageEngine,
    path: &Path,
    rule: FillRule,
    width: u32,
    height: u32,
    tolerance: f64,
) -> Vec<f64> {
    let mut edges = Edges::new(width, height);
    outline_edges(path, tolerance, &mut Vec::new(), &mut edges);
    let region = FillRegion {
        edges: &edges,
        rule,
        kind: ElementKind::Path,
        transform: DAffine2::IDENTITY,
    };
    let mut cov = Coverage::default();
    engine.fill(&region, &mut cov);
    cov.to_dense(width, height)
}
