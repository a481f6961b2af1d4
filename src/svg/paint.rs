//! Paints (`fill`, `stroke`): colours, `currentColor`, context paint, gradients (see
//! [`super::gradient`]) and patterns (expanded into scene items, see [`super::pattern`]).

use super::gradient::{BoundingBox, Gradients};
use crate::scene::{self, Color};
use crate::Result;
use roxmltree::NodeId;
use svgtypes::PaintFallback;

/// What a paint becomes when its paint server is not supported.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Fallback {
    None,
    Color(Color),
    CurrentColor,
}

/// A `fill` or `stroke` value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Paint {
    None,
    Color(Color),
    /// Resolved against the `color` of the element that is drawn (CSS Color 4 inheritance).
    CurrentColor,
    /// The `linearGradient` or `radialGradient` element of that id.
    Gradient(NodeId, Fallback),
    /// The `pattern` element of that id.
    Pattern(NodeId, Fallback),
    /// `context-fill`: the fill of the context element (the shape a marker is drawn for, or
    /// the `use` element whose content this is); none without one (SVG 2, §13.3.1).
    ContextFill,
    /// `context-stroke`: the stroke of the context element.
    ContextStroke,
}

/// The fill and stroke of a context element, resolved (never `currentColor` or context).
pub(crate) type ContextPaint = Option<(Paint, Paint)>;

/// `p` as it draws on an element of colour `current` inside `context`: `currentColor`
/// becomes that colour, context paint the context element's paint; the rest is unchanged.
pub(crate) fn resolve_context(p: Paint, current: Color, context: ContextPaint) -> Paint {
    match (p, context) {
        (Paint::CurrentColor, _) => Paint::Color(current),
        (Paint::ContextFill, Some((fill, _))) => fill,
        (Paint::ContextStroke, Some((_, stroke))) => stroke,
        (Paint::ContextFill | Paint::ContextStroke, None) => Paint::None,
        (p, _) => p,
    }
}

/// Convert an svgtypes colour.
pub(crate) fn color(c: svgtypes::Color) -> Color {
    Color::rgba8(c.red, c.green, c.blue, c.alpha)
}

fn fallback(f: Option<PaintFallback>) -> Fallback {
    match f {
        None | Some(PaintFallback::None) => Fallback::None,
        Some(PaintFallback::CurrentColor) => Fallback::CurrentColor,
        Some(PaintFallback::Color(c)) => Fallback::Color(color(c)),
    }
}

pub(crate) fn fallback_paint(f: Fallback) -> Paint {
    match f {
        Fallback::None => Paint::None,
        Fallback::Color(c) => Paint::Color(c),
        Fallback::CurrentColor => Paint::CurrentColor,
    }
}

/// The id in `url(#id)`, if the value is one.
pub(crate) fn url_id(value: &str) -> Option<&str> {
    let v = value.trim().strip_prefix("url(")?;
    let v = v.split_once(')')?.0.trim();
    let v = v.trim_matches(|c| c == '"' || c == '\'');
    v.strip_prefix('#')
}

/// Parse a paint; `tag_of` gives the element name behind an id. `None` when invalid.
pub(crate) fn parse_paint<'t>(
    value: &str,
    parent: Paint,
    tag_of: &dyn Fn(&str) -> Option<(NodeId, &'t str)>,
) -> Option<Paint> {
    use svgtypes::Paint as P;
    Some(match P::from_str(value).ok()? {
        P::None => Paint::None,
        P::Inherit => parent,
        P::CurrentColor => Paint::CurrentColor,
        P::Color(c) => Paint::Color(color(c)),
        P::ContextFill => Paint::ContextFill,
        P::ContextStroke => Paint::ContextStroke,
        P::FuncIRI(id, fb) => {
            let fb = fallback(fb);
            match tag_of(id) {
                Some((node, "linearGradient" | "radialGradient")) => Paint::Gradient(node, fb),
                Some((node, "pattern")) => Paint::Pattern(node, fb),
                _ => fallback_paint(fb),
            }
        }
    })
}

/// What a paint draws with, if anything, on a shape of colour `current` inside `context`
/// and of user-space bounding box `bbox` (the fill's, also for a stroke): a gradient from
/// `gradients`. A context element's gradient takes the bounding box of the shape it is
/// drawn on. Patterns are expanded before this (see [`super::pattern`]); one met here
/// draws its fallback.
pub(crate) fn resolve_paint(
    p: Paint,
    current: Color,
    context: ContextPaint,
    bbox: &dyn Fn() -> BoundingBox,
    gradients: &mut Gradients<'_, '_, '_>,
) -> Result<Option<scene::Paint>> {
    let fallback = |fb: Fallback| match fb {
        Fallback::None => None,
        Fallback::Color(c) => Some(c.into()),
        Fallback::CurrentColor => Some(current.into()),
    };
    Ok(match resolve_context(p, current, context) {
        Paint::None => None,
        Paint::Color(c) => Some(c.into()),
        Paint::Gradient(node, _) => gradients.paint(node, bbox)?,
        Paint::Pattern(_, fb) => fallback(fb),
        // Resolved away above.
        Paint::CurrentColor | Paint::ContextFill | Paint::ContextStroke => None,
    })
}
