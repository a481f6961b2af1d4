//! The method registry: every way of rendering a scene, by the name the command line gives.
//!
//! Each method is one [`Entry`]: its name, its spec syntax (`supersample:N:FILTER[:PATTERN]`),
//! a one-line summary and the parser of its arguments, which builds a [`Method`]. The
//! command line's help, its errors, `report` and the engine contract suite all read
//! [`REGISTRY`]; a new engine is one file in [`crate::engine`] plus one line here.

use crate::composite::Image;
use crate::engine::{
    ConeEngine, CoverageEngine, ExactEngine, Filter, PointEngine, SupersampleEngine,
};
use crate::geometry::PrimitiveKind;
use crate::pipeline::{render_parallel, RenderOptions};
use crate::scene::Scene;
use crate::scene_methods::{ABuffer, ExactScene, Fxaa, SceneRenderer, Ssaa};
use crate::{Error, Result};
use std::fmt;
use std::sync::Arc;

/// One registered method.
pub struct Entry {
    /// The name before the first `:`.
    pub name: &'static str,
    /// How its spec is written.
    pub syntax: &'static str,
    /// What it computes, in one line.
    pub summary: &'static str,
    /// Specs the engine contract suite runs (every setting family once).
    pub examples: &'static [&'static str],
    /// Build the method from the arguments after the name (split at `:`).
    parse: fn(&[&str]) -> Result<Renderer>,
}

/// Every method, in the order the help lists them.
pub static REGISTRY: &[Entry] = &[
    Entry {
        name: "exact",
        syntax: "exact",
        summary: "exact box-filter area of every pixel, also under self-overlap (default)",
        examples: &["exact"],
        parse: |args| no_args("exact", args).map(|_| Renderer::engine(ExactEngine::new())),
    },
    Entry {
        name: "exact-scene",
        syntax: "exact-scene",
        summary: "exact box-filtered scene: the pixel integral of the composited colour (no \
                  conflation)",
        examples: &["exact-scene"],
        parse: |args| no_args("exact-scene", args).map(|_| Renderer::scene_with(ExactScene)),
    },
    Entry {
        name: "point",
        syntax: "point",
        summary: "one sample at each pixel centre: the aliased baseline",
        examples: &["point"],
        parse: |args| no_args("point", args).map(|_| Renderer::engine(PointEngine::default())),
    },
    Entry {
        name: "supersample",
        syntax: "supersample:N:FILTER[:PATTERN]",
        summary: "ground truth per item: N×N samples with exact winding, weighted by FILTER",
        examples: &[
            "supersample:8:box",
            "supersample:4:box:rgss",
            "supersample:4:cone",
            "supersample:4:mitchell:halton",
            "supersample:3:gaussian:poisson",
        ],
        parse: |args| SupersampleEngine::from_args(args).map(Renderer::engine),
    },
    Entry {
        name: "cone",
        syntax: "cone",
        summary: "radial cone filter (radius 1 px) from lookup tables; cone:gaussianS for a \
                  radial Gaussian of σ = S px through the same edge tables",
        examples: &["cone", "cone:gaussian0.5"],
        parse: |args| ConeEngine::from_args(args).map(Renderer::engine),
    },
    Entry {
        name: "abuffer",
        syntax: "abuffer:N:PATTERN",
        summary: "A-buffer: N (4–64) sample masks per partial pixel, resolved per sample in \
                  paint order (no seams)",
        examples: &[
            "abuffer:16:rgss",
            "abuffer:4:grid",
            "abuffer:8:checker",
            "abuffer:32:quincunx",
            "abuffer:64:halton",
        ],
        parse: |args| ABuffer::from_args(args).map(Renderer::scene_with),
    },
    Entry {
        name: "ssaa",
        syntax: "ssaa:N:FILTER[:PATTERN]",
        summary: "scene truth: N×N samples of the composited scene, weighted by FILTER",
        examples: &["ssaa:4:box", "ssaa:3:tent:rgss", "ssaa:2:cone:halton"],
        parse: |args| Ssaa::from_args(args).map(Renderer::scene_with),
    },
    Entry {
        name: "fxaa",
        syntax: "fxaa",
        summary: "point sampling, then FXAA 3.11 (quality preset 12): the post-process baseline",
        examples: &["fxaa"],
        parse: |args| no_args("fxaa", args).map(|_| Renderer::scene_with(Fxaa)),
    },
    #[cfg(feature = "tiny-skia")]
    Entry {
        name: "tiny-skia",
        syntax: "tiny-skia",
        summary: "our device outlines filled by tiny-skia (the reference rasteriser)",
        examples: &["tiny-skia"],
        parse: |args| {
            no_args("tiny-skia", args).map(|_| Renderer::Scene(crate::reference::render_tiny_skia))
        },
    },
    #[cfg(all(feature = "tiny-skia", feature = "svg"))]
    Entry {
        name: "resvg",
        syntax: "resvg",
        summary: "the whole SVG rendered by resvg (its own parser and stroker)",
        examples: &["resvg"],
        parse: |args| {
            no_args("resvg", args).map(|_| Renderer::Document(crate::reference::render_resvg))
        },
    },
];

/// Methods that are planned but not built yet, so that asking for them gives a clear answer.
const PLANNED: &[&str] = &[];

fn no_args(name: &str, args: &[&str]) -> Result<()> {
    match args {
        [] => Ok(()),
        _ => Err(Error::Method(format!("`{name}` takes no arguments"))),
    }
}

/// How a method renders.
#[derive(Clone)]
enum Renderer {
    /// A coverage engine driven by the pipeline: the prototype each worker forks.
    Engine(Arc<dyn CoverageEngine>),
    /// A renderer of the scene as a whole.
    Scene(fn(&Scene, &RenderOptions) -> Result<Image>),
    /// A renderer of the scene as a whole, with settings (N, pattern, filter).
    SceneWith(Arc<dyn SceneRenderer>),
    /// A renderer that needs the SVG text (resvg parses it itself).
    Document(fn(&str, &Scene, &RenderOptions) -> Result<Image>),
}

impl Renderer {
    fn engine(engine: impl CoverageEngine + 'static) -> Renderer {
        Renderer::Engine(Arc::new(engine))
    }

    fn scene_with(renderer: impl SceneRenderer + 'static) -> Renderer {
        Renderer::SceneWith(Arc::new(renderer))
    }
}

/// A method as parsed from its spec, e.g. `exact` or `supersample:16:box:rgss`.
///
/// ```
/// let m: prefilter::Method = "supersample:8:gaussian".parse().unwrap();
/// assert_eq!(m.filter().to_string(), "gaussian0.5");
/// assert!("supersample:0:box".parse::<prefilter::Method>().is_err());
/// ```
#[derive(Clone)]
pub struct Method {
    spec: String,
    renderer: Renderer,
}

impl std::str::FromStr for Method {
    type Err = Error;

    fn from_str(spec: &str) -> Result<Method> {
        let mut parts = spec.split(':');
        let name = parts.next().unwrap_or("");
        let args: Vec<&str> = parts.collect();
        if let Some(entry) = REGISTRY.iter().find(|e| e.name == name) {
            let renderer = (entry.parse)(&args)?;
            // Engines spell their settings canonically (defaults left out).
            let spec = match &renderer {
                Renderer::Engine(e) => e.name(),
                Renderer::SceneWith(r) => r.spec(),
                _ => spec.to_string(),
            };
            return Ok(Method { spec, renderer });
        }
        if PLANNED.contains(&name) {
            return Err(Error::Method(format!(
                "`{spec}` is not built yet (available: {})",
                names()
            )));
        }
        Err(Error::Method(format!(
            "unknown method `{spec}` (available: {})",
            names()
        )))
    }
}

/// The registered names, comma-separated.
fn names() -> String {
    REGISTRY
        .iter()
        .map(|e| e.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The methods as the command line's help lists them, one per line.
pub fn help() -> String {
    let width = REGISTRY.iter().map(|e| e.syntax.len()).max().unwrap_or(0);
    let mut out = String::from("Rendering method:\n");
    for e in REGISTRY {
        out.push_str(&format!("  {:width$}  {}\n", e.syntax, e.summary));
    }
    out.push_str(
        "FILTER: box, tent, cone, gaussian (or gaussianS for σ = S px), mitchell, lanczos2, \
         lanczos3.\nPATTERN: stratified (default), grid, checker, rgss, quincunx, flipquad, \
         fliptri, random, jittered, rooks, halton, poisson.",
    );
    out
}

impl Method {
    /// The default method, `exact`.
    pub fn exact() -> Method {
        "exact".parse().expect("exact is registered")
    }

    /// Its spec, canonical: `supersample:16:box:stratified` is `supersample:16:box`.
    pub fn spec(&self) -> &str {
        &self.spec
    }

    /// The filter its values integrate (box for the reference renderers, the A-buffer and
    /// FXAA; the given filter for `ssaa`), which selects its ground truth.
    pub fn filter(&self) -> Filter {
        match &self.renderer {
            Renderer::Engine(e) => e.filter(),
            Renderer::SceneWith(r) => r.filter(),
            _ => Filter::Box,
        }
    }

    /// A new coverage engine for methods that have one.
    pub fn engine(&self) -> Option<Box<dyn CoverageEngine>> {
        match &self.renderer {
            Renderer::Engine(e) => Some(e.fork()),
            _ => None,
        }
    }

    /// The primitives its engine draws from closed forms.
    pub fn claims(&self) -> Vec<PrimitiveKind> {
        let all = [
            PrimitiveKind::Rect,
            PrimitiveKind::Circle,
            PrimitiveKind::Line,
        ];
        match &self.renderer {
            Renderer::Engine(e) => all.into_iter().filter(|k| e.claims(*k)).collect(),
            _ => Vec::new(),
        }
    }

    /// Whether it needs the SVG text, not only the scene ([`render_document`]).
    pub fn needs_document(&self) -> bool {
        matches!(self.renderer, Renderer::Document(_))
    }
}

impl fmt::Debug for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Method({})", self.spec)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.spec)
    }
}

impl PartialEq for Method {
    fn eq(&self, other: &Method) -> bool {
        self.spec == other.spec
    }
}

/// Render `scene` with `method` (on rayon's pool for engines). A method that needs the SVG
/// text is refused: see [`render_document`].
pub fn render(scene: &Scene, method: &Method, options: &RenderOptions) -> Result<Image> {
    match &method.renderer {
        Renderer::Engine(e) => render_parallel(scene, &**e, options),
        Renderer::Scene(f) => f(scene, options),
        Renderer::SceneWith(r) => r.render(scene, options),
        Renderer::Document(_) => Err(Error::Method(format!(
            "`{method}` renders the SVG text itself: use render_document"
        ))),
    }
}

/// Render an SVG document (`text`, already parsed into `scene`) with `method`.
pub fn render_document(
    text: &str,
    scene: &Scene,
    method: &Method,
    options: &RenderOptions,
) -> Result<Image> {
    match &method.renderer {
        Renderer::Document(f) => f(text, scene, options),
        _ => render(scene, method, options),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_parses_its_own_example() {
        for e in REGISTRY {
            let spec = e
                .syntax
                .replace("[:PATTERN]", "")
                .replace(":PATTERN", ":grid");
            let spec = spec.replace(":N", ":4").replace(":FILTER", ":box");
            let m: Method = spec.parse().unwrap_or_else(|err| panic!("{spec}: {err}"));
            assert_eq!(m.spec(), spec);
        }
    }

    #[test]
    fn errors_pass_through() {
        let e = "supersample:0:box".parse::<Method>().unwrap_err();
        assert!(e.to_string().contains("between 1 and"), "{e}");
        let e = "exact:3".parse::<Method>().unwrap_err();
        assert!(e.to_string().contains("no arguments"), "{e}");
        let e = "abuffer:8:rgss".parse::<Method>().unwrap_err();
        assert!(e.to_string().contains("cannot have 8 samples"), "{e}");
        let e = "abuffer:16".parse::<Method>().unwrap_err();
        assert!(e.to_string().contains("abuffer:N:PATTERN"), "{e}");
        let e = "exact-scene:4".parse::<Method>().unwrap_err();
        assert!(e.to_string().contains("no arguments"), "{e}");
        assert_eq!(
            "exact-scene".parse::<Method>().unwrap().spec(),
            "exact-scene"
        );
        let e = "nonsense".parse::<Method>().unwrap_err();
        assert!(e.to_string().contains("unknown method"), "{e}");
    }

    #[test]
    fn filters_select_the_truth() {
        let m: Method = "supersample:4:cone".parse().unwrap();
        assert_eq!(m.filter(), Filter::Cone);
        assert_eq!(Method::exact().filter(), Filter::Box);
        assert_eq!(Method::exact().claims(), vec![PrimitiveKind::Rect]);
        for spec in ["abuffer:16:rgss", "fxaa", "ssaa:4:box", "exact-scene"] {
            assert_eq!(
                spec.parse::<Method>().unwrap().filter(),
                Filter::Box,
                "{spec}"
            );
        }
        let m: Method = "ssaa:4:mitchell:halton".parse().unwrap();
        assert_eq!(m.filter(), Filter::Mitchell);
        assert_eq!(m.spec(), "ssaa:4:mitchell:halton");
    }
}
