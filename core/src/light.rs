//! The light formula (contract rule 7), shared by the vertex stage (Gouraud) and the fragment
//! stage (Phong).
//!
//! Formats: unit vectors Q1.15 (`i32`); dot products Q2.30 (`i64`); coefficients and
//! intensities Q16.16 (`u64`); the result Q16 in [0, 65536] (65536 is 1.0). Every term is
//! nonnegative, so sums and products saturate on purpose: a saturated term means `I >= 1`, and
//! the final clamp to 1 makes the saturated result exact.

use crate::camera::Camera;
use crate::fixmath::{mul_u32_wide, mul_wide, pow_frac_q30, powi_q30};
use crate::scene::{Components, Light, Material, MAX_LIGHTS};
use heapless::Vec;

/// Q16 value of 1.0 for intensities.
pub(crate) const ONE_Q16: u64 = 1 << 16;

/// One light as the frame uses it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameLight {
    /// Grid position.
    pub position: [i64; 3],
    /// `Il` per channel, Q16.16.
    pub intensity: [u64; 3],
    /// Position in camera axes relative to the eye: `cam * 2^cam_exp` grid units, the largest
    /// component of `cam` in [2^29, 2^30) (or all zero: a light at the eye).
    pub cam: [i32; 3],
    /// Exponent of `cam`.
    pub cam_exp: i32,
}

/// The material and lights with the unselected components zeroed.
#[derive(Clone, Debug)]
pub(crate) struct LightModel {
    /// `ka * Ia` per channel, Q16, clamped to 1.
    ambient: [u64; 3],
    kd: u64,
    ks: u64,
    /// The exponent's whole part (at most 65535).
    n: u32,
    /// The exponent's fraction, in units of 2^-16 (below 2^16; 0 for a whole exponent).
    n_frac: u32,
    pub lights: Vec<FrameLight, MAX_LIGHTS>,
}

impl LightModel {
    pub fn new(
        material: &Material,
        lights: &[Light],
        components: Components,
        camera: &Camera,
    ) -> LightModel {
        let ka = material.ka.to_bits() as u64;
        let ambient = if components.contains(Components::AMBIENT) {
            // Q16.16 x Q16.16 = Q32.32 (< 2^64); to Q16 and clamp to 1.
            material
                .ambient
                .map(|ia| ((ka * ia.to_bits() as u64) >> 16).min(ONE_Q16))
        } else {
            [0; 3]
        };
        let kd = if components.contains(Components::DIFFUSE) {
            material.kd.to_bits() as u64
        } else {
            0
        };
        let ks = if components.contains(Components::SPECULAR) {
            material.ks.to_bits() as u64
        } else {
            0
        };
        let mut v = Vec::new();
        for l in lights.iter().take(MAX_LIGHTS) {
            // Capacity is MAX_LIGHTS and at most that many are taken: push cannot fail.
            let (cam, cam_exp) = camera.light_in_camera(l.position);
            let _ = v.push(FrameLight {
                position: l.position,
                intensity: l.intensity.map(|c| c.to_bits() as u64),
                cam,
                cam_exp,
            });
        }
        LightModel {
            ambient,
            kd,
            ks,
            n: material.n.to_bits() >> 16,
            n_frac: material.n.to_bits() & 0xffff,
            lights: v,
        }
    }

    /// `x^n` for `x` in Q1.30 (in [0, 2^30]): the whole part by [`powi_q30`], times the
    /// fraction's power ([`pow_frac_q30`], out of line and cold) where there is one. Q1.30, at
    /// most 2^30.
    #[inline]
    fn power(&self, x: u32) -> u32 {
        let whole = powi_q30(x, self.n);
        if self.n_frac == 0 {
            whole
        } else {
            // Both at most 2^30: the product below 2^61, the result at most 2^30.
            (mul_u32_wide(whole, pow_frac_q30(x, self.n_frac)) >> 30) as u32
        }
    }

    /// The specular exponent rounded up to a whole number.
    #[cfg(feature = "facet")]
    #[inline]
    pub fn exponent_ceil(&self) -> u32 {
        self.n + (self.n_frac != 0) as u32
    }

    /// Whether the specular term is drawn (and the direction to the eye needed).
    #[inline]
    pub fn has_specular(&self) -> bool {
        self.ks > 0
    }

    /// [`LightModel::intensity_with`] from the lights' directions given in order (a light with
    /// none given gets none).
    #[cfg(test)]
    pub fn intensity(&self, n: [i32; 3], v: [i32; 3], l: &[[i32; 3]], color: [u32; 3]) -> [u32; 3] {
        let mut next = l.iter();
        self.intensity_with(n, false, v, color, |_| {
            next.next().copied().unwrap_or([0; 3])
        })
    }

    /// `I` per channel in Q16, clamped to [0, 1], at a point with unit normal `n`, unit
    /// direction `v` to the eye and colour `color` (`U4F12` bits), with `to_light(light)` the unit
    /// direction to each light, made as the sum reaches it (no array of them to fill first). A
    /// zero `n` or a zero direction (a light at the point) gives no diffuse or specular light
    /// from that light; a zero `v` gives no specular light. `unit_normal` says that `n` is a
    /// unit vector from `normalize_q15` (or zero), as the Phong fragment's is: its cosines then
    /// take 32-bit arithmetic on 32-bit targets. Always inlined (one copy per caller's
    /// `to_light`), as the Phong fragment is.
    #[inline(always)]
    pub fn intensity_with(
        &self,
        n: [i32; 3],
        unit_normal: bool,
        v: [i32; 3],
        color: [u32; 3],
        mut to_light: impl FnMut(&FrameLight) -> [i32; 3],
    ) -> [u32; 3] {
        // Q16 per channel, clamped to SUM_MAX: with a colour of at least 2^-12 (one unit of
        // U4F12), a sum of 2^28 already lights the pixel fully, and a zero colour lights
        // nothing, so the clamp changes no result and every sum fits 32 bits.
        const SUM_MAX: u32 = 1 << 28;
        let mut sum = [0u32; 3];

        // Cosines clamp to [-1, 1] (Q2.30): it keeps a caller's non-unit normals (I2F14 allows
        // up to 2 per component) from overflowing below. `v` and each `l` are unit vectors (or
        // zero) from `normalize_q15`, as the Phong fragment's normal is (`unit_normal`): their
        // cosines with each other are not clamped here (N.L is below, where it scales the
        // diffuse term): a unit vector's rounding (a length up to 1 + 2^-13) takes one at most
        // 2^18 past 1 (2^-12 of it), which the bounds below allow, and which is within that
        // rounding's own error (the course scene's pixels are the same; Cortex-M3 Phong 1.1 %
        // fewer instructions, the host's 1.8 %). On 32-bit targets such a dot product takes
        // 32-bit arithmetic, `dot_small` (its components are at most 2^15): the same value. A
        // normal not known to be a unit vector is tested for components of at most 2^15 on
        // ARMv6-M alone, whose 64-bit products take four 16-bit ones (3 % fewer instructions
        // there; on a Cortex-M3 the test costs more than it saves), and its cosines are clamped
        // in 32 bits. Elsewhere, on a 32-bit target, the 64-bit dot product is clamped from its
        // value divided by 4 in 32 bits (`clamp_cosine`): `n` is an `I2F14` normal in Q1.15
        // (components below 2^16 in magnitude), so every dot product here is below 2^33.
        let small = (unit_normal && cfg!(target_pointer_width = "32"))
            || (cfg!(armv6m) && n.iter().all(|c| c.unsigned_abs() <= 1 << 15));
        let cos = |a: [i32; 3], b: [i32; 3], small: bool| {
            if small {
                let d = dot_small(a, b);
                if unit_normal {
                    d as i64
                } else {
                    d.clamp(-(1 << 30), 1 << 30) as i64
                }
            } else if cfg!(target_pointer_width = "32") {
                clamp_cosine(dot(a, b))
            } else if unit_normal {
                dot(a, b)
            } else {
                dot(a, b).clamp(-(1 << 30), 1 << 30)
            }
        };
        let nv = cos(n, v, small);
        for light in self.lights.iter() {
            let l = to_light(light);
            let nl = cos(n, l, small);
            if nl <= 0 {
                continue;
            }
            // Every factor below fits 32 bits and is typed so: one multiply each on a Cortex-M3.
            // N.L is at most 1 (Q2.30), clamped here for unit vectors (whose cosines may pass 1
            // by up to 2^18, see above).
            let nl = if unit_normal {
                (nl as u32).min(1 << 30)
            } else {
                nl as u32
            };
            let mut t = mul_u32_wide(self.kd as u32, nl); // kd < 2^32: below 2^62
            if self.ks > 0 {
                // R.V = 2 (N.L)(N.V) - L.V, Q2.30: the product is below 2^61 + 2^49.
                let rv = (mul_wide(nl as i32, nv as i32) >> 29) - cos(l, v, true);
                let rv = rv.clamp(0, 1 << 30) as u32;
                let spec = self.power(rv);
                t += mul_u32_wide(self.ks as u32, spec); // two terms below 2^62
            }
            let t = t >> 30; // Q16, below 2^33: t_hi 2^32 + t_lo
            let (t_lo, t_hi) = (t as u32, t >> 32 != 0);
            for (s, il) in sum.iter_mut().zip(light.intensity) {
                // Il t (Il < 2^32) as min(Il t, 2^64 - 1): the low product plus Il 2^32 for
                // t's top bit.
                let term = if cfg!(armv6m) && !t_hi && il <= 1 << 16 {
                    term_narrow(il as u32, t_lo).min(SUM_MAX)
                } else {
                    let p = mul_u32_wide(il as u32, t_lo).saturating_add(if t_hi {
                        il << 32
                    } else {
                        0
                    });
                    (p >> 16).min(SUM_MAX as u64) as u32
                };
                *s = (*s + term).min(SUM_MAX); // below 2^29 before the clamp
            }
        }
        let mut out = [0u32; 3];
        for k in 0..3 {
            // C (Q12, below 2^16) x sum (Q16, at most 2^28) >> 12 = Q16, below 2^32.
            let lit = if cfg!(armv6m) {
                lit_narrow(color[k], sum[k])
            } else {
                (mul_u32_wide(color[k], sum[k]) >> 12) as u32
            };
            out[k] = (self.ambient[k] as u32 + lit.min(ONE_Q16 as u32)).min(ONE_Q16 as u32);
        }
        out
    }
}

/// `x.clamp(-2^30, 2^30)` for `|x| < 2^33` (a dot product of two vectors with components up
/// to 2^16 and 2^15: an `I2F14` normal and a unit vector), from `x / 4` in 32 bits: two word
/// compares, where a 64-bit clamp takes about 20 instructions on a Cortex-M3 (its Gouraud frame
/// 0.8 % fewer). `q = floor(x / 4)` fits i32, and `-2^28 <= q < 2^28` is `-2^30 <= x < 2^30`,
/// where `x` itself fits i32.
#[inline]
pub(crate) fn clamp_cosine(x: i64) -> i64 {
    let q = (x >> 2) as i32;
    if q >= 1 << 28 {
        1 << 30
    } else if q < -(1 << 28) {
        -(1 << 30)
    } else {
        x as i32 as i64
    }
}

/// Dot product of two Q1.15 vectors in Q2.30.
#[inline]
pub(crate) fn dot(a: [i32; 3], b: [i32; 3]) -> i64 {
    mul_wide(a[0], b[0]) + mul_wide(a[1], b[1]) + mul_wide(a[2], b[2])
}

/// [`dot`] in 32-bit arithmetic, for `a` with components of at most 2^15 in magnitude and `b`
/// a unit vector from `normalize_q15` (components at most 2^15, length within 2^-13 of 1) or
/// zero: each product is at most 2^30, and the sum at most `|a| |b| <= sqrt(3) 2^30 (1 + 2^-13)`,
/// below 2^31, so wrapping partial sums give the exact value (one 32-bit multiply each, where a
/// Cortex-M0 has no 64-bit product).
#[inline]
pub(crate) fn dot_small(a: [i32; 3], b: [i32; 3]) -> i32 {
    a[0].wrapping_mul(b[0])
        .wrapping_add(a[1].wrapping_mul(b[1]))
        .wrapping_add(a[2].wrapping_mul(b[2]))
}

/// `(il t) >> 16` for a light intensity `il <= 2^16` (at most 1.0, U16F16 bits) and any `t`,
/// with no 64-bit product (ARMv6-M): `t` itself at 1.0, else `il (t >> 16)` (below 2^32) plus
/// `(il (t mod 2^16)) >> 16` (below 2^16), exactly, the sum below 2^32.
#[inline]
pub(crate) fn term_narrow(il: u32, t: u32) -> u32 {
    if il == 1 << 16 {
        t
    } else {
        il * (t >> 16) + ((il * (t & 0xffff)) >> 16)
    }
}

/// `(c s) >> 12` for `c < 2^16` and `s <= 2^28` (a colour times its light sum, see
/// [`LightModel::intensity_with`]) from two 16 x 16-bit products, where a 64-bit product takes
/// four (ARMv6-M): with `s = sh 2^16 + sl`, `(c s) >> 12 = ((c sl) >> 12) + ((c sh) << 4)`
/// exactly, `c sl` below 2^32, `c sh` below 2^28, and the sum below 2^32.
#[inline]
pub(crate) fn lit_narrow(c: u32, s: u32) -> u32 {
    ((c * (s & 0xffff)) >> 12) + ((c * (s >> 16)) << 4)
}

/// The 8-bit value `round(255 I)` of a Q16 intensity in [0, 65536].
#[inline]
pub(crate) fn to_u8(i: u32) -> u8 {
    ((i * 255 + (1 << 15)) >> 16) as u8
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use fixed::types::U16F16;

    fn material(ka: f32, kd: f32, ks: f32, n: f32, ia: f32) -> Material {
        Material {
            ka: U16F16::from_num(ka),
            kd: U16F16::from_num(kd),
            ks: U16F16::from_num(ks),
            n: U16F16::from_num(n),
            ambient: [U16F16::from_num(ia); 3],
        }
    }

    fn light(il: f32) -> Light {
        Light {
            position: [0, 0, 0],
            intensity: [U16F16::from_num(il); 3],
        }
    }

    fn cam() -> Camera {
        Camera::look_at([0, 0, 100], [0, 0, 0], [0, 1, 0], 1).unwrap()
    }

    const S: i32 = 1 << 15;
    const HALF: [u32; 3] = [2048; 3]; // colour 0.5

    #[test]
    fn hand_computed_pixel() {
        // N = z, L at 60 degrees from N in the x-z plane, V = N: N.L = 0.5, R.V = 0.5.
        let m = material(0.1, 0.8, 1.0, 1.0, 0.2);
        let model = LightModel::new(&m, &[light(1.0)], Components::ALL, &cam());
        let n = [0, 0, S];
        let l = [(S as f64 * 0.75f64.sqrt()).round() as i32, 0, S / 2];
        let i = model.intensity(n, n, &[l], HALF);
        // 0.02 + 0.5 * (0.8 * 0.5 + 1.0 * 0.5) = 0.47; 255 * 0.47 = 119.85 -> 120
        let want = 0.1 * 0.2 + 0.5 * (0.8 * 0.5 + 0.5);
        for c in i {
            assert!((c as f64 / 65536.0 - want).abs() < 1e-4, "{c}");
            assert_eq!(to_u8(c), 120);
        }
        // Each component alone.
        let amb = LightModel::new(&m, &[light(1.0)], Components::AMBIENT, &cam()).intensity(
            n,
            n,
            &[l],
            HALF,
        );
        assert_eq!(to_u8(amb[0]), 5); // 0.02 * 255 = 5.1
        let dif = LightModel::new(&m, &[light(1.0)], Components::DIFFUSE, &cam()).intensity(
            n,
            n,
            &[l],
            HALF,
        );
        assert_eq!(to_u8(dif[0]), 51); // 0.2 * 255
        let spe = LightModel::new(&m, &[light(1.0)], Components::SPECULAR, &cam()).intensity(
            n,
            n,
            &[l],
            HALF,
        );
        assert_eq!(to_u8(spe[0]), 64); // 0.25 * 255 = 63.75
    }

    #[test]
    fn back_lit_and_zero_vectors_get_ambient_only() {
        let m = material(0.5, 1.0, 1.0, 1.0, 1.0);
        let model = LightModel::new(&m, &[light(1.0)], Components::ALL, &cam());
        let amb = 1 << 15;
        assert_eq!(
            model.intensity([0, 0, S], [0, 0, S], &[[0, 0, -S]], HALF),
            [amb; 3]
        );
        assert_eq!(
            model.intensity([0; 3], [0, 0, S], &[[0, 0, S]], HALF),
            [amb; 3]
        );
        assert_eq!(
            model.intensity([0, 0, S], [0, 0, S], &[[0; 3]], HALF),
            [amb; 3]
        );
    }

    #[test]
    fn large_values_saturate_never_wrap() {
        let m = material(60000.0, 60000.0, 60000.0, 0.0, 60000.0);
        let model = LightModel::new(&m, &[light(65535.0); 4], Components::ALL, &cam());
        let n = [0, 0, S];
        let i = model.intensity(n, n, &[n; 4], [u16::MAX as u32; 3]);
        assert_eq!(i, [1 << 16; 3]);
        // Colour above 1 with weak light: 4.0 * 0.8 * 0.1 = 0.32, no clamp.
        let m = material(0.0, 0.8, 0.0, 1.0, 0.0);
        let model = LightModel::new(&m, &[light(0.1)], Components::ALL, &cam());
        let i = model.intensity(n, n, &[n], [4 << 12; 3]);
        assert!((i[0] as f64 / 65536.0 - 0.32).abs() < 1e-3, "{i:?}");
    }

    #[test]
    fn exponent_zero_gives_full_specular_where_lit() {
        let m = material(0.0, 0.0, 1.0, 0.0, 0.0);
        let model = LightModel::new(&m, &[light(1.0)], Components::ALL, &cam());
        // R.V < 0 here (V opposite to R), yet x^0 = 1.
        let n = [0, 0, S];
        let l = [S, 0, 1];
        let i = model.intensity(n, [S, 0, 0], &[l], [4096; 3]);
        assert_eq!(i, [1 << 16; 3]);
    }

    #[test]
    fn fractional_exponent() {
        // N = z, L at 60 degrees from N, V = N: R.V = 0.5, so 0.5^2.5 = 0.1768 of the light.
        let n = [0, 0, S];
        let l = [(S as f64 * 0.75f64.sqrt()).round() as i32, 0, S / 2];
        for (exp, want) in [
            (2.5, 0.5f64.powf(2.5)),
            (0.5, 0.5f64.sqrt()),
            (24.75, 0.5f64.powf(24.75)),
        ] {
            let m = material(0.0, 0.0, 1.0, exp, 0.0);
            let model = LightModel::new(&m, &[light(1.0)], Components::ALL, &cam());
            let i = model.intensity(n, n, &[l], [4096; 3]);
            assert!(
                (i[0] as f64 / 65536.0 - want).abs() < 1e-4,
                "n {exp}: {i:?} against {want}"
            );
        }
        // Between the whole exponents on either side.
        let at = |exp: f32| {
            let m = material(0.0, 0.0, 1.0, exp, 0.0);
            LightModel::new(&m, &[light(1.0)], Components::ALL, &cam()).intensity(
                n,
                n,
                &[l],
                [4096; 3],
            )[0]
        };
        assert!(at(3.0) < at(2.5) && at(2.5) < at(2.0));
    }

    /// A light model for random case `case`: coefficients and intensities from tiny to the
    /// U16F16 maximum, whole exponents up to 39 (a fraction as well in a third of the cases),
    /// and 1 to `MAX_LIGHTS` lights.
    fn random_model(case: usize, next: &mut impl FnMut() -> u64) -> LightModel {
        let mut q = || U16F16::from_bits((next() >> (32 + next() % 32)) as u32);
        let m = Material {
            ka: q(),
            kd: q(),
            ks: q(),
            n: U16F16::from_bits(
                ((case % 40) << 16) as u32
                    | if case % 3 == 0 {
                        case * 40_503 % 65_536
                    } else {
                        0
                    } as u32,
            ),
            ambient: [q(), q(), q()],
        };
        let lights: std::vec::Vec<Light> = (0..1 + case % MAX_LIGHTS)
            .map(|_| Light {
                position: [0, 0, 0],
                intensity: [q(), q(), q()],
            })
            .collect();
        LightModel::new(&m, &lights, Components::ALL, &cam())
    }

    /// The 32-bit light sum (clamped at 2^28) against the plain 64-bit saturating one it
    /// replaced, over random vectors, colours, materials and lights up to the formats' limits.
    #[test]
    fn clamped_sums_match_saturating_sums() {
        let mut next = crate::fixmath::xorshift(0x1f83_d9ab_fb41_bd6b);
        let mut unit = || {
            let v = [0; 3].map(|_| (next() % (1 << 17)) as i32 - (1 << 16));
            crate::fixmath::normalize_q15(v).unwrap_or([0, 0, S])
        };
        let vectors: std::vec::Vec<[i32; 3]> = (0..64).map(|_| unit()).collect();
        let mut next = crate::fixmath::xorshift(0x2b99_2ddf_a232_49d6);
        for case in 0..20_000 {
            let model = random_model(case, &mut next);
            let pick = |k: usize| vectors[(case * 7 + k * 13) % vectors.len()];
            let (n, v) = (pick(0), pick(1));
            let l: std::vec::Vec<[i32; 3]> = (0..model.lights.len()).map(|k| pick(2 + k)).collect();
            let color = [0; 3].map(|_| (next() >> (48 + next() % 16)) as u32);
            assert_eq!(
                model.intensity(n, v, &l, color),
                saturating_intensity(&model, n, v, &l, color, true),
                "case {case}"
            );
        }
    }

    /// A unit normal's cosines go unclamped (`unit_normal`): with the longest vectors that
    /// `normalize_q15` rounds to (so cosines up to 2^18 past 1) and every coefficient up to
    /// the U16F16 maximum, nothing overflows (overflow checks are on in tests), the result is
    /// that of saturating 64-bit arithmetic throughout, and the clamped path's wherever no
    /// cosine but N.L (clamped either way) passes 1.
    #[test]
    fn unclamped_unit_cosines_stay_in_range() {
        let mut next = crate::fixmath::xorshift(0x6a09_e667_f3bc_c908);
        let len2 = |u: [i32; 3]| dot(u, u);
        let mut vectors: std::vec::Vec<[i32; 3]> = (0..200_000)
            .filter_map(|_| {
                let v = [0; 3].map(|_| (next() % (1 << 20)) as i32 - (1 << 19));
                crate::fixmath::normalize_q15(v)
            })
            .collect();
        // The 16 longest (each past 1) first, then others.
        vectors.sort_unstable_by_key(|&u| core::cmp::Reverse(len2(u)));
        assert!(len2(vectors[15]) > 1 << 30);
        vectors.truncate(16);
        vectors.extend((0..48).map(|_| {
            let v = [0; 3].map(|_| (next() % (1 << 17)) as i32 - (1 << 16));
            crate::fixmath::normalize_q15(v).unwrap_or([0, 0, S])
        }));
        let (mut past_one, mut same) = (0, 0);
        for case in 0..20_000usize {
            let model = random_model(case, &mut next);
            // Long vectors alike in a quarter of the cases (n = v = l: every cosine past 1).
            let pick = |k: usize| {
                if case % 4 == 0 {
                    vectors[case / 4 % 16]
                } else {
                    vectors[(case * 7 + k * 13) % vectors.len()]
                }
            };
            let (n, v) = (pick(0), pick(1));
            let l: std::vec::Vec<[i32; 3]> = (0..model.lights.len()).map(|k| pick(2 + k)).collect();
            let color = [0; 3].map(|_| (next() >> (48 + next() % 16)) as u32);
            let mut each = l.iter();
            let unclamped = model.intensity_with(n, true, v, color, |_| *each.next().unwrap());
            let exact = saturating_intensity(&model, n, v, &l, color, false);
            assert_eq!(unclamped, exact, "case {case}");
            if l.iter().all(|&l| dot(l, v) <= 1 << 30) && dot(n, v) <= 1 << 30 {
                assert_eq!(unclamped, model.intensity(n, v, &l, color), "case {case}");
                same += 1;
            } else {
                past_one += 1;
            }
        }
        assert!(past_one > 4_000 && same > 4_000, "{past_one} {same}");
    }

    /// The light sum in saturating 64-bit arithmetic throughout, with every cosine clamped to
    /// [-1, 1] (`clamped`), or (unit vectors) only N.L, to at most 1.
    fn saturating_intensity(
        model: &LightModel,
        n: [i32; 3],
        v: [i32; 3],
        l: &[[i32; 3]],
        color: [u32; 3],
        clamped: bool,
    ) -> [u32; 3] {
        let cos = |a: [i32; 3], b: [i32; 3]| {
            if clamped {
                dot(a, b).clamp(-(1 << 30), 1 << 30)
            } else {
                dot(a, b)
            }
        };
        let nv = cos(n, v);
        let mut sum = [0u64; 3];
        for (light, l) in model.lights.iter().zip(l) {
            let nl = cos(n, *l).min(1 << 30);
            if nl <= 0 {
                continue;
            }
            let mut t = model.kd * nl as u64;
            if model.ks > 0 {
                let rv = ((nl * nv) >> 29) - cos(*l, v);
                t += model.ks * model.power(rv.clamp(0, 1 << 30) as u32) as u64;
            }
            for (s, il) in sum.iter_mut().zip(light.intensity) {
                *s = s.saturating_add(il.saturating_mul(t >> 30) >> 16);
            }
        }
        [0, 1, 2].map(|k| {
            let lit = (color[k] as u64).saturating_mul(sum[k]) >> 12;
            model.ambient[k].saturating_add(lit).min(ONE_Q16) as u32
        })
    }

    /// The ARMv6-M light term is the 64-bit one for every intensity up to 1.0 at the ends of
    /// `t`'s range and over random ones.
    #[test]
    fn narrow_term_is_the_wide_product() {
        let mut next = crate::fixmath::xorshift(0x9b05_688c_2b3e_6c1f);
        let ts = [0u32, 1, 0xffff, 0x1_0000, u32::MAX - 1, u32::MAX];
        for il in (0..=1u32 << 16)
            .step_by(7)
            .chain([1 << 16, (1 << 16) - 1, 1])
        {
            for t in ts.into_iter().chain((0..20).map(|_| next() as u32)) {
                let want = (mul_u32_wide(il, t) >> 16) as u32;
                assert_eq!(term_narrow(il, t), want, "{il} {t}");
            }
        }
    }

    /// The ARMv6-M colour product is the 64-bit one at the ends of its ranges and over random
    /// colours and sums.
    #[test]
    fn narrow_lit_is_the_wide_product() {
        let mut next = crate::fixmath::xorshift(0x510e_527f_ade6_82d1);
        let ends = [0u32, 1, 4095, 4096, 0xffff];
        let sums = [0u32, 1, 0xffff, 0x1_0000, (1 << 28) - 1, 1 << 28];
        let random = (0..200_000).map(|_| {
            (
                (next() % (1 << 16)) as u32,
                (next() % ((1 << 28) + 1)) as u32,
            )
        });
        for (c, s) in ends
            .iter()
            .flat_map(|&c| sums.iter().map(move |&s| (c, s)))
            .chain(random)
        {
            assert_eq!(
                lit_narrow(c, s),
                (mul_u32_wide(c, s) >> 12) as u32,
                "{c} {s}"
            );
        }
    }

    /// The 32-bit clamp of a cosine is the 64-bit clamp across its whole domain (|x| < 2^33):
    /// at and next to each bound, at the domain's ends and at random.
    #[test]
    fn cosine_clamp_is_the_wide_clamp() {
        let want = |x: i64| x.clamp(-(1 << 30), 1 << 30);
        let mut xs = std::vec![0, 1, -1, (1 << 33) - 1, -(1 << 33) + 1, i32::MAX as i64];
        for b in [
            1i64 << 30,
            -(1 << 30),
            1 << 31,
            -(1 << 31),
            1 << 32,
            -(1 << 32),
        ] {
            xs.extend((-4..=4).map(|d| b + d));
        }
        let mut next = crate::fixmath::xorshift(0x1234_5678_9abc_def1u64);
        for _ in 0..1_000_000 {
            let x = (next() as i64) >> (30 + next() % 34); // any bit length up to 33
            xs.push(x);
        }
        for x in xs {
            assert_eq!(clamp_cosine(x), want(x), "{x}");
        }
    }

    /// The 32-bit dot product is the 64-bit one for every vector of components up to 2^15 against
    /// unit vectors, the extremes included.
    #[test]
    fn small_dot_is_exact() {
        let mut next = crate::fixmath::xorshift(0x7137_449c_23ef_65cd);
        let mut unit = || {
            let v = [0; 3].map(|_| (next() % (1 << 17)) as i32 - (1 << 16));
            crate::fixmath::normalize_q15(v).unwrap_or([0; 3])
        };
        let units: std::vec::Vec<[i32; 3]> = (0..2000).map(|_| unit()).collect();
        let mut next = crate::fixmath::xorshift(0x3956_c25b_f348_b538);
        for (k, b) in units.iter().enumerate() {
            let a = match k % 3 {
                0 => [0; 3].map(|_| (next() % (1 << 16 | 1)) as i32 - (1 << 15)),
                1 => units[(k * 7) % units.len()],
                _ => [S, S, S].map(|c| if next() % 2 == 0 { c } else { -c }),
            };
            let b = if k % 5 == 0 {
                a.map(|c| c.signum() * S.min(c.abs()))
            } else {
                *b
            };
            let b = if k % 5 == 0 {
                crate::fixmath::normalize_q15(b).unwrap_or([0; 3])
            } else {
                b
            };
            assert_eq!(dot_small(a, b) as i64, dot(a, b), "{a:?} . {b:?}");
        }
    }

    #[test]
    fn rounding_to_8_bits() {
        assert_eq!(to_u8(0), 0);
        assert_eq!(to_u8(1 << 16), 255);
        assert_eq!(to_u8(1 << 15), 128); // 127.5 rounds up
    }
}
