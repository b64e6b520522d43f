//! Analytic shapes intersected directly: spheres, infinite planes, discs and oriented boxes
//! (height fields live in [`super::heightfield`]).
//!
//! Each shape sits in a rigid frame (rotation + translation; scale is folded into the
//! shape's own parameters), is intersected in that frame, and reports a local hit point
//! that is snapped onto the surface. The world point's error bound follows PBR 4e §6.8.5
//! (reprojection for the sphere: eq. 6.24 and "Sphere intersection error"; exact planar
//! coordinate for the planar shapes, then the rounding of the rigid transform, §6.8.3).
//!
//! Self-intersection is excluded by the test itself rather than by a `t` epsilon: an
//! origin that lies on the surface within the rounding error of the computation (the
//! "band") cannot hit that surface at `t ≈ 0`. For a planar face that means the face is
//! skipped; for the sphere only the far root of the chord remains (PBR 4e §6.8.4 handles
//! the same case with interval arithmetic on `t`). This keeps spawned rays from re-hitting
//! the surface they leave at every coordinate magnitude.

use glam::{Mat3, Vec2, Vec3};
use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use super::frame::{BAND_GAMMA, RigidFrame, ShapeHit, ShapeSurface, frame_box_bounds};
use super::heightfield::HeightField;
use super::ray::gamma;

/// A sphere of radius `radius_m` (m) about the frame's origin. UVs (times `uv_scale`):
/// u = φ/2π with φ = atan2(z, x) ∈ [0, 2π) about local +Y, v = θ/π from the +Y pole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre and orientation (orientation only moves the UV seam).
    pub frame: RigidFrame,
    /// Radius, m, > 0.
    pub radius_m: f32,
    /// Texture repeats.
    pub uv_scale: f32,
}

/// An infinite plane through the frame's origin with normal local +Y; UV = local (x, z) in
/// metres times `uv_scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Position and orientation.
    pub frame: RigidFrame,
    /// Texture repeats per metre.
    pub uv_scale: f32,
}

/// A disc of radius `radius_m` (m) in the local XZ plane (normal local +Y); UV planar over the
/// disc's square, (0,0) at local (−r, −r), times `uv_scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// Centre and orientation.
    pub frame: RigidFrame,
    /// Radius, m, > 0.
    pub radius_m: f32,
    /// Texture repeats.
    pub uv_scale: f32,
}

/// A box of half extents `half` (m) about the frame's origin, faces along the local axes.
/// UVs per face as the built-in box mesh (0..1 on each face, times `uv_scale`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Centre and orientation.
    pub frame: RigidFrame,
    /// Half extents, m, each > 0.
    pub half: Vec3,
    /// Texture repeats.
    pub uv_scale: f32,
}

impl Sphere {
    /// Surface area, m².
    pub fn area(&self) -> f32 {
        4.0 * PI * self.radius_m * self.radius_m
    }

    /// Closest hit with `0 < t < t_max`.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<ShapeHit> {
        let r = self.radius_m;
        if !(r > 0.0) {
            return None;
        }
        let c = self.frame.origin;
        let f = o - c;
        let a = d.length_squared();
        if !(a > 0.0) {
            return None;
        }
        let b = f.dot(d); // half of the quadratic's b
        // Discriminant in the precise form r² − |f⊥|² = (r − |f⊥|)(r + |f⊥|) (PBR 4e §6.8.4,
        // after Haines et al. 2019 "Precision Improvements for Ray/Sphere Intersection").
        let f_perp = f - d * (b / a);
        let l = f_perp.length();
        let disc = (r - l) * (r + l);
        if disc < 0.0 {
            return None;
        }
        let fl = f.length();
        let s = fl - r; // signed distance of the origin to the sphere
        let band = gamma(BAND_GAMMA) * (fl + r + c.abs().element_sum());
        let t = if s.abs() <= band {
            // The origin is on the sphere: the root at t = 0 is the surface being left; only
            // the chord's far end can be hit, and only by a ray going inwards.
            if b >= 0.0 {
                return None;
            }
            -2.0 * b / a
        } else {
            // Roots of a t² + 2 b t + cc = 0 with cc = |f|² − r² = s (|f| + r) (exact sign).
            let cc = s * (fl + r);
            let q = -(b + b.signum() * (a * disc).sqrt());
            if q == 0.0 {
                return None;
            }
            let (t0, t1) = {
                let (x, y) = (q / a, cc / q);
                if x < y { (x, y) } else { (y, x) }
            };
            if t0 > 0.0 { t0 } else { t1 }
        };
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        // Reproject the local point onto the sphere (PBR 4e eq. 6.24's refinement).
        let pl = f + d * t;
        let len = pl.length();
        if !(len > 0.0) {
            return None;
        }
        Some(ShapeHit { t, local: pl * (r / len) })
    }

    /// World surface at local point `l` (offset from the centre, world axes).
    #[inline]
    pub fn surface(&self, l: Vec3) -> ShapeSurface {
        let c = self.frame.origin;
        let p = c + l;
        // Reprojection error γ₅|l| (PBR 4e §6.8.5) plus the rounding of c + l.
        let p_error = l.abs() * gamma(5) + (c.abs() + l.abs()) * gamma(1);
        let n = (l / self.radius_m).normalize_or(Vec3::Y);
        // UVs in the sphere's own (rotated) frame.
        let lr = self.frame.to_local_vector(n);
        let mut phi = lr.z.atan2(lr.x);
        if phi < 0.0 {
            phi += TAU;
        }
        let theta = lr.y.clamp(-1.0, 1.0).acos();
        let uv = Vec2::new(phi / TAU, theta / PI) * self.uv_scale;
        // ∂p/∂u = 2π r (−sinθ sinφ, 0, sinθ cosφ) in the local frame, over uv_scale.
        let dpdu_l = Vec3::new(-lr.z, 0.0, lr.x) * (TAU * self.radius_m / self.uv_scale);
        let dpdu = self.frame.to_world_vector(dpdu_l);
        ShapeSurface { p, p_error, n, ns: n, uv, dpdu }
    }
}

/// Hit of the local plane y = `h` by a local ray, skipped when the origin is in the band.
#[inline]
fn planar_t(ol: Vec3, dl: Vec3, axis: usize, h: f32, band: f32, t_max: f32) -> Option<f32> {
    let dist = ol[axis] - h;
    if dist.abs() <= band || dl[axis] == 0.0 {
        return None;
    }
    let t = -dist / dl[axis];
    (t > 0.0 && t < t_max).then_some(t)
}

impl Plane {
    /// Closest hit with `0 < t < t_max`.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<ShapeHit> {
        let (ol, dl) = (self.frame.to_local_point(o), self.frame.to_local_vector(d));
        let t = planar_t(ol, dl, 1, 0.0, self.frame.band(o, 0.0), t_max)?;
        let local = Vec3::new(ol.x + t * dl.x, 0.0, ol.z + t * dl.z);
        local.is_finite().then_some(ShapeHit { t, local })
    }

    /// World surface at local point `l`.
    #[inline]
    pub fn surface(&self, l: Vec3) -> ShapeSurface {
        let (p, p_error) = self.frame.to_world_point(l);
        let n = self.frame.to_world_vector(Vec3::Y).normalize();
        let uv = Vec2::new(l.x, l.z) * self.uv_scale;
        let dpdu = self.frame.to_world_vector(Vec3::X) / self.uv_scale;
        ShapeSurface { p, p_error, n, ns: n, uv, dpdu }
    }
}

impl Disc {
    /// Area, m².
    pub fn area(&self) -> f32 {
        PI * self.radius_m * self.radius_m
    }

    /// Closest hit with `0 < t < t_max`.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<ShapeHit> {
        let r = self.radius_m;
        if !(r > 0.0) {
            return None;
        }
        let (ol, dl) = (self.frame.to_local_point(o), self.frame.to_local_vector(d));
        let t = planar_t(ol, dl, 1, 0.0, self.frame.band(o, r), t_max)?;
        let local = Vec3::new(ol.x + t * dl.x, 0.0, ol.z + t * dl.z);
        (local.x * local.x + local.z * local.z <= r * r).then_some(ShapeHit { t, local })
    }

    /// World surface at local point `l`.
    #[inline]
    pub fn surface(&self, l: Vec3) -> ShapeSurface {
        let (p, p_error) = self.frame.to_world_point(l);
        let n = self.frame.to_world_vector(Vec3::Y).normalize();
        let r2 = 2.0 * self.radius_m;
        let uv = Vec2::new(l.x / r2 + 0.5, l.z / r2 + 0.5) * self.uv_scale;
        let dpdu = self.frame.to_world_vector(Vec3::X) * (r2 / self.uv_scale);
        ShapeSurface { p, p_error, n, ns: n, uv, dpdu }
    }
}

/// Box faces as (axis, sign, u axis, v axis), the same (u, v) as the built-in box mesh.
const FACES: [(usize, f32, Vec3, Vec3); 6] = [
    (0, 1.0, Vec3::NEG_Z, Vec3::Y),
    (0, -1.0, Vec3::Z, Vec3::Y),
    (1, 1.0, Vec3::X, Vec3::NEG_Z),
    (1, -1.0, Vec3::X, Vec3::Z),
    (2, 1.0, Vec3::X, Vec3::Y),
    (2, -1.0, Vec3::NEG_X, Vec3::Y),
];

impl Cuboid {
    /// Surface area, m².
    pub fn area(&self) -> f32 {
        let h = self.half;
        8.0 * (h.x * h.y + h.y * h.z + h.z * h.x)
    }

    /// Closest hit with `0 < t < t_max`: the six faces as rectangles, each skipped when the
    /// origin lies on its plane (so a ray leaving a face can still hit the others from
    /// inside). Edge tests are inclusive with a 4-ulp slack so no ray slips between faces.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<ShapeHit> {
        let h = self.half;
        if !(h.min_element() > 0.0) {
            return None;
        }
        let (ol, dl) = (self.frame.to_local_point(o), self.frame.to_local_vector(d));
        let band = self.frame.band(o, h.element_sum());
        let slack = h * (1.0 + 4.0 * f32::EPSILON);
        let mut best: Option<ShapeHit> = None;
        let mut t_best = t_max;
        for (axis, sign, _, _) in FACES {
            let Some(t) = planar_t(ol, dl, axis, sign * h[axis], band, t_best) else { continue };
            let mut l = ol + dl * t;
            l[axis] = sign * h[axis];
            let (j, k) = ((axis + 1) % 3, (axis + 2) % 3);
            if l[j].abs() <= slack[j] && l[k].abs() <= slack[k] {
                l[j] = l[j].clamp(-h[j], h[j]);
                l[k] = l[k].clamp(-h[k], h[k]);
                t_best = t;
                best = Some(ShapeHit { t, local: l });
            }
        }
        best
    }

    /// The face a local surface point lies on (its snapped coordinate equals ±half).
    #[inline]
    fn face_of(&self, l: Vec3) -> usize {
        let h = self.half;
        let rel = (l.abs() / h).to_array();
        let axis = if rel[0] >= rel[1] && rel[0] >= rel[2] {
            0
        } else if rel[1] >= rel[2] {
            1
        } else {
            2
        };
        2 * axis + usize::from(l[axis] < 0.0)
    }

    /// World surface at local point `l`.
    #[inline]
    pub fn surface(&self, l: Vec3) -> ShapeSurface {
        let (axis, sign, u, v) = FACES[self.face_of(l)];
        let (p, p_error) = self.frame.to_world_point(l);
        let mut nl = Vec3::ZERO;
        nl[axis] = sign;
        let n = self.frame.to_world_vector(nl).normalize();
        let (hu, hv) = ((u * self.half).abs().element_sum(), (v * self.half).abs().element_sum());
        let (a, b) = (l.dot(u) / hu, l.dot(v) / hv);
        let uv = Vec2::new((a + 1.0) * 0.5, 1.0 - (b + 1.0) * 0.5) * self.uv_scale;
        let dpdu = self.frame.to_world_vector(u) * (2.0 * hu / self.uv_scale);
        ShapeSurface { p, p_error, n, ns: n, uv, dpdu }
    }
}

/// An analytic shape (closed set: matched per ray, no dynamic dispatch).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Sphere.
    Sphere(Sphere),
    /// Infinite plane (kept outside the BVH).
    Plane(Plane),
    /// Disc.
    Disc(Disc),
    /// Oriented box.
    Cuboid(Cuboid),
    /// Height field (shared: it can be large).
    HeightField(Arc<HeightField>),
}

impl Shape {
    /// Closest hit with `0 < t < t_max` along `o + t d`.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<ShapeHit> {
        match self {
            Shape::Sphere(s) => s.intersect(o, d, t_max),
            Shape::Plane(s) => s.intersect(o, d, t_max),
            Shape::Disc(s) => s.intersect(o, d, t_max),
            Shape::Cuboid(s) => s.intersect(o, d, t_max),
            Shape::HeightField(s) => s.intersect(o, d, t_max),
        }
    }

    /// World surface at a hit's local point.
    #[inline]
    pub fn surface(&self, local: Vec3) -> ShapeSurface {
        match self {
            Shape::Sphere(s) => s.surface(local),
            Shape::Plane(s) => s.surface(local),
            Shape::Disc(s) => s.surface(local),
            Shape::Cuboid(s) => s.surface(local),
            Shape::HeightField(s) => s.surface(local),
        }
    }

    /// Surface area, m² (∞ for a plane).
    pub fn area(&self) -> f32 {
        match self {
            Shape::Sphere(s) => s.area(),
            Shape::Plane(_) => f32::INFINITY,
            Shape::Disc(s) => s.area(),
            Shape::Cuboid(s) => s.area(),
            // Only a light-sampling quantity; height fields are not sampled as lights.
            Shape::HeightField(_) => f32::INFINITY,
        }
    }

    /// World bounds (min, max), or `None` for an unbounded shape.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        match self {
            Shape::Sphere(s) => Some(frame_box_bounds(
                &RigidFrame::new(s.frame.origin, Mat3::IDENTITY),
                Vec3::splat(s.radius_m),
            )),
            Shape::Plane(_) => None,
            Shape::Disc(s) => {
                Some(frame_box_bounds(&s.frame, Vec3::new(s.radius_m, 0.0, s.radius_m)))
            }
            Shape::Cuboid(s) => Some(frame_box_bounds(&s.frame, s.half)),
            Shape::HeightField(s) => Some(s.bounds()),
        }
    }

    /// True when the shape has no area (it can never be hit).
    pub fn is_degenerate(&self) -> bool {
        let ok = match self {
            // Validated when built.
            Shape::HeightField(_) => return false,
            Shape::Sphere(s) => s.radius_m > 0.0 && s.radius_m.is_finite(),
            Shape::Plane(s) => s.uv_scale > 0.0,
            Shape::Disc(s) => s.radius_m > 0.0 && s.radius_m.is_finite(),
            Shape::Cuboid(s) => s.half.min_element() > 0.0 && s.half.is_finite(),
        };
        let frame = match self {
            Shape::HeightField(_) => return false,
            Shape::Sphere(s) => s.frame,
            Shape::Plane(s) => s.frame,
            Shape::Disc(s) => s.frame,
            Shape::Cuboid(s) => s.frame,
        };
        !(ok && frame.origin.is_finite() && frame.rot.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(o: Vec3) -> RigidFrame {
        RigidFrame::new(o, Mat3::IDENTITY)
    }

    #[test]
    fn sphere_hits_front_and_back() {
        let s = Sphere { frame: frame(Vec3::new(0.0, 0.0, 5.0)), radius_m: 1.0, uv_scale: 1.0 };
        let h = s.intersect(Vec3::ZERO, Vec3::Z, f32::INFINITY).expect("hit");
        assert!((h.t - 4.0).abs() < 1e-5, "t = {}", h.t);
        let h = s.intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::Z, f32::INFINITY).expect("inside");
        assert!((h.t - 1.0).abs() < 1e-5, "t = {}", h.t);
        assert!(s.intersect(Vec3::new(0.0, 2.0, 0.0), Vec3::Z, f32::INFINITY).is_none());
    }

    #[test]
    fn cuboid_hits_each_face_from_outside() {
        let b = Cuboid { frame: frame(Vec3::ZERO), half: Vec3::new(1.0, 2.0, 3.0), uv_scale: 1.0 };
        for (axis, sign, _, _) in FACES {
            let mut o = Vec3::ZERO;
            o[axis] = sign * 10.0;
            let h = b.intersect(o, -o.normalize(), f32::INFINITY).expect("face hit");
            let s = b.surface(h.local);
            let mut want = Vec3::ZERO;
            want[axis] = sign;
            assert!((s.n - want).length() < 1e-6, "axis {axis} sign {sign}: n = {:?}", s.n);
            assert!(s.uv.is_finite() && s.uv.cmpge(Vec2::ZERO).all(), "uv {:?}", s.uv);
        }
    }

    #[test]
    fn disc_misses_outside_radius() {
        let d = Disc { frame: frame(Vec3::ZERO), radius_m: 1.0, uv_scale: 1.0 };
        assert!(d.intersect(Vec3::new(0.5, 1.0, 0.5), -Vec3::Y, f32::INFINITY).is_some());
        assert!(d.intersect(Vec3::new(0.8, 1.0, 0.8), -Vec3::Y, f32::INFINITY).is_none());
    }
}
