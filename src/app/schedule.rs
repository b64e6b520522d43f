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
//! | Build   | [`BuildSystems::Geometry`] → `Camera` → `Lights` → `Finish` | before the BVH: `.before(BuildSystems::Geometry)`; add a light: `.before(BuildSystems::Lights)` |
//! | Render  | [`RenderSystems::Trace`] → `AfterTrace` (once per pass)   | after each pass: `.in_set(RenderSystems::AfterTrace)` |
//! | Develop | [`DevelopSystems::Resolve`] → `Exposure` → `PostProcess` → `ToneMap` | after all passes: `.before(DevelopSystems::Resolve)`; before exposure: `.in_set(DevelopSystems::PostProcess)` is *after* it, `.before(DevelopSystems::Exposure)` before it |
//! | Output  | [`OutputSystems::Write`]                                 | after the files: `.after(OutputSystems::Write)` |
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

/// Ordered sets of the Build stage.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum BuildSystems {
    /// Pack geometry into the BVH and the material table.
    Geometry,
    /// Choose the camera (it frames the geometry, and the default light follows it).
    Camera,
    /// Collect lights into the light sampler.
    Lights,
    /// Record the effects the scene calls for and allocate the film.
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
