//! Dense pixels: one closed path of n segments inside a 1×1 canvas, so every segment lands in
//! the one pixel and the exact engine resolves it. The exact engine (on the calling thread),
//! the point engine and tiny-skia fill the same path in the same run, each through the whole
//! render (outline, flatten, rasterise, composite into the 1×1 image).
//!
//! - `zigzag`: n − 2 teeth between y = 0.1 and 0.9, closed below: a simple polygon, all n
//!   pieces active at once, no crossings.
//! - `coil`: a spring of 64-segment loops, each crossing its nearest neighbours (about n/8
//!   crossings).
//!
//! Quick run: `cargo bench --bench dense_pixel -- --warm-up-time 1 --measurement-time 2`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use prefilter::engine::PointEngine;
use prefilter::pipeline::render_with_engine;
use prefilter::reference::render_tiny_skia;
use prefilter::{Color, ExactEngine, FillRule, Path, RenderOptions, Scene, Shape};
use std::hint::black_box;

const SIZES: [usize; 4] = [10_000, 40_000, 80_000, 200_000];

/// The zig-zag polygon of `n` segments in the unit square.
fn zigzag(n: usize) -> Vec<[f64; 2]> {
    let m = n - 2;
    let mut pts: Vec<[f64; 2]> = (0..m)
        .map(|i| {
            let x = 0.05 + 0.9 * i as f64 / (m - 1) as f64;
            [x, if i % 2 == 0 { 0.1 } else { 0.9 }]
        })
        .collect();
    pts.extend([[0.95, 0.95], [0.05, 0.95]]);
    pts
}

/// The coil of `n` segments: loops of about 64 segments along x, each 4 loop spacings wide
/// (the step in angle, 0.0977, is no rational multiple of π: no two vertices share a height).
fn coil(n: usize) -> Vec<[f64; 2]> {
    let step = 0.0977;
    let loops = n as f64 * step / std::f64::consts::TAU;
    (0..n)
        .map(|i| {
            let t = i as f64 / n as f64;
            let a = step * i as f64;
            [
                0.2 + 0.6 * t + 2.0 * (0.6 / loops) * a.cos(),
                0.5 + 0.35 * a.sin(),
            ]
        })
        .collect()
}

fn scene(points: &[[f64; 2]]) -> Scene {
    let mut path = Path::new();
    path.move_to(points[0][0], points[0][1]);
    for p in &points[1..] {
        path.line_to(p[0], p[1]);
    }
    path.close();
    let mut scene = Scene::new(1.0, 1.0);
    scene.push(Shape::fill(path, FillRule::NonZero, Color::BLACK));
    scene
}

fn dense_pixel(c: &mut Criterion) {
    let options = RenderOptions::default();
    for (name, shape) in [
        ("zigzag", zigzag as fn(usize) -> Vec<[f64; 2]>),
        ("coil", coil),
    ] {
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        for n in SIZES {
            let scene = scene(&shape(n));
            let mut exact = ExactEngine::new();
            group.bench_function(BenchmarkId::new("exact", n), |b| {
                b.iter(|| render_with_engine(black_box(&scene), &mut exact, &options).unwrap())
            });
            let mut point = PointEngine::default();
            group.bench_function(BenchmarkId::new("point", n), |b| {
                b.iter(|| render_with_engine(black_box(&scene), &mut point, &options).unwrap())
            });
            group.bench_function(BenchmarkId::new("tiny-skia", n), |b| {
                b.iter(|| render_tiny_skia(black_box(&scene), &options).unwrap())
            });
        }
        group.finish();
    }
}

criterion_group!(benches, dense_pixel);
criterion_main!(benches);
