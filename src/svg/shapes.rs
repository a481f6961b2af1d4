//! Basic shapes to [`Path`]s in user units, keeping each element's kind, and their draw items.

use super::dashes::{plan, Dashing, Patterns};
use super::gradient::Gradients;
use super::layer;
use super::paint::resolve_paint;
use super::path_data::parse_path_data;
use super::style::{length_attr, Computed};
use super::units::{parse_number_list, Axis, Units};
use crate::budget::{bytes_of, Budget};
use crate::geometry::{Path, PathEl};
use crate::scene::{ElementKind, Node, Shape, StrokeStyle, Style};
use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use std::sync::Arc;

/// Elements that draw a shape.
pub(crate) const SHAPES: &[&str] = &[
    "rect", "circle", "ellipse", "line", "polyline", "polygon", "path",
];

/// What the items are drawn onto: the canvas in scene pixels, the budget, and what is known
/// of the dash patterns met so far; and the items of the fill and the stroke when a
/// `pattern` paints them (made by [`super::pattern`]), which take their places.
pub(crate) struct Target<'t, 'b, 'i> {
    pub canvas: DVec2,
    pub budget: &'b Budget,
    pub patterns: &'t mut Patterns<'b>,
    pub gradients: Gradients<'t, 'b, 'i>,
    pub servers: super::pattern::Servers,
}

/// The path and kind of a shape element, or `None` when it does not render (zero or negative
/// size, too few points, empty path data). The path is charged to `budget` (56 bytes an
/// element) before it is built; path data and points as they grow.
pub(crate) fn geometry(
    node: roxmltree::Node,
    u: &Units,
    budget: &Budget,
) -> Result<Option<(Path, ElementKind)>> {
    let len = |name: &str, axis: Axis| -> Result<Option<f64>> {
        Ok(length_attr(node, name)?.map(|l| u.resolve(l, axis)))
    };
    let at = |name: &str, axis: Axis| -> Result<f64> { Ok(len(name, axis)?.unwrap_or(0.0)) };
    let out = match node.tag_name().name() {
        "rect" => {
            let (x, y) = (at("x", Axis::X)?, at("y", Axis::Y)?);
            let (w, h) = (at("width", Axis::X)?, at("height", Axis::Y)?);
            if !(w > 0.0 && h > 0.0) {
                return Ok(None);
            }
            // Negative radii are invalid, which makes them `auto`; `auto` takes the other
            // radius; both `auto` gives square corners. Clamping comes after resolving.
            let rx = len("rx", Axis::X)?.filter(|v| *v >= 0.0);
            let ry = len("ry", Axis::Y)?.filter(|v| *v >= 0.0);
            let (rx, ry) = match (rx, ry) {
                (None, None) => (0.0, 0.0),
                (Some(rx), None) => (rx, rx),
                (None, Some(ry)) => (ry, ry),
                (Some(rx), Some(ry)) => (rx, ry),
            };
            let (rx, ry) = (rx.min(w / 2.0), ry.min(h / 2.0));
            let (rx, ry) = if rx == 0.0 || ry == 0.0 {
                (0.0, 0.0)
            } else {
                (rx, ry)
            };
            let path = Path::rounded_rect(x, y, w, h, rx, ry);
            let kind = ElementKind::Rect {
                x,
                y,
                width: w,
                height: h,
                rx,
                ry,
            };
            (path, kind)
        }
        "circle" => {
            let (cx, cy, r) = (
                at("cx", Axis::X)?,
                at("cy", Axis::Y)?,
                at("r", Axis::Other)?,
            );
            if r <= 0.0 {
                return Ok(None);
            }
            (Path::circle(cx, cy, r), ElementKind::Circle { cx, cy, r })
        }
        "ellipse" => {
            let (cx, cy) = (at("cx", Axis::X)?, at("cy", Axis::Y)?);
            let rx = len("rx", Axis::X)?.filter(|v| *v >= 0.0);
            let ry = len("ry", Axis::Y)?.filter(|v| *v >= 0.0);
            let (rx, ry) = match (rx, ry) {
                (Some(rx), Some(ry)) => (rx, ry),
                (Some(r), None) | (None, Some(r)) => (r, r),
                (None, None) => return Ok(None),
            };
            if !(rx > 0.0 && ry > 0.0) {
                return Ok(None);
            }
            let kind = ElementKind::Ellipse { cx, cy, rx, ry };
            (Path::ellipse(cx, cy, rx, ry), kind)
        }
        "line" => {
            let (x1, y1) = (at("x1", Axis::X)?, at("y1", Axis::Y)?);
            let (x2, y2) = (at("x2", Axis::X)?, at("y2", Axis::Y)?);
            let mut p = Path::new();
            p.move_to(x1, y1).line_to(x2, y2);
            (p, ElementKind::Line { x1, y1, x2, y2 })
        }
        name @ ("polyline" | "polygon") => {
            let points = node.attribute("points").unwrap_or("");
            // At most one number per two bytes of text, while the list is read.
            let _numbers = budget.hold("a points list", bytes_of::<f64>(points.len() / 2 + 1))?;
            let (mut v, _) = parse_number_list("points", points)?;
            v.truncate(v.len() / 2 * 2);
            if v.len() < 4 {
                return Ok(None);
            }
            budget.charge("points", bytes_of::<PathEl>(v.len() / 2 + 1))?;
            let mut els = Vec::with_capacity(v.len() / 2 + 1);
            els.push(PathEl::MoveTo(DVec2::new(v[0], v[1])));
            els.extend(
                v[2..]
                    .chunks_exact(2)
                    .map(|xy| PathEl::LineTo(DVec2::new(xy[0], xy[1]))),
            );
            if name == "polygon" {
                els.push(PathEl::Close);
                (Path::from_elements(els), ElementKind::Polygon)
            } else {
                (Path::from_elements(els), ElementKind::Polyline)
            }
        }
        "path" => match parse_path_data(node.attribute("d").unwrap_or(""), budget)? {
            Some(p) => (p, ElementKind::Path),
            None => return Ok(None),
        },
        _ => return Ok(None),
    };
    if !matches!(node.tag_name().name(), "path" | "polyline" | "polygon") {
        // A basic shape: a few dozen elements at most, charged as made.
        budget.charge("shapes", bytes_of::<PathEl>(out.0.elements().len()))?;
    }
    if !out.0.is_finite() {
        let name = node.tag_name().name();
        return Err(Error::InvalidNumber(format!(
            "<{name}> coordinates are not finite"
        )));
    }
    Ok(Some(out))
}

/// The pen of `s` for the stroke of element `name` (`path` under `transform`), its dashes
/// planned against the target (see [`super::dashes`]), with the fraction of the stroke's
/// opacity a pattern finer than the tolerance leaves (1 otherwise).
pub(crate) fn pen(
    name: &str,
    path: &Path,
    transform: DAffine2,
    s: &Computed,
    patterns: &mut Patterns,
    (canvas, budget): (DVec2, &Budget),
) -> Result<(StrokeStyle, f32)> {
    let mut stroke = StrokeStyle {
        width: s.stroke_width,
        cap: s.cap,
        join: s.join,
        miter_limit: s.miter_limit,
        dashes: s.dashes.clone(),
        dash_offset: s.dash_offset,
    };
    if stroke.dashes.is_empty() {
        return Ok((stroke, 1.0));
    }
    let facts = patterns.facts(&stroke.dashes)?;
    match plan(name, path, transform, &stroke, facts, canvas, budget)? {
        Dashing::Dashed => Ok((stroke, 1.0)),
        Dashing::MeanCoverage(fraction) => {
            stroke.dashes = Arc::new([]);
            Ok((stroke, fraction))
        }
    }
}

/// The draw items of a shape: its fill, then its stroke, then its `markers` (the items of
/// its marker instances; in another order with `paint-order`), with element opacity folded
/// in or as a layer. Nothing when hidden or degenerate. A dashed stroke is planned against
/// the target first (see [`super::dashes`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn items(
    name: &str,
    path: Path,
    kind: ElementKind,
    transform: DAffine2,
    s: &Computed,
    target: &mut Target,
    markers: Vec<Node>,
) -> Result<Vec<Node>> {
    if !transform.is_finite() {
        return Err(Error::InvalidNumber(format!(
            "<{name}> transform is not finite"
        )));
    }
    if transform.matrix2.determinant() == 0.0 || !s.visible {
        return Ok(Vec::new());
    }
    // Bounding-box units take the fill's box, for a stroke too (SVG 1.1 §7.11).
    let bbox = || {
        let (lo, hi) = super::clip::curve_bounds(&path, DAffine2::IDENTITY);
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    };
    let gradients = &mut target.gradients;
    let fill = if name == "line" {
        None
    } else {
        resolve_paint(s.fill, s.color, s.context, &bbox, gradients)?
            .map(|p| p.with_opacity(s.fill_opacity))
            .filter(|p| p.is_visible())
    };
    let stroke = if s.stroke_width > 0.0 {
        resolve_paint(s.stroke, s.color, s.context, &bbox, gradients)?
            .map(|p| p.with_opacity(s.stroke_opacity))
            .filter(|p| p.is_visible())
    } else {
        None
    };
    let [fill_server, stroke_server] = std::mem::take(&mut target.servers);
    let mut fill_nodes = fill_server.unwrap_or_default();
    if let Some(paint) = fill {
        fill_nodes.push(Node::Shape(Shape {
            path: path.clone(),
            transform,
            style: Style::Fill(s.fill_rule),
            paint,
            kind,
            antialias: !s.aliased,
        }));
    }
    let mut stroke_nodes = stroke_server.unwrap_or_default();
    if let Some(paint) = stroke {
        let on = (target.canvas, target.budget);
        let (stroke, fraction) = pen(name, &path, transform, s, target.patterns, on)?;
        let paint = paint.with_opacity(fraction);
        stroke_nodes.push(Node::Shape(Shape {
            path,
            transform,
            style: Style::Stroke(stroke),
            paint,
            kind,
            antialias: !s.aliased,
        }));
    }
    // The markers go where `paint-order` puts them among the three paints; a missing fill
    // or stroke leaves its place empty.
    let (first, second) = if s.stroke_first {
        (stroke_nodes, fill_nodes)
    } else {
        (fill_nodes, stroke_nodes)
    };
    let parts = match s.markers_at {
        0 => [markers, first, second],
        1 => [first, markers, second],
        _ => [first, second, markers],
    };
    let nodes: Vec<Node> = parts.into_iter().flatten().collect();
    Ok(layer(s, nodes))
}
