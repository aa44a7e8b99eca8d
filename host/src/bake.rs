//! `bake`: a scene as a `no_std` Rust module of core-typed `static` data, for firmware that
//! renders with no loader and no float; and `info`: what a scene needs in flash and RAM.
//!
//! Normals are baked (computed here, once, by the core's own integer `vertex_normals`, so they
//! are the values the device would compute): computing them on a device needs a 12-byte sum per
//! vertex of scratch (60 KB for the course mesh), more than a 16 KiB part has. Triangles are
//! written in the core's front-to-back order for the baked camera, and each vertex's row byte
//! for a streaming frame is baked too, with each triangle's top row byte (`ROWS` and `TOPS`,
//! checked by `BakedRows::new`), so a small part keeps none of them in RAM.

use crate::convert::CoreScene;
use crate::scene::{SceneDesc, SceneError};
use fixshade_core::{Frame, ProjectedVertex, RgbColor};
use std::fmt::Write;

/// Writes the module of [`baked_scene`], with `precision` as its `PRECISION` constant (the
/// `Options` field the firmware renders with) and vertices numbered for bands of `band_rows`
/// rows. Indices are `u16` up to 65536 vertices, `u32` beyond.
pub fn bake(
    desc: &SceneDesc,
    source: &str,
    precision: fixshade_core::Precision,
    band_rows: usize,
) -> Result<String, SceneError> {
    let s = baked_scene(desc, band_rows)?;
    let small = s.positions.len() <= 1 << 16;
    let index = if small { "u16" } else { "u32" };
    let mut o = String::new();
    let w = |o: &mut String, t: &str| o.push_str(t);
    let _ = writeln!(
        o,
        "// Baked by `fixshade bake` from {source}: {} vertices, {} triangles, {}x{} pixels.\n\
         // Core types only (no float, no parsing); `scene()` builds the core's `Scene`.\n\
         // Grid: one scene unit is 2^{} grid units, from the origin {:?} (scene units). Use as a\n\
         // module file or with `include!`.",
        s.positions.len(),
        s.triangles.len(),
        s.width,
        s.height,
        s.grid_exponent,
        s.grid_origin
    );
    w(&mut o, "\n");
    w(
        &mut o,
        "use fixshade_core::fixed::types::{I2F14, U16F16, U4F12};\n\
         use fixshade_core::{Camera, Error, Lens, Light, Material, Mesh, Precision, Rgb888, Scene};\n\n",
    );
    let _ = writeln!(o, "/// Vertex index type.\npub type Index = {index};");
    let _ = writeln!(o, "/// The precision configuration it was baked for.\npub const PRECISION: Precision = Precision::{precision:?};");
    let _ = writeln!(o, "pub const WIDTH: usize = {};", s.width);
    let _ = writeln!(o, "pub const HEIGHT: usize = {};", s.height);
    let _ = writeln!(o, "pub const VERTICES: usize = {};", s.positions.len());
    let _ = writeln!(
        o,
        "pub const TRIANGLES_LEN: usize = {};\n",
        s.triangles.len()
    );
    w(&mut o, "macro_rules! n { ($a:expr, $b:expr, $c:expr) => { [I2F14::from_bits($a), I2F14::from_bits($b), I2F14::from_bits($c)] }; }\n");
    w(&mut o, "macro_rules! c { ($a:expr, $b:expr, $c:expr) => { [U4F12::from_bits($a), U4F12::from_bits($b), U4F12::from_bits($c)] }; }\n\n");
    let _ = writeln!(o, "pub static POSITIONS: [[i32; 3]; VERTICES] = [");
    for p in &s.positions {
        let _ = writeln!(o, "[{},{},{}],", p[0], p[1], p[2]);
    }
    w(&mut o, "];\n");
    let _ = writeln!(o, "pub static NORMALS: [[I2F14; 3]; VERTICES] = [");
    for n in &s.normals {
        let _ = writeln!(
            o,
            "n!({},{},{}),",
            n[0].to_bits(),
            n[1].to_bits(),
            n[2].to_bits()
        );
    }
    w(&mut o, "];\n");
    let _ = writeln!(o, "pub static COLORS: [[U4F12; 3]; VERTICES] = [");
    for c in &s.colors {
        let _ = writeln!(
            o,
            "c!({},{},{}),",
            c[0].to_bits(),
            c[1].to_bits(),
            c[2].to_bits()
        );
    }
    w(&mut o, "];\n");
    let _ = writeln!(o, "pub static TRIANGLES: [[Index; 3]; TRIANGLES_LEN] = [");
    for t in &s.triangles {
        let _ = writeln!(o, "[{},{},{}],", t[0], t[1], t[2]);
    }
    w(&mut o, "];\n");
    // The streaming frame's row bytes for this camera and size, so that they need no RAM.
    let mut rows = vec![0u8; s.positions.len()];
    let mut tops = vec![0u8; s.triangles.len()];
    Frame::row_groups(&s.scene()?, s.width, s.height, &mut rows, &mut tops)
        .map_err(|e| SceneError(format!("row groups: {e}")))?;
    let bytes = |o: &mut String, doc: &str, name: &str, len: &str, v: &[u8]| {
        let _ = writeln!(o, "/// {doc} for `BakedRows::new` at WIDTH x HEIGHT.");
        let _ = writeln!(o, "pub static {name}: [u8; {len}] = [");
        for chunk in v.chunks(32) {
            let line: Vec<String> = chunk.iter().map(|r| r.to_string()).collect();
            let _ = writeln!(o, "{},", line.join(","));
        }
        o.push_str("];\n");
    };
    bytes(&mut o, "Each vertex's row byte", "ROWS", "VERTICES", &rows);
    bytes(
        &mut o,
        "Each triangle's top row byte",
        "TOPS",
        "TRIANGLES_LEN",
        &tops,
    );
    w(&mut o, "\n");
    let (eye, target, up, near) = camera_inputs(desc, &s);
    let _ = writeln!(o, "pub const EYE: [i32; 3] = {eye:?};");
    let _ = writeln!(o, "pub const TARGET: [i32; 3] = {target:?};");
    let _ = writeln!(o, "pub const UP: [i32; 3] = {up:?};");
    let _ = writeln!(o, "pub const NEAR: i32 = {near};");
    let _ = writeln!(
        o,
        "pub const LENS: Lens = Lens {{ focal: U16F16::from_bits({}), sensor_width: U16F16::from_bits({}), sensor_height: U16F16::from_bits({}) }};",
        s.lens.focal.to_bits(),
        s.lens.sensor_width.to_bits(),
        s.lens.sensor_height.to_bits()
    );
    let _ = writeln!(o, "pub static LIGHTS: [Light; {}] = [", s.lights.len());
    for l in &s.lights {
        let i = l.intensity.map(|c| c.to_bits());
        let _ = writeln!(
            o,
            "Light {{ position: {:?}, intensity: [U16F16::from_bits({}), U16F16::from_bits({}), U16F16::from_bits({})] }},",
            l.position, i[0], i[1], i[2]
        );
    }
    w(&mut o, "];\n");
    let m = &s.material;
    let a = m.ambient.map(|c| c.to_bits());
    let _ = writeln!(
        o,
        "pub const MATERIAL: Material = Material {{ ka: U16F16::from_bits({}), kd: U16F16::from_bits({}), ks: U16F16::from_bits({}), n: U16F16::from_bits({}), ambient: [U16F16::from_bits({}), U16F16::from_bits({}), U16F16::from_bits({})] }};",
        m.ka.to_bits(),
        m.kd.to_bits(),
        m.ks.to_bits(),
        m.n.to_bits(),
        a[0],
        a[1],
        a[2]
    );
    let b = s.background;
    let _ = writeln!(
        o,
        "pub const BACKGROUND: Rgb888 = Rgb888::new({}, {}, {});\n",
        b.r(),
        b.g(),
        b.b()
    );
    w(
        &mut o,
        "/// The baked scene in core types (checks the mesh and builds the camera: no float).\n\
         pub fn scene() -> Result<Scene<'static, Index>, Error> {\n    \
         Ok(Scene {\n        \
         mesh: Mesh::new(&POSITIONS, &NORMALS, &COLORS, &TRIANGLES)?,\n        \
         camera: Camera::look_at(EYE, TARGET, UP, NEAR)?,\n        \
         lens: LENS,\n        \
         lights: &LIGHTS,\n        \
         material: MATERIAL,\n        \
         background: BACKGROUND,\n    \
         })\n}\n",
    );
    Ok(o)
}

/// The scene as [`bake`] writes it: triangles in the front-to-back drawing order for its
/// camera, vertices numbered by first use in bands of `band_rows` rows (see
/// [`CoreScene::order_front_to_back`] and [`CoreScene::number_vertices_by_first_use`]).
pub fn baked_scene(desc: &SceneDesc, band_rows: usize) -> Result<CoreScene, SceneError> {
    let mut s = CoreScene::from_desc(desc)?;
    s.order_front_to_back()?;
    s.number_vertices_by_first_use(band_rows)?;
    Ok(s)
}

/// The camera's integer inputs as the conversion made them (eye, target, up, near).
pub fn camera_inputs(desc: &SceneDesc, s: &CoreScene) -> ([i32; 3], [i32; 3], [i32; 3], i32) {
    let (eye, target, up) = crate::convert::camera_vectors(desc, s.grid_exponent, s.grid_origin);
    (eye, target, up, s.camera.near())
}

/// What a scene needs, as lines of text.
pub fn info(desc: &SceneDesc, band_rows: usize) -> Result<String, SceneError> {
    let s = CoreScene::from_desc(desc)?;
    let (v, t) = (s.positions.len(), s.triangles.len());
    let (w, h) = (s.width, s.height);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &desc.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let index = if v <= 1 << 16 { 2 } else { 4 };
    let flash = v * (12 + 6 + 6 + 1) + t * (3 * index + 1) + s.lights.len() * 32 + 64;
    let pv = std::mem::size_of::<ProjectedVertex>();
    let band = band_rows.clamp(1, h);
    let mut o = String::new();
    let _ = writeln!(o, "vertices {v}, triangles {t}, image {w}x{h}");
    if v > 0 {
        let _ = writeln!(
            o,
            "bounds x {:.6}..{:.6}, y {:.6}..{:.6}, z {:.6}..{:.6} (scene units)",
            lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]
        );
    }
    let _ = writeln!(
        o,
        "fixed-point scaling: one scene unit = 2^{} grid units (coordinates within 2^28 of the grid origin {:?}); near plane {} grid units ({:e} scene units)",
        s.grid_exponent,
        s.grid_origin,
        s.camera.near(),
        s.near_in_scene_units()
    );
    if let Some(g) = crate::convert::grid_error(desc) {
        let _ = writeln!(
            o,
            "grid error: vertices in view move by up to {} pixels on the grid ({} of {} by more than half a pixel{})",
            if g.max_pixels >= 0.01 {
                format!("{:.2}", g.max_pixels)
            } else {
                format!("{:.1e}", g.max_pixels)
            },
            g.moved,
            g.in_view,
            if g.is_visible() { ": visible" } else { "" }
        );
    }
    let _ = writeln!(
        o,
        "flash for baked data: {flash} bytes (positions {}, normals {}, colours {}, indices {}, row bytes {v}, top row bytes {t})",
        v * 12,
        v * 6,
        v * 6,
        t * 3 * index
    );
    for (name, rows) in [("full frame", h), ("band", band)] {
        let px = w * rows;
        let _ = writeln!(
            o,
            "RAM, {name} of {rows} rows: colour {} bytes (RGB565; {} as RGB888), depth {} bytes (32-bit; {} at 16-bit); per-vertex scratch {} bytes cached, {} streaming, or 0 streaming from the baked row bytes; front-to-back order {} bytes (optional)",
            px * 2,
            px * 4,
            px * 4,
            px * 2,
            v * pv,
            v,
            t * 8
        );
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixshade_core::Precision;

    #[test]
    fn index_type_and_precision_follow_the_scene() {
        let small = crate::load::default_scene().unwrap();
        let text = bake(&small, "built-in", Precision::Fast, 8).unwrap();
        assert!(text.contains("pub type Index = u16;"));
        assert!(text.contains("pub const PRECISION: Precision = Precision::Fast;"));
        assert!(text.contains(&format!(
            "pub const VERTICES: usize = {};",
            small.positions.len()
        )));
        let big = crate::bench::sphere_scene(140_000); // about 70 k vertices
        assert!(big.positions.len() > 1 << 16);
        let text = bake(&big, "sphere", Precision::Default, 8).unwrap();
        assert!(text.contains("pub type Index = u32;"));
    }
}
