//! Shared helpers of the workspace tests: locating the shared scenes, rendering a scene through
//! the core and the reference, and checking the figures against the tolerances.

use fixshade::compare::{compare, ErrorStats};
use fixshade::{core_image, reference_image, LightDesc, SceneDesc};
use fixshade_core::{Components, Culling, Options, Shading};
use std::path::PathBuf;

pub use fixshade;
pub use fixshade_core;

/// `../shared/scenes/NAME` beside the repository. When absent: `None` with a printed notice,
/// or a panic when `FIXSHADE_REQUIRE_SHARED=1`.
pub fn shared_scene(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/scenes")
        .join(name);
    if p.is_file() {
        return Some(p);
    }
    if std::env::var("FIXSHADE_REQUIRE_SHARED").as_deref() == Ok("1") {
        panic!("{} is missing and FIXSHADE_REQUIRE_SHARED=1", p.display());
    }
    println!("notice: {} not found; test skipped", p.display());
    None
}

/// The course scene, when present.
pub fn course_scene() -> Option<SceneDesc> {
    let p = shared_scene("h3.npz")?;
    Some(fixshade::load::load_scene(&p).expect("course scene loads"))
}

/// Options for a shader and components, no culling.
///
/// ```
/// use fixshade_core::{Components, Culling, Shading};
/// let o = fixshade_tests::opts(Shading::Gouraud, Components::DIFFUSE);
/// assert_eq!(o.culling, Culling::None);
/// ```
pub fn opts(shading: Shading, components: Components) -> Options {
    Options {
        shading,
        components,
        culling: Culling::None,
        precision: fixshade_core::Precision::Default,
    }
}

/// Both shaders.
pub const SHADERS: [Shading; 2] = [Shading::Gouraud, Shading::Phong];

/// Each component alone and all together.
pub const COMPONENT_SETS: [(&str, Components); 4] = [
    ("ambient", Components::AMBIENT),
    ("diffuse", Components::DIFFUSE),
    ("specular", Components::SPECULAR),
    ("all", Components::ALL),
];

/// Renders `scene` through the core and the reference and returns the figures, printed.
pub fn figures(label: &str, scene: &SceneDesc, options: Options) -> ErrorStats {
    let a = core_image(scene, options).expect("core renders");
    let b = reference_image(scene, options).expect("reference renders");
    let s = compare(&a, &b);
    println!(
        "{label} {:?}: mean {:.4} p99 {} max {} psnr {:.1} off16 {} object {}",
        options.shading, s.mean, s.p99, s.max, s.psnr, s.off16, s.object_pixels
    );
    s
}

/// Asserts the project's tolerances: mean <= 0.5, p99 <= 2, <= 0.1% of object pixels off by
/// more than 16.
pub fn assert_within_tolerance(label: &str, scene: &SceneDesc, options: Options) -> ErrorStats {
    let s = figures(label, scene, options);
    assert!(s.within_tolerance(), "{label}: out of tolerance: {s:?}");
    s
}

/// A scene with no mesh yet: camera on +z looking at the origin, one light, course material.
pub fn empty_scene(size: [usize; 2]) -> SceneDesc {
    SceneDesc {
        positions: vec![],
        colors: vec![],
        triangles: vec![],
        eye: [0.0, 0.0, 10.0],
        lookat: [0.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
        focal: 1.0,
        sensor: [1.0, 1.0],
        image: size,
        ka: 0.1,
        kd: 0.8,
        ks: 1.0,
        n: 1.0,
        ambient: [0.2; 3],
        lights: vec![LightDesc {
            position: [3.0, 5.0, 10.0],
            intensity: [1.0; 3],
        }],
        background: [1.0; 3],
    }
}

/// Adds a triangle (with one colour) to `scene`.
pub fn add_triangle(scene: &mut SceneDesc, corners: [[f64; 3]; 3], color: [f64; 3]) {
    let base = scene.positions.len() as u32;
    for c in corners {
        scene.positions.push(c);
        scene.colors.push(color);
    }
    scene.triangles.push([base, base + 1, base + 2]);
}

/// Adds a quad `[a, b, c, d]` as two triangles.
pub fn add_quad(scene: &mut SceneDesc, q: [[f64; 3]; 4], color: [f64; 3]) {
    add_triangle(scene, [q[0], q[1], q[2]], color);
    add_triangle(scene, [q[0], q[2], q[3]], color);
}

/// A floor running from far in front of the camera to behind it, 128 x 96: its near tiles cross
/// the near plane (clipped) and reach much deeper than their nearest corners (deep, drawn in
/// chunks), so it takes the renderer's rare paths.
pub fn near_plane_floor() -> SceneDesc {
    let mut s = empty_scene([128, 96]);
    s.eye = [0.0, 1.0, 0.0];
    s.lookat = [0.0, 0.8, -1.0];
    s.sensor = [1.0, 0.75];
    s.focal = 0.6;
    s.lights[0].position = [0.0, 3.0, -4.0];
    s.ks = 0.5;
    s.n = 8.0;
    // 8 x 8 tiles from z = +6 (behind) to z = -30 (in front).
    for i in 0..8 {
        for j in 0..8 {
            let x0 = -8.0 + 2.0 * i as f64;
            let z0 = 6.0 - 4.5 * j as f64;
            let c = if (i + j) % 2 == 0 {
                [0.9, 0.8, 0.6]
            } else {
                [0.4, 0.5, 0.8]
            };
            add_quad(
                &mut s,
                [
                    [x0, 0.0, z0],
                    [x0 + 2.0, 0.0, z0],
                    [x0 + 2.0, 0.0, z0 - 4.5],
                    [x0, 0.0, z0 - 4.5],
                ],
                c,
            );
        }
    }
    s
}

/// Adds a UV sphere (smooth, closed) of radius `r` at `centre`.
pub fn add_sphere(scene: &mut SceneDesc, centre: [f64; 3], r: f64, color: [f64; 3]) {
    let (nlat, nlon) = (16u32, 24u32);
    let base = scene.positions.len() as u32;
    for i in 0..=nlat {
        let th = std::f64::consts::PI * i as f64 / nlat as f64;
        for j in 0..nlon {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / nlon as f64;
            scene.positions.push([
                centre[0] + r * th.sin() * ph.cos(),
                centre[1] + r * th.cos(),
                centre[2] + r * th.sin() * ph.sin(),
            ]);
            scene.colors.push(color);
        }
    }
    let at = |i: u32, j: u32| base + i * nlon + (j % nlon);
    for i in 0..nlat {
        for j in 0..nlon {
            let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            if i > 0 {
                scene.triangles.push([a, b, c]);
            }
            if i + 1 < nlat {
                scene.triangles.push([a, c, d]);
            }
        }
    }
}

/// Fuzzing entry points, shared by the `cargo fuzz` targets (`fuzz/`) and the bounded
/// property tests that CI runs. Each must return without panicking for any bytes.
pub mod fuzzing {
    use fixshade_core::fixed::types::{I2F14, U16F16, U4F12};
    use fixshade_core::{
        BakedRows, Camera, Components, Culling, Frame, Lens, Light, Material, Mesh, Options,
        Precision, ProjectedVertex, Rgb565, Rgb888, Scene, Shading, VertexSlot,
    };

    /// Reads numbers from bytes; zeros once they run out.
    struct Bytes<'a>(&'a [u8]);
    impl Bytes<'_> {
        fn u8(&mut self) -> u8 {
            match self.0.split_first() {
                Some((&b, rest)) => {
                    self.0 = rest;
                    b
                }
                None => 0,
            }
        }
        fn u32(&mut self) -> u32 {
            u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
        }
        fn i32(&mut self) -> i32 {
            self.u32() as i32
        }
        /// Within the grid (±2^28) at any scale, or anything when `wild`.
        fn coord(&mut self, wild: bool) -> i32 {
            let k = self.u8();
            let sh = if wild { k % 4 } else { 4 + k % 28 };
            self.i32() >> sh
        }
        /// Within the light grid (±2^60), or anything when `wild`.
        fn i64(&mut self, wild: bool) -> i64 {
            let k = self.u8();
            let sh = if wild { k % 4 } else { 4 + k % 60 };
            ((self.u32() as u64) << 32 | self.u32() as u64) as i64 >> sh
        }
    }

    /// Decodes a mesh, camera, lights, material, options, image and buffer sizes from `data`
    /// and renders through the core (full frame or a band), with either colour type. Errors are
    /// fine; panics are not. Returns whether the input got as far as a frame.
    pub fn core(data: &[u8]) -> bool {
        let mut b = Bytes(data);
        // One input in four breaks one thing on purpose (chosen by `bad`); the rest are valid
        // where validity is cheap to aim for, so that most inputs reach the renderer.
        let bad = if b.u8() % 4 == 0 { b.u8() % 8 } else { 255 };
        let nv = (b.u8() % 12) as usize;
        let nt = (b.u8() % 16) as usize;
        let positions: Vec<[i32; 3]> = (0..nv)
            .map(|_| [b.coord(bad == 0), b.coord(false), b.coord(false)])
            .collect();
        let normals: Vec<[I2F14; 3]> = (0..nv)
            .map(|_| [0; 3].map(|_| I2F14::from_bits(b.u32() as i16)))
            .collect();
        let colors: Vec<[U4F12; 3]> = (0..nv)
            .map(|_| [0; 3].map(|_| U4F12::from_bits(b.u32() as u16)))
            .collect();
        let spread = nv as u8 + (bad == 1) as u8;
        let tris: Vec<[u16; 3]> = (0..nt)
            .map(|_| [0; 3].map(|_| (b.u8() % spread.max(1)) as u16))
            .collect();
        let Ok(mesh) = Mesh::new(&positions, &normals, &colors, &tris) else {
            return false;
        };
        let eye = [b.coord(bad == 2), b.coord(false), b.coord(false)];
        let target = [b.i32(), b.i32(), b.i32()];
        let up = [b.i32(), b.i32(), b.i32()];
        let near = if bad == 3 { b.i32() } else { b.u8() as i32 + 1 };
        let Ok(camera) = Camera::look_at(eye, target, up, near) else {
            return false;
        };
        // Sensor and focal within a factor 2^8 of each other, or anything.
        let lens_shift = if bad == 4 { 0 } else { 16 };
        let mut lens_value = || {
            U16F16::from_bits(
                (b.u32() >> lens_shift).wrapping_add((1 << 16) + ((b.u8() as u32) << 12)),
            )
        };
        let lens = Lens {
            focal: lens_value(),
            sensor_width: lens_value(),
            sensor_height: lens_value(),
        };
        let nl = (b.u8() % 5) as usize + (bad == 6) as usize;
        let lights: Vec<Light> = (0..nl)
            .map(|_| Light {
                position: [b.i64(bad == 5), b.i64(false), b.i64(false)],
                intensity: [0; 3].map(|_| U16F16::from_bits(b.u32())),
            })
            .collect();
        let material = Material {
            ka: U16F16::from_bits(b.u32()),
            kd: U16F16::from_bits(b.u32()),
            ks: U16F16::from_bits(b.u32()),
            n: U16F16::from_bits(b.u32() % (300 << 16)),
            ambient: [0; 3].map(|_| U16F16::from_bits(b.u32())),
        };
        let flags = b.u8();
        let options = Options {
            shading: if flags & 1 == 0 {
                Shading::Phong
            } else {
                Shading::Gouraud
            },
            components: [
                Components::AMBIENT,
                Components::DIFFUSE,
                Components::SPECULAR,
                Components::ALL,
            ][(flags >> 1) as usize % 4],
            culling: if flags & 8 == 0 {
                Culling::None
            } else {
                Culling::BackFaces
            },
            precision: [
                Precision::Default,
                Precision::Fast,
                Precision::Affine,
                Precision::Facet,
            ][(flags >> 4) as usize % 4],
        };
        let scene = Scene {
            mesh,
            camera,
            lens,
            lights: &lights,
            material,
            background: Rgb888::new(1, 2, 3),
        };
        let (w, h) = (
            (b.u8() % 40) as usize + 1,
            (b.u8() % 40) as usize + (bad != 6) as usize,
        );
        let scratch_len = nv + (bad == 7) as usize;
        let mut scratch = vec![ProjectedVertex::default(); scratch_len];
        let Ok(frame) = Frame::new(&scene, options, w, h, &mut scratch) else {
            return false;
        };
        // Mostly the whole frame or a valid band with buffers of the right size.
        let (y0, y1, extra) = match b.u8() % 8 {
            0 => (
                (b.u8() % 41) as usize,
                (b.u8() % 41) as usize,
                (b.u8() % 2) as usize,
            ),
            1 | 2 => {
                let y0 = b.u8() as usize % h.max(1);
                (y0, (y0 + 1 + b.u8() as usize % 8).min(h), 0)
            }
            _ => (0, h, 0),
        };
        let n = y1.saturating_sub(y0) * w + extra;
        if flags & 4 == 0 {
            let mut c = vec![Rgb888::new(0, 0, 0); n];
            let mut d = vec![0u32; n];
            let _ = frame.render_band(y0..y1, &mut c, &mut d);
        } else {
            // RGB565 with 16-bit depth, as on a microcontroller.
            let mut c = vec![Rgb565::new(0, 0, 0); n];
            let mut d = vec![0u16; n];
            let _ = frame.render_band(y0..y1, &mut c, &mut d);
        }
        let mut hits = vec![0u8; n];
        let _ = frame.count_coverage(y0..y1, &mut hits);
        // A streaming frame, with a vertex cache of any size, gives the cached frame's band
        // (the cache keeps no camera coordinates, so clipped triangles test that the clipper
        // gets its corners transformed again).
        let mut rows = vec![0u8; scratch_len];
        if let Ok(streaming) = Frame::new_streaming(&scene, options, w, h, &mut rows) {
            let mut cache = vec![VertexSlot::EMPTY; (b.u8() % 9) as usize];
            let (mut c, mut d) = (vec![Rgb565::new(0, 0, 0); n], vec![0u32; n]);
            let (mut cs, mut ds) = (c.clone(), d.clone());
            let full = frame.render_band(y0..y1, &mut c, &mut d);
            let band = streaming.render_band_with_cache(y0..y1, &mut cs, &mut ds, &mut cache);
            assert_eq!(full.is_ok(), band.is_ok(), "{full:?} {band:?}");
            assert!(c == cs && d == ds, "the streaming frame's pixels differ");
            // The same with 16-bit depth.
            let (mut c16, mut d16) = (c.clone(), vec![0u16; n]);
            let (mut cs16, mut ds16) = (c.clone(), d16.clone());
            let full16 = frame.render_band(y0..y1, &mut c16, &mut d16);
            let band16 = streaming.render_band_with_cache(y0..y1, &mut cs16, &mut ds16, &mut cache);
            assert_eq!(full16.is_ok(), band16.is_ok(), "{full16:?} {band16:?}");
            assert!(
                c16 == cs16 && d16 == ds16,
                "16-bit depth: the streaming frame's pixels differ"
            );
            // And from baked row and top bytes, whose walk skips on the top bytes.
            let (mut baked_rows, mut tops) = (vec![0u8; scratch_len], vec![0u8; nt]);
            if Frame::row_groups(&scene, w, h, &mut baked_rows, &mut tops).is_ok() {
                let checked = BakedRows::new(&scene, w, h, &baked_rows, &tops);
                let checked = checked.expect("bytes from row_groups are accepted");
                let baked = Frame::new_streaming_baked(&checked, options);
                let baked = baked.expect("a frame of checked bytes is made");
                let band = baked.render_band_with_cache(y0..y1, &mut cs, &mut ds, &mut cache);
                assert_eq!(full.is_ok(), band.is_ok(), "{full:?} {band:?}");
                assert!(
                    c == cs && d == ds,
                    "the baked streaming frame's pixels differ"
                );
            }
        }
        true
    }

    /// The OBJ parser on arbitrary text.
    pub fn obj(data: &[u8]) {
        if let Ok(text) = std::str::from_utf8(data) {
            if let Ok(m) = fixshade::load::obj::parse_obj(text) {
                let scene = fixshade::load::framed_scene(m);
                if scene.validate().is_ok() {
                    let _ = fixshade::CoreScene::from_desc(&scene);
                }
            }
        }
    }

    /// The NPZ loader on arbitrary bytes (and the `.npy` parser on the same bytes).
    pub fn npz(data: &[u8]) {
        let _ = fixshade::load::npz::parse_npy(data);
        if let Ok(scene) = fixshade::load::npz::load_npz(data) {
            let _ = fixshade::CoreScene::from_desc(&scene);
        }
    }

    /// The TOML scene loader on arbitrary text (the mesh it names is a fixed triangle).
    pub fn toml(data: &[u8]) {
        if let Ok(text) = std::str::from_utf8(data) {
            let mesh = |_: &str| Ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_string());
            if let Ok(scene) = fixshade::load::load_toml(text, &mesh) {
                let _ = fixshade::CoreScene::from_desc(&scene);
            }
        }
    }
}
