//! Directional albedo of the single-scattering GGX (Trowbridge–Reitz + Smith) reflection
//! lobe with F = 1, for the multiple-scattering energy compensation of Kulla & Conty 2017
//! ("Revisiting Physically Based Shading at Imageworks", SIGGRAPH course notes, §2.1–2.2).
//!
//! `E(μ, α) = ∫ D(h) G₂(wo, wi) / (4 μo μi) · μi dωi` is what the lobe returns of light
//! arriving at cos θ = μ; single-scattering GGX loses `1 − E` (the light that bounces
//! between microfacets more than once). The compensation lobe
//! `f_ms = (1 − E(μo))(1 − E(μi)) / (π (1 − E_avg))`, with the cosine-weighted average
//! `E_avg(α) = 2∫₀¹ E(μ) μ dμ`, returns exactly that energy for a white conductor
//! (its albedo is `1 − E(μo)`), and it is reciprocal.
//!
//! The table is computed once (at Build when a material needs it, see
//! [`super::prepare_albedo_tables`]; else on first use), from the lobe itself: 32 × 32
//! (μ, roughness) grid points, each an estimate with 32 × 32 stratified visible-normal
//! samples (Heitz 2018, each sample's weight is exactly `G₂/G₁(wo)` for F = 1), about 1 M
//! lobe evaluations (a one-off cost; the recorded time is in `benches/README.md`). The integrand is smooth, so the stratified estimate is within
//! ~1e-3 of the integral; bilinear lookup between grid points adds a few 1e-3 (measured by
//! the furnace test in `metal_rough.rs`).

use std::sync::LazyLock;

use glam::{Vec2, Vec3};

use super::microfacet::{MIN_ALPHA, TrowbridgeReitz};

/// Grid points along μ = cos θo (from [`MU_MIN`] to 1) and along roughness r = √α (0 to 1).
const N: usize = 32;
/// Samples per axis of the stratified estimate at each grid point.
const STRATA: usize = 32;
/// Smallest μ on the grid: at μ = 0 the direction lies in the surface and E is a limit.
const MU_MIN: f32 = 1e-3;

/// The tabulated E(μ, α) and E_avg(α).
#[derive(Debug)]
pub struct GgxAlbedo {
    /// `e[i][j]`: roughness index i, μ index j.
    e: Vec<[f32; N]>,
    /// `e_avg[i]`: roughness index i.
    e_avg: [f32; N],
}

/// The table, computed at Build ([`super::prepare_albedo_tables`]) or on first use (serial,
/// so a first use inside a rayon worker is safe too).
pub static GGX_ALBEDO: LazyLock<GgxAlbedo> = LazyLock::new(GgxAlbedo::compute);

fn mu_at(j: usize) -> f32 {
    MU_MIN + (1.0 - MU_MIN) * j as f32 / (N - 1) as f32
}

fn alpha_at(i: usize) -> f32 {
    let r = i as f32 / (N - 1) as f32;
    (r * r).max(MIN_ALPHA)
}

impl GgxAlbedo {
    fn compute() -> Self {
        let mut e = vec![[0.0f32; N]; N];
        let mut e_avg = [0.0f32; N];
        for (i, row) in e.iter_mut().enumerate() {
            let d = TrowbridgeReitz::isotropic(alpha_at(i));
            for (j, cell) in row.iter_mut().enumerate() {
                let mu = mu_at(j);
                let wo = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
                let g1 = d.g1(wo);
                let mut sum = 0.0f64;
                for a in 0..STRATA {
                    for b in 0..STRATA {
                        let u = Vec2::new(
                            (a as f32 + 0.5) / STRATA as f32,
                            (b as f32 + 0.5) / STRATA as f32,
                        );
                        let wm = d.sample_wm(wo, u);
                        let wi = 2.0 * wo.dot(wm) * wm - wo;
                        if wi.z > 0.0 && g1 > 0.0 {
                            sum += (d.g(wo, wi) / g1) as f64;
                        }
                    }
                }
                *cell = ((sum / (STRATA * STRATA) as f64) as f32).clamp(0.0, 1.0);
            }
            // E_avg = 2∫ E μ dμ: trapezoid rule over the grid, the [0, MU_MIN] sliver
            // (weight < 1e-6) taken at the first grid value.
            let mut acc = (MU_MIN * MU_MIN) as f64 * row[0] as f64;
            for j in 0..N - 1 {
                let (m0, m1) = (mu_at(j) as f64, mu_at(j + 1) as f64);
                acc += (m1 - m0) * (row[j] as f64 * m0 + row[j + 1] as f64 * m1);
            }
            e_avg[i] = (acc as f32).clamp(0.0, 1.0);
        }
        Self { e, e_avg }
    }

    /// Fractional grid position of roughness for α (r = √α).
    #[inline]
    fn r_pos(alpha: f32) -> (usize, f32) {
        let x = alpha.clamp(0.0, 1.0).sqrt() * (N - 1) as f32;
        let i = (x as usize).min(N - 2);
        (i, (x - i as f32).clamp(0.0, 1.0))
    }

    /// E(μ, α): the directional albedo of the F = 1 GGX lobe, bilinear in (μ, √α).
    #[inline]
    pub fn e(&self, mu: f32, alpha: f32) -> f32 {
        let (i, fr) = Self::r_pos(alpha);
        let y = ((mu.clamp(MU_MIN, 1.0) - MU_MIN) / (1.0 - MU_MIN)) * (N - 1) as f32;
        let j = (y as usize).min(N - 2);
        let fm = (y - j as f32).clamp(0.0, 1.0);
        let row = |i: usize| self.e[i][j] * (1.0 - fm) + self.e[i][j + 1] * fm;
        row(i) * (1.0 - fr) + row(i + 1) * fr
    }

    /// E_avg(α) = 2∫₀¹ E(μ, α) μ dμ, linear in √α.
    #[inline]
    pub fn e_avg(&self, alpha: f32) -> f32 {
        let (i, fr) = Self::r_pos(alpha);
        self.e_avg[i] * (1.0 - fr) + self.e_avg[i + 1] * fr
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_lobes_keep_their_energy_and_rough_ones_lose_some() {
        let t = &*GGX_ALBEDO;
        // α → 0: a mirror reflects everything (E = 1) at any angle.
        for mu in [0.05f32, 0.5, 1.0] {
            assert!((t.e(mu, MIN_ALPHA) - 1.0).abs() < 2e-3, "E({mu}, 0) = {}", t.e(mu, 0.0));
        }
        // Energy lost grows with roughness (at grazing angles the height-correlated Smith
        // lobe keeps more: light skims the microsurface's tops, see the quadrature test).
        assert!(t.e(1.0, 1.0) < t.e(1.0, 0.25) && t.e(1.0, 0.25) < t.e(1.0, 0.01));
        assert!(t.e_avg(1.0) < t.e_avg(0.5) && t.e_avg(0.5) < t.e_avg(0.1));
        assert!((t.e_avg(MIN_ALPHA) - 1.0).abs() < 2e-3);
    }

    /// The table against an independent midpoint quadrature of D G₂ / (4 μo μi) μi over the
    /// hemisphere (no visible-normal sampling involved), on and between grid points.
    #[test]
    fn table_matches_quadrature() {
        let t = &*GGX_ALBEDO;
        for (mu, alpha) in [
            (1.0f32, 1.0f32),
            (0.5, 0.25),
            (0.2, 0.6),
            (0.8, 0.05),
            (0.33, 0.41),
            (0.05, 1.0),
            (0.05, 0.3),
        ] {
            let d = TrowbridgeReitz::isotropic(alpha);
            let wo = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
            let (nt, np) = (600usize, 1200usize);
            let (dt, dp) =
                (std::f64::consts::FRAC_PI_2 / nt as f64, std::f64::consts::TAU / np as f64);
            let mut acc = 0.0f64;
            for i in 0..nt {
                let th = (i as f64 + 0.5) * dt;
                for k in 0..np {
                    let ph = (k as f64 + 0.5) * dp;
                    let wi = Vec3::new(
                        (th.sin() * ph.cos()) as f32,
                        (th.sin() * ph.sin()) as f32,
                        th.cos() as f32,
                    );
                    let h = (wo + wi).normalize();
                    let f = d.d(h) * d.visibility(wo, wi);
                    acc += f as f64 * th.cos() * th.sin() * dt * dp;
                }
            }
            let e = t.e(mu, alpha);
            // Stratified estimate (~1e-3) + bilinear interpolation between grid points
            // (~3e-3 where E curves fastest, at low μ) + the quadrature's own error (α ≥ 0.05
            // keeps the lobe wide enough for this grid: ~1e-3).
            assert!((e as f64 - acc).abs() < 6e-3, "E({mu}, {alpha}): table {e}, quadrature {acc}");
        }
    }
}
