//! The baked drawing order (`CoreScene::order_front_to_back`): a permutation of the triangles,
//! front to back by nearest corner (exact for triangles 32 or more places apart, as the core's
//! order), and drawn in mesh order it gives the pixels of the sorted frame on the original mesh.

use fixshade_core::{Frame, ProjectedVertex, Rgb565};
use fixshade_tests::*;

fn check(desc: &fixshade::SceneDesc) {
    let original = fixshade::CoreScene::from_desc(desc).unwrap();
    let mut ordered = original.clone();
    ordered.order_front_to_back().unwrap();

    let (mut a, mut b) = (original.triangles.clone(), ordered.triangles.clone());
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b, "the order is a permutation of the triangles");

    let (w, h) = (original.width, original.height);
    // Nearest corner's camera depth of each triangle in the new order.
    let z = |i: u32| ordered.camera.to_camera(ordered.positions[i as usize])[2];
    let near: Vec<i32> = ordered
        .triangles
        .iter()
        .map(|t| t.iter().map(|&i| z(i)).min().unwrap())
        .collect();
    let mut front = i32::MIN;
    for i in 32..near.len() {
        front = front.max(near[i - 32]);
        assert!(
            front <= near[i],
            "triangle {i} is nearer than one 32 places before it"
        );
    }

    for shading in SHADERS {
        let o = opts(shading, fixshade_core::Components::ALL);
        let image = |scene: &fixshade::CoreScene, sorted: bool| {
            let s = scene.scene().unwrap();
            let mut scratch = vec![ProjectedVertex::default(); scene.positions.len()];
            let mut order = vec![0u64; scene.triangles.len()];
            let frame = if sorted {
                Frame::new_sorted(&s, o, w, h, &mut scratch, &mut order).unwrap()
            } else {
                Frame::new(&s, o, w, h, &mut scratch).unwrap()
            };
            let mut colors = vec![Rgb565::new(0, 0, 0); w * h];
            let mut depth = vec![0u32; w * h];
            frame.render(&mut colors, &mut depth).unwrap();
            colors
        };
        assert!(
            image(&ordered, false) == image(&original, true),
            "{shading:?}: the baked order in mesh order differs from the sorted frame"
        );
    }
}

#[test]
fn baked_order_is_front_to_back_and_keeps_the_pixels() {
    check(&fixshade::load::default_scene().unwrap());
    if let Some(course) = course_scene() {
        check(&course);
    }
}
