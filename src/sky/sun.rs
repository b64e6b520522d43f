//! The solar disc as a light source (radiance, uniform-cone sampling, irradiance). The sun
//! position (angles → direction, date/time/place → angles) is `sun_position.rs`, re-exported
//! here.
//!
//! The disc radiance is the one of the sky model that built the sun ([`SunSpectrum`]).
//! Directions below the horizon (w.y < 0) get zero radiance: the ground occludes a setting
//! sun (the sampling pdf still covers the whole disc, so estimators stay unbiased).

use std::f32::consts::TAU;

use glam::{Vec2, Vec3};

use super::atmosphere::PhysicalSunSpectrum;
use super::hosek::HosekSunSpectrum;
use super::preetham::PreethamSunSpectrum;
pub use super::solar::SUN_ANGULAR_DIAMETER_DEG;
pub use super::sun_position::{
    angles_from_direction, azimuth_to_compass_deg, compass_to_azimuth_deg, solar_position,
    sun_direction_from_angles,
};
use crate::math::Frame;
use crate::sampling::{
    MIN_CONE_ONE_MINUS_COS, one_minus_cos, sample_uniform_cone_omc, uniform_cone_pdf_omc,
};
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Relative slack on `sin²γ ≤ sin²r` in the inside-disc test, so that directions produced
/// by the sampler (f32 frame rotation error ≈ 1e-7 absolute on sin γ ≈ 5e-3, i.e. 4e-5
/// relative in sin²γ) are never classified as outside. Enlarges the disc by 5e-5 relative.
const RIM_SLACK: f32 = 1e-4;

/// Spectral radiance of the solar disc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SunSpectrum {
    /// Preetham 1999 attenuated sun (uniform disc, no limb darkening), multiplied by `scale`
    /// (1 for the Preetham sky; the Perez sky rescales it to its direct-normal illuminance).
    Preetham {
        /// Tabulated attenuated radiance.
        spectrum: PreethamSunSpectrum,
        /// Dimensionless multiplier (≥ 0).
        scale: f32,
    },
    /// Hošek–Wilkie 2013 solar radiance with limb darkening (zero outside 320–720 nm).
    HosekWilkie(HosekSunSpectrum),
    /// The physical atmosphere's sun: TOA irradiance × transmittance, with limb darkening.
    Physical(PhysicalSunSpectrum),
}

impl SunSpectrum {
    /// Radiance at `lambda_nm` and disc position `mu` ∈ [0, 1] (1 = centre), ≥ 0.
    #[inline]
    pub fn eval(&self, lambda_nm: f32, mu: f32) -> f32 {
        match self {
            SunSpectrum::Preetham { spectrum, scale } => spectrum.eval(lambda_nm) * scale,
            SunSpectrum::HosekWilkie(s) => s.eval(lambda_nm, mu),
            SunSpectrum::Physical(s) => s.eval(lambda_nm, mu),
        }
    }

    /// `∫₀¹ L(λ, μ) μ dμ`, W·m⁻²·sr⁻¹·nm⁻¹.
    #[inline]
    fn mu_moment(&self, lambda_nm: f32) -> f32 {
        match self {
            SunSpectrum::Preetham { spectrum, scale } => 0.5 * spectrum.eval(lambda_nm) * scale,
            SunSpectrum::HosekWilkie(s) => s.mu_moment(lambda_nm),
            SunSpectrum::Physical(s) => s.mu_moment(lambda_nm),
        }
    }
}

/// The sun: a disc of uniform angular radius around `direction`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    direction: Vec3,
    angular_diameter_rad: f32,
    spectrum: SunSpectrum,
    frame: Frame,
    /// 1 − cos r (r = angular radius), ≥ MIN_CONE_ONE_MINUS_COS.
    omc: f32,
    /// sin² r.
    sin2_r: f32,
}

/// Result of [`Sun::sample`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunSample {
    /// Unit direction towards the sampled point of the disc.
    pub wi: Vec3,
    /// Radiance arriving from `wi`, W·m⁻²·sr⁻¹·nm⁻¹.
    pub radiance: SampledSpectrum,
    /// Solid-angle pdf of `wi`, sr⁻¹ (equal to [`Sun::pdf`]`(wi)`).
    pub pdf: f32,
}

impl Sun {
    /// A sun towards `direction` (+Y up; normalised here; zero/non-finite → zenith) with
    /// apparent `angular_diameter_rad` (radians; valid (0, 0.35] ≈ 20°, clamped; NaN → the
    /// default 0.5358°) and disc radiance `spectrum`.
    pub fn new(direction: Vec3, angular_diameter_rad: f32, spectrum: SunSpectrum) -> Self {
        let direction = direction.try_normalize().unwrap_or(Vec3::Y);
        let d = if angular_diameter_rad.is_nan() {
            SUN_ANGULAR_DIAMETER_DEG.to_radians()
        } else {
            angular_diameter_rad.clamp(1e-5, 0.35)
        };
        let omc = one_minus_cos(0.5 * d).max(MIN_CONE_ONE_MINUS_COS);
        let sin2_r = omc * (2.0 - omc);
        Self {
            direction,
            angular_diameter_rad: d,
            spectrum,
            frame: Frame::from_z(direction),
            omc,
            sin2_r,
        }
    }

    /// Unit direction towards the disc centre (+Y up).
    pub fn direction(&self) -> Vec3 {
        self.direction
    }

    /// Apparent angular diameter, radians.
    pub fn angular_diameter_rad(&self) -> f32 {
        self.angular_diameter_rad
    }

    /// The disc radiance model.
    pub fn spectrum(&self) -> &SunSpectrum {
        &self.spectrum
    }

    /// Solid angle of the disc, sr: `2π(1 − cos r)`.
    pub fn solid_angle(&self) -> f32 {
        TAU * self.omc
    }

    /// False when the whole disc is below the horizon (the sun contributes nothing).
    pub fn is_visible(&self) -> bool {
        // Highest point of the disc: elevation + r; sin(e + r) > 0 ⇔ e > −r.
        let r = 0.5 * self.angular_diameter_rad;
        self.direction.y.clamp(-1.0, 1.0).asin() + r > 0.0
    }

    /// `μ` (cosine of the emission angle on the solar surface) for a direction, or `None`
    /// if `w` is outside the disc. Uses `sin²γ = |w × d|²` (no cancellation for tiny γ).
    #[inline]
    fn disc_mu(&self, w: Vec3) -> Option<f32> {
        if !(w.dot(self.direction) > 0.0) {
            return None;
        }
        let s2 = w.cross(self.direction).length_squared() / w.length_squared().max(1e-30);
        if !(s2 <= self.sin2_r * (1.0 + RIM_SLACK)) {
            return None;
        }
        Some((1.0 - s2 / self.sin2_r).max(0.0).sqrt())
    }

    /// `μ` for a direction inside the disc and above the horizon, else `None`.
    #[inline]
    pub(crate) fn disc_mu_visible(&self, w: Vec3) -> Option<f32> {
        if w.y >= 0.0 { self.disc_mu(w) } else { None }
    }

    /// Radiance towards unit direction `w` (W·m⁻²·sr⁻¹·nm⁻¹, ≥ 0): the disc radiance (with
    /// limb darkening for Hošek–Wilkie) inside the disc, zero outside it and below the horizon.
    pub fn radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        match self.disc_mu_visible(w) {
            Some(mu) => SampledSpectrum::from_fn(|i| self.spectrum.eval(lambda.lambda(i), mu)),
            _ => SampledSpectrum::ZERO,
        }
    }

    /// Sample a direction uniformly in the disc's cone from `u` ∈ [0, 1)² with the
    /// cancellation-free tiny-cone warp; returns the direction, its radiance and its pdf.
    pub fn sample(&self, u: Vec2, lambda: &SampledWavelengths) -> SunSample {
        let local = sample_uniform_cone_omc(u, self.omc);
        let wi = self.frame.from_local(local).normalize_or(self.direction);
        SunSample { wi, radiance: self.radiance(wi, lambda), pdf: self.pdf(wi) }
    }

    /// Solid-angle pdf of [`Self::sample`] at `w`: `1/(2π(1 − cos r))` inside the disc, else 0.
    pub fn pdf(&self, w: Vec3) -> f32 {
        if self.disc_mu(w).is_some() { uniform_cone_pdf_omc(self.omc) } else { 0.0 }
    }

    /// Irradiance on a surface facing the sun, `∫_disc L cos γ dω` (W·m⁻²·nm⁻¹), for the
    /// whole disc (ignoring horizon clipping; zero if [`Self::is_visible`] is false). With
    /// `sin γ = sin r·√(1 − μ²)`: `E = 2π sin²r ∫₀¹ L(μ) μ dμ` (exact for polynomial limb
    /// darkening; `π sin²r L` for a uniform disc).
    pub fn irradiance_normal(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        if !self.is_visible() {
            return SampledSpectrum::ZERO;
        }
        SampledSpectrum::from_fn(|i| TAU * self.sin2_r * self.spectrum.mu_moment(lambda.lambda(i)))
    }
}
