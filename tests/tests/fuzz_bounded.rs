//! The fuzz targets' entry points, run on random and mutated inputs for a bounded time in CI
//! (the long runs use `cargo fuzz`, see `fuzz/`). Any panic fails.

use fixshade_tests::fuzzing;
use proptest::prelude::*;
use proptest::strategy::ValueTree;

fn mutate(base: &[u8], edits: &[(usize, u8)], cut: usize) -> Vec<u8> {
    let mut v = base.to_vec();
    for &(i, b) in edits {
        if !v.is_empty() {
            let k = i % v.len();
            v[k] = b;
        }
    }
    v.truncate(cut.min(v.len()).max(v.len().saturating_sub(cut)));
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn core_never_panics(data in proptest::collection::vec(any::<u8>(), 0..1200)) {
        fuzzing::core(&data);
    }
}

/// The core's bounded run reaches rendering for a good share of its inputs (else it would
/// test only the validation).
#[test]
fn core_inputs_mostly_reach_rendering() {
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let n = 3000;
    let mut rendered = 0;
    for _ in 0..n {
        let data = proptest::collection::vec(any::<u8>(), 600..1200)
            .new_tree(&mut runner)
            .unwrap()
            .current();
        rendered += fuzzing::core(&data) as usize;
    }
    println!("{rendered} of {n} random inputs reached rendering");
    assert!(
        rendered * 2 >= n,
        "only {rendered} of {n} inputs reached rendering"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn obj_never_panics(edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..8), cut in any::<usize>(), raw in proptest::collection::vec(any::<u8>(), 0..200)) {
        let base = b"v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1/1/1 2//1 3 -1\nf -3 -2 -1\n";
        fuzzing::obj(&mutate(base, &edits, cut));
        fuzzing::obj(&raw);
    }

    #[test]
    fn toml_never_panics(edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6), cut in any::<usize>()) {
        fuzzing::toml(&mutate(fixshade::load::DEFAULT_SCENE_TOML.as_bytes(), &edits, cut));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    #[test]
    fn npz_never_panics(edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6), cut in any::<usize>()) {
        // Mutations of the course scene's archive; skipped without it (the small valid archive
        // that `host/tests/cli.rs` writes is that crate's own).
        if let Some(p) = fixshade_tests::shared_scene("h3.npz") {
            let base = std::fs::read(p).unwrap();
            fuzzing::npz(&mutate(&base, &edits, cut % 4096));
        }
    }
}
