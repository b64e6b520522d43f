//! # brume
//!
//! A physically based, spectral path tracer for scenes where the atmosphere matters.
//!
//! ```text
//!  scene.toml ─┐                       ┌──────────── World (bevy_ecs) ─────────────┐
//!  model.glb ──┼─► Load ─► components ─►│ Mesh, Transform, PunctualLight, SceneCamera │
//!  model.obj ──┘  (scene/)             │ resources: RenderSettings, ActiveCamera,    │
//!                                      │ Geometry, Materials, Lights, FilmBuffer     │
//!                                      └─────────────────────────────────────────────┘
//!       Build  (accel/, material/, camera/, sky/,     BVH, material table, camera, sky,
//!               lights/, media/)                      light sampler, media, Effects, film
//!       Render × passes  (integrator/)                spectral path tracing → CIE XYZ film
//!       Develop  (film/)                              XYZ → Rec.709, exposure, tone map, sRGB
//!       Output   (io/)                                EXR (linear), PNG (display), atomically
//! ```
//!
//! Domain modules ([`spectral`], [`sampling`], [`bsdf`], [`geometry`], [`accel`],
//! [`camera`], [`sky`], [`media`], [`lights`], [`integrator`], [`film`]) are plain Rust; ECS lives in [`app`]. The
//! accuracy-versus-time study behind `brume accuracy` is `accuracy` (the default-on cargo
//! feature `accuracy`; `default-features = false` leaves it and `plotters` out). The layer
//! order the modules import along is `docs/architecture.md`.
//!
//! Plugging in a custom system (here, a Develop post-process that halves the image;
//! exposure is metered before post-processing, so the PNG darkens with the EXR):
//!
//! ```
//! use brume::prelude::*;
//!
//! fn halve(mut image: ResMut<DevelopedImage>) {
//!     for p in &mut image.linear {
//!         *p *= 0.5;
//!     }
//! }
//!
//! let mut r = Renderer::new(RenderSettings { width: 4, height: 4, spp: 1, ..Default::default() });
//! r.set_scene(LoadedScene::default());
//! r.add_systems(Stage::Develop, halve.in_set(DevelopSystems::PostProcess));
//! r.run().unwrap();
//! ```
//!
//! See `examples/custom_system.rs` (a Build system that adds a light, a Render system that
//! logs passes, a Develop post-process), `examples/add_fog.rs`, and the table of stages and sets
//! in [`app::schedule`].

#![forbid(unsafe_code)]
#![warn(missing_docs)]

/// What a program that drives or extends brume needs, in one import:
/// `use brume::prelude::*;`.
///
/// It re-exports the two crates brume's public API is written in, at the versions brume is
/// built with (`bevy_ecs` 0.20, `glam` 0.34), so a user crate needs no dependency of its
/// own on them: `brume::prelude::bevy_ecs` and `brume::prelude::glam` (and everything in
/// `bevy_ecs::prelude`: `Res`, `ResMut`, `Query`, `Commands`, `IntoScheduleConfigs`, ...).
/// The `#[derive(Resource)]`/`#[derive(Component)]` macros expand to paths under
/// `bevy_ecs`, so a crate that derives its own resources adds
/// `bevy_ecs = { version = "0.20", default-features = false, features = ["std"] }` (the
/// features brume uses, so nothing is rebuilt).
pub mod prelude {
    pub use bevy_ecs;
    pub use bevy_ecs::prelude::*;
    pub use glam;
    pub use glam::{Mat4, Vec2, Vec3};

    pub use crate::Error;
    pub use crate::app::{
        ActiveCamera, Build, BuildNotes, BuildSystems, CameraOptions, CameraOverride,
        DevelopSystems, DevelopedImage, Diagnostics, Effects, FilmBuffer, Lights, LoadSystems,
        Media, OutputSystems, PunctualLight, RenderProgress, RenderSettings, RenderStats,
        RenderSystems, Renderer, Stage, StopReason,
    };
    pub use crate::film::{Exposure, Film, ToneMap};
    pub use crate::scene::{Light, LightKind, LoadedScene};
}

pub mod accel;
#[cfg(feature = "accuracy")]
pub mod accuracy;
pub mod app;
pub mod bsdf;
pub mod camera;
pub mod film;
pub mod geometry;
pub mod integrator;
pub mod io;
pub mod lights;
pub mod material;
pub mod math;
pub mod media;
mod names;
pub mod sampling;
pub mod scene;
pub mod sky;
pub mod spectral;
#[cfg(any(test, feature = "testing"))]
pub mod testing;

/// Errors of the pipeline (the CLI prints them as one line and exits non-zero).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene or asset file could not be loaded.
    #[error("{0}")]
    Scene(#[from] scene::SceneError),
    /// An output file could not be written.
    #[error("{0}")]
    Output(#[from] io::OutputError),
    /// Invalid settings.
    #[error("{0}")]
    Settings(String),
    /// A participating medium could not be built.
    #[error("{0}")]
    Media(String),
    /// The render was interrupted (Ctrl-C); what was rendered so far was written.
    #[error("{0}")]
    Interrupted(String),
    /// An environment map could not be loaded.
    #[error("{0}")]
    EnvMap(#[from] sky::EnvMapError),
    /// A system of a pipeline stage returned an error (the first of its stage). The
    /// built-in systems return `app::LoadError` (Load), `app::BuildError` (Build) and
    /// [`io::OutputError`] (Output): reach them with
    /// [`BevyError::downcast_ref`](bevy_ecs::error::BevyError::downcast_ref). User systems
    /// may return any error. The message is the error's own.
    #[error("{}", .0.to_string().trim_end())]
    System(bevy_ecs::error::BevyError),
}
