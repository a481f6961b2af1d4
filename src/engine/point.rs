//! The aliased baseline: one sample at each pixel centre, inside by its winding number.
//! Inside a clip path the product of its coverages is the AND of the two samples: exact.

use super::{CoverageEngine, FillRegion};
use crate::coverage::{Cell, Coverage, Span};
use crate::geometry::ActiveSegments;

/// One sample per pixel, at `(x + ½, y + ½)`.
///
/// For each row, the segments crossing the horizontal line through the pixel centres are
/// sorted by their crossing `x`; the winding number changes by ±1 at each, and pixels whose
/// centre lies where the fill rule holds get coverage 1 (as spans). Segments enter and leave
/// an active list ([`ActiveSegments`]) as the rows go down, so cost follows the segments,
/// the rows the region spans and its crossings.
#[derive(Clone, Debug, Default)]
pub struct PointEngine {
    sweep: ActiveSegments,
    crossings: Vec<(f64, i32)>,
}

impl CoverageEngine for PointEngine {
    fn name(&self) -> String {
        "point".into()
    }

    fn fork(&self) -> Box<dyn CoverageEngine> {
        Box::new(PointEngine::default())
    }

    fn fill(&mut self, region: &FillRegion<'_>, out: &mut Coverage) {
        out.clear();
        self.centre_runs(region, |y, x0, x1| match x1 - x0 {
            1 => out.cells.push(Cell {
                x: x0,
                y,
                value: 1.0,
            }),
            _ => out.spans.push(Span {
                x0,
                x1,
                y,
                value: 1.0,
            }),
        });
    }
}

impl PointEngine {
    /// Every run of pixels `x0..x1` (non-empty, maximal) of row `y` whose centres are inside
    /// `region` by its fill rule, rows in increasing order and runs left to right within a
    /// row, given to `run(y, x0, x1)`. A centre on an edge belongs to the side right of it
    /// (crossings are half-open, `[x_i, x_{i+1})`), and a vertex on a row's sample line counts
    /// once (segments are half-open in y).
    pub(crate) fn centre_runs(
        &mut self,
        region: &FillRegion<'_>,
        mut run: impl FnMut(u32, u32, u32),
    ) {
        let width = region.width as f64;
        let Some((lo, hi)) = region.y_range() else {
            return;
        };
        // Rows whose centre y + ½ lies in [lo, hi), within the requested rows.
        let first = ((lo - 0.5).ceil().max(0.0) as u32).max(region.rows.start);
        let last = ((hi - 0.5).ceil().max(0.0) as u32)
            .min(region.height)
            .min(region.rows.end);
        if first >= last {
            return;
        }
        // Only segments that span a sample line of these rows matter.
        let (top, bottom) = (first as f64 + 0.5, last as f64 - 0.5);
        self.sweep.start(
            region
                .lines()
                .iter()
                .filter(|l| l.p0.y.max(l.p1.y) > top && l.p0.y.min(l.p1.y) <= bottom)
                .map(|l| (l.p0, l.p1)),
        );
        for y in first..last {
            // Half-open in y so a vertex on the sample line counts once.
            self.sweep.crossings(y as f64 + 0.5, &mut self.crossings);
            // Parts right of the canvas were clipped away, so the winding after the last
            // crossing holds up to the canvas edge. Runs that touch (the winding stays
            // inside across a crossing) are joined.
            let mut winding = 0;
            let mut open: Option<(u32, u32)> = None;
            for i in 0..self.crossings.len() {
                winding += self.crossings[i].1;
                if !region.rule.inside(winding) {
                    continue;
                }
                let next = self.crossings.get(i + 1).map_or(f64::INFINITY, |c| c.0);
                // Pixel centres x + ½ in [x_i, x_{i+1}).
                let x0 = (self.crossings[i].0 - 0.5).ceil().clamp(0.0, width) as u32;
                let x1 = (next - 0.5).ceil().clamp(0.0, width) as u32;
                if x1 <= x0 {
                    continue;
                }
                open = match open {
                    Some((a, b)) if b == x0 => Some((a, x1)),
                    Some((a, b)) => {
                        run(y, a, b);
                        Some((x0, x1))
                    }
                    None => Some((x0, x1)),
                };
            }
            if let Some((a, b)) = open {
                run(y, a, b);
            }
        }
    }
}
