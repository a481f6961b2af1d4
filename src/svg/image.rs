//! `<image>`: raster images (PNG, JPEG, GIF, WebP) decoded through `image`, and SVG images
//! read by this reader, placed by `x y width height` and `preserveAspectRatio`.
//!
//! **What is read.** `data:` URLs (base64 or percent-encoded) of at most
//! [`MAX_DATA_URL_BYTES`]; and, only with a resources directory ([`super::Options`],
//! `--resources DIR`), relative paths resolved under it: the joined path is canonicalised
//! (symlinks resolved), refused unless it is still inside the canonical directory, and read
//! as an input file is (a regular file, never a device or FIFO, at most `max_input` bytes,
//! see [`crate::input::InputFile`]; a component swapped for a symlink between the check
//! and the open is a race this does not close). Absolute paths, `file:` URLs, network URLs
//! and every other scheme are never read. What is not read is skipped and named once in
//! the document's warnings; a file over the size cap is an error, as an input over it is.
//!
//! **What is charged.** A raster's size is read from its header first; its texel tables
//! ([`Texels::table_bytes`], kept with the document) and the transient decoding buffers
//! (up to 16 bytes a texel in the decoder's own format, 4 for the RGBA copy) are charged to
//! the budget before anything is decoded, and `image::Limits` caps the decoder's own
//! allocations at the same figure. A decompression bomb (a small file whose header claims
//! 100000 × 100000 texels) is therefore refused before decoding: exit status 1 with one
//! `error:` line naming the memory budget. What reading a header itself may allocate (a
//! PNG's inflated ICC profile) is capped at 16 MiB and charged. Data that does not decode
//! is skipped with a warning. An SVG image is parsed by this reader with the same budget,
//! at most [`MAX_IMAGE_DEPTH`] images deep and [`MAX_NESTED_SVG_TEXT`] bytes of SVG image
//! text over the whole document (`use` instances parse theirs again), beyond which it is
//! an error. A raster image shown by several `use` instances is decoded once.
//!
//! **Placement** (SVG 2 §5.9, as usvg): the image's own size is its texels, or an SVG
//! image's width and height; a missing or `auto` `width` or `height` takes it (scaled to
//! keep the aspect ratio when the other is given). `preserveAspectRatio` maps the image
//! into the viewport `x y width height` as a `viewBox` would; with `slice` the part outside
//! the viewport is cut away. A raster image is one draw item, the rectangle of the part of
//! the image drawn, painted by [`Paint::Image`] (each pixel the box-filtered image over its
//! preimage, see `crate::shading`); `image-rendering` picks nearest or bilinear
//! reconstruction. An SVG image's content is drawn as the outer document's, clipped to the
//! image's viewport (with `slice`) and to the image document's own canvas.

use super::clip::{clipped, viewport_clip, viewport_matters};
use super::style::length_attr;
use super::tree::{href, Ctx, Reader};
use super::units::{parse_aspect, view_box_transform, Axis, ViewBox};
use super::{layer, read_document, Options, Place};
use crate::budget::{Budget, Held};
use crate::geometry::Path;
use crate::input::InputFile;
use crate::scene::{
    ElementKind, FillRule, ImageFilter, ImagePaint, Node, Paint, Shape, Style, Texels,
};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use roxmltree::{Node as XNode, NodeId};
use std::cell::Cell;
use std::collections::HashMap;
use std::sync::Arc;

/// The longest `data:` URL an `<image>` may hold (64 MiB); longer ones are skipped.
pub const MAX_DATA_URL_BYTES: usize = 64 << 20;
/// How deep SVG images may nest (an SVG image inside an SVG image counts two).
pub const MAX_IMAGE_DEPTH: usize = 8;
/// SVG image text parsed over a whole document, at most (64 MiB).
pub const MAX_NESTED_SVG_TEXT: u64 = 64 << 20;
/// What reading a raster's header may allocate, at most (16 MiB).
const HEADER_BYTES: u64 = 16 << 20;
/// Bytes a texel may take while it is decoded: the decoder's format (up to four f32
/// channels) and the RGBA copy.
const DECODE_BYTES_PER_TEXEL: u64 = 16 + 4;

/// What `<image>` may read, and what it has decoded.
pub(crate) struct Images<'a> {
    options: &'a Options,
    /// SVG images around this document.
    depth: usize,
    /// SVG image text parsed so far, over the outermost document.
    nested_text: &'a Cell<u64>,
    /// Rasters decoded, by element (`None`: skipped).
    decoded: HashMap<NodeId, Option<Arc<Texels>>>,
}

impl<'a> Images<'a> {
    pub fn new(options: &'a Options, depth: usize, nested_text: &'a Cell<u64>) -> Self {
        Images {
            options,
            depth,
            nested_text,
            decoded: HashMap::new(),
        }
    }
}

/// An image's bytes and what they claim to be, charged while they live.
struct Source<'a> {
    bytes: Vec<u8>,
    svg: bool,
    _held: Held<'a>,
}

/// Where the image goes in its element's user space.
#[derive(Clone, Copy)]
struct Placement {
    /// Image space (texels, or an SVG image's canvas units) to user space.
    to_user: DAffine2,
    /// The part of image space drawn.
    region: (DVec2, DVec2),
}

impl<'a, 'i> Reader<'a, 'i> {
    /// The draw items of an `<image>` element (before its mask and clip path).
    pub(super) fn image(&mut self, node: XNode<'a, 'i>, ctx: &Ctx) -> Result<Vec<Node>> {
        if !ctx.style.visible {
            return Ok(Vec::new());
        }
        if let Some(texels) = self.images.decoded.get(&node.id()) {
            let texels = texels.clone();
            return raster_items(node, ctx, texels);
        }
        let Some(source) = self.image_source(node)? else {
            return Ok(Vec::new());
        };
        if source.svg {
            return self.svg_image(node, ctx, source.bytes);
        }
        let texels = self.decode(&source.bytes)?;
        drop(source);
        self.images.decoded.insert(node.id(), texels.clone());
        raster_items(node, ctx, texels)
    }

    /// The bytes `href` names, if they may be read; `None` (reported) otherwise.
    fn image_source(&mut self, node: XNode) -> Result<Option<Source<'a>>> {
        let href = href(node).unwrap_or("").trim();
        if href.is_empty() {
            return Ok(None);
        }
        if let Some(rest) = href.strip_prefix("data:") {
            if href.len() > MAX_DATA_URL_BYTES {
                self.report("image data: URLs over 64 MiB");
                return Ok(None);
            }
            return self.data_url(rest);
        }
        let scheme = href
            .split_once(':')
            .is_some_and(|(s, _)| !s.is_empty() && !s.contains(['/', '\\', '?', '#']));
        if scheme || href.starts_with(['/', '\\']) {
            self.report("image URLs other than data: and relative paths under --resources");
            return Ok(None);
        }
        let Some(dir) = self.images.options.resources.clone() else {
            self.report("image files (read only under --resources)");
            return Ok(None);
        };
        let Some(path) = resolve_under(&dir, href) else {
            self.report("image files missing or outside --resources");
            return Ok(None);
        };
        let (bytes, held) = match InputFile::open(&path, self.images.options.max_input) {
            Ok(file) => {
                let held = self.budget.hold("an image file", file.len())?;
                (file.read_bytes()?, held)
            }
            // Over the size cap: an error, as for the input itself.
            Err(Error::Io(e)) if e.contains("--max-input") => return Err(Error::Io(e)),
            Err(_) => {
                self.report("image files that cannot be read");
                return Ok(None);
            }
        };
        let svg = sniff_svg(&bytes, href.to_ascii_lowercase().ends_with(".svg"));
        Ok(Some(Source {
            bytes,
            svg,
            _held: held,
        }))
    }

    /// The bytes of a `data:` URL (after the `data:`), and whether they are SVG; charged
    /// (as many as the URL's characters, at least what they decode to) before decoding.
    fn data_url(&mut self, rest: &str) -> Result<Option<Source<'a>>> {
        let Some((meta, data)) = rest.split_once(',') else {
            self.report("image data: URLs without data");
            return Ok(None);
        };
        let held = self.budget.hold("an image's data", data.len() as u64)?;
        let mut params = meta.split(';').map(str::trim);
        let mime = params.next().unwrap_or("").to_ascii_lowercase();
        let base64 = params.any(|p| p.eq_ignore_ascii_case("base64"));
        let bytes = if base64 {
            decode_base64(data)
        } else {
            Some(decode_percent(data))
        };
        let Some(bytes) = bytes else {
            self.report("image data: URLs that do not decode");
            return Ok(None);
        };
        let svg = match mime.as_str() {
            "image/svg+xml" => true,
            "image/png" | "image/jpeg" | "image/jpg" | "image/gif" | "image/webp" => false,
            _ => sniff_svg(&bytes, false),
        };
        Ok(Some(Source {
            bytes,
            svg,
            _held: held,
        }))
    }

    /// Decode a raster image, charging its tables and decoding buffers first; `None`
    /// (reported) for data that is not an image this build decodes.
    fn decode(&mut self, bytes: &[u8]) -> Result<Option<Arc<Texels>>> {
        let reader = || image::ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format();
        // The header alone, with what its ancillary data may allocate (a PNG's ICC profile
        // is inflated while the header is read) capped and charged.
        let header = self.budget.hold("an image's header", HEADER_BYTES)?;
        let dims = reader().ok().and_then(|mut r| {
            let mut limits = image::Limits::default();
            limits.max_alloc = Some(HEADER_BYTES);
            r.limits(limits);
            r.into_dimensions().ok()
        });
        drop(header);
        let Some((w, h)) = dims.filter(|&(w, h)| w > 0 && h > 0) else {
            self.report("image data that does not decode");
            return Ok(None);
        };
        let what = format!("a {w} × {h} image");
        let texels = w as u64 * h as u64;
        let tables = Texels::table_bytes(w, h);
        let transient = texels.saturating_mul(DECODE_BYTES_PER_TEXEL);
        let budget: &Budget = self.budget;
        let _decoding = budget.hold(
            &format!("decoding {what}"),
            tables.saturating_add(transient),
        )?;
        if w > Texels::MAX_SIDE || h > Texels::MAX_SIDE {
            self.report("images over 65535 texels wide or tall");
            return Ok(None);
        }
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(w);
        limits.max_image_height = Some(h);
        limits.max_alloc = Some(transient);
        let decoded = reader().ok().and_then(|mut r| {
            r.limits(limits);
            r.decode().ok()
        });
        let Some(decoded) = decoded else {
            self.report("image data that does not decode");
            return Ok(None);
        };
        if (decoded.width(), decoded.height()) != (w, h) {
            self.report("image data that does not decode");
            return Ok(None);
        }
        let rgba = decoded.into_rgba8();
        let texels = Texels::from_rgba8(w, h, rgba.as_raw()).map(Arc::new);
        drop((rgba, _decoding));
        // The tables stay with the document.
        budget.charge(&format!("the texels of {what}"), tables)?;
        Ok(texels)
    }

    /// The content of an SVG image, read by this reader into the outer canvas.
    fn svg_image(&mut self, node: XNode, ctx: &Ctx, bytes: Vec<u8>) -> Result<Vec<Node>> {
        if self.images.depth + 1 > MAX_IMAGE_DEPTH {
            self.report("SVG images nested more than 8 deep");
            return Ok(Vec::new());
        }
        let Ok(text) = String::from_utf8(bytes) else {
            self.report("SVG images that are not UTF-8");
            return Ok(Vec::new());
        };
        let parsed = self.images.nested_text.get() + text.len() as u64;
        if parsed > MAX_NESTED_SVG_TEXT {
            return Err(Error::Svg(format!(
                "SVG images expand to more than {MAX_NESTED_SVG_TEXT} bytes of text"
            )));
        }
        self.images.nested_text.set(parsed);
        let placed = Cell::new(None);
        let place = |size: DVec2| -> Option<DAffine2> {
            let p = placement(node, ctx, size).ok().flatten()?;
            placed.set(Some(p));
            Some(ctx.transform * p.to_user)
        };
        let images = Images::new(
            self.images.options,
            self.images.depth + 1,
            self.images.nested_text,
        );
        let outer: Place = (&place, self.canvas);
        let doc = match read_document(&text, self.budget, images, Some(outer)) {
            Ok(doc) => doc,
            Err(e @ Error::Budget(_)) => return Err(e),
            Err(e) if matches!(e, Error::Svg(ref m) if m.contains("SVG images expand")) => {
                return Err(e)
            }
            Err(_) => {
                self.report("SVG images that do not parse");
                return Ok(Vec::new());
            }
        };
        for kind in &doc.unsupported {
            self.report(kind);
        }
        let Some(p) = placed.get() else {
            return Ok(Vec::new());
        };
        let (lo, hi) = p.region;
        let clip = viewport_clip(lo, hi, ctx.transform * p.to_user);
        let mut nodes = doc.scene.root.children;
        if viewport_matters(&clip, &nodes, &mut self.viewport_work) {
            nodes = clipped(nodes, clip);
        }
        Ok(layer(&ctx.style, nodes))
    }
}

/// The draw item of a decoded raster image, in its layer of opacity.
fn raster_items(node: XNode, ctx: &Ctx, texels: Option<Arc<Texels>>) -> Result<Vec<Node>> {
    let Some(texels) = texels else {
        return Ok(Vec::new());
    };
    let size = DVec2::new(texels.width() as f64, texels.height() as f64);
    let Some(p) = placement(node, ctx, size)? else {
        return Ok(Vec::new());
    };
    let (lo, hi) = p.region;
    let paint = ImagePaint {
        texels,
        transform: DAffine2::IDENTITY,
        region: p.region,
        filter: match ctx.style.pixelated {
            true => ImageFilter::Nearest,
            false => ImageFilter::Bilinear,
        },
        opacity: 1.0,
    };
    let transform = ctx.transform * p.to_user;
    if !transform.is_finite() {
        return Err(Error::InvalidNumber(
            "<image> transform is not finite".into(),
        ));
    }
    let shape = Shape {
        path: Path::rect(lo.x, lo.y, hi.x - lo.x, hi.y - lo.y),
        transform,
        style: Style::Fill(FillRule::NonZero),
        paint: Paint::Image(Arc::new(paint)),
        kind: ElementKind::Path,
        // `image-rendering` chooses the reconstruction; the rectangle's edges stay smooth.
        antialias: true,
    };
    Ok(layer(&ctx.style, vec![Node::Shape(shape)]))
}

/// Where an image of `size` goes (see the module notes); `None` when it draws nothing.
fn placement(node: XNode, ctx: &Ctx, size: DVec2) -> Result<Option<Placement>> {
    let u = &ctx.units;
    let len = |n: &str, axis| -> Result<Option<f64>> {
        Ok(length_attr(node, n)?.map(|l| u.resolve(l, axis)))
    };
    let (x, y) = (
        len("x", Axis::X)?.unwrap_or(0.0),
        len("y", Axis::Y)?.unwrap_or(0.0),
    );
    let (w, h) = match (len("width", Axis::X)?, len("height", Axis::Y)?) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, size.y * w / size.x),
        (None, Some(h)) => (size.x * h / size.y, h),
        (None, None) => (size.x, size.y),
    };
    if !(w > 0.0 && h > 0.0 && size.x > 0.0 && size.y > 0.0) {
        return Ok(None);
    }
    let par = parse_aspect(node.attribute("preserveAspectRatio"));
    let vb = ViewBox {
        x: 0.0,
        y: 0.0,
        w: size.x,
        h: size.y,
    };
    let to_user = view_box_transform(vb, par, x, y, w, h);
    let inv = to_user.inverse();
    if !to_user.is_finite() || !inv.is_finite() {
        return Ok(None);
    }
    // The viewport in image space (an axis-aligned scale and offset), cut to the image.
    let (a, b) = (
        inv.transform_point2(DVec2::new(x, y)),
        inv.transform_point2(DVec2::new(x + w, y + h)),
    );
    let lo = a.min(b).max(DVec2::ZERO);
    let hi = a.max(b).min(size);
    if !(lo.x < hi.x && lo.y < hi.y) {
        return Ok(None);
    }
    Ok(Some(Placement {
        to_user,
        region: (lo, hi),
    }))
}

/// `href` under `dir`, canonical, if it names an existing file that stays inside `dir`
/// once every symlink is resolved.
fn resolve_under(dir: &std::path::Path, href: &str) -> Option<std::path::PathBuf> {
    let href = decode_percent(href.split(['?', '#']).next().unwrap_or(""));
    let rel = std::path::PathBuf::from(String::from_utf8(href).ok()?);
    if rel.is_absolute() || rel.has_root() {
        return None;
    }
    let root = dir.canonicalize().ok()?;
    let path = root.join(&rel).canonicalize().ok()?;
    path.starts_with(&root).then_some(path)
}

/// Whether bytes are an SVG document: by the caller's hint (a `.svg` name, an SVG MIME
/// type), else when they are not a raster format `image` recognises and start like XML.
fn sniff_svg(bytes: &[u8], hint: bool) -> bool {
    if hint {
        return true;
    }
    if image::guess_format(bytes).is_ok() {
        return false;
    }
    let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    text.iter()
        .find(|b| !b.is_ascii_whitespace())
        .is_some_and(|&b| b == b'<')
}

/// Base64 (standard or URL-safe alphabet, whitespace ignored, padding optional); `None`
/// for any other character.
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in text.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            c if c.is_ascii_whitespace() => continue,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Some(out)
}

/// `%XX` escapes decoded; everything else as it is.
fn decode_percent(text: &str) -> Vec<u8> {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_and_percent_escapes_decode() {
        assert_eq!(decode_base64("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(decode_base64(" aGVs\nbG8 ").unwrap(), b"hello");
        assert_eq!(decode_base64("aGVsbA").unwrap(), b"hell");
        assert!(decode_base64("aGV*bG8=").is_none());
        assert_eq!(decode_percent("%3Csvg%20a%3e%"), b"<svg a>%");
        assert_eq!(decode_percent("100%2"), b"100%2");
    }
}
