//! Thread pools of 1 to 16 threads, set in code: the image is bit-identical for every pool
//! size, nothing deadlocks when items are large (a nested join used to steal a second item
//! onto a thread holding a worker's lock), and renders may run inside a caller's own
//! parallel work.

use prefilter::pipeline::render_with_engine;
use prefilter::{Color, ExactEngine, FillRule, Image, Method, Path, RenderOptions, Scene, Shape};
use rayon::prelude::*;

/// 40 zig-zags of 9,000 segments, y random in 50..250 and x stepping 0.1 px modulo 500, at
/// 1 % opacity on a 512 × 300 canvas: every item large, every pixel under many items.
fn zig_zags() -> Scene {
    let mut scene = Scene::new(512.0, 300.0);
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..40 {
        let mut path = Path::new();
        let mut x: f64 = 0.0;
        path.move_to(0.0, 50.0 + 200.0 * next());
        for _ in 0..9000 {
            x = (x + 0.1) % 500.0;
            path.line_to(x, 50.0 + 200.0 * next());
        }
        path.close();
        let color = Color::rgba(0.2, 0.1, 0.6, 0.01);
        scene.push(Shape::fill(path, FillRule::NonZero, color));
    }
    scene
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

#[test]
fn zig_zags_are_identical_for_1_to_16_threads() {
    let scene = zig_zags();
    let options = RenderOptions::default();
    let serial = render_with_engine(&scene, &mut ExactEngine::new(), &options).unwrap();
    assert!(serial.data.iter().any(|p| p[3] > 0.05), "the scene draws");
    for threads in [1, 2, 4, 8, 16] {
        let image: Image = pool(threads)
            .install(|| prefilter::render(&scene, &Method::exact(), &options))
            .unwrap();
        assert!(
            image == serial,
            "{threads} threads differ from the serial render"
        );
    }
}

#[test]
fn renders_inside_a_callers_parallel_work() {
    // Eight renders at once from a parallel iterator on a 4-thread pool, with every method
    // that has an engine: the renders' own parallelism nests inside the caller's.
    let mut scene = Scene::new(64.0, 64.0);
    for i in 0..50 {
        let r = 5.0 + (i % 7) as f64;
        let c = Color::rgba(0.9, 0.3, 0.1, 0.3);
        let circle = Path::circle(8.0 + i as f64, 32.0, r);
        scene.push(Shape::fill(circle, FillRule::EvenOdd, c));
    }
    let options = RenderOptions::default();
    for spec in ["exact", "point", "supersample:4:tent"] {
        let method: Method = spec.parse().unwrap();
        let mut engine = method.engine().unwrap();
        let serial = render_with_engine(&scene, &mut *engine, &options).unwrap();
        let images: Vec<Image> = pool(4).install(|| {
            (0..8)
                .into_par_iter()
                .map(|_| prefilter::render(&scene, &method, &options).unwrap())
                .collect()
        });
        assert!(images.iter().all(|i| *i == serial), "{spec}");
    }
}
