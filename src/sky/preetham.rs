//! Preetham, Shirley & Smits 1999, "A Practical Analytic Model for Daylight" (SIGGRAPH 1999,
//! pp. 91–100): sky luminance and chromaticity from the Perez et al. function with
//! turbidity-linear coefficients, turned into a spectrum with the CIE daylight basis; and the
//! paper's attenuated sun spectrum.
//!
//! Equations (paper numbering; constants in `assets/sky/preetham1999_constants.json`):
//! - Perez function (eq. 3): `F(θ, γ) = (1 + A·e^{B/cos θ})·(1 + C·e^{Dγ} + E·cos²γ)`, θ the
//!   view zenith angle, γ the angle between view and sun (radians).
//! - Each quantity Q ∈ {Y, x, y}: `Q(θ, γ) = Q_z · F(θ, γ)/F(0, θs)` (eq. 4), with A..E
//!   linear in turbidity T (appendix A.2, the 4-decimal paper values).
//! - Zenith luminance (appendix A.2): `Y_z = (4.0453T − 4.9710)·tan χ − 0.2155T + 2.4192`
//!   kcd/m², `χ = (4/9 − T/120)(π − 2θs)`.
//! - Zenith chromaticity: `x_z = [T², T, 1]·Mx·[θs³, θs², θs, 1]ᵀ`, same for y_z.
//! - Spectrum (paper §3.2 / CIE 15:2004 §3.1): `S(λ) = S0 + M1·S1 + M2·S2` with
//!   `M1 = (−1.3515 − 1.7703x + 5.9114y)/D`, `M2 = (0.0300 − 31.4424x + 30.0717y)/D`,
//!   `D = 0.0241 + 0.2562x − 0.7341y`, scaled so that `683 lm/W · ∫ L ȳ dλ = Y` (cd/m²; the
//!   integral is the 1 nm sum over 360–830 nm, the film's quadrature).
//! - Sun (appendix A.1): extraterrestrial radiance × Rayleigh × Ångström aerosol × ozone ×
//!   mixed gases × water vapour transmittances along the Kasten (1966) relative air mass.
//!
//! Validity and the rules applied here (Zotti et al. 2007 and `shared/docs/references.md`
//! §4.1: F turns negative near the zenith for T < 1.64):
//! - turbidity is clamped to [1.7, 10] and [`PreethamSky::clamped`] is set when it was moved;
//! - the sun zenith angle is clamped to [0°, 90°]; for a sun below the horizon the sky is the
//!   horizon-sun sky times [`super::twilight_factor`];
//! - luminance and every spectral value are clamped to ≥ 0 (never negative, never NaN);
//! - directions below the horizon return 0 (the ground is scene geometry, see `model.rs`).

use std::f64::consts::PI;
use std::sync::LazyLock;

use glam::Vec3;

use super::data::{PREETHAM, daylight_basis, lerp_table};
use super::solar::twilight_factor;
use crate::spectral::{SampledSpectrum, SampledWavelengths, cie};

/// Lowest turbidity accepted by the Preetham model (below ≈ 1.64 F goes negative).
pub const PREETHAM_TURBIDITY_MIN: f32 = 1.7;
/// Highest turbidity of the Preetham fit.
pub const PREETHAM_TURBIDITY_MAX: f32 = 10.0;
/// Luminous efficacy used to convert W to lm for the sky spectra, lm/W (photopic maximum).
pub const LUMINOUS_EFFICACY: f64 = 683.0;

/// The Perez et al. function `(1 + A·e^{B/cos θ})·(1 + C·e^{Dγ} + E·cos²γ)` for
/// coefficients `c = [A, B, C, D, E]`, with `cos_theta` ∈ [0, 1] (clamped to ≥ 10⁻³ so that
/// `B/cos θ` stays finite at the horizon; for the B < 0 of every valid fit this changes
/// `e^{B/cosθ}` by less than e^{−1000}) and `gamma` ∈ [0, π] in radians. Dimensionless; may
/// be negative for coefficients outside the fitted range (callers clamp).
#[inline]
pub fn perez_function(c: [f32; 5], cos_theta: f32, gamma: f32) -> f32 {
    let ct = cos_theta.max(1e-3);
    let cg = gamma.cos();
    (1.0 + c[0] * (c[1] / ct).exp()) * (1.0 + c[2] * (c[3] * gamma).exp() + c[4] * cg * cg)
}

/// Preetham zenith luminance `Y_z` in kcd/m² (appendix A.2) for turbidity `t` and sun zenith
/// angle `theta_s` (radians). Raw formula, no clamping (negative for T = 1 near θs = 0).
pub fn zenith_luminance_kcd(t: f64, theta_s: f64) -> f64 {
    let c = PREETHAM.zenith_c;
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * theta_s);
    (c[0] * t + c[1]) * chi.tan() + c[2] * t + c[3]
}

/// Preetham zenith chromaticity `(x_z, y_z)` (appendix A.2 matrices) for turbidity `t` and
/// sun zenith angle `theta_s` in radians. Raw polynomials, no clamping.
pub fn zenith_chromaticity(t: f64, theta_s: f64) -> (f64, f64) {
    let tv = [t * t, t, 1.0];
    let sv = [theta_s.powi(3), theta_s.powi(2), theta_s, 1.0];
    let eval = |m: &[[f64; 4]; 3]| -> f64 {
        (0..3).map(|r| tv[r] * (0..4).map(|c| m[r][c] * sv[c]).sum::<f64>()).sum()
    };
    (eval(&PREETHAM.mx), eval(&PREETHAM.my))
}

/// Perez coefficients `[A..E]` (as f32) for rows `[m, q]` at turbidity `t`: `m·T + q`.
fn coefficients(rows: &[[f64; 2]; 5], t: f64) -> [f32; 5] {
    std::array::from_fn(|i| (rows[i][0] * t + rows[i][1]) as f32)
}

/// `∫ S_c ȳ dλ` (1 nm sum over 360–830 nm, nm) for the three daylight basis functions.
static BASIS_Y_INTEGRALS: LazyLock<[f64; 3]> = LazyLock::new(|| {
    let mut acc = [0.0f64; 3];
    for i in 0..=470 {
        let l = 360.0 + i as f32;
        let y = cie::cmf(l).y as f64;
        let s = daylight_basis(l);
        for c in 0..3 {
            acc[c] += s[c] as f64 * y;
        }
    }
    acc
});

/// Daylight-basis weights `(w0, w1, w2)` such that `L(λ) = w0·S0 + w1·S1 + w2·S2` has
/// chromaticity (x, y) and luminance `y_cd` (cd/m²) with the 683 lm/W, 1 nm ∫ȳ convention.
/// Returns zeros when (x, y) is degenerate (zero denominators) or the luminance is ≤ 0.
pub fn daylight_weights(y_cd: f32, x: f32, y: f32) -> [f32; 3] {
    let (x, y) = (x as f64, y as f64);
    let d = 0.0241 + 0.2562 * x - 0.7341 * y;
    if !(d.abs() > 1e-9) || !(y_cd > 0.0) {
        return [0.0; 3];
    }
    let m1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / d;
    let m2 = (0.0300 - 31.4424 * x + 30.0717 * y) / d;
    let i = *BASIS_Y_INTEGRALS;
    let denom = LUMINOUS_EFFICACY * (i[0] + m1 * i[1] + m2 * i[2]);
    if !(denom > 0.0) || !m1.is_finite() || !m2.is_finite() {
        return [0.0; 3];
    }
    let k = y_cd as f64 / denom;
    [k as f32, (k * m1) as f32, (k * m2) as f32]
}

/// Evaluate `w0·S0 + w1·S1 + w2·S2` at `lambda_nm`, clamped to ≥ 0 (W·m⁻²·sr⁻¹·nm⁻¹).
#[inline]
pub(crate) fn eval_daylight(w: [f32; 3], lambda_nm: f32) -> f32 {
    let s = daylight_basis(lambda_nm);
    let v = w[0] * s[0] + w[1] * s[1] + w[2] * s[2];
    if v > 0.0 { v } else { 0.0 }
}

/// A configured Preetham sky: Perez coefficients, zenith values and normalisations for one
/// turbidity and sun position. Evaluation is allocation-free.
#[derive(Clone, Debug, PartialEq)]
pub struct PreethamSky {
    /// True if the requested turbidity was outside [1.7, 10] (or not finite) and was clamped;
    /// the caller should warn the user.
    pub clamped: bool,
    turbidity: f32,
    sun_direction: Vec3,
    /// Sun zenith angle used by the fit, radians in [0, π/2].
    theta_s: f32,
    /// Perez coefficients for Y, x, y.
    coeffs: [[f32; 5]; 3],
    /// Zenith Y (cd/m², already ≥ 0 and including the twilight factor), x_z, y_z.
    zenith: [f32; 3],
    /// 1 / F(0, θs) for Y, x, y (0 when F(0, θs) ≤ 0).
    inv_f0: [f32; 3],
}

impl PreethamSky {
    /// Build the sky for `turbidity` (valid [1.7, 10], clamped, see [`Self::clamped`]; NaN
    /// becomes 1.7) and a unit `sun_direction` (+Y up; normalised here; a zero or non-finite
    /// vector means the zenith). A sun below the horizon gives the horizon-sun sky scaled by
    /// [`twilight_factor`].
    pub fn new(turbidity: f32, sun_direction: Vec3) -> Self {
        let t_in = turbidity;
        let t = if t_in.is_nan() {
            PREETHAM_TURBIDITY_MIN
        } else {
            t_in.clamp(PREETHAM_TURBIDITY_MIN, PREETHAM_TURBIDITY_MAX)
        };
        let clamped = t != t_in;
        let sun = sun_direction.try_normalize().unwrap_or(Vec3::Y);
        let elevation = sun.y.clamp(-1.0, 1.0).asin();
        let theta_s =
            (std::f32::consts::FRAC_PI_2 - elevation).clamp(0.0, std::f32::consts::FRAC_PI_2);
        let td = t as f64;
        let p = &*PREETHAM;
        let coeffs = [
            coefficients(&p.perez_lum, td),
            coefficients(&p.perez_x, td),
            coefficients(&p.perez_y, td),
        ];
        let yz_cd = (zenith_luminance_kcd(td, theta_s as f64) * 1000.0).max(0.0);
        let (xz, yz) = zenith_chromaticity(td, theta_s as f64);
        let zenith = [(yz_cd as f32) * twilight_factor(elevation), xz as f32, yz as f32];
        let inv_f0 = coeffs.map(|c| {
            let f0 = perez_function(c, 1.0, theta_s);
            if f0 > 0.0 { 1.0 / f0 } else { 0.0 }
        });
        Self { clamped, turbidity: t, sun_direction: sun, theta_s, coeffs, zenith, inv_f0 }
    }

    /// The turbidity actually used (after clamping), in [1.7, 10].
    pub fn turbidity(&self) -> f32 {
        self.turbidity
    }

    /// Unit direction towards the sun (+Y up).
    pub fn sun_direction(&self) -> Vec3 {
        self.sun_direction
    }

    /// Zenith luminance (cd/m², ≥ 0, twilight factor included) and chromaticity (x_z, y_z).
    pub fn zenith(&self) -> [f32; 3] {
        self.zenith
    }

    /// Perez coefficients `[A..E]` for Y (index 0), x (1) and y (2).
    pub fn perez_coefficients(&self) -> [[f32; 5]; 3] {
        self.coeffs
    }

    /// Sky luminance Y (cd/m², ≥ 0) and chromaticity (x, y) towards unit direction `w`
    /// (+Y up; not re-normalised). Below the horizon (w.y < 0): (0, x_z, y_z).
    pub fn luminance_chromaticity(&self, w: Vec3) -> [f32; 3] {
        let cos_theta = w.y;
        if !(cos_theta >= 0.0) {
            return [0.0, self.zenith[1], self.zenith[2]];
        }
        let gamma = super::angle_between(w, self.sun_direction);
        let q: [f32; 3] = std::array::from_fn(|i| {
            self.zenith[i] * perez_function(self.coeffs[i], cos_theta, gamma) * self.inv_f0[i]
        });
        // Chromaticities are kept in a range that contains every daylight value of the fit
        // (x, y ≈ 0.2–0.45); the clamp only guards degenerate inputs against a singular M1/M2.
        let fix = |v: f32, z: f32| if v.is_finite() { v.clamp(0.1, 0.7) } else { z };
        let y_lum = if q[0] > 0.0 && q[0].is_finite() { q[0] } else { 0.0 };
        [y_lum, fix(q[1], self.zenith[1]), fix(q[2], self.zenith[2])]
    }

    /// Daylight-basis weights towards `w` (see [`daylight_weights`]); zeros below the horizon.
    #[inline]
    pub(crate) fn basis_weights(&self, w: Vec3) -> [f32; 3] {
        let [y, x, yc] = self.luminance_chromaticity(w);
        daylight_weights(y, x, yc)
    }

    /// Spectral sky radiance (W·m⁻²·sr⁻¹·nm⁻¹, ≥ 0) towards unit direction `w` at the
    /// wavelengths `lambda`; zero below the horizon. Allocation-free.
    pub fn radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let wt = self.basis_weights(w);
        SampledSpectrum::from_fn(|i| eval_daylight(wt, lambda.lambda(i)))
    }
}

/// Preetham's attenuated solar-disc radiance on the 10 nm grid 380, 390, …, 750 nm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreethamSunSpectrum {
    /// Radiance at `380 + 10·i` nm, W·m⁻²·sr⁻¹·nm⁻¹ (≥ 0).
    pub values: [f32; 38],
}

/// Kasten (1966) relative optical air mass for a sun zenith angle `theta_s_deg` in degrees,
/// clamped to [0°, 90°] (38.1 at the horizon): `m = 1/(cos θs + 0.15·(93.885 − θs)^−1.253)`.
pub fn kasten_air_mass(theta_s_deg: f64) -> f64 {
    let z = if theta_s_deg.is_nan() { 90.0 } else { theta_s_deg.clamp(0.0, 90.0) };
    1.0 / (z.to_radians().cos() + 0.15 * (93.885 - z).powf(-1.253))
}

impl PreethamSunSpectrum {
    /// Attenuated sun for `turbidity` (clamped to [1.7, 10]; NaN → 1.7) and sun elevation
    /// `elevation_rad` (radians; clamped to [0, π/2], i.e. a sun at or below the horizon is
    /// attenuated along the horizontal air mass; hiding a set sun is the caller's job).
    /// Preetham appendix A.1 with ozone l = 0.35 cm, precipitable water w = 2 cm, Ångström
    /// α = 1.3, β = 0.04608365822050·T − 0.04586025928522; the k tables are evaluated at the
    /// 10 nm nodes, so the narrow O₂ and H₂O bands are smeared over ±10 nm, as in the paper.
    pub fn new(turbidity: f32, elevation_rad: f32) -> Self {
        let t = if turbidity.is_nan() { 1.7 } else { turbidity.clamp(1.7, 10.0) } as f64;
        let e = if elevation_rad.is_nan() { 0.0 } else { elevation_rad.clamp(0.0, 1.5707964) };
        let m = kasten_air_mass(90.0 - (e as f64).to_degrees());
        let beta = 0.04608365822050 * t - 0.04586025928522;
        let p = &*PREETHAM;
        let values = std::array::from_fn(|i| {
            let l_nm = 380.0 + 10.0 * i as f64;
            let l_um = l_nm / 1000.0;
            let tau_r = (-0.008735 * m * l_um.powf(-4.08)).exp();
            let tau_a = (-beta * m * l_um.powf(-1.3)).exp();
            let tau_o = (-lerp_table(&p.k_o, l_nm) * 0.35 * m).exp();
            let kg = lerp_table(&p.k_g, l_nm) * m;
            let tau_g = (-1.41 * kg / (1.0 + 118.93 * kg).powf(0.45)).exp();
            let kw = lerp_table(&p.k_wa, l_nm) * 2.0 * m;
            let tau_wa = (-0.2385 * kw / (1.0 + 20.07 * kw).powf(0.45)).exp();
            let v = p.sun_radiance[i] * tau_r * tau_a * tau_o * tau_g * tau_wa;
            if v.is_finite() && v > 0.0 { v as f32 } else { 0.0 }
        });
        Self { values }
    }

    /// Radiance at `lambda_nm` (linear between nodes; zero outside [380, 750] nm and for NaN).
    #[inline]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        let t = (lambda_nm - 380.0) / 10.0;
        if !(0.0..=37.0).contains(&t) {
            return 0.0;
        }
        let i = (t as usize).min(36);
        let f = t - i as f32;
        self.values[i] + (self.values[i + 1] - self.values[i]) * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sky::sun_direction_from_angles;

    #[test]
    fn daylight_weights_reproduce_luminance_and_chromaticity() {
        for &(x, y) in &[(0.3127f32, 0.3290f32), (0.25, 0.26), (0.38, 0.38)] {
            let w = daylight_weights(1000.0, x, y);
            let xyz = cie::integrate_xyz_1nm(|l| eval_daylight(w, l));
            // Y (film convention) = L_v / (683 ∫ȳ); 1 nm sums on both sides, so only f32
            // rounding differs: 1e-4 relative.
            let lv = xyz.y as f64 * LUMINOUS_EFFICACY * crate::spectral::CIE_Y_INTEGRAL as f64;
            assert!((lv / 1000.0 - 1.0).abs() < 1e-4, "luminance {lv} for x,y = {x},{y}");
            let s = xyz.x + xyz.y + xyz.z;
            // The CIE M1/M2 formulas invert the daylight locus to ≈ 3e-3 in x, y off the
            // locus (CIE 15:2004 rounds its constants to 4 decimals).
            assert!((xyz.x / s - x).abs() < 6e-3, "x {} vs {x}", xyz.x / s);
            assert!((xyz.y / s - y).abs() < 6e-3, "y {} vs {y}", xyz.y / s);
        }
    }

    #[test]
    fn turbidity_is_clamped_with_flag() {
        let sun = sun_direction_from_angles(30.0, 0.0);
        for (t, c) in [(1.0, true), (1.7, false), (5.0, false), (10.0, false), (12.0, true)] {
            let s = PreethamSky::new(t, sun);
            assert_eq!(s.clamped, c, "clamped flag for T = {t}");
            assert!((1.7..=10.0).contains(&s.turbidity()), "T used {}", s.turbidity());
        }
        assert!(PreethamSky::new(f32::NAN, sun).clamped, "NaN turbidity must be flagged");
    }

    #[test]
    fn sun_spectrum_is_attenuated_more_at_low_sun_and_short_wavelengths() {
        let high = PreethamSunSpectrum::new(3.0, 60f32.to_radians());
        let low = PreethamSunSpectrum::new(3.0, 5f32.to_radians());
        for i in 0..38 {
            assert!(high.values[i] >= low.values[i], "node {i}: low sun brighter");
            assert!(high.values[i] <= PREETHAM.sun_radiance[i] as f32, "node {i}: gain > 1");
        }
        let ratio = |s: &PreethamSunSpectrum| s.eval(450.0) / s.eval(650.0);
        assert!(ratio(&low) < ratio(&high), "low sun must be redder");
    }
}
