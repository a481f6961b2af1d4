//! `prefilter report`: render every input with every method in one process, time it, measure
//! each render against the ground truth for its filter, and write `report.csv`, `report.md`
//! and `report.svg` (error against time, log–log).
//!
//! Timing: one warm-up render, then `runs` timed renders; the median of the time spent in
//! [`crate::render`] (rasterising and compositing; parsing and encoding excluded). For
//! `resvg` the timed call is [`crate::reference::render_resvg`], which parses the SVG itself.
//!
//! Ground truth per filter: box methods (`exact`, `point`, `tiny-skia`, `resvg`,
//! `supersample:N:box[:PATTERN]`, `abuffer`, `ssaa:N:box`, `fxaa`, `exact-scene`) are
//! measured against two truths. The *coverage* truth is the `exact` render: each item's exact
//! box-filtered coverage composited as alpha, what every coverage rasteriser aims at; the
//! `exact` engine is itself checked against `supersample:64:box` (the row
//! `exact vs supersample:64:box`). The *scene* truth is `exact-scene`: the box-filtered image
//! of the composited scene, without conflation where shapes share an edge; it is checked
//! against `ssaa:64:box` (the row `exact-scene vs ssaa:64:box`). Other filters are measured
//! against `supersample:128:FILTER` (or the largest N the engine accepts below it). The
//! tolerance sweep measures `exact` at 1, 1/4, 1/16 and 1/256 px against `exact` at the
//! default tolerance (1/1024 px).
//!
//! Inputs are read and measured one at a time, and each render is dropped as soon as it is
//! measured: at most one input, its two ground truths and one render are held at once. An input
//! that cannot be read, parsed or rendered becomes an error row ([`Row::error`]) and the
//! others go on; so does a method that fails on an input.

mod plot;
mod points;
mod table;

use crate::engine::Filter;
use crate::geometry::DEFAULT_TOLERANCE;
use crate::metrics::{compare_coverage, compare_linear};
use crate::{ColorSpace, Error, Image, Method, RenderOptions, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::time::Instant;
pub use table::Row;

/// The methods reported when `--methods` is not given.
pub const DEFAULT_METHODS: &str = "exact,supersample:16:box,point,tiny-skia";

/// The most timed runs per render (`--runs`).
pub const MAX_RUNS: u32 = 1000;

/// The files a report writes into its folder.
pub const FILES: [&str; 3] = ["report.csv", "report.md", "report.svg"];

/// The ground truth the `exact` engine is checked against.
pub const EXACT_CHECK: &str = "supersample:64:box";

/// The truth of the whole scene for box-filter methods: the box-filtered composited image.
pub const SCENE_TRUTH: &str = "exact-scene";

/// The ground truth the scene truth is checked against.
pub const SCENE_CHECK: &str = "ssaa:64:box";

/// The tolerances of the sweep, in pixels, with their labels.
pub const SWEEP: [(f64, &str); 4] = [
    (1.0, "1"),
    (0.25, "1/4"),
    (1.0 / 16.0, "1/16"),
    (1.0 / 256.0, "1/256"),
];

/// What to report on.
#[derive(Clone, Debug)]
pub struct Config {
    /// The SVG files to render.
    pub inputs: Vec<PathBuf>,
    /// Comma-separated method names.
    pub methods: String,
    /// Timed runs per render (after one warm-up), 1 to [`MAX_RUNS`].
    pub runs: u32,
    /// Output width in pixels (the height follows).
    pub width: Option<u32>,
    /// The largest input file read, in bytes (see [`crate::input`]).
    pub max_input: u64,
    /// The memory budget of each input's reading and of each render (see [`crate::budget`]).
    pub max_memory: u64,
    /// Where report.csv, report.md and report.svg go.
    pub out_dir: PathBuf,
}

/// One input, read and parsed.
struct Input {
    stem: String,
    text: String,
    scene: crate::Scene,
}

/// The machine and the date, for the report's header.
#[derive(Clone, Debug)]
pub struct Machine {
    /// Logical processors.
    pub nproc: usize,
    /// Machine architecture (`uname -m`).
    pub arch: String,
    /// Processor model, when known.
    pub cpu: Option<String>,
    /// The day, UTC, as YYYY-MM-DD.
    pub date: String,
}

impl Machine {
    fn detect() -> Machine {
        let arch = std::process::Command::new("uname")
            .arg("-m")
            .output()
            .ok()
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        });
        Machine {
            nproc: std::thread::available_parallelism().map_or(1, |n| n.get()),
            arch,
            cpu,
            date: today_utc(),
        }
    }
}

/// Today's date (UTC) as `YYYY-MM-DD`.
fn today_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    // Howard Hinnant's civil-from-days.
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The method names of a comma-separated list, parsed, without repeats.
pub fn parse_methods(list: &str) -> Result<Vec<(String, Method)>> {
    let mut out: Vec<(String, Method)> = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let method: Method = name.parse()?;
        if !out.iter().any(|(n, _)| n == name) {
            out.push((name.to_string(), method));
        }
    }
    if out.is_empty() {
        return Err(Error::Method(format!("no methods in `{list}`")));
    }
    Ok(out)
}

/// The filter a method's render approximates (`None`: the box filter).
fn non_box_filter(method: &Method) -> Option<Filter> {
    Some(method.filter()).filter(|f| *f != Filter::Box)
}

/// The ground truth for a non-box filter: `supersample:N:FILTER` with the largest N ≤ 128
/// the engine accepts.
fn filter_truth(filter: Filter) -> Result<(String, Method)> {
    for n in [128, 64, 32, 16] {
        let name = format!("supersample:{n}:{filter}");
        if let Ok(m) = name.parse::<Method>() {
            return Ok((name, m));
        }
    }
    Err(Error::Method(format!(
        "no ground truth for filter {filter}"
    )))
}

/// Render once (untimed for ground truths, or the warm-up) and `runs` times more, timed.
fn render_timed(
    input: &Input,
    method: &Method,
    options: &RenderOptions,
    runs: u32,
    bar: &ProgressBar,
) -> Result<(Image, f64)> {
    let once = || crate::render_document(&input.text, &input.scene, method, options);
    let image = once()?;
    bar.inc(1);
    let mut times = Vec::with_capacity(runs as usize);
    for _ in 0..runs {
        let start = Instant::now();
        let img = once()?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        drop(img);
        bar.inc(1);
    }
    Ok((image, median(&mut times)))
}

/// The median of some values (NaN for none).
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn row(input: &Input, method: String, truth: &str, image: &Image, t: &Image, ms: f64) -> Row {
    Row {
        fixture: input.stem.clone(),
        method,
        truth: truth.to_string(),
        width: image.width,
        height: image.height,
        median_ms: ms,
        coverage: compare_coverage(image, t),
        color: compare_linear(image, t),
        scene: None,
        error: None,
    }
}

/// `row` with the colour errors against the scene truth too, when there is one.
fn box_row(
    input: &Input,
    method: String,
    image: &Image,
    truths: (&Image, Option<&Image>),
    ms: f64,
) -> Row {
    let (exact, scene) = truths;
    Row {
        scene: scene.map(|s| compare_linear(image, s)),
        ..row(input, method, "exact", image, exact, ms)
    }
}

/// Run the whole report and write its three files into `config.out_dir`. Inputs or methods
/// that fail become rows with an [`error`](Row::error) (see [`failures`]); the error
/// returned is for what stops the whole report: a bad method list, an unwritable folder, an
/// input that is one of the report's own files.
pub fn run(config: &Config) -> Result<Vec<Row>> {
    let methods = parse_methods(&config.methods)?;
    let runs = config.runs.clamp(1, MAX_RUNS);
    let options = RenderOptions {
        width: config.width,
        zoom: None,
        tolerance: DEFAULT_TOLERANCE,
        color_space: ColorSpace::Srgb,
        max_memory: config.max_memory,
    };
    let paths = input_paths(&config.inputs)?;
    let dir = &config.out_dir;
    for path in &paths {
        for file in FILES {
            if crate::input::same_file(path, &dir.join(file)) {
                return Err(Error::Io(format!(
                    "{}: the input is the report's own {file}; refusing to overwrite it",
                    path.display()
                )));
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;

    let mut filters: Vec<Filter> = Vec::new();
    for (_, m) in &methods {
        if let Some(f) = non_box_filter(m) {
            if !filters.contains(&f) {
                filters.push(f);
            }
        }
    }
    let exact_listed = methods.iter().any(|(_, m)| *m == Method::exact());
    // Timed renders (the methods, the sweep, the two truths), then the two checks and the
    // other filters' truths.
    let timed = methods.len() + SWEEP.len() + usize::from(!exact_listed) + 1;
    let per_input = timed as u64 * (runs as u64 + 1) + 2 + filters.len() as u64;
    let bar = ProgressBar::new(per_input * paths.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} renders, {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );

    let plan = Plan {
        methods: &methods,
        filters: &filters,
        options: &options,
        runs,
        max_input: config.max_input,
        bar: &bar,
    };
    let mut rows = Vec::new();
    for (i, path) in paths.iter().enumerate() {
        let stem = path.file_stem().map_or_else(
            || path.display().to_string(),
            |s| s.to_string_lossy().into(),
        );
        bar.set_message(stem.clone());
        // A bug met on one input is that input's error row, not the end of the report.
        match std::panic::catch_unwind(AssertUnwindSafe(|| plan.measure(path, &stem))) {
            Ok(input_rows) => rows.extend(input_rows),
            Err(payload) => {
                let message = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                rows.push(Row::failed(
                    stem,
                    "",
                    format!("internal error (please report): {message}"),
                ));
            }
        }
        bar.set_position((i as u64 + 1) * per_input);
    }
    bar.finish_and_clear();

    let machine = Machine::detect();
    let names: Vec<&str> = methods.iter().map(|(n, _)| n.as_str()).collect();
    let write = |file: &str, bytes: &[u8]| crate::output::write_atomically(&dir.join(file), bytes);
    write("report.csv", table::csv(&rows).as_bytes())?;
    let svg = plot::svg(&rows)?;
    write("report.svg", svg.as_bytes())?;
    let md = table::markdown(&rows, &names, &machine, runs, &command_line(config));
    write("report.md", md.as_bytes())?;
    Ok(rows)
}

/// One line on the rows that failed, for the command line's exit status 1 (`None`: all
/// were measured).
pub fn failures(rows: &[Row], out_dir: &Path) -> Option<String> {
    let failed: Vec<&Row> = rows.iter().filter(|r| r.error.is_some()).collect();
    let first = failed.first()?;
    let what = if first.method.is_empty() {
        first.fixture.clone()
    } else {
        format!("{} / {}", first.fixture, first.method)
    };
    let others = match failed.len() {
        1 => String::new(),
        n => format!(" (and {} more)", n - 1),
    };
    Some(format!(
        "{what}: {}{others}; the rest of the report is in {} (column `error`)",
        first.error.as_deref().unwrap_or_default(),
        out_dir.display()
    ))
}

/// What every input is measured with.
struct Plan<'a> {
    methods: &'a [(String, Method)],
    filters: &'a [Filter],
    options: &'a RenderOptions,
    runs: u32,
    max_input: u64,
    bar: &'a ProgressBar,
}

impl Plan<'_> {
    /// The rows of one input: one per method, then the exact check and the sweep; or one
    /// error row (method empty) when the input cannot be read or its ground truth rendered.
    fn measure(&self, path: &Path, stem: &str) -> Vec<Row> {
        let input = match read_input(path, stem, self.max_input, self.options) {
            Ok(input) => input,
            Err(e) => return vec![Row::failed(stem.into(), "", e.to_string())],
        };
        let options = self.options;
        let timed = |method: &Method, options: &RenderOptions| {
            render_timed(&input, method, options, self.runs, self.bar)
        };
        // The box ground truth: exact at the default tolerance, timed as a method.
        let (exact, exact_ms) = match timed(&Method::exact(), options) {
            Ok(v) => v,
            Err(e) => {
                let message = format!("the ground truth `exact` failed: {e}");
                return vec![Row::failed(stem.into(), "", message)];
            }
        };
        let failed = |method: &str, e: Error| Row::failed(stem.into(), method, e.to_string());
        let mut method_rows: Vec<Option<Row>> = vec![None; self.methods.len()];

        // The scene truth, timed (its check row carries the time, as the exact check's
        // does); without it the box methods have coverage errors only, and its failure is
        // its check row.
        let scene = SCENE_TRUTH
            .parse::<Method>()
            .and_then(|m| timed(&m, options));
        let scene_image = scene.as_ref().ok().map(|(image, _)| image);
        let truths = (&exact, scene_image);

        // Box methods against both truths, each render dropped once measured.
        for (slot, (name, method)) in method_rows.iter_mut().zip(self.methods) {
            if non_box_filter(method).is_some() {
                continue;
            }
            *slot = Some(if *method == Method::exact() {
                box_row(&input, name.clone(), &exact, truths, exact_ms)
            } else {
                match timed(method, options) {
                    Ok((image, ms)) => box_row(&input, name.clone(), &image, truths, ms),
                    Err(e) => failed(name, e),
                }
            });
        }
        let scene_check_name = format!("{SCENE_TRUTH} vs {SCENE_CHECK}");
        let scene_check_row = match &scene {
            Ok((truth, scene_ms)) => {
                let check = SCENE_CHECK
                    .parse::<Method>()
                    .and_then(|m| crate::render(&input.scene, &m, options));
                match check {
                    Ok(image) => row(
                        &input,
                        scene_check_name,
                        SCENE_CHECK,
                        truth,
                        &image,
                        *scene_ms,
                    ),
                    Err(e) => failed(&scene_check_name, e),
                }
            }
            Err(e) => failed(
                &scene_check_name,
                Error::Method(format!("the scene truth failed: {e}")),
            ),
        };
        self.bar.inc(1);
        drop(scene);
        let check_name = format!("exact vs {EXACT_CHECK}");
        let check = EXACT_CHECK
            .parse::<Method>()
            .and_then(|m| crate::render(&input.scene, &m, options));
        self.bar.inc(1);
        let check_row = match check {
            Ok(image) => row(&input, check_name, EXACT_CHECK, &exact, &image, exact_ms),
            Err(e) => failed(&check_name, e),
        };
        let mut sweep_rows = Vec::new();
        for (tol, label) in SWEEP {
            let opts = RenderOptions {
                tolerance: tol,
                ..options.clone()
            };
            let name = format!("exact@{label}");
            sweep_rows.push(match timed(&Method::exact(), &opts) {
                Ok((image, ms)) => row(&input, name, "exact@1/1024", &image, &exact, ms),
                Err(e) => failed(&name, e),
            });
        }
        drop(exact);

        // Other filters: one ground truth at a time, and its methods against it.
        for &filter in self.filters {
            let truth = filter_truth(filter).and_then(|(truth_name, m)| {
                let image = crate::render(&input.scene, &m, options)?;
                Ok((truth_name, image))
            });
            self.bar.inc(1);
            for (slot, (name, method)) in method_rows.iter_mut().zip(self.methods) {
                if non_box_filter(method) != Some(filter) {
                    continue;
                }
                *slot = Some(match &truth {
                    Ok((truth_name, truth)) => match timed(method, options) {
                        Ok((image, ms)) => row(&input, name.clone(), truth_name, &image, truth, ms),
                        Err(e) => failed(name, e),
                    },
                    Err(e) => failed(name, Error::Method(format!("its ground truth failed: {e}"))),
                });
            }
        }
        let mut rows: Vec<Row> = method_rows.into_iter().flatten().collect();
        rows.push(check_row);
        rows.push(scene_check_row);
        rows.extend(sweep_rows);
        rows
    }
}

/// The command that regenerates this report.
fn command_line(config: &Config) -> String {
    let mut s = String::from("prefilter report");
    for i in &config.inputs {
        s.push(' ');
        s.push_str(&i.display().to_string());
    }
    s.push_str(&format!(
        " --methods {} --runs {}",
        config.methods, config.runs
    ));
    if let Some(w) = config.width {
        s.push_str(&format!(" --width {w}"));
    }
    s.push_str(&format!(" -o {}", config.out_dir.display()));
    s
}

/// The inputs: as given, or the project's `svg-fixtures/*.svg` when none is given.
fn input_paths(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    if !paths.is_empty() {
        return Ok(paths.to_vec());
    }
    let dir = Path::new("svg-fixtures");
    let entries = std::fs::read_dir(dir).map_err(|e| {
        Error::Io(format!(
            "no inputs given and {} is unreadable: {e}",
            dir.display()
        ))
    })?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    paths.sort();
    Ok(paths)
}

/// Read and parse one input (at most `max_input` bytes) and check its canvas.
fn read_input(path: &Path, stem: &str, max_input: u64, options: &RenderOptions) -> Result<Input> {
    let text = crate::input::read_svg_text(path, max_input)?;
    let budget = crate::Budget::new(options.max_memory);
    let doc = crate::svg::parse_with(&text, &budget)
        .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
    if !doc.unsupported.is_empty() {
        eprintln!(
            "warning: {}: not supported yet (skipped unless noted): {}",
            path.display(),
            doc.unsupported.join(", ")
        );
    }
    crate::pipeline::canvas_size(&doc.scene, options)
        .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
    Ok(Input {
        stem: stem.to_string(),
        text,
        scene: doc.scene,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn methods_parse_and_dedupe() {
        let m = parse_methods("exact, point,exact").unwrap();
        assert_eq!(m.len(), 2);
        assert!(parse_methods("exact,nope").is_err());
    }

    #[test]
    fn date_looks_like_a_date() {
        let d = today_utc();
        assert_eq!(d.len(), 10);
        assert!(d.starts_with("20"));
    }

    #[test]
    fn pattern_default_is_used_for_truth() {
        let (name, m) = filter_truth(Filter::Cone).unwrap();
        assert!(name.starts_with("supersample:"));
        assert_eq!(m.spec(), name);
        assert_eq!(name.split(':').count(), 3, "the default pattern: {name}");
    }
}
