//! Unidirectional spectral path tracing through surfaces and participating media, with
//! next-event estimation and multiple importance sampling.
//!
//! This is the null-scattering formulation of Miller, Georgiev & Jarosz 2019 ("A
//! Null-Scattering Path Integral Formulation of Light Transport") as pbrt-v4's
//! `VolPathIntegrator` organises it (PBR 4e §14.2.3): free flights are sampled by delta
//! tracking with the hero wavelength, and two rescaled path pdfs are carried per
//! wavelength — `r_u` (the path as sampled) and `r_l` (the same path had its last vertex
//! come from light sampling). Dividing by their average is one-sample MIS over wavelengths
//! and strategies (balance heuristic), so chromatic media starve no wavelength and NEE and
//! BSDF/phase sampling combine without bias.
//!
//! `MEDIA` is a compile-time switch: the surface-only instantiation contains no medium code
//! at all (the pass picks it when the scene has no medium).
//!
//! Depth convention (Mitsuba 3's `max_depth`): a path of depth 1 sees emitters directly,
//! depth 2 adds direct lighting; volume and surface scattering vertices both count.
//! The seed paper's budget `max_volume_events` (N) bounds the volume scattering events
//! between two surface events: N = 0 renders attenuation only, N = 1 single scattering.

use glam::{Vec2, Vec3};

use crate::accel::SceneGeometry;
use crate::bsdf::Bsdf;
use crate::geometry::{Ray, spawn_ray, spawn_ray_between, spawn_ray_to};
use crate::lights::{LightContext, LightSet, SegmentContext, ShadowTarget};
use crate::material::{MaterialTable, SurfaceResponse};
use crate::math::Frame;
use crate::media::{MediaSet, PathMedia, PhaseFunction, RaySegment};
use crate::sampling::{Equiangular, Pcg32, Sampler, sample_uniform_angle, uniform_angle_pdf};
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Path depth from which Russian roulette may end paths.
pub const RR_START_DEPTH: u32 = 5;

/// Share of scattering directions in media steered towards the nearest point or spot
/// light ([`crate::sampling::angular`]), the rest sampled by the phase function; one-sample
/// MIS over both (balance heuristic). 0.5 measured best of 0.25 / 0.5 on
/// `scenes/streetlamp.toml` (README, "Lamp halos in fog").
pub const LAMP_GUIDE_SHARE: f32 = 0.5;

/// Most alpha pass-throughs followed along one path segment before giving up (keeps
/// stacks of transparent quads from looping without bound).
const MAX_PASS_THROUGH: u32 = 64;

/// Everything the path tracer reads; borrowed from the ECS resources for one pass.
#[derive(Clone, Copy, Debug)]
pub struct SceneView<'a> {
    /// Triangles and BVH.
    pub geometry: &'a SceneGeometry,
    /// Materials and textures.
    pub materials: &'a MaterialTable,
    /// Lights.
    pub lights: &'a LightSet,
    /// Participating media (may be empty).
    pub media: &'a MediaSet,
}

/// Path-tracer parameters.
#[derive(Clone, Copy, Debug)]
pub struct PathSettings {
    /// Longest path depth (≥ 1), Mitsuba convention.
    pub max_depth: u32,
    /// Most volume scattering events between two surface events (`u32::MAX` = unbounded).
    pub max_volume_events: u32,
    /// Equiangular sampling towards point and spot lights in analytic media, MIS-combined
    /// with distance sampling (off: distance sampling alone).
    pub equiangular: bool,
    /// Steer a share of the scattering directions in media towards the nearest point or
    /// spot light ([`LAMP_GUIDE_SHARE`]; off: the phase function alone).
    pub lamp_guiding: bool,
}

/// Per-thread counters (no atomics in the hot loop).
#[derive(Clone, Copy, Debug, Default)]
pub struct PathStats {
    /// Rays traced (closest-hit and shadow).
    pub rays: u64,
    /// Tracking walks that hit the step cap (counted, treated as absorbed).
    pub capped_walks: u64,
}

/// How the current vertex scatters, for next-event estimation.
#[derive(Clone, Copy)]
enum Scatter<'a> {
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
        guide: Option<Vec3>,
    },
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
fn volume_direction_pdf(phase: PhaseFunction, guide: Option<Vec3>, wo: Vec3, wi: Vec3) -> f32 {
    let p = phase.pdf(wo, wi);
    match guide {
        Some(axis) => (1.0 - LAMP_GUIDE_SHARE) * p + LAMP_GUIDE_SHARE * uniform_angle_pdf(axis, wi),
        None => p,
    }
}

/// Whether reflection vs transmission agrees between the geometric normal `ng` (world
/// `wo`, `wi`) and the shading frame (local `wo_l`, `wi_l`). Where they disagree, light
/// would leak through the geometric surface (or be reflected by a transmitting one) because
/// of an interpolated or mapped normal: such pairs get no contribution.
#[inline]
fn same_side_consistent(wo: Vec3, wi: Vec3, ng: Vec3, wo_l: Vec3, wi_l: Vec3) -> bool {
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
#[allow(clippy::too_many_arguments)]
#[inline]
fn sample_direct<const MEDIA: bool>(
    scene: &SceneView<'_>,
    media: Option<&PathMedia<'_>>,
    rng: &mut Pcg32,
    ctx: &LightContext,
    wo: Vec3,
    scatter: Scatter<'_>,
    r_p: SampledSpectrum,
    eq: Option<EquiangularMis<'_>>,
    lambda: &SampledWavelengths,
    sampler: &mut Sampler,
    stats: &mut PathStats,
) -> SampledSpectrum {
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
        (Scatter::Surface { ng, p_error, .. }, ShadowTarget::Infinite) => {
            let mut r = spawn_ray(p, p_error, ng, ls.wi);
            r.t_max = f32::INFINITY;
            r
        }
        (Scatter::Surface { ng, p_error, .. }, ShadowTarget::Point(q)) => {
            spawn_ray_to(p, p_error, ng, q)
        }
        (Scatter::Surface { ng, p_error, .. }, ShadowTarget::Surface { p: q, p_error: qe, n }) => {
            spawn_ray_between(p, p_error, ng, q, qe, n)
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

/// Fraction of light that reaches the end of a shadow ray past the surfaces on it, in
/// [0, 1]: 0 when an opaque surface blocks it, else the product of what each see-through
/// surface lets pass (culled back faces and alpha-masked texels 1, alpha blending 1 − α;
/// see [`crate::material::MaterialTable::shadow_pass`]). Scenes without see-through
/// materials take the plain any-hit test.
#[inline]
fn shadow_visibility(scene: &SceneView<'_>, ray: &Ray) -> f32 {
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
struct EquiangularMis<'s> {
    /// The segment the vertex lies on.
    seg: &'s RaySegment,
    /// `r_u` at the segment's origin.
    r_u_pre: SampledSpectrum,
    /// The vertex's ray parameter on the segment, m.
    t: f32,
    /// σ_s of the medium chosen to scatter, m⁻¹.
    sigma_s: SampledSpectrum,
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
#[allow(clippy::too_many_arguments)]
#[inline]
fn equiangular_direct(
    scene: &SceneView<'_>,
    pm: &PathMedia<'_>,
    seg: &RaySegment,
    beta: SampledSpectrum,
    r_u: SampledSpectrum,
    rng: &mut Pcg32,
    lambda: &SampledWavelengths,
    sampler: &mut Sampler,
    stats: &mut PathStats,
) -> SampledSpectrum {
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
    // The probability that next-event estimation from a distance-sampled vertex at `p`
    // picks the same light (the other strategy of the balance weight).
    let pmf_nee = scene.lights.pmf(&LightContext::medium(p), index);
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
        let p_d = pmf_nee * distance_density(r_u, tr_cam, sigma_s);
        scattered += sigma_s * (phase.eval(wo, ls.wi) * p_e / (p_e + p_d));
    }
    beta * tr_cam * scattered * tr_light * ls.li / (pmf * pdf_t * avg)
}

/// Radiance arriving along `ray` (unit direction) at the wavelengths `lambda`.
pub fn li<const MEDIA: bool>(
    scene: &SceneView<'_>,
    mut ray: Ray,
    lambda: &SampledWavelengths,
    sampler: &mut Sampler,
    settings: &PathSettings,
    stats: &mut PathStats,
) -> SampledSpectrum {
    let mut l = SampledSpectrum::ZERO;
    let mut beta = SampledSpectrum::ONE;
    let mut r_u = SampledSpectrum::ONE;
    let mut r_l = SampledSpectrum::ONE;
    // The camera ray is treated like a specular bounce: emitters it sees get full weight.
    let mut specular = true;
    // Where the previous vertex chose its light (MIS of emitters found by scattering).
    let mut prev_ctx = LightContext::medium(ray.o);
    // Product of η'² over refractions so far: Russian roulette looks at the radiance the
    // path carries, not at the 1/η'² scaling inside glass (PBR 4e §14.1.2).
    let mut eta_scale = 1.0f32;
    let mut depth = 0u32;
    let mut volume_events = 0u32;
    let mut pass_through = 0u32;
    let max_depth = settings.max_depth.max(1);
    let media =
        if MEDIA && !scene.media.is_empty() { Some(scene.media.for_path(lambda)) } else { None };
    // Tracking decisions use their own stream, seeded from the sample's sequence.
    let mut rng = if MEDIA {
        Pcg32::new(u64::from((sampler.next_1d() * 4_294_967_296.0) as u32), 0x6d65_6469_61)
    } else {
        Pcg32::new(0, 0)
    };

    loop {
        stats.rays += 1;
        let hit = scene.geometry.intersect(&ray);

        if MEDIA {
            if let Some(pm) = media.as_ref() {
                let t_hit = hit.map_or(f32::INFINITY, |h| h.t);
                let mut scattered = false;
                let mut terminated = false;
                let wo = -ray.d;
                let (seg_o, seg_d) = (ray.o, ray.d);
                let r_u_pre = r_u;
                // Equiangular sampling runs where a scattering vertex on this segment would
                // be allowed (depth and volume budget) and the media have closed forms.
                let eq_seg = if settings.equiangular
                    && scene.lights.has_positional()
                    && depth + 1 < max_depth
                    && volume_events < settings.max_volume_events
                {
                    RaySegment::new(pm, seg_o, seg_d, t_hit)
                } else {
                    None
                };
                if let Some(seg) = &eq_seg {
                    l += equiangular_direct(
                        scene, pm, seg, beta, r_u, &mut rng, lambda, sampler, stats,
                    );
                }
                let end = pm.sample_t_maj(
                    ray.o,
                    ray.d,
                    t_hit,
                    eq_seg.as_ref().map(RaySegment::intervals),
                    &mut rng,
                    |p, mp, sigma_maj, t_maj, rng| {
                        let p_absorb = mp.sigma_a[0] / sigma_maj[0];
                        let p_scatter = mp.sigma_s[0] / sigma_maj[0];
                        let u = rng.next_f32();
                        if u < p_absorb {
                            terminated = true;
                            return false;
                        }
                        if u < p_absorb + p_scatter {
                            // Real scattering: a new path vertex.
                            depth += 1;
                            volume_events += 1;
                            if depth >= max_depth || volume_events > settings.max_volume_events {
                                terminated = true;
                                return false;
                            }
                            // Pick the scattering medium by its hero-σ_s share; the
                            // event's pdf is T_maj·σ_s,k at the hero wavelength.
                            let (phase, sigma_s) = mp.choose_scatterer(rng.next_f32());
                            let pdf = t_maj[0] * sigma_s[0];
                            if !(pdf > 0.0) {
                                terminated = true;
                                return false;
                            }
                            beta *= t_maj * sigma_s / pdf;
                            r_u *= t_maj * sigma_s / pdf;
                            if !beta.is_black() && !r_u.is_black() {
                                let eq = eq_seg.as_ref().map(|seg| EquiangularMis {
                                    seg,
                                    r_u_pre,
                                    t: (p - seg_o).dot(seg_d),
                                    sigma_s,
                                });
                                let ctx = LightContext::medium(p);
                                let guide = if settings.lamp_guiding {
                                    scene.lights.nearest_lamp(p).and_then(|q| {
                                        let axis = (q - p).normalize_or_zero();
                                        (axis != Vec3::ZERO).then_some(axis)
                                    })
                                } else {
                                    None
                                };
                                l += beta
                                    * sample_direct::<MEDIA>(
                                        scene,
                                        Some(pm),
                                        rng,
                                        &ctx,
                                        wo,
                                        Scatter::Volume { phase, guide },
                                        r_u,
                                        eq,
                                        lambda,
                                        sampler,
                                        stats,
                                    );
                                let u_dir = sampler.next_2d();
                                let u_guide = sampler.next_1d();
                                let wi = match guide {
                                    Some(axis) if u_guide < LAMP_GUIDE_SHARE => {
                                        Some(sample_uniform_angle(axis, u_dir))
                                    }
                                    _ => phase.sample(wo, u_dir).map(|ps| ps.wi),
                                };
                                let (pv, pdf) = match wi {
                                    Some(wi) => (
                                        phase.eval(wo, wi),
                                        volume_direction_pdf(phase, guide, wo, wi),
                                    ),
                                    None => (0.0, 0.0),
                                };
                                match wi {
                                    Some(wi) if pdf > 0.0 && pdf.is_finite() && pv > 0.0 => {
                                        beta *= pv / pdf;
                                        r_l = r_u / pdf;
                                        prev_ctx = ctx;
                                        specular = false;
                                        scattered = true;
                                        ray = Ray::new(p, wi);
                                    }
                                    _ => terminated = true,
                                }
                            }
                            return false;
                        }
                        // Null collision.
                        let sigma_n = (sigma_maj - mp.sigma_a - mp.sigma_s).map(|v| v.max(0.0));
                        let pdf = t_maj[0] * sigma_n[0];
                        if pdf > 0.0 {
                            beta *= t_maj * sigma_n / pdf;
                            r_u *= t_maj * sigma_n / pdf;
                            r_l *= t_maj * sigma_maj / pdf;
                        } else {
                            beta = SampledSpectrum::ZERO;
                        }
                        !beta.is_black() && !r_u.is_black()
                    },
                );
                if end.capped {
                    stats.capped_walks += 1;
                }
                if terminated || beta.is_black() || r_u.is_black() || !beta.is_finite() {
                    return l;
                }
                if scattered {
                    continue;
                }
                let norm = end.t_maj[0];
                if !(norm > 0.0) {
                    return l;
                }
                beta *= end.t_maj / norm;
                r_u *= end.t_maj / norm;
                r_l *= end.t_maj / norm;
            }
        }

        let Some(hit) = hit else {
            if scene.lights.has_environment() {
                let le = scene.lights.environment_radiance(ray.d, lambda);
                if specular {
                    l += beta * le / r_u.average();
                } else {
                    let rl = r_l * scene.lights.environment_pdf(&prev_ctx, ray.d);
                    l += beta * le / (r_u + rl).average();
                }
            }
            break;
        };
        let sg = scene.geometry.surface(&hit);
        let wo = -ray.d;
        let sp = match scene.materials.shade(&sg, wo, lambda, sampler.next_1d()) {
            SurfaceResponse::PassThrough => {
                pass_through += 1;
                if pass_through > MAX_PASS_THROUGH {
                    break;
                }
                ray = spawn_ray(sg.p, sg.p_error, sg.ng, ray.d);
                continue;
            }
            SurfaceResponse::Unlit(le) => {
                l += beta * le / r_u.average();
                break;
            }
            SurfaceResponse::Scatter(sp) => sp,
        };
        pass_through = 0;

        if !sp.emission.is_black() {
            if specular {
                l += beta * sp.emission / r_u.average();
            } else {
                let rl = r_l * scene.lights.emitter_pdf(&hit, scene.geometry, &prev_ctx, &sg);
                l += beta * sp.emission / (r_u + rl).average();
            }
        }
        depth += 1;
        volume_events = 0;
        if depth >= max_depth {
            break;
        }

        let scatter =
            Scatter::Surface { bsdf: &sp.bsdf, frame: &sp.frame, ng: sg.ng, p_error: sg.p_error };
        let ctx = LightContext::surface(sg.p, sg.ng, wo, sp.bsdf.transmits(), sp.bsdf.glossiness())
            .with_lobe(wo, sp.frame.z, sp.bsdf.glossy_lobe());
        if !sp.bsdf.is_delta() {
            l += beta
                * sample_direct::<MEDIA>(
                    scene,
                    media.as_ref(),
                    &mut rng,
                    &ctx,
                    wo,
                    scatter,
                    r_u,
                    None,
                    lambda,
                    sampler,
                    stats,
                );
        }

        // BSDF sampling.
        let wo_local = sp.frame.to_local(wo);
        let u_lobe = sampler.next_1d();
        let u_dir = sampler.next_2d();
        let Some(bs) = sp.bsdf.sample(wo_local, u_lobe, u_dir) else { break };
        if !(bs.pdf > 0.0) || bs.f.is_black() {
            break;
        }
        let wi = sp.frame.from_local(bs.wi);
        if !same_side_consistent(wo, wi, sg.ng, wo_local, bs.wi) {
            // The shading normal sent the path to the other side of the geometric surface
            // than the BSDF meant (through an opaque reflector, or back off a refraction).
            break;
        }
        beta *= bs.f * (bs.wi.z.abs() / bs.pdf);
        r_l = r_u / bs.pdf;
        if !beta.is_finite() {
            break;
        }
        if bs.wi.z * wo_local.z < 0.0 {
            let eta = sp.bsdf.refraction_eta(wo_local);
            eta_scale *= eta * eta;
        }
        // After a delta lobe, emitters hit next get full weight (no other strategy).
        specular = bs.specular;
        prev_ctx = ctx;
        ray = spawn_ray(sg.p, sg.p_error, sg.ng, wi);

        // Russian roulette on the MIS-normalised throughput with refraction's 1/η'² taken
        // out (PBR 4e §14.2.3). Its random number is drawn at every bounce, so the sample
        // dimensions that follow do not depend on whether roulette ran.
        let u_rr = sampler.next_1d();
        let rr_beta = beta * eta_scale / r_u.average();
        if depth >= RR_START_DEPTH && rr_beta.max_component() < 1.0 {
            let q = (1.0 - rr_beta.max_component()).max(0.0);
            if u_rr < q {
                break;
            }
            beta /= 1.0 - q;
        }
    }
    l
}
