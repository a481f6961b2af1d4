//! The exact resolve of one pixel where the winding takes more than two values.
//!
//! Catmull's remedy (1978): clip everything to the pixel and measure the area the fill rule
//! keeps. The pieces are already clipped. Cut the pixel into horizontal slabs at every end
//! point and at every crossing of two pieces; inside a slab no two pieces cross, so each
//! spans it as a straight line and their left-to-right order is fixed. Walking that order
//! with the winding carried in from the left, the region between neighbours `i` and `i+1`
//! is a trapezoid of area `h · (x_{i+1}(y_mid) − x_i(y_mid))`; the pixel's coverage is the
//! sum over the trapezoids where the fill rule holds. [`super::sweep`] computes that sum in
//! one pass down the pixel, regrouped by piece (each side of a trapezoid belongs to a piece)
//! and merged over the slabs where a piece's neighbourhood does not change, so it never
//! walks the slabs one by one.
//!
//! The winding just left of the pixel, `w_left(y)`, is not constant along its side when edges
//! cross that side. Walking down a vertical line, the winding steps by −1 where the path
//! crosses it going right and by +1 where it crosses going left (horizontal edges too: a
//! horizontal edge carries the step of an edge that ended far to the left). So `w_left`
//! changes exactly where a piece of the left neighbour touches the shared side at height
//! `t`: +1 for `y > t` where such a piece starts there, −1 where one ends there. The
//! constant `K = w_left(0⁺)` follows from the mean `c` of `w_left` over the side (the prefix sum of `cover`): `c = K + Σ J_i (1 − t_i)`.
//!
//! The area itself comes from one sweep down the pixel ([`super::sweep`]): O((n + k) log n)
//! for n pieces and k crossings between them, exact up to f64 rounding; only pixels that need
//! it get here.

use super::sweep::{Sweep, RESOLVE};
use crate::budget::Budget;
use crate::scene::FillRule;
use crate::Error;
use std::ops::Range;
use std::sync::Arc;

/// Scratch buffers for [`Resolver::coverage`].
#[derive(Debug, Default)]
pub(super) struct Resolver {
    jumps: Vec<(f64, i32)>,
    sweep: Sweep,
}

impl Resolver {
    /// Charge the buffers to `budget` (see [`super::charges`]).
    pub(super) fn set_budget(&mut self, budget: Arc<Budget>) {
        self.sweep.charges.set_budget(budget);
    }

    /// The bytes the buffers hold (what their growth was charged).
    pub(super) fn held(&self) -> u64 {
        super::charges::held(&self.jumps) + self.sweep.held()
    }

    pub(super) fn take_refusal(&mut self) -> Option<Error> {
        self.sweep.charges.take_refusal()
    }

    /// Exact coverage of a pixel with pieces `raw[r]` for each range `r` of `here` (local
    /// coordinates), given the pieces of its left neighbour `left` (empty when that pixel has
    /// none) and the mean winding `carry` along its left side. 0 once the budget refused a
    /// buffer (the render fails then).
    pub(super) fn coverage<'a>(
        &mut self,
        raw: &[[f64; 4]],
        here: impl Iterator<Item = Range<usize>> + Clone,
        left: impl Iterator<Item = &'a [f64; 4]>,
        carry: f64,
        rule: FillRule,
    ) -> f64 {
        let Resolver { jumps, sweep } = self;
        jumps.clear();
        // Every piece of the left neighbour that reaches the shared side crosses the line
        // just left of this pixel, horizontal ones included.
        for p in left {
            for (x, y, step) in [(p[0], p[1], 1), (p[2], p[3], -1)] {
                if x != 1.0 {
                    continue;
                }
                if jumps.len() == jumps.capacity() && !sweep.charges.grow(jumps, 1, RESOLVE) {
                    return 0.0;
                }
                jumps.push((y, step));
            }
        }
        let k = (carry
            - jumps
                .iter()
                .map(|&(t, j)| j as f64 * (1.0 - t))
                .sum::<f64>())
        .round() as i32;

        jumps.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        // Horizontal pieces cross no horizontal line; the sweep leaves them out and sees the
        // winding they change in the gaps on either side.
        sweep.area(raw, here, jumps, k, rule).clamp(0.0, 1.0)
    }
}
