//! Participating media as scenes describe them: one validator behind the three syntaxes
//! that produce a [`MediumDesc`](crate::scene::MediumDesc) — scene-file `[[medium]]`
//! tables (`scene_file`), glTF node `extras` written by Blender's exporter (`gltf`), and the
//! `--fog` command-line spec (`fog_spec`) — plus the KHR_materials_volume mapping.
//!
//! Each syntax fills a [`MediumParams`] ("what the user gave", every field `None` when not
//! given; a scene file's `[[medium]]` deserialises straight into it) and calls
//! [`MediumParams::build`], which applies the documented defaults and the range checks. Its
//! errors ([`ParamError`](crate::scene::ParamError)) carry the key *as the user spelt it in
//! that syntax* (a [`KeyNames`] table per syntax), so the caller only adds its prefix
//! (`medium[0].`, `nodes[4].extras.`, `--fog`).
//!
//! Defaults (shared by all three syntaxes):
//! - kind: homogeneous, or height when a scale height is given;
//! - coefficients: one of explicit σ_s/σ_a (the missing one is 0), visibility (Ångström
//!   exponent [`DEFAULT_ANGSTROM`], albedo [`DEFAULT_ALBEDO`]) or Rayleigh air; none → error;
//! - phase: HG with `g` when g is given, approximate Mie when a droplet diameter is given,
//!   Rayleigh for Rayleigh air, otherwise Henyey–Greenstein with [`DEFAULT_HG_G`].
//!
//! Layout: this file holds the shared defaults and limits; `kinds` has the medium kinds,
//! phase names, [`SpectrumValue`], and each syntax's key names, `params`
//! the parameters and their validation, `length` lengths with units, `extras` media from
//! glTF node extras, `volume` the KHR_materials_volume mapping and `bounds` the
//! `[medium.bounds]` box and `boundary` the
//! boundary-mesh helpers.

mod boundary;
mod bounds;
mod extras;
mod kinds;
mod length;
mod params;
mod volume;

pub use boundary::{merge_meshes, open_edge_count};
pub use bounds::{BoundsKind, BoundsSection};
pub use extras::{medium_from_extras, stray_medium_keys};
pub use kinds::{
    EXTRAS_KEYS, EXTRAS_MEDIUM_KEYS, FOG_KEYS, KeyNames, MediumKind, PhaseKind, SpectrumValue,
    TOML_KEYS,
};
pub use length::{LengthValue, parse_length};
pub use params::{MediumParams, MediumParts, check_spectrum};
pub use volume::{volume_absorption, volume_medium};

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
