//! Ratios from the last `cargo bench --bench scenes` run: each method's median time over
//! tiny-skia's on the same scene, read from criterion's results in `target/criterion`.
//!
//! `cargo run --release --example bench_ratios`

use std::path::Path;

fn median_ns(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("new/estimates.json")).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    json["median"]["point_estimate"].as_f64()
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/criterion");
    let mut scenes: Vec<_> = std::fs::read_dir(&root)
        .unwrap_or_else(|_| {
            panic!(
                "{} not found: run `cargo bench --bench scenes` first",
                root.display()
            )
        })
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("tiny-skia").is_dir())
        .collect();
    scenes.sort_by_key(|e| e.file_name());
    println!("| scene | method | median ms | time / tiny-skia |");
    println!("|---|---|---:|---:|");
    for scene in scenes {
        let Some(reference) = median_ns(&scene.path().join("tiny-skia")) else {
            continue;
        };
        let mut methods: Vec<_> = std::fs::read_dir(scene.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.path().join("new/estimates.json").is_file())
            .collect();
        methods.sort_by_key(|e| e.file_name());
        for m in methods {
            if let Some(t) = median_ns(&m.path()) {
                println!(
                    "| {} | {} | {:.2} | {:.2} |",
                    scene.file_name().to_string_lossy(),
                    m.file_name().to_string_lossy(),
                    t / 1e6,
                    t / reference
                );
            }
        }
    }
}
