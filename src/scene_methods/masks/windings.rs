//! Bit-sliced winding numbers of up to 64 samples.

/// The winding numbers of up to 64 samples, bit-sliced: `w = P − N` with `P` and `N` the
/// counts of crossings of direction `+1` and `−1` so far, each held as binary planes
/// (`pos[i]` has bit k set when bit i of sample k's `P` is 1). Adding 1 to the counts of a
/// set of samples is a ripple carry through the planes, which stops at the first plane
/// without a carry (after one or two, mostly); a sample's winding is nonzero exactly when
/// its two counts differ in some plane. Exact for any number of crossings (a row holds
/// far fewer than 2⁴⁰).
#[derive(Clone, Debug)]
pub(super) struct Windings {
    pub(super) pos: [u64; PLANES],
    pub(super) neg: [u64; PLANES],
    /// The planes in use (above them both counts are zero).
    pub(super) used: usize,
}

/// Binary digits of the crossing counts.
pub(super) const PLANES: usize = 40;

impl Default for Windings {
    fn default() -> Self {
        Windings {
            pos: [0; PLANES],
            neg: [0; PLANES],
            used: 0,
        }
    }
}

impl Windings {
    /// Every winding zero.
    pub(super) fn clear(&mut self) {
        self.pos[..self.used].fill(0);
        self.neg[..self.used].fill(0);
        self.used = 0;
    }

    /// Change the winding of the samples `bits` by `dir` (±1).
    #[inline]
    pub(super) fn add(&mut self, bits: u64, dir: i32) {
        let planes = if dir > 0 {
            &mut self.pos
        } else {
            &mut self.neg
        };
        let (mut carry, mut i) = (bits, 0);
        while carry != 0 {
            let w = planes[i];
            planes[i] = w ^ carry;
            carry &= w;
            i += 1;
        }
        self.used = self.used.max(i);
    }

    /// The samples whose winding is not zero.
    #[inline]
    pub(super) fn nonzero(&self) -> u64 {
        let mut m = 0;
        for (p, n) in self.pos[..self.used].iter().zip(&self.neg[..self.used]) {
            m |= p ^ n;
        }
        m
    }
}
