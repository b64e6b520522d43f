//! Single-scattering energy of the rough dielectric interface, for energy compensation by
//! albedo scaling (Turquin 2019, "Practical multiple scattering compensation for microfacet
//! models", Weta Digital tech. report, §3–4).
//!
//! `E(μ, α, η)` is what one interaction with the GGX dielectric of
//! [`super::DielectricBsdf`] returns of the light leaving towards `wo` (cos θo = μ, relative
//! IOR η seen from `wo`'s side), reflection plus transmission in importance units (the
//! transmitted part × η², undoing radiance scaling). A smooth interface has E = 1; a rough
//! one loses the light that bounces between microfacets more than once. Scaling the lobe by
//! `1/E(μo)` returns that energy with the single-scattering lobe's own shape and R/T split
//! (the approximation: the lost light is redistributed like the first bounce, and the
//! scale depends on `wo` only, so reciprocity holds only to first order).
//!
//! The table is computed once, at Build when a material needs it
//! ([`super::prepare_albedo_tables`]; else on first use), from the uncompensated lobe:
//! 12 μ × 12 √α × 13 ln η grid points (η from 1/3 to 3, so both sides of glass, water and
//! diamond-like media), each an average of 16 × 16 stratified microfacet normals × 2
//! stratified lobe choices (~1 M lobe evaluations, split over the rayon pool unless it is
//! first used inside a rayon worker, where it runs on that thread). The estimate is within
//! ~5e-3 of the integral away from the critical angle; trilinear lookup adds ~1e-2 where
//! E bends fastest (inside, near total internal reflection). Measured by the furnace tests
//! in `tests/glass.rs`.

use std::sync::LazyLock;

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::dielectric_lobe::DielectricBsdf;
use crate::spectral::SampledSpectrum;

const N_MU: usize = 12;
const N_R: usize = 12;
const N_ETA: usize = 13;
/// Stratified microfacet samples per axis at each grid point.
const STRATA: usize = 16;
/// Smallest μ on the grid (at μ = 0, `wo` lies in the surface).
const MU_MIN: f32 = 0.02;
/// ln of the largest tabulated η (the smallest is its inverse).
const LN_ETA_MAX: f32 = 1.098_612_3; // ln 3

/// The tabulated single-scattering energy.
#[derive(Debug)]
pub struct DielectricAlbedo {
    /// `e[(k * N_R + i) * N_MU + j]`: η index k, roughness index i, μ index j.
    e: Vec<f32>,
}

/// The table, computed at Build ([`super::prepare_albedo_tables`]) or on first use.
pub static DIELECTRIC_ALBEDO: LazyLock<DielectricAlbedo> = LazyLock::new(DielectricAlbedo::compute);

fn mu_at(j: usize) -> f32 {
    MU_MIN + (1.0 - MU_MIN) * j as f32 / (N_MU - 1) as f32
}

fn alpha_at(i: usize) -> f32 {
    let r = i as f32 / (N_R - 1) as f32;
    r * r
}

fn eta_at(k: usize) -> f32 {
    (-LN_ETA_MAX + 2.0 * LN_ETA_MAX * k as f32 / (N_ETA - 1) as f32).exp()
}

/// One interaction's energy for `wo` in the upper hemisphere, uncompensated.
fn energy(alpha: f32, eta: f32, mu: f32) -> f32 {
    let b = DielectricBsdf::new(eta, alpha, SampledSpectrum::ONE, false);
    if b.is_smooth() {
        return 1.0;
    }
    let wo = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let mut sum = 0.0f64;
    let n = STRATA * STRATA * 2;
    for a in 0..STRATA {
        for c in 0..STRATA {
            for l in 0..2 {
                let u =
                    Vec2::new((a as f32 + 0.5) / STRATA as f32, (c as f32 + 0.5) / STRATA as f32);
                let u_lobe = (l as f32 + 0.5) / 2.0;
                if let Some(s) = b.sample_uncompensated(wo, u_lobe, u) {
                    let mut w = (s.f[0] * s.wi.z.abs() / s.pdf) as f64;
                    if s.wi.z < 0.0 {
                        w *= (eta * eta) as f64;
                    }
                    sum += w;
                }
            }
        }
    }
    ((sum / n as f64) as f32).clamp(0.0, 1.0)
}

impl DielectricAlbedo {
    fn compute() -> Self {
        let cell = |idx: usize| {
            let (k, rest) = (idx / (N_R * N_MU), idx % (N_R * N_MU));
            let (i, j) = (rest / N_MU, rest % N_MU);
            energy(alpha_at(i), eta_at(k), mu_at(j))
        };
        let cells = 0..N_ETA * N_R * N_MU;
        // Built at Build by `prepare_albedo_tables`. A first use inside a rayon worker (a
        // caller that skipped that) computes on this thread alone: a parallel loop here
        // would let the worker, while it waits for its stolen halves, steal an outer job
        // that touches this same `LazyLock`, and deadlock (rayon#592, #1251). The result is
        // the same either way (each cell is computed independently).
        let e = if rayon::current_thread_index().is_some() {
            cells.map(cell).collect()
        } else {
            cells.into_par_iter().map(cell).collect()
        };
        Self { e }
    }

    /// E(μ, α, η): the uncompensated lobe's energy for `wo` at cos θ = μ with relative IOR
    /// η seen from `wo`'s side, trilinear in (μ, √α, ln η); η outside [1/3, 3] clamps.
    #[inline]
    pub fn e(&self, mu: f32, alpha: f32, eta: f32) -> f32 {
        let pos = |x: f32, n: usize| {
            let x = x.clamp(0.0, 1.0) * (n - 1) as f32;
            let i = (x as usize).min(n - 2);
            (i, (x - i as f32).clamp(0.0, 1.0))
        };
        let (j, fm) = pos((mu.abs() - MU_MIN) / (1.0 - MU_MIN), N_MU);
        let (i, fr) = pos(alpha.max(0.0).sqrt(), N_R);
        let (k, fe) = pos((eta.max(1e-6).ln() + LN_ETA_MAX) / (2.0 * LN_ETA_MAX), N_ETA);
        let at = |k: usize, i: usize, j: usize| self.e[(k * N_R + i) * N_MU + j];
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let plane = |k: usize| {
            lerp(
                lerp(at(k, i, j), at(k, i, j + 1), fm),
                lerp(at(k, i + 1, j), at(k, i + 1, j + 1), fm),
                fr,
            )
        };
        lerp(plane(k), plane(k + 1), fe)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Computed inside a rayon worker (on that thread alone) the table equals the one
    /// computed over the pool, and 256 jobs of an 8-thread pool that all wait for it
    /// through one `OnceLock` finish (with the nested parallel loop this hung about one run
    /// in three). A hang fails the test after two minutes instead of hanging it.
    #[test]
    fn table_inside_a_rayon_worker_is_the_same_and_does_not_hang() {
        let outside = DielectricAlbedo::compute();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(8).build().unwrap();
            let inside = pool.install(|| {
                let once = std::sync::OnceLock::new();
                let tables: Vec<Vec<f32>> = (0..256)
                    .into_par_iter()
                    .map(|i| {
                        // Jobs of uneven length, so idle workers steal inner halves.
                        let t0 = std::time::Instant::now();
                        while t0.elapsed().as_micros() < (i % 5) as u128 * 300 {}
                        once.get_or_init(DielectricAlbedo::compute).e.clone()
                    })
                    .collect();
                assert!(tables.windows(2).all(|w| w[0] == w[1]));
                tables[0].clone()
            });
            let _ = tx.send(inside);
        });
        let inside = rx
            .recv_timeout(std::time::Duration::from_secs(120))
            .expect("the table built inside rayon workers within two minutes");
        assert_eq!(inside, outside.e);
    }

    #[test]
    fn smooth_and_index_matched_interfaces_keep_everything() {
        let t = &*DIELECTRIC_ALBEDO;
        for mu in [0.1f32, 0.5, 1.0] {
            assert!((t.e(mu, 0.0, 1.5) - 1.0).abs() < 1e-4, "smooth: {}", t.e(mu, 0.0, 1.5));
            // η = 1 is the middle grid plane: no interface.
            assert!((t.e(mu, 0.5, 1.0) - 1.0).abs() < 1e-4, "η = 1: {}", t.e(mu, 0.5, 1.0));
        }
        // Rough interfaces lose energy, more with roughness.
        let (a, b) = (t.e(0.7, 0.1, 1.5), t.e(0.7, 0.8, 1.5));
        assert!(b < a && a < 1.0, "E(α = 0.1) = {a}, E(α = 0.8) = {b}");
    }
}
