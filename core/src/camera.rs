//! Stage 2: the look-at camera and the pinhole projection.

use crate::fixmath::{
    div_i128, div_i64_u32, mul_i32_i16, mul_i64_i16, mul_wide, normalize_q30_i64, Divisor,
};
use crate::scene::{Lens, Position, MAX_COORD, MAX_IMAGE_DIM};
use crate::Error;

/// A look-at camera: the eye and the orthonormal basis `r, u, f` in Q1.30.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Camera {
    eye: Position,
    /// Rows `r`, `u`, `f`, each a unit vector in Q1.30.
    basis: [[i32; 3]; 3],
    near: i32,
}

/// The default near-plane distance in grid units: 2^4, that is 2^-24 of the largest coordinate
/// magnitude of a scene that fills its grid. The precision of 32-bit depth keys does not depend
/// on it (each triangle's depth is normalized on its own), so it can be this small; 16-bit keys
/// start their range there when the mesh's bounding box reaches the near plane (see
/// [`crate::Depth`]).
pub const DEFAULT_NEAR: i32 = 1 << 4;

impl Camera {
    /// `f = normalize(target - eye)`, `u = normalize(up - (up.f) f)`, `r = f x u`.
    ///
    /// `eye` must lie within the grid (±`MAX_COORD`); `target` and `up` may be any `i32`
    /// vectors (only their directions from the eye matter). `near` is the near-plane distance in
    /// grid units. Errors: `eye == target`, `up` zero or exactly parallel to the view direction
    /// (tested exactly, in integers; a nearly parallel `up` is valid), `near <= 0`. The axes are
    /// exact for the inputs given, but an `up` within a small angle `a` of the view direction
    /// sets the image's turn only to about `2^-31 / a` radians of `up`'s own rounding; where
    /// that matters, pass `up`'s part across the view direction instead (the same axes), as
    /// the host's conversion does.
    ///
    /// ```
    /// use fixshade_core::Camera;
    /// let cam = Camera::look_at([0, 0, 1000], [0, 0, 0], [0, 1, 0], 1).unwrap();
    /// assert_eq!(cam.to_camera([0, 0, 0]), [0, 0, 1000]);
    /// assert_eq!(cam.to_camera([7, 0, 1000]), [7, 0, 0]);
    /// ```
    pub fn look_at(
        eye: Position,
        target: Position,
        up: [i32; 3],
        near: i32,
    ) -> Result<Camera, Error> {
        if eye.iter().any(|c| c.unsigned_abs() > MAX_COORD as u32) {
            return Err(Error::CoordinateOutOfRange { vertex: usize::MAX });
        }
        if near <= 0 {
            return Err(Error::BadNearPlane);
        }
        let d = [0, 1, 2].map(|k| target[k] as i64 - eye[k] as i64); // |d_k| < 2^32
        let f = normalize_q30_i64(d).ok_or(Error::EyeAtLookAt)?;
        // u is parallel to d x (up x d) = up (d.d) - d (up.d): exact in i128 (|d| < 2^32,
        // |up| <= 2^31: d.d < 2^66, up.d < 2^65, each product < 2^98).
        let d128 = d.map(|c| c as i128);
        let up128 = up.map(|c| c as i128);
        let dd: i128 = d128.iter().map(|c| c * c).sum();
        let ud: i128 = (0..3).map(|k| up128[k] * d128[k]).sum();
        let u_raw: [i128; 3] = [0, 1, 2].map(|k| up128[k] * dd - d128[k] * ud);
        let max = u_raw.iter().map(|c| c.unsigned_abs()).max().unwrap_or(0);
        if max == 0 {
            return Err(Error::UpParallelToView);
        }
        // Bring to below 2^62 before the i64 normalization (keeps 62 significant bits).
        let bits = 128 - max.leading_zeros();
        let sh = bits.saturating_sub(62);
        let u =
            normalize_q30_i64(u_raw.map(|c| (c >> sh) as i64)).ok_or(Error::UpParallelToView)?;
        // r = f x u; both unit in Q1.30, products in Q2.60 (< 2^61), differences < 2^62.
        let cross = |a: [i32; 3], b: [i32; 3]| -> [i64; 3] {
            let m = |i: usize, j: usize| a[i] as i64 * b[j] as i64;
            [m(1, 2) - m(2, 1), m(2, 0) - m(0, 2), m(0, 1) - m(1, 0)]
        };
        let r = normalize_q30_i64(cross(f, u)).ok_or(Error::UpParallelToView)?;
        Ok(Camera {
            eye,
            basis: [r, u, f],
            near,
        })
    }

    /// Camera coordinates of any `i64` point (a light), as a mantissa and an exponent:
    /// `m * 2^e` with the largest component of `m` in [2^29, 2^30) (or `m` zero). The rotation
    /// runs in `i128` (`|p - eye| < 2^62`, basis Q1.30: products below 2^92).
    pub(crate) fn light_in_camera(&self, p: [i64; 3]) -> ([i32; 3], i32) {
        let q = [0, 1, 2].map(|k| p[k] as i128 - self.eye[k] as i128);
        let c = self.basis.map(|row| dot_i128(row, q));
        let m = c.iter().map(|v| v.unsigned_abs()).max().unwrap_or(0);
        if m == 0 {
            return ([0; 3], 0);
        }
        let sh = (128 - m.leading_zeros()) as i32 - 30; // bring the top bit to 2^29
        let v = c.map(|v| top_bits(v, sh));
        // c carries the basis's 2^30: the point is c 2^-30 = v 2^(sh - 30).
        (v, sh - 30)
    }

    /// Rotates a direction (a normal's `I2F14` bits) into camera axes, keeping Q1.14.
    #[inline]
    pub(crate) fn rotate_q14(&self, n: [i16; 3]) -> [i32; 3] {
        self.basis.map(|row| {
            // Basis components at most 2^30: |dot| <= |row| |n| <= 2^30 sqrt(3) 2^15.
            let dot =
                mul_i32_i16(row[0], n[0]) + mul_i32_i16(row[1], n[1]) + mul_i32_i16(row[2], n[2]);
            ((dot + (1 << 29)) >> 30) as i32
        })
    }

    /// The near-plane distance, in grid units.
    pub fn near(&self) -> i32 {
        self.near
    }

    /// The eye position.
    pub fn eye(&self) -> Position {
        self.eye
    }

    /// Camera coordinates of a grid position: `(r.(p-eye), u.(p-eye), f.(p-eye))`, rounded.
    ///
    /// `p` and the eye lie within ±2^28, so `|p - eye| < 2^29.8` and every camera coordinate
    /// fits `i32` (below 2^30); the dot products are below 2^61 in `i64`.
    #[inline]
    pub fn to_camera(&self, p: Position) -> [i32; 3] {
        let q = [0, 1, 2].map(|k| p[k] as i64 - self.eye[k] as i64);
        self.basis.map(|row| {
            // q below 2^29.8 fits i32: three 32 x 32-bit products.
            let dot = mul_wide(row[0], q[0] as i32)
                + mul_wide(row[1], q[1] as i32)
                + mul_wide(row[2], q[2] as i32);
            ((dot + (1 << 29)) >> 30) as i32
        })
    }
}

/// Sub-pixel bits of screen coordinates: positions are in Q.12 pixels (1/4096 pixel), so a
/// pixel centre is misclassified only within 1/8192 pixel of an edge.
pub const SUBPIXEL_BITS: u32 = 12;
/// Half-width of the guard band, in pixels from the image centre: geometry beyond it is clipped
/// in camera space, so every screen coordinate stays below 2^15 pixels (2^27 in Q.12).
pub const GUARD_BAND: i64 = 1 << 14;

/// The pinhole projection onto an image of `width x height` pixels:
/// `px = (focal x / z + W/2) N / W`, `py = (H/2 - focal y / z) M / H`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Projection {
    /// Pixels per unit of `x/z` (`focal * N / W`) in units of `2^-(16 - shift[0])`: Q16.16
    /// where the shift is 0, and always below 2^31.
    kx: i32,
    /// Pixels per unit of `y/z` (`focal * M / H`), in units of `2^-(16 - shift[1])`.
    ky: i32,
    /// Fraction bits `kx` and `ky` give up (0 to [`K_SHIFT_MAX`]) to stay below 2^31: only a
    /// narrow field of view (2^15 pixels per unit of `x/z` or more) has a shift.
    shift: [u32; 2],
    width: u16,
    height: u16,
}

/// The most fraction bits a projection's scale gives up: `focal * pixels / sensor` is below
/// 2^(15 + K_SHIFT_MAX) = 2^19 pixels per unit of `x/z` (a field of view of 0.9 degrees across
/// 8192 pixels, 0.06 across 512). A pixel at depth `z` spans `z / k` grid units: at depth 2^28
/// (a distant object, in a scene that fills its grid) at least 2^9, so the grid's rounding
/// moves it by at most 2^-10 pixel there; its screen positions are rounded to 2^-8 pixel (2^t
/// units of Q.12). The view rays keep their error (`Rays`: 2^-29 a pixel step, whatever the
/// scale).
pub const K_SHIFT_MAX: u32 = 4;

impl Projection {
    /// Checks the lens and the image size (1..=`MAX_IMAGE_DIM` each way).
    pub fn new(lens: &Lens, width: usize, height: usize) -> Result<Projection, Error> {
        if width == 0
            || height == 0
            || width > MAX_IMAGE_DIM as usize
            || height > MAX_IMAGE_DIM as usize
        {
            return Err(Error::BadImageSize { width, height });
        }
        let (f, sw, sh) = (
            lens.focal.to_bits() as u64,
            lens.sensor_width.to_bits() as u64,
            lens.sensor_height.to_bits() as u64,
        );
        if f == 0 || sw == 0 || sh == 0 {
            return Err(Error::BadLens);
        }
        // f < 2^32, pixels <= 2^13: (f * pixels) << 16 < 2^61.
        let scale = |pixels: usize, sensor: u64| -> Result<(i32, u32), Error> {
            // k in Q16.16. Below 1/16 pixel per unit of x/z the per-pixel ray (Q.28, see
            // `Rays`) could overflow; above 2^19, see `K_SHIFT_MAX`.
            let k = ((f * pixels as u64) << 16) / sensor;
            if !(1 << 12..1 << (31 + K_SHIFT_MAX)).contains(&k) {
                return Err(Error::BadLens);
            }
            // t in 0..=K_SHIFT_MAX; the scale floored from the exact quotient, as k is: below
            // 2^31.
            let t = crate::fixmath::bit_length(k).saturating_sub(31);
            Ok(((((f * pixels as u64) << (16 - t)) / sensor) as i32, t))
        };
        let (kx, tx) = scale(width, sw)?;
        let (ky, ty) = scale(height, sh)?;
        Ok(Projection {
            kx,
            ky,
            shift: [tx, ty],
            width: width as u16,
            height: height as u16,
        })
    }

    /// Image width in pixels.
    pub fn width(&self) -> usize {
        self.width as usize
    }
    /// Image height in pixels.
    pub fn height(&self) -> usize {
        self.height as usize
    }

    /// The six clip-plane functions of a camera-space point, each `>= 0` inside: near
    /// (`z - near`), then the guard band left, right, top, bottom (`G z ± k x`, in units of
    /// 2^-(16 - t) pixels). Every value is below 2^62 in magnitude (`k` and the guard below
    /// 2^31, coordinates below 2^30).
    #[inline]
    pub(crate) fn plane_values(&self, c: [i32; 3], near: i32) -> [i64; 5] {
        let z = c[2] as i64;
        // G z in Q16 pixels, below 2^60; in the units of a narrow lens's scales, shifted
        // exactly (gz is a multiple of 2^30). Every other lens skips the shifts: on a 32-bit
        // target a 64-bit shift by a variable amount is several instructions, once a vertex.
        let gz = (GUARD_BAND << 16) * z;
        let (gx, gy) = if self.shift == [0, 0] {
            (gz, gz)
        } else {
            (gz >> self.shift[0], gz >> self.shift[1])
        };

        // k below 2^31 fits i32: 32 x 32-bit products.
        let (kx, ky) = (mul_wide(self.kx, c[0]), mul_wide(self.ky, c[1]));
        [z - near as i64, gx + kx, gx - kx, gy - ky, gy + ky]
    }

    /// [`Projection::plane_values`] of a Q.16 point (`|c| < 2^46`), in `i128` (below 2^82).
    /// For the clipper only: out of line (its 128-bit products, inline at each use, were
    /// half a kilobyte of Thumb code apiece).
    #[inline(never)]
    pub(crate) fn plane_values_q16(&self, c: [i64; 3], near: i32) -> [i128; 5] {
        let (x, y, z) = (c[0] as i128, c[1] as i128, c[2] as i128);
        let gz = ((GUARD_BAND as i128) << 16) * z;
        // k in Q16.16 (below 2^35), so the planes are `plane_values`' times 2^t: the same signs
        // and, per plane, the same ratios, which is all the clipper takes from them.
        let [kx, ky] = [(self.kx, self.shift[0]), (self.ky, self.shift[1])]
            .map(|(k, t)| ((k as i64) << t) as i128);
        [
            z - ((near as i128) << 16),
            gz + kx * x,
            gz - kx * x,
            gz - ky * y,
            gz + ky * y,
        ]
    }

    /// Outcode: bit `k` set when plane `k` is violated.
    #[inline]
    pub(crate) fn outcode(&self, c: [i32; 3], near: i32) -> u8 {
        let v = self.plane_values(c, near);
        let mut code = 0;
        for (k, value) in v.iter().enumerate() {
            if *value < 0 {
                code |= 1 << k;
            }
        }
        code
    }

    /// Screen position in Q.12 pixels of a camera-space point inside all clip planes
    /// (`z >= near > 0` and within the guard band, so `|k x / z| <= 2^14` pixels), given its
    /// depth as a divisor `z_div`.
    #[inline]
    pub(crate) fn project(&self, c: [i32; 3], z_div: &Divisor) -> [i32; 2] {
        let z = c[2] as i64;
        // k x / z in Q.12 = (k x) / (z << 4) (k in Q16.16): k x < 2^61, z << 4 < 2^34. Rounded
        // to nearest, halves away from zero: (|k x| + 8 z) / (16 z), divided by 16 first
        // (floor(n / (16 z)) = floor(floor(n / 16) / z)) so the divisor z is below 2^32. A
        // narrow lens's stored scale is `k 2^-t`: its quotient, rounded so, is shifted back,
        // on a grid of 2^t units of Q.12 (at most 1/256 pixel; inside the guard band the
        // result is below 2^26 either way).
        const _: () = assert!(16 - SUBPIXEL_BITS == 4);
        let r = |a: i64, t: u32| {
            let q = z_div.divide((a.unsigned_abs() + 8 * z as u64) >> 4) as i64;
            let m = a >> 63; // the sign without a branch: 0 or -1
            (((q ^ m) - m) as i32) << t // below 2^26 in magnitude
        };
        // k below 2^31 fits i32: 32 x 32-bit products.
        let (sx, sy) = (
            r(mul_wide(self.kx, c[0]), self.shift[0]),
            r(mul_wide(self.ky, c[1]), self.shift[1]),
        );
        let cx = (self.width as i32) << (SUBPIXEL_BITS - 1);
        let cy = (self.height as i32) << (SUBPIXEL_BITS - 1);
        // |s| <= 2^26 and the centre below 2^24: the sums fit i32.
        [cx + sx, cy - sy]
    }
}

/// Fraction bits of a pixel's view ray `(x/z, y/z)`.
pub(crate) const RAY_FRACTION: u32 = 28;

/// The view rays `(x/z, y/z)` of every pixel centre, in Q.28: `origin + (i, -j) step` at pixel
/// `(i, j)`, linear in the pixel so no pixel divides. `origin` is the ray of pixel (0, 0),
/// divided once per frame; `step` is `2^44 / k` per axis, rounded, so a ray is within
/// `|i| / 2` (or `|j| / 2`) units of 2^-28 of the exact division: below 2^-14 within the guard
/// band (2^15 pixels) and 2^-16 on an image of at most 8192 pixels. Pixels lie within the guard
/// band and `k >= 2^-4` pixels per unit, so each component is below 2^19 (2^47 in Q.28).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rays {
    origin: [i64; 2],
    step: [i64; 2],
}

impl Rays {
    /// The ray through the centre of pixel `(i, j)` of the image.
    #[inline]
    pub(crate) fn at(&self, i: isize, j: isize) -> [i64; 2] {
        // A pixel of the image: 0 <= i, j < MAX_IMAGE_DIM = 8192 fit i16 (one 16-bit factor
        // costs a Cortex-M0 two fewer products than a 32-bit one).
        const _: () = assert!(MAX_IMAGE_DIM as i32 <= i16::MAX as i32);
        [
            self.origin[0] + mul_i64_i16(self.step[0], i as i16),
            self.origin[1] - mul_i64_i16(self.step[1], j as i16),
        ]
    }

    /// The ray through screen point `p` (Q.12 pixels, within the guard band): `step` is at
    /// most 2^32 and `p` less half a pixel below 2^27 in magnitude, so each product is below
    /// 2^59. At a pixel centre it is [`Rays::at`]'s ray.
    #[cfg(feature = "facet")]
    #[inline]
    pub(crate) fn at_subpixel(&self, p: [i32; 2]) -> [i64; 2] {
        let half = 1i64 << (SUBPIXEL_BITS - 1);
        let along = |step: i64, x: i32| (step * (x as i64 - half) + half) >> SUBPIXEL_BITS;
        [
            self.origin[0] + along(self.step[0], p[0]),
            self.origin[1] - along(self.step[1], p[1]),
        ]
    }

    /// The change of the ray's x component from one pixel to the next.
    #[inline]
    pub(crate) fn step_x(&self) -> i64 {
        self.step[0]
    }
}

impl Projection {
    /// The view rays of this image (see [`Rays`]).
    pub(crate) fn rays(&self) -> Rays {
        let one = 1i64 << SUBPIXEL_BITS;
        let dx = one / 2 - ((self.width as i64) << (SUBPIXEL_BITS - 1));
        let dy = ((self.height as i64) << (SUBPIXEL_BITS - 1)) - one / 2;
        // (dx / 2^12) / (k 2^-t / 2^(16 - t)) in Q.28 = dx 2^(32 - t) / (k 2^-t); |dx| < 2^25.
        let sh = |t: u32| RAY_FRACTION + 16 - SUBPIXEL_BITS - t;
        let step = |k: i64, t: u32| div_i64_u32((1i64 << (44 - t)) + k / 2, k as u32);
        let [tx, ty] = self.shift;
        Rays {
            origin: [
                div_i64_u32(dx << sh(tx), self.kx as u32),
                div_i64_u32(dy << sh(ty), self.ky as u32),
            ],
            step: [step(self.kx as i64, tx), step(self.ky as i64, ty)],
        }
    }
}

impl Projection {
    /// [`Projection::project`] of a Q.16 point inside every clip plane (`z >= near`), in `i128`.
    /// For clipped polygons only: out of line.
    #[inline(never)]
    pub(crate) fn project_q16(&self, c: [i64; 3]) -> [i32; 2] {
        // Q16 position times Q16.16 k over (Q16 z << 4): Q.12 pixels.
        let den = (c[2] as i128) << (16 - SUBPIXEL_BITS); // < 2^50
        let r = |a: i128| {
            if a >= 0 {
                div_i128(a + den / 2, den)
            } else {
                -div_i128(-a + den / 2, den)
            }
        };
        // The stored `k 2^-t`, its quotient shifted back as `project` does, so that a corner
        // of a clipped polygon lands where the unclipped triangles sharing it put it. Within
        // the guard band the result is below 2^26.
        let sx = (r(self.kx as i128 * c[0] as i128) as i64) << self.shift[0];
        let sy = (r(self.ky as i128 * c[1] as i128) as i64) << self.shift[1];
        let cx = (self.width as i64) << (SUBPIXEL_BITS - 1);
        let cy = (self.height as i64) << (SUBPIXEL_BITS - 1);
        [(cx + sx) as i32, (cy - sy) as i32]
    }
}

/// `v 2^-sh` as an `i32` (`|v| < 2^94`, `sh` its bit length minus 31 at most, so the result
/// fits), out of line for the same reason as [`dot_i128`].
#[inline(never)]
fn top_bits(v: i128, sh: i32) -> i32 {
    if sh >= 0 {
        (v >> sh) as i32
    } else {
        (v << -sh) as i32
    }
}

/// `row . q` in `i128` (a basis row, Q1.30, and `|q| < 2^62`: below 2^94), out of line: the
/// three rows' 128-bit products written inline were 1.6 KB of Thumb code for once-a-frame work.
#[inline(never)]
fn dot_i128(row: [i32; 3], q: [i128; 3]) -> i128 {
    row[0] as i128 * q[0] + row[1] as i128 * q[1] + row[2] as i128 * q[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::U16F16;

    #[test]
    fn look_at_axes() {
        let cam = Camera::look_at([0, 0, 1000], [0, 0, 0], [0, 1, 0], 1).unwrap();
        assert_eq!(
            cam.basis,
            [[1 << 30, 0, 0], [0, 1 << 30, 0], [0, 0, -(1 << 30)]]
        );
        assert_eq!(cam.to_camera([0, 50, 0]), [0, 50, 1000]);
        // Seen from -z, world +x is on the camera's left.
        let cam = Camera::look_at([0, 0, -1000], [0, 0, 0], [0, 1, 0], 1).unwrap();
        assert_eq!(cam.to_camera([10, 0, 0]), [-10, 0, 1000]);
    }

    #[test]
    fn up_is_orthogonalized() {
        // Up tilted toward the view direction still gives u perpendicular to f.
        let cam = Camera::look_at([0, 0, 1000], [0, 0, 0], [0, 1, 5], 1).unwrap();
        assert_eq!(cam.basis[1], [0, 1 << 30, 0]);
    }

    #[test]
    fn camera_errors() {
        assert_eq!(
            Camera::look_at([1, 2, 3], [1, 2, 3], [0, 1, 0], 1),
            Err(Error::EyeAtLookAt)
        );
        assert_eq!(
            Camera::look_at([0, 0, 10], [0, 0, 0], [0, 0, 7], 1),
            Err(Error::UpParallelToView)
        );
        assert_eq!(
            Camera::look_at([0, 0, 10], [0, 0, 0], [0, 0, 0], 1),
            Err(Error::UpParallelToView)
        );
        assert_eq!(
            Camera::look_at([0, 0, 10], [0, 0, 0], [0, 1, 0], 0),
            Err(Error::BadNearPlane)
        );
        // Nearly parallel is valid: 1 part in 2^30.
        let cam = Camera::look_at([0, 0, 1 << 28], [0, 0, 0], [1, 0, 1 << 30], 1).unwrap();
        assert_eq!(cam.basis[1], [1 << 30, 0, 0]);
    }

    #[test]
    fn projection_maps_sensor_to_pixels() {
        let lens = Lens {
            focal: U16F16::from_num(1),
            sensor_width: U16F16::from_num(2),
            sensor_height: U16F16::from_num(2),
        };
        let p = Projection::new(&lens, 100, 50).unwrap();
        // Centre of the image.
        const ONE: i32 = 1 << SUBPIXEL_BITS;
        assert_eq!(
            p.project([0, 0, 10], &Divisor::new(10).unwrap()),
            [50 * ONE, 25 * ONE]
        );
        // x/z = 1 reaches the right sensor edge: px = (1 + 1) * 100 / 2 = 100.
        assert_eq!(
            p.project([10, 0, 10], &Divisor::new(10).unwrap()),
            [100 * ONE, 25 * ONE]
        );
        // y/z = 1 reaches the top edge: py = 0.
        assert_eq!(
            p.project([0, 10, 10], &Divisor::new(10).unwrap()),
            [50 * ONE, 0]
        );
        assert!(Projection::new(&lens, 0, 5).is_err());
        assert!(Projection::new(&lens, 8193, 5).is_err());
        let bad = Lens {
            focal: U16F16::ZERO,
            ..lens
        };
        assert_eq!(Projection::new(&bad, 10, 10), Err(Error::BadLens));
    }

    /// Lenses from the widest to the narrowest accepted (1/16 to 2^19 pixels per unit of
    /// `x/z`, a scale that gives up `t` fraction bits above 2^15): points inside the guard
    /// band project to within one unit of Q.12 of the exact position (`2^(t-1) + 1`, on a
    /// grid of 2^t units) and exactly where the clipper's projection puts them, points beyond
    /// it are outside, and the pixels' view rays lie within `|i| / 2 + 2` units of Q.28 of the
    /// exact `x/z`. One beyond either end is refused.
    #[test]
    fn every_lens_projects_and_casts_rays_exactly() {
        let mut next = crate::fixmath::xorshift(0x9e37_79b9_7f4a_7c15);
        let mut shifted = 0;
        for _ in 0..4000 {
            let width = 1 + (next() % 8192) as usize;
            // log2 k uniform in [-4, 19), from a focal length and a sensor width.
            let log_k = -4.0 + 23.0 * (next() % 1_000_000) as f64 / 1e6;
            let sensor = 2f64.powf(-6.0 + 8.0 * (next() % 1000) as f64 / 1000.0);
            let focal = 2f64.powf(log_k) * sensor / width as f64;
            if !(2f64.powi(-16)..65535.0).contains(&focal) {
                continue;
            }
            let lens = Lens {
                focal: U16F16::from_num(focal),
                sensor_width: U16F16::from_num(sensor),
                sensor_height: U16F16::from_num(sensor),
            };
            let k = lens.focal.to_num::<f64>() * width as f64 / lens.sensor_width.to_num::<f64>();
            // A square image, so that the rows' scale is the columns'.
            let Ok(p) = Projection::new(&lens, width, width) else {
                // Only past an end (the rounded focal length can cross it).
                assert!(!(0.0626..524_287.0).contains(&k), "k {k} refused");
                continue;
            };
            // A shifted scale keeps 30 bits or more.
            assert!(p.kx > 0 && p.shift[0] <= K_SHIFT_MAX);
            assert!(p.shift[0] == 0 || p.kx >= 1 << 30);
            shifted += (p.shift[0] > 0) as u32;
            // The scale as kept: floored to 2^-(16 - t).
            let k = p.kx as f64 * 2f64.powi(p.shift[0] as i32 - 16);
            // A point inside the guard band, at any depth.
            let z = 16 + (next() % (1 << 30)) as i64;
            let px = ((next() % (1 << 15)) as f64 - 16384.0) * 0.999; // pixels from the centre
            let x = (px / k * z as f64).round() as i64;
            if x.unsigned_abs() >= 1 << 30 {
                continue;
            }
            let c = [x as i32, 0, z as i32];
            assert_eq!(p.outcode(c, 16) & 0b0110, 0, "k {k}, x {x}, z {z}");
            // And one beyond the guard band, on the same side, is outside it.
            let beyond = (16400.0 / k * z as f64).ceil().copysign(px);
            if beyond.abs() < (1u64 << 30) as f64 {
                let c = [beyond as i32, 0, z as i32];
                assert_ne!(p.outcode(c, 16) & 0b0110, 0, "k {k}, x {beyond}, z {z}");
            }
            let screen = p.project(c, &Divisor::new(z as u32).unwrap());
            // The clipper's projection of the same point agrees exactly (a corner shared by a
            // clipped polygon and an unclipped triangle).
            assert_eq!(p.project_q16(c.map(|v| (v as i64) << 16)), screen);
            let got = screen[0] as f64;
            let want = (width as f64 / 2.0 + k * x as f64 / z as f64) * 4096.0;
            // A narrow lens projects onto a grid of 2^t units of Q.12.
            let slack = 1.0 + ((1 << p.shift[0]) / 2) as f64;
            assert!((got - want).abs() <= slack, "k {k}: {got} against {want}");
            // The view ray of the first and the last pixel.
            let rays = p.rays();
            for i in [0, width - 1] {
                let got = rays.at(i as isize, 0)[0] as f64;
                let want = (i as f64 + 0.5 - width as f64 / 2.0) / k * 2f64.powi(28);
                let slack = i as f64 / 2.0 + 2.0 + want.abs() * 1e-9;
                assert!(
                    (got - want).abs() <= slack,
                    "k {k}, pixel {i}: {got} against {want}"
                );
            }
        }
        assert!(shifted > 300, "only {shifted} narrow lenses");
        let lens = |focal: f64| Lens {
            focal: U16F16::from_num(focal),
            sensor_width: U16F16::from_num(1),
            sensor_height: U16F16::from_num(1),
        };
        // 2^19 and 2^-4 pixels per unit of x/z, just outside.
        assert_eq!(Projection::new(&lens(64.0), 8192, 1), Err(Error::BadLens));
        assert!(Projection::new(&lens(63.99), 8192, 1).is_ok());
        assert_eq!(
            Projection::new(&lens(1.0 / 256.0), 15, 1),
            Err(Error::BadLens)
        );
    }
}
