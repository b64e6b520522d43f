//! From a scene file to a configured renderer: `[render]` → [`RenderSettings`], `[camera]` →
//! [`CameraOverride`] and [`CameraOptions`], and `--fog` media. The CLI calls these too, so a
//! library user gets exactly what `brume render scene.toml` does before its flags.

use bevy_ecs::prelude::*;
use glam::Vec3;

use super::components::{CameraOptions, CameraOverride, FitMediaToScene, SceneMedia};
use super::settings::RenderSettings;
use crate::Error;
use crate::camera::Camera;
use crate::film::{Exposure, ToneMap};
use crate::scene::scene_file::RenderSection;
use crate::scene::{self, LoadedScene, MediumDesc, Projection, SceneFile};

/// A scene as loaded from a path: the scene file's own sections (for a `.toml`) and the
/// scene data (assets, objects, lights, media, sky, sun).
#[derive(Debug)]
pub struct LoadedSceneFile {
    /// The parsed `.toml` scene file; `None` for a bare asset (`.gltf`, `.glb`, `.obj`).
    pub file: Option<SceneFile>,
    /// Everything the file and its assets describe.
    pub loaded: LoadedScene,
}

/// True when `path` ends in `.toml` (any case).
pub fn is_scene_file(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// Load a `.toml` scene file (with all its sections) or a bare asset.
pub fn load_scene_or_asset(path: &std::path::Path) -> Result<LoadedSceneFile, Error> {
    if is_scene_file(path) {
        let (file, loaded) = scene::load_scene_file(path)?;
        Ok(LoadedSceneFile { file: Some(file), loaded })
    } else {
        Ok(LoadedSceneFile { file: None, loaded: scene::load_asset(path)? })
    }
}

/// Settings from defaults ← the first glTF camera's aspect ratio (the default height) ←
/// the scene file's `[render]` section.
pub fn settings_from_scene(
    file: Option<&SceneFile>,
    loaded: &LoadedScene,
) -> Result<RenderSettings, Error> {
    let mut s = RenderSettings::default();
    if let Some(c) = loaded.cameras.first() {
        if let Projection::Perspective { aspect: Some(ar), .. } = c.projection {
            if ar.is_finite() && ar > 0.0 {
                s.height = ((s.width as f32 / ar).round() as u32).max(1);
            }
        }
    }
    if let Some(f) = file {
        apply_render_section(&mut s, &f.render)?;
        if let Some(g) = &f.ground {
            if let Some(m) = &g.mode {
                s.ground.mode =
                    m.parse().map_err(|e| Error::Settings(format!("ground.mode: {e}")))?;
            }
            s.ground.height_m = g.height_m.or(s.ground.height_m);
            s.ground.albedo = g.albedo.unwrap_or(s.ground.albedo);
            s.ground.size_m = g.size_m.or(s.ground.size_m);
        }
    }
    Ok(s)
}

/// Apply a scene file's `[render]` section over `s` (each key given replaces the setting).
/// Errors name the key (`render.instancing: ...`).
pub fn apply_render_section(s: &mut RenderSettings, r: &RenderSection) -> Result<(), Error> {
    let bad = Error::Settings;
    if let Some(v) = r.width {
        s.width = v;
    }
    if let Some(v) = r.height {
        s.height = v;
    }
    if let Some(v) = r.spp {
        s.spp = v;
    }
    if let Some(v) = r.max_depth {
        s.max_depth = v;
    }
    if let Some(v) = r.seed {
        s.seed = v;
    }
    if let Some(t) = r.tone_map {
        use crate::scene::scene_file::ToneMap as Named;
        s.tone_map = match t {
            Named::Clamp => ToneMap::Clamp,
            Named::Reinhard => ToneMap::Reinhard { white: f32::INFINITY },
            Named::Aces => ToneMap::Aces,
            Named::KhronosNeutral => ToneMap::KhronosPbrNeutral,
        };
    }
    if let Some(ev) = r.exposure {
        s.exposure = Exposure::Relative(ev);
    }
    if let Some(ev) = r.exposure_abs {
        s.exposure = Exposure::Manual(ev);
    }
    if let Some(n) = r.max_volume_events {
        s.max_volume_events = n;
    }
    if let Some(b) = r.background {
        s.background = Some(b);
    }
    if let Some(u) = &r.emissive_units {
        s.emissive_units = Some(u.parse().map_err(|e| bad(format!("render.emissive_units: {e}")))?);
    }
    if let Some(i) = &r.instancing {
        s.instancing = i.parse().map_err(|e: String| bad(format!("render.instancing: {e}")))?;
    }
    if let Some(v) = &r.light_sampler {
        s.light_sampler =
            parse_light_sampler(v).map_err(|e| bad(format!("render.light_sampler: {e}")))?;
    }
    if let Some(t) = r.transparent {
        s.transparent = Some(t);
    }
    Ok(())
}

/// A `--light-sampler` / `render.light_sampler` value: `bvh`, `power` or `uniform`.
pub fn parse_light_sampler(v: &str) -> Result<crate::lights::LightSampler, String> {
    crate::lights::LightSampler::from_name(v.trim())
        .ok_or_else(|| format!("`{v}` is not a light sampler (expected bvh, power or uniform)"))
}

/// The scene file's `[camera]` as a look-at camera (it overrides asset cameras), if given.
pub fn camera_from_scene_file(file: &SceneFile) -> Option<Camera> {
    let c = file.camera.as_ref()?;
    let up = c.up.map(Vec3::from).unwrap_or(Vec3::Y);
    let yfov = c.yfov_deg.unwrap_or(40.0).to_radians();
    let mut cam = Camera::look_at(Vec3::from(c.position), Vec3::from(c.look_at), up, yfov);
    cam.source = "scene file [camera]".into();
    Some(cam)
}

/// The lens keys of the scene file's `[camera]` (projection, aperture, focus distance: the
/// `look_at` distance unless given); defaults without a `[camera]`.
pub fn camera_options_from_scene_file(file: &SceneFile) -> CameraOptions {
    let mut o = CameraOptions::default();
    if let Some(c) = &file.camera {
        let l = c.lens_options();
        o.equirect = l.equirect;
        o.aperture = l.aperture;
        o.focus_distance_m = Some(l.focus_distance_m);
    }
    o
}

/// Insert what a scene file's `[camera]` says into `world` ([`CameraOverride`], and
/// [`CameraOptions`] when they differ from the defaults).
pub fn insert_camera_resources(world: &mut World, camera: Option<Camera>, options: CameraOptions) {
    if let Some(c) = camera {
        world.insert_resource(CameraOverride(c));
    }
    if options != CameraOptions::default() {
        world.insert_resource(options);
    }
}

/// Load stage helper for [`Renderer::set_scene_file`](super::Renderer::set_scene_file): a
/// bare asset loads as it is; a `.toml` also applies `[render]` over the world's settings
/// (then re-validated) and `[camera]`.
pub(super) fn load_into_world(
    world: &mut World,
    path: &std::path::Path,
) -> Result<LoadedScene, Error> {
    let LoadedSceneFile { file, loaded } = load_scene_or_asset(path)?;
    if let Some(f) = &file {
        let mut settings = world.resource_mut::<RenderSettings>();
        apply_render_section(&mut settings, &f.render)?;
        settings.validate().map_err(Error::Settings)?;
        insert_camera_resources(
            world,
            camera_from_scene_file(f),
            camera_options_from_scene_file(f),
        );
    }
    Ok(loaded)
}

/// Media queued by [`add_fog`] / [`add_fog_medium`], added to the scene's media in Load
/// (after the scene's own).
#[derive(Resource, Debug, Default, Clone)]
pub struct PendingFog(pub Vec<MediumDesc>);

/// `--fog SPEC`: parse a fog spec (`visibility=300m`, `sigma_s=0.02,g=0.7`, ... see
/// [`parse_fog_spec`](crate::scene::parse_fog_spec)) and queue the medium for the scene.
/// Call before [`Renderer::run`](super::Renderer::run) (Load adds it). A fog without
/// `min`/`max` fills a box around the scene and the camera (10 % margin) rather than all
/// space, which would extinguish the sun and sky completely; a note gives the box.
pub fn add_fog(world: &mut World, spec: &str) -> Result<(), Error> {
    let m = scene::parse_fog_spec(spec).map_err(Error::Settings)?;
    add_fog_medium(world, m);
    Ok(())
}

/// [`add_fog`] with the medium already described.
pub fn add_fog_medium(world: &mut World, medium: MediumDesc) {
    world.get_resource_or_insert_with(PendingFog::default).0.push(medium);
}

/// Load: move the queued fog media into the scene's media; unbounded ones are marked to fit
/// the scene ([`FitMediaToScene`]).
pub(super) fn spawn_pending_fog(world: &mut World) {
    let Some(PendingFog(fog)) = world.remove_resource::<PendingFog>() else { return };
    if fog.is_empty() {
        return;
    }
    let mut fit = Vec::new();
    {
        let mut media = world.get_resource_or_insert_with(SceneMedia::default);
        for m in fog {
            if matches!(m.bounds, scene::BoundsDesc::Infinite) {
                fit.push(media.0.len());
            }
            media.0.push(m);
        }
    }
    world.get_resource_or_insert_with(FitMediaToScene::default).0.extend(fit);
}
