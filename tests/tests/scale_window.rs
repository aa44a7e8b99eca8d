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

/// Far beyond the window: the built-in scene at 1e-30 and 1e30 of its size. Squared edges there
/// leave f32's range (1e60 overflows it, 1e-60 vanishes), so the reference renders points
/// scaled by a power of two; both renderers must still give the image of scale 1.
#[test]
fn scales_of_1e_minus30_and_1e30_render_the_same_image() {
    let mut scene = fixshade::load::default_scene().unwrap();
    scene.image = [128, 128];
    for s in [1e-30, 1e30] {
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
