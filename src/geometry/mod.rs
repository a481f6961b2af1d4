//! Geometry stage: paths in f64, their transform to device space, stroking into fill
//! outlines, and flattening into line segments.

mod dash;
mod flatten;
mod path;
mod stroke;

pub use dash::visible_length;
pub use flatten::{flatten, DEFAULT_TOLERANCE};
pub use path::{Path, PathEl};
pub use stroke::{closing_gap, stroke_outline};
