//! What the `resvg` command does with `resvg IN.svg OUT.png -w WIDTH`, through the resvg and
//! usvg crates this project depends on (the same versions, built with the same profile): read
//! the file, parse it with usvg, render it with resvg at the width asked for, write the PNG
//! with tiny-skia's encoder. Used to time the `prefilter render` process against resvg's
//! (README, "Speed").
//!
//! `cargo run --release --example resvg_render -- IN.svg OUT.png WIDTH`

use resvg::{tiny_skia, usvg};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, input, output, width] = &args[..] else {
        eprintln!("usage: resvg_render IN.svg OUT.png WIDTH");
        std::process::exit(2);
    };
    let width: u32 = width.parse().expect("width");
    let data = std::fs::read(input).expect("read the input");
    let tree = usvg::Tree::from_data(&data, &usvg::Options::default()).expect("parse");
    let size = tree.size();
    // resvg's own rounding of the height for `-w` (its `fit_to`): scale, then ceil.
    let scale = width as f32 / size.width();
    let height = (size.height() * scale).ceil() as u32;
    let mut pixmap = tiny_skia::Pixmap::new(width, height).expect("canvas");
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap.save_png(output).expect("write the PNG");
}
