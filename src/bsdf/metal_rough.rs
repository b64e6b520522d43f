//! The glTF 2.0 metallic-roughness BRDF (glTF 2.0 specification, Appendix B "BRDF
//! Implementation"), extended with KHR_materials_specular and KHR_materials_ior.
//!
//! Model (Appendix B.3.5–B.3.6 and the KHR_materials_specular "Implementation" section):
//! ```text
//! S        = D(h) · G₂(wo, wi) / (4 |n·wo| |n·wi|)          specular_brdf(α), GGX + Smith
//! metal    = S · (F0m + (1 − F0m)(1 − |wo·h|)^5),  F0m = base_color      conductor_fresnel
//! F_d      = F0d + (1 − F0d)(1 − |wo·h|)^5,
//!            F0d = min(((ior − 1)/(ior + 1))² · specular_color, 1)
//! dielec.  = specular · F_d · S + W_d · base_color/π
//! W_d      = (1 − specular·F_d(cosθo)) (1 − specular·F_d(cosθi)) / (1 − specular·F̄_d)
//! f        = mix(dielectric, metal, metallic)
//! ```
//! **Deviation from the appendix (on purpose).** The appendix's `fresnel_mix` weights the
//! diffuse term by `1 − F(wo·h)`, evaluated at the half vector of the *diffuse* directions
//! (where F is small), while the specular lobe sees the grazing Fresnel: a dielectric with
//! base colour 1 then reflects up to 1.9× the incident energy at grazing view (measured
//! here: albedo ≈ 1.09 at θo = 1.2 rad, ≈ 1.9 at 1.56 rad). A path tracer turns that into
//! bright rims and a failed furnace test, so the diffuse weight uses the reciprocal form
//! `W_d` above, in the spirit of Ashikhmin & Shirley 2000 ("An Anisotropic Phong BRDF
//! Model", §3): its diffuse albedo is exactly `1 − specular·F_d(cosθo)` (F̄_d is the cosine-
//! weighted hemispherical average of Schlick's F), so specular + diffuse ≤ 1 wherever the
//! specular albedo is below its Fresnel value. At normal incidence it matches the appendix
//! to first order (W_d ≈ 1 − F0); it is symmetric in (wo, wi).
//!
//! Other approximations:
//! * the KHR_materials_specular formula scales the diffuse term by `1 − specular·max(F_d)`
//!   (maximum over RGB). In a spectral renderer the maximum over the 4 carried wavelengths
//!   would make the diffuse colour depend on which wavelengths were sampled, so the weight is
//!   applied per wavelength. Both agree when `specular_color` is grey;
//! * multiple scattering: single-scattering GGX loses the light that bounces between
//!   microfacets more than once (a white metal keeps only E(μ) ≈ 0.31 at α = 1, normal
//!   incidence). The metal lobe adds Kulla & Conty's 2017 compensation lobe
//!   `F_ms · (1 − E(μo))(1 − E(μi)) / (π (1 − E_avg))` with
//!   `F_ms = F̄² E_avg / (1 − F̄ (1 − E_avg))` (their eq. for coloured conductors; F̄ the
//!   hemispherical average of Schlick's F with F0 = base colour), from the tabulated albedo
//!   in [`super::ggx_albedo`]: a white rough metal's furnace albedo is 1. The dielectric
//!   coat's specular lobe is not compensated (its Fresnel is ~0.04, so its loss is ≤ 2.5 %).
//!
//! Importance sampling: a specular (GGX visible normals, Heitz 2018) and a diffuse (cosine)
//! lobe, chosen with probability [`MetalRoughBsdf::specular_probability`]; the returned pdf is
//! the one-sample mixture pdf, so it is valid for MIS with light sampling.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use super::fresnel::{f0_from_ior, fresnel_schlick};
use super::ggx_albedo::GGX_ALBEDO;
use super::microfacet::TrowbridgeReitz;
use super::{BsdfSample, sanitize_spectrum};
use crate::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::spectral::SampledSpectrum;

/// Lobe-selection probabilities are kept in `[MIN_LOBE_PROB, 1 − MIN_LOBE_PROB]` whenever
/// both lobes can contribute: the Fresnel estimate at the macro-normal is only a heuristic,
/// and this bounds the variance penalty of a bad guess to 1/0.05 = 20×.
const MIN_LOBE_PROB: f32 = 0.05;

/// glTF metallic-roughness material evaluated at one shading point.
///
/// All parameters are sanitised on use (clamped to their ranges, NaN → the neutral end), so
/// any field values are safe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetalRoughBsdf {
    /// `baseColor` per wavelength, `[0, 1]`: diffuse albedo of the dielectric part and F0 of
    /// the metal part.
    pub base_color: SampledSpectrum,
    /// `metallic` factor, `[0, 1]` (0 = dielectric, 1 = metal).
    pub metallic: f32,
    /// GGX α = roughness², `[1e-4, 1]` (clamped by [`TrowbridgeReitz::isotropic`]).
    pub alpha: f32,
    /// KHR_materials_specular `specularFactor`, `[0, 1]` (default 1).
    pub specular: f32,
    /// KHR_materials_specular `specularColorFactor` per wavelength, `≥ 0` (default 1).
    pub specular_color: SampledSpectrum,
    /// KHR_materials_ior, relative IOR of the dielectric, `> 0` (glTF default 1.5).
    pub ior: f32,
}

/// Sanitised parameters used by `eval`/`pdf`/`sample`.
struct Params {
    base: SampledSpectrum,
    metallic: f32,
    specular: f32,
    f0_dielectric: SampledSpectrum,
    distrib: TrowbridgeReitz,
    /// GGX α (clamped), for the albedo table.
    alpha: f32,
    /// Kulla–Conty metal compensation: `F_ms / (π (1 − E_avg))` per wavelength, zero when
    /// there is nothing to compensate (no metal, or a lobe so smooth that E_avg ≈ 1).
    ms_scale: SampledSpectrum,
}

/// Cosine-weighted hemispherical average of Schlick's Fresnel,
/// `F̄ = 2∫₀¹ F(μ) μ dμ = F0 + (1 − F0)/21` (the integral of `2(1 − μ)⁵μ` is 2·B(2, 6) = 1/21).
#[inline]
fn schlick_hemispherical_average(f0: SampledSpectrum) -> SampledSpectrum {
    f0 + (SampledSpectrum::ONE - f0) * (1.0 / 21.0)
}

#[inline]
fn clamp01(x: f32) -> f32 {
    if x > 0.0 { x.min(1.0) } else { 0.0 }
}

impl MetalRoughBsdf {
    /// A glTF core material: `roughness` is the perceptual roughness (α = roughness²), with the
    /// extension defaults `specular = 1`, `specular_color = 1`, `ior = 1.5`.
    #[inline]
    pub fn new(base_color: SampledSpectrum, metallic: f32, roughness: f32) -> Self {
        Self {
            base_color,
            metallic,
            alpha: roughness * roughness,
            specular: 1.0,
            specular_color: SampledSpectrum::ONE,
            ior: 1.5,
        }
    }

    #[inline]
    fn params(&self) -> Params {
        let ior = if self.ior > 0.0 && self.ior.is_finite() { self.ior } else { 1.5 };
        let spec_color =
            self.specular_color.map(|v| if v > 0.0 && v.is_finite() { v } else { 0.0 });
        let base = self.base_color.map(clamp01);
        let metallic = clamp01(self.metallic);
        let distrib = TrowbridgeReitz::isotropic(self.alpha);
        let alpha = distrib.alpha_x;
        let mut ms_scale = SampledSpectrum::ZERO;
        if metallic > 0.0 {
            let e_avg = GGX_ALBEDO.e_avg(alpha);
            // Below 1e-4 of lost energy the lobe is a mirror: nothing to add (and the
            // normalisation 1/(1 − E_avg) would amplify table noise).
            if 1.0 - e_avg > 1e-4 {
                let f_avg = schlick_hemispherical_average(base);
                let f_ms =
                    (f_avg * f_avg * e_avg).safe_div(SampledSpectrum::ONE - f_avg * (1.0 - e_avg));
                ms_scale = f_ms * (FRAC_1_PI / (1.0 - e_avg));
            }
        }
        Params {
            base,
            metallic,
            specular: clamp01(self.specular),
            f0_dielectric: (spec_color * f0_from_ior(ior)).map(|v| v.min(1.0)),
            distrib,
            alpha,
            ms_scale,
        }
    }

    /// Probability of sampling the specular (VNDF) lobe for outgoing `wo`, in `[0, 1]`.
    ///
    /// Heuristic: the lobes' weights with the Fresnel terms evaluated at the macro-normal,
    /// `w_s = metallic·avg F_m(cosθo) + (1 − metallic)·specular·avg F_d(cosθo)` and
    /// `w_d = (1 − metallic)·avg((1 − specular·F_d(cosθo))·base_color)`, averaged over the
    /// wavelengths so the pdf is the same for all of them; `p = w_s/(w_s + w_d)`, clamped to
    /// `[0.05, 0.95]` unless one weight is exactly 0.
    #[inline]
    pub fn specular_probability(&self, wo: Vec3) -> f32 {
        self.specular_probability_with(&self.params(), wo)
    }

    #[inline]
    fn specular_probability_with(&self, p: &Params, wo: Vec3) -> f32 {
        let c = clamp01(wo.z);
        let fm = fresnel_schlick(p.base, c);
        let fd = fresnel_schlick(p.f0_dielectric, c);
        let ws = p.metallic * fm.average() + (1.0 - p.metallic) * p.specular * fd.average();
        // The cosine lobe also samples the metal's multiple-scattering lobe, whose albedo is
        // π·ms_scale·(1 − E(μo))·(1 − E_avg).
        let w_ms = if p.ms_scale.is_black() {
            0.0
        } else {
            let lost = (1.0 - GGX_ALBEDO.e(c, p.alpha)) * (1.0 - GGX_ALBEDO.e_avg(p.alpha));
            p.metallic * p.ms_scale.average() * std::f32::consts::PI * lost
        };
        let wd = (1.0 - p.metallic) * ((SampledSpectrum::ONE - fd * p.specular) * p.base).average()
            + w_ms;
        if !(ws > 0.0) {
            0.0
        } else if !(wd > 0.0) {
            1.0
        } else {
            (ws / (ws + wd)).clamp(MIN_LOBE_PROB, 1.0 - MIN_LOBE_PROB)
        }
    }

    /// BRDF value f(wo, wi) per wavelength (sr⁻¹, no cosine). Zero if either direction is at or
    /// below the horizon. Never negative or NaN.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        self.eval_with(&self.params(), wo, wi)
    }

    #[inline]
    fn eval_with(&self, p: &Params, wo: Vec3, wi: Vec3) -> SampledSpectrum {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return SampledSpectrum::ZERO;
        }
        let Some(h) = (wo + wi).try_normalize() else {
            return SampledSpectrum::ZERO;
        };
        let voh = clamp01(wo.dot(h));
        // specular_brdf(α) = V·D (Appendix B.3.2–B.3.4), V = G₂/(4|n·l||n·v|).
        let s = p.distrib.d(h) * p.distrib.visibility(wo, wi);
        let metal = fresnel_schlick(p.base, voh) * s;
        let fd = fresnel_schlick(p.f0_dielectric, voh) * p.specular;
        // Energy-conserving diffuse weight (module docs): (1 − F(μo))(1 − F(μi)) / (1 − F̄).
        let one = SampledSpectrum::ONE;
        let fo = fresnel_schlick(p.f0_dielectric, clamp01(wo.z)) * p.specular;
        let fi = fresnel_schlick(p.f0_dielectric, clamp01(wi.z)) * p.specular;
        let f_avg = schlick_hemispherical_average(p.f0_dielectric) * p.specular;
        let diffuse_weight = ((one - fo) * (one - fi)).safe_div(one - f_avg);
        let dielectric = diffuse_weight * p.base * FRAC_1_PI + fd * s;
        let metal = if p.ms_scale.is_black() {
            metal
        } else {
            let lost_o = 1.0 - GGX_ALBEDO.e(wo.z, p.alpha);
            let lost_i = 1.0 - GGX_ALBEDO.e(wi.z, p.alpha);
            metal + p.ms_scale * (lost_o * lost_i)
        };
        sanitize_spectrum(dielectric * (1.0 - p.metallic) + metal * p.metallic)
    }

    /// Mixture pdf (sr⁻¹) of [`Self::sample`]:
    /// `p_s · D_wo(h)/(4 wo·h) + (1 − p_s) · cosθi/π` (the reflection Jacobian
    /// `dωm/dωi = 1/(4 wo·h)`, Walter 2007 eq. 14). Zero if either direction is below the
    /// horizon. Independent of wavelength.
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let p = self.params();
        self.pdf_with(&p, self.specular_probability_with(&p, wo), wo, wi)
    }

    /// [`Self::pdf`] with the parameters and the specular probability for `wo` known.
    #[inline]
    fn pdf_with(&self, p: &Params, ps: f32, wo: Vec3, wi: Vec3) -> f32 {
        if !(wo.z > 0.0 && wi.z > 0.0) {
            return 0.0;
        }
        let Some(h) = (wo + wi).try_normalize() else {
            return 0.0;
        };
        let voh = wo.dot(h);
        let pdf_spec = if voh > 0.0 { p.distrib.d_visible(wo, h) / (4.0 * voh) } else { 0.0 };
        let pdf = ps * pdf_spec + (1.0 - ps) * cosine_hemisphere_pdf(wi.z);
        if pdf.is_finite() && pdf > 0.0 { pdf } else { 0.0 }
    }

    /// Sample `wi`: with probability [`Self::specular_probability`] (`u_lobe < p_s`) reflect
    /// `wo` about a visible normal drawn with `u`, otherwise draw a cosine-weighted direction
    /// from `u`. Returns `f = eval(wo, wi)` and `pdf = pdf(wo, wi)` (the mixture pdf); `None`
    /// if `wo` is below the horizon or the reflected direction goes below it.
    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if !(wo.z > 0.0) {
            return None;
        }
        let p = self.params();
        let ps = self.specular_probability_with(&p, wo);
        let wi = if u_lobe < ps {
            let wm = p.distrib.sample_wm(wo, u);
            2.0 * wo.dot(wm) * wm - wo
        } else {
            sample_cosine_hemisphere(u)
        };
        if !(wi.z > 0.0) {
            return None;
        }
        // One parameter set and lobe probability for the sample, its pdf and its value.
        let pdf = self.pdf_with(&p, ps, wo, wi);
        if !(pdf > 0.0) {
            return None;
        }
        Some(BsdfSample { f: self.eval_with(&p, wo, wi), wi, pdf, specular: false })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Sampler;
    use proptest::prelude::*;
    use std::f32::consts::{FRAC_PI_2, TAU};

    fn dir(theta: f32, phi: f32) -> Vec3 {
        Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    }

    /// Directional albedo ρ(wo) = E[f cosθi / pdf] with its standard error, using the
    /// low-discrepancy sampler (deterministic).
    fn albedo(b: &MetalRoughBsdf, wo: Vec3, n: u32) -> (SampledSpectrum, f64) {
        let mut sum = SampledSpectrum::ZERO;
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for i in 0..n {
            let mut s = Sampler::new(1, 2, i, 3);
            let (ul, u) = (s.next_1d(), s.next_2d());
            if let Some(bs) = b.sample(wo, ul, u) {
                let w = bs.f * (bs.wi.z / bs.pdf);
                sum += w;
                let m = w.max_component() as f64;
                s1 += m;
                s2 += m * m;
            }
        }
        let nf = n as f64;
        let var = (s2 / nf - (s1 / nf).powi(2)).max(0.0);
        (sum / n as f32, (var / nf).sqrt())
    }

    #[test]
    fn white_furnace_lambert_is_one() {
        let b =
            MetalRoughBsdf { specular: 0.0, ..MetalRoughBsdf::new(SampledSpectrum::ONE, 0.0, 0.5) };
        for theta in [0.0f32, 0.5, 1.2, 1.55] {
            let wo = dir(theta, 0.3);
            let (a, _) = albedo(&b, wo, 4096);
            for i in 0..4 {
                // Each sample weighs exactly (1/π)·cos/(cos/π) = 1; only f32 rounding remains.
                assert!(
                    (a[i] - 1.0).abs() < 1e-4,
                    "Lambert albedo λ{i} = {} at θo = {theta}",
                    a[i]
                );
            }
        }
    }

    /// A white metal (F = 1) keeps all the energy at every roughness and angle: single
    /// scattering E(μo) plus the Kulla–Conty lobe's 1 − E(μo). Without the compensation
    /// the albedo at roughness 1 is ≈ 0.31 at normal incidence.
    #[test]
    fn white_furnace_metal_is_one() {
        for roughness in [0.05f32, 0.3, 0.6, 0.8, 1.0] {
            let b = MetalRoughBsdf::new(SampledSpectrum::ONE, 1.0, roughness);
            for theta in [0.0f32, 0.7, 1.3, 1.5] {
                let wo = dir(theta, 1.1);
                let (a, se) = albedo(&b, wo, 1 << 14);
                // MC noise (4 standard errors) plus the albedo table's error: its stratified
                // estimates and bilinear lookup are within 6e-3 of a quadrature (see
                // `ggx_albedo`), and E enters the compensation twice, so 1.5e-2 in all.
                let tol = 4.0 * se as f32 + 1.5e-2;
                for k in 0..4 {
                    assert!(
                        (a[k] - 1.0).abs() <= tol,
                        "white metal albedo {} (tol {tol}) for roughness {roughness}, θo = {theta}",
                        a[k]
                    );
                }
            }
        }
    }

    /// A coloured rough metal reflects more than its single-scattering lobe (the extra
    /// bounces), but never more than a white one: albedo in (single, 1], per wavelength.
    #[test]
    fn coloured_metal_compensation_is_bounded() {
        let base = SampledSpectrum([0.95, 0.64, 0.54, 0.3]);
        let b = MetalRoughBsdf::new(base, 1.0, 0.9);
        let single = |wo: Vec3| {
            // The single-scattering albedo alone: the same BRDF with the compensation
            // removed, by quadrature of its specular term.
            let d = TrowbridgeReitz::isotropic(b.alpha);
            let n = 200;
            let mut acc = [0.0f64; 4];
            for i in 0..n {
                let t = (i as f64 + 0.5) * std::f64::consts::FRAC_PI_2 / n as f64;
                for j in 0..4 * n {
                    let phi = (j as f64 + 0.5) * std::f64::consts::TAU / (4 * n) as f64;
                    let wi = dir(t as f32, phi as f32);
                    let h = (wo + wi).normalize();
                    let f = fresnel_schlick(base, wo.dot(h)) * (d.d(h) * d.visibility(wo, wi));
                    let w = t.cos()
                        * t.sin()
                        * (std::f64::consts::FRAC_PI_2 / n as f64)
                        * (std::f64::consts::TAU / (4 * n) as f64);
                    for k in 0..4 {
                        acc[k] += f[k] as f64 * w;
                    }
                }
            }
            acc
        };
        for theta in [0.0f32, 1.0] {
            let wo = dir(theta, 0.2);
            let (a, se) = albedo(&b, wo, 1 << 14);
            let s = single(wo);
            for k in 0..4 {
                assert!(
                    (a[k] as f64) > s[k] + 0.01 && a[k] <= 1.0 + 4.0 * se as f32 + 1.5e-2,
                    "λ{k}: albedo {} vs single scattering {} and F0 {} at θo = {theta}",
                    a[k],
                    s[k],
                    base[k]
                );
            }
        }
    }

    /// ρ(wo) = ∫ f(wo, wi) cosθi dωi by the midpoint rule in (θ, φ), f64 accumulation.
    fn albedo_quadrature(b: &MetalRoughBsdf, wo: Vec3, n: usize) -> SampledSpectrum {
        let (dt, dp) =
            (std::f64::consts::FRAC_PI_2 / n as f64, std::f64::consts::TAU / (4 * n) as f64);
        let mut acc = [0.0f64; 4];
        for i in 0..n {
            let t = (i as f64 + 0.5) * dt;
            for j in 0..4 * n {
                let wi = dir(t as f32, ((j as f64 + 0.5) * dp) as f32);
                let f = b.eval(wo, wi);
                for k in 0..4 {
                    acc[k] += f[k] as f64 * t.cos() * t.sin() * dt * dp;
                }
            }
        }
        SampledSpectrum(acc.map(|v| v as f32))
    }

    #[test]
    fn sampled_albedo_matches_quadrature() {
        for (metallic, roughness) in [(1.0f32, 1.0f32), (1.0, 0.5), (0.0, 0.6), (0.5, 0.7)] {
            let b = MetalRoughBsdf::new(SampledSpectrum([1.0, 0.7, 0.3, 0.1]), metallic, roughness);
            for theta in [0.0f32, 0.9, 1.4] {
                let wo = dir(theta, 0.4);
                let (mc, se) = albedo(&b, wo, 1 << 14);
                let q = albedo_quadrature(&b, wo, 400);
                for k in 0..4 {
                    // MC noise (5 standard errors of the max-component estimator bounds every
                    // component's) plus 2e-3 for the midpoint rule on lobes with α ≥ 0.25.
                    let tol = 5.0 * se as f32 + 2e-3;
                    assert!(
                        (mc[k] - q[k]).abs() < tol,
                        "λ{k}: MC {} vs quadrature {} (tol {tol}) for m = {metallic}, r = {roughness}, θo = {theta}",
                        mc[k],
                        q[k]
                    );
                }
            }
        }
    }

    #[test]
    fn energy_conservation_dielectric_and_mixtures() {
        for (metallic, roughness, spec) in
            [(0.0, 0.5, 1.0), (0.0, 0.1, 1.0), (0.5, 0.4, 1.0), (0.0, 0.9, 0.5), (0.3, 0.02, 1.0)]
        {
            let b = MetalRoughBsdf {
                specular: spec,
                ..MetalRoughBsdf::new(SampledSpectrum::ONE, metallic, roughness)
            };
            for theta in [0.0f32, 0.5, 0.8, 1.2, 1.4, 1.55] {
                let (a, se) = albedo(&b, dir(theta, 0.2), 1 << 14);
                // pbrt's TestEnergyConservation bound (1.01) + 4 standard errors, at every
                // view angle including grazing (the appendix's fresnel_mix fails this near
                // grazing; see the module docs).
                let tol = 1.01 + 4.0 * se as f32;
                assert!(
                    a.max_component() <= tol,
                    "albedo {} > {tol}: m = {metallic}, r = {roughness}, s = {spec}, θo = {theta}",
                    a.max_component()
                );
            }
        }
    }

    // Sample/eval/pdf agreement (exact, over random wo) is `tests/sampling_chi2.rs`'
    // `metal_rough_sample_pdf_eval_consistency`, beside the χ² of the same cases.

    #[test]
    fn degenerate_inputs_are_safe() {
        let dirs = [
            Vec3::Z,
            Vec3::X,
            -Vec3::X,
            Vec3::new(1.0, 0.0, 1e-30),
            Vec3::new(-1.0, 0.0, 1e-30),
            Vec3::new(0.0, 1.0, 1e-7),
            Vec3::ZERO,
            Vec3::NAN,
            -Vec3::Z,
        ];
        let mats = [
            MetalRoughBsdf::new(SampledSpectrum::ONE, 1.0, 0.0),
            MetalRoughBsdf::new(SampledSpectrum::ZERO, 0.0, 0.0),
            MetalRoughBsdf {
                ior: f32::NAN,
                specular: f32::INFINITY,
                ..MetalRoughBsdf::new(SampledSpectrum::splat(f32::NAN), f32::NAN, f32::NAN)
            },
            MetalRoughBsdf {
                ior: -1.0,
                specular_color: SampledSpectrum::splat(1e30),
                ..MetalRoughBsdf::new(SampledSpectrum::splat(-3.0), 7.0, 1e9)
            },
        ];
        for (mi, m) in mats.iter().enumerate() {
            for &wo in &dirs {
                for &wi in &dirs {
                    let f = m.eval(wo, wi);
                    let p = m.pdf(wo, wi);
                    assert!(
                        f.0.iter().all(|v| v.is_finite() && *v >= 0.0),
                        "material {mi}: eval({wo:?}, {wi:?}) = {f:?}"
                    );
                    assert!(p.is_finite() && p >= 0.0, "material {mi}: pdf({wo:?}, {wi:?}) = {p}");
                }
                let s = m.sample(wo, 0.5, Vec2::new(0.3, 0.9));
                if let Some(s) = s {
                    assert!(
                        s.f.is_finite() && s.pdf > 0.0 && s.wi.is_finite(),
                        "material {mi}: sample from {wo:?} = {s:?}"
                    );
                }
            }
        }
    }

    proptest! {
        #[test]
        fn eval_is_reciprocal(
            t1 in 0.0f32..FRAC_PI_2, p1 in 0.0f32..TAU,
            t2 in 0.0f32..FRAC_PI_2, p2 in 0.0f32..TAU,
            metallic in 0.0f32..=1.0, roughness in 0.0f32..=1.0,
            c in 0.0f32..=1.0, spec in 0.0f32..=1.0,
        ) {
            let b = MetalRoughBsdf {
                specular: spec,
                ..MetalRoughBsdf::new(SampledSpectrum([c, 1.0 - c, 0.5, 1.0]), metallic, roughness)
            };
            let (wo, wi) = (dir(t1, p1), dir(t2, p2));
            let (a, r) = (b.eval(wo, wi), b.eval(wi, wo));
            for i in 0..4 {
                // Symmetric formula, but wo·h vs wi·h and the visibility's summation order
                // differ by rounding: 1e-4 relative (+1e-6 absolute for values near 0).
                prop_assert!((a[i] - r[i]).abs() <= 1e-4 * a[i].abs().max(r[i].abs()) + 1e-6,
                    "λ{} f(wo,wi) = {} vs f(wi,wo) = {} for wo = {:?}, wi = {:?}", i, a[i], r[i], wo, wi);
            }
        }

        #[test]
        fn no_nan_or_negative_for_any_direction(
            x1 in -1.0f32..1.0, y1 in -1.0f32..1.0, z_exp1 in -40i32..1,
            x2 in -1.0f32..1.0, y2 in -1.0f32..1.0, z_exp2 in -40i32..1,
            metallic in -0.5f32..1.5, roughness in -0.5f32..1.5,
            ul in 0.0f32..1.0, u0 in 0.0f32..1.0, u1 in 0.0f32..1.0,
        ) {
            // z spans 1 down to 1e-40 (denormal): grazing directions at many magnitudes.
            let wo = Vec3::new(x1, y1, 10f32.powi(z_exp1)).normalize_or_zero();
            let wi = Vec3::new(x2, y2, 10f32.powi(z_exp2)).normalize_or_zero();
            let b = MetalRoughBsdf::new(SampledSpectrum::splat(0.8), metallic, roughness);
            let f = b.eval(wo, wi);
            let p = b.pdf(wo, wi);
            prop_assert!(f.0.iter().all(|v| v.is_finite() && *v >= 0.0), "eval({:?}, {:?}) = {:?}", wo, wi, f);
            prop_assert!(p.is_finite() && p >= 0.0, "pdf({:?}, {:?}) = {}", wo, wi, p);
            if let Some(s) = b.sample(wo, ul, Vec2::new(u0, u1)) {
                prop_assert!(s.f.0.iter().all(|v| v.is_finite() && *v >= 0.0) && s.pdf > 0.0 && s.pdf.is_finite(),
                    "sample from {:?} = {:?}", wo, s);
            }
        }
    }
}
