//! The default look of a *bare* asset (a model with no light, no sky and no background, as
//! a glTF viewer or Blender's look-dev mode shows it): a daylight Hošek–Wilkie sky with its
//! sun, and a grey ground under the model that catches its shadow.
//!
//! The rule (also in `docs/scene-files.md`, "Defaults for bare assets"; the bare-scene test and the
//! sun's placement are [`crate::lights::is_bare`] and
//! [`crate::lights::default_sun_direction`]; this file does the ECS side):
//! * A scene is *bare* when it has no punctual light, no sky and no sun (scene file,
//!   glTF extras or flags), no background, and no surface with an untextured emission
//!   (textured emission — screens, the DamagedHelmet's visor — decorates, it does not light).
//! * A bare scene gets the default sky: Hošek–Wilkie, turbidity 3, ground albedo 0.3, its sun
//!   placed as the old default sun was (above, behind and a little right of the camera).
//!   `--sky none` opts out (the asset is then lit by the default sun alone, on black).
//! * The ground ([`GroundMode`]): `auto` (default) adds it exactly when the default sky is
//!   added; `on` adds it to any scene; `off` never; `shadow-catcher` adds it to any scene
//!   as a shadow catcher (the camera sees only the shadows on it, over what is behind it;
//!   `integrator/catcher.rs`). It is a Lambertian surface (normal +Y) 0.1 % of the asset's
//!   size below the bottom of its bounds, [`DEFAULT_GROUND_ALBEDO`] grey, infinite (a
//!   plane: its horizon meets the sky's) unless a size is given (then a disc of that
//!   diameter centred under the asset). The camera frames the asset, not the ground.

use bevy_ecs::name::Name;
use bevy_ecs::prelude::*;
use glam::{Mat4, Vec3};

use super::components::*;
pub use super::ground::{DEFAULT_GROUND_ALBEDO, GroundMode, GroundSettings};
use super::settings::RenderSettings;
use crate::camera::Camera;
use crate::lights::{SceneLighting, default_sun_direction, has_plain_emission, is_bare};
use crate::scene::{Material, ShapeInstance, ShapeKind, SunDesc, SunPosition};

/// Marks the ground entity the Build stage's default-look system spawns.
#[derive(Component, Debug, Clone, Copy)]
pub struct GroundMarker;

/// What the Build stage's default-look system added (absent: the scene is not bare and
/// no ground was asked for).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct DefaultLook {
    /// The default sky and sun were added.
    pub sky: bool,
    /// The ground that was added, if any.
    pub ground: Option<GroundPlacement>,
    /// The asset's bounds before the ground (min, max), m; the camera frames these.
    pub asset_bounds: Option<(Vec3, Vec3)>,
    /// The build notes this look added (the sky's, the ground's), as written into
    /// [`BuildNotes`]: withdrawing the look removes exactly these.
    pub notes: DefaultLookNotes,
}

/// The notes `apply_default_look` wrote, kept so `withdraw_default_look` can take them
/// back without matching note text.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefaultLookNotes {
    /// The default sky's note.
    pub sky: Option<String>,
    /// The ground's note.
    pub ground: Option<String>,
}

/// Where the ground went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundPlacement {
    /// Height (world Y), m.
    pub height_m: f32,
    /// Disc diameter, m; `None` = infinite plane.
    pub size_m: Option<f32>,
    /// Albedo, linear.
    pub albedo: f32,
    /// The ground is a shadow catcher ([`GroundMode::ShadowCatcher`]).
    pub shadow_catcher: bool,
}

impl GroundPlacement {
    /// "an infinite grey plane" or "a grey disc N m across" ("shadow-catcher" for grey when
    /// it is one).
    pub fn describe_shape(&self) -> String {
        let kind = if self.shadow_catcher { "shadow-catcher" } else { "grey" };
        match self.size_m {
            None => format!("an infinite {kind} plane"),
            Some(d) => format!("a {kind} disc {} m across", crate::scene::round_sig(d, 3)),
        }
    }
}

/// Build (before the geometry and the sky): decide whether the scene is bare and add the
/// default sky, sun and ground (see the module docs for the rule).
pub fn apply_default_look(world: &mut World) {
    let settings = world.resource::<RenderSettings>().clone();
    let ground = settings.ground;
    let bare = is_bare(&SceneLighting {
        punctual_lights: world.query::<&PunctualLight>().iter(world).next().is_some(),
        sky_or_sun: world
            .get_resource::<SceneSky>()
            .is_some_and(|s| s.sky.is_some() || s.sun.is_some()),
        background: settings.background.is_some() || world.get_resource::<Background>().is_some(),
        plain_emission: lit_by_plain_emission(world),
    });
    let add_ground = match ground.mode {
        GroundMode::On | GroundMode::ShadowCatcher => true,
        GroundMode::Off => false,
        GroundMode::Auto => bare,
    };
    if !bare && !add_ground {
        return;
    }
    let bounds = asset_bounds(world);
    let mut look =
        DefaultLook { sky: false, ground: None, asset_bounds: bounds, notes: Default::default() };
    if bare {
        let to_sun = default_sun_for_scene(world, &settings, bounds);
        let sun = SunDesc {
            position: SunPosition::Direction(to_sun.to_array()),
            angular_diameter_deg: None,
            enabled: true,
        };
        world.insert_resource(SceneSky { sky: None, sun: Some(sun) });
        look.sky = true;
        look.notes.sky = Some(
            "no light and no sky in the scene: added the default daylight sky (Hošek–Wilkie, \
             turbidity 3) with its sun above-behind the camera (--sky none: the default sun \
             only)"
                .into(),
        );
    }
    if add_ground {
        let (lo, hi) = bounds.unwrap_or((Vec3::splat(-0.5), Vec3::splat(0.5)));
        let placement = GroundPlacement {
            // A hair (0.1 % of the asset's size) below its lowest point, so a floor of
            // its own at that height does not z-fight with the ground.
            height_m: ground.height_m.unwrap_or(lo.y - 1e-3 * (hi - lo).max_element()),
            size_m: ground.size_m,
            albedo: ground.albedo,
            shadow_catcher: ground.mode == GroundMode::ShadowCatcher,
        };
        let material = spawn_ground(world, placement, 0.5 * (lo + hi));
        if placement.shadow_catcher {
            world.insert_resource(ShadowCatcherMaterial(material));
        }
        look.notes.ground = Some(format!(
            "added a ground: {} (albedo {}) at height {} m (--ground off removes it){}",
            placement.describe_shape(),
            placement.albedo,
            crate::scene::round_sig(placement.height_m, 4),
            if placement.shadow_catcher && look.sky && settings.transparent == Some(false) {
                "; the default sky is black below the horizon, so on this opaque film the \
                 catcher's pixels are black (drop --transparent=false for a shadow matte; its \
                 shadows show over an environment map or a --background)"
            } else {
                ""
            }
        ));
        look.ground = Some(placement);
    }
    let notes = [&look.notes.sky, &look.notes.ground].into_iter().flatten().cloned();
    world.resource_mut::<BuildNotes>().0.extend(notes);
    world.insert_resource(look);
}

/// Build (Lights, before the light sampler): when a Build system has added lights after
/// the Build stage's default-look system chose the default look (a system ordered only before
/// `BuildSystems::Lights`), the scene is not bare after all: the default sky is withdrawn,
/// and an automatic ground is removed and the geometry rebuilt without it. (Rare: a system
/// that adds lights before `BuildSystems::Geometry` never gets the default look.)
pub fn withdraw_default_look(world: &mut World) {
    let late = world.get_resource::<DefaultLook>().is_some_and(|l| l.sky)
        && world.query::<&PunctualLight>().iter(world).next().is_some();
    if !late {
        return;
    }
    let auto_ground = world.resource::<RenderSettings>().ground.mode == GroundMode::Auto;
    world.remove_resource::<Sky>();
    let mut look = world.resource_mut::<DefaultLook>();
    look.sky = false;
    let drop_ground = auto_ground && look.ground.take().is_some();
    let mut withdrawn = vec![look.notes.sky.take()];
    if drop_ground {
        withdrawn.push(look.notes.ground.take());
    }
    let withdrawn: Vec<String> = withdrawn.into_iter().flatten().collect();
    world.resource_mut::<BuildNotes>().0.retain(|n| !withdrawn.contains(n));
    if !drop_ground {
        return;
    }
    let grounds: Vec<Entity> =
        world.query_filtered::<Entity, With<GroundMarker>>().iter(world).collect();
    for e in grounds {
        world.despawn(e);
    }
    let placements: Vec<crate::accel::Placement> = world
        .query::<(&Mesh, &Transform)>()
        .iter(world)
        .map(|(m, t)| crate::accel::Placement { mesh: m.0.clone(), transform: t.0 })
        .collect();
    let shapes: Vec<ShapeInstance> =
        world.query::<&Shape>().iter(world).map(|s| s.0.clone()).collect();
    let instancing = world.resource::<RenderSettings>().instancing;
    let geometry = crate::accel::SceneGeometry::build_with(&placements, &shapes, instancing);
    world.insert_resource(Geometry(geometry));
}

/// The material of the shadow-catcher ground the Build stage's default-look system added.
#[derive(Resource, Clone, Copy, Debug)]
struct ShadowCatcherMaterial(u32);

/// Build (Lights, after the material table is built): mark the shadow-catcher ground's
/// material in the table, so the integrator treats camera hits on it as the catcher
/// (`--ground shadow-catcher`).
pub fn mark_shadow_catcher(world: &mut World) {
    let Some(ShadowCatcherMaterial(id)) = world.get_resource::<ShadowCatcherMaterial>().copied()
    else {
        return;
    };
    if let Some(mut m) = world.get_resource_mut::<Materials>() {
        m.0.set_shadow_catcher(Some(id));
    }
}

/// A Lambertian plane or disc (normal +Y) with its own material, centred under `centre`;
/// returns the material's index.
fn spawn_ground(world: &mut World, g: GroundPlacement, centre: Vec3) -> u32 {
    let mut mats = world.get_resource_or_insert_with(SceneMaterials::default);
    let material = mats.materials.len() as u32;
    mats.materials.push(Material {
        name: "ground".into(),
        base_color: [g.albedo, g.albedo, g.albedo, 1.0],
        metallic: 0.0,
        roughness: 1.0,
        // A dielectric base with no specular layer: pure Lambert.
        specular_factor: 0.0,
        double_sided: true,
        ..Material::default()
    });
    let shape = ShapeInstance {
        kind: match g.size_m {
            Some(d) => ShapeKind::Disc { radius_m: 0.5 * d },
            None => ShapeKind::Plane,
        },
        transform: Mat4::from_translation(Vec3::new(centre.x, g.height_m, centre.z)),
        material,
        uv_scale: 1.0,
        name: "ground".into(),
    };
    world.spawn((Shape(shape), Name::new("ground"), GroundMarker));
    material
}

/// True when some surface emits without an emission texture (it lights the scene).
fn lit_by_plain_emission(world: &mut World) -> bool {
    if !world.contains_resource::<SceneMaterials>() {
        return false;
    }
    let mut ids: Vec<u32> = world.query::<&Mesh>().iter(world).map(|m| m.0.material).collect();
    ids.extend(world.query::<&Shape>().iter(world).map(|s| s.0.material));
    has_plain_emission(&world.resource::<SceneMaterials>().materials, ids)
}

/// World bounds of the meshes and finite shapes (planes excluded), or `None` if empty.
fn asset_bounds(world: &mut World) -> Option<(Vec3, Vec3)> {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (m, t) in world.query::<(&Mesh, &Transform)>().iter(world) {
        for &p in &m.0.positions {
            let w = t.0.transform_point3(p);
            if w.is_finite() {
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
    }
    for s in world.query::<&Shape>().iter(world) {
        let (a, b) = match &s.0.kind {
            ShapeKind::Plane => continue,
            ShapeKind::Sphere { radius_m: radius } => (Vec3::splat(-radius), Vec3::splat(*radius)),
            ShapeKind::Disc { radius_m: radius } => {
                (Vec3::new(-radius, 0.0, -radius), Vec3::new(*radius, 0.0, *radius))
            }
            ShapeKind::Box { size_m: size } => (-0.5 * *size, 0.5 * *size),
            ShapeKind::HeightField { map, size_m: size, height_scale } => {
                let (mn, mx) = map
                    .samples
                    .iter()
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), h| (a.min(*h), b.max(*h)));
                let (y0, y1) = (mn * height_scale, mx * height_scale);
                (
                    Vec3::new(-0.5 * size.x, y0.min(y1), -0.5 * size.y),
                    Vec3::new(0.5 * size.x, y0.max(y1), 0.5 * size.y),
                )
            }
        };
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { a.x } else { b.x },
                if i & 2 == 0 { a.y } else { b.y },
                if i & 4 == 0 { a.z } else { b.z },
            );
            let w = s.0.transform.transform_point3(c);
            if w.is_finite() {
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
    }
    lo.cmple(hi).all().then_some((lo, hi))
}

/// Towards the default sun: above, behind and a little right of the camera the Camera stage
/// will choose (the override, else the scene's first camera, else the framing camera), as the
/// default sun without a sky has always been placed.
fn default_sun_for_scene(
    world: &mut World,
    settings: &RenderSettings,
    bounds: Option<(Vec3, Vec3)>,
) -> Vec3 {
    let transform = if let Some(c) = world.get_resource::<CameraOverride>() {
        c.0.transform
    } else if let Some(c) = world.query::<&SceneCamera>().iter(world).next() {
        c.0.transform
    } else {
        let aspect = settings.width as f32 / settings.height.max(1) as f32;
        let (lo, hi) = bounds.unwrap_or((Vec3::ONE, Vec3::ZERO));
        Camera::frame_bounds(lo, hi, aspect).transform
    };
    default_sun_direction(transform)
}
