//! Stage 3: the vertex stage. Each vertex is transformed once per frame: camera coordinates,
//! clip outcode, screen position (when inside every clip plane) and its shading attribute:
//! the lit colour for Gouraud, the normal in camera axes for Phong.

use crate::camera::{Camera, Projection};
use crate::fixmath::{normalize_q15_wide, shl_u64, Divisor};
use crate::light::LightModel;
use crate::normals::normal_q15;
use crate::scene::{Color, Normal, Position};

/// One vertex after the vertex stage (per-frame scratch, one per mesh vertex).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ProjectedVertex {
    /// Camera coordinates, grid units (below 2^30).
    pub(crate) cam: [i32; 3],
    /// Screen position in Q.12 pixels (valid when `outcode == 0`).
    pub(crate) screen: [i32; 2],
    /// Bit `k` set when clip plane `k` is violated (near, left, right, top, bottom).
    pub(crate) outcode: u8,
    /// Gouraud: the lit colour, Q16 in [0, 65536] per channel. Phong: the normal in camera
    /// axes, Q1.14.
    pub(crate) shade: [i32; 3],
    /// `floor(log2 z)` of the camera depth (valid when `outcode == 0`, so `z >= near >= 1`).
    pub(crate) z_exp: u8,
    /// `floor(2^(30 + z_exp) / z)`, in (2^29, 2^30]: the reciprocal depth, divided once per
    /// vertex; each triangle shifts it to its own depth scale (see `render::corner_depths`).
    pub(crate) inv_z: u32,
}

/// One slot of a streaming frame's vertex cache (see [`crate::Frame::render_band_with_cache`]):
/// a mesh vertex's index and what an unclipped triangle reads of its [`ProjectedVertex`]
/// (screen position, reciprocal depth and, once a filled triangle has asked for it, shading
/// attribute), in 28 bytes. A vertex that needs clipping is not kept (it is transformed again
/// when asked for), and neither is one of index `2^24 - 1` or more, so a vertex from the cache
/// carries no camera coordinates; `Frame::draw` runs the vertex stage again for a clipped
/// triangle's corners.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VertexSlot {
    /// The mesh vertex's index (below `2^24 - 1`) in bits 0..24 and its `z_exp` (at most 30)
    /// above; all ones for an empty slot, whose index bits no kept vertex has.
    tag: u32,
    screen: [i32; 2],
    inv_z: u32,
    /// The shading attribute once held, else [`ProjectedVertex::NO_SHADE`]. Unpacked: 18-bit
    /// fields in one word took the Cortex-M0 1.4 % more instructions a frame to pack and unpack.
    shade: [i32; 3],
}

/// The tag's index bits; `INDEX_BITS` itself (all ones) is no kept vertex's index.
#[cfg(feature = "streaming")]
const INDEX_BITS: u32 = (1 << 24) - 1;

impl VertexSlot {
    /// An empty slot, for initializing caches in `static`s or arrays.
    pub const EMPTY: VertexSlot = VertexSlot {
        tag: u32::MAX,
        screen: [0; 2],
        inv_z: 0,
        shade: ProjectedVertex::NO_SHADE,
    };
}

/// What streaming frames (cargo feature `streaming`) keep and read; a cached frame ignores the
/// cache.
#[cfg(feature = "streaming")]
impl VertexSlot {
    /// Whether this slot holds mesh vertex `index`.
    #[inline]
    pub(crate) fn holds(&self, index: usize) -> bool {
        // No kept vertex's index is INDEX_BITS: an empty slot holds nothing.
        index < INDEX_BITS as usize && (self.tag & INDEX_BITS) as usize == index
    }

    /// The vertex held for mesh vertex `index`, if this slot holds it (camera coordinates
    /// zero, and the shading attribute [`ProjectedVertex::NO_SHADE`] unless held: see the
    /// type).
    #[inline]
    pub(crate) fn get(&self, index: usize) -> Option<ProjectedVertex> {
        if !self.holds(index) {
            return None;
        }
        Some(ProjectedVertex {
            cam: [0; 3],
            screen: self.screen,
            outcode: 0,
            shade: self.shade,
            z_exp: (self.tag >> 24) as u8,
            inv_z: self.inv_z,
        })
    }

    /// A slot holding `vertex` for mesh vertex `index`, with its shading attribute (or
    /// [`ProjectedVertex::NO_SHADE`] until it is found), or an empty slot for a vertex that
    /// needs clipping or whose index is `2^24 - 1` or more.
    #[inline]
    pub(crate) fn new(index: usize, vertex: &ProjectedVertex) -> VertexSlot {
        if vertex.outcode != 0 || index >= INDEX_BITS as usize {
            return VertexSlot::EMPTY;
        }
        VertexSlot {
            // z_exp <= 30 for an unclipped vertex (z below 2^31).
            tag: index as u32 | (vertex.z_exp as u32) << 24,
            screen: vertex.screen,
            inv_z: vertex.inv_z,
            shade: vertex.shade,
        }
    }

    /// Keeps the shading attribute `shade` in this slot.
    #[inline]
    pub(crate) fn set_shade(&mut self, shade: [i32; 3]) {
        self.shade = shade;
    }
}

impl Default for VertexSlot {
    fn default() -> Self {
        VertexSlot::EMPTY
    }
}

impl ProjectedVertex {
    /// The shading attribute of a streamed vertex whose attribute has not been found yet: no
    /// vertex stage gives it (each component is below 2^17 in magnitude).
    pub(crate) const NO_SHADE: [i32; 3] = [i32::MIN; 3];

    /// A zeroed entry, for initializing scratch in `static`s.
    pub const ZERO: ProjectedVertex = ProjectedVertex {
        cam: [0; 3],
        screen: [0; 2],
        outcode: 0,
        shade: [0; 3],
        z_exp: 0,
        inv_z: 0,
    };
}

/// Unit vector from `p` toward `target` (Q1.15), or zero when they coincide.
#[inline]
pub(crate) fn direction(p: Position, target: [i64; 3]) -> [i32; 3] {
    let d = [0, 1, 2].map(|k| target[k] - p[k] as i64); // |.| < 2^61
    normalize_q15_wide(d, true).unwrap_or([0; 3])
}

/// The light formula at one vertex (its position, normal and colour).
pub(crate) fn light_vertex(
    model: &LightModel,
    eye: Position,
    p: Position,
    n: &Normal,
    c: &Color,
) -> [i32; 3] {
    let v = direction(p, eye.map(|c| c as i64));
    let color = c.map(|c| c.to_bits() as u32);
    // Q16 in [0, 2^16]: fits i32.
    model
        .intensity_with(normal_q15(n), false, v, color, |light| {
            direction(p, light.position)
        })
        .map(|c| c as i32)
}

/// Transforms one vertex (its `shade` attribute is left to the frame).
#[inline]
pub(crate) fn project_vertex(
    camera: &Camera,
    projection: &Projection,
    p: Position,
) -> ProjectedVertex {
    let cam = camera.to_camera(p);
    let outcode = projection.outcode(cam, camera.near());
    let (screen, z_exp, inv_z) = if outcode == 0 {
        // z in [near, 2^30): q <= 29, and 2^(30 + q) < 2^60. One reciprocal serves the three
        // divisions by z.
        let z = cam[2] as u32;
        let q = 31 - crate::fixmath::leading_zeros_u32(z);
        let z_div = Divisor::new(z.max(1)).unwrap_or(Divisor::ONE); // z >= near >= 1 here
        let inv = z_div.divide(shl_u64(1, 30 + q)) as u32;
        (projection.project(cam, &z_div), q as u8, inv)
    } else {
        ([0; 2], 0, 0)
    };
    ProjectedVertex {
        cam,
        screen,
        outcode,
        shade: [0; 3],
        z_exp,
        inv_z,
    }
}

#[cfg(all(test, feature = "streaming"))] // only streaming frames have a vertex cache
mod tests {
    use super::*;

    /// A slot gives back every field an unclipped triangle reads, at the ends of their ranges,
    /// keeps a shading attribute only once it is given and only if it fits, and keeps nothing for
    /// a vertex that needs clipping.
    #[test]
    fn slots_keep_what_unclipped_triangles_read() {
        let big = 1 << 17;
        for (index, shade, z_exp, inv_z) in [
            (77usize, [0, 65536, 1 << 15], 0, 1 << 30),
            (0, [-big, big - 1, -1], 29, (1 << 29) + 1),
            ((1 << 24) - 2, [-(1 << 14), 1 << 14, 0], 30, 0x2345_6789),
        ] {
            let v = ProjectedVertex {
                cam: [1, 2, 3],
                screen: [-(1 << 27), (1 << 27) - 1],
                outcode: 0,
                shade,
                z_exp,
                inv_z,
            };
            let got = VertexSlot::new(index, &v).get(index).unwrap();
            assert_eq!(got, ProjectedVertex { cam: [0; 3], ..v });
            for other in [index + 1, index + (1 << 24), index ^ 1] {
                assert_eq!(
                    VertexSlot::new(index, &v).get(other),
                    None,
                    "{index} {other}"
                );
            }
            // Geometry first, the shading attribute later.
            let bare = ProjectedVertex {
                shade: ProjectedVertex::NO_SHADE,
                ..v
            };
            let mut slot = VertexSlot::new(index, &bare);
            assert_eq!(
                slot.get(index).unwrap(),
                ProjectedVertex {
                    cam: [0; 3],
                    ..bare
                }
            );
            slot.set_shade(shade);
            assert_eq!(slot.get(index).unwrap(), got);
        }
        // Nothing is kept for a vertex that needs clipping, nor for indices from 2^24 - 1 up
        // (the empty slot's tag), and an empty slot holds no index.
        let clipped = ProjectedVertex {
            outcode: 1,
            ..ProjectedVertex::ZERO
        };
        assert_eq!(VertexSlot::new(5, &clipped), VertexSlot::EMPTY);
        for index in [(1 << 24) - 1, 1 << 24, usize::MAX] {
            assert_eq!(
                VertexSlot::new(index, &ProjectedVertex::ZERO),
                VertexSlot::EMPTY
            );
        }
        for index in [
            0,
            5,
            (1 << 24) - 2,
            (1 << 24) - 1,
            1 << 24,
            u32::MAX as usize,
        ] {
            assert_eq!(VertexSlot::EMPTY.get(index), None, "{index}");
        }
        assert_eq!(core::mem::size_of::<VertexSlot>(), 28);
    }
}
