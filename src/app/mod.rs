//! The pipeline driver: [`Renderer`] owns a `bevy_ecs` [`World`] and runs the stages
//! Load → Build → Render × passes → Develop → Output, each a schedule.
//!
//! Per-ray work never goes through ECS queries: Build packs what the hot loop needs into
//! flat resources ([`Geometry`], [`Materials`], [`Lights`]) and the Render stage borrows
//! them for one pass, parallelised with rayon inside the system.

mod components;
mod effects;
mod exposure_mask;
mod ground;
mod look;
mod pool;
mod scene_setup;
pub mod schedule;
mod settings;
mod stage_error;
mod systems;

use std::sync::Arc;

use bevy_ecs::error::FallbackErrorHandler;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use bevy_ecs::system::ScheduleSystem;

pub use components::*;
pub use effects::{Effects, MediumEffect};
pub use exposure_mask::ExposureMask;
pub use look::{
    DEFAULT_GROUND_ALBEDO, DefaultLook, DefaultLookNotes, GroundMarker, GroundMode,
    GroundPlacement, GroundSettings,
};
pub use scene_setup::{
    LoadedSceneFile, PendingFog, add_fog, add_fog_medium, apply_render_section,
    camera_from_scene_file, camera_options_from_scene_file, insert_camera_resources, is_scene_file,
    load_scene_or_asset, parse_light_sampler, settings_from_scene,
};
pub use schedule::{
    Build, BuildSystems, Develop, DevelopSystems, Load, LoadSystems, Output, OutputSystems, Render,
    RenderSystems, Stage,
};
pub use settings::{
    DEFAULT_HEIGHT, DEFAULT_MAX_DEPTH, DEFAULT_SPP, DEFAULT_WAVELENGTHS_PER_PATH, DEFAULT_WIDTH,
    RenderSettings,
};
pub use stage_error::{BuildError, LoadError, record_first_error};
pub use systems::{DEFAULT_SUN_LUX, WorkerPool, spawn_scene};

use crate::Error;
use crate::scene::LoadedScene;

/// Owns the ECS world and runs the pipeline.
///
/// ```
/// use brume::app::{Renderer, RenderSettings};
/// let mut r = Renderer::new(RenderSettings { width: 8, height: 4, spp: 2, ..Default::default() });
/// r.set_scene(brume::scene::LoadedScene::default());
/// let stats = r.run().expect("an empty scene renders");
/// assert_eq!(stats.samples_per_pixel, 2);
/// ```
#[derive(Debug)]
pub struct Renderer {
    world: World,
    /// Load and Build have run ([`Renderer::prepare`]).
    prepared: bool,
}

/// Summary of a finished render.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderStats {
    /// Samples per pixel rendered.
    pub samples_per_pixel: u32,
    /// Rays traced.
    pub rays: u64,
    /// Wall time of the Render stage, s.
    pub render_seconds: f64,
    /// Rejected (non-finite or negative) samples.
    pub bad_samples: u64,
    /// The film's relative error estimate at the end
    /// ([`Film::relative_error_estimate`](crate::film::Film::relative_error_estimate)).
    pub error_estimate: f64,
    /// Why the Render stage stopped.
    pub stop: StopReason,
}

/// Why the Render stage stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// All requested samples per pixel were rendered.
    Samples,
    /// The time budget was reached.
    TimeBudget,
    /// The relative error estimate reached the target.
    TargetError,
    /// The [`StopSignal`] was set (Ctrl-C).
    Interrupted,
}

impl StopReason {
    /// A few words for the stats line.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Samples => "all samples done",
            StopReason::TimeBudget => "time budget reached",
            StopReason::TargetError => "target error reached",
            StopReason::Interrupted => "interrupted",
        }
    }
}

impl Renderer {
    /// A renderer with the built-in systems installed and `settings` as resource.
    pub fn new(settings: RenderSettings) -> Self {
        let mut world = World::new();
        world.insert_resource(settings);
        world.init_resource::<BuildNotes>();
        let mut schedules = Schedules::default();
        for label in
            [Load.intern(), Build.intern(), Render.intern(), Develop.intern(), Output.intern()]
        {
            let mut s = Schedule::new(label);
            s.set_executor(SingleThreadedExecutor::new());
            schedules.insert(s);
        }
        schedules.configure_sets(
            Build,
            (
                BuildSystems::Geometry,
                BuildSystems::Materials,
                BuildSystems::Camera,
                BuildSystems::Sky,
                BuildSystems::Lights,
                BuildSystems::Media,
                BuildSystems::Film,
            )
                .chain(),
        );
        schedules.configure_sets(Build, BuildSystems::Film.in_set(BuildSystems::Finish));
        schedules.configure_sets(Render, (RenderSystems::Trace, RenderSystems::AfterTrace).chain());
        schedules.configure_sets(
            Develop,
            (
                DevelopSystems::Resolve,
                DevelopSystems::Exposure,
                DevelopSystems::PostProcess,
                DevelopSystems::ToneMap,
            )
                .chain(),
        );
        schedules.add_systems(Load, systems::load_scene.in_set(LoadSystems::Spawn));
        schedules.add_systems(
            Build,
            (
                (look::apply_default_look, systems::build_geometry)
                    .chain()
                    .in_set(BuildSystems::Geometry),
                (systems::build_materials, look::mark_shadow_catcher)
                    .chain()
                    .in_set(BuildSystems::Materials),
                systems::choose_camera.in_set(BuildSystems::Camera),
                systems::build_sky.in_set(BuildSystems::Sky),
                (look::withdraw_default_look, systems::build_lights)
                    .chain()
                    .in_set(BuildSystems::Lights),
                systems::build_media.in_set(BuildSystems::Media),
                systems::finish_build.in_set(BuildSystems::Film),
            ),
        );
        schedules.add_systems(Render, systems::trace_pass.in_set(RenderSystems::Trace));
        schedules.add_systems(Develop, systems::resolve_film.in_set(DevelopSystems::Resolve));
        schedules.add_systems(
            Develop,
            exposure_mask::exposure_mask_system.in_set(DevelopSystems::Resolve),
        );
        schedules.add_systems(Develop, systems::meter_exposure.in_set(DevelopSystems::Exposure));
        schedules.add_systems(Develop, systems::tone_map_image.in_set(DevelopSystems::ToneMap));
        schedules.add_systems(Output, systems::write_outputs.in_set(OutputSystems::Write));
        world.insert_resource(schedules);
        world.insert_resource(FallbackErrorHandler(record_first_error));
        Self { world, prepared: false }
    }

    /// A renderer for a `.toml` scene file with all its sections, or a bare asset
    /// (`.gltf`, `.glb`, `.obj`): loads it now, takes the settings from defaults ← the
    /// first glTF camera's aspect ratio ← `[render]` ([`settings_from_scene`]), and the
    /// camera from `[camera]` ([`camera_from_scene_file`], [`camera_options_from_scene_file`]),
    /// exactly as `brume render FILE` does before its flags. Change settings afterwards
    /// through `world_mut().resource_mut::<RenderSettings>()`.
    ///
    /// ```no_run
    /// let mut r = brume::app::Renderer::from_scene_file("scenes/platforms.toml")?;
    /// r.world_mut().resource_mut::<brume::app::RenderSettings>().spp = 4;
    /// let stats = r.run()?;
    /// # Ok::<(), brume::Error>(())
    /// ```
    pub fn from_scene_file(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        let LoadedSceneFile { file, loaded } = load_scene_or_asset(path.as_ref())?;
        let settings = settings_from_scene(file.as_ref(), &loaded)?;
        settings.validate().map_err(Error::Settings)?;
        let mut r = Self::new(settings);
        if let Some(f) = &file {
            let (camera, options) = (camera_from_scene_file(f), camera_options_from_scene_file(f));
            insert_camera_resources(&mut r.world, camera, options);
        }
        r.set_scene(loaded);
        Ok(r)
    }

    /// Add fog as `brume render --fog SPEC` does ([`add_fog`]): e.g. `"visibility=300m"`.
    /// An unbounded fog fills a box around the scene and the camera. Call before running.
    pub fn add_fog(&mut self, spec: &str) -> Result<&mut Self, Error> {
        add_fog(&mut self.world, spec)?;
        Ok(self)
    }

    /// The warnings and notes of the loaders and of Build (filled by [`Renderer::prepare`];
    /// empty before it).
    pub fn diagnostics(&self) -> &Diagnostics {
        static EMPTY: Diagnostics = Diagnostics { warnings: Vec::new(), notes: Vec::new() };
        self.world.get_resource::<Diagnostics>().unwrap_or(&EMPTY)
    }

    /// The ECS world (resources: settings, film, camera, ...).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Mutable access to the world (insert resources such as [`Background`] or
    /// [`CameraOverride`] before running).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Use already-loaded scene data.
    pub fn set_scene(&mut self, scene: LoadedScene) -> &mut Self {
        self.world.insert_resource(SceneSource::Loaded(Box::new(scene)));
        self
    }

    /// Load this file in the Load stage: a bare asset (`.gltf`, `.glb`, `.obj`), or a
    /// `.toml` scene file with all its sections, whose `[render]` keys then replace the
    /// settings given to [`Renderer::new`] and whose `[camera]` is used.
    /// [`Renderer::from_scene_file`] loads at once instead (errors come earlier, and the
    /// settings can be inspected before running).
    pub fn set_scene_file(&mut self, path: impl Into<std::path::PathBuf>) -> &mut Self {
        self.world.insert_resource(SceneSource::File(path.into()));
        self
    }

    /// Add user systems to a stage. Order them against the stage's sets
    /// ([`BuildSystems`], [`RenderSystems`], [`DevelopSystems`]).
    pub fn add_systems<M>(
        &mut self,
        stage: Stage,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        let mut schedules = self.world.resource_mut::<Schedules>();
        match stage {
            Stage::Load => schedules.add_systems(Load, systems),
            Stage::Build => schedules.add_systems(Build, systems),
            Stage::Render => schedules.add_systems(Render, systems),
            Stage::Develop => schedules.add_systems(Develop, systems),
            Stage::Output => schedules.add_systems(Output, systems),
        };
        self
    }

    /// Run one stage; the first error a system of it returned (see `stage_error.rs`) is
    /// the stage's result.
    fn run_stage(&mut self, label: impl ScheduleLabel) -> Result<(), Error> {
        // An error left by a schedule run outside the Renderer is not this stage's.
        stage_error::take_first_error();
        self.world.run_schedule(label);
        match stage_error::take_first_error() {
            Some(e) => Err(Error::System(e)),
            None => Ok(()),
        }
    }

    fn ensure_pool(&mut self) -> Result<(), Error> {
        if self.world.contains_resource::<WorkerPool>() {
            return Ok(());
        }
        let threads = self.world.resource::<RenderSettings>().threads;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Settings(format!("cannot start {threads} worker threads: {e}")))?;
        self.world.insert_resource(WorkerPool(Arc::new(pool)));
        Ok(())
    }

    /// Run Load and Build, then gather the [`Diagnostics`]. Validates the settings first and
    /// checks that the output paths can be written ([`check_writable`](crate::film::check_writable)),
    /// so a bad `-o` fails before the render, not after it. [`Renderer::run`] calls it
    /// unless it has run already.
    pub fn prepare(&mut self) -> Result<(), Error> {
        let s = self.world.resource::<RenderSettings>();
        s.validate().map_err(Error::Settings)?;
        for p in s.exr.iter().chain(&s.png) {
            crate::film::check_writable(p)?;
        }
        self.ensure_pool()?;
        self.run_stage(Load)?;
        self.run_stage(Build)?;
        let report =
            self.world.get_resource::<LoadReport>().map(|r| r.0.clone()).unwrap_or_default();
        let build = self.world.resource::<BuildNotes>().0.clone();
        let notes = report.notes.into_iter().chain(build).collect();
        self.world.insert_resource(Diagnostics { warnings: report.warnings, notes });
        self.prepared = true;
        Ok(())
    }

    /// Run one Render pass; returns `true` while samples remain.
    pub fn render_pass(&mut self) -> Result<bool, Error> {
        self.run_stage(Render)?;
        let spp = self.world.resource::<RenderSettings>().spp;
        Ok(self.world.resource::<RenderProgress>().samples_done < spp)
    }

    /// Run Develop and Output.
    pub fn finish(&mut self) -> Result<(), Error> {
        self.run_stage(Develop)?;
        self.run_stage(Output)
    }

    /// The whole pipeline; `on_pass` is called after every pass (progress bars).
    ///
    /// Between passes the render stops early when the time budget
    /// ([`RenderSettings::time_budget`], counted from the start of this call) would be
    /// overrun, when the error estimate reaches [`RenderSettings::target_error`], or when
    /// the [`StopSignal`] resource is set; Develop and Output then run on the samples so far.
    /// The time rule starts another pass only while `elapsed + pass/2 < budget`, with `pass`
    /// the last pass's duration: of "stop now" and "one more pass", it picks the one expected
    /// to end nearer the budget, so the overrun or shortfall is at most half a pass.
    pub fn run_with_progress(
        &mut self,
        mut on_pass: impl FnMut(&RenderProgress),
    ) -> Result<RenderStats, Error> {
        let call_start = std::time::Instant::now();
        if !self.prepared {
            self.prepare()?;
        }
        let (budget, target) = {
            let s = self.world.resource::<RenderSettings>();
            (s.time_budget, s.target_error)
        };
        let signal = self.world.get_resource::<StopSignal>().cloned();
        let start = std::time::Instant::now();
        let mut stop = StopReason::Samples;
        loop {
            if signal.as_ref().is_some_and(StopSignal::is_set) {
                stop = StopReason::Interrupted;
                break;
            }
            let pass_start = std::time::Instant::now();
            let more = self.render_pass()?;
            let pass = pass_start.elapsed();
            on_pass(self.world.resource::<RenderProgress>());
            if !more {
                break;
            }
            if let Some(t) = target {
                if self.world.resource::<FilmBuffer>().0.relative_error_estimate() <= t {
                    stop = StopReason::TargetError;
                    break;
                }
            }
            if let Some(b) = budget {
                if call_start.elapsed() + pass / 2 >= b {
                    stop = StopReason::TimeBudget;
                    break;
                }
            }
        }
        let render_seconds = start.elapsed().as_secs_f64();
        self.finish()?;
        let progress = *self.world.resource::<RenderProgress>();
        let film = &self.world.resource::<FilmBuffer>().0;
        Ok(RenderStats {
            samples_per_pixel: progress.samples_done,
            rays: progress.rays,
            render_seconds,
            bad_samples: film.bad_samples(),
            error_estimate: film.relative_error_estimate(),
            stop,
        })
    }

    /// The whole pipeline.
    pub fn run(&mut self) -> Result<RenderStats, Error> {
        self.run_with_progress(|_| {})
    }
}
