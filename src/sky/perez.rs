//! Perez, Seals & Michalsky 1993, "All-weather model for sky luminance distribution —
//! preliminary configuration and validation" (Solar Energy 50(3):235–245, erratum 51(5):423),
//! driven like Radiance's `gendaylit` by sky clearness ε and brightness Δ or by measured
//! direct-normal and diffuse-horizontal irradiance.
//!
//! Equations:
//! - relative luminance (1993 eq. 1): `lv(ζ, γ) = (1 + a·e^{b/cos ζ})·(1 + c·e^{dγ} + e·cos²γ)`;
//! - coefficients (1993 eq. 2, Table 1): `p = p1 + p2·Z + Δ·(p3 + p4·Z)` per ε-bin, except in
//!   bin 1 `c = exp((Δ(c1 + c2Z))^{c3}) − c4` and `d = −exp(Δ(d1 + d2Z)) + d3 + Δ·d4`;
//! - clearness and brightness (Perez et al. 1990, eqs. 1–2):
//!   `ε = ((Dh + In)/Dh + κZ³)/(1 + κZ³)`, κ = 1.041, Z in radians, `Δ = Dh·m/I0`;
//!   conversely `Dh = Δ·I0/m` and `In = (ε − 1)(1 + κZ³)·Dh`;
//! - `I0 = 1367 W/m² × E0(day)` with Spencer's (1971) eccentricity correction, and the
//!   Kasten & Young (1989) air mass `m = 1/(cos Z + 0.50572·(96.07995° − Z)^−1.6364)`;
//! - luminous efficacies (Perez et al. 1990, Table 4): diffuse
//!   `K = a + bW + c·cos Z + d·ln Δ`, direct `K = max(0, a + bW + c·e^{5.73Z − 5} + dΔ)` lm/W,
//!   with precipitable water W = 2 cm ([`PEREZ_PRECIPITABLE_WATER_CM`], Radiance's default);
//! - normalisation: `L(ω) = s·lv(ω)` with `s` chosen so that `∫_{H²} L cos ζ dω` equals the
//!   diffuse horizontal illuminance `Dh·K_d` (lux), integrated at construction by a 128 × 256
//!   midpoint rule in (ζ, φ) (Radiance uses 145 patches; the finer grid resolves the
//!   circumsolar peak to better than 0.1 %).
//!
//! Colour: the Perez model gives luminance only. The spectrum is CIE D65 (CCT ≈ 6504 K,
//! [`crate::spectral::d65`]) scaled to the luminance: `L(λ) = L_v·D65(λ)/(683·∫ȳ dλ)`.
//!
//! Validity and the rules applied here (flag [`PerezSky::clamped`]): ε clamped to [1, 12], Δ
//! to [0.01, 0.6]; as in Radiance, Δ ≥ 0.2 is used for the coefficients when 1.065 < ε < 2.8;
//! the solar zenith used by the coefficients and the air mass is capped at 87° (Radiance);
//! negative or zero irradiances give a black sky; lv is clamped to ≥ 0; for a sun below the
//! horizon the sky is multiplied by [`super::twilight_factor`]; below the horizon the
//! radiance is 0.

use std::f64::consts::PI;

use glam::Vec3;

use super::data::PEREZ;
use super::solar::twilight_factor;
use crate::spectral::{CIE_Y_INTEGRAL, SampledSpectrum, SampledWavelengths, d65};

/// Solar constant used for I0, W/m² (Perez et al. 1990, as in Radiance `gendaylit`).
pub const SOLAR_CONSTANT_W_M2: f64 = 1367.0;
/// Precipitable water used by the luminous-efficacy models, cm (Radiance's default).
pub const PEREZ_PRECIPITABLE_WATER_CM: f64 = 2.0;
/// Largest solar zenith angle used by the coefficient formulas, degrees (Radiance cap).
pub const PEREZ_MAX_SUN_ZENITH_DEG: f64 = 87.0;
/// κ of the sky-clearness definition (Perez et al. 1990), for Z in radians.
const KAPPA: f64 = 1.041;

/// How the Perez sky is specified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PerezInput {
    /// Sky clearness ε (valid [1, 12]) and brightness Δ (valid [0.01, 0.6]), dimensionless.
    ClearnessBrightness {
        /// Sky clearness ε.
        epsilon: f32,
        /// Sky brightness Δ.
        delta: f32,
    },
    /// Measured irradiances in W/m² (≥ 0): direct normal `In` and diffuse horizontal `Dh`.
    Irradiance {
        /// Direct normal irradiance, W/m².
        direct_normal_w_m2: f32,
        /// Diffuse horizontal irradiance, W/m².
        diffuse_horizontal_w_m2: f32,
    },
}

/// Spencer (1971) eccentricity correction factor `(r0/r)²` for day of year 1..=366
/// (clamped), dimensionless (0.967–1.035).
pub fn eccentricity_correction(day_of_year: u32) -> f64 {
    let g = 2.0 * PI * (day_of_year.clamp(1, 366) as f64 - 1.0) / 365.0;
    1.00011
        + 0.034221 * g.cos()
        + 0.00128 * g.sin()
        + 0.000719 * (2.0 * g).cos()
        + 0.000077 * (2.0 * g).sin()
}

/// Kasten & Young (1989) relative optical air mass for solar zenith `zenith_deg` (degrees,
/// clamped to [0, 90]); 1 at the zenith, ≈ 38 at the horizon.
pub fn kasten_young_air_mass(zenith_deg: f64) -> f64 {
    let z = if zenith_deg.is_nan() { 90.0 } else { zenith_deg.clamp(0.0, 90.0) };
    1.0 / (z.to_radians().cos() + 0.50572 * (96.07995 - z).powf(-1.6364))
}

/// Sky clearness ε and brightness Δ from direct-normal `dni` and diffuse-horizontal `dhi`
/// irradiance (W/m²), solar zenith `zenith_rad` (radians) and day of year (Perez 1990
/// eqs. 1–2). `None` if `dhi` ≤ 0 or an input is not finite. No clamping.
pub fn clearness_brightness(
    dni: f64,
    dhi: f64,
    zenith_rad: f64,
    day_of_year: u32,
) -> Option<(f64, f64)> {
    if !(dhi > 0.0) || !dni.is_finite() || !zenith_rad.is_finite() || !dhi.is_finite() {
        return None;
    }
    let z3 = KAPPA * zenith_rad.powi(3);
    let eps = ((dhi + dni.max(0.0)) / dhi + z3) / (1.0 + z3);
    let m = kasten_young_air_mass(zenith_rad.to_degrees());
    let delta = dhi * m / (SOLAR_CONSTANT_W_M2 * eccentricity_correction(day_of_year));
    Some((eps, delta))
}

/// A configured Perez all-weather sky with absolute scale (cd/m²).
#[derive(Clone, Debug, PartialEq)]
pub struct PerezSky {
    /// True if ε, Δ or the irradiances were outside their ranges and were clamped.
    pub clamped: bool,
    sun_direction: Vec3,
    epsilon: f32,
    delta: f32,
    /// a, b, c, d, e.
    coeffs: [f32; 5],
    /// cd/m² per unit lv (includes the twilight factor).
    scale: f32,
    diffuse_horizontal_w_m2: f32,
    direct_normal_w_m2: f32,
    diffuse_illuminance_lux: f32,
    direct_normal_illuminance_lux: f32,
}

/// Perez relative luminance for coefficients `c = [a, b, c, d, e]`, `cos_zeta` (clamped to
/// ≥ 0.01 so that `b/cos ζ` stays finite at the horizon) and `gamma` in radians. Raw value.
#[inline]
pub fn perez_lv(c: [f32; 5], cos_zeta: f32, gamma: f32) -> f32 {
    let cz = cos_zeta.max(0.01);
    let cg = gamma.cos();
    (1.0 + c[0] * (c[1] / cz).exp()) * (1.0 + c[2] * (c[3] * gamma).exp() + c[4] * cg * cg)
}

/// Perez 1993 coefficients `[a..e]` for (ε, Δ, Z radians), with the bin-1 exception.
pub fn perez_coefficients(epsilon: f64, delta: f64, zenith_rad: f64) -> [f64; 5] {
    let p = &*PEREZ;
    let bin = p.epsilon_min.iter().rposition(|&lo| epsilon >= lo).unwrap_or(0);
    let row = &p.bins[bin];
    let z = zenith_rad;
    let lin = |k: usize| {
        let r = &row[4 * k..4 * k + 4];
        r[0] + r[1] * z + delta * (r[2] + r[3] * z)
    };
    let mut c = [lin(0), lin(1), lin(2), lin(3), lin(4)];
    if bin == 0 {
        let (cr, dr) = (&row[8..12], &row[12..16]);
        // (Δ(c1 + c2Z))^c3 with a non-integer c3 needs a non-negative base; it is positive
        // for every Δ > 0 and Z ≤ 87° (c1 = 2.8, c2 = 0.6004); clamp for safety.
        c[2] = (delta * (cr[0] + cr[1] * z)).max(0.0).powf(cr[2]).exp() - cr[3];
        c[3] = -(delta * (dr[0] + dr[1] * z)).exp() + dr[2] + delta * dr[3];
    }
    c
}

impl PerezSky {
    /// Build the sky from `input`, the unit `sun_direction` (+Y up; normalised; zero or
    /// non-finite → zenith) and `day_of_year` (1..=366, clamped; sets I0).
    pub fn new(input: PerezInput, sun_direction: Vec3, day_of_year: u32) -> Self {
        let sun = sun_direction.try_normalize().unwrap_or(Vec3::Y);
        let elevation = sun.y.clamp(-1.0, 1.0).asin();
        let z = (PI / 2.0 - elevation as f64).clamp(0.0, PEREZ_MAX_SUN_ZENITH_DEG.to_radians());
        let i0 = SOLAR_CONSTANT_W_M2 * eccentricity_correction(day_of_year);
        let m = kasten_young_air_mass(z.to_degrees());
        let z3 = KAPPA * z.powi(3);
        let mut clamped = false;
        let (eps_raw, delta_raw, dhi, dni) = match input {
            PerezInput::ClearnessBrightness { epsilon, delta } => {
                let (e, d) = (epsilon as f64, delta as f64);
                let ec = if e.is_nan() { 1.0 } else { e.clamp(1.0, 12.0) };
                let dc = if d.is_nan() { 0.01 } else { d.clamp(0.01, 0.6) };
                clamped |= ec != e || dc != d;
                let dhi = dc * i0 / m;
                (ec, dc, dhi, (ec - 1.0) * (1.0 + z3) * dhi)
            }
            PerezInput::Irradiance { direct_normal_w_m2, diffuse_horizontal_w_m2 } => {
                let (n, h) = (direct_normal_w_m2 as f64, diffuse_horizontal_w_m2 as f64);
                let nc = if n.is_finite() { n.max(0.0) } else { 0.0 };
                let hc = if h.is_finite() { h.max(0.0) } else { 0.0 };
                clamped |= nc != n || hc != h;
                if hc > 0.0 {
                    let eps = ((hc + nc) / hc + z3) / (1.0 + z3);
                    (eps, hc * m / i0, hc, nc)
                } else {
                    (1.0, 0.0, 0.0, nc)
                }
            }
        };
        let epsilon = if eps_raw.is_finite() { eps_raw.clamp(1.0, 12.0) } else { 1.0 };
        let delta = if delta_raw.is_finite() { delta_raw.clamp(0.01, 0.6) } else { 0.01 };
        clamped |=
            (epsilon - eps_raw).abs() > 0.0 || (dhi > 0.0 && (delta - delta_raw).abs() > 0.0);
        // Radiance's "correction de modèle de Perez": Δ ≥ 0.2 for 1.065 < ε < 2.8.
        let delta_coeff = if epsilon > 1.065 && epsilon < 2.8 { delta.max(0.2) } else { delta };
        let coeffs = perez_coefficients(epsilon, delta_coeff, z)
            .map(|v| if v.is_finite() { v as f32 } else { 0.0 });
        // Luminous efficacies (Perez 1990 Table 4), lm/W.
        let p = &*PEREZ;
        let bin = p.epsilon_min.iter().rposition(|&lo| epsilon >= lo).unwrap_or(0);
        let w = PEREZ_PRECIPITABLE_WATER_CM;
        let kd = p.efficacy_diffuse[bin];
        let k_dif = (kd[0] + kd[1] * w + kd[2] * z.cos() + kd[3] * delta.ln()).max(0.0);
        let kn = p.efficacy_direct[bin];
        let k_dir = (kn[0] + kn[1] * w + kn[2] * (5.73 * z - 5.0).exp() + kn[3] * delta).max(0.0);
        let e_vd = dhi * k_dif;
        let e_vn = dni * k_dir;
        // ∫ lv cos ζ dω over the upper hemisphere (midpoint rule, 128 × 256).
        let sun_f = sun;
        let (nt, np) = (128usize, 256usize);
        let (dt, dp) = (PI / 2.0 / nt as f64, 2.0 * PI / np as f64);
        let mut integral = 0.0f64;
        for i in 0..nt {
            let th = (i as f64 + 0.5) * dt;
            let (st, ct) = th.sin_cos();
            let mut ring = 0.0f64;
            for j in 0..np {
                let ph = (j as f64 + 0.5) * dp;
                let wv = Vec3::new((st * ph.cos()) as f32, ct as f32, (st * ph.sin()) as f32);
                let g = super::angle_between(wv, sun_f);
                ring += perez_lv(coeffs, ct as f32, g).max(0.0) as f64;
            }
            integral += ring * ct * st * dt * dp;
        }
        let s_cd = if integral > 0.0 && e_vd > 0.0 { e_vd / integral } else { 0.0 };
        let scale = (s_cd as f32) * twilight_factor(elevation);
        Self {
            clamped,
            sun_direction: sun,
            epsilon: epsilon as f32,
            delta: delta as f32,
            coeffs,
            scale: if scale.is_finite() { scale } else { 0.0 },
            diffuse_horizontal_w_m2: dhi as f32,
            direct_normal_w_m2: dni as f32,
            diffuse_illuminance_lux: e_vd as f32,
            direct_normal_illuminance_lux: e_vn as f32,
        }
    }

    /// Unit direction towards the sun (+Y up).
    pub fn sun_direction(&self) -> Vec3 {
        self.sun_direction
    }

    /// Sky clearness ε and brightness Δ used (after clamping).
    pub fn clearness_brightness(&self) -> (f32, f32) {
        (self.epsilon, self.delta)
    }

    /// Perez coefficients `[a, b, c, d, e]` used.
    pub fn coefficients(&self) -> [f32; 5] {
        self.coeffs
    }

    /// Diffuse horizontal irradiance Dh (W/m²) and direct normal irradiance In (W/m²).
    pub fn irradiance_w_m2(&self) -> (f32, f32) {
        (self.diffuse_horizontal_w_m2, self.direct_normal_w_m2)
    }

    /// Diffuse horizontal illuminance (lux) that the sky is normalised to (before the
    /// twilight factor).
    pub fn diffuse_horizontal_illuminance_lux(&self) -> f32 {
        self.diffuse_illuminance_lux
    }

    /// Direct normal illuminance of the sun (lux), from the Perez 1990 direct efficacy.
    pub fn direct_normal_illuminance_lux(&self) -> f32 {
        self.direct_normal_illuminance_lux
    }

    /// Sky luminance towards unit `w`, cd/m² (≥ 0; zero below the horizon).
    #[inline]
    pub fn luminance(&self, w: Vec3) -> f32 {
        if !(w.y >= 0.0) {
            return 0.0;
        }
        let g = super::angle_between(w, self.sun_direction);
        let v = self.scale * perez_lv(self.coeffs, w.y, g);
        if v.is_finite() && v > 0.0 { v } else { 0.0 }
    }

    /// Weight of D65 (normalised to Y = 1) towards `w`: `L(λ) = weight·D65(λ)`, W·m⁻²·sr⁻¹·nm⁻¹.
    #[inline]
    pub(crate) fn d65_weight(&self, w: Vec3) -> f32 {
        self.luminance(w) / (683.0 * CIE_Y_INTEGRAL)
    }

    /// Spectral sky radiance (W·m⁻²·sr⁻¹·nm⁻¹, ≥ 0) towards unit `w` at `lambda`: the
    /// luminance times D65. Zero below the horizon. Allocation-free.
    pub fn radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let k = self.d65_weight(w);
        SampledSpectrum::from_fn(|i| k * d65(lambda.lambda(i)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sky::sun_direction_from_angles;

    #[test]
    fn readme_sanity_check_circumsolar_and_dark_band() {
        // shared/data/README.md §2: ε = 6.5, Δ = 0.15, Z = 30°: 5° from the sun (taken on the
        // solar vertical below the sun, ζ = 35°) lv is 5.0 × the zenith value, and at 90° from
        // the sun (ζ = 60°) it is 0.44 × (2 digits quoted: ±1 in the last digit).
        let z = 30f64.to_radians();
        let c = perez_coefficients(6.5, 0.15, z).map(|v| v as f32);
        let zen = perez_lv(c, 1.0, z as f32);
        let near = perez_lv(c, (35f32).to_radians().cos(), 5f32.to_radians());
        let far = perez_lv(c, 0.5, std::f32::consts::FRAC_PI_2);
        assert!((near / zen - 5.0).abs() < 0.05, "circumsolar ratio {}", near / zen);
        assert!((far / zen - 0.44).abs() < 0.005, "dark band ratio {}", far / zen);
    }

    #[test]
    fn irradiance_round_trip_and_illuminance_normalisation() {
        let sun = sun_direction_from_angles(40.0, 20.0);
        let z = 50f64.to_radians();
        let (eps, delta) = clearness_brightness(700.0, 100.0, z, 172).expect("valid input");
        let sky = PerezSky::new(
            PerezInput::ClearnessBrightness { epsilon: eps as f32, delta: delta as f32 },
            sun,
            172,
        );
        let (dh, dn) = sky.irradiance_w_m2();
        // f32 storage of ε and Δ: 1e-4 relative.
        assert!(
            (dh / 100.0 - 1.0).abs() < 1e-4 && (dn / 700.0 - 1.0).abs() < 1e-4,
            "Dh {dh}, In {dn}"
        );
        // Independent check of the normalisation: a different quadrature (cos-weighted
        // stratified in μ = cos ζ, 400 × 800) must give the diffuse illuminance within 0.3 %
        // (both rules resolve the circumsolar peak, width ≈ 1/|d| rad).
        let (n_mu, n_phi) = (400, 800);
        let mut e = 0.0f64;
        for i in 0..n_mu {
            let mu = (i as f64 + 0.5) / n_mu as f64;
            let st = (1.0 - mu * mu).sqrt();
            for j in 0..n_phi {
                let ph = (j as f64 + 0.5) / n_phi as f64 * 2.0 * PI;
                let w = Vec3::new((st * ph.cos()) as f32, mu as f32, (st * ph.sin()) as f32);
                e += sky.luminance(w) as f64 * mu;
            }
        }
        e *= 2.0 * PI / (n_mu * n_phi) as f64;
        let want = sky.diffuse_horizontal_illuminance_lux() as f64;
        assert!((e / want - 1.0).abs() < 3e-3, "∫L cos = {e} lux vs Dh·K = {want} lux");
        assert!(want > 5000.0 && want < 20000.0, "diffuse illuminance {want} lux implausible");
    }
}
