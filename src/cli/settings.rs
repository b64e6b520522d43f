//! Render settings and camera options: defaults ← scene file ← flags, and the renderer.

use brume::app::{CameraOptions, RenderSettings, Renderer};
use brume::camera::Camera;
use brume::film::{Exposure, ToneMap};
use brume::scene::{self, Projection};

use super::load::{Prepared, parse_aperture, parse_duration, parse_rgb};
use super::render_args::RenderArgs;

/// Settings: defaults ← scene file `[render]` ([`brume::app::settings_from_scene`], the
/// library's mapping) ← command-line flags.
pub(super) fn settings_for(
    p: &Prepared,
    a: Option<&RenderArgs>,
) -> Result<RenderSettings, brume::Error> {
    let mut s = brume::app::settings_from_scene(p.file.as_ref(), &p.loaded)?;
    let bad = |m: String| brume::Error::Settings(m);
    if let Some(a) = a {
        if let Some(v) = a.width {
            s.width = v;
            // Keep the aspect when only the width is given.
            if a.height.is_none() && p.file.as_ref().is_none_or(|f| f.render.height.is_none()) {
                let ar = RenderSettings::default().width as f32
                    / RenderSettings::default().height as f32;
                let ar = p
                    .loaded
                    .cameras
                    .first()
                    .and_then(|c| match c.projection {
                        Projection::Perspective { aspect, .. } => aspect,
                        _ => None,
                    })
                    .filter(|a| a.is_finite() && *a > 0.0)
                    .unwrap_or(ar);
                s.height = ((v as f32 / ar).round() as u32).max(1);
            }
        }
        if let Some(v) = a.height {
            s.height = v;
        }
        if let Some(v) = a.spp {
            s.spp = v;
        }
        if let Some(v) = a.max_depth {
            s.max_depth = v;
        }
        if let Some(v) = a.seed {
            s.seed = v;
        }
        if let Some(v) = a.max_volume_events {
            s.max_volume_events = v;
        }
        if a.no_equiangular {
            s.equiangular = false;
        }
        if a.no_lamp_guiding {
            s.lamp_guiding = false;
        }
        if a.no_sun_guiding {
            s.sun_guiding = false;
        }
        if let Some(v) = &a.instancing {
            s.instancing = v.parse().map_err(|e: String| bad(format!("--instancing: {e}")))?;
        }
        if let Some(v) = &a.light_sampler {
            s.light_sampler =
                parse_light_sampler(v).map_err(|e| bad(format!("--light-sampler: {e}")))?;
        }
        if let Some(v) = a.threads {
            s.threads = v;
        }
        if let Some(t) = &a.tone_map {
            s.tone_map = t.parse::<ToneMap>().map_err(|e| bad(format!("--tone-map: {e}")))?;
        }
        if let Some(ev) = a.exposure {
            s.exposure = Exposure::Relative(ev);
        }
        if let Some(ev) = a.exposure_abs {
            s.exposure = Exposure::Manual(ev);
        }
        if let Some(t) = a.transparent {
            s.transparent = Some(t);
        }
        if let Some(g) = &a.ground {
            s.ground.mode = g.parse().map_err(|e| bad(format!("--ground: {e}")))?;
        }
        if let Some(u) = &a.emissive_units {
            s.emissive_units = Some(u.parse().map_err(|e| bad(format!("--emissive-units: {e}")))?);
        }
        if let Some(b) = &a.background {
            s.background = Some(parse_rgb(b).map_err(|e| bad(format!("--background `{b}`: {e}")))?);
        }
        if let Some(t) = &a.time {
            s.time_budget = Some(parse_duration(t).map_err(|e| bad(format!("--time: {e}")))?);
        }
        if let Some(e) = a.target_error {
            s.target_error = Some(e);
        }
        if let Some(n) = a.wavelengths {
            s.wavelengths_per_path = n;
        }
        // A budget replaces the scene file's sample count; --spp still caps it.
        if a.spp.is_none() {
            if s.time_budget.is_some() {
                s.spp = u32::MAX;
            } else if s.target_error.is_some() {
                s.spp = TARGET_ERROR_SPP_CAP;
            }
        }
    }
    s.validate().map_err(bad)?;
    Ok(s)
}

/// Most samples per pixel a `--target-error` render takes when neither `--spp` nor `--time`
/// bounds it (a target below what the scene can reach must not run forever).
pub const TARGET_ERROR_SPP_CAP: u32 = 65536;

pub(super) fn camera_override(p: &Prepared) -> Option<Camera> {
    brume::app::camera_from_scene_file(p.file.as_ref()?)
}

/// Camera options: the scene file's `[camera]` lens keys, overridden by the flags.
pub(super) fn camera_options(
    p: &Prepared,
    a: Option<&RenderArgs>,
) -> Result<CameraOptions, brume::Error> {
    let bad = brume::Error::Settings;
    let mut o = p.file.as_ref().map(brume::app::camera_options_from_scene_file).unwrap_or_default();
    let Some(a) = a else { return Ok(o) };
    if let Some(kind) = &a.camera {
        o.equirect = scene::scene_file::parse_equirect(kind).ok_or_else(|| {
            bad(format!(
                "--camera: unknown projection \"{kind}\" (expected perspective or equirect)"
            ))
        })?;
    }
    if let Some(text) = &a.aperture {
        o.aperture = Some(parse_aperture(text).map_err(bad)?);
    }
    if let Some(text) = &a.focus_distance {
        let d =
            scene::medium::parse_length(text).map_err(|e| bad(format!("--focus-distance: {e}")))?;
        if d.is_nan() || d <= 0.0 {
            return Err(bad(format!("--focus-distance `{text}` must be > 0")));
        }
        o.focus_distance_m = Some(d);
    }
    Ok(o)
}

pub(super) fn renderer_for(
    p: Prepared,
    settings: RenderSettings,
    options: CameraOptions,
) -> Renderer {
    let cam = camera_override(&p);
    let mut r = Renderer::new(settings);
    brume::app::insert_camera_resources(r.world_mut(), cam, options);
    r.set_scene(p.loaded);
    r
}

/// A `--light-sampler` / `render.light_sampler` value.
pub(crate) fn parse_light_sampler(v: &str) -> Result<brume::lights::LightSampler, String> {
    brume::app::parse_light_sampler(v)
}
