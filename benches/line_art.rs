//! The line-art fixture (`svg-fixtures/line-art.svg`: 5,000+ stroked lines of every cap and
//! 1,000+ circles, claimed as primitives by the cone) at 1024 px wide, the cone against its
//! own ground truth at 16 × 16 samples, the exact box engine and tiny-skia, all in the same
//! run. Parsing is outside the timed loop; outlining, rasterising, compositing and the canvas
//! are inside it.
//!
//! Quick run: `cargo bench --bench line_art -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use prefilter::reference::render_tiny_skia;
use prefilter::{Method, RenderOptions};
use std::hint::black_box;
use std::time::Duration;

fn line_art(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/svg-fixtures/line-art.svg");
    let scene = prefilter::svg::load(std::path::Path::new(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .scene;
    let options = RenderOptions {
        width: Some(1024),
        ..RenderOptions::default()
    };
    let mut group = c.benchmark_group("line-art");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for method in ["cone", "supersample:16:cone", "exact"] {
        let m: Method = method.parse().unwrap();
        group.bench_function(BenchmarkId::from_parameter(method), |b| {
            b.iter(|| prefilter::render(black_box(&scene), &m, &options).unwrap())
        });
    }
    group.bench_function(BenchmarkId::from_parameter("tiny-skia"), |b| {
        b.iter(|| render_tiny_skia(black_box(&scene), &options).unwrap())
    });
    group.finish();
}

criterion_group!(benches, line_art);
criterion_main!(benches);
