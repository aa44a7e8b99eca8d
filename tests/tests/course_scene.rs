//! The course scene (`../shared/scenes/h3.npz`): both shaders, each light component alone and
//! all together, core against the f32 reference, within the project's tolerances.

use fixshade_tests::*;

#[test]
fn course_scene_within_tolerance_for_every_shader_and_component() {
    let Some(scene) = course_scene() else { return };
    for shading in SHADERS {
        for (name, components) in COMPONENT_SETS {
            let s =
                assert_within_tolerance(&format!("h3 {name}"), &scene, opts(shading, components));
            // The figures describe the real object: about 84 k pixels at 512 x 512.
            assert!((80_000..90_000).contains(&s.object_pixels), "{s:?}");
        }
    }
}

#[test]
fn course_scene_obj_matches_npz_mesh() {
    let (Some(npz), Some(obj)) = (course_scene(), shared_scene("h3.obj")) else {
        return;
    };
    let obj = fixshade::load::load_scene(&obj).expect("h3.obj loads");
    assert_eq!(obj.positions.len(), npz.positions.len());
    assert_eq!(obj.triangles, npz.triangles);
    for (a, b) in obj.positions.iter().zip(&npz.positions) {
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-3, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn every_precision_configuration_renders_the_course_scene_within_tolerance() {
    let Some(scene) = course_scene() else { return };
    for (name, precision) in fixshade::bench::PRECISIONS {
        for shading in SHADERS {
            let o = fixshade_core::Options {
                precision,
                ..opts(shading, fixshade_core::Components::ALL)
            };
            assert_within_tolerance(&format!("h3 precision {name}"), &scene, o);
        }
    }
}

/// A 16-bit depth buffer (the microbit's): the course scene within tolerance for both shaders.
#[test]
fn course_scene_with_sixteen_bit_depth_within_tolerance() {
    let Some(scene) = course_scene() else { return };
    for shading in SHADERS {
        let o = opts(shading, fixshade_core::Components::ALL);
        let core = fixshade::core_image_with_depth(&scene, o, fixshade::DepthBits::Bits16).unwrap();
        let reference = fixshade::reference_image(&scene, o).unwrap();
        let s = fixshade::compare::compare(&core, &reference);
        println!("h3 {shading:?} 16-bit depth: {s:?}");
        assert!(s.within_tolerance(), "{shading:?} 16-bit depth: {s:?}");
        assert!((80_000..90_000).contains(&s.object_pixels), "{s:?}");
    }
}

/// The facet precision: on the course scene pixels take their triangles' directions
/// (so its image differs from the default's), most of the others within a level of the
/// default's; on the square of `data/square.toml`, whose two triangles see the light
/// and the eye across wide angles, every pixel finds its own, exactly as at the default.
#[test]
fn the_facet_precision_takes_small_triangles_directions_and_leaves_large_ones() {
    use fixshade_core::{Components, Options, Precision, Shading};
    let with = |scene: &fixshade::SceneDesc, precision| {
        let o = Options {
            precision,
            ..opts(Shading::Phong, Components::ALL)
        };
        fixshade::core_image(scene, o).unwrap()
    };
    let square = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../data/square.toml");
    let square = fixshade::load::load_scene(&square).unwrap();
    assert_eq!(
        with(&square, Precision::Facet).rgb,
        with(&square, Precision::Default).rgb
    );
    let Some(scene) = course_scene() else { return };
    let (facet, default) = (
        with(&scene, Precision::Facet),
        with(&scene, Precision::Default),
    );
    let s = fixshade::compare::compare(&facet, &default);
    println!("h3 facet against default: {s:?}");
    // About one object pixel in eight moves by a level (measured 0.12 levels a pixel on
    // average), and one more than 16: on the shadow line, where the specular term jumps (see
    // the README's "Precision configurations").
    assert!(s.mean > 0.01 && s.p99 <= 1 && s.off16 <= 2, "{s:?}");
}
