//! The Henyey–Greenstein lobe (Henyey & Greenstein 1941; PBR 4e §11.3.1): its density in
//! the cancellation-free form, its exact inverse-CDF sampler, and the `f64` inversion and
//! partial second moment that the Draine sampler builds on.

use std::f32::consts::TAU;

use glam::{Vec2, Vec3};

use super::angles::{INV_4PI, clamp_unit, direction_about, sanitize_dir};

/// Largest |g| accepted; HG and Draine become Dirac deltas at |g| = 1.
pub const MAX_ABS_G: f32 = 0.9999;

/// Henyey–Greenstein phase function (Henyey & Greenstein 1941; PBR 4e §11.3.1)
/// `p = (1 − g²)/(4π·(1 + g² − 2g cos θ)^{3/2})` in sr⁻¹, with `cos θ ∈ [−1, 1]` (clamped)
/// in this module's convention (θ = 0 forward) and `g` clamped to `[−0.9999, 0.9999]`.
/// Returns 0 for NaN `cos_theta`.
pub fn henyey_greenstein(cos_theta: f32, g: f32) -> f32 {
    if cos_theta.is_nan() {
        return 0.0;
    }
    let c = cos_theta.clamp(-1.0, 1.0);
    hg_terms(1.0 - c, 1.0 + c, sanitize_g(g))
}

/// Exact inverse-CDF sample of the HG lobe about the forward direction `−wo` (PBR 4e §11.3.1
/// inversion `cos θ = (1 + g² − ((1 − g²)/(1 − g + 2gξ))²)/(2g)`, rewritten without the
/// division by g and without cancellation). With `ξ = u.x`, `h = 1 − |g|` and
/// `D = h + 2|g|ξ`, the inversion factors exactly into
/// `1 − cos θ = 2h²(1 − ξ)(1 + |g|ξ)/D²` and `1 + cos θ = 2(1 + |g|)²ξ(h + |g|ξ)/D²`
/// (derived here by factoring the numerator, which vanishes at ξ = 1 resp. ξ = 0), for
/// `g ≥ 0`; `g < 0` mirrors `cos θ`. Both forms are exact at g = 0 (uniform `cos θ`) and keep
/// full relative precision for |g| → 0.9999.
///
/// `wo` should be unit (it is normalised if not; a zero or NaN `wo` falls back to +Z);
/// `g` is clamped to `[−0.9999, 0.9999]` (NaN → 0); `u` is clamped into `[0, 1)²`.
pub fn sample_henyey_greenstein(wo: Vec3, g: f32, u: Vec2) -> Vec3 {
    let wo = sanitize_dir(wo).unwrap_or(Vec3::Z);
    let (omc, opc) = hg_sample_terms(sanitize_g(g), clamp_unit(u.x));
    direction_about(-wo, omc, opc, TAU * clamp_unit(u.y))
}

/// Clamp g into `[−MAX_ABS_G, MAX_ABS_G]`, NaN → 0.
#[inline]
pub(super) fn sanitize_g(g: f32) -> f32 {
    if g.is_nan() { 0.0 } else { g.clamp(-MAX_ABS_G, MAX_ABS_G) }
}

/// HG value from `1 − cos θ`, `1 + cos θ` and a sanitised g. `1 + g² − 2g cos θ` is written
/// as `(1 − g)² + 2g(1 − cos θ)` for g ≥ 0 and `(1 + g)² + 2|g|(1 + cos θ)` for g < 0: sums of
/// non-negative terms, exact at the peak.
#[inline]
pub(super) fn hg_terms(omc: f32, opc: f32, g: f32) -> f32 {
    let denom = if g >= 0.0 {
        (1.0 - g) * (1.0 - g) + 2.0 * g * omc
    } else {
        (1.0 + g) * (1.0 + g) - 2.0 * g * opc
    };
    INV_4PI * (1.0 - g) * (1.0 + g) / (denom * denom.sqrt())
}

/// `(1 − cos θ, 1 + cos θ)` of the HG inverse CDF at `xi ∈ [0, 1)`, sanitised `g`.
#[inline]
pub(super) fn hg_sample_terms(g: f32, xi: f32) -> (f32, f32) {
    // g < 0 is the mirror image of |g|: F_g(μ) = 1 − F_|g|(−μ), so invert |g| at 1 − ξ and
    // swap 1 ∓ μ (keeps ξ ↦ μ increasing, a true inverse CDF).
    if g < 0.0 {
        let (omc, opc) = hg_sample_terms(-g, 1.0 - xi);
        return (opc, omc);
    }
    let ga = g;
    let h = 1.0 - ga;
    let d = h + 2.0 * ga * xi;
    let inv_d2 = 1.0 / (d * d);
    let omc = 2.0 * h * h * (1.0 - xi) * (1.0 + ga * xi) * inv_d2;
    let opc = 2.0 * (1.0 + ga) * (1.0 + ga) * xi * (h + ga * xi) * inv_d2;
    (omc.clamp(0.0, 2.0), opc.clamp(0.0, 2.0))
}

/// `(1 − cos θ, 1 + cos θ)` of the HG inverse CDF in `f64`, for `g ∈ [0, 1)`.
#[inline]
pub(super) fn hg_invert_f64(g: f64, v: f64) -> (f64, f64) {
    let h = 1.0 - g;
    let d = h + 2.0 * g * v;
    let inv_d2 = 1.0 / (d * d);
    let omc = 2.0 * h * h * (1.0 - v) * (1.0 + g * v) * inv_d2;
    let opc = 2.0 * (1.0 + g) * (1.0 + g) * v * (h + g * v) * inv_d2;
    (omc.clamp(0.0, 2.0), opc.clamp(0.0, 2.0))
}

/// Partial second moment of the HG cos θ marginal, `M₂(μ) = ∫_{−1}^{μ} x² f(x) dx` with
/// `f(x) = (1 − g²)/(2(1 + g² − 2gx)^{3/2})`, `g ∈ [0, 1)`, from `1 ∓ μ`.
///
/// Derived here: with `s = √(1 + g² − 2gμ)`, `u = 1 + g`, `A = 1 + g²`, `P = us`, the
/// substitution `x = (A − t²)/(2g)` makes the integrand rational in t; collecting the
/// antiderivative and cancelling the `1/g²` analytically gives
/// `M₂ = (1 − g²)(1 + μ)·Q / (3(u + s)·P·(A + P))` with
/// `Q = μ(3A − P) + (1 − μ)(3A + P)(A(1 − μ) − 2gμ)/(A + P)`, regular at g = 0
/// (where it reduces to `(1 + μ³)/6`).
#[inline]
pub(super) fn hg_partial_second_moment(g: f64, omc: f64, opc: f64) -> f64 {
    let mu = if omc < opc { 1.0 - omc } else { opc - 1.0 };
    let (u, a) = (1.0 + g, 1.0 + g * g);
    let s = ((1.0 - g) * (1.0 - g) + 2.0 * g * omc).sqrt();
    let p = u * s;
    let q = mu * (3.0 * a - p) + omc * (3.0 * a + p) * (a * omc - 2.0 * g * mu) / (a + p);
    (1.0 - g) * u * opc * q / (3.0 * (u + s) * p * (a + p))
}

/// HG CDF of μ from `1 ∓ μ`, `F₀ = (1 − g)(1 + μ)/(s(1 + g + s))`, g ∈ [0, 1) (the stable
/// form of `(1 − g²)/(2g)·(1/s − 1/(1 + g))`).
#[cfg(test)]
pub(super) fn hg_cdf_f64(g: f64, omc: f64, opc: f64) -> f64 {
    let s = ((1.0 - g) * (1.0 - g) + 2.0 * g * omc).sqrt();
    (1.0 - g) * opc / (s * (1.0 + g + s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::ONE_MINUS_EPSILON;

    #[test]
    fn hg_matches_textbook_formula() {
        for &g in &[-0.9f32, -0.3, 0.0, 0.5, 0.95] {
            for i in 0..=20 {
                let c = -1.0 + 0.1 * i as f32;
                let (gd, cd) = (g as f64, c as f64);
                let reference = ((1.0 - gd * gd)
                    / (4.0 * std::f64::consts::PI * (1.0 + gd * gd - 2.0 * gd * cd).powf(1.5)))
                    as f32;
                let v = henyey_greenstein(c, g);
                // f64 textbook form vs the cancellation-free f32 form: 1e-5 relative is ~100
                // f32 ulp, far below any modelling error.
                assert!(
                    (v - reference).abs() <= 1e-5 * reference,
                    "g = {g}, cos = {c}: {v} vs {reference}"
                );
            }
        }
    }

    #[test]
    fn hg_sample_inverts_cdf_at_extreme_g() {
        for &g in &[-0.9999f32, -0.99, -0.5, -1e-6, 0.0, 1e-6, 0.5, 0.99, 0.9999] {
            for i in 0..=200 {
                let xi = (i as f32 / 200.0).min(ONE_MINUS_EPSILON);
                let (omc, opc) = hg_sample_terms(g, xi);
                assert!(omc.is_finite() && opc.is_finite(), "g = {g}, xi = {xi}: non-finite");
                // The two are computed independently; their sum must be 2 (to f32 round-off,
                // a few ulp of 2).
                assert!((omc + opc - 2.0).abs() < 1e-5, "g = {g}, xi = {xi}: {omc} + {opc} != 2");
                // CDF round trip in f64, mirrored for g < 0.
                // F_g(μ) = 1 − F_|g|(−μ) for g < 0.
                let f = if g < 0.0 {
                    1.0 - hg_cdf_f64(-g as f64, opc as f64, omc as f64)
                } else {
                    hg_cdf_f64(g as f64, omc as f64, opc as f64)
                };
                let x = xi as f64;
                // f32 inversion: the relative error of 1 ∓ μ is a few ulp, which maps to a CDF
                // error of a few 1e-7 (the CDF has bounded log-derivative in these terms).
                assert!((f - x).abs() < 2e-6, "g = {g}, xi = {xi}: F(μ(ξ)) = {f}");
            }
        }
        // |g| = 1e-6 is isotropic to first order: μ = 2ξ − 1 + O(g).
        for i in 0..=10 {
            let xi = i as f32 / 10.0;
            let (omc, opc) = hg_sample_terms(1e-6, xi);
            let mu = 0.5 * (opc - omc);
            // O(g) deviation (≤ 1e-6) plus f32 round-off.
            assert!((mu - (2.0 * xi - 1.0)).abs() < 1e-5, "g = 1e-6, xi = {xi}: μ = {mu}");
        }
    }
}
