//! Tangent generation for normal-mapped meshes that come without TANGENT.
//!
//! glTF 2.0 §3.7.2.1: "When tangents are not specified, client implementations SHOULD
//! calculate tangents using default MikkTSpace algorithms with the specified vertex
//! positions, normals, and texture coordinates associated with the normal texture." This
//! uses the `mikktspace` crate (Mikkelsen 2008, *Simulation of Wrinkled Surfaces
//! Revisited*), which produces one tangent per triangle corner; corners of a shared vertex
//! that get different tangents (UV seams, mirrored UVs) are split into separate vertices,
//! so the mesh stays indexed and every vertex keeps a single tangent.
//!
//! Convention (as glTF's): tangent.xyz points along +u of the chosen UV set, and the
//! bitangent is `cross(normal, tangent.xyz) * tangent.w`, pointing along +v.

use super::types::MeshData;
use glam::{Vec2, Vec3, Vec4};

/// Two corner tangents closer than this (cosine of the angle, same handedness) are the
/// same vertex tangent: 0.9999 is about 0.8°, far below what a normal map can show and well
/// above the crate's float noise for one vertex.
const SAME_TANGENT_COS: f32 = 0.9999;

struct Corners<'a> {
    m: &'a MeshData,
    uvs: &'a [Vec2],
    out: Vec<Vec4>,
}

impl Corners<'_> {
    #[inline]
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.m.indices.get(face * 3 + vert).copied().unwrap_or(0) as usize
    }
}

impl mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.m.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.m.positions.get(self.vertex(face, vert)).copied().unwrap_or(Vec3::ZERO).to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.m.normals.get(self.vertex(face, vert)).copied().unwrap_or(Vec3::Z).to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs.get(self.vertex(face, vert)).copied().unwrap_or(Vec2::ZERO).to_array()
    }
    fn set_tangent_encoded(&mut self, t: [f32; 4], face: usize, vert: usize) {
        if let Some(c) = self.out.get_mut(face * 3 + vert) {
            *c = Vec4::from_array(t);
        }
    }
}

/// Generates MikkTSpace tangents for `m` from UV set `set` (0 or 1), splitting vertices
/// whose corners disagree. Returns `false` (mesh unchanged) when the mesh lacks normals or
/// that UV set, or when the generator fails or gives non-finite tangents.
pub fn generate_tangents(m: &mut MeshData, set: u32) -> bool {
    let n = m.positions.len();
    let uvs = if set == 1 { m.uvs1.clone() } else { m.uvs.clone() };
    if m.normals.len() != n || uvs.len() != n || m.indices.len() < 3 {
        return false;
    }
    let mut corners = Corners { m, uvs: &uvs, out: vec![Vec4::ZERO; m.indices.len() / 3 * 3] };
    if !mikktspace::generate_tangents(&mut corners) {
        return false;
    }
    let out = corners.out;
    if out.iter().any(|t| !t.is_finite()) {
        return false;
    }
    // Weld: the first corner of a vertex sets its tangent; a disagreeing corner reuses a
    // matching split copy or makes a new one.
    let mut tangent: Vec<Option<Vec4>> = vec![None; n];
    let mut copies: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut extra: Vec<(usize, Vec4)> = Vec::new();
    let same = |a: Vec4, b: Vec4| {
        a.w.signum() == b.w.signum() && a.truncate().dot(b.truncate()) >= SAME_TANGENT_COS
    };
    for (c, &t) in out.iter().enumerate() {
        let v = m.indices[c] as usize;
        match tangent[v] {
            None => tangent[v] = Some(t),
            Some(t0) if same(t0, t) => {}
            Some(_) => {
                let found = copies[v].iter().copied().find(|&k| same(extra[k as usize - n].1, t));
                let k = match found {
                    Some(k) => k,
                    None => {
                        let k = (n + extra.len()) as u32;
                        extra.push((v, t));
                        copies[v].push(k);
                        k
                    }
                };
                m.indices[c] = k;
            }
        }
    }
    let mut tangents: Vec<Vec4> = tangent.into_iter().map(|t| t.unwrap_or(Vec4::X)).collect();
    for &(v, t) in &extra {
        m.positions.push(m.positions[v]);
        m.normals.push(m.normals[v]);
        if !m.uvs.is_empty() {
            m.uvs.push(m.uvs[v]);
        }
        if !m.uvs1.is_empty() {
            m.uvs1.push(m.uvs1[v]);
        }
        if !m.colors.is_empty() {
            m.colors.push(m.colors[v]);
        }
        tangents.push(t);
    }
    // w must be exactly ±1 (glTF).
    for t in &mut tangents {
        t.w = if t.w < 0.0 { -1.0 } else { 1.0 };
    }
    m.tangents = tangents;
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit quad in the xz plane (normal +y) with UVs u = x, v = z: +u is +x, +v is +z.
    fn quad() -> MeshData {
        MeshData {
            name: "q".into(),
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 1.0),
                Vec3::new(0.0, 0.0, 1.0),
            ],
            normals: vec![Vec3::Y; 4],
            uvs: vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0),
            ],
            indices: vec![0, 2, 1, 0, 3, 2],
            ..Default::default()
        }
    }

    // MikkTSpace on a flat, affinely mapped quad is exact up to float rounding; 1e-5 is a
    // few ulps of the unit vectors involved.
    const EPS: f32 = 1e-5;

    #[test]
    fn quad_tangent_follows_u_and_bitangent_follows_v() {
        let mut m = quad();
        assert!(generate_tangents(&mut m, 0), "generated");
        assert_eq!(m.tangents.len(), m.positions.len(), "one tangent per vertex");
        for (i, t) in m.tangents.iter().enumerate() {
            assert!(
                (t.truncate() - Vec3::X).length() < EPS,
                "vertex {i}: tangent {t:?} along +u = +x"
            );
            let bitangent = m.normals[i].cross(t.truncate()) * t.w;
            assert!(
                (bitangent - Vec3::Z).length() < EPS,
                "vertex {i}: bitangent {bitangent:?} along +v = +z"
            );
        }
    }

    #[test]
    fn mirrored_uv_flips_handedness() {
        // v = 1 − z: +v now points along −z, so the bitangent sign must flip. With n = +y
        // and t = +x, cross(n, t) = −z: w = −1 for v = z (the test above), +1 here.
        let mut m = quad();
        for uv in &mut m.uvs {
            uv.y = 1.0 - uv.y;
        }
        assert!(generate_tangents(&mut m, 0), "generated");
        for (i, t) in m.tangents.iter().enumerate() {
            assert!((t.truncate() - Vec3::X).length() < EPS, "vertex {i}: tangent {t:?}");
            assert_eq!(t.w, 1.0, "vertex {i}: mirrored v gives w = +1");
            let bitangent = m.normals[i].cross(t.truncate()) * t.w;
            assert!((bitangent + Vec3::Z).length() < EPS, "vertex {i}: bitangent along +v = −z");
        }
    }

    #[test]
    fn missing_uvs_or_normals_leave_the_mesh_alone() {
        let mut m = quad();
        m.uvs.clear();
        assert!(!generate_tangents(&mut m, 0), "no UV set 0");
        let mut m = quad();
        assert!(!generate_tangents(&mut m, 1), "no UV set 1");
        assert!(m.tangents.is_empty(), "unchanged");
    }
}
