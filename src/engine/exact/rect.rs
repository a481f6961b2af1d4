//! The exact box-filter coverage of an axis-aligned rectangle, in closed form.
//!
//! The rectangle `[x₀, x₁] × [y₀, y₁]` (clipped to the canvas) meets the pixel
//! `[i, i+1] × [j, j+1]` in a rectangle, so the pixel's coverage is the product of the two
//! overlaps, `hx(i)·hy(j)` with `hx(i) = min(x₁, i+1) − max(x₀, i)` (and likewise `hy`).
//! Each factor is one subtraction of f64 coordinates, so the value is exact to a few ulps —
//! the same area the general route (walk and accumulation) finds, without its walk.

use super::super::PrimitiveRegion;
use crate::coverage::{Cell, Coverage, Span};
use glam::DVec2;

/// Append the coverage of the rectangle `min..max` in the region's rows to `out`.
pub(super) fn coverage(min: DVec2, max: DVec2, region: &PrimitiveRegion, out: &mut Coverage) {
    let (w, h) = (region.width as f64, region.height as f64);
    let (x0, x1) = (min.x.max(0.0), max.x.min(w));
    let (y0, y1) = (min.y.max(0.0), max.y.min(h));
    if !(x0 < x1 && y0 < y1) {
        return;
    }
    // Columns `c0..c1` and rows `r0..r1` the rectangle meets.
    let (c0, c1) = (x0.floor() as u32, (x1.ceil() as u32).min(region.width));
    let r0 = (y0.floor() as u32).max(region.rows.start);
    let r1 = (y1.ceil() as u32).min(region.height).min(region.rows.end);
    let overlap = |lo: f64, hi: f64, i: u32| hi.min(i as f64 + 1.0) - lo.max(i as f64);
    for y in r0..r1 {
        let hy = overlap(y0, y1, y);
        if c1 == c0 + 1 {
            push_cell(out, c0, y, overlap(x0, x1, c0) * hy);
            continue;
        }
        push_cell(out, c0, y, overlap(x0, x1, c0) * hy);
        if c1 > c0 + 2 {
            out.spans.push(Span {
                x0: c0 + 1,
                x1: c1 - 1,
                y,
                value: hy as f32,
            });
        }
        push_cell(out, c1 - 1, y, overlap(x0, x1, c1 - 1) * hy);
    }
}

fn push_cell(out: &mut Coverage, x: u32, y: u32, value: f64) {
    if value > 0.0 {
        out.cells.push(Cell {
            x,
            y,
            value: value as f32,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Primitive;

    fn dense(min: DVec2, max: DVec2, w: u32, h: u32) -> Vec<f64> {
        let region = PrimitiveRegion {
            primitive: Primitive::Rect { min, max },
            width: w,
            height: h,
            rows: 0..h,
        };
        let mut out = Coverage::default();
        coverage(min, max, &region, &mut out);
        out.to_dense(w, h)
    }

    #[test]
    fn total_is_the_clipped_area() {
        let cases = [
            (DVec2::new(0.25, 0.5), DVec2::new(3.75, 2.0)),
            (DVec2::new(1.1, 1.2), DVec2::new(1.3, 1.9)),
            (DVec2::new(-5.0, -5.0), DVec2::new(2.5, 100.0)),
            (DVec2::new(2.0, 1.0), DVec2::new(4.0, 3.0)),
        ];
        for (min, max) in cases {
            let total: f64 = dense(min, max, 4, 4).iter().sum();
            let clip = (max.min(DVec2::splat(4.0)) - min.max(DVec2::ZERO)).max(DVec2::ZERO);
            assert!(
                (total - clip.x * clip.y).abs() < 1e-6,
                "{min} {max}: {total}"
            );
        }
    }

    #[test]
    fn a_sub_pixel_rect_is_one_cell() {
        let v = dense(DVec2::new(1.25, 2.5), DVec2::new(1.75, 2.75), 3, 3);
        assert_eq!(v[2 * 3 + 1], 0.125);
        assert_eq!(v.iter().filter(|&&x| x != 0.0).count(), 1);
    }
}
