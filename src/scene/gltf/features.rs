//! Extension lists (supported, unsupported, geometry-changing) and per-file feature counts.

use super::Loader;
use crate::scene::types::*;
use std::path::Path;

/// Extensions this loader implements (or parses for later use).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_volume",
    "KHR_texture_transform",
    "EXT_mesh_gpu_instancing",
];

/// Required extensions without which the geometry itself cannot be read correctly.
pub(super) const GEOMETRY_EXTENSIONS: &[&str] =
    &["KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_mesh_quantization"];

/// Files each extension the document lists (used or required) as supported or not, with
/// one warning per unsupported extension.
pub(super) fn list_extensions(doc: &gltf::Document, info: &mut SceneInfo) {
    // One warning per unsupported extension and file, whether it is only used or also
    // required (a required one must be listed in extensionsUsed too, but a file may forget).
    let required: Vec<&str> = doc.extensions_required().collect();
    let mut listed: Vec<&str> = doc.extensions_used().collect();
    for ext in &required {
        if !listed.contains(ext) {
            listed.push(ext);
        }
    }
    for ext in listed {
        if SUPPORTED_EXTENSIONS.contains(&ext) {
            info.extensions_supported.push(ext.to_string());
        } else if !info.extensions_unsupported.iter().any(|e| e == ext) {
            info.extensions_unsupported.push(ext.to_string());
            info.warnings.push(if required.contains(&ext) {
                format!("required glTF extension {ext} is not supported; rendering without it")
            } else {
                format!("glTF extension {ext} is not supported; ignored")
            });
        }
    }
}

impl Loader<'_> {
    /// Counts the materials' features and files the summary in the scene info.
    pub(super) fn finish_features(&mut self, path: &Path) {
        let f = &mut self.features;
        for m in &self.scene.materials {
            f.blend_materials += (m.alpha_mode == AlphaMode::Blend) as usize;
            f.mask_materials += matches!(m.alpha_mode, AlphaMode::Mask(_)) as usize;
            f.double_sided_materials += m.double_sided as usize;
            f.unlit_materials += m.unlit as usize;
            f.emissive_materials += m.emissive.iter().any(|&c| c > 0.0) as usize;
        }
        f.placements = self.scene.meshes.len();
        f.cameras = self.scene.cameras.len();
        f.lights = self.scene.lights.len();
        self.scene.info.features.push((path.to_path_buf(), std::mem::take(f)));
    }
}
