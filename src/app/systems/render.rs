//! Render: one progressive pass into the film.

use bevy_ecs::prelude::*;

use super::super::components::*;
use super::super::effects::Effects;
use super::super::pool::WorkerPool;
use super::super::settings::RenderSettings;
use crate::integrator::{PathSettings, SceneView, render_pass};
use crate::media::MediaSet;

/// Render: trace one pass into the film. The integrator is chosen from the [`Effects`]:
/// without media there the surface-only path tracer runs (it is handed no media), and the
/// volume budget, equiangular sampling and lamp guiding are the ones Effects records.
#[allow(clippy::too_many_arguments)]
pub fn trace_pass(
    mut film: ResMut<FilmBuffer>,
    mut progress: ResMut<RenderProgress>,
    geometry: Res<Geometry>,
    materials: Res<Materials>,
    lights: Res<Lights>,
    media: Res<Media>,
    effects: Res<Effects>,
    camera: Res<ActiveCamera>,
    settings: Res<RenderSettings>,
    pool: Option<Res<WorkerPool>>,
    no_media: Local<MediaSet>,
) {
    let remaining = settings.spp.saturating_sub(progress.samples_done);
    let count = progress.next_pass_samples.max(1).min(remaining);
    if count == 0 {
        return;
    }
    let view = SceneView {
        geometry: &geometry.0,
        materials: &materials.0,
        lights: &lights.0,
        media: if effects.media.is_empty() { &no_media } else { &media.0 },
    };
    let path = PathSettings {
        max_depth: settings.max_depth,
        max_volume_events: effects.volume_budget,
        equiangular: effects.equiangular,
        lamp_guiding: effects.lamp_guiding,
        sun_guiding: effects.sun_guiding,
    };
    let first = progress.samples_done;
    let film = &mut film.0;
    let wavelengths = settings.wavelengths_per_path;
    let transparent = effects.transparent;
    let mut run = || {
        render_pass(
            film,
            &view,
            &camera.0,
            &path,
            settings.seed,
            first,
            count,
            wavelengths,
            transparent,
        )
    };
    let stats = match pool {
        Some(p) => p.0.install(run),
        None => run(),
    };
    progress.rays += stats.rays;
    progress.capped_walks += stats.capped_walks;
    progress.samples_done += count;
    progress.passes += 1;
}
