//! The aliased baseline: each pixel is 1 exactly where the winding number at its centre
//! satisfies the fill rule, against a winding count written here from the path's vertices.

use prefilter::engine::PointEngine;
use prefilter::pipeline::coverage_map;
use prefilter::{FillRule, Path};
use proptest::prelude::*;

/// Whether `(x, y)` lies within 1e-9 px of an edge, where the sample's side is a tie.
fn on_an_edge(contours: &[Vec<(f64, f64)>], x: f64, y: f64) -> bool {
    contours.iter().any(|c| {
        (0..c.len()).any(|i| {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let t = (((x - a.0) * dx + (y - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            let (px, py) = (a.0 + t * dx - x, a.1 + t * dy - y);
            px * px + py * py < 1e-18
        })
    })
}

/// Winding number of `(x, y)` with respect to closed polygons (y down, counting upward
/// crossings of the ray to the right with the half-open rule).
fn winding(contours: &[Vec<(f64, f64)>], x: f64, y: f64) -> i32 {
    let mut w = 0;
    for c in contours {
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            if (a.1 <= y) != (b.1 <= y) {
                let xc = a.0 + (y - a.1) / (b.1 - a.1) * (b.0 - a.0);
                if xc > x {
                    w += if b.1 > a.1 { 1 } else { -1 };
                }
            }
        }
    }
    w
}

fn contour() -> impl Strategy<Value = Vec<(f64, f64)>> {
    // Vertices on a 1/8 px grid offset from the pixel centres by 1/16, so no centre lies on
    // an edge's end point.
    prop::collection::vec((-16i32..160, -16i32..160), 3..10).prop_map(|v| {
        v.into_iter()
            .map(|(x, y)| (x as f64 / 8.0 + 1.0 / 16.0, y as f64 / 8.0 + 1.0 / 16.0))
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]
    #[test]
    fn point_samples_follow_the_winding_at_pixel_centres(
        contours in prop::collection::vec(contour(), 1..3),
        even_odd in any::<bool>(),
    ) {
        let rule = if even_odd { FillRule::EvenOdd } else { FillRule::NonZero };
        let mut path = Path::new();
        for c in &contours {
            path.move_to(c[0].0, c[0].1);
            for &(x, y) in &c[1..] {
                path.line_to(x, y);
            }
            path.close();
        }
        let (w, h) = (18, 18);
        let cov = coverage_map(&mut PointEngine::default(), &path, rule, w, h, 1e-3);
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                if on_an_edge(&contours, cx, cy) {
                    continue;
                }
                let inside = rule.inside(winding(&contours, cx, cy));
                let want = if inside { 1.0 } else { 0.0 };
                prop_assert_eq!(cov[(y * w + x) as usize], want, "pixel ({}, {})", x, y);
            }
        }
    }
}
