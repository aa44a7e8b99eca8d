//! # fixshade (host)
//!
//! Scene loaders (`.npz`, `.obj`, `.toml`), conversion into `fixshade-core` types, an
//! independent f32 reference renderer, error figures and PNG output, used by the `fixshade`
//! command-line tool and the workspace tests.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod bake;
pub mod bench;
pub mod compare;
pub mod convert;
pub mod load;
pub mod output;
pub mod plain;
pub mod reference;
pub mod scene;

pub use convert::{render_core, CoreBuffers, CoreScene, DepthBits, DepthBuffer};
pub use reference::{render_reference, RefImage};
pub use scene::LightDesc;
pub use scene::{SceneDesc, SceneError};

use fixshade_core::Options;

/// Renders `desc` through the core and returns the image in the reference's form.
///
/// ```
/// let scene = fixshade::load::default_scene().unwrap();
/// let img = fixshade::core_image(&scene, Default::default()).unwrap();
/// assert_eq!((img.width, img.height), (512, 512));
/// assert!(img.covered.iter().any(|&c| c));
/// ```
pub fn core_image(desc: &SceneDesc, options: Options) -> Result<RefImage, SceneError> {
    core_image_with_depth(desc, options, DepthBits::Bits32)
}

/// [`core_image`] through a depth buffer of `bits`.
pub fn core_image_with_depth(
    desc: &SceneDesc,
    options: Options,
    bits: DepthBits,
) -> Result<RefImage, SceneError> {
    let scene = CoreScene::from_desc(desc)?;
    let mut buf = CoreBuffers::with_depth(&scene, bits);
    render_core(&scene, options, &mut buf)?;
    Ok(RefImage {
        width: scene.width,
        height: scene.height,
        rgb: buf.colors.iter().map(|c| output::rgb(*c)).collect(),
        covered: buf.depth.covered(),
    })
}

/// The core's near plane for `desc`, in scene units: where the f32 renderers clip too.
pub fn near_plane(desc: &SceneDesc) -> Result<f64, SceneError> {
    Ok(CoreScene::from_desc(desc)?.near_in_scene_units())
}

/// Renders `desc` through the f32 reference, clipping at the core's near plane.
pub fn reference_image(desc: &SceneDesc, options: Options) -> Result<RefImage, SceneError> {
    Ok(render_reference(desc, options, near_plane(desc)?))
}

/// Renders `desc` through the plain f32 renderer (the speed baseline), clipping at the core's
/// near plane.
pub fn plain_image(desc: &SceneDesc, options: Options) -> Result<RefImage, SceneError> {
    let mut plain = plain::PlainRenderer::new(desc, near_plane(desc)?);
    plain.render(options);
    Ok(plain.image().clone())
}

/// [`reference_image`] with each pixel's relative depth gap to the next surface (see
/// [`reference::render_reference_gaps`]).
pub fn reference_image_gaps(
    desc: &SceneDesc,
    options: Options,
) -> Result<(RefImage, Vec<f32>), SceneError> {
    Ok(reference::render_reference_gaps(
        desc,
        options,
        near_plane(desc)?,
    ))
}
