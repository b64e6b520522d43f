//! Daylight sky and sun: Preetham 1999, Perez 1993 and Hošek–Wilkie 2012/2013 sky
//! models, a physical atmosphere, the solar disc as a sampled light, the sun position, a tabulated (importance
//! sampled) sky, and a lat-long renderer.
//!
//! What lives where:
//! - [`preetham`]: Preetham, Shirley & Smits 1999 sky (Perez function, turbidity fits, CIE
//!   daylight spectra) and its attenuated sun spectrum;
//! - [`perez`]: Perez et al. 1993 all-weather sky from ε/Δ or DNI/DHI (Radiance `gendaylit`
//!   style), normalised to the diffuse horizontal illuminance, D65 colour;
//! - [`hosek`]: Hošek & Wilkie 2012 spectral sky (11 bands, 320–720 nm) and the 2013 solar
//!   radiance function with limb darkening;
//! - [`sun`]: [`Sun`] (radiance, uniform-cone sampling, pdf, irradiance) and the sun position
//!   ([`sun_direction_from_angles`], [`solar_position`], NOAA algorithm);
//! - [`model`]: the closed [`SkyModel`] enum, the shared rules (black ground, twilight
//!   falloff, clamping) and [`SkyParams`], which builds a model and its sun;
//! - [`table`]: [`SkyTable`], the sky tabulated in a lat-long grid with bilinear lookup and
//!   luminance × sin θ importance sampling;
//! - [`envmap`]: lat-long HDRI environment maps (.exr, .hdr) loaded as a [`SkyTable`] in the
//!   same convention (linear RGB illuminant basis, rotation, scale);
//! - [`latlong`]: [`render_latlong`], a deterministic lat-long image for `brume sky`;
//! - [`atmosphere`]: the physical atmosphere (spherical planet, Rayleigh + Mie + ozone):
//!   Hillaire 2020 tables ([`PhysicalSky`]) and the brute-force path-traced reference;
//! - `assemble`: [`assemble_sky`], the render's sky from the scene's sky, sun and sun lamp
//!   (model, parameters, table, sun disc, description);
//! - `data` / `json`: the embedded data files of `assets/sky/` (parsed once).
//!
//! Conventions: +Y up; elevation e, azimuth a ↦ `(cos e cos a, sin e, cos e sin a)` (a from
//! +X towards +Z); compass north = −Z, east = +X. Angles in public APIs are degrees where the
//! name says `_deg`, radians where it says `_rad`, radians otherwise unless documented.
//! Radiance is W·m⁻²·sr⁻¹·nm⁻¹, always finite and ≥ 0; luminance in cd/m² uses 683 lm/W and
//! `L_v = 683 ∫ L ȳ dλ`.

mod assemble;
pub mod atmosphere;
mod data;
pub mod envmap;
pub mod hosek;
mod json;
pub mod latlong;
pub mod model;
pub mod perez;
pub mod preetham;
mod solar;
pub mod sun;
mod sun_position;
pub mod table;

pub use assemble::{AssembledSky, SkyAssembly, SkyRequest, assemble_sky};
pub use atmosphere::{Atmosphere, PhysicalSky, PhysicalSunSpectrum};
pub use envmap::{EnvMapError, EnvMapErrorKind, EnvMapStats, load_envmap};
pub use hosek::{HosekSunSpectrum, HosekWilkieSky};
pub use latlong::render_latlong;
pub use model::{SkyModel, SkyModelKind, SkyParams, SpectralBasis, twilight_factor};
pub use perez::{PerezInput, PerezSky};
pub use preetham::{PreethamSky, PreethamSunSpectrum};
pub use sun::{
    SUN_ANGULAR_DIAMETER_DEG, Sun, SunSample, SunSpectrum, angles_from_direction,
    azimuth_to_compass_deg, compass_to_azimuth_deg, solar_position, sun_direction_from_angles,
};
pub use table::SkyTable;

use glam::Vec3;

/// True if every embedded data table of `assets/sky/` parsed with the expected shape (always
/// true for a correctly built binary; checked by unit tests). With false, the affected models
/// return zero radiance.
pub fn embedded_data_ok() -> bool {
    data::HOSEK.valid
        && data::PREETHAM.valid
        && data::PEREZ.valid
        && data::DAYLIGHT_BASIS.1
        && atmosphere::atmosphere_data_ok()
}

/// Angle between two unit vectors in radians, `2·asin(|a − b|/2)` (accurate for tiny and
/// near-π angles, unlike `acos(a·b)`); in [0, π].
#[inline]
pub(crate) fn angle_between(a: Vec3, b: Vec3) -> f32 {
    let d = (a - b).length();
    if a.dot(b) >= 0.0 {
        2.0 * (0.5 * d).min(1.0).asin()
    } else {
        std::f32::consts::PI - 2.0 * (0.5 * (a + b).length()).min(1.0).asin()
    }
}
