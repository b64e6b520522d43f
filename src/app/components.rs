//! ECS components and resources the pipeline uses. Geometry lives in components; camera,
//! settings, film and the packed per-ray data live in resources.

use std::path::PathBuf;
use std::sync::Arc;

use bevy_ecs::prelude::*;
use glam::{Mat4, Vec3};

use crate::accel::SceneGeometry;
use crate::camera::Camera;
use crate::film::Film;
use crate::lights::{LightSet, SkyLight};
use crate::material::MaterialTable;
use crate::media::MediaSet;
use crate::scene::{
    CameraDesc, Light, LoadedScene, Material, MediumDesc, MeshData, SceneInfo, ShapeInstance,
    SkyDesc, SunDesc, Texture,
};

/// A triangle mesh (local space, shared between instances).
#[derive(Component, Clone, Debug)]
pub struct Mesh(pub Arc<MeshData>);

/// An analytic primitive (sphere, plane, disc, box) with its own transform and material.
#[derive(Component, Clone, Debug)]
pub struct Shape(pub ShapeInstance);

/// Local → world transform of an entity.
#[derive(Component, Clone, Copy, Debug)]
pub struct Transform(pub Mat4);

/// A punctual light (KHR_lights_punctual semantics, world space).
#[derive(Component, Clone, Debug)]
pub struct PunctualLight(pub Light);

/// A camera from the scene file or asset.
#[derive(Component, Clone, Debug)]
pub struct SceneCamera(pub CameraDesc);

/// Where the scene comes from.
#[derive(Resource, Debug)]
pub enum SceneSource {
    /// Load this asset (.gltf, .glb, .obj) in the Load stage.
    File(PathBuf),
    /// Already loaded data (scene files, tests, built-in scenes).
    Loaded(Box<LoadedScene>),
}

/// Materials and textures as loaded (before Build packs them).
#[derive(Resource, Debug, Default)]
pub struct SceneMaterials {
    /// Materials.
    pub materials: Vec<Material>,
    /// Textures.
    pub textures: Vec<Texture>,
}

/// Sky and sun as described by the scene (before Build).
#[derive(Resource, Debug, Default, Clone)]
pub struct SceneSky {
    /// The sky.
    pub sky: Option<SkyDesc>,
    /// The sun.
    pub sun: Option<SunDesc>,
}

/// The sky the render uses (built in Build's Sky set; absent: no sky). The Lights set
/// puts a copy of its light into the light sampler.
#[derive(Resource, Debug, Clone)]
pub struct Sky {
    /// The tabulated sky and its sun disc; `None` for a uniform sky (that is the
    /// [`Background`]).
    pub light: Option<SkyLight>,
    /// The sky in words, for `brume info` and the stats line.
    pub description: String,
}

/// The default sun the Lights set added because nothing lit the scene (absent: none was
/// added). It is in the light sampler, not an entity.
#[derive(Resource, Debug, Clone)]
pub struct DefaultSun(pub Light);

/// Participating media as described by the scene (before Build).
#[derive(Resource, Debug, Default, Clone)]
pub struct SceneMedia(pub Vec<MediumDesc>);

/// Indices (into the scene's media) of unbounded media that should instead fill a box
/// around the scene and the camera (`--fog` without bounds): an infinite medium would
/// extinguish every light at infinity (sun, sky) completely.
#[derive(Resource, Debug, Default, Clone)]
pub struct FitMediaToScene(pub Vec<usize>);

/// Participating media, ready for tracking (built in Build; empty when the scene has none).
#[derive(Resource, Debug, Default)]
pub struct Media(pub MediaSet);

/// What the loaders reported.
#[derive(Resource, Debug, Default, Clone)]
pub struct LoadReport(pub SceneInfo);

/// A camera given explicitly (scene file `[camera]`), overriding file cameras.
#[derive(Resource, Debug, Clone)]
pub struct CameraOverride(pub Camera);

/// Camera options applied to whichever camera Build chooses (the scene file's `[camera]`
/// lens keys, `--camera`, `--aperture`, `--focus-distance`). Default: nothing changes.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct CameraOptions {
    /// Replace the projection by the equirectangular panorama (same position; world axes).
    pub equirect: bool,
    /// Thin-lens aperture; `None` = pinhole.
    pub aperture: Option<crate::camera::Aperture>,
    /// Focus distance, m, > 0 (may be +∞); `None` = autofocus (the first surface along the
    /// centre ray; infinity when it hits nothing).
    pub focus_distance_m: Option<f32>,
}

/// Uniform background radiance, linear Rec.709 in film units (RGB (1,1,1) has film
/// luminance 1). Absent: black.
#[derive(Resource, Debug, Clone, Copy)]
pub struct Background(pub Vec3);

/// Packed triangles and BVH (built in Build).
#[derive(Resource, Debug)]
pub struct Geometry(pub SceneGeometry);

/// Packed materials (built in Build).
#[derive(Resource, Debug)]
pub struct Materials(pub MaterialTable);

/// The light sampler (built in Build).
#[derive(Resource, Debug)]
pub struct Lights(pub LightSet);

/// The camera that renders (chosen in Build).
#[derive(Resource, Debug, Clone)]
pub struct ActiveCamera(pub Camera);

/// The film being accumulated.
#[derive(Resource, Debug)]
pub struct FilmBuffer(pub Film);

/// Progress of the Render stage.
#[derive(Resource, Debug, Default, Clone, Copy)]
pub struct RenderProgress {
    /// Passes done.
    pub passes: u32,
    /// Samples per pixel done.
    pub samples_done: u32,
    /// Samples the next pass renders.
    pub next_pass_samples: u32,
    /// Rays traced so far.
    pub rays: u64,
    /// Tracking walks that reached the step cap (treated as absorbed).
    pub capped_walks: u64,
}

/// The developed image (Develop stage output).
#[derive(Resource, Debug, Default, Clone)]
pub struct DevelopedImage {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Linear Rec.709 radiance in film units (this is what the EXR holds); premultiplied by
    /// [`DevelopedImage::alpha`] on a transparent film.
    pub linear: Vec<Vec3>,
    /// Coverage α per pixel in [0, 1] on a transparent film (the EXR's `A`, the PNG's
    /// alpha); empty on an opaque film (RGB outputs).
    pub alpha: Vec<f32>,
    /// 8-bit sRGB display image (tone-mapped; this is what the PNG holds).
    pub display: Vec<[u8; 3]>,
    /// Exposure multiplier applied before tone mapping, metered in
    /// [`DevelopSystems::Exposure`](super::DevelopSystems::Exposure) (before post-processing).
    pub exposure_scale: f32,
}

/// Notes of the Build stage (default light added, camera chosen, ...). Built-in and user
/// Build systems push to it; [`Diagnostics`] gathers it with the loaders' messages.
#[derive(Resource, Debug, Default, Clone)]
pub struct BuildNotes(pub Vec<String>);

/// Every warning and note of a render, for the caller to show: the loaders' warnings
/// (unsupported extensions, undecodable textures, a missing `.mtl`, ...) and notes
/// (expected conversions, such as a fog node turned into a medium), then the Build notes
/// ([`BuildNotes`]). [`Renderer::prepare`](super::Renderer::prepare) fills it after Build;
/// read it with `renderer.world().resource::<Diagnostics>()` (`brume render` prints it
/// before the progress bar, `-q` hiding the notes).
#[derive(Resource, Debug, Default, Clone, PartialEq)]
pub struct Diagnostics {
    /// Problems worth fixing in the scene (the render still runs).
    pub warnings: Vec<String>,
    /// Things worth knowing, not problems.
    pub notes: Vec<String>,
}

/// A flag that stops the render between passes when set (the CLI's Ctrl-C handler sets
/// it); the image rendered so far is still developed and written.
#[derive(Resource, Debug, Clone, Default)]
pub struct StopSignal(pub Arc<std::sync::atomic::AtomicBool>);

impl StopSignal {
    /// True once the flag is set.
    pub fn is_set(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}
