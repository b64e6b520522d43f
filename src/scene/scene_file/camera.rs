//! `[camera]`: the look-at camera, its lens and projection options, and its checks.

use super::checks::{check_direction, check_finite3};
use crate::scene::error::SceneErrorKind as K;
use crate::scene::types::*;
use glam::{Mat4, Vec3};
use serde::Deserialize;

/// `[camera]`: a look-at pinhole camera.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Eye position, m. Required.
    pub position: [f32; 3],
    /// Point looked at, m. Required.
    pub look_at: [f32; 3],
    /// Up vector (default +Y).
    pub up: Option<[f32; 3]>,
    /// Vertical field of view, degrees, in (0, 180) (default 40).
    pub yfov_deg: Option<f32>,
    /// `perspective` (default) or `equirect` (also `equirectangular`, `latlong`): a
    /// full-sphere lat-long panorama from `position` in world axes (`look_at` is then
    /// unused but still required).
    pub projection: Option<String>,
    /// Thin-lens aperture radius, m, ≥ 0 (0 = pinhole; default pinhole). Not with `f_number`.
    #[serde(rename = "aperture_radius")]
    pub aperture_radius_m: Option<f32>,
    /// Thin-lens aperture as an f-number N > 0 (radius = f / 2N). Not with `aperture_radius`.
    pub f_number: Option<f32>,
    /// Focal length for `f_number`, mm, > 0 (default: the full-frame equivalent of
    /// `yfov_deg`, f = 12 mm / tan(yfov/2)).
    pub focal_length_mm: Option<f32>,
    /// Distance to the plane in focus, m, > 0 (default: the distance to `look_at`).
    #[serde(rename = "focus_distance")]
    pub focus_distance_m: Option<f32>,
}

/// Lens and projection options of a `[camera]` section (already validated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraLensOptions {
    /// `projection = "equirect"`.
    pub equirect: bool,
    /// `aperture_radius` (m) or `f_number` (+ `focal_length_mm`); `None` = pinhole.
    pub aperture: Option<crate::camera::Aperture>,
    /// `focus_distance`, else the distance from `position` to `look_at`, m.
    pub focus_distance_m: f32,
}

/// Parses a camera projection name: `Some(true)` for the equirectangular names
/// (`equirect`, `equirectangular`, `latlong`, `lat-long`), `Some(false)` for `perspective`,
/// `None` otherwise (case-insensitive).
pub fn parse_equirect(name: &str) -> Option<bool> {
    match name.trim().to_ascii_lowercase().as_str() {
        "equirect" | "equirectangular" | "latlong" | "lat-long" => Some(true),
        "perspective" => Some(false),
        _ => None,
    }
}

impl CameraSection {
    /// The section's lens and projection options.
    pub fn lens_options(&self) -> CameraLensOptions {
        use crate::camera::Aperture;
        let aperture = match (self.aperture_radius_m, self.f_number) {
            (Some(r), _) => Some(Aperture::Radius(r)),
            (None, Some(n)) => Some(Aperture::FNumber {
                n,
                focal_length_m: self.focal_length_mm.map(|f| f * 1e-3),
            }),
            (None, None) => None,
        };
        let dist = (Vec3::from_array(self.look_at) - Vec3::from_array(self.position)).length();
        CameraLensOptions {
            equirect: self.projection.as_deref().and_then(parse_equirect).unwrap_or(false),
            aperture,
            focus_distance_m: self.focus_distance_m.unwrap_or(dist),
        }
    }
}

/// Default vertical field of view, degrees.
pub const DEFAULT_YFOV_DEG: f32 = 40.0;

impl CameraSection {
    /// As a camera (camera → world, looking down local −Z).
    pub fn to_camera_desc(&self) -> CameraDesc {
        let eye = Vec3::from_array(self.position);
        let target = Vec3::from_array(self.look_at);
        let up = self.up.map(Vec3::from_array).unwrap_or(Vec3::Y);
        // Camera → world basis: x = right, y = up, z = −forward (the camera looks down −Z).
        let f = (target - eye).normalize_or(Vec3::NEG_Z);
        let r = f.cross(up).normalize_or(Vec3::X);
        let u = r.cross(f);
        let transform =
            Mat4::from_cols(r.extend(0.0), u.extend(0.0), (-f).extend(0.0), eye.extend(1.0));
        let yfov = self.yfov_deg.unwrap_or(DEFAULT_YFOV_DEG).to_radians();
        CameraDesc {
            name: "scene camera".into(),
            projection: Projection::Perspective { yfov_rad: yfov, aspect: None },
            transform,
        }
    }
}

/// Checks on `[camera]` that serde's types cannot express.
pub(super) fn validate_camera(c: &CameraSection) -> Result<(), K> {
    check_finite3(c.position, "camera.position")?;
    check_finite3(c.look_at, "camera.look_at")?;
    let fwd = Vec3::from_array(c.look_at) - Vec3::from_array(c.position);
    if fwd.length_squared() == 0.0 {
        return Err(K::InvalidValue {
            key: "camera.look_at".into(),
            message: "equals camera.position".into(),
        });
    }
    if let Some(up) = c.up {
        check_direction(up, "camera.up")?;
        if fwd.normalize().cross(Vec3::from_array(up).normalize()).length_squared() < 1e-10 {
            return Err(K::InvalidValue {
                key: "camera.up".into(),
                message: "parallel to the view direction".into(),
            });
        }
    } else if fwd.normalize().cross(Vec3::Y).length_squared() < 1e-10 {
        return Err(K::InvalidValue {
            key: "camera.up".into(),
            message: "view is vertical: give an up vector".into(),
        });
    }
    if let Some(f) = c.yfov_deg {
        if !(f > 0.0 && f < 180.0) {
            return Err(K::InvalidValue {
                key: "camera.yfov_deg".into(),
                message: format!("{f} not in (0, 180)"),
            });
        }
    }
    let bad = |key: &str, message: String| K::InvalidValue { key: key.into(), message };
    if let Some(p) = &c.projection {
        if parse_equirect(p).is_none() {
            return Err(bad(
                "camera.projection",
                format!("unknown projection \"{p}\" (expected perspective or equirect)"),
            ));
        }
    }
    if c.aperture_radius_m.is_some() && c.f_number.is_some() {
        return Err(bad("camera.f_number", "give aperture_radius or f_number, not both".into()));
    }
    if c.focal_length_mm.is_some() && c.f_number.is_none() {
        return Err(bad("camera.focal_length_mm", "is only used with f_number".into()));
    }
    if let Some(r) = c.aperture_radius_m {
        if !(r.is_finite() && r >= 0.0) {
            return Err(bad("camera.aperture_radius", format!("{r} m must be finite and ≥ 0")));
        }
    }
    if let Some(n) = c.f_number {
        if !(n.is_finite() && n > 0.0) {
            return Err(bad("camera.f_number", format!("{n} must be finite and > 0")));
        }
    }
    if let Some(f) = c.focal_length_mm {
        if !(f.is_finite() && f > 0.0) {
            return Err(bad("camera.focal_length_mm", format!("{f} must be finite and > 0")));
        }
    }
    if let Some(d) = c.focus_distance_m {
        if d.is_nan() || d <= 0.0 {
            return Err(bad("camera.focus_distance", format!("{d} m must be > 0")));
        }
    }
    Ok(())
}
