//! The integration tests, in one binary (each test binary links resvg and tiny-skia again).
//! Each module is one subject; `common` and `support` hold what they share.

mod common;
mod support;

mod abuffer;
mod blend_modes;
mod cli;
mod clip_paths;
mod closed_forms;
mod compositing;
mod cone;
mod contract;
mod crisp_edges;
mod dense_pixel;
mod determinism;
mod exact_reference;
mod exact_scene;
mod fuzz_regressions;
mod gradients;
mod hostile_files;
mod hostile_input;
mod hostile_reader;
mod hostile_reference;
mod images;
mod interop;
mod markers;
mod masks;
mod metrics;
mod patterns;
mod point_engine;
mod properties;
mod render_budget;
mod report;
mod resvg_suite;
mod silent;
mod stress;
mod stress_svg;
mod strokes;
mod supersample;
mod svg_fixtures;
mod svg_input;
mod svg_real;
mod threads;
