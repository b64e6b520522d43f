//! Medium kinds, phase names, coefficient values, and how each syntax
//! spells the medium keys.

use crate::names::name_table;
use crate::scene::types::*;
use serde::Deserialize;

/// Medium kinds (`[[medium]] kind`, extras `participating_medium`, `--fog kind=`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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

// The lowercase names used in every syntax (a scene file's too: serde reads them here).
name_table!(
    MediumKind {
        Homogeneous => "homogeneous",
        Height => "height",
        Grid => "grid",
        Noise => "noise",
    },
    deserialize = "medium kind"
);

/// Phase-function names (`phase = ...` in every syntax).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhaseKind {
    /// Isotropic.
    Isotropic,
    /// Rayleigh (1 + cos²θ).
    Rayleigh,
    /// Henyey–Greenstein with asymmetry `g` (default [`DEFAULT_HG_G`](super::DEFAULT_HG_G)).
    Hg,
    /// Approximate Mie from a droplet diameter (default
    /// [`DEFAULT_DROPLET_UM`](super::DEFAULT_DROPLET_UM)).
    Mie,
}

// The lowercase names used in every syntax, a scene file's too (`henyey-greenstein` is
// accepted for `hg`).
name_table!(
    PhaseKind {
        Isotropic => "isotropic",
        Rayleigh => "rayleigh",
        Hg => "hg" | "henyey-greenstein",
        Mie => "mie",
    },
    deserialize = "phase"
);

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

/// How one syntax spells each medium parameter (for error messages).
#[derive(Clone, Copy, Debug)]
pub struct KeyNames {
    /// Kind key.
    pub kind: &'static str,
    /// σ_s key.
    pub sigma_s: &'static str,
    /// σ_a key.
    pub sigma_a: &'static str,
    /// Visibility key (with a unit; a syntax that has only a metres key names that here).
    pub visibility: &'static str,
    /// Visibility-in-metres key.
    pub visibility_m: &'static str,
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
    visibility_m: "visibility_m",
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
    visibility_m: "visibility_m",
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
    visibility_m: "visibility",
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
