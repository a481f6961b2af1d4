//! How a path is painted: filled under a fill rule, or stroked with a pen.
//!
//! These describe geometry, not colour: they decide which points a draw item covers.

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
    #[default]
    Butt,
    Round,
    Square,
}

/// How stroke corners are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineJoin {
    #[default]
    Miter,
    Round,
    Bevel,
}

/// A stroke, in the user units of the item it belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct StrokeStyle {
    pub width: f64,
    pub cap: LineCap,
    pub join: LineJoin,
    /// Ratio of miter length to stroke width above which a miter join becomes a bevel.
    pub miter_limit: f64,
    /// Dash lengths (on, off, on, …); empty for a solid stroke.
    pub dashes: Vec<f64>,
    pub dash_offset: f64,
}

impl Default for StrokeStyle {
    fn default() -> Self {
        StrokeStyle {
            width: 1.0,
            cap: LineCap::Butt,
            join: LineJoin::Miter,
            miter_limit: 4.0,
            dashes: Vec::new(),
            dash_offset: 0.0,
        }
    }
}

/// Whether an item fills its path or strokes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Style {
    Fill(FillRule),
    Stroke(StrokeStyle),
}

