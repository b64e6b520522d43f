//! Runtime participating media: where each medium is (bounds → intervals along a ray),
//! how dense it is (constant, exponential height, voxel grid), and the majorant segments
//! the trackers walk.
//!
//! Several media may overlap; their extinctions add (seed paper eq. 15). Along a ray
//! segment, each medium contributes piecewise-constant *majorant segments*; the combined
//! majorant is their sum (PBR 4e §11.4 "Media" and §14.2 for the tracking that uses it).
//!
//! Conventions: rays have unit direction, `t` in metres. Box bounds map the unit box
//! [−0.5, 0.5]³ to the world; grids cover that box ([0, 1]³ in grid-local coordinates).

use std::sync::Arc;

use glam::{Affine3A, Vec3, Vec3A};

use super::coefficients::CoefficientSpectrum;
use super::grid::DensityGrid;
use super::height::HeightFog;
use super::majorant::{DdaIterator, MajorantGrid};
use super::phase::PhaseFunction;
use crate::accel::SceneGeometry;
use crate::geometry::{Ray, spawn_ray};
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Most intervals one medium may occupy along one ray (a closed mesh crossed repeatedly).
pub const MAX_INTERVALS: usize = 8;

/// Most boundary crossings followed when classifying a ray against a mesh boundary.
const MAX_CROSSINGS: usize = 2 * MAX_INTERVALS + 2;

/// Height-fog majorant pieces span at most this height (in scale heights): within a piece
/// the density varies by at most a factor e^{ln 2} = 2, so at most half the tentative
/// collisions are null.
const HEIGHT_PIECE_SCALE_HEIGHTS: f32 = std::f32::consts::LN_2;

/// Upward height-fog segments stop once the optical depth left to infinity is below this;
/// the transmittance error this causes is below the same number (relative).
pub const HEIGHT_TAIL_OPTICAL_DEPTH: f32 = 1e-6;

/// Where a medium is.
#[derive(Clone, Debug)]
pub enum MediumBounds {
    /// Everywhere.
    Infinite,
    /// Inside the unit box [−0.5, 0.5]³ under `local_to_world`.
    Box {
        /// World → unit-box space.
        world_to_local: Affine3A,
    },
    /// Inside a closed triangle mesh (world space, with its own BVH).
    Mesh(Arc<SceneGeometry>),
}

/// How dense a medium is (multiplies its coefficients).
#[derive(Clone, Debug)]
pub enum Density {
    /// 1 everywhere inside the bounds.
    Constant,
    /// Exponential in height (world y).
    Height(HeightFog),
    /// A voxel grid over the box bounds, with its majorant grid.
    Grid {
        /// Densities (grid-local [0, 1]³).
        grid: Arc<DensityGrid>,
        /// Coarse maxima for delta/ratio tracking.
        majorants: Arc<MajorantGrid>,
    },
}

/// One participating medium.
#[derive(Clone, Debug)]
pub struct Medium {
    /// Name (for `brume info`).
    pub name: String,
    /// Absorption coefficient at density 1, m⁻¹.
    pub sigma_a: CoefficientSpectrum,
    /// Scattering coefficient at density 1, m⁻¹.
    pub sigma_s: CoefficientSpectrum,
    /// Density field.
    pub density: Density,
    /// Extent.
    pub bounds: MediumBounds,
    /// Phase function.
    pub phase: PhaseFunction,
}

/// A `[t0, t1)` interval of a ray inside a medium.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Interval {
    /// Start, m.
    pub t0: f32,
    /// End, m (may be ∞).
    pub t1: f32,
}

/// The intervals of one ray inside one medium, in increasing order (fixed capacity).
#[derive(Clone, Copy, Debug, Default)]
pub struct Intervals {
    n: usize,
    iv: [Interval; MAX_INTERVALS],
}

impl Intervals {
    fn push(&mut self, t0: f32, t1: f32) {
        if t1 > t0 && self.n < MAX_INTERVALS {
            self.iv[self.n] = Interval { t0, t1 };
            self.n += 1;
        }
    }
    /// The intervals.
    pub fn as_slice(&self) -> &[Interval] {
        &self.iv[..self.n]
    }
}

/// Slab test of the ray against [−0.5, 0.5]³ in local space: the overlap with [t0, t1).
#[inline]
fn box_overlap(o: Vec3A, d: Vec3A, t0: f32, t1: f32) -> Option<(f32, f32)> {
    let inv = Vec3A::ONE / d;
    let a = (Vec3A::splat(-0.5) - o) * inv;
    let b = (Vec3A::splat(0.5) - o) * inv;
    // NaN (0·∞ for a ray in a face plane) is dropped by max/min: a parallel ray inside the
    // slab keeps the other axes' limits.
    let lo = a.min(b);
    let hi = a.max(b);
    let near = lo.x.max(lo.y).max(lo.z).max(t0);
    let far = hi.x.min(hi.y).min(hi.z).min(t1);
    (near < far).then_some((near, far))
}

impl Medium {
    /// The parts of `[0, t_end)` of the ray (unit direction) inside this medium.
    pub fn intervals(&self, o: Vec3, d: Vec3, t_end: f32) -> Intervals {
        let mut out = Intervals::default();
        match &self.bounds {
            MediumBounds::Infinite => out.push(0.0, t_end),
            MediumBounds::Box { world_to_local } => {
                let ol = world_to_local.transform_point3a(o.into());
                let dl = world_to_local.transform_vector3a(d.into());
                if let Some((a, b)) = box_overlap(ol, dl, 0.0, t_end) {
                    out.push(a, b);
                }
            }
            MediumBounds::Mesh(mesh) => {
                // Collect every crossing along the whole ray; the parity of the count
                // beyond t tells whether t is inside (closed, consistently wound or not).
                let mut crossings = [0.0f32; MAX_CROSSINGS];
                let mut n = 0;
                let mut ray = Ray::new(o, d);
                let mut t_base = 0.0f32;
                while n < MAX_CROSSINGS {
                    let Some(hit) = mesh.intersect(&ray) else { break };
                    let t = t_base + hit.t;
                    crossings[n] = t;
                    n += 1;
                    let sg = mesh.surface(&hit);
                    ray = spawn_ray(sg.p, sg.p_error, sg.ng, d);
                    t_base = t + (ray.o - sg.p).dot(d);
                }
                let mut inside = n % 2 == 1;
                let mut start = 0.0f32;
                for &t in &crossings[..n] {
                    if t >= t_end {
                        break;
                    }
                    if inside {
                        out.push(start, t);
                    }
                    inside = !inside;
                    start = t;
                }
                if inside {
                    out.push(start, t_end);
                }
            }
        }
        out
    }

    /// Density at world point `p` (assumed inside the bounds).
    #[inline]
    pub fn density_at(&self, p: Vec3) -> f32 {
        match &self.density {
            Density::Constant => 1.0,
            Density::Height(h) => h.density(p),
            Density::Grid { grid, .. } => match &self.bounds {
                MediumBounds::Box { world_to_local } => {
                    let l = world_to_local.transform_point3(p) + Vec3::splat(0.5);
                    grid.density(l)
                }
                _ => 0.0,
            },
        }
    }

    /// Kind, for `brume info`.
    pub fn kind_name(&self) -> &'static str {
        match self.density {
            Density::Constant => "homogeneous",
            Density::Height(_) => "exponential height fog",
            Density::Grid { .. } => "voxel grid",
        }
    }

    /// True for media whose optical depth has a closed form (no tracking needed for
    /// transmittance).
    pub fn is_analytic(&self) -> bool {
        matches!(self.density, Density::Constant | Density::Height(_))
    }

    /// Estimator used for its transmittance, for `brume info`.
    pub fn estimator(&self) -> &'static str {
        match self.density {
            Density::Constant => {
                "closed-form transmittance; free flight sampled exactly (majorant = σ_t)"
            }
            Density::Height(_) => {
                "closed-form transmittance; delta tracking over ln 2-scale-height majorant pieces"
            }
            Density::Grid { .. } => {
                "ratio tracking (transmittance) and delta tracking (free flight) over a 3D-DDA majorant grid"
            }
        }
    }

    /// ∫ density dt over `[t0, t1)` of the ray for analytic media (`None` for grids).
    #[inline]
    pub fn density_integral(&self, o: Vec3, d: Vec3, t0: f32, t1: f32) -> Option<f32> {
        match &self.density {
            Density::Constant => Some(t1 - t0),
            Density::Height(h) => Some(h.optical_depth(o, d, t0, t1)),
            Density::Grid { .. } => None,
        }
    }
}

/// A source of majorant segments `(t0, t1, max density)` for one medium along one ray.
#[derive(Clone, Copy, Debug)]
pub enum SegmentSource<'a> {
    /// No (more) segments.
    Empty,
    /// One constant segment per interval.
    Constant {
        /// Intervals left.
        intervals: Intervals,
        /// Next interval index.
        next: usize,
    },
    /// Height fog, cut into pieces of bounded density ratio.
    Height {
        /// The profile.
        fog: HeightFog,
        /// Ray origin.
        o: Vec3,
        /// Ray direction.
        d: Vec3,
        /// Intervals.
        intervals: Intervals,
        /// Current interval.
        next: usize,
        /// Start of the next piece inside the current interval.
        t: f32,
        /// Max of σ_t over wavelengths at density 1, for the tail cut-off.
        sigma_t_max: f32,
    },
    /// A voxel grid walked by 3D DDA.
    Grid {
        /// DDA state over the current interval (grid-local ray).
        dda: DdaIterator<'a>,
    },
}

impl SegmentSource<'_> {
    /// Next segment, in increasing t.
    #[inline]
    pub fn next_segment(&mut self) -> Option<(f32, f32, f32)> {
        match self {
            SegmentSource::Empty => None,
            SegmentSource::Constant { intervals, next } => {
                let iv = *intervals.as_slice().get(*next)?;
                *next += 1;
                Some((iv.t0, iv.t1, 1.0))
            }
            SegmentSource::Height { fog, o, d, intervals, next, t, sigma_t_max } => loop {
                let iv = *intervals.as_slice().get(*next)?;
                let t0 = t.max(iv.t0);
                if t0 >= iv.t1 {
                    *next += 1;
                    continue;
                }
                let dy = d.y.abs();
                let mut t1 = if dy > 0.0 {
                    t0 + HEIGHT_PIECE_SCALE_HEIGHTS * fog.scale_height_m / dy
                } else {
                    f32::INFINITY
                };
                if !(t1 > t0) {
                    t1 = iv.t1;
                }
                let t1 = t1.min(iv.t1);
                // Upward tail: stop when what is left to infinity is negligible.
                if d.y > 0.0 && iv.t1.is_infinite() {
                    let rest = fog.density(*o + *d * t0) * fog.scale_height_m / d.y * *sigma_t_max;
                    if rest < HEIGHT_TAIL_OPTICAL_DEPTH {
                        *next = usize::MAX;
                        return None;
                    }
                }
                let dmax = fog.max_density(*o, *d, t0, t1);
                *t = t1;
                if t1 >= iv.t1 {
                    *next += 1;
                }
                return Some((t0, t1, dmax));
            },
            SegmentSource::Grid { dda } => {
                let s = dda.next()?;
                Some((s.t_min, s.t_max, s.max_density))
            }
        }
    }
}

impl Medium {
    /// Majorant segments of this medium along the ray over `[0, t_end)`.
    pub fn segments(&self, o: Vec3, d: Vec3, t_end: f32, sigma_t_max: f32) -> SegmentSource<'_> {
        self.segments_in(self.intervals(o, d, t_end), o, d, sigma_t_max)
    }

    /// Majorant segments over the ray's `intervals` in this medium (as
    /// [`Medium::intervals`] returns them for the same ray).
    pub fn segments_in(
        &self,
        intervals: Intervals,
        o: Vec3,
        d: Vec3,
        sigma_t_max: f32,
    ) -> SegmentSource<'_> {
        if intervals.n == 0 {
            return SegmentSource::Empty;
        }
        match &self.density {
            Density::Constant => SegmentSource::Constant { intervals, next: 0 },
            Density::Height(fog) => {
                SegmentSource::Height { fog: *fog, o, d, intervals, next: 0, t: 0.0, sigma_t_max }
            }
            Density::Grid { majorants, .. } => match &self.bounds {
                MediumBounds::Box { world_to_local } => {
                    let ol = world_to_local.transform_point3(o) + Vec3::splat(0.5);
                    let dl = world_to_local.transform_vector3(d);
                    let iv = intervals.as_slice()[0];
                    SegmentSource::Grid { dda: majorants.segments(ol, dl, iv.t0, iv.t1) }
                }
                _ => SegmentSource::Empty,
            },
        }
    }
}

/// Coefficients of one medium at the path's wavelengths (density 1).
#[derive(Clone, Copy, Debug, Default)]
pub struct SampledCoefficients {
    /// σ_a, m⁻¹.
    pub sigma_a: SampledSpectrum,
    /// σ_s, m⁻¹.
    pub sigma_s: SampledSpectrum,
}

impl SampledCoefficients {
    /// σ_t = σ_a + σ_s.
    #[inline]
    pub fn sigma_t(&self) -> SampledSpectrum {
        self.sigma_a + self.sigma_s
    }
}

impl Medium {
    /// Sample the coefficients at the path's wavelengths.
    #[inline]
    pub fn sample_coefficients(&self, lambda: &SampledWavelengths) -> SampledCoefficients {
        SampledCoefficients {
            sigma_a: self.sigma_a.sample(lambda),
            sigma_s: self.sigma_s.sample(lambda),
        }
    }
}
