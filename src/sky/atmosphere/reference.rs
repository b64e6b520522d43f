//! The brute-force reference: a monochromatic Monte Carlo volumetric path tracer of the
//! spherical-shell [`Atmosphere`], used as ground truth for the fast table. Slow by design
//! (µs per path); it shares only the atmosphere's coefficients, densities and ray–sphere
//! distances with the table, none of its quadrature or tables.
//!
//! Estimator, for the radiance reaching the observer along `view` at one wavelength
//! (sun = a directional source of the TOA irradiance E(λ); the disc itself is not counted):
//!
//! - **Free flights**: delta tracking (Woodcock et al. 1965; Novák et al. 2018 §3) against a
//!   per-segment constant majorant `σ̄ = β_R ρ_R(h_min) + β_M,ext ρ_M(h_min) + β_O` (h_min =
//!   the segment's lowest altitude; ρ_R, ρ_M fall with altitude and ρ_O ≤ 1, so σ̄ bounds
//!   σ_t on the segment). On the camera segment, when it leaves the atmosphere, the
//!   tentative collisions are **forced** (sampled from the exponential truncated to the
//!   segment, weight `1 − e^{−σ̄ t_rem}`; Kalos & Whitlock 2008 §"forced collisions"): the
//!   escape branch contributes nothing, so this is unbiased and lets every camera path
//!   scatter.
//! - **Collisions**: absorption by weight (×σ_s/σ_t); NEE to the sun with ratio-tracking
//!   transmittance (Cramer 1978; Novák et al. 2014) and the mixture phase
//!   `(σ_sR p_R + σ_sM p_M)/σ_s` (brume's [`rayleigh`] and Cornette–Shanks = [`draine`] with
//!   α = 1); then the component is chosen by σ_s share and its phase function sampled
//!   exactly ([`sample_rayleigh`] / [`sample_draine`]), so the weight stays 1.
//! - **Ground**: Lambertian albedo ρ: NEE `ρ/π·(n·s)·E·T`, cosine-weighted bounce, ×ρ.
//! - **Russian roulette** from the third event on (survival = min(1, throughput)).
//!
//! Paths are split into 64 fixed chunks with their own PCG32 streams and run in parallel;
//! the result is deterministic for a given seed whatever the thread count.

use rayon::prelude::*;

use glam::{DVec3, Vec2, Vec3};

use super::{Atmosphere, Coefficients, solar_irradiance};
use crate::media::{draine, rayleigh, sample_draine, sample_rayleigh};
use crate::sampling::{Pcg32, sample_cosine_hemisphere};

/// Chunks the paths are split into (fixed, for determinism).
const CHUNKS: u64 = 64;

/// How many paths, and the seed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Number of camera paths (≥ 1).
    pub paths: u64,
    /// Seed of the random streams.
    pub seed: u64,
    /// Longest path, in scattering + ground events (a safety bound; roulette ends paths long
    /// before it).
    pub max_events: u32,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        Self { paths: 100_000, seed: 1, max_events: 1000 }
    }
}

/// A Monte Carlo estimate: mean and standard error of the mean (W·m⁻²·sr⁻¹·nm⁻¹).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceEstimate {
    /// Sample mean.
    pub mean: f64,
    /// Standard error of the mean, `√(var/n)`.
    pub std_error: f64,
    /// Number of paths.
    pub paths: u64,
}

/// The brute-force sky radiance towards unit `view` (+Y up at the observer) for the sun
/// towards unit `sun` at `lambda_nm` (see the module docs). Directions below the horizon
/// see the ground (not the model's zero rule: this is the physics).
pub fn reference_radiance(
    atm: &Atmosphere,
    sun: Vec3,
    view: Vec3,
    lambda_nm: f32,
    settings: &ReferenceSettings,
) -> ReferenceEstimate {
    let atm = atm.sanitized();
    let sun = sun.try_normalize().unwrap_or(Vec3::Y).as_dvec3();
    let view = view.try_normalize().unwrap_or(Vec3::Y).as_dvec3();
    let coef = atm.coefficients(lambda_nm as f64);
    let e_sun = solar_irradiance(lambda_nm as f64);
    let n = settings.paths.max(1);
    let (sum, sum2) = (0..CHUNKS)
        .into_par_iter()
        .map(|c| {
            let (lo, hi) = (n * c / CHUNKS, n * (c + 1) / CHUNKS);
            let mut rng = Pcg32::new(settings.seed, c);
            let tracer = Tracer { atm: &atm, coef, sun, e_sun, max_events: settings.max_events };
            let (mut s, mut s2) = (0.0f64, 0.0f64);
            for _ in lo..hi {
                let v = tracer.path(view, &mut rng);
                s += v;
                s2 += v * v;
            }
            (s, s2)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let nf = n as f64;
    let mean = sum / nf;
    let var = (sum2 / nf - mean * mean).max(0.0) * nf / (nf - 1.0).max(1.0);
    ReferenceEstimate { mean, std_error: (var / nf).sqrt(), paths: n }
}

struct Tracer<'a> {
    atm: &'a Atmosphere,
    coef: Coefficients,
    sun: DVec3,
    e_sun: f64,
    max_events: u32,
}

#[inline]
fn uniform(rng: &mut Pcg32) -> f64 {
    rng.next_f32() as f64
}

impl Tracer<'_> {
    /// Majorant of σ_t on the segment `p + t d`, t ∈ [0, t_end].
    fn majorant(&self, p: DVec3, d: DVec3, t_end: f64) -> f64 {
        let t_min = (-p.dot(d)).clamp(0.0, t_end);
        let h_min = (p + d * t_min).length() - self.atm.bottom_radius_m;
        let dens = self.atm.densities(h_min.max(0.0));
        self.coef.rayleigh_s_per_m * dens[0]
            + self.coef.mie_t_per_m * dens[1]
            + self.coef.ozone_a_per_m
    }

    /// Ratio-tracking transmittance from `p` to the top along the sun direction.
    fn sun_transmittance(&self, p: DVec3, rng: &mut Pcg32) -> f64 {
        let d = self.sun;
        if self.atm.distance_to_ground(p, d).is_some() {
            return 0.0;
        }
        let t_end = self.atm.distance_to_top(p, d);
        let maj = self.majorant(p, d, t_end);
        if maj.is_nan() || maj <= 0.0 {
            return 1.0;
        }
        let (mut t, mut tr) = (0.0, 1.0);
        loop {
            t -= (1.0 - uniform(rng)).ln() / maj;
            if t >= t_end {
                return tr;
            }
            let h = (p + d * t).length() - self.atm.bottom_radius_m;
            let (_, _, st) = self.coef.at(self.atm.densities(h));
            tr *= (1.0 - st / maj).max(0.0);
            if tr < 1e-12 {
                return 0.0;
            }
        }
    }

    /// One camera path; returns its radiance estimate.
    fn path(&self, view: DVec3, rng: &mut Pcg32) -> f64 {
        let atm = self.atm;
        let mut p = atm.observer();
        let mut d = view;
        let mut beta = 1.0f64;
        let mut l = 0.0f64;
        for event in 0..self.max_events {
            let ground = atm.distance_to_ground(p, d);
            let t_end = ground.unwrap_or_else(|| atm.distance_to_top(p, d));
            let forced = event == 0 && ground.is_none();
            let maj = self.majorant(p, d, t_end);
            // Delta tracking to the next real collision (or the segment end).
            let mut t = 0.0;
            let mut hit: Option<(DVec3, [f64; 3])> = None;
            if maj > 0.0 {
                loop {
                    if forced {
                        let q = 1.0 - (-maj * (t_end - t)).exp();
                        if q.is_nan() || q <= 0.0 {
                            break;
                        }
                        beta *= q;
                        t -= (1.0 - uniform(rng) * q).ln() / maj;
                        t = t.min(t_end);
                    } else {
                        t -= (1.0 - uniform(rng)).ln() / maj;
                        if t >= t_end {
                            break;
                        }
                    }
                    let y = p + d * t;
                    let dens = atm.densities(y.length() - atm.bottom_radius_m);
                    let (_, _, st) = self.coef.at(dens);
                    if uniform(rng) * maj < st {
                        hit = Some((y, dens));
                        break;
                    }
                }
            }
            match hit {
                Some((y, dens)) => {
                    let (sr, sm, st) = self.coef.at(dens);
                    let ss = sr + sm;
                    if ss.is_nan() || ss <= 0.0 {
                        break;
                    }
                    beta *= ss / st;
                    let cos = d.dot(self.sun) as f32;
                    let phase =
                        (sr * rayleigh(cos) as f64 + sm * draine(cos, atm.mie_g, 1.0) as f64) / ss;
                    let tr = self.sun_transmittance(y, rng);
                    l += beta * self.e_sun * tr * phase;
                    let wo = (-d).as_vec3();
                    let u = Vec2::new(rng.next_f32(), rng.next_f32());
                    let wi = if uniform(rng) * ss < sr {
                        sample_rayleigh(wo, u)
                    } else {
                        sample_draine(wo, atm.mie_g, 1.0, u)
                    };
                    d = wi.as_dvec3().normalize();
                    p = y;
                }
                None => {
                    let Some(tg) = ground else { break };
                    // Lambertian ground.
                    let n = (p + d * tg).normalize();
                    p = n * atm.bottom_radius_m;
                    let mu = n.dot(self.sun);
                    if mu > 0.0 {
                        let tr = self.sun_transmittance(p, rng);
                        l += beta * atm.ground_albedo / std::f64::consts::PI * mu * self.e_sun * tr;
                    }
                    let local = sample_cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                    let frame = crate::math::Frame::from_z(n.as_vec3());
                    d = frame.from_local(local).as_dvec3().normalize();
                    if d.dot(n) <= 0.0 {
                        break;
                    }
                    beta *= atm.ground_albedo;
                }
            }
            if event >= 2 {
                let survive = beta.min(1.0);
                if uniform(rng) >= survive || survive.is_nan() {
                    break;
                }
                beta /= survive;
            }
            if beta.is_nan() || beta <= 0.0 {
                break;
            }
        }
        if l.is_finite() { l } else { 0.0 }
    }
}
