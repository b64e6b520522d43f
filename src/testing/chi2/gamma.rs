//! Special functions for the χ² p-value: ln Γ and the regularised incomplete gamma.

use std::f64::consts::TAU;

/// ln Γ(x) for x > 0: shift to x ≥ 10 with Γ(x) = Γ(x + 1)/x, then Stirling's series
/// (Abramowitz & Stegun 6.1.40) through the x⁻⁷ term; truncation error < 1e-12 at x ≥ 10.
pub fn ln_gamma(x: f64) -> f64 {
    if !(x > 0.0) {
        return f64::NAN;
    }
    let (mut x, mut shift) = (x, 0.0);
    while x < 10.0 {
        shift -= x.ln();
        x += 1.0;
    }
    let inv = 1.0 / x;
    let inv2 = inv * inv;
    let series = inv * (1.0 / 12.0 - inv2 * (1.0 / 360.0 - inv2 * (1.0 / 1260.0 - inv2 / 1680.0)));
    shift + (x - 0.5) * x.ln() - x + 0.5 * TAU.ln() + series
}

/// Regularised lower incomplete gamma `P(a, x) = γ(a, x)/Γ(a)`, a > 0, x ≥ 0.
/// Series (A&S 6.5.29) for x < a + 1, else 1 − Q from the continued fraction.
pub fn gamma_p(a: f64, x: f64) -> f64 {
    if !(x > 0.0) {
        return 0.0;
    }
    if x < a + 1.0 { gamma_p_series(a, x) } else { 1.0 - gamma_q_cf(a, x) }
}

/// Regularised upper incomplete gamma `Q(a, x) = 1 − P(a, x)`, computed directly in the tail
/// so tiny p-values keep relative precision.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if !(x > 0.0) {
        return 1.0;
    }
    if x < a + 1.0 { 1.0 - gamma_p_series(a, x) } else { gamma_q_cf(a, x) }
}

/// `P(a,x) = e^{−x} x^a / Γ(a+1) · Σ_{n≥0} x^n / ((a+1)⋯(a+n))` (A&S 6.5.29).
fn gamma_p_series(a: f64, x: f64) -> f64 {
    let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
    for _ in 0..10_000 {
        ap += 1.0;
        term *= x / ap;
        sum += term;
        if term.abs() < sum.abs() * 1e-16 {
            break;
        }
    }
    (sum.ln() - x + a * x.ln() - ln_gamma(a)).exp()
}

/// Legendre's continued fraction for Q(a, x) (A&S 6.5.31), evaluated with the modified Lentz
/// algorithm (Lentz 1976; Thompson & Barnett 1986).
fn gamma_q_cf(a: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    // Even form: Q = e^{-x} x^a / Γ(a) · 1/(b₁ − a₁/(b₂ − a₂/(b₃ − …))),
    // b_k = x + 2k − 1 − a, a_k = k (k − a).
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / TINY;
    let mut d = 1.0 / b;
    let mut h = d;
    for k in 1..10_000 {
        let an = -(k as f64) * (k as f64 - a);
        b += 2.0;
        d = an * d + b;
        if d.abs() < TINY {
            d = TINY;
        }
        c = b + an / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (h.ln() - x + a * x.ln() - ln_gamma(a)).exp()
}

/// CDF of the χ² distribution with `k` degrees of freedom: `P(k/2, x/2)`.
pub fn chi2_cdf(x: f64, k: f64) -> f64 {
    gamma_p(0.5 * k, 0.5 * x)
}

/// Survival function (p-value) of χ²(k): `Q(k/2, x/2)`.
pub fn chi2_sf(x: f64, k: f64) -> f64 {
    gamma_q(0.5 * k, 0.5 * x)
}
