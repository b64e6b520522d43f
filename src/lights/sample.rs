//! Sampling a chosen light: a point or direction on it, the radiance it sends, the pdf and
//! the shadow ray's target (PBR 4e §12.2–12.5).

use glam::{Vec2, Vec3};

use super::{Light, LightSample, LightSet, ShadowTarget, sample_sphere};
use crate::accel::{SceneGeometry, SurfaceGeometry};
use crate::material::MaterialTable;
use crate::sampling::{sample_uniform_sphere, sample_uniform_triangle, uniform_sphere_pdf};
use crate::spectral::SampledWavelengths;

impl LightSet {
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
                light: index as u32,
                li: irradiance.sample(lambda),
                wi: w_light,
                pdf: pmf,
                delta: true,
                target: ShadowTarget::Infinite,
            }),
            Light::Point { p: lp, intensity, range_m: range } => {
                let d = lp - p;
                let dist2 = d.length_squared();
                if !(dist2 > 0.0) {
                    return None;
                }
                let window = range_window(dist2, range);
                if !(window > 0.0) {
                    return None;
                }
                Some(LightSample {
                    light: index as u32,
                    li: if window == 1.0 {
                        intensity.sample(lambda) / dist2
                    } else {
                        intensity.sample(lambda) * (window / dist2)
                    },
                    wi: d / dist2.sqrt(),
                    pdf: pmf,
                    delta: true,
                    target: ShadowTarget::Point(lp),
                })
            }
            Light::Spot { p: lp, axis, cos_inner, cos_outer, intensity, range_m: range } => {
                let d = lp - p;
                let dist2 = d.length_squared();
                if !(dist2 > 0.0) {
                    return None;
                }
                let wi = d / dist2.sqrt();
                let falloff =
                    spot_falloff(-wi, axis, cos_inner, cos_outer) * range_window(dist2, range);
                if falloff <= 0.0 {
                    return None;
                }
                Some(LightSample {
                    light: index as u32,
                    li: intensity.sample(lambda) * (falloff / dist2),
                    wi,
                    pdf: pmf,
                    delta: true,
                    target: ShadowTarget::Point(lp),
                })
            }
            Light::Triangle { inst, tri } => {
                let sg = geometry.surface_at(inst, tri, sample_uniform_triangle(u));
                area_light_sample(index, p, &sg, pmf, materials, lambda)
            }
            Light::TrianglePair { tris, split, area } => {
                // Choose a triangle by area, reusing u.x; the density is 1/area on both.
                let (tri, ux) = if u.x < split {
                    (tris[0], (u.x / split).min(ONE_MINUS_EPSILON))
                } else {
                    (tris[1], ((u.x - split) / (1.0 - split)).clamp(0.0, ONE_MINUS_EPSILON))
                };
                let b = sample_uniform_triangle(glam::Vec2::new(ux, u.y));
                let mut sg = geometry.surface_at(crate::accel::NO_INSTANCE, tri, b);
                sg.area = area;
                area_light_sample(index, p, &sg, pmf, materials, lambda)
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
                    light: index as u32,
                    li: le,
                    wi,
                    pdf: pmf * ps.pdf,
                    delta: false,
                    target: ShadowTarget::Surface { p: sg.p, p_error: sg.p_error, n },
                })
            }
            Light::Disc { prim, disc } => {
                let q = crate::sampling::sample_uniform_disk_concentric(u) * disc.radius_m;
                let sg = geometry.shape_surface(prim, Vec3::new(q.x, 0.0, q.y));
                area_light_sample(index, p, &sg, pmf, materials, lambda)
            }
            Light::Uniform { radiance } => {
                let wi = sample_uniform_sphere(u);
                Some(LightSample {
                    light: index as u32,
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
                    light: index as u32,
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
                    light: index as u32,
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
    index: usize,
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
        light: index as u32,
        li: materials.surface_emission(sg, lambda),
        wi,
        pdf,
        delta: false,
        target: ShadowTarget::Surface { p: sg.p, p_error: sg.p_error, n },
    })
}

/// Largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// The smooth range window of KHR_lights_punctual ("Range Property" in the extension's
/// README, its recommended implementation): `clamp(1 − (d/range)⁴, 0, 1)²`, multiplying
/// the inverse-square falloff at squared distance `dist2` (m²); exactly 1 without a range
/// (`range` = ∞), so lights without one render as before.
#[inline]
pub fn range_window(dist2: f32, range: f32) -> f32 {
    if !range.is_finite() {
        return 1.0;
    }
    let r2 = dist2 / (range * range);
    let w = (1.0 - r2 * r2).clamp(0.0, 1.0);
    w * w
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
