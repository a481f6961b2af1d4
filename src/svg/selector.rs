//! CSS selectors of style sheets (Selectors Level 3): compounds of `*`, `tag`, `.class`,
//! `#id`, attribute selectors (`[a]`, `[a=v]`, `[a~=v]`, `[a|=v]`, `[a^=v]`, `[a$=v]`,
//! `[a*=v]`) and `:first-child`, joined by the descendant (` `), child (`>`), next-sibling
//! (`+`) and subsequent-sibling (`~`) combinators.
//!
//! Matching runs right to left from the element (the subject is the last compound), trying
//! every ancestor or earlier sibling a combinator allows. Each compound check is charged to
//! the caller's cascade work (one unit, plus one per 64 bytes of class or attribute text it
//! reads), so a selector such as `g g g g rect` in a deep document costs what it checks and
//! is refused past the document's bound instead of going quadratic unchecked. Selectors are
//! at most [`MAX_COMPOUNDS`] compounds long, which bounds the recursion.

use crate::budget::bytes_of;
use crate::Result;
use roxmltree::Node;

/// Compounds in one selector, at most (longer selectors are skipped and reported).
pub(crate) const MAX_COMPOUNDS: usize = 32;

/// A selector: its compounds left to right, and the combinator before each but the first.
#[derive(Debug)]
pub(crate) struct Selector {
    compounds: Vec<Compound>,
    combinators: Vec<Combinator>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Combinator {
    Descendant,
    Child,
    Next,
    Subsequent,
}

/// Simple selectors that must all hold for one element.
#[derive(Debug, Default)]
struct Compound {
    tag: Option<String>,
    id: Option<String>,
    classes: Vec<String>,
    attributes: Vec<Attribute>,
    first_child: bool,
}

/// `[name]`, or `[name OP value]`.
#[derive(Debug)]
struct Attribute {
    name: String,
    test: Option<(Op, String)>,
}

#[derive(Clone, Copy, Debug)]
enum Op {
    /// `=`
    Equals,
    /// `~=`: one of the whitespace-separated words.
    Word,
    /// `|=`: equal, or followed by `-`.
    Dash,
    /// `^=`
    Prefix,
    /// `$=`
    Suffix,
    /// `*=`
    Substring,
}

/// Where a rule is filed: the part an element must have for the rule to match.
pub(crate) enum Key<'s> {
    Id(&'s str),
    Class(&'s str),
    Tag(&'s str),
    Universal,
}

fn ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '-' || c == '_' || !c.is_ascii()
}

/// The identifier at the start of `s` and the rest; `None` when there is none.
fn ident(s: &str) -> Option<(&str, &str)> {
    let end = s.find(|c: char| !ident_char(c)).unwrap_or(s.len());
    (end > 0).then(|| s.split_at(end))
}

impl Selector {
    /// Parse a selector; `None` for anything outside the supported grammar.
    pub fn parse(text: &str) -> Option<Selector> {
        let mut sel = Selector {
            compounds: Vec::new(),
            combinators: Vec::new(),
        };
        let mut rest = text.trim();
        loop {
            let (compound, after) = Compound::parse(rest)?;
            sel.compounds.push(compound);
            if sel.compounds.len() > MAX_COMPOUNDS {
                return None;
            }
            let trimmed = after.trim_start();
            if trimmed.is_empty() {
                return Some(sel);
            }
            let spaced = trimmed.len() < after.len();
            let (combinator, next) = match trimmed.as_bytes()[0] {
                b'>' => (Combinator::Child, &trimmed[1..]),
                b'+' => (Combinator::Next, &trimmed[1..]),
                b'~' => (Combinator::Subsequent, &trimmed[1..]),
                _ if spaced => (Combinator::Descendant, trimmed),
                _ => return None,
            };
            sel.combinators.push(combinator);
            rest = next.trim_start();
        }
    }

    fn subject(&self) -> &Compound {
        self.compounds.last().expect("a selector has a compound")
    }

    pub fn key(&self) -> Key<'_> {
        let s = self.subject();
        if let Some(id) = &s.id {
            Key::Id(id)
        } else if let Some(c) = s.classes.first() {
            Key::Class(c)
        } else if let Some(t) = &s.tag {
            Key::Tag(t)
        } else {
            Key::Universal
        }
    }

    /// CSS specificity (ids, classes + attributes + pseudo-classes, tags), packed so that
    /// comparing the numbers compares the triples.
    pub fn specificity(&self) -> u32 {
        let (mut a, mut b, mut c) = (0u32, 0u32, 0u32);
        for s in &self.compounds {
            a += s.id.is_some() as u32;
            b += (s.classes.len() + s.attributes.len() + s.first_child as usize) as u32;
            c += s.tag.is_some() as u32;
        }
        a.min(255) << 16 | b.min(255) << 8 | c.min(255)
    }

    /// Bytes this selector takes in the sheet (an estimate with allocator overhead).
    pub fn bytes(&self) -> u64 {
        let strings = |s: &Compound| -> u64 {
            let names = s.tag.iter().chain(&s.id).chain(&s.classes);
            let attrs = s.attributes.iter().map(|a| {
                a.name.len() as u64 + a.test.as_ref().map_or(0, |t| t.1.len() as u64 + 32) + 64
            });
            names.map(|n| n.len() as u64 + 32).sum::<u64>() + attrs.sum::<u64>()
        };
        self.compounds.iter().map(strings).sum::<u64>()
            + bytes_of::<Compound>(self.compounds.len())
            + bytes_of::<Combinator>(self.combinators.len())
            + 32
    }

    /// Whether the selector matches `node`, whose classes (sorted, deduplicated) are
    /// `classes`; `spend` is charged for every compound checked.
    pub fn matches(
        &self,
        node: Node,
        classes: &[&str],
        spend: &dyn Fn(u64) -> Result<()>,
    ) -> Result<bool> {
        spend(1 + self.subject().classes.len() as u64)?;
        if !self.subject().matches_subject(node, classes, spend)? {
            return Ok(false);
        }
        self.matches_before(self.compounds.len() - 1, node, spend)
    }

    /// Whether compounds `..i` match around `node`, which matched compound `i`.
    fn matches_before(
        &self,
        i: usize,
        node: Node,
        spend: &dyn Fn(u64) -> Result<()>,
    ) -> Result<bool> {
        if i == 0 {
            return Ok(true);
        }
        let compound = &self.compounds[i - 1];
        let candidate = |n: Node| -> Result<bool> {
            Ok(compound.matches(n, spend)? && self.matches_before(i - 1, n, spend)?)
        };
        match self.combinators[i - 1] {
            Combinator::Child => match node.parent_element() {
                Some(p) => candidate(p),
                None => Ok(false),
            },
            Combinator::Next => match node.prev_sibling_element() {
                Some(p) => candidate(p),
                None => Ok(false),
            },
            Combinator::Descendant => {
                // When the combinator before compound i − 1 is a descendant one too, a
                // higher ancestor can only do worse than the nearest that matches it (its
                // own ancestors are fewer), so the search stops there: chains of
                // descendant combinators cost the depth, not its power.
                let greedy = i == 1 || self.combinators[i - 2] == Combinator::Descendant;
                for a in node.ancestors().skip(1).filter(Node::is_element) {
                    if compound.matches(a, spend)? {
                        if self.matches_before(i - 1, a, spend)? {
                            return Ok(true);
                        }
                        if greedy {
                            return Ok(false);
                        }
                    }
                }
                Ok(false)
            }
            Combinator::Subsequent => {
                let mut s = node.prev_sibling_element();
                while let Some(p) = s {
                    if candidate(p)? {
                        return Ok(true);
                    }
                    s = p.prev_sibling_element();
                }
                Ok(false)
            }
        }
    }
}

impl Compound {
    /// Parse a compound at the start of `text`: it and the text after it.
    fn parse(text: &str) -> Option<(Compound, &str)> {
        let mut c = Compound::default();
        let mut rest = text;
        if let Some(r) = rest.strip_prefix('*') {
            rest = r;
        } else if let Some((tag, r)) = ident(rest) {
            c.tag = Some(tag.to_string());
            rest = r;
        }
        let mut any = rest.len() < text.len();
        while let Some(first) = rest.chars().next() {
            match first {
                '.' => {
                    let (name, r) = ident(&rest[1..])?;
                    c.classes.push(name.to_string());
                    rest = r;
                }
                '#' if c.id.is_none() => {
                    let (name, r) = ident(&rest[1..])?;
                    c.id = Some(name.to_string());
                    rest = r;
                }
                '[' => {
                    let (a, r) = Attribute::parse(&rest[1..])?;
                    c.attributes.push(a);
                    rest = r;
                }
                ':' => {
                    rest = rest.strip_prefix(":first-child")?;
                    if rest.starts_with(ident_char) {
                        return None;
                    }
                    c.first_child = true;
                }
                _ => break,
            }
            any = true;
        }
        any.then_some((c, rest))
    }

    /// The checks of [`Compound::matches`] but the classes, which `classes` (sorted) holds.
    fn matches_subject(
        &self,
        node: Node,
        classes: &[&str],
        spend: &dyn Fn(u64) -> Result<()>,
    ) -> Result<bool> {
        if !self
            .classes
            .iter()
            .all(|c| classes.binary_search(&c.as_str()).is_ok())
        {
            return Ok(false);
        }
        self.matches_except_classes(node, spend)
    }

    /// Whether `node` satisfies every part.
    fn matches(&self, node: Node, spend: &dyn Fn(u64) -> Result<()>) -> Result<bool> {
        spend(1)?;
        if !self.classes.is_empty() {
            let class = node.attribute("class").unwrap_or("");
            spend((class.len() as u64 / 64) * self.classes.len() as u64)?;
            let has = |c: &String| class.split_ascii_whitespace().any(|k| k == c);
            if !self.classes.iter().all(has) {
                return Ok(false);
            }
        }
        self.matches_except_classes(node, spend)
    }

    fn matches_except_classes(
        &self,
        node: Node,
        spend: &dyn Fn(u64) -> Result<()>,
    ) -> Result<bool> {
        let tag_ok = self
            .tag
            .as_deref()
            .is_none_or(|t| t == node.tag_name().name());
        let id_ok = self
            .id
            .as_deref()
            .is_none_or(|i| Some(i) == node.attribute("id"));
        if !(tag_ok && id_ok) || (self.first_child && node.prev_sibling_element().is_some()) {
            return Ok(false);
        }
        for a in &self.attributes {
            let Some(value) = node.attribute(a.name.as_str()) else {
                return Ok(false);
            };
            spend(value.len() as u64 / 64)?;
            if !a.holds(value) {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

impl Attribute {
    /// Parse an attribute selector after its `[`: it and the text after its `]`.
    fn parse(text: &str) -> Option<(Attribute, &str)> {
        let (name, rest) = ident(text.trim_start())?;
        let rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix(']') {
            let a = Attribute {
                name: name.to_string(),
                test: None,
            };
            return Some((a, after));
        }
        let ops = [
            ("=", Op::Equals),
            ("~=", Op::Word),
            ("|=", Op::Dash),
            ("^=", Op::Prefix),
            ("$=", Op::Suffix),
            ("*=", Op::Substring),
        ];
        let (op, rest) = ops
            .iter()
            .find_map(|&(t, op)| rest.strip_prefix(t).map(|r| (op, r)))?;
        let rest = rest.trim_start();
        let (value, rest) = match rest.chars().next()? {
            q @ ('"' | '\'') => {
                let end = rest[1..].find(q)?;
                (&rest[1..1 + end], &rest[end + 2..])
            }
            _ => ident(rest)?,
        };
        let after = rest.trim_start().strip_prefix(']')?;
        let a = Attribute {
            name: name.to_string(),
            test: Some((op, value.to_string())),
        };
        Some((a, after))
    }

    /// Whether an attribute of this value satisfies the test.
    fn holds(&self, value: &str) -> bool {
        let Some((op, want)) = &self.test else {
            return true;
        };
        let want = want.as_str();
        match op {
            Op::Equals => value == want,
            Op::Word => !want.is_empty() && value.split_ascii_whitespace().any(|w| w == want),
            Op::Dash => {
                value == want || (value.starts_with(want) && value[want.len()..].starts_with('-'))
            }
            Op::Prefix => !want.is_empty() && value.starts_with(want),
            Op::Suffix => !want.is_empty() && value.ends_with(want),
            Op::Substring => !want.is_empty() && value.contains(want),
        }
    }
}
