//! Check 1, reading: the `<image>` resolver that opens no file and bounds embedded data.

use super::{
    check_expansion, xml_options, Refusal, MAX_EMBEDDED_EXPANSION_DEPTH, MAX_EMBEDDED_IMAGE_BYTES,
    MAX_NESTED_SVG_DEPTH,
};
use resvg::usvg;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The `<image>` resolver and what it refused. A refusal cannot be returned through usvg,
/// so the first one is kept and reported once parsing is done.
#[derive(Default)]
pub(crate) struct Resolver {
    refused: Mutex<Option<Refusal>>,
    depth: AtomicUsize,
}

impl Resolver {
    /// The first refusal, if any.
    pub(crate) fn refusal(&self) -> Option<Refusal> {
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
    pub(crate) fn options(&self) -> usvg::Options<'_> {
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
