//! SVG input against independent truths: closed-form areas, hand-computed viewport
//! transforms, unit definitions, CSS colour values, and the error contract.
#![cfg(feature = "svg")]

use glam::{DAffine2, DVec2};
use prefilter::svg::{load, parse, Document};
use prefilter::{Color, ElementKind, Error, FillRule, Node, Path, PathEl, Scene, Shape, Style};
use prefilter::{LineCap, LineJoin};
use std::f64::consts::PI;

// ---------------------------------------------------------------- helpers

fn doc(body: &str) -> Document {
    let text = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="200" height="200">{body}</svg>"#
    );
    parse(&text).unwrap_or_else(|e| panic!("parse failed: {e}\n{text}"))
}

fn shapes(d: &Document) -> Vec<&Shape> {
    d.scene.shapes()
}

fn one(body: &str) -> Shape {
    let d = doc(body);
    let s = shapes(&d);
    assert_eq!(s.len(), 1, "expected one shape for {body}, got {s:#?}");
    s[0].clone()
}

/// Signed area enclosed by the path (contours closed implicitly), exact for Béziers: Green's
/// theorem with 3-point Gauss–Legendre, exact for the degree-5 integrand of a cubic.
fn area(p: &Path) -> f64 {
    let gl = [
        (0.5 - 0.5 * (0.6f64).sqrt(), 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + 0.5 * (0.6f64).sqrt(), 5.0 / 18.0),
    ];
    let cross = |a: DVec2, b: DVec2| a.x * b.y - a.y * b.x;
    let mut sum = 0.0;
    let (mut start, mut cur) = (DVec2::ZERO, DVec2::ZERO);
    for el in p.elements() {
        match *el {
            PathEl::MoveTo(q) => {
                sum += cross(cur, start);
                start = q;
                cur = q;
            }
            PathEl::LineTo(q) => {
                sum += cross(cur, q);
                cur = q;
            }
            PathEl::QuadTo(c, q) => {
                for (t, w) in gl {
                    let s = 1.0 - t;
                    let pt = s * s * cur + 2.0 * s * t * c + t * t * q;
                    let d = 2.0 * s * (c - cur) + 2.0 * t * (q - c);
                    sum += w * cross(pt, d);
                }
                cur = q;
            }
            PathEl::CubicTo(c1, c2, q) => {
                for (t, w) in gl {
                    let s = 1.0 - t;
                    let pt = s * s * s * cur
                        + 3.0 * s * s * t * c1
                        + 3.0 * s * t * t * c2
                        + t * t * t * q;
                    let d =
                        3.0 * s * s * (c1 - cur) + 6.0 * s * t * (c2 - c1) + 3.0 * t * t * (q - c2);
                    sum += w * cross(pt, d);
                }
                cur = q;
            }
            PathEl::Close => {
                sum += cross(cur, start);
                cur = start;
            }
        }
    }
    sum += cross(cur, start);
    sum / 2.0
}

/// Points along every curve of the path (for radial-error checks).
fn samples(p: &Path) -> Vec<DVec2> {
    let mut out = Vec::new();
    let mut cur = DVec2::ZERO;
    for el in p.elements() {
        match *el {
            PathEl::MoveTo(q) | PathEl::LineTo(q) => {
                out.push(q);
                cur = q;
            }
            PathEl::QuadTo(c, q) => {
                for i in 0..=32 {
                    let t = i as f64 / 32.0;
                    let s = 1.0 - t;
                    out.push(s * s * cur + 2.0 * s * t * c + t * t * q);
                }
                cur = q;
            }
            PathEl::CubicTo(c1, c2, q) => {
                for i in 0..=32 {
                    let t = i as f64 / 32.0;
                    let s = 1.0 - t;
                    out.push(
                        s * s * s * cur
                            + 3.0 * s * s * t * c1
                            + 3.0 * s * t * t * c2
                            + t * t * t * q,
                    );
                }
                cur = q;
            }
            PathEl::Close => {}
        }
    }
    out
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn assert_color(c: Color, r: f32, g: f32, b: f32, a: f32) {
    let tol = 1.0 / 255.0 + 1e-6;
    assert!(
        (c.r - r).abs() <= tol
            && (c.g - g).abs() <= tol
            && (c.b - b).abs() <= tol
            && (c.a - a).abs() <= tol,
        "colour {c:?} != ({r}, {g}, {b}, {a})"
    );
}

fn map(t: DAffine2, x: f64, y: f64) -> DVec2 {
    t.transform_point2(DVec2::new(x, y))
}

fn assert_point(p: DVec2, x: f64, y: f64) {
    assert!(
        close(p.x, x, 1e-9) && close(p.y, y, 1e-9),
        "{p:?} != ({x}, {y})"
    );
}

// ---------------------------------------------------------------- shapes

#[test]
fn basic_shapes_have_their_analytic_areas_and_bounds() {
    let s = one(r#"<rect x="10" y="20" width="30" height="40"/>"#);
    assert!(close(area(&s.path).abs(), 1200.0, 1e-9));
    let (lo, hi) = s.path.bounds().unwrap();
    assert_eq!((lo, hi), (DVec2::new(10.0, 20.0), DVec2::new(40.0, 60.0)));

    let s = one(r#"<circle cx="100" cy="90" r="50"/>"#);
    let exact = PI * 2500.0;
    assert!(((area(&s.path).abs() - exact) / exact).abs() < 1e-6);
    let (lo, hi) = s.path.bounds().unwrap();
    assert!(close(lo.x, 50.0, 1e-9) && close(hi.y, 140.0, 1e-9));
    for p in samples(&s.path) {
        assert!((p.distance(DVec2::new(100.0, 90.0)) - 50.0).abs() < 50.0 * 1e-6);
    }

    let s = one(r#"<ellipse cx="100" cy="100" rx="40" ry="20"/>"#);
    let exact = PI * 40.0 * 20.0;
    assert!(((area(&s.path).abs() - exact) / exact).abs() < 1e-6);

    let s = one(r#"<polygon points="0,0 100,0 0,50"/>"#);
    assert!(close(area(&s.path).abs(), 2500.0, 1e-9));
    assert_eq!(s.kind, ElementKind::Polygon);

    // Rounded corners remove (4 − π)·rx·ry; the cubic corners are within 1e-3 of that.
    let s = one(r#"<rect x="0" y="0" width="100" height="60" rx="10" ry="5"/>"#);
    let exact = 6000.0 - (4.0 - PI) * 50.0;
    assert!(
        close(area(&s.path).abs(), exact, 50.0 * 1e-3),
        "{}",
        area(&s.path)
    );
}

#[test]
fn shapes_keep_their_kind_and_parameters() {
    let s = one(r#"<rect x="1" y="2" width="30" height="40" ry="5"/>"#);
    assert_eq!(
        s.kind,
        ElementKind::Rect {
            x: 1.0,
            y: 2.0,
            width: 30.0,
            height: 40.0,
            rx: 5.0,
            ry: 5.0
        }
    );
    // rx is resolved from ry before clamping; each is then clamped to half its side.
    let s = one(r#"<rect width="160" height="80" rx="200"/>"#);
    assert_eq!(
        s.kind,
        ElementKind::Rect {
            x: 0.0,
            y: 0.0,
            width: 160.0,
            height: 80.0,
            rx: 80.0,
            ry: 40.0
        }
    );
    let s = one(r#"<rect width="10" height="10" rx="-3" ry="-3"/>"#);
    assert!(matches!(s.kind, ElementKind::Rect { rx, ry, .. } if rx == 0.0 && ry == 0.0));
    let s = one(r#"<circle cx="5" cy="6" r="7"/>"#);
    assert_eq!(
        s.kind,
        ElementKind::Circle {
            cx: 5.0,
            cy: 6.0,
            r: 7.0
        }
    );
    let s = one(r#"<ellipse cx="5" cy="6" ry="7"/>"#);
    assert_eq!(
        s.kind,
        ElementKind::Ellipse {
            cx: 5.0,
            cy: 6.0,
            rx: 7.0,
            ry: 7.0
        }
    );
    let s = one(r#"<ellipse cx="5" cy="6" rx="auto" ry="7"/>"#);
    assert_eq!(
        s.kind,
        ElementKind::Ellipse {
            cx: 5.0,
            cy: 6.0,
            rx: 7.0,
            ry: 7.0
        }
    );
    let s = one(r#"<line x1="1" y1="2" x2="3" y2="4" stroke="black"/>"#);
    assert_eq!(
        s.kind,
        ElementKind::Line {
            x1: 1.0,
            y1: 2.0,
            x2: 3.0,
            y2: 4.0
        }
    );
    assert!(matches!(s.style, Style::Stroke(_)), "a line has no fill");
    let s = one(r#"<polyline points="0 0 10 0 10 10 99" fill="none" stroke="red"/>"#);
    assert_eq!(s.kind, ElementKind::Polyline);
    assert_eq!(s.path.elements().len(), 3, "odd coordinate dropped");
    let s = one(r#"<path d="M0 0 L 10 0"/>"#);
    assert_eq!(s.kind, ElementKind::Path);
}

#[test]
fn degenerate_shapes_are_not_rendered() {
    for body in [
        r#"<rect width="0" height="10"/>"#,
        r#"<rect width="-5" height="10"/>"#,
        r#"<rect width="10"/>"#,
        r#"<circle r="0"/>"#,
        r#"<circle r="-3"/>"#,
        r#"<circle cx="3"/>"#,
        r#"<ellipse rx="-80" ry="-60"/>"#,
        r#"<polyline points="20 40 160" stroke="red"/>"#,
        r#"<polygon points="" stroke="red"/>"#,
        r#"<path d="" stroke="red"/>"#,
        r#"<path d="M 10 10" stroke="red"/>"#,
        r#"<path d="M 30 40 M 50 60" stroke="red"/>"#,
        r#"<path d="A 5 5 0 0 1 50 50"/>"#,
        r#"<rect width="10" height="10" transform="matrix(0 0 0 0 0 0)"/>"#,
        r#"<rect width="10" height="10" stroke="red" stroke-width="0" fill="none"/>"#,
    ] {
        assert!(shapes(&doc(body)).is_empty(), "{body} should draw nothing");
    }
}

// ---------------------------------------------------------------- path data

fn path_of(d: &str) -> Path {
    one(&format!(r#"<path d="{d}"/>"#)).path
}

#[test]
fn relative_and_absolute_commands_agree() {
    let abs = path_of("M 10 10 L 20 10 H 30 V 20 C 30 30 20 30 20 20 Q 15 15 10 20 Z");
    let rel = path_of("m 10 10 l 10 0 h 10 v 10 c 0 10 -10 10 -10 0 q -5 -5 -10 0 z");
    let implicit = path_of("M10,10 20,10 30 10 30 20C30 30 20 30 20 20Q15 15 10 20z");
    assert_eq!(abs, rel);
    assert_eq!(abs, implicit);
    assert!(matches!(abs.elements()[0], PathEl::MoveTo(p) if p == DVec2::new(10.0, 10.0)));
}

#[test]
fn smooth_commands_reflect_the_previous_control_point() {
    let p = path_of("M0 0 C 10 0 20 10 20 20 S 30 40 40 40");
    assert_eq!(
        p.elements()[2],
        PathEl::CubicTo(
            DVec2::new(20.0, 30.0),
            DVec2::new(30.0, 40.0),
            DVec2::new(40.0, 40.0)
        )
    );
    // S after a non-cubic: the first control point is the current point.
    let p = path_of("M0 0 L 10 0 S 20 10 30 10");
    assert_eq!(
        p.elements()[2],
        PathEl::CubicTo(
            DVec2::new(10.0, 0.0),
            DVec2::new(20.0, 10.0),
            DVec2::new(30.0, 10.0)
        )
    );
    let p = path_of("M0 0 Q 10 10 20 0 T 40 0 t 20 0");
    assert_eq!(
        p.elements()[2],
        PathEl::QuadTo(DVec2::new(30.0, -10.0), DVec2::new(40.0, 0.0))
    );
    assert_eq!(
        p.elements()[3],
        PathEl::QuadTo(DVec2::new(50.0, 10.0), DVec2::new(60.0, 0.0))
    );
    let p = path_of("M 30 30 T 40 140");
    assert_eq!(
        p.elements()[1],
        PathEl::QuadTo(DVec2::new(30.0, 30.0), DVec2::new(40.0, 140.0))
    );
}

#[test]
fn drawing_after_close_starts_at_the_subpath_start() {
    let p = path_of("M 10 10 L 10 20 L 20 10 z L 100 100");
    assert_eq!(p.elements()[4], PathEl::MoveTo(DVec2::new(10.0, 10.0)));
    assert_eq!(p.elements()[5], PathEl::LineTo(DVec2::new(100.0, 100.0)));
    // A relative moveto after close is relative to the subpath start.
    let p = path_of("M 10 10 L 20 20 z m 5 5 l 1 1");
    assert_eq!(p.elements()[3], PathEl::MoveTo(DVec2::new(15.0, 15.0)));
}

#[test]
fn path_data_after_an_error_is_dropped() {
    let p = path_of("M 10 10 L 20 20 L 30 oops 40 40");
    assert_eq!(p.elements().len(), 2);
}

#[test]
fn full_circle_from_two_arcs_has_area_pi_r_squared() {
    for r in [1.0, 100.0, 12345.0] {
        let d = format!(
            "M 0 {r} A {r} {r} 0 0 1 {d} {r} A {r} {r} 0 0 1 0 {r} Z",
            d = 2.0 * r
        );
        let p = path_of(&d);
        let exact = PI * r * r;
        let rel = (area(&p).abs() - exact).abs() / exact;
        assert!(rel < 1e-6, "r={r}: relative area error {rel}");
        for q in samples(&p) {
            let e = (q.distance(DVec2::new(r, r)) - r).abs();
            assert!(e < 1e-6 * r, "radial error {e} at r={r}");
        }
    }
}

#[test]
fn arcs_follow_flags_rotation_and_radius_scaling() {
    // Half circles above and below the chord from (0,0) to (100,0), by sweep flag.
    let up = path_of("M 0 0 A 50 50 0 0 0 100 0");
    let down = path_of("M 0 0 A 50 50 0 0 1 100 0");
    let (lo, hi) = up.bounds().unwrap();
    assert!(lo.y >= -1e-9 && close(hi.y, 50.0 * 4.0 / 3.0 * 1.0, 20.0));
    let (lo2, _) = down.bounds().unwrap();
    assert!(lo2.y < -40.0);
    // Radii too small are scaled up: still a half circle of radius 50.
    let p = path_of("M 0 0 A 1 1 0 0 1 100 0 Z");
    assert!(((area(&p).abs() - PI * 1250.0) / (PI * 1250.0)).abs() < 1e-6);
    // A rotated ellipse: half of an ellipse with radii 50 and 20 whose major axis is the chord.
    let p = path_of("M 0 0 A 50 20 0 0 1 100 0 Z");
    assert!(((area(&p).abs() - PI * 500.0) / (PI * 500.0)).abs() < 1e-6);
    let p = path_of("M 0 0 A 50 20 90 1 1 0 100 Z");
    assert!(((area(&p).abs() - PI * 500.0) / (PI * 500.0)).abs() < 1e-6);
    // Large-arc: three quarters of a circle of radius 50 centred on (50, 50) or (0, 0)…
    let small = path_of("M 50 0 A 50 50 0 0 1 0 50 L 0 0 Z");
    let large = path_of("M 50 0 A 50 50 0 1 1 0 50 L 0 0 Z");
    assert!(close(area(&small).abs(), PI * 2500.0 / 4.0, 1e-3));
    assert!(close(area(&large).abs(), PI * 2500.0 * 0.75 + 2500.0, 1e-3));
    // Zero radius: a straight line.
    let p = path_of("M 0 0 A 0 10 0 0 1 100 0");
    assert_eq!(p.elements()[1], PathEl::LineTo(DVec2::new(100.0, 0.0)));
}

#[test]
fn packed_arc_flags_parse_like_spaced_ones() {
    let a = path_of("M10-20A5.5.3-4 010-.1");
    let b = path_of("M 10 -20 A 5.5 0.3 -4 0 1 0 -0.1");
    assert_eq!(a, b);
    assert!(a.elements().len() > 1);
}

// ---------------------------------------------------------------- viewport and units

fn root(attrs: &str, body: &str) -> Document {
    parse(&format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" {attrs}>{body}</svg>"#
    ))
    .unwrap()
}

#[test]
fn view_box_and_preserve_aspect_ratio_map_known_points() {
    let rect = r#"<rect width="100" height="100"/>"#;
    // Canvas 200 × 100, viewBox 100 × 100: meet scales by 1, slice by 2.
    let cases: &[(&str, f64, f64, f64, f64)] = &[
        ("xMinYMin meet", 1.0, 1.0, 0.0, 0.0),
        ("xMidYMid meet", 1.0, 1.0, 50.0, 0.0),
        ("xMaxYMax meet", 1.0, 1.0, 100.0, 0.0),
        ("xMinYMin slice", 2.0, 2.0, 0.0, 0.0),
        ("xMidYMid slice", 2.0, 2.0, 0.0, -50.0),
        ("xMidYMax slice", 2.0, 2.0, 0.0, -100.0),
        ("xMaxYMid slice", 2.0, 2.0, 0.0, -50.0),
        ("none", 2.0, 1.0, 0.0, 0.0),
    ];
    for &(par, sx, sy, tx, ty) in cases {
        let d = root(
            &format!(
                r#"width="200" height="100" viewBox="0 0 100 100" preserveAspectRatio="{par}""#
            ),
            rect,
        );
        assert_eq!((d.scene.width, d.scene.height), (200.0, 100.0));
        let t = shapes(&d)[0].transform;
        assert_point(map(t, 0.0, 0.0), tx, ty);
        assert_point(map(t, 100.0, 100.0), tx + 100.0 * sx, ty + 100.0 * sy);
    }
    // A viewBox origin is moved to the canvas origin; the default is xMidYMid meet.
    let d = root(r#"width="100" height="300" viewBox="-50 10 100 100""#, rect);
    let t = shapes(&d)[0].transform;
    assert_point(map(t, -50.0, 10.0), 0.0, 100.0);
}

#[test]
fn scene_size_comes_from_width_height_or_view_box() {
    let d = root(r#"viewBox="0 0 300 150""#, "");
    assert_eq!((d.scene.width, d.scene.height), (300.0, 150.0));
    let d = root(r#"width="600" viewBox="0 0 300 150""#, "");
    assert_eq!((d.scene.width, d.scene.height), (600.0, 300.0));
    let d = root("", "");
    assert_eq!((d.scene.width, d.scene.height), (100.0, 100.0));
    let d = root(r#"width="612pt" height="792pt" viewBox="0 0 612 792""#, "");
    assert!(close(d.scene.width, 816.0, 1e-9) && close(d.scene.height, 1056.0, 1e-9));
    let d = root(r#"width="1in" height="2.54cm""#, "");
    assert!(close(d.scene.width, 96.0, 1e-9) && close(d.scene.height, 96.0, 1e-9));
}

#[test]
fn units_convert_to_user_units() {
    let x_of = |v: &str| -> f64 {
        let s = one(&format!(
            r#"<g font-size="10"><rect x="{v}" width="1" height="1"/></g>"#
        ));
        match s.kind {
            ElementKind::Rect { x, .. } => x,
            k => panic!("{k:?}"),
        }
    };
    for (v, px) in [
        ("1in", 96.0),
        ("72pt", 96.0),
        ("6pc", 96.0),
        ("2.54cm", 96.0),
        ("25.4mm", 96.0),
        ("96px", 96.0),
        ("96", 96.0),
        ("3em", 30.0),
        ("3ex", 15.0),
        ("25%", 50.0),
        ("10vw", 20.0),
        ("1e2", 100.0),
        (".5E1", 5.0),
    ] {
        assert!(
            close(x_of(v), px, 1e-9),
            "{v} → {} (expected {px})",
            x_of(v)
        );
    }
    // Default font size is 16; percentages of other lengths use the normalised diagonal.
    let s = one(r#"<rect width="2em" height="1"/>"#);
    assert!(matches!(s.kind, ElementKind::Rect { width, .. } if close(width, 32.0, 1e-12)));
    let d = root(r#"width="300" height="400""#, r#"<circle r="10%"/>"#);
    let r = ((300.0f64 * 300.0 + 400.0 * 400.0) / 2.0).sqrt() / 10.0;
    assert!(matches!(shapes(&d)[0].kind, ElementKind::Circle { r: rr, .. } if close(rr, r, 1e-9)));
    // Percentages refer to the viewBox when there is one.
    let d = root(
        r#"width="400" height="400" viewBox="0 0 200 100""#,
        r#"<rect width="50%" height="50%"/>"#,
    );
    assert!(
        matches!(shapes(&d)[0].kind, ElementKind::Rect { width, height, .. } if width == 100.0 && height == 50.0)
    );
}

// ---------------------------------------------------------------- colours and paint

fn fill_color(fill: &str) -> Option<Color> {
    let d = doc(&format!(r#"<rect width="10" height="10" fill="{fill}"/>"#));
    shapes(&d).first().and_then(|s| s.paint.solid())
}

#[test]
fn css_colours_in_every_form() {
    let cases: &[(&str, [f32; 4])] = &[
        ("#f00", [1.0, 0.0, 0.0, 1.0]),
        ("#F00", [1.0, 0.0, 0.0, 1.0]),
        ("#f008", [1.0, 0.0, 0.0, 136.0 / 255.0]),
        ("#00ff00", [0.0, 1.0, 0.0, 1.0]),
        ("#00800080", [0.0, 128.0 / 255.0, 0.0, 128.0 / 255.0]),
        ("rgb(0, 127, 255)", [0.0, 127.0 / 255.0, 1.0, 1.0]),
        ("rgb(100%, 50%, 0%)", [1.0, 0.5, 0.0, 1.0]),
        ("rgba(0, 127, 0, 0.5)", [0.0, 127.0 / 255.0, 0.0, 0.5]),
        ("rgba(100%,0%,0%,.25)", [1.0, 0.0, 0.0, 0.25]),
        ("hsl(120, 100%, 50%)", [0.0, 1.0, 0.0, 1.0]),
        ("hsl(0, 100%, 25%)", [0.5, 0.0, 0.0, 1.0]),
        ("hsla(240, 100%, 50%, 0.5)", [0.0, 0.0, 1.0, 0.5]),
        ("green", [0.0, 128.0 / 255.0, 0.0, 1.0]),
        (
            "cornflowerblue",
            [100.0 / 255.0, 149.0 / 255.0, 237.0 / 255.0, 1.0],
        ),
    ];
    for (text, [r, g, b, a]) in cases {
        let c = fill_color(text).unwrap_or_else(|| panic!("{text} drew nothing"));
        assert_color(c, *r, *g, *b, *a);
    }
    assert_eq!(fill_color("transparent"), None);
    assert_eq!(fill_color("none"), None);
    // An invalid colour is ignored: the inherited (initial) black is used.
    assert_color(fill_color("#12").unwrap(), 0.0, 0.0, 0.0, 1.0);
}

#[test]
fn opacities_fold_into_alpha() {
    let s = one(r#"<rect width="10" height="10" fill="red" fill-opacity="0.5"/>"#);
    assert_color(s.paint.solid().unwrap(), 1.0, 0.0, 0.0, 0.5);
    let s = one(r#"<rect width="10" height="10" fill="rgba(255,0,0,0.5)" fill-opacity="50%"/>"#);
    assert!((s.paint.solid().unwrap().a - 0.25).abs() < 0.003);
    let s =
        one(r#"<rect width="10" height="10" fill="none" stroke="blue" stroke-opacity="0.25"/>"#);
    assert_color(s.paint.solid().unwrap(), 0.0, 0.0, 1.0, 0.25);
    // Element opacity with one paint folds into its alpha; with two it is a layer.
    let s = one(r#"<rect width="10" height="10" fill="red" opacity="0.5"/>"#);
    assert_color(s.paint.solid().unwrap(), 1.0, 0.0, 0.0, 0.5);
    let d = doc(r#"<rect width="10" height="10" fill="red" stroke="blue" opacity="0.5"/>"#);
    match &d.scene.root.children[..] {
        [Node::Group(g)] => {
            assert_eq!(g.opacity, 0.5);
            assert_eq!(g.children.len(), 2);
        }
        other => panic!("{other:#?}"),
    }
    // opacity is clamped; an invalid value is ignored.
    assert!(shapes(&doc(r#"<rect width="10" height="10" opacity="-5"/>"#)).is_empty());
    assert_eq!(
        one(r#"<rect width="10" height="10" opacity="0.1mm"/>"#)
            .paint
            .solid()
            .unwrap()
            .a,
        1.0
    );
}

#[test]
fn fill_and_stroke_make_two_shapes_in_paint_order() {
    let d = doc(r#"<rect width="10" height="10" fill="green" stroke="blue" stroke-width="2"/>"#);
    let s = shapes(&d);
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].style, Style::Fill(FillRule::NonZero));
    assert!(matches!(&s[1].style, Style::Stroke(k) if k.width == 2.0));
    let d =
        doc(r#"<rect width="10" height="10" fill="green" stroke="blue" paint-order="stroke"/>"#);
    let s = shapes(&d);
    assert!(matches!(s[0].style, Style::Stroke(_)));
    assert!(matches!(s[1].style, Style::Fill(_)));
    let d = doc(
        r#"<rect width="10" height="10" fill="green" stroke="blue" style="paint-order: stroke fill"/>"#,
    );
    assert!(matches!(shapes(&d)[0].style, Style::Stroke(_)));
}

#[test]
fn stroke_properties() {
    let s = one(
        r#"<path d="M0 0 L 10 0" fill="none" stroke="red" stroke-width="3" stroke-linecap="round"
            stroke-linejoin="bevel" stroke-miterlimit="10" stroke-dasharray="5, 10 15" stroke-dashoffset="2"/>"#,
    );
    let Style::Stroke(k) = &s.style else { panic!() };
    assert_eq!(
        (k.width, k.cap, k.join, k.miter_limit),
        (3.0, LineCap::Round, LineJoin::Bevel, 10.0)
    );
    assert_eq!(*k.dashes, [5.0, 10.0, 15.0, 5.0, 10.0, 15.0]);
    assert_eq!(k.dash_offset, 2.0);
    let dashes = |v: &str| {
        let s = one(&format!(
            r#"<path d="M0 0 L 10 0" stroke="red" fill="none" stroke-dasharray="{v}"/>"#
        ));
        match s.style {
            Style::Stroke(k) => k.dashes.to_vec(),
            _ => panic!(),
        }
    };
    assert_eq!(dashes("none"), Vec::<f64>::new());
    assert_eq!(dashes("0 0"), Vec::<f64>::new());
    assert_eq!(dashes("5 -1"), Vec::<f64>::new());
    assert_eq!(dashes("1%"), vec![2.0, 2.0]);
    for (join, expect) in [
        ("miter-clip", LineJoin::Miter),
        ("arcs", LineJoin::Miter),
        ("round", LineJoin::Round),
    ] {
        let s = one(&format!(
            r#"<path d="M0 0 L 10 0" stroke="red" fill="none" stroke-linejoin="{join}"/>"#
        ));
        assert!(matches!(s.style, Style::Stroke(ref k) if k.join == expect));
    }
    // Invalid values are ignored; stroke-width percentages use the normalised diagonal.
    let s = one(
        r#"<path d="M0 0 L 10 0" stroke="red" fill="none" stroke-miterlimit="0.5" stroke-linecap="miter" stroke-width="10%"/>"#,
    );
    let Style::Stroke(k) = &s.style else { panic!() };
    assert_eq!((k.miter_limit, k.cap), (4.0, LineCap::Butt));
    assert!(close(k.width, 20.0, 1e-9));
}

#[test]
fn patterns_that_cannot_paint_use_their_fallback() {
    // A gradient without stops paints nothing (its fallback is for a missing element);
    // a pattern without size or content draws its fallback (as resvg does).
    let d = doc(r#"<defs><linearGradient id="g"/><pattern id="p"/></defs>
        <rect width="10" height="10" fill="url(#g) red"/>
        <rect width="10" height="10" fill="url(#p) lime"/>
        <rect width="10" height="10" fill="url(#p)"/>
        <rect width="10" height="10" fill="url(#missing) blue"/>
        <rect width="10" height="10" fill="url('#missing')"/>"#);
    let s = shapes(&d);
    assert_eq!(s.len(), 2);
    assert_color(s[0].paint.solid().unwrap(), 0.0, 1.0, 0.0, 1.0);
    assert_color(s[1].paint.solid().unwrap(), 0.0, 0.0, 1.0, 1.0);
    assert!(d.unsupported.is_empty());
}

// ---------------------------------------------------------------- style and inheritance

#[test]
fn style_attribute_overrides_presentation_attributes() {
    let s = one(
        r#"<rect width="10" height="10" fill="red" style="fill: blue; fill-opacity:.5 !important"/>"#,
    );
    assert_color(s.paint.solid().unwrap(), 0.0, 0.0, 1.0, 0.5);
    let s = one(r#"<rect width="10" height="10" style="/* note */ fill:lime;;"/>"#);
    assert_color(s.paint.solid().unwrap(), 0.0, 1.0, 0.0, 1.0);
}

#[test]
fn style_sheets_with_simple_selectors() {
    let d = doc(
        r#"<style>rect { fill: red } .a { fill: lime } #b { fill: blue } .a.c { stroke: black }</style>
        <rect width="1" height="1"/>
        <rect class="a" width="1" height="1" fill="yellow"/>
        <rect id="b" class="a" width="1" height="1"/>
        <rect class="a" width="1" height="1" style="fill: white"/>
        <rect class="c a" width="1" height="1"/>"#,
    );
    let s = shapes(&d);
    assert_color(s[0].paint.solid().unwrap(), 1.0, 0.0, 0.0, 1.0);
    assert_color(s[1].paint.solid().unwrap(), 0.0, 1.0, 0.0, 1.0);
    assert_color(s[2].paint.solid().unwrap(), 0.0, 0.0, 1.0, 1.0);
    assert_color(s[3].paint.solid().unwrap(), 1.0, 1.0, 1.0, 1.0);
    assert!(matches!(s[5].style, Style::Stroke(_)));
    assert!(d.unsupported.is_empty(), "{:?}", d.unsupported);
    let d = doc(
        r#"<style>g > rect { fill: red } rect:hover { fill: blue }</style><rect width="1" height="1"/>"#,
    );
    assert_eq!(d.unsupported, vec!["style element"]);
    assert_color(shapes(&d)[0].paint.solid().unwrap(), 0.0, 0.0, 0.0, 1.0);
}

#[test]
fn properties_inherit_but_opacity_does_not() {
    let d = doc(
        r#"<g fill="red" stroke="blue" stroke-width="3" fill-rule="evenodd" opacity="0.5" color="lime">
             <rect width="10" height="10"/>
             <rect width="10" height="10" fill="currentColor" stroke="inherit" stroke-width="inherit"/>
           </g>"#,
    );
    let [Node::Group(g)] = &d.scene.root.children[..] else {
        panic!("{:#?}", d.scene)
    };
    assert_eq!(g.opacity, 0.5);
    let s: Vec<&Shape> = g
        .children
        .iter()
        .map(|n| match n {
            Node::Shape(s) => s,
            _ => panic!(),
        })
        .collect();
    assert_eq!(s.len(), 4);
    assert_eq!(s[0].style, Style::Fill(FillRule::EvenOdd));
    assert_color(s[0].paint.solid().unwrap(), 1.0, 0.0, 0.0, 1.0);
    assert!(matches!(&s[1].style, Style::Stroke(k) if k.width == 3.0));
    assert_color(s[2].paint.solid().unwrap(), 0.0, 1.0, 0.0, 1.0);
    assert_color(s[3].paint.solid().unwrap(), 0.0, 0.0, 1.0, 1.0);
    // fill-opacity is inherited, not accumulated.
    let s = one(r#"<g fill-opacity="0.5"><rect width="1" height="1" fill-opacity="0.5"/></g>"#);
    assert_eq!(s.paint.solid().unwrap().a, 0.5);
    // currentColor follows the color of the element that draws.
    let s =
        one(r#"<g fill="currentColor" color="red"><rect width="1" height="1" color="blue"/></g>"#);
    assert_color(s.paint.solid().unwrap(), 0.0, 0.0, 1.0, 1.0);
}

#[test]
fn hidden_and_undisplayed_elements_do_not_draw() {
    assert!(shapes(&doc(
        r#"<rect width="10" height="10" visibility="hidden"/>"#
    ))
    .is_empty());
    assert!(shapes(&doc(
        r#"<rect width="10" height="10" visibility="collapse"/>"#
    ))
    .is_empty());
    assert!(shapes(&doc(
        r#"<g display="none"><rect width="10" height="10"/></g>"#
    ))
    .is_empty());
    assert!(shapes(&doc(
        r#"<rect width="10" height="10" style="display:none"/>"#
    ))
    .is_empty());
    // A visible child of a hidden group draws.
    let d = doc(
        r#"<g visibility="hidden"><rect width="1" height="1"/><rect width="2" height="2" visibility="visible"/></g>"#,
    );
    assert_eq!(shapes(&d).len(), 1);
}

// ---------------------------------------------------------------- structure

#[test]
fn transforms_compose_in_f64() {
    let s = one(
        r#"<g transform="translate(10 20) scale(2)"><rect width="1" height="1" transform="rotate(90 1 1) skewX(0) matrix(1 0 0 1 0.5 0)"/></g>"#,
    );
    // rotate(90, 1, 1) maps (0.5, 0) → (2, 0.5); then scale 2 and translate.
    assert_point(map(s.transform, 0.0, 0.0), 14.0, 21.0);
    let s = one(r#"<rect width="1" height="1" transform="skewX(45)"/>"#);
    assert_point(map(s.transform, 0.0, 1.0), 1.0, 1.0);
    let s = one(r#"<rect width="1" height="1" transform="skewY(45) translate(1)"/>"#);
    assert_point(map(s.transform, 0.0, 0.0), 1.0, 1.0);
    // Tiny offsets survive far from the origin (f32 would lose them).
    let s = one(r#"<rect width="1" height="1" transform="translate(10000000.125 0)"/>"#);
    assert_eq!(map(s.transform, 0.0, 0.0).x, 10000000.125);
}

#[test]
fn use_and_symbol_placement() {
    let d = doc(r##"<defs>
             <symbol id="s" viewBox="0 0 10 10"><rect width="10" height="10"/></symbol>
             <g id="g"><circle r="1" fill="red"/></g>
           </defs>
           <use href="#s" x="5" y="5" width="20" height="20"/>
           <use xlink:href="#g" x="100" y="50" transform="scale(2)" fill="blue"/>"##);
    let s = shapes(&d);
    assert_eq!(s.len(), 2);
    assert_point(map(s[0].transform, 0.0, 0.0), 5.0, 5.0);
    assert_point(map(s[0].transform, 10.0, 10.0), 25.0, 25.0);
    assert_point(map(s[1].transform, 0.0, 0.0), 200.0, 100.0);
    assert_color(s[1].paint.solid().unwrap(), 1.0, 0.0, 0.0, 1.0);
    // A symbol draws only through use; style inherits from the use element.
    let d = doc(
        r##"<symbol id="s"><rect width="1" height="1"/></symbol><use href="#s" fill="lime" opacity="0.5"/>"##,
    );
    let s = shapes(&d);
    assert_eq!(s.len(), 1);
    assert_color(s[0].paint.solid().unwrap(), 0.0, 1.0, 0.0, 0.5);
}

#[test]
fn use_cycles_are_skipped() {
    let d = doc(
        r##"<g id="a"><rect width="1" height="1"/><use href="#a"/></g>
           <use id="self" href="#self"/>
           <g id="p"><use href="#q"/></g><g id="q"><use href="#p"/><rect width="2" height="2"/></g>"##,
    );
    // a: 1 rect. p → q → (p skipped) + rect; q: rect + p → (q skipped).
    assert_eq!(shapes(&d).len(), 3);
}

#[test]
fn nested_svg_establishes_a_viewport() {
    let d = doc(
        r#"<svg x="10" y="20" width="50" height="50" viewBox="0 0 10 10">
             <rect width="10" height="10"/><rect width="50%" height="10%"/>
           </svg>
           <svg x="10" width="0" height="50"><rect width="1" height="1"/></svg>"#,
    );
    let s = shapes(&d);
    assert_eq!(s.len(), 2);
    assert_point(map(s[0].transform, 0.0, 0.0), 10.0, 20.0);
    assert_point(map(s[0].transform, 10.0, 10.0), 60.0, 70.0);
    assert!(
        matches!(s[1].kind, ElementKind::Rect { width, height, .. } if width == 5.0 && height == 1.0)
    );
}

#[test]
fn switch_picks_the_first_child_that_passes() {
    let d = doc(r#"<switch>
             <rect systemLanguage="fr" width="1" height="1" fill="red"/>
             <rect requiredExtensions="http://example.org/x" width="1" height="1" fill="red"/>
             <rect systemLanguage="de, en-US" width="1" height="1" fill="lime"/>
             <rect width="1" height="1" fill="red"/>
           </switch>"#);
    let s = shapes(&d);
    assert_eq!(s.len(), 1);
    assert_color(s[0].paint.solid().unwrap(), 0.0, 1.0, 0.0, 1.0);
}

#[test]
fn anchors_draw_like_groups() {
    let d = doc(r#"<a href="https://example.org"><rect width="1" height="1"/></a>"#);
    assert_eq!(shapes(&d).len(), 1);
}

#[test]
fn unsupported_kinds_are_listed_once_each() {
    let d = doc(r#"<title>t</title><desc>d</desc><metadata><x/></metadata>
           <text>one</text><text>two</text><foreignObject width="1" height="1"/>
           <defs><filter id="f"/><clipPath id="c"/><mask id="m"/><marker id="k"/></defs>
           <rect width="1" height="1" filter="url(#f)"/>
           <rect width="1" height="1" clip-path="url(#c)" mask="url(#m)"/>
           <path d="M0 0 L 1 1" stroke="red" marker-end="url(#k)"/>
           <text>three</text>
           <foreignObject width="1" height="1"/>"#);
    assert_eq!(d.unsupported, vec!["text", "foreignObject", "filter"]);
    // The shapes still draw (without the effect).
    assert_eq!(shapes(&d).len(), 4);
    // Foreign-namespace elements and references to nothing are not reported.
    let d = parse(
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:s="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd">
             <s:namedview/><rect width="1" height="1" filter="url(#nothing)"/></svg>"#,
    )
    .unwrap();
    assert!(d.unsupported.is_empty());
    assert_eq!(shapes(&d).len(), 1);
}

#[test]
fn deep_nesting_does_not_overflow_the_stack() {
    let n = 2000;
    let body = format!(
        "{}<rect width=\"1\" height=\"1\"/>{}",
        "<g>".repeat(n),
        "</g>".repeat(n)
    );
    let d = doc(&body);
    assert_eq!(shapes(&d).len(), 1);
    // Layers (groups with opacity) that deep are refused with an error, not a crash.
    let body = format!(
        "{}<rect width=\"1\" height=\"1\"/>{}",
        "<g opacity=\"0.9\"><rect width=\"1\" height=\"1\"/>".repeat(n),
        "</g>".repeat(n)
    );
    let text = format!(r#"<svg xmlns="http://www.w3.org/2000/svg">{body}</svg>"#);
    match parse(&text) {
        Ok(d) => assert_eq!(d.scene.shapes().len(), n + 1),
        Err(e) => assert!(matches!(e, Error::Svg(_)), "{e:?}"),
    }
}

// ---------------------------------------------------------------- errors

fn err(text: &str) -> Error {
    match parse(text) {
        Ok(d) => panic!("expected an error, got {:#?}", d.scene),
        Err(e) => e,
    }
}

#[test]
fn malformed_or_non_svg_input_is_an_svg_error() {
    assert!(matches!(
        err("<svg xmlns='http://www.w3.org/2000/svg'><rect></svg>"),
        Error::Svg(_)
    ));
    assert!(matches!(err(""), Error::Svg(_)));
    assert!(matches!(err("not xml at all"), Error::Svg(_)));
    let Error::Svg(m) = err("<html><body/></html>") else {
        panic!()
    };
    assert!(m.contains("root element is <html>, not <svg>"), "{m}");
    assert!(matches!(
        err("<svg xmlns='http://example.org/other'/>"),
        Error::Svg(_)
    ));
    // No namespace at all is accepted.
    assert!(parse("<svg width='10' height='10'><rect width='1' height='1'/></svg>").is_ok());
}

#[test]
fn non_finite_numbers_are_invalid_numbers() {
    for text in [
        r#"<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 1e999 0"/></svg>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg"><path d="M 1e308 0 l 1e308 0"/></svg>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="1e400" height="10"/>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1e999 10"/>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg"><rect width="1e999" height="10"/></svg>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg"><polygon points="0 0 1e999 0 1 1"/></svg>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg"><g transform="scale(1e999)"><rect width="1" height="1"/></g></svg>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg"><g transform="scale(1e300) scale(1e300)"><rect width="1" height="1"/></g></svg>"#,
        r#"<svg xmlns="http://www.w3.org/2000/svg"><rect width="1" height="1" stroke="red" stroke-width="1e999"/></svg>"#,
    ] {
        assert!(
            matches!(err(text), Error::InvalidNumber(_)),
            "{text}: {:?}",
            err(text)
        );
    }
}

fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("prefilter-svg-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn load_reports_io_empty_binary_and_non_svg_files() {
    let missing = std::path::Path::new("/nonexistent/dir/missing.svg");
    match load(missing) {
        Err(Error::Io(m)) => assert!(m.contains("missing.svg"), "{m}"),
        other => panic!("{other:?}"),
    }
    match load(&temp_file("empty.svg", b"")) {
        Err(Error::Svg(m)) => assert!(m.contains("empty"), "{m}"),
        other => panic!("{other:?}"),
    }
    match load(&temp_file(
        "binary.svg",
        &[0x89, b'P', b'N', b'G', 0xff, 0xfe, 0x00, 0x01],
    )) {
        Err(Error::Svg(m)) => assert!(m.contains("UTF-8"), "{m}"),
        other => panic!("{other:?}"),
    }
    match load(&temp_file("html.svg", b"<html/>")) {
        Err(Error::Svg(m)) => assert!(m.contains("not <svg>"), "{m}"),
        other => panic!("{other:?}"),
    }
    let ok = load(&temp_file(
        "ok.svg",
        "\u{feff}<svg xmlns='http://www.w3.org/2000/svg'/>".as_bytes(),
    ));
    assert!(ok.is_ok(), "{ok:?}");
    let _ = std::fs::remove_dir_all(temp_file("x", b"").parent().unwrap());
}

// ---------------------------------------------------------------- fixtures

fn fixture_dir() -> Option<std::path::PathBuf> {
    let dir = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/fixtures"));
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var_os("CI").is_some() {
        panic!(
            "fixtures missing at {} (required when CI is set)",
            dir.display()
        );
    }
    eprintln!("skipping: fixtures not found at {}", dir.display());
    None
}

fn svg_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            svg_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "svg") {
            out.push(p);
        }
    }
}

#[test]
fn every_fixture_parses() {
    let Some(dir) = fixture_dir() else { return };
    let mut files = Vec::new();
    svg_files(&dir, &mut files);
    assert!(files.len() >= 150, "only {} fixtures found", files.len());
    for f in &files {
        let d = load(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(
            d.scene.width > 0.0 && d.scene.height > 0.0,
            "{}",
            f.display()
        );
        let known: &[&str] = &[];
        assert!(
            d.unsupported.iter().all(|k| known.contains(&k.as_str())),
            "{}: {:?}",
            f.display(),
            d.unsupported
        );
        for s in d.scene.shapes() {
            assert!(
                s.path.is_finite() && s.transform.is_finite(),
                "{}",
                f.display()
            );
        }
    }
}

#[test]
fn scenes_have_the_expected_content() {
    let Some(dir) = fixture_dir() else { return };
    let count = |name: &str| -> Scene { load(&dir.join("scenes").join(name)).unwrap().scene };
    let tiger = count("tiger.svg");
    assert_eq!(tiger.shapes().len(), 182);
    let icons = count("material_design_icons.svg");
    assert_eq!((icons.width, icons.height), (1488.0, 1488.0));
    assert_eq!(icons.shapes().len(), 964 + 25);
    let paper = count("paper.svg");
    assert!(close(paper.width, 816.0, 1e-9));
    // 3802 glyph uses plus the page's own paths.
    assert!(paper.shapes().len() > 3802, "{}", paper.shapes().len());
}
