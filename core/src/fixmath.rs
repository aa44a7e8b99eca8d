//! Integer helpers of the render path: square roots, reciprocal square roots, normalization and
//! powers. Every helper states its input range and its worst error against f64, as measured by
//! the sweeps in this module's tests.

/// `floor(sqrt(x))`, exact for every `u64`: the library's `u64::isqrt` on 64-bit targets,
/// [`isqrt_u64_digits`] on others, where the library's is 600 bytes of Thumb code (the root
/// is taken a few times a frame there, for the camera basis).
#[inline]
pub const fn isqrt_u64(x: u64) -> u32 {
    if cfg!(target_pointer_width = "64") {
        x.isqrt() as u32 // below 2^32
    } else {
        isqrt_u64_digits(x)
    }
}

/// [`isqrt_u64`] digit by digit, two bits of `x` a step: a short loop (any target; tested
/// against the library's root).
pub const fn isqrt_u64_digits(x: u64) -> u32 {
    let (mut rem, mut root) = (x, 0u64);
    let mut bit = 1u64 << 62;
    while bit > x {
        bit >>= 2;
    }
    // Invariant: root = 2 r bit for the root r of the bits taken so far, rem = x - r^2 of them.
    while bit != 0 {
        if rem >= root + bit {
            rem -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    root as u32 // below 2^32
}

/// Number of significant bits of `x` (0 for 0).
#[inline]
pub const fn bit_length(x: u64) -> u32 {
    64 - leading_zeros_u64(x)
}

/// `x.leading_zeros()`: the instruction where there is one; on ARMv6-M (Cortex-M0, no `clz`)
/// [`leading_zeros_u32_narrow`] instead of the library call (a dozen instructions, not 35).
#[inline]
pub const fn leading_zeros_u32(x: u32) -> u32 {
    #[cfg(not(armv6m))]
    {
        x.leading_zeros()
    }
    #[cfg(armv6m)]
    {
        leading_zeros_u32_narrow(x)
    }
}

/// `x.leading_zeros()` for a `u64` through [`leading_zeros_u32`].
#[inline]
pub const fn leading_zeros_u64(x: u64) -> u32 {
    #[cfg(not(armv6m))]
    {
        x.leading_zeros()
    }
    #[cfg(armv6m)]
    {
        leading_zeros_u64_narrow(x)
    }
}

/// [`u64::leading_zeros`] from [`leading_zeros_u32_narrow`] of one half.
#[inline]
pub const fn leading_zeros_u64_narrow(x: u64) -> u32 {
    let hi = (x >> 32) as u32;
    if hi != 0 {
        leading_zeros_u32_narrow(hi)
    } else {
        32 + leading_zeros_u32_narrow(x as u32)
    }
}

/// Bit lengths of the bytes.
const BYTE_BITS: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut k = 1;
    while k < 256 {
        table[k] = table[k / 2] + 1;
        k += 1;
    }
    table
};

/// [`u32::leading_zeros`] by two halvings and a table of the top byte's bit length.
#[inline]
pub const fn leading_zeros_u32_narrow(x: u32) -> u32 {
    let (mut x, mut n) = (x, 0);
    if x >> 16 == 0 {
        n += 16;
        x <<= 16;
    }
    if x >> 24 == 0 {
        n += 8;
        x <<= 8;
    }
    n + 8 - BYTE_BITS[(x >> 24) as usize] as u32
}

/// Reciprocal square roots for [`normalize_q15`]: entry `k` (128 to 512) is
/// `2^15 / sqrt(x) - 2^15` rounded at `x = k / 512`, the 385 knots that cut a mantissa's range
/// [1/4, 1] into 384 equal pieces (so each entry is in [0, 2^15] and fits 16 bits). Between
/// knots the root is within 1.2e-5 of the chord (`h^2 / 8 max |f''|` with `h = 1/512` and
/// `f'' = 3/4 x^(-5/2) <= 24`). Entries 0 to 127 are unused: indexed by a mantissa's top nine
/// bits directly, the table needs no offset and no bounds check (256 bytes of flash; measured,
/// 1 % of the Cortex-M3's Phong frame and 7 % of the host's).
const RSQRT_KNOTS: [u16; 513] = {
    let mut table = [0u16; 513];
    let mut k = 128;
    while k < 513 {
        // 2^15 sqrt(512 / k) = sqrt(2^39 / k), rounded: (floor(sqrt(4 a)) + 1) / 2 with
        // a = 2^39 / k.
        let root = (((1u64 << 41) / k as u64).isqrt() + 1) >> 1;
        table[k] = (root - (1 << 15)) as u16;
        k += 1;
    }
    table
};

/// The value `frac / 2^bits` of the way from knot value `lo` down to the next one, `hi <= lo`,
/// rounded: `lo - round((lo - hi) frac / 2^bits)` for `frac < 2^bits`, in `[hi, lo]`. The
/// callers bound `(lo - hi) frac` below 2^32. Both knot tables ([`RSQRT_KNOTS`],
/// `RECIPROCAL_KNOTS`) are read this way.
#[inline]
fn chord(lo: u32, hi: u32, frac: u32, bits: u32) -> u32 {
    lo - (((lo - hi) * frac + (1 << (bits - 1))) >> bits)
}

/// A unit vector in Q1.15 (`UNIT15 = 1.0`).
pub const UNIT15: i32 = 1 << 15;

/// Normalizes `v` to a unit vector in Q1.15 (components in [-2^15, 2^15]). Any `i32` components
/// are accepted. Returns `None` for the zero vector.
///
/// Everything is 32-bit, one multiply a product on every target (a Cortex-M0 included):
/// - `v` is rounded to `w = v 2^(15 - b)`, where `b` is the bit length of its largest
///   magnitude, so the largest `|w_i|` is in [2^14, 2^15] and no `|w_i|` exceeds 2^15. This
///   rounding (at most 1/2 a component, against a length of at least 2^14) is the method's
///   main error: at most `sqrt(3) / 2^15` in direction, 1.73 units of 2^-15;
/// - `s = |w|^2` is in [2^28, 3 2^30], an exact `u32`; `x = s 4^f` (`f = 1` where `s < 2^30`)
///   is in [2^30, 2^32), a mantissa `x / 2^32` in [1/4, 1);
/// - `y ~= 2^15 / sqrt(x / 2^32)` (Q1.15, in [2^15, 2^16]) on the chord between two of 385
///   table knots;
/// - the unit component is `w_i / sqrt(s) = w_i y 2^(f - 16)`, rounded half up.
///
/// Worst error over the tests' sweep: 1.66 units of 2^-15 per component (bound checked: 3), and
/// the result's length within 2^-14 of 1 (measured 4.8e-5).
#[inline]
pub fn normalize_q15(v: [i32; 3]) -> Option<[i32; 3]> {
    normalize_q15_steps(v, true)
}

/// [`normalize_q15`] with the reciprocal root of the nearest table piece's middle, not
/// interpolated (error below 2^-9 per component, measured 1.9e-3; used by `Precision::Fast`).
#[inline]
pub fn normalize_q15_coarse(v: [i32; 3]) -> Option<[i32; 3]> {
    normalize_q15_steps(v, false)
}

/// [`normalize_q15`] with the reciprocal root interpolated between the knots of
/// [`RSQRT_KNOTS`] (`interpolated`), or taken at the middle of its piece
/// ([`normalize_q15_coarse`]). A choice made at run time (the frame's precision) keeps one
/// copy of the code.
#[inline]
pub(crate) fn normalize_q15_steps(v: [i32; 3], interpolated: bool) -> Option<[i32; 3]> {
    // The bit length of the largest magnitude is that of their OR.
    let m = v[0].unsigned_abs() | v[1].unsigned_abs() | v[2].unsigned_abs();
    if m == 0 {
        return None;
    }
    Some(unit_q15(round_q15(v, m), interpolated))
}

/// [`normalize_q15_steps`] of a 64-bit vector (any components), rounded to 16 bits as the
/// 32-bit one is, from its own bit length: for vectors whose components need more than 31 bits
/// (the direction to a light, at a pixel), with no first step down to 31 bits. The same result
/// as [`normalize_q15_steps`] for components below 2^31 in magnitude.
#[inline(always)]
pub(crate) fn normalize_q15_wide(v: [i64; 3], interpolated: bool) -> Option<[i32; 3]> {
    let m = v[0].unsigned_abs() | v[1].unsigned_abs() | v[2].unsigned_abs();
    if m == 0 {
        return None;
    }
    let w = if m >> 31 == 0 {
        // Every |c| below 2^31 (tested on the words).
        round_q15(v.map(|c| c as i32), m as u32)
    } else {
        // |v_i| < 2^b with b in 32..=64: as in `round_q15`, v_i >> (b - 16) is in
        // [-2^16, 2^16), and w_i, rounded half up, in [-2^15, 2^15].
        let sh = bit_length(m) - 16;
        v.map(|c| ((shr_i64(c, sh) as i32) + 1) >> 1)
    };
    Some(unit_q15(w, interpolated))
}

/// `v` (nonzero, `m` the OR of its magnitudes) rounded to `w = v 2^(15 - b)`, `b` the bit length
/// of its largest magnitude: the largest `|w_i|` in [2^14, 2^15], none above 2^15.
#[inline]
fn round_q15(v: [i32; 3], m: u32) -> [i32; 3] {
    let b = 32 - leading_zeros_u32(m); // 1..=32
    if b > 15 {
        // Rounded half up: |v_i| < 2^b, so v_i >> (b - 16) is in [-2^16, 2^16) and w_i in
        // [-2^15, 2^15]; the largest magnitude, at least 2^(b-1), gives |w_i| >= 2^14.
        let sh = b - 16; // 0..=16
        v.map(|c| ((c >> sh) + 1) >> 1)
    } else {
        v.map(|c| c << (15 - b)) // exact: |w_i| < 2^15, the largest at least 2^14
    }
}

/// The unit vector along `w` (from [`round_q15`]), Q1.15: `w_i / |w|` from the reciprocal root.
#[inline]
fn unit_q15(w: [i32; 3], interpolated: bool) -> [i32; 3] {
    // Each square at most 2^30, the sum at most 3 2^30 < 2^32 and at least 2^28.
    let s = (w[0] * w[0]) as u32 + (w[1] * w[1]) as u32 + (w[2] * w[2]) as u32;
    let f = (s < 1 << 30) as u32;
    // x in [2^30, 2^32).
    let x = s << (2 * f);
    // Knot k = x / 2^23 (128..512; below 512 for any u32, so k + 1 is in the table) and the
    // position past it, 16 bits (the middle when not interpolating).
    let k = (x >> 23) as usize;
    let frac = if interpolated {
        (x >> 7) & 0xffff
    } else {
        1 << 15
    };
    let (lo, hi) = (RSQRT_KNOTS[k] as u32, RSQRT_KNOTS[k + 1] as u32);
    // The knots decrease by at most 254 a piece, so the product is below 2^24; y is in
    // [2^15, 2^16].
    let y = (1 << 15) + chord(lo, hi, frac, 16);
    // |w_i| y + 2^(15 - f) must stay below 2^31. Where f = 0, |w_i| <= 2^15 needs y <= 2^16 - 2
    // (y above that only where x is within 5e-5 of 2^30, a vector along an axis: one unit of
    // 2^-15 lost there); where f = 1, |w_i| < 2^15 and any y <= 2^16 fits.
    let y = y.min((1 << 16) - 2) as i32;
    // Rounded half up: shifted by 16 - f with half of that added.
    let half = (1 << 15) >> f;
    w.map(|c| (c * y + half) >> (16 - f))
}

/// Normalizes a 64-bit vector (any components) to a unit vector in Q1.30, exactly rounded up to
/// the last bit: the vector is first scaled by a power of two so that its largest component lies
/// in [2^29, 2^30), then divided by its exact integer length.
///
/// For per-frame and per-vertex work (camera basis, face normals), not per pixel. Worst error in
/// the tests' sweep: 2.4 units of 2^-30 per component (bound checked: 3). Returns `None` for the
/// zero vector.
pub fn normalize_q30_i64(v: [i64; 3]) -> Option<[i32; 3]> {
    let m = v[0]
        .unsigned_abs()
        .max(v[1].unsigned_abs())
        .max(v[2].unsigned_abs());
    if m == 0 {
        return None;
    }
    let b = bit_length(m) as i32; // 1..=64
    let shift = b - 30; // bring the largest component to [2^29, 2^30)
    let scale = |a: i64| -> i64 {
        if shift > 0 {
            // Round to nearest (half up): floor((a + 2^(shift-1)) / 2^shift) is the floor of
            // a / 2^shift plus the bit below it, with no sum to overflow. The result stays below
            // 2^30 in magnitude (m < 2^b).
            (a >> shift) + ((a >> (shift - 1)) & 1)
        } else {
            a << (-shift) // |a| < 2^b, so |a| << (30 - b) < 2^30
        }
    };
    let w = [scale(v[0]), scale(v[1]), scale(v[2])];
    // |w_i| <= 2^30, so the sum of squares is at most 3 * 2^60 < 2^62.
    let s = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) as u64;
    let len = isqrt_u64(s) as i64; // >= 2^29 - 1
    Some(w.map(|a| unit_q30(a, len)))
}

/// `(a << 30) / len` rounded half away from zero (`|a| <= 2^30`, so `|a << 30| <= 2^60`, and
/// `len >= 2^29 - 1`): one component of [`normalize_q30_i64`]. Out of line: once a frame on a
/// device (the camera basis), where its 64-bit division written three times was half a
/// kilobyte of Thumb code.
#[inline(never)]
fn unit_q30(a: i64, len: i64) -> i32 {
    let num = a << 30;
    ((num + num.signum() * (len / 2)) / len) as i32
}

/// `x^n` for `x` in Q1.30 with `0 <= x <= 2^30` (that is, [0, 1]) and any whole `n`, by repeated
/// squaring; `0^0 = 1`. The result is in Q1.30 in [0, 2^30].
///
/// Each multiply truncates and the truncation errors propagate: the absolute error is at most
/// `n * 2^-31` in the tests' sweep (measured 5.0e-8 at n = 200, 2.1e-7 at n = 1000).
#[inline]
pub fn powi_q30(x: u32, mut n: u32) -> u32 {
    const ONE: u32 = 1 << 30;
    let mut base = x.min(ONE);
    let mut acc = ONE;
    // Both factors <= 2^30: a 32 x 32-bit product below 2^61 (one multiply on a Cortex-M3).
    let mul = |a: u32, b: u32| (mul_u32_wide(a, b) >> 30) as u32;
    while n > 0 {
        if n & 1 == 1 {
            // 1 (2^30) times `base` is `base`: where a 64-bit product takes four multiplies
            // (ARMv6-M), the first factor taken skips it. The same value everywhere.
            acc = if cfg!(armv6m) && acc == ONE {
                base
            } else {
                mul(acc, base)
            };
        }
        n >>= 1;
        if n > 0 {
            base = mul(base, base);
        }
    }
    acc
}

/// Knots of `log2(1 + i / 64)` in Q1.30, `i` in 0..=64 (from 0 to exactly 2^30), for
/// [`pow_frac_q30`]. Made by the bit-at-a-time logarithm in Q.62 (square the mantissa; each
/// squaring past 2 gives a one bit), 32 bits then rounded: exact to the last bit. Between two
/// knots `log2(1 + t)` is within `h^2 / 8 max |f''| = 2^-15 / ln 2` (4.4e-5) of the chord.
const LOG2_KNOTS: [u32; 65] = {
    const ONE: u128 = 1 << 62;
    let mut table = [0u32; 65];
    let mut i = 0;
    while i < 65 {
        // z = 1 + i/64 in [1, 2], Q.62; 32 bits of log2 z past 2^30, then rounded.
        let mut z = ONE + ((i as u128) << 56);
        // log2 2 = 1: the whole bit, with z halved back to 1.
        let mut bits: u64 = (i == 64) as u64;
        if i == 64 {
            z = ONE;
        }
        let mut k = 0;
        while k < 32 {
            z = (z * z) >> 62; // z < 2^63: the square is below 2^126
            bits <<= 1;
            if z >= 2 * ONE {
                bits |= 1;
                z >>= 1;
            }
            k += 1;
        }
        // bits is log2 z in Q.32 (at most 2^32): rounded to Q.30.
        table[i] = ((bits + 2) >> 2) as u32;
        i += 1;
    }
    table
};

/// Knots of `2^(-j / 64)` in Q1.31, `j` in 0..=64 (from exactly 2^31 down to 2^30), for
/// [`pow_frac_q30`]: products of `2^(-2^-k)` for the set bits `k` of `j / 64`, each the
/// repeated integer square root of 1/2 in Q.62, then rounded. Between two knots `2^-r` is
/// within `h^2 / 8 max |f''| = 2^-15 ln^2 2` (1.5e-5) of the chord.
const EXP2_KNOTS: [u32; 65] = {
    const ONE: u128 = 1 << 62;
    // roots[k] = 2^(-2^-(k+1)) in Q.62: sqrt(1/2), then the square root of each.
    let mut roots = [0u128; 6];
    roots[0] = (ONE * ONE / 2).isqrt();
    let mut k = 1;
    while k < 6 {
        roots[k] = (roots[k - 1] * ONE).isqrt();
        k += 1;
    }
    let mut table = [0u32; 65];
    let mut j = 0;
    while j < 65 {
        let mut p = ONE;
        if j == 64 {
            p = ONE / 2;
        } else {
            let mut k = 0;
            while k < 6 {
                // Bit 5 - k of j is the weight 2^-(k+1).
                if (j >> (5 - k)) & 1 == 1 {
                    p = (p * roots[k]) >> 62; // both at most 2^62: below 2^124
                }
                k += 1;
            }
        }
        // Q.62 to Q.31, rounded.
        table[j] = ((p + (1 << 30)) >> 31) as u32;
        j += 1;
    }
    table
};

/// `x^f` for `x` in Q1.30 with `0 <= x <= 2^30` (that is, [0, 1]) and a fractional exponent
/// `f / 2^16`, `f` in 1..2^16: the fractional part of a Phong exponent, whose whole part
/// [`powi_q30`] takes. The result is in Q1.30 in [0, 2^30]; `0^f = 0`, `1^f = 1`.
///
/// `x^f = 2^(-f L)` with `L = -log2 x` in [0, 30]: `x = 2^(b-1) (1 + t)` (b its bit length),
/// so `L = 31 - b - log2(1 + t)`, from the chord between two of the 65 knots of
/// `LOG2_KNOTS`; then `y = f L` (Q.30, below 30 2^30) splits into a whole `q` and a fraction
/// `r`, and the result is `2^-r` (from `EXP2_KNOTS`) shifted down by `q`. The chords' errors
/// (4.4e-5 in `L`, 1.5e-5 relative in `2^-r`) bound the relative error below 5e-5 (the tests'
/// sweep: measured 2.9e-5 relative, beyond 2^-30 absolute for the last bit).
///
/// Out of line and cold: only a scene with a fractional exponent calls it, once a lit specular
/// term.
#[cold]
#[inline(never)]
pub fn pow_frac_q30(x: u32, f: u32) -> u32 {
    const ONE: u32 = 1 << 30;
    if x == 0 {
        return 0;
    }
    if x >= ONE {
        return ONE;
    }
    // x in [1, 2^30): b in 1..=30, u = x 2^(32 - b) in [2^31, 2^32), the mantissa 1 + t with
    // t = (u - 2^31) / 2^31; its top 6 bits past the leading one pick the knot, the next 16
    // the position past it.
    let b = bit_length(x as u64);
    let u = x << (32 - b);
    let i = ((u >> 25) & 63) as usize;
    let frac = (u >> 9) & 0xffff;
    let (lo, hi) = (LOG2_KNOTS[i] as u64, LOG2_KNOTS[i + 1] as u64);
    // log2(1 + t) in Q.30, in [0, 2^30): the knots rise by under 2^25, so the product is below
    // 2^41.
    let log_mantissa = lo + (((hi - lo) * frac as u64 + (1 << 15)) >> 16);
    // L = (31 - b) - log2(1 + t), Q.30, in [0, 30 2^30]: non-negative, as x < 1.
    let l = (((31 - b) as u64) << 30).saturating_sub(log_mantissa);
    // y = f L / 2^16 in Q.30: f < 2^16 and L < 2^35, the product below 2^51; f / 2^16 < 1 and
    // L <= 30 2^30 keep y below 30 2^30, so its whole part q is at most 29.
    let y = (l * f as u64 + (1 << 15)) >> 16;
    let q = (y >> 30) as u32;
    // 2^-r for r = y mod 2^30, between knots j and j + 1 (of 64 pieces); Q1.31, in
    // (2^30, 2^31]; the knots fall by under 2^25 a piece.
    let r = (y & ((1 << 30) - 1)) as u32;
    let j = (r >> 24) as usize;
    let frac = ((r >> 8) & 0xffff) as u64;
    let (lo, hi) = (EXP2_KNOTS[j] as u64, EXP2_KNOTS[j + 1] as u64);
    let e = lo - (((lo - hi) * frac + (1 << 15)) >> 16);
    // Q1.31 to Q1.30 and down by q (a shift of at most 30), rounded: at most 2^30.
    ((e + (1 << q)) >> (q + 1)) as u32
}

/// `floor(a b / 2^s)` for `s` in 31..=63 and `|a| < 2^30` (any `b`), from the 32 x 32-bit
/// product's high word with no 64-bit shift: for `s = 31`, `a` is doubled first (`2 a` fits
/// `i32`, and the product stays exact), so the high word of `(2 a) b` is `floor(a b / 2^31)`;
/// for `s >= 32` the high word `floor(a b / 2^32)` is shifted by `s - 32` (a floor of a floor
/// is the floor). The same value as `shr_i64(mul_wide(a, b), s)` (tested).
#[inline]
pub fn mul_shr_high(a: i32, b: i32, s: u32) -> i64 {
    let (up, down) = (32u32.saturating_sub(s), s.saturating_sub(32));
    ((mul_wide(a << up, b) >> 32) as i32 >> down) as i64
}

/// `a >> s` (arithmetic) for `s < 64`: the plain shift, or on ARMv6-M the same from 32-bit
/// shifts of the two halves instead of the library's 64-bit shift call. The same value on every
/// target.
#[inline]
pub fn shr_i64(a: i64, s: u32) -> i64 {
    #[cfg(not(armv6m))]
    {
        a >> s
    }
    #[cfg(armv6m)]
    {
        shr_i64_narrow(a, s)
    }
}

/// [`shr_i64`] from 32-bit pieces (any target; tested against the plain shift).
#[inline]
pub fn shr_i64_narrow(a: i64, s: u32) -> i64 {
    let (lo, hi) = (a as u32, (a >> 32) as i32);
    if s == 0 {
        a
    } else if s < 32 {
        let lo = (lo >> s) | ((hi as u32) << (32 - s));
        ((((hi >> s) as i64) << 32) as u64 | lo as u64) as i64
    } else {
        (hi >> (s - 32)) as i64
    }
}

/// For `x > 0`, the top 32 bits of `x` shifted left to its leading one, and the shift: the plain
/// 64-bit count and shift on 64-bit targets, [`leading_word_narrow`] on 32-bit ones. The same
/// value on every target.
#[inline]
pub fn leading_word(x: u64) -> (u32, u32) {
    if cfg!(target_pointer_width = "64") {
        let lz = x.leading_zeros() & 63;
        (((x << lz) >> 32) as u32, lz)
    } else {
        leading_word_narrow(x)
    }
}

/// [`leading_word`] from 32-bit words: the high word's count and two word shifts where it is
/// nonzero (`lo >> 1 >> (31 - lz)` is `lo >> (32 - lz)`, 0 for `lz = 0`), else the low word's.
#[inline]
pub fn leading_word_narrow(x: u64) -> (u32, u32) {
    let (hi, lo) = ((x >> 32) as u32, x as u32);
    if hi != 0 {
        let lz = leading_zeros_u32(hi);
        ((hi << lz) | ((lo >> 1) >> (31 - lz)), lz)
    } else {
        let lz = leading_zeros_u32(lo) & 31;
        (lo << lz, lz + 32)
    }
}

/// `a << s` for `s < 64` (modulo 2^64): the plain shift, or on ARMv6-M from 32-bit shifts of
/// the two halves. The same value on every target.
#[inline]
pub fn shl_u64(a: u64, s: u32) -> u64 {
    #[cfg(not(armv6m))]
    {
        a << s
    }
    #[cfg(armv6m)]
    {
        shl_u64_narrow(a, s)
    }
}

/// [`shl_u64`] from 32-bit pieces (any target; tested against the plain shift).
#[inline]
pub fn shl_u64_narrow(a: u64, s: u32) -> u64 {
    let (lo, hi) = (a as u32, (a >> 32) as u32);
    if s == 0 {
        a
    } else if s < 32 {
        let hi = (hi << s) | (lo >> (32 - s));
        ((hi as u64) << 32) | (lo << s) as u64
    } else {
        ((lo << (s - 32)) as u64) << 32
    }
}

/// `a b` exactly for `u32` factors: the plain widening product (one `umull` on a Cortex-M3
/// instead of a 64 x 64-bit sequence), or on ARMv6-M (Cortex-M0, whose only multiply keeps the
/// low 32 bits) [`mul_u32_wide_narrow`] instead of the library's 64 x 64-bit call. The same
/// value on every target.
#[inline]
pub fn mul_u32_wide(a: u32, b: u32) -> u64 {
    #[cfg(not(armv6m))]
    {
        a as u64 * b as u64
    }
    #[cfg(armv6m)]
    {
        mul_u32_wide_narrow(a, b)
    }
}

/// `a b` exactly for `i32` factors: one `smull` on a Cortex-M3, one `imul` on x86-64, and on
/// ARMv6-M [`mul_wide_narrow`]'s four products of signed halves, which need no sign
/// correction. The same value on every target.
#[inline]
pub fn mul_wide(a: i32, b: i32) -> i64 {
    #[cfg(not(armv6m))]
    {
        a as i64 * b as i64
    }
    #[cfg(armv6m)]
    {
        mul_wide_narrow(a, b)
    }
}

/// [`mul_wide`] from signed 16-bit halves: with `a = ah 2^16 + al` and `b = bh 2^16 + bl`
/// (`ah`, `bh` signed, `al`, `bl` in [0, 2^16)), `ah bh` is at most 2^30 in magnitude, each of
/// `ah bl` and `al bh` below 2^31 and `al bl` below 2^32: four exact 32-bit products.
#[inline]
pub fn mul_wide_narrow(a: i32, b: i32) -> i64 {
    let (ah, al, bh, bl) = (a >> 16, a & 0xffff, b >> 16, b & 0xffff);
    let mid = (ah * bl) as i64 + (al * bh) as i64;
    (((ah * bh) as i64) << 32) + (mid << 16) + (al as u32 * bl as u32) as i64
}

/// `a b` modulo 2^64 for a 64-bit and a 32-bit factor: the plain wrapping product, or on ARMv6-M
/// one widening 32 x 32-bit product ([`mul_u32_wide_narrow`]) and one 32-bit multiply instead of
/// the library's 64 x 64-bit call. The same value on every target.
#[inline]
pub fn mul_i64_i32(a: i64, b: i32) -> i64 {
    #[cfg(not(armv6m))]
    {
        a.wrapping_mul(b as i64)
    }
    #[cfg(armv6m)]
    {
        mul_i64_i32_narrow(a, b)
    }
}

/// [`mul_i64_i32`] from 32-bit pieces: with `a = ah 2^32 + al` (`ah` signed, `al` unsigned),
/// `a b = al b + 2^32 ah b` modulo 2^64, where `al b` is exact from four 16 x 16-bit products
/// (as in [`mul_wide_narrow`]) and only the low word of `ah b` counts.
#[inline]
pub fn mul_i64_i32_narrow(a: i64, b: i32) -> i64 {
    let (al, ah) = (a as u32, (a >> 32) as i32);
    // al b exactly, from al's unsigned halves and b's signed ones: |alh bh| and |all bh| are
    // below 2^31, alh bl and all bl below 2^32.
    let (alh, all, bh, bl) = ((al >> 16) as i32, (al & 0xffff) as i32, b >> 16, b & 0xffff);
    let mid = (alh as u32 * bl as u32) as i64 + (all * bh) as i64;
    let low = (((alh * bh) as i64) << 32) + (mid << 16) + (all as u32 * bl as u32) as i64;
    low.wrapping_add(((ah.wrapping_mul(b)) as i64) << 32)
}

/// `a b` modulo 2^64 for a 64-bit and an `i16` factor: the plain wrapping product, or on
/// ARMv6-M [`mul_i64_i16_narrow`], three 32-bit multiplies instead of [`mul_i64_i32`]'s five.
/// The same value on every target.
#[inline]
pub fn mul_i64_i16(a: i64, b: i16) -> i64 {
    #[cfg(not(armv6m))]
    {
        a.wrapping_mul(b as i64)
    }
    #[cfg(armv6m)]
    {
        mul_i64_i16_narrow(a, b)
    }
}

/// [`mul_i64_i16`] from `a = ah 2^32 + alh 2^16 + all` (`ah` signed, `alh` and `all` in
/// [0, 2^16)): `alh b` and `all b` are below 2^31 in magnitude, exact 32-bit products, and only
/// the low word of `ah b` counts.
#[inline]
pub fn mul_i64_i16_narrow(a: i64, b: i16) -> i64 {
    let (ah, alh, all, b) = (
        (a >> 32) as i32,
        (a >> 16) as i32 & 0xffff,
        a as i32 & 0xffff,
        b as i32,
    );
    let low = (((alh * b) as i64) << 16) + (all * b) as i64;
    low.wrapping_add((ah.wrapping_mul(b) as i64) << 32)
}

/// `a b` exactly for an `i32` and an `i16` factor: the plain widening product, or on ARMv6-M
/// [`mul_i32_i16_narrow`], two 32-bit multiplies instead of [`mul_wide`]'s four. The same value
/// on every target.
#[inline]
pub fn mul_i32_i16(a: i32, b: i16) -> i64 {
    #[cfg(not(armv6m))]
    {
        a as i64 * b as i64
    }
    #[cfg(armv6m)]
    {
        mul_i32_i16_narrow(a, b)
    }
}

/// [`mul_i32_i16`] from `a = ah 2^16 + al` (`ah` signed, `al` in [0, 2^16)): `ah b` is at most
/// 2^30 in magnitude and `al b` below 2^31, so both are exact 32-bit products.
#[inline]
pub fn mul_i32_i16_narrow(a: i32, b: i16) -> i64 {
    let (ah, al, b) = (a >> 16, a & 0xffff, b as i32);
    (((ah * b) as i64) << 16) + (al * b) as i64
}

/// `a b` for `u32` factors from four 16 x 16-bit products (each exact in 32 bits).
#[inline]
pub fn mul_u32_wide_narrow(a: u32, b: u32) -> u64 {
    let (al, ah) = (a & 0xffff, a >> 16);
    let (bl, bh) = (b & 0xffff, b >> 16);
    // Schoolbook by 16-bit digits, each partial sum below 2^32: (2^16 - 1)^2 + 2 (2^16 - 1)
    // is 2^32 - 1, so no carry is lost and none needs a flag.
    let ll = al * bl;
    let t = ah * bl + (ll >> 16);
    let u = al * bh + (t & 0xffff);
    let hi = ah * bh + (t >> 16) + (u >> 16);
    ((hi as u64) << 32) | ((u << 16) | (ll & 0xffff)) as u64
}

/// `min(floor(v r / 2^sh), 2^16)` for `v < 2^31` and `sh < 64`: the perspective division's last
/// step (see `fragment`). The 64-bit product and shift where they are instructions;
/// [`quotient_q16_narrow`] on ARMv6-M. The same value on every target.
#[inline]
pub fn quotient_q16(v: u32, r: u32, sh: u32) -> u32 {
    #[cfg(not(armv6m))]
    {
        (mul_u32_wide(v, r) >> sh).min(1 << 16) as u32
    }
    #[cfg(armv6m)]
    {
        quotient_q16_narrow(v, r, sh)
    }
}

/// [`quotient_q16`] in 32-bit arithmetic where `r` is in (2^16, 2^17] and `sh >= 16` (the
/// perspective division's reciprocal and shift wherever the depth accumulator is at least 2^29
/// and the pixel's weight `d / 2^s` at least 1/2; it is at least 2^13 at a triangle's nearest
/// corner), from two 32-bit products: with `r = 2^16 + r'` (`r' <= 2^16`) and
/// `v = 2^16 vh + vl`, `v r = 2^16 A + B` for `A = v + vh r'` (below `2^31 + 2^31 - 2^16`) and
/// `B = vl r'` (below 2^32), so `floor(v r / 2^sh) = floor((A + floor(B / 2^16)) / 2^(sh - 16))`,
/// whose sum stays below 2^32 (`sh < 48` keeps the shift within the word). Elsewhere the 64-bit
/// product (any target; tested against it).
#[inline]
pub fn quotient_q16_narrow(v: u32, r: u32, sh: u32) -> u32 {
    if r > 1 << 16 && r <= 1 << 17 && (16..48).contains(&sh) && v < 1 << 31 {
        let rp = r - (1 << 16);
        let a = v + (v >> 16) * rp;
        let b = (v & 0xffff) * rp;
        ((a + (b >> 16)) >> (sh - 16)).min(1 << 16)
    } else {
        // v r below 2^63: non-negative as i64.
        (shr_i64(mul_u32_wide_narrow(v, r) as i64, sh) as u64).min(1 << 16) as u32
    }
}

/// `n / d` for `i128`, truncating like `/` (`d` nonzero, `n` not `i128::MIN`), out of line: the
/// native division on 64-bit targets, [`div_i128_narrow`] on 32-bit ones. Those have no 128-bit
/// division routine, so the compiler writes a whole long division inline at each `/` (about
/// 1.5 KB of Thumb code apiece, a kilobyte even alone). The rare paths that need one (clipping,
/// projecting a clipped vertex, a clipped corner's depth) share this one. The same quotient on
/// every target.
#[inline(never)]
pub fn div_i128(n: i128, d: i128) -> i128 {
    #[cfg(target_pointer_width = "64")]
    {
        n / d
    }
    #[cfg(not(target_pointer_width = "64"))]
    {
        div_i128_narrow(n, d)
    }
}

/// [`div_i128`] by a shift-and-subtract division of the magnitudes, one quotient bit a step, as
/// short as a division can be written (any target; tested against `/`).
pub fn div_i128_narrow(n: i128, d: i128) -> i128 {
    let q = div_u128(n.unsigned_abs(), d.unsigned_abs()) as i128; // below 2^127
    if (n < 0) != (d < 0) {
        -q
    } else {
        q
    }
}

/// `n / d` for `d > 0`: long division one bit a step, the dividend's bits shifted out of its
/// top into the remainder as the quotient's bits shift in at its bottom.
fn div_u128(mut n: u128, d: u128) -> u128 {
    let mut r = 0u128; // below d
    for _ in 0..128 {
        r = (r << 1) | (n >> 127); // below 2 d <= 2^128 (d is an i128's magnitude)
        n <<= 1;
        if r >= d {
            r -= d;
            n |= 1;
        }
    }
    n
}

/// `floor((2^32 - 1) / q)` for `q` in [2^15, 2^16), a result in (2^16, 2^17]: the perspective
/// division's reciprocal, once a pixel. The native division where there is a divide
/// instruction; on ARMv6-M (no divide instruction) [`reciprocal_half_word_narrow`], the same
/// quotient.
#[inline]
pub fn reciprocal_half_word(q: u32) -> u32 {
    #[cfg(not(armv6m))]
    {
        u32::MAX / q
    }
    #[cfg(armv6m)]
    {
        reciprocal_half_word_narrow(q)
    }
}

/// Reciprocals for [`reciprocal_half_word_narrow`]: entry `j` is `2^32 / q - 2^16` rounded at
/// `q = 2^15 + 128 j`, the 257 knots that cut [2^15, 2^16] into 256 equal pieces. Entry 0,
/// 2^16, is stored as 2^16 - 1 to fit 16 bits (the corrections take up the unit).
const RECIPROCAL_KNOTS: [u16; 257] = {
    let mut table = [0u16; 257];
    let mut j = 0;
    while j < 257 {
        // 2^32 / (2^15 + 128 j) = 2^25 / (256 + j), rounded: (2^26 / (256 + j) + 1) / 2.
        let r = ((1u32 << 26) / (256 + j as u32) + 1) >> 1;
        let r = r - (1 << 16);
        table[j] = if r > u16::MAX as u32 {
            u16::MAX
        } else {
            r as u16
        };
        j += 1;
    }
    table
};

/// [`reciprocal_half_word`] with no division: the chord between the two knots of
/// `RECIPROCAL_KNOTS` around `q` (`2^32 / q` is convex, so the chord is above it by at most
/// `h^2 / 8 max f'' = 128^2 / 8 * 2^33 / 2^45`, half a unit), then exact corrections by the
/// remainder `2^32 - 1 - r q`, which must lie in `[0, q)`. The estimate is within three units,
/// so the remainder (below 2^18 in magnitude) is exact in wrapping 32-bit arithmetic. Tested
/// against the division for every `q`.
#[inline]
pub fn reciprocal_half_word_narrow(q: u32) -> u32 {
    // In range by contract (the only caller's divisor is the top 16 bits of a value in
    // [2^29, 2^30)); the clamp keeps the table index in bounds whatever is passed.
    let q = q.clamp(1 << 15, (1 << 16) - 1);
    let j = (q >> 7) as usize - 256; // 0..256
    let frac = q & 127;
    let (lo, hi) = (RECIPROCAL_KNOTS[j] as u32, RECIPROCAL_KNOTS[j + 1] as u32);
    // The knots fall by at most 512 a piece: the product is below 2^16.
    let mut r = (1 << 16) + chord(lo, hi, frac, 7);
    let mut rem = u32::MAX.wrapping_sub(r.wrapping_mul(q)) as i32;
    while rem < 0 {
        r -= 1;
        rem += q as i32;
    }
    while rem >= q as i32 {
        r += 1;
        rem -= q as i32;
    }
    r
}

/// `floor(n / d)` for `d > 0`, exact. Every division of the render path is a 64-bit dividend
/// over a divisor below 2^32, so this one helper serves them all: on 64-bit targets it is the
/// native division; on 32-bit ones (Cortex-M) it is [`div_u64_u32_narrow`], two or three 32-bit
/// divisions instead of the 64-by-64 library call (about 250 instructions on a Cortex-M3).
/// Both give the same quotient, so the pixels do not depend on the target.
#[inline]
pub fn div_u64_u32(n: u64, d: u32) -> u64 {
    #[cfg(target_pointer_width = "64")]
    {
        n / d as u64
    }
    #[cfg(not(target_pointer_width = "64"))]
    {
        div_u64_u32_narrow(n, d)
    }
}

/// Seeds for [`reciprocal_word`]: entry `k` is the top 16 bits of `2^41 / (256 + k + 1/2) - 2^32`,
/// the reciprocal of the middle of the bucket of normalized divisors whose top nine bits are
/// `256 + k`. Within 2^-9 (relative) of the reciprocal of every divisor in the bucket.
const RECIPROCAL_SEED: [u16; 256] = {
    let mut table = [0u16; 256];
    let mut k = 0;
    while k < 256 {
        // 2^41 / (256 + k + 1/2) = 2^42 / (513 + 2k), in (2^32, 2^33): minus 2^32, below 2^32.
        let x = (1u64 << 42) / (513 + 2 * k as u64) - (1 << 32);
        table[k] = (x >> 16) as u16;
        k += 1;
    }
    table
};

/// The reciprocal `floor((2^64 - 1) / d) - 2^32` (below 2^32) of a normalized divisor `d` (top
/// bit set), with no division: a table seed within 2^-9, two Newton steps
/// `x' = x + x (2^64 - d x) / 2^64` (each squares the relative error; the second leaves a few
/// units of truncation), and exact corrections by the remainder `2^64 - 1 - (2^32 + v) d`, which
/// must lie in `[0, d)`. Over every normalized divisor (the exhaustive test) at most three
/// corrections are taken.
#[inline]
pub fn reciprocal_word(d: u32) -> u32 {
    let d = d | 1 << 31; // normalized by contract; a divisor below 2^31 is taken as d + 2^31
    let mut y = (RECIPROCAL_SEED[((d >> 23) & 0xff) as usize] as u32) << 16;
    for _ in 0..2 {
        // e = 2^64 - d (2^32 + y), true value within 2^56 in magnitude (relative error of y below
        // 2^-8), so its residue modulo 2^64 read as i64 is exact; its top word fits i32.
        let e = 0u64
            .wrapping_sub((d as u64) << 32)
            .wrapping_sub(mul_u32_wide(d, y)) as i64;
        let eh = (e >> 32) as i32;
        // y + (2^32 + y) e / 2^64, the product by y from e's top word (|y eh| < 2^57): off by a
        // unit or two, which the corrections take up.
        let next = y as i64 + eh as i64 + (mul_i64_i32(y as i64, eh) >> 32);
        y = next.clamp(0, u32::MAX as i64) as u32;
    }
    // The remainder 2^64 - 1 - (2^32 + y) d, exact: within a few d of [0, d).
    let mut r = u64::MAX
        .wrapping_sub((d as u64) << 32)
        .wrapping_sub(mul_u32_wide(d, y)) as i64;
    while r < 0 {
        y -= 1;
        r += d as i64;
    }
    while r >= d as i64 {
        y += 1;
        r -= d as i64;
    }
    y
}

/// A divisor `d > 0` used for several divisions: on 32-bit targets it keeps `d` normalized
/// (shifted until its top bit is set) and its reciprocal `v = floor((2^64 - 1) / d) - 2^32`, so
/// that each quotient below 2^32 costs one widening product and a few corrections instead of a
/// long division (Moller and Granlund, "Improved division by invariant integers", 2011,
/// algorithm 4). The vertex stage divides by each vertex's depth three times. On 64-bit targets
/// it is the native division. Both give the exact quotient.
#[derive(Clone, Copy, Debug)]
pub struct Divisor {
    d: u32,
    /// `d` shifted left by `shift`, its top bit set.
    normalized: u32,
    shift: u32,
    /// The reciprocal of `normalized` (the divisions of 32-bit targets only).
    v: u32,
}

impl Divisor {
    /// The divisor 1.
    pub const ONE: Divisor = Divisor {
        d: 1,
        normalized: 1 << 31,
        shift: 31,
        v: u32::MAX, // floor((2^64 - 1) / 2^31) - 2^32
    };

    /// The divisor `d`, or `None` for 0. On 32-bit targets computing the reciprocal takes one
    /// long division; where the native division serves it is not computed.
    #[inline]
    pub fn new(d: u32) -> Option<Divisor> {
        if cfg!(target_pointer_width = "64") {
            (d != 0).then_some(Divisor {
                d,
                normalized: 0,
                shift: 0,
                v: 0,
            })
        } else {
            Divisor::with_reciprocal(d)
        }
    }

    /// [`Divisor::new`] with the reciprocal, on every target.
    #[inline]
    fn with_reciprocal(d: u32) -> Option<Divisor> {
        if d == 0 {
            return None;
        }
        let shift = leading_zeros_u32(d);
        let normalized = d << shift;
        // floor((2^64 - 1) / n) - 2^32 = floor(((2^32 - 1 - n) 2^32 + 2^32 - 1) / n), whose
        // high word 2^32 - 1 - n is below n (n >= 2^31): a quotient below 2^32. With a divide
        // instruction the long division is the cheaper (Newton's steps put 0.6 % on the
        // Cortex-M3's Gouraud frame); without one (ARMv6-M), Newton's steps are (3.4 % off the
        // M0's Phong frame).
        let v = if cfg!(armv6m) {
            reciprocal_word(normalized)
        } else {
            div_u64_by_u32_below(!normalized, u32::MAX, normalized)
        };
        Some(Divisor {
            d,
            normalized,
            shift,
            v,
        })
    }

    /// `floor(n / d)`, exact for every `n`.
    #[inline]
    pub fn divide(&self, n: u64) -> u64 {
        if cfg!(target_pointer_width = "64") {
            n / self.d as u64
        } else {
            self.divide_narrow(n)
        }
    }

    /// [`Divisor::divide`] by the reciprocal (what 32-bit targets run; tested on the host with
    /// [`Divisor::with_reciprocal`]). A quotient of 2^32 or more takes the long division.
    #[inline]
    fn divide_narrow(&self, n: u64) -> u64 {
        if n >> 32 >= self.d as u64 {
            return div_u64_u32_narrow(n, self.d);
        }
        // n < d 2^32, so n 2^shift < normalized 2^32 < 2^64: the high word is below the divisor.
        let u = shl_u64(n, self.shift);
        let (u1, u0) = ((u >> 32) as u32, u as u32);
        let d = self.normalized;
        // (q1, q0) = v u1 + u: a two-word sum, modulo 2^64 (the algorithm's own wrap).
        let q = mul_u32_wide(self.v, u1).wrapping_add(u);
        let (mut q1, q0) = (((q >> 32) as u32).wrapping_add(1), q as u32);
        let mut r = u0.wrapping_sub(q1.wrapping_mul(d));
        if r > q0 {
            q1 = q1.wrapping_sub(1);
            r = r.wrapping_add(d);
        }
        if r >= d {
            q1 += 1;
        }
        q1 as u64
    }
}

/// `floor(n / d)` for `d > 0` from 32-bit divisions only: the high word by `d`, then the
/// remainder and the low word by long division in base 2^16 with a normalized divisor
/// (Knuth's algorithm D, as in Hacker's Delight's `divlu`). Exact for every `n` and `d > 0`.
pub fn div_u64_u32_narrow(n: u64, d: u32) -> u64 {
    let (hi, lo) = ((n >> 32) as u32, n as u32);
    let (q_hi, r_hi) = (hi / d, hi % d);
    ((q_hi as u64) << 32) | div_u64_by_u32_below(r_hi, lo, d) as u64
}

/// `(u1 2^32 + u0) / v` for `u1 < v` (so the quotient fits 32 bits).
fn div_u64_by_u32_below(u1: u32, u0: u32, v: u32) -> u32 {
    if u1 == 0 {
        return u0 / v;
    }
    const B: u32 = 1 << 16;
    // Normalize: v's top bit set (s < 32 since v > u1 >= 1); u shifted alike (no overflow out of
    // the 64 bits, because u1 < v).
    let s = leading_zeros_u32(v);
    let v = v << s;
    let (vn1, vn0) = (v >> 16, v & 0xffff);
    let un32 = (u1 << s) | if s == 0 { 0 } else { u0 >> (32 - s) };
    let un10 = u0 << s;
    let (un1, un0) = (un10 >> 16, un10 & 0xffff);
    // One base-2^16 digit: estimate from the top two digits, correct at most twice.
    let digit = |un: u32, next: u32| -> u32 {
        let mut q = un / vn1;
        let mut rhat = un - q * vn1; // < vn1 < 2^16
        while q >= B || q * vn0 > (rhat << 16 | next) {
            q -= 1;
            rhat += vn1;
            if rhat >= B {
                break;
            }
        }
        q
    };
    let q1 = digit(un32, un1);
    // The partial remainder (below v) in wrapping arithmetic: the true value fits 32 bits.
    let un21 = (un32 << 16)
        .wrapping_add(un1)
        .wrapping_sub(q1.wrapping_mul(v));
    let q0 = digit(un21, un0);
    q1 << 16 | q0
}

/// `a / b` rounded toward zero (Rust's `/` on `i64`), for `b > 0` and `a > i64::MIN`.
#[inline]
pub fn div_i64_u32(a: i64, b: u32) -> i64 {
    // |a| / b < 2^63, then the sign without a branch: m is 0 or -1.
    let q = div_u64_u32(a.unsigned_abs(), b) as i64;
    let m = a >> 63;
    (q ^ m) - m
}

/// `ceil(a / b)` for `b > 0` and `a > i64::MIN`.
#[inline]
pub fn ceil_div(a: i64, b: u32) -> i64 {
    #[cfg(target_pointer_width = "64")]
    {
        let q = a.div_euclid(b as i64);
        q + (q * b as i64 != a) as i64
    }
    #[cfg(not(target_pointer_width = "64"))]
    {
        ceil_div_narrow(a, b)
    }
}

/// [`ceil_div`] from [`div_u64_u32`] (unsigned divisions only).
#[inline]
pub fn ceil_div_narrow(a: i64, b: u32) -> i64 {
    if a > 0 {
        let q = div_u64_u32(a as u64, b) as i64;
        q + (q * b as i64 != a) as i64
    } else {
        -(div_u64_u32(a.unsigned_abs(), b) as i64)
    }
}

/// A xorshift64 generator for the sweeps in this crate's tests.
#[cfg(test)]
pub(crate) fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// `mul_shr_high` is the 64-bit product shifted, for every shift it takes, at the ends of
    /// its factors' ranges and over random ones.
    #[test]
    fn mul_shr_high_is_the_shifted_product() {
        let mut next = xorshift(0x3c6e_f372_fe94_f82b);
        let ends = [0, 1, -1, (1 << 30) - 1, -(1 << 30) + 1, 1 << 29, -(1 << 29)];
        let others = [0, 1, -1, i32::MAX, i32::MIN, 1 << 30, -(1 << 30)];
        for s in 31..=63 {
            let randoms = (0..2000).map(|_| {
                let a = ((next() as i32) >> 1).clamp(-(1 << 30) + 1, (1 << 30) - 1); // |a| < 2^30
                (a, next() as i32)
            });
            let edges = ends
                .iter()
                .flat_map(|&a| others.iter().map(move |&b| (a, b)));
            for (a, b) in edges.chain(randoms) {
                assert_eq!(
                    mul_shr_high(a, b, s),
                    shr_i64(mul_wide(a, b), s),
                    "{a} {b} {s}"
                );
            }
        }
    }

    /// The table-based leading-zero count (ARMv6-M) against the instruction: every single bit,
    /// every bit with all lower ones set, and random values.
    #[test]
    fn narrow_leading_zeros_are_exact() {
        let mut next = xorshift(0x243f_6a88_85a3_08d3);
        let values = (0..32)
            .flat_map(|b| [1u32 << b, (2u32 << b).wrapping_sub(1)])
            .chain([0, u32::MAX])
            .chain((0..100_000).map(|_| (next() >> (next() % 64)) as u32));
        for x in values {
            assert_eq!(leading_zeros_u32_narrow(x), x.leading_zeros(), "{x:#x}");
            for y in [x as u64, (x as u64) << 32, ((x as u64) << 32) | 1] {
                assert_eq!(leading_zeros_u64_narrow(y), y.leading_zeros(), "{y:#x}");
                if y != 0 {
                    let lz = y.leading_zeros();
                    let want = (((y << lz) >> 32) as u32, lz);
                    assert_eq!(leading_word_narrow(y), want, "{y:#x}");
                    assert_eq!(leading_word(y), want, "{y:#x}");
                }
            }
        }
        // Any bit length.
        let mut next = xorshift(0x1319_8a2e_0370_7344);
        for _ in 0..100_000 {
            let y = next() >> (next() % 64) | 1;
            let lz = y.leading_zeros();
            let want = (((y << lz) >> 32) as u32, lz);
            assert_eq!(leading_word_narrow(y), want, "{y:#x}");
        }
    }

    /// The 16-bit-halves products (ARMv6-M) against the native widening ones, at the edges and
    /// over random factors.
    #[test]
    fn narrow_multiplies_are_exact() {
        let edges = [
            0,
            1,
            -1,
            2,
            0xffff,
            0x10000,
            i32::MAX,
            i32::MIN,
            i32::MIN + 1,
            -0x10000,
        ];
        for &a in &edges {
            for &b in &edges {
                assert_eq!(
                    mul_i64_i32_narrow(a as i64, b),
                    a as i64 * b as i64,
                    "{a} {b}"
                );
                let (ua, ub) = (a as u32, b as u32);
                assert_eq!(
                    mul_u32_wide_narrow(ua, ub),
                    ua as u64 * ub as u64,
                    "{ua} {ub}"
                );
            }
            for &b in &edges {
                assert_eq!(mul_wide_narrow(a, b), a as i64 * b as i64, "{a} {b}");
            }
            for c in [0, 1, -1, 0x7fff, -0x8000, -0x7fff, 0x100] {
                assert_eq!(mul_i32_i16_narrow(a, c), a as i64 * c as i64, "{a} {c}");
            }
        }
        for &a in &[
            0i64,
            1,
            -1,
            i64::MAX,
            i64::MIN,
            1 << 32,
            -(1 << 32),
            0xffff_ffff,
        ] {
            for &b in &edges {
                assert_eq!(
                    mul_i64_i32_narrow(a, b),
                    a.wrapping_mul(b as i64),
                    "{a} {b}"
                );
            }
            for c in [0, 1, -1, 0x7fff, -0x8000, -0x7fff, 0x100] {
                assert_eq!(
                    mul_i64_i16_narrow(a, c),
                    a.wrapping_mul(c as i64),
                    "{a} {c}"
                );
            }
        }
        let mut next = xorshift(0x0123_4567_89ab_cdefu64);
        for _ in 0..1_000_000 {
            let (x, y) = (
                next() as i64 >> (next() % 64),
                next() as i32 >> (next() % 32),
            );
            assert_eq!(
                mul_i64_i32_narrow(x, y),
                x.wrapping_mul(y as i64),
                "{x} {y}"
            );
            assert_eq!(mul_i64_i32(x, y), x.wrapping_mul(y as i64));
            let z = y as i16;
            assert_eq!(
                mul_i64_i16_narrow(x, z),
                x.wrapping_mul(z as i64),
                "{x} {z}"
            );
            assert_eq!(mul_i64_i16(x, z), x.wrapping_mul(z as i64));
            let (x, y) = (next(), next());
            let (a, b) = ((x as i32) >> (x >> 59), (y as i32) >> (y >> 59));
            assert_eq!(
                mul_i64_i32_narrow(a as i64, b),
                a as i64 * b as i64,
                "{a} {b}"
            );
            assert_eq!(mul_wide(a, b), a as i64 * b as i64);
            assert_eq!(mul_wide_narrow(a, b), a as i64 * b as i64, "{a} {b}");
            let c = b as i16;
            assert_eq!(mul_i32_i16_narrow(a, c), a as i64 * c as i64, "{a} {c}");
            assert_eq!(mul_i32_i16(a, c), a as i64 * c as i64);
            let (ua, ub) = (x as u32, y as u32);
            assert_eq!(
                mul_u32_wide_narrow(ua, ub),
                ua as u64 * ub as u64,
                "{ua} {ub}"
            );
        }
    }

    #[test]
    fn isqrt_exact_on_edges() {
        for x in [
            0u64,
            1,
            2,
            3,
            4,
            15,
            16,
            17,
            u32::MAX as u64,
            u64::MAX,
            (1 << 62) - 1,
        ] {
            let r = isqrt_u64(x) as u64;
            assert!(r * r <= x);
            assert!((r + 1).checked_mul(r + 1).is_none_or(|sq| sq > x));
        }
    }

    /// The digit-by-digit root against the library's, at every square and its neighbours of
    /// each bit length and on random values.
    #[test]
    fn isqrt_is_the_library_root() {
        let mut next = xorshift(0xa409_3822_299f_31d0);
        let squares = (0..32).flat_map(|b| {
            let r = (1u64 << b) + (b as u64 * 0x9e37) % (1 << b);
            [r * r - 1, r * r, r * r + 1, (1u64 << (2 * b)) - 1]
        });
        let random = (0..200_000).map(|_| next() >> (next() % 64));
        for x in squares.chain(random).chain([u64::MAX, u64::MAX - 1]) {
            assert_eq!(isqrt_u64_digits(x), x.isqrt() as u32, "{x}");
            assert_eq!(isqrt_u64(x), x.isqrt() as u32, "{x}");
        }
    }

    #[test]
    fn normalize_coarse_worst_error() {
        let mut worst = 0.0f64;
        for i in 1..20000i32 {
            let v = [i * 977 % 65536 - 32768, i * 331 % 4096 - 2048, i];
            let u = normalize_q15_coarse(v).unwrap();
            let l = (v.iter().map(|&c| (c as f64).powi(2)).sum::<f64>()).sqrt();
            for k in 0..3 {
                worst = worst.max((u[k] as f64 / 32768.0 - v[k] as f64 / l).abs());
            }
        }
        std::println!("normalize_q15_coarse worst error {worst:e}");
        assert!(worst < 2f64.powi(-9), "worst {worst:e}");
    }

    /// `normalize_q15` against f64: random vectors of every magnitude, and the edges of its
    /// ranges (every bit length along each axis and on the diagonals, magnitudes that round up
    /// to 2^15, sums of squares on either side of 2^30), with overflow checks on.
    #[test]
    fn normalize_q15_sweep() {
        let (mut worst, mut worst_len) = (0.0f64, 0.0f64);
        let mut check = |v: [i32; 3]| {
            let Some(u) = normalize_q15(v) else {
                assert_eq!(v, [0, 0, 0]);
                return;
            };
            assert!(u.iter().all(|c| c.abs() <= UNIT15), "{v:?} -> {u:?}");
            let f = v.map(|c| c as f64);
            let l = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            for k in 0..3 {
                worst = worst.max((u[k] as f64 - f[k] / l * 32768.0).abs());
            }
            let g = u.map(|c| c as f64 / 32768.0);
            worst_len =
                worst_len.max(((g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt() - 1.0).abs());
        };
        let mut next = xorshift(0x1234_5678_9abc_def0u64);
        for i in 0..400_000 {
            let mag = (i % 32) as u32 + 1; // magnitudes 2^1..2^32
            let mut c = || (next() as i64 >> (64 - mag)) as i32;
            check([c(), c(), c()]);
        }
        for b in 0..32 {
            let top = 1i64 << b;
            for m in [top, top + 1, 2 * top - 1, 2 * top - 2, (3 * top) / 2] {
                let m = m.min(i32::MAX as i64) as i32;
                for sign in [1, -1] {
                    let c = m * sign;
                    for v in [
                        [c, 0, 0],
                        [0, c, 0],
                        [0, 0, c],
                        [c, c, c],
                        [c, -c, 1],
                        [c, 1, 1],
                    ] {
                        check(v);
                    }
                }
            }
        }
        for v in [
            [i32::MIN, i32::MIN, i32::MIN],
            [i32::MIN, 0, 0],
            [i32::MAX, 0, 0],
            [i32::MAX, i32::MIN, i32::MAX],
            [1, 0, 0],
            [0, 0, -1],
            [32767, 181, 0], // s just above 2^30 with the largest at 2^15 - 1
            [32768, 181, 0], // and at 2^15 (y at its bound)
            [-32768, 0, 1],
            [23170, 23170, 0], // s just below 2^30
            [23171, 23171, 0],
        ] {
            check(v);
        }
        std::println!("normalize_q15 worst error {worst} units of 2^-15, length {worst_len:e}");
        assert!(worst <= 3.0, "worst {worst}");
        assert!(worst_len <= 2f64.powi(-14), "length {worst_len:e}");
        assert!(normalize_q15([0, 0, 0]).is_none());
    }

    /// `normalize_q15_wide` is `normalize_q15_steps` for components below 2^31 (both ends of
    /// the word test included), and within the same bound of f64 for wider ones, up to the
    /// extremes of `i64`, at both precisions.
    #[test]
    fn normalize_q15_wide_sweep() {
        let mut worst = 0.0f64;
        let mut next = xorshift(0x0bad_5eed_dead_beefu64);
        let ends = [
            (1i64 << 31) - 1,
            1 << 31,
            -(1 << 31) + 1,
            -(1 << 31),
            i64::MAX,
            i64::MIN,
            1,
            0,
        ];
        let ends = ends.into_iter().flat_map(|a| ends.map(move |b| [a, b, 7]));
        let random = (0..400_000).map(|i| {
            let mag = (i % 64) as u32 + 1; // magnitudes 2^1..2^64
            [0; 3].map(|_| next() as i64 >> (64 - mag))
        });
        for v in ends.chain(random) {
            for interpolated in [true, false] {
                let got = normalize_q15_wide(v, interpolated);
                if v.iter().all(|c| c.unsigned_abs() < 1 << 31) {
                    let narrow = normalize_q15_steps(v.map(|c| c as i32), interpolated);
                    assert_eq!(got, narrow, "{v:?}");
                }
                let Some(u) = got else {
                    assert_eq!(v, [0, 0, 0]);
                    continue;
                };
                if !interpolated {
                    continue; // the coarse error is the table's (normalize_coarse_worst_error)
                }
                assert!(u.iter().all(|c| c.abs() <= UNIT15), "{v:?} -> {u:?}");
                let f = v.map(|c| c as f64);
                let l = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
                for k in 0..3 {
                    worst = worst.max((u[k] as f64 - f[k] / l * 32768.0).abs());
                }
            }
        }
        std::println!("normalize_q15_wide worst error {worst} units of 2^-15");
        assert!(worst <= 3.0, "worst {worst}");
    }

    /// The 32-bit quotient path is the 64-bit product's, for random factors of every size and
    /// the ends of its range (r at 2^16, 2^16 + 1 and 2^17, v near 2^31, shifts 0 to 63).
    #[test]
    fn quotient_q16_narrow_is_the_wide_product() {
        let mut next = xorshift(0x3c6e_f372_fe94_f82bu64);
        let want = |v: u32, r: u32, sh: u32| ((v as u64 * r as u64) >> sh).min(1 << 16) as u32;
        let ends_v = [0, 1, 0xffff, 0x1_0000, (1 << 31) - 1, (1 << 30) + 12345];
        let ends_r = [
            0,
            1,
            1 << 16,
            (1 << 16) + 1,
            (1 << 17) - 1,
            1 << 17,
            (1 << 17) + 1,
            u32::MAX,
        ];
        for &v in &ends_v {
            for &r in &ends_r {
                for sh in 0..64 {
                    assert_eq!(
                        quotient_q16_narrow(v, r, sh),
                        want(v, r, sh),
                        "{v} {r} {sh}"
                    );
                }
            }
        }
        for _ in 0..1_000_000 {
            let v = (next() as u32) >> (1 + next() % 31);
            let r = match next() % 2 {
                0 => (1 << 16) + 1 + (next() % (1 << 16)) as u32,
                _ => next() as u32 >> (next() % 32),
            };
            let sh = (next() % 64) as u32;
            assert_eq!(
                quotient_q16_narrow(v, r, sh),
                want(v, r, sh),
                "{v} {r} {sh}"
            );
            assert_eq!(quotient_q16(v, r, sh), want(v, r, sh), "{v} {r} {sh}");
        }
    }

    /// The division-free reciprocal is the division's quotient for every divisor it takes, with
    /// at most three corrections.
    #[test]
    fn reciprocal_half_word_every_divisor() {
        for q in 1u32 << 15..1 << 16 {
            assert_eq!(reciprocal_half_word_narrow(q), u32::MAX / q, "{q}");
            assert_eq!(reciprocal_half_word(q), u32::MAX / q, "{q}");
            // The estimate before the corrections.
            let j = (q >> 7) as usize - 256;
            let (lo, hi) = (RECIPROCAL_KNOTS[j] as i64, RECIPROCAL_KNOTS[j + 1] as i64);
            let r = (1 << 16) + lo - (((lo - hi) * (q & 127) as i64 + 64) >> 7);
            assert!((r - (u32::MAX / q) as i64).abs() <= 3, "{q}: estimate {r}");
        }
    }

    /// The 32-bit targets' 128-bit division gives `/`'s quotient: at the ends of the range, for
    /// every sign, and over random operands of every pair of bit lengths.
    #[test]
    fn div_i128_narrow_matches_native_division() {
        let ends = [
            1,
            2,
            3,
            7,
            1 << 64,
            (1 << 64) - 1,
            i128::MAX,
            i128::MAX - 1,
            i128::MIN + 1,
        ];
        for &a in &ends {
            for &b in &ends {
                for (n, d) in [(a, b), (-a, b), (a, -b), (-a, -b), (0, b)] {
                    assert_eq!(div_i128_narrow(n, d), n / d, "{n} / {d}");
                }
            }
            assert_eq!(div_i128_narrow(a, i128::MIN), 0);
        }
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut wide = || ((next() as u128) << 64 | next() as u128) as i128;
        for case in 0..200_000u32 {
            // Magnitudes below 2^(bits) for bit lengths 1..=127, both signs.
            let (bn, bd) = (1 + case % 127, 1 + (case / 127) % 127);
            let n = wide() >> (128 - bn);
            let d = wide() >> (128 - bd);
            if d == 0 {
                continue;
            }
            assert_eq!(div_i128_narrow(n, d), n / d, "{n} / {d}");
        }
    }

    #[test]
    fn normalize_q30_i64_sweep() {
        let mut worst = 0.0f64;
        let mut next = xorshift(0x0bad_cafe_dead_beefu64);
        for i in 0..100_000 {
            let mag = (i % 63) as u32 + 1;
            let mut c = || (next() as i64) >> (64 - mag);
            let v = [c(), c(), c()];
            let Some(u) = normalize_q30_i64(v) else {
                assert_eq!(v, [0, 0, 0]);
                continue;
            };
            let l = ((v[0] as f64).powi(2) + (v[1] as f64).powi(2) + (v[2] as f64).powi(2)).sqrt();
            for k in 0..3 {
                let want = v[k] as f64 / l * 2f64.powi(30);
                worst = worst.max((u[k] as f64 - want).abs());
            }
        }
        let u = normalize_q30_i64([i64::MIN, i64::MAX, 0]).unwrap();
        assert!(u.iter().all(|c| c.abs() <= 1 << 30));
        std::println!("normalize_q30_i64 worst error {worst} units of 2^-30");
        assert!(worst <= 3.0, "worst {worst}");
    }

    #[test]
    fn log_and_exp_knots_are_exact() {
        for (i, &k) in LOG2_KNOTS.iter().enumerate() {
            let want = (1.0 + i as f64 / 64.0).log2() * 2f64.powi(30);
            assert!((k as f64 - want).abs() <= 0.5 + 1e-6, "log {i}: {k} {want}");
        }
        for (j, &k) in EXP2_KNOTS.iter().enumerate() {
            let want = 2f64.powf(-(j as f64) / 64.0) * 2f64.powi(31);
            assert!((k as f64 - want).abs() <= 0.5 + 1e-6, "exp {j}: {k} {want}");
        }
        assert_eq!((LOG2_KNOTS[0], LOG2_KNOTS[64]), (0, 1 << 30));
        assert_eq!((EXP2_KNOTS[0], EXP2_KNOTS[64]), (1 << 31, 1 << 30));
    }

    /// `pow_frac_q30` against f64 over its whole input range: every bit length of `x`, dense
    /// near 0 and 1, and fractions from 2^-16 to 1 - 2^-16.
    #[test]
    fn pow_frac_sweep() {
        let mut next = xorshift(0x6a09_e667_f3bc_c909u64);
        let mut worst_rel = 0.0f64;
        let mut worst_abs = 0.0f64;
        let fracs = [1u32, 2, 655, 6554, 16384, 32768, 49152, 58982, 65534, 65535];
        for case in 0..400_000u32 {
            let x = match case % 4 {
                0 => (next() % (1 << 30)) as u32,
                1 => (1 << 30) - (next() % 4096) as u32,
                2 => (next() % 4096) as u32,
                _ => ((next() % (1 << 30)) >> (next() % 30)) as u32,
            };
            let f = if case % 3 == 0 {
                fracs[(case as usize / 3) % fracs.len()]
            } else {
                (next() % 65535) as u32 + 1
            };
            let got = pow_frac_q30(x, f) as f64 / 2f64.powi(30);
            let want = (x as f64 / 2f64.powi(30)).powf(f as f64 / 65536.0);
            let err = (got - want).abs();
            worst_abs = worst_abs.max(err);
            worst_rel = worst_rel.max((err - 2f64.powi(-30)).max(0.0) / want.max(1e-300));
            assert!(got <= 1.0);
        }
        std::println!("pow_frac_q30 worst relative error {worst_rel:e} (absolute {worst_abs:e})");
        assert!(worst_rel < 5e-5, "relative {worst_rel:e}");
        assert_eq!(pow_frac_q30(0, 32768), 0);
        assert_eq!(pow_frac_q30(1 << 30, 32768), 1 << 30);
        // sqrt(1/4) = 1/2 and (1/2)^(1/2) = 1/sqrt 2, to the last bit or so.
        assert!(pow_frac_q30(1 << 28, 32768).abs_diff(1 << 29) <= 1);
        assert!(pow_frac_q30(1 << 29, 32768).abs_diff(759_250_125) <= 8);
    }

    #[test]
    fn powi_sweep() {
        for n in [0u32, 1, 2, 3, 5, 8, 13, 50, 200, 1000, 65535] {
            let mut worst_n = 0.0f64;
            for k in 0..=4096u32 {
                let x = ((k as u64) << 30) / 4096;
                let got = powi_q30(x as u32, n) as f64 / 2f64.powi(30);
                let want = (x as f64 / 2f64.powi(30)).powi(n as i32);
                worst_n = worst_n.max((got - want).abs());
            }
            std::println!("powi_q30 n={n} worst absolute error {worst_n:e}");
            assert!(
                worst_n <= n.max(1) as f64 * 2f64.powi(-31),
                "n {n}: {worst_n:e}"
            );
        }
        assert_eq!(powi_q30(0, 0), 1 << 30);
        assert_eq!(powi_q30(1 << 30, 200), 1 << 30);
    }

    #[test]
    fn ceil_div_signs() {
        assert_eq!(ceil_div(7, 2), 4);
        assert_eq!(ceil_div(-7, 2), -3);
        assert_eq!(ceil_div(6, 2), 3);
        assert_eq!(ceil_div(-6, 2), -3);
        assert_eq!(ceil_div(0, 5), 0);
        assert_eq!(div_i64_u32(-7, 2), -3);
        assert_eq!(div_i64_u32(-(1 << 62), 3), -(1 << 62) / 3);
        // The 32-bit targets' versions agree with the native ones.
        let mut next = xorshift(0x1234_5678_9abc_def1);
        for _ in 0..200_000 {
            let a = (next() as i64) >> (next() % 63);
            let b = ((next() >> (next() % 64)) as u32).max(1);
            let q = a.div_euclid(b as i64);
            let ceil = if q * b as i64 == a { q } else { q + 1 };
            assert_eq!(ceil_div_narrow(a, b), ceil, "{a} {b}");
        }
    }

    /// The 32-bit-only division against the native one: edges of both operands, every
    /// normalization shift, and random operands of every bit length.
    #[test]
    fn narrow_division_is_exact() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let edges = [
            0u64,
            1,
            2,
            0xffff,
            0x1_0000,
            0xffff_ffff,
            1 << 32,
            u64::MAX,
            u64::MAX - 1,
        ];
        let mut cases: std::vec::Vec<(u64, u32)> = std::vec::Vec::new();
        for &n in &edges {
            for d in [
                1u32,
                2,
                3,
                0xffff,
                0x1_0000,
                0x1_0001,
                0x8000_0000,
                u32::MAX,
            ] {
                cases.push((n, d));
            }
        }
        for _ in 0..1_000_000 {
            let n = next() >> (next() % 64);
            let d = ((next() >> (next() % 64)) as u32).max(1);
            cases.push((n, d));
            // Quotients whose digit estimates need correcting: n just below a multiple of d.
            let m = (d as u64).wrapping_mul(next() >> 32);
            cases.push((m.wrapping_sub(1), d));
        }
        for (n, d) in cases {
            assert_eq!(div_u64_u32_narrow(n, d), n / d as u64, "{n} / {d}");
        }
    }

    /// The 32-bit-piece shifts against the plain 64-bit ones, for every shift count.
    #[test]
    fn narrow_shifts_match() {
        let mut next = xorshift(0x510e_527f_ade6_82d1);
        for _ in 0..20_000 {
            let a = next() >> (next() % 64);
            for s in 0..64 {
                assert_eq!(shr_i64_narrow(a as i64, s), (a as i64) >> s, "{a} >> {s}");
                assert_eq!(
                    shr_i64_narrow(-(a as i64), s),
                    -(a as i64) >> s,
                    "-{a} >> {s}"
                );
                assert_eq!(shl_u64_narrow(a, s), a << s, "{a} << {s}");
            }
        }
    }

    /// [`reciprocal_word`] against the native division: every 1021st normalized divisor, both
    /// ends, and each seed bucket's ends.
    #[test]
    fn reciprocal_word_is_exact() {
        let ds = (0..1u32 << 31)
            .step_by(1021)
            .map(|k| (1 << 31) | k)
            .chain([1 << 31, u32::MAX])
            .chain((0..256u32).flat_map(|k| {
                let lo = (256 + k) << 23;
                [lo, lo.wrapping_sub(1).max(1 << 31), lo + 1]
            }));
        for d in ds {
            let v = (u64::MAX / d as u64 - (1 << 32)) as u32;
            assert_eq!(reciprocal_word(d), v, "d = {d:#x}");
            // The half-range reciprocal the planes take from it (see `raster::planes`).
            assert_eq!((1 << 32 | v as u64) >> 1, (u64::MAX >> 1) / d as u64);
        }
    }

    /// All 2^31 normalized divisors (24 s in a release build on this machine):
    /// `cargo test --release -p fixshade-core reciprocal_word_every -- --ignored`.
    #[test]
    #[ignore]
    fn reciprocal_word_every_divisor() {
        for d in (1u32 << 31)..=u32::MAX {
            let v = (u64::MAX / d as u64 - (1 << 32)) as u32;
            assert_eq!(reciprocal_word(d), v, "d = {d:#x}");
        }
    }

    /// Division by a reciprocal against the native division: every divisor class, dividends
    /// whose quotients are just below and above 2^32, and exact multiples (the corrections).
    #[test]
    fn divisor_divides_exactly() {
        let mut next = xorshift(0x3c6e_f372_fe94_f82b);
        assert!(Divisor::new(0).is_none() && Divisor::with_reciprocal(0).is_none());
        let one = Divisor::with_reciprocal(1).unwrap();
        let c = Divisor::ONE;
        assert_eq!(
            (one.d, one.normalized, one.shift, one.v),
            (c.d, c.normalized, c.shift, c.v)
        );
        for round in 0..200_000u32 {
            let d = match round % 4 {
                0 => ((next() >> (next() % 64)) as u32).max(1),
                1 => [1, 2, 3, 0x8000_0000, 0x8000_0001, u32::MAX][round as usize / 4 % 6],
                _ => (next() as u32 >> (next() % 32)).max(1),
            };
            let div = Divisor::with_reciprocal(d).unwrap();
            let q = next() >> (next() % 64);
            let m = (d as u64).wrapping_mul(q & 0xffff_ffff);
            let big = ((d as u64) << 32).wrapping_sub(1 + next() % 3);
            for n in [
                next() >> (next() % 64),
                m,
                m.wrapping_sub(1),
                m.wrapping_add(1),
                big,
                u64::MAX,
                0,
            ] {
                assert_eq!(div.divide_narrow(n), n / d as u64, "{n} / {d}");
                assert_eq!(
                    Divisor::new(d).unwrap().divide(n),
                    n / d as u64,
                    "{n} / {d}"
                );
            }
        }
    }
}
