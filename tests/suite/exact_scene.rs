//! `exact-scene`, the exact box-filtered scene, against independent truths: true
//! supersampling of the composited scene (`ssaa:N:box`, a per-sample path that shares no
//! code with the trapezoid resolve), the exact engine for single items, closed forms, the
//! seam fixture's known colour, and bit-identical output on any thread pool.

use crate::common;
use crate::support::catalogue::Rng;

use glam::DVec2;
use prefilter::{
    Color, Error, FillRule, Group, Image, Method, Node, Path, RenderOptions, Scene, Shape,
};

fn method(spec: &str) -> Method {
    spec.parse().unwrap_or_else(|e| panic!("{spec}: {e}"))
}

fn render(scene: &Scene, spec: &str) -> Image {
    prefilter::render(scene, &method(spec), &RenderOptions::default())
        .unwrap_or_else(|e| panic!("{spec}: {e}"))
}

fn polygon(points: &[DVec2]) -> Path {
    let mut p = Path::new();
    p.move_to(points[0].x, points[0].y);
    for q in &points[1..] {
        p.line_to(q.x, q.y);
    }
    p.close();
    p
}

fn star(c: DVec2, r: f64) -> Path {
    let points: Vec<DVec2> = (0..5)
        .map(|k| {
            let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
            c + r * DVec2::new(a.sin(), -a.cos())
        })
        .collect();
    polygon(&points)
}

/// A `cols × rows` grid of jittered points on `[x0, x1] × [y0, y1]`.
fn jittered_grid(rng: &mut Rng, cols: usize, rows: usize, lo: DVec2, hi: DVec2) -> Vec<DVec2> {
    let step = (hi - lo) / DVec2::new(cols as f64, rows as f64);
    let mut pts = Vec::new();
    for j in 0..=rows {
        for i in 0..=cols {
            let inner = i > 0 && i < cols && j > 0 && j < rows;
            let jitter = if inner {
                DVec2::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3)) * step
            } else {
                DVec2::ZERO
            };
            pts.push(lo + DVec2::new(i as f64, j as f64) * step + jitter);
        }
    }
    pts
}

fn random_color(rng: &mut Rng, alpha: (f64, f64)) -> Color {
    Color::rgba(
        rng.f64() as f32,
        rng.f64() as f32,
        rng.f64() as f32,
        rng.range(alpha.0, alpha.1) as f32,
    )
}

/// Scenes with shared edges: jittered triangle meshes (opaque and translucent, one inside a
/// group of opacity 0.6), a self-overlapping star under each fill rule, a ring (even-odd)
/// and a disc, overlapping one another; and partial shapes under and over an opaque cover
/// (what it hides wholly is left out of the pixels it covers, not what it covers in part).
fn scenes() -> Vec<(&'static str, Scene)> {
    let mut rng = Rng::new(0x5ce2e);
    let mut out = Vec::new();
    for (name, group_opacity, alpha) in [
        ("opaque mesh", 1.0, (1.0, 1.0)),
        ("translucent mesh in a group", 0.6, (0.4, 1.0)),
    ] {
        let mut scene = Scene::new(24.0, 20.0);
        scene.push(Shape::fill(
            Path::rect(0.0, 0.0, 24.0, 20.0),
            FillRule::NonZero,
            Color::WHITE,
        ));
        let (cols, rows) = (5, 4);
        let pts = jittered_grid(
            &mut rng,
            cols,
            rows,
            DVec2::new(2.3, 1.7),
            DVec2::new(21.6, 18.2),
        );
        let mut group = Group {
            clip: None,
            opacity: group_opacity,
            children: Vec::new(),
            ..Group::default()
        };
        for j in 0..rows {
            for i in 0..cols {
                let at = |di: usize, dj: usize| pts[(j + dj) * (cols + 1) + i + di];
                for tri in [
                    [at(0, 0), at(1, 0), at(1, 1)],
                    [at(0, 0), at(1, 1), at(0, 1)],
                ] {
                    let color = random_color(&mut rng, alpha);
                    group.children.push(Node::Shape(Shape::fill(
                        polygon(&tri),
                        FillRule::NonZero,
                        color,
                    )));
                }
            }
        }
        scene.root.children.push(Node::Group(group));
        out.push((name, scene));
    }
    let mut scene = Scene::new(24.0, 20.0);
    let c = DVec2::new(11.7, 10.2);
    scene.push(Shape::fill(
        star(c, 8.9),
        FillRule::NonZero,
        Color::rgba(0.9, 0.2, 0.1, 1.0),
    ));
    scene.push(Shape::fill(
        star(c + DVec2::new(1.3, 0.6), 8.1),
        FillRule::EvenOdd,
        Color::rgba(0.1, 0.3, 0.8, 0.7),
    ));
    let mut ring = Path::circle(14.2, 9.1, 6.3);
    for el in Path::circle(14.2, 9.1, 3.9).elements() {
        ring.push(*el);
    }
    scene.push(Shape::fill(
        ring,
        FillRule::EvenOdd,
        Color::rgba(0.2, 0.8, 0.3, 0.8),
    ));
    // A disc sharing the ring's inner circle: its outline coincides with the hole's.
    scene.push(Shape::fill(
        Path::circle(14.2, 9.1, 3.9),
        FillRule::NonZero,
        Color::rgba(0.6, 0.1, 0.7, 1.0),
    ));
    out.push(("stars, ring and disc", scene));
    // Two partial shapes, an opaque cover over part of them, two more over its edges.
    let mut scene = Scene::new(24.0, 20.0);
    let paths = [
        star(DVec2::new(9.3, 9.7), 8.2),
        Path::circle(13.1, 10.4, 6.7),
        Path::rect(5.3, 4.6, 12.4, 9.8),
        star(DVec2::new(12.6, 9.1), 6.9),
        Path::circle(10.2, 8.3, 4.4),
    ];
    let (even, nonzero) = (FillRule::EvenOdd, FillRule::NonZero);
    let rules = [even, nonzero, nonzero, nonzero, even];
    let colors = [
        [0.8, 0.3, 0.2, 0.9],
        [0.2, 0.5, 0.9, 0.6],
        [0.1, 0.7, 0.3, 1.0],
        [0.9, 0.8, 0.1, 0.7],
        [0.5, 0.1, 0.6, 0.8],
    ];
    for ((path, rule), [r, g, b, a]) in paths.into_iter().zip(rules).zip(colors) {
        scene.push(Shape::fill(path, rule, Color::rgba(r, g, b, a)));
    }
    out.push(("partial shapes under and over an opaque cover", scene));
    out
}

/// `exact-scene` is the limit of `ssaa:N:box`: on every scene, every channel of every pixel
/// within 1.25/N of the N×N supersampled scene (a stratified estimate of the same integral,
/// whose error is about one sample row per edge, 1/N), for N = 8, 16 and 32; the errors
/// shrink as N grows.
#[test]
fn equals_supersampling_in_the_limit() {
    for (name, scene) in scenes() {
        let exact = render(&scene, "exact-scene");
        let mut last = f32::INFINITY;
        for n in [8, 16, 32] {
            let d = common::max_channel_diff(&exact, &render(&scene, &format!("ssaa:{n}:box")));
            eprintln!("{name}: max |exact-scene − ssaa:{n}:box| = {d:.5}");
            assert!(d <= 1.25 / n as f32, "{name}, N = {n}: {d}");
            last = last.min(d);
        }
        assert!(last < 1.25 / 32.0, "{name}");
    }
}

/// The conflation `exact-scene` removes is there in `exact` on the same scenes: compositing
/// coverage as alpha differs from the scene truth by far more than `exact-scene` does.
#[test]
fn alpha_compositing_differs_where_exact_scene_does_not() {
    let (_, scene) = &scenes()[0];
    let truth = render(scene, "ssaa:32:box");
    let ours = common::max_channel_diff(&render(scene, "exact-scene"), &truth);
    let alpha = common::max_channel_diff(&render(scene, "exact"), &truth);
    assert!(
        alpha > 4.0 * ours && alpha > 0.1,
        "exact {alpha}, ours {ours}"
    );
}

/// One item alone: `exact-scene` is the exact engine's coverage composited (the same
/// image as `exact`, to 1e-6), under both rules, self-overlapping, curved, and in a group.
#[test]
fn single_items_equal_exact() {
    let mut curve = Path::new();
    curve
        .move_to(4.0, 30.0)
        .cubic_to(10.0, -10.0, 30.0, 50.0, 36.0, 6.0)
        .quad_to(20.0, 20.0, 4.0, 30.0)
        .close();
    let shapes = [
        (star(DVec2::new(20.3, 18.1), 14.0), FillRule::NonZero),
        (star(DVec2::new(20.3, 18.1), 14.0), FillRule::EvenOdd),
        (curve, FillRule::NonZero),
        (Path::circle(19.6, 17.3, 9.7), FillRule::NonZero),
        (Path::rect(3.3, 4.6, 21.2, 13.9), FillRule::EvenOdd),
    ];
    for (path, rule) in shapes {
        let mut scene = Scene::new(40.0, 36.0);
        scene.push(Shape::fill(path.clone(), rule, Color::BLACK));
        let d = common::max_channel_diff(&render(&scene, "exact-scene"), &render(&scene, "exact"));
        assert!(d <= 1e-6, "{rule:?}: {d}");
        let mut scene = Scene::new(40.0, 36.0);
        scene.root.children.push(Node::Group(Group {
            clip: None,
            opacity: 0.4,
            children: vec![Node::Shape(Shape::fill(
                path,
                rule,
                Color::rgba(0.2, 0.5, 0.9, 0.8),
            ))],
            ..Group::default()
        }));
        let d = common::max_channel_diff(&render(&scene, "exact-scene"), &render(&scene, "exact"));
        assert!(d <= 1e-6, "{rule:?} in a group: {d}");
    }
}

/// Two opaque rectangles abutting at x = 2.5, inside pixel column 2: the pixel is exactly the
/// mean of their colours, (½, 0, ½, 1) — not the conflated (¼, 0, ½, ¾) of compositing each
/// coverage as alpha, which `exact` gives. In a group of opacity ½ the pixel is ½ of that.
#[test]
fn abutting_halves_are_the_mean_of_their_colours() {
    let red = Color::rgba(1.0, 0.0, 0.0, 1.0);
    let blue = Color::rgba(0.0, 0.0, 1.0, 1.0);
    let halves = || {
        [(0.0, red), (2.5, blue)].map(|(x, c)| {
            Node::Shape(Shape::fill(
                Path::rect(x, 0.0, 2.5, 4.0),
                FillRule::NonZero,
                c,
            ))
        })
    };
    let mut scene = Scene::new(5.0, 4.0);
    scene.root.children.extend(halves());
    let close = |p: [f32; 4], want: [f32; 4]| (0..4).all(|c| (p[c] - want[c]).abs() <= 1e-6);
    let ours = render(&scene, "exact-scene");
    let conflated = render(&scene, "exact");
    for y in 0..4 {
        assert!(
            close(ours.pixel(2, y), [0.5, 0.0, 0.5, 1.0]),
            "{:?}",
            ours.pixel(2, y)
        );
        assert!(close(conflated.pixel(2, y), [0.25, 0.0, 0.5, 0.75]));
        assert_eq!(ours.pixel(1, y), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(ours.pixel(3, y), [0.0, 0.0, 1.0, 1.0]);
    }
    let mut scene = Scene::new(5.0, 4.0);
    scene.root.children.push(Node::Group(Group {
        clip: None,
        opacity: 0.5,
        children: halves().into(),
        ..Group::default()
    }));
    let ours = render(&scene, "exact-scene");
    for y in 0..4 {
        assert!(
            close(ours.pixel(2, y), [0.25, 0.0, 0.25, 0.5]),
            "{:?}",
            ours.pixel(2, y)
        );
    }
}

/// A triangle and its complement in a pixel square, drawn as two items over a third that
/// covers the pixel: where the two are complementary the one below never shows. Closed
/// form: the diagonal (0.3, 0)–(0.8, 1) of pixel (1, 1) splits it into areas 0.55 and 0.45.
#[test]
fn a_diagonal_split_inside_one_pixel() {
    let green = Color::rgba(0.0, 1.0, 0.0, 1.0);
    let red = Color::rgba(1.0, 0.0, 0.0, 1.0);
    let blue = Color::rgba(0.0, 0.0, 1.0, 0.5);
    let (a, b) = (DVec2::new(1.3, 0.0), DVec2::new(1.8, 3.0));
    let mut scene = Scene::new(3.0, 3.0);
    scene.push(Shape::fill(
        Path::rect(0.0, 0.0, 3.0, 3.0),
        FillRule::NonZero,
        green,
    ));
    let left = polygon(&[DVec2::ZERO, a, b, DVec2::new(0.0, 3.0)]);
    let right = polygon(&[a, DVec2::new(3.0, 0.0), DVec2::new(3.0, 3.0), b]);
    scene.push(Shape::fill(left, FillRule::NonZero, red));
    scene.push(Shape::fill(right, FillRule::EvenOdd, blue));
    // Pixel (1, 1): the diagonal crosses it from x = 1 + 0.3 + 0.5/3 to 1 + 0.3 + 1/3.
    let x_top = 0.3 + 0.5 / 3.0;
    let x_bottom = 0.3 + 1.0 / 3.0;
    let left_area = 0.5 * (x_top + x_bottom);
    // Right of the diagonal: half blue over green.
    let right_colour = [0.0, 0.5, 0.5, 1.0];
    let want: Vec<f32> = (0..4)
        .map(|c| (left_area * [1.0, 0.0, 0.0, 1.0][c] + (1.0 - left_area) * right_colour[c]) as f32)
        .collect();
    let p = render(&scene, "exact-scene").pixel(1, 1);
    for c in 0..4 {
        assert!((p[c] - want[c]).abs() <= 1e-6, "{p:?} vs {want:?}");
    }
}

/// Bit-identical images on rayon pools of 1, 2, 4, 8 and 16 threads.
#[test]
fn the_same_pixels_on_every_thread_count() {
    let mut all: Vec<Scene> = scenes().into_iter().map(|(_, s)| s).collect();
    for name in ["seams.svg", "showcase.svg", "opacity.svg", "overlaps.svg"] {
        all.push(
            prefilter::svg::load(&common::project_fixture(name))
                .unwrap()
                .scene,
        );
    }
    let m = method("exact-scene");
    for scene in &all {
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| prefilter::render(scene, &m, &RenderOptions::default()))
                .unwrap()
        };
        let one = on(1);
        for p in &one.data {
            assert!((0.0..=1.0).contains(&p[3]), "{p:?}");
            assert!(p[..3].iter().all(|&v| v >= 0.0 && v <= p[3]), "{p:?}");
        }
        for threads in [2, 4, 8, 16] {
            assert!(one.data == on(threads).data, "{threads} threads differ");
        }
    }
}

/// The seam fixture: 1,058 opaque triangles of #1f4fa0 tiling the square 8..56 with jittered
/// shared vertices, over white. In every pixel wholly inside the square `exact-scene` is the
/// triangles' colour to 1e-6; `exact` (coverage as alpha) lets the white through.
#[test]
fn seam_fixture_is_the_triangles_colour() {
    let path = common::project_fixture("seams.svg");
    let scene = prefilter::svg::load(&path).unwrap().scene;
    assert_eq!(scene.shapes().len(), 1 + 1058);
    let blue = Color::rgba8(0x1f, 0x4f, 0xa0, 255);
    let want = [blue.r, blue.g, blue.b, 1.0];
    let deviation = |image: &Image| {
        let mut worst = 0.0f32;
        for y in 8..56 {
            for x in 8..56 {
                let p = image.pixel(x, y);
                for c in 0..4 {
                    worst = worst.max((p[c] - want[c]).abs());
                }
            }
        }
        worst
    };
    let ours = deviation(&render(&scene, "exact-scene"));
    assert!(ours <= 1e-6, "exact-scene deviates {ours}");
    let exact = deviation(&render(&scene, "exact"));
    assert!(exact > 0.02, "exact should bleed at the seams: {exact}");
    // The figures of the other renderers, for comparison.
    let text = std::fs::read_to_string(&path).unwrap();
    let options = RenderOptions::default();
    let mut figures = vec![("exact-scene", ours), ("exact", exact)];
    for spec in ["abuffer:16:rgss", "tiny-skia", "resvg"] {
        let Ok(m) = spec.parse::<Method>() else {
            continue;
        };
        let image = prefilter::render_document(&text, &scene, &m, &options).unwrap();
        figures.push((spec, deviation(&image)));
    }
    eprintln!("seams.svg, max deviation inside the square: {figures:?}");
}

/// Blending in linear light: the seam fixture is still one colour inside the square (each
/// resolved pixel blended in linear light and encoded like the rest).
#[test]
fn linear_light_keeps_the_seam_closed() {
    let scene = prefilter::svg::load(&common::project_fixture("seams.svg"))
        .unwrap()
        .scene;
    let options = RenderOptions {
        color_space: prefilter::ColorSpace::Linear,
        ..RenderOptions::default()
    };
    let image = prefilter::render(&scene, &method("exact-scene"), &options).unwrap();
    let centre = image.pixel(30, 30);
    for y in 8..56 {
        for x in 8..56 {
            let p = image.pixel(x, y);
            assert!(
                (0..4).all(|c| (p[c] - centre[c]).abs() <= 1e-6),
                "({x}, {y}): {p:?} vs {centre:?}"
            );
        }
    }
}

/// A pixel where a zigzag of one item (1,000 nearly horizontal pieces) meets a zigzag of
/// another (1,000 nearly vertical ones) holds a million crossings: it is refused with an
/// error that names the pixel and the work limit, instead of a long wait.
#[test]
fn dense_pixels_are_refused_with_a_named_limit() {
    let zigzag = |across: bool| {
        let mut pts = vec![DVec2::new(0.0, 0.0)];
        for k in 0..1000 {
            let t = 1.0 + k as f64 / 1000.0;
            let s = if k % 2 == 0 { 1.0 } else { 2.0 };
            pts.push(if across {
                DVec2::new(s, t)
            } else {
                DVec2::new(t, s)
            });
        }
        pts.push(DVec2::new(3.0, 3.0));
        polygon(&pts)
    };
    let mut scene = Scene::new(3.0, 3.0);
    scene.push(Shape::fill(zigzag(true), FillRule::NonZero, Color::BLACK));
    scene.push(Shape::fill(zigzag(false), FillRule::EvenOdd, Color::WHITE));
    let e =
        prefilter::render(&scene, &method("exact-scene"), &RenderOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Budget(_)), "{e:?}");
    let e = e.to_string();
    assert!(
        e.contains("pixel (1, 1)") && e.contains("work limit"),
        "{e}"
    );
}
