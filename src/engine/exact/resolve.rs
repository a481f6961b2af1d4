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

/// Scratch buffers for [`Resolver::coverage`].
#[derive(Debug, Default)]
pub(super) struct Resolver {
    pieces: Vec<[f64; 4]>,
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
        self.pieces.clear();
        self.jumps.clear();
        self.ys.clear();
        // Horizontal pieces change no winding.
        self.pieces.extend(here.filter(|p| p[1] != p[3]).copied());
        // Every piece of the left neighbour that reaches the shared side crosses the line
        // just left of this pixel, horizontal ones included.
        for p in left {
            if p[0] == 1.0 {
                self.jumps.push((p[1], 1));
            }
            if p[2] == 1.0 {
                self.jumps.push((p[3], -1));
            }
        }
        let k = (carry
            - self
                .jumps
                .iter()
                .map(|&(t, j)| j as f64 * (1.0 - t))
                .sum::<f64>())
        .round() as i32;

        // Slab boundaries: pixel sides, end points, jumps, crossings.
        self.ys.extend([0.0, 1.0]);
        self.ys.extend(self.jumps.iter().map(|j| j.0));
        for (i, a) in self.pieces.iter().enumerate() {
            self.ys.extend([a[1], a[3]]);
            for b in &self.pieces[i + 1..] {
                if let Some(y) = crossing_y(a, b) {
                    self.ys.push(y);
                }
            }
        }
        self.ys.sort_unstable_by(f64::total_cmp);
        self.ys.dedup();

        // Sweep the slabs top to bottom, pieces sorted by their top, jumps by height.
        self.pieces
            .sort_unstable_by(|a, b| a[1].min(a[3]).total_cmp(&b[1].min(b[3])));
        self.jumps.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let (mut next_piece, mut next_jump) = (0, 0);
        let mut winding_left = k;
        let mut live: Vec<usize> = std::mem::take(&mut self.live);
        live.clear();
        let mut area = 0.0;
        for slab in self.ys.windows(2) {
            let (ya, yb) = (slab[0].max(0.0), slab[1].min(1.0));
            let h = yb - ya;
            if h <= 0.0 {
                continue;
            }
            let mid = 0.5 * (ya + yb);
            while next_jump < self.jumps.len() && self.jumps[next_jump].0 < mid {
                winding_left += self.jumps[next_jump].1;
                next_jump += 1;
            }
            while next_piece < self.pieces.len() && {
                let p = &self.pieces[next_piece];
                p[1].min(p[3]) < mid
            } {
                live.push(next_piece);
                next_piece += 1;
            }
            let pieces = &self.pieces;
            live.retain(|&i| pieces[i][1].max(pieces[i][3]) > mid);
            self.active.clear();
            self.active.extend(live.iter().map(|&i| {
                let p = &pieces[i];
                (x_at(p, mid), if p[3] > p[1] { 1 } else { -1 })
            }));
            self.active.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            // Walk the gaps left to right; the winding steps by each piece's direction.
            let mut winding = winding_left;
            let mut x_prev = 0.0;
            for &(x, dir) in &self.active {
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
        self.live = live;
        area.clamp(0.0, 1.0)
    }
}

/// `x` of piece `p` at height `y` (within its y range; `p` not horizontal).
#[inline]
fn x_at(p: &[f64; 4], y: f64) -> f64 {
    let t = (y - p[1]) / (p[3] - p[1]);
    p[0] + t * (p[2] - p[0])
}

/// The height where pieces `a` and `b` cross strictly inside their common y range.
fn crossing_y(a: &[f64; 4], b: &[f64; 4]) -> Option<f64> {
    let lo = a[1].min(a[3]).max(b[1].min(b[3]));
    let hi = a[1].max(a[3]).min(b[1].max(b[3]));
    if hi <= lo {
        return None;
    }
    let f_lo = x_at(a, lo) - x_at(b, lo);
    let f_hi = x_at(a, hi) - x_at(b, hi);
    if f_lo * f_hi >= 0.0 {
        return None;
    }
    // The gap in x is linear in y: its zero.
    Some(lo + (hi - lo) * f_lo / (f_lo - f_hi))
}
