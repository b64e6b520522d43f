//! What the estimates along one path share: the scene they read ([`SceneView`]), the
//! settings and counters ([`PathSettings`], [`PathStats`]), the per-path context the
//! surface, volume and next-event code take (`Tracer`) and the state carried from vertex to
//! vertex (`PathState`). A leaf of the integrator: `path.rs`, `direct.rs` and `volume.rs`
//! all import it and not each other's types.

use crate::accel::SceneGeometry;
use crate::lights::{LightContext, LightSet};
use crate::material::MaterialTable;
use crate::media::{MediaSet, PathMedia};
use crate::sampling::Sampler;
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// Share of scattering directions in media steered towards the nearest point or spot
/// light ([`crate::sampling::angular`]), the rest sampled by the phase function; one-sample
/// MIS over both (balance heuristic). 0.5 measured best of 0.25 / 0.5 on
/// `scenes/streetlamp.toml` (README, "Lamp halos in fog").
pub const LAMP_GUIDE_SHARE: f32 = 0.5;

/// Everything the path tracer reads; borrowed from the ECS resources for one pass.
#[derive(Clone, Copy, Debug)]
pub struct SceneView<'a> {
    /// Triangles and BVH.
    pub geometry: &'a SceneGeometry,
    /// Materials and textures.
    pub materials: &'a MaterialTable,
    /// Lights.
    pub lights: &'a LightSet,
    /// Participating media (may be empty).
    pub media: &'a MediaSet,
}

/// Path-tracer parameters.
#[derive(Clone, Copy, Debug)]
pub struct PathSettings {
    /// Longest path depth (≥ 1), Mitsuba convention.
    pub max_depth: u32,
    /// Most volume scattering events between two surface events (`u32::MAX` = unbounded).
    pub max_volume_events: u32,
    /// Equiangular sampling towards point and spot lights in analytic media, MIS-combined
    /// with distance sampling (off: distance sampling alone).
    pub equiangular: bool,
    /// Steer a share of the scattering directions in media towards the nearest point or
    /// spot light ([`LAMP_GUIDE_SHARE`]; off: the phase function alone).
    pub lamp_guiding: bool,
}

/// Per-thread counters (no atomics in the hot loop).
#[derive(Clone, Copy, Debug, Default)]
pub struct PathStats {
    /// Rays traced (closest-hit and shadow).
    pub rays: u64,
    /// Tracking walks that hit the step cap (counted, treated as absorbed).
    pub capped_walks: u64,
}

/// What the estimates along one path read (scene, wavelengths, settings, media) and
/// advance (the sample sequence, the counters); the tracking RNG stays apart because delta
/// tracking lends it to its collision callback.
pub(super) struct Tracer<'a, 's> {
    /// The scene.
    pub scene: &'a SceneView<'s>,
    /// The path's media at its wavelengths (`None`: no medium, or the surface-only pass).
    pub media: Option<&'a PathMedia<'s>>,
    /// The path's wavelengths.
    pub lambda: &'a SampledWavelengths,
    /// The sample sequence.
    pub sampler: &'a mut Sampler,
    /// Ray and walk counters.
    pub stats: &'a mut PathStats,
    /// Depth and volume budgets, estimator switches.
    pub settings: &'a PathSettings,
}

/// What a path carries from vertex to vertex (the locals of PBR 4e §14.2.3's `Li`).
pub(super) struct PathState {
    /// Radiance gathered so far.
    pub l: SampledSpectrum,
    /// Throughput.
    pub beta: SampledSpectrum,
    /// Rescaled path pdf as sampled (unidirectional), per wavelength.
    pub r_u: SampledSpectrum,
    /// Rescaled path pdf had the last vertex come from light sampling.
    pub r_l: SampledSpectrum,
    /// The last scattering was a delta lobe (or the camera): emitters hit next get full
    /// weight.
    pub specular: bool,
    /// Where the previous vertex chose its light (MIS of emitters found by scattering).
    pub prev_ctx: LightContext,
    /// Product of η'² over refractions so far: Russian roulette looks at the radiance the
    /// path carries, not at the 1/η'² scaling inside glass (PBR 4e §14.1.2).
    pub eta_scale: f32,
    /// Path depth (Mitsuba convention: surface and volume vertices).
    pub depth: u32,
    /// Volume scattering events since the last surface event.
    pub volume_events: u32,
}
