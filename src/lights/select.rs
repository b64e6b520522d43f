//! Choosing which light a next-event estimate samples.
//!
//! Three strategies ([`LightSampler`]):
//! - `bvh` (the default): bounded lights through a [`LightBvh`] that knows where the
//!   shading point is and which way it faces (Conty Estevez & Kulla 2018; PBR 4e §12.6.3),
//!   infinite lights (directional, sun, sky, background) by their irradiance there;
//! - `power`: in proportion to each light's power, wherever the shading point is (PBR 4e
//!   §12.6.2), the sampler brume used before the BVH;
//! - `uniform`: every light equally.
//!
//! Every strategy has a `pmf(context, light)` that returns exactly the probability its
//! `select` used, so MIS weights of emitters found by BSDF sampling stay exact.

use glam::Vec3;

use super::bounds::LightBounds;
use super::bvh::{LightBvh, RootImportance};
use crate::sampling::Distribution1D;
pub use crate::scene::LightSampler;

/// Where a light is being chosen for: a surface point (position, normal) or a medium
/// point (position only).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightContext {
    /// Position, m.
    pub p: Vec3,
    /// Unit normal on the side light can arrive from (`Vec3::ZERO` in a medium).
    pub n: Vec3,
    /// Light is received from both sides of `n` (transmissive surfaces, media).
    pub two_sided: bool,
    /// Share of the choices the light BVH leaves to the power sampler, in [0, 1]: a
    /// defensive mixture (Hesterberg 1995) for points whose scattering lobe makes the
    /// irradiance a poor guide (see [`defensive_share`]).
    pub defensive: f32,
    /// A glossy lobe (see [`GlossyLobe`]); `None` for diffuse surfaces and media.
    pub lobe: Option<GlossyLobe>,
    /// A medium point's forward-scattering lobe (see [`PhaseLobe`]); `None` on surfaces
    /// and for isotropic or symmetric phase functions.
    pub phase: Option<PhaseLobe>,
}

/// The lobe of a medium point's phase function, as light selection weighs it: each light
/// by `4π·HG(g, cos θ)` towards its best direction, θ from `axis` (a Henyey–Greenstein
/// lobe of the phase function's mean cosine). In forward-scattering haze (g = 0.7) a sun
/// ahead of the ray is worth ~20× its irradiance share and one behind it ~0.1×;
/// weighing by irradiance alone left the forward-scattered sun under-sampled. A heuristic
/// like [`GlossyLobe`]: it steers the choice only, every pmf stays exact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseLobe {
    /// Unit direction of the peak (the ray direction for g > 0).
    pub axis: Vec3,
    /// |mean cosine|, in (0, [`MAX_PHASE_G`]].
    pub g: f32,
}

/// Largest asymmetry the selection heuristic uses (its peak factor is then
/// (1 + g)/(1 − g)² = 780): sharper lobes would let one light take every choice.
pub const MAX_PHASE_G: f32 = 0.95;

impl PhaseLobe {
    /// The lobe for a vertex whose incoming ray travels along `d` (unit), with phase
    /// mean cosine `g`; `None` when |g| is negligible.
    #[inline]
    pub fn new(d: Vec3, g: f32) -> Option<Self> {
        if !(g.abs() > 0.05) {
            return None;
        }
        let axis = if g > 0.0 { d } else { -d };
        Some(Self { axis, g: g.abs().min(MAX_PHASE_G) })
    }

    /// `4π·HG(g, c)` for cosine `c` with the axis.
    #[inline]
    fn factor(&self, c: f32) -> f32 {
        let g = self.g;
        let denom = (1.0 + g * g - 2.0 * g * c.clamp(-1.0, 1.0)).max(1e-6);
        (1.0 - g * g) / (denom * denom.sqrt())
    }
}

/// A glossy reflection lobe as a spherical Gaussian `exp(λ (cos θ − 1))` about the mirror
/// direction, mixed with a diffuse part: light selection weighs each light's irradiance
/// by `(1 − w) + w (λ/2) exp(λ (cos θ − 1))`, the lobe's value relative to a Lambertian
/// one (λ/2 normalises the Gaussian's solid-angle integral to the cosine lobe's π for
/// large λ). A heuristic: it only steers which light is sampled, and is exact in no
/// estimate (Wang et al. 2009 approximate microfacet lobes by spherical Gaussians the
/// same way).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlossyLobe {
    /// Mirror direction of the view about the shading normal (unit, world space).
    pub axis: Vec3,
    /// Sharpness λ > 0 (larger: narrower).
    pub sharpness: f32,
    /// Share w of the glossy part, in [0, 1].
    pub weight: f32,
}

impl GlossyLobe {
    /// The factor for a light whose best direction has cosine `c` with the axis.
    #[inline]
    fn factor(&self, c: f32) -> f32 {
        (1.0 - self.weight)
            + self.weight * (0.5 * self.sharpness) * exp_non_positive(self.sharpness * (c - 1.0))
    }
}

/// `e^x` for `x ≤ 0` to ~2·10⁻⁴ relative, positive and monotone, in a dozen instructions
/// (`exp` costs several times that, and light selection evaluates it for every light at
/// every glossy vertex): `2^(x·log₂e)` split into an integer power of two, set in the
/// exponent bits, and a cubic for `2^f`, `f ∈ [0, 1)` (a minimax-style fit through
/// f = 0 and 1 exactly). It only weighs lights for selection, where every pmf stays exact
/// whatever the weight; 0 below `x = −87` (and for NaN).
#[inline]
fn exp_non_positive(x: f32) -> f32 {
    if !(x > -87.0) {
        return 0.0;
    }
    let y = x.min(0.0) * std::f32::consts::LOG2_E;
    let n = y.floor();
    let f = y - n;
    // 2^f ≈ 1 + f (0.6951786 + f (0.2261105 + 0.0787109 f)); exact at f = 0 and f = 1.
    let p = 1.0 + f * (0.695_178_6 + f * (0.226_110_5 + 0.078_710_9 * f));
    p * f32::from_bits(((n as i32 + 127) as u32) << 23)
}

/// Defensive share of the power sampler at a point of glossiness `g` ∈ [0, 1]
/// ([`crate::bsdf::Bsdf::glossiness`]; 0 in media and on diffuse surfaces).
///
/// The light BVH weighs lights by the irradiance they could bring, which is what a
/// diffuse surface reflects. A glossy lobe reflects the lights *in its direction*, which
/// may be far and dim in irradiance: the BVH gives them little probability and their
/// highlights turn into fireflies. Mixing in the power sampler bounds that: no light gets
/// less than `share × its power share`. Measured on `lanterns.glb` (wet paving at roughness
/// 0.5, a chrome ball at 0.35): 0.1 on diffuse and up to 0.5 on mirror-like surfaces.
#[inline]
pub fn defensive_share(g: f32) -> f32 {
    0.1 + 0.4 * g.clamp(0.0, 1.0)
}

impl LightContext {
    /// A point in a medium: every direction receives.
    #[inline]
    pub fn medium(p: Vec3) -> Self {
        Self {
            p,
            n: Vec3::ZERO,
            two_sided: true,
            defensive: defensive_share(0.0),
            lobe: None,
            phase: None,
        }
    }

    /// A surface point with geometric normal `ng`, seen from `wo`: an opaque surface
    /// receives only on `wo`'s side of `ng`, a transmissive one on both; `glossiness` as
    /// [`crate::bsdf::Bsdf::glossiness`].
    #[inline]
    pub fn surface(p: Vec3, ng: Vec3, wo: Vec3, transmits: bool, glossiness: f32) -> Self {
        let n = if ng.dot(wo) < 0.0 { -ng } else { ng };
        Self {
            p,
            n,
            two_sided: transmits,
            defensive: defensive_share(glossiness),
            lobe: None,
            phase: None,
        }
    }

    /// With the phase lobe of a medium vertex reached along `d` (unit) whose phase function
    /// has mean cosine `g` (see [`PhaseLobe`]).
    #[inline]
    pub fn with_phase(mut self, d: Vec3, g: f32) -> Self {
        self.phase = PhaseLobe::new(d, g);
        self
    }

    /// With a glossy lobe about the mirror direction of `wo` for shading normal `ns`, of
    /// (sharpness λ, weight w) `lobe` (from [`crate::bsdf::Bsdf::glossy_lobe`]).
    #[inline]
    pub fn with_lobe(mut self, wo: Vec3, ns: Vec3, lobe: Option<(f32, f32)>) -> Self {
        self.lobe = lobe.and_then(|(sharpness, weight)| {
            let axis = (2.0 * wo.dot(ns) * ns - wo).normalize_or_zero();
            (axis != Vec3::ZERO && weight > 0.0 && sharpness > 0.0).then_some(GlossyLobe {
                axis,
                sharpness,
                weight,
            })
        });
        self
    }

    /// Importance of the lights in `b` here: their irradiance bound, weighted by the lobe.
    #[inline]
    pub fn importance(&self, b: &LightBounds) -> f32 {
        if b.is_isotropic_point() {
            return self.point_importance(b);
        }
        let imp = b.importance(self.p, self.n, self.two_sided);
        let imp = match &self.lobe {
            Some(lobe) if imp > 0.0 => imp * lobe.factor(b.max_cos_towards(self.p, lobe.axis)),
            _ => imp,
        };
        match &self.phase {
            Some(ph) if imp > 0.0 => imp * ph.factor(b.max_cos_towards(self.p, ph.axis)),
            _ => imp,
        }
    }
}

impl LightContext {
    /// [`Self::importance`] of an isotropic point light: `I/d²` times the receiver's
    /// cosine and the lobes' factors, all from one unit direction (what the general bound
    /// and [`LightBounds::max_cos_towards`] give for a box of size 0, with one square root
    /// instead of three; a many-lamp scene weighs every lamp at every vertex).
    #[inline]
    fn point_importance(&self, b: &LightBounds) -> f32 {
        if !(b.phi > 0.0) {
            return 0.0;
        }
        let d = b.lo - self.p;
        let len2 = d.length_squared();
        if !(len2 > 0.0) {
            return f32::MAX;
        }
        let wl = d * len2.sqrt().recip();
        let mut imp = b.phi / len2;
        if self.n != Vec3::ZERO {
            let mut cos_i = self.n.dot(wl);
            if self.two_sided {
                cos_i = cos_i.abs();
            }
            if !(cos_i > 0.0) {
                return 0.0;
            }
            imp *= cos_i.min(1.0);
        }
        if let Some(lobe) = &self.lobe {
            imp *= lobe.factor(lobe.axis.dot(wl).clamp(-1.0, 1.0));
        }
        if let Some(ph) = &self.phase {
            imp *= ph.factor(ph.axis.dot(wl));
        }
        imp
    }
}

/// A ray segment `o + t d`, `t ∈ [t0, t1]` (unit `d`), for choosing a light to sample
/// equiangularly along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentContext {
    /// Origin, m.
    pub o: Vec3,
    /// Unit direction.
    pub d: Vec3,
    /// Start, m.
    pub t0: f32,
    /// End, m (may be infinite).
    pub t1: f32,
}

/// An infinite light and what its irradiance importance needs.
#[derive(Clone, Copy, Debug)]
pub(super) struct InfiniteEntry {
    /// Index in the light list.
    pub light: u32,
    /// Irradiance (film luminance) on a surface facing it, W·m⁻² scaled.
    pub e: f32,
    /// Direction towards it, for directional lights and the sun (`None`: from everywhere).
    pub dir: Option<Vec3>,
    /// cos and sin of its angular radius.
    pub cos_r: f32,
    pub sin_r: f32,
}

impl InfiniteEntry {
    /// The largest cosine between `axis` and a direction into the light's cone (1 for a
    /// light from every direction).
    #[inline]
    fn towards(&self, axis: Vec3) -> f32 {
        let Some(dir) = self.dir else { return 1.0 };
        let a = axis.dot(dir).clamp(-1.0, 1.0);
        if a >= self.cos_r {
            1.0
        } else {
            a * self.cos_r + (1.0 - a * a).max(0.0).sqrt() * self.sin_r
        }
    }

    #[inline]
    fn importance(&self, ctx: &LightContext) -> f32 {
        let Some(dir) = self.dir else { return self.e };
        if ctx.n == Vec3::ZERO {
            return match &ctx.phase {
                Some(ph) => self.e * ph.factor(self.towards(ph.axis)),
                None => self.e,
            };
        }
        let mut c = ctx.n.dot(dir);
        if ctx.two_sided {
            c = c.abs();
        }
        let c = c.clamp(-1.0, 1.0);
        let widened = if c >= self.cos_r {
            1.0
        } else {
            c * self.cos_r + (1.0 - c * c).max(0.0).sqrt() * self.sin_r
        };
        if !(widened > 0.0) {
            return 0.0;
        }
        match &ctx.lobe {
            Some(l) => {
                let a = l.axis.dot(dir).clamp(-1.0, 1.0);
                let towards = if a >= self.cos_r {
                    1.0
                } else {
                    a * self.cos_r + (1.0 - a * a).max(0.0).sqrt() * self.sin_r
                };
                self.e * widened * l.factor(towards)
            }
            None => self.e * widened,
        }
    }
}

/// Share of the infinite lights never goes below this (nor the tree's above 1 − it) when
/// both can contribute: the irradiance estimates are heuristics (the tree's is a bound at
/// its root, occlusion is unknown), and a floor keeps either side from starving.
const MIN_SHARE: f32 = 0.05;

/// Largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// The BVH strategy's data.
#[derive(Debug)]
pub(super) struct BvhSelector {
    /// Power distribution over every light, for the defensive mixture.
    pub power: Distribution1D,
    /// Bounded lights, one item per light index (infinite lights are left out).
    pub tree: LightBvh,
    /// The infinite lights.
    pub infinite: Vec<InfiniteEntry>,
    /// Point and spot lights only, for equiangular sampling along ray segments.
    pub segment_tree: LightBvh,
}

/// Infinite lights whose importances are kept for reuse within one selection (more are
/// evaluated again where needed; scenes rarely have more than a sky, a sun and a
/// background).
const CACHED_INFINITE: usize = 4;

/// What the BVH strategy evaluates once per shading point: the infinite lights'
/// importances and share, and the tree's root importance.
struct Evaluated {
    /// Importances of the first [`CACHED_INFINITE`] infinite lights.
    imp: [f32; CACHED_INFINITE],
    /// Sum of every infinite light's importance.
    sum: f32,
    /// Probability of choosing among the infinite lights, in [0, 1].
    share: f32,
    /// The tree's root importance (halved).
    root: RootImportance,
}

impl BvhSelector {
    /// Importance of infinite light `k` at `ctx`, from `ev` when cached there.
    #[inline]
    fn infinite_importance(&self, ev: &Evaluated, ctx: &LightContext, k: usize) -> f32 {
        if k < CACHED_INFINITE { ev.imp[k] } else { self.infinite[k].importance(ctx) }
    }

    #[inline(always)]
    fn evaluate(&self, ctx: &LightContext) -> Evaluated {
        let root = self.tree.root_importance(|b| ctx.importance(b));
        let mut ev = Evaluated { imp: [0.0; CACHED_INFINITE], sum: 0.0, share: 0.0, root };
        if self.infinite.is_empty() {
            return ev;
        }
        let mut sum = 0.0f32;
        for (k, e) in self.infinite.iter().enumerate() {
            let imp = e.importance(ctx);
            if k < CACHED_INFINITE {
                ev.imp[k] = imp;
            }
            sum += imp;
        }
        // `root_importance` is halved (overflow guard at a light's own position).
        let tree = 2.0 * root.sum;
        ev.share = if !(sum > 0.0) {
            0.0
        } else if !(tree > 0.0) {
            1.0
        } else {
            (sum / (sum + tree)).clamp(MIN_SHARE, 1.0 - MIN_SHARE)
        };
        ev.sum = sum;
        ev
    }

    /// Choose by the defensive mixture of power and BVH: (light, mixture pmf).
    #[inline]
    fn select(&self, ctx: &LightContext, u: f32) -> Option<(usize, f32)> {
        let d = ctx.defensive.clamp(0.0, 1.0);
        let ev = self.evaluate(ctx);
        if u < d {
            let (light, p_power, _) = self.power.sample_discrete((u / d).min(ONE_MINUS_EPSILON));
            if !(p_power > 0.0) {
                return None;
            }
            let p = d * p_power + (1.0 - d) * self.pmf_bvh(&ev, ctx, light);
            return Some((light, p));
        }
        let u = ((u - d) / (1.0 - d)).min(ONE_MINUS_EPSILON);
        let (light, p_bvh) = self.select_bvh(&ev, ctx, u)?;
        Some((light, d * self.power.pmf(light) + (1.0 - d) * p_bvh))
    }

    /// Probability that [`BvhSelector::select`] returns `light` (bit-identical to it).
    #[inline]
    fn pmf(&self, ctx: &LightContext, light: usize) -> f32 {
        self.pmf_evaluated(&self.evaluate(ctx), ctx, light)
    }

    #[inline]
    fn pmf_evaluated(&self, ev: &Evaluated, ctx: &LightContext, light: usize) -> f32 {
        let d = ctx.defensive.clamp(0.0, 1.0);
        d * self.power.pmf(light) + (1.0 - d) * self.pmf_bvh(ev, ctx, light)
    }

    #[inline]
    fn select_bvh(&self, ev: &Evaluated, ctx: &LightContext, u: f32) -> Option<(usize, f32)> {
        let (share, sum) = (ev.share, ev.sum);
        if u < share {
            let mut target = u / share * sum;
            let mut last = None;
            for (k, e) in self.infinite.iter().enumerate() {
                let imp = self.infinite_importance(ev, ctx, k);
                if !(imp > 0.0) {
                    continue;
                }
                last = Some((e.light, imp));
                if target < imp {
                    break;
                }
                target -= imp;
            }
            let (light, imp) = last?;
            return Some((light as usize, share * (imp / sum)));
        }
        let u = ((u - share) / (1.0 - share)).clamp(0.0, ONE_MINUS_EPSILON);
        let (light, pmf) = self.tree.sample_from(&ev.root, u, |b| ctx.importance(b))?;
        Some((light as usize, (1.0 - share) * pmf))
    }

    #[inline]
    fn pmf_bvh(&self, ev: &Evaluated, ctx: &LightContext, light: usize) -> f32 {
        let (share, sum) = (ev.share, ev.sum);
        if let Some(k) = self.infinite.iter().position(|e| e.light as usize == light) {
            let imp = self.infinite_importance(ev, ctx, k);
            return if imp > 0.0 && share > 0.0 { share * (imp / sum) } else { 0.0 };
        }
        if !(share < 1.0) {
            return 0.0;
        }
        (1.0 - share) * self.tree.pmf_from(Some(&ev.root), light as u32, |b| ctx.importance(b))
    }
}

/// The strategy in use with its data.
#[derive(Debug)]
pub(super) enum Selector {
    /// No light.
    Empty,
    /// One light: always it.
    Single,
    /// Power-proportional (also used for `power` segments).
    Power(Distribution1D),
    /// Uniform over this many lights.
    Uniform(usize),
    /// Light BVH.
    Bvh(Box<BvhSelector>),
}

impl Selector {
    /// Choose a light for `ctx`: (index, probability).
    #[inline]
    pub fn select(&self, ctx: &LightContext, u: f32) -> Option<(usize, f32)> {
        match self {
            Selector::Empty => None,
            Selector::Single => Some((0, 1.0)),
            Selector::Power(d) => {
                let (index, pmf, _) = d.sample_discrete(u);
                (pmf > 0.0).then_some((index, pmf))
            }
            Selector::Uniform(n) => {
                let i = ((u * *n as f32) as usize).min(n - 1);
                Some((i, 1.0 / *n as f32))
            }
            Selector::Bvh(s) => s.select(ctx, u),
        }
    }

    /// Probability that [`Selector::select`] at `ctx` returns `light`.
    #[inline]
    pub fn pmf(&self, ctx: &LightContext, light: usize) -> f32 {
        match self {
            Selector::Empty => 0.0,
            Selector::Single => {
                if light == 0 {
                    1.0
                } else {
                    0.0
                }
            }
            Selector::Power(d) => d.pmf(light),
            Selector::Uniform(n) => {
                if light < *n {
                    1.0 / *n as f32
                } else {
                    0.0
                }
            }
            Selector::Bvh(s) => s.pmf(ctx, light),
        }
    }

    /// Choose a light to sample equiangularly along `seg`: with the BVH, among point and
    /// spot lights by [`LightBounds::segment_importance`]; otherwise as [`Selector::select`]
    /// would anywhere (the caller skips lights that are not points).
    #[inline]
    pub fn select_for_segment(&self, seg: &SegmentContext, u: f32) -> Option<(usize, f32)> {
        match self {
            Selector::Bvh(s) => {
                let (light, pmf) = s.segment_tree.sample(u, |b: &LightBounds| {
                    b.segment_importance(seg.o, seg.d, seg.t0, seg.t1)
                })?;
                Some((light as usize, pmf))
            }
            other => other.select(&LightContext::medium(seg.o), u),
        }
    }

    /// Probability that [`Selector::select_for_segment`] returns `light` for `seg`.
    #[inline]
    pub fn segment_pmf(&self, seg: &SegmentContext, light: usize) -> f32 {
        match self {
            Selector::Bvh(s) => s.segment_tree.pmf(light as u32, |b: &LightBounds| {
                b.segment_importance(seg.o, seg.d, seg.t0, seg.t1)
            }),
            other => other.pmf(&LightContext::medium(seg.o), light),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::exp_non_positive;

    /// The fast exponential keeps its stated accuracy (2·10⁻⁴ relative, the fit's bound
    /// 1.85·10⁻⁴ plus float rounding) and order over the whole range it serves.
    #[test]
    fn exp_non_positive_is_close_and_monotone() {
        let mut prev = f32::INFINITY;
        for i in 0..=86_000 {
            let x = -(i as f32) * 1e-3;
            let (a, e) = (exp_non_positive(x), (x as f64).exp());
            assert!(((a as f64) / e - 1.0).abs() < 2e-4, "x = {x}: {a} vs {e}");
            assert!(a <= prev, "not monotone at x = {x}");
            prev = a;
        }
        assert_eq!(exp_non_positive(0.0), 1.0);
        assert_eq!(exp_non_positive(-100.0), 0.0);
        assert_eq!(exp_non_positive(f32::NAN), 0.0);
        assert_eq!(exp_non_positive(f32::NEG_INFINITY), 0.0);
    }
}
