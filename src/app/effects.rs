//! What the scene calls for. Recorded after Build so `brume info` can print it and the
//! integrator can be chosen for it: effects that are absent run no code per ray.

use std::fmt;

use bevy_ecs::prelude::*;

/// One participating medium of the render.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MediumEffect {
    /// Name.
    pub name: String,
    /// Kind (homogeneous, height fog, voxel grid).
    pub kind: &'static str,
    /// Estimators used for it.
    pub estimator: &'static str,
}

/// The effects a render simulates.
#[derive(Resource, Debug, Default, Clone, PartialEq, Eq)]
pub struct Effects {
    /// Triangle geometry present.
    pub triangles: bool,
    /// Punctual lights (directional, point, spot).
    pub punctual_lights: usize,
    /// Emissive triangles sampled as area lights.
    pub emissive_triangles: usize,
    /// Instances of shared meshes traced through the two-level BVH (0: one level).
    pub instances: usize,
    /// Analytic shapes (spheres, planes, discs, boxes).
    pub shapes: usize,
    /// Emissive spheres sampled as lights.
    pub emissive_spheres: usize,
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
    /// A default light was added because the scene had no light: the default daylight sky
    /// and sun ([`Effects::default_sky`]), or (with `--sky none`) the default sun alone.
    pub default_light: bool,
    /// The default daylight sky and sun were added (see [`super::DefaultLook`]).
    pub default_sky: bool,
    /// The ground that was added, described (see [`super::GroundSettings`]).
    pub ground: Option<String>,
    /// Participating media (empty: the surface-only integrator runs).
    pub media: Vec<MediumEffect>,
    /// Some medium coefficient depends on wavelength (spectral MIS matters).
    pub chromatic_media: bool,
    /// Equiangular sampling towards point/spot lights is on (media analytic, lights present).
    pub equiangular: bool,
    /// Scattering directions in media are partly steered towards the nearest lamp.
    pub lamp_guiding: bool,
    /// Scattering directions in forward-scattering media are partly steered towards the sun.
    pub sun_guiding: bool,
    /// Volume scattering events allowed between surface events (`u32::MAX` = unbounded).
    pub volume_budget: u32,
    /// The sky, described (None: no sky).
    pub sky: Option<String>,
    /// How next-event estimation chooses among the lights, in words.
    pub light_sampler: String,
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
        if self.instances > 0 {
            on.push(format!("instancing ({} instances, two-level BVH)", self.instances));
        }
        if self.shapes > 0 {
            on.push(format!("analytic shapes ({})", self.shapes));
        }
        if self.emissive_spheres > 0 {
            on.push(format!("emissive spheres ({})", self.emissive_spheres));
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
        // The default sky is described with the sky (below).
        if self.default_light && !self.default_sky {
            on.push("default sun (scene has no light)".into());
        }
        if let Some(g) = &self.ground {
            on.push(format!("ground: {g}"));
        }
        for m in &self.media {
            on.push(format!("medium '{}' ({}: {})", m.name, m.kind, m.estimator));
        }
        if !self.media.is_empty() {
            if self.chromatic_media {
                on.push("chromatic media (hero-wavelength spectral MIS)".into());
            }
            if self.equiangular {
                on.push(
                    "equiangular sampling towards point/spot lights (MIS with distance sampling)"
                        .into(),
                );
            }
            if self.lamp_guiding {
                on.push("scattering directions steered towards the nearest lamp (MIS with the phase function)".into());
            }
            if self.sun_guiding {
                on.push("scattering directions in forward-scattering fog partly steered towards the sun (MIS with the phase function)".into());
            }
            match self.volume_budget {
                u32::MAX => on.push("volume scattering: unbounded".into()),
                0 => on.push("volume scattering: off (attenuation only, N = 0)".into()),
                n => {
                    on.push(format!("volume scattering: at most {n} events between surface events"))
                }
            }
        }
        if let Some(sky) = &self.sky {
            on.push(sky.clone());
        }
        if !self.light_sampler.is_empty() && self.light_sampler != "no light" {
            on.push(format!("light selection: {}", self.light_sampler));
        }
        if on.is_empty() {
            on.push("nothing (empty scene)".into());
        }
        write!(f, "{}", on.join(", "))?;
        let mut off = Vec::new();
        if self.media.is_empty() {
            off.push("participating media (none in the scene)");
        }
        if self.sky.is_none() {
            off.push("sky (none in the scene)");
        }
        if !off.is_empty() {
            write!(f, "; not simulated: {}", off.join(", "))?;
        }
        Ok(())
    }
}
