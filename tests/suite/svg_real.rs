//! Features real SVG files use, each against resvg (an independent parser, stroker and
//! rasteriser) under the resvg-suite tolerance, or against a closed form; and the features
//! this reader does not draw, which must be named in a warning (returned by the library and
//! printed by the CLI), never drawn wrong in silence.
//!
//! Every comparison with resvg also checks that the feature matters: resvg's picture with
//! the feature and without it differ, so agreement is not agreement on an unchanged picture.
#![cfg(feature = "svg")]

use crate::common;

use prefilter::pipeline::render_with_engine;
use prefilter::svg::Document;
use prefilter::DEFAULT_TOLERANCE;
use prefilter::{ExactEngine, Image, RenderOptions};
use std::f64::consts::PI;

/// As the resvg suite: at most 0.5% of pixels off by more than 64/255 in some channel.
pub(crate) const THRESHOLD: f32 = 64.0 / 255.0;
pub(crate) const MAX_SHARE_OFF: f64 = 0.005;
/// The share of pixels the feature must change in resvg's picture for the case to count.
const MIN_SHARE_CHANGED: f64 = 0.01;

pub(crate) fn ours(text: &str) -> (Document, Image) {
    let doc = prefilter::svg::parse(text).unwrap_or_else(|e| panic!("parse: {e}\n{text}"));
    let image = render_with_engine(
        &doc.scene,
        &mut ExactEngine::new(),
        &RenderOptions::default(),
    )
    .unwrap();
    (doc, image)
}

pub(crate) fn theirs(text: &str, doc: &Document) -> Image {
    prefilter::reference::render_resvg(text, &doc.scene, &RenderOptions::default()).unwrap()
}

/// Our render of `text` against resvg's, and resvg's of `text` against resvg's of
/// `without` (the same document without the feature): the first must agree, the second
/// must not. Returns the parsed document.
pub(crate) fn agrees(what: &str, text: &str, without: &str) -> Document {
    let (doc, image) = ours(text);
    let reference = theirs(text, &doc);
    let share = common::share_of_pixels_off(&image.data, &reference.data, THRESHOLD);
    assert!(
        share <= MAX_SHARE_OFF,
        "{what}: {:.3}% of pixels off against resvg",
        share * 100.0
    );
    let (plain_doc, _) = ours(without);
    let plain = theirs(without, &plain_doc);
    assert_eq!(
        plain.data.len(),
        reference.data.len(),
        "{what}: canvas size"
    );
    let changed = common::share_of_pixels_off(&plain.data, &reference.data, THRESHOLD);
    assert!(
        changed >= MIN_SHARE_CHANGED,
        "{what}: the feature changes only {:.3}% of resvg's pixels",
        changed * 100.0
    );
    doc
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(common::project_fixture(name)).unwrap()
}

fn svg(body: &str) -> String {
    format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="200" height="200">{body}</svg>"#
    )
}

/// Nothing reported for `text`.
fn silent(test: &str, text: &str) {
    let (doc, _) = ours(text);
    assert!(doc.unsupported.is_empty(), "{test}: {:?}", doc.unsupported);
}

// ---------------------------------------------------------------- transforms

#[test]
fn transform_origin_and_css_transform_as_resvg() {
    let text = fixture("transform-origin.svg");
    let without = text
        .replace("transform-origin", "data-origin")
        .replace("transform:", "data-transform:");
    agrees("transform-origin", &text, &without);
}

#[test]
fn root_transform_turns_about_the_viewport_centre() {
    let text = fixture("root-transform.svg");
    let without = text.replace("transform=\"rotate(90)\"", "");
    agrees("root transform", &text, &without);
}

/// A style sheet's `transform` replaces the attribute (it is a presentation attribute);
/// closed form: a 20 × 20 square moved from (0, 0) to (100, 100), none left at the origin.
#[test]
fn css_transform_overrides_the_attribute() {
    let text = svg(r#"<style>rect { transform: translate(100, 100) }</style>
        <rect width="20" height="20" transform="translate(50, 0)"/>"#);
    let (_, image) = ours(&text);
    assert!((image.pixel(110, 110)[3] - 1.0).abs() < 1e-6);
    assert_eq!(image.pixel(60, 10)[3], 0.0);
    let sum: f64 = image.data.iter().map(|p| p[3] as f64).sum();
    assert!((sum - 400.0).abs() < 1e-6, "{sum}");
}

// ---------------------------------------------------------------- references, conditions

#[test]
fn href_wins_over_xlink_href() {
    let text = fixture("href-precedence.svg");
    let without = text.replace(" href=\"#a\"", "");
    agrees("href", &text, &without);
}

#[test]
fn root_failing_its_conditions_draws_nothing() {
    for cond in [
        r#"systemLanguage="fr""#,
        r#"systemLanguage="EN""#,
        r#"requiredExtensions="http://example.org/x""#,
        r#"requiredFeatures="http://www.w3.org/TR/SVG11/feature#Font""#,
    ] {
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="60" {cond}><rect width="50" height="50"/></svg>"#
        );
        let (doc, image) = ours(&text);
        assert_eq!((image.width, image.height), (100, 60), "{cond}");
        assert!(image.data.iter().all(|p| p[3] == 0.0), "{cond}: drew");
        let reference = theirs(&text, &doc);
        assert!(
            reference.data.iter().all(|p| p[3] == 0.0),
            "{cond}: resvg drew"
        );
    }
    // And a root that passes draws (en-US has the prefix en).
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="60" systemLanguage="de, en-US"><rect width="50" height="50"/></svg>"#;
    let (_, image) = ours(text);
    let sum: f64 = image.data.iter().map(|p| p[3] as f64).sum();
    assert!((sum - 2500.0).abs() < 1e-6, "{sum}");
}

// ---------------------------------------------------------------- what is not drawn

#[test]
fn markers_on_every_shape_draw_as_resvg() {
    let marker = r#"<marker id="m" markerUnits="userSpaceOnUse" markerWidth="30" markerHeight="30" refX="15" refY="15"><circle cx="15" cy="15" r="15" fill="red"/></marker>"#;
    for shape in [
        r#"<rect x="20" y="20" width="50" height="50""#,
        r#"<circle cx="50" cy="50" r="30""#,
        r#"<ellipse cx="50" cy="50" rx="30" ry="20""#,
        r#"<line x1="10" y1="10" x2="90" y2="90" stroke="black""#,
        r#"<polyline points="10 10 90 10 90 90" stroke="black" fill="none""#,
        r#"<polygon points="10 10 90 10 90 90""#,
    ] {
        let text = svg(&format!(
            r#"<defs>{marker}</defs>{shape} marker-start="url(#m)"/>"#
        ));
        let without = svg(&format!("<defs>{marker}</defs>{shape}/>"));
        agrees(shape, &text, &without);
        silent(shape, &text);
    }
}

#[test]
fn blend_modes_and_isolation_in_css_make_layers() {
    // The CSS properties make a group layer with the mode (isolation: at full opacity);
    // the attributes are not presentation attributes (resvg ignores them too).
    let group_of = |text: &str| {
        let (doc, _) = ours(text);
        assert!(doc.unsupported.is_empty(), "{:?}", doc.unsupported);
        doc.scene.root.children.iter().find_map(|n| match n {
            prefilter::Node::Group(g) => Some((g.blend, g.isolated)),
            _ => None,
        })
    };
    let blended = svg(r#"<rect width="50" height="50" style="mix-blend-mode: multiply"/>"#);
    assert_eq!(
        group_of(&blended),
        Some((prefilter::BlendMode::Multiply, false))
    );
    let isolated = svg(
        r#"<style>g { isolation: isolate }</style><g><rect width="50" height="50"/><rect x="60" width="30" height="50"/></g>"#,
    );
    assert_eq!(
        group_of(&isolated),
        Some((prefilter::BlendMode::Normal, true))
    );
    let initial =
        svg(r#"<rect width="50" height="50" style="mix-blend-mode: normal; isolation: auto"/>"#);
    assert_eq!(group_of(&initial), None);
    let attribute = svg(r#"<rect width="50" height="50" mix-blend-mode="multiply"/>"#);
    assert_eq!(group_of(&attribute), None);
}

#[test]
fn crisp_edges_are_drawn_and_silent() {
    let text =
        svg(r#"<g shape-rendering="crispEdges"><rect x="10.5" width="50" height="50"/></g>"#);
    silent("crisp", &text);
    silent(
        "precise",
        &svg(r#"<rect shape-rendering="geometricPrecision" width="50" height="50"/>"#),
    );
}

/// Nested viewports clip their content by default (`overflow: hidden`), as resvg draws
/// them, and say nothing; `overflow="visible"` draws the content whole.
#[test]
fn viewports_clip_their_content_as_resvg() {
    let visible = |body: &str| body.replace("<svg ", r#"<svg overflow="visible" "#);
    let nested =
        r#"<svg x="20" y="20" width="60" height="60"><circle cx="60" cy="60" r="40"/></svg>"#;
    let symbol = r##"<symbol id="s" viewBox="0 0 10 10"><rect x="-5" width="10" height="10"/></symbol><use href="#s" x="20" y="20" width="50" height="50"/>"##;
    let used = r##"<defs><svg id="s" width="100" height="100"><circle cx="40" cy="20" r="16"/></svg></defs><use href="#s" width="40" height="40"/>"##;
    let stroked = r#"<svg x="20" y="20" width="60" height="60"><rect width="60" height="60" fill="none" stroke="black" stroke-width="4"/></svg>"#;
    for (what, body, open) in [
        ("nested svg", nested, visible(nested)),
        (
            "symbol",
            symbol,
            symbol.replace("<symbol ", r#"<symbol overflow="visible" "#),
        ),
        ("use of svg", used, visible(used)),
        ("stroke", stroked, visible(stroked)),
    ] {
        let doc = agrees(what, &svg(body), &svg(&open));
        assert!(doc.unsupported.is_empty(), "{what}: {:?}", doc.unsupported);
    }
    let visible = r#"<svg x="20" y="20" width="60" height="60" overflow="visible"><circle cx="60" cy="60" r="40"/></svg>"#;
    silent("visible", &svg(visible));
    agrees(
        "overflow visible",
        &svg(visible),
        &svg(r#"<svg x="20" y="20" width="60" height="60" overflow="visible"/>"#),
    );
}

/// `use` width and height size the `svg` it references (SVG 2, §5.6).
#[test]
fn use_sizes_the_svg_it_references() {
    let body = |size: &str| {
        svg(&format!(
            r##"<defs><svg id="s" viewBox="0 0 10 10" width="20" height="20"><rect width="10" height="10" fill="green"/><circle cx="5" cy="5" r="3" fill="gold"/></svg></defs>
            <use href="#s" x="30" y="40" {size}/>"##
        ))
    };
    let doc = agrees("use size", &body(r#"width="100" height="120""#), &body(""));
    assert!(doc.unsupported.is_empty(), "{:?}", doc.unsupported);
}

// ---------------------------------------------------------------- zero-length dashes

/// Columns holding coverage, in runs: `(runs, Σ alpha)`.
fn blobs(image: &Image) -> (usize, f64) {
    let column = |x: u32| (0..image.height).any(|y| image.pixel(x, y)[3] > 0.0);
    let runs = (0..image.width)
        .filter(|&x| column(x) && (x == 0 || !column(x - 1)))
        .count();
    (runs, image.data.iter().map(|p| p[3] as f64).sum())
}

/// `stroke-dasharray="0 40"` along a 360 px line from 20 px in: a zero-length dash every
/// 40 px from s = 20 (the offset −20), nine of them, none at the ends. Round caps of width
/// w = 10 make nine discs of area π(w/2)² each, square caps nine w × w squares; butt caps
/// nothing.
#[test]
fn zero_length_dashes_draw_a_cap_each() {
    let line = |cap: &str, d: &str| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="400" height="40"><path d="{d}" fill="none" stroke="black" stroke-width="10" stroke-linecap="{cap}" stroke-dasharray="0 40" stroke-dashoffset="-20"/></svg>"#
        )
    };
    let straight = "M20 20 H380";
    let (_, round) = ours(&line("round", straight));
    let (runs, sum) = blobs(&round);
    assert_eq!(runs, 9, "round caps");
    // Curves are within the default tolerance of 1/1024 px, so a disc loses at most its
    // perimeter times that.
    let want = 9.0 * PI * 25.0;
    let slack = 9.0 * 10.0 * PI * DEFAULT_TOLERANCE;
    assert!((sum - want).abs() <= slack, "round: {sum} vs {want}");
    let (_, square) = ours(&line("square", straight));
    let (runs, sum) = blobs(&square);
    assert_eq!(runs, 9, "square caps");
    assert!((sum - 900.0).abs() < 1e-6, "square: {sum}");
    let (_, butt) = ours(&line("butt", straight));
    assert_eq!(blobs(&butt), (0, 0.0), "butt caps");
    // Against resvg, also along a curve with round caps.
    let curve = "M20 30 C120 -10 280 50 380 10";
    for (cap, d) in [("round", straight), ("square", straight), ("round", curve)] {
        agrees(&format!("{cap} {d}"), &line(cap, d), &line("butt", d));
    }
    // Square caps along a curve are turned with the path (resvg keeps them axis-aligned):
    // still nine squares of w², and apart (each fits in a disc of radius w/√2 < 20 px).
    let (_, turned) = ours(&line("square", curve));
    let (runs, sum) = blobs(&turned);
    assert_eq!(runs, 9, "turned square caps");
    assert!((sum - 900.0).abs() < 1e-6, "turned squares: {sum}");
}

/// Zero-length dashes among dashes of length keep every dash in place: `0 10 20 10` with
/// round caps of width 4 is, per 40 px period, a disc (area 4π) and a 20 × 4 dash with two
/// half-discs (80 + 4π).
#[test]
fn zero_length_dashes_among_long_ones() {
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="20"><path d="M10 10 H170" fill="none" stroke="black" stroke-width="4" stroke-linecap="round" stroke-dasharray="0 10 20 10"/></svg>"#;
    let (_, image) = ours(text);
    let (runs, sum) = blobs(&image);
    // Four periods: dots at 10, 50, 90, 130 (and one at the end, 170), dashes from 20 to 40…
    assert_eq!(runs, 9);
    let want = 5.0 * 4.0 * PI + 4.0 * (80.0 + 4.0 * PI);
    let slack = 9.0 * 4.0 * PI * DEFAULT_TOLERANCE;
    assert!((sum - want).abs() <= slack, "{sum} vs {want}");
    let without = text
        .replace("0 10 20 10", "0.0001 10 20 10")
        .replace("round", "butt");
    agrees("mixed", text, &without);
}

// ---------------------------------------------------------------- style sheets

#[test]
fn selectors_match_as_resvg() {
    let text = fixture("css-selectors.svg");
    let start = text.find("<style>").unwrap();
    let end = text.find("</style>").unwrap() + "</style>".len();
    let without = format!("{}{}", &text[..start], &text[end..]);
    let doc = agrees("selectors", &text, &without);
    assert!(doc.unsupported.is_empty(), "{:?}", doc.unsupported);
}

/// The colour at a pixel well inside a shape, 8-bit.
fn rgb(image: &Image, x: u32, y: u32) -> [u8; 3] {
    let p = image.pixel(x, y);
    [0, 1, 2].map(|i| (p[i] / p[3] * 255.0).round() as u8)
}

/// The operators resvg's CSS parser leaves out (the rules are then dropped there), and the
/// subsequent-sibling combinator, as Selectors Level 3 defines them.
#[test]
fn prefix_suffix_substring_and_sibling_selectors() {
    let text = svg(r#"<style>
        rect { fill: gray }
        [data-p^="ab"] { fill: #ff0000 }
        [data-s$='yz'] { fill: #00ff00 }
        [data-m*=mid] { fill: #0000ff }
        [data-p^=""] { fill: black }
        ellipse ~ rect { fill: #ffff00 }
    </style>
    <rect x="0" width="20" height="20" data-p="abc"/>
    <rect x="30" width="20" height="20" data-s="xyz"/>
    <rect x="60" width="20" height="20" data-m="amidst"/>
    <rect x="90" width="20" height="20" data-p="cab" data-s="yzx" data-m="mi-d"/>
    <ellipse cx="10" cy="50" rx="5" ry="5"/>
    <circle cx="40" cy="50" r="5"/>
    <rect x="60" y="40" width="20" height="20"/>"#);
    let (doc, image) = ours(&text);
    assert!(doc.unsupported.is_empty(), "{:?}", doc.unsupported);
    assert_eq!(rgb(&image, 10, 10), [255, 0, 0]);
    assert_eq!(rgb(&image, 40, 10), [0, 255, 0]);
    assert_eq!(rgb(&image, 70, 10), [0, 0, 255]);
    assert_eq!(rgb(&image, 100, 10), [128, 128, 128]);
    assert_eq!(rgb(&image, 70, 50), [255, 255, 0]);
}

#[test]
fn unsupported_selectors_are_reported() {
    let text = svg(
        r#"<style>rect:hover { fill: red } rect::before { fill: red } g { fill: green }</style><g><rect width="10" height="10"/></g>"#,
    );
    let (doc, image) = ours(&text);
    assert_eq!(doc.unsupported, vec!["style element"]);
    assert_eq!(rgb(&image, 5, 5), [0, 128, 0]);
}

/// A deep document: `n` nested groups, a rectangle in each.
fn deep(n: usize, sheet: &str) -> String {
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><style>{sheet}</style>"#
    );
    for _ in 0..n {
        s.push_str(r#"<g><rect width="1" height="1"/>"#);
    }
    s.push_str(&"</g>".repeat(n));
    s.push_str("</svg>");
    s
}

/// Descendant chains cost the depth per element (the search stops at the nearest ancestor
/// that matches), so 3000 levels with `g g g rect` read in linear work; a child combinator
/// that never matches makes every element search all its ancestors, n²/2 checks, which the
/// cascade budget refuses instead of running unbounded.
#[test]
fn combinator_matching_is_bounded() {
    let start = std::time::Instant::now();
    let doc = prefilter::svg::parse(&deep(3000, "g g g rect { fill: green }")).unwrap();
    assert_eq!(doc.scene.shapes().len(), 3000);
    let green = prefilter::Color::rgba8(0, 128, 0, 255);
    assert!(doc.scene.shapes()[2..]
        .iter()
        .all(|s| s.paint.solid() == Some(green)));
    assert!(doc.scene.shapes()[..2]
        .iter()
        .all(|s| s.paint.solid() != Some(green)));
    match prefilter::svg::parse(&deep(6000, "svg > g rect, x > g rect { fill: green }")) {
        Err(prefilter::Error::Budget(why)) => assert!(why.contains("style sheet"), "{why}"),
        other => panic!(
            "expected a budget error, got {:?}",
            other.map(|d| d.unsupported)
        ),
    }
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
}

/// A dashed subpath of zero length still gets its one cap (SVG's zero-length subpath), not
/// two that could cancel: a disc of area π(w/2)².
#[test]
fn zero_length_subpath_with_zero_dashes_has_one_cap() {
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40"><path d="M20 20 h0" fill="none" stroke="black" stroke-width="10" stroke-linecap="round" stroke-dasharray="0 40"/></svg>"#;
    let (_, image) = ours(text);
    let (runs, sum) = blobs(&image);
    assert_eq!(runs, 1);
    let want = 25.0 * PI;
    assert!(
        (sum - want).abs() <= 10.0 * PI * DEFAULT_TOLERANCE,
        "{sum} vs {want}"
    );
}
