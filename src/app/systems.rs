//! The built-in systems of each stage. They are thin: each unpacks resources, calls a
//! plain-Rust domain function, and stores the result as a resource.

use bevy_ecs::name::Name;
use bevy_ecs::prelude::*;
use glam::Vec3;

use super::components::*;
use super::effects::{Effects, MediumEffect};
use super::settings::RenderSettings;
use crate::Error;
use crate::accel::{Placement, SceneGeometry};
use crate::camera::{Camera, CameraProjection};
use crate::film::{Film, develop_with_scale, exposure_scale_masked, write_exr, write_png};
use crate::integrator::{PathSettings, SceneView, render_pass};
use crate::lights::LightSet;
use crate::material::{EmissiveUnits, MaterialTable, NITS_TO_RADIANCE};
use crate::scene::{AlphaMode, Light, LightKind, LoadedScene, Projection};

/// Illuminance of the default sun added to scenes without any light, lux (a clear-sky
/// direct sun is about 100 klux).
pub const DEFAULT_SUN_LUX: f32 = 100_000.0;

pub use super::pool::WorkerPool;

/// Load: turn the [`SceneSource`] into entities and resources (a `.toml` file also applies
/// its `[render]` and `[camera]`), then add the fog queued by [`add_fog`](super::add_fog).
pub fn load_scene(world: &mut World) {
    if let Some(source) = world.remove_resource::<SceneSource>() {
        let loaded = match source {
            SceneSource::File(path) => match super::scene_setup::load_into_world(world, &path) {
                Ok(s) => s,
                Err(e) => {
                    world.insert_resource(PipelineError(e));
                    return;
                }
            },
            SceneSource::Loaded(s) => *s,
        };
        spawn_scene(world, loaded);
    }
    super::scene_setup::spawn_pending_fog(world);
}

/// Spawn the entities of a loaded scene.
pub fn spawn_scene(world: &mut World, scene: LoadedScene) {
    let LoadedScene { meshes, shapes, materials, textures, lights, cameras, media, sky, sun, info } =
        scene;
    world.insert_resource(SceneSky { sky, sun });
    world.insert_resource(SceneMedia(media));
    for m in meshes {
        world.spawn((Mesh(m.mesh), Transform(m.transform), Name::new(m.node_name)));
    }
    for sh in shapes {
        let name = Name::new(sh.name.clone());
        world.spawn((Shape(sh), name));
    }
    for l in lights {
        let name = Name::new(l.name.clone());
        world.spawn((PunctualLight(l), name));
    }
    for c in cameras {
        let name = Name::new(c.name.clone());
        world.spawn((SceneCamera(c), name));
    }
    let mut existing = world.get_resource_or_insert_with(SceneMaterials::default);
    // Appending would need index rebasing; spawn_scene is called once per render.
    existing.materials = materials;
    existing.textures = textures;
    let mut report = world.get_resource_or_insert_with(LoadReport::default);
    report.0 = info;
}

/// Build: pack triangles into the BVH and materials into the shading table.
pub fn build_geometry(
    mut commands: Commands,
    meshes: Query<(&Mesh, &Transform)>,
    shapes: Query<&Shape>,
    materials: Option<ResMut<SceneMaterials>>,
    settings: Res<RenderSettings>,
    report: Option<Res<LoadReport>>,
) {
    let placements: Vec<Placement> =
        meshes.iter().map(|(m, t)| Placement { mesh: m.0.clone(), transform: t.0 }).collect();
    let shapes: Vec<crate::scene::ShapeInstance> = shapes.iter().map(|s| s.0.clone()).collect();
    let geometry = SceneGeometry::build_with(&placements, &shapes, settings.instancing);
    commands.insert_resource(Geometry(geometry));
    let (mut mats, texs) = match materials {
        Some(mut m) => (std::mem::take(&mut m.materials), std::mem::take(&mut m.textures)),
        None => (Vec::new(), Vec::new()),
    };
    // Emission into nits, per material: the file's units unless overridden.
    for m in &mut mats {
        let units = settings.emissive_units.unwrap_or(m.emissive_units);
        m.emissive = m.emissive.map(|c| c * units.to_nits());
        m.emissive_units = EmissiveUnits::Nits;
    }
    commands.insert_resource(Materials(MaterialTable::new(mats, texs, EmissiveUnits::Nits)));
    if let Some(rgb) = settings.background {
        let units = settings
            .background_units(&report.map(|r| r.0.emissive_units.clone()).unwrap_or_default());
        let film = Vec3::from(rgb) * units.to_nits() * NITS_TO_RADIANCE;
        commands.insert_resource(Background(film));
    }
}

/// Build: turn the scene's medium descriptions into trackable media.
///
/// A medium bounded by a mesh that is also drawn as an *opaque* surface is skipped: no path
/// can enter it, and tracking it would only cost time. Transmissive boundaries
/// (KHR_materials_volume glass) keep their interior medium.
pub fn build_media_system(
    mut commands: Commands,
    media: Option<Res<SceneMedia>>,
    meshes: Query<&Mesh>,
    materials: Option<Res<Materials>>,
    mut notes: ResMut<BuildNotes>,
    fit: Option<Res<FitMediaToScene>>,
    geometry: Res<Geometry>,
    camera: Res<ActiveCamera>,
) {
    let transmissive = |m: &crate::scene::MeshData| {
        materials.as_ref().is_some_and(|t| t.0.get(m.material).transmission > 0.0)
    };
    let drawn: std::collections::HashSet<*const crate::scene::MeshData> = meshes
        .iter()
        .filter(|m| !transmissive(&m.0))
        .map(|m| std::sync::Arc::as_ptr(&m.0))
        .collect();
    let mut descs = media.map(|m| m.0.clone()).unwrap_or_default();
    if let Some(fit) = fit {
        let (lo, hi) = geometry.0.bounds;
        if lo.cmple(hi).all() {
            let eye = camera.0.position();
            let (lo, hi) = (lo.min(eye), hi.max(eye));
            let margin = 0.1 * (hi - lo).length().max(1e-3);
            let (lo, hi) = (lo - Vec3::splat(margin), hi + Vec3::splat(margin));
            for &i in &fit.0 {
                if let Some(d) = descs.get_mut(i) {
                    if matches!(d.bounds, crate::scene::BoundsDesc::Infinite) {
                        d.bounds = crate::scene::BoundsDesc::Box {
                            transform: glam::Mat4::from_translation(0.5 * (lo + hi))
                                * glam::Mat4::from_scale(hi - lo),
                        };
                        notes.0.push(format!(
                            "medium '{}' fills the box {:?} .. {:?} m around the scene and the camera (give min/max to choose)",
                            d.name,
                            lo.to_array(),
                            hi.to_array()
                        ));
                    }
                }
            }
        }
    }
    descs.retain(|d| match &d.bounds {
        crate::scene::BoundsDesc::Mesh { mesh, .. }
            if drawn.contains(&std::sync::Arc::as_ptr(mesh)) =>
        {
            notes.0.push(format!(
                "medium '{}' skipped: its boundary is an opaque surface (no path can enter it)",
                d.name
            ));
            false
        }
        _ => true,
    });
    match crate::media::build_media(&descs, std::path::Path::new(".")) {
        Ok(set) => commands.insert_resource(Media(set)),
        Err(e) => {
            commands.insert_resource(Media::default());
            commands.insert_resource(PipelineError(Error::Media(e)));
        }
    }
}

/// Build: the sky model, its table and its sun. The first glTF directional light (Blender's
/// sun lamp) is the sun unless an explicit sun position is given: its direction drives the
/// sky's sun and it is not kept as a second light (`keep_sun_lamp` keeps it).
pub fn build_sky(
    mut commands: Commands,
    scene_sky: Option<Res<SceneSky>>,
    lights: Query<(Entity, &PunctualLight)>,
    settings: Res<RenderSettings>,
    mut notes: ResMut<BuildNotes>,
) {
    use crate::scene::{SkyModelDesc, SunPosition};
    use crate::sky::{PerezInput, SkyModelKind, SkyParams, SkyTable};
    let Some(ss) = scene_sky else { return };
    let (sky, sun) = (ss.sky.clone(), ss.sun.clone());
    if sky.is_none() && sun.is_none() {
        return;
    }
    let model = sky.as_ref().map_or(SkyModelDesc::HosekWilkie, |s| s.model.clone());
    let kind = match model {
        SkyModelDesc::None => return,
        SkyModelDesc::Uniform(rgb) => {
            // An explicit background (`--background`, `[render] background`) wins.
            if settings.background.is_none() {
                commands.insert_resource(Background(Vec3::from(rgb)));
            }
            let [r, g, b] = rgb.map(|c| crate::scene::round_sig(c, 3));
            let info = format!("uniform sky RGB ({r}, {g}, {b}) (film units)");
            commands.insert_resource(SkyInfo(Some(info)));
            return;
        }
        SkyModelDesc::EnvMap { path, scale, rotation_deg } => {
            build_envmap_sky(&mut commands, &path, scale, rotation_deg, sun.is_some(), &mut notes);
            return;
        }
        SkyModelDesc::Preetham => SkyModelKind::Preetham,
        SkyModelDesc::HosekWilkie => SkyModelKind::HosekWilkie,
        SkyModelDesc::Physical => {
            SkyModelKind::Physical { turbidity: sky.as_ref().and_then(|s| s.turbidity) }
        }
        SkyModelDesc::PerezClearness { epsilon, delta } => {
            SkyModelKind::Perez(PerezInput::ClearnessBrightness { epsilon, delta })
        }
        SkyModelDesc::PerezIrradiance { direct_normal_w_m2, diffuse_horizontal_w_m2 } => {
            SkyModelKind::Perez(PerezInput::Irradiance {
                direct_normal_w_m2,
                diffuse_horizontal_w_m2,
            })
        }
    };
    let mut params = SkyParams { model: kind, ..SkyParams::default() };
    if let Some(s) = &sky {
        if let Some(t) = s.turbidity {
            params.turbidity = t;
        }
        if let Some(a) = s.ground_albedo {
            params.ground_albedo = a;
        }
    }
    if let Some(d) = sun.as_ref().and_then(|s| s.angular_diameter_deg) {
        params.sun_angular_diameter_deg = d;
    }
    let lamp = lights
        .iter()
        .find(|(_, l)| matches!(l.0.kind, LightKind::Directional { .. }))
        .map(|(e, l)| (e, l.0.clone()));
    let mut source = "default position (elevation 20°, azimuth 0°)".to_string();
    match sun.as_ref().map(|s| &s.position) {
        Some(SunPosition::Angles { elevation_deg, azimuth_deg }) => {
            params.sun_elevation_deg = *elevation_deg;
            params.sun_azimuth_deg = *azimuth_deg;
            source = format!("elevation {elevation_deg}°, azimuth {azimuth_deg}°");
        }
        Some(SunPosition::Direction(d)) => {
            params = params.with_sun_direction(Vec3::from(*d));
            let [x, y, z] = d.map(|c| crate::scene::round_sig(c, 3));
            source = format!("direction ({x}, {y}, {z})");
        }
        Some(SunPosition::Geographic {
            year,
            month,
            day,
            hour_utc,
            latitude_deg,
            longitude_deg,
        }) => {
            let (e, a) = crate::sky::solar_position(
                *year,
                *month,
                *day,
                *hour_utc,
                *latitude_deg,
                *longitude_deg,
            );
            params.sun_elevation_deg = e as f32;
            params.sun_azimuth_deg = a as f32;
            source = format!(
                "{year}-{month:02}-{day:02} {hour_utc:.2} h UTC at {latitude_deg}°, {longitude_deg}°: elevation {e:.2}°"
            );
        }
        None => {
            if let Some((_, l)) = &lamp {
                params = params.with_sun_direction(-l.direction);
                source = format!("from directional light '{}'", l.name);
            }
        }
    }
    if let Some((e, l)) = &lamp {
        if !settings.keep_sun_lamp {
            commands.entity(*e).despawn();
            notes.0.push(format!(
                "directional light '{}' is the sky's sun: not added as a second light (--keep-sun-lamp keeps it)",
                l.name
            ));
        }
    }
    let (model, sun_disc) = params.build();
    if model.clamped() {
        notes.0.push(format!(
            "sky parameters outside the {} model's valid range were clamped",
            model.name()
        ));
    }
    let (w, h) = settings.sky_table;
    let table = SkyTable::new(&model, w, h);
    let enabled = sun.as_ref().is_none_or(|s| s.enabled);
    let with_sun = enabled && sun_disc.is_visible();
    let turbidity = match params.model {
        SkyModelKind::Physical { turbidity: None } => "Bruneton's aerosols".to_string(),
        SkyModelKind::Physical { turbidity: Some(t) } => t.to_string(),
        _ => params.turbidity.to_string(),
    };
    commands.insert_resource(SkyInfo(Some(format!(
        "{} sky (turbidity {}, ground albedo {}), table {}×{}, sun {}{}",
        model.name(),
        turbidity,
        params.ground_albedo,
        table.width(),
        table.height(),
        source,
        if with_sun { "" } else { " (no sun disc)" }
    ))));
    commands.insert_resource(PendingSky(Some(crate::lights::SkyLight {
        table,
        sun: with_sun.then_some(sun_disc),
    })));
}

/// The envmap branch of [`build_sky`]: load the map into a sky table (no sun light: the
/// map's own bright texels are the sun; directional lights stay lights).
fn build_envmap_sky(
    commands: &mut Commands,
    path: &std::path::Path,
    scale: f32,
    rotation_deg: f32,
    scene_has_sun: bool,
    notes: &mut BuildNotes,
) {
    match crate::sky::load_envmap(path, scale, rotation_deg) {
        Ok((table, stats)) => {
            if stats.table_size != stats.source_size {
                notes.0.push(format!(
                    "environment map {} box-filtered from {}×{} to {}×{} texels",
                    path.display(),
                    stats.source_size.0,
                    stats.source_size.1,
                    stats.table_size.0,
                    stats.table_size.1
                ));
            }
            if stats.desaturated > 0 {
                notes.0.push(format!(
                    "environment map {}: {} out-of-gamut texels (a negative component) were desaturated towards their luminance",
                    path.display(),
                    stats.desaturated
                ));
            }
            if scene_has_sun {
                notes.0.push(
                    "the scene's sun is not used: the environment map carries its own".into(),
                );
            }
            commands.insert_resource(SkyInfo(Some(format!(
                "environment map {} ({}×{}, scale {scale}, rotation {rotation_deg}°)",
                path.display(),
                stats.table_size.0,
                stats.table_size.1
            ))));
            commands
                .insert_resource(PendingSky(Some(crate::lights::SkyLight { table, sun: None })));
        }
        Err(e) => commands.insert_resource(PipelineError(Error::EnvMap(e))),
    }
}

/// Build: choose the camera: an explicit override, else the first camera of the scene,
/// else one that frames the geometry; then apply [`CameraOptions`] (projection, lens).
///
/// A glTF perspective camera keeps its vertical field of view `yfov` whatever the image
/// aspect; the horizontal field of view follows the image (`2·atan(aspect·tan(yfov/2))`).
/// Its `aspectRatio` only sets the default image height (`brume render`); when the image
/// aspect differs from it, a note says so (the view is then wider or narrower than the
/// author's, never stretched).
pub fn choose_camera(
    mut commands: Commands,
    over: Option<Res<CameraOverride>>,
    options: Option<Res<CameraOptions>>,
    cameras: Query<&SceneCamera>,
    geometry: Res<Geometry>,
    settings: Res<RenderSettings>,
    mut notes: ResMut<BuildNotes>,
    look: Option<Res<super::DefaultLook>>,
) {
    let aspect = settings.width as f32 / settings.height as f32;
    let mut camera = if let Some(c) = over {
        c.0.clone()
    } else if let Some(c) = cameras.iter().next() {
        let projection = match c.0.projection {
            Projection::Perspective { yfov_rad: yfov, aspect: Some(a) } => {
                if (a / aspect - 1.0).abs() > 1e-3 {
                    notes.0.push(format!(
                        "camera '{}': its aspect ratio {a:.4} differs from the image's {aspect:.4}: the vertical field of view {:.2}° is kept, the horizontal one follows the image",
                        c.0.name,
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
            transform: c.0.transform,
            projection,
            source: format!("scene camera '{}'", c.0.name),
            lens: None,
        }
    } else {
        // An added ground is not part of the asset: frame what was loaded.
        let added = look.as_ref().filter(|l| l.ground.is_some()).and_then(|l| l.asset_bounds);
        let (lo, hi) = added.unwrap_or(geometry.0.bounds);
        Camera::frame_bounds(lo, hi, aspect)
    };
    if let Some(o) = options {
        apply_camera_options(&mut camera, &o, &geometry.0, &mut notes);
    }
    commands.insert_resource(ActiveCamera(camera));
}

/// Apply `--camera` / `--aperture` / `--focus-distance` (and their scene-file keys).
fn apply_camera_options(
    camera: &mut Camera,
    o: &CameraOptions,
    geometry: &SceneGeometry,
    notes: &mut BuildNotes,
) {
    if o.equirect {
        camera.projection = CameraProjection::Equirectangular;
        camera.source.push_str(", equirectangular (lat-long, world axes)");
        if o.aperture.is_some() {
            notes.0.push("the equirectangular camera has no lens: --aperture is ignored".into());
        }
        return;
    }
    let Some(aperture) = o.aperture else { return };
    let radius = match aperture.radius_m(&camera.projection) {
        Ok(r) => r,
        Err(m) => {
            notes.0.push(format!("depth of field off: {m}"));
            return;
        }
    };
    if radius.is_nan() || radius <= 0.0 {
        return;
    }
    let (focus, how) = match o.focus_distance_m {
        Some(d) => (d, "given"),
        None => {
            // Autofocus: the first surface along the centre (pinhole) ray; the centre ray
            // runs along the camera axis, so t is the focus-plane distance.
            let mut c = camera.clone();
            c.lens = None;
            let (w, h) = (1000, 1000);
            let ray = c.generate_ray(glam::Vec2::new(500.0, 500.0), w, h);
            match geometry.intersect(&ray) {
                Some(hit) if hit.t.is_finite() && hit.t > 0.0 => {
                    (hit.t, "autofocus on the centre pixel")
                }
                _ => (f32::INFINITY, "autofocus: nothing under the centre pixel"),
            }
        }
    };
    camera.lens = Some(crate::camera::ThinLens { radius_m: radius, focus_distance_m: focus });
    notes.0.push(format!(
        "depth of field: aperture radius {:.2} mm, focus distance {focus:.3} m ({how})",
        radius * 1e3
    ));
}

/// Build: gather lights; add the default sun when the scene has no light at all.
pub fn build_lights(
    mut commands: Commands,
    lights: Query<&PunctualLight>,
    geometry: Res<Geometry>,
    materials: Res<Materials>,
    background: Option<Res<Background>>,
    camera: Res<ActiveCamera>,
    mut notes: ResMut<BuildNotes>,
    pending_sky: Option<ResMut<PendingSky>>,
    settings: Res<RenderSettings>,
) {
    let mut punctual: Vec<Light> = lights.iter().map(|l| l.0.clone()).collect();
    let bg = background.map(|b| b.0);
    let sky = pending_sky.and_then(|mut p| p.0.take());
    let has_sky = sky.is_some();
    let mut set = LightSet::build_with_sampler(
        &punctual,
        &geometry.0,
        &materials.0,
        bg,
        sky,
        settings.light_sampler,
    );
    if !has_sky && needs_default_light(&set, &geometry.0, &materials.0) {
        // A sun from above and behind the camera (and a little to its right).
        let cam = &camera.0;
        let back = -cam.forward();
        let right = cam.transform.x_axis.truncate().normalize_or(Vec3::X);
        let to_sun = (back + Vec3::Y * 1.5 + right * 0.5).normalize_or(Vec3::Y);
        punctual.push(Light {
            name: "default sun".into(),
            kind: LightKind::Directional { illuminance: DEFAULT_SUN_LUX },
            color: [1.0; 3],
            position: Vec3::ZERO,
            direction: -to_sun,
            range_m: None,
        });
        notes.0.push(format!(
            "no light in the scene: added the default sun ({DEFAULT_SUN_LUX} lux from above-behind the camera)"
        ));
        set = LightSet::build_with_sampler(
            &punctual,
            &geometry.0,
            &materials.0,
            bg,
            None,
            settings.light_sampler,
        );
    }
    commands.insert_resource(Lights(set));
}

/// The default sun is added when nothing lights the scene: no punctual light, no
/// background, and no emitter with an untextured emission. Emission maps (screens, LEDs,
/// the DamagedHelmet's visor) decorate an asset; they are not meant to light it, so a scene
/// whose only emitters are textured still gets the sun. A scene lit by plain emissive
/// surfaces (a Cornell box's ceiling lamp) does not.
fn needs_default_light(
    set: &LightSet,
    geometry: &SceneGeometry,
    materials: &MaterialTable,
) -> bool {
    use crate::lights::Light;
    let lit_by_lights = !set.lights().iter().all(|l| {
        let material = match *l {
            Light::Triangle { inst, tri } if inst != crate::accel::NO_INSTANCE => {
                geometry.prototype_material(geometry.instance_prototype(inst), tri)
            }
            Light::Triangle { tri: prim, .. }
            | Light::TrianglePair { tris: [prim, _], .. }
            | Light::Sphere { prim, .. }
            | Light::Disc { prim, .. } => geometry.prim_material(prim),
            _ => return false,
        };
        materials.get(material).emissive_texture.is_some()
    });
    // Emissive analytic shapes other than spheres (boxes, discs, planes, height fields) are
    // not light-sampled, but they light the scene through BSDF sampling all the same.
    let lit_by_shapes = (0..geometry.prim_count() as u32).any(|i| {
        matches!(geometry.prim(i), crate::accel::Prim::Shape(_)) && {
            let id = geometry.prim_material(i);
            materials.is_emissive(id) && materials.get(id).emissive_texture.is_none()
        }
    });
    !lit_by_lights && !lit_by_shapes
}

/// Build: record the effects and allocate the film.
pub fn finish_build(
    mut commands: Commands,
    geometry: Res<Geometry>,
    materials: Res<Materials>,
    lights: Res<Lights>,
    punctual: Query<&PunctualLight>,
    background: Option<Res<Background>>,
    notes: Res<BuildNotes>,
    settings: Res<RenderSettings>,
    media: Res<Media>,
    sky_info: Option<Res<SkyInfo>>,
    look: Option<Res<super::DefaultLook>>,
) {
    let g = &geometry.0;
    let default_sky = look.as_ref().is_some_and(|l| l.sky);
    let mut used = vec![false; materials.0.materials.len()];
    for m in g.materials_used() {
        if let Some(u) = used.get_mut(m as usize) {
            *u = true;
        }
    }
    let used_mats = || materials.0.materials.iter().zip(&used).filter(|(_, u)| **u).map(|(m, _)| m);
    let effects = Effects {
        triangles: !g.is_empty(),
        punctual_lights: lights
            .0
            .lights()
            .iter()
            .filter(|l| {
                matches!(
                    l,
                    crate::lights::Light::Directional { .. }
                        | crate::lights::Light::Point { .. }
                        | crate::lights::Light::Spot { .. }
                )
            })
            .count(),
        emissive_triangles: lights.0.emissive_triangle_count(),
        instances: g.instance_count(),
        shapes: g.shape_count(),
        emissive_spheres: lights.0.emissive_sphere_count(),
        background: background.is_some_and(|b| b.0.max_element() > 0.0),
        textures: used_mats().any(|m| {
            m.base_color_texture.is_some()
                || m.metallic_roughness_texture.is_some()
                || m.normal_texture.is_some()
                || m.emissive_texture.is_some()
                || m.specular_texture.is_some()
                || m.specular_color_texture.is_some()
        }),
        normal_maps: used_mats().any(|m| m.normal_texture.is_some()),
        alpha: used_mats().any(|m| m.alpha_mode != AlphaMode::Opaque),
        glossy: used_mats().any(|m| m.metallic > 0.0 || m.specular_factor > 0.0),
        unlit: used_mats().any(|m| m.unlit),
        default_light: default_sky
            || (punctual.iter().next().is_none()
                && notes.0.iter().any(|n| n.contains("default sun"))),
        default_sky,
        ground: look.as_ref().and_then(|l| l.ground).map(|g| {
            format!(
                "{} (albedo {}) at height {} m",
                g.describe_shape(),
                g.albedo,
                crate::scene::round_sig(g.height_m, 4)
            )
        }),
        media: media
            .0
            .media()
            .iter()
            .map(|m| MediumEffect {
                name: m.name.clone(),
                kind: m.kind_name(),
                estimator: m.estimator(),
            })
            .collect(),
        chromatic_media: media.0.is_chromatic(),
        equiangular: settings.equiangular
            && !media.0.is_empty()
            && !media.0.has_grid()
            && lights.0.has_positional(),
        lamp_guiding: settings.lamp_guiding
            && !media.0.is_empty()
            && lights.0.nearest_lamp(glam::Vec3::ZERO).is_some(),
        volume_budget: settings.max_volume_events,
        light_sampler: lights.0.sampler_description(),
        sky: sky_info.and_then(|s| s.0.clone()).map(|s| {
            if default_sky { format!("default daylight sky (the scene has none): {s}") } else { s }
        }),
    };
    commands.insert_resource(effects);
    commands.insert_resource(FilmBuffer(Film::new(settings.width, settings.height)));
    // Passes of about 2^18 samples: each pass ends at a barrier where threads wait for the
    // slowest row, so tiny passes waste cores on small images; the result does not depend
    // on the pass size (per-sample seeding).
    let pixels = (settings.width as u64 * settings.height as u64).max(1);
    let per_pass = (262_144 / pixels).clamp(1, 16) as u32;
    commands.insert_resource(RenderProgress { next_pass_samples: per_pass, ..Default::default() });
}

/// Render: trace one pass into the film.
pub fn trace_pass(
    mut film: ResMut<FilmBuffer>,
    mut progress: ResMut<RenderProgress>,
    geometry: Res<Geometry>,
    materials: Res<Materials>,
    lights: Res<Lights>,
    media: Res<Media>,
    camera: Res<ActiveCamera>,
    settings: Res<RenderSettings>,
    pool: Option<Res<WorkerPool>>,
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
        media: &media.0,
    };
    let path = PathSettings {
        max_depth: settings.max_depth,
        max_volume_events: settings.max_volume_events,
        equiangular: settings.equiangular,
        lamp_guiding: settings.lamp_guiding,
    };
    let first = progress.samples_done;
    let film = &mut film.0;
    let wavelengths = settings.wavelengths_per_path;
    let mut run =
        || render_pass(film, &view, &camera.0, &path, settings.seed, first, count, wavelengths);
    let stats = match pool {
        Some(p) => p.0.install(run),
        None => run(),
    };
    progress.rays += stats.rays;
    progress.capped_walks += stats.capped_walks;
    progress.samples_done += count;
    progress.passes += 1;
}

/// Develop: film → linear Rec.709.
pub fn resolve_film(mut commands: Commands, film: Res<FilmBuffer>) {
    commands.insert_resource(DevelopedImage {
        width: film.0.width(),
        height: film.0.height(),
        linear: film.0.to_linear_srgb(),
        display: Vec::new(),
        exposure_scale: 1.0,
    });
}

/// Develop (exposure set): meter the exposure on the resolved image, before
/// post-processing. Automatic exposure (and `--exposure`'s offset from it) is measured over
/// the pixels of [`super::ExposureMask`] (surfaces, not background or sky) when it is
/// present (scenes with the default look), else over the whole frame.
pub fn meter_exposure(
    mut image: ResMut<DevelopedImage>,
    settings: Res<RenderSettings>,
    mask: Option<Res<super::ExposureMask>>,
) {
    let mask = mask.as_ref().map(|m| m.0.as_slice());
    image.exposure_scale = exposure_scale_masked(&image.linear, mask, settings.exposure);
}

/// Develop: tone map and OETF with the metered exposure.
pub fn tone_map_image(mut image: ResMut<DevelopedImage>, settings: Res<RenderSettings>) {
    image.display = develop_with_scale(&image.linear, image.exposure_scale, settings.tone_map);
}

/// Output: write the EXR and the PNG (each atomically).
pub fn write_outputs(
    mut commands: Commands,
    image: Res<DevelopedImage>,
    settings: Res<RenderSettings>,
) {
    if let Some(p) = &settings.exr {
        if let Err(e) = write_exr(p, image.width, image.height, &image.linear) {
            commands.insert_resource(PipelineError(Error::Output(e)));
            return;
        }
    }
    if let Some(p) = &settings.png {
        if let Err(e) = write_png(p, image.width, image.height, &image.display) {
            commands.insert_resource(PipelineError(Error::Output(e)));
        }
    }
}
