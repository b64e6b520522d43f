//! Media from glTF node `extras` (Blender Custom Properties), and stray medium keys.

use super::kinds::{EXTRAS_KEYS, EXTRAS_MEDIUM_KEYS, MediumKind, PhaseKind, SpectrumValue};
use super::params::{MediumParams, MediumParts};
use crate::scene::params::{Extras, ParamError};
use crate::scene::types::*;
use std::path::PathBuf;

/// The medium described by glTF node `extras`, if they have a `participating_medium` key.
///
/// Returns `Ok(None)` when there is no such key, else the parts plus the extras keys that
/// are not medium keys (the caller warns about them). `resolve` turns a `grid_file` value
/// into a path (relative to the glTF file). Errors name the extras key.
pub fn medium_from_extras(
    extras: &serde_json::Value,
    resolve: impl Fn(&str) -> PathBuf,
) -> Result<Option<(MediumParts, Vec<String>)>, ParamError> {
    let Some(x) = Extras::of(extras) else { return Ok(None) };
    let k = &EXTRAS_KEYS;
    let kind_names = MediumKind::ALL.map(MediumKind::name).join(", ");
    let Some(kind) = x.text(k.kind, &format!("a string ({kind_names})"))? else {
        return Ok(None);
    };
    let kind = MediumKind::from_name(kind).ok_or_else(|| {
        ParamError::new(k.kind, format!("unknown medium kind \"{kind}\" (expected {kind_names})"))
    })?;
    let spectrum = |key: &str| -> Result<Option<SpectrumDesc>, ParamError> {
        match x.get(key) {
            None => Ok(None),
            Some(v) => serde_json::from_value::<SpectrumValue>(v.clone())
                .map(|s| Some(s.into()))
                .map_err(|_| {
                    ParamError::new(
                        key,
                        format!(
                            "expected a number, an [r, g, b] array or a [[nm, value], ...] \
                             table (m⁻¹), got {v}"
                        ),
                    )
                }),
        }
    };
    let names = PhaseKind::ALL.map(PhaseKind::name).join(", ");
    let phase = match x.text(k.phase, &format!("a string ({names})"))? {
        None => None,
        Some(s) => Some(PhaseKind::from_name(s).ok_or_else(|| {
            ParamError::new(k.phase, format!("unknown phase \"{s}\" (expected {names})"))
        })?),
    };
    let file = x.text(k.file, "a file name string")?.map(&resolve);
    let params = MediumParams {
        kind: Some(kind),
        sigma_s: spectrum(k.sigma_s)?,
        sigma_a: spectrum(k.sigma_a)?,
        visibility_m: x.num32(k.visibility_m)?,
        angstrom: x.num32(k.angstrom)?,
        albedo: x.num32(k.albedo)?,
        rayleigh: x.num32(k.rayleigh)?,
        phase,
        g: x.num32(k.g)?,
        droplet_um: x.num32(k.droplet)?,
        base_height_m: x.num32(k.base_height)?,
        scale_height_m: x.num32(k.scale_height)?,
        file,
        resolution: x.uint(k.resolution)?,
        seed: x.uint(k.seed)?,
        ..MediumParams::default()
    };
    let parts = params.build(k, true)?;
    let unknown =
        x.0.keys().filter(|key| !EXTRAS_MEDIUM_KEYS.contains(&key.as_str())).cloned().collect();
    Ok(Some((parts, unknown)))
}

/// Extras keys that look like medium keys on a node *without* `participating_medium`
/// (the user probably forgot it; the caller warns).
pub fn stray_medium_keys(extras: &serde_json::Value) -> Vec<String> {
    let Some(obj) = extras.as_object() else { return Vec::new() };
    if obj.contains_key("participating_medium") {
        return Vec::new();
    }
    obj.keys()
        .filter(|key| {
            matches!(
                key.as_str(),
                "sigma_s_per_m"
                    | "sigma_a_per_m"
                    | "visibility_m"
                    | "hg_g"
                    | "droplet_um"
                    | "scale_height_m"
            )
        })
        .cloned()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extras_keys_in_errors() {
        let v = serde_json::json!({"participating_medium": "homogeneous", "sigma_s_per_m": -1});
        let e = medium_from_extras(&v, |f: &str| PathBuf::from(f)).err();
        assert_eq!(e.map(|e| e.key), Some("sigma_s_per_m".to_string()), "extras key spelling");
        let v = serde_json::json!({"participating_medium": "fluffy", "sigma_s_per_m": 1});
        let e = medium_from_extras(&v, |f: &str| PathBuf::from(f)).err();
        assert!(
            e.as_ref()
                .is_some_and(|e| e.key == "participating_medium" && e.message.contains("fluffy")),
            "unknown kind: {e:?}"
        );
        let v = serde_json::json!(
            {"participating_medium": "homogeneous", "hg_g": "0.7", "sigma_s_per_m": 1}
        );
        let e = medium_from_extras(&v, |f: &str| PathBuf::from(f)).err();
        assert_eq!(e.map(|e| e.key), Some("hg_g".to_string()), "string where a number belongs");
        let v = serde_json::json!({"note": 1});
        assert_eq!(
            medium_from_extras(&v, |f: &str| PathBuf::from(f)),
            Ok(None),
            "not a medium node"
        );
        let v = serde_json::json!({"sigma_s_per_m": 1, "note": 1});
        assert_eq!(stray_medium_keys(&v), vec!["sigma_s_per_m".to_string()], "stray key");
    }
}
