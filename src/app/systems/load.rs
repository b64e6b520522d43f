//! Load: the scene source → entities and resources.

use bevy_ecs::name::Name;
use bevy_ecs::prelude::*;

use super::super::components::*;
use super::super::scene_setup::{load_into_world, spawn_pending_fog};
use super::super::stage_error::LoadError;
use crate::scene::LoadedScene;

/// Load: turn the [`SceneSource`] into entities and resources (a `.toml` file also applies
/// its `[render]` and `[camera]`), then add the fog queued by [`add_fog`](super::super::add_fog).
pub fn load_scene(world: &mut World) -> Result {
    if let Some(source) = world.remove_resource::<SceneSource>() {
        let loaded = match source {
            SceneSource::File(path) => load_into_world(world, &path).map_err(LoadError::Scene)?,
            SceneSource::Loaded(s) => *s,
        };
        spawn_scene(world, loaded);
    }
    spawn_pending_fog(world);
    Ok(())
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
