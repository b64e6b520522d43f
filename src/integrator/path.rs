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

use super::catcher::shadow_ratio;
use super::direct::{Scatter, equiangular_direct, same_side_consistent, sample_direct};
pub use super::tracer::{
    LAMP_GUIDE_SHARE, PathSettings, PathStats, RR_START_DEPTH, SUN_GUIDE_MIN_G, SUN_GUIDE_SHARE,
    SceneView,
};
use super::tracer::{PathState, Tracer};
use super::volume::{SegmentView, scatter_in_medium};
use crate::geometry::{Ray, spawn_ray};
use crate::lights::LightContext;
use crate::material::SurfaceResponse;
use crate::media::RaySegment;
use crate::sampling::{Pcg32, Sampler};
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Most alpha pass-throughs followed along one path segment before giving up (keeps
/// stacks of transparent quads from looping without bound).
const MAX_PASS_THROUGH: u32 = 64;

/// Radiance arriving along `ray` (unit direction) at the wavelengths `lambda` (an opaque
/// film: [`li_with_alpha`] with `transparent` off, its coverage dropped).
pub fn li<const MEDIA: bool>(
    scene: &SceneView<'_>,
    ray: Ray,
    lambda: &SampledWavelengths,
    sampler: &mut Sampler,
    settings: &PathSettings,
    stats: &mut PathStats,
) -> SampledSpectrum {
    li_with_alpha::<MEDIA>(scene, ray, lambda, sampler, settings, stats, false).l
}

/// One camera sample: radiance and coverage.
#[derive(Clone, Copy, Debug)]
pub struct CameraSample {
    /// Radiance arriving along the camera ray (premultiplied by coverage where the film is
    /// transparent: what the background would add is left out).
    pub l: SampledSpectrum,
    /// Coverage α in [0, 1] (see [`li_with_alpha`]).
    pub alpha: f32,
}

/// How much of a camera sample the background shows through: the product of the shadow
/// ratios (mean over the wavelengths) of the catchers passed, and whether the ray escaped
/// at depth 0 (else it met geometry or scattered in a medium: α = 1).
#[derive(Clone, Copy)]
struct Coverage {
    see_through: f32,
    escaped: bool,
}

impl Coverage {
    #[inline]
    fn sample(self, l: SampledSpectrum) -> CameraSample {
        let alpha = if self.escaped { 1.0 - self.see_through } else { 1.0 };
        CameraSample { l, alpha: alpha.clamp(0.0, 1.0) }
    }
}

/// Radiance and coverage α along the camera ray `ray` (unit direction) at the wavelengths
/// `lambda`. α is Cycles' "Film ▸ Transparent" alpha: 1 where the camera ray's first
/// visible thing is a surface or a real collision in a medium, 0 where it escapes to the
/// background or sky (through pass-through surfaces), and `1 − ratio` where it passes a
/// shadow catcher (`ratio` its shadow ratio averaged over the wavelengths, `catcher.rs`;
/// over several catchers the ratios multiply). Fog: delta tracking decides real
/// collisions with the hero wavelength's exact free-flight distribution, so the mean of α
/// over samples is `1 − T` (T the transmittance to the first surface or to infinity,
/// averaged over the hero wavelength), Cycles' volume alpha, with no extra random numbers.
///
/// With `transparent` on, the background is not drawn where the camera ray escapes
/// (colour 0, α 0; what refractions or reflections show of it stays), and the catcher is a
/// shadow matte: colour 0 and α = `1 − ratio`, with nothing traced behind it. Off, the
/// colour is exactly [`li`]'s (α takes no random numbers).
#[allow(clippy::too_many_arguments)]
pub fn li_with_alpha<const MEDIA: bool>(
    scene: &SceneView<'_>,
    mut ray: Ray,
    lambda: &SampledWavelengths,
    sampler: &mut Sampler,
    settings: &PathSettings,
    stats: &mut PathStats,
    transparent: bool,
) -> CameraSample {
    let mut cov = Coverage { see_through: 1.0, escaped: false };
    let mut st = PathState {
        l: SampledSpectrum::ZERO,
        beta: SampledSpectrum::ONE,
        r_u: SampledSpectrum::ONE,
        r_l: SampledSpectrum::ONE,
        // The camera ray is treated like a specular bounce: emitters it sees get full
        // weight.
        specular: true,
        prev_ctx: LightContext::medium(ray.o),
        eta_scale: 1.0,
        depth: 0,
        volume_events: 0,
    };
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
    let mut t = Tracer { scene, media: media.as_ref(), lambda, sampler, stats, settings };

    loop {
        t.stats.rays += 1;
        let hit = scene.geometry.intersect(&ray);

        if MEDIA {
            if let Some(pm) = media.as_ref() {
                let t_hit = hit.map_or(f32::INFINITY, |h| h.t);
                let mut next_ray = None;
                let mut terminated = false;
                let wo = -ray.d;
                let (seg_o, seg_d) = (ray.o, ray.d);
                let r_u_pre = st.r_u;
                // Equiangular sampling runs where a scattering vertex on this segment would
                // be allowed (st.depth and volume budget) and the media have closed forms.
                let eq_seg = if settings.equiangular
                    && scene.lights.has_positional()
                    && st.depth + 1 < max_depth
                    && st.volume_events < settings.max_volume_events
                {
                    RaySegment::new(pm, seg_o, seg_d, t_hit)
                } else {
                    None
                };
                if let Some(seg) = &eq_seg {
                    st.l += equiangular_direct(&mut t, pm, seg, st.beta, st.r_u, &mut rng);
                }
                let seg = SegmentView { eq_seg: eq_seg.as_ref(), o: seg_o, d: seg_d, r_u_pre, wo };
                let end = pm.sample_t_maj(
                    ray.o,
                    ray.d,
                    t_hit,
                    eq_seg.as_ref().map(RaySegment::intervals),
                    &mut rng,
                    |p, mp, sigma_maj, t_maj, rng| {
                        // Absorption is taken as a weight, not as an end (survival biasing
                        // or "implicit capture" in Monte Carlo particle transport; Mitsuba
                        // 3's volpath does the same): every real collision scatters and the
                        // throughput takes the albedo, σ_s/σ_t. Ending a path at an
                        // absorption instead throws away its whole future, and with it
                        // the higher scattering orders that carry most of a thick fog's
                        // variance (see the fogfield bench in the performance docs). Roulette at the
                        // medium vertex then ends paths whose throughput has decayed.
                        let p_real = (mp.sigma_a[0] + mp.sigma_s[0]) / sigma_maj[0];
                        if rng.next_f32() < p_real {
                            // Real collision: a new path vertex.
                            match scatter_in_medium::<MEDIA>(
                                &mut t, &mut st, &seg, p, mp, t_maj, rng,
                            ) {
                                Some(r) => next_ray = Some(r),
                                None => terminated = true,
                            }
                            return false;
                        }
                        // Null collision.
                        let sigma_n = (sigma_maj - mp.sigma_a - mp.sigma_s).map(|v| v.max(0.0));
                        let pdf = t_maj[0] * sigma_n[0];
                        if pdf > 0.0 {
                            st.beta *= t_maj * sigma_n / pdf;
                            st.r_u *= t_maj * sigma_n / pdf;
                            st.r_l *= t_maj * sigma_maj / pdf;
                        } else {
                            st.beta = SampledSpectrum::ZERO;
                        }
                        !st.beta.is_black() && !st.r_u.is_black()
                    },
                );
                if end.capped {
                    t.stats.capped_walks += 1;
                }
                if terminated || st.beta.is_black() || st.r_u.is_black() || !st.beta.is_finite() {
                    return cov.sample(st.l);
                }
                if let Some(r) = next_ray {
                    ray = r;
                    continue;
                }
                let norm = end.t_maj[0];
                if !(norm > 0.0) {
                    return cov.sample(st.l);
                }
                st.beta *= end.t_maj / norm;
                st.r_u *= end.t_maj / norm;
                st.r_l *= end.t_maj / norm;
            }
        }

        let Some(hit) = hit else {
            cov.escaped = st.depth == 0;
            if transparent && cov.escaped {
                break;
            }
            if scene.lights.has_environment() {
                let le = scene.lights.environment_radiance(ray.d, lambda);
                if st.specular {
                    st.l += st.beta * le / st.r_u.average();
                } else {
                    let rl = st.r_l * scene.lights.environment_pdf(&st.prev_ctx, ray.d);
                    st.l += st.beta * le / (st.r_u + rl).average();
                }
            }
            break;
        };
        let sg = scene.geometry.surface(&hit);
        let wo = -ray.d;
        if st.depth == 0 && scene.materials.is_shadow_catcher(sg.material) {
            // The camera does not see the shadow catcher, only the shadows on it over what
            // lies behind it (`catcher.rs`).
            let ratio = shadow_ratio(&mut t, &sg, wo);
            cov.see_through *= ratio.average();
            if transparent {
                // A shadow matte: colour 0 (the light gathered on the way, e.g. fog's, is
                // kept), α = 1 − ratio.
                cov.escaped = true;
                break;
            }
            st.beta *= ratio;
            pass_through += 1;
            if pass_through > MAX_PASS_THROUGH || st.beta.is_black() {
                break;
            }
            ray = spawn_ray(sg.p, sg.p_error, sg.ng, ray.d);
            continue;
        }
        let sp = match scene.materials.shade(&sg, wo, lambda, t.sampler.next_1d()) {
            SurfaceResponse::PassThrough => {
                pass_through += 1;
                if pass_through > MAX_PASS_THROUGH {
                    break;
                }
                ray = spawn_ray(sg.p, sg.p_error, sg.ng, ray.d);
                continue;
            }
            SurfaceResponse::Unlit(le) => {
                st.l += st.beta * le / st.r_u.average();
                break;
            }
            SurfaceResponse::Scatter(sp) => sp,
        };
        pass_through = 0;

        if !sp.emission.is_black() {
            if st.specular {
                st.l += st.beta * sp.emission / st.r_u.average();
            } else {
                let rl = st.r_l * scene.lights.emitter_pdf(&hit, scene.geometry, &st.prev_ctx, &sg);
                st.l += st.beta * sp.emission / (st.r_u + rl).average();
            }
        }
        st.depth += 1;
        st.volume_events = 0;
        if st.depth >= max_depth {
            break;
        }

        let scatter =
            Scatter::Surface { bsdf: &sp.bsdf, frame: &sp.frame, ng: sg.ng, p_error: sg.p_error };
        // The glossiness and lobe cost a few square roots per vertex: only the light BVH
        // reads them.
        let ctx = if scene.lights.uses_surface_context() {
            LightContext::surface(sg.p, sg.ng, wo, sp.bsdf.transmits(), sp.bsdf.glossiness())
                .with_lobe(wo, sp.frame.z, sp.bsdf.glossy_lobe())
        } else {
            LightContext::surface(sg.p, sg.ng, wo, sp.bsdf.transmits(), 0.0)
        };
        if !sp.bsdf.is_delta() {
            st.l +=
                st.beta * sample_direct::<MEDIA>(&mut t, &mut rng, &ctx, wo, scatter, st.r_u, None);
        }

        // BSDF sampling.
        let wo_local = sp.frame.to_local(wo);
        let u_lobe = t.sampler.next_1d();
        let u_dir = t.sampler.next_2d();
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
        st.beta *= bs.f * (bs.wi.z.abs() / bs.pdf);
        st.r_l = st.r_u / bs.pdf;
        if !st.beta.is_finite() {
            break;
        }
        if bs.wi.z * wo_local.z < 0.0 {
            let eta = sp.bsdf.refraction_eta(wo_local);
            st.eta_scale *= eta * eta;
        }
        // After a delta lobe, emitters hit next get full weight (no other strategy).
        st.specular = bs.specular;
        st.prev_ctx = ctx;
        ray = spawn_ray(sg.p, sg.p_error, sg.ng, wi);

        let u_rr = t.sampler.next_1d();
        if !st.survives_roulette(u_rr) {
            break;
        }
    }
    cov.sample(st.l)
}
