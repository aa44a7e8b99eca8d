//! The optimised test profile keeps overflow checks: a wrapped fixed-point value fails a test.
#[test]
fn overflow_is_checked() {
    let x: i32 = std::hint::black_box(i32::MAX);
    assert!(
        std::panic::catch_unwind(|| x + 1).is_err(),
        "overflow checks are off"
    );
}
