//! Phase functions of participating media: isotropic, Rayleigh, Henyey–Greenstein (HG) and
//! the Jendersie & d'Eon (2023) approximate-Mie blend of HG and Draine lobes for fog and cloud
//! droplets. This module owns the angular distribution of single scattering only; it knows
//! nothing about media, densities, spectra or integrators.
//!
//! Layout: this file holds the closed [`PhaseFunction`] enum and its dispatch; one file per
//! lobe holds the lobe's density, exact sampler and internals (`hg.rs`, `draine.rs`,
//! `rayleigh.rs`); `mie.rs` the droplet fit that blends HG and Draine; `angles.rs` the
//! input clamps and angle terms they all share.
//!
//! # Conventions
//! * `wo` and `wi` are unit vectors that both point **away** from the scattering point (pbrt-v4
//!   convention): `wo` towards where the light goes (previous path vertex / camera), `wi`
//!   towards where the light comes from.
//! * The scattering angle θ has `cos θ = −wo·wi`; θ = 0 is forward scattering (the light
//!   continues straight on, `wi = −wo`), θ = π is back-scattering (`wi = wo`).
//! * Every phase function is normalised over the sphere, `∫ p(wo, wi) dωi = 1`; values are in
//!   sr⁻¹. All samplers are exact (inverse CDF), so `eval == pdf` for every variant here.
//! * Asymmetry parameters `g` are clamped to `[−0.9999, 0.9999]` (NaN → 0) wherever they are
//!   used, Draine's `α` to `[0, 10⁴]` (NaN → 0) and mixture weights to `[0, 1]` (NaN → 0), so
//!   no input panics or produces NaN.
//!
//! # Precision near strong peaks
//! For `g → ±1` the lobe is narrower than `f32` can resolve through `1 − cos θ` computed as
//! `1 + wo·wi` (the peak half-width ≈ `(1 − g)²/2` in `1 − cos θ` is 5·10⁻⁹ at g = 0.9999,
//! below the `f32` spacing 6·10⁻⁸ near 1). The vector entry points therefore use the exact
//! identities `1 − cos θ = |wo + wi|²/2` and `1 + cos θ = |wo − wi|²/2` (unit vectors), and
//! write `1 + g² − 2g cos θ` as a sum of non-negative terms; the HG sampler returns
//! `1 ∓ cos θ` as products, never as differences (see [`sample_henyey_greenstein`]).

mod angles;
mod draine;
mod hg;
mod mie;
mod rayleigh;

use std::f32::consts::TAU;

use glam::{Vec2, Vec3};

use angles::{INV_4PI, angle_terms, clamp_unit, direction_about, sanitize_dir};
pub use draine::{MAX_DRAINE_ALPHA, draine, draine_mean_cosine, sample_draine};
use draine::{draine_sample_terms, draine_terms, sanitize_alpha};
pub use hg::{MAX_ABS_G, henyey_greenstein, sample_henyey_greenstein};
use hg::{hg_sample_terms, hg_terms, sanitize_g};
pub use mie::{MIE_MAX_DIAMETER_UM, MIE_MIN_DIAMETER_UM};
use rayleigh::rayleigh_sample_terms;
pub use rayleigh::{rayleigh, sample_rayleigh};

/// A phase function: a closed set of normalised angular scattering distributions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseFunction {
    /// Uniform scattering, `p = 1/(4π)`.
    Isotropic,
    /// Rayleigh scattering by molecules, `p = 3/(16π)·(1 + cos²θ)` (see [`rayleigh`]).
    Rayleigh,
    /// Henyey–Greenstein lobe (see [`henyey_greenstein`]).
    HenyeyGreenstein {
        /// Asymmetry parameter (mean cosine), domain `[−0.9999, 0.9999]` (clamped on use);
        /// positive values scatter forward.
        g: f32,
    },
    /// The Jendersie & d'Eon (2023) approximate-Mie blend
    /// `(1 − w_d)·HG(g_hg) + w_d·Draine(g_d, α)`.
    DraineHg {
        /// HG asymmetry, domain `[−0.9999, 0.9999]` (clamped on use).
        g_hg: f32,
        /// Draine asymmetry, domain `[−0.9999, 0.9999]` (clamped on use).
        g_d: f32,
        /// Draine shape parameter α, domain `[0, 10⁴]` (clamped on use).
        alpha: f32,
        /// Weight of the Draine lobe, domain `[0, 1]` (clamped on use).
        w_d: f32,
    },
}

/// A direction drawn from a phase function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseSample {
    /// Phase function value `p(wo, wi)` (sr⁻¹).
    pub p: f32,
    /// Sampled unit direction towards where the light comes from.
    pub wi: Vec3,
    /// Solid-angle pdf of `wi` (sr⁻¹); equals `p` since sampling is exact.
    pub pdf: f32,
}

impl PhaseFunction {
    /// Henyey–Greenstein lobe with `g` clamped to `[−0.9999, 0.9999]` (NaN → 0).
    pub fn henyey_greenstein(g: f32) -> Self {
        Self::HenyeyGreenstein { g: sanitize_g(g) }
    }

    /// Rayleigh phase function.
    pub fn rayleigh() -> Self {
        Self::Rayleigh
    }

    /// Phase function value `p(wo, wi)` in sr⁻¹ for unit `wo`, `wi` (both pointing away from
    /// the scattering point). Returns 0 for non-finite input.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> f32 {
        let (cos, omc, opc) = angle_terms(wo, wi);
        let p = match *self {
            Self::Isotropic => INV_4PI,
            Self::Rayleigh => rayleigh(cos),
            Self::HenyeyGreenstein { g } => hg_terms(omc, opc, sanitize_g(g)),
            Self::DraineHg { g_hg, g_d, alpha, w_d } => {
                let w = sanitize_weight(w_d);
                (1.0 - w) * hg_terms(omc, opc, sanitize_g(g_hg))
                    + w * draine_terms(cos, omc, opc, sanitize_g(g_d), sanitize_alpha(alpha))
            }
        };
        if p.is_finite() && p > 0.0 { p } else { 0.0 }
    }

    /// Solid-angle pdf (sr⁻¹) of [`PhaseFunction::sample`]; equal to [`PhaseFunction::eval`]
    /// because every sampler here is exact.
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.eval(wo, wi)
    }

    /// Sample `wi` given `wo` and `u ∈ [0, 1)²` (clamped; NaN → 0) by inverting the CDF of
    /// the scattering angle (`u.x`) and choosing the azimuth `φ = 2π·u.y` about `−wo`.
    ///
    /// For [`PhaseFunction::DraineHg`] the lobe is chosen with `u.x` (Draine if
    /// `u.x < w_d`), and `u.x` is then remapped to `[0, 1)` within the chosen interval, so
    /// stratification of `u` carries over and no extra dimension is consumed.
    ///
    /// Returns `None` only if `wo` is zero or non-finite.
    pub fn sample(&self, wo: Vec3, u: Vec2) -> Option<PhaseSample> {
        let wo = sanitize_dir(wo)?;
        let (ux, uy) = (clamp_unit(u.x), clamp_unit(u.y));
        let (omc, opc) = match *self {
            Self::Isotropic => (2.0 * (1.0 - ux), 2.0 * ux),
            Self::Rayleigh => rayleigh_sample_terms(ux),
            Self::HenyeyGreenstein { g } => hg_sample_terms(sanitize_g(g), ux),
            Self::DraineHg { g_hg, g_d, alpha, w_d } => {
                let w = sanitize_weight(w_d);
                if ux < w {
                    let ur = clamp_unit(ux / w);
                    draine_sample_terms(sanitize_g(g_d), sanitize_alpha(alpha), ur)
                } else {
                    let ur = clamp_unit((ux - w) / (1.0 - w));
                    hg_sample_terms(sanitize_g(g_hg), ur)
                }
            }
        };
        let wi = direction_about(-wo, omc, opc, TAU * uy);
        let p = self.eval(wo, wi);
        (p > 0.0).then_some(PhaseSample { p, wi, pdf: p })
    }

    /// Mean cosine `⟨cos θ⟩ = ∫ p cos θ dω` of the whole phase function (its "g"):
    /// 0 for isotropic and Rayleigh, `g` for HG, and
    /// `(1 − w_d)·g_hg + w_d·⟨cos θ⟩_Draine(g_d, α)` for the blend (see
    /// [`draine_mean_cosine`]). Parameters are clamped as on evaluation.
    pub fn mean_cosine(&self) -> f32 {
        match *self {
            Self::Isotropic | Self::Rayleigh => 0.0,
            Self::HenyeyGreenstein { g } => sanitize_g(g),
            Self::DraineHg { g_hg, g_d, alpha, w_d } => {
                let w = sanitize_weight(w_d);
                (1.0 - w) * sanitize_g(g_hg) + w * draine_mean_cosine(g_d, alpha)
            }
        }
    }
}

/// Clamp a weight into `[0, 1]`, NaN → 0.
#[inline]
fn sanitize_weight(w: f32) -> f32 {
    if w > 0.0 { w.min(1.0) } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;
    use crate::sampling::sample_uniform_sphere;
    use proptest::prelude::*;

    #[test]
    fn constructors_clamp_parameters() {
        let small = PhaseFunction::mie_droplets(5.0);
        for d in [0.0, -3.0, 1.0, f32::NAN, f32::NEG_INFINITY] {
            assert_eq!(PhaseFunction::mie_droplets(d), small, "d = {d} not clamped to 5 µm");
        }
        let large = PhaseFunction::mie_droplets(50.0);
        for d in [51.0, 1e6, f32::INFINITY] {
            assert_eq!(PhaseFunction::mie_droplets(d), large, "d = {d} not clamped to 50 µm");
        }
        assert_eq!(
            PhaseFunction::henyey_greenstein(2.0),
            PhaseFunction::HenyeyGreenstein { g: 0.9999 }
        );
        assert_eq!(
            PhaseFunction::henyey_greenstein(-1.0),
            PhaseFunction::HenyeyGreenstein { g: -0.9999 }
        );
        assert_eq!(
            PhaseFunction::henyey_greenstein(f32::NAN),
            PhaseFunction::HenyeyGreenstein { g: 0.0 }
        );
        assert_eq!(PhaseFunction::rayleigh(), PhaseFunction::Rayleigh, "rayleigh() variant");
    }

    #[test]
    fn eval_is_reciprocal() {
        let phases = [
            PhaseFunction::Isotropic,
            PhaseFunction::Rayleigh,
            PhaseFunction::henyey_greenstein(0.8),
            PhaseFunction::henyey_greenstein(-0.4),
            PhaseFunction::mie_droplets(12.0),
        ];
        let mut rng = Pcg32::new(7, 11);
        for phase in phases {
            for _ in 0..1000 {
                let wo = sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                let wi = sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                // Every term (dot, |wo ± wi|²) is symmetric bit for bit, so equality is exact.
                assert_eq!(
                    phase.eval(wo, wi),
                    phase.eval(wi, wo),
                    "{phase:?}, wo = {wo}, wi = {wi}"
                );
                assert_eq!(phase.pdf(wo, wi), phase.eval(wo, wi), "{phase:?}: pdf != eval");
            }
        }
    }

    #[test]
    fn degenerate_inputs_do_not_produce_nan() {
        let phase = PhaseFunction::mie_droplets(10.0);
        assert!(phase.sample(Vec3::ZERO, Vec2::splat(0.5)).is_none(), "zero wo must be rejected");
        assert!(phase.sample(Vec3::NAN, Vec2::splat(0.5)).is_none(), "NaN wo must be rejected");
        let s = phase.sample(Vec3::new(0.0, 0.0, 3.0), Vec2::new(f32::NAN, 7.0));
        assert!(s.is_some_and(|s| s.wi.is_finite() && s.pdf > 0.0), "bad u: {s:?}");
        assert_eq!(phase.eval(Vec3::NAN, Vec3::Z), 0.0, "NaN wo must evaluate to 0");
        assert_eq!(henyey_greenstein(f32::NAN, 0.5), 0.0, "NaN cos must evaluate to 0");
        let w = sample_henyey_greenstein(Vec3::ZERO, f32::NAN, Vec2::splat(0.3));
        assert!(w.is_finite(), "free sampler with zero wo: {w}");
    }

    /// Any g (including ±1, beyond, and NaN), any u, any unit wo.
    fn any_g() -> impl Strategy<Value = f32> {
        prop_oneof![
            -1.0f32..=1.0,
            Just(1.0f32),
            Just(-1.0f32),
            Just(0.9999f32),
            Just(-0.9999f32),
            Just(0.0f32),
            Just(f32::NAN),
            Just(f32::INFINITY),
            -1.0e-6f32..=1.0e-6,
        ]
    }

    fn check_sample(phase: PhaseFunction, wo: Vec3, u: Vec2) -> Result<(), TestCaseError> {
        let s = phase.sample(wo, u);
        prop_assert!(s.is_some(), "{:?}: no sample for wo = {}, u = {}", phase, wo, u);
        let s = s.unwrap_or(PhaseSample { p: 0.0, wi: Vec3::ZERO, pdf: 0.0 });
        prop_assert!(s.wi.is_finite(), "{:?}: wi = {}", phase, s.wi);
        // Frame and spherical_direction are orthonormal to a few f32 ulp; 1e-5 catches bugs.
        prop_assert!((s.wi.length() - 1.0).abs() < 1e-5, "{:?}: |wi| = {}", phase, s.wi.length());
        prop_assert!(s.pdf.is_finite() && s.pdf > 0.0, "{:?}: pdf = {}", phase, s.pdf);
        prop_assert!(s.p.is_finite() && s.p > 0.0, "{:?}: p = {}", phase, s.p);
        Ok(())
    }

    proptest! {
        #[test]
        fn sampling_is_finite_for_any_parameters(
            g in any_g(),
            g2 in any_g(),
            alpha in prop_oneof![0.0f32..300.0, Just(0.0f32), Just(1e9f32), Just(f32::NAN), Just(-5.0f32)],
            w in prop_oneof![0.0f32..=1.0, Just(0.0f32), Just(1.0f32), Just(f32::NAN)],
            d in -10.0f32..100.0,
            ux in 0.0f32..1.0,
            uy in 0.0f32..1.0,
            uw in prop::array::uniform2(0.0f32..1.0),
            pole in prop::bool::ANY,
        ) {
            let wo = if pole { Vec3::new(0.0, 0.0, if uw[0] < 0.5 { 1.0 } else { -1.0 }) }
                     else { sample_uniform_sphere(Vec2::from(uw)) };
            let u = Vec2::new(ux, uy);
            for phase in [
                PhaseFunction::Isotropic,
                PhaseFunction::Rayleigh,
                PhaseFunction::HenyeyGreenstein { g },
                PhaseFunction::henyey_greenstein(g),
                PhaseFunction::DraineHg { g_hg: g, g_d: g2, alpha, w_d: w },
                PhaseFunction::DraineHg { g_hg: g, g_d: g2, alpha, w_d: 1.0 },
                PhaseFunction::mie_droplets(d),
            ] {
                check_sample(phase, wo, u)?;
                prop_assert!(phase.mean_cosine().abs() <= 1.0, "{:?}: mean cosine", phase);
            }
            let wi = sample_henyey_greenstein(wo, g, u);
            prop_assert!(wi.is_finite() && (wi.length() - 1.0).abs() < 1e-5, "free HG: {}", wi);
            let wi = sample_draine(wo, g, alpha, u);
            prop_assert!(wi.is_finite() && (wi.length() - 1.0).abs() < 1e-5, "free Draine: {}", wi);
            let wi = sample_rayleigh(wo, u);
            prop_assert!(wi.is_finite() && (wi.length() - 1.0).abs() < 1e-5, "free Rayleigh: {}", wi);
        }
    }
}
