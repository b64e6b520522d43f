//! Spectral rendering core: wavelength sampling, CIE colorimetry, the D65 illuminant and
//! RGB → spectrum upsampling. No ECS types; everything per-sample is allocation-free.
//!
//! What lives where:
//! - `sampled.rs`: [`SampledSpectrum`], one value per carried wavelength.
//! - `wavelengths.rs`: [`SampledWavelengths`] (hero wavelength + 3 stratified rotations,
//!   Wilkie et al. 2014) with the cosh⁻² "visible" importance pdf and its exact inverse CDF.
//! - [`cie`]: CIE 1931 2° colour-matching functions and the spectral → XYZ estimator
//!   [`spectrum_to_xyz`].
//! - `illuminant.rs`: CIE D65 on 360–830 nm, normalised to luminance Y = 1 ([`d65`]).
//! - [`color`]: linear sRGB / Rec. 709 ↔ XYZ matrices (IEC 61966-2-1) and luminance.
//! - `rgb.rs`: Jakob & Hanika 2019 sigmoid-polynomial spectra for RGB albedo, unbounded RGB
//!   and RGB illuminants, looked up in a coefficient table that `build.rs` generates with our
//!   own optimiser ([`rgb2spec_opt`]).
//! - [`rgb_basis`]: a linear RGB illuminant basis (three smooth non-negative spectra that
//!   reproduce linear Rec. 709 exactly on the film), for RGB environment maps.
//! - [`tables`]: the embedded CSV data (std-only, shared with `build.rs`).
//!
//! Units: wavelengths in nm; radiance in W·m⁻²·sr⁻¹·nm⁻¹. The XYZ convention (same as
//! Mitsuba 3) is `XYZ = ∫ L(λ)·{x̄, ȳ, z̄}(λ) dλ / ∫ ȳ dλ`, so a spectrally constant radiance
//! of 1 has Y = 1.

pub mod cie;
pub mod color;
mod illuminant;
mod rgb;
pub mod rgb2spec_opt;
pub mod rgb_basis;
mod sampled;
pub mod tables;
mod wavelengths;

pub use cie::{integrate_xyz_1nm, spectrum_to_xyz};
pub use color::{linear_srgb_to_xyz, luminance, xyz_to_linear_srgb};
pub use illuminant::d65;
pub use rgb::{RgbAlbedoSpectrum, RgbIlluminantSpectrum, RgbUnboundedSpectrum};
pub use sampled::{N_WAVELENGTHS, SampledSpectrum};
pub use wavelengths::{
    SampledWavelengths, invert_visible_wavelength, sample_visible_wavelength,
    uniform_wavelength_pdf, visible_wavelength_pdf,
};

/// Shortest wavelength carried by paths, in nm (start of the CIE 1931 table).
pub const LAMBDA_MIN: f32 = 360.0;
/// Longest wavelength carried by paths, in nm (end of the CIE 1931 table).
pub const LAMBDA_MAX: f32 = 830.0;
/// ∫ ȳ(λ) dλ over [360, 830] nm from the 1 nm CIE 1931 table (rectangle rule), in nm.
/// Same value as pbrt-v4's `CIE_Y_integral`; checked against the embedded table by
/// `cie::tests::y_sum_matches_cie_y_integral`.
pub const CIE_Y_INTEGRAL: f32 = 106.856895;
