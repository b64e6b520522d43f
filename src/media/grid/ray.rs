//! A ray through a grid's unit cube: the overlap interval ([`unit_cube_overlap`], the slab
//! test every grid walk starts from) and a brute-force optical depth for tests
//! ([`grid_optical_depth_reference`]).

use glam::Vec3;

use super::DensityGrid;

/// The parameter interval `[t_enter, t_exit]` of `[t0, t1] ∩ {t : o + t d ∈ [0, 1]³}` (slab
/// method, Kay & Kajiya 1986), or `None` when it is empty, has zero length, or inputs are
/// NaN. Axes with `d = ±0` are handled exactly (inside the slab ⇔ `0 ≤ o ≤ 1`). `t1` may be
/// +∞; the result is infinite only when `d = 0` on every axis.
#[inline]
pub fn unit_cube_overlap(o: Vec3, d: Vec3, t0: f32, t1: f32) -> Option<(f32, f32)> {
    if t0.is_nan() || t1.is_nan() {
        return None;
    }
    let (mut lo, mut hi) = (t0, t1);
    for a in 0..3 {
        let (oa, da) = (o[a], d[a]);
        if oa.is_nan() || da.is_nan() {
            return None;
        }
        if da == 0.0 {
            if !(0.0..=1.0).contains(&oa) {
                return None;
            }
            continue;
        }
        let inv = 1.0 / da;
        let (mut ta, mut tb) = ((0.0 - oa) * inv, (1.0 - oa) * inv);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        // NaN-safe: a NaN slab bound (∞·0 cannot occur here, but stay defensive) is ignored.
        if ta > lo {
            lo = ta;
        }
        if tb < hi {
            hi = tb;
        }
    }
    if lo < hi { Some((lo, hi)) } else { None }
}

/// Reference optical depth `∫_{t0}^{t1} grid.density(o + t d) dt` (units of `t`, i.e. `|d|`
/// grid-local lengths) by the midpoint rule with `n_steps` (clamped to [1, 10⁸]) steps over
/// the part of `[t0, t1]` inside the unit cube, accumulated in f64. For tests: accurate to
/// O(h²) (the trilinear density is piecewise smooth), slow, allocation-free.
pub fn grid_optical_depth_reference(
    grid: &DensityGrid,
    o_local: Vec3,
    d_local: Vec3,
    t0: f32,
    t1: f32,
    n_steps: u32,
) -> f64 {
    let Some((lo, hi)) = unit_cube_overlap(o_local, d_local, t0, t1) else { return 0.0 };
    if !(hi - lo).is_finite() {
        // d = 0 and infinite range: constant density over an infinite interval.
        return if grid.density(o_local) > 0.0 { f64::INFINITY } else { 0.0 };
    }
    let n = n_steps.clamp(1, 100_000_000);
    let (lo, hi) = (lo as f64, hi as f64);
    let h = (hi - lo) / n as f64;
    let (o, d) = (o_local.as_dvec3(), d_local.as_dvec3());
    let mut sum = 0.0;
    for i in 0..n {
        let t = lo + (i as f64 + 0.5) * h;
        sum += grid.density((o + t * d).as_vec3()) as f64;
    }
    sum * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_overlap_cases() {
        let hit = unit_cube_overlap(Vec3::new(-1.0, 0.5, 0.5), Vec3::X, 0.0, f32::INFINITY);
        assert_eq!(hit, Some((1.0, 2.0)), "axis-aligned entry/exit");
        assert_eq!(
            unit_cube_overlap(Vec3::new(-1.0, 1.5, 0.5), Vec3::X, 0.0, 10.0),
            None,
            "parallel outside"
        );
        assert_eq!(
            unit_cube_overlap(Vec3::new(0.5, 0.5, 0.5), Vec3::new(-0.0, 0.0, 1.0), 0.0, 10.0),
            Some((0.0, 0.5)),
            "-0 component"
        );
        assert_eq!(
            unit_cube_overlap(Vec3::new(0.5, 1.0, 0.5), Vec3::X, 0.0, 10.0),
            Some((0.0, 0.5)),
            "on a face, parallel"
        );
        assert_eq!(
            unit_cube_overlap(Vec3::splat(0.5), Vec3::ZERO, 0.0, f32::INFINITY),
            Some((0.0, f32::INFINITY)),
            "d = 0 inside"
        );
        assert_eq!(unit_cube_overlap(Vec3::splat(0.5), Vec3::X, f32::NAN, 1.0), None, "NaN t0");
        assert_eq!(
            unit_cube_overlap(Vec3::splat(2.0), Vec3::ONE, 0.0, 10.0),
            None,
            "pointing away"
        );
    }

    #[test]
    fn reference_optical_depth_of_constant_grid() {
        let g = DensityGrid::from_fn([3, 3, 3], |_| 2.0);
        let o = Vec3::new(-0.5, 0.25, 0.75);
        let d = Vec3::new(2.0, 0.0, 0.0); // non-unit: t in units of |d|
        let tau = grid_optical_depth_reference(&g, o, d, 0.0, f32::INFINITY, 100);
        // Constant density 2 over t ∈ [0.25, 0.75]: exact up to f64 summation.
        assert!((tau - 1.0).abs() < 1e-9, "τ = {tau}");
    }
}
