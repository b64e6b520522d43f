//! Sampling a spherical emitter from a reference point (PBR 4e §6.2.4 "Sphere Sampling"):
//! from outside, directions are uniform in the cone the sphere subtends and mapped back to
//! the visible point of the sphere; from inside, points are uniform on the surface.

use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

use crate::geometry::Sphere;
use crate::math::{Frame, safe_sqrt};
use crate::sampling::sample_uniform_sphere;
use crate::sampling::warp::spherical_direction;

/// A sampled point on a sphere.
#[derive(Clone, Copy, Debug)]
pub struct SpherePointSample {
    /// Point on the sphere, m.
    pub p: Vec3,
    /// Outward unit normal there.
    pub n: Vec3,
    /// Solid-angle density at the reference point, sr⁻¹.
    pub pdf: f32,
}

/// `1 − cosθmax` of the cone a sphere of radius `r` subtends from distance² `dc2`, computed
/// as sin²θmax / (1 + cosθmax) so that tiny cones keep their precision.
#[inline]
fn cone_one_minus_cos(r: f32, dc2: f32) -> (f32, f32) {
    let sin2_max = (r * r / dc2).min(1.0);
    let cos_max = safe_sqrt(1.0 - sin2_max);
    (sin2_max, sin2_max / (1.0 + cos_max))
}

/// True when `p_ref` is outside the sphere (cone sampling applies).
#[inline]
fn outside(s: &Sphere, p_ref: Vec3) -> bool {
    (p_ref - s.frame.origin).length_squared() > s.radius_m * s.radius_m * (1.0 + 1e-4)
}

/// Sample a point of `s` as seen from `p_ref` with the 2D sample `u`.
pub fn sample_sphere(s: &Sphere, p_ref: Vec3, u: Vec2) -> Option<SpherePointSample> {
    let c = s.frame.origin;
    let r = s.radius_m;
    if !outside(s, p_ref) {
        // Inside: uniform area sampling, converted to solid angle at p_ref.
        let n = sample_uniform_sphere(u);
        let p = c + n * r;
        let d = p - p_ref;
        let dist2 = d.length_squared();
        let cos = n.dot(d).abs() / dist2.sqrt();
        let pdf = dist2 / (cos * s.area());
        return (pdf.is_finite() && pdf > 0.0).then_some(SpherePointSample { p, n, pdf });
    }
    let wc = c - p_ref;
    let dc2 = wc.length_squared();
    let (sin2_max, omc_max) = cone_one_minus_cos(r, dc2);
    // θ uniform in the cone: 1 − cosθ = u₀ (1 − cosθmax), sin²θ = t (2 − t).
    let t = u.x * omc_max;
    let cos_theta = 1.0 - t;
    let sin2_theta = t * (2.0 - t);
    // Angle α at the centre between the axis back to p_ref and the sampled point (law of
    // sines in the triangle p_ref, centre, point; PBR 4e eq. 6.15 with d_c / r = 1/sinθmax).
    let sin_max = sin2_max.sqrt();
    let cos_alpha = sin2_theta / sin_max
        + cos_theta * safe_sqrt(1.0 - sin2_theta / sin2_max.max(f32::MIN_POSITIVE));
    let sin_alpha = safe_sqrt(1.0 - cos_alpha * cos_alpha);
    let frame = Frame::from_z(wc / dc2.sqrt());
    let n = -frame.from_local(spherical_direction(sin_alpha, cos_alpha, TAU * u.y));
    let p = c + n * r;
    let pdf = 1.0 / (TAU * omc_max);
    (p.is_finite() && pdf.is_finite() && pdf > 0.0).then_some(SpherePointSample { p, n, pdf })
}

/// Solid-angle density with which [`sample_sphere`] from `p_ref` produces the point `p`
/// (with outward normal `n`) of `s`.
pub fn sphere_pdf(s: &Sphere, p_ref: Vec3, p: Vec3, n: Vec3) -> f32 {
    if !outside(s, p_ref) {
        let d = p - p_ref;
        let dist2 = d.length_squared();
        let cos = n.dot(d).abs() / dist2.sqrt();
        let pdf = dist2 / (cos * s.area());
        return if pdf.is_finite() { pdf } else { 0.0 };
    }
    let (_, omc_max) = cone_one_minus_cos(s.radius_m, (s.frame.origin - p_ref).length_squared());
    1.0 / (TAU * omc_max)
}
