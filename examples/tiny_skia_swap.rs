//! A program that draws with tiny-skia, switched to exact coverage one call at a time:
//! `fill_path` becomes `fill_path_exact`, `stroke_path` becomes `stroke_path_exact`, with
//! the same arguments, into the same `tiny_skia::Pixmap` (no copy of its pixels).
//!
//! `cargo run --release --example tiny_skia_swap -- out.png`

use prefilter::FillExact;
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash,
    Transform,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tiny_skia_swap.png".into());
    let mut pixmap = Pixmap::new(256, 256).ok_or("pixmap")?;
    pixmap.fill(Color::from_rgba8(250, 248, 241, 255));

    let mut paint = Paint::default();
    paint.set_color_rgba8(41, 173, 255, 200);
    let card = PathBuilder::from_rect(Rect::from_xywh(24.5, 24.5, 120.25, 90.75).ok_or("rect")?);
    // Before: pixmap.fill_path(&card, &paint, FillRule::Winding, Transform::identity(), None);
    pixmap.fill_path_exact(
        &card,
        &paint,
        FillRule::Winding,
        Transform::identity(),
        None,
    )?;

    let mut pb = PathBuilder::new();
    pb.move_to(40.0, 220.0);
    pb.cubic_to(90.0, 120.0, 160.0, 260.0, 230.0, 140.0);
    let wave = pb.finish().ok_or("path")?;
    let stroke = Stroke {
        width: 9.0,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        dash: StrokeDash::new(vec![24.0, 14.0], 0.0),
        ..Stroke::default()
    };
    paint.set_color_rgba8(255, 0, 77, 255);
    let t = Transform::from_rotate_at(-8.0, 128.0, 128.0);
    // Before: pixmap.stroke_path(&wave, &paint, &stroke, t, None);
    pixmap.stroke_path_exact(&wave, &paint, &stroke, t, None)?;

    let ring = PathBuilder::from_circle(190.0, 70.0, 40.0).ok_or("circle")?;
    paint.set_color_rgba8(29, 43, 83, 255);
    let pen = Stroke {
        width: 6.5,
        ..Stroke::default()
    };
    pixmap.stroke_path_exact(&ring, &paint, &pen, Transform::identity(), None)?;

    pixmap.save_png(&out)?;
    println!("wrote {out}");
    Ok(())
}
