//! The SVG reader's memory budget against crafted documents, each run through the binary
//! under support/run.rs's limits (4 GiB of address space, killed after 60 s), plus the
//! [`Budget`] type itself.
//!
//! Every case ends one of two ways: exit 0 with the right picture, where the input draws
//! something well-defined; or exit 1 with exactly one `error:` line that names the budget
//! (and, for the memory budget, the `--max-memory` option), with no output file left behind.
//! The sizes are chosen so that the reader before the budget (which copied per reference,
//! per selector, per instance and per stroke) aborts or hangs on each of them.
#![cfg(feature = "svg")]

use crate::support::run::{self, Run};
use prefilter::budget::{format_bytes, Budget, DEFAULT_MAX_MEMORY};
use prefilter::svg::parse_with;
use prefilter::{Error, Style};
use std::path::Path;

// ---------------------------------------------------------------------------------------
// Running a case.

/// How a run ended, once it has been checked to have ended cleanly.
#[derive(Debug)]
enum Outcome {
    /// Exit 1, with its one error line.
    Refused(String),
    /// Exit 0: `(height, width)` and the premultiplied RGBA values.
    Rendered { h: usize, w: usize, rgba: Vec<f32> },
}

impl Outcome {
    fn rgba(&self, what: &str) -> (usize, usize, &[f32]) {
        match self {
            Outcome::Rendered { h, w, rgba } => (*h, *w, rgba),
            Outcome::Refused(e) => panic!("{what}: expected a render, got {e}"),
        }
    }

    /// The alpha channel (coverage, for black paths).
    fn alpha(&self, what: &str) -> (usize, usize, Vec<f32>) {
        let (h, w, rgba) = self.rgba(what);
        (h, w, run::alpha(rgba))
    }

    /// The error line, which must name the memory budget, `--max-memory` and `allocation`.
    fn over_memory_budget(&self, allocation: &str, what: &str) -> &str {
        let line = self.refused(what);
        assert!(
            line.starts_with("error: over the memory budget of ")
                && line.contains(allocation)
                && line.ends_with("(--max-memory)"),
            "{what}: expected a memory budget error naming {allocation:?}, got {line:?}"
        );
        line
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
    assert!(!r.timed_out, "{what}: killed after {:?}", r.elapsed);
    let tmp = run::temporaries(output.parent().unwrap());
    assert!(tmp.is_empty(), "{what}: temporary files left: {tmp:?}");
    let lines = r.stderr_lines();
    match r.status {
        Some(1) => {
            assert_eq!(lines.len(), 1, "{what}: one stderr line, got {stderr:?}");
            assert!(lines[0].starts_with("error: "), "{what}: {stderr:?}");
            assert!(!lines[0].contains("internal error"), "{what}: {stderr}");
            assert!(!output.exists(), "{what}: output file left behind");
            Outcome::Refused(lines[0].to_string())
        }
        Some(0) => {
            assert!(
                lines.iter().all(|l| l.starts_with("warning: ")),
                "{what}: exit 0 but stderr {stderr:?}"
            );
            let (shape, rgba) = run::read_npy(output)
                .unwrap_or_else(|e| panic!("{what}: exit 0 but the output is broken: {e}"));
            assert!(shape.len() == 3 && shape[2] == 4, "{what}: shape {shape:?}");
            assert!(
                rgba.iter().all(|v| (0.0..=1.0).contains(v)),
                "{what}: values outside [0, 1]"
            );
            Outcome::Rendered {
                h: shape[0],
                w: shape[1],
                rgba,
            }
        }
        other => panic!(
            "{what}: exit status {other:?} (None: killed — abort, crash or allocation \
             failure); stderr: {stderr}"
        ),
    }
}

/// Render `text` as `test`'s input with `args` (to `.npy`) and judge the run.
fn render(test: &str, text: &str, args: &[&str]) -> Outcome {
    let dir = run::scratch("hostile-reader", test);
    let input = dir.join("in.svg");
    std::fs::write(&input, text).unwrap();
    let out = dir.join("out.npy");
    let r = run::render(&input, &out, args);
    judge(&r, &out, test)
}

fn svg(w: u32, h: u32, body: &str) -> String {
    format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">{body}</svg>"#)
}

/// Every alpha value within `tol` of `want(x, y)`.
fn assert_alpha(o: &Outcome, want: impl Fn(usize, usize) -> f64, tol: f64, what: &str) {
    let (h, w, a) = o.alpha(what);
    for y in 0..h {
        for x in 0..w {
            let (got, exp) = (a[y * w + x] as f64, want(x, y));
            assert!(
                (got - exp).abs() <= tol,
                "{what}: alpha at ({x}, {y}) is {got}, expected {exp}"
            );
        }
    }
}

/// A 10 × 10 canvas whose left half is covered by a black rectangle: what the documents
/// below draw besides their hostile part.
const HALF: &str = r#"<rect width="5" height="10"/>"#;

fn left_half(x: usize, _: usize) -> f64 {
    if x < 5 {
        1.0
    } else {
        0.0
    }
}

/// The pixel `(x, y)` as premultiplied RGBA.
fn pixel(o: &Outcome, x: usize, y: usize, what: &str) -> [f32; 4] {
    let (_, w, rgba) = o.rgba(what);
    let i = 4 * (y * w + x);
    [rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]]
}

const RED: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
const BLACK: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

// ---------------------------------------------------------------------------------------
// The budget itself.

#[test]
fn budget_charges_until_the_limit_and_refuses_without_charging() {
    let b = Budget::new(100);
    assert_eq!((b.limit(), b.used(), b.remaining()), (100, 0, 100));
    b.charge("a", 60).unwrap();
    let e = b.charge("the second thing", 41).unwrap_err();
    assert_eq!(b.used(), 60, "a refused charge must not count");
    let Error::Budget(m) = &e else {
        panic!("{e:?}")
    };
    assert_eq!(
        m,
        "over the memory budget of 100 B: the second thing needs 41 B with 60 B in use \
         (--max-memory)"
    );
    b.charge("b", 40).unwrap();
    assert_eq!(b.remaining(), 0);
    b.release(70);
    assert_eq!(b.used(), 30);
    b.release(1000);
    assert_eq!(b.used(), 0, "release saturates at zero");
    assert!(b.charge("all", u64::MAX).is_err());
}

#[test]
fn budget_error_names_the_default_budget_and_the_option() {
    let b = Budget::new(DEFAULT_MAX_MEMORY);
    assert_eq!(DEFAULT_MAX_MEMORY, 2 << 30);
    let e = b.charge("expanded XML text", 10_200_000_000).unwrap_err();
    assert_eq!(
        e.to_string(),
        "over the memory budget of 2 GiB: expanded XML text needs 9.50 GiB (--max-memory)"
    );
}

#[test]
fn unlimited_budget_counts_but_never_refuses() {
    let b = Budget::unlimited();
    b.charge("x", u64::MAX / 2).unwrap();
    b.charge("y", u64::MAX / 2).unwrap();
    assert_eq!(b.used(), u64::MAX - 1);
    // The sum would overflow: refused, as no counter can hold it.
    assert!(b.charge("z", 2).is_err());
}

#[test]
fn held_charges_are_released_on_drop_and_can_grow() {
    let b = Budget::new(1000);
    {
        let mut held = b.hold("table", 100).unwrap();
        held.grow("more", 200).unwrap();
        assert!(held.grow("too much", 701).is_err());
        assert_eq!((held.bytes(), b.used()), (300, 300));
    }
    assert_eq!(b.used(), 0);
    assert!(b.hold("too much", 1001).is_err());
    assert_eq!(b.used(), 0);
}

#[test]
fn budget_is_shared_by_threads_without_losing_a_charge() {
    // 8 threads race to charge 1 byte 1000 times each against 5000: exactly 5000 succeed.
    let b = Budget::new(5000);
    let granted: usize = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|_| s.spawn(|| (0..1000).filter(|_| b.charge("byte", 1).is_ok()).count()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).sum()
    });
    assert_eq!((granted, b.used()), (5000, 5000));
}

#[test]
fn byte_counts_parse_like_the_option_says() {
    // Sizes on the command line are parsed by `input::parse_byte_size` (its own tests).
    assert_eq!(format_bytes(2 << 30), "2 GiB");
    assert_eq!(format_bytes(194), "194 B");
    assert_eq!(format_bytes(1536), "1.50 KiB");
    assert_eq!(format_bytes(15_032_385_536), "14 GiB");
    assert_eq!(format_bytes(150 << 20 | 1), "150 MiB");
}

// ---------------------------------------------------------------------------------------
// Entities.

/// A document whose `<title>` references an entity `refs` times; the entity references a
/// second one of `size` bytes `inner` times.
fn entity_document(size: usize, inner: usize, refs: usize) -> String {
    let big = "x".repeat(size);
    format!(
        "<?xml version='1.0'?><!DOCTYPE svg [<!ENTITY a \"{big}\"><!ENTITY b \"{}\">]>\
         <svg xmlns='http://www.w3.org/2000/svg' width='10' height='10'><title>{}</title>\
         {HALF}</svg>",
        "&a;".repeat(inner),
        "&b;".repeat(refs)
    )
}

#[test]
fn entity_referenced_200_times_inside_another_is_refused_before_expanding() {
    // 1 MB × 200 × 50 = 10 GB of text; refused before roxmltree expands it.
    let o = render("entity-10gb", &entity_document(1_000_000, 200, 50), &[]);
    o.over_memory_budget("expanded XML text needs", "entity bomb");
}

#[test]
fn entity_expansion_is_held_to_a_small_budget_and_allowed_under_it() {
    // 10 kB × 10 × 10 = 1 MB of text: rendered under the default budget, refused under 1 MiB.
    let text = entity_document(10_000, 10, 10);
    let o = render("entity-1mb", &text, &[]);
    assert_alpha(&o, left_half, 0.0, "1 MB of entity text");
    let o = render("entity-1mb-small", &text, &["--max-memory", "1MiB"]);
    o.over_memory_budget("expanded XML text", "1 MB of entity text in 1 MiB");
}

#[test]
fn entities_in_attributes_are_counted_too() {
    // A 1 MB entity in 3000 attribute values: 3 GB.
    let big = "x".repeat(1_000_000);
    let rects: String = (0..3000)
        .map(|_| "<rect width='1' height='1' class='&a;'/>")
        .collect();
    let text = format!(
        "<!DOCTYPE svg [<!ENTITY a \"{big}\">]><svg xmlns='http://www.w3.org/2000/svg' \
         width='10' height='10'>{rects}</svg>"
    );
    render("entity-attributes", &text, &[]).over_memory_budget("expanded XML text", "attributes");
}

#[test]
fn ordinary_entities_still_work() {
    // Entities used as numbers and as markup.
    let text = "<!DOCTYPE svg [<!ENTITY w '5'><!ENTITY r \"<rect width='&w;' height='10'/>\">]>\
                <svg xmlns='http://www.w3.org/2000/svg' width='10' height='10'>&r;</svg>";
    let o = render("entity-ordinary", text, &[]);
    assert_alpha(&o, left_half, 0.0, "entities as markup");
}

// ---------------------------------------------------------------------------------------
// Style sheets.

#[test]
fn comma_list_shares_its_declarations() {
    // 12,000 selectors sharing 8,000 declarations (145 KB): 9.6·10⁷ copies before. The
    // selectors name the rectangle, so it is red (one application of the block).
    let sels: Vec<String> = (0..12_000).map(|i| format!("r{i}")).collect();
    let sheet = format!("{},rect{{{}}}", sels.join(","), "fill:red;".repeat(8_000));
    let text = svg(10, 10, &format!("<style>{sheet}</style>{HALF}"));
    let o = render("css-comma", &text, &[]);
    assert_eq!(pixel(&o, 2, 2, "comma list"), RED);
    assert_alpha(&o, left_half, 0.0, "comma list");
}

#[test]
fn comma_list_of_universal_selectors_applies_once() {
    // `*,*,…` 12,000 times over 8,000 declarations: every element matches each selector,
    // but the block is applied once.
    let sheet = format!(
        "{}{{{}}}",
        vec!["*"; 12_000].join(","),
        "fill:red;".repeat(8_000)
    );
    let body: String = (0..200).map(|_| HALF).collect();
    let o = render(
        "css-comma-universal",
        &svg(10, 10, &format!("<style>{sheet}</style>{body}")),
        &[],
    );
    assert_eq!(pixel(&o, 2, 2, "universal comma list"), RED);
}

#[test]
fn at_rules_are_skipped_in_linear_time() {
    // 4 MB of `@a;` (1.2 MB took 21 s when each skip searched the rest of the text, so this
    // would take minutes), then a rule that applies.
    let sheet = format!("{}rect{{fill:red}}", "@a;".repeat(1_400_000));
    let o = render(
        "css-at-rules",
        &svg(10, 10, &format!("<style>{sheet}</style>{HALF}")),
        &[],
    );
    assert_eq!(pixel(&o, 2, 2, "at-rules"), RED);
    assert_eq!(pixel(&o, 7, 2, "at-rules"), [0.0; 4]);
}

#[test]
fn nested_at_rule_blocks_100000_deep() {
    let sheet = format!(
        "{}{}rect{{fill:red}}",
        "@media a{".repeat(100_000),
        "}".repeat(100_000)
    );
    let o = render(
        "css-nested-blocks",
        &svg(10, 10, &format!("<style>{sheet}</style>{HALF}")),
        &[],
    );
    assert_eq!(pixel(&o, 2, 2, "nested at-rules"), RED);
}

#[test]
fn class_rules_times_elements_are_indexed() {
    // 20,000 class rules and 50,000 elements: 10⁹ selector checks without an index. Only
    // elements of an odd class are red.
    let rules: String = (0..20_000)
        .map(|i| format!(".c{i}{{fill:{}}}", if i % 2 == 1 { "red" } else { "black" }))
        .collect();
    let els: String = (0..50_000)
        .map(|i| {
            let (x, y) = (i % 10, (i / 10) % 10);
            format!(
                "<rect class='c{}' x='{x}' y='{y}' width='1' height='1'/>",
                i % 20_000
            )
        })
        .collect();
    let o = render(
        "css-rules-elements",
        &svg(10, 10, &format!("<style>{rules}</style>{els}")),
        &[],
    );
    // Pixel (x, y) is drawn by elements i ≡ 10y + x (mod 100), whose class parity is that
    // of i, so of x: the last one drawn decides.
    for x in 0..10 {
        let want = if x % 2 == 1 { RED } else { BLACK };
        assert_eq!(pixel(&o, x, 3, "class rules"), want, "x = {x}");
    }
}

#[test]
fn universal_rules_times_elements_are_refused() {
    // 20,000 `*` rules (each matching everything) over 50,000 elements: 10⁹ matches.
    let rules = "*{fill:red}".repeat(20_000);
    let els = HALF.repeat(50_000);
    let o = render(
        "css-universal-elements",
        &svg(10, 10, &format!("<style>{rules}</style>{els}")),
        &[],
    );
    let line = o.refused("universal rules × elements");
    assert!(
        line.starts_with("error: over the style sheet budget of "),
        "{line}"
    );
}

// ---------------------------------------------------------------------------------------
// Dash arrays.

#[test]
fn ten_thousand_strokes_share_a_dash_array_of_a_million_entries() {
    // 10,000 lines of 100 px inherit `1 1 1 …` (10⁶ entries, 2 MB of text): 80 GB when each
    // stroke copied the array. Each row y is covered by 100 lines along y + ½, width 1, with
    // dashes on [2k, 2k + 1]: even columns covered, odd ones not.
    let dash = vec!["1"; 1_000_000].join(" ");
    let lines: String = (0..10_000)
        .map(|i| {
            format!(
                "<line x1='0' y1='{}.5' x2='100' y2='{}.5'/>",
                i % 100,
                i % 100
            )
        })
        .collect();
    let text = svg(
        100,
        100,
        &format!("<g stroke='black' stroke-dasharray='{dash}'>{lines}</g>"),
    );
    let o = render("shared-dashes", &text, &[]);
    assert_alpha(
        &o,
        |x, _| if x % 2 == 0 { 1.0 } else { 0.0 },
        1e-6,
        "shared dash array",
    );
}

#[test]
fn inherited_dash_arrays_are_one_array_in_the_scene() {
    let dash = vec!["2"; 1000].join(" ");
    let lines = "<line x1='0' y1='1' x2='9' y2='1'/>".repeat(500);
    let text = svg(
        10,
        10,
        &format!("<g stroke='black' stroke-dasharray='{dash}'>{lines}</g>"),
    );
    let budget = Budget::new(DEFAULT_MAX_MEMORY);
    let doc = parse_with(&text, &budget).unwrap();
    let shapes = doc.scene.shapes();
    assert_eq!(shapes.len(), 500);
    let dashes = |i: usize| match &shapes[i].style {
        Style::Stroke(s) => s.dashes.clone(),
        _ => panic!("not a stroke"),
    };
    assert_eq!(dashes(0).len(), 1000);
    assert!((1..500).all(|i| std::sync::Arc::ptr_eq(&dashes(0), &dashes(i))));
    // The document keeps one array of 8 kB, not 500 of them.
    assert!(budget.used() < 1 << 20, "{} charged", budget.used());
}

// ---------------------------------------------------------------------------------------
// `use` instances.

/// `levels` levels of ten `use` each, shifted off the canvas, over a path of `segments`.
fn use_bomb(segments: usize, levels: usize) -> String {
    let d: String = (1..segments).map(|i| format!(" L{i} {}", i % 7)).collect();
    let mut defs = format!("<path id='u0' d='M0 0{d}Z'/>");
    for i in 1..=levels {
        let uses: String = (0..10)
            .map(|j| format!("<use href='#u{}' x='{}'/>", i - 1, 1000 + j))
            .collect();
        defs.push_str(&format!("<g id='u{i}'>{uses}</g>"));
    }
    svg(
        10,
        10,
        &format!("<defs>{defs}</defs><use href='#u{levels}'/>{HALF}"),
    )
}

#[test]
fn use_instances_share_their_geometry() {
    // 10⁵ off-canvas instances of a 2,000-segment path (16 kB of text): 11 GB when every
    // instance copied the path.
    let o = render("use-bomb", &use_bomb(2000, 5), &[]);
    assert_alpha(&o, left_half, 0.0, "use bomb");
}

#[test]
fn use_instances_are_charged_per_item() {
    // The same document under 16 MiB: 10⁵ scene items do not fit (whichever allocation
    // comes last is the one refused).
    let text = use_bomb(2000, 5);
    let o = render("use-bomb-small", &text, &["--max-memory", "16MiB"]);
    o.over_memory_budget("needs", "use bomb in 16 MiB");
    let refused = parse_with(&text, &Budget::new(16 << 20));
    assert!(matches!(refused, Err(Error::Budget(_))), "{refused:?}");
}

#[test]
fn use_instances_are_one_path_in_the_scene() {
    let budget = Budget::new(DEFAULT_MAX_MEMORY);
    let doc = parse_with(&use_bomb(100, 3), &budget).unwrap();
    let shapes = doc.scene.shapes();
    assert_eq!(shapes.len(), 1001);
    let first = &shapes[0].path;
    assert!(shapes[..1000]
        .iter()
        .all(|s| s.path.shares_elements_with(first)));
    // A thousand items of a few hundred bytes, and one path of 100 elements.
    assert!(budget.used() < 1 << 20, "{} charged", budget.used());
}

// ---------------------------------------------------------------------------------------
// Path data.

/// A path of `n` line segments zig-zagging below a 100 × 100 canvas, plus a visible square.
fn long_path(n: usize) -> String {
    let mut d = String::with_capacity(12 * n);
    d.push_str("M0 200");
    for i in 0..n {
        d.push_str(&format!(" L{}.5 {}", i % 100, 200 + (i * 7) % 100));
    }
    svg(
        100,
        100,
        &format!("<path d='{d}Z'/><rect width='5' height='10'/>"),
    )
}

#[test]
fn path_of_a_million_segments_renders() {
    let o = render("path-1e6", &long_path(1_000_000), &[]);
    assert_alpha(
        &o,
        |x, y| if x < 5 && y < 10 { 1.0 } else { 0.0 },
        0.0,
        "10⁶ segments",
    );
}

#[test]
fn path_data_over_the_budget_is_refused() {
    let o = render(
        "path-1e6-small",
        &long_path(1_000_000),
        &["--max-memory", "16MiB"],
    );
    o.over_memory_budget("path data needs", "10⁶ segments in 16 MiB");
}

#[test]
fn points_over_the_budget_are_refused() {
    let points: String = (0..1_000_000)
        .map(|i| format!("{} {} ", i % 10, i % 7))
        .collect();
    let text = svg(10, 10, &format!("<polygon points='{points}'/>"));
    render("points-small", &text, &["--max-memory", "16MiB"])
        .over_memory_budget("points", "10⁶ points in 16 MiB");
}

#[test]
fn path_data_keeps_56_bytes_a_segment() {
    let budget = Budget::new(DEFAULT_MAX_MEMORY);
    let doc = parse_with(&long_path(100_000), &budget).unwrap();
    let elements: usize = doc
        .scene
        .shapes()
        .iter()
        .map(|s| s.path.elements().len())
        .sum();
    assert!(elements > 100_000);
    let per_element = budget.used() as f64 / elements as f64;
    assert!(
        (56.0..64.0).contains(&per_element),
        "{per_element} bytes charged per element"
    );
}

// ---------------------------------------------------------------------------------------
// Dashes finer than the tolerance.

/// Alpha of `body` on a `w` × `h` canvas, rendered.
fn alpha_of(test: &str, w: u32, h: u32, body: &str) -> Vec<f32> {
    render(test, &svg(w, h, body), &[]).alpha(test).2
}

/// Each pixel of `dashed` is `fraction` of `solid`'s, within `tol`.
fn assert_fraction(dashed: &[f32], solid: &[f32], fraction: f64, tol: f64, what: &str) {
    assert!(solid.iter().any(|&v| v > 0.5), "{what}: nothing drawn");
    for (i, (&d, &s)) in dashed.iter().zip(solid).enumerate() {
        let want = fraction * s as f64;
        assert!(
            (d as f64 - want).abs() <= tol,
            "{what}: pixel {i} is {d}, expected {fraction} × {s}"
        );
    }
}

// A pattern of period p drawn at its mean coverage differs from the dashed stroke by at
// most p/4 pixel in any pixel (straight stroke, box filter): below 1e-8 here, so the bound
// checked is f32 rounding.
const MEAN_TOL: f64 = 1e-6;

#[test]
fn dashes_of_1e_9_on_a_line_draw_half_its_coverage() {
    let line = "<line x1='0' y1='5' x2='100' y2='5' stroke='black' stroke-width='2'";
    let solid = alpha_of("line-solid", 100, 10, &format!("{line}/>"));
    let dashed = alpha_of(
        "line-dashed",
        100,
        10,
        &format!("{line} stroke-dasharray='1e-9'/>"),
    );
    assert_fraction(&dashed, &solid, 0.5, MEAN_TOL, "1e-9 dashes");
    // Rows 4 and 5 are covered by the solid line, so the dashed one is ½ there.
    assert!(dashed[4 * 100..6 * 100]
        .iter()
        .all(|&a| (a - 0.5).abs() <= 1e-6));
}

#[test]
fn dashes_of_1e_6_on_a_circle_draw_their_duty_cycle() {
    let circle = "<circle cx='50' cy='50' r='40' fill='none' stroke='black' stroke-width='4'";
    let solid = alpha_of("circle-solid", 100, 100, &format!("{circle}/>"));
    for (pattern, fraction) in [
        ("1e-6", 0.5),
        ("1e-6 3e-6", 0.25),
        ("3e-7 1e-7 1e-7 1e-7", 2.0 / 3.0),
    ] {
        let dashed = alpha_of(
            "circle-dashed",
            100,
            100,
            &format!("{circle} stroke-dasharray='{pattern}'/>"),
        );
        assert_fraction(&dashed, &solid, fraction, MEAN_TOL, pattern);
    }
}

#[test]
fn fine_dashes_with_caps_close_their_gaps() {
    // Square and round caps of a 2 px pen close gaps of 3e-9: the stroke is solid.
    for cap in ["square", "round"] {
        let line = format!(
            "<line x1='10' y1='5' x2='90' y2='5' stroke='black' stroke-width='2' \
             stroke-linecap='{cap}'"
        );
        let solid = alpha_of("caps-solid", 100, 10, &format!("{line}/>"));
        let dashed = alpha_of(
            "caps-dashed",
            100,
            10,
            &format!("{line} stroke-dasharray='1e-9 3e-9'/>"),
        );
        assert_fraction(&dashed, &solid, 1.0, MEAN_TOL, cap);
    }
}

#[test]
fn dashes_above_the_tolerance_are_made_and_counted() {
    // 10⁻³ px dashes: 5·10⁴ of them on a 100 px line, made one by one; each pixel holds
    // 500 of them, so its coverage is half the solid line's (to the dashes cut at pixel
    // edges: none, the pattern divides the pixel).
    let line = "<line x1='0' y1='5' x2='100' y2='5' stroke='black' stroke-width='2' \
                stroke-dasharray='1e-3'/>";
    let o = render("dashes-made", &svg(100, 10, line), &[]);
    assert_alpha(
        &o,
        |_, y| if y == 4 || y == 5 { 0.5 } else { 0.0 },
        1e-4,
        "10⁻³ dashes",
    );
    // Under 16 MiB the 5·10⁴ dashes do not fit.
    let o = render(
        "dashes-made-small",
        &svg(100, 10, line),
        &["--max-memory", "16MiB"],
    );
    o.over_memory_budget("dashes of a <line> stroke", "10⁻³ dashes in 16 MiB");
}

// ---------------------------------------------------------------------------------------
// Nesting.

#[test]
fn deep_nesting_is_charged_per_level() {
    // 100,000 nested groups: rendered under the default budget, refused under 8 MiB.
    let body = format!("{}{HALF}{}", "<g>".repeat(100_000), "</g>".repeat(100_000));
    let text = svg(10, 10, &body);
    let o = render("nesting", &text, &[]);
    assert_alpha(&o, left_half, 0.0, "100,000 groups");
    let o = render("nesting-small", &text, &["--max-memory", "8MiB"]);
    o.over_memory_budget("needs", "100,000 groups in 8 MiB");
}

#[test]
fn entities_nested_past_the_parsers_depth_are_refused_cleanly() {
    // Eleven levels: roxmltree's loop detector refuses it, as malformed XML.
    let mut dtd = String::from("<!ENTITY e0 'x'>");
    for i in 1..=11 {
        dtd.push_str(&format!("<!ENTITY e{i} '&e{};'>", i - 1));
    }
    let text = format!(
        "<!DOCTYPE svg [{dtd}]><svg xmlns='http://www.w3.org/2000/svg' width='10' \
         height='10'><title>&e11;</title></svg>"
    );
    let o = render("entity-depth", &text, &[]);
    assert!(o
        .refused("entity depth")
        .starts_with("error: invalid SVG: malformed XML"));
}

#[test]
fn dashes_whose_caps_close_the_gaps_are_merged() {
    // 2·10⁴ dashes of 2·10⁻³ px whose 2 px caps overlap 500 deep: made one by one they took
    // minutes (round caps); merged, the square-capped stroke is the solid line exactly and
    // the round-capped one within the flattening tolerance (slivers of g³/(3w) per gap).
    for (cap, tol) in [("square", 1e-6), ("round", 1e-3)] {
        let line = format!(
            "<line x1='10' y1='5' x2='90.001' y2='5' stroke='black' stroke-width='2' \
             stroke-linecap='{cap}'"
        );
        let solid = alpha_of("merged-solid", 100, 10, &format!("{line}/>"));
        let dashed = alpha_of(
            "merged-dashed",
            100,
            10,
            &format!("{line} stroke-dasharray='2e-3'/>"),
        );
        assert_fraction(&dashed, &solid, 1.0, tol, cap);
    }
    // Only the gaps the caps close are merged: with square caps of 1 px, `3 .5 3 4` draws
    // what `6.5 4` draws.
    let line = "<line x1='0.3' y1='5.5' x2='99.6' y2='5.5' stroke='black' stroke-linecap='square'";
    let merged = alpha_of(
        "merged-partly",
        100,
        10,
        &format!("{line} stroke-dasharray='3 .5 3 4'/>"),
    );
    let single = alpha_of(
        "merged-single",
        100,
        10,
        &format!("{line} stroke-dasharray='6.5 4'/>"),
    );
    assert_fraction(&merged, &single, 1.0, 1e-6, "partly merged");
}

#[test]
fn one_dash_array_rule_for_many_elements_is_read_once() {
    // A style sheet rule with a 10⁵-entry array over 10,000 lines: one array, not 10,000
    // (which would be 8 GB); and the same for a presentation attribute on each `use` of one
    // line.
    let dash = vec!["1"; 100_000].join(" ");
    let lines = "<line x1='0' y1='1' x2='9' y2='1'/>".repeat(10_000);
    let text = svg(
        10,
        10,
        &format!("<style>line{{stroke:black;stroke-dasharray:{dash}}}</style>{lines}"),
    );
    let budget = Budget::new(DEFAULT_MAX_MEMORY);
    let doc = parse_with(&text, &budget).unwrap();
    let shapes = doc.scene.shapes();
    assert_eq!(shapes.len(), 10_000);
    let dashes = |i: usize| match &shapes[i].style {
        Style::Stroke(s) => s.dashes.clone(),
        _ => panic!("not a stroke"),
    };
    assert_eq!(dashes(0).len(), 100_000);
    assert!((1..10_000).all(|i| std::sync::Arc::ptr_eq(&dashes(0), &dashes(i))));
    assert!(budget.used() < 16 << 20, "{} charged", budget.used());
    let o = render("css-dash-rule", &text, &[]);
    // Rows 0 and 1 are half covered by each line where a dash is (even columns): 10,000 of
    // them composite to 1.
    assert_alpha(
        &o,
        |x, y| if y < 2 && x % 2 == 0 { 1.0 } else { 0.0 },
        1e-6,
        "dash rule",
    );
}

#[test]
fn entity_declarations_are_read_as_the_parser_reads_them() {
    // A DTD with an external id, a comment holding a declaration, a processing instruction,
    // an ATTLIST, a parameter entity and a second declaration of the same name (the first
    // wins): the large entity is counted all the same. 100 references × 100 kB = 10 MB.
    let big = "y".repeat(100_000);
    let text = format!(
        "<!DOCTYPE svg PUBLIC '-//W3C//DTD SVG 1.1//EN' \
         'http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd' [ <!-- <!ENTITY big 'x'> --> \
         <?pi data?> <!ATTLIST svg x CDATA #IMPLIED> <!ENTITY % p 'q'> \
         <!ENTITY big '{big}'> <!ENTITY big 'small'> ]><svg \
         xmlns='http://www.w3.org/2000/svg' width='10' height='10'><title>{}</title></svg>",
        "&big;".repeat(100)
    );
    let refused = parse_with(&text, &Budget::new(8 << 20));
    assert!(matches!(refused, Err(Error::Budget(_))), "{refused:?}");
    let doc = parse_with(&text, &Budget::new(64 << 20)).unwrap();
    assert!(doc.scene.shapes().is_empty());
}

// ---------------------------------------------------------------------------------------
// The render's budget: what flattening and layers take is charged too.

/// `n` arcs pairs drawing circles of radius 4000 px on an 8192² canvas in one path: 40 bytes
/// each in the file, about 4,500 segments each once flattened at 1/1024 px.
fn flattening_bomb(n: usize) -> String {
    let d: String = (0..n)
        .map(|i| {
            format!(
                "M{} 4096a4000 4000 0 1 0 8000 0a4000 4000 0 1 0 -8000 0",
                96 + i % 7
            )
        })
        .collect();
    svg(8192, 8192, &format!("<path fill-rule='evenodd' d='{d}'/>"))
}

#[test]
fn flattening_a_small_file_into_billions_of_bytes_is_refused() {
    // 2.7 MB of path data, 2.2·10⁸ segments (7 GB) once flattened: the reader's budget
    // passes it, the render's refuses it.
    let o = render("flattening-bomb", &flattening_bomb(50_000), &[]);
    o.over_memory_budget("the flattened segments", "50,000 large circles");
}

#[test]
fn nested_group_layers_on_a_large_canvas_fit_the_budget() {
    // 20 nested opacity groups around a small square on an 8192² canvas: canvas-sized
    // layers would take 20 GiB; layers of the bands the square lies in take 40 MiB.
    let mut body = String::from("<rect x='8' y='8' width='16' height='16'/>");
    for _ in 0..20 {
        body = format!("<g opacity='0.5'>{body}</g>");
    }
    let text = svg(8192, 8192, &body);
    let dir = run::scratch("hostile-reader", "nested-layers-8192");
    let input = dir.join("in.svg");
    std::fs::write(&input, text).unwrap();
    // PNG keeps the output small; the square's value is checked at a lower zoom below.
    let out = dir.join("out.png");
    let r = run::render(&input, &out, &[]);
    assert!(!r.timed_out, "killed after {:?}", r.elapsed);
    assert_eq!(r.status, Some(0), "stderr: {}", r.stderr);
    assert!(out.exists());
    let o = render("nested-layers-small", &svg(64, 64, &body), &[]);
    let want = 0.5f64.powi(20);
    assert_alpha(
        &o,
        |x, y| {
            if (8..24).contains(&x) && (8..24).contains(&y) {
                want
            } else {
                0.0
            }
        },
        1e-9,
        "20 nested groups of opacity ½",
    );
}
