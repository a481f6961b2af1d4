//! `exact-scene`: the exact box-filtered image of the scene, `I(pixel) = ∫_pixel C(p) dp`
//! with `C(p)` the colour the display list composites at `p` (DESIGN.md 3.7; Catmull 1978,
//! the visible areas of a pixel), without the conflation of compositing coverage as alpha.
//!
//! Bands of [`BAND_ROWS`] rows are rendered in parallel, each taking every item in paint
//! order, so the pixels are the same for any number of threads. In a band:
//!
//! 1. Every item's exact box coverage ([`ExactEngine`]) is composited as alpha, group
//!    layers included. Where at most one item is partial in a pixel this is already exact:
//!    each compositing step is affine in the destination and in the one partial item's
//!    indicator, so the pixel integral of `C` is `C` at the item's mean coverage. A layer
//!    with a blend mode other than normal is not affine in its backdrop, so inside one every
//!    item counts as partial wherever it draws.
//! 2. Pixels where two or more items have a coverage strictly between 0 and 1 (counted
//!    from the last opaque item outside any group that covers the pixel wholly: it hides
//!    what is below) are *resolved*. Their display list leaves out what that item hides:
//!    compositing it (opaque paint, coverage 1, no layer open) replaces whatever lies
//!    below, so the pixel's colour is the same without it. Of the items left, one without
//!    a cell in the pixel covers it wholly or not at all, up to a set of measure zero (the
//!    exact engine gives spans only to pixels no edge of the item passes through), and
//!    keeps its constant coverage; one with a cell is walked, row by row and only in its cells'
//!    rows, clipped to its cells in resolved pixels (the pieces, [`crate::area::walk`]),
//!    and its mean winding along each such pixel's left side is summed from the covers of
//!    its segment parts to the left in the row (the exact engine's carry). A segment lying
//!    on a pixel's left side belongs to the pixel on its left, so along `x = x₀ + ε` the
//!    item's winding changes only at end points of its own pieces in the pixel lying on
//!    `x = x₀`, by `−sign(dx)` of the segment (the *jumps*). [`crate::area::trapezoids`]
//!    then cuts the pixel into trapezoids of constant covering set and sums area × colour;
//!    that value replaces the one of step 1.
//!
//! A clipped item's coverage is the exact area of `shape ∩ clip` ([`crate::clip`]); where
//! another item is partial in the same pixel it composites by that coverage as alpha (its
//! pieces are not walked), so only there, between a clipped item and the others, the
//! value conflates.
//!
//! Cost: the exact engine's, plus, per item with a cell in a resolved pixel of a band, one
//! walk over the rows of its segments there that hold such cells (a short search among the
//! item's cells of the row per segment row), plus the resolves, which follow their pieces
//! (see [`crate::area::trapezoids`] for the bound on one pixel). Memory: the
//! band's coverage, pieces and per-pixel state, charged to the render's budget as it grows.

use super::{prepare, Item, Prepared, SceneRenderer, Step, BAND_ROWS};
use crate::area::trapezoids::{Cover, Op, Partial, Piece, RenderWork, Resolver, MAX_RENDER_WORK};
use crate::area::walk::{PixelWalk, NONE};
use crate::area::{group, room};
use crate::budget::Budget;
use crate::clip::{ClipScratch, Clips};
use crate::composite::{linear_to_srgb_premultiplied, Compositor, Image};
use crate::coverage::{Cell, Coverage, Span};
use crate::engine::{CoverageEngine, ExactEngine, FillRegion, Filter};
use crate::geometry::Line;
use crate::pipeline::{canvas_size, display_list, RenderOptions};
use crate::scene::{BlendMode, MaskKind, Scene};
use crate::{ColorSpace, Result};
use std::ops::Range;
use std::sync::Arc;

/// The exact box-filtered scene (see the module documentation).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ExactScene;

impl SceneRenderer for ExactScene {
    fn spec(&self) -> String {
        "exact-scene".into()
    }

    fn filter(&self) -> Filter {
        Filter::Box
    }

    fn render(&self, scene: &Scene, options: &RenderOptions) -> Result<Image> {
        use rayon::prelude::*;
        let budget = Arc::new(Budget::new(options.max_memory));
        let prepared = prepare(scene, options, &budget)?;
        let (w, h) = (prepared.width, prepared.height);
        budget.charge("the canvas", w as u64 * h as u64 * 16)?;
        let (_, _, scale) = canvas_size(scene, options)?;
        let list = display_list(scene, scale);
        let clips = if list.clips.is_empty() {
            Clips::none()
        } else {
            let mut engine = ExactEngine::new();
            engine.set_budget(budget.clone());
            Clips::new(&list, &mut engine, (w, h), options.tolerance, &budget)?
        };
        let layers = Layers::new(&prepared.steps);
        let work = RenderWork::new(MAX_RENDER_WORK);
        let mut image = Image::new(w, h);
        image
            .data
            .par_chunks_mut((BAND_ROWS * w) as usize)
            .enumerate()
            .try_for_each_init(
                || Band::new(budget.clone(), work.clone()),
                |band, (b, base)| {
                    let y0 = b as u32 * BAND_ROWS;
                    let rows = y0..(y0 + BAND_ROWS).min(h);
                    band.render(
                        (&prepared, &clips),
                        &layers,
                        rows,
                        base,
                        options.color_space,
                    )
                },
            )?;
        Ok(image)
    }
}

/// How a layer ends: a group layer composites onto the one below, a mask layer multiplies
/// it.
#[derive(Clone, Copy, Debug)]
enum Close {
    Layer(f32, BlendMode),
    Mask(MaskKind),
}

/// The nesting of the display list's group and mask layers: layer 0 is the canvas; layer
/// `l` spans the steps `span[l].0..=span[l].1` (its push and pop) and ends with `span[l].2`.
struct Layers {
    /// The innermost layer of each step.
    of_step: Vec<u32>,
    span: Vec<(u32, u32, Close)>,
    parent: Vec<u32>,
    /// The mask layer applied to layer `l` before it closes (0 for none).
    mask_of: Vec<u32>,
    /// Whether layer `l` or one holding it blends otherwise than normal.
    blended: Vec<bool>,
}

impl Layers {
    fn new(steps: &[Step]) -> Layers {
        let normal = Close::Layer(1.0, BlendMode::Normal);
        let mut layers = Layers {
            of_step: Vec::with_capacity(steps.len()),
            span: vec![(0, u32::MAX, normal)],
            parent: vec![0],
            mask_of: vec![0],
            blended: Vec::new(),
        };
        let mut open = vec![0u32];
        for (s, step) in steps.iter().enumerate() {
            let top = *open.last().unwrap_or(&0);
            layers.of_step.push(top);
            match *step {
                Step::Push | Step::PushMask => {
                    let l = layers.span.len() as u32;
                    if matches!(step, Step::PushMask) {
                        layers.mask_of[top as usize] = l;
                    }
                    open.push(l);
                    layers.span.push((s as u32, u32::MAX, normal));
                    layers.parent.push(top);
                    layers.mask_of.push(0);
                }
                Step::Pop(..) | Step::PopMask(_) if open.len() > 1 => {
                    let l = open.pop().unwrap_or(0) as usize;
                    layers.span[l].1 = s as u32;
                    layers.span[l].2 = match *step {
                        Step::PopMask(kind) => Close::Mask(kind),
                        Step::Pop(o, mode) => Close::Layer(o, mode),
                        _ => normal,
                    };
                }
                _ => {}
            }
        }
        // Parents are pushed before their children.
        for l in 0..layers.span.len() {
            let own = !matches!(
                layers.span[l].2,
                Close::Layer(_, BlendMode::Normal) | Close::Mask(_)
            );
            let parent = layers.parent[l] as usize;
            let inherited = l > 0 && layers.blended[parent];
            layers.blended.push(own || inherited);
        }
        layers
    }

    /// Whether layer `a` holds layer `l` (or is it).
    fn holds(&self, a: u32, l: u32) -> bool {
        let (a, l) = (self.span[a as usize], self.span[l as usize]);
        a.0 <= l.0 && l.1 <= a.1
    }
}

/// One drawn item's cover of a resolved pixel: `kind` a pair, or [`NONE`] with `value` its
/// constant coverage.
#[derive(Clone, Copy, Debug)]
struct Entry {
    step: u32,
    kind: u32,
    value: f32,
}

/// An item drawn in the band: its step, the end of its cells and spans in the band's, and
/// whether it hides what is below it where it covers a pixel wholly.
#[derive(Clone, Copy, Debug)]
struct Drawn {
    step: u32,
    cells_end: u32,
    spans_end: u32,
    hides: bool,
}

/// A worker's state for one band at a time, its growth charged to the budget.
struct Band {
    budget: Arc<Budget>,
    charged: u64,
    engine: ExactEngine,
    coverage: Coverage,
    /// Every item's cells and spans in the band, with its step, and the items in paint
    /// order.
    cells: Vec<(u32, Cell)>,
    spans: Vec<(u32, Span)>,
    drawn: Vec<Drawn>,
    /// Per pixel of the band: items with a coverage strictly inside (0, 1), up to 2.
    partial: Vec<u8>,
    /// Per pixel: its index among the resolved pixels, or NONE.
    resolved_of: Vec<u32>,
    /// The resolved pixels (band index) with the pieces of the items in them.
    walk: PixelWalk,
    /// Per resolved pixel: the step of the last item that hides what is below it there
    /// (0 for none).
    floor: Vec<u32>,
    /// One item's cells in resolved pixels `(pixel, coverage)`.
    item_cells: Vec<(u32, f32)>,
    /// The entries, tagged with their resolved pixel, then grouped by it: pixel `j`'s are
    /// `by_pixel[entry_at[j]..entry_at[j + 1]]`, in paint order.
    entries: Vec<(u32, Entry)>,
    by_pixel: Vec<Entry>,
    entry_at: Vec<u32>,
    /// The pieces and jumps grouped by pair: pair `p`'s are `piece_at[p]..piece_at[p + 1]`
    /// of `by_pair.0`, and likewise.
    by_pair: (Vec<Piece>, Vec<(f64, i32)>),
    piece_at: Vec<u32>,
    jump_at: Vec<u32>,
    /// Scratch of clipped items.
    clip: ClipScratch,
    /// One pixel's resolve.
    resolver: Resolver,
    local_pieces: Vec<Piece>,
    local_items: Vec<Partial>,
    local_jumps: Vec<(f64, u32, i32)>,
    ops: Vec<Op>,
    open: Vec<u32>,
    /// For each open layer of `open` but the canvas: whether its mask layer was opened.
    masked: Vec<(u32, bool)>,
    chain: Vec<u32>,
}

impl Drop for Band {
    fn drop(&mut self) {
        self.budget.release(self.charged);
    }
}

/// The segments of `item` that reach band `b`.
fn band_lines(item: &Item, b: u32) -> &[Line] {
    item.lines_of(b.clamp(item.first_band, item.last_band()))
}

impl Band {
    fn new(budget: Arc<Budget>, work: Arc<RenderWork>) -> Band {
        Band {
            budget: budget.clone(),
            charged: 0,
            engine: ExactEngine::new(),
            coverage: Coverage::default(),
            cells: Vec::new(),
            spans: Vec::new(),
            drawn: Vec::new(),
            partial: Vec::new(),
            resolved_of: Vec::new(),
            walk: PixelWalk::new(budget.clone()),
            floor: Vec::new(),
            item_cells: Vec::new(),
            entries: Vec::new(),
            by_pixel: Vec::new(),
            entry_at: Vec::new(),
            by_pair: (Vec::new(), Vec::new()),
            piece_at: Vec::new(),
            jump_at: Vec::new(),
            clip: ClipScratch::new(budget.clone()),
            resolver: Resolver::new(work),
            local_pieces: Vec::new(),
            local_items: Vec::new(),
            local_jumps: Vec::new(),
            ops: Vec::new(),
            open: Vec::new(),
            masked: Vec::new(),
            chain: Vec::new(),
        }
    }

    /// Render rows `rows` into `base` (module documentation, steps 1 and 2).
    fn render(
        &mut self,
        (prepared, clips): (&Prepared, &Clips),
        layers: &Layers,
        rows: Range<u32>,
        base: &mut [[f32; 4]],
        space: ColorSpace,
    ) -> Result<()> {
        let w = prepared.width;
        let n = base.len();
        if self.partial.len() < n {
            let bytes = 5 * (n - self.partial.len()) as u64;
            self.budget
                .charge("the exact-scene per-pixel index of a band", bytes)?;
            self.charged += bytes;
            self.partial.resize(n, 0);
            self.resolved_of.resize(n, NONE);
        }
        self.cells.clear();
        self.spans.clear();
        self.drawn.clear();
        self.walk.resolved.clear();
        let budget = self.budget.clone();
        let mut comp = Compositor::new(base, w, rows.clone(), space, &budget);
        let mut depth = 0u32;
        for (s, step) in prepared.steps.iter().enumerate() {
            match *step {
                Step::Push => {
                    depth += 1;
                    comp.push_layer();
                }
                Step::Pop(o, mode) => {
                    depth = depth.saturating_sub(1);
                    comp.pop_layer(o, mode)?;
                }
                Step::PushMask => {
                    depth += 1;
                    comp.push_layer();
                }
                Step::PopMask(kind) => {
                    depth = depth.saturating_sub(1);
                    comp.pop_mask(kind)?;
                }
                Step::Draw(i) => {
                    let item = &prepared.items[i];
                    if item.rows.end <= rows.start || item.rows.start >= rows.end {
                        continue;
                    }
                    let extent = Some((item.rows.start as f64, item.rows.end as f64));
                    let lines = band_lines(item, rows.start / BAND_ROWS);
                    let region = FillRegion::part(
                        lines,
                        extent,
                        w,
                        prepared.height,
                        item.rule,
                        rows.clone(),
                    );
                    self.engine.fill(&region, &mut self.coverage);
                    if let Some(clip) = item.clip {
                        let shape = (lines, item.rule);
                        let (cov, scratch) = (&mut self.coverage, &mut self.clip);
                        clips.clip_item(clip, cov, shape, rows.clone(), scratch, &budget)?;
                    }
                    item.shading.fill(&mut comp, &self.coverage)?;
                    let hides = depth == 0 && item.shading.is_opaque();
                    let blended = layers.blended[layers.of_step[s] as usize];
                    self.keep(s as u32, w, rows.start, hides, blended)?;
                }
            }
        }
        comp.finish()?;
        // Pixels still with two partial items (once each).
        let partial = &self.partial;
        let resolved = &mut self.walk.resolved;
        resolved.retain(|&p| partial[p as usize] >= 2);
        resolved.sort_unstable();
        resolved.dedup();
        // The counts back to 0 for the next band: here, or as `gather` takes the cells.
        let blended = layers.blended.iter().any(|&b| b);
        let reset_here = self.walk.resolved.is_empty() || blended;
        if blended {
            // Blended items counted the pixels of their spans too.
            self.partial[..n].fill(0);
        } else if reset_here {
            for &(_, c) in &self.cells {
                self.partial[((c.y - rows.start) * w + c.x) as usize] = 0;
            }
        }
        if self.walk.resolved.is_empty() {
            return Ok(());
        }
        self.index_resolved(w, rows.len())?;
        let result = self
            .gather(prepared, w, &rows, !reset_here)
            .and_then(|()| self.resolve_all(prepared, layers, w, rows.start, base, space));
        for &p in &self.walk.resolved {
            self.resolved_of[p as usize] = NONE;
        }
        result
    }

    /// Keep the engine's coverage of step `s`, counting its partial pixels (every pixel it
    /// draws in when `blended`: inside a layer that blends otherwise than normal); `hides`
    /// when the item is opaque and outside any group.
    fn keep(&mut self, s: u32, w: u32, y0: u32, hides: bool, blended: bool) -> Result<()> {
        let (budget, charged) = (&*self.budget, &mut self.charged);
        room(&mut self.cells, self.coverage.cells.len(), budget, charged)?;
        room(&mut self.spans, self.coverage.spans.len(), budget, charged)?;
        room(&mut self.drawn, 1, budget, charged)?;
        let (partial, walk) = (&mut self.partial, &mut self.walk);
        let mut count = |i: usize| -> Result<()> {
            partial[i] = partial[i].saturating_add(1);
            if partial[i] == 2 {
                walk.room_resolved()?;
                walk.resolved.push(i as u32);
            }
            Ok(())
        };
        for &c in &self.coverage.cells {
            self.cells.push((s, c));
            if c.value > 0.0 && (c.value < 1.0 || blended) {
                count(((c.y - y0) * w + c.x) as usize)?;
            }
        }
        if blended {
            for sp in self.coverage.spans.iter().filter(|sp| sp.value > 0.0) {
                let row = ((sp.y - y0) * w) as usize;
                for i in row + sp.x0 as usize..row + sp.x1 as usize {
                    count(i)?;
                }
            }
        }
        self.spans
            .extend(self.coverage.spans.iter().map(|&sp| (s, sp)));
        if hides {
            // An opaque item covering a pixel wholly, outside any group, hides everything
            // drawn there before: the items partial below it do not count.
            for sp in self.coverage.spans.iter().filter(|sp| sp.value >= 1.0) {
                let row = ((sp.y - y0) * w) as usize;
                self.partial[row + sp.x0 as usize..row + sp.x1 as usize].fill(0);
            }
        }
        self.drawn.push(Drawn {
            step: s,
            cells_end: self.cells.len() as u32,
            spans_end: self.spans.len() as u32,
            hides,
        });
        Ok(())
    }

    /// Number the resolved pixels, find each row's range of them and, per resolved pixel,
    /// the last item that hides what is below it there ([`Band::keep`]): what is drawn
    /// before it does not show in the pixel, so it is left out of the pixel's display list.
    fn index_resolved(&mut self, w: u32, rows: usize) -> Result<()> {
        for (j, &p) in self.walk.resolved.iter().enumerate() {
            self.resolved_of[p as usize] = j as u32;
        }
        self.walk.index(w, rows)?;
        let m = self.walk.resolved.len();
        self.floor.clear();
        room(&mut self.floor, m, &self.budget, &mut self.charged)?;
        self.floor.resize(m, 0);
        Ok(())
    }

    /// Every drawn item's cover of every resolved pixel above what hides it there, in paint
    /// order per pixel: a pair where it has a cell (its pieces walked, [`PixelWalk`]), else
    /// its constant coverage from the exact engine; then the pieces and jumps by pair.
    /// `reset`: set the partial counts of the cells' pixels back to 0 on the way.
    fn gather(
        &mut self,
        prepared: &Prepared,
        w: u32,
        rows: &Range<u32>,
        reset: bool,
    ) -> Result<()> {
        let y0 = rows.start;
        let mut from = 0;
        for d in &self.drawn {
            if d.hides {
                for &(_, sp) in &self.spans[from..d.spans_end as usize] {
                    if sp.value >= 1.0 {
                        for j in self.walk.in_row(sp.y - y0, sp.x0 as i64, sp.x1 as i64, w) {
                            self.floor[j as usize] = d.step;
                        }
                    }
                }
            }
            from = d.spans_end as usize;
        }
        self.entries.clear();
        let (mut c0, mut s0) = (0, 0);
        for d in 0..self.drawn.len() {
            let Drawn {
                step,
                cells_end,
                spans_end,
                ..
            } = self.drawn[d];
            let (cells, spans) = (c0..cells_end as usize, s0..spans_end as usize);
            (c0, s0) = (cells.end, spans.end);
            self.item_cells.clear();
            for &(_, c) in &self.cells[cells] {
                let at = ((c.y - y0) * w + c.x) as usize;
                if reset {
                    self.partial[at] = 0;
                }
                let j = self.resolved_of[at];
                if j != NONE && step >= self.floor[j as usize] {
                    room(&mut self.item_cells, 1, &self.budget, &mut self.charged)?;
                    self.item_cells.push((j, c.value));
                }
            }
            let Step::Draw(i) = prepared.steps[step as usize] else {
                continue;
            };
            let item = &prepared.items[i];
            room(
                &mut self.entries,
                self.item_cells.len(),
                &self.budget,
                &mut self.charged,
            )?;
            if item.clip.is_some() {
                // Composited by its exact coverage of shape ∩ clip, as alpha.
                for &(j, value) in &self.item_cells {
                    let kind = NONE;
                    self.entries.push((j, Entry { step, kind, value }));
                }
            } else if !self.item_cells.is_empty() {
                if !self.item_cells.is_sorted_by_key(|c| c.0) {
                    self.item_cells.sort_unstable_by_key(|c| c.0);
                }
                let first = self.walk.pairs.len() as u32;
                for &(j, _) in &self.item_cells {
                    let kind = self.walk.add_pair(j, step, item.rule)?;
                    self.entries.push((
                        j,
                        Entry {
                            step,
                            kind,
                            value: 0.0,
                        },
                    ));
                }
                let lines = band_lines(item, y0 / BAND_ROWS);
                let pairs = first..self.walk.pairs.len() as u32;
                self.walk.walk_pairs(lines, w, rows, pairs)?;
            }
            for &(_, sp) in &self.spans[spans] {
                for j in self.walk.in_row(sp.y - y0, sp.x0 as i64, sp.x1 as i64, w) {
                    if step >= self.floor[j as usize] {
                        room(&mut self.entries, 1, &self.budget, &mut self.charged)?;
                        let (kind, value) = (NONE, sp.value);
                        self.entries.push((j, Entry { step, kind, value }));
                    }
                }
            }
        }
        let (budget, charged) = (&*self.budget, &mut self.charged);
        let m = self.walk.resolved.len();
        group(
            &self.entries,
            m,
            &mut self.entry_at,
            &mut self.by_pixel,
            budget,
            charged,
        )?;
        let p = self.walk.pairs.len();
        group(
            &self.walk.pieces,
            p,
            &mut self.piece_at,
            &mut self.by_pair.0,
            budget,
            charged,
        )?;
        group(
            &self.walk.jumps,
            p,
            &mut self.jump_at,
            &mut self.by_pair.1,
            budget,
            charged,
        )?;
        Ok(())
    }

    /// Resolve every resolved pixel into `base`.
    fn resolve_all(
        &mut self,
        prepared: &Prepared,
        layers: &Layers,
        w: u32,
        y0: u32,
        base: &mut [[f32; 4]],
        space: ColorSpace,
    ) -> Result<()> {
        for j in 0..self.walk.resolved.len() {
            let px = self.walk.resolved[j];
            let at = (px % w, y0 + px / w);
            let entries = self.entry_at[j] as usize..self.entry_at[j + 1] as usize;
            self.pixel_program(prepared, layers, entries, at);
            let c = self.resolver.resolve(
                &self.local_pieces,
                &self.local_items,
                &self.local_jumps,
                &self.ops,
                at,
            )?;
            base[px as usize] = match space {
                ColorSpace::Linear => linear_to_srgb_premultiplied(c),
                ColorSpace::Srgb => c,
            };
        }
        Ok(())
    }

    /// The display list of one resolved pixel (its entries `range`), its partial items with
    /// their pieces and jumps; paints are taken at pixel `(x, y)`.
    fn pixel_program(
        &mut self,
        prepared: &Prepared,
        layers: &Layers,
        range: Range<usize>,
        (x, y): (u32, u32),
    ) {
        self.ops.clear();
        self.local_pieces.clear();
        self.local_items.clear();
        self.local_jumps.clear();
        self.open.clear();
        self.open.push(0);
        self.masked.clear();
        for e in range {
            let entry = self.by_pixel[e];
            let l = layers.of_step[entry.step as usize];
            // Close the layers that do not hold this step, open those that do.
            while let Some(&top) = self.open.last() {
                if layers.holds(top, l) {
                    break;
                }
                self.close_top(layers);
            }
            let top = *self.open.last().unwrap_or(&0);
            self.chain.clear();
            let mut a = l;
            while a != top && a != 0 {
                self.chain.push(a);
                a = layers.parent[a as usize];
            }
            for k in (0..self.chain.len()).rev() {
                let a = self.chain[k];
                self.open_layer(layers, a);
            }
            let Step::Draw(i) = prepared.steps[entry.step as usize] else {
                continue;
            };
            let paint = prepared.items[i].shading.at(x, y);
            if entry.kind == NONE {
                self.ops.push(Op::Draw(paint, Cover::Constant(entry.value)));
                continue;
            }
            let k = self.local_items.len() as u32;
            let pair = self.walk.pairs[entry.kind as usize];
            self.local_items.push(Partial {
                rule: pair.rule,
                carry: pair.carry,
            });
            let range =
                |at: &[u32]| at[entry.kind as usize] as usize..at[entry.kind as usize + 1] as usize;
            for &piece in &self.by_pair.0[range(&self.piece_at)] {
                self.local_pieces.push(Piece { item: k, ..piece });
            }
            for &(y, d) in &self.by_pair.1[range(&self.jump_at)] {
                self.local_jumps.push((y, k, d));
            }
            self.ops.push(Op::Draw(paint, Cover::Partial(k)));
        }
        while self.open.len() > 1 {
            self.close_top(layers);
        }
    }

    /// Open layer `a` in the pixel's program.
    fn open_layer(&mut self, layers: &Layers, a: u32) {
        self.ops.push(Op::Push);
        self.open.push(a);
        if let Close::Mask(_) = layers.span[a as usize].2 {
            // Its group is masked in this pixel by what the mask draws here.
            let group = layers.parent[a as usize];
            if let Some(m) = self.masked.iter_mut().rev().find(|m| m.0 == group) {
                m.1 = true;
            }
        }
        self.masked.push((a, false));
    }

    /// Close the innermost open layer of the pixel's program. A layer with a mask that drew
    /// nothing in the pixel is masked by an empty mask first (which clears it).
    fn close_top(&mut self, layers: &Layers) {
        let Some(top) = self.open.pop() else {
            return;
        };
        let (_, seen) = self.masked.pop().unwrap_or((top, true));
        let mask = layers.mask_of[top as usize];
        if mask != 0 && !seen {
            if let Close::Mask(kind) = layers.span[mask as usize].2 {
                self.ops.push(Op::Push);
                self.ops.push(Op::PopMask(kind));
            }
        }
        self.ops.push(match layers.span[top as usize].2 {
            Close::Layer(o, mode) => Op::Pop(o, mode),
            Close::Mask(kind) => Op::PopMask(kind),
        });
    }
}
