//! `prefilter report` (DESIGN.md 5): the three files, the CSV columns, one row per
//! (fixture, method) plus the exact check and the tolerance sweep, and plausible errors.

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::{Command, Output};

fn prefilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prefilter"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run prefilter")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("prefilter-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const REQUIRED: [&str; 7] = [
    "fixture",
    "method",
    "median_ms",
    "max_abs",
    "mean_abs_edge",
    "rms",
    "rel_area_err",
];

#[test]
fn report_writes_csv_markdown_and_plot() {
    let dir = scratch("ok");
    let out = dir.join("nested"); // created when missing
    let out_s = out.display().to_string();
    let o = prefilter(&[
        "report",
        "svg-fixtures/shapes.svg",
        "svg-fixtures/fill-rules.svg",
        "--methods",
        "exact,point,tiny-skia",
        "--runs",
        "2",
        "--width",
        "64",
        "-o",
        &out_s,
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "report failed: {stderr}");
    for f in ["report.csv", "report.md", "report.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }

    let csv = std::fs::read_to_string(out.join("report.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for c in REQUIRED {
        assert!(header.contains(&c), "column {c} missing from {header:?}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let mut by_key: HashMap<(String, String), &Vec<&str>> = HashMap::new();
    for r in &rows {
        assert_eq!(r.len(), header.len(), "ragged row {r:?}");
        let key = (r[col("fixture")].to_string(), r[col("method")].to_string());
        assert!(by_key.insert(key, r).is_none(), "duplicate row {r:?}");
    }
    let methods = [
        "exact",
        "point",
        "tiny-skia",
        "exact vs supersample:64:box",
        "exact-scene vs ssaa:64:box",
        "exact@1",
        "exact@1/4",
        "exact@1/16",
        "exact@1/256",
    ];
    assert_eq!(rows.len(), 2 * methods.len(), "rows: {csv}");
    let num = |r: &Vec<&str>, c: &str| -> f64 { r[col(c)].parse().unwrap() };
    for fixture in ["shapes", "fill-rules"] {
        for m in methods {
            assert!(
                by_key.contains_key(&(fixture.to_string(), m.to_string())),
                "no row for {fixture} / {m}"
            );
        }
        let get = |m: &str| by_key[&(fixture.to_string(), m.to_string())];
        let exact = get("exact");
        for c in ["max_abs", "mean_abs_edge", "rms", "rel_area_err"] {
            assert_eq!(num(exact, c), 0.0, "{fixture}: exact against itself, {c}");
        }
        let point = num(get("point"), "max_abs");
        assert!(point > 0.1, "{fixture}: point max_abs {point}");
        let ts = num(get("tiny-skia"), "max_abs");
        assert!(
            (0.001..0.5).contains(&ts),
            "{fixture}: tiny-skia max_abs {ts}"
        );
        let check = num(get("exact vs supersample:64:box"), "max_abs");
        assert!(check < 0.05, "{fixture}: exact vs supersampling {check}");
        // The scene truth against supersampling of the scene: within exact-scene's tested
        // bound of 1.25/N per channel.
        let scene_check = num(get("exact-scene vs ssaa:64:box"), "color_max_abs");
        assert!(
            scene_check <= 1.25 / 64.0,
            "{fixture}: scene check {scene_check}"
        );
        // Box methods carry their error against the scene truth too: point's is large,
        // exact's (its conflation only) smaller.
        let scene = |m: &str| num(get(m), "scene_color_rms");
        assert!(
            scene("point") > 4.0 * scene("exact"),
            "{fixture}: point vs exact, scene RMS"
        );
        assert_eq!(get("exact-scene vs ssaa:64:box")[col("scene_truth")], "");
    }
    for r in &rows {
        let v = num(r, "rel_area_err");
        assert!(v.is_finite(), "rel_area_err {v} in {r:?}");
        let ms = num(r, "median_ms");
        assert!(ms.is_finite() && ms >= 0.0, "median_ms {ms} in {r:?}");
    }

    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## shapes") && md.contains("## fill-rules"),
        "{md}"
    );
    assert!(md.contains("tiny-skia") && md.contains("nproc"), "{md}");
    let svg = std::fs::read_to_string(out.join("report.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("shapes") && svg.contains("fill-rules"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_method_is_one_error_line() {
    let dir = scratch("bad-method");
    let out_s = dir.display().to_string();
    let o = prefilter(&[
        "report",
        "svg-fixtures/shapes.svg",
        "--methods",
        "exact,nonsense",
        "-o",
        &out_s,
    ]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "stderr: {stderr}");
    assert!(lines[0].starts_with("error: "), "stderr: {stderr}");
    assert!(!dir.join("report.csv").exists());
}

#[test]
fn unreadable_input_is_one_error_line() {
    let dir = scratch("missing");
    let out_s = dir.display().to_string();
    let o = prefilter(&["report", "no/such/file.svg", "-o", &out_s]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(stderr.lines().count(), 1, "stderr: {stderr}");
    assert!(stderr.starts_with("error: "), "stderr: {stderr}");
}
