//! Numbers, lengths, viewBox and preserveAspectRatio, and the `transform` attribute, in f64.
//!
//! Numbers are scanned here rather than by svgtypes so that an overflowing literal such as
//! `1e999` is caught and reported as [`Error::InvalidNumber`] instead of being read as
//! "invalid attribute, use the default" (svgtypes rejects non-finite numbers silently).

use crate::{Error, Result};
use glam::{DAffine2, DVec2};
use svgtypes::{Align, AspectRatio, TransformListParser, TransformListToken};

/// CSS pixels per inch.
const PX_PER_IN: f64 = 96.0;

/// Scan a number (`[+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)?`) at the start
/// of `b`: its value (infinite when the literal overflows) and its length in bytes.
pub(crate) fn scan_number(b: &[u8]) -> Option<(f64, usize)> {
    let mut i = 0;
    if matches!(b.first(), Some(b'+' | b'-')) {
        i += 1;
    }
    let int_start = i;
    while b.get(i).is_some_and(u8::is_ascii_digit) {
        i += 1;
    }
    let mut digits = i > int_start;
    if b.get(i) == Some(&b'.') {
        let frac_start = i + 1;
        let mut j = frac_start;
        while b.get(j).is_some_and(u8::is_ascii_digit) {
            j += 1;
        }
        if j > frac_start || digits {
            digits = true;
            i = j;
        }
    }
    if !digits {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        if matches!(b.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        let exp_start = j;
        while b.get(j).is_some_and(u8::is_ascii_digit) {
            j += 1;
        }
        if j > exp_start {
            i = j;
        }
    }
    // The scanned bytes are ASCII, so this is valid UTF-8 and a valid Rust float literal.
    let text = std::str::from_utf8(&b[..i]).ok()?;
    text.parse::<f64>().ok().map(|v| (v, i))
}

/// Whether `text` holds a number literal that overflows f64 (e.g. `1e999`).
pub(crate) fn has_overflow(text: &str) -> bool {
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_digit() || c == b'.' || c == b'+' || c == b'-' {
            if let Some((v, n)) = scan_number(&b[i..]) {
                if !v.is_finite() {
                    return true;
                }
                i += n;
                continue;
            }
        }
        i += 1;
    }
    false
}

/// The error for an attribute whose number is not finite.
pub(crate) fn overflow(name: &str, text: &str) -> Error {
    let shown: String = text.chars().take(60).collect();
    Error::InvalidNumber(format!("{name}=\"{shown}\" is not a finite number"))
}

/// A length unit (CSS units SVG accepts).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Unit {
    None,
    Px,
    In,
    Cm,
    Mm,
    Pt,
    Pc,
    Q,
    Em,
    Ex,
    Percent,
    Vw,
    Vh,
    Vmin,
    Vmax,
}

/// A number with a unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Length {
    pub n: f64,
    pub unit: Unit,
}

impl Length {
    pub fn percent(n: f64) -> Length {
        Length {
            n,
            unit: Unit::Percent,
        }
    }
}

/// Which viewport dimension a percentage refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Axis {
    X,
    Y,
    /// sqrt((w² + h²) / 2), for radii, stroke widths and the like.
    Other,
}

/// What relative lengths resolve against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Units {
    /// The nearest viewport (viewBox size if it has one), for percentages.
    pub viewport: DVec2,
    /// The outermost viewport, for vw / vh / vmin / vmax.
    pub root: DVec2,
    /// The element's font size, for em and ex.
    pub font_size: f64,
}

impl Units {
    /// The length in user units.
    pub fn resolve(&self, l: Length, axis: Axis) -> f64 {
        let v = self.viewport;
        let r = self.root;
        let k = match l.unit {
            Unit::None | Unit::Px => 1.0,
            Unit::In => PX_PER_IN,
            Unit::Cm => PX_PER_IN / 2.54,
            Unit::Mm => PX_PER_IN / 25.4,
            Unit::Q => PX_PER_IN / 101.6,
            Unit::Pt => PX_PER_IN / 72.0,
            Unit::Pc => PX_PER_IN / 6.0,
            Unit::Em => self.font_size,
            Unit::Ex => self.font_size / 2.0,
            Unit::Percent => {
                let base = match axis {
                    Axis::X => v.x,
                    Axis::Y => v.y,
                    Axis::Other => ((v.x * v.x + v.y * v.y) / 2.0).sqrt(),
                };
                base / 100.0
            }
            Unit::Vw => r.x / 100.0,
            Unit::Vh => r.y / 100.0,
            Unit::Vmin => r.x.min(r.y) / 100.0,
            Unit::Vmax => r.x.max(r.y) / 100.0,
        };
        l.n * k
    }
}

/// Split a length's text after its number into a unit; `None` when it is not a unit.
fn unit(rest: &str) -> Option<Unit> {
    let u = rest.trim_end();
    Some(match u.to_ascii_lowercase().as_str() {
        "" => Unit::None,
        "px" => Unit::Px,
        "in" => Unit::In,
        "cm" => Unit::Cm,
        "mm" => Unit::Mm,
        "q" => Unit::Q,
        "pt" => Unit::Pt,
        "pc" => Unit::Pc,
        "em" => Unit::Em,
        "ex" => Unit::Ex,
        "%" => Unit::Percent,
        "vw" => Unit::Vw,
        "vh" => Unit::Vh,
        "vmin" => Unit::Vmin,
        "vmax" => Unit::Vmax,
        _ => return None,
    })
}

/// Parse one length. `Ok(None)` when the text is not a length (the attribute is then
/// ignored, as SVG says); an error when its number overflows.
pub(crate) fn parse_length(name: &str, text: &str) -> Result<Option<Length>> {
    let t = text.trim_start();
    let Some((n, len)) = scan_number(t.as_bytes()) else {
        return Ok(None);
    };
    if !n.is_finite() {
        return Err(overflow(name, text));
    }
    Ok(unit(&t[len..]).map(|unit| Length { n, unit }))
}

/// Parse a plain number (no unit). `Ok(None)` when invalid.
pub(crate) fn parse_number(name: &str, text: &str) -> Result<Option<f64>> {
    match parse_length(name, text)? {
        Some(Length {
            n,
            unit: Unit::None,
        }) => Ok(Some(n)),
        _ => Ok(None),
    }
}

/// Parse a number or a percentage as a fraction (`50%` → 0.5). `Ok(None)` when invalid.
pub(crate) fn parse_fraction(name: &str, text: &str) -> Result<Option<f64>> {
    match parse_length(name, text)? {
        Some(Length {
            n,
            unit: Unit::None,
        }) => Ok(Some(n)),
        Some(Length {
            n,
            unit: Unit::Percent,
        }) => Ok(Some(n / 100.0)),
        _ => Ok(None),
    }
}

/// Skip whitespace and at most one comma.
fn skip_separator(b: &[u8], mut i: usize) -> usize {
    while b.get(i).is_some_and(u8::is_ascii_whitespace) {
        i += 1;
    }
    if b.get(i) == Some(&b',') {
        i += 1;
        while b.get(i).is_some_and(u8::is_ascii_whitespace) {
            i += 1;
        }
    }
    i
}

/// A list of lengths separated by whitespace and/or commas (`stroke-dasharray`). Items are
/// read up to the first that is not a length; `complete` tells whether the whole text was
/// read.
pub(crate) fn parse_length_list(name: &str, text: &str) -> Result<(Vec<Length>, bool)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = skip_separator(b, 0);
    while i < b.len() {
        let Some((n, len)) = scan_number(&b[i..]) else {
            return Ok((out, false));
        };
        if !n.is_finite() {
            return Err(overflow(name, text));
        }
        i += len;
        let start = i;
        while b
            .get(i)
            .is_some_and(|c| c.is_ascii_alphabetic() || *c == b'%')
        {
            i += 1;
        }
        let Some(unit) = unit(&text[start..i]) else {
            return Ok((out, false));
        };
        out.push(Length { n, unit });
        i = skip_separator(b, i);
    }
    Ok((out, true))
}

/// A list of plain numbers (`points`, `viewBox`), up to the first item that is not one.
pub(crate) fn parse_number_list(name: &str, text: &str) -> Result<(Vec<f64>, bool)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = skip_separator(b, 0);
    while i < b.len() {
        let Some((n, len)) = scan_number(&b[i..]) else {
            return Ok((out, false));
        };
        if !n.is_finite() {
            return Err(overflow(name, text));
        }
        out.push(n);
        i = skip_separator(b, i + len);
    }
    Ok((out, true))
}

/// A `viewBox`: min-x, min-y, width, height; `None` when invalid or not positive in size
/// (then it is ignored).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ViewBox {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

pub(crate) fn parse_view_box(text: &str) -> Result<Option<ViewBox>> {
    let (v, complete) = parse_number_list("viewBox", text)?;
    if !complete || v.len() != 4 || v[2] <= 0.0 || v[3] <= 0.0 {
        return Ok(None);
    }
    Ok(Some(ViewBox {
        x: v[0],
        y: v[1],
        w: v[2],
        h: v[3],
    }))
}

/// `preserveAspectRatio`, defaulting to `xMidYMid meet` when missing or invalid.
pub(crate) fn parse_aspect(text: Option<&str>) -> AspectRatio {
    text.and_then(|t| t.parse().ok()).unwrap_or(AspectRatio {
        defer: false,
        align: Align::XMidYMid,
        slice: false,
    })
}

/// The transform that maps `vb` onto the viewport rectangle at `(x, y)` of size `(w, h)`.
pub(crate) fn view_box_transform(
    vb: ViewBox,
    par: AspectRatio,
    x: f64,
    y: f64,
    w: f64,
    h: f64,
) -> DAffine2 {
    let sx = w / vb.w;
    let sy = h / vb.h;
    let (sx, sy, fx, fy) = if par.align == Align::None {
        (sx, sy, 0.0, 0.0)
    } else {
        let s = if par.slice { sx.max(sy) } else { sx.min(sy) };
        let (fx, fy) = match par.align {
            Align::None | Align::XMinYMin => (0.0, 0.0),
            Align::XMidYMin => (0.5, 0.0),
            Align::XMaxYMin => (1.0, 0.0),
            Align::XMinYMid => (0.0, 0.5),
            Align::XMidYMid => (0.5, 0.5),
            Align::XMaxYMid => (1.0, 0.5),
            Align::XMinYMax => (0.0, 1.0),
            Align::XMidYMax => (0.5, 1.0),
            Align::XMaxYMax => (1.0, 1.0),
        };
        (s, s, fx, fy)
    };
    let tx = x - vb.x * sx + fx * (w - vb.w * sx);
    let ty = y - vb.y * sy + fy * (h - vb.h * sy);
    DAffine2::from_cols_array(&[sx, 0.0, 0.0, sy, tx, ty])
}

/// Parse a `transform` attribute into one matrix, composed in f64. An invalid list is
/// ignored (identity), as browsers do; overflowing numbers or a non-finite result are an
/// error.
pub(crate) fn parse_transform(text: &str) -> Result<DAffine2> {
    let mut t = DAffine2::IDENTITY;
    for token in TransformListParser::from(text) {
        let m = match token {
            Ok(TransformListToken::Matrix { a, b, c, d, e, f }) => {
                DAffine2::from_cols_array(&[a, b, c, d, e, f])
            }
            Ok(TransformListToken::Translate { tx, ty }) => {
                DAffine2::from_translation(DVec2::new(tx, ty))
            }
            Ok(TransformListToken::Scale { sx, sy }) => DAffine2::from_scale(DVec2::new(sx, sy)),
            Ok(TransformListToken::Rotate { angle }) => DAffine2::from_angle(angle.to_radians()),
            Ok(TransformListToken::SkewX { angle }) => {
                DAffine2::from_cols_array(&[1.0, 0.0, angle.to_radians().tan(), 1.0, 0.0, 0.0])
            }
            Ok(TransformListToken::SkewY { angle }) => {
                DAffine2::from_cols_array(&[1.0, angle.to_radians().tan(), 0.0, 1.0, 0.0, 0.0])
            }
            Err(_) => {
                if has_overflow(text) {
                    return Err(overflow("transform", text));
                }
                return Ok(DAffine2::IDENTITY);
            }
        };
        t *= m;
    }
    if !t.is_finite() {
        return Err(overflow("transform", text));
    }
    Ok(t)
}
