//! Light sources and their sampling for next-event estimation: punctual lights
//! (directional, point, spot: KHR_lights_punctual), emissive triangles, spheres and discs,
//! a uniform environment (background), the sky and the sun. One light is chosen per
//! estimate by a [`LightSampler`] (`select.rs`): by default a light BVH that knows where
//! the shading point is (`bvh.rs`, `bounds.rs`), or by power (PBR 4e §12.6.2).
//!
//! Photometric inputs (lux, candela) become spectral radiometric quantities with
//! [`NITS_TO_RADIANCE`]: the light's RGB colour is upsampled as an illuminant spectrum
//! (D65-based), so 1 lux of white light is `683 lm/W · ∫E ȳ dλ = 1`.

mod bounds;
mod bvh;
mod sample;
mod select;
mod sphere;
pub use bounds::LightBounds;
pub use bvh::LightBvh;
pub use sample::spot_falloff;
pub use select::{GlossyLobe, LightContext, LightSampler, SegmentContext, defensive_share};
pub use sphere::{SpherePointSample, sample_sphere, sphere_pdf};

use glam::{Vec2, Vec3};
use select::{BvhSelector, InfiniteEntry, Selector};

use crate::accel::{Prim, SceneGeometry, SurfaceGeometry, SurfaceHit};
use crate::geometry::Shape;
use crate::material::{MaterialTable, NITS_TO_RADIANCE};
use crate::sampling::{Distribution1D, uniform_sphere_pdf};
use crate::scene::{Light as SceneLight, LightKind};
use crate::sky::{SkyTable, Sun};
use crate::spectral::{
    RgbIlluminantSpectrum, SampledSpectrum, SampledWavelengths, spectrum_to_xyz,
};

/// The sky as a light: its tabulated radiance (the seed's "stored sky data", sampled by
/// luminance) and its sun disc.
#[derive(Debug)]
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
        /// Spectral intensity (W·sr⁻¹·nm⁻¹).
        intensity: RgbIlluminantSpectrum,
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
        /// Spectral intensity on the axis.
        intensity: RgbIlluminantSpectrum,
    },
    /// An emissive triangle of [`SceneGeometry`], sampled uniformly by area.
    Triangle {
        /// Instance ([`crate::accel::NO_INSTANCE`]: the world set).
        inst: u32,
        /// Triangle index within the world set or the instance's prototype.
        tri: u32,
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
}

/// Film luminance of a spectrum-valued function, averaged over a fixed stratified set of
/// wavelengths (for power estimates only: light selection needs no precision).
fn luminance_of(f: impl Fn(&SampledWavelengths) -> SampledSpectrum) -> f32 {
    const N: usize = 16;
    let mut y = 0.0;
    for k in 0..N {
        let lambda = SampledWavelengths::sample_visible((k as f32 + 0.5) / N as f32);
        y += spectrum_to_xyz(f(&lambda), &lambda).y;
    }
    (y / N as f32).max(0.0)
}

impl LightSet {
    /// Build from punctual lights, the emissive triangles of `geometry`, and an optional
    /// uniform background (linear RGB radiance in film units, i.e. RGB (1,1,1) has film
    /// luminance 1), with the default [`LightSampler`].
    pub fn build(
        punctual: &[SceneLight],
        geometry: &SceneGeometry,
        materials: &MaterialTable,
        background: Option<Vec3>,
        sky: Option<SkyLight>,
    ) -> Self {
        Self::build_with_sampler(
            punctual,
            geometry,
            materials,
            background,
            sky,
            LightSampler::default(),
        )
    }

    /// [`LightSet::build`] with a chosen light-selection strategy.
    pub fn build_with_sampler(
        punctual: &[SceneLight],
        geometry: &SceneGeometry,
        materials: &MaterialTable,
        background: Option<Vec3>,
        sky: Option<SkyLight>,
        sampler: LightSampler,
    ) -> Self {
        let mut lights = Vec::new();
        let mut power = Vec::new();
        // Per light: its bounds for the light BVH (phi = 0 for infinite lights).
        let mut bounds: Vec<LightBounds> = Vec::new();
        let mut infinite: Vec<InfiniteEntry> = Vec::new();
        let none = LightBounds { phi: 0.0, ..LightBounds::point(Vec3::ZERO, 0.0) };
        let (lo, hi) = geometry.bounds;
        let radius = if lo.cmple(hi).all() { (0.5 * (hi - lo).length()).max(1e-3) } else { 1.0 };
        let luminance = |c: Vec3| (0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z).max(0.0);
        for l in punctual {
            let color = Vec3::from(l.color).max(Vec3::ZERO);
            match l.kind {
                LightKind::Directional { illuminance } => {
                    let e = color * illuminance.max(0.0) * NITS_TO_RADIANCE;
                    lights.push(Light::Directional {
                        w_light: (-l.direction).normalize_or(Vec3::Y),
                        irradiance: RgbIlluminantSpectrum::new(e),
                    });
                    power.push(luminance(e) * std::f32::consts::PI * radius * radius);
                    infinite.push(InfiniteEntry {
                        light: (lights.len() - 1) as u32,
                        e: luminance(e),
                        dir: Some((-l.direction).normalize_or(Vec3::Y)),
                        cos_r: 1.0,
                        sin_r: 0.0,
                    });
                    bounds.push(none);
                }
                LightKind::Point { intensity } => {
                    let i = color * intensity.max(0.0) * NITS_TO_RADIANCE;
                    lights.push(Light::Point {
                        p: l.position,
                        intensity: RgbIlluminantSpectrum::new(i),
                    });
                    power.push(luminance(i) * 4.0 * std::f32::consts::PI);
                    bounds.push(LightBounds::point(l.position, luminance(i)));
                }
                LightKind::Spot { intensity, inner_cone, outer_cone } => {
                    let i = color * intensity.max(0.0) * NITS_TO_RADIANCE;
                    let outer = outer_cone.clamp(1e-4, std::f32::consts::FRAC_PI_2);
                    let inner = inner_cone.clamp(0.0, outer);
                    let (cos_inner, cos_outer) = (inner.cos(), outer.cos());
                    lights.push(Light::Spot {
                        p: l.position,
                        axis: l.direction.normalize_or(-Vec3::Y),
                        cos_inner,
                        cos_outer,
                        intensity: RgbIlluminantSpectrum::new(i),
                    });
                    // PBR 4e §12.1.3: power of the smooth cone, ≈ the mean of both cones.
                    power.push(
                        luminance(i)
                            * 2.0
                            * std::f32::consts::PI
                            * (1.0 - 0.5 * (cos_inner + cos_outer)),
                    );
                    // Full intensity inside the inner cone, falling off to the outer one.
                    bounds.push(LightBounds::point(l.position, luminance(i)).with_cone(
                        l.direction.normalize_or(-Vec3::Y),
                        inner,
                        outer - inner,
                    ));
                }
            }
        }
        // Power of an emitter from its material, area and sides. Emissive textures are not
        // integrated for the power estimate: the factor alone decides (a texture only
        // lowers the true power).
        let emitter_power = |material: u32, area: f32| {
            let m = materials.get(material);
            let nits = Vec3::from(m.emissive) * materials.emissive_units.to_nits();
            let sides = if m.double_sided { 2.0 } else { 1.0 };
            let p = luminance(nits * NITS_TO_RADIANCE) * area * std::f32::consts::PI * sides;
            (p > 0.0 && p.is_finite()).then_some(p)
        };
        // Radiance (film luminance) of an emitter's factor, and whether it emits both ways.
        let emitter_radiance = |material: u32| {
            let m = materials.get(material);
            let nits = Vec3::from(m.emissive) * materials.emissive_units.to_nits();
            (luminance(nits * NITS_TO_RADIANCE), m.double_sided)
        };
        // Bounds of a flat emitter of `area` whose emitting normals (at the corners, after
        // the shading-normal flip of `surface_at`) are `normals`: one-sided only when they
        // all agree, since the emitting side follows the interpolated normal.
        let flat_bounds = |lo: Vec3, hi: Vec3, normals: &[Vec3], material: u32, area: f32| {
            let (l, double_sided) = emitter_radiance(material);
            let agree = normals.iter().all(|n| n.dot(normals[0]) > 0.0);
            LightBounds::flat(lo, hi, l * area, normals[0], double_sided || !agree)
        };
        let corners = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut prim_light = vec![u32::MAX; geometry.prim_count()];
        for i in 0..geometry.prim_count() as u32 {
            let material = geometry.prim_material(i);
            if !materials.is_emissive(material) {
                continue;
            }
            let (area, light) = match geometry.prim(i) {
                Prim::Triangle([p0, p1, p2]) => (
                    0.5 * (p1 - p0).cross(p2 - p0).length(),
                    Light::Triangle { inst: crate::accel::NO_INSTANCE, tri: i },
                ),
                Prim::Shape(Shape::Sphere(s)) => (s.area(), Light::Sphere { prim: i, sphere: *s }),
                Prim::Shape(Shape::Disc(d)) => (d.area(), Light::Disc { prim: i, disc: *d }),
                // Other emissive shapes (planes, height fields; scene-file boxes are meshed)
                // are not sampled: BSDF sampling finds them (they get full MIS weight since
                // `emitter_pdf` is 0 for them).
                Prim::Shape(_) => continue,
            };
            let Some(p) = emitter_power(material, area) else { continue };
            let b = match &light {
                Light::Triangle { tri, .. } => {
                    let [p0, p1, p2] = geometry.triangle_positions(crate::accel::NO_INSTANCE, *tri);
                    let n =
                        corners.map(|b| geometry.surface_at(crate::accel::NO_INSTANCE, *tri, b).ng);
                    flat_bounds(p0.min(p1).min(p2), p0.max(p1).max(p2), &n, material, area)
                }
                Light::Disc { prim, disc } => {
                    let n = geometry.shape_surface(*prim, Vec3::ZERO).ng;
                    let r = Vec3::splat(disc.radius);
                    flat_bounds(disc.frame.origin - r, disc.frame.origin + r, &[n], material, area)
                }
                Light::Sphere { sphere, .. } => {
                    // A sphere of radiance L has intensity L·πr² towards every direction.
                    let (l, _) = emitter_radiance(material);
                    let r = Vec3::splat(sphere.radius);
                    LightBounds {
                        lo: sphere.frame.origin - r,
                        hi: sphere.frame.origin + r,
                        ..LightBounds::point(
                            sphere.frame.origin,
                            l * std::f32::consts::PI * sphere.radius * sphere.radius,
                        )
                    }
                }
                _ => none,
            };
            prim_light[i as usize] = lights.len() as u32;
            lights.push(light);
            power.push(p);
            bounds.push(b);
        }
        // Instanced emitters: every instance's emissive triangles are lights of their own
        // (their world areas and positions differ), indexed per instance by rank.
        let mut prototype_emitter = vec![Vec::new(); geometry.prototype_count()];
        let mut emissive_of = vec![Vec::new(); geometry.prototype_count()];
        for (proto, ranks) in prototype_emitter.iter_mut().enumerate() {
            let n = geometry.prototype_prim_count(proto as u32);
            let list: Vec<u32> = (0..n as u32)
                .filter(|&t| materials.is_emissive(geometry.prototype_material(proto as u32, t)))
                .collect();
            if !list.is_empty() {
                *ranks = vec![u32::MAX; n];
                for (rank, &t) in list.iter().enumerate() {
                    ranks[t as usize] = rank as u32;
                }
            }
            emissive_of[proto] = list;
        }
        let mut instance_light = vec![u32::MAX; geometry.instance_count()];
        for (inst, first) in instance_light.iter_mut().enumerate() {
            let proto = geometry.instance_prototype(inst as u32);
            let list = &emissive_of[proto as usize];
            if list.is_empty() {
                continue;
            }
            *first = lights.len() as u32;
            for &tri in list {
                let [p0, p1, p2] = geometry.triangle_positions(inst as u32, tri);
                let area = 0.5 * (p1 - p0).cross(p2 - p0).length();
                // A zero-power emitter keeps its slot (ranks are dense) with power 0: it is
                // never selected.
                let material = geometry.prototype_material(proto, tri);
                let p = emitter_power(material, area);
                lights.push(Light::Triangle { inst: inst as u32, tri });
                power.push(p.unwrap_or(0.0));
                bounds.push(if p.is_some() {
                    let n = corners.map(|b| geometry.surface_at(inst as u32, tri, b).ng);
                    flat_bounds(p0.min(p1).min(p2), p0.max(p1).max(p2), &n, material, area)
                } else {
                    none
                });
            }
        }
        let mut environment = None;
        if let Some(bg) = background {
            let l = bg.max(Vec3::ZERO);
            if l.max_element() > 0.0 {
                environment = Some(lights.len() as u32);
                lights.push(Light::Uniform { radiance: RgbIlluminantSpectrum::new(l) });
                power.push(
                    luminance(l)
                        * std::f32::consts::PI
                        * 4.0
                        * std::f32::consts::PI
                        * radius
                        * radius,
                );
                infinite.push(InfiniteEntry {
                    light: (lights.len() - 1) as u32,
                    e: std::f32::consts::PI * luminance(l),
                    dir: None,
                    cos_r: 1.0,
                    sin_r: 0.0,
                });
                bounds.push(none);
            }
        }
        let (mut sky_index, mut sun_index) = (None, None);
        let sky = sky.map(|mut s| {
            let area = std::f32::consts::PI * radius * radius;
            // Sky power: irradiance (luminance) on both faces of a horizontal plane over the
            // scene's cross-section, from a coarse quadrature of the table. Analytic skies
            // are black below the horizon (their lower half adds exactly 0); environment
            // maps also light from below.
            let (nt, np) = (64usize, 64usize);
            let mut e = 0.0f32;
            for i in 0..nt {
                let theta = (i as f32 + 0.5) / nt as f32 * std::f32::consts::PI;
                let d_omega = (std::f32::consts::PI / nt as f32)
                    * (std::f32::consts::TAU / np as f32)
                    * theta.sin();
                for j in 0..np {
                    let phi = (j as f32 + 0.5) / np as f32 * std::f32::consts::TAU;
                    let w =
                        Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
                    e += s.table.luminance(w) * theta.cos().abs() * d_omega;
                }
            }
            if e > 0.0 && e.is_finite() {
                sky_index = Some(lights.len() as u32);
                lights.push(Light::Sky);
                power.push(e * area);
                infinite.push(InfiniteEntry {
                    light: (lights.len() - 1) as u32,
                    e,
                    dir: None,
                    cos_r: 1.0,
                    sin_r: 0.0,
                });
                bounds.push(none);
            }
            if let Some(sun) = &s.sun {
                let p = luminance_of(|l| sun.irradiance_normal(l)) * area;
                if p > 0.0 && p.is_finite() {
                    sun_index = Some(lights.len() as u32);
                    lights.push(Light::Sun);
                    power.push(p);
                    let (sin_r, cos_r) = (0.5 * sun.angular_diameter_rad()).sin_cos();
                    infinite.push(InfiniteEntry {
                        light: (lights.len() - 1) as u32,
                        e: p / area,
                        dir: Some(sun.direction()),
                        cos_r,
                        sin_r,
                    });
                    bounds.push(none);
                } else {
                    s.sun = None;
                }
            }
            Box::new(s)
        });
        let has_positional =
            lights.iter().any(|l| matches!(l, Light::Point { .. } | Light::Spot { .. }));
        debug_assert_eq!(bounds.len(), lights.len());
        let selector = match (lights.len(), sampler) {
            (0, _) => Selector::Empty,
            (1, _) => Selector::Single,
            (_, LightSampler::Power) => Selector::Power(Distribution1D::new(&power)),
            (n, LightSampler::Uniform) => Selector::Uniform(n),
            (_, LightSampler::Bvh) => {
                let positional: Vec<LightBounds> = lights
                    .iter()
                    .zip(&bounds)
                    .map(|(l, b)| match l {
                        // Segments ignore cones: a spot is bounded as a point there.
                        Light::Point { p, .. } | Light::Spot { p, .. } => {
                            LightBounds::point(*p, b.phi)
                        }
                        _ => none,
                    })
                    .collect();
                Selector::Bvh(Box::new(BvhSelector {
                    power: Distribution1D::new(&power),
                    tree: LightBvh::build(&bounds),
                    infinite,
                    segment_tree: if has_positional {
                        LightBvh::build(&positional)
                    } else {
                        LightBvh::default()
                    },
                }))
            }
        };
        let lamps = lights
            .iter()
            .zip(&bounds)
            .filter_map(|(l, b)| match l {
                Light::Point { p, .. } | Light::Spot { p, .. } if b.phi > 0.0 => Some((*p, b.phi)),
                _ => None,
            })
            .collect();
        Self {
            lamps,
            lights,
            selector,
            sampler,
            prim_light,
            prototype_emitter,
            instance_light,
            environment,
            sky,
            sky_index,
            sun_index,
            has_positional,
        }
    }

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
        self.lights.iter().filter(|l| matches!(l, Light::Triangle { .. })).count()
    }

    /// Number of emissive spheres.
    pub fn emissive_sphere_count(&self) -> usize {
        self.lights.iter().filter(|l| matches!(l, Light::Sphere { .. })).count()
    }

    /// The light-selection strategy.
    pub fn sampler(&self) -> LightSampler {
        self.sampler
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

    /// The light BVH's bounds of light `i` (`None` without the BVH sampler, or for infinite
    /// lights).
    pub fn light_bounds(&self, i: usize) -> Option<&LightBounds> {
        match &self.selector {
            Selector::Bvh(s) => s.tree.leaf_bounds(i as u32),
            _ => None,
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
        let d = light.p - p_ref;
        let dist2 = d.length_squared();
        let cos = light.ng.dot(d).abs() / dist2.sqrt();
        if !(cos > 0.0) || !(light.area > 0.0) {
            return 0.0;
        }
        pmf * dist2 / (cos * light.area)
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

    /// True when the scene has a point or spot light.
    #[inline]
    pub fn has_positional(&self) -> bool {
        self.has_positional
    }
}
