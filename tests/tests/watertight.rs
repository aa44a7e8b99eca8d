//! The fill rule: tilings cover every pixel exactly once (counted in a hit buffer), zero-area
//! triangles draw nothing, and every triangle (slivers included) draws exactly the pixel centres
//! it contains, by an exact integer oracle with the top-left rule.

use fixshade_core::raster::triangle_spans;
use fixshade_tests::*;

/// A screen point in the core's sub-pixel units.
type P = [i32; 2];
/// One pixel, and 1/256 of one (the units the random ranges below are written in).
const O: i32 = 1 << fixshade_core::camera::SUBPIXEL_BITS;
const S: i32 = O / 256;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn range(&mut self, lo: i32, hi: i32) -> i32 {
        lo + (self.next() % (hi - lo) as u64) as i32
    }
}

fn hits(w: usize, h: usize, tris: &[[P; 3]]) -> Vec<u32> {
    let mut buf = vec![0u32; w * h];
    for t in tris {
        assert!(triangle_spans(*t, 0..h as i64, w as i64, |j, a, b| {
            for i in a..b {
                buf[j as usize * w + i as usize] += 1;
            }
        }));
    }
    buf
}

/// The exact oracle: pixel centre (i+0.5, j+0.5) is covered when it is strictly inside all
/// three edges, or on an edge that is a top or left edge (y down), for a triangle of nonzero
/// area in either orientation.
fn oracle(t: &[P; 3], w: usize, h: usize) -> Vec<u32> {
    let mut buf = vec![0u32; w * h];
    let [mut a, mut b, c] = *t;
    let e = |p: P, q: P, x: i64, y: i64| -> i64 {
        (q[0] as i64 - p[0] as i64) * (y - p[1] as i64)
            - (q[1] as i64 - p[1] as i64) * (x - p[0] as i64)
    };
    let area = e(a, b, c[0] as i64, c[1] as i64);
    if area == 0 {
        return buf;
    }
    if area < 0 {
        std::mem::swap(&mut a, &mut b);
    }
    let owns = |p: P, q: P| (p[1] == q[1] && q[0] > p[0]) || q[1] < p[1];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = ((O * i as i32 + O / 2) as i64, (O * j as i32 + O / 2) as i64);
            let inside = [(a, b), (b, c), (c, a)].iter().all(|&(p, q)| {
                let v = e(p, q, x, y);
                v > 0 || (v == 0 && owns(p, q))
            });
            if inside {
                buf[j * w + i] = 1;
            }
        }
    }
    buf
}

#[test]
fn every_triangle_draws_exactly_the_centres_it_contains() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (w, h) = (24, 20);
    for n in 0..4000 {
        let t: [P; 3] = match n % 4 {
            // Anywhere, sub-pixel positions, partly off screen.
            0 => [0; 3].map(|_| {
                [
                    rng.range(-1500 * S, 7500 * S),
                    rng.range(-1500 * S, 6500 * S),
                ]
            }),
            // Corners on pixel centres and pixel edges only (multiples of half a pixel).
            1 => [0; 3].map(|_| [rng.range(-4, 52) * O / 2, rng.range(-4, 44) * O / 2]),
            // Slivers: the third corner within a few Q.8 units of the line through the first two.
            2 => {
                let a = [rng.range(0, 6000 * S), rng.range(0, 5000 * S)];
                let b = [rng.range(0, 6000 * S), rng.range(0, 5000 * S)];
                let m = [
                    (a[0] + b[0]) / 2 + rng.range(-3, 4),
                    (a[1] + b[1]) / 2 + rng.range(-3, 4),
                ];
                [a, b, m]
            }
            // Thin and tall, thinner than a pixel.
            _ => {
                let x = rng.range(0, 6000);
                [
                    [x, rng.range(-500, 200)],
                    [x + rng.range(1, 200), rng.range(-500, 200)],
                    [x + rng.range(-100, 100), rng.range(4000, 6000)],
                ]
            }
        };
        assert_eq!(hits(w, h, &[t]), oracle(&t, w, h), "triangle {n}: {t:?}");
    }
}

#[test]
fn zero_area_triangles_draw_nothing() {
    let q = |x: i32, y: i32| [x * O + 17, y * O + 5];
    for t in [
        [q(1, 1), q(1, 1), q(9, 4)],
        [q(3, 3), q(3, 3), q(3, 3)],
        [q(0, 0), q(4, 4), q(8, 8)],
        [q(0, 2), q(5, 2), q(9, 2)],
        [q(2, 0), q(2, 5), q(2, 9)],
    ] {
        assert!(hits(12, 12, &[t]).iter().all(|&c| c == 0), "{t:?}");
    }
}

/// A 48 x 40 pixel rectangle tiled by a jittered grid of points with random diagonals.
fn tiling(rng: &mut Rng, cells: (usize, usize), snap: bool) -> Vec<[P; 3]> {
    let (cx, cy) = cells;
    let (w, h) = (48 * O as usize, 40 * O as usize);
    let mut pts = vec![[0i32; 2]; (cx + 1) * (cy + 1)];
    for j in 0..=cy {
        for i in 0..=cx {
            let mut x = (i * w / cx) as i32;
            let mut y = (j * h / cy) as i32;
            if i > 0 && i < cx {
                x += rng.range(-((w / cx / 5) as i32), (w / cx / 5) as i32);
            }
            if j > 0 && j < cy {
                y += rng.range(-((h / cy / 5) as i32), (h / cy / 5) as i32);
            }
            if snap {
                // Onto pixel centres or edges: the hard cases for the tie rule.
                x = (x + O / 4) / (O / 2) * (O / 2);
                y = (y + O / 4) / (O / 2) * (O / 2);
            }
            pts[j * (cx + 1) + i] = [x, y];
        }
    }
    let at = |i: usize, j: usize| pts[j * (cx + 1) + i];
    let mut tris = Vec::new();
    for j in 0..cy {
        for i in 0..cx {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if rng.next() % 2 == 0 {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            } else {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            }
        }
    }
    tris
}

#[test]
fn tilings_cover_every_pixel_exactly_once() {
    let mut rng = Rng(12345);
    for (cells, snap) in [
        ((1, 1), false),
        ((6, 5), false),
        ((24, 20), false),
        ((48, 40), false),
        ((13, 7), true),
        ((48, 40), true),
    ] {
        let tris = tiling(&mut rng, cells, snap);
        let buf = hits(48, 40, &tris);
        assert!(
            buf.iter().all(|&c| c == 1),
            "tiling {cells:?} snap {snap}: counts {:?}",
            {
                let mut s = buf.clone();
                s.sort();
                s.dedup();
                s
            }
        );
    }
}

#[test]
fn fans_around_a_vertex_cover_every_pixel_once() {
    // Centre on a pixel centre, on a pixel corner, and anywhere; fans of 3 to 64 triangles.
    for centre in [
        [20 * O + O / 2, 16 * O + O / 2],
        [20 * O, 16 * O],
        [19 * O + 77 * S, 17 * O + 201 * S],
    ] {
        for n in [3usize, 4, 7, 16, 64] {
            // The rim: points on the boundary of the 40 x 32 rectangle, walked around it.
            let (w, h) = (40 * O, 32 * O);
            let per = 2 * (w + h);
            let rim = |k: usize| -> P {
                let s = (k as i64 * per as i64 / n as i64) as i32;
                if s < w {
                    [s, 0]
                } else if s < w + h {
                    [w, s - w]
                } else if s < 2 * w + h {
                    [w - (s - w - h), h]
                } else {
                    [0, h - (s - 2 * w - h)]
                }
            };
            // Include the rectangle's corners so the fan covers it all.
            let mut pts: Vec<P> = (0..n).map(rim).collect();
            for c in [[0, 0], [w, 0], [w, h], [0, h]] {
                if !pts.contains(&c) {
                    pts.push(c);
                }
            }
            let ang = |p: &P| ((p[1] - centre[1]) as f64).atan2((p[0] - centre[0]) as f64);
            pts.sort_by(|a, b| ang(a).partial_cmp(&ang(b)).unwrap());
            let tris: Vec<[P; 3]> = (0..pts.len())
                .map(|k| [centre, pts[k], pts[(k + 1) % pts.len()]])
                .collect();
            let buf = hits(40, 32, &tris);
            assert!(buf.iter().all(|&c| c == 1), "fan of {n} around {centre:?}");
        }
    }
}

/// Through the whole pipeline (camera, clipping, projection, fill): from inside a closed mesh
/// every pixel is hit exactly once, also where triangles cross the near plane.
#[test]
fn closed_mesh_seen_from_inside_is_hit_exactly_once() {
    for (eye, lookat) in [
        ([0.1, 0.2, 0.05], [0.0, 0.0, -1.0]),
        ([0.3, -0.4, 0.2], [1.0, 0.7, 0.3]),
        ([0.0, 0.0, 0.0], [0.0, -1.0, 0.01]),
    ] {
        let mut scene = empty_scene([64, 48]);
        add_sphere(&mut scene, [0.0, 0.0, 0.0], 1.0, [0.5; 3]);
        scene.eye = eye;
        scene.lookat = lookat;
        scene.sensor = [2.0, 1.5];
        let core = fixshade::CoreScene::from_desc(&scene).unwrap();
        let s = core.scene().unwrap();
        let mut scratch = vec![fixshade_core::ProjectedVertex::default(); core.positions.len()];
        let frame =
            fixshade_core::Frame::new(&s, Default::default(), 64, 48, &mut scratch).unwrap();
        let mut hits = vec![0u8; 64 * 48];
        frame.count_coverage(0..48, &mut hits).unwrap();
        assert!(
            hits.iter().all(|&c| c == 1),
            "from {eye:?}: {:?}",
            hits.chunks(64)
                .map(|r| r.iter().map(|c| (b'0' + c) as char).collect::<String>())
                .collect::<Vec<_>>()
        );
    }
}

/// A narrow lens (up to 2^19 pixels per unit of x/z, whose projection gives up fraction bits):
/// fans around points in view, of triangles alternately inside the guard band and reaching
/// past it, so that edges through the view are shared by an unclipped triangle and a clipped
/// one (whose corners the clipper projects again). Every pixel is hit exactly once.
#[test]
fn narrow_lens_fans_across_the_guard_band_are_hit_exactly_once() {
    let (w, h, dist) = (128, 96, 100.0);
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for focal in [600.0, 1500.0, 3000.0, 4000.0] {
        let mut scene = empty_scene([w, h]);
        (scene.eye, scene.focal, scene.sensor) = ([0.0, 0.0, dist], focal, [1.0, 0.75]);
        // World units per pixel on the plane z = 0.
        let px = dist / (focal * w as f64);
        for _ in 0..4 {
            let at = |r: &mut Rng, span: i32| r.range(-span, span) as f64 / 256.0 * px;
            let c = [at(&mut rng, 40 * 256), at(&mut rng, 30 * 256), 0.0];
            let n = 36;
            let base = scene.positions.len() as u32;
            scene.positions.push(c);
            for i in 0..n {
                let a = i as f64 * std::f64::consts::TAU / n as f64;
                // Two of every three corners 150 pixels out, the third past the guard band.
                let r = if i % 3 == 2 { 3.0 * 16384.0 } else { 150.0 } * px;
                scene
                    .positions
                    .push([c[0] + r * a.cos(), c[1] + r * a.sin(), 0.0]);
            }
            scene.colors.resize(scene.positions.len(), [0.5; 3]);
            scene
                .triangles
                .extend((0..n).map(|i| [base, base + 1 + i, base + 1 + (i + 1) % n]));
        }
        // Four fans overlap: count each fan's hits apart.
        let fans = scene.triangles.clone();
        for fan in fans.chunks(36) {
            scene.triangles = fan.to_vec();
            let core = fixshade::CoreScene::from_desc(&scene).unwrap();
            let s = core.scene().unwrap();
            let mut scratch = vec![fixshade_core::ProjectedVertex::default(); core.positions.len()];
            let frame =
                fixshade_core::Frame::new(&s, Default::default(), w, h, &mut scratch).unwrap();
            let mut hits = vec![0u8; w * h];
            frame.count_coverage(0..h, &mut hits).unwrap();
            let bad = hits.iter().filter(|&&c| c != 1).count();
            assert_eq!(bad, 0, "focal {focal}: {bad} pixels not hit exactly once");
        }
    }
}
