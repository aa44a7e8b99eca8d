//! Streaming frames (cargo feature `streaming`): for small RAM, a frame keeps one byte per
//! vertex (its screen row group) instead of a [`ProjectedVertex`], walks the triangles for
//! each band on those bytes, and transforms the corners of the triangles that reach the band
//! again there, through a small vertex cache. Same pixels as a cached frame.

use super::*;
use crate::camera::SUBPIXEL_BITS;

/// Row bytes made by [`Frame::row_groups`] (kept in flash, say: `fixshade bake` writes them),
/// checked against their scene and image size, for [`Frame::new_streaming_baked`]. They are
/// checked once, here, rather than for every frame: this borrows the scene, so its mesh and
/// camera, on which the bytes depend, cannot change while it lives.
///
/// A scene with a fixed camera renders every frame from one check; the check costs about one
/// vertex transform per vertex (see the README's "Firmware" section for its count on a
/// Cortex-M0).
#[derive(Clone, Copy, Debug)]
pub struct BakedRows<'a, I: VertexIndex> {
    scene: &'a Scene<'a, I>,
    width: usize,
    height: usize,
    rows: &'a [u8],
    tops: &'a [u8],
    shift: u32,
    /// The largest row-group span of a triangle.
    reach: u8,
}

impl<'a, I: VertexIndex> BakedRows<'a, I> {
    /// Checks `rows` (one byte per vertex) and `tops` (one per triangle), made by
    /// [`Frame::row_groups`], against `scene` at `width x height`: each byte against its
    /// vertex or triangle, the same work as computing it. Bytes of another mesh, camera, lens
    /// or image size give [`Error::StaleRows`] or [`Error::StaleTops`], never a wrong image;
    /// a count that is not the mesh's gives [`Error::BufferSize`].
    pub fn new(
        scene: &'a Scene<'a, I>,
        width: usize,
        height: usize,
        rows: &'a [u8],
        tops: &'a [u8],
    ) -> Result<Self, Error> {
        let frame = Frame::for_rows(scene, width, height, rows.len())?;
        let triangles = scene.mesh.triangles();
        check_tops(triangles.len(), tops.len())?;
        let shift = row_group_shift(height);
        if let Some(vertex) = (0..rows.len()).find(|&k| rows[k] != frame.row_group(k, shift)) {
            return Err(Error::StaleRows { vertex });
        }
        let mut reach = 0;
        for (triangle, (t, &baked)) in triangles.iter().zip(tops).enumerate() {
            let (top, span) = triangle_top(rows, t);
            if top != baked {
                return Err(Error::StaleTops { triangle });
            }
            reach = reach.max(span);
        }
        Ok(BakedRows {
            scene,
            width,
            height,
            rows,
            tops,
            shift,
            reach,
        })
    }

    /// The scene the bytes were checked against.
    pub fn scene(&self) -> &'a Scene<'a, I> {
        self.scene
    }
}

/// Row-group byte of a vertex that needs clipping (or lies beyond the last group).
const ROW_UNKNOWN: u8 = 255;

/// A row group's side of a band (see [`BandWalk::sides`]): before its first row group.
const ABOVE: u8 = 1;
/// After its last row group.
const BELOW: u8 = 2;
/// A flag beside the side: a triangle with this top row byte may reach the band.
const TOP_REACHES: u8 = 4;

/// A triangle's top row byte and group span from its corners' row bytes: the least group and
/// `max - min`, or (255, 0) when a corner needs clipping. Corner indices were checked by the
/// mesh against the vertex count, which is `rows`' length.
fn triangle_top<I: VertexIndex>(rows: &[u8], t: &[I; 3]) -> (u8, u8) {
    let g = t.map(|i| rows.get(i.index()).copied().unwrap_or(ROW_UNKNOWN));
    let (lo, hi) = (g[0].min(g[1]).min(g[2]), g[0].max(g[1]).max(g[2]));
    if hi == ROW_UNKNOWN {
        (ROW_UNKNOWN, 0)
    } else {
        (lo, hi - lo)
    }
}

/// Top row bytes must be one per triangle.
fn check_tops(triangles: usize, tops: usize) -> Result<(), Error> {
    if tops == triangles {
        Ok(())
    } else {
        Err(Error::BufferSize {
            buffer: BufferKind::TriangleTops,
            expected: triangles,
            actual: tops,
        })
    }
}

/// The row groups of a streaming frame `height` rows tall (see [`Frame::row_groups`]): a
/// vertex's row byte is its screen row shifted right by this count, the least that keeps every
/// row of the image within 0..=254.
///
/// ```
/// assert_eq!(fixshade_core::row_group_shift(240), 0);
/// assert_eq!(fixshade_core::row_group_shift(512), 2);
/// ```
pub const fn row_group_shift(height: usize) -> u32 {
    let mut shift = 0;
    while (height >> shift) > 254 {
        shift += 1;
    }
    shift
}

impl<'a, I: VertexIndex> Frame<'a, I> {
    /// For small RAM: keeps one byte per vertex in `rows` (its screen row group) instead of a
    /// [`ProjectedVertex`] (40 bytes), and transforms the corners of each triangle that reaches
    /// a band again in that band. Same pixels as [`Frame::new`]; more work per band.
    pub fn new_streaming(
        scene: &'a Scene<'a, I>,
        options: Options,
        width: usize,
        height: usize,
        rows: &'a mut [u8],
    ) -> Result<Self, Error> {
        let mut frame = Frame::check(scene, options, width, height, rows.len())?;
        let shift = row_group_shift(height);
        for (k, out) in rows.iter_mut().enumerate() {
            *out = frame.row_group(k, shift);
        }
        frame.vertices = Vertices::Rows {
            rows,
            shift,
            tops: &[],
            reach: 0,
        };
        Ok(frame)
    }

    /// [`Frame::new_streaming`] from row bytes made before by [`Frame::row_groups`] and checked
    /// once by [`BakedRows::new`], so that they can live in flash (`fixshade bake` writes them)
    /// and the frame takes no RAM per vertex; each triangle's top row byte lets the band walk
    /// skip most triangles with one load. The frame is of the scene and image size the bytes
    /// were checked for, so making it checks only `options`.
    pub fn new_streaming_baked(baked: &BakedRows<'a, I>, options: Options) -> Result<Self, Error> {
        let mut frame = Frame::check(
            baked.scene,
            options,
            baked.width,
            baked.height,
            baked.rows.len(),
        )?;
        frame.vertices = Vertices::Rows {
            rows: baked.rows,
            shift: baked.shift,
            tops: baked.tops,
            reach: baked.reach,
        };
        Ok(frame)
    }

    /// The bytes of [`Frame::new_streaming_baked`] for `scene` at `width x height`: into
    /// `rows` (one per vertex) each vertex's screen row shifted right by the least count that
    /// keeps every row of the image within 254, or 255 for a vertex that needs clipping; into
    /// `tops` (one per triangle) the least of its corners' bytes, or 255 when one of them is.
    pub fn row_groups(
        scene: &'a Scene<'a, I>,
        width: usize,
        height: usize,
        rows: &mut [u8],
        tops: &mut [u8],
    ) -> Result<(), Error> {
        let frame = Frame::for_rows(scene, width, height, rows.len())?;
        let triangles = scene.mesh.triangles();
        check_tops(triangles.len(), tops.len())?;
        let shift = row_group_shift(height);
        for (k, out) in rows.iter_mut().enumerate() {
            *out = frame.row_group(k, shift);
        }
        for (t, out) in triangles.iter().zip(tops) {
            *out = triangle_top(rows, t).0;
        }
        Ok(())
    }

    /// A frame for finding row bytes only: they do not depend on the options, so any shading
    /// built in will do (at least one is).
    fn for_rows(
        scene: &'a Scene<'a, I>,
        width: usize,
        height: usize,
        vertices: usize,
    ) -> Result<Self, Error> {
        let shading = if Shading::Phong.is_built() {
            Shading::Phong
        } else {
            Shading::Gouraud
        };
        let options = Options {
            shading,
            ..Options::default()
        };
        Frame::check(scene, options, width, height, vertices)
    }

    /// Vertex `k`'s row group (its screen row `>> shift`), or [`ROW_UNKNOWN`] if it needs
    /// clipping.
    fn row_group(&self, k: usize, shift: u32) -> u8 {
        let p = self.scene.mesh.positions()[k];
        let v = project_vertex(&self.scene.camera, &self.projection, p);
        if v.outcode != 0 {
            ROW_UNKNOWN
        } else {
            // Screen y below 2^27 in magnitude; clamp to the image's groups.
            let row = (v.screen[1] >> SUBPIXEL_BITS).clamp(0, self.height() as i32 - 1);
            (row >> shift) as u8
        }
    }

    /// Vertex `k` of a streaming frame, from `cache` (a power of two long, or empty) or
    /// transformed now and kept there. The cache is two-way set associative: vertex `k` may be
    /// in either slot of set `k mod (len / 2)`, the one used last first (with one slot, that
    /// slot). On the course scene (64 slots, 7-row bands) that takes 18 % fewer transforms
    /// than mapping each vertex to one slot. Its shading attribute is not found here: most
    /// corners a band walks belong only to triangles that draw nothing there (hidden, or
    /// covering no pixel centre), so [`Frame::streamed_shade`] finds it only for triangles that
    /// are filled.
    #[inline]
    pub(super) fn streamed_vertex(&self, k: usize, cache: &mut [VertexSlot]) -> Corner {
        let Some(set) = cache_set(k, cache) else {
            return self.vertex_geometry(k); // no cache
        };
        if let Some(v) = set[0].get(k) {
            return v;
        }
        if let Some(v) = set.get(1).and_then(|s| s.get(k)) {
            set.swap(0, 1);
            return v;
        }
        let v = self.vertex_geometry(k);
        set.rotate_right(1); // the slot used less lately goes
        set[0] = VertexSlot::new(k, &v);
        v
    }

    /// The shading attribute of vertex `k` of a streaming frame: the one its cache slot holds,
    /// or found now and kept there if a slot still holds `k`. Out of line: one copy serves the
    /// three corners.
    #[inline(never)]
    pub(super) fn streamed_shade(&self, k: usize, cache: &mut [VertexSlot]) -> [i32; 3] {
        let slot = cache_set(k, cache).and_then(|set| set.iter_mut().find(|s| s.holds(k)));
        // NO_SHADE's first component is no vertex stage's.
        if let Some(held) = slot.as_ref().map(|s| s.shade()) {
            if held[0] != NO_SHADE[0] {
                return held;
            }
        }
        let shade = self.vertex_shade(k);
        if let Some(slot) = slot {
            slot.set_shade(shade);
        }
        shade
    }

    /// What [`next_reaching`] needs to walk a streaming frame for `band`; `None` for a cached
    /// frame, which draws every triangle.
    pub(super) fn band_walk(&self, band: &Range<Pixel>) -> Option<BandWalk<'a>> {
        let Vertices::Rows {
            rows,
            shift,
            tops,
            reach,
        } = self.vertices
        else {
            return None;
        };
        let first = (band.start >> shift).min(254) as usize;
        let last = ((band.end - 1) >> shift).min(254) as usize;
        // A triangle spans at most `reach` groups from its top: tops from `first - reach` to
        // `last` may reach the band, and `ROW_UNKNOWN` (a corner needs clipping) always may.
        let lowest = first.saturating_sub(reach as usize);
        let mut sides = [TOP_REACHES; 256];
        sides[..lowest].fill(ABOVE);
        sides[lowest..first].fill(ABOVE | TOP_REACHES);
        sides[last + 1..ROW_UNKNOWN as usize].fill(BELOW);
        Some(BandWalk { rows, sides, tops })
    }
}

/// How a streaming frame's band walk tests triangles against one band (see
/// [`next_reaching`]).
pub(super) struct BandWalk<'a> {
    /// The frame's row bytes, one per vertex.
    rows: &'a [u8],
    /// Each row group's side of the band: [`ABOVE`] before its first group, [`BELOW`] after
    /// its last (up to 254), 0 for the band's own groups and for [`ROW_UNKNOWN`]; with
    /// [`TOP_REACHES`] set where a triangle with that top byte may reach the band.
    sides: [u8; 256],
    /// Each triangle's top row byte, or empty (see [`Vertices::Rows`]).
    tops: &'a [u8],
}

/// The slots of the vertex cache's set that may hold vertex `k` (see
/// [`Frame::streamed_vertex`]), or `None` for no cache.
#[inline]
fn cache_set(k: usize, cache: &mut [VertexSlot]) -> Option<&mut [VertexSlot]> {
    let ways = cache.len().min(2);
    let sets = cache.len() / ways.max(1); // a power of two, or 0 for no cache
    let first = (k & sets.wrapping_sub(1)) * ways;
    cache
        .get_mut(first..first + ways)
        .filter(|set| !set.is_empty())
}

/// For a streaming frame (its vertices' row groups in `walk`), the first triangle at or after
/// `from` that can reach a band, or the triangle count. A small device walks every triangle for
/// every band, so the walk is a loop of its own, never inlined into the per-triangle body
/// (whose registers it would share). A corner in row `r` (the floor of its screen y) bounds the
/// rows whose centres the triangle covers to `[r_min, r_max]`, so a triangle whose corners all
/// lie on the same side of the band (their sides and-ed are nonzero) draws nothing there; a
/// corner in the band or needing clipping (`ROW_UNKNOWN`) has side 0, so its triangles always
/// pass. With top bytes, a triangle whose top group comes after the band's last, or whose top
/// plus `reach` comes before the band's first, has all its corners on one side: it is passed
/// over on that byte alone, one table load (a top of `ROW_UNKNOWN` always goes on to the
/// corners).
#[inline(never)]
pub(super) fn next_reaching<I: VertexIndex>(
    triangles: &[[I; 3]],
    from: usize,
    walk: &BandWalk<'_>,
) -> usize {
    // Corner indices are below the vertex count (the mesh checks them), which is the row bytes'
    // length (the frame checks it): `get` never misses, and keeps the loop panic-free.
    let (rows, sides) = (walk.rows, &walk.sides);
    let side = |i: I| sides[rows.get(i.index()).copied().unwrap_or(ROW_UNKNOWN) as usize];
    let reaches = |t: &[I; 3]| side(t[0]) & side(t[1]) & side(t[2]) & (ABOVE | BELOW) == 0;
    let rest = triangles.get(from..).unwrap_or_default();
    let tops = walk.tops.get(from..).unwrap_or_default();
    let skipped = if tops.len() == rest.len() && !rest.is_empty() {
        // The triangle is looked at only once its top byte passes.
        tops.iter().enumerate().position(|(k, &top)| {
            sides[top as usize] & TOP_REACHES != 0 && rest.get(k).is_some_and(reaches)
        })
    } else {
        rest.iter().position(reaches)
    };
    from + skipped.unwrap_or(rest.len())
}
