//! Directions with the polar angle about an axis uniform in [0, π): a density ∝ 1/θ near
//! the axis, integrable (dω ≈ 2π θ dθ) and matched to integrands that fall as 1/θ.
//!
//! Used to steer a scattering direction towards a point light (`integrator::path`): the
//! light single-scattered along the next ray segment is ∝ 1/D, D the segment line's
//! distance from the lamp, ≈ R sin θ for a direction at angle θ from the lamp. Sampled by
//! the phase function its second moment ∫ dω / D² diverges logarithmically (the speckle
//! of lamp halos in dense fog, double scattering); sampled by this density it is bounded.
//! The same singularity is what Georgiev et al. 2013 ("Joint importance sampling of
//! low-order volumetric scattering") remove by sampling two vertices together; one
//! steered direction and equiangular sampling along it remove the divergence of the
//! second order without that machinery.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use crate::math::Frame;

/// A direction at polar angle θ = π u.x from `axis` (unit), azimuth 2π u.y.
#[inline]
pub fn sample_uniform_angle(axis: Vec3, u: Vec2) -> Vec3 {
    let theta = PI * u.x.clamp(0.0, 1.0);
    let (sin_t, cos_t) = theta.sin_cos();
    let (sin_p, cos_p) = (TAU * u.y.clamp(0.0, 1.0)).sin_cos();
    Frame::from_z(axis).from_local(Vec3::new(sin_t * cos_p, sin_t * sin_p, cos_t))
}

/// Solid-angle density of [`sample_uniform_angle`]: 1 / (2π² sin θ), sr⁻¹ (finite: sin θ
/// is clamped at 1e-7, a set of directions of measure zero).
#[inline]
pub fn uniform_angle_pdf(axis: Vec3, w: Vec3) -> f32 {
    let c = axis.dot(w).clamp(-1.0, 1.0);
    let sin_t = (1.0 - c * c).max(0.0).sqrt().max(1e-7);
    1.0 / (2.0 * PI * PI * sin_t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_follow_the_angle_and_pdf_integrates_to_one() {
        let axis = Vec3::new(0.3, -0.5, 0.8).normalize();
        for k in 0..50 {
            let u = Vec2::new((k as f32 + 0.5) / 50.0, 0.37);
            let w = sample_uniform_angle(axis, u);
            // f32 frame rotation: unit length to 1e-5; acos near θ = 0 and π loses half the
            // digits of its argument, hence 1e-3 rad on the angle.
            assert!((w.length() - 1.0).abs() < 1e-5);
            let theta = axis.dot(w).clamp(-1.0, 1.0).acos();
            assert!((theta - PI * u.x).abs() < 1e-3, "{theta} vs {}", PI * u.x);
        }
        // ∫ pdf dω over the sphere, midpoint rule in θ (exact in φ): 1.
        let n = 2000;
        let mut sum = 0.0f64;
        for i in 0..n {
            let theta = (i as f64 + 0.5) / n as f64 * std::f64::consts::PI;
            let w = Frame::from_z(axis).from_local(Vec3::new(
                theta.sin() as f32,
                0.0,
                theta.cos() as f32,
            ));
            sum += uniform_angle_pdf(axis, w) as f64
                * std::f64::consts::TAU
                * theta.sin()
                * (std::f64::consts::PI / n as f64);
        }
        // Midpoint rule with 2000 cells on an integrand ∝ sin θ / sin θ (constant in θ):
        // exact but for the f32 pdf; 1e-3 leaves room for its rounding.
        assert!((sum - 1.0).abs() < 1e-3, "{sum}");
    }
}
