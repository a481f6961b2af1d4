//! Filling paths straight into premultiplied RGBA8 pixel buffers, for UI code that owns its
//! pixels.
//!
//! ```
//! use prefilter::pixmap::{Pixmap, Rasterizer};
//! use prefilter::{Color, FillRule, Path};
//! use glam::{DAffine2, DVec2};
//!
//! let mut pixmap = Pixmap::new(16, 16).unwrap();
//! let mut path = Path::new();
//! path.move_to(2.0, 2.0).line_to(14.0, 2.0).line_to(8.0, 14.0).close();
//! let mut rasterizer = Rasterizer::new();
//! rasterizer.fill_path(&mut pixmap.as_mut(), &path, Color::BLACK, FillRule::NonZero, DAffine2::IDENTITY);
//! // A pixel well inside the triangle is opaque black, one outside stays transparent.
//! assert_eq!(pixmap.pixel(8, 5), [0, 0, 0, 255]);
//! assert_eq!(pixmap.pixel(0, 15), [0, 0, 0, 0]);
//! ```

use crate::composite::{over, premultiplied, quantise};
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, ExactEngine, FillRegion, PrimitiveRegion};
use crate::geometry::{FillRule, Path, Primitive, StrokeStyle, Style, DEFAULT_TOLERANCE};
use crate::pipeline::{outline, MAX_CANVAS_PIXELS, MAX_CANVAS_SIDE};
use crate::scene::Color;
use crate::{ColorSpace, Error, Result};
use glam::{DAffine2, DVec2};

/// A premultiplied RGBA8 image owned by the crate.
#[derive(Clone, Debug, PartialEq)]
pub struct Pixmap {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Pixmap {
    /// A transparent pixmap; refuses empty and over-limit sizes before allocating.
    pub fn new(width: u32, height: u32) -> Result<Self> {
        check_size(width, height)?;
        Ok(Pixmap {
            width,
            height,
            data: vec![0; width as usize * height as usize * 4],
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixels, row-major, 4 bytes each.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The premultiplied RGBA of pixel `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.data[i],
            self.data[i + 1],
            self.data[i + 2],
            self.data[i + 3],
        ]
    }

    /// A view to draw into.
    pub fn as_mut(&mut self) -> PixmapMut<'_> {
        PixmapMut {
            stride: self.width as usize * 4,
            width: self.width,
            height: self.height,
            data: &mut self.data,
        }
    }
}

fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::Canvas(format!("empty canvas ({width} × {height})")));
    }
    if width > MAX_CANVAS_SIDE
        || height > MAX_CANVAS_SIDE
        || width as u64 * height as u64 > MAX_CANVAS_PIXELS
    {
        return Err(Error::Canvas(format!(
            "{width} × {height} is over the limit"
        )));
    }
    Ok(())
}

/// A caller-owned premultiplied RGBA8 buffer: `height` rows of `stride` bytes, each row
/// starting with `width` pixels of 4 bytes.
#[derive(Debug)]
pub struct PixmapMut<'a> {
    data: &'a mut [u8],
    width: u32,
    height: u32,
    stride: usize,
}

impl<'a> PixmapMut<'a> {
    /// Wrap a buffer; fails when it is too small for the size and stride.
    pub fn from_bytes(data: &'a mut [u8], width: u32, height: u32, stride: usize) -> Result<Self> {
        check_size(width, height)?;
        let row = width as usize * 4;
        let needed = (height as usize - 1)
            .checked_mul(stride)
            .and_then(|n| n.checked_add(row));
        if stride < row || needed.is_none_or(|n| data.len() < n) {
            return Err(Error::Canvas(format!(
                "buffer of {} bytes is too small for {width} × {height} with stride {stride}",
                data.len()
            )));
        }
        Ok(PixmapMut {
            data,
            width,
            height,
            stride,
        })
    }

    /// Source-over of `color` through `coverage` (the compositor's [`over`]), each channel
    /// rounded once by the compositor's [`quantise`]. A `mask` (one byte per pixel, rows of
    /// `width`) scales the coverage by `mask / 255`.
    fn blend(&mut self, coverage: &Coverage, color: Color, mask: Option<&[u8]>) {
        let paint = premultiplied(color, ColorSpace::Srgb);
        let (stride, width) = (self.stride, self.width as usize);
        let mut put = |x: u32, y: u32, mut value: f32| {
            if let Some(mask) = mask {
                value *= mask[y as usize * width + x as usize] as f32 / 255.0;
            }
            let i = y as usize * stride + x as usize * 4;
            let px = &mut self.data[i..i + 4];
            let mut dst = [0, 1, 2, 3].map(|c| px[c] as f32 / 255.0);
            over(&mut dst, paint.map(|v| v * value));
            for c in 0..4 {
                px[c] = quantise(dst[c], 255.0) as u8;
            }
        };
        for c in &coverage.cells {
            put(c.x, c.y, c.value);
        }
        for s in &coverage.spans {
            for x in s.x0..s.x1 {
                put(x, s.y, s.value);
            }
        }
    }
}

/// Fills paths into pixel buffers with a coverage engine (the exact engine by default).
pub struct Rasterizer {
    engine: Box<dyn CoverageEngine>,
    tolerance: f64,
    edges: Edges,
    coverage: Coverage,
}

impl Default for Rasterizer {
    fn default() -> Self {
        Self::new()
    }
}

impl Rasterizer {
    /// A rasterizer with the exact engine and the default flattening tolerance.
    pub fn new() -> Self {
        Self::with_engine(Box::new(ExactEngine::new()))
    }

    /// A rasterizer with another coverage engine.
    pub fn with_engine(engine: Box<dyn CoverageEngine>) -> Self {
        Rasterizer {
            engine,
            tolerance: DEFAULT_TOLERANCE,
            edges: Edges::default(),
            coverage: Coverage::default(),
        }
    }

    /// Set the curve flattening tolerance in device pixels (positive and finite).
    pub fn set_tolerance(&mut self, tolerance: f64) -> Result<()> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(Error::InvalidNumber(format!("tolerance {tolerance}")));
        }
        self.tolerance = tolerance;
        Ok(())
    }

    /// Fill `path`, mapped by `transform` into the target's pixels, with `color` (straight
    /// alpha, sRGB) under `rule`. Non-finite geometry draws nothing.
    pub fn fill_path(
        &mut self,
        target: &mut PixmapMut<'_>,
        path: &Path,
        color: Color,
        rule: FillRule,
        transform: DAffine2,
    ) {
        self.draw(target, path, &Style::Fill(rule), color, transform, None);
    }

    /// Stroke `path` with `style` (in the path's units), mapped by `transform`.
    pub fn stroke_path(
        &mut self,
        target: &mut PixmapMut<'_>,
        path: &Path,
        color: Color,
        style: &StrokeStyle,
        transform: DAffine2,
    ) {
        self.draw(
            target,
            path,
            &Style::Stroke(style.clone()),
            color,
            transform,
            None,
        );
    }

    /// The one route of both: the primitive when the engine claims it, else the outline.
    fn draw(
        &mut self,
        target: &mut PixmapMut<'_>,
        path: &Path,
        style: &Style,
        color: Color,
        transform: DAffine2,
        mask: Option<&[u8]>,
    ) {
        let (w, h) = (target.width, target.height);
        if !transform.is_finite() || transform.matrix2.determinant() == 0.0 {
            return;
        }
        let claimed =
            Primitive::recognise(path, style, transform).filter(|p| self.engine.claims(p.kind()));
        if let Some(primitive) = claimed {
            let region = PrimitiveRegion {
                primitive,
                width: w,
                height: h,
                rows: 0..h,
            };
            self.engine.fill_primitive(&region, &mut self.coverage);
        } else {
            let canvas = DVec2::new(w as f64, h as f64);
            let outline = outline(path, style, transform, self.tolerance, canvas);
            if !outline.is_finite() {
                return;
            }
            self.edges.reset(w, h);
            outline.flatten_into(self.tolerance, &mut self.edges);
            let region = FillRegion::whole(&self.edges, outline.rule);
            self.engine.fill(&region, &mut self.coverage);
        }
        target.blend(&self.coverage, color, mask);
    }
}

/// What the tiny-skia bridge ([`FillExact`], [`Rasterizer::fill_tiny_skia`]) refuses to
/// draw. Nothing is drawn when it is returned.
#[cfg(feature = "tiny-skia")]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Unsupported {
    /// A gradient or pattern shader: only `Shader::SolidColor` is drawn.
    Shader,
    /// A blend mode other than `SourceOver`.
    BlendMode(tiny_skia::BlendMode),
    /// A colour space other than `ColorSpace::Linear` (tiny-skia's default, which blends
    /// the stored sRGB values as they are, as this crate does).
    ColorSpace(tiny_skia::ColorSpace),
    /// A mask whose size differs from the pixmap's.
    Mask,
    /// `LineJoin::MiterClip`, which has no counterpart here.
    LineJoin,
    /// A dash pattern that could not be read back from tiny-skia, or dashes on a hairline
    /// (a stroke of width 0).
    Dash,
    /// A pixmap over this crate's canvas limits ([`crate::MAX_CANVAS_PIXELS`], 65536 px a
    /// side).
    Canvas,
}

#[cfg(feature = "tiny-skia")]
impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unsupported::Shader => write!(f, "only solid colour shaders are drawn"),
            Unsupported::BlendMode(m) => write!(f, "blend mode {m:?}: only SourceOver is drawn"),
            Unsupported::ColorSpace(c) => write!(f, "colour space {c:?}: only Linear is drawn"),
            Unsupported::Mask => write!(f, "the mask's size differs from the pixmap's"),
            Unsupported::LineJoin => write!(f, "LineJoin::MiterClip is not drawn"),
            Unsupported::Dash => write!(f, "this dash pattern is not drawn"),
            Unsupported::Canvas => write!(f, "the pixmap is over the canvas limits"),
        }
    }
}

#[cfg(feature = "tiny-skia")]
impl std::error::Error for Unsupported {}

/// A tiny-skia pixmap's pixels, borrowed (tiny-skia's are premultiplied RGBA8 rows of
/// `width·4` bytes, as here): no copy. Fails over the canvas limits.
#[cfg(feature = "tiny-skia")]
impl<'a> TryFrom<&'a mut tiny_skia::PixmapMut<'_>> for PixmapMut<'a> {
    type Error = Error;

    fn try_from(pixmap: &'a mut tiny_skia::PixmapMut<'_>) -> Result<Self> {
        let (w, h) = (pixmap.width(), pixmap.height());
        PixmapMut::from_bytes(pixmap.data_mut(), w, h, w as usize * 4)
    }
}

/// A tiny-skia pixmap's pixels, borrowed: no copy. Fails over the canvas limits.
#[cfg(feature = "tiny-skia")]
impl<'a> TryFrom<&'a mut tiny_skia::Pixmap> for PixmapMut<'a> {
    type Error = Error;

    fn try_from(pixmap: &'a mut tiny_skia::Pixmap) -> Result<Self> {
        let (w, h) = (pixmap.width(), pixmap.height());
        PixmapMut::from_bytes(pixmap.data_mut(), w, h, w as usize * 4)
    }
}

#[cfg(feature = "tiny-skia")]
impl Rasterizer {
    /// [`FillExact::fill_path_exact`] with this rasterizer's engine and tolerance.
    pub fn fill_tiny_skia(
        &mut self,
        target: &mut tiny_skia::PixmapMut<'_>,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        fill_rule: tiny_skia::FillRule,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported> {
        let color = crate::interop::color_of(paint)?;
        let mask = mask_of(target, mask)?;
        let mut dst = PixmapMut::try_from(target).map_err(|_| Unsupported::Canvas)?;
        let style = Style::Fill(fill_rule.into());
        let t = crate::interop::affine_of(transform);
        self.draw(&mut dst, &Path::from(path), &style, color, t, mask);
        Ok(())
    }

    /// [`FillExact::stroke_path_exact`] with this rasterizer's engine and tolerance.
    pub fn stroke_tiny_skia(
        &mut self,
        target: &mut tiny_skia::PixmapMut<'_>,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        stroke: &tiny_skia::Stroke,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported> {
        let color = crate::interop::color_of(paint)?;
        let mut style = StrokeStyle::try_from(stroke)?;
        let mask = mask_of(target, mask)?;
        let mut dst = PixmapMut::try_from(target).map_err(|_| Unsupported::Canvas)?;
        // tiny-skia draws nothing for these, and so do we.
        if !(style.width >= 0.0 && style.width.is_finite()) {
            return Ok(());
        }
        let (mut path, mut t) = (Path::from(path), crate::interop::affine_of(transform));
        if style.width == 0.0 {
            // A hairline: 1 device pixel wide whatever the transform.
            if !style.dashes.is_empty() {
                return Err(Unsupported::Dash);
            }
            if !t.is_finite() || t.matrix2.determinant() == 0.0 {
                return Ok(());
            }
            path = path.transformed(&t);
            t = DAffine2::IDENTITY;
            style.width = 1.0;
        }
        self.draw(&mut dst, &path, &Style::Stroke(style), color, t, mask);
        Ok(())
    }
}

/// The mask's bytes, when it has the pixmap's size.
#[cfg(feature = "tiny-skia")]
fn mask_of<'m>(
    target: &tiny_skia::PixmapMut<'_>,
    mask: Option<&'m tiny_skia::Mask>,
) -> std::result::Result<Option<&'m [u8]>, Unsupported> {
    match mask {
        None => Ok(None),
        Some(m) if m.width() == target.width() && m.height() == target.height() => {
            Ok(Some(m.data()))
        }
        Some(_) => Err(Unsupported::Mask),
    }
}

/// Exact-coverage drawing for tiny-skia pixmaps, with tiny-skia's own signatures: a program
/// that draws with tiny-skia switches a call to this crate's exact box-filter coverage by
/// adding `_exact` to the method's name (and handling the [`Unsupported`] result).
///
/// ```
/// use prefilter::pixmap::FillExact;
/// use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Transform};
///
/// let mut pixmap = Pixmap::new(16, 16).unwrap();
/// let path = PathBuilder::from_rect(tiny_skia::Rect::from_ltrb(2.0, 2.0, 10.5, 12.25).unwrap());
/// let mut paint = Paint::default();
/// paint.set_color_rgba8(0, 0, 0, 255);
/// // Before: pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None);
/// pixmap.fill_path_exact(&path, &paint, FillRule::Winding, Transform::identity(), None).unwrap();
/// // The right column is half covered, the bottom row a quarter: round(255·area).
/// assert_eq!(pixmap.pixel(10, 5).unwrap().alpha(), 128);
/// assert_eq!(pixmap.pixel(5, 12).unwrap().alpha(), 64);
/// assert_eq!(pixmap.pixel(5, 5).unwrap().alpha(), 255);
/// ```
///
/// What is drawn, and what is refused with [`Unsupported`] (drawing nothing):
///
/// - **Paint**: a solid colour (`Shader::SolidColor`) blended source-over on the stored
///   values (`ColorSpace::Linear`, tiny-skia's default). Gradients and patterns, every other
///   blend mode and the gamma colour spaces are refused. `anti_alias` and
///   `force_hq_pipeline` are ignored: coverage is always the exact area.
/// - **Path and transform**: any path, any transform (converted to f64); a transform that is
///   not finite or not invertible draws nothing.
/// - **Stroke**: width, caps, joins, miter limit and dashes. `LineJoin::MiterClip` is
///   refused. A negative or non-finite width draws nothing (as in tiny-skia); a width of 0
///   (a hairline) is stroked 1 device pixel wide (refused with dashes).
/// - **Mask**: coverage times `mask / 255` per pixel; a mask of another size is refused.
/// - **Pixmap**: over [`crate::MAX_CANVAS_PIXELS`] or 65536 px a side is refused.
///
/// Every call runs the exact engine through a rasterizer kept per thread (its scratch
/// reused). For another engine or tolerance, use [`Rasterizer::fill_tiny_skia`] and
/// [`Rasterizer::stroke_tiny_skia`], which these call.
#[cfg(feature = "tiny-skia")]
pub trait FillExact {
    /// Fill `path` like tiny-skia's `fill_path`, with exact coverage.
    fn fill_path_exact(
        &mut self,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        fill_rule: tiny_skia::FillRule,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported>;

    /// Stroke `path` like tiny-skia's `stroke_path`, with exact coverage.
    fn stroke_path_exact(
        &mut self,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        stroke: &tiny_skia::Stroke,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported>;
}

#[cfg(feature = "tiny-skia")]
thread_local! {
    static RASTERIZER: std::cell::RefCell<Rasterizer> = std::cell::RefCell::new(Rasterizer::new());
}

#[cfg(feature = "tiny-skia")]
impl FillExact for tiny_skia::PixmapMut<'_> {
    fn fill_path_exact(
        &mut self,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        fill_rule: tiny_skia::FillRule,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported> {
        RASTERIZER
            .with_borrow_mut(|r| r.fill_tiny_skia(self, path, paint, fill_rule, transform, mask))
    }

    fn stroke_path_exact(
        &mut self,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        stroke: &tiny_skia::Stroke,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported> {
        RASTERIZER
            .with_borrow_mut(|r| r.stroke_tiny_skia(self, path, paint, stroke, transform, mask))
    }
}

#[cfg(feature = "tiny-skia")]
impl FillExact for tiny_skia::Pixmap {
    fn fill_path_exact(
        &mut self,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        fill_rule: tiny_skia::FillRule,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported> {
        self.as_mut()
            .fill_path_exact(path, paint, fill_rule, transform, mask)
    }

    fn stroke_path_exact(
        &mut self,
        path: &tiny_skia::Path,
        paint: &tiny_skia::Paint<'_>,
        stroke: &tiny_skia::Stroke,
        transform: tiny_skia::Transform,
        mask: Option<&tiny_skia::Mask>,
    ) -> std::result::Result<(), Unsupported> {
        self.as_mut()
            .stroke_path_exact(path, paint, stroke, transform, mask)
    }
}
