//! The scale window: the course scene scaled uniformly by s (vertices, eye, lookat, lights)
//! renders the same image, within tolerance of the reference, for s from 1e-3 to 1e4.

use fixshade_tests::*;

fn scaled(scene: &fixshade::SceneDesc, s: f64) -> fixshade::SceneDesc {
    let mut d = scene.clone();
    let m = |p: [f64; 3]| p.map(|c| c * s);
    d.positions.iter_mut().for_each(|p| *p = m(*p));
    d.eye = m(d.eye);
    d.lookat = m(d.lookat);
    for l in &mut d.lights {
        l.position = m(l.position);
    }
    d
}

#[test]
fn scale_window_1e_minus3_to_1e4() {
    let Some(scene) = course_scene() else { return };
    let base: Vec<_> = SHADERS
        .iter()
        .map(|&sh| fixshade::core_image(&scene, opts(sh, fixshade_core::Components::ALL)).unwrap())
        .collect();
    for e in -3..=4 {
        let s = 10f64.powi(e);
        let d = scaled(&scene, s);
        for (k, &shading) in SHADERS.iter().enumerate() {
            let o = opts(shading, fixshade_core::Components::ALL);
            assert_within_tolerance(&format!("h3 x1e{e}"), &d, o);
            // And the same image as at scale 1, within the same tolerance.
            let img = fixshade::core_image(&d, o).unwrap();
            let st = fixshade::compare::compare(&img, &base[k]);
            println!(
                "  x1e{e} {shading:?} vs x1: mean {:.4} max {}",
                st.mean, st.max
            );
            assert!(st.within_tolerance(), "x1e{e} differs from x1: {st:?}");
        }
    }
}

/// 16-bit depth keys follow the scene's own depth range, so the scaled course scene renders
/// through a 16-bit depth buffer as it does through a 32-bit one, at every scale.
#[test]
fn scale_window_with_sixteen_bit_depth() {
    let Some(scene) = course_scene() else { return };
    for e in -3..=4 {
        let d = scaled(&scene, 10f64.powi(e));
        for shading in SHADERS {
            let o = opts(shading, fixshade_core::Components::ALL);
            let wide = fixshade::core_image(&d, o).unwrap();
            let narrow =
                fixshade::core_image_with_depth(&d, o, fixshade::DepthBits::Bits16).unwrap();
            let differ = wide
                .rgb
                .iter()
                .zip(&narrow.rgb)
                .filter(|(a, b)| a != b)
                .count();
            println!("  x1e{e} {shading:?}: 16-bit depth differs at {differ} pixels");
            assert!(
                differ == 0 && wide.covered == narrow.covered,
                "x1e{e} {shading:?}: 16-bit depth differs at {differ} pixels"
            );
        }
    }
}

/// Far beyond the window: the built-in scene at 1e-30 and 1e30 of its size, and at the ends of
/// f64's range that the renderers take (1e-289 and 1e300). Squared edges there leave f32's
/// range (1e60 overflows it, 1e-60 vanishes), so the reference renders points scaled by a
/// power of two; both renderers must still give the image of scale 1. Smaller than 2^-960 (the
/// core's grid would need `2^e` beyond f64), a scene is refused by name, as is one whose
/// points lie farther apart than f64 holds.
#[test]
fn scales_far_beyond_the_window_render_the_same_image() {
    let mut scene = fixshade::load::default_scene().unwrap();
    scene.image = [128, 128];
    let e = fixshade::core_image(
        &scaled(&scene, 1e-300),
        opts(SHADERS[0], fixshade_core::Components::ALL),
    );
    assert!(e.unwrap_err().0.contains("too small"));
    let mut apart = scaled(&scene, 1e300);
    apart.eye = [f64::MAX, 0.0, 0.0];
    apart.positions[0] = [-f64::MAX, 0.0, 0.0];
    let e = fixshade::core_image(&apart, opts(SHADERS[0], fixshade_core::Components::ALL));
    assert!(e.unwrap_err().0.contains("too far apart"));
    for s in [1e-30, 1e30, 1e-289, 1e300] {
        let d = scaled(&scene, s);
        for shading in SHADERS {
            let o = opts(shading, fixshade_core::Components::ALL);
            assert_within_tolerance(&format!("default x{s:e}"), &d, o);
            let at_one = fixshade::reference_image(&scene, o).unwrap();
            let at_s = fixshade::reference_image(&d, o).unwrap();
            let st = fixshade::compare::compare(&at_s, &at_one);
            println!(
                "  reference x{s:e} {shading:?} vs x1: mean {:.4} max {}",
                st.mean, st.max
            );
            assert!(st.within_tolerance(), "reference x{s:e} differs: {st:?}");
        }
    }
}
