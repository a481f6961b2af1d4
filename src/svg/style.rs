//! Presentation properties: how they inherit and what their values mean (colours, opacities,
//! stroke parameters, font size for em units, effects that are reported).

use super::css::Decl;
use super::paint::{color, parse_paint, resolve_context, url_id, ContextPaint, Paint};
use super::units::{
    self, parse_fraction, parse_length, parse_length_list, parse_transform, Axis, Length, Unit,
    Units,
};
use crate::budget::{bytes_of, Budget};
use crate::scene::{BlendMode, Color, FillRule, LineCap, LineJoin};
use crate::Result;
use glam::{DAffine2, DVec2};
use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Arc;
use svgtypes::{PaintOrder, PaintOrderKind};

/// The computed values of the properties this reader uses.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Computed {
    pub fill: Paint,
    pub fill_opacity: f32,
    pub fill_rule: FillRule,
    pub stroke: Paint,
    pub stroke_opacity: f32,
    pub stroke_width: f64,
    pub cap: LineCap,
    pub join: LineJoin,
    pub miter_limit: f64,
    /// Resolved dash lengths (even count, positive sum), or empty for solid; shared with
    /// every element that inherits them.
    pub dashes: Arc<[f64]>,
    pub dash_offset: f64,
    pub color: Color,
    pub visible: bool,
    pub font_size: f64,
    /// `paint-order` puts the stroke before the fill.
    pub stroke_first: bool,
    /// The ids of the marker elements `marker-start`, `marker-mid`, `marker-end` reference
    /// (`None` for none, or a reference to anything but a `marker`).
    pub markers: [Option<Arc<str>>; 3],
    /// Where `paint-order` puts the markers among the three paints (0, 1 or 2; last by
    /// default).
    pub markers_at: u8,
    /// The fill and stroke `context-fill` and `context-stroke` draw with: those of the
    /// shape a marker is drawn for, or of a `use` element, for their content.
    pub context: ContextPaint,
    /// `shape-rendering` asks for aliased edges (`crispEdges` or `optimizeSpeed`).
    pub aliased: bool,
    /// `image-rendering` asks for texels as squares (`optimizeSpeed`, `pixelated`,
    /// `crisp-edges`) rather than smooth reconstruction.
    pub pixelated: bool,
    // Not inherited:
    /// The `transform` property (attribute, style sheet or `style`), before its origin.
    pub transform: DAffine2,
    /// The `transform-origin` property, unresolved (x, y); `None` when not given.
    pub origin: Option<(Length, Length)>,
    /// `overflow` is `visible` or `auto` (the content of a viewport is not clipped).
    pub overflow_visible: bool,
    pub opacity: f32,
    /// `mix-blend-mode`.
    pub blend: BlendMode,
    /// `isolation: isolate`.
    pub isolated: bool,
    /// The id of the `mask` element the element is masked with.
    pub mask: Option<Arc<str>>,
    /// `mask-type: alpha` (on a `mask` element).
    pub mask_alpha: bool,
    pub display_none: bool,
    /// Unsupported effects the element asks for (`filter`).
    pub effects: Vec<&'static str>,
    /// The `clip-rule` property (inherited).
    pub clip_rule: FillRule,
    /// The `clip-path` property (not inherited).
    pub clip_path: ClipLink,
}

/// What an element's `clip-path` names.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) enum ClipLink {
    /// No clip: `none`, or a reference to no element (which resvg draws unclipped).
    #[default]
    None,
    /// The `clipPath` element of this id.
    To(String),
    /// An element that is not a `clipPath`: the element is not rendered.
    Invalid,
}

impl Default for Computed {
    fn default() -> Self {
        Computed {
            fill: Paint::Color(Color::BLACK),
            fill_opacity: 1.0,
            fill_rule: FillRule::NonZero,
            stroke: Paint::None,
            stroke_opacity: 1.0,
            stroke_width: 1.0,
            cap: LineCap::Butt,
            join: LineJoin::Miter,
            miter_limit: 4.0,
            dashes: Arc::new([]),
            dash_offset: 0.0,
            color: Color::BLACK,
            visible: true,
            font_size: 16.0,
            stroke_first: false,
            markers: [None, None, None],
            markers_at: 2,
            context: None,
            aliased: false,
            pixelated: false,
            transform: DAffine2::IDENTITY,
            origin: None,
            overflow_visible: false,
            opacity: 1.0,
            blend: BlendMode::Normal,
            isolated: false,
            mask: None,
            mask_alpha: false,
            display_none: false,
            effects: Vec::new(),
            clip_rule: FillRule::NonZero,
            clip_path: ClipLink::None,
        }
    }
}

fn font_size(value: &str, parent: f64, u: &Units) -> Result<Option<f64>> {
    let kw = match value {
        "inherit" => Some(parent),
        "xx-small" => Some(9.0),
        "x-small" => Some(10.0),
        "small" => Some(13.0),
        "medium" => Some(16.0),
        "large" => Some(18.0),
        "x-large" => Some(24.0),
        "xx-large" => Some(32.0),
        "xxx-large" => Some(48.0),
        "larger" => Some(parent * 1.2),
        "smaller" => Some(parent / 1.2),
        _ => None,
    };
    if kw.is_some() {
        return Ok(kw);
    }
    Ok(match parse_length("font-size", value)? {
        Some(l) if l.n >= 0.0 => Some(match l.unit {
            Unit::Percent => parent * l.n / 100.0,
            _ => Units {
                font_size: parent,
                ..*u
            }
            .resolve(l, Axis::Other),
        }),
        _ => None,
    })
}

fn opacity(name: &str, value: &str, parent: f32) -> Result<Option<f32>> {
    if value == "inherit" {
        return Ok(Some(parent));
    }
    Ok(parse_fraction(name, value)?.map(|v| v.clamp(0.0, 1.0) as f32))
}

/// What computing styles shares across elements: the budget, and the dash arrays already
/// read, so that one `stroke-dasharray` rule or attribute applying to many elements makes one
/// shared array.
pub(crate) struct StyleCache<'b> {
    pub budget: &'b Budget,
    /// By the address and length of the text they were read from (text that outlives the
    /// reader: attributes and style sheet declarations) and the units they resolved with.
    dash_arrays: RefCell<HashMap<DashText, Option<Arc<[f64]>>>>,
}

/// A dash array's text (address, length) and units (font size, viewport, root; f64 bits).
type DashText = (usize, usize, [u64; 5]);

impl<'b> StyleCache<'b> {
    pub fn new(budget: &'b Budget) -> Self {
        StyleCache {
            budget,
            dash_arrays: RefCell::default(),
        }
    }

    /// [`dash_array`] of `value`, read once per text and units when `stable` (the text
    /// lives as long as the reader, so its address names it).
    fn dash_array(&self, value: &str, stable: bool, u: &Units) -> Result<Option<Arc<[f64]>>> {
        if !stable {
            return dash_array(value, u, self.budget);
        }
        let units = [u.font_size, u.viewport.x, u.viewport.y, u.root.x, u.root.y];
        let key = (
            value.as_ptr() as usize,
            value.len(),
            units.map(f64::to_bits),
        );
        if let Some(d) = self.dash_arrays.borrow().get(&key) {
            return Ok(d.clone());
        }
        self.budget.charge("the dash array table", 64)?;
        let d = dash_array(value, u, self.budget)?;
        self.dash_arrays.borrow_mut().insert(key, d.clone());
        Ok(d)
    }
}

/// A `stroke-dasharray` value: `Some(empty)` for solid, `None` when invalid (ignored). The
/// list is charged to `budget` before it is made: transiently at most one 16-byte length per
/// two bytes of text while parsing, and 8 bytes per entry (twice that for an odd count,
/// which SVG repeats) for the array the document keeps.
fn dash_array(value: &str, u: &Units, budget: &Budget) -> Result<Option<Arc<[f64]>>> {
    if value == "none" {
        return Ok(Some(Arc::new([])));
    }
    let _parsing = budget.hold(
        "a stroke-dasharray list",
        bytes_of::<Length>(value.len() / 2 + 1),
    )?;
    let (list, complete) = parse_length_list("stroke-dasharray", value)?;
    if !complete || list.is_empty() {
        return Ok(None);
    }
    if list.iter().any(|l| l.n < 0.0) {
        return Ok(Some(Arc::new([])));
    }
    let entries = list.len() * (1 + list.len() % 2);
    budget.charge("a stroke-dasharray array", 2 * bytes_of::<f64>(entries))?;
    let mut d: Vec<f64> = Vec::with_capacity(entries);
    d.extend(list.iter().map(|l| u.resolve(*l, Axis::Other)));
    let valid = d.iter().sum::<f64>() > 0.0 && d.iter().all(|v| v.is_finite());
    if !valid {
        budget.release(2 * bytes_of::<f64>(entries));
        return Ok(Some(Arc::new([])));
    }
    if d.len() % 2 == 1 {
        d.extend_from_within(..);
    }
    let shared: Arc<[f64]> = d.into();
    // The vector is gone; the shared array stays with the document.
    budget.release(bytes_of::<f64>(entries));
    Ok(Some(shared))
}

/// The style of an element from its parent's and its own declarations. `units` carries the
/// viewport; its font size is replaced by the element's.
pub(crate) fn compute<'t>(
    decls: &[Decl<'_>],
    parent: &Computed,
    units: &Units,
    tag_of: &dyn Fn(&str) -> Option<(roxmltree::NodeId, &'t str)>,
    cache: &StyleCache,
) -> Result<Computed> {
    let mut c = Computed {
        opacity: 1.0,
        blend: BlendMode::Normal,
        isolated: false,
        mask: None,
        mask_alpha: false,
        display_none: false,
        effects: Vec::new(),
        clip_path: ClipLink::None,
        transform: DAffine2::IDENTITY,
        origin: None,
        overflow_visible: false,
        ..parent.clone()
    };
    // font-size first (em units depend on it), then color (currentColor depends on it).
    for (name, value, _) in decls {
        if name == "font-size" {
            if let Some(v) = font_size(value, parent.font_size, units)? {
                c.font_size = v;
            }
        }
    }
    for (name, value, _) in decls {
        if name == "color" {
            let value = value.trim();
            if value == "inherit" || value.eq_ignore_ascii_case("currentColor") {
                c.color = parent.color;
            } else if let Ok(col) = value.parse::<svgtypes::Color>() {
                c.color = color(col);
            }
        }
    }
    let u = Units {
        font_size: c.font_size,
        ..*units
    };
    for (name, text, _) in decls {
        let value = text.trim();
        let inherit = value == "inherit";
        match name.as_ref() {
            "fill" => {
                if let Some(p) = parse_paint(value, parent.fill, tag_of) {
                    c.fill = p;
                }
            }
            "stroke" => {
                if let Some(p) = parse_paint(value, parent.stroke, tag_of) {
                    c.stroke = p;
                }
            }
            "fill-opacity" => {
                if let Some(v) = opacity(name, value, parent.fill_opacity)? {
                    c.fill_opacity = v;
                }
            }
            "stroke-opacity" => {
                if let Some(v) = opacity(name, value, parent.stroke_opacity)? {
                    c.stroke_opacity = v;
                }
            }
            "opacity" => {
                if let Some(v) = opacity(name, value, parent.opacity)? {
                    c.opacity = v;
                }
            }
            "clip-rule" => match value {
                "nonzero" => c.clip_rule = FillRule::NonZero,
                "evenodd" => c.clip_rule = FillRule::EvenOdd,
                "inherit" => c.clip_rule = parent.clip_rule,
                _ => {}
            },
            "fill-rule" => match value {
                "nonzero" => c.fill_rule = FillRule::NonZero,
                "evenodd" => c.fill_rule = FillRule::EvenOdd,
                _ => {}
            },
            "stroke-width" => {
                if inherit {
                    c.stroke_width = parent.stroke_width;
                } else if let Some(l) = parse_length(name, value)? {
                    if l.n >= 0.0 {
                        c.stroke_width = u.resolve(l, Axis::Other);
                    }
                }
            }
            "stroke-linecap" => match value {
                "butt" => c.cap = LineCap::Butt,
                "round" => c.cap = LineCap::Round,
                "square" => c.cap = LineCap::Square,
                _ => {}
            },
            "stroke-linejoin" => match value {
                "miter" | "miter-clip" | "arcs" => c.join = LineJoin::Miter,
                "round" => c.join = LineJoin::Round,
                "bevel" => c.join = LineJoin::Bevel,
                _ => {}
            },
            "stroke-miterlimit" => {
                if inherit {
                    c.miter_limit = parent.miter_limit;
                } else if let Some(v) = units::parse_number(name, value)? {
                    if v >= 1.0 {
                        c.miter_limit = v;
                    }
                }
            }
            "stroke-dasharray" => {
                if inherit {
                    c.dashes = parent.dashes.clone();
                } else if let Some(d) =
                    cache.dash_array(value, matches!(text, Cow::Borrowed(_)), &u)?
                {
                    c.dashes = d;
                }
            }
            "stroke-dashoffset" => {
                if inherit {
                    c.dash_offset = parent.dash_offset;
                } else if let Some(l) = parse_length(name, value)? {
                    c.dash_offset = u.resolve(l, Axis::Other);
                }
            }
            "visibility" => match value {
                "visible" => c.visible = true,
                "hidden" | "collapse" => c.visible = false,
                _ => {}
            },
            "display" => c.display_none = value == "none",
            "transform" => c.transform = parse_transform(value)?,
            "transform-origin" => {
                if let Some(o) = parse_origin(value)? {
                    c.origin = Some(o);
                }
            }
            "overflow" => c.overflow_visible = matches!(value, "visible" | "auto"),
            "shape-rendering" => match value {
                "crispEdges" | "optimizeSpeed" => c.aliased = true,
                "auto" | "geometricPrecision" => c.aliased = false,
                "inherit" => c.aliased = parent.aliased,
                _ => {}
            },
            "image-rendering" => match value {
                "optimizeSpeed" | "pixelated" | "crisp-edges" => c.pixelated = true,
                "auto" | "optimizeQuality" | "smooth" | "high-quality" => c.pixelated = false,
                "inherit" => c.pixelated = parent.pixelated,
                _ => {}
            },
            // CSS properties only (as attributes they are not presentation attributes).
            "mix-blend-mode" => {
                c.blend = match inherit {
                    true => parent.blend,
                    false => BlendMode::from_css(value).unwrap_or(c.blend),
                }
            }
            "isolation" => {
                c.isolated = match (inherit, value) {
                    (true, _) => parent.isolated,
                    (false, "isolate") => true,
                    (false, "auto") => false,
                    _ => c.isolated,
                }
            }
            "paint-order" => {
                if inherit {
                    c.stroke_first = parent.stroke_first;
                    c.markers_at = parent.markers_at;
                } else if let Ok(po) = value.parse::<PaintOrder>() {
                    let at = |k| po.order.iter().position(|o| *o == k);
                    c.stroke_first = at(PaintOrderKind::Stroke) < at(PaintOrderKind::Fill);
                    c.markers_at = at(PaintOrderKind::Markers).unwrap_or(2) as u8;
                }
            }
            "mask" => {
                c.mask = match (inherit, url_id(value)) {
                    (true, _) => parent.mask.clone(),
                    (false, Some(id)) if tag_of(id).map(|n| n.1) == Some("mask") => Some(id.into()),
                    _ => None,
                }
            }
            "mask-type" => c.mask_alpha = value == "alpha",
            "clip-path" if inherit => c.clip_path = parent.clip_path.clone(),
            "clip-path" => {
                c.clip_path = match url_id(value).map(|id| (id, tag_of(id).map(|n| n.1))) {
                    Some((id, Some("clipPath"))) => ClipLink::To(id.to_string()),
                    Some((_, Some(_))) => ClipLink::Invalid,
                    _ => ClipLink::None,
                }
            }
            "filter" => {
                let applies = match url_id(value) {
                    Some(id) => tag_of(id).map(|n| n.1) == Some("filter"),
                    // CSS filter functions such as blur(2px).
                    None => value != "none" && !inherit,
                };
                if applies {
                    note(&mut c, "filter");
                }
            }
            "marker-start" | "marker-mid" | "marker-end" | "marker" => {
                let on = if inherit {
                    None
                } else {
                    let id = url_id(value).filter(|id| tag_of(id).map(|n| n.1) == Some("marker"));
                    Some(id.map(Arc::from))
                };
                let slots = match name.as_ref() {
                    "marker-start" => 0..1,
                    "marker-mid" => 1..2,
                    "marker-end" => 2..3,
                    _ => 0..3,
                };
                for i in slots {
                    c.markers[i] = match &on {
                        Some(id) => id.clone(),
                        None => parent.markers[i].clone(),
                    };
                }
            }
            _ => {}
        }
    }
    Ok(c)
}

/// Add an unsupported effect to the element's list, once.
fn note(c: &mut Computed, kind: &'static str) {
    if !c.effects.contains(&kind) {
        c.effects.push(kind);
    }
}

/// A `transform-origin` value (keywords, lengths, percentages; a z offset is ignored), as
/// svgtypes reads it; `None` when invalid (ignored), an error when a number overflows.
fn parse_origin(text: &str) -> Result<Option<(Length, Length)>> {
    if units::has_overflow(text) {
        return Err(units::overflow("transform-origin", text));
    }
    let Ok(o) = text.parse::<svgtypes::TransformOrigin>() else {
        return Ok(None);
    };
    Ok(Some((length_of(o.x_offset), length_of(o.y_offset))))
}

/// An svgtypes length as this reader's.
fn length_of(l: svgtypes::Length) -> Length {
    use svgtypes::LengthUnit as L;
    let unit = match l.unit {
        L::None => Unit::None,
        L::Em => Unit::Em,
        L::Ex => Unit::Ex,
        L::Px => Unit::Px,
        L::In => Unit::In,
        L::Cm => Unit::Cm,
        L::Mm => Unit::Mm,
        L::Pt => Unit::Pt,
        L::Pc => Unit::Pc,
        L::Percent => Unit::Percent,
    };
    Length { n: l.number, unit }
}

impl Computed {
    /// Whether the element's content composites as a layer of its own (see
    /// [`crate::scene::Group`]).
    pub fn needs_layer(&self) -> bool {
        self.opacity < 1.0 || self.blend != BlendMode::Normal || self.isolated
    }

    /// The fill and stroke context paint takes from this element as the context element
    /// (of a marker's content or a `use` element's), resolved: `currentColor` against its
    /// `color`, its own context paint against its context; no stroke when the stroke
    /// width is zero.
    pub fn as_context(&self) -> (Paint, Paint) {
        let fill = resolve_context(self.fill, self.color, self.context);
        let stroke = if self.stroke_width > 0.0 {
            resolve_context(self.stroke, self.color, self.context)
        } else {
            Paint::None
        };
        (fill, stroke)
    }

    /// The element's transform about its origin, T(o)·M·T(−o) (CSS Transforms 1, §6 and
    /// `transform-origin`), the origin's percentages resolved against `units`' viewport;
    /// `default` is the origin when none is given (the root `svg` takes its centre).
    pub fn placed_transform(&self, units: &Units, default: Option<(Length, Length)>) -> DAffine2 {
        let Some((x, y)) = self.origin.or(default) else {
            return self.transform;
        };
        let u = Units {
            font_size: self.font_size,
            ..*units
        };
        let o = DVec2::new(u.resolve(x, Axis::X), u.resolve(y, Axis::Y));
        DAffine2::from_translation(o) * self.transform * DAffine2::from_translation(-o)
    }
}

/// A geometry attribute as a length; `None` when absent, `auto` or invalid.
pub(crate) fn length_attr(node: roxmltree::Node, name: &str) -> Result<Option<Length>> {
    match node.attribute(name) {
        Some(v) => parse_length(name, v),
        None => Ok(None),
    }
}
