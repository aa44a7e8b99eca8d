#![no_main]
//! cargo fuzz run -s none npz: see fixshade_tests::fuzzing::npz.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = fixshade_tests::fuzzing::npz(data);
});
