//! Medium boundary meshes: open-edge count (closedness check) and merging primitives.

use crate::scene::types::*;
use std::sync::Arc;

/// Number of mesh edges (after welding vertices with identical positions) not shared by
/// exactly two triangles: 0 for a closed, manifold boundary.
pub fn open_edge_count(mesh: &MeshData) -> usize {
    use std::collections::HashMap;
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let key = p.to_array().map(|x| (x + 0.0).to_bits());
            let n = ids.len() as u32;
            *ids.entry(key).or_insert(n)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in mesh.indices.chunks_exact(3) {
        let v = [0, 1, 2].map(|i| welded.get(t[i] as usize).copied().unwrap_or(u32::MAX));
        for (a, b) in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
            if a != b {
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
    }
    edges.values().filter(|&&n| n != 2).count()
}

/// One mesh from several primitives (positions, normals, indices; material of the first),
/// for a medium boundary made of several primitives. A single primitive is returned as is.
pub fn merge_meshes(name: &str, parts: &[Arc<MeshData>]) -> Option<Arc<MeshData>> {
    match parts {
        [] => None,
        [one] => Some(Arc::clone(one)),
        [first, ..] => {
            let mut m =
                MeshData { name: name.to_string(), material: first.material, ..Default::default() };
            for p in parts {
                let base = m.positions.len() as u32;
                m.positions.extend_from_slice(&p.positions);
                if p.normals.len() == p.positions.len() {
                    m.normals.extend_from_slice(&p.normals);
                } else {
                    m.normals.extend(std::iter::repeat_n(glam::Vec3::Y, p.positions.len()));
                }
                m.indices.extend(p.indices.iter().map(|i| i + base));
            }
            Some(Arc::new(m))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_box_has_no_open_edges() {
        let b = crate::scene::primitives::box_mesh(glam::Vec3::ONE);
        assert_eq!(open_edge_count(&b), 0, "box (split normals) is closed once welded");
        let q = crate::scene::primitives::quad_mesh(glam::Vec2::ONE);
        assert_eq!(open_edge_count(&q), 4, "a quad has 4 boundary edges");
    }
}
