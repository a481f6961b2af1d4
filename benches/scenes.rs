//! Whole-scene rendering time at 1024 px wide: the exact engine (on all cores, and on one)
//! against tiny-skia filling the same device-space outlines, in the same run. Parsing is
//! outside the timed loop; rasterising, compositing and the canvas are inside it. `cargo run --release --example bench_ratios`
//! prints the ratios from the results.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use prefilter::reference::render_tiny_skia;
use prefilter::render::render_with_engine;
use prefilter::{ExactEngine, Method, RenderOptions};
use std::hint::black_box;
use std::time::Duration;

const SCENES: [&str; 3] = ["tiger", "paper", "material_design_icons"];

fn scenes(c: &mut Criterion) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/fixtures/scenes");
    let options = RenderOptions {
        width: Some(1024),
        ..RenderOptions::default()
    };
    for name in SCENES {
        let path = format!("{dir}/{name}.svg");
        let doc = prefilter::svg::load(std::path::Path::new(&path))
            .unwrap_or_else(|e| panic!("{path}: {e} (the benchmark needs ../shared/fixtures)"));
        let scene = doc.scene;
        let mut group = c.benchmark_group(name);
        group
            .sample_size(20)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(4));
        group.bench_function(BenchmarkId::from_parameter("exact"), |b| {
            b.iter(|| prefilter::render(black_box(&scene), &Method::Exact, &options).unwrap())
        });
        let mut engine = ExactEngine::new();
        group.bench_function(BenchmarkId::from_parameter("exact-1-thread"), |b| {
            b.iter(|| render_with_engine(black_box(&scene), &mut engine, &options).unwrap())
        });
        group.bench_function(BenchmarkId::from_parameter("tiny-skia"), |b| {
            b.iter(|| render_tiny_skia(black_box(&scene), &options).unwrap())
        });
        group.finish();
    }
}

criterion_group!(benches, scenes);
criterion_main!(benches);
