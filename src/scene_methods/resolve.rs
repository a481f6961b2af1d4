//! Per-sample compositing of one band of rows, kept sparse: the A-buffer's resolve.
//!
//! A pixel is *uniform* (every sample has the same colour, held in the pixel) until a
//! fragment that covers some of its samples arrives; then it holds its samples as *parts*:
//! disjoint masks that together are every sample, each with one colour. A fragment splits
//! the parts it meets and composites onto the covered side; a full-coverage span composites
//! onto every part (an opaque one makes the pixel uniform again); parts of bit-identical
//! colour merge, and a pixel back to one part is uniform again. So two complementary
//! fragments of one colour leave exactly that colour, and a pixel with one fragment over
//! spans costs two parts, never `N` samples. Per-sample work (more than two parts) happens
//! only where two or more items are partial.
//!
//! Group layers are the same per sample: a layer holds uniform pixels and parts of its own;
//! popping it composites each of its pixels onto the pixel below, part by part (the
//! intersections of the two partitions), so a layer has per-sample state only where it has
//! fragments. Every colour is composited with the one [`over`]; the value of a pixel is the
//! mean of its samples, `Σ |mask| · colour / N` (in f64: exact when the parts agree).

use crate::budget::Budget;
use crate::composite::{blend, linear_to_srgb_premultiplied, mask_value, over, ColorSpace};
use crate::scene::{BlendMode, MaskKind};
use crate::Result;
use std::ops::Range;

/// No per-sample state: the pixel is uniform.
const NONE: u32 = u32::MAX;

/// One part of a pixel: a sample mask and its colour (premultiplied).
type Part = (u64, [f32; 4]);

/// Disjoint sample masks with their colours, together every sample.
type Parts = Vec<Part>;

/// How many parts a state holds without a heap allocation.
const INLINE: usize = 3;

/// A pixel's parts, in the order a `Vec` would keep them: up to [`INLINE`] held in place
/// (most pixels have two: one fragment over what was below), more in `spill`.
#[derive(Clone, Debug, Default)]
struct PartList {
    len: usize,
    inline: [Part; INLINE],
    /// Every part when there are more than [`INLINE`].
    spill: Vec<Part>,
}

impl PartList {
    fn as_slice(&self) -> &[Part] {
        if self.len <= INLINE {
            &self.inline[..self.len]
        } else {
            &self.spill
        }
    }

    fn as_mut_slice(&mut self) -> &mut [Part] {
        if self.len <= INLINE {
            &mut self.inline[..self.len]
        } else {
            &mut self.spill
        }
    }

    fn push(&mut self, part: Part) {
        match self.len {
            n if n < INLINE => self.inline[n] = part,
            INLINE => {
                self.spill.clear();
                self.spill.extend_from_slice(&self.inline);
                self.spill.push(part);
            }
            _ => self.spill.push(part),
        }
        self.len += 1;
    }

    /// Hold `parts` instead.
    fn set(&mut self, parts: &[Part]) {
        self.len = parts.len();
        self.spill.clear();
        if parts.len() <= INLINE {
            self.inline[..parts.len()].copy_from_slice(parts);
        } else {
            self.spill.extend_from_slice(parts);
        }
    }
}

/// The parts of a pixel as [`merge`] edits them.
trait PartsMut {
    fn parts(&mut self) -> &mut [Part];
    /// Remove part `j`, the last taking its place (`Vec::swap_remove`).
    fn swap_remove_part(&mut self, j: usize);
}

impl PartsMut for Parts {
    fn parts(&mut self) -> &mut [Part] {
        self
    }

    fn swap_remove_part(&mut self, j: usize) {
        self.swap_remove(j);
    }
}

impl PartsMut for PartList {
    fn parts(&mut self) -> &mut [Part] {
        self.as_mut_slice()
    }

    fn swap_remove_part(&mut self, j: usize) {
        if self.len <= INLINE {
            self.inline[j] = self.inline[self.len - 1];
        } else {
            self.spill.swap_remove(j);
            if self.len - 1 == INLINE {
                self.inline.copy_from_slice(&self.spill);
                self.spill.clear();
            }
        }
        self.len -= 1;
    }
}

/// Pixels `x0..x1 × y0..y1` (band-relative rows) written to in a layer.
#[derive(Clone, Copy, Debug)]
struct Dirty {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

impl Dirty {
    const EMPTY: Dirty = Dirty {
        x0: u32::MAX,
        y0: u32::MAX,
        x1: 0,
        y1: 0,
    };

    fn add(&mut self, x0: u32, x1: u32, y: u32) {
        self.x0 = self.x0.min(x0);
        self.x1 = self.x1.max(x1);
        self.y0 = self.y0.min(y);
        self.y1 = self.y1.max(y + 1);
    }

    fn union(&mut self, o: Dirty) {
        if o.y0 < o.y1 {
            self.add(o.x0, o.x1, o.y0);
            self.add(o.x0, o.x1, o.y1 - 1);
        }
    }
}

/// One layer's pixels and per-pixel state (both allocated on first use).
#[derive(Debug, Default)]
struct Layer {
    pixels: Vec<[f32; 4]>,
    index: Vec<u32>,
    dirty: Option<Dirty>,
    /// The base layer only: every pixel given a state (some more than once, some since
    /// made uniform again), so that [`SampleCompositor::finish`] visits those alone; at
    /// most one entry per pixel of the band (beyond that `finish` visits every pixel).
    touched: Vec<u32>,
}

/// What one worker's compositors leave for the next band: their layers and per-sample
/// states, whose buffers are reused (cleared, never freed) band after band.
#[derive(Debug, Default)]
pub(crate) struct SamplePool {
    layers: Vec<Layer>,
    states: Vec<PartList>,
    free: Vec<u32>,
}

/// The per-sample compositor of rows `rows` of a `width`-wide canvas (see the module
/// documentation). Its allocations are charged to the budget as a fresh compositor's would
/// be (buffers reused from the pool count as new) and released when it drops.
pub(crate) struct SampleCompositor<'a> {
    width: u32,
    rows: Range<u32>,
    space: ColorSpace,
    full: u64,
    count: u32,
    base: &'a mut [[f32; 4]],
    /// `layers[0].index` is the base's state; `layers[d]` (d ≥ 1) a group layer.
    layers: Vec<Layer>,
    depth: usize,
    /// The states, of which the first `used` belong to this band.
    states: Vec<PartList>,
    used: usize,
    free: Vec<u32>,
    budget: &'a Budget,
    charged: u64,
    pool: &'a mut SamplePool,
}

impl Drop for SampleCompositor<'_> {
    fn drop(&mut self) {
        self.budget.release(self.charged);
        self.pool.layers = std::mem::take(&mut self.layers);
        self.pool.states = std::mem::take(&mut self.states);
        self.pool.free = std::mem::take(&mut self.free);
    }
}

/// Bytes charged per state (its vector and, on average, a few parts).
const STATE_BYTES: u64 = 24 + 4 * 24;
/// States are charged this many at a time.
const STATES_PER_CHARGE: usize = 64;

impl<'a> SampleCompositor<'a> {
    /// A compositor onto `base` (rows `rows`, row-major) with `count` samples per pixel
    /// (`full` their mask), reusing the buffers of `pool`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        base: &'a mut [[f32; 4]],
        width: u32,
        rows: Range<u32>,
        space: ColorSpace,
        full: u64,
        count: u32,
        budget: &'a Budget,
        pool: &'a mut SamplePool,
    ) -> Self {
        let mut layers = std::mem::take(&mut pool.layers);
        for layer in &mut layers {
            layer.pixels.clear();
            layer.index.clear();
            layer.dirty = None;
            layer.touched.clear();
        }
        if layers.is_empty() {
            layers.push(Layer::default());
        }
        let mut free = std::mem::take(&mut pool.free);
        free.clear();
        SampleCompositor {
            width,
            rows,
            space,
            full,
            count,
            base,
            layers,
            depth: 0,
            states: std::mem::take(&mut pool.states),
            used: 0,
            free,
            budget,
            charged: 0,
            pool,
        }
    }

    fn charge(&mut self, what: &str, bytes: u64) -> Result<()> {
        self.budget.charge(what, bytes)?;
        self.charged += bytes;
        Ok(())
    }

    /// Make sure layer `d` has its pixels (d ≥ 1) and state index.
    fn ensure(&mut self, d: usize) -> Result<()> {
        let n = self.base.len();
        if d > 0 && self.layers[d].pixels.is_empty() {
            self.charge("a group layer", 16 * n as u64)?;
            self.layers[d].pixels.resize(n, [0.0; 4]);
        }
        if self.layers[d].index.is_empty() {
            // The base layer's list of touched pixels holds at most as many entries.
            let lists = if d == 0 { 2 } else { 1 };
            self.charge("the per-sample index of a band", 4 * lists * n as u64)?;
            self.layers[d].index.resize(n, NONE);
        }
        Ok(())
    }

    /// A new state holding `parts`.
    #[inline]
    fn new_state(&mut self, parts: &[Part]) -> Result<u32> {
        if let Some(i) = self.free.pop() {
            let s = &mut self.states[i as usize];
            s.set(parts);
            return Ok(i);
        }
        if self.used.is_multiple_of(STATES_PER_CHARGE) {
            self.charge("per-sample state", STATE_BYTES * STATES_PER_CHARGE as u64)?;
        }
        if self.used == self.states.len() {
            self.states.push(PartList::default());
        }
        let s = &mut self.states[self.used];
        s.set(parts);
        self.used += 1;
        Ok(self.used as u32 - 1)
    }

    /// Start a group layer.
    pub fn push_layer(&mut self) {
        self.depth += 1;
        if self.layers.len() <= self.depth {
            self.layers.push(Layer::default());
        }
    }

    /// Full coverage of pixels `x0..x1` of row `y` (absolute) by `paint` (premultiplied).
    pub fn span(&mut self, y: u32, x0: u32, x1: u32, paint: [f32; 4]) -> Result<()> {
        let d = self.depth;
        self.ensure_pixels(d)?;
        let ry = y - self.rows.start;
        let row = (ry * self.width) as usize;
        let layer = &mut self.layers[d];
        if let Some(dirty) = &mut layer.dirty {
            dirty.add(x0, x1, ry);
        }
        let pixels = if d == 0 {
            &mut self.base[..]
        } else {
            &mut layer.pixels[..]
        };
        let opaque = paint[3] >= 1.0;
        let (a, b) = (row + x0 as usize, row + x1 as usize);
        if layer.index.is_empty() {
            // No per-sample state in this layer: a plain span.
            if opaque {
                pixels[a..b].fill(paint);
            } else {
                pixels[a..b].iter_mut().for_each(|p| over(p, paint));
            }
            return Ok(());
        }
        for (px, slot) in pixels[a..b].iter_mut().zip(&mut layer.index[a..b]) {
            if *slot == NONE {
                if opaque {
                    *px = paint;
                } else {
                    over(px, paint);
                }
                continue;
            }
            let parts = &mut self.states[*slot as usize];
            if opaque {
                *px = paint;
                self.free.push(std::mem::replace(slot, NONE));
                continue;
            }
            for (_, c) in parts.as_mut_slice() {
                over(c, paint);
            }
            if merge(parts) {
                *px = parts.as_slice()[0].1;
                self.free.push(std::mem::replace(slot, NONE));
            }
        }
        Ok(())
    }

    /// Layer `d`'s pixels allocated (d ≥ 1) and its dirty rectangle tracked.
    fn ensure_pixels(&mut self, d: usize) -> Result<()> {
        if d > 0 && self.layers[d].pixels.is_empty() {
            self.charge("a group layer", 16 * self.base.len() as u64)?;
            self.layers[d].pixels.resize(self.base.len(), [0.0; 4]);
        }
        if d > 0 && self.layers[d].dirty.is_none() {
            self.layers[d].dirty = Some(Dirty::EMPTY);
        }
        Ok(())
    }

    /// The samples `mask` (neither none nor all) of pixel `(x, y)` covered by `paint`.
    pub fn fragment(&mut self, y: u32, x: u32, mask: u64, paint: [f32; 4]) -> Result<()> {
        let d = self.depth;
        let layer = &self.layers[d];
        if layer.index.is_empty() || d > 0 && (layer.pixels.is_empty() || layer.dirty.is_none()) {
            self.ensure_pixels(d)?;
            self.ensure(d)?;
        }
        let ry = y - self.rows.start;
        let i = (ry * self.width + x) as usize;
        if let Some(dirty) = &mut self.layers[d].dirty {
            dirty.add(x, x + 1, ry);
        }
        let slot = self.layers[d].index[i];
        let full = self.full;
        if slot == NONE {
            let pixels = if d == 0 {
                &mut self.base[..]
            } else {
                &mut self.layers[d].pixels[..]
            };
            let below = pixels[i];
            let mut covered = below;
            over(&mut covered, paint);
            if covered == below {
                return Ok(());
            }
            let s = self.new_state(&[(mask, covered), (full & !mask, below)])?;
            self.layers[d].index[i] = s;
            if d == 0 {
                self.touch(i);
            }
            return Ok(());
        }
        let parts = &mut self.states[slot as usize];
        let n = parts.len;
        for k in 0..n {
            let (m, c) = parts.as_slice()[k];
            let inter = m & mask;
            if inter == 0 {
                continue;
            }
            let mut covered = c;
            over(&mut covered, paint);
            if inter == m {
                parts.as_mut_slice()[k].1 = covered;
            } else {
                parts.as_mut_slice()[k].0 = m & !mask;
                parts.push((inter, covered));
            }
        }
        if merge(parts) {
            let c = parts.as_slice()[0].1;
            self.set_uniform(d, i, c);
        }
        Ok(())
    }

    /// Note that pixel `i` of the base layer was given a state (see [`Layer::touched`]).
    #[inline]
    fn touch(&mut self, i: usize) {
        let touched = &mut self.layers[0].touched;
        if touched.len() <= self.base.len() {
            touched.push(i as u32);
        }
    }

    /// Make pixel `i` of layer `d` uniform with colour `c`, freeing its state.
    fn set_uniform(&mut self, d: usize, i: usize, c: [f32; 4]) {
        let layer = &mut self.layers[d];
        let slot = std::mem::replace(&mut layer.index[i], NONE);
        if slot != NONE {
            self.free.push(slot);
        }
        if d == 0 {
            self.base[i] = c;
        } else {
            layer.pixels[i] = c;
        }
    }

    /// Composite the top layer onto the one below with `opacity` and `mode`, per sample, and
    /// clear it.
    pub fn pop_layer(&mut self, opacity: f32, mode: BlendMode) -> Result<()> {
        assert!(self.depth > 0, "pop_layer without push_layer");
        let top = self.depth;
        self.depth -= 1;
        let below = self.depth;
        let Some(dirty) = self.layers[top].dirty.take() else {
            return Ok(());
        };
        if dirty.y0 >= dirty.y1 {
            return Ok(());
        }
        self.ensure_pixels(below)?;
        if let Some(d) = &mut self.layers[below].dirty {
            d.union(dirty);
        }
        let w = self.width as usize;
        let full = self.full;
        let mut src_parts: Parts = Vec::new();
        let mut dst_parts: Parts = Vec::new();
        let mut out: Parts = Vec::new();
        for y in dirty.y0..dirty.y1 {
            for x in dirty.x0..dirty.x1 {
                let i = y as usize * w + x as usize;
                let src_slot = self.layers[top].index.get(i).copied().unwrap_or(NONE);
                let src_pixel = std::mem::replace(&mut self.layers[top].pixels[i], [0.0; 4]);
                if src_slot != NONE {
                    self.layers[top].index[i] = NONE;
                    self.free.push(src_slot);
                }
                let dst_slot = self.layers[below].index.get(i).copied().unwrap_or(NONE);
                if src_slot == NONE {
                    let src = src_pixel.map(|v| v * opacity);
                    if src[3] == 0.0 && src[..3].iter().all(|&v| v == 0.0) {
                        continue;
                    }
                    if dst_slot == NONE {
                        let dst = if below == 0 {
                            &mut self.base[i]
                        } else {
                            &mut self.layers[below].pixels[i]
                        };
                        blend(dst, src, mode);
                        continue;
                    }
                    src_parts.clear();
                    src_parts.push((full, src));
                } else {
                    src_parts.clear();
                    src_parts.extend(
                        self.states[src_slot as usize]
                            .as_slice()
                            .iter()
                            .map(|&(m, c)| (m, c.map(|v| v * opacity))),
                    );
                }
                dst_parts.clear();
                if dst_slot == NONE {
                    let dst = if below == 0 {
                        self.base[i]
                    } else {
                        self.layers[below].pixels[i]
                    };
                    dst_parts.push((full, dst));
                } else {
                    dst_parts.extend_from_slice(self.states[dst_slot as usize].as_slice());
                }
                out.clear();
                for &(dm, dc) in &dst_parts {
                    for &(sm, sc) in &src_parts {
                        let inter = dm & sm;
                        if inter != 0 {
                            let mut c = dc;
                            blend(&mut c, sc, mode);
                            out.push((inter, c));
                        }
                    }
                }
                if merge(&mut out) {
                    self.set_uniform(below, i, out[0].1);
                } else if dst_slot == NONE {
                    self.ensure(below)?;
                    let s = self.new_state(&out)?;
                    self.layers[below].index[i] = s;
                    if below == 0 {
                        self.touch(i);
                    }
                } else {
                    let s = &mut self.states[dst_slot as usize];
                    s.set(&out);
                }
            }
        }
        Ok(())
    }

    /// Multiply the group layer below the top one by the top layer's mask values, per
    /// sample (zero where the mask content drew nothing), and drop the top layer: see
    /// [`crate::Mask`].
    pub fn pop_mask(&mut self, kind: MaskKind) -> Result<()> {
        assert!(self.depth > 1, "pop_mask without a group and a mask layer");
        let top = self.depth;
        self.depth -= 1;
        let group = self.depth;
        let mask_dirty = self.layers[top].dirty.take();
        let w = self.width as usize;
        let full = self.full;
        let (mut mask_parts, mut group_parts, mut out): (Parts, Parts, Parts) = Default::default();
        if let Some(gd) = self.layers[group].dirty.filter(|d| d.y0 < d.y1) {
            for i in (gd.y0..gd.y1)
                .flat_map(|y| (gd.x0..gd.x1).map(move |x| y as usize * w + x as usize))
            {
                let m_slot = self.layers[top].index.get(i).copied().unwrap_or(NONE);
                let m_pixel = self.layers[top].pixels.get(i).copied().unwrap_or_default();
                let g_slot = self.layers[group].index.get(i).copied().unwrap_or(NONE);
                if m_slot == NONE && g_slot == NONE {
                    let v = mask_value(m_pixel, kind);
                    let g = &mut self.layers[group].pixels[i];
                    *g = g.map(|c| c * v);
                    continue;
                }
                mask_parts.clear();
                match m_slot {
                    NONE => mask_parts.push((full, m_pixel)),
                    s => mask_parts.extend_from_slice(self.states[s as usize].as_slice()),
                }
                group_parts.clear();
                match g_slot {
                    NONE => group_parts.push((full, self.layers[group].pixels[i])),
                    s => group_parts.extend_from_slice(self.states[s as usize].as_slice()),
                }
                out.clear();
                for &(gm, gc) in &group_parts {
                    for &(mm, mc) in &mask_parts {
                        if gm & mm != 0 {
                            let v = mask_value(mc, kind);
                            out.push((gm & mm, gc.map(|c| c * v)));
                        }
                    }
                }
                if merge(&mut out) {
                    self.set_uniform(group, i, out[0].1);
                } else if g_slot == NONE {
                    self.ensure(group)?;
                    let s = self.new_state(&out)?;
                    self.layers[group].index[i] = s;
                } else {
                    let s = &mut self.states[g_slot as usize];
                    s.set(&out);
                }
            }
        }
        // Empty the mask layer for its next use.
        if let Some(md) = mask_dirty.filter(|d| d.y0 < d.y1) {
            for i in (md.y0..md.y1)
                .flat_map(|y| (md.x0..md.x1).map(move |x| y as usize * w + x as usize))
            {
                self.layers[top].pixels[i] = [0.0; 4];
                if let Some(slot) = self.layers[top].index.get_mut(i) {
                    if *slot != NONE {
                        self.free.push(std::mem::replace(slot, NONE));
                    }
                }
            }
        }
        Ok(())
    }

    /// Close open layers, write the mean of every pixel's samples into the band and encode
    /// it as sRGB.
    pub fn finish(mut self) -> Result<()> {
        while self.depth > 0 {
            self.pop_layer(1.0, BlendMode::Normal)?;
        }
        let count = self.count as f64;
        // Every pixel with a state was touched (one touched twice gets the same mean
        // twice), unless the list outgrew the band: then every pixel is visited.
        let layer = &self.layers[0];
        if layer.touched.len() <= self.base.len() {
            for &i in &layer.touched {
                let slot = layer.index[i as usize];
                if slot != NONE {
                    self.base[i as usize] = mean(self.states[slot as usize].as_slice(), count);
                }
            }
        } else {
            for (i, &slot) in layer.index.iter().enumerate() {
                if slot != NONE {
                    self.base[i] = mean(self.states[slot as usize].as_slice(), count);
                }
            }
        }
        if self.space == ColorSpace::Linear {
            for p in self.base.iter_mut() {
                *p = linear_to_srgb_premultiplied(*p);
            }
        }
        Ok(())
    }
}

/// Merge parts of bit-identical colour; whether one part is left (the pixel is uniform).
fn merge(parts: &mut impl PartsMut) -> bool {
    let mut k = 0;
    while k < parts.parts().len() {
        let mut j = k + 1;
        while j < parts.parts().len() {
            let p = parts.parts();
            if p[j].1 == p[k].1 {
                p[k].0 |= p[j].0;
                parts.swap_remove_part(j);
            } else {
                j += 1;
            }
        }
        k += 1;
    }
    parts.parts().len() == 1
}

/// The mean of the samples: `Σ |mask| · colour / count`, in f64.
fn mean(parts: &[Part], count: f64) -> [f32; 4] {
    let mut sum = [0.0f64; 4];
    for &(m, c) in parts {
        let k = m.count_ones() as f64;
        for i in 0..4 {
            sum[i] += k * c[i] as f64;
        }
    }
    sum.map(|v| (v / count) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
    const HALF_BLUE: [f32; 4] = [0.0, 0.0, 0.5, 0.5];

    fn band(f: impl FnOnce(&mut SampleCompositor<'_>)) -> Vec<[f32; 4]> {
        let budget = Budget::unlimited();
        let mut px = vec![[1.0f32; 4]; 4];
        let mut pool = SamplePool::default();
        let mut c = SampleCompositor::new(
            &mut px,
            4,
            0..1,
            ColorSpace::Srgb,
            0xffff,
            16,
            &budget,
            &mut pool,
        );
        f(&mut c);
        c.finish().unwrap();
        px
    }

    /// A part list keeps its parts in the order a `Vec` does under the same edits (the
    /// mean sums them in that order), through the move to the heap and back.
    #[test]
    fn part_lists_keep_the_order_of_a_vec() {
        let mut seed = 0x5eed_u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as usize
        };
        let (mut list, mut vec) = (PartList::default(), Parts::new());
        for step in 0..2000 {
            let part = (step as u64, [step as f32; 4]);
            match next() % 7 {
                0 if !vec.is_empty() => {
                    let j = next() % vec.len();
                    list.swap_remove_part(j);
                    vec.swap_remove(j);
                }
                1 if step % 50 == 0 => {
                    list.set(&vec[..vec.len() / 2]);
                    vec.truncate(vec.len() / 2);
                }
                _ if vec.len() < 9 => {
                    list.push(part);
                    vec.push(part);
                }
                _ => {}
            }
            assert_eq!(list.as_slice(), &vec[..], "step {step}");
        }
    }

    /// A pixel given a state again and again (each time made uniform by an opaque span)
    /// overflows the list of touched pixels; its mean is still taken.
    #[test]
    fn pixels_touched_more_often_than_the_band_has_pixels_are_resolved() {
        let px = band(|c| {
            for _ in 0..10 {
                c.fragment(0, 3, 0x00ff, HALF_BLUE).unwrap();
                c.span(0, 0, 4, RED).unwrap();
            }
            c.fragment(0, 3, 0xff00, [1.0; 4]).unwrap();
        });
        assert_eq!(px[3], [1.0, 0.5, 0.5, 1.0]);
        assert_eq!(px[0], RED);
    }

    #[test]
    fn complementary_fragments_leave_their_colour_exactly() {
        let px = band(|c| {
            c.fragment(0, 1, 0x00ff, RED).unwrap();
            c.fragment(0, 1, 0xff00, RED).unwrap();
        });
        assert_eq!(px[1], RED);
        assert_eq!(px[0], [1.0; 4]);
    }

    #[test]
    fn overlapping_fragments_composite_per_sample() {
        // Two half-covering fragments on the same 8 samples: 8 samples red then blue, 8 white.
        let px = band(|c| {
            c.fragment(0, 0, 0x00ff, RED).unwrap();
            c.fragment(0, 0, 0x00ff, HALF_BLUE).unwrap();
        });
        let mut s = RED;
        over(&mut s, HALF_BLUE);
        let want: Vec<f32> = (0..4).map(|i| (s[i] + 1.0) / 2.0).collect();
        for i in 0..4 {
            assert!((px[0][i] - want[i]).abs() < 1e-6, "{:?}", px[0]);
        }
    }

    #[test]
    fn layers_composite_per_sample() {
        // A layer of two complementary opaque halves at opacity ½ over white: ½ red + ½ white
        // everywhere, no seam.
        let px = band(|c| {
            c.push_layer();
            c.fragment(0, 2, 0x0f0f, RED).unwrap();
            c.fragment(0, 2, 0xf0f0, RED).unwrap();
            c.pop_layer(0.5, BlendMode::Normal).unwrap();
        });
        assert_eq!(px[2], [1.0, 0.5, 0.5, 1.0]);
        let px = band(|c| {
            c.push_layer();
            c.fragment(0, 2, 0x0f0f, RED).unwrap();
            c.pop_layer(0.5, BlendMode::Normal).unwrap();
        });
        assert_eq!(px[2], [1.0, 0.75, 0.75, 1.0]);
    }
}
