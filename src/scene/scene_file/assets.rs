//! `[[asset]]` entries and the placement (translation, Euler rotation, scale) shared with
//! `[[object]]`.

use glam::{Mat4, Quat, Vec3};
use serde::Deserialize;
use std::path::PathBuf;

/// Uniform or per-axis scale (`scale = 2.0` or `scale = [1, 2, 1]`).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Scale {
    /// Same factor on all axes.
    Uniform(f32),
    /// Factors for x, y, z.
    PerAxis([f32; 3]),
}

impl Scale {
    /// As a vector.
    pub fn to_vec3(self) -> Vec3 {
        match self {
            Scale::Uniform(s) => Vec3::splat(s),
            Scale::PerAxis(a) => Vec3::from_array(a),
        }
    }
}

/// `[[asset]]`: a glTF/OBJ file placed in the scene.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssetEntry {
    /// Required; relative to the scene file's directory.
    pub path: PathBuf,
    /// Translation, m (default 0).
    pub translation: Option<[f32; 3]>,
    /// Euler angles, degrees, applied X then Y then Z (default 0).
    pub rotation_deg: Option<[f32; 3]>,
    /// Scale (default 1).
    pub scale: Option<Scale>,
}

impl AssetEntry {
    /// Local → world transform of the asset.
    pub fn transform(&self) -> Mat4 {
        placement(self.translation, self.rotation_deg, self.scale)
    }
}

/// Local → world transform: scale, then rotate (Euler XYZ degrees, applied X then Y then Z),
/// then translate.
pub fn transform_from(translation: Vec3, rotation_deg: Vec3, scale: Vec3) -> Mat4 {
    let r = rotation_deg * (std::f32::consts::PI / 180.0);
    // Applied X first: R = Rz · Ry · Rx.
    let q = Quat::from_rotation_z(r.z) * Quat::from_rotation_y(r.y) * Quat::from_rotation_x(r.x);
    Mat4::from_scale_rotation_translation(scale, q, translation)
}

pub(super) fn placement(t: Option<[f32; 3]>, r: Option<[f32; 3]>, s: Option<Scale>) -> Mat4 {
    transform_from(
        t.map(Vec3::from_array).unwrap_or(Vec3::ZERO),
        r.map(Vec3::from_array).unwrap_or(Vec3::ZERO),
        s.map(Scale::to_vec3).unwrap_or(Vec3::ONE),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_order_x_then_y() {
        // Rotating +Y by 90° about X gives +Z; then 90° about Y takes +Z to +X.
        let m = transform_from(Vec3::ZERO, Vec3::new(90.0, 90.0, 0.0), Vec3::ONE);
        let v = m.transform_vector3(Vec3::Y);
        // Trig of exact right angles in f32: 1e-5 covers the rounding of sin/cos(π/2).
        assert!((v - Vec3::X).length() < 1e-5, "X then Y maps +Y to +X, got {v}");
        let m = transform_from(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::splat(2.0));
        assert!(
            (m.transform_point3(Vec3::ONE) - Vec3::new(3.0, 4.0, 5.0)).length() < 1e-6,
            "scale then translate"
        );
    }
}
