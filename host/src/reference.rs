//! The f32 reference renderer: a plain, independent implementation of the rendering contract
//! (the core's crate docs) with std's f32 maths. It shares no rendering code with the core:
//! triangles are clipped against the near plane and the view frustum (widened by two pixels),
//! then filled by testing each pixel centre of the bounding box against the three edge
//! functions (top-left rule), with perspective-correct barycentrics and an f32 z-buffer.
//!
//! Points, normals, colours, the pixels' interpolation and the light are f32. The geometry
//! ahead of the pixels is f64, since f32 fails there on valid scenes:
//! - the camera's axes (`SceneDesc::camera_axes`, once a frame, as the core's inputs are):
//!   f32 cancellation turns the image when `up` is near the view axis;
//! - camera coordinates, the clipper and the projection of each corner (from its f32 point):
//!   clipped in f32, a triangle far larger than its distance from the eye (a ground plane of
//!   10^6 units under the camera) gets corners on the near plane far from where they belong,
//!   and cracks across the image.
//!
//! A Phong pixel's point is found on the pixel's ray at its depth, not interpolated from the
//! corners' points, which cancel where they are far larger than it.

use crate::scene::{light_offset, SceneDesc};
use fixshade_core::{Components, Culling, Options, Shading};

type V3 = [f32; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V3, s: f32) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// Unit vector, or zero for a zero (or non-finite) length. Divided by its largest component
/// first, so that squaring cannot overflow f32 (lights at 1e30).
fn normalize(a: V3) -> V3 {
    let m = a[0].abs().max(a[1].abs()).max(a[2].abs());
    if !(m > 0.0 && m.is_finite()) {
        return [0.0; 3];
    }
    let a = scale(a, 1.0 / m);
    scale(a, 1.0 / dot(a, a).sqrt())
}
fn f32s(v: [f64; 3]) -> V3 {
    v.map(|c| c as f32)
}

/// A rendered image: 8-bit RGB, row-major, and which pixels an object covers.
#[derive(Clone, Debug, PartialEq)]
pub struct RefImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Pixels.
    pub rgb: Vec<[u8; 3]>,
    /// Whether a triangle was drawn at each pixel.
    pub covered: Vec<bool>,
}

/// Vertex normals by the contract (rule 6), in f32: a sum shorter than 2^-12 (its faces cancel,
/// as a triangle and its mirror do, and its direction is rounding noise) gives the zero normal.
/// f32's own noise in a sum of k unit normals is about k 6e-8, far below that.
pub fn vertex_normals(p: &[V3], tris: &[[u32; 3]]) -> Vec<V3> {
    let mut n = vec![[0.0f32; 3]; p.len()];
    for t in tris {
        let [a, b, c] = t.map(|i| p[i as usize]);
        let f = cross(sub(b, a), sub(c, a));
        if f == [0.0; 3] {
            continue;
        }
        let f = normalize(f);
        for &i in t {
            n[i as usize] = add(n[i as usize], f);
        }
    }
    n.into_iter()
        .map(|s| {
            if dot(s, s).sqrt() < 2f32.powi(-12) {
                [0.0; 3]
            } else {
                normalize(s)
            }
        })
        .collect()
}

struct Lighting {
    ka_ia: V3,
    kd: f32,
    ks: f32,
    n: f32,
    lights: Vec<(V3, V3)>,
    eye: V3,
}

impl Lighting {
    /// Rule 7 at point `p` with normal `n` and colour `c`, clamped to [0, 1].
    fn intensity(&self, p: V3, n: V3, c: V3) -> V3 {
        let n = normalize(n);
        let v = normalize(sub(self.eye, p));
        let mut out = self.ka_ia;
        for &(pos, il) in &self.lights {
            let l = normalize(sub(pos, p));
            let nl = dot(n, l);
            if nl <= 0.0 {
                continue;
            }
            let r = sub(scale(n, 2.0 * nl), l);
            let rv = dot(r, v).max(0.0);
            let spec = if v == [0.0; 3] { 0.0 } else { rv.powf(self.n) };
            let t = self.kd * nl + self.ks * spec;
            for k in 0..3 {
                out[k] += c[k] * il[k] * t;
            }
        }
        out.map(|x| x.clamp(0.0, 1.0))
    }
}

/// The camera's axes and lens, for the ray through a point of the screen.
struct View {
    /// `[r, u, f]`.
    axes: [V3; 3],
    /// A pixel's width and height in `x/z` and `y/z`.
    pixel: [f32; 2],
    /// Half the sensor's width and height in `x/z` and `y/z`.
    half: [f32; 2],
}

impl View {
    /// The ray through screen point `p` (pixels), in world axes, one unit of camera depth
    /// long: the pinhole (rule 2) inverted.
    fn ray(&self, p: [f32; 2]) -> V3 {
        let x = p[0] * self.pixel[0] - self.half[0];
        let y = self.half[1] - p[1] * self.pixel[1];
        let [r, u, f] = self.axes;
        add(add(scale(r, x), scale(u, y)), f)
    }
}

/// A polygon vertex in camera space (f64, see `render`) with its attributes.
#[derive(Clone, Copy)]
struct Corner {
    cam: [f64; 3],
    normal: V3,
    color: V3,
}

fn lerp_corner(a: &Corner, b: &Corner, t: f64) -> Corner {
    let l = |x: V3, y: V3| add(x, scale(sub(y, x), t as f32));
    Corner {
        cam: [0, 1, 2].map(|k| a.cam[k] + (b.cam[k] - a.cam[k]) * t),
        normal: l(a.normal, b.normal),
        color: l(a.color, b.color),
    }
}

/// Renders `scene` by the contract; `near` is the near-plane distance in scene units.
pub fn render_reference(scene: &SceneDesc, options: Options, near: f64) -> RefImage {
    render(scene, options, near, false).0
}

/// [`render_reference`], and per pixel the depth gap between the nearest fragment and the next
/// one, relative to the nearest (infinite where fewer than two fragments fall): where it is
/// tiny, two surfaces tie and which one a renderer shows is rounding.
pub fn render_reference_gaps(
    scene: &SceneDesc,
    options: Options,
    near: f64,
) -> (RefImage, Vec<f32>) {
    let (img, nearest, second) = render(scene, options, near, true);
    // Always tracked here; untracked would mean no second surface anywhere.
    let second = second.unwrap_or_else(|| vec![f32::INFINITY; nearest.len()]);
    let gaps = nearest
        .iter()
        .zip(&second)
        .map(|(&z1, &z2)| {
            if z2.is_finite() {
                (z2 - z1) / z1
            } else {
                f32::INFINITY
            }
        })
        .collect();
    (img, gaps)
}

/// The exponent `e` of the largest coordinate of a drawn vertex or the eye from `origin`,
/// `2^e <= |c| < 2^(e+1)`, 0 for an all-zero scene. Every point (vertices, eye, look-at point,
/// lights, the near plane) is taken from `origin` (the drawn mesh's centre) in f64 and
/// multiplied by `2^-e` before it becomes f32, so the mesh's coordinates are below 2: f32 keeps
/// its 24 bits for a mesh far from the scene's origin (at 10^6 units, f32 steps by 0.06), and
/// its cross products neither overflow (at 1e30, squared edges would be 1e60) nor vanish (at
/// 1e-30). The image depends on neither (rule 1 takes differences, rule 2 ratios, rules 6 and
/// 7 unit vectors).
fn unit_exponent(scene: &SceneDesc, origin: [f64; 3]) -> i32 {
    let largest = scene.reach_from(origin);
    if largest > 0.0 && largest.is_finite() {
        largest.log2().floor() as i32
    } else {
        0
    }
}

/// The renderer: the image, each pixel's nearest depth and, with `track_second`, its
/// second-nearest.
fn render(
    scene: &SceneDesc,
    options: Options,
    near: f64,
    track_second: bool,
) -> (RefImage, Vec<f32>, Option<Vec<f32>>) {
    let [w, h] = scene.image;
    // Points from the drawn mesh's centre, in scene units times 2^-e (see `unit_exponent`):
    // the same image at any scale and place.
    let origin = scene.drawn_centre();
    let unit = 2f64.powi(-unit_exponent(scene, origin));
    let point = |p: [f64; 3]| f32s([0, 1, 2].map(|k| (p[k] - origin[k]) * unit));
    let near = near * unit;
    let positions: Vec<V3> = scene.positions.iter().map(|&p| point(p)).collect();
    let colors: Vec<V3> = scene.colors.iter().map(|&c| f32s(c)).collect();
    let normals = vertex_normals(&positions, &scene.triangles);
    let eye = point(scene.eye);
    // The axes from `SceneDesc::camera_axes` (a scene that passed `validate` has them); camera
    // coordinates, the clipper and the projection in f64 on the f32 points (see the module).
    let [r, u, f] = scene.camera_axes().unwrap_or_default();
    let eye64 = eye.map(f64::from);
    let to_cam = |p: V3| {
        let d = [0, 1, 2].map(|k| f64::from(p[k]) - eye64[k]);
        let dot = |a: [f64; 3]| a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
        [dot(r), dot(u), dot(f)]
    };
    let comps = options.components;
    let lighting = Lighting {
        ka_ia: if comps.contains(Components::AMBIENT) {
            f32s(scene.ambient).map(|x| x * scene.ka as f32)
        } else {
            [0.0; 3]
        },
        kd: if comps.contains(Components::DIFFUSE) {
            scene.kd as f32
        } else {
            0.0
        },
        ks: if comps.contains(Components::SPECULAR) {
            scene.ks as f32
        } else {
            0.0
        },
        n: scene.n as f32,
        lights: scene
            .lights
            .iter()
            // Beyond 2^100 (f32 holds 2^128), along its direction: a turn of 2^-99 radians.
            .map(|l| {
                let far = 2f64.powi(100);
                (
                    f32s(light_offset(l.position, origin, unit, far)),
                    f32s(l.intensity),
                )
            })
            .collect(),
        eye,
    };
    let gouraud = options.shading == Shading::Gouraud;
    // Gouraud: the lit colour per vertex, carried in the colour attribute.
    let vertex_color: Vec<V3> = if gouraud {
        (0..positions.len())
            .map(|i| lighting.intensity(positions[i], normals[i], colors[i]))
            .collect()
    } else {
        colors.clone()
    };
    let focal = scene.focal;
    let [sw, sh] = scene.sensor;
    let (wd, hd) = (w as f64, h as f64);
    let view = View {
        axes: [r, u, f].map(f32s),
        pixel: [sw / (wd * focal), sh / (hd * focal)].map(|v| v as f32),
        half: [sw / (2.0 * focal), sh / (2.0 * focal)].map(|v| v as f32),
    };
    // Frustum planes widened by two pixels: a.cam >= 0 inside.
    let (mx, my) = (sw / 2.0 + 2.0 * sw / wd, sh / 2.0 + 2.0 * sh / hd);
    let planes: [Box<dyn Fn([f64; 3]) -> f64>; 5] = [
        Box::new(move |c: [f64; 3]| c[2] - near),
        Box::new(move |c: [f64; 3]| mx * c[2] - focal * c[0]),
        Box::new(move |c: [f64; 3]| mx * c[2] + focal * c[0]),
        Box::new(move |c: [f64; 3]| my * c[2] - focal * c[1]),
        Box::new(move |c: [f64; 3]| my * c[2] + focal * c[1]),
    ];
    let bg = scene
        .background
        .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8);
    let mut img = RefImage {
        width: w,
        height: h,
        rgb: vec![bg; w * h],
        covered: vec![false; w * h],
    };
    let mut zbuf = vec![f32::INFINITY; w * h];
    let mut second = track_second.then(|| vec![f32::INFINITY; w * h]);
    for t in &scene.triangles {
        let idx = t.map(|i| i as usize);
        if options.culling == Culling::BackFaces {
            let [a, b, c] = idx.map(|i| positions[i]);
            if dot(cross(sub(b, a), sub(c, a)), sub(a, eye)) >= 0.0 {
                continue;
            }
        }
        let mut poly: Vec<Corner> = idx
            .iter()
            .map(|&i| Corner {
                cam: to_cam(positions[i]),
                normal: normals[i],
                color: vertex_color[i],
            })
            .collect();
        for plane in &planes {
            if poly.is_empty() {
                break;
            }
            let mut out = Vec::with_capacity(poly.len() + 1);
            for i in 0..poly.len() {
                let a = &poly[i];
                let b = &poly[(i + 1) % poly.len()];
                let (fa, fb) = (plane(a.cam), plane(b.cam));
                if fa >= 0.0 {
                    out.push(*a);
                }
                if (fa >= 0.0) != (fb >= 0.0) {
                    out.push(lerp_corner(a, b, fa / (fa - fb)));
                }
            }
            poly = out;
        }
        if poly.len() < 3 {
            continue;
        }
        let screen: Vec<[f32; 2]> = poly
            .iter()
            .map(|c| {
                let z = c.cam[2].max(near);
                let xs = focal * c.cam[0] / z;
                let ys = focal * c.cam[1] / z;
                [(xs + sw / 2.0) * wd / sw, (sh / 2.0 - ys) * hd / sh].map(|v| v as f32)
            })
            .collect();
        for k in 1..poly.len() - 1 {
            let tri = [0, k, k + 1];
            fill(
                &mut img,
                &mut zbuf,
                second.as_deref_mut(),
                &tri.map(|i| screen[i]),
                &tri.map(|i| poly[i]),
                (!gouraud).then_some((&lighting, &view)),
            );
        }
    }
    (img, zbuf, second)
}

/// Fills one triangle with the half-space test; `phong` gives the light and view for per-pixel
/// light, or `None` for Gouraud (the corners' colours are lit).
fn fill(
    img: &mut RefImage,
    zbuf: &mut [f32],
    mut second: Option<&mut [f32]>,
    s: &[[f32; 2]; 3],
    c: &[Corner; 3],
    phong: Option<(&Lighting, &View)>,
) {
    let raw = |a: [f32; 2], b: [f32; 2], p: [f32; 2]| {
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
    };
    // Evaluated from the edge's lower endpoint (by y, then x), so that the two triangles on an
    // edge get exactly opposite values at a pixel centre, whatever the rounding, and the
    // top-left rule gives the centre to exactly one of them (evaluated from either end, a
    // centre on the shared diagonal of a clipped polygon came out outside both).
    let edge = |a: [f32; 2], b: [f32; 2], p: [f32; 2]| {
        if (a[1], a[0]) <= (b[1], b[0]) {
            raw(a, b, p)
        } else {
            -raw(b, a, p)
        }
    };
    let mut s = *s;
    let mut c = *c;
    let mut area = edge(s[0], s[1], s[2]);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    if area < 0.0 {
        s.swap(1, 2);
        c.swap(1, 2);
        area = -area;
    }
    // With positive area (y down), an edge a->b is a top edge when horizontal going right, and
    // a left edge when going up.
    let owns = |a: [f32; 2], b: [f32; 2]| (a[1] == b[1] && b[0] > a[0]) || b[1] < a[1];
    let x0 = s
        .iter()
        .map(|p| p[0])
        .fold(f32::INFINITY, f32::min)
        .floor()
        .max(0.0) as usize;
    let x1 = (s
        .iter()
        .map(|p| p[0])
        .fold(f32::NEG_INFINITY, f32::max)
        .ceil()
        .min(img.width as f32)) as usize;
    let y0 = s
        .iter()
        .map(|p| p[1])
        .fold(f32::INFINITY, f32::min)
        .floor()
        .max(0.0) as usize;
    let y1 = (s
        .iter()
        .map(|p| p[1])
        .fold(f32::NEG_INFINITY, f32::max)
        .ceil()
        .min(img.height as f32)) as usize;
    let inv_z = c.map(|c| 1.0 / c.cam[2] as f32);
    let edges = [(1, 2), (2, 0), (0, 1)]; // edge opposite vertex k
    for y in y0..y1 {
        for x in x0..x1 {
            let p = [x as f32 + 0.5, y as f32 + 0.5];
            let mut b = [0.0f32; 3];
            let mut inside = true;
            for (k, &(i, j)) in edges.iter().enumerate() {
                let e = edge(s[i], s[j], p);
                if e < 0.0 || (e == 0.0 && !owns(s[i], s[j])) {
                    inside = false;
                    break;
                }
                b[k] = e / area;
            }
            if !inside {
                continue;
            }
            let wsum: f32 = (0..3).map(|k| b[k] * inv_z[k]).sum();
            let z = 1.0 / wsum;
            let slot = y * img.width + x;
            if z >= zbuf[slot] {
                if let Some(z2) = second.as_deref_mut() {
                    z2[slot] = z2[slot].min(z);
                }
                continue;
            }
            if let Some(z2) = second.as_deref_mut() {
                z2[slot] = zbuf[slot];
            }
            zbuf[slot] = z;
            let wk = [0, 1, 2].map(|k| b[k] * inv_z[k] * z);
            let mix = |f: &dyn Fn(&Corner) -> V3| {
                let mut o = [0.0f32; 3];
                for k in 0..3 {
                    o = add(o, scale(f(&c[k]), wk[k]));
                }
                o
            };
            let color = mix(&|c| c.color);
            let i = match phong {
                None => color, // Gouraud: the lit colour
                Some((lighting, view)) => {
                    // The point on the pixel's ray at its depth: interpolated from the corners'
                    // points instead, it is lost to cancellation where they are far larger
                    // than it (a triangle of 10^6 units in front of a scene of 1).
                    let at = add(lighting.eye, scale(view.ray(p), z));
                    lighting.intensity(at, mix(&|c| c.normal), color)
                }
            };
            img.rgb[slot] = i.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
            img.covered[slot] = true;
        }
    }
}
