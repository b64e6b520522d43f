//! Materials as the renderer sees them: the loaded glTF-style material table plus its
//! textures, turned into a BSDF and an emitted radiance at each hit point.
//!
//! Units: emission factors from files are luminances in nits (cd/m²) unless the file's
//! producer says otherwise (see [`EmissiveUnits`]). Radiance inside the renderer is
//! spectral, W·m⁻²·sr⁻¹·nm⁻¹; a luminance of `Lv` nits with a D65-white spectrum has
//! `683 lm/W · ∫L ȳ dλ = Lv`, so the conversion is [`NITS_TO_RADIANCE`].

use glam::{Vec2, Vec3, Vec4};

use crate::accel::SurfaceGeometry;
use crate::bsdf::{Bsdf, DielectricBsdf, DiffuseBsdf, MetalRoughBsdf, TransmissiveBsdf};
use crate::math::Frame;
use crate::scene::{AlphaMode, Material, Texture, TextureRef};
use crate::spectral::{
    CIE_Y_INTEGRAL, RgbAlbedoSpectrum, RgbIlluminantSpectrum, SampledSpectrum, SampledWavelengths,
};

/// Luminous efficacy of 555 nm radiation, lm/W (CIE; SI definition of the candela).
pub const LUMENS_PER_WATT: f32 = 683.0;

/// Scale from a photometric quantity (nits, lux, candela) to the spectral radiometric
/// scale of an [`RgbIlluminantSpectrum`], whose RGB (1, 1, 1) has ∫S ȳ dλ = ∫ȳ dλ.
pub const NITS_TO_RADIANCE: f32 = 1.0 / (LUMENS_PER_WATT * CIE_Y_INTEGRAL);

/// How emissive factors in a file are to be read (defined with the scene data, which
/// records it per material).
pub use crate::scene::EmissiveUnits;

/// Materials and textures, ready for shading.
#[derive(Debug, Default)]
pub struct MaterialTable {
    /// Materials (indexed by triangle records).
    pub materials: Vec<Material>,
    /// Textures.
    pub textures: Vec<Texture>,
    /// Emissive factor → nits.
    pub emissive_units: EmissiveUnits,
    /// Per-material spectra that do not depend on the hit point, upsampled once here
    /// instead of at every hit.
    prepared: Vec<PreparedMaterial>,
    /// Some material lets shadow rays through part of its surface (see
    /// [`MaterialTable::shadow_pass`]).
    any_see_through: bool,
    /// The material of the shadow-catcher ground, if any (see
    /// [`MaterialTable::set_shadow_catcher`]).
    shadow_catcher: Option<u32>,
}

/// The hit-independent spectra of one material.
#[derive(Clone, Copy, Debug)]
struct PreparedMaterial {
    /// Emission is non-zero.
    emissive: bool,
    /// KHR_materials_specular colour.
    specular_color: RgbAlbedoSpectrum,
    /// Emitted radiance when no emissive texture modulates it.
    emission: Option<RgbIlluminantSpectrum>,
    /// Base colour (the factor, clamped to [0, 1]) upsampled once, for hits where no
    /// texture and no vertex colour modulate it.
    base_color: Option<RgbAlbedoSpectrum>,
    /// Shadow rays may pass some of its points: alpha mask or blend, or culled back faces.
    see_through: bool,
}

/// What a hit point does to light.
#[derive(Clone, Copy, Debug)]
pub enum SurfaceResponse {
    /// Scatters (with optional emission on its front face).
    Scatter(ShadingPoint),
    /// Alpha-masked or stochastically transparent here: the ray passes on.
    PassThrough,
    /// Unlit (KHR_materials_unlit): emits its colour, does not scatter.
    Unlit(SampledSpectrum),
}

/// BSDF and emission at a hit point.
#[derive(Clone, Copy, Debug)]
pub struct ShadingPoint {
    /// The BSDF in the local frame of `frame`.
    pub bsdf: Bsdf,
    /// Shading frame (z = shading normal, on the side of the outgoing direction).
    pub frame: Frame,
    /// Emitted radiance towards the outgoing direction, W·m⁻²·sr⁻¹·nm⁻¹.
    pub emission: SampledSpectrum,
}

impl MaterialTable {
    /// The table for loaded materials whose `emissive` factors are in each material's own
    /// units ([`Material::emissive_units`](crate::scene::Material)), or all in `units_override`
    /// when given (`--emissive-units`): every factor is converted to nits, then
    /// [`MaterialTable::new`] with [`EmissiveUnits::Nits`].
    pub fn in_nits(
        mut materials: Vec<Material>,
        textures: Vec<Texture>,
        units_override: Option<EmissiveUnits>,
    ) -> Self {
        for m in &mut materials {
            let units = units_override.unwrap_or(m.emissive_units);
            m.emissive = m.emissive.map(|c| c * units.to_nits());
            m.emissive_units = EmissiveUnits::Nits;
        }
        Self::new(materials, textures, EmissiveUnits::Nits)
    }

    /// Wrap a material and texture table. Texture references out of range are dropped
    /// (the loaders never produce them; this keeps shading panic-free regardless).
    /// `units` applies to every material's `emissive`; the Build stage has already turned
    /// each file's own units ([`Material::emissive_units`](crate::scene::Material)) into
    /// nits and passes [`EmissiveUnits::Nits`].
    pub fn new(mut materials: Vec<Material>, textures: Vec<Texture>, units: EmissiveUnits) -> Self {
        if materials.is_empty() {
            materials.push(Material::default());
        }
        let n = textures.len() as u32;
        for m in &mut materials {
            for slot in m.texture_slots_mut() {
                if slot.is_some_and(|t| t.texture >= n) {
                    *slot = None;
                }
            }
        }
        let prepared = materials
            .iter()
            .map(|m| {
                let emissive = m.emissive.iter().any(|&c| c > 0.0);
                let nits = Vec3::from(m.emissive) * units.to_nits();
                PreparedMaterial {
                    emissive,
                    specular_color: RgbAlbedoSpectrum::new(Vec3::from(m.specular_color)),
                    emission: (emissive && m.emissive_texture.is_none())
                        .then(|| RgbIlluminantSpectrum::new(nits * NITS_TO_RADIANCE)),
                    see_through: m.alpha_mode != AlphaMode::Opaque || culls_back_face(m),
                    base_color: m.base_color_texture.is_none().then(|| {
                        RgbAlbedoSpectrum::new(
                            Vec4::from(m.base_color).truncate().clamp(Vec3::ZERO, Vec3::ONE),
                        )
                    }),
                }
            })
            .collect::<Vec<_>>();
        let any_see_through = prepared.iter().any(|p| p.see_through);
        // The albedo tables these materials' BSDFs read, built now (at Build, outside the
        // render pool) rather than on first use in a render worker.
        let (ggx, dielectric) = materials
            .iter()
            .map(albedo_tables_needed)
            .fold((false, false), |(g, d), (g1, d1)| (g || g1, d || d1));
        crate::bsdf::prepare_albedo_tables(ggx, dielectric);
        Self {
            materials,
            textures,
            emissive_units: units,
            prepared,
            any_see_through,
            shadow_catcher: None,
        }
    }

    /// Mark material `id` as the shadow catcher's (`--ground shadow-catcher`): camera rays
    /// that hit a surface of it see what is behind it darkened by the shadows on it; every
    /// other ray sees it as the material it is. `None` (the default) unmarks it.
    pub fn set_shadow_catcher(&mut self, id: Option<u32>) {
        self.shadow_catcher = id;
    }

    /// True when material `id` is the shadow catcher's (see
    /// [`MaterialTable::set_shadow_catcher`]).
    #[inline]
    pub fn is_shadow_catcher(&self, id: u32) -> bool {
        self.shadow_catcher == Some(id)
    }

    /// The material `id` (clamped to the table).
    #[inline]
    pub fn get(&self, id: u32) -> &Material {
        &self.materials[(id as usize).min(self.materials.len() - 1)]
    }

    /// True when material `id` emits light.
    #[inline]
    pub fn is_emissive(&self, id: u32) -> bool {
        self.prepared.get(id as usize).is_some_and(|p| p.emissive)
    }

    /// Texture lookup of slot `r` at the UV sets `uv` (sets 0 and 1): picks the slot's set
    /// and applies its KHR_texture_transform before sampling.
    #[inline]
    fn tex(&self, r: Option<TextureRef>, uv: [Vec2; 2]) -> Option<Vec4> {
        r.map(|r| {
            let set = if r.texcoord == 1 { uv[1] } else { uv[0] };
            self.textures[r.texture as usize].sample(r.transform.apply(set))
        })
    }

    /// Linear RGB emission (already in nits) at `uv` (UV set 0) of material `id`.
    #[inline]
    pub fn emission_nits(&self, id: u32, uv: Vec2) -> Vec3 {
        self.emission_nits_at(id, [uv, uv])
    }

    /// Linear RGB emission (already in nits) of material `id` at the UV sets `uv`.
    #[inline]
    fn emission_nits_at(&self, id: u32, uv: [Vec2; 2]) -> Vec3 {
        let m = self.get(id);
        let mut e = Vec3::from(m.emissive) * self.emissive_units.to_nits();
        if let Some(t) = self.tex(m.emissive_texture, uv) {
            e *= t.truncate();
        }
        e
    }

    /// Emission of material `id` over a triangle whose corners carry the UV sets
    /// `corners` (set 0, set 1): (mean, max) linear RGB in nits over every texel that
    /// lookups inside the triangle's UV box can read (see
    /// [`crate::scene::texture::RegionStats`]); the factor twice when untextured. Light
    /// selection weighs emitters by the mean and leaves out those whose max is zero.
    pub fn emission_over(&self, id: u32, corners: [[Vec2; 2]; 3]) -> (Vec3, Vec3) {
        let m = self.get(id);
        let e = Vec3::from(m.emissive) * self.emissive_units.to_nits();
        let Some(r) = m.emissive_texture else { return (e, e) };
        let Some(tex) = self.textures.get(r.texture as usize) else { return (e, e) };
        let set = if r.texcoord == 1 { 1 } else { 0 };
        let uv = corners.map(|c| r.transform.apply(c[set]));
        let (lo, hi) = (uv[0].min(uv[1]).min(uv[2]), uv[0].max(uv[1]).max(uv[2]));
        let stats = tex.region_stats(lo, hi);
        (e * stats.mean.truncate(), e * stats.max.truncate())
    }

    /// Spectral emitted radiance of material `id` at `uv` (UV set 0; front face).
    #[inline]
    pub fn emitted_radiance(
        &self,
        id: u32,
        uv: Vec2,
        lambda: &SampledWavelengths,
    ) -> SampledSpectrum {
        self.emitted_radiance_at(id, [uv, uv], lambda)
    }

    /// Spectral emitted radiance at a surface point (front face), with both UV sets.
    #[inline]
    pub fn surface_emission(
        &self,
        sg: &SurfaceGeometry,
        lambda: &SampledWavelengths,
    ) -> SampledSpectrum {
        self.emitted_radiance_at(sg.material, [sg.uv, sg.uv1], lambda)
    }

    #[inline]
    fn emitted_radiance_at(
        &self,
        id: u32,
        uv: [Vec2; 2],
        lambda: &SampledWavelengths,
    ) -> SampledSpectrum {
        let Some(p) = self.prepared.get(id as usize) else { return SampledSpectrum::ZERO };
        if !p.emissive {
            return SampledSpectrum::ZERO;
        }
        if let Some(e) = p.emission {
            return e.sample(lambda);
        }
        let e = self.emission_nits_at(id, uv);
        RgbIlluminantSpectrum::new(e * NITS_TO_RADIANCE).sample(lambda)
    }

    /// Linear RGBA base colour at a surface point: factor × texture (its UV set and
    /// KHR_texture_transform) × vertex colour (COLOR_0 multiplies it, glTF 2.0 §3.9.2).
    #[inline]
    pub fn base_color_at(&self, sg: &SurfaceGeometry) -> Vec4 {
        let m = self.get(sg.material);
        let mut base = Vec4::from(m.base_color) * sg.color;
        if let Some(t) = self.tex(m.base_color_texture, [sg.uv, sg.uv1]) {
            base *= t;
        }
        base
    }

    /// True when some material lets shadow rays through part of its surface.
    #[inline]
    pub fn any_see_through(&self) -> bool {
        self.any_see_through
    }

    /// True when material `id` may let shadow rays through (alpha, culled back faces).
    #[inline]
    pub fn is_see_through(&self, id: u32) -> bool {
        self.prepared.get(id as usize).is_some_and(|p| p.see_through)
    }

    /// Fraction of a shadow ray (direction `d`) that crosses the surface at `sg` unblocked,
    /// in [0, 1]: 1 for a culled back face or an alpha-masked-out texel, 1 − α for alpha
    /// blending, else 0. Camera paths make the same choices stochastically in
    /// [`MaterialTable::shade`]; a shadow ray takes the expected value, which is unbiased
    /// and has no variance.
    #[inline]
    pub fn shadow_pass(&self, sg: &SurfaceGeometry, d: Vec3) -> f32 {
        let m = self.get(sg.material);
        if d.dot(sg.ng) > 0.0 && culls_back_face(m) {
            return 1.0;
        }
        match m.alpha_mode {
            AlphaMode::Opaque => 0.0,
            AlphaMode::Mask(cutoff) => {
                if self.base_color_at(sg).w < cutoff {
                    1.0
                } else {
                    0.0
                }
            }
            AlphaMode::Blend => (1.0 - self.base_color_at(sg).w).clamp(0.0, 1.0),
        }
    }

    /// Evaluate the material at a hit seen from direction `wo` (unit, pointing away).
    /// `u_alpha` decides stochastic transparency.
    pub fn shade(
        &self,
        sg: &SurfaceGeometry,
        wo: Vec3,
        lambda: &SampledWavelengths,
        u_alpha: f32,
    ) -> SurfaceResponse {
        let m = self.get(sg.material);
        let front = wo.dot(sg.ng) >= 0.0;
        // glTF 2.0 §3.9.5 (doubleSided): "When this value is false, back-face culling is
        // enabled" (see `culls_back_face`); shadow rays pass such faces too
        // (`shadow_pass`).
        if !front && culls_back_face(m) {
            return SurfaceResponse::PassThrough;
        }
        let uv = [sg.uv, sg.uv1];
        let base = self.base_color_at(sg);
        match m.alpha_mode {
            AlphaMode::Opaque => {}
            AlphaMode::Mask(cutoff) => {
                if base.w < cutoff {
                    return SurfaceResponse::PassThrough;
                }
            }
            AlphaMode::Blend => {
                if u_alpha >= base.w {
                    return SurfaceResponse::PassThrough;
                }
            }
        }
        let rgb = base.truncate().clamp(Vec3::ZERO, Vec3::ONE);
        if m.unlit {
            // Unlit colours are display values: emit them at film luminance = colour.
            return SurfaceResponse::Unlit(RgbIlluminantSpectrum::new(rgb).sample(lambda));
        }
        // Shading normal, with the normal map applied (glTF 2.0 §3.9.3).
        let mut ns = sg.ns;
        let mut tangent = sg.tangent.truncate();
        if let Some(t) = self.tex(m.normal_texture, uv) {
            let handed = if sg.tangent.w < 0.0 { -1.0 } else { 1.0 };
            if tangent.length_squared() < 1e-12 {
                tangent = sg.dpdu;
            }
            let f = Frame::from_normal_tangent(ns, tangent);
            let c = Vec3::new(
                (2.0 * t.x - 1.0) * m.normal_scale,
                (2.0 * t.y - 1.0) * m.normal_scale * handed,
                2.0 * t.z - 1.0,
            );
            let mapped = f.from_local(c).normalize_or(ns);
            // A normal map must not flip the normal below the geometric surface.
            if mapped.dot(sg.ng) > 1e-3 {
                ns = mapped;
            }
        }
        // Double-sided (or transmitting) back faces scatter: the frame turns to the side
        // the ray came from.
        if !front {
            ns = -ns;
        }
        if tangent.length_squared() < 1e-12 {
            tangent = sg.dpdu;
        }
        let frame = Frame::from_normal_tangent(ns, tangent);

        let (mut metallic, mut roughness) = (m.metallic, m.roughness);
        if let Some(t) = self.tex(m.metallic_roughness_texture, uv) {
            roughness *= t.y;
            metallic *= t.z;
        }
        // Upsampled at Build when only the factor sets the colour (the same spectrum).
        let prepared = self.prepared.get(sg.material as usize).and_then(|p| p.base_color);
        let base_spec = match prepared {
            Some(spectrum) if sg.color == Vec4::ONE => spectrum.sample(lambda),
            _ => RgbAlbedoSpectrum::new(rgb).sample(lambda),
        };
        // KHR_materials_specular: the strength texture's alpha multiplies the factor.
        let specular = match self.tex(m.specular_texture, uv) {
            Some(t) => m.specular_factor * t.w,
            None => m.specular_factor,
        }
        .clamp(0.0, 1.0);
        // Upsampled at Build unless a colour texture varies it; sampled only by the
        // branches with a specular lobe.
        let specular_color = || match self.tex(m.specular_color_texture, uv) {
            Some(t) => {
                RgbAlbedoSpectrum::new(Vec3::from(m.specular_color) * t.truncate()).sample(lambda)
            }
            None => self.prepared[(sg.material as usize).min(self.prepared.len() - 1)]
                .specular_color
                .sample(lambda),
        };
        let transmission = m.transmission.clamp(0.0, 1.0) * (1.0 - metallic.clamp(0.0, 1.0));
        let bsdf = if transmission > 0.0 {
            // KHR_materials_transmission: a dielectric interface tinted by the base colour.
            // `front` tells which side of the (closed, outward-wound) mesh the ray is on: the
            // frame faces `wo`, so the relative IOR is inside/outside entering, its inverse
            // leaving. Without KHR_materials_volume (or with thickness 0) glTF makes the
            // surface thin-walled: no refraction of the ray direction.
            let roughness = roughness.clamp(0.0, 1.0);
            let ior = if m.ior > 0.0 && m.ior.is_finite() { m.ior } else { 1.5 };
            let eta = if front { ior } else { 1.0 / ior };
            let thin = m.volume.is_none_or(|v| !(v.thickness_m > 0.0));
            let dielectric = DielectricBsdf::new(eta, roughness * roughness, base_spec, thin);
            if transmission >= 1.0 - 1e-6 {
                Bsdf::Dielectric(dielectric)
            } else {
                Bsdf::Transmissive(TransmissiveBsdf {
                    surface: MetalRoughBsdf {
                        base_color: base_spec,
                        metallic: (metallic.clamp(0.0, 1.0) / (1.0 - transmission)).min(1.0),
                        alpha: roughness * roughness,
                        specular,
                        specular_color: specular_color(),
                        ior: m.ior,
                    },
                    dielectric,
                    weight: transmission,
                })
            }
        } else if metallic <= 0.0 && specular <= 0.0 {
            // Blender exports "Specular IOR level 0" this way: a pure Lambertian surface.
            Bsdf::Diffuse(DiffuseBsdf { reflectance: base_spec })
        } else {
            let roughness = roughness.clamp(0.0, 1.0);
            Bsdf::MetalRough(MetalRoughBsdf {
                base_color: base_spec,
                metallic: metallic.clamp(0.0, 1.0),
                alpha: roughness * roughness,
                specular,
                specular_color: specular_color(),
                ior: m.ior,
            })
        };
        let emission = if front || m.double_sided {
            self.emitted_radiance_at(sg.material, uv, lambda)
        } else {
            SampledSpectrum::ZERO
        };
        SurfaceResponse::Scatter(ShadingPoint { bsdf, frame, emission })
    }
}

/// Which albedo tables shading `m` may read: (GGX albedo, rough-dielectric energy). The
/// GGX table backs the Kulla–Conty term of any metallic lobe (plain or under partial
/// transmission) and thin rough glass; the dielectric table solid rough glass. Factors are
/// upper bounds of their textured values, so a zero factor rules a table out.
fn albedo_tables_needed(m: &Material) -> (bool, bool) {
    let rough_glass = m.transmission > 0.0 && m.roughness > 0.0;
    let thin = m.volume.is_none_or(|v| !(v.thickness_m > 0.0));
    (m.metallic > 0.0 || (rough_glass && thin), rough_glass && !thin)
}

/// glTF 2.0 §3.9.5 (doubleSided): a single-sided glTF surface is not there seen from
/// behind. Surfaces that transmit are exempt: their back faces are where light leaves a
/// closed mesh. OBJ and built-in materials have no such convention (`cull_back_face`
/// false).
#[inline]
fn culls_back_face(m: &Material) -> bool {
    m.cull_back_face && !m.double_sided && m.transmission <= 0.0
}
