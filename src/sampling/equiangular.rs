//! Equiangular distance sampling along a ray towards a point (Kulla & Fajardo 2012,
//! "Importance Sampling Techniques for Path Tracing in Participating Media", EGSR, §3).
//!
//! For a ray `o + t·d` (unit `d`) and a point light at `q`, let `Δ = (q − o)·d` be the ray
//! parameter of the point closest to the light and `D = |(q − o) × d|` the light's distance
//! from the ray. With `θ(t) = atan((t − Δ)/D)`, sampling `θ` uniformly on `[θ(t0), θ(t1)]`
//! gives `t = Δ + D·tan θ` with density
//!
//! `pdf(t) = D / ((θ1 − θ0)·(D² + (t − Δ)²))`,
//!
//! proportional to the `1/r²` fall-off of the light's contribution along the ray (their
//! eq. 8), which distance sampling ignores: it is what removes the fireflies around lamps in
//! fog. `t1` may be infinite (`θ1 = π/2`).

use glam::Vec3;

/// The largest `f32` below π/2: `FRAC_PI_2` itself rounds *above* π/2 in f32, where `tan`
/// is negative. The density mass this cuts off an infinite segment is < 1e-7.
const THETA_MAX: f32 = 1.570_796_2;

/// The light is treated as lying on the ray (no equiangular sampling) when its distance
/// from the ray is below this fraction of its distance from the origin: the density then
/// degenerates towards a delta and distance sampling alone is the better strategy.
const MIN_RELATIVE_OFFSET: f32 = 1e-5;

/// Equiangular sampler for one ray segment and one light position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equiangular {
    /// Ray parameter of the point closest to the light, m.
    delta: f32,
    /// Distance of the light from the ray's line, m (> 0).
    dist: f32,
    /// Angle at `t0`, radians in (−π/2, π/2).
    theta0: f32,
    /// Angle at `t1`, radians in (θ0, π/2).
    theta1: f32,
    /// Segment `[t0, t1]`, m.
    t0: f32,
    t1: f32,
}

impl Equiangular {
    /// Sampler over `[t0, t1]` (`0 ≤ t0 < t1 ≤ ∞`) of the ray `o + t·d` (unit `d`) towards
    /// the light at `q`. `None` when the segment is empty or the light lies (almost) on the
    /// ray's line; such a segment is then left to distance sampling alone.
    pub fn new(o: Vec3, d: Vec3, q: Vec3, t0: f32, t1: f32) -> Option<Self> {
        if !(t0 >= 0.0 && t1 > t0) {
            return None;
        }
        let v = q - o;
        let delta = v.dot(d);
        let dist = v.cross(d).length();
        if !(dist > MIN_RELATIVE_OFFSET * v.length()) || !dist.is_finite() || !delta.is_finite() {
            return None;
        }
        let theta0 = ((t0 - delta) / dist).atan();
        let theta1 =
            if t1.is_finite() { ((t1 - delta) / dist).atan().min(THETA_MAX) } else { THETA_MAX };
        let theta0 = theta0.min(THETA_MAX);
        (theta1 > theta0).then_some(Self { delta, dist, theta0, theta1, t0, t1 })
    }

    /// A distance in `[t0, t1]` and its density (m⁻¹) from one uniform number.
    #[inline]
    pub fn sample(&self, u: f32) -> (f32, f32) {
        let u = if u > 0.0 { u.min(1.0) } else { 0.0 };
        let theta = (self.theta0 + u * (self.theta1 - self.theta0)).min(self.theta1);
        let t = (self.delta + self.dist * theta.tan()).clamp(self.t0, self.t1);
        (t, self.pdf(t))
    }

    /// Density (m⁻¹) of [`Self::sample`] producing `t`; 0 outside `[t0, t1]`.
    #[inline]
    pub fn pdf(&self, t: f32) -> f32 {
        if !(t >= self.t0 && t <= self.t1) {
            return 0.0;
        }
        let x = t - self.delta;
        let p = self.dist / ((self.theta1 - self.theta0) * (self.dist * self.dist + x * x));
        if p.is_finite() { p } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degenerate_inputs_give_none() {
        let o = Vec3::ZERO;
        let d = Vec3::X;
        // Light on the ray's line.
        assert!(Equiangular::new(o, d, Vec3::new(5.0, 0.0, 0.0), 0.0, 10.0).is_none());
        // Empty or inverted segment.
        assert!(Equiangular::new(o, d, Vec3::Y, 1.0, 1.0).is_none());
        assert!(Equiangular::new(o, d, Vec3::Y, 2.0, 1.0).is_none());
        assert!(Equiangular::new(o, d, Vec3::Y, f32::NAN, 1.0).is_none());
    }

    #[test]
    fn samples_stay_in_segment_and_pdf_is_finite() {
        let e =
            Equiangular::new(Vec3::ZERO, Vec3::X, Vec3::new(3.0, 0.01, 0.0), 0.5, f32::INFINITY)
                .unwrap();
        let mut prev = 0.0;
        for i in 0..=1000 {
            let (t, pdf) = e.sample(i as f32 / 1000.0);
            assert!(t >= 0.5 && t.is_finite(), "t = {t}");
            if i > 0 {
                assert!(t >= prev, "not monotone at u = {}", i as f32 / 1000.0);
            }
            prev = t;
            assert!(pdf.is_finite() && pdf >= 0.0);
        }
    }
}
