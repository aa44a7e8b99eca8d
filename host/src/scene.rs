//! The scene as loaded from a file, in plain floats: what every loader produces and what both
//! renderers start from.

use std::fmt;

/// A scene in scene units (f64 as read; the reference renderer works in f32).
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Vertex colours (linear, 1.0 is full).
    pub colors: Vec<[f64; 3]>,
    /// Triangles, as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Camera position.
    pub eye: [f64; 3],
    /// Point the camera looks at.
    pub lookat: [f64; 3],
    /// Up direction.
    pub up: [f64; 3],
    /// Focal length (sensor units).
    pub focal: f64,
    /// Sensor width and height (sensor units).
    pub sensor: [f64; 2],
    /// Image width (columns) and height (rows), pixels.
    pub image: [usize; 2],
    /// Ambient, diffuse, specular coefficients.
    pub ka: f64,
    /// Diffuse coefficient.
    pub kd: f64,
    /// Specular coefficient.
    pub ks: f64,
    /// Phong exponent, in [0, 65535] (the core keeps it to 2^-16).
    pub n: f64,
    /// Ambient intensity per channel.
    pub ambient: [f64; 3],
    /// Point lights: position and intensity per channel.
    pub lights: Vec<LightDesc>,
    /// Background colour (1.0 is full).
    pub background: [f64; 3],
}

/// A point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightDesc {
    /// Position in scene units.
    pub position: [f64; 3],
    /// Intensity per channel.
    pub intensity: [f64; 3],
}

/// Largest image width or height accepted (the core's limit), checked before any allocation.
pub const MAX_IMAGE_DIM: usize = fixshade_core::MAX_IMAGE_DIM as usize;

/// Most vertices in one scene (indices are `u32`; per-vertex scratch is 40 bytes a vertex).
pub const MAX_VERTICES: usize = 1 << 24;
/// Most triangles in one scene.
pub const MAX_TRIANGLES: usize = 1 << 24;

/// A problem with a scene, named for the user.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError(pub String);

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SceneError {}

/// Shorthand for building a [`SceneError`].
pub fn err<T>(msg: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError(msg.into()))
}

impl SceneDesc {
    /// Checks what every renderer needs: finite numbers, sizes, indices, lens, camera, ranges.
    /// Loaders call it; the message names the offending field.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.positions.len() > MAX_VERTICES || self.triangles.len() > MAX_TRIANGLES {
            return err(format!(
                "mesh of {} vertices and {} triangles is too large: at most {MAX_VERTICES} of each",
                self.positions.len(),
                self.triangles.len()
            ));
        }
        if self.colors.len() != self.positions.len() {
            return err(format!(
                "{} vertices but {} vertex colours",
                self.positions.len(),
                self.colors.len()
            ));
        }
        for (i, p) in self.positions.iter().enumerate() {
            finite3(p, &format!("vertex {i}"))?;
        }
        for (i, c) in self.colors.iter().enumerate() {
            finite3(c, &format!("colour of vertex {i}"))?;
            if c.iter().any(|&v| !(0.0..16.0).contains(&v)) {
                return err(format!(
                    "colour of vertex {i} is {c:?}: channels must lie in [0, 16)"
                ));
            }
        }
        let nv = self.positions.len();
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= nv) {
                return err(format!(
                    "triangle {t} names vertex {i}, but there are {nv} vertices"
                ));
            }
        }
        finite3(&self.eye, "camera eye")?;
        finite3(&self.lookat, "camera lookat")?;
        finite3(&self.up, "camera up")?;
        if self.eye == self.lookat {
            return err("camera eye and lookat coincide");
        }
        if self.camera_axes().is_none() {
            return err(
                "camera up is zero or parallel to the view direction (within 2^-40 radians)",
            );
        }
        for (name, v) in [
            ("focal length", self.focal),
            ("sensor width", self.sensor[0]),
            ("sensor height", self.sensor[1]),
        ] {
            if !v.is_finite() || v <= 0.0 {
                return err(format!("{name} must be a positive number (got {v})"));
            }
        }
        let [w, h] = self.image;
        if w == 0 || h == 0 || w > MAX_IMAGE_DIM || h > MAX_IMAGE_DIM {
            return err(format!(
                "image size {w}x{h}: each side must be 1..={MAX_IMAGE_DIM} pixels"
            ));
        }
        for (name, v) in [("ka", self.ka), ("kd", self.kd), ("ks", self.ks)] {
            coefficient(v, name)?;
        }
        if !(0.0..=65535.0).contains(&self.n) {
            return err(format!(
                "Phong exponent n must lie in [0, 65535] (got {})",
                self.n
            ));
        }
        for (k, v) in self.ambient.iter().enumerate() {
            coefficient(*v, &format!("ambient intensity Ia[{k}]"))?;
        }
        if self.lights.len() > fixshade_core::MAX_LIGHTS {
            return err(format!(
                "{} lights: at most {} are supported",
                self.lights.len(),
                fixshade_core::MAX_LIGHTS
            ));
        }
        for (i, l) in self.lights.iter().enumerate() {
            finite3(&l.position, &format!("light {i} position"))?;
            for (k, v) in l.intensity.iter().enumerate() {
                coefficient(*v, &format!("light {i} intensity[{k}]"))?;
            }
        }
        finite3(&self.background, "background colour")?;
        let reach = self.reach_from(self.drawn_centre());
        if !reach.is_finite() {
            return err(
                "the drawn vertices and the eye lie too far apart: their distance overflows f64",
            );
        }
        if reach > 0.0 && reach < MIN_REACH {
            return err(format!(
                "the scene is too small: its drawn vertices and eye lie within {reach:e} units of \
                 their centre, and at least {MIN_REACH:e} (2^-960) is needed"
            ));
        }
        Ok(())
    }
}

/// The least extent of a scene (its drawn vertices and eye from their centre) that both
/// renderers take: the core's grid exponent (at most 1000, so that `2^e` stays finite) still
/// gives it 2^28 steps, with room to spare, and the reference's scale factor stays finite.
const MIN_REACH: f64 = f64::from_bits((1023 - 960) << 52); // 2^-960

/// Light `l` from `origin` times `scale`, moved along its direction from `origin` to `limit`
/// (largest coordinate) when farther: seen from a point within `r` of `origin` its direction
/// then changes by at most about `r / limit` radians. Works in halves, so that nothing
/// overflows for any finite `l` and `origin`; below the limit the result is `(l - origin)
/// scale` exactly.
pub fn light_offset(l: [f64; 3], origin: [f64; 3], scale: f64, limit: f64) -> [f64; 3] {
    let half = [0, 1, 2].map(|k| l[k] / 2.0 - origin[k] / 2.0);
    let m = half.iter().fold(0.0f64, |a, c| a.max(c.abs()));
    if m * 2.0 * scale > limit {
        half.map(|c| c * (limit / m))
    } else {
        half.map(|c| c * 2.0 * scale)
    }
}

fn finite3(v: &[f64; 3], what: &str) -> Result<(), SceneError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        err(format!("{what} is not finite: {v:?}"))
    }
}

fn coefficient(v: f64, what: &str) -> Result<(), SceneError> {
    if v.is_finite() && (0.0..65536.0).contains(&v) {
        Ok(())
    } else {
        err(format!("{what} must be a number in [0, 65536) (got {v})"))
    }
}

/// Below this sine of the angle between `up` and the view direction the camera is refused:
/// `up`'s part across the view, found in f64 to about 2^-52, would then set the image's turn
/// to worse than 2^-12 radians (rounding noise, for inputs meant to be parallel).
const MIN_UP_SINE: f64 = 1.0 / (1u64 << 40) as f64;

/// Where both renderers start from: the camera's axes and the drawn mesh's place, in f64.
impl SceneDesc {
    /// The camera's unit axes `[r, u, f]` by the contract (rule 1), in f64: `f` along
    /// `lookat - eye`, `u` the part of `up` across `f`, `r = f x u`. `None` when `eye` and
    /// `lookat` coincide or `up` is within 2^-40 radians of the view axis (or zero). Each
    /// renderer starts from these: in f32, `up - (up.f) f` loses what separates `up` from `f`
    /// to cancellation (at 1e-5 radians apart, a turn of the image by 6e-3 radians).
    pub fn camera_axes(&self) -> Option<[[f64; 3]; 3]> {
        // Halves: the difference of two finite coordinates stays finite.
        let f = unit([0, 1, 2].map(|k| self.lookat[k] / 2.0 - self.eye[k] / 2.0))?;
        let up = unit(self.up)?;
        let along = dot(up, f);
        let across = [0, 1, 2].map(|k| up[k] - along * f[k]);
        if dot(across, across).sqrt() < MIN_UP_SINE {
            return None;
        }
        let u = unit(across)?;
        let r = [
            f[1] * u[2] - f[2] * u[1],
            f[2] * u[0] - f[0] * u[2],
            f[0] * u[1] - f[1] * u[0],
        ];
        Some([r, u, f])
    }

    /// The centre of the box around the vertices that triangles use (the origin with no
    /// triangles). Renderers put their origin there, so that a mesh far from the scene's
    /// origin keeps its precision; a vertex no triangle uses sets nothing.
    pub fn drawn_centre(&self) -> [f64; 3] {
        match self.drawn_box() {
            Some((lo, hi)) => [0, 1, 2].map(|k| lo[k] / 2.0 + hi[k] / 2.0),
            None => [0.0; 3],
        }
    }

    /// The largest distance along an axis from `origin` to a vertex a triangle uses or to the
    /// eye: what a grid centred at `origin` must reach.
    pub fn reach_from(&self, origin: [f64; 3]) -> f64 {
        let (lo, hi) = self.drawn_box().unwrap_or((self.eye, self.eye));
        (0..3)
            .flat_map(|k| [lo[k], hi[k], self.eye[k]].map(|c| (c - origin[k]).abs()))
            .fold(0.0, f64::max)
    }

    /// The box `(lo, hi)` around the vertices that triangles use; `None` with no triangles.
    fn drawn_box(&self) -> Option<([f64; 3], [f64; 3])> {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &i in self.triangles.iter().flatten() {
            let Some(p) = self.positions.get(i as usize) else {
                continue;
            };
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo[0] <= hi[0]).then_some((lo, hi))
    }
}

/// `a.b`.
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a` over its length, divided by its largest component first so that no square overflows;
/// `None` for a zero or non-finite vector.
fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let m = a[0].abs().max(a[1].abs()).max(a[2].abs());
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let a = a.map(|c| c / m);
    let l = dot(a, a).sqrt();
    Some(a.map(|c| c / l))
}
