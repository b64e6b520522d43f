//! Light sources and their sampling for next-event estimation: punctual lights
//! (directional, point, spot: KHR_lights_punctual), emissive triangles, spheres and discs,
//! a uniform environment (background), the sky and the sun. One light is chosen per
//! estimate by a [`LightSampler`] (`select.rs`): by default a light BVH that knows where
//! the shading point is (`bvh.rs`, `bounds.rs`), or by power (PBR 4e §12.6.2).
//!
//! Photometric inputs (lux, candela) become spectral radiometric quantities with
//! [`NITS_TO_RADIANCE`](crate::material::NITS_TO_RADIANCE): the light's RGB colour is upsampled as an illuminant spectrum
//! (D65-based), so 1 lux of white light is `683 lm/W · ∫E ȳ dλ = 1`.

mod bounds;
mod build;
mod bvh;
mod defaults;
mod emitters;
mod sample;
mod select;
mod sphere;
pub use bounds::LightBounds;
pub use bvh::LightBvh;
pub use defaults::{
    DEFAULT_SUN_LUX, DEFAULT_SUN_NAME, SceneLighting, SceneLights, SceneLightsRequest,
    build_scene_lights, default_sun, default_sun_direction, has_plain_emission, is_bare,
    needs_default_light,
};
pub use sample::{range_window, spot_falloff};
pub use select::{
    GlossyLobe, LightContext, LightSampler, MAX_PHASE_G, PhaseLobe, SegmentContext, defensive_share,
};
pub use sphere::{SpherePointSample, sample_sphere, sphere_pdf};

use glam::{Vec2, Vec3};
use select::Selector;

use crate::accel::{SceneGeometry, SurfaceGeometry, SurfaceHit};
use crate::material::MaterialTable;
use crate::sampling::uniform_sphere_pdf;
use crate::sky::{SkyTable, Sun};
use crate::spectral::{RgbIlluminantSpectrum, SampledSpectrum, SampledWavelengths};

/// The sky as a light: its tabulated radiance (the seed's "stored sky data", sampled by
/// luminance) and its sun disc.
#[derive(Clone, Debug)]
pub struct SkyLight {
    /// Sky without the sun, tabulated over directions.
    pub table: SkyTable,
    /// The sun disc, if any (and above the horizon).
    pub sun: Option<Sun>,
}

/// A light in the renderer's form.
#[derive(Clone, Copy, Debug)]
pub enum Light {
    /// Parallel light from direction `w_light` (unit, pointing *towards* the light).
    Directional {
        /// Unit direction towards the light.
        w_light: Vec3,
        /// Spectral irradiance on a surface facing the light (W·m⁻²·nm⁻¹ shape × scale).
        irradiance: RgbIlluminantSpectrum,
    },
    /// Isotropic point light.
    Point {
        /// Position, m.
        p: Vec3,
        /// Spectral radiant intensity, W·sr⁻¹·nm⁻¹.
        intensity: RgbIlluminantSpectrum,
        /// Range cut-off, m, (0, ∞]: the glTF `range` with its smooth window
        /// ([`range_window`]); ∞ when the file gives none.
        range_m: f32,
    },
    /// Spot light with the KHR_lights_punctual smooth cone falloff.
    Spot {
        /// Position, m.
        p: Vec3,
        /// Unit axis, the direction the light travels.
        axis: Vec3,
        /// cos of the inner cone angle.
        cos_inner: f32,
        /// cos of the outer cone angle.
        cos_outer: f32,
        /// Spectral radiant intensity on the axis, W·sr⁻¹·nm⁻¹.
        intensity: RgbIlluminantSpectrum,
        /// Range cut-off, m, (0, ∞] (see `Point`).
        range_m: f32,
    },
    /// An emissive triangle of [`SceneGeometry`], sampled uniformly by area.
    Triangle {
        /// Instance ([`crate::accel::NO_INSTANCE`]: the world set).
        inst: u32,
        /// Triangle index within the world set or the instance's prototype.
        tri: u32,
    },
    /// Two coplanar emissive triangles of the world set that share an edge and a material
    /// with untextured emission (a quad, as Blender's exporter writes an area light or a
    /// window): one light, sampled uniformly by area over both, so that a quad lamp
    /// is one light to the selection (a scene lit by one keeps the one-light path).
    TrianglePair {
        /// The two triangles (world set).
        tris: [u32; 2],
        /// Share of the first triangle's area, in (0, 1).
        split: f32,
        /// Area of both, m².
        area: f32,
    },
    /// An emissive disc, sampled uniformly by area (concentric mapping).
    Disc {
        /// Disc primitive index (world set).
        prim: u32,
        /// The disc (world space).
        disc: crate::geometry::Disc,
    },
    /// An emissive sphere, sampled by the cone it subtends (see [`sample_sphere`]).
    Sphere {
        /// Sphere primitive index.
        prim: u32,
        /// The sphere (world space).
        sphere: crate::geometry::Sphere,
    },
    /// Uniform radiance from every direction (an environment at infinity).
    Uniform {
        /// Spectral radiance.
        radiance: RgbIlluminantSpectrum,
    },
    /// The sky dome (see [`SkyLight`]).
    Sky,
    /// The sun disc, a cone of directions (see [`SkyLight`]).
    Sun,
}

/// Where a shadow ray for a light sample must go.
#[derive(Clone, Copy, Debug)]
pub enum ShadowTarget {
    /// To a point in space (punctual lights).
    Point(Vec3),
    /// To infinity along the sampled direction.
    Infinite,
    /// To a point on a surface (needs its own offset).
    Surface {
        /// Point.
        p: Vec3,
        /// Its error bound.
        p_error: Vec3,
        /// Its geometric normal.
        n: Vec3,
    },
}

/// One light sample for next-event estimation.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Index of the sampled light.
    pub light: u32,
    /// Incident radiance (or irradiance for delta lights) arriving along `wi`.
    pub li: SampledSpectrum,
    /// Unit direction from the shading point towards the light.
    pub wi: Vec3,
    /// Probability density of this sample with respect to solid angle, including the
    /// light-selection probability; for delta lights, just the selection probability.
    pub pdf: f32,
    /// True for lights that BSDF sampling can never hit (no MIS).
    pub delta: bool,
    /// Shadow ray target.
    pub target: ShadowTarget,
}

/// All lights of the scene and the strategy that selects among them.
#[derive(Debug)]
pub struct LightSet {
    lights: Vec<Light>,
    selector: Selector,
    sampler: LightSampler,
    /// Per world-set primitive: index of its light, or `u32::MAX`.
    prim_light: Vec<u32>,
    /// Per prototype, per triangle: its rank among the prototype's emissive triangles, or
    /// `u32::MAX` (empty for prototypes without emitters).
    prototype_emitter: Vec<Vec<u32>>,
    /// Per instance: the light index of its first emissive triangle, or `u32::MAX` when its
    /// prototype emits nothing (its emitters follow in rank order).
    instance_light: Vec<u32>,
    environment: Option<u32>,
    sky: Option<Box<SkyLight>>,
    sky_index: Option<u32>,
    sun_index: Option<u32>,
    has_positional: bool,
    /// Point and spot lights: (position, intensity as film luminance).
    lamps: Vec<(Vec3, f32)>,
    /// See [`LightSet::sun_direction`].
    sun_direction: Option<Vec3>,
}

impl LightSet {
    /// The sky light, if any.
    pub fn sky(&self) -> Option<&SkyLight> {
        self.sky.as_deref()
    }

    /// Number of lights.
    pub fn len(&self) -> usize {
        self.lights.len()
    }

    /// True when there is no light.
    pub fn is_empty(&self) -> bool {
        self.lights.is_empty()
    }

    /// The lights.
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// Number of emissive triangles.
    pub fn emissive_triangle_count(&self) -> usize {
        self.lights
            .iter()
            .map(|l| match l {
                Light::Triangle { .. } => 1,
                Light::TrianglePair { .. } => 2,
                _ => 0,
            })
            .sum()
    }

    /// Number of emissive spheres.
    pub fn emissive_sphere_count(&self) -> usize {
        self.lights.iter().filter(|l| matches!(l, Light::Sphere { .. })).count()
    }

    /// The light-selection strategy.
    pub fn sampler(&self) -> LightSampler {
        self.sampler
    }

    /// True when light selection reads the shading point's normal and lobe (the light BVH
    /// with more than one light); the other strategies ignore everything but the point.
    #[inline]
    pub fn uses_surface_context(&self) -> bool {
        matches!(self.selector, Selector::Bvh(_))
    }

    /// What the selection strategy is, in words (`brume info`).
    pub fn sampler_description(&self) -> String {
        match &self.selector {
            Selector::Empty => "no light".into(),
            Selector::Single => "one light (always sampled)".into(),
            Selector::Power(_) => format!("by power ({} lights)", self.lights.len()),
            Selector::Uniform(n) => format!("uniform ({n} lights)"),
            Selector::Bvh(s) => {
                let bounded = self.lights.len() - s.infinite.len();
                format!(
                    "light BVH ({bounded} bounded lights, {} nodes, depth {}; {} infinite by irradiance)",
                    s.tree.node_count(),
                    s.tree.depth(),
                    s.infinite.len()
                )
            }
        }
    }

    /// Probability that [`LightSet::select`] at `ctx` picks light `i`.
    #[inline]
    pub fn pmf(&self, ctx: &LightContext, i: usize) -> f32 {
        self.selector.pmf(ctx, i)
    }

    /// True when light arrives from infinity (a background, the sky or the sun).
    pub fn has_environment(&self) -> bool {
        self.environment.is_some() || self.sky.is_some()
    }

    /// Radiance arriving from infinity when looking along `w`: background + sky + sun disc.
    #[inline]
    pub fn environment_radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let mut l = match self.environment.map(|i| self.lights[i as usize]) {
            Some(Light::Uniform { radiance }) => radiance.sample(lambda),
            _ => SampledSpectrum::ZERO,
        };
        if let Some(sky) = &self.sky {
            if self.sky_index.is_some() {
                l += sky.table.radiance(w, lambda);
            }
            if let (Some(sun), Some(_)) = (&sky.sun, self.sun_index) {
                l += sun.radiance(w, lambda);
            }
        }
        l
    }

    /// Solid-angle pdf with which [`LightSet::sample`] at `ctx` would pick direction `w`
    /// from any light at infinity (selection included; MIS of escaping rays).
    #[inline]
    pub fn environment_pdf(&self, ctx: &LightContext, w: Vec3) -> f32 {
        let mut pdf = match self.environment {
            Some(i) => self.pmf(ctx, i as usize) * uniform_sphere_pdf(),
            None => 0.0,
        };
        if let Some(sky) = &self.sky {
            if let Some(i) = self.sky_index {
                pdf += self.pmf(ctx, i as usize) * sky.table.pdf(w);
            }
            if let (Some(sun), Some(i)) = (&sky.sun, self.sun_index) {
                let p_dir = sun.pdf(w);
                if p_dir > 0.0 {
                    pdf += self.pmf(ctx, i as usize) * p_dir;
                }
            }
        }
        pdf
    }

    /// Solid-angle pdf with which [`LightSet::sample`], called at `ctx`, would produce
    /// the point `light` on emissive primitive `prim` (selection included; 0 for a
    /// primitive that is not a sampled light).
    #[inline]
    pub fn emitter_pdf(
        &self,
        hit: &SurfaceHit,
        geometry: &SceneGeometry,
        ctx: &LightContext,
        light: &SurfaceGeometry,
    ) -> f32 {
        let Some(li) = self.light_of(hit, geometry) else { return 0.0 };
        let pmf = self.pmf(ctx, li as usize);
        if !(pmf > 0.0) {
            return 0.0;
        }
        let p_ref = ctx.p;
        if let Light::Sphere { sphere, .. } = &self.lights[li as usize] {
            return pmf * sphere_pdf(sphere, p_ref, light.p, light.ng);
        }
        // Uniform area density over the light: a pair's is over both triangles.
        let area = match &self.lights[li as usize] {
            Light::TrianglePair { area, .. } => *area,
            _ => light.area,
        };
        let d = light.p - p_ref;
        let dist2 = d.length_squared();
        let cos = light.ng.dot(d).abs() / dist2.sqrt();
        if !(cos > 0.0) || !(area > 0.0) {
            return 0.0;
        }
        pmf * dist2 / (cos * area)
    }

    /// Index of the light a surface hit is on, if it is a sampled emitter.
    #[inline]
    fn light_of(&self, hit: &SurfaceHit, geometry: &SceneGeometry) -> Option<u32> {
        let li = if hit.inst == crate::accel::NO_INSTANCE {
            *self.prim_light.get(hit.prim as usize)?
        } else {
            let first = *self.instance_light.get(hit.inst as usize)?;
            if first == u32::MAX {
                return None;
            }
            let proto = geometry.instance_prototype(hit.inst);
            let rank = *self.prototype_emitter.get(proto as usize)?.get(hit.prim as usize)?;
            if rank == u32::MAX {
                return None;
            }
            first + rank
        };
        (li != u32::MAX).then_some(li)
    }

    /// Choose a light for a shading point: (index, probability).
    #[inline]
    pub fn select(&self, ctx: &LightContext, u: f32) -> Option<(usize, f32)> {
        self.selector.select(ctx, u)
    }

    /// Choose a light to sample equiangularly along a ray segment: (index, probability).
    /// With the light BVH only point and spot lights are candidates; with the other
    /// strategies any light may come back (only points can be used).
    #[inline]
    pub fn select_for_segment(&self, seg: &SegmentContext, u: f32) -> Option<(usize, f32)> {
        self.selector.select_for_segment(seg, u)
    }

    /// Probability that [`LightSet::select_for_segment`] picks light `i` for `seg`.
    #[inline]
    pub fn segment_pmf(&self, seg: &SegmentContext, i: usize) -> f32 {
        self.selector.segment_pmf(seg, i)
    }

    /// Sample one light for the shading point `ctx`.
    #[inline]
    pub fn sample(
        &self,
        ctx: &LightContext,
        u_select: f32,
        u: Vec2,
        lambda: &SampledWavelengths,
        geometry: &SceneGeometry,
        materials: &MaterialTable,
    ) -> Option<LightSample> {
        let (index, pmf) = self.select(ctx, u_select)?;
        self.sample_selected(index, pmf, ctx.p, u, lambda, geometry, materials)
    }

    /// Position of light `index` if it is a point or spot light (equiangular sampling).
    #[inline]
    pub fn position(&self, index: usize) -> Option<Vec3> {
        match self.lights.get(index)? {
            Light::Point { p, .. } | Light::Spot { p, .. } => Some(*p),
            _ => None,
        }
    }

    /// The point or spot light whose irradiance at `p` is largest (I/d²), for steering
    /// scattering directions in media; `None` without such lights, or with more than 64
    /// (a linear scan per volume vertex would then cost more than it saves).
    #[inline]
    pub fn nearest_lamp(&self, p: Vec3) -> Option<Vec3> {
        if self.lamps.is_empty() || self.lamps.len() > 64 {
            return None;
        }
        let mut best = (0.0f32, None);
        for &(q, i) in &self.lamps {
            let d2 = (q - p).length_squared().max(1e-12);
            if i / d2 > best.0 {
                best = (i / d2, Some(q));
            }
        }
        best.1
    }

    /// Unit direction towards the sky's sun (when it is a light), else towards the first
    /// directional light.
    /// (Found once at build: medium vertices ask for it.)
    #[inline]
    pub fn sun_direction(&self) -> Option<Vec3> {
        self.sun_direction
    }

    /// True when the scene has a point or spot light.
    #[inline]
    pub fn has_positional(&self) -> bool {
        self.has_positional
    }
}
