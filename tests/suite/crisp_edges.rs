//! `shape-rendering="crispEdges"` (and `optimizeSpeed`): the element is drawn without
//! antialiasing in every method. A pixel is the shape's colour exactly where its centre is
//! inside (the point engine's rule), the background's elsewhere.
//!
//! Truths: the closed-form inside test at pixel centres (rectangle, circle); resvg, which
//! fills such paths with tiny-skia's aliased rasteriser; and the property that an opaque
//! aliased shape on white leaves only its colour and white, whatever the method.

use crate::common;

use prefilter::reference::render_resvg;
use prefilter::{Image, RenderOptions, Scene};

/// A 200 × 200 document around `body`, on white.
fn document(body: &str) -> String {
    format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="200">
  <rect width="200" height="200" fill="white"/>
  {body}
</svg>"#
    )
}

fn parse(text: &str) -> Scene {
    let doc = prefilter::svg::parse(text).unwrap();
    assert!(doc.unsupported.is_empty(), "{:?}", doc.unsupported);
    doc.scene
}

/// Pixels where some channel differs by more than 2/255: with both images black and white
/// (asserted for ours; resvg's aliased fill writes no other value), the pixels flipped.
fn flips(a: &Image, b: &Image) -> usize {
    a.data
        .iter()
        .zip(&b.data)
        .filter(|(p, q)| (0..4).any(|c| (p[c] - q[c]).abs() > 2.0 / 255.0))
        .count()
}

/// Pixels that are neither black nor white (to 1e-6).
fn grey(image: &Image) -> usize {
    image
        .data
        .iter()
        .filter(|p| {
            !(p[..3].iter().all(|&v| v.abs() <= 1e-6) || p.iter().all(|&v| v >= 1.0 - 1e-6))
        })
        .count()
}

/// Black where `inside(x + ½, y + ½)`, white elsewhere, on a 200 × 200 canvas; also whether
/// any centre lies within `margin` px (by `distance`) of the boundary, where a flattened
/// outline could decide either way.
fn closed_form(
    inside: impl Fn(f64, f64) -> bool,
    near: impl Fn(f64, f64) -> bool,
) -> (Vec<bool>, bool) {
    let mut any_near = false;
    let mut out = Vec::new();
    for y in 0..200 {
        for x in 0..200 {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            any_near |= near(px, py);
            out.push(inside(px, py));
        }
    }
    (out, any_near)
}

/// The exact engine (and every other method, see below) draws an aliased rectangle and
/// circle as the closed-form inside test at pixel centres, pixel for pixel: the circle's
/// outline (16 cubic arcs, radial error 1e-7 of the radius, flattened to 1/1024 px) can
/// only decide centres within 1/512 px of the circle, and these have none.
#[test]
fn rect_and_circle_are_the_centre_test() {
    let rect = document(
        r#"<rect x="20.3" y="30.6" width="150.1" height="120.1" shape-rendering="crispEdges"/>"#,
    );
    let circle =
        document(r#"<circle cx="100.2" cy="99.7" r="80.1" shape-rendering="optimizeSpeed"/>"#);
    let cases = [
        (
            rect,
            closed_form(
                |x, y| (20.3..170.4).contains(&x) && (30.6..150.7).contains(&y),
                |_, _| false,
            ),
        ),
        (
            circle,
            closed_form(
                |x, y| (x - 100.2).hypot(y - 99.7) < 80.1,
                |x, y| ((x - 100.2).hypot(y - 99.7) - 80.1).abs() < 1.0 / 512.0,
            ),
        ),
    ];
    for (text, (want, near)) in cases {
        assert!(!near);
        let image = common::render_method(&parse(&text), "exact");
        let got: Vec<bool> = image.data.iter().map(|p| p[0] < 0.5).collect();
        let wrong = got.iter().zip(&want).filter(|(a, b)| a != b).count();
        assert_eq!(wrong, 0, "{text}");
        assert_eq!(grey(&image), 0);
    }
}

/// The cases compared with resvg: a body and the length of its boundary in px.
const CASES: &[(&str, &str, f64)] = &[
    (
        "rect",
        r#"<rect x="20.3" y="30.6" width="150.1" height="120.1" shape-rendering="crispEdges"/>"#,
        540.4,
    ),
    (
        "circle",
        r#"<circle cx="100.2" cy="99.7" r="80.1" shape-rendering="crispEdges"/>"#,
        503.3,
    ),
    (
        "rotated star, nonzero",
        r#"<path shape-rendering="crispEdges" transform="rotate(17 100 100)" fill-rule="nonzero"
             d="M100 10.2 L152.8 172.6 L14.6 72.3 L185.4 72.3 L47.2 172.6 Z"/>"#,
        // Five chords of the circle of radius 89.8, each 2 r sin 72°.
        5.0 * 2.0 * 89.8 * 0.951,
    ),
    (
        "rotated star, even-odd",
        r#"<path shape-rendering="crispEdges" transform="rotate(-23 100 100)" fill-rule="evenodd"
             d="M100 10.2 L152.8 172.6 L14.6 72.3 L185.4 72.3 L47.2 172.6 Z"/>"#,
        5.0 * 2.0 * 89.8 * 0.951,
    ),
    (
        "stroke",
        r#"<polyline shape-rendering="crispEdges" fill="none" stroke="black" stroke-width="5.3"
             points="12.2,170.1 60.4,24.3 101.7,183.9 188.1,36.6"/>"#,
        // Both sides of the three legs (153.6 + 164.9 + 170.8 px).
        2.0 * 489.3,
    ),
];

/// Aliased shapes against resvg (which fills them with tiny-skia's aliased rasteriser).
/// Where our and resvg's boundaries differ, pixel centres between them flip: the count is
/// about the area between the boundaries (one centre per px²). resvg truncates every point
/// to 1/64 px (26.6 fixed point) before filling, which moves an edge with unit normal `n`
/// by `|n·δ| ≤ (|n_x| + |n_y|)/64 ≤ √2/64` px; it steps each cubic in 2^k straight pieces
/// to about 1/8 px (tiny-skia's edge builder), and its circle is four cubics; ours is
/// within 1/1024 px. Bounds: perimeter × √2/64 px for straight outlines, perimeter ×
/// (√2/64 + 1/8) px with curves, plus 4 for the count's spread about the area. Drawn
/// antialiased instead, about every pixel the boundary crosses would be off: about the
/// perimeter.
#[test]
fn crisp_shapes_match_resvg_up_to_its_fixed_point() {
    let options = RenderOptions::default();
    for (i, &(name, body, perimeter)) in CASES.iter().enumerate() {
        let text = document(body);
        let scene = parse(&text);
        let ours = common::render_method(&scene, "exact");
        let theirs = render_resvg(&text, &scene, &options).unwrap();
        let n = flips(&ours, &theirs);
        let straight = std::f64::consts::SQRT_2 / 64.0;
        let step = if i == 1 {
            straight + 1.0 / 8.0
        } else {
            straight
        };
        let bound = (perimeter * step).ceil() as usize + 4;
        eprintln!(
            "{name}: {n} pixels flipped against resvg (bound {bound}), {} grey",
            grey(&ours)
        );
        assert_eq!(grey(&ours), 0, "{name}");
        assert!(n <= bound, "{name}: {n} > {bound}");
        // The bound tells the two apart: the same shape antialiased is off by more.
        let smooth = body.replace(r#"shape-rendering="crispEdges""#, "");
        let smooth = common::render_method(&parse(&document(&smooth)), "exact");
        let n = flips(&smooth, &theirs);
        eprintln!("{name}: antialiased, {n} pixels off");
        assert!(n > 2 * bound, "{name}: {n}");
    }
}

/// The methods of the property below.
const METHODS: &[&str] = &[
    "exact",
    "exact-scene",
    "abuffer:16:rgss",
    "ssaa:16:box",
    "point",
    "cone",
    "supersample:16:box",
];

/// Every pixel of `svg-fixtures/crisp-edges.svg` (opaque aliased shapes, both fill rules, a
/// stroke, on white) is white or one of its five colours, in every method; and the methods
/// agree pixel for pixel with `point`, whose rule they all follow.
#[test]
fn every_method_leaves_only_the_shape_colours() {
    let path = common::project_fixture("crisp-edges.svg");
    let scene = parse(&std::fs::read_to_string(path).unwrap());
    let colours: Vec<[f32; 4]> = [
        (255, 255, 255),
        (0, 0, 128),
        (139, 0, 0),
        (0, 128, 128),
        (128, 128, 0),
        (128, 0, 128),
    ]
    .iter()
    .map(|&(r, g, b)| [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0])
    .collect();
    let point = common::render_method(&scene, "point");
    for spec in METHODS {
        let image = common::render_method(&scene, spec);
        let seen = |c: &[f32; 4]| {
            image
                .data
                .iter()
                .filter(|p| (0..4).all(|k| (p[k] - c[k]).abs() <= 1e-6))
                .count()
        };
        let counts: Vec<usize> = colours.iter().map(seen).collect();
        let other = image.data.len() - counts.iter().sum::<usize>();
        eprintln!("{spec}: colour counts {counts:?}, {other} other");
        assert_eq!(other, 0, "{spec}");
        assert!(counts.iter().all(|&c| c > 100), "{spec}: {counts:?}");
        assert_eq!(common::max_channel_diff(&image, &point), 0.0, "{spec}");
    }
}

/// `shape-rendering` is inherited from groups; `geometricPrecision` and `auto` on a child
/// bring antialiasing back, and are drawn as resvg draws them.
#[test]
fn shape_rendering_is_inherited() {
    let text = document(
        r#"<g shape-rendering="crispEdges">
             <g><circle cx="50.2" cy="50.3" r="40.1"/></g>
             <circle cx="150.2" cy="50.3" r="40.1" shape-rendering="geometricPrecision"/>
             <circle cx="50.2" cy="150.3" r="40.1" shape-rendering="auto"/>
             <circle cx="150.2" cy="150.3" r="40.1" shape-rendering="inherit"/>
           </g>"#,
    );
    let scene = parse(&text);
    let flags: Vec<bool> = scene.shapes().iter().skip(1).map(|s| s.antialias).collect();
    assert_eq!(flags, [false, true, true, false]);
    let ours = common::render_method(&scene, "exact");
    // Grey pixels only in the two antialiased circles (right top, left bottom).
    let grey_at = |x0: u32, y0: u32| {
        (y0..y0 + 100)
            .flat_map(|y| (x0..x0 + 100).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = ours.pixel(x, y);
                p[0] > 1e-6 && p[0] < 1.0 - 1e-6
            })
            .count()
    };
    assert_eq!(grey_at(0, 0), 0);
    assert_eq!(grey_at(100, 100), 0);
    assert!(grey_at(100, 0) > 200, "{}", grey_at(100, 0));
    assert!(grey_at(0, 100) > 200);
    common::assert_like_the_references(&scene, &text);
}

/// A clip path still cuts an aliased shape (its own edge antialiased, as resvg draws a clip
/// whose content is not crisp), and a group opacity still applies.
#[test]
fn clips_and_opacity_apply_to_aliased_shapes() {
    let text = document(
        r#"<clipPath id="c"><circle cx="100" cy="100" r="70.3"/></clipPath>
           <g clip-path="url(#c)" opacity="0.6">
             <rect x="40.3" y="20.6" width="100.1" height="150.1" shape-rendering="crispEdges"/>
           </g>"#,
    );
    let scene = parse(&text);
    let theirs = render_resvg(&text, &scene, &RenderOptions::default()).unwrap();
    for spec in ["exact", "exact-scene", "abuffer:16:rgss", "cone"] {
        let ours = common::render_method(&scene, spec);
        let off = common::share_of_pixels_off(&ours.data, &theirs.data, 64.0 / 255.0);
        eprintln!("{spec}: {:.3}% of pixels off by 64/255", off * 100.0);
        assert!(off <= 0.005, "{spec}: {off}");
        // Inside the clip (row 100 is inside it from x = 29.7 to 170.3) the rectangle's
        // edge at x = 40.3 is crisp: column 39 white, 40 black at the group's opacity.
        assert!(ours.pixel(39, 100)[0] >= 1.0 - 1e-6, "{spec}");
        let p = ours.pixel(40, 100)[0];
        assert!((p - 0.4).abs() < 1e-3, "{spec}: {p}");
    }
    // The clip's own edge stays antialiased: grey pixels along the arc at the top.
    let ours = common::render_method(&scene, "exact");
    let grey = (0..200).filter(|&x| {
        let p = ours.pixel(x, 40)[0];
        p > 0.41 && p < 0.99
    });
    assert!(grey.count() >= 2);
}

/// The pixel runs of an aliased item are bounded by its segments' crossings of the pixel
/// rows and charged before they are made: a zig-zag of 8,000 segments each crossing all
/// 2,000 rows may have 1.6·10⁷ runs (192 MB), refused under a budget that holds the canvas
/// (64 MB of f32 RGBA) and the segments but not them, in every method; with room for them
/// it renders.
#[test]
fn aliased_runs_are_charged_to_the_budget() {
    let mut zigzag = prefilter::Path::new();
    zigzag.move_to(0.0, -1.0);
    for i in 0..8000 {
        let y = if i % 2 == 0 { 2001.0 } else { -1.0 };
        zigzag.line_to(0.7 + 0.25 * i as f64, y);
    }
    zigzag.close();
    let mut scene = Scene::new(2000.0, 2000.0);
    scene.push(prefilter::Shape {
        antialias: false,
        ..prefilter::Shape::fill(
            zigzag,
            prefilter::FillRule::EvenOdd,
            prefilter::Color::BLACK,
        )
    });
    let budget = |mb: u64| RenderOptions {
        max_memory: mb << 20,
        ..RenderOptions::default()
    };
    for spec in ["exact", "cone", "exact-scene", "abuffer:16:rgss"] {
        let method: prefilter::Method = spec.parse().unwrap();
        match prefilter::render(&scene, &method, &budget(150)) {
            Err(prefilter::Error::Budget(m)) => assert!(m.contains("pixel runs"), "{spec}: {m}"),
            other => panic!(
                "{spec}: expected a budget error, got {:?}",
                other.map(|_| ())
            ),
        }
        let image = prefilter::render(&scene, &method, &budget(600))
            .unwrap_or_else(|e| panic!("{spec}: {e}"));
        let grey = image
            .data
            .iter()
            .filter(|p| p[3] > 0.0 && p[3] < 1.0)
            .count();
        assert_eq!(grey, 0, "{spec}");
    }
}

/// `crispEdges` on a clip path's child is not drawn aliased (resvg aliases it): the reader
/// says so, and says nothing for an antialiased clip path.
#[test]
fn aliased_clip_children_are_reported() {
    let doc = |rendering: &str| {
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">
            <clipPath id="c"><circle cx="20" cy="20" r="13.3" shape-rendering="{rendering}"/></clipPath>
            <rect width="40" height="40" clip-path="url(#c)"/></svg>"#
        );
        prefilter::svg::parse(&text).unwrap().unsupported
    };
    let reported = doc("crispEdges");
    assert!(
        reported.iter().any(|k| k.contains("in a clip path")),
        "{reported:?}"
    );
    assert!(doc("geometricPrecision").is_empty());
}
