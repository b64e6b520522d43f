//! The loader output: [`LoadedScene`] with its diagnostics, and how scenes merge.

use super::{
    BoundsDesc, CameraDesc, EmissiveUnits, Light, Material, MediumDesc, MeshData, MeshInstance,
    ShapeInstance, SkyDesc, SunDesc, Texture,
};
use glam::Mat4;
use std::path::PathBuf;
use std::sync::Arc;

/// File format of a loaded scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneFormat {
    /// glTF JSON.
    Gltf,
    /// glTF binary.
    Glb,
    /// Wavefront OBJ.
    Obj,
}

/// What the loader saw, for `brume info` and for the rules that depend on the producer.
#[derive(Clone, Debug, Default)]
pub struct SceneInfo {
    /// Files loaded (for a scene file: every asset).
    pub sources: Vec<PathBuf>,
    /// `asset.generator` of glTF files (e.g. "Khronos glTF Blender I/O v5.2.41").
    pub generator: Option<String>,
    /// Extensions used and supported.
    pub extensions_supported: Vec<String>,
    /// Extensions present but not supported (one warning per file each).
    pub extensions_unsupported: Vec<String>,
    /// Non-fatal problems (skipped primitives, undecodable textures, ...).
    pub warnings: Vec<String>,
    /// Expected conversions worth knowing about, not problems (e.g. a glTF fog node that
    /// became a participating medium).
    pub notes: Vec<String>,
    /// glTF `scenes[i].extras` of the loaded scene (Blender scene Custom Properties).
    pub scene_extras: Option<serde_json::Value>,
    /// Per source file: the emission units its producer implies (Blender files: Blender).
    pub emissive_units: Vec<(PathBuf, EmissiveUnits)>,
    /// Per source file: the features it uses, for `brume info`.
    pub features: Vec<(PathBuf, FileFeatures)>,
}

/// What one file uses, as `brume info` lists it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FileFeatures {
    /// Texture slots with a KHR_texture_transform.
    pub texture_transforms: usize,
    /// Texture slots reading TEXCOORD_1.
    pub uv1_slots: usize,
    /// Primitives with TEXCOORD_1 (loaded).
    pub uv1_primitives: usize,
    /// Primitives with COLOR_0.
    pub vertex_color_primitives: usize,
    /// Primitives whose tangents were generated (MikkTSpace).
    pub generated_tangents: usize,
    /// Mesh placements (one per node × primitive × GPU instance).
    pub placements: usize,
    /// Nodes using EXT_mesh_gpu_instancing.
    pub gpu_instanced_nodes: usize,
    /// Cameras.
    pub cameras: usize,
    /// Punctual lights.
    pub lights: usize,
    /// Alpha-blended materials.
    pub blend_materials: usize,
    /// Alpha-masked materials.
    pub mask_materials: usize,
    /// Double-sided materials.
    pub double_sided_materials: usize,
    /// Unlit materials.
    pub unlit_materials: usize,
    /// Emissive materials.
    pub emissive_materials: usize,
    /// Samplers other than the default (repeat, linear): nearest or clamp/mirror.
    pub non_default_samplers: usize,
}

impl FileFeatures {
    /// One line: the features that are present (`none` when nothing notable is).
    pub fn summary(&self) -> String {
        let mut v = Vec::new();
        let mut add = |n: usize, what: &str| {
            if n > 0 {
                v.push(format!("{what} ×{n}"));
            }
        };
        add(self.texture_transforms, "texture transforms");
        add(self.uv1_slots, "texture slots on TEXCOORD_1");
        add(self.uv1_primitives, "primitives with TEXCOORD_1");
        add(self.vertex_color_primitives, "primitives with vertex colours");
        add(self.generated_tangents, "primitives with generated (MikkTSpace) tangents");
        add(self.placements, "mesh placements");
        add(self.gpu_instanced_nodes, "EXT_mesh_gpu_instancing nodes");
        add(self.cameras, "cameras");
        add(self.lights, "punctual lights");
        add(self.blend_materials, "alpha-blend materials");
        add(self.mask_materials, "alpha-mask materials");
        add(self.double_sided_materials, "double-sided materials");
        add(self.unlit_materials, "unlit materials");
        add(self.emissive_materials, "emissive materials");
        add(self.non_default_samplers, "non-default samplers");
        if v.is_empty() { "none".into() } else { v.join(", ") }
    }
}

/// Everything a loader produced. Indices inside (materials, textures) are local to it;
/// [`LoadedScene::append`] merges scenes and rebases them.
#[derive(Clone, Debug, Default)]
pub struct LoadedScene {
    /// Mesh placements.
    pub meshes: Vec<MeshInstance>,
    /// Analytic primitives.
    pub shapes: Vec<ShapeInstance>,
    /// Material table.
    pub materials: Vec<Material>,
    /// Texture table.
    pub textures: Vec<Texture>,
    /// Punctual lights.
    pub lights: Vec<Light>,
    /// Cameras.
    pub cameras: Vec<CameraDesc>,
    /// Participating media.
    pub media: Vec<MediumDesc>,
    /// Sky, if the scene asks for one.
    pub sky: Option<SkyDesc>,
    /// Sun, if the scene places one.
    pub sun: Option<SunDesc>,
    /// Diagnostics.
    pub info: SceneInfo,
}

impl LoadedScene {
    /// Total triangle count over all instances.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.mesh.triangle_count()).sum()
    }

    /// Merge `other` into `self`, applying `transform` to all its placements, lights and
    /// cameras, and rebasing material and texture indices.
    pub fn append(&mut self, other: LoadedScene, transform: Mat4) {
        let placeable = self.absorb(other);
        self.place(&placeable, transform);
    }

    /// Take `other`'s materials, textures, sky, sun and diagnostics into `self`, and return
    /// the rest (meshes, shapes, lights, cameras, media: untransformed) with its material
    /// and texture indices rebased onto `self`, ready for [`LoadedScene::place`] any number
    /// of times. Placing it twice shares every mesh (`Arc`), so the copies are instances.
    pub fn absorb(&mut self, mut other: LoadedScene) -> LoadedScene {
        let mat_base = self.materials.len() as u32;
        let tex_base = self.textures.len() as u32;
        for m in &mut other.materials {
            for slot in m.texture_slots_mut() {
                if let Some(t) = slot {
                    t.texture += tex_base;
                }
            }
        }
        // Rebase each shared mesh once, so instances keep sharing one `Arc`.
        if mat_base != 0 {
            let mut rebased: std::collections::HashMap<*const MeshData, Arc<MeshData>> =
                std::collections::HashMap::new();
            for inst in &mut other.meshes {
                let m = rebased.entry(Arc::as_ptr(&inst.mesh)).or_insert_with(|| {
                    let mut mesh = (*inst.mesh).clone();
                    mesh.material += mat_base;
                    Arc::new(mesh)
                });
                inst.mesh = m.clone();
            }
            for sh in &mut other.shapes {
                sh.material += mat_base;
            }
        }
        if self.sky.is_none() {
            self.sky = other.sky.take();
        }
        if self.sun.is_none() {
            self.sun = other.sun.take();
        }
        self.materials.append(&mut other.materials);
        self.textures.append(&mut other.textures);
        let i = std::mem::take(&mut other.info);
        self.info.sources.extend(i.sources);
        if self.info.generator.is_none() {
            self.info.generator = i.generator;
        }
        self.info.extensions_supported.extend(i.extensions_supported);
        self.info.extensions_unsupported.extend(i.extensions_unsupported);
        self.info.warnings.extend(i.warnings);
        self.info.notes.extend(i.notes);
        if self.info.scene_extras.is_none() {
            self.info.scene_extras = i.scene_extras;
        }
        self.info.emissive_units.extend(i.emissive_units);
        self.info.features.extend(i.features);
        other
    }

    /// Place a scene returned by [`LoadedScene::absorb`] (its indices already refer to
    /// `self`) with `transform` applied to its placements, lights, cameras and media.
    pub fn place(&mut self, placeable: &LoadedScene, transform: Mat4) {
        self.meshes.extend(
            placeable
                .meshes
                .iter()
                .map(|inst| MeshInstance { transform: transform * inst.transform, ..inst.clone() }),
        );
        self.shapes.extend(
            placeable
                .shapes
                .iter()
                .map(|sh| ShapeInstance { transform: transform * sh.transform, ..sh.clone() }),
        );
        self.lights.extend(placeable.lights.iter().map(|l| Light {
            position: transform.transform_point3(l.position),
            direction: transform.transform_vector3(l.direction).normalize_or(l.direction),
            ..l.clone()
        }));
        self.cameras.extend(
            placeable
                .cameras
                .iter()
                .map(|c| CameraDesc { transform: transform * c.transform, ..c.clone() }),
        );
        self.media.extend(placeable.media.iter().map(|m| {
            let mut m = m.clone();
            match &mut m.bounds {
                BoundsDesc::Infinite => {}
                BoundsDesc::Box { transform: t } | BoundsDesc::Mesh { transform: t, .. } => {
                    *t = transform * *t;
                }
            }
            m
        }));
    }
}
