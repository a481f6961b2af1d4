//! Sparse coverage: what an engine produces for one draw item and the compositor consumes.
//!
//! Partial pixels are cells; runs of pixels with one value are spans. A pixel appears at
//! most once; pixels in neither have coverage 0. Work downstream is proportional to cells
//! and spans, never to the canvas.

/// A pixel with partial coverage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
    /// Filtered coverage in [0, 1].
    pub value: f32,
}

/// A run of pixels `x0..x1` in row `y` with one coverage value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// First column.
    pub x0: u32,
    /// One past the last column.
    pub x1: u32,
    /// Row.
    pub y: u32,
    /// Filtered coverage in [0, 1] of every pixel of the run.
    pub value: f32,
}

/// Sparse coverage of one region. A pixel appears at most once, in a cell or in a span;
/// pixels in neither have coverage 0.
#[derive(Clone, Debug, Default)]
pub struct Coverage {
    /// Partial pixels.
    pub cells: Vec<Cell>,
    /// Runs of one value.
    pub spans: Vec<Span>,
}

impl Coverage {
    /// Forget all cells and spans, keeping the allocations.
    pub fn clear(&mut self) {
        self.cells.clear();
        self.spans.clear();
    }

    /// Put cells and spans in row order (a pixel appears once, so the order within a row
    /// changes nothing). Engines mostly emit rows in order already: then this only checks.
    pub fn sort_by_row(&mut self) {
        if !self.cells.is_sorted_by_key(|c| c.y) {
            self.cells.sort_unstable_by_key(|c| c.y);
        }
        if !self.spans.is_sorted_by_key(|s| s.y) {
            self.spans.sort_unstable_by_key(|s| s.y);
        }
    }

    /// The cells and spans of the rows `rows`, by binary search: the coverage must be in row
    /// order ([`Coverage::sort_by_row`]).
    pub fn in_rows(&self, rows: std::ops::Range<u32>) -> (&[Cell], &[Span]) {
        debug_assert!(self.cells.is_sorted_by_key(|c| c.y), "cells in row order");
        debug_assert!(self.spans.is_sorted_by_key(|s| s.y), "spans in row order");
        let cells = &self.cells[self.cells.partition_point(|c| c.y < rows.start)..];
        let cells = &cells[..cells.partition_point(|c| c.y < rows.end)];
        let spans = &self.spans[self.spans.partition_point(|s| s.y < rows.start)..];
        let spans = &spans[..spans.partition_point(|s| s.y < rows.end)];
        (cells, spans)
    }

    /// The coverage as a dense row-major `width × height` array (for tests and metrics).
    pub fn to_dense(&self, width: u32, height: u32) -> Vec<f64> {
        let mut out = vec![0.0; width as usize * height as usize];
        let at = |x: u32, y: u32| y as usize * width as usize + x as usize;
        for c in &self.cells {
            out[at(c.x, c.y)] = c.value as f64;
        }
        for s in &self.spans {
            for x in s.x0..s.x1 {
                out[at(x, s.y)] = s.value as f64;
            }
        }
        out
    }

    /// The sum of coverage over all pixels: the filtered area in px².
    pub fn total(&self) -> f64 {
        let cells: f64 = self.cells.iter().map(|c| c.value as f64).sum();
        let spans: f64 = self
            .spans
            .iter()
            .map(|s| s.value as f64 * (s.x1 - s.x0) as f64)
            .sum();
        cells + spans
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_and_total_agree() {
        let c = Coverage {
            cells: vec![Cell {
                x: 0,
                y: 1,
                value: 0.25,
            }],
            spans: vec![Span {
                x0: 1,
                x1: 3,
                y: 1,
                value: 1.0,
            }],
        };
        assert_eq!(c.to_dense(3, 2), vec![0.0, 0.0, 0.0, 0.25, 1.0, 1.0]);
        assert_eq!(c.total(), 2.25);
    }

    #[test]
    fn rows_found_by_search_are_the_rows_filtered() {
        // Rows scrambled by a multiplicative step (37 is prime to 101).
        let ys: Vec<u32> = (0..101).map(|i| (i * 37) % 101).collect();
        let mut c = Coverage {
            cells: ys
                .iter()
                .map(|&y| Cell {
                    x: y % 7,
                    y,
                    value: 0.5,
                })
                .collect(),
            spans: ys
                .iter()
                .map(|&y| Span {
                    x0: 8,
                    x1: 9 + y % 3,
                    y,
                    value: 1.0,
                })
                .collect(),
        };
        let (total, dense) = (c.total(), c.to_dense(16, 101));
        c.sort_by_row();
        assert_eq!(
            (c.total(), c.to_dense(16, 101)),
            (total, dense),
            "same pixels"
        );
        for rows in [0..0, 0..101, 5..6, 17..64, 100..200] {
            let (cells, spans) = c.in_rows(rows.clone());
            let want_cells: Vec<Cell> = c
                .cells
                .iter()
                .filter(|v| rows.contains(&v.y))
                .copied()
                .collect();
            let want_spans: Vec<Span> = c
                .spans
                .iter()
                .filter(|v| rows.contains(&v.y))
                .copied()
                .collect();
            assert_eq!(
                (cells, spans),
                (&want_cells[..], &want_spans[..]),
                "rows {rows:?}"
            );
        }
    }
}
