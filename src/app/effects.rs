//! What the scene calls for. Recorded after Build so `brume info` can print it and the
//! integrator can be chosen for it: effects that are absent run no code per ray.

use std::fmt;

use bevy_ecs::prelude::*;

/// The effects a render simulates.
#[derive(Resource, Debug, Default, Clone, PartialEq, Eq)]
pub struct Effects {
    /// Triangle geometry present.
    pub triangles: bool,
    /// Punctual lights (directional, point, spot).
    pub punctual_lights: usize,
    /// Emissive triangles sampled as area lights.
    pub emissive_triangles: usize,
    /// A uniform background.
    pub background: bool,
    /// Base-colour / normal / metallic-roughness / emissive textures.
    pub textures: bool,
    /// Normal maps.
    pub normal_maps: bool,
    /// Alpha-masked or blended surfaces (stochastic transparency).
    pub alpha: bool,
    /// Metallic or glossy (GGX) surfaces.
    pub glossy: bool,
    /// Unlit surfaces.
    pub unlit: bool,
    /// The default sun was added because the scene had no light.
    pub default_light: bool,
}

impl fmt::Display for Effects {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut on = Vec::new();
        if self.triangles {
            on.push("surfaces (triangles, BVH)".to_string());
        }
        if self.punctual_lights > 0 {
            on.push(format!("punctual lights ({})", self.punctual_lights));
        }
        if self.emissive_triangles > 0 {
            on.push(format!("emissive triangles ({})", self.emissive_triangles));
        }
        if self.background {
            on.push("uniform background".into());
        }
        if self.textures {
            on.push("textures".into());
        }
        if self.normal_maps {
            on.push("normal maps".into());
        }
        if self.alpha {
            on.push("alpha mask/blend".into());
        }
        if self.glossy {
            on.push("glossy GGX".into());
        }
        if self.unlit {
            on.push("unlit".into());
        }
        if self.default_light {
            on.push("default sun (scene has no light)".into());
        }
        if on.is_empty() {
            on.push("nothing (empty scene)".into());
        }
        write!(f, "{}", on.join(", "))?;
        write!(f, "; not simulated: participating media, sky")
    }
}
