//! How a path is painted: filled under a fill rule, or stroked with a pen.
//!
//! These describe geometry, not colour: they decide which points a draw item covers.

use std::sync::Arc;

/// Which points a closed path encloses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FillRule {
    /// Inside where the winding number is not zero.
    #[default]
    NonZero,
    /// Inside where the winding number is odd.
    EvenOdd,
}

impl FillRule {
    /// Whether a point of winding number `w` is inside.
    #[inline]
    pub fn inside(self, w: i32) -> bool {
        match self {
            FillRule::NonZero => w != 0,
            FillRule::EvenOdd => w & 1 != 0,
        }
    }
}

/// How stroke ends are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineCap {
    /// The stroke ends at the end point.
    #[default]
    Butt,
    /// A half disc of the pen's width beyond the end point.
    Round,
    /// A half square of the pen's width beyond the end point.
    Square,
}

/// How stroke corners are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineJoin {
    /// The outer sides extended to meet (up to the miter limit).
    #[default]
    Miter,
    /// A disc of the pen's width at the corner.
    Round,
    /// The outer corners joined by a straight line.
    Bevel,
}

/// A stroke, in the user units of the item it belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct StrokeStyle {
    /// The pen's width.
    pub width: f64,
    /// How open ends are drawn.
    pub cap: LineCap,
    /// How corners are drawn.
    pub join: LineJoin,
    /// Ratio of miter length to stroke width above which a miter join becomes a bevel.
    pub miter_limit: f64,
    /// Dash lengths (on, off, on, …); empty for a solid stroke. Shared, not copied, between
    /// the items that use one pattern (an SVG group's `stroke-dasharray` is inherited by
    /// every stroke inside it).
    pub dashes: Arc<[f64]>,
    /// How far into the dash pattern the stroke starts.
    pub dash_offset: f64,
}

impl Default for StrokeStyle {
    fn default() -> Self {
        StrokeStyle {
            width: 1.0,
            cap: LineCap::Butt,
            join: LineJoin::Miter,
            miter_limit: 4.0,
            dashes: Arc::new([]),
            dash_offset: 0.0,
        }
    }
}

/// Whether an item fills its path or strokes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Style {
    /// Fill the path under a fill rule.
    Fill(FillRule),
    /// Stroke the path with a pen.
    Stroke(StrokeStyle),
}
