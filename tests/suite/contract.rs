//! The engine contract: every engine in the method registry runs the same catalogue and must
//! keep the promises of `CoverageEngine` — values in [0, 1]; cells and spans disjoint, on
//! the canvas and in the rows asked for; the same values in any band; deterministic, forks
//! included; invariant under integer translations within its bound; total coverage within
//! its bound of the truth for its filter; primitives it claims agreeing with the general
//! route. A new engine joins by registering (its `examples` in `src/methods.rs`).

use glam::{DAffine2, DVec2};
use prefilter::edges::Edges;
use prefilter::engine::{CoverageEngine, FillRegion, Filter, PrimitiveRegion};
use prefilter::methods::REGISTRY;
use prefilter::{flatten, Coverage, FillRule, Method, Path, Primitive, Style};

const W: u32 = 40;
const H: u32 = 36;

/// Every registered method that has a coverage engine, by its example specs. Scene renderers
/// (`abuffer`, `ssaa`, `fxaa`, the references) have no per-item coverage to check here: they
/// composite across items per sample, and `tests/suite/abuffer.rs` runs their examples
/// (values, determinism, thread counts) and checks them against their truths.
fn engines() -> Vec<Method> {
    let methods: Vec<Method> = REGISTRY
        .iter()
        .flat_map(|e| e.examples.iter())
        .map(|s| s.parse::<Method>().unwrap_or_else(|e| panic!("{s}: {e}")))
        .filter(|m| m.engine().is_some())
        .collect();
    assert!(methods.len() >= 3, "the registry lost its engines");
    methods
}

/// The catalogue: convex, concave, self-overlapping (both rules), curved, thin, partly off
/// the canvas.
fn catalogue() -> Vec<(&'static str, Path, FillRule)> {
    let mut star = Path::new();
    for k in 0..5 {
        let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
        let p = DVec2::new(20.3 + 14.0 * a.sin(), 18.1 - 14.0 * a.cos());
        if k == 0 {
            star.move_to(p.x, p.y);
        } else {
            star.line_to(p.x, p.y);
        }
    }
    star.close();
    let mut sliver = Path::new();
    sliver
        .move_to(2.2, 3.0)
        .line_to(37.9, 30.1)
        .line_to(37.9, 30.4)
        .close();
    let mut off = Path::new();
    off.move_to(-20.0, 5.5)
        .line_to(30.7, -8.0)
        .line_to(55.0, 40.0)
        .close();
    let mut curve = Path::new();
    curve
        .move_to(4.0, 30.0)
        .cubic_to(10.0, -10.0, 30.0, 50.0, 36.0, 6.0)
        .quad_to(20.0, 20.0, 4.0, 30.0)
        .close();
    vec![
        ("star nonzero", star.clone(), FillRule::NonZero),
        ("star even-odd", star, FillRule::EvenOdd),
        ("sliver", sliver, FillRule::NonZero),
        ("off canvas", off, FillRule::EvenOdd),
        ("curve", curve, FillRule::NonZero),
        ("disc", Path::circle(19.6, 17.3, 9.7), FillRule::NonZero),
        ("rect", Path::rect(3.3, 4.6, 21.2, 13.9), FillRule::EvenOdd),
    ]
}

fn edges_of(path: &Path) -> Edges {
    let mut edges = Edges::new(W, H);
    flatten(path, 1e-3, &mut edges);
    edges
}

fn fill(engine: &mut dyn CoverageEngine, edges: &Edges, rule: FillRule) -> Coverage {
    let mut out = Coverage::default();
    engine.fill(&FillRegion::whole(edges, rule), &mut out);
    out
}

/// Per-pixel error bound against the truth for the engine's filter, on pixels an edge
/// reaches: the stratified bound 2/N + 2/N² for supersampling (plus the truth's own, that of
/// 32 × 32 samples), 1e-6 for exact, the tables' 1e-3 for the cone engine (plus 1e-3 for
/// its radial Gaussian against the truth's separable one, and the truth's own), 1 for one
/// point sample.
fn bound(method: &Method) -> f64 {
    let spec = method.spec();
    let truth_own = 2.0 / 32.0 + 2.0 / (32.0 * 32.0);
    if spec == "exact" {
        return 1e-6;
    }
    if spec.starts_with("cone") {
        return 2e-3 + truth_own;
    }
    match spec.split(':').nth(1).and_then(|n| n.parse::<f64>().ok()) {
        Some(n) => 2.0 / n + 2.0 / (n * n) + truth_own,
        None => 1.0,
    }
}

/// The truth for a filter: exact area for the box, 32×32 samples otherwise.
fn truth(filter: Filter) -> Box<dyn CoverageEngine> {
    let spec = match filter {
        Filter::Box => "exact".to_string(),
        f => format!("supersample:32:{f}"),
    };
    spec.parse::<Method>().unwrap().engine().unwrap()
}

/// Structure: values in [0, 1], on the canvas, in `rows`, each pixel at most once.
fn check_structure(what: &str, cov: &Coverage, rows: std::ops::Range<u32>) {
    let mut seen = vec![false; (W * H) as usize];
    let mut mark = |x: u32, y: u32| {
        assert!(
            x < W && rows.contains(&y),
            "{what}: pixel ({x}, {y}) outside"
        );
        let i = (y * W + x) as usize;
        assert!(!seen[i], "{what}: pixel ({x}, {y}) twice");
        seen[i] = true;
    };
    for c in &cov.cells {
        assert!(
            (0.0..=1.0).contains(&c.value),
            "{what}: cell value {}",
            c.value
        );
        mark(c.x, c.y);
    }
    for s in &cov.spans {
        assert!(
            (0.0..=1.0).contains(&s.value),
            "{what}: span value {}",
            s.value
        );
        assert!(s.x0 < s.x1, "{what}: empty span");
        for x in s.x0..s.x1 {
            mark(x, s.y);
        }
    }
}

#[test]
fn values_structure_bands_and_determinism() {
    for method in engines() {
        for (name, path, rule) in catalogue() {
            let what = format!("{method} / {name}");
            let edges = edges_of(&path);
            let mut engine = method.engine().unwrap();
            engine.prepare();
            let whole = fill(&mut *engine, &edges, rule);
            check_structure(&what, &whole, 0..H);
            let dense = whole.to_dense(W, H);
            // Determinism, and a fork computes the same.
            assert_eq!(
                fill(&mut *engine, &edges, rule).to_dense(W, H),
                dense,
                "{what}"
            );
            let mut fork = engine.fork();
            assert_eq!(
                fill(&mut *fork, &edges, rule).to_dense(W, H),
                dense,
                "{what} fork"
            );
            // Bands of 7 rows give the same pixels, bit for bit.
            let mut banded = vec![0.0; dense.len()];
            for y0 in (0..H).step_by(7) {
                let rows = y0..(y0 + 7).min(H);
                let mut out = Coverage::default();
                let region = FillRegion::whole(&edges, rule).with_rows(rows.clone());
                engine.fill(&region, &mut out);
                check_structure(&format!("{what} rows {rows:?}"), &out, rows);
                for (b, v) in banded.iter_mut().zip(out.to_dense(W, H)) {
                    *b += v;
                }
            }
            assert_eq!(banded, dense, "{what}: bands differ from the whole");
        }
    }
}

#[test]
fn totals_and_pixels_within_bound_of_the_truth() {
    for method in engines() {
        let mut engine = method.engine().unwrap();
        let mut truth = truth(engine.filter());
        let b = bound(&method);
        for (name, path, rule) in catalogue() {
            let edges = edges_of(&path);
            let got = fill(&mut *engine, &edges, rule).to_dense(W, H);
            let want = fill(&mut *truth, &edges, rule).to_dense(W, H);
            let partial = want.iter().filter(|v| **v > 0.0 && **v < 1.0).count() as f64;
            let total = |v: &[f64]| v.iter().sum::<f64>();
            let err = (total(&got) - total(&want)).abs();
            assert!(
                err <= b * partial.max(1.0),
                "{method} / {name}: total {} vs {} (bound {b} × {partial} pixels)",
                total(&got),
                total(&want)
            );
            if b < 1.0 {
                let worst = got
                    .iter()
                    .zip(&want)
                    .map(|(g, t)| (g - t).abs())
                    .fold(0.0, f64::max);
                assert!(
                    worst <= b,
                    "{method} / {name}: pixel error {worst} over {b}"
                );
            }
        }
    }
}

#[test]
fn integer_translations_move_the_pixels() {
    for method in engines() {
        let mut engine = method.engine().unwrap();
        let b = bound(&method);
        for (name, path, rule) in catalogue() {
            let (dx, dy) = (3u32, 2u32);
            let shifted = path.transformed(&DAffine2::from_translation(DVec2::new(
                dx as f64, dy as f64,
            )));
            let a = fill(&mut *engine, &edges_of(&path), rule).to_dense(W, H);
            let s = fill(&mut *engine, &edges_of(&shifted), rule).to_dense(W, H);
            // Compare where both the pixel and its source are away from the canvas sides.
            for y in 4..H - 4 - dy {
                for x in 4..W - 4 - dx {
                    let (p, q) = (a[(y * W + x) as usize], s[((y + dy) * W + x + dx) as usize]);
                    assert!(
                        (p - q).abs() <= 2.0 * b,
                        "{method} / {name}: ({x}, {y}) {p} moved to {q}"
                    );
                }
            }
        }
    }
}

#[test]
fn claimed_primitives_agree_with_the_general_route() {
    let rects = [
        Path::rect(3.3, 4.6, 21.2, 13.9),
        Path::rect(-5.0, 10.25, 100.0, 0.5),
        Path::rect(7.0, 8.0, 5.0, 5.0),
        Path::rect(12.4, 12.4, 0.2, 0.3),
    ];
    let discs = [
        Path::circle(19.6, 17.3, 9.7),
        Path::circle(0.3, 30.0, 12.0),
        Path::circle(20.5, 20.5, 0.4),
    ];
    let mut claims = 0;
    for method in engines() {
        let mut engine = method.engine().unwrap();
        let b = bound(&method).min(1e-3);
        for path in rects.iter().chain(&discs) {
            let style = Style::Fill(FillRule::NonZero);
            let Some(p) = Primitive::recognise(path, &style, DAffine2::IDENTITY) else {
                panic!("{path:?} not recognised");
            };
            if !engine.claims(p.kind()) {
                continue;
            }
            claims += 1;
            let mut out = Coverage::default();
            let region = PrimitiveRegion {
                primitive: p,
                width: W,
                height: H,
                rows: 0..H,
            };
            engine.fill_primitive(&region, &mut out);
            check_structure(&format!("{method} {p:?}"), &out, 0..H);
            let general = fill(&mut *engine, &edges_of(path), FillRule::NonZero);
            for (i, (a, g)) in out
                .to_dense(W, H)
                .iter()
                .zip(general.to_dense(W, H))
                .enumerate()
            {
                assert!((a - g).abs() <= b, "{method} {p:?} pixel {i}: {a} vs {g}");
            }
        }
    }
    assert!(claims > 0, "no engine claims a primitive any more");
}
