//! Hostile files through the command line: inputs that are not regular files or are too
//! large, outputs that are the input, planted symlinks, existing outputs that a failed
//! render must leave alone, SIGINT/SIGTERM in the middle of a render, and a report with one
//! broken input.
//!
//! Every refusal is checked the same way ([`assert_refused`]): the run did not hang (the
//! run's time limit would have killed it), exit status 1, exactly one stderr line and it
//! starts `error:`, and the folder holds exactly what it held before, byte for byte: no
//! output, no temporary, pre-existing files unchanged.

use crate::support::run::{self, Run};

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A small valid input: a 16 × 16 canvas with a square.
const SQUARE: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" width="16" height="16"><rect x="2" y="2" width="8" height="8"/></svg>"#;

/// Bytes of a file that must survive a run untouched.
const PRECIOUS: &[u8] = b"precious bytes that must survive a failed run\n";

fn dir(test: &str) -> run::Scratch {
    run::scratch("hostile-files", test)
}

/// What one folder entry is, to compare a folder before and after a run.
#[derive(Debug, PartialEq)]
enum Entry {
    File(Vec<u8>),
    /// Over 1 MiB (the sparse inputs): its size and modification time, not read.
    Large(u64, std::time::SystemTime),
    Link(PathBuf),
    Dir,
    /// FIFO, socket or device: never opened here.
    Special,
}

/// Every entry of `dir` (not descending), by name.
fn snapshot(dir: &Path) -> BTreeMap<String, Entry> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let kind = e.file_type().unwrap();
            let entry = if kind.is_symlink() {
                Entry::Link(std::fs::read_link(e.path()).unwrap())
            } else if kind.is_file() {
                let meta = e.metadata().unwrap();
                if meta.len() > 1 << 20 {
                    Entry::Large(meta.len(), meta.modified().unwrap())
                } else {
                    Entry::File(std::fs::read(e.path()).unwrap())
                }
            } else if kind.is_dir() {
                Entry::Dir
            } else {
                Entry::Special
            };
            (e.file_name().to_string_lossy().into_owned(), entry)
        })
        .collect()
}

/// Check a refusal (see the module docs); `before` is [`snapshot`] of `dir` before the run.
/// Returns the error line.
fn assert_refused(r: &Run, dir: &Path, before: &BTreeMap<String, Entry>, what: &str) -> String {
    let stderr = r.stderr.trim_end();
    assert!(!r.timed_out, "{what}: hang, killed after {:?}", r.elapsed);
    assert_eq!(r.status, Some(1), "{what}: exit status; stderr {stderr:?}");
    let lines = r.stderr_lines();
    assert_eq!(lines.len(), 1, "{what}: one stderr line, got {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{what}: {stderr:?}");
    assert!(
        !lines[0].contains("internal error"),
        "{what}: a panic: {stderr}"
    );
    let after = snapshot(dir);
    assert_eq!(
        after.keys().collect::<Vec<_>>(),
        before.keys().collect::<Vec<_>>(),
        "{what}: files appeared or vanished (output or temporary left behind?)"
    );
    for (name, entry) in before {
        assert!(after[name] == *entry, "{what}: {name} changed");
    }
    lines[0].to_string()
}

/// Render `input` to `dir/out.npy` (with `extra`) and check that it is refused; the error line.
fn refused_render(dir: &Path, input: &Path, extra: &[&str], what: &str) -> String {
    let before = snapshot(dir);
    let r = run::render(input, &dir.join("out.npy"), extra);
    assert_refused(&r, dir, &before, what)
}

/// A render that must succeed: status 0, no stderr, a valid `.npy` of 16 × 16.
fn assert_rendered(r: &Run, output: &Path, what: &str) {
    assert_eq!(r.status, Some(0), "{what}: stderr {:?}", r.stderr);
    assert!(r.stderr.is_empty(), "{what}: stderr {:?}", r.stderr);
    let (shape, _) = run::read_npy(output).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(shape, [16, 16, 4], "{what}");
}

#[cfg(unix)]
fn symlink(target: impl AsRef<Path>, link: impl AsRef<Path>) {
    std::os::unix::fs::symlink(target, link).unwrap();
}

#[cfg(unix)]
fn mkfifo(path: &Path) {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes()).unwrap();
    // SAFETY: `c` is a NUL-terminated path that lives across the call.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "mkfifo");
}

// ---------------------------------------------------------------------------------------
// Inputs that are not regular files.

#[cfg(unix)]
#[test]
fn devices_are_refused() {
    let d = dir("devices");
    std::fs::write(d.join("out.npy"), PRECIOUS).unwrap();
    for dev in ["/dev/zero", "/dev/urandom", "/dev/null", "/dev/full"] {
        if !Path::new(dev).exists() {
            continue;
        }
        let e = refused_render(&d, Path::new(dev), &[], dev);
        assert!(
            e.contains(dev) && e.contains("not a regular file (a character device)"),
            "{dev}: {e}"
        );
    }
    // Standard input is /dev/null for the run: a device through /proc's symlinks.
    let e = refused_render(&d, Path::new("/dev/stdin"), &[], "/dev/stdin");
    assert!(e.contains("not a regular file"), "/dev/stdin: {e}");
}

#[cfg(unix)]
#[test]
fn symlinks_to_devices_are_refused() {
    let d = dir("device-links");
    symlink("/dev/zero", d.join("zero.svg"));
    symlink("/dev/urandom", d.join("random.svg"));
    symlink(d.join("zero.svg"), d.join("chain.svg"));
    for name in ["zero.svg", "random.svg", "chain.svg"] {
        let e = refused_render(&d, &d.join(name), &[], name);
        assert!(e.contains("a character device"), "{name}: {e}");
    }
    // The same through a small cap: still the file kind, not its size, is the error.
    let e = refused_render(&d, &d.join("zero.svg"), &["--max-input", "1KiB"], "capped");
    assert!(e.contains("a character device"), "capped: {e}");
}

#[cfg(unix)]
#[test]
fn fifos_are_refused_without_blocking() {
    let d = dir("fifos");
    mkfifo(&d.join("pipe.svg"));
    symlink(d.join("pipe.svg"), d.join("link.svg"));
    std::fs::write(d.join("out.npy"), PRECIOUS).unwrap();
    for name in ["pipe.svg", "link.svg"] {
        // Nobody ever writes to it: a reader that opened it blocking would wait forever.
        let e = refused_render(&d, &d.join(name), &[], name);
        assert!(e.contains("not a regular file (a FIFO)"), "{name}: {e}");
    }
}

#[test]
fn directories_are_refused() {
    let d = dir("directories");
    std::fs::create_dir(d.join("sub.svg")).unwrap();
    for (what, input) in [
        ("folder named .svg", d.join("sub.svg")),
        ("the scratch folder", d.to_path_buf()),
        ("dot", d.join(".")),
        ("root", PathBuf::from("/")),
    ] {
        let e = refused_render(&d, &input, &[], what);
        assert!(
            e.contains("not a regular file (a directory)"),
            "{what}: {e}"
        );
    }
    #[cfg(unix)]
    {
        symlink(d.join("sub.svg"), d.join("link.svg"));
        let e = refused_render(&d, &d.join("link.svg"), &[], "symlink to a folder");
        assert!(e.contains("a directory"), "{e}");
    }
}

#[cfg(unix)]
#[test]
fn sockets_are_refused() {
    let d = dir("sockets");
    let _listener = std::os::unix::net::UnixListener::bind(d.join("sock.svg")).unwrap();
    symlink(d.join("sock.svg"), d.join("link.svg"));
    for name in ["sock.svg", "link.svg"] {
        let e = refused_render(&d, &d.join(name), &[], name);
        assert!(e.contains("not a regular file (a socket)"), "{name}: {e}");
    }
}

// ---------------------------------------------------------------------------------------
// Inputs over the size cap.

/// `SQUARE` padded with spaces to exactly `len` bytes.
fn padded_square(len: usize) -> String {
    let mut s = String::from(SQUARE);
    s.push('\n');
    assert!(s.len() <= len);
    s.extend(std::iter::repeat_n(' ', len - s.len()));
    s
}

#[test]
fn files_over_the_cap_are_refused() {
    let d = dir("over-cap");
    let input = d.join("in.svg");
    std::fs::write(&input, padded_square(2000)).unwrap();
    for (cap, shown) in [
        ("1000", "1000 bytes"),
        ("1e3", "1000 bytes"),
        ("1KiB", "1 KiB"),
        ("1kB", "1000 bytes"),
        ("1999", "2.0 KiB (1999 bytes)"),
    ] {
        let what = format!("--max-input {cap}");
        let e = refused_render(&d, &input, &["--max-input", cap], &what);
        let want = format!(
            "in.svg: 2.0 KiB (2000 bytes) is over the input limit of {shown} (--max-input)"
        );
        assert!(e.ends_with(&want), "{what}: {e}");
    }
    // At the cap exactly, the file is read and rendered.
    let out = d.join("out.npy");
    let r = run::render(&input, &out, &["--max-input", "2000"]);
    assert_rendered(&r, &out, "at the cap");
}

#[test]
fn huge_sparse_files_are_refused_before_reading() {
    // Sparse: they take no disk, and reading them would take hundreds of MiB of memory.
    let d = dir("sparse");
    std::fs::write(d.join("out.npy"), PRECIOUS).unwrap();
    let file = std::fs::File::create(d.join("big.svg")).unwrap();
    file.set_len(300 << 20).unwrap();
    drop(file);
    let e = refused_render(&d, &d.join("big.svg"), &[], "300 MiB, default cap");
    assert!(
        e.ends_with("big.svg: 300 MiB is over the input limit of 256 MiB (--max-input)"),
        "{e}"
    );
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(d.join("big.svg"))
        .unwrap();
    file.set_len(3 << 30).unwrap();
    drop(file);
    let e = refused_render(&d, &d.join("big.svg"), &["--max-input", "2GiB"], "3 GiB");
    assert!(
        e.ends_with("3 GiB is over the input limit of 2 GiB (--max-input)"),
        "{e}"
    );
}

#[test]
fn bad_input_limits_are_usage_errors() {
    let d = dir("bad-limits");
    let input = d.join("in.svg");
    std::fs::write(&input, SQUARE).unwrap();
    for cap in ["0", "-1", "abc", "1.5", "12 apples", "1e30", "NaN"] {
        let before = snapshot(&d);
        let arg = format!("--max-input={cap}");
        let r = run::render(&input, &d.join("out.npy"), &[&arg]);
        assert_eq!(r.status, Some(2), "--max-input {cap}: {:?}", r.stderr);
        assert!(r.stderr.contains("--max-input"), "{cap}: {:?}", r.stderr);
        assert_eq!(snapshot(&d), before, "--max-input {cap}");
    }
}

#[test]
fn help_states_the_input_limit() {
    for sub in ["render", "report"] {
        let args: Vec<OsString> = vec![sub.into(), "--help".into()];
        let r = run::run(&args, &[], Duration::from_secs(60));
        assert_eq!(r.status, Some(0), "{sub} --help");
        assert!(
            r.stdout.contains("--max-input <BYTES>") && r.stdout.contains("[default: 256MiB]"),
            "{sub} --help: {}",
            r.stdout
        );
    }
}

// ---------------------------------------------------------------------------------------
// Outputs that are the input.

#[test]
fn output_that_is_the_input_is_refused() {
    let d = dir("output-is-input");
    // An SVG under a name the output check accepts, so that only the sameness refuses it.
    let input = d.join("in.npy");
    std::fs::write(&input, SQUARE).unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    let mut cases: Vec<(&str, PathBuf, PathBuf)> = vec![
        ("plain", input.clone(), input.clone()),
        ("via ./", input.clone(), d.join(".").join("in.npy")),
        ("via sub/..", d.join("sub/../in.npy"), input.clone()),
    ];
    #[cfg(unix)]
    {
        symlink("in.npy", d.join("link.npy"));
        std::fs::hard_link(&input, d.join("hard.npy")).unwrap();
        symlink("link.npy", d.join("chain.png"));
        cases.push(("output a symlink to it", input.clone(), d.join("link.npy")));
        cases.push(("input a symlink to it", d.join("link.npy"), input.clone()));
        cases.push(("a hard link", input.clone(), d.join("hard.npy")));
        cases.push(("a chain of symlinks", input.clone(), d.join("chain.png")));
    }
    for (what, input, output) in cases {
        let before = snapshot(&d);
        let r = run::render(&input, &output, &[]);
        let e = assert_refused(&r, &d, &before, what);
        assert!(e.contains("the output is the input file"), "{what}: {e}");
    }
    assert_eq!(std::fs::read(&input).unwrap(), SQUARE.as_bytes());
}

// ---------------------------------------------------------------------------------------
// Planted symlinks and existing outputs.

/// The next process ids the system will hand out, roughly: those after a process started now.
#[cfg(unix)]
fn upcoming_pids(n: u32) -> std::ops::Range<u32> {
    let pid = std::process::Command::new("true")
        .spawn()
        .and_then(|mut c| c.wait().map(|_| c.id()))
        .unwrap();
    pid + 1..pid + 1 + n
}

#[cfg(unix)]
#[test]
fn planted_symlinks_are_not_followed() {
    let d = dir("planted");
    let elsewhere = dir("planted-victim");
    let victim = elsewhere.join("victim");
    std::fs::write(&victim, PRECIOUS).unwrap();
    let input = d.join("in.svg");
    std::fs::write(&input, SQUARE).unwrap();
    // Symlinks under the temporary names older versions used (`.NAME.PID.tmp`), for the
    // next process ids: had the run created one of them, it would have written the victim.
    for pid in upcoming_pids(2000) {
        symlink(&victim, d.join(format!(".out.npy.{pid}.tmp")));
    }
    symlink(&victim, d.join(".out.npy.prefilter-.tmp"));
    let planted = snapshot(&d);
    let out = d.join("out.npy");

    // A failed render leaves every planted link as it was.
    std::fs::write(d.join("bad.svg"), "<svg").unwrap();
    let before = snapshot(&d);
    let r = run::render(&d.join("bad.svg"), &out, &[]);
    assert_refused(&r, &d, &before, "failed render among planted links");

    // A good render writes a new regular file and touches no link.
    let r = run::render(&input, &out, &[]);
    assert_rendered(&r, &out, "render among planted links");
    assert!(std::fs::symlink_metadata(&out).unwrap().is_file());
    let mut after = snapshot(&d);
    after.remove("out.npy");
    after.remove("bad.svg");
    assert_eq!(
        after, planted,
        "planted links changed, or a temporary was left"
    );
    assert_eq!(std::fs::read(&victim).unwrap(), PRECIOUS, "victim written");

    // A symlink at the output's own name is replaced by the new file, not written through.
    std::fs::remove_file(&out).unwrap();
    symlink(&victim, &out);
    let r = run::render(&input, &out, &[]);
    assert_rendered(&r, &out, "output name planted as a symlink");
    assert!(std::fs::symlink_metadata(&out).unwrap().is_file());
    assert_eq!(std::fs::read(&victim).unwrap(), PRECIOUS, "victim written");
}

#[test]
fn failed_render_leaves_the_existing_output_untouched() {
    let d = dir("existing-output");
    std::fs::write(d.join("out.npy"), PRECIOUS).unwrap();
    std::fs::write(d.join("out.png"), PRECIOUS).unwrap();
    std::fs::write(
        d.join("malformed.svg"),
        "<svg xmlns='http://www.w3.org/2000/svg'><rect",
    )
    .unwrap();
    std::fs::write(
        d.join("huge-canvas.svg"),
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100000" height="100000"/>"#,
    )
    .unwrap();
    std::fs::write(d.join("good.svg"), SQUARE).unwrap();
    std::fs::write(d.join("big.svg"), padded_square(5000)).unwrap();
    let cases: Vec<(&str, PathBuf, Vec<&str>)> = vec![
        ("malformed", d.join("malformed.svg"), vec![]),
        ("canvas over the limit", d.join("huge-canvas.svg"), vec![]),
        ("missing input", d.join("missing.svg"), vec![]),
        (
            "over the cap",
            d.join("big.svg"),
            vec!["--max-input", "4KiB"],
        ),
        (
            "unknown method",
            d.join("good.svg"),
            vec!["--method", "magic"],
        ),
        (
            "width over the limit",
            d.join("good.svg"),
            vec!["--width", "4000000"],
        ),
        ("directory", d.to_path_buf(), vec![]),
    ];
    for (what, input, extra) in cases {
        for out in ["out.npy", "out.png"] {
            let before = snapshot(&d);
            let r = run::render(&input, &d.join(out), &extra);
            assert_refused(&r, &d, &before, &format!("{what} → {out}"));
        }
    }
}

#[test]
fn output_that_cannot_be_written_is_refused_before_rendering() {
    let d = dir("unwritable");
    std::fs::write(d.join("in.svg"), SQUARE).unwrap();
    std::fs::create_dir(d.join("taken.npy")).unwrap();
    for (what, out) in [
        ("output is a folder", d.join("taken.npy")),
        ("folder missing", d.join("no/such/folder/out.npy")),
    ] {
        let before = snapshot(&d);
        let r = run::render(&d.join("in.svg"), &out, &[]);
        assert_refused(&r, &d, &before, what);
    }
}

// ---------------------------------------------------------------------------------------
// Interrupted renders.

/// A render that takes many seconds: 256² lanczos3-weighted samples per pixel, 2048² pixels.
const SLOW: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" width="2048" height="2048"><circle cx="1024" cy="1024" r="900"/></svg>"#;

/// Start a slow render into `dir/out.npy`, wait until its temporary exists (the render is
/// then under way), send `signal`, and return how the run ended.
#[cfg(unix)]
fn interrupt_render(dir: &Path, signal: libc::c_int) -> Run {
    let input = dir.join("slow.svg");
    std::fs::write(&input, SLOW).unwrap();
    let args: Vec<OsString> = vec![
        "render".into(),
        input.into(),
        "-o".into(),
        dir.join("out.npy").into(),
        "--method".into(),
        "supersample:256:lanczos3".into(),
    ];
    let mut running = run::spawn(&args, &[]);
    // Waiting, not timing: the run's own limit (60 s) ends it should it never get there.
    let started = std::time::Instant::now();
    while run::temporaries(dir).is_empty()
        && !running.has_ended()
        && started.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        !run::temporaries(dir).is_empty(),
        "the render never created its temporary"
    );
    // Into the rendering proper, past reading and parsing.
    std::thread::sleep(Duration::from_millis(300));
    let pid = libc::pid_t::try_from(running.id()).unwrap();
    // SAFETY: plain system call on our own child's id, which is not yet reaped.
    assert_eq!(unsafe { libc::kill(pid, signal) }, 0, "kill");
    running.wait(Duration::from_secs(60))
}

#[cfg(unix)]
#[test]
fn interrupted_render_leaves_no_temporary() {
    for (name, signal) in [("SIGTERM", libc::SIGTERM), ("SIGINT", libc::SIGINT)] {
        for existing in [false, true] {
            let what = format!("{name}, existing output {existing}");
            let d = dir(&format!("interrupt-{name}-{existing}"));
            std::fs::write(d.join("slow.svg"), SLOW).unwrap();
            if existing {
                std::fs::write(d.join("out.npy"), PRECIOUS).unwrap();
            }
            let before = snapshot(&d);
            let r = interrupt_render(&d, signal);
            let e = assert_refused(&r, &d, &before, &what);
            assert_eq!(
                e,
                format!("error: interrupted by {name}; unfinished output removed"),
                "{what}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Report with a broken input.

/// Fields of one CSV line (quoted fields as the report writes them).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            (c, _) => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

/// The rows of a report.csv, each by column name.
fn read_csv(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap());
    lines
        .map(|l| {
            let f = csv_fields(l);
            assert_eq!(f.len(), header.len(), "ragged row {l:?}");
            header.iter().cloned().zip(f).collect()
        })
        .collect()
}

/// `report INPUTS… --methods exact,point --runs RUNS --width 32 -o OUT EXTRA…`
fn report_args(inputs: &[&Path], out: &Path, runs: &str, extra: &[&str]) -> Vec<OsString> {
    let mut args: Vec<OsString> = vec!["report".into()];
    args.extend(inputs.iter().map(|p| p.as_os_str().to_owned()));
    for a in [
        "--methods",
        "exact,point",
        "--runs",
        runs,
        "--width",
        "32",
        "-o",
    ] {
        args.push(a.into());
    }
    args.push(out.into());
    args.extend(extra.iter().map(OsString::from));
    args
}

#[test]
fn report_with_a_broken_input_measures_the_others() {
    let d = dir("report");
    let good = d.join("good.svg");
    std::fs::write(&good, SQUARE).unwrap();
    std::fs::write(d.join("malformed.svg"), "<svg").unwrap();
    std::fs::write(d.join("big.svg"), padded_square(3000)).unwrap();
    std::fs::create_dir(d.join("folder.svg")).unwrap();
    let mut broken: Vec<(&str, PathBuf, Vec<&str>)> = vec![
        ("missing", d.join("missing.svg"), vec![]),
        ("malformed", d.join("malformed.svg"), vec![]),
        ("big", d.join("big.svg"), vec!["--max-input", "2KiB"]),
        ("folder", d.join("folder.svg"), vec![]),
    ];
    #[cfg(unix)]
    {
        symlink("/dev/zero", d.join("zero.svg"));
        mkfifo(&d.join("fifo.svg"));
        broken.push(("zero", d.join("zero.svg"), vec![]));
        broken.push(("fifo", d.join("fifo.svg"), vec![]));
    }
    for (stem, bad, extra) in &broken {
        for bad_first in [true, false] {
            let what = format!("{stem}, broken first: {bad_first}");
            let out = d.join(format!("out-{stem}-{bad_first}"));
            let inputs: [&Path; 2] = if bad_first {
                [bad, &good]
            } else {
                [&good, bad]
            };
            let r = run::run(
                &report_args(&inputs, &out, "1", extra),
                &[],
                Duration::from_secs(60),
            );
            assert!(!r.timed_out, "{what}: hang");
            assert_eq!(r.status, Some(1), "{what}: stderr {:?}", r.stderr);
            let lines = r.stderr_lines();
            assert_eq!(lines.len(), 1, "{what}: {:?}", r.stderr);
            assert!(
                lines[0].starts_with(&format!("error: {stem}: ")),
                "{what}: {}",
                lines[0]
            );
            assert!(
                run::temporaries(&out).is_empty(),
                "{what}: temporaries left"
            );
            let rows = read_csv(&out.join("report.csv"));
            let (bad_rows, good_rows): (Vec<_>, Vec<_>) =
                rows.iter().partition(|r| r["fixture"] == *stem);
            assert_eq!(bad_rows.len(), 1, "{what}: {rows:?}");
            assert!(!bad_rows[0]["error"].is_empty(), "{what}: {rows:?}");
            assert!(bad_rows[0]["median_ms"].is_empty(), "{what}: {rows:?}");
            // exact, point, the checks of both truths against supersampling and four sweep
            // tolerances.
            assert_eq!(good_rows.len(), 8, "{what}: {rows:?}");
            for row in good_rows {
                assert_eq!(row["fixture"], "good", "{what}");
                assert!(row["error"].is_empty(), "{what}: {row:?}");
                assert!(row["median_ms"].parse::<f64>().is_ok(), "{what}: {row:?}");
            }
            let md = std::fs::read_to_string(out.join("report.md")).unwrap();
            assert!(
                md.contains(&format!("## {stem} (not measured)")) && md.contains("## good ("),
                "{what}: {md}"
            );
            assert!(out.join("report.svg").is_file(), "{what}");
        }
    }
}

#[test]
fn report_arguments_and_outputs_are_checked_first() {
    let d = dir("report-args");
    let good = d.join("good.svg");
    std::fs::write(&good, SQUARE).unwrap();
    for runs in ["0", "1001", "-1"] {
        let args = report_args(&[&good], &d.join("out"), runs, &[]);
        let r = run::run(&args, &[], Duration::from_secs(60));
        assert_eq!(r.status, Some(2), "--runs {runs}: {:?}", r.stderr);
        assert!(!d.join("out").exists(), "--runs {runs}");
    }
    // An input that is one of the report's own files is refused before anything is written.
    let out = d.join("own");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("report.csv"), SQUARE).unwrap();
    let before = snapshot(&out);
    let r = run::run(
        &report_args(&[&good, &out.join("report.csv")], &out, "1", &[]),
        &[],
        Duration::from_secs(60),
    );
    let e = assert_refused(&r, &out, &before, "input is report.csv");
    assert!(e.contains("the report's own report.csv"), "{e}");
}

/// SIGKILL cannot be handled: the temporary stays, under a name that says what it is.
#[cfg(unix)]
#[test]
fn killed_render_leaves_a_recognisable_temporary() {
    let d = dir("interrupt-SIGKILL");
    std::fs::write(d.join("out.npy"), PRECIOUS).unwrap();
    let r = interrupt_render(&d, libc::SIGKILL);
    assert_eq!(r.status, None, "killed by the signal");
    let left = run::temporaries(&d);
    assert_eq!(left.len(), 1, "{left:?}");
    let name = &left[0];
    let random = name
        .strip_prefix(".out.npy.prefilter-")
        .and_then(|n| n.strip_suffix(".tmp"))
        .unwrap_or_else(|| panic!("unrecognisable temporary {name}"));
    assert_eq!(random.len(), 8, "{name}");
    assert_eq!(std::fs::read(d.join("out.npy")).unwrap(), PRECIOUS);
}
