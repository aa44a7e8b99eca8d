//! Stage 3: the vertex stage. Each vertex is transformed once per frame (camera coordinates,
//! clip outcode, screen position when inside every clip plane), and its shading attribute
//! (the lit colour for Gouraud, the normal in camera axes for Phong) is found once, when the
//! first filled triangle that uses it asks for it.

use crate::camera::{Camera, Projection};
use crate::fixmath::{normalize_q15_wide, shl_u64, Divisor};
use crate::light::LightModel;
use crate::normals::normal_q15;
use crate::scene::{Color, Normal, Position};
use core::sync::atomic::{AtomicI32, Ordering};

/// One vertex after the vertex stage, an entry of a cached frame's scratch (one per mesh
/// vertex): its transform and projection, made by [`crate::Frame::new`], and its shading
/// attribute, found only once a filled triangle asks for it. Not `Copy` (the attribute is kept
/// through a shared reference, see `VertexShade`): an array of them is made from
/// [`ProjectedVertex::ZERO`] (`[ProjectedVertex::ZERO; N]`), a `Vec` by cloning.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ProjectedVertex {
    pub(crate) corner: Corner,
    pub(crate) shade: VertexShade,
}

/// A vertex transformed and projected: what the triangle walk reads of a corner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Corner {
    /// Camera coordinates, grid units (below 2^30).
    pub cam: [i32; 3],
    /// Screen position in Q.12 pixels (valid when `outcode == 0`).
    pub screen: [i32; 2],
    /// Bit `k` set when clip plane `k` is violated (near, left, right, top, bottom).
    pub outcode: u8,
    /// `floor(log2 z)` of the camera depth (valid when `outcode == 0`, so `z >= near >= 1`).
    pub z_exp: u8,
    /// `floor(2^(30 + z_exp) / z)`, in (2^29, 2^30]: the reciprocal depth, divided once per
    /// vertex; each triangle shifts it to its own depth scale (see `render::corner_depths`).
    pub inv_z: u32,
}

/// The shading attribute of a vertex whose attribute has not been found yet: no vertex stage
/// gives it (each component is below 2^17 in magnitude). Gouraud's is the lit colour, Q16 in
/// [0, 65536] per channel; Phong's the normal in camera axes, Q1.14.
pub(crate) const NO_SHADE: [i32; 3] = [i32::MIN; 3];

/// A vertex's shading attribute as a cached frame's scratch keeps it: [`NO_SHADE`] until a
/// filled triangle asks for it, then its value. Most vertices of a closed mesh belong
/// only to triangles that draw nothing (hidden, or covering no pixel centre): on the course
/// scene, 1 950 of the 4 998 are ever asked for at 240 x 240 (2 315 at 512 x 512), and Gouraud's
/// per-vertex light runs for those alone.
///
/// The three components are atomic words, read and written with relaxed ordering, because
/// threads drawing bands of one frame share its scratch and may ask for the same vertex at
/// once. Each then finds the same value (the vertex stage is deterministic) and writes it: a
/// word holds either `NO_SHADE`'s component, which no value has, or that value, never anything
/// else. A reader that meets a component not yet written finds the value itself. Relaxed
/// atomic loads and stores are plain loads and stores on every target (a Cortex-M0 included).
#[derive(Debug)]
pub(crate) struct VertexShade([AtomicI32; 3]);

impl VertexShade {
    /// A shading attribute of value `v`.
    #[inline]
    pub(crate) const fn new(v: [i32; 3]) -> VertexShade {
        VertexShade([
            AtomicI32::new(v[0]),
            AtomicI32::new(v[1]),
            AtomicI32::new(v[2]),
        ])
    }

    /// The value held, or `None` while any component is `NO_SHADE`'s.
    #[inline]
    pub(crate) fn get(&self) -> Option<[i32; 3]> {
        let v = self.value();
        (!v.contains(&NO_SHADE[0])).then_some(v)
    }

    /// The components as they are.
    #[inline]
    pub(crate) fn value(&self) -> [i32; 3] {
        [0, 1, 2].map(|k| self.0[k].load(Ordering::Relaxed))
    }

    /// Keeps the value `v` (found for this vertex: every writer writes the same).
    #[inline]
    pub(crate) fn set(&self, v: [i32; 3]) {
        for (word, c) in self.0.iter().zip(v) {
            word.store(c, Ordering::Relaxed);
        }
    }
}

impl Clone for VertexShade {
    fn clone(&self) -> VertexShade {
        VertexShade::new(self.value())
    }
}

impl PartialEq for VertexShade {
    fn eq(&self, other: &VertexShade) -> bool {
        self.value() == other.value()
    }
}

impl Eq for VertexShade {}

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
    /// The shading attribute once held, else [`NO_SHADE`]. Unpacked: 18-bit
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
        shade: NO_SHADE,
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

    /// The corner held for mesh vertex `index`, if this slot holds it (camera coordinates
    /// zero: see the type).
    #[inline]
    pub(crate) fn get(&self, index: usize) -> Option<Corner> {
        if !self.holds(index) {
            return None;
        }
        Some(Corner {
            cam: [0; 3],
            screen: self.screen,
            outcode: 0,
            z_exp: (self.tag >> 24) as u8,
            inv_z: self.inv_z,
        })
    }

    /// The shading attribute held ([`NO_SHADE`] until [`VertexSlot::set_shade`]).
    #[inline]
    pub(crate) fn shade(&self) -> [i32; 3] {
        self.shade
    }

    /// A slot holding `vertex` for mesh vertex `index`, with no shading attribute yet, or an
    /// empty slot for a vertex that needs clipping or whose index is `2^24 - 1` or more.
    #[inline]
    pub(crate) fn new(index: usize, vertex: &Corner) -> VertexSlot {
        if vertex.outcode != 0 || index >= INDEX_BITS as usize {
            return VertexSlot::EMPTY;
        }
        VertexSlot {
            // z_exp <= 30 for an unclipped vertex (z below 2^31).
            tag: index as u32 | (vertex.z_exp as u32) << 24,
            screen: vertex.screen,
            inv_z: vertex.inv_z,
            shade: NO_SHADE,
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
    /// An entry of all zero bits, for initializing scratch in `static`s (zero-initialized, so
    /// it takes no flash) and arrays. [`crate::Frame::new`] overwrites every entry, so what an
    /// entry held before never shows.
    // Each use is a new entry, as `[ProjectedVertex::ZERO; N]` needs: the attribute's atomics
    // are never written through the constant itself.
    #[allow(clippy::declare_interior_mutable_const)]
    pub const ZERO: ProjectedVertex = ProjectedVertex {
        corner: Corner::ZERO,
        shade: VertexShade::new([0; 3]),
    };
}

impl Default for ProjectedVertex {
    /// [`ProjectedVertex::ZERO`].
    fn default() -> Self {
        ProjectedVertex::ZERO
    }
}

impl Corner {
    /// Every field zero.
    pub const ZERO: Corner = Corner {
        cam: [0; 3],
        screen: [0; 2],
        outcode: 0,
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

/// Transforms and projects one vertex.
#[inline]
pub(crate) fn project_vertex(camera: &Camera, projection: &Projection, p: Position) -> Corner {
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
    Corner {
        cam,
        screen,
        outcode,
        z_exp,
        inv_z,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slot gives back every field an unclipped triangle reads, at the ends of their ranges,
    /// keeps a shading attribute only once it is given, and keeps nothing for a vertex that
    /// needs clipping.
    #[test]
    #[cfg(feature = "streaming")] // only streaming frames have a vertex cache
    fn slots_keep_what_unclipped_triangles_read() {
        let big = 1 << 17;
        for (index, shade, z_exp, inv_z) in [
            (77usize, [0, 65536, 1 << 15], 0, 1 << 30),
            (0, [-big, big - 1, -1], 29, (1 << 29) + 1),
            ((1 << 24) - 2, [-(1 << 14), 1 << 14, 0], 30, 0x2345_6789),
        ] {
            let v = Corner {
                cam: [1, 2, 3],
                screen: [-(1 << 27), (1 << 27) - 1],
                outcode: 0,
                z_exp,
                inv_z,
            };
            let mut slot = VertexSlot::new(index, &v);
            assert_eq!(slot.get(index), Some(Corner { cam: [0; 3], ..v }));
            for other in [index + 1, index + (1 << 24), index ^ 1] {
                assert_eq!(slot.get(other), None, "{index} {other}");
            }
            // Geometry first, the shading attribute later.
            assert_eq!(slot.shade(), NO_SHADE);
            slot.set_shade(shade);
            assert_eq!(slot.shade(), shade);
            assert_eq!(slot.get(index), Some(Corner { cam: [0; 3], ..v }));
        }
        // Nothing is kept for a vertex that needs clipping, nor for indices from 2^24 - 1 up
        // (the empty slot's tag), and an empty slot holds no index.
        let clipped = Corner {
            outcode: 1,
            ..Corner::ZERO
        };
        assert_eq!(VertexSlot::new(5, &clipped), VertexSlot::EMPTY);
        for index in [(1 << 24) - 1, 1 << 24, usize::MAX] {
            assert_eq!(VertexSlot::new(index, &Corner::ZERO), VertexSlot::EMPTY);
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

    /// A kept shading attribute is none until every component is written, whatever order
    /// threads write them in, and then the value written.
    #[test]
    fn vertex_shades_are_found_once_every_component_is_written() {
        let value = [65536, 0, -(1 << 14)];
        let shade = VertexShade::new(NO_SHADE);
        assert_eq!(shade.get(), None);
        // A partly written attribute (as another thread may leave it for a moment) is none.
        for k in 0..3 {
            let part = VertexShade::new(NO_SHADE);
            part.0[k].store(value[k], Ordering::Relaxed);
            assert_eq!(part.get(), None, "{k}");
        }
        shade.set(value);
        assert_eq!(shade.get(), Some(value));
        assert_eq!(shade.clone(), shade);
        let zero = ProjectedVertex::ZERO;
        // 40 bytes an entry, as `info` reports for a scene's scratch.
        assert_eq!(core::mem::size_of::<ProjectedVertex>(), 40);
        // All zero bits, so that a `static` scratch is zero-initialized (`.bss`, no flash).
        assert_eq!(zero.shade.value(), [0; 3]);
        assert_eq!(zero.corner, Corner::default());
    }
}
