//! The sky and sun from glTF scene `extras` (Blender scene Custom Properties).

use super::EXTRAS_SUN_TOLERANCE_DEG;
use super::kinds::{EXTRAS_SKY_KEYS, SKY_EXTRAS_KEYS, SUN_EXTRAS_KEYS, SkyModelKind, model_names};
use super::sky::SkyParams;
use super::sun::{SunParams, sun_angles};
use crate::scene::params::{Extras, ParamError};
use crate::scene::types::*;
use glam::Vec3;

/// What [`sky_from_extras`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtrasSky {
    /// The sky.
    pub sky: SkyDesc,
    /// The sun, when any `sun_*` position key is given (`None`: no sun position in the
    /// extras).
    pub sun: Option<SunDesc>,
    /// Non-fatal notes for `SceneInfo::warnings` (ignored keys, inconsistent sun angles).
    pub warnings: Vec<String>,
}

/// The sky and sun described by glTF scene `extras` (Blender scene Custom Properties), if
/// they have a `sky_model` key.
///
/// Returns `Ok(None)` when there is no `sky_model` (see [`stray_sky_keys`] for the
/// warning). Keys: [`SKY_EXTRAS_KEYS`] and [`SUN_EXTRAS_KEYS`]. Unlike the scene file,
/// `sun_direction_yup` may come with `sun_elevation_deg` / `sun_azimuth_deg` (Blender
/// scripts often write both): the direction wins, the angles are still range-checked, and
/// a warning is added when they differ from it by more than [`EXTRAS_SUN_TOLERANCE_DEG`].
/// Other keys are ignored (Blender adds its own), except unknown `sky_*` / `sun_*` keys,
/// which are warned about (probably misspelt). Errors name the extras key.
pub fn sky_from_extras(extras: &serde_json::Value) -> Result<Option<ExtrasSky>, ParamError> {
    let Some(x) = Extras::of(extras) else { return Ok(None) };
    let sk = &SKY_EXTRAS_KEYS;
    let uk = &SUN_EXTRAS_KEYS;
    let Some(model) = x.text(sk.model, &format!("a string ({})", model_names()))? else {
        return Ok(None);
    };
    // The map path would be relative to the glTF file, which this parser does not know.
    if SkyModelKind::from_name(model) == Some(SkyModelKind::EnvMap) {
        return Err(ParamError::new(
            sk.model,
            "an envmap sky is not read from glTF extras: use a scene file `[sky] model = \"envmap\"` or --envmap FILE",
        ));
    }
    let sky = SkyParams {
        model: Some(model.to_string()),
        turbidity: x.num32(sk.turbidity)?,
        ground_albedo: x.num32(sk.ground_albedo)?,
        clearness: x.num32(sk.clearness)?,
        brightness: x.num32(sk.brightness)?,
        direct_normal_w_m2: x.num32(sk.direct_normal)?,
        diffuse_horizontal_w_m2: x.num32(sk.diffuse_horizontal)?,
        color: x.vec3(sk.color)?,
        ..SkyParams::default()
    }
    .build(sk)?;
    let text = |key: &str| x.text(key, "a string").map(|t| t.map(str::to_string));
    let mut sun_p = SunParams {
        elevation_deg: x.num32(uk.elevation)?,
        azimuth_deg: x.num32(uk.azimuth)?,
        direction: x.vec3(uk.direction)?,
        date: text(uk.date)?,
        time_utc: text(uk.time_utc)?,
        hour_utc: x.num(uk.hour_utc)?,
        latitude_deg: x.num(uk.latitude)?,
        longitude_deg: x.num(uk.longitude)?,
        angular_diameter_deg: x.num32(uk.angular_diameter)?,
        enabled: x.flag(uk.enabled)?,
    };
    let mut warnings = Vec::new();
    let has_angles = sun_p.elevation_deg.is_some() || sun_p.azimuth_deg.is_some();
    if let Some(d) = sun_p.direction
        && has_angles
    {
        // Check the angles on their own, then let the direction win.
        let angles_only = SunParams {
            elevation_deg: sun_p.elevation_deg,
            azimuth_deg: sun_p.azimuth_deg,
            ..SunParams::default()
        };
        angles_only.build(uk)?;
        let v = Vec3::from_array(d);
        if v.is_finite() && v.length_squared() > 0.0 {
            let (e, a) = sun_angles(v);
            let mut off = Vec::new();
            if let Some(want) = sun_p.elevation_deg
                && (want - e).abs() > EXTRAS_SUN_TOLERANCE_DEG
            {
                off.push(format!("{} = {want} (direction: {e:.2})", uk.elevation));
            }
            if let Some(want) = sun_p.azimuth_deg {
                let diff = (want - a + 180.0).rem_euclid(360.0) - 180.0;
                if diff.abs() > EXTRAS_SUN_TOLERANCE_DEG && e.abs() < 89.9 {
                    off.push(format!("{} = {want} (direction: {a:.2})", uk.azimuth));
                }
            }
            if !off.is_empty() {
                warnings.push(format!(
                    "scene extras: {} disagree with {}; the direction is used",
                    off.join(", "),
                    uk.direction
                ));
            }
        }
        sun_p.elevation_deg = None;
        sun_p.azimuth_deg = None;
    }
    let positioned = sun_p.elevation_deg.is_some()
        || sun_p.azimuth_deg.is_some()
        || sun_p.direction.is_some()
        || sun_p.date.is_some()
        || sun_p.time_utc.is_some()
        || sun_p.hour_utc.is_some()
        || sun_p.latitude_deg.is_some()
        || sun_p.longitude_deg.is_some();
    let sun = if positioned {
        Some(sun_p.build(uk)?)
    } else {
        if sun_p.angular_diameter_deg.is_some() || sun_p.enabled.is_some() {
            warnings.push(format!(
                "scene extras: {} / {} without a sun position ({}, {} or {}); ignored",
                uk.angular_diameter, uk.enabled, uk.direction, uk.elevation, uk.date
            ));
        }
        None
    };
    let unknown: Vec<&str> =
        x.0.keys()
            .map(String::as_str)
            .filter(|k| {
                (k.starts_with("sky_") || k.starts_with("sun_")) && !EXTRAS_SKY_KEYS.contains(k)
            })
            .collect();
    if !unknown.is_empty() {
        warnings.push(format!(
            "scene extras: {} are not sky/sun keys (misspelt?); ignored",
            unknown.join(", ")
        ));
    }
    Ok(Some(ExtrasSky { sky, sun, warnings }))
}

/// Sky/sun extras keys present *without* `sky_model` (the user probably forgot it; the
/// caller warns). Empty when `sky_model` is present or the extras are not an object.
pub fn stray_sky_keys(extras: &serde_json::Value) -> Vec<String> {
    let Some(obj) = extras.as_object() else { return Vec::new() };
    if obj.contains_key(SKY_EXTRAS_KEYS.model) {
        return Vec::new();
    }
    obj.keys()
        .filter(|k| {
            EXTRAS_SKY_KEYS.contains(&k.as_str()) || k.starts_with("sky_") || k.starts_with("sun_")
        })
        .cloned()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extras_cannot_name_an_envmap() {
        // glTF extras cannot resolve a map path: a clear error instead.
        let extras = serde_json::json!({ "sky_model": "envmap", "sky_envmap": "x.exr" });
        assert_eq!(sky_from_extras(&extras).err().map(|e| e.key), Some("sky_model".into()));
    }

    #[test]
    fn extras_direction_wins_and_warns() {
        let v = serde_json::json!({
            "sky_model": "hosek", "sun_direction_yup": [0.0, 1.0, 0.0], "sun_elevation_deg": 30.0,
            "sun_elevaton": 1, "sun_typo": 2, "blender_prop": 3
        });
        let r = sky_from_extras(&v);
        let r = r.as_ref().ok().and_then(Option::as_ref);
        assert!(
            r.is_some_and(|r| r.sun.as_ref().map(|s| &s.position)
                == Some(&SunPosition::Direction([0.0, 1.0, 0.0]))),
            "direction wins: {r:?}"
        );
        let w = r.map(|r| r.warnings.join(" | ")).unwrap_or_default();
        assert!(w.contains("disagree"), "inconsistent angles warned: {w}");
        assert!(w.contains("sun_typo") && !w.contains("blender_prop"), "stray keys: {w}");
        let v = serde_json::json!({"sky_model": "hosek", "sun_direction_yup": [0.0, 1.0, 0.0],
            "sun_elevation_deg": 95.0});
        let e = sky_from_extras(&v).err().map(|e| e.key);
        assert_eq!(e, Some("sun_elevation_deg".into()), "angles still checked");
        let v = serde_json::json!({"sky_model": 3});
        assert_eq!(sky_from_extras(&v).err().map(|e| e.key), Some("sky_model".into()), "type");
        let v = serde_json::json!({"sky_model": "none", "sun_enabled": 0, "sun_elevation_deg": 10});
        let r = sky_from_extras(&v).ok().flatten();
        assert!(r.is_some_and(|r| r.sun.is_some_and(|s| !s.enabled)), "0 = false");
        assert_eq!(
            stray_sky_keys(&serde_json::json!({"turbidity": 3, "x": 1})),
            vec!["turbidity".to_string()],
            "stray"
        );
        assert_eq!(sky_from_extras(&serde_json::json!({"turbidity": 3})), Ok(None), "no model");
    }
}
