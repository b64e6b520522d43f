//! What the scene calls for: the single record of what a render simulates. Recorded at
//! the end of Build ([`Effects::record`]); the Render stage chooses the integrator from it
//! (no media recorded: the surface-only path tracer; the volume budget, equiangular
//! sampling and lamp guiding as recorded), and `brume info` prints it. Effects that are
//! absent run no code per ray.

use crate::integrator::SUN_GUIDE_MIN_G;
use std::fmt;

use bevy_ecs::prelude::*;
use glam::Vec3;

use super::look::DefaultLook;
use super::settings::RenderSettings;
use crate::accel::SceneGeometry;
use crate::lights::{Light, LightSet};
use crate::material::MaterialTable;
use crate::media::MediaSet;
use crate::scene::AlphaMode;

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
    /// Participating media (empty: the surface-only integrator runs, handed no media).
    pub media: Vec<MediumEffect>,
    /// Some medium coefficient depends on wavelength (spectral MIS matters).
    pub chromatic_media: bool,
    /// Equiangular sampling towards point/spot lights is on (media analytic, lights present).
    pub equiangular: bool,
    /// Scattering directions in media are partly steered towards the nearest lamp.
    pub lamp_guiding: bool,
    /// Scattering directions in forward-scattering media are partly steered towards the sun.
    pub sun_guiding: bool,
    /// Volume scattering events allowed between surface events (`u32::MAX` = unbounded);
    /// the integrator's budget.
    pub volume_budget: u32,
    /// The sky, described (None: no sky).
    pub sky: Option<String>,
    /// How next-event estimation chooses among the lights, in words.
    pub light_sampler: String,
    /// A transparent film (Cycles' Film ▸ Transparent): camera rays that escape leave the
    /// background out (colour 0, α 0), the shadow catcher is a shadow matte (colour 0,
    /// α = 1 − shadow ratio), and the outputs are RGBA. `--transparent` /
    /// `[render] transparent` decide; unset, it is on exactly for a shadow catcher over an
    /// environment that is black below the horizon (an analytic or the default sky, or
    /// none), where the catcher would otherwise show black: the compositing setup a
    /// Blender user makes (shadow catcher + transparent film) is the only useful one there.
    pub transparent: bool,
    /// [`Effects::transparent`] was turned on automatically (not asked for).
    pub transparent_auto: bool,
}

/// Whether nothing arrives from below the horizon: straight down and at 30° below the
/// horizon in four azimuths, at four wavelengths across the visible range (an analytic
/// sky is exactly 0 there; an environment map or a uniform background is not).
fn black_below_horizon(lights: &LightSet) -> bool {
    let lambda = crate::spectral::SampledWavelengths::sample_visible(0.5);
    let (c, s) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
    [
        Vec3::NEG_Y,
        Vec3::new(c, -s, 0.0),
        Vec3::new(-c, -s, 0.0),
        Vec3::new(0.0, -s, c),
        Vec3::new(0.0, -s, -c),
    ]
    .iter()
    .all(|&w| lights.environment_radiance(w, &lambda).is_black())
}

/// What [`Effects::record`] reads: the Build stage's results.
#[derive(Debug, Clone, Copy)]
pub struct EffectsInputs<'a> {
    /// The packed geometry.
    pub geometry: &'a SceneGeometry,
    /// The packed materials.
    pub materials: &'a MaterialTable,
    /// The light sampler.
    pub lights: &'a LightSet,
    /// The uniform background radiance (film units), if any.
    pub background: Option<Vec3>,
    /// The render settings.
    pub settings: &'a RenderSettings,
    /// The media to track.
    pub media: &'a MediaSet,
    /// The sky, described (`None`: no sky).
    pub sky: Option<&'a str>,
    /// What the default look added, if anything.
    pub look: Option<&'a DefaultLook>,
    /// The default sun was added (the scene had no light and no sky).
    pub default_sun: bool,
}

impl Effects {
    /// The effects of a built scene.
    pub fn record(i: &EffectsInputs<'_>) -> Self {
        let (g, materials, lights, media, settings) =
            (i.geometry, i.materials, i.lights, i.media, i.settings);
        let default_sky = i.look.is_some_and(|l| l.sky);
        let mut used = vec![false; materials.materials.len()];
        for m in g.materials_used() {
            if let Some(u) = used.get_mut(m as usize) {
                *u = true;
            }
        }
        let used_mats =
            || materials.materials.iter().zip(&used).filter(|(_, u)| **u).map(|(m, _)| m);
        let catcher = i.look.and_then(|l| l.ground).is_some_and(|g| g.shadow_catcher);
        let transparent_auto =
            settings.transparent.is_none() && catcher && black_below_horizon(lights);
        Effects {
            transparent: settings.transparent.unwrap_or(transparent_auto),
            transparent_auto,
            triangles: !g.is_empty(),
            punctual_lights: lights
                .lights()
                .iter()
                .filter(|l| {
                    matches!(
                        l,
                        Light::Directional { .. } | Light::Point { .. } | Light::Spot { .. }
                    )
                })
                .count(),
            emissive_triangles: lights.emissive_triangle_count(),
            instances: g.instance_count(),
            shapes: g.shape_count(),
            emissive_spheres: lights.emissive_sphere_count(),
            background: i.background.is_some_and(|b| b.max_element() > 0.0),
            textures: used_mats().any(|m| {
                m.base_color_texture.is_some()
                    || m.metallic_roughness_texture.is_some()
                    || m.normal_texture.is_some()
                    || m.emissive_texture.is_some()
                    || m.specular_texture.is_some()
                    || m.specular_color_texture.is_some()
            }),
            normal_maps: used_mats().any(|m| m.normal_texture.is_some()),
            alpha: used_mats().any(|m| m.alpha_mode != AlphaMode::Opaque),
            glossy: used_mats().any(|m| m.metallic > 0.0 || m.specular_factor > 0.0),
            unlit: used_mats().any(|m| m.unlit),
            default_light: default_sky || i.default_sun,
            default_sky,
            ground: i.look.and_then(|l| l.ground).map(|g| {
                format!(
                    "{} (albedo {}) at height {} m",
                    g.describe_shape(),
                    g.albedo,
                    crate::scene::round_sig(g.height_m, 4)
                )
            }),
            media: media
                .media()
                .iter()
                .map(|m| MediumEffect {
                    name: m.name.clone(),
                    kind: m.kind_name(),
                    estimator: m.estimator(),
                })
                .collect(),
            chromatic_media: media.is_chromatic(),
            equiangular: settings.equiangular
                && !media.is_empty()
                && !media.has_grid()
                && lights.has_positional(),
            lamp_guiding: settings.lamp_guiding
                && !media.is_empty()
                && lights.nearest_lamp(Vec3::ZERO).is_some(),
            sun_guiding: settings.sun_guiding
                && media.media().iter().any(|m| m.phase.mean_cosine() >= SUN_GUIDE_MIN_G)
                && lights.sun_direction().is_some(),
            volume_budget: settings.max_volume_events,
            light_sampler: lights.sampler_description(),
            sky: i.sky.map(|s| {
                if default_sky {
                    format!("default daylight sky (the scene has none): {s}")
                } else {
                    s.to_string()
                }
            }),
        }
    }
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
        if self.transparent {
            on.push(if self.transparent_auto {
                "transparent film (automatic: a shadow catcher under a sky black below the horizon; --transparent=false: opaque)".into()
            } else {
                "transparent film (background α 0, premultiplied RGBA EXR, straight-alpha RGBA PNG)".into()
            });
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
