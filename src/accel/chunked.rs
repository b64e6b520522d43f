//! One CWBVH over many primitives, built in spatially coherent pieces so that the builder's
//! temporary memory stays bounded.
//!
//! obvhs's PLOC builder and its BVH2 → CWBVH conversion hold about 260 B of temporaries per
//! primitive (two PLOC node buffers and the Morton codes, the BVH2's 2N − 1 nodes of 48 B,
//! then seven conversion decisions of 8 B per BVH2 node), which at a million triangles is
//! more than the packed result. Above [`Chunking::split_above`] primitives the set is sorted
//! along a Morton curve of the box centres and cut at the curve's octree boundaries (the
//! highest differing code bit, as in an LBVH) until no piece has more than
//! max([`Chunking::piece_min`], N / [`Chunking::pieces`]) primitives. Each piece is built by
//! obvhs on its own (same parameters); a small CWBVH over the pieces' boxes, one primitive
//! per leaf, is built the same way, and its leaf slots become inner-node slots pointing at
//! the pieces' roots ([`stitch`]). The result is an ordinary [`CwBvh`] whose
//! `primitive_indices` are the caller's item numbers.
//!
//! Sets up to `split_above` primitives are built in one piece by obvhs's `build_cwbvh`.
//! The Morton codes use one scale for all axes, so a flat set (a terrain) is cut across
//! its extent, not into thin slabs. Building in pieces changes the tree's quality only a
//! little, for better or worse with the scene (fewer node visits on a terrain, more on
//! clustered triangles): `piece_quality_report` measures it, and `benches/README.md` has
//! the recorded numbers.

use std::collections::VecDeque;
use std::ops::Range;

use obvhs::{
    BvhBuildParams,
    aabb::Aabb,
    bvh2::{Bvh2, reinsertion::ReinsertionOptimizer},
    cwbvh::{CwBvh, builder::build_cwbvh, bvh2_to_cwbvh::bvh2_to_cwbvh, node::CwBvhNode},
    ploc::PlocBuilder,
};
use rayon::prelude::*;

/// When and how finely a primitive set's BVH is built in pieces (see [`SceneGeometry`]'s
/// module docs): a memory / build-quality trade.
///
/// [`SceneGeometry`]: super::SceneGeometry
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chunking {
    /// Sets with more primitives than this are built in pieces; smaller ones in one.
    pub split_above: usize,
    /// No piece is cut below this size...
    pub piece_min: usize,
    /// ...nor a set into many more pieces than this.
    pub pieces: usize,
}

impl Chunking {
    /// The renderer's setting: one piece up to 2¹⁷ primitives (131 072); above, pieces of at
    /// most max(2¹⁴, N/64) primitives, whose build temporaries are ~4 MB each at 2¹⁴.
    pub const DEFAULT: Self = Self { split_above: 1 << 17, piece_min: 1 << 14, pieces: 64 };

    /// Every set in one piece (obvhs's own build; its temporaries are ~260 B per primitive).
    pub const ONE_PIECE: Self = Self { split_above: usize::MAX, piece_min: 1, pieces: 1 };

    /// True when `n` primitives are built in pieces.
    pub fn splits(&self, n: usize) -> bool {
        n > self.split_above
    }

    fn piece_max(&self, n: usize) -> usize {
        self.piece_min.max(n.div_ceil(self.pieces.max(1))).max(1)
    }
}

impl Default for Chunking {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Builds a CWBVH over items `0..n`, whose boxes `aabb` gives, in pieces (see the module
/// docs); `bounds` contains every box. The result's `primitive_indices` are item numbers.
pub(crate) fn build_in_pieces(
    n: usize,
    bounds: (glam::Vec3, glam::Vec3),
    aabb: impl Fn(u32) -> Aabb + Sync,
    params: BvhBuildParams,
    chunking: Chunking,
) -> CwBvh {
    assert!(n < u32::MAX as usize, "too many primitives for one BVH");
    // Morton keys of the box centres (10 bits per axis, over `bounds`) above the item.
    let lo = glam::Vec3A::from(bounds.0);
    let extent = glam::Vec3A::from(bounds.1) - lo;
    // One scale for all axes (a cube around the bounds): per-axis scaling would stretch a
    // flat set's thin axis over the full code range and cut it into thin slabs.
    let scale = 1023.0 / extent.max_element().max(f32::MIN_POSITIVE);
    let mut keys: Vec<u64> = (0..n as u32)
        .into_par_iter()
        .map(|k| {
            let q = ((aabb(k).center() - lo) * scale)
                .clamp(glam::Vec3A::ZERO, glam::Vec3A::splat(1023.0));
            let code = spread(q.x as u32) | spread(q.y as u32) << 1 | spread(q.z as u32) << 2;
            (code as u64) << 32 | k as u64
        })
        .collect();
    keys.par_sort_unstable();

    let piece_max = chunking.piece_max(n);
    let ranges = cut(&keys, piece_max);
    // One piece after the other, through one builder (its buffers reused): building
    // several at once would multiply the temporaries, for little gain (obvhs parallelises
    // inside a piece).
    let mut builder = PieceBuilder::new(piece_max);
    let pieces: Vec<CwBvh> =
        ranges.into_iter().map(|r| builder.build(&keys[r], &aabb, params)).collect();
    drop(builder);
    let boxes: Vec<Aabb> = pieces.iter().map(|p| p.total_aabb).collect();
    drop(keys);
    let top = build_cwbvh(
        &boxes,
        BvhBuildParams { max_prims_per_leaf: 1, ..params },
        &mut Default::default(),
    );
    stitch(&top, pieces)
}

/// obvhs's `build_cwbvh`, step by step, with the builder's buffers (PLOC node and Morton
/// buffers, the BVH2, the reinsertion lists, the boxes) kept from piece to piece: fresh ones
/// per piece would leave the allocator a new set of holes each time.
struct PieceBuilder {
    ploc: PlocBuilder,
    bvh2: Bvh2,
    reinsertion: ReinsertionOptimizer,
    aabbs: Vec<Aabb>,
}

impl PieceBuilder {
    fn new(capacity: usize) -> Self {
        Self {
            ploc: PlocBuilder::with_capacity(capacity),
            bvh2: Bvh2::default(),
            reinsertion: ReinsertionOptimizer::default(),
            aabbs: Vec::with_capacity(capacity),
        }
    }

    /// The CWBVH of the items in `keys` (their numbers in the low 32 bits); its
    /// `primitive_indices` are item numbers.
    fn build(
        &mut self,
        keys: &[u64],
        aabb: &(impl Fn(u32) -> Aabb + Sync),
        params: BvhBuildParams,
    ) -> CwBvh {
        self.aabbs.clear();
        self.aabbs.par_extend(keys.par_iter().map(|&k| aabb(k as u32)));
        let mut indices = std::mem::take(&mut self.bvh2.primitive_indices);
        indices.clear();
        indices.extend(0..keys.len() as u32);
        self.ploc.build_with_bvh(
            &mut self.bvh2,
            params.ploc_search_distance,
            &self.aabbs,
            indices,
            params.sort_precision,
            params.search_depth_threshold,
        );
        self.reinsertion.run(&mut self.bvh2, params.reinsertion_batch_ratio, None);
        let mut piece =
            bvh2_to_cwbvh(&self.bvh2, params.max_prims_per_leaf.clamp(1, 3), true, false);
        piece.nodes.shrink_to_fit();
        for p in &mut piece.primitive_indices {
            *p = keys[*p as usize] as u32;
        }
        piece.primitive_indices.shrink_to_fit();
        piece
    }
}

/// Spreads the low 10 bits of `v` to every third bit (Morton interleaving).
fn spread(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    x = (x | x << 2) & 0x0924_9249;
    x
}

/// Cuts sorted `keys` into ranges of at most `max` items, left to right, each cut at the
/// highest Morton bit that differs within the range (the middle when all codes agree).
fn cut(keys: &[u64], max: usize) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut stack = vec![0..keys.len()];
    while let Some(r) = stack.pop() {
        if r.len() <= max {
            if !r.is_empty() {
                out.push(r);
            }
            continue;
        }
        let (a, b) = (keys[r.start] >> 32, keys[r.end - 1] >> 32);
        let mid = if a == b {
            r.start + r.len() / 2
        } else {
            let bit = 1u64 << (63 - (a ^ b).leading_zeros());
            r.start + keys[r.clone()].partition_point(|&k| (k >> 32) & bit == 0)
        };
        stack.push(mid..r.end);
        stack.push(r.start..mid);
    }
    out
}

/// One CWBVH from a top level over the pieces (one piece per leaf, its `primitive_indices`
/// piece numbers) and the pieces: the top level's nodes come first, breadth first, with
/// every leaf slot turned into an inner slot whose node is the piece's root; then each
/// piece's other nodes, its child and primitive offsets moved by where it landed.
///
/// A CWBVH node's inner children sit at `child_base_idx` onwards in slot order (the
/// traversal counts the inner slots below a slot, `imask`), and an inner slot's meta byte is
/// `0b001_00000 | (24 + slot)`; the quantised child boxes stay valid because each piece's
/// root box is the box the top level was built over.
pub(crate) fn stitch(top: &CwBvh, pieces: Vec<CwBvh>) -> CwBvh {
    enum Child {
        Top(usize),
        Piece(usize),
    }
    let body: usize = pieces.iter().map(|p| p.nodes.len().saturating_sub(1)).sum();
    let prims: usize = pieces.iter().map(|p| p.primitive_indices.len()).sum();
    let mut nodes: Vec<CwBvhNode> = Vec::with_capacity(top.nodes.len() + pieces.len() + body);
    nodes.push(CwBvhNode::default());
    let mut root_at = vec![usize::MAX; pieces.len()];
    let mut queue = VecDeque::from([(0usize, 0usize)]);
    while let Some((t, at)) = queue.pop_front() {
        let src = top.nodes[t];
        let mut children = Vec::with_capacity(8);
        let mut inner = 0;
        for slot in 0..8 {
            let meta = src.child_meta[slot];
            if meta == 0 {
                continue;
            }
            if src.imask & (1 << slot) != 0 {
                children.push((slot, Child::Top(src.child_base_idx as usize + inner)));
                inner += 1;
            } else {
                let prim = src.primitive_base_idx as usize + (meta & 0b1_1111) as usize;
                children.push((slot, Child::Piece(top.primitive_indices[prim] as usize)));
            }
        }
        let base = nodes.len();
        let mut node = src;
        node.imask = 0;
        node.primitive_base_idx = 0;
        node.child_base_idx = base as u32;
        for (rank, (slot, child)) in children.into_iter().enumerate() {
            node.imask |= 1 << slot;
            node.child_meta[slot] = 0b0010_0000 | (24 + slot as u8);
            match child {
                Child::Top(i) => queue.push_back((i, base + rank)),
                Child::Piece(p) => root_at[p] = base + rank,
            }
            nodes.push(CwBvhNode::default());
        }
        nodes[at] = node;
    }
    let mut primitive_indices = Vec::with_capacity(prims);
    for (p, piece) in pieces.into_iter().enumerate() {
        let (node_base, prim_base) = (nodes.len() as u32, primitive_indices.len() as u32);
        let moved = |mut n: CwBvhNode| {
            // Node j ≥ 1 of the piece lands at node_base + j − 1.
            n.child_base_idx = (node_base + n.child_base_idx).saturating_sub(1);
            n.primitive_base_idx += prim_base;
            n
        };
        assert!(root_at[p] != usize::MAX, "piece {p} is not a leaf of the top level");
        nodes[root_at[p]] = moved(piece.nodes[0]);
        nodes.extend(piece.nodes[1..].iter().map(|&n| moved(n)));
        primitive_indices.extend_from_slice(&piece.primitive_indices);
    }
    CwBvh {
        nodes,
        primitive_indices,
        total_aabb: top.total_aabb,
        exact_node_aabbs: None,
        uses_spatial_splits: false,
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{Mat4, Vec3, Vec3A};
    use obvhs::{ray::Ray as BvhRay, triangle::Triangle};

    use super::*;
    use crate::accel::{Instancing, Placement, SceneGeometry};
    use crate::geometry::Ray;
    use crate::scene::{MeshData, ShapeInstance, ShapeKind};
    use crate::testing::xorshift as rng;

    #[test]
    fn cuts_are_bounded_ordered_and_cover_everything() {
        let mut r = rng(7);
        let mut keys: Vec<u64> =
            (0..5000u64).map(|k| ((r() * 1e9) as u64 & 0x3fff_ffff) << 32 | k).collect();
        // A run of equal codes (one spot) longer than a piece.
        keys.extend((5000..5300u64).map(|k| 12345u64 << 32 | k));
        keys.sort_unstable();
        let ranges = cut(&keys, 100);
        assert_eq!(ranges.first().map(|r| r.start), Some(0));
        assert_eq!(ranges.last().map(|r| r.end), Some(keys.len()));
        for w in ranges.windows(2) {
            assert_eq!(w[0].end, w[1].start, "contiguous, in order");
        }
        assert!(ranges.iter().all(|r| !r.is_empty() && r.len() <= 100), "sizes");
    }

    #[test]
    fn morton_spread_interleaves() {
        assert_eq!(spread(0b1), 0b1);
        assert_eq!(spread(0b11), 0b1001);
        assert_eq!(spread(0x3ff), 0x0924_9249);
        assert_eq!(spread(0x400), 0, "only 10 bits");
    }

    /// Random triangles of varied sizes, some degenerate, with normals and UVs on half of
    /// them (so the packed set has vertex attributes).
    fn soup(n: usize, seed: u64, attributes: bool) -> MeshData {
        let mut r = rng(seed);
        let mut m = MeshData { name: "soup".into(), ..Default::default() };
        for i in 0..n {
            let c = Vec3::new(r() * 20.0 - 10.0, r() * 4.0, r() * 20.0 - 10.0);
            let s = 0.05 + r() * r() * 2.0;
            let mut v = |k: f32| c + Vec3::new(r() - 0.5, r() - 0.5 + k, r() - 0.5) * s;
            let (a, b) = (v(0.0), v(0.1));
            let c2 = if i % 97 == 0 { a } else { v(-0.1) };
            let base = m.positions.len() as u32;
            m.positions.extend([a, b, c2]);
            m.indices.extend([base, base + 1, base + 2]);
        }
        if attributes {
            m.normals = m.positions.iter().map(|p| p.normalize_or(Vec3::Y)).collect();
            m.uvs = m.positions.iter().map(|p| glam::Vec2::new(p.x, p.z)).collect();
        }
        m
    }

    fn shapes() -> Vec<ShapeInstance> {
        let shape = |kind, at: Vec3| ShapeInstance {
            kind,
            transform: Mat4::from_translation(at),
            material: 1,
            uv_scale: 1.0,
            name: "s".into(),
        };
        vec![
            shape(ShapeKind::Sphere { radius_m: 1.5 }, Vec3::new(3.0, 2.0, -2.0)),
            shape(ShapeKind::Box { size_m: Vec3::new(2.0, 1.0, 3.0) }, Vec3::new(-4.0, 1.0, 5.0)),
            shape(ShapeKind::Disc { radius_m: 2.0 }, Vec3::new(0.0, 3.5, 0.0)),
            shape(ShapeKind::Plane, Vec3::new(0.0, -0.5, 0.0)),
        ]
    }

    /// Built in many small pieces, a scene answers every ray exactly as built in one piece:
    /// same closest distance, primitive data and surface, same occlusion. Covers triangles
    /// with and without attributes, bounded shapes in the BVH, a plane outside it, and an
    /// instanced prototype (built in pieces too).
    #[test]
    fn pieces_answer_rays_like_one_piece() {
        let tiny = Chunking { split_above: 64, piece_min: 37, pieces: 1000 };
        let flat = Arc::new(soup(3000, 1, false));
        let shaded = Arc::new(soup(1500, 2, true));
        let shared = Arc::new(soup(800, 3, true));
        let placements = vec![
            Placement { mesh: flat, transform: Mat4::IDENTITY },
            Placement {
                mesh: shaded,
                transform: Mat4::from_scale_rotation_translation(
                    Vec3::new(-1.0, 1.0, 1.0),
                    glam::Quat::from_rotation_y(0.3),
                    Vec3::new(1.0, 0.0, 2.0),
                ),
            },
            Placement { mesh: shared.clone(), transform: Mat4::from_translation(Vec3::X * 25.0) },
            Placement { mesh: shared, transform: Mat4::from_translation(Vec3::Z * 25.0) },
        ];
        let shapes = shapes();
        let one =
            SceneGeometry::build_chunked(&placements, &shapes, Instancing::On, Chunking::ONE_PIECE);
        let many = SceneGeometry::build_chunked(&placements, &shapes, Instancing::On, tiny);
        assert_eq!(one.triangle_count(), many.triangle_count());
        assert_eq!(one.prim_count(), many.prim_count());
        assert_eq!(one.bounds, many.bounds);
        let mut r = rng(99);
        let (mut hits, mut shape_hits) = (0, 0);
        for _ in 0..20_000 {
            let o = Vec3::new(r() * 50.0 - 15.0, r() * 10.0 - 1.0, r() * 50.0 - 15.0);
            let d = Vec3::new(r() - 0.5, r() - 0.5, r() - 0.5).normalize_or(Vec3::Y);
            let ray = Ray { o, d, t_max: 5.0 + r() * 60.0 };
            let (a, b) = (one.intersect(&ray), many.intersect(&ray));
            assert_eq!(a.is_some(), b.is_some(), "hit or miss agree for {ray:?}");
            assert_eq!(one.unoccluded(&ray), many.unoccluded(&ray), "occlusion for {ray:?}");
            let (Some(a), Some(b)) = (a, b) else { continue };
            hits += 1;
            assert_eq!(a.t, b.t, "closest distance for {ray:?}");
            assert_eq!(a.inst, b.inst, "instance for {ray:?}");
            let (sa, sb) = (one.surface(&a), many.surface(&b));
            assert_eq!(sa.p, sb.p, "hit point");
            assert_eq!((sa.ng, sa.ns, sa.uv, sa.material), (sb.ng, sb.ns, sb.uv, sb.material));
            if sa.material == 1 {
                shape_hits += 1;
            }
        }
        assert!(hits > 5000 && shape_hits > 100, "{hits} hits, {shape_hits} on shapes");
    }

    /// Node visits and leaf tests per closest-hit ray through the obvhs traversal.
    fn traversal_cost(bvh: &CwBvh, tris: &[Triangle], rays: &[BvhRay]) -> (f64, f64) {
        use glam::UVec2;
        let (mut nodes, mut leaves) = (0u64, 0u64);
        for r in rays {
            let mut ray = *r;
            let mut state = bvh.new_traversal(ray.direction);
            let mut node;
            obvhs::traverse!(
                bvh,
                node,
                state,
                {
                    nodes += 1;
                    node.intersect_ray(&ray, state.oct_inv4)
                },
                {
                    leaves += 1;
                    let id = bvh.primitive_indices[state.primitive_id as usize];
                    let t = tris[id as usize].intersect(&ray);
                    if t < ray.tmax {
                        ray.tmax = t;
                    }
                }
            );
        }
        (nodes as f64 / rays.len() as f64, leaves as f64 / rays.len() as f64)
    }

    /// How the piece size changes the BVH: node visits and leaf tests per closest-hit ray
    /// for 100 k incoherent rays, one piece against several piece sizes, on a 1 M-triangle
    /// terrain (as in `benches/bvh.rs`) and, with `CLUSTERS=1`, on 1 M small triangles in
    /// 300 clusters over a two-triangle ground. Run with
    /// `cargo test --release --lib piece_quality_report -- --ignored --nocapture`
    /// (recorded numbers in `benches/README.md` and `docs/performance.md`).
    #[test]
    #[ignore]
    fn piece_quality_report() {
        let mut tris = Vec::new();
        if std::env::var_os("CLUSTERS").is_some() {
            let mut r = rng(0x9E37_79B9_7F4A_7C15);
            let centres: Vec<(Vec3A, f32)> = (0..300)
                .map(|_| {
                    let c = Vec3A::new(r() * 100.0 - 50.0, r() * 8.0, r() * 100.0 - 50.0);
                    (c, 0.2 + 4.0 * r() * r())
                })
                .collect();
            for i in 0..1_000_000usize {
                let (c, rad) = centres[(i * 7919) % 300];
                let p = c + Vec3A::new(r() - 0.5, r() - 0.5, r() - 0.5) * 2.0 * rad;
                let e = 0.05 * rad;
                let (v1, v2) = (Vec3A::new(e, 0.0, r() * e), Vec3A::new(0.0, e, e * r()));
                tris.push(Triangle { v0: p, v1: p + v1, v2: p + v2 });
            }
            let g = |x: f32, z: f32| Vec3A::new(x, -0.01, z);
            tris.push(Triangle { v0: g(-50.0, -50.0), v1: g(50.0, 50.0), v2: g(50.0, -50.0) });
            tris.push(Triangle { v0: g(-50.0, -50.0), v1: g(-50.0, 50.0), v2: g(50.0, 50.0) });
        } else {
            let n = 707u32;
            let p = |i: u32, j: u32| {
                let (x, z) =
                    (i as f32 / n as f32 * 100.0 - 50.0, j as f32 / n as f32 * 100.0 - 50.0);
                let y = 3.0 * (x * 0.11).sin() * (z * 0.07).cos() + 0.5 * (x * 0.9 + z * 1.3).sin();
                Vec3A::new(x, y, z)
            };
            for j in 0..n {
                for i in 0..n {
                    tris.push(Triangle { v0: p(i, j), v1: p(i + 1, j + 1), v2: p(i + 1, j) });
                    tris.push(Triangle { v0: p(i, j), v1: p(i, j + 1), v2: p(i + 1, j + 1) });
                }
            }
        }
        let mut r = rng(0x1234_5678_9abc_def0);
        let rays: Vec<BvhRay> = (0..100_000)
            .map(|_| {
                let o = Vec3::new(r() * 100.0 - 50.0, 5.0 + r() * 10.0, r() * 100.0 - 50.0);
                let d = Vec3::new(r() - 0.5, -r(), r() - 0.5).normalize_or(-Vec3::Y);
                BvhRay::new_inf(o.into(), d.into())
            })
            .collect();
        let params = BvhBuildParams::medium_build();
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for t in &tris {
            for v in [t.v0, t.v1, t.v2] {
                lo = lo.min(v.into());
                hi = hi.max(v.into());
            }
        }
        let t0 = std::time::Instant::now();
        let one = build_cwbvh(&tris, params, &mut Default::default());
        let dt = t0.elapsed().as_secs_f64();
        let (nv, lt) = traversal_cost(&one, &tris, &rays);
        println!(
            "one piece: {} nodes, {nv:.2} node visits, {lt:.2} leaf tests ({dt:.2} s)",
            one.nodes.len()
        );
        for (piece_min, pieces) in [(1 << 16, 16), (1 << 14, 64), (1 << 12, 256)] {
            let c = Chunking { split_above: 0, piece_min, pieces };
            let t0 = std::time::Instant::now();
            let b = build_in_pieces(tris.len(), (lo, hi), |k| tris[k as usize].aabb(), params, c);
            let dt = t0.elapsed().as_secs_f64();
            let (nv, lt) = traversal_cost(&b, &tris, &rays);
            println!(
                "pieces of {piece_min}: {} nodes, {nv:.2} node visits, {lt:.2} leaf tests ({dt:.2} s)",
                b.nodes.len()
            );
        }
    }
}
