//! `ssaa:N:FILTER[:PATTERN]`: true supersampling of the composited scene, the ground truth
//! for whole scenes. `N` is per side, as in `supersample:N` (N×N samples per pixel, the
//! supersample engine's patterns at that `N`).
//!
//! For every sample offset `s` of the pattern's one-pixel tile, the whole display list is
//! composited at the points `p + s` of every pixel `p` (one sample per pixel: each item is a
//! set of spans, composited with the one source-over, group layers included); the sample
//! image is then added into the pixels whose filter support holds each sample, weighted by
//! `w(p + s − c)` (c the pixel centre) and normalised per pixel over the samples on the
//! canvas, as the supersample engine weighs them. Nothing is shared between samples but the
//! flattened segments, so its cost is `N²` point renders.
//!
//! Memory is bounded band by band: a band of 16 rows holds its sample image (with the
//! filter's reach above and below) and its f64 sums, charged to the render budget while the
//! band is worked on.

use super::masks::SampleSet;
use super::{parse_n, prepare, SceneRenderer, Scratch, BAND_ROWS};
use crate::budget::Budget;
use crate::composite::linear_to_srgb_premultiplied;
use crate::composite::Image;
use crate::engine::{Filter, Pattern};
use crate::pipeline::RenderOptions;
use crate::scene::Scene;
use crate::{ColorSpace, Error, Result};
use std::sync::Arc;

/// The largest `N` (per side) accepted: 64 × 64 = 4096 samples per pixel.
pub const MAX_N: u32 = 64;

/// Supersampling of the whole scene.
#[derive(Clone, Debug)]
pub(crate) struct Ssaa {
    n: u32,
    filter: Filter,
    pattern: Pattern,
    points: Vec<[f64; 2]>,
}

impl Ssaa {
    /// `N:FILTER[:PATTERN]`, the arguments after `ssaa:`.
    pub fn from_args(args: &[&str]) -> Result<Ssaa> {
        let (n, filter, pattern) = match *args {
            [n, f] => (n, f, None),
            [n, f, p] => (n, f, Some(p)),
            _ => {
                return Err(Error::Method(format!(
                    "`ssaa:{}`: expected ssaa:N:FILTER[:PATTERN]",
                    args.join(":")
                )))
            }
        };
        let n = parse_n("ssaa", n)?;
        if !(1..=MAX_N).contains(&n) {
            return Err(Error::Method(format!(
                "ssaa: N must be between 1 and {MAX_N} (samples per pixel side), not {n}"
            )));
        }
        let filter: Filter = filter.parse()?;
        let pattern: Pattern = pattern.map_or(Ok(Pattern::default()), str::parse)?;
        if pattern.tile(n) != 1 {
            return Err(Error::Method(format!(
                "ssaa:{n}:{filter}:{pattern}: the {pattern} pattern repeats every 2 pixels at \
                 odd N; use an even N"
            )));
        }
        Ok(Ssaa {
            n,
            filter,
            pattern,
            points: pattern.points(n),
        })
    }
}

impl SceneRenderer for Ssaa {
    fn spec(&self) -> String {
        match self.pattern {
            Pattern::Stratified => format!("ssaa:{}:{}", self.n, self.filter),
            p => format!("ssaa:{}:{}:{p}", self.n, self.filter),
        }
    }

    fn filter(&self) -> Filter {
        self.filter
    }

    fn render(&self, scene: &Scene, options: &RenderOptions) -> Result<Image> {
        use rayon::prelude::*;
        let budget = Arc::new(Budget::new(options.max_memory));
        let prepared = prepare(scene, options, &budget)?;
        let (w, h) = (prepared.width, prepared.height);
        budget.charge("the canvas", w as u64 * h as u64 * 16)?;
        let mut image = Image::new(w, h);
        let r = self.filter.radius();
        // Pixel offsets from an output pixel to the pixels whose samples its support can hold.
        let reach = (r + 0.5).ceil() as i64;
        let sets: Vec<SampleSet> = self
            .points
            .iter()
            .map(|&p| SampleSet::from_points(vec![p]))
            .collect();
        image
            .data
            .par_chunks_mut((BAND_ROWS * w) as usize)
            .enumerate()
            .try_for_each_init(Scratch::default, |scratch, (b, out)| -> Result<()> {
                let y0 = b as u32 * BAND_ROWS;
                let y1 = (y0 + BAND_ROWS).min(h);
                let e0 = (y0 as i64 - reach).max(0) as u32;
                let e1 = (y1 as i64 + reach).min(h as i64) as u32;
                let band_px = (y1 - y0) as usize * w as usize;
                let ext_px = (e1 - e0) as usize * w as usize;
                let _held = budget.hold(
                    "the sample image and sums of a band",
                    16 * ext_px as u64 + 40 * band_px as u64,
                )?;
                let mut sample = vec![[0.0f32; 4]; ext_px];
                let mut sum = vec![[0.0f64; 4]; band_px];
                let mut weight = vec![0.0f64; band_px];
                for (set, &[sx, sy]) in sets.iter().zip(&self.points) {
                    sample.fill([0.0; 4]);
                    // Blend in the render's space; encode only the filtered result.
                    prepared.composite(
                        set,
                        e0..e1,
                        &mut sample,
                        ColorSpace::Srgb,
                        &budget,
                        scratch,
                    )?;
                    for oy in -reach..=reach {
                        let wy = self.filter.weight_1d(oy as f64 + sy - 0.5);
                        for ox in -reach..=reach {
                            let wt = match wy {
                                Some(wy) => {
                                    wy * self.filter.weight_1d(ox as f64 + sx - 0.5).unwrap_or(0.0)
                                }
                                None => self
                                    .filter
                                    .weight(ox as f64 + sx - 0.5, oy as f64 + sy - 0.5),
                            };
                            if wt == 0.0 {
                                continue;
                            }
                            // Output pixel q takes the sample of pixel q + o.
                            for qy in y0..y1 {
                                let py = qy as i64 + oy;
                                if py < e0 as i64 || py >= e1 as i64 {
                                    continue;
                                }
                                let srow = (py as u32 - e0) as usize * w as usize;
                                let orow = (qy - y0) as usize * w as usize;
                                let qx0 = (-ox).max(0) as u32;
                                let qx1 = (w as i64 - ox).min(w as i64).max(0) as u32;
                                for qx in qx0..qx1 {
                                    let s = sample[srow + (qx as i64 + ox) as usize];
                                    let o = orow + qx as usize;
                                    for c in 0..4 {
                                        sum[o][c] += wt * s[c] as f64;
                                    }
                                    weight[o] += wt;
                                }
                            }
                        }
                    }
                }
                for ((px, s), &wt) in out.iter_mut().zip(&sum).zip(&weight) {
                    let v = s.map(|v| if wt > 0.0 { (v / wt) as f32 } else { 0.0 });
                    let a = v[3].clamp(0.0, 1.0);
                    let p = [
                        v[0].clamp(0.0, a),
                        v[1].clamp(0.0, a),
                        v[2].clamp(0.0, a),
                        a,
                    ];
                    *px = match options.color_space {
                        ColorSpace::Linear => linear_to_srgb_premultiplied(p),
                        ColorSpace::Srgb => p,
                    };
                }
                Ok(())
            })?;
        Ok(image)
    }
}
