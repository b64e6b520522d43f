//! Hošek & Wilkie 2012, "An Analytic Model for Full Spectral Sky-Dome Radiance" (ACM TOG
//! 31(4), SIGGRAPH 2012), and Hošek & Wilkie 2013, "Adding a Solar-Radiance Function to the
//! Hošek–Wilkie Skylight Model" (IEEE CG&A 33(3)); implemented from the papers and the
//! dataset description (`assets/sky/README.md`), not from the reference C code.
//!
//! Sky (2012 paper, eq. 9 and §5):
//! `L_λ(θ, γ) = F(θ, γ)·L_M,λ` with the extended Perez form
//! `F = (1 + A·e^{B/(cos θ + 0.01)})·(C + D·e^{Eγ} + F·cos²γ + G·χ(H, γ) + I·√cos θ)`,
//! `χ(H, γ) = (1 + cos²γ)/(1 + H² − 2H·cos γ)^{3/2}`. For each of the 11 bands
//! (320, 360, …, 720 nm) the 9 parameters and `L_M` are quintic Bézier curves in
//! `x = (elevation/(π/2))^{1/3}` (6 control points, §5.1), interpolated linearly between the
//! integer turbidities 1…10 and linearly between ground albedo 0 and 1.
//!
//! Wavelengths: linear interpolation between bands; **zero below 320 nm and above 720 nm**,
//! exactly as Mitsuba 3's spectral `sunsky` (so the lead's comparison is like for like; the
//! real sky is of course not black at 750 nm: this cuts ≈ 1–2 % of the luminance).
//!
//! Sun (2013 paper): the disc-centre radiance is a piecewise cubic in elevation (45 segments
//! with breakpoints `(s/45)³·π/2`), linear in turbidity and wavelength, times a per-band
//! limb-darkening polynomial `Σ ld_i μ^i` with `μ = √(1 − (sin γ / sin r)²)`.
//!
//! Validity and the rules applied here: turbidity clamped to [1, 10], albedo to [0, 1] (the
//! flag [`HosekWilkieSky::clamped`] records a change); sun elevation clamped to [0°, 90°], a
//! sun below the horizon gives the horizon-sun sky times [`super::twilight_factor`];
//! radiance clamped to ≥ 0 and finite; directions below the horizon return 0.

use std::f32::consts::FRAC_PI_2;

use glam::Vec3;

use super::data::{HOSEK, HOSEK_BANDS, HW_PARAMS, HW_SOLAR_SEGMENTS};
use super::solar::twilight_factor;
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Lowest wavelength of the Hošek–Wilkie dataset, nm.
pub const HOSEK_LAMBDA_MIN: f32 = 320.0;
/// Highest wavelength of the Hošek–Wilkie dataset, nm.
pub const HOSEK_LAMBDA_MAX: f32 = 720.0;
/// Solar angular radius the 2013 solar data was fitted for: 0.51°/2, in degrees.
pub const HOSEK_SOLAR_RADIUS_DEG: f32 = 0.255;

/// Quintic Bézier of 6 control points at `x` ∈ [0, 1] (2012 paper §5.1).
fn bezier5(p: [f64; 6], x: f64) -> f64 {
    const BINOM: [f64; 6] = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
    (0..6).map(|i| BINOM[i] * (1.0 - x).powi(5 - i as i32) * x.powi(i as i32) * p[i]).sum()
}

/// Clamp a turbidity to [1, 10] (NaN → 1) and split it into (lower index 0..9, upper index,
/// blend) for the integer-turbidity grid.
fn turbidity_split(t: f64) -> (usize, usize, f64) {
    let t = if t.is_nan() { 1.0 } else { t.clamp(1.0, 10.0) };
    let lo = (t.floor() as usize).clamp(1, 10);
    let hi = (lo + 1).min(10);
    (lo - 1, hi - 1, t - lo as f64)
}

/// Barycentric-free weights for band interpolation: `(band, band + 1, t)` for `lambda_nm`
/// inside [320, 720] nm, or `None` outside (and for NaN).
#[inline]
pub(crate) fn band_lerp(lambda_nm: f32) -> Option<(usize, usize, f32)> {
    let t = (lambda_nm - HOSEK_LAMBDA_MIN) / 40.0;
    if !(0.0..=(HOSEK_BANDS - 1) as f32).contains(&t) {
        return None;
    }
    let i = (t as usize).min(HOSEK_BANDS - 2);
    Some((i, i + 1, t - i as f32))
}

/// Evaluate the extended Perez function `F(θ, γ)` (2012 eq. 9) for parameters in stored order
/// `[A, B, C, D, E, F, G, I, H]`, `cos_theta` ∈ [0, 1] (clamped) and `gamma` in radians.
/// Raw value (may be negative for extrapolated parameters; callers clamp).
#[inline]
pub fn hosek_f(p: [f32; HW_PARAMS], cos_theta: f32, gamma: f32) -> f32 {
    let ct = cos_theta.clamp(0.0, 1.0);
    let cg = gamma.cos();
    let h = p[8];
    // (1 + H² − 2H cosγ) ≥ (1 − H)² > 0 for H ≠ 1; the floor only guards H = 1, γ = 0.
    let denom = (1.0 + h * h - 2.0 * h * cg).max(1e-12);
    let chi = (1.0 + cg * cg) / (denom * denom.sqrt());
    (1.0 + p[0] * (p[1] / (ct + 0.01)).exp())
        * (p[2] + p[3] * (p[4] * gamma).exp() + p[5] * cg * cg + p[6] * chi + p[7] * ct.sqrt())
}

/// A configured Hošek–Wilkie 2012 spectral sky for one turbidity, ground albedo and sun.
#[derive(Clone, Debug, PartialEq)]
pub struct HosekWilkieSky {
    /// True if turbidity or albedo was outside its range (or NaN) and was clamped.
    pub clamped: bool,
    turbidity: f32,
    albedo: f32,
    sun_direction: Vec3,
    /// Sun elevation used by the fit, radians in [0, π/2].
    elevation: f32,
    /// Per band: the 9 F parameters.
    params: [[f32; HW_PARAMS]; HOSEK_BANDS],
    /// Per band: `L_M` (W·m⁻²·sr⁻¹·nm⁻¹) × twilight factor.
    radiance: [f32; HOSEK_BANDS],
}

impl HosekWilkieSky {
    /// Build the sky for `turbidity` (valid [1, 10]), ground `albedo` (valid [0, 1]) and a
    /// unit `sun_direction` (+Y up; normalised here; zero/non-finite → zenith). Out-of-range
    /// or NaN parameters are clamped (NaN → the lower limit) and [`Self::clamped`] is set.
    pub fn new(turbidity: f32, albedo: f32, sun_direction: Vec3) -> Self {
        let t = if turbidity.is_nan() { 1.0 } else { turbidity.clamp(1.0, 10.0) };
        let a = if albedo.is_nan() { 0.0 } else { albedo.clamp(0.0, 1.0) };
        let clamped = t != turbidity || a != albedo;
        let sun = sun_direction.try_normalize().unwrap_or(Vec3::Y);
        let true_elevation = sun.y.clamp(-1.0, 1.0).asin();
        let elevation = true_elevation.clamp(0.0, FRAC_PI_2);
        let x = ((elevation / FRAC_PI_2) as f64).cbrt();
        let (t0, t1, ft) = turbidity_split(t as f64);
        let ad = a as f64;
        let night = twilight_factor(true_elevation);
        let d = &*HOSEK;
        let mut params = [[0.0f32; HW_PARAMS]; HOSEK_BANDS];
        let mut radiance = [0.0f32; HOSEK_BANDS];
        for b in 0..HOSEK_BANDS {
            // Blend of (albedo index, turbidity index) corners, each a Bézier in x.
            let corners = [
                (0, t0, (1.0 - ad) * (1.0 - ft)),
                (0, t1, (1.0 - ad) * ft),
                (1, t0, ad * (1.0 - ft)),
                (1, t1, ad * ft),
            ];
            let mut pv = [0.0f64; HW_PARAMS];
            let mut rv = 0.0f64;
            for &(ai, ti, wgt) in &corners {
                if wgt == 0.0 {
                    continue;
                }
                for (k, v) in pv.iter_mut().enumerate() {
                    let cp: [f64; 6] = std::array::from_fn(|c| d.params(b, ai, ti, c)[k]);
                    *v += wgt * bezier5(cp, x);
                }
                let rp: [f64; 6] = std::array::from_fn(|c| d.radiance_cp(b, ai, ti, c));
                rv += wgt * bezier5(rp, x);
            }
            params[b] = pv.map(|v| if v.is_finite() { v as f32 } else { 0.0 });
            let r = rv as f32 * night;
            radiance[b] = if r.is_finite() && r > 0.0 { r } else { 0.0 };
        }
        Self { clamped, turbidity: t, albedo: a, sun_direction: sun, elevation, params, radiance }
    }

    /// Turbidity used, in [1, 10].
    pub fn turbidity(&self) -> f32 {
        self.turbidity
    }

    /// Ground albedo used, in [0, 1].
    pub fn albedo(&self) -> f32 {
        self.albedo
    }

    /// Unit direction towards the sun (+Y up).
    pub fn sun_direction(&self) -> Vec3 {
        self.sun_direction
    }

    /// Sun elevation used by the fit, radians in [0, π/2].
    pub fn fit_elevation(&self) -> f32 {
        self.elevation
    }

    /// Interpolated parameters `[A, B, C, D, E, F, G, I, H]` and `L_M` of `band` (0..11).
    pub fn band_parameters(&self, band: usize) -> Option<([f32; HW_PARAMS], f32)> {
        Some((*self.params.get(band)?, *self.radiance.get(band)?))
    }

    /// Radiance of every band towards `w` (W·m⁻²·sr⁻¹·nm⁻¹, ≥ 0; zero below the horizon).
    #[inline]
    pub fn band_radiance(&self, w: Vec3) -> [f32; HOSEK_BANDS] {
        if !(w.y >= 0.0) {
            return [0.0; HOSEK_BANDS];
        }
        let gamma = super::angle_between(w, self.sun_direction);
        std::array::from_fn(|b| {
            let v = hosek_f(self.params[b], w.y, gamma) * self.radiance[b];
            if v.is_finite() && v > 0.0 { v } else { 0.0 }
        })
    }

    /// Spectral sky radiance (W·m⁻²·sr⁻¹·nm⁻¹, ≥ 0) towards unit `w` at `lambda`: bands
    /// interpolated linearly in λ, zero outside [320, 720] nm and below the horizon.
    /// Allocation-free; evaluates only the bands the 4 wavelengths need.
    pub fn radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        if !(w.y >= 0.0) {
            return SampledSpectrum::ZERO;
        }
        let gamma = super::angle_between(w, self.sun_direction);
        let band = |b: usize| {
            let v = hosek_f(self.params[b], w.y, gamma) * self.radiance[b];
            if v.is_finite() && v > 0.0 { v } else { 0.0 }
        };
        SampledSpectrum::from_fn(|i| match band_lerp(lambda.lambda(i)) {
            Some((b0, b1, t)) => band(b0) * (1.0 - t) + band(b1) * t,
            None => 0.0,
        })
    }
}

/// Evaluate per-band values `v` at `lambda_nm` with the Hošek band interpolation (zero
/// outside [320, 720] nm).
#[inline]
pub(crate) fn eval_bands(v: &[f32], lambda_nm: f32) -> f32 {
    match band_lerp(lambda_nm) {
        Some((b0, b1, t)) => v[b0] * (1.0 - t) + v[b1] * t,
        None => 0.0,
    }
}

/// Hošek–Wilkie 2013 solar-disc radiance for one turbidity and sun elevation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HosekSunSpectrum {
    /// Disc-centre radiance per band, W·m⁻²·sr⁻¹·nm⁻¹ (≥ 0).
    pub centre: [f32; HOSEK_BANDS],
    /// Limb-darkening coefficients per band (μ⁰ … μ⁵).
    pub limb: [[f32; 6]; HOSEK_BANDS],
}

impl HosekSunSpectrum {
    /// Solar radiance for `turbidity` (clamped to [1, 10], NaN → 1) and sun elevation
    /// `elevation_rad` (radians, clamped to [0, π/2]; hiding a set sun is the caller's job).
    pub fn new(turbidity: f32, elevation_rad: f32) -> Self {
        let e =
            if elevation_rad.is_nan() { 0.0 } else { elevation_rad.clamp(0.0, FRAC_PI_2) } as f64;
        let (t0, t1, ft) = turbidity_split(turbidity as f64);
        let s = (((2.0 * e / std::f64::consts::PI).cbrt() * HW_SOLAR_SEGMENTS as f64) as usize)
            .min(HW_SOLAR_SEGMENTS - 1);
        let e_s = (s as f64 / HW_SOLAR_SEGMENTS as f64).powi(3) * std::f64::consts::FRAC_PI_2;
        let x = e - e_s;
        let d = &*HOSEK;
        let poly = |c: [f64; 4]| ((c[0] * x + c[1]) * x + c[2]) * x + c[3];
        let centre = std::array::from_fn(|b| {
            let v =
                (1.0 - ft) * poly(d.solar_segment(b, t0, s)) + ft * poly(d.solar_segment(b, t1, s));
            if v.is_finite() && v > 0.0 { v as f32 } else { 0.0 }
        });
        let limb = std::array::from_fn(|b| d.limb[b].map(|c| c as f32));
        Self { centre, limb }
    }

    /// Limb-darkening factor of `band` at `mu` ∈ [0, 1] (cosine of the emission angle on the
    /// solar surface), ≥ 0.
    #[inline]
    pub fn limb_darkening(&self, band: usize, mu: f32) -> f32 {
        let Some(c) = self.limb.get(band) else {
            return 0.0;
        };
        let mu = mu.clamp(0.0, 1.0);
        let v = c.iter().rev().fold(0.0f32, |acc, &k| acc * mu + k);
        v.max(0.0)
    }

    /// Radiance at `lambda_nm` and disc position `mu` (1 at the centre, 0 at the limb),
    /// W·m⁻²·sr⁻¹·nm⁻¹; zero outside [320, 720] nm.
    #[inline]
    pub fn eval(&self, lambda_nm: f32, mu: f32) -> f32 {
        match band_lerp(lambda_nm) {
            Some((b0, b1, t)) => {
                self.centre[b0] * self.limb_darkening(b0, mu) * (1.0 - t)
                    + self.centre[b1] * self.limb_darkening(b1, mu) * t
            }
            None => 0.0,
        }
    }

    /// `∫₀¹ L(λ, μ) μ dμ` at `lambda_nm` (exact for the polynomial limb darkening:
    /// `Σ ld_i/(i + 2)`), W·m⁻²·sr⁻¹·nm⁻¹; used for the disc irradiance.
    pub fn mu_moment(&self, lambda_nm: f32) -> f32 {
        let m = |b: usize| -> f32 {
            self.centre[b]
                * self.limb[b].iter().enumerate().map(|(i, &c)| c / (i as f32 + 2.0)).sum::<f32>()
        };
        match band_lerp(lambda_nm) {
            Some((b0, b1, t)) => (m(b0) * (1.0 - t) + m(b1) * t).max(0.0),
            None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bezier_reproduces_end_points() {
        let p = [1.0, 2.0, -3.0, 4.0, 5.0, 7.0];
        // Bernstein partition of unity: endpoints exact up to f64 rounding.
        assert!((bezier5(p, 0.0) - 1.0).abs() < 1e-12, "B(0)");
        assert!((bezier5(p, 1.0) - 7.0).abs() < 1e-12, "B(1)");
    }

    #[test]
    fn band_lerp_covers_dataset_range_only() {
        assert_eq!(band_lerp(320.0), Some((0, 1, 0.0)), "first band");
        assert_eq!(band_lerp(720.0).map(|b| (b.0, b.1)), Some((9, 10)), "last band");
        assert!(band_lerp(721.0).is_none() && band_lerp(319.0).is_none(), "outside");
        assert!(band_lerp(f32::NAN).is_none(), "NaN");
    }

    #[test]
    fn solar_centre_matches_dataset_readme_values() {
        // shared/data/README.md §4: centre radiance at 560 nm is 22 360 for T = 2 at 89° and
        // 6 943 for T = 2 at 5° (quoted to 4 digits: 0.1 % tolerance).
        for (e, want) in [(89.0f32, 22360.0f32), (5.0, 6943.0)] {
            let s = HosekSunSpectrum::new(2.0, e.to_radians());
            let got = s.eval(560.0, 1.0);
            assert!((got / want - 1.0).abs() < 1e-3, "elevation {e}: {got} vs {want}");
        }
    }
}
