//! prefilter: analytic prefiltering 2D rasterization.
//!
//! Every pixel gets the integral of the shape against a reconstruction filter instead of a
//! count of point samples. The pipeline runs in one direction, one module per stage:
//!
//! ```text
//! Scene ─> geometry (f64 transform, stroke, flatten) ─> edges (clipped lines)
//!       ─> engine (sparse coverage: cells and spans) ─> composite (premultiplied) ─> output
//! ```
pub mod composite;
pub mod edges;
pub mod engine;
pub mod error;
#[doc(hidden)]
pub mod fuzzing;
pub mod geometry;
pub mod input;
pub mod metrics;
pub mod output;
pub mod pixmap;
#[cfg(feature = "tiny-skia")]
pub mod reference;
pub mod render;
#[cfg(all(feature = "cli", feature = "tiny-skia"))]
pub mod report;
pub mod scene;
#[cfg(feature = "svg")]
pub mod svg;

pub use composite::{ColorSpace, Image};
pub use engine::{CoverageEngine, ExactEngine};
pub use error::{Error, Result};
pub use geometry::{Path, PathEl};
pub use render::{render, Method, RenderOptions, MAX_CANVAS_PIXELS};
pub use scene::{Color, ElementKind, FillRule, Group, Node, Scene, Shape, StrokeStyle, Style};
