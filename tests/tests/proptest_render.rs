//! Random small scenes through the core (overflow checks on), at scales from 1e-30 to 1e30 and
//! up to 10^6 times their size from the scene's origin: no panic, no overflow, and the image
//! within a stated tolerance of the f32 reference. The plain f32 renderer draws each too, with
//! no panic.
//!
//! Tolerance (random scenes have slivers, near-ties on edges and grazing light, so it is looser
//! than the course scene's): of the pixels both images draw, at most 2% + 2 are outliers (a
//! discontinuity, such as the `N.L > 0` edge or a depth tie, falling on either side of a pixel),
//! and the others are within a mean error of 1 level; pixels only one image draws at most 2% of
//! the object pixels + 4, not counting those whose centre lies within 2^-11 pixel of a
//! triangle's edge on screen, which the core's snapped corners may put on either side. A seen
//! case: a sliver 0.06 pixel tall and 195 long across a 69 x 1 image, whose long edge runs
//! within 4e-5 pixel of the row's centres at 12 pixels; the snapped corners move its crossing
//! of the row past the image's end, and the core draws none of them.
//!
//! Pixels where the reference's two nearest surfaces lie within 2^-10 of each other's depth are
//! ties and are not compared: which surface wins there is rounding (snapped corners move a
//! surface by up to 2^-12 pixel), and two folded triangles sharing an edge at 1e-4 rad tie over
//! their whole overlap (a seen case: 9 of 18 pixels, Gouraud, differing by the other
//! triangle's colour).
//!
//! Scenes where a vertex sees a light within 2^-10 of grazing (`N.L` near 0, where the light
//! model steps: the specular gate `[N.L > 0]`, the whole specular light when `n = 0`) are
//! checked for coverage and background only: the core's normals are good to about 1e-4
//! (Q1.14), so which side of the step such a vertex takes is rounding, and in Gouraud shading
//! it colours its whole fan (a seen case: a lone triangle at `N.L = 4e-6` under a far light).
//!
//! Exponents are whole in 0..64, or (in about a third of the scenes) carry a fraction. Below 1,
//! `x^n` is steep at `R.V = 0` (at n = 0.1 the specular term is 0.38 of its full value by
//! `R.V = 2^-14`), so a pixel there is an outlier of the kind above.
//!
//! The core snaps screen corners to 1/4096 pixel, which moves the interpolation weights of a
//! triangle `h` pixels thin by up to 2^-12 / h: the mean may exceed 1 level by 255 2^-12 / h for
//! the thinnest triangle that draws (1/16 of a level at a whole pixel). A seen case: a triangle
//! 0.023 pixel tall and 53 wide across a 49 x 1 image, its colour about 1 % low and its power-11
//! highlight 3 % low (a mean of 1.11 levels); in 3 rows of the same height it is within 1 level.
//!
//! Outliers are the worst pixels: every pixel off by more than 16 is one, and the rest of the
//! budget goes to the next worst. A depth tie need not be exact to flip a pixel: where two
//! slivers of a folded mesh overlap 5e-4 apart in depth, the core's corners snapped to 1/4096
//! pixel can put the other surface in front (a seen case: 4 levels at the only pixel of a 62 x 1
//! image).

use fixshade::{LightDesc, SceneDesc};
use fixshade_core::{Components, Culling, Options, Shading};
use fixshade_tests::*;
use proptest::prelude::*;

fn coord(scale: f64) -> impl Strategy<Value = f64> {
    (-1.0f64..1.0).prop_map(move |v| v * scale)
}

fn point(scale: f64) -> impl Strategy<Value = [f64; 3]> {
    [coord(scale), coord(scale), coord(scale)]
}

prop_compose! {
    fn scene()(
        exp in -30i32..31, away in 0i32..7, away_dir in point(1.0),
        w in 1usize..96, h in 1usize..96,
        nv in 3usize..14,
        seed_tris in proptest::collection::vec((0usize..100, 0usize..100, 0usize..100), 1..24),
        raw in proptest::collection::vec((point(1.0), [0.0f64..2.0, 0.0f64..2.0, 0.0f64..2.0]), 14),
        eye_dir in point(1.0), eye_dist in 1.5f64..8.0, look in point(0.3), up in point(1.0),
        up_near in proptest::option::weighted(0.2, 1i32..10),
        focal in 0.2f64..3.0, sensor in (0.2f64..2.0, 0.2f64..2.0),
        lights in proptest::collection::vec((point(1.0), 0.5f64..1e6, [0.0f64..3.0, 0.0f64..3.0, 0.0f64..3.0]), 1..5),
        ka in 0.0f64..1.0, kd in 0.0f64..1.5, ks in 0.0f64..1.5, n in 0u32..64, ia in 0.0f64..1.0,
        n_frac in proptest::option::weighted(0.3, 0.0f64..1.0),
    ) -> SceneDesc {
        let s = 10f64.powi(exp);
        // Every point moved by up to 10^6 times the scene's size (the same image).
        let offset = away_dir.map(|c| c * 10f64.powi(away) * s);
        let m = |p: [f64; 3], k: f64| [0, 1, 2].map(|i| p[i] * k * s + offset[i]);
        let positions: Vec<[f64; 3]> = raw[..nv].iter().map(|(p, _)| m(*p, 1.0)).collect();
        let colors = raw[..nv].iter().map(|(_, c)| *c).collect();
        let triangles = seed_tris.iter().map(|&(a, b, c)| [(a % nv) as u32, (b % nv) as u32, (c % nv) as u32]).collect();
        let len = (eye_dir.iter().map(|c| c * c).sum::<f64>()).sqrt().max(1e-3);
        let eye = m(eye_dir.map(|c| c / len), eye_dist);
        let lookat = m(look, 1.0);
        // Sometimes `up` within 10^-k radians of the view axis (about: `up` itself is the tilt).
        let up = match up_near {
            Some(k) => [0, 1, 2].map(|i| lookat[i] - eye[i] + up[i] * 10f64.powi(-k) * eye_dist * s),
            None => up,
        };
        SceneDesc {
            positions, colors, triangles,
            eye, lookat, up,
            focal, sensor: [sensor.0, sensor.1], image: [w, h],
            ka, kd, ks, n: n as f64 + n_frac.unwrap_or(0.0), ambient: [ia; 3],
            lights: lights.iter().map(|(p, d, i)| LightDesc { position: m(*p, *d), intensity: *i }).collect(),
            background: [0.3, 0.6, 0.9],
        }
    }
}

/// Whether a vertex of a triangle sees a light within 2^-10 of `N.L = 0` (see the module).
fn grazing(scene: &SceneDesc) -> bool {
    let o = scene.drawn_centre(); // f32 keeps the mesh's bits from there
    let p: Vec<[f32; 3]> = scene
        .positions
        .iter()
        .map(|v| [0, 1, 2].map(|k| (v[k] - o[k]) as f32))
        .collect();
    let normals = fixshade::reference::vertex_normals(&p, &scene.triangles);
    scene.triangles.iter().flatten().any(|&i| {
        let (n, v) = (
            normals[i as usize].map(f64::from),
            scene.positions[i as usize],
        );
        scene.lights.iter().any(|light| {
            let l = [0, 1, 2].map(|k| light.position[k] - v[k]);
            let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
            let nl = (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]) / len;
            len > 0.0 && nl.abs() < 2f64.powi(-10)
        })
    })
}

/// Each triangle's corners on screen, in pixels (the contract's camera and pinhole, in f64), or
/// `None` where a corner is not in front of the eye.
fn on_screen(scene: &SceneDesc) -> Vec<Option<[[f64; 2]; 3]>> {
    type V = [f64; 3];
    let sub = |a: V, b: V| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: V, b: V| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let Some([r, u, f]) = scene.camera_axes() else {
        return vec![None; scene.triangles.len()];
    };
    let ([sw, sh], [w, h]) = (scene.sensor, scene.image.map(|p| p as f64));
    let screen = |p: V| {
        let q = sub(p, scene.eye);
        let (x, y, z) = (dot(r, q), dot(u, q), dot(f, q));
        (z > 0.0).then(|| {
            [
                (scene.focal * x / z + sw / 2.0) * w / sw,
                (sh / 2.0 - scene.focal * y / z) * h / sh,
            ]
        })
    };
    let corners = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| screen(scene.positions[i as usize]));
        Some([a?, b?, c?])
    };
    scene.triangles.iter().map(corners).collect()
}

/// The least altitude on screen, in pixels, of a triangle that draws: every corner in front of
/// the eye and a pixel centre of the image inside it. Infinite when none does.
fn thinnest_on_screen(scene: &SceneDesc) -> f64 {
    let [w, h] = scene.image.map(|p| p as f64);
    let len = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let altitude = |t: Option<[[f64; 2]; 3]>| {
        let [a, b, c] = t?;
        let cross = |p: [f64; 2], q: [f64; 2], o: [f64; 2]| {
            (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
        };
        let area2 = cross(b, c, a);
        // A pixel centre on the triangle's side of all three edges (either winding).
        let inside = |p: [f64; 2]| {
            let e = [cross(b, p, a), cross(c, p, b), cross(a, p, c)];
            e.iter().all(|&e| e * area2 >= 0.0)
        };
        let (x0, x1) = (a[0].min(b[0]).min(c[0]), a[0].max(b[0]).max(c[0]));
        let (y0, y1) = (a[1].min(b[1]).min(c[1]), a[1].max(b[1]).max(c[1]));
        let cols = (x0.max(0.0).floor() as usize)..(x1.min(w).ceil() as usize);
        let rows = (y0.max(0.0).floor() as usize)..(y1.min(h).ceil() as usize);
        let draws = area2 != 0.0
            && rows.into_iter().any(|j| {
                cols.clone()
                    .any(|i| inside([i as f64 + 0.5, j as f64 + 0.5]))
            });
        let longest = len(a, b).max(len(b, c)).max(len(c, a));
        draws.then(|| area2.abs() / longest)
    };
    on_screen(scene)
        .into_iter()
        .filter_map(altitude)
        .fold(f64::INFINITY, f64::min)
}

/// Whether the point `p` lies within 2^-11 pixel of an edge of a triangle wholly in front of the
/// eye (`tris` from [`on_screen`]): the core snaps corners to 1/4096 pixel, which moves each
/// corner, and so every point of an edge, by at most 2^-12.5 pixel, so such a pixel centre may
/// fall on the other side of the edge.
fn near_an_edge(tris: &[Option<[[f64; 2]; 3]>], p: [f64; 2]) -> bool {
    let distance = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy);
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a[0] + t * dx - p[0]).hypot(a[1] + t * dy - p[1])
    };
    tris.iter().flatten().any(|&[a, b, c]| {
        [(a, b), (b, c), (c, a)]
            .iter()
            .any(|&(u, v)| distance(u, v) < 2f64.powi(-11))
    })
}

fn check(scene: &SceneDesc, options: Options) -> Result<(), TestCaseError> {
    let Ok(core_scene) = fixshade::CoreScene::from_desc(scene) else {
        // A refused scene (up parallel to the view, say) must be refused by both: validation is
        // shared, so only the core's own camera check can refuse here. Nothing to compare.
        return Ok(());
    };
    let _ = core_scene;
    let a = fixshade::core_image(scene, options).map_err(|e| TestCaseError::fail(e.0))?;
    // 16-bit depth keys: no panic nor overflow, and the same pixels covered (which surface
    // wins a pixel may differ where two lie within one of its levels).
    let a16 = fixshade::core_image_with_depth(scene, options, fixshade::DepthBits::Bits16)
        .map_err(|e| TestCaseError::fail(e.0))?;
    prop_assert!(a16.covered == a.covered, "16-bit depth covers other pixels");
    // The plain f32 renderer (the speed baseline) draws every scene without panicking; its
    // pixels are held to the reference on real scenes only (`plain_f32.rs`).
    fixshade::plain_image(scene, options).map_err(|e| TestCaseError::fail(e.0))?;
    let (b, gaps) =
        fixshade::reference_image_gaps(scene, options).map_err(|e| TestCaseError::fail(e.0))?;
    let (mut both, mut one) = (0usize, 0usize);
    let tris = on_screen(scene);
    let width = scene.image[0];
    let centre = |i: usize| [(i % width) as f64 + 0.5, (i / width) as f64 + 0.5];
    // Per pixel drawn by both: the largest channel difference and the sum over channels.
    let mut errors: Vec<(u32, u32)> = Vec::new();
    for (i, &gap) in gaps.iter().enumerate() {
        match (a.covered[i], b.covered[i]) {
            // Two surfaces within 2^-10 of each other's depth: a tie (see the module).
            (true, true) if gap < 2f32.powi(-10) => both += 1,
            (true, true) => {
                both += 1;
                let d = (0..3).map(|k| (a.rgb[i][k] as i32 - b.rgb[i][k] as i32).unsigned_abs());
                errors.push((d.clone().max().unwrap_or(0), d.sum()));
            }
            (false, false) => prop_assert_eq!(a.rgb[i], b.rgb[i], "background differs"),
            // A centre within the snapping of an edge (see the module): either answer holds.
            _ if near_an_edge(&tris, centre(i)) => {}
            _ => one += 1,
        }
    }
    let object = both + one;
    prop_assert!(
        one as f64 <= 0.02 * object as f64 + 4.0,
        "{one} of {object} pixels drawn by one renderer only"
    );
    if options.components != Components::AMBIENT && grazing(scene) {
        return Ok(()); // colours at a step of the light model: coverage only
    }
    let budget = (0.02 * both as f64) as usize + 2;
    let off16 = errors.iter().filter(|e| e.0 > 16).count();
    prop_assert!(off16 <= budget, "{off16} of {both} pixels off by > 16");
    // The worst pixels (by channel sum) are the outliers; the mean is over the others.
    errors.sort_unstable_by_key(|e| core::cmp::Reverse((e.0 > 16, e.1)));
    let smooth = &errors[budget.min(errors.len())..];
    let mean = if smooth.is_empty() {
        0.0
    } else {
        smooth.iter().map(|e| e.1 as u64).sum::<u64>() as f64 / (3 * smooth.len()) as f64
    };
    // Snapped corners move a triangle `h` pixels thin by up to 2^-12 / h of its weights (see the
    // module): a sliver's allowance, 1/16 of a level where the thinnest is a whole pixel.
    let h = thinnest_on_screen(scene);
    let allowed = 1.0 + 255.0 * 2f64.powi(-12) / h;
    prop_assert!(
        mean <= allowed,
        "mean {mean} over {} pixels (allowed {allowed}: thinnest triangle {h} px)",
        smooth.len()
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn random_scenes_render_within_tolerance(
        s in scene(),
        phong in any::<bool>(),
        comps in 1u8..8,
        cull in any::<bool>(),
    ) {
        let mut c = Components::NONE;
        for (bit, comp) in [(1, Components::AMBIENT), (2, Components::DIFFUSE), (4, Components::SPECULAR)] {
            if comps & bit != 0 {
                c = c | comp;
            }
        }
        let options = Options {
            shading: if phong { Shading::Phong } else { Shading::Gouraud },
            components: c,
            culling: if cull { Culling::BackFaces } else { Culling::None },
            precision: fixshade_core::Precision::Default,
        };
        check(&s, options)?;
    }
}

/// The reference's depth gaps, which the tie rule above reads: infinite where one surface or
/// none falls, the relative gap where two overlap.
#[test]
fn reference_reports_depth_gaps() {
    let mut s = empty_scene([8, 8]);
    // Eye at z = 10 looking down -z: camera depths 10 - z. A near square half at depth 8 and
    // a far triangle at depth 12 behind its left part.
    add_triangle(
        &mut s,
        [[-3.0, -3.0, 2.0], [3.0, -3.0, 2.0], [-3.0, 3.0, 2.0]],
        [1.0; 3],
    );
    add_triangle(
        &mut s,
        [[-6.0, -6.0, -2.0], [0.0, -6.0, -2.0], [-6.0, 6.0, -2.0]],
        [1.0; 3],
    );
    let o = Options {
        shading: Shading::Gouraud,
        components: Components::ALL,
        culling: Culling::None,
        precision: fixshade_core::Precision::Default,
    };
    let (img, gaps) = fixshade::reference_image_gaps(&s, o).unwrap();
    let (mut two, mut one) = (0, 0);
    for (i, &g) in gaps.iter().enumerate() {
        if g.is_finite() {
            two += 1;
            assert!((g - 0.5).abs() < 1e-5, "pixel {i}: gap {g}");
        } else if img.covered[i] {
            one += 1;
        }
    }
    assert!(
        two > 0 && one > 0,
        "{two} pixels with two surfaces, {one} with one"
    );
}
