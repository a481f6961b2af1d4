//! Entry points for the fuzz targets in `fuzz/` and for their regression test
//! (`tests/fuzz_regressions.rs`): each takes arbitrary bytes, runs a part of the pipeline, and
//! panics if an invariant breaks (a value outside [0, 1] or not finite). Errors for bad
//! input are fine; panics, hangs and unbounded allocations are what the fuzzers look for.

use crate::engine::ExactEngine;
use crate::geometry::Path;
use crate::pipeline::{coverage_map, render_with_engine, RenderOptions};
use crate::pixmap::{Pixmap, Rasterizer};
use crate::scene::{Color, FillRule};
use glam::{DAffine2, DVec2};

/// Reads numbers of every magnitude, and NaN and infinities, from the input bytes.
struct Reader<'a> {
    data: &'a [u8],
}

impl Reader<'_> {
    fn byte(&mut self) -> Option<u8> {
        let (&b, rest) = self.data.split_first()?;
        self.data = rest;
        Some(b)
    }

    /// A coordinate: mostly on-canvas values, sometimes tiny, huge or not finite.
    fn number(&mut self) -> Option<f64> {
        let class = self.byte()?;
        let raw = i16::from_le_bytes([self.byte()?, self.byte()?]) as f64 / 512.0;
        Some(match class % 16 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => raw * 1e-6,
            4 => raw * 1e6,
            5 => raw * 1e15,
            6 => raw * 3e37,
            7 => 16.0 + raw * 1e-9,
            _ => 16.0 + raw,
        })
    }

    fn point(&mut self) -> Option<DVec2> {
        Some(DVec2::new(self.number()?, self.number()?))
    }
}

/// A path, transform and fill rule decoded from `data`, filled on a 32 × 32 canvas through
/// [`coverage_map`] and through the [`Rasterizer`].
pub fn path_api(data: &[u8]) {
    let mut r = Reader { data };
    let Some(head) = r.byte() else { return };
    let rule = if head & 1 == 0 {
        FillRule::NonZero
    } else {
        FillRule::EvenOdd
    };
    let transform = if head & 2 == 0 {
        DAffine2::IDENTITY
    } else {
        let mut m = [0.0; 6];
        for v in &mut m {
            *v = r.number().unwrap_or(1.0);
        }
        DAffine2::from_cols_array(&m)
    };
    let mut path = Path::new();
    while let Some(op) = r.byte() {
        let ok = match op % 5 {
            0 => r.point().map(|p| path.move_to(p.x, p.y)).is_some(),
            1 => r.point().map(|p| path.line_to(p.x, p.y)).is_some(),
            2 => (|| {
                let (c, p) = (r.point()?, r.point()?);
                path.quad_to(c.x, c.y, p.x, p.y);
                Some(())
            })()
            .is_some(),
            3 => (|| {
                let (c1, c2, p) = (r.point()?, r.point()?, r.point()?);
                path.cubic_to(c1.x, c1.y, c2.x, c2.y, p.x, p.y);
                Some(())
            })()
            .is_some(),
            _ => {
                path.close();
                true
            }
        };
        if !ok {
            break;
        }
    }
    let device = path.transformed(&transform);
    if device.is_finite() {
        let coverage = coverage_map(&mut ExactEngine::new(), &device, rule, 32, 32, 1.0 / 64.0);
        for v in coverage {
            assert!((0.0..=1.0).contains(&v), "coverage {v} outside [0, 1]");
        }
    }
    let mut pixmap = Pixmap::new(32, 32).expect("small pixmap");
    let color = Color::rgba(0.2, 0.4, 0.6, 0.8);
    Rasterizer::new().fill_path(&mut pixmap.as_mut(), &path, color, rule, transform);
}

/// `data` as an SVG document: parsed, and when it parses, rendered 48 px wide with the exact
/// engine.
#[cfg(feature = "svg")]
pub fn svg_input(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(doc) = crate::svg::parse(text) else {
        return;
    };
    let options = RenderOptions {
        width: Some(48),
        tolerance: 1.0 / 64.0,
        ..RenderOptions::default()
    };
    if let Ok(image) = render_with_engine(&doc.scene, &mut ExactEngine::new(), &options) {
        for p in &image.data {
            for v in p {
                assert!((0.0..=1.0).contains(v), "pixel value {v} outside [0, 1]");
            }
        }
    }
}
