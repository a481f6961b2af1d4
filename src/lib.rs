//! prefilter: analytic prefiltering 2D rasterization.
//!
//! Every pixel gets the integral of the shape against a reconstruction filter instead of a
//! count of point samples. The pipeline runs in one direction, one module per stage:
//!
//! ```text
//! Scene ─> geometry (f64 transform; primitives; stroke, flatten) ─> edges (clipped lines)
//!       ─> engine (sparse coverage: cells and spans, band by band) ─> composite ─> output
//! ```
//!
//! Dependencies point one way: `geometry ← scene ← edges ← coverage ← engine ← composite ←
//! shading (paints per pixel) ← pipeline ← {methods, pixmap, reference} ← report, cli`.
//!
//! ```
//! use prefilter::{Color, FillRule, Method, Path, RenderOptions, Scene, Shape};
//!
//! let mut scene = Scene::new(32.0, 32.0);
//! scene.push(Shape::fill(Path::circle(16.0, 16.0, 10.0), FillRule::NonZero, Color::BLACK));
//! let image = prefilter::render(&scene, &Method::exact(), &RenderOptions::default()).unwrap();
//! assert_eq!(image.pixel(16, 16), [0.0, 0.0, 0.0, 1.0]);
//! ```
#![warn(missing_docs)]

mod area;
mod clip;
mod composite;
mod coverage;
mod error;
mod geometry;
mod interop;
mod scene;
mod scene_methods;
mod shading;

pub mod budget;
pub mod edges;
pub mod engine;
#[doc(hidden)]
pub mod fuzzing;
pub mod input;
pub mod methods;
pub mod metrics;
pub mod output;
pub mod pipeline;
pub mod pixmap;
#[cfg(feature = "tiny-skia")]
pub mod reference;
#[cfg(all(feature = "cli", feature = "tiny-skia"))]
pub mod report;
#[cfg(feature = "svg")]
pub mod svg;

pub use budget::{Budget, DEFAULT_MAX_MEMORY};
pub use composite::{linear_to_srgb, srgb_to_linear, ColorSpace, Compositor, Image};
pub use coverage::{Cell, Coverage, Span};
pub use engine::{ConeEngine, CoverageEngine, ExactEngine};
pub use error::{Error, Result};
pub use geometry::{
    circle_of, flatten, flatten_transformed, rect_of, stroke_outline, ActiveSegments, FillRule,
    Line, LineCap, LineJoin, LineSink, Path, PathEl, Primitive, PrimitiveKind, Segment,
    StrokeStyle, Style, DEFAULT_TOLERANCE,
};
pub use methods::{render, render_document, Method};
pub use pipeline::{RenderOptions, MAX_CANVAS_PIXELS};
#[cfg(feature = "tiny-skia")]
pub use pixmap::{FillExact, Unsupported};
pub use scene::{
    BlendMode, ClipPath, ClipShape, Color, ElementKind, Gradient, GradientStop, Group, ImageFilter,
    ImagePaint, Interpolation, LinearGradient, Mask, MaskKind, Node, Paint, RadialGradient, Scene,
    Shape, SpreadMethod, Texels,
};
pub use scene_methods::{fxaa, FXAA_PRESET};
