//! Stage 1: vertex normals from face normals (the report's Algorithm 1, accumulated
//! incrementally: each face adds its unit normal to its three vertices, then each sum is
//! normalized).

use crate::fixmath::{normalize_q30_i64, UNIT15};
use crate::scene::{check_positions, check_triangles, Normal, Position, VertexIndex};
use crate::{BufferKind, Error};
use fixed::types::I2F14;

/// The unit face normal `normalize((B-A) x (C-A))` in Q1.30, or `None` for a zero-area triangle.
///
/// Coordinates are within ±2^28, so edge components are within ±2^29, the cross product's
/// components within ±2^59 (exact in `i64`), and a zero-area triangle is detected exactly.
pub fn face_normal(a: Position, b: Position, c: Position) -> Option<[i32; 3]> {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let n = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    normalize_q30_i64(n)
}

/// A vertex whose face normals sum to a vector shorter than this (2^-12 of a unit, in Q1.30)
/// gets the zero normal: its faces cancel, and the sum's direction is rounding noise.
pub const CANCELLED_SUM: i64 = 1 << 18;

fn sub(a: Position, b: Position) -> [i64; 3] {
    [
        a[0] as i64 - b[0] as i64,
        a[1] as i64 - b[1] as i64,
        a[2] as i64 - b[2] as i64,
    ]
}

/// Computes one unit normal per vertex into `normals`, using `sums` (one entry per vertex) as
/// scratch for the face-normal sums (Q1.30 per component: a vertex of all 2^24 triangles sums
/// below 2^54, so no mesh the core accepts overflows them).
///
/// A zero-area triangle adds nothing. A vertex whose sum is shorter than [`CANCELLED_SUM`]
/// (it belongs to no triangle, or its faces cancel, as a triangle and its mirror image do) gets
/// the zero normal: point lights then give it no diffuse or specular light, only ambient.
///
/// ```
/// use fixshade_core::{vertex_normals, Normal};
/// let positions = [[0, 0, 0], [1 << 20, 0, 0], [0, 1 << 20, 0]];
/// let mut normals = [Normal::default(); 3];
/// let mut sums = [[0; 3]; 3];
/// vertex_normals(&positions, &[[0u16, 1, 2]], &mut normals, &mut sums).unwrap();
/// assert_eq!(normals[0][2].to_num::<f32>(), 1.0);
/// ```
pub fn vertex_normals<I: VertexIndex>(
    positions: &[Position],
    triangles: &[[I; 3]],
    normals: &mut [Normal],
    sums: &mut [[i64; 3]],
) -> Result<(), Error> {
    for (buf, len) in [
        (BufferKind::Normals, normals.len()),
        (BufferKind::Normals, sums.len()),
    ] {
        if len != positions.len() {
            return Err(Error::BufferSize {
                buffer: buf,
                expected: positions.len(),
                actual: len,
            });
        }
    }
    check_positions(positions)?;
    check_triangles(triangles, positions.len())?;
    sums.fill([0; 3]);
    for t in triangles {
        let [a, b, c] = [t[0].index(), t[1].index(), t[2].index()];
        let Some(n) = face_normal(positions[a], positions[b], positions[c]) else {
            continue;
        };
        for v in [a, b, c] {
            for k in 0..3 {
                sums[v][k] += n[k] as i64;
            }
        }
    }
    for (n, s) in normals.iter_mut().zip(sums.iter()) {
        // Shorter than 2^18 only if every component is; then the squares sum below 3 2^36.
        let cancelled = s.iter().all(|c| c.unsigned_abs() < CANCELLED_SUM as u64)
            && s.iter().map(|c| c * c).sum::<i64>() < CANCELLED_SUM * CANCELLED_SUM;
        *n = match normalize_q30_i64(*s) {
            // Q1.30 rounded to Q1.14.
            Some(u) if !cancelled => u.map(|c| I2F14::from_bits(((c + (1 << 15)) >> 16) as i16)),
            _ => [I2F14::ZERO; 3],
        };
    }
    Ok(())
}

/// A normal as an `i32` vector in Q1.15, the per-pixel unit format.
#[inline]
pub(crate) fn normal_q15(n: &Normal) -> [i32; 3] {
    n.map(|c| (c.to_bits() as i32) << 1)
}

const _: () = assert!(UNIT15 == 2 << 14);

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    fn as_f64(n: &Normal) -> [f64; 3] {
        n.map(|c| c.to_num::<f64>())
    }

    #[test]
    fn face_normal_is_unit_and_oriented() {
        let n = face_normal([0, 0, 0], [1000, 0, 0], [0, 1000, 0]).unwrap();
        assert_eq!(n, [0, 0, 1 << 30]);
        let n = face_normal([0, 0, 0], [0, 1000, 0], [1000, 0, 0]).unwrap();
        assert_eq!(n, [0, 0, -(1 << 30)]);
    }

    #[test]
    fn zero_area_triangles_have_no_normal() {
        assert!(face_normal([5, 5, 5], [5, 5, 5], [9, 1, 2]).is_none());
        assert!(face_normal([0, 0, 0], [1, 2, 3], [2, 4, 6]).is_none());
        let m = MAX_COORD_T;
        assert!(face_normal([-m, -m, -m], [0, 0, 0], [m, m, m]).is_none());
    }
    const MAX_COORD_T: i32 = crate::MAX_COORD;

    #[test]
    fn extreme_coordinates_keep_their_direction() {
        let m = crate::MAX_COORD;
        let n = face_normal([-m, -m, 0], [m, -m, 0], [-m, m, 0]).unwrap();
        assert_eq!(n, [0, 0, 1 << 30]);
        // A tiny triangle far from the origin.
        let n = face_normal([m, m, m], [m - 1, m, m], [m, m - 1, m]).unwrap();
        assert_eq!(n, [0, 0, 1 << 30]);
    }

    #[test]
    fn vertex_normal_averages_faces_and_handles_cancelling() {
        // Two faces of a roof: normals (0, 1, 1)/sqrt2 and (0, -1, 1)/sqrt2 meet at the ridge.
        let p = [[0, 0, 0], [100, 0, 0], [0, 100, -100], [0, -100, -100]];
        let t: [[u16; 3]; 2] = [[0, 1, 2], [0, 3, 1]];
        let mut normals = [Normal::default(); 4];
        let mut sums = [[0; 3]; 4];
        vertex_normals(&p, &t, &mut normals, &mut sums).unwrap();
        let r = as_f64(&normals[0]);
        assert!(
            r[0].abs() < 1e-4 && r[1].abs() < 1e-4 && (r[2] - 1.0).abs() < 1e-4,
            "{r:?}"
        );

        // A triangle and its mirror image cancel: the documented fallback is the zero normal.
        let p = [[0, 0, 0], [100, 0, 0], [0, 100, 0]];
        let t: [[u16; 3]; 2] = [[0, 1, 2], [0, 2, 1]];
        let mut normals = [Normal::default(); 3];
        let mut sums = [[0; 3]; 3];
        vertex_normals(&p, &t, &mut normals, &mut sums).unwrap();
        assert!(normals.iter().all(|n| n.iter().all(|c| *c == I2F14::ZERO)));
    }

    /// Two faces folded onto each other meet at an edge; their normals nearly cancel. The sum's
    /// direction is kept to well within 1e-3 while it is longer than the threshold, and the zero
    /// normal is given below it (a case the random-scene test found: Q1.16 face normals put a
    /// sum of 1.2e-4 0.05 rad off, and the specular light 30 % off).
    #[test]
    fn nearly_cancelling_faces() {
        let (a, b) = ([0, 0, 0], [1 << 24, 0, 0]);
        let mut worst = 0.0f64;
        for k in 0..200 {
            // The second face's far corner lifted off the first's plane by `lift`, on its side.
            let lift = 1i32 << (k % 20);
            let c = [(k * 7919) % (1 << 20) + (1 << 22), 1 << 24, 0];
            let d = [(k * 104_729) % (1 << 20) + (1 << 22), 1 << 24, lift];
            let p = [a, b, c, d];
            let t: [[u16; 3]; 2] = [[0, 1, 2], [0, 3, 1]];
            let mut normals = [Normal::default(); 4];
            let mut sums = [[0; 3]; 4];
            vertex_normals(&p, &t, &mut normals, &mut sums).unwrap();
            // The exact sum at vertex 0, in f64.
            let unit = |v: [f64; 3]| {
                let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                v.map(|c| c / l)
            };
            let face = |p: [i32; 3], q: [i32; 3], r: [i32; 3]| {
                let e1 = [0, 1, 2].map(|i| (q[i] - p[i]) as f64);
                let e2 = [0, 1, 2].map(|i| (r[i] - p[i]) as f64);
                unit([
                    e1[1] * e2[2] - e1[2] * e2[1],
                    e1[2] * e2[0] - e1[0] * e2[2],
                    e1[0] * e2[1] - e1[1] * e2[0],
                ])
            };
            let (f1, f2) = (face(a, b, c), face(a, d, b));
            let sum = [0, 1, 2].map(|i| f1[i] + f2[i]);
            let len = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]).sqrt();
            let got = as_f64(&normals[0]);
            let limit = CANCELLED_SUM as f64 / (1u64 << 30) as f64;
            if len < limit * 0.99 {
                assert_eq!(got, [0.0; 3], "sum {len:e}");
            } else if len > limit * 1.01 {
                let want = unit(sum);
                let err = (0..3).map(|i| (got[i] - want[i]).abs()).fold(0.0, f64::max);
                worst = worst.max(err);
            }
        }
        // Q1.14 output rounding is 3e-5; the sums' own rounding adds at most 2^-30 per face.
        assert!(worst < 1e-4, "worst {worst:e}");
    }

    #[test]
    fn vertex_normals_checks_its_input() {
        let p = [[0, 0, 0], [100, 0, 0], [0, 100, 0]];
        let mut normals = [Normal::default(); 3];
        let mut sums = [[0; 3]; 2];
        assert!(matches!(
            vertex_normals(&p, &[[0u16, 1, 2]], &mut normals, &mut sums),
            Err(Error::BufferSize { .. })
        ));
        let mut sums = [[0; 3]; 3];
        assert_eq!(
            vertex_normals(&p, &[[0u16, 1, 3]], &mut normals, &mut sums),
            Err(Error::IndexOutOfRange {
                triangle: 0,
                index: 3,
                vertices: 3
            })
        );
    }
}
