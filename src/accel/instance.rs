//! Instances of shared meshes: the top level of the two-level BVH.
//!
//! An instance is a prototype (one [`super::prims::PrimBvh`] in the mesh's local space) and
//! an affine local → world transform. Rays are carried into local space for the bottom-level
//! traversal; the transform is affine, so the ray parameter `t` means the same point in both
//! spaces and hits of different instances compare directly.

use glam::{Affine3A, Mat3, Mat4, Vec3, Vec3A};

use super::prims::ToWorld;
use crate::geometry::{Ray, gamma};

/// One placement of a prototype.
#[derive(Clone, Copy, Debug)]
pub struct Instance {
    /// Local → world (points).
    pub(crate) to_world: ToWorld,
    /// World → local (points).
    pub(crate) to_local: Affine3A,
    /// Index of the prototype.
    pub(crate) prototype: u32,
}

impl Instance {
    /// An instance of `prototype` placed by `transform`; `None` when the transform is
    /// singular or not finite (it could not be inverted).
    pub fn new(prototype: u32, transform: Mat4) -> Option<Self> {
        let xf = Affine3A::from_mat4(transform);
        let det = xf.matrix3.determinant();
        if !(det.abs() > 0.0) || !det.is_finite() || !transform.is_finite() {
            return None;
        }
        let to_local = xf.inverse();
        if !to_local.is_finite() {
            return None;
        }
        let normal = Mat3::from(xf.matrix3).inverse().transpose();
        Some(Self { to_world: ToWorld { xf, normal, flip: det < 0.0 }, to_local, prototype })
    }

    /// `ray` carried into local space, and the parameter offset `dt` to add to local `t`
    /// values to get world ones.
    ///
    /// The transformed origin carries a rounding error; as in PBR 4e §6.8.4 (transforming
    /// rays) it is moved forward along the direction to the edge of that error box, so a
    /// ray spawned off an instance's surface cannot re-hit it because of the transform's
    /// own error; `t_max` shrinks by the same amount.
    #[inline]
    pub(crate) fn local_ray(&self, ray: &Ray) -> (Ray, f32) {
        let m = self.to_local.matrix3;
        let o = self.to_local.transform_point3a(Vec3A::from(ray.o));
        let d = m * Vec3A::from(ray.d);
        let o_error =
            (m.abs() * Vec3A::from(ray.o).abs() + self.to_local.translation.abs()) * gamma(3);
        let len2 = d.length_squared();
        let dt = if len2 > 0.0 { d.abs().dot(o_error) / len2 } else { 0.0 };
        let dt = if dt.is_finite() && dt < ray.t_max { dt } else { 0.0 };
        (Ray { o: Vec3::from(o + d * dt), d: Vec3::from(d), t_max: ray.t_max - dt }, dt)
    }
}
