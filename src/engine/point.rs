//! The aliased baseline: one sample at each pixel centre, inside by its winding number.

use super::{Cell, Coverage, CoverageEngine, FillRegion, Span};

/// One sample per pixel, at `(x + ½, y + ½)`.
///
/// For each row, the segments crossing the horizontal line through the pixel centres are
/// sorted by their crossing `x`; the winding number changes by ±1 at each, and pixels whose
/// centre lies where the fill rule holds get coverage 1 (as spans). Segments enter and leave
/// an active list as the rows go down, so cost follows the segments, the rows the region
/// spans and its crossings.
#[derive(Debug, Default)]
pub struct PointEngine {
    crossings: Vec<(f64, i32)>,
    /// Non-horizontal segments oriented downwards, `(top, bottom, dir)`, sorted by top.
    segments: Vec<(glam::DVec2, glam::DVec2, i32)>,
    active: Vec<usize>,
}

impl CoverageEngine for PointEngine {
    fn name(&self) -> String {
        "point".into()
    }

    fn rows_independent(&self) -> bool {
        true
    }

    fn fill(&mut self, region: &FillRegion<'_>, out: &mut Coverage) {
        out.clear();
        let edges = region.edges;
        let width = edges.width() as f64;
        let Some((lo, hi)) = edges.y_range() else {
            return;
        };
        // Rows whose centre y + ½ lies in [lo, hi).
        let first = (lo - 0.5).ceil().max(0.0) as u32;
        let last = ((hi - 0.5).ceil().max(0.0) as u32).min(edges.height());
        self.segments.clear();
        self.segments
            .extend(edges.lines().iter().filter(|l| l.p0.y != l.p1.y).map(|l| {
                if l.p0.y < l.p1.y {
                    (l.p0, l.p1, 1)
                } else {
                    (l.p1, l.p0, -1)
                }
            }));
        self.segments
            .sort_unstable_by(|a, b| a.0.y.total_cmp(&b.0.y));
        self.active.clear();
        let mut next = 0;
        for y in first..last {
            let yc = y as f64 + 0.5;
            while next < self.segments.len() && self.segments[next].0.y <= yc {
                self.active.push(next);
                next += 1;
            }
            let segments = &self.segments;
            // Half-open in y so a vertex on the sample line counts once.
            self.active.retain(|&i| yc < segments[i].1.y);
            self.crossings.clear();
            self.crossings.extend(self.active.iter().map(|&i| {
                let (a, b, dir) = segments[i];
                (a.x + (yc - a.y) / (b.y - a.y) * (b.x - a.x), dir)
            }));
            self.crossings.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
            // Parts right of the canvas were clipped away, so the winding after the last
            // crossing holds up to the canvas edge.
            let mut winding = 0;
            for i in 0..self.crossings.len() {
                winding += self.crossings[i].1;
                if !region.rule.inside(winding) {
                    continue;
                }
                let next = self.crossings.get(i + 1).map_or(f64::INFINITY, |c| c.0);
                // Pixel centres x + ½ in [x_i, x_{i+1}).
                let x0 = (self.crossings[i].0 - 0.5).ceil().clamp(0.0, width) as u32;
                let x1 = (next - 0.5).ceil().clamp(0.0, width) as u32;
                match x1.saturating_sub(x0) {
                    0 => {}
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
                }
            }
        }
    }
}
