//! The Draine lobe (Draine 2003, eq. 4): HG reweighted by `1 + α cos²θ`, the Mie droplet
//! fit's second lobe; its density, mean cosine and exact inverse-CDF sampler (bracketed
//! Newton on the closed-form CDF in the HG variable).

use std::f32::consts::TAU;

use glam::{Vec2, Vec3};

use super::angles::{clamp_unit, direction_about, sanitize_dir};
#[cfg(test)]
use super::hg::hg_cdf_f64;
use super::hg::{hg_invert_f64, hg_partial_second_moment, hg_terms, sanitize_g};

/// Largest Draine `α` accepted (the approximate-Mie fits never exceed 250).
pub const MAX_DRAINE_ALPHA: f32 = 1.0e4;

/// Draine phase function (Draine 2003, "Scattering by Interstellar Dust Grains. I", ApJ 598,
/// eq. 4): `p = (1 − g²)(1 + α cos²θ) / (4π(1 + α(1 + 2g²)/3)(1 + g² − 2g cos θ)^{3/2})`
/// in sr⁻¹. α = 0 gives HG, (g = 0, α = 1) gives Rayleigh, α = 1 gives Cornette–Shanks.
/// `cos θ` clamped to `[−1, 1]` (NaN → result 0), `g` to `[−0.9999, 0.9999]`, `α` to
/// `[0, 10⁴]`.
pub fn draine(cos_theta: f32, g: f32, alpha: f32) -> f32 {
    if cos_theta.is_nan() {
        return 0.0;
    }
    let c = cos_theta.clamp(-1.0, 1.0);
    draine_terms(c, 1.0 - c, 1.0 + c, sanitize_g(g), sanitize_alpha(alpha))
}

/// Exact inverse-CDF sample of the Draine lobe about `−wo` (see [`draine`] for the parameter
/// clamping and [`sample_henyey_greenstein`](super::sample_henyey_greenstein) for `wo` and `u`).
///
/// Method (derived here; Jendersie & d'Eon's supplemental instead solves a quartic in closed
/// form, which is ill-conditioned for g → 0 and α → 0): write `v = F_HG(cos θ)` for the HG
/// CDF. Since the Draine density is HG·(1 + α cos²θ)/N with `N = 1 + α(1 + 2g²)/3`, its CDF
/// in `v` is `(v + α·M₂(v))/N`, where `M₂` is the closed-form second-moment partial integral
/// of HG (see `hg_partial_second_moment`). This is solved for `v` by bracketed Newton in
/// `f64` (its derivative `(1 + α cos²θ)/N` is bounded, so it converges in a few steps, with
/// bisection as a safeguard), then `v` is mapped through the exact HG inversion. The result is
/// the exact inverse CDF to `f64` round-off, not an approximation or rejection scheme.
pub fn sample_draine(wo: Vec3, g: f32, alpha: f32, u: Vec2) -> Vec3 {
    let wo = sanitize_dir(wo).unwrap_or(Vec3::Z);
    let (omc, opc) = draine_sample_terms(sanitize_g(g), sanitize_alpha(alpha), clamp_unit(u.x));
    direction_about(-wo, omc, opc, TAU * clamp_unit(u.y))
}

/// Mean cosine of the Draine lobe (parameters clamped as in [`draine`]):
/// `⟨cos θ⟩ = g·(1 + α(3 + 2g²)/5)/(1 + α(1 + 2g²)/3)`, from the HG Legendre moments
/// `⟨P_n⟩ = gⁿ` with `cos³θ = (2P₃ + 3P₁)/5` (derived here;
/// equivalently `g·(1 + 4α(1 − g²)/(5(3 + α(1 + 2g²))))`).
pub fn draine_mean_cosine(g: f32, alpha: f32) -> f32 {
    let (g, a) = (sanitize_g(g), sanitize_alpha(alpha));
    let g2 = g * g;
    g * (1.0 + a * (3.0 + 2.0 * g2) / 5.0) / (1.0 + a * (1.0 + 2.0 * g2) / 3.0)
}

/// Clamp α into `[0, MAX_DRAINE_ALPHA]`, NaN → 0.
#[inline]
pub(super) fn sanitize_alpha(a: f32) -> f32 {
    if a > 0.0 { a.min(MAX_DRAINE_ALPHA) } else { 0.0 }
}

/// Draine value from the angle terms and sanitised g, α (Draine 2003, eq. 4).
#[inline]
pub(super) fn draine_terms(cos: f32, omc: f32, opc: f32, g: f32, alpha: f32) -> f32 {
    let norm = 1.0 + alpha * (1.0 + 2.0 * g * g) / 3.0;
    hg_terms(omc, opc, g) * (1.0 + alpha * cos * cos) / norm
}

/// Draine CDF of `μ = cos θ` (sanitised g of either sign, α ≥ 0), for tests.
#[cfg(test)]
fn draine_cdf_f64(mu: f64, g: f64, alpha: f64) -> f64 {
    // Draine(μ; −g) = Draine(−μ; g): evaluate the mirrored CDF.
    if g < 0.0 {
        return 1.0 - draine_cdf_f64(-mu, -g, alpha);
    }
    let (omc, opc) = (1.0 - mu, 1.0 + mu);
    let n = 1.0 + alpha * (1.0 + 2.0 * g * g) / 3.0;
    (hg_cdf_f64(g, omc, opc) + alpha * hg_partial_second_moment(g, omc, opc)) / n
}

/// `(1 − cos θ, 1 + cos θ)` of the Draine inverse CDF at `xi ∈ [0, 1)` (sanitised g, α).
pub(super) fn draine_sample_terms(g: f32, alpha: f32, xi: f32) -> (f32, f32) {
    // Mirror g < 0 as in `hg_sample_terms` (ξ ↦ 1 − ξ, swap 1 ∓ μ).
    let (ga, a) = (g.abs() as f64, alpha as f64);
    let xi = if g < 0.0 { 1.0 - xi as f64 } else { xi as f64 };
    let n = 1.0 + a * (1.0 + 2.0 * ga * ga) / 3.0;
    let target = xi * n;
    // Solve G(v) = v + α·M₂(μ(v)) − ξN = 0 on [0, 1]; G' = 1 + αμ² ∈ [1, 1 + α].
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut v = xi;
    let (mut omc, mut opc) = hg_invert_f64(ga, v);
    // 1e-15 in v is below f64 resolution of the terms that matter; 60 bracketed steps reach
    // it even in the pure-bisection worst case (2⁻⁶⁰ ≈ 1e-18).
    for _ in 0..60 {
        let mu = if omc < opc { 1.0 - omc } else { opc - 1.0 };
        let f = v + a * hg_partial_second_moment(ga, omc, opc) - target;
        if f == 0.0 {
            break;
        }
        if f < 0.0 {
            lo = v;
        } else {
            hi = v;
        }
        let mut next = v - f / (1.0 + a * mu * mu);
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        let converged = (next - v).abs() <= 1e-15 || hi - lo <= 1e-15;
        v = next;
        (omc, opc) = hg_invert_f64(ga, v);
        if converged {
            break;
        }
    }
    let (omc, opc) = (omc as f32, opc as f32);
    if g < 0.0 { (opc, omc) } else { (omc, opc) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::media::phase::hg::henyey_greenstein;
    use crate::media::phase::rayleigh::rayleigh;
    use crate::sampling::ONE_MINUS_EPSILON;

    /// Composite 3-point Gauss–Legendre of `f` on `[a, b]` with `n` panels (f64).
    fn gl3(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
        const NODES: [(f64, f64); 3] = [
            (0.5 - 0.387_298_334_620_741_7, 5.0 / 18.0),
            (0.5, 8.0 / 18.0),
            (0.5 + 0.387_298_334_620_741_7, 5.0 / 18.0),
        ];
        let h = (b - a) / n as f64;
        let mut sum = 0.0;
        for i in 0..n {
            for (x, w) in NODES {
                sum += w * f(a + (i as f64 + x) * h);
            }
        }
        sum * h
    }

    /// Draine marginal density of μ in f64 (reference, straight from Draine 2003 eq. 4).
    fn draine_marginal(mu: f64, g: f64, a: f64) -> f64 {
        let n = 1.0 + a * (1.0 + 2.0 * g * g) / 3.0;
        0.5 * (1.0 - g * g) * (1.0 + a * mu * mu) / (n * (1.0 + g * g - 2.0 * g * mu).powf(1.5))
    }

    #[test]
    fn draine_cdf_matches_quadrature() {
        for &(g, a) in
            &[(0.0, 1.0), (1e-5, 3.0), (0.3, 0.5), (0.556, 22.0), (0.9, 100.0), (-0.6, 10.0)]
        {
            for i in 0..=20 {
                let mu = -1.0 + 0.1 * i as f64;
                // 20 000 panels of width ≤ 1e-4 resolve the narrowest lobe here (g = 0.9:
                // width (1 − g)²/(2g) ≈ 5e-3 in μ).
                let q = gl3(-1.0, mu, 20_000, |x| draine_marginal(x, g, a));
                let f = draine_cdf_f64(mu, g, a);
                // 1200-node quadrature of a smooth integrand is accurate to ~1e-12; 1e-9 leaves
                // room for the f64 round-off of the closed form.
                assert!((f - q).abs() < 1e-9, "g = {g}, α = {a}, μ = {mu}: {f} vs {q}");
            }
        }
    }

    #[test]
    fn draine_sample_inverts_cdf() {
        for &(g, a) in &[
            (0.0f32, 1.0f32),
            (1e-6, 5.0),
            (0.556, 22.0),
            (0.625, 36.0),
            (0.9999, 50.0),
            (-0.7, 250.0),
            (0.3, 1e4),
            (0.5, 0.0),
        ] {
            for i in 0..=100 {
                let xi = (i as f32 / 100.0).min(ONE_MINUS_EPSILON);
                let (omc, opc) = draine_sample_terms(g, a, xi);
                let mu = if omc < opc { 1.0 - omc as f64 } else { opc as f64 - 1.0 };
                let f = draine_cdf_f64(mu, g as f64, a as f64);
                // f64 Newton to 1e-15, then rounding 1 ∓ μ to f32 (relative 6e-8) moves the
                // CDF by ≤ a few 1e-7 (bounded log-derivative of the CDF in these terms).
                assert!((f - xi as f64).abs() < 2e-6, "g = {g}, α = {a}, xi = {xi}: F = {f}");
            }
        }
    }

    #[test]
    fn draine_special_cases_reduce_to_hg_and_rayleigh() {
        for i in 0..=20 {
            let c = -1.0 + 0.1 * i as f32;
            // Same f32 expression up to a factor of exactly 1: 1e-6 relative is a few ulp.
            let (d, h) = (draine(c, 0.7, 0.0), henyey_greenstein(c, 0.7));
            assert!((d - h).abs() <= 1e-6 * h, "α = 0, cos = {c}: {d} vs {h}");
            let (d, r) = (draine(c, 0.0, 1.0), rayleigh(c));
            assert!((d - r).abs() <= 1e-6 * r, "g = 0, α = 1, cos = {c}: {d} vs {r}");
        }
    }

    #[test]
    fn draine_mean_cosine_matches_quadrature() {
        for &(g, a) in &[(0.0f32, 1.0f32), (0.3, 0.5), (0.556, 22.0), (0.9, 100.0), (-0.6, 10.0)] {
            let q = gl3(-1.0, 1.0, 2000, |x| x * draine_marginal(x, g as f64, a as f64));
            let m = draine_mean_cosine(g, a) as f64;
            // f32 closed form vs converged f64 quadrature: 1e-6 is ~10 ulp.
            assert!((m - q).abs() < 1e-6, "g = {g}, α = {a}: formula {m} vs quadrature {q}");
        }
        // The form suggested in the brief, g(1 + 3α(4 + g²)/(5(3 + α(1 + 2g²)))), exceeds 1
        // for g → 1; ours tends to 1 as it must.
        let m = draine_mean_cosine(0.9999, 100.0);
        assert!(m <= 1.0 && m > 0.999, "g → 1: mean cosine {m}");
    }
}
