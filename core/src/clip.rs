//! Stage 4: clipping in camera space against the near plane and the guard band
//! (Sutherland-Hodgman). A triangle becomes a convex polygon of at most 8 vertices.
//!
//! The intersection on an edge is always computed from its inside vertex toward its outside
//! vertex, so two triangles sharing an edge get the same new vertex (no cracks). Polygon
//! positions keep 16 fraction bits: a vertex cut at the guard band lies at a small depth far
//! off screen, and rounding it to whole grid units would tilt the triangle's depth plane.
//! Clipping is rare, so it runs in `i128`.

use crate::camera::Projection;
use crate::fixmath::div_i128;
use heapless::Vec;

/// Fraction bits of polygon positions.
pub(crate) const CAM_FRACTION: u32 = 16;

/// Attributes a polygon vertex carries: the most any shading has (Phong's six). Shadings with
/// fewer leave the rest zero, so that one copy of the clipper serves them all.
pub(crate) const CLIP_ATTRS: usize = 6;

/// A polygon vertex: camera coordinates in Q.16 grid units (below 2^46) and attributes (below
/// 2^16 in magnitude), both interpolated linearly in camera space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ClipVertex {
    pub cam: [i64; 3],
    pub attrs: [i32; CLIP_ATTRS],
}

/// 3 vertices plus at most one per clip plane (5 planes).
pub(crate) const MAX_POLYGON: usize = 8;
pub(crate) type Polygon = Vec<ClipVertex, MAX_POLYGON>;

/// Clips `poly` against every plane named in `planes` (outcode bits). The result may be empty.
#[inline(never)]
pub(crate) fn clip_polygon(
    poly: Polygon,
    planes: u8,
    projection: &Projection,
    near: i32,
) -> Polygon {
    let mut current = poly;
    for plane in 0..5 {
        if planes & (1 << plane) == 0 || current.is_empty() {
            continue;
        }
        let mut next: Polygon = Vec::new();
        let n = current.len();
        for i in 0..n {
            let a = current[i];
            let b = current[(i + 1) % n];
            let fa = projection.plane_values_q16(a.cam, near)[plane];
            let fb = projection.plane_values_q16(b.cam, near)[plane];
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
        v.cam[2] = v.cam[2].max((near as i64) << CAM_FRACTION);
    }
    current
}

/// Fraction bits of the clip parameter `t`.
const T_FRACTION: u32 = 60;

/// The point where the edge from `inside` (plane value `fi >= 0`) to `outside` (`fo < 0`)
/// crosses the plane: `inside + t (outside - inside)`, `t = fi / (fi - fo)` in Q0.60. The 60
/// bits matter: an edge from a point at the near plane to one 2^24 times deeper crosses the
/// guard band at a small depth, whose relative precision `t` must carry.
fn intersect(inside: &ClipVertex, outside: &ClipVertex, fi: i128, fo: i128) -> ClipVertex {
    // fi - fo > 0 and below 2^79: scale both down until the difference is below 2^66, so that
    // fi << 60 < 2^126.
    let den = fi - fo;
    let sh = (128 - den.leading_zeros()).saturating_sub(66);
    let (fi, den) = (fi >> sh, (den >> sh).max(1));
    let t = div_i128(fi << T_FRACTION, den).clamp(0, 1 << T_FRACTION); // [0, 2^60]

    let mut attrs = [0; CLIP_ATTRS];
    for k in 0..CLIP_ATTRS {
        attrs[k] = lerp(inside.attrs[k] as i64, outside.attrs[k] as i64, t) as i32;
    }
    ClipVertex {
        cam: [0, 1, 2].map(|k| lerp(inside.cam[k], outside.cam[k], t)),
        attrs,
    }
}

/// `a + t (b - a)` rounded, for `t` in Q0.60 (`[0, 2^60]`) and `|b - a| < 2^48`: products below
/// 2^108. Out of line: nine 128-bit products written inline would be a kilobyte of Thumb code.
#[inline(never)]
fn lerp(a: i64, b: i64, t: i128) -> i64 {
    let d = b as i128 - a as i128;
    (a as i128 + ((d * t + (1 << (T_FRACTION - 1))) >> T_FRACTION)) as i64
}
