//! How much text expanding a document's entities makes, found before the XML parser expands
//! anything.
//!
//! roxmltree expands the general entities of the internal DTD subset (`<!ENTITY name "…">`)
//! wherever text or an attribute references them, nesting at most 10 deep with at most 255
//! references under one top-level reference, but with no limit on top-level references. A
//! 1 MB entity referenced 200 times inside a second one makes each reference to the second
//! 200 MB, and fifty of those make 10 GB of text (merged into one string). This module reads
//! the internal subset the way roxmltree does (first declaration of a name wins, external
//! entities are not loaded) and adds up, over every reference outside the DTD, the length of
//! its full expansion — an upper bound, since references in comments or CDATA count too.

use std::collections::{HashMap, HashSet};

/// What expanding the document's entity references makes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Expansion {
    /// Bytes of entity text (saturating).
    pub bytes: u64,
    /// References expanded, nested ones included (each is one piece of text to merge).
    pub references: u64,
}

/// Entities nested deeper than this are refused by roxmltree (its loop detector), so their
/// expansion is never made.
const MAX_DEPTH: usize = 10;

/// Predefined entities, which stand for one character (never declared ones).
const PREDEFINED: &[&str] = &["lt", "gt", "amp", "apos", "quot"];

/// The expansion of every entity reference in `text` (after its DTD).
pub(crate) fn expansion(text: &str) -> Expansion {
    let Some((entities, body)) = internal_subset(text) else {
        return Expansion::default();
    };
    if entities.is_empty() {
        return Expansion::default();
    }
    let mut sizes = Sizes {
        entities: &entities,
        memo: HashMap::new(),
        open: HashSet::new(),
    };
    let mut total = Expansion::default();
    for name in references(body) {
        if PREDEFINED.contains(&name) {
            continue;
        }
        if let Ok(s) = sizes.walk(name, 1) {
            total.bytes = total.bytes.saturating_add(s.expansion.bytes);
            total.references = total.references.saturating_add(s.expansion.references);
        }
    }
    total
}

/// An entity's full expansion and the nesting depth it takes (1 for text without
/// references).
#[derive(Clone, Copy)]
struct Sized {
    expansion: Expansion,
    height: usize,
}

/// Why the parser refuses a reference.
enum Refused {
    /// Wherever it is used: a loop or an undeclared name inside.
    Always,
    /// At this depth: it nests past [`MAX_DEPTH`] from here.
    TooDeep,
}

/// Full expansions by entity name, memoised.
struct Sizes<'t, 'm> {
    entities: &'m HashMap<&'t str, &'t str>,
    memo: HashMap<&'t str, Option<Sized>>,
    /// Entities being expanded (a reference back to one is a loop).
    open: HashSet<&'t str>,
}

impl<'t> Sizes<'t, '_> {
    /// The expansion of a reference to `name` at nesting `depth` (1 outside the DTD).
    /// Recursion is at most [`MAX_DEPTH`] deep; each entity is expanded once unless it was
    /// too deep from where it was first met.
    fn walk(&mut self, name: &'t str, depth: usize) -> Result<Sized, Refused> {
        match self.memo.get(name) {
            Some(Some(s)) if depth + s.height - 1 <= MAX_DEPTH => return Ok(*s),
            Some(Some(_)) => return Err(Refused::TooDeep),
            Some(None) => return Err(Refused::Always),
            None => {}
        }
        let Some(&value) = self.entities.get(name) else {
            return Err(Refused::Always);
        };
        if depth > MAX_DEPTH {
            return Err(Refused::TooDeep);
        }
        if !self.open.insert(name) {
            return Err(Refused::Always);
        }
        let mut sized = Sized {
            expansion: Expansion {
                bytes: value.len() as u64,
                references: 1,
            },
            height: 1,
        };
        let mut refused = None;
        for inner in references(value) {
            if PREDEFINED.contains(&inner) {
                continue;
            }
            match self.walk(inner, depth + 1) {
                Ok(sub) => {
                    let e = &mut sized.expansion;
                    e.bytes = e.bytes.saturating_add(sub.expansion.bytes);
                    e.references = e.references.saturating_add(sub.expansion.references);
                    sized.height = sized.height.max(sub.height + 1);
                }
                Err(r) => {
                    refused = Some(r);
                    break;
                }
            }
        }
        self.open.remove(name);
        match refused {
            None => {
                self.memo.insert(name, Some(sized));
                Ok(sized)
            }
            Some(Refused::TooDeep) if depth > 1 => Err(Refused::TooDeep),
            // A loop, or too deep from depth 1, which is too deep from anywhere.
            Some(_) => {
                self.memo.insert(name, None);
                Err(Refused::Always)
            }
        }
    }
}

/// The names of the entity references `&name;` in `text` (character references excluded).
fn references(text: &str) -> impl Iterator<Item = &str> {
    text.match_indices('&').filter_map(move |(i, _)| {
        let rest = &text[i + 1..];
        let end = rest.find(|c: char| c == ';' || c == '&' || c == '<' || c.is_whitespace())?;
        (rest.as_bytes()[end] == b';' && end > 0 && !rest.starts_with('#')).then(|| &rest[..end])
    })
}

/// The entities of the internal DTD subset (name → literal value, first declaration wins)
/// and the text after the DTD; `None` when there is no internal subset.
fn internal_subset(text: &str) -> Option<(HashMap<&str, &str>, &str)> {
    let mut s = skip_prolog(text).strip_prefix("<!DOCTYPE")?;
    // `<!DOCTYPE name ExternalID? [` — quoted literals may hold `[` or `>`.
    loop {
        s = s.trim_start();
        match s.as_bytes().first()? {
            b'[' => break,
            b'>' => return None,
            q @ (b'"' | b'\'') => {
                let end = s[1..].find(*q as char)?;
                s = &s[end + 2..];
            }
            _ => {
                let end = s
                    .find(|c: char| c.is_whitespace() || matches!(c, '[' | '>' | '"' | '\''))
                    .unwrap_or(s.len());
                s = &s[end.max(1)..];
            }
        }
    }
    s = &s[1..];
    let mut entities = HashMap::new();
    loop {
        s = s.trim_start();
        if let Some(rest) = s.strip_prefix("<!ENTITY") {
            let (decl, rest) = entity_declaration(rest)?;
            if let Some((name, value)) = decl {
                entities.entry(name).or_insert(value);
            }
            s = rest;
        } else if let Some(rest) = s.strip_prefix("<!--") {
            s = &rest[rest.find("-->")? + 3..];
        } else if let Some(rest) = s.strip_prefix("<?") {
            s = &rest[rest.find("?>")? + 2..];
        } else if s.starts_with("<!ELEMENT")
            || s.starts_with("<!ATTLIST")
            || s.starts_with("<!NOTATION")
        {
            // As the parser does: up to the next `>`.
            s = &s[s.find('>')? + 1..];
        } else if let Some(rest) = s.strip_prefix(']') {
            let rest = rest.trim_start().strip_prefix('>')?;
            return Some((entities, rest));
        } else {
            // Something the parser refuses.
            return None;
        }
    }
}

/// An internal entity's name and literal value.
type Entity<'t> = (&'t str, &'t str);

/// One `<!ENTITY` declaration after its keyword: `(name, literal value)` for an internal
/// entity (general or parameter: the parser keeps both under their names), `None` for an
/// external one (not loaded), and the text after the declaration.
fn entity_declaration(s: &str) -> Option<(Option<Entity<'_>>, &str)> {
    let mut s = s.trim_start();
    if let Some(rest) = s.strip_prefix('%') {
        s = rest.trim_start();
    }
    let end = s.find(|c: char| c.is_whitespace())?;
    let name = &s[..end];
    s = s[end..].trim_start();
    let decl = match s.as_bytes().first()? {
        q @ (b'"' | b'\'') => {
            let len = s[1..].find(*q as char)?;
            let value = &s[1..1 + len];
            s = &s[len + 2..];
            Some((name, value))
        }
        _ => {
            // SYSTEM "…" or PUBLIC "…" "…" (NDATA …): skip the quoted literals.
            loop {
                s = s.trim_start();
                match s.as_bytes().first()? {
                    b'>' => break,
                    q @ (b'"' | b'\'') => {
                        let len = s[1..].find(*q as char)?;
                        s = &s[len + 2..];
                    }
                    _ => s = &s[s.find(|c: char| c.is_whitespace() || c == '>')?..],
                }
            }
            None
        }
    };
    let rest = s.trim_start().strip_prefix('>')?;
    Some((decl, rest))
}

/// `text` after its XML declaration, comments, processing instructions and white space.
fn skip_prolog(mut s: &str) -> &str {
    loop {
        s = s.trim_start();
        if let Some(rest) = s.strip_prefix("<!--") {
            match rest.find("-->") {
                Some(i) => s = &rest[i + 3..],
                None => return "",
            }
        } else if let Some(rest) = s.strip_prefix("<?") {
            match rest.find("?>") {
                Some(i) => s = &rest[i + 2..],
                None => return "",
            }
        } else {
            return s;
        }
    }
}
