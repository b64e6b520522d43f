//! Light sources and their sampling for next-event estimation: punctual lights
//! (directional, point, spot: KHR_lights_punctual), emissive triangles, and a uniform
//! environment (background). One light is chosen per estimate in proportion to an
//! estimate of its power (PBR 4e §12.6.2 "Power Light Sampler").
//!
//! Photometric inputs (lux, candela) become spectral radiometric quantities with
//! [`NITS_TO_RADIANCE`]: the light's RGB colour is upsampled as an illuminant spectrum
//! (D65-based), so 1 lux of white light is `683 lm/W · ∫E ȳ dλ = 1`.

mod sphere;
pub use sphere::{SpherePointSample, sample_sphere, sphere_pdf};

use glam::{Vec2, Vec3};

use crate::accel::{Prim, SceneGeometry, SurfaceGeometry, SurfaceHit};
use crate::geometry::Shape;
use crate::material::{MaterialTable, NITS_TO_RADIANCE};
use crate::sampling::{
    Distribution1D, sample_uniform_sphere, sample_uniform_triangle, uniform_sphere_pdf,
};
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

/// All lights of the scene and the power distribution that selects among them.
#[derive(Debug)]
pub struct LightSet {
    lights: Vec<Light>,
    select: Option<Distribution1D>,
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
    /// luminance 1).
    pub fn build(
        punctual: &[SceneLight],
        geometry: &SceneGeometry,
        materials: &MaterialTable,
        background: Option<Vec3>,
        sky: Option<SkyLight>,
    ) -> Self {
        let mut lights = Vec::new();
        let mut power = Vec::new();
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
                }
                LightKind::Point { intensity } => {
                    let i = color * intensity.max(0.0) * NITS_TO_RADIANCE;
                    lights.push(Light::Point {
                        p: l.position,
                        intensity: RgbIlluminantSpectrum::new(i),
                    });
                    power.push(luminance(i) * 4.0 * std::f32::consts::PI);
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
            prim_light[i as usize] = lights.len() as u32;
            lights.push(light);
            power.push(p);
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
                let p = emitter_power(geometry.prototype_material(proto, tri), area);
                lights.push(Light::Triangle { inst: inst as u32, tri });
                power.push(p.unwrap_or(0.0));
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
            }
            if let Some(sun) = &s.sun {
                let p = luminance_of(|l| sun.irradiance_normal(l)) * area;
                if p > 0.0 && p.is_finite() {
                    sun_index = Some(lights.len() as u32);
                    lights.push(Light::Sun);
                    power.push(p);
                } else {
                    s.sun = None;
                }
            }
            Box::new(s)
        });
        let select = if lights.is_empty() { None } else { Some(Distribution1D::new(&power)) };
        let has_positional =
            lights.iter().any(|l| matches!(l, Light::Point { .. } | Light::Spot { .. }));
        Self {
            lights,
            select,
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

    /// Probability of selecting light `i`.
    pub fn selection_pmf(&self, i: usize) -> f32 {
        self.select.as_ref().map_or(0.0, |d| d.pmf(i))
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

    /// Solid-angle pdf with which [`LightSet::sample`] would pick direction `w` from any
    /// light at infinity (selection included; MIS of escaping rays).
    #[inline]
    pub fn environment_pdf(&self, w: Vec3) -> f32 {
        let mut pdf = match self.environment {
            Some(i) => self.selection_pmf(i as usize) * uniform_sphere_pdf(),
            None => 0.0,
        };
        if let Some(sky) = &self.sky {
            if let Some(i) = self.sky_index {
                pdf += self.selection_pmf(i as usize) * sky.table.pdf(w);
            }
            if let (Some(sun), Some(i)) = (&sky.sun, self.sun_index) {
                pdf += self.selection_pmf(i as usize) * sun.pdf(w);
            }
        }
        pdf
    }

    /// Solid-angle pdf with which [`LightSet::sample`], called at `p_ref`, would produce
    /// the point `light` on emissive primitive `prim` (selection included; 0 for a
    /// primitive that is not a sampled light).
    #[inline]
    pub fn emitter_pdf(
        &self,
        hit: &SurfaceHit,
        geometry: &SceneGeometry,
        p_ref: Vec3,
        light: &SurfaceGeometry,
    ) -> f32 {
        let Some(li) = self.light_of(hit, geometry) else { return 0.0 };
        let pmf = self.selection_pmf(li as usize);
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

    /// Choose a light in proportion to its power: (index, probability).
    #[inline]
    pub fn select(&self, u: f32) -> Option<(usize, f32)> {
        let (index, pmf, _) = self.select.as_ref()?.sample_discrete(u);
        (pmf > 0.0).then_some((index, pmf))
    }

    /// Sample one light for a shading point at `p`.
    #[inline]
    pub fn sample(
        &self,
        p: Vec3,
        u_select: f32,
        u: Vec2,
        lambda: &SampledWavelengths,
        geometry: &SceneGeometry,
        materials: &MaterialTable,
    ) -> Option<LightSample> {
        let (index, pmf) = self.select(u_select)?;
        self.sample_selected(index, pmf, p, u, lambda, geometry, materials)
    }

    /// Position of light `index` if it is a point or spot light (equiangular sampling).
    #[inline]
    pub fn position(&self, index: usize) -> Option<Vec3> {
        match self.lights.get(index)? {
            Light::Point { p, .. } | Light::Spot { p, .. } => Some(*p),
            _ => None,
        }
    }

    /// True when the scene has a point or spot light.
    #[inline]
    pub fn has_positional(&self) -> bool {
        self.has_positional
    }

    /// Sample light `index`, already selected with probability `pmf`, for a shading point
    /// at `p` (the second half of [`LightSet::sample`]).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn sample_selected(
        &self,
        index: usize,
        pmf: f32,
        p: Vec3,
        u: Vec2,
        lambda: &SampledWavelengths,
        geometry: &SceneGeometry,
        materials: &MaterialTable,
    ) -> Option<LightSample> {
        match self.lights[index] {
            Light::Directional { w_light, irradiance } => Some(LightSample {
                li: irradiance.sample(lambda),
                wi: w_light,
                pdf: pmf,
                delta: true,
                target: ShadowTarget::Infinite,
            }),
            Light::Point { p: lp, intensity } => {
                let d = lp - p;
                let dist2 = d.length_squared();
                if !(dist2 > 0.0) {
                    return None;
                }
                Some(LightSample {
                    li: intensity.sample(lambda) / dist2,
                    wi: d / dist2.sqrt(),
                    pdf: pmf,
                    delta: true,
                    target: ShadowTarget::Point(lp),
                })
            }
            Light::Spot { p: lp, axis, cos_inner, cos_outer, intensity } => {
                let d = lp - p;
                let dist2 = d.length_squared();
                if !(dist2 > 0.0) {
                    return None;
                }
                let wi = d / dist2.sqrt();
                let falloff = spot_falloff(-wi, axis, cos_inner, cos_outer);
                if falloff <= 0.0 {
                    return None;
                }
                Some(LightSample {
                    li: intensity.sample(lambda) * (falloff / dist2),
                    wi,
                    pdf: pmf,
                    delta: true,
                    target: ShadowTarget::Point(lp),
                })
            }
            Light::Triangle { inst, tri } => {
                let sg = geometry.surface_at(inst, tri, sample_uniform_triangle(u));
                area_light_sample(p, &sg, pmf, materials, lambda)
            }
            Light::Sphere { prim, sphere } => {
                let ps = sample_sphere(&sphere, p, u)?;
                let d = ps.p - p;
                let dist2 = d.length_squared();
                if !(dist2 > 0.0) {
                    return None;
                }
                let wi = d / dist2.sqrt();
                let cos_light = ps.n.dot(-wi);
                let material = geometry.prim_material(prim);
                if cos_light <= 0.0 && !materials.get(material).double_sided {
                    return None;
                }
                // Shading data (UV for emission textures, error bound for the shadow ray).
                let sg = geometry.shape_surface(prim, ps.p - sphere.frame.origin);
                let le = materials.emitted_radiance(material, sg.uv, lambda);
                let n = if cos_light > 0.0 { sg.ng } else { -sg.ng };
                Some(LightSample {
                    li: le,
                    wi,
                    pdf: pmf * ps.pdf,
                    delta: false,
                    target: ShadowTarget::Surface { p: sg.p, p_error: sg.p_error, n },
                })
            }
            Light::Disc { prim, disc } => {
                let q = crate::sampling::sample_uniform_disk_concentric(u) * disc.radius;
                let sg = geometry.shape_surface(prim, Vec3::new(q.x, 0.0, q.y));
                area_light_sample(p, &sg, pmf, materials, lambda)
            }
            Light::Uniform { radiance } => {
                let wi = sample_uniform_sphere(u);
                Some(LightSample {
                    li: radiance.sample(lambda),
                    wi,
                    pdf: pmf * uniform_sphere_pdf(),
                    delta: false,
                    target: ShadowTarget::Infinite,
                })
            }
            Light::Sky => {
                let sky = self.sky.as_ref()?;
                let (wi, pdf) = sky.table.sample(u);
                if !(pdf > 0.0) {
                    return None;
                }
                Some(LightSample {
                    li: sky.table.radiance(wi, lambda),
                    wi,
                    pdf: pmf * pdf,
                    delta: false,
                    target: ShadowTarget::Infinite,
                })
            }
            Light::Sun => {
                let sun = self.sky.as_ref()?.sun.as_ref()?;
                let s = sun.sample(u, lambda);
                if !(s.pdf > 0.0) {
                    return None;
                }
                Some(LightSample {
                    li: s.radiance,
                    wi: s.wi,
                    pdf: pmf * s.pdf,
                    delta: false,
                    target: ShadowTarget::Infinite,
                })
            }
        }
    }
}

/// The light sample of a point `sg` drawn uniformly by area on an emitter (area density
/// 1/area, turned into solid angle: dist² / (|cos| area)), seen from `p`; `None` when a
/// single-sided emitter faces away or the geometry is degenerate.
#[inline]
fn area_light_sample(
    p: Vec3,
    sg: &SurfaceGeometry,
    pmf: f32,
    materials: &MaterialTable,
    lambda: &SampledWavelengths,
) -> Option<LightSample> {
    let d = sg.p - p;
    let dist2 = d.length_squared();
    if !(dist2 > 0.0) {
        return None;
    }
    let wi = d / dist2.sqrt();
    let cos_light = sg.ng.dot(-wi);
    if cos_light <= 0.0 && !materials.get(sg.material).double_sided {
        return None;
    }
    let cos = cos_light.abs();
    let pdf = pmf * dist2 / (cos * sg.area);
    if !(cos > 0.0) || !(pdf.is_finite() && pdf > 0.0) {
        return None;
    }
    let n = if cos_light > 0.0 { sg.ng } else { -sg.ng };
    Some(LightSample {
        li: materials.surface_emission(sg, lambda),
        wi,
        pdf,
        delta: false,
        target: ShadowTarget::Surface { p: sg.p, p_error: sg.p_error, n },
    })
}

/// KHR_lights_punctual spot attenuation: smoothstep-free linear ramp in cos θ between the
/// outer and inner cones, squared (the extension's recommended implementation).
#[inline]
pub fn spot_falloff(w: Vec3, axis: Vec3, cos_inner: f32, cos_outer: f32) -> f32 {
    let cd = w.dot(axis);
    let scale = 1.0 / (cos_inner - cos_outer).max(1e-4);
    let t = ((cd - cos_outer) * scale).clamp(0.0, 1.0);
    t * t
}
