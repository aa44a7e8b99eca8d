//! The one error type of the core: every check names what was wrong.

use core::fmt;

/// Why a scene, buffer or camera was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// `normals` or `colors` does not have one entry per position.
    AttributeCountMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of normals.
        normals: usize,
        /// Number of colours.
        colors: usize,
    },
    /// A triangle names a vertex that does not exist.
    IndexOutOfRange {
        /// Which triangle.
        triangle: usize,
        /// The index it names.
        index: usize,
        /// How many vertices there are.
        vertices: usize,
    },
    /// A mesh or eye coordinate is outside `±MAX_COORD` grid units.
    CoordinateOutOfRange {
        /// Which vertex (`usize::MAX` for the eye or look-at point).
        vertex: usize,
    },
    /// A light coordinate is outside `±MAX_LIGHT_COORD` grid units.
    LightOutOfRange {
        /// Which light.
        light: usize,
    },
    /// More lights than `MAX_LIGHTS`.
    TooManyLights {
        /// How many were given.
        given: usize,
    },
    /// The eye and the look-at point coincide.
    EyeAtLookAt,
    /// The up vector is zero or parallel to the view direction.
    UpParallelToView,
    /// Focal length or sensor size is zero, or `focal * pixels / sensor` is outside [1/16, 524288).
    BadLens,
    /// The near-plane distance is zero or negative.
    BadNearPlane,
    /// Width or height is zero or above `MAX_IMAGE_DIM`.
    BadImageSize {
        /// Requested width.
        width: usize,
        /// Requested height.
        height: usize,
    },
    /// A buffer does not have the length its width and height require.
    BufferSize {
        /// Which buffer.
        buffer: BufferKind,
        /// Length required.
        expected: usize,
        /// Length given.
        actual: usize,
    },
    /// The rows asked for do not lie within the image.
    BadBand {
        /// First row.
        first: usize,
        /// One past the last row.
        end: usize,
        /// Image height.
        height: usize,
    },
    /// Row bytes given to [`BakedRows::new`](crate::BakedRows::new) are not those of this
    /// scene, camera and image size.
    StaleRows {
        /// The first vertex whose byte differs.
        vertex: usize,
    },
    /// Triangle top row bytes given to [`BakedRows::new`](crate::BakedRows::new) are not those
    /// of its row bytes.
    StaleTops {
        /// The first triangle whose byte differs.
        triangle: usize,
    },
    /// The shading asked for is not built into this core (its cargo feature is off; see
    /// [`Shading::is_built`](crate::Shading::is_built)).
    ShadingLeftOut {
        /// The shading asked for.
        shading: crate::Shading,
    },
    /// The precision asked for is not built into this core (its cargo feature is off; see
    /// [`Precision::is_built`](crate::Precision::is_built)).
    PrecisionLeftOut {
        /// The precision asked for.
        precision: crate::Precision,
    },
}

/// Names a buffer in [`Error::BufferSize`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BufferKind {
    /// The colour buffer.
    Color,
    /// The depth buffer.
    Depth,
    /// Per-vertex scratch.
    Vertices,
    /// Normal output or scratch.
    Normals,
    /// Triangle order scratch.
    Order,
    /// Per-triangle top row bytes (see `BakedRows::new`).
    TriangleTops,
}

impl fmt::Display for BufferKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BufferKind::Color => "colour buffer",
            BufferKind::Depth => "depth buffer",
            BufferKind::Vertices => "vertex scratch buffer",
            BufferKind::Normals => "normal buffer",
            BufferKind::Order => "triangle order buffer",
            BufferKind::TriangleTops => "triangle top row bytes",
        })
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::AttributeCountMismatch {
                positions,
                normals,
                colors,
            } => write!(
                f,
                "{positions} positions but {normals} normals and {colors} colours"
            ),
            Error::IndexOutOfRange {
                triangle,
                index,
                vertices,
            } => write!(
                f,
                "triangle {triangle} names vertex {index}, but there are {vertices} vertices"
            ),
            Error::CoordinateOutOfRange { vertex } if vertex == usize::MAX => {
                f.write_str("camera position outside the coordinate grid (±2^28)")
            }
            Error::CoordinateOutOfRange { vertex } => {
                write!(f, "vertex {vertex} outside the coordinate grid (±2^28)")
            }
            Error::LightOutOfRange { light } => {
                write!(f, "light {light} outside the light grid (±2^60)")
            }
            Error::TooManyLights { given } => write!(
                f,
                "{given} lights given, at most {} supported",
                crate::MAX_LIGHTS
            ),
            Error::EyeAtLookAt => f.write_str("camera eye and look-at point coincide"),
            Error::UpParallelToView => {
                f.write_str("camera up vector is zero or parallel to the view direction")
            }
            Error::BadLens => f.write_str(
                "focal length and sensor size must be positive, and focal * pixels / sensor (pixels per unit of x/z) within [1/16, 524288)",
            ),
            Error::BadNearPlane => f.write_str("near-plane distance must be positive"),
            Error::BadImageSize { width, height } => write!(
                f,
                "image size {width}x{height} must be 1..={} in each direction",
                crate::MAX_IMAGE_DIM
            ),
            Error::BufferSize {
                buffer,
                expected,
                actual,
            } => write!(f, "{buffer} holds {actual} entries, {expected} needed"),
            Error::BadBand { first, end, height } => write!(
                f,
                "rows {first}..{end} are not a non-empty range within the image height {height}"
            ),
            Error::StaleRows { vertex } => write!(
                f,
                "the row byte of vertex {vertex} is not this scene's, camera's and image size's (bake them again)"
            ),
            Error::StaleTops { triangle } => write!(
                f,
                "the top row byte of triangle {triangle} is not its corners' least row byte (bake them again)"
            ),
            Error::ShadingLeftOut { shading } => write!(
                f,
                "{shading:?} shading is not built into this core (enable its cargo feature)"
            ),
            Error::PrecisionLeftOut { precision } => write!(
                f,
                "the {precision:?} precision is not built into this core (enable its cargo feature)"
            ),
        }
    }
}

impl core::error::Error for Error {}
