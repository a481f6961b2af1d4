//! resvg rendering the whole SVG text with its own parser and stroker, within the bounds of
//! [`super::resvg_bounds`].

use super::{image_from_pixmap, resvg_bounds, Limits};
use crate::pipeline::{canvas_size, RenderOptions};
use crate::scene::Scene;
use crate::{Error, Image, Result};
use tiny_skia as sk;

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
