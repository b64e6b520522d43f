//! Wavelength sampling: the hero wavelength and its stratified rotations (Wilkie, Nawaz,
//! Droske, Weidlich & Hanika 2014, "Hero Wavelength Spectral Sampling", EGSR, §4), drawn
//! either uniformly or from the "visible" importance pdf `p(λ) ∝ cosh⁻²(0.0072 (λ − 538))`
//! used by pbrt-v4 (`SampleVisibleWavelengths`) and Mitsuba 3, restricted to [360, 830] nm.
//!
//! Derivation of the truncated pdf (our own; checked by the tests below). With
//! `a = 0.0072 nm⁻¹`, `μ = 538 nm`, `∫ cosh⁻²(a(λ − μ)) dλ = tanh(a(λ − μ)) / a`, so on
//! [λ_min, λ_max] with `T_lo = tanh(a(λ_min − μ))`, `T_hi = tanh(a(λ_max − μ))`:
//! - `p(λ) = a / ((T_hi − T_lo) cosh²(a(λ − μ)))`,
//! - `CDF(λ) = (tanh(a(λ − μ)) − T_lo) / (T_hi − T_lo)`,
//! - `λ(u) = μ + atanh(T_lo + u (T_hi − T_lo)) / a`.
//!
//! Numerically `T_lo = tanh(−1.2816) = −0.856 910 6…`, `T_hi = tanh(2.1024) = 0.970 591 3…`,
//! and the normalisation `a / (T_hi − T_lo) = 0.003 939 804…` nm⁻¹ (pbrt-v4 prints 0.0039398042).

use super::{LAMBDA_MAX, LAMBDA_MIN, N_WAVELENGTHS, SampledSpectrum};

/// Slope `a` of the visible pdf, in nm⁻¹.
const VIS_A: f32 = 0.0072;
/// Centre `μ` of the visible pdf, in nm.
const VIS_MU: f32 = 538.0;
/// `tanh(a (λ_min − μ))` (f64-evaluated, see module docs; re-derived in the tests).
const VIS_T_LO: f32 = -0.856_910_6;
/// `tanh(a (λ_max − μ))`.
const VIS_T_HI: f32 = 0.970_591_35;
/// `a / (T_hi − T_lo)`, in nm⁻¹.
const VIS_NORM: f32 = VIS_A / (VIS_T_HI - VIS_T_LO);

/// Density of the visible-light wavelength distribution at `lambda` (nm), in nm⁻¹;
/// 0 outside [[`LAMBDA_MIN`], [`LAMBDA_MAX`]] and for NaN.
#[inline]
pub fn visible_wavelength_pdf(lambda: f32) -> f32 {
    if !(LAMBDA_MIN..=LAMBDA_MAX).contains(&lambda) {
        return 0.0;
    }
    let c = (VIS_A * (lambda - VIS_MU)).cosh();
    VIS_NORM / (c * c)
}

/// Sample a wavelength (nm) from [`visible_wavelength_pdf`] with the exact inverse CDF;
/// `u ∈ [0, 1)` (values outside are clamped). The result always lies in [360, 830] nm.
#[inline]
pub fn sample_visible_wavelength(u: f32) -> f32 {
    let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
    let t = VIS_T_LO + u * (VIS_T_HI - VIS_T_LO);
    (VIS_MU + t.atanh() / VIS_A).clamp(LAMBDA_MIN, LAMBDA_MAX)
}

/// The CDF of [`visible_wavelength_pdf`]: maps a wavelength (nm) back to the `u` that
/// [`sample_visible_wavelength`] turns into it. Clamped to [0, 1] outside the range.
#[inline]
pub fn invert_visible_wavelength(lambda: f32) -> f32 {
    if lambda.is_nan() {
        return 0.0;
    }
    let lambda = lambda.clamp(LAMBDA_MIN, LAMBDA_MAX);
    ((VIS_A * (lambda - VIS_MU)).tanh() - VIS_T_LO) / (VIS_T_HI - VIS_T_LO)
}

/// Density of the uniform wavelength distribution on [360, 830] nm, in nm⁻¹ (0 outside).
#[inline]
pub fn uniform_wavelength_pdf(lambda: f32) -> f32 {
    if (LAMBDA_MIN..=LAMBDA_MAX).contains(&lambda) { 1.0 / (LAMBDA_MAX - LAMBDA_MIN) } else { 0.0 }
}

/// The wavelengths one path carries and the pdf each was drawn with.
///
/// `lambda[0]` is the hero wavelength; `lambda[i]` comes from the rotated uniform number
/// `u_i = (u + i/4) mod 1` pushed through the same inverse CDF (Wilkie et al. 2014, eq. 6,
/// applied in primary-sample space so the rotations follow the importance pdf).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledWavelengths {
    lambda: [f32; N_WAVELENGTHS],
    pdf: [f32; N_WAVELENGTHS],
}

/// `(u + i/N) mod 1`, kept strictly below 1.
#[inline]
fn rotated(u: f32, i: usize) -> f32 {
    let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) };
    let mut v = u + i as f32 / N_WAVELENGTHS as f32;
    if v >= 1.0 {
        v -= 1.0;
    }
    v.min(1.0 - f32::EPSILON / 2.0)
}

impl SampledWavelengths {
    /// Hero + 3 rotations, each importance-sampled from the visible pdf; `u ∈ [0, 1)`.
    #[inline]
    pub fn sample_visible(u: f32) -> Self {
        let lambda = std::array::from_fn(|i| sample_visible_wavelength(rotated(u, i)));
        let pdf = lambda.map(visible_wavelength_pdf);
        Self { lambda, pdf }
    }

    /// One wavelength per path: the hero, importance-sampled from the visible pdf, with its
    /// secondaries terminated as [`Self::terminate_secondary`] does (pdfs 0, hero pdf / 4, as
    /// pbrt-v4 does for dispersion, PBR 4e §4.6.5). The terminated lanes hold the hero
    /// wavelength too, so every lane sees the same medium and the path tracer's average of
    /// the per-lane pdf ratios `r_u`, `r_l` (its spectral MIS) equals the hero's own ratio:
    /// the single-wavelength estimator stays unbiased in chromatic media. The lanes are still
    /// computed (the spectrum is a fixed 4-lane array), so this costs as much as 4
    /// wavelengths and only adds colour noise; it exists for the accuracy study.
    #[inline]
    pub fn sample_visible_single(u: f32) -> Self {
        let hero = sample_visible_wavelength(rotated(u, 0));
        let mut pdf = [0.0; N_WAVELENGTHS];
        pdf[0] = visible_wavelength_pdf(hero) / N_WAVELENGTHS as f32;
        Self { lambda: [hero; N_WAVELENGTHS], pdf }
    }

    /// Hero + 3 rotations, uniform on [360, 830] nm; `u ∈ [0, 1)`.
    #[inline]
    pub fn sample_uniform(u: f32) -> Self {
        let lambda = std::array::from_fn(|i| {
            (LAMBDA_MIN + rotated(u, i) * (LAMBDA_MAX - LAMBDA_MIN)).clamp(LAMBDA_MIN, LAMBDA_MAX)
        });
        Self { lambda, pdf: [1.0 / (LAMBDA_MAX - LAMBDA_MIN); N_WAVELENGTHS] }
    }

    /// Wavelength `i` in nm (`i < N_WAVELENGTHS`; larger indices return the hero).
    #[inline]
    pub fn lambda(&self, i: usize) -> f32 {
        self.lambda.get(i).copied().unwrap_or(self.lambda[0])
    }

    /// The pdf (nm⁻¹) each wavelength was sampled with; 0 for terminated secondaries.
    #[inline]
    pub fn pdf(&self) -> SampledSpectrum {
        SampledSpectrum(self.pdf)
    }

    /// Keep only the hero wavelength (for wavelength-dependent events such as dispersion):
    /// secondary pdfs become 0 and the hero pdf is divided by 4, so the 1/4-weighted
    /// estimator of [`super::spectrum_to_xyz`] stays unbiased. Idempotent.
    #[inline]
    pub fn terminate_secondary(&mut self) {
        if self.secondary_terminated() {
            return;
        }
        for p in &mut self.pdf[1..] {
            *p = 0.0;
        }
        self.pdf[0] /= N_WAVELENGTHS as f32;
    }

    /// True once [`Self::terminate_secondary`] has been called.
    #[inline]
    pub fn secondary_terminated(&self) -> bool {
        self.pdf[1..].iter().all(|&p| p == 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::chi2::{Chi2Config, chi2_interval};

    #[test]
    fn visible_constants_match_derivation() {
        let a = 0.0072f64;
        let t_lo = (a * (360.0 - 538.0)).tanh();
        let t_hi = (a * (830.0 - 538.0)).tanh();
        // f32 storage: 1 ulp near 0.9 is 6e-8, so 2e-7 allows rounding only.
        assert!((VIS_T_LO as f64 - t_lo).abs() < 2e-7, "T_lo {VIS_T_LO} vs {t_lo}");
        assert!((VIS_T_HI as f64 - t_hi).abs() < 2e-7, "T_hi {VIS_T_HI} vs {t_hi}");
        let norm = a / (t_hi - t_lo);
        // relative 1e-6: f32 rounding of the quotient of two rounded constants.
        assert!(
            ((VIS_NORM as f64 - norm) / norm).abs() < 1e-6,
            "norm {VIS_NORM} vs derived {norm} (pbrt prints 0.0039398042)"
        );
    }

    #[test]
    fn visible_pdf_integrates_to_one() {
        // Composite Simpson on [360, 830] with 4700 intervals (h = 0.1 nm); the integrand is
        // smooth, so the quadrature error is ~h⁴ and f32 evaluation error (~1e-7 relative)
        // dominates: 1e-5 is 100× that.
        let n = 4700;
        let h = (LAMBDA_MAX - LAMBDA_MIN) as f64 / n as f64;
        let mut s = 0.0;
        for k in 0..=n {
            let l = LAMBDA_MIN as f64 + k as f64 * h;
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * visible_wavelength_pdf(l as f32) as f64;
        }
        let integral = s * h / 3.0;
        assert!((integral - 1.0).abs() < 1e-5, "∫p = {integral} over [360, 830]");
        assert_eq!(visible_wavelength_pdf(359.9), 0.0, "pdf below range");
        assert_eq!(visible_wavelength_pdf(830.1), 0.0, "pdf above range");
        assert_eq!(visible_wavelength_pdf(f32::NAN), 0.0, "pdf of NaN");
    }

    #[test]
    fn visible_sample_invert_round_trip() {
        for k in 0..=1000 {
            let u = k as f32 / 1000.0 * 0.999_999;
            let l = sample_visible_wavelength(u);
            assert!((LAMBDA_MIN..=LAMBDA_MAX).contains(&l), "u = {u} → λ = {l} out of range");
            let u2 = invert_visible_wavelength(l);
            // atanh amplifies f32 error near u = 1 (dλ/du ≈ 1/p ≈ 2.6e3 nm at 830 nm); 2e-5
            // in u is a few ulps of λ there.
            assert!((u - u2).abs() < 2e-5, "u = {u} → λ = {l} → u' = {u2}");
        }
        assert_eq!(sample_visible_wavelength(0.0), LAMBDA_MIN, "u = 0 maps to λ_min");
        assert!((sample_visible_wavelength(1.0) - LAMBDA_MAX).abs() < 0.05, "u = 1 → λ_max");
    }

    #[test]
    fn visible_sample_derivative_matches_pdf() {
        // dλ/du = 1 / p(λ): central differences with du = 1e-3 (f32 λ error ~3e-5 nm, so the
        // derivative error ~3e-2 relative at worst; truncation ~du² ≪ that). Tolerance 1 %.
        for k in 1..20 {
            let u = k as f32 / 20.0;
            let du = 1e-3;
            let dl = (sample_visible_wavelength(u + du) - sample_visible_wavelength(u - du))
                / (2.0 * du);
            let p = visible_wavelength_pdf(sample_visible_wavelength(u));
            assert!((dl * p - 1.0).abs() < 1e-2, "u = {u}: dλ/du·p = {}", dl * p);
        }
    }

    #[test]
    fn visible_sampling_chi_square() {
        // The shared harness: 101 cells over [360, 830] nm, expected counts by quadrature of
        // the pdf, pooled below 5, p-value against α = 0.01 (fixed seed: deterministic).
        let cfg = Chi2Config::default();
        chi2_interval(
            "visible_wavelengths",
            &cfg,
            (LAMBDA_MIN as f64, LAMBDA_MAX as f64),
            101,
            |u, _| Some(sample_visible_wavelength(u.x)),
            visible_wavelength_pdf,
        )
        .assert_ok();
    }

    #[test]
    fn single_wavelength_keeps_only_the_hero() {
        for u in [0.0, 0.3, 0.77, 0.999] {
            let s = SampledWavelengths::sample_visible_single(u);
            let full = SampledWavelengths::sample_visible(u);
            assert_eq!(s.lambda(0), full.lambda(0), "same hero for u = {u}");
            assert!(s.secondary_terminated(), "secondaries terminated for u = {u}");
            // The hero's pdf divided by the lane count (exact division by 4).
            assert_eq!(s.pdf()[0], full.pdf()[0] / 4.0, "hero pdf / 4 for u = {u}");
            for i in 1..N_WAVELENGTHS {
                assert_eq!(s.lambda(i), s.lambda(0), "lane {i} repeats the hero for u = {u}");
            }
        }
    }

    #[test]
    fn rotations_are_stratified_and_pdfs_consistent() {
        let u = 0.8;
        let w = SampledWavelengths::sample_visible(u);
        for i in 0..N_WAVELENGTHS {
            let expected_u = (u + i as f32 / 4.0) % 1.0;
            let back = invert_visible_wavelength(w.lambda(i));
            // same round-trip tolerance as visible_sample_invert_round_trip.
            assert!(
                (back - expected_u).abs() < 2e-5,
                "u = {u}, i = {i}: u_i = {back}, want {expected_u}"
            );
            assert_eq!(w.pdf()[i], visible_wavelength_pdf(w.lambda(i)), "pdf_{i} for u = {u}");
        }
        let uw = SampledWavelengths::sample_uniform(0.25);
        let want = [477.5, 595.0, 712.5, 360.0];
        for (i, want) in want.into_iter().enumerate() {
            // 1e-3 nm: f32 rounding of 360 + u·470.
            assert!(
                (uw.lambda(i) - want).abs() < 1e-3,
                "uniform u = 0.25, i = {i}: {}",
                uw.lambda(i)
            );
            assert_eq!(uw.pdf()[i], 1.0 / 470.0, "uniform pdf_{i}");
        }
    }

    #[test]
    fn terminate_secondary_keeps_hero_weight() {
        let mut w = SampledWavelengths::sample_visible(0.3);
        let hero_pdf = w.pdf()[0];
        assert!(!w.secondary_terminated(), "fresh wavelengths are not terminated");
        w.terminate_secondary();
        assert!(w.secondary_terminated(), "terminated after call");
        assert_eq!(w.pdf().0, [hero_pdf / 4.0, 0.0, 0.0, 0.0], "pdfs after termination");
        w.terminate_secondary();
        assert_eq!(w.pdf()[0], hero_pdf / 4.0, "second call must not divide again");
    }
}
