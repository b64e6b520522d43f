//! Next-event estimation from a path vertex: a light sample with its shadow ray through
//! see-through surfaces and media, MIS-weighted against BSDF / phase sampling over
//! wavelengths (`r_u`, `r_l`), and equiangular sampling towards lamps along a segment with
//! its balance weights against distance sampling (Kulla & Fajardo 2012).

use glam::{Vec2, Vec3};

use super::tracer::{LAMP_GUIDE_SHARE, SUN_GUIDE_SHARE, SceneView, Tracer};
use crate::bsdf::Bsdf;
use crate::geometry::{Ray, spawn_ray, spawn_ray_between, spawn_ray_to};
use crate::lights::{LightContext, SegmentContext, ShadowTarget};
use crate::math::Frame;
use crate::media::{PathMedia, PhaseFunction, RaySegment};
use crate::sampling::{Equiangular, Pcg32, uniform_angle_pdf};
use crate::spectral::SampledSpectrum;

/// How the current vertex scatters, for next-event estimation.
#[derive(Clone, Copy)]
pub(super) enum Scatter<'a> {
    Surface {
        bsdf: &'a Bsdf,
        frame: &'a Frame,
        ng: Vec3,
        p_error: Vec3,
    },
    /// `guide`: the unit direction towards the lamp that a share of the scattering
    /// directions is steered to (see [`LAMP_GUIDE_SHARE`]).
    Volume {
        phase: PhaseFunction,
        guide: Option<Guide>,
    },
}

/// Where a share of a medium vertex's scattering directions is steered.
#[derive(Clone, Copy, Debug)]
pub(super) enum Guide {
    /// Uniform in the polar angle about the unit direction towards the nearest lamp.
    Lamp(Vec3),
    /// A Henyey–Greenstein lobe of mean cosine `g` about the unit direction towards the sun
    /// (see [`SUN_GUIDE_SHARE`]).
    Sun { axis: Vec3, g: f32 },
}

impl Scatter<'_> {
    /// (f · |cos| or phase value, pdf of sampling `wi` the scattering way).
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> (SampledSpectrum, f32) {
        match *self {
            Scatter::Surface { bsdf, frame, ng, .. } => {
                let (wo_l, wi_l) = (frame.to_local(wo), frame.to_local(wi));
                if !same_side_consistent(wo, wi, ng, wo_l, wi_l) {
                    return (SampledSpectrum::ZERO, 0.0);
                }
                (bsdf.eval(wo_l, wi_l) * wi_l.z.abs(), bsdf.pdf(wo_l, wi_l))
            }
            Scatter::Volume { phase, guide } => {
                let p = phase.eval(wo, wi);
                (SampledSpectrum::splat(p), volume_direction_pdf(phase, guide, wo, wi))
            }
        }
    }
}

/// Solid-angle pdf of a scattering direction in a medium: the phase function's, mixed with
/// the steering towards a lamp when there is one.
#[inline]
pub(super) fn volume_direction_pdf(
    phase: PhaseFunction,
    guide: Option<Guide>,
    wo: Vec3,
    wi: Vec3,
) -> f32 {
    let p = phase.pdf(wo, wi);
    match guide {
        Some(Guide::Lamp(axis)) => {
            (1.0 - LAMP_GUIDE_SHARE) * p + LAMP_GUIDE_SHARE * uniform_angle_pdf(axis, wi)
        }
        Some(Guide::Sun { axis, g }) => {
            (1.0 - SUN_GUIDE_SHARE) * p
                + SUN_GUIDE_SHARE * crate::media::henyey_greenstein(axis.dot(wi), g)
        }
        None => p,
    }
}

/// Whether reflection vs transmission agrees between the geometric normal `ng` (world
/// `wo`, `wi`) and the shading frame (local `wo_l`, `wi_l`). Where they disagree, light
/// would leak through the geometric surface (or be reflected by a transmitting one) because
/// of an interpolated or mapped normal: such pairs get no contribution.
#[inline]
pub(super) fn same_side_consistent(wo: Vec3, wi: Vec3, ng: Vec3, wo_l: Vec3, wi_l: Vec3) -> bool {
    let geo = wi.dot(ng) * wo.dot(ng);
    let shading = wi_l.z * wo_l.z;
    geo != 0.0 && (geo > 0.0) == (shading > 0.0)
}

/// A shadow ray's unit direction and length (m) from its parametric form.
#[inline]
fn metric(ray: &Ray) -> (Vec3, f32) {
    let len = ray.d.length();
    let d = ray.d / len;
    (d, if ray.t_max.is_finite() { ray.t_max * len } else { f32::INFINITY })
}

/// Next-event estimation from a scattering vertex at `p`: the light's contribution with
/// its MIS weight, not yet multiplied by the path throughput.
#[inline]
pub(super) fn sample_direct<const MEDIA: bool>(
    t: &mut Tracer<'_, '_>,
    rng: &mut Pcg32,
    ctx: &LightContext,
    wo: Vec3,
    scatter: Scatter<'_>,
    r_p: SampledSpectrum,
    eq: Option<EquiangularMis<'_>>,
) -> SampledSpectrum {
    let Tracer { scene, media, lambda, .. } = *t;
    let (sampler, stats) = (&mut *t.sampler, &mut *t.stats);
    let p = ctx.p;
    let u_light = sampler.next_1d();
    let u_light2 = sampler.next_2d();
    let Some(ls) =
        scene.lights.sample(ctx, u_light, u_light2, lambda, scene.geometry, scene.materials)
    else {
        return SampledSpectrum::ZERO;
    };
    let (f_hat, scatter_pdf) = scatter.eval(wo, ls.wi);
    if f_hat.is_black() || ls.li.is_black() {
        return SampledSpectrum::ZERO;
    }
    let shadow = match (scatter, ls.target) {
        (Scatter::Surface { ng, p_error, .. }, target) => {
            surface_shadow_ray(p, p_error, ng, ls.wi, target)
        }
        (Scatter::Volume { .. }, ShadowTarget::Infinite) => Ray::new(p, ls.wi),
        (Scatter::Volume { .. }, ShadowTarget::Point(q)) => spawn_ray_to(p, Vec3::ZERO, ls.wi, q),
        (Scatter::Volume { .. }, ShadowTarget::Surface { p: q, p_error: qe, n }) => {
            spawn_ray_between(p, Vec3::ZERO, ls.wi, q, qe, n)
        }
    };
    stats.rays += 1;
    let visible = shadow_visibility(scene, &shadow);
    if !(visible > 0.0) {
        return SampledSpectrum::ZERO;
    }
    let mut r_l = r_p * ls.pdf;
    let mut r_u = r_p * scatter_pdf;
    let mut tr = SampledSpectrum::splat(visible);
    if MEDIA {
        if let Some(pm) = media {
            let (d, len) = metric(&shadow);
            let t = pm.transmittance(shadow.o, d, len, rng);
            tr = t.tr;
            r_l *= t.r_l;
            r_u *= t.r_u;
            if tr.is_black() {
                return SampledSpectrum::ZERO;
            }
        }
    }
    let denom = if ls.delta { r_l.average() } else { (r_l + r_u).average() };
    if !(denom > 0.0) {
        return SampledSpectrum::ZERO;
    }
    let mut weight = 1.0;
    if let (Some(eq), Some(pm), ShadowTarget::Point(q)) = (eq, media, ls.target) {
        // This vertex came from distance sampling; equiangular sampling of the same
        // segment could have produced it too (see `equiangular_direct`): balance weight
        // over (light choice × distance), each strategy with its own light pmf.
        let (t0, t1) = eq.seg.hull();
        let seg_ctx = SegmentContext { o: eq.seg.o, d: eq.seg.d, t0, t1 };
        let pmf_e = scene.lights.segment_pmf(&seg_ctx, ls.light as usize);
        let pdf_e = if pmf_e > 0.0 {
            pmf_e * Equiangular::new(eq.seg.o, eq.seg.d, q, t0, t1).map_or(0.0, |e| e.pdf(eq.t))
        } else {
            0.0
        };
        if pdf_e > 0.0 {
            let tr = eq.seg.transmittance(pm, eq.t);
            // `ls.pdf` is the light's selection probability here (a delta light).
            let p_d = ls.pdf * distance_density(eq.r_u_pre, tr, eq.sigma_s);
            weight = p_d / (p_d + pdf_e);
        }
    }
    f_hat * tr * ls.li * (weight / denom)
}

/// The shadow ray from a surface point `p` (with its error bound and geometric normal
/// `ng`) towards a light sample in unit direction `wi` ending at `target`.
#[inline]
pub(super) fn surface_shadow_ray(
    p: Vec3,
    p_error: Vec3,
    ng: Vec3,
    wi: Vec3,
    target: ShadowTarget,
) -> Ray {
    match target {
        ShadowTarget::Infinite => {
            let mut r = spawn_ray(p, p_error, ng, wi);
            r.t_max = f32::INFINITY;
            r
        }
        ShadowTarget::Point(q) => spawn_ray_to(p, p_error, ng, q),
        ShadowTarget::Surface { p: q, p_error: qe, n } => {
            spawn_ray_between(p, p_error, ng, q, qe, n)
        }
    }
}

/// Fraction of light that reaches the end of a shadow ray past the surfaces on it, in
/// [0, 1]: 0 when an opaque surface blocks it, else the product of what each see-through
/// surface lets pass (culled back faces and alpha-masked texels 1, alpha blending 1 − α;
/// see [`crate::material::MaterialTable::shadow_pass`]). Scenes without see-through
/// materials take the plain any-hit test.
#[inline]
pub(super) fn shadow_visibility(scene: &SceneView<'_>, ray: &Ray) -> f32 {
    if !scene.materials.any_see_through() {
        return if scene.geometry.unoccluded(ray) { 1.0 } else { 0.0 };
    }
    let mut pass = 1.0f32;
    let clear = scene.geometry.unoccluded_by(ray, |hit| {
        let material = scene.geometry.hit_material(hit);
        if !scene.materials.is_see_through(material) {
            return true;
        }
        pass *= scene.materials.shadow_pass(&scene.geometry.surface(hit), ray.d);
        !(pass > 0.0)
    });
    if clear { pass } else { 0.0 }
}

/// What the MIS weight of a distance-sampled volume vertex needs when its segment also
/// runs equiangular sampling.
#[derive(Clone, Copy)]
pub(super) struct EquiangularMis<'s> {
    /// The segment the vertex lies on.
    pub seg: &'s RaySegment,
    /// `r_u` at the segment's origin.
    pub r_u_pre: SampledSpectrum,
    /// The vertex's ray parameter on the segment, m.
    pub t: f32,
    /// σ_s of the medium chosen to scatter, m⁻¹.
    pub sigma_s: SampledSpectrum,
}

/// Marginal density (m⁻¹) with which delta tracking scatters in the medium of scattering
/// coefficient `sigma_s` at `t`: `T(0, t)·σ_s(t)` (null collisions integrated out), averaged
/// over the hero-wavelength choices the way the path's `r_u` weights them.
/// `tr` is `T(0, t)` per wavelength.
#[inline]
fn distance_density(r_u: SampledSpectrum, tr: SampledSpectrum, sigma_s: SampledSpectrum) -> f32 {
    let avg = r_u.average();
    if !(avg > 0.0) {
        return 0.0;
    }
    (r_u * tr * sigma_s).average() / avg
}

/// Equiangular sampling towards a point or spot light along one segment through analytic
/// media (Kulla & Fajardo 2012), MIS-combined with distance sampling.
///
/// Both strategies estimate the single-scattered light of point lights along the segment:
/// distance sampling by delta tracking to a scattering vertex and next-event estimation
/// from it (`sample_direct`), this one by choosing `t` ∝ 1/r² towards a light chosen by the
/// light sampler. Each multiplies its estimate by a balance weight that depends only on
/// the light, `t` and the scattering medium — `p_E(t)/(p_E(t) + p_D(t))` here and
/// `p_D/(p_D + p_E)` there, with `p_D = T(0,t)·σ_s(t)` the marginal tracking density
/// ([`distance_density`]) — so the weights sum to one and the combination is unbiased for
/// any null-collision history of the tracked path. `beta`, `r_u` are the path's state at the
/// segment origin; the result is already MIS-normalised over wavelengths.
#[inline]
pub(super) fn equiangular_direct(
    t: &mut Tracer<'_, '_>,
    pm: &PathMedia<'_>,
    seg: &RaySegment,
    beta: SampledSpectrum,
    r_u: SampledSpectrum,
    rng: &mut Pcg32,
) -> SampledSpectrum {
    let Tracer { scene, lambda, .. } = *t;
    let (sampler, stats) = (&mut *t.sampler, &mut *t.stats);
    let u_select = sampler.next_1d();
    let u_t = sampler.next_1d();
    let (t0, t1) = seg.hull();
    let seg_ctx = SegmentContext { o: seg.o, d: seg.d, t0, t1 };
    let Some((index, pmf)) = scene.lights.select_for_segment(&seg_ctx, u_select) else {
        return SampledSpectrum::ZERO;
    };
    let Some(q) = scene.lights.position(index) else { return SampledSpectrum::ZERO };
    let Some(eq) = Equiangular::new(seg.o, seg.d, q, t0, t1) else {
        return SampledSpectrum::ZERO;
    };
    let (t, pdf_t) = eq.sample(u_t);
    let avg = r_u.average();
    if !(pdf_t > 0.0) || !(avg > 0.0) {
        return SampledSpectrum::ZERO;
    }
    let mp = seg.point(pm, t);
    if mp.sigma_s.is_black() {
        return SampledSpectrum::ZERO;
    }
    let p = seg.o + seg.d * t;
    let Some(ls) = scene.lights.sample_selected(
        index,
        pmf,
        p,
        Vec2::ZERO,
        lambda,
        scene.geometry,
        scene.materials,
    ) else {
        return SampledSpectrum::ZERO;
    };
    if ls.li.is_black() {
        return SampledSpectrum::ZERO;
    }
    let shadow = spawn_ray_to(p, Vec3::ZERO, ls.wi, q);
    stats.rays += 1;
    let visible = shadow_visibility(scene, &shadow);
    if !(visible > 0.0) {
        return SampledSpectrum::ZERO;
    }
    let (d, len) = metric(&shadow);
    let tr_light = pm.transmittance(shadow.o, d, len, rng).tr * visible;
    let tr_cam = seg.transmittance(pm, t);
    let wo = -seg.d;
    let mut scattered = SampledSpectrum::ZERO;
    let p_e = pmf * pdf_t;
    for &(sigma_s, phase) in mp.scatterers() {
        // The probability that next-event estimation from a distance-sampled vertex at
        // `p` scattering in this medium picks the same light (its context carries this
        // medium's phase lobe): the other strategy of the balance weight.
        let ctx = LightContext::medium(p).with_phase(seg.d, phase.mean_cosine());
        let pmf_nee = scene.lights.pmf(&ctx, index);
        let p_d = pmf_nee * distance_density(r_u, tr_cam, sigma_s);
        scattered += sigma_s * (phase.eval(wo, ls.wi) * p_e / (p_e + p_d));
    }
    beta * tr_cam * scattered * tr_light * ls.li / (pmf * pdf_t * avg)
}
