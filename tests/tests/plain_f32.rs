//! The plain f32 renderer (`fixshade::plain`, the speed baseline of `fixshade bench --plain`)
//! renders by the same contract: within the project's tolerances of the reference on the
//! course scene (both shaders, every light component, with and without culling), the built-in
//! scene and the near-plane floor (its clipped triangles), so that the time it is compared by
//! is the time of the same image.

use fixshade::compare::compare;
use fixshade::{plain_image, reference_image, SceneDesc};
use fixshade_core::{Components, Culling, Options};
use fixshade_tests::{course_scene, near_plane_floor, opts, COMPONENT_SETS, SHADERS};

fn assert_plain_within(label: &str, scene: &SceneDesc, o: Options) {
    let plain = plain_image(scene, o).unwrap();
    let reference = reference_image(scene, o).unwrap();
    let s = compare(&plain, &reference);
    println!("{label}: {s:?}");
    assert!(s.object_pixels > 0, "{label}: nothing drawn");
    assert!(s.within_tolerance(), "{label}: out of tolerance: {s:?}");
}

#[test]
fn plain_renderer_renders_the_course_scene_within_tolerance() {
    let Some(scene) = course_scene() else {
        return;
    };
    for shading in SHADERS {
        for (name, components) in COMPONENT_SETS {
            let o = opts(shading, components);
            assert_plain_within(&format!("h3 {shading:?} {name}"), &scene, o);
        }
        let culled = Options {
            culling: Culling::BackFaces,
            ..opts(shading, Components::ALL)
        };
        assert_plain_within(&format!("h3 {shading:?} culled"), &scene, culled);
    }
}

#[test]
fn plain_renderer_renders_the_built_in_scene_and_clipped_triangles_within_tolerance() {
    let built_in = fixshade::load::default_scene().unwrap();
    for shading in SHADERS {
        let o = opts(shading, Components::ALL);
        assert_plain_within(&format!("built-in {shading:?}"), &built_in, o);
        assert_plain_within(&format!("floor {shading:?}"), &near_plane_floor(), o);
    }
}
