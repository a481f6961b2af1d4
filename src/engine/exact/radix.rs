//! Sorting the sweep's events by height, stably (events of equal height keep the order they
//! come in, along their chains). Events that come in few monotone runs, as the pieces of a
//! chain mostly do, go to the standard library's merge sort, which takes runs as they come;
//! others to a least-significant-digit radix sort on the bits of the height: a few passes
//! for any n (a comparison sort of 10⁵ events is much of a dense pixel's time), no allocation
//! once its scratch buffer has grown.

use std::cmp::Ordering;

/// Short lists, and lists of few runs in order, go to the standard library's stable sort (a
/// merge sort that takes runs as they come; no allocation below about 256 items).
const SHORT: usize = 256;
const FEW_RUNS: usize = 16;
/// Bits a pass (six passes; 2¹¹ counters a pass).
const DIGIT: usize = 11;
const MASK: usize = (1 << DIGIT) - 1;
const PASSES: usize = u64::BITS as usize / DIGIT + 1;

/// Sort `items` by their height `.0` in the order of [`f64::total_cmp`], keeping the order of
/// equal heights. `scratch` is working memory (its contents do not matter).
pub(super) fn sort_by_height(items: &mut Vec<(f64, u32)>, scratch: &mut Vec<(f64, u32)>) {
    // Few runs already in order, rising or falling (a chain of pieces mostly is: down one
    // side, up the other): merging them is cheaper than the passes.
    if items.len() <= SHORT || monotone_runs(items) <= FEW_RUNS {
        items.sort_by_key(|e| ordered_bits(e.0));
        return;
    }
    // Sort the heights' bits in the order of `total_cmp` (a bijection), stored in place.
    for e in items.iter_mut() {
        e.0 = f64::from_bits(ordered_bits(e.0));
    }
    let n = items.len();
    if scratch.len() < n {
        scratch.resize(n, (0.0, 0));
    }
    // The counts of every digit's values, in one pass.
    let mut counts = [[0u32; 1 << DIGIT]; PASSES];
    let digit = |bits: u64, pass: usize| (bits >> (pass * DIGIT)) as usize & MASK;
    for e in items.iter() {
        let bits = e.0.to_bits();
        for (pass, c) in counts.iter_mut().enumerate() {
            c[digit(bits, pass)] += 1;
        }
    }
    for (pass, c) in counts.iter_mut().enumerate() {
        // A digit every item shares leaves the order as it is.
        if c.contains(&(n as u32)) {
            continue;
        }
        // Counts to first positions, then each item to the next place of its digit.
        let mut first = 0;
        for c in c.iter_mut() {
            (*c, first) = (first, first + *c);
        }
        for e in &items[..n] {
            let d = digit(e.0.to_bits(), pass);
            scratch[c[d] as usize] = *e;
            c[d] += 1;
        }
        // The sorted items are now the first n of `scratch`.
        std::mem::swap(items, scratch);
    }
    items.truncate(n);
    for e in items.iter_mut() {
        e.0 = from_ordered_bits(e.0.to_bits());
    }
}

/// The number of maximal runs of `items` whose heights rise or fall (ties go with either).
fn monotone_runs(items: &[(f64, u32)]) -> usize {
    let (mut runs, mut direction) = (1, Ordering::Equal);
    for w in items.windows(2) {
        let step = w[1].0.total_cmp(&w[0].0);
        if step == Ordering::Equal || step == direction {
            continue;
        }
        if direction != Ordering::Equal {
            runs += 1;
        }
        direction = step;
    }
    runs
}

/// The bits of `v` as an unsigned integer in the order of [`f64::total_cmp`].
#[inline]
fn ordered_bits(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The inverse of [`ordered_bits`].
#[inline]
fn from_ordered_bits(b: u64) -> f64 {
    f64::from_bits(if b >> 63 == 1 { b & !(1 << 63) } else { !b })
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
        let mut scratch = Vec::new();
        for n in [0, 1, 5, 256, 3000, 2999, 257] {
            // Heights with many repeats, both zeros, tiny and huge magnitudes, negatives.
            let pool = [0.0, -0.0, 1.0, 0.5, 1e-300, 5e-324, -2.5, 0.1, 1e300, 0.75];
            let mut items: Vec<(f64, u32)> = (0..n)
                .map(|i| {
                    let r = next();
                    let y = if r % 3 == 0 {
                        pool[(r >> 8) as usize % pool.len()]
                    } else {
                        (r >> 11) as f64 / (1u64 << 53) as f64
                    };
                    (y, i)
                })
                .collect();
            if n == 3000 {
                // Also as a few runs: rising, then falling (the path of a chain of pieces).
                items[..1500].sort_by(|a, b| a.0.total_cmp(&b.0));
                items[1500..].sort_by(|a, b| b.0.total_cmp(&a.0));
                assert!(monotone_runs(&items) <= 3);
            }
            let mut want = items.clone();
            want.sort_by(|a, b| a.0.total_cmp(&b.0));
            sort_by_height(&mut items, &mut scratch);
            let bits =
                |v: &[(f64, u32)]| v.iter().map(|e| (e.0.to_bits(), e.1)).collect::<Vec<_>>();
            assert_eq!(bits(&items), bits(&want), "n = {n}");
        }
    }
}
