//! One BVH over one set of primitives, all in one space: the scene's flattened world-space
//! primitives (triangles of meshes placed once, analytic shapes, planes outside the BVH),
//! or one instanced mesh's local-space triangles (the bottom level of a two-level BVH).
//!
//! The primitives are packed in the BVH's leaf order after the build, so per-ray code
//! touches only flat arrays (no indirection through `primitive_indices` at hit time).

use std::sync::Arc;
use std::time::Duration;

use glam::{Mat3, Vec2, Vec3, Vec3A, Vec4};
use obvhs::{
    BvhBuildParams,
    aabb::Aabb,
    cwbvh::{
        CwBvh,
        builder::{build_cwbvh, build_cwbvh_from_tris},
    },
    ray::{Ray as BvhRay, RayHit},
    triangle::Triangle,
};

use super::{Placement, SHAPE_TAG, SurfaceGeometry, TriangleRecord, shape_from_instance};
use crate::geometry::{Shape, ShearedRay, barycentric_point_error};
use crate::scene::ShapeInstance;

/// Per-vertex shading attributes of the packed meshes (indexed by [`TriangleRecord::v`]).
#[derive(Debug, Default)]
pub(crate) struct VertexAttributes {
    pub normals: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    pub tangents: Vec<Vec4>,
    /// UV set 1 per vertex; empty when no mesh has one (saves the memory).
    pub uvs1: Vec<Vec2>,
    /// Vertex colours; empty when no mesh has any.
    pub colors: Vec<Vec4>,
}

/// The closest hit inside one [`PrimBvh`]: (t, primitive, barycentrics or local point).
pub(crate) type LocalHit = (f32, u32, [f32; 3]);

/// How a [`PrimBvh`]'s space maps to world space, for [`PrimBvh::surface_at`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct ToWorld {
    /// Local → world for points.
    pub xf: glam::Affine3A,
    /// Inverse transpose of the linear part (normals).
    pub normal: Mat3,
    /// True when the transform mirrors (negative determinant).
    pub flip: bool,
}

/// Primitives of one space in one CWBVH.
#[derive(Debug, Default)]
pub(crate) struct PrimBvh {
    bvh: Option<CwBvh>,
    /// Triangle vertices, BVH order (unused entries for shape leaves and planes).
    positions: Vec<[Vec3; 3]>,
    /// Primitive records: BVH leaves in BVH order, then the planes.
    pub(crate) records: Vec<TriangleRecord>,
    /// Analytic shapes.
    pub(crate) shapes: Vec<Shape>,
    /// (primitive index, shape index) of each infinite plane.
    pub(crate) planes: Vec<(u32, u32)>,
    /// True when the BVH holds shapes as well as triangles (the leaf test then checks the
    /// primitive's kind; triangle-only sets skip that load).
    mixed: bool,
    pub(crate) triangle_count: usize,
    attrs: VertexAttributes,
    /// Bounds (min, max) of the bounded primitives; none: (∞, −∞).
    pub(crate) bounds: (Vec3, Vec3),
}

impl PrimBvh {
    /// Pack and build. Mesh placements are transformed into this set's space; degenerate
    /// (zero-area) triangles and zero-size shapes are dropped (they can never be hit and
    /// would only waste BVH nodes). The build time is added to `build_time`.
    pub fn build(
        placements: &[Placement],
        shape_instances: &[ShapeInstance],
        build_time: &mut Duration,
    ) -> Self {
        let total_vertices: usize = placements.iter().map(|p| p.mesh.positions.len()).sum();
        let total_tris: usize = placements.iter().map(|p| p.mesh.triangle_count()).sum();
        let any_uv1 = placements.iter().any(|p| !p.mesh.uvs1.is_empty());
        let any_color = placements.iter().any(|p| !p.mesh.colors.is_empty());
        let mut attrs = VertexAttributes {
            normals: Vec::with_capacity(total_vertices),
            uvs: Vec::with_capacity(total_vertices),
            tangents: Vec::with_capacity(total_vertices),
            uvs1: Vec::with_capacity(if any_uv1 { total_vertices } else { 0 }),
            colors: Vec::with_capacity(if any_color { total_vertices } else { 0 }),
        };
        let mut world_pos = Vec::with_capacity(total_vertices);
        let mut records = Vec::with_capacity(total_tris);
        let mut tris = Vec::with_capacity(total_tris);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));

        for pl in placements {
            let m = &pl.mesh;
            let base = world_pos.len() as u32;
            let xf = pl.transform;
            let normal_xf = Mat3::from_mat4(xf).inverse().transpose();
            let flip = xf.determinant() < 0.0;
            for (i, &p) in m.positions.iter().enumerate() {
                world_pos.push(xf.transform_point3(p));
                let n = m.normals.get(i).copied().unwrap_or(Vec3::ZERO);
                attrs.normals.push((normal_xf * n).normalize_or_zero());
                attrs.uvs.push(m.uvs.get(i).copied().unwrap_or(Vec2::ZERO));
                let t = m.tangents.get(i).copied().unwrap_or(Vec4::ZERO);
                let tw = xf.transform_vector3(t.truncate()).normalize_or_zero();
                attrs.tangents.push(tw.extend(if flip { -t.w } else { t.w }));
                if any_uv1 {
                    attrs.uvs1.push(m.uvs1.get(i).copied().unwrap_or(Vec2::ZERO));
                }
                if any_color {
                    attrs.colors.push(m.colors.get(i).copied().unwrap_or(Vec4::ONE));
                }
            }
            for tri in m.indices.chunks_exact(3) {
                let (a, mut b, mut c) = (tri[0] + base, tri[1] + base, tri[2] + base);
                // A mirroring transform reverses the winding (glTF 2.0 §3.7.4); swap to keep
                // counter-clockwise = front in this space.
                if flip {
                    std::mem::swap(&mut b, &mut c);
                }
                let (p0, p1, p2) =
                    (world_pos[a as usize], world_pos[b as usize], world_pos[c as usize]);
                let area2 = (p1 - p0).cross(p2 - p0).length();
                if !(area2 > 0.0) || !area2.is_finite() {
                    continue;
                }
                for p in [p0, p1, p2] {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                records.push(TriangleRecord { v: [a, b, c], material: m.material });
                tris.push(Triangle { v0: p0.into(), v1: p1.into(), v2: p2.into() });
            }
        }

        // Shapes: bounded ones go into the BVH after the triangles, planes stay outside.
        // Their own build (height-field quadtrees) counts as BVH build time.
        let shape_start = std::time::Instant::now();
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
        let triangle_count = tris.len();
        let shape_record =
            |i: u32| TriangleRecord { v: [SHAPE_TAG, i, 0], material: shape_material[i as usize] };

        *build_time += shape_start.elapsed();
        let params = BvhBuildParams::medium_build();
        let (bvh, mut positions, mut records_bvh) = if tris.is_empty() && bounded.is_empty() {
            (None, Vec::new(), Vec::new())
        } else if bounded.is_empty() {
            let bvh = build_cwbvh_from_tris(&tris, params, build_time);
            let positions: Vec<[Vec3; 3]> = bvh
                .primitive_indices
                .iter()
                .map(|&i| {
                    let t = &tris[i as usize];
                    [t.v0.into(), t.v1.into(), t.v2.into()]
                })
                .collect();
            let recs = bvh.primitive_indices.iter().map(|&i| records[i as usize]).collect();
            (Some(bvh), positions, recs)
        } else {
            let mut aabbs: Vec<Aabb> = tris.iter().map(|t| t.aabb()).collect();
            aabbs.extend(bounded.iter().map(|&(_, b)| b));
            let bvh = build_cwbvh(&aabbs, params, build_time);
            let n = tris.len();
            let mut positions = Vec::with_capacity(bvh.primitive_indices.len());
            let mut recs = Vec::with_capacity(bvh.primitive_indices.len());
            for &i in &bvh.primitive_indices {
                let i = i as usize;
                if i < n {
                    let t = &tris[i];
                    positions.push([t.v0.into(), t.v1.into(), t.v2.into()]);
                    recs.push(records[i]);
                } else {
                    positions.push([Vec3::NAN; 3]);
                    recs.push(shape_record(bounded[i - n].0));
                }
            }
            (Some(bvh), positions, recs)
        };
        let mut planes = Vec::with_capacity(plane_shapes.len());
        for idx in plane_shapes {
            planes.push((records_bvh.len() as u32, idx));
            positions.push([Vec3::NAN; 3]);
            records_bvh.push(shape_record(idx));
        }
        Self {
            bvh,
            positions,
            records: records_bvh,
            mixed: !bounded.is_empty(),
            shapes,
            planes,
            triangle_count,
            attrs,
            bounds: (lo, hi),
        }
    }

    /// Bytes of the packed per-ray data, from element counts.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let bvh = self.bvh.as_ref().map_or(0, |b| {
            b.nodes.len() * size_of::<obvhs::cwbvh::node::CwBvhNode>()
                + b.primitive_indices.len() * size_of::<u32>()
        });
        let shapes: usize = self
            .shapes
            .iter()
            .map(|s| match s {
                Shape::HeightField(h) => h.memory_bytes(),
                _ => 0,
            })
            .sum();
        let a = &self.attrs;
        self.positions.len() * size_of::<[Vec3; 3]>()
            + self.records.len() * size_of::<TriangleRecord>()
            + a.normals.len() * size_of::<Vec3>()
            + a.uvs.len() * size_of::<Vec2>()
            + a.tangents.len() * size_of::<Vec4>()
            + a.uvs1.len() * size_of::<Vec2>()
            + a.colors.len() * size_of::<Vec4>()
            + self.shapes.len() * size_of::<Shape>()
            + bvh
            + shapes
    }

    /// Triangle `i`'s vertices in this set's space.
    #[inline]
    pub fn triangle(&self, i: u32) -> [Vec3; 3] {
        self.positions[i as usize]
    }

    /// True when primitive `i` is an analytic shape.
    #[inline]
    pub fn is_shape(&self, i: u32) -> bool {
        self.records[i as usize].v[0] == SHAPE_TAG
    }

    /// Closest hit with `0 < t < bray.tmax` (`ray`, `sheared` and `bray` are three forms of
    /// one ray in this set's space).
    #[inline]
    pub fn closest(
        &self,
        o: Vec3,
        sheared: &ShearedRay,
        mut bray: BvhRay,
        planes: bool,
    ) -> Option<LocalHit> {
        let d = Vec3::from(bray.direction);
        let mut best = None;
        if planes {
            for &(prim, si) in &self.planes {
                if let Some(h) = self.shapes[si as usize].intersect(o, d, bray.tmax) {
                    bray.tmax = h.t;
                    best = Some((h.t, prim, h.local.to_array()));
                }
            }
        }
        let Some(bvh) = self.bvh.as_ref() else { return best };
        let mut hit = RayHit::none();
        let mut best_b = [0.0f32; 3];
        // `best_b` is written for every accepted candidate; the traversal only ever
        // accepts a candidate closer than the current best, so the last write is the
        // closest hit.
        let found = bvh.ray_traverse(bray, &mut hit, |r, id| {
            if let Some((t, b)) = self.leaf_hit(o, d, sheared, r.tmax, id) {
                best_b = b;
                t
            } else {
                f32::INFINITY
            }
        });
        if found { Some((hit.t, hit.primitive_id, best_b)) } else { best }
    }

    /// Every hit with `0 < t < bray.tmax`, in no particular order, until `visit` returns
    /// true (the ray is blocked); true when that happened.
    #[inline]
    pub fn any_hit(
        &self,
        o: Vec3,
        sheared: &ShearedRay,
        bray: BvhRay,
        planes: bool,
        mut visit: impl FnMut(u32, f32, [f32; 3]) -> bool,
    ) -> bool {
        let d = Vec3::from(bray.direction);
        if planes {
            for &(prim, si) in &self.planes {
                if let Some(h) = self.shapes[si as usize].intersect(o, d, bray.tmax)
                    && visit(prim, h.t, h.local.to_array())
                {
                    return true;
                }
            }
        }
        let Some(bvh) = self.bvh.as_ref() else { return false };
        !bvh.ray_traverse_miss(bray, |r, id| match self.leaf_hit(o, d, sheared, r.tmax, id) {
            Some((t, b)) if visit(id as u32, t, b) => t,
            _ => f32::INFINITY,
        })
    }

    /// The leaf test: primitive `id` against the ray, `0 < t < t_max`.
    #[inline(always)]
    fn leaf_hit(
        &self,
        o: Vec3,
        d: Vec3,
        sheared: &ShearedRay,
        t_max: f32,
        id: usize,
    ) -> Option<(f32, [f32; 3])> {
        if self.mixed {
            let rec = &self.records[id];
            if rec.v[0] == SHAPE_TAG {
                return self.shapes[rec.v[1] as usize]
                    .intersect(o, d, t_max)
                    .map(|h| (h.t, h.local.to_array()));
            }
        }
        let [v0, v1, v2] = self.positions[id];
        sheared.intersect(v0, v1, v2, t_max).map(|h| (h.t, h.b))
    }

    /// Geometry of shape primitive `prim` at its local point `local` (world space: shapes
    /// live only in the world-space set).
    #[inline]
    pub fn shape_surface(&self, prim: u32, local: Vec3) -> SurfaceGeometry {
        let rec = self.records[prim as usize];
        let shape = &self.shapes[rec.v[1] as usize];
        let s = shape.surface(local);
        let dpdu = if s.dpdu.is_finite() && s.dpdu.length_squared() > 0.0 {
            s.dpdu
        } else {
            crate::math::Frame::from_z(s.n).x
        };
        SurfaceGeometry {
            p: s.p,
            p_error: s.p_error,
            ng: s.n,
            ns: if s.ns.dot(s.n) < 0.0 { -s.ns } else { s.ns },
            tangent: Vec4::ZERO,
            uv: s.uv,
            // Shapes have one parameterisation and no vertex colours.
            uv1: s.uv,
            color: Vec4::ONE,
            dpdu,
            area: shape.area(),
            material: rec.material,
        }
    }

    /// World-space geometry at barycentrics `b` of triangle `tri`; `to_world` maps this
    /// set's space to the world (`None`: it is world space).
    ///
    /// An instance's triangle is transformed vertex by vertex and then interpolated exactly
    /// as a flattened copy would be, so both give the same surface. Its position error adds
    /// the transform's rounding bound (PBR 4e §6.8.3) to the interpolation's.
    #[inline]
    pub fn surface_at(&self, tri: u32, b: [f32; 3], to_world: Option<&ToWorld>) -> SurfaceGeometry {
        let rec = self.records[tri as usize];
        let local = self.positions[tri as usize];
        let (p0, p1, p2, xf_error) = match to_world {
            None => (local[0], local[1], local[2], Vec3::ZERO),
            Some(w) => {
                let pl = local[0] * b[0] + local[1] * b[1] + local[2] * b[2];
                let err = (w.xf.matrix3.abs() * Vec3A::from(pl.abs()) + w.xf.translation.abs())
                    * crate::geometry::gamma(3);
                let t = |p: Vec3| Vec3::from(w.xf.transform_point3a(p.into()));
                (t(local[0]), t(local[1]), t(local[2]), Vec3::from(err))
            }
        };
        let p = p0 * b[0] + p1 * b[1] + p2 * b[2];
        let p_error = barycentric_point_error(b, p0, p1, p2) + xf_error;
        let cross = (p1 - p0).cross(p2 - p0);
        let area = 0.5 * cross.length();
        // An instance with a mirroring transform reverses its winding; `cross` already has
        // the world winding's orientation only up to that sign (the local records keep
        // counter-clockwise = front in local space).
        let ng = cross.normalize_or(Vec3::Z);
        let ng = if to_world.is_some_and(|w| w.flip) { -ng } else { ng };
        let [i0, i1, i2] = rec.v.map(|v| v as usize);
        let a = &self.attrs;
        let n = a.normals[i0] * b[0] + a.normals[i1] * b[1] + a.normals[i2] * b[2];
        let n = match to_world {
            Some(w) => w.normal * n,
            None => n,
        };
        let mut ns = n.normalize_or(ng);
        if !ns.is_finite() {
            ns = ng;
        }
        let (uv0, uv1, uv2) = (a.uvs[i0], a.uvs[i1], a.uvs[i2]);
        let uv = uv0 * b[0] + uv1 * b[1] + uv2 * b[2];
        // PBR 4e §6.5.3: solve the 2×2 system relating UV and position differences.
        let (duv02, duv12) = (uv0 - uv2, uv1 - uv2);
        let det = duv02.x * duv12.y - duv02.y * duv12.x;
        let dpdu = if det.abs() > 1e-12 {
            ((p0 - p2) * duv12.y - (p1 - p2) * duv02.y) / det
        } else {
            Vec3::ZERO
        };
        let dpdu = if dpdu.is_finite() && dpdu.length_squared() > 0.0 {
            dpdu
        } else {
            crate::math::Frame::from_z(ng).x
        };
        let tangent = a.tangents[i0] * b[0] + a.tangents[i1] * b[1] + a.tangents[i2] * b[2];
        let tangent = match to_world {
            Some(w) => {
                let tw = Vec3::from(w.xf.transform_vector3a(tangent.truncate().into()));
                tw.normalize_or_zero().extend(if w.flip { -tangent.w } else { tangent.w })
            }
            None => tangent,
        };
        let uv1 = match (a.uvs1.get(i0), a.uvs1.get(i1), a.uvs1.get(i2)) {
            (Some(&a0), Some(&a1), Some(&a2)) => a0 * b[0] + a1 * b[1] + a2 * b[2],
            _ => Vec2::ZERO,
        };
        let color = match (a.colors.get(i0), a.colors.get(i1), a.colors.get(i2)) {
            (Some(&c0), Some(&c1), Some(&c2)) => c0 * b[0] + c1 * b[1] + c2 * b[2],
            _ => Vec4::ONE,
        };
        // Keep the shading normal on the front side of the geometry it belongs to.
        let ng = if ns.dot(ng) < 0.0 { -ng } else { ng };
        SurfaceGeometry {
            p,
            p_error,
            ng,
            ns,
            tangent,
            uv,
            uv1,
            color,
            dpdu,
            area,
            material: rec.material,
        }
    }
}

/// The bounds of `prims` as an obvhs box.
pub(crate) fn aabb_of(bounds: (Vec3, Vec3)) -> Aabb {
    Aabb::new(bounds.0.into(), bounds.1.into())
}

/// A shared mesh's local-space triangles (an instancing prototype).
pub(crate) fn build_prototype(
    mesh: &Arc<crate::scene::MeshData>,
    build_time: &mut Duration,
) -> PrimBvh {
    PrimBvh::build(
        &[Placement { mesh: Arc::clone(mesh), transform: glam::Mat4::IDENTITY }],
        &[],
        build_time,
    )
}
