//! Embedding prefilter in UI code: fill paths built in code straight into a premultiplied
//! RGBA8 buffer the caller owns, then save it as PNG.
//!
//! `cargo run --release --example fill_paths -- out.png`

use glam::{DAffine2, DVec2};
use prefilter::pixmap::{PixmapMut, Rasterizer};
use prefilter::{Color, FillRule, Path, StrokeStyle};
use prefilter::{LineCap, LineJoin};

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fill_paths.png".into());
    let (w, h) = (256u32, 256u32);
    // The caller's buffer: here a plain Vec with a stride of a whole row.
    let mut pixels = vec![0u8; (w * h * 4) as usize];
    let mut target = PixmapMut::from_bytes(&mut pixels, w, h, w as usize * 4).unwrap();
    let mut rasterizer = Rasterizer::new();

    // A background card with rounded corners.
    let card = Path::rounded_rect(8.0, 8.0, 240.0, 240.0, 24.0, 24.0);
    let white = Color::rgba8(250, 248, 241, 255);
    rasterizer.fill_path(
        &mut target,
        &card,
        white,
        FillRule::NonZero,
        DAffine2::IDENTITY,
    );

    // A five-pointed star under both fill rules, rotated about its centre.
    let mut star = Path::new();
    for i in 0..5 {
        let a = std::f64::consts::TAU * (2 * i) as f64 / 5.0;
        let (x, y) = (64.0 * a.sin(), -64.0 * a.cos());
        if i == 0 {
            star.move_to(x, y);
        } else {
            star.line_to(x, y);
        }
    }
    star.close();
    for (cx, rule, color) in [
        (72.0, FillRule::NonZero, Color::rgba8(255, 0, 77, 255)),
        (184.0, FillRule::EvenOdd, Color::rgba8(41, 173, 255, 255)),
    ] {
        let t = DAffine2::from_translation(DVec2::new(cx, 96.0)) * DAffine2::from_angle(0.2);
        rasterizer.fill_path(&mut target, &star, color, rule, t);
    }

    // A translucent curve stroke with round joins.
    let mut wave = Path::new();
    wave.move_to(24.0, 200.0)
        .cubic_to(80.0, 140.0, 120.0, 260.0, 176.0, 190.0)
        .quad_to(210.0, 150.0, 232.0, 210.0);
    let style = StrokeStyle {
        width: 10.0,
        cap: LineCap::Round,
        join: LineJoin::Round,
        ..StrokeStyle::default()
    };
    let ink = Color::rgba8(29, 43, 83, 200);
    rasterizer.stroke_path(&mut target, &wave, ink, &style, DAffine2::IDENTITY);

    // Premultiplied RGBA8 to an `Image` for the PNG writer.
    let image = prefilter::Image {
        width: w,
        height: h,
        data: pixels
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]].map(|v| v as f32 / 255.0))
            .collect(),
    };
    prefilter::output::write(&image, std::path::Path::new(&out), false).unwrap();
    println!("wrote {out}");
}
