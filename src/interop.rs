//! Conversions to and from the types of the crates UI code already uses.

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
