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
}
