//! Any bytes as an SVG document: parse, then render small with the exact engine. The
//! checks live in `prefilter::fuzzing` so the regression test runs the same code.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    prefilter::fuzzing::svg_input(data);
});
