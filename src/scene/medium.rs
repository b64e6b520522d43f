//! Participating media as scenes describe them: one validator behind the three syntaxes
//! that produce a [`MediumDesc`] — scene-file `[[medium]]` tables (`scene_file`), glTF node
//! `extras` written by Blender's exporter (`gltf`), and the `--fog` command-line spec
//! (`fog_spec`) — plus the KHR_materials_volume mapping.
//!
//! Each syntax fills a [`MediumParams`] ("what the user gave", every field `None` when not
//! given) and calls [`MediumParams::build`], which applies the documented defaults and the
//! range checks. Its errors ([`MediumError`]) carry the key *as the user spelt it in that
//! syntax* (a [`KeyNames`] table per syntax), so the caller only adds its prefix
//! (`medium[0].`, `nodes[4].extras.`, `--fog`).
//!
//! Defaults (shared by all three syntaxes):
//! - kind: homogeneous, or height when a scale height is given;
//! - coefficients: one of explicit σ_s/σ_a (the missing one is 0), visibility (Ångström
//!   exponent [`DEFAULT_ANGSTROM`], albedo [`DEFAULT_ALBEDO`]) or Rayleigh air; none → error;
//! - phase: HG with `g` when g is given, approximate Mie when a droplet diameter is given,
//!   Rayleigh for Rayleigh air, otherwise Henyey–Greenstein with [`DEFAULT_HG_G`].

use super::types::*;
use serde::Deserialize;
use std::path::PathBuf;
use std::sync::Arc;

/// Default Henyey–Greenstein asymmetry when no phase is given (dimensionless, in (−1, 1)).
/// 0.8 is the aerosol/haze value used by Bruneton, Hillaire, Bevy and Cycles' sky, and at the
/// low end of measured fog (0.8–0.9): a sensible forward-scattering default for fog.
pub const DEFAULT_HG_G: f32 = 0.8;
/// Default droplet diameter for `phase = "mie"` without a diameter, µm (radiation fog is
/// about 5–15 µm).
pub const DEFAULT_DROPLET_UM: f32 = 10.0;
/// Largest droplet diameter accepted, µm: the Jendersie & d'Eon 2023 fit ends at 50 µm.
pub const MAX_DROPLET_UM: f32 = 50.0;
/// Default single-scattering albedo of a visibility-specified medium (dimensionless). Water
/// fog absorbs almost nothing in the visible (albedo > 0.999), so 1 = pure scattering; set
/// about 0.9 for polluted haze.
pub const DEFAULT_ALBEDO: f32 = 1.0;
/// Default Ångström exponent of a visibility-specified medium: 0 = grey (fog droplets are
/// much larger than the wavelength, so their extinction is flat).
pub const DEFAULT_ANGSTROM: f32 = 0.0;
/// Largest Ångström exponent accepted (4 = Rayleigh-like λ⁻⁴).
pub const MAX_ANGSTROM: f32 = 4.0;
/// Default voxels per side of a noise medium.
pub const DEFAULT_NOISE_RESOLUTION: u32 = 64;
/// Largest noise resolution accepted (512³ voxels = 512 MiB of f32).
pub const MAX_NOISE_RESOLUTION: u32 = 512;
/// Default noise seed.
pub const DEFAULT_NOISE_SEED: u32 = 0;
/// Default base height of height fog, m (world y where the density is 1).
pub const DEFAULT_BASE_HEIGHT_M: f32 = 0.0;

/// Medium kinds (`[[medium]] kind`, extras `participating_medium`, `--fog kind=`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MediumKind {
    /// Constant density inside the bounds.
    Homogeneous,
    /// Exponential height fog (needs a scale height).
    Height,
    /// Voxel grid read from a file (needs finite bounds).
    Grid,
    /// Procedural noise cloud (needs finite bounds).
    Noise,
}

impl MediumKind {
    /// Every kind, in documentation order.
    pub const ALL: [MediumKind; 4] =
        [MediumKind::Homogeneous, MediumKind::Height, MediumKind::Grid, MediumKind::Noise];

    /// The lowercase name used in every syntax.
    pub fn name(self) -> &'static str {
        match self {
            MediumKind::Homogeneous => "homogeneous",
            MediumKind::Height => "height",
            MediumKind::Grid => "grid",
            MediumKind::Noise => "noise",
        }
    }

    /// Parses a name (exact, lowercase); `None` when unknown.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// Phase-function names (`phase = ...` in every syntax).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PhaseKind {
    /// Isotropic.
    Isotropic,
    /// Rayleigh (1 + cos²θ).
    Rayleigh,
    /// Henyey–Greenstein with asymmetry `g` (default [`DEFAULT_HG_G`]).
    #[serde(alias = "henyey-greenstein")]
    Hg,
    /// Approximate Mie from a droplet diameter (default [`DEFAULT_DROPLET_UM`]).
    Mie,
}

impl PhaseKind {
    /// Every phase, in documentation order.
    pub const ALL: [PhaseKind; 4] =
        [PhaseKind::Isotropic, PhaseKind::Rayleigh, PhaseKind::Hg, PhaseKind::Mie];

    /// The lowercase name used in every syntax.
    pub fn name(self) -> &'static str {
        match self {
            PhaseKind::Isotropic => "isotropic",
            PhaseKind::Rayleigh => "rayleigh",
            PhaseKind::Hg => "hg",
            PhaseKind::Mie => "mie",
        }
    }

    /// Parses a name (`"henyey-greenstein"` is accepted for `hg`); `None` when unknown.
    pub fn from_name(s: &str) -> Option<Self> {
        if s == "henyey-greenstein" {
            return Some(PhaseKind::Hg);
        }
        Self::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// A coefficient as written in TOML or JSON: a number, `[r, g, b]` (linear Rec.709, upsampled)
/// or `[[nm, value], ...]` (tabulated); all in m⁻¹.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(
    untagged,
    expecting = "expected a number, an [r, g, b] array, or a [[wavelength_nm, value], ...] table (m⁻¹)"
)]
pub enum SpectrumValue {
    /// Same value at every wavelength, m⁻¹.
    Constant(f32),
    /// Linear RGB, m⁻¹ per channel.
    Rgb([f32; 3]),
    /// (wavelength nm, value m⁻¹) pairs, wavelengths strictly increasing.
    Table(Vec<[f32; 2]>),
}

impl From<SpectrumValue> for SpectrumDesc {
    fn from(v: SpectrumValue) -> Self {
        match v {
            SpectrumValue::Constant(c) => SpectrumDesc::Constant(c),
            SpectrumValue::Rgb(c) => SpectrumDesc::Rgb(c),
            SpectrumValue::Table(t) => SpectrumDesc::Table(t),
        }
    }
}

/// A medium error: the key (as spelt in the syntax at hand, without prefix) and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct MediumError {
    /// The offending key, e.g. `sigma_s` or `hg_g`.
    pub key: String,
    /// What is wrong, including the bad value.
    pub message: String,
}

impl MediumError {
    /// Builds an error for `key`.
    pub fn new(key: &str, message: impl Into<String>) -> Self {
        Self { key: key.to_string(), message: message.into() }
    }
}

/// How one syntax spells each medium parameter (for error messages).
#[derive(Clone, Copy, Debug)]
pub struct KeyNames {
    /// Kind key.
    pub kind: &'static str,
    /// σ_s key.
    pub sigma_s: &'static str,
    /// σ_a key.
    pub sigma_a: &'static str,
    /// Visibility key.
    pub visibility: &'static str,
    /// Ångström exponent key.
    pub angstrom: &'static str,
    /// Albedo key.
    pub albedo: &'static str,
    /// Rayleigh scale key.
    pub rayleigh: &'static str,
    /// Phase key.
    pub phase: &'static str,
    /// HG asymmetry key.
    pub g: &'static str,
    /// Droplet diameter key.
    pub droplet: &'static str,
    /// Base height key.
    pub base_height: &'static str,
    /// Scale height key.
    pub scale_height: &'static str,
    /// Grid file key.
    pub file: &'static str,
    /// Noise resolution key.
    pub resolution: &'static str,
    /// Noise seed key.
    pub seed: &'static str,
    /// Bounds key.
    pub bounds: &'static str,
}

/// Scene-file (`[[medium]]`) spelling.
pub const TOML_KEYS: KeyNames = KeyNames {
    kind: "kind",
    sigma_s: "sigma_s",
    sigma_a: "sigma_a",
    visibility: "visibility",
    angstrom: "angstrom",
    albedo: "albedo",
    rayleigh: "rayleigh",
    phase: "phase",
    g: "g",
    droplet: "droplet_um",
    base_height: "base_height",
    scale_height: "scale_height",
    file: "file",
    resolution: "resolution",
    seed: "seed",
    bounds: "bounds",
};

/// glTF node-extras (Blender Custom Properties) spelling.
pub const EXTRAS_KEYS: KeyNames = KeyNames {
    kind: "participating_medium",
    sigma_s: "sigma_s_per_m",
    sigma_a: "sigma_a_per_m",
    visibility: "visibility_m",
    angstrom: "angstrom",
    albedo: "albedo",
    rayleigh: "rayleigh",
    phase: "phase",
    g: "hg_g",
    droplet: "droplet_um",
    base_height: "base_height_m",
    scale_height: "scale_height_m",
    file: "grid_file",
    resolution: "noise_resolution",
    seed: "noise_seed",
    bounds: "mesh",
};

/// `--fog` spelling.
pub const FOG_KEYS: KeyNames = KeyNames {
    kind: "kind",
    sigma_s: "sigma_s",
    sigma_a: "sigma_a",
    visibility: "visibility",
    angstrom: "angstrom",
    albedo: "albedo",
    rayleigh: "rayleigh",
    phase: "phase",
    g: "g",
    droplet: "droplet",
    base_height: "base",
    scale_height: "height",
    file: "file",
    resolution: "resolution",
    seed: "seed",
    bounds: "min",
};

/// Every extras key the glTF loader reads on a medium node.
pub const EXTRAS_MEDIUM_KEYS: &[&str] = &[
    "participating_medium",
    "sigma_s_per_m",
    "sigma_a_per_m",
    "visibility_m",
    "angstrom",
    "albedo",
    "rayleigh",
    "phase",
    "hg_g",
    "droplet_um",
    "base_height_m",
    "scale_height_m",
    "grid_file",
    "noise_resolution",
    "noise_seed",
];

/// Medium parameters as a syntax gave them (`None` = not given), before defaults/validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MediumParams {
    /// Kind (`None` → height if a scale height is given, else homogeneous).
    pub kind: Option<MediumKind>,
    /// σ_s, m⁻¹.
    pub sigma_s: Option<SpectrumDesc>,
    /// σ_a, m⁻¹.
    pub sigma_a: Option<SpectrumDesc>,
    /// Meteorological visibility, m.
    pub visibility_m: Option<f32>,
    /// Ångström exponent (with visibility).
    pub angstrom: Option<f32>,
    /// Single-scattering albedo (with visibility).
    pub albedo: Option<f32>,
    /// Rayleigh-air scale.
    pub rayleigh: Option<f32>,
    /// Phase function.
    pub phase: Option<PhaseKind>,
    /// HG asymmetry.
    pub g: Option<f32>,
    /// Droplet diameter, µm.
    pub droplet_um: Option<f32>,
    /// Height fog base height, m.
    pub base_height_m: Option<f32>,
    /// Height fog scale height, m.
    pub scale_height_m: Option<f32>,
    /// Grid file (already resolved against the referring file's folder by the caller).
    pub file: Option<PathBuf>,
    /// Noise voxels per side.
    pub resolution: Option<u32>,
    /// Noise seed.
    pub seed: Option<u32>,
}

/// What [`MediumParams::build`] produces (everything of a [`MediumDesc`] but name and bounds).
#[derive(Clone, Debug, PartialEq)]
pub struct MediumParts {
    /// Coefficients.
    pub coefficients: CoefficientsDesc,
    /// Density.
    pub density: DensityDesc,
    /// Phase function.
    pub phase: PhaseDesc,
}

impl MediumParts {
    /// Assembles the full description.
    pub fn into_desc(self, name: String, bounds: BoundsDesc) -> MediumDesc {
        MediumDesc {
            name,
            coefficients: self.coefficients,
            density: self.density,
            bounds,
            phase: self.phase,
        }
    }
}

fn finite_in(
    key: &str,
    v: Option<f32>,
    ok: impl Fn(f32) -> bool,
    range: &str,
) -> Result<(), MediumError> {
    match v {
        Some(x) if !(x.is_finite() && ok(x)) => {
            Err(MediumError::new(key, format!("{x} must be finite and {range}")))
        }
        _ => Ok(()),
    }
}

/// Checks a coefficient spectrum: finite, ≥ 0; tables non-empty with strictly increasing
/// positive wavelengths.
pub fn check_spectrum(key: &str, s: &SpectrumDesc) -> Result<(), MediumError> {
    let bad = |m: String| Err(MediumError::new(key, m));
    match s {
        SpectrumDesc::Constant(c) => {
            if !(c.is_finite() && *c >= 0.0) {
                return bad(format!("{c} m⁻¹ must be finite and ≥ 0"));
            }
        }
        SpectrumDesc::Rgb(c) => {
            if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return bad(format!("{c:?} m⁻¹: each component must be finite and ≥ 0"));
            }
        }
        SpectrumDesc::Table(t) => {
            if t.is_empty() {
                return bad("a [[nm, value], ...] table needs at least one entry".into());
            }
            for (i, [nm, v]) in t.iter().enumerate() {
                if !(nm.is_finite() && *nm > 0.0) {
                    return bad(format!("entry {i}: wavelength {nm} nm must be finite and > 0"));
                }
                if !(v.is_finite() && *v >= 0.0) {
                    return bad(format!("entry {i}: value {v} m⁻¹ must be finite and ≥ 0"));
                }
            }
            if let Some((i, [a, b])) = t.windows(2).enumerate().find_map(|(i, w)| match w {
                [a, b] if b[0] <= a[0] => Some((i, [a[0], b[0]])),
                _ => None,
            }) {
                return bad(format!(
                    "wavelengths must increase strictly ({a} nm then {b} nm at entry {})",
                    i + 1
                ));
            }
        }
    }
    Ok(())
}

impl MediumParams {
    /// Applies defaults and validates. `bounded`: the medium has finite bounds (a box or a
    /// mesh); grid and noise media need them.
    pub fn build(&self, k: &KeyNames, bounded: bool) -> Result<MediumParts, MediumError> {
        let kind = self.kind.unwrap_or(if self.scale_height_m.is_some() {
            MediumKind::Height
        } else {
            MediumKind::Homogeneous
        });
        let only_for = |key: &str, given: bool, what: &str| -> Result<(), MediumError> {
            if given { Err(MediumError::new(key, format!("is only used {what}"))) } else { Ok(()) }
        };

        // Coefficients: exactly one group.
        let explicit = self.sigma_s.is_some() || self.sigma_a.is_some();
        let groups: Vec<&str> = [
            (explicit, if self.sigma_s.is_some() { k.sigma_s } else { k.sigma_a }),
            (self.visibility_m.is_some(), k.visibility),
            (self.rayleigh.is_some(), k.rayleigh),
        ]
        .into_iter()
        .filter_map(|(given, key)| given.then_some(key))
        .collect();
        if let [first, second, ..] = groups.as_slice() {
            return Err(MediumError::new(
                second,
                format!(
                    "conflicts with `{first}`: give exactly one of {}/{}, {} or {}",
                    k.sigma_s, k.sigma_a, k.visibility, k.rayleigh
                ),
            ));
        }
        if self.visibility_m.is_none() {
            only_for(k.angstrom, self.angstrom.is_some(), &format!("with `{}`", k.visibility))?;
            only_for(k.albedo, self.albedo.is_some(), &format!("with `{}`", k.visibility))?;
        }
        let coefficients = if explicit {
            let zero = SpectrumDesc::Constant(0.0);
            let sigma_s = self.sigma_s.clone().unwrap_or(zero.clone());
            let sigma_a = self.sigma_a.clone().unwrap_or(zero);
            check_spectrum(k.sigma_s, &sigma_s)?;
            check_spectrum(k.sigma_a, &sigma_a)?;
            CoefficientsDesc::Explicit { sigma_s, sigma_a }
        } else if let Some(v) = self.visibility_m {
            finite_in(k.visibility, Some(v), |x| x > 0.0, "> 0 m")?;
            finite_in(
                k.angstrom,
                self.angstrom,
                |x| (0.0..=MAX_ANGSTROM).contains(&x),
                &format!("in [0, {MAX_ANGSTROM}]"),
            )?;
            finite_in(k.albedo, self.albedo, |x| (0.0..=1.0).contains(&x), "in [0, 1]")?;
            CoefficientsDesc::Visibility {
                visibility_m: v,
                angstrom_exponent: self.angstrom.unwrap_or(DEFAULT_ANGSTROM),
                albedo: self.albedo.unwrap_or(DEFAULT_ALBEDO),
            }
        } else if let Some(s) = self.rayleigh {
            finite_in(k.rayleigh, Some(s), |x| x > 0.0, "> 0 (1 = sea-level air)")?;
            CoefficientsDesc::RayleighAir { scale: s }
        } else {
            return Err(MediumError::new(
                k.sigma_s,
                format!(
                    "a medium needs coefficients: `{}` (and/or `{}`), `{}` or `{}`",
                    k.sigma_s, k.sigma_a, k.visibility, k.rayleigh
                ),
            ));
        };

        // Density.
        let for_kind = |key: &str, given: bool, need: MediumKind| -> Result<(), MediumError> {
            if given && kind != need {
                Err(MediumError::new(
                    key,
                    format!(
                        "is only used by {} media (this one is {}; set `{}`)",
                        need.name(),
                        kind.name(),
                        k.kind
                    ),
                ))
            } else {
                Ok(())
            }
        };
        for_kind(k.base_height, self.base_height_m.is_some(), MediumKind::Height)?;
        for_kind(k.scale_height, self.scale_height_m.is_some(), MediumKind::Height)?;
        for_kind(k.file, self.file.is_some(), MediumKind::Grid)?;
        for_kind(k.resolution, self.resolution.is_some(), MediumKind::Noise)?;
        for_kind(k.seed, self.seed.is_some(), MediumKind::Noise)?;
        let density = match kind {
            MediumKind::Homogeneous => DensityDesc::Constant,
            MediumKind::Height => {
                let h = self.scale_height_m.ok_or_else(|| {
                    MediumError::new(k.scale_height, "required for height media (m, > 0)")
                })?;
                finite_in(k.scale_height, Some(h), |x| x > 0.0, "> 0 m")?;
                finite_in(k.base_height, self.base_height_m, |_| true, "in m")?;
                DensityDesc::Height {
                    base_height_m: self.base_height_m.unwrap_or(DEFAULT_BASE_HEIGHT_M),
                    scale_height_m: h,
                }
            }
            MediumKind::Grid => {
                let f = self
                    .file
                    .clone()
                    .ok_or_else(|| MediumError::new(k.file, "required for grid media"))?;
                if f.as_os_str().is_empty() {
                    return Err(MediumError::new(k.file, "must not be empty"));
                }
                DensityDesc::GridFile(f)
            }
            MediumKind::Noise => {
                let resolution = self.resolution.unwrap_or(DEFAULT_NOISE_RESOLUTION);
                if !(1..=MAX_NOISE_RESOLUTION).contains(&resolution) {
                    return Err(MediumError::new(
                        k.resolution,
                        format!("{resolution} not in 1..={MAX_NOISE_RESOLUTION}"),
                    ));
                }
                DensityDesc::Noise { resolution, seed: self.seed.unwrap_or(DEFAULT_NOISE_SEED) }
            }
        };
        if matches!(kind, MediumKind::Grid | MediumKind::Noise) && !bounded {
            return Err(MediumError::new(
                k.bounds,
                format!("a {} medium needs finite (box) bounds", kind.name()),
            ));
        }

        // Phase.
        finite_in(k.g, self.g, |x| x > -1.0 && x < 1.0, "in (−1, 1)")?;
        finite_in(
            k.droplet,
            self.droplet_um,
            |x| x > 0.0 && x <= MAX_DROPLET_UM,
            &format!("in (0, {MAX_DROPLET_UM}] µm (range of the approximate-Mie fit)"),
        )?;
        let phase_for = |p: PhaseKind| format!("with `{} = {}`", k.phase, p.name());
        let phase = match self.phase {
            Some(p @ (PhaseKind::Isotropic | PhaseKind::Rayleigh)) => {
                only_for(k.g, self.g.is_some(), &phase_for(PhaseKind::Hg))?;
                only_for(k.droplet, self.droplet_um.is_some(), &phase_for(PhaseKind::Mie))?;
                if p == PhaseKind::Isotropic { PhaseDesc::Isotropic } else { PhaseDesc::Rayleigh }
            }
            Some(PhaseKind::Hg) => {
                only_for(k.droplet, self.droplet_um.is_some(), &phase_for(PhaseKind::Mie))?;
                PhaseDesc::HenyeyGreenstein { g: self.g.unwrap_or(DEFAULT_HG_G) }
            }
            Some(PhaseKind::Mie) => {
                only_for(k.g, self.g.is_some(), &phase_for(PhaseKind::Hg))?;
                PhaseDesc::Mie {
                    droplet_diameter_um: self.droplet_um.unwrap_or(DEFAULT_DROPLET_UM),
                }
            }
            None => match (self.g, self.droplet_um) {
                (Some(_), Some(_)) => {
                    return Err(MediumError::new(
                        k.droplet,
                        format!(
                            "conflicts with `{}`: an HG asymmetry or a Mie droplet size, not both",
                            k.g
                        ),
                    ));
                }
                (Some(g), None) => PhaseDesc::HenyeyGreenstein { g },
                (None, Some(d)) => PhaseDesc::Mie { droplet_diameter_um: d },
                (None, None) if matches!(coefficients, CoefficientsDesc::RayleighAir { .. }) => {
                    PhaseDesc::Rayleigh
                }
                (None, None) => PhaseDesc::HenyeyGreenstein { g: DEFAULT_HG_G },
            },
        };
        Ok(MediumParts { coefficients, density, phase })
    }
}

/// Parses a length with an optional unit suffix (`km`, `m`, `cm`, `mm`, `um`/`µm`, `nm`;
/// bare numbers are metres), e.g. `"300m"`, `"2km"`, `"10um"`. Returns metres (finite).
pub fn parse_length(text: &str) -> Result<f32, String> {
    let t = text.trim();
    // f64 arithmetic, so "20mm" is exactly the f32 nearest 0.02 (as "0.02" would be).
    const UNITS: &[(&str, f64)] = &[
        ("km", 1e3),
        ("cm", 1e-2),
        ("mm", 1e-3),
        ("um", 1e-6),
        ("µm", 1e-6),
        ("μm", 1e-6),
        ("nm", 1e-9),
        ("m", 1.0),
    ];
    let (num, factor) = UNITS
        .iter()
        .find_map(|(u, f)| t.strip_suffix(u).map(|n| (n.trim_end(), *f)))
        .unwrap_or((t, 1.0));
    let v: f64 = num.parse().map_err(|_| {
        format!("`{text}` is not a length (a number with optional unit km, m, cm, mm, um, nm)")
    })?;
    let m = (v * factor) as f32;
    if m.is_finite() { Ok(m) } else { Err(format!("`{text}` must be finite")) }
}

/// A length as written in TOML: a number (metres) or a string with a unit (`"300m"`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged, expecting = "expected a length: a number of metres or a string such as \"300m\"")]
pub enum LengthValue {
    /// Metres.
    Metres(f32),
    /// Number with unit suffix, see [`parse_length`].
    Text(String),
}

impl LengthValue {
    /// Metres.
    pub fn metres(&self) -> Result<f32, String> {
        match self {
            LengthValue::Metres(m) => Ok(*m),
            LengthValue::Text(t) => parse_length(t),
        }
    }
}

/// The medium described by glTF node `extras`, if they have a `participating_medium` key.
///
/// Returns `Ok(None)` when there is no such key, else the parts plus the extras keys that
/// are not medium keys (the caller warns about them). `resolve` turns a `grid_file` value
/// into a path (relative to the glTF file). Errors name the extras key.
pub fn medium_from_extras(
    extras: &serde_json::Value,
    resolve: impl Fn(&str) -> PathBuf,
) -> Result<Option<(MediumParts, Vec<String>)>, MediumError> {
    let Some(obj) = extras.as_object() else { return Ok(None) };
    let Some(kind_v) = obj.get("participating_medium") else { return Ok(None) };
    let k = &EXTRAS_KEYS;
    let kind_names = MediumKind::ALL.map(MediumKind::name).join(", ");
    let kind = match kind_v.as_str() {
        Some(s) => MediumKind::from_name(s).ok_or_else(|| {
            MediumError::new(k.kind, format!("unknown medium kind \"{s}\" (expected {kind_names})"))
        })?,
        None => {
            return Err(MediumError::new(
                k.kind,
                format!("expected a string ({kind_names}), got {kind_v}"),
            ));
        }
    };
    let num = |key: &str| -> Result<Option<f32>, MediumError> {
        match obj.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_f64()
                .map(|x| Some(x as f32))
                .ok_or_else(|| MediumError::new(key, format!("expected a number, got {v}"))),
        }
    };
    let int = |key: &str| -> Result<Option<u32>, MediumError> {
        match obj.get(key) {
            None => Ok(None),
            Some(v) => v.as_u64().and_then(|x| u32::try_from(x).ok()).map(Some).ok_or_else(|| {
                MediumError::new(key, format!("expected a non-negative integer, got {v}"))
            }),
        }
    };
    let spectrum = |key: &str| -> Result<Option<SpectrumDesc>, MediumError> {
        match obj.get(key) {
            None => Ok(None),
            Some(v) => serde_json::from_value::<SpectrumValue>(v.clone())
                .map(|s| Some(s.into()))
                .map_err(|_| {
                    MediumError::new(
                        key,
                        format!(
                            "expected a number, an [r, g, b] array or a [[nm, value], ...] \
                             table (m⁻¹), got {v}"
                        ),
                    )
                }),
        }
    };
    let phase = match obj.get(k.phase) {
        None => None,
        Some(v) => {
            let names = PhaseKind::ALL.map(PhaseKind::name).join(", ");
            let s = v.as_str().ok_or_else(|| {
                MediumError::new(k.phase, format!("expected a string ({names}), got {v}"))
            })?;
            Some(PhaseKind::from_name(s).ok_or_else(|| {
                MediumError::new(k.phase, format!("unknown phase \"{s}\" (expected {names})"))
            })?)
        }
    };
    let file = match obj.get(k.file) {
        None => None,
        Some(v) => Some(resolve(v.as_str().ok_or_else(|| {
            MediumError::new(k.file, format!("expected a file name string, got {v}"))
        })?)),
    };
    let params = MediumParams {
        kind: Some(kind),
        sigma_s: spectrum(k.sigma_s)?,
        sigma_a: spectrum(k.sigma_a)?,
        visibility_m: num(k.visibility)?,
        angstrom: num(k.angstrom)?,
        albedo: num(k.albedo)?,
        rayleigh: num(k.rayleigh)?,
        phase,
        g: num(k.g)?,
        droplet_um: num(k.droplet)?,
        base_height_m: num(k.base_height)?,
        scale_height_m: num(k.scale_height)?,
        file,
        resolution: int(k.resolution)?,
        seed: int(k.seed)?,
    };
    let parts = params.build(k, true)?;
    let unknown =
        obj.keys().filter(|key| !EXTRAS_MEDIUM_KEYS.contains(&key.as_str())).cloned().collect();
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

/// KHR_materials_volume → the absorption coefficient σ_a = −ln(c)/d per RGB channel, m⁻¹,
/// for attenuation colour `c` and attenuation distance `d`.
///
/// `None` when there is no absorbing interior: `d` is +∞ (the extension default), or every
/// channel of `c` is ≥ 1. Channels are clamped to [1e-6, 1] first (a colour of 0 would mean
/// infinite absorption; 1e-6 gives σ_a = 13.8/d), and a non-finite or non-positive `d` is
/// treated as "no attenuation"; the second value lists the fixes made (for warnings).
pub fn volume_absorption(volume: &VolumeDesc) -> (Option<[f32; 3]>, Vec<String>) {
    let mut notes = Vec::new();
    let d = volume.attenuation_distance;
    if d == f32::INFINITY {
        return (None, notes);
    }
    if !(d.is_finite() && d > 0.0) {
        notes.push(format!("attenuationDistance {d} is not > 0; no absorption"));
        return (None, notes);
    }
    let c = volume.attenuation_color.map(|x| {
        let y = if x.is_finite() { x.clamp(1e-6, 1.0) } else { 1.0 };
        if y != x {
            notes.push(format!("attenuationColor component {x} clamped to {y}"));
        }
        y
    });
    let sigma_a = c.map(|x| (-x.ln() / d).max(0.0));
    if sigma_a.iter().all(|&s| s == 0.0) { (None, notes) } else { (Some(sigma_a), notes) }
}

/// The absorbing interior of a transmissive KHR_materials_volume mesh: σ_a from
/// [`volume_absorption`] as RGB, σ_s = 0, isotropic phase, constant density, bounded by the
/// mesh (which stays a drawn surface: it is the glass boundary).
pub fn volume_medium(
    name: String,
    sigma_a: [f32; 3],
    mesh: Arc<MeshData>,
    transform: glam::Mat4,
) -> MediumDesc {
    MediumDesc {
        name,
        coefficients: CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.0),
            sigma_a: SpectrumDesc::Rgb(sigma_a),
        },
        density: DensityDesc::Constant,
        bounds: BoundsDesc::Mesh { mesh, transform },
        phase: PhaseDesc::Isotropic,
    }
}

/// Number of mesh edges (after welding vertices with identical positions) not shared by
/// exactly two triangles: 0 for a closed, manifold boundary.
pub fn open_edge_count(mesh: &MeshData) -> usize {
    use std::collections::HashMap;
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let key = p.to_array().map(|x| (x + 0.0).to_bits());
            let n = ids.len() as u32;
            *ids.entry(key).or_insert(n)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        let v = [0, 1, 2].map(|i| welded.get(t[i] as usize).copied().unwrap_or(u32::MAX));
        for (a, b) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
            if a != b {
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
    }
    edges.values().filter(|&&n| n != 2).count()
}

/// One mesh from several primitives (positions, normals, indices; material of the first),
/// for a medium boundary made of several primitives. A single primitive is returned as is.
pub fn merge_meshes(name: &str, parts: &[Arc<MeshData>]) -> Option<Arc<MeshData>> {
    match parts {
        [] => None,
        [one] => Some(Arc::clone(one)),
        [first, ..] => {
            let mut m =
                MeshData { name: name.to_string(), material: first.material, ..Default::default() };
            for p in parts {
                let base = m.positions.len() as u32;
                m.positions.extend_from_slice(&p.positions);
                if p.normals.len() == p.positions.len() {
                    m.normals.extend_from_slice(&p.normals);
                } else {
                    m.normals.extend(std::iter::repeat_n(glam::Vec3::Y, p.positions.len()));
                }
                m.indices.extend(p.indices.iter().map(|i| i + base));
            }
            Some(Arc::new(m))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sigma(s: f32, a: f32) -> MediumParams {
        MediumParams {
            sigma_s: Some(SpectrumDesc::Constant(s)),
            sigma_a: Some(SpectrumDesc::Constant(a)),
            ..Default::default()
        }
    }

    fn err_key(p: &MediumParams, bounded: bool) -> String {
        match p.build(&TOML_KEYS, bounded) {
            Ok(parts) => format!("built {parts:?}"),
            Err(e) => e.key,
        }
    }

    #[test]
    fn defaults_fog_is_forward_hg() {
        let parts = sigma(0.02, 0.0).build(&TOML_KEYS, false);
        assert_eq!(
            parts.map(|p| (p.density, p.phase)),
            Ok((DensityDesc::Constant, PhaseDesc::HenyeyGreenstein { g: DEFAULT_HG_G })),
            "homogeneous HG 0.8 by default"
        );
        let p = MediumParams { rayleigh: Some(1.0), ..Default::default() };
        assert_eq!(
            p.build(&TOML_KEYS, false).map(|p| p.phase),
            Ok(PhaseDesc::Rayleigh),
            "Rayleigh air gets the Rayleigh phase"
        );
        let p = MediumParams { visibility_m: Some(300.0), ..Default::default() };
        assert_eq!(
            p.build(&TOML_KEYS, false).map(|p| p.coefficients),
            Ok(CoefficientsDesc::Visibility {
                visibility_m: 300.0,
                angstrom_exponent: DEFAULT_ANGSTROM,
                albedo: DEFAULT_ALBEDO
            }),
            "visibility defaults"
        );
        let p = MediumParams { sigma_s: Some(SpectrumDesc::Constant(0.1)), ..Default::default() };
        assert!(
            matches!(
                p.build(&TOML_KEYS, false).map(|p| p.coefficients),
                Ok(CoefficientsDesc::Explicit { sigma_a: SpectrumDesc::Constant(0.0), .. })
            ),
            "sigma_a defaults to 0"
        );
        let p = MediumParams { scale_height_m: Some(50.0), ..sigma(0.01, 0.0) };
        assert_eq!(
            p.build(&TOML_KEYS, false).map(|p| p.density),
            Ok(DensityDesc::Height { base_height_m: 0.0, scale_height_m: 50.0 }),
            "scale height implies height fog"
        );
    }

    #[test]
    fn validation_names_keys() {
        let neg = sigma(-1.0, 0.0);
        assert_eq!(err_key(&neg, false), "sigma_s", "negative sigma_s");
        let g = MediumParams { g: Some(1.5), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&g, false), "g", "g out of range");
        let g = MediumParams { g: Some(-1.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&g, false), "g", "g = −1 excluded");
        let both = MediumParams { visibility_m: Some(100.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&both, false), "visibility", "conflicting coefficient groups");
        let none = MediumParams::default();
        assert_eq!(err_key(&none, false), "sigma_s", "no coefficients");
        let vis = MediumParams { visibility_m: Some(0.0), ..Default::default() };
        assert_eq!(err_key(&vis, false), "visibility", "zero visibility");
        let alb = MediumParams { albedo: Some(0.5), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&alb, false), "albedo", "albedo without visibility");
        let h = MediumParams {
            kind: Some(MediumKind::Height),
            scale_height_m: Some(0.0),
            ..sigma(0.1, 0.0)
        };
        assert_eq!(err_key(&h, false), "scale_height", "scale height 0");
        let h = MediumParams { kind: Some(MediumKind::Height), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&h, false), "scale_height", "height fog without scale height");
        let grid = MediumParams {
            kind: Some(MediumKind::Grid),
            file: Some("a.brumegrid".into()),
            ..sigma(0.1, 0.0)
        };
        assert_eq!(err_key(&grid, false), "bounds", "grid without bounds");
        assert!(grid.build(&TOML_KEYS, true).is_ok(), "grid with bounds");
        let noise = MediumParams { kind: Some(MediumKind::Noise), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&noise, false), "bounds", "noise without bounds");
        let seed = MediumParams { seed: Some(3), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&seed, false), "seed", "seed on a homogeneous medium");
        let mix = MediumParams { g: Some(0.5), droplet_um: Some(10.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&mix, false), "droplet_um", "g and droplet together");
        let iso =
            MediumParams { phase: Some(PhaseKind::Isotropic), g: Some(0.5), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&iso, false), "g", "g with isotropic phase");
        let d = MediumParams { droplet_um: Some(80.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&d, false), "droplet_um", "droplet beyond the fit");
        let nan = MediumParams {
            sigma_a: Some(SpectrumDesc::Rgb([0.1, f32::NAN, 0.0])),
            ..sigma(0.1, 0.0)
        };
        assert_eq!(err_key(&nan, false), "sigma_a", "NaN component");
        let table = MediumParams {
            sigma_s: Some(SpectrumDesc::Table(vec![[500.0, 0.1], [400.0, 0.1]])),
            ..Default::default()
        };
        assert_eq!(err_key(&table, false), "sigma_s", "decreasing wavelengths");
    }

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

    #[test]
    fn lengths_with_units() {
        assert_eq!(parse_length("300m"), Ok(300.0), "metres");
        assert_eq!(parse_length("2km"), Ok(2000.0), "kilometres");
        assert_eq!(parse_length("2.5"), Ok(2.5), "bare = metres");
        assert_eq!(parse_length(" 5 m "), Ok(5.0), "spaces");
        assert!(parse_length("10um").is_ok_and(|m| (m - 1e-5).abs() < 1e-12), "micrometres");
        assert!(parse_length("10µm").is_ok_and(|m| (m - 1e-5).abs() < 1e-12), "µ sign");
        assert!(parse_length("3 furlongs").is_err(), "unknown unit");
        assert!(parse_length("inf").is_err(), "infinite");
        assert!(parse_length("").is_err(), "empty");
    }

    #[test]
    fn khr_volume_absorption() {
        let v = VolumeDesc {
            thickness: 1.0,
            attenuation_distance: 0.5,
            attenuation_color: [0.1, 0.5, 1.0],
        };
        let (s, notes) = volume_absorption(&v);
        let want = [-(0.1f32.ln()) / 0.5, -(0.5f32.ln()) / 0.5, 0.0];
        assert_eq!(s, Some(want), "−ln(c)/d per channel");
        assert!(notes.is_empty(), "no fixes: {notes:?}");
        let inf = VolumeDesc { attenuation_distance: f32::INFINITY, ..v };
        assert_eq!(volume_absorption(&inf).0, None, "infinite distance: no medium");
        let white = VolumeDesc { attenuation_color: [1.0; 3], ..v };
        assert_eq!(volume_absorption(&white).0, None, "white: no absorption");
        let black = VolumeDesc { attenuation_color: [0.0, 1.0, 1.0], ..v };
        let (s, notes) = volume_absorption(&black);
        assert!(s.is_some_and(|s| s[0].is_finite() && s[0] > 20.0), "black clamped: {s:?}");
        assert_eq!(notes.len(), 1, "one fix noted: {notes:?}");
    }

    #[test]
    fn closed_box_has_no_open_edges() {
        let b = super::super::primitives::box_mesh(glam::Vec3::ONE);
        assert_eq!(open_edge_count(&b), 0, "box (split normals) is closed once welded");
        let q = super::super::primitives::quad_mesh(glam::Vec2::ONE);
        assert_eq!(open_edge_count(&q), 4, "a quad has 4 boundary edges");
    }
}
