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

use crate::composite::{over, premultiplied};
use crate::coverage::Coverage;
use crate::edges::Edges;
use crate::engine::{CoverageEngine, ExactEngine, FillRegion, PrimitiveRegion};
use crate::geometry::{flatten, FillRule, Path, Primitive, StrokeStyle, Style, DEFAULT_TOLERANCE};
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

    /// Source-over of `color` through `coverage` (the compositor's [`over`]), rounding once
    /// per channel.
    fn blend(&mut self, coverage: &Coverage, color: Color) {
        let paint = premultiplied(color, ColorSpace::Srgb);
        let stride = self.stride;
        let mut put = |x: u32, y: u32, value: f32| {
            let i = y as usize * stride + x as usize * 4;
            let px = &mut self.data[i..i + 4];
            let mut dst = [0, 1, 2, 3].map(|c| px[c] as f32 / 255.0);
            over(&mut dst, paint.map(|v| v * value));
            for c in 0..4 {
                px[c] = (dst[c] * 255.0).round().clamp(0.0, 255.0) as u8;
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
        self.draw(target, path, &Style::Fill(rule), color, transform);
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
            if !outline.path.is_finite() {
                return;
            }
            self.edges.reset(w, h);
            flatten(&outline.path, self.tolerance, &mut self.edges);
            let region = FillRegion::whole(&self.edges, outline.rule);
            self.engine.fill(&region, &mut self.coverage);
        }
        target.blend(&self.coverage, color);
    }
}
