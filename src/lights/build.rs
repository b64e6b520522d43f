//! Building the light list from the scene: punctual lights, emissive primitives (world
//! set and instances), the background, the sky and the sun; each light's power (for the
//! power sampler) and bounds (for the light BVH); then the selection strategy.

use glam::Vec3;

use super::emitters::{Emitter, pair_emitters};
use super::select::{BvhSelector, InfiniteEntry, Selector};
use super::{Light, LightBounds, LightBvh, LightSampler, LightSet, SkyLight};
use crate::accel::{NO_INSTANCE, Prim, SceneGeometry};
use crate::geometry::Shape;
use crate::material::{MaterialTable, NITS_TO_RADIANCE};
use crate::sampling::Distribution1D;
use crate::scene::{Light as SceneLight, LightKind};
use crate::spectral::{
    RgbIlluminantSpectrum, SampledSpectrum, SampledWavelengths, spectrum_to_xyz,
};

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

/// A punctual light's range cut-off, m (∞ when it has none or an invalid one).
fn range_of(l: &SceneLight) -> f32 {
    l.range_m.filter(|r| r.is_finite() && *r > 0.0).unwrap_or(f32::INFINITY)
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
                LightKind::Directional { illuminance_lux: illuminance } => {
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
                LightKind::Point { intensity_cd: intensity } => {
                    let i = color * intensity.max(0.0) * NITS_TO_RADIANCE;
                    lights.push(Light::Point {
                        p: l.position,
                        intensity: RgbIlluminantSpectrum::new(i),
                        range_m: range_of(l),
                    });
                    power.push(luminance(i) * 4.0 * std::f32::consts::PI);
                    bounds.push(LightBounds::point(l.position, luminance(i)));
                }
                LightKind::Spot {
                    intensity_cd: intensity,
                    inner_cone_rad: inner_cone,
                    outer_cone_rad: outer_cone,
                } => {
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
                        range_m: range_of(l),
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
        // Power of an emitter of mean radiance `nits` (linear RGB) over `area`, emitting on
        // one side or both.
        let power_of = |nits: Vec3, double_sided: bool, area: f32| {
            let sides = if double_sided { 2.0 } else { 1.0 };
            let p = luminance(nits * NITS_TO_RADIANCE) * area * std::f32::consts::PI * sides;
            (p > 0.0 && p.is_finite()).then_some(p)
        };
        // Power of an emitter from its material's factor alone (analytic shapes).
        let emitter_power = |material: u32, area: f32| {
            let m = materials.get(material);
            power_of(
                Vec3::from(m.emissive) * materials.emissive_units.to_nits(),
                m.double_sided,
                area,
            )
        };
        // Radiance (film luminance) of an emitter's factor, and whether it emits both ways.
        let emitter_radiance = |material: u32| {
            let m = materials.get(material);
            let nits = Vec3::from(m.emissive) * materials.emissive_units.to_nits();
            (luminance(nits * NITS_TO_RADIANCE), m.double_sided)
        };
        // Bounds of a flat emitter of mean radiance `l` (film luminance) over `area` whose
        // emitting normals (at the corners, after the shading-normal flip of `surface_at`)
        // are `normals`: one-sided only when they all agree, since the emitting side
        // follows the interpolated normal.
        let flat_bounds =
            |lo: Vec3, hi: Vec3, normals: &[Vec3], l: f32, double_sided: bool, area: f32| {
                let agree = normals.iter().all(|n| n.dot(normals[0]) > 0.0);
                LightBounds::flat(lo, hi, l * area, normals[0], double_sided || !agree)
            };
        let mut prim_light = vec![u32::MAX; geometry.prim_count()];
        // Emissive triangles of the world set, weighed by their mean emission over the
        // texels their UVs cover (a textured emitter such as the DamagedHelmet's, dark over
        // 97 % of its texture, would otherwise spend most shadow rays on black triangles).
        // Those whose texels are all dark are left out: BSDF sampling still finds them, at
        // full MIS weight, so nothing is lost but they cost no shadow ray.
        let mut emitters: Vec<Emitter> = Vec::new();
        for i in 0..geometry.prim_count() as u32 {
            let material = geometry.prim_material(i);
            if !materials.is_emissive(material) {
                continue;
            }
            let (area, light) = match geometry.prim(i) {
                Prim::Triangle(_) => {
                    emitters.extend(Emitter::of(geometry, materials, NO_INSTANCE, i, material));
                    continue;
                }
                Prim::Shape(Shape::Sphere(s)) => (s.area(), Light::Sphere { prim: i, sphere: *s }),
                Prim::Shape(Shape::Disc(d)) => (d.area(), Light::Disc { prim: i, disc: *d }),
                // Other emissive shapes (planes, height fields; scene-file boxes are meshed)
                // are not sampled: BSDF sampling finds them (they get full MIS weight since
                // `emitter_pdf` is 0 for them).
                Prim::Shape(_) => continue,
            };
            let Some(p) = emitter_power(material, area) else { continue };
            let b = match &light {
                Light::Disc { prim, disc } => {
                    let n = geometry.shape_surface(*prim, Vec3::ZERO).ng;
                    let r = Vec3::splat(disc.radius_m);
                    let (l, two) = emitter_radiance(material);
                    flat_bounds(disc.frame.origin - r, disc.frame.origin + r, &[n], l, two, area)
                }
                Light::Sphere { sphere, .. } => {
                    // A sphere of radiance L has intensity L·πr² towards every direction.
                    let (l, _) = emitter_radiance(material);
                    let r = Vec3::splat(sphere.radius_m);
                    LightBounds {
                        lo: sphere.frame.origin - r,
                        hi: sphere.frame.origin + r,
                        ..LightBounds::point(
                            sphere.frame.origin,
                            l * std::f32::consts::PI * sphere.radius_m * sphere.radius_m,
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
        for (i, j) in pair_emitters(&emitters) {
            let first = &emitters[i];
            let second = j.map(|j| &emitters[j]);
            let area = first.area + second.map_or(0.0, |e| e.area);
            let Some(p) = power_of(first.nits, first.double_sided, area) else { continue };
            let (mut lo, mut hi) = (first.lo, first.hi);
            let mut normals = first.normals.to_vec();
            if let Some(e) = second {
                (lo, hi) = (lo.min(e.lo), hi.max(e.hi));
                normals.extend_from_slice(&e.normals);
            }
            let l = luminance(first.nits * NITS_TO_RADIANCE);
            let index = lights.len() as u32;
            prim_light[first.tri as usize] = index;
            lights.push(match second {
                Some(e) => {
                    prim_light[e.tri as usize] = index;
                    Light::TrianglePair { tris: [first.tri, e.tri], split: first.area / area, area }
                }
                None => Light::Triangle { inst: NO_INSTANCE, tri: first.tri },
            });
            power.push(p);
            bounds.push(flat_bounds(lo, hi, &normals, l, first.double_sided, area));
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
                // A zero-power or dark emitter keeps its slot (ranks are dense) with power
                // 0: it is never selected.
                let material = geometry.prototype_material(proto, tri);
                let e = Emitter::of(geometry, materials, inst as u32, tri, material);
                let p = e.as_ref().and_then(|e| power_of(e.nits, e.double_sided, e.area));
                lights.push(Light::Triangle { inst: inst as u32, tri });
                power.push(p.unwrap_or(0.0));
                bounds.push(match (&e, p) {
                    (Some(e), Some(_)) => {
                        let l = luminance(e.nits * NITS_TO_RADIANCE);
                        flat_bounds(e.lo, e.hi, &e.normals, l, e.double_sided, e.area)
                    }
                    _ => none,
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
        // The sky's sun when it is a light, else the first directional light.
        let sky_sun = sun_index.and(sky.as_ref()).and_then(|s| s.sun.as_ref());
        let sun_direction = sky_sun.map(|s| s.direction()).or_else(|| {
            lights.iter().find_map(|l| match l {
                Light::Directional { w_light, .. } => Some(*w_light),
                _ => None,
            })
        });
        Self {
            lamps,
            sun_direction,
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
}
