//! No silent wrong renders: every element and attribute that changes what SVG draws is either
//! drawn as resvg draws it (an independent parser and renderer) or named in the document's
//! `unsupported` list.
//!
//! Each case is a small document using one feature with a visible effect. A case fails when
//! our render differs from resvg's beyond the resvg-suite tolerance (more than 0.5% of pixels
//! off by more than 64/255 in some premultiplied channel) while the reader reported nothing.
//! A case that matches resvg passes whether or not it is also reported, so the test follows
//! the reader as features are added; `features_drawn_today_match_resvg` pins the cases that
//! must match outright.

use crate::common;

use prefilter::pipeline::render_with_engine;
use prefilter::reference::render_resvg;
use prefilter::{ExactEngine, RenderOptions};

const THRESHOLD: f32 = 64.0 / 255.0;
const MAX_SHARE_OFF: f64 = 0.005;

/// A 128 × 128 document around `body`, with a light background so that both drawing too
/// much and drawing too little show.
fn document(body: &str) -> String {
    format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
     width="128" height="128" viewBox="0 0 128 128">
  <rect width="128" height="128" fill="#eee"/>
  {body}
</svg>"##
    )
}

/// One feature: its name and the document body that uses it.
struct Case {
    name: &'static str,
    body: &'static str,
}

const fn case(name: &'static str, body: &'static str) -> Case {
    Case { name, body }
}

/// Elements and attributes with a visible effect, one per case.
const CASES: &[Case] = &[
    // Basic shapes and path data.
    case(
        "rect",
        r#"<rect x="20" y="20" width="80" height="60" fill="navy"/>"#,
    ),
    case(
        "rect rx ry",
        r#"<rect x="10" y="10" width="100" height="100" rx="40" ry="20" fill="navy"/>"#,
    ),
    case(
        "circle ellipse",
        r#"<circle cx="40" cy="40" r="30" fill="teal"/><ellipse cx="90" cy="90" rx="30" ry="15" fill="tomato"/>"#,
    ),
    case(
        "line polyline polygon",
        r#"<line x1="5" y1="5" x2="120" y2="30" stroke="black" stroke-width="6"/>
           <polyline points="10,60 40,100 70,60 100,100" fill="none" stroke="green" stroke-width="5"/>
           <polygon points="64,70 120,120 10,120" fill="purple"/>"#,
    ),
    case(
        "path arcs and curves",
        r#"<path d="M10 64 A 30 20 30 1 1 100 64 Q 110 120 64 110 T 10 64 C 20 20 40 20 50 40 z" fill="olive"/>"#,
    ),
    case(
        "fill-rule evenodd",
        r#"<path d="M10 10h100v100h-100z M30 30h60v60h-60z" fill-rule="evenodd" fill="maroon"/>"#,
    ),
    // Stroking.
    case(
        "stroke-linejoin and miterlimit",
        r#"<polyline points="10,110 40,20 70,110" fill="none" stroke="black" stroke-width="12" stroke-linejoin="miter" stroke-miterlimit="10"/>
           <polyline points="60,110 90,20 120,110" fill="none" stroke="blue" stroke-width="12" stroke-linejoin="round"/>"#,
    ),
    case(
        "stroke-linejoin bevel",
        r#"<polyline points="20,110 64,20 108,110" fill="none" stroke="black" stroke-width="16" stroke-linejoin="bevel"/>"#,
    ),
    case(
        "stroke-linecap",
        r#"<line x1="20" y1="30" x2="108" y2="30" stroke="black" stroke-width="16" stroke-linecap="round"/>
           <line x1="20" y1="80" x2="108" y2="80" stroke="black" stroke-width="16" stroke-linecap="square"/>"#,
    ),
    case(
        "stroke-dasharray and offset",
        r#"<path d="M10 64 H 118" stroke="black" stroke-width="8" stroke-dasharray="12 6 3 6" stroke-dashoffset="5"/>"#,
    ),
    case(
        "pathLength scales dashes",
        r#"<path d="M10 64 H 118" pathLength="10" stroke="black" stroke-width="8" stroke-dasharray="1 1"/>"#,
    ),
    case(
        "vector-effect non-scaling-stroke",
        r#"<g transform="scale(4 1)"><rect x="5" y="20" width="20" height="80" fill="none" stroke="black" stroke-width="4" vector-effect="non-scaling-stroke"/></g>"#,
    ),
    case(
        "paint-order stroke",
        r#"<rect x="20" y="20" width="88" height="88" fill="gold" stroke="black" stroke-width="20" paint-order="stroke"/>"#,
    ),
    // Paint and opacity.
    case(
        "currentColor",
        r#"<g color="crimson"><rect x="20" y="20" width="88" height="88" fill="currentColor"/></g>"#,
    ),
    case(
        "fill-opacity stroke-opacity",
        r#"<rect x="20" y="20" width="88" height="88" fill="blue" fill-opacity="0.4" stroke="red" stroke-width="10" stroke-opacity="0.6"/>"#,
    ),
    case(
        "group opacity",
        r#"<g opacity="0.5"><rect x="10" y="10" width="70" height="70" fill="red"/><rect x="48" y="48" width="70" height="70" fill="blue"/></g>"#,
    ),
    case(
        "linearGradient",
        r#"<linearGradient id="g"><stop offset="0" stop-color="red"/><stop offset="1" stop-color="blue"/></linearGradient>
           <rect x="10" y="10" width="108" height="108" fill="url(#g)"/>"#,
    ),
    case(
        "radialGradient",
        r#"<radialGradient id="g" fx="0.3"><stop offset="0" stop-color="yellow"/><stop offset="1" stop-color="green"/></radialGradient>
           <circle cx="64" cy="64" r="54" fill="url(#g)"/>"#,
    ),
    case(
        "pattern",
        r#"<pattern id="p" width="16" height="16" patternUnits="userSpaceOnUse"><rect width="8" height="8" fill="black"/></pattern>
           <rect x="10" y="10" width="108" height="108" fill="url(#p)"/>"#,
    ),
    case(
        "mix-blend-mode",
        r#"<rect x="10" y="10" width="80" height="80" fill="yellow"/>
           <rect x="40" y="40" width="80" height="80" fill="cyan" style="mix-blend-mode:multiply"/>"#,
    ),
    // Structure.
    case(
        "use and symbol with viewBox",
        r##"<symbol id="s" viewBox="0 0 10 10"><circle cx="5" cy="5" r="5" fill="teal"/></symbol>
            <use href="#s" x="20" y="20" width="80" height="80"/>"##,
    ),
    case(
        "nested svg clips its content",
        r#"<svg x="20" y="20" width="60" height="60"><rect width="100" height="100" fill="navy"/></svg>"#,
    ),
    case(
        "switch systemLanguage",
        r#"<switch><rect systemLanguage="xx-unknown" width="128" height="128" fill="red"/><rect x="30" y="30" width="68" height="68" fill="green"/></switch>"#,
    ),
    case(
        "display none and visibility",
        r#"<rect width="60" height="60" fill="red" display="none"/>
           <g visibility="hidden"><rect x="10" y="10" width="50" height="50" fill="red"/><rect x="64" y="64" width="50" height="50" fill="green" visibility="visible"/></g>"#,
    ),
    case(
        "a element",
        r#"<a href="https://example.org"><rect x="30" y="30" width="68" height="68" fill="green"/></a>"#,
    ),
    case(
        "transforms",
        r#"<rect x="40" y="40" width="40" height="20" fill="navy" transform="rotate(30 64 64) skewX(20) matrix(1 0.1 0 1 0 0)"/>"#,
    ),
    case(
        "transform-origin",
        r#"<rect x="40" y="40" width="48" height="48" fill="navy" transform="rotate(45)" transform-origin="64 64"/>"#,
    ),
    case(
        "CSS transform in style",
        r#"<rect x="10" y="10" width="40" height="40" fill="navy" style="transform: translate(50px, 30px) rotate(10deg)"/>"#,
    ),
    case(
        "style sheet selectors",
        r#"<style>rect.a { fill: green } g > #b { fill: blue } [data-k="v"] { fill: orange }</style>
           <rect class="a" x="10" y="10" width="50" height="50"/>
           <g><rect id="b" x="64" y="10" width="50" height="50"/></g>
           <rect data-k="v" x="10" y="64" width="50" height="50"/>"#,
    ),
    case(
        "style sheet pseudo-class",
        r#"<style>rect:first-child { fill: green }</style>
           <g><rect x="10" y="10" width="50" height="50" fill="red"/><rect x="64" y="64" width="50" height="50" fill="blue"/></g>"#,
    ),
    case(
        "units",
        r#"<rect x="1cm" y="10mm" width="1in" height="48pt" fill="navy" font-size="10"/>
           <circle cx="80%" cy="80%" r="2em" fill="teal" font-size="10"/>"#,
        // No `em` without a font size: the initial `medium` is 16 px in CSS and browsers,
        // 12 px in resvg (see `default_font_size_is_css_medium`).
    ),
    // Effects.
    case(
        "clip-path",
        r#"<clipPath id="c"><circle cx="64" cy="64" r="40"/></clipPath>
           <rect width="128" height="128" fill="navy" clip-path="url(#c)"/>"#,
    ),
    case(
        "mask",
        r#"<mask id="m"><rect width="64" height="128" fill="white"/></mask>
           <rect x="10" y="10" width="108" height="108" fill="navy" mask="url(#m)"/>"#,
    ),
    case(
        "filter",
        r#"<filter id="f"><feGaussianBlur stdDeviation="6"/></filter>
           <rect x="30" y="30" width="68" height="68" fill="navy" filter="url(#f)"/>"#,
    ),
    case(
        "marker",
        r#"<marker id="m" markerWidth="4" markerHeight="4" refX="2" refY="2"><circle cx="2" cy="2" r="2" fill="red"/></marker>
           <path d="M20 64 L64 20 L108 64" fill="none" stroke="black" stroke-width="4" marker-start="url(#m)" marker-mid="url(#m)" marker-end="url(#m)"/>"#,
    ),
    case(
        "shape-rendering crispEdges",
        r#"<circle cx="64" cy="64" r="50.3" fill="black" shape-rendering="crispEdges"/>"#,
    ),
    // Values and corner cases of the reader.
    case(
        "colour syntaxes",
        r##"<rect x="0" y="0" width="40" height="40" fill="rgba(255,0,0,0.5)"/>
           <rect x="44" y="0" width="40" height="40" fill="hsl(120, 100%, 25%)"/>
           <rect x="88" y="0" width="40" height="40" fill="#0f08"/>
           <rect x="0" y="44" width="40" height="40" fill="transparent" stroke="rebeccapurple" stroke-width="6"/>
           <rect x="44" y="44" width="40" height="40" fill="RGB(10%, 20%, 90%)"/>"##,
    ),
    case(
        "percentage opacities",
        r#"<rect x="10" y="10" width="108" height="108" fill="blue" fill-opacity="50%" opacity="80%"/>"#,
    ),
    case(
        "paint fallback",
        r#"<rect x="10" y="10" width="50" height="50" fill="url(#missing) green"/>
           <rect x="64" y="64" width="50" height="50" fill="url(#missing)"/>"#,
    ),
    case(
        "percentage stroke width and dashes",
        r#"<path d="M10 64 H 118" stroke="black" stroke-width="5%" stroke-dasharray="10% 5%"/>"#,
    ),
    case(
        "odd dash count and negative offset",
        r#"<path d="M10 40 H 118 M10 90 H 118" stroke="black" stroke-width="8" stroke-dasharray="9 3 5" stroke-dashoffset="-7"/>"#,
    ),
    case(
        "inherit and style precedence",
        r#"<g fill="green" stroke="blue" stroke-width="6"><rect x="10" y="10" width="50" height="50" fill="inherit" style="stroke: red !important; stroke: black"/></g>
           <rect x="64" y="64" width="50" height="50" style="fill: red; fill: blue"/>"#,
    ),
    case(
        "invalid shapes draw nothing",
        r#"<rect x="10" y="10" width="-50" height="50" fill="red"/>
           <circle cx="64" cy="64" r="-5" fill="red"/>
           <polyline points="10,10 100,100 50" fill="green" stroke="black"/>
           <path d="M10 120 L 60 100 L 110 120 X 5 5" fill="none" stroke="navy" stroke-width="4"/>"#,
    ),
    case(
        "use x y and opacity",
        r##"<defs><rect id="r" width="40" height="40" fill="navy"/></defs>
            <use href="#r" x="20" y="20" opacity="0.5"/><use xlink:href="#r" x="60" y="60"/>"##,
    ),
    case(
        "use of svg with width and height",
        r##"<defs><svg id="s" viewBox="0 0 10 10" width="10" height="10"><circle cx="5" cy="5" r="5" fill="teal"/></svg></defs>
            <use href="#s" x="10" y="10" width="100" height="60"/>"##,
    ),
    case(
        "nested svg preserveAspectRatio slice",
        r#"<svg x="10" y="10" width="100" height="50" viewBox="0 0 10 10" preserveAspectRatio="xMinYMin slice" overflow="visible"><circle cx="5" cy="5" r="5" fill="teal"/></svg>"#,
    ),
    case(
        "style sheet rules and pseudo-classes",
        r#"<style>@media screen { rect { fill: red } } @import url(x.css); rect:not(.k) { stroke: black; stroke-width: 6 } g rect:nth-child(2) { fill: blue } * { stroke-opacity: 0.5 }</style>
           <g><rect class="k" x="10" y="10" width="50" height="50"/><rect x="64" y="64" width="50" height="50"/></g>"#,
    ),
    case(
        "stroke-linejoin miter-clip and arcs",
        r#"<polyline points="10,110 40,20 70,110" fill="none" stroke="black" stroke-width="12" stroke-linejoin="miter-clip" stroke-miterlimit="1.5"/>
           <polyline points="60,110 90,20 120,110" fill="none" stroke="blue" stroke-width="12" stroke-linejoin="arcs"/>"#,
    ),
    case(
        "visibility collapse",
        r#"<rect x="10" y="10" width="108" height="108" fill="red" visibility="collapse"/>
           <rect x="40" y="40" width="48" height="48" fill="green"/>"#,
    ),
    case(
        "zero-width stroke and no fill",
        r#"<rect x="10" y="10" width="108" height="108" fill="none" stroke="red" stroke-width="0"/>
           <rect x="30" y="30" width="68" height="68" stroke="black" stroke-width="4"/>"#,
    ),
    case(
        "transform on nested svg",
        r#"<svg x="10" y="10" width="60" height="60" transform="translate(40 40)"><rect width="40" height="40" fill="navy"/></svg>"#,
    ),
    // Content that is not geometry.
    case(
        "text",
        r#"<text x="10" y="80" font-size="60" font-family="sans-serif">Ag</text>"#,
    ),
    case(
        "image",
        r#"<image x="10" y="10" width="108" height="108" href="data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg=="/>"#,
    ),
    case(
        "foreignObject",
        r#"<foreignObject x="10" y="10" width="100" height="100"><div xmlns="http://www.w3.org/1999/xhtml">x</div></foreignObject>"#,
    ),
];

/// Cases the reader draws today and must match resvg outright (not merely report).
const MUST_MATCH: &[&str] = &[
    "rect",
    "image",
    "pattern",
    "rect rx ry",
    "circle ellipse",
    "line polyline polygon",
    "path arcs and curves",
    "fill-rule evenodd",
    "stroke-linejoin and miterlimit",
    "stroke-linejoin bevel",
    "stroke-linecap",
    "stroke-dasharray and offset",
    "paint-order stroke",
    "currentColor",
    "fill-opacity stroke-opacity",
    "group opacity",
    "use and symbol with viewBox",
    "switch systemLanguage",
    "display none and visibility",
    "a element",
    "transforms",
    "transform-origin",
    "CSS transform in style",
    "style sheet selectors",
    "units",
    "colour syntaxes",
    "percentage opacities",
    "paint fallback",
    "percentage stroke width and dashes",
    "odd dash count and negative offset",
    "inherit and style precedence",
    "invalid shapes draw nothing",
    "shape-rendering crispEdges",
    "use x y and opacity",
    "use of svg with width and height",
    "nested svg preserveAspectRatio slice",
    "visibility collapse",
    "zero-width stroke and no fill",
    "transform on nested svg",
    "mix-blend-mode",
    "clip-path",
    "mask",
    "nested svg clips its content",
    "marker",
];

/// What one case gives: the share of pixels off against resvg and what the reader reported.
fn run(case: &Case) -> (f64, Vec<String>) {
    let text = document(case.body);
    let doc = prefilter::svg::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", case.name));
    let options = RenderOptions::default();
    let ours = render_with_engine(&doc.scene, &mut ExactEngine::new(), &options).unwrap();
    let theirs = render_resvg(&text, &doc.scene, &options).unwrap();
    let share = common::share_of_pixels_off(&ours.data, &theirs.data, THRESHOLD);
    (share, doc.unsupported)
}

#[test]
fn no_feature_renders_differently_from_resvg_without_a_warning() {
    let mut silent = Vec::new();
    for case in CASES {
        let (share, reported) = run(case);
        eprintln!(
            "{:<36} {:>7.3}% off  reported: {:?}",
            case.name,
            share * 100.0,
            reported
        );
        if share > MAX_SHARE_OFF && reported.is_empty() {
            silent.push(format!(
                "{}: {:.3}% of pixels off",
                case.name,
                share * 100.0
            ));
        }
    }
    assert!(
        silent.is_empty(),
        "drawn differently from resvg without a warning:\n{}",
        silent.join("\n")
    );
}

#[test]
fn features_drawn_today_match_resvg() {
    for name in MUST_MATCH {
        let case = CASES.iter().find(|c| c.name == *name).unwrap();
        let (share, reported) = run(case);
        assert!(
            share <= MAX_SHARE_OFF && reported.is_empty(),
            "{name}: {:.3}% of pixels off, reported {reported:?}",
            share * 100.0
        );
    }
}

#[test]
fn every_case_draws_something() {
    // A case that draws nothing would pass trivially: each must differ from the background
    // alone in resvg's render.
    let blank = document("");
    let blank_doc = prefilter::svg::parse(&blank).unwrap();
    let options = RenderOptions::default();
    let background = render_resvg(&blank, &blank_doc.scene, &options).unwrap();
    for case in CASES {
        if matches!(case.name, "text" | "foreignObject") {
            // resvg draws text only with fonts loaded, and no foreignObject at all.
            continue;
        }
        let text = document(case.body);
        let doc = prefilter::svg::parse(&text).unwrap();
        let theirs = render_resvg(&text, &doc.scene, &options).unwrap();
        let share = common::share_of_pixels_off(&theirs.data, &background.data, THRESHOLD);
        assert!(share > 0.01, "{}: resvg draws only {share}", case.name);
    }
}

#[test]
fn default_font_size_is_css_medium() {
    // `2em` with no font size anywhere: 32 px, CSS's initial `medium` (16 px), as browsers
    // draw it; resvg takes 12 px, so this one difference from it is by design.
    let text = document(r#"<rect width="2em" height="1em" fill="navy"/>"#);
    let doc = prefilter::svg::parse(&text).unwrap();
    let image = render_with_engine(
        &doc.scene,
        &mut ExactEngine::new(),
        &RenderOptions::default(),
    )
    .unwrap();
    let navy = |x: u32, y: u32| image.pixel(x, y)[2] < 0.6;
    assert!(navy(31, 15) && !navy(32, 15) && !navy(31, 16));
}
