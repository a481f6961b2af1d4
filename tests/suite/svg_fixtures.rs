//! The project's own `svg-fixtures/`: total coverage against the closed-form areas each
//! fixture's title states, exact pixel values where overlaps decide them, and agreement with
//! resvg (an independent parser, stroker and rasteriser) under the resvg-suite tolerance.

use crate::common;

use prefilter::pipeline::render_with_engine;
use prefilter::{ExactEngine, Image, RenderOptions};
use std::f64::consts::PI;

fn render(name: &str) -> (Image, String) {
    let path = common::project_fixture(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = prefilter::svg::parse(&text).unwrap();
    assert!(doc.unsupported.is_empty(), "{name}: {:?}", doc.unsupported);
    let image = render_with_engine(
        &doc.scene,
        &mut ExactEngine::new(),
        &RenderOptions::default(),
    )
    .unwrap();
    (image, text)
}

/// Σ alpha over the image: the covered area in px² for opaque shapes.
fn alpha_sum(image: &Image) -> f64 {
    image.data.iter().map(|p| p[3] as f64).sum()
}

/// Σ alpha over the pixels with x in `x0..x1`.
fn alpha_sum_columns(image: &Image, x0: u32, x1: u32) -> f64 {
    (0..image.height)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .map(|(x, y)| image.pixel(x, y)[3] as f64)
        .sum()
}

fn assert_close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        ((got - want) / want).abs() <= rel,
        "{what}: {got} vs {want} (relative {:.2e})",
        ((got - want) / want).abs()
    );
}

#[test]
fn shapes_cover_their_areas() {
    let (img, _) = render("shapes.svg");
    // Curves are flattened within 1/1024 px: the polygon inside a disc of radius r loses
    // at most about ⅔·tolerance·perimeter.
    let want = 600.0 + 225.0 * PI + 200.0 * PI + 700.0;
    assert_close(alpha_sum(&img), want, 1e-4, "shapes");
}

#[test]
fn fill_rules_give_union_and_symmetric_difference() {
    let (img, _) = render("fill-rules.svg");
    assert_close(
        alpha_sum_columns(&img, 0, 100),
        3200.0 - 20.25 * 20.25,
        1e-9,
        "nonzero",
    );
    assert_close(
        alpha_sum_columns(&img, 100, 200),
        3200.0 - 2.0 * 20.25 * 20.25,
        1e-9,
        "even-odd",
    );
    // Inside the overlap: covered under nonzero, a hole under even-odd.
    assert!((img.pixel(40, 40)[3] - 1.0).abs() < 1e-6);
    assert!(img.pixel(140, 40)[3].abs() < 1e-6);
}

#[test]
fn sub_pixel_overlaps_are_exact() {
    let (img, _) = render("overlaps.svg");
    // Ten 0.5 px stripes at 0.1 px offsets: their union spans x ∈ [10, 11.4].
    for y in 2..18 {
        assert!((img.pixel(10, y)[3] - 1.0).abs() < 1e-6, "row {y}");
        assert!(
            (img.pixel(11, y)[3] - 0.4).abs() < 1e-6,
            "row {y}: {}",
            img.pixel(11, y)[3]
        );
        // Windings +1 on [20.2, 20.5] and -1 on [20.5, 20.8]: mean 0, coverage 0.6.
        assert!(
            (img.pixel(20, y)[3] - 0.6).abs() < 1e-6,
            "row {y}: {}",
            img.pixel(20, y)[3]
        );
    }
    assert_close(alpha_sum(&img), 16.0 * 1.4 + 16.0 * 0.6, 1e-6, "overlaps");
}

#[test]
fn strokes_cover_their_areas() {
    let (img, _) = render("strokes.svg");
    assert_close(alpha_sum(&img), 320.0 + 336.0 + 1200.0, 1e-6, "strokes");
}

#[test]
fn transforms_keep_areas() {
    let (img, _) = render("transforms.svg");
    assert_close(alpha_sum(&img), 4.0 * 600.0, 1e-6, "transforms");
}

#[test]
fn group_opacity_composites_a_layer() {
    let (img, _) = render("opacity.svg");
    // The group's squares overlap at (25, 25): one layer at opacity 0.5.
    assert!((img.pixel(25, 25)[3] - 0.5).abs() < 1e-6);
    assert!((img.pixel(10, 10)[3] - 0.5).abs() < 1e-6);
    // Two fill-opacity 0.5 squares: 1 − 0.5 · 0.5 where they overlap.
    assert!((img.pixel(75, 25)[3] - 0.75).abs() < 1e-6);
    assert!((img.pixel(60, 10)[3] - 0.5).abs() < 1e-6);
}

/// Fixtures where the box filter and resvg's point samples must disagree, and the truth
/// they are measured against instead.
const NOT_RESVG: &[(&str, &str)] = &[
    (
        "fine-gradients.svg",
        "stripes finer than a pixel: a point sample shows moiré; measured against many samples \
         a pixel in tests/suite/gradients.rs",
    ),
    (
        "images/downscale.svg",
        "a one-texel checkerboard at 1/8 scale: resvg samples one texel a pixel (black or \
         white); measured against its mean in tests/suite/images.rs",
    ),
];

#[test]
fn fixtures_agree_with_resvg() {
    let dir = common::project_fixture("");
    // Subfolders included but patterns/, which its own module compares.
    let files = common::svg_files(&dir);
    let files = files
        .iter()
        .filter(|p| !p.strip_prefix(&dir).unwrap().starts_with("patterns"));
    for svg in files {
        let name = svg
            .strip_prefix(&dir)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        if let Some((_, why)) = NOT_RESVG.iter().find(|k| k.0 == name) {
            eprintln!("{name}: not compared with resvg ({why})");
            continue;
        }
        let (img, text) = render(&name);
        let doc = prefilter::svg::parse(&text).unwrap();
        let theirs =
            prefilter::reference::render_resvg(&text, &doc.scene, &RenderOptions::default())
                .unwrap();
        let share = common::share_of_pixels_off(&img.data, &theirs.data, 64.0 / 255.0);
        eprintln!(
            "{name}: {:.3}% of pixels off by more than 64/255",
            share * 100.0
        );
        assert!(
            share <= 0.005,
            "{name}: {:.3}% of pixels off",
            share * 100.0
        );
    }
}
