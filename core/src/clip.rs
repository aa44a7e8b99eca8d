//! Stage 4: clipping in camera space against the near plane and the guard band
//! (Sutherland-Hodgman). A triangle becomes a convex polygon of at most 8 vertices.
//!
//! The intersection on an edge is always computed from its inside vertex toward its outside
//! vertex, so two triangles sharing an edge get the same new vertex (no cracks).

use crate::camera::Projection;
use heapless::Vec;

/// A polygon vertex: camera coordinates (below 2^30) and `K` attributes (below 2^16 in
/// magnitude), both interpolated linearly in camera space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ClipVertex<const K: usize> {
    pub cam: [i32; 3],
    pub attrs: [i32; K],
}

/// 3 vertices plus at most one per clip plane (5 planes).
pub(crate) const MAX_POLYGON: usize = 8;
pub(crate) type Polygon<const K: usize> = Vec<ClipVertex<K>, MAX_POLYGON>;

/// Clips `poly` against every plane named in `planes` (outcode bits). The result may be empty.
pub(crate) fn clip_polygon<const K: usize>(
    poly: &Polygon<K>,
    planes: u8,
    projection: &Projection,
    near: i32,
) -> Polygon<K> {
    let mut current = poly.clone();
    for plane in 0..5 {
        if planes & (1 << plane) == 0 || current.is_empty() {
            continue;
        }
        let mut next: Polygon<K> = Vec::new();
        let n = current.len();
        for i in 0..n {
            let a = current[i];
            let b = current[(i + 1) % n];
            let fa = projection.plane_values(a.cam, near)[plane];
            let fb = projection.plane_values(b.cam, near)[plane];
            if fa >= 0 {
                // At most one vertex pushed per input vertex plus one per crossing; a convex
                // polygon crosses a plane twice at most, so 8 is never exceeded.
                let _ = next.push(a);
            }
            if (fa >= 0) != (fb >= 0) {
                let (inside, outside, fi, fo) = if fa >= 0 {
                    (a, b, fa, fb)
                } else {
                    (b, a, fb, fa)
                };
                let _ = next.push(intersect(&inside, &outside, fi, fo));
            }
        }
        current = next;
    }
    // The near plane keeps z >= near; rounding may leave a new vertex one unit short.
    for v in current.iter_mut() {
        v.cam[2] = v.cam[2].max(near);
    }
    current
}

/// The point where the edge from `inside` (plane value `fi >= 0`) to `outside` (`fo < 0`)
/// crosses the plane: `inside + t (outside - inside)`, `t = fi / (fi - fo)` in Q0.30.
fn intersect<const K: usize>(
    inside: &ClipVertex<K>,
    outside: &ClipVertex<K>,
    fi: i64,
    fo: i64,
) -> ClipVertex<K> {
    // |fi|, |fo| < 2^62: the Q0.30 quotient needs i128. fi - fo > 0.
    let t = (((fi as i128) << 30) / (fi as i128 - fo as i128)) as i64; // [0, 2^30)
    let lerp = |a: i32, b: i32| -> i32 {
        // |b - a| < 2^31, t < 2^30: product below 2^61.
        let d = b as i64 - a as i64;
        (a as i64 + ((d * t + (1 << 29)) >> 30)) as i32
    };
    let mut attrs = [0; K];
    for k in 0..K {
        attrs[k] = lerp(inside.attrs[k], outside.attrs[k]);
    }
    ClipVertex {
        cam: [0, 1, 2].map(|k| lerp(inside.cam[k], outside.cam[k])),
        attrs,
    }
}
