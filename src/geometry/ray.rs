//! Rays and robust ray spawning.
//!
//! Spawned rays start at an intersection point pushed off the surface by a bound on the
//! floating-point error of that point, so they never re-hit the surface they leave
//! (pbrt-v4, PBR 4e §6.8.6 "Robust Spawned Ray Origins"). The error bound comes from the
//! barycentric reconstruction of the hit point (PBR 4e §6.8.5).

use glam::Vec3;

/// A ray `o + t d`, `t ∈ [0, t_max)`. `d` need not be normalised for shadow rays to points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin, m.
    pub o: Vec3,
    /// Direction.
    pub d: Vec3,
    /// Largest parameter value considered.
    pub t_max: f32,
}

impl Ray {
    /// An unbounded ray.
    #[inline]
    pub fn new(o: Vec3, d: Vec3) -> Self {
        Self { o, d, t_max: f32::INFINITY }
    }
    /// Point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + self.d * t
    }
}

/// γ_n of Higham (2002) as used by PBR 4e §6.8.1: a bound on n chained rounding errors.
#[inline]
pub const fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5;
    (n as f32 * e) / (1.0 - n as f32 * e)
}

/// Next representable float towards +∞.
#[inline]
pub fn next_float_up(v: f32) -> f32 {
    if v.is_infinite() && v > 0.0 {
        return v;
    }
    let v = if v == -0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
    f32::from_bits(bits)
}

/// Next representable float towards −∞.
#[inline]
pub fn next_float_down(v: f32) -> f32 {
    if v.is_infinite() && v < 0.0 {
        return v;
    }
    let v = if v == 0.0 { -0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v > 0.0 { bits - 1 } else { bits + 1 };
    f32::from_bits(bits)
}

/// Push `p` (with per-axis absolute error bound `p_error`) off the surface with
/// geometric normal `n`, to the side that `w` points to (PBR 4e §6.8.6).
#[inline]
pub fn offset_ray_origin(p: Vec3, p_error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(p_error);
    let mut offset = n * d;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let po = p + offset;
    // Round away from p so the offset is not lost to rounding.
    let round = |po: f32, off: f32| {
        if off > 0.0 {
            next_float_up(po)
        } else if off < 0.0 {
            next_float_down(po)
        } else {
            po
        }
    };
    Vec3::new(round(po.x, offset.x), round(po.y, offset.y), round(po.z, offset.z))
}

/// A ray leaving a surface point in direction `d`.
#[inline]
pub fn spawn_ray(p: Vec3, p_error: Vec3, n: Vec3, d: Vec3) -> Ray {
    Ray::new(offset_ray_origin(p, p_error, n, d), d)
}

/// Fraction of a shadow ray's length kept, so the ray stops just short of its target
/// (PBR 4e §6.8.6 uses 1 − 1e-4 for the same purpose).
pub const SHADOW_EPSILON: f32 = 1e-4;

/// A shadow ray from a surface point to a target point `p_to` (not offset); `d` spans
/// the segment, `t_max` stops just before the target.
#[inline]
pub fn spawn_ray_to(p: Vec3, p_error: Vec3, n: Vec3, p_to: Vec3) -> Ray {
    let o = offset_ray_origin(p, p_error, n, p_to - p);
    Ray { o, d: p_to - o, t_max: 1.0 - SHADOW_EPSILON }
}

/// A shadow ray between two surface points, both offset off their surfaces.
#[inline]
pub fn spawn_ray_between(
    p_from: Vec3,
    err_from: Vec3,
    n_from: Vec3,
    p_to: Vec3,
    err_to: Vec3,
    n_to: Vec3,
) -> Ray {
    let o = offset_ray_origin(p_from, err_from, n_from, p_to - p_from);
    let target = offset_ray_origin(p_to, err_to, n_to, o - p_to);
    Ray { o, d: target - o, t_max: 1.0 - SHADOW_EPSILON }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_float_moves_one_ulp() {
        for v in [0.0f32, 1.0, -1.0, 1e-30, -3.5e6] {
            assert!(next_float_up(v) > v, "up({v})");
            assert!(next_float_down(v) < v, "down({v})");
        }
    }

    #[test]
    fn offset_goes_to_the_side_of_w() {
        let p = Vec3::new(1e5, 0.0, 3.0);
        let err = Vec3::splat(1e-2);
        let n = Vec3::Y;
        assert!(offset_ray_origin(p, err, n, Vec3::Y).y > 0.0);
        assert!(offset_ray_origin(p, err, n, -Vec3::Y).y < 0.0);
    }
}
