//! Renders the baked scene once with the configuration chosen at build time
//! (`FIXSHADE_CONFIG` = `SHADER,MODE`, MODE `full` or `band:K`), between the two probe functions
//! that the QEMU instruction-count plugin brackets, then prints
//! `firmware <cpu> <shader> <W>x<H> <full|band:K> hash=<FNV-1a 64 of the RGB565 frame>`.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
#[cfg(feature = "bands")]
use fixshade_core::{BakedRows, VertexSlot};
use fixshade_core::{Components, Culling, Frame, Options, Rgb565, Shading};
use panic_semihosting as _;

#[allow(dead_code)]
mod scene {
    include!(concat!(env!("OUT_DIR"), "/scene.rs"));
}

const CONFIG: &str = env!("FIXSHADE_CONFIG");

/// `CONFIG` read at build time, so that the configuration's code alone is linked (a full-frame
/// build has no band code, and the reverse) and a malformed `FIXSHADE_CONFIG` fails the build.
mod config {
    const fn comma(c: &[u8]) -> usize {
        let mut i = 0;
        while i < c.len() && c[i] != b',' {
            i += 1;
        }
        i
    }

    const fn eq(a: &[u8], b: &[u8]) -> bool {
        if a.len() != b.len() {
            return false;
        }
        let mut i = 0;
        while i < a.len() {
            if a[i] != b[i] {
                return false;
            }
            i += 1;
        }
        true
    }

    /// `K` of a `band:K` mode (1 to 99), `None` for `full`.
    const fn band_rows(m: &[u8]) -> Option<usize> {
        if eq(m, b"full") {
            return None;
        }
        let prefix = b"band:";
        let ok = m.len() > prefix.len() && m.len() <= prefix.len() + 2;
        let mut i = 0;
        while ok && i < prefix.len() {
            assert!(
                m[i] == prefix[i],
                "FIXSHADE_CONFIG: the mode is full or band:K"
            );
            i += 1;
        }
        assert!(
            ok,
            "FIXSHADE_CONFIG: the mode is full or band:K (K from 1 to 99)"
        );
        let mut k = 0;
        while i < m.len() {
            assert!(
                m[i].is_ascii_digit(),
                "FIXSHADE_CONFIG: K in band:K is a number"
            );
            k = k * 10 + (m[i] - b'0') as usize;
            i += 1;
        }
        assert!(k > 0, "FIXSHADE_CONFIG: K in band:K is at least 1");
        Some(k)
    }

    const SPLIT: usize = comma(super::CONFIG.as_bytes());
    /// The shading's name, `gouraud` or `phong`.
    pub const SHADER: &str = super::CONFIG.split_at(SPLIT).0;
    /// The mode's name, `full` (the default) or `band:K`.
    pub const MODE: &str = if SPLIT < super::CONFIG.len() {
        super::CONFIG.split_at(SPLIT + 1).1
    } else {
        "full"
    };
    pub const GOURAUD: bool = eq(SHADER.as_bytes(), b"gouraud");
    const _: () = assert!(
        GOURAUD || eq(SHADER.as_bytes(), b"phong"),
        "FIXSHADE_CONFIG: the shader is gouraud or phong"
    );
    pub const BAND: Option<usize> = band_rows(MODE.as_bytes());
}
const W: usize = scene::WIDTH;
const H: usize = scene::HEIGHT;

/// Marks the start of the counted work (never inlined; a distinct body from `probe_stop`).
#[no_mangle]
#[inline(never)]
pub extern "C" fn probe_start() {
    cortex_m::asm::nop();
}

/// Marks the end of the counted work.
#[no_mangle]
#[inline(never)]
pub extern "C" fn probe_stop() {
    cortex_m::asm::nop();
    cortex_m::asm::nop();
}

/// FNV-1a 64 over RGB565 pixels as little-endian bytes.
fn fnv(mut h: u64, pixels: &[Rgb565]) -> u64 {
    use fixshade_core::RgbColor;
    for p in pixels {
        let v = ((p.r() as u16) << 11) | ((p.g() as u16) << 5) | p.b() as u16;
        for b in v.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The stack's high-water mark, for the RAM budget: the free RAM between the statics' end
/// (`__sheap` in cortex-m-rt's linker script) and the stack pointer is painted before the frame
/// (its band buffers are stack locals); afterwards the lowest overwritten word shows how deep
/// the stack went. Raw memory access, so `unsafe`; the core itself forbids it.
mod stack {
    use core::ptr::addr_of;
    const PAINT: u32 = 0x5afe_c0de;
    extern "C" {
        static __sheap: u32;
        static _stack_start: u32;
    }

    fn bottom() -> usize {
        addr_of!(__sheap) as usize
    }

    /// Paints from the statics' end to 256 bytes below the current stack pointer.
    pub fn paint() {
        let below = cortex_m::register::msp::read() as usize - 256;
        let mut a = bottom();
        while a < below {
            // SAFETY: free RAM between the statics and the live stack, word aligned.
            unsafe { (a as *mut u32).write_volatile(PAINT) };
            a += 4;
        }
    }

    /// Bytes of stack used since the reset, counted from the top of RAM.
    pub fn used() -> usize {
        let top = addr_of!(_stack_start) as usize;
        let mut a = bottom();
        // SAFETY: reads of RAM between the statics and the stack top, word aligned.
        while a < top && unsafe { (a as *const u32).read_volatile() } == PAINT {
            a += 4;
        }
        top - a
    }
}

#[cfg(not(feature = "m0"))]
mod store {
    // Full frames on the mps2 boards (4 MiB RAM): buffers as statics, no heap.
    use super::*;
    use core::cell::RefCell;
    use cortex_m::interrupt::Mutex;
    pub static COLORS: Mutex<RefCell<[Rgb565; W * H]>> =
        Mutex::new(RefCell::new([Rgb565::new(0, 0, 0); W * H]));
    pub static DEPTH: Mutex<RefCell<[u32; W * H]>> = Mutex::new(RefCell::new([0; W * H]));
}

/// Rows of a band on the microbit, with a 16-bit depth buffer (`BandDepth`). 11 rows (colour
/// 5 280 bytes, depth 5 280) and 64 vertex cache slots (1 792) are what fits its 16 KiB next to
/// the render's own stack on the course scene, 480 bytes to spare (Phong). Measured there
/// (Phong, with 24-byte slots): 11 rows took 8.7 % fewer instructions than 7 rows with 32-bit
/// depth, which is what fitted before, 12 rows with 32 slots 5 % more than 11 with 64, and 10
/// rows with 128 slots 0.4 % fewer, with 72 bytes left (too few for a stack). The course scene
/// gives the same pixels with either depth format.
/// A scene that needs clipping takes the out-of-line clipper's 2.8 KB more, so at most 8 rows.
#[cfg(feature = "bands")]
const MAX_BAND: usize = 11;
/// A band's depth entries: 16-bit keys, half the RAM of 32-bit ones (see
/// `fixshade_core::Depth`).
#[cfg(feature = "bands")]
type BandDepth = u16;

// A band mode needs the core's streaming frames (the `bands` feature); a full-frame build
// leaves their code out.
#[cfg(not(feature = "bands"))]
const _: () = assert!(
    config::BAND.is_none(),
    "FIXSHADE_CONFIG asks for bands: build with the `bands` feature"
);

#[entry]
fn main() -> ! {
    let (shader, mode) = (config::SHADER, config::MODE);
    let options = Options {
        shading: if config::GOURAUD {
            Shading::Gouraud
        } else {
            Shading::Phong
        },
        components: Components::ALL,
        culling: Culling::None,
        precision: scene::PRECISION,
    };
    let cpu = if cfg!(feature = "m0") {
        "cortex-m0"
    } else {
        "cortex-m3"
    };
    let scene = match scene::scene() {
        Ok(s) => s,
        Err(e) => {
            hprintln!("firmware error: {}", e);
            debug::exit(debug::EXIT_FAILURE);
            loop {
                cortex_m::asm::wfi(); // not reached: semihosting exit ends QEMU
            }
        }
    };
    stack::paint();
    #[cfg(feature = "bands")]
    let hash = if let Some(k) = config::BAND {
        band_frame(&scene, options, k)
    } else {
        full_frame(&scene, options)
    };
    #[cfg(not(feature = "bands"))]
    let hash = full_frame(&scene, options);
    match hash {
        Ok(h) => hprintln!(
            "firmware {} {} {}x{} {} hash={:016x}",
            cpu,
            shader,
            W,
            H,
            mode,
            h
        ),
        Err(e) => hprintln!("firmware error: {}", e),
    }
    hprintln!("stack {}", stack::used());
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi(); // not reached: semihosting exit ends QEMU
    }
}

/// Band rendering from the baked row bytes (`scene::ROWS` and `scene::TOPS` in flash, checked
/// by `BakedRows::new`): no RAM per vertex, for small RAM.
/// Never inlined, so that its buffers stay off `main`'s stack frame in full-frame builds.
#[cfg(feature = "bands")]
#[inline(never)]
fn band_frame(
    scene: &fixshade_core::Scene<'static, scene::Index>,
    options: Options,
    k: usize,
) -> Result<u64, fixshade_core::Error> {
    const VERTEX_CACHE: usize = 64;
    let k = k.clamp(1, MAX_BAND);
    let mut colors = [Rgb565::new(0, 0, 0); W * MAX_BAND];
    let mut depth = [0 as BandDepth; W * MAX_BAND];
    // Transformed vertices shared by neighbouring triangles of a band (28 bytes a slot).
    let mut cache = [VertexSlot::EMPTY; VERTEX_CACHE];
    // Pass 0 is counted: one frame, band by band, each band handed on as a display driver
    // would (here to `black_box`, so that nothing is optimized away). Pass 1 renders the same
    // frame again and hashes it, uncounted: the hash alone costs a 64-bit multiply per byte,
    // about 12 M instructions on the Cortex-M0.
    let mut hash = FNV_OFFSET;
    // The baked bytes are checked against the scene once, at start-up (about one vertex
    // transform each; the README gives the count): every frame of this scene is made from it.
    let baked = BakedRows::new(scene, W, H, &scene::ROWS, &scene::TOPS)?;
    probe_start();
    let frame = Frame::new_streaming_baked(&baked, options)?;
    for pass in 0..2 {
        let mut y = 0;
        while y < H {
            let end = (y + k).min(H);
            let n = (end - y) * W;
            frame.render_band_with_cache(y..end, &mut colors[..n], &mut depth[..n], &mut cache)?;
            if pass == 0 {
                core::hint::black_box(&colors[..n]);
            } else {
                hash = fnv(hash, &colors[..n]);
            }
            y = end;
        }
        if pass == 0 {
            probe_stop();
        }
    }
    Ok(hash)
}

#[cfg(not(feature = "m0"))]
fn full_frame(
    scene: &fixshade_core::Scene<'static, scene::Index>,
    options: Options,
) -> Result<u64, fixshade_core::Error> {
    use core::cell::RefCell;
    use cortex_m::interrupt::Mutex;
    static SCRATCH: Mutex<RefCell<[fixshade_core::ProjectedVertex; scene::VERTICES]>> = Mutex::new(
        RefCell::new([fixshade_core::ProjectedVertex::ZERO; scene::VERTICES]),
    );
    cortex_m::interrupt::free(|cs| {
        let mut colors = store::COLORS.borrow(cs).borrow_mut();
        let mut depth = store::DEPTH.borrow(cs).borrow_mut();
        let mut scratch = SCRATCH.borrow(cs).borrow_mut();
        probe_start();
        // The baked triangles are already front to back for the baked camera, so the frame
        // draws them in mesh order. (A camera that moves needs `Frame::new_sorted`, 8 bytes per
        // triangle of order and 8 KB of stack: measured 5 % more instructions for Gouraud and
        // 3 % for Phong at 240 x 240, for the same pixels.)
        let frame = Frame::new(scene, options, W, H, &mut scratch[..])?;
        frame.render(&mut colors[..], &mut depth[..])?;
        probe_stop();
        Ok(fnv(FNV_OFFSET, &colors[..]))
    })
}

#[cfg(feature = "m0")]
fn full_frame(
    scene: &fixshade_core::Scene<'static, scene::Index>,
    options: Options,
) -> Result<u64, fixshade_core::Error> {
    band_frame(scene, options, MAX_BAND)
}
