//! Fresnel reflectance: Schlick's approximation (spectral and scalar) and the exact
//! unpolarised dielectric formula.
//!
//! `cos` arguments are cosines between the incident direction and the (micro)surface normal;
//! they are clamped to `[0, 1]` for Schlick. Results are reflectances in `[0, 1]` for inputs
//! in their documented ranges. No function panics.

use crate::spectral::SampledSpectrum;

/// `(1 − cos)^5` with `cos` clamped to `[0, 1]` (NaN → 1, i.e. grazing).
#[inline]
fn schlick_weight(cos: f32) -> f32 {
    let c = if cos > 0.0 { cos.min(1.0) } else { 0.0 };
    let m = 1.0 - c;
    let m2 = m * m;
    m2 * m2 * m
}

/// Schlick's approximation `F = F0 + (1 − F0)(1 − cos)^5` (Schlick 1994, "An Inexpensive
/// BRDF Model for Physically-based Rendering", CGF 13(3), eq. 15), per wavelength.
/// `f0`: normal-incidence reflectance per wavelength, `[0, 1]`.
#[inline]
pub fn fresnel_schlick(f0: SampledSpectrum, cos: f32) -> SampledSpectrum {
    let w = schlick_weight(cos);
    f0 + (SampledSpectrum::ONE - f0) * w
}

/// Scalar [`fresnel_schlick`].
#[inline]
pub fn fresnel_schlick_scalar(f0: f32, cos: f32) -> f32 {
    f0 + (1.0 - f0) * schlick_weight(cos)
}

/// Normal-incidence reflectance of a dielectric interface, `((η − 1)/(η + 1))²`, where `η` is
/// the relative index of refraction (inside / outside). Returns 0 for non-positive or NaN η.
#[inline]
pub fn f0_from_ior(eta: f32) -> f32 {
    if !(eta > 0.0) || !eta.is_finite() {
        return 0.0;
    }
    let r = (eta - 1.0) / (eta + 1.0);
    r * r
}

/// Exact unpolarised Fresnel reflectance of a smooth dielectric interface (Born & Wolf,
/// "Principles of Optics", §1.5.3; PBR 4e §9.3 eq. 9.4–9.5 without copying code).
///
/// `cos_i`: cosine of the incident angle w.r.t. the normal, in `[-1, 1]`; negative means the
/// ray arrives from the inside, in which case `eta` is inverted. `eta`: relative IOR
/// `n_inside / n_outside` (> 0). Returns 1 under total internal reflection, a value in
/// `[0, 1]` otherwise; non-positive/NaN `eta` is treated as 1 (no interface: returns 0).
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let eta = if eta > 0.0 && eta.is_finite() { eta } else { 1.0 };
    let mut cos_i = if cos_i.is_nan() { 0.0 } else { cos_i.clamp(-1.0, 1.0) };
    let mut eta = eta;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    // Snell: sin²θt = sin²θi / η².
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let f = 0.5 * (r_par * r_par + r_perp * r_perp);
    if f.is_finite() { f.clamp(0.0, 1.0) } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_known_values() {
        // Normal incidence, glass η = 1.5: ((1.5−1)/(1.5+1))² = 0.04 exactly.
        let f = fresnel_dielectric(1.0, 1.5);
        assert!((f - 0.04).abs() < 1e-6, "F(cos=1, η=1.5) = {f}");
        assert!((f0_from_ior(1.5) - 0.04).abs() < 1e-7, "f0_from_ior(1.5)");
        // Brewster angle tan θB = η: R_par = 0, R_perp at 56.31° for η = 1.5 is 0.1479,
        // so F = 0.0739 (textbook value, Hecht "Optics" Fig. 4.49).
        let cb = (1.5f32).atan().cos();
        let f = fresnel_dielectric(cb, 1.5);
        assert!((f - 0.0739).abs() < 5e-4, "F at Brewster = {f}");
        // Grazing → 1; TIR from inside beyond the critical angle (sin θc = 1/1.5).
        assert!((fresnel_dielectric(0.0, 1.5) - 1.0).abs() < 1e-6, "grazing F");
        assert_eq!(fresnel_dielectric(-0.5, 1.5), 1.0, "TIR at cos = -0.5, η = 1.5");
        // η = 1: no interface.
        assert!(fresnel_dielectric(0.3, 1.0).abs() < 1e-7, "η = 1 must reflect nothing");
        for (c, e) in [(f32::NAN, 1.5), (0.5, f32::NAN), (0.5, -2.0), (2.0, 0.0)] {
            let f = fresnel_dielectric(c, e);
            assert!((0.0..=1.0).contains(&f), "F({c}, {e}) = {f}");
        }
    }

    #[test]
    fn schlick_endpoints_and_spectral_agreement() {
        let f0 = SampledSpectrum([0.04, 0.5, 0.9, 1.0]);
        let n = fresnel_schlick(f0, 1.0);
        let g = fresnel_schlick(f0, 0.0);
        for i in 0..4 {
            assert!((n[i] - f0[i]).abs() < 1e-7, "normal incidence λ{i}: {}", n[i]);
            assert!((g[i] - 1.0).abs() < 1e-7, "grazing λ{i}: {}", g[i]);
            let s = fresnel_schlick_scalar(f0[i], 0.37);
            assert_eq!(s, fresnel_schlick(f0, 0.37)[i], "scalar vs spectral λ{i}");
        }
        // Schlick vs exact for glass: the largest gap is 0.0357 at cos ≈ 0.088 (computed in
        // f64 offline); 0.04 leaves rounding room, while a wrong exponent (4 or 6) or η = 1.33
        // instead of 1.5 is off by > 0.05 somewhere on this grid.
        for k in 0..=100 {
            let c = k as f32 / 100.0;
            let (a, b) = (fresnel_schlick_scalar(0.04, c), fresnel_dielectric(c, 1.5));
            assert!((a - b).abs() < 0.04, "cos = {c}: Schlick {a} vs exact {b}");
        }
    }
}
