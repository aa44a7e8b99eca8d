//! Sets `cfg(armv6m)` on targets whose only multiply keeps the low 32 bits (ARMv6-M: Cortex-M0,
//! M0+ and M1; ARMv8-M Baseline: Cortex-M23), where `fixmath` forms 64-bit products from 16-bit
//! halves instead of calling the library's 64 x 64-bit multiply. Same values on every target.
fn main() {
    println!("cargo::rustc-check-cfg=cfg(armv6m)");
    println!("cargo::rerun-if-changed=build.rs");
    let target = std::env::var("TARGET").unwrap_or_default();
    if target.starts_with("thumbv6m") || target.starts_with("thumbv8m.base") {
        println!("cargo::rustc-cfg=armv6m");
    }
}
