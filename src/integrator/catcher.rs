//! The shadow catcher (`--ground shadow-catcher`), as Cycles users know it: a surface that
//! camera rays do not see, only the shadows that the scene's objects cast on it, laid over
//! what lies behind it.
//!
//! # Estimator
//!
//! Where a camera ray first meets the catcher (after pass-through surfaces, before any
//! scattering), the path's throughput is multiplied by the catcher's *shadow ratio*
//!
//! ```text
//! ratio = Σᵢ Vᵢ Xᵢ / Σᵢ Xᵢ   over K = CATCHER_LIGHT_SAMPLES light samples,
//! Xᵢ = Lᵢ(ωᵢ) · max(0, n·ωᵢ) / pdfᵢ,   Vᵢ ∈ {0, 1} the visibility of one shadow ray,
//! ```
//!
//! per wavelength (the diffuse `albedo/π` cancels), and the ray goes on through the
//! catcher as if it were absent, so the environment, background or geometry behind it
//! arrives times the ratio: `behind × L_with_occlusion / L_without_occlusion` of the
//! catcher's direct lighting. Both sums use the same light samples, so the ratio is exactly
//! 1 where nothing occludes the lights (the catcher then shows exactly what is behind it)
//! and exactly 0 where everything does, and always lies in [0, 1]. Where no light reaches
//! the catcher at all (Σ Xᵢ = 0, e.g. seen from below) there is no shadow to show: ratio 1.
//!
//! The light-selection numbers of the K samples are stratified (`(i + u)/K`), so a scene with
//! a sun and a sky gets close to its expected mix of sun and sky samples at every hit. The
//! ratio of sums is a ratio estimator: consistent as K grows, and in partial shadow (under a
//! soft light, or a shadow that blocks the sun but only part of the sky) biased by O(1/K)
//! per camera sample (that bias does not average out over the pixel's samples).
//!
//! On a transparent film (`--transparent`, [`super::li_with_alpha`]) the catcher is a
//! shadow matte instead: nothing is traced behind it, its colour is 0 and its coverage
//! α = 1 − ratio (the ratio averaged over the wavelengths), Cycles' shadow catcher with
//! Film ▸ Transparent.
//!
//! # What is left out
//!
//! * Only direct shadows: indirect occlusion (ambient occlusion by the objects, light they
//!   bounce onto the catcher) is not caught.
//! * Visibility counts surfaces (and their alpha), not media: fog between the catcher and a
//!   light dims both sums alike, so it is left out of the ratio.
//! * Every other ray (reflections, refractions, diffuse bounces, shadow rays of other
//!   surfaces) sees the catcher as the diffuse ground it is: the objects receive its bounce
//!   light and show it in reflections, and it shadows what lies under it.

use super::direct::{shadow_visibility, surface_shadow_ray};
use super::tracer::Tracer;
use crate::accel::SurfaceGeometry;
use crate::lights::LightContext;
use crate::spectral::SampledSpectrum;
use glam::Vec3;

/// Light samples (each with one shadow ray) per camera hit on the catcher: the K of the
/// module docs. The ratio estimator's bias falls as 1/K: under a disc that hides the sun
/// and the sky within 45° of the zenith (`tests/shadow_catcher.rs`, closed form 1/4) it
/// read 0.228 with K = 4 (−9 %), and a model of that scene (a uniform sky sampled over the
/// sphere, even sun/sky selection) gives −3.7 % at K = 8 and −1.2 % at K = 16 (the render
/// reads 0.2494 ± 0.0005 at K = 16). 16 shadow rays (any-hit) make a camera sample on the
/// catcher cost about as much as a diffuse path of a few bounces; past the catcher it
/// traces only the ray to what is behind it.
pub const CATCHER_LIGHT_SAMPLES: u32 = 16;

/// The shadow ratio at the catcher point `sg` seen from `wo` (unit, pointing away), per
/// wavelength in [0, 1] (see the module docs).
pub(super) fn shadow_ratio(
    t: &mut Tracer<'_, '_>,
    sg: &SurfaceGeometry,
    wo: Vec3,
) -> SampledSpectrum {
    let scene = t.scene;
    let ctx = LightContext::surface(sg.p, sg.ng, wo, false, 0.0);
    let n = ctx.n;
    let u_select = t.sampler.next_1d();
    let (mut with, mut without) = (SampledSpectrum::ZERO, SampledSpectrum::ZERO);
    for i in 0..CATCHER_LIGHT_SAMPLES {
        let u_dir = t.sampler.next_2d();
        let u = ((i as f32 + u_select) / CATCHER_LIGHT_SAMPLES as f32).min(1.0 - f32::EPSILON);
        let Some(ls) =
            scene.lights.sample(&ctx, u, u_dir, t.lambda, scene.geometry, scene.materials)
        else {
            continue;
        };
        let cos = n.dot(ls.wi);
        if !(cos > 0.0 && ls.pdf > 0.0) || ls.li.is_black() {
            continue;
        }
        let x = ls.li * (cos / ls.pdf);
        if !x.is_finite() {
            continue;
        }
        without += x;
        t.stats.rays += 1;
        let shadow = surface_shadow_ray(sg.p, sg.p_error, sg.ng, ls.wi, ls.target);
        with += x * shadow_visibility(scene, &shadow);
    }
    SampledSpectrum::from_fn(|k| {
        if without[k] > 0.0 { (with[k] / without[k]).clamp(0.0, 1.0) } else { 1.0 }
    })
}
