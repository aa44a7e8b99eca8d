//! Stage 6: the fragment stage. Turns the interpolated accumulators of a pixel that passed the
//! depth test into its colour.
//!
//! Plane layout (see `render`): `[d, w, attributes * w...]`, where `d` is the depth plane and
//! `w` the triangle's perspective weight (below 2^15). Directions (normal, to-eye, to-light)
//! are only normalized, so their `w` factor cancels; colours and Gouraud intensities are
//! divided by `w`.

use crate::fixmath::normalize_q15;
use crate::light::{to_u8, LightModel};
use crate::raster::PLANE_FRACTION;
use crate::scene::MAX_LIGHTS;

/// The value of plane `k` at this pixel. Each plane's true value is below 2^31 in magnitude at
/// every drawn pixel (see `raster`), so the conversion is exact.
#[inline]
pub(crate) fn value(acc: &[i64], k: usize) -> i32 {
    (acc[k] >> PLANE_FRACTION) as i32
}

/// `2^32 / w` for the perspective division (`w >= 1` enforced; `w < 2^15`).
#[inline]
fn reciprocal(acc: &[i64]) -> u64 {
    let w = value(acc, 1).max(1) as u64;
    (1u64 << 32) / w
}

/// `a * w` divided by `w`, rounded (`|a w| < 2^31`, `r <= 2^32`: the product is below 2^63).
#[inline]
fn divide(aw: i32, r: u64) -> u32 {
    ((aw.max(0) as u64 * r + (1 << 31)) >> 32) as u32
}

/// Gouraud: the interpolated intensity (Q16 per channel) to 8 bits.
#[inline]
pub(crate) fn gouraud(acc: &[i64; 5]) -> [u8; 3] {
    let r = reciprocal(acc);
    [2, 3, 4].map(|k| to_u8(divide(value(acc, k), r).min(1 << 16)))
}

/// Phong: the light formula at the pixel from the interpolated normal (planes 2..5), colour
/// (5..8), direction to the eye (8..11) and directions to the lights (11.., three each).
#[inline]
pub(crate) fn phong<const N: usize>(acc: &[i64; N], model: &LightModel) -> [u8; 3] {
    let vec3 = |k: usize| [value(acc, k), value(acc, k + 1), value(acc, k + 2)];
    let unit = |k: usize| normalize_q15(vec3(k)).unwrap_or([0; 3]);
    let r = reciprocal(acc);
    let color = [5, 6, 7].map(|k| divide(value(acc, k), r).min(u16::MAX as u32));
    let mut l = [[0; 3]; MAX_LIGHTS];
    let lights = (N - 11) / 3;
    for (i, dst) in l.iter_mut().enumerate().take(lights) {
        *dst = unit(11 + 3 * i);
    }
    model
        .intensity(unit(2), unit(8), &l[..lights], color)
        .map(to_u8)
}
