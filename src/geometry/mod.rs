//! Geometry: paths in f64, how they are painted (fill rule, stroke), the shapes with closed
//! forms (primitives), stroking into fill outlines, flattening into line segments, and the
//! segment vocabulary every later stage shares.

mod dash;
pub(crate) use dash::clip_line;
mod flatten;
mod path;
mod primitive;
mod segment;
mod stroke;
mod style;

pub use dash::visible_length;
pub use flatten::{flatten, flatten_transformed, DEFAULT_TOLERANCE};
pub use path::{Path, PathEl};
pub use primitive::{circle_of, rect_of, Primitive, PrimitiveKind};
pub use segment::{x_at, y_at, ActiveSegments, Line, LineSink, Segment};
pub use stroke::{closing_gap, stroke_outline};
pub use style::{FillRule, LineCap, LineJoin, StrokeStyle, Style};
