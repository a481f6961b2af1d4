//! Aliased items (SVG `shape-rendering="crispEdges"`, [`crate::scene::Shape::antialias`]
//! `false`): the device outline replaced by its pixel-centre staircase.
//!
//! The staircase of a region is the union of the pixel squares `[x, x + 1) × [y, y + 1)`
//! whose centre `(x + ½, y + ½)` is inside it by its fill rule (with the point engine's tie
//! rule: [`PointEngine::centre_runs`]). Its edges lie on pixel boundaries, so the exact area
//! of it in a pixel square is 0 or 1, and so is every sample mask and sample count taken
//! inside the square: the box-filter engines and scene methods draw it as 0/1 coverage with
//! no case of their own, and clip paths and masks still cut it. A filter reaching past the
//! pixel (the cone, a tent or Gaussian) would blur the staircase's edges again, which is why
//! the coverage engines cover aliased items with the point engine (see
//! [`super::item::Prepared::prepare`]); on the staircase it gives the same 0/1 values as the
//! exact engine.

use crate::budget::{bytes_of, Budget};
use crate::edges::Edges;
use crate::engine::{FillRegion, PointEngine};
use crate::geometry::{FillRule, Line};
use crate::Result;
use glam::DVec2;

/// The most runs `lines` can have on a `height`-row canvas: each run starts just right of a
/// crossing of a segment with a row's sample line `y + ½` (the winding is 0 left of the
/// first), so the runs are at most the crossings, `Σ` over segments of the sample lines in
/// `[min y, max y)`. Exact for every segment, and at most segments × rows.
fn most_runs(lines: &[Line], height: u32) -> u64 {
    let row = |y: f64| (y - 0.5).ceil().clamp(0.0, height as f64) as u64;
    lines
        .iter()
        .map(|l| row(l.p0.y.max(l.p1.y)) - row(l.p0.y.min(l.p1.y)))
        .sum()
}

/// Replace the segments in `edges` (one region filled by `rule`, clipped to the canvas) by
/// those of its pixel-centre staircase: axis-aligned rectangles on pixel boundaries, one
/// per run of inside pixels in a row, with runs of equal ends in consecutive rows merged
/// into one. The rectangles are disjoint and wound alike, so either fill rule fills them.
///
/// The runs are held while the rectangles are made: [`most_runs`] of them are charged to
/// `budget` before anything is allocated; the rectangles' segments are charged by `edges`
/// as it grows (its refusal is the error).
pub(crate) fn staircase(edges: &mut Edges, rule: FillRule, budget: &Budget) -> Result<()> {
    let (width, height) = (edges.width(), edges.height());
    let most = most_runs(edges.lines(), height);
    let _held = budget.hold(
        "the pixel runs of an aliased item",
        bytes_of::<[u32; 3]>(most as usize),
    )?;
    let mut runs: Vec<[u32; 3]> = Vec::new();
    let region = FillRegion::whole(edges, rule);
    PointEngine::default().centre_runs(&region, |y, x0, x1| runs.push([y, x0, x1]));
    edges.reset(width, height);
    // Runs of the row above still open, as [x0, x1, first row], left to right; each row's
    // runs are matched to them by a merge of the two sorted lists.
    let mut open: Vec<[u32; 3]> = Vec::new();
    let mut next: Vec<[u32; 3]> = Vec::new();
    let mut rows = runs.chunk_by(|a, b| a[0] == b[0]).peekable();
    while let Some(row) = rows.next() {
        let y = row[0][0];
        let mut above = open.iter().peekable();
        for &[_, x0, x1] in row {
            // Close the open runs left of this one, or not meeting it exactly.
            while let Some(&&[a, b, top]) = above.peek() {
                if (a, b) >= (x0, x1) {
                    break;
                }
                rectangle(edges, a, b, top, y);
                above.next();
            }
            let top = match above.peek() {
                Some(&&[a, b, top]) if (a, b) == (x0, x1) => {
                    above.next();
                    top
                }
                _ => y,
            };
            next.push([x0, x1, top]);
        }
        for &[a, b, top] in above {
            rectangle(edges, a, b, top, y);
        }
        std::mem::swap(&mut open, &mut next);
        next.clear();
        // A gap of rows closes everything still open.
        let bottom = y + 1;
        if rows.peek().is_none_or(|r| r[0][0] != bottom) {
            for &[a, b, top] in &open {
                rectangle(edges, a, b, top, bottom);
            }
            open.clear();
        }
    }
    edges.take_refusal().map_or(Ok(()), Err)
}

/// The rectangle `[x0, x1) × [top, bottom)`, as a closed contour clockwise on screen.
fn rectangle(edges: &mut Edges, x0: u32, x1: u32, top: u32, bottom: u32) {
    let (x0, x1, top, bottom) = (x0 as f64, x1 as f64, top as f64, bottom as f64);
    let corners = [
        DVec2::new(x0, top),
        DVec2::new(x1, top),
        DVec2::new(x1, bottom),
        DVec2::new(x0, bottom),
    ];
    for i in 0..4 {
        edges.push(Line::new(corners[i], corners[(i + 1) % 4]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coverage::Coverage;
    use crate::engine::{CoverageEngine, ExactEngine};
    use crate::geometry::{flatten, Path};

    /// The staircase of `path` and the point engine's coverage of `path` itself.
    fn both(path: &Path, rule: FillRule, (w, h): (u32, u32)) -> (Edges, Vec<f64>) {
        let mut edges = Edges::new(w, h);
        flatten(path, 0.05, &mut edges);
        let mut point = Coverage::default();
        PointEngine::default().fill(&FillRegion::whole(&edges, rule), &mut point);
        staircase(&mut edges, rule, &Budget::unlimited()).unwrap();
        (edges, point.to_dense(w, h))
    }

    /// The exact area of the staircase in each pixel is the point sample of the original:
    /// 0 or 1, under both rules, for a self-overlapping star reaching past the canvas.
    #[test]
    fn exact_area_of_the_staircase_is_the_centre_sample() {
        let mut star = Path::new();
        for k in 0..5 {
            let a = k as f64 * 4.0 * std::f64::consts::PI / 5.0;
            let p = DVec2::new(18.0, 15.0) + 17.3 * DVec2::new(a.sin(), -a.cos());
            match k {
                0 => star.move_to(p.x, p.y),
                _ => star.line_to(p.x, p.y),
            };
        }
        star.close();
        let circle = Path::circle(-3.2, 20.0, 11.7);
        for path in [&star, &circle] {
            for rule in [FillRule::NonZero, FillRule::EvenOdd] {
                let (edges, point) = both(path, rule, (32, 30));
                let mut cov = Coverage::default();
                let region = FillRegion::whole(&edges, rule);
                ExactEngine::new().fill(&region, &mut cov);
                let exact = cov.to_dense(32, 30);
                assert!(point.contains(&1.0));
                assert_eq!(exact, point, "{rule:?}");
            }
        }
    }

    /// Runs of equal ends in consecutive rows are one rectangle: an axis-aligned rectangle
    /// is four segments, and the bound on runs holds.
    #[test]
    fn equal_runs_merge() {
        let (edges, point) = both(
            &Path::rect(2.3, 1.6, 10.0, 7.0),
            FillRule::NonZero,
            (16, 12),
        );
        assert_eq!(edges.lines().len(), 4);
        assert_eq!(point.iter().filter(|&&v| v == 1.0).count(), 10 * 7);
        let mut e = Edges::new(16, 12);
        flatten(&Path::rect(2.3, 1.6, 10.0, 7.0), 0.05, &mut e);
        assert_eq!(most_runs(e.lines(), 12), 14);
    }

    /// The runs are charged before they are made: a budget too small refuses.
    #[test]
    fn runs_are_charged_first() {
        let mut edges = Edges::new(64, 64);
        flatten(&Path::circle(32.0, 32.0, 30.0), 0.05, &mut edges);
        let budget = Budget::new(64);
        assert!(staircase(&mut edges, FillRule::NonZero, &budget).is_err());
        assert_eq!(budget.used(), 0);
    }
}
