//! Gradients: the reader's model of `linearGradient` and `radialGradient`, the fixtures
//! against resvg, the box filter against closed forms, and fine stripes against a
//! many-sample truth computed here from the gradient's definition.

use crate::common;

use glam::{DAffine2, DVec2};
use prefilter::reference::{render_resvg, render_tiny_skia};
use prefilter::{
    Budget, Color, FillRule, Gradient, GradientStop, Image, LinearGradient, Method, Paint, Path,
    RenderOptions, Scene, Shape, SpreadMethod,
};
use std::sync::Arc;

const THRESHOLD: f32 = 64.0 / 255.0;
const MAX_SHARE_OFF: f64 = 0.005;

fn fixture(name: &str) -> (prefilter::svg::Document, String) {
    let text = std::fs::read_to_string(common::project_fixture(name)).unwrap();
    let doc = prefilter::svg::parse(&text).unwrap();
    assert!(doc.unsupported.is_empty(), "{name}: {:?}", doc.unsupported);
    (doc, text)
}

fn render(scene: &Scene, method: &str) -> Image {
    let m: Method = method.parse().unwrap();
    prefilter::render(scene, &m, &RenderOptions::default()).unwrap()
}

fn doc(body: &str) -> prefilter::svg::Document {
    let text = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="100" height="100">{body}</svg>"#
    );
    prefilter::svg::parse(&text).unwrap()
}

fn paints(body: &str) -> Vec<Paint> {
    doc(body)
        .scene
        .shapes()
        .iter()
        .map(|s| s.paint.clone())
        .collect()
}

#[test]
fn every_method_draws_the_gradient_fixture_as_resvg_does() {
    let (doc, text) = fixture("gradients.svg");
    let truth = render_resvg(&text, &doc.scene, &RenderOptions::default()).unwrap();
    let mut images = vec![(
        "tiny-skia",
        render_tiny_skia(&doc.scene, &RenderOptions::default()).unwrap(),
    )];
    for m in ["exact", "exact-scene", "abuffer:16:rgss", "ssaa:4:box"] {
        images.push((m, render(&doc.scene, m)));
    }
    for (name, image) in images {
        let share = common::share_of_pixels_off(&image.data, &truth.data, THRESHOLD);
        eprintln!(
            "gradients.svg, {name}: {:.3}% of pixels off resvg",
            share * 100.0
        );
        assert!(share <= MAX_SHARE_OFF, "{name}: {:.3}% off", share * 100.0);
    }
}

#[test]
fn the_reader_folds_units_transforms_and_references_into_the_paint() {
    let (doc, _) = fixture("gradients.svg");
    let shapes = doc.scene.shapes();
    // `top` → `middle` → `base`: x2 from the top, y2 and the spread from the middle, stops
    // from the base, bounding-box units onto the rect at (185, 5), 50 × 50.
    let Paint::LinearGradient(g) = &shapes[3].paint else {
        panic!("{:?}", shapes[3].paint)
    };
    assert_eq!((g.p1, g.p2), (DVec2::ZERO, DVec2::new(0.5, 1.0)));
    assert_eq!(g.gradient.spread, SpreadMethod::Reflect);
    assert_eq!(g.gradient.stops.len(), 3);
    let t = g.gradient.transform;
    assert_eq!(t.transform_point2(DVec2::ONE), DVec2::new(235.0, 55.0));
    // Shared: one stop array for every gradient that takes `base`'s stops.
    let Paint::LinearGradient(pad) = &shapes[0].paint else {
        panic!()
    };
    assert!(Arc::ptr_eq(&pad.gradient.stops, &g.gradient.stops));
    // User-space units keep the given points; the transform is the gradient's own.
    let Paint::LinearGradient(u) = &shapes[1].paint else {
        panic!()
    };
    assert_eq!(
        (u.p1, u.p2),
        (DVec2::new(65.0, 5.0), DVec2::new(85.0, 15.0))
    );
    assert_eq!(u.gradient.transform, DAffine2::IDENTITY);
    // Clamped and monotonic offsets: −0.5 → 0, 0.4 after 0.7 → 0.7, 150% → 1.
    let Paint::LinearGradient(c) = &shapes[9].paint else {
        panic!("{:?}", shapes[9].paint)
    };
    let offsets: Vec<f32> = c.gradient.stops.iter().map(|s| s.offset).collect();
    assert_eq!(offsets, [0.0, 0.7, 0.7, 1.0]);
    // Stop opacity from the attribute and from `style`; fill-opacity on the gradient.
    let Paint::LinearGradient(o) = &shapes[10].paint else {
        panic!()
    };
    let alphas: Vec<f32> = o.gradient.stops.iter().map(|s| s.color.a).collect();
    assert!((alphas[0] - 0.2).abs() < 1e-6 && (alphas[1] - 0.9).abs() < 1e-6);
    assert!((o.gradient.opacity - 0.8).abs() < 1e-6);
    // Radial: focal point and radius from the referencing element, centre by default.
    let Paint::RadialGradient(f) = &shapes[5].paint else {
        panic!()
    };
    assert_eq!(
        (f.c, f.r, f.f, f.fr),
        (DVec2::splat(0.5), 0.5, DVec2::new(0.3, 0.35), 0.0)
    );
    // A stroke takes the fill's bounding box (the two diagonals: 130..170 square).
    let Paint::LinearGradient(s) = &shapes[11].paint else {
        panic!("{:?}", shapes[11].paint)
    };
    assert_eq!(
        s.gradient.transform.transform_point2(DVec2::ONE),
        DVec2::new(170.0, 170.0)
    );
    // Group opacity on a single shape is folded into its gradient.
    let Paint::RadialGradient(k) = &shapes[12].paint else {
        panic!()
    };
    assert!((k.gradient.opacity - 0.7).abs() < 1e-6);
}

#[test]
fn degenerate_gradients_follow_the_spec() {
    let stops = r#"<stop offset="0" stop-color="red"/><stop offset="1" stop-color="blue"/>"#;
    // No stops: nothing; one stop: its colour; coincident ends / zero radius: the last.
    let p = paints(&format!(
        r#"<linearGradient id="none"/>
        <linearGradient id="one"><stop stop-color="lime" stop-opacity="0.5"/></linearGradient>
        <linearGradient id="same" x2="0">{stops}</linearGradient>
        <radialGradient id="zero" r="0">{stops}</radialGradient>
        <rect width="10" height="10" fill="url(#none) red"/>
        <rect width="10" height="10" fill="url(#one)"/>
        <rect width="10" height="10" fill="url(#same)"/>
        <rect width="10" height="10" fill="url(#zero)"/>"#
    ));
    let solid: Vec<Option<Color>> = p.iter().map(Paint::solid).collect();
    assert_eq!(
        solid,
        [
            Some(Color::rgba8(0, 255, 0, 255).with_opacity(0.5)),
            Some(Color::rgba8(0, 0, 255, 255)),
            Some(Color::rgba8(0, 0, 255, 255)),
        ]
    );
    // A bounding box of zero width or height: the paint is not applied (a horizontal line's
    // stroke), while user-space units still paint it.
    let p = paints(&format!(
        r#"<linearGradient id="box">{stops}</linearGradient>
        <linearGradient id="user" gradientUnits="userSpaceOnUse" x2="10">{stops}</linearGradient>
        <path d="M0 5 H 50" fill="none" stroke="url(#box)" stroke-width="4"/>
        <path d="M0 5 H 50" fill="none" stroke="url(#user)" stroke-width="4"/>"#
    ));
    assert_eq!(p.len(), 1);
    assert!(matches!(p[0], Paint::LinearGradient(_)));
    // Cycles and long chains end: the chain stops, with no stops found nothing paints.
    let mut chain = String::new();
    for i in 0..200 {
        chain += &format!(r##"<linearGradient id="g{i}" href="#g{}"/>"##, i + 1);
    }
    chain += &format!(r#"<linearGradient id="g200">{stops}</linearGradient>"#);
    let p = paints(&format!(
        r##"<linearGradient id="a" href="#b"/><linearGradient id="b" xlink:href="#a"/>
        <linearGradient id="self" href="#self" x2="0.5"/>
        {chain}
        <rect width="10" height="10" fill="url(#a)"/>
        <rect width="10" height="10" fill="url(#self)"/>
        <rect width="10" height="10" fill="url(#g0)"/>
        <rect width="10" height="10" fill="url(#g150)"/>"##
    ));
    // Only g150 reaches g200 within the bound of 64 links.
    assert_eq!(p.len(), 1, "{p:#?}");
}

#[test]
fn stops_are_charged_to_the_budget() {
    let stop = r#"<stop offset="0.5" stop-color="red"/>"#;
    let text = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><linearGradient id="g">{}</linearGradient><rect width="10" height="10" fill="url(#g)"/></svg>"#,
        stop.repeat(20_000)
    );
    // The same document with a solid fill is charged less by the stops' bytes at least.
    let budget = Budget::new(64 << 20);
    prefilter::svg::parse_with(&text, &budget).unwrap();
    let used = budget.used();
    let without = {
        let plain = text.replace("fill=\"url(#g)\"", "fill=\"red\"");
        let b = Budget::new(64 << 20);
        prefilter::svg::parse_with(&plain, &b).unwrap();
        b.used()
    };
    assert!(
        used >= without + 20_000 * std::mem::size_of::<GradientStop>() as u64,
        "{used} vs {without}"
    );
}

/// A linear gradient along x from `x1` to `x2` (device pixels).
fn along_x(x1: f64, x2: f64, stops: &[(f32, Color)], spread: SpreadMethod) -> Paint {
    let stops: Arc<[GradientStop]> = stops
        .iter()
        .map(|&(offset, color)| GradientStop { offset, color })
        .collect();
    let mut gradient = Gradient::new(stops);
    gradient.spread = spread;
    Paint::LinearGradient(Arc::new(LinearGradient {
        gradient,
        p1: DVec2::new(x1, 0.0),
        p2: DVec2::new(x2, 0.0),
    }))
}

#[test]
fn a_pixel_inside_a_two_stop_ramp_gets_its_value_at_the_centre() {
    // Red → green over x ∈ [0, 64): affine inside the ramp, so the box average is the
    // value at the pixel's centre, (x + ½)/64, exactly (to f32).
    let mut scene = Scene::new(64.0, 4.0);
    let paint = along_x(
        0.0,
        64.0,
        &[
            (0.0, Color::rgba(1.0, 0.0, 0.0, 1.0)),
            (1.0, Color::rgba(0.0, 1.0, 0.0, 1.0)),
        ],
        SpreadMethod::Pad,
    );
    scene.push(Shape::fill(
        Path::rect(0.0, 0.0, 64.0, 4.0),
        FillRule::NonZero,
        paint,
    ));
    for method in ["exact", "exact-scene", "abuffer:16:rgss"] {
        let img = render(&scene, method);
        for x in 0..64 {
            let t = (x as f32 + 0.5) / 64.0;
            let p = img.pixel(x, 2);
            let want = [1.0 - t, t, 0.0, 1.0];
            for ch in 0..4 {
                assert!((p[ch] - want[ch]).abs() < 1e-6, "{method} x {x}: {p:?}");
            }
        }
    }
}

#[test]
fn blending_in_linear_light_interpolates_there() {
    // Black → white blended in linear light: the ramp is linear in linear light, so the
    // pixel at x holds the sRGB encoding of (x + ½)/64.
    let mut scene = Scene::new(64.0, 2.0);
    let paint = along_x(
        0.0,
        64.0,
        &[(0.0, Color::BLACK), (1.0, Color::WHITE)],
        SpreadMethod::Pad,
    );
    scene.push(Shape::fill(
        Path::rect(0.0, 0.0, 64.0, 2.0),
        FillRule::NonZero,
        paint,
    ));
    let options = RenderOptions {
        color_space: prefilter::ColorSpace::Linear,
        ..RenderOptions::default()
    };
    let img = prefilter::render(&scene, &Method::exact(), &options).unwrap();
    for x in 0..64 {
        let want = prefilter::linear_to_srgb((x as f32 + 0.5) / 64.0);
        assert!((img.pixel(x, 1)[0] - want).abs() < 1e-5, "{x}");
    }
}

// ------------------------------------------------------------------ fine stripes

/// The fine fixture's gradients evaluated at a point, straight from their definition: the
/// parameter (projection for linear, distance ratio for the concentric radial), the spread,
/// the stops interpolated in sRGB, premultiplied.
fn gradient_at(shape: &Shape, p: DVec2) -> [f64; 4] {
    let g = shape.paint.gradient().unwrap();
    let to_gradient = (shape.transform * g.transform).inverse();
    let q = to_gradient.transform_point2(p);
    let t = match &shape.paint {
        Paint::LinearGradient(l) => {
            let d = l.p2 - l.p1;
            (q - l.p1).dot(d) / d.length_squared()
        }
        Paint::RadialGradient(r) => {
            assert_eq!(
                (r.f, r.fr),
                (r.c, 0.0),
                "the truth knows concentric circles only"
            );
            (q - r.c).length() / r.r
        }
        Paint::Solid(_) | Paint::Image(_) => unreachable!(),
    };
    let u = match g.spread {
        SpreadMethod::Pad => t.clamp(0.0, 1.0),
        SpreadMethod::Repeat => t - t.floor(),
        SpreadMethod::Reflect => {
            let v = t.rem_euclid(2.0);
            if v > 1.0 {
                2.0 - v
            } else {
                v
            }
        }
    };
    let s = &g.stops;
    let straight = |c: Color| [c.r as f64, c.g as f64, c.b as f64, c.a as f64];
    let c = if u <= s[0].offset as f64 {
        straight(s[0].color)
    } else if u >= s[s.len() - 1].offset as f64 {
        straight(s[s.len() - 1].color)
    } else {
        let i = s.iter().rposition(|k| k.offset as f64 <= u).unwrap();
        let (a, b) = (s[i], s[i + 1]);
        let k = (u - a.offset as f64) / (b.offset - a.offset) as f64;
        let (ca, cb) = (straight(a.color), straight(b.color));
        std::array::from_fn(|ch| ca[ch] + k * (cb[ch] - ca[ch]))
    };
    let a = c[3] * g.opacity as f64;
    [c[0] * a, c[1] * a, c[2] * a, a]
}

/// The fixture rendered from its definition: per pixel, the mean of `n × n` jittered
/// samples (one in each cell of an n × n grid), or the pixel centre alone when `n` is 0.
fn sampled(doc: &prefilter::svg::Document, n: u32) -> Vec<[f32; 4]> {
    let shapes = doc.scene.shapes();
    let (w, h) = (doc.scene.width as u32, doc.scene.height as u32);
    let mut out = Vec::with_capacity((w * h) as usize);
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut random = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for y in 0..h {
        for x in 0..w {
            let centre = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            // The fixture's rects tile the canvas on whole pixels.
            let shape = shapes
                .iter()
                .find(|s| {
                    let b = s.path.bounds().unwrap();
                    centre.cmpge(b.0).all() && centre.cmple(b.1).all()
                })
                .unwrap();
            let mut sum = [0.0; 4];
            let points: Vec<DVec2> = if n == 0 {
                vec![centre]
            } else {
                (0..n * n)
                    .map(|k| {
                        let (i, j) = (k % n, k / n);
                        DVec2::new(
                            x as f64 + (i as f64 + random()) / n as f64,
                            y as f64 + (j as f64 + random()) / n as f64,
                        )
                    })
                    .collect()
            };
            for p in &points {
                let v = gradient_at(shape, *p);
                for ch in 0..4 {
                    sum[ch] += v[ch];
                }
            }
            out.push(sum.map(|v| (v / points.len() as f64) as f32));
        }
    }
    out
}

/// RMS and largest difference over every channel of every pixel.
fn errors(a: &[[f32; 4]], b: &[[f32; 4]]) -> (f64, f64) {
    let (mut sq, mut max) = (0.0f64, 0.0f64);
    for (p, q) in a.iter().zip(b) {
        for ch in 0..4 {
            let d = (p[ch] - q[ch]) as f64;
            sq += d * d;
            max = max.max(d.abs());
        }
    }
    ((sq / (4 * a.len()) as f64).sqrt(), max)
}

#[test]
fn stripes_finer_than_a_pixel_average_to_their_mean() {
    let (doc, text) = fixture("fine-gradients.svg");
    // 128² jittered samples a pixel: each stripe pattern is sampled at random phases, so
    // the truth's own error is that of a stratified mean, well below 1/255.
    let truth = sampled(&doc, 128);
    let ours = render(&doc.scene, "exact");
    let centre = sampled(&doc, 0);
    let resvg = render_resvg(&text, &doc.scene, &RenderOptions::default()).unwrap();
    let tiny_skia = render_tiny_skia(&doc.scene, &RenderOptions::default()).unwrap();
    let (ours_rms, ours_max) = errors(&ours.data, &truth);
    let (point_rms, point_max) = errors(&centre, &truth);
    let (resvg_rms, resvg_max) = errors(&resvg.data, &truth);
    let (skia_rms, skia_max) = errors(&tiny_skia.data, &truth);
    eprintln!(
        "fine-gradients.svg against 128² jittered samples a pixel (RMS, max per channel): \
         exact {ours_rms:.5} {ours_max:.5}; point sample at the centre {point_rms:.4} \
         {point_max:.4}; resvg {resvg_rms:.4} {resvg_max:.4}; tiny-skia {skia_rms:.4} {skia_max:.4}"
    );
    assert!(ours_max < 0.02, "{ours_max}");
    assert!(ours_rms < 0.004, "{ours_rms}");
    assert!(point_rms > 20.0 * ours_rms && resvg_rms > 20.0 * ours_rms);
}
