#![no_main]
//! cargo fuzz run -s none obj: see fixshade_tests::fuzzing::obj.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fixshade_tests::fuzzing::obj(data);
});
