//! Clip paths: the exact engine's coverage of `shape ∩ clip` against Sutherland–Hodgman
//! intersections of convex polygons, the conflation fixture against its closed form and
//! against supersampled ground truth (beside the product of coverages), the SVG fixtures
//! against resvg, resvg's handling of bad references, per-sample clipping in the sample
//! renderers, determinism and the budget.

use crate::common;
use crate::support::reference::{clip_convex, pixel_areas, Pt};
use prefilter::engine::FillRegion;
use prefilter::pipeline::{render_parallel, render_with_engine};
use prefilter::{
    render, Budget, ClipPath, ClipShape, Color, Coverage, CoverageEngine, Error, ExactEngine,
    FillRule, Group, Image, Method, Node, Path, RenderOptions, Scene, Shape,
};
use std::sync::Arc;

/// resvg-suite tolerance: at most this share of pixels off by more than 64/255.
const MAX_SHARE_OFF: f64 = 0.005;
const THRESHOLD: f32 = 64.0 / 255.0;

/// The exact engine's coverages, but combined as a product where both are partial: what
/// every engine without exact areas does (its `exact_area` is the default, false).
struct ProductOfExact(ExactEngine);

impl CoverageEngine for ProductOfExact {
    fn name(&self) -> String {
        "exact, clips as products".into()
    }
    fn fill(&mut self, region: &FillRegion<'_>, out: &mut Coverage) {
        self.0.fill(region, out)
    }
    fn fork(&self) -> Box<dyn CoverageEngine> {
        Box::new(ProductOfExact(ExactEngine::new()))
    }
    fn set_budget(&mut self, budget: Arc<Budget>) {
        self.0.set_budget(budget)
    }
    fn take_refusal(&mut self) -> Option<Error> {
        self.0.take_refusal()
    }
}

/// A tiny deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A convex polygon: `n` points at increasing angles on a circle (so all wind one way).
fn convex(rng: &mut Rng, centre: Pt, radius: f64) -> Vec<Pt> {
    let n = 3 + (rng.next() * 6.0) as usize;
    let mut angles: Vec<f64> = (0..n)
        .map(|_| rng.range(0.0, std::f64::consts::TAU))
        .collect();
    angles.sort_by(f64::total_cmp);
    angles.dedup();
    angles
        .iter()
        .map(|a| [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()])
        .collect()
}

fn path_of(polys: &[&[Pt]]) -> Path {
    let mut p = Path::new();
    for poly in polys {
        p.move_to(poly[0][0], poly[0][1]);
        for q in &poly[1..] {
            p.line_to(q[0], q[1]);
        }
        p.close();
    }
    p
}

/// One opaque black shape inside a clip.
fn clipped(w: f64, h: f64, shape: Path, clip: ClipPath) -> Scene {
    let mut scene = Scene::new(w, h);
    scene.root.children.push(Node::Group(Group {
        clip: Some(Arc::new(clip)),
        children: vec![Node::Shape(Shape::fill(
            shape,
            FillRule::NonZero,
            Color::BLACK,
        ))],
        ..Group::default()
    }));
    scene
}

fn alpha(image: &Image) -> Vec<f64> {
    image.data.iter().map(|p| p[3] as f64).collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn exact(scene: &Scene) -> Vec<f64> {
    let options = RenderOptions::default();
    alpha(&render_with_engine(scene, &mut ExactEngine::new(), &options).unwrap())
}

fn product(scene: &Scene) -> Vec<f64> {
    let options = RenderOptions::default();
    alpha(&render_with_engine(scene, &mut ProductOfExact(ExactEngine::new()), &options).unwrap())
}

/// Random convex shapes inside clips of two overlapping convex polygons (one path, either
/// rule), some clips clipped again by a third: per pixel the exact engine gives the area of
/// the intersection, computed independently by Sutherland–Hodgman, to 1e-6; the product
/// of coverages does not.
#[test]
fn exact_intersection_is_the_area_of_the_polygons_intersection() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (w, h) = (24usize, 24usize);
    let (mut worst, mut worst_product) = (0.0f64, 0.0f64);
    for trial in 0..48 {
        let mut polygon = |r0: f64, r1: f64| {
            let centre = [rng.range(9.0, 15.0), rng.range(9.0, 15.0)];
            let radius = rng.range(r0, r1);
            convex(&mut rng, centre, radius)
        };
        let (a, b1, b2, c) = (
            polygon(4.0, 9.0),
            polygon(4.0, 9.0),
            polygon(4.0, 9.0),
            polygon(5.0, 10.0),
        );
        let rule = if trial % 2 == 0 {
            FillRule::NonZero
        } else {
            FillRule::EvenOdd
        };
        let nested = trial % 3 == 0;
        let clip = ClipPath {
            shapes: vec![ClipShape::new(path_of(&[&b1, &b2]), rule)],
            clip: nested.then(|| {
                Arc::new(ClipPath {
                    shapes: vec![ClipShape::new(path_of(&[&c]), FillRule::NonZero)],
                    clip: None,
                })
            }),
        };
        let scene = clipped(w as f64, h as f64, path_of(&[&a]), clip);
        // The truth: (A ∩ C) ∩ (B1 ∪ B2) or ∩ (B1 △ B2), by inclusion–exclusion of convex
        // intersections.
        let a = if nested { clip_convex(&a, &c) } else { a };
        let ab1 = clip_convex(&a, &b1);
        let ab2 = clip_convex(&a, &b2);
        let ab12 = clip_convex(&ab1, &b2);
        let twice = if rule == FillRule::EvenOdd { 2.0 } else { 1.0 };
        let (p1, p2, p12) = (
            pixel_areas(&ab1, w, h),
            pixel_areas(&ab2, w, h),
            pixel_areas(&ab12, w, h),
        );
        let truth: Vec<f64> = (0..w * h).map(|i| p1[i] + p2[i] - twice * p12[i]).collect();
        let ours = exact(&scene);
        let err = max_diff(&ours, &truth);
        assert!(
            err <= 1e-6,
            "trial {trial} ({rule:?}, nested {nested}): error {err:.3e}"
        );
        worst = worst.max(err);
        worst_product = worst_product.max(max_diff(&product(&scene), &truth));
    }
    eprintln!(
        "random convex clips: exact intersection max error {worst:.2e}, product {worst_product:.3}"
    );
    assert!(
        worst_product > 0.05,
        "the product conflates: {worst_product}"
    );
}

/// The conflation fixture: shapes clipped along their own edges at sub-pixel offsets. The
/// exact intersection gives the closed-form area and agrees with 64×64-sample ground truth
/// everywhere within its sampling error; the product of coverages loses `a(1 − a)` in every
/// pixel of a shared edge.
#[test]
fn shared_edges_do_not_conflate() {
    let text = std::fs::read_to_string(common::project_fixture("clip-conflation.svg")).unwrap();
    let doc = prefilter::svg::parse(&text).unwrap();
    assert!(doc.unsupported.is_empty(), "{:?}", doc.unsupported);
    let closed = 47.4 * 21.85 + 26.5 / 47.4 * (47.4f64.powi(2) - 15.55f64.powi(2)) / 2.0;
    let options = RenderOptions::default();
    let ours = alpha(&render_parallel(&doc.scene, &ExactEngine::new(), &options).unwrap());
    let products = product(&doc.scene);
    let method: Method = "ssaa:64:box".parse().unwrap();
    let truth = alpha(&render(&doc.scene, &method, &options).unwrap());
    let total = |v: &[f64]| v.iter().sum::<f64>();
    let (err, err_product) = (max_diff(&ours, &truth), max_diff(&products, &truth));
    eprintln!(
        "clip-conflation: area closed form {closed:.5}, exact {:.5}, product {:.5}, \
         ssaa:64:box {:.5}; max error against ssaa:64:box: exact {err:.4}, product \
         {err_product:.4}",
        total(&ours),
        total(&products),
        total(&truth)
    );
    assert!(
        (total(&ours) - closed).abs() < 1e-3,
        "{} vs {closed}",
        total(&ours)
    );
    // 64 sample rows and columns: an edge crossing a pixel moves its estimate by at most
    // about 2/64.
    assert!(err <= 2.0 / 64.0, "exact against ground truth: {err}");
    // The ground truth's own area error: at most 1/64 px² per pixel of edge, over about
    // 240 px of edges.
    assert!(
        (total(&truth) - closed).abs() < 4.0,
        "ground truth area {}",
        total(&truth)
    );
    // a(1 − a) at the offsets 0.3, 0.4, 0.45 of the edges: about ¼ at worst.
    assert!(err_product > 0.2, "the product conflates: {err_product}");
    assert!(total(&products) < closed - 10.0, "{}", total(&products));
}

/// The shape clipped by itself is the shape, exactly with the exact engine and bit for bit
/// with the renderers that clip per sample (point, abuffer, ssaa, fxaa), whose masks AND.
#[test]
fn a_shape_clipped_by_itself_is_the_shape() {
    let tri: [Pt; 3] = [[3.3, 2.7], [28.6, 9.15], [9.4, 29.8]];
    let shape = path_of(&[&tri]);
    let clip = ClipPath {
        shapes: vec![ClipShape::new(shape.clone(), FillRule::NonZero)],
        clip: None,
    };
    let with = clipped(32.0, 32.0, shape.clone(), clip);
    let mut without = Scene::new(32.0, 32.0);
    without.push(Shape::fill(shape, FillRule::NonZero, Color::BLACK));
    let options = RenderOptions::default();
    let err = max_diff(&exact(&with), &exact(&without));
    assert!(err <= 1e-6, "exact: {err}");
    for spec in ["point", "abuffer:16:rooks", "ssaa:4:box", "fxaa"] {
        let method: Method = spec.parse().unwrap();
        let a = render(&with, &method, &options).unwrap();
        let b = render(&without, &method, &options).unwrap();
        assert_eq!(a.data, b.data, "{spec}");
    }
    let method: Method = "exact-scene".parse().unwrap();
    let a = alpha(&render(&with, &method, &options).unwrap());
    let b = alpha(&render(&without, &method, &options).unwrap());
    assert!(
        max_diff(&a, &b) <= 1e-6,
        "exact-scene: {}",
        max_diff(&a, &b)
    );
}

/// A change to a document that takes its clips away.
type Undo = dyn Fn(&str) -> String;

fn ours_and_resvg(text: &str) -> (Image, Image, Vec<String>) {
    let doc = prefilter::svg::parse(text).unwrap();
    let options = RenderOptions::default();
    let ours = render_parallel(&doc.scene, &ExactEngine::new(), &options).unwrap();
    let theirs = prefilter::reference::render_resvg(text, &doc.scene, &options).unwrap();
    (ours, theirs, doc.unsupported)
}

/// The clip and viewport fixtures agree with resvg under the suite's tolerance, and the
/// same documents without their clips do not (so the comparison can fail).
#[test]
fn fixtures_agree_with_resvg_and_clips_matter() {
    let drop_clips = |t: &str| {
        let mut out = String::new();
        let mut rest = t;
        while let Some(i) = rest.find(" clip-path=\"") {
            out.push_str(&rest[..i]);
            let after = &rest[i + 12..];
            rest = &after[after.find('"').unwrap() + 1..];
        }
        out.push_str(rest);
        out
    };
    let open_viewports = |t: &str| {
        t.replace("<svg x=", "<svg overflow=\"visible\" x=")
            .replace("<svg id=", "<svg overflow=\"visible\" id=")
            .replace("<symbol ", "<symbol overflow=\"visible\" ")
    };
    let cases: [(&str, &Undo); 3] = [
        ("clip-paths.svg", &drop_clips),
        ("clip-conflation.svg", &drop_clips),
        ("viewports.svg", &open_viewports),
    ];
    for (name, undo) in cases {
        let text = std::fs::read_to_string(common::project_fixture(name)).unwrap();
        let (ours, theirs, unsupported) = ours_and_resvg(&text);
        assert!(unsupported.is_empty(), "{name}: {unsupported:?}");
        let share = common::share_of_pixels_off(&ours.data, &theirs.data, THRESHOLD);
        eprintln!("{name}: {:.3}% of pixels off against resvg", share * 100.0);
        assert!(share <= MAX_SHARE_OFF, "{name}: {:.3}%", share * 100.0);
        let (unclipped, _, _) = ours_and_resvg(&undo(&text));
        let share = common::share_of_pixels_off(&unclipped.data, &theirs.data, THRESHOLD);
        assert!(share > MAX_SHARE_OFF, "{name} without clips: only {share}");
    }
}

/// The tiny-skia reference draws clip paths as masks, as resvg does: on the clip and
/// viewport fixtures and on the marker fixture (whose marker viewports are clips) it agrees
/// with resvg under the suite's tolerance; where the clips change the picture (all but the
/// markers, whose viewports cut little), its render with the clips taken out does not.
#[test]
fn tiny_skia_reference_masks_clips_like_resvg() {
    fn strip(g: &mut prefilter::Group) -> usize {
        let mut n = usize::from(g.clip.take().is_some());
        for node in &mut g.children {
            if let prefilter::Node::Group(inner) = node {
                n += strip(inner);
            }
        }
        n
    }
    let options = RenderOptions::default();
    for (name, clips_matter) in [
        ("clip-paths.svg", true),
        ("clip-conflation.svg", true),
        ("viewports.svg", true),
        ("markers.svg", false),
    ] {
        let text = std::fs::read_to_string(common::project_fixture(name)).unwrap();
        let doc = prefilter::svg::parse(&text).unwrap();
        let tiny = prefilter::reference::render_tiny_skia(&doc.scene, &options).unwrap();
        let resvg = prefilter::reference::render_resvg(&text, &doc.scene, &options).unwrap();
        let share = common::share_of_pixels_off(&tiny.data, &resvg.data, THRESHOLD);
        eprintln!(
            "{name}: tiny-skia {:.3}% of pixels off against resvg",
            share * 100.0
        );
        assert!(share <= MAX_SHARE_OFF, "{name}: {:.3}%", share * 100.0);
        let mut scene = doc.scene.clone();
        assert!(strip(&mut scene.root) > 0, "{name} has clips");
        if clips_matter {
            let open = prefilter::reference::render_tiny_skia(&scene, &options).unwrap();
            let share = common::share_of_pixels_off(&open.data, &resvg.data, THRESHOLD);
            assert!(share > MAX_SHARE_OFF, "{name} without clips: only {share}");
        }
    }
}

/// The tiny-skia reference's clip masks count against its memory limit before each is made,
/// nested regions included: a chain of 12 nested clip paths on a 512² canvas (1 MiB of
/// canvas, 256 KiB a mask) needs at least 13 masks alive at once, so a limit of the canvas
/// and 8 masks refuses it with an error naming the clip masks, and one of 64 masks draws it
/// (a disc of radius 100 clipped by discs that all hold it: its area, as the mask product
/// of full coverage, is the disc's within tiny-skia's edge rounding).
#[test]
fn tiny_skia_clip_masks_are_counted_against_the_limit() {
    let disc = |r: f64| ClipShape::new(Path::circle(256.0, 256.0, r), FillRule::NonZero);
    let mut clip = ClipPath {
        shapes: vec![disc(200.0)],
        clip: None,
    };
    for i in 0..12 {
        clip = ClipPath {
            shapes: vec![disc(210.0 + i as f64)],
            clip: Some(Arc::new(clip)),
        };
    }
    let scene = clipped(512.0, 512.0, Path::circle(256.0, 256.0, 100.0), clip);
    let options = RenderOptions::default();
    let limits = |masks: u64| prefilter::reference::Limits {
        max_bytes: 4 * 512 * 512 + masks * 512 * 512,
    };
    let refused = prefilter::reference::render_tiny_skia_with(&scene, &options, &limits(8));
    match refused {
        Err(e) => assert!(e.to_string().contains("clip masks"), "{e}"),
        Ok(_) => panic!("13 masks drawn under a limit of 8"),
    }
    let image = prefilter::reference::render_tiny_skia_with(&scene, &options, &limits(64))
        .expect("drawn within 64 masks");
    let area: f64 = alpha(&image).iter().sum();
    let want = std::f64::consts::PI * 100.0 * 100.0;
    assert!((area - want).abs() < 1e-3 * want, "{area} against {want}");
}

/// References as resvg reads them: to no element, the element draws unclipped; to an
/// element that is not a `clipPath`, it is not drawn; a reference closing a cycle is left
/// out; `text` in a clip path is reported.
#[test]
fn bad_references_as_resvg() {
    let text = r##"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="20">
        <rect width="20" height="20" fill="green" clip-path="url(#missing)"/>
        <g clip-path="url(#plain)"><rect x="20" width="20" height="20" fill="blue"/></g>
        <rect id="plain" width="1" height="1" fill="none"/>
        <clipPath id="a" clip-path="url(#b)"><rect x="40" width="15" height="20"/></clipPath>
        <clipPath id="b" clip-path="url(#a)"><rect x="40" width="10" height="20"/></clipPath>
        <rect x="40" width="20" height="20" fill="red" clip-path="url(#a)"/>
        <clipPath id="c"><rect x="60" width="5" height="20" clip-path="url(#c)"/><rect x="70" width="5" height="20"/></clipPath>
        <rect x="60" width="20" height="20" fill="blue" clip-path="url(#c)"/>
        <clipPath id="t"><text x="80" y="15">T</text><rect x="90" width="5" height="20"/></clipPath>
        <rect x="80" width="20" height="20" fill="black" clip-path="url(#t)"/>
        </svg>"##;
    let (ours, theirs, unsupported) = ours_and_resvg(text);
    assert_eq!(unsupported, vec!["text".to_string()]);
    let a = |img: &Image, x: u32| img.pixel(x, 10)[3];
    for (x, want) in [
        (10, 1.0),
        (30, 0.0),
        (45, 1.0),
        (52, 0.0),
        (62, 1.0),
        (67, 0.0),
        (72, 1.0),
        (92, 1.0),
    ] {
        assert_eq!(a(&ours, x), want, "ours at x = {x}");
        if !(80..90).contains(&x) {
            assert_eq!(a(&theirs, x), want, "resvg at x = {x}");
        }
    }
}

/// Clipped scenes are bit-identical on one thread and on many.
#[test]
fn clipped_renders_are_the_same_on_any_thread_count() {
    let text = std::fs::read_to_string(common::project_fixture("clip-paths.svg")).unwrap();
    let doc = prefilter::svg::parse(&text).unwrap();
    let options = RenderOptions {
        width: Some(640),
        ..RenderOptions::default()
    };
    let serial = render_with_engine(&doc.scene, &mut ExactEngine::new(), &options).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let parallel = pool.install(|| render_parallel(&doc.scene, &ExactEngine::new(), &options));
    assert_eq!(serial.data, parallel.unwrap().data);
}

/// Under any memory budget a clipped render either gives the same pixels or is refused
/// with the budget's error: the clips' coverage and the exact cut are charged.
#[test]
fn clip_coverage_is_charged_to_the_budget() {
    let text = std::fs::read_to_string(common::project_fixture("clip-paths.svg")).unwrap();
    let doc = prefilter::svg::parse(&text).unwrap();
    let options = RenderOptions {
        width: Some(1280),
        ..RenderOptions::default()
    };
    let full = render_parallel(&doc.scene, &ExactEngine::new(), &options).unwrap();
    let canvas = 1280u64 * 960 * 16;
    let (mut refused, mut passed) = (0, 0);
    for extra in (0..30).map(|i| 1u64 << i) {
        let limited = RenderOptions {
            max_memory: canvas + extra,
            ..options.clone()
        };
        match render_parallel(&doc.scene, &ExactEngine::new(), &limited) {
            Ok(image) => {
                passed += 1;
                assert_eq!(image.data, full.data, "budget {extra}");
            }
            Err(Error::Budget(_)) => refused += 1,
            Err(e) => panic!("budget {extra}: {e}"),
        }
    }
    assert!(
        refused > 0 && passed > 0,
        "refused {refused}, passed {passed}"
    );
}

/// Clip paths naming each other from several shapes, or in long chains, are refused with
/// one error instead of growing without bound.
#[test]
fn clip_bombs_are_refused() {
    let svg = |defs: String, root: &str| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64"><defs>{defs}</defs><rect width="64" height="64" clip-path="url(#{root})"/></svg>"#
        )
    };
    let tree: String = (0..30)
        .map(|i| {
            let child = format!(
                r#"<rect width="64" height="64" clip-path="url(#c{})"/>"#,
                i + 1
            );
            format!(
                r#"<clipPath id="c{i}" clipPathUnits="objectBoundingBox">{child}{child}</clipPath>"#
            )
        })
        .chain([r#"<clipPath id="c30"><rect width="64" height="64"/></clipPath>"#.to_string()])
        .collect();
    let chain: String = (0..200)
        .map(|i| {
            format!(
                r#"<clipPath id="e{i}" clip-path="url(#e{})"><rect width="64" height="64"/></clipPath>"#,
                i + 1
            )
        })
        .collect();
    let options = RenderOptions::default();
    let tree = prefilter::svg::parse(&svg(tree, "c0")).unwrap();
    match render_parallel(&tree.scene, &ExactEngine::new(), &options) {
        Err(Error::Budget(m)) => assert!(m.contains("clip paths expand"), "{m}"),
        other => panic!("tree: {:?}", other.map(|_| ())),
    }
    let e = prefilter::svg::parse(&svg(chain, "e0")).unwrap_err();
    assert!(e.to_string().contains("nested too deep"), "{e}");
}

#[test]
fn viewport_clips_are_left_out_only_where_nothing_reaches_past() {
    fn clips(nodes: &[prefilter::Node]) -> usize {
        nodes
            .iter()
            .map(|n| match n {
                prefilter::Node::Group(g) => g.clip.is_some() as usize + clips(&g.children),
                prefilter::Node::Shape(_) => 0,
            })
            .sum()
    }
    let viewport = |content: &str| {
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100"><svg x="10" y="10" width="50" height="50">{content}</svg></svg>"#
        );
        clips(&prefilter::svg::parse(&text).unwrap().scene.root.children)
    };
    // Inside the viewport, the clip would change nothing and is left out.
    assert_eq!(viewport(r#"<rect x="5" y="5" width="40" height="40"/>"#), 0);
    assert_eq!(viewport(r#"<circle cx="25" cy="25" r="25"/>"#), 0);
    // A fill past the edge, or a stroke whose pen reaches past it, keeps the clip.
    assert_eq!(viewport(r#"<rect x="5" y="5" width="80" height="40"/>"#), 1);
    assert_eq!(
        viewport(
            r#"<rect x="1" y="1" width="48" height="48" fill="none" stroke="red" stroke-width="4"/>"#
        ),
        1
    );
    assert_eq!(viewport(r#"<circle cx="25" cy="25" r="25.01"/>"#), 1);
}
