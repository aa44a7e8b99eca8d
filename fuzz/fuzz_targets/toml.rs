#![no_main]
//! cargo fuzz run -s none toml: see fixshade_tests::fuzzing::toml.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fixshade_tests::fuzzing::toml(data);
});
