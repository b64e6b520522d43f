//! Instancing: shared meshes are stored once and traced through a two-level BVH. Memory
//! (counts), ray-for-ray agreement with the flattened scene, no self-reintersection through
//! instance transforms, light sampling of instanced emitters, and renders (surfaces, glass
//! with interior media) that agree with the flattened scene.

mod common;

use std::sync::Arc;

use brume::accel::{Instancing, NO_INSTANCE, Placement, SceneGeometry};
use brume::app::{Geometry, Lights, RenderSettings, Renderer};
use brume::camera::Camera;
use brume::geometry::{Ray, spawn_ray};
use brume::lights::{LightContext, LightSet};
use brume::material::{EmissiveUnits, MaterialTable};
use brume::scene::{LoadedScene, Material, MeshData, MeshInstance};
use brume::spectral::SampledWavelengths;
use brume::testing::Pcg32;
use brume::testing::render::TestRender;
use common::scenes::*;
use glam::{Mat4, Quat, Vec2, Vec3};

/// The toolkit's `Pcg32` with the draws the placements use, in [0, 1).
struct Rng(Pcg32);
impl Rng {
    fn new(seed: u64) -> Self {
        Self(Pcg32::new(seed, 0))
    }
    fn next(&mut self) -> f32 {
        self.0.next_f32()
    }
    fn vec(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next())
    }
}

/// `n` placements of `mesh` on a grid, each rotated and scaled differently; every fifth
/// one mirrored (negative x scale), every seventh one scaled non-uniformly.
fn grid_placements(mesh: &Arc<MeshData>, n: usize, spacing: f32) -> Vec<Placement> {
    let side = (n as f32).sqrt().ceil() as usize;
    (0..n)
        .map(|i| {
            let (x, z) = ((i % side) as f32, (i / side) as f32);
            let rot = Quat::from_euler(glam::EulerRot::YXZ, i as f32 * 0.7, i as f32 * 0.3, 0.1);
            let mut scale = Vec3::splat(0.6 + 0.05 * (i % 7) as f32);
            if i % 5 == 0 {
                scale.x = -scale.x;
            }
            if i % 7 == 0 {
                scale *= Vec3::new(1.0, 1.6, 0.7);
            }
            Placement {
                mesh: Arc::clone(mesh),
                transform: Mat4::from_scale_rotation_translation(
                    scale,
                    rot,
                    Vec3::new(x * spacing, 0.3 * (i % 3) as f32, z * spacing),
                ),
            }
        })
        .collect()
}

/// The acceptance test: 1000 instances of a mesh cost about one mesh of triangle
/// memory. Counts, not timings: the stored triangles are one copy, and the whole structure
/// is the one mesh plus a fixed per-instance overhead.
#[test]
fn thousand_instances_store_one_mesh() {
    let mesh = Arc::new(flat_sphere(1.0, 16, 32, 0));
    let tris = mesh.triangle_count();
    assert!(tris >= 960, "test mesh has {tris} triangles");
    let one = SceneGeometry::build(&grid_placements(&mesh, 1, 3.0));
    let placements = grid_placements(&mesh, 1000, 3.0);
    let inst = SceneGeometry::build_with(&placements, &[], Instancing::On);
    let flat = SceneGeometry::build_with(&placements, &[], Instancing::Off);

    assert_eq!(inst.instance_count(), 1000);
    assert_eq!(inst.prototype_count(), 1);
    assert_eq!(inst.stored_triangle_count(), tris, "one stored copy");
    assert_eq!(inst.triangle_count(), 1000 * tris, "every instance is drawn");
    assert_eq!(flat.instance_count(), 0);
    // The UV sphere's south-pole fan has slivers of area ~1e-15 m² (sin π ≠ 0 in f32) that
    // some transforms round to zero area; the flattened build drops those, at most one
    // ring (32 triangles) per copy.
    let stored = flat.stored_triangle_count();
    assert!(stored <= 1000 * tris && stored >= 1000 * (tris - 32), "flattened {stored}");
    assert_eq!(inst.bounds, flat.bounds, "exact instance boxes give the flattened bounds");

    // One mesh, plus per instance its transforms (~100 B) and its share of the top-level
    // BVH (< 100 B): 256 B per instance is a generous ceiling that a per-instance copy of
    // even one triangle's attributes would not break, but a copy of the mesh would.
    let (m_one, m_inst, m_flat) = (one.memory_bytes(), inst.memory_bytes(), flat.memory_bytes());
    eprintln!("memory: one mesh {m_one} B, 1000 instances {m_inst} B, flattened {m_flat} B");
    assert!(m_inst <= m_one + 1000 * 256, "instanced {m_inst} B vs one mesh {m_one} B");
    assert!(m_flat > 900 * m_one, "flattened {m_flat} B: about 1000 copies of {m_one} B");
}

/// `On` instances every mesh placed at least twice, however small, and never a mesh placed
/// once; `Off` instances nothing.
#[test]
fn instancing_modes() {
    let small = Arc::new(MeshData { material: 0, ..brume::scene::primitives::box_mesh(Vec3::ONE) });
    let big = Arc::new(flat_sphere(1.0, 8, 16, 0));
    let mut placements = grid_placements(&small, 4, 3.0);
    placements.extend(grid_placements(&big, 3, 3.0));
    placements
        .push(Placement { mesh: Arc::new(flat_sphere(1.0, 8, 16, 0)), transform: Mat4::IDENTITY });
    let build = |mode| SceneGeometry::build_with(&placements, &[], mode);
    let on = build(Instancing::On);
    assert_eq!((on.instance_count(), on.prototype_count()), (7, 2));
    let off = build(Instancing::Off);
    assert_eq!(off.instance_count(), 0);
}

/// Every ray gives the same answer against the instanced and the flattened scene: hit or
/// miss, distance, and the surface (position, normals, UV, mirrored instances' winding).
///
/// Run with and without vertex normals: without them the geometric normal is the only
/// normal, so a mirrored instance's winding must come out as the flattened copy's.
#[test]
fn instanced_rays_match_flattened() {
    for with_normals in [true, false] {
        let mut mesh = flat_sphere(1.0, 12, 24, 0);
        for (i, uv) in mesh.uvs.iter_mut().enumerate() {
            *uv = Vec2::new((i % 17) as f32 / 17.0, (i % 5) as f32 / 5.0);
        }
        if !with_normals {
            mesh.normals.clear();
        }
        rays_match_flattened(Arc::new(mesh));
    }
}

fn rays_match_flattened(mesh: Arc<MeshData>) {
    let placements = grid_placements(&mesh, 100, 2.0);
    let inst = SceneGeometry::build_with(&placements, &[], Instancing::On);
    let flat = SceneGeometry::build_with(&placements, &[], Instancing::Off);
    assert_eq!(inst.instance_count(), 100);
    let (lo, hi) = flat.bounds;
    let mut rng = Rng::new(0x2545F4914F6CDD1D);
    let (mut hits, mut disagree) = (0usize, 0usize);
    let n = 20_000;
    for _ in 0..n {
        let o = lo - Vec3::splat(1.0) + rng.vec() * (hi - lo + Vec3::splat(2.0));
        let target = lo + rng.vec() * (hi - lo);
        let ray = Ray::new(o, (target - o).normalize());
        let (a, b) = (inst.intersect(&ray), flat.intersect(&ray));
        assert_eq!(inst.unoccluded(&ray), a.is_none(), "any-hit agrees with closest hit");
        match (a, b) {
            (Some(a), Some(b)) => {
                hits += 1;
                assert_ne!(a.inst, NO_INSTANCE);
                // The same point through a transform: t agrees to float rounding of the
                // transforms (~1e-6 relative); 1e-4 leaves room for grazing hits.
                if (a.t - b.t).abs() > 1e-4 * b.t.max(1.0) {
                    disagree += 1;
                    continue;
                }
                let (sa, sb) = (inst.surface(&a), flat.surface(&b));
                // Both surfaces come from the same world vertices (one transformed per hit,
                // one at build), so they differ by f32 rounding only: ~1e-6 m on this ~20 m
                // grid, 1e-4 in normals and relative area. The bounds are 100–1000× that, and
                // a wrong transform, winding or attribute index misses them by far more
                // (normals flip, UVs jump by ≥ 1/17).
                assert!((sa.p - sb.p).length() < 1e-3, "p {:?} vs {:?}", sa.p, sb.p);
                assert!(sa.ng.dot(sb.ng) > 0.9999, "ng {:?} vs {:?}", sa.ng, sb.ng);
                assert!(sa.ns.dot(sb.ns) > 0.9999, "ns {:?} vs {:?}", sa.ns, sb.ns);
                assert!((sa.uv - sb.uv).length() < 1e-3, "uv {:?} vs {:?}", sa.uv, sb.uv);
                assert!((sa.area - sb.area).abs() < 1e-4 * sb.area, "area");
                assert_eq!(sa.material, sb.material);
            }
            (None, None) => {}
            _ => disagree += 1,
        }
    }
    eprintln!("{hits} hits of {n} rays, {disagree} disagreements");
    assert!(hits > n / 4, "the rays mostly hit: {hits}");
    // Both traversals are watertight, but a ray carried into local space is a slightly
    // different ray, so a ray through a shared edge or a silhouette may go either way.
    // Those are a tiny fraction; a wrong transform or hit bookkeeping fails most rays.
    assert!(disagree <= n / 1000, "{disagree} rays disagree");
}

/// pbrt-style reintersection test through instance transforms: rays leaving an instanced
/// triangle never hit it again, from 1e-3 to 1e6 m (translation and scale both grow).
#[test]
fn spawned_rays_do_not_reintersect_instances_across_magnitudes() {
    let mut rng = Rng::new(0x9E3779B97F4A7C15);
    for exp in -3..=6 {
        let s = 10f32.powi(exp);
        let mesh = Arc::new(MeshData {
            name: "tri".into(),
            positions: vec![rng.vec(), rng.vec(), rng.vec()],
            indices: vec![0, 1, 2],
            ..MeshData::default()
        });
        let placements: Vec<Placement> = (0..2)
            .map(|k| Placement {
                mesh: Arc::clone(&mesh),
                transform: Mat4::from_scale_rotation_translation(
                    Vec3::new(s, -1.3 * s, 0.8 * s),
                    Quat::from_euler(glam::EulerRot::XYZ, 0.4 + k as f32, 1.1, -0.3),
                    (rng.vec() + Vec3::splat(k as f32 * 3.0)) * s,
                ),
            })
            .collect();
        let g = SceneGeometry::build_with(&placements, &[], Instancing::On);
        if g.is_empty() {
            continue;
        }
        assert_eq!(g.instance_count(), 2);
        for _ in 0..2000 {
            let inst = (rng.next() * 2.0) as u32 % 2;
            let (u, v) = (rng.next(), rng.next());
            let b = if u + v > 1.0 { [u + v - 1.0, 1.0 - u, 1.0 - v] } else { [1.0 - u - v, u, v] };
            let sg = g.surface_at(inst, 0, b);
            let d = (rng.vec() - Vec3::splat(0.5)).normalize_or(Vec3::Y);
            let r = spawn_ray(sg.p, sg.p_error, sg.ng, d);
            if let Some(h) = g.intersect(&r) {
                assert!(
                    h.inst != inst,
                    "re-hit instance {inst} at scale {s}, t = {}, b = {b:?}, d = {d:?}",
                    h.t
                );
            }
        }
    }
}

/// Instanced emissive meshes are lights: one light per instance triangle, sampled points
/// lie on the right instance, and the pdf MIS uses for a BSDF hit on that instance equals
/// the sampling pdf (a wrong instance → light index map breaks both).
#[test]
fn instanced_emitters_are_light_sampled_consistently() {
    let mesh = Arc::new(flat_sphere(0.3, 8, 16, 1));
    let tris = mesh.triangle_count();
    let placements = grid_placements(&mesh, 3, 1.5);
    let g = SceneGeometry::build_with(&placements, &[], Instancing::On);
    assert_eq!(g.instance_count(), 3);
    let materials =
        MaterialTable::new(vec![lambert([0.5; 3]), lamp(100.0)], vec![], EmissiveUnits::Nits);
    let set = LightSet::build(&[], &g, &materials, None, None);
    assert_eq!(set.emissive_triangle_count(), 3 * tris);
    let lambda = SampledWavelengths::sample_visible(0.37);
    let p = Vec3::new(1.5, 3.0, -2.0);
    let mut rng = Rng::new(7);
    let mut checked = 0;
    for _ in 0..4000 {
        let Some(ls) = set.sample(
            &LightContext::medium(p),
            rng.next(),
            Vec2::new(rng.next(), rng.next()),
            &lambda,
            &g,
            &materials,
        ) else {
            continue;
        };
        let Some(h) = g.intersect(&Ray::new(p, ls.wi)) else { continue };
        let sg = g.surface(&h);
        // The sampled point may be hidden behind another triangle of the same closed
        // mesh or another instance; compare where the ray reaches the emitter first.
        let pdf = set.emitter_pdf(&h, &g, &LightContext::medium(p), &sg);
        assert!(h.inst != NO_INSTANCE && pdf > 0.0, "hit an emitter instance");
        if let brume::lights::ShadowTarget::Surface { p: q, .. } = ls.target
            && (q - sg.p).length() < 1e-4
        {
            assert!(
                // The same formula at two points ≤ 1e-4 m apart on a 0.3 m sphere (the sample
                // and its re-intersection): 1e-3 relative covers the rounding; a wrong
                // instance → light map gives another triangle's area and selection pmf.
                (pdf - ls.pdf).abs() <= 1e-3 * ls.pdf,
                "MIS pdf {pdf} vs sampling pdf {} on instance {}",
                ls.pdf,
                h.inst
            );
            checked += 1;
        }
    }
    assert!(checked > 1000, "only {checked} samples were visible");
}

fn render(
    scene: &LoadedScene,
    camera: &Camera,
    instancing: Instancing,
    seed: u64,
    spp: u32,
) -> Vec<f64> {
    let settings = RenderSettings {
        width: 32,
        height: 24,
        spp,
        max_depth: 8,
        seed,
        instancing,
        ..Default::default()
    };
    TestRender::new(settings)
        .camera(camera.clone())
        .run_with(scene.clone(), |r| {
            let g = &r.world().resource::<Geometry>().0;
            assert_eq!(g.instance_count() > 0, instancing != Instancing::Off);
        })
        .luminances()
}

/// Two independent renders (own seeds) of the instanced and the flattened scene agree:
/// their per-pixel differences average to zero within 4 standard errors.
fn assert_renders_agree(name: &str, scene: &LoadedScene, camera: &Camera, spp: u32) {
    let a = render(scene, camera, Instancing::On, 11, spp);
    let b = render(scene, camera, Instancing::Off, 12, spp);
    let diff: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
    let (ma, _) = mean_and_se(&a);
    let (mb, _) = mean_and_se(&b);
    let (d, se) = mean_and_se(&diff);
    eprintln!("{name}: instanced {ma:.5}, flattened {mb:.5}, difference {d:.2e} ± {se:.1e}");
    assert!(ma > 0.0, "{name}: the image is lit");
    // Pixels are independent, so the mean difference has this standard error: 4 se is a
    // false failure once in 16 000 runs, while a missing instance or a wrong transform moves
    // the mean by far more (and the noise bound makes that a ≤ 2 % test).
    assert!(d.abs() < 4.0 * se, "{name}: {ma} vs {mb}, {:.1} se apart", d.abs() / se);
    assert!(se < 0.005 * ma, "{name}: noise {se} too large for the comparison");
}

fn instances_on_floor(mesh: MeshData, n: usize, materials: Vec<Material>) -> LoadedScene {
    let mesh = Arc::new(mesh);
    let mut scene = LoadedScene { materials, ..Default::default() };
    scene.meshes.push(MeshInstance {
        mesh: Arc::new(ground_quad(10.0, 0)),
        transform: Mat4::IDENTITY,
        node_name: "floor".into(),
        extras: None,
    });
    for (i, p) in grid_placements(&mesh, n, 1.2).into_iter().enumerate() {
        let t = Mat4::from_translation(Vec3::new(-1.8, 0.6, -1.8)) * p.transform;
        scene.meshes.push(MeshInstance {
            mesh: Arc::clone(&p.mesh),
            transform: t,
            node_name: format!("copy{i}"),
            extras: None,
        });
    }
    scene
}

/// Diffuse copies on a floor under the default sun, and instanced emitters lighting it.
#[test]
fn instanced_scenes_render_like_flattened() {
    let camera = Camera::look_at(Vec3::new(0.0, 3.0, 5.0), Vec3::ZERO, Vec3::Y, 0.9);
    let diffuse = instances_on_floor(
        flat_sphere(0.4, 8, 16, 1),
        16,
        vec![lambert([0.6; 3]), lambert([0.8, 0.3, 0.2])],
    );
    assert_renders_agree("diffuse copies", &diffuse, &camera, 64);
    let lamps =
        instances_on_floor(flat_sphere(0.2, 8, 16, 1), 9, vec![lambert([0.6; 3]), lamp(5.0e4)]);
    assert_renders_agree("instanced lamps", &lamps, &camera, 384);
}

/// Glass copies with absorbing interiors (KHR_materials_volume: a medium bounded by each
/// instance's mesh) render the same instanced and flattened.
#[test]
fn instanced_glass_with_interior_media_renders_like_flattened() {
    let glass = Material {
        name: "glass".into(),
        base_color: [1.0; 4],
        metallic: 0.0,
        roughness: 0.0,
        transmission: 1.0,
        ior: 1.5,
        ..Material::default()
    };
    let mut scene =
        instances_on_floor(flat_sphere(0.5, 8, 16, 1), 4, vec![lambert([0.7; 3]), glass]);
    let media: Vec<_> = scene.meshes[1..]
        .iter()
        .map(|m| {
            brume::scene::medium::volume_medium(
                format!("{} interior", m.node_name),
                [0.2, 1.5, 3.0],
                Arc::clone(&m.mesh),
                m.transform,
            )
        })
        .collect();
    scene.media.extend(media);
    let camera = Camera::look_at(Vec3::new(0.0, 2.5, 4.0), Vec3::new(0.0, 0.3, 0.0), Vec3::Y, 0.9);
    assert_renders_agree("glass copies", &scene, &camera, 96);
}

/// `Lights` of a rendered instanced scene counts every instance's emitters.
#[test]
fn renderer_builds_lights_for_instanced_emitters() {
    let mesh = flat_sphere(0.2, 8, 16, 1);
    let tris = mesh.triangle_count();
    let scene = instances_on_floor(mesh, 4, vec![lambert([0.6; 3]), lamp(50.0)]);
    let mut r = Renderer::new(RenderSettings { width: 8, height: 8, spp: 1, ..Default::default() });
    r.set_scene(scene);
    r.prepare().expect("prepare");
    assert_eq!(r.world().resource::<Geometry>().0.instance_count(), 4);
    assert_eq!(r.world().resource::<Lights>().0.emissive_triangle_count(), 4 * tris);
}
