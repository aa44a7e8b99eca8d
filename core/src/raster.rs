//! Stage 5: scanline triangle filling with exact edges and interpolation planes.
//!
//! Screen positions are Q.12 pixels below 2^27 in magnitude (the guard band). A row `j` is
//! sampled at `y = j + 0.5`; on it, an edge's crossing `x` is an exact rational, and the first
//! pixel at or right of it is `ceil(x - 0.5)`, stepped from row to row with an integer
//! quotient and remainder (no drift). Rows are drawn for `y_top <= j + 0.5 < y_bottom` and
//! pixels for `x_left <= i + 0.5 < x_right`: the top-left rule, so triangles sharing an edge
//! never both draw, nor both miss, a pixel. A small triangle (a few pixels across, as most of a
//! dense mesh's are) takes the same spans from its three edge functions at each row's first
//! pixel centre instead of the walk down its edges, with the rule written per edge
//! (`small_runs`).
//!
//! Each interpolated quantity is a plane `v(x, y)` over the screen, made as `v * 2^F` with
//! `i64` base and steps (`F = PLANE_FRACTION`). Values at drawn pixel centres are convex
//! combinations of the vertex values (below 2^31), so the true accumulator is below 2^55; the
//! base and steps are kept modulo 2^64 (within the error `planes` states), and wrapping
//! arithmetic gives the value wherever a pixel is drawn, even when a sliver's gradient is huge.
//! Plane 0, the depth, is stepped in that form (its key needs the fraction). The others, the
//! attributes, are stepped in whole units in wrapping `i32`, their base and steps rounded from
//! the `i64` ones (kept modulo 2^64, so modulo 2^32 after the shift): that adds at most half a
//! unit a step, and it takes one 32-bit add a pixel and one 32-bit product an axis at a span's
//! start where the `i64` form takes several (a Cortex-M0 has no 64-bit product). Their vertex
//! values are below 2^30 (see `render`), so at a drawn pixel the value is below 2^31 and the
//! wrapped `i32` holds it. Relative to a triangle's largest value that costs `D 2^-31` at `D`
//! steps from the origin; where a triangle's depths differ much (its farthest corner's values
//! `2^-r` of its nearest's) the far values lose `r` bits more. Such a deep triangle's spans are
//! cut into chunks (`chunk`) whose depths differ by at most a factor of 2, each with its own
//! `i32` planes scaled up from the `i64` ones.

use crate::camera::SUBPIXEL_BITS;
use crate::fixmath::{
    bit_length, ceil_div, div_u64_u32, mul_i64_i16, mul_i64_i32, mul_u32_wide, mul_wide,
    reciprocal_word, shr_i64,
};

/// Fraction bits of the plane accumulators.
pub(crate) const PLANE_FRACTION: u32 = 24;

/// A pixel index (a row or a column), below 2^16 in magnitude (the guard band), in the machine's
/// word: `i32` on a Cortex-M, `i64` on a desktop, so that it takes one register and indexes a
/// buffer with no conversion on either.
pub(crate) type Pixel = isize;

/// One pixel in screen units (Q.12).
pub const ONE: i64 = 1 << SUBPIXEL_BITS;
const HALF: i64 = ONE / 2;

/// A vertex to fill: screen position in Q.12 and `N` plane values (each `|v| < 2^31`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RasterVertex<const N: usize> {
    pub x: i32,
    pub y: i32,
    pub values: [i32; N],
}

/// Interpolation planes: the value at pixel `(i, j)` is
/// `base + (i - origin.0) * step_x + (j - origin.1) * step_y` (wrapping), with the origin the
/// pixel that holds the first vertex: plane 0 (the depth) in Q.24 (`depth`), planes `1..N` in
/// whole units (`base`, `step_x`, `step_y`, whose entry 0 is unused), and for a deep triangle's
/// chunks (see [`chunk`]) in Q.24 too (`wide`, entry 0 unused). In this order (`repr(C)`): the
/// fields every pixel reads first, within the 124-byte reach of a Cortex-M0 load's offset.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub(crate) struct Planes<const N: usize> {
    /// A pixel index pair, below 2^16 in magnitude (the guard band).
    pub origin: (Pixel, Pixel),
    pub base: [i32; N],
    pub step_x: [i32; N],
    pub step_y: [i32; N],
    /// The depth plane's base, step along x and step along y, Q.24.
    pub depth: [i64; 3],
    /// Each attribute plane's base and steps in Q.24, where asked for (see [`planes`]).
    pub wide: [[i64; 3]; N],
}

/// The planes' values at one pixel: the depth plane in Q.24 (below 2^55 and positive at a drawn
/// pixel) and planes `1..N` in whole units, or units of `2^-g` in a deep triangle's chunk (see
/// [`chunk`]); below 2^31 in magnitude at a drawn pixel either way (`values[0]` unused).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Acc<const N: usize> {
    pub depth: i64,
    pub values: [i32; N],
}

impl<const N: usize> Acc<N> {
    /// Steps one pixel along x.
    #[inline]
    pub fn step_x(&mut self, p: &Planes<N>) {
        self.depth = self.depth.wrapping_add(p.depth[1]);
        for k in 1..N {
            self.values[k] = self.values[k].wrapping_add(p.step_x[k]);
        }
    }

    /// The values `n` pixels along x from `values` (`n` steps of [`Acc::step_x`] from them, in
    /// one product each): planes `1..N` plus `n` steps, modulo 2^32 as the steps wrap.
    #[inline]
    pub fn values_along(values: &[i32; N], p: &Planes<N>, n: i32) -> [i32; N] {
        core::array::from_fn(|k| match k {
            0 => values[0],
            _ => values[k].wrapping_add(p.step_x[k].wrapping_mul(n)),
        })
    }
}

impl<const N: usize> Planes<N> {
    /// No planes yet: every value and step zero.
    pub const ZERO: Self = Planes {
        origin: (0, 0),
        depth: [0; 3],
        wide: [[0; 3]; N],
        base: [0; N],
        step_x: [0; N],
        step_y: [0; N],
    };

    /// The planes' values at the centre of pixel `(i, j)`.
    #[inline]
    pub fn at(&self, i: Pixel, j: Pixel) -> Acc<N> {
        // `(i, j)` is a pixel of the image (at most 8192 a side) and the origin a vertex's pixel,
        // within the guard band's 2^14 pixels of the image's centre: each difference is at most
        // 4096 + 2^14 + 1 in magnitude, so it fits i16.
        let (di, dj) = ((i - self.origin.0) as i16, (j - self.origin.1) as i16);
        let [base, sx, sy] = self.depth;
        let depth = base
            .wrapping_add(mul_i64_i16(sx, di))
            .wrapping_add(mul_i64_i16(sy, dj));
        let (di, dj) = (di as i32, dj as i32);
        // Built in place (zeroing the array first is a library call per span on ARMv6-M).
        let values = core::array::from_fn(|k| {
            self.base[k]
                .wrapping_add(self.step_x[k].wrapping_mul(di))
                .wrapping_add(self.step_y[k].wrapping_mul(dj))
        });
        Acc { depth, values }
    }
}

/// Longest chunk of a deep triangle's span (see [`chunk`]).
const CHUNK: Pixel = 64;

/// The chunk of a deep triangle's span from pixel `(i, j)` to at most `end` (exclusive), with
/// weight shift `s` (see `render::Scale`): planes whose origin is `(i, j)`, with plane 0 as in
/// `p` (the same values along the row) and planes `1..N` in units of `2^-g` (returned), and the
/// chunk's end. The chunk is at most [`CHUNK`] pixels long and its depth values (plane 0,
/// positive at drawn pixels, `D` at `(i, j)` and stepping by `S`) differ by at most a factor of
/// 2: `(n - 1) |S| <= D / 2`. An attribute value is at most 2^16 times the pixel's weight
/// `w = D / 2^(24 + s)` (a convex combination of the corners' attributes times weights, each
/// attribute at most 2^16), so at most `B = 2^16 T / 2^(24 + s)`, below `2^(bitlen(T) - 8 - s)`,
/// with `T` the larger end's `D`: `g = 38 + s - bitlen(T)` (at most 24) keeps every value times
/// 2^g below 2^30. Rounding to units of `2^-g` adds half a unit for the base and each step,
/// `(n + 1) 2^-(g + 1) <= (n + 1) 2^-30 B` at most, and every weight in the chunk is at least
/// `T / 2^(25 + s) = B / 2^17`: an attribute within `(n + 1) 2^-13` units, below 2^-7 (tested
/// by `chunks_keep_deep_triangles_exact`).
#[cold]
#[inline(never)]
pub(crate) fn chunk<const N: usize>(
    p: &Planes<N>,
    (i, j): (Pixel, Pixel),
    end: Pixel,
    s: u32,
    out: &mut Planes<N>,
) -> (Pixel, u32) {
    let (di, dj) = ((i - p.origin.0) as i16, (j - p.origin.1) as i16);
    let depth = wide_value(&p.depth, di, dj);
    let (d, step) = (depth.max(1), p.depth[1]);
    // (n - 1) |S| < 2^(bitlen(D) - 2) <= D / 2 with n - 1 = 2^(bitlen(D) - 2 - bitlen(|S|)).
    let room = bit_length(d as u64) as i32 - 2 - bit_length(step.unsigned_abs()) as i32;
    let n = match room {
        r if r < 0 => 1,
        r if r >= 6 => CHUNK,
        r => 1 + (1 << r),
    }
    .min(end - i);
    // The larger end's depth value (both below 2^55 at drawn pixels).
    let top = d.max(d.wrapping_add(step.wrapping_mul(n as i64 - 1)));
    let g = (38 + s as i32 - bit_length(top as u64) as i32).clamp(0, 24) as u32;
    out.origin = (i, j);
    out.depth = [depth, step, p.depth[2]];
    for k in 1..N {
        (out.base[k], out.step_x[k]) = in_units(&p.wide[k], (di, dj), 24 - g);
    }
    (i + n, g)
}

/// A Q.24 plane `[base, step_x, step_y]` at `(di, dj)` pixels from its origin.
#[inline]
fn wide_value(plane: &[i64; 3], di: i16, dj: i16) -> i64 {
    plane[0]
        .wrapping_add(mul_i64_i16(plane[1], di))
        .wrapping_add(mul_i64_i16(plane[2], dj))
}

/// A Q.24 plane's value at `(di, dj)` and its step along x, over `2^sh` (`sh <= 24`), rounded,
/// modulo 2^32 (for a step kept modulo 2^64, as in `planes`). Out of line: one copy for every
/// plane of a chunk.
#[inline(never)]
fn in_units(plane: &[i64; 3], (di, dj): (i16, i16), sh: u32) -> (i32, i32) {
    let units = |c: i64| match sh {
        0 => c as i32,
        _ => ((c >> (sh - 1)).wrapping_add(1) >> 1) as i32,
    };
    (units(wide_value(plane, di, dj)), units(plane[1]))
}

/// Signed doubled area in Q.24 (`< 2^57` in magnitude): negative for triangles that appear
/// counter-clockwise on screen (y down), that is, facing the eye.
#[inline]
pub(crate) fn signed_area<const N: usize>(v: &[RasterVertex<N>; 3]) -> i64 {
    screen_area(&[[v[0].x, v[0].y], [v[1].x, v[1].y], [v[2].x, v[2].y]])
}

/// [`signed_area`] of three screen positions (Q.12).
#[inline]
pub(crate) fn screen_area(s: &[[i32; 2]; 3]) -> i64 {
    let (x0, y0) = (s[0][0] as i64, s[0][1] as i64);
    // Coordinate differences below 2^28: 32 x 32-bit products.
    let d = |a: i32, b: i64| (a as i64 - b) as i32;
    mul_wide(d(s[1][0], x0), d(s[2][1], y0)) - mul_wide(d(s[2][0], x0), d(s[1][1], y0))
}

/// Triangles whose extent `E` (largest coordinate difference from vertex 0, Q.12) satisfies
/// `(E + 1 px) E <= |det| 2^ASPECT_BITS` take the weights path of [`planes`]; thinner ones
/// (slivers) the exact one.
const ASPECT_BITS: u32 = 6;

/// Sets `p` to the planes through the three vertices' values (planes `1..N` in Q.24 too where
/// `wide`, for a deep triangle's chunks); `false` (and `p` as it was) for a zero-area
/// triangle. The caller keeps `p` from triangle to triangle: no planes to zero or copy for each
/// one (library calls on ARMv6-M).
///
/// A plane's gradient per Q.12 unit is `a / det` along x and `b / det` along y, with
/// `a = dv1 dy2 - dv2 dy1` and `b = dv2 dx1 - dv1 dx2` for its differences `dv1, dv2` from
/// vertex 0 (below 2^32) and `det` the doubled area (below 2^57). `1 / |det|` is a 32-bit
/// mantissa `r` (relative error below 2^-31, common to every gradient of the triangle, so it
/// scales the value's change from vertex 0 and nothing else). Two ways to the steps:
///
/// - Weights (the common case, four 64-bit products a plane): the barycentric weights
///   `(dy2, -dy1) r` and `(-dx2, dx1) r` are shifted alike to below 2^30, so each weight is off
///   by at most 2^-29 of the largest. At a drawn pixel, within `E + 1 px` of the origin on each
///   axis, that costs at most `4 max|dv| (E + 1 px) E / |det| 2^-29`, so below `max|dv| 2^-21`
///   when `(E + 1 px) E <= |det| 2^6` ([`ASPECT_BITS`]).
/// - Exact (slivers): `a` and `b` are exact and `a r`, `b r` are 96-bit products (`i128`), so
///   only the common `r` error remains, whatever the aspect ratio; its cost falls on slivers
///   alone.
///
/// Either way each step is then truncated to 2^-24 of a unit per pixel (at most `D 2^-24` at
/// a pixel `D = |di| + |dj|` steps from the origin) and the base is within 2^-12 of a unit. So
/// at every drawn pixel centre the value is its corners' convex combination within
/// `max|dv| (2^-21 + 2^-30) + (D + 1) 2^-24 + 2^-12` in the `i64` form, and (planes `1..N`,
/// rounded to whole units) within `(D + 1) / 2` more (tested by `planes_error_any_shape`).
pub(crate) fn planes<const N: usize>(
    v: &[RasterVertex<N>; 3],
    p: &mut Planes<N>,
    wide: bool,
) -> bool {
    let det = signed_area(v);
    if det == 0 {
        return false;
    }
    // Coordinate differences below 2^28: i32.
    let (x0, y0) = (v[0].x, v[0].y);
    let (dx1, dy1) = (v[1].x - x0, v[1].y - y0);
    let (dx2, dy2) = (v[2].x - x0, v[2].y - y0);
    let d = det.unsigned_abs();
    // |det| = m 2^e with m in [2^31, 2^32) (e may be negative); 1/|det| = r 2^-(63 + e).
    let e = bit_length(d) as i32 - 32;
    // 32-bit shifts where they suffice (a 64-bit one is a library call on ARMv6-M): d is below
    // 2^32 when e < 0.
    let m = if e >= 0 {
        shr_i64(d as i64, e as u32) as u32 // d < 2^57
    } else {
        (d as u32) << -e
    };
    // r = floor((2^63 - 1) / m), in (2^31, 2^32). Without a divide instruction (ARMv6-M) it is
    // half of m's word reciprocal, floor((2^64 - 1) / m) (no multiple of m lies in
    // (2^63 - 1, 2^63 - 1/2], so halving the dividend's floor changes nothing).
    let r = if cfg!(armv6m) {
        ((1 << 32 | reciprocal_word(m) as u64) >> 1) as i64
    } else {
        div_u64_u32(u64::MAX >> 1, m) as i64
    };

    // A step in Q.24 per pixel is the gradient times 2^(12 + 24): for a product `p` of a plane's
    // numerator and `r` (shifted down by t), p 2^(t + 36 - 63 - e). Huge gradients are kept
    // modulo 2^64 (see the module).
    let sh = 27 + e; // >= -4
    let scale = |sum: i64, t: u32| -> i64 {
        let sh = sh - t as i32;
        if sh >= 0 {
            shr_i64(sum, sh.min(63) as u32)
        } else if sh > -64 {
            sum << -sh
        } else {
            0 // a multiple of 2^64
        }
    };
    let extent = [dx1, dy1, dx2, dy2]
        .map(|c| c.unsigned_abs())
        .into_iter()
        .max()
        .unwrap_or(0);
    // Both sides below 2^63: (2^28 + 2^12) 2^28 and 2^57 2^6.
    let thin = mul_u32_wide(extent + ONE as u32, extent) > d << ASPECT_BITS;
    // Weights times 2^(63 + e): coordinate differences (below 2^28) times r, below 2^60, with
    // det's sign (a negation, not a product); then shifted alike by t so the largest is below
    // 2^30 and each fits i32.
    let w = [dy2, -dy1, -dx2, dx1].map(|c| mul_i64_i32(r, if det < 0 { -c } else { c }));
    let big = w.iter().map(|c| c.unsigned_abs()).max().unwrap_or(0);
    let t = bit_length(big).saturating_sub(30);
    let w = w.map(|c| shr_i64(c, t) as i32);
    // The origin: the pixel holding vertex 0; (ox, oy) is that vertex's offset from the pixel's
    // centre, in [-1/2, 1/2) pixel (Q.12).
    let origin = (
        (x0 >> SUBPIXEL_BITS) as Pixel,
        (y0 >> SUBPIXEL_BITS) as Pixel,
    );
    let centre = |c: i32| ((c & (ONE as i32 - 1)) - HALF as i32) as i16; // in [-2^11, 2^11)
    let (ox, oy) = (centre(x0), centre(y0));
    p.origin = origin;
    for k in 0..N {
        let v0 = v[0].values[k] as i64;
        let dv1 = v[1].values[k] as i64 - v0; // < 2^32
        let dv2 = v[2].values[k] as i64 - v0;
        // The steps, and the offset from vertex 0 to the origin's centre, -(ox, oy) away, in
        // accumulator units: v0 2^F - offset is the base.
        let (sx, sy, offset) = if thin {
            let (a, b) = (
                dv1 * dy2 as i64 - dv2 * dy1 as i64,
                dv2 * dx1 as i64 - dv1 * dx2 as i64,
            );
            let signed = |c: i64| if det < 0 { -c } else { c };
            sliver_steps(signed(a), signed(b), r, e, (ox as i64, oy as i64))
        } else {
            // 64 x 32-bit products, each below 2^62 (dv < 2^32, w < 2^30). A step here is below
            // 2^63 (the gradient is at most 2 max|dv| E / |det| < 2^39 / (E + 1 px) per Q.12
            // unit), so no step wraps and the offset, from the steps shifted first, is within
            // 2^12 of the accumulator's 2^-12 of a unit: |sx / 2^12| ox < 2^62 (|ox| < 2^11).
            let sx = scale(mul_i64_i32(dv1, w[0]) + mul_i64_i32(dv2, w[1]), t);
            let sy = scale(mul_i64_i32(dv1, w[2]) + mul_i64_i32(dv2, w[3]), t);
            let offset =
                mul_i64_i16(sx >> SUBPIXEL_BITS, ox) + mul_i64_i16(sy >> SUBPIXEL_BITS, oy);
            (sx, sy, offset)
        };
        let base = (v0 << PLANE_FRACTION).wrapping_sub(offset);
        if k == 0 {
            p.depth = [base, sx, sy];
        } else {
            if wide {
                p.wide[k] = [base, sx, sy];
            }
            // Whole units, rounded: each within half a unit, modulo 2^32.
            let whole =
                |c: i64| (c.wrapping_add(1 << (PLANE_FRACTION - 1)) >> PLANE_FRACTION) as i32;
            p.base[k] = whole(base);
            p.step_x[k] = whole(sx);
            p.step_y[k] = whole(sy);
        }
    }
    true
}

/// A sliver's steps and origin offset (see [`planes`]) from its exact numerators `a`, `b`
/// (with `det`'s sign, below 2^61), `1 / |det| = r 2^-(63 + e)` and the origin's offset
/// `(ox, oy)` from vertex 0: `a r` and `b r` are below 2^93, and the offset,
/// `(a ox + b oy) r 2^(24 - 63 - e)` (39 + e >= 8), below 2^105 before its shift. Steps may be
/// kept modulo 2^64 here, and a wrapped step cannot be scaled by a fraction, so the offset comes
/// from the numerators.
#[cold]
#[inline(never)]
fn sliver_steps(a: i64, b: i64, r: i64, e: i32, (ox, oy): (i64, i64)) -> (i64, i64, i64) {
    // a r and b r below 2^93; |ox|, |oy| < 2^11, so each offset term is below 2^104.
    let (ar, br) = (wide_product(a, r), wide_product(b, r));
    let offset = wide_product_i128(ar, ox) + wide_product_i128(br, oy);
    let sh = 27 + e; // >= -4
    (
        shift_to_i64(ar, sh),
        shift_to_i64(br, sh),
        shift_to_i64(offset, 39 + e),
    )
}

/// `a b` exactly, in `i128`. Out of line: one copy of the wide multiply for the sliver path.
#[inline(never)]
fn wide_product(a: i64, b: i64) -> i128 {
    a as i128 * b as i128
}

/// `a b` for `|a| < 2^93` and `|b| < 2^11` (below 2^104, exact). Out of line, as
/// [`wide_product`].
#[inline(never)]
fn wide_product_i128(a: i128, b: i64) -> i128 {
    a * b as i128
}

/// `p / 2^sh` (floor) for `sh >= 0`, `p 2^-sh` (exact in `i128` for `sh >= -4` and
/// `|p| < 2^105`) otherwise, then modulo 2^64.
#[inline(never)]
fn shift_to_i64(p: i128, sh: i32) -> i64 {
    if sh >= 0 {
        (p >> sh) as i64
    } else {
        (p << -sh) as i64
    }
}

/// An edge crossing stepped row by row: `first` is the first pixel whose centre is at or right
/// of the edge on the current row. Remainders need `i64`.
struct Edge {
    first: Pixel,
    /// `first * den - num`, in [0, den).
    rem: i64,
    den: i64,
    step_q: Pixel,
    step_r: i64,
}

impl Edge {
    /// The edge from `(xa, ya)` to `(xb, yb)` (Q.12, below 2^27 in magnitude), `ya < yb`, at row
    /// `j` (with `ya <= j + 1/2 < yb`: the rows walked).
    fn new(xa: i32, ya: i32, xb: i32, yb: i32, j: Pixel) -> Edge {
        let dy = yb - ya; // (0, 2^28)
        let dx = xb - xa; // |dx| < 2^28
        let den = ONE * dy as i64; // < 2^40

        // x(yc) - 1/2 = ((xa - h) dy + (yc - ya) dx) / dy with yc = j + 1/2 in Q.12 and h half a
        // pixel. In pixels that is num / den, and ceil(num / (dy 2^12)) = ceil(ceil(num / dy) /
        // 2^12). Taken from the pixel `k` holding xa, xa = k 2^12 + xr with xr in [0, 2^12):
        // num = k 2^12 dy + num_r with num_r = (xr - h) dy + (yc - ya) dx, and since k 2^12 dy
        // is a multiple of dy, first = k + ceil(ceil(num_r / dy) / 2^12) and the remainder
        // first den - num = f_r den - num_r for the part f_r = first - k.
        let k = xa >> SUBPIXEL_BITS;
        let xr = xa & (ONE as i32 - 1);
        let dyc = ((j as i32) << SUBPIXEL_BITS) + HALF as i32 - ya; // [0, dy)
        let xh = xr - HALF as i32;
        // xh = xr - h in [-2^11, 2^11) and |yc - ya| < dy: each term below 2^56, divisor below
        // 2^32; the quotient is within 2^28 + 2^11 of 0, so its ceiling in pixels fits i32.
        let num_r = mul_wide(xh, dy) + mul_wide(dyc, dx);
        let c = ceil_div(num_r, dy as u32) as i32;
        let f_r = ceil_div_one(c);
        // The step ONE dx over den is dx over dy: quotient floor(dx / dy), remainder ONE times
        // dx mod dy (below 2^28, so the remainder step is below 2^40).
        let step_q = dx.div_euclid(dy);
        Edge {
            first: (k + f_r) as Pixel,
            // |f_r| < 2^17 (the guard band) and den < 2^40: below 2^57.
            rem: mul_i64_i32(den, f_r) - num_r,
            den,
            step_q: step_q as Pixel,
            step_r: ONE * (dx - step_q * dy) as i64,
        }
    }

    #[inline]
    fn step(&mut self) {
        self.first += self.step_q;
        self.rem -= self.step_r;
        if self.rem < 0 {
            self.first += 1;
            self.rem += self.den;
        }
    }
}

/// First row whose centre is at or below `y` (Q.12, below 2^27 in magnitude).
#[inline]
fn first_row(y: i32) -> Pixel {
    ceil_div_one(y - HALF as i32) as Pixel
}

/// `ceil(a / ONE)`, by a shift (ONE is a power of two; `a` below 2^30 in magnitude).
#[inline]
fn ceil_div_one(a: i32) -> i32 {
    (a + ONE as i32 - 1) >> SUBPIXEL_BITS
}

/// Fills a triangle: calls `span(j, i0, i1)` for each row `j` in `rows` with a non-empty run of
/// covered pixels `i0..i1`, clipped to `0..width`. Zero-area triangles draw nothing.
pub(crate) fn fill_triangle<const N: usize>(
    v: &[RasterVertex<N>; 3],
    rows: core::ops::Range<Pixel>,
    width: Pixel,
    mut span: impl FnMut(Pixel, Pixel, Pixel),
) {
    // The corners by y, ties in index order (a stable three-element insertion sort).
    let mut p = [0usize, 1, 2];
    for i in 1..3 {
        let mut j = i;
        while j > 0 && v[p[j - 1]].y > v[p[j]].y {
            p.swap(j - 1, j);
            j -= 1;
        }
    }
    let xy = |k: usize| (v[p[k]].x, v[p[k]].y);
    let ((xt, yt), (xm, ym), (xb, yb)) = (xy(0), xy(1), xy(2));
    // Side of the middle vertex against the long edge; zero means a zero-area triangle.
    // Coordinate differences below 2^28: 32 x 32-bit products.
    let side = mul_wide(xb - xt, ym - yt) - mul_wide(xm - xt, yb - yt);
    if side == 0 {
        return;
    }
    let long_on_right = side > 0;
    let j_top = first_row(yt).max(rows.start);
    let j_mid = first_row(ym);
    let j_end = first_row(yb).min(rows.end);
    if j_top >= j_end {
        return;
    }
    let mut long = Edge::new(xt, yt, xb, yb, j_top);
    let mut j = j_top;
    for (ya, xa, yb2, xb2, until) in [(yt, xt, ym, xm, j_mid.min(j_end)), (ym, xm, yb, xb, j_end)] {
        if j >= until {
            continue;
        }
        let mut short = Edge::new(xa, ya, xb2, yb2, j);
        while j < until {
            let (l, r) = if long_on_right {
                (short.first, long.first)
            } else {
                (long.first, short.first)
            };
            let (i0, i1) = (l.max(0), r.min(width));
            if i0 < i1 {
                span(j, i0, i1);
            }
            long.step();
            short.step();
            j += 1;
        }
    }
}

/// The pixel centres of a band that an unclipped triangle's bounding box holds: columns
/// `cols` and rows `rows` (half-open, non-empty), and the corners' extents `hi - lo` along
/// each axis (Q.12, below 2^28).
#[derive(Clone, Debug)]
pub(crate) struct PixelBox {
    pub cols: core::ops::Range<Pixel>,
    pub rows: core::ops::Range<Pixel>,
    pub extent: [u32; 2],
}

impl PixelBox {
    /// At most 32 pixels on a side: small enough to scan cheaply before any setup.
    #[inline]
    pub fn is_small(&self) -> bool {
        self.cols.end - self.cols.start <= 32 && self.rows.end - self.rows.start <= 32
    }
}

/// The pixel centres of the band `rows` (`first..end`) of an image `width` pixels wide inside
/// an unclipped triangle's bounding box, or `None` when there are none: the cheap test that
/// skips the many triangles of a dense mesh that cover no pixel, before any setup.
#[inline]
pub(crate) fn centre_box(
    screen: &[[i32; 2]; 3],
    (first_row, end_row): (Pixel, Pixel),
    width: Pixel,
) -> Option<PixelBox> {
    let (mut lo, mut hi) = ([i32::MAX; 2], [i32::MIN; 2]);
    for s in screen {
        for c in 0..2 {
            lo[c] = lo[c].min(s[c]);
            hi[c] = hi[c].max(s[c]);
        }
    }
    // The first centre at or after lo, in pixels: ceil((lo - 1/2) / 1) in Q.12; a centre lies
    // in [lo, hi) along each axis (the fill rule draws none at the far edge), within the band.
    // Screen coordinates are below 2^27 in magnitude: no overflow.
    let first = |v: i32| (((v + (ONE - 1 - HALF) as i32) >> SUBPIXEL_BITS).max(0)) as Pixel;
    let cols = first(lo[0])..first(hi[0]).min(width);
    let rows = first(lo[1]).max(first_row)..first(hi[1]).min(end_row);
    let extent = [0, 1].map(|c| (hi[c] - lo[c]) as u32);
    (cols.start < cols.end && rows.start < rows.end).then_some(PixelBox { cols, rows, extent })
}

/// Most rows a small triangle covers, and the spans a [`Spans`] holds.
pub(crate) const SMALL_ROWS: usize = 8;

/// A few covered runs of a triangle, each `(row, first, end)` with `first < end`: a small
/// triangle's (see [`small_runs`]) or a larger one's, [`SMALL_ROWS`] rows at a time.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Spans {
    len: usize,
    spans: [(Pixel, Pixel, Pixel); SMALL_ROWS],
}

impl Spans {
    /// No spans.
    pub const EMPTY: Spans = Spans {
        len: 0,
        spans: [(0, 0, 0); SMALL_ROWS],
    };

    /// Adds a span, or gives it back when [`SMALL_ROWS`] are held.
    #[inline]
    pub fn push(&mut self, span: (Pixel, Pixel, Pixel)) -> Result<(), (Pixel, Pixel, Pixel)> {
        match self.spans.get_mut(self.len) {
            Some(slot) => {
                *slot = span;
                self.len += 1;
                Ok(())
            }
            None => Err(span),
        }
    }

    /// The spans held.
    #[inline]
    pub fn as_slice(&self) -> &[(Pixel, Pixel, Pixel)] {
        &self.spans[..self.len]
    }

    /// Drops every span.
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// The spans [`fill_triangle`] gives a small triangle (corners `v` in Q.12, doubled signed
/// area `det`), into `out` (cleared first), found from its three edges at the pixel centres of
/// its box `area` (from [`centre_box`]: the centres in `[lo, hi)` of its corners' bounds along
/// each axis, clipped to the band and image) with no setup beyond the edges; `false` (and `out`
/// as it was) for a triangle that is not small: more than [`SMALL_ROWS`] rows, or corner
/// extents `X`, `Y` (`hi - lo`, Q.12) with `X Y >= 2^30` or either at least 2^19 (128 px).
///
/// Edge `k` runs from corner `k` to the next, and `E(P) = dx (py - ay) - dy (px - ax)` is
/// positive inside when both are taken with `det`'s sign. A centre on an edge is drawn when
/// that edge is a left edge (`dy < 0`: the inside lies to its right) or a top edge (`dy = 0`,
/// `dx > 0`: the inside lies below), which is the scanline's rule (`x_left <= x < x_right`,
/// `y_top <= y < y_bottom`) written per edge; a zero-area triangle draws nothing. Every box
/// centre and every corner lie within `[lo, hi]` on each axis, so `|E| <= 2 X Y < 2^31` at a
/// centre: `i32`, exact. A pixel's step adds `-dy 2^12` along a row and `dx 2^12` down a
/// column (each below 2^31 in magnitude); the step past the last row may leave that range, so
/// rows step wrapping and the value there is never read.
pub(crate) fn small_runs(v: &[[i32; 2]; 3], det: i64, area: &PixelBox, out: &mut Spans) -> bool {
    let PixelBox {
        cols, rows, extent, ..
    } = area.clone();
    let limit = 1 << 19;
    if rows.end - rows.start > SMALL_ROWS as Pixel
        || extent[0] >= limit
        || extent[1] >= limit
        || mul_u32_wide(extent[0], extent[1]) >= 1 << 30
    {
        return false;
    }
    out.clear();
    if det == 0 {
        return true;
    }
    // The box's first centre, in Q.12 (below 2^27 in magnitude).
    let centre = |p: Pixel| ((p as i32) << SUBPIXEL_BITS) + HALF as i32;
    let (cx, cy) = (centre(cols.start), centre(rows.start));
    // Each edge at the row's first centre, less 1 off a top-left edge (so that a centre is
    // inside where every value is at least 0), and its steps along a row and down a column.
    let mut e = [0i32; 3];
    let mut step_x = [0i32; 3];
    let mut step_y = [0i32; 3];
    for k in 0..3 {
        let (a, b) = (v[k], v[(k + 1) % 3]);
        let (mut dx, mut dy) = (b[0] - a[0], b[1] - a[1]); // within the extents
        if det < 0 {
            (dx, dy) = (-dx, -dy);
        }
        let top_left = dy < 0 || (dy == 0 && dx > 0);
        e[k] = dx * (cy - a[1]) - dy * (cx - a[0]) - !top_left as i32;
        step_x[k] = -dy << SUBPIXEL_BITS;
        step_y[k] = dx << SUBPIXEL_BITS;
    }
    let width = (cols.end - cols.start) as u32; // 1..=2^16
    for j in rows {
        // A row's covered centres are contiguous (the triangle is convex): the centres at
        // offsets lo..hi from the box's first, where every edge's range meets.
        let (mut lo, mut hi) = (0, width);
        for k in 0..3 {
            let (a, b) = edge_range(e[k], step_x[k], width);
            lo = lo.max(a);
            hi = hi.min(b);
        }
        if lo < hi {
            // At most SMALL_ROWS rows: there is room.
            let _ = out.push((j, cols.start + lo as Pixel, cols.start + hi as Pixel));
        }
        for k in 0..3 {
            e[k] = e[k].wrapping_add(step_y[k]);
        }
    }
    true
}

/// The offsets `k` in `0..width` where an edge of value `f` at a row's first centre, changing
/// by `s` a pixel, is at least 0 (every such value below 2^31 in magnitude: see
/// [`small_runs`]), as `lo..hi` (`lo <= width`, `hi <= width`). Where there is a divide
/// instruction, from one unsigned division: `ceil(-f / s)` for a rising edge (`s > 0`),
/// `floor(f / -s) + 1` for a falling one (the operands below 2^32); on ARMv6-M, where division
/// is a library routine, by stepping along the row.
#[inline]
fn edge_range(f: i32, s: i32, width: u32) -> (u32, u32) {
    if cfg!(armv6m) {
        edge_range_stepped(f, s, width)
    } else {
        edge_range_divided(f, s, width)
    }
}

/// [`edge_range`] by one division.
#[inline]
fn edge_range_divided(f: i32, s: i32, width: u32) -> (u32, u32) {
    match (f >= 0, s.signum()) {
        (true, 0..) => (0, width),
        (false, 1) => {
            // f + k s >= 0 from k = ceil(-f / s): -f is at most 2^31 and s below 2^31, so the
            // sum is below 2^32 (one division; `div_ceil` adds a remainder test).
            #[allow(clippy::manual_div_ceil)]
            let k = (f.unsigned_abs() + (s as u32 - 1)) / s as u32;
            (k.min(width), width)
        }
        (true, _) => {
            // f + k s >= 0 up to k = floor(f / -s): f below 2^31, the quotient too.
            (0, (f as u32 / s.unsigned_abs() + 1).min(width))
        }
        (false, _) => (0, 0),
    }
}

/// [`edge_range`] by stepping `f` along the row (at most `width` steps); values past the row's
/// range end are never read.
#[inline]
fn edge_range_stepped(f: i32, s: i32, width: u32) -> (u32, u32) {
    let mut f = f;
    let mut k = 0;
    if s > 0 {
        while k < width && f < 0 {
            f = f.wrapping_add(s);
            k += 1;
        }
        (k, width)
    } else {
        while k < width && f >= 0 {
            f = f.wrapping_add(s);
            k += 1;
        }
        (0, k)
    }
}

/// Largest screen coordinate magnitude [`triangle_spans`] accepts, in Q.12 pixels (2^27).
pub const MAX_SCREEN: i32 = 1 << 27;

/// The covered pixel runs of one screen-space triangle (corners in Q.12 pixels, within
/// ±[`MAX_SCREEN`]): calls `span(row, first, end)` for each row of `rows` with a non-empty
/// run inside `0..width`, by the same fill rule and the same code as the renderer (a small
/// triangle's spans from its edge functions, a larger one's by the edge walk). Returns `false`,
/// drawing nothing, for corners out of range.
///
/// ```
/// let mut covered = 0;
/// // The upper-left half of a 4 x 4 pixel square: 3 + 2 + 1 centres (those on the diagonal
/// // belong to the other half).
/// let q = |x: i32, y: i32| [x << 12, y << 12];
/// let corners = [q(0, 0), q(4, 0), q(0, 4)];
/// fixshade_core::raster::triangle_spans(corners, 0..4, 4, |_, a, b| covered += b - a);
/// assert_eq!(covered, 6);
/// ```
pub fn triangle_spans(
    corners: [[i32; 2]; 3],
    rows: core::ops::Range<i64>,
    width: i64,
    mut span: impl FnMut(i64, i64, i64),
) -> bool {
    if corners
        .iter()
        .flatten()
        .any(|c| c.unsigned_abs() > MAX_SCREEN as u32)
    {
        return false;
    }
    let v = corners.map(|[x, y]| RasterVertex {
        x,
        y,
        values: [0i32; 0],
    });
    // Covered pixels lie within 2^15 of the origin (the corners' range): clamping the rows and
    // the width to 2^20 changes nothing and keeps them in a `Pixel`.
    let c = |a: i64| a.clamp(-(1 << 20), 1 << 20) as Pixel;
    let (rows, width) = (c(rows.start)..c(rows.end), c(width));
    // As `Frame::draw` does for rows from 0 on: the centres of the corners' box first, then a
    // small triangle's spans without the walk.
    if rows.start >= 0 {
        let Some(area) = centre_box(&corners, (rows.start, rows.end), width) else {
            return true; // no pixel centre in the box: nothing covered
        };
        let mut spans = Spans::EMPTY;
        if small_runs(&corners, signed_area(&v), &area, &mut spans) {
            for &(j, i0, i1) in spans.as_slice() {
                span(j as i64, i0 as i64, i1 as i64);
            }
            return true;
        }
    }
    fill_triangle(&v, rows, width, |j, i0, i1| {
        span(j as i64, i0 as i64, i1 as i64)
    });
    true
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec;
    use std::vec::Vec;

    fn vert(x: f64, y: f64) -> RasterVertex<1> {
        RasterVertex {
            x: (x * ONE as f64).round() as i32,
            y: (y * ONE as f64).round() as i32,
            values: [0],
        }
    }

    /// Fills triangles into a hit-count buffer and returns it as ASCII art: '.' none, digits.
    fn hits(w: usize, h: usize, tris: &[[RasterVertex<1>; 3]]) -> Vec<u8> {
        let mut buf = vec![0u8; w * h];
        for t in tris {
            fill_triangle(t, 0..h as Pixel, w as Pixel, |j, i0, i1| {
                for i in i0..i1 {
                    buf[j as usize * w + i as usize] += 1;
                }
            });
        }
        buf
    }

    fn art(w: usize, buf: &[u8]) -> Vec<std::string::String> {
        buf.chunks(w)
            .map(|r| {
                r.iter()
                    .map(|&c| if c == 0 { '.' } else { (b'0' + c) as char })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn small_triangle_pattern() {
        // Right triangle with legs on pixel edges: centres strictly inside or on the left/top.
        let t = [vert(0.0, 0.0), vert(4.0, 0.0), vert(0.0, 4.0)];
        let b = hits(5, 5, &[t]);
        assert_eq!(art(5, &b), ["111..", "11...", "1....", ".....", "....."]);
    }

    #[test]
    fn shared_edge_is_drawn_once() {
        // A square split along its diagonal; the diagonal passes through pixel centres.
        let (a, b, c, d) = (
            vert(0.5, 0.5),
            vert(4.5, 0.5),
            vert(4.5, 4.5),
            vert(0.5, 4.5),
        );
        let buf = hits(6, 6, &[[a, b, c], [a, c, d]]);
        assert_eq!(
            art(6, &buf),
            ["1111..", "1111..", "1111..", "1111..", "......", "......"]
        );
    }

    #[test]
    fn zero_area_and_sliver() {
        let buf = hits(4, 4, &[[vert(1.0, 1.0), vert(1.0, 1.0), vert(3.0, 2.0)]]);
        assert!(buf.iter().all(|&c| c == 0));
        let buf = hits(4, 4, &[[vert(0.0, 0.0), vert(2.0, 2.0), vert(4.0, 4.0)]]);
        assert!(buf.iter().all(|&c| c == 0));
        // A sliver under 0.1 px wide around x = 1.5 covers exactly the centres of column 1
        // (its tip lies below the image: rows are clipped).
        let buf = hits(4, 4, &[[vert(1.45, 0.0), vert(1.55, 0.0), vert(1.5, 8.0)]]);
        assert_eq!(art(4, &buf), [".1..", ".1..", ".1..", ".1.."]);
    }

    /// A pixel's values found from its span's first pixel (`Acc::values_along`, as the Phong
    /// span loop does) are those that stepping reaches, with steps of every size, wrapping ones
    /// included, over spans up to the widest image.
    #[test]
    fn values_along_a_span_are_the_stepped_values() {
        let mut next = crate::fixmath::xorshift(0x2545_f491_4f6c_dd1d);
        for _ in 0..2_000 {
            let mut p = Planes::<7>::ZERO;
            for k in 0..7 {
                let bits = next() % 33;
                p.step_x[k] = ((next() as i64) >> (64 - bits.max(1))) as i32;
                p.base[k] = next() as i32;
            }
            let first = p.at(0, 0);
            let mut acc = first;
            let len = (next() % u64::from(crate::MAX_IMAGE_DIM)) as i32 + 1;
            for n in 0..len {
                assert_eq!(Acc::values_along(&first.values, &p, n), acc.values, "n {n}");
                acc.step_x(&p);
            }
        }
    }

    /// Every drawn pixel's plane values against the exact rational ones, over random triangles
    /// from well-shaped ones to slivers of any aspect ratio, at every scale of the guard band,
    /// within the bound `planes` documents.
    #[test]
    fn planes_error_any_shape() {
        let mut next = crate::fixmath::xorshift(0x9e37_79b9_7f4a_7c15u64);
        // A signed number below 2^b in magnitude, b uniform in 0..=bits.
        fn rand(next: &mut impl FnMut() -> u64, bits: u64) -> i64 {
            let b = next() % (bits + 1);
            (next() as i64) >> (63 - b)
        }
        let (w, h) = (48i64, 48i64);
        let (mut pixels, mut slivers) = (0u64, 0u64);
        for _ in 0..40_000 {
            let centre = [
                rand(&mut next, 18).rem_euclid(w * ONE),
                rand(&mut next, 18).rem_euclid(h * ONE),
            ];
            let s = next() % 27;
            let v0 = [
                centre[0] + rand(&mut next, s),
                centre[1] + rand(&mut next, s),
            ];
            let v1 = [v0[0] + rand(&mut next, s), v0[1] + rand(&mut next, s)];
            let v2 = if next() % 2 == 0 {
                [v0[0] + rand(&mut next, s), v0[1] + rand(&mut next, s)]
            } else {
                // A sliver: a point along v0 v1 (or beyond), nudged a little off the line.
                let f = (next() % 4096) as i64 - 1024;
                let off = next() % 8;
                let (ex, ey) = (rand(&mut next, off), rand(&mut next, off));
                [
                    v0[0] + (v1[0] - v0[0]) * f / 2048 + ex,
                    v0[1] + (v1[1] - v0[1]) * f / 2048 + ey,
                ]
            };
            let pos = [v0, v1, v2];
            if pos.iter().flatten().any(|c| c.abs() >= 1 << 27) {
                continue;
            }
            let vals: [[i32; 2]; 3] = [0; 3].map(|_| [0; 2].map(|_| rand(&mut next, 30) as i32));
            let t: [RasterVertex<2>; 3] = [0, 1, 2].map(|k| RasterVertex {
                x: pos[k][0] as i32,
                y: pos[k][1] as i32,
                values: vals[k],
            });
            let mut p = Planes::ZERO;
            if !planes(&t, &mut p, true) {
                continue;
            }
            let det = signed_area(&t) as i128;
            let (dx1, dy1) = ((pos[1][0] - v0[0]) as i128, (pos[1][1] - v0[1]) as i128);
            let (dx2, dy2) = ((pos[2][0] - v0[0]) as i128, (pos[2][1] - v0[1]) as i128);
            let extent = [dx1, dy1, dx2, dy2].iter().map(|c| c.abs()).max().unwrap();
            slivers += ((extent + ONE as i128) * extent > det.abs() << ASPECT_BITS) as u64;
            fill_triangle(&t, 0..h as Pixel, w as Pixel, |j, i0, i1| {
                let (j, i0, i1) = (j as i64, i0 as i64, i1 as i64);
                for i in i0..i1 {
                    let (px, py) = ((i * ONE + HALF) as i128, (j * ONE + HALF) as i128);
                    let acc = p.at(i as Pixel, j as Pixel);
                    for k in 0..2 {
                        let v0k = vals[0][k] as i128;
                        let (dv1, dv2) = (vals[1][k] as i128 - v0k, vals[2][k] as i128 - v0k);
                        let a = dv1 * dy2 - dv2 * dy1;
                        let b = dv2 * dx1 - dv1 * dx2;
                        let num = a * (px - v0[0] as i128) + b * (py - v0[1] as i128);
                        let exact = v0k as f64 + num as f64 / det as f64;
                        // Plane 0 in Q.24, plane 1 in whole units, rounded a step at a time.
                        let got = match k {
                            0 => acc.depth as f64 / (1u64 << PLANE_FRACTION) as f64,
                            _ => acc.values[k] as f64,
                        };
                        let dmax = dv1.abs().max(dv2.abs()) as f64;
                        let steps =
                            (i - p.origin.0 as i64).abs() + (j - p.origin.1 as i64).abs() + 1;
                        let whole = if k == 0 { 0.0 } else { steps as f64 / 2.0 };
                        let bound = dmax * (2f64.powi(-21) + 2f64.powi(-30))
                            + steps as f64 * 2f64.powi(-24)
                            + 2f64.powi(-12)
                            + whole;
                        assert!(
                            (got - exact).abs() <= bound,
                            "{pos:?} {vals:?} at ({i}, {j}): {got} against {exact}, bound {bound}"
                        );
                    }
                }
                pixels += (i1 - i0) as u64;
            });
        }
        // Both paths and many pixels were exercised.
        assert!(
            slivers > 5_000 && pixels > 100_000,
            "{slivers} slivers, {pixels} pixels"
        );
    }

    /// A small triangle's runs are the scanline's spans, pixel for pixel: random triangles up to
    /// a few pixels across with corners on grids from a half pixel (many centres on edges and
    /// corners: the fill rule's ties) down to Q.12, some of zero area, in random bands of an
    /// image they may cross the edges of.
    #[test]
    fn small_runs_are_the_scanline_spans() {
        let mut next = crate::fixmath::xorshift(0x5851_f42d_4c95_7f2du64);
        let (mut small, mut ties, mut empty) = (0u64, 0u64, 0u64);
        for _ in 0..1_000_000 {
            let grid = [11u64, 10, 9, 8, 0][(next() % 5) as usize]; // 2^grid Q.12 units
            let reach = 1 + (next() % 6) as i64; // corners within a few pixels
            let centre = [(next() % 24) as i64 - 4, (next() % 24) as i64 - 4];
            let corner = |next: &mut dyn FnMut() -> u64, c: i64| {
                let off = (next() % (2 * reach as u64 * ONE as u64)) as i64 - reach * ONE;
                ((c * ONE + off) >> grid << grid) as i32
            };
            let mut v = [[0i32; 2]; 3];
            for p in &mut v {
                *p = [corner(&mut next, centre[0]), corner(&mut next, centre[1])];
            }
            if next() % 16 == 0 {
                v[2] = v[next() as usize % 2]; // zero area
            }
            let width = 16 + (next() % 4) as Pixel;
            let first = (next() % 12) as Pixel;
            let band = first..first + 1 + (next() % 10) as Pixel;
            let t = v.map(|[x, y]| RasterVertex {
                x,
                y,
                values: [0; 0],
            });
            let mut want = std::vec::Vec::new();
            fill_triangle(&t, band.clone(), width, |j, i0, i1| want.push((j, i0, i1)));
            let Some(area) = centre_box(&v, (band.start, band.end), width) else {
                assert!(want.is_empty(), "{v:?}: spans outside the box");
                continue;
            };
            let mut spans = Spans::EMPTY;
            if !small_runs(&v, signed_area(&t), &area, &mut spans) {
                continue;
            }
            assert_eq!(
                spans.as_slice(),
                want,
                "{v:?} in rows {band:?}, width {width}"
            );
            small += 1;
            empty += want.is_empty() as u64;
            let on_edge = |i: Pixel, j: Pixel| {
                let (px, py) = (
                    (i as i32) * ONE as i32 + HALF as i32,
                    (j as i32) * ONE as i32 + HALF as i32,
                );
                (0..3).any(|k| {
                    let (a, b) = (v[k], v[(k + 1) % 3]);
                    (b[0] - a[0]) as i64 * (py - a[1]) as i64
                        == (b[1] - a[1]) as i64 * (px - a[0]) as i64
                })
            };
            ties += area
                .rows
                .clone()
                .any(|j| area.cols.clone().any(|i| on_edge(i, j))) as u64;
        }
        std::println!(
            "{small} small triangles, {ties} with a centre on an edge line, {empty} empty"
        );
        assert!(
            small > 200_000 && ties > 30_000 && empty > 50_000,
            "{small} {ties} {empty}"
        );
    }

    /// Both ways to an edge's range agree with the definition, at the ends of the values' range
    /// and on random edges.
    #[test]
    fn edge_ranges_by_division_and_by_steps_agree() {
        let mut next = crate::fixmath::xorshift(0x2d35_8dcc_aa6c_78a5u64);
        let mut checked = 0;
        let mut check = |f: i32, s: i32, width: u32| {
            // Only rows whose every value fits (as in `small_runs`).
            let fits = |k: u32| i32::try_from(f as i64 + k as i64 * s as i64).is_ok();
            if !(0..width).all(fits) {
                return;
            }
            checked += 1;
            let inside = |k: u32| f as i64 + k as i64 * s as i64 >= 0;
            let lo = (0..width)
                .find(|&k| inside(k))
                .unwrap_or(if s > 0 { width } else { 0 });
            let hi = (lo..width).find(|&k| !inside(k)).unwrap_or(width);
            let want = if (0..width).any(inside) {
                (lo, hi)
            } else {
                (0, 0)
            };
            for (name, got) in [
                ("divided", edge_range_divided(f, s, width)),
                ("stepped", edge_range_stepped(f, s, width)),
            ] {
                let got = if got.0 < got.1 { got } else { (0, 0) };
                assert_eq!(got, want, "{name}: f {f}, s {s}, width {width}");
            }
        };
        let ends = [
            i32::MIN,
            i32::MIN + 1,
            -(1 << 30),
            -4097,
            -4096,
            -1,
            0,
            1,
            4096,
            i32::MAX,
        ];
        let steps = [
            -(1 << 30) - 4096,
            -(1 << 30),
            -4096,
            0,
            4096,
            1 << 30,
            i32::MAX - 4095,
        ];
        for &f in &ends {
            for &s in &steps {
                for width in [1, 2, 8, 33] {
                    check(f, s, width);
                }
            }
        }
        for _ in 0..400_000 {
            let width = 1 + (next() % 40) as u32;
            let s = ((next() % (1 << 18)) as i32 - (1 << 17)) << SUBPIXEL_BITS;
            // Values a few steps either side of 0, and anywhere.
            let f = if next() % 2 == 0 {
                (next() as i32).wrapping_shr(next() as u32 % 32)
            } else {
                ((next() % 80) as i32 - 40)
                    .wrapping_mul(s.wrapping_shr(2))
                    .wrapping_add((next() % 7) as i32 - 3)
            };
            check(f, s, width);
        }
        assert!(checked > 100_000, "{checked} edges checked");
    }

    /// What is not small is left to the scanline.
    #[test]
    fn small_runs_leave_large_triangles() {
        let q = |x: i32, y: i32| [x << SUBPIXEL_BITS, y << SUBPIXEL_BITS];
        let runs = |v: [[i32; 2]; 3]| {
            let t = v.map(|[x, y]| RasterVertex {
                x,
                y,
                values: [0; 0],
            });
            let area = centre_box(&v, (0, 1 << 20), 1 << 20).unwrap();
            let mut spans = Spans::EMPTY;
            small_runs(&v, signed_area(&t), &area, &mut spans).then_some(spans.as_slice().len())
        };
        // X Y below 2^30: under 64 square pixels. (The eighth row's centre lies outside.)
        assert_eq!(runs([q(0, 0), q(7, 0), q(0, 8)]), Some(7));
        assert_eq!(runs([q(0, 0), q(8, 0), q(0, 8)]), None);
        // Nine rows.
        assert_eq!(runs([q(0, 0), q(7, 0), q(0, 9)]), None);
        // A quarter-pixel strip just under 2^19 (128 px) long, and one that long.
        let f = |x: f64, y: f64| [(x * ONE as f64) as i32, (y * ONE as f64) as i32];
        let strip = |long: f64| runs([f(0.0, 0.375), f(long, 0.375), f(0.0, 0.625)]);
        assert_eq!(strip(127.75), Some(1));
        assert_eq!(strip(128.0), None);
    }

    /// Deep triangles (corners' depth values up to 2^24 apart, attributes weighted as `render`
    /// weights them) drawn in chunks: every chunk is at most `CHUNK` pixels, its depth values
    /// differ by at most a factor of 2, its values fit 31 bits, and each pixel's attribute (its
    /// value over its weight) is within 2^-6 of a unit of the `i64` plane's. The whole-unit
    /// planes alone, from the triangle's origin, miss by far more on these triangles.
    #[test]
    fn chunks_keep_deep_triangles_exact() {
        let mut next = crate::fixmath::xorshift(0x6a09_e667_f3bc_c908u64);
        let (w, h) = (64 as Pixel, 64 as Pixel);
        let (mut pixels, mut chunks, mut plain_worst, mut worst) = (0u64, 0u64, 0f64, 0f64);
        for _ in 0..10_000 {
            let pos = [0; 3]
                .map(|_| [0; 2].map(|_| (next() % (80 * ONE as u64)) as i32 - 8 * ONE as i32));
            // Depth values: the nearest in (2^29, 2^30], the others up to 2^24 times smaller.
            let d = [0; 3].map(|_| ((1u64 << 30) >> (next() % 25)) as i32 - (next() % 64) as i32);
            let d_max = *d.iter().max().unwrap();
            let s = crate::fixmath::bit_length(d_max as u64).saturating_sub(14);
            let a = [0; 3].map(|_| [0; 2].map(|_| (next() % (1 << 17)) as i64 - (1 << 16)));
            let t: [RasterVertex<3>; 3] = [0, 1, 2].map(|k| RasterVertex {
                x: pos[k][0],
                y: pos[k][1],
                values: [
                    d[k],
                    ((a[k][0] * d[k] as i64 + (1 << s >> 1)) >> s) as i32,
                    ((a[k][1] * d[k] as i64 + (1 << s >> 1)) >> s) as i32,
                ],
            });
            let mut p = Planes::ZERO;
            if !planes(&t, &mut p, true) {
                continue;
            }
            let mut part = Planes::ZERO;
            fill_triangle(&t, 0..h, w, |j, i0, i1| {
                let mut i = i0;
                while i < i1 {
                    let (end, g) = chunk(&p, (i, j), i1, s, &mut part);
                    assert!(end > i && end <= i1 && end - i <= CHUNK && g <= 24);
                    chunks += 1;
                    let (mut lo, mut hi) = (i64::MAX, 0i64);
                    for x in i..end {
                        let acc = part.at(x, j);
                        let exact = p.at(x, j);
                        assert_eq!(acc.depth, exact.depth, "the depth plane is unchanged");
                        (lo, hi) = (lo.min(acc.depth), hi.max(acc.depth));
                        // The pixel's weight d / 2^s, from the depth plane (Q.24).
                        let weight = acc.depth as f64 / (1u64 << (24 + s)) as f64;
                        let (di, dj) = ((x - p.origin.0) as i16, (j - p.origin.1) as i16);
                        for k in 1..3 {
                            let v = acc.values[k];
                            assert!(v.unsigned_abs() <= 1 << 30 | 1 << 20, "{v} fits 31 bits");
                            let wide = wide_value(&p.wide[k], di, dj) as f64 / (1u64 << 24) as f64;
                            let got = v as f64 / (1u64 << g) as f64;
                            worst = worst.max((got - wide).abs() / weight);
                            let plain = exact.values[k] as f64;
                            plain_worst = plain_worst.max((plain - wide).abs() / weight);
                        }
                        pixels += 1;
                    }
                    assert!(hi <= 2 * lo.max(1), "depth values {lo}..{hi} in one chunk");
                    i = end;
                }
            });
        }
        std::println!("{pixels} pixels in {chunks} chunks: worst {worst:e} units (whole-unit planes {plain_worst:e})");
        assert!(
            pixels > 100_000 && chunks > 10_000,
            "{pixels} pixels, {chunks} chunks"
        );
        assert!(worst <= 2f64.powi(-6), "worst {worst:e}");
        assert!(
            plain_worst > 1.0,
            "the whole-unit planes alone: {plain_worst:e}"
        );
    }

    #[test]
    fn planes_interpolate_exactly_at_vertices() {
        let (o, h) = (ONE as i32, ONE as i32 / 2);
        let t = [
            RasterVertex {
                x: h,
                y: h,
                values: [1000, -5],
            },
            RasterVertex {
                x: 10 * o + h,
                y: h,
                values: [2000, 5],
            },
            RasterVertex {
                x: h,
                y: 20 * o + h,
                values: [3000, 1 << 30],
            },
        ];
        let mut p = Planes::ZERO;
        assert!(planes(&t, &mut p, true));
        let f = |i, j, k: usize| match k {
            0 => (p.at(i, j).depth + (1 << (PLANE_FRACTION - 1))) >> PLANE_FRACTION,
            _ => p.at(i, j).values[k] as i64,
        };
        assert_eq!(f(0, 0, 0), 1000);
        assert_eq!(f(10, 0, 0), 2000);
        assert_eq!(f(0, 20, 0), 3000);
        assert_eq!(f(5, 10, 0), 2500);
        // A difference of 2^30 along y: within the documented 2^-29 of it (2 units) plus the
        // rounding of plane 1 to whole units, half a unit a step (20 steps and the base).
        assert!((f(0, 20, 1) - (1 << 30)).abs() <= 13, "{}", f(0, 20, 1));
        assert_eq!(f(10, 0, 1), 5);
    }
}
