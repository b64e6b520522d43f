//! Bounds of one light or a cluster of lights for many-light sampling: where it is, how
//! strongly it can emit, and in which directions (Conty Estevez & Kulla 2018, "Importance
//! Sampling of Many Lights with Adaptive Tree Splitting", §4; PBR 4e §12.6.3).
//!
//! Units differ from pbrt-v4 on purpose: `phi` bounds the *radiant intensity* (film
//! luminance per steradian, W·sr⁻¹ scaled by the film's luminance weighting), not the power.
//! A point light of intensity I then has importance I/d², its irradiance, and a small area
//! light of radiance L and area A has L·A·cos/d², its irradiance too. pbrt's power-based
//! φ gives point lights 4π/π = 4× the weight of equally bright area lights; here every kind
//! of light is compared in the same unit, and so are the infinite lights (their importance
//! is their irradiance, see `super::select`).

use std::f32::consts::PI;

use glam::{Quat, Vec3};

/// Spatial, directional and intensity bounds of a light or of a cluster of lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBounds {
    /// Lower corner of the box holding every emitting point, m.
    pub lo: Vec3,
    /// Upper corner, m.
    pub hi: Vec3,
    /// Upper bound of the radiant intensity towards any direction (film luminance · sr⁻¹;
    /// summed over a cluster), ≥ 0.
    pub phi: f32,
    /// Axis of the cone of surface normals (unit).
    pub w: Vec3,
    /// cos θo: half-angle of the normal cone (−1: every direction, a point light).
    pub cos_theta_o: f32,
    /// cos θe: how far beyond the normal cone light still leaves (0: a Lambertian surface,
    /// θe = π/2).
    pub cos_theta_e: f32,
    /// θo in radians, [0, π] (kept beside its cosine: the build's cone unions need it).
    pub theta_o_rad: f32,
    /// θe in radians, [0, π/2].
    pub theta_e_rad: f32,
    /// Emits on both sides of its normals.
    pub two_sided: bool,
}

impl LightBounds {
    /// An isotropic point of intensity bound `phi`.
    pub fn point(p: Vec3, phi: f32) -> Self {
        Self {
            lo: p,
            hi: p,
            phi,
            w: Vec3::Z,
            cos_theta_o: -1.0,
            cos_theta_e: 0.0,
            theta_o_rad: PI,
            theta_e_rad: 0.5 * PI,
            two_sided: false,
        }
    }

    /// These bounds with the normal cone (axis `w`, half-angle `theta_o`) and the
    /// emission spread `theta_e` beyond it (radians).
    pub fn with_cone(self, w: Vec3, theta_o: f32, theta_e: f32) -> Self {
        let (theta_o, theta_e) = (theta_o.clamp(0.0, PI), theta_e.clamp(0.0, 0.5 * PI));
        Self {
            w,
            theta_o_rad: theta_o,
            theta_e_rad: theta_e,
            cos_theta_o: theta_o.cos(),
            cos_theta_e: theta_e.cos(),
            ..self
        }
    }

    /// A flat emitter: box `lo`..`hi`, intensity bound `phi`, normal `n`, Lambertian.
    pub fn flat(lo: Vec3, hi: Vec3, phi: f32, n: Vec3, two_sided: bool) -> Self {
        Self { lo, hi, two_sided, ..Self::point(lo, phi) }.with_cone(n, 0.0, 0.5 * PI)
    }

    /// True for a single isotropic point (most lamps): a box of size 0 emitting in every
    /// direction, whose importance has a cheaper exact form.
    #[inline]
    pub fn is_isotropic_point(&self) -> bool {
        self.cos_theta_o <= -1.0 && self.lo == self.hi
    }

    /// Centre of the box, m.
    #[inline]
    pub fn centre(&self) -> Vec3 {
        0.5 * (self.lo + self.hi)
    }

    /// Squared radius of the box's bounding sphere, m².
    #[inline]
    fn radius2(&self) -> f32 {
        0.25 * (self.hi - self.lo).length_squared()
    }

    /// The bounds of `self` and `b` together: union of boxes and normal cones, intensities
    /// summed (Conty Estevez & Kulla 2018, §4.1 and its appendix for the cone union).
    pub fn union(&self, b: &Self) -> Self {
        if self.phi <= 0.0 {
            return *b;
        }
        if b.phi <= 0.0 {
            return *self;
        }
        let same = self.w == b.w && self.theta_o_rad == b.theta_o_rad;
        let (w, theta_o) = if same {
            (self.w, self.theta_o_rad)
        } else {
            cone_union((self.w, self.theta_o_rad), (b.w, b.theta_o_rad))
        };
        let theta_e = self.theta_e_rad.max(b.theta_e_rad);
        Self {
            lo: self.lo.min(b.lo),
            hi: self.hi.max(b.hi),
            phi: self.phi + b.phi,
            w,
            cos_theta_o: if same { self.cos_theta_o } else { theta_o.cos() },
            cos_theta_e: if theta_e == self.theta_e_rad { self.cos_theta_e } else { b.cos_theta_e },
            theta_o_rad: theta_o,
            theta_e_rad: theta_e,
            two_sided: self.two_sided || b.two_sided,
        }
    }

    /// Upper bound of the irradiance-like contribution of these lights at `p`, for a
    /// receiver with normal `n` (`Vec3::ZERO`: a medium point, no cosine) that receives on
    /// both sides (`two_sided_receiver`, e.g. glass) or only on the side `n` points to.
    ///
    /// Conservative: it is positive wherever a light inside could contribute (the angles
    /// are widened by the half-angle θb the box subtends from `p`), so sampling by it is
    /// unbiased. Inside the bounding sphere the distance is clamped to its radius. (Light
    /// selection weighs an isotropic point by the cheaper exact form in
    /// `LightContext::point_importance`, which equals this for a box of size 0.)
    #[inline]
    pub fn importance(&self, p: Vec3, n: Vec3, two_sided_receiver: bool) -> f32 {
        if !(self.phi > 0.0) {
            return 0.0;
        }
        let r2 = self.radius2();
        let d = p - self.centre();
        let len2 = d.length_squared();
        let dist2 = len2.max(r2);
        if !(dist2 > 0.0) {
            // `p` is the light's own position: the contribution is unbounded there.
            return f32::MAX;
        }
        // Half-angle θb that the bounding sphere subtends (π when p is inside).
        let (cos_b, sin_b) = if len2 > r2 {
            let s2 = r2 / len2;
            ((1.0 - s2).max(0.0).sqrt(), s2.sqrt())
        } else {
            (-1.0, 0.0)
        };
        let wi = if len2 > 0.0 { d / len2.sqrt() } else { self.w };
        // Angle θw between the cone axis and the direction towards p.
        let mut cos_w = self.w.dot(wi);
        if self.two_sided {
            cos_w = cos_w.abs();
        }
        let sin_w = (1.0 - cos_w * cos_w).max(0.0).sqrt();
        let sin_o = (1.0 - self.cos_theta_o * self.cos_theta_o).max(0.0).sqrt();
        // cos(max(0, θw − θo)).
        let (cos_x, sin_x) = if cos_w >= self.cos_theta_o {
            (1.0, 0.0)
        } else {
            (cos_w * self.cos_theta_o + sin_w * sin_o, sin_w * self.cos_theta_o - cos_w * sin_o)
        };
        // cos(max(0, θw − θo − θb)).
        let cos_p = if cos_x >= cos_b { 1.0 } else { cos_x * cos_b + sin_x * sin_b };
        if cos_p <= self.cos_theta_e {
            return 0.0;
        }
        let mut imp = self.phi * cos_p / dist2;
        if n != Vec3::ZERO {
            // Receiver cosine, widened by θb: cos(max(0, θi − θb)).
            let mut cos_i = -n.dot(wi);
            if two_sided_receiver {
                cos_i = cos_i.abs();
            }
            let cos_i = cos_i.clamp(-1.0, 1.0);
            let cos_ip = if cos_i >= cos_b {
                1.0
            } else {
                cos_i * cos_b + (1.0 - cos_i * cos_i).max(0.0).sqrt() * sin_b
            };
            if cos_ip <= 0.0 {
                return 0.0;
            }
            imp *= cos_ip;
        }
        imp
    }

    /// The largest cosine between `dir` (unit) and a direction from `p` into the box's
    /// bounding sphere: cos(max(0, θ − θb)), with θ the angle to the centre and θb the
    /// half-angle the sphere subtends (1 when `p` is inside).
    #[inline]
    pub fn max_cos_towards(&self, p: Vec3, dir: Vec3) -> f32 {
        let to = self.centre() - p;
        let len2 = to.length_squared();
        let r2 = self.radius2();
        if len2 <= r2 || !(len2 > 0.0) {
            return 1.0;
        }
        let c = (dir.dot(to) / len2.sqrt()).clamp(-1.0, 1.0);
        let s2 = r2 / len2;
        let (cos_b, sin_b) = ((1.0 - s2).max(0.0).sqrt(), s2.sqrt());
        if c >= cos_b { 1.0 } else { c * cos_b + (1.0 - c * c).max(0.0).sqrt() * sin_b }
    }

    /// Importance for choosing a light to sample a ray segment equiangularly towards
    /// (Kulla & Fajardo 2012): ∫ I / r(t)² dt over the segment `o + t d`, `t ∈ [t0, t1]`,
    /// which for a point at distance D from the line is `I (θ1 − θ0) / D`. D is clamped to
    /// the cluster's radius (the light may be anywhere inside), so the bound stays finite.
    /// Emission cones are ignored (a spot is bounded as a point light).
    #[inline]
    pub fn segment_importance(&self, o: Vec3, d: Vec3, t0: f32, t1: f32) -> f32 {
        if !(self.phi > 0.0) || !(t1 > t0) {
            return 0.0;
        }
        let to_c = self.centre() - o;
        let tc = to_c.dot(d);
        let perp2 = to_c.cross(d).length_squared();
        let dist = perp2.max(self.radius2()).sqrt().max(1e-6 * (1.0 + tc.abs()));
        let a0 = ((t0 - tc) / dist).atan();
        let a1 = if t1.is_finite() { ((t1 - tc) / dist).atan() } else { 0.5 * PI };
        let imp = self.phi * (a1 - a0).max(0.0) / dist;
        if imp.is_finite() { imp } else { f32::MAX }
    }

    /// The orientation measure M_Ω of the cone (θo, θe) (Conty Estevez & Kulla 2018, eq. 1):
    /// the cosine-weighted solid angle the cluster emits into; used by the build's cost.
    pub fn orientation_measure(&self) -> f32 {
        let (theta_o, theta_e) = (self.theta_o_rad, self.theta_e_rad);
        let theta_w = (theta_o + theta_e).min(PI);
        let (sin_o, cos_o) =
            ((1.0 - self.cos_theta_o * self.cos_theta_o).max(0.0).sqrt(), self.cos_theta_o);
        2.0 * PI * (1.0 - cos_o)
            + 0.5
                * PI
                * (2.0 * theta_w * sin_o - (theta_o - 2.0 * theta_w).cos() - 2.0 * theta_o * sin_o
                    + cos_o)
    }
}

/// Union of two direction cones given as (unit axis, half-angle in radians): the smallest
/// cone (in this construction) holding both.
fn cone_union(a: (Vec3, f32), b: (Vec3, f32)) -> (Vec3, f32) {
    let (a, b) = if b.1 > a.1 { (b, a) } else { (a, b) };
    if a.1 >= PI {
        return (a.0, PI);
    }
    let theta_d = a.0.dot(b.0).clamp(-1.0, 1.0).acos();
    if (theta_d + b.1).min(PI) <= a.1 {
        return a;
    }
    let theta_o = 0.5 * (a.1 + theta_d + b.1);
    if theta_o >= PI {
        return (a.0, PI);
    }
    // Rotate a's axis towards b's by θo − θa.
    let axis = a.0.cross(b.0);
    if axis.length_squared() < 1e-12 {
        return (a.0, PI);
    }
    let w = Quat::from_axis_angle(axis.normalize(), theta_o - a.1) * a.0;
    (w.normalize_or(a.0), theta_o)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(p: Vec3, n: Vec3, phi: f32) -> LightBounds {
        LightBounds::flat(p - Vec3::splat(0.1), p + Vec3::splat(0.1), phi, n, false)
    }

    #[test]
    fn cone_union_holds_both_cones() {
        let mut rng = crate::sampling::Pcg32::new(5, 7);
        for _ in 0..2000 {
            let dir = |rng: &mut crate::sampling::Pcg32| {
                crate::sampling::sample_uniform_sphere(glam::Vec2::new(
                    rng.next_f32(),
                    rng.next_f32(),
                ))
            };
            let a = (dir(&mut rng), rng.next_f32() * PI);
            let b = (dir(&mut rng), rng.next_f32() * PI);
            let (w, t) = cone_union(a, b);
            // Every direction of a and b lies within t of w: check the cones' far edges.
            for (axis, half) in [a, b] {
                let d = w.dot(axis).clamp(-1.0, 1.0).acos();
                assert!(d + half <= t + 1e-3 || t >= PI, "cone ({axis}, {half}) not in ({w}, {t})");
            }
        }
    }

    #[test]
    fn point_importance_is_irradiance() {
        let b = LightBounds::point(Vec3::new(0.0, 2.0, 0.0), 8.0);
        // I / d² at a medium point; × cos at a surface facing it.
        // f32 rounding of 8 / 4 and a unit cosine: 1e-6 absolute.
        assert!((b.importance(Vec3::ZERO, Vec3::ZERO, false) - 2.0).abs() < 1e-6);
        assert!((b.importance(Vec3::ZERO, Vec3::Y, false) - 2.0).abs() < 1e-6);
        // Behind a one-sided receiver: nothing; a two-sided one receives.
        assert_eq!(b.importance(Vec3::ZERO, -Vec3::Y, false), 0.0);
        assert!((b.importance(Vec3::ZERO, -Vec3::Y, true) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn area_light_behind_its_face_has_no_importance() {
        let b = area(Vec3::new(0.0, 3.0, 0.0), -Vec3::Y, 1.0);
        assert!(b.importance(Vec3::ZERO, Vec3::ZERO, false) > 0.0);
        assert_eq!(b.importance(Vec3::new(0.0, 6.0, 0.0), Vec3::ZERO, false), 0.0);
        let two = LightBounds { two_sided: true, ..b };
        assert!(two.importance(Vec3::new(0.0, 6.0, 0.0), Vec3::ZERO, false) > 0.0);
    }

    #[test]
    fn cluster_importance_bounds_its_members() {
        // The union's importance is at least the largest member's at random points
        // (conservative bound, what makes the tree unbiased and effective).
        let mut rng = crate::sampling::Pcg32::new(11, 3);
        let mut r = || rng.next_f32();
        for _ in 0..500 {
            let mut v = Vec::new();
            for _ in 0..4 {
                let p = Vec3::new(r(), r(), r()) * 4.0;
                let n = crate::sampling::sample_uniform_sphere(glam::Vec2::new(r(), r()));
                v.push(area(p, n, 1.0 + r()));
            }
            let u = v.iter().skip(1).fold(v[0], |acc, b| acc.union(b));
            let p = Vec3::new(r(), r(), r()) * 8.0 - 2.0;
            let n = crate::sampling::sample_uniform_sphere(glam::Vec2::new(r(), r()));
            for b in &v {
                let (ib, iu) = (b.importance(p, n, false), u.importance(p, n, false));
                assert!(ib <= 0.0 || iu > 0.0, "member {ib} > 0 but cluster 0");
            }
        }
    }

    #[test]
    fn segment_importance_is_the_equiangular_integral() {
        // A point at distance 2 from the x axis, the segment from x = −50 to ∞:
        // ∫ I/(4 + x²) dx = (I/2)(π/2 + atan(25)).
        let b = LightBounds::point(Vec3::new(0.0, 2.0, 0.0), 3.0);
        let i = b.segment_importance(Vec3::new(-50.0, 0.0, 0.0), Vec3::X, 0.0, f32::INFINITY);
        let exact = 1.5 * (0.5 * PI + 25f32.atan());
        // Two f32 atan and a cross product: 1e-5 relative.
        assert!((i - exact).abs() < 1e-5 * exact, "{i} vs {exact}");
        // A finite piece, x from −1 to 3: (I/2)(atan(1.5) + atan(0.5)).
        let i = b.segment_importance(Vec3::new(-1.0, 0.0, 0.0), Vec3::X, 0.0, 4.0);
        let exact = 1.5 * (1.5f32.atan() + 0.5f32.atan());
        assert!((i - exact).abs() < 1e-5 * exact, "{i} vs {exact}");
        assert_eq!(b.segment_importance(Vec3::ZERO, Vec3::X, 1.0, 1.0), 0.0);
    }
}
