//! The exact resolve of one pixel where the winding takes more than two values.
//!
//! Catmull's remedy (1978): clip everything to the pixel and measure the area the fill rule
//! keeps. The pieces are already clipped. Cut the pixel into horizontal slabs at every end
//! point and at every crossing of two pieces; inside a slab no two pieces cross, so each
//! spans it as a straight line and their left-to-right order is fixed. Walking that order
//! with the winding carried in from the left, the region between neighbours `i` and `i+1`
//! is a trapezoid of area `h · (x_{i+1}(y_mid) − x_i(y_mid))`; the slab contributes the sum
//! over the gaps where the fill rule holds. The result is the exact area up to f64 rounding.
//!
//! The winding just left of the pixel, `w_left(y)`, is not constant along its side when edges
//! cross that side. Walking down a vertical line, the winding steps by −1 where the path
//! crosses it going right and by +1 where it crosses going left (horizontal edges too: a
//! horizontal edge carries the step of an edge that ended far to the left). So `w_left`
//! changes exactly where a piece of the left neighbour touches the shared side at height
//! `t`: +1 for `y > t` where such a piece starts there, −1 where one ends there. The constant `K = w_left(0⁺)` follows from the mean `c` of
//! `w_left` over the side (the prefix sum of `cover`): `c = K + Σ J_i (1 − t_i)`.
//!
//! Cost is O(n²) for the crossings and O(s · n log n) for the slabs of a pixel with n pieces;
//! only pixels that need it get here.

use crate::scene::FillRule;

/// A piece oriented top to bottom: `x` at its top `y0` and bottom `y1` (`y0 < y1`), and the
/// winding step `dir` (+1 for a piece going down) of crossing it left to right.
#[derive(Clone, Copy, Debug)]
struct Segment {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    dir: i32,
}

impl Segment {
    /// `x` at height `y` (within `y0..=y1`).
    #[inline]
    fn x_at(&self, y: f64) -> f64 {
        self.x0 + (y - self.y0) / (self.y1 - self.y0) * (self.x1 - self.x0)
    }
}

/// Scratch buffers for [`Resolver::coverage`].
#[derive(Debug, Default)]
pub(super) struct Resolver {
    pieces: Vec<Segment>,
    jumps: Vec<(f64, i32)>,
    ys: Vec<f64>,
    active: Vec<(f64, i32)>,
    live: Vec<usize>,
}

impl Resolver {
    /// Exact coverage of a pixel with pieces `here` (local coordinates), given the pieces of
    /// its left neighbour `left` (empty when that pixel has none) and the mean winding
    /// `carry` along its left side.
    pub(super) fn coverage<'a>(
        &mut self,
        here: impl Iterator<Item = &'a [f64; 4]>,
        left: impl Iterator<Item = &'a [f64; 4]>,
        carry: f64,
        rule: FillRule,
    ) -> f64 {
        let Resolver {
            pieces,
            jumps,
            ys,
            active,
            live,
        } = self;
        pieces.clear();
        jumps.clear();
        ys.clear();
        // Horizontal pieces change no winding.
        pieces.extend(here.filter(|p| p[1] != p[3]).map(|p| {
            if p[1] < p[3] {
                Segment {
                    x0: p[0],
                    y0: p[1],
                    x1: p[2],
                    y1: p[3],
                    dir: 1,
                }
            } else {
                Segment {
                    x0: p[2],
                    y0: p[3],
                    x1: p[0],
                    y1: p[1],
                    dir: -1,
                }
            }
        }));
        // Every piece of the left neighbour that reaches the shared side crosses the line
        // just left of this pixel, horizontal ones included.
        for p in left {
            if p[0] == 1.0 {
                jumps.push((p[1], 1));
            }
            if p[2] == 1.0 {
                jumps.push((p[3], -1));
            }
        }
        let k = (carry
            - jumps
                .iter()
                .map(|&(t, j)| j as f64 * (1.0 - t))
                .sum::<f64>())
        .round() as i32;

        // Slab boundaries: pixel sides, end points, jumps, crossings.
        ys.extend([0.0, 1.0]);
        ys.extend(jumps.iter().map(|j| j.0));
        for (i, a) in pieces.iter().enumerate() {
            ys.extend([a.y0, a.y1]);
            for b in &pieces[i + 1..] {
                if let Some(y) = crossing_y(a, b) {
                    ys.push(y);
                }
            }
        }
        ys.sort_unstable_by(f64::total_cmp);
        ys.dedup();

        // Sweep the slabs top to bottom, pieces sorted by their top, jumps by height.
        pieces.sort_unstable_by(|a, b| a.y0.total_cmp(&b.y0));
        jumps.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let (mut next_piece, mut next_jump) = (0, 0);
        let mut winding_left = k;
        live.clear();
        let mut area = 0.0;
        for slab in ys.windows(2) {
            let (ya, yb) = (slab[0], slab[1]);
            let h = yb - ya;
            if h <= 0.0 {
                continue;
            }
            let mid = 0.5 * (ya + yb);
            while next_jump < jumps.len() && jumps[next_jump].0 < mid {
                winding_left += jumps[next_jump].1;
                next_jump += 1;
            }
            while next_piece < pieces.len() && pieces[next_piece].y0 < mid {
                live.push(next_piece);
                next_piece += 1;
            }
            live.retain(|&i| pieces[i].y1 > mid);
            active.clear();
            active.extend(live.iter().map(|&i| (pieces[i].x_at(mid), pieces[i].dir)));
            active.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            // Walk the gaps left to right; the winding steps by each piece's direction.
            let mut winding = winding_left;
            let mut x_prev = 0.0;
            for &(x, dir) in active.iter() {
                if rule.inside(winding) {
                    area += h * (x - x_prev);
                }
                winding += dir;
                x_prev = x;
            }
            if rule.inside(winding) {
                area += h * (1.0 - x_prev);
            }
        }
        area.clamp(0.0, 1.0)
    }
}

/// The height where pieces `a` and `b` cross strictly inside their common y range.
fn crossing_y(a: &Segment, b: &Segment) -> Option<f64> {
    let lo = a.y0.max(b.y0);
    let hi = a.y1.min(b.y1);
    if hi <= lo {
        return None;
    }
    let f_lo = a.x_at(lo) - b.x_at(lo);
    let f_hi = a.x_at(hi) - b.x_at(hi);
    if f_lo * f_hi >= 0.0 {
        return None;
    }
    // The gap in x is linear in y: its zero.
    Some(lo + (hi - lo) * f_lo / (f_lo - f_hi))
}
