#![no_main]
//! cargo fuzz run -s none core: see fixshade_tests::fuzzing::core.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fixshade_tests::fuzzing::core(data);
});
