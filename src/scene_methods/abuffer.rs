//! `abuffer:N:PATTERN`: Carpenter's A-buffer (1984). Every item's partial pixels carry a
//! coverage mask of `N` samples ([`super::masks`]); the masks are resolved per sample in
//! paint order, group layers included ([`super::resolve`]); the pixel is the mean of its
//! samples' composited colours. Interior spans composite as spans, and only pixels where
//! two or more items are partial hold more than two colours.
//!
//! Its value is `ssaa` with the same samples and the box filter: the composited colour at
//! each sample, averaged. For a single item it is the supersample engine's count of inside
//! samples over `N` (same points, same winding, same tie rule), for the patterns whose
//! samples lie strictly inside the pixel.

use super::masks::SampleSet;
use super::{parse_n, prepare, SceneRenderer, Scratch, BAND_ROWS};
use crate::budget::Budget;
use crate::composite::Image;
use crate::engine::{Filter, Pattern};
use crate::pipeline::RenderOptions;
use crate::scene::Scene;
use crate::{Error, Result};
use std::sync::Arc;

/// The A-buffer with a pattern's samples.
#[derive(Clone, Debug)]
pub(crate) struct ABuffer {
    n: u32,
    pattern: Pattern,
    set: SampleSet,
}

impl ABuffer {
    /// `N:PATTERN`, the arguments after `abuffer:`.
    pub fn from_args(args: &[&str]) -> Result<ABuffer> {
        let [n, pattern] = *args else {
            return Err(Error::Method(format!(
                "`abuffer:{}`: expected abuffer:N:PATTERN (N = 4, 8, 16, 32 or 64)",
                args.join(":")
            )));
        };
        let n = parse_n("abuffer", n)?;
        let pattern: Pattern = pattern.parse()?;
        let set = SampleSet::for_pattern(pattern, n, &format!("abuffer:{n}:{pattern}"))?;
        Ok(ABuffer { n, pattern, set })
    }
}

impl SceneRenderer for ABuffer {
    fn spec(&self) -> String {
        format!("abuffer:{}:{}", self.n, self.pattern)
    }

    fn filter(&self) -> Filter {
        Filter::Box
    }

    fn render(&self, scene: &Scene, options: &RenderOptions) -> Result<Image> {
        use rayon::prelude::*;
        let budget = Arc::new(Budget::new(options.max_memory));
        let prepared = prepare(scene, options, &budget)?;
        let (w, h) = (prepared.width, prepared.height);
        budget.charge("the canvas", w as u64 * h as u64 * 16)?;
        let mut image = Image::new(w, h);
        image
            .data
            .par_chunks_mut((BAND_ROWS * w) as usize)
            .enumerate()
            .try_for_each_init(Scratch::default, |scratch, (b, base)| {
                let y0 = b as u32 * BAND_ROWS;
                let rows = y0..(y0 + BAND_ROWS).min(h);
                prepared.composite(&self.set, rows, base, options.color_space, &budget, scratch)
            })?;
        Ok(image)
    }
}
