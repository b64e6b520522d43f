//! What every phase function's entry points share: the clamps of `u` and of the
//! direction `wo`, the angle terms `1 ∓ cos θ` computed from `|wo ± wi|²` (the module's
//! precision rule), the direction at an angle about an axis, and the isotropic density.

use std::f32::consts::FRAC_1_PI;

use glam::Vec3;

use crate::math::{Frame, safe_sqrt};
use crate::sampling::{ONE_MINUS_EPSILON, spherical_direction};

/// `1/(4π)`, the isotropic phase function (sr⁻¹).
pub(super) const INV_4PI: f32 = 0.25 * FRAC_1_PI;

/// Clamp into `[0, 1)`, NaN → 0.
#[inline]
pub(super) fn clamp_unit(u: f32) -> f32 {
    if u > 0.0 { u.min(ONE_MINUS_EPSILON) } else { 0.0 }
}

/// `wo` itself if (nearly) unit, renormalised if not, `None` if zero or non-finite. A unit
/// input is passed through bit-exactly so `sample` and `pdf` see the same vector.
#[inline]
pub(super) fn sanitize_dir(w: Vec3) -> Option<Vec3> {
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
pub(super) fn angle_terms(wo: Vec3, wi: Vec3) -> (f32, f32, f32) {
    let cos = (-wo.dot(wi)).clamp(-1.0, 1.0);
    let omc = (0.5 * (wo + wi).length_squared()).min(2.0);
    let opc = (0.5 * (wo - wi).length_squared()).min(2.0);
    (cos, omc, opc)
}

/// Unit direction at angle θ from `axis` (given as `1 ∓ cos θ`) and azimuth `phi`.
#[inline]
pub(super) fn direction_about(axis: Vec3, omc: f32, opc: f32, phi: f32) -> Vec3 {
    let cos = if omc < opc { 1.0 - omc } else { opc - 1.0 };
    let sin = safe_sqrt(omc * opc).min(1.0);
    Frame::from_z(axis).from_local(spherical_direction(sin, cos, phi))
}
