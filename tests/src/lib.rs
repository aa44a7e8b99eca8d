//! Shared helpers of the workspace tests: locating the shared scenes, rendering a scene through
//! the core and the reference, and checking the figures against the tolerances.

use fixshade::compare::{compare, ErrorStats};
use fixshade::{core_image, reference_image, LightDesc, SceneDesc};
use fixshade_core::{Components, Culling, Options, Shading};
use std::path::PathBuf;

pub use fixshade;
pub use fixshade_core;

/// `../shared/scenes/NAME` beside the repository. When absent: `None` with a printed notice,
/// or a panic when `FIXSHADE_REQUIRE_SHARED=1`.
pub fn shared_scene(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/scenes")
        .join(name);
    if p.is_file() {
        return Some(p);
    }
    if std::env::var("FIXSHADE_REQUIRE_SHARED").as_deref() == Ok("1") {
        panic!("{} is missing and FIXSHADE_REQUIRE_SHARED=1", p.display());
    }
    println!("notice: {} not found; test skipped", p.display());
    None
}

/// The course scene, when present.
pub fn course_scene() -> Option<SceneDesc> {
    let p = shared_scene("h3.npz")?;
    Some(fixshade::load::load_scene(&p).expect("course scene loads"))
}

/// Options for a shader and components, no culling.
pub fn opts(shading: Shading, components: Components) -> Options {
    Options {
        shading,
        components,
        culling: Culling::None,
    }
}

/// Both shaders.
pub const SHADERS: [Shading; 2] = [Shading::Gouraud, Shading::Phong];

/// Each component alone and all together.
pub const COMPONENT_SETS: [(&str, Components); 4] = [
    ("ambient", Components::AMBIENT),
    ("diffuse", Components::DIFFUSE),
    ("specular", Components::SPECULAR),
    ("all", Components::ALL),
];

/// Renders `scene` through the core and the reference and returns the figures, printed.
pub fn figures(label: &str, scene: &SceneDesc, options: Options) -> ErrorStats {
    let a = core_image(scene, options).expect("core renders");
    let b = reference_image(scene, options).expect("reference renders");
    let s = compare(&a, &b);
    println!(
        "{label} {:?}: mean {:.4} p99 {} max {} psnr {:.1} off16 {} object {}",
        options.shading, s.mean, s.p99, s.max, s.psnr, s.off16, s.object_pixels
    );
    s
}

/// Asserts the project's tolerances: mean <= 0.5, p99 <= 2, <= 0.1% of object pixels off by
/// more than 16.
pub fn assert_within_tolerance(label: &str, scene: &SceneDesc, options: Options) -> ErrorStats {
    let s = figures(label, scene, options);
    assert!(s.within_tolerance(), "{label}: out of tolerance: {s:?}");
    s
}

/// A scene with no mesh yet: camera on +z looking at the origin, one light, course material.
pub fn empty_scene(size: [usize; 2]) -> SceneDesc {
    SceneDesc {
        positions: vec![],
        colors: vec![],
        triangles: vec![],
        eye: [0.0, 0.0, 10.0],
        lookat: [0.0, 0.0, 0.0],
        up: [0.0, 1.0, 0.0],
        focal: 1.0,
        sensor: [1.0, 1.0],
        image: size,
        ka: 0.1,
        kd: 0.8,
        ks: 1.0,
        n: 1.0,
        ambient: [0.2; 3],
        lights: vec![LightDesc {
            position: [3.0, 5.0, 10.0],
            intensity: [1.0; 3],
        }],
        background: [1.0; 3],
    }
}

/// Adds a triangle (with one colour) to `scene`.
pub fn add_triangle(scene: &mut SceneDesc, corners: [[f64; 3]; 3], color: [f64; 3]) {
    let base = scene.positions.len() as u32;
    for c in corners {
        scene.positions.push(c);
        scene.colors.push(color);
    }
    scene.triangles.push([base, base + 1, base + 2]);
}

/// Adds a UV sphere (smooth, closed) of radius `r` at `centre`.
pub fn add_sphere(scene: &mut SceneDesc, centre: [f64; 3], r: f64, color: [f64; 3]) {
    let (nlat, nlon) = (16u32, 24u32);
    let base = scene.positions.len() as u32;
    for i in 0..=nlat {
        let th = std::f64::consts::PI * i as f64 / nlat as f64;
        for j in 0..nlon {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / nlon as f64;
            scene.positions.push([
                centre[0] + r * th.sin() * ph.cos(),
                centre[1] + r * th.cos(),
                centre[2] + r * th.sin() * ph.sin(),
            ]);
            scene.colors.push(color);
        }
    }
    let at = |i: u32, j: u32| base + i * nlon + (j % nlon);
    for i in 0..nlat {
        for j in 0..nlon {
            let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            if i > 0 {
                scene.triangles.push([a, b, c]);
            }
            if i + 1 < nlat {
                scene.triangles.push([a, c, d]);
            }
        }
    }
}
