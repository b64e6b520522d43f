//! The Lambertian BSDF f = R/π, sampled with a cosine-weighted hemisphere.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use super::{BsdfSample, sanitize_spectrum};
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectral::SampledSpectrum;

/// Lambertian (ideal diffuse) reflector (Lambert 1760; PBR 4e §9.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffuseBsdf {
    /// Hemispherical reflectance R per wavelength, `[0, 1]` for energy conservation
    /// (negative/NaN components evaluate as 0).
    pub reflectance: SampledSpectrum,
}

impl DiffuseBsdf {
    /// f = R/π when both directions are above the horizon, else 0.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return SampledSpectrum::ZERO;
        }
        sanitize_spectrum(self.reflectance * FRAC_1_PI)
    }

    /// Cosine pdf `cosθi/π` (0 unless both directions are above the horizon).
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if !(wo.z > 0.0) {
            return 0.0;
        }
        cosine_hemisphere_pdf(wi.z)
    }

    /// Cosine-weighted sample; `u_lobe` is unused (single lobe).
    #[inline]
    pub fn sample(&self, wo: Vec3, _u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if !(wo.z > 0.0) {
            return None;
        }
        let wi = sample_cosine_hemisphere(u);
        let pdf = self.pdf(wo, wi);
        if !(pdf > 0.0) {
            return None;
        }
        Some(BsdfSample { f: self.eval(wo, wi), wi, pdf, specular: false })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambert_sample_weight_is_reflectance() {
        let r = SampledSpectrum([0.2, 0.5, 0.9, 1.0]);
        let b = DiffuseBsdf { reflectance: r };
        let wo = Vec3::new(0.1, 0.2, 0.97).normalize();
        for k in 0..64 {
            let u = Vec2::new((k % 8) as f32 / 8.0 + 0.03, (k / 8) as f32 / 8.0 + 0.05);
            let Some(s) = b.sample(wo, 0.5, u) else {
                panic!("sample failed for u = {u:?}");
            };
            let w = s.f * s.wi.z / s.pdf;
            for i in 0..4 {
                // f·cos/pdf = (R/π)·cos/(cos/π) = R up to two roundings.
                assert!(
                    (w[i] - r[i]).abs() < 1e-5,
                    "u = {u:?} λ{i}: weight {} vs R {}",
                    w[i],
                    r[i]
                );
            }
        }
        assert!(b.sample(-wo, 0.5, Vec2::splat(0.5)).is_none(), "wo below must fail");
        assert!(b.eval(wo, -wo).is_black(), "wi below must evaluate to 0");
    }
}
