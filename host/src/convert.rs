//! Conversion of a float scene into core types: the one place where floats meet the core.
//!
//! The grid: positions are taken from an origin at the centre of the drawn mesh's box (see
//! [`grid`]) and multiplied by `2^e`, with `e` the largest exponent that keeps every drawn
//! vertex's and the eye's coordinates within ±2^28 (`MAX_COORD`), so every scene, whatever its
//! scale and wherever it lies, fills the core's coordinate range with about 28 bits of
//! precision. The image depends on neither (only differences reach the camera, and only ratios
//! the projection), which is what makes the scale window work.

use crate::scene::{dot, light_offset, SceneDesc, SceneError};
use fixshade_core::fixed::types::{I2F14, U16F16, U4F12};
use fixshade_core::{
    vertex_normals, Camera, Color, Frame, Lens, Light, Material, Mesh, Normal, Options, Position,
    ProjectedVertex, Rgb888, Scene, DEFAULT_NEAR, MAX_COORD, MAX_LIGHT_COORD,
};

/// A scene converted to core types, owning its arrays.
#[derive(Clone, Debug)]
pub struct CoreScene {
    /// Positions in grid units.
    pub positions: Vec<Position>,
    /// Vertex normals (computed by the core from the grid positions).
    pub normals: Vec<Normal>,
    /// Vertex colours.
    pub colors: Vec<Color>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Camera.
    pub camera: Camera,
    /// Lens, scaled so its largest value is 2^15.
    pub lens: Lens,
    /// Lights in grid units.
    pub lights: Vec<Light>,
    /// Material.
    pub material: Material,
    /// Background.
    pub background: Rgb888,
    /// Image width and height.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Grid exponent: one scene unit is `2^grid_exponent` grid units.
    pub grid_exponent: i32,
    /// Where the grid's origin lies, in scene units (a multiple of `2^-grid_exponent`).
    pub grid_origin: [f64; 3],
}

impl CoreScene {
    /// Converts (the description must have passed `validate`, which loaders do).
    pub fn from_desc(d: &SceneDesc) -> Result<CoreScene, SceneError> {
        d.validate()?;
        let (e, origin) = grid(d);
        let s = 2f64.powi(e);
        let positions: Vec<Position> = d
            .positions
            .iter()
            .map(|p| [0, 1, 2].map(|k| to_grid(p[k] - origin[k], s)))
            .collect();
        let (eye, target, up) = camera_vectors(d, e, origin);
        let camera = Camera::look_at(eye, target, up, DEFAULT_NEAR)
            .map_err(|e| SceneError(format!("camera: {e}")))?;
        let lens_max = d.focal.max(d.sensor[0]).max(d.sensor[1]);
        let ls = 32768.0 / lens_max;
        let lens = Lens {
            focal: U16F16::saturating_from_num(d.focal * ls),
            sensor_width: U16F16::saturating_from_num(d.sensor[0] * ls),
            sensor_height: U16F16::saturating_from_num(d.sensor[1] * ls),
        };
        let lights = d
            .lights
            .iter()
            .map(|l| {
                // A light beyond the light grid moves along its direction to the grid's edge:
                // seen from any point of the mesh (within 2^28) its direction changes by at
                // most 2^-31 radians.
                let p = light_offset(l.position, origin, s, MAX_LIGHT_COORD as f64);
                Light {
                    position: p
                        .map(|c| (c.round() as i64).clamp(-MAX_LIGHT_COORD, MAX_LIGHT_COORD)),
                    intensity: l.intensity.map(U16F16::saturating_from_num),
                }
            })
            .collect();
        let material = Material {
            ka: U16F16::saturating_from_num(d.ka),
            kd: U16F16::saturating_from_num(d.kd),
            ks: U16F16::saturating_from_num(d.ks),
            // In [0, 65535] (validated): in steps of 2^-16, below 2^32.
            n: U16F16::from_bits((d.n * 65536.0).round() as u32),
            ambient: d.ambient.map(U16F16::saturating_from_num),
        };
        let colors: Vec<Color> = d
            .colors
            .iter()
            .map(|c| c.map(U4F12::saturating_from_num))
            .collect();
        let mut normals = vec![[I2F14::ZERO; 3]; positions.len()];
        let mut sums = vec![[0i64; 3]; positions.len()];
        vertex_normals(&positions, &d.triangles, &mut normals, &mut sums)
            .map_err(|e| SceneError(format!("normals: {e}")))?;
        let bg = d
            .background
            .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8);
        Ok(CoreScene {
            positions,
            normals,
            colors,
            triangles: d.triangles.clone(),
            camera,
            lens,
            lights,
            material,
            background: Rgb888::new(bg[0], bg[1], bg[2]),
            width: d.image[0],
            height: d.image[1],
            grid_exponent: e,
            grid_origin: origin,
        })
    }

    /// The near-plane distance in scene units (the reference renderer clips at the same place).
    pub fn near_in_scene_units(&self) -> f64 {
        DEFAULT_NEAR as f64 * 2f64.powi(-self.grid_exponent)
    }

    /// The core's view of this scene.
    pub fn scene(&self) -> Result<Scene<'_, u32>, SceneError> {
        let mesh = Mesh::new(
            &self.positions,
            &self.normals,
            &self.colors,
            &self.triangles,
        )
        .map_err(|e| SceneError(format!("mesh: {e}")))?;
        Ok(Scene {
            mesh,
            camera: self.camera,
            lens: self.lens,
            lights: &self.lights,
            material: self.material,
            background: self.background,
        })
    }

    /// Puts the triangles in the core's front-to-back drawing order for this scene's camera
    /// (the order [`Frame::new_sorted`] draws in). A frame that cannot hold that order (a
    /// streaming frame on small RAM draws in mesh order) then draws near surfaces first, so
    /// more hidden triangles are skipped and fewer fragments are shaded and then overwritten.
    /// The pixels are those of the mesh drawn in the sorted order; other cameras still render
    /// correctly, only with less benefit.
    pub fn order_front_to_back(&mut self) -> Result<(), SceneError> {
        let order = {
            let scene = self.scene()?;
            let mut scratch = vec![ProjectedVertex::default(); self.positions.len()];
            let mut order = vec![0u64; self.triangles.len()];
            Frame::new_sorted(
                &scene,
                Options::default(),
                self.width,
                self.height,
                &mut scratch,
                &mut order,
            )
            .map_err(|e| SceneError(format!("drawing order: {e}")))?;
            order
        };
        // The keys' low halves are triangle indices (below the count).
        self.triangles = order
            .iter()
            .map(|key| self.triangles[(key & 0xffff_ffff) as usize])
            .collect();
        Ok(())
    }

    /// Numbers the vertices in the order a streaming frame drawing bands of `band_rows` rows
    /// first uses them: band by band, each band's triangles in drawing order (vertices no
    /// triangle uses come last, in their old order). Positions, normals and colours move along;
    /// the image is unchanged. Triangles drawn one after another in a band then name nearby
    /// indices, which is what the frame's vertex cache, set associative by index, keeps.
    pub fn number_vertices_by_first_use(&mut self, band_rows: usize) -> Result<(), SceneError> {
        let n = self.positions.len();
        let mut groups = vec![0u8; n];
        let mut tops = vec![0u8; self.triangles.len()];
        Frame::row_groups(
            &self.scene()?,
            self.width,
            self.height,
            &mut groups,
            &mut tops,
        )
        .map_err(|e| SceneError(format!("row groups: {e}")))?;
        // The frame's row groups are rows >> shift, each within 0..=254; 255 marks a corner
        // that needs clipping, whose triangles the frame draws in every band.
        let shift = fixshade_core::row_group_shift(self.height);
        let band_rows = band_rows.clamp(1, self.height.max(1));
        let bands = self.height.div_ceil(band_rows);
        let band_of = |g: u8| ((g as usize) << shift) / band_rows;
        // Each band's triangles in drawing order.
        let mut in_band: Vec<Vec<usize>> = vec![Vec::new(); bands];
        for (t, tri) in self.triangles.iter().enumerate() {
            let g = tri.map(|k| groups[k as usize]);
            let (lo, hi) = (g.iter().min().copied(), g.iter().max().copied());
            let (Some(lo), Some(hi)) = (lo, hi) else {
                continue;
            };
            // A group's rows end at ((g + 1) << shift) - 1.
            let (first, last) = if hi == 255 {
                (0, bands - 1)
            } else {
                let last = (((hi as usize + 1) << shift) - 1) / band_rows;
                (band_of(lo), last.min(bands - 1))
            };
            for band in &mut in_band[first..=last] {
                band.push(t);
            }
        }
        const NEW: u32 = u32::MAX;
        let mut new_index = vec![NEW; n];
        let mut old_index = Vec::with_capacity(n);
        let used = in_band
            .iter()
            .flatten()
            .flat_map(|&t| self.triangles[t])
            .map(|k| k as usize);
        for k in used.chain(0..n) {
            if new_index[k] == NEW {
                new_index[k] = old_index.len() as u32;
                old_index.push(k);
            }
        }
        self.positions = old_index.iter().map(|&k| self.positions[k]).collect();
        self.normals = old_index.iter().map(|&k| self.normals[k]).collect();
        self.colors = old_index.iter().map(|&k| self.colors[k]).collect();
        for t in &mut self.triangles {
            *t = t.map(|k| new_index[k as usize]);
        }
        Ok(())
    }
}

/// A coordinate on the grid `2^e`, rounded and clamped to ±`MAX_COORD`.
fn to_grid(c: f64, s: f64) -> i32 {
    (c * s).round().clamp(-(MAX_COORD as f64), MAX_COORD as f64) as i32
}

/// The camera's integer inputs on grid `2^e`: the eye, a target along the view direction at
/// full range (only the direction of `lookat - eye` matters) and `up`'s part across the view
/// direction, found in f64 (see `SceneDesc::camera_axes`), scaled to full range. The same
/// axes as from `up` itself, but `up` near the view axis keeps its turn: from `up`'s rounded
/// bits the core would find it to 2^-30 of `up`, a large part of a small difference.
pub fn camera_vectors(d: &SceneDesc, e: i32, origin: [f64; 3]) -> ([i32; 3], [i32; 3], [i32; 3]) {
    let s = 2f64.powi(e);
    let eye = [0, 1, 2].map(|k| to_grid(d.eye[k] - origin[k], s));
    let [_, u, f] = d.camera_axes().unwrap_or_default();
    let step = scale_to(f, (1u64 << 29) as f64).map(|v| v.round() as i64);
    let target = [0, 1, 2].map(|k| (eye[k] as i64 + step[k]) as i32);
    let up = scale_to(u, (1u64 << 30) as f64).map(|v| v.round() as i32);
    (eye, target, up)
}

/// The grid of scene `d`: its exponent `e` and its origin, the centre of the drawn mesh's box
/// (`SceneDesc::drawn_centre`) rounded to a multiple of `2^-e`, so that moving the origin
/// moves every grid point by whole units. `e` is the largest exponent that keeps each drawn
/// vertex and the eye within `MAX_COORD` of that origin. A scene whose drawn box holds the
/// scene's origin and whose eye lies farthest (the course scene) gets the same grid points,
/// less a whole offset, and so the same pixels, as from the scene's own origin; a mesh of
/// size 1 at 10^6 units from it keeps 28 bits instead of 8.
pub fn grid(d: &SceneDesc) -> (i32, [f64; 3]) {
    let centre = d.drawn_centre();
    let mut e = grid_exponent(d.reach_from(centre));
    loop {
        let s = 2f64.powi(e);
        // A centre of 2^52 grid units or more (or beyond f64) is a whole number of them.
        let origin = centre.map(|c| {
            let g = c * s;
            if g.abs() < (1u64 << 52) as f64 {
                g.round() / s
            } else {
                c
            }
        });
        // Rounding moved the origin by at most half a unit: one less bit, at most, is enough.
        if e <= -1000 || d.reach_from(origin) * s <= MAX_COORD as f64 {
            return (e, origin);
        }
        e -= 1;
    }
}

/// How far the core's grid moves a scene's vertices on screen (see [`grid_error`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridError {
    /// The grid's step in scene units, `2^-e`.
    pub step: f64,
    /// Drawn vertices in front of the near plane whose point projects into the image.
    pub in_view: usize,
    /// Those of them that rounding to the grid may move by more than half a pixel.
    pub moved: usize,
    /// The most any of them may move, in pixels.
    pub max_pixels: f64,
}

impl GridError {
    /// Whether the image may be visibly off: more than 1% of the vertices in view may move by
    /// more than half a pixel (a scene whose extent dwarfs the detail in view, such as a plane
    /// 10^7 units across under a mesh of 1: the grid's 28 bits cannot hold both).
    pub fn is_visible(&self) -> bool {
        self.moved * 100 > self.in_view
    }
}

/// How far rounding to the core's grid (`grid`) may move the drawn vertices in view, in pixels:
/// a vertex moves by up to half a step along each axis, so its screen position by up to
/// `step/2 k (1 + |x/z|) / z` across (`k` the lens's pixels per unit of `x/z`) and likewise
/// down. `None` for a scene without camera axes (`validate` refuses it).
pub fn grid_error(d: &SceneDesc) -> Option<GridError> {
    let [r, u, f] = d.camera_axes()?;
    let (e, _) = grid(d);
    let step = 2f64.powi(-e);
    let near = DEFAULT_NEAR as f64 * step;
    let [w, h] = d.image.map(|p| p as f64);
    let (kx, ky) = (d.focal * w / d.sensor[0], d.focal * h / d.sensor[1]);
    let mut drawn = vec![false; d.positions.len()];
    for &i in d.triangles.iter().flatten() {
        if let Some(v) = drawn.get_mut(i as usize) {
            *v = true;
        }
    }
    let mut out = GridError {
        step,
        in_view: 0,
        moved: 0,
        max_pixels: 0.0,
    };
    for (p, _) in d.positions.iter().zip(&drawn).filter(|(_, &used)| used) {
        let q = [0, 1, 2].map(|k| p[k] - d.eye[k]);
        let z = dot(f, q);
        let (x, y) = (dot(r, q) / z, dot(u, q) / z);
        let (col, row) = (x * kx + w / 2.0, h / 2.0 - y * ky);
        if z <= near || !(0.0..=w).contains(&col) || !(0.0..=h).contains(&row) {
            continue;
        }
        let px = step / 2.0 * (kx * (1.0 + x.abs())).max(ky * (1.0 + y.abs())) / z;
        out.in_view += 1;
        out.moved += usize::from(px > 0.5);
        out.max_pixels = out.max_pixels.max(px);
    }
    Some(out)
}

/// The largest `e` with `max * 2^e <= 2^28` (0 for an empty or all-zero scene), within ±1000.
pub fn grid_exponent(max: f64) -> i32 {
    if max <= 0.0 || !max.is_finite() {
        return 0;
    }
    let mut e = (28.0 - max.log2()).floor() as i32;
    e = e.clamp(-1000, 1000);
    while e > -1000 && max * 2f64.powi(e) > MAX_COORD as f64 {
        e -= 1;
    }
    e
}

fn scale_to(v: [f64; 3], target: f64) -> [f64; 3] {
    let m = v.iter().fold(0.0f64, |a, c| a.max(c.abs()));
    if m == 0.0 {
        return [0.0; 3];
    }
    v.map(|c| c * (target / m))
}

/// A depth buffer in one of the core's two formats (see `fixshade_core::Depth`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DepthBuffer {
    /// 32-bit keys (float-like, any depth range).
    Bits32(Vec<u32>),
    /// 16-bit keys (linear over the scene's depth range, half the RAM).
    Bits16(Vec<u16>),
}

impl DepthBuffer {
    /// A buffer of `n` empty entries of `bits` (16 or 32) bits each.
    pub fn new(bits: DepthBits, n: usize) -> DepthBuffer {
        match bits {
            DepthBits::Bits32 => DepthBuffer::Bits32(vec![0; n]),
            DepthBits::Bits16 => DepthBuffer::Bits16(vec![0; n]),
        }
    }

    /// Whether each pixel was drawn (its entry is not empty).
    pub fn covered(&self) -> Vec<bool> {
        match self {
            DepthBuffer::Bits32(d) => d.iter().map(|&d| d > 0).collect(),
            DepthBuffer::Bits16(d) => d.iter().map(|&d| d > 0).collect(),
        }
    }
}

/// The depth buffer's entry size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthBits {
    /// `u32` entries (the default).
    #[default]
    Bits32,
    /// `u16` entries.
    Bits16,
}

/// Reusable buffers for rendering one scene through the core.
pub struct CoreBuffers {
    /// Colours, row-major.
    pub colors: Vec<Rgb888>,
    /// Depth (0 where nothing was drawn).
    pub depth: DepthBuffer,
    /// Per-vertex scratch.
    pub vertices: Vec<ProjectedVertex>,
    /// Triangle order scratch (front to back).
    pub order: Vec<u64>,
}

impl CoreBuffers {
    /// Buffers for `scene`, with a 32-bit depth buffer.
    pub fn new(scene: &CoreScene) -> CoreBuffers {
        CoreBuffers::with_depth(scene, DepthBits::Bits32)
    }

    /// Buffers for `scene`, with a depth buffer of `bits`.
    pub fn with_depth(scene: &CoreScene, bits: DepthBits) -> CoreBuffers {
        let n = scene.width * scene.height;
        CoreBuffers {
            colors: vec![Rgb888::new(0, 0, 0); n],
            depth: DepthBuffer::new(bits, n),
            vertices: vec![ProjectedVertex::default(); scene.positions.len()],
            order: vec![0; scene.triangles.len()],
        }
    }
}

/// Renders `scene` through the core into `buf`, triangles front to back, on this thread
/// ([`crate::bench::render_frame`] with one thread).
pub fn render_core(
    scene: &CoreScene,
    options: Options,
    buf: &mut CoreBuffers,
) -> Result<(), SceneError> {
    crate::bench::render_frame(scene, options, buf, 1)
}
