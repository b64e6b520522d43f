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

use super::{BsdfSample, DielectricBsdf};
use crate::spectral::SampledSpectrum;

impl DielectricBsdf {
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

    /// Sample `wi`: reflection with the (microfacet) Fresnel probability, otherwise
    /// refraction (or straight transmission when thin-walled). `u_lobe` picks the lobe, `u`
    /// the microfacet normal.
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        self.sample_with(wo, u_lobe, u, Self::lobe)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Sampler;

    /// Directional albedo (reflection + transmission) E[f|cos|/pdf] over `n` samples, per
    /// carried wavelength.
    fn albedo(b: &DielectricBsdf, wo: Vec3, n: u32) -> [f64; 4] {
        albedo_of(|ul, u| b.sample(wo, ul, u), n)
    }

    /// E[f|cos|/pdf] of a sampler over `n` low-discrepancy samples, per wavelength.
    fn albedo_of(sample: impl Fn(f32, Vec2) -> Option<BsdfSample>, n: u32) -> [f64; 4] {
        let mut sum = [0.0f64; 4];
        for i in 0..n {
            let mut s = Sampler::new(3, 4, i, 9);
            let (ul, u) = (s.next_1d(), s.next_2d());
            if let Some(bs) = sample(ul, u) {
                for (k, acc) in sum.iter_mut().enumerate() {
                    *acc += (bs.f[k] * bs.wi.z.abs() / bs.pdf) as f64;
                }
            }
        }
        sum.map(|v| v / n as f64)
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
                let mut e = [0.0f32; 4];
                for i in 0..200 {
                    let bs = b.sample(wo, (i as f32 + 0.5) / 200.0, Vec2::ZERO).unwrap();
                    let eta_i = if wo.z > 0.0 { 1.5 } else { 1.0 / 1.5 };
                    for (k, acc) in e.iter_mut().enumerate() {
                        let w = bs.f[k] * bs.wi.z.abs() / bs.pdf;
                        *acc += if bs.wi.z * wo.z < 0.0 { w * eta_i * eta_i } else { w };
                    }
                }
                // Every lane carries its own Fresnel weight; 1e-4 is f32 rounding over 200
                // terms, far below any lobe-probability error.
                for (k, e) in e.iter().enumerate() {
                    assert!(
                        (e / 200.0 - 1.0).abs() < 1e-4,
                        "λ{k} θ {theta} wo {wo}: {}",
                        e / 200.0
                    );
                }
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
            for (k, a) in albedo(&smooth, dir(theta), 2_000).iter().enumerate() {
                // Each sample weighs exactly 1 (lobe picked by its Fresnel share): rounding.
                assert!((a - 1.0).abs() < 1e-4, "smooth θ {theta} λ{k}: albedo {a}");
            }
        }
        // Rough: the thin wall mirrors its reflection lobe to the far side, so its single-
        // scattering albedo is the F = 1 GGX albedo (0.877 at α = 0.3, checked here against
        // an independent estimate), and the compensation divides exactly that out: albedo 1.
        // 1 % covers both estimates' noise and the albedo table's lookup error.
        for alpha in [0.05f32, 0.3, 0.8] {
            let b = DielectricBsdf::new(1.5, alpha, SampledSpectrum::ONE, true);
            let raw = albedo_of(|ul, u| b.sample_uncompensated(Vec3::Z, ul, u), 50_000);
            let want = ggx_albedo_normal_incidence(alpha as f64);
            let a = albedo(&b, Vec3::Z, 50_000);
            for k in 0..4 {
                let r = raw[k];
                assert!(
                    (r - want).abs() < 0.01,
                    "α {alpha} λ{k}: single scattering {r}, GGX {want}"
                );
                assert!((a[k] - 1.0).abs() < 0.01, "α {alpha} λ{k}: compensated albedo {}", a[k]);
            }
            for theta in [0.6f32, 1.3] {
                for (k, a) in albedo(&b, dir(theta), 50_000).iter().enumerate() {
                    assert!((a - 1.0).abs() < 0.015, "α {alpha}, θ {theta} λ{k}: albedo {a}");
                }
            }
        }
    }

    #[test]
    fn rough_sample_matches_eval_and_pdf() {
        // A tint different in every lane, so a lane mix-up between sample and eval shows.
        let b = DielectricBsdf::new(1.5, 0.2, SampledSpectrum([0.9, 0.6, 0.3, 0.75]), false);
        for wo in [dir(0.3), dir(1.2), -dir(0.4), -dir(1.0)] {
            for i in 0..500 {
                let mut s = Sampler::new(1, 1, i, 5);
                let Some(bs) = b.sample(wo, s.next_1d(), s.next_2d()) else { continue };
                let (f, p) = (b.eval(wo, bs.wi), b.pdf(wo, bs.wi));
                assert!((p - bs.pdf).abs() <= 1e-3 * p.max(1e-3), "pdf {p} vs {}", bs.pdf);
                // Same lobe evaluated along two code paths: 1e-3 relative is f32 rounding of
                // the half-vector and Jacobian, not a modelling difference.
                for k in 0..4 {
                    let tol = 1e-3 * f[k].max(1e-3);
                    assert!((f[k] - bs.f[k]).abs() <= tol, "λ{k}: f {f:?} vs {:?}", bs.f);
                }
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
