//! The report's rows as CSV and as markdown tables (one per input).

use super::points::{pareto_front, points};
use super::{Machine, EXACT_CHECK, SCENE_CHECK, SCENE_TRUTH};
use crate::metrics::Errors;
use std::fmt::Write;

/// One measured render: a method on an input, against its ground truth.
#[derive(Clone, Debug)]
pub struct Row {
    /// The input's file stem.
    pub fixture: String,
    /// The method as listed, or `exact vs supersample:64:box`, or `exact@1/16` (sweep).
    pub method: String,
    /// The ground truth it is measured against.
    pub truth: String,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Median rasterise + composite time in milliseconds.
    pub median_ms: f64,
    /// Metrics on the alpha channel (coverage, for opaque paint).
    pub coverage: Errors,
    /// Metrics on premultiplied linear-light RGBA.
    pub color: Errors,
    /// Metrics on premultiplied linear-light RGBA against the scene truth
    /// ([`super::SCENE_TRUTH`]), for box-filter methods when that truth was rendered:
    /// conflation where shapes share an edge shows here, not in [`Row::color`].
    pub scene: Option<Errors>,
    /// Why this input (method empty) or this method on it could not be measured; the other
    /// fields are then empty (NaN, 0).
    pub error: Option<String>,
}

impl Row {
    /// The row of a render that failed: the error text, no measurements.
    pub fn failed(fixture: String, method: &str, error: String) -> Row {
        let none = Errors {
            max_abs: f64::NAN,
            mean_abs_edge: f64::NAN,
            rms: f64::NAN,
            psnr: f64::NAN,
            rel_area: f64::NAN,
        };
        Row {
            fixture,
            method: method.to_string(),
            truth: String::new(),
            width: 0,
            height: 0,
            median_ms: f64::NAN,
            coverage: none,
            color: none,
            scene: None,
            error: Some(error),
        }
    }
}

/// The CSV header; the first seven columns are the contract of DESIGN.md 5. `error` is empty
/// for a measured row; a failed one has only `fixture`, `method` and `error`.
pub const CSV_HEADER: &str = "fixture,method,median_ms,max_abs,mean_abs_edge,rms,rel_area_err,\
psnr,width,height,truth,color_max_abs,color_mean_abs_edge,color_rms,color_psnr,color_rel_area_err,\
scene_truth,scene_color_max_abs,scene_color_rms,error";

/// Quote a CSV field when it needs it.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// All rows as CSV (coverage metrics first, then colour metrics with a `color_` prefix).
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in rows {
        if let Some(e) = &r.error {
            let empty = ",".repeat(17);
            let _ = writeln!(
                s,
                "{},{}{empty},{}",
                field(&r.fixture),
                field(&r.method),
                field(e)
            );
            continue;
        }
        let (c, k) = (&r.coverage, &r.color);
        let scene = match &r.scene {
            Some(e) => format!("{},{},{}", field(super::SCENE_TRUTH), e.max_abs, e.rms),
            None => ",,".into(),
        };
        let _ = writeln!(
            s,
            "{},{},{:.4},{},{},{},{},{},{},{},{},{},{},{},{},{},{scene},",
            field(&r.fixture),
            field(&r.method),
            r.median_ms,
            c.max_abs,
            c.mean_abs_edge,
            c.rms,
            c.rel_area,
            c.psnr,
            r.width,
            r.height,
            field(&r.truth),
            k.max_abs,
            k.mean_abs_edge,
            k.rms,
            k.psnr,
            k.rel_area,
        );
    }
    s
}

fn sci(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.is_finite() {
        format!("{v:.2e}")
    } else {
        format!("{v}")
    }
}

/// Milliseconds with three significant figures or so ("–" when not timed).
fn ms(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else if v >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

fn db(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1}")
    } else {
        "∞".into()
    }
}

/// The markdown report: machine, date, command, then one table per input.
pub fn markdown(
    rows: &[Row],
    methods: &[&str],
    machine: &Machine,
    runs: u32,
    command: &str,
) -> String {
    let mut s = String::from("# prefilter report\n\n");
    let cpu = machine.cpu.as_deref().unwrap_or("unknown CPU");
    let _ = writeln!(
        s,
        "- Machine: {cpu}, {} ({} logical CPUs, `nproc`)",
        machine.arch, machine.nproc
    );
    let _ = writeln!(s, "- Date: {} (UTC)", machine.date);
    let _ = writeln!(s, "- Command: `{command}`");
    let _ = writeln!(
        s,
        "- Time: median of {runs} timed runs after one warm-up, in one process, of the \
         rasterising and compositing (`prefilter::render`; parsing and encoding excluded). \
         `resvg`'s time includes its own SVG parse."
    );
    let _ = writeln!(
        s,
        "- Ground truth: box-filter methods against two truths. Coverage truth `exact` (each \
         item's exact coverage composited as alpha; column *truth*), itself checked against \
         `{EXACT_CHECK}` (row `exact vs {EXACT_CHECK}`); and scene truth `{SCENE_TRUTH}` (the \
         box-filtered composited scene: where shapes share an edge, compositing coverage as \
         alpha lets the background bleed through, and that conflation shows only in the \
         *scene* columns), itself checked against `{SCENE_CHECK}` (row \
         `{SCENE_TRUTH} vs {SCENE_CHECK}`). Other filters against `supersample:128:FILTER`. \
         Tolerance sweep: `exact@T` is `exact` at flattening tolerance T px against `exact` \
         at the default 1/1024 px."
    );
    let _ = writeln!(
        s,
        "- Errors on unquantised values (DESIGN.md 3.5): *max*, *edge mean* (mean over pixels \
         the truth covers partly), *RMS*, *PSNR* and *area* (relative area error) on coverage \
         (alpha); *colour max* and *colour RMS* on premultiplied linear-light RGBA. A scene with \
         an opaque background has alpha 1 everywhere, so its coverage columns read 0 and only \
         the colour columns measure anything. The plot shows colour RMS against the most \
         accurate truth for each method's filter (the scene truth for box methods), methods \
         that are their own truth at their verified bound, and each input's *Pareto front*: \
         the methods no other method beats on both error and time (listed under each table)."
    );
    let has_ts = methods.contains(&"tiny-skia");
    let mut fixtures: Vec<&str> = Vec::new();
    for r in rows {
        if !fixtures.contains(&r.fixture.as_str()) {
            fixtures.push(&r.fixture);
        }
    }
    s.push_str("\n![error against time](report.svg)\n");
    for fx in fixtures {
        let (rs, failed): (Vec<&Row>, Vec<&Row>) = rows
            .iter()
            .filter(|r| r.fixture == fx)
            .partition(|r| r.error.is_none());
        if rs.is_empty() {
            let _ = writeln!(s, "\n## {fx} (not measured)\n");
            write_errors(&mut s, &failed);
            continue;
        }
        let (w, h) = (rs[0].width, rs[0].height);
        let _ = writeln!(s, "\n## {fx} ({w} × {h} px)\n");
        let ts = rs
            .iter()
            .find(|r| r.method == "tiny-skia")
            .map(|r| r.median_ms);
        s.push_str("| method | truth | median ms |");
        if has_ts {
            s.push_str(" × tiny-skia |");
        }
        s.push_str(
            " max | edge mean | RMS | PSNR dB | area | colour max | colour RMS \
             | scene colour max | scene colour RMS |\n",
        );
        s.push_str("|---|---|--:|");
        if has_ts {
            s.push_str("--:|");
        }
        s.push_str("--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
        for r in rs {
            let _ = write!(
                s,
                "| `{}` | `{}` | {} |",
                r.method,
                r.truth,
                ms(r.median_ms)
            );
            if has_ts {
                match ts {
                    Some(t) if t > 0.0 && r.median_ms.is_finite() => {
                        let _ = write!(s, " {:.2} |", r.median_ms / t);
                    }
                    _ => s.push_str(" – |"),
                }
            }
            let (c, k) = (&r.coverage, &r.color);
            let (scene_max, scene_rms) = match &r.scene {
                Some(e) => (sci(e.max_abs), sci(e.rms)),
                None => ("–".into(), "–".into()),
            };
            let _ = writeln!(
                s,
                " {} | {} | {} | {} | {} | {} | {} | {scene_max} | {scene_rms} |",
                sci(c.max_abs),
                sci(c.mean_abs_edge),
                sci(c.rms),
                db(c.psnr),
                sci(c.rel_area),
                sci(k.max_abs),
                sci(k.rms),
            );
        }
        let pts = points(rows, fx);
        let front: Vec<String> = pareto_front(&pts)
            .into_iter()
            .map(|i| format!("`{}`", pts[i].label))
            .collect();
        if !front.is_empty() {
            let _ = writeln!(s, "\nPareto front (fastest first): {}.", front.join(" → "));
        }
        if !failed.is_empty() {
            s.push('\n');
            write_errors(&mut s, &failed);
        }
    }
    s
}

/// The failed rows of one input as a list: `- method: error: text`.
fn write_errors(s: &mut String, failed: &[&Row]) {
    for r in failed {
        let error = r.error.as_deref().unwrap_or_default();
        if r.method.is_empty() {
            let _ = writeln!(s, "- error: {error}");
        } else {
            let _ = writeln!(s, "- `{}`: error: {error}", r.method);
        }
    }
}
