//! Picks the memory map by target (M0: microbit; M3/M4: mps2) and the baked scene from
//! `FIXSHADE_BAKED` (a file written by `fixshade bake`; never committed).
use std::path::PathBuf;

fn main() {
    let target = std::env::var("TARGET").unwrap_or_default();
    let memory = if target.starts_with("thumbv6m") {
        "memory-microbit.x"
    } else {
        "memory-mps2-an385.x"
    };
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    std::fs::copy(memory, out.join("memory.x")).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed={memory}");
    println!("cargo:rerun-if-env-changed=FIXSHADE_BAKED");
    println!("cargo:rerun-if-env-changed=FIXSHADE_CONFIG");
    let baked =
        std::env::var("FIXSHADE_BAKED").expect("set FIXSHADE_BAKED to a file from `fixshade bake`");
    println!("cargo:rerun-if-changed={baked}");
    std::fs::copy(&baked, out.join("scene.rs")).unwrap();
}
