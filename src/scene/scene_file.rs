//! TOML scene files: render settings, assets (glTF/OBJ) with placements, a camera,
//! punctual lights and built-in objects (analytic sphere, plane, disc, box; meshed quad)
//! with simple materials.
//!
//! Parsed with serde, `deny_unknown_fields` everywhere: a misspelt key is an error naming
//! the key, the file, and the line/column ([`SceneErrorKind::UnknownKey`]); a bad value is
//! [`SceneErrorKind::InvalidValue`] naming the key. Every `Option` field is `None` when the
//! file does not give it, so the caller can tell "not given" from a default; the documented
//! defaults are applied by the conversion helpers (`to_light`, `to_camera_desc`, ...).
//!
//! Sections named in [`RESERVED_SECTIONS`] (none at present) give
//! [`SceneErrorKind::NotYetSupported`]. To add one: give [`SceneFile`] a field for it and
//! remove its name from [`RESERVED_SECTIONS`].
//!
//! Relative paths (assets, textures, medium grid files) are relative to the scene file's
//! directory.
//!
//! `[[medium]]` ([`MediumSection`]) describes a participating medium; the defaults and
//! checks are shared with glTF extras and `--fog` (see [`super::medium`]).
//!
//! `[sky]` ([`SkySection`]) and `[sun]` ([`SunSection`]) describe the sky and the sun; the
//! checks are shared with glTF scene extras and the CLI flags (see [`super::sky_spec`]).
//! They supersede the sky / sun of the assets (each section on its own: a scene file with
//! only `[sky]` keeps an asset's sun). `[sun]` without `[sky]` is allowed (the renderer
//! then uses its default Hošek–Wilkie sky).

use super::error::{SceneError, SceneErrorKind as K};
use super::load_asset;
use super::medium::{
    LengthValue, MediumError, MediumKind, MediumParams, PhaseKind, SpectrumValue, TOML_KEYS,
};
use super::primitives::{box_mesh, quad_mesh, scale_uvs};
use super::procedural::wood_texture;
use super::sky_spec::{SKY_TOML_KEYS, SUN_TOML_KEYS, SkyError, SkyModelKind, SkyParams, SunParams};
use super::types::*;
use glam::{Mat4, Quat, Vec2, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Top-level sections reserved for later versions; present → "not supported yet".
/// (Empty: `[sky]` and `[sun]`, once reserved, are implemented.)
pub const RESERVED_SECTIONS: &[&str] = &[];

/// Resolution (texels per side) of the procedural wood texture.
pub const WOOD_TEXTURE_SIZE: u32 = 1024;

/// A parsed scene file.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[render]`: image and integrator settings.
    #[serde(default)]
    pub render: RenderSection,
    /// `[[asset]]`: glTF/OBJ files to load and place.
    #[serde(default, rename = "asset")]
    pub assets: Vec<AssetEntry>,
    /// `[camera]`: look-at camera (overrides asset cameras when given).
    #[serde(default)]
    pub camera: Option<CameraSection>,
    /// `[[light]]`: punctual lights.
    #[serde(default, rename = "light")]
    pub lights: Vec<LightSection>,
    /// `[[object]]`: built-in shapes.
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectSection>,
    /// `[[medium]]`: participating media.
    #[serde(default, rename = "medium")]
    pub media: Vec<MediumSection>,
    /// `[sky]`: the sky (overrides an asset's sky).
    #[serde(default)]
    pub sky: Option<SkySection>,
    /// `[sun]`: the sun (overrides an asset's sun).
    #[serde(default)]
    pub sun: Option<SunSection>,
}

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
    /// The sky, validated (see [`super::sky_spec`]); error keys are `sky.<key>`.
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
/// `direction`, or `date` + `time_utc` / `hour_utc` + `latitude` + `longitude`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SunSection {
    /// Elevation above the horizon, degrees, [−90, 90].
    pub elevation_deg: Option<f32>,
    /// Azimuth from +X toward +Z, degrees (default 0; with `elevation_deg`).
    pub azimuth_deg: Option<f32>,
    /// Direction *towards* the sun (world, +Y up), non-zero; normalised.
    pub direction: Option<[f32; 3]>,
    /// Date `YYYY-MM-DD` (Gregorian, years −2000..=6000).
    pub date: Option<String>,
    /// UTC time of day `HH:MM` or `HH:MM:SS` (or give `hour_utc`).
    pub time_utc: Option<String>,
    /// UTC time of day in hours, [0, 24) (or give `time_utc`).
    pub hour_utc: Option<f64>,
    /// Latitude, degrees north, [−90, 90].
    pub latitude: Option<f64>,
    /// Longitude, degrees east, [−180, 180].
    pub longitude: Option<f64>,
    /// Apparent angular diameter, degrees, (0, 20] (default 0.5358).
    pub angular_diameter_deg: Option<f32>,
    /// False: the sky without its sun disc / sun light (default true).
    pub enabled: Option<bool>,
}

impl SunSection {
    /// The sun, validated (see [`super::sky_spec`]); error keys are `sun.<key>`.
    pub fn to_sun_desc(&self) -> Result<SunDesc, K> {
        SunParams {
            elevation_deg: self.elevation_deg,
            azimuth_deg: self.azimuth_deg,
            direction: self.direction,
            date: self.date.clone(),
            time_utc: self.time_utc.clone(),
            hour_utc: self.hour_utc,
            latitude_deg: self.latitude,
            longitude_deg: self.longitude,
            angular_diameter_deg: self.angular_diameter_deg,
            enabled: self.enabled,
        }
        .build(&SUN_TOML_KEYS)
        .map_err(sky_err("sun"))
    }
}

/// Tone-mapping operator names accepted by `render.tone_map`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ToneMap {
    /// Clamp to [0, 1].
    Clamp,
    /// Reinhard x/(1+x).
    Reinhard,
    /// ACES filmic fit.
    Aces,
    /// Khronos PBR Neutral.
    KhronosNeutral,
}

/// `[render]`. All optional.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSection {
    /// Image width, px, 1..=16384.
    pub width: Option<u32>,
    /// Image height, px, 1..=16384.
    pub height: Option<u32>,
    /// Samples per pixel, ≥ 1.
    pub spp: Option<u32>,
    /// Maximum path vertices, ≥ 1.
    pub max_depth: Option<u32>,
    /// Random seed.
    pub seed: Option<u64>,
    /// Tone-mapping operator.
    pub tone_map: Option<ToneMap>,
    /// Exposure in EV (finite); absent = automatic exposure.
    pub exposure: Option<f32>,
    /// Most volume scattering events between two surface events (the seed paper's N);
    /// 0 = attenuation only, 1 = single scattering; absent = unbounded.
    pub max_volume_events: Option<u32>,
    /// Uniform background, linear RGB in the scene's emission units (nits, or
    /// W·m⁻²·sr⁻¹ when the assets come from Blender or `emissive_units = "blender"`),
    /// each ≥ 0.
    pub background: Option<[f32; 3]>,
    /// How the assets' emissive factors are read: `"nits"` or `"blender"`; absent = per
    /// file (Blender's exporter → blender, else nits).
    pub emissive_units: Option<String>,
}

/// Uniform or per-axis scale (`scale = 2.0` or `scale = [1, 2, 1]`).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Scale {
    /// Same factor on all axes.
    Uniform(f32),
    /// Factors for x, y, z.
    PerAxis([f32; 3]),
}

impl Scale {
    /// As a vector.
    pub fn to_vec3(self) -> Vec3 {
        match self {
            Scale::Uniform(s) => Vec3::splat(s),
            Scale::PerAxis(a) => Vec3::from_array(a),
        }
    }
}

/// `[[asset]]`: a glTF/OBJ file placed in the scene.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssetEntry {
    /// Required; relative to the scene file's directory.
    pub path: PathBuf,
    /// Translation, m (default 0).
    pub translation: Option<[f32; 3]>,
    /// Euler angles, degrees, applied X then Y then Z (default 0).
    pub rotation_deg: Option<[f32; 3]>,
    /// Scale (default 1).
    pub scale: Option<Scale>,
}

impl AssetEntry {
    /// Local → world transform of the asset.
    pub fn transform(&self) -> Mat4 {
        placement(self.translation, self.rotation_deg, self.scale)
    }
}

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
    pub aperture_radius: Option<f32>,
    /// Thin-lens aperture as an f-number N > 0 (radius = f / 2N). Not with `aperture_radius`.
    pub f_number: Option<f32>,
    /// Focal length for `f_number`, mm, > 0 (default: the full-frame equivalent of
    /// `yfov_deg`, f = 12 mm / tan(yfov/2)).
    pub focal_length_mm: Option<f32>,
    /// Distance to the plane in focus, m, > 0 (default: the distance to `look_at`).
    pub focus_distance: Option<f32>,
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
        let aperture = match (self.aperture_radius, self.f_number) {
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
            focus_distance_m: self.focus_distance.unwrap_or(dist),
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
            projection: Projection::Perspective { yfov, aspect: None },
            transform,
        }
    }
}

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
    /// Directional: illuminance, lux, ≥ 0 (default 100 000).
    pub illuminance: Option<f32>,
    /// Point/spot: intensity, cd, ≥ 0 (default 1000).
    pub intensity: Option<f32>,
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
    /// defaults otherwise). [`load_scene_file`] names them `light[i]`.
    pub fn to_light(&self) -> Light {
        let intensity = self.intensity.unwrap_or(DEFAULT_INTENSITY);
        let kind = match self.kind {
            LightType::Directional => LightKind::Directional {
                illuminance: self.illuminance.unwrap_or(DEFAULT_ILLUMINANCE),
            },
            LightType::Point => LightKind::Point { intensity },
            LightType::Spot => LightKind::Spot {
                intensity,
                inner_cone: self.inner_cone_deg.unwrap_or(0.0).to_radians(),
                outer_cone: self.outer_cone_deg.unwrap_or(DEFAULT_OUTER_CONE_DEG).to_radians(),
            },
        };
        Light {
            name: "light".into(),
            kind,
            color: self.color.unwrap_or([1.0; 3]),
            position: self.position.map(Vec3::from_array).unwrap_or(Vec3::ZERO),
            direction: self.travel_direction().unwrap_or(Vec3::NEG_Y),
            range: None,
        }
    }

    fn validate(&self, key: &str) -> Result<(), K> {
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
                not_for("intensity", self.intensity.is_some())?;
                not_for("position", self.position.is_some())?;
                not_for("inner_cone_deg", self.inner_cone_deg.is_some())?;
                not_for("outer_cone_deg", self.outer_cone_deg.is_some())?;
                check_nonneg(self.illuminance, &format!("{key}.illuminance"))?;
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
                not_for("illuminance", self.illuminance.is_some())?;
                not_for("elevation_deg", self.elevation_deg.is_some())?;
                not_for("azimuth_deg", self.azimuth_deg.is_some())?;
                check_nonneg(self.intensity, &format!("{key}.intensity"))?;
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

/// Built-in object shapes of `[[object]] kind`. Unknown kinds are an `InvalidValue`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObjectKind {
    /// Box (analytic), `size` = full extents [x, y, z], m.
    Box,
    /// Finite plane in XZ at y = 0, `size` = [x, z] extents, m, normal +Y (two triangles).
    Quad,
    /// Sphere (analytic) about the origin, `radius` in m; needs a uniform scale.
    Sphere,
    /// Infinite plane y = 0, normal +Y (analytic; left out of the scene bounds).
    Plane,
    /// Disc (analytic) in the XZ plane, normal +Y, `radius` in m; needs equal x and z scale.
    Disc,
    /// Height field from `path` (SRTM `.hgt` or 16-bit grey PNG) centred on the origin,
    /// `size` = [x, z] extents in m, heights × `height_scale` along +Y; no rotation.
    #[serde(rename = "heightfield")]
    HeightField,
}

/// `[[object]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSection {
    /// Required.
    pub kind: ObjectKind,
    /// Box: [x, y, z] full extents (default [1, 1, 1]); quad: [x, z] (default [1, 1]); m, > 0.
    pub size: Option<Vec<f32>>,
    /// Sphere and disc radius, m, > 0 (default 1).
    pub radius: Option<f32>,
    /// Height field: the height map (relative to the scene file).
    pub path: Option<PathBuf>,
    /// Height field: metres per sample unit (SRTM: metres → 1; PNG: [0, 1] → the relief),
    /// > 0 (default 1).
    pub height_scale: Option<f32>,
    /// Translation, m.
    pub translation: Option<[f32; 3]>,
    /// Euler angles, degrees, applied X then Y then Z.
    pub rotation_deg: Option<[f32; 3]>,
    /// Scale.
    pub scale: Option<Scale>,
    /// Texture repeats across the object (> 0, default 1).
    pub uv_scale: Option<f32>,
    /// `[object.material]`.
    pub material: Option<MaterialSection>,
}

impl ObjectSection {
    /// Local → world transform.
    pub fn transform(&self) -> Mat4 {
        placement(self.translation, self.rotation_deg, self.scale)
    }

    /// True when the object's material emits (an emissive factor above 0).
    fn emits(&self) -> bool {
        self.material.as_ref().and_then(|m| m.emissive).is_some_and(|e| e.iter().any(|&v| v > 0.0))
    }

    /// The object's mesh (material index 0), UVs already scaled by `uv_scale`; `None` for
    /// the analytic kinds (see [`ObjectSection::shape`]). An *emissive* box is meshed: its
    /// 12 triangles are light-sampled in next-event estimation (analytic boxes are not), so
    /// a lamp panel lights the scene with little noise.
    pub fn mesh(&self) -> Option<MeshData> {
        let s = self.size.as_deref();
        let mut m = match self.kind {
            ObjectKind::Quad => quad_mesh(match s {
                Some([x, z]) => Vec2::new(*x, *z),
                _ => Vec2::ONE,
            }),
            ObjectKind::Box if self.emits() => box_mesh(match s {
                Some([x, y, z]) => Vec3::new(*x, *y, *z),
                _ => Vec3::ONE,
            }),
            _ => return None,
        };
        scale_uvs(&mut m, self.uv_scale.unwrap_or(1.0));
        Some(m)
    }

    /// The object's analytic shape in local space, or `None` for meshed kinds.
    pub fn shape(&self) -> Option<ShapeKind> {
        let radius = self.radius.unwrap_or(1.0);
        Some(match self.kind {
            ObjectKind::Box if self.emits() => return None,
            ObjectKind::Box => ShapeKind::Box {
                size: match self.size.as_deref() {
                    Some([x, y, z]) => Vec3::new(*x, *y, *z),
                    _ => Vec3::ONE,
                },
            },
            ObjectKind::Sphere => ShapeKind::Sphere { radius },
            ObjectKind::Disc => ShapeKind::Disc { radius },
            ObjectKind::Plane => ShapeKind::Plane,
            ObjectKind::Quad | ObjectKind::HeightField => return None,
        })
    }
}

/// `[object.material]`: a simple metallic-roughness material.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// Linear RGB in [0, 1] (default 0.8 grey).
    pub base_color: Option<[f32; 3]>,
    /// [0, 1] (default 0).
    pub metallic: Option<f32>,
    /// Perceptual roughness [0, 1] (default 1).
    pub roughness: Option<f32>,
    /// Linear RGB emission, nits, ≥ 0 (default 0).
    pub emissive: Option<[f32; 3]>,
    /// `"wood"` (procedural) or a PNG/JPEG path (sRGB), relative to the scene file.
    pub texture: Option<String>,
}

impl MaterialSection {
    /// As a material (no texture; see [`load_scene_file`] for textures).
    pub fn to_material(&self, name: impl Into<String>) -> Material {
        let c = self.base_color.unwrap_or([0.8; 3]);
        Material {
            name: name.into(),
            base_color: [c[0], c[1], c[2], 1.0],
            metallic: self.metallic.unwrap_or(0.0),
            roughness: self.roughness.unwrap_or(1.0),
            emissive: self.emissive.unwrap_or([0.0; 3]),
            ..Material::default()
        }
    }
}

/// `[[medium]]`: a participating medium. Every key is optional except that a medium needs
/// coefficients: exactly one of `sigma_s`/`sigma_a`, `visibility`/`visibility_m`, or
/// `rayleigh`. Defaults are applied by [`MediumSection::to_medium_desc`].
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MediumSection {
    /// Name for `brume info` and errors (default `medium[i]`).
    pub name: Option<String>,
    /// `homogeneous` | `height` | `grid` | `noise` (default homogeneous, or height when
    /// `scale_height` is given).
    pub kind: Option<MediumKind>,
    /// Scattering coefficient σ_s, m⁻¹, ≥ 0: a number, `[r, g, b]` (linear Rec.709,
    /// upsampled) or `[[nm, value], ...]`. Default 0 when only `sigma_a` is given.
    pub sigma_s: Option<SpectrumValue>,
    /// Absorption coefficient σ_a, m⁻¹, ≥ 0, same forms. Default 0 when only `sigma_s` is
    /// given.
    pub sigma_a: Option<SpectrumValue>,
    /// Meteorological visibility, > 0: a number of metres or a string with a unit
    /// (`"300m"`, `"2km"`); σ_t(550 nm) = 3.912 / V (Koschmieder).
    pub visibility: Option<LengthValue>,
    /// Visibility in metres, > 0 (alternative spelling of `visibility`; not both).
    pub visibility_m: Option<f32>,
    /// Ångström exponent α in [0, 4] (with visibility only; default 0 = grey fog; ≈ 1.3 haze).
    pub angstrom: Option<f32>,
    /// Single-scattering albedo in [0, 1] (with visibility only; default 1 = water fog).
    pub albedo: Option<f32>,
    /// Clear air: multiple of sea-level Rayleigh scattering, > 0 (phase defaults to Rayleigh).
    pub rayleigh: Option<f32>,
    /// `isotropic` | `rayleigh` | `hg` | `mie` (default: hg with `g`, mie with `droplet_um`,
    /// rayleigh for `rayleigh` air, else hg with g = 0.8).
    pub phase: Option<PhaseKind>,
    /// Henyey–Greenstein asymmetry in (−1, 1) (default 0.8).
    pub g: Option<f32>,
    /// Approximate-Mie droplet diameter, µm, in (0, 50] (default 10).
    pub droplet_um: Option<f32>,
    /// Height fog: world y where the density is 1, m (default 0).
    pub base_height: Option<f32>,
    /// Height fog: scale height H, m, > 0 (required for `kind = "height"`).
    pub scale_height: Option<f32>,
    /// Grid: density grid file, relative to the scene file (required for `kind = "grid"`).
    pub file: Option<PathBuf>,
    /// Noise: voxels per side, 1..=512 (default 64).
    pub resolution: Option<u32>,
    /// Noise: seed (default 0).
    pub seed: Option<u32>,
    /// `[medium.bounds]` (absent = infinite; grid and noise media need a box).
    pub bounds: Option<BoundsSection>,
}

/// `[medium.bounds] kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundsKind {
    /// A box: `min`/`max`, or `size` with optional `center` and `rotation_deg`.
    Box,
    /// Everywhere (same as no `[medium.bounds]`).
    Infinite,
}

/// `[medium.bounds]`: where a medium is.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsSection {
    /// `box` | `infinite` (default box).
    pub kind: Option<BoundsKind>,
    /// Axis-aligned box: lower corner, m (with `max`).
    pub min: Option<[f32; 3]>,
    /// Axis-aligned box: upper corner, m, > `min` on every axis.
    pub max: Option<[f32; 3]>,
    /// Oriented box: centre, m (default 0; with `size`).
    pub center: Option<[f32; 3]>,
    /// Oriented box: full extents, m, each > 0.
    pub size: Option<[f32; 3]>,
    /// Oriented box: Euler angles, degrees, applied X then Y then Z (default 0).
    pub rotation_deg: Option<[f32; 3]>,
}

impl BoundsSection {
    /// The bounds, validated; `key` is the dotted prefix for errors (`medium[0].bounds`).
    pub fn to_bounds_desc(&self, key: &str) -> Result<BoundsDesc, K> {
        let bad = |field: &str, message: String| K::InvalidValue {
            key: format!("{key}.{field}"),
            message,
        };
        let corners = self.min.is_some() || self.max.is_some();
        let oriented = self.center.is_some() || self.size.is_some() || self.rotation_deg.is_some();
        match self.kind.unwrap_or(BoundsKind::Box) {
            BoundsKind::Infinite => {
                if corners || oriented {
                    let f = if corners { "min" } else { "size" };
                    return Err(bad(f, "not used with kind = \"infinite\"".into()));
                }
                Ok(BoundsDesc::Infinite)
            }
            BoundsKind::Box if corners && oriented => Err(bad(
                if self.center.is_some() { "center" } else { "size" },
                "give either min/max or center/size/rotation_deg, not both".into(),
            )),
            BoundsKind::Box if corners => {
                let lo = self.min.ok_or_else(|| bad("min", "required with max".into()))?;
                let hi = self.max.ok_or_else(|| bad("max", "required with min".into()))?;
                check_finite3(lo, &format!("{key}.min"))?;
                check_finite3(hi, &format!("{key}.max"))?;
                let (lo, hi) = (Vec3::from_array(lo), Vec3::from_array(hi));
                if !lo.cmplt(hi).all() {
                    return Err(bad("max", format!("{hi} must exceed min {lo} on every axis")));
                }
                Ok(BoundsDesc::Box {
                    transform: transform_from((lo + hi) * 0.5, Vec3::ZERO, hi - lo),
                })
            }
            BoundsKind::Box => {
                let size = self.size.ok_or_else(|| {
                    bad("min", "a box needs min/max or size (with optional center)".into())
                })?;
                if !size.iter().all(|x| x.is_finite() && *x > 0.0) {
                    return Err(bad("size", format!("{size:?}: each extent must be > 0")));
                }
                let center = self.center.unwrap_or([0.0; 3]);
                let rot = self.rotation_deg.unwrap_or([0.0; 3]);
                check_finite3(center, &format!("{key}.center"))?;
                check_finite3(rot, &format!("{key}.rotation_deg"))?;
                Ok(BoundsDesc::Box {
                    transform: transform_from(
                        Vec3::from_array(center),
                        Vec3::from_array(rot),
                        Vec3::from_array(size),
                    ),
                })
            }
        }
    }
}

impl MediumSection {
    /// The medium, validated, with defaults applied. `index` names it (`medium[i]`) and
    /// prefixes error keys; a grid `file` is joined to `dir` (the scene file's folder).
    pub fn to_medium_desc(&self, index: usize, dir: &Path) -> Result<MediumDesc, K> {
        let key = format!("medium[{index}]");
        let named = |e: MediumError| K::InvalidValue {
            key: format!("{key}.{}", e.key),
            message: e.message,
        };
        let mut names = TOML_KEYS;
        let visibility_m = match (&self.visibility, self.visibility_m) {
            (Some(_), Some(_)) => {
                return Err(K::InvalidValue {
                    key: format!("{key}.visibility_m"),
                    message: "conflicts with `visibility`: give one of them".into(),
                });
            }
            (Some(v), None) => Some(v.metres().map_err(|message| K::InvalidValue {
                key: format!("{key}.visibility"),
                message,
            })?),
            (None, Some(v)) => {
                names.visibility = "visibility_m";
                Some(v)
            }
            (None, None) => None,
        };
        let bounds = match &self.bounds {
            Some(b) => b.to_bounds_desc(&format!("{key}.bounds"))?,
            None => BoundsDesc::Infinite,
        };
        let params = MediumParams {
            kind: self.kind,
            sigma_s: self.sigma_s.clone().map(Into::into),
            sigma_a: self.sigma_a.clone().map(Into::into),
            visibility_m,
            angstrom: self.angstrom,
            albedo: self.albedo,
            rayleigh: self.rayleigh,
            phase: self.phase,
            g: self.g,
            droplet_um: self.droplet_um,
            base_height_m: self.base_height,
            scale_height_m: self.scale_height,
            file: self
                .file
                .as_ref()
                .map(|f| if f.as_os_str().is_empty() { f.clone() } else { dir.join(f) }),
            resolution: self.resolution,
            seed: self.seed,
        };
        let parts = params.build(&names, !matches!(bounds, BoundsDesc::Infinite)).map_err(named)?;
        Ok(parts.into_desc(self.name.clone().unwrap_or(key), bounds))
    }
}

/// Local → world transform: scale, then rotate (Euler XYZ degrees, applied X then Y then Z),
/// then translate.
pub fn transform_from(translation: Vec3, rotation_deg: Vec3, scale: Vec3) -> Mat4 {
    let r = rotation_deg * (std::f32::consts::PI / 180.0);
    // Applied X first: R = Rz · Ry · Rx.
    let q = Quat::from_rotation_z(r.z) * Quat::from_rotation_y(r.y) * Quat::from_rotation_x(r.x);
    Mat4::from_scale_rotation_translation(scale, q, translation)
}

fn placement(t: Option<[f32; 3]>, r: Option<[f32; 3]>, s: Option<Scale>) -> Mat4 {
    transform_from(
        t.map(Vec3::from_array).unwrap_or(Vec3::ZERO),
        r.map(Vec3::from_array).unwrap_or(Vec3::ZERO),
        s.map(Scale::to_vec3).unwrap_or(Vec3::ONE),
    )
}

/// Reads, parses and validates a scene file (no assets are loaded).
pub fn parse_scene_file(path: &Path) -> Result<SceneFile, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::new(path, K::Io(e)))?;
    parse_scene_str(&text).map_err(|kind| SceneError::new(path, kind))
}

/// Parses and validates scene-file text (for tests and embedded scenes).
pub fn parse_scene_str(text: &str) -> Result<SceneFile, K> {
    // Pass 1: syntax and reserved sections.
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        K::SceneFile(format!("{}{}", location(text, e.span()), e.message().replace('\n', " ")))
    })?;
    for &section in RESERVED_SECTIONS {
        if table.contains_key(section) {
            return Err(K::NotYetSupported { section: section.to_string() });
        }
    }
    // Pass 2: the schema.
    let sf: SceneFile = toml::from_str(text).map_err(|e| map_de_error(text, &e))?;
    validate(&sf)?;
    Ok(sf)
}

/// "line L, column C: " for a byte span (1-based), or "" if unknown.
fn location(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    match span.and_then(|s| line_col(text, s.start)) {
        Some((l, c)) => format!("line {l}, column {c}: "),
        None => String::new(),
    }
}

fn line_col(text: &str, offset: usize) -> Option<(usize, usize)> {
    let before = text.get(..offset)?;
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map(|s| s.chars().count()).unwrap_or(0) + 1;
    Some((line, col))
}

/// The first `backticked` word after `prefix` in a serde message.
fn backticked_after<'m>(msg: &'m str, prefix: &str) -> Option<&'m str> {
    let rest = msg.split_once(prefix)?.1;
    let rest = rest.strip_prefix('`')?;
    Some(rest.split_once('`')?.0)
}

/// Maps a toml deserialisation error to UnknownKey / InvalidValue with the key named.
fn map_de_error(text: &str, e: &toml::de::Error) -> K {
    let msg = e.message().replace('\n', " ");
    let span = e.span();
    let (line, column) = span.clone().and_then(|s| line_col(text, s.start)).unwrap_or((0, 0));
    if let Some(key) = backticked_after(&msg, "unknown field ") {
        return K::UnknownKey { key: key.to_string(), line, column };
    }
    let key = backticked_after(&msg, "missing field ").map(str::to_string).or_else(|| {
        // The key of the `key = value` line the span points at.
        let start = span.as_ref()?.start;
        let line_start = text.get(..start)?.rfind('\n').map(|i| i + 1).unwrap_or(0);
        let line_text = text.get(line_start..)?.lines().next()?;
        let (k, _) = line_text.split_once('=')?;
        Some(k.trim().to_string())
    });
    K::InvalidValue {
        key: key.unwrap_or_else(|| "?".into()),
        message: format!("{}{msg}", location(text, span)),
    }
}

fn check_finite3(v: [f32; 3], key: &str) -> Result<(), K> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(K::InvalidValue { key: key.into(), message: format!("{v:?} must be finite") })
    }
}

fn check_direction(v: [f32; 3], key: &str) -> Result<(), K> {
    check_finite3(v, key)?;
    if Vec3::from_array(v).length_squared() > 0.0 {
        Ok(())
    } else {
        Err(K::InvalidValue { key: key.into(), message: "must not be zero".into() })
    }
}

fn check_nonneg(v: Option<f32>, key: &str) -> Result<(), K> {
    match v {
        Some(x) if !(x.is_finite() && x >= 0.0) => Err(K::InvalidValue {
            key: key.into(),
            message: format!("{x} must be finite and ≥ 0"),
        }),
        _ => Ok(()),
    }
}

fn check_unit(v: Option<f32>, key: &str) -> Result<(), K> {
    match v {
        Some(x) if !(0.0..=1.0).contains(&x) => {
            Err(K::InvalidValue { key: key.into(), message: format!("{x} not in [0, 1]") })
        }
        _ => Ok(()),
    }
}

/// Colour check: finite, ≥ 0, and ≤ `max` if given.
fn check_color(c: Option<[f32; 3]>, key: &str, max: Option<f32>) -> Result<(), K> {
    let Some(c) = c else { return Ok(()) };
    let hi = max.unwrap_or(f32::MAX);
    if c.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= hi) {
        Ok(())
    } else {
        let range = max.map(|m| format!("[0, {m}]")).unwrap_or_else(|| "finite and ≥ 0".into());
        Err(K::InvalidValue {
            key: key.into(),
            message: format!("{c:?}: each component must be {range}"),
        })
    }
}

fn check_placement(
    t: Option<[f32; 3]>,
    r: Option<[f32; 3]>,
    s: Option<Scale>,
    key: &str,
) -> Result<(), K> {
    if let Some(t) = t {
        check_finite3(t, &format!("{key}.translation"))?;
    }
    if let Some(r) = r {
        check_finite3(r, &format!("{key}.rotation_deg"))?;
    }
    if let Some(s) = s {
        let v = s.to_vec3();
        if !(v.is_finite() && v.cmpne(Vec3::ZERO).all()) {
            return Err(K::InvalidValue {
                key: format!("{key}.scale"),
                message: format!("{v} must be finite and non-zero"),
            });
        }
    }
    Ok(())
}

/// Range checks that serde's types cannot express.
fn validate(sf: &SceneFile) -> Result<(), K> {
    let r = &sf.render;
    for (name, v) in [("width", r.width), ("height", r.height)] {
        if let Some(v) = v {
            if !(1..=16384).contains(&v) {
                return Err(K::InvalidValue {
                    key: format!("render.{name}"),
                    message: format!("{v} not in 1..=16384"),
                });
            }
        }
    }
    for (name, v) in [("spp", r.spp), ("max_depth", r.max_depth)] {
        if v == Some(0) {
            return Err(K::InvalidValue {
                key: format!("render.{name}"),
                message: "must be ≥ 1".into(),
            });
        }
    }
    if let Some(b) = r.background {
        if !b.iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Err(K::InvalidValue {
                key: "render.background".into(),
                message: format!("{b:?}: each component must be finite and ≥ 0"),
            });
        }
    }
    if let Some(u) = &r.emissive_units {
        u.parse::<super::EmissiveUnits>()
            .map_err(|m| K::InvalidValue { key: "render.emissive_units".into(), message: m })?;
    }
    if let Some(e) = r.exposure {
        if !e.is_finite() {
            return Err(K::InvalidValue {
                key: "render.exposure".into(),
                message: "must be finite".into(),
            });
        }
    }
    for (i, a) in sf.assets.iter().enumerate() {
        let key = format!("asset[{i}]");
        if a.path.as_os_str().is_empty() {
            return Err(K::InvalidValue {
                key: format!("{key}.path"),
                message: "must not be empty".into(),
            });
        }
        check_placement(a.translation, a.rotation_deg, a.scale, &key)?;
    }
    if let Some(c) = &sf.camera {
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
        if c.aperture_radius.is_some() && c.f_number.is_some() {
            return Err(bad(
                "camera.f_number",
                "give aperture_radius or f_number, not both".into(),
            ));
        }
        if c.focal_length_mm.is_some() && c.f_number.is_none() {
            return Err(bad("camera.focal_length_mm", "is only used with f_number".into()));
        }
        if let Some(r) = c.aperture_radius {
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
        if let Some(d) = c.focus_distance {
            if d.is_nan() || d <= 0.0 {
                return Err(bad("camera.focus_distance", format!("{d} m must be > 0")));
            }
        }
    }
    for (i, l) in sf.lights.iter().enumerate() {
        l.validate(&format!("light[{i}]"))?;
    }
    if let Some(sky) = &sf.sky {
        sky.to_sky_desc()?;
    }
    if let Some(sun) = &sf.sun {
        sun.to_sun_desc()?;
    }
    for (i, m) in sf.media.iter().enumerate() {
        m.to_medium_desc(i, Path::new(""))?;
    }
    for (i, o) in sf.objects.iter().enumerate() {
        let key = format!("object[{i}]");
        check_placement(o.translation, o.rotation_deg, o.scale, &key)?;
        let kind_name = format!("{:?}", o.kind).to_lowercase();
        if let Some(s) = &o.size {
            let want = match o.kind {
                ObjectKind::Box => 3,
                ObjectKind::Quad | ObjectKind::HeightField => 2,
                _ => {
                    return Err(K::InvalidValue {
                        key: format!("{key}.size"),
                        message: format!("a {kind_name} has no size (use radius or scale)"),
                    });
                }
            };
            if s.len() != want || !s.iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(K::InvalidValue {
                    key: format!("{key}.size"),
                    message: format!("{s:?}: need {want} positive extents for a {:?}", o.kind)
                        .to_lowercase(),
                });
            }
        }
        let hf = o.kind == ObjectKind::HeightField;
        if hf != o.path.is_some() {
            return Err(K::InvalidValue {
                key: format!("{key}.path"),
                message: if hf {
                    "a heightfield needs path (an SRTM .hgt or a 16-bit grey .png)".into()
                } else {
                    format!("a {kind_name} has no path")
                },
            });
        }
        if let Some(h) = o.height_scale {
            if !(hf && h.is_finite() && h > 0.0) {
                return Err(K::InvalidValue {
                    key: format!("{key}.height_scale"),
                    message: if hf {
                        format!("{h} must be finite and > 0")
                    } else {
                        format!("a {kind_name} has no height_scale")
                    },
                });
            }
        }
        if hf && o.size.is_none() {
            return Err(K::InvalidValue {
                key: format!("{key}.size"),
                message: "a heightfield needs size = [x, z] (m)".into(),
            });
        }
        if hf && o.rotation_deg.is_some_and(|r| r != [0.0; 3]) {
            return Err(K::InvalidValue {
                key: format!("{key}.rotation_deg"),
                message: "height fields are axis-aligned: no rotation".into(),
            });
        }
        if let Some(r) = o.radius {
            if !matches!(o.kind, ObjectKind::Sphere | ObjectKind::Disc) {
                return Err(K::InvalidValue {
                    key: format!("{key}.radius"),
                    message: format!("a {kind_name} has no radius"),
                });
            }
            if !(r.is_finite() && r > 0.0) {
                return Err(K::InvalidValue {
                    key: format!("{key}.radius"),
                    message: format!("{r} must be finite and > 0"),
                });
            }
        }
        // Analytic spheres and discs stay round: their scale must not distort them.
        let sc = match o.scale {
            Some(Scale::Uniform(s)) => Vec3::splat(s),
            Some(Scale::PerAxis(v)) => Vec3::from(v),
            None => Vec3::ONE,
        }
        .abs();
        let uneven = |a: f32, b: f32| (a - b).abs() > 1e-5 * a.max(b);
        let bad_scale = match o.kind {
            ObjectKind::Sphere => uneven(sc.x, sc.y) || uneven(sc.y, sc.z),
            ObjectKind::Disc => uneven(sc.x, sc.z),
            _ => false,
        };
        if bad_scale {
            return Err(K::InvalidValue {
                key: format!("{key}.scale"),
                message: format!(
                    "{:?}: a {kind_name} needs a uniform scale{} (give radius instead)",
                    sc.to_array(),
                    if o.kind == ObjectKind::Disc { " in x and z" } else { "" }
                ),
            });
        }
        if let Some(u) = o.uv_scale {
            if !(u.is_finite() && u > 0.0) {
                return Err(K::InvalidValue {
                    key: format!("{key}.uv_scale"),
                    message: format!("{u} must be > 0"),
                });
            }
        }
        if let Some(m) = &o.material {
            check_color(m.base_color, &format!("{key}.material.base_color"), Some(1.0))?;
            check_color(m.emissive, &format!("{key}.material.emissive"), None)?;
            check_unit(m.metallic, &format!("{key}.material.metallic"))?;
            check_unit(m.roughness, &format!("{key}.material.roughness"))?;
            if m.texture.as_deref() == Some("") {
                return Err(K::InvalidValue {
                    key: format!("{key}.material.texture"),
                    message: "must not be empty".into(),
                });
            }
        }
    }
    Ok(())
}

/// Parses a scene file and builds everything in it: loads every asset (placed with its
/// transform), builds objects (meshes, materials, textures), lights and `[[medium]]` media
/// (appended to `LoadedScene::media` after the media of the assets). The scene-file
/// camera, when given, is `cameras[0]` (asset cameras follow). A grid medium's `file` must
/// exist (it is not decoded here). `[sky]` / `[sun]`, when given, replace
/// `LoadedScene::sky` / `LoadedScene::sun` from the assets (each on its own).
///
/// An error inside an asset is wrapped in [`SceneErrorKind::Asset`], so the message names
/// the scene file and the asset file.
pub fn load_scene_file(path: &Path) -> Result<(SceneFile, LoadedScene), SceneError> {
    let sf = parse_scene_file(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let fail = |kind| SceneError::new(path, kind);
    let mut scene = LoadedScene::default();
    scene.info.sources.push(path.to_path_buf());
    if let Some(c) = &sf.camera {
        scene.cameras.push(c.to_camera_desc());
    }
    for a in &sf.assets {
        let p = dir.join(&a.path);
        let loaded = load_asset(&p).map_err(|e| fail(K::Asset { source: Box::new(e) }))?;
        scene.append(loaded, a.transform());
    }
    let wood_seed = sf.render.seed.unwrap_or(0) as u32;
    for (i, o) in sf.objects.iter().enumerate() {
        let mut part = LoadedScene::default();
        let section = o.material.clone().unwrap_or_default();
        let mut material = section.to_material(format!("object[{i}]"));
        if let Some(tex) = &section.texture {
            let t = if tex == "wood" {
                wood_texture(WOOD_TEXTURE_SIZE, WOOD_TEXTURE_SIZE, wood_seed)
            } else {
                let bytes = std::fs::read(dir.join(tex))
                    .map_err(|_| fail(K::MissingTexture { uri: tex.clone() }))?;
                Texture::decode(tex.clone(), &bytes, true).map_err(|e| {
                    fail(K::TextureDecode { uri: tex.clone(), message: e.to_string() })
                })?
            };
            part.textures.push(t);
            material.base_color_texture = Some(TextureRef::new(0, 0));
        }
        part.materials.push(material);
        if let Some(mut mesh) = o.mesh() {
            mesh.name = format!("object[{i}] {:?}", o.kind).to_lowercase();
            part.meshes.push(MeshInstance {
                mesh: Arc::new(mesh),
                transform: Mat4::IDENTITY,
                node_name: format!("object[{i}]"),
                extras: None,
            });
        }
        let kind = match (&o.kind, &o.path) {
            (ObjectKind::HeightField, Some(p)) => {
                let map = super::heightmap::load_heightmap(&dir.join(p))?;
                if map.voids_filled > 0 {
                    scene.info.warnings.push(format!(
                        "object[{i}]: {} void samples of {} filled from their neighbours",
                        map.voids_filled,
                        p.display()
                    ));
                }
                let size = match o.size.as_deref() {
                    Some([x, z]) => Vec2::new(*x, *z),
                    _ => Vec2::ONE,
                };
                Some(ShapeKind::HeightField {
                    map: Arc::new(map),
                    size,
                    height_scale: o.height_scale.unwrap_or(1.0),
                })
            }
            _ => o.shape(),
        };
        if let Some(kind) = kind {
            part.shapes.push(ShapeInstance {
                kind,
                transform: Mat4::IDENTITY,
                material: 0,
                uv_scale: o.uv_scale.unwrap_or(1.0),
                name: format!("object[{i}] {:?}", o.kind).to_lowercase(),
            });
        }
        scene.append(part, o.transform());
    }
    for (i, l) in sf.lights.iter().enumerate() {
        scene.lights.push(Light { name: format!("light[{i}]"), ..l.to_light() });
    }
    for (i, m) in sf.media.iter().enumerate() {
        let desc = m.to_medium_desc(i, dir).map_err(fail)?;
        if let DensityDesc::GridFile(f) = &desc.density
            && !f.is_file()
        {
            return Err(fail(K::InvalidValue {
                key: format!("medium[{i}].file"),
                message: format!("grid file {} does not exist", f.display()),
            }));
        }
        scene.media.push(desc);
    }
    // Applied after the assets: the scene file's own sections win over asset extras.
    if let Some(sky) = &sf.sky {
        let mut desc = sky.to_sky_desc().map_err(fail)?;
        // An envmap is relative to the scene file and must exist (it is decoded in Build).
        if let SkyModelDesc::EnvMap { path: map, .. } = &mut desc.model {
            *map = dir.join(&*map);
            if !map.is_file() {
                return Err(fail(K::InvalidValue {
                    key: "sky.path".into(),
                    message: format!("environment map {} does not exist", map.display()),
                }));
            }
        }
        scene.sky = Some(desc);
    }
    if let Some(sun) = &sf.sun {
        scene.sun = Some(sun.to_sun_desc().map_err(fail)?);
    }
    Ok((sf, scene))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_order_x_then_y() {
        // Rotating +Y by 90° about X gives +Z; then 90° about Y takes +Z to +X.
        let m = transform_from(Vec3::ZERO, Vec3::new(90.0, 90.0, 0.0), Vec3::ONE);
        let v = m.transform_vector3(Vec3::Y);
        // Trig of exact right angles in f32: 1e-5 covers the rounding of sin/cos(π/2).
        assert!((v - Vec3::X).length() < 1e-5, "X then Y maps +Y to +X, got {v}");
        let m = transform_from(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::splat(2.0));
        assert!(
            (m.transform_point3(Vec3::ONE) - Vec3::new(3.0, 4.0, 5.0)).length() < 1e-6,
            "scale then translate"
        );
    }

    #[test]
    fn sun_angles_to_direction() {
        let l = LightSection {
            kind: LightType::Directional,
            direction: None,
            elevation_deg: Some(90.0),
            azimuth_deg: Some(0.0),
            illuminance: None,
            intensity: None,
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

    #[test]
    fn errors_name_keys() {
        let e = parse_scene_str("[render]\nsppp = 4\n").err();
        assert!(
            matches!(&e, Some(K::UnknownKey { key, line: 2, .. }) if key == "sppp"),
            "unknown key: {e:?}"
        );
        let e = parse_scene_str("[render]\nwidth = -3\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "width"),
            "bad width: {e:?}"
        );
        let e = parse_scene_str("[render]\ntone_map = \"bogus\"\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "tone_map"),
            "bad tone map: {e:?}"
        );
        let e = parse_scene_str("[sun]\nelevation_deg = 95\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "sun.elevation_deg"),
            "sun range: {e:?}"
        );
        let e = parse_scene_str("[sky]\nmodel = \"hosek\"\nturbidty = 3\n").err();
        assert!(
            matches!(&e, Some(K::UnknownKey { key, line: 3, .. }) if key == "turbidty"),
            "unknown sky key: {e:?}"
        );
        let e = parse_scene_str("[sky]\nturbidity = 3\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "sky.model"),
            "model required: {e:?}"
        );
        let e = parse_scene_str("[[medium]]\nsigma = 1\n").err();
        assert!(
            matches!(&e, Some(K::UnknownKey { key, line: 2, .. }) if key == "sigma"),
            "unknown medium key: {e:?}"
        );
        let e = parse_scene_str("[[object]]\nkind = \"torus\"\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "kind"),
            "unknown object kind: {e:?}"
        );
        let e = parse_scene_str("[[asset]]\nscale = 2\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "path"),
            "missing path: {e:?}"
        );
        let e = parse_scene_str("[render\n").err();
        assert!(matches!(&e, Some(K::SceneFile(m)) if m.contains("line 1")), "syntax: {e:?}");
        let e = parse_scene_str(
            "[[light]]\nkind = \"point\"\nposition = [0, 1, 0]\nilluminance = 5.0\n",
        )
        .err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "light[0].illuminance"),
            "wrong field for kind: {e:?}"
        );
    }

    #[test]
    fn optional_means_not_given() {
        let sf =
            parse_scene_str("[render]\nspp = 4\n[[asset]]\npath = \"a.glb\"\nscale = [1, 2, 3]\n");
        let sf = sf.unwrap_or_default();
        assert_eq!(sf.render.spp, Some(4), "given");
        assert_eq!(sf.render.width, None, "not given");
        assert_eq!(
            sf.assets.first().and_then(|a| a.scale),
            Some(Scale::PerAxis([1.0, 2.0, 3.0])),
            "per-axis scale"
        );
    }

    #[test]
    fn analytic_object_keys_are_checked() {
        let ok = "[[object]]\nkind = \"sphere\"\nradius = 0.5\nscale = 2\n\n[[object]]\nkind = \"plane\"\n\n[[object]]\nkind = \"disc\"\nradius = 1\nscale = [2, 1, 2]\n";
        assert!(parse_scene_str(ok).is_ok(), "{:?}", parse_scene_str(ok).err());
        let bad = |text: &str, want: &str| {
            let e = parse_scene_str(text).err();
            assert!(
                matches!(&e, Some(K::InvalidValue { key, .. }) if key == want),
                "{text:?}: expected an error on {want}, got {e:?}"
            );
        };
        bad("[[object]]\nkind = \"sphere\"\nscale = [1, 2, 1]\n", "object[0].scale");
        bad("[[object]]\nkind = \"disc\"\nscale = [1, 1, 3]\n", "object[0].scale");
        bad("[[object]]\nkind = \"sphere\"\nradius = 0\n", "object[0].radius");
        bad("[[object]]\nkind = \"box\"\nradius = 1\n", "object[0].radius");
        bad("[[object]]\nkind = \"sphere\"\nsize = [1, 1, 1]\n", "object[0].size");
        bad("[[object]]\nkind = \"heightfield\"\nsize = [1, 1]\n", "object[0].path");
        bad("[[object]]\nkind = \"heightfield\"\npath = \"x.hgt\"\n", "object[0].size");
        bad(
            "[[object]]\nkind = \"heightfield\"\npath = \"x.hgt\"\nsize = [1, 1]\nrotation_deg = [0, 10, 0]\n",
            "object[0].rotation_deg",
        );
        bad(
            "[[object]]\nkind = \"heightfield\"\npath = \"x.hgt\"\nsize = [1, 1]\nheight_scale = -1\n",
            "object[0].height_scale",
        );
        bad("[[object]]\nkind = \"plane\"\npath = \"x.hgt\"\n", "object[0].path");
    }
}
