//! Warps from the unit square `[0,1)²` to common domains, each with its pdf and, where
//! practical, its inverse (`sample_*` / `*_pdf` / `invert_*`).
//!
//! Conventions: directions are unit `Vec3` in a local frame with +Z as the pole (normal, cone
//! axis); pdfs are with respect to solid angle (sr⁻¹) for directions and area for disks.
//! No function panics; out-of-range `u` is tolerated (results stay finite).

use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4, TAU};

use glam::{Vec2, Vec3};

use crate::math::safe_sqrt;

/// Largest `f32` strictly below one; used to keep inverted samples in `[0, 1)`.
pub const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// Clamp a value into `[0, 1)`; NaN maps to 0.
#[inline]
fn clamp_unit(u: f32) -> f32 {
    if u > 0.0 { u.min(ONE_MINUS_EPSILON) } else { 0.0 }
}

/// Clamp a value into `[0, 1]`; NaN maps to 0.
#[inline]
fn clamp01(u: f32) -> f32 {
    if u > 0.0 { u.min(1.0) } else { 0.0 }
}

/// Direction from spherical coordinates about +Z: `(sinθ cosφ, sinθ sinφ, cosθ)`.
/// `sin_theta`/`cos_theta` are clamped to `[-1, 1]`; `phi` in radians.
#[inline]
pub fn spherical_direction(sin_theta: f32, cos_theta: f32, phi: f32) -> Vec3 {
    let s = sin_theta.clamp(-1.0, 1.0);
    let (sp, cp) = phi.sin_cos();
    Vec3::new(s * cp, s * sp, cos_theta.clamp(-1.0, 1.0))
}

/// Concentric map of the square onto the unit disk (Shirley & Chiu 1997, "A Low Distortion
/// Map Between Disk and Square", JGT 2(3), eq. 4–5). Area-preserving up to a constant: the
/// density is `1/π` per unit area.
#[inline]
pub fn sample_uniform_disk_concentric(u: Vec2) -> Vec2 {
    let a = 2.0 * u.x - 1.0;
    let b = 2.0 * u.y - 1.0;
    if a == 0.0 && b == 0.0 {
        return Vec2::ZERO;
    }
    let (r, phi) = if a.abs() > b.abs() {
        (a, FRAC_PI_4 * (b / a))
    } else {
        (b, FRAC_PI_2 - FRAC_PI_4 * (a / b))
    };
    let (s, c) = phi.sin_cos();
    Vec2::new(r * c, r * s)
}

/// Density of [`sample_uniform_disk_concentric`] per unit area: `1/π` inside the disk.
#[inline]
pub fn uniform_disk_pdf() -> f32 {
    FRAC_1_PI
}

/// Inverse of [`sample_uniform_disk_concentric`]: the `u ∈ [0,1)²` that maps to `p`
/// (|p| ≤ 1; points outside are treated radially, i.e. clamped into the square).
#[inline]
pub fn invert_uniform_disk_concentric(p: Vec2) -> Vec2 {
    let r = p.length();
    if !(r > 0.0) {
        return Vec2::splat(0.5);
    }
    // Undo the two wedge cases of Shirley & Chiu eq. 4–5: |x| ≥ |y| is the a-dominant case.
    let (a, b) = if p.x.abs() >= p.y.abs() {
        let a = r.copysign(p.x);
        // φ = atan(y/x) ∈ [-π/4, π/4] and b = a·φ·4/π.
        let phi = (p.y / p.x).atan();
        (a, a * phi / FRAC_PI_4)
    } else {
        let b = r.copysign(p.y);
        // Rotate into the upper wedge: φ = atan2(y·sgn b, x·sgn b) ∈ (π/4, 3π/4).
        let s = 1.0f32.copysign(p.y);
        let phi = (p.y * s).atan2(p.x * s);
        (b * (FRAC_PI_2 - phi) / FRAC_PI_4, b)
    };
    Vec2::new(clamp_unit((a + 1.0) * 0.5), clamp_unit((b + 1.0) * 0.5))
}

/// Cosine-weighted hemisphere about +Z by Malley's method (project the concentric disk up;
/// PBR 4e §A.5.3). Always returns `z ≥ 0`.
#[inline]
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = sample_uniform_disk_concentric(u);
    let z = safe_sqrt(1.0 - d.length_squared());
    Vec3::new(d.x, d.y, z)
}

/// Solid-angle pdf of [`sample_cosine_hemisphere`]: `cosθ/π` for `cosθ > 0`, else 0.
#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    if cos_theta > 0.0 { cos_theta * FRAC_1_PI } else { 0.0 }
}

/// Inverse of [`sample_cosine_hemisphere`] (projects `w` onto the disk and inverts the
/// concentric map).
#[inline]
pub fn invert_cosine_hemisphere(w: Vec3) -> Vec2 {
    invert_uniform_disk_concentric(Vec2::new(w.x, w.y))
}

/// Uniform direction on the unit sphere (`z = 1 − 2u₀`, `φ = 2πu₁`; PBR 4e §A.5.2).
#[inline]
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    spherical_direction(safe_sqrt(1.0 - z * z), z, TAU * u.y)
}

/// Solid-angle pdf of [`sample_uniform_sphere`]: `1/(4π)`.
#[inline]
pub fn uniform_sphere_pdf() -> f32 {
    0.25 * FRAC_1_PI
}

/// Inverse of [`sample_uniform_sphere`].
#[inline]
pub fn invert_uniform_sphere(w: Vec3) -> Vec2 {
    Vec2::new(clamp_unit((1.0 - w.z) * 0.5), clamp_unit(unit_phi(w)))
}

/// Uniform direction on the upper (+Z) hemisphere (`z = u₀`, `φ = 2πu₁`).
#[inline]
pub fn sample_uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = clamp01(u.x);
    spherical_direction(safe_sqrt(1.0 - z * z), z, TAU * u.y)
}

/// Solid-angle pdf of [`sample_uniform_hemisphere`]: `1/(2π)` (for directions with `z ≥ 0`).
#[inline]
pub fn uniform_hemisphere_pdf() -> f32 {
    0.5 * FRAC_1_PI
}

/// Inverse of [`sample_uniform_hemisphere`].
#[inline]
pub fn invert_uniform_hemisphere(w: Vec3) -> Vec2 {
    Vec2::new(clamp_unit(w.z), clamp_unit(unit_phi(w)))
}

/// `φ/(2π)` in `[0, 1)` for the direction `w`.
#[inline]
fn unit_phi(w: Vec3) -> f32 {
    let phi = w.y.atan2(w.x);
    let phi = if phi < 0.0 { phi + TAU } else { phi };
    phi / TAU
}

/// Smallest cone "1 − cosθmax" accepted by the cone functions: 2^-24 (θmax ≈ 3.5e-4 rad,
/// 0.02°). Smaller values are raised to it so the cone is never a delta (finite pdf).
pub const MIN_CONE_ONE_MINUS_COS: f32 = 1.0 / 16_777_216.0;

/// `1 − cosθ` computed without cancellation as `2 sin²(θ/2)`; `theta` in radians. Use this to
/// build a tiny cone (e.g. the sun, θ = 0.2665°) for [`sample_uniform_cone_omc`].
#[inline]
pub fn one_minus_cos(theta: f32) -> f32 {
    let s = (0.5 * theta).sin();
    2.0 * s * s
}

#[inline]
fn sanitize_omc(one_minus_cos_max: f32) -> f32 {
    if one_minus_cos_max.is_nan() {
        return MIN_CONE_ONE_MINUS_COS;
    }
    one_minus_cos_max.clamp(MIN_CONE_ONE_MINUS_COS, 2.0)
}

/// Uniform direction in the cone about +Z with half-angle θmax, given `cos_theta_max` in
/// `[-1, 1]` (PBR 4e §A.5.4). `1 − cos_theta_max` is exact in f32 for cos ≥ 0.5 (Sterbenz),
/// and the sampler never forms `1 − cos²`, so small cones keep full relative precision; for
/// cones so small that `cos_theta_max` itself rounds badly, use [`sample_uniform_cone_omc`].
#[inline]
pub fn sample_uniform_cone(u: Vec2, cos_theta_max: f32) -> Vec3 {
    sample_uniform_cone_omc(u, 1.0 - cos_theta_max)
}

/// Solid-angle pdf of [`sample_uniform_cone`]: `1/(2π(1 − cosθmax))` inside the cone. The
/// caller decides "inside"; this is the constant density.
#[inline]
pub fn uniform_cone_pdf(cos_theta_max: f32) -> f32 {
    uniform_cone_pdf_omc(1.0 - cos_theta_max)
}

/// [`sample_uniform_cone`] parameterised by `one_minus_cos_max = 1 − cosθmax ∈ (0, 2]`
/// (clamped to at least [`MIN_CONE_ONE_MINUS_COS`]). With `t = u₀(1 − cosθmax)`:
/// `cosθ = 1 − t`, `sin²θ = t(2 − t)` (no cancellation), `φ = 2πu₁`.
#[inline]
pub fn sample_uniform_cone_omc(u: Vec2, one_minus_cos_max: f32) -> Vec3 {
    let omc_max = sanitize_omc(one_minus_cos_max);
    let t = clamp01(u.x) * omc_max;
    let sin_theta = safe_sqrt(t * (2.0 - t));
    spherical_direction(sin_theta, 1.0 - t, TAU * u.y)
}

/// Solid-angle pdf of [`sample_uniform_cone_omc`]: `1/(2π·one_minus_cos_max)`.
#[inline]
pub fn uniform_cone_pdf_omc(one_minus_cos_max: f32) -> f32 {
    1.0 / (TAU * sanitize_omc(one_minus_cos_max))
}

/// Uniform barycentrics `[b0, b1, b2]` on a triangle by Heitz 2019, "A Low-Distortion Map
/// Between Triangle and Square" (tech. report, §2): a piecewise-linear, area-preserving map
/// (Jacobian 1/2) with lower distortion than the sqrt warp. Sums to 1; all in `[0, 1]`.
#[inline]
pub fn sample_uniform_triangle(u: Vec2) -> [f32; 3] {
    let (u0, u1) = (clamp01(u.x), clamp01(u.y));
    let (b0, b1) = if u0 < u1 {
        let b0 = 0.5 * u0;
        (b0, u1 - b0)
    } else {
        let b1 = 0.5 * u1;
        (u0 - b1, b1)
    };
    [b0, b1, (1.0 - b0 - b1).max(0.0)]
}

/// Inverse of [`sample_uniform_triangle`] from the first two barycentrics.
#[inline]
pub fn invert_uniform_triangle(b: [f32; 3]) -> Vec2 {
    let (b0, b1) = (b[0], b[1]);
    if b1 > b0 {
        Vec2::new(clamp_unit(2.0 * b0), clamp_unit(b1 + b0))
    } else {
        Vec2::new(clamp_unit(b0 + b1), clamp_unit(2.0 * b1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    fn grid(n: usize) -> impl Iterator<Item = Vec2> {
        (0..n * n).map(move |k| {
            Vec2::new(((k % n) as f32 + 0.37) / n as f32, ((k / n) as f32 + 0.61) / n as f32)
        })
    }

    #[test]
    fn concentric_disk_round_trip() {
        for u in grid(64) {
            let p = sample_uniform_disk_concentric(u);
            assert!(p.length() <= 1.0 + 1e-6, "u = {u:?} left the disk: {p:?}");
            let back = invert_uniform_disk_concentric(p);
            // Round trip through sin/cos/atan in f32: a few ulps of 1 after scaling by 4/π.
            assert!((back - u).abs().max_element() < 2e-5, "u = {u:?} → {p:?} → {back:?}");
        }
    }

    #[test]
    fn cosine_hemisphere_round_trip_and_pdf() {
        for u in grid(64) {
            let w = sample_cosine_hemisphere(u);
            assert!((w.length() - 1.0).abs() < 1e-5, "u = {u:?}: |w| = {}", w.length());
            assert!(w.z >= 0.0, "u = {u:?}: below horizon {w:?}");
            let back = invert_cosine_hemisphere(w);
            // Same f32 trig round trip as the disk; sqrt of the projection adds ~1 ulp.
            assert!((back - u).abs().max_element() < 2e-5, "u = {u:?} → {back:?}");
        }
        assert_eq!(cosine_hemisphere_pdf(-0.5), 0.0, "pdf below horizon must be 0");
        assert!((cosine_hemisphere_pdf(1.0) - FRAC_1_PI).abs() < 1e-7, "pdf at pole");
    }

    #[test]
    fn sphere_and_hemisphere_round_trip() {
        for u in grid(32) {
            let w = sample_uniform_sphere(u);
            let back = invert_uniform_sphere(w);
            // 1 − 2u and atan2 in f32: errors of a few 1e-7, plus 2π scaling.
            assert!((back - u).abs().max_element() < 1e-5, "sphere u = {u:?} → {back:?}");
            let h = sample_uniform_hemisphere(u);
            assert!(h.z >= 0.0, "hemisphere u = {u:?} gave {h:?}");
            let back = invert_uniform_hemisphere(h);
            assert!((back - u).abs().max_element() < 1e-5, "hemi u = {u:?} → {back:?}");
        }
    }

    #[test]
    fn tiny_cone_is_precise() {
        // The sun: angular radius 0.2665° = 4.651e-3 rad.
        let theta_max = 0.2665f32.to_radians();
        let omc = one_minus_cos(theta_max);
        for u in grid(16) {
            let w = sample_uniform_cone_omc(u, omc);
            let theta = (w.x.hypot(w.y) as f64).atan2(w.z as f64);
            // Relative 1e-4 of θmax: f32 sin/cos of a 4.7e-3 angle are good to ~1e-7 relative.
            assert!(
                theta <= theta_max as f64 * (1.0 + 1e-4),
                "u = {u:?}: θ = {theta} > θmax = {theta_max}"
            );
            assert!((w.length() - 1.0).abs() < 1e-6, "u = {u:?}: |w| = {}", w.length());
        }
        // u₀ = 1 lands exactly on the rim.
        let rim = sample_uniform_cone_omc(Vec2::new(1.0, 0.0), omc);
        let theta = (rim.x.hypot(rim.y) as f64).atan2(rim.z as f64);
        assert!(
            ((theta - theta_max as f64) / theta_max as f64).abs() < 1e-4,
            "rim θ = {theta}, want {theta_max}"
        );
        let pdf = uniform_cone_pdf_omc(omc) as f64;
        let exact = 1.0 / (std::f64::consts::TAU * (1.0 - (theta_max as f64).cos()));
        // One f32 rounding in sin, square and division: ~1e-6 relative.
        assert!((pdf / exact - 1.0).abs() < 1e-5, "sun cone pdf {pdf} vs {exact}");
        // Degenerate inputs stay finite.
        for c in [1.0, 2.0, f32::NAN, -5.0] {
            let w = sample_uniform_cone(Vec2::new(0.5, 0.5), c);
            assert!(w.is_finite(), "cos_max = {c} gave {w:?}");
            assert!(uniform_cone_pdf(c).is_finite(), "cos_max = {c} pdf not finite");
        }
    }

    #[test]
    fn triangle_is_uniform_and_invertible() {
        let mut rng = Pcg32::new(3, 1);
        let n = 200_000;
        let (mut m0, mut m00) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let b = sample_uniform_triangle(u);
            assert!(
                b.iter().all(|&x| (0.0..=1.0).contains(&x)),
                "u = {u:?} gave barycentrics {b:?}"
            );
            assert!((b.iter().sum::<f32>() - 1.0).abs() < 1e-6, "u = {u:?}: sum ≠ 1");
            let back = invert_uniform_triangle(b);
            // Linear map: only a rounding of b0 ± b1 separates u from back.
            assert!((back - u).abs().max_element() < 1e-6, "u = {u:?} → {back:?}");
            m0 += b[0] as f64;
            m00 += (b[0] as f64).powi(2);
        }
        // Uniform on the triangle = Dirichlet(1,1,1): E[b0] = 1/3, E[b0²] = 1/6. Std errors
        // of the sample means are ≈ sqrt(1/18/n) = 5.3e-4 and ≈ 4.4e-4; 5σ bounds below.
        let (m0, m00) = (m0 / n as f64, m00 / n as f64);
        assert!((m0 - 1.0 / 3.0).abs() < 2.7e-3, "E[b0] = {m0}");
        assert!((m00 - 1.0 / 6.0).abs() < 2.2e-3, "E[b0²] = {m00}");
    }

    #[test]
    fn warps_survive_out_of_range_u() {
        for u in [
            Vec2::new(f32::NAN, 0.5),
            Vec2::new(-1.0, 2.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(f32::INFINITY, 0.0),
        ] {
            let t = sample_uniform_triangle(u);
            assert!(t.iter().all(|v| !v.is_nan()), "triangle u = {u:?} → {t:?}");
            let h = sample_uniform_hemisphere(u);
            assert!(!(h.z < 0.0), "hemisphere u = {u:?} → {h:?}");
        }
    }
}
