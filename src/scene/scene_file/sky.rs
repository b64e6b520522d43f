//! `[sky]` and `[sun]`: the sky model and the sun position (checks shared with glTF scene
//! extras and the CLI flags, see [`crate::scene::sky_spec`]).

use crate::scene::error::SceneErrorKind as K;
use crate::scene::params::ParamError;
use crate::scene::sky_spec::{SKY_TOML_KEYS, SUN_TOML_KEYS, SkyParams, SunParams};
use crate::scene::types::*;

/// `[sky]`: which sky model and its parameters. A key the model does not use is an error.
/// The section deserialises straight into the shared [`SkyParams`], whose fields document
/// each key's range.
pub type SkySection = SkyParams;

fn sky_err(section: &str) -> impl Fn(ParamError) -> K + '_ {
    move |e| K::InvalidValue { key: format!("{section}.{}", e.key), message: e.message }
}

impl SkyParams {
    /// The `[sky]` section, validated (see [`crate::scene::sky_spec`]); error keys are
    /// `sky.<key>`.
    pub fn to_sky_desc(&self) -> Result<SkyDesc, K> {
        self.build(&SKY_TOML_KEYS).map_err(sky_err("sky"))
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
