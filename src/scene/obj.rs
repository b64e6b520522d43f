//! Wavefront OBJ/MTL loader (via `tobj`: triangulated, single index) → [`LoadedScene`].
//!
//! MTL → [`Material`] mapping (OBJ has no physically based model, so this is a documented
//! approximation; metallic is always 0):
//! - `Kd` → `base_color` (taken as linear, as written; OBJ colours are not sRGB-encoded in
//!   practice). Absent → 0.8 grey.
//! - `Ns` (Blinn-Phong exponent) → GGX α = sqrt(2 / (Ns + 2)) (Walter et al. 2007, §5.2,
//!   Phong ↔ Beckmann), and perceptual `roughness` = sqrt(α). Absent → roughness 1.
//! - `Ks` → `specular_factor` = max component of Ks, clamped to [0, 1] (Ks 0 = Lambertian,
//!   as in the Cornell box); `specular_color` = Ks / max. Absent → 0 (pure diffuse).
//! - `Ke` → `emissive` (linear RGB, taken as written). OBJ has no emission units; the value
//!   is treated exactly like a glTF `emissiveFactor × strength`, i.e. nits for (1,1,1)
//!   (the Cornell box light writes Ke 17 12 4).
//! - `map_Kd` → `base_color_texture` (sRGB-decoded), path relative to the OBJ's folder.
//!   A missing texture file is an error ([`SceneErrorKind::MissingTexture`](crate::scene::SceneErrorKind::MissingTexture)), consistent
//!   with glTF; an undecodable image is a warning and the slot is dropped.
//! - `d` (dissolve), `Ni`, `illum`, `Ka` and the other maps are ignored.
//! - No MTL (or a missing MTL file) → a warning and a default grey material
//!   (Kd 0.8, roughness 1, metallic 0; *not* the glTF default metal).
//!
//! OBJ texture coordinates have v up (origin bottom-left); they are flipped to the glTF
//! convention (v down, origin top-left) used by [`Texture::sample`]. Missing normals are
//! generated smooth and area-weighted.

use super::error::{SceneError, SceneErrorKind as K};
use super::primitives::smooth_normals;
use super::types::*;
use glam::{Mat4, Vec2, Vec3};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// The material used when an OBJ has no (usable) MTL: grey 0.8 Lambertian.
pub fn obj_default_material() -> Material {
    Material {
        name: "obj-default".into(),
        base_color: [0.8, 0.8, 0.8, 1.0],
        metallic: 0.0,
        roughness: 1.0,
        specular_factor: 0.0,
        ..Material::default()
    }
}

/// Loads a Wavefront OBJ (and its MTL libraries and `map_Kd` textures).
pub fn load_obj(path: &Path) -> Result<LoadedScene, SceneError> {
    load_inner(path).map_err(|kind| SceneError::new(path, kind))
}

fn load_inner(path: &Path) -> Result<LoadedScene, K> {
    let bytes = std::fs::read(path)?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    // `..Default::default()` keeps this compiling if tobj features add option fields.
    #[allow(clippy::needless_update)]
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mtl_dir = dir.clone();
    let result = tobj::load_obj_buf(&mut std::io::BufReader::new(bytes.as_slice()), &opts, |p| {
        tobj::load_mtl(mtl_dir.join(p))
    });
    let (models, mtl) = match result {
        Ok(r) => r,
        Err(tobj::LoadError::FaceVertexOutOfBounds) => {
            let text = String::from_utf8_lossy(&bytes);
            let (mesh, index, len) = find_bad_face_index(&text).unwrap_or(("?".into(), -1, 0));
            return Err(K::IndexOutOfRange { mesh, index, len });
        }
        Err(tobj::LoadError::ReadError) => {
            return Err(K::Obj("read error (not a UTF-8 text OBJ file?)".into()));
        }
        Err(e) => return Err(K::Obj(e.to_string())),
    };

    let mut scene = LoadedScene::default();
    scene.info.sources.push(path.to_path_buf());
    let tobj_materials = match mtl {
        Ok(m) => m,
        Err(e) => {
            scene.info.warnings.push(format!(
                "MTL library could not be loaded ({e}); using the default grey material"
            ));
            Vec::new()
        }
    };
    let mut tex_cache: HashMap<String, Option<u32>> = HashMap::new();
    for m in &tobj_materials {
        let mat = convert_material(m, &dir, &mut scene, &mut tex_cache)?;
        scene.materials.push(mat);
    }
    let mut default_index: Option<u32> = None;

    for model in models {
        let name = model.name.clone();
        let mesh = model.mesh;
        if mesh.indices.is_empty() {
            continue;
        }
        let positions: Vec<Vec3> =
            mesh.positions.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let n = positions.len();
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(K::NonFiniteVertex { mesh: name, index: i });
        }
        if let Some(&bad) = mesh.indices.iter().find(|&&i| i as usize >= n) {
            return Err(K::IndexOutOfRange { mesh: name, index: bad as i64, len: n });
        }
        let indices: Vec<u32> =
            mesh.indices.get(..mesh.indices.len() / 3 * 3).unwrap_or(&[]).to_vec();
        let mut uvs = Vec::new();
        if mesh.texcoords.len() == 2 * n {
            uvs = mesh.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], 1.0 - c[1])).collect();
            if let Some(i) = uvs.iter().position(|uv: &Vec2| !uv.is_finite()) {
                return Err(K::NonFiniteAttribute { mesh: name, attribute: "vt".into(), index: i });
            }
        }
        let mut normals: Vec<Vec3> = Vec::new();
        if mesh.normals.len() == 3 * n {
            normals = mesh.normals.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
            if normals.iter().all(|v| v.is_finite() && v.length_squared() > 1e-12) {
                normals.iter_mut().for_each(|v| *v = v.normalize());
            } else {
                scene
                    .info
                    .warnings
                    .push(format!("mesh \"{name}\": non-finite or zero normals; regenerated"));
                normals.clear();
            }
        }
        if normals.is_empty() {
            normals = smooth_normals(&positions, &indices);
        }
        let material = match mesh.material_id {
            Some(i) if i < tobj_materials.len() => i as u32,
            _ => *default_index.get_or_insert_with(|| {
                scene.info.warnings.push(format!(
                    "mesh \"{name}\" (and possibly others) has no MTL material; using the default grey (Kd 0.8)"
                ));
                scene.materials.push(obj_default_material());
                (scene.materials.len() - 1) as u32
            }),
        };
        let data = MeshData {
            name: name.clone(),
            positions,
            normals,
            uvs,
            tangents: Vec::new(),
            indices,
            material,
            ..Default::default()
        };
        scene.meshes.push(MeshInstance {
            mesh: Arc::new(data),
            transform: Mat4::IDENTITY,
            node_name: name,
            extras: None,
        });
    }
    Ok(scene)
}

fn convert_material(
    m: &tobj::Material,
    dir: &Path,
    scene: &mut LoadedScene,
    tex_cache: &mut HashMap<String, Option<u32>>,
) -> Result<Material, K> {
    let mut mat = obj_default_material();
    mat.name = m.name.clone();
    let finite01 = |v: f32| {
        if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 }
    };
    if let Some(kd) = m.diffuse {
        mat.base_color = [finite01(kd[0]), finite01(kd[1]), finite01(kd[2]), 1.0];
    }
    if let Some(ns) = m.shininess.filter(|s| s.is_finite()) {
        let alpha = (2.0 / (ns.max(0.0) + 2.0)).sqrt();
        mat.roughness = alpha.sqrt().clamp(0.0, 1.0);
    }
    if let Some(ks) = m.specular {
        let ks = ks.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 });
        let mx = ks[0].max(ks[1]).max(ks[2]);
        mat.specular_factor = mx.min(1.0);
        mat.specular_color = if mx > 0.0 { ks.map(|c| c / mx) } else { [1.0; 3] };
    }
    if let Some(ke) = m.emissive {
        mat.emissive = ke.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 });
    }
    if let Some(tex) = &m.diffuse_texture {
        let slot = match tex_cache.get(tex) {
            Some(s) => *s,
            None => {
                let p = dir.join(tex);
                let bytes = std::fs::read(&p)
                    .map_err(|e| crate::scene::error::missing_texture(tex, &p, &e))?;
                let s = match Texture::decode(tex.clone(), &bytes, true) {
                    Ok(t) => {
                        scene.textures.push(t);
                        Some((scene.textures.len() - 1) as u32)
                    }
                    Err(e) => {
                        scene
                            .info
                            .warnings
                            .push(format!("map_Kd {tex}: cannot decode ({e}); slot dropped"));
                        None
                    }
                };
                tex_cache.insert(tex.clone(), s);
                s
            }
        };
        mat.base_color_texture = slot.map(|texture| TextureRef::new(texture, 0));
    }
    Ok(mat)
}

/// Finds the first face vertex index that refers to no vertex (for a precise error, since
/// tobj only says "out of bounds"). Returns (object name, index as written, vertex count).
fn find_bad_face_index(text: &str) -> Option<(String, i64, usize)> {
    let nv = text.lines().filter(|l| l.split_whitespace().next() == Some("v")).count();
    let mut seen = 0i64;
    let mut name = String::from("unnamed");
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => seen += 1,
            Some("o") | Some("g") => name = it.collect::<Vec<_>>().join(" "),
            Some("f") => {
                for tok in it {
                    let Some(Ok(vi)) = tok.split('/').next().map(str::parse::<i64>) else {
                        continue;
                    };
                    // Negative indices are relative to the vertices read so far.
                    let resolved = if vi < 0 { seen + vi + 1 } else { vi };
                    if resolved < 1 || resolved > nv as i64 {
                        return Some((name, vi, nv));
                    }
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roughness_mapping() {
        let mut scene = LoadedScene::default();
        let mut cache = HashMap::new();
        let mk = |ns: f32| tobj::Material { shininess: Some(ns), ..Default::default() };
        let r0 =
            convert_material(&mk(0.0), Path::new("."), &mut scene, &mut cache).map(|m| m.roughness);
        // Ns = 0: α = sqrt(2/2) = 1 → roughness 1 exactly.
        assert_eq!(r0.ok(), Some(1.0), "Ns 0 is fully rough");
        let r = convert_material(&mk(998.0), Path::new("."), &mut scene, &mut cache)
            .map(|m| m.roughness);
        // Ns = 998: α = sqrt(0.002) = 0.0447, roughness = 0.2115 (4 digits by hand).
        let r = r.unwrap_or(f32::NAN);
        assert!((r - 0.2115).abs() < 1e-3, "Ns 998 → roughness {r}");
    }

    #[test]
    fn bad_face_scan() {
        let t = "o tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
        assert_eq!(find_bad_face_index(t), Some(("tri".into(), 7, 3)), "positive");
        let t = "v 0 0 0\nf -1 -2 -3\n";
        assert_eq!(find_bad_face_index(t), Some(("unnamed".into(), -2, 1)), "relative");
        assert_eq!(find_bad_face_index("v 0 0 0\nf 1 1 1\n"), None, "valid");
    }
}
