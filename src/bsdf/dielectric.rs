//! Dielectric interfaces (glass, water; glTF KHR_materials_transmission + KHR_materials_ior):
//! smooth (Fresnel-weighted specular reflection and refraction) and rough (the GGX microfacet
//! BSDF of Walter, Marschner, Li & Torrance 2007, "Microfacet Models for Refraction through
//! Rough Surfaces", eqs. 20–21 and 38–41, with visible-normal sampling), plus the thin-walled
//! variant glTF prescribes when a transmissive material has no KHR_materials_volume.
//!
//! Rough solid interfaces are energy-compensated by albedo scaling (Turquin 2019): the
//! lobe is divided by its own single-scattering energy E(μo, α, η) from
//! [`super::dielectric_albedo`], so the light lost to microfacet inter-reflections comes
//! back with the first bounce's shape and R/T split.
//!
//! Frame: +Z is the shading normal on the side of the *outside* medium as far as `eta` is
//! concerned: `eta = n_below / n_above` is the relative index of refraction across the
//! interface for light going from +Z into −Z. Directions on either side are accepted.
//!
//! Radiance, not importance, is transported: refraction scales radiance by `1/η²` (Veach
//! 1997 §5.2), so a furnace seen through glass stays at 1 after entering and leaving.
//!
//! Delta lobes (smooth interfaces) are returned with `specular = true`, `f` such that
//! `f·|cos θi|/pdf` is the lobe's weight, and `pdf` the discrete lobe probability; their
//! `eval`/`pdf` are 0 (no other strategy can produce them).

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

    /// BSDF value (sr⁻¹, no cosine) for `wo → wi`; 0 for smooth interfaces.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if self.is_smooth() {
            return SampledSpectrum::ZERO;
        }
        match self.lobe(wo, wi) {
            Some((f, _)) => f,
            None => SampledSpectrum::ZERO,
        }
    }

    /// Solid-angle pdf of [`Self::sample`] producing `wi`; 0 for smooth interfaces.
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_smooth() {
            return 0.0;
        }
        // The energy compensation scales f only; the pdf is the single-scattering one.
        self.lobe_raw(wo, wi).map_or(0.0, |(_, p)| p)
    }

    /// Energy compensation of a rough interface for `wo`: `1/E`, with E the
    /// single-scattering energy (albedo scaling, Turquin 2019). Solid: E from
    /// [`super::dielectric_albedo`]. Thin-walled: every microfacet returns R' + T' = 1, so E
    /// is the F = 1 GGX albedo of [`super::ggx_albedo`].
    #[inline]
    fn compensation(&self, wo: Vec3) -> f32 {
        if self.thin {
            let e = super::ggx_albedo::GGX_ALBEDO.e(wo.z.abs(), self.distrib.alpha_x);
            return 1.0 / e.max(0.25);
        }
        let eta = if wo.z > 0.0 { self.eta } else { 1.0 / self.eta };
        let e =
            super::dielectric_albedo::DIELECTRIC_ALBEDO.e(wo.z.abs(), self.distrib.alpha_x, eta);
        // E ≥ 0.30 everywhere on the table's range (worst: inside, grazing, α = 1); the
        // floor only guards a corrupt lookup against an unbounded scale.
        1.0 / e.max(0.25)
    }

    /// f and pdf of a rough interface for the pair (`wo`, `wi`), energy-compensated.
    #[inline]
    fn lobe(&self, wo: Vec3, wi: Vec3) -> Option<(SampledSpectrum, f32)> {
        self.lobe_raw(wo, wi).map(|(f, pdf)| (f * self.compensation(wo), pdf))
    }

    /// f and pdf of a rough interface for the pair (`wo`, `wi`), single scattering only.
    fn lobe_raw(&self, wo: Vec3, wi: Vec3) -> Option<(SampledSpectrum, f32)> {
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

    /// Sample `wi`: reflection with the (microfacet) Fresnel probability, otherwise
    /// refraction (or straight transmission when thin-walled). `u_lobe` picks the lobe, `u`
    /// the microfacet normal.
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        self.sample_with(wo, u_lobe, u, true)
    }

    /// [`Self::sample`] of the single-scattering lobe (no energy compensation), for the
    /// albedo table.
    pub(crate) fn sample_uncompensated(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
    ) -> Option<BsdfSample> {
        self.sample_with(wo, u_lobe, u, false)
    }

    fn sample_with(&self, wo: Vec3, u_lobe: f32, u: Vec2, compensate: bool) -> Option<BsdfSample> {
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
        let (fv, pdf) = if compensate { self.lobe(wo, wi)? } else { self.lobe_raw(wo, wi)? };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Sampler;

    /// Directional albedo (reflection + transmission) E[f|cos|/pdf] over `n` samples.
    fn albedo(b: &DielectricBsdf, wo: Vec3, n: u32) -> f32 {
        let mut sum = 0.0f64;
        for i in 0..n {
            let mut s = Sampler::new(3, 4, i, 9);
            let (ul, u) = (s.next_1d(), s.next_2d());
            if let Some(bs) = b.sample(wo, ul, u) {
                sum += (bs.f[0] * bs.wi.z.abs() / bs.pdf) as f64;
            }
        }
        (sum / n as f64) as f32
    }

    fn dir(theta: f32) -> Vec3 {
        Vec3::new(theta.sin(), 0.0, theta.cos())
    }

    #[test]
    fn smooth_interface_conserves_energy_in_importance_units() {
        // Radiance scaling makes the plain albedo η-dependent; multiplied back by η'² for the
        // transmitted part, reflection + transmission is exactly 1 (Fresnel).
        let b = DielectricBsdf::new(1.5, 0.0, SampledSpectrum::ONE, false);
        for theta in [0.0f32, 0.5, 1.0, 1.4] {
            for wo in [dir(theta), -dir(theta)] {
                let mut e = 0.0;
                for i in 0..200 {
                    let bs = b.sample(wo, (i as f32 + 0.5) / 200.0, Vec2::ZERO).unwrap();
                    let w = bs.f[0] * bs.wi.z.abs() / bs.pdf;
                    let eta_i = if wo.z > 0.0 { 1.5 } else { 1.0 / 1.5 };
                    e += if bs.wi.z * wo.z < 0.0 { w * eta_i * eta_i } else { w };
                }
                assert!((e / 200.0 - 1.0).abs() < 1e-4, "θ {theta} wo {wo}: {}", e / 200.0);
            }
        }
    }

    /// Single-scattering GGX albedo at normal incidence, independently of the VNDF code:
    /// sample m ∝ D(m)·cos θm by Walter et al. eq. 35 (tan²θm = α²u/(1 − u)), reflect, and
    /// average G₂ (the estimator's weight at normal incidence).
    fn ggx_albedo_normal_incidence(alpha: f64) -> f64 {
        let n = 200_000;
        let mut sum = 0.0;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64;
            let t2 = alpha * alpha * u / (1.0 - u);
            let cm = 1.0 / (1.0 + t2).sqrt();
            let ci = 2.0 * cm * cm - 1.0;
            if ci <= 0.0 {
                continue;
            }
            let ti2 = (1.0 - ci * ci) / (ci * ci);
            let lambda = 0.5 * (-1.0 + (1.0 + alpha * alpha * ti2).sqrt());
            sum += 1.0 / (1.0 + lambda);
        }
        sum / n as f64
    }

    #[test]
    fn thin_slab_albedo() {
        // Smooth: the slab's reflectance and transmittance sum to 1 exactly at any angle.
        let smooth = DielectricBsdf::new(1.5, 0.0, SampledSpectrum::ONE, true);
        for theta in [0.1f32, 0.8, 1.3] {
            let a = albedo(&smooth, dir(theta), 2_000);
            assert!((a - 1.0).abs() < 1e-4, "smooth θ {theta}: albedo {a}");
        }
        // Rough: the thin wall mirrors its reflection lobe to the far side, so its single-
        // scattering albedo is the F = 1 GGX albedo (0.877 at α = 0.3, checked here against
        // an independent estimate), and the compensation divides exactly that out: albedo 1.
        // 1 % covers both estimates' noise and the albedo table's lookup error.
        for alpha in [0.05f32, 0.3, 0.8] {
            let b = DielectricBsdf::new(1.5, alpha, SampledSpectrum::ONE, true);
            let raw = {
                let mut sum = 0.0f64;
                let n = 50_000;
                for i in 0..n {
                    let mut s = Sampler::new(3, 4, i, 9);
                    let (ul, u) = (s.next_1d(), s.next_2d());
                    if let Some(bs) = b.sample_uncompensated(Vec3::Z, ul, u) {
                        sum += (bs.f[0] * bs.wi.z.abs() / bs.pdf) as f64;
                    }
                }
                sum / n as f64
            };
            let want = ggx_albedo_normal_incidence(alpha as f64);
            assert!((raw - want).abs() < 0.01, "α {alpha}: single scattering {raw}, GGX {want}");
            let a = albedo(&b, Vec3::Z, 50_000) as f64;
            assert!((a - 1.0).abs() < 0.01, "α {alpha}: compensated albedo {a}");
            for theta in [0.6f32, 1.3] {
                let a = albedo(&b, dir(theta), 50_000) as f64;
                assert!((a - 1.0).abs() < 0.015, "α {alpha}, θ {theta}: compensated albedo {a}");
            }
        }
    }

    #[test]
    fn rough_sample_matches_eval_and_pdf() {
        let b = DielectricBsdf::new(1.5, 0.2, SampledSpectrum::splat(0.9), false);
        for wo in [dir(0.3), dir(1.2), -dir(0.4), -dir(1.0)] {
            for i in 0..500 {
                let mut s = Sampler::new(1, 1, i, 5);
                let Some(bs) = b.sample(wo, s.next_1d(), s.next_2d()) else { continue };
                let (f, p) = (b.eval(wo, bs.wi), b.pdf(wo, bs.wi));
                assert!((p - bs.pdf).abs() <= 1e-3 * p.max(1e-3), "pdf {p} vs {}", bs.pdf);
                assert!((f[0] - bs.f[0]).abs() <= 1e-3 * f[0].max(1e-3), "f {f:?} vs {:?}", bs.f);
            }
        }
    }

    #[test]
    fn eta_one_passes_straight_through() {
        let b = DielectricBsdf::new(1.0, 0.5, SampledSpectrum::ONE, false);
        let wo = dir(0.7);
        let bs = b.sample(wo, 0.5, Vec2::splat(0.3)).unwrap();
        assert!(bs.specular && (bs.wi + wo).length() < 1e-6);
    }
}
