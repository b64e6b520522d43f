//! Phase functions of participating media: isotropic, Rayleigh, Henyey–Greenstein (HG) and
//! the Jendersie & d'Eon (2023) approximate-Mie blend of HG and Draine lobes for fog and cloud
//! droplets. This module owns the angular distribution of single scattering only; it knows
//! nothing about media, densities, spectra or integrators.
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

use std::f32::consts::{FRAC_1_PI, TAU};

use glam::{Vec2, Vec3};

use crate::math::{Frame, safe_sqrt};
use crate::sampling::{ONE_MINUS_EPSILON, spherical_direction};

/// `1/(4π)`, the isotropic phase function (sr⁻¹).
const INV_4PI: f32 = 0.25 * FRAC_1_PI;

/// Largest |g| accepted; HG and Draine become Dirac deltas at |g| = 1.
pub const MAX_ABS_G: f32 = 0.9999;

/// Largest Draine `α` accepted (the approximate-Mie fits never exceed 250).
pub const MAX_DRAINE_ALPHA: f32 = 1.0e4;

/// Smallest droplet diameter (µm) of the Jendersie & d'Eon main fit (their eqs. 7–10).
pub const MIE_MIN_DIAMETER_UM: f32 = 5.0;

/// Largest droplet diameter (µm) of the Jendersie & d'Eon main fit (their eqs. 7–10).
pub const MIE_MAX_DIAMETER_UM: f32 = 50.0;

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

    /// Approximate Mie phase function of water droplets of diameter `diameter_um` (µm),
    /// following Jendersie & d'Eon 2023, "An Approximate Mie Scattering Function for Fog and
    /// Cloud Rendering" (SIGGRAPH 2023 Talks), main fit eqs. 7–10:
    /// `g_HG = exp(−0.0990567/(d − 1.67154))`, `g_D = exp(−2.20679/(d + 3.91029) − 0.428934)`,
    /// `α = exp(3.62489 − 8.29288/(d + 5.52825))`, `w_D = exp(−0.599085/(d − 0.641583) − 0.665888)`.
    ///
    /// Valid range: 5 ≤ d ≤ 50 µm (fog ≈ 5–15 µm, cumulus ≈ 20 µm); the diameter is clamped
    /// into it (NaN → 5 µm). The paper's separate small-particle fits (d < 5 µm) are not
    /// implemented.
    pub fn mie_droplets(diameter_um: f32) -> Self {
        let d = if diameter_um > MIE_MIN_DIAMETER_UM {
            diameter_um.min(MIE_MAX_DIAMETER_UM)
        } else {
            MIE_MIN_DIAMETER_UM
        };
        Self::DraineHg {
            g_hg: (-0.099_056_7 / (d - 1.671_54)).exp(),
            g_d: (-2.206_79 / (d + 3.910_29) - 0.428_934).exp(),
            alpha: (3.624_89 - 8.292_88 / (d + 5.528_25)).exp(),
            w_d: (-0.599_085 / (d - 0.641_583) - 0.665_888).exp(),
        }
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
/// clamping and [`sample_henyey_greenstein`] for `wo` and `u`).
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
/// [`sample_henyey_greenstein`].
pub fn sample_rayleigh(wo: Vec3, u: Vec2) -> Vec3 {
    let wo = sanitize_dir(wo).unwrap_or(Vec3::Z);
    let (omc, opc) = rayleigh_sample_terms(clamp_unit(u.x));
    direction_about(-wo, omc, opc, TAU * clamp_unit(u.y))
}

// ---------------------------------------------------------------------------------------------
// Internals
// ---------------------------------------------------------------------------------------------

/// Clamp g into `[−MAX_ABS_G, MAX_ABS_G]`, NaN → 0.
#[inline]
fn sanitize_g(g: f32) -> f32 {
    if g.is_nan() { 0.0 } else { g.clamp(-MAX_ABS_G, MAX_ABS_G) }
}

/// Clamp α into `[0, MAX_DRAINE_ALPHA]`, NaN → 0.
#[inline]
fn sanitize_alpha(a: f32) -> f32 {
    if a > 0.0 { a.min(MAX_DRAINE_ALPHA) } else { 0.0 }
}

/// Clamp a weight into `[0, 1]`, NaN → 0.
#[inline]
fn sanitize_weight(w: f32) -> f32 {
    if w > 0.0 { w.min(1.0) } else { 0.0 }
}

/// Clamp into `[0, 1)`, NaN → 0.
#[inline]
fn clamp_unit(u: f32) -> f32 {
    if u > 0.0 { u.min(ONE_MINUS_EPSILON) } else { 0.0 }
}

/// `wo` itself if (nearly) unit, renormalised if not, `None` if zero or non-finite. A unit
/// input is passed through bit-exactly so `sample` and `pdf` see the same vector.
#[inline]
fn sanitize_dir(w: Vec3) -> Option<Vec3> {
    let len2 = w.length_squared();
    if !len2.is_finite() || len2 <= 1e-30 {
        return None;
    }
    // f32 unit vectors are unit to a few ulps; 1e-6 leaves them untouched.
    if (len2 - 1.0).abs() <= 1e-6 { Some(w) } else { Some(w / len2.sqrt()) }
}

/// `(cos θ, 1 − cos θ, 1 + cos θ)` for unit `wo`, `wi`, with `cos θ = −wo·wi`; the last two
/// via `|wo ± wi|²/2`, which keep relative precision near forward and backward scattering.
#[inline]
fn angle_terms(wo: Vec3, wi: Vec3) -> (f32, f32, f32) {
    let cos = (-wo.dot(wi)).clamp(-1.0, 1.0);
    let omc = (0.5 * (wo + wi).length_squared()).min(2.0);
    let opc = (0.5 * (wo - wi).length_squared()).min(2.0);
    (cos, omc, opc)
}

/// HG value from `1 − cos θ`, `1 + cos θ` and a sanitised g. `1 + g² − 2g cos θ` is written
/// as `(1 − g)² + 2g(1 − cos θ)` for g ≥ 0 and `(1 + g)² + 2|g|(1 + cos θ)` for g < 0: sums of
/// non-negative terms, exact at the peak.
#[inline]
fn hg_terms(omc: f32, opc: f32, g: f32) -> f32 {
    let denom = if g >= 0.0 {
        (1.0 - g) * (1.0 - g) + 2.0 * g * omc
    } else {
        (1.0 + g) * (1.0 + g) - 2.0 * g * opc
    };
    INV_4PI * (1.0 - g) * (1.0 + g) / (denom * denom.sqrt())
}

/// Draine value from the angle terms and sanitised g, α (Draine 2003, eq. 4).
#[inline]
fn draine_terms(cos: f32, omc: f32, opc: f32, g: f32, alpha: f32) -> f32 {
    let norm = 1.0 + alpha * (1.0 + 2.0 * g * g) / 3.0;
    hg_terms(omc, opc, g) * (1.0 + alpha * cos * cos) / norm
}

/// Unit direction at angle θ from `axis` (given as `1 ∓ cos θ`) and azimuth `phi`.
#[inline]
fn direction_about(axis: Vec3, omc: f32, opc: f32, phi: f32) -> Vec3 {
    let cos = if omc < opc { 1.0 - omc } else { opc - 1.0 };
    let sin = safe_sqrt(omc * opc).min(1.0);
    Frame::from_z(axis).from_local(spherical_direction(sin, cos, phi))
}

/// `(1 − cos θ, 1 + cos θ)` of the HG inverse CDF at `xi ∈ [0, 1)`, sanitised `g`.
#[inline]
fn hg_sample_terms(g: f32, xi: f32) -> (f32, f32) {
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
fn hg_invert_f64(g: f64, v: f64) -> (f64, f64) {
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
fn hg_partial_second_moment(g: f64, omc: f64, opc: f64) -> f64 {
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
fn hg_cdf_f64(g: f64, omc: f64, opc: f64) -> f64 {
    let s = ((1.0 - g) * (1.0 - g) + 2.0 * g * omc).sqrt();
    (1.0 - g) * opc / (s * (1.0 + g + s))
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
fn draine_sample_terms(g: f32, alpha: f32, xi: f32) -> (f32, f32) {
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

/// `(1 − cos θ, 1 + cos θ)` of the Rayleigh inverse CDF, `μ = −2 sinh(asinh(2 − 4ξ)/3)`.
#[inline]
fn rayleigh_sample_terms(xi: f32) -> (f32, f32) {
    let mu = (-2.0 * ((2.0 - 4.0 * xi as f64).asinh() / 3.0).sinh()).clamp(-1.0, 1.0);
    ((1.0 - mu) as f32, (1.0 + mu) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Pcg32, sample_uniform_sphere};
    use proptest::prelude::*;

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

    #[test]
    fn mie_fit_at_10um_matches_paper_formulas() {
        let PhaseFunction::DraineHg { g_hg, g_d, alpha, w_d } = PhaseFunction::mie_droplets(10.0)
        else {
            panic!("mie_droplets must build a DraineHg blend");
        };
        // Jendersie & d'Eon eqs. 7–10 evaluated in f64 at d = 10 µm (references.md has no
        // table of the paper's values to compare with); 1e-4 relative covers f32 rounding of
        // the fit and the 6-digit expectations.
        for (name, v, expected) in [
            ("g_hg", g_hg, 0.988_177f32),
            ("g_d", g_d, 0.555_671),
            ("alpha", alpha, 21.9955),
            ("w_d", w_d, 0.481_955),
        ] {
            let tol = 1e-4 * expected;
            assert!((v - expected).abs() <= tol, "{name} at 10 µm: {v} vs {expected}");
        }
        let m = PhaseFunction::mie_droplets(10.0).mean_cosine();
        assert!((0.85..=0.9).contains(&m), "10 µm fog mean cosine {m} not strongly forward");
        // Mean cosine grows with droplet size over the fit range.
        let mut last = 0.0;
        for d in [5.0, 10.0, 20.0, 50.0] {
            let m = PhaseFunction::mie_droplets(d).mean_cosine();
            assert!(m > last && m < 1.0, "d = {d} µm: mean cosine {m} after {last}");
            last = m;
        }
    }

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
