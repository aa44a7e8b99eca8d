//! Firmware parity: the course scene, baked, rendered by `tests/firmware` on emulated Cortex-M3
//! (mps2-an385, full frames at 240x240 and 512x512) and Cortex-M0 (microbit, 16 KiB RAM,
//! 240x240 in 11-row bands, 16-bit depth), both shaders, gives exactly the hash the host core
//! gives; and so does the near-plane floor (`fixshade_tests::near_plane_floor`, 128x96), whose
//! clipped and deep triangles take the renderer's rare paths (128-bit clipping, chunked spans)
//! on both chips. Prints one line per configuration with the instructions of one frame (QEMU
//! plugin `../shared/tools/qemu-insncount`) and the firmware's section sizes.
//!
//! Runs when `qemu-system-arm`, the thumb targets and the shared scene are present; skips with
//! a notice otherwise, or fails when `FIXSHADE_REQUIRE_FIRMWARE=1`.

use fixshade_core::{
    Components, Culling, Frame, Options, Precision, ProjectedVertex, Rgb565, RgbColor, Shading,
};
use std::path::{Path, PathBuf};
use std::process::Command;

fn require() -> bool {
    std::env::var("FIXSHADE_REQUIRE_FIRMWARE").as_deref() == Ok("1")
}

fn skip(why: &str) {
    assert!(
        !require(),
        "firmware test cannot run ({why}) and FIXSHADE_REQUIRE_FIRMWARE=1"
    );
    println!("notice: firmware test skipped: {why}");
}

fn have(cmd: &str, arg: &str) -> bool {
    Command::new(cmd)
        .arg(arg)
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

fn targets_installed() -> bool {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output();
    let Ok(out) = out else { return false };
    let list = String::from_utf8_lossy(&out.stdout);
    list.contains("thumbv6m-none-eabi") && list.contains("thumbv7m-none-eabi")
}

/// FNV-1a 64 over RGB565 pixels as little-endian bytes, row-major.
fn fnv(pixels: &[Rgb565]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in pixels {
        let v = ((p.r() as u16) << 11) | ((p.g() as u16) << 5) | p.b() as u16;
        for b in v.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The microbit's band height (the firmware's `MAX_BAND`), which the bake numbers vertices
/// for.
const M0_BAND: usize = 11;

/// The host core's hash of the baked scene, drawn in its (baked, front-to-back) mesh order as
/// every firmware configuration draws it.
/// With `depth16`, through a 16-bit depth buffer, as the microbit's bands are.
fn host_hash(
    desc: &fixshade::SceneDesc,
    shading: Shading,
    precision: Precision,
    depth16: bool,
) -> u64 {
    // The scene as `bake` writes it.
    let core = fixshade::bake::baked_scene(desc, M0_BAND).unwrap();
    let s = core.scene().unwrap();
    let o = Options {
        shading,
        components: Components::ALL,
        culling: Culling::None,
        precision,
    };
    let mut scratch = vec![ProjectedVertex::default(); core.positions.len()];
    let frame = Frame::new(&s, o, core.width, core.height, &mut scratch).unwrap();
    let mut colors = vec![Rgb565::new(0, 0, 0); core.width * core.height];
    let n = core.width * core.height;
    if depth16 {
        frame.render(&mut colors, &mut vec![0u16; n]).unwrap();
    } else {
        frame.render(&mut colors, &mut vec![0u32; n]).unwrap();
    }
    fnv(&colors)
}

fn symbol(elf: &Path, name: &str) -> String {
    let out = Command::new("llvm-nm")
        .arg(elf)
        .output()
        .or_else(|_| Command::new("arm-none-eabi-nm").arg(elf).output())
        .expect("llvm-nm or arm-none-eabi-nm");
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.ends_with(&format!(" T {name}")))
        .unwrap_or_else(|| panic!("{name} not in {}", elf.display()));
    format!("0x{}", line.split_whitespace().next().unwrap())
}

/// The ceiling for the render path's code on the Cortex-M3: 24 KiB.
const M3_CODE_BUDGET: u64 = 24 * 1024;

/// The checkout's root as the firmware's paths name it (panic locations, line tables): the
/// build remaps the real one to it, so that the firmware's sizes and instruction counts are the
/// same from any checkout (a longer path made `.text` some bytes larger).
const REMAPPED_ROOT: &str = "/fixshade";

/// Bytes of machine code in `elf` that come from the core's sources, wherever the compiler
/// inlined it (the render path, its setup and its error messages; not the library's memory and
/// division routines, nor the firmware's own printing), from the line tables (`debug = 1`);
/// `None` without `llvm-objdump` and `llvm-symbolizer`.
fn core_code_bytes(elf: &Path) -> Option<u64> {
    // The core's own sources, not the standard library's `core` (also ".../core/src/").
    let core_src = format!("{REMAPPED_ROOT}/core/src/");
    let dis = Command::new("llvm-objdump")
        .args(["-d", "--no-show-raw-insn"])
        .arg(elf)
        .output()
        .ok()?;
    // Instruction lines: "    1a2c:      \tadds r0, #1".
    let addrs: Vec<u64> = String::from_utf8_lossy(&dis.stdout)
        .lines()
        .filter_map(|l| {
            let (a, rest) = l.trim_start().split_once(':')?;
            (l.starts_with(' ') && !rest.is_empty()).then(|| u64::from_str_radix(a, 16).ok())?
        })
        .collect();
    let mut child = Command::new("llvm-symbolizer")
        .args(["--inlining", "--obj"])
        .arg(elf)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .ok()?;
    let input: String = addrs.iter().map(|a| format!("0x{a:x}\n")).collect();
    let mut stdin = child.stdin.take()?;
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        stdin.write_all(input.as_bytes())
    });
    let out = child.wait_with_output().ok()?;
    writer.join().ok()?.ok()?;
    // One block per address (function and location lines, innermost inlined frame first).
    let text = String::from_utf8_lossy(&out.stdout);
    let blocks = text.split("\n\n");
    let mut bytes = 0;
    for (k, block) in blocks.enumerate().take(addrs.len()) {
        // Thumb instructions are 2 or 4 bytes; a gap before the next symbol counts as one.
        let size = addrs.get(k + 1).map_or(2, |n| (n - addrs[k]).min(4));
        if block.lines().any(|l| l.starts_with(&core_src)) {
            bytes += size;
        }
    }
    Some(bytes)
}

#[test]
fn firmware_matches_host_on_cortex_m0_and_m3() {
    let Some(npz) = fixshade_tests::shared_scene("h3.npz") else {
        return;
    };
    if !have("qemu-system-arm", "--version") {
        return skip("qemu-system-arm not installed");
    }
    if !targets_installed() {
        return skip("thumbv6m-none-eabi / thumbv7m-none-eabi not installed");
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap();
    let fw = root.join("tests/firmware");
    let work = std::env::temp_dir().join(format!("fixshade-firmware-{}", std::process::id()));
    std::fs::create_dir_all(&work).unwrap();
    let plugin = work.join("libinsncount.so");
    let built = Command::new(root.join("../shared/tools/qemu-insncount/build.sh"))
        .arg(&plugin)
        .status()
        .unwrap();
    assert!(built.success(), "building the QEMU plugin failed");
    let course = fixshade::load::load_scene(&npz).unwrap();
    // The scenes by name: the course scene at a size, or the near-plane floor.
    let scene = |name: &str| match name {
        "floor" => fixshade_tests::near_plane_floor(),
        _ => {
            let size = if name == "h3_512" { 512 } else { 240 };
            let mut d = course.clone();
            d.image = [size, size];
            d
        }
    };
    // The product configurations at the default precision, and the facet precision on the
    // Cortex-M3 with its cargo feature (outside the code budget: it brings its own copy of the
    // triangle walk and span loop).
    use Precision::{Default as Exact, Facet};
    let configs = [
        ("cortex-m3", "phong", "h3_240", "full", Exact),
        ("cortex-m3", "gouraud", "h3_240", "full", Exact),
        ("cortex-m3", "phong", "h3_512", "full", Exact),
        ("cortex-m3", "gouraud", "h3_512", "full", Exact),
        ("cortex-m0", "phong", "h3_240", "band:11", Exact),
        ("cortex-m0", "gouraud", "h3_240", "band:11", Exact),
        ("cortex-m3", "phong", "floor", "full", Exact),
        ("cortex-m3", "gouraud", "floor", "full", Exact),
        ("cortex-m0", "phong", "floor", "band:11", Exact),
        ("cortex-m0", "gouraud", "floor", "band:11", Exact),
        ("cortex-m3", "phong", "h3_240", "full", Facet),
    ];
    let mut failures = Vec::new();
    for (cpu, shader, name, mode, precision) in configs {
        let d = scene(name);
        let facet = precision == Facet;
        let baked = work.join(format!("{name}-{precision:?}.rs"));
        if !baked.exists() {
            std::fs::write(
                &baked,
                fixshade::bake::bake(&d, name, precision, M0_BAND).unwrap(),
            )
            .unwrap();
        }
        let (target, profile, machine, m0): (&str, &str, &[&str], bool) = if cpu == "cortex-m0" {
            (
                "thumbv6m-none-eabi",
                "m0",
                &["-machine", "microbit", "-cpu", "cortex-m0"],
                true,
            )
        } else {
            (
                "thumbv7m-none-eabi",
                "release",
                &["-machine", "mps2-an385", "-cpu", "cortex-m3"],
                false,
            )
        };
        // One target directory for each chip (and so each profile): the dependencies build
        // once a chip, and each configuration rebuilds only the core (its cargo features), the
        // firmware and its baked scene (the build script reruns when `FIXSHADE_BAKED` or
        // `FIXSHADE_CONFIG` changes). The hash check below would catch a stale image.
        let target_dir = work.join(format!("target-{target}"));
        let status = Command::new(env!("CARGO"))
            .current_dir(&fw)
            .args(["build", "--profile", profile, "--quiet", "--target", target])
            // Only this configuration's shading is linked, as in a product.
            .args(["--no-default-features", "--features"])
            .arg(match (m0, facet) {
                (true, _) => format!("{shader},m0"),
                (false, true) => format!("{shader},facet"),
                (false, false) => shader.to_string(),
            })
            .env("FIXSHADE_BAKED", &baked)
            .env("FIXSHADE_CONFIG", format!("{shader},{mode}"))
            .env("CARGO_TARGET_DIR", &target_dir)
            .env_remove("RUSTFLAGS")
            // The checkout and the work directory (the baked scene's copy) by fixed names: flags
            // for the target, joined to the firmware's own (its link script).
            .arg("--config")
            .arg(format!(
                "target.{target}.rustflags = [\"--remap-path-prefix={}={REMAPPED_ROOT}\", \
                 \"--remap-path-prefix={}=/build\"]",
                root.display(),
                work.display()
            ))
            .status()
            .unwrap();
        assert!(
            status.success(),
            "firmware build failed for {cpu} {shader} {name}"
        );
        let elf = target_dir
            .join(target)
            .join(profile)
            .join("fixshade-firmware");
        let (start, stop) = (symbol(&elf, "probe_start"), symbol(&elf, "probe_stop"));
        let out = Command::new("timeout")
            .arg("900")
            .arg("qemu-system-arm")
            .args(machine)
            .args([
                "-nographic",
                "-semihosting-config",
                "enable=on,target=native",
            ])
            .arg("-plugin")
            .arg(format!("{},start={start},stop={stop}", plugin.display()))
            .args(["-d", "plugin", "-kernel"])
            .arg(&elf)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).to_string()
            + &String::from_utf8_lossy(&out.stderr);
        let line = text
            .lines()
            .find(|l| l.starts_with("firmware "))
            .unwrap_or_else(|| panic!("no result from {cpu} {shader} {name}: {text}"));
        let hash = line
            .split("hash=")
            .nth(1)
            .and_then(|h| u64::from_str_radix(h.trim(), 16).ok())
            .unwrap_or_else(|| panic!("bad line: {line}"));
        let insns = text
            .lines()
            .find_map(|l| l.split("start..stop ").nth(1))
            .and_then(|r| r.split_whitespace().next())
            .unwrap_or("?")
            .to_string();
        let stack = text
            .lines()
            .find_map(|l| l.strip_prefix("stack "))
            .unwrap_or("?")
            .trim()
            .to_string();
        let sizes = Command::new("llvm-size")
            .arg(&elf)
            .output()
            .map(|o| {
                String::from_utf8_lossy(&o.stdout)
                    .lines()
                    .nth(1)
                    .unwrap_or("")
                    .split_whitespace()
                    .take(3)
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .unwrap_or_default();
        let core = core_code_bytes(&elf);
        println!(
            "{line} instructions={insns}   ({precision:?} precision; stack {stack} bytes; text \
             data bss: {sizes}; the core's code {} bytes)",
            core.map_or("?".into(), |b| b.to_string())
        );
        // The code budget for the render path on the Cortex-M3, one shading linked.
        match core {
            _ if cpu != "cortex-m3" || facet => {}
            Some(bytes) if bytes <= M3_CODE_BUDGET => {}
            Some(bytes) => failures.push(format!(
                "{cpu} {shader} {name}: the core's code is {bytes} bytes, over the \
                 {M3_CODE_BUDGET}-byte budget"
            )),
            None => failures.push("llvm-objdump and llvm-symbolizer measure the code".into()),
        }
        let shading = if shader == "phong" {
            Shading::Phong
        } else {
            Shading::Gouraud
        };
        let want = host_hash(&d, shading, precision, m0);
        if want != hash {
            failures.push(format!(
                "{cpu} {shader} {name} {mode} {precision:?}: firmware {hash:016x}, host {want:016x}"
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&work);
    assert!(
        failures.is_empty(),
        "firmware differs from host or from its budget: {failures:?}"
    );
}
