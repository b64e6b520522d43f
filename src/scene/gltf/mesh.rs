//! Mesh primitives → [`MeshData`]: positions, indices (strips and fans triangulated),
//! normals, UV sets, vertex colours and tangents.

use super::Loader;
use crate::scene::error::SceneErrorKind as K;
use crate::scene::primitives::{flatten_with_face_normals, smooth_normals};
use crate::scene::types::*;
use glam::{Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};
use std::sync::Arc;

impl Loader<'_> {
    /// All triangle primitives of a glTF mesh, loaded once and shared.
    pub(super) fn mesh(&mut self, mesh: &gltf::Mesh) -> Result<Vec<Arc<MeshData>>, K> {
        if let Some(v) = self.mesh_cache.get(&mesh.index()) {
            return Ok(v.clone());
        }
        let base =
            mesh.name().map(str::to_string).unwrap_or_else(|| format!("mesh{}", mesh.index()));
        let count = mesh.primitives().len();
        let mut out = Vec::new();
        for prim in mesh.primitives() {
            let name = if count > 1 { format!("{base}#{}", prim.index()) } else { base.clone() };
            if let Some(m) = self.primitive(&prim, name)? {
                out.push(Arc::new(m));
            }
        }
        self.mesh_cache.insert(mesh.index(), out.clone());
        Ok(out)
    }

    fn primitive(&mut self, prim: &gltf::Primitive, name: String) -> Result<Option<MeshData>, K> {
        let mode = prim.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            self.scene.info.warnings.push(format!(
                "mesh \"{name}\": {mode:?} primitive skipped (only triangles are rendered)"
            ));
            return Ok(None);
        }
        let Some(pos_acc) = prim.get(&Semantic::Positions) else {
            self.scene
                .info
                .warnings
                .push(format!("mesh \"{name}\": primitive without POSITION skipped"));
            return Ok(None);
        };
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));

        // Positions.
        if !self.check_accessor(
            &pos_acc,
            &format!("mesh \"{name}\" POSITION"),
            &[DataType::F32],
            Dimensions::Vec3,
        )? {
            self.scene
                .info
                .warnings
                .push(format!("mesh \"{name}\": POSITION has no data; skipped"));
            return Ok(None);
        }
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| K::Gltf(format!("mesh \"{name}\": POSITION unreadable")))?
            .map(Vec3::from_array)
            .collect();
        let n = positions.len();
        if n != pos_acc.count() {
            return Err(K::Gltf(format!(
                "mesh \"{name}\": POSITION yielded {n} of {} vertices",
                pos_acc.count()
            )));
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(K::NonFiniteVertex { mesh: name, index: i });
        }

        // Indices (validated against the vertex count before any use).
        let raw: Vec<u32> = match prim.indices() {
            Some(acc) => {
                self.check_accessor(
                    &acc,
                    &format!("mesh \"{name}\" indices"),
                    &[DataType::U8, DataType::U16, DataType::U32],
                    Dimensions::Scalar,
                )?;
                reader
                    .read_indices()
                    .ok_or_else(|| K::Gltf(format!("mesh \"{name}\": indices unreadable")))?
                    .into_u32()
                    .collect()
            }
            None => (0..n as u32).collect(),
        };
        if let Some(&bad) = raw.iter().find(|&&i| i as usize >= n) {
            return Err(K::IndexOutOfRange { mesh: name, index: bad as i64, len: n });
        }
        if mode == Mode::Triangles && !raw.len().is_multiple_of(3) {
            self.scene
                .info
                .warnings
                .push(format!("mesh \"{name}\": {} trailing indices ignored", raw.len() % 3));
        }
        let indices = triangulate(mode, raw);

        // Optional attributes.
        let mut normals = Vec::new();
        if let Some(acc) = prim.get(&Semantic::Normals) {
            if self.check_accessor(
                &acc,
                &format!("mesh \"{name}\" NORMAL"),
                &[DataType::F32],
                Dimensions::Vec3,
            )? {
                normals = reader
                    .read_normals()
                    .map(|it| it.map(Vec3::from_array).collect())
                    .unwrap_or_default();
                if normals.len() != n {
                    return Err(K::Gltf(format!(
                        "mesh \"{name}\": NORMAL has {} entries for {n} vertices",
                        normals.len()
                    )));
                }
            }
        }
        let uvs = self.uv_set(prim, 0, &name, n)?;
        let uvs1 = self.uv_set(prim, 1, &name, n)?;
        let colors = self.vertex_colors(prim, &name, n)?;
        let mut tangents: Vec<Vec4> = Vec::new();
        if let Some(acc) = prim.get(&Semantic::Tangents) {
            if self.check_accessor(
                &acc,
                &format!("mesh \"{name}\" TANGENT"),
                &[DataType::F32],
                Dimensions::Vec4,
            )? {
                tangents = reader
                    .read_tangents()
                    .map(|it| it.map(Vec4::from_array).collect())
                    .unwrap_or_default();
                if tangents.len() != n || tangents.iter().any(|t| !t.is_finite()) {
                    self.scene
                        .info
                        .warnings
                        .push(format!("mesh \"{name}\": invalid TANGENT data dropped"));
                    tangents.clear();
                }
            }
        }

        let material = match prim.material().index() {
            Some(i) if i < self.scene.materials.len() => i as u32,
            _ => self.default_material(),
        };
        if !uvs1.is_empty() {
            self.features.uv1_primitives += 1;
        }
        if !colors.is_empty() {
            self.features.vertex_color_primitives += 1;
        }
        let mut m = MeshData {
            name,
            positions,
            normals: Vec::new(),
            uvs,
            uvs1,
            colors,
            tangents,
            indices,
            material,
        };
        // Normal map without tangents: MikkTSpace tangents from the normal texture's UV set
        // (below), which need vertex normals.
        let normal_set = self
            .scene
            .materials
            .get(m.material as usize)
            .and_then(|mat| mat.normal_texture)
            .map(|t| t.texcoord);
        if normals.is_empty() {
            // No NORMAL: flat shading by the geometric normal (glTF 2.0 §3.7.2.1), which the
            // renderer uses where a mesh stores no normals; authored tangents are meaningless
            // then. Only a normal map that needs generated tangents still un-indexes the mesh
            // into per-face normals.
            m.tangents.clear();
            if normal_set.is_some() {
                flatten_with_face_normals(&mut m);
            }
        } else {
            let ok = normals.iter().all(|v| v.is_finite() && v.length_squared() > 1e-12);
            if ok {
                m.normals = normals.into_iter().map(|v| v.normalize()).collect();
            } else {
                self.scene
                    .info
                    .warnings
                    .push(format!("mesh \"{}\": non-finite or zero normals; regenerated", m.name));
                m.normals = smooth_normals(&m.positions, &m.indices);
            }
        }
        if m.indices.is_empty() {
            self.scene.info.warnings.push(format!("mesh \"{}\": no triangles; skipped", m.name));
            return Ok(None);
        }
        if let Some(set) = normal_set
            && m.tangents.is_empty()
        {
            if crate::scene::tangents::generate_tangents(&mut m, set) {
                self.features.generated_tangents += 1;
            } else {
                self.scene.info.warnings.push(format!(
                    "mesh \"{}\": normal map but no TANGENT, and no MikkTSpace tangents could \
                     be made (no TEXCOORD_{set}?); the UV gradient is used instead",
                    m.name
                ));
            }
        }
        Ok(Some(m))
    }

    /// TEXCOORD_`set` of a primitive (float, or normalised u8/u16), or empty when absent.
    fn uv_set(
        &mut self,
        prim: &gltf::Primitive,
        set: u32,
        name: &str,
        n: usize,
    ) -> Result<Vec<Vec2>, K> {
        let attr = format!("TEXCOORD_{set}");
        let Some(acc) = prim.get(&Semantic::TexCoords(set)) else { return Ok(Vec::new()) };
        if !self.check_accessor(
            &acc,
            &format!("mesh \"{name}\" {attr}"),
            &[DataType::F32, DataType::U8, DataType::U16],
            Dimensions::Vec2,
        )? {
            return Ok(Vec::new());
        }
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let uvs: Vec<Vec2> = reader
            .read_tex_coords(set)
            .map(|t| t.into_f32().map(Vec2::from_array).collect())
            .unwrap_or_default();
        if uvs.len() != n {
            return Err(K::Gltf(format!(
                "mesh \"{name}\": {attr} has {} entries for {n} vertices",
                uvs.len()
            )));
        }
        if let Some(i) = uvs.iter().position(|uv| !uv.is_finite()) {
            return Err(K::NonFiniteAttribute {
                mesh: name.to_string(),
                attribute: attr,
                index: i,
            });
        }
        Ok(uvs)
    }

    /// COLOR_0 (RGB or RGBA; float, normalised u8 or u16) as linear RGBA, or empty.
    fn vertex_colors(
        &mut self,
        prim: &gltf::Primitive,
        name: &str,
        n: usize,
    ) -> Result<Vec<Vec4>, K> {
        let Some(acc) = prim.get(&Semantic::Colors(0)) else { return Ok(Vec::new()) };
        let dims =
            if acc.dimensions() == Dimensions::Vec3 { Dimensions::Vec3 } else { Dimensions::Vec4 };
        if !self.check_accessor(
            &acc,
            &format!("mesh \"{name}\" COLOR_0"),
            &[DataType::F32, DataType::U8, DataType::U16],
            dims,
        )? {
            return Ok(Vec::new());
        }
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let colors: Vec<Vec4> = reader
            .read_colors(0)
            .map(|c| c.into_rgba_f32().map(Vec4::from_array).collect())
            .unwrap_or_default();
        if colors.len() != n {
            return Err(K::Gltf(format!(
                "mesh \"{name}\": COLOR_0 has {} entries for {n} vertices",
                colors.len()
            )));
        }
        if let Some(i) = colors.iter().position(|c| !c.is_finite()) {
            return Err(K::NonFiniteAttribute {
                mesh: name.to_string(),
                attribute: "COLOR_0".into(),
                index: i,
            });
        }
        // glTF colours are in [0, 1]; clamp what a careless writer puts outside.
        Ok(colors.into_iter().map(|c| c.clamp(Vec4::ZERO, Vec4::ONE)).collect())
    }
}

/// Converts an index list of `mode` to a triangle list (glTF 2.0 §3.7.2.1 orderings); a
/// list is truncated in place (no copy).
fn triangulate(mode: Mode, mut idx: Vec<u32>) -> Vec<u32> {
    let mut out = Vec::new();
    match mode {
        Mode::TriangleStrip => {
            // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
            for (i, w) in idx.windows(3).enumerate() {
                if i % 2 == 0 {
                    out.extend_from_slice(&[w[0], w[1], w[2]]);
                } else {
                    out.extend_from_slice(&[w[0], w[2], w[1]]);
                }
            }
        }
        Mode::TriangleFan => {
            // p_i = {v_{i+1}, v_{i+2}, v_0}
            if let Some(&first) = idx.first() {
                for w in idx.get(1..).unwrap_or(&[]).windows(2) {
                    out.extend_from_slice(&[w[0], w[1], first]);
                }
            }
        }
        _ => {
            idx.truncate(idx.len() / 3 * 3);
            return idx;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_and_fan_triangulation() {
        let idx = vec![0, 1, 2, 3, 4];
        assert_eq!(
            triangulate(Mode::TriangleStrip, idx.clone()),
            vec![0, 1, 2, 1, 3, 2, 2, 3, 4],
            "strip"
        );
        assert_eq!(
            triangulate(Mode::TriangleFan, idx.clone()),
            vec![1, 2, 0, 2, 3, 0, 3, 4, 0],
            "fan"
        );
        assert_eq!(triangulate(Mode::Triangles, idx), vec![0, 1, 2], "list, trailing dropped");
        assert!(triangulate(Mode::TriangleFan, vec![]).is_empty(), "empty fan");
        assert!(triangulate(Mode::TriangleStrip, vec![0, 1]).is_empty(), "short strip");
    }
}
