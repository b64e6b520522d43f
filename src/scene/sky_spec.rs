//! Sky and sun as scenes describe them: one validator behind the three syntaxes that
//! produce a [`SkyDesc`] / [`SunDesc`] — scene-file `[sky]` / `[sun]` tables
//! (`scene_file`), glTF scene `extras` (Blender scene Custom Properties, `gltf`), and the
//! command-line flags (`--sky`, `--turbidity`, `--ground-albedo`, `--sun-elevation`,
//! `--sun-azimuth`, `--no-sun`).
//!
//! Each syntax fills a [`SkyParams`] / [`SunParams`] ("what the user gave", every field
//! `None` when not given) and calls `build`, which applies the range checks and the rules
//! below. Errors ([`SkyError`]) carry the key *as the user spelt it in that syntax* (a
//! [`SkyKeyNames`] / [`SunKeyNames`] table per syntax), so the caller only adds its prefix
//! (`sky.`, `scenes[0].extras.`).
//!
//! Sky rules:
//! - `model` is required: `preetham`, `perez`, `hosek-wilkie` (also `hosek`,
//!   `hosek_wilkie`; names are case-insensitive, so Blender's `HOSEK_WILKIE` works),
//!   `uniform`, `none`, `physical`;
//! - `turbidity` (Preetham, Hošek–Wilkie, physical): finite and > 0 (physical: absent =
//!   Bruneton's aerosols, given = Preetham's turbidity → aerosol mapping). Values outside the models'
//!   fitted ranges ([`PREETHAM_TURBIDITY_RANGE`], [`HOSEK_WILKIE_TURBIDITY_RANGE`]) are
//!   accepted; the renderer clamps them and warns. Absent = [`DEFAULT_TURBIDITY`];
//! - `ground_albedo` (Hošek–Wilkie, physical): [0, 1]; absent = [`DEFAULT_GROUND_ALBEDO`];
//! - Perez: exactly one pair, `clearness` ε ≥ 1 with `brightness` Δ ≥ 0, or
//!   `direct_normal` with `diffuse_horizontal` (W/m², ≥ 0);
//! - uniform: `color`, linear RGB in film units, each component finite and ≥ 0 (required);
//! - a key the chosen model does not use is an error (not silently ignored).
//!
//! Sun rules: exactly one position — `elevation_deg` ([−90, 90]) with optional
//! `azimuth_deg` (finite, default [`DEFAULT_SUN_AZIMUTH_DEG`]), or `direction` (towards the
//! sun, finite, non-zero; normalised), or `date` (`YYYY-MM-DD`, years
//! [`MIN_YEAR`]..=[`MAX_YEAR`]) + `time_utc` (`HH:MM` or `HH:MM:SS`) or `hour_utc`
//! ([0, 24)) + `latitude` ([−90, 90], degrees north) + `longitude` ([−180, 180], degrees
//! east). `angular_diameter_deg` in (0, [`MAX_SUN_ANGULAR_DIAMETER_DEG`]] (absent =
//! [`DEFAULT_SUN_ANGULAR_DIAMETER_DEG`], kept `None`), `enabled` default true.
//!
//! Conventions: +Y up; elevation e and azimuth a point along (cos e cos a, sin e,
//! cos e sin a), azimuth measured from +X toward +Z; north = −Z, east = +X.

use super::types::*;
use glam::Vec3;

/// Turbidity used when a scene gives none (dimensionless; a clear day).
pub const DEFAULT_TURBIDITY: f32 = 3.0;
/// Hošek–Wilkie ground albedo used when a scene gives none (dimensionless, [0, 1]).
pub const DEFAULT_GROUND_ALBEDO: f32 = 0.3;
/// Turbidity range the Preetham model was fitted for; outside it the renderer clamps.
pub const PREETHAM_TURBIDITY_RANGE: [f32; 2] = [1.7, 10.0];
/// Turbidity range of the Hošek–Wilkie tables; outside it the renderer clamps.
pub const HOSEK_WILKIE_TURBIDITY_RANGE: [f32; 2] = [1.0, 10.0];
/// The sun's mean apparent angular diameter seen from Earth, degrees.
pub const DEFAULT_SUN_ANGULAR_DIAMETER_DEG: f32 = 0.5358;
/// Largest sun angular diameter accepted, degrees.
pub const MAX_SUN_ANGULAR_DIAMETER_DEG: f32 = 20.0;
/// Sun azimuth when only an elevation is given, degrees (0 = towards +X).
pub const DEFAULT_SUN_AZIMUTH_DEG: f32 = 0.0;
/// Earliest year accepted in a sun `date` (range of the NREL solar-position algorithm).
pub const MIN_YEAR: i32 = -2000;
/// Latest year accepted in a sun `date`.
pub const MAX_YEAR: i32 = 6000;
/// A sun given twice in glTF extras (`sun_direction_yup` and `sun_elevation_deg` /
/// `sun_azimuth_deg`) is warned about when the two differ by more than this, degrees.
pub const EXTRAS_SUN_TOLERANCE_DEG: f32 = 0.5;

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

impl SkyModelKind {
    /// Every model, in documentation order.
    pub const ALL: [SkyModelKind; 7] = [
        SkyModelKind::Preetham,
        SkyModelKind::Perez,
        SkyModelKind::HosekWilkie,
        SkyModelKind::Uniform,
        SkyModelKind::EnvMap,
        SkyModelKind::None,
        SkyModelKind::Physical,
    ];

    /// The canonical lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            SkyModelKind::Preetham => "preetham",
            SkyModelKind::Perez => "perez",
            SkyModelKind::HosekWilkie => "hosek-wilkie",
            SkyModelKind::Uniform => "uniform",
            SkyModelKind::EnvMap => "envmap",
            SkyModelKind::None => "none",
            SkyModelKind::Physical => "physical",
        }
    }

    /// Parses a name: case-insensitive, `_` and `-` equivalent, `hosek` accepted for
    /// `hosek-wilkie` (so `HOSEK_WILKIE`, `hosek_wilkie`, `Hosek` all work). `None` when
    /// unknown.
    pub fn from_name(s: &str) -> Option<Self> {
        let n = s.trim().to_ascii_lowercase().replace('_', "-");
        if n == "hosek" {
            return Some(SkyModelKind::HosekWilkie);
        }
        Self::ALL.into_iter().find(|k| k.name() == n)
    }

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
fn model_names() -> String {
    "preetham, perez, hosek-wilkie (or hosek), uniform, envmap, none, physical".into()
}

/// A sky/sun error: the key (as spelt in the syntax at hand, without prefix) and what is
/// wrong (including the bad value).
#[derive(Clone, Debug, PartialEq)]
pub struct SkyError {
    /// The offending key, e.g. `turbidity`, `sun_elevation_deg`, `--sun-elevation`.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

impl SkyError {
    /// Builds an error for `key`.
    pub fn new(key: &str, message: impl Into<String>) -> Self {
        Self { key: key.to_string(), message: message.into() }
    }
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
    ground_albedo: "--ground-albedo",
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
/// produced by [`sun_from_flags`]; the other names are for completeness.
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

/// Sky parameters as a syntax gave them (`None` = not given), before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkyParams {
    /// Model (required by [`SkyParams::build`]).
    pub model: Option<SkyModelKind>,
    /// Turbidity (Preetham, Hošek–Wilkie), > 0.
    pub turbidity: Option<f32>,
    /// Ground albedo (Hošek–Wilkie), [0, 1].
    pub ground_albedo: Option<f32>,
    /// Perez sky clearness ε ≥ 1.
    pub clearness: Option<f32>,
    /// Perez sky brightness Δ ≥ 0.
    pub brightness: Option<f32>,
    /// Perez direct normal irradiance, W/m², ≥ 0.
    pub direct_normal: Option<f32>,
    /// Perez diffuse horizontal irradiance, W/m², ≥ 0.
    pub diffuse_horizontal: Option<f32>,
    /// Uniform sky colour, linear RGB film units, each ≥ 0.
    pub color: Option<[f32; 3]>,
    /// Environment map file (required for `envmap`), as written.
    pub path: Option<String>,
    /// Environment map radiance multiplier, finite and ≥ 0 (default 1).
    pub scale: Option<f32>,
    /// Environment map rotation about +Y, degrees, finite (default 0).
    pub rotation_deg: Option<f32>,
}

fn finite_at_least(key: &str, what: &str, v: f32, min: f32) -> Result<f32, SkyError> {
    if v.is_finite() && v >= min {
        Ok(v)
    } else {
        Err(SkyError::new(key, format!("{what} {v} must be finite and ≥ {min}")))
    }
}

impl SkyParams {
    /// Validates (see the module docs) and builds the sky. `turbidity` and
    /// `ground_albedo` stay `None` when not given (model defaults apply downstream).
    pub fn build(&self, k: &SkyKeyNames) -> Result<SkyDesc, SkyError> {
        let model = self.model.ok_or_else(|| {
            SkyError::new(k.model, format!("a sky needs a model ({})", model_names()))
        })?;
        let unused = |key: &str, given: bool| -> Result<(), SkyError> {
            if given {
                Err(SkyError::new(key, format!("is not used by the {} sky", model.name())))
            } else {
                Ok(())
            }
        };
        let turbid = matches!(
            model,
            SkyModelKind::Preetham | SkyModelKind::HosekWilkie | SkyModelKind::Physical
        );
        if turbid {
            if let Some(t) = self.turbidity
                && !(t.is_finite() && t > 0.0)
            {
                return Err(SkyError::new(
                    k.turbidity,
                    format!("turbidity {t} must be finite and > 0"),
                ));
            }
        } else {
            unused(k.turbidity, self.turbidity.is_some())?;
        }
        if matches!(model, SkyModelKind::HosekWilkie | SkyModelKind::Physical) {
            if let Some(a) = self.ground_albedo
                && !(0.0..=1.0).contains(&a)
            {
                return Err(SkyError::new(
                    k.ground_albedo,
                    format!("ground albedo {a} not in [0, 1]"),
                ));
            }
        } else {
            unused(k.ground_albedo, self.ground_albedo.is_some())?;
        }
        let pair1 = self.clearness.is_some() || self.brightness.is_some();
        let pair2 = self.direct_normal.is_some() || self.diffuse_horizontal.is_some();
        if model != SkyModelKind::Perez {
            unused(k.clearness, self.clearness.is_some())?;
            unused(k.brightness, self.brightness.is_some())?;
            unused(k.direct_normal, self.direct_normal.is_some())?;
            unused(k.diffuse_horizontal, self.diffuse_horizontal.is_some())?;
        }
        if model != SkyModelKind::Uniform {
            unused(k.color, self.color.is_some())?;
        }
        if model != SkyModelKind::EnvMap {
            unused(k.path, self.path.is_some())?;
            unused(k.scale, self.scale.is_some())?;
            unused(k.rotation, self.rotation_deg.is_some())?;
        }
        let model = match model {
            SkyModelKind::EnvMap => {
                let path = self.path.clone().filter(|p| !p.trim().is_empty()).ok_or_else(|| {
                    SkyError::new(k.path, "an envmap sky needs the map file (.exr or .hdr)")
                })?;
                let scale = self.scale.unwrap_or(1.0);
                if !(scale.is_finite() && scale >= 0.0) {
                    return Err(SkyError::new(
                        k.scale,
                        format!("scale {scale} must be finite and ≥ 0"),
                    ));
                }
                let rotation_deg = self.rotation_deg.unwrap_or(0.0);
                if !rotation_deg.is_finite() {
                    return Err(SkyError::new(
                        k.rotation,
                        format!("rotation {rotation_deg} must be finite (degrees)"),
                    ));
                }
                SkyModelDesc::EnvMap { path: path.into(), scale, rotation_deg }
            }
            SkyModelKind::Preetham => SkyModelDesc::Preetham,
            SkyModelKind::HosekWilkie => SkyModelDesc::HosekWilkie,
            SkyModelKind::None => SkyModelDesc::None,
            SkyModelKind::Physical => SkyModelDesc::Physical,
            SkyModelKind::Uniform => {
                let c = self.color.ok_or_else(|| {
                    SkyError::new(
                        k.color,
                        "a uniform sky needs a colour (linear RGB, e.g. [0.5, 0.6, 0.8])",
                    )
                })?;
                if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
                    return Err(SkyError::new(
                        k.color,
                        format!("colour {c:?}: each component must be finite and ≥ 0"),
                    ));
                }
                SkyModelDesc::Uniform(c)
            }
            SkyModelKind::Perez => match (pair1, pair2) {
                (true, true) => {
                    let key = if self.direct_normal.is_some() {
                        k.direct_normal
                    } else {
                        k.diffuse_horizontal
                    };
                    return Err(SkyError::new(
                        key,
                        "give either clearness + brightness or direct_normal + \
                         diffuse_horizontal, not both",
                    ));
                }
                (false, false) => {
                    return Err(SkyError::new(
                        k.clearness,
                        "a perez sky needs clearness + brightness (ε ≥ 1, Δ ≥ 0) or \
                         direct_normal + diffuse_horizontal (W/m²)",
                    ));
                }
                (true, false) => {
                    let e = self.clearness.ok_or_else(|| {
                        SkyError::new(k.clearness, "clearness ε is required with brightness")
                    })?;
                    let d = self.brightness.ok_or_else(|| {
                        SkyError::new(k.brightness, "brightness Δ is required with clearness")
                    })?;
                    SkyModelDesc::PerezClearness {
                        epsilon: finite_at_least(k.clearness, "clearness ε", e, 1.0)?,
                        delta: finite_at_least(k.brightness, "brightness Δ", d, 0.0)?,
                    }
                }
                (false, true) => {
                    let n = self.direct_normal.ok_or_else(|| {
                        SkyError::new(
                            k.direct_normal,
                            "direct_normal is required with diffuse_horizontal",
                        )
                    })?;
                    let h = self.diffuse_horizontal.ok_or_else(|| {
                        SkyError::new(
                            k.diffuse_horizontal,
                            "diffuse_horizontal is required with direct_normal",
                        )
                    })?;
                    SkyModelDesc::PerezIrradiance {
                        direct_normal_w_m2: finite_at_least(
                            k.direct_normal,
                            "direct normal irradiance (W/m²)",
                            n,
                            0.0,
                        )?,
                        diffuse_horizontal_w_m2: finite_at_least(
                            k.diffuse_horizontal,
                            "diffuse horizontal irradiance (W/m²)",
                            h,
                            0.0,
                        )?,
                    }
                }
            },
        };
        Ok(SkyDesc { model, turbidity: self.turbidity, ground_albedo: self.ground_albedo })
    }
}

/// Sun parameters as a syntax gave them (`None` = not given), before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SunParams {
    /// Elevation above the horizon, degrees, [−90, 90].
    pub elevation_deg: Option<f32>,
    /// Azimuth from +X toward +Z, degrees (finite).
    pub azimuth_deg: Option<f32>,
    /// Direction towards the sun (any non-zero length).
    pub direction: Option<[f32; 3]>,
    /// Date, `YYYY-MM-DD` (Gregorian).
    pub date: Option<String>,
    /// UTC time of day, `HH:MM` or `HH:MM:SS`.
    pub time_utc: Option<String>,
    /// UTC time of day in hours, [0, 24).
    pub hour_utc: Option<f64>,
    /// Latitude, degrees north, [−90, 90].
    pub latitude_deg: Option<f64>,
    /// Longitude, degrees east, [−180, 180].
    pub longitude_deg: Option<f64>,
    /// Apparent angular diameter, degrees, (0, 20].
    pub angular_diameter_deg: Option<f32>,
    /// False: sky without its sun (default true).
    pub enabled: Option<bool>,
}

/// Parses `YYYY-MM-DD` (Gregorian calendar; a leading `-` for years before 1 CE) into
/// (year, month, day), checking the month and the day within the month.
pub fn parse_date(s: &str) -> Result<(i32, u32, u32), String> {
    let t = s.trim();
    let (neg, body) = match t.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, t),
    };
    let parts: Vec<&str> = body.split('-').collect();
    let digits = |p: &str| !p.is_empty() && p.chars().all(|c| c.is_ascii_digit());
    let [y, m, d] = parts.as_slice() else {
        return Err(format!("\"{s}\" is not a date YYYY-MM-DD"));
    };
    if !(digits(y) && y.len() <= 5 && digits(m) && m.len() == 2 && digits(d) && d.len() == 2) {
        return Err(format!("\"{s}\" is not a date YYYY-MM-DD"));
    }
    let bad = || format!("\"{s}\" is not a date YYYY-MM-DD");
    let year: i32 = y.parse().map_err(|_| bad())?;
    let year = if neg { -year } else { year };
    let month: u32 = m.parse().map_err(|_| bad())?;
    let day: u32 = d.parse().map_err(|_| bad())?;
    if !(MIN_YEAR..=MAX_YEAR).contains(&year) {
        return Err(format!("\"{s}\": year {year} not in {MIN_YEAR}..={MAX_YEAR}"));
    }
    if !(1..=12).contains(&month) {
        return Err(format!("\"{s}\": month {month} not in 1..=12"));
    }
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let days = match month {
        2 if leap => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    };
    if !(1..=days).contains(&day) {
        return Err(format!("\"{s}\": day {day} not in 1..={days} for month {month}"));
    }
    Ok((year, month, day))
}

/// Parses `HH:MM` or `HH:MM:SS` (seconds may have a fraction) into hours in [0, 24).
pub fn parse_time(s: &str) -> Result<f64, String> {
    let bad = || format!("\"{s}\" is not a time HH:MM or HH:MM:SS (UTC)");
    let parts: Vec<&str> = s.trim().split(':').collect();
    let int = |p: &str| -> Result<u32, String> {
        if p.len() == 2 && p.chars().all(|c| c.is_ascii_digit()) {
            p.parse().map_err(|_| bad())
        } else {
            Err(bad())
        }
    };
    let (h, m, sec) = match parts.as_slice() {
        [h, m] => (int(h)?, int(m)?, 0.0),
        [h, m, sec] => {
            let whole = sec.split('.').next().unwrap_or("");
            if whole.len() != 2 || !sec.chars().all(|c| c.is_ascii_digit() || c == '.') {
                return Err(bad());
            }
            (int(h)?, int(m)?, sec.parse::<f64>().map_err(|_| bad())?)
        }
        _ => return Err(bad()),
    };
    if h > 23 || m > 59 || !(0.0..60.0).contains(&sec) {
        return Err(format!("\"{s}\": need 00:00 ≤ time < 24:00 (minutes and seconds < 60)"));
    }
    Ok(h as f64 + m as f64 / 60.0 + sec / 3600.0)
}

/// Unit direction towards a sun at elevation `e` and azimuth `a`, degrees.
pub fn sun_direction(elevation_deg: f32, azimuth_deg: f32) -> Vec3 {
    let (e, a) = (elevation_deg.to_radians(), azimuth_deg.to_radians());
    Vec3::new(e.cos() * a.cos(), e.sin(), e.cos() * a.sin())
}

/// (elevation, azimuth) in degrees of a direction towards the sun (need not be unit; zero
/// or non-finite gives NaNs). The azimuth is in (−180, 180], 0 when the sun is at a pole.
pub fn sun_angles(direction: Vec3) -> (f32, f32) {
    let d = direction.normalize();
    let e = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let a = if d.x == 0.0 && d.z == 0.0 { 0.0 } else { d.z.atan2(d.x).to_degrees() };
    (e, a)
}

impl SunParams {
    /// Validates (see the module docs) and builds the sun.
    pub fn build(&self, k: &SunKeyNames) -> Result<SunDesc, SkyError> {
        let angles = self.elevation_deg.is_some() || self.azimuth_deg.is_some();
        let geo = self.date.is_some()
            || self.time_utc.is_some()
            || self.hour_utc.is_some()
            || self.latitude_deg.is_some()
            || self.longitude_deg.is_some();
        let geo_key = if self.date.is_some() {
            k.date
        } else if self.time_utc.is_some() {
            k.time_utc
        } else if self.hour_utc.is_some() {
            k.hour_utc
        } else if self.latitude_deg.is_some() {
            k.latitude
        } else {
            k.longitude
        };
        let forms: Vec<&str> = [
            (angles, if self.elevation_deg.is_some() { k.elevation } else { k.azimuth }),
            (self.direction.is_some(), k.direction),
            (geo, geo_key),
        ]
        .into_iter()
        .filter_map(|(given, key)| given.then_some(key))
        .collect();
        let position = match forms.as_slice() {
            [] => {
                return Err(SkyError::new(
                    k.elevation,
                    format!(
                        "a sun needs a position: {} (with optional {}), {}, or {} + {} (or {}) \
                         + {} + {}",
                        k.elevation,
                        k.azimuth,
                        k.direction,
                        k.date,
                        k.time_utc,
                        k.hour_utc,
                        k.latitude,
                        k.longitude
                    ),
                ));
            }
            [first, second, ..] => {
                return Err(SkyError::new(
                    second,
                    format!("conflicts with `{first}`: give exactly one sun position"),
                ));
            }
            [_] if angles => {
                let e = self.elevation_deg.ok_or_else(|| {
                    SkyError::new(k.elevation, format!("required with {}", k.azimuth))
                })?;
                if !(-90.0..=90.0).contains(&e) {
                    return Err(SkyError::new(
                        k.elevation,
                        format!("elevation {e}° not in [-90, 90]"),
                    ));
                }
                let a = self.azimuth_deg.unwrap_or(DEFAULT_SUN_AZIMUTH_DEG);
                if !a.is_finite() {
                    return Err(SkyError::new(k.azimuth, format!("azimuth {a} must be finite")));
                }
                SunPosition::Angles { elevation_deg: e, azimuth_deg: a }
            }
            [_] if self.direction.is_some() => {
                let d = self.direction.unwrap_or_default();
                let v = Vec3::from_array(d);
                let n = v.try_normalize().filter(|_| v.is_finite()).ok_or_else(|| {
                    SkyError::new(k.direction, format!("{d:?} must be finite and non-zero"))
                })?;
                SunPosition::Direction(n.to_array())
            }
            [_] => {
                let date = self.date.as_deref().ok_or_else(|| {
                    SkyError::new(
                        k.date,
                        format!(
                            "required with {} / {} / {} / {}",
                            k.time_utc, k.hour_utc, k.latitude, k.longitude
                        ),
                    )
                })?;
                let (year, month, day) = parse_date(date).map_err(|m| SkyError::new(k.date, m))?;
                let hour_utc = match (self.time_utc.as_deref(), self.hour_utc) {
                    (Some(_), Some(_)) => {
                        return Err(SkyError::new(
                            k.hour_utc,
                            format!("conflicts with `{}`: give one of them", k.time_utc),
                        ));
                    }
                    (None, None) => {
                        return Err(SkyError::new(
                            k.time_utc,
                            format!("required with {} (or give {})", k.date, k.hour_utc),
                        ));
                    }
                    (Some(t), None) => parse_time(t).map_err(|m| SkyError::new(k.time_utc, m))?,
                    (None, Some(h)) => {
                        if !(h.is_finite() && (0.0..24.0).contains(&h)) {
                            return Err(SkyError::new(
                                k.hour_utc,
                                format!("{h} h must be finite and in [0, 24)"),
                            ));
                        }
                        h
                    }
                };
                let coord = |key: &str, v: Option<f64>, max: f64, what: &str| {
                    let v = v.ok_or_else(|| {
                        SkyError::new(key, format!("required with {} ({what})", k.date))
                    })?;
                    if v.is_finite() && (-max..=max).contains(&v) {
                        Ok(v)
                    } else {
                        Err(SkyError::new(key, format!("{v}° not in [-{max}, {max}] ({what})")))
                    }
                };
                SunPosition::Geographic {
                    year,
                    month,
                    day,
                    hour_utc,
                    latitude_deg: coord(k.latitude, self.latitude_deg, 90.0, "degrees north")?,
                    longitude_deg: coord(k.longitude, self.longitude_deg, 180.0, "degrees east")?,
                }
            }
        };
        if let Some(d) = self.angular_diameter_deg
            && !(d.is_finite() && d > 0.0 && d <= MAX_SUN_ANGULAR_DIAMETER_DEG)
        {
            return Err(SkyError::new(
                k.angular_diameter,
                format!("{d}° not in (0, {MAX_SUN_ANGULAR_DIAMETER_DEG}]"),
            ));
        }
        Ok(SunDesc {
            position,
            angular_diameter_deg: self.angular_diameter_deg,
            enabled: self.enabled.unwrap_or(true),
        })
    }
}

// ------------------------------------------------------------------ glTF scene extras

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
pub fn sky_from_extras(extras: &serde_json::Value) -> Result<Option<ExtrasSky>, SkyError> {
    let Some(obj) = extras.as_object() else { return Ok(None) };
    let Some(model_v) = obj.get(SKY_EXTRAS_KEYS.model) else { return Ok(None) };
    let sk = &SKY_EXTRAS_KEYS;
    let uk = &SUN_EXTRAS_KEYS;
    let model = match model_v.as_str() {
        // The map path would be relative to the glTF file, which this parser does not know.
        Some(s) if SkyModelKind::from_name(s) == Some(SkyModelKind::EnvMap) => {
            return Err(SkyError::new(
                sk.model,
                "an envmap sky is not read from glTF extras: use a scene file `[sky] model = \"envmap\"` or --envmap FILE",
            ));
        }
        Some(s) => SkyModelKind::from_name(s).ok_or_else(|| {
            SkyError::new(
                sk.model,
                format!("unknown sky model \"{s}\" (expected {})", model_names()),
            )
        })?,
        None => {
            return Err(SkyError::new(
                sk.model,
                format!("expected a string ({}), got {model_v}", model_names()),
            ));
        }
    };
    let num = |key: &str| -> Result<Option<f64>, SkyError> {
        match obj.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| SkyError::new(key, format!("expected a number, got {v}"))),
        }
    };
    let num32 = |key: &str| num(key).map(|v| v.map(|x| x as f32));
    let text = |key: &str| -> Result<Option<String>, SkyError> {
        match obj.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_str()
                .map(|s| Some(s.to_string()))
                .ok_or_else(|| SkyError::new(key, format!("expected a string, got {v}"))),
        }
    };
    let vec3 = |key: &str| -> Result<Option<[f32; 3]>, SkyError> {
        match obj.get(key) {
            None => Ok(None),
            Some(v) => match v.as_array().map(Vec::as_slice) {
                Some([x, y, z]) => match (x.as_f64(), y.as_f64(), z.as_f64()) {
                    (Some(x), Some(y), Some(z)) => Ok(Some([x as f32, y as f32, z as f32])),
                    _ => Err(SkyError::new(key, format!("expected 3 numbers, got {v}"))),
                },
                _ => Err(SkyError::new(key, format!("expected an array of 3 numbers, got {v}"))),
            },
        }
    };
    // Blender writes boolean Custom Properties as true/false (older versions: 1/0).
    let flag = |key: &str| -> Result<Option<bool>, SkyError> {
        match obj.get(key) {
            None => Ok(None),
            Some(serde_json::Value::Bool(b)) => Ok(Some(*b)),
            Some(v) if v.as_f64() == Some(0.0) => Ok(Some(false)),
            Some(v) if v.as_f64() == Some(1.0) => Ok(Some(true)),
            Some(v) => Err(SkyError::new(key, format!("expected true/false (or 1/0), got {v}"))),
        }
    };
    let sky = SkyParams {
        model: Some(model),
        turbidity: num32(sk.turbidity)?,
        ground_albedo: num32(sk.ground_albedo)?,
        clearness: num32(sk.clearness)?,
        brightness: num32(sk.brightness)?,
        direct_normal: num32(sk.direct_normal)?,
        diffuse_horizontal: num32(sk.diffuse_horizontal)?,
        color: vec3(sk.color)?,
        ..SkyParams::default()
    }
    .build(sk)?;
    let mut sun_p = SunParams {
        elevation_deg: num32(uk.elevation)?,
        azimuth_deg: num32(uk.azimuth)?,
        direction: vec3(uk.direction)?,
        date: text(uk.date)?,
        time_utc: text(uk.time_utc)?,
        hour_utc: num(uk.hour_utc)?,
        latitude_deg: num(uk.latitude)?,
        longitude_deg: num(uk.longitude)?,
        angular_diameter_deg: num32(uk.angular_diameter)?,
        enabled: flag(uk.enabled)?,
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
    let unknown: Vec<&str> = obj
        .keys()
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

// ------------------------------------------------------------------ command line

/// Parses `--sky` model text into parameters: `NAME` or `NAME:ARGS`.
fn model_params(spec: &str) -> Result<SkyParams, String> {
    let (head, args) = match spec.split_once(':') {
        Some((h, a)) => (h.trim(), Some(a.trim())),
        None => (spec.trim(), None),
    };
    let bad = |m: String| format!("--sky `{spec}`: {m}");
    let model = SkyModelKind::from_name(head)
        .ok_or_else(|| bad(format!("unknown sky model \"{head}\" (expected {})", model_names())))?;
    let mut p = SkyParams { model: Some(model), ..SkyParams::default() };
    let number = |s: &str| -> Result<f32, String> {
        match s.trim().parse::<f32>() {
            Ok(x) => Ok(x),
            Err(_) => Err(bad(format!("`{}` is not a number", s.trim()))),
        }
    };
    match (model, args) {
        (SkyModelKind::Uniform, None) | (SkyModelKind::Uniform, Some("")) => {
            return Err(bad("a uniform sky needs a colour: uniform:R,G,B (e.g. \
                 uniform:0.5,0.6,0.8) or uniform:V (grey)"
                .into()));
        }
        (SkyModelKind::Uniform, Some(a)) => {
            let parts: Vec<&str> = a.split(',').collect();
            p.color = Some(match parts.as_slice() {
                [v] => [number(v)?; 3],
                [r, g, b] => [number(r)?, number(g)?, number(b)?],
                _ => return Err(bad("expected uniform:R,G,B or uniform:V".into())),
            });
        }
        (SkyModelKind::Perez, None) | (SkyModelKind::Perez, Some("")) => {
            return Err(bad("a perez sky needs perez:CLEARNESS,BRIGHTNESS (e.g. perez:1.8,0.2) \
                 or perez:direct_normal=W,diffuse_horizontal=W"
                .into()));
        }
        (SkyModelKind::Perez, Some(a)) => {
            let parts: Vec<&str> = a.split(',').map(str::trim).collect();
            if parts.iter().all(|s| !s.contains('=')) {
                let [e, d] = parts.as_slice() else {
                    return Err(bad("expected perez:CLEARNESS,BRIGHTNESS".into()));
                };
                p.clearness = Some(number(e)?);
                p.brightness = Some(number(d)?);
            } else {
                for item in parts {
                    let Some((key, v)) = item.split_once('=') else {
                        return Err(bad(format!("`{item}`: expected key=value")));
                    };
                    let slot = match key.trim() {
                        "clearness" => &mut p.clearness,
                        "brightness" => &mut p.brightness,
                        "direct_normal" => &mut p.direct_normal,
                        "diffuse_horizontal" => &mut p.diffuse_horizontal,
                        other => {
                            return Err(bad(format!(
                                "unknown key `{other}` (clearness, brightness, direct_normal, \
                                 diffuse_horizontal)"
                            )));
                        }
                    };
                    if slot.is_some() {
                        return Err(bad(format!("`{}` given twice", key.trim())));
                    }
                    *slot = Some(number(v)?);
                }
            }
        }
        (SkyModelKind::EnvMap, a) => {
            p.path = a.filter(|a| !a.is_empty()).map(str::to_string);
            if p.path.is_none() {
                return Err(bad("an envmap sky needs a file: envmap:FILE or --envmap FILE".into()));
            }
        }
        (_, Some(a)) if !a.is_empty() => {
            return Err(bad(format!("the {} sky takes no parameters", model.name())));
        }
        _ => {}
    }
    Ok(p)
}

/// Parses a `--sky` value into a model: `preetham`, `hosek-wilkie` (`hosek`,
/// `hosek_wilkie`; case-insensitive), `none`, `uniform:R,G,B` (linear RGB film units, each
/// ≥ 0; `uniform:V` = grey), `perez:CLEARNESS,BRIGHTNESS` (ε ≥ 1, Δ ≥ 0) or
/// `perez:direct_normal=W,diffuse_horizontal=W` (W/m², ≥ 0; also `clearness=`,
/// `brightness=`). Errors are one line naming `--sky` and quoting the value.
pub fn parse_sky_model(name: &str) -> Result<SkyModelDesc, String> {
    let p = model_params(name)?;
    p.build(&SKY_FLAG_KEYS).map(|s| s.model).map_err(|e| format!("--sky `{name}`: {}", e.message))
}

/// The sky the command-line flags ask for: `--sky MODEL` (see [`parse_sky_model`]),
/// `--turbidity T` (Preetham, Hošek–Wilkie; > 0) and `--ground-albedo A` (Hošek–Wilkie;
/// [0, 1]). `Ok(None)` when no flag is given. `--turbidity` / `--ground-albedo` without
/// `--sky` are an error (the model they apply to must be explicit), as is a flag the model
/// does not use. Errors name the flag.
pub fn sky_from_flags(
    model: Option<&str>,
    turbidity: Option<f32>,
    albedo: Option<f32>,
) -> Result<Option<SkyDesc>, String> {
    let k = &SKY_FLAG_KEYS;
    let Some(spec) = model else {
        return match (turbidity, albedo) {
            (None, None) => Ok(None),
            (t, _) => {
                let flag = if t.is_some() { k.turbidity } else { k.ground_albedo };
                Err(format!("{flag}: needs --sky MODEL (e.g. --sky hosek-wilkie)"))
            }
        };
    };
    let p = SkyParams { turbidity, ground_albedo: albedo, ..model_params(spec)? };
    p.build(k).map(Some).map_err(|e| {
        if e.key == k.model {
            format!("--sky `{spec}`: {}", e.message)
        } else {
            format!("{}: {}", e.key, e.message)
        }
    })
}

/// The sun the command-line flags ask for: `--sun-elevation E` (degrees, [−90, 90]),
/// `--sun-azimuth A` (degrees from +X toward +Z, default 0; needs `--sun-elevation`),
/// `--no-sun` (render the sky without its sun; needs `--sun-elevation`, because the sky
/// still needs a sun position — a caller that only wants to switch off a sun it already
/// has should set `SunDesc::enabled = false` itself). `Ok(None)` when no flag is given.
/// Errors name the flag.
pub fn sun_from_flags(
    elevation_deg: Option<f32>,
    azimuth_deg: Option<f32>,
    no_sun: bool,
) -> Result<Option<SunDesc>, String> {
    let k = &SUN_FLAG_KEYS;
    if elevation_deg.is_none() && azimuth_deg.is_none() {
        return if no_sun {
            Err(format!(
                "{}: needs {} (the sky still needs a sun position)",
                k.enabled, k.elevation
            ))
        } else {
            Ok(None)
        };
    }
    let p =
        SunParams { elevation_deg, azimuth_deg, enabled: Some(!no_sun), ..SunParams::default() };
    p.build(k).map(Some).map_err(|e| format!("{}: {}", e.key, e.message))
}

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

    #[test]
    fn envmap_rules() {
        let k = &SKY_TOML_KEYS;
        let env = SkyParams {
            model: Some(SkyModelKind::EnvMap),
            path: Some("sky.exr".into()),
            ..Default::default()
        };
        assert_eq!(
            env.build(k).map(|d| d.model),
            Ok(SkyModelDesc::EnvMap { path: "sky.exr".into(), scale: 1.0, rotation_deg: 0.0 }),
            "defaults"
        );
        let err = |p: SkyParams| p.build(k).err().map(|e| e.key);
        assert_eq!(err(SkyParams { path: None, ..env.clone() }), Some("path".into()), "path");
        assert_eq!(err(SkyParams { scale: Some(-1.0), ..env.clone() }), Some("scale".into()));
        assert_eq!(
            err(SkyParams { rotation_deg: Some(f32::NAN), ..env.clone() }),
            Some("rotation_deg".into())
        );
        assert_eq!(
            err(SkyParams { turbidity: Some(3.0), ..env.clone() }),
            Some("turbidity".into())
        );
        let pr = SkyParams { model: Some(SkyModelKind::Preetham), ..Default::default() };
        assert_eq!(err(SkyParams { path: Some("x.exr".into()), ..pr }), Some("path".into()));
        // glTF extras cannot resolve a map path: a clear error instead.
        let extras = serde_json::json!({ "sky_model": "envmap", "sky_envmap": "x.exr" });
        assert_eq!(sky_from_extras(&extras).err().map(|e| e.key), Some("sky_model".into()));
        // --sky envmap:FILE is the flag form of the same.
        assert_eq!(
            parse_sky_model("envmap:a.hdr"),
            Ok(SkyModelDesc::EnvMap { path: "a.hdr".into(), scale: 1.0, rotation_deg: 0.0 })
        );
        assert!(parse_sky_model("envmap").is_err(), "envmap needs a file");
    }

    #[test]
    fn dates_and_times() {
        assert_eq!(parse_date("2024-06-21"), Ok((2024, 6, 21)), "plain");
        assert_eq!(parse_date("2024-02-29"), Ok((2024, 2, 29)), "leap day");
        assert!(parse_date("2023-02-29").is_err(), "not a leap year");
        assert!(parse_date("1900-02-29").is_err(), "century not leap");
        assert!(parse_date("2024-13-01").is_err_and(|e| e.contains("month 13")), "month");
        assert!(parse_date("2024-04-31").is_err(), "April has 30 days");
        assert!(parse_date("2024/06/21").is_err(), "separator");
        assert!(parse_date("9999-01-01").is_err(), "year range");
        assert!(parse_date("").is_err(), "empty");
        assert_eq!(parse_time("12:30"), Ok(12.5), "HH:MM");
        assert_eq!(parse_time("06:00:36"), Ok(6.01), "HH:MM:SS");
        assert!(parse_time("24:00").is_err(), "24:00");
        assert!(parse_time("12:60").is_err(), "minutes");
        assert!(parse_time("1:30").is_err(), "two digits");
        assert!(parse_time("12:30:6x").is_err(), "junk");
    }

    #[test]
    fn angles_round_trip() {
        let d = sun_direction(20.0, -55.0);
        let (e, a) = sun_angles(d);
        // f32 trig: 1e-3 degrees covers the rounding.
        assert!((e - 20.0).abs() < 1e-3 && (a + 55.0).abs() < 1e-3, "({e}, {a})");
        let (e, a) = sun_angles(Vec3::Y);
        assert!((e - 90.0).abs() < 1e-4 && a == 0.0, "zenith ({e}, {a})");
    }

    #[test]
    fn sky_rules() {
        let k = &SKY_TOML_KEYS;
        let hw = SkyParams { model: Some(SkyModelKind::HosekWilkie), ..Default::default() };
        assert_eq!(
            hw.build(k),
            Ok(SkyDesc { model: SkyModelDesc::HosekWilkie, turbidity: None, ground_albedo: None }),
            "defaults stay None"
        );
        let err = |p: SkyParams| p.build(k).err().map(|e| e.key);
        assert_eq!(err(SkyParams::default()), Some("model".into()), "model required");
        assert_eq!(
            err(SkyParams { turbidity: Some(0.0), ..hw.clone() }),
            Some("turbidity".into()),
            "turbidity 0"
        );
        assert_eq!(
            err(SkyParams { turbidity: Some(f32::NAN), ..hw.clone() }),
            Some("turbidity".into()),
            "turbidity NaN"
        );
        assert!(
            SkyParams { turbidity: Some(12.0), ..hw.clone() }.build(k).is_ok(),
            "out of fitted range is accepted"
        );
        let pr = SkyParams { model: Some(SkyModelKind::Preetham), ..Default::default() };
        assert_eq!(
            err(SkyParams { ground_albedo: Some(0.3), ..pr.clone() }),
            Some("ground_albedo".into()),
            "albedo on preetham"
        );
        let pz = SkyParams { model: Some(SkyModelKind::Perez), ..Default::default() };
        assert_eq!(err(pz.clone()), Some("clearness".into()), "perez needs a pair");
        assert_eq!(
            err(SkyParams { clearness: Some(1.5), ..pz.clone() }),
            Some("brightness".into()),
            "half a pair"
        );
        assert_eq!(
            err(SkyParams { clearness: Some(0.5), brightness: Some(0.2), ..pz.clone() }),
            Some("clearness".into()),
            "ε < 1"
        );
        assert_eq!(
            err(SkyParams {
                clearness: Some(1.5),
                brightness: Some(0.2),
                direct_normal: Some(1.0),
                ..pz.clone()
            }),
            Some("direct_normal".into()),
            "both pairs"
        );
        assert_eq!(
            err(SkyParams { turbidity: Some(3.0), ..pz.clone() }),
            Some("turbidity".into()),
            "turbidity on perez"
        );
        let un = SkyParams { model: Some(SkyModelKind::Uniform), ..Default::default() };
        assert_eq!(err(un.clone()), Some("color".into()), "uniform needs colour");
        assert_eq!(
            err(SkyParams { color: Some([0.1, -0.1, 0.0]), ..un }),
            Some("color".into()),
            "negative colour"
        );
        assert_eq!(
            err(SkyParams { color: Some([1.0; 3]), ..hw }),
            Some("color".into()),
            "colour on hosek"
        );
    }

    #[test]
    fn sun_rules() {
        let k = &SUN_TOML_KEYS;
        let err = |p: SunParams| p.build(k).err().map(|e| e.key);
        assert_eq!(err(SunParams::default()), Some("elevation_deg".into()), "no position");
        assert_eq!(
            err(SunParams { azimuth_deg: Some(3.0), ..Default::default() }),
            Some("elevation_deg".into()),
            "azimuth alone"
        );
        assert_eq!(
            err(SunParams { elevation_deg: Some(95.0), ..Default::default() }),
            Some("elevation_deg".into()),
            "elevation 95"
        );
        assert_eq!(
            err(SunParams {
                elevation_deg: Some(5.0),
                direction: Some([0.0, 1.0, 0.0]),
                ..Default::default()
            }),
            Some("direction".into()),
            "two positions"
        );
        assert_eq!(
            err(SunParams { direction: Some([0.0; 3]), ..Default::default() }),
            Some("direction".into()),
            "zero direction"
        );
        let geo = SunParams {
            date: Some("2024-06-21".into()),
            time_utc: Some("12:30".into()),
            latitude_deg: Some(48.1),
            longitude_deg: Some(11.6),
            ..Default::default()
        };
        assert!(
            geo.build(k).is_ok_and(|s| matches!(s.position,
                SunPosition::Geographic { year: 2024, month: 6, day: 21, hour_utc, .. } if hour_utc == 12.5)),
            "geographic"
        );
        assert_eq!(
            err(SunParams { hour_utc: Some(3.0), ..geo.clone() }),
            Some("hour_utc".into()),
            "time twice"
        );
        assert_eq!(
            err(SunParams { latitude_deg: None, ..geo.clone() }),
            Some("latitude".into()),
            "latitude required"
        );
        assert_eq!(
            err(SunParams { longitude_deg: Some(200.0), ..geo.clone() }),
            Some("longitude".into()),
            "longitude range"
        );
        assert_eq!(
            err(SunParams { date: None, ..geo.clone() }),
            Some("date".into()),
            "date required"
        );
        assert_eq!(
            err(SunParams { angular_diameter_deg: Some(0.0), ..geo }),
            Some("angular_diameter_deg".into()),
            "diameter"
        );
        let d = SunParams { direction: Some([0.0, 2.0, 0.0]), ..Default::default() }.build(k);
        assert_eq!(d.map(|s| s.position), Ok(SunPosition::Direction([0.0, 1.0, 0.0])), "unit");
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
