//! [`PhysicalSky`]: the physical atmosphere's sky radiance per direction for one sun, the
//! fast solution (Hillaire 2020 §5.3: ray-marched single scattering with the Rayleigh and
//! Cornette–Shanks phase functions and the sun's transmittance from the [`TransmittanceLut`],
//! plus `σ_s·Ψ_ms` from the [`MultipleScatteringLut`] for all higher orders), and
//! [`PhysicalSunSpectrum`], the solar disc seen through the same atmosphere.
//!
//! Spectral representation: the radiance is computed at [`ATMOSPHERE_BANDS`] = 16 band
//! wavelengths spaced evenly over 360–830 nm (31.3 nm apart) and reconstructed between them
//! by hat functions (linear interpolation), `SpectralBasis::AtmosphereBands`. That is what
//! the sky table stores. [`PhysicalSky::radiance`] instead marches at the exact wavelengths
//! asked for (Ψ_ms interpolated between bands), which measures the band error.
//!
//! The march: `t = t_end·x²` with 64 midpoint steps in x (small steps near the observer,
//! where the dense low layers are), each step integrated with
//! `(1 − e^{−σ_t Δt})/σ_t` so optically thick steps near the horizon conserve energy.
//! Convergence (64 vs 256 steps) is checked by a unit test.
//!
//! Rules (see `sky::model`): below the horizon (w.y < 0) the radiance is 0; a sun below the
//! horizon needs no special case — the transmittance table puts the planet's shadow on the
//! atmosphere, so twilight and night come out of the physics.

use std::f64::consts::PI;
use std::sync::Arc;

use glam::{DVec3, Vec3};

use super::bands::band_position;
pub use super::bands::{ATMOSPHERE_BAND_NM, ATMOSPHERE_BANDS};
use super::lut::{MultipleScatteringLut, TransmittanceLut, quadratic_steps, step_integral};
use super::spectra::{FIRST_NM, NODES, STEP_NM, solar_irradiance};
use super::{Atmosphere, Coefficients};
use crate::media::{draine, rayleigh};
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Ray-march steps per view direction.
pub const VIEW_STEPS: usize = 64;

/// The physical sky for one sun direction (see the module docs). Cheap to clone (the tables
/// are shared).
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalSky {
    atm: Atmosphere,
    sun: DVec3,
    bands: [Coefficients; ATMOSPHERE_BANDS],
    band_solar: [f64; ATMOSPHERE_BANDS],
    tlut: Arc<TransmittanceLut>,
    mslut: Arc<MultipleScatteringLut>,
    /// True if the atmosphere had to be sanitised (a parameter was out of range).
    pub clamped: bool,
}

impl PhysicalSky {
    /// Build the tables for `atm` (out-of-range parameters are clamped, see `clamped`) and a
    /// sun towards `sun_direction` (+Y up; normalised; zero/non-finite → zenith).
    pub fn new(atm: &Atmosphere, sun_direction: Vec3) -> Self {
        let clean = atm.sanitized();
        let clamped = clean != *atm;
        let bands = ATMOSPHERE_BAND_NM.map(|l| clean.coefficients(l as f64));
        let band_solar = ATMOSPHERE_BAND_NM.map(|l| solar_irradiance(l as f64));
        let tlut = TransmittanceLut::new(&clean);
        let mslut = MultipleScatteringLut::new(&clean, &tlut, &bands);
        Self {
            atm: clean,
            sun: sun_direction.try_normalize().unwrap_or(Vec3::Y).as_dvec3(),
            bands,
            band_solar,
            tlut: Arc::new(tlut),
            mslut: Arc::new(mslut),
            clamped,
        }
    }

    /// The same tables with another sun (no rebuild: the tables do not depend on the sun).
    pub fn with_sun(&self, sun_direction: Vec3) -> Self {
        Self { sun: sun_direction.try_normalize().unwrap_or(Vec3::Y).as_dvec3(), ..self.clone() }
    }

    /// The (sanitised) atmosphere.
    pub fn atmosphere(&self) -> &Atmosphere {
        &self.atm
    }

    /// Unit direction towards the sun.
    pub fn sun_direction(&self) -> Vec3 {
        self.sun.as_vec3()
    }

    /// Radiance at the band wavelengths towards unit `w`, W·m⁻²·sr⁻¹·nm⁻¹ (0 below the
    /// horizon).
    pub fn band_radiance(&self, w: Vec3) -> [f32; ATMOSPHERE_BANDS] {
        let ms: [(usize, usize, f32); ATMOSPHERE_BANDS] = std::array::from_fn(|b| (b, b, 0.0));
        self.march(w, &self.bands, &self.band_solar, &ms, VIEW_STEPS, true).map(|v| v as f32)
    }

    /// Like [`Self::band_radiance`] but single scattering only (no Ψ_ms term; the sun-lit
    /// ground seen directly is kept): what the multiple-scattering table adds is the
    /// difference.
    pub fn band_radiance_single_scattering(&self, w: Vec3) -> [f32; ATMOSPHERE_BANDS] {
        let ms: [(usize, usize, f32); ATMOSPHERE_BANDS] = std::array::from_fn(|b| (b, b, 0.0));
        self.march(w, &self.bands, &self.band_solar, &ms, VIEW_STEPS, false).map(|v| v as f32)
    }

    /// Radiance towards unit `w` at the exact wavelengths of `lambda` (not through the band
    /// basis), W·m⁻²·sr⁻¹·nm⁻¹; 0 below the horizon. One full march per call (for tests).
    pub fn radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let n = crate::spectral::N_WAVELENGTHS;
        let coef: [Coefficients; 4] =
            std::array::from_fn(|i| self.atm.coefficients(lambda.lambda(i.min(n - 1)) as f64));
        let solar = std::array::from_fn(|i| solar_irradiance(lambda.lambda(i) as f64));
        let ms = std::array::from_fn(|i| band_position(lambda.lambda(i)));
        let v = self.march(w, &coef, &solar, &ms, VIEW_STEPS, true);
        SampledSpectrum::from_fn(|i| v[i] as f32)
    }

    /// Radiance at explicit wavelengths with `steps` march steps (for convergence tests).
    pub fn radiance_at<const N: usize>(
        &self,
        w: Vec3,
        lambda_nm: [f32; N],
        steps: usize,
    ) -> [f64; N] {
        let coef = lambda_nm.map(|l| self.atm.coefficients(l as f64));
        let solar = lambda_nm.map(|l| solar_irradiance(l as f64));
        let ms = lambda_nm.map(band_position);
        self.march(w, &coef, &solar, &ms, steps, true)
    }

    /// Hillaire 2020 §5.3 sky-view integration from the observer along `w`.
    fn march<const N: usize>(
        &self,
        w: Vec3,
        coef: &[Coefficients; N],
        solar: &[f64; N],
        ms: &[(usize, usize, f32); N],
        steps: usize,
        with_ms: bool,
    ) -> [f64; N] {
        let mut out = [0.0f64; N];
        let Some(w) = w.try_normalize() else { return out };
        if w.y.is_nan() || w.y < 0.0 {
            return out;
        }
        let w = w.as_dvec3();
        let atm = &self.atm;
        let p = atm.observer();
        let ground = atm.distance_to_ground(p, w);
        let t_end = ground.unwrap_or_else(|| atm.distance_to_top(p, w));
        let cos = w.dot(self.sun) as f32;
        let (pr, pm) = (rayleigh(cos) as f64, draine(cos, atm.mie_g, 1.0) as f64);
        let mut tv = [1.0f64; N];
        for (dt, y) in quadratic_steps(p, w, t_end, steps.max(1)) {
            let r = y.length();
            let h = r - atm.bottom_radius_m;
            let dens = atm.densities(h);
            let mu_s = y.dot(self.sun) / r;
            let sun_cols = self.tlut.columns(r, mu_s);
            let psi = self.mslut.lookup(h, mu_s);
            for i in 0..N {
                let (sr, sm, st) = coef[i].at(dens);
                let (integ, tr) = step_integral(st, dt);
                let t_sun = sun_cols.map_or(0.0, |c| (-coef[i].optical_depth(c)).exp());
                let (b0, b1, f) = ms[i];
                let psi_i = if with_ms { (psi[b0] * (1.0 - f) + psi[b1] * f) as f64 } else { 0.0 };
                let s = t_sun * (sr * pr + sm * pm) + (sr + sm) * psi_i;
                out[i] += tv[i] * s * integ;
                tv[i] *= tr;
            }
        }
        if let Some(tg) = ground {
            let g = p + w * tg;
            let mu_g = g.normalize().dot(self.sun);
            if mu_g > 0.0 {
                let cols = self.tlut.columns(atm.bottom_radius_m, mu_g);
                for i in 0..N {
                    let t_sun = cols.map_or(0.0, |c| (-coef[i].optical_depth(c)).exp());
                    out[i] += tv[i] * atm.ground_albedo / PI * mu_g * t_sun;
                }
            }
        }
        std::array::from_fn(|i| {
            let v = out[i] * solar[i];
            if v.is_finite() && v > 0.0 { v } else { 0.0 }
        })
    }

    /// The sun disc seen through this atmosphere from the observer, for a disc of
    /// `angular_diameter_rad` (see [`PhysicalSunSpectrum`]).
    pub fn sun_spectrum(&self, angular_diameter_rad: f32) -> PhysicalSunSpectrum {
        PhysicalSunSpectrum::new(&self.atm, self.sun.as_vec3(), angular_diameter_rad)
    }
}

/// Solar-disc radiance of the physical sky: the TOA solar irradiance E(λ) (10 nm nodes)
/// times the atmosphere's transmittance T(λ) from the observer towards the disc centre, with
/// the Hošek & Wilkie 2013 limb-darkening polynomials (per band, linear in λ between 320 and
/// 720 nm, the 720 nm law beyond), normalised so that the disc's irradiance is exactly E·T:
/// `L(λ, μ) = E T · ld(λ, μ) / (2π sin²r ∫₀¹ ld μ dμ)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicalSunSpectrum {
    /// E·T at 360, 370, …, 830 nm, W·m⁻²·nm⁻¹.
    pub attenuated_irradiance: [f32; NODES],
    /// `1/(2π sin²r)`, sr⁻¹.
    inv_disc: f32,
}

impl PhysicalSunSpectrum {
    /// The attenuated sun of `atm` (sanitised here) towards `sun_direction` for a disc of
    /// `angular_diameter_rad` (clamped as [`super::super::Sun::new`] does).
    pub fn new(atm: &Atmosphere, sun_direction: Vec3, angular_diameter_rad: f32) -> Self {
        let atm = atm.sanitized();
        let d = sun_direction.try_normalize().unwrap_or(Vec3::Y).as_dvec3();
        let p = atm.observer();
        let attenuated_irradiance = std::array::from_fn(|k| {
            let l = FIRST_NM + STEP_NM * k as f64;
            (solar_irradiance(l) * atm.transmittance_to_top(p, d, l, 400)) as f32
        });
        let dia = if angular_diameter_rad.is_nan() {
            crate::sky::solar::SUN_ANGULAR_DIAMETER_DEG.to_radians()
        } else {
            angular_diameter_rad.clamp(1e-5, 0.35)
        };
        let s = (0.5 * dia as f64).sin();
        Self { attenuated_irradiance, inv_disc: (1.0 / (2.0 * PI * s * s)) as f32 }
    }

    /// E·T at `lambda_nm`, W·m⁻²·nm⁻¹ (the disc's normal irradiance).
    #[inline]
    pub fn irradiance(&self, lambda_nm: f32) -> f32 {
        let x = ((lambda_nm as f64 - FIRST_NM) / STEP_NM).clamp(0.0, (NODES - 1) as f64);
        let x = if x.is_nan() { 0.0 } else { x };
        let i = (x as usize).min(NODES - 2);
        let f = (x - i as f64) as f32;
        let a = &self.attenuated_irradiance;
        (a[i] + (a[i + 1] - a[i]) * f).max(0.0)
    }

    /// Limb-darkening polynomial at `lambda_nm` (Hošek–Wilkie bands, interpolated).
    #[inline]
    fn limb(lambda_nm: f32) -> [f32; 6] {
        let limb = &crate::sky::data::HOSEK.limb;
        let nm = &crate::sky::data::HOSEK_BAND_NM;
        let l = lambda_nm.clamp(nm[0], nm[nm.len() - 1]);
        let x = ((l - nm[0]) / (nm[1] - nm[0])).clamp(0.0, (nm.len() - 1) as f32);
        let i = (x as usize).min(nm.len() - 2);
        let f = (x - i as f32) as f64;
        std::array::from_fn(|k| (limb[i][k] * (1.0 - f) + limb[i + 1][k] * f) as f32)
    }

    /// Radiance at `lambda_nm` and disc position `mu` ∈ [0, 1] (1 = centre), ≥ 0.
    #[inline]
    pub fn eval(&self, lambda_nm: f32, mu: f32) -> f32 {
        let c = Self::limb(lambda_nm);
        let mu = mu.clamp(0.0, 1.0);
        let ld = c.iter().rev().fold(0.0f32, |acc, &k| acc * mu + k).max(0.0);
        let m: f32 = c.iter().enumerate().map(|(i, &k)| k / (i as f32 + 2.0)).sum();
        if m > 0.0 { self.irradiance(lambda_nm) * self.inv_disc * ld / m } else { 0.0 }
    }

    /// `∫₀¹ L(λ, μ) μ dμ = E·T/(2π sin²r)` at `lambda_nm`.
    #[inline]
    pub fn mu_moment(&self, lambda_nm: f32) -> f32 {
        self.irradiance(lambda_nm) * self.inv_disc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_march_has_converged() {
        // 64 steps vs 256 at the zenith, 45° and the horizon, for a high and a setting sun:
        // the step count's own error must be far below the table tolerances used in
        // tests/sky_physical.rs (there 3 %): 0.5 % here.
        let sky0 = PhysicalSky::new(&Atmosphere::earth(), Vec3::new(0.0, 1.0, 1.0));
        for sun_e in [45f32, 4.0] {
            let e = sun_e.to_radians();
            let sky = sky0.with_sun(Vec3::new(e.cos(), e.sin(), 0.0));
            for w in [Vec3::Y, Vec3::new(0.0, 1.0, 1.0).normalize(), Vec3::new(-1.0, 0.01, 0.3)] {
                let a = sky.radiance_at(w, [400.0, 550.0, 700.0], VIEW_STEPS);
                let b = sky.radiance_at(w, [400.0, 550.0, 700.0], 256);
                for k in 0..3 {
                    assert!((a[k] / b[k] - 1.0).abs() < 5e-3, "sun {sun_e}° {w}: {a:?} vs {b:?}");
                }
            }
        }
    }

    #[test]
    fn sun_disc_irradiance_is_the_attenuated_toa_irradiance() {
        let atm = Atmosphere::earth();
        let s = PhysicalSunSpectrum::new(&atm, Vec3::Y, 0.5358f32.to_radians());
        // Zenith sun at 550 nm: T = exp(−(τ_R + τ_M + τ_O)), the vertical columns in closed
        // form (see mod.rs), 1e-4 (f32 storage).
        let c = atm.coefficients(550.0);
        let z = 60_000.0f64;
        let tau = c.rayleigh_s_per_m * 8000.0 * (1.0 - (-z / 8000.0f64).exp())
            + c.mie_t_per_m * 1200.0 * (1.0 - (-z / 1200.0f64).exp())
            + c.ozone_a_per_m * 15_000.0;
        let want = solar_irradiance(550.0) * (-tau).exp();
        assert!((s.irradiance(550.0) as f64 / want - 1.0).abs() < 1e-4, "{}", s.irradiance(550.0));
        // ∫ L μ dμ by a 2000-point midpoint rule equals the stored moment: 1e-3 (limb curve).
        let m: f32 = (0..2000)
            .map(|i| (i as f32 + 0.5) / 2000.0)
            .map(|mu| s.eval(550.0, mu) * mu / 2000.0)
            .sum();
        assert!((m / s.mu_moment(550.0) - 1.0).abs() < 1e-3, "{m}");
        let below = PhysicalSunSpectrum::new(&atm, Vec3::new(1.0, -0.1, 0.0), 0.01);
        assert_eq!(below.irradiance(550.0), 0.0, "a set sun is behind the planet");
    }
}
