//! Instancing: 1000 copies of a 2k-triangle mesh (a "forest" of rotated, scaled UV spheres
//! on a 32 × 32 grid), stored once under a two-level BVH vs flattened into one BVH of 2 M
//! triangles: build time, memory and closest-hit / any-hit throughput; and 1000 copies of a
//! 12-triangle box both ways (does instancing pay for small meshes?).
//!
//! Run: `cargo bench --bench instancing` (a few samples: the flattened build is seconds).
//! The memory figures are printed once (bytes from element counts,
//! `SceneGeometry::memory_bytes`). Results are recorded in `docs/performance.md`.
//!
//! Recorded (moved here from `src/accel/mod.rs`, where the reasoning stays): instancing was
//! faster per ray even for the 1000 well-separated 12-triangle boxes (1.3× the flattened
//! throughput), and slower (0.57×) for 1000 spheres packed so that ~7 overlap at a point —
//! the case `--instancing off` is for.

use std::sync::{Arc, LazyLock};

use brume::accel::{Instancing, Placement, SceneGeometry};
use brume::geometry::Ray;
use brume::scene::MeshData;
use brume::testing::xorshift;
use divan::{Bencher, counter::ItemsCount};
use glam::{Mat4, Quat, Vec2, Vec3};

const COPIES: usize = 1000;
const SPACING: f32 = 3.0;

fn main() {
    let (i, f) = (&*INSTANCED, &*FLAT);
    println!(
        "{} copies of {} triangles: instanced {} bytes ({} stored triangles), flattened {} bytes ({} triangles), {:.0}×",
        COPIES,
        MESH.triangle_count(),
        i.memory_bytes(),
        i.stored_triangle_count(),
        f.memory_bytes(),
        f.stored_triangle_count(),
        f.memory_bytes() as f64 / i.memory_bytes() as f64
    );
    divan::main();
}

/// A smooth UV sphere of 32 rings × 32 segments (2 048 triangles less the pole slivers).
fn sphere_mesh() -> MeshData {
    let (rings, segs) = (32u32, 32u32);
    let mut positions = Vec::new();
    for i in 0..=rings {
        for j in 0..=segs {
            let th = std::f32::consts::PI * i as f32 / rings as f32;
            let ph = std::f32::consts::TAU * j as f32 / segs as f32;
            positions.push(Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()));
        }
    }
    let mut indices = Vec::new();
    for i in 0..rings {
        for j in 0..segs {
            let a = i * (segs + 1) + j;
            let (b, c, d) = (a + segs + 1, a + segs + 2, a + 1);
            indices.extend([a, d, c, a, c, b]);
        }
    }
    let n = positions.len();
    MeshData {
        name: "tree".into(),
        normals: positions.clone(),
        positions,
        uvs: vec![Vec2::ZERO; n],
        tangents: vec![],
        uvs1: vec![],
        colors: vec![],
        indices,
        material: 0,
    }
}

static MESH: LazyLock<Arc<MeshData>> = LazyLock::new(|| Arc::new(sphere_mesh()));

/// A 12-triangle box: does instancing pay for meshes this small?
static BOX: LazyLock<Arc<MeshData>> =
    LazyLock::new(|| Arc::new(brume::scene::primitives::box_mesh(Vec3::new(1.5, 3.0, 1.5))));

fn placements() -> Vec<Placement> {
    placements_of(&MESH)
}

fn placements_of(mesh: &Arc<MeshData>) -> Vec<Placement> {
    (0..COPIES)
        .map(|k| {
            let (x, z) = ((k % 32) as f32, (k / 32) as f32);
            Placement {
                mesh: mesh.clone(),
                transform: Mat4::from_scale_rotation_translation(
                    Vec3::new(1.0, 1.5 + 0.1 * (k % 5) as f32, 1.0),
                    Quat::from_rotation_y(k as f32 * 0.37),
                    Vec3::new(x * SPACING, 1.5, z * SPACING),
                ),
            }
        })
        .collect()
}

static INSTANCED: LazyLock<SceneGeometry> =
    LazyLock::new(|| SceneGeometry::build_with(&placements(), &[], Instancing::On));
static FLAT: LazyLock<SceneGeometry> =
    LazyLock::new(|| SceneGeometry::build_with(&placements(), &[], Instancing::Off));
static BOX_INSTANCED: LazyLock<SceneGeometry> =
    LazyLock::new(|| SceneGeometry::build_with(&placements_of(&BOX), &[], Instancing::On));
static BOX_FLAT: LazyLock<SceneGeometry> =
    LazyLock::new(|| SceneGeometry::build_with(&placements_of(&BOX), &[], Instancing::Off));

/// Incoherent rays from 30 m above random points of the forest towards random points on the
/// ground (most hit a tree; the rest graze between them).
static RAYS: LazyLock<Vec<Ray>> = LazyLock::new(|| {
    let mut rnd = xorshift(0x1234_5678_9abc_def0);
    let extent = 32.0 * SPACING;
    (0..20_000)
        .map(|_| {
            let o = Vec3::new(rnd() * extent, 30.0, rnd() * extent);
            let t = Vec3::new(rnd() * extent, 0.0, rnd() * extent);
            Ray::new(o, (t - o).normalize())
        })
        .collect()
});

#[divan::bench(sample_count = 3, sample_size = 1)]
fn build_instanced(b: Bencher) {
    let p = placements();
    b.bench(|| SceneGeometry::build_with(&p, &[], Instancing::On));
}

#[divan::bench(sample_count = 2, sample_size = 1)]
fn build_flattened(b: Bencher) {
    let p = placements();
    b.bench(|| SceneGeometry::build_with(&p, &[], Instancing::Off));
}

/// The geometry a throughput bench traces.
fn scene(name: &str) -> &'static SceneGeometry {
    match name {
        "spheres instanced" => &INSTANCED,
        "spheres flattened" => &FLAT,
        "boxes instanced" => &BOX_INSTANCED,
        _ => &BOX_FLAT,
    }
}

const SCENES: [&str; 4] =
    ["spheres instanced", "spheres flattened", "boxes instanced", "boxes flattened"];

#[divan::bench(sample_count = 5, args = SCENES)]
fn closest_hit(b: Bencher, name: &str) {
    let (g, rays) = (scene(name), &*RAYS);
    b.counter(ItemsCount::new(rays.len()))
        .bench(|| rays.iter().filter(|r| g.intersect(r).is_some()).count());
}

#[divan::bench(sample_count = 5, args = SCENES)]
fn any_hit(b: Bencher, name: &str) {
    let (g, rays) = (scene(name), &*RAYS);
    b.counter(ItemsCount::new(rays.len()))
        .bench(|| rays.iter().filter(|r| g.unoccluded(r)).count());
}
