//! What `--method resvg` may read and spend, checked before resvg draws anything.
//!
//! Three checks, in the order a document meets them:
//!
//! 1. **Reading.** usvg's `<image>` resolver is replaced: string hrefs (paths, `file:` URLs,
//!    anything that is not a `data:` URL) resolve to nothing, so no file is opened, stat'ed or
//!    read; `data:` URLs are accepted up to [`MAX_EMBEDDED_IMAGE_BYTES`] decoded, nested SVG
//!    documents up to [`MAX_NESTED_SVG_DEPTH`] deep (each checked as in 2, with its share
//!    [`MAX_EMBEDDED_EXPANSION_DEPTH`] of the nesting depth). No resources directory is set
//!    and no font is loaded: this build has no usvg `text` feature, so there is no font
//!    database at all and text is not drawn.
//! 2. **Expansion.** usvg converts a mask, clip path, filter or pattern once for each element
//!    that references it when its units are `objectBoundingBox` (the default), and copies
//!    `<use>` targets, so masks whose content references the next mask twice grow
//!    exponentially inside `Tree::from_xmltree`, before any tree exists to inspect; each
//!    level of references is also a level of recursion in usvg and resvg. [`check_expansion`]
//!    counts the elements (and attribute bytes) the document has once every reference is
//!    expanded, and how deep they nest, and refuses more than [`MAX_EXPANDED_ELEMENTS`] or
//!    [`MAX_EXPANSION_DEPTH`].
//! 3. **Rendering.** [`check_tree`] walks the usvg tree the way resvg 0.49 renders it and
//!    adds up, before rendering, the pixel buffers each step allocates (group layers, masks,
//!    clip layers, filter results, pattern tiles, nested SVG images) and the work (pixels
//!    touched, weighted by the measured per-pixel cost of each filter primitive; dashes;
//!    path points; nodes). Refused: buffers alive at once over the byte budget, work over
//!    [`MAX_WORK`], masks nested over [`MAX_MASK_DEPTH`], pattern tiles over
//!    [`MAX_PATTERN_TILE_PIXELS`], raster images over [`MAX_IMAGE_PIXELS`] (by the size
//!    usvg reads from their header; their decoded pixmaps are buffers as well), blurs over [`MAX_BLUR_STD_DEV`] device pixels, filter
//!    regions past resvg's integer range (where it would panic).
//!
//! The walk follows resvg's code (layers the size of the group's layer bounds clamped to
//! its 5 × 5 canvas region, filter regions clamped to the layer, morphology radii clamped
//! to the region, pattern tiles at the device scale), and errs on the side of more: a path
//! is charged its whole bounding box, each filter primitive three transient copies of its
//! region besides the result it keeps. For nested layers it predicts the address space
//! resvg allocates (measured: 1857 MiB predicted, 1.80 GiB peak resident for eleven nested
//! layers at 2048²; resident memory can be lower, tiny-skia leaves untouched pages
//! unmapped).
//!
//! Not bounded here:
//! - usvg's parsing of the text into its own tree (roxmltree, CSS, `<use>` copies, which
//!   usvg caps at 1,000,000 nodes itself) — linear in the input after check 2 — and the
//!   checks themselves (linear; the walk stops at [`MAX_WORK`]);
//! - a `data:` URL is decoded by usvg before the resolver sees its size: at most the size of
//!   the input, which the caller bounds;
//! - a raster image's decoders (resvg's `raster-images`: png, zune-jpeg, gif, image-webp)
//!   are trusted to allocate what the header usvg reads claims (charged as 8 bytes a
//!   pixel): the gif decoder caps its frame buffers, zune-jpeg its dimensions;
//! - the time is an estimate: the weights are measured on resvg 0.49 (about a nanosecond a
//!   unit on one unloaded core), a slower machine takes longer for the same work, and
//!   tiny-skia's path work (edge building, stroking) is charged by point count and
//!   bounding box, not by its exact cost;
//! - the model is resvg 0.49's: a later resvg that allocates differently needs this walk
//!   updated (the hostile tests would show it);
//! - the f32 output image (16 bytes a pixel) and the document text, as for every method.

mod expansion;
mod resolver;
mod tree;

pub(super) use expansion::{check_expansion, xml_options};
pub(super) use resolver::Resolver;
pub(super) use tree::check_tree;

use crate::pipeline::MAX_CANVAS_PIXELS;

/// The largest `data:` URL an `<image>` may embed, decoded (16 MiB).
pub const MAX_EMBEDDED_IMAGE_BYTES: usize = 16 << 20;

/// The largest raster image, in pixels, read from its header (the canvas limit).
pub const MAX_IMAGE_PIXELS: u64 = MAX_CANVAS_PIXELS;

/// How deep SVG images embedded as `data:` URLs may nest: each level is a recursive parse.
pub const MAX_NESTED_SVG_DEPTH: usize = 8;

/// Elements a document may have once usvg has expanded every reference (the figure usvg
/// uses for its own node limit).
pub const MAX_EXPANDED_ELEMENTS: u64 = 1_000_000;

/// Attribute bytes that count as one more element in `check_expansion`.
pub const ATTRIBUTE_BYTES_PER_ELEMENT: u64 = 128;

/// How deep elements and the references between them may nest once expanded: usvg and
/// resvg recurse for each level, on the caller's stack.
pub const MAX_EXPANSION_DEPTH: usize = 1024;

/// [`MAX_EXPANSION_DEPTH`] for an SVG image embedded in a document: resvg renders it
/// inside the document's recursion, so the stack holds both.
pub const MAX_EMBEDDED_EXPANSION_DEPTH: usize = MAX_EXPANSION_DEPTH / MAX_NESTED_SVG_DEPTH;

/// References `check_expansion` follows at most: elements times style sheet references.
pub const MAX_EXPANSION_EDGES: u64 = 1 << 24;

/// How many masks may apply inside one another (a mask on a mask, or on content inside one).
pub const MAX_MASK_DEPTH: u32 = 16;

/// The largest pattern tile, in device pixels (the canvas limit).
pub const MAX_PATTERN_TILE_PIXELS: u64 = MAX_CANVAS_PIXELS;

/// The largest Gaussian blur standard deviation in device pixels; beyond it resvg's box
/// sizes overflow its integer arithmetic.
pub const MAX_BLUR_STD_DEV: f32 = (1 << 24) as f32;

/// The pixel work a render may take, in units of about one pixel written (about a
/// nanosecond: half a minute of resvg on one core).
pub const MAX_WORK: u64 = 1 << 35;

/// Why a document is refused, for an `Error::Svg`.
pub(super) type Refusal = String;
