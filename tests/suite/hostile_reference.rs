//! Hostile input for the reference renderers, through the command line: `--method resvg`
//! reads nothing but its input, and refuses (before drawing) the filters, masks, patterns,
//! layers and embedded images whose cost is beyond its bounds; `--method tiny-skia` sizes
//! group layers to their group and charges them against the memory budget.
//!
//! Every run ends in one of two ways (each run is killed after 60 s and has a 4 GiB
//! address-space limit, see `support::run`):
//! - exit 1 with exactly one `error: …` line on stderr (the reader may add `warning:` lines
//!   for features it skips itself), and no output file nor temporary left behind;
//! - exit 0 with a complete `.npy` of the right picture.

use crate::common::{base64, png_header};
use crate::support::run::{self, Run};
use std::path::Path;

const NS: &str = r#"xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink""#;

/// How a run ended, once checked to have ended cleanly.
#[derive(Debug)]
enum Outcome {
    /// Exit 1: the error line.
    Refused(String),
    /// Exit 0: `(height, width)` and the premultiplied RGBA values.
    Rendered { h: usize, w: usize, rgba: Vec<f32> },
}

impl Outcome {
    fn picture(&self, what: &str) -> (usize, usize, &[f32]) {
        match self {
            Outcome::Rendered { h, w, rgba } => (*h, *w, rgba),
            Outcome::Refused(e) => panic!("{what}: expected a render, got {e}"),
        }
    }

    fn refusal(&self, what: &str) -> &str {
        match self {
            Outcome::Refused(e) => e,
            Outcome::Rendered { h, w, .. } => panic!("{what}: expected an error, got {w} × {h}"),
        }
    }
}

/// Check that `r` ended cleanly and say how.
fn judge(r: &Run, output: &Path, what: &str) -> Outcome {
    assert!(!r.timed_out, "{what}: hang, killed after {:?}", r.elapsed);
    let tmp = run::temporaries(output.parent().unwrap());
    assert!(tmp.is_empty(), "{what}: temporaries left: {tmp:?}");
    let lines = r.stderr_lines();
    let (errors, others): (Vec<&str>, Vec<&str>) =
        lines.iter().partition(|l| l.starts_with("error: "));
    assert!(
        others.iter().all(|l| l.starts_with("warning: ")),
        "{what}: stderr {:?}",
        r.stderr
    );
    match r.status {
        Some(1) => {
            assert_eq!(errors.len(), 1, "{what}: stderr {:?}", r.stderr);
            assert!(
                !errors[0].contains("internal error") && !errors[0].contains("panicked"),
                "{what}: a panic was caught: {}",
                errors[0]
            );
            assert!(!output.exists(), "{what}: output left behind");
            Outcome::Refused(errors[0].to_string())
        }
        Some(0) => {
            assert!(errors.is_empty(), "{what}: exit 0 with {errors:?}");
            let (shape, rgba) =
                run::read_npy(output).unwrap_or_else(|e| panic!("{what}: broken output: {e}"));
            assert!(shape.len() == 3 && shape[2] == 4, "{what}: shape {shape:?}");
            Outcome::Rendered {
                h: shape[0],
                w: shape[1],
                rgba,
            }
        }
        other => panic!(
            "{what}: exit status {other:?} (None: killed by a signal, an abort or an \
             allocation failure); stderr: {}",
            r.stderr
        ),
    }
}

/// Write `svg` to `dir/in.svg` and render it with `args`.
fn render(dir: &Path, svg: &str, args: &[&str], what: &str) -> Outcome {
    let input = dir.join("in.svg");
    std::fs::write(&input, svg).unwrap();
    let out = dir.join("out.npy");
    let _ = std::fs::remove_file(&out);
    judge(&run::render(&input, &out, args), &out, what)
}

fn resvg(dir: &Path, svg: &str, what: &str) -> Outcome {
    render(dir, svg, &["--method", "resvg"], what)
}

fn svg(w: u32, h: u32, body: &str) -> String {
    format!(r#"<svg {NS} width="{w}" height="{h}">{body}</svg>"#)
}

/// A 16 × 16 black square at (8, 8): the visible part of most documents here.
const SQUARE: &str = r#"<rect x="8" y="8" width="16" height="16"/>"#;

/// Exit 1, and the error names `needle`.
fn assert_refused(o: &Outcome, needle: &str, what: &str) {
    let e = o.refusal(what);
    assert!(
        e.contains(needle),
        "{what}: error {e:?} does not name {needle:?}"
    );
}

/// Premultiplied RGBA at `(x, y)`.
fn pixel(o: &Outcome, x: usize, y: usize, what: &str) -> [f32; 4] {
    let (_, w, rgba) = o.picture(what);
    let i = 4 * (y * w + x);
    [rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]]
}

fn assert_same_picture(a: &Outcome, b: &Outcome, what: &str) {
    let (ha, wa, pa) = a.picture(what);
    let (hb, wb, pb) = b.picture(what);
    assert_eq!((ha, wa), (hb, wb), "{what}: size");
    if let Some(i) = (0..pa.len()).find(|&i| pa[i] != pb[i]) {
        let p = i / 4;
        panic!(
            "{what}: pixel ({}, {}) channel {} is {}, expected {}",
            p % wa,
            p / wa,
            i % 4,
            pa[i],
            pb[i]
        );
    }
}

/// A red 64 × 64 SVG: what a leaked file would draw.
fn red_svg() -> String {
    svg(64, 64, r#"<rect width="64" height="64" fill="red"/>"#)
}

// ---------------------------------------------------------------------------------------
// Reading: nothing but the input.

#[test]
fn resvg_image_hrefs_to_files_read_nothing() {
    let d = run::scratch("hostile-reference", "hrefs");
    let secret_svg = d.join("secret.svg");
    std::fs::write(&secret_svg, red_svg()).unwrap();
    let secret_png = d.join("secret.png");
    let mut png = png_header(8, 8);
    png.extend_from_slice(b"not really image data");
    std::fs::write(&secret_png, png).unwrap();
    // usvg without a resources directory resolves relative paths against the working
    // directory (the package root, for tests): a path from there to the secret.
    let cwd = std::env::current_dir().unwrap();
    let from_cwd = secret_svg
        .strip_prefix(&cwd)
        .map(Path::to_path_buf)
        .unwrap_or_else(|_| secret_svg.clone());
    let mut hrefs: Vec<String> = vec![
        "/etc/passwd".into(),
        secret_svg.display().to_string(),
        secret_png.display().to_string(),
        "secret.svg".into(),
        from_cwd.display().to_string(),
        format!("file://{}", secret_svg.display()),
        "/dev/zero".into(),
        "/dev/urandom".into(),
    ];
    if cfg!(unix) {
        let fifo = d.join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo failed");
        hrefs.push(fifo.display().to_string());
    }
    let plain = resvg(&d, &svg(64, 64, SQUARE), "without an image");
    assert_eq!(pixel(&plain, 16, 16, "plain"), [0.0, 0.0, 0.0, 1.0]);
    for href in &hrefs {
        for attr in ["href", "xlink:href"] {
            let what = format!("<image {attr}={href:?}>");
            let body = format!(r#"{SQUARE}<image {attr}="{href}" width="64" height="64"/>"#);
            let o = resvg(&d, &svg(64, 64, &body), &what);
            assert_same_picture(&o, &plain, &what);
        }
    }
    // Inside a nested SVG image the same holds.
    let inner = svg(
        64,
        64,
        &format!(
            r#"<image href="{}" width="64" height="64"/>"#,
            secret_svg.display()
        ),
    );
    let body = format!(
        r#"{SQUARE}<image href="data:image/svg+xml;base64,{}" width="64" height="64"/>"#,
        base64(inner.as_bytes())
    );
    let o = resvg(&d, &svg(64, 64, &body), "a file named in an embedded SVG");
    assert_same_picture(&o, &plain, "a file named in an embedded SVG");
}

#[test]
fn resvg_embedded_svg_images_are_still_drawn() {
    let d = run::scratch("hostile-reference", "data-svg");
    let body = format!(
        r#"<image href="data:image/svg+xml;base64,{}" width="32" height="32"/>"#,
        base64(red_svg().as_bytes())
    );
    let o = resvg(&d, &svg(64, 64, &body), "embedded red square");
    assert_eq!(pixel(&o, 10, 10, "inside"), [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(pixel(&o, 40, 40, "outside"), [0.0; 4]);
    // Three deep is within the limit.
    let mut doc = red_svg();
    for _ in 0..3 {
        doc = svg(
            64,
            64,
            &format!(
                r#"<image href="data:image/svg+xml;base64,{}" width="64" height="64"/>"#,
                base64(doc.as_bytes())
            ),
        );
    }
    let o = resvg(&d, &doc, "three nested images");
    assert_eq!(pixel(&o, 32, 32, "nested"), [1.0, 0.0, 0.0, 1.0]);
}

#[test]
fn resvg_embedded_images_over_the_limits_are_refused() {
    let d = run::scratch("hostile-reference", "data-limits");
    // Nested deeper than the limit.
    let mut doc = red_svg();
    for _ in 0..(prefilter::reference::MAX_NESTED_SVG_DEPTH + 2) {
        doc = svg(
            64,
            64,
            &format!(
                r#"<image href="data:image/svg+xml;base64,{}" width="64" height="64"/>"#,
                base64(doc.as_bytes())
            ),
        );
    }
    let o = resvg(&d, &doc, "deeply nested images");
    assert_refused(&o, "embedded more than", "deeply nested images");
    // An embedded document gets its share of the nesting depth (resvg renders it inside
    // the outer document's recursion).
    let body = format!(
        r#"{SQUARE}<image href="data:image/svg+xml;base64,{}" width="64" height="64"/>"#,
        base64(pattern_chain(100).as_bytes())
    );
    let o = resvg(&d, &svg(64, 64, &body), "deep embedded document");
    assert_refused(
        &o,
        "an embedded SVG image: elements and references nested",
        "deep embedded document",
    );
    // A PNG whose header claims 10⁵ × 10⁵ pixels.
    let body = format!(
        r#"{SQUARE}<image href="data:image/png;base64,{}"/>"#,
        base64(&png_header(100_000, 100_000))
    );
    let o = resvg(&d, &svg(64, 64, &body), "huge PNG header");
    assert_refused(&o, "100000 × 100000 pixels", "huge PNG header");
    // The same as text/plain, found by its magic bytes.
    let body = format!(
        r#"{SQUARE}<image href="data:text/plain;base64,{}"/>"#,
        base64(&png_header(100_000, 100_000))
    );
    let o = resvg(&d, &svg(64, 64, &body), "huge PNG as text/plain");
    assert_refused(&o, "100000 × 100000 pixels", "huge PNG as text/plain");
    // A small one is fine (a header alone does not decode: not drawn).
    let body = format!(
        r#"{SQUARE}<image href="data:image/png;base64,{}" width="64" height="64"/>"#,
        base64(&png_header(4, 4))
    );
    let o = resvg(&d, &svg(64, 64, &body), "small PNG");
    assert_eq!(pixel(&o, 16, 16, "small PNG"), [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(pixel(&o, 40, 40, "small PNG"), [0.0; 4]);
    // Over 16 MiB decoded. (An input-size limit in front of the reader may refuse the file
    // first; either way it is refused, with one error line.)
    let mut big = png_header(64, 64);
    big.resize(prefilter::reference::MAX_EMBEDDED_IMAGE_BYTES + 1, 0);
    let body = format!(r#"<image href="data:image/png;base64,{}"/>"#, base64(&big));
    let o = resvg(&d, &svg(64, 64, &body), "17 MiB image");
    let e = o.refusal("17 MiB image");
    assert!(
        e.contains("embedded image of 16777217 bytes") || e.contains("input"),
        "17 MiB image: {e}"
    );
}

// ---------------------------------------------------------------------------------------
// Filters.

/// `SQUARE` with a filter of `primitives` over the region `region` (attributes).
fn filtered(primitives: &str, region: &str) -> String {
    svg(
        64,
        64,
        &format!(
            r#"<filter id="f" {region}>{primitives}</filter><rect x="8" y="8" width="16" height="16" filter="url(#f)"/>"#
        ),
    )
}

/// A region of twice the square's size, centred on it.
const WIDE: &str = r#"x="-0.5" y="-0.5" width="2" height="2""#;

#[test]
fn resvg_morphology_radius_is_bounded() {
    let d = run::scratch("hostile-reference", "morphology");
    for radius in ["5000", "1e9", "100000 30"] {
        let what = format!("feMorphology radius {radius} on 1024²");
        let doc = svg(
            1024,
            1024,
            &format!(
                r#"<filter id="f"><feMorphology operator="dilate" radius="{radius}"/></filter><rect width="1024" height="1024" filter="url(#f)"/>"#
            ),
        );
        assert_refused(&resvg(&d, &doc, &what), "feMorphology radius", &what);
    }
    // Radius 1 dilates the square by one pixel each way.
    let doc = filtered(r#"<feMorphology operator="dilate" radius="1"/>"#, WIDE);
    let o = resvg(&d, &doc, "radius 1");
    assert_eq!(pixel(&o, 7, 7, "corner")[3], 1.0);
    assert_eq!(pixel(&o, 24, 24, "corner")[3], 1.0);
    assert_eq!(pixel(&o, 6, 16, "outside")[3], 0.0);
    assert_eq!(pixel(&o, 25, 16, "outside")[3], 0.0);
}

#[test]
fn resvg_turbulence_octaves_are_bounded() {
    let d = run::scratch("hostile-reference", "turbulence");
    for octaves in ["1000000000", "4294967295", "100000"] {
        let what = format!("numOctaves {octaves}");
        let doc = svg(
            512,
            512,
            &format!(
                r#"<filter id="f"><feTurbulence baseFrequency="0.05" numOctaves="{octaves}"/></filter><rect width="512" height="512" filter="url(#f)"/>"#
            ),
        );
        assert_refused(&resvg(&d, &doc, &what), "feTurbulence numOctaves", &what);
    }
    let doc = svg(
        64,
        64,
        r#"<filter id="f" x="0" y="0" width="1" height="1"><feTurbulence baseFrequency="0.1" numOctaves="3"/></filter><rect width="32" height="32" filter="url(#f)"/>"#,
    );
    let o = resvg(&d, &doc, "3 octaves");
    let (_, w, rgba) = o.picture("3 octaves");
    let inside: f32 = (0..32 * 32)
        .map(|i| rgba[4 * ((i / 32) * w + i % 32) + 3])
        .sum();
    assert!(inside > 0.0, "3 octaves: no noise drawn");
    assert_eq!(pixel(&o, 40, 40, "outside the region")[3], 0.0);
}

#[test]
fn resvg_blurs_and_filter_regions_are_bounded() {
    let d = run::scratch("hostile-reference", "blur");
    for sd in ["1e30", "3e38", "1e20 1"] {
        let what = format!("stdDeviation {sd}");
        let doc = filtered(&format!(r#"<feGaussianBlur stdDeviation="{sd}"/>"#), "");
        assert_refused(&resvg(&d, &doc, &what), "standard deviation", &what);
    }
    let what = "feDropShadow stdDeviation 1e30";
    let doc = filtered(r#"<feDropShadow stdDeviation="1e30"/>"#, "");
    assert_refused(
        &resvg(&d, &doc, what),
        "feDropShadow standard deviation",
        what,
    );
    // Many primitives on a region of 5 × 5 canvases: their results are all kept.
    let floods = r#"<feFlood flood-color="red"/>"#.repeat(2000);
    let doc = svg(
        1024,
        1024,
        &format!(
            r#"<filter id="f" x="-2" y="-2" width="5" height="5">{floods}</filter><rect width="1024" height="1024" filter="url(#f)"/>"#
        ),
    );
    assert_refused(
        &resvg(&d, &doc, "2000 floods"),
        "memory budget",
        "2000 floods",
    );
    // A blur over a canvas-sized region at 8192²: its buffers exceed the budget.
    let doc = svg(
        256,
        256,
        r#"<filter id="f" x="-1" y="-1" width="3" height="3"><feGaussianBlur stdDeviation="4"/><feGaussianBlur stdDeviation="4"/><feGaussianBlur stdDeviation="4"/></filter><rect width="256" height="256" filter="url(#f)"/>"#,
    );
    let o = render(
        &d,
        &doc,
        &["--method", "resvg", "--width", "8192"],
        "blur at 8192²",
    );
    assert_refused(&o, "memory budget", "blur at 8192²");
    // A small blur draws: symmetric about the square's centre, fading outwards.
    let doc = filtered(r#"<feGaussianBlur stdDeviation="2"/>"#, WIDE);
    let o = resvg(&d, &doc, "blur 2");
    let a = |x, y| pixel(&o, x, y, "blur 2")[3];
    assert!(a(16, 16) > 0.99, "centre {}", a(16, 16));
    assert!(a(8, 16) > 0.3 && a(8, 16) < 0.7, "edge {}", a(8, 16));
    assert!((a(5, 16) - a(26, 16)).abs() < 0.02, "not symmetric");
    assert_eq!(a(60, 60), 0.0);
}

// ---------------------------------------------------------------------------------------
// Masks.

/// A chain of `n` masks, each full white and masked by the next, on `SQUARE`.
fn mask_chain(n: usize) -> String {
    let mut defs = String::new();
    for i in 0..n {
        let next = if i + 1 < n {
            format!(r#" mask="url(#m{})""#, i + 1)
        } else {
            String::new()
        };
        defs.push_str(&format!(
            r#"<mask id="m{i}" maskUnits="userSpaceOnUse" x="0" y="0" width="64" height="64"{next}><rect width="64" height="64" fill="white"/></mask>"#
        ));
    }
    svg(
        64,
        64,
        &format!(
            r#"<defs>{defs}</defs><rect x="8" y="8" width="16" height="16" mask="url(#m0)"/>"#
        ),
    )
}

#[test]
fn resvg_masks_nested_too_deep_are_refused() {
    let d = run::scratch("hostile-reference", "masks");
    let plain = resvg(&d, &svg(64, 64, SQUARE), "no mask");
    for n in [3, prefilter::reference::MAX_MASK_DEPTH as usize] {
        let o = resvg(&d, &mask_chain(n), &format!("{n} chained masks"));
        assert_same_picture(&o, &plain, &format!("{n} chained white masks"));
    }
    for n in [prefilter::reference::MAX_MASK_DEPTH as usize + 1, 200] {
        let what = format!("{n} chained masks");
        assert_refused(
            &resvg(&d, &mask_chain(n), &what),
            "masks nested more than",
            &what,
        );
    }
    // Masks whose content is masked by the next one, twice: 2³⁰ copies once usvg converts
    // each reference (objectBoundingBox units, the default).
    let mut defs = String::new();
    for i in 0..30 {
        let child = format!(
            r#"<rect width="64" height="64" fill="white" mask="url(#t{})"/>"#,
            i + 1
        );
        defs.push_str(&format!(r#"<mask id="t{i}">{child}{child}</mask>"#));
    }
    defs.push_str(r#"<mask id="t30"><rect width="64" height="64" fill="white"/></mask>"#);
    let doc = svg(
        64,
        64,
        &format!(r#"<defs>{defs}</defs><rect width="64" height="64" mask="url(#t0)"/>"#),
    );
    // Our reader refuses it first: 30 levels of masks.
    assert_refused(
        &resvg(&d, &doc, "mask tree"),
        "masks nested more than",
        "mask tree",
    );
    // The same with clip paths and with `use`.
    let mut defs = String::new();
    for i in 0..30 {
        let child = format!(
            r#"<rect width="64" height="64" clip-path="url(#c{})"/>"#,
            i + 1
        );
        defs.push_str(&format!(
            r#"<clipPath id="c{i}" clipPathUnits="objectBoundingBox">{child}{child}</clipPath>"#
        ));
    }
    defs.push_str(r#"<clipPath id="c30"><rect width="64" height="64"/></clipPath>"#);
    let doc = svg(
        64,
        64,
        &format!(r#"<defs>{defs}</defs><rect width="64" height="64" clip-path="url(#c0)"/>"#),
    );
    assert_refused(
        &resvg(&d, &doc, "clip tree"),
        "elements once references",
        "clip tree",
    );
}

// ---------------------------------------------------------------------------------------
// Patterns.

fn pattern(w: &str, h: &str, content: &str) -> String {
    svg(
        64,
        64,
        &format!(
            r#"<pattern id="p" patternUnits="userSpaceOnUse" width="{w}" height="{h}">{content}</pattern><rect width="64" height="64" fill="url(#p)"/>"#
        ),
    )
}

#[test]
fn resvg_pattern_tiles_are_bounded() {
    let d = run::scratch("hostile-reference", "patterns");
    for (w, h) in [("100000", "100000"), ("1e9", "2"), ("3e38", "3e38")] {
        let what = format!("pattern tile {w} × {h}");
        let doc = pattern(w, h, r#"<rect width="4" height="4"/>"#);
        assert_refused(&resvg(&d, &doc, &what), "pattern tile", &what);
    }
    // Huge only at the device scale.
    let doc = pattern("1000", "1000", r#"<rect width="4" height="4"/>"#);
    let o = resvg(&d, &doc, "1000 px tile");
    assert!(pixel(&o, 1, 1, "1000 px tile")[3] > 0.99);
    let o = render(
        &d,
        &doc,
        &["--method", "resvg", "--zoom", "10"],
        "tile at zoom 10",
    );
    assert_refused(&o, "pattern tile of 10000 × 10000", "tile at zoom 10");
    // Tiny tiles: a tile rounding to no pixel is skipped by resvg, one of a pixel repeats
    // in a shader (the number of tiles costs nothing).
    let o = resvg(
        &d,
        &pattern("0.001", "0.001", r#"<rect width="1" height="1"/>"#),
        "0.001 px tile",
    );
    assert_eq!(pixel(&o, 5, 5, "0.001 px tile"), [0.0; 4]);
    let o = resvg(
        &d,
        &pattern("1", "1", r#"<rect width="1" height="1"/>"#),
        "1 px tile",
    );
    assert!(pixel(&o, 5, 5, "1 px tile")[3] > 0.99);
    // An 8 px tile with a 4 px black square in its corner.
    let o = resvg(
        &d,
        &pattern("8", "8", r#"<rect width="4" height="4"/>"#),
        "8 px tile",
    );
    assert!(pixel(&o, 1, 1, "in the square")[3] > 0.99);
    assert!(pixel(&o, 17, 9, "in a square")[3] > 0.99);
    assert!(pixel(&o, 6, 6, "between")[3] < 0.01);
    assert!(pixel(&o, 21, 22, "between")[3] < 0.01);
}

// ---------------------------------------------------------------------------------------
// Expansion and work.

/// A chain of `n` patterns, each painting its square with the next.
fn pattern_chain(n: usize) -> String {
    let mut defs = String::new();
    for i in 0..n {
        let paint = if i + 1 < n {
            format!("url(#p{})", i + 1)
        } else {
            "black".into()
        };
        defs.push_str(&format!(
            r#"<pattern id="p{i}" patternUnits="userSpaceOnUse" width="8" height="8"><rect width="4" height="4" fill="{paint}"/></pattern>"#
        ));
    }
    svg(
        64,
        64,
        &format!(r#"<defs>{defs}</defs><rect width="64" height="64" fill="url(#p0)"/>"#),
    )
}

#[test]
fn resvg_reference_chains_and_work_are_bounded() {
    let d = run::scratch("hostile-reference", "expansion");
    // Each level is a recursion in usvg and resvg: 10⁴ levels overflowed the stack.
    for n in [600, 10_000] {
        let what = format!("{n} chained patterns");
        assert_refused(
            &resvg(&d, &pattern_chain(n), &what),
            "nested more than",
            &what,
        );
    }
    let o = resvg(&d, &pattern_chain(50), "50 chained patterns");
    assert!(pixel(&o, 1, 1, "50 chained patterns")[3] > 0.99);
    assert!(pixel(&o, 6, 6, "50 chained patterns")[3] < 0.01);
    // Thousands of uses of a path cut into 5 · 10⁴ dashes each.
    let d_attr: String = (1..200)
        .map(|i| format!(" L{} {}", (i * 37) % 1000, (i * 91) % 1000))
        .collect();
    let uses = r##"<use href="#p"/>"##.repeat(12_000);
    let doc = svg(
        64,
        64,
        &format!(
            r#"<defs><path id="p" d="M0 0{d_attr}" fill="none" stroke="black" stroke-dasharray="0.4"/></defs>{uses}"#
        ),
    );
    assert_refused(
        &resvg(&d, &doc, "12000 dashed paths"),
        "dashes",
        "12000 dashed paths",
    );
    // Many full-canvas paths at 8192²: the area alone is over the work limit.
    let rects = r#"<rect width="64" height="64" fill-opacity="0.5"/>"#.repeat(300);
    let o = render(
        &d,
        &svg(64, 64, &rects),
        &["--method", "resvg", "--width", "8192"],
        "300 paths at 8192²",
    );
    assert_refused(&o, "area of the paths", "300 paths at 8192²");
}

// ---------------------------------------------------------------------------------------
// Group layers.

/// `n` groups with `opacity` nested inside one another on a `side`² canvas, group `i`
/// holding its own column of the canvas besides group `i + 1` (so no reader folds them
/// into one): a pixel in column `k` is under `k + 1` opacities.
fn nested_groups(side: u32, n: u32, opacity: f32) -> String {
    let column = side / n;
    let mut body = String::new();
    for i in 0..n {
        let x = i * column;
        body.push_str(&format!(
            r#"<g opacity="{opacity}"><rect x="{x}" y="0" width="{column}" height="{side}"/>"#
        ));
    }
    body.push_str(&"</g>".repeat(n as usize));
    svg(side, side, &body)
}

/// `n` nested groups of opacity 0.5 whose squares (8 px, each 2 px right of the last) sit
/// near (64, 64) on a `side`² canvas.
fn clustered_groups(side: u32, n: u32) -> String {
    let mut body = String::new();
    for i in 0..n {
        let x = 64 + 2 * i;
        body.push_str(&format!(
            r#"<g opacity="0.5"><rect x="{x}" y="64" width="8" height="8"/>"#
        ));
    }
    body.push_str(&"</g>".repeat(n as usize));
    svg(side, side, &body)
}

/// Render `svg` to PNG with `args`; the clean exit checked, the 8-bit RGBA pixels.
fn render_png(dir: &Path, svg: &str, args: &[&str], what: &str) -> (u32, u32, Vec<[u8; 4]>) {
    let input = dir.join("in.svg");
    std::fs::write(&input, svg).unwrap();
    let out = dir.join("out.png");
    let _ = std::fs::remove_file(&out);
    let r = run::render(&input, &out, args);
    assert!(!r.timed_out, "{what}: hang");
    assert_eq!(r.status, Some(0), "{what}: stderr {}", r.stderr);
    let img = image::open(&out).unwrap().to_rgba8();
    let (w, h) = img.dimensions();
    (w, h, img.pixels().map(|p| p.0).collect())
}

#[test]
fn tiny_skia_layers_are_charged_against_the_budget() {
    let d = run::scratch("hostile-reference", "tiny-skia-layers");
    // 20 nested layers at 8192², each as wide as its columns: 2.6 GiB of layers.
    let doc = nested_groups(8192, 20, 0.9);
    let o = render(&d, &doc, &["--method", "tiny-skia"], "20 layers at 8192²");
    assert_refused(&o, "memory budget", "20 layers at 8192²");
    // 100 nested groups of small squares on a 4096² canvas: canvas-sized layers would take
    // 6.4 GiB, layers sized to the groups a few kilobytes; and the picture is the one the
    // same groups make on a small canvas.
    let args = ["--method", "tiny-skia"];
    let (w, _, big) = render_png(&d, &clustered_groups(4096, 100), &args, "100 layers, 4096²");
    let (sw, sh, small) = render_png(&d, &clustered_groups(512, 100), &args, "100 layers, 512²");
    for y in 0..sh as usize {
        for x in 0..sw as usize {
            let (b, s) = (big[y * w as usize + x], small[y * sw as usize + x]);
            assert_eq!(b, s, "pixel ({x}, {y}): {b:?} on 4096², {s:?} on 512²");
        }
    }
    let alpha = |x: usize| small[64 * sw as usize + x][3];
    assert!(alpha(64).abs_diff(128) <= 1, "first square: {}", alpha(64));
    // Right of the first square, under two opacities, then three.
    assert!(
        alpha(72).abs_diff(64) <= 2,
        "second square alone: {}",
        alpha(72)
    );
    assert!(
        alpha(74).abs_diff(32) <= 2,
        "third square alone: {}",
        alpha(74)
    );
    assert_eq!(alpha(63), 0, "left of the squares");
    assert_eq!(alpha(64 + 2 * 99 + 8), 0, "right of the squares");
    // Layers compose as the exact method's do, column by column.
    let o = render(&d, &nested_groups(64, 4, 0.5), &args, "4 layers");
    for k in 0..4 {
        let a = pixel(&o, 16 * k + 8, 30, "4 layers")[3];
        let want = 0.5f32.powi(k as i32 + 1);
        assert!(
            (a - want).abs() <= (k + 1) as f32 / 255.0,
            "column {k}: {a}, expected {want}"
        );
    }
}

#[test]
fn resvg_layers_are_charged_against_the_budget() {
    let d = run::scratch("hostile-reference", "resvg-layers");
    let doc = nested_groups(8192, 20, 0.9);
    let o = resvg(&d, &doc, "20 layers at 8192²");
    assert_refused(&o, "memory budget", "20 layers at 8192²");
    // Content reaching 2 canvases out on each side: the outer layer is 25 canvases (resvg's
    // limit, 400 MiB at 2048²), the nested ones 9 (resvg clamps them in the outer layer's
    // coordinates): over the budget by the thirteenth.
    let mut body = String::new();
    for _ in 0..14 {
        body.push_str(
            r#"<g opacity="0.9"><rect x="-4096" y="-4096" width="10240" height="10240"/>"#,
        );
    }
    body.push_str(&"</g>".repeat(14));
    let o = resvg(&d, &svg(2048, 2048, &body), "14 layers 5 canvases wide");
    assert_refused(&o, "group layer would take", "14 layers 5 canvases wide");
    assert_refused(&o, "memory budget", "14 layers 5 canvases wide");
    // Within the budget: four nested groups at half opacity.
    let o = resvg(&d, &nested_groups(64, 4, 0.5), "4 layers");
    for k in 0..4 {
        let a = pixel(&o, 16 * k + 8, 30, "4 layers")[3];
        let want = 0.5f32.powi(k as i32 + 1);
        assert!(
            (a - want).abs() <= (k + 1) as f32 / 255.0,
            "column {k}: {a}, expected {want}"
        );
    }
}
