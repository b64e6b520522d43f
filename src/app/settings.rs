//! Render settings: one resource holding everything a render needs that is not the scene.

use std::path::PathBuf;

use bevy_ecs::prelude::*;

use crate::film::{Exposure, ToneMap};
use crate::material::EmissiveUnits;

/// Default image width, px.
pub const DEFAULT_WIDTH: u32 = 640;
/// Default image height, px.
pub const DEFAULT_HEIGHT: u32 = 360;
/// Default samples per pixel.
pub const DEFAULT_SPP: u32 = 64;
/// Default longest path depth (Mitsuba convention; the peers' comparisons use 16).
pub const DEFAULT_MAX_DEPTH: u32 = 16;

/// Default wavelengths per path (hero + 3 rotations; see the accuracy study in `docs/accuracy.md`).
pub const DEFAULT_WAVELENGTHS_PER_PATH: u32 = 4;

/// Settings of one render. Valid ranges are checked by [`RenderSettings::validate`].
#[derive(Resource, Debug, Clone)]
pub struct RenderSettings {
    /// Image width, px, in 1..=16384.
    pub width: u32,
    /// Image height, px, in 1..=16384.
    pub height: u32,
    /// Samples per pixel, ≥ 1.
    pub spp: u32,
    /// Longest path depth, ≥ 1 (1 = emitters only, 2 = direct light, ...).
    pub max_depth: u32,
    /// Most volume scattering events between two surface events (the seed paper's N):
    /// 0 = attenuation only, 1 = single scattering, `u32::MAX` = unbounded (default).
    pub max_volume_events: u32,
    /// Sample distances towards point and spot lights equiangularly (Kulla & Fajardo 2012)
    /// in addition to distance sampling, MIS-combined (default on; off leaves distance
    /// sampling alone, for comparisons).
    pub equiangular: bool,
    /// How next-event estimation chooses a light: the light BVH (default), by power, or
    /// uniformly (see [`crate::lights::LightSampler`]).
    pub light_sampler: crate::lights::LightSampler,
    /// Steer half of the scattering directions in media towards the nearest point or spot
    /// light (default on; see [`crate::integrator::LAMP_GUIDE_SHARE`]).
    pub lamp_guiding: bool,
    /// Steer a share of the scattering directions in forward-scattering media towards the
    /// sun (default on; see [`crate::integrator::SUN_GUIDE_SHARE`]).
    pub sun_guiding: bool,
    /// Whether meshes placed more than once are stored once and instanced through a
    /// two-level BVH (default on; off flattens every copy).
    pub instancing: crate::accel::Instancing,
    /// Keep a glTF directional light as a separate lamp even when a sky with a sun is used
    /// (by default the first directional light *is* the sun: it sets the sun's direction).
    pub keep_sun_lamp: bool,
    /// Sky table resolution (width × height cells over the sphere, lat-long).
    pub sky_table: (u32, u32),
    /// Seed of the per-pixel random sequences.
    pub seed: u64,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// Tone map of the PNG.
    pub tone_map: ToneMap,
    /// Exposure of the PNG.
    pub exposure: Exposure,
    /// How emissive factors are read: `None` = per file (Blender's exporter: Blender
    /// units, else nits); `Some` overrides every file (`--emissive-units`).
    pub emissive_units: Option<EmissiveUnits>,
    /// Uniform background radiance, linear RGB in the scene's emission units (see
    /// [`RenderSettings::background_units`]): nits, or W·m⁻²·sr⁻¹ for Blender files. Each
    /// component finite and ≥ 0. Overrides a uniform sky's colour.
    pub background: Option<[f32; 3]>,
    /// Output PNG path (tone-mapped), if any.
    pub png: Option<PathBuf>,
    /// Output EXR path (linear), if any.
    pub exr: Option<PathBuf>,
    /// Wall-clock budget of the render (Load and Build included, output excluded): no pass
    /// starts that would end further past the budget than stopping before it. `None` = none.
    pub time_budget: Option<std::time::Duration>,
    /// Stop between passes once [`Film::relative_error_estimate`](crate::film::Film::relative_error_estimate)
    /// (the RMS over lit pixels of each pixel's standard error of luminance relative to its
    /// block's brightness or the image's key, winsorised; see [`crate::film::error`]) is at
    /// most this, in (0, 1]. `None` = none.
    pub target_error: Option<f64>,
    /// Wavelengths each path carries: 4 (hero + 3 stratified rotations, the default) or 1
    /// (the hero only; see [`SampledWavelengths::sample_visible_single`](crate::spectral::SampledWavelengths::sample_visible_single)).
    pub wavelengths_per_path: u32,
    /// The ground under the asset (`--ground`, `[ground]`; see [`super::ground::GroundSettings`]).
    pub ground: super::ground::GroundSettings,
    /// A transparent film (`--transparent`, `[render] transparent`; Cycles' Film ▸
    /// Transparent): the background is left out (colour 0, α 0), the colour is
    /// premultiplied by coverage, the shadow catcher is a shadow matte, and the EXR is
    /// RGBA (premultiplied), the PNG RGBA (straight alpha). `None` (default) = automatic:
    /// on for a shadow catcher over a background that is black below the horizon (any
    /// analytic sky, the default daylight sky, no sky), else off (see
    /// [`super::Effects::transparent`]).
    pub transparent: Option<bool>,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
            spp: DEFAULT_SPP,
            max_depth: DEFAULT_MAX_DEPTH,
            max_volume_events: u32::MAX,
            equiangular: true,
            light_sampler: crate::lights::LightSampler::Bvh,
            lamp_guiding: true,
            sun_guiding: true,
            instancing: crate::accel::Instancing::On,
            keep_sun_lamp: false,
            sky_table: (crate::sky::SkyTable::DEFAULT_WIDTH, crate::sky::SkyTable::DEFAULT_HEIGHT),
            seed: 0,
            threads: 0,
            tone_map: ToneMap::Aces,
            exposure: Exposure::Auto,
            emissive_units: None,
            background: None,
            png: None,
            exr: None,
            time_budget: None,
            target_error: None,
            wavelengths_per_path: DEFAULT_WAVELENGTHS_PER_PATH,
            ground: super::ground::GroundSettings::default(),
            transparent: None,
        }
    }
}

impl RenderSettings {
    /// Check ranges; the message names the setting.
    pub fn validate(&self) -> Result<(), String> {
        const MAX_SIDE: u32 = 16384;
        if !(1..=MAX_SIDE).contains(&self.width) {
            return Err(format!("width must be in 1..={MAX_SIDE}, got {}", self.width));
        }
        if !(1..=MAX_SIDE).contains(&self.height) {
            return Err(format!("height must be in 1..={MAX_SIDE}, got {}", self.height));
        }
        if self.spp == 0 {
            return Err("spp must be at least 1".into());
        }
        if self.max_depth == 0 {
            return Err("max-depth must be at least 1".into());
        }
        if !matches!(self.wavelengths_per_path, 1 | 4) {
            return Err(format!(
                "wavelengths per path must be 1 or 4, got {}",
                self.wavelengths_per_path
            ));
        }
        if let Some(t) = self.time_budget {
            if t.is_zero() {
                return Err("time budget must be positive".into());
            }
        }
        if let Some(e) = self.target_error {
            if !(e.is_finite() && e > 0.0 && e <= 1.0) {
                return Err(format!("target error must be in (0, 1], got {e}"));
            }
        }
        if let Some(b) = self.background {
            if !b.iter().all(|c| c.is_finite() && *c >= 0.0) {
                return Err(format!("background must be finite and ≥ 0, got {b:?}"));
            }
        }
        self.ground.validate()?;
        if let Exposure::Manual(ev) | Exposure::Relative(ev) = self.exposure {
            if !ev.is_finite() {
                return Err(format!("exposure must be finite, got {ev}"));
            }
        }
        Ok(())
    }
}

impl RenderSettings {
    /// The units of the background colour (and of the report line): the override, else
    /// Blender when any loaded file was written by Blender's exporter, else nits.
    pub fn background_units(&self, files: &[(PathBuf, EmissiveUnits)]) -> EmissiveUnits {
        self.emissive_units.unwrap_or_else(|| {
            if files.iter().any(|(_, u)| *u == EmissiveUnits::Blender) {
                EmissiveUnits::Blender
            } else {
                EmissiveUnits::Nits
            }
        })
    }
}
