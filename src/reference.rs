//! The reference renderers: tiny-skia filling our own device-space outlines, and resvg
//! rendering the whole SVG with its own parser, stroker and tiny-skia.
//!
//! `tiny-skia` sees exactly the outlines the coverage engines see (curves included, in f32,
//! which is all tiny-skia takes) in the same paint order with the same group layers, so a
//! difference between it and `exact` comes from rasterising alone.

use crate::composite::{ColorSpace, Image};
use crate::geometry::{Path, PathEl};
use crate::render::{canvas_size, device_outline, display_list, Command, RenderOptions};
use crate::scene::{Color, FillRule, Scene};
use crate::{Error, Result};
use tiny_skia as sk;

/// A tiny-skia premultiplied RGBA8 pixmap as an [`Image`].
fn image_from_pixmap(p: &sk::Pixmap) -> Image {
    let data = p
        .data()
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]].map(|v| v as f32 / 255.0))
        .collect();
    Image {
        width: p.width(),
        height: p.height(),
        data,
    }
}

/// Our outline as a tiny-skia path (coordinates rounded to f32).
fn to_skia_path(path: &Path) -> Option<sk::Path> {
    let mut b = sk::PathBuilder::new();
    let f = |v: f64| v as f32;
    for el in path.elements() {
        match *el {
            PathEl::MoveTo(p) => b.move_to(f(p.x), f(p.y)),
            PathEl::LineTo(p) => b.line_to(f(p.x), f(p.y)),
            PathEl::QuadTo(c, p) => b.quad_to(f(c.x), f(c.y), f(p.x), f(p.y)),
            PathEl::CubicTo(c1, c2, p) => {
                b.cubic_to(f(c1.x), f(c1.y), f(c2.x), f(c2.y), f(p.x), f(p.y))
            }
            PathEl::Close => b.close(),
        }
    }
    b.finish()
}

/// Fill `path` into `pixmap` with tiny-skia's anti-aliased `fill_path`.
fn fill(pixmap: &mut sk::Pixmap, path: &Path, rule: FillRule, color: Color, space: sk::ColorSpace) {
    let Some(path) = to_skia_path(path) else {
        return;
    };
    let c = |v: f32| v.clamp(0.0, 1.0);
    let Some(color) = sk::Color::from_rgba(c(color.r), c(color.g), c(color.b), c(color.a)) else {
        return;
    };
    let mut paint = sk::Paint::default();
    paint.set_color(color);
    paint.anti_alias = true;
    paint.colorspace = space;
    let rule = match rule {
        FillRule::NonZero => sk::FillRule::Winding,
        FillRule::EvenOdd => sk::FillRule::EvenOdd,
    };
    pixmap.fill_path(&path, &paint, rule, sk::Transform::identity(), None);
}

/// Render `scene` by filling our device-space outlines with tiny-skia, one pixmap per open
/// group layer, composited with tiny-skia's `draw_pixmap`.
pub fn render_tiny_skia(scene: &Scene, options: &RenderOptions) -> Result<Image> {
    let (w, h, scale) = canvas_size(scene, options)?;
    let new_pixmap = || sk::Pixmap::new(w, h).ok_or_else(|| Error::Canvas(format!("{w} × {h}")));
    let space = match options.color_space {
        ColorSpace::Srgb => sk::ColorSpace::Linear,
        ColorSpace::Linear => sk::ColorSpace::FullSRGBGamma,
    };
    let mut layers = vec![new_pixmap()?];
    for command in display_list(scene, scale) {
        match command {
            Command::PushLayer => layers.push(new_pixmap()?),
            Command::PopLayer(opacity) => {
                let top = layers.pop().expect("layer pushed");
                let paint = sk::PixmapPaint {
                    opacity,
                    ..Default::default()
                };
                let below = layers.last_mut().expect("base layer");
                below.draw_pixmap(0, 0, top.as_ref(), &paint, sk::Transform::identity(), None);
            }
            Command::Draw { shape, transform } => {
                let canvas = glam::DVec2::new(w as f64, h as f64);
                let outline = device_outline(shape, transform, options.tolerance, canvas);
                let top = layers.last_mut().expect("base layer");
                fill(top, &outline.path, outline.rule, shape.color, space);
            }
        }
    }
    Ok(image_from_pixmap(&layers[0]))
}

/// Render SVG text with resvg at the canvas size `options` gives for `scene` (the same
/// document parsed by our reader), so both methods produce the same pixel grid.
#[cfg(feature = "svg")]
pub fn render_resvg(svg_text: &str, scene: &Scene, options: &RenderOptions) -> Result<Image> {
    let (w, h, _) = canvas_size(scene, options)?;
    let tree = resvg::usvg::Tree::from_str(svg_text, &resvg::usvg::Options::default())
        .map_err(|e| Error::Svg(format!("resvg: {e}")))?;
    let size = tree.size();
    let transform = sk::Transform::from_scale(w as f32 / size.width(), h as f32 / size.height());
    let mut pixmap = sk::Pixmap::new(w, h).ok_or_else(|| Error::Canvas(format!("{w} × {h}")))?;
    resvg::render(&tree, transform, &mut pixmap.as_mut());
    Ok(image_from_pixmap(&pixmap))
}
