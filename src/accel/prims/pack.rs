//! Packing a set of primitives for [`PrimBvh`]: triangles read straight from the placed
//! meshes (transformed when needed, never stored twice), degenerate ones dropped, the BVH
//! built (in pieces for large sets, see `chunked.rs`), then every per-primitive array put
//! into the BVH's leaf order in place.

use std::time::{Duration, Instant};

use glam::{Mat3, Vec2, Vec3, Vec4};
use obvhs::{
    BvhBuildParams,
    aabb::Aabb,
    cwbvh::builder::{build_cwbvh, build_cwbvh_from_tris},
    triangle::Triangle,
};

use super::super::Placement;
use super::super::chunked::{Chunking, build_in_pieces};
use super::super::shapes::shape_from_instance;
use super::{NOT_A_SHAPE, PrimBvh, VertexAttributes};
use crate::scene::{MeshData, ShapeInstance};

/// The triangles of a list of placements, numbered across them (placements in order, each
/// mesh's triangles in index order, degenerate ones included), read straight from the
/// meshes: a vertex is transformed when it is needed, never stored twice.
struct Triangles<'a> {
    placements: &'a [Placement],
    /// First triangle number of each placement, then the total.
    first: Vec<u32>,
    /// First vertex of each placement in the set's vertex attributes.
    base: Vec<u32>,
    /// Whether each placement's transform mirrors (its winding is then swapped).
    flip: Vec<bool>,
}

impl<'a> Triangles<'a> {
    fn new(placements: &'a [Placement]) -> Self {
        let (mut first, mut base) = (vec![0u32], Vec::with_capacity(placements.len()));
        let (mut t, mut v) = (0usize, 0usize);
        for p in placements {
            base.push(v as u32);
            t += p.mesh.triangle_count();
            v += p.mesh.positions.len();
            first.push(t as u32);
        }
        assert!(t < u32::MAX as usize && v < u32::MAX as usize, "too many triangles or vertices");
        let flip = placements.iter().map(|p| p.transform.determinant() < 0.0).collect();
        Self { placements, first, base, flip }
    }

    /// Triangle `t` of placement `p`: world vertices, vertex indices into the set's
    /// attributes (counter-clockwise = front in this space) and material.
    #[inline]
    fn get_in(&self, p: usize, t: usize) -> ([Vec3; 3], [u32; 3], u32) {
        let pl = &self.placements[p];
        let m = &pl.mesh;
        let (a, mut b, mut c) = (m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]);
        // A mirroring transform reverses the winding (glTF 2.0 §3.7.4); swap to keep
        // counter-clockwise = front in this space.
        if self.flip[p] {
            std::mem::swap(&mut b, &mut c);
        }
        let w = |i: u32| pl.transform.transform_point3(m.positions[i as usize]);
        let base = self.base[p];
        ([w(a), w(b), w(c)], [a + base, b + base, c + base], m.material)
    }

    /// Triangle number `g`.
    #[inline]
    fn get(&self, g: u32) -> ([Vec3; 3], [u32; 3], u32) {
        let p = self.first.partition_point(|&f| f <= g) - 1;
        self.get_in(p, (g - self.first[p]) as usize)
    }
}

impl PrimBvh {
    /// Pack and build. Mesh placements are transformed into this set's space; degenerate
    /// (zero-area) triangles and zero-size shapes are dropped (they can never be hit and
    /// would only waste BVH nodes). Large sets are built in pieces as `chunking` says. The
    /// build time is added to `build_time`.
    pub fn build(
        placements: &[Placement],
        shape_instances: &[ShapeInstance],
        build_time: &mut Duration,
        chunking: Chunking,
    ) -> Self {
        let attrs = vertex_attributes(placements);
        let src = Triangles::new(placements);
        let total_tris = *src.first.last().unwrap_or(&0) as usize;

        // The kept triangles' vertices in this space (by item number k: the order kept),
        // their triangle numbers, and their bounds. The capacity is only touched as far as
        // it is used.
        let mut positions: Vec<[Vec3; 3]> = Vec::with_capacity(total_tris);
        let mut valid: Vec<u32> = Vec::with_capacity(total_tris);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (p, pl) in placements.iter().enumerate() {
            for t in 0..pl.mesh.triangle_count() {
                let ([p0, p1, p2], _, _) = src.get_in(p, t);
                let area2 = (p1 - p0).cross(p2 - p0).length();
                if !(area2 > 0.0) || !area2.is_finite() {
                    continue;
                }
                for p in [p0, p1, p2] {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                positions.push([p0, p1, p2]);
                valid.push(src.first[p] + t as u32);
            }
        }
        let n_tris = valid.len();

        // Shapes: bounded ones go into the BVH after the triangles, planes stay outside.
        // Their own build (height-field quadtrees) counts as BVH build time.
        let shape_start = Instant::now();
        let mut shapes = Vec::new();
        let mut bounded: Vec<(u32, Aabb)> = Vec::new();
        let mut plane_shapes = Vec::new();
        let mut shape_material = Vec::new();
        for inst in shape_instances {
            let shape = shape_from_instance(inst);
            if shape.is_degenerate() {
                continue;
            }
            let idx = shapes.len() as u32;
            match shape.bounds() {
                Some((a, b)) => {
                    lo = lo.min(a);
                    hi = hi.max(b);
                    bounded.push((idx, Aabb::new(a.into(), b.into())));
                }
                None => plane_shapes.push(idx),
            }
            shapes.push(shape);
            shape_material.push(inst.material);
        }
        *build_time += shape_start.elapsed();

        // The BVH over items k: the kept triangles, then the bounded shapes (their vertex
        // entries NaN). Its `primitive_indices` are item numbers in leaf order.
        positions.extend(bounded.iter().map(|_| [Vec3::NAN; 3]));
        let n = positions.len();
        assert!(n + plane_shapes.len() < (1 << 31), "too many primitives for one BVH");
        let params = BvhBuildParams::medium_build();
        let mut bvh = if n == 0 {
            None
        } else if chunking.splits(n) {
            let start = Instant::now();
            let positions = &positions;
            let item_box = |k: u32| match (k as usize).checked_sub(n_tris) {
                Some(j) => bounded[j].1,
                None => {
                    let [p0, p1, p2] = positions[k as usize];
                    Triangle { v0: p0.into(), v1: p1.into(), v2: p2.into() }.aabb()
                }
            };
            let bvh = build_in_pieces(n, (lo, hi), item_box, params, chunking);
            *build_time += start.elapsed();
            Some(bvh)
        } else {
            let tris: Vec<Triangle> = positions[..n_tris]
                .iter()
                .map(|&[p0, p1, p2]| Triangle { v0: p0.into(), v1: p1.into(), v2: p2.into() })
                .collect();
            Some(if bounded.is_empty() {
                build_cwbvh_from_tris(&tris, params, build_time)
            } else {
                let mut aabbs: Vec<Aabb> = tris.iter().map(|t| t.aabb()).collect();
                drop(tris);
                aabbs.extend(bounded.iter().map(|&(_, b)| b));
                build_cwbvh(&aabbs, params, build_time)
            })
        };

        // Into the BVH's order: the vertices are permuted in place; the order list becomes
        // the material list in place; then the planes.
        let mut order =
            bvh.as_mut().map(|b| std::mem::take(&mut b.primitive_indices)).unwrap_or_default();
        assert_eq!(order.len(), n, "every primitive is in one BVH leaf");
        permute_in_place(&mut positions, &mut order);
        let total = n + plane_shapes.len();
        let with_verts = !attrs.is_empty();
        let with_shapes = !shapes.is_empty();
        let mut verts = Vec::with_capacity(if with_verts { total } else { 0 });
        let mut shape_of = Vec::with_capacity(if with_shapes { total } else { 0 });
        for slot in order.iter_mut() {
            let k = *slot as usize;
            let (v, m, s) = match k.checked_sub(n_tris) {
                Some(j) => {
                    let s = bounded[j].0;
                    ([0; 3], shape_material[s as usize], s)
                }
                None => {
                    let (_, v, m) = src.get(valid[k]);
                    (v, m, NOT_A_SHAPE)
                }
            };
            if with_verts {
                verts.push(v);
            }
            if with_shapes {
                shape_of.push(s);
            }
            *slot = m;
        }
        drop(valid);
        let mut materials = order;
        let mut planes = Vec::with_capacity(plane_shapes.len());
        for idx in plane_shapes {
            planes.push((positions.len() as u32, idx));
            positions.push([Vec3::NAN; 3]);
            materials.push(shape_material[idx as usize]);
            if with_verts {
                verts.push([0; 3]);
            }
            if with_shapes {
                shape_of.push(idx);
            }
        }
        positions.shrink_to_fit();
        Self {
            bvh,
            positions,
            materials,
            verts,
            shape_of,
            mixed: !bounded.is_empty(),
            shapes,
            planes,
            triangle_count: n_tris,
            attrs,
            bounds: (lo, hi),
        }
    }
}

/// The shading attributes of `placements`, transformed into the set's space, one entry per
/// vertex of every placement (in order) for each attribute some mesh has.
fn vertex_attributes(placements: &[Placement]) -> VertexAttributes {
    let any = |f: fn(&MeshData) -> bool| placements.iter().any(|p| f(&p.mesh));
    let has_normals = any(|m| !m.normals.is_empty());
    let has_uvs = any(|m| !m.uvs.is_empty());
    let has_tangents = any(|m| !m.tangents.is_empty());
    let has_uv1 = any(|m| !m.uvs1.is_empty());
    let has_colors = any(|m| !m.colors.is_empty());
    if !(has_normals || has_uvs || has_tangents || has_uv1 || has_colors) {
        return VertexAttributes::default();
    }
    let total: usize = placements.iter().map(|p| p.mesh.positions.len()).sum();
    let cap = |has: bool| if has { total } else { 0 };
    let mut a = VertexAttributes {
        normals: Vec::with_capacity(cap(has_normals)),
        uvs: Vec::with_capacity(cap(has_uvs)),
        tangents: Vec::with_capacity(cap(has_tangents)),
        uvs1: Vec::with_capacity(cap(has_uv1)),
        colors: Vec::with_capacity(cap(has_colors)),
    };
    for pl in placements {
        let m = &pl.mesh;
        let xf = pl.transform;
        let normal_xf = Mat3::from_mat4(xf).inverse().transpose();
        let flip = xf.determinant() < 0.0;
        for i in 0..m.positions.len() {
            if has_normals {
                let n = m.normals.get(i).copied().unwrap_or(Vec3::ZERO);
                a.normals.push((normal_xf * n).normalize_or_zero());
            }
            if has_uvs {
                a.uvs.push(m.uvs.get(i).copied().unwrap_or(Vec2::ZERO));
            }
            if has_tangents {
                let t = m.tangents.get(i).copied().unwrap_or(Vec4::ZERO);
                let tw = xf.transform_vector3(t.truncate()).normalize_or_zero();
                a.tangents.push(tw.extend(if flip { -t.w } else { t.w }));
            }
            if has_uv1 {
                a.uvs1.push(m.uvs1.get(i).copied().unwrap_or(Vec2::ZERO));
            }
            if has_colors {
                a.colors.push(m.colors.get(i).copied().unwrap_or(Vec4::ONE));
            }
        }
    }
    a
}

/// Reorders `a` so that `a[i]` becomes the old `a[perm[i]]`, in place (following the
/// permutation's cycles, each element moved once); `perm` is a permutation of `0..a.len()`
/// with entries below 2³¹ and is left as it was.
fn permute_in_place<T: Copy>(a: &mut [T], perm: &mut [u32]) {
    const DONE: u32 = 1 << 31;
    debug_assert_eq!(a.len(), perm.len());
    for i in 0..a.len() {
        if perm[i] & DONE != 0 {
            continue;
        }
        let first = a[i];
        let mut j = i;
        loop {
            let k = perm[j] as usize;
            perm[j] |= DONE;
            if k == i {
                a[j] = first;
                break;
            }
            a[j] = a[k];
            j = k;
        }
    }
    for p in perm.iter_mut() {
        *p &= !DONE;
    }
}

#[cfg(test)]
mod tests {
    use super::permute_in_place;
    use crate::testing::Pcg32;

    #[test]
    fn permutes_in_place() {
        let mut rng = Pcg32::new(12345, 0);
        for n in [0usize, 1, 2, 7, 1000] {
            // A random permutation (Fisher–Yates; the modulo's bias is irrelevant here).
            let mut perm: Vec<u32> = (0..n as u32).collect();
            for i in (1..n).rev() {
                perm.swap(i, rng.next_u32() as usize % (i + 1));
            }
            let src: Vec<u64> = (0..n as u64).map(|i| i * 10 + 3).collect();
            let mut a = src.clone();
            let before = perm.clone();
            permute_in_place(&mut a, &mut perm);
            assert_eq!(perm, before, "the permutation is left as it was");
            for i in 0..n {
                assert_eq!(a[i], src[perm[i] as usize], "a[{i}]");
            }
        }
    }
}
