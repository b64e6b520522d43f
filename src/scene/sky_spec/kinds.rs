//! Sky model names and how each syntax spells the sky and sun keys.

use crate::names::name_table;
use crate::scene::types::*;

/// Sky model names (every syntax).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkyModelKind {
    /// Preetham, Shirley & Smits 1999.
    Preetham,
    /// Perez et al. 1993 all-weather.
    Perez,
    /// Hošek & Wilkie 2012.
    HosekWilkie,
    /// Constant radiance.
    Uniform,
    /// A lat-long environment map.
    EnvMap,
    /// No sky.
    None,
    /// The physical atmosphere (spherical planet, Rayleigh + Mie + ozone).
    Physical,
}

// Names are case-insensitive with `_` and `-` equivalent, and `hosek` is accepted for
// `hosek-wilkie` (so `HOSEK_WILKIE`, `hosek_wilkie`, `Hosek` all work).
name_table!(
    SkyModelKind {
        Preetham => "preetham",
        Perez => "perez",
        HosekWilkie => "hosek-wilkie" | "hosek",
        Uniform => "uniform",
        EnvMap => "envmap",
        None => "none",
        Physical => "physical",
    },
    fold = |s: &str| s.trim().to_ascii_lowercase().replace('_', "-")
);

impl SkyModelKind {
    /// The kind of a model description.
    pub fn of(model: &SkyModelDesc) -> Self {
        match model {
            SkyModelDesc::Preetham => SkyModelKind::Preetham,
            SkyModelDesc::PerezClearness { .. } | SkyModelDesc::PerezIrradiance { .. } => {
                SkyModelKind::Perez
            }
            SkyModelDesc::HosekWilkie => SkyModelKind::HosekWilkie,
            SkyModelDesc::Uniform(_) => SkyModelKind::Uniform,
            SkyModelDesc::EnvMap { .. } => SkyModelKind::EnvMap,
            SkyModelDesc::None => SkyModelKind::None,
            SkyModelDesc::Physical => SkyModelKind::Physical,
        }
    }
}

/// "preetham, perez, hosek-wilkie (or hosek), uniform, envmap, none, physical".
pub(super) fn model_names() -> String {
    "preetham, perez, hosek-wilkie (or hosek), uniform, envmap, none, physical".into()
}

/// How one syntax spells each sky parameter.
#[derive(Clone, Copy, Debug)]
pub struct SkyKeyNames {
    /// Model key.
    pub model: &'static str,
    /// Turbidity key.
    pub turbidity: &'static str,
    /// Ground albedo key.
    pub ground_albedo: &'static str,
    /// Perez clearness ε key.
    pub clearness: &'static str,
    /// Perez brightness Δ key.
    pub brightness: &'static str,
    /// Perez direct-normal irradiance key.
    pub direct_normal: &'static str,
    /// Perez diffuse-horizontal irradiance key.
    pub diffuse_horizontal: &'static str,
    /// Uniform colour key.
    pub color: &'static str,
    /// Environment-map file key.
    pub path: &'static str,
    /// Environment-map scale key.
    pub scale: &'static str,
    /// Environment-map rotation key.
    pub rotation: &'static str,
}

/// Scene-file `[sky]` spelling.
pub const SKY_TOML_KEYS: SkyKeyNames = SkyKeyNames {
    model: "model",
    turbidity: "turbidity",
    ground_albedo: "ground_albedo",
    clearness: "clearness",
    brightness: "brightness",
    direct_normal: "direct_normal",
    diffuse_horizontal: "diffuse_horizontal",
    color: "color",
    path: "path",
    scale: "scale",
    rotation: "rotation_deg",
};

/// glTF scene-extras spelling (`turbidity` and `ground_albedo` as Blender scenes such as
/// fogfield.gltf write them; the rest prefixed `sky_`).
pub const SKY_EXTRAS_KEYS: SkyKeyNames = SkyKeyNames {
    model: "sky_model",
    turbidity: "turbidity",
    ground_albedo: "ground_albedo",
    clearness: "sky_clearness",
    brightness: "sky_brightness",
    direct_normal: "sky_direct_normal",
    diffuse_horizontal: "sky_diffuse_horizontal",
    color: "sky_color",
    path: "sky_envmap",
    scale: "sky_envmap_scale",
    rotation: "sky_envmap_rotation_deg",
};

/// Command-line spelling (model parameters are part of `--sky MODEL:ARGS`).
pub const SKY_FLAG_KEYS: SkyKeyNames = SkyKeyNames {
    model: "--sky",
    turbidity: "--turbidity",
    ground_albedo: "--albedo",
    clearness: "--sky",
    brightness: "--sky",
    direct_normal: "--sky",
    diffuse_horizontal: "--sky",
    color: "--sky",
    path: "--envmap",
    scale: "--envmap-scale",
    rotation: "--envmap-rotation",
};

/// How one syntax spells each sun parameter.
#[derive(Clone, Copy, Debug)]
pub struct SunKeyNames {
    /// Elevation key.
    pub elevation: &'static str,
    /// Azimuth key.
    pub azimuth: &'static str,
    /// Direction key.
    pub direction: &'static str,
    /// Date key.
    pub date: &'static str,
    /// Time-of-day (text) key.
    pub time_utc: &'static str,
    /// Time-of-day (hours) key.
    pub hour_utc: &'static str,
    /// Latitude key.
    pub latitude: &'static str,
    /// Longitude key.
    pub longitude: &'static str,
    /// Angular diameter key.
    pub angular_diameter: &'static str,
    /// Enabled key.
    pub enabled: &'static str,
}

/// Scene-file `[sun]` spelling.
pub const SUN_TOML_KEYS: SunKeyNames = SunKeyNames {
    elevation: "elevation_deg",
    azimuth: "azimuth_deg",
    direction: "direction",
    date: "date",
    time_utc: "time_utc",
    hour_utc: "hour_utc",
    latitude: "latitude",
    longitude: "longitude",
    angular_diameter: "angular_diameter_deg",
    enabled: "enabled",
};

/// glTF scene-extras spelling (`sun_` + the TOML key; the direction is
/// `sun_direction_yup`, towards the sun in the glTF Y-up world).
pub const SUN_EXTRAS_KEYS: SunKeyNames = SunKeyNames {
    elevation: "sun_elevation_deg",
    azimuth: "sun_azimuth_deg",
    direction: "sun_direction_yup",
    date: "sun_date",
    time_utc: "sun_time_utc",
    hour_utc: "sun_hour_utc",
    latitude: "sun_latitude",
    longitude: "sun_longitude",
    angular_diameter: "sun_angular_diameter_deg",
    enabled: "sun_enabled",
};

/// Command-line spelling. Only `--sun-elevation`, `--sun-azimuth` and `--no-sun` are
/// produced by [`sun_from_flags`](super::sun_from_flags); the other names are for completeness.
pub const SUN_FLAG_KEYS: SunKeyNames = SunKeyNames {
    elevation: "--sun-elevation",
    azimuth: "--sun-azimuth",
    direction: "--sun-direction",
    date: "--sun-date",
    time_utc: "--sun-time-utc",
    hour_utc: "--sun-hour-utc",
    latitude: "--sun-latitude",
    longitude: "--sun-longitude",
    angular_diameter: "--sun-angular-diameter",
    enabled: "--no-sun",
};

/// Every scene-extras key the glTF loader reads for the sky and sun.
pub const EXTRAS_SKY_KEYS: &[&str] = &[
    "sky_model",
    "turbidity",
    "ground_albedo",
    "sky_clearness",
    "sky_brightness",
    "sky_direct_normal",
    "sky_diffuse_horizontal",
    "sky_color",
    "sun_elevation_deg",
    "sun_azimuth_deg",
    "sun_direction_yup",
    "sun_date",
    "sun_time_utc",
    "sun_hour_utc",
    "sun_latitude",
    "sun_longitude",
    "sun_angular_diameter_deg",
    "sun_enabled",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_names_parse() {
        for (s, want) in [
            ("HOSEK_WILKIE", SkyModelKind::HosekWilkie),
            ("hosek", SkyModelKind::HosekWilkie),
            ("hosek-wilkie", SkyModelKind::HosekWilkie),
            ("hosek_wilkie", SkyModelKind::HosekWilkie),
            ("Preetham", SkyModelKind::Preetham),
            ("perez", SkyModelKind::Perez),
            ("uniform", SkyModelKind::Uniform),
            ("none", SkyModelKind::None),
        ] {
            assert_eq!(SkyModelKind::from_name(s), Some(want), "{s}");
        }
        assert_eq!(SkyModelKind::from_name("nishita"), None, "unknown");
        for k in SkyModelKind::ALL {
            assert_eq!(SkyModelKind::from_name(k.name()), Some(k), "round trip {k:?}");
        }
    }
}
