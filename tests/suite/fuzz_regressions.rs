//! Every input that once made a fuzzer find a crash, hang or out-of-memory
//! (`fuzz/regressions/<target>/`), run through the same entry points as the fuzz targets.
//! Each must finish within 10 s without panicking.

use std::path::Path;
use std::sync::mpsc;
use std::time::Duration;

fn run_all(target: &str, entry: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(
        !files.is_empty(),
        "no regression inputs in {}",
        dir.display()
    );
    for file in files {
        let data = std::fs::read(&file).unwrap();
        let (done, wait) = mpsc::channel();
        let name = file.display().to_string();
        std::thread::spawn(move || {
            let result = std::panic::catch_unwind(|| entry(&data));
            let _ = done.send(result.is_ok());
        });
        match wait.recv_timeout(Duration::from_secs(10)) {
            Ok(true) => {}
            Ok(false) => panic!("{name}: panicked"),
            Err(_) => panic!("{name}: still running after 10 s"),
        }
    }
}

#[test]
fn svg_input_regressions() {
    run_all("svg_input", prefilter::fuzzing::svg_input);
}

#[test]
fn path_api_regressions() {
    run_all("path_api", prefilter::fuzzing::path_api);
}
