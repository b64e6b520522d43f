//! `[render]`: image and integrator settings, and their range checks.

use crate::scene::error::SceneErrorKind as K;
use serde::Deserialize;

/// Tone-mapping operator names accepted by `render.tone_map`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ToneMap {
    /// Clamp to [0, 1].
    Clamp,
    /// Reinhard x/(1+x).
    Reinhard,
    /// ACES filmic fit.
    Aces,
    /// Khronos PBR Neutral.
    KhronosNeutral,
}

/// `[render]`. All optional.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSection {
    /// Image width, px, 1..=16384.
    pub width: Option<u32>,
    /// Image height, px, 1..=16384.
    pub height: Option<u32>,
    /// Samples per pixel, ≥ 1.
    pub spp: Option<u32>,
    /// Maximum path vertices, ≥ 1.
    pub max_depth: Option<u32>,
    /// Random seed.
    pub seed: Option<u64>,
    /// Tone-mapping operator.
    pub tone_map: Option<ToneMap>,
    /// Exposure offset from automatic exposure, EV (stops, finite; as `--exposure`);
    /// absent = 0.
    pub exposure: Option<f32>,
    /// Absolute exposure, EV (scale `2^EV` on film units, finite; as `--exposure-abs`);
    /// replaces automatic exposure. Not with `exposure`.
    pub exposure_abs: Option<f32>,
    /// Most volume scattering events between two surface events (the seed paper's N);
    /// 0 = attenuation only, 1 = single scattering; absent = unbounded.
    pub max_volume_events: Option<u32>,
    /// Uniform background, linear RGB in the scene's emission units (nits, or
    /// W·m⁻²·sr⁻¹ when the assets come from Blender or `emissive_units = "blender"`),
    /// each ≥ 0.
    pub background: Option<[f32; 3]>,
    /// How the assets' emissive factors are read: `"nits"` or `"blender"`; absent = per
    /// file (Blender's exporter → blender, else nits).
    pub emissive_units: Option<String>,
    /// `"on"` (default): meshes placed more than once are instanced through a two-level
    /// BVH; `"off"`: every copy is flattened.
    pub instancing: Option<String>,
    /// `"bvh"` (default), `"power"` or `"uniform"`: how next-event estimation chooses a
    /// light (see `brume::lights::LightSampler`).
    pub light_sampler: Option<String>,
    /// A transparent film (as `--transparent`): background α 0, premultiplied RGBA EXR,
    /// straight-alpha RGBA PNG; absent = automatic (on for a shadow catcher over a sky that
    /// is black below the horizon).
    pub transparent: Option<bool>,
}

/// Range checks on `[render]` that serde's types cannot express.
pub(super) fn validate_render(r: &RenderSection) -> Result<(), K> {
    for (name, v) in [("width", r.width), ("height", r.height)] {
        if let Some(v) = v {
            if !(1..=16384).contains(&v) {
                return Err(K::InvalidValue {
                    key: format!("render.{name}"),
                    message: format!("{v} not in 1..=16384"),
                });
            }
        }
    }
    for (name, v) in [("spp", r.spp), ("max_depth", r.max_depth)] {
        if v == Some(0) {
            return Err(K::InvalidValue {
                key: format!("render.{name}"),
                message: "must be ≥ 1".into(),
            });
        }
    }
    if let Some(b) = r.background {
        if !b.iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Err(K::InvalidValue {
                key: "render.background".into(),
                message: format!("{b:?}: each component must be finite and ≥ 0"),
            });
        }
    }
    if let Some(u) = &r.emissive_units {
        u.parse::<crate::scene::EmissiveUnits>()
            .map_err(|m| K::InvalidValue { key: "render.emissive_units".into(), message: m })?;
    }
    if let Some(i) = &r.instancing {
        i.parse::<crate::scene::Instancing>()
            .map_err(|m| K::InvalidValue { key: "render.instancing".into(), message: m })?;
    }
    if let Some(v) = &r.light_sampler {
        if crate::scene::LightSampler::from_name(v.trim()).is_none() {
            return Err(K::InvalidValue {
                key: "render.light_sampler".into(),
                message: format!("`{v}` is not a light sampler (expected bvh, power or uniform)"),
            });
        }
    }
    for (name, v) in [("exposure", r.exposure), ("exposure_abs", r.exposure_abs)] {
        if v.is_some_and(|e| !e.is_finite()) {
            return Err(K::InvalidValue {
                key: format!("render.{name}"),
                message: "must be finite".into(),
            });
        }
    }
    if r.exposure.is_some() && r.exposure_abs.is_some() {
        return Err(K::InvalidValue {
            key: "render.exposure_abs".into(),
            message: "give exposure (an offset from automatic exposure) or exposure_abs \
                      (absolute), not both"
                .into(),
        });
    }
    Ok(())
}
