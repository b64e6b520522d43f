//! Height field vs the same terrain as triangles: build time, memory and closest-hit
//! throughput. The terrain is the SRTM tile N48E009 (1201² samples, ../shared) when present,
//! else a synthetic 1201² terrain of the same size, so the bench runs anywhere.
//!
//! Run: `cargo bench --bench heightfield` (a few samples: the triangle build is seconds).
//! The memory figures are printed once (bytes from element counts,
//! `SceneGeometry::memory_bytes`). Results are recorded in `docs/performance.md`.

use std::path::Path;
use std::sync::{Arc, LazyLock};

use brume::accel::{Placement, SceneGeometry};
use brume::geometry::Ray;
use brume::scene::{HeightMap, MeshData, ShapeInstance, ShapeKind};
use divan::{Bencher, counter::ItemsCount};
use glam::{Mat4, Vec2, Vec3};

mod common;

fn main() {
    let (hf, mesh) = (&*HF, &*MESH);
    println!(
        "terrain {}: height field {} bytes; as {} triangles {} bytes ({:.1}×)",
        *SOURCE,
        hf.memory_bytes(),
        mesh.triangle_count(),
        mesh.memory_bytes(),
        mesh.memory_bytes() as f64 / hf.memory_bytes() as f64
    );
    divan::main();
}

/// World extent of the tile: 1° of longitude at 48.5° N × 1° of latitude, m.
const SIZE: Vec2 = Vec2::new(73_700.0, 111_200.0);

static SOURCE: LazyLock<String> = LazyLock::new(|| {
    if tile_path().is_file() { "SRTM N48E009".into() } else { "synthetic 1201²".into() }
});

fn tile_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/heightmap/srtm3/N48E009.hgt")
}

static MAP: LazyLock<Arc<HeightMap>> = LazyLock::new(|| {
    if let Ok(m) = brume::scene::heightmap::load_heightmap(&tile_path()) {
        return Arc::new(m);
    }
    let n = 1201u32;
    let mut samples = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 * 0.02, j as f32 * 0.02);
            samples.push(400.0 + 250.0 * x.sin() * z.cos() + 40.0 * (3.1 * x + 2.3 * z).sin());
        }
    }
    Arc::new(HeightMap { nx: n, nz: n, samples, voids_filled: 0 })
});

fn hf_instance() -> ShapeInstance {
    ShapeInstance {
        kind: ShapeKind::HeightField { map: MAP.clone(), size_m: SIZE, height_scale: 1.0 },
        transform: Mat4::IDENTITY,
        material: 0,
        uv_scale: 1.0,
        name: "terrain".into(),
    }
}

/// The same grid as a mesh: vertex (i, j) at the height field's vertex position, the same
/// two triangles per cell.
fn terrain_mesh() -> MeshData {
    let m = &*MAP;
    let (nx, nz) = (m.nx, m.nz);
    let step = SIZE / Vec2::new((nx - 1) as f32, (nz - 1) as f32);
    let mut positions = Vec::with_capacity((nx * nz) as usize);
    for j in 0..nz {
        for i in 0..nx {
            positions.push(Vec3::new(
                -0.5 * SIZE.x + i as f32 * step.x,
                m.samples[(j * nx + i) as usize],
                -0.5 * SIZE.y + j as f32 * step.y,
            ));
        }
    }
    common::grid_mesh("terrain", positions, nx, nz)
}

static MESH_DATA: LazyLock<Arc<MeshData>> = LazyLock::new(|| Arc::new(terrain_mesh()));
static HF: LazyLock<SceneGeometry> =
    LazyLock::new(|| SceneGeometry::build_scene(&[], &[hf_instance()]));
static MESH: LazyLock<SceneGeometry> = LazyLock::new(|| {
    SceneGeometry::build(&[Placement { mesh: MESH_DATA.clone(), transform: Mat4::IDENTITY }])
});

/// Incoherent rays from 2 km above random points, towards random points of the tile.
static RAYS: LazyLock<Vec<Ray>> = LazyLock::new(|| {
    let mut rnd = common::xorshift(0x1234_5678_9abc_def0);
    (0..20_000)
        .map(|_| {
            let o = Vec3::new((rnd() - 0.5) * SIZE.x, 2_000.0, (rnd() - 0.5) * SIZE.y);
            let t = Vec3::new((rnd() - 0.5) * SIZE.x, 0.0, (rnd() - 0.5) * SIZE.y);
            Ray::new(o, (t - o).normalize())
        })
        .collect()
});

#[divan::bench(sample_count = 3, sample_size = 1)]
fn build_heightfield(b: Bencher) {
    b.bench(|| SceneGeometry::build_scene(&[], &[hf_instance()]));
}

#[divan::bench(sample_count = 2, sample_size = 1)]
fn build_triangles(b: Bencher) {
    let mesh = MESH_DATA.clone();
    b.bench(|| {
        SceneGeometry::build(&[Placement { mesh: mesh.clone(), transform: Mat4::IDENTITY }])
    });
}

#[divan::bench(sample_count = 5)]
fn closest_hit_heightfield(b: Bencher) {
    let (g, rays) = (&*HF, &*RAYS);
    b.counter(ItemsCount::new(rays.len()))
        .bench(|| rays.iter().filter(|r| g.intersect(r).is_some()).count());
}

#[divan::bench(sample_count = 5)]
fn closest_hit_triangles(b: Bencher) {
    let (g, rays) = (&*MESH, &*RAYS);
    b.counter(ItemsCount::new(rays.len()))
        .bench(|| rays.iter().filter(|r| g.intersect(r).is_some()).count());
}
