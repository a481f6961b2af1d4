//! Conversions to and from the types of the crates UI code already uses: kurbo's
//! [`BezPath`] both ways, and with the `tiny-skia` feature tiny-skia's path, fill rule,
//! caps, joins and stroke into this crate's (the drawing itself is
//! [`crate::pixmap::FillExact`]).

use crate::geometry::{Path, PathEl};
use glam::DVec2;
use kurbo::{BezPath, PathEl as K, Point};

impl From<&BezPath> for Path {
    /// The same commands, in f64 as kurbo has them.
    fn from(bez: &BezPath) -> Path {
        let p = |q: Point| DVec2::new(q.x, q.y);
        let mut path = Path::new();
        for el in bez.elements() {
            path.push(match *el {
                K::MoveTo(a) => PathEl::MoveTo(p(a)),
                K::LineTo(a) => PathEl::LineTo(p(a)),
                K::QuadTo(c, a) => PathEl::QuadTo(p(c), p(a)),
                K::CurveTo(c1, c2, a) => PathEl::CubicTo(p(c1), p(c2), p(a)),
                K::ClosePath => PathEl::Close,
            });
        }
        path
    }
}

impl From<BezPath> for Path {
    fn from(bez: BezPath) -> Path {
        Path::from(&bez)
    }
}

impl From<&Path> for BezPath {
    /// The same commands.
    fn from(path: &Path) -> BezPath {
        let p = |v: DVec2| Point::new(v.x, v.y);
        let mut bez = BezPath::new();
        for el in path.elements() {
            match *el {
                PathEl::MoveTo(a) => bez.move_to(p(a)),
                PathEl::LineTo(a) => bez.line_to(p(a)),
                PathEl::QuadTo(c, a) => bez.quad_to(p(c), p(a)),
                PathEl::CubicTo(c1, c2, a) => bez.curve_to(p(c1), p(c2), p(a)),
                PathEl::Close => bez.close_path(),
            }
        }
        bez
    }
}

impl From<Path> for BezPath {
    fn from(path: Path) -> BezPath {
        BezPath::from(&path)
    }
}

/// tiny-skia's types into this crate's: points from f32 to f64, exactly.
#[cfg(feature = "tiny-skia")]
mod skia {
    use crate::geometry::{FillRule, LineCap, LineJoin, Path, PathEl, StrokeStyle};
    use crate::pixmap::Unsupported;
    use crate::scene::Color;
    use glam::{DAffine2, DVec2};
    use tiny_skia::{PathSegment as S, Shader};

    impl From<&tiny_skia::Path> for Path {
        /// The same segments, each f32 coordinate widened to f64 (exact).
        fn from(path: &tiny_skia::Path) -> Path {
            let p = |q: tiny_skia::Point| DVec2::new(q.x as f64, q.y as f64);
            let mut out = Path::new();
            for seg in path.segments() {
                out.push(match seg {
                    S::MoveTo(a) => PathEl::MoveTo(p(a)),
                    S::LineTo(a) => PathEl::LineTo(p(a)),
                    S::QuadTo(c, a) => PathEl::QuadTo(p(c), p(a)),
                    S::CubicTo(c1, c2, a) => PathEl::CubicTo(p(c1), p(c2), p(a)),
                    S::Close => PathEl::Close,
                });
            }
            out
        }
    }

    impl From<tiny_skia::Path> for Path {
        fn from(path: tiny_skia::Path) -> Path {
            Path::from(&path)
        }
    }

    impl From<tiny_skia::FillRule> for FillRule {
        /// `Winding` is non-zero.
        fn from(rule: tiny_skia::FillRule) -> FillRule {
            match rule {
                tiny_skia::FillRule::Winding => FillRule::NonZero,
                tiny_skia::FillRule::EvenOdd => FillRule::EvenOdd,
            }
        }
    }

    impl From<tiny_skia::LineCap> for LineCap {
        fn from(cap: tiny_skia::LineCap) -> LineCap {
            match cap {
                tiny_skia::LineCap::Butt => LineCap::Butt,
                tiny_skia::LineCap::Round => LineCap::Round,
                tiny_skia::LineCap::Square => LineCap::Square,
            }
        }
    }

    impl TryFrom<tiny_skia::LineJoin> for LineJoin {
        type Error = Unsupported;

        /// Miter, round and bevel; `MiterClip` (a miter cut at the limit rather than
        /// bevelled) has no counterpart here and is refused.
        fn try_from(join: tiny_skia::LineJoin) -> Result<LineJoin, Unsupported> {
            match join {
                tiny_skia::LineJoin::Miter => Ok(LineJoin::Miter),
                tiny_skia::LineJoin::Round => Ok(LineJoin::Round),
                tiny_skia::LineJoin::Bevel => Ok(LineJoin::Bevel),
                tiny_skia::LineJoin::MiterClip => Err(Unsupported::LineJoin),
            }
        }
    }

    impl TryFrom<&tiny_skia::Stroke> for StrokeStyle {
        type Error = Unsupported;

        /// Width, caps, joins, miter limit and dashes. A width of 0 (tiny-skia's hairline)
        /// stays 0 here: [`crate::pixmap::FillExact`] draws it 1 device pixel wide.
        fn try_from(stroke: &tiny_skia::Stroke) -> Result<StrokeStyle, Unsupported> {
            let (dashes, dash_offset) = match &stroke.dash {
                None => (Vec::new(), 0.0),
                Some(dash) => dash_pattern(dash).ok_or(Unsupported::Dash)?,
            };
            Ok(StrokeStyle {
                width: stroke.width as f64,
                cap: stroke.line_cap.into(),
                join: stroke.line_join.try_into()?,
                miter_limit: stroke.miter_limit as f64,
                dashes: dashes.into(),
                dash_offset,
            })
        }
    }

    /// The lengths and offset of a tiny-skia dash pattern. tiny-skia 0.12 keeps them private
    /// and shows them only through `Debug`, which prints every f32 so that it reads back
    /// exactly; the numbers read back are accepted only when they rebuild an equal
    /// `StrokeDash` (so a change of that format refuses the dashes, never misreads them).
    fn dash_pattern(dash: &tiny_skia::StrokeDash) -> Option<(Vec<f64>, f64)> {
        let text = format!("{dash:?}");
        let array = text.split_once("array: [")?.1.split_once(']')?.0;
        let array: Vec<f32> = array
            .split(',')
            .map(|v| v.trim().parse().ok())
            .collect::<Option<_>>()?;
        let offset = text.split_once("offset: ")?.1;
        let offset: f32 = offset.split([',', ' ', '}']).next()?.parse().ok()?;
        let same = tiny_skia::StrokeDash::new(array.clone(), offset).as_ref() == Some(dash);
        same.then(|| (array.iter().map(|&v| v as f64).collect(), offset as f64))
    }

    /// tiny-skia's `Transform` (`x' = sx·x + kx·y + tx`, `y' = ky·x + sy·y + ty`) in f64.
    pub(crate) fn affine_of(t: tiny_skia::Transform) -> DAffine2 {
        let [sx, ky, kx, sy, tx, ty] = [t.sx, t.ky, t.kx, t.sy, t.tx, t.ty].map(|v| v as f64);
        DAffine2::from_cols_array(&[sx, ky, kx, sy, tx, ty])
    }

    /// The paint's colour (straight alpha) when it is one this crate draws exactly: a
    /// solid colour, source-over, blended on the stored values (tiny-skia's default
    /// `ColorSpace::Linear`, which converts nothing).
    pub(crate) fn color_of(paint: &tiny_skia::Paint<'_>) -> Result<Color, Unsupported> {
        if paint.blend_mode != tiny_skia::BlendMode::SourceOver {
            return Err(Unsupported::BlendMode(paint.blend_mode));
        }
        if paint.colorspace != tiny_skia::ColorSpace::Linear {
            return Err(Unsupported::ColorSpace(paint.colorspace));
        }
        match &paint.shader {
            Shader::SolidColor(c) => Ok(Color {
                r: c.red(),
                g: c.green(),
                b: c.blue(),
                a: c.alpha(),
            }),
            _ => Err(Unsupported::Shader),
        }
    }
}

#[cfg(feature = "tiny-skia")]
pub(crate) use skia::{affine_of, color_of};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_every_command() {
        let mut path = Path::new();
        path.move_to(1.0, 2.0)
            .line_to(3.0, 4.0)
            .quad_to(5.0, 6.0, 7.0, 8.0)
            .cubic_to(9.0, 10.0, 11.0, 12.0, 13.0, 14.5)
            .close();
        let bez = BezPath::from(&path);
        assert_eq!(bez.elements().len(), 5);
        assert_eq!(Path::from(bez), path);
    }
}
