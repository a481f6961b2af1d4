//! Exact areas inside one pixel where several regions are partial (DESIGN.md 3.7; Catmull
//! 1978, the visible areas of a pixel): the walk that clips items' segments to chosen
//! pixels ([`walk`]) and the cut of a pixel into trapezoids of constant covering set
//! ([`trapezoids`]). `exact-scene` uses them for the colour of a pixel where two items are
//! partial, the clip paths ([`crate::clip`]) for the area of an intersection.

pub(crate) mod trapezoids;
pub(crate) mod walk;

use crate::budget::{bytes_of, Budget};
use crate::Result;

/// The lesser of `a` and `b`, for the finite coordinates of the cut (one instruction, where
/// `f64::min` also orders NaN).
#[inline(always)]
pub(crate) fn lesser(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// The greater of `a` and `b`, likewise.
#[inline(always)]
pub(crate) fn greater(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// Make room for `extra` more values in `v`, charging any growth (at least doubling) to
/// `budget` first and adding it to `charged`.
#[inline]
pub(crate) fn room<T>(
    v: &mut Vec<T>,
    extra: usize,
    budget: &Budget,
    charged: &mut u64,
) -> Result<()> {
    if v.len() + extra <= v.capacity() {
        return Ok(());
    }
    grow(v, extra, budget, charged)
}

/// [`room`] when `v` must grow.
#[cold]
fn grow<T>(v: &mut Vec<T>, extra: usize, budget: &Budget, charged: &mut u64) -> Result<()> {
    let need = v.len() + extra;
    let new = need.max(2 * v.capacity()).max(64);
    let bytes = bytes_of::<T>(new - v.capacity());
    budget.charge("the state of the exact pixel cut", bytes)?;
    *charged += bytes;
    v.reserve_exact(new - v.len());
    Ok(())
}

/// `values` tagged with their group (below `groups`), grouped by a counting sort into `out`:
/// group `g`'s are `out[at[g]..at[g + 1]]`, in their order in `values`.
pub(crate) fn group<T: Copy>(
    values: &[(u32, T)],
    groups: usize,
    at: &mut Vec<u32>,
    out: &mut Vec<T>,
    budget: &Budget,
    charged: &mut u64,
) -> Result<()> {
    at.clear();
    room(at, groups + 1, budget, charged)?;
    at.resize(groups + 1, 0);
    for &(g, _) in values {
        at[g as usize + 1] += 1;
    }
    for g in 0..groups {
        at[g + 1] += at[g];
    }
    out.clear();
    let Some(&(_, first)) = values.first() else {
        return Ok(());
    };
    room(out, values.len(), budget, charged)?;
    out.resize(values.len(), first);
    let mut next = at[..groups].to_vec();
    for &(g, v) in values {
        out[next[g as usize] as usize] = v;
        next[g as usize] += 1;
    }
    Ok(())
}
