//! Line segments: the one place that says where a segment is at a given height, which way
//! it winds, and which segments a horizontal sweep line meets.
//!
//! Every stage that cuts or samples segments (clipping, the exact walk, point sampling,
//! supersampling) calls these, so two cuts of one segment at one height land on the same
//! point, bit for bit.

use glam::DVec2;

/// `x` where the segment `p0 → p1` (not horizontal) crosses height `y`, clamped to the
/// segment's x range against rounding.
///
/// `t = (y − y₀)/(y₁ − y₀)`, `x = x₀ + t·(x₁ − x₀)`: the result is computed from the end
/// points alone, never stepped, so its error is a few ulps of the coordinates whatever the
/// slope (DESIGN.md 3.6).
#[inline]
pub fn x_at(p0: DVec2, p1: DVec2, y: f64) -> f64 {
    let t = (y - p0.y) / (p1.y - p0.y);
    (p0.x + t * (p1.x - p0.x)).clamp(p0.x.min(p1.x), p0.x.max(p1.x))
}

/// `y` where the segment `p0 → p1` (not vertical) crosses `x`, clamped likewise.
#[inline]
pub fn y_at(p0: DVec2, p1: DVec2, x: f64) -> f64 {
    let t = (x - p0.x) / (p1.x - p0.x);
    (p0.y + t * (p1.y - p0.y)).clamp(p0.y.min(p1.y), p0.y.max(p1.y))
}

/// A directed line segment in device pixels (y down). Its direction carries the winding:
/// a segment going down (`p1.y > p0.y`) adds +1 to the winding of points to its right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Start.
    pub p0: DVec2,
    /// End.
    pub p1: DVec2,
}

impl Line {
    /// The segment from `p0` to `p1`.
    pub fn new(p0: DVec2, p1: DVec2) -> Self {
        Line { p0, p1 }
    }
}

/// Where flattening puts its segments.
pub trait LineSink {
    /// Take one segment.
    fn push_line(&mut self, line: Line);

    /// The rectangle `(min, max)` the sink clips to, if any: curves entirely outside it
    /// need not be flattened finely.
    fn clip_rect(&self) -> Option<(DVec2, DVec2)> {
        None
    }
}

impl LineSink for Vec<Line> {
    fn push_line(&mut self, line: Line) {
        self.push(line);
    }
}

/// A non-horizontal segment oriented top to bottom (y down), with the winding it adds to
/// the points on its right: `+1` when the original segment went down, `−1` when it went up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The end with the smaller y.
    pub top: DVec2,
    /// The end with the larger y.
    pub bottom: DVec2,
    /// `+1` or `−1`.
    pub dir: i32,
}

impl Segment {
    /// The segment `p0 → p1` oriented downward, or `None` when it is horizontal (it changes
    /// no winding number).
    #[inline]
    pub fn new(p0: DVec2, p1: DVec2) -> Option<Segment> {
        if p0.y < p1.y {
            Some(Segment {
                top: p0,
                bottom: p1,
                dir: 1,
            })
        } else if p0.y > p1.y {
            Some(Segment {
                top: p1,
                bottom: p0,
                dir: -1,
            })
        } else {
            None
        }
    }

    /// `x` at height `y` (see `x_at`), computed from the top end.
    #[inline]
    pub fn x_at(&self, y: f64) -> f64 {
        x_at(self.top, self.bottom, y)
    }

    /// Whether the sweep line at height `y` meets the segment, half-open (`top.y ≤ y <
    /// bottom.y`) so that a vertex on the line is counted once.
    #[inline]
    pub fn spans(&self, y: f64) -> bool {
        self.top.y <= y && y < self.bottom.y
    }
}

/// The segments a horizontal sweep line meets, as it moves down.
///
/// The segments are sorted by their top once ([`ActiveSegments::start`]); each call to
/// [`ActiveSegments::crossings`] at a height not above the previous one admits the segments
/// that begin above it and retires those that ended, so a sweep over `r` rows of a region
/// with `n` segments and `k` crossings costs `O(n log n + r + k log k)`.
#[derive(Clone, Debug, Default)]
pub struct ActiveSegments {
    segments: Vec<Segment>,
    next: usize,
    active: Vec<u32>,
}

impl ActiveSegments {
    /// Begin a sweep over `segments` (horizontal ones are left out).
    pub fn start(&mut self, segments: impl IntoIterator<Item = (DVec2, DVec2)>) {
        self.segments.clear();
        self.segments
            .extend(segments.into_iter().filter_map(|(a, b)| Segment::new(a, b)));
        self.segments
            .sort_unstable_by(|a, b| a.top.y.total_cmp(&b.top.y));
        self.next = 0;
        self.active.clear();
    }

    /// Begin a sweep over the segments `other` was started with (copied, already sorted).
    pub fn start_like(&mut self, other: &ActiveSegments) {
        self.segments.clone_from(&other.segments);
        self.next = 0;
        self.active.clear();
    }

    /// Whether there is no non-horizontal segment at all.
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// The crossings `(x, dir)` of the sweep line at height `y` (not above the previous
    /// call's), sorted by `x`, into `out`.
    pub fn crossings(&mut self, y: f64, out: &mut Vec<(f64, i32)>) {
        while self.next < self.segments.len() && self.segments[self.next].top.y <= y {
            self.active.push(self.next as u32);
            self.next += 1;
        }
        let segments = &self.segments;
        self.active.retain(|&i| y < segments[i as usize].bottom.y);
        out.clear();
        out.extend(self.active.iter().map(|&i| {
            let s = &segments[i as usize];
            (s.x_at(y), s.dir)
        }));
        out.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_and_winding() {
        let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(2.0, 4.0));
        let down = Segment::new(a, b).unwrap();
        let up = Segment::new(b, a).unwrap();
        assert_eq!((down.top, down.bottom, down.dir), (a, b, 1));
        assert_eq!((up.top, up.bottom, up.dir), (a, b, -1));
        assert!(Segment::new(a, DVec2::new(5.0, 0.0)).is_none());
        assert_eq!(down.x_at(2.0), 1.0);
        assert!(down.spans(0.0) && !down.spans(4.0));
    }

    #[test]
    fn x_at_stays_in_range_for_steep_and_flat_segments() {
        let p0 = DVec2::new(0.1, 0.0);
        let p1 = DVec2::new(1e9, 1e-9);
        for i in 0..=10 {
            let y = i as f64 * 1e-10;
            let x = x_at(p0, p1, y);
            assert!((0.1..=1e9).contains(&x), "{x}");
        }
        assert_eq!(x_at(p0, p1, 1e-9), 1e9);
        assert_eq!(y_at(p0, p1, 0.1), 0.0);
    }

    #[test]
    fn sweep_counts_a_square_once_per_row() {
        // A unit square's left and right sides: every row inside meets two crossings.
        let sq = [
            (DVec2::new(1.0, 1.0), DVec2::new(3.0, 1.0)),
            (DVec2::new(3.0, 1.0), DVec2::new(3.0, 3.0)),
            (DVec2::new(3.0, 3.0), DVec2::new(1.0, 3.0)),
            (DVec2::new(1.0, 3.0), DVec2::new(1.0, 1.0)),
        ];
        let mut sweep = ActiveSegments::default();
        sweep.start(sq);
        let mut out = Vec::new();
        sweep.crossings(0.5, &mut out);
        assert!(out.is_empty());
        sweep.crossings(1.0, &mut out);
        assert_eq!(out, vec![(1.0, -1), (3.0, 1)]);
        sweep.crossings(2.5, &mut out);
        assert_eq!(out.len(), 2);
        sweep.crossings(3.0, &mut out);
        assert!(out.is_empty(), "the bottom vertex is not counted");
    }
}
