//! Which cells of a pattern's lattice lie wholly inside the region it paints, so that their
//! copies can be drawn without the clip to it.
//!
//! In cell coordinates (cell (i, j) is `[i, i+1] × [j, j+1]`) the region's outline (the
//! fill, or the stroke's outline) is flattened to [`TOLERANCE`] cells. A cell is on the
//! boundary when a flattened segment, grown by the tolerance, meets it (each segment is cut
//! into pieces of at most half a cell and the cells under each piece's grown box are
//! marked: a superset of the cells the true outline meets). Every other cell is wholly
//! inside or wholly outside, which the winding number at its centre tells (one sweep over
//! the rows, [`ActiveSegments`]). Past [`MAX_LINES`] segments or [`MAX_WORK`] pieces the
//! classification gives up and every copy is clipped (the same picture, only with the
//! conflation the clip brings in `exact-scene`).

use super::Region;
use crate::budget::{bytes_of, Budget};
use crate::geometry::{
    clip_line, flatten, stroke_outline, ActiveSegments, FillRule, Line, LineSink, PathEl,
};
use glam::{DAffine2, DVec2};

/// Flattening tolerance, and the margin cells are marked with, in cells.
const TOLERANCE: f64 = 0.05;
/// Segments of the flattened outline kept at most.
const MAX_LINES: usize = 1 << 18;
/// Pieces of segments marked at most.
const MAX_WORK: u64 = 1 << 22;

/// A line sink that keeps at most [`MAX_LINES`] lines and notes when it had to drop some.
#[derive(Default)]
struct Capped {
    lines: Vec<Line>,
    full: bool,
}

impl LineSink for Capped {
    fn push_line(&mut self, line: Line) {
        if self.lines.len() < MAX_LINES {
            self.lines.push(line);
        } else {
            self.full = true;
        }
    }
}

/// The part of the segment `a → b` inside the box `lo..hi`, if any.
fn clipped(a: DVec2, b: DVec2, lo: DVec2, hi: DVec2) -> Option<(DVec2, DVec2)> {
    let k = |p: DVec2| kurbo::Point::new(p.x, p.y);
    let rect = kurbo::Rect::new(lo.x, lo.y, hi.x, hi.y);
    let (t0, t1) = clip_line(kurbo::Line::new(k(a), k(b)), rect)?;
    Some((a.lerp(b, t0), a.lerp(b, t1)))
}

/// For each of the `n.0 × n.1` cells (row-major), whether it lies wholly inside `region`,
/// whose user space `to_cells` maps to cell coordinates; `None` when the classification
/// gives up (see the module docs) or the budget cannot hold its scratch. `visible` bounds,
/// in user space, what of a dashed stroke can matter.
pub(super) fn interior(
    region: &Region,
    to_cells: DAffine2,
    n: (u64, u64),
    visible: (DVec2, DVec2),
    budget: &Budget,
) -> Option<Vec<bool>> {
    let (ni, nj) = (n.0 as usize, n.1 as usize);
    let scratch = bytes_of::<Line>(MAX_LINES) + 2 * (ni * nj) as u64;
    let _held = budget.hold("pattern cells", scratch).ok()?;
    let scale = super::super::dashes::largest_scale(to_cells);
    let (outline, rule) = match &region.pen {
        None => (region.path.clone(), region.rule),
        Some(pen) => {
            let outline = stroke_outline(region.path, pen, 0.25 * TOLERANCE / scale, Some(visible));
            (outline, FillRule::NonZero)
        }
    };
    let _copy = budget
        .hold(
            "pattern cells",
            bytes_of::<PathEl>(outline.elements().len()),
        )
        .ok()?;
    let mut sink = Capped::default();
    flatten(&outline.transformed(&to_cells), 0.5 * TOLERANCE, &mut sink);
    if sink.full || !to_cells.is_finite() {
        return None;
    }
    // Cells the outline may meet.
    let mut boundary = vec![false; ni * nj];
    let (lo, hi) = (
        DVec2::splat(-1.0),
        DVec2::new(ni as f64 + 1.0, nj as f64 + 1.0),
    );
    let mut work = 0u64;
    for l in &sink.lines {
        let Some((a, b)) = clipped(l.p0, l.p1, lo, hi) else {
            continue;
        };
        let pieces = ((b - a).length() / 0.5).ceil().max(1.0);
        work += pieces as u64;
        if work > MAX_WORK {
            return None;
        }
        for k in 0..pieces as u64 {
            let p = a.lerp(b, k as f64 / pieces);
            let q = a.lerp(b, (k + 1) as f64 / pieces);
            let (s, e) = (p.min(q) - TOLERANCE, p.max(q) + TOLERANCE);
            let i0 = s.x.floor().max(0.0) as usize;
            let j0 = s.y.floor().max(0.0) as usize;
            let i1 = (e.x.floor().max(-1.0) as i64).min(ni as i64 - 1);
            let j1 = (e.y.floor().max(-1.0) as i64).min(nj as i64 - 1);
            for j in j0 as i64..=j1 {
                for i in i0 as i64..=i1 {
                    boundary[j as usize * ni + i as usize] = true;
                }
            }
        }
    }
    // The others, by the winding at their centres: row by row, x increasing.
    let mut sweep = ActiveSegments::default();
    sweep.start(sink.lines.iter().map(|l| (l.p0, l.p1)));
    let mut crossings = Vec::new();
    let mut inside = vec![false; ni * nj];
    for j in 0..nj {
        sweep.crossings(j as f64 + 0.5, &mut crossings);
        let (mut next, mut winding) = (0, 0);
        for i in 0..ni {
            let x = i as f64 + 0.5;
            while next < crossings.len() && crossings[next].0 < x {
                winding += crossings[next].1;
                next += 1;
            }
            inside[j * ni + i] = !boundary[j * ni + i] && rule.inside(winding);
        }
    }
    Some(inside)
}
