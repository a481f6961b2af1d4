//! Draw items for tiny-skia: our device outlines as its paths (kept within its reach), their
//! pixel bounds, and our paints as its shaders.

use super::clip_masks::ClipMasks;
use super::Limits;
use crate::geometry::{flatten, FillRule, Line, LineSink, Path, PathEl};
use crate::pipeline::{device_outline, Command};
use crate::scene::{Color, ImageFilter, Paint, SpreadMethod, Texels};
use crate::Result;
use glam::DVec2;
use std::collections::HashMap;
use std::sync::Arc;
use tiny_skia as sk;

/// How far outside the canvas tiny-skia is given geometry as it is, in pixels.
const SAFE_MARGIN: f64 = 4096.0;

/// tiny-skia 0.12 panics on some outlines with coordinates far outside the canvas (an
/// index out of range in its pipeline for a rectangle of 1e10 px). Outlines that reach
/// beyond [`SAFE_MARGIN`] are flattened and clamped point by point onto the rectangle that
/// margin grows the canvas to: clamping onto a convex set moves no part of the outline
/// across a point inside it, so the winding of every pixel is kept.
pub(super) fn within_reach(path: &Path, width: f64, height: f64) -> Path {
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
pub(super) fn to_skia_path(path: &Path) -> Option<sk::Path> {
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
/// One draw item ready for tiny-skia: its outline in f32 and its paint.
pub(super) struct Item<'a> {
    pub(super) path: sk::Path,
    pub(super) rule: sk::FillRule,
    pub(super) paint: sk::Paint<'a>,
    /// The pixels its anti-aliased fill may touch, `[x0, x1) × [y0, y1)`, on the canvas.
    pub(super) pixels: PixelRect,
    /// Whether tiny-skia clips it to the canvas: then it must be drawn untranslated to get
    /// the same pixels (see [`render_tiny_skia_with`]).
    pub(super) clipped: bool,
    /// Its clip path (an entry of the display list's clips), drawn as a canvas mask.
    pub(super) clip: Option<u32>,
}

/// A pixel rectangle `[x0, x1) × [y0, y1)`, empty when `x0 >= x1` or `y0 >= y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PixelRect {
    pub(super) x0: u32,
    pub(super) y0: u32,
    pub(super) x1: u32,
    pub(super) y1: u32,
}

impl PixelRect {
    pub(super) const EMPTY: PixelRect = PixelRect {
        x0: u32::MAX,
        y0: u32::MAX,
        x1: 0,
        y1: 0,
    };

    pub(super) fn is_empty(&self) -> bool {
        self.x0 >= self.x1 || self.y0 >= self.y1
    }

    pub(super) fn union(self, o: PixelRect) -> PixelRect {
        if o.is_empty() {
            return self;
        }
        PixelRect {
            x0: self.x0.min(o.x0),
            y0: self.y0.min(o.y0),
            x1: self.x1.max(o.x1),
            y1: self.y1.max(o.y1),
        }
    }

    pub(super) fn pixels(&self) -> u64 {
        if self.is_empty() {
            0
        } else {
            (self.x1 - self.x0) as u64 * (self.y1 - self.y0) as u64
        }
    }
}

/// The images of a scene as tiny-skia pixmaps (premultiplied sRGB, 8 bits), one per set of
/// texels.
#[derive(Default)]
pub(super) struct Textures(HashMap<*const Texels, sk::Pixmap>);

impl Textures {
    /// The distinct texels of the images `list` draws, and the bytes their pixmaps take.
    pub(super) fn needed<'a>(list: &[Command<'a>]) -> (Vec<&'a Arc<Texels>>, u64) {
        let mut seen = std::collections::HashSet::new();
        let mut out = Vec::new();
        for c in list {
            if let Command::Draw { shape, .. } = c {
                if let Paint::Image(i) = &shape.paint {
                    if seen.insert(Arc::as_ptr(&i.texels)) {
                        out.push(&i.texels);
                    }
                }
            }
        }
        let bytes = out
            .iter()
            .map(|t| 4 * t.width() as u64 * t.height() as u64)
            .sum();
        (out, bytes)
    }

    /// Their pixmaps.
    pub(super) fn new(texels: &[&Arc<Texels>]) -> Textures {
        let pixmap = |t: &Texels| {
            let size = sk::IntSize::from_wh(t.width(), t.height())?;
            sk::Pixmap::from_vec(t.premultiplied_rgba8(), size)
        };
        Textures(
            texels
                .iter()
                .filter_map(|t| Some((Arc::as_ptr(t), pixmap(t)?)))
                .collect(),
        )
    }
}

/// The tiny-skia item for a draw command, or `None` when tiny-skia would draw nothing.
pub(super) fn item<'a>(
    shape: &crate::scene::Shape,
    transform: glam::DAffine2,
    clip: Option<u32>,
    tolerance: f64,
    (w, h): (u32, u32),
    space: sk::ColorSpace,
    textures: &'a Textures,
) -> Option<Item<'a>> {
    let canvas = DVec2::new(w as f64, h as f64);
    let outline = device_outline(shape, transform, tolerance, canvas);
    let path = to_skia_path(&within_reach(&outline.device_path(), w as f64, h as f64))?;
    let mut paint = sk::Paint {
        shader: skia_shader(&shape.paint, transform, textures)?,
        ..sk::Paint::default()
    };
    // An aliased item (`crispEdges`) takes tiny-skia's own aliased fill, as resvg's does.
    paint.anti_alias = shape.antialias;
    paint.colorspace = space;
    let rule = match outline.rule {
        FillRule::NonZero => sk::FillRule::Winding,
        FillRule::EvenOdd => sk::FillRule::EvenOdd,
    };
    // tiny-skia's anti-aliased fill touches the bounds rounded out, and clips the edges
    // when those leave the pixmap.
    let b = path.bounds();
    let (l, t, r, btm) = (
        b.left().floor(),
        b.top().floor(),
        b.right().ceil(),
        b.bottom().ceil(),
    );
    let clipped = l < 0.0 || t < 0.0 || r > w as f32 || btm > h as f32;
    let clamp = |v: f32, hi: u32| v.clamp(0.0, hi as f32) as u32;
    let pixels = PixelRect {
        x0: clamp(l, w),
        y0: clamp(t, h),
        x1: clamp(r, w),
        y1: clamp(btm, h),
    };
    Some(Item {
        path,
        rule,
        paint,
        pixels,
        clipped,
        clip,
    })
}

/// A tiny-skia colour from ours, `None` when not finite.
pub(super) fn skia_color(c: Color) -> Option<sk::Color> {
    let k = |v: f32| v.clamp(0.0, 1.0);
    sk::Color::from_rgba(k(c.r), k(c.g), k(c.b), k(c.a))
}

/// tiny-skia's shader for `paint` on an item under `transform` (user space to device
/// pixels): its own gradient shaders, which sample the gradient at each pixel's centre
/// (interpolated in sRGB, the stops' opacity and the gradient's multiplied in), and its
/// pattern shader for an image (one sample of the nearest or bilinear reconstruction at
/// each pixel's centre, the edge texels padded). `None` when tiny-skia draws nothing with it.
fn skia_shader<'a>(
    paint: &Paint,
    transform: glam::DAffine2,
    textures: &'a Textures,
) -> Option<sk::Shader<'a>> {
    let skia_transform = |m: glam::DAffine2| {
        let [a, b, c, d, e, f] = m.to_cols_array().map(|v| v as f32);
        sk::Transform::from_row(a, b, c, d, e, f)
    };
    let g = match paint {
        Paint::Solid(c) => return Some(sk::Shader::SolidColor(skia_color(*c)?)),
        Paint::Image(i) => {
            let pixmap = textures.0.get(&Arc::as_ptr(&i.texels))?;
            let quality = match i.filter {
                ImageFilter::Nearest => sk::FilterQuality::Nearest,
                ImageFilter::Bilinear => sk::FilterQuality::Bilinear,
            };
            let ts = skia_transform(transform * i.transform);
            return Some(sk::Pattern::new(
                pixmap.as_ref(),
                sk::SpreadMode::Pad,
                quality,
                i.opacity,
                ts,
            ));
        }
        _ => paint.gradient()?,
    };
    let stops: Vec<sk::GradientStop> = g
        .stops
        .iter()
        .map(|s| {
            let c = s.color.with_opacity(g.opacity);
            Some(sk::GradientStop::new(s.offset, skia_color(c)?))
        })
        .collect::<Option<_>>()?;
    let spread = match g.spread {
        SpreadMethod::Pad => sk::SpreadMode::Pad,
        SpreadMethod::Reflect => sk::SpreadMode::Reflect,
        SpreadMethod::Repeat => sk::SpreadMode::Repeat,
    };
    let ts = skia_transform(transform * g.transform);
    let pt = |p: glam::DVec2| sk::Point::from_xy(p.x as f32, p.y as f32);
    match paint {
        Paint::LinearGradient(l) => sk::LinearGradient::new(pt(l.p1), pt(l.p2), stops, spread, ts),
        Paint::RadialGradient(r) => {
            sk::RadialGradient::new(pt(r.f), r.fr as f32, pt(r.c), r.r as f32, stops, spread, ts)
        }
        Paint::Solid(_) | Paint::Image(_) => None,
    }
}

/// Fill `item` into a pixmap whose top left corner is at `origin` on the canvas, through
/// its clip's mask (a clipped item's pixmap covers the canvas: see [`layer_rects`]).
pub(super) fn fill(
    pixmap: &mut sk::Pixmap,
    item: &Item,
    origin: (u32, u32),
    masks: &mut ClipMasks,
    limits: &Limits,
) -> Result<()> {
    // An integer translation of f32 points at or right of (below) the origin is exact, so
    // tiny-skia sees the same fixed-point edges, shifted by whole pixels.
    let ts = match origin {
        (0, 0) => sk::Transform::identity(),
        (x, y) => sk::Transform::from_translate(-(x as f32), -(y as f32)),
    };
    let mask = match item.clip {
        Some(k) => Some(masks.mask(k, limits)?),
        None => None,
    };
    pixmap.fill_path(&item.path, &item.paint, item.rule, ts, mask);
    Ok(())
}
