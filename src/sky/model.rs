//! The closed set of analytic sky models ([`SkyModel`]), their common spectral
//! representation ([`SpectralBasis`]), and [`SkyParams`], which builds a model and its
//! [`Sun`].
//!
//! Rules shared by every model (documented once here):
//! - **Ground (directions below the horizon, w.y < 0): radiance 0.** The ground is scene
//!   geometry in brume (e.g. the fogfield ground quad), so a sky-side ground term would count
//!   it twice; Mitsuba 3's `sunsky`, which the lead compares against, is also black below the
//!   horizon. The horizon is therefore a hard edge.
//! - **Sun below the horizon (twilight / night):** the analytic fits are only valid for a sun
//!   at or above the horizon. For a sun elevation e < 0 each model is evaluated for a sun at
//!   the horizon (same azimuth) and multiplied by [`twilight_factor`]`(e)` =
//!   `10^(e/2°)` for −18° < e < 0 and 0 at or below −18° (astronomical night): one decade per
//!   2° of depression, roughly the observed decline of zenith brightness during civil
//!   twilight. This is a continuous, documented falloff, not a twilight model (no Earth
//!   shadow, no colour change).
//!   **Exception: the physical atmosphere** ([`SkyModel::Physical`]) needs no such rule: its
//!   transmittance table puts the planet's shadow on the atmosphere, so a sun below the
//!   horizon gives physically computed twilight (a sky that darkens and reddens, lit from
//!   below the horizon through the upper layers) and, further down, night, without a factor.
//! - Radiance is finite and ≥ 0 for every input (negative model values clamp to 0).

use glam::Vec3;

use super::atmosphere::bands::eval_atmosphere_bands;
use super::atmosphere::{ATMOSPHERE_BANDS, Atmosphere, PhysicalSky};
use super::data::HOSEK_BANDS;
use super::hosek::{HosekSunSpectrum, HosekWilkieSky, eval_bands};
use super::perez::{PerezInput, PerezSky};
use super::preetham::{PreethamSky, PreethamSunSpectrum, eval_daylight};
use super::sun::{
    SUN_ANGULAR_DIAMETER_DEG, Sun, SunSpectrum, angles_from_direction, sun_direction_from_angles,
};
use crate::spectral::{CIE_Y_INTEGRAL, SampledSpectrum, SampledWavelengths, cie, d65};

pub use super::solar::{NIGHT_ELEVATION_DEG, twilight_factor};

/// Maximum number of spectral channels of any [`SpectralBasis`] (the physical sky's 16
/// bands; 64 B per direction, so the sky table's per-lookup interpolation stays cheap).
pub const MAX_BASIS_CHANNELS: usize = ATMOSPHERE_BANDS;

/// How a model's radiance depends on wavelength: `L(ω, λ) = max(0, Σ_c w_c(ω)·B_c(λ))`, so a
/// direction is fully described by a few weights `w_c` (used by [`super::SkyTable`] and
/// [`super::render_latlong`], which are then exact in λ).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpectralBasis {
    /// CIE daylight basis S0, S1, S2 (Preetham); 3 channels; weights in
    /// W·m⁻²·sr⁻¹·nm⁻¹ per unit basis value.
    Daylight,
    /// CIE D65 normalised to Y = 1 (Perez); 1 channel; the weight is W·m⁻²·sr⁻¹·nm⁻¹.
    D65,
    /// 11 Hošek–Wilkie bands (320…720 nm) with hat functions (linear interpolation), zero
    /// outside [320, 720] nm; weights are the band radiances, W·m⁻²·sr⁻¹·nm⁻¹.
    HosekBands,
    /// Linear Rec. 709 RGB through the linear illuminant basis of
    /// [`crate::spectral::rgb_basis`] (environment maps); 3 channels; weights are linear RGB
    /// radiance in film units (RGB (1, 1, 1) has film luminance 1).
    LinearRgb,
    /// 16 physical-atmosphere bands (360…830 nm, 31.3 nm apart) with hat functions (linear
    /// interpolation); weights are the band radiances, W·m⁻²·sr⁻¹·nm⁻¹.
    AtmosphereBands,
}

impl SpectralBasis {
    /// Number of channels (weights) used.
    pub fn channels(&self) -> usize {
        match self {
            SpectralBasis::Daylight => 3,
            SpectralBasis::D65 => 1,
            SpectralBasis::HosekBands => HOSEK_BANDS,
            SpectralBasis::LinearRgb => 3,
            SpectralBasis::AtmosphereBands => ATMOSPHERE_BANDS,
        }
    }

    /// `max(0, Σ_c w_c B_c(λ))` at `lambda_nm` (W·m⁻²·sr⁻¹·nm⁻¹). Allocation-free.
    #[inline]
    pub fn eval(&self, w: &[f32; MAX_BASIS_CHANNELS], lambda_nm: f32) -> f32 {
        let v = match self {
            SpectralBasis::Daylight => eval_daylight([w[0], w[1], w[2]], lambda_nm),
            SpectralBasis::D65 => w[0] * d65(lambda_nm),
            SpectralBasis::HosekBands => eval_bands(w, lambda_nm),
            SpectralBasis::LinearRgb => {
                crate::spectral::rgb_basis::eval_rgb_illuminant([w[0], w[1], w[2]], lambda_nm)
            }
            SpectralBasis::AtmosphereBands => eval_atmosphere_bands(w, lambda_nm),
        };
        if v > 0.0 { v } else { 0.0 }
    }

    /// CIE XYZ (film convention, `∫ B_c cmf dλ / ∫ȳ dλ`, 1 nm sums over 360–830 nm) of each
    /// basis function; channels beyond [`Self::channels`] are zero. Not for per-sample use.
    pub fn channel_xyz(&self) -> [Vec3; MAX_BASIS_CHANNELS] {
        std::array::from_fn(|c| {
            if c >= self.channels() {
                return Vec3::ZERO;
            }
            let mut w = [0.0f32; MAX_BASIS_CHANNELS];
            w[c] = 1.0;
            // Linear (unclamped) basis function c.
            match self {
                SpectralBasis::Daylight => {
                    cie::integrate_xyz_1nm(|l| super::data::daylight_basis(l)[c])
                }
                SpectralBasis::D65 => cie::integrate_xyz_1nm(d65),
                SpectralBasis::HosekBands => cie::integrate_xyz_1nm(|l| eval_bands(&w, l)),
                SpectralBasis::LinearRgb => crate::spectral::rgb_basis::rgb_illuminant_basis_xyz(c),
                SpectralBasis::AtmosphereBands => {
                    cie::integrate_xyz_1nm(|l| eval_atmosphere_bands(&w, l))
                }
            }
        })
    }
}

/// An analytic daylight sky (without the sun disc). Closed set; dispatch by `match`.
///
/// The Hošek–Wilkie variant is the largest (≈ 0.5 KiB of per-band parameters); it is kept
/// inline rather than boxed because a scene holds one sky and evaluation reads it per ray.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum SkyModel {
    /// Preetham, Shirley & Smits 1999.
    Preetham(PreethamSky),
    /// Perez, Seals & Michalsky 1993 all-weather model (luminance) with a D65 spectrum.
    Perez(PerezSky),
    /// Hošek & Wilkie 2012 spectral model.
    HosekWilkie(HosekWilkieSky),
    /// The physical atmosphere (Rayleigh + Mie + ozone over a spherical planet), Hillaire
    /// 2020 tables; see [`super::atmosphere`].
    Physical(PhysicalSky),
}

impl SkyModel {
    /// Sky radiance (W·m⁻²·sr⁻¹·nm⁻¹, finite, ≥ 0) towards unit direction `w` (+Y up) at
    /// `lambda`, without the sun disc; 0 below the horizon. Allocation-free.
    #[inline]
    pub fn radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let r = match self {
            SkyModel::Preetham(s) => s.radiance(w, lambda),
            SkyModel::Perez(s) => s.radiance(w, lambda),
            SkyModel::HosekWilkie(s) => s.radiance(w, lambda),
            SkyModel::Physical(s) => s.radiance(w, lambda),
        };
        r.map(|v| if v.is_finite() && v > 0.0 { v } else { 0.0 })
    }

    /// Unit direction towards the sun the model was built for.
    pub fn sun_direction(&self) -> Vec3 {
        match self {
            SkyModel::Preetham(s) => s.sun_direction(),
            SkyModel::Perez(s) => s.sun_direction(),
            SkyModel::HosekWilkie(s) => s.sun_direction(),
            SkyModel::Physical(s) => s.sun_direction(),
        }
    }

    /// True if any input parameter was outside the model's valid range and was clamped (the
    /// caller should print a warning).
    pub fn clamped(&self) -> bool {
        match self {
            SkyModel::Preetham(s) => s.clamped,
            SkyModel::Perez(s) => s.clamped,
            SkyModel::HosekWilkie(s) => s.clamped,
            SkyModel::Physical(s) => s.clamped,
        }
    }

    /// Short model name for logs: "preetham", "perez", "hosek-wilkie" or "physical".
    pub fn name(&self) -> &'static str {
        match self {
            SkyModel::Preetham(_) => "preetham",
            SkyModel::Perez(_) => "perez",
            SkyModel::HosekWilkie(_) => "hosek-wilkie",
            SkyModel::Physical(_) => "physical",
        }
    }

    /// The model's spectral basis.
    pub fn basis(&self) -> SpectralBasis {
        match self {
            SkyModel::Preetham(_) => SpectralBasis::Daylight,
            SkyModel::Perez(_) => SpectralBasis::D65,
            SkyModel::HosekWilkie(_) => SpectralBasis::HosekBands,
            SkyModel::Physical(_) => SpectralBasis::AtmosphereBands,
        }
    }

    /// Basis weights towards `w` (unused channels 0): `radiance(w, λ) = basis().eval(weights, λ)`.
    #[inline]
    pub fn basis_weights(&self, w: Vec3) -> [f32; MAX_BASIS_CHANNELS] {
        let mut out = [0.0f32; MAX_BASIS_CHANNELS];
        match self {
            SkyModel::Preetham(s) => out[..3].copy_from_slice(&s.basis_weights(w)),
            SkyModel::Perez(s) => out[0] = s.d65_weight(w),
            SkyModel::HosekWilkie(s) => out[..HOSEK_BANDS].copy_from_slice(&s.band_radiance(w)),
            SkyModel::Physical(s) => out = s.band_radiance(w),
        }
        out.map(|v| if v.is_finite() { v } else { 0.0 })
    }
}

/// Which analytic model [`SkyParams::build`] creates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SkyModelKind {
    /// Preetham 1999 (uses `turbidity`; ignores `ground_albedo`).
    Preetham,
    /// Perez 1993 from ε/Δ or irradiances (uses `day_of_year`; `turbidity` only shapes the
    /// sun's spectrum, which is rescaled to the Perez direct-normal illuminance).
    Perez(PerezInput),
    /// Hošek–Wilkie 2012/2013 (uses `turbidity` and `ground_albedo`).
    HosekWilkie,
    /// The physical atmosphere (uses `ground_albedo`; ignores `turbidity`): Bruneton's Earth
    /// ([`Atmosphere::earth`]) when `turbidity` here is `None`, else its aerosols from this
    /// turbidity ([`Atmosphere::with_turbidity`]).
    Physical {
        /// Aerosol turbidity, [1, 10] (clamped); `None` = Bruneton's aerosols.
        turbidity: Option<f32>,
    },
}

/// Everything needed to build a sky and its sun.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyParams {
    /// The model.
    pub model: SkyModelKind,
    /// Atmospheric turbidity (dimensionless): Hošek–Wilkie [1, 10], Preetham [1.7, 10];
    /// clamped with the model's `clamped` flag set.
    pub turbidity: f32,
    /// Ground albedo [0, 1] (Hošek–Wilkie only; clamped).
    pub ground_albedo: f32,
    /// Sun elevation above the horizon, degrees (any value; below 0 is twilight/night).
    pub sun_elevation_deg: f32,
    /// Sun azimuth, degrees from +X towards +Z (compass: use `compass_to_azimuth_deg`).
    pub sun_azimuth_deg: f32,
    /// Apparent sun diameter, degrees (valid (0, 20], clamped; default 0.5358).
    pub sun_angular_diameter_deg: f32,
    /// Day of year 1..=366 (Perez: extraterrestrial irradiance).
    pub day_of_year: u32,
}

impl Default for SkyParams {
    /// Hošek–Wilkie, T = 3, albedo 0.3, sun at 20° elevation, azimuth 0, 0.5358° disc, day
    /// 172 (the fogfield reference scene's sky).
    fn default() -> Self {
        Self {
            model: SkyModelKind::HosekWilkie,
            turbidity: 3.0,
            ground_albedo: 0.3,
            sun_elevation_deg: 20.0,
            sun_azimuth_deg: 0.0,
            sun_angular_diameter_deg: SUN_ANGULAR_DIAMETER_DEG,
            day_of_year: 172,
        }
    }
}

impl SkyParams {
    /// Set the sun from a direction (+Y up; normalised; zero/non-finite → zenith).
    pub fn with_sun_direction(mut self, direction: Vec3) -> Self {
        let (e, a) = angles_from_direction(direction);
        self.sun_elevation_deg = e;
        self.sun_azimuth_deg = a;
        self
    }

    /// Unit direction towards the sun.
    pub fn sun_direction(&self) -> Vec3 {
        sun_direction_from_angles(self.sun_elevation_deg, self.sun_azimuth_deg)
    }

    /// Build the sky model and its sun. Never panics; out-of-range values are clamped (see the
    /// model's `clamped()`).
    pub fn build(&self) -> (SkyModel, Sun) {
        let dir = self.sun_direction();
        let elevation = dir.y.clamp(-1.0, 1.0).asin();
        let diameter = self.sun_angular_diameter_deg.to_radians();
        match self.model {
            SkyModelKind::Preetham => {
                let sky = PreethamSky::new(self.turbidity, dir);
                let spectrum = PreethamSunSpectrum::new(sky.turbidity(), elevation);
                let sun = Sun::new(dir, diameter, SunSpectrum::Preetham { spectrum, scale: 1.0 });
                (SkyModel::Preetham(sky), sun)
            }
            SkyModelKind::HosekWilkie => {
                let sky = HosekWilkieSky::new(self.turbidity, self.ground_albedo, dir);
                let spectrum = HosekSunSpectrum::new(sky.turbidity(), elevation);
                (
                    SkyModel::HosekWilkie(sky),
                    Sun::new(dir, diameter, SunSpectrum::HosekWilkie(spectrum)),
                )
            }
            SkyModelKind::Physical { turbidity } => {
                let mut atm = Atmosphere::earth().with_ground_albedo(self.ground_albedo);
                if let Some(t) = turbidity {
                    atm = atm.with_turbidity(t);
                }
                let sky = PhysicalSky::new(&atm, dir);
                let spectrum = sky.sun_spectrum(diameter);
                (SkyModel::Physical(sky), Sun::new(dir, diameter, SunSpectrum::Physical(spectrum)))
            }
            SkyModelKind::Perez(input) => {
                let sky = PerezSky::new(input, dir, self.day_of_year);
                let spectrum = PreethamSunSpectrum::new(self.turbidity, elevation);
                let unit = Sun::new(dir, diameter, SunSpectrum::Preetham { spectrum, scale: 1.0 });
                // Scale so that 683·∫E_sun ȳ dλ (1 nm sums) equals the direct normal
                // illuminance of the Perez sky; the disc is uniform: E = π sin²r·L.
                let y =
                    cie::integrate_xyz_1nm(|l| spectrum.eval(l)).y as f64 * CIE_Y_INTEGRAL as f64;
                let r = 0.5 * unit.angular_diameter_rad() as f64;
                let e_unit = 683.0 * std::f64::consts::PI * r.sin().powi(2) * y;
                let target = sky.direct_normal_illuminance_lux() as f64;
                let scale = if e_unit > 0.0 { (target / e_unit) as f32 } else { 0.0 };
                let scale = if scale.is_finite() { scale.max(0.0) } else { 0.0 };
                let sun = Sun::new(dir, diameter, SunSpectrum::Preetham { spectrum, scale });
                (SkyModel::Perez(sky), sun)
            }
        }
    }
}
