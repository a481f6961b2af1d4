//! Strokes: dashing only the runs that can reach the canvas gives the same coverage on the
//! canvas as dashing the whole path, and stays bounded for paths that run far off it.

use glam::DVec2;
use prefilter::engine::ExactEngine;
use prefilter::pipeline::coverage_map;
use prefilter::stroke_outline;
use prefilter::{FillRule, Path, StrokeStyle};
use prefilter::{LineCap, LineJoin};

const W: u32 = 64;
const H: u32 = 48;

fn coverage(outline: &Path) -> Vec<f64> {
    coverage_map(
        &mut ExactEngine::new(),
        outline,
        FillRule::NonZero,
        W,
        H,
        1e-3,
    )
}

fn dashed(cap: LineCap) -> StrokeStyle {
    StrokeStyle {
        width: 3.0,
        cap,
        join: LineJoin::Miter,
        dashes: vec![7.0, 3.5, 1.0, 3.5].into(),
        dash_offset: 2.25,
        ..StrokeStyle::default()
    }
}

/// Paths that leave the canvas and come back, with lines and curves.
fn paths() -> Vec<Path> {
    let mut a = Path::new();
    a.move_to(-40.0, 10.0)
        .line_to(200.0, 30.0)
        .line_to(30.0, -80.0)
        .cubic_to(90.0, 40.0, -30.0, 60.0, 20.0, 40.0)
        .close();
    let mut b = Path::new();
    b.move_to(5.0, 5.0)
        .quad_to(400.0, 20.0, 50.0, 40.0)
        .line_to(10.0, 44.0);
    let mut c = Path::new();
    c.move_to(10.0, 10.0)
        .line_to(50.0, 10.0)
        .line_to(50.0, 35.0)
        .close();
    vec![a, b, c]
}

#[test]
fn dashing_visible_runs_matches_dashing_everything() {
    let visible = Some((DVec2::ZERO, DVec2::new(W as f64, H as f64)));
    for (i, path) in paths().iter().enumerate() {
        for cap in [LineCap::Butt, LineCap::Square, LineCap::Round] {
            let style = dashed(cap);
            let whole = coverage(&stroke_outline(path, &style, 1e-4, None));
            let runs = coverage(&stroke_outline(path, &style, 1e-4, visible));
            let worst = whole
                .iter()
                .zip(&runs)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-3, "path {i}, {cap:?}: pixels differ by {worst}");
            assert!(whole.iter().sum::<f64>() > 10.0, "path {i} draws something");
        }
    }
}

#[test]
fn a_dashed_line_to_1e120_is_cheap() {
    let mut path = Path::new();
    path.move_to(10.0, 10.0).line_to(1e120, 20.0);
    let style = dashed(LineCap::Butt);
    let visible = Some((DVec2::ZERO, DVec2::new(W as f64, H as f64)));
    let outline = stroke_outline(&path, &style, 1e-3, visible);
    // Only the dashes that reach the grown canvas: a few dozen contours, not 1e119.
    let contours = outline
        .elements()
        .iter()
        .filter(|e| matches!(e, prefilter::PathEl::MoveTo(_)))
        .count();
    assert!((2..200).contains(&contours), "{contours} contours");
    let cov = coverage(&outline);
    assert!(cov.iter().sum::<f64>() > 20.0);
}
