//! Self-tests of the shared χ² harness (`tests/common/chi2.rs`): special functions against
//! known values, and proof that the test can reject wrong samplers.

mod common;

use brume::sampling::{
    cosine_hemisphere_pdf, sample_cosine_hemisphere, sample_uniform_sphere, uniform_hemisphere_pdf,
    uniform_sphere_pdf,
};
use common::chi2::*;

#[test]
fn ln_gamma_matches_factorials() {
    for (x, want) in [
        (1.0f64, 0.0f64),
        (2.0, 0.0),
        (5.0, 24f64.ln()),
        (0.5, 0.5 * std::f64::consts::PI.ln()),
        (20.0, 121_645_100_408_832_000f64.ln()),
    ] {
        // Stirling truncation < 1e-12 plus the log of the shift product: 1e-10 absolute.
        assert!((ln_gamma(x) - want).abs() < 1e-10, "lnΓ({x}) = {} want {want}", ln_gamma(x));
    }
}

#[test]
fn gamma_p_known_values() {
    // P(1, x) = 1 − e^{−x}; P(1/2, x) = erf(√x), erf(1) = 0.8427007929497149.
    for x in [0.01f64, 0.5, 1.0, 2.0, 10.0, 40.0] {
        let want = 1.0 - (-x).exp();
        // Series/continued fraction converge to ~1e-15; 1e-12 leaves room for the exp/ln.
        assert!((gamma_p(1.0, x) - want).abs() < 1e-12, "P(1, {x}) = {}", gamma_p(1.0, x));
        assert!((gamma_p(1.0, x) + gamma_q(1.0, x) - 1.0).abs() < 1e-12, "P + Q ≠ 1 at x = {x}");
    }
    assert!((gamma_p(0.5, 1.0) - 0.842_700_792_949_714_9).abs() < 1e-12, "P(1/2, 1) = erf(1)");
    assert_eq!(gamma_p(3.0, 0.0), 0.0, "P(a, 0) = 0");
    assert_eq!(gamma_q(3.0, 0.0), 1.0, "Q(a, 0) = 1");
}

#[test]
fn chi2_cdf_known_quantiles() {
    // Standard χ² table quantiles (e.g. NIST/SEMATECH e-Handbook §1.3.6.7.4), 6+ digits.
    for (x, k, want) in [
        (3.841_458_820_694_124, 1.0, 0.95),
        (6.634_896_601_021_214, 1.0, 0.99),
        (18.307_038_053_275_146, 10.0, 0.95),
        (135.806_723_2, 100.0, 0.99),
        (2.0, 2.0, 1.0 - (-1.0f64).exp()),
    ] {
        let c = chi2_cdf(x, k);
        // Table values are given to ~7 significant digits of x: 1e-6 in the CDF.
        assert!((c - want).abs() < 1e-6, "chi2_cdf({x}, {k}) = {c}, want {want}");
        assert!((chi2_sf(x, k) - (1.0 - want)).abs() < 1e-6, "chi2_sf({x}, {k})");
    }
    // Large dof: the median of χ²(k) is ≈ k(1 − 2/(9k))³ (Wilson–Hilferty).
    let k = 5000.0;
    let med = k * (1.0f64 - 2.0 / (9.0 * k)).powi(3);
    assert!((chi2_cdf(med, k) - 0.5).abs() < 1e-3, "χ²(5000) median CDF {}", chi2_cdf(med, k));
    // Deep tail keeps relative precision (no 1 − P cancellation): Q(1/2·1, 100/2) ≈ 1.5e-23.
    let tail = chi2_sf(100.0, 1.0);
    assert!(tail > 1e-24 && tail < 1e-22, "chi2_sf(100, 1) = {tail}");
}

#[test]
fn sidak_correction() {
    assert!((sidak(0.01, 1) - 0.01).abs() < 1e-15, "single test keeps α");
    // 1 − 0.99^(1/10) = 1 − exp(ln(0.99)/10) = 1.0045287e-3 (f64 arithmetic: 1e-12).
    assert!(
        (sidak(0.01, 10) - 1.004_528_7e-3).abs() < 1e-10,
        "Šidák for 10 tests: {}",
        sidak(0.01, 10)
    );
}

#[test]
fn harness_rejects_cosine_samples_against_uniform_pdf() {
    let r = chi2_sphere(
        "selftest_cosine_vs_uniform_hemisphere",
        200_000,
        |u, _| Some(sample_cosine_hemisphere(u)),
        |w| {
            if w.z >= 0.0 { uniform_hemisphere_pdf() } else { 0.0 }
        },
    );
    assert!(!r.passed, "a wrong pdf was accepted: {}", r.summary());
    assert!(r.p_value < 1e-10, "wrong pdf should be rejected decisively: {}", r.summary());
}

#[test]
fn harness_accepts_correct_pair_and_flags_zero_pdf_cells() {
    let ok = chi2_sphere(
        "selftest_cosine",
        200_000,
        |u, _| Some(sample_cosine_hemisphere(u)),
        |w| cosine_hemisphere_pdf(w.z),
    );
    ok.assert_ok();
    // Uniform-sphere samples against a pdf that is zero on the lower hemisphere: the lower
    // half's samples land in zero-pdf cells.
    let bad = chi2_sphere(
        "selftest_zero_pdf_cells",
        50_000,
        |u, _| Some(sample_uniform_sphere(u)),
        |w| {
            if w.z > 0.0 { 2.0 * uniform_sphere_pdf() } else { 0.0 }
        },
    );
    assert!(
        !bad.passed && bad.zero_pdf_hits > 20_000,
        "zero-pdf hits not flagged: {}",
        bad.summary()
    );
    // Invalid (non-unit) samples fail.
    let nonunit = chi2_sphere(
        "selftest_non_unit",
        1000,
        |u, _| Some(sample_uniform_sphere(u) * 1.1),
        |_| uniform_sphere_pdf(),
    );
    assert!(
        !nonunit.passed && nonunit.invalid == 1000,
        "non-unit samples accepted: {}",
        nonunit.summary()
    );
}

#[test]
fn harness_rejects_subtly_wrong_discrete_pmf() {
    // pmf off by 0.002 on two of five categories: 10^6 samples give |O − E| ≈ 2000 per
    // cell against a Poisson σ ≈ 320–450, i.e. χ² ≈ 60 on 4 dof.
    let w = [0.1f32, 0.2, 0.3, 0.25, 0.15];
    let cfg = Chi2Config { n_samples: 1_000_000, ..Chi2Config::default() };
    let r = chi2_discrete(
        "selftest_discrete_wrong",
        &cfg,
        5,
        |u, _| {
            let mut acc = 0.0;
            Some(
                w.iter()
                    .position(|&p| {
                        acc += p;
                        u.x < acc
                    })
                    .unwrap_or(4),
            )
        },
        |i| [0.102f32, 0.198, 0.3, 0.25, 0.15][i],
    );
    assert!(!r.passed, "2% pmf error not detected: {}", r.summary());
}
