//! The depth test's keys: what a depth buffer entry holds (see [`Depth`]).

use crate::camera::Camera;
use crate::fixmath::{bit_length, div_u64_u32};
use crate::raster::PLANE_FRACTION;
use crate::scene::Position;

/// An entry of a depth buffer: `u32` or `u16`. Larger is nearer and 0 is empty in both
/// formats; a pixel passes where its key is greater than the entry.
///
/// - `u32`: a float-like key of `1/z` (7-bit exponent, 25-bit mantissa): the resolution is
///   relative, 2^-25, at every distance, whatever the scene's depth range.
/// - `u16`: half the RAM. The key is linear in `1/z` across the depth range of the mesh's
///   bounding box ([`crate::Mesh::bounds`]) as the camera sees it, cut into up to 65 535 levels
///   as a 16-bit hardware z-buffer is: at least 32 768, or, for a range less than 2^-15 of its
///   distance deep, one level for each value of the depth plane there. Two surfaces closer in
///   `1/z` than one level may tie, and the one drawn first keeps the pixel. Where the box
///   reaches the near plane (an eye inside it), the range starts at the near plane, and most
///   levels go to the depths just beyond it, as with any linear `1/z` buffer: with the default
///   near plane, 2^-24 of the scene, farther surfaces then tie often (in the floor scene of
///   `tests/tests/bands.rs`, which runs from behind the eye, 103 of 6 144 pixels differ from
///   32-bit depth). For such a scene, raise the near plane ([`crate::Camera::look_at`]) or use
///   `u32` entries.
///
/// Every band of a frame finds the same keys, so bands stay exact in either format; the two
/// formats can differ only at such ties. Sealed: the core's two formats only.
///
/// ```
/// # use fixshade_core::Depth;
/// fn entries<D: Depth>(_: &[D]) {}
/// entries(&[0u16; 240 * 11]); // a band of 11 rows of 240 pixels: 5 280 bytes
/// entries(&[0u32; 240 * 11]); // the same band in 10 560 bytes
/// ```
pub trait Depth: Copy + Ord + private::Key {}
impl Depth for u32 {}
impl Depth for u16 {}

pub(crate) mod private {
    /// How a depth format turns a pixel's depth accumulator into its key (sealed: the core's
    /// formats only).
    pub trait Key {
        /// The empty entry (nothing drawn).
        const EMPTY: Self;
        /// The depth range this format's keys need, for a mesh within `bounds` seen by
        /// `camera` (found once a band: a format that needs none links no code for it).
        fn range(
            camera: &crate::camera::Camera,
            bounds: [crate::scene::Position; 2],
        ) -> super::DepthRange;
        /// The key of a pixel with depth accumulator `acc` (the depth plane times 2^24, below
        /// 2^55 and positive at a drawn pixel) on a triangle whose depth plane is
        /// `2^30 2^p / z`, in a frame of depth range `range`. Monotonic in `acc` for each `p`,
        /// and never `EMPTY`.
        fn key(acc: i64, p: u32, range: &super::DepthRange) -> Self;
    }
}

impl private::Key for u32 {
    const EMPTY: u32 = 0;
    #[inline]
    fn range(_: &Camera, _: [Position; 2]) -> DepthRange {
        DepthRange {
            exp: 0,
            lo: 0,
            shift: 0,
        }
    }
    #[inline]
    fn key(acc: i64, p: u32, _: &DepthRange) -> u32 {
        depth_key(acc, p)
    }
}

impl private::Key for u16 {
    const EMPTY: u16 = 0;
    #[inline]
    fn range(camera: &Camera, bounds: [Position; 2]) -> DepthRange {
        DepthRange::new(camera, bounds)
    }
    /// `1 + (D - lo) >> shift`, at most 65 535, with `D = d / 2^(p - exp) = 2^(30 + exp) / z`
    /// the pixel's depth plane value `d` on the frame's common scale.
    #[inline]
    fn key(acc: i64, p: u32, range: &DepthRange) -> u16 {
        // d is below 2^31 (the accumulator below 2^55) and at most 2^30 plus the planes'
        // rounding at a drawn pixel; a negative rounding is 0.
        let d = (acc >> PLANE_FRACTION).max(0) as u32;
        // p >= exp for every drawn triangle (see `DepthRange`); D then at most about 2^30.
        let d = d >> (p.saturating_sub(range.exp)).min(31);
        // (D - lo) >> shift is at most 65 535 plus rounding: clamped, so nearer stays larger.
        let level = (d.saturating_sub(range.lo) >> range.shift) + 1;
        level.min(u16::MAX as u32) as u16
    }
}

/// The depth-buffer key of a pixel in the `u32` format: monotonic in `1/z` over the whole depth
/// range with 25 significant bits (relative precision 2^-25, like a float), from the depth
/// accumulator `x = d 2^24` (`0 < d <= 2^30` up to rounding, so `x < 2^55`) and the triangle's
/// exponent `p` (`1/z = x / 2^(54 + p)`). Layout: 7-bit exponent `bitlen(x) - p + 31` (in
/// 1..=86) above the 25 bits that follow the leading one. Never 0, the empty pixel's key.
#[inline]
pub(crate) fn depth_key(acc: i64, p: u32) -> u32 {
    // Positive at a drawn pixel; `| 1` keeps it nonzero for the bit count whatever the rounding.
    let x = acc as u64 | 1;
    let (top, lz) = crate::fixmath::leading_word(x); // lz >= 9 at a drawn pixel
    let mantissa = (top >> 6) & ((1 << 25) - 1); // bits 38..63 of x shifted
    let exponent = (63 - lz) + 31 - p; // (0..=54) + 31 - (0..=30): 1..=85
    (exponent << 25) | mantissa
}

/// A frame's depth range for `u16` keys, from the camera depths of the corners of the mesh's
/// bounding box: every drawn point lies in the box and at or beyond the near plane, so its
/// depth `z` (grid units) is in `[z_lo, z_hi]`, with `z_lo` the nearest corner's depth less one
/// unit (the corners' and the clipper's rounding), at least the near plane, and `z_hi` the
/// farthest corner's plus one. `exp` is `floor(log2 z_lo)`: no drawn triangle's exponent `p`
/// (`floor(log2)` of its nearest corner's whole depth) is below it. `lo` is `2^(30 + exp) / z_hi`
/// and `shift` brings `2^(30 + exp) / z_lo - lo` (at most 2^30) within 16 bits.
/// (`pub` in a private module: nameable by the sealed [`private::Key`] alone.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DepthRange {
    exp: u32,
    lo: u32,
    shift: u32,
}

impl DepthRange {
    /// The range of a mesh whose positions lie in the box `bounds` (least and largest
    /// coordinates, within ±2^28), seen by `camera`.
    pub(crate) fn new(camera: &Camera, bounds: [Position; 2]) -> DepthRange {
        // Camera depths are below 2^30 in magnitude (see `Camera::to_camera`), and depth is
        // linear in the point, so the box's nearest and farthest points are corners.
        let (mut z_min, mut z_max) = (i64::MAX, i64::MIN);
        for corner in 0..8 {
            let p = [0, 1, 2].map(|k| bounds[(corner >> k) & 1][k]);
            let z = camera.to_camera(p)[2] as i64;
            z_min = z_min.min(z);
            z_max = z_max.max(z);
        }
        // near >= 1, and every depth below 2^30 + 1.
        let z_lo = (z_min - 1).max(camera.near() as i64).max(1);
        let z_hi = z_max.max(z_lo) + 1;
        // 2^exp <= z_lo, exp <= 30.
        let exp = bit_length(z_lo as u64) - 1;
        // 2^(30 + exp) < 2^61; both depths below 2^31 fit the divisor. lo < hi <= 2^30
        // (z_hi > z_lo >= 2^exp).
        let lo = div_u64_u32(1 << (30 + exp), z_hi as u32) as u32;
        let hi = div_u64_u32(1 << (30 + exp), z_lo as u32) as u32;
        let shift = bit_length((hi - lo) as u64).saturating_sub(16);
        DepthRange { exp, lo, shift }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::private::Key;
    use super::*;
    use crate::DEPTH_ONE;

    /// A camera at the origin looking down +z, near plane 1.
    fn camera() -> Camera {
        Camera::look_at([0, 0, 0], [0, 0, 1 << 20], [0, 1 << 14, 0], 1).unwrap()
    }

    /// The accumulator of a pixel at depth `z` on a triangle of exponent `p`.
    fn acc(z: u64, p: u32) -> i64 {
        (((DEPTH_ONE as u64) << p) / z) as i64 * (1 << PLANE_FRACTION)
    }

    /// `u16` keys over the box's depth range: never empty, strictly nearer-is-larger at one
    /// level's distance in 1/z, spread over most of the 16 bits, and the same for a depth on
    /// any triangle exponent at or above the range's.
    #[test]
    fn u16_keys_cover_the_range_in_order() {
        for (z0, z1) in [
            (1000i32, 1300),
            (5, 1 << 28),
            (1 << 20, (1 << 20) + 7),
            (3, 4),
        ] {
            let range = DepthRange::new(&camera(), [[-9, -9, z0], [9, 9, z1]]);
            let (near, far) = (z0 as u64, z1 as u64);
            let pn = bit_length(near) - 1;
            let k_near = u16::key(acc(near, pn), pn, &range);
            let k_far = u16::key(acc(far, pn), pn, &range);
            assert!(k_far >= 1 && k_near > k_far, "{z0}..{z1}: {k_far} {k_near}");
            if z1 - z0 > 1000 {
                assert!(k_near - k_far > 30_000, "{z0}..{z1}: {k_far} {k_near}");
            }
            // A farther triangle's exponent gives the same key within one level.
            let pf = bit_length(far) - 1;
            let k = u16::key(acc(far, pf), pf, &range);
            assert!(k.abs_diff(k_far) <= 1, "{k} {k_far}");
            // Monotonic along the range.
            let mut last = 0;
            let step = ((far - near) / 997).max(1);
            for z in (0..=(far - near) / step).rev().map(|i| near + i * step) {
                let k = u16::key(acc(z, pn), pn, &range);
                assert!(k >= last && k > 0, "{z}: {k} after {last}");
                last = k;
            }
        }
        // Beyond the range (not drawn) the keys clamp instead of wrapping.
        let range = DepthRange::new(&camera(), [[0, 0, 100], [0, 0, 200]]);
        assert_eq!(u16::key(acc(1, 0), 0, &range), u16::MAX);
        assert_eq!(u16::key(0, 0, &range), 1);
        assert_eq!(u16::key(-5, 6, &range), 1);
    }

    /// `u32` keys ignore the range and are the float-like key.
    #[test]
    fn u32_keys_are_the_float_like_key() {
        let range = DepthRange::new(&camera(), [[0, 0, 100], [0, 0, 200]]);
        for (z, p) in [(150u64, 7u32), (1, 0), (1 << 29, 29)] {
            assert_eq!(u32::key(acc(z, p), p, &range), depth_key(acc(z, p), p));
        }
    }
}
