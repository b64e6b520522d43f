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
    aabb::Aabb,
    cwbvh::CwBvh,
    ray::{Ray as BvhRay, RayHit},
};

use super::chunked::Chunking;
use super::{Placement, SurfaceGeometry};
use crate::geometry::{Shape, ShearedRay, barycentric_point_error};

mod pack;

/// Per-vertex shading attributes of the packed meshes (indexed by [`PrimBvh::verts`]).
/// Each array is empty when no mesh of the set has that attribute (a mesh without it gets
/// the default where another has it): a mesh of positions and indices only stores none.
#[derive(Debug, Default)]
pub(crate) struct VertexAttributes {
    /// Normals (zero where a mesh has none: the geometric normal shades).
    pub normals: Vec<Vec3>,
    /// UV set 0 (zero where a mesh has none).
    pub uvs: Vec<Vec2>,
    /// Tangents (zero where a mesh has none).
    pub tangents: Vec<Vec4>,
    /// UV set 1.
    pub uvs1: Vec<Vec2>,
    /// Vertex colours (white where a mesh has none).
    pub colors: Vec<Vec4>,
}

impl VertexAttributes {
    fn is_empty(&self) -> bool {
        self.normals.is_empty()
            && self.uvs.is_empty()
            && self.tangents.is_empty()
            && self.uvs1.is_empty()
            && self.colors.is_empty()
    }
}

/// `PrimBvh::shape_of` of a triangle.
const NOT_A_SHAPE: u32 = u32::MAX;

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
///
/// Per primitive (BVH leaf order, then the planes) it stores the three vertices (36 B) and
/// the material (4 B); the vertex indices into the shading attributes only when the set has
/// attributes, and the shape index only when it has shapes. The BVH's `primitive_indices`
/// are dropped once the primitives are in its order.
#[derive(Debug, Default)]
pub(crate) struct PrimBvh {
    bvh: Option<CwBvh>,
    /// Triangle vertices, BVH order (NaN entries for shape leaves and planes).
    positions: Vec<[Vec3; 3]>,
    /// Material of each primitive.
    materials: Vec<u32>,
    /// Vertex indices into `attrs` of each primitive, front face counter-clockwise; empty
    /// when `attrs` is.
    verts: Vec<[u32; 3]>,
    /// Index into `shapes` of each primitive ([`NOT_A_SHAPE`] for triangles); empty when
    /// the set has no shapes.
    shape_of: Vec<u32>,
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
            + self.materials.len() * size_of::<u32>()
            + self.verts.len() * size_of::<[u32; 3]>()
            + self.shape_of.len() * size_of::<u32>()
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

    /// Number of primitives (BVH leaves and planes); primitive indices are below this.
    #[inline]
    pub fn prim_count(&self) -> usize {
        self.materials.len()
    }

    /// Material of primitive `i`.
    #[inline]
    pub fn material(&self, i: u32) -> u32 {
        self.materials[i as usize]
    }

    /// The material of every primitive, with repeats.
    pub fn materials(&self) -> &[u32] {
        &self.materials
    }

    /// The shape primitive `i` is, if it is one.
    #[inline]
    pub fn shape_index(&self, i: u32) -> Option<u32> {
        self.shape_of.get(i as usize).copied().filter(|&s| s != NOT_A_SHAPE)
    }

    /// True when primitive `i` is an analytic shape.
    #[inline]
    pub fn is_shape(&self, i: u32) -> bool {
        self.shape_index(i).is_some()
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
            let s = self.shape_of[id];
            if s != NOT_A_SHAPE {
                return self.shapes[s as usize]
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
        let shape = &self.shapes[self.shape_of[prim as usize] as usize];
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
            material: self.materials[prim as usize],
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
        // the world winding's orientation only up to that sign (the local vertex order keeps
        // counter-clockwise = front in local space).
        let ng = cross.normalize_or(Vec3::Z);
        let ng = if to_world.is_some_and(|w| w.flip) { -ng } else { ng };
        // Absent attributes read as their defaults (zero normal: the geometric one shades;
        // zero UVs and tangent), through the same arithmetic as stored ones.
        let [i0, i1, i2] = self.verts.get(tri as usize).map_or([0; 3], |v| v.map(|i| i as usize));
        let a = &self.attrs;
        let normal = |i: usize| a.normals.get(i).copied().unwrap_or(Vec3::ZERO);
        let n = normal(i0) * b[0] + normal(i1) * b[1] + normal(i2) * b[2];
        let n = match to_world {
            Some(w) => w.normal * n,
            None => n,
        };
        let mut ns = n.normalize_or(ng);
        if !ns.is_finite() {
            ns = ng;
        }
        let uv_at = |i: usize| a.uvs.get(i).copied().unwrap_or(Vec2::ZERO);
        let (uv0, uv1, uv2) = (uv_at(i0), uv_at(i1), uv_at(i2));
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
        let tan = |i: usize| a.tangents.get(i).copied().unwrap_or(Vec4::ZERO);
        let tangent = tan(i0) * b[0] + tan(i1) * b[1] + tan(i2) * b[2];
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
            material: self.materials[tri as usize],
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
    chunking: Chunking,
) -> PrimBvh {
    PrimBvh::build(
        &[Placement { mesh: Arc::clone(mesh), transform: glam::Mat4::IDENTITY }],
        &[],
        build_time,
        chunking,
    )
}
