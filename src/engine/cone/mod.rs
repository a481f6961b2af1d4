//! The cone engine: radial filters by lookup tables (`cone`, `cone:gaussianS`).
//!
//! Inside a clip path its coverage is multiplied by the clip's where both are partial
//! ([`crate::clip`]), and a clipped item takes the general route (its primitive tables
//! are not used): a shape and a clip sharing an edge conflate there.
//!
//! Each pixel gets `∫ f(p − c) · [p inside] dp`, the shape integrated against a radial
//! filter `f` centred on the pixel centre `c` (px units, `∫ f = 1`):
//!
//! - **`cone`**: the cone of radius 1 px, `f(ρ) = 3/π · (1 − ρ)`. Lines are drawn from
//!   Gupta–Sproull tables indexed by perpendicular distance, with a corner table as the
//!   second index along the line near butt and square ends ([`line`]); filled discs and
//!   stroked rings from a table in distance from the circle and radius whose large-radius
//!   limit is the half-plane ([`disc`]); round caps add the closed-form chords of the cone
//!   over each outer half-disc, integrated once along the line; axis-aligned rectangles from the corner table. Every
//!   other path goes through the edge table ([`edge`], [`fill`], [`pieces`]).
//! - **`cone:gaussianS`**: the radial Gaussian of standard deviation `S` px truncated at
//!   radius `4S` ([`filter`]), through the same edge table machinery for every path (it
//!   claims no primitives): the edge table is built per filter from its radial mass, which
//!   shows the general route works for any radial filter (Feibush, Levoy & Cook 1980).
//!
//! # Fill rules
//!
//! The general route is exact for nonzero and even-odd also where the path overlaps itself
//! within the filter's reach: on every angular interval around the centre the crossings are
//! walked outwards with the winding number, so what is integrated is the set where the rule
//! holds, not the winding-weighted sum `∫ f · w` a plain signed triangle sum gives (which
//! equals the nonzero value only where the winding takes the values 0 and 1).
//!
//! # Error bound (measured; tests named in brackets)
//!
//! - Edge table `H` (two 128 × 64 f32 halves, 64 KiB): max error 6.4e-6 for the cone,
//!   1.6e-5 for the Gaussian σ = 0.5, against quadrature of its definition
//!   [`edge::tests::edge_table_max_error_against_quadrature`]; a pixel sums two lookups per
//!   boundary piece within its reach (the angle `atan2` by a series, error < 2e-8 rad,
//!   [`edge::tests::atan2_pos_within_its_bound`]).
//! - Line tables: half-plane `P` (2048 f32, 8 KiB) 1.7e-7; corner table (128 × 128 f32,
//!   64 KiB) 7.3e-5 [`line::tests::line_tables_error_and_size`].
//! - Disc table (256 × 64 f32, 64 KiB, radii ≥ 1 px): 6.3e-5 for radii 1–1e6 px
//!   [`disc::tests::disc_table_error_and_size`]; smaller radii and discs' pixels at the
//!   canvas border are integrated directly (polar quadrature, 16 points per piece).
//! - Round caps: closed-form chords by 8-point Gauss–Legendre, or the disc table where
//!   the filter lies beyond the cap's diameter: 3.8e-5 from 16-point chords
//!   [`line::tests::cap_half_disc_against_16_points`]. A line body's pixels at the canvas
//!   border: the body clipped to the canvas, a convex polygon, by the edge table (6.2e-5
//!   from polar quadrature, [`line::tests::border_pixels_of_bands_against_quadrature`]);
//!   where they also reach a round cap, polar quadrature.
//! - Whole pixels against an independent polar integration with exact ray–shape
//!   intersections (`tests/suite/cone.rs`), bound 1e-3, measured: lines (100 angles, widths
//!   0.1–20 px, all caps, ends) 8.0e-5; lines across the canvas border (every cap, widths
//!   0.2–6 px, against the truth clipped to the canvas) 7.1e-5; discs and rings (radii
//!   0.3–500 px) 4.0e-5; stars,
//!   self-overlapping, retraced, shared-edge, finely flattened nested and spiralling paths
//!   under both rules 4.9e-5; the first four paths with the Gaussian 5.9e-5.
//!
//! Speed: `cargo bench --bench line_art` (the line-art fixture at 1024 px, `cone`,
//! `supersample:16:cone`, `exact` and tiny-skia in one run) and `docs/cone-report.md`
//! (errors against `supersample:128:cone` and times, line art and tiger). The cone's
//! tables are built once per process (about 0.2 G instructions, their rows shared out
//! among a few threads).
//!
//! The tables of the cone are built once per process and shared (a [`OnceLock`]); Gaussian
//! edge tables once per σ.
//!
//! **Lattice sum.** The cone does not sum to 1 over the pixel grid (0.926–1.119 with the
//! sub-pixel offset, DESIGN 3.4), so the sum of a shape's pixels is its area only on average
//! over offsets.
//!
//! **Canvas border.** Where the filter reaches past the canvas the value is the integral
//! over shape ∩ canvas divided by the filter's mass on the canvas (as the supersampling
//! ground truth does), for primitives and paths alike.
//!
//! **Exceptions.** A zero-length line with square caps is drawn as a square aligned with the
//! device axes (the general route aligns it with the user-space axes, which differ under a
//! rotation).

mod disc;
mod edge;
mod fill;
pub mod filter;
mod line;
mod pieces;
mod rays;
mod table;

use super::{CoverageEngine, FillRegion, Filter, PrimitiveRegion};
use crate::coverage::{Cell, Coverage, Span};
use crate::geometry::{LineCap, Primitive, PrimitiveKind};
use crate::{Error, Result};
use disc::DiscTable;
use edge::EdgeTable;
use fill::PathFill;
use filter::Radial;
use glam::DVec2;
use line::{Band, LineTables};
use std::sync::{Arc, Mutex, OnceLock};

/// The cone's tables, built once per process.
#[derive(Debug)]
struct ConeTables {
    edge: EdgeTable,
    line: LineTables,
    disc: DiscTable,
}

static CONE_TABLES: OnceLock<Arc<ConeTables>> = OnceLock::new();

/// Gaussian edge tables, one per σ (by its bits).
static GAUSS_TABLES: Mutex<Vec<(u64, Arc<EdgeTable>)>> = Mutex::new(Vec::new());

fn cone_tables() -> Arc<ConeTables> {
    CONE_TABLES
        .get_or_init(|| {
            Arc::new(ConeTables {
                edge: EdgeTable::new(Radial::Cone),
                line: LineTables::new(),
                disc: DiscTable::new(Radial::Cone),
            })
        })
        .clone()
}

fn gauss_table(sigma: f64) -> Arc<EdgeTable> {
    let mut cache = GAUSS_TABLES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, t)) = cache.iter().find(|(b, _)| *b == sigma.to_bits()) {
        return t.clone();
    }
    let t = Arc::new(EdgeTable::new(Radial::Gaussian { sigma }));
    cache.push((sigma.to_bits(), t.clone()));
    t
}

#[derive(Clone, Debug)]
enum Tables {
    Cone(Arc<ConeTables>),
    Gauss(Arc<EdgeTable>),
}

/// Radial-filter coverage from lookup tables (see the module documentation).
#[derive(Clone, Debug)]
pub struct ConeEngine {
    filter: Radial,
    tables: Option<Tables>,
    path: PathFill,
    breaks: Vec<f64>,
}

impl Default for ConeEngine {
    fn default() -> Self {
        Self::new()
    }
}

impl ConeEngine {
    /// The cone of radius 1 px.
    pub fn new() -> Self {
        ConeEngine {
            filter: Radial::Cone,
            tables: None,
            path: PathFill::default(),
            breaks: Vec::new(),
        }
    }

    /// The radial Gaussian of standard deviation `sigma` px (0.125 to 2), truncated at 4σ.
    pub fn gaussian(sigma: f64) -> Result<Self> {
        if !(0.125..=2.0).contains(&sigma) {
            return Err(Error::Method(format!(
                "cone: Gaussian σ must be between 0.125 and 2 px, not {sigma}"
            )));
        }
        Ok(ConeEngine {
            filter: Radial::Gaussian { sigma },
            ..Self::new()
        })
    }

    /// The engine a spec's arguments after `cone` name: none, or `gaussian` / `gaussianS`.
    pub fn from_args(args: &[&str]) -> Result<Self> {
        match *args {
            [] => Ok(Self::new()),
            [f] => match f.parse::<Filter>() {
                Ok(Filter::Gaussian { sigma }) => Self::gaussian(sigma),
                Ok(Filter::Cone) => Ok(Self::new()),
                _ => Err(Error::Method(format!(
                    "cone: filter `{f}` is not radial (use `cone` or `cone:gaussianS`)"
                ))),
            },
            _ => Err(Error::Method(format!(
                "`cone:{}`: expected cone or cone:gaussianS",
                args.join(":")
            ))),
        }
    }

    /// The lookup tables this engine uses, with their sizes in bytes (each at most 64 KiB).
    pub fn table_sizes(&mut self) -> Vec<(&'static str, usize)> {
        match self.tables() {
            Tables::Cone(t) => {
                let (p, c) = t.line.bytes();
                vec![
                    ("edge H(d, φ)", t.edge.bytes()),
                    ("line half-plane P(y)", p),
                    ("line corner C(x, y)", c),
                    ("disc D(x, g)", t.disc.bytes()),
                ]
            }
            Tables::Gauss(t) => vec![("edge H(d, φ)", t.bytes())],
        }
    }

    fn tables(&mut self) -> Tables {
        if self.tables.is_none() {
            self.tables = Some(match self.filter {
                Radial::Cone => Tables::Cone(cone_tables()),
                Radial::Gaussian { sigma } => Tables::Gauss(gauss_table(sigma)),
            });
        }
        self.tables.clone().expect("just built")
    }

    fn draw_circle(
        &mut self,
        t: &ConeTables,
        (q, inner, outer): (DVec2, f64, f64),
        region: &PrimitiveRegion,
        out: &mut Coverage,
    ) {
        let r = 1.0;
        let g = (DiscTable::g(outer), DiscTable::g(inner));
        let (w, h) = (region.width as f64, region.height as f64);
        let first = ((q.y - outer - r - 0.5).floor().max(0.0) as u32).max(region.rows.start);
        let last = ((q.y + outer + r + 0.5).ceil().max(0.0) as u32)
            .min(region.height)
            .min(region.rows.end);
        // Column range of centres within `rad` of q on row yc (inclusive), if any.
        let chord = |yc: f64, rad: f64| -> Option<(i64, i64)> {
            let dy = yc - q.y;
            let k = rad * rad - dy * dy;
            if rad <= 0.0 || k < 0.0 {
                return None;
            }
            let s = k.sqrt();
            let (a, b) = (
                (q.x - s - 0.5).ceil() as i64,
                (q.x + s - 0.5).floor() as i64,
            );
            (a <= b).then_some((a, b))
        };
        for y in first..last {
            let yc = y as f64 + 0.5;
            let Some((ra, rb)) = chord(yc, outer + r) else {
                continue;
            };
            let (ra, rb) = (ra.max(0), rb.min(region.width as i64 - 1));
            let full = chord(yc, outer - r);
            let hole_reach = chord(yc, inner + r);
            let hole = chord(yc, inner - r);
            let within = |x: i64, c: Option<(i64, i64)>| c.is_some_and(|(a, b)| x >= a && x <= b);
            let mut x = ra;
            while x <= rb {
                if within(x, hole) {
                    x = hole.map_or(x, |(_, b)| b) + 1;
                    continue;
                }
                if within(x, full) && !within(x, hole_reach) {
                    // Run of full pixels up to the end of `full` or the hole's reach.
                    let mut end = full.map_or(x, |(_, b)| b).min(rb);
                    if let Some((a, _)) = hole_reach {
                        if a > x {
                            end = end.min(a - 1);
                        }
                    }
                    out.spans.push(Span {
                        x0: x as u32,
                        x1: end as u32 + 1,
                        y,
                        value: 1.0,
                    });
                    x = end + 1;
                    continue;
                }
                let c = DVec2::new(x as f64 + 0.5, yc);
                let border = c.x - r < 0.0 || c.x + r > w || c.y - r < 0.0 || c.y + r > h;
                let v = if border {
                    let b = &mut self.breaks;
                    b.clear();
                    for rad in [inner, outer] {
                        if rad > 0.0 {
                            rays::circle_breaks(c, q, rad, r, b);
                        }
                    }
                    rays::canvas_breaks(c, w, h, r, b);
                    let circles = [(q, outer), (q, inner.max(1e-300))];
                    for (n, k) in [
                        (DVec2::X, 0.0),
                        (DVec2::X, w),
                        (DVec2::Y, 0.0),
                        (DVec2::Y, h),
                    ] {
                        rays::line_breaks(c, (n, k), &circles, r, b);
                    }
                    let num = rays::integrate(Radial::Cone, b, |d| {
                        let [i0, i1] = disc::ray_ring(c, d, q, inner, outer);
                        let k = rays::canvas_ray(c, d, w, h);
                        [rays::meet(i0, k), rays::meet(i1, k)]
                    });
                    num / t.line.canvas_mass(c, w, h)
                } else {
                    // Both circles from the one distance, the tables' `g` once per circle.
                    let dist = (c - q).length();
                    let mut value = |radius: f64, g: f64| {
                        if radius >= disc::MIN_TABLE_RADIUS {
                            t.disc.table(dist - radius, g)
                        } else {
                            t.disc.disc(c, q, radius, &mut self.breaks)
                        }
                    };
                    let o = value(outer, g.0);
                    let i = if inner > 0.0 { value(inner, g.1) } else { 0.0 };
                    o - i
                };
                if v > 0.0 {
                    out.cells.push(Cell {
                        x: x as u32,
                        y,
                        value: v.clamp(0.0, 1.0) as f32,
                    });
                }
                x += 1;
            }
        }
    }
}

impl CoverageEngine for ConeEngine {
    fn name(&self) -> String {
        match self.filter {
            Radial::Cone => "cone".into(),
            Radial::Gaussian { sigma } => format!("cone:gaussian{sigma}"),
        }
    }

    fn filter(&self) -> Filter {
        match self.filter {
            Radial::Cone => Filter::Cone,
            Radial::Gaussian { sigma } => Filter::Gaussian { sigma },
        }
    }

    fn reach(&self) -> u32 {
        self.filter.radius().ceil() as u32
    }

    fn fill(&mut self, region: &FillRegion<'_>, out: &mut Coverage) {
        let tables = self.tables();
        let table = match &tables {
            Tables::Cone(t) => &t.edge,
            Tables::Gauss(t) => &**t,
        };
        self.path.fill(table, region, out);
    }

    fn claims(&self, kind: PrimitiveKind) -> bool {
        self.filter == Radial::Cone
            && matches!(
                kind,
                PrimitiveKind::Line | PrimitiveKind::Circle | PrimitiveKind::Rect
            )
    }

    fn fill_primitive(&mut self, region: &PrimitiveRegion, out: &mut Coverage) {
        out.clear();
        let Tables::Cone(t) = self.tables() else {
            unreachable!("only the cone claims primitives")
        };
        let (w, h) = (region.width, region.height);
        match region.primitive {
            Primitive::Rect { min, max } => {
                rect(&t.line, min, max, region, out);
            }
            Primitive::Circle {
                center,
                inner,
                outer,
            } => self.draw_circle(&t, (center, inner, outer), region, out),
            Primitive::Line { p0, p1, width, cap } => {
                let half = 0.5 * width;
                let len = (p1 - p0).length();
                if !(half > 0.0 && len.is_finite()) {
                    return;
                }
                let u = if len > 0.0 { (p1 - p0) / len } else { DVec2::X };
                let n = DVec2::new(-u.y, u.x);
                let (s, round) = match cap {
                    LineCap::Butt => ((0.0, len), false),
                    LineCap::Square => ((-half, len + half), false),
                    LineCap::Round => ((0.0, len), true),
                };
                if s.0 >= s.1 && !round {
                    return;
                }
                let band = Band {
                    o: p0,
                    u,
                    n,
                    s,
                    t: (-half, half),
                    round,
                    len,
                };
                band.draw(
                    (&t.line, &t.disc, &t.edge),
                    w,
                    h,
                    region.rows.clone(),
                    &mut self.breaks,
                    out,
                );
            }
        }
    }

    fn set_budget(&mut self, budget: Arc<crate::budget::Budget>) {
        self.path.set_budget(budget);
    }

    fn take_refusal(&mut self) -> Option<Error> {
        self.path.take_refusal()
    }

    fn prepare(&mut self) {
        self.tables();
    }

    fn fork(&self) -> Box<dyn CoverageEngine> {
        Box::new(ConeEngine {
            filter: self.filter,
            tables: self.tables.clone(),
            path: PathFill::default(),
            breaks: Vec::new(),
        })
    }
}

/// An axis-aligned rectangle from the corner table; at the canvas border, the rectangle
/// clipped to the canvas over the canvas's own mass (both rectangles, so exact up to the
/// table).
fn rect(t: &LineTables, min: DVec2, max: DVec2, region: &PrimitiveRegion, out: &mut Coverage) {
    let r = 1.0;
    let (w, h) = (region.width as f64, region.height as f64);
    let first = ((min.y - r - 0.5).floor().max(0.0) as u32).max(region.rows.start);
    let last = ((max.y + r + 0.5).ceil().max(0.0) as u32)
        .min(region.height)
        .min(region.rows.end);
    let ca = (min.x - r - 0.5).ceil().max(0.0) as i64;
    let cb = ((max.x + r - 0.5).floor() as i64).min(region.width as i64 - 1);
    let (ia, ib) = (
        (min.x + r - 0.5).ceil() as i64,
        (max.x - r - 0.5).floor() as i64,
    );
    for y in first..last {
        let yc = y as f64 + 0.5;
        let full_row = yc - r >= min.y && yc + r <= max.y;
        let mut x = ca;
        while x <= cb {
            if full_row && x >= ia && x <= ib {
                let end = ib.min(cb);
                out.spans.push(Span {
                    x0: x as u32,
                    x1: end as u32 + 1,
                    y,
                    value: 1.0,
                });
                x = end + 1;
                continue;
            }
            let c = DVec2::new(x as f64 + 0.5, yc);
            let mass = |a: DVec2, b: DVec2| t.rect(a.x - c.x, b.x - c.x, a.y - c.y, b.y - c.y);
            let border = c.x - r < 0.0 || c.x + r > w || c.y - r < 0.0 || c.y + r > h;
            let v = if border {
                let (lo, hi) = (min.max(DVec2::ZERO), max.min(DVec2::new(w, h)));
                mass(lo, hi) / mass(DVec2::ZERO, DVec2::new(w, h))
            } else {
                mass(min, max)
            };
            if v > 0.0 {
                out.cells.push(Cell {
                    x: x as u32,
                    y,
                    value: v.clamp(0.0, 1.0) as f32,
                });
            }
            x += 1;
        }
    }
}
