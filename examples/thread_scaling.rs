//! How `prefilter::render` scales with threads: renders one SVG file again and again on
//! rayon pools of the given sizes, in one process, and prints the median and fastest time
//! per render for each (one warm-up render per pool, not counted; parsing outside the timing).
//!
//! `cargo run --release --example thread_scaling -- FILE.svg [METHOD] [RENDERS] [WIDTH] [THREADS...]`
//!
//! Defaults: `exact`, 30 renders, 1024 px wide, pools of 1 and 2 threads.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(file) = args.first() else {
        eprintln!("usage: thread_scaling FILE.svg [METHOD] [RENDERS] [WIDTH] [THREADS...]");
        std::process::exit(2);
    };
    let method: prefilter::Method = match args.get(1).map_or("exact", String::as_str).parse() {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let number = |i: usize, default: usize| {
        args.get(i)
            .map_or(default, |s| s.parse().unwrap_or(default))
    };
    let renders = number(2, 30).max(1);
    let width = number(3, 1024) as u32;
    let mut pools: Vec<usize> = args.iter().skip(4).filter_map(|s| s.parse().ok()).collect();
    if pools.is_empty() {
        pools = vec![1, 2];
    }
    let scene = match prefilter::svg::load(std::path::Path::new(file)) {
        Ok(doc) => doc.scene,
        Err(e) => {
            eprintln!("error: {file}: {e}");
            std::process::exit(1);
        }
    };
    let options = prefilter::RenderOptions {
        width: Some(width),
        ..Default::default()
    };
    let mut first = None;
    for threads in pools {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let (median, fastest) = pool.install(|| {
            let render = || prefilter::render(&scene, &method, &options).map(std::hint::black_box);
            if let Err(e) = render() {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
            let mut ms: Vec<f64> = (0..renders)
                .map(|_| {
                    let start = Instant::now();
                    let _ = render();
                    start.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            ms.sort_by(f64::total_cmp);
            (ms[renders / 2], ms[0])
        });
        let base = *first.get_or_insert(median);
        println!(
            "{threads:>3} threads: median {median:.1} ms, fastest {fastest:.1} ms, speed-up {:.2}",
            base / median
        );
    }
}
