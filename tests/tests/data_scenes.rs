//! The project's own scenes in `data/`: the built-in scene and the shade stage's square (the
//! criterion bench's `data/square.toml`) load and render within tolerance of the reference, and
//! the square does what its bench needs: it covers every pixel, and its light reaches it.

use fixshade::core_image;
use fixshade_core::{Components, Shading};
use fixshade_tests::{assert_within_tolerance, opts, SHADERS};
use std::path::PathBuf;

fn data_scene(name: &str) -> fixshade::SceneDesc {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../data")
        .join(name);
    fixshade::load::load_scene(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn data_scenes_render_within_tolerance() {
    for name in ["default.toml", "square.toml"] {
        let scene = data_scene(name);
        for shading in SHADERS {
            assert_within_tolerance(
                &format!("{name} {shading:?}"),
                &scene,
                opts(shading, Components::ALL),
            );
        }
    }
}

#[test]
fn the_square_covers_every_pixel_and_is_lit() {
    let scene = data_scene("square.toml");
    let img = core_image(&scene, opts(Shading::Phong, Components::ALL)).unwrap();
    assert_eq!(img.width * img.height, 512 * 512);
    assert!(
        img.covered.iter().all(|&c| c),
        "a pixel of the square is not covered"
    );
    // Ambient alone would be one flat level: the diffuse and specular terms vary across it.
    let red = img.rgb.iter().map(|p| p[0]);
    let (lo, hi) = (red.clone().min().unwrap(), red.max().unwrap());
    assert!(hi >= lo + 64, "the square is not lit: red {lo}..={hi}");
}
