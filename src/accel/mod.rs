//! Acceleration structure: a two-level BVH (obvhs compressed-wide BVHs, CWBVH).
//!
//! - The **world set** (`prims::PrimBvh`) holds, in world space, the triangles of every
//!   mesh placed once (or flattened by the instancing rule), the bounded analytic shapes,
//!   and the infinite planes (outside its BVH, tested on every ray: they have no box).
//! - Each **prototype** is one shared mesh's triangles in its local space, in its own BVH;
//!   each [`Instance`] places a prototype with an affine transform. A top-level BVH over
//!   the instances' world boxes finds the instances a ray meets; the ray is carried into
//!   local space for the prototype's BVH (`t` is the same in both spaces).
//!
//! A scene with no instances has no top level and traces exactly as a one-level BVH. By
//! default every mesh placed at least twice is instanced ([`Instancing::On`]); `Off`
//! flattens every copy. Instancing is faster per ray for well-separated copies, even of
//! small meshes, and slower where many copies overlap (the top level cannot separate them,
//! a flat BVH splits inside them), hence the switch; `benches/instancing.rs` measures both
//! (its header has the recorded ratios).
//!
//! Memory: per primitive a set stores its three vertices in BVH order (36 B) and its
//! material (4 B), plus vertex indices (12 B) only when some mesh of the set has shading
//! attributes (normals, UVs, tangents, colours: stored per vertex, each only if some mesh
//! has it) and a shape index (4 B) only when the set has analytic shapes; the BVH's
//! `primitive_indices` are dropped once the primitives are in its order, which the packing
//! reaches by permuting the vertices in place. A mesh of positions and indices only (a
//! terrain) thus costs ~48 B per triangle with its CWBVH nodes. Sets of more than 131 072
//! primitives are built in pieces ([`Chunking`], `chunked.rs`) to bound the builder's
//! temporaries.
//!
//! This module knows nothing about ECS: [`SceneGeometry::build_with`] takes mesh and shape
//! placements and returns the packed structure; `app` wraps it as a resource.
//!
//! Layout: this file holds [`SceneGeometry`] and its queries (closest hit, occlusion,
//! surface data); `build.rs` builds it (the instancing rule, prototypes, the top level),
//! `prims.rs` (with `prims/pack.rs`) one set's BVH and packed primitives, `instance.rs` an
//! instance's transforms, `chunked.rs` the piecewise build of large sets and `shapes.rs`
//! the scene's analytic primitives in the renderer's form.

mod build;
mod chunked;
mod instance;
mod prims;
mod shapes;

use std::sync::Arc;
use std::time::Duration;

use glam::{Mat4, Vec2, Vec3, Vec3A, Vec4};
use obvhs::{
    cwbvh::CwBvh,
    ray::{Ray as BvhRay, RayHit},
};

pub use chunked::Chunking;
pub use instance::Instance;
use prims::PrimBvh;
pub use shapes::shape_from_instance;

use crate::geometry::{Ray, Shape, ShearedRay};
pub use crate::scene::Instancing;
use crate::scene::MeshData;

/// [`SurfaceHit::inst`] of a primitive of the world set (not instanced).
pub const NO_INSTANCE: u32 = u32::MAX;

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
    /// Instance, or [`NO_INSTANCE`] for the world set.
    pub inst: u32,
    /// Primitive index within the world set or the instance's prototype.
    pub prim: u32,
    /// Triangle: barycentric weights of its three vertices; shape: the local hit point.
    pub b: [f32; 3],
}

/// Geometry of a hit point, interpolated from the triangle or evaluated on the shape
/// (world space).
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
    /// Texture coordinates (set 0).
    pub uv: Vec2,
    /// Texture coordinates of set 1 (TEXCOORD_1; zero when the mesh has none).
    pub uv1: Vec2,
    /// Interpolated vertex colour (COLOR_0, linear RGBA); white when the mesh has none.
    pub color: Vec4,
    /// ∂p/∂u from the triangle's UV mapping or the shape's parameterisation (a tangent for
    /// normal maps when the mesh has none); an arbitrary tangent when the UVs are
    /// degenerate.
    pub dpdu: Vec3,
    /// Area of the primitive, m² (∞ for a plane).
    pub area: f32,
    /// Material index.
    pub material: u32,
}

/// All scene primitives: the world set, and instances of prototypes under a top-level BVH.
#[derive(Debug, Default)]
pub struct SceneGeometry {
    world: PrimBvh,
    prototypes: Vec<PrimBvh>,
    /// Instances, in the top-level BVH's leaf order.
    instances: Vec<Instance>,
    tlas: Option<CwBvh>,
    /// Triangles drawn through instances (each instance counts its prototype's).
    instanced_triangles: usize,
    /// Bounds (min, max) of the bounded primitives (planes are infinite and left out, so
    /// camera framing and fitted fog ignore them); none: (∞, −∞).
    pub bounds: (Vec3, Vec3),
    /// Time spent building the BVHs.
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

impl SceneGeometry {
    /// Number of triangles drawn (each instance counts its prototype's triangles).
    pub fn triangle_count(&self) -> usize {
        self.world.triangle_count + self.instanced_triangles
    }

    /// Number of triangles stored (the world set's and one copy of each prototype's).
    pub fn stored_triangle_count(&self) -> usize {
        self.world.triangle_count + self.prototypes.iter().map(|p| p.triangle_count).sum::<usize>()
    }

    /// Number of instances (placements of shared meshes).
    pub fn instance_count(&self) -> usize {
        self.instances.len()
    }

    /// Number of prototypes (shared meshes stored once).
    pub fn prototype_count(&self) -> usize {
        self.prototypes.len()
    }

    /// Number of analytic shapes (planes included).
    pub fn shape_count(&self) -> usize {
        self.world.shapes.len()
    }

    /// Number of infinite planes.
    pub fn plane_count(&self) -> usize {
        self.world.planes.len()
    }

    /// Bytes of the packed per-ray data, from element counts: triangle vertices, materials,
    /// per-vertex shading attributes, BVH nodes and leaf indices, shapes (height-field
    /// samples and quadtrees included), instances and the top-level BVH.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let tlas = self.tlas.as_ref().map_or(0, |b| {
            b.nodes.len() * size_of::<obvhs::cwbvh::node::CwBvhNode>()
                + b.primitive_indices.len() * size_of::<u32>()
        });
        self.world.memory_bytes()
            + self.prototypes.iter().map(PrimBvh::memory_bytes).sum::<usize>()
            + self.instances.len() * size_of::<Instance>()
            + tlas
    }

    /// Number of primitives in the world set; world primitive indices are below this.
    pub fn prim_count(&self) -> usize {
        self.world.prim_count()
    }

    /// True when the scene has no primitive.
    pub fn is_empty(&self) -> bool {
        self.world.prim_count() == 0 && self.instances.is_empty()
    }

    /// Primitive `i` of the world set.
    #[inline]
    pub fn prim(&self, i: u32) -> Prim<'_> {
        match self.world.shape_index(i) {
            Some(s) => Prim::Shape(&self.world.shapes[s as usize]),
            None => Prim::Triangle(self.world.triangle(i)),
        }
    }

    /// Material of primitive `i` of the world set.
    #[inline]
    pub fn prim_material(&self, i: u32) -> u32 {
        self.world.material(i)
    }

    /// The material of every stored primitive (world set and prototypes), with repeats.
    pub fn materials_used(&self) -> impl Iterator<Item = u32> + '_ {
        std::iter::once(&self.world)
            .chain(&self.prototypes)
            .flat_map(|s| s.materials().iter().copied())
    }

    /// Prototype of instance `inst`.
    #[inline]
    pub fn instance_prototype(&self, inst: u32) -> u32 {
        self.instances[inst as usize].prototype
    }

    /// Number of triangles of prototype `proto`.
    pub fn prototype_prim_count(&self, proto: u32) -> usize {
        self.prototypes[proto as usize].prim_count()
    }

    /// Material of triangle `prim` of prototype `proto`.
    #[inline]
    pub fn prototype_material(&self, proto: u32, prim: u32) -> u32 {
        self.prototypes[proto as usize].material(prim)
    }

    /// World-space vertices of triangle `prim` of instance `inst` ([`NO_INSTANCE`]: of the
    /// world set).
    #[inline]
    pub fn triangle_positions(&self, inst: u32, prim: u32) -> [Vec3; 3] {
        if inst == NO_INSTANCE {
            return self.world.triangle(prim);
        }
        let i = &self.instances[inst as usize];
        let xf = i.to_world.xf;
        self.prototypes[i.prototype as usize]
            .triangle(prim)
            .map(|p| Vec3::from(xf.transform_point3a(p.into())))
    }

    /// Closest hit along `ray` with `0 < t < ray.t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<SurfaceHit> {
        let (sheared, bray) = prepare_ray(ray);
        let mut best = self
            .world
            .closest(ray.o, &sheared, bray, true)
            .map(|(t, prim, b)| SurfaceHit { t, inst: NO_INSTANCE, prim, b });
        let Some(tlas) = self.tlas.as_ref() else { return best };
        let mut top = bray;
        top.tmax = best.map_or(ray.t_max, |h| h.t);
        let mut hit = RayHit::none();
        tlas.ray_traverse(top, &mut hit, |r, id| {
            let inst = &self.instances[id];
            let (local, dt) = inst.local_ray(&Ray { o: ray.o, d: ray.d, t_max: r.tmax });
            let (sh, lb) = prepare_ray(&local);
            match self.prototypes[inst.prototype as usize].closest(local.o, &sh, lb, false) {
                Some((t, prim, b)) if t + dt < r.tmax => {
                    best = Some(SurfaceHit { t: t + dt, inst: id as u32, prim, b });
                    t + dt
                }
                _ => f32::INFINITY,
            }
        });
        best
    }

    /// True when nothing blocks `ray` over `0 < t < ray.t_max`.
    #[inline]
    pub fn unoccluded(&self, ray: &Ray) -> bool {
        self.unoccluded_by(ray, |_| true)
    }

    /// True when no hit over `0 < t < ray.t_max` blocks `ray`: `blocks` is asked about the
    /// hits in no particular order (each primitive once) until it answers true. It may keep
    /// state, e.g. multiply the transmittance of the surfaces it lets through.
    #[inline]
    pub fn unoccluded_by(&self, ray: &Ray, mut blocks: impl FnMut(&SurfaceHit) -> bool) -> bool {
        let (sheared, bray) = prepare_ray(ray);
        if self.world.any_hit(ray.o, &sheared, bray, true, |prim, t, b| {
            blocks(&SurfaceHit { t, inst: NO_INSTANCE, prim, b })
        }) {
            return false;
        }
        let Some(tlas) = self.tlas.as_ref() else { return true };
        tlas.ray_traverse_miss(bray, |r, id| {
            let inst = &self.instances[id];
            let (local, dt) = inst.local_ray(&Ray { o: ray.o, d: ray.d, t_max: r.tmax });
            let (sh, lb) = prepare_ray(&local);
            let blocked = self.prototypes[inst.prototype as usize].any_hit(
                local.o,
                &sh,
                lb,
                false,
                |prim, t, b| blocks(&SurfaceHit { t: t + dt, inst: id as u32, prim, b }),
            );
            if blocked { 0.0 } else { f32::INFINITY }
        })
    }

    /// Material of the primitive a hit is on.
    #[inline]
    pub fn hit_material(&self, hit: &SurfaceHit) -> u32 {
        if hit.inst == NO_INSTANCE {
            self.world.material(hit.prim)
        } else {
            let proto = self.instances[hit.inst as usize].prototype;
            self.prototypes[proto as usize].material(hit.prim)
        }
    }

    /// Geometry at a hit.
    #[inline]
    pub fn surface(&self, hit: &SurfaceHit) -> SurfaceGeometry {
        if hit.inst == NO_INSTANCE && self.world.is_shape(hit.prim) {
            self.world.shape_surface(hit.prim, Vec3::from_array(hit.b))
        } else {
            self.surface_at(hit.inst, hit.prim, hit.b)
        }
    }

    /// Geometry of world-set shape primitive `prim` at its local point `local` (as in
    /// [`SurfaceHit::b`]).
    #[inline]
    pub fn shape_surface(&self, prim: u32, local: Vec3) -> SurfaceGeometry {
        self.world.shape_surface(prim, local)
    }

    /// Interpolated world-space geometry at barycentrics `b` of triangle `tri` of instance
    /// `inst` ([`NO_INSTANCE`]: of the world set).
    #[inline]
    pub fn surface_at(&self, inst: u32, tri: u32, b: [f32; 3]) -> SurfaceGeometry {
        if inst == NO_INSTANCE {
            return self.world.surface_at(tri, b, None);
        }
        let i = &self.instances[inst as usize];
        self.prototypes[i.prototype as usize].surface_at(tri, b, Some(&i.to_world))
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

    /// A square of side `2 * size` in the XZ plane, normal +Y, material 0.
    fn quad(size: f32) -> Arc<MeshData> {
        Arc::new(crate::testing::scenes::ground_quad(size, 0))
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
        let mut rnd = crate::testing::xorshift(0x9E3779B97F4A7C15);
        for exp in -3..=6 {
            let s = 10f32.powi(exp);
            let mesh = Arc::new(MeshData {
                name: "tri".into(),
                positions: vec![
                    Vec3::new(rnd(), rnd(), rnd()) * s,
                    Vec3::new(rnd(), rnd(), rnd()) * s,
                    Vec3::new(rnd(), rnd(), rnd()) * s,
                ],
                indices: vec![0, 1, 2],
                ..MeshData::default()
            });
            let g = SceneGeometry::build(&[Placement { mesh, transform: Mat4::IDENTITY }]);
            if g.is_empty() {
                continue;
            }
            for _ in 0..2000 {
                let (u, v) = (rnd(), rnd());
                let b =
                    if u + v > 1.0 { [u + v - 1.0, 1.0 - u, 1.0 - v] } else { [1.0 - u - v, u, v] };
                let sg = g.surface_at(NO_INSTANCE, 0, b);
                let d = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize_or(Vec3::Y);
                let r = spawn_ray(sg.p, sg.p_error, sg.ng, d);
                assert!(g.intersect(&r).is_none(), "re-hit at scale {s}, b = {b:?}, d = {d:?}");
            }
        }
    }
}
