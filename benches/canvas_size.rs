//! Cost follows the scene, not the canvas: the exact engine rasterising one small disc on a
//! 256² and on an 8192² canvas (coverage only; allocating and clearing an output image is
//! outside the timed loop). The two times should agree within noise.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use prefilter::edges::Edges;
use prefilter::engine::{CoverageEngine, FillRegion};
use prefilter::{flatten, Coverage, ExactEngine, FillRule, Path, DEFAULT_TOLERANCE};
use std::hint::black_box;

fn small_shape_on_canvases(c: &mut Criterion) {
    let disc = Path::circle(100.3, 120.7, 12.0);
    let mut group = c.benchmark_group("small_disc");
    for side in [256u32, 8192] {
        let mut engine = ExactEngine::new();
        let mut edges = Edges::new(side, side);
        let mut coverage = Coverage::default();
        group.bench_function(BenchmarkId::from_parameter(format!("{side}x{side}")), |b| {
            b.iter(|| {
                edges.reset(side, side);
                flatten(black_box(&disc), DEFAULT_TOLERANCE, &mut edges);
                let region = FillRegion::whole(&edges, FillRule::NonZero);
                engine.fill(&region, &mut coverage);
                black_box(coverage.cells.len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, small_shape_on_canvases);
criterion_main!(benches);
