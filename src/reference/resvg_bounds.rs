//! What `--method resvg` may read and spend, checked before resvg draws anything.
//!
//! Three checks, in the order a document meets them:
//!
//! 1. **Reading.** usvg's `<image>` resolver is replaced: string hrefs (paths, `file:` URLs,
//!    anything that is not a `data:` URL) resolve to nothing, so no file is opened, stat'ed or
//!    read; `data:` URLs are accepted up to [`MAX_EMBEDDED_IMAGE_BYTES`] decoded, nested SVG
//!    documents up to [`MAX_NESTED_SVG_DEPTH`] deep (each checked as in 2, with its share
//!    [`MAX_EMBEDDED_EXPANSION_DEPTH`] of the nesting depth). No resources directory is set
//!    and no font is loaded: this build has no usvg `text` feature, so there is no font
//!    database at all and text is not drawn.
//! 2. **Expansion.** usvg converts a mask, clip path, filter or pattern once for each element
//!    that references it when its units are `objectBoundingBox` (the default), and copies
//!    `<use>` targets, so masks whose content references the next mask twice grow
//!    exponentially inside `Tree::from_xmltree`, before any tree exists to inspect; each
//!    level of references is also a level of recursion in usvg and resvg. [`check_expansion`]
//!    counts the elements (and attribute bytes) the document has once every reference is
//!    expanded, and how deep they nest, and refuses more than [`MAX_EXPANDED_ELEMENTS`] or
//!    [`MAX_EXPANSION_DEPTH`].
//! 3. **Rendering.** [`check_tree`] walks the usvg tree the way resvg 0.49 renders it and
//!    adds up, before rendering, the pixel buffers each step allocates (group layers, masks,
//!    clip layers, filter results, pattern tiles, nested SVG images) and the work (pixels
//!    touched, weighted by the measured per-pixel cost of each filter primitive; dashes;
//!    path points; nodes). Refused: buffers alive at once over the byte budget, work over
//!    [`MAX_WORK`], masks nested over [`MAX_MASK_DEPTH`], pattern tiles over
//!    [`MAX_PATTERN_TILE_PIXELS`], raster images over [`MAX_IMAGE_PIXELS`] (by the size
//!    usvg reads from their header), blurs over [`MAX_BLUR_STD_DEV`] device pixels, filter
//!    regions past resvg's integer range (where it would panic).
//!
//! The walk follows resvg's code (layers the size of the group's layer bounds clamped to
//! its 5 × 5 canvas region, filter regions clamped to the layer, morphology radii clamped
//! to the region, pattern tiles at the device scale), and errs on the side of more: a path
//! is charged its whole bounding box, each filter primitive three transient copies of its
//! region besides the result it keeps. For nested layers it predicts the address space
//! resvg allocates (measured: 1857 MiB predicted, 1.80 GiB peak resident for eleven nested
//! layers at 2048²; resident memory can be lower, tiny-skia leaves untouched pages
//! unmapped).
//!
//! Not bounded here:
//! - usvg's parsing of the text into its own tree (roxmltree, CSS, `<use>` copies, which
//!   usvg caps at 1,000,000 nodes itself) — linear in the input after check 2 — and the
//!   checks themselves (linear; the walk stops at [`MAX_WORK`]);
//! - a `data:` URL is decoded by usvg before the resolver sees its size: at most the size of
//!   the input, which the caller bounds;
//! - raster images are never decoded (this build of resvg has no `raster-images`), so only
//!   their header is checked;
//! - the time is an estimate: the weights are measured on resvg 0.49 (about a nanosecond a
//!   unit on one unloaded core), a slower machine takes longer for the same work, and
//!   tiny-skia's path work (edge building, stroking) is charged by point count and
//!   bounding box, not by its exact cost;
//! - the model is resvg 0.49's: a later resvg that allocates differently needs this walk
//!   updated (the hostile tests would show it);
//! - the f32 output image (16 bytes a pixel) and the document text, as for every method.

use crate::pipeline::MAX_CANVAS_PIXELS;
use resvg::tiny_skia::{IntRect, Rect, Transform};
use resvg::usvg;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use usvg::filter::Kind;

/// The largest `data:` URL an `<image>` may embed, decoded (16 MiB).
pub const MAX_EMBEDDED_IMAGE_BYTES: usize = 16 << 20;

/// The largest raster image, in pixels, read from its header (the canvas limit).
pub const MAX_IMAGE_PIXELS: u64 = MAX_CANVAS_PIXELS;

/// How deep SVG images embedded as `data:` URLs may nest: each level is a recursive parse.
pub const MAX_NESTED_SVG_DEPTH: usize = 8;

/// Elements a document may have once usvg has expanded every reference (the figure usvg
/// uses for its own node limit).
pub const MAX_EXPANDED_ELEMENTS: u64 = 1_000_000;

/// Attribute bytes that count as one more element in [`check_expansion`].
pub const ATTRIBUTE_BYTES_PER_ELEMENT: u64 = 128;

/// How deep elements and the references between them may nest once expanded: usvg and
/// resvg recurse for each level, on the caller's stack.
pub const MAX_EXPANSION_DEPTH: usize = 1024;

/// [`MAX_EXPANSION_DEPTH`] for an SVG image embedded in a document: resvg renders it
/// inside the document's recursion, so the stack holds both.
pub const MAX_EMBEDDED_EXPANSION_DEPTH: usize = MAX_EXPANSION_DEPTH / MAX_NESTED_SVG_DEPTH;

/// References [`check_expansion`] follows at most: elements times style sheet references.
pub const MAX_EXPANSION_EDGES: u64 = 1 << 24;

/// How many masks may apply inside one another (a mask on a mask, or on content inside one).
pub const MAX_MASK_DEPTH: u32 = 16;

/// The largest pattern tile, in device pixels (the canvas limit).
pub const MAX_PATTERN_TILE_PIXELS: u64 = MAX_CANVAS_PIXELS;

/// The largest Gaussian blur standard deviation in device pixels; beyond it resvg's box
/// sizes overflow its integer arithmetic.
pub const MAX_BLUR_STD_DEV: f32 = (1 << 24) as f32;

/// The pixel work a render may take, in units of about one pixel written (about a
/// nanosecond: half a minute of resvg on one core).
pub const MAX_WORK: u64 = 1 << 35;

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

/// Why a document is refused, for an `Error::Svg`.
pub(super) type Refusal = String;

/// The `<image>` resolver and what it refused. A refusal cannot be returned through usvg,
/// so the first one is kept and reported once parsing is done.
#[derive(Default)]
pub(super) struct Resolver {
    refused: Mutex<Option<Refusal>>,
    depth: AtomicUsize,
}

impl Resolver {
    /// The first refusal, if any.
    pub(super) fn refusal(&self) -> Option<Refusal> {
        self.refused
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    fn refuse(&self, why: String) {
        let mut slot = self.refused.lock().unwrap_or_else(|e| e.into_inner());
        slot.get_or_insert(why);
    }

    /// usvg options that read nothing but the document: no resources directory, string
    /// hrefs resolve to nothing, `data:` URLs through [`Resolver::data`].
    pub(super) fn options(&self) -> usvg::Options<'_> {
        usvg::Options {
            resources_dir: None,
            image_href_resolver: usvg::ImageHrefResolver {
                resolve_data: Box::new(move |mime, data, opts| self.data(mime, data, opts)),
                // Paths, `file:` URLs and every other string: nothing is opened, not even
                // stat'ed (a FIFO would block, /dev/zero never ends).
                resolve_string: Box::new(|_, _| None),
            },
            ..usvg::Options::default()
        }
    }

    fn data(
        &self,
        mime: &str,
        data: Arc<Vec<u8>>,
        opts: &usvg::Options,
    ) -> Option<usvg::ImageKind> {
        if data.len() > MAX_EMBEDDED_IMAGE_BYTES {
            self.refuse(format!(
                "an embedded image of {} bytes is over the limit of {MAX_EMBEDDED_IMAGE_BYTES}",
                data.len()
            ));
            return None;
        }
        // Raster data stays encoded here; its size is checked from the header (usvg reads
        // it) in `check_tree`, before anything could decode it.
        let kind = match mime {
            "image/png" => Raster::Png,
            "image/jpg" | "image/jpeg" => Raster::Jpeg,
            "image/gif" => Raster::Gif,
            "image/webp" => Raster::Webp,
            "image/svg+xml" => Raster::None,
            "text/plain" => sniff(&data),
            _ => return None,
        };
        match kind {
            Raster::Png => Some(usvg::ImageKind::PNG(data)),
            Raster::Jpeg => Some(usvg::ImageKind::JPEG(data)),
            Raster::Gif => Some(usvg::ImageKind::GIF(data)),
            Raster::Webp => Some(usvg::ImageKind::WEBP(data)),
            Raster::None => self.nested_svg(&data, opts),
        }
    }

    /// An SVG image embedded in the document: parsed with the same resolver (usvg's nested
    /// options drop string hrefs as well), after the same expansion check.
    fn nested_svg(&self, data: &[u8], opts: &usvg::Options) -> Option<usvg::ImageKind> {
        let depth = self.depth.fetch_add(1, Ordering::SeqCst) + 1;
        let tree = if depth > MAX_NESTED_SVG_DEPTH {
            self.refuse(format!(
                "SVG images embedded more than {MAX_NESTED_SVG_DEPTH} deep"
            ));
            None
        } else {
            let checked = std::str::from_utf8(data)
                .ok()
                .and_then(|text| roxmltree::Document::parse_with_options(text, xml_options()).ok())
                .map(|doc| check_expansion(&doc, MAX_EMBEDDED_EXPANSION_DEPTH));
            match checked {
                Some(Err(why)) => {
                    self.refuse(format!("an embedded SVG image: {why}"));
                    None
                }
                // Not XML: usvg would fail on it as well.
                None => None,
                Some(Ok(())) => usvg::Tree::from_data_nested(data, opts).ok(),
            }
        };
        self.depth.fetch_sub(1, Ordering::SeqCst);
        tree.map(usvg::ImageKind::SVG)
    }
}

/// What a `text/plain` data URL holds, by its magic bytes (as usvg decides).
enum Raster {
    Png,
    Jpeg,
    Gif,
    Webp,
    /// Anything else is tried as SVG.
    None,
}

fn sniff(data: &[u8]) -> Raster {
    if data.starts_with(b"\x89PNG\r\n\x1a\n") {
        Raster::Png
    } else if data.starts_with(&[0xff, 0xd8, 0xff]) {
        Raster::Jpeg
    } else if data.starts_with(b"GIF87a") || data.starts_with(b"GIF89a") {
        Raster::Gif
    } else if data.len() >= 12 && &data[..4] == b"RIFF" && &data[8..12] == b"WEBP" {
        Raster::Webp
    } else {
        Raster::None
    }
}

/// The XML options usvg's own `Tree::from_str` uses.
pub(super) fn xml_options<'a>() -> roxmltree::ParsingOptions<'a> {
    roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    }
}

/// Elements usvg converts only where they are referenced (or, for `defs`, whose content
/// it converts only that way): met as a child, each counts as one element.
const RESOURCES: &[&str] = &[
    "defs",
    "clipPath",
    "mask",
    "marker",
    "pattern",
    "symbol",
    "filter",
    "linearGradient",
    "radialGradient",
];

/// Refuse a document whose expansion is over [`MAX_EXPANDED_ELEMENTS`] or nested deeper
/// than `max_depth` ([`MAX_EXPANSION_DEPTH`] for a document, [`MAX_EMBEDDED_EXPANSION_DEPTH`]
/// for an SVG image inside one): the size and depth of the tree usvg builds when each
/// reference (`url(#id)` in any attribute, `href="#id"`) is replaced by a copy of what it
/// names. An element counts one, plus one for each [`ATTRIBUTE_BYTES_PER_ELEMENT`] bytes of
/// its attribute values (path data is parsed for each copy).
///
/// Counted over the reference graph with memoisation, so the count is linear in the
/// document; a reference back into an element still being counted adds nothing (usvg drops
/// recursive references). References in `<style>` sheets are charged to every element, as
/// if each selector matched everything; the edges walked are capped at
/// [`MAX_EXPANSION_EDGES`] so that this stays linear too.
pub(super) fn check_expansion(doc: &roxmltree::Document, max_depth: usize) -> Result<(), Refusal> {
    use roxmltree::NodeId;
    let ids: std::collections::HashMap<&str, NodeId> = doc
        .descendants()
        .filter_map(|n| n.attribute("id").map(|id| (id, n.id())))
        .collect();
    let mut sheet: Vec<NodeId> = doc
        .descendants()
        .filter(|n| n.has_tag_name("style"))
        .flat_map(|n| n.children().filter_map(|t| t.text()))
        .flat_map(url_refs)
        .filter_map(|id| ids.get(id).copied())
        .collect();
    sheet.sort_unstable_by_key(|id| id.get_usize());
    sheet.dedup();
    let is_resource = |n: &roxmltree::Node| RESOURCES.contains(&n.tag_name().name());
    // An element's own weight, and what it expands into: the children usvg converts in
    // place, then the references in its attributes.
    let own = |n: roxmltree::Node| -> (u64, Vec<NodeId>) {
        let attribute_bytes: usize = n.attributes().map(|a| a.value().len()).sum();
        let mut weight = 1 + attribute_bytes as u64 / ATTRIBUTE_BYTES_PER_ELEMENT;
        let mut next = Vec::new();
        for c in n.children().filter(|c| c.is_element()) {
            if is_resource(&c) {
                weight += 1;
            } else {
                next.push(c.id());
            }
        }
        for a in n.attributes() {
            let local = match a.name() {
                "href" => a.value().strip_prefix('#'),
                _ => None,
            };
            let refs = local.into_iter().chain(url_refs(a.value()));
            next.extend(refs.filter_map(|id| ids.get(id).copied()));
        }
        (weight, next)
    };

    #[derive(Clone, Copy)]
    enum State {
        New,
        Open,
        Done(u64),
    }
    /// One element being counted: what it expands into, how many of those and of the
    /// sheet's references are counted, and its total so far.
    struct Frame {
        own: Vec<NodeId>,
        next: usize,
        total: u64,
    }
    let frame = |n: roxmltree::Node| {
        let (weight, own) = own(n);
        Frame {
            own,
            next: 0,
            total: weight,
        }
    };
    let over = || {
        format!(
            "more than {MAX_EXPANDED_ELEMENTS} elements once references (masks, clip paths, \
             patterns, filters, uses) are expanded"
        )
    };
    let mut state = vec![State::New; doc.descendants().count() + 1];
    let root = doc.root_element();
    state[root.id().get_usize()] = State::Open;
    // An explicit stack: documents may nest deeper than the call stack allows.
    let mut stack = vec![(root.id(), frame(root))];
    let mut edges = 0u64;
    while let Some((id, top)) = stack.last_mut() {
        let successor = top
            .own
            .get(top.next)
            .or_else(|| sheet.get(top.next - top.own.len()))
            .copied();
        top.next += 1;
        let Some(next) = successor else {
            let (id, total) = (*id, top.total);
            state[id.get_usize()] = State::Done(total);
            stack.pop();
            if let Some((_, parent)) = stack.last_mut() {
                parent.total = parent.total.saturating_add(total);
                if parent.total > MAX_EXPANDED_ELEMENTS {
                    return Err(over());
                }
            }
            continue;
        };
        edges += 1;
        if edges > MAX_EXPANSION_EDGES {
            return Err(format!(
                "more than {MAX_EXPANSION_EDGES} references to check (elements times \
                 style sheet references)"
            ));
        }
        match state[next.get_usize()] {
            State::Done(n) => {
                top.total = top.total.saturating_add(n);
                if top.total > MAX_EXPANDED_ELEMENTS {
                    return Err(over());
                }
            }
            // A cycle: usvg removes the recursive reference.
            State::Open => {}
            State::New => {
                let Some(node) = doc.get_node(next) else {
                    continue;
                };
                // usvg and resvg recurse once for each level of the expanded tree.
                if stack.len() >= max_depth {
                    return Err(format!(
                        "elements and references nested more than {max_depth} deep"
                    ));
                }
                state[next.get_usize()] = State::Open;
                stack.push((next, frame(node)));
            }
        }
    }
    Ok(())
}

/// The ids in `url(#id)` references in `text`.
fn url_refs(text: &str) -> impl Iterator<Item = &str> {
    text.split("url(").skip(1).filter_map(|rest| {
        let rest = rest.trim_start().trim_start_matches(['"', '\'']);
        let id = rest.strip_prefix('#')?;
        let end = id.find([')', '"', '\'', ' ']).unwrap_or(id.len());
        Some(&id[..end])
    })
}

/// Check that resvg can render `tree` onto a `width × height` canvas under `transform`
/// within `max_bytes` of pixel buffers alive at once and the other bounds of this module.
pub(super) fn check_tree(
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

    /// resvg's `image::render`: a nested SVG renders into a pixmap the size of the target.
    /// Raster images are not decoded by this build of resvg; their size is still checked.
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
