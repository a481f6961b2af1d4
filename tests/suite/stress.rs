//! The stress catalogue (tests/support/catalogue.rs) through the API: every case rendered by
//! `prefilter::render` with the exact engine (or, for the 8192² canvas, the engine's sparse
//! output, which needs no canvas) and held to its bound against the independent truth; and
//! through tiny-skia, whose errors are measured and reported, not bounded.
//!
//! `stress_table` prints the measurements as a markdown table (run with `--nocapture`) and
//! writes it to `target/stress-table.md`.

use crate::support;

use prefilter::edges::Edges;
use prefilter::engine::{CoverageEngine, FillRegion};
use prefilter::Coverage;
use prefilter::{ExactEngine, Method, Style};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;
use std::time::Instant;
use support::catalogue::{self, Case, Measured, CASES};

/// One case with its measurements, computed once per test binary.
struct Outcome {
    case: Case,
    /// Exact engine through the API: the measurement, or what went wrong.
    exact: Result<Measured, String>,
    exact_ms: f64,
    /// tiny-skia: the measurement, or why there is none.
    tiny_skia: Result<Measured, String>,
}

fn panic_message(e: Box<dyn std::any::Any + Send>) -> String {
    e.downcast_ref::<String>()
        .cloned()
        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "panic".into())
}

/// The exact engine's coverage of the case's item without a canvas: the engine's cells and
/// spans, every covered pixel once. (For fills: the device-space path is the user path under
/// the item's transform, as the render pipeline makes it.)
fn sparse_exact(case: &Case) -> Coverage {
    let Style::Fill(rule) = case.style else {
        panic!("{}: the sparse path takes fills only", case.name);
    };
    let device = case.path.transformed(&case.transform);
    let mut lines = Vec::new();
    prefilter::flatten(&device, case.tolerance, &mut lines);
    let mut edges = Edges::new(case.width, case.height);
    for l in lines {
        edges.push(l);
    }
    let region = FillRegion::whole(&edges, rule);
    let mut cov = Coverage::default();
    ExactEngine::new().fill(&region, &mut cov);
    cov
}

fn measure_exact(case: &Case) -> Result<Measured, String> {
    let w = case.width;
    catch_unwind(AssertUnwindSafe(|| {
        if case.dense_api {
            let img = prefilter::render(&case.scene(), &Method::exact(), &case.options())
                .map_err(|e| format!("render failed: {e}"))?;
            let black = img.data.iter().all(|p| p[..3] == [0.0; 3]);
            if !black {
                return Err("colour channels of a black path are not 0".into());
            }
            let alpha: Vec<f32> = img.data.iter().map(|p| p[3]).collect();
            Ok(Measured::dense(&case.truth, w, &alpha))
        } else {
            let cov = sparse_exact(case);
            let cells = cov
                .cells
                .iter()
                .map(|c| (c.y as u64 * w as u64 + c.x as u64, c.value));
            let spans = cov.spans.iter().flat_map(|s| {
                (s.x0..s.x1).map(move |x| (s.y as u64 * w as u64 + x as u64, s.value))
            });
            Ok(Measured::new(&case.truth, w, cells.chain(spans)))
        }
    }))
    .unwrap_or_else(|e| Err(format!("panic: {}", panic_message(e))))
}

fn measure_tiny_skia(case: &Case) -> Result<Measured, String> {
    case.tiny_skia.map_err(|why| format!("n/a: {why}"))?;
    catch_unwind(AssertUnwindSafe(|| {
        let img = prefilter::reference::render_tiny_skia(&case.scene(), &case.options())
            .map_err(|e| format!("render failed: {e}"))?;
        let alpha: Vec<f32> = img.data.iter().map(|p| p[3]).collect();
        Ok(Measured::dense(&case.truth, case.width, &alpha))
    }))
    .unwrap_or_else(|e| Err(format!("panic: {}", panic_message(e))))
}

fn outcome(index: usize) -> &'static Outcome {
    static ALL: OnceLock<Vec<OnceLock<Outcome>>> = OnceLock::new();
    let all = ALL.get_or_init(|| CASES.iter().map(|_| OnceLock::new()).collect());
    all[index].get_or_init(|| {
        let case = catalogue::build(CASES[index].0);
        let start = Instant::now();
        let exact = measure_exact(&case);
        let exact_ms = start.elapsed().as_secs_f64() * 1e3;
        let tiny_skia = measure_tiny_skia(&case);
        Outcome {
            case,
            exact,
            exact_ms,
            tiny_skia,
        }
    })
}

fn check(name: &str) {
    let i = CASES
        .iter()
        .position(|(n, _)| *n == name)
        .expect("case in catalogue");
    let o = outcome(i);
    let m = o.exact.as_ref().unwrap_or_else(|e| panic!("{name}: {e}"));
    eprintln!(
        "{name}: exact max err {:.3e}, area err {:.3e} ({:.1} ms); truth: {}",
        m.max_abs, m.area_err, o.exact_ms, o.case.truth.source
    );
    if let Err(e) = m.check(&o.case, "exact engine, API") {
        panic!("{e}");
    }
    // tiny-skia is measured, not bounded; but as `--method tiny-skia` it must not panic
    // and must give coverage in [0, 1].
    match &o.tiny_skia {
        Ok(t) => assert_eq!(
            t.invalid_count, 0,
            "{name}: tiny-skia values {:?}",
            t.invalid
        ),
        Err(e) => assert!(e.starts_with("n/a"), "{name}: tiny-skia: {e}"),
    }
}

macro_rules! case_tests {
    ($($name:ident)*) => {
        $(
            #[test]
            fn $name() {
                check(stringify!($name));
            }
        )*
    };
}
crate::for_each_stress_case!(case_tests);

fn sci(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.is_finite() {
        format!("{v:.2e}")
    } else {
        format!("{v}")
    }
}

fn cells(r: &Result<Measured, String>, empty_truth: bool) -> (String, String) {
    match r {
        Ok(m) => (
            sci(m.max_abs),
            if empty_truth {
                format!("{} px²", sci(m.area_err))
            } else {
                sci(m.area_err)
            },
        ),
        Err(e) => {
            let short: String = e.chars().take(60).collect();
            (short.replace('|', "/"), String::new())
        }
    }
}

#[test]
fn stress_table() {
    let mut table = String::from(
        "| case | exact max err | exact area err | tiny-skia max err | tiny-skia area err |\n\
         |---|---|---|---|---|\n",
    );
    let mut notes = String::new();
    for i in 0..CASES.len() {
        let o = outcome(i);
        let empty = o.case.truth.area == 0.0;
        let (em, ea) = cells(&o.exact, empty);
        let (tm, ta) = cells(&o.tiny_skia, empty);
        table.push_str(&format!(
            "| {} | {em} | {ea} | {tm} | {ta} |\n",
            o.case.name
        ));
        notes.push_str(&format!("- `{}`: {}", o.case.name, o.case.what));
        if !o.case.bound.why.is_empty() {
            notes.push_str(&format!(
                " — bound: max {:.0e}, area {:.1e}: {}",
                o.case.bound.max_abs, o.case.bound.rel_area, o.case.bound.why
            ));
        }
        notes.push('\n');
    }
    let text = format!(
        "{table}\nArea errors are relative (|Σ − area| / area), or absolute Σ in px² where the \
         truth is empty. Bounds for the exact engine: max {:.0e}, area {:.0e} unless noted.\n\n{notes}",
        catalogue::MAX_ABS,
        catalogue::REL_AREA
    );
    eprintln!("\n{text}");
    let target = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("target directory")
        .join("stress-table.md");
    std::fs::write(&target, &text).expect("write stress-table.md");
    eprintln!("written to {}", target.display());
}
