//! The render's memory budget (`RenderOptions::max_memory`): the canvas, group layers and
//! flattened segments are charged before they are allocated, a refusal is
//! [`Error::Budget`] on any number of threads, and group layers cost the bands a group
//! draws in, not the canvas.

use prefilter::pipeline::render_with_engine;
use prefilter::{
    Color, Error, ExactEngine, FillRule, Group, Method, Node, Path, RenderOptions, Scene, Shape,
};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

fn rect(x: f64, y: f64, w: f64, h: f64) -> Path {
    let mut p = Path::new();
    p.move_to(x, y);
    p.line_to(x + w, y);
    p.line_to(x + w, y + h);
    p.line_to(x, y + h);
    p.close();
    p
}

/// A budget error that names `allocation`.
fn assert_refused(result: prefilter::Result<prefilter::Image>, allocation: &str, what: &str) {
    match result {
        Err(Error::Budget(m)) => assert!(
            m.contains(allocation) && m.contains("--max-memory"),
            "{what}: {m}"
        ),
        Err(e) => panic!("{what}: expected a budget error, got {e}"),
        Ok(_) => panic!("{what}: expected a budget error, got a render"),
    }
}

#[test]
fn canvas_over_the_budget_is_refused_before_it_is_allocated() {
    let mut scene = Scene::new(4096.0, 4096.0);
    scene.push(Shape::fill(
        rect(1.0, 1.0, 2.0, 2.0),
        FillRule::NonZero,
        Color::BLACK,
    ));
    // 4096² pixels of 16 bytes: 256 MiB.
    let options = RenderOptions {
        max_memory: 255 << 20,
        ..RenderOptions::default()
    };
    assert_refused(
        prefilter::render(&scene, &Method::exact(), &options),
        "the canvas",
        "255 MiB for a 256 MiB canvas",
    );
    let enough = RenderOptions {
        max_memory: 257 << 20,
        ..options
    };
    let image = prefilter::render(&scene, &Method::exact(), &enough).unwrap();
    assert_eq!(image.pixel(1, 1)[3], 1.0);
}

/// One path of `n` circles of radius 4000 px on an 8192² canvas, written as cubics: a few
/// bytes of path data each, about 4,500 segments each once flattened at 1/1024 px.
fn flattening_bomb(n: usize) -> Scene {
    let mut scene = Scene::new(8192.0, 8192.0);
    let mut path = Path::new();
    let k = 0.552_284_749_830_793_4 * 4000.0;
    for i in 0..n {
        let (cx, cy, r) = (4096.0 + (i % 7) as f64, 4096.0, 4000.0);
        path.move_to(cx + r, cy);
        path.cubic_to(cx + r, cy + k, cx + k, cy + r, cx, cy + r);
        path.cubic_to(cx - k, cy + r, cx - r, cy + k, cx - r, cy);
        path.cubic_to(cx - r, cy - k, cx - k, cy - r, cx, cy - r);
        path.cubic_to(cx + k, cy - r, cx + r, cy - k, cx + r, cy);
        path.close();
    }
    scene.push(Shape::fill(path, FillRule::EvenOdd, Color::BLACK));
    scene
}

#[test]
fn flattened_segments_over_the_budget_are_refused_on_every_pool() {
    // 2,000 circles: about 9·10⁶ segments, 290 MB as f64 lines, from 200 KB of geometry.
    let scene = flattening_bomb(2000);
    let options = RenderOptions {
        max_memory: 1200 << 20,
        ..RenderOptions::default()
    };
    assert_refused(
        render_with_engine(&scene, &mut ExactEngine::new(), &options),
        "the flattened segments",
        "one thread",
    );
    for threads in [1, 2, 4, 16] {
        let result =
            pool(threads).install(|| prefilter::render(&scene, &Method::exact(), &options));
        assert_refused(
            result,
            "the flattened segments",
            &format!("{threads} threads"),
        );
    }
}

#[test]
fn a_few_large_circles_fit_the_same_budget() {
    // Six circles (even-odd: the picture alternates) are well inside the budget above.
    let scene = flattening_bomb(6);
    let options = RenderOptions {
        width: Some(1024),
        max_memory: 1200 << 20,
        ..RenderOptions::default()
    };
    let image = prefilter::render(&scene, &Method::exact(), &options).unwrap();
    // Six coincident-ish even-odd discs cancel at the centre: transparent there.
    assert_eq!(image.pixel(512, 512)[3], 0.0);
}

/// `depth` groups of opacity ½ nested around a 16 × 16 square at (8, 8) on a `side`² canvas.
fn nested_opacity(side: f64, depth: usize) -> Scene {
    let square = Shape::fill(rect(8.0, 8.0, 16.0, 16.0), FillRule::NonZero, Color::BLACK);
    let mut node = Node::Shape(square);
    for _ in 0..depth {
        node = Node::Group(Group {
            opacity: 0.5,
            children: vec![node],
        });
    }
    let mut scene = Scene::new(side, side);
    scene.root.children.push(node);
    scene
}

#[test]
fn group_layers_cost_the_bands_they_draw_in_not_the_canvas() {
    // 20 canvas-sized layers of 4096² would take 5 GiB; the square lies in one band, so its
    // layers take 20 bands of 4096 × 32 pixels (40 MiB). The canvas takes 256 MiB.
    let scene = nested_opacity(4096.0, 20);
    let options = RenderOptions {
        max_memory: 320 << 20,
        ..RenderOptions::default()
    };
    let want = 0.5f32.powi(20);
    for threads in [1, 2, 8] {
        let image = pool(threads)
            .install(|| prefilter::render(&scene, &Method::exact(), &options))
            .unwrap();
        let a = image.pixel(16, 16)[3];
        assert!(
            (a - want).abs() <= want * 1e-5,
            "{threads} threads: {a}, want {want}"
        );
        assert_eq!(image.pixel(100, 100)[3], 0.0);
    }
    // Layers are charged: the same scene with room for the canvas alone is refused.
    let tight = RenderOptions {
        max_memory: (256 << 20) + (20 << 20),
        ..options
    };
    assert_refused(
        prefilter::render(&scene, &Method::exact(), &tight),
        "a group layer",
        "20 band layers of 4 MiB in 20 MiB",
    );
}
