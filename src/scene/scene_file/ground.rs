//! `[ground]`: the ground under a bare asset (see `brume::app::GroundSettings`).

use crate::scene::error::SceneErrorKind as K;
use serde::Deserialize;

/// `[ground]`. All optional; absent keys keep the defaults (`mode = "auto"`: a ground only
/// under the default sky; height: the bottom of the asset's bounds; albedo 0.3; infinite).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSection {
    /// `"auto"`, `"on"`, `"off"` or `"shadow-catcher"` (also spelt `"shadow_catcher"`).
    pub mode: Option<String>,
    /// Height of the ground plane (world Y), m, finite.
    pub height_m: Option<f32>,
    /// Diffuse albedo (linear grey), in [0, 1].
    pub albedo: Option<f32>,
    /// Diameter of the ground disc, m, finite and > 0; absent = an infinite plane.
    pub size_m: Option<f32>,
}

/// The ground modes `mode` accepts.
pub const GROUND_MODES: [&str; 5] = ["auto", "on", "off", "shadow-catcher", "shadow_catcher"];

/// Range checks on `[ground]`.
pub(super) fn validate_ground(g: &GroundSection) -> Result<(), K> {
    let bad =
        |key: &str, message: String| K::InvalidValue { key: format!("ground.{key}"), message };
    if let Some(m) = &g.mode {
        let lower = m.trim().to_ascii_lowercase();
        if !GROUND_MODES.contains(&lower.as_str()) {
            return Err(bad(
                "mode",
                format!("`{m}` is not a ground mode (expected auto, on, off or shadow-catcher)"),
            ));
        }
    }
    if let Some(h) = g.height_m.filter(|h| !h.is_finite()) {
        return Err(bad("height_m", format!("{h}: must be finite (metres)")));
    }
    if let Some(a) = g.albedo.filter(|a| !(a.is_finite() && (0.0..=1.0).contains(a))) {
        return Err(bad("albedo", format!("{a}: must be in [0, 1]")));
    }
    if let Some(s) = g.size_m.filter(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(bad("size_m", format!("{s}: must be finite and > 0 (metres)")));
    }
    Ok(())
}
