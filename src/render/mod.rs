//! Rendering a scene: the canvas size, the walk over the scene tree in paint order, and the
//! stages each draw item goes through (device transform, stroke, flatten, clip, coverage,
//! composite).

use crate::composite::{ColorSpace, Compositor, Image};
use crate::edges::{Edges, Line};
use crate::engine::{
    Cell, Coverage, CoverageEngine, ExactEngine, FillRegion, Filter, Pattern, PointEngine, Span,
    SupersampleEngine,
};
use crate::geometry::{flatten, Path, DEFAULT_TOLERANCE};
use crate::scene::{ElementKind, FillRule, Scene, Shape};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};

mod display_list;
pub(crate) use display_list::canvas_in_user_space;
pub use display_list::{device_outline, display_list, Command, Outline};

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
    /// Ground truth: `n × n` samples per pixel at `pattern`, weighted by `filter`
    /// (`supersample:N:FILTER[:PATTERN]`, see [`SupersampleEngine`]).
    Supersample {
        n: u32,
        filter: Filter,
        pattern: Pattern,
    },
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
            ("supersample", _) => {
                let parts: Vec<&str> = s.split(':').collect();
                let (n, filter, pattern) = match parts[..] {
                    [_, n, f] => (n, f, None),
                    [_, n, f, p] => (n, f, Some(p)),
                    _ => {
                        return Err(Error::Method(format!(
                            "`{s}`: expected supersample:N:FILTER[:PATTERN]"
                        )))
                    }
                };
                let n: u32 = n.parse().map_err(|_| {
                    Error::Method(format!("`{s}`: N must be a whole number, not `{n}`"))
                })?;
                let filter: Filter = filter.parse()?;
                let pattern: Pattern = pattern.map_or(Ok(Pattern::default()), str::parse)?;
                SupersampleEngine::new(n, filter, pattern)?;
                Ok(Method::Supersample {
                    n,
                    filter,
                    pattern,
                })
            }
            ("abuffer" | "cone", _) => Err(Error::Method(format!(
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
            Method::Supersample { n, filter, pattern } => {
                SupersampleEngine::new(*n, *filter, *pattern)
                    .ok()
                    .map(|e| Box::new(e) as Box<dyn CoverageEngine>)
            }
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
    if !(dw <= MAX_CANVAS_SIDE as f64 && dh <= MAX_CANVAS_SIDE as f64)
        || dw * dh > MAX_CANVAS_PIXELS as f64
    {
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

/// Flatten a device-space `outline` and clip it into `edges` (whose canvas size is kept).
pub(crate) fn outline_edges(outline: &Path, tolerance: f64, edges: &mut Edges) {
    edges.reset(edges.width(), edges.height());
    flatten(outline, tolerance, edges);
}

/// One engine with its scratch space: turns draw items into coverage.
struct Worker<'a> {
    engine: Box<dyn CoverageEngine + 'a>,
    tolerance: f64,
    edges: Edges,
    /// On worker threads: a second engine for the lower half of a large item.
    split: Option<Split<'a>>,
}

/// Scratch for rasterising the two halves of one large item at once.
struct Split<'a> {
    engine: Box<dyn CoverageEngine + 'a>,
    top: Edges,
    bottom: Edges,
    lower: Coverage,
}

/// Items with at least this many segments are cut in two bands rasterised in parallel
/// (engines whose rows are independent only).
const SPLIT_LINES: usize = 8192;

impl<'a> Worker<'a> {
    fn new(engine: Box<dyn CoverageEngine + 'a>, width: u32, height: u32, tolerance: f64) -> Self {
        Worker {
            engine,
            tolerance,
            edges: Edges::new(width, height),
            split: None,
        }
    }

    /// Outline, flatten, clip and rasterise one item into `out`.
    fn coverage(&mut self, shape: &Shape, transform: DAffine2, out: &mut Coverage) {
        let canvas = DVec2::new(self.edges.width() as f64, self.edges.height() as f64);
        let outline = device_outline(shape, transform, self.tolerance, canvas);
        outline_edges(&outline.path, self.tolerance, &mut self.edges);
        let region = |edges| FillRegion {
            edges,
            rule: outline.rule,
            kind: outline.kind,
            transform: outline.transform,
        };
        let (lo, hi) = self.edges.y_range().unwrap_or((0.0, 0.0));
        match self.split.as_mut() {
            Some(split)
                if self.edges.lines().len() >= SPLIT_LINES
                    && hi - lo >= 64.0
                    && self.engine.rows_independent() =>
            {
                // Rows are independent: the bands give the same pixels as the whole, and
                // translating by a whole row is exact in f64.
                let mid = (0.5 * (lo + hi)).floor();
                let (w, h) = (self.edges.width(), self.edges.height());
                split.top.reset(w, mid as u32);
                split.bottom.reset(w, h - mid as u32);
                let shift = DVec2::new(0.0, mid);
                for l in self.edges.lines() {
                    split.top.push(*l);
                    split.bottom.push(Line::new(l.p0 - shift, l.p1 - shift));
                }
                let (engine, top, bottom, lower) = (
                    &mut self.engine,
                    &split.top,
                    &split.bottom,
                    &mut split.lower,
                );
                let other = &mut split.engine;
                rayon::join(
                    || engine.fill(&region(top), out),
                    || other.fill(&region(bottom), lower),
                );
                let dy = mid as u32;
                out.cells
                    .extend(lower.cells.iter().map(|c| Cell { y: c.y + dy, ..*c }));
                out.spans
                    .extend(lower.spans.iter().map(|s| Span { y: s.y + dy, ..*s }));
            }
            _ => self.engine.fill(&region(&self.edges), out),
        }
    }
}

/// Render `scene` with one coverage engine on the calling thread.
pub fn render_with_engine(
    scene: &Scene,
    engine: &mut dyn CoverageEngine,
    options: &RenderOptions,
) -> Result<Image> {
    check_tolerance(options.tolerance)?;
    let (w, h, scale) = canvas_size(scene, options)?;
    let mut compositor = Compositor::new(w, h, options.color_space);
    let mut worker = Worker::new(Box::new(BorrowedEngine(engine)), w, h, options.tolerance);
    let mut coverage = Coverage::default();
    for command in display_list(scene, scale) {
        match command {
            Command::PushLayer => compositor.push_layer(),
            Command::PopLayer(opacity) => compositor.pop_layer(opacity),
            Command::Draw { shape, transform } => {
                worker.coverage(shape, transform, &mut coverage);
                compositor.fill(&coverage, shape.color);
            }
        }
    }
    Ok(compositor.finish())
}

/// Lends a caller's engine to a [`Worker`].
struct BorrowedEngine<'a>(&'a mut dyn CoverageEngine);

impl CoverageEngine for BorrowedEngine<'_> {
    fn name(&self) -> String {
        self.0.name()
    }

    fn rows_independent(&self) -> bool {
        self.0.rows_independent()
    }

    fn fill(&mut self, region: &FillRegion<'_>, out: &mut Coverage) {
        self.0.fill(region, out)
    }
}

/// Draw items rasterised together before they are composited in order.
const BATCH: usize = 256;

/// Render `scene` with an engine per worker thread from `make_engine`. Items are rasterised
/// in parallel, a batch at a time, while the previous batch is composited in paint order, so
/// the pixels are bit-identical to [`render_with_engine`] for any number of threads.
pub fn render_parallel(
    scene: &Scene,
    make_engine: &(dyn Fn() -> Box<dyn CoverageEngine> + Sync),
    options: &RenderOptions,
) -> Result<Image> {
    use rayon::prelude::*;
    use std::sync::Mutex;
    check_tolerance(options.tolerance)?;
    let (w, h, scale) = canvas_size(scene, options)?;
    let mut compositor = Compositor::new(w, h, options.color_space);
    let workers: Vec<Mutex<Worker<'static>>> = (0..rayon::current_num_threads().max(1))
        .map(|_| {
            let mut worker = Worker::new(make_engine(), w, h, options.tolerance);
            worker.split = Some(Split {
                engine: make_engine(),
                top: Edges::new(w, h),
                bottom: Edges::new(w, h),
                lower: Coverage::default(),
            });
            Mutex::new(worker)
        })
        .collect();
    // Each batch's coverage goes into buffers reused two batches later.
    let rasterise = |batch: &[Command<'_>], out: &mut Vec<Coverage>| {
        out.resize_with(batch.len(), Coverage::default);
        out.par_iter_mut()
            .zip(batch)
            .for_each(|(coverage, command)| {
                coverage.clear();
                if let Command::Draw { shape, transform } = *command {
                    let i = rayon::current_thread_index().unwrap_or(0) % workers.len();
                    let mut worker = workers[i].lock().unwrap_or_else(|e| e.into_inner());
                    worker.coverage(shape, transform, coverage);
                }
            });
    };
    let composite = |compositor: &mut Compositor, batch: &[Command<'_>], coverages: &[Coverage]| {
        for (command, coverage) in batch.iter().zip(coverages) {
            match *command {
                Command::PushLayer => compositor.push_layer(),
                Command::PopLayer(opacity) => compositor.pop_layer(opacity),
                Command::Draw { shape, .. } => compositor.fill(coverage, shape.color),
            }
        }
    };
    let list = display_list(scene, scale);
    let (mut ready, mut next) = (Vec::new(), Vec::new());
    let mut previous: &[Command<'_>] = &[];
    for batch in list.chunks(BATCH) {
        rayon::join(
            || composite(&mut compositor, previous, &ready),
            || rasterise(batch, &mut next),
        );
        std::mem::swap(&mut ready, &mut next);
        previous = batch;
    }
    composite(&mut compositor, previous, &ready);
    Ok(compositor.finish())
}

/// Render `scene` with `method`. [`Method::Resvg`] needs the SVG text: see
/// [`crate::reference::render_resvg`].
pub fn render(scene: &Scene, method: &Method, options: &RenderOptions) -> Result<Image> {
    if method.engine().is_some() {
        let make = || method.engine().expect("method has an engine");
        return render_parallel(scene, &make, options);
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
    outline_edges(path, tolerance, &mut edges);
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
