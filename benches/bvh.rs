//! BVH benchmarks: build time for 1 M triangles, and closest-hit throughput of brume's
//! packed scene (watertight test, BVH-ordered triangles) against bare obvhs
//! (its own Möller–Trumbore test through `primitive_indices`) on the same rays.
//!
//! Run: `cargo bench --bench bvh`. Results are recorded in `docs/performance.md`.

use std::sync::{Arc, LazyLock};
use std::time::Duration;

use brume::accel::{Placement, SceneGeometry};
use brume::geometry::Ray;
use brume::scene::MeshData;
use divan::{Bencher, counter::ItemsCount};
use glam::{Mat4, Vec3, Vec3A};
use obvhs::{
    BvhBuildParams, cwbvh::builder::build_cwbvh_from_tris, ray::RayHit, triangle::Triangle,
};

mod common;

fn main() {
    divan::main();
}

/// A rolling terrain of `n × n` quads (2 n² triangles) over 100 m × 100 m.
fn terrain(n: u32) -> MeshData {
    let mut positions = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for j in 0..=n {
        for i in 0..=n {
            let (x, z) = (i as f32 / n as f32 * 100.0 - 50.0, j as f32 / n as f32 * 100.0 - 50.0);
            let y = 3.0 * (x * 0.11).sin() * (z * 0.07).cos() + 0.5 * (x * 0.9 + z * 1.3).sin();
            positions.push(Vec3::new(x, y, z));
        }
    }
    common::grid_mesh("terrain", positions, n + 1, n + 1)
}

/// 707² quads ≈ 1.0 M triangles.
const N: u32 = 707;

static MESH: LazyLock<Arc<MeshData>> = LazyLock::new(|| Arc::new(terrain(N)));

static SCENE: LazyLock<SceneGeometry> = LazyLock::new(|| {
    SceneGeometry::build(&[Placement { mesh: MESH.clone(), transform: Mat4::IDENTITY }])
});

static RAYS: LazyLock<Vec<Ray>> = LazyLock::new(|| {
    // Incoherent rays: random origins above the terrain, random downward-ish directions.
    let mut rnd = common::xorshift(0x1234_5678_9abc_def0);
    (0..100_000)
        .map(|_| {
            let o = Vec3::new(rnd() * 100.0 - 50.0, 5.0 + rnd() * 10.0, rnd() * 100.0 - 50.0);
            let d = Vec3::new(rnd() - 0.5, -rnd(), rnd() - 0.5).normalize_or(-Vec3::Y);
            Ray::new(o, d)
        })
        .collect()
});

/// The mesh's triangles as obvhs' own `Triangle`s, in index order.
fn obvhs_triangles(m: &MeshData) -> Vec<Triangle> {
    m.indices
        .chunks_exact(3)
        .map(|t| Triangle {
            v0: m.positions[t[0] as usize].into(),
            v1: m.positions[t[1] as usize].into(),
            v2: m.positions[t[2] as usize].into(),
        })
        .collect()
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn build_1m_triangles_brume(b: Bencher) {
    let mesh = MESH.clone();
    b.counter(ItemsCount::new(mesh.triangle_count())).bench(|| {
        SceneGeometry::build(&[Placement { mesh: mesh.clone(), transform: Mat4::IDENTITY }])
    });
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn build_1m_triangles_bare_obvhs(b: Bencher) {
    let tris = obvhs_triangles(&MESH);
    b.counter(ItemsCount::new(tris.len())).bench(|| {
        build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut Duration::default())
    });
}

#[divan::bench(sample_count = 10)]
fn closest_hit_brume(b: Bencher) {
    let scene = &*SCENE;
    let rays = &*RAYS;
    b.counter(ItemsCount::new(rays.len())).bench(|| {
        let mut hits = 0u32;
        for r in rays {
            hits += scene.intersect(r).is_some() as u32;
        }
        hits
    });
}

#[divan::bench(sample_count = 10)]
fn closest_hit_bare_obvhs(b: Bencher) {
    let tris = obvhs_triangles(&MESH);
    let bvh =
        build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut Duration::default());
    let rays: Vec<obvhs::ray::Ray> =
        RAYS.iter().map(|r| obvhs::ray::Ray::new_inf(Vec3A::from(r.o), Vec3A::from(r.d))).collect();
    b.counter(ItemsCount::new(rays.len())).bench(|| {
        let mut hits = 0u32;
        for r in &rays {
            let mut hit = RayHit::none();
            hits += bvh.ray_traverse(*r, &mut hit, |ray, id| {
                tris[bvh.primitive_indices[id] as usize].intersect(ray)
            }) as u32;
        }
        hits
    });
}

#[divan::bench(sample_count = 10)]
fn shadow_rays_brume(b: Bencher) {
    let scene = &*SCENE;
    let rays = &*RAYS;
    b.counter(ItemsCount::new(rays.len())).bench(|| {
        let mut free = 0u32;
        for r in rays {
            free += scene.unoccluded(r) as u32;
        }
        free
    });
}
