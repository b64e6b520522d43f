//! A closed-form view of one ray through analytic media (homogeneous and exponential
//! height fog): the ray's intervals inside each medium, computed once, then transmittance
//! `T(0, t)` and the medium properties at any `t` without tracking.
//!
//! Used by equiangular sampling (integrator), which needs the transmittance to an
//! arbitrary point of the segment and the marginal density with which delta tracking would
//! have scattered there (`T(t)·σ_s(t)`) for its MIS weights. Scenes with a voxel grid do
//! not get a segment (no closed form): they use distance sampling alone.

use arrayvec::ArrayVec;
use glam::Vec3;

use super::medium::Intervals;
use super::tracking::{MAX_MEDIA, MediumPoint, PathMedia};
use crate::spectral::SampledSpectrum;

/// One ray `o + t·d` (unit `d`) over `[0, t_end)` through the analytic media of a path.
#[derive(Clone, Debug)]
pub struct RaySegment {
    /// Origin, m.
    pub o: Vec3,
    /// Unit direction.
    pub d: Vec3,
    /// Per medium of the scene: the ray's intervals inside it.
    intervals: ArrayVec<Intervals, MAX_MEDIA>,
    /// Smallest `[t_lo, t_hi)` holding every interval; empty (lo ≥ hi) when no medium.
    hull: (f32, f32),
}

impl RaySegment {
    /// The segment of `o + t·d` over `[0, t_end)`; `None` when a medium is a voxel grid
    /// (no closed form) or no medium overlaps the ray.
    pub fn new(pm: &PathMedia<'_>, o: Vec3, d: Vec3, t_end: f32) -> Option<Self> {
        if pm.set().has_grid() {
            return None;
        }
        let media = pm.set().media();
        let mut intervals = ArrayVec::new();
        let mut hull = (f32::INFINITY, f32::NEG_INFINITY);
        for m in media {
            let iv = m.intervals(o, d, t_end);
            if let (Some(first), Some(last)) = (iv.as_slice().first(), iv.as_slice().last()) {
                hull = (hull.0.min(first.t0), hull.1.max(last.t1));
            }
            intervals.push(iv);
        }
        (hull.0 < hull.1).then_some(Self { o, d, intervals, hull })
    }

    /// The ray's intervals in each medium (indexed as the scene's media), for tracking
    /// along the same ray without computing them again.
    #[inline]
    pub fn intervals(&self) -> &[Intervals] {
        &self.intervals
    }

    /// `[t_lo, t_hi)`: where along the ray any medium is (t_hi may be ∞).
    #[inline]
    pub fn hull(&self) -> (f32, f32) {
        self.hull
    }

    /// Transmittance `exp(−∫₀ᵗ σ_t)` per wavelength (closed form).
    #[inline]
    pub fn transmittance(&self, pm: &PathMedia<'_>, t: f32) -> SampledSpectrum {
        let media = pm.set().media();
        let mut tau = SampledSpectrum::ZERO;
        for i in 0..self.intervals.len() {
            let mut depth = 0.0f32;
            for it in self.intervals[i].as_slice() {
                if it.t0 >= t {
                    break;
                }
                depth +=
                    media[i].density_integral(self.o, self.d, it.t0, it.t1.min(t)).unwrap_or(0.0);
            }
            if depth > 0.0 {
                tau += pm.coefficients(i).sigma_t() * depth;
            }
        }
        (-tau).exp().map(|v| if v.is_finite() { v } else { 0.0 })
    }

    /// Properties of the media at ray parameter `t` (point `o + t·d`).
    #[inline]
    pub fn point(&self, pm: &PathMedia<'_>, t: f32) -> MediumPoint {
        let media = pm.set().media();
        let p = self.o + self.d * t;
        let mut mp = MediumPoint::EMPTY;
        for i in 0..self.intervals.len() {
            if !self.intervals[i].as_slice().iter().any(|it| it.t0 <= t && t < it.t1) {
                continue;
            }
            let rho = media[i].density_at(p);
            if !(rho > 0.0) {
                continue;
            }
            let c = pm.coefficients(i);
            mp.add(c.sigma_a * rho, c.sigma_s * rho, media[i].phase);
        }
        mp
    }
}
