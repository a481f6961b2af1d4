//! Cheap proofs that accumulation is still exact in a pixel with a turning chain or with
//! two chains.
//!
//! One chain that does not cross itself is a simple arc: it cuts the pixel in two, and the
//! winding takes two neighbouring values.
//!
//! The most common pixels with two visits are the two sides of a thin stroke or a thin
//! feature. Two chains that are each monotone in y or in x (so neither crosses itself) and
//! that do not meet cut the pixel into three regions `R_a | R_mid | R_b`. Crossing a chain
//! from its `−1` side to its `+1` side raises the winding by one, so the winding takes two
//! neighbouring values exactly when `R_a` and `R_b` have the same winding: when the middle
//! region lies on the same side (`+1` or `−1`) of both chains. Then `min(|m|, 1)` or the
//! even-odd fold of the mean winding is exact, as for one chain; otherwise, or when anything
//! is unclear, the pixel goes to the exact resolve.
//!
//! The `+1` side of a piece with direction `(dx, dy)` is the side its normal `(dy, −dx)`
//! points to: right of a piece going down (y down), above one going right.

/// Pieces in local coordinates `[x0, y0, x1, y1]`.
type Piece = [f64; 4];

/// Whether the mean winding gives the exact coverage of a pixel holding chains `a` and `b`
/// (each a run of joined pieces), with `dirs_a`, `dirs_b` their direction bits (bit 0 down,
/// 1 up, 2 right, 3 left).
pub(super) fn accumulation_is_exact(a: &[Piece], dirs_a: u8, b: &[Piece], dirs_b: u8) -> bool {
    if chains_meet(a, b) {
        return false;
    }
    let (Some(pa), Some(pb)) = (inner_point(a), inner_point(b)) else {
        return false;
    };
    match (winding_side(pb, a, dirs_a), winding_side(pa, b, dirs_b)) {
        (Some(side_of_b), Some(side_of_a)) => side_of_b == side_of_a,
        _ => false,
    }
}

/// Whether a chain of joined pieces never crosses itself (neighbouring pieces share an end
/// point and are not compared; a fold back onto itself encloses no area).
pub(super) fn is_simple(chain: &[Piece]) -> bool {
    let n = chain.len();
    let closed = n > 2 && chain[0][..2] == chain[n - 1][2..];
    (0..n).all(|i| {
        (i + 2..n)
            .filter(|&j| !(closed && i == 0 && j == n - 1))
            .all(|j| !segments_meet(&chain[i], &chain[j]))
    })
}

/// A point strictly inside a chain: the middle of its longest piece.
fn inner_point(chain: &[Piece]) -> Option<[f64; 2]> {
    let len = |p: &&Piece| (p[2] - p[0]).abs() + (p[3] - p[1]).abs();
    let p = chain.iter().max_by(|p, q| len(p).total_cmp(&len(q)))?;
    Some([0.5 * (p[0] + p[2]), 0.5 * (p[1] + p[3])])
}

/// Which winding side of `chain` the point `p` lies on (+1 or −1), for a chain monotone in y
/// or in x; `None` if `p` is on it or the side cannot be told.
fn winding_side(p: [f64; 2], chain: &[Piece], dirs: u8) -> Option<i8> {
    match (dirs & 0b0011, dirs & 0b1100) {
        // Only down (+1 side: right) or only up (+1 side: left).
        (0b01, _) => side_across(p, chain, 1, 0),
        (0b10, _) => side_across(p, chain, 1, 0).map(|s| -s),
        // Only right (+1 side: above, smaller y) or only left (+1 side: below).
        (_, 0b0100) => side_across(p, chain, 0, 1).map(|s| -s),
        (_, 0b1000) => side_across(p, chain, 0, 1),
        _ => None,
    }
}

/// For a chain monotone along axis `along` (1 = y, 0 = x), whether `p` lies on the side of
/// larger `across` coordinate (+1) or smaller (−1).
fn side_across(p: [f64; 2], chain: &[Piece], along: usize, across: usize) -> Option<i8> {
    let (first, last) = (chain.first()?, chain.last()?);
    let (start, end) = ([first[0], first[1]], [last[2], last[3]]);
    let (lo, hi) = if start[along] <= end[along] {
        (start, end)
    } else {
        (end, start)
    };
    // Beyond an end of the chain, everything lies on one side: the side away from the pixel
    // edge the chain leaves through.
    let beyond = |end: [f64; 2]| match end[across] {
        1.0 => Some(-1),
        0.0 => Some(1),
        _ => None,
    };
    if p[along] <= lo[along] {
        return beyond(lo);
    }
    if p[along] >= hi[along] {
        return beyond(hi);
    }
    let q = chain.iter().find(|q| {
        q[along].min(q[along + 2]) <= p[along]
            && p[along] <= q[along].max(q[along + 2])
            && q[along] != q[along + 2]
    })?;
    let t = (p[along] - q[along]) / (q[along + 2] - q[along]);
    let c = q[across] + t * (q[across + 2] - q[across]);
    if p[across] > c {
        Some(1)
    } else if p[across] < c {
        Some(-1)
    } else {
        None
    }
}

/// Whether any piece of `a` touches or crosses any piece of `b` (collinear cases count).
/// Chains whose bounding boxes are apart (the usual case: two sides of a stem) need no
/// pairwise test.
fn chains_meet(a: &[Piece], b: &[Piece]) -> bool {
    let (ba, bb) = (bounds(a), bounds(b));
    if ba[2] < bb[0] || bb[2] < ba[0] || ba[3] < bb[1] || bb[3] < ba[1] {
        return false;
    }
    a.iter().any(|p| b.iter().any(|q| segments_meet(p, q)))
}

/// `[x_min, y_min, x_max, y_max]` of a chain.
fn bounds(chain: &[Piece]) -> [f64; 4] {
    let mut r = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in chain {
        for (x, y) in [(p[0], p[1]), (p[2], p[3])] {
            if x < r[0] {
                r[0] = x;
            }
            if y < r[1] {
                r[1] = y;
            }
            if x > r[2] {
                r[2] = x;
            }
            if y > r[3] {
                r[3] = y;
            }
        }
    }
    r
}

fn segments_meet(p: &Piece, q: &Piece) -> bool {
    let disjoint =
        |a0: f64, a1: f64, b0: f64, b1: f64| a0.max(a1) < b0.min(b1) || b0.max(b1) < a0.min(a1);
    if disjoint(p[1], p[3], q[1], q[3]) || disjoint(p[0], p[2], q[0], q[2]) {
        return false;
    }
    let orient =
        |a: &Piece, x: f64, y: f64| (a[2] - a[0]) * (y - a[1]) - (a[3] - a[1]) * (x - a[0]);
    let (o1, o2) = (orient(p, q[0], q[1]), orient(p, q[2], q[3]));
    let (o3, o4) = (orient(q, p[0], p[1]), orient(q, p[2], p[3]));
    o1 * o2 <= 0.0 && o3 * o4 <= 0.0
}
