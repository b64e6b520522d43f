//! `[sky]` and `[sun]`: the sky model and the sun position (checks shared with glTF scene
//! extras and the CLI flags, see [`crate::scene::sky_spec`]).

use crate::scene::error::SceneErrorKind as K;
use crate::scene::sky_spec::{
    SKY_TOML_KEYS, SUN_TOML_KEYS, SkyError, SkyModelKind, SkyParams, SunParams,
};
use crate::scene::types::*;
use serde::Deserialize;

/// `[sky]`: which sky model and its parameters. A key the model does not use is an error.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkySection {
    /// Required: `preetham` | `perez` | `hosek-wilkie` (also `hosek`, `hosek_wilkie`;
    /// case-insensitive) | `uniform` | `none`.
    pub model: Option<String>,
    /// Preetham (fitted for [1.7, 10]) and Hošek–Wilkie ([1, 10]): finite and > 0; values
    /// outside the fitted range are accepted (the renderer clamps and warns). Default 3.
    pub turbidity: Option<f32>,
    /// Hošek–Wilkie only: ground albedo in [0, 1] (default 0.3).
    pub ground_albedo: Option<f32>,
    /// Perez: sky clearness ε ≥ 1 (with `brightness`).
    pub clearness: Option<f32>,
    /// Perez: sky brightness Δ ≥ 0 (with `clearness`).
    pub brightness: Option<f32>,
    /// Perez: direct normal irradiance, W/m², ≥ 0 (with `diffuse_horizontal`).
    pub direct_normal: Option<f32>,
    /// Perez: diffuse horizontal irradiance, W/m², ≥ 0 (with `direct_normal`).
    pub diffuse_horizontal: Option<f32>,
    /// Uniform (required there): linear RGB radiance in film units, each ≥ 0.
    pub color: Option<[f32; 3]>,
    /// Envmap (required there): the lat-long map, `.exr` or `.hdr`, relative to the scene
    /// file.
    pub path: Option<String>,
    /// Envmap: radiance multiplier, finite and ≥ 0 (default 1).
    pub scale: Option<f32>,
    /// Envmap: rotation about +Y in degrees (map azimuth φ appears at φ + rotation;
    /// default 0).
    pub rotation_deg: Option<f32>,
}

fn sky_err(section: &str) -> impl Fn(SkyError) -> K + '_ {
    move |e| K::InvalidValue { key: format!("{section}.{}", e.key), message: e.message }
}

impl SkySection {
    /// The sky, validated (see [`crate::scene::sky_spec`]); error keys are `sky.<key>`.
    pub fn to_sky_desc(&self) -> Result<SkyDesc, K> {
        let model = match self.model.as_deref() {
            None => None,
            Some(name) => Some(SkyModelKind::from_name(name).ok_or_else(|| K::InvalidValue {
                key: "sky.model".into(),
                message: format!(
                    "unknown sky model \"{name}\" (expected preetham, perez, hosek-wilkie, \
                     uniform, envmap or none)"
                ),
            })?),
        };
        SkyParams {
            model,
            turbidity: self.turbidity,
            ground_albedo: self.ground_albedo,
            clearness: self.clearness,
            brightness: self.brightness,
            direct_normal: self.direct_normal,
            diffuse_horizontal: self.diffuse_horizontal,
            color: self.color,
            path: self.path.clone(),
            scale: self.scale,
            rotation_deg: self.rotation_deg,
        }
        .build(&SKY_TOML_KEYS)
        .map_err(sky_err("sky"))
    }
}

/// `[sun]`: where the sun is. Exactly one position: `elevation_deg` (+ `azimuth_deg`),
/// `direction`, or `date` + `time_utc` / `hour_utc` + `latitude` + `longitude`; also
/// `angular_diameter_deg` and `enabled`. The section deserialises straight into the
/// shared [`SunParams`], whose fields document each key's range.
pub type SunSection = SunParams;

impl SunParams {
    /// The `[sun]` section, validated (see [`crate::scene::sky_spec`]); error keys are
    /// `sun.<key>`.
    pub fn to_sun_desc(&self) -> Result<SunDesc, K> {
        self.build(&SUN_TOML_KEYS).map_err(sky_err("sun"))
    }
}
