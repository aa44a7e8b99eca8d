//! The baked scene (`bake::baked_scene`): its triangles are the original ones (each corner's
//! position, normal and colour moved along with the renumbered vertices), front to back by
//! nearest corner (exact for triangles 32 or more places apart, as the core's order); vertices
//! are numbered by first use band by band; and drawn in mesh order it gives the pixels of the
//! sorted frame on the original mesh.

use fixshade_core::{Frame, ProjectedVertex, Rgb565};
use fixshade_tests::*;

fn check(desc: &fixshade::SceneDesc) {
    const BAND: usize = 8;
    let original = fixshade::CoreScene::from_desc(desc).unwrap();
    let ordered = fixshade::bake::baked_scene(desc, BAND).unwrap();

    // Triangles by their corners' data, so that renumbered vertices compare equal.
    let corners = |s: &fixshade::CoreScene| {
        let mut t: Vec<_> = s
            .triangles
            .iter()
            .map(|t| {
                t.map(|k| {
                    (
                        s.positions[k as usize],
                        s.normals[k as usize],
                        s.colors[k as usize],
                    )
                })
            })
            .map(|c| format!("{c:?}"))
            .collect();
        t.sort_unstable();
        t
    };
    assert!(
        corners(&original) == corners(&ordered),
        "not the same triangles"
    );
    let mut used: Vec<u32> = ordered.triangles.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    assert_eq!(
        used.len(),
        ordered.positions.len(),
        "every vertex is used once numbered"
    );

    // In the first band that holds triangles, vertices are numbered 0, 1, 2, ... in the order
    // its triangles use them. Row groups are rows >> shift (groups of up to 254).
    let mut groups = vec![0u8; ordered.positions.len()];
    let s = ordered.scene().unwrap();
    let h = original.height;
    let mut tops = vec![0u8; ordered.triangles.len()];
    fixshade_core::Frame::row_groups(&s, original.width, h, &mut groups, &mut tops).unwrap();
    assert!(!groups.contains(&255), "these scenes need no clipping");
    let shift = fixshade_core::row_group_shift(h);
    let band = (0..h.div_ceil(BAND))
        .map(|b| {
            let (first, last) = ((b * BAND) >> shift, ((b * BAND + BAND).min(h) - 1) >> shift);
            let reach = |t: &&[u32; 3]| {
                let g = t.map(|k| groups[k as usize] as usize);
                *g.iter().max().unwrap() >= first && *g.iter().min().unwrap() <= last
            };
            ordered.triangles.iter().filter(reach).collect::<Vec<_>>()
        })
        .find(|t| !t.is_empty())
        .unwrap();
    let mut next = 0;
    for k in band.iter().flat_map(|t| t.iter()) {
        assert!(*k <= next, "vertex {k} used before {next} is");
        next = next.max(k + 1);
    }
    assert!(next > 3, "the first band uses {next} vertices");

    // Nearest corner's camera depth of each triangle in the new order.
    let w = original.width;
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
