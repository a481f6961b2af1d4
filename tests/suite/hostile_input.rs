//! Hostile input through the command line (issue 4, item 4). Every run must end in one of
//! two ways:
//!
//! - exit status 1 with exactly one line on stderr, `error: …` (not the "internal error" line
//!   the binary prints for a caught panic), and no output file (nor a temporary) left behind;
//! - exit status 0 with a complete, valid `.npy` of the right shape whose values are finite
//!   and in [0, 1] (warnings allowed on stderr) — and, where the input has a well-defined
//!   picture, the right one.
//!
//! Never a panic, a crash, a hang (each run is killed after 60 s), or an unbounded allocation
//! (on Unix each run has a 4 GiB address-space limit, so a runaway allocation aborts the
//! process instead of the machine).
//!
//! tests/cli.rs covers the basic bad-input cases; these go further, and run the risky ones
//! through every method (`exact`, `point`, `tiny-skia`, `resvg`), since the contract holds
//! for each.

use crate::support;

use std::path::Path;
use support::run::{self, Run};

const METHODS: [&str; 4] = ["exact", "point", "tiny-skia", "resvg"];

/// How a run ended, once it has been checked to have ended cleanly.
#[derive(Debug)]
enum Outcome {
    /// Exit 1, with its one error line.
    Refused(String),
    /// Exit 0: `(height, width)` and the alpha channel.
    Rendered { h: usize, w: usize, alpha: Vec<f32> },
}

impl Outcome {
    fn alpha(&self, what: &str) -> (usize, usize, &[f32]) {
        match self {
            Outcome::Rendered { h, w, alpha } => (*h, *w, alpha),
            Outcome::Refused(e) => panic!("{what}: expected a render, got {e}"),
        }
    }

    fn refused(&self, what: &str) -> &str {
        match self {
            Outcome::Refused(e) => e,
            Outcome::Rendered { h, w, .. } => {
                panic!("{what}: expected an error, got a {w} × {h} render")
            }
        }
    }
}

/// Check that `r` ended cleanly (see the module docs) and say how.
fn judge(r: &Run, output: &Path, what: &str) -> Outcome {
    let stderr = r.stderr.trim_end();
    assert!(
        !r.timed_out,
        "{what}: hang, killed after {:?}; stderr: {stderr}",
        r.elapsed
    );
    let dir = output.parent().unwrap();
    let tmp = run::temporaries(dir);
    assert!(tmp.is_empty(), "{what}: temporary files left: {tmp:?}");
    let lines = r.stderr_lines();
    match r.status {
        Some(1) => {
            assert_eq!(
                lines.len(),
                1,
                "{what}: exit 1 needs exactly one stderr line, got {stderr:?}"
            );
            assert!(lines[0].starts_with("error: "), "{what}: stderr {stderr:?}");
            assert!(
                !lines[0].contains("internal error"),
                "{what}: a panic was caught: {stderr}"
            );
            assert!(!output.exists(), "{what}: output file left behind");
            Outcome::Refused(lines[0].to_string())
        }
        Some(0) => {
            assert!(
                lines.iter().all(|l| l.starts_with("warning: ")),
                "{what}: exit 0 but stderr {stderr:?}"
            );
            let (shape, values) = run::read_npy(output)
                .unwrap_or_else(|e| panic!("{what}: exit 0 but the output is broken: {e}"));
            assert!(shape.len() == 3 && shape[2] == 4, "{what}: shape {shape:?}");
            if let Some((i, v)) = values
                .iter()
                .enumerate()
                .find(|(_, v)| !(0.0..=1.0).contains(*v))
            {
                panic!("{what}: value {v} at index {i} (of shape {shape:?})");
            }
            let alpha = run::alpha(&values);
            Outcome::Rendered {
                h: shape[0],
                w: shape[1],
                alpha,
            }
        }
        other => panic!(
            "{what}: exit status {other:?} (killed by a signal if None: crash, abort or \
             allocation failure); stderr: {stderr}"
        ),
    }
}

/// A scratch directory for one test (removed at its end).
fn dir(test: &str) -> run::Scratch {
    run::scratch("hostile", test)
}

/// Write `bytes` to `dir/name` and render it to `dir/out-METHOD.npy` with `args`; check it.
fn render_bytes(dir: &Path, name: &str, bytes: &[u8], args: &[&str], what: &str) -> Outcome {
    let input = dir.join(name);
    std::fs::write(&input, bytes).unwrap();
    render_file(dir, &input, args, what)
}

fn render_file(dir: &Path, input: &Path, args: &[&str], what: &str) -> Outcome {
    let out = dir.join("out.npy");
    let _ = std::fs::remove_file(&out);
    let r = run::render(input, &out, args);
    judge(&r, &out, what)
}

/// [`render_bytes`] with each method in turn; the outcomes in METHODS order. Every method
/// is run before a failure is reported, and the report names each one that failed.
fn every_method(test: &str, svg: &str) -> Vec<Outcome> {
    let d = dir(test);
    let results: Vec<Result<Outcome, String>> = METHODS
        .iter()
        .map(|m| {
            std::panic::catch_unwind(|| {
                render_bytes(
                    &d,
                    "in.svg",
                    svg.as_bytes(),
                    &["--method", m],
                    &format!("{test} --method {m}"),
                )
            })
            .map_err(|e| {
                e.downcast_ref::<String>()
                    .cloned()
                    .unwrap_or_else(|| format!("{test} --method {m}: failed"))
            })
        })
        .collect();
    let failures: Vec<&String> = results.iter().filter_map(|r| r.as_ref().err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} methods failed:\n{}",
        failures.len(),
        METHODS.len(),
        failures
            .iter()
            .map(|f| f.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    results.into_iter().map(|r| r.unwrap()).collect()
}

fn svg(w: &str, h: &str, body: &str) -> String {
    format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">{body}</svg>"#)
}

/// All pixels within `tol` of `want(x, y)`.
fn assert_pixels(o: &Outcome, want: impl Fn(usize, usize) -> f64, tol: f64, what: &str) {
    let (h, w, a) = o.alpha(what);
    for y in 0..h {
        for x in 0..w {
            let (got, exp) = (a[y * w + x] as f64, want(x, y));
            assert!(
                (got - exp).abs() <= tol,
                "{what}: pixel ({x}, {y}) is {got}, expected {exp}"
            );
        }
    }
}

fn overlap(a0: f64, a1: f64, p: f64) -> f64 {
    (a1.min(p + 1.0) - a0.max(p)).max(0.0)
}

// ---------------------------------------------------------------------------------------
// Files that are not SVG.

#[test]
fn missing_file() {
    let d = dir("missing");
    let o = render_file(&d, &d.join("nope.svg"), &[], "missing file");
    assert!(o.refused("missing file").contains("nope.svg"));
}

#[test]
fn directory_as_input() {
    let d = dir("directory");
    let sub = d.join("sub.svg");
    std::fs::create_dir_all(&sub).unwrap();
    render_file(&d, &sub, &[], "directory").refused("directory");
}

#[test]
fn empty_and_blank_files() {
    let d = dir("empty");
    for (name, bytes) in [
        ("empty", &b""[..]),
        ("blank", b"  \n\t \n"),
        ("bom only", b"\xef\xbb\xbf"),
    ] {
        render_bytes(&d, "e.svg", bytes, &[], name).refused(name);
    }
}

#[test]
fn binary_files() {
    let d = dir("binary");
    let mut noise = Vec::new();
    let mut s = 0x1234_5678u32;
    for _ in 0..65536 {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        noise.push((s >> 24) as u8);
    }
    let png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x01\0\0\0\x01\x08\x06\0\0\0";
    let utf16: Vec<u8> =
        "\u{feff}<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"4\" height=\"4\"/>"
            .encode_utf16()
            .flat_map(|u| u.to_le_bytes())
            .collect();
    for (name, bytes) in [
        ("random bytes", noise.as_slice()),
        ("PNG header", &png[..]),
        ("NULs", &[0u8; 100][..]),
        ("UTF-16", utf16.as_slice()),
        (
            "SVG with a NUL inside",
            b"<svg xmlns='http://www.w3.org/2000/svg' width='4' height='4'>\0</svg>",
        ),
        (
            "invalid UTF-8 in an attribute",
            b"<svg xmlns='http://www.w3.org/2000/svg' width='4\xff' height='4'/>",
        ),
    ] {
        // A UTF-16 file could in principle be read; everything else must be refused.
        let o = render_bytes(&d, "b.svg", bytes, &[], name);
        if name != "UTF-16" {
            o.refused(name);
        }
    }
}

#[test]
fn malformed_xml() {
    let d = dir("malformed");
    let ns = "xmlns='http://www.w3.org/2000/svg'";
    let cases = [
        format!("<svg {ns} width='4' height='4'><rect"),
        format!("<svg {ns} width='4' height='4'><g></svg>"),
        format!("<svg {ns} width='4' height='4'></svg><svg {ns}/>"),
        format!("<svg {ns} width='4' height='4'></svg>trailing"),
        format!("<svg {ns} width='4' width='5' height='4'/>"),
        format!("<svg {ns} width='4' height='4'><rect width=5/></svg>"),
        format!("<svg {ns} width='4' height='4'>&undefined;</svg>"),
        format!("<svg {ns} width='4' height='4'><!-- unterminated"),
        "<?xml version='1.0'?>".to_string(),
        "<".to_string(),
        "<svg".to_string(),
    ];
    for (i, text) in cases.iter().enumerate() {
        render_bytes(
            &d,
            "m.svg",
            text.as_bytes(),
            &[],
            &format!("malformed #{i}: {text}"),
        )
        .refused(text);
    }
}

#[test]
fn xml_that_is_not_svg() {
    let d = dir("not-svg");
    for text in [
        "<html><body><p>hi</p></body></html>",
        "<svg/>".replace("<svg", "<svg xmlns='http://example.com/not-svg'").as_str(),
        "<?xml version='1.0'?><root><svg xmlns='http://www.w3.org/2000/svg' width='4' height='4'/></root>",
        "<rect xmlns='http://www.w3.org/2000/svg' width='4' height='4'/>",
        "just some text",
        "{\"json\": true}",
    ] {
        render_bytes(&d, "n.svg", text.as_bytes(), &[], text).refused(text);
    }
}

#[test]
fn entity_expansion_bomb_is_bounded() {
    // "Billion laughs": ten levels of ten references each. Either refused, or rendered
    // within the time and memory limits.
    let mut dtd = String::from("<!ENTITY a0 \"lol\">");
    for i in 1..10 {
        let refs: String = (0..10).map(|_| format!("&a{};", i - 1)).collect();
        dtd.push_str(&format!("<!ENTITY a{i} \"{refs}\">"));
    }
    let text = format!(
        "<?xml version='1.0'?><!DOCTYPE svg [{dtd}]><svg xmlns='http://www.w3.org/2000/svg' \
         width='4' height='4'><title>&a9;</title><rect width='2' height='4'/></svg>"
    );
    let d = dir("entities");
    render_bytes(&d, "e.svg", text.as_bytes(), &[], "entity bomb");
}

#[test]
fn use_reference_bomb_is_bounded() {
    // Nine levels of ten `use` each: 10⁹ rectangles if expanded.
    let mut defs = String::from("<rect id='u0' width='1' height='1'/>");
    for i in 1..10 {
        let uses: String = (0..10)
            .map(|_| format!("<use href='#u{}'/>", i - 1))
            .collect();
        defs.push_str(&format!("<g id='u{i}'>{uses}</g>"));
    }
    let text = svg("8", "8", &format!("<defs>{defs}</defs><use href='#u9'/>"));
    for o in every_method("use-bomb", &text) {
        if let Outcome::Rendered { .. } = o {
            // Whatever was drawn, it is a valid picture: checked by `judge`.
        }
    }
}

// ---------------------------------------------------------------------------------------
// Canvas sizes.

#[test]
fn zero_and_negative_canvases_are_refused() {
    let d = dir("zero-canvas");
    for (w, h) in [
        ("0", "10"),
        ("10", "0"),
        ("-5", "10"),
        ("0", "0"),
        ("-0", "-0"),
    ] {
        let text = svg(w, h, "<rect width='4' height='4'/>");
        let what = format!("{w} × {h}");
        render_bytes(&d, "z.svg", text.as_bytes(), &[], &what).refused(&what);
    }
    // A canvas smaller than a pixel may round up to one pixel, or be refused.
    let text = svg("1e-300", "1e-300", "<rect width='4' height='4'/>");
    let o = render_bytes(&d, "t.svg", text.as_bytes(), &[], "1e-300");
    if let Outcome::Rendered { h, w, .. } = o {
        assert!(h >= 1 && w >= 1, "1e-300: {w} × {h}");
    }
    // A view box of zero size disables rendering (SVG): nothing, or nothing drawn.
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 0 0"><rect width="4" height="4"/></svg>"#;
    render_bytes(&d, "vb.svg", text.as_bytes(), &[], "viewBox 0 0 0 0");
}

#[test]
fn enormous_canvases_are_refused_before_allocating() {
    let d = dir("huge-canvas");
    for (w, h) in [
        ("100000", "100000"),
        ("1e9", "1e9"),
        ("65536", "1025"),
        ("65537", "1"),
        ("1e300", "1"),
        ("1e308", "1e308"),
    ] {
        let text = svg(w, h, "<rect width='4' height='4'/>");
        let what = format!("canvas {w} × {h}");
        let o = render_bytes(&d, "h.svg", text.as_bytes(), &[], &what);
        assert!(o.refused(&what).contains("canvas"), "{what}: {o:?}");
    }
    let good = svg("10", "10", "<rect width='4' height='4'/>");
    for args in [
        &["--width", "4000000"][..],
        &["--width", "65537"],
        &["--zoom", "1e300"],
        &["--zoom", "9000"],
    ] {
        let what = format!("{args:?}");
        render_bytes(&d, "g.svg", good.as_bytes(), args, &what).refused(&what);
    }
}

#[test]
fn largest_allowed_side_renders() {
    // 65536 × 1: at the side limit, 1 MiB of pixels. The rectangle covers x ∈ [1.5, 65534.25].
    let d = dir("wide-canvas");
    let text = svg("65536", "1", "<rect x='1.5' width='65532.75' height='1'/>");
    let o = render_bytes(&d, "w.svg", text.as_bytes(), &[], "65536 × 1");
    assert_pixels(
        &o,
        |x, _| overlap(1.5, 65534.25, x as f64),
        1e-6,
        "65536 × 1",
    );
}

#[test]
fn bad_zoom_width_and_tolerance_arguments() {
    let d = dir("arguments");
    let good = svg("10", "10", "<rect width='4' height='4'/>");
    for args in [
        &["--width", "0"][..],
        &["--zoom", "0"],
        &["--zoom=-1"],
        &["--zoom", "NaN"],
        &["--zoom", "inf"],
        &["--tolerance=-1"],
        &["--tolerance", "inf"],
        &["--tolerance", "NaN"],
        &["--tolerance", "0"],
    ] {
        let what = format!("{args:?}");
        render_bytes(&d, "a.svg", good.as_bytes(), args, &what).refused(&what);
    }
}

#[test]
fn extreme_but_valid_tolerances() {
    let d = dir("tolerances");
    let text = svg("24", "24", "<circle cx='12.3' cy='11.7' r='9.1'/>");
    for t in ["1e-300", "1e-12", "1e300"] {
        let what = format!("--tolerance {t}");
        let o = render_bytes(&d, "t.svg", text.as_bytes(), &["--tolerance", t], &what);
        let (_, _, a) = o.alpha(&what);
        let total: f64 = a.iter().map(|&v| v as f64).sum();
        let disc = std::f64::consts::PI * 9.1 * 9.1;
        if t != "1e300" {
            // As fine as the pipeline goes: the disc's area to 1e-6.
            assert!(
                ((total - disc) / disc).abs() < 1e-6,
                "{what}: Σ = {total}, disc {disc}"
            );
        } else {
            // Chords only: the polygon of the path's 16 arcs, inside the disc.
            assert!(total < disc && total > 0.9 * disc, "{what}: Σ = {total}");
        }
    }
}

#[test]
fn bad_output_paths() {
    let d = dir("outputs");
    let input = d.join("in.svg");
    std::fs::write(&input, svg("10", "10", "<rect width='4' height='4'/>")).unwrap();
    // A directory that does not exist.
    let out = d.join("missing-dir").join("out.npy");
    let r = run::render(&input, &out, &[]);
    assert_eq!(r.status, Some(1), "{}", r.stderr);
    assert_eq!(r.stderr_lines().len(), 1, "{}", r.stderr);
    assert!(!out.exists());
    // An existing directory in place of the file.
    let out = d.join("taken.npy");
    std::fs::create_dir_all(&out).unwrap();
    let r = run::render(&input, &out, &[]);
    assert_eq!(r.status, Some(1), "{}", r.stderr);
    assert_eq!(r.stderr_lines().len(), 1, "{}", r.stderr);
    assert!(run::temporaries(&d).is_empty());
}

// ---------------------------------------------------------------------------------------
// Numbers.

#[test]
fn numbers_that_overflow_to_infinity_are_refused() {
    let d = dir("overflow");
    for body in [
        "<path d='M 0 0 L 1e400 0 L 0 5 Z'/>",
        "<path d='M 0 0 L 5 0 L 0 -1e999 Z'/>",
        "<rect width='1e400' height='5'/>",
        "<rect x='-1e309' width='5' height='5'/>",
        "<circle cx='5' cy='5' r='1e400'/>",
        "<rect width='5' height='5' transform='translate(1e400)'/>",
        "<rect width='5' height='5' transform='scale(1e999)'/>",
        "<rect width='5' height='5' transform='matrix(1 0 0 1 1e310 0)'/>",
        "<path d='M 0 0 L 5 5' stroke='black' stroke-width='1e400'/>",
        "<path d='M 1 1 A 1e400 5 0 0 1 8 8'/>",
    ] {
        let text = svg("10", "10", body);
        render_bytes(&d, "o.svg", text.as_bytes(), &[], body).refused(body);
    }
}

#[test]
fn finite_numbers_whose_products_overflow() {
    // Each number is finite; their product is not. Refused, or drawn correctly (nothing).
    let d = dir("product-overflow");
    for body in [
        "<rect width='5' height='5' transform='scale(1e200) scale(1e200)'/>",
        "<g transform='scale(1e200)'><rect width='5' height='5' transform='scale(1e200)'/></g>",
        "<rect width='1e300' height='1e300' transform='scale(1e10)'/>",
    ] {
        let text = svg("10", "10", body);
        let o = render_bytes(&d, "p.svg", text.as_bytes(), &[], body);
        if let Outcome::Rendered { .. } = o {
            // Accepted as drawing something: then a finite picture (checked by `judge`).
        }
    }
    // A view box so small that the view-box transform is infinite.
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10" viewBox="0 0 1e-320 1e-320"><rect width="1" height="1"/></svg>"#;
    render_bytes(&d, "vb.svg", text.as_bytes(), &[], "viewBox 1e-320");
}

#[test]
fn nan_and_garbage_numbers() {
    let d = dir("nan");
    for body in [
        "<rect width='NaN' height='5'/>",
        "<rect width='5' height='inf'/>",
        "<path d='M NaN 0 L 1 1 L 0 1 Z'/>",
        "<rect width='5' height='5' transform='scale(NaN)'/>",
        "<rect width='5' height='5' opacity='NaN'/>",
        "<rect width='5' height='5' fill-opacity='1e400'/>",
        "<rect width='5e' height='5'/>",
        "<rect width='--5' height='5'/>",
    ] {
        let text = svg("10", "10", body);
        let o = render_bytes(&d, "n.svg", text.as_bytes(), &[], body);
        if let Outcome::Rendered { .. } = o {
            // An unparsable attribute may be ignored as SVG says; the picture is finite.
        }
    }
    // A number with 100,000 digits is an ordinary number.
    let long = format!("4.{}", "0".repeat(100_000));
    let text = svg("10", "10", &format!("<rect width='{long}' height='10'/>"));
    let o = render_bytes(&d, "long.svg", text.as_bytes(), &[], "100,000 digits");
    assert_pixels(
        &o,
        |x, _| overlap(0.0, 4.0, x as f64),
        1e-6,
        "100,000 digits",
    );
}

/// ±3e38 is finite in f64 (and just inside f32), but differences of such coordinates
/// overflow f32: every method must cope.
#[test]
fn coordinates_of_3e38_covering_the_canvas() {
    let body = "<path d='M -3e38 -3e38 H 3e38 V 3e38 H -3e38 Z'/>";
    let outcomes = every_method("3e38-cover", &svg("16", "16", body));
    // The exact engine draws the canvas fully covered.
    assert_pixels(&outcomes[0], |_, _| 1.0, 0.0, "±3e38 square, exact");
}

#[test]
fn coordinates_of_3e38_on_a_diagonal() {
    // The triangle (−3e38, −3e38), (3e38, −3e38), (3e38, 3e38) covers the half-plane y < x
    // on the canvas: coverage 1 above the diagonal, ½ on it, 0 below.
    let body = "<path d='M -3e38 -3e38 L 3e38 -3e38 L 3e38 3e38 Z'/>";
    let outcomes = every_method("3e38-diagonal", &svg("16", "16", body));
    let want = |x: usize, y: usize| match x.cmp(&y) {
        std::cmp::Ordering::Greater => 1.0,
        std::cmp::Ordering::Equal => 0.5,
        std::cmp::Ordering::Less => 0.0,
    };
    assert_pixels(&outcomes[0], want, 1e-5, "±3e38 diagonal, exact");
}

#[test]
fn stroke_through_3e38() {
    // A line from x = −3e38 to 3e38 at y = 8 stroked 4 wide: rows 6..10 covered.
    let body = "<path d='M -3e38 8 L 3e38 8' stroke='black' stroke-width='4'/>";
    let outcomes = every_method("3e38-stroke", &svg("16", "16", body));
    assert_pixels(
        &outcomes[0],
        |_, y| if (6..10).contains(&y) { 1.0 } else { 0.0 },
        0.0,
        "±3e38 stroke, exact",
    );
}

/// Under `scale(1e30)` a unit shape around the origin covers the whole canvas.
fn assert_scale_1e30_covers(test: &str, body: &str) {
    let outcomes = every_method(test, &svg("16", "16", body));
    assert_pixels(&outcomes[0], |_, _| 1.0, 0.0, body);
}

#[test]
fn scale_1e30_rect() {
    assert_scale_1e30_covers(
        "scale-1e30-rect",
        "<rect width='1' height='1' transform='scale(1e30)'/>",
    );
}

#[test]
fn scale_1e30_circle() {
    assert_scale_1e30_covers(
        "scale-1e30-circle",
        "<circle r='1' transform='scale(1e30)'/>",
    );
}

#[test]
fn scale_1e30_in_two_steps() {
    assert_scale_1e30_covers(
        "scale-1e30-nested",
        "<g transform='scale(1e15)'><rect x='-1' y='-1' width='2' height='2' \
         transform='scale(1e15)'/></g>",
    );
}

#[test]
fn rect_of_1e10_around_the_canvas() {
    // The smallest form of the scale(1e30) failures: a square from −1e10 to 1e10, finite
    // in f32 too. Covers the whole canvas.
    assert_scale_1e30_covers(
        "rect-1e10",
        "<rect x='-1e10' y='-1e10' width='2e10' height='2e10'/>",
    );
}

#[test]
fn scale_1e30_stroke() {
    // A 2 × 10⁻³⁰ wide stroke at y = 8 × 10⁻³⁰ under scale(1e30): rows 7 and 8 covered.
    let body = "<path d='M -1 8e-30 L 1 8e-30' stroke='black' stroke-width='2e-30' \
                transform='scale(1e30)'/>";
    let outcomes = every_method("scale-1e30-stroke", &svg("16", "16", body));
    assert_pixels(
        &outcomes[0],
        |_, y| if (7..9).contains(&y) { 1.0 } else { 0.0 },
        1e-6,
        "stroke under scale(1e30), exact",
    );
}

#[test]
fn scale_1e30_circle_boundary_on_the_canvas() {
    // The disc of radius 1e30 centred at (1e30, 0) has its leftmost point at the origin:
    // over the canvas its boundary is x = y²/(2·10³⁰), so every pixel is covered to within
    // 10⁻²⁸. The flattening tolerance (1/1024 px) allows an error of about ⅔·tolerance per
    // pixel of arc: 1.3e-3 at most (geometry::DEFAULT_TOLERANCE).
    let body = "<circle cx='1' r='1' transform='scale(1e30)'/>";
    let outcomes = every_method("scale-1e30-circle-edge", &svg("16", "16", body));
    assert_pixels(
        &outcomes[0],
        |_, _| 1.0,
        1.3e-3,
        "disc edge under scale(1e30), exact",
    );
}

#[test]
fn singular_and_vanishing_transforms_draw_nothing() {
    for (i, body) in [
        "<rect width='8' height='8' transform='scale(0)'/>",
        "<rect width='8' height='8' transform='scale(0 1)'/>",
        "<rect width='8' height='8' transform='matrix(0 0 0 0 5 5)'/>",
        "<rect width='8' height='8' transform='matrix(1 2 2 4 0 0)'/>",
        "<rect width='8' height='8' transform='scale(1e-300)'/>",
        "<rect width='8' height='8' transform='scale(1e-160)'/>",
        "<path d='M 1 1 L 9 9' stroke='black' stroke-width='2' transform='scale(0)'/>",
        "<path d='M 1 1 L 9 9' stroke='black' stroke-width='2' transform='scale(1e-160)'/>",
        "<g transform='scale(0)'><circle cx='5' cy='5' r='4'/></g>",
    ]
    .iter()
    .enumerate()
    {
        let outcomes = every_method(&format!("singular-{i}"), &svg("10", "10", body));
        for (m, o) in METHODS.iter().zip(&outcomes) {
            if let Outcome::Rendered { .. } = o {
                // Nothing (or, under scale(1e-160), a speck of 1e-319 px²) is drawn.
                assert_pixels(o, |_, _| 0.0, 1e-30, &format!("{body} --method {m}"));
            }
        }
        outcomes[0].alpha(body);
    }
}

// ---------------------------------------------------------------------------------------
// Path data.

#[test]
fn broken_path_data_renders_up_to_the_error() {
    // SVG renders path data up to the first error. Each broken path must draw what its
    // valid prefix draws (checked byte for byte against the prefix's own render).
    let d = dir("broken-path");
    let cases = [
        ("M 2 2 L 14 2 L 14 14 Z L", "M 2 2 L 14 2 L 14 14 Z"),
        ("M 2 2 L 14 2 L 14 14 L x", "M 2 2 L 14 2 L 14 14"),
        ("M 2 2 L 14 2 L 14 14 L 20", "M 2 2 L 14 2 L 14 14"),
        ("M 2 2 L 14 2 L 14 14,", "M 2 2 L 14 2 L 14 14"),
        ("M 2 2 L 14 2 L 14 14 Z garbage", "M 2 2 L 14 2 L 14 14 Z"),
        ("M 2 2 L 14 2 L 14 14 A 5 5 0 1 1", "M 2 2 L 14 2 L 14 14"),
        (
            "M 2 2 L 14 2 L 14 14 A 5 5 0 2 1 3 3",
            "M 2 2 L 14 2 L 14 14",
        ),
        ("M 2 2 L 14 2 L 14 14 C 1 2 3", "M 2 2 L 14 2 L 14 14"),
        ("M 2 2 14 2 14 14 1e", "M 2 2 14 2 14 14"),
    ];
    for (broken, prefix) in cases {
        let a = render_bytes(
            &d,
            "broken.svg",
            svg("16", "16", &format!("<path d='{broken}'/>")).as_bytes(),
            &[],
            broken,
        );
        let b = render_bytes(
            &d,
            "prefix.svg",
            svg("16", "16", &format!("<path d='{prefix}'/>")).as_bytes(),
            &[],
            prefix,
        );
        let (_, _, pa) = a.alpha(broken);
        let (_, _, pb) = b.alpha(prefix);
        assert!(
            pa.iter().zip(pb).all(|(x, y)| x.to_bits() == y.to_bits()),
            "{broken:?} does not draw its prefix {prefix:?}"
        );
    }
    // Path data that draws nothing at all.
    for d_attr in [
        "",
        "M",
        "M 10",
        "Z",
        "L 10 10 20 20",
        "M 5 5",
        "M 5 5 Z Z Z",
        "x",
        "M 1,",
    ] {
        let o = render_bytes(
            &d,
            "nothing.svg",
            svg("16", "16", &format!("<path d='{d_attr}'/>")).as_bytes(),
            &[],
            d_attr,
        );
        if let Outcome::Rendered { .. } = o {
            assert_pixels(&o, |_, _| 0.0, 0.0, d_attr);
        }
    }
}

#[test]
fn degenerate_arcs() {
    let d = dir("arcs");
    for body in [
        // Zero radii: a straight line (SVG); the triangle is drawn.
        "<path d='M 2 2 L 14 2 A 0 0 0 0 1 14 14 Z'/>",
        // Huge radii: scaled down? No: radii large enough need no scaling; a near-line.
        "<path d='M 2 2 L 14 2 A 1e300 1e300 0 0 1 14 14 Z'/>",
        "<path d='M 2 2 L 14 2 A 1e-300 1e-300 0 0 1 14 14 Z'/>",
        // End point equal to the start: the arc is omitted.
        "<path d='M 2 2 A 5 5 0 1 1 2 2 L 14 14 L 2 14 Z'/>",
        "<path d='M 2 2 L 14 2 A 5 5 1e300 1 1 14 14 Z'/>",
    ] {
        let text = svg("16", "16", body);
        let o = render_bytes(&d, "a.svg", text.as_bytes(), &[], body);
        o.alpha(body);
    }
}

// ---------------------------------------------------------------------------------------
// Size of the document.

fn nested(depth: usize, open: &str, close: &str, inner: &str) -> String {
    let mut s = String::with_capacity(depth * (open.len() + close.len()) + inner.len());
    for _ in 0..depth {
        s.push_str(open);
    }
    s.push_str(inner);
    for _ in 0..depth {
        s.push_str(close);
    }
    s
}

#[test]
fn groups_nested_2000_deep() {
    let rect = "<rect x='2.25' y='1.5' width='9.5' height='11'/>";
    let want = |x: usize, y: usize| overlap(2.25, 11.75, x as f64) * overlap(1.5, 12.5, y as f64);
    let body = nested(2000, "<g>", "</g>", rect);
    let outcomes = every_method("nested-g", &svg("16", "16", &body));
    assert_pixels(&outcomes[0], want, 1e-6, "2000 nested groups, exact");
}

#[test]
fn transforms_nested_2000_deep() {
    // 2000 × translate(0.001): the rectangle moves by 2 px (to f64 rounding of the sum).
    let rect = "<rect x='0.25' y='1.5' width='9.5' height='11'/>";
    let body = nested(2000, "<g transform='translate(0.001 0)'>", "</g>", rect);
    let outcomes = every_method("nested-transforms", &svg("16", "16", &body));
    let want = |x: usize, y: usize| overlap(2.25, 11.75, x as f64) * overlap(1.5, 12.5, y as f64);
    assert_pixels(&outcomes[0], want, 1e-6, "2000 nested transforms, exact");
}

#[test]
fn group_opacity_nested_2000_deep() {
    // 2000 compositing layers: refused (over the layer limit) or composited correctly.
    let rect = "<rect width='16' height='16'/><rect width='16' height='16'/>";
    let body = nested(2000, "<g opacity='0.999'>", "</g>", rect);
    for o in every_method("nested-opacity", &svg("16", "16", &body)) {
        if let Outcome::Rendered { .. } = o {
            let want = 0.999f64.powi(2000);
            assert_pixels(&o, |_, _| want, 1e-2, "2000 nested opacity layers");
        }
    }
}

#[test]
fn svg_elements_nested_2000_deep() {
    let body = nested(
        2000,
        "<svg x='0' y='0' width='16' height='16'>",
        "</svg>",
        "<rect width='8' height='16'/>",
    );
    for o in every_method("nested-svg", &svg("16", "16", &body)) {
        if let Outcome::Rendered { .. } = o {
            // Each nested viewport is the whole canvas: the left half covered.
        }
    }
}

#[test]
fn unknown_elements_nested_100000_deep() {
    // Deeper than any recursion could go: must not overflow a stack.
    let body = nested(100_000, "<x>", "</x>", "<rect width='4' height='4'/>");
    let d = dir("nested-unknown");
    render_bytes(
        &d,
        "u.svg",
        svg("8", "8", &body).as_bytes(),
        &[],
        "100,000 deep",
    );
}

#[test]
fn groups_nested_100000_deep() {
    let body = nested(100_000, "<g>", "</g>", "<rect width='4' height='8'/>");
    let d = dir("nested-g-deep");
    let o = render_bytes(
        &d,
        "g.svg",
        svg("8", "8", &body).as_bytes(),
        &[],
        "100,000 groups",
    );
    if let Outcome::Rendered { .. } = o {
        assert_pixels(
            &o,
            |x, _| if x < 4 { 1.0 } else { 0.0 },
            0.0,
            "100,000 groups",
        );
    }
}

#[test]
fn path_of_200000_points() {
    // A polygon of 200,000 vertices on a circle: its area is the shoelace formula's.
    let (cx, cy, r, n) = (64.3, 63.8, 59.7, 200_000usize);
    let pts: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            (
                ((cx + r * a.cos()) * 1e6).round() / 1e6,
                ((cy + r * a.sin()) * 1e6).round() / 1e6,
            )
        })
        .collect();
    let mut d_attr = String::with_capacity(n * 22);
    for (i, (x, y)) in pts.iter().enumerate() {
        d_attr.push_str(if i == 0 { "M" } else { " " });
        d_attr.push_str(&format!("{x} {y}"));
    }
    d_attr.push('Z');
    let area = 0.5
        * (0..n)
            .map(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % n]);
                (a.0 - cx) * (b.1 - cy) - (b.0 - cx) * (a.1 - cy)
            })
            .sum::<f64>();
    let text = svg("128", "128", &format!("<path d='{d_attr}'/>"));
    for (m, o) in METHODS.iter().zip(every_method("200k-points", &text)) {
        let (_, _, a) = o.alpha(m);
        let total: f64 = a.iter().map(|&v| v as f64).sum();
        let rel = ((total - area) / area).abs();
        eprintln!("200,000 points, {m}: relative area error {rel:.2e}");
        if *m == "exact" {
            assert!(rel < 1e-6, "exact: Σ = {total}, area {area}");
        }
    }
}

#[test]
fn many_elements() {
    // 50,000 squares of 1/64 px², one in each 0.25 px cell: many items, each cheap. They do
    // not overlap, but separate items composite by coverage (source-over), so a pixel that
    // holds k of them has alpha 1 − (1 − 1/64)^k.
    let mut body = String::new();
    let mut count = vec![0i32; 64 * 64];
    for i in 0..50_000 {
        let (x, y) = ((i % 250) as f64 * 0.25, (i / 250) as f64 * 0.25);
        body.push_str(&format!(
            "<rect x='{x}' y='{y}' width='0.125' height='0.125'/>"
        ));
        count[y as usize * 64 + x as usize] += 1;
    }
    let d = dir("many-elements");
    let o = render_bytes(
        &d,
        "m.svg",
        svg("64", "64", &body).as_bytes(),
        &[],
        "50,000 rects",
    );
    assert_pixels(
        &o,
        |x, y| 1.0 - (1.0 - 1.0 / 64.0f64).powi(count[y * 64 + x]),
        1e-6,
        "50,000 rects",
    );
}
