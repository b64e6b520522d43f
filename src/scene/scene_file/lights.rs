//! `[[light]]`: punctual lights (directional, point, spot), their defaults and checks.

use super::checks::{check_color, check_direction, check_finite3, check_nonneg};
use crate::scene::error::SceneErrorKind as K;
use crate::scene::types::*;
use glam::Vec3;
use serde::Deserialize;

/// Light types of `[[light]] kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightType {
    /// Sun-like, at infinity; `illuminance` in lux.
    Directional,
    /// Isotropic point; `intensity` in cd.
    Point,
    /// Spot cone; `intensity` in cd.
    Spot,
}

/// `[[light]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSection {
    /// Required.
    pub kind: LightType,
    /// Direction the light travels (directional, spot); need not be unit.
    pub direction: Option<[f32; 3]>,
    /// Directional alternative: elevation above the horizon, degrees, in [−90, 90].
    pub elevation_deg: Option<f32>,
    /// Directional alternative: azimuth from +X toward +Z, degrees.
    pub azimuth_deg: Option<f32>,
    /// Directional: illuminance, lux (lm/m²), ≥ 0 (default 100 000); TOML key `illuminance`.
    #[serde(rename = "illuminance")]
    pub illuminance_lux: Option<f32>,
    /// Point/spot: luminous intensity, cd (lm/sr), ≥ 0 (default 1000); TOML key `intensity`.
    #[serde(rename = "intensity")]
    pub intensity_cd: Option<f32>,
    /// Point/spot: position, m. Required for those kinds.
    pub position: Option<[f32; 3]>,
    /// Spot: inner cone half-angle, degrees (default 0).
    pub inner_cone_deg: Option<f32>,
    /// Spot: outer cone half-angle, degrees, in (inner, 90] (default 45).
    pub outer_cone_deg: Option<f32>,
    /// Linear RGB colour, each ≥ 0 (default white).
    pub color: Option<[f32; 3]>,
}

/// Default directional illuminance, lux (a clear-sky noon sun).
pub const DEFAULT_ILLUMINANCE: f32 = 100_000.0;
/// Default point/spot intensity, cd.
pub const DEFAULT_INTENSITY: f32 = 1000.0;
/// Default spot outer cone angle, degrees.
pub const DEFAULT_OUTER_CONE_DEG: f32 = 45.0;

impl LightSection {
    /// Unit direction the light travels, from `direction` or elevation/azimuth.
    pub fn travel_direction(&self) -> Option<Vec3> {
        if let Some(d) = self.direction {
            return Vec3::from_array(d).try_normalize();
        }
        let (e, a) =
            (self.elevation_deg?.to_radians(), self.azimuth_deg.unwrap_or(0.0).to_radians());
        let to_light = Vec3::new(e.cos() * a.cos(), e.sin(), e.cos() * a.sin());
        Some(-to_light)
    }

    /// As a light named "light" (assumes the section passed validation; falls back to
    /// defaults otherwise). [`load_scene_file`](super::load_scene_file) names them `light[i]`.
    pub fn to_light(&self) -> Light {
        let intensity = self.intensity_cd.unwrap_or(DEFAULT_INTENSITY);
        let kind = match self.kind {
            LightType::Directional => LightKind::Directional {
                illuminance_lux: self.illuminance_lux.unwrap_or(DEFAULT_ILLUMINANCE),
            },
            LightType::Point => LightKind::Point { intensity_cd: intensity },
            LightType::Spot => LightKind::Spot {
                intensity_cd: intensity,
                inner_cone_rad: self.inner_cone_deg.unwrap_or(0.0).to_radians(),
                outer_cone_rad: self.outer_cone_deg.unwrap_or(DEFAULT_OUTER_CONE_DEG).to_radians(),
            },
        };
        Light {
            name: "light".into(),
            kind,
            color: self.color.unwrap_or([1.0; 3]),
            position: self.position.map(Vec3::from_array).unwrap_or(Vec3::ZERO),
            direction: self.travel_direction().unwrap_or(Vec3::NEG_Y),
            range_m: None,
        }
    }

    pub(super) fn validate(&self, key: &str) -> Result<(), K> {
        let bad = |field: &str, message: String| K::InvalidValue {
            key: format!("{key}.{field}"),
            message,
        };
        let not_for = |field: &str, given: bool| -> Result<(), K> {
            if given {
                Err(bad(field, format!("not used by {:?} lights", self.kind).to_lowercase()))
            } else {
                Ok(())
            }
        };
        check_color(self.color, &format!("{key}.color"), None)?;
        match self.kind {
            LightType::Directional => {
                not_for("intensity", self.intensity_cd.is_some())?;
                not_for("position", self.position.is_some())?;
                not_for("inner_cone_deg", self.inner_cone_deg.is_some())?;
                not_for("outer_cone_deg", self.outer_cone_deg.is_some())?;
                check_nonneg(self.illuminance_lux, &format!("{key}.illuminance"))?;
                let angles = self.elevation_deg.is_some() || self.azimuth_deg.is_some();
                match (self.direction, angles) {
                    (Some(_), true) => {
                        return Err(bad(
                            "direction",
                            "give either direction or elevation_deg/azimuth_deg, not both".into(),
                        ));
                    }
                    (None, false) => {
                        return Err(bad(
                            "direction",
                            "a directional light needs direction or elevation_deg".into(),
                        ));
                    }
                    (None, true) => {
                        let e = self.elevation_deg.ok_or_else(|| {
                            bad("elevation_deg", "required with azimuth_deg".into())
                        })?;
                        if !(-90.0..=90.0).contains(&e) {
                            return Err(bad("elevation_deg", format!("{e} not in [-90, 90]")));
                        }
                        if !self.azimuth_deg.unwrap_or(0.0).is_finite() {
                            return Err(bad("azimuth_deg", "must be finite".into()));
                        }
                    }
                    (Some(d), false) => check_direction(d, &format!("{key}.direction"))?,
                }
            }
            LightType::Point | LightType::Spot => {
                not_for("illuminance", self.illuminance_lux.is_some())?;
                not_for("elevation_deg", self.elevation_deg.is_some())?;
                not_for("azimuth_deg", self.azimuth_deg.is_some())?;
                check_nonneg(self.intensity_cd, &format!("{key}.intensity"))?;
                let p = self
                    .position
                    .ok_or_else(|| bad("position", "required for point and spot lights".into()))?;
                check_finite3(p, &format!("{key}.position"))?;
                if self.kind == LightType::Point {
                    not_for("direction", self.direction.is_some())?;
                    not_for("inner_cone_deg", self.inner_cone_deg.is_some())?;
                    not_for("outer_cone_deg", self.outer_cone_deg.is_some())?;
                } else {
                    let d = self
                        .direction
                        .ok_or_else(|| bad("direction", "required for spot lights".into()))?;
                    check_direction(d, &format!("{key}.direction"))?;
                    let inner = self.inner_cone_deg.unwrap_or(0.0);
                    let outer = self.outer_cone_deg.unwrap_or(DEFAULT_OUTER_CONE_DEG);
                    if !(inner >= 0.0 && inner < outer && outer <= 90.0) {
                        return Err(bad(
                            "outer_cone_deg",
                            format!("need 0 ≤ inner ({inner}) < outer ({outer}) ≤ 90"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sun_angles_to_direction() {
        let l = LightSection {
            kind: LightType::Directional,
            direction: None,
            elevation_deg: Some(90.0),
            azimuth_deg: Some(0.0),
            illuminance_lux: None,
            intensity_cd: None,
            position: None,
            inner_cone_deg: None,
            outer_cone_deg: None,
            color: None,
        };
        let d = l.travel_direction().unwrap_or(Vec3::ZERO);
        assert!((d - Vec3::NEG_Y).length() < 1e-6, "sun at zenith shines straight down: {d}");
        let l = LightSection { elevation_deg: Some(0.0), azimuth_deg: Some(90.0), ..l };
        let d = l.travel_direction().unwrap_or(Vec3::ZERO);
        assert!((d - Vec3::NEG_Z).length() < 1e-6, "sun on the +Z horizon travels −Z: {d}");
        assert!(l.validate("light[0]").is_ok(), "valid sun");
    }
}
