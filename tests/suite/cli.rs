//! The command-line contract (DESIGN.md 5): outputs, exit statuses, one `error:` line, and no
//! output file left behind on error.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn prefilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_prefilter"))
        .args(args)
        .output()
        .expect("run prefilter")
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("prefilter-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.display().to_string()
}

/// Read a float32 `.npy` written by prefilter: (shape, values).
fn read_npy(path: &Path) -> (Vec<usize>, Vec<f32>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + header_len) % 64, 0, "header padded to 64 bytes");
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    assert!(header.contains("'descr': '<f4'") && header.contains("'fortran_order': False"));
    let shape_text = header
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let shape: Vec<usize> = shape_text
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let values = bytes[10 + header_len..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (shape, values)
}

/// The run failed as bad input: status 1, exactly one line on stderr, starting `error:`,
/// and no output file.
fn assert_bad_input(out: &Output, output_file: &Path, what: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{what}: status; stderr: {stderr}"
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{what}: one line on stderr, got {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{what}: {stderr:?}");
    assert!(!output_file.exists(), "{what}: output file left behind");
    let dir = output_file.parent().unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(
        leftovers.is_empty(),
        "{what}: temporary files left: {leftovers:?}"
    );
}

#[test]
fn renders_a_black_square_with_its_coverage_in_alpha() {
    let dir = scratch("square");
    let svg = write(
        &dir,
        "square.svg",
        br#"<svg xmlns="http://www.w3.org/2000/svg" width="8" height="4">
            <rect x="1.25" y="0.5" width="2.5" height="3"/></svg>"#,
    );
    let npy = dir.join("out.npy");
    let out = prefilter(&["render", &svg, "-o", npy.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (shape, v) = read_npy(&npy);
    assert_eq!(shape, vec![4, 8, 4]);
    // Closed form: the overlap of [1.25, 3.75] × [0.5, 3.5] with each pixel square.
    let overlap = |a0: f64, a1: f64, p: f64| (a1.min(p + 1.0) - a0.max(p)).max(0.0);
    for y in 0..4 {
        for x in 0..8 {
            let want = overlap(1.25, 3.75, x as f64) * overlap(0.5, 3.5, y as f64);
            let px = &v[(y * 8 + x) * 4..(y * 8 + x) * 4 + 4];
            assert!(
                (px[3] as f64 - want).abs() < 1e-6,
                "({x},{y}): {} vs {want}",
                px[3]
            );
            assert_eq!(&px[..3], &[0.0, 0.0, 0.0], "black stays black");
        }
    }
}

#[test]
fn width_and_zoom_set_the_canvas() {
    let dir = scratch("size");
    let svg = write(
        &dir,
        "s.svg",
        br#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="30"><circle cx="20" cy="15" r="9"/></svg>"#,
    );
    let png = dir.join("w.png");
    let out = prefilter(&[
        "render",
        &svg,
        "-o",
        png.to_str().unwrap(),
        "--width",
        "100",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(image::image_dimensions(&png).unwrap(), (100, 75));
    let png = dir.join("z.png");
    let out = prefilter(&["render", &svg, "-o", png.to_str().unwrap(), "--zoom", "0.5"]);
    assert!(out.status.success());
    assert_eq!(image::image_dimensions(&png).unwrap(), (20, 15));
}

#[test]
fn every_method_renders_the_showcase() {
    let dir = scratch("methods");
    let svg = common::project_fixture("showcase.svg");
    for method in ["exact", "point", "tiny-skia", "resvg"] {
        let png = dir.join(format!("{method}.png"));
        let out = prefilter(&[
            "render",
            svg.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--method",
            method,
            "--width",
            "128",
        ]);
        assert!(
            out.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            image::image_dimensions(&png).unwrap(),
            (128, 128),
            "{method}"
        );
    }
}

#[test]
fn png16_and_linear_are_accepted() {
    let dir = scratch("png16");
    let svg = common::project_fixture("opacity.svg");
    let png = dir.join("o.png");
    let out = prefilter(&[
        "render",
        svg.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--png16",
        "--linear",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&png).unwrap();
    assert_eq!(img.color(), image::ColorType::Rgba16);
}

#[test]
fn bad_input_is_one_error_line_and_status_1() {
    let dir = scratch("bad");
    let out_png = dir.join("out.png");
    let o = out_png.to_str().unwrap();
    let good = write(
        &dir,
        "good.svg",
        br#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><rect width="5" height="5"/></svg>"#,
    );
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("missing file", dir.join("nope.svg").display().to_string(), vec![]),
        ("empty file", write(&dir, "empty.svg", b""), vec![]),
        ("binary file", write(&dir, "bin.svg", &[0u8, 159, 146, 150, 255, 0, 1]), vec![]),
        ("malformed XML", write(&dir, "bad.svg", b"<svg xmlns='http://www.w3.org/2000/svg'><rect"), vec![]),
        ("not SVG", write(&dir, "html.svg", b"<html><body/></html>"), vec![]),
        (
            "zero canvas",
            write(&dir, "zero.svg", br#"<svg xmlns="http://www.w3.org/2000/svg" width="0" height="10"/>"#),
            vec![],
        ),
        (
            "enormous canvas",
            write(
                &dir,
                "huge.svg",
                br#"<svg xmlns="http://www.w3.org/2000/svg" width="100000" height="100000"/>"#,
            ),
            vec![],
        ),
        (
            "infinite coordinate",
            write(
                &dir,
                "inf.svg",
                br#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><rect width="1e999" height="5"/></svg>"#,
            ),
            vec![],
        ),
        ("unknown method", good.clone(), vec!["--method", "magic"]),
        ("width over the limit", good.clone(), vec!["--width", "4000000"]),
        ("NaN tolerance", good.clone(), vec!["--tolerance", "NaN"]),
        ("zero tolerance", good.clone(), vec!["--tolerance", "0"]),
    ];
    for (what, input, extra) in cases {
        let mut args = vec!["render", input.as_str(), "-o", o];
        args.extend(extra);
        assert_bad_input(&prefilter(&args), &out_png, what);
    }
    // A wrong output extension is bad input too, and writes nothing.
    let txt = dir.join("out.txt");
    assert_bad_input(
        &prefilter(&["render", &good, "-o", txt.to_str().unwrap()]),
        &txt,
        "output extension",
    );
}

#[test]
fn usage_errors_exit_with_2() {
    assert_eq!(prefilter(&[]).status.code(), Some(2));
    assert_eq!(prefilter(&["render"]).status.code(), Some(2));
    assert_eq!(
        prefilter(&["render", "x.svg", "-o", "y.png", "--bogus"])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn unsupported_features_are_named_once() {
    let dir = scratch("unsupported");
    let svg = write(
        &dir,
        "t.svg",
        br#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10">
            <text>a</text><text>b</text><rect width="4" height="4"/></svg>"#,
    );
    let png = dir.join("t.png");
    let out = prefilter(&["render", &svg, "-o", png.to_str().unwrap()]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.matches("text").count(), 1, "{stderr}");
    assert!(png.exists());
}
