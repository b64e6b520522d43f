//! Triangle-mesh builders for the scene file's built-in objects (box, quad) and the
//! normal generators shared by the glTF and OBJ loaders.
//!
//! Meshes are built in local space, centred at the origin, counter-clockwise winding seen
//! from outside (the geometric normal (b−a)×(c−a) points along the shading normal), with
//! material index 0; the caller rebases the material index and places the mesh.

use super::types::MeshData;
use glam::{Vec2, Vec3, Vec4};

/// An axis-aligned box of full extents `size` (m) centred at the origin: 6 faces × 4
/// vertices (so each face has its own flat normal and 0..1 UVs), 12 triangles, outward
/// normals, tangents along +u.
pub fn box_mesh(size: Vec3) -> MeshData {
    let h = size * 0.5;
    let mut m = MeshData { name: "box".into(), ..Default::default() };
    // (normal, u axis, v axis) with u × v = n so the winding below faces outward.
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    for (n, u, v) in faces {
        let c = n * h;
        let (du, dv) = (u * h, v * h);
        add_face(&mut m, c, du, dv, n, u);
    }
    m
}

/// A finite plane in XZ at y = 0 of full extents `size` = (x, z) in metres, normal +Y.
/// UV (0,0) is at (−x/2, 0, −z/2); u grows with +X and v with +Z, both over 0..1.
/// Two triangles, tangent +X. Use [`scale_uvs`] for repeats.
pub fn quad_mesh(size: Vec2) -> MeshData {
    let mut m = MeshData { name: "quad".into(), ..Default::default() };
    let (hx, hz) = (size.x * 0.5, size.y * 0.5);
    // u axis +X, v axis −Z (so u × v = +Y); image v (down) then grows toward +Z.
    add_face(&mut m, Vec3::ZERO, Vec3::X * hx, Vec3::NEG_Z * hz, Vec3::Y, Vec3::X);
    m
}

/// Multiplies every UV by `s` (texture repeats over the object).
pub fn scale_uvs(mesh: &mut MeshData, s: f32) {
    for uv in &mut mesh.uvs {
        *uv *= s;
    }
}

/// Appends one quad face centred at `c` with half-axes `du`, `dv` (du × dv ∥ n).
fn add_face(m: &mut MeshData, c: Vec3, du: Vec3, dv: Vec3, n: Vec3, tangent: Vec3) {
    let base = m.positions.len() as u32;
    // Corners and their UVs; image v runs opposite to the geometric v axis.
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    for (a, b) in corners {
        m.positions.push(c + du * a + dv * b);
        m.normals.push(n);
        m.uvs.push(Vec2::new((a + 1.0) * 0.5, 1.0 - (b + 1.0) * 0.5));
        m.tangents.push(tangent.extend(1.0));
    }
    m.indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
}

/// Area-weighted smooth vertex normals from indexed triangles. Vertices touched by no
/// (non-degenerate) triangle get +Y so the result is always unit length.
/// Indices must be < positions.len() (validated by the loaders beforehand; out-of-range
/// ones are ignored here rather than panicking).
pub fn smooth_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let (Some(&a), Some(&b), Some(&c)) = (
            positions.get(t[0] as usize),
            positions.get(t[1] as usize),
            positions.get(t[2] as usize),
        ) else {
            continue;
        };
        // The cross product's length is twice the area: area weighting for free.
        let n = (b - a).cross(c - a);
        if !n.is_finite() {
            continue;
        }
        for &i in t {
            if let Some(v) = acc.get_mut(i as usize) {
                *v += n;
            }
        }
    }
    acc.into_iter().map(|n| n.try_normalize().unwrap_or(Vec3::Y)).collect()
}

/// Flat shading with stored normals: un-indexes the mesh (3 fresh vertices per triangle,
/// UV sets and colours copied) and gives each triangle its geometric normal. Tangents are
/// dropped (meaningless without authored normals). The glTF loader uses it only for a
/// normal-mapped primitive without NORMAL (MikkTSpace needs vertex normals); otherwise a
/// mesh without normals is shaded flat by the geometric normal at no memory cost.
pub fn flatten_with_face_normals(m: &mut MeshData) {
    fn per_corner<T: Copy>(v: &[T], indices: &[u32], n: usize, fallback: T) -> Vec<T> {
        if v.len() != n || v.is_empty() {
            return Vec::new();
        }
        indices.iter().map(|&i| v.get(i as usize).copied().unwrap_or(fallback)).collect()
    }
    let tri_count = m.indices.len() / 3;
    let corners = m.indices.get(..tri_count * 3).unwrap_or(&[]);
    let n = m.positions.len();
    let mut positions = Vec::with_capacity(tri_count * 3);
    let mut normals = Vec::with_capacity(tri_count * 3);
    for t in corners.chunks_exact(3) {
        let p = |i: u32| m.positions.get(i as usize).copied().unwrap_or(Vec3::ZERO);
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let n = (b - a).cross(c - a).try_normalize().unwrap_or(Vec3::Y);
        positions.extend_from_slice(&[a, b, c]);
        normals.extend_from_slice(&[n, n, n]);
    }
    m.uvs = per_corner(&m.uvs, corners, n, Vec2::ZERO);
    m.uvs1 = per_corner(&m.uvs1, corners, n, Vec2::ZERO);
    m.colors = per_corner(&m.colors, corners, n, Vec4::ONE);
    m.indices = (0..positions.len() as u32).collect();
    m.positions = positions;
    m.normals = normals;
    m.tangents = Vec::<Vec4>::new();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's geometric normal must agree with its vertex normals (outward).
    fn assert_consistent_winding(m: &MeshData) {
        for (k, t) in m.indices.chunks_exact(3).enumerate() {
            let [a, b, c] = [0, 1, 2].map(|j| m.positions[t[j] as usize]);
            let g = (b - a).cross(c - a).normalize();
            let n = m.normals[t[0] as usize];
            // Faces are planar, so the normals should agree to rounding (1e-5).
            assert!((g - n).length() < 1e-5, "{}: triangle {k} winding {g} vs normal {n}", m.name);
        }
    }

    #[test]
    fn box_is_closed_and_outward() {
        let m = box_mesh(Vec3::new(2.0, 4.0, 6.0));
        assert_eq!(m.triangle_count(), 12, "box triangles");
        assert_eq!(m.positions.len(), 24, "box vertices");
        assert_consistent_winding(&m);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!(p.dot(*n) > 0.0, "normal {n} points outward at {p}");
            // Half extents 1, 2, 3 exactly (no rounding: products of ±1 and the halves).
            assert!(p.abs().cmple(Vec3::new(1.0, 2.0, 3.0)).all(), "inside extents: {p}");
        }
        assert!(
            m.uvs.iter().all(|uv| uv.cmpge(Vec2::ZERO).all() && uv.cmple(Vec2::ONE).all()),
            "uvs in 0..1"
        );
    }

    #[test]
    fn quad_faces_up() {
        let mut m = quad_mesh(Vec2::new(4.0, 2.0));
        assert_eq!(m.triangle_count(), 2, "quad triangles");
        assert_consistent_winding(&m);
        assert!(m.normals.iter().all(|n| *n == Vec3::Y), "normal +Y");
        assert!(
            m.positions.iter().all(|p| p.y == 0.0 && p.x.abs() == 2.0 && p.z.abs() == 1.0),
            "extents"
        );
        // u grows with +X, v with +Z.
        for (p, uv) in m.positions.iter().zip(&m.uvs) {
            assert_eq!(uv.x, if p.x > 0.0 { 1.0 } else { 0.0 }, "u at {p}");
            assert_eq!(uv.y, if p.z > 0.0 { 1.0 } else { 0.0 }, "v at {p}");
        }
        scale_uvs(&mut m, 3.0);
        assert!(m.uvs.iter().all(|uv| uv.max_element() <= 3.0), "scaled uvs");
    }

    #[test]
    fn smooth_and_flat_normals() {
        // Two triangles forming a right-angle fold along the x axis.
        let pos = [Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::Y];
        let idx = [0, 1, 3, 0, 2, 1]; // one triangle in the XY plane, one in the XZ plane
        let n = smooth_normals(&pos, &idx);
        assert_eq!(n.len(), 4, "one normal per vertex");
        assert!(n.iter().all(|v| (v.length() - 1.0).abs() < 1e-6), "unit normals: {n:?}");
        let mut m =
            MeshData { positions: pos.to_vec(), indices: idx.to_vec(), ..Default::default() };
        flatten_with_face_normals(&mut m);
        assert_eq!(m.positions.len(), 6, "un-indexed");
        assert_eq!(m.normals[0], m.normals[2], "flat within a triangle");
        assert_ne!(m.normals[0], m.normals[3], "different across the fold");
        // Out-of-range indices never panic.
        let n = smooth_normals(&pos, &[0, 1, 99]);
        assert_eq!(n.len(), 4, "ignored bad triangle");
    }
}
