//! Null-scattering tracking through all media of a scene: free-flight sampling against the
//! combined piecewise-constant majorant (delta tracking, PBR 4e §14.2.2 `SampleT_maj`) and
//! transmittance for shadow rays (closed form for homogeneous and height media, ratio
//! tracking for grids; Novák et al. 2014).
//!
//! Spectral: distances are sampled with the hero wavelength's majorant; the callers carry
//! the null-scattering path pdfs (`r_u`, `r_l` of Miller, Georgiev & Jarosz 2019, as in
//! pbrt-v4's VolPathIntegrator) so chromatic media starve no wavelength.

use arrayvec::ArrayVec;
use glam::Vec3;

use super::medium::{Intervals, Medium, SampledCoefficients, SegmentSource};
use super::phase::PhaseFunction;
use crate::sampling::Pcg32;
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Most media a scene may hold (fixed-size per-path state; more is an error at Build).
/// 16 covers the Khronos AttenuationTest (16 glass interiors, one KHR_materials_volume
/// medium each); every ray visits every medium, so the cost grows with the count.
pub const MAX_MEDIA: usize = 16;

/// Hard cap on tentative collisions per tracked segment (dense-medium hazard, references
/// §7 item 4). Reaching it ends the walk as if absorbed and is counted by the caller.
pub const MAX_TRACKING_STEPS: u32 = 1 << 16;

/// All media of the scene.
#[derive(Debug, Default)]
pub struct MediaSet {
    media: Vec<Medium>,
}

/// Per-path (fixed wavelengths) view of the media: coefficients sampled once. The
/// per-path and per-ray arrays hold as many entries as the scene has media (fixed
/// capacity, nothing allocated, nothing zero-filled beyond them).
#[derive(Clone, Debug)]
pub struct PathMedia<'a> {
    set: &'a MediaSet,
    coeffs: ArrayVec<SampledCoefficients, MAX_MEDIA>,
}

/// Medium properties at a tentative collision, summed over the media present.
#[derive(Clone, Debug)]
pub struct MediumPoint {
    /// Total absorption, m⁻¹.
    pub sigma_a: SampledSpectrum,
    /// Total scattering, m⁻¹.
    pub sigma_s: SampledSpectrum,
    /// Per present medium: its σ_s (m⁻¹, all wavelengths) and phase function.
    parts: ArrayVec<(SampledSpectrum, PhaseFunction), MAX_MEDIA>,
}

impl MediumPoint {
    /// No medium: all coefficients zero.
    pub const EMPTY: Self = Self {
        sigma_a: SampledSpectrum::ZERO,
        sigma_s: SampledSpectrum::ZERO,
        parts: ArrayVec::new_const(),
    };

    /// Add one medium's coefficients (already multiplied by its density).
    #[inline]
    pub(crate) fn add(
        &mut self,
        sigma_a: SampledSpectrum,
        sigma_s: SampledSpectrum,
        phase: PhaseFunction,
    ) {
        self.sigma_a += sigma_a;
        self.sigma_s += sigma_s;
        // At most MAX_MEDIA media exist, so this never drops one.
        let _ = self.parts.try_push((sigma_s, phase));
    }

    /// The scattering media present: each one's σ_s (m⁻¹) and phase function.
    #[inline]
    pub fn scatterers(&self) -> &[(SampledSpectrum, PhaseFunction)] {
        &self.parts
    }

    /// Choose which medium scatters, by each medium's share of σ_s at the hero wavelength
    /// (one uniform number): its phase function and its σ_s spectrum. Seed eq. 15 adds the
    /// media's σ_s; the path throughput of a scattering event must then use the *chosen*
    /// medium's σ_s over the pick probability, not the total — otherwise overlapping media
    /// whose shares differ by wavelength (Rayleigh air in Mie haze) get a wrong hue.
    #[inline]
    pub fn choose_scatterer(&self, u: f32) -> (PhaseFunction, SampledSpectrum) {
        let parts = self.scatterers();
        let total: f32 = parts.iter().map(|p| p.0[0]).sum();
        let mut x = u * total;
        for &(s, ph) in parts {
            if x < s[0] {
                return (ph, s);
            }
            x -= s[0];
        }
        // Rounding left x ≥ the last share: take the last medium with a non-zero share.
        parts
            .iter()
            .rev()
            .find(|p| p.0[0] > 0.0)
            .map_or((PhaseFunction::Isotropic, SampledSpectrum::ZERO), |p| (p.1, p.0))
    }
}

/// Result of a free-flight walk.
#[derive(Clone, Copy, Debug)]
pub struct TrackEnd {
    /// Majorant transmittance from the last collision to where the walk ended.
    pub t_maj: SampledSpectrum,
    /// True when the step cap was reached.
    pub capped: bool,
}

/// Shadow-ray transmittance and the factors it multiplies into `r_u`, `r_l`.
#[derive(Clone, Copy, Debug)]
pub struct Transmittance {
    /// Transmittance estimate per wavelength.
    pub tr: SampledSpectrum,
    /// Factor for the unidirectional path pdf ratio.
    pub r_u: SampledSpectrum,
    /// Factor for the light path pdf ratio.
    pub r_l: SampledSpectrum,
}

impl MediaSet {
    /// Wrap a list of media (at most [`MAX_MEDIA`]; extra ones are dropped — Build refuses
    /// such scenes before this).
    pub fn new(mut media: Vec<Medium>) -> Self {
        media.truncate(MAX_MEDIA);
        Self { media }
    }

    /// The media.
    pub fn media(&self) -> &[Medium] {
        &self.media
    }

    /// True when there is no medium.
    pub fn is_empty(&self) -> bool {
        self.media.is_empty()
    }

    /// True when any medium is a voxel grid.
    pub fn has_grid(&self) -> bool {
        self.media.iter().any(|m| !m.is_analytic())
    }

    /// True when some coefficient depends on wavelength.
    pub fn is_chromatic(&self) -> bool {
        self.media.iter().any(|m| !m.sigma_a.is_constant() || !m.sigma_s.is_constant())
    }

    /// Sample every medium's coefficients at the path's wavelengths.
    pub fn for_path(&self, lambda: &SampledWavelengths) -> PathMedia<'_> {
        let coeffs = self.media.iter().map(|m| m.sample_coefficients(lambda)).collect();
        PathMedia { set: self, coeffs }
    }
}

/// What delta tracking calls at every tentative collision:
/// `(p, point, σ_maj, T_maj since the last collision, rng) -> go on?`.
pub trait OnCollision:
    FnMut(Vec3, &MediumPoint, SampledSpectrum, SampledSpectrum, &mut Pcg32) -> bool
{
}

impl<F> OnCollision for F where
    F: FnMut(Vec3, &MediumPoint, SampledSpectrum, SampledSpectrum, &mut Pcg32) -> bool
{
}

/// Combined-majorant cursor over all media along one ray, for scenes of at most `N` media.
///
/// `N` is a capacity, chosen per scene by [`PathMedia::sample_t_maj`]: the cursor lives on
/// the stack of every tracked segment, and at the scene limit ([`MAX_MEDIA`]) its sources
/// take ~3 KB, which moving costs ~5 % of a fog render's instructions. Scenes of one or
/// two media (most) use `N = 2`.
struct Cursor<'a, const N: usize> {
    sources: ArrayVec<SegmentSource<'a>, N>,
    /// Current segment (t0, t1, dmax) of each medium; t0 = ∞ when exhausted.
    cur: ArrayVec<(f32, f32, f32), N>,
}

/// Capacity of the cursor for scenes of few media (see [`Cursor`]).
const FEW_MEDIA: usize = 2;

const DONE: (f32, f32, f32) = (f32::INFINITY, f32::INFINITY, 0.0);

impl<'a, const N: usize> Cursor<'a, N> {
    /// The cursor along `o + t d` over `[0, t_end)`; `intervals`, when given, are the
    /// ray's intervals in each medium, already computed for the same ray (a
    /// [`super::RaySegment`]), so mesh-bounded media cast no parity rays again.
    fn new(
        pm: &PathMedia<'a>,
        o: Vec3,
        d: Vec3,
        t_end: f32,
        grids_only: bool,
        intervals: Option<&[Intervals]>,
    ) -> Self {
        let mut sources = ArrayVec::new();
        let mut cur = ArrayVec::new();
        for (i, m) in pm.set.media.iter().enumerate() {
            let mut source = SegmentSource::Empty;
            if !(grids_only && m.is_analytic()) {
                let st = pm.coeffs[i].sigma_t().max_component();
                source = match intervals.and_then(|iv| iv.get(i)) {
                    Some(iv) => m.segments_in(*iv, o, d, st),
                    None => m.segments(o, d, t_end, st),
                };
            }
            cur.push(source.next_segment().unwrap_or(DONE));
            sources.push(source);
        }
        Self { sources, cur }
    }

    /// Majorant on [t, next breakpoint) and that breakpoint.
    #[inline]
    fn piece(&mut self, pm: &PathMedia<'_>, t: f32) -> (SampledSpectrum, f32) {
        let mut sigma = SampledSpectrum::ZERO;
        let mut next = f32::INFINITY;
        for i in 0..self.cur.len() {
            while self.cur[i].1 <= t {
                self.cur[i] = self.sources[i].next_segment().unwrap_or(DONE);
            }
            let (t0, t1, dmax) = self.cur[i];
            if t0 <= t {
                sigma += pm.coeffs[i].sigma_t() * dmax;
                next = next.min(t1);
            } else {
                next = next.min(t0);
            }
        }
        (sigma, next)
    }
}

impl<'a> PathMedia<'a> {
    /// The media this view samples.
    #[inline]
    pub fn set(&self) -> &'a MediaSet {
        self.set
    }

    /// Medium `i`'s coefficients at the path's wavelengths (density 1).
    #[inline]
    pub fn coefficients(&self, i: usize) -> &SampledCoefficients {
        &self.coeffs[i]
    }

    /// Properties at world point `p` (tentative collision at ray parameter `t`).
    #[inline]
    fn point<const N: usize>(&self, cursor: &Cursor<'_, N>, p: Vec3, t: f32) -> MediumPoint {
        let mut mp = MediumPoint::EMPTY;
        for i in 0..cursor.cur.len() {
            let (t0, t1, _) = cursor.cur[i];
            if !(t0 <= t && t < t1) {
                continue;
            }
            let m = &self.set.media[i];
            let rho = m.density_at(p);
            if !(rho > 0.0) {
                continue;
            }
            let c = &self.coeffs[i];
            mp.add(c.sigma_a * rho, c.sigma_s * rho, m.phase);
        }
        mp
    }

    /// Delta tracking along the ray `o + t d` (unit d) over `[0, t_end)`: calls
    /// `on_collision(p, point, σ_maj, T_maj)` at every tentative collision, which returns
    /// whether to go on. Returns the majorant transmittance from the last collision to the
    /// end (all ones when the callback stopped the walk). `intervals`: the ray's
    /// intervals per medium when the caller already has them (see `Cursor::new`).
    #[allow(clippy::too_many_arguments)]
    pub fn sample_t_maj(
        &self,
        o: Vec3,
        d: Vec3,
        t_end: f32,
        intervals: Option<&[Intervals]>,
        rng: &mut Pcg32,
        on_collision: impl OnCollision,
    ) -> TrackEnd {
        if self.set.media.len() <= FEW_MEDIA {
            self.track::<FEW_MEDIA>(o, d, t_end, intervals, rng, on_collision)
        } else {
            self.track::<MAX_MEDIA>(o, d, t_end, intervals, rng, on_collision)
        }
    }

    /// [`PathMedia::sample_t_maj`] with a cursor of capacity `N` (≥ the scene's media).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn track<const N: usize>(
        &self,
        o: Vec3,
        d: Vec3,
        t_end: f32,
        intervals: Option<&[Intervals]>,
        rng: &mut Pcg32,
        mut on_collision: impl OnCollision,
    ) -> TrackEnd {
        let mut cursor = Cursor::<N>::new(self, o, d, t_end, false, intervals);
        let mut t_maj = SampledSpectrum::ONE;
        let mut t = 0.0f32;
        let mut steps = 0u32;
        loop {
            if t >= t_end {
                return TrackEnd { t_maj, capped: false };
            }
            let (sigma_maj, next) = cursor.piece(self, t);
            let seg_end = next.min(t_end);
            if sigma_maj[0] <= 0.0 {
                if seg_end.is_infinite() {
                    // No medium left ahead (σ_maj = 0 to infinity): avoid 0·∞.
                    return TrackEnd { t_maj, capped: false };
                }
                t_maj *= (-(sigma_maj * (seg_end - t))).exp();
                t = seg_end;
                continue;
            }
            let u = rng.next_f32();
            let ts = t - (1.0 - u).ln() / sigma_maj[0];
            if ts >= seg_end {
                if seg_end.is_infinite() {
                    // Cannot happen for finite σ_maj (ts finite); guard regardless.
                    return TrackEnd { t_maj: SampledSpectrum::ZERO, capped: false };
                }
                t_maj *= (-(sigma_maj * (seg_end - t))).exp();
                t = seg_end;
                continue;
            }
            t_maj *= (-(sigma_maj * (ts - t))).exp();
            let p = o + d * ts;
            let mp = self.point(&cursor, p, ts);
            if !on_collision(p, &mp, sigma_maj, t_maj, rng) {
                return TrackEnd { t_maj: SampledSpectrum::ONE, capped: false };
            }
            t_maj = SampledSpectrum::ONE;
            t = ts;
            steps += 1;
            if steps >= MAX_TRACKING_STEPS {
                return TrackEnd { t_maj: SampledSpectrum::ZERO, capped: true };
            }
        }
    }

    /// Transmittance along `o + t d` (unit d) over `[0, t_end)`: closed form for
    /// homogeneous and height media, ratio tracking for grids.
    pub fn transmittance(&self, o: Vec3, d: Vec3, t_end: f32, rng: &mut Pcg32) -> Transmittance {
        let mut tau = SampledSpectrum::ZERO;
        let mut any_grid = false;
        for (i, m) in self.set.media.iter().enumerate() {
            if !m.is_analytic() {
                any_grid = true;
                continue;
            }
            let iv = m.intervals(o, d, t_end);
            let mut depth = 0.0f32;
            for it in iv.as_slice() {
                depth += m.density_integral(o, d, it.t0, it.t1).unwrap_or(0.0);
            }
            if depth > 0.0 {
                tau += self.coeffs[i].sigma_t() * depth;
            }
        }
        let mut tr = (-tau).exp().map(|v| if v.is_finite() { v } else { 0.0 });
        let mut r_u = SampledSpectrum::ONE;
        let mut r_l = SampledSpectrum::ONE;
        if any_grid && !tr.is_black() {
            // Ratio tracking over the grid media only (their majorants).
            let mut cursor = Cursor::<MAX_MEDIA>::new(self, o, d, t_end, true, None);
            let mut t = 0.0f32;
            let mut steps = 0u32;
            loop {
                if t >= t_end {
                    break;
                }
                let (sigma_maj, next) = cursor.piece(self, t);
                let seg_end = next.min(t_end);
                if sigma_maj[0] <= 0.0 {
                    if seg_end.is_infinite() {
                        break;
                    }
                    let tm = (-(sigma_maj * (seg_end - t))).exp();
                    tr *= tm;
                    t = seg_end;
                    continue;
                }
                let u = rng.next_f32();
                let ts = t - (1.0 - u).ln() / sigma_maj[0];
                let (dt, end) = if ts >= seg_end { (seg_end - t, true) } else { (ts - t, false) };
                let tm = (-(sigma_maj * dt)).exp();
                if end {
                    // Segment boundary: deterministic factor T_maj / T_maj[0] (pbrt-v4).
                    let norm = tm[0];
                    if norm > 0.0 {
                        tr *= tm / norm;
                        r_u *= tm / norm;
                        r_l *= tm / norm;
                    }
                    if seg_end.is_infinite() {
                        break;
                    }
                    t = seg_end;
                    continue;
                }
                let p = o + d * ts;
                let mp = self.point(&cursor, p, ts);
                let sigma_n = (sigma_maj - mp.sigma_a - mp.sigma_s).map(|v| v.max(0.0));
                let pdf = tm[0] * sigma_maj[0];
                tr *= tm * sigma_n / pdf;
                r_l *= tm * sigma_maj / pdf;
                r_u *= tm * sigma_n / pdf;
                t = ts;
                steps += 1;
                // Russian roulette once the estimate is small (PBR 4e §14.2.3).
                let est = tr / (r_l + r_u).average().max(1e-30);
                if est.max_component() < 0.05 {
                    let q = 0.75;
                    if rng.next_f32() < q {
                        tr = SampledSpectrum::ZERO;
                    } else {
                        tr /= 1.0 - q;
                    }
                }
                if tr.is_black() || steps >= MAX_TRACKING_STEPS {
                    tr = SampledSpectrum::ZERO;
                    break;
                }
            }
        }
        Transmittance { tr, r_u, r_l }
    }
}
