//! The pipeline's stages (schedules) and the system sets inside them.
//!
//! ```text
//! Load ─► Build ─► Render × passes ─► Develop ─► Output
//! ```
//! Each stage is a `bevy_ecs` [`Schedule`](bevy_ecs::schedule::Schedule) run by
//! [`Renderer`](super::Renderer). Users add systems to any stage with
//! [`Renderer::add_systems`](super::Renderer::add_systems), ordering them against the sets
//! below. Every built-in system is in exactly one set, and the sets of a stage run in the
//! order listed:
//!
//! | stage   | sets, in order                                           | to run a system ...                         |
//! |---------|----------------------------------------------------------|---------------------------------------------|
//! | Load    | [`LoadSystems::Spawn`]                                   | after Load: `.after(LoadSystems::Spawn)`    |
//! | Build   | [`BuildSystems::Geometry`] → `Materials` → `Camera` → `Sky` → `Lights` → `Media` → `Film` (in `Finish`) | before the BVH: `.before(BuildSystems::Geometry)`; add a light: `.before(BuildSystems::Lights)` |
//! | Render  | [`RenderSystems::Trace`] → `AfterTrace` (once per pass)   | after each pass: `.in_set(RenderSystems::AfterTrace)` |
//! | Develop | [`DevelopSystems::Resolve`] → `Exposure` → `PostProcess` → `ToneMap` | after all passes: `.before(DevelopSystems::Resolve)`; before exposure: `.in_set(DevelopSystems::PostProcess)` is *after* it, `.before(DevelopSystems::Exposure)` before it |
//! | Output  | [`OutputSystems::Write`]                                 | after the files: `.after(OutputSystems::Write)` |
//!
//! A system that can fail returns a `bevy_ecs` `Result`; the first error of a stage stops
//! the render, and [`Renderer::run`](super::Renderer::run) returns it as
//! [`Error::System`](crate::Error::System) (see `stage_error.rs`).
//!
//! **Exposure** is metered in [`DevelopSystems::Exposure`], on the resolved linear image
//! and before [`DevelopSystems::PostProcess`]. A post-process therefore acts like a filter
//! in front of a camera whose exposure is already set: a uniform scale there changes the
//! EXR and the PNG alike. A system that must change what automatic exposure sees runs
//! `.after(DevelopSystems::Resolve).before(DevelopSystems::Exposure)`.

use bevy_ecs::schedule::{ScheduleLabel, SystemSet};

/// Scene data → entities and resources.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct Load;

/// Acceleration structures, materials, lights, camera, film, effects.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct Build;

/// One progressive pass of samples over the whole image (run repeatedly).
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct Render;

/// Film → display image (exposure, tone map, OETF).
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct Develop;

/// Files written (EXR, PNG).
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct Output;

/// A pipeline stage, for [`Renderer::add_systems`](super::Renderer::add_systems).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// [`Load`].
    Load,
    /// [`Build`].
    Build,
    /// [`Render`].
    Render,
    /// [`Develop`].
    Develop,
    /// [`Output`].
    Output,
}

/// Sets of the Load stage.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum LoadSystems {
    /// Load the [`SceneSource`](super::SceneSource) and spawn its entities and resources
    /// (meshes, shapes, lights, cameras, materials, media, sky, the loader report), then
    /// add the media queued by [`add_fog`](super::add_fog).
    Spawn,
}

/// Ordered sets of the Build stage, each named for what it builds. They run in this
/// order: Geometry → Materials → Camera → Sky → Lights → Media → Film.
///
/// The camera comes before the sky, the lights and the media because the default sun
/// stands behind it and an unbounded fog is fitted around it; the media come after the
/// lights so that a light added late (before `Lights`) has withdrawn the default look and
/// its ground before the fog is fitted.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum BuildSystems {
    /// Decide the default look of a bare asset (sky, sun, ground), then pack triangles and
    /// shapes into the BVH ([`Geometry`](super::Geometry)).
    Geometry,
    /// Pack the materials into the shading table ([`Materials`](super::Materials)) and set
    /// the explicit background.
    Materials,
    /// Choose the camera and apply the lens options, autofocus included
    /// ([`ActiveCamera`](super::ActiveCamera)).
    Camera,
    /// Build the sky and its sun ([`Sky`](super::Sky); a uniform sky is the background).
    Sky,
    /// Collect the lights into the light sampler ([`Lights`](super::Lights)), adding the
    /// default sun when nothing lights the scene ([`DefaultSun`](super::DefaultSun)).
    Lights,
    /// Build the participating media ([`Media`](super::Media)), fitting unbounded fog to
    /// the scene and the camera.
    Media,
    /// Record the [`Effects`](super::Effects) and allocate the film.
    Film,
    /// The end of Build: it contains `Film` (the name earlier versions had for that set;
    /// `.before(BuildSystems::Finish)` still runs before the effects are recorded).
    Finish,
}

/// Ordered sets of the Render stage.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum RenderSystems {
    /// Trace the pass into the film.
    Trace,
    /// After the pass (progress, AOVs, user hooks).
    AfterTrace,
}

/// Ordered sets of the Develop stage.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum DevelopSystems {
    /// Film → linear Rec.709 image ([`DevelopedImage`](super::DevelopedImage)).
    Resolve,
    /// Exposure metering: sets [`DevelopedImage::exposure_scale`](super::DevelopedImage)
    /// from the resolved image (automatic exposure) or the manual EV.
    Exposure,
    /// Post-processing of the linear image (user hooks go here); it runs after exposure is
    /// metered, so what it does shows in the EXR and the PNG alike.
    PostProcess,
    /// Tone map and OETF with the metered exposure → 8-bit display image.
    ToneMap,
}

/// Sets of the Output stage.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum OutputSystems {
    /// Write the EXR and the PNG (each atomically).
    Write,
}
