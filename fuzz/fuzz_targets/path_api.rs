//! Any bytes as a path built through the API (with NaN, infinities and huge values among
//! the coordinates), a transform and a fill rule; filled with the exact engine.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    prefilter::fuzzing::path_api(data);
});
