//! One progressive pass: every pixel gets `count` more samples, rows in parallel.
//!
//! Determinism: each sample's random numbers depend only on (pixel, sample index, seed),
//! and each pixel's samples are added in sample order by exactly one task, so the film is
//! bit-identical whatever the thread count or scheduling.

use glam::Vec2;
use rayon::prelude::*;

use super::path::{PathSettings, PathStats, SceneView, li_with_alpha};
use crate::camera::Camera;
use crate::film::Film;
use crate::sampling::Sampler;
use crate::spectral::{SampledWavelengths, spectrum_to_xyz};

/// Render samples `first .. first + count` of every pixel into `film`; returns the
/// counters. The integrator is instantiated for what the scene holds: without media, the
/// surface-only path tracer (no medium code in the loop) runs. `wavelengths_per_path` is 4
/// (hero + 3 rotations) or 1 (the hero only, [`SampledWavelengths::sample_visible_single`]).
/// Each sample's coverage α goes to the film with its colour; `transparent` leaves the
/// background out and makes the shadow catcher a matte (see
/// [`li_with_alpha`](super::path::li_with_alpha)).
#[allow(clippy::too_many_arguments)]
pub fn render_pass(
    film: &mut Film,
    scene: &SceneView<'_>,
    camera: &Camera,
    settings: &PathSettings,
    seed: u64,
    first: u32,
    count: u32,
    wavelengths_per_path: u32,
    transparent: bool,
) -> PathStats {
    let single = wavelengths_per_path == 1;
    let pass = (seed, first, count, single, transparent);
    if scene.media.is_empty() {
        render_pass_with::<false>(film, scene, camera, settings, pass)
    } else {
        render_pass_with::<true>(film, scene, camera, settings, pass)
    }
}

/// `pass`: (seed, first sample, sample count, single wavelength, transparent).
fn render_pass_with<const MEDIA: bool>(
    film: &mut Film,
    scene: &SceneView<'_>,
    camera: &Camera,
    settings: &PathSettings,
    (seed, first, count, single_wavelength, transparent): (u64, u32, u32, bool, bool),
) -> PathStats {
    let (w, h) = (film.width(), film.height());
    film.pixels_mut()
        .par_chunks_mut(w as usize)
        .enumerate()
        .map(|(y, row)| {
            let mut stats = PathStats::default();
            for (x, px) in row.iter_mut().enumerate() {
                for s in first..first + count {
                    let mut sampler = Sampler::new(x as u32, y as u32, s, seed);
                    let jitter = sampler.next_2d();
                    let u_lambda = sampler.next_1d();
                    let lambda = if single_wavelength {
                        SampledWavelengths::sample_visible_single(u_lambda)
                    } else {
                        SampledWavelengths::sample_visible(u_lambda)
                    };
                    let film_pos = Vec2::new(x as f32, y as f32) + jitter;
                    let ray = camera.generate_ray_sampled(film_pos, w, h, &mut sampler);
                    let cs = li_with_alpha::<MEDIA>(
                        scene,
                        ray,
                        &lambda,
                        &mut sampler,
                        settings,
                        &mut stats,
                        transparent,
                    );
                    px.add_sample_with_alpha(spectrum_to_xyz(cs.l, &lambda), cs.alpha);
                }
            }
            let _ = h;
            stats
        })
        .reduce(PathStats::default, |a, b| PathStats {
            rays: a.rays + b.rays,
            capped_walks: a.capped_walks + b.capped_walks,
        })
}
