//! glTF materials → [`Material`] (factors, texture slots, extensions), sanitised.

use super::Loader;
use super::textures::SlotUv;
use crate::scene::types::*;

impl Loader<'_> {
    pub(super) fn load_materials(&mut self, images: &[Option<image::DynamicImage>]) {
        for m in self.doc.materials() {
            let pbr = m.pbr_metallic_roughness();
            let name = m
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("material{}", m.index().unwrap_or(0)));
            let mut mat = Material { name: name.clone(), ..Default::default() };
            mat.base_color = pbr.base_color_factor();
            mat.metallic = pbr.metallic_factor();
            mat.roughness = pbr.roughness_factor();
            if let Some(t) = pbr.base_color_texture() {
                let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                mat.base_color_texture =
                    self.texture_slot(images, t.texture(), uv, true, &format!("{name}: baseColor"));
            }
            if let Some(t) = pbr.metallic_roughness_texture() {
                let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                mat.metallic_roughness_texture = self.texture_slot(
                    images,
                    t.texture(),
                    uv,
                    false,
                    &format!("{name}: metallicRoughness"),
                );
            }
            if let Some(t) = m.normal_texture() {
                mat.normal_scale = t.scale();
                let uv =
                    SlotUv::from_json(t.tex_coord(), t.extension_value("KHR_texture_transform"));
                mat.normal_texture =
                    self.texture_slot(images, t.texture(), uv, false, &format!("{name}: normal"));
            }
            let strength = m.emissive_strength().unwrap_or(1.0);
            mat.emissive = m.emissive_factor().map(|c| c * strength);
            mat.emissive_units = self.emissive_units;
            if let Some(t) = m.emissive_texture() {
                let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                mat.emissive_texture =
                    self.texture_slot(images, t.texture(), uv, true, &format!("{name}: emissive"));
            }
            mat.alpha_mode = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask(m.alpha_cutoff().unwrap_or(0.5)),
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            };
            mat.double_sided = m.double_sided();
            mat.cull_back_face = true;
            if let Some(s) = m.specular() {
                mat.specular_factor = s.specular_factor();
                mat.specular_color = s.specular_color_factor();
                // KHR_materials_specular: strength in the alpha channel (linear), F0 colour
                // in RGB (sRGB-encoded).
                if let Some(t) = s.specular_texture() {
                    let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                    mat.specular_texture = self.texture_slot(
                        images,
                        t.texture(),
                        uv,
                        false,
                        &format!("{name}: specular"),
                    );
                }
                if let Some(t) = s.specular_color_texture() {
                    let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                    mat.specular_color_texture = self.texture_slot(
                        images,
                        t.texture(),
                        uv,
                        true,
                        &format!("{name}: specularColor"),
                    );
                }
            }
            mat.ior = m.ior().unwrap_or(1.5);
            mat.transmission = m.transmission().map(|t| t.transmission_factor()).unwrap_or(0.0);
            mat.unlit = m.unlit();
            mat.volume = m.volume().map(|v| VolumeDesc {
                thickness_m: v.thickness_factor(),
                attenuation_distance_m: v.attenuation_distance(),
                attenuation_color: v.attenuation_color(),
            });
            sanitize_material(&mut mat, &mut self.scene.info.warnings);
            self.scene.materials.push(mat);
        }
    }

    pub(super) fn default_material(&mut self) -> u32 {
        *self.default_material.get_or_insert_with(|| {
            // The glTF default material is single-sided, so its back faces are culled too.
            self.scene.materials.push(Material { cull_back_face: true, ..Material::default() });
            (self.scene.materials.len() - 1) as u32
        })
    }
}

/// Clamps material factors to their valid ranges (non-finite → glTF default), with a
/// warning per fix: recoverable, so not an error (style §E).
fn sanitize_material(m: &mut Material, warnings: &mut Vec<String>) {
    let mut fix = |what: &str, v: &mut f32, lo: f32, hi: f32, default: f32| {
        let new = if v.is_finite() { v.clamp(lo, hi) } else { default };
        if new != *v {
            warnings
                .push(format!("material \"{}\": {what} {} out of range; using {new}", m.name, v));
            *v = new;
        }
    };
    for c in &mut m.base_color {
        fix("baseColorFactor", c, 0.0, 1.0, 1.0);
    }
    fix("metallicFactor", &mut m.metallic, 0.0, 1.0, 1.0);
    fix("roughnessFactor", &mut m.roughness, 0.0, 1.0, 1.0);
    for c in &mut m.emissive {
        fix("emissive", c, 0.0, f32::MAX, 0.0);
    }
    fix("specularFactor", &mut m.specular_factor, 0.0, 1.0, 1.0);
    for c in &mut m.specular_color {
        fix("specularColorFactor", c, 0.0, f32::MAX, 1.0);
    }
    fix("ior", &mut m.ior, 1.0, 10.0, 1.5);
    fix("transmissionFactor", &mut m.transmission, 0.0, 1.0, 0.0);
    fix("normalTexture.scale", &mut m.normal_scale, -f32::MAX, f32::MAX, 1.0);
    if let AlphaMode::Mask(c) = &mut m.alpha_mode {
        fix("alphaCutoff", c, 0.0, 1.0, 0.5);
    }
}
