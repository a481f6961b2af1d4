//! `pattern` paint servers: each feature against resvg (an independent parser and renderer)
//! under the resvg-suite tolerance, every method drawing them, fine tiles against
//! supersampling, and hostile patterns against the time and memory limits.
#![cfg(feature = "svg")]

use crate::common;
use crate::support::run;

use prefilter::pipeline::render_with_engine;
use prefilter::reference::render_resvg;
use prefilter::{ExactEngine, Image, RenderOptions};

/// The resvg-suite tolerance (as `silent.rs`): at most 0.5% of pixels off by 64/255.
const THRESHOLD: f32 = 64.0 / 255.0;
const MAX_SHARE_OFF: f64 = 0.005;

fn fixture(name: &str) -> String {
    let path = common::project_fixture(&format!("patterns/{name}"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn exact(scene: &prefilter::Scene) -> Image {
    render_with_engine(scene, &mut ExactEngine::new(), &RenderOptions::default()).unwrap()
}

/// Our exact render of fixture `name` against resvg's: the share of pixels off by
/// [`THRESHOLD`], also printed with the share off by 3/255. resvg's picture must change
/// when the patterns are taken away (so the patterns are what agrees), and the reader
/// must report nothing but `reported`.
fn against_resvg(name: &str, reported: &[&str]) -> f64 {
    let text = fixture(name);
    let doc = prefilter::svg::parse(&text).unwrap();
    assert_eq!(doc.unsupported, reported, "{name}");
    let options = RenderOptions::default();
    let ours = exact(&doc.scene);
    let theirs = render_resvg(&text, &doc.scene, &options).unwrap();
    let coarse = common::share_of_pixels_off(&ours.data, &theirs.data, THRESHOLD);
    let fine = common::share_of_pixels_off(&ours.data, &theirs.data, 3.0 / 255.0);
    eprintln!(
        "{name:<20} {:.3}% of pixels off by 64/255, {:.3}% by 3/255",
        coarse * 100.0,
        fine * 100.0
    );
    let without = text.replace("url(#", "url(#none-");
    let bare = prefilter::svg::parse(&without).unwrap();
    let plain = render_resvg(&without, &bare.scene, &options).unwrap();
    let matters = common::share_of_pixels_off(&theirs.data, &plain.data, THRESHOLD);
    assert!(matters > 0.05, "{name}: the patterns change only {matters}");
    assert!(coarse <= MAX_SHARE_OFF, "{name}: {coarse}");
    coarse
}

#[test]
fn user_space_tiles_match_resvg() {
    against_resvg("basic.svg", &[]);
}

#[test]
fn bounding_box_units_match_resvg() {
    against_resvg("bbox-units.svg", &[]);
}

#[test]
fn content_units_match_resvg() {
    against_resvg("content-units.svg", &[]);
}

#[test]
fn pattern_transform_matches_resvg() {
    against_resvg("transform.svg", &[]);
}

#[test]
fn view_box_and_aspect_match_resvg() {
    against_resvg("viewbox.svg", &[]);
}

#[test]
fn overflow_is_hidden_as_resvg_hides_it() {
    against_resvg("overflow.svg", &[]);
}

#[test]
fn strokes_match_resvg() {
    against_resvg("stroke.svg", &[]);
}

#[test]
fn nested_patterns_match_resvg() {
    against_resvg("nested.svg", &[]);
}

#[test]
fn href_chains_match_resvg() {
    against_resvg("href.svg", &[]);
}

#[test]
fn paint_opacity_applies_to_the_whole_pattern() {
    against_resvg("opacity.svg", &[]);
}

#[test]
fn href_cycle_is_cut_and_reported() {
    against_resvg(
        "cycle.svg",
        &["a pattern href cycle (cut where it repeats)"],
    );
}

#[test]
fn css_transform_stands_for_pattern_transform() {
    let with = |attr: &str| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64">
              <pattern id="p" width="8" height="8" patternUnits="userSpaceOnUse" {attr}>
                <rect width="4" height="8" fill="black"/></pattern>
              <rect width="64" height="64" fill="url(#p)"/></svg>"#
        )
    };
    let css = exact(
        &prefilter::svg::parse(&with(r#"style="transform: rotate(30)""#))
            .unwrap()
            .scene,
    );
    let attr = exact(
        &prefilter::svg::parse(&with(r#"patternTransform="rotate(30)""#))
            .unwrap()
            .scene,
    );
    let none = exact(&prefilter::svg::parse(&with("")).unwrap().scene);
    assert!(common::max_channel_diff(&css, &attr) < 1e-5);
    assert!(common::max_channel_diff(&css, &none) > 0.5);
}

/// Every method draws every fixture: the scene methods agree with each other as
/// [`common::assert_scene_methods_agree`] asks, and each method's render is within the
/// resvg-suite tolerance of `ssaa:16:box` but for its own kind of error (point sampling
/// aliases, the cone filter is wider, per-item methods seam where tiles abut).
#[test]
fn every_method_draws_patterns() {
    for name in [
        "basic.svg",
        "transform.svg",
        "skew.svg",
        "overflow.svg",
        "stroke.svg",
        "nested.svg",
    ] {
        let doc = prefilter::svg::parse(&fixture(name)).unwrap();
        // Clipped copies (in the cells along a shape's edge, and the content items that
        // reach past their tile) composite as alpha with their neighbours in `exact-scene`
        // (see `svg::pattern`), past the 1.25/32 this asks where tiles meet the edge at an
        // angle (0.041 on transform.svg): only basic.svg, whose tiles meet the edge at right
        // angles, is held to it.
        if name == "basic.svg" {
            common::assert_scene_methods_agree(&doc.scene);
        }
        let truth = common::render_method(&doc.scene, "ssaa:16:box");
        for (method, allowed) in [
            ("exact", 0.01),
            ("exact-scene", 0.0),
            ("abuffer:16:rgss", 0.0),
            ("point", 0.12),
            ("cone", 0.12),
            // Clips as 8-bit masks: conflation only where a copy's clip and its edges meet.
            ("tiny-skia", 0.01),
        ] {
            let image = common::render_method(&doc.scene, method);
            let off = common::share_of_pixels_off(&image.data, &truth.data, THRESHOLD);
            eprintln!(
                "{name:<14} {method:<16} {:.3}% off ssaa:16:box",
                off * 100.0
            );
            assert!(off <= allowed, "{name} {method}: {off}");
        }
    }
}

/// The largest channel difference and mean absolute difference of two images.
fn differences(a: &Image, b: &Image) -> (f32, f64) {
    let max = common::max_channel_diff(a, b);
    let sum: f64 = a
        .data
        .iter()
        .zip(&b.data)
        .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs() as f64))
        .sum();
    (max, sum / (4 * a.data.len()) as f64)
}

/// Fine tiles in `name` (64 × 64) against 64 × 64 samples a pixel (`ssaa`: the scene
/// composited at every sample; `supersample` is a per-path engine and multiplies clip
/// coverages). The squares are axis-aligned and 16 samples wide, so the truth errs only
/// along the shape's edge. `exact-scene` resolves the unclipped copies of inner cells
/// exactly; in the cells along the edge, clipped copies composite as alpha with their
/// neighbours (the documented conflation). resvg renders the tile into a pixmap and
/// resamples it, shown beside. `inner` picks the pixels away from the edge.
fn fine_tiles(name: &str, inner: &dyn Fn(usize, usize) -> bool) {
    let text = fixture(name);
    let doc = prefilter::svg::parse(&text).unwrap();
    assert!(doc.unsupported.is_empty());
    let truth = common::render_method(&doc.scene, "ssaa:64:box");
    let ours = common::render_method(&doc.scene, "exact-scene");
    let resvg = render_resvg(&text, &doc.scene, &RenderOptions::default()).unwrap();
    let (max, mean) = differences(&ours, &truth);
    let (rmax, rmean) = differences(&resvg, &truth);
    let mut inside = 0.0f32;
    for y in 0..64 {
        for x in (0..64).filter(|&x| inner(x, y)) {
            let (p, q) = (ours.data[y * 64 + x], truth.data[y * 64 + x]);
            inside = (0..4).map(|c| (p[c] - q[c]).abs()).fold(inside, f32::max);
        }
    }
    eprintln!(
        "{name}: exact-scene vs ssaa:64:box: max {max:.4} (inside {inside:.5}), mean {mean:.5}"
    );
    eprintln!("{name}: resvg       vs ssaa:64:box: max {rmax:.4}, mean {rmean:.5}");
    assert!(inside <= 1.0 / 255.0, "{inside}");
    // Edge cells: up to 1 − (15/16)⁸ − ½ ≈ −0.1 where eight 1/16 px squares meet one
    // clipped pixel, alpha-composited instead of summed.
    assert!(max <= 0.1, "{max}");
    assert!(mean * 20.0 < rmean, "{mean} {rmean}");
}

#[test]
fn fine_tiles_are_box_filtered_exactly() {
    fine_tiles("fine.svg", &|x, y| {
        (4..60).contains(&x) && (4..60).contains(&y)
    });
    fine_tiles("fine-disc.svg", &|x, y| {
        let d = glam::DVec2::new(x as f64 + 0.5 - 32.2, y as f64 + 0.5 - 31.7).length();
        d < 28.3 - 2.0
    });
}

#[test]
fn tiles_too_fine_to_expand_draw_their_mean_colour() {
    // 0.1 px tiles over a 101 px disc: about 800,000 cells, past the expansion limit, so
    // the disc is filled with the tile's mean. The truth: the same pattern on a 16 × 16
    // px window (25,600 cells, expanded), supersampled.
    let text = fixture("fine-mean.svg");
    let doc = prefilter::svg::parse(&text).unwrap();
    assert!(doc.unsupported.is_empty());
    let shapes = doc.scene.shapes();
    assert_eq!(shapes.len(), 1, "one solid disc");
    let ours = common::render_method(&doc.scene, "exact-scene");
    let window = text.replace(
        r#"<circle cx="64" cy="64" r="50.5" fill="url(#p)"/>"#,
        r#"<rect x="40" y="40" width="16" height="16" fill="url(#p)"/>"#,
    );
    let window = prefilter::svg::parse(&window).unwrap();
    assert!(window.scene.shapes().len() > 10_000);
    let truth = common::render_method(&window.scene, "ssaa:64:box");
    let resvg = render_resvg(&text, &doc.scene, &RenderOptions::default()).unwrap();
    let (mut max, mut rmax) = (0.0f32, 0.0f32);
    for y in 40..56 {
        for x in 40..56 {
            let i = y * 128 + x;
            for c in 0..4 {
                max = max.max((ours.data[i][c] - truth.data[i][c]).abs());
                rmax = rmax.max((resvg.data[i][c] - truth.data[i][c]).abs());
            }
        }
    }
    eprintln!("mean colour vs ssaa:64:box on the window: max {max:.4}; resvg: max {rmax:.4}");
    // 10 × 10 whole periods fill each pixel: the mean is exact there, to the truth's own
    // error (1/64 per edge crossing, but these are all interior pixels) and 8-bit-free f32.
    assert!(max <= 2.0 / 255.0, "{max}");
}

#[test]
fn a_pattern_inside_its_own_content_paints_nothing_there() {
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="32" height="32">
        <pattern id="p" width="8" height="8" patternUnits="userSpaceOnUse">
          <rect width="4" height="4" fill="url(#p)" stroke="black"/></pattern>
        <rect width="32" height="32" fill="url(#p)"/></svg>"#;
    let doc = prefilter::svg::parse(text).unwrap();
    assert_eq!(
        doc.unsupported,
        vec!["a pattern painting inside its own content (drawn as none)"]
    );
    let image = exact(&doc.scene);
    let theirs = render_resvg(text, &doc.scene, &RenderOptions::default()).unwrap();
    assert!(common::share_of_pixels_off(&image.data, &theirs.data, THRESHOLD) <= MAX_SHARE_OFF);
}

/// Run the binary on `text` (written to a file in a fresh directory) and return the run.
fn cli(name: &str, text: &str) -> run::Run {
    let dir =
        std::env::temp_dir().join(format!("prefilter-patterns-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("in.svg");
    std::fs::write(&input, text).unwrap();
    let args = [
        "render".into(),
        input.into_os_string(),
        "-o".into(),
        dir.join("out.png").into_os_string(),
    ];
    let r = run::run(&args, &[], std::time::Duration::from_secs(60));
    let _ = std::fs::remove_dir_all(&dir);
    r
}

#[test]
fn hostile_patterns_finish_or_are_refused_in_one_line() {
    let page = |w: u32, pattern: &str, fill: &str| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{w}">{pattern}
               <rect width="{w}" height="{w}" fill="{fill}"/></svg>"#
        )
    };
    // A 1e-6 px tile over a 4000 px canvas: 1.6·10¹⁹ cells, drawn as the mean colour.
    let tiny = page(
        4000,
        r#"<pattern id="p" width="1e-6" height="1e-6" patternUnits="userSpaceOnUse">
             <rect width="5e-7" height="1e-6" fill="black"/></pattern>"#,
        "url(#p)",
    );
    let r = cli("tiny", &tiny);
    assert_eq!(r.status, Some(0), "{}", r.stderr);
    assert!(!r.timed_out);
    // 10⁶ tiles of 1 px: too many to expand, too coarse for the mean: refused.
    let million = page(
        1000,
        r#"<pattern id="p" width="1" height="1" patternUnits="userSpaceOnUse">
             <rect width="0.5" height="1" fill="black"/></pattern>"#,
        "url(#p)",
    );
    // A 1e-6 × 100 px tile: ~10⁹ cells, each 100 px across.
    let sliver = page(
        1000,
        r#"<pattern id="p" width="1e-6" height="100" patternUnits="userSpaceOnUse">
             <rect width="5e-7" height="100" fill="black"/></pattern>"#,
        "url(#p)",
    );
    // Nested: 40,000 outer tiles each holding 40,000 inner ones (1.6·10⁹ items).
    let nested = page(
        200,
        r#"<pattern id="q" width="0.05" height="0.05" patternUnits="userSpaceOnUse">
             <rect width="0.025" height="0.05" fill="black"/></pattern>
           <pattern id="p" width="1" height="1" patternUnits="userSpaceOnUse">
             <rect width="10" height="10" fill="url(#q)"/></pattern>"#,
        "url(#p)",
    );
    for (what, text) in [("million", million), ("sliver", sliver), ("nested", nested)] {
        let r = cli(what, &text);
        let lines = r.stderr_lines();
        eprintln!("{what}: {:?} in {:?}", lines, r.elapsed);
        assert_eq!(r.status, Some(1), "{what}: {}", r.stderr);
        assert!(!r.timed_out, "{what}");
        assert_eq!(lines.len(), 1, "{what}: {lines:?}");
        assert!(lines[0].starts_with("error:"), "{what}: {lines:?}");
    }
}

#[test]
fn nesting_is_bounded_and_each_level_costs_little() {
    // A chain of patterns, each painting its square with the next: 64 levels draw (on a
    // test thread's stack), 65 are refused.
    let chain = |n: usize| {
        let defs: String = (0..n)
            .map(|i| {
                let paint = if i + 1 < n { format!("url(#p{})", i + 1) } else { "black".into() };
                format!(
                    r#"<pattern id="p{i}" patternUnits="userSpaceOnUse" width="8" height="8"><rect width="4" height="4" fill="{paint}"/></pattern>"#
                )
            })
            .collect();
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64">{defs}
               <rect width="64" height="64" fill="url(#p0)"/></svg>"#
        )
    };
    let budget = prefilter::Budget::new(64 << 20);
    let doc = prefilter::svg::parse_with(&chain(64), &budget).unwrap();
    let image = exact(&doc.scene);
    assert!(image.pixel(1, 1)[3] > 0.99 && image.pixel(6, 6)[3] < 0.01);
    let e = prefilter::svg::parse(&chain(65)).unwrap_err().to_string();
    assert!(e.contains("nested more than 64"), "{e}");
}
