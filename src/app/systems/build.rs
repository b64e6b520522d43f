//! Build: the scene's entities and descriptions → the packed resources the Render stage
//! borrows. One system per [`BuildSystems`](super::super::BuildSystems) set (the default
//! look, `look.rs`, runs at the start of Geometry and, when a light came late, of Lights).

use std::collections::HashSet;
use std::sync::Arc;

use bevy_ecs::prelude::*;
use glam::Vec3;

use super::super::components::*;
use super::super::effects::{Effects, EffectsInputs};
use super::super::look::DefaultLook;
use super::super::settings::RenderSettings;
use super::super::stage_error::BuildError;
use crate::accel::{Placement, SceneGeometry};
use crate::camera::{Camera, CameraProjection, LensOptions, apply_lens_options};
use crate::film::Film;
use crate::lights::{SceneLightsRequest, SkyLight, build_scene_lights};
use crate::material::{MaterialTable, NITS_TO_RADIANCE};
use crate::media::{SceneMediaRequest, build_scene_media};
use crate::scene::{CameraDesc, LightKind, MeshData, Projection, ShapeInstance};
use crate::sky::{AssembledSky, SkyRequest, assemble_sky};

/// Geometry: pack triangles and shapes into the BVH.
pub fn build_geometry(
    mut commands: Commands,
    meshes: Query<(&Mesh, &Transform)>,
    shapes: Query<&Shape>,
    settings: Res<RenderSettings>,
) {
    let placements: Vec<Placement> =
        meshes.iter().map(|(m, t)| Placement { mesh: m.0.clone(), transform: t.0 }).collect();
    let shapes: Vec<ShapeInstance> = shapes.iter().map(|s| s.0.clone()).collect();
    let geometry = SceneGeometry::build_with(&placements, &shapes, settings.instancing);
    commands.insert_resource(Geometry(geometry));
}

/// Materials: the shading table (emission in nits: the file's units unless
/// `--emissive-units` overrides them) and the explicit background.
pub fn build_materials(
    mut commands: Commands,
    materials: Option<ResMut<SceneMaterials>>,
    settings: Res<RenderSettings>,
    report: Option<Res<LoadReport>>,
) {
    let (mats, texs) = match materials {
        Some(mut m) => (std::mem::take(&mut m.materials), std::mem::take(&mut m.textures)),
        None => (Vec::new(), Vec::new()),
    };
    let table = MaterialTable::in_nits(mats, texs, settings.emissive_units);
    commands.insert_resource(Materials(table));
    if let Some(rgb) = settings.background {
        let units = settings
            .background_units(&report.map(|r| r.0.emissive_units.clone()).unwrap_or_default());
        let film = Vec3::from(rgb) * units.to_nits() * NITS_TO_RADIANCE;
        commands.insert_resource(Background(film));
    }
}

/// Camera: an explicit override, else the first camera of the scene, else one that frames
/// the asset; then [`CameraOptions`] (projection, lens; autofocus on the geometry).
///
/// A glTF perspective camera keeps its vertical field of view `yfov` whatever the image
/// aspect; the horizontal field of view follows the image (`2·atan(aspect·tan(yfov/2))`).
/// Its `aspectRatio` only sets the default image height (`brume render`); when the image
/// aspect differs from it, a note says so (the view is then wider or narrower than the
/// author's, never stretched).
#[allow(clippy::too_many_arguments)]
pub fn choose_camera(
    mut commands: Commands,
    over: Option<Res<CameraOverride>>,
    options: Option<Res<CameraOptions>>,
    cameras: Query<&SceneCamera>,
    geometry: Res<Geometry>,
    settings: Res<RenderSettings>,
    mut notes: ResMut<BuildNotes>,
    look: Option<Res<DefaultLook>>,
) {
    let aspect = settings.width as f32 / settings.height as f32;
    let mut camera = if let Some(c) = over {
        c.0.clone()
    } else if let Some(c) = cameras.iter().next() {
        scene_camera(&c.0, aspect, &mut notes)
    } else {
        // An added ground is not part of the asset: frame what was loaded.
        let added = look.as_ref().filter(|l| l.ground.is_some()).and_then(|l| l.asset_bounds);
        let (lo, hi) = added.unwrap_or(geometry.0.bounds);
        Camera::frame_bounds(lo, hi, aspect)
    };
    if let Some(o) = options {
        let lens = LensOptions {
            equirect: o.equirect,
            aperture: o.aperture,
            focus_distance_m: o.focus_distance_m,
        };
        let first_hit = |ray: &crate::geometry::Ray| geometry.0.intersect(ray).map(|h| h.t);
        notes.0.extend(apply_lens_options(&mut camera, &lens, first_hit));
    }
    commands.insert_resource(ActiveCamera(camera));
}

/// A scene (glTF) camera as the renderer's camera; a note when its aspect ratio differs
/// from the image's.
fn scene_camera(c: &CameraDesc, aspect: f32, notes: &mut BuildNotes) -> Camera {
    let projection = match c.projection {
        Projection::Perspective { yfov_rad: yfov, aspect: Some(a) } => {
            if (a / aspect - 1.0).abs() > 1e-3 {
                notes.0.push(format!(
                    "camera '{}': its aspect ratio {a:.4} differs from the image's {aspect:.4}: the vertical field of view {:.2}° is kept, the horizontal one follows the image",
                    c.name,
                    yfov.to_degrees()
                ));
            }
            CameraProjection::Perspective { yfov_rad: yfov }
        }
        Projection::Perspective { yfov_rad: yfov, aspect: None } => {
            CameraProjection::Perspective { yfov_rad: yfov }
        }
        Projection::Orthographic { ymag_m: ymag, .. } => {
            CameraProjection::Orthographic { ymag_m: ymag }
        }
    };
    Camera {
        transform: c.transform,
        projection,
        source: format!("scene camera '{}'", c.name),
        lens: None,
    }
}

/// Sky: the sky model, its table and its sun ([`assemble_sky`]) as the [`Sky`] resource; a
/// uniform sky becomes the [`Background`] unless one was given. The first directional light
/// becomes the sky's sun and is despawned, unless `keep_sun_lamp`.
pub fn build_sky(
    mut commands: Commands,
    scene_sky: Option<Res<SceneSky>>,
    lights: Query<(Entity, &PunctualLight)>,
    settings: Res<RenderSettings>,
    mut notes: ResMut<BuildNotes>,
) -> Result {
    let Some(ss) = scene_sky else { return Ok(()) };
    let lamp = lights.iter().find(|(_, l)| matches!(l.0.kind, LightKind::Directional { .. }));
    let assembly = assemble_sky(&SkyRequest {
        sky: ss.sky.as_ref(),
        sun: ss.sun.as_ref(),
        sun_lamp: lamp.map(|(_, l)| &l.0),
        keep_sun_lamp: settings.keep_sun_lamp,
        table_size: settings.sky_table,
    })
    .map_err(BuildError::EnvMap)?;
    if let (Some((e, _)), true) = (lamp, assembly.absorbs_sun_lamp) {
        commands.entity(e).despawn();
    }
    notes.0.extend(assembly.notes);
    let light = match assembly.sky {
        AssembledSky::None => return Ok(()),
        AssembledSky::Uniform(rgb) => {
            // An explicit background (`--background`, `[render] background`) wins.
            if settings.background.is_none() {
                commands.insert_resource(Background(rgb));
            }
            None
        }
        AssembledSky::Table { table, sun } => Some(SkyLight { table, sun }),
    };
    commands.insert_resource(Sky { light, description: assembly.description.unwrap_or_default() });
    Ok(())
}

/// Lights: the light sampler over the punctual lights, emitters, background and sky
/// ([`build_scene_lights`]); the default sun when nothing lights the scene ([`DefaultSun`]).
#[allow(clippy::too_many_arguments)]
pub fn build_lights(
    mut commands: Commands,
    lights: Query<&PunctualLight>,
    geometry: Res<Geometry>,
    materials: Res<Materials>,
    background: Option<Res<Background>>,
    camera: Res<ActiveCamera>,
    mut notes: ResMut<BuildNotes>,
    sky: Option<Res<Sky>>,
    settings: Res<RenderSettings>,
) {
    let punctual: Vec<crate::scene::Light> = lights.iter().map(|l| l.0.clone()).collect();
    let built = build_scene_lights(SceneLightsRequest {
        punctual: &punctual,
        geometry: &geometry.0,
        materials: &materials.0,
        background: background.map(|b| b.0),
        sky: sky.and_then(|s| s.light.clone()),
        sampler: settings.light_sampler,
        camera_to_world: camera.0.transform,
    });
    if let Some(sun) = built.default_sun {
        notes.0.push(format!(
            "no light in the scene: added the default sun ({} lux from above-behind the camera)",
            crate::lights::DEFAULT_SUN_LUX
        ));
        commands.insert_resource(DefaultSun(sun));
    }
    commands.insert_resource(Lights(built.set));
}

/// Media: the scene's medium descriptions → trackable media ([`build_scene_media`]): an
/// unbounded `--fog` fills a box around the scene and the camera, and a medium bounded by
/// a mesh that is also drawn as an *opaque* surface is skipped (no path can enter it;
/// transmissive boundaries, KHR_materials_volume glass, keep their medium).
#[allow(clippy::too_many_arguments)]
pub fn build_media(
    mut commands: Commands,
    media: Option<Res<SceneMedia>>,
    meshes: Query<&Mesh>,
    materials: Option<Res<Materials>>,
    mut notes: ResMut<BuildNotes>,
    fit: Option<Res<FitMediaToScene>>,
    geometry: Res<Geometry>,
    camera: Res<ActiveCamera>,
) -> Result {
    let transmissive =
        |m: &MeshData| materials.as_ref().is_some_and(|t| t.0.get(m.material).transmission > 0.0);
    let drawn: HashSet<*const MeshData> =
        meshes.iter().filter(|m| !transmissive(&m.0)).map(|m| Arc::as_ptr(&m.0)).collect();
    let drawn_opaque = |mesh: &Arc<MeshData>| drawn.contains(&Arc::as_ptr(mesh));
    let request = SceneMediaRequest {
        descs: media.as_ref().map_or(&[], |m| m.0.as_slice()),
        fit: fit.as_ref().map_or(&[], |f| f.0.as_slice()),
        scene_bounds: geometry.0.bounds,
        eye: camera.0.position(),
        drawn_opaque: &drawn_opaque,
    };
    match build_scene_media(&request) {
        Ok((set, media_notes)) => {
            notes.0.extend(media_notes);
            commands.insert_resource(Media(set));
            Ok(())
        }
        Err(e) => {
            commands.insert_resource(Media::default());
            Err(BuildError::Media(e).into())
        }
    }
}

/// Film: record the [`Effects`] (what the render simulates; the Render stage reads it)
/// and allocate the film.
#[allow(clippy::too_many_arguments)]
pub fn finish_build(
    mut commands: Commands,
    geometry: Res<Geometry>,
    materials: Res<Materials>,
    lights: Res<Lights>,
    background: Option<Res<Background>>,
    settings: Res<RenderSettings>,
    media: Res<Media>,
    sky: Option<Res<Sky>>,
    look: Option<Res<DefaultLook>>,
    default_sun: Option<Res<DefaultSun>>,
    mut notes: ResMut<BuildNotes>,
) {
    let effects = Effects::record(&EffectsInputs {
        geometry: &geometry.0,
        materials: &materials.0,
        lights: &lights.0,
        background: background.map(|b| b.0),
        settings: &settings,
        media: &media.0,
        sky: sky.as_ref().map(|s| s.description.as_str()),
        look: look.as_deref(),
        default_sun: default_sun.is_some(),
    });
    if effects.transparent_auto {
        notes.0.push(
            "shadow catcher under a sky that is black below the horizon: the film is \
             transparent (background α 0, the catcher a shadow matte, RGBA EXR and PNG; \
             --transparent=false for an opaque film)"
                .into(),
        );
    }
    commands.insert_resource(effects);
    commands.insert_resource(FilmBuffer(Film::new(settings.width, settings.height)));
    // Passes of about 2^18 samples: each pass ends at a barrier where threads wait for the
    // slowest row, so tiny passes waste cores on small images; the result does not depend
    // on the pass size (per-sample seeding).
    let pixels = (settings.width as u64 * settings.height as u64).max(1);
    let per_pass = (262_144 / pixels).clamp(1, 16) as u32;
    commands.insert_resource(RenderProgress { next_pass_samples: per_pass, ..Default::default() });
}
