//! Surface scattering: microfacet distributions, Fresnel terms and the BSDFs built from them.
//!
//! Convention (shared by every item here): all directions are unit vectors in the local
//! shading frame, +Z = shading normal, and `wo`/`wi` both point *away* from the surface.
//! `eval` returns the BSDF value f (sr⁻¹, no cosine factor), `pdf` the solid-angle density of
//! `sample` (sr⁻¹), and `sample` returns `f`, `wi` and `pdf` that agree with `eval`/`pdf`.
//! This module knows nothing about lights, media or the integrator; callers transform to and
//! from world space with [`crate::math::Frame`].
//!
//! [`Bsdf`] is a closed enum dispatched by `match`.

mod dielectric;
pub mod dielectric_albedo;
mod dielectric_lobe;
mod diffuse;
pub mod fresnel;
pub mod ggx_albedo;
mod metal_rough;
pub mod microfacet;

use glam::{Vec2, Vec3};

use crate::spectral::SampledSpectrum;

pub use dielectric_lobe::{DielectricBsdf, SMOOTH_ALPHA};
pub use diffuse::DiffuseBsdf;
pub use fresnel::{f0_from_ior, fresnel_dielectric, fresnel_schlick, fresnel_schlick_scalar};
pub use metal_rough::MetalRoughBsdf;
pub use microfacet::{MAX_ALPHA, MIN_ALPHA, TrowbridgeReitz};

/// Builds the tabulated albedos that BSDFs would otherwise build on first use: the GGX albedo of the
/// Kulla–Conty metal compensation and of thin rough glass ([`ggx_albedo`], ~1 M lobe evaluations), and the
/// rough-dielectric energy of solid rough glass ([`dielectric_albedo`], ~1 M lobe
/// evaluations over the rayon pool). The Build stage calls this (through
/// [`crate::material::MaterialTable::new`]) for the tables its materials need, so their
/// first use is never inside a render worker: a `LazyLock` whose initialiser runs a
/// parallel loop inside a rayon worker can deadlock the pool (rayon#592, #1251; the worker
/// may steal an outer job that touches the same lock while it waits).
pub fn prepare_albedo_tables(ggx: bool, dielectric: bool) {
    if ggx {
        std::sync::LazyLock::force(&ggx_albedo::GGX_ALBEDO);
    }
    if dielectric {
        std::sync::LazyLock::force(&dielectric_albedo::DIELECTRIC_ALBEDO);
    }
}

/// Result of sampling a BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// BSDF value f(wo, wi) per wavelength (sr⁻¹, without the cosine).
    pub f: SampledSpectrum,
    /// Sampled incident direction (local frame, unit, pointing away from the surface).
    pub wi: Vec3,
    /// Solid-angle pdf of `wi` (sr⁻¹, > 0), identical for all wavelengths; for a delta lobe
    /// (`specular`), the discrete probability of choosing it.
    pub pdf: f32,
    /// A delta lobe (smooth mirror or refraction): no other strategy can produce `wi`, so it
    /// gets no MIS; `f·|cos θi|/pdf` is its weight.
    pub specular: bool,
}

/// Every BSDF the renderer knows (closed set; `match` dispatch, no `dyn`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// Lambertian reflector.
    Diffuse(DiffuseBsdf),
    /// glTF 2.0 metallic-roughness (+ KHR_materials_specular / KHR_materials_ior).
    MetalRough(MetalRoughBsdf),
    /// A dielectric interface (glass; KHR_materials_transmission = 1).
    Dielectric(DielectricBsdf),
    /// Partial transmission: `weight·dielectric + (1 − weight)·surface`.
    Transmissive(TransmissiveBsdf),
}

/// glTF KHR_materials_transmission with a factor below 1 (or a metallic part): the
/// transmission share `weight` is a dielectric interface, the rest the metallic-roughness
/// BRDF. With `weight = t·(1 − m)` for transmission t and metallic m, and the surface's own
/// metallic set to `m/(1 − weight)`, the mixture is exactly the glTF layering
/// `m·metal + (1 − m)·[(1 − t)·dielectric BRDF + t·(dielectric BRDF + BTDF)]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransmissiveBsdf {
    /// The opaque part.
    pub surface: MetalRoughBsdf,
    /// The transmitting part.
    pub dielectric: DielectricBsdf,
    /// Share of the dielectric in (0, 1).
    pub weight: f32,
}

impl TransmissiveBsdf {
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        self.surface.eval(wo, wi) * (1.0 - self.weight) + self.dielectric.eval(wo, wi) * self.weight
    }

    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        (1.0 - self.weight) * self.surface.pdf(wo, wi) + self.weight * self.dielectric.pdf(wo, wi)
    }

    #[inline]
    fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        let w = self.weight;
        let bs = if u_lobe < w {
            let bs = self.dielectric.sample(wo, u_lobe / w, u)?;
            if bs.specular {
                return Some(BsdfSample { f: bs.f * w, pdf: bs.pdf * w, ..bs });
            }
            bs
        } else {
            self.surface.sample(wo, ((u_lobe - w) / (1.0 - w)).min(1.0), u)?
        };
        let pdf = self.pdf(wo, bs.wi);
        (pdf > 0.0).then(|| BsdfSample { f: self.eval(wo, bs.wi), wi: bs.wi, pdf, specular: false })
    }
}

impl Bsdf {
    /// BSDF value f(wo, wi) (sr⁻¹, no cosine); zero if either direction is below the horizon.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        match self {
            Bsdf::Diffuse(b) => b.eval(wo, wi),
            Bsdf::MetalRough(b) => b.eval(wo, wi),
            Bsdf::Dielectric(b) => b.eval(wo, wi),
            Bsdf::Transmissive(b) => b.eval(wo, wi),
        }
    }

    /// Solid-angle pdf (sr⁻¹) with which [`Self::sample`] returns `wi` given `wo`.
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Bsdf::Diffuse(b) => b.pdf(wo, wi),
            Bsdf::MetalRough(b) => b.pdf(wo, wi),
            Bsdf::Dielectric(b) => b.pdf(wo, wi),
            Bsdf::Transmissive(b) => b.pdf(wo, wi),
        }
    }

    /// Sample `wi` given `wo`; `u_lobe ∈ [0,1)` selects a lobe, `u ∈ [0,1)²` the direction.
    /// `None` if no valid direction was produced (e.g. `wo` below the horizon).
    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        match self {
            Bsdf::Diffuse(b) => b.sample(wo, u_lobe, u),
            Bsdf::MetalRough(b) => b.sample(wo, u_lobe, u),
            Bsdf::Dielectric(b) => b.sample(wo, u_lobe, u),
            Bsdf::Transmissive(b) => b.sample(wo, u_lobe, u),
        }
    }

    /// True when every lobe is a delta: next-event estimation cannot contribute.
    #[inline]
    pub fn is_delta(&self) -> bool {
        matches!(self, Bsdf::Dielectric(b) if b.is_smooth())
    }

    /// True when the BSDF can transmit (scatter to the other side of the surface).
    #[inline]
    pub fn transmits(&self) -> bool {
        matches!(self, Bsdf::Dielectric(_) | Bsdf::Transmissive(_))
    }

    /// How much of the BSDF is a narrow lobe, in [0, 1]: 0 for a Lambertian surface, 1
    /// for a mirror-smooth metal. A heuristic for light selection only
    /// ([`crate::lights::defensive_share`]): the specular share (metallic, else half
    /// the specular factor; all of a dielectric interface) times (1 − roughness)².
    #[inline]
    pub fn glossiness(&self) -> f32 {
        let lobe = |alpha: f32| {
            let r = alpha.max(0.0).sqrt().min(1.0);
            (1.0 - r) * (1.0 - r)
        };
        let metal_rough = |b: &MetalRoughBsdf| {
            let spec = b.metallic + (1.0 - b.metallic) * 0.5 * b.specular;
            spec.clamp(0.0, 1.0) * lobe(b.alpha)
        };
        match self {
            Bsdf::Diffuse(_) => 0.0,
            Bsdf::MetalRough(b) => metal_rough(b),
            Bsdf::Dielectric(d) => lobe(d.distrib.alpha_x.max(d.distrib.alpha_y)),
            Bsdf::Transmissive(t) => {
                let d = &t.dielectric;
                t.weight * lobe(d.distrib.alpha_x.max(d.distrib.alpha_y))
                    + (1.0 - t.weight) * metal_rough(&t.surface)
            }
        }
    }

    /// The glossy lobe light selection may steer towards: (sharpness λ, weight w) of a
    /// spherical Gaussian about the mirror direction ([`crate::lights::GlossyLobe`]), or
    /// `None` for diffuse and delta BSDFs. λ = 1/(2α²) for GGX α (the reflected lobe is
    /// about twice as wide as the NDF); w is the specular share: metallic, plus a quarter
    /// of the specular factor of the dielectric part (its Fresnel reflectance at the
    /// grazing views where highlights matter), or all of a rough dielectric interface.
    #[inline]
    pub fn glossy_lobe(&self) -> Option<(f32, f32)> {
        let lobe = |alpha: f32, w: f32| {
            let a2 = (alpha * alpha).max(1e-4);
            let sharpness = (0.5 / a2).min(1e4);
            // Below λ ≈ 1 the Gaussian is no narrower than the cosine lobe.
            (sharpness > 1.0 && w > 0.0).then_some((sharpness, w.clamp(0.0, 1.0)))
        };
        match self {
            Bsdf::Diffuse(_) => None,
            Bsdf::MetalRough(b) => {
                lobe(b.alpha, b.metallic + (1.0 - b.metallic) * 0.25 * b.specular)
            }
            Bsdf::Dielectric(d) if !d.is_smooth() => {
                lobe(d.distrib.alpha_x.max(d.distrib.alpha_y), 1.0)
            }
            Bsdf::Dielectric(_) => None,
            Bsdf::Transmissive(t) => {
                let s = &t.surface;
                lobe(s.alpha, s.metallic + (1.0 - s.metallic) * 0.25 * s.specular)
            }
        }
    }

    /// The IOR ratio η' a refraction from `wo` into the other side crosses (the side of
    /// `wi` over the side of `wo`), 1 when nothing bends (thin walls, no interface, opaque
    /// BSDFs). Radiance scales by 1/η'² through the interface, so Russian roulette divides
    /// that back out (PBR 4e §14.1.2, `etaScale`).
    #[inline]
    pub fn refraction_eta(&self, wo: Vec3) -> f32 {
        let d = match self {
            Bsdf::Dielectric(d) => d,
            Bsdf::Transmissive(t) => &t.dielectric,
            _ => return 1.0,
        };
        if d.thin || !(d.eta > 0.0) {
            return 1.0;
        }
        if wo.z > 0.0 { d.eta } else { 1.0 / d.eta }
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
                _ => unreachable!("only the two opaque variants are listed"),
            };
            assert_eq!((b.eval(wo, wi), b.pdf(wo, wi)), direct, "{name} forwarding");
            let s = b.sample(wo, 0.3, Vec2::new(0.2, 0.7));
            assert!(s.is_some(), "{name} failed to sample from wo = {wo:?}");
        }
    }
}
