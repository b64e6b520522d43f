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

use glam::Vec3;

use super::direct::{
    EquiangularMis, Scatter, equiangular_direct, same_side_consistent, sample_direct,
    volume_direction_pdf,
};
use crate::accel::SceneGeometry;
use crate::geometry::{Ray, spawn_ray};
use crate::lights::{LightContext, LightSet};
use crate::material::{MaterialTable, SurfaceResponse};
use crate::media::{MediaSet, PathMedia, RaySegment};
use crate::sampling::{Pcg32, Sampler, sample_uniform_angle};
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

/// What the estimates along one path read (scene, wavelengths, settings, media) and
/// advance (the sample sequence, the counters); the tracking RNG stays apart because delta
/// tracking lends it to its collision callback.
pub(super) struct Tracer<'a, 's> {
    /// The scene.
    pub scene: &'a SceneView<'s>,
    /// The path's media at its wavelengths (`None`: no medium, or the surface-only pass).
    pub media: Option<&'a PathMedia<'s>>,
    /// The path's wavelengths.
    pub lambda: &'a SampledWavelengths,
    /// The sample sequence.
    pub sampler: &'a mut Sampler,
    /// Ray and walk counters.
    pub stats: &'a mut PathStats,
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
                    let t = &mut Tracer { scene, media: Some(pm), lambda, sampler, stats };
                    l += equiangular_direct(t, pm, seg, beta, r_u, &mut rng);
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
                                        &mut Tracer {
                                            scene,
                                            media: Some(pm),
                                            lambda,
                                            sampler,
                                            stats,
                                        },
                                        rng,
                                        &ctx,
                                        wo,
                                        Scatter::Volume { phase, guide },
                                        r_u,
                                        eq,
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
                    &mut Tracer { scene, media: media.as_ref(), lambda, sampler, stats },
                    &mut rng,
                    &ctx,
                    wo,
                    scatter,
                    r_u,
                    None,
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
