//! A straightforward f32 z-buffer renderer of the rendering contract, for timing: the baseline
//! that `fixshade bench --plain` times the core against, the speed issue's "straightforward f32
//! z-buffer renderer of the same contract". Its pixels are checked against the reference in
//! `tests/tests/plain_f32.rs`; the reference stays the judge of every error figure.
//!
//! It is what a careful first version looks like, with none of the reference's safeguards for
//! extreme scenes and none of the core's work-saving: each frame transforms every vertex once
//! into camera space (f32, the eye at the origin) and projects it (Gouraud lights it too), then
//! draws the triangles in mesh order. A triangle that crosses the near plane or a side of the
//! view (widened by two pixels) is clipped against it; each triangle is filled over its pixel
//! box (clamped to the image) with edge functions stepped by one addition a pixel, the top-left
//! rule, perspective-correct weights from one division a covered pixel, and an f32 z-buffer. A
//! pixel that passes the depth test is shaded at once (Phong: the light formula with the
//! interpolated normal and camera-space point, each vector normalized by one square root, and
//! `powf`). Buffers are allocated once, in [`PlainRenderer::new`].

use crate::reference::RefImage;
use crate::scene::SceneDesc;
use fixshade_core::{Components, Culling, Options, Shading};

type V3 = [f32; 3];

fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a / |a|`: not finite for a zero vector (a straightforward renderer's normalization).
fn unit(a: V3) -> V3 {
    let s = 1.0 / dot(a, a).sqrt();
    a.map(|c| c * s)
}

/// A corner in camera space with its attributes: the normal (camera axes) and the colour
/// (Gouraud: the lit colour).
#[derive(Clone, Copy, Default)]
struct Corner {
    cam: V3,
    normal: V3,
    color: V3,
}

impl Corner {
    fn lerp(&self, b: &Corner, t: f32) -> Corner {
        let l = |x: V3, y: V3| [0, 1, 2].map(|k| x[k] + (y[k] - x[k]) * t);
        Corner {
            cam: l(self.cam, b.cam),
            normal: l(self.normal, b.normal),
            color: l(self.color, b.color),
        }
    }
}

/// The scene in f32 and the frame's buffers, made once; [`PlainRenderer::render`] draws a frame.
pub struct PlainRenderer {
    positions: Vec<V3>,
    normals: Vec<V3>,
    colors: Vec<V3>,
    triangles: Vec<[usize; 3]>,
    eye: V3,
    /// The camera's axes `r`, `u`, `f`.
    axes: [V3; 3],
    /// Pixels per unit of `x/z` and `y/z`, and the image's centre.
    scale: [f32; 2],
    centre: [f32; 2],
    /// The view's half-width and half-height in `x/z` and `y/z`, two pixels beyond the image.
    half: [f32; 2],
    near: f32,
    ambient: V3,
    kd: f32,
    ks: f32,
    n: f32,
    /// Each light's position (world) and intensity.
    lights: Vec<(V3, V3)>,
    background: [u8; 3],
    /// Per frame: each vertex in camera space, and on screen (pixels) when inside the frustum.
    corners: Vec<Corner>,
    screen: Vec<[f32; 2]>,
    /// The frame: colours, coverage and the z-buffer (camera depth).
    image: RefImage,
    zbuf: Vec<f32>,
}

impl PlainRenderer {
    /// Converts `scene` (validated) and allocates the buffers; `near` is the near-plane distance
    /// in scene units.
    pub fn new(scene: &SceneDesc, near: f64) -> PlainRenderer {
        let f3 = |v: [f64; 3]| v.map(|c| c as f32);
        let positions: Vec<V3> = scene.positions.iter().map(|&p| f3(p)).collect();
        let triangles: Vec<[usize; 3]> = scene
            .triangles
            .iter()
            .map(|t| t.map(|i| i as usize))
            .collect();
        // Rule 6 in f32, as the reference finds them (set-up work, outside a frame).
        let normals = crate::reference::vertex_normals(&positions, &scene.triangles);
        let [w, h] = scene.image;
        let (focal, [sw, sh]) = (scene.focal, scene.sensor);
        PlainRenderer {
            colors: scene.colors.iter().map(|&c| f3(c)).collect(),
            eye: f3(scene.eye),
            axes: scene.camera_axes().unwrap_or_default().map(f3),
            scale: [focal * w as f64 / sw, focal * h as f64 / sh].map(|v| v as f32),
            centre: [w as f32 / 2.0, h as f32 / 2.0],
            half: [
                (w as f64 / 2.0 + 2.0) * sw / (focal * w as f64),
                (h as f64 / 2.0 + 2.0) * sh / (focal * h as f64),
            ]
            .map(|v| v as f32),
            near: near as f32,
            ambient: f3(scene.ambient).map(|c| c * scene.ka as f32),
            kd: scene.kd as f32,
            ks: scene.ks as f32,
            n: scene.n as f32,
            lights: scene
                .lights
                .iter()
                .map(|l| (f3(l.position), f3(l.intensity)))
                .collect(),
            background: scene
                .background
                .map(|c| (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8),
            corners: vec![Corner::default(); positions.len()],
            screen: vec![[0.0; 2]; positions.len()],
            image: RefImage {
                width: w,
                height: h,
                rgb: vec![[0; 3]; w * h],
                covered: vec![false; w * h],
            },
            zbuf: vec![f32::INFINITY; w * h],
            positions,
            normals,
            triangles,
        }
    }

    /// The last frame drawn.
    pub fn image(&self) -> &RefImage {
        &self.image
    }

    /// Draws one frame.
    pub fn render(&mut self, options: Options) {
        self.image.rgb.fill(self.background);
        self.image.covered.fill(false);
        self.zbuf.fill(f32::INFINITY);
        let light = Light::new(self, options.components);
        let gouraud = options.shading == Shading::Gouraud;
        let to_cam = |p: V3, axes: &[V3; 3]| axes.map(|a| dot(a, p));
        for i in 0..self.positions.len() {
            let d = [0, 1, 2].map(|k| self.positions[i][k] - self.eye[k]);
            let cam = to_cam(d, &self.axes);
            let normal = to_cam(self.normals[i], &self.axes);
            let color = if gouraud {
                light.intensity(cam, normal, self.colors[i])
            } else {
                self.colors[i]
            };
            self.corners[i] = Corner { cam, normal, color };
            if self.outside(cam) == 0 {
                self.screen[i] = self.project(cam);
            }
        }
        for t in 0..self.triangles.len() {
            let idx = self.triangles[t];
            let (all, any) = idx.iter().fold((0xff, 0), |(a, o), &i| {
                let m = self.outside(self.corners[i].cam);
                (a & m, o | m)
            });
            if all != 0 {
                continue; // wholly outside one plane
            }
            let c = idx.map(|i| self.corners[i]);
            if any == 0 {
                let s = idx.map(|i| self.screen[i]);
                self.fill(&s, &c, options.culling, &light, gouraud);
                continue;
            }
            // Sutherland-Hodgman against each plane the triangle crosses: at most 8 corners.
            let mut poly = [Corner::default(); 8];
            poly[..3].copy_from_slice(&c);
            let mut n = 3;
            for plane in 0..5 {
                if any & 1 << plane == 0 {
                    continue;
                }
                let mut out = [Corner::default(); 8];
                let mut m = 0;
                for k in 0..n {
                    let (a, b) = (&poly[k], &poly[(k + 1) % n]);
                    let (fa, fb) = (self.side(plane, a.cam), self.side(plane, b.cam));
                    // A convex polygon gains at most one corner a plane; f32 rounding could
                    // make one that is not quite convex gain more, and those are dropped.
                    if fa >= 0.0 && m < out.len() {
                        out[m] = *a;
                        m += 1;
                    }
                    if (fa >= 0.0) != (fb >= 0.0) && m < out.len() {
                        out[m] = a.lerp(b, fa / (fa - fb));
                        m += 1;
                    }
                }
                (poly, n) = (out, m);
            }
            for k in 1..n.saturating_sub(1) {
                let tri = [poly[0], poly[k], poly[k + 1]];
                let s = tri.map(|c| self.project(c.cam));
                self.fill(&s, &tri, options.culling, &light, gouraud);
            }
        }
    }

    /// The frustum, its sides two pixels beyond the image: `side(plane, cam) >= 0` inside, for
    /// the near plane (0) and the left, right, bottom and top sides (1 to 4). Clipping to the
    /// sides keeps screen positions within f32's reach of the pixels.
    fn side(&self, plane: usize, cam: V3) -> f32 {
        let [mx, my] = self.half;
        match plane {
            0 => cam[2] - self.near,
            1 => mx * cam[2] + cam[0],
            2 => mx * cam[2] - cam[0],
            3 => my * cam[2] + cam[1],
            _ => my * cam[2] - cam[1],
        }
    }

    /// The planes of [`PlainRenderer::side`] that `cam` is outside of, one bit each.
    fn outside(&self, cam: V3) -> u8 {
        (0..5).fold(0, |m, p| m | u8::from(self.side(p, cam) < 0.0) << p)
    }

    /// Rule 2: camera space to pixels.
    fn project(&self, cam: V3) -> [f32; 2] {
        let iz = 1.0 / cam[2];
        [
            self.centre[0] + cam[0] * iz * self.scale[0],
            self.centre[1] - cam[1] * iz * self.scale[1],
        ]
    }

    /// Fills one triangle (screen corners `s`, camera-space corners `c`).
    fn fill(
        &mut self,
        s: &[[f32; 2]; 3],
        c: &[Corner; 3],
        culling: Culling,
        light: &Light,
        gouraud: bool,
    ) {
        // Doubled signed area, y down: negative for a triangle facing the eye.
        let area =
            (s[1][0] - s[0][0]) * (s[2][1] - s[0][1]) - (s[1][1] - s[0][1]) * (s[2][0] - s[0][0]);
        if area == 0.0 || !area.is_finite() || (culling == Culling::BackFaces && area > 0.0) {
            return;
        }
        // The edge opposite corner k runs from a to b; its function is positive inside.
        let sign = if area < 0.0 { -1.0 } else { 1.0 };
        let edges = [(1, 2), (2, 0), (0, 1)].map(|(i, j): (usize, usize)| {
            let (a, b) = (s[i], s[j]);
            let (ex, ey) = ((b[0] - a[0]) * sign, (b[1] - a[1]) * sign);
            // E(p) = ex (p.y - a.y) - ey (p.x - a.x); top-left rule: a centre on the edge is
            // inside when the edge is a top edge (horizontal, inside below) or a left one.
            let owns = (ey == 0.0 && ex > 0.0) || ey < 0.0;
            (ex, ey, a, owns)
        });
        // A corner's weight at a pixel is its edge function times 1 / (area z_k).
        let inv_area = 1.0 / (area * sign);
        let scale = c.map(|c| inv_area / c.cam[2]);
        let (w, h) = (self.image.width, self.image.height);
        // The pixel box: from the floor of the smallest coordinate to the ceiling of the
        // largest, clamped to the image (`n` pixels on axis `k`).
        let span = |k: usize, n: usize| {
            let (min, max) = s
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), p| {
                    (a.min(p[k]), b.max(p[k]))
                });
            let clamp = |v: f32| v.clamp(0.0, n as f32) as usize;
            (clamp(min.floor()), clamp(max.ceil()))
        };
        let ((x0, x1), (y0, y1)) = (span(0, w), span(1, h));
        for y in y0..y1 {
            let (px, py) = (x0 as f32 + 0.5, y as f32 + 0.5);
            let mut e = edges.map(|(ex, ey, a, _)| ex * (py - a[1]) - ey * (px - a[0]));
            let step = edges.map(|(_, ey, _, _)| -ey);
            for x in x0..x1 {
                let inside = (0..3).all(|k| e[k] > 0.0 || (e[k] == 0.0 && edges[k].3));
                if inside {
                    let wz = [0, 1, 2].map(|k| e[k] * scale[k]);
                    let z = 1.0 / (wz[0] + wz[1] + wz[2]);
                    let slot = y * w + x;
                    if z < self.zbuf[slot] {
                        self.zbuf[slot] = z;
                        // The perspective-correct weights, summing to 1.
                        let wk = wz.map(|w| w * z);
                        let mix = |f: fn(&Corner) -> V3| {
                            let v = [f(&c[0]), f(&c[1]), f(&c[2])];
                            [0, 1, 2].map(|i| wk[0] * v[0][i] + wk[1] * v[1][i] + wk[2] * v[2][i])
                        };
                        let color = mix(|c| c.color);
                        let i = if gouraud {
                            color
                        } else {
                            light.intensity(mix(|c| c.cam), mix(|c| c.normal), color)
                        };
                        self.image.rgb[slot] = i.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8);
                        self.image.covered[slot] = true;
                    }
                }
                for k in 0..3 {
                    e[k] += step[k];
                }
            }
        }
    }
}

/// Rule 7 in camera space (the eye at the origin), with the components not drawn zeroed.
struct Light {
    ambient: V3,
    kd: f32,
    ks: f32,
    n: f32,
    /// Each light's position in camera space, and intensity.
    lights: Vec<(V3, V3)>,
}

impl Light {
    fn new(r: &PlainRenderer, comps: Components) -> Light {
        let on = |c: Components, v: f32| if comps.contains(c) { v } else { 0.0 };
        Light {
            ambient: r.ambient.map(|a| on(Components::AMBIENT, a)),
            kd: on(Components::DIFFUSE, r.kd),
            ks: on(Components::SPECULAR, r.ks),
            n: r.n,
            lights: r
                .lights
                .iter()
                .map(|&(p, il)| {
                    let d = [0, 1, 2].map(|k| p[k] - r.eye[k]);
                    (r.axes.map(|a| dot(a, d)), il)
                })
                .collect(),
        }
    }

    /// The intensity at camera-space point `p` with normal `n` and colour `c`, clamped to 1.
    fn intensity(&self, p: V3, n: V3, c: V3) -> V3 {
        let n = unit(n);
        let v = unit(p.map(|x| -x));
        let mut out = self.ambient;
        for &(pos, il) in &self.lights {
            let l = unit([0, 1, 2].map(|k| pos[k] - p[k]));
            let nl = dot(n, l);
            if nl > 0.0 {
                let r = [0, 1, 2].map(|k| 2.0 * nl * n[k] - l[k]);
                let t = self.kd * nl + self.ks * dot(r, v).max(0.0).powf(self.n);
                for k in 0..3 {
                    out[k] += c[k] * il[k] * t;
                }
            }
        }
        out.map(|x| x.min(1.0))
    }
}
