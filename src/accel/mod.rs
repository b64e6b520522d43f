//! Acceleration structure: all triangles of the scene in world space, packed in BVH
//! order, with an obvhs compressed-wide BVH (CWBVH) over them.
//!
//! This module knows nothing about ECS: [`SceneGeometry::build`] takes mesh placements
//! and returns the packed structure; `app` wraps it as a resource. Per-ray code touches
//! only flat arrays: no indirection through `primitive_indices` at hit time, because the
//! triangles are reordered into the BVH's leaf order after the build.

use std::sync::Arc;
use std::time::Duration;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};
use obvhs::{
    BvhBuildParams,
    cwbvh::{CwBvh, builder::build_cwbvh_from_tris},
    ray::{Ray as BvhRay, RayHit},
    triangle::Triangle,
};

use crate::geometry::{Ray, ShearedRay, barycentric_point_error};
use crate::scene::MeshData;

/// Per-triangle data, in BVH order.
#[derive(Clone, Copy, Debug)]
pub struct TriangleRecord {
    /// Indices into the global per-vertex arrays, front face counter-clockwise.
    pub v: [u32; 3],
    /// Material index.
    pub material: u32,
}

/// A closest hit on the scene's triangles.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Ray parameter.
    pub t: f32,
    /// Triangle index (BVH order; indexes [`SceneGeometry::triangles`]).
    pub triangle: u32,
    /// Barycentric weights of the triangle's three vertices.
    pub b: [f32; 3],
}

/// Geometry of a hit point, interpolated from the triangle.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceGeometry {
    /// World position, m.
    pub p: Vec3,
    /// Absolute error bound of `p`, per axis.
    pub p_error: Vec3,
    /// Unit geometric normal (front side by winding).
    pub ng: Vec3,
    /// Unit interpolated shading normal (same hemisphere as `ng`).
    pub ns: Vec3,
    /// Interpolated tangent (xyz) and handedness (w); zero when the mesh has none.
    pub tangent: Vec4,
    /// Texture coordinates (set 0).
    pub uv: Vec2,
    /// Texture coordinates of set 1 (TEXCOORD_1; zero when the mesh has none).
    pub uv1: Vec2,
    /// Interpolated vertex colour (COLOR_0, linear RGBA); white when the mesh has none.
    pub color: Vec4,
    /// ∂p/∂u from the triangle's UV mapping (a tangent for normal maps when the mesh has
    /// none); an arbitrary tangent when the UVs are degenerate.
    pub dpdu: Vec3,
    /// Triangle area, m².
    pub area: f32,
    /// Material index.
    pub material: u32,
}

/// All scene triangles, world space, in BVH order.
#[derive(Debug, Default)]
pub struct SceneGeometry {
    bvh: Option<CwBvh>,
    /// World-space triangle vertices, BVH order.
    positions: Vec<[Vec3; 3]>,
    /// Triangle records, BVH order.
    pub triangles: Vec<TriangleRecord>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    tangents: Vec<Vec4>,
    /// UV set 1 per vertex; empty when no mesh has one (saves the memory).
    uvs1: Vec<Vec2>,
    /// Vertex colours; empty when no mesh has any.
    colors: Vec<Vec4>,
    /// Scene bounds (min, max); empty scene: (∞, −∞).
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

impl SceneGeometry {
    /// Pack and build. Degenerate (zero-area) triangles are dropped here: they can never be
    /// hit and would only waste BVH nodes.
    pub fn build(placements: &[Placement]) -> Self {
        let total_vertices: usize = placements.iter().map(|p| p.mesh.positions.len()).sum();
        let total_tris: usize = placements.iter().map(|p| p.mesh.triangle_count()).sum();
        let mut normals = Vec::with_capacity(total_vertices);
        let mut uvs = Vec::with_capacity(total_vertices);
        let mut tangents = Vec::with_capacity(total_vertices);
        let any_uv1 = placements.iter().any(|p| !p.mesh.uvs1.is_empty());
        let any_color = placements.iter().any(|p| !p.mesh.colors.is_empty());
        let mut uvs1 = Vec::with_capacity(if any_uv1 { total_vertices } else { 0 });
        let mut colors = Vec::with_capacity(if any_color { total_vertices } else { 0 });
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
                lo = lo.min(wp);
                hi = hi.max(wp);
                world_pos.push(wp);
                let n = m.normals.get(i).copied().unwrap_or(Vec3::ZERO);
                normals.push((normal_xf * n).normalize_or_zero());
                uvs.push(m.uvs.get(i).copied().unwrap_or(Vec2::ZERO));
                let t = m.tangents.get(i).copied().unwrap_or(Vec4::ZERO);
                let tw = xf.transform_vector3(t.truncate()).normalize_or_zero();
                let hand = if flip { -t.w } else { t.w };
                tangents.push(tw.extend(hand));
                if any_uv1 {
                    uvs1.push(m.uvs1.get(i).copied().unwrap_or(Vec2::ZERO));
                }
                if any_color {
                    colors.push(m.colors.get(i).copied().unwrap_or(Vec4::ONE));
                }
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
                records.push(TriangleRecord { v: [a, b, c], material: m.material });
                tris.push(Triangle { v0: p0.into(), v1: p1.into(), v2: p2.into() });
            }
        }

        let mut build_time = Duration::default();
        let (bvh, positions, triangles) = if tris.is_empty() {
            (None, Vec::new(), Vec::new())
        } else {
            let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut build_time);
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
        };
        Self {
            bvh,
            positions,
            triangles,
            normals,
            uvs,
            tangents,
            uvs1,
            colors,
            bounds: (lo, hi),
            build_time,
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// True when the scene has no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// World-space vertices of triangle `i` (BVH order).
    #[inline]
    pub fn triangle_positions(&self, i: u32) -> [Vec3; 3] {
        self.positions[i as usize]
    }

    /// Closest hit along `ray` with `0 < t < ray.t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<SurfaceHit> {
        let bvh = self.bvh.as_ref()?;
        let (sheared, bray) = prepare_ray(ray);
        let mut hit = RayHit::none();
        let mut best_b = [0.0f32; 3];
        let found = bvh.ray_traverse(bray, &mut hit, |r, id| {
            let [v0, v1, v2] = self.positions[id];
            match sheared.intersect(v0, v1, v2, r.tmax) {
                Some(h) => {
                    best_b = h.b;
                    h.t
                }
                None => f32::INFINITY,
            }
        });
        // `best_b` is written for every accepted candidate; the traversal only ever
        // accepts a candidate closer than the current best, so the last write is the
        // closest hit.
        found.then_some(SurfaceHit { t: hit.t, triangle: hit.primitive_id, b: best_b })
    }

    /// True when nothing blocks `ray` over `0 < t < ray.t_max`.
    #[inline]
    pub fn unoccluded(&self, ray: &Ray) -> bool {
        let Some(bvh) = self.bvh.as_ref() else { return true };
        let (sheared, bray) = prepare_ray(ray);
        bvh.ray_traverse_miss(bray, |r, id| {
            let [v0, v1, v2] = self.positions[id];
            sheared.intersect(v0, v1, v2, r.tmax).map_or(f32::INFINITY, |h| h.t)
        })
    }

    /// Interpolated geometry at a hit.
    #[inline]
    pub fn surface(&self, hit: &SurfaceHit) -> SurfaceGeometry {
        self.surface_at(hit.triangle, hit.b)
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
        let lerp2 = |a: &[Vec2]| match (a.get(i0), a.get(i1), a.get(i2)) {
            (Some(&a0), Some(&a1), Some(&a2)) => a0 * b[0] + a1 * b[1] + a2 * b[2],
            _ => Vec2::ZERO,
        };
        let uv1 = lerp2(&self.uvs1);
        let color = match (self.colors.get(i0), self.colors.get(i1), self.colors.get(i2)) {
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
            uvs1: vec![],
            colors: vec![],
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
                uvs1: vec![],
                colors: vec![],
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
