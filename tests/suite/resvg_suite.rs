//! The 150 resvg tests in `../shared/fixtures/resvg`: each renders at its reference PNG's width
//! with the exact engine and is compared with that PNG (resvg/tiny-skia, 16-sample coverage).
//!
//! Tolerance: at most 0.5% of pixels may differ by more than 64/255 in some premultiplied
//! channel. Antialiasing differences between exact area coverage and tiny-skia's 4×4
//! supersampling stay far below 64/255 at almost every edge pixel; wrong geometry (a missing
//! shape, a wrong fill rule, a misplaced transform, a wrong colour) fails by a wide margin.

use crate::common;

use prefilter::pipeline::render_with_engine;
use prefilter::{ExactEngine, RenderOptions};

const THRESHOLD: f32 = 64.0 / 255.0;
const MAX_SHARE_OFF: f64 = 0.005;

/// Tests that do not meet the tolerance, with the reason. Each must still fail it, so the
/// list stays honest.
const KNOWN_DIFFERENCES: &[(&str, &str)] = &[(
    "tests/shapes/rect/vw-and-vh-values.svg",
    "vw/vh units are drawn as CSS Values 3 defines them; resvg does not support them and its \
     reference image is empty",
)];

#[test]
fn resvg_suite_matches_reference_pngs() {
    let Some(dir) = common::shared_fixtures("resvg") else {
        return;
    };
    let files = common::svg_files(&dir);
    assert!(
        files.len() >= 150,
        "expected 150 resvg tests, found {}",
        files.len()
    );
    let mut engine = ExactEngine::new();
    let mut failures = Vec::new();
    let mut worst = (0.0f64, String::new());
    for svg in &files {
        let name = svg.strip_prefix(&dir).unwrap().display().to_string();
        let png = svg.with_extension("png");
        let (w, h, expected) = common::load_png_premultiplied(&png);
        let doc = match prefilter::svg::load(svg) {
            Ok(d) => d,
            Err(e) => {
                failures.push(format!("{name}: parse error: {e}"));
                continue;
            }
        };
        let options = RenderOptions {
            width: Some(w),
            ..RenderOptions::default()
        };
        let image = render_with_engine(&doc.scene, &mut engine, &options).unwrap();
        assert_eq!((image.width, image.height), (w, h), "{name}: canvas size");
        let share = common::share_of_pixels_off(&image.data, &expected, THRESHOLD);
        if share > worst.0 && !KNOWN_DIFFERENCES.iter().any(|k| k.0 == name) {
            worst = (share, name.clone());
        }
        let known = KNOWN_DIFFERENCES.iter().find(|k| k.0 == name);
        match (share > MAX_SHARE_OFF, known) {
            (true, None) => failures.push(format!("{name}: {:.3}% of pixels off", share * 100.0)),
            (false, Some((_, why))) => failures.push(format!(
                "{name}: listed as a known difference ({why}) but passes"
            )),
            _ => {}
        }
    }
    eprintln!(
        "{} resvg tests; worst agreement outside the known list: {:.3}% of pixels off ({})",
        files.len(),
        worst.0 * 100.0,
        worst.1
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// tiny-skia filling our own outlines, against the exact engine, over the whole suite: the
/// difference is rasterising alone (tiny-skia's 4×4 supersampling against exact areas).
/// Measured (2026-12-12): mean colour RMS in linear light 1.35e-3, worst 5.4e-3; at most
/// 0.001% of a test's pixels off by more than 64/255. Bounds with margin: RMS ≤ 0.01 per
/// test and at most 0.1% of pixels off.
#[test]
fn tiny_skia_distance_from_exact_is_bounded() {
    let Some(dir) = common::shared_fixtures("resvg") else {
        return;
    };
    let mut engine = ExactEngine::new();
    let (mut worst_rms, mut worst_share) = ((0.0f64, String::new()), (0.0f64, String::new()));
    let mut sum_rms = 0.0;
    let files = common::svg_files(&dir);
    for svg in &files {
        let name = svg.strip_prefix(&dir).unwrap().display().to_string();
        let (w, _, _) = common::load_png_premultiplied(&svg.with_extension("png"));
        let doc = prefilter::svg::load(svg).unwrap();
        let options = RenderOptions {
            width: Some(w),
            ..RenderOptions::default()
        };
        let exact = render_with_engine(&doc.scene, &mut engine, &options).unwrap();
        let skia = prefilter::reference::render_tiny_skia(&doc.scene, &options).unwrap();
        let errors = prefilter::metrics::compare_linear(&skia, &exact);
        let share = common::share_of_pixels_off(&skia.data, &exact.data, THRESHOLD);
        sum_rms += errors.rms;
        if errors.rms > worst_rms.0 {
            worst_rms = (errors.rms, name.clone());
        }
        if share > worst_share.0 {
            worst_share = (share, name.clone());
        }
        assert!(errors.rms <= 0.01, "{name}: colour RMS {}", errors.rms);
        assert!(
            share <= 0.001,
            "{name}: {:.3}% of pixels off",
            share * 100.0
        );
    }
    eprintln!(
        "tiny-skia vs exact over {} tests: mean colour RMS {:.2e}, worst {:.2e} ({}); worst share \
         off by > 64/255 {:.3}% ({})",
        files.len(),
        sum_rms / files.len() as f64,
        worst_rms.0,
        worst_rms.1,
        worst_share.0 * 100.0,
        worst_share.1
    );
}
