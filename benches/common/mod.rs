//! What the geometry benches share: the grid mesh the terrains are built as (`bvh`,
//! `heightfield`), and, re-exported, the toolkit's xorshift stream their rays come from.
#![allow(dead_code)]

pub use brume::testing::xorshift;

use brume::scene::MeshData;
use glam::{Vec2, Vec3};

/// A terrain mesh over a row-major grid of `nx × nz` vertices (`positions[j * nx + i]`,
/// at least 2 × 2): two triangles per cell, `(a, c, b)` and `(a, d, c)` with `a` the cell's
/// corner, `b` its +i neighbour, `d` its +j neighbour and `c` the opposite corner (the
/// height field's own split, so the two agree triangle for triangle); normals +Y, zero UVs,
/// material 0.
pub fn grid_mesh(name: &str, positions: Vec<Vec3>, nx: u32, nz: u32) -> MeshData {
    debug_assert_eq!(positions.len(), (nx * nz) as usize, "{nx} × {nz} grid");
    let mut indices = Vec::with_capacity(((nx - 1) * (nz - 1) * 6) as usize);
    for j in 0..nz - 1 {
        for i in 0..nx - 1 {
            let a = j * nx + i;
            let (b, c, d) = (a + 1, a + nx + 1, a + nx);
            indices.extend([a, c, b, a, d, c]);
        }
    }
    let len = positions.len();
    MeshData {
        name: name.into(),
        positions,
        normals: vec![Vec3::Y; len],
        uvs: vec![Vec2::ZERO; len],
        indices,
        ..MeshData::default()
    }
}
