//! The reference renderers: tiny-skia filling our own device-space outlines, and resvg
//! rendering the whole SVG with its own parser, stroker and tiny-skia.
//!
//! `tiny-skia` sees exactly the outlines the coverage engines see (curves included, in f32,
//! which is all tiny-skia takes) in the same paint order with the same group layers, so a
//! difference between it and `exact` comes from rasterising alone.

use crate::geometry::{flatten, FillRule, Line, LineSink, Path, PathEl};
use crate::pipeline::{canvas_size, device_outline, display_list, Command, RenderOptions};
use crate::scene::{Color, Scene};
use crate::{ColorSpace, Image};
use crate::{Error, Result};
use glam::DVec2;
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

/// How far outside the canvas tiny-skia is given geometry as it is, in pixels.
const SAFE_MARGIN: f64 = 4096.0;

/// tiny-skia 0.12 panics on some outlines with coordinates far outside the canvas (an
/// index out of range in its pipeline for a rectangle of 1e10 px). Outlines that reach
/// beyond [`SAFE_MARGIN`] are flattened and clamped point by point onto the rectangle that
/// margin grows the canvas to: clamping onto a convex set moves no part of the outline
/// across a point inside it, so the winding of every pixel is kept.
fn within_reach(path: &Path, width: f64, height: f64) -> Path {
    let (lo, hi) = (
        DVec2::splat(-SAFE_MARGIN),
        DVec2::new(width, height) + SAFE_MARGIN,
    );
    if path
        .points()
        .all(|p| p.cmpge(lo).all() && p.cmple(hi).all())
    {
        return path.clone();
    }
    struct Collect {
        lines: Vec<Line>,
        rect: (DVec2, DVec2),
    }
    impl LineSink for Collect {
        fn push_line(&mut self, line: Line) {
            self.lines.push(line);
        }
        fn clip_rect(&self) -> Option<(DVec2, DVec2)> {
            Some(self.rect)
        }
    }
    let mut sink = Collect {
        lines: Vec::new(),
        rect: (lo, hi),
    };
    flatten(path, 1.0 / 16.0, &mut sink);
    let mut out = Path::new();
    let mut last = None;
    for line in sink.lines {
        if !(line.p0.is_finite() && line.p1.is_finite()) {
            continue;
        }
        if last != Some(line.p0) {
            let p = line.p0.clamp(lo, hi);
            out.move_to(p.x, p.y);
        }
        // Cut where the segment crosses a side of the rectangle; between cuts the clamp is
        // affine, so each piece stays straight.
        let d = line.p1 - line.p0;
        let mut ts = vec![0.0, 1.0];
        for (o, dd, bound) in [
            (line.p0.x, d.x, lo.x),
            (line.p0.x, d.x, hi.x),
            (line.p0.y, d.y, lo.y),
            (line.p0.y, d.y, hi.y),
        ] {
            let t = (bound - o) / dd;
            if t > 0.0 && t < 1.0 {
                ts.push(t);
            }
        }
        ts.sort_by(f64::total_cmp);
        for &t in &ts[1..] {
            let p = if t == 1.0 { line.p1 } else { line.p0 + t * d }.clamp(lo, hi);
            out.line_to(p.x, p.y);
        }
        last = Some(line.p1);
    }
    out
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
                let path = within_reach(&outline.path, w as f64, h as f64);
                let top = layers.last_mut().expect("base layer");
                fill(top, &path, outline.rule, shape.color, space);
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
    // resvg parses and strokes on its own, so its geometry cannot be kept within tiny-skia's
    // reach as ours is; a panic inside it is reported as an error.
    let drawn = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        resvg::render(&tree, transform, &mut pixmap.as_mut());
    }));
    if drawn.is_err() {
        return Err(Error::Svg(
            "resvg failed on this document (tiny-skia panicked; likely coordinates far \
             outside the canvas)"
                .into(),
        ));
    }
    Ok(image_from_pixmap(&pixmap))
}
