//! The frame an analytic shape or height field sits in ([`RigidFrame`]: a rigid local →
//! world transform with the error bound of its rounding, PBR 4e §6.8.3, and the band within
//! which a ray origin counts as lying on a surface) and what intersecting one returns
//! ([`ShapeHit`], [`ShapeSurface`]). Shared by `shape.rs` and `heightfield.rs`.

use glam::{Mat3, Vec2, Vec3};

use super::ray::gamma;

/// Multiple of the machine epsilon used for the "origin lies on the surface" band. The
/// band's arithmetic (o − c, a rotation, a subtraction) has at most ~6 roundings; 16 leaves
/// room for the rounding of the spawned origin itself.
pub(super) const BAND_GAMMA: i32 = 16;

/// A rigid local → world frame: `p = origin + rot · l`, `rot` orthonormal, det +1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidFrame {
    /// World position of the local origin, m.
    pub origin: Vec3,
    /// Rotation (columns: local x, y, z axes in world space).
    pub rot: Mat3,
}

impl RigidFrame {
    /// Frame with the given origin and rotation.
    pub fn new(origin: Vec3, rot: Mat3) -> Self {
        Self { origin, rot }
    }

    /// World → local point.
    #[inline]
    pub fn to_local_point(&self, p: Vec3) -> Vec3 {
        self.rot.transpose() * (p - self.origin)
    }

    /// World → local direction.
    #[inline]
    pub fn to_local_vector(&self, v: Vec3) -> Vec3 {
        self.rot.transpose() * v
    }

    /// Local → world direction.
    #[inline]
    pub fn to_world_vector(&self, v: Vec3) -> Vec3 {
        self.rot * v
    }

    /// |R|: the rotation with absolute entries (carries error bounds through it).
    #[inline]
    pub fn rot_abs(&self) -> Mat3 {
        self.rot.abs()
    }

    /// Local → world point, with the absolute error bound of the rounding of the transform
    /// applied to an exact local point (PBR 4e §6.8.3, eq. 6.30: γ₃ (|M| |p| + |t|)).
    #[inline]
    pub fn to_world_point(&self, l: Vec3) -> (Vec3, Vec3) {
        let p = self.origin + self.rot * l;
        let err = (self.rot_abs() * l.abs() + self.origin.abs()) * gamma(4);
        (p, err)
    }

    /// Band half-width (m) within which a ray origin `o` counts as lying on a surface of
    /// local extent `extent` (m) in this frame: γ₁₆ (‖o‖₁ + ‖origin‖₁ + extent).
    #[inline]
    pub(super) fn band(&self, o: Vec3, extent: f32) -> f32 {
        gamma(BAND_GAMMA) * (o.abs().element_sum() + self.origin.abs().element_sum() + extent)
    }
}

/// Where a ray hit a shape: the ray parameter and the local hit point (on the surface).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    /// Ray parameter.
    pub t: f32,
    /// Hit point in the shape's frame; for height fields, see `heightfield`.
    pub local: Vec3,
}

/// Surface data of a shape hit, in world space.
#[derive(Clone, Copy, Debug)]
pub struct ShapeSurface {
    /// Point, m.
    pub p: Vec3,
    /// Absolute error bound of `p`.
    pub p_error: Vec3,
    /// Unit geometric normal (outward for closed shapes, local +Y for planar ones).
    pub n: Vec3,
    /// Unit shading normal (same hemisphere as `n`).
    pub ns: Vec3,
    /// Texture coordinates.
    pub uv: Vec2,
    /// ∂p/∂u (a tangent for normal maps).
    pub dpdu: Vec3,
}

/// The eight corners of the axis-aligned box [`lo`, `hi`].
pub fn box_corners(lo: Vec3, hi: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|c| {
        Vec3::select(glam::BVec3::new(c & 1 != 0, c & 2 != 0, c & 4 != 0), hi, lo)
    })
}

/// Axis-aligned world bounds (min, max) of a box of half extents `half` in `frame`.
pub fn frame_box_bounds(frame: &RigidFrame, half: Vec3) -> (Vec3, Vec3) {
    let ext = frame.rot_abs() * half;
    // Pad by the transform's rounding so the box really contains the surface.
    let pad = (ext + frame.origin.abs()) * gamma(4);
    (frame.origin - ext - pad, frame.origin + ext + pad)
}
