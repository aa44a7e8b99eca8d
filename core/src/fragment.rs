//! Stage 6: the fragment stage. Turns the interpolated accumulators of a pixel that passed the
//! depth test into its colour.
//!
//! Plane layout (see `render`): `[d, a * d / 2^s, ...]`, where `d` is the depth plane (the
//! perspective weight, in Q.24) and `a` each attribute (in whole units), or `a * 2^14` for an
//! affine attribute. The normal is only normalized, so its weight cancels; colours and Gouraud
//! intensities are divided by `d / 2^s` (or 2^14).

use crate::camera::RAY_FRACTION;
use crate::fixmath::{
    mul_shr_high, mul_wide, normalize_q15_steps, normalize_q15_wide, quotient_q16,
    quotient_q16_narrow, shr_i64,
};
use crate::light::{to_u8, LightModel};
use crate::raster::{Acc, PLANE_FRACTION};
use crate::render::Scale;
use crate::scene::Precision;

/// The perspective division: `a = (a d / 2^s) / (d / 2^s)` for the attribute planes `ks`, from
/// the depth accumulator (Q.24, so the weight keeps its fraction) and the attribute values
/// (units of `2^-g`, at most 2^30 plus the planes' rounding; see `Scale`). The depth
/// accumulator `D` is normalized to `x = D / 2^e` in [2^29, 2^30) and inverted to 17 bits, by
/// one 32-bit division of its top 16 bits (a single instruction on a Cortex-M3) where it is
/// that large (every pixel of the course scene), else exactly: `r ~= 2^46 / x`. Then
/// `a = v r / 2^(e + 22 + g - s)` for each value `v`, a product below 2^48. The shift is in
/// [5, 55]: `e >= 0`, `s <= 17`, `g <= 24`, and the pixel's depth value is below `2^(s + 15)`
/// (its triangle's largest corner's is below `2^(s + 14)`, see `render`), so `D < 2^(s + 39)`
/// and `e <= s + 9`. Relative error below 2^-15 beyond the planes' own rounding (measured
/// 2.3e-5 in the tests' sweep). Negative results clamp to 0.
///
/// With `WORDS` (Gouraud, whose intensities most pixels divide), the steps are in 32-bit words
/// on a 32-bit target: `x / 2^14` as the top 16 bits of `D`'s leading word (no 64-bit shift by
/// a variable amount) and each quotient by [`quotient_q16_narrow`], 2.5 % of a Cortex-M3
/// Gouraud frame at 240 x 240. Phong's colours, which few pixels divide (80 of 18 528 on the
/// course scene), keep the 64-bit steps: the word steps' code costs its per-pixel loop
/// registers (0.4 % of the frame on a Cortex-M3, 0.6 % on the host). The same quotient either
/// way (`quotient_q16_narrow` is tested against the 64-bit product).
#[inline]
fn divide<const N: usize, const M: usize, const WORDS: bool>(
    acc: &Acc<N>,
    ks: [usize; M],
    scale: Scale,
) -> [u32; M] {
    // The exponent e and the reciprocal r of x = d / 2^e, which is in [2^29, 2^30) where d is
    // at least 2^29: there r = floor((2^32 - 1) / floor(x / 2^14)), in (2^16, 2^17] and within
    // 2^-15 + 2^-16 of 2^46 / x. Otherwise (e = 0, x = d in [1, 2^29): a pixel 2^25 times
    // farther than its triangle's nearest corner, or more) r = 2^46 / d exactly, clamped to 32
    // bits, where d < 2^14 (a depth plane value below 2^-10).
    let d = acc.depth.max(1) as u64; // below 2^55
    let exact = || crate::fixmath::div_u64_u32(1 << 46, d as u32).min(u32::MAX as u64) as u32;
    let (e, r) = if WORDS {
        // d's leading word and its shift lz: d's bit length is 64 - lz, so e = 34 - lz where
        // lz <= 34, and x / 2^14 is the word's top 16 bits.
        let (word, lz) = crate::fixmath::leading_word(d);
        if lz <= 34 {
            (34 - lz, crate::fixmath::reciprocal_half_word(word >> 16))
        } else {
            (0, exact())
        }
    } else {
        let e = crate::fixmath::bit_length(d).saturating_sub(30);
        let x = d >> e;
        if x >= 1 << 29 {
            (e, crate::fixmath::reciprocal_half_word((x >> 14) as u32))
        } else {
            (0, exact())
        }
    };
    let sh = e + scale.value_shift;
    ks.map(|k| {
        // (v / 2^g) 2^s / (D / 2^24) = v (2^(46 + e) / D) / 2^(e + 22 + g - s); v r below 2^48
        // (2^63 where x < 2^29), and the quotient, clamped to 2^16 (no attribute is larger),
        // fits u32.
        let v = acc.values[k].max(0) as u32;
        if WORDS && cfg!(target_pointer_width = "32") {
            quotient_q16_narrow(v, r, sh)
        } else {
            quotient_q16(v, r, sh)
        }
    })
}

/// Attributes `ks` of a pixel: divided by the weight, or (affine) by 2^14, rounded.
#[inline]
fn attributes<const N: usize, const M: usize, const WORDS: bool>(
    acc: &Acc<N>,
    ks: [usize; M],
    scale: Scale,
) -> [u32; M] {
    if scale.affine {
        // Below 2^31 (see `divide`): the sum fits u32.
        ks.map(|k| (acc.values[k].max(0) as u32 + (1 << 13)) >> 14)
    } else {
        divide::<N, M, WORDS>(acc, ks, scale)
    }
}

/// Gouraud: the interpolated intensity (Q16 per channel) to 8 bits.
#[inline]
pub(crate) fn gouraud(acc: &Acc<4>, scale: Scale) -> [u8; 3] {
    attributes::<4, 3, true>(acc, [1, 2, 3], scale).map(|i| to_u8(i.min(1 << 16)))
}

/// Phong: the light formula at the pixel from the interpolated normal in camera axes (planes
/// 1..4) and colour (4..7), and the pixel's point rebuilt from its view ray `(X, Y)` (Q.28) and
/// its depth: the point is `z (X, Y, 1)`, so the direction to the eye is `-(X, Y, 1)`, and the
/// direction to a light, divided by `z > 0`, is `light / z - (X, Y, 1)`, with
/// `1/z = d / 2^(30 + exp)` from the depth plane `d`. No division, and exact where a triangle is
/// huge next to its distance from the eye or a light.
///
/// At the default precision the direction to the eye is found at the pixel; at the fast ones
/// it is `span_view`, found once for the span (see [`span_view`]). With `FACET` (the facet
/// precision, a copy of the span loop of its own), a triangle whose corners see the light and
/// the eye within a small angle takes one direction to each, `facet`, for all its pixels (see
/// `FacetDirections`). Always inlined, as `Phong::shade` is.
#[inline(always)]
pub(crate) fn phong<const FACET: bool>(
    acc: &Acc<7>,
    ray: [i64; 2],
    span_view: &core::cell::Cell<[i32; 3]>,
    #[cfg(feature = "facet")] facet: &core::cell::Cell<Option<[[i32; 3]; 2]>>,
    scale: Scale,
    model: &LightModel,
    precision: Precision,
) -> [u8; 3] {
    // The reciprocal root interpolated at the default and facet precisions, the nearest piece's
    // at the fast ones.
    let interpolated = !precision.is_fast();
    let unit = |v: [i32; 3]| normalize_q15_steps(v, interpolated).unwrap_or([0; 3]);
    let unit_wide = |v: [i64; 3]| normalize_q15_wide(v, interpolated).unwrap_or([0; 3]);
    let n = unit([acc.values[1], acc.values[2], acc.values[3]]);
    let color = attributes::<7, 3, false>(acc, [4, 5, 6], scale).map(|c| c.min(u16::MAX as u32));
    #[cfg(feature = "facet")]
    if let (true, Some([l, v])) = (FACET, facet.get()) {
        // The triangle's directions (see `FacetDirections`).
        return model.intensity_with(n, true, v, color, |_| l).map(to_u8);
    }
    // Only the specular term needs the direction to the eye.
    let v = if !model.has_specular() {
        [0; 3]
    } else if interpolated {
        unit_wide(view_vector(ray))
    } else {
        span_view.get()
    };
    // d = 2^30 2^exp / z, at most 2^30 (plus rounding) and positive at a drawn pixel: below
    // 2^31 (the planes' error bound), so it fits i32.
    let d = ((acc.depth >> PLANE_FRACTION) as i32).max(1);
    let exp = scale.depth_exp;
    let to_light = |light: &crate::light::FrameLight| unit_wide(light_vector(light, d, exp, ray));
    model.intensity_with(n, true, v, color, to_light).map(to_u8)
}

/// The direction to the eye from the point on view ray `(X, Y)` (Q.28): `-(X, Y, 1)`.
#[inline]
pub(crate) fn view_vector(ray: [i64; 2]) -> [i64; 3] {
    [-ray[0], -ray[1], -(1 << RAY_FRACTION)]
}

/// The direction to `light` from the point on view ray `(X, Y)` (Q.28, below 2^48 in
/// magnitude) whose depth plane value is `d` (`2^30 2^exp / z`, in [1, 2^31), `exp` in
/// [0, 30]), divided by `z > 0`: `light / z - (X, Y, 1)`, components below 2^62.
#[inline]
pub(crate) fn light_vector(
    light: &crate::light::FrameLight,
    d: i32,
    exp: u32,
    ray: [i64; 2],
) -> [i64; 3] {
    const ONE: i64 = 1 << RAY_FRACTION;
    // light / z in Q.28 is cam d 2^(cam_exp - 2 - exp); cam d is below 2^61. sh is in
    // [-62, 30]: cam_exp is in [-30, 32] (`Camera::light_in_camera`: a light at least a grid
    // unit from the eye has a rotated component of at least 2^29, so a bit length of at
    // least 30, and every one is below 2^92; a light at the eye has 0) and exp in [0, 30]
    // (the nearest corner's z is below 2^31), so every shift below is under 64.
    let sh = light.cam_exp - 2 - exp as i32;
    let ld = || light.cam.map(|c| mul_wide(c, d));
    if sh >= 0 {
        let ld = ld();
        // The light term dominates: scale the ray down instead (|.| < 2^61).
        let s = sh as u32;
        [
            ld[0] - shr_i64(ray[0], s),
            ld[1] - shr_i64(ray[1], s),
            ld[2] - shr_i64(ONE, s),
        ]
    } else if sh <= -31 && cfg!(target_pointer_width = "32") {
        // floor(cam d / 2^s) for s = -sh >= 31 (every pixel of the course scene: s = 31)
        // from the product's high word, with no 64-bit shift (|cam| < 2^30): on 32-bit
        // targets, where a 64-bit shift by a variable amount is a dozen instructions.
        let s = (-sh) as u32;
        let high = |c: i32| mul_shr_high(c, d, s);
        [
            high(light.cam[0]) - ray[0],
            high(light.cam[1]) - ray[1],
            high(light.cam[2]) - ONE,
        ]
    } else {
        // s in 1..=62: below 31 on 32-bit targets (one shift instruction on 64-bit ones).
        let (ld, s) = (ld(), (-sh) as u32);
        [
            shr_i64(ld[0], s) - ray[0],
            shr_i64(ld[1], s) - ray[1],
            shr_i64(ld[2], s) - ONE,
        ]
    }
}

/// Phong's directions once a triangle, at the facet precision (see [`crate::Precision::Facet`]).
#[cfg(feature = "facet")]
pub(crate) struct FacetDirections<'c> {
    light: crate::light::FrameLight,
    rays: crate::camera::Rays,
    /// The least cosine (Q2.30) between two corners' directions for a triangle to take one of
    /// each: `1 - 2^-13 / m^2`, `m` the least power of two at least the specular exponent (1
    /// without specular light), so corners within an angle of about `2^-6 / m` (0.9 degrees for
    /// `m = 1`); from `m = 2^9`, only corners whose unit vectors agree to their rounding.
    least_cosine: i64,
    /// Where a triangle's directions go for its pixels (the fragment's), or `None` for a
    /// triangle whose pixels find them.
    cell: &'c core::cell::Cell<Option<[[i32; 3]; 2]>>,
}

#[cfg(feature = "facet")]
impl<'c> FacetDirections<'c> {
    /// At the facet precision with exactly one light, the directions of `model`'s light and of
    /// the eye for an image of view rays `rays`, kept in `cell`; else `None`.
    pub(crate) fn new(
        model: &LightModel,
        precision: Precision,
        rays: crate::camera::Rays,
        cell: &'c core::cell::Cell<Option<[[i32; 3]; 2]>>,
    ) -> Option<FacetDirections<'c>> {
        let [light] = model.lights.as_slice() else {
            return None;
        };
        if precision != Precision::Facet {
            return None;
        }
        let n = if model.has_specular() {
            model.exponent_ceil().max(1)
        } else {
            1
        };
        // log2(m): 0 for n = 1, else the bit length of n - 1 (at most 32).
        let log_m = 32 - crate::fixmath::leading_zeros_u32(n - 1);
        Some(FacetDirections {
            light: *light,
            rays,
            least_cosine: (1 << 30) - ((1i64 << 17) >> (2 * log_m).min(18)),
            cell,
        })
    }

    /// The unit directions to the light and to the eye at corner `c`, from its screen position
    /// and reciprocal depth as a pixel there finds them (zero where the light is at the corner).
    /// Out of line: one copy serves the three corners.
    #[inline(never)]
    fn corner(&self, c: &crate::vertex::Corner) -> [[i32; 3]; 2] {
        let unit = |v| normalize_q15_wide(v, true).unwrap_or([0; 3]);
        let ray = self.rays.at_subpixel(c.screen);
        // inv_z = 2^(30 + z_exp) / z, in (2^29, 2^30], with z_exp at most 30: a depth plane
        // value at the corner on its own scale.
        let d = c.inv_z as i32;
        [
            unit(light_vector(&self.light, d, c.z_exp as u32, ray)),
            unit(view_vector(ray)),
        ]
    }

    /// Whether the triangle about to be filled, of unclipped corners `pv` (`None` for a clipped
    /// one), takes one direction to the light and one to the eye for all its pixels, into the
    /// cell: where every two corners' cosines are at least the least cosine, the mean of the
    /// corners' (each component within half a unit of 2^-15 of it); else `None`. Every pixel's own
    /// direction lies within about the corners' widest angle of the mean, so a cosine is off by
    /// about as much, and the specular term `(R.V)^n`, whose slope is at most `n`, by at most
    /// about `2^-6` of full light. Out of line: the triangle walk stays small.
    #[inline(never)]
    pub(crate) fn triangle(&self, pv: Option<&[&crate::vertex::Corner; 3]>) {
        self.cell.set(pv.and_then(|pv| self.mean(pv)));
    }

    /// The corners' mean directions where every two lie within the least cosine.
    fn mean(&self, pv: &[&crate::vertex::Corner; 3]) -> Option<[[i32; 3]; 2]> {
        let dirs = pv.map(|c| self.corner(c));
        for m in 0..2 {
            for (a, b) in [(0, 1), (1, 2), (2, 0)] {
                if crate::light::dot(dirs[a][m], dirs[b][m]) < self.least_cosine {
                    return None;
                }
            }
        }
        // Each component at most 2^15 in magnitude: the sum at most 3 2^15, and its third,
        // rounded to nearest (the division truncates toward zero), at most 2^15 again.
        let mean = |m: usize| {
            [0, 1, 2].map(|c| {
                let sum = dirs[0][m][c] + dirs[1][m][c] + dirs[2][m][c];
                (sum + sum.signum()) / 3
            })
        };
        Some([mean(0), mean(1)])
    }
}

/// The unit direction to the eye at a span's first pixel, for the fast precisions: its view
/// ray `(X, Y)` (Q.28) as `-(X, Y, 1)` (`|X|, |Y| < 2^48` in the guard band), normalized from
/// the table's nearest piece. Out of line: the per-pixel loop keeps its own copy for the
/// default precision.
#[inline(never)]
pub(crate) fn span_view(ray: [i64; 2]) -> [i32; 3] {
    normalize_q15_wide(view_vector(ray), false).unwrap_or([0; 3])
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// The facet precision's least cosine for each specular exponent, and no directions for
    /// another precision or for other than one light.
    #[cfg(feature = "facet")]
    #[test]
    fn facet_least_cosine_follows_the_exponent() {
        let (model, rays, _, _) = facet_setup(1.0);
        let cell = core::cell::Cell::new(None);
        let least = |n: f32| {
            let (model, ..) = facet_setup(n);
            FacetDirections::new(&model, Precision::Facet, rays, &cell)
                .unwrap()
                .least_cosine
        };
        let one = 1i64 << 30;
        assert_eq!(least(1.0), one - (1 << 17));
        assert_eq!(least(0.5), one - (1 << 17)); // rounded up to 1
        assert_eq!(least(2.0), one - (1 << 15));
        assert_eq!(least(2.5), one - (1 << 13)); // rounded up to 3: m = 4
        assert_eq!(least(4.0), one - (1 << 13));
        assert_eq!(least(256.0), one - 2);
        assert_eq!(least(257.0), one);
        assert_eq!(least(65535.0), one);
        for precision in [Precision::Default, Precision::Fast, Precision::Affine] {
            assert!(FacetDirections::new(&model, precision, rays, &cell).is_none());
        }
        let lights = [crate::scene::Light {
            position: [0, 500, 0],
            intensity: [fixed::types::U16F16::ONE; 3],
        }; 2];
        let two = LightModel::new(
            &model_material(1.0),
            &lights,
            crate::scene::Components::ALL,
            &facet_camera(),
        );
        assert!(FacetDirections::new(&two, Precision::Facet, rays, &cell).is_none());
    }

    /// A small triangle takes the mean of its corners' directions, each component within two
    /// units of 2^-15 of the mean of the exact (f64) unit directions (the corners' rounding,
    /// 1.66 units at most, and the mean's half unit); a large one, or a clipped
    /// one, takes none (its pixels find theirs).
    #[cfg(feature = "facet")]
    #[test]
    fn facet_directions_are_the_corners_mean() {
        let (model, rays, camera, projection) = facet_setup(1.0);
        let cell = core::cell::Cell::new(Some([[7; 3]; 2]));
        let facet = FacetDirections::new(&model, Precision::Facet, rays, &cell).unwrap();
        let corners =
            |p: [[i32; 3]; 3]| p.map(|p| crate::vertex::project_vertex(&camera, &projection, p));
        // Camera axes: x, y, and 1000 - z (the eye at z = 1000 looking down -z).
        let unit = |v: [f64; 3]| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|c| c / l)
        };
        for (p, small) in [
            ([[0, 0, 0], [3, 0, 0], [0, 3, 0]], true),
            ([[-40, 30, 10], [-37, 31, 10], [-39, 33, 12]], true),
            ([[0, 0, 0], [400, 0, 0], [0, 400, 0]], false),
            ([[0, 0, 0], [30, 0, 0], [0, 0, 300]], false),
        ] {
            let c = corners(p);
            facet.triangle(Some(&[&c[0], &c[1], &c[2]]));
            let got = cell.get();
            assert_eq!(got.is_some(), small, "{p:?}");
            let Some([l, v]) = got else { continue };
            let exact = |k: usize| {
                let q = p[k].map(|c| c as f64);
                let l = unit([0.0 - q[0], 500.0 - q[1], -(0.0 - q[2])]);
                let v = unit([-q[0], -q[1], -(1000.0 - q[2])]);
                [l, v]
            };
            for (m, got) in [l, v].iter().enumerate() {
                for c in 0..3 {
                    let want = (0..3).map(|k| exact(k)[m][c]).sum::<f64>() / 3.0;
                    let err = (got[c] as f64 / 32768.0 - want).abs() * 32768.0;
                    assert!(err <= 2.0, "{p:?} {m} {c}: {got:?} against {want}");
                }
            }
        }
        facet.triangle(None);
        assert_eq!(cell.get(), None);
    }

    #[cfg(feature = "facet")]
    fn model_material(n: f32) -> crate::scene::Material {
        use fixed::types::U16F16;
        crate::scene::Material {
            ka: U16F16::from_num(0.1),
            kd: U16F16::from_num(0.8),
            ks: U16F16::ONE,
            n: U16F16::from_num(n),
            ambient: [U16F16::from_num(0.2); 3],
        }
    }

    #[cfg(feature = "facet")]
    fn facet_camera() -> crate::camera::Camera {
        crate::camera::Camera::look_at([0, 0, 1000], [0, 0, 0], [0, 1, 0], 1).unwrap()
    }

    /// One light at (0, 500, 0), specular exponent `n`, the eye at (0, 0, 1000), a 64 x 64 image.
    #[cfg(feature = "facet")]
    fn facet_setup(
        n: f32,
    ) -> (
        LightModel,
        crate::camera::Rays,
        crate::camera::Camera,
        crate::camera::Projection,
    ) {
        use fixed::types::U16F16;
        let camera = facet_camera();
        let light = crate::scene::Light {
            position: [0, 500, 0],
            intensity: [U16F16::ONE; 3],
        };
        let model = LightModel::new(
            &model_material(n),
            &[light],
            crate::scene::Components::ALL,
            &camera,
        );
        let lens = crate::scene::Lens {
            focal: U16F16::ONE,
            sensor_width: U16F16::from_num(0.5),
            sensor_height: U16F16::from_num(0.5),
        };
        let projection = crate::camera::Projection::new(&lens, 64, 64).unwrap();
        (model, projection.rays(), camera, projection)
    }

    /// The reciprocal-based perspective division against f64, over weights across their whole
    /// range (depth accumulators from 2^24 to 2^54, every weight shift) and attributes up to
    /// 2^16. Where the weight is small (a far corner at a large depth ratio) the attribute
    /// plane's own rounding dominates, so the bound is relative to the weight's bits.
    #[test]
    fn divide_sweep_worst_error() {
        let mut worst = 0.0f64;
        let mut next = crate::fixmath::xorshift(0x2545_f491_4f6c_dd1du64);
        for _ in 0..200_000 {
            // As the renderer does: the triangle's largest depth plane value d_max sets the
            // shift (d_max / 2^s below 2^14), and a pixel's d lies anywhere below d_max.
            let d_max = (next() % (1 << 30)) as i64 + 1;
            let s = crate::fixmath::bit_length(d_max as u64).saturating_sub(14);
            let d = (next() as i64).rem_euclid(d_max) + 1;
            let a = (next() % (1 << 16)) as i64 + 1;
            // The attribute plane's value, round(a d / 2^s), in whole units.
            let aw = ((a * d + ((1 << s) >> 1)) >> s) as i32;
            let acc = Acc {
                depth: d << PLANE_FRACTION,
                values: [0, aw],
            };
            let scale = Scale {
                depth_exp: 0,
                value_shift: 22 - s,
                affine: false,
            };
            let got = divide::<2, 1, false>(&acc, [1], scale)[0] as f64;
            let want = a as f64;
            // The plane holds round(a d / 2^s): an error of 1/2 in it is 2^s / (2 d) in a.
            let plane = (1u64 << s) as f64 / (2.0 * d as f64);
            let err = ((got - want).abs() - 1.0 - plane).max(0.0) / want;
            worst = worst.max(err);
        }
        std::println!("divide worst relative error beyond rounding {worst:e}");
        assert!(worst < 2f64.powi(-15), "worst {worst:e}");
    }

    /// Gouraud's division in words gives Phong's quotients, for depth accumulators of every bit
    /// length (1 to 55: both sides of 2^29, where the exact reciprocal takes over) at and
    /// between powers of two, any attribute value and every shift the planes give.
    #[test]
    fn division_in_words_is_the_same_quotient() {
        let mut next = crate::fixmath::xorshift(0x9e37_79b9_7f4a_7c15u64);
        for bits in 1..=55u32 {
            for _ in 0..2_000 {
                let low = (1i64 << (bits - 1)) - 1;
                let depth = match next() % 4 {
                    0 => 1 << (bits - 1),
                    1 => (1 << (bits - 1)) + low,
                    _ => (1 << (bits - 1)) + (next() as i64 & low),
                };
                let values = [0, next() as i32, (next() % (1 << 30)) as i32];
                let acc = Acc { depth, values };
                // The shift e + value_shift is at most 55 (see `divide`), e = bits - 30.
                let most = 46.min(55 - bits.saturating_sub(30)) as u64;
                let scale = Scale {
                    depth_exp: 0,
                    value_shift: (next() % (most + 1)) as u32,
                    affine: false,
                };
                assert_eq!(
                    divide::<3, 2, true>(&acc, [1, 2], scale),
                    divide::<3, 2, false>(&acc, [1, 2], scale),
                    "{depth} {values:?} {scale:?}"
                );
            }
        }
    }
}
