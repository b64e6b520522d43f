//! Building the scene's geometry: [`SceneGeometry::build_chunked`] and its shorthands
//! decide which placements share a stored prototype (the instancing rule), build the world
//! set, the prototypes and the top-level BVH over the instances' world boxes.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::Duration;

use glam::Vec3;
use obvhs::{BvhBuildParams, cwbvh::builder::build_cwbvh};

use super::prims::{self, PrimBvh};
use super::{Chunking, Instance, Instancing, Placement, SceneGeometry};
use crate::scene::{MeshData, ShapeInstance};

impl SceneGeometry {
    /// Pack and build triangles only (see [`SceneGeometry::build_with`]).
    pub fn build(placements: &[Placement]) -> Self {
        Self::build_with(placements, &[], Instancing::On)
    }

    /// Pack and build triangles and analytic shapes, instancing by the default rule.
    pub fn build_scene(placements: &[Placement], shape_instances: &[ShapeInstance]) -> Self {
        Self::build_with(placements, shape_instances, Instancing::On)
    }

    /// Pack and build triangles and analytic shapes. Placements sharing one mesh (the same
    /// `Arc`) become instances of one stored copy when `instancing` says so; the others are
    /// flattened into world space. Degenerate (zero-area) triangles, zero-size shapes and
    /// instances with singular transforms are dropped: they can never be hit.
    pub fn build_with(
        placements: &[Placement],
        shape_instances: &[ShapeInstance],
        instancing: Instancing,
    ) -> Self {
        Self::build_chunked(placements, shape_instances, instancing, Chunking::DEFAULT)
    }

    /// [`Self::build_with`], with large BVHs built in pieces as `chunking` says (the
    /// default keeps sets up to 131 072 primitives in one piece; see [`Chunking`]).
    pub fn build_chunked(
        placements: &[Placement],
        shape_instances: &[ShapeInstance],
        instancing: Instancing,
        chunking: Chunking,
    ) -> Self {
        let mut uses: HashMap<*const MeshData, usize> = HashMap::new();
        for p in placements {
            *uses.entry(Arc::as_ptr(&p.mesh)).or_default() += 1;
        }
        let instanced = |m: &Arc<MeshData>| {
            instancing == Instancing::On && uses.get(&Arc::as_ptr(m)).is_some_and(|&n| n >= 2)
        };
        let (shared, flat): (Vec<&Placement>, Vec<&Placement>) =
            placements.iter().partition(|p| instanced(&p.mesh));
        let flat: Vec<Placement> = flat.into_iter().cloned().collect();

        let mut build_time = Duration::ZERO;
        let world = PrimBvh::build(&flat, shape_instances, &mut build_time, chunking);
        let (mut lo, mut hi) = world.bounds;

        // Prototypes, one per shared mesh, in first-use order.
        let mut prototype_of: HashMap<*const MeshData, u32> = HashMap::new();
        let mut prototypes = Vec::new();
        let mut instances = Vec::new();
        for p in shared {
            let key = Arc::as_ptr(&p.mesh);
            let id = *prototype_of.entry(key).or_insert_with(|| {
                prototypes.push(prims::build_prototype(&p.mesh, &mut build_time, chunking));
                (prototypes.len() - 1) as u32
            });
            let proto = &prototypes[id as usize];
            if proto.triangle_count == 0 {
                continue;
            }
            if let Some(inst) = Instance::new(id, p.transform) {
                instances.push(inst);
            }
        }

        // World boxes of the instances: exact (every vertex transformed) while that stays
        // cheap, so camera framing and fitted fog see the same bounds as a flattened scene;
        // the transformed prototype box beyond that.
        let start = std::time::Instant::now();
        let vertex_work: usize =
            instances.iter().map(|i| 3 * prototypes[i.prototype as usize].triangle_count).sum();
        let exact = vertex_work <= 20_000_000;
        let boxes: Vec<obvhs::aabb::Aabb> = instances
            .iter()
            .map(|inst| {
                let xf = inst.to_world.xf;
                let (mut a, mut b) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
                let mut add = |p: Vec3| {
                    let w = Vec3::from(xf.transform_point3a(p.into()));
                    a = a.min(w);
                    b = b.max(w);
                };
                if exact {
                    let proto = &prototypes[inst.prototype as usize];
                    for i in 0..proto.triangle_count as u32 {
                        proto.triangle(i).into_iter().for_each(&mut add);
                    }
                } else {
                    let (l, h) = prototypes[inst.prototype as usize].bounds;
                    crate::geometry::box_corners(l, h).into_iter().for_each(&mut add);
                }
                lo = lo.min(a);
                hi = hi.max(b);
                prims::aabb_of((a, b))
            })
            .collect();
        build_time += start.elapsed();
        let (tlas, instances) = if instances.is_empty() {
            (None, instances)
        } else {
            let tlas = build_cwbvh(&boxes, BvhBuildParams::medium_build(), &mut build_time);
            let ordered = tlas.primitive_indices.iter().map(|&i| instances[i as usize]).collect();
            (Some(tlas), ordered)
        };
        let instanced_triangles = instances
            .iter()
            .map(|i: &Instance| prototypes[i.prototype as usize].triangle_count)
            .sum();
        Self {
            world,
            prototypes,
            instances,
            tlas,
            instanced_triangles,
            bounds: (lo, hi),
            build_time,
        }
    }
}
