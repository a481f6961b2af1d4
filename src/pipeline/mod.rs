//! The pipeline: the canvas size, the walk over the scene tree in paint order, and the
//! stages each draw item goes through — primitive or outline (device transform, stroke),
//! flatten, clip, coverage, composite — band by band.

use crate::budget::{Budget, DEFAULT_MAX_MEMORY};
use crate::composite::{Compositor, Image};
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, FillRegion};
use crate::geometry::{flatten, FillRule, Path, DEFAULT_TOLERANCE};
use crate::scene::Scene;
use crate::{ColorSpace, Error, Result};
use item::{Bands, Prepared, Scratch};
use std::sync::{Arc, Mutex};

mod display_list;
mod item;
pub(crate) use display_list::canvas_in_user_space;
pub use display_list::{device_outline, display_list, outline, Command, Outline};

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

fn render_bands(
    scene: &Scene,
    engine: &dyn CoverageEngine,
    options: &RenderOptions,
    parallel: bool,
) -> Result<Image> {
    use rayon::prelude::*;
    check_tolerance(options.tolerance)?;
    // On a pool of one thread the serial order (one item at a time) is the faster one, and
    // gives the same pixels.
    let parallel = parallel && rayon::current_num_threads() > 1;
    let (w, h, scale) = canvas_size(scene, options)?;
    let budget = Arc::new(Budget::new(options.max_memory));
    budget.charge("the canvas", w as u64 * h as u64 * 16)?;
    let mut image = Image::new(w, h);
    let bands = Bands {
        rows: BAND_ROWS,
        height: h,
        margin: engine.reach() as f64 + 1.0,
    };
    let mut compositors: Vec<Compositor<'_>> = image
        .data
        .chunks_mut((BAND_ROWS * w) as usize)
        .enumerate()
        .map(|(b, base)| {
            let rows = bands.rows_of(b as u32);
            Compositor::new(base, w, rows, options.color_space, &budget)
        })
        .collect();
    let list = display_list(scene, scale);
    let prepare = |slot: &mut Prepared, command: &Command<'_>, scratch: &mut Scratch| match *command
    {
        Command::Draw { shape, transform } => slot.prepare(
            (shape, transform),
            scratch,
            &bands,
            options.tolerance,
            &budget,
        ),
        _ => {
            slot.clear();
            Ok(())
        }
    };
    // Composite band `b` of the items `chunk` (prepared in `slots`), in paint order.
    let composite = |scratch: &mut Scratch,
                     (b, compositor): (usize, &mut Compositor<'_>),
                     chunk: &[Command<'_>],
                     slots: &[Prepared]|
     -> Result<()> {
        let b = b as u32;
        for (command, item) in chunk.iter().zip(slots) {
            match command {
                Command::PushLayer => compositor.push_layer(),
                Command::PopLayer(opacity) => compositor.pop_layer(*opacity)?,
                Command::Draw { .. } if item.bands.contains(&b) => match item.covered() {
                    Some(early) => compositor.fill(early, item.color)?,
                    None => {
                        let out = &mut scratch.coverage;
                        item.band_coverage(b, &bands, w, &mut *scratch.engine, out)?;
                        compositor.fill(out, item.color)?;
                    }
                },
                Command::Draw { .. } => {}
            }
        }
        Ok(())
    };
    let scratch = || Scratch::new(engine, w, h, &budget);
    if parallel {
        // Each thread of the pool keeps one scratch for the whole render (its buffers grow
        // once and stay in its cache). Only the thread of that index takes its lock, and
        // never waits for it: should an engine ever run rayon work inside `fill` and this
        // thread steal another band meanwhile, that band finds the lock taken and uses a
        // fresh scratch instead of deadlocking.
        let per_thread: Vec<Mutex<_>> = (0..rayon::current_num_threads())
            .map(|_| Mutex::new(scratch()))
            .collect();
        let with_scratch = |work: &mut dyn FnMut(&mut Scratch) -> Result<()>| {
            let own =
                rayon::current_thread_index().and_then(|i| per_thread.get(i)?.try_lock().ok());
            match own {
                Some(mut own) => work(&mut own),
                None => work(&mut scratch()),
            }
        };
        // One slot per item of a chunk, refilled chunk after chunk (their buffers reused).
        // While the bands composite one chunk, the next is prepared: threads a chunk's bands
        // leave idle (its items may all lie in a few bands) outline, flatten and cover
        // meanwhile.
        let fill_slots = |slots: &mut Vec<Prepared>, chunk: &[Command<'_>]| {
            if slots.len() < chunk.len() {
                slots.resize_with(chunk.len(), Prepared::new);
            }
            chunk
                .par_iter()
                .zip(slots[..chunk.len()].par_iter_mut())
                .try_for_each(|(command, slot)| {
                    with_scratch(&mut |scratch| prepare(slot, command, scratch))
                })
        };
        let chunks: Vec<&[Command<'_>]> = list.chunks(CHUNK).collect();
        let (mut current, mut next) = (Vec::new(), Vec::new());
        if let Some(first) = chunks.first() {
            fill_slots(&mut current, first)?;
        }
        for (i, chunk) in chunks.iter().enumerate() {
            let slots = &current[..chunk.len()];
            let (composited, prepared) = rayon::join(
                || {
                    compositors.par_iter_mut().enumerate().try_for_each(|band| {
                        let mut band = Some(band);
                        with_scratch(&mut |scratch| match band.take() {
                            Some(band) => composite(scratch, band, chunk, slots),
                            None => Ok(()),
                        })
                    })
                },
                || match chunks.get(i + 1) {
                    Some(following) => fill_slots(&mut next, following),
                    None => Ok(()),
                },
            );
            composited?;
            prepared?;
            std::mem::swap(&mut current, &mut next);
        }
    } else {
        // One item at a time, through every band it reaches, while its segments are still
        // in cache.
        let mut slot = [Prepared::new()];
        let mut s = scratch();
        for command in &list {
            prepare(&mut slot[0], command, &mut s)?;
            let one = std::slice::from_ref(command);
            let reach = match command {
                Command::Draw { .. } => slot[0].bands.clone(),
                _ => 0..bands.count(),
            };
            for b in reach {
                let band = (b as usize, &mut compositors[b as usize]);
                composite(&mut s, band, one, &slot)?;
            }
        }
    }
    for compositor in compositors {
        compositor.finish()?;
    }
    Ok(image)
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
