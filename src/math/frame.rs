//! Orthonormal frames for moving directions between world and local (shading) space.

use glam::Vec3;

/// An orthonormal basis; `z` is the "up" axis (a surface normal, a light axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// First tangent.
    pub x: Vec3,
    /// Second tangent.
    pub y: Vec3,
    /// Normal axis.
    pub z: Vec3,
}

impl Frame {
    /// A frame around the unit vector `z`, branch-free (Duff et al. 2017,
    /// "Building an Orthonormal Basis, Revisited", JCGT 6(1)).
    #[inline]
    pub fn from_z(z: Vec3) -> Self {
        let sign = 1.0f32.copysign(z.z);
        let a = -1.0 / (sign + z.z);
        let b = z.x * z.y * a;
        let x = Vec3::new(1.0 + sign * z.x * z.x * a, sign * b, -sign * z.x);
        let y = Vec3::new(b, sign + z.y * z.y * a, -z.y);
        Self { x, y, z }
    }

    /// A frame from a normal and an (approximate) tangent; the tangent is
    /// Gram-Schmidt orthogonalised, falling back to [`Frame::from_z`] when degenerate.
    #[inline]
    pub fn from_normal_tangent(n: Vec3, t: Vec3) -> Self {
        let x = t - n * n.dot(t);
        let len2 = x.length_squared();
        if !(len2 > 1e-12) || !len2.is_finite() {
            return Self::from_z(n);
        }
        let x = x / len2.sqrt();
        Self { x, y: n.cross(x), z: n }
    }

    /// World → local.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }

    /// Local → world.
    #[inline]
    pub fn from_local(&self, v: Vec3) -> Vec3 {
        self.x * v.x + self.y * v.y + self.z * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_for_any_axis() {
        for &z in &[
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
            Vec3::new(1e-8, 0.0, -1.0).normalize(),
        ] {
            let f = Frame::from_z(z);
            for (a, b) in [(f.x, f.y), (f.y, f.z), (f.x, f.z)] {
                assert!(a.dot(b).abs() < 1e-5, "not orthogonal for z = {z:?}");
            }
            for v in [f.x, f.y, f.z] {
                assert!((v.length() - 1.0).abs() < 1e-5, "not unit for z = {z:?}");
            }
            let d = Vec3::new(0.2, 0.5, -0.7);
            assert!((f.from_local(f.to_local(d)) - d).length() < 1e-5);
        }
    }
}
