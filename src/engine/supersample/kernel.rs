//! The sample kernel of the supersample engine: for each class of pixel in the pattern's
//! tile, the samples within the filter's support, their offsets and prefix sums of their
//! weights, grouped by sample row.

use super::{Filter, Pattern};

/// The samples within the filter support of one class of pixels (pixels with the same
/// position in the pattern's tile), grouped by sample row.
#[derive(Clone, Debug, Default)]
pub(super) struct Class {
    pub(super) rows: Vec<KernelRow>,
    /// Offsets `s.x − c.x` of each row's samples, sorted, rows one after another.
    pub(super) dx: Vec<f64>,
    /// Per row, `len + 1` prefix sums of the weights, starting at 0.
    pub(super) prefix: Vec<f64>,
}

/// The samples of one class on one sample row.
#[derive(Clone, Copy, Debug)]
pub(super) struct KernelRow {
    /// Tile row of the samples, relative to the pixel's tile row.
    pub(super) dtile: i64,
    /// Index of the row's y in [`Kernel::yoffs`].
    pub(super) l: u32,
    pub(super) start: u32,
    pub(super) len: u32,
    pub(super) pstart: u32,
}

/// Sample weights around a pixel, for every class of pixel in the tile.
#[derive(Debug)]
pub(super) struct Kernel {
    pub(super) tile: u32,
    /// The distinct sample y in the tile, sorted, in `[0, tile)`.
    pub(super) yoffs: Vec<f64>,
    pub(super) radius: f64,
    /// Dilation of the touched cells, `⌈r − ½⌉`.
    pub(super) dilate: i64,
    /// Index `ay·tile + ax`.
    pub(super) classes: Vec<Class>,
}

impl Kernel {
    pub(super) fn build(n: u32, filter: Filter, pattern: Pattern) -> Kernel {
        let t = pattern.tile(n);
        let tf = t as f64;
        let points = pattern.points(n);
        let mut yoffs: Vec<f64> = points.iter().map(|p| p[1]).collect();
        yoffs.sort_unstable_by(f64::total_cmp);
        yoffs.dedup();
        let row_of: Vec<u32> = points
            .iter()
            .map(|p| yoffs.partition_point(|&y| y < p[1]) as u32)
            .collect();
        let r = filter.radius();
        let mut classes = Vec::with_capacity((t * t) as usize);
        let mut entries: Vec<(i64, u32, f64, f64)> = Vec::new();
        for ay in 0..t {
            for ax in 0..t {
                let (cx, cy) = (ax as f64 + 0.5, ay as f64 + 0.5);
                entries.clear();
                let ty0 = ((cy - r) / tf).floor() as i64;
                let ty1 = ((cy + r) / tf).floor() as i64;
                let tx0 = ((cx - r) / tf).floor() as i64;
                let tx1 = ((cx + r) / tf).floor() as i64;
                for dty in ty0..=ty1 {
                    for dtx in tx0..=tx1 {
                        for (p, &l) in points.iter().zip(&row_of) {
                            // Exact: multiples of 2⁻²⁴ with small integer parts.
                            let dx = dtx as f64 * tf + p[0] - cx;
                            let dy = dty as f64 * tf + p[1] - cy;
                            if dx.abs() > r || dy.abs() > r {
                                continue;
                            }
                            let wgt = filter.weight(dx, dy);
                            if wgt != 0.0 {
                                entries.push((dty, l, dx, wgt));
                            }
                        }
                    }
                }
                entries
                    .sort_unstable_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)).then(a.2.total_cmp(&b.2)));
                let mut class = Class::default();
                let mut i = 0;
                while i < entries.len() {
                    let (dtile, l) = (entries[i].0, entries[i].1);
                    let mut j = i;
                    let row = KernelRow {
                        dtile,
                        l,
                        start: class.dx.len() as u32,
                        len: 0,
                        pstart: class.prefix.len() as u32,
                    };
                    let mut sum = 0.0;
                    class.prefix.push(0.0);
                    while j < entries.len() && (entries[j].0, entries[j].1) == (dtile, l) {
                        class.dx.push(entries[j].2);
                        sum += entries[j].3;
                        class.prefix.push(sum);
                        j += 1;
                    }
                    class.rows.push(KernelRow {
                        len: (j - i) as u32,
                        ..row
                    });
                    i = j;
                }
                classes.push(class);
            }
        }
        Kernel {
            tile: t,
            yoffs,
            radius: r,
            dilate: (r - 0.5).ceil().max(0.0) as i64,
            classes,
        }
    }

    /// The global index of sample row `l` of tile row `tile_row` (increasing with y).
    #[inline]
    pub(super) fn gid(&self, tile_row: i64, l: u32) -> i64 {
        tile_row * self.yoffs.len() as i64 + l as i64
    }

    /// The y of the sample row with global index `gid`.
    #[inline]
    pub(super) fn gid_y(&self, gid: i64) -> f64 {
        let len = self.yoffs.len() as i64;
        gid.div_euclid(len) as f64 * self.tile as f64 + self.yoffs[gid.rem_euclid(len) as usize]
    }
}
