//! Acceleration structure: all triangles and bounded analytic shapes of the scene in world
//! space, packed in BVH order, with one obvhs compressed-wide BVH (CWBVH) over them; the
//! leaf test is a closure that matches on the primitive kind (watertight triangle test or
//! the shape's own test). Infinite planes have no bounding box, so they stay outside the
//! BVH and are tested on every ray.
//!
//! This module knows nothing about ECS: [`SceneGeometry::build_scene`] takes mesh and shape
//! placements and returns the packed structure; `app` wraps it as a resource. Per-ray code
//! touches only flat arrays: no indirection through `primitive_indices` at hit time, because
//! the primitives are reordered into the BVH's leaf order after the build.

use std::sync::Arc;
use std::time::Duration;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};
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

use crate::geometry::{
    Cuboid, Disc, HeightField, Plane, Ray, RigidFrame, Shape, ShearedRay, Sphere,
    barycentric_point_error,
};
use crate::scene::{MeshData, ShapeInstance, ShapeKind};

/// `TriangleRecord::v[0]` of a primitive that is an analytic shape (`v[1]` is its index
/// into the shape table).
const SHAPE_TAG: u32 = u32::MAX;

/// Per-primitive data, in BVH order (then the unbounded planes).
#[derive(Clone, Copy, Debug)]
pub struct TriangleRecord {
    /// Indices into the global per-vertex arrays, front face counter-clockwise; for an
    /// analytic shape `[u32::MAX, shape index, 0]`.
    pub v: [u32; 3],
    /// Material index.
    pub material: u32,
}

/// What a primitive is.
#[derive(Clone, Copy, Debug)]
pub enum Prim<'a> {
    /// A triangle with its world-space vertices.
    Triangle([Vec3; 3]),
    /// An analytic shape.
    Shape(&'a Shape),
}

/// A closest hit on the scene's primitives.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Ray parameter.
    pub t: f32,
    /// Primitive index (indexes [`SceneGeometry::prim`]).
    pub prim: u32,
    /// Triangle: barycentric weights of its three vertices; shape: the local hit point.
    pub b: [f32; 3],
}

/// Geometry of a hit point, interpolated from the triangle or evaluated on the shape.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceGeometry {
    /// World position, m.
    pub p: Vec3,
    /// Absolute error bound of `p`, per axis.
    pub p_error: Vec3,
    /// Unit geometric normal (front side by winding; outward for closed shapes).
    pub ng: Vec3,
    /// Unit interpolated shading normal (same hemisphere as `ng`).
    pub ns: Vec3,
    /// Interpolated tangent (xyz) and handedness (w); zero when the mesh has none (and for
    /// analytic shapes, whose `dpdu` is the tangent).
    pub tangent: Vec4,
    /// Texture coordinates.
    pub uv: Vec2,
    /// ∂p/∂u from the triangle's UV mapping or the shape's parameterisation (a tangent for
    /// normal maps when the mesh has none); an arbitrary tangent when the UVs are
    /// degenerate.
    pub dpdu: Vec3,
    /// Area of the primitive, m² (∞ for a plane).
    pub area: f32,
    /// Material index.
    pub material: u32,
}

/// All scene primitives, world space: triangles and bounded shapes in one BVH (BVH order),
/// infinite planes outside it (tested on every ray; they have no bounding box).
#[derive(Debug, Default)]
pub struct SceneGeometry {
    bvh: Option<CwBvh>,
    /// World-space triangle vertices, BVH order (unused entries for shape leaves).
    positions: Vec<[Vec3; 3]>,
    /// Primitive records: BVH leaves in BVH order, then the planes.
    triangles: Vec<TriangleRecord>,
    /// Analytic shapes.
    shapes: Vec<Shape>,
    /// (primitive index, shape index) of each infinite plane.
    planes: Vec<(u32, u32)>,
    /// True when the BVH holds shapes as well as triangles (the leaf test then checks the
    /// primitive's kind; triangle-only scenes skip that load).
    mixed: bool,
    triangle_count: usize,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    tangents: Vec<Vec4>,
    /// Bounds (min, max) of the bounded primitives (planes are infinite and left out, so
    /// camera framing and fitted fog ignore them); none: (∞, −∞).
    pub bounds: (Vec3, Vec3),
    /// Time spent building the BVH.
    pub build_time: Duration,
}

/// One mesh placement to pack.
#[derive(Clone, Debug)]
pub struct Placement {
    /// The mesh (local space).
    pub mesh: Arc<MeshData>,
    /// Local → world.
    pub transform: Mat4,
}

/// The renderer's form of an analytic primitive: the transform is split into a rigid frame
/// and the scale folded into the shape's size (see [`ShapeInstance::transform`]).
pub fn shape_from_instance(inst: &ShapeInstance) -> Shape {
    let (scale, rot, origin) = inst.transform.to_scale_rotation_translation();
    let scale = scale.abs();
    let frame = RigidFrame::new(origin, Mat3::from_quat(rot));
    let uv_scale = inst.uv_scale;
    match inst.kind {
        ShapeKind::Sphere { radius } => {
            Shape::Sphere(Sphere { frame, radius: radius * scale.max_element(), uv_scale })
        }
        ShapeKind::Plane => Shape::Plane(Plane { frame, uv_scale }),
        ShapeKind::Disc { radius } => {
            Shape::Disc(Disc { frame, radius: radius * scale.x.max(scale.z), uv_scale })
        }
        ShapeKind::Box { size } => {
            Shape::Cuboid(Cuboid { frame, half: 0.5 * size * scale, uv_scale })
        }
        ShapeKind::HeightField { ref map, size, height_scale } => {
            // Axis-aligned: the rotation is ignored (the scene file rejects one).
            let world = size * Vec2::new(scale.x, scale.z);
            let k = height_scale * scale.y;
            let heights = map.samples.iter().map(|&h| h * k + origin.y).collect();
            let corner = Vec2::new(origin.x, origin.z) - 0.5 * world;
            match HeightField::new(map.nx, map.nz, heights, corner, world, uv_scale) {
                Some(hf) => Shape::HeightField(Arc::new(hf)),
                // An unusable grid becomes a zero-size sphere, dropped as degenerate.
                None => Shape::Sphere(Sphere { frame, radius: 0.0, uv_scale }),
            }
        }
    }
}

impl SceneGeometry {
    /// Pack and build triangles only (see [`SceneGeometry::build_scene`]).
    pub fn build(placements: &[Placement]) -> Self {
        Self::build_scene(placements, &[])
    }

    /// Pack and build triangles and analytic shapes. Degenerate (zero-area) triangles and
    /// zero-size shapes are dropped here: they can never be hit and would only waste BVH
    /// nodes.
    pub fn build_scene(placements: &[Placement], shape_instances: &[ShapeInstance]) -> Self {
        let total_vertices: usize = placements.iter().map(|p| p.mesh.positions.len()).sum();
        let total_tris: usize = placements.iter().map(|p| p.mesh.triangle_count()).sum();
        let mut normals = Vec::with_capacity(total_vertices);
        let mut uvs = Vec::with_capacity(total_vertices);
        let mut tangents = Vec::with_capacity(total_vertices);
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
                let wp = xf.transform_point3(p);
                world_pos.push(wp);
                let n = m.normals.get(i).copied().unwrap_or(Vec3::ZERO);
                normals.push((normal_xf * n).normalize_or_zero());
                uvs.push(m.uvs.get(i).copied().unwrap_or(Vec2::ZERO));
                let t = m.tangents.get(i).copied().unwrap_or(Vec4::ZERO);
                let tw = xf.transform_vector3(t.truncate()).normalize_or_zero();
                let hand = if flip { -t.w } else { t.w };
                tangents.push(tw.extend(hand));
            }
            for tri in m.indices.chunks_exact(3) {
                let (a, mut b, mut c) = (tri[0] + base, tri[1] + base, tri[2] + base);
                // A mirroring transform reverses the winding (glTF 2.0 §3.7.4); swap to keep
                // counter-clockwise = front in world space.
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

        let mut build_time = shape_start.elapsed();
        let params = BvhBuildParams::medium_build();
        let (bvh, mut positions, mut triangles) = if tris.is_empty() && bounded.is_empty() {
            (None, Vec::new(), Vec::new())
        } else if bounded.is_empty() {
            let bvh = build_cwbvh_from_tris(&tris, params, &mut build_time);
            let positions: Vec<[Vec3; 3]> = bvh
                .primitive_indices
                .iter()
                .map(|&i| {
                    let t = &tris[i as usize];
                    [t.v0.into(), t.v1.into(), t.v2.into()]
                })
                .collect();
            let triangles = bvh.primitive_indices.iter().map(|&i| records[i as usize]).collect();
            (Some(bvh), positions, triangles)
        } else {
            let mut aabbs: Vec<Aabb> = tris.iter().map(|t| t.aabb()).collect();
            aabbs.extend(bounded.iter().map(|&(_, b)| b));
            let bvh = build_cwbvh(&aabbs, params, &mut build_time);
            let n = tris.len();
            let mut positions = Vec::with_capacity(bvh.primitive_indices.len());
            let mut triangles = Vec::with_capacity(bvh.primitive_indices.len());
            for &i in &bvh.primitive_indices {
                let i = i as usize;
                if i < n {
                    let t = &tris[i];
                    positions.push([t.v0.into(), t.v1.into(), t.v2.into()]);
                    triangles.push(records[i]);
                } else {
                    positions.push([Vec3::NAN; 3]);
                    triangles.push(shape_record(bounded[i - n].0));
                }
            }
            (Some(bvh), positions, triangles)
        };
        let mut planes = Vec::with_capacity(plane_shapes.len());
        for idx in plane_shapes {
            planes.push((triangles.len() as u32, idx));
            positions.push([Vec3::NAN; 3]);
            triangles.push(shape_record(idx));
        }
        Self {
            bvh,
            positions,
            triangles,
            mixed: !bounded.is_empty(),
            shapes,
            planes,
            triangle_count,
            normals,
            uvs,
            tangents,
            bounds: (lo, hi),
            build_time,
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangle_count
    }

    /// Number of analytic shapes (planes included).
    pub fn shape_count(&self) -> usize {
        self.shapes.len()
    }

    /// Number of infinite planes.
    pub fn plane_count(&self) -> usize {
        self.planes.len()
    }

    /// Bytes of the packed per-ray data, from element counts: triangle vertices and records,
    /// per-vertex shading attributes, BVH nodes and leaf indices, shapes (height-field
    /// samples and quadtrees included).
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
        self.positions.len() * size_of::<[Vec3; 3]>()
            + self.triangles.len() * size_of::<TriangleRecord>()
            + self.normals.len() * size_of::<Vec3>()
            + self.uvs.len() * size_of::<Vec2>()
            + self.tangents.len() * size_of::<Vec4>()
            + self.shapes.len() * size_of::<Shape>()
            + bvh
            + shapes
    }

    /// Number of primitives (triangles and shapes); primitive indices are below this.
    pub fn prim_count(&self) -> usize {
        self.triangles.len()
    }

    /// True when the scene has no primitive.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Primitive `i`.
    #[inline]
    pub fn prim(&self, i: u32) -> Prim<'_> {
        let rec = &self.triangles[i as usize];
        if rec.v[0] == SHAPE_TAG {
            Prim::Shape(&self.shapes[rec.v[1] as usize])
        } else {
            Prim::Triangle(self.positions[i as usize])
        }
    }

    /// Material of primitive `i`.
    #[inline]
    pub fn prim_material(&self, i: u32) -> u32 {
        self.triangles[i as usize].material
    }

    /// World-space vertices of triangle `i` (a triangle primitive index).
    #[inline]
    pub fn triangle_positions(&self, i: u32) -> [Vec3; 3] {
        self.positions[i as usize]
    }

    /// Closest hit along `ray` with `0 < t < ray.t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<SurfaceHit> {
        let (sheared, mut bray) = prepare_ray(ray);
        let d = Vec3::from(bray.direction);
        let mut best = None;
        for &(prim, si) in &self.planes {
            if let Some(h) = self.shapes[si as usize].intersect(ray.o, d, bray.tmax) {
                bray.tmax = h.t;
                best = Some(SurfaceHit { t: h.t, prim, b: h.local.to_array() });
            }
        }
        let Some(bvh) = self.bvh.as_ref() else { return best };
        let mut hit = RayHit::none();
        let mut best_b = [0.0f32; 3];
        // `best_b` is written for every accepted candidate; the traversal only ever
        // accepts a candidate closer than the current best, so the last write is the
        // closest hit.
        let found = if self.mixed {
            bvh.ray_traverse(bray, &mut hit, |r, id| {
                let rec = &self.triangles[id];
                if rec.v[0] == SHAPE_TAG {
                    match self.shapes[rec.v[1] as usize].intersect(ray.o, d, r.tmax) {
                        Some(h) => {
                            best_b = h.local.to_array();
                            h.t
                        }
                        None => f32::INFINITY,
                    }
                } else {
                    let [v0, v1, v2] = self.positions[id];
                    match sheared.intersect(v0, v1, v2, r.tmax) {
                        Some(h) => {
                            best_b = h.b;
                            h.t
                        }
                        None => f32::INFINITY,
                    }
                }
            })
        } else {
            bvh.ray_traverse(bray, &mut hit, |r, id| {
                let [v0, v1, v2] = self.positions[id];
                match sheared.intersect(v0, v1, v2, r.tmax) {
                    Some(h) => {
                        best_b = h.b;
                        h.t
                    }
                    None => f32::INFINITY,
                }
            })
        };
        if found { Some(SurfaceHit { t: hit.t, prim: hit.primitive_id, b: best_b }) } else { best }
    }

    /// True when nothing blocks `ray` over `0 < t < ray.t_max`.
    #[inline]
    pub fn unoccluded(&self, ray: &Ray) -> bool {
        let (sheared, bray) = prepare_ray(ray);
        let d = Vec3::from(bray.direction);
        for &(_, si) in &self.planes {
            if self.shapes[si as usize].intersect(ray.o, d, ray.t_max).is_some() {
                return false;
            }
        }
        let Some(bvh) = self.bvh.as_ref() else { return true };
        if self.mixed {
            bvh.ray_traverse_miss(bray, |r, id| {
                let rec = &self.triangles[id];
                if rec.v[0] == SHAPE_TAG {
                    self.shapes[rec.v[1] as usize]
                        .intersect(ray.o, d, r.tmax)
                        .map_or(f32::INFINITY, |h| h.t)
                } else {
                    let [v0, v1, v2] = self.positions[id];
                    sheared.intersect(v0, v1, v2, r.tmax).map_or(f32::INFINITY, |h| h.t)
                }
            })
        } else {
            bvh.ray_traverse_miss(bray, |r, id| {
                let [v0, v1, v2] = self.positions[id];
                sheared.intersect(v0, v1, v2, r.tmax).map_or(f32::INFINITY, |h| h.t)
            })
        }
    }

    /// Geometry at a hit.
    #[inline]
    pub fn surface(&self, hit: &SurfaceHit) -> SurfaceGeometry {
        let rec = &self.triangles[hit.prim as usize];
        if rec.v[0] == SHAPE_TAG {
            self.shape_surface(hit.prim, Vec3::from_array(hit.b))
        } else {
            self.surface_at(hit.prim, hit.b)
        }
    }

    /// Geometry of shape primitive `prim` at its local point `local` (as in
    /// [`SurfaceHit::b`]).
    #[inline]
    pub fn shape_surface(&self, prim: u32, local: Vec3) -> SurfaceGeometry {
        let rec = self.triangles[prim as usize];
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
            dpdu,
            area: shape.area(),
            material: rec.material,
        }
    }

    /// Interpolated geometry at barycentrics `b` of triangle `tri`.
    #[inline]
    pub fn surface_at(&self, tri: u32, b: [f32; 3]) -> SurfaceGeometry {
        let rec = self.triangles[tri as usize];
        let [p0, p1, p2] = self.positions[tri as usize];
        let p = p0 * b[0] + p1 * b[1] + p2 * b[2];
        let p_error = barycentric_point_error(b, p0, p1, p2);
        let cross = (p1 - p0).cross(p2 - p0);
        let area = 0.5 * cross.length();
        let ng = cross.normalize_or(Vec3::Z);
        let [i0, i1, i2] = rec.v.map(|v| v as usize);
        let n = self.normals[i0] * b[0] + self.normals[i1] * b[1] + self.normals[i2] * b[2];
        let mut ns = n.normalize_or(ng);
        if !ns.is_finite() {
            ns = ng;
        }
        let (uv0, uv1, uv2) = (self.uvs[i0], self.uvs[i1], self.uvs[i2]);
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
        let tangent =
            self.tangents[i0] * b[0] + self.tangents[i1] * b[1] + self.tangents[i2] * b[2];
        // Keep the shading normal on the front side of the geometry it belongs to.
        let ng = if ns.dot(ng) < 0.0 { -ng } else { ng };
        SurfaceGeometry { p, p_error, ng, ns, tangent, uv, dpdu, area, material: rec.material }
    }
}

/// The watertight-test form and the obvhs form of a ray.
///
/// Negative zeros in the direction are turned into positive zeros first: obvhs 0.4's CWBVH
/// traversal misses geometry for directions such as `-Vec3::Y` = (−0, −1, −0) (found by
/// `mirrored_instance_keeps_front_face_normal`), while (0, −1, 0) works.
#[inline]
fn prepare_ray(ray: &Ray) -> (ShearedRay, BvhRay) {
    let d = ray.d + Vec3::ZERO;
    (ShearedRay::new(ray.o, d), BvhRay::new(Vec3A::from(ray.o), Vec3A::from(d), 0.0, ray.t_max))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(size: f32) -> Arc<MeshData> {
        Arc::new(MeshData {
            name: "quad".into(),
            positions: vec![
                Vec3::new(-size, 0.0, -size),
                Vec3::new(size, 0.0, -size),
                Vec3::new(size, 0.0, size),
                Vec3::new(-size, 0.0, size),
            ],
            normals: vec![Vec3::Y; 4],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
            tangents: vec![],
            indices: vec![0, 2, 1, 0, 3, 2],
            material: 0,
        })
    }

    #[test]
    fn empty_scene_misses() {
        let g = SceneGeometry::build(&[]);
        assert!(g.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).is_none());
        assert!(g.unoccluded(&Ray::new(Vec3::ZERO, Vec3::Z)));
    }

    #[test]
    fn closest_of_stacked_quads_is_found() {
        let mut placements = Vec::new();
        for y in [3.0f32, 1.0, 2.0] {
            placements.push(Placement {
                mesh: quad(1.0),
                transform: Mat4::from_translation(Vec3::Y * y),
            });
        }
        let g = SceneGeometry::build(&placements);
        assert_eq!(g.triangle_count(), 6);
        let h = g.intersect(&Ray::new(Vec3::new(0.1, 0.0, 0.2), Vec3::Y)).expect("hit");
        assert!((h.t - 1.0).abs() < 1e-5, "closest t = {}", h.t);
        let s = g.surface(&h);
        assert!((s.p - Vec3::new(0.1, 1.0, 0.2)).length() < 1e-5, "p = {:?}", s.p);
        assert!(!g.unoccluded(&Ray { o: Vec3::ZERO, d: Vec3::Y, t_max: 1.5 }));
        assert!(g.unoccluded(&Ray { o: Vec3::ZERO, d: Vec3::Y, t_max: 0.5 }));
    }

    #[test]
    fn mirrored_instance_keeps_front_face_normal() {
        let g = SceneGeometry::build(&[Placement {
            mesh: quad(1.0),
            transform: Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
        }]);
        let h = g.intersect(&Ray::new(Vec3::new(0.2, 1.0, 0.1), -Vec3::Y)).expect("hit");
        let s = g.surface(&h);
        assert!(s.ng.y > 0.99 && s.ns.y > 0.99, "ng {:?} ns {:?}", s.ng, s.ns);
    }

    #[test]
    fn negative_zero_directions_hit() {
        let g = SceneGeometry::build(&[Placement { mesh: quad(1.0), transform: Mat4::IDENTITY }]);
        for d in [-Vec3::Y, Vec3::new(-0.0, -1.0, 0.0), Vec3::new(0.0, -1.0, -0.0)] {
            assert!(
                g.intersect(&Ray::new(Vec3::new(0.2, 5.0, 0.1), d)).is_some(),
                "direction {d:?} missed"
            );
        }
    }

    #[test]
    fn spawned_rays_do_not_reintersect_across_magnitudes() {
        use crate::geometry::spawn_ray;
        // pbrt-style reintersection test: leave a surface in random directions and make
        // sure the same triangle is never hit again, from 1e-3 to 1e6 m.
        let mut state = 0x9E3779B97F4A7C15u64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        for exp in -3..=6 {
            let s = 10f32.powi(exp);
            let mesh = Arc::new(MeshData {
                name: "tri".into(),
                positions: vec![
                    Vec3::new(rnd(), rnd(), rnd()) * s,
                    Vec3::new(rnd(), rnd(), rnd()) * s,
                    Vec3::new(rnd(), rnd(), rnd()) * s,
                ],
                normals: vec![],
                uvs: vec![],
                tangents: vec![],
                indices: vec![0, 1, 2],
                material: 0,
            });
            let g = SceneGeometry::build(&[Placement { mesh, transform: Mat4::IDENTITY }]);
            if g.is_empty() {
                continue;
            }
            for _ in 0..2000 {
                let (u, v) = (rnd(), rnd());
                let b =
                    if u + v > 1.0 { [u + v - 1.0, 1.0 - u, 1.0 - v] } else { [1.0 - u - v, u, v] };
                let sg = g.surface_at(0, b);
                let d = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize_or(Vec3::Y);
                let r = spawn_ray(sg.p, sg.p_error, sg.ng, d);
                assert!(g.intersect(&r).is_none(), "re-hit at scale {s}, b = {b:?}, d = {d:?}");
            }
        }
    }
}
