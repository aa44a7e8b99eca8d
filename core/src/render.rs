//! The pipeline: vertex stage once per frame, then per triangle clip, project, fill and shade,
//! into a caller's colour and depth buffers, for a whole frame or a band of rows.

use crate::camera::{Camera, Projection, Rays};
use crate::clip::{clip_polygon, ClipVertex, Polygon, CAM_FRACTION, CLIP_ATTRS};
use crate::depth::{Depth, DepthRange};
use crate::fixmath::{bit_length, div_i128, div_u64_u32, mul_u32_wide, mul_wide};
use crate::fragment;
use crate::light::LightModel;
use crate::raster::{
    centre_box, chunk, fill_triangle, planes, screen_area, signed_area, small_runs, Acc, Pixel,
    Planes, RasterVertex, Spans, PLANE_FRACTION,
};
use crate::scene::{
    Culling, Lens, Light, Material, Mesh, Options, Precision, Shading, VertexIndex, MAX_LIGHTS,
    MAX_LIGHT_COORD,
};
use crate::vertex::{
    light_vertex, project_vertex, Corner, ProjectedVertex, VertexShade, VertexSlot, NO_SHADE,
};
use crate::{BufferKind, Error};
use core::cell::Cell;
use core::ops::Range;
use embedded_graphics_core::pixelcolor::{PixelColor, Rgb888};

#[cfg(feature = "streaming")]
mod stream;
#[cfg(feature = "streaming")]
use stream::next_reaching;
#[cfg(feature = "streaming")]
pub use stream::{row_group_shift, BakedRows};

/// Scale of a triangle's depth plane: `d = DEPTH_ONE * 2^p / z`, with `2^p` the largest power of
/// two not above the triangle's nearest corner depth, so `d` is at most 2^30 and at least 2^29
/// at that corner.
pub const DEPTH_ONE: i64 = 1 << 30;

/// Bits of the per-triangle perspective weight `d / 2^s` (below 2^14), and the fixed weight of
/// an affine attribute (2^14): an attribute value (at most 2^16 in magnitude) times either is at
/// most 2^30, which the planes' `i32` values need (see `raster`).
const WEIGHT_BITS: u32 = 14;

/// A scene in core types.
#[derive(Clone, Copy, Debug)]
pub struct Scene<'a, I: VertexIndex> {
    /// The mesh.
    pub mesh: Mesh<'a, I>,
    /// The camera.
    pub camera: Camera,
    /// The lens.
    pub lens: Lens,
    /// Point lights (at most `MAX_LIGHTS`).
    pub lights: &'a [Light],
    /// Material and ambient light.
    pub material: Material,
    /// Colour where nothing is drawn.
    pub background: Rgb888,
}

/// Where a frame's vertex-stage results live.
#[derive(Debug)]
enum Vertices<'a> {
    /// One [`ProjectedVertex`] per mesh vertex, computed once per frame.
    Cached(&'a [ProjectedVertex]),
    #[cfg(feature = "streaming")]
    /// One byte per vertex: its screen row group (row `>> shift`, 0..=254) or 255 when it needs
    /// clipping; corners are transformed again by each band that reaches them. With baked
    /// `tops` (one byte per triangle: its corners' least group, or 255 when one needs clipping)
    /// and `reach` (the largest group span of a triangle), the band walk skips most triangles
    /// on their top byte alone; without them `tops` is empty.
    Rows {
        rows: &'a [u8],
        shift: u32,
        tops: &'a [u8],
        reach: u8,
    },
}

/// One frame of a scene at one image size: the vertex stage's output, ready to fill any band
/// of rows. Borrowing the scratch for its lifetime keeps it valid.
#[derive(Debug)]
pub struct Frame<'a, I: VertexIndex> {
    scene: &'a Scene<'a, I>,
    options: Options,
    projection: Projection,
    model: LightModel,
    vertices: Vertices<'a>,
    /// Front-to-back drawing order (see [`Frame::new_sorted`]); empty for mesh order.
    order: &'a [u64],
}

impl<'a, I: VertexIndex> Frame<'a, I> {
    /// Like [`Frame::new`], then orders the triangles front to back by their nearest corner into
    /// `order` (one entry per triangle; exact for triangles 32 or more places apart, see
    /// `core/src/sort.rs`), so that hidden fragments fail the depth test before they are
    /// shaded. The order is the frame's, shared by every band, so bands still give exactly
    /// the full frame's pixels. Where two triangles give a pixel the same depth key, the one
    /// drawn first keeps it, so the pixels can differ from mesh order at exact ties only.
    pub fn new_sorted(
        scene: &'a Scene<'a, I>,
        options: Options,
        width: usize,
        height: usize,
        scratch: &'a mut [ProjectedVertex],
        order: &'a mut [u64],
    ) -> Result<Self, Error> {
        let triangles = scene.mesh.triangles();
        if order.len() != triangles.len() || triangles.len() > u32::MAX as usize {
            return Err(Error::BufferSize {
                buffer: BufferKind::Order,
                expected: triangles.len(),
                actual: order.len(),
            });
        }
        let mut frame = Frame::new(scene, options, width, height, scratch)?;
        for (k, (slot, t)) in order.iter_mut().zip(triangles).enumerate() {
            // Nearest corner's camera depth, offset to unsigned (|z| < 2^30), above the index.
            let z = t
                .iter()
                .map(|i| frame.camera_depth(i.index()))
                .min()
                .unwrap_or(0);
            *slot = ((z as i64 + (1 << 31)) as u64) << 32 | k as u64;
        }
        crate::sort::order_keys(order);
        frame.order = order;
        Ok(frame)
    }

    /// Runs the vertex stage into `scratch` (one entry per mesh vertex) for an image of
    /// `width x height` pixels. Triangles are drawn in mesh order.
    pub fn new(
        scene: &'a Scene<'a, I>,
        options: Options,
        width: usize,
        height: usize,
        scratch: &'a mut [ProjectedVertex],
    ) -> Result<Self, Error> {
        let mut frame = Frame::check(scene, options, width, height, scratch.len())?;
        for (k, out) in scratch.iter_mut().enumerate() {
            // The shading attribute waits until a filled triangle asks for it (`corner_shade`).
            *out = ProjectedVertex {
                corner: frame.vertex_geometry(k),
                shade: VertexShade::new(NO_SHADE),
            };
        }
        frame.vertices = Vertices::Cached(scratch);
        Ok(frame)
    }

    /// The checks every constructor makes, and a frame with no vertices yet.
    fn check(
        scene: &'a Scene<'a, I>,
        options: Options,
        width: usize,
        height: usize,
        scratch_len: usize,
    ) -> Result<Self, Error> {
        if !options.shading.is_built() {
            return Err(Error::ShadingLeftOut {
                shading: options.shading,
            });
        }
        if !options.precision.is_built() {
            return Err(Error::PrecisionLeftOut {
                precision: options.precision,
            });
        }
        let projection = Projection::new(&scene.lens, width, height)?;
        if scene.lights.len() > MAX_LIGHTS {
            return Err(Error::TooManyLights {
                given: scene.lights.len(),
            });
        }
        for (light, l) in scene.lights.iter().enumerate() {
            if l.position
                .iter()
                .any(|c| c.unsigned_abs() > MAX_LIGHT_COORD as u64)
            {
                return Err(Error::LightOutOfRange { light });
            }
        }
        let n = scene.mesh.positions().len();
        if scratch_len != n {
            return Err(Error::BufferSize {
                buffer: BufferKind::Vertices,
                expected: n,
                actual: scratch_len,
            });
        }
        let model = LightModel::new(
            &scene.material,
            scene.lights,
            options.components,
            &scene.camera,
        );
        Ok(Frame {
            scene,
            options,
            projection,
            model,
            vertices: Vertices::Cached(&[]),
            order: &[],
        })
    }

    /// Vertex `k`'s shading attribute (the part of the vertex stage that only filled triangles
    /// read): its lit colour for Gouraud, its normal in camera axes for Phong. Out of line: one
    /// copy serves each of a filled triangle's corners.
    #[inline(never)]
    fn vertex_shade(&self, k: usize) -> [i32; 3] {
        let mesh = &self.scene.mesh;
        let camera = &self.scene.camera;
        // A frame holds only shadings built in (`check`): a left-out one's arm is cut, so its
        // code is not linked, and the catch-all that stands for it is never taken.
        match self.options.shading {
            #[cfg(feature = "gouraud")]
            Shading::Gouraud => light_vertex(
                &self.model,
                camera.eye(),
                mesh.positions()[k],
                &mesh.normals()[k],
                &mesh.colors()[k],
            ),
            #[cfg(feature = "phong")]
            Shading::Phong => camera.rotate_q14(mesh.normals()[k].map(|c| c.to_bits())),
            #[cfg(not(all(feature = "gouraud", feature = "phong")))]
            _ => [0; 3],
        }
    }

    /// The shading attribute of vertex `k` of a cached frame (`v`, its scratch entry): found
    /// the first time a filled triangle asks for it and kept in `v` for the vertex's other
    /// triangles (see `VertexShade`).
    #[inline]
    fn corner_shade(&self, k: usize, v: &ProjectedVertex) -> [i32; 3] {
        v.shade.get().unwrap_or_else(|| {
            let shade = self.vertex_shade(k);
            v.shade.set(shade);
            shade
        })
    }

    /// Vertex `k`'s camera depth (grid units, below 2^30 in magnitude).
    fn camera_depth(&self, k: usize) -> i32 {
        match self.vertices {
            Vertices::Cached(v) => v[k].corner.cam[2],
            #[cfg(feature = "streaming")]
            Vertices::Rows { .. } => self.vertex_geometry(k).cam[2],
        }
    }

    /// Vertex `k` transformed and projected, without its shading attribute. Out of line: one
    /// copy serves the cached frame's vertex stage and the streamed corners.
    #[inline(never)]
    fn vertex_geometry(&self, k: usize) -> Corner {
        project_vertex(
            &self.scene.camera,
            &self.projection,
            self.scene.mesh.positions()[k],
        )
    }

    /// Image width in pixels.
    pub fn width(&self) -> usize {
        self.projection.width()
    }

    /// Image height in pixels.
    pub fn height(&self) -> usize {
        self.projection.height()
    }

    /// Renders the whole image into `colors` and `depth` (`width * height` entries each,
    /// row-major, row 0 at the top). The depth buffer's entries are `u32` or `u16` (see
    /// [`Depth`]).
    pub fn render<C: PixelColor + From<Rgb888>, D: Depth>(
        &self,
        colors: &mut [C],
        depth: &mut [D],
    ) -> Result<(), Error> {
        self.render_band(0..self.height(), colors, depth)
    }

    /// Renders rows `rows` of the image into buffers of `rows.len() * width` entries. Every
    /// split of the image into bands gives exactly the pixels of the whole frame.
    pub fn render_band<C: PixelColor + From<Rgb888>, D: Depth>(
        &self,
        rows: Range<usize>,
        colors: &mut [C],
        depth: &mut [D],
    ) -> Result<(), Error> {
        self.render_band_with_cache(rows, colors, depth, &mut [])
    }

    /// [`Frame::render_band`] for a streaming frame ([`Frame::new_streaming`]) with a cache of
    /// transformed vertices: `cache.len()` slots, rounded down to a power of two, two-way set
    /// associative by vertex index. A vertex shared by neighbouring triangles of the band is
    /// then mostly transformed once in the band instead of once per triangle. The cache holds
    /// nothing between calls (it is emptied first), and the pixels are those of `render_band`.
    /// A frame with a vertex buffer ignores it.
    pub fn render_band_with_cache<C: PixelColor + From<Rgb888>, D: Depth>(
        &self,
        rows: Range<usize>,
        colors: &mut [C],
        depth: &mut [D],
        cache: &mut [VertexSlot],
    ) -> Result<(), Error> {
        let (w, h) = (self.width(), self.height());
        if rows.start >= rows.end || rows.end > h {
            return Err(Error::BadBand {
                first: rows.start,
                end: rows.end,
                height: h,
            });
        }
        let n = rows.len() * w;
        for (buffer, len) in [
            (BufferKind::Color, colors.len()),
            (BufferKind::Depth, depth.len()),
        ] {
            if len != n {
                return Err(Error::BufferSize {
                    buffer,
                    expected: n,
                    actual: len,
                });
            }
        }
        colors.fill(C::from(self.scene.background));
        depth.fill(D::EMPTY);
        let mut target = Target {
            colors,
            depth,
            range: D::range(&self.scene.camera, self.scene.mesh.bounds()),
            width: w,
            rows: rows.start as Pixel..rows.end as Pixel,
        };
        let band = target.rows.clone();
        let slots = match cache.len() {
            0 => 0,
            n => 1 << n.ilog2(),
        };
        let cache = &mut cache[..slots];
        cache.fill(VertexSlot::EMPTY);
        // As in `vertex_stage`: only the shadings built in are drawn.
        match self.options.shading {
            #[cfg(feature = "gouraud")]
            Shading::Gouraud => {
                let gouraud = Gouraud;
                let mut sink = Shade {
                    target: &mut target,
                    fragment: &gouraud,
                };
                self.draw::<3, 4, _>(band, GouraudAttrs, &mut sink, cache)
            }
            #[cfg(feature = "phong")]
            Shading::Phong => {
                // The facet precision draws through a copy of the triangle walk and the span loop
                // of its own, so that the other precisions' have no test for it.
                let rays = self.projection.rays();
                #[cfg(feature = "facet")]
                {
                    let phong = self.phong::<true>(rays);
                    let facet = fragment::FacetDirections::new(
                        &self.model,
                        self.options.precision,
                        rays,
                        &phong.facet,
                    );
                    if let Some(facet) = facet {
                        let mut sink = Shade {
                            target: &mut target,
                            fragment: &phong,
                        };
                        self.draw::<6, 7, _>(band, PhongAttrs(facet), &mut sink, cache);
                        return Ok(());
                    }
                }
                let mut sink = Shade {
                    target: &mut target,
                    fragment: &self.phong::<false>(rays),
                };
                self.draw::<6, 7, _>(band, PhongAttrs(()), &mut sink, cache)
            }
            #[cfg(not(all(feature = "gouraud", feature = "phong")))]
            shading => return Err(Error::ShadingLeftOut { shading }),
        }
        Ok(())
    }

    /// The Phong fragment stage of this frame, of view rays `rays` (`FACET`: see [`Phong`]).
    #[cfg(feature = "phong")]
    fn phong<const FACET: bool>(&self, rays: Rays) -> Phong<'_, FACET> {
        Phong {
            model: &self.model,
            rays,
            precision: self.options.precision,
            span_view: Cell::new([0; 3]),
            #[cfg(feature = "facet")]
            facet: Cell::new(None),
        }
    }

    /// Counts, for each pixel of rows `rows`, how many triangles cover it (no depth test), into
    /// `hits` (`rows.len() * width` entries, saturating at 255): the same clip and fill path as
    /// [`Frame::render_band`], for checking coverage (each pixel of a closed surface seen from
    /// inside is hit exactly once).
    pub fn count_coverage(&self, rows: Range<usize>, hits: &mut [u8]) -> Result<(), Error> {
        let w = self.width();
        if rows.start >= rows.end || rows.end > self.height() {
            return Err(Error::BadBand {
                first: rows.start,
                end: rows.end,
                height: self.height(),
            });
        }
        if hits.len() != rows.len() * w {
            return Err(Error::BufferSize {
                buffer: BufferKind::Color,
                expected: rows.len() * w,
                actual: hits.len(),
            });
        }
        hits.fill(0);
        let first = rows.start as Pixel;
        let mut sink = Coverage {
            hits,
            width: w,
            first,
        };
        self.draw::<3, 4, _>(first..rows.end as Pixel, GouraudAttrs, &mut sink, &mut []);
        Ok(())
    }

    /// Clips and fills every triangle of the mesh that reaches rows `band`. `attrs` gives each
    /// corner's `K` attributes; `span(planes, j, i0, i1, scale)` receives each covered run of
    /// pixels with the triangle's `N = K + 1` interpolation planes (depth, then each attribute
    /// times the perspective weight) and their scale.
    fn draw<const K: usize, const N: usize, A: Attributes<K>>(
        &self,
        band: Range<Pixel>,
        attrs: A,
        sink: &mut impl Sink<N>,
        cache: &mut [VertexSlot],
    ) {
        const { assert!(N == K + 1) };
        // A cached frame has no use for the vertex cache.
        #[cfg(not(feature = "streaming"))]
        let _ = cache;
        let width = self.width() as i64;
        let mesh = &self.scene.mesh;
        let triangles = mesh.triangles();
        #[cfg(feature = "streaming")]
        let walk = self.band_walk(&band);
        // One triangle's planes and spans at a time, kept here for the whole band.
        let mut scratch = Scratch {
            planes: Planes::ZERO,
            spans: Spans::EMPTY,
        };
        let mut n = 0;
        while n < triangles.len() {
            #[cfg(feature = "streaming")]
            if let Some(walk) = &walk {
                n = next_reaching(triangles, n, walk);
            }
            // Mesh order, or the sorted order's low halves (triangle indices, below the count).
            let t = match self.order.get(n) {
                Some(key) => (key & 0xffff_ffff) as usize,
                None => n,
            };
            n += 1;
            let Some(tri) = triangles.get(t) else {
                break;
            };
            let idx = [tri[0].index(), tri[1].index(), tri[2].index()];
            // The corners, by reference into the cache (or computed now, streaming).
            #[cfg(feature = "streaming")]
            let owned;
            let pv: [&Corner; 3] = match self.vertices {
                Vertices::Cached(v) => [&v[idx[0]].corner, &v[idx[1]].corner, &v[idx[2]].corner],
                #[cfg(feature = "streaming")]
                Vertices::Rows { .. } => {
                    // Built in place: an array `map` here costs the M0 a copy per triangle.
                    owned = [
                        self.streamed_vertex(idx[0], cache),
                        self.streamed_vertex(idx[1], cache),
                        self.streamed_vertex(idx[2], cache),
                    ];
                    [&owned[0], &owned[1], &owned[2]]
                }
            };
            if pv[0].outcode & pv[1].outcode & pv[2].outcode != 0 {
                continue; // wholly outside one plane
            }
            let clipped = pv[0].outcode | pv[1].outcode | pv[2].outcode;
            if clipped == 0 {
                // The common case: no clipping, screen positions and whole depths known.
                let screen = [pv[0].screen, pv[1].screen, pv[2].screen];
                let Some(area) = centre_box(&screen, (band.start, band.end), width as Pixel) else {
                    continue;
                };
                // Culling needs the area first; otherwise it waits until the triangle is known
                // not to be hidden (half the triangles a band walks, on the course scene).
                let culled_area =
                    (self.options.culling == Culling::BackFaces).then(|| screen_area(&screen));
                if culled_area.is_some_and(|det| det >= 0) {
                    continue;
                }
                let (d, depth) = corner_depths(&pv);
                // Hidden already (a back face behind the front drawn first, say): see
                // `Sink::hidden` for why the bound holds every fragment's key. depth.max <=
                // 2^30, so the bound is below 2^31 and the accumulator below 2^55, where every
                // depth format's key is monotonic.
                let bound = area.is_small().then(|| {
                    ((depth.max + ((depth.max - depth.min) >> 8) + 16) as i64) << PLANE_FRACTION
                });
                if let Some(bound) = bound {
                    let (rows, cols) = (area.rows.clone(), area.cols.clone());
                    if sink.hidden(rows.map(|j| (j, cols.start, cols.end)), bound, depth.exp) {
                        continue;
                    }
                }
                let det = culled_area.unwrap_or_else(|| screen_area(&screen));
                let mut rv = [0, 1, 2].map(|k| RasterVertex {
                    x: screen[k][0],
                    y: screen[k][1],
                    values: core::array::from_fn(|i| if i == 0 { d[k] } else { 0 }),
                });
                // A small triangle's covered spans, from its edge functions (see `small_runs`):
                // one that covers no pixel centre, or whose covered pixels all hide it (its box
                // may also hold pixels beyond what hides it, at a silhouette), is done before
                // any setup.
                let small = small_runs(&screen, det, &area, &mut scratch.spans);
                let spans = scratch.spans.as_slice();
                if small
                    && (spans.is_empty()
                        || bound.is_some_and(|b| sink.hidden(spans.iter().copied(), b, depth.exp)))
                {
                    continue;
                }
                let shades = match self.vertices {
                    Vertices::Cached(v) => idx.map(|k| self.corner_shade(k, &v[k])),
                    #[cfg(feature = "streaming")]
                    Vertices::Rows { .. } => idx.map(|k| self.streamed_shade(k, cache)),
                };
                let corners = attrs.corners(self, idx, shades);
                let (scale, deep) =
                    self.attribute_values(&mut rv, &corners, depth, A::AFFINE_SLACK);
                attrs.facet(Some(&pv));
                self.fill(&rv, &band, width, scale, sink, &mut scratch, (small, deep));
                continue;
            }
            // Corners from the vertex cache carry no camera coordinates (see `VertexSlot`): a
            // streaming frame runs the vertex stage again for the clipper.
            #[cfg(feature = "streaming")]
            let again;
            let (pv, shades) = match self.vertices {
                Vertices::Cached(v) => (pv, idx.map(|k| self.corner_shade(k, &v[k]))),
                #[cfg(feature = "streaming")]
                Vertices::Rows { .. } => {
                    again = idx.map(|i| self.vertex_geometry(i));
                    (
                        [&again[0], &again[1], &again[2]],
                        idx.map(|i| self.vertex_shade(i)),
                    )
                }
            };
            let corner = attrs.corners(self, idx, shades);
            attrs.facet(None);
            self.draw_clipped::<K, N, A>(&pv, corner, clipped, &band, sink, &mut scratch);
        }
    }

    /// Clips a triangle that crosses a frustum plane (`clipped`, its corners' outcodes or-ed)
    /// and fills the fan of the clipped polygon. Rare, so kept out of line: the per-triangle
    /// loop of [`Frame::draw`] stays small.
    #[cold]
    #[inline(never)]
    fn draw_clipped<const K: usize, const N: usize, A: Attributes<K>>(
        &self,
        pv: &[&Corner; 3],
        corner: [[i32; K]; 3],
        clipped: u8,
        band: &Range<Pixel>,
        sink: &mut impl Sink<N>,
        scratch: &mut Scratch<N>,
    ) {
        let width = self.width() as i64;
        const { assert!(K <= CLIP_ATTRS) };
        let mut poly = Polygon::new();
        for k in 0..3 {
            let mut attrs = [0; CLIP_ATTRS];
            attrs[..K].copy_from_slice(&corner[k]);
            let _ = poly.push(ClipVertex {
                cam: pv[k].cam.map(|c| (c as i64) << CAM_FRACTION),
                attrs,
            });
        }
        let poly = clip_polygon(poly, clipped, &self.projection, self.scene.camera.near());
        if poly.len() < 3 {
            return;
        }
        let n = poly.len(); // 3..=MAX_POLYGON
        let mut rv = [RasterVertex {
            x: 0,
            y: 0,
            values: [0; N],
        }; crate::clip::MAX_POLYGON];
        let mut z = [0i64; crate::clip::MAX_POLYGON];
        let mut attrs_k = [[0; K]; crate::clip::MAX_POLYGON];
        for (k, v) in poly.iter().enumerate() {
            let s = self.projection.project_q16(v.cam);
            (rv[k].x, rv[k].y) = (s[0], s[1]);
            z[k] = v.cam[2];
            attrs_k[k].copy_from_slice(&v.attrs[..K]);
        }
        let (rv, z, attrs_k) = (&mut rv[..n], &z[..n], &attrs_k[..n]);
        let depth = depth_values(rv, z);
        let (scale, deep) = self.attribute_values(rv, attrs_k, depth, A::AFFINE_SLACK);
        // Culling by the polygon's orientation on screen (its area is the fan's sum).
        let fan = |i: usize| [rv[0], rv[i], rv[i + 1]];
        if self.options.culling == Culling::BackFaces {
            let area: i64 = (1..rv.len() - 1).map(|i| signed_area(&fan(i))).sum();
            if area >= 0 {
                return;
            }
        }
        for i in 1..rv.len() - 1 {
            self.fill(&fan(i), band, width, scale, sink, scratch, (false, deep));
        }
    }

    /// Sets the attribute values of a polygon's vertices, whose depth values `depth` holds:
    /// each attribute times the perspective weight, or the attribute itself where affine
    /// interpolation is as good (see [`Attributes::AFFINE_SLACK`]) or asked for. Returns the
    /// planes' scale.
    #[inline]
    fn attribute_values<const K: usize, const N: usize>(
        &self,
        rv: &mut [RasterVertex<N>],
        attrs: &[[i32; K]],
        depth: DepthValues,
        slack: [u32; K],
    ) -> (Scale, bool) {
        // Attributes times the perspective weight d / 2^s, rounded: the weight keeps its
        // fraction. With s = bitlen(d_max) - 14, d / 2^s < 2^14 and |a| <= 2^16, so every
        // value is at most 2^30; the pixel divides by the depth plane (see `fragment`). An
        // affine attribute is weighted by 2^14 alike.
        let s = bit_length(depth.max as u64).saturating_sub(WEIGHT_BITS);
        let all = self.options.precision == Precision::Affine;
        // Weighted attributes (every one but with `Precision::Affine`) whose corners' weights are
        // more than 2^DEEP_BITS apart: chunked spans (see `raster::chunk`), all attributes
        // weighted.
        let deep = !all && depth.max >> DEEP_BITS > depth.min;
        let flat = !all && !deep && nearly_flat(attrs, depth.max - depth.min, depth.min, slack);
        for (r, a) in rv.iter_mut().zip(attrs) {
            // s <= 17 (d_max <= 2^30) and d < 2^(s + 14): dd = d 2^(17 - s) is below 2^31.
            let dd = r.values[0] << (17 - s);
            for k in 0..K {
                r.values[1 + k] = if all || (flat && slack[k] > 0) {
                    a[k] << WEIGHT_BITS // screen-space affine: the attribute times 2^14
                } else {
                    // round(a d / 2^s) = floor((a dd + 2^16) / 2^17): a constant shift.
                    let aw = mul_wide(a[k], dd); // < 2^47
                    ((aw + (1 << 16)) >> 17) as i32
                };
            }
        }
        let scale = Scale {
            depth_exp: depth.exp,
            value_shift: 22 - s,
            affine: all || flat,
        };
        (scale, deep)
    }

    /// Fills one triangle of the band through its planes, made into the band's `scratch` (kept
    /// from triangle to triangle; one copy per shading, shared by the clipped and unclipped
    /// paths): over the spans `scratch` holds for a `small` one (see [`small_runs`]), else
    /// row by row, a few rows at a time. Either way the spans reach the sink through one
    /// [`draw_spans`], whose per-pixel loop is compiled once.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn fill<const N: usize>(
        &self,
        t: &[RasterVertex<N>; 3],
        band: &Range<Pixel>,
        width: i64,
        scale: Scale,
        sink: &mut impl Sink<N>,
        scratch: &mut Scratch<N>,
        (small, deep): (bool, bool),
    ) {
        let Scratch { planes: p, spans } = scratch;
        if !planes(t, p, deep) {
            return;
        }
        let flush = |sink: &mut _, spans: &Spans| match deep {
            false => draw_spans(sink, p, spans, scale),
            true => draw_chunks(sink, p, spans, scale),
        };
        if !small {
            spans.clear();
            fill_triangle(t, band.clone(), width as Pixel, |j, i0, i1| {
                if let Err(span) = spans.push((j, i0, i1)) {
                    flush(sink, spans);
                    spans.clear();
                    let _ = spans.push(span); // room again
                }
            });
        }
        flush(sink, spans);
    }
}

/// A band's scratch for one triangle at a time: its planes and covered spans.
struct Scratch<const N: usize> {
    planes: Planes<N>,
    spans: Spans,
}

/// Sends `spans` to `sink` with the triangle's `planes` and their scale. Out of line: the
/// sink's per-pixel loop (the shading) is compiled here alone.
#[inline(never)]
fn draw_spans<const N: usize>(
    sink: &mut impl Sink<N>,
    planes: &Planes<N>,
    spans: &Spans,
    scale: Scale,
) {
    for &(j, i0, i1) in spans.as_slice() {
        sink.span(planes, j, i0, i1, scale);
    }
}

/// [`draw_spans`] for a deep triangle (corners' weights more than 2^[`DEEP_BITS`] apart, every
/// attribute weighted): each span in chunks (see `raster::chunk`), each with its own planes
/// and scale. Rare (triangles reaching near the eye), so out of line, with the chunk's planes
/// on its own stack (288 bytes for Phong).
#[cold]
#[inline(never)]
fn draw_chunks<const N: usize>(
    sink: &mut impl Sink<N>,
    planes: &Planes<N>,
    spans: &Spans,
    scale: Scale,
) {
    let mut part = Planes::ZERO;
    for &span in spans.as_slice() {
        draw_chunked_span(sink, planes, span, scale, &mut part);
    }
}

/// One span of [`draw_chunks`] (out of line, so that the loop over spans is not unrolled
/// around it).
#[inline(never)]
fn draw_chunked_span<const N: usize>(
    sink: &mut impl Sink<N>,
    planes: &Planes<N>,
    (j, i0, i1): (Pixel, Pixel, Pixel),
    scale: Scale,
    part: &mut Planes<N>,
) {
    let mut i = i0;
    while i < i1 {
        // The triangle's own weight shift s: its value shift is 22 - s.
        let (end, g) = chunk(planes, (i, j), i1, 22 - scale.value_shift, part);
        let mut one = Spans::EMPTY;
        let _ = one.push((j, i, end));
        let scale = Scale {
            value_shift: scale.value_shift + g,
            ..scale
        };
        draw_spans(sink, part, &one, scale);
        i = end;
    }
}

/// The depth plane's value `floor(DEPTH_ONE 2^p / z)` at a corner of camera depth `z` (Q.16,
/// at least 1) for the triangle's exponent `p <= 30`. A whole depth below 2^32 (every unclipped
/// corner) takes a 64-by-32-bit division; a clipped corner keeps its fraction in `i128`
/// (2^(30 + p + 16) < 2^77). Both give the same quotient for the same depth. For clipped
/// polygons only: out of line.
#[inline(never)]
fn depth_value(z: i64, p: u32) -> i64 {
    let whole = z >> CAM_FRACTION;
    if z & ((1 << CAM_FRACTION) - 1) == 0 && (1..1 << 32).contains(&whole) {
        div_u64_u32((DEPTH_ONE as u64) << p, whole as u32) as i64 // < 2^61
    } else {
        div_i128(
            (DEPTH_ONE as i128) << (p + CAM_FRACTION),
            (z as i128).max(1),
        ) as i64
    }
}

/// A triangle's depth plane values at its corners: their exponent and range.
#[derive(Clone, Copy, Debug)]
struct DepthValues {
    /// `p`: the depth plane is `2^30 2^p / z`.
    exp: u32,
    /// The least and largest corner value, in [0, 2^30].
    min: i32,
    max: i32,
}

/// Sets the depth plane's values of a polygon's vertices from their camera depths `z` (Q.16
/// after clipping, at least the near plane): `d = DEPTH_ONE 2^p / z` with `2^p` at most the
/// nearest corner's z (all z >= near >= 1 after clipping), so `d <= 2^30` at every corner and
/// the drawn pixels' 1/z is `d / (2^30 2^p)`: the depth key (see `depth_key`) needs only p.
#[inline]
fn depth_values<const N: usize>(rv: &mut [RasterVertex<N>], z: &[i64]) -> DepthValues {
    let z_near = z
        .iter()
        .map(|&z| z >> CAM_FRACTION)
        .min()
        .unwrap_or(1)
        .max(1);
    let p = bit_length(z_near as u64) - 1; // 2^p <= z_near < 2^(p+1), p <= 30
    let (mut min, mut max) = (DEPTH_ONE as i32, 0);
    for (r, &z) in rv.iter_mut().zip(z) {
        let d = depth_value(z, p).min(DEPTH_ONE) as i32; // in [0, 2^30]
        r.values[0] = d;
        min = min.min(d);
        max = max.max(d);
    }
    DepthValues { exp: p, min, max }
}

/// [`depth_values`] for an unclipped triangle, from its corners' reciprocal depths (divided
/// once per vertex): with `2^q <= z < 2^(q+1)` and `r = floor(2^(30 + q) / z)`, the corner's
/// value is `floor(r / 2^(q - p)) = floor(2^(30 + p) / z)`, the same quotient, by a shift. The
/// values come back apart, for the corners' depth plane once the triangle is to be drawn.
#[inline]
fn corner_depths(pv: &[&Corner; 3]) -> ([i32; 3], DepthValues) {
    let p = pv[0].z_exp.min(pv[1].z_exp).min(pv[2].z_exp) as u32;
    // inv_z is at most 2^30 and z_exp >= p: at most 2^30.
    let d = [0, 1, 2].map(|k| (pv[k].inv_z >> (pv[k].z_exp as u32 - p)) as i32);
    let depth = DepthValues {
        exp: p,
        min: d[0].min(d[1]).min(d[2]),
        max: d[0].max(d[1]).max(d[2]),
    };
    (d, depth)
}

/// Where `draw` sends a triangle's covered runs.
trait Sink<const N: usize> {
    /// A run of pixels `i0..i1` of row `j`, with the triangle's planes and their scale.
    fn span(&mut self, planes: &Planes<N>, j: Pixel, i0: Pixel, i1: Pixel, scale: Scale);

    /// Whether every pixel of the runs `(j, i0, i1)` (pixels `i0..i1` of row `j`, in the band)
    /// already holds a depth key of at least the key of depth accumulator `bound` on a triangle
    /// of depth exponent `exp`, so that no fragment with a key up to it can pass there and the
    /// triangle can be skipped.
    ///
    /// `draw` asks this for small unclipped triangles (see `raster::PixelBox::is_small`), over
    /// their pixel box and then over their covered spans, with `bound` the accumulator of
    /// `d_max + (d_max - d_min) / 256 + 16`. A fragment's depth value is its corners' convex
    /// combination (at most `d_max`) up to the planes' error (see `raster::planes`): below
    /// `(d_max - d_min) (2^-21 + 2^-30)` plus 2^-24 per step from the origin (at most 66 steps
    /// here) plus 2^-12, for any shape (slivers take the exact path), far inside the margin.
    /// Either format's key never decreases as the value grows, so the skip changes no pixel.
    fn hidden(
        &self,
        _runs: impl Iterator<Item = (Pixel, Pixel, Pixel)>,
        _bound: i64,
        _exp: u32,
    ) -> bool {
        false
    }
}

/// Shades into a band's buffers.
struct Shade<'t, 'b, C, D, F> {
    target: &'t mut Target<'b, C, D>,
    fragment: &'t F,
}

impl<const N: usize, C: PixelColor + From<Rgb888>, D: Depth, F: Fragment<N>> Sink<N>
    for Shade<'_, '_, C, D, F>
{
    #[inline]
    fn span(&mut self, planes: &Planes<N>, j: Pixel, i0: Pixel, i1: Pixel, scale: Scale) {
        self.target.span(planes, j, i0, i1, scale, self.fragment);
    }

    #[inline]
    fn hidden(
        &self,
        mut runs: impl Iterator<Item = (Pixel, Pixel, Pixel)>,
        bound: i64,
        exp: u32,
    ) -> bool {
        let t = &self.target;
        let key = D::key(bound, exp, &t.range);
        runs.all(|(j, i0, i1)| {
            let row = (j - t.rows.start) as usize * t.width;
            t.depth[row + i0 as usize..row + i1 as usize]
                .iter()
                .all(|&d| d >= key)
        })
    }
}

/// Counts hits per pixel (no depth test).
struct Coverage<'h> {
    hits: &'h mut [u8],
    width: usize,
    first: Pixel,
}

impl<const N: usize> Sink<N> for Coverage<'_> {
    fn span(&mut self, _: &Planes<N>, j: Pixel, i0: Pixel, i1: Pixel, _: Scale) {
        let row = (j - self.first) as usize * self.width;
        for h in &mut self.hits[row + i0 as usize..row + i1 as usize] {
            *h = h.saturating_add(1);
        }
    }
}

/// The band being drawn.
struct Target<'b, C, D> {
    colors: &'b mut [C],
    depth: &'b mut [D],
    /// The frame's depth range, for `u16` keys.
    range: DepthRange,
    width: usize,
    rows: Range<Pixel>,
}

impl<C: PixelColor + From<Rgb888>, D: Depth> Target<'_, C, D> {
    /// Depth-tests the pixels `i0..i1` of row `j` and shades those that pass.
    #[inline]
    fn span<const N: usize, F: Fragment<N>>(
        &mut self,
        planes: &Planes<N>,
        j: Pixel,
        i0: Pixel,
        i1: Pixel,
        scale: Scale,
        fragment: &F,
    ) {
        let mut acc = planes.at(i0, j);
        let mut ray = fragment.start(i0, j);
        // Rows and columns were clipped to the band: the span is in bounds. Its pixels are
        // taken as two slices, checked once a span rather than at each pixel.
        let row = (j - self.rows.start) as usize * self.width;
        let pixels = row + i0 as usize..row + i1 as usize;
        let depth = &mut self.depth[pixels.clone()];
        let colors = &mut self.colors[pixels];
        let mut n = 0; // the pixel's offset from i0, below 2^13
        for (stored, color) in depth.iter_mut().zip(colors) {
            let d = D::key(acc.depth, scale.depth_exp, &self.range);
            if d > *stored {
                *stored = d;
                let pixel = if F::REBUILT {
                    Acc {
                        depth: acc.depth,
                        // acc.values stay the span's first pixel's: only the depth steps.
                        values: Acc::values_along(&acc.values, planes, n),
                    }
                } else {
                    acc
                };
                let [r, g, b] = fragment.shade(&pixel, &ray, scale);
                *color = C::from(Rgb888::new(r, g, b));
            }
            if F::REBUILT {
                acc.depth = acc.depth.wrapping_add(planes.depth[1]);
                n += 1;
            } else {
                acc.step_x(planes);
            }
            fragment.step(&mut ray);
        }
    }
}

/// The fragment stage of one shading: what it tracks along a span besides the planes, and how
/// a pixel that passed the depth test gets its colour.
trait Fragment<const N: usize> {
    /// State stepped along a span (the view ray for Phong).
    type Ray;
    /// Whether a pixel's attribute values are found from the span's first pixel's when it
    /// passes the depth test ([`Acc::values_along`]) instead of stepped at every pixel: the same
    /// values, and the span loop then carries only the depth (and the ray) from pixel to pixel.
    /// That frees registers for the Phong light formula (measured: Cortex-M3 Phong 1.3 % fewer
    /// instructions at 240 x 240 and 2.2 % at 512 x 512, Cortex-M0 0.4 %, host 0.2 %), and
    /// costs Gouraud, whose shading needs few: M3 0.6 % more, for 0.3 % fewer on the M0.
    const REBUILT: bool;
    fn start(&self, i: Pixel, j: Pixel) -> Self::Ray;
    fn step(&self, ray: &mut Self::Ray);
    fn shade(&self, acc: &Acc<N>, ray: &Self::Ray, scale: Scale) -> [u8; 3];
}

/// How a triangle's planes are scaled: the depth plane is `2^30 2^depth_exp / z`, and each
/// attribute plane, in units of `2^-g`, is the attribute times `d / 2^s` (`value_shift` is
/// `22 + g - s`, in [5, 46]), or (`affine`) the attribute times 2^14: every attribute with
/// `Precision::Affine`, else those with a nonzero [`Attributes::AFFINE_SLACK`]. `g` is 0 but in
/// a deep triangle's chunks (see [`draw_chunks`]), whose attributes are all weighted.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scale {
    pub depth_exp: u32,
    pub value_shift: u32,
    pub affine: bool,
}

/// A triangle whose corners' depth values differ by more than a factor of 2^4 is drawn in
/// chunks (see `raster::chunk`): elsewhere the `i32` planes lose at most `D 2^(4 - 31)` of a
/// triangle's largest value at `D` steps from its origin, `2^-12` across the guard band.
const DEEP_BITS: u32 = 4;

/// Whether screen-space affine interpolation of each attribute `k` of `attrs` with a nonzero
/// `slack[k]` is within `slack[k] / 2` units of the perspective-correct one at every pixel of a
/// polygon whose depth values span `[d_min, d_min + d_span]`; false when no attribute has a
/// slack. At a pixel with screen weights `w_i` (non-negative, summing to 1) and
/// `D = sum w_i d_i`, the difference is `sum w_i (a_i - A) (d_i - D) / D` with `A` the affine
/// value: the covariance of `a` and `d` under the weights, over `D`. By Cauchy-Schwarz and
/// Popoviciu's bound on a variance (at most a quarter of the range squared), the covariance is
/// at most `(R / 2) (d_span / 2)`, `R` the attribute's range over the corners; so the
/// difference is at most `R d_span / (4 d_min)`, reached at an edge's midpoint. The test is
/// `R d_span <= 2 slack d_min` (`R <= 2^17`, `d_span <= 2^30`: at most 2^47; `2 slack d_min`
/// below 2^37).
#[inline]
fn nearly_flat<const K: usize>(
    attrs: &[[i32; K]],
    d_span: i32,
    d_min: i32,
    slack: [u32; K],
) -> bool {
    if slack.iter().all(|&s| s == 0) {
        return false;
    }
    for k in 0..K {
        if slack[k] == 0 {
            continue;
        }
        let (mut lo, mut hi) = (i32::MAX, i32::MIN);
        for a in attrs {
            lo = lo.min(a[k]);
            hi = hi.max(a[k]);
        }
        let range = (hi as i64 - lo as i64) as u32; // at most 2^17
        if mul_u32_wide(range, d_span as u32) > mul_u32_wide(slack[k], d_min as u32) << 1 {
            return false;
        }
    }
    true
}

struct Gouraud;
impl Fragment<4> for Gouraud {
    type Ray = ();
    const REBUILT: bool = false;
    #[inline]
    fn start(&self, _: Pixel, _: Pixel) {}
    #[inline]
    fn step(&self, _: &mut ()) {}
    #[inline]
    fn shade(&self, acc: &Acc<4>, _: &(), scale: Scale) -> [u8; 3] {
        fragment::gouraud(acc, scale)
    }
}

struct Phong<'m, const FACET: bool> {
    model: &'m LightModel,
    rays: Rays,
    precision: Precision,
    /// With `FACET` (the facet precision with one light), the directions to the light and to the
    /// eye of the triangle being drawn where it takes one of each for all its pixels (see
    /// `fragment::FacetDirections`).
    #[cfg(feature = "facet")]
    facet: Cell<Option<[[i32; 3]; 2]>>,
    /// At the fast precisions, the direction to the eye at the first pixel of the span being
    /// drawn, which serves the whole span (see `Precision::Fast`).
    span_view: Cell<[i32; 3]>,
}
impl<const FACET: bool> Fragment<7> for Phong<'_, FACET> {
    /// The view ray `(x/z, y/z)` in Q.28.
    type Ray = [i64; 2];
    const REBUILT: bool = true;
    #[inline]
    fn start(&self, i: Pixel, j: Pixel) -> [i64; 2] {
        let ray = self.rays.at(i, j);
        if self.precision.is_fast() && self.model.has_specular() {
            self.span_view.set(fragment::span_view(ray));
        }
        ray
    }
    #[inline]
    fn step(&self, ray: &mut [i64; 2]) {
        ray[0] += self.rays.step_x(); // |ray| stays below 2^48 within the guard band
    }
    // Always inlined into the span loop: a host that links both depth formats has two copies
    // of the loop, and LLVM would otherwise call one shared copy per pixel (host Phong 13 %
    // more instructions).
    #[inline(always)]
    fn shade(&self, acc: &Acc<7>, ray: &[i64; 2], scale: Scale) -> [u8; 3] {
        fragment::phong::<FACET>(
            acc,
            *ray,
            &self.span_view,
            #[cfg(feature = "facet")]
            &self.facet,
            scale,
            self.model,
            self.precision,
        )
    }
}

/// Per-corner attributes of a triangle, before clipping (each below 2^16 in magnitude).
trait Attributes<const K: usize> {
    /// Per attribute, twice the error in its units that affine interpolation may add (see
    /// `nearly_flat`), or 0 for an attribute always weighted: a triangle within every nonzero
    /// slack takes those attributes affinely, and its pixels skip their perspective division.
    const AFFINE_SLACK: [u32; K];

    /// The corners' attribute values from the mesh and their shading attributes `shades`.
    fn corners<I: VertexIndex>(
        &self,
        frame: &Frame<'_, I>,
        idx: [usize; 3],
        shades: [[i32; 3]; 3],
    ) -> [[i32; K]; 3];

    /// Phong at the facet precision: finds whether the triangle about to be filled, of
    /// unclipped corners `pv` (`None` for a clipped one, which never does), takes one direction
    /// to the light and one to the eye for all its pixels (see `fragment::FacetDirections`).
    #[inline]
    fn facet(&self, _pv: Option<&[&Corner; 3]>) {}
}

/// Gouraud: the lit colour (Q16, at most 2^16).
struct GouraudAttrs;
impl Attributes<3> for GouraudAttrs {
    /// 2^-14 of full light (Q16): 4 units, a sixty-fourth of an 8-bit level. (Measured on
    /// the course scene: 2^-13 raised the diffuse mean error by a quarter, for 1 % fewer
    /// instructions on the Cortex-M3; 2^-14 keeps it.)
    const AFFINE_SLACK: [u32; 3] = [8; 3];
    #[inline]
    fn corners<I: VertexIndex>(
        &self,
        _: &Frame<'_, I>,
        _: [usize; 3],
        shades: [[i32; 3]; 3],
    ) -> [[i32; 3]; 3] {
        shades
    }
}

/// Phong: the normal in camera axes (Q1.14) and the colour (U4F12 bits, below 2^16). Positions
/// are not interpolated: each pixel's point is rebuilt from its view ray and depth (see
/// `fragment::phong`), which stays exact where a triangle is huge next to its distance from
/// the eye or a light. `F` finds a triangle's directions at the facet precision (`()`: never).
struct PhongAttrs<F>(F);

/// What finds a triangle's directions to the light and the eye for the facet precision, before
/// it is filled (see [`Attributes::facet`]).
trait FacetHook {
    fn triangle(&self, pv: Option<&[&Corner; 3]>);
}

impl FacetHook for () {
    #[inline]
    fn triangle(&self, _pv: Option<&[&Corner; 3]>) {}
}

#[cfg(feature = "facet")]
impl FacetHook for fragment::FacetDirections<'_> {
    #[inline]
    fn triangle(&self, pv: Option<&[&Corner; 3]>) {
        fragment::FacetDirections::triangle(self, pv);
    }
}

impl<F: FacetHook> Attributes<6> for PhongAttrs<F> {
    /// Colours (U4F12) half a unit, 2^-13. Normals stay weighted: they are normalized at the
    /// pixel, which divides their error by their interpolated length, and that can be small
    /// where the corners' normals differ much (measured: 15 levels off at a crease of the
    /// course scene with 2 units of Q1.14 allowed).
    const AFFINE_SLACK: [u32; 6] = [0, 0, 0, 1, 1, 1];
    #[inline]
    fn corners<I: VertexIndex>(
        &self,
        frame: &Frame<'_, I>,
        idx: [usize; 3],
        shades: [[i32; 3]; 3],
    ) -> [[i32; 6]; 3] {
        let colors = frame.scene.mesh.colors();
        [0, 1, 2].map(|k| {
            let i = idx[k];
            let n = shades[k];
            let c = colors[i].map(|c| c.to_bits() as i32);
            [n[0], n[1], n[2], c[0], c[1], c[2]]
        })
    }

    #[inline]
    fn facet(&self, pv: Option<&[&Corner; 3]>) {
        self.0.triangle(pv);
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// A frame is made for each shading built in (cargo features) and refused, by name, for
    /// one left out, whose draw would otherwise be cut. CI runs this with each feature alone.
    #[test]
    fn frames_are_made_only_for_built_shadings() {
        use crate::camera::DEFAULT_NEAR;
        use fixed::types::{I2F14, U16F16, U4F12};
        let positions = [[0, 0, 0], [1000, 0, 0], [0, 1000, 0]];
        let normals = [[I2F14::ZERO, I2F14::ZERO, I2F14::ONE]; 3];
        let colors = [[U4F12::ONE; 3]; 3];
        let triangles = [[0u16, 1, 2]];
        let mesh = Mesh::new(&positions, &normals, &colors, &triangles).unwrap();
        let half = U16F16::from_num(0.5);
        let scene = Scene {
            mesh,
            camera: Camera::look_at([300, 300, 3000], [300, 300, 0], [0, 1, 0], DEFAULT_NEAR)
                .unwrap(),
            lens: Lens {
                focal: U16F16::ONE,
                sensor_width: half,
                sensor_height: half,
            },
            lights: &[],
            material: Material {
                ka: U16F16::ONE,
                kd: half,
                ks: half,
                n: U16F16::from_num(8),
                ambient: [U16F16::ONE; 3],
            },
            background: Rgb888::new(0, 0, 0),
        };
        let mut built = 0;
        for shading in [Shading::Gouraud, Shading::Phong] {
            let options = Options {
                shading,
                ..Options::default()
            };
            let mut scratch = [ProjectedVertex::ZERO; 3];
            let frame = Frame::new(&scene, options, 8, 8, &mut scratch);
            if shading.is_built() {
                built += 1;
                let frame = frame.unwrap();
                let (mut colors, mut depth) = ([Rgb888::new(0, 0, 0); 64], [0u32; 64]);
                frame.render_band(0..8, &mut colors, &mut depth).unwrap();
                // The triangle covers the image's lower-left part: some pixels are lit.
                assert!(
                    colors.iter().any(|c| *c != Rgb888::new(0, 0, 0)),
                    "{shading:?}"
                );
            } else {
                assert_eq!(frame.unwrap_err(), Error::ShadingLeftOut { shading });
            }
        }
        // Row bytes need no shading, whichever is built.
        #[cfg(feature = "streaming")]
        {
            let (mut rows, mut tops) = ([0u8; 3], [0u8; 1]);
            Frame::row_groups(&scene, 8, 8, &mut rows, &mut tops).unwrap();
        }
        assert_eq!(
            built,
            cfg!(feature = "gouraud") as i32 + cfg!(feature = "phong") as i32
        );
        // The facet precision likewise, with its feature (whichever shading is built).
        let shading = [Shading::Phong, Shading::Gouraud]
            .into_iter()
            .find(|s| s.is_built())
            .unwrap();
        let options = Options {
            shading,
            precision: Precision::Facet,
            ..Options::default()
        };
        let mut scratch = [ProjectedVertex::ZERO; 3];
        let frame = Frame::new(&scene, options, 8, 8, &mut scratch);
        assert_eq!(Precision::Facet.is_built(), cfg!(feature = "facet"));
        if cfg!(feature = "facet") {
            assert!(frame.is_ok());
        } else {
            assert_eq!(
                frame.unwrap_err(),
                Error::PrecisionLeftOut {
                    precision: Precision::Facet
                }
            );
        }
    }

    /// Forwards a band's spans to `inner`, and its hidden tests too where `skip` (else none is
    /// skipped), counting the triangles skipped.
    struct Skips<'s, S> {
        inner: &'s mut S,
        skip: bool,
        skipped: Cell<usize>,
    }

    impl<const N: usize, S: Sink<N>> Sink<N> for Skips<'_, S> {
        fn span(&mut self, planes: &Planes<N>, j: Pixel, i0: Pixel, i1: Pixel, scale: Scale) {
            self.inner.span(planes, j, i0, i1, scale);
        }

        fn hidden(
            &self,
            runs: impl Iterator<Item = (Pixel, Pixel, Pixel)>,
            bound: i64,
            exp: u32,
        ) -> bool {
            let hidden = self.skip && self.inner.hidden(runs, bound, exp);
            self.skipped.set(self.skipped.get() + hidden as usize);
            hidden
        }
    }

    /// The hidden test changes no pixel, and skips hidden triangles both on their pixel box
    /// and, where the box reaches past what hides them, on their covered spans. A near square
    /// covers the left half of a 32 x 32 image; behind it, each row has a small triangle well
    /// inside the square (its box is hidden) and one at the square's edge that covers a pixel
    /// under the square while its box also holds a background pixel beyond it (only its span
    /// is hidden). Drawn front to back, all 64 are skipped, and the image is the one drawn with
    /// no skip. On the right, a slope from near to far is drawn before a small triangle of
    /// another colour whose far corner lies behind the slope but whose covered pixel lies in
    /// front of it: a bound from its far corner would skip it.
    #[test]
    #[cfg(feature = "gouraud")]
    fn hidden_skips_change_no_pixel() {
        use crate::camera::DEFAULT_NEAR;
        use embedded_graphics_core::pixelcolor::RgbColor;
        use fixed::types::{I2F14, U16F16, U4F12};
        const W: usize = 32;
        // Camera axes: eye at the origin looking along +z with y up, so camera x is -x.
        // A point at pixel (px, py) and depth z (focal 1, a 1 x 1 sensor).
        let at = |px: f64, py: f64, z: f64| {
            let (x, y) = ((px / W as f64 - 0.5) * z, (0.5 - py / W as f64) * z);
            [-x as i32, y as i32, z as i32]
        };
        let (near, far) = (1.0e6, 2.0e6);
        let mut positions = std::vec![
            at(0.0, 0.0, near),
            at(16.0, 0.0, near),
            at(16.0, 32.0, near),
            at(0.0, 32.0, near),
        ];
        let mut triangles = std::vec![[0u16, 1, 2], [0, 2, 3]];
        for row in 0..W {
            let y = row as f64;
            // Inside: centre (4.5, y + 0.5) alone. At the edge: centre (15.5, y + 0.5) is
            // covered, (16.5, y + 0.5) is in the box but not the triangle.
            for (x0, x1) in [(4.2, 5.8), (14.6, 16.8)] {
                let k = positions.len() as u16;
                positions.extend([at(x0, y, far), at(x1, y, far), at(x0, y + 0.9, far)]);
                triangles.push([k, k + 1, k + 2]);
            }
        }
        // The slope: 1/z linear across the screen from z = 1e6 at x = 20 to 3e6 at x = 32.
        let k = positions.len() as u16;
        positions.extend([
            at(20.0, 0.0, near),
            at(32.0, 0.0, 3.0e6),
            at(32.0, 32.0, 3.0e6),
            at(20.0, 32.0, near),
        ]);
        triangles.extend([[k, k + 1, k + 2], [k, k + 2, k + 3]]);
        let mut colors = std::vec![[U4F12::ONE; 3]; positions.len()];
        // In front of it at row 8: the centre (27.5, 8.5) alone, at z 1.47e6 against the
        // slope's 1.71e6, with its far corner at 3.5e6.
        let k = positions.len() as u16;
        positions.extend([
            at(27.2, 8.0, 1.3e6),
            at(28.8, 8.0, 3.5e6),
            at(27.2, 8.9, 1.3e6),
        ]);
        triangles.push([k, k + 1, k + 2]);
        colors.extend([[U4F12::from_num(0.5); 3]; 3]);
        let toward_eye = [I2F14::ZERO, I2F14::ZERO, -I2F14::ONE];
        let normals = std::vec![toward_eye; positions.len()];
        let mesh = Mesh::new(&positions, &normals, &colors, &triangles).unwrap();
        let one = U16F16::ONE;
        let scene = Scene {
            mesh,
            camera: Camera::look_at([0, 0, 0], [0, 0, 1000], [0, 1000, 0], DEFAULT_NEAR).unwrap(),
            lens: Lens {
                focal: one,
                sensor_width: one,
                sensor_height: one,
            },
            lights: &[crate::scene::Light {
                position: [0, 0, 0],
                intensity: [one; 3],
            }],
            material: Material {
                ka: one,
                kd: U16F16::from_num(0.25),
                ks: U16F16::ZERO,
                n: U16F16::from_num(1),
                ambient: [U16F16::from_num(0.5); 3],
            },
            background: Rgb888::new(0, 0, 0),
        };
        let options = Options {
            shading: Shading::Gouraud,
            ..Options::default()
        };
        let mut scratch = std::vec![ProjectedVertex::default(); positions.len()];
        let mut order = std::vec![0u64; triangles.len()];
        let frame = Frame::new_sorted(&scene, options, W, W, &mut scratch, &mut order).unwrap();
        let draw = |skip: bool| {
            let (mut colors, mut depth) = ([Rgb888::new(0, 0, 0); W * W], [0u32; W * W]);
            let mut target = Target {
                colors: &mut colors,
                depth: &mut depth,
                range: <u32 as crate::depth::private::Key>::range(
                    &scene.camera,
                    scene.mesh.bounds(),
                ),
                width: W,
                rows: 0..W as Pixel,
            };
            let mut shade = Shade {
                target: &mut target,
                fragment: &Gouraud,
            };
            let mut sink = Skips {
                inner: &mut shade,
                skip,
                skipped: Cell::new(0),
            };
            frame.draw::<3, 4, _>(0..W as Pixel, GouraudAttrs, &mut sink, &mut []);
            let skipped = sink.skipped.get();
            (colors, skipped)
        };
        let (skipped, all) = (draw(true), draw(false));
        assert_eq!(skipped.1, 2 * W, "triangles skipped");
        assert_eq!(all.1, 0);
        assert!(skipped.0 == all.0, "the skip changed pixels");
        // Lit from the eye: the square, the gap beyond it, the slope, and the small triangle
        // in front of it, darker (half the colour: I = 0.5 + 0.25 C cos).
        let row = &skipped.0[W * 8..W * 9];
        let black = Rgb888::new(0, 0, 0);
        assert!(
            row[15] != black && row[16] == black && row[26] != black,
            "{row:?}"
        );
        assert!(row[27].r() + 20 < row[26].r(), "{row:?}");
    }

    /// Where `nearly_flat` lets a triangle take its attributes affinely, affine and
    /// perspective-correct interpolation differ by at most `slack / 2` units at every point
    /// inside, over random corners, depth spreads from none to wide, and random points and edge
    /// midpoints.
    #[test]
    fn nearly_flat_bounds_the_affine_error() {
        let mut next = crate::fixmath::xorshift(0x6a09_e667_f3bc_c909);
        let (mut flat, mut worst) = (0, 0.0f64);
        for case in 0..200_000u32 {
            let slack = [32u32, 2][case as usize % 2];
            let d_min = (next() % (1 << 30)) as i64 + 1;
            let spread = (next() >> (next() % 64)) as i64 % (d_min / 64 + 1);
            let d = [0; 3].map(|_| d_min + (next() as i64).rem_euclid(spread + 1));
            let range = 1i64 << (next() % 17);
            let attrs = [0; 3].map(|_| [(next() as i64).rem_euclid(range) as i32]);
            let (lo, hi) = (*d.iter().min().unwrap(), *d.iter().max().unwrap());
            if !nearly_flat(&attrs, (hi - lo) as i32, lo as i32, [slack]) {
                continue;
            }
            flat += 1;
            // Every fourth point an edge's midpoint, where the difference peaks.
            let w = match case % 4 {
                0 => {
                    let mut w = [1.0; 3];
                    w[next() as usize % 3] = 0.0;
                    w
                }
                _ => [0; 3].map(|_| (next() % 1000) as f64 + 1.0),
            };
            let persp = (0..3)
                .map(|i| w[i] * d[i] as f64 * attrs[i][0] as f64)
                .sum::<f64>()
                / (0..3).map(|i| w[i] * d[i] as f64).sum::<f64>();
            let affine =
                (0..3).map(|i| w[i] * attrs[i][0] as f64).sum::<f64>() / w.iter().sum::<f64>();
            worst = worst.max((persp - affine).abs() / slack as f64);
        }
        assert!(flat > 10_000, "only {flat} flat cases");
        assert!(worst <= 0.5 + 1e-9, "worst {worst} of the slack");
        std::println!("flat {flat}, worst {worst} of the slack");
    }
}
