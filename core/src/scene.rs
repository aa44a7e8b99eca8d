//! What a frame is made of: mesh, lens, material, lights and render options, in core types.
//!
//! Formats (each a `fixed` type or a plain integer with its scale stated):
//! - positions: `i32` grid units, every coordinate within `±MAX_COORD` (2^28); the host picks
//!   the grid (a power of two per scene unit) so that the scene fills it;
//! - light positions: `i64` grid units within `±MAX_LIGHT_COORD` (2^60), so that a light far
//!   outside the mesh's grid still has an exact position;
//! - normals: [`Normal`], Q1.14 in an `i16` (`I2F14`), unit length or zero;
//! - colours: [`Color`], `U4F12` per channel, 0 to just under 16;
//! - material coefficients, intensities, focal length and sensor size: `U16F16`.

use crate::Error;
use fixed::types::{I2F14, U16F16, U4F12};

/// Largest magnitude of a mesh or eye coordinate, in grid units.
pub const MAX_COORD: i32 = 1 << 28;
/// Largest magnitude of a light coordinate, in grid units.
pub const MAX_LIGHT_COORD: i64 = 1 << 60;
/// Most point lights in one scene.
pub const MAX_LIGHTS: usize = 4;
/// Largest image width or height, in pixels.
pub const MAX_IMAGE_DIM: u16 = 8192;

/// A position in grid units.
pub type Position = [i32; 3];
/// A unit vector in Q1.14, or zero (no defined direction).
pub type Normal = [I2F14; 3];
/// A linear RGB colour, `U4F12` per channel (1.0 is full intensity).
pub type Color = [U4F12; 3];

/// A vertex index type: `u16` for meshes of up to 65536 vertices, `u32` beyond.
pub trait VertexIndex: Copy {
    /// The index as `usize`.
    fn index(self) -> usize;
}
impl VertexIndex for u16 {
    #[inline]
    fn index(self) -> usize {
        self as usize
    }
}
impl VertexIndex for u32 {
    #[inline]
    fn index(self) -> usize {
        self as usize
    }
}

/// A triangle mesh borrowed from the caller: one normal and one colour per position.
#[derive(Clone, Copy, Debug)]
pub struct Mesh<'a, I: VertexIndex> {
    positions: &'a [Position],
    normals: &'a [Normal],
    colors: &'a [Color],
    triangles: &'a [[I; 3]],
    /// The least and the largest coordinates of `positions` (zero for an empty mesh).
    bounds: [Position; 2],
}

impl<'a, I: VertexIndex> Mesh<'a, I> {
    /// Checks lengths, coordinate bounds and every index, once, so that rendering never indexes
    /// out of bounds.
    pub fn new(
        positions: &'a [Position],
        normals: &'a [Normal],
        colors: &'a [Color],
        triangles: &'a [[I; 3]],
    ) -> Result<Self, Error> {
        if normals.len() != positions.len() || colors.len() != positions.len() {
            return Err(Error::AttributeCountMismatch {
                positions: positions.len(),
                normals: normals.len(),
                colors: colors.len(),
            });
        }
        let bounds = check_positions(positions)?;
        check_triangles(triangles, positions.len())?;
        Ok(Mesh {
            positions,
            normals,
            colors,
            triangles,
            bounds,
        })
    }

    /// The vertex positions.
    pub fn positions(&self) -> &'a [Position] {
        self.positions
    }
    /// The vertex normals.
    pub fn normals(&self) -> &'a [Normal] {
        self.normals
    }
    /// The vertex colours.
    pub fn colors(&self) -> &'a [Color] {
        self.colors
    }
    /// The triangles, as indices into the vertex arrays.
    pub fn triangles(&self) -> &'a [[I; 3]] {
        self.triangles
    }
    /// The least and the largest coordinates of the positions, per axis (zero for an empty
    /// mesh).
    pub fn bounds(&self) -> [Position; 2] {
        self.bounds
    }
}

/// Checks that every coordinate lies within `±MAX_COORD`, and gives the least and the largest
/// coordinates per axis (zero for no positions).
pub(crate) fn check_positions(positions: &[Position]) -> Result<[Position; 2], Error> {
    let mut bounds = match positions.first() {
        Some(&p) => [p, p],
        None => [[0; 3]; 2],
    };
    for (vertex, p) in positions.iter().enumerate() {
        if p.iter().any(|c| c.unsigned_abs() > MAX_COORD as u32) {
            return Err(Error::CoordinateOutOfRange { vertex });
        }
        for k in 0..3 {
            bounds[0][k] = bounds[0][k].min(p[k]);
            bounds[1][k] = bounds[1][k].max(p[k]);
        }
    }
    Ok(bounds)
}

/// Checks that every index names a vertex.
pub(crate) fn check_triangles<I: VertexIndex>(
    triangles: &[[I; 3]],
    vertices: usize,
) -> Result<(), Error> {
    for (triangle, t) in triangles.iter().enumerate() {
        for &i in t {
            if i.index() >= vertices {
                return Err(Error::IndexOutOfRange {
                    triangle,
                    index: i.index(),
                    vertices,
                });
            }
        }
    }
    Ok(())
}

/// The pinhole lens: focal length and sensor size in the same (any) unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lens {
    /// Distance from the pinhole to the sensor.
    pub focal: U16F16,
    /// Sensor width.
    pub sensor_width: U16F16,
    /// Sensor height.
    pub sensor_height: U16F16,
}

/// A point light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Light {
    /// Position in grid units, within `±MAX_LIGHT_COORD`.
    pub position: [i64; 3],
    /// Intensity per colour channel.
    pub intensity: [U16F16; 3],
}

/// The Phong material and the ambient light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Material {
    /// Ambient coefficient `ka`.
    pub ka: U16F16,
    /// Diffuse coefficient `kd`.
    pub kd: U16F16,
    /// Specular coefficient `ks`.
    pub ks: U16F16,
    /// Phong exponent `n`, whole or not (in steps of 2^-16).
    pub n: U16F16,
    /// Ambient intensity `Ia` per colour channel.
    pub ambient: [U16F16; 3],
}

/// Which light components are drawn; combine with `|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Components(u8);

impl Components {
    /// `ka * Ia`.
    pub const AMBIENT: Components = Components(1);
    /// `C * Il * kd * max(0, N.L)`.
    pub const DIFFUSE: Components = Components(2);
    /// `C * Il * ks * [N.L > 0] * max(0, R.V)^n`.
    pub const SPECULAR: Components = Components(4);
    /// All three.
    pub const ALL: Components = Components(7);
    /// No light at all: every drawn pixel is black.
    pub const NONE: Components = Components(0);

    /// Whether every component of `other` is in `self`.
    pub const fn contains(self, other: Components) -> bool {
        self.0 & other.0 == other.0
    }
}

impl core::ops::BitOr for Components {
    type Output = Components;
    fn bitor(self, rhs: Components) -> Components {
        Components(self.0 | rhs.0)
    }
}

/// Where the light formula is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shading {
    /// At each vertex, clamped there, then interpolated.
    Gouraud,
    /// At each pixel, from the interpolated normal, position and colour.
    Phong,
}

impl Shading {
    /// Whether this shading's code is built into the core: its cargo feature (`gouraud` or
    /// `phong`, both on by default) is enabled. A frame is refused a shading left out
    /// ([`Error::ShadingLeftOut`]).
    ///
    /// ```
    /// use fixshade_core::Shading;
    /// assert_eq!(Shading::Phong.is_built(), cfg!(feature = "phong"));
    /// ```
    pub const fn is_built(self) -> bool {
        match self {
            Shading::Gouraud => cfg!(feature = "gouraud"),
            Shading::Phong => cfg!(feature = "phong"),
        }
    }
}

/// Which triangles are skipped before filling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Culling {
    /// Draw every triangle (the default).
    #[default]
    None,
    /// Skip triangles whose vertices appear clockwise on screen (their face normal
    /// `(B-A) x (C-A)` points away from the eye).
    BackFaces,
}

/// Speed against accuracy of the per-pixel work (measured by `fixshade bench --precision all`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Precision {
    /// Perspective-correct attributes, unit vectors to 2^-15 (the reciprocal root interpolated
    /// in its table), the direction to the eye found at each pixel: the configuration the
    /// accuracy tests hold to their tolerances. A triangle whose colours (or
    /// Gouraud intensities) vary so little across its depth range that affine interpolation is
    /// within 2^-13 of the perspective-correct colour (2^-14 of full light for Gouraud) at
    /// every pixel takes them affinely,
    /// skipping their per-pixel division; normals are always weighted.
    #[default]
    Default,
    /// `Default`, but a triangle whose corners see the light and the eye within a small angle of
    /// each other (`2^-6 / m` for a specular exponent up to a power of two `m`, and one light)
    /// takes the mean of its corners' directions for every pixel, which then finds neither: on
    /// the course scene a sixth fewer instructions than `Default` on the host, for a mean error
    /// of about an eighth of a level. Larger triangles, clipped ones and scenes of several
    /// lights find the directions at each pixel, as `Default` does. Needs the `facet` cargo
    /// feature (see [`Precision::is_built`]).
    Facet,
    /// Per-pixel unit vectors from the reciprocal-square-root table's nearest piece, not
    /// interpolated (error below 2^-9), and Phong's direction to the eye found once a span, at
    /// its first pixel (across a span of `n` pixels it turns by about `n` times the angle a
    /// pixel subtends), instead of at each pixel.
    Fast,
    /// `Fast`, and attributes interpolated affinely in screen space (no per-pixel perspective
    /// division): exact at the corners, off inside triangles that span a range of depths.
    Affine,
}

impl Precision {
    /// Whether this precision's code is built into the core: every one but [`Precision::Facet`],
    /// which needs the `facet` cargo feature (on by default). A frame is refused a precision
    /// left out ([`Error::PrecisionLeftOut`](crate::Error::PrecisionLeftOut)).
    ///
    /// ```
    /// use fixshade_core::Precision;
    /// assert!(Precision::Default.is_built());
    /// assert_eq!(Precision::Facet.is_built(), cfg!(feature = "facet"));
    /// ```
    pub const fn is_built(self) -> bool {
        cfg!(feature = "facet") || !matches!(self, Precision::Facet)
    }

    /// Whether per-pixel unit vectors come from the table's nearest piece and the direction to
    /// the eye once a span (`Fast` and `Affine`, the last two variants: one comparison).
    pub(crate) const fn is_fast(self) -> bool {
        matches!(self, Precision::Fast | Precision::Affine)
    }
}

/// How a frame is rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Options {
    /// Gouraud or Phong.
    pub shading: Shading,
    /// The light components drawn.
    pub components: Components,
    /// Back-face culling.
    pub culling: Culling,
    /// Speed against accuracy.
    pub precision: Precision,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            shading: Shading::Phong,
            components: Components::ALL,
            culling: Culling::None,
            precision: Precision::Default,
        }
    }
}
