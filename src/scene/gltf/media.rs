//! Participating media (mesh nodes with a `participating_medium` extras key,
//! KHR_materials_volume interiors) and the sky/sun from scene extras.

use super::Loader;
use crate::scene::error::SceneErrorKind as K;
use crate::scene::medium::{
    medium_from_extras, merge_meshes, open_edge_count, stray_medium_keys, volume_absorption,
};
use crate::scene::sky_spec::{sky_from_extras, stray_sky_keys};
use crate::scene::types::*;
use glam::Mat4;
use std::sync::Arc;

/// Sky and sun from the loaded scene's `extras` (see [`sky_from_extras`]).
pub(super) fn scene_sky(
    out: &mut LoadedScene,
    scene: &gltf::Scene,
    extras: &serde_json::Value,
) -> Result<(), K> {
    let name = scene.name().unwrap_or("");
    let found = sky_from_extras(extras).map_err(|e| K::InvalidValue {
        key: format!("scenes[{}].extras.{}", scene.index(), e.key),
        message: format!("scene \"{name}\": {}", e.message),
    })?;
    match found {
        Some(found) => {
            out.sky = Some(found.sky);
            out.sun = found.sun;
            out.info
                .warnings
                .extend(found.warnings.into_iter().map(|w| format!("{w} (scene \"{name}\")")));
        }
        None => {
            let stray = stray_sky_keys(extras);
            if !stray.is_empty() {
                out.info.warnings.push(format!(
                    "scene \"{name}\": extras {} look like sky/sun keys but there is no \
                     sky_model; no sky or sun taken from them",
                    stray.join(", ")
                ));
            }
        }
    }
    Ok(())
}

/// Parses glTF `extras` into JSON (absent or unparsable → `None`).
pub(super) fn parse_extras(extras: &gltf::json::Extras) -> Option<serde_json::Value> {
    extras.as_ref().and_then(|raw| serde_json::from_str(raw.get()).ok())
}

impl Loader<'_> {
    /// A mesh node with a `participating_medium` extras key: pushes one medium per placement
    /// and returns `true` (the node is not drawn). `false` for an ordinary node (with a
    /// warning when it has medium-like keys but no `participating_medium`).
    pub(super) fn medium_node(
        &mut self,
        node: &gltf::Node,
        node_name: &str,
        mesh: &gltf::Mesh,
        prims: &[Arc<MeshData>],
        extras: &serde_json::Value,
        transforms: &[Mat4],
    ) -> Result<bool, K> {
        let key = |k: &str| format!("nodes[{}].extras.{k}", node.index());
        let dir = self.dir.clone();
        let found = medium_from_extras(extras, |f| dir.join(f)).map_err(|e| K::InvalidValue {
            key: key(&e.key),
            message: format!("node \"{node_name}\": {}", e.message),
        })?;
        let Some((parts, unknown)) = found else {
            let stray = stray_medium_keys(extras);
            if !stray.is_empty() {
                self.scene.info.warnings.push(format!(
                    "node \"{node_name}\": extras {} look like medium keys but there is no \
                     participating_medium; drawn as a surface",
                    stray.join(", ")
                ));
            }
            return Ok(false);
        };
        let boundary = match self.medium_mesh_cache.get(&mesh.index()) {
            Some(m) => Arc::clone(m),
            None => {
                let name = mesh.name().unwrap_or(node_name);
                let m = merge_meshes(name, prims).ok_or_else(|| K::InvalidValue {
                    key: format!("nodes[{}].mesh", node.index()),
                    message: format!(
                        "node \"{node_name}\" is a participating medium but its mesh has no \
                         triangles to bound it"
                    ),
                })?;
                let open = open_edge_count(&m);
                if open > 0 {
                    self.scene.info.warnings.push(format!(
                        "node \"{node_name}\": medium boundary mesh is not closed ({open} open \
                         edges); inside/outside may be wrong"
                    ));
                }
                self.medium_mesh_cache.insert(mesh.index(), Arc::clone(&m));
                m
            }
        };
        if let DensityDesc::GridFile(f) = &parts.density
            && !f.is_file()
        {
            return Err(K::InvalidValue {
                key: key("grid_file"),
                message: format!("node \"{node_name}\": grid file {} does not exist", f.display()),
            });
        }
        for &t in transforms {
            self.scene.media.push(parts.clone().into_desc(
                node_name.to_string(),
                BoundsDesc::Mesh { mesh: Arc::clone(&boundary), transform: t },
            ));
        }
        let kind = extras.get("participating_medium").and_then(|v| v.as_str()).unwrap_or("?");
        self.scene.info.notes.push(format!(
            "node \"{node_name}\" became a participating medium ({kind}, from its extras); \
             its mesh is the medium boundary and is not drawn"
        ));
        if !unknown.is_empty() {
            self.scene.info.warnings.push(format!(
                "node \"{node_name}\": extras {} are not medium keys; ignored",
                unknown.join(", ")
            ));
        }
        Ok(true)
    }

    /// The primitives whose material has transmission > 0 and an absorbing
    /// KHR_materials_volume: (mesh, σ_a RGB m⁻¹, material name). Fixes go to the warnings.
    pub(super) fn volume_interiors(
        &mut self,
        prims: &[Arc<MeshData>],
    ) -> Vec<(Arc<MeshData>, [f32; 3], String)> {
        let mut out = Vec::new();
        for m in prims {
            let Some(mat) = self.scene.materials.get(m.material as usize) else { continue };
            let Some(volume) = mat.volume.filter(|_| mat.transmission > 0.0) else { continue };
            let name = mat.name.clone();
            let (sigma_a, notes) = volume_absorption(&volume);
            for n in notes {
                self.scene
                    .info
                    .warnings
                    .push(format!("material \"{name}\": KHR_materials_volume {n}"));
            }
            if let Some(s) = sigma_a {
                out.push((Arc::clone(m), s, name));
            }
        }
        out
    }
}
