//! The single-scattering lobe of a dielectric interface: the [`DielectricBsdf`] data,
//! Fresnel-weighted reflection and refraction through GGX microfacets (Walter et al. 2007,
//! eqs. 20–21 and 38–41) and through smooth or thin-walled interfaces, with no energy
//! compensation. It is what [`super::dielectric_albedo`] integrates; `dielectric.rs` adds
//! the compensation (dividing by that integral) and the public `eval`/`pdf`/`sample`. See
//! `dielectric.rs` for the frame and radiance conventions.

use glam::{Vec2, Vec3};

use super::fresnel::fresnel_dielectric;
use super::microfacet::TrowbridgeReitz;
use super::{BsdfSample, sanitize_spectrum};
use crate::spectral::SampledSpectrum;

/// α at or below which an interface is treated as perfectly smooth (delta lobes): the GGX
/// lobe is then narrower than f32 direction precision near the poles matters for, and its
/// pdf values overflow light-sampling MIS (PBR 4e §9.6.1 uses the same threshold).
pub const SMOOTH_ALPHA: f32 = 1e-3;

/// A dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricBsdf {
    /// Relative IOR `n_below / n_above` (> 0; 1 = no interface, light passes straight).
    pub eta: f32,
    /// Microfacet roughness (α ≤ [`SMOOTH_ALPHA`]: smooth).
    pub distrib: TrowbridgeReitz,
    /// Transmission tint per wavelength in [0, 1] (glTF: the base colour).
    pub tint: SampledSpectrum,
    /// Thin-walled: the surface is an infinitely thin slab (no refraction of the ray's
    /// direction; internal reflections summed in closed form).
    pub thin: bool,
}

/// Reflect `wo` about the unit normal `n`.
#[inline]
fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * wo.dot(n) * n - wo
}

/// Refract `wo` through the interface with unit normal `n` (on `wo`'s side) and relative
/// IOR `eta` (transmitted side over incident side): `None` under total internal reflection.
#[inline]
fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(n);
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo / eta + (cos_i / eta - cos_t) * n).normalize_or_zero())
}

/// Thin slab: reflectance and transmittance with all internal bounces summed,
/// `R' = R + T²R/(1 − R²)`, `T' = 1 − R'` (a geometric series over the two faces; no
/// absorption inside the slab).
#[inline]
fn thin_slab(r: f32) -> (f32, f32) {
    let t = 1.0 - r;
    let r2 = if r < 1.0 { r + t * t * r / (1.0 - r * r) } else { 1.0 };
    (r2.clamp(0.0, 1.0), (1.0 - r2).clamp(0.0, 1.0))
}
impl DielectricBsdf {
    /// Interface of relative IOR `eta` (clamped to [1e-3, 1e3]; NaN → 1.5), roughness α
    /// (GGX, `roughness²` in glTF), tint in [0, 1] and thin-walled flag.
    pub fn new(eta: f32, alpha: f32, tint: SampledSpectrum, thin: bool) -> Self {
        let eta = if eta.is_nan() { 1.5 } else { eta.clamp(1e-3, 1e3) };
        let tint = tint.map(|v| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 });
        Self { eta, distrib: TrowbridgeReitz::isotropic(alpha), tint, thin }
    }

    /// True when every lobe is a delta (no `eval`/`pdf`; next-event estimation is useless).
    #[inline]
    pub fn is_smooth(&self) -> bool {
        self.eta == 1.0 || self.distrib.alpha_x.max(self.distrib.alpha_y) <= SMOOTH_ALPHA
    }

    /// f and pdf of a rough interface for the pair (`wo`, `wi`), single scattering only.
    pub(super) fn lobe_raw(&self, wo: Vec3, wi: Vec3) -> Option<(SampledSpectrum, f32)> {
        let (co, ci) = (wo.z, wi.z);
        if co == 0.0 || ci == 0.0 {
            return None;
        }
        let reflect_side = co * ci > 0.0;
        if self.thin {
            // Thin slab: transmission is the mirror image of reflection through the plane.
            let wi_r = if reflect_side { wi } else { Vec3::new(wi.x, wi.y, -wi.z) };
            let (wo_u, wi_u) = if co > 0.0 { (wo, wi_r) } else { (-wo, -wi_r) };
            let wm = (wo_u + wi_u).normalize_or_zero();
            if !(wm.z > 0.0) {
                return None;
            }
            let (r, t) = thin_slab(fresnel_dielectric(wo_u.dot(wm), self.eta));
            let spec = self.distrib.d(wm) * self.distrib.g(wo_u, wi_u)
                / (4.0 * wo_u.z.abs() * wi_u.z.abs());
            let base = self.distrib.pdf(wo_u, wm) / (4.0 * wo_u.dot(wm).abs());
            let total = r + t;
            if !(total > 0.0) {
                return None;
            }
            return Some(if reflect_side {
                (SampledSpectrum::splat(spec * r), base * r / total)
            } else {
                (sanitize_spectrum(self.tint * (spec * t)), base * t / total)
            });
        }
        // Generalised half vector (Walter et al. eq. 16): etap is the IOR ratio of wi's side
        // over wo's side.
        let etap = if reflect_side {
            1.0
        } else if co > 0.0 {
            self.eta
        } else {
            1.0 / self.eta
        };
        let mut wm = wi * etap + wo;
        if wm.length_squared() == 0.0 {
            return None;
        }
        wm = wm.normalize();
        if wm.z < 0.0 {
            wm = -wm;
        }
        // Back-facing microfacets contribute nothing.
        if wm.dot(wi) * ci < 0.0 || wm.dot(wo) * co < 0.0 {
            return None;
        }
        let f = fresnel_dielectric(wo.dot(wm), self.eta);
        let (r, t) = (f, 1.0 - f);
        let d = self.distrib.d(wm);
        let g = self.distrib.g(wo, wi);
        if reflect_side {
            let val = d * g * r / (4.0 * co.abs() * ci.abs());
            let pdf = self.distrib.pdf(wo, wm) / (4.0 * wo.dot(wm).abs()) * r / (r + t);
            return Some((SampledSpectrum::splat(val), pdf));
        }
        let denom = wi.dot(wm) + wo.dot(wm) / etap;
        let denom2 = denom * denom;
        if !(denom2 > 0.0) {
            return None;
        }
        // Walter et al. eq. 21, radiance form (÷ η'²).
        let val = d * g * t * (wi.dot(wm) * wo.dot(wm)).abs()
            / (ci.abs() * co.abs() * denom2)
            / (etap * etap);
        let dwm_dwi = wi.dot(wm).abs() / denom2;
        let pdf = self.distrib.pdf(wo, wm) * dwm_dwi * t / (r + t);
        Some((sanitize_spectrum(self.tint * val), pdf))
    }

    /// `sample` of the single-scattering lobe (no energy compensation), for the
    /// albedo table.
    pub(crate) fn sample_uncompensated(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
    ) -> Option<BsdfSample> {
        self.sample_with(wo, u_lobe, u, Self::lobe_raw)
    }

    /// Samples `wi` as [`Self::sample`] does and weighs it with `lobe` (f and pdf of the
    /// pair): the compensated lobe for rendering, [`Self::lobe_raw`] for the albedo table.
    #[inline]
    pub(super) fn sample_with(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
        lobe: impl Fn(&Self, Vec3, Vec3) -> Option<(SampledSpectrum, f32)>,
    ) -> Option<BsdfSample> {
        if wo.z == 0.0 || !wo.is_finite() {
            return None;
        }
        if self.is_smooth() {
            return self.sample_smooth(wo, u_lobe);
        }
        let wm = self.distrib.sample_wm(wo, u);
        // wm is in the upper hemisphere; orient it towards wo for the lobe choice.
        let n = if wo.z < 0.0 { -wm } else { wm };
        let cos_o = wo.dot(n);
        if !(cos_o > 0.0) {
            return None;
        }
        let f = fresnel_dielectric(wo.dot(wm), self.eta);
        let (r, t) = if self.thin { thin_slab(f) } else { (f, 1.0 - f) };
        let reflect_lobe = u_lobe < r / (r + t);
        let wi = if reflect_lobe {
            reflect(wo, n)
        } else if self.thin {
            let w = reflect(wo, n);
            Vec3::new(w.x, w.y, -w.z)
        } else {
            // Relative IOR seen from wo's side.
            let eta_i = if wo.z > 0.0 { self.eta } else { 1.0 / self.eta };
            refract(wo, n, eta_i)?
        };
        // The sampled direction must land on the side its lobe is for.
        if reflect_lobe != (wi.z * wo.z > 0.0) || wi.z == 0.0 {
            return None;
        }
        let (fv, pdf) = lobe(self, wo, wi)?;
        if !(pdf > 0.0) || !pdf.is_finite() {
            return None;
        }
        Some(BsdfSample { f: fv, wi, pdf, specular: false })
    }

    /// Delta reflection / transmission of a smooth interface.
    fn sample_smooth(&self, wo: Vec3, u_lobe: f32) -> Option<BsdfSample> {
        let f = fresnel_dielectric(wo.z, self.eta);
        let (r, t) = if self.thin || self.eta == 1.0 { thin_slab(f) } else { (f, 1.0 - f) };
        let total = r + t;
        if !(total > 0.0) {
            return None;
        }
        if u_lobe < r / total {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            let pdf = r / total;
            return Some(BsdfSample {
                f: SampledSpectrum::splat(r / wi.z.abs()),
                wi,
                pdf,
                specular: true,
            });
        }
        let pdf = t / total;
        if self.thin || self.eta == 1.0 {
            let wi = -wo;
            return Some(BsdfSample {
                f: sanitize_spectrum(self.tint * (t / wi.z.abs())),
                wi,
                pdf,
                specular: true,
            });
        }
        let n = if wo.z > 0.0 { Vec3::Z } else { -Vec3::Z };
        let eta_i = if wo.z > 0.0 { self.eta } else { 1.0 / self.eta };
        let wi = refract(wo, n, eta_i)?;
        if !(wi.z * wo.z < 0.0) {
            return None;
        }
        // Radiance scaling 1/η'² with η' the IOR ratio of wi's side over wo's side.
        let scale = t / (eta_i * eta_i) / wi.z.abs();
        Some(BsdfSample { f: sanitize_spectrum(self.tint * scale), wi, pdf, specular: true })
    }
}
