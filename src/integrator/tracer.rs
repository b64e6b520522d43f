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
/// `scenes/streetlamp.toml` (`docs/performance.md`, "Lamp halos in fog").
pub const LAMP_GUIDE_SHARE: f32 = 0.5;

/// Share of the scattering directions in a forward-scattering medium drawn from a
/// Henyey–Greenstein lobe about the sun (g = the medium's mean cosine) instead of the phase
/// function, MIS-combined with it (one-sample balance heuristic over the mixture). The next
/// vertex's sun estimate carries the phase function towards the sun; steering some paths
/// to travel sunwards lowers the spread of that factor over the higher scattering orders.
/// Chosen by measurement on fogfield (g = 0.7): shares 0.15–0.3 give the same, lowest
/// error; 0.5 is no better than none, and a lobe narrower or wider than the medium's
/// (g = 0.9, 0.5) is worse than none.
pub const SUN_GUIDE_SHARE: f32 = 0.2;

/// Least mean cosine of a medium's phase function for steering towards the sun: below it
/// the phase function itself spreads paths nearly evenly and the lobe would only cost.
pub const SUN_GUIDE_MIN_G: f32 = 0.3;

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
    /// Steer a share of the scattering directions in forward-scattering media towards
    /// the sun ([`SUN_GUIDE_SHARE`]; off: the phase function alone).
    pub sun_guiding: bool,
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

/// Path depth from which Russian roulette may end paths.
pub const RR_START_DEPTH: u32 = 5;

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

impl PathState {
    /// Russian roulette on the MIS-normalised throughput with refraction's 1/η'² taken out
    /// (PBR 4e §14.2.3), from depth [`RR_START_DEPTH`] on, at surface and medium vertices
    /// alike. `u` is drawn at every vertex by the caller, so the sample dimensions that
    /// follow do not depend on whether roulette ran. Returns false when the path ends.
    #[inline]
    pub fn survives_roulette(&mut self, u: f32) -> bool {
        let rr_beta = self.beta * self.eta_scale / self.r_u.average();
        if self.depth >= RR_START_DEPTH && rr_beta.max_component() < 1.0 {
            let q = (1.0 - rr_beta.max_component()).max(0.0);
            if u < q {
                return false;
            }
            self.beta /= 1.0 - q;
        }
        true
    }
}
