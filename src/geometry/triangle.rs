//! Watertight ray–triangle intersection (Woop, Benthin & Wald 2013, "Watertight
//! Ray/Triangle Intersection", JCGT 2(1)), with the error bound of the reconstructed
//! hit point (PBR 4e §6.8.5).
//!
//! obvhs' own Möller–Trumbore test is not watertight (its source says so), so rays that
//! graze a shared edge could slip through a closed mesh; this test cannot.

use glam::Vec3;

use super::ray::gamma;

/// A ray prepared for the watertight test: the permutation and shear that map the ray
/// direction to +Z. Computed once per ray, reused for every triangle.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay {
    o: Vec3,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

/// Where a ray hit a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter.
    pub t: f32,
    /// Barycentric weights of (v0, v1, v2); they sum to 1.
    pub b: [f32; 3],
}

impl ShearedRay {
    /// Prepare a ray with origin `o` and (non-zero, finite) direction `d`.
    #[inline]
    pub fn new(o: Vec3, d: Vec3) -> Self {
        let a = d.abs();
        let kz = if a.x > a.y {
            if a.x > a.z { 0 } else { 2 }
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let sz = 1.0 / d[kz];
        Self { o, kx, ky, kz, sx: d[kx] * sz, sy: d[ky] * sz, sz }
    }

    /// Intersect the triangle (v0, v1, v2); hits with `0 < t < t_max` are reported.
    #[inline]
    pub fn intersect(&self, v0: Vec3, v1: Vec3, v2: Vec3, t_max: f32) -> Option<TriangleHit> {
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let a = v0 - self.o;
        let b = v1 - self.o;
        let c = v2 - self.o;
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // Fall back to double precision on an exact edge hit (the paper's §3.3).
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let (ax, ay, bx, by, cx, cy) =
                (ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64);
            u = (cx * by - cy * bx) as f32;
            v = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let az = self.sz * a[kz];
        let bz = self.sz * b[kz];
        let cz = self.sz * c[kz];
        let t_scaled = u * az + v * bz + w * cz;
        if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
            return None;
        }
        if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
            return None;
        }
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        // Conservative bound on t's error (PBR 4e §6.8.5 "Triangle Intersection Error")
        // so a hit that might lie behind the origin is rejected.
        let max_z = Vec3::new(az, bz, cz).abs().max_element();
        let delta_z = gamma(3) * max_z;
        let max_x = Vec3::new(ax, bx, cx).abs().max_element();
        let max_y = Vec3::new(ay, by, cy).abs().max_element();
        let delta_x = gamma(5) * (max_x + max_z);
        let delta_y = gamma(5) * (max_y + max_z);
        let delta_e = 2.0 * (gamma(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
        let max_e = Vec3::new(u, v, w).abs().max_element();
        let delta_t =
            3.0 * (gamma(3) * max_e * max_z + delta_e * max_z + delta_z * max_e) * inv.abs();
        if t <= delta_t {
            return None;
        }
        Some(TriangleHit { t, b: [u * inv, v * inv, w * inv] })
    }
}

/// Absolute error bound of the point `b0 v0 + b1 v1 + b2 v2` (PBR 4e eq. 6.25).
#[inline]
pub fn barycentric_point_error(b: [f32; 3], v0: Vec3, v1: Vec3, v2: Vec3) -> Vec3 {
    ((v0 * b[0]).abs() + (v1 * b[1]).abs() + (v2 * b[2]).abs()) * gamma(7)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_inside_and_misses_outside() {
        let (v0, v1, v2) =
            (Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
        let r = ShearedRay::new(Vec3::new(0.0, 0.0, -2.0), Vec3::Z);
        let h = r.intersect(v0, v1, v2, f32::INFINITY).expect("centre ray must hit");
        assert!((h.t - 2.0).abs() < 1e-6, "t = {}", h.t);
        let p = v0 * h.b[0] + v1 * h.b[1] + v2 * h.b[2];
        assert!(p.length() < 1e-6, "reconstructed point {p:?}");
        let r = ShearedRay::new(Vec3::new(2.0, 0.0, -2.0), Vec3::Z);
        assert!(r.intersect(v0, v1, v2, f32::INFINITY).is_none());
        // Behind the origin and beyond t_max.
        let r = ShearedRay::new(Vec3::new(0.0, 0.0, 2.0), Vec3::Z);
        assert!(r.intersect(v0, v1, v2, f32::INFINITY).is_none());
        let r = ShearedRay::new(Vec3::new(0.0, 0.0, -2.0), Vec3::Z);
        assert!(r.intersect(v0, v1, v2, 1.5).is_none());
    }

    #[test]
    fn shared_edge_is_watertight() {
        // Two triangles sharing the diagonal of a quad; rays exactly on the diagonal must
        // hit at least one of them.
        let (a, b, c, d) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        for i in 0..=1000 {
            let s = i as f32 / 1000.0;
            let o = Vec3::new(s, s, 1.0) + Vec3::new(0.3, -0.2, 0.0) * 1e-3;
            let dir = (Vec3::new(s, s, 0.0) - o).normalize();
            let r = ShearedRay::new(o, dir);
            let hit = r.intersect(a, b, c, f32::INFINITY).is_some()
                || r.intersect(a, c, d, f32::INFINITY).is_some();
            assert!(hit, "ray through diagonal point s = {s} slipped through");
        }
    }

    #[test]
    fn degenerate_triangles_never_hit() {
        let r = ShearedRay::new(Vec3::new(0.0, 0.0, -1.0), Vec3::Z);
        let p = Vec3::ZERO;
        assert!(r.intersect(p, p, p, f32::INFINITY).is_none(), "point triangle");
        assert!(
            r.intersect(
                Vec3::new(-1.0, 0.0, 0.0),
                Vec3::ZERO,
                Vec3::new(1.0, 0.0, 0.0),
                f32::INFINITY
            )
            .is_none(),
            "line triangle"
        );
    }
}
