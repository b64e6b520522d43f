//! `[[medium]]` and `[medium.bounds]`: participating media (defaults and checks shared
//! with glTF extras and `--fog`, see [`crate::scene::medium`]).

use super::assets::transform_from;
use super::checks::check_finite3;
use crate::scene::error::SceneErrorKind as K;
use crate::scene::params::ParamError;
use crate::scene::medium::{
    LengthValue, MediumKind, MediumParams, PhaseKind, SpectrumValue, TOML_KEYS,
};
use crate::scene::types::*;
use glam::Vec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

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
        let named = |e: ParamError| K::InvalidValue {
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
