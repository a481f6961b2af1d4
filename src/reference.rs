//! The reference renderers: tiny-skia filling our own device-space outlines, and resvg
//! rendering the whole SVG with its own parser, stroker and tiny-skia.
//!
//! `tiny-skia` sees exactly the outlines the coverage engines see (curves included, in f32,
//! which is all tiny-skia takes) in the same paint order with the same group layers, so a
//! difference between it and `exact` comes from rasterising alone (and, for gradients and
//! images, from tiny-skia's one sample of the paint a pixel where we average it).

use crate::geometry::{flatten, FillRule, Line, LineSink, Path, PathEl};
use crate::pipeline::{canvas_size, device_outline, display_list, Command, RenderOptions};
use crate::scene::{BlendMode, Color, ImageFilter, MaskKind, Paint, Scene, SpreadMethod, Texels};
use crate::{ColorSpace, Image};
use crate::{Error, Result};
use clip_masks::ClipMasks;
use glam::DVec2;
use std::collections::HashMap;
use std::sync::Arc;
use tiny_skia as sk;

#[cfg(feature = "svg")]
mod clip_masks;
mod resvg_bounds;
#[cfg(feature = "svg")]
pub use resvg_bounds::{
    ATTRIBUTE_BYTES_PER_ELEMENT, MAX_BLUR_STD_DEV, MAX_EMBEDDED_EXPANSION_DEPTH,
    MAX_EMBEDDED_IMAGE_BYTES, MAX_EXPANDED_ELEMENTS, MAX_EXPANSION_DEPTH, MAX_EXPANSION_EDGES,
    MAX_IMAGE_PIXELS, MAX_MASK_DEPTH, MAX_NESTED_SVG_DEPTH, MAX_PATTERN_TILE_PIXELS, MAX_WORK,
};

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

/// The default byte budget of the reference renderers (2 GiB, the project's default for
/// `--max-memory`).
pub const DEFAULT_MAX_BYTES: u64 = 2 << 30;

/// What the reference renderers may spend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Bytes of pixel buffers alive at once: the canvas, group layers and (for resvg)
    /// masks, clip layers, filter results and pattern tiles; for tiny-skia also the
    /// outlines of the group being drawn. Checked before anything is allocated.
    pub max_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_bytes: DEFAULT_MAX_BYTES,
        }
    }
}

impl Limits {
    /// The limits a render with `options` has: its memory budget.
    pub fn of(options: &RenderOptions) -> Self {
        Limits {
            max_bytes: options.max_memory,
        }
    }
}

/// One draw item ready for tiny-skia: its outline in f32 and its paint.
struct Item<'a> {
    path: sk::Path,
    rule: sk::FillRule,
    paint: sk::Paint<'a>,
    /// The pixels its anti-aliased fill may touch, `[x0, x1) × [y0, y1)`, on the canvas.
    pixels: PixelRect,
    /// Whether tiny-skia clips it to the canvas: then it must be drawn untranslated to get
    /// the same pixels (see [`render_tiny_skia_with`]).
    clipped: bool,
    /// Its clip path (an entry of the display list's clips), drawn as a canvas mask.
    clip: Option<u32>,
}

/// A pixel rectangle `[x0, x1) × [y0, y1)`, empty when `x0 >= x1` or `y0 >= y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PixelRect {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

impl PixelRect {
    const EMPTY: PixelRect = PixelRect {
        x0: u32::MAX,
        y0: u32::MAX,
        x1: 0,
        y1: 0,
    };

    fn is_empty(&self) -> bool {
        self.x0 >= self.x1 || self.y0 >= self.y1
    }

    fn union(self, o: PixelRect) -> PixelRect {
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

    fn pixels(&self) -> u64 {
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
struct Textures(HashMap<*const Texels, sk::Pixmap>);

impl Textures {
    /// The distinct texels of the images `list` draws, and the bytes their pixmaps take.
    fn needed<'a>(list: &[Command<'a>]) -> (Vec<&'a Arc<Texels>>, u64) {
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
    fn new(texels: &[&Arc<Texels>]) -> Textures {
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
fn item<'a>(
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
fn skia_color(c: Color) -> Option<sk::Color> {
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
fn fill(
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

/// Render `scene` by filling our device-space outlines with tiny-skia, with the default
/// [`Limits`].
pub fn render_tiny_skia(scene: &Scene, options: &RenderOptions) -> Result<Image> {
    render_tiny_skia_with(scene, options, &Limits::of(options))
}

/// Render `scene` by filling our device-space outlines with tiny-skia, one pixmap per open
/// group layer, composited with tiny-skia's `draw_pixmap`.
///
/// A group layer covers the group's device bounds (the union of its items' outline bounds,
/// rounded out and clipped to the canvas), not the whole canvas, and is composited at its
/// offset. The pixels are the same as with canvas-sized layers: outside the bounds a layer
/// is transparent, which leaves the layer below unchanged; inside, items are translated by
/// whole pixels, exactly in f32. The one place translation could change tiny-skia's
/// rounding is where it clips an outline to the pixmap, so a layer holding such an item
/// starts at the canvas origin. (Canvases wider or taller than 8191 pixels are drawn by
/// tiny-skia in tiles of its own, and may differ in the last bit where tiles meet.)
///
/// The peak of the canvas, the layers alive at once and the outlines of the group being
/// drawn is charged against `limits.max_bytes` before anything is drawn.
pub fn render_tiny_skia_with(
    scene: &Scene,
    options: &RenderOptions,
    limits: &Limits,
) -> Result<Image> {
    let (w, h, scale) = canvas_size(scene, options)?;
    let space = match options.color_space {
        ColorSpace::Srgb => sk::ColorSpace::Linear,
        ColorSpace::Linear => sk::ColorSpace::FullSRGBGamma,
    };
    let base_bytes = 4 * w as u64 * h as u64;
    check_bytes(base_bytes, limits, || format!("a {w} × {h} canvas"))?;
    let mut base = sk::Pixmap::new(w, h).ok_or_else(|| Error::Canvas(format!("{w} × {h}")))?;
    let display = display_list(scene, scale);
    let list = &display.commands;
    let (texels, texture_bytes) = Textures::needed(list);
    let base_bytes = base_bytes + texture_bytes;
    check_bytes(base_bytes, limits, || {
        format!("a {w} × {h} canvas and {texture_bytes} bytes of images")
    })?;
    let textures = Textures::new(&texels);
    let on = ((w, h), options.tolerance);
    let mut masks = ClipMasks::new(&display.clips, display.device, on, base_bytes);
    let make = |shape, transform, clip| {
        item(
            shape,
            transform,
            clip,
            options.tolerance,
            (w, h),
            space,
            &textures,
        )
    };
    let mut i = 0;
    while i < list.len() {
        match list[i] {
            Command::Draw {
                shape,
                transform,
                clip,
            } => {
                if let Some(item) = make(shape, transform, clip) {
                    masks.others = base_bytes;
                    fill(&mut base, &item, (0, 0), &mut masks, limits)?;
                }
                i += 1;
            }
            Command::PushLayer => {
                let end = matching_pop(list, i);
                let group = &list[i..=end];
                let items: Vec<Option<Item>> = group
                    .iter()
                    .map(|c| match *c {
                        Command::Draw {
                            shape,
                            transform,
                            clip,
                        } => make(shape, transform, clip),
                        _ => None,
                    })
                    .collect();
                let layers = layer_rects(group, &items, (w, h));
                let outlines: u64 = items
                    .iter()
                    .flatten()
                    .map(|it| 8 * it.path.points().len() as u64 + it.path.verbs().len() as u64)
                    .sum();
                let peak = base_bytes + outlines + peak_layer_bytes(group, &layers);
                check_bytes(peak, limits, || {
                    let px = (peak - base_bytes - outlines) / 4;
                    format!("group layers of {px} pixels alive at once")
                })?;
                masks.others = peak;
                draw_group(group, &items, &layers, &mut base, &mut masks, limits)?;
                i = end + 1;
            }
            // Layers are balanced, every pop is consumed with its push; masks are inside
            // their group's layer.
            Command::PopLayer(..) | Command::PushMask | Command::PopMask(_) => i += 1,
        }
    }
    Ok(image_from_pixmap(&base))
}

/// Refuse `bytes` over the budget.
fn check_bytes(bytes: u64, limits: &Limits, what: impl Fn() -> String) -> Result<()> {
    if bytes > limits.max_bytes {
        return Err(Error::Canvas(format!(
            "{} would take tiny-skia's pixmaps to {} MiB, over the memory budget of {} MiB",
            what(),
            bytes.div_ceil(1 << 20),
            limits.max_bytes.div_ceil(1 << 20)
        )));
    }
    Ok(())
}

/// The index of the `PopLayer` closing the `PushLayer` at `start`.
fn matching_pop(list: &[Command], start: usize) -> usize {
    let mut depth = 0usize;
    for (i, c) in list.iter().enumerate().skip(start) {
        match c {
            Command::PushLayer | Command::PushMask => depth += 1,
            Command::PopLayer(..) | Command::PopMask(_) => {
                depth -= 1;
                if depth == 0 {
                    return i;
                }
            }
            Command::Draw { .. } => {}
        }
    }
    list.len() - 1
}

/// For each `PushLayer` of `group`, the canvas rectangle its layer covers (empty when
/// nothing in it can show; the whole `canvas` when an item drawn straight into it has a
/// clip path, whose mask covers the canvas).
fn layer_rects(group: &[Command], items: &[Option<Item>], canvas: (u32, u32)) -> Vec<PixelRect> {
    // (content bounds, whether an item drawn straight into this layer is clipped, index)
    let mut open: Vec<(PixelRect, bool, usize)> = Vec::new();
    let mut masked = vec![false; group.len()];
    let mut rects = vec![PixelRect::EMPTY; group.len()];
    for (i, c) in group.iter().enumerate() {
        match c {
            Command::PushLayer => open.push((PixelRect::EMPTY, false, i)),
            // A mask layer takes its group's rectangle (see `draw_group`); what the mask
            // content draws outside it never shows.
            Command::PushMask | Command::PopMask(_) => {}
            Command::Draw { .. } => {
                if let (Some(top), Some(item)) = (open.last_mut(), &items[i]) {
                    top.0 = top.0.union(item.pixels);
                    top.1 |= item.clipped && !item.pixels.is_empty();
                    masked[top.2] |= item.clip.is_some() && !item.pixels.is_empty();
                }
            }
            Command::PopLayer(..) => {
                let Some((bounds, clipped, at)) = open.pop() else {
                    continue;
                };
                rects[at] = match (bounds.is_empty(), clipped) {
                    (true, _) => PixelRect::EMPTY,
                    _ if masked[at] => PixelRect {
                        x0: 0,
                        y0: 0,
                        x1: canvas.0,
                        y1: canvas.1,
                    },
                    (false, true) => PixelRect {
                        x0: 0,
                        y0: 0,
                        ..bounds
                    },
                    (false, false) => bounds,
                };
                if let Some(parent) = open.last_mut() {
                    parent.0 = parent.0.union(bounds);
                }
            }
        }
    }
    rects
}

/// The most bytes of group layers alive at once while `group` is drawn.
fn peak_layer_bytes(group: &[Command], layers: &[PixelRect]) -> u64 {
    let (mut live, mut peak, mut stack) = (0u64, 0u64, Vec::new());
    for (i, c) in group.iter().enumerate() {
        match c {
            Command::PushLayer => {
                let bytes = 4 * layers[i].pixels();
                live += bytes;
                peak = peak.max(live);
                stack.push(bytes);
            }
            Command::PushMask => {
                // The size of the group it masks.
                let bytes = stack.last().copied().unwrap_or(0);
                live += bytes;
                peak = peak.max(live);
                stack.push(bytes);
            }
            Command::PopLayer(..) | Command::PopMask(_) => live -= stack.pop().unwrap_or(0),
            Command::Draw { .. } => {}
        }
    }
    peak
}

/// tiny-skia's name for a blend mode.
fn blend_mode(mode: BlendMode) -> sk::BlendMode {
    use sk::BlendMode as S;
    use BlendMode as B;
    match mode {
        B::Normal => S::SourceOver,
        B::Multiply => S::Multiply,
        B::Screen => S::Screen,
        B::Overlay => S::Overlay,
        B::Darken => S::Darken,
        B::Lighten => S::Lighten,
        B::ColorDodge => S::ColorDodge,
        B::ColorBurn => S::ColorBurn,
        B::HardLight => S::HardLight,
        B::SoftLight => S::SoftLight,
        B::Difference => S::Difference,
        B::Exclusion => S::Exclusion,
        B::Hue => S::Hue,
        B::Saturation => S::Saturation,
        B::Color => S::Color,
        B::Luminosity => S::Luminosity,
    }
}

/// Draw one top-level group (from its `PushLayer` to its `PopLayer`) onto `base`.
fn draw_group(
    group: &[Command],
    items: &[Option<Item>],
    layers: &[PixelRect],
    base: &mut sk::Pixmap,
    masks: &mut ClipMasks,
    limits: &Limits,
) -> Result<()> {
    // The open layers with their origin on the canvas; `None` for a layer nothing shows in.
    let mut open: Vec<Option<(sk::Pixmap, (u32, u32))>> = Vec::new();
    for (i, c) in group.iter().enumerate() {
        match *c {
            Command::PushLayer => {
                let r = layers[i];
                // No larger than the canvas, which tiny-skia did allocate.
                let layer = if r.is_empty() {
                    None
                } else {
                    sk::Pixmap::new(r.x1 - r.x0, r.y1 - r.y0).map(|p| (p, (r.x0, r.y0)))
                };
                open.push(layer);
            }
            Command::Draw { .. } => {
                if let (Some(Some((pixmap, origin))), Some(item)) = (open.last_mut(), &items[i]) {
                    fill(pixmap, item, *origin, masks, limits)?;
                }
            }
            Command::PushMask => {
                // The mask takes its group's rectangle.
                let layer = match open.last() {
                    Some(Some((group, origin))) => {
                        sk::Pixmap::new(group.width(), group.height()).map(|p| (p, *origin))
                    }
                    _ => None,
                };
                open.push(layer);
            }
            Command::PopMask(kind) => {
                let mask = open.pop().flatten();
                if let Some(Some((group, _))) = open.last_mut() {
                    match mask {
                        Some((mask, _)) => {
                            let kind = match kind {
                                MaskKind::Luminance => sk::MaskType::Luminance,
                                MaskKind::Alpha => sk::MaskType::Alpha,
                            };
                            group.apply_mask(&sk::Mask::from_pixmap(mask.as_ref(), kind));
                        }
                        None => group.fill(sk::Color::TRANSPARENT),
                    }
                }
            }
            Command::PopLayer(opacity, mode) => {
                let Some(Some((top, origin))) = open.pop() else {
                    continue;
                };
                let (below, at) = match open.last_mut() {
                    Some(Some((pixmap, at))) => (pixmap, *at),
                    // A parent's bounds hold its children's, so an empty parent has no
                    // drawn child; only the base remains.
                    Some(None) => continue,
                    None => (&mut *base, (0, 0)),
                };
                let paint = sk::PixmapPaint {
                    opacity,
                    blend_mode: blend_mode(mode),
                    ..Default::default()
                };
                let (dx, dy) = (origin.0 as i32 - at.0 as i32, origin.1 as i32 - at.1 as i32);
                below.draw_pixmap(
                    dx,
                    dy,
                    top.as_ref(),
                    &paint,
                    sk::Transform::identity(),
                    None,
                );
            }
        }
    }
    Ok(())
}

/// Render SVG text with resvg at the canvas size `options` gives for `scene`, with the
/// default [`Limits`]. See [`render_resvg_with`].
#[cfg(feature = "svg")]
pub fn render_resvg(svg_text: &str, scene: &Scene, options: &RenderOptions) -> Result<Image> {
    render_resvg_with(svg_text, scene, options, &Limits::of(options))
}

/// Render SVG text with resvg at the canvas size `options` gives for `scene` (the same
/// document parsed by our reader), so both methods produce the same pixel grid.
///
/// Nothing but `svg_text` is read: `<image>` elements that name files or URLs draw nothing,
/// embedded (`data:`) images are capped in size. Before resvg draws, the document's
/// expanded size and the tree's pixel buffers and work are estimated the way resvg 0.49
/// renders it, and a document over a bound is refused with [`Error::Svg`] naming it (see
/// the module `resvg_bounds` for the bounds and what is still not bounded).
#[cfg(feature = "svg")]
pub fn render_resvg_with(
    svg_text: &str,
    scene: &Scene,
    options: &RenderOptions,
    limits: &Limits,
) -> Result<Image> {
    use resvg::usvg;
    let (w, h, _) = canvas_size(scene, options)?;
    let refused = |why: String| Error::Svg(format!("resvg: {why}"));
    let resolver = resvg_bounds::Resolver::default();
    // usvg and resvg are third-party code on hostile input: a panic in either is reported
    // as an error.
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let doc = roxmltree::Document::parse_with_options(svg_text, resvg_bounds::xml_options())
            .map_err(|e| e.to_string())?;
        resvg_bounds::check_expansion(&doc, resvg_bounds::MAX_EXPANSION_DEPTH)?;
        usvg::Tree::from_xmltree(&doc, &resolver.options()).map_err(|e| e.to_string())
    }));
    let tree = match parsed {
        Ok(Ok(tree)) => tree,
        Ok(Err(why)) => return Err(refused(resolver.refusal().unwrap_or(why))),
        Err(_) => return Err(refused("usvg failed on this document (it panicked)".into())),
    };
    if let Some(why) = resolver.refusal() {
        return Err(refused(why));
    }
    let size = tree.size();
    let transform = sk::Transform::from_scale(w as f32 / size.width(), h as f32 / size.height());
    resvg_bounds::check_tree(&tree, transform, w, h, limits.max_bytes).map_err(refused)?;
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
