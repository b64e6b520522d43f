//! The pipeline's stages (schedules) and the system sets inside them.
//!
//! ```text
//! Load ─► Build ─► Render × passes ─► Develop ─► Output
//! ```
//! Each stage is a `bevy_ecs` [`Schedule`](bevy_ecs::schedule::Schedule) run by
//! [`Renderer`](super::Renderer). Users add systems to any stage with
//! [`Renderer::add_systems`](super::Renderer::add_systems), ordering them against the sets
//! below.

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
    /// Film → linear Rec.709 image.
    Resolve,
    /// Post-processing of the linear image (user hooks go here).
    PostProcess,
    /// Exposure, tone map and OETF → 8-bit display image.
    ToneMap,
}
