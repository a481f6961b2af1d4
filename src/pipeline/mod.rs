//! The pipeline: the canvas size, the walk over the scene tree in paint order, and the
//! stages each draw item goes through — primitive or outline (device transform, stroke),
//! flatten, clip, coverage, composite — band by band.

use crate::budget::DEFAULT_MAX_MEMORY;
use crate::composite::Image;
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, FillRegion};
use crate::geometry::{flatten, FillRule, Path, DEFAULT_TOLERANCE};
use crate::scene::Scene;
use crate::{ColorSpace, Error, Result};
use bands::render_bands;

mod bands;
mod display_list;
mod item;
mod staircase;
pub(crate) use display_list::canvas_in_user_space;
pub use display_list::{
    device_outline, display_list, outline, ClipEntry, Command, DisplayList, Outline,
};
pub(crate) use staircase::staircase;

/// The largest canvas accepted, in pixels (8192 × 8192). Checked before anything is
/// allocated; one f32 RGBA layer of this size takes 1 GiB.
pub const MAX_CANVAS_PIXELS: u64 = 1 << 26;

/// The largest side accepted, in pixels.
pub const MAX_CANVAS_SIDE: u32 = 1 << 16;

/// Everything that decides the pixels besides the scene and the method.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Output width in pixels; the height follows the aspect ratio.
    pub width: Option<u32>,
    /// Scale factor on the scene's own size (ignored when `width` is set).
    pub zoom: Option<f64>,
    /// Flattening tolerance in device pixels.
    pub tolerance: f64,
    /// Where blending happens.
    pub color_space: ColorSpace,
    /// Bytes the render may allocate for what the scene makes it hold: the canvas, group
    /// layers and the flattened segments of the items being drawn (see [`crate::budget`]).
    /// Over it the render stops with [`Error::Budget`].
    pub max_memory: u64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: None,
            zoom: None,
            tolerance: DEFAULT_TOLERANCE,
            color_space: ColorSpace::Srgb,
            max_memory: DEFAULT_MAX_MEMORY,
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
    // The size resvg gives, computed as it does (in f32, from the document size rounded
    // up), so that outputs of both can be compared pixel for pixel.
    let (iw, ih) = (w.ceil() as f32, h.ceil() as f32);
    let (scale, dw, dh) = match (options.width, options.zoom) {
        (Some(0), _) => return Err(Error::Canvas("width must be at least 1".into())),
        (Some(px), _) => (
            px as f64 / w,
            px as f64,
            (px as f32 * ih / iw).ceil() as f64,
        ),
        (None, Some(z)) if !(z.is_finite() && z > 0.0) => {
            return Err(Error::InvalidNumber(format!("zoom {z}")))
        }
        (None, Some(z)) => (
            z,
            (iw * z as f32).ceil() as f64,
            (ih * z as f32).ceil() as f64,
        ),
        (None, None) => (1.0, iw as f64, ih as f64),
    };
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

/// Rows per band. Fixed (not derived from the thread count), so the image is the same
/// whatever the number of threads; small enough that a band's pixels and layers stay in
/// cache while its items are composited.
pub const BAND_ROWS: u32 = 32;

/// Draw items prepared together before they are composited band by band. Two chunks are
/// held at once (one composited while the next is prepared): this bounds the segments held.
const CHUNK: usize = 256;

/// Render `scene` with `engine` on the calling thread.
pub fn render_with_engine(
    scene: &Scene,
    engine: &mut dyn CoverageEngine,
    options: &RenderOptions,
) -> Result<Image> {
    engine.prepare();
    render_bands(scene, &*engine, options, false)
}

/// Render `scene` with copies of `engine` (see [`CoverageEngine::fork`]) on rayon's
/// thread pool: items are outlined in parallel, then the bands of the canvas are
/// rasterised and composited in parallel, each band taking the items in paint order. The
/// pixels are bit-identical to [`render_with_engine`] for any number of threads. Nothing is
/// locked while work runs, so a caller's own rayon work can never deadlock with it.
pub fn render_parallel(
    scene: &Scene,
    engine: &dyn CoverageEngine,
    options: &RenderOptions,
) -> Result<Image> {
    let mut prototype = engine.fork();
    prototype.prepare();
    render_bands(scene, &*prototype, options, true)
}

/// The coverage of one path in device pixels on a `width × height` canvas, as a dense
/// row-major array: a convenience for tests and for callers that want coverage alone. The
/// general route, whole canvas at once.
pub fn coverage_map(
    engine: &mut dyn CoverageEngine,
    path: &Path,
    rule: FillRule,
    width: u32,
    height: u32,
    tolerance: f64,
) -> Vec<f64> {
    let mut edges = Edges::new(width, height);
    flatten(path, tolerance, &mut edges);
    let mut cov = Coverage::default();
    engine.fill(&FillRegion::whole(&edges, rule), &mut cov);
    cov.to_dense(width, height)
}
