//! The cascade: presentation attributes, `<style>` sheets and the `style` attribute.
//!
//! Style sheets support simple selectors only: `*`, `tag`, `.class`, `#id` and compounds of
//! them (`rect.a.b#c`), in comma lists. Rules with other selectors (combinators,
//! pseudo-classes, attribute selectors) and at-rules are skipped and reported.

use std::borrow::Cow;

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
    "mask",
    "filter",
    "marker-start",
    "marker-mid",
    "marker-end",
];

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

/// Every declaration that applies to `node`, lowest priority first: presentation attributes,
/// style sheet rules by specificity, the `style` attribute, then `!important` ones.
pub(crate) fn declarations<'a>(node: roxmltree::Node<'a, '_>, sheet: &'a Sheet) -> Vec<Decl<'a>> {
    let mut decls: Vec<Decl<'a>> = Vec::new();
    for a in node.attributes() {
        if a.namespace().is_none() && PROPERTIES.contains(&a.name()) {
            decls.push((Cow::Borrowed(a.name()), Cow::Borrowed(a.value()), false));
        }
    }
    sheet.declarations(node, &mut decls);
    if let Some(style) = node.attribute("style") {
        parse_declarations(style, &mut decls);
    }
    if decls.iter().any(|d| d.2) {
        let (important, mut normal): (Vec<_>, Vec<_>) = decls.into_iter().partition(|d| d.2);
        normal.extend(important);
        decls = normal;
    }
    decls
}

/// A compound selector of simple parts.
#[derive(Debug, Default)]
struct Selector {
    tag: Option<String>,
    id: Option<String>,
    classes: Vec<String>,
}

impl Selector {
    /// Parse a compound selector; `None` for anything beyond the simple subset.
    fn parse(text: &str) -> Option<Selector> {
        let text = text.trim();
        if text.is_empty() {
            return None;
        }
        let ident = |c: char| c.is_alphanumeric() || c == '-' || c == '_' || !c.is_ascii();
        let mut sel = Selector::default();
        let mut rest = text;
        if let Some(r) = rest.strip_prefix('*') {
            rest = r;
        } else {
            let end = rest.find(|c: char| !ident(c)).unwrap_or(rest.len());
            if end > 0 {
                sel.tag = Some(rest[..end].to_string());
                rest = &rest[end..];
            }
        }
        while let Some(c) = rest.chars().next() {
            let body = &rest[c.len_utf8()..];
            let end = body.find(|c: char| !ident(c)).unwrap_or(body.len());
            if end == 0 {
                return None;
            }
            let name = body[..end].to_string();
            match c {
                '.' => sel.classes.push(name),
                '#' if sel.id.is_none() => sel.id = Some(name),
                _ => return None,
            }
            rest = &body[end..];
        }
        Some(sel)
    }

    fn specificity(&self) -> u32 {
        (self.id.is_some() as u32) << 16
            | (self.classes.len() as u32) << 8
            | self.tag.is_some() as u32
    }

    fn matches(&self, node: roxmltree::Node) -> bool {
        if let Some(t) = &self.tag {
            if node.tag_name().name() != t {
                return false;
            }
        }
        if let Some(id) = &self.id {
            if node.attribute("id") != Some(id.as_str()) {
                return false;
            }
        }
        if !self.classes.is_empty() {
            let class = node.attribute("class").unwrap_or("");
            if !self
                .classes
                .iter()
                .all(|c| class.split_ascii_whitespace().any(|k| k == c))
            {
                return false;
            }
        }
        true
    }
}

#[derive(Debug)]
struct Rule {
    selector: Selector,
    decls: Vec<(String, String, bool)>,
}

/// The rules of every `<style>` element of a document, in order.
#[derive(Debug, Default)]
pub(crate) struct Sheet {
    rules: Vec<Rule>,
}

impl Sheet {
    /// Add the rules of one style sheet; returns `false` if some rule was skipped.
    pub fn add(&mut self, text: &str) -> bool {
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
                // Skip the at-rule: up to `;` or its whole `{ … }` block.
                let semi = rest.find(';');
                let brace = rest.find('{');
                rest = match (semi, brace) {
                    (Some(s), Some(b)) if s < b => &rest[s + 1..],
                    (Some(s), None) => &rest[s + 1..],
                    (_, Some(b)) => skip_block(&rest[b..]),
                    (None, None) => "",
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
            let decls: Vec<(String, String, bool)> = decls
                .into_iter()
                .map(|(n, v, i)| (n.into_owned(), v.into_owned(), i))
                .collect();
            for s in selectors.split(',') {
                match Selector::parse(s) {
                    Some(selector) => self.rules.push(Rule {
                        selector,
                        decls: decls.clone(),
                    }),
                    None => all = false,
                }
            }
        }
        all
    }

    /// Append the declarations of the rules matching `node`, by specificity then order.
    pub fn declarations<'a>(&'a self, node: roxmltree::Node, out: &mut Vec<Decl<'a>>) {
        if self.rules.is_empty() {
            return;
        }
        let mut hits: Vec<(u32, usize)> = self
            .rules
            .iter()
            .enumerate()
            .filter(|(_, r)| r.selector.matches(node))
            .map(|(i, r)| (r.selector.specificity(), i))
            .collect();
        hits.sort_unstable();
        for (_, i) in hits {
            for (n, v, imp) in &self.rules[i].decls {
                out.push((Cow::Borrowed(n.as_str()), Cow::Borrowed(v.as_str()), *imp));
            }
        }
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
