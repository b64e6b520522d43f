//! Surface scattering: microfacet distributions, Fresnel terms and the BSDFs built from them.
//!
//! Convention (shared by every item here): all directions are unit vectors in the local
//! shading frame, +Z = shading normal, and `wo`/`wi` both point *away* from the surface.
//! `eval` returns the BSDF value f (sr⁻¹, no cosine factor), `pdf` the solid-angle density of
//! `sample` (sr⁻¹), and `sample` returns `f`, `wi` and `pdf` that agree with `eval`/`pdf`.
//! This module knows nothing about lights, media or the integrator; callers transform to and
//! from world space with [`crate::math::Frame`].
//!
//! [`Bsdf`] is a closed enum dispatched by `match`; new lobes (dielectric/glass) are added as
//! variants.

mod diffuse;
pub mod fresnel;
mod metal_rough;
pub mod microfacet;

use glam::{Vec2, Vec3};

use crate::spectral::SampledSpectrum;

pub use diffuse::DiffuseBsdf;
pub use fresnel::{f0_from_ior, fresnel_dielectric, fresnel_schlick, fresnel_schlick_scalar};
pub use metal_rough::MetalRoughBsdf;
pub use microfacet::{MAX_ALPHA, MIN_ALPHA, TrowbridgeReitz};

/// Result of sampling a BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// BSDF value f(wo, wi) per wavelength (sr⁻¹, without the cosine).
    pub f: SampledSpectrum,
    /// Sampled incident direction (local frame, unit, pointing away from the surface).
    pub wi: Vec3,
    /// Solid-angle pdf of `wi` (sr⁻¹, > 0), identical for all wavelengths.
    pub pdf: f32,
}

/// Every BSDF the renderer knows (closed set; `match` dispatch, no `dyn`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// Lambertian reflector.
    Diffuse(DiffuseBsdf),
    /// glTF 2.0 metallic-roughness (+ KHR_materials_specular / KHR_materials_ior).
    MetalRough(MetalRoughBsdf),
}

impl Bsdf {
    /// BSDF value f(wo, wi) (sr⁻¹, no cosine); zero if either direction is below the horizon.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        match self {
            Bsdf::Diffuse(b) => b.eval(wo, wi),
            Bsdf::MetalRough(b) => b.eval(wo, wi),
        }
    }

    /// Solid-angle pdf (sr⁻¹) with which [`Self::sample`] returns `wi` given `wo`.
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Bsdf::Diffuse(b) => b.pdf(wo, wi),
            Bsdf::MetalRough(b) => b.pdf(wo, wi),
        }
    }

    /// Sample `wi` given `wo`; `u_lobe ∈ [0,1)` selects a lobe, `u ∈ [0,1)²` the direction.
    /// `None` if no valid direction was produced (e.g. `wo` below the horizon).
    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        match self {
            Bsdf::Diffuse(b) => b.sample(wo, u_lobe, u),
            Bsdf::MetalRough(b) => b.sample(wo, u_lobe, u),
        }
    }
}

impl From<DiffuseBsdf> for Bsdf {
    fn from(b: DiffuseBsdf) -> Self {
        Bsdf::Diffuse(b)
    }
}

impl From<MetalRoughBsdf> for Bsdf {
    fn from(b: MetalRoughBsdf) -> Self {
        Bsdf::MetalRough(b)
    }
}

/// Replace NaN, infinite and negative components by 0 (last-line guard for BSDF values).
#[inline]
pub(crate) fn sanitize_spectrum(s: SampledSpectrum) -> SampledSpectrum {
    s.map(|v| if v.is_finite() && v > 0.0 { v } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enum_forwards_to_variants() {
        let d = DiffuseBsdf { reflectance: SampledSpectrum::splat(0.5) };
        let m = MetalRoughBsdf::new(SampledSpectrum::splat(0.8), 0.3, 0.5);
        let wo = Vec3::new(0.3, 0.2, 0.93).normalize();
        let wi = Vec3::new(-0.5, 0.1, 0.86).normalize();
        for (b, name) in [(Bsdf::from(d), "diffuse"), (Bsdf::from(m), "metal_rough")] {
            let direct = match b {
                Bsdf::Diffuse(x) => (x.eval(wo, wi), x.pdf(wo, wi)),
                Bsdf::MetalRough(x) => (x.eval(wo, wi), x.pdf(wo, wi)),
            };
            assert_eq!((b.eval(wo, wi), b.pdf(wo, wi)), direct, "{name} forwarding");
            let s = b.sample(wo, 0.3, Vec2::new(0.2, 0.7));
            assert!(s.is_some(), "{name} failed to sample from wo = {wo:?}");
        }
    }
}
