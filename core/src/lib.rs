//! # fixshade-core
//!
//! A `no_std`, heap-free, fixed-point renderer of lit triangle meshes (Phong light model,
//! Gouraud and Phong shading) into a caller-provided framebuffer. The frame path uses only
//! integer arithmetic, so a scene gives the same pixels, bit for bit, on a desktop and on a
//! Cortex-M0.
//!
//! ## Pipeline (one module per stage)
//! 1. [`normals`]: vertex normals from face normals ([`vertex_normals`]);
//! 2. [`camera`]: the look-at camera ([`Camera::look_at`]) and the pinhole projection;
//! 3. [`vertex`]: each vertex transformed once per frame (and, for Gouraud, lit once a filled
//!    triangle uses it);
//! 4. `clip`: near-plane and guard-band clipping (in camera space, 16 fraction bits);
//! 5. [`raster`]: scanline filling with exact edges and interpolation planes;
//! 6. `fragment`: depth test, then the light formula or the interpolated colour.
//!
//! [`Frame`] runs stage 3 once and stages 4-6 for any band of rows.
//!
//! ## A frame, start to end
//! One red triangle facing the eye, lit from the eye's side, into a 16 x 16 buffer of the
//! caller's (positions in grid units; the host crate picks the grid from a scene's bounds):
//! ```
//! use fixshade_core::fixed::types::{U16F16, U4F12};
//! use fixshade_core::*;
//!
//! let positions = [[-1000, -1000, 0], [1000, -1000, 0], [0, 1000, 0]];
//! let triangles = [[0u16, 1, 2]];
//! let (mut normals, mut sums) = ([Normal::default(); 3], [[0i64; 3]; 3]);
//! vertex_normals(&positions, &triangles, &mut normals, &mut sums)?;
//! let colors = [[U4F12::ONE, U4F12::ZERO, U4F12::ZERO]; 3]; // red, U4F12 per channel
//! let scene = Scene {
//!     mesh: Mesh::new(&positions, &normals, &colors, &triangles)?,
//!     camera: Camera::look_at([0, 0, 4000], [0, 0, 0], [0, 1, 0], DEFAULT_NEAR)?,
//!     lens: Lens {
//!         focal: U16F16::from_num(1),
//!         sensor_width: U16F16::from_num(1),
//!         sensor_height: U16F16::from_num(1),
//!     },
//!     lights: &[Light { position: [0, 0, 8000], intensity: [U16F16::ONE; 3] }],
//!     material: Material {
//!         ka: U16F16::from_num(0.1),
//!         kd: U16F16::from_num(0.8),
//!         ks: U16F16::ZERO,
//!         n: U16F16::from_num(1),
//!         ambient: [U16F16::ONE; 3],
//!     },
//!     background: Rgb888::BLUE,
//! };
//! // The vertex stage's scratch: one entry per vertex; then the colour and depth buffers.
//! let mut scratch = [ProjectedVertex::ZERO; 3];
//! let frame = Frame::new(&scene, Options::default(), 16, 16, &mut scratch)?;
//! let (mut pixels, mut depth) = ([Rgb888::BLACK; 16 * 16], [0u32; 16 * 16]);
//! frame.render(&mut pixels, &mut depth)?;
//! // At pixel (8, 8) the light is 1.3 degrees off the normal: ka + kd cos = 0.8998 of full
//! // red, and the ambient ka = 0.1 in every channel (rule 7 does not tint it). A corner is
//! // background.
//! assert_eq!(pixels[8 * 16 + 8], Rgb888::new(229, 26, 26));
//! assert_eq!(pixels[0], Rgb888::BLUE);
//! // A buffer of the wrong size is an error, not a panic.
//! let short = frame.render(&mut pixels[..10], &mut depth);
//! assert!(matches!(short, Err(Error::BufferSize { expected: 256, actual: 10, .. })));
//! # Ok::<(), Error>(())
//! ```
//!
//! ## Rendering contract
//! 1. Camera: `f = normalize(lookat - eye)`, `u = normalize(up - (up.f) f)`, `r = f x u`.
//!    Camera coordinates of `p`: `x = r.(p-eye)`, `y = u.(p-eye)`, `z = f.(p-eye)`; `z > 0` is
//!    in front. `eye == lookat`, or `up` parallel to `f`, is an error.
//! 2. Pinhole: `xs = focal*x/z`, `ys = focal*y/z`. A sensor of width W and height H, centred on
//!    the axis, maps onto N columns and M rows: `px = (xs + W/2)*N/W`, `py = (H/2 - ys)*M/H`.
//!    Pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i+0.5, j+0.5); row 0 is the top.
//! 3. Coverage: a triangle draws the pixels whose centres lie inside it; centres exactly on an
//!    edge follow the top-left rule, so two triangles sharing an edge never both draw a pixel
//!    and never both miss one. No culling by default ([`Culling::BackFaces`] is an option).
//! 4. Visibility: the smallest camera depth z wins. Triangles crossing the near plane are
//!    clipped, never dropped whole or wrapped around.
//! 5. Attributes are interpolated perspective-correctly.
//! 6. Normals: face normal `normalize((B-A) x (C-A))`; vertex normal = normalized sum of the
//!    face normals of its triangles; a zero-area triangle adds nothing; a vertex whose sum is
//!    zero gets the zero normal (lit by ambient light only).
//! 7. Light, per colour channel: `I = ka*Ia + sum over lights of
//!    C*Il*(kd*max(0, N.L) + ks*[N.L > 0]*max(0, R.V)^n)`, with C the vertex colour,
//!    `L = normalize(light - P)`, `V = normalize(eye - P)`, `R = 2N(N.L) - L`; clamped to
//!    [0, 1]; the 8-bit value is `round(255*I)`. A light exactly at P gives P no diffuse or
//!    specular light; `0^0 = 1`.
//! 8. Gouraud: I at each vertex (its position, normal, colour), clamped there, then
//!    interpolated. Phong: N, P and C interpolated to the pixel, N renormalized, I computed
//!    there.
//! 9. Where nothing is drawn: the background colour.
//!
//! ## Conventions and limits
//! - Positions are `i32` grid units within ±2^28 ([`MAX_COORD`]); the host chooses the grid so
//!   the scene fills it (the image does not depend on the scene's uniform scale). Lights are
//!   `i64` within ±2^60. The near plane is [`Camera::near`] grid units (default
//!   [`DEFAULT_NEAR`], 2^4).
//! - Geometry beyond a guard band of 2^14 pixels from the image centre is clipped, so screen
//!   coordinates stay below 2^15 pixels; they carry 12 sub-pixel bits (so a triangle `h` pixels
//!   thin has its interpolation weights within about 2^-12 / h of the exact ones), of which a
//!   lens narrower than 2^15 pixels per unit of `x/z` rounds off up to 4 (see
//!   [`camera::K_SHIFT_MAX`]).
//! - Depth: each triangle's `1/z` plane is scaled by a power of two of its own. A depth buffer
//!   entry ([`Depth`]) is larger for nearer and 0 where empty: a `u32` entry holds a float-like
//!   key of `1/z` (7-bit exponent, 25-bit mantissa), whose resolution is relative (2^-25) at
//!   every distance; a `u16` entry, half the RAM, a key linear in `1/z` over the depth range of
//!   the mesh's bounding box (at least 32 768 levels across a range deeper than 2^-15 of its
//!   distance), so surfaces closer than one level may tie, and the one drawn first keeps the
//!   pixel.
//! - Phong rebuilds each pixel's point from its view ray and depth; perspective weights keep
//!   their fraction through the attribute planes, which are stepped in 32-bit whole units (a
//!   triangle whose corners' `1/z` differ more than 16 times in chunks scaled to its depth, so
//!   that its far pixels keep their precision).
//!
//! ## Cargo features
//! - `gouraud` and `phong` (both default): the shadings built in. A firmware that draws one
//!   builds the core with `default-features = false, features = ["gouraud"]` (or `"phong"`)
//!   and links no code of the other; a frame asked for a shading left out is refused with
//!   [`Error::ShadingLeftOut`] ([`Shading::is_built`] tells beforehand). At least one is
//!   needed.
//! - `streaming` (default): streaming frames for small RAM (`Frame::new_streaming`,
//!   `Frame::new_streaming_baked`, `BakedRows`, `Frame::row_groups`, in
//!   `core/src/render/stream.rs`), one byte per vertex instead of a [`ProjectedVertex`]. A
//!   firmware with a vertex buffer for whole frames leaves it out, and with it the band walk
//!   and the vertex cache's code.
//! - `facet` (default): [`Precision::Facet`], Phong's directions to the light and the eye once
//!   a small triangle. A firmware that leaves it out (the project's own do, to keep the
//!   Cortex-M3's render path within 24 KiB) links none of its code, and a frame asked for it is
//!   refused with [`Error::PrecisionLeftOut`] ([`Precision::is_built`] tells beforehand).
//!
//! ## No panics
//! Every entry point checks its input (lengths, indices, coordinate and light bounds, image
//! size, lens, camera) and returns an [`Error`]; after that, every index is in bounds by
//! construction and every arithmetic step is in range by the bound stated beside it (the tests
//! run with overflow checks on), saturating on purpose where it says so.
#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// Fixed-point loops walk several parallel arrays by index; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]
// With one shading left out (cargo features), its code is unused, and is not linked.
#![cfg_attr(
    not(all(feature = "gouraud", feature = "phong")),
    allow(dead_code, unused_imports)
)]

#[cfg(not(any(feature = "gouraud", feature = "phong")))]
compile_error!("fixshade-core needs at least one shading: enable the feature `gouraud` or `phong`");

pub mod camera;
mod clip;
mod depth;
mod error;
pub mod fixmath;
mod fragment;
mod light;
pub mod normals;
pub mod raster;
mod render;
mod scene;
mod sort;
pub mod vertex;

pub use camera::{Camera, Projection, DEFAULT_NEAR};
pub use depth::Depth;
pub use error::{BufferKind, Error};
pub use normals::vertex_normals;
#[cfg(feature = "streaming")]
pub use render::{row_group_shift, BakedRows};
pub use render::{Frame, Scene, DEPTH_ONE};
pub use scene::{
    Color, Components, Culling, Lens, Light, Material, Mesh, Normal, Options, Position, Precision,
    Shading, VertexIndex, MAX_COORD, MAX_IMAGE_DIM, MAX_LIGHTS, MAX_LIGHT_COORD,
};
pub use vertex::{ProjectedVertex, VertexSlot};

pub use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888, RgbColor};
pub use fixed;

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::prelude::{Point, Size};
use embedded_graphics_core::primitives::Rectangle;

/// Sends a rendered band (`colors`, `width` pixels per row, starting at row `first_row`) to an
/// embedded-graphics draw target with one `fill_contiguous`, as a display driver takes it.
/// Whole rows only: colours after the last whole row are not sent. Rows and columns past the
/// coordinates a target has (`i32::MAX`) are clipped, as the target clips any pixel outside it.
pub fn draw_band<D: DrawTarget>(
    target: &mut D,
    colors: &[D::Color],
    width: usize,
    first_row: usize,
) -> Result<(), D::Error> {
    // The band's corners as coordinates: its top row and its width (each at most i32::MAX, so
    // that its right column, width - 1, is one too).
    let (Ok(top), Ok(columns)) = (i32::try_from(first_row), i32::try_from(width)) else {
        return Ok(());
    };
    if columns == 0 {
        return Ok(());
    }
    // Its rows, at most i32::MAX - top, so that its bottom row, top + rows - 1, is below i32::MAX.
    let rows = i32::try_from(colors.len() / width)
        .unwrap_or(i32::MAX)
        .min(i32::MAX - top);
    let area = Rectangle::new(Point::new(0, top), Size::new(columns as u32, rows as u32));
    target.fill_contiguous(&area, colors.iter().copied())
}
