//! Hard numerical cases, each with its expected outcome: an image within tolerance of the f32
//! reference (and where it can be stated, the exact pixels), or a clear error.

use fixshade::{
    core_image, core_image_with_depth, reference_image, DepthBits, LightDesc, SceneDesc,
};
use fixshade_core::{Components, Shading};
use fixshade_tests::*;

/// Both shaders within tolerance of the reference.
fn both_within(label: &str, scene: &SceneDesc) {
    for shading in SHADERS {
        assert_within_tolerance(label, scene, opts(shading, Components::ALL));
    }
}

fn covered(scene: &SceneDesc) -> usize {
    core_image(scene, opts(Shading::Phong, Components::ALL))
        .unwrap()
        .covered
        .iter()
        .filter(|&&c| c)
        .count()
}

/// 16 x 16 pixels; the plane z = 0 maps x in [-0.5, 0.5] onto the columns exactly:
/// px = (x + 0.5) * 16, py = (0.5 - y) * 16.
fn pixel_grid_scene() -> SceneDesc {
    let mut s = empty_scene([16, 16]);
    s.eye = [0.0, 0.0, 1.0];
    s
}

fn px(i: f64) -> f64 {
    i / 16.0 - 0.5
}
fn py(j: f64) -> f64 {
    0.5 - j / 16.0
}

#[test]
fn vertices_on_pixel_centres_and_pixel_edges() {
    // Corners on pixel centres (x.5): a 6 x 4 square of centres (2.5..8.5, 3.5..7.5) covers
    // columns 2..8 and rows 3..7 (top-left rule: the right and bottom edges are left out).
    let mut s = pixel_grid_scene();
    let q = |i: f64, j: f64| [px(i), py(j), 0.0];
    add_quad(
        &mut s,
        [q(2.5, 3.5), q(8.5, 3.5), q(8.5, 7.5), q(2.5, 7.5)],
        [0.7; 3],
    );
    assert_eq!(covered(&s), 6 * 4);
    both_within("on centres", &s);
    // Corners on pixel edges (integers): a 5 x 3 square covers exactly 15 pixels.
    let mut s = pixel_grid_scene();
    add_quad(
        &mut s,
        [q(10.0, 1.0), q(15.0, 1.0), q(15.0, 4.0), q(10.0, 4.0)],
        [0.7; 3],
    );
    assert_eq!(covered(&s), 15);
    both_within("on edges", &s);
}

#[test]
fn triangles_crossing_the_near_plane_are_clipped() {
    let s = near_plane_floor();
    // The floor fills the lower part of the image: rows below the horizon are all covered.
    let img = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap();
    let last_row = &img.covered[95 * 128..96 * 128];
    assert!(last_row.iter().all(|&c| c), "bottom row not covered");
    both_within("near-plane floor", &s);
}

/// Triangles in front of the eye whose far corners lie 5 10^5 times deeper than their near
/// ones, none reaching the near plane: a floor of two long triangles from just below the eye to
/// far away, coloured from corner to corner, and a wall along it. Their attribute planes are
/// drawn in chunks (see `raster::chunk`), which keep the far pixels as exact as the near ones:
/// at most 2 levels off. (From whole-unit planes alone, anchored at a near corner, Phong was
/// measured 10 levels off at most, mean 0.146; with the chunks 1 level, mean 0.0125.)
#[test]
fn deep_triangles_in_front_of_the_eye() {
    let mut s = empty_scene([128, 96]);
    s.eye = [0.0, 0.05, 0.0];
    s.lookat = [0.0, 0.0, -1.0];
    s.sensor = [1.0, 0.75];
    s.focal = 0.5;
    s.lights[0].position = [0.5, 2.0, -3.0];
    s.ks = 0.5;
    s.n = 8.0;
    let (near, far) = (-2e-4, -100.0);
    let floor = [
        [-0.2, 0.0, near],
        [0.2, 0.0, near],
        [60.0, 0.0, far],
        [-60.0, 0.0, far],
    ];
    let colors = [
        [0.9, 0.2, 0.1],
        [0.1, 0.9, 0.2],
        [0.2, 0.1, 0.9],
        [0.9, 0.9, 0.1],
    ];
    for tri in [[0, 1, 2], [0, 2, 3]] {
        let base = s.positions.len() as u32;
        for k in tri {
            s.positions.push(floor[k]);
            s.colors.push(colors[k]);
        }
        s.triangles.push([base, base + 1, base + 2]);
    }
    add_quad(
        &mut s,
        [
            [0.03, 0.0, near],
            [0.03, 0.2, near],
            [0.03, 0.2, far],
            [0.03, 0.0, far],
        ],
        [0.6, 0.7, 0.8],
    );
    assert!(covered(&s) > 128 * 40);
    both_within("deep triangles", &s);
    for shading in SHADERS {
        let e = figures("deep triangles", &s, opts(shading, Components::ALL));
        assert!(e.max <= 2 && e.mean <= 0.05, "{shading:?}: {e:?}");
    }
}

#[test]
fn triangles_wholly_behind_the_camera_draw_nothing() {
    let mut s = empty_scene([32, 32]);
    add_triangle(
        &mut s,
        [[-5.0, -5.0, 20.0], [5.0, -5.0, 20.0], [0.0, 5.0, 20.0]],
        [1.0; 3],
    );
    add_triangle(
        &mut s,
        [[-5.0, -5.0, 10.5], [5.0, -5.0, 10.5], [0.0, 5.0, 10.5]],
        [1.0; 3],
    );
    assert_eq!(covered(&s), 0);
    let r = reference_image(&s, opts(Shading::Phong, Components::ALL)).unwrap();
    assert!(r.covered.iter().all(|&c| !c));
}

#[test]
fn camera_inside_the_mesh() {
    let mut s = empty_scene([96, 72]);
    add_sphere(&mut s, [0.0, 0.0, 0.0], 3.0, [0.8, 0.6, 0.5]);
    s.eye = [0.5, 0.3, 0.2];
    s.lookat = [0.0, -1.0, -2.0];
    s.sensor = [2.0, 1.5];
    s.lights[0].position = [0.0, 1.0, 0.0];
    assert_eq!(covered(&s), 96 * 72);
    both_within("inside sphere", &s);
}

#[test]
fn triangle_far_larger_than_the_screen() {
    let mut s = empty_scene([64, 64]);
    add_triangle(
        &mut s,
        [[-1e6, -1e6, 0.0], [1e6, -1e6, 0.0], [0.0, 1e6, -3.0]],
        [0.6, 0.7, 0.8],
    );
    // and a small object in front of it, at the scale of the camera
    add_sphere(&mut s, [0.5, 0.0, 2.0], 1.0, [0.9, 0.5, 0.3]);
    assert_eq!(covered(&s), 64 * 64);
    both_within("1e6 triangle", &s);
}

/// A ground plane 10^6 units across under the camera, crossing the near plane, with a sphere
/// on it: the plane's corners are 10^7 times the near plane's distance from the eye. (The f32
/// reference, clipping in f32, put the plane's corners on the near plane far off and left
/// cracks across the image, a column at its right edge and the plane's diagonal.)
#[test]
fn ground_plane_far_larger_than_the_screen_crossing_the_near_plane() {
    let mut s = empty_scene([256, 192]);
    add_sphere(&mut s, [0.0, 0.0, 0.0], 1.0, [0.9, 0.5, 0.3]);
    let (r, y) = (1e6, -1.0);
    add_quad(
        &mut s,
        [[-r, y, -r], [-r, y, r], [r, y, r], [r, y, -r]],
        [0.6, 0.7, 0.8],
    );
    s.eye = [0.3, 1.5, 6.0];
    s.sensor = [1.0, 0.75];
    both_within("ground plane of 1e6 under the camera", &s);
}

/// The widest image with a triangle clipped at the guard band on both sides (the image is 80
/// units wide at the triangle, the guard band 320, the triangle 800), coloured from corner to
/// corner: its fan's corners lie 2^14 pixels from the image's centre, so its spans start up
/// to 12 288 columns from their fan triangle's origin (`Planes::at` takes the difference as
/// `i16`, which holds the 20 480 that any image and guard band allow).
#[test]
fn widest_image_with_a_triangle_across_the_guard_band() {
    let mut s = empty_scene([8192, 4]);
    s.sensor = [8.0, 4.0 / 1024.0];
    add_triangle(
        &mut s,
        [[-400.0, -1.0, 0.0], [400.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
        [0.5; 3],
    );
    s.colors = vec![[0.9, 0.1, 0.1], [0.1, 0.1, 0.9], [0.1, 0.9, 0.1]];
    assert_eq!(covered(&s), 8192 * 4);
    both_within("8192x4 guard band", &s);
}

/// Two squares 8 units wide facing an eye `dist` units away on +z, whose 48 x 48 view is 12
/// units wide there (focal length `dist`, sensor 12): the far one blue at z = 0, the near one
/// red `gap` nearer, drawn near first or far first.
fn close_squares(dist: f64, gap: f64, near_first: bool) -> SceneDesc {
    let mut s = empty_scene([48, 48]);
    s.eye = [0.0, 0.0, dist];
    s.focal = dist;
    s.sensor = [12.0, 12.0];
    s.lights[0].position = [0.0, 0.0, 2.0 * dist];
    let sq = |z: f64| {
        [
            [-4.0, -4.0, z],
            [4.0, -4.0, z],
            [4.0, 4.0, z],
            [-4.0, 4.0, z],
        ]
    };
    let (far, near) = ((sq(0.0), [0.0, 0.0, 1.0]), (sq(gap), [1.0, 0.0, 0.0]));
    let order = if near_first { [near, far] } else { [far, near] };
    for (q, c) in order {
        add_quad(&mut s, q, c);
    }
    s
}

/// Every drawn pixel of `img` is the near (red) square's.
fn assert_near_wins(img: &fixshade::RefImage, label: &str) {
    for (p, &c) in img.rgb.iter().zip(&img.covered) {
        if c {
            assert!(
                p[0] > 200 && p[2] < 20,
                "{label}: far surface showed through: {p:?}"
            );
        }
    }
}

#[test]
fn parallel_surfaces_close_together_far_from_the_camera() {
    // Two squares 1e-3 apart at a distance of 1000 (relative separation 1e-6): the nearer one
    // wins at every pixel, whichever is drawn first.
    for near_first in [false, true] {
        let s = close_squares(1000.0, 0.001, near_first);
        // Either depth format: 16-bit keys spread over the scene's own depth range (1e-3 here).
        for bits in [DepthBits::Bits32, DepthBits::Bits16] {
            let img =
                core_image_with_depth(&s, opts(Shading::Gouraud, Components::ALL), bits).unwrap();
            assert_near_wins(&img, &format!("{bits:?}"));
        }
        both_within("close surfaces", &s);
    }
}

/// 16-bit depth keys cut the scene's depth range (in 1/z) into at least 32 768 levels: with the
/// scene reaching from 1 to 1000 units away, two squares 0.02 apart at 20 units (5e-5 in 1/z,
/// 1.6 to 3.3 levels) still resolve in either drawing order, and the image matches the 32-bit
/// one.
#[test]
fn sixteen_bit_depth_resolves_surfaces_a_few_levels_apart() {
    for near_first in [false, true] {
        let mut s = close_squares(20.0, 0.02, near_first);
        // Far off-screen geometry stretches the depth range to [1, 1000].
        add_triangle(
            &mut s,
            [
                [500.0, 0.0, -980.0],
                [501.0, 0.0, -980.0],
                [500.0, 1.0, -980.0],
            ],
            [1.0; 3],
        );
        add_triangle(
            &mut s,
            [[0.0, 30.0, 19.0], [1.0, 30.0, 19.0], [0.0, 31.0, 19.0]],
            [1.0; 3],
        );
        let o = opts(Shading::Gouraud, Components::ALL);
        let img = core_image_with_depth(&s, o, DepthBits::Bits16).unwrap();
        assert!(img.covered.iter().any(|&c| c));
        assert_near_wins(&img, "16-bit depth");
        let wide = core_image(&s, o).unwrap();
        assert!(img.rgb == wide.rgb, "16-bit depth differs from 32-bit");
    }
}

#[test]
fn light_at_a_vertex_and_light_very_far_away() {
    let mut s = empty_scene([64, 64]);
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.0, [0.8, 0.8, 0.8]);
    // Exactly at a vertex of the sphere (a vertex on the equator facing the camera side).
    let v = s.positions[8 * 24 + 6];
    s.lights = vec![LightDesc {
        position: v,
        intensity: [1.0; 3],
    }];
    both_within("light at vertex", &s);
    // Beyond 1e38 a light leaves f32's range, and at 1e300 its grid coordinates overflow f64
    // before they are moved to the grid's edge (both renderers had lit nothing right).
    for far in [1e9, 1e15, 1e30, 1e39, 1e300, f64::MAX] {
        s.lights = vec![LightDesc {
            position: [far, -far, far],
            intensity: [1.0; 3],
        }];
        both_within(&format!("light at {far:e}"), &s);
    }
}

#[test]
fn normals_that_cancel_to_zero_get_ambient_only() {
    // A triangle and its mirror image (same corners, opposite winding): every vertex normal is
    // zero, so only ambient light remains: 0.1 * 0.2 = 0.02 -> 5.
    let mut s = empty_scene([32, 32]);
    let t = [[-3.0, -3.0, 0.0], [3.0, -3.0, 0.0], [0.0, 3.0, 0.0]];
    add_triangle(&mut s, t, [1.0; 3]);
    add_triangle(&mut s, [t[0], t[2], t[1]], [1.0; 3]);
    s.triangles[1] = [0, 2, 1];
    s.positions.truncate(3);
    s.colors.truncate(3);
    for shading in SHADERS {
        let img = core_image(&s, opts(shading, Components::ALL)).unwrap();
        let lit: Vec<_> = img
            .rgb
            .iter()
            .zip(&img.covered)
            .filter(|(_, &c)| c)
            .map(|(p, _)| *p)
            .collect();
        assert!(!lit.is_empty());
        assert!(
            lit.iter().all(|p| *p == [5, 5, 5]),
            "{shading:?}: {:?}",
            &lit[..4]
        );
        assert_within_tolerance("cancelling normals", &s, opts(shading, Components::ALL));
    }
}

/// Whole exponents 0, 1 and 200, and fractional ones from 0.1 to 200.5 (the whole part by
/// repeated squaring, the fraction from a logarithm and a power of two).
#[test]
fn phong_exponents_whole_and_fractional() {
    let mut s = empty_scene([96, 96]);
    // (Colours chosen so that no flat 255 C lands on a half level: 0.7 * 255 = 178.5 would.)
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.5, [0.71, 0.69, 0.9]);
    s.lights[0].position = [2.0, 3.0, 8.0];
    for n in [0.0, 0.1, 0.5, 1.0, 2.5, 24.75, 200.0, 200.5] {
        s.n = n;
        for shading in SHADERS {
            assert_within_tolerance(&format!("n = {n}"), &s, opts(shading, Components::SPECULAR));
            assert_within_tolerance(&format!("n = {n}"), &s, opts(shading, Components::ALL));
        }
    }
}

#[test]
fn intensities_and_colours_above_one_saturate() {
    let mut s = empty_scene([48, 48]);
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.5, [3.0, 0.2, 15.0]);
    s.lights[0].intensity = [40.0, 0.5, 1000.0];
    s.ambient = [100.0; 3];
    s.ka = 0.001; // 0.1: no saturation from ambient alone
    both_within("bright", &s);
    let img = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap();
    // Blue saturates everywhere lit, never wraps to dark.
    for (p, &c) in img.rgb.iter().zip(&img.covered) {
        if c {
            assert!(p[2] >= 25, "{p:?}");
        }
    }
    assert!(img.rgb.iter().any(|p| p[2] == 255));
}

#[test]
fn one_by_one_image_and_very_wide_images() {
    let mut s = empty_scene([1, 1]);
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.0, [0.5; 3]);
    assert_eq!(covered(&s), 1);
    // One pixel: a mean is one pixel's error, so ask for what the f32 reference itself gets
    // against an exact evaluation: at most one level.
    for shading in SHADERS {
        let st = figures("1x1", &s, opts(shading, Components::ALL));
        assert!(st.max <= 1 && st.object_pixels == 1, "{st:?}");
    }
    let mut s = empty_scene([1024, 8]);
    s.sensor = [8.0, 0.0625];
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.0, [0.5; 3]);
    add_sphere(&mut s, [-20.0, 0.0, -30.0], 6.0, [0.3, 0.9, 0.3]);
    both_within("1024x8", &s);
    let mut s = empty_scene([8, 700]);
    s.sensor = [0.05, 4.375];
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.0, [0.5; 3]);
    both_within("8x700", &s);
}

/// Narrow fields of view, whose projection scales give up fraction bits to stay in 32 bits:
/// the course's lens (focal 70 on a 15-unit sensor) across 8192 columns (38 229 pixels per unit
/// of x/z), a telephoto view of two spheres from 3000 units (0.15 degrees across 256 pixels,
/// 98 000 pixels per unit), and one that also clips a triangle 1e4 units wide at the guard
/// band. The narrowest lens accepted is 2^19 pixels per unit; beyond, the lens is refused.
#[test]
fn narrow_fields_of_view() {
    let mut s = empty_scene([8192, 8]);
    (s.focal, s.sensor) = (70.0, [15.0, 15.0 / 1024.0]);
    s.eye = [0.0, 0.0, 40.0];
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.0, [0.5; 3]);
    both_within("course lens, 8192 columns", &s);
    let mut s = empty_scene([256, 256]);
    (s.eye, s.focal, s.sensor) = ([0.0, 1.0, 3000.0], 7656.0, [20.0, 20.0]);
    s.lights[0].position = [3.0, 5.0, 10.0];
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.0, [0.8, 0.6, 0.3]);
    add_sphere(&mut s, [1.5, 1.5, -3.0], 1.5, [0.3, 0.6, 0.9]);
    assert!(covered(&s) > 15_000, "{}", covered(&s));
    both_within("telephoto", &s);
    add_triangle(
        &mut s,
        [[-5e3, -1.5, -6.0], [5e3, -1.5, -6.0], [0.0, 1e3, -6.0]],
        [0.9, 0.9, 0.9],
    );
    both_within("telephoto, a triangle across the guard band", &s);
    s.focal = 7656.0 * 2.0 * 524_288.0 / 98_000.0; // twice the narrowest accepted
    let e = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap_err();
    assert!(e.0.contains("524288"), "{e}");
}

#[test]
fn empty_mesh_renders_the_background() {
    let mut s = empty_scene([20, 10]);
    s.background = [0.2, 0.4, 0.6];
    let img = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap();
    assert!(img.rgb.iter().all(|p| *p == [51, 102, 153]));
    assert!(img.covered.iter().all(|c| !c));
}

#[test]
fn up_nearly_parallel_is_valid_exactly_parallel_is_an_error() {
    let mut s = empty_scene([32, 32]);
    add_sphere(&mut s, [0.0, 0.0, 0.0], 2.0, [0.5; 3]);
    s.up = [1e-4, 0.0, 1.0]; // 0.006 degrees from the view axis
    both_within("up nearly parallel", &s);
    s.up = [0.0, 0.0, -3.0];
    let e = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap_err();
    assert!(e.0.contains("parallel"), "{e}");
    s.up = [0.0, 1.0, 0.0];
    s.lookat = s.eye;
    let e = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap_err();
    assert!(e.0.contains("coincide"), "{e}");
}

/// `up` near an oblique view axis: the image is turned about the axis by `up`'s part across
/// it, a small difference of large numbers. A checkerboard of quads fills the view, so a small
/// turn moves every edge. Within tolerance down to 1e-11 radians apart; at 1e-13, an error
/// (within 2^-40 the part across is rounding noise). The reference, taking `up - (up.f) f` in
/// f32, was 28 levels off on average at 1e-5; the core, from `up` rounded to 31 bits, 0.99 at
/// 1e-6 and 12 at 1e-7.
#[test]
fn up_nearly_parallel_to_an_oblique_view_axis() {
    let mut s = empty_scene([128, 128]);
    s.eye = [3.7, 5.1, 9.3];
    s.lookat = [0.2, -0.4, 0.1];
    for i in -6..6 {
        for j in -6..6 {
            let (x, y) = (i as f64 * 0.5, j as f64 * 0.5);
            let c = if (i + j) % 2 == 0 {
                [0.9, 0.2, 0.1]
            } else {
                [0.1, 0.3, 0.9]
            };
            let q = [
                [x, y, 0.0],
                [x + 0.5, y, 0.0],
                [x + 0.5, y + 0.5, 0.0],
                [x, y + 0.5, 0.0],
            ];
            add_quad(&mut s, q, c);
        }
    }
    let f: Vec<f64> = (0..3).map(|k| s.lookat[k] - s.eye[k]).collect();
    let across = [f[1], -f[0], 0.0]; // perpendicular to f, shorter
    for angle in [1e-5, 1e-6, 1e-7, 1e-8, 1e-11, 1e-13] {
        s.up = [0, 1, 2].map(|k| -f[k] + angle * across[k]);
        let label = format!("up {angle:e} radians from an oblique view axis");
        if angle > 1e-12 {
            both_within(&label, &s);
        } else {
            let e = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap_err();
            assert!(e.0.contains("parallel"), "{label}: {e}");
        }
    }
}

/// A mesh far from the scene's origin renders as it does at the origin: both renderers take
/// points from the drawn mesh's centre (at 10^6 units away the core had kept 8 bits of a unit
/// and f32 steps by 0.06; both were 1.6 levels off on average, then thousands of pixels by
/// more than 16). A vertex no triangle uses, however far, changes no pixel.
#[test]
fn mesh_far_from_the_origin() {
    let mut s = empty_scene([96, 96]);
    add_sphere(&mut s, [0.3, -0.2, 0.5], 2.0, [0.8, 0.6, 0.5]);
    add_quad(
        &mut s,
        [
            [-4.0, -4.0, -2.0],
            [4.0, -4.0, -2.0],
            [4.0, 4.0, -2.0],
            [-4.0, 4.0, -2.0],
        ],
        [0.3, 0.5, 0.9],
    );
    s.eye = [1.0, 2.0, 9.0];
    s.sensor = [0.8, 0.8];
    let at_origin = core_image(&s, opts(Shading::Phong, Components::ALL)).unwrap();
    for offset in [[1e6, -2e5, 3e5], [0.0, -3e9, 1e12]] {
        let mut far = s.clone();
        let moved = |p: [f64; 3]| [0, 1, 2].map(|k| p[k] + offset[k]);
        far.positions.iter_mut().for_each(|p| *p = moved(*p));
        far.eye = moved(s.eye);
        far.lookat = moved(s.lookat);
        far.lights[0].position = moved(s.lights[0].position);
        both_within(&format!("mesh at {offset:?}"), &far);
    }
    let mut unused = s.clone();
    unused.positions.push([1e9, 0.0, 0.0]);
    unused.colors.push([1.0; 3]);
    let img = core_image(&unused, opts(Shading::Phong, Components::ALL)).unwrap();
    assert!(img.rgb == at_origin.rgb, "an unused vertex changed pixels");
    both_within("an unused vertex at 1e9", &unused);
}

/// A triangle a thousandth of a unit across, seen from closer than its size, fills the view:
/// the side planes clip it to a polygon whose diagonal runs through pixel centres (the
/// widened frustum's corners). Both renderers cover every pixel: the reference evaluates each
/// edge from the same end for both of its triangles (found by the random-scene property,
/// where the reference had left the diagonal uncovered).
#[test]
fn clipped_polygon_with_a_diagonal_through_pixel_centres() {
    let mut s = empty_scene([36, 36]);
    s.positions = vec![
        [
            -0.000_322_341_359_574_061_7,
            0.000_989_699_726_018_867_1,
            -0.000_566_223_712_016_797_2,
        ],
        [
            -0.000_898_136_976_389_305,
            -0.000_168_756_255_778_984_8,
            5.772_738_978_979_409e-5,
        ],
        [
            0.000_843_718_123_336_401_2,
            4.172_813_589_518_545e-5,
            0.000_898_947_679_682_165_9,
        ],
    ];
    s.colors = vec![[0.5; 3]; 3];
    s.triangles = vec![[0, 1, 2]];
    s.eye = [
        -0.002_835_106_413_430_483,
        0.002_682_576_678_009_552_5,
        0.001_135_233_181_639_487_8,
    ];
    s.lookat = [
        -0.000_176_079_021_166_057_75,
        -0.000_179_734_404_950_978_94,
        -9.438_390_455_657_63e-5,
    ];
    s.up = [
        -0.551_480_243_883_776_8,
        -0.946_368_362_910_459_1,
        0.337_258_938_915_489_75,
    ];
    s.focal = 2.855_131_452_310_142_8;
    s.sensor = [0.290_110_539_802_589_83, 0.257_483_725_709_007_5];
    let o = opts(Shading::Gouraud, Components::ALL);
    let core = core_image(&s, o).unwrap();
    let reference = reference_image(&s, o).unwrap();
    assert!(
        core.covered.iter().all(|&c| c),
        "the core leaves a pixel uncovered"
    );
    assert!(
        reference.covered.iter().all(|&c| c),
        "the reference leaves a pixel uncovered"
    );
    both_within("view-filling triangle", &s);
}
