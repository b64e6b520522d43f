//! Cameras and their projections.

use glam::Mat4;

/// Camera projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Perspective; vertical field of view in radians, optional aspect (width/height).
    Perspective {
        /// Vertical FOV, radians, in (0, π).
        yfov_rad: f32,
        /// Aspect ratio width/height if the file gives one.
        aspect: Option<f32>,
    },
    /// Orthographic; half-extents in metres.
    Orthographic {
        /// Half width, m.
        xmag_m: f32,
        /// Half height, m.
        ymag_m: f32,
    },
}

/// A camera from the file.
#[derive(Clone, Debug)]
pub struct CameraDesc {
    /// Name.
    pub name: String,
    /// Projection.
    pub projection: Projection,
    /// Camera → world (the camera looks down its local −Z, +Y up), no scale.
    pub transform: Mat4,
}
