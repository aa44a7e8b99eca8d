//! The pipeline: vertex stage once per frame, then per triangle clip, project, fill and shade,
//! into a caller's colour and depth buffers, for a whole frame or a band of rows.

use crate::camera::{Camera, Projection};
use crate::clip::{clip_polygon, ClipVertex, Polygon};
use crate::fixmath::bit_length;
use crate::fragment;
use crate::light::LightModel;
use crate::raster::{fill_triangle, planes, signed_area, Planes, RasterVertex};
use crate::scene::{
    Culling, Lens, Light, Material, Mesh, Options, Shading, VertexIndex, MAX_LIGHTS,
    MAX_LIGHT_COORD,
};
use crate::vertex::{light_vertex, project_vertex, ProjectedVertex};
use crate::{BufferKind, Error};
use core::ops::Range;
use embedded_graphics_core::pixelcolor::{PixelColor, Rgb888};

/// Depth value of the nearest point of a frame: the depth plane is `d = DEPTH_ONE * z0 / z`,
/// with `z0` the smallest camera depth any drawn point can have (the nearest vertex, or the near
/// plane). `d` is in [1, 2^30]; larger is nearer; an empty pixel holds 0.
pub const DEPTH_ONE: i64 = 1 << 30;

/// Bits of the per-triangle perspective weight `w = d >> s` (`w < 2^15`).
const WEIGHT_BITS: u32 = 15;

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

/// One frame of a scene at one image size: the vertex stage's output, ready to fill any band
/// of rows. Borrowing the scratch for its lifetime keeps it valid.
#[derive(Debug)]
pub struct Frame<'a, I: VertexIndex> {
    scene: &'a Scene<'a, I>,
    options: Options,
    projection: Projection,
    model: LightModel,
    vertices: &'a [ProjectedVertex],
    /// Smallest camera depth of any drawn point (grid units, >= near).
    z_floor: i64,
}

impl<'a, I: VertexIndex> Frame<'a, I> {
    /// Runs the vertex stage into `scratch` (one entry per mesh vertex) for an image of
    /// `width x height` pixels.
    pub fn new(
        scene: &'a Scene<'a, I>,
        options: Options,
        width: usize,
        height: usize,
        scratch: &'a mut [ProjectedVertex],
    ) -> Result<Self, Error> {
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
        let mesh = &scene.mesh;
        if scratch.len() != mesh.positions().len() {
            return Err(Error::BufferSize {
                buffer: BufferKind::Vertices,
                expected: mesh.positions().len(),
                actual: scratch.len(),
            });
        }
        let model = LightModel::new(&scene.material, scene.lights, options.components);
        let camera = &scene.camera;
        let mut z_min = i64::MAX;
        for (k, out) in scratch.iter_mut().enumerate() {
            let p = mesh.positions()[k];
            *out = project_vertex(camera, &projection, p);
            if options.shading == Shading::Gouraud {
                out.lit = light_vertex(
                    &model,
                    camera.eye(),
                    p,
                    &mesh.normals()[k],
                    &mesh.colors()[k],
                );
            }
            z_min = z_min.min(out.cam[2] as i64);
        }
        Ok(Frame {
            scene,
            options,
            projection,
            model,
            vertices: scratch,
            z_floor: z_min.max(camera.near() as i64),
        })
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
    /// row-major, row 0 at the top).
    pub fn render<C: PixelColor + From<Rgb888>>(
        &self,
        colors: &mut [C],
        depth: &mut [u32],
    ) -> Result<(), Error> {
        self.render_band(0..self.height(), colors, depth)
    }

    /// Renders rows `rows` of the image into buffers of `rows.len() * width` entries. Every
    /// split of the image into bands gives exactly the pixels of the whole frame.
    pub fn render_band<C: PixelColor + From<Rgb888>>(
        &self,
        rows: Range<usize>,
        colors: &mut [C],
        depth: &mut [u32],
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
        depth.fill(0);
        let mut target = Target {
            colors,
            depth,
            width: w,
            rows: rows.start as i64..rows.end as i64,
        };
        let band = target.rows.clone();
        match (self.options.shading, self.model.lights.len()) {
            (Shading::Gouraud, _) => {
                let shade = fragment::gouraud;
                self.draw::<3, 5>(band, GouraudAttrs, |p, j, i0, i1| {
                    target.span(p, j, i0, i1, &shade)
                })
            }
            (Shading::Phong, 0) => self.draw_phong::<9, 11, C>(&mut target),
            (Shading::Phong, 1) => self.draw_phong::<12, 14, C>(&mut target),
            (Shading::Phong, 2) => self.draw_phong::<15, 17, C>(&mut target),
            (Shading::Phong, 3) => self.draw_phong::<18, 20, C>(&mut target),
            (Shading::Phong, _) => self.draw_phong::<21, 23, C>(&mut target),
        }
        Ok(())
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
        let first = rows.start as i64;
        self.draw::<3, 5>(first..rows.end as i64, GouraudAttrs, |_, j, i0, i1| {
            let row = (j - first) as usize * w;
            for h in &mut hits[row + i0 as usize..row + i1 as usize] {
                *h = h.saturating_add(1);
            }
        });
        Ok(())
    }

    fn draw_phong<const K: usize, const N: usize, C: PixelColor + From<Rgb888>>(
        &self,
        target: &mut Target<'_, C>,
    ) {
        let model = &self.model;
        let shade = |acc: &[i64; N]| fragment::phong(acc, model);
        let band = target.rows.clone();
        self.draw::<K, N>(band, PhongAttrs, |p, j, i0, i1| {
            target.span(p, j, i0, i1, &shade)
        });
    }

    /// Clips and fills every triangle of the mesh that reaches rows `band`. `attrs` gives each
    /// corner's `K` attributes; `span(planes, j, i0, i1)` receives each covered run of pixels
    /// with the triangle's `N = K + 2` interpolation planes.
    fn draw<const K: usize, const N: usize>(
        &self,
        band: Range<i64>,
        attrs: impl Attributes<K>,
        mut span: impl FnMut(&Planes<N>, i64, i64, i64),
    ) {
        const { assert!(N == K + 2) };
        let width = self.width() as i64;
        let mesh = &self.scene.mesh;
        let near = self.scene.camera.near();
        for tri in mesh.triangles() {
            let idx = [tri[0].index(), tri[1].index(), tri[2].index()];
            let pv = idx.map(|i| &self.vertices[i]);
            if pv[0].outcode & pv[1].outcode & pv[2].outcode != 0 {
                continue; // wholly outside one plane
            }
            // Rows of the band this triangle can touch (screen y is known when unclipped).
            let clipped = pv[0].outcode | pv[1].outcode | pv[2].outcode;
            if clipped == 0 {
                let (y_min, y_max) = pv.iter().fold((i32::MAX, i32::MIN), |(a, b), v| {
                    (a.min(v.screen[1]), b.max(v.screen[1]))
                });
                if (y_max as i64) < band.start * 256 || (y_min as i64) >= band.end * 256 {
                    continue;
                }
            }
            let corner = attrs.corners(self, idx);
            let mut poly: Polygon<K> = Polygon::new();
            for k in 0..3 {
                let _ = poly.push(ClipVertex {
                    cam: pv[k].cam,
                    attrs: corner[k],
                });
            }
            let screen: [[i32; 2]; 3];
            let poly = if clipped == 0 {
                screen = [pv[0].screen, pv[1].screen, pv[2].screen];
                poly
            } else {
                screen = [[0; 2]; 3];
                clip_polygon(&poly, clipped, &self.projection, near)
            };
            if poly.len() < 3 {
                continue;
            }
            let mut rv: heapless::Vec<RasterVertex<N>, { crate::clip::MAX_POLYGON }> =
                heapless::Vec::new();
            for (k, v) in poly.iter().enumerate() {
                let s = if clipped == 0 {
                    screen[k]
                } else {
                    self.projection.project(v.cam)
                };
                let _ = rv.push(RasterVertex {
                    x: s[0],
                    y: s[1],
                    values: [0; N],
                });
            }
            // Depth and weight: d = DEPTH_ONE z0 / z (z >= z0 up to rounding, z0 >= near >= 1:
            // d <= 2^30 + small); w = d >> s below 2^15; attributes (below 2^16) times w stay
            // below 2^31.
            let mut d_max = 0i64;
            for (r, v) in rv.iter_mut().zip(poly.iter()) {
                let d = (DEPTH_ONE * self.z_floor) / (v.cam[2] as i64).max(1);
                r.values[0] = d.min(i32::MAX as i64) as i32;
                d_max = d_max.max(d);
            }
            let s = bit_length(d_max as u64).saturating_sub(WEIGHT_BITS);
            for (r, v) in rv.iter_mut().zip(poly.iter()) {
                let w = r.values[0] >> s;
                r.values[1] = w;
                for k in 0..K {
                    r.values[2 + k] = v.attrs[k] * w;
                }
            }
            // Culling by the polygon's orientation on screen (its area is the fan's sum).
            let fan = |i: usize| [rv[0], rv[i], rv[i + 1]];
            if self.options.culling == Culling::BackFaces {
                let area: i64 = (1..rv.len() - 1).map(|i| signed_area(&fan(i))).sum();
                if area >= 0 {
                    continue;
                }
            }
            for i in 1..rv.len() - 1 {
                let t = fan(i);
                if let Some(p) = planes(&t) {
                    fill_triangle(&t, band.clone(), width, |j, i0, i1| span(&p, j, i0, i1));
                }
            }
        }
    }
}

/// The band being drawn.
struct Target<'b, C> {
    colors: &'b mut [C],
    depth: &'b mut [u32],
    width: usize,
    rows: Range<i64>,
}

impl<C: PixelColor + From<Rgb888>> Target<'_, C> {
    /// Depth-tests the pixels `i0..i1` of row `j` and shades those that pass.
    #[inline]
    fn span<const N: usize>(
        &mut self,
        p: &Planes<N>,
        j: i64,
        i0: i64,
        i1: i64,
        shade: &impl Fn(&[i64; N]) -> [u8; 3],
    ) {
        let mut acc = p.at(i0, j);
        // rows and columns were clipped to the band: the index is in bounds.
        let row = (j - self.rows.start) as usize * self.width;
        for i in i0 as usize..i1 as usize {
            let d = fragment::value(&acc, 0).max(1) as u32;
            let slot = row + i;
            if d > self.depth[slot] {
                self.depth[slot] = d;
                let [r, g, b] = shade(&acc);
                self.colors[slot] = C::from(Rgb888::new(r, g, b));
            }
            for k in 0..N {
                acc[k] = acc[k].wrapping_add(p.step_x[k]);
            }
        }
    }
}

/// Per-corner attributes of a triangle, before clipping (each below 2^16 in magnitude).
trait Attributes<const K: usize> {
    fn corners<I: VertexIndex>(&self, frame: &Frame<'_, I>, idx: [usize; 3]) -> [[i32; K]; 3];
}

/// Gouraud: the lit colour (Q16, at most 2^16).
struct GouraudAttrs;
impl Attributes<3> for GouraudAttrs {
    #[inline]
    fn corners<I: VertexIndex>(&self, frame: &Frame<'_, I>, idx: [usize; 3]) -> [[i32; 3]; 3] {
        idx.map(|i| frame.vertices[i].lit.map(|c| c as i32))
    }
}

/// Phong: normal (Q1.14), colour (U4F12 bits), then the directions to the eye and to each light
/// (`K = 9 + 3 * lights`), each shifted by one amount per triangle to below 2^16: they are
/// affine in the position, so interpolating them is interpolating the position.
struct PhongAttrs;
impl<const K: usize> Attributes<K> for PhongAttrs {
    #[inline]
    fn corners<I: VertexIndex>(&self, frame: &Frame<'_, I>, idx: [usize; 3]) -> [[i32; K]; 3] {
        let mesh = &frame.scene.mesh;
        let mut out = [[0i32; K]; 3];
        for (o, &i) in out.iter_mut().zip(idx.iter()) {
            let n = &mesh.normals()[i];
            let c = &mesh.colors()[i];
            for k in 0..3 {
                o[k] = n[k].to_bits() as i32;
                o[3 + k] = c[k].to_bits() as i32;
            }
        }
        let eye = frame.scene.camera.eye().map(|c| c as i64);
        let p = idx.map(|i| mesh.positions()[i]);
        let mut slot = 6;
        let targets = core::iter::once(eye).chain(frame.model.lights.iter().map(|l| l.position));
        for target in targets {
            // to-target vectors at the three corners (|.| < 2^61), one shift for all three.
            let d = p.map(|p| [0, 1, 2].map(|k| target[k] - p[k] as i64));
            let m = d
                .iter()
                .flatten()
                .map(|c| c.unsigned_abs())
                .max()
                .unwrap_or(0);
            let sh = bit_length(m).saturating_sub(16);
            for (o, v) in out.iter_mut().zip(d.iter()) {
                for k in 0..3 {
                    o[slot + k] = (v[k] >> sh) as i32; // below 2^16
                }
            }
            slot += 3;
        }
        out
    }
}
