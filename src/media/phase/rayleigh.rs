//! Rayleigh scattering by molecules for unpolarised light: its density and exact
//! inverse-CDF sampler (Cardano's root of the cubic CDF, in hyperbolic form).

use std::f32::consts::{FRAC_1_PI, TAU};

use glam::{Vec2, Vec3};

use super::angles::{clamp_unit, direction_about, sanitize_dir};

/// Rayleigh phase function (Rayleigh 1871; Chandrasekhar 1950, "Radiative Transfer", §17)
/// for unpolarised light, `p = 3/(16π)·(1 + cos²θ)` in sr⁻¹; `cos θ` clamped to `[−1, 1]`
/// (NaN → 0).
pub fn rayleigh(cos_theta: f32) -> f32 {
    if cos_theta.is_nan() {
        return 0.0;
    }
    let c = cos_theta.clamp(-1.0, 1.0);
    3.0 / 16.0 * FRAC_1_PI * (1.0 + c * c)
}

/// Exact inverse-CDF sample of the Rayleigh phase function about `−wo`. The CDF of
/// `μ = cos θ` is `(μ³ + 3μ + 4)/8`; the depressed cubic `μ³ + 3μ + (4 − 8ξ) = 0` has one
/// real root, which Cardano's formula gives in the cancellation-free hyperbolic form
/// `μ = −2·sinh(asinh(2 − 4ξ)/3)` (derived here). `wo` and `u` as in
/// [`sample_henyey_greenstein`](super::sample_henyey_greenstein).
pub fn sample_rayleigh(wo: Vec3, u: Vec2) -> Vec3 {
    let wo = sanitize_dir(wo).unwrap_or(Vec3::Z);
    let (omc, opc) = rayleigh_sample_terms(clamp_unit(u.x));
    direction_about(-wo, omc, opc, TAU * clamp_unit(u.y))
}

/// `(1 − cos θ, 1 + cos θ)` of the Rayleigh inverse CDF, `μ = −2 sinh(asinh(2 − 4ξ)/3)`.
#[inline]
pub(super) fn rayleigh_sample_terms(xi: f32) -> (f32, f32) {
    let mu = (-2.0 * ((2.0 - 4.0 * xi as f64).asinh() / 3.0).sinh()).clamp(-1.0, 1.0);
    ((1.0 - mu) as f32, (1.0 + mu) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::ONE_MINUS_EPSILON;

    #[test]
    fn rayleigh_sample_inverts_cdf() {
        for i in 0..=100 {
            let xi = (i as f32 / 100.0).min(ONE_MINUS_EPSILON);
            let (omc, opc) = rayleigh_sample_terms(xi);
            let mu = 0.5 * (opc as f64 - omc as f64);
            let f = (mu * mu * mu + 3.0 * mu + 4.0) / 8.0;
            // f64 solve, f32 output: ≤ 1 ulp of μ ≈ 6e-8 times the density bound 3/4.
            assert!((f - xi as f64).abs() < 1e-6, "xi = {xi}: F(μ) = {f}");
        }
    }
}
