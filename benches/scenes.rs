//! Whole-scene rendering time at 1024 px wide, every method on every shared scene, with the
//! competitors in the same run: tiny-skia and vello_cpu filling the same device-space
//! outlines (curves included, strokes already outlined) in the same paint order, gradients
//! through their own gradient paints. Parsing is
//! outside the timed loop; outlining, rasterising, compositing and the canvas are inside it.
//! `cargo run --release --example bench_ratios` prints the ratios from the results.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::{DAffine2, DVec2};
use prefilter::pipeline::{canvas_size, device_outline, display_list, render_with_engine, Command};
use prefilter::reference::render_tiny_skia;
use prefilter::{
    Color, ExactEngine, FillRule, Method, Paint, PathEl, RenderOptions, Scene, SpreadMethod,
};
use std::hint::black_box;
use std::time::Duration;
use vello_cpu::kurbo::{Affine, BezPath, Point};
use vello_cpu::peniko::Fill;
use vello_cpu::{color, Pixmap, RenderContext, Resources};

const SCENES: [&str; 3] = ["tiger", "paper", "material_design_icons"];

/// The scene through vello_cpu: our device outlines, its rasteriser and compositor.
fn render_vello_cpu(scene: &Scene, options: &RenderOptions, resources: &mut Resources) -> Pixmap {
    let (w, h, scale) = canvas_size(scene, options).unwrap();
    let mut ctx = RenderContext::new(w as u16, h as u16);
    let canvas = DVec2::new(w as f64, h as f64);
    let list = display_list(scene, scale).commands;
    // vello_cpu takes a layer's opacity when it is pushed; ours comes with the pop.
    let mut opacity = vec![1.0; list.len()];
    let mut open = Vec::new();
    for (i, command) in list.iter().enumerate() {
        match command {
            Command::PushLayer => open.push(i),
            // The benched scenes blend normally.
            Command::PopLayer(o, _) => opacity[open.pop().unwrap()] = *o,
            Command::Draw { .. } | Command::PushMask | Command::PopMask(_) => {}
        }
    }
    for (i, command) in list.into_iter().enumerate() {
        match command {
            Command::PushLayer => ctx.push_opacity_layer(opacity[i]),
            Command::PopLayer(..) => ctx.pop_layer(),
            Command::PushMask | Command::PopMask(_) => {
                unreachable!("the benched scenes have no masks")
            }
            Command::Draw {
                shape, transform, ..
            } => {
                let outline = device_outline(shape, transform, options.tolerance, canvas);
                // The outline's points mapped to device pixels as they are read, as our
                // engines and the tiny-skia reference take them.
                let p = |v: DVec2| {
                    let d = outline.transform.transform_point2(v);
                    Point::new(d.x, d.y)
                };
                let mut path = BezPath::new();
                for el in outline.path.elements() {
                    match *el {
                        PathEl::MoveTo(a) => path.move_to(p(a)),
                        PathEl::LineTo(a) => path.line_to(p(a)),
                        PathEl::QuadTo(c, a) => path.quad_to(p(c), p(a)),
                        PathEl::CubicTo(c1, c2, a) => path.curve_to(p(c1), p(c2), p(a)),
                        PathEl::Close => path.close_path(),
                    }
                }
                let (paint, paint_transform) = vello_paint(&shape.paint, transform);
                ctx.set_paint(paint);
                ctx.set_paint_transform(paint_transform);
                ctx.set_fill_rule(match outline.rule {
                    FillRule::NonZero => Fill::NonZero,
                    FillRule::EvenOdd => Fill::EvenOdd,
                });
                ctx.fill_path(&path);
            }
        }
    }
    ctx.flush();
    let mut pixmap = Pixmap::new(w as u16, h as u16);
    ctx.render(&mut pixmap, resources);
    pixmap
}

/// Our paint as vello_cpu's: a colour, or its gradient brush (sampled at pixel centres, as
/// tiny-skia's) with the gradient's own space mapped to device pixels.
fn vello_paint(paint: &Paint, transform: DAffine2) -> (vello_cpu::PaintType, Affine) {
    use vello_cpu::peniko::{Extend, Gradient};
    let rgba = |c: Color| color::AlphaColor::<color::Srgb>::new([c.r, c.g, c.b, c.a]);
    let Some(g) = paint.gradient() else {
        let c = paint.solid().unwrap_or(Color::BLACK);
        return (rgba(c).into(), Affine::IDENTITY);
    };
    let stops: Vec<(f32, color::AlphaColor<color::Srgb>)> = g
        .stops
        .iter()
        .map(|s| (s.offset, rgba(s.color.with_opacity(g.opacity))))
        .collect();
    let p = |v: DVec2| Point::new(v.x, v.y);
    let brush = match paint {
        Paint::LinearGradient(l) => Gradient::new_linear(p(l.p1), p(l.p2)),
        Paint::RadialGradient(r) => {
            Gradient::new_two_point_radial(p(r.f), r.fr as f32, p(r.c), r.r as f32)
        }
        Paint::Solid(_) | Paint::Image(_) => unreachable!("no gradient: returned above"),
    }
    .with_stops(stops.as_slice())
    .with_extend(match g.spread {
        SpreadMethod::Pad => Extend::Pad,
        SpreadMethod::Reflect => Extend::Reflect,
        SpreadMethod::Repeat => Extend::Repeat,
    });
    let m = (transform * g.transform).to_cols_array();
    (brush.into(), Affine::new(m))
}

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
        for method in [
            "exact",
            "point",
            "supersample:16:box",
            "cone",
            "abuffer:16:rgss",
            "exact-scene",
            "ssaa:4:box",
        ] {
            let m: Method = method.parse().unwrap();
            group.bench_function(BenchmarkId::from_parameter(method), |b| {
                b.iter(|| prefilter::render(black_box(&scene), &m, &options).unwrap())
            });
        }
        let mut engine = ExactEngine::new();
        group.bench_function(BenchmarkId::from_parameter("exact-1-thread"), |b| {
            b.iter(|| render_with_engine(black_box(&scene), &mut engine, &options).unwrap())
        });
        // The competitors fill the same outlines; tiny-skia with the clip paths as masks,
        // vello_cpu without them (it is fed no clip layers): the icon sheet has a few
        // viewport clips where content reaches past its icon's box.
        let (unclipped, dropped) = without_clips(&scene);
        if dropped > 0 {
            eprintln!("{name}: vello_cpu draws it without its {dropped} clips");
        }
        group.bench_function(BenchmarkId::from_parameter("tiny-skia"), |b| {
            b.iter(|| render_tiny_skia(black_box(&scene), &options).unwrap())
        });
        let mut resources = Resources::new();
        group.bench_function(BenchmarkId::from_parameter("vello_cpu"), |b| {
            b.iter(|| render_vello_cpu(black_box(&unclipped), &options, &mut resources))
        });
        group.finish();
    }
}

/// `scene` with every group's clip removed, and how many there were.
fn without_clips(scene: &Scene) -> (Scene, usize) {
    fn strip(g: &mut prefilter::Group) -> usize {
        let own = g.clip.take().is_some() as usize;
        own + g
            .children
            .iter_mut()
            .map(|n| match n {
                prefilter::Node::Group(g) => strip(g),
                prefilter::Node::Shape(_) => 0,
            })
            .sum::<usize>()
    }
    let mut scene = scene.clone();
    let dropped = strip(&mut scene.root);
    (scene, dropped)
}

criterion_group!(benches, scenes);
criterion_main!(benches);
