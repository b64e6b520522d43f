//! Unidirectional spectral path tracing with next-event estimation and multiple
//! importance sampling (Veach 1997 ch. 9; PBR 4e §13.4 "PathIntegrator").
//!
//! One call traces one camera path carrying [`N_WAVELENGTHS`](crate::spectral::N_WAVELENGTHS)
//! wavelengths. Surface scattering is wavelength-independent in its sampling, so all
//! wavelengths share one path pdf and no spectral MIS is needed here; participating
//! media (chromatic σ) will add hero-wavelength MIS.
//!
//! Depth convention (the same as Mitsuba 3's `max_depth`): a path of depth 1 sees emitters
//! directly, depth 2 adds direct lighting, and so on. Russian roulette starts at depth
//! [`RR_START_DEPTH`].

use glam::Vec3;

use crate::accel::SceneGeometry;
use crate::geometry::{Ray, spawn_ray, spawn_ray_between, spawn_ray_to};
use crate::lights::{LightSet, ShadowTarget};
use crate::material::{MaterialTable, SurfaceResponse};
use crate::math::power_heuristic;
use crate::sampling::Sampler;
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Path depth from which Russian roulette may end paths (Mitsuba's `rr_depth` default).
pub const RR_START_DEPTH: u32 = 5;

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
}

/// Path-tracer parameters.
#[derive(Clone, Copy, Debug)]
pub struct PathSettings {
    /// Longest path depth (≥ 1), Mitsuba convention.
    pub max_depth: u32,
}

/// Per-thread counters (no atomics in the hot loop).
#[derive(Clone, Copy, Debug, Default)]
pub struct PathStats {
    /// Rays traced (closest-hit and shadow).
    pub rays: u64,
}

/// Radiance arriving along `ray` at the wavelengths `lambda`.
pub fn li(
    scene: &SceneView<'_>,
    mut ray: Ray,
    lambda: &SampledWavelengths,
    sampler: &mut Sampler,
    settings: &PathSettings,
    stats: &mut PathStats,
) -> SampledSpectrum {
    let mut l = SampledSpectrum::ZERO;
    let mut beta = SampledSpectrum::ONE;
    // The camera ray is treated like a specular bounce: emitters it sees get full weight.
    let mut specular = true;
    let mut prev_bsdf_pdf = 0.0f32;
    let mut prev_p = ray.o;
    let mut depth = 0u32;
    let mut pass_through = 0u32;
    let max_depth = settings.max_depth.max(1);

    loop {
        stats.rays += 1;
        let Some(hit) = scene.geometry.intersect(&ray) else {
            if scene.lights.has_environment() {
                let le = scene.lights.environment_radiance(ray.d, lambda);
                let w = if specular {
                    1.0
                } else {
                    power_heuristic(prev_bsdf_pdf, scene.lights.environment_pdf(ray.d))
                };
                l += beta * le * w;
            }
            break;
        };
        let sg = scene.geometry.surface(&hit);
        let wo = -ray.d.normalize();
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
                l += beta * le;
                break;
            }
            SurfaceResponse::Scatter(sp) => sp,
        };
        pass_through = 0;
        depth += 1;

        if !sp.emission.is_black() {
            let w = if specular {
                1.0
            } else {
                power_heuristic(prev_bsdf_pdf, scene.lights.triangle_pdf(hit.triangle, prev_p, &sg))
            };
            l += beta * sp.emission * w;
        }
        if depth >= max_depth {
            break;
        }

        let wo_local = sp.frame.to_local(wo);
        // Next-event estimation.
        let u_light = sampler.next_1d();
        let u_light2 = sampler.next_2d();
        if let Some(ls) =
            scene.lights.sample(sg.p, u_light, u_light2, lambda, scene.geometry, scene.materials)
        {
            let wi_local = sp.frame.to_local(ls.wi);
            let f = sp.bsdf.eval(wo_local, wi_local) * wi_local.z.abs();
            // Light leaking through the geometric surface is rejected even if the shading
            // normal accepts it.
            let same_side = ls.wi.dot(sg.ng) * wo.dot(sg.ng) > 0.0;
            if same_side && !f.is_black() && !ls.li.is_black() {
                let shadow = match ls.target {
                    ShadowTarget::Infinite => {
                        let mut r = spawn_ray(sg.p, sg.p_error, sg.ng, ls.wi);
                        r.t_max = f32::INFINITY;
                        r
                    }
                    ShadowTarget::Point(q) => spawn_ray_to(sg.p, sg.p_error, sg.ng, q),
                    ShadowTarget::Surface { p, p_error, n } => {
                        spawn_ray_between(sg.p, sg.p_error, sg.ng, p, p_error, n)
                    }
                };
                stats.rays += 1;
                if scene.geometry.unoccluded(&shadow) {
                    let w = if ls.delta {
                        1.0
                    } else {
                        power_heuristic(ls.pdf, sp.bsdf.pdf(wo_local, wi_local))
                    };
                    l += beta * f * ls.li * (w / ls.pdf);
                }
            }
        }

        // BSDF sampling.
        let u_lobe = sampler.next_1d();
        let u_dir = sampler.next_2d();
        let Some(bs) = sp.bsdf.sample(wo_local, u_lobe, u_dir) else { break };
        if !(bs.pdf > 0.0) || bs.f.is_black() {
            break;
        }
        let wi = sp.frame.from_local(bs.wi);
        if wi.dot(sg.ng) * wo.dot(sg.ng) <= 0.0 {
            // The shading normal sent the path through the surface; end it (an opaque
            // reflector cannot transmit).
            break;
        }
        beta *= bs.f * (bs.wi.z.abs() / bs.pdf);
        if !beta.is_finite() {
            break;
        }
        specular = false;
        prev_bsdf_pdf = bs.pdf;
        prev_p = sg.p;
        ray = spawn_ray(sg.p, sg.p_error, sg.ng, wi);

        // Russian roulette (PBR 4e §14.5.4), on the throughput's largest component.
        if depth >= RR_START_DEPTH {
            let q = beta.max_component().min(0.95);
            if sampler.next_1d() >= q {
                break;
            }
            beta /= q;
        }
    }
    l
}

/// Direction helper for tests: radiance seen along `d` from `o`.
#[doc(hidden)]
pub fn li_from(
    scene: &SceneView<'_>,
    o: Vec3,
    d: Vec3,
    lambda: &SampledWavelengths,
    sampler: &mut Sampler,
    settings: &PathSettings,
) -> SampledSpectrum {
    let mut stats = PathStats::default();
    li(scene, Ray::new(o, d.normalize()), lambda, sampler, settings, &mut stats)
}
