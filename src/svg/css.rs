//! The cascade: presentation attributes, `<style>` sheets and the `style` attribute.
//!
//! Style sheets support the selectors of [`super::selector`] (compounds of tags, classes,
//! ids, attribute selectors and `:first-child`, joined by combinators), in comma lists,
//! applied in order of CSS specificity, then source order. Rules with other selectors
//! (other pseudo-classes, pseudo-elements) and at-rules are skipped and reported.
//!
//! Bounded work: the sheet is read in one pass (an at-rule is skipped by scanning forward,
//! never by searching the rest of the text again); the selectors of a comma list share one
//! declaration block; rules are indexed by their subject's key (id, else first class, else
//! tag, else universal), so an element is checked only against the rules that can match
//! it; and the checks (every compound a combinator makes the matcher try counts) plus the
//! declarations handed out over the whole document are bounded by [`MAX_CASCADE_WORK`],
//! the memory of one element's declarations by the budget.

use super::selector::{Key, Selector};
use crate::budget::{bytes_of, Budget, Held};
use crate::{Error, Result};
use std::borrow::Cow;
use std::cell::Cell;
use std::collections::HashMap;

/// One declaration: property name, value, `!important`.
pub(crate) type Decl<'a> = (Cow<'a, str>, Cow<'a, str>, bool);

/// Properties read from attributes (other attributes are not presentation attributes here).
const PROPERTIES: &[&str] = &[
    "fill",
    "fill-opacity",
    "fill-rule",
    "stroke",
    "stroke-width",
    "stroke-linecap",
    "stroke-linejoin",
    "stroke-miterlimit",
    "stroke-dasharray",
    "stroke-dashoffset",
    "stroke-opacity",
    "opacity",
    "color",
    "visibility",
    "display",
    "font-size",
    "paint-order",
    "clip-path",
    "clip-rule",
    "mask",
    "filter",
    "marker-start",
    "marker-mid",
    "marker-end",
    "transform",
    "transform-origin",
    "overflow",
    "shape-rendering",
    "image-rendering",
    "stop-color",
    "stop-opacity",
    "color-interpolation",
];

/// Values a property takes in CSS but not as a presentation attribute (SVG 1.1's
/// `image-rendering` attribute knows `auto`, `optimizeSpeed` and `optimizeQuality` only;
/// usvg draws the same).
fn css_only(name: &str, value: &str) -> bool {
    name == "image-rendering"
        && matches!(
            value.trim(),
            "smooth" | "high-quality" | "crisp-edges" | "pixelated"
        )
}

/// Remove `/* … */` comments.
pub(crate) fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("/*") {
        out.push_str(&rest[..i]);
        rest = match rest[i + 2..].find("*/") {
            Some(j) => &rest[i + 2 + j + 2..],
            None => "",
        };
    }
    out.push_str(rest);
    out
}

/// Parse a CSS declaration block (`a: b; c: d !important`) into `out`.
pub(crate) fn parse_declarations<'a>(text: &'a str, out: &mut Vec<Decl<'a>>) {
    if text.contains("/*") {
        let clean = strip_comments(text);
        let mut owned = Vec::new();
        parse_declarations(&clean, &mut owned);
        out.extend(
            owned
                .into_iter()
                .map(|(n, v, i)| (Cow::Owned(n.into_owned()), Cow::Owned(v.into_owned()), i)),
        );
        return;
    }
    for item in text.split(';') {
        let Some((name, value)) = item.split_once(':') else {
            continue;
        };
        let name = name.trim();
        let mut value = value.trim();
        let mut important = false;
        if let Some(i) = value.rfind('!') {
            if value[i + 1..].trim().eq_ignore_ascii_case("important") {
                important = true;
                value = value[..i].trim_end();
            }
        }
        if !name.is_empty() && !value.is_empty() {
            out.push((Cow::Borrowed(name), Cow::Borrowed(value), important));
        }
    }
}

/// Selector checks plus declarations handed out, over a whole document, at most: about a
/// second of work (some 16 million; 80 ns each at worst, when every rule matches). An
/// ordinary document needs a few per element; this refuses sheets whose rules all match
/// every element of a large document (rules × elements).
pub(crate) const MAX_CASCADE_WORK: u64 = 1 << 24;

/// Every declaration that applies to `node`, lowest priority first: presentation attributes,
/// style sheet rules by specificity, the `style` attribute, then `!important` ones. The
/// returned guard holds the budget for the list while the caller uses it.
pub(crate) fn declarations<'a, 'b>(
    node: roxmltree::Node<'a, '_>,
    sheet: &'a Sheet,
    budget: &'b Budget,
) -> Result<(Vec<Decl<'a>>, Held<'b>)> {
    let attributes = node.attributes().len();
    let style = node.attribute("style");
    let hits = sheet.matching(node, budget)?;
    let from_sheet: usize = hits.iter().map(|&b| sheet.blocks[b as usize].len()).sum();
    sheet.spend(from_sheet as u64)?;
    // At most one declaration per attribute, per matched one, per two bytes of `style`.
    let bound = attributes + from_sheet + style.map_or(0, |s| s.len() / 2 + 1);
    let held = budget.hold(
        "the style declarations of one element",
        2 * bytes_of::<Decl>(bound),
    )?;
    let mut decls: Vec<Decl<'a>> = Vec::with_capacity(attributes + from_sheet);
    for a in node.attributes() {
        if a.namespace().is_none()
            && PROPERTIES.contains(&a.name())
            && !css_only(a.name(), a.value())
        {
            decls.push((Cow::Borrowed(a.name()), Cow::Borrowed(a.value()), false));
        }
    }
    for b in hits {
        for (n, v, imp) in &sheet.blocks[b as usize] {
            decls.push((Cow::Borrowed(n.as_str()), Cow::Borrowed(v.as_str()), *imp));
        }
    }
    if let Some(style) = style {
        parse_declarations(style, &mut decls);
    }
    if decls.iter().any(|d| d.2) {
        let (important, mut normal): (Vec<_>, Vec<_>) = decls.into_iter().partition(|d| d.2);
        normal.extend(important);
        decls = normal;
    }
    Ok((decls, held))
}

/// One selector of a rule, and the declaration block it shares with the rest of its list.
#[derive(Debug)]
struct Rule {
    selector: Selector,
    block: u32,
}

/// The rules of every `<style>` element of a document, in order.
#[derive(Debug, Default)]
pub(crate) struct Sheet {
    rules: Vec<Rule>,
    /// Declaration blocks in source order, each shared by the selectors of its rule.
    blocks: Vec<Vec<(String, String, bool)>>,
    /// Rule indices by key.
    by_id: HashMap<String, Vec<u32>>,
    by_class: HashMap<String, Vec<u32>>,
    by_tag: HashMap<String, Vec<u32>>,
    universal: Vec<u32>,
    /// Cascade work done so far (see [`MAX_CASCADE_WORK`]).
    work: Cell<u64>,
}

impl Sheet {
    /// Add the rules of one style sheet, charging what they take to `held` (they live as
    /// long as the reader). Returns `false` if some rule was skipped.
    pub fn add(&mut self, text: &str, held: &mut Held) -> Result<bool> {
        // Two cleaned copies of the text exist while it is read.
        let _copies = held.budget().hold("a style sheet", 2 * text.len() as u64)?;
        let text = strip_comments(text).replace("<!--", "").replace("-->", "");
        let mut rest = text.as_str();
        let mut all = true;
        loop {
            rest = rest.trim_start();
            if rest.is_empty() {
                break;
            }
            if rest.starts_with('@') {
                all = false;
                // Skip the at-rule: up to `;` or its whole `{ … }` block, whichever comes
                // first (one forward scan, so skipping is linear in the text).
                rest = match rest.find([';', '{']) {
                    Some(i) if rest.as_bytes()[i] == b';' => &rest[i + 1..],
                    Some(i) => skip_block(&rest[i..]),
                    None => "",
                };
                continue;
            }
            let Some(open) = rest.find('{') else {
                all = false;
                break;
            };
            let selectors = &rest[..open];
            let after = &rest[open + 1..];
            let close = after.find('}').unwrap_or(after.len());
            let block = &after[..close];
            rest = after.get(close + 1..).unwrap_or("");
            let mut decls = Vec::new();
            parse_declarations(block, &mut decls);
            let bytes = decls
                .iter()
                .map(|(n, v, _)| (n.len() + v.len()) as u64 + 64)
                .sum::<u64>()
                + bytes_of::<Vec<(String, String, bool)>>(2);
            held.grow("style sheet declarations", bytes)?;
            let index = self.blocks.len() as u32;
            self.blocks.push(
                decls
                    .into_iter()
                    .map(|(n, v, i)| (n.into_owned(), v.into_owned(), i))
                    .collect(),
            );
            for s in selectors.split(',') {
                let Some(selector) = Selector::parse(s) else {
                    all = false;
                    continue;
                };
                let bytes = selector.bytes() + bytes_of::<Rule>(1);
                held.grow("style sheet selectors", bytes)?;
                let rule = self.rules.len() as u32;
                let file = |map: &mut HashMap<String, Vec<u32>>, name: &str| {
                    map.entry(name.to_string()).or_default().push(rule)
                };
                match selector.key() {
                    Key::Id(n) => file(&mut self.by_id, n),
                    Key::Class(n) => file(&mut self.by_class, n),
                    Key::Tag(n) => file(&mut self.by_tag, n),
                    Key::Universal => self.universal.push(rule),
                }
                self.rules.push(Rule {
                    selector,
                    block: index,
                });
            }
        }
        Ok(all)
    }

    /// Count `units` of cascade work; an error past [`MAX_CASCADE_WORK`].
    fn spend(&self, units: u64) -> Result<()> {
        let work = self.work.get().saturating_add(units);
        self.work.set(work);
        if work > MAX_CASCADE_WORK {
            return Err(Error::Budget(format!(
                "over the style sheet budget of {MAX_CASCADE_WORK} selector checks and \
                 declarations: {} rules matched against the document's elements need more",
                self.rules.len()
            )));
        }
        Ok(())
    }

    /// The declaration blocks matching `node`, in cascade order (by specificity, then source
    /// order). A block matched by several selectors of its list counts once, at the highest
    /// specificity among them, which is where the cascade puts it.
    fn matching(&self, node: roxmltree::Node, budget: &Budget) -> Result<Vec<u32>> {
        if self.rules.is_empty() {
            return Ok(Vec::new());
        }
        let tag = node.tag_name().name();
        let id = node.attribute("id");
        let class = node.attribute("class").unwrap_or("");
        let _classes_held = budget.hold(
            "the classes of one element",
            bytes_of::<&str>(class.len() / 2 + 1),
        )?;
        let mut classes: Vec<&str> = class.split_ascii_whitespace().collect();
        classes.sort_unstable();
        classes.dedup();
        let keys = id
            .map(Key::Id)
            .into_iter()
            .chain(classes.iter().map(|c| Key::Class(c)))
            .chain([Key::Tag(tag), Key::Universal]);
        let mut hits: Vec<(u32, u32)> = Vec::new();
        for key in keys {
            self.spend(1)?;
            let rules = match key {
                Key::Id(n) => self.by_id.get(n),
                Key::Class(n) => self.by_class.get(n),
                Key::Tag(n) => self.by_tag.get(n),
                Key::Universal => Some(&self.universal),
            };
            let rules = rules.map_or(&[][..], Vec::as_slice);
            // Refused before the work, not after.
            self.spend(rules.len() as u64)?;
            for &r in rules {
                let rule = &self.rules[r as usize];
                if rule
                    .selector
                    .matches(node, &classes, &|units| self.spend(units))?
                {
                    hits.push((rule.block, rule.selector.specificity()));
                }
            }
        }
        // One hit per block, at its highest specificity.
        hits.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)));
        hits.dedup_by_key(|h| h.0);
        hits.sort_unstable_by_key(|&(block, spec)| (spec, block));
        Ok(hits.into_iter().map(|(block, _)| block).collect())
    }
}

/// The text after a `{ … }` block that starts `s`, with nested blocks.
fn skip_block(s: &str) -> &str {
    let mut depth = 0usize;
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return &s[i + 1..];
                }
            }
            _ => {}
        }
    }
    ""
}
