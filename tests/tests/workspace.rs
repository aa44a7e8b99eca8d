//! The workspace-level tests, one module a subject, in one test binary (see `Cargo.toml`).
//! Run one subject with its module's name: `cargo test --release --test workspace bands::`.

mod bake_order;
mod bands;
mod course_scene;
mod data_scenes;
mod firmware_parity;
mod fuzz_bounded;
mod hard_cases;
mod overflow_checks;
mod plain_f32;
mod proptest_render;
mod scale_window;
mod watertight;
