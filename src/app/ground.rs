//! The ground a bare asset stands on: when it is added and what it is (`--ground`,
//! `[ground]`). A leaf: the render settings and the default-look system both read it.

/// Albedo of the default ground (linear, grey): 0.3, a concrete/dry-soil value and the
/// default sky's own ground albedo, so the sky's horizon and the disc agree.
pub const DEFAULT_GROUND_ALBEDO: f32 = 0.3;

/// Whether a ground is added (`--ground`, `[ground] mode`), and what it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum GroundMode {
    /// Added exactly when the default sky is (bare assets).
    #[default]
    Auto,
    /// Always added.
    On,
    /// Never added.
    Off,
    /// Always added, as a shadow catcher (Cycles' "Shadow Catcher"): camera rays do not see
    /// the ground itself, only the shadows the objects cast on it, over what lies behind it
    /// (the environment or background); every other ray sees the diffuse ground. See
    /// `integrator/catcher.rs` for the estimator. Under a sky black below the horizon it
    /// makes the film transparent unless told otherwise (the catcher is then a shadow
    /// matte; [`super::Effects::transparent`]).
    ShadowCatcher,
}

impl std::str::FromStr for GroundMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Self::Auto),
            "on" => Ok(Self::On),
            "off" => Ok(Self::Off),
            "shadow-catcher" | "shadow_catcher" => Ok(Self::ShadowCatcher),
            _ => Err(format!(
                "`{s}` is not a ground mode (expected auto, on, off or shadow-catcher)"
            )),
        }
    }
}

/// The ground's settings. Valid ranges are checked by [`GroundSettings::validate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundSettings {
    /// When a ground is added.
    pub mode: GroundMode,
    /// Height of the ground plane, m (world Y, finite); `None` = the bottom of the asset's
    /// bounds.
    pub height_m: Option<f32>,
    /// Diffuse albedo, linear, in [0, 1].
    pub albedo: f32,
    /// Diameter of the ground disc, m (finite, > 0); `None` = infinite (a plane).
    pub size_m: Option<f32>,
}

impl Default for GroundSettings {
    fn default() -> Self {
        Self { mode: GroundMode::Auto, height_m: None, albedo: DEFAULT_GROUND_ALBEDO, size_m: None }
    }
}

impl GroundSettings {
    /// Check ranges; the message names the setting.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.albedo.is_finite() && (0.0..=1.0).contains(&self.albedo)) {
            return Err(format!("ground albedo must be in [0, 1], got {}", self.albedo));
        }
        if let Some(h) = self.height_m.filter(|h| !h.is_finite()) {
            return Err(format!("ground height must be finite (m), got {h}"));
        }
        if let Some(s) = self.size_m.filter(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(format!("ground size must be a finite length > 0 (m), got {s}"));
        }
        Ok(())
    }
}
