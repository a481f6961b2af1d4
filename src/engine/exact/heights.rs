//! Sorting the sweep's events by height, stably (events of equal height keep the order they
//! come in, along their chains).
//!
//! Events that come in few monotone runs, as the pieces of a short chain do, go to the
//! standard library's merge sort, which takes runs as they come. Others go to a bucket sort
//! (a counting sort on the height's place in the range of heights): with `b(y) =
//! ⌊(y − lo) · s⌋` for `s = n / (hi − lo)`, `b` never decreases as `y` grows (each of `− lo`,
//! `· s` and `⌊·⌋` is monotone in IEEE arithmetic, rounding included), so placing the items
//! by `b` and then sorting each bucket by height gives the exact order. One pass to count,
//! one to place, one over the buckets: about three reads and one scattered write an item,
//! where a comparison sort of 10⁵ events takes seventeen passes' worth, and a radix sort on
//! the 64 bits of a height six. Heights spread over `[0, 1]` put O(1) items in a bucket; a
//! bucket that gets many (heights within `1/n` of the range of each other) is merge-sorted,
//! so the worst case is the merge sort's O(n log n).
//!
//! No allocation once its buffers have grown.

use super::charges::{growth, held, reserve, target};
use crate::budget::bytes_of;
use std::cmp::Ordering;

/// Short lists, and lists of few runs in order, go to the standard library's stable sort (a
/// merge sort that takes runs as they come; no allocation below about 256 items).
const SHORT: usize = 256;
const FEW_RUNS: usize = 16;

/// Working memory of [`Heights::sort`], for items `(height, payload)`.
#[derive(Debug)]
pub(super) struct Heights<T> {
    /// The items placed by bucket.
    placed: Vec<(f64, T)>,
    /// Per bucket: its count, then where it ends in `placed`.
    ends: Vec<u32>,
    /// The most items the standard library's merge sort was charged for: it allocates up
    /// to one buffer of the items while it runs.
    merge: usize,
}

impl<T> Default for Heights<T> {
    fn default() -> Self {
        Heights {
            placed: Vec::new(),
            ends: Vec::new(),
            merge: 0,
        }
    }
}

impl<T: Copy + Default> Heights<T> {
    /// The bytes the buffers must grow by to sort `n` items, the merge sort's included.
    pub(super) fn growth(&self, n: usize) -> u64 {
        growth::<(f64, T)>(self.placed.capacity(), n)
            + growth::<u32>(self.ends.capacity(), n)
            + growth::<(f64, T)>(self.merge, n)
    }

    /// The bytes charged for the buffers so far, the merge sort's included.
    pub(super) fn held(&self) -> u64 {
        held(&self.placed) + held(&self.ends) + bytes_of::<(f64, T)>(self.merge)
    }

    /// Room for `n` items (after [`Self::growth`] was charged).
    pub(super) fn reserve(&mut self, n: usize) {
        reserve(&mut self.placed, n);
        reserve(&mut self.ends, n);
        self.merge = target(self.merge, n);
    }

    /// Sort `items` by their height `.0` in the order of [`f64::total_cmp`], keeping the order
    /// of equal heights.
    pub(super) fn sort(&mut self, items: &mut Vec<(f64, T)>) {
        let n = items.len();
        // Few runs already in order, rising or falling (a chain of pieces mostly is: down one
        // side, up the other): merging them is cheaper than placing by bucket.
        if n <= SHORT || monotone_runs(items, FEW_RUNS + 1) <= FEW_RUNS {
            sort_run(items);
            return;
        }
        let (mut lo, mut hi, mut nan) = (f64::INFINITY, f64::NEG_INFINITY, false);
        // Plain comparisons (NaN fails them, and is told apart on its own).
        for e in items.iter() {
            if e.0 < lo {
                lo = e.0;
            }
            if e.0 > hi {
                hi = e.0;
            }
            nan |= e.0.is_nan();
        }
        let scale = n as f64 / (hi - lo);
        if nan || !(scale.is_finite() && scale > 0.0) || n > u32::MAX as usize {
            // All heights equal (no order to change but −0 before +0), a range past f64, NaN,
            // which `b` cannot place, or more items than 32-bit counts hold: no event of the
            // sweep has those.
            items.sort_by(|a, b| a.0.total_cmp(&b.0));
            return;
        }
        // `b(y)`, clamped to the last bucket (`y = hi` lands at n): `min(⌊t⌋, n − 1) =
        // ⌊min(t, n − 1)⌋` for the integer `n − 1`, and a clamp in f64 and a conversion to 32
        // bits take a third of the instructions of a conversion to 64 bits (the counts are
        // 32-bit, so `n − 1` fits).
        let last = (n - 1) as f64;
        let bucket = |y: f64| {
            let t = (y - lo) * scale;
            (if t < last { t } else { last }) as u32 as usize
        };
        let ends = &mut self.ends;
        ends.clear();
        ends.resize(n, 0);
        for e in items.iter() {
            ends[bucket(e.0)] += 1;
        }
        // Counts to first positions; placing an item moves its bucket's position on, so that
        // afterwards `ends[b]` is where bucket b ends.
        let mut first = 0;
        for c in ends.iter_mut() {
            (*c, first) = (first, first + *c);
        }
        self.placed.resize(n, (0.0, T::default()));
        for e in items.iter() {
            let at = &mut ends[bucket(e.0)];
            self.placed[*at as usize] = *e;
            *at += 1;
        }
        // Each bucket in order of height (stable: equal heights were placed in order).
        let mut start = 0;
        for &end in ends.iter() {
            let end = end as usize;
            match end - start {
                0 | 1 => {}
                2..=SMALL_BUCKET => insertion_sort(&mut self.placed[start..end]),
                _ => sort_run(&mut self.placed[start..end]),
            }
            start = end;
        }
        std::mem::swap(items, &mut self.placed);
    }
}

/// The standard library's stable sort, unless the items are in order already (one pass, no
/// allocation): the merge sort allocates a buffer of the items before it looks at them, and
/// a bucket of many equal heights (all the teeth of a comb starting at one height) is in
/// order as placed.
fn sort_run<T>(items: &mut [(f64, T)]) {
    // Equal bits first: one comparison for the common run of one height.
    let in_order = |a: &(f64, T), b: &(f64, T)| {
        a.0.to_bits() == b.0.to_bits() || a.0.total_cmp(&b.0) == Ordering::Less
    };
    if !items.is_sorted_by(in_order) {
        items.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
}

/// Buckets up to this many items are sorted by insertion (no call into the merge sort).
const SMALL_BUCKET: usize = 16;

/// Stable insertion sort by height: each item moves left past the items strictly above it.
#[inline]
fn insertion_sort<T: Copy>(items: &mut [(f64, T)]) {
    for i in 1..items.len() {
        let e = items[i];
        let mut j = i;
        while j > 0 && items[j - 1].0.total_cmp(&e.0) == Ordering::Greater {
            items[j] = items[j - 1];
            j -= 1;
        }
        items[j] = e;
    }
}

/// The number of maximal runs of `items` whose heights rise or fall (ties go with either),
/// counted up to `most` (the count stops there: the rest of the items is not read).
fn monotone_runs<T>(items: &[(f64, T)], most: usize) -> usize {
    let (mut runs, mut direction) = (1, Ordering::Equal);
    for w in items.windows(2) {
        let step = w[1].0.total_cmp(&w[0].0);
        if step == Ordering::Equal || step == direction {
            continue;
        }
        if direction != Ordering::Equal {
            runs += 1;
            if runs >= most {
                break;
            }
        }
        direction = step;
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorts_like_a_stable_total_order_sort() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut heights = Heights::default();
        for (case, n) in [0, 1, 5, 256, 3000, 2999, 257, 5000, 4000]
            .into_iter()
            .enumerate()
        {
            // Heights with many repeats, both zeros, tiny and huge magnitudes, negatives.
            let pool = [0.0, -0.0, 1.0, 0.5, 1e-300, 5e-324, -2.5, 0.1, 1e300, 0.75];
            let mut items: Vec<(f64, u32)> = (0..n)
                .map(|i| {
                    let r = next();
                    let u = (r >> 11) as f64 / (1u64 << 53) as f64;
                    let y = match case {
                        // Spread over [0, 1], as in a pixel: O(1) an bucket.
                        7 => u,
                        // Most within 1e-12 of 0.5: one bucket gets nearly all.
                        8 if r % 8 != 0 => 0.5 + 1e-12 * u,
                        _ if r % 3 == 0 => pool[(r >> 8) as usize % pool.len()],
                        _ => u,
                    };
                    (y, i)
                })
                .collect();
            if n == 3000 {
                // Also as a few runs: rising, then falling (the path of a chain of pieces).
                items[..1500].sort_by(|a, b| a.0.total_cmp(&b.0));
                items[1500..].sort_by(|a, b| b.0.total_cmp(&a.0));
                assert!(monotone_runs(&items, usize::MAX) <= 3);
            }
            let mut want = items.clone();
            want.sort_by(|a, b| a.0.total_cmp(&b.0));
            heights.sort(&mut items);
            let bits =
                |v: &[(f64, u32)]| v.iter().map(|e| (e.0.to_bits(), e.1)).collect::<Vec<_>>();
            assert_eq!(bits(&items), bits(&want), "n = {n}");
        }
    }
}
