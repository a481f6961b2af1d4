//! Running the `prefilter` binary under a time limit (and, on Unix, an address-space limit),
//! and reading the `.npy` files it writes.
//!
//! A run that does not end within its time limit is killed (by its process id) and reported
//! as a hang; a run that allocates past the address-space limit dies with an allocation
//! failure instead of taking the machine down, and shows up as a non-zero, non-1 status.

use std::ffi::OsString;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The binary under test.
pub fn bin() -> &'static str {
    // `option_env!`, so that test binaries sharing this module still build without the `cli`
    // feature (they just cannot run the binary).
    match option_env!("CARGO_BIN_EXE_prefilter") {
        Some(bin) => bin,
        None => panic!("the prefilter binary is not built (feature `cli`)"),
    }
}

/// Address-space limit for one run, in KiB (4 GiB: a few 8192² layers would not fit, every
/// legitimate test input does).
pub const MEMORY_LIMIT_KIB: u64 = 4 << 20;

/// What one run of the binary did.
#[derive(Debug)]
pub struct Run {
    /// Exit status, `None` when killed by a signal (or by the time limit).
    pub status: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    pub timed_out: bool,
    pub elapsed: Duration,
    /// Peak resident memory of the binary in KiB, where the platform reports it.
    pub peak_kib: Option<u64>,
}

impl Run {
    /// The stderr lines.
    pub fn stderr_lines(&self) -> Vec<&str> {
        self.stderr.lines().collect()
    }
}

/// Run the binary with `args` and extra environment `envs`, killing it after `timeout`.
pub fn run(args: &[OsString], envs: &[(&str, &str)], timeout: Duration) -> Run {
    spawn(args, envs).wait(timeout)
}

/// A run of the binary that has been started and not yet waited for (see [`spawn`]).
pub struct Running {
    child: std::process::Child,
    stdout: std::thread::JoinHandle<String>,
    stderr: std::thread::JoinHandle<String>,
    start: Instant,
    args: Vec<OsString>,
    /// Exit status and peak KiB, once reaped.
    ended: Option<(Option<i32>, Option<u64>)>,
    /// The largest resident size seen so far, in KiB.
    peak_kib: Option<u64>,
}

/// Start the binary with `args` and extra environment `envs`, under the address-space limit;
/// [`Running::wait`] ends it.
pub fn spawn(args: &[OsString], envs: &[(&str, &str)]) -> Running {
    let mut cmd = if cfg!(unix) {
        // `exec` keeps the process id, so killing the child kills the binary itself.
        let mut c = Command::new("sh");
        c.arg("-c")
            .arg(format!(
                "ulimit -v {MEMORY_LIMIT_KIB} 2>/dev/null; exec \"$0\" \"$@\""
            ))
            .arg(bin())
            .args(args);
        c
    } else {
        let mut c = Command::new(bin());
        c.args(args);
        c
    };
    // Few malloc arenas, so that the address-space limit measures allocations rather than
    // glibc's per-thread reservations (64 MiB each) on machines with many cores.
    cmd.env("MALLOC_ARENA_MAX", "2");
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let start = Instant::now();
    let mut child = cmd.spawn().expect("spawn prefilter");
    let drain = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            if let Some(mut p) = pipe {
                let _ = p.read_to_end(&mut buf);
            }
            String::from_utf8_lossy(&buf).into_owned()
        })
    };
    let stdout = drain(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let stderr = drain(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    Running {
        child,
        stdout,
        stderr,
        start,
        args: args.to_vec(),
        ended: None,
        peak_kib: None,
    }
}

impl Running {
    /// The process id (the binary's own once the shell has exec'd it).
    pub fn id(&self) -> u32 {
        self.child.id()
    }

    /// Whether it has ended (its status is kept for [`Running::wait`]).
    pub fn has_ended(&mut self) -> bool {
        if self.ended.is_none() {
            self.ended = self.reap();
        }
        self.ended.is_some()
    }

    /// Wait for the end, killing the process after `timeout` from its start.
    pub fn wait(mut self, timeout: Duration) -> Run {
        let mut timed_out = false;
        let (status, peak_kib) = loop {
            if let Some(ended) = self.ended.take().or_else(|| self.reap()) {
                break ended;
            }
            if self.start.elapsed() > timeout {
                timed_out = true;
                let _ = self.child.kill();
                let status = self.child.wait().expect("wait for killed prefilter");
                break (status.code(), None);
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let run = Run {
            status,
            stdout: self.stdout.join().unwrap_or_default(),
            stderr: self.stderr.join().unwrap_or_default(),
            timed_out,
            elapsed: self.start.elapsed(),
            peak_kib,
        };
        log(&self.args, &run);
        run
    }

    /// The exit status and peak memory, once it has ended. The peak is the largest
    /// `VmHWM` (the high-water mark of the binary's own memory map, which starts afresh at
    /// exec) seen while polling, so a peak in the last few milliseconds can be missed.
    /// (`wait4`'s `ru_maxrss` would count the test runner's pages the child had before exec.)
    fn reap(&mut self) -> Option<(Option<i32>, Option<u64>)> {
        if let Some(kib) = high_water_kib(self.child.id()) {
            self.peak_kib = Some(self.peak_kib.unwrap_or(0).max(kib));
        }
        let status = self.child.try_wait().expect("wait for prefilter")?;
        Some((status.code(), self.peak_kib))
    }
}

/// `VmHWM` of process `pid` in KiB, where /proc tells it.
fn high_water_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// With `PREFILTER_RUN_LOG=FILE`, every run appends one tab-separated line to FILE: its
/// arguments, exit status, milliseconds, peak KiB and first stderr line — the table of the
/// hostile cases is made from it.
fn log(args: &[OsString], run: &Run) {
    let Some(path) = std::env::var_os("PREFILTER_RUN_LOG") else {
        return;
    };
    let args: Vec<String> = args
        .iter()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let line = format!(
        "{}\t{}\t{}\t{}\t{}\n",
        args.join(" "),
        match (run.timed_out, run.status) {
            (true, _) => "killed (time limit)".to_string(),
            (false, Some(code)) => code.to_string(),
            (false, None) => "killed (signal)".to_string(),
        },
        run.elapsed.as_millis(),
        run.peak_kib.map_or("-".into(), |k| k.to_string()),
        run.stderr.lines().next().unwrap_or(""),
    );
    use std::io::Write;
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
    {
        let _ = f.write_all(line.as_bytes());
    }
}

/// `prefilter render INPUT -o OUTPUT EXTRA…` with the default time limit of 60 s.
pub fn render(input: &Path, output: &Path, extra: &[&str]) -> Run {
    render_env(input, output, extra, &[])
}

/// [`render`] with extra environment variables.
pub fn render_env(input: &Path, output: &Path, extra: &[&str], envs: &[(&str, &str)]) -> Run {
    let mut args: Vec<OsString> = vec!["render".into(), input.into(), "-o".into(), output.into()];
    args.extend(extra.iter().map(OsString::from));
    run(&args, envs, Duration::from_secs(60))
}

/// A fresh, empty directory for one test's files, under Cargo's scratch directory for
/// integration tests; removed when dropped (also when the test fails), unless
/// `PREFILTER_KEEP_SCRATCH` is set.
pub fn scratch(test: &str, name: &str) -> Scratch {
    let parent =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{test}-{}", std::process::id()));
    let dir = parent.join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch { dir, parent }
}

/// See [`scratch`].
pub struct Scratch {
    dir: PathBuf,
    parent: PathBuf,
}

impl std::ops::Deref for Scratch {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::env::var_os("PREFILTER_KEEP_SCRATCH").is_none() {
            let _ = std::fs::remove_dir_all(&self.dir);
            // Gone once the last test of this process is done with it.
            let _ = std::fs::remove_dir(&self.parent);
        }
    }
}

/// A float32 `.npy` as written by prefilter: `(shape, values)`, or why it is not one.
pub fn read_npy(path: &Path) -> Result<(Vec<usize>, Vec<f32>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse_npy(&bytes)
}

/// [`read_npy`] on bytes in memory.
pub fn parse_npy(bytes: &[u8]) -> Result<(Vec<usize>, Vec<f32>), String> {
    if bytes.len() < 10 || &bytes[..8] != b"\x93NUMPY\x01\x00" {
        return Err("not an .npy 1.0 file".into());
    }
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let body = 10 + header_len;
    if bytes.len() < body {
        return Err("truncated header".into());
    }
    let header = std::str::from_utf8(&bytes[10..body]).map_err(|e| e.to_string())?;
    if !header.contains("'descr': '<f4'") || !header.contains("'fortran_order': False") {
        return Err(format!("unexpected header {header:?}"));
    }
    let shape_text = header
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| format!("no shape in {header:?}"))?;
    let shape: Vec<usize> = shape_text
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().map_err(|e| format!("shape {s:?}: {e}")))
        .collect::<Result<_, _>>()?;
    let n: usize = shape.iter().product();
    if bytes.len() - body != 4 * n {
        return Err(format!(
            "{} data bytes for shape {shape:?} (partial file?)",
            bytes.len() - body
        ));
    }
    let values = bytes[body..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Ok((shape, values))
}

/// Channel 3 (alpha: the coverage of black paths) of an `(h, w, 4)` array.
pub fn alpha(values: &[f32]) -> Vec<f32> {
    values.chunks_exact(4).map(|p| p[3]).collect()
}

/// Files in `dir` whose name ends in `.tmp` (left behind by an interrupted write).
pub fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".tmp"))
                .collect()
        })
        .unwrap_or_default()
}
