//! Check 3, rendering: the pixel buffers and work of resvg's render, walked before it runs.

use super::{
    Refusal, MAX_BLUR_STD_DEV, MAX_IMAGE_PIXELS, MAX_MASK_DEPTH, MAX_PATTERN_TILE_PIXELS, MAX_WORK,
};
use resvg::tiny_skia::{IntRect, Rect, Transform};
use resvg::usvg;
use usvg::filter::Kind;

/// Work charged for visiting a node, over its pixels (resvg's fixed cost per path).
const NODE_WORK: u64 = 64;

/// Work per path point (tiny-skia's edge building).
const POINT_WORK: u64 = 4;

/// Work per dash (tiny-skia cuts the path and strokes each piece).
const DASH_WORK: u64 = 64;

/// tiny-skia's limit on the dashes of one path.
const MAX_DASHES: f32 = 1e6;

/// Work per pixel of a path's bounding box, for each of fill and stroke (measured: two).
const AREA_WORK: u64 = 2;

/// Check that resvg can render `tree` onto a `width × height` canvas under `transform`
/// within `max_bytes` of pixel buffers alive at once and the other bounds of this module.
pub(crate) fn check_tree(
    tree: &usvg::Tree,
    transform: Transform,
    width: u32,
    height: u32,
    max_bytes: u64,
) -> Result<(), Refusal> {
    let mut walk = Walk {
        max_bytes,
        live: 0,
        work: 0,
        mask_depth: 0,
    };
    walk.alloc(pixels(width, height), 4, || "the canvas".into())?;
    walk.nodes(
        tree.root(),
        max_filter_bbox(width, height),
        transform,
        (width, height),
    )
}

/// The running totals of a walk over the tree in resvg's render order.
struct Walk {
    max_bytes: u64,
    /// Bytes of pixel buffers alive at this point of the render.
    live: u64,
    work: u64,
    mask_depth: u32,
}

fn pixels(w: u32, h: u32) -> u64 {
    w as u64 * h as u64
}

/// Whether tiny-skia would allocate a `w × h` pixmap (resvg skips a layer it refuses).
fn allocatable(w: u32, h: u32) -> bool {
    w > 0 && h > 0 && w <= i32::MAX as u32 / 4 && h <= i32::MAX as u32
}

fn mib(bytes: u64) -> u64 {
    bytes.div_ceil(1 << 20)
}

impl Walk {
    /// Charge a buffer of `px` pixels, `bpp` bytes each, alive until [`Walk::free`];
    /// returns its size in bytes.
    fn alloc(&mut self, px: u64, bpp: u64, what: impl Fn() -> String) -> Result<u64, Refusal> {
        let bytes = px.saturating_mul(bpp);
        self.live = self.live.saturating_add(bytes);
        if self.live > self.max_bytes {
            return Err(format!(
                "{} would take the pixel buffers resvg holds at once to {} MiB, over the \
                 memory budget of {} MiB",
                what(),
                mib(self.live),
                mib(self.max_bytes)
            ));
        }
        self.charge(px, what)?;
        Ok(bytes)
    }

    fn free(&mut self, bytes: u64) {
        self.live -= bytes;
    }

    /// Charge `units` of pixel work.
    fn charge(&mut self, units: u64, what: impl Fn() -> String) -> Result<(), Refusal> {
        self.work = self.work.saturating_add(units);
        if self.work > MAX_WORK {
            return Err(format!(
                "{}: the render would take over {MAX_WORK} pixel operations (the work limit)",
                what()
            ));
        }
        Ok(())
    }

    fn nodes(
        &mut self,
        group: &usvg::Group,
        ctx: IntRect,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        for node in group.children() {
            self.charge(NODE_WORK, || "the number of elements".into())?;
            match node {
                usvg::Node::Group(g) => self.group(g, ctx, ts, target)?,
                usvg::Node::Path(p) => self.path(p, ctx, ts, target)?,
                usvg::Node::Image(i) => self.image(i, ts, target)?,
                usvg::Node::Text(t) => self.group(t.flattened(), ctx, ts, target)?,
            }
        }
        Ok(())
    }

    /// resvg's `render_group` and `render_layer`: an isolated group gets a layer the size
    /// of its layer bounding box, clamped to `ctx`, then filters, clip path and mask.
    fn group(
        &mut self,
        group: &usvg::Group,
        ctx: IntRect,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        let ts = ts.pre_concat(group.transform());
        if !group.should_isolate() {
            return self.nodes(group, ctx, ts, target);
        }
        let filtered = !group.filters().is_empty();
        let rest = if filtered {
            let sx = ts.sx.hypot(ts.ky);
            let sy = ts.kx.hypot(ts.sy);
            Transform::from_row(ts.sx / sx, ts.ky / sx, ts.kx / sy, ts.sy / sy, 0.0, 0.0)
        } else {
            Transform::identity()
        };
        // Each `None` below is a place where resvg draws nothing for the group.
        let Some(inv_rest) = rest.invert() else {
            return Ok(());
        };
        let Some(max_bbox) = ctx
            .to_rect()
            .transform(inv_rest)
            .and_then(|r| r.round_out())
        else {
            return Ok(());
        };
        let ts = inv_rest.pre_concat(ts);
        let Some(bbox) = group.layer_bounding_box().transform(ts) else {
            return Ok(());
        };
        let ibbox = if filtered {
            IntRect::from_xywh(
                bbox.x().floor() as i32,
                bbox.y().floor() as i32,
                bbox.width().ceil().max(1.0) as u32,
                bbox.height().ceil().max(1.0) as u32,
            )
        } else {
            (|| {
                IntRect::from_xywh(
                    (bbox.x().floor() as i32).checked_sub(2)?,
                    (bbox.y().floor() as i32).checked_sub(2)?,
                    (bbox.width().ceil() as u32).checked_add(4)?,
                    (bbox.height().ceil() as u32).checked_add(4)?,
                )
            })()
        };
        let Some(ibbox) = ibbox.and_then(|r| fit_to_rect(r, max_bbox)) else {
            return Ok(());
        };
        let (w, h) = (ibbox.width(), ibbox.height());
        if !allocatable(w, h) {
            return Ok(());
        }
        let layer_ts =
            Transform::from_translate(-ibbox.x() as f32, -ibbox.y() as f32).pre_concat(ts);
        let layer = self.alloc(pixels(w, h), 4, || format!("a {w} × {h} group layer"))?;
        self.nodes(group, max_bbox, layer_ts, (w, h))?;
        for filter in group.filters() {
            self.filter(filter, layer_ts, (w, h))?;
        }
        if let Some(clip) = group.clip_path() {
            self.clip(clip, layer_ts, (w, h))?;
        }
        if let Some(mask) = group.mask() {
            self.mask(mask, max_bbox, layer_ts, (w, h))?;
        }
        // Drawn onto the parent with a pattern shader.
        self.charge(2 * pixels(w, h), || format!("a {w} × {h} group layer"))?;
        self.free(layer);
        Ok(())
    }

    /// A path: its bounding box on the target for each of fill and stroke, and a pattern
    /// tile for each that paints with a pattern.
    fn path(
        &mut self,
        path: &usvg::Path,
        ctx: IntRect,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        if !path.is_visible() {
            return Ok(());
        }
        let area = path
            .stroke_bounding_box()
            .transform(ts)
            .map_or(0, |r| covered(r, target));
        let points = path.data().points().len() as u64;
        let paints = [
            path.fill().map(|f| f.paint()),
            path.stroke().map(|s| s.paint()),
        ];
        // tiny-skia dashes in user space and gives up on a path past 10⁶ dashes.
        let dashes = match path.stroke().and_then(|s| s.dasharray()) {
            Some(array) => {
                let length: f32 = path
                    .data()
                    .points()
                    .windows(2)
                    .map(|p| p[0].distance(p[1]))
                    .sum();
                let interval: f32 = array.iter().sum();
                let count = length * (array.len() / 2) as f32 / interval;
                if count.is_finite() {
                    count.min(MAX_DASHES) as u64
                } else {
                    0
                }
            }
            None => 0,
        };
        self.charge(DASH_WORK * dashes, || "the dashes of the strokes".into())?;
        for paint in paints.into_iter().flatten() {
            let tile = match paint {
                usvg::Paint::Pattern(p) => self.pattern(p, ctx, ts)?,
                _ => 0,
            };
            self.charge(AREA_WORK * area + POINT_WORK * points, || {
                "the area of the paths".into()
            })?;
            self.free(tile);
        }
        Ok(())
    }

    /// resvg's `render_pattern_pixmap`: one tile at the device scale, rendered for each
    /// path that paints with it. Returns the tile's bytes, alive while the path is filled.
    fn pattern(
        &mut self,
        pattern: &usvg::Pattern,
        ctx: IntRect,
        ts: Transform,
    ) -> Result<u64, Refusal> {
        let (sx, sy) = ts.pre_concat(pattern.transform()).get_scale();
        let rect = pattern.rect();
        // The casts saturate as resvg's do.
        let (w, h) = (
            (rect.width() * sx).round() as u32,
            (rect.height() * sy).round() as u32,
        );
        let px = pixels(w, h);
        if px > MAX_PATTERN_TILE_PIXELS {
            return Err(format!(
                "a pattern tile of {w} × {h} device pixels is over the limit of \
                 {MAX_PATTERN_TILE_PIXELS} pixels"
            ));
        }
        // A tile under one pixel is skipped by resvg (and so is the fill); the number of
        // tiles costs nothing, the tile repeats in a shader.
        if !allocatable(w, h) {
            return Ok(0);
        }
        let tile = self.alloc(px, 4, || format!("a {w} × {h} pattern tile"))?;
        self.nodes(pattern.root(), ctx, Transform::from_scale(sx, sy), (w, h))?;
        Ok(tile)
    }

    /// resvg's `image::render`: a nested SVG renders into a pixmap the size of the target;
    /// a raster image is decoded into a pixmap of its size (and, for JPEG, GIF and WebP, a
    /// decoder buffer of as much again), drawn as a pattern over its rectangle.
    fn image(
        &mut self,
        image: &usvg::Image,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        let usvg::ImageKind::SVG(tree) = image.kind() else {
            let size = image.size();
            let px = size.width() as f64 * size.height() as f64;
            if px > MAX_IMAGE_PIXELS as f64 {
                return Err(format!(
                    "an embedded image of {} × {} pixels is over the limit of \
                     {MAX_IMAGE_PIXELS} pixels",
                    size.width(),
                    size.height()
                ));
            }
            if !image.is_visible() {
                return Ok(());
            }
            let what = || format!("a {} × {} image", size.width(), size.height());
            let decoded = self.alloc(px as u64, 8, what)?;
            self.charge(px as u64 + pixels(target.0, target.1), what)?;
            self.free(decoded);
            return Ok(());
        };
        if !image.is_visible() {
            return Ok(());
        }
        let (w, h) = target;
        let sub = self.alloc(pixels(w, h), 4, || "an embedded SVG image".into())?;
        self.nodes(tree.root(), max_filter_bbox(w, h), ts, target)?;
        self.charge(pixels(w, h), || "an embedded SVG image".into())?;
        self.free(sub);
        Ok(())
    }

    /// resvg's `clip::apply`: a layer-sized pixmap, another for each clipped group inside,
    /// and the clip path's own clip path while it is alive.
    fn clip(
        &mut self,
        clip: &usvg::ClipPath,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        let (w, h) = target;
        let what = || format!("a {w} × {h} clip path");
        let layer = self.alloc(pixels(w, h), 4, what)?;
        self.clip_children(clip.root(), ts.pre_concat(clip.transform()), target)?;
        if let Some(inner) = clip.clip_path() {
            self.clip(inner, ts, target)?;
        }
        let mask = self.alloc(pixels(w, h), 1, what)?;
        self.charge(2 * pixels(w, h), what)?;
        self.free(mask);
        self.free(layer);
        Ok(())
    }

    fn clip_children(
        &mut self,
        group: &usvg::Group,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        for node in group.children() {
            self.charge(NODE_WORK, || "the number of elements".into())?;
            match node {
                usvg::Node::Path(p) if p.is_visible() => {
                    let area = p
                        .bounding_box()
                        .transform(ts)
                        .map_or(0, |r| covered(r, target));
                    let points = p.data().points().len() as u64;
                    self.charge(AREA_WORK * area + POINT_WORK * points, || {
                        "the area of the paths".into()
                    })?;
                }
                usvg::Node::Text(t) => self.clip_children(t.flattened(), ts, target)?,
                usvg::Node::Group(g) => {
                    let ts = ts.pre_concat(g.transform());
                    match g.clip_path() {
                        Some(clip) => {
                            let (w, h) = target;
                            let what = || format!("a {w} × {h} clipped group in a clip path");
                            let layer = self.alloc(pixels(w, h), 4, what)?;
                            self.clip_children(g, ts, target)?;
                            self.clip(clip, ts, target)?;
                            self.charge(pixels(w, h), what)?;
                            self.free(layer);
                        }
                        None => self.clip_children(g, ts, target)?,
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// resvg's `mask::apply`: a layer-sized pixmap and coverage mask for the mask content,
    /// then the mask's own mask while they are alive.
    fn mask(
        &mut self,
        mask: &usvg::Mask,
        ctx: IntRect,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        let (w, h) = target;
        if self.mask_depth >= MAX_MASK_DEPTH {
            return Err(format!("masks nested more than {MAX_MASK_DEPTH} deep"));
        }
        self.mask_depth += 1;
        let what = || format!("a {w} × {h} mask");
        if mask.root().children().is_empty() {
            self.charge(pixels(w, h), what)?;
        } else {
            let content = self.alloc(pixels(w, h), 4, what)?;
            let coverage = self.alloc(pixels(w, h), 1, what)?;
            self.nodes(mask.root(), ctx, ts, target)?;
            self.charge(2 * pixels(w, h), what)?;
            self.free(coverage);
            if let Some(inner) = mask.mask() {
                self.mask(inner, ctx, ts, target)?;
            }
            let alpha = self.alloc(pixels(w, h), 1, what)?;
            self.charge(2 * pixels(w, h), what)?;
            self.free(alpha);
            self.free(content);
        }
        self.mask_depth -= 1;
        Ok(())
    }

    /// resvg's `filter::apply`: the filter region (clamped to the layer), a result kept for
    /// every primitive until the filter ends, and each primitive's own work.
    fn filter(
        &mut self,
        filter: &usvg::filter::Filter,
        ts: Transform,
        target: (u32, u32),
    ) -> Result<(), Refusal> {
        let (w, h) = target;
        let source = IntRect::from_xywh(0, 0, w, h);
        let Some(region) = filter.rect().transform(ts) else {
            return Ok(());
        };
        // resvg's `to_int_rect` unwraps: a region past i32 would panic inside it.
        let region = int_rect(region.to_rect()).ok_or_else(|| {
            "a filter region beyond the range of resvg's integer rectangles".to_string()
        })?;
        let Some(region) = source.and_then(|s| fit_to_rect(region, s)) else {
            return Ok(());
        };
        let (rw, rh) = (region.width(), region.height());
        let r = pixels(rw, rh);
        let count = filter.primitives().len();
        let what =
            |kind: &str| format!("a filter of {count} primitives on a {rw} × {rh} region ({kind})");
        let mut held = 0;
        if Some(region) != source {
            held += self.alloc(r, 4, || what("the source"))?;
        }
        let ts = ts.post_translate(-region.x() as f32, -region.y() as f32);
        let (sx, sy) = ts.get_scale();
        for primitive in filter.primitives() {
            let Some(subregion) = primitive.rect().transform(ts) else {
                break;
            };
            let subregion = int_rect(subregion.to_rect()).ok_or_else(|| {
                "a filter primitive region beyond the range of resvg's integer rectangles"
                    .to_string()
            })?;
            let (name, per_pixel) = primitive_work(primitive.kind(), sx, sy, (rw, rh))?;
            // Inputs copied, a colour-space copy and the output: three region-sized
            // buffers at most besides the results kept.
            let transient = self.alloc(r, 3 * 4, || what(&name))?;
            self.charge(r.saturating_mul(per_pixel), || what(&name))?;
            if let Kind::Image(fe) = primitive.kind() {
                let ctx = IntRect::from_xywh(0, 0, rw, rh).expect("a non-empty region");
                let image_ts = Transform::from_row(
                    sx,
                    0.0,
                    0.0,
                    sy,
                    subregion.x() as f32,
                    subregion.y() as f32,
                );
                self.nodes(fe.root(), ctx, image_ts, (rw, rh))?;
            }
            self.free(transient);
            held += self.alloc(r, 4, || what(&name))?;
        }
        self.charge(pixels(w, h), || what("the result"))?;
        self.free(held);
        Ok(())
    }
}

/// Work per region pixel every primitive costs: input copies and the conversions to and
/// from linear RGB (measured: a flood costs about 50 copies of a pixel).
const PRIMITIVE_WORK: u64 = 48;

/// The work per region pixel of one filter primitive (a pixel written is 1, measured on
/// resvg 0.49), and what it is, for a refusal.
fn primitive_work(
    kind: &Kind,
    sx: f32,
    sy: f32,
    (rw, rh): (u32, u32),
) -> Result<(String, u64), Refusal> {
    let blur = |name: &str, dx: f32, dy: f32| {
        let (dx, dy) = (dx * sx, dy * sy);
        let d = dx.max(dy);
        // NaN is refused too.
        if d.is_nan() || d > MAX_BLUR_STD_DEV {
            return Err(format!(
                "{name} standard deviation {} device pixels is over the limit of {}",
                number(d),
                number(MAX_BLUR_STD_DEV)
            ));
        }
        // Box blur (three passes each way) or IIR: independent of the deviation.
        Ok((format!("{name} standard deviation {}", number(d)), 128))
    };
    let (name, work) = match kind {
        Kind::Morphology(fe) => {
            // resvg rounds the device radii and clamps them to the region.
            let rx = ((fe.radius_x().get() * sx).round() as u32).min(rw - 1) as u64;
            let ry = ((fe.radius_y().get() * sy).round() as u32).min(rh - 1) as u64;
            let name = format!("feMorphology radius {rx} × {ry} device pixels");
            (name, (2 * rx + 1) * (2 * ry + 1))
        }
        // Four channels, each a noise lookup per octave.
        Kind::Turbulence(fe) => (
            format!("feTurbulence numOctaves {}", fe.num_octaves()),
            32 * fe.num_octaves() as u64,
        ),
        Kind::ConvolveMatrix(fe) => {
            let m = fe.matrix();
            let name = format!("feConvolveMatrix order {} × {}", m.columns(), m.rows());
            (name, 4 * m.rows() as u64 * m.columns() as u64)
        }
        Kind::GaussianBlur(fe) => {
            blur("feGaussianBlur", fe.std_dev_x().get(), fe.std_dev_y().get())?
        }
        Kind::DropShadow(fe) => {
            let (name, w) = blur("feDropShadow", fe.std_dev_x().get(), fe.std_dev_y().get())?;
            (name, w + 16)
        }
        Kind::DiffuseLighting(_) => ("feDiffuseLighting".into(), 96),
        Kind::SpecularLighting(_) => ("feSpecularLighting".into(), 96),
        Kind::Merge(fe) => (
            format!("feMerge of {} inputs", fe.inputs().len()),
            16 * fe.inputs().len() as u64,
        ),
        Kind::DisplacementMap(_) => ("feDisplacementMap".into(), 16),
        Kind::Image(_) => ("feImage".into(), 0),
        Kind::Blend(_) => ("feBlend".into(), 0),
        Kind::ColorMatrix(_) => ("feColorMatrix".into(), 0),
        Kind::ComponentTransfer(_) => ("feComponentTransfer".into(), 0),
        Kind::Composite(_) => ("feComposite".into(), 0),
        Kind::Flood(_) => ("feFlood".into(), 0),
        Kind::Offset(_) => ("feOffset".into(), 0),
        Kind::Tile(_) => ("feTile".into(), 0),
    };
    Ok((name, PRIMITIVE_WORK + work))
}

/// A number for a message: as is when short, in exponent form when huge.
fn number(v: f32) -> String {
    if v.abs() < 1e7 {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The pixels of `r` (device space) on a `target`-sized pixmap, rounded out.
fn covered(r: Rect, (w, h): (u32, u32)) -> u64 {
    let x0 = r.left().floor().clamp(0.0, w as f32) as u64;
    let x1 = r.right().ceil().clamp(0.0, w as f32) as u64;
    let y0 = r.top().floor().clamp(0.0, h as f32) as u64;
    let y1 = r.bottom().ceil().clamp(0.0, h as f32) as u64;
    x1.saturating_sub(x0) * y1.saturating_sub(y0)
}

/// tiny-skia's `NonZeroRect::to_int_rect`, returning `None` where that one panics.
fn int_rect(r: Rect) -> Option<IntRect> {
    IntRect::from_xywh(
        r.x().floor() as i32,
        r.y().floor() as i32,
        (r.width().ceil() as u32).max(1),
        (r.height().ceil() as u32).max(1),
    )
}

/// resvg's `geom::fit_to_rect`: `r` clamped to `bounds`.
fn fit_to_rect(r: IntRect, bounds: IntRect) -> Option<IntRect> {
    IntRect::from_ltrb(
        r.left().max(bounds.left()),
        r.top().max(bounds.top()),
        r.right().min(bounds.right()),
        r.bottom().min(bounds.bottom()),
    )
}

/// resvg's `max_filter_bbox`: the canvas grown by twice its size on each side.
fn max_filter_bbox(width: u32, height: u32) -> IntRect {
    IntRect::from_xywh(
        i32::try_from(width).unwrap_or(i32::MAX).saturating_mul(-2),
        i32::try_from(height).unwrap_or(i32::MAX).saturating_mul(-2),
        width.saturating_mul(5),
        height.saturating_mul(5),
    )
    .unwrap_or_else(|| {
        IntRect::from_ltrb(i32::MIN / 2, i32::MIN / 2, i32::MAX / 2, i32::MAX / 2)
            .expect("a valid rectangle")
    })
}
