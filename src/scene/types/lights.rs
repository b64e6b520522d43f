//! Punctual lights.

use glam::Vec3;

/// What kind of punctual light (KHR_lights_punctual units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Directional light; `illuminance_lux` in lux (lm/m²) on a surface facing it.
    Directional {
        /// Illuminance on a surface facing the light, lux (lm/m²), ≥ 0.
        illuminance_lux: f32,
    },
    /// Point light; `intensity_cd` in candela (lm/sr).
    Point {
        /// Luminous intensity, cd (lm/sr), ≥ 0.
        intensity_cd: f32,
    },
    /// Spot light; `intensity_cd` in candela; cone angles in radians (0 ≤ inner < outer ≤ π/2).
    Spot {
        /// Luminous intensity on the axis, cd (lm/sr), ≥ 0.
        intensity_cd: f32,
        /// Inner cone angle, radians.
        inner_cone_rad: f32,
        /// Outer cone angle, radians.
        outer_cone_rad: f32,
    },
}

/// A punctual light placed in the world.
#[derive(Clone, Debug)]
pub struct Light {
    /// Name.
    pub name: String,
    /// Kind and photometric intensity.
    pub kind: LightKind,
    /// Linear RGB colour (multiplies the intensity; white = (1,1,1)).
    pub color: [f32; 3],
    /// World position (ignored for directional).
    pub position: Vec3,
    /// Unit direction the light *travels* (node −Z in world space); unused for point lights.
    pub direction: Vec3,
    /// Range cut-off in metres, if any (glTF `range`).
    pub range_m: Option<f32>,
}
