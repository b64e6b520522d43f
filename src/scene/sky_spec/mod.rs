//! Sky and sun as scenes describe them: one validator behind the three syntaxes that
//! produce a [`SkyDesc`](crate::scene::SkyDesc) /
//! [`SunDesc`](crate::scene::SunDesc) — scene-file `[sky]` / `[sun]` tables
//! (`scene_file`), glTF scene `extras` (Blender scene Custom Properties, `gltf`), and the
//! command-line flags (`--sky`, `--turbidity`, `--albedo`, `--sun-elevation`,
//! `--sun-azimuth`, `--no-sun`).
//!
//! Each syntax fills a [`SkyParams`] / [`SunParams`] ("what the user gave", every field
//! `None` when not given; a scene file's `[sky]` / `[sun]` deserialise straight into them)
//! and calls `build`, which applies the range checks and the rules below. Errors
//! ([`ParamError`](crate::scene::ParamError)) carry the key *as the user spelt it in that
//! syntax* (a [`SkyKeyNames`] / [`SunKeyNames`] table per syntax), so the caller only adds
//! its prefix (`sky.`, `scenes[0].extras.`).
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
//!
//! Layout: this file holds the shared defaults and ranges; `kinds` has the model names
//! and each syntax's key names, `sky` and `sun` the parameters and their
//! validation (with the date/time parsing and sun angles), `extras` the glTF scene-extras
//! reader and `flags` the command-line flags and `--sky` model strings.

mod extras;
mod flags;
mod kinds;
mod sky;
mod sun;

pub use extras::{ExtrasSky, sky_from_extras, stray_sky_keys};
pub use flags::{
    override_sky_from_flags, parse_sky_model, sky_from_flags, sky_from_flags_keyed, sun_from_flags,
};
pub use kinds::{
    EXTRAS_SKY_KEYS, SKY_EXTRAS_KEYS, SKY_FLAG_KEYS, SKY_TOML_KEYS, SUN_EXTRAS_KEYS, SUN_FLAG_KEYS,
    SUN_TOML_KEYS, SkyKeyNames, SkyModelKind, SunKeyNames,
};
pub use sky::SkyParams;
pub use sun::{SunParams, parse_date, parse_time, sun_angles, sun_direction};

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
