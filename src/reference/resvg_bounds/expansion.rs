//! Check 2, expansion: the elements a document has once every reference is expanded.

use super::{Refusal, ATTRIBUTE_BYTES_PER_ELEMENT, MAX_EXPANDED_ELEMENTS, MAX_EXPANSION_EDGES};

/// The XML options usvg's own `Tree::from_str` uses.
pub(crate) fn xml_options<'a>() -> roxmltree::ParsingOptions<'a> {
    roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    }
}

/// Elements usvg converts only where they are referenced (or, for `defs`, whose content
/// it converts only that way): met as a child, each counts as one element.
const RESOURCES: &[&str] = &[
    "defs",
    "clipPath",
    "mask",
    "marker",
    "pattern",
    "symbol",
    "filter",
    "linearGradient",
    "radialGradient",
];

/// Refuse a document whose expansion is over [`MAX_EXPANDED_ELEMENTS`] or nested deeper
/// than `max_depth` ([`MAX_EXPANSION_DEPTH`] for a document, [`MAX_EMBEDDED_EXPANSION_DEPTH`]
/// for an SVG image inside one): the size and depth of the tree usvg builds when each
/// reference (`url(#id)` in any attribute, `href="#id"`) is replaced by a copy of what it
/// names. An element counts one, plus one for each [`ATTRIBUTE_BYTES_PER_ELEMENT`] bytes of
/// its attribute values (path data is parsed for each copy).
///
/// Counted over the reference graph with memoisation, so the count is linear in the
/// document; a reference back into an element still being counted adds nothing (usvg drops
/// recursive references). References in `<style>` sheets are charged to every element, as
/// if each selector matched everything; the edges walked are capped at
/// [`MAX_EXPANSION_EDGES`] so that this stays linear too.
pub(crate) fn check_expansion(doc: &roxmltree::Document, max_depth: usize) -> Result<(), Refusal> {
    use roxmltree::NodeId;
    let ids: std::collections::HashMap<&str, NodeId> = doc
        .descendants()
        .filter_map(|n| n.attribute("id").map(|id| (id, n.id())))
        .collect();
    let mut sheet: Vec<NodeId> = doc
        .descendants()
        .filter(|n| n.has_tag_name("style"))
        .flat_map(|n| n.children().filter_map(|t| t.text()))
        .flat_map(url_refs)
        .filter_map(|id| ids.get(id).copied())
        .collect();
    sheet.sort_unstable_by_key(|id| id.get_usize());
    sheet.dedup();
    let is_resource = |n: &roxmltree::Node| RESOURCES.contains(&n.tag_name().name());
    // An element's own weight, and what it expands into: the children usvg converts in
    // place, then the references in its attributes.
    let own = |n: roxmltree::Node| -> (u64, Vec<NodeId>) {
        let attribute_bytes: usize = n.attributes().map(|a| a.value().len()).sum();
        let mut weight = 1 + attribute_bytes as u64 / ATTRIBUTE_BYTES_PER_ELEMENT;
        let mut next = Vec::new();
        for c in n.children().filter(|c| c.is_element()) {
            if is_resource(&c) {
                weight += 1;
            } else {
                next.push(c.id());
            }
        }
        for a in n.attributes() {
            let local = match a.name() {
                "href" => a.value().strip_prefix('#'),
                _ => None,
            };
            let refs = local.into_iter().chain(url_refs(a.value()));
            next.extend(refs.filter_map(|id| ids.get(id).copied()));
        }
        (weight, next)
    };

    #[derive(Clone, Copy)]
    enum State {
        New,
        Open,
        Done(u64),
    }
    /// One element being counted: what it expands into, how many of those and of the
    /// sheet's references are counted, and its total so far.
    struct Frame {
        own: Vec<NodeId>,
        next: usize,
        total: u64,
    }
    let frame = |n: roxmltree::Node| {
        let (weight, own) = own(n);
        Frame {
            own,
            next: 0,
            total: weight,
        }
    };
    let over = || {
        format!(
            "more than {MAX_EXPANDED_ELEMENTS} elements once references (masks, clip paths, \
             patterns, filters, uses) are expanded"
        )
    };
    let mut state = vec![State::New; doc.descendants().count() + 1];
    let root = doc.root_element();
    state[root.id().get_usize()] = State::Open;
    // An explicit stack: documents may nest deeper than the call stack allows.
    let mut stack = vec![(root.id(), frame(root))];
    let mut edges = 0u64;
    while let Some((id, top)) = stack.last_mut() {
        let successor = top
            .own
            .get(top.next)
            .or_else(|| sheet.get(top.next - top.own.len()))
            .copied();
        top.next += 1;
        let Some(next) = successor else {
            let (id, total) = (*id, top.total);
            state[id.get_usize()] = State::Done(total);
            stack.pop();
            if let Some((_, parent)) = stack.last_mut() {
                parent.total = parent.total.saturating_add(total);
                if parent.total > MAX_EXPANDED_ELEMENTS {
                    return Err(over());
                }
            }
            continue;
        };
        edges += 1;
        if edges > MAX_EXPANSION_EDGES {
            return Err(format!(
                "more than {MAX_EXPANSION_EDGES} references to check (elements times \
                 style sheet references)"
            ));
        }
        match state[next.get_usize()] {
            State::Done(n) => {
                top.total = top.total.saturating_add(n);
                if top.total > MAX_EXPANDED_ELEMENTS {
                    return Err(over());
                }
            }
            // A cycle: usvg removes the recursive reference.
            State::Open => {}
            State::New => {
                let Some(node) = doc.get_node(next) else {
                    continue;
                };
                // usvg and resvg recurse once for each level of the expanded tree.
                if stack.len() >= max_depth {
                    return Err(format!(
                        "elements and references nested more than {max_depth} deep"
                    ));
                }
                state[next.get_usize()] = State::Open;
                stack.push((next, frame(node)));
            }
        }
    }
    Ok(())
}

/// The ids in `url(#id)` references in `text`.
fn url_refs(text: &str) -> impl Iterator<Item = &str> {
    text.split("url(").skip(1).filter_map(|rest| {
        let rest = rest.trim_start().trim_start_matches(['"', '\'']);
        let id = rest.strip_prefix('#')?;
        let end = id.find([')', '"', '\'', ' ']).unwrap_or(id.len());
        Some(&id[..end])
    })
}
