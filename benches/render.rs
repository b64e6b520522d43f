//! Rendering throughput: samples per second on the Cornell box and DamagedHelmet
//! (from ../shared/assets; skipped when absent), and 1- vs 2-thread scaling, at
//! 256×256 and 8 spp per measurement.
//!
//! Run: `cargo bench --bench render`. Results are recorded in `docs/performance.md`.

use std::path::PathBuf;

use brume::app::{RenderSettings, Renderer};
use divan::{Bencher, counter::ItemsCount};

fn main() {
    divan::main();
}

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/assets").join(rel);
    p.exists().then_some(p)
}

const W: u32 = 256;
const H: u32 = 256;
const SPP: u32 = 8;

fn bench_scene(b: Bencher, rel: &str, threads: usize) {
    let Some(path) = shared(rel) else {
        eprintln!("skipping: {rel} not found (needs ../shared/assets)");
        return;
    };
    bench_path(b, &path, W, H, threads, brume::lights::LightSampler::default());
}

/// Render `path` at `w`×`h`, SPP samples; Load and Build happen in the untimed input
/// stage: only the Render passes are timed.
fn bench_path(
    b: Bencher,
    path: &std::path::Path,
    w: u32,
    h: u32,
    threads: usize,
    light_sampler: brume::lights::LightSampler,
) {
    let loaded = brume::scene::load_asset(path).expect("asset loads");
    b.counter(ItemsCount::new((w * h * SPP) as usize))
        .with_inputs(|| {
            let mut r = Renderer::new(RenderSettings {
                width: w,
                height: h,
                spp: SPP,
                threads,
                light_sampler,
                ..Default::default()
            });
            r.set_scene(loaded.clone());
            r.prepare().expect("prepare");
            r
        })
        .bench_local_values(|mut r| {
            while r.render_pass().expect("pass") {}
            r
        });
}

#[divan::bench(args = [1, 2], sample_count = 5, sample_size = 1)]
fn cornell_box(b: Bencher, threads: usize) {
    bench_scene(b, "obj/cornell-box/CornellBox-Original.obj", threads);
}

#[divan::bench(args = [1, 2], sample_count = 5, sample_size = 1)]
fn damaged_helmet(b: Bencher, threads: usize) {
    bench_scene(b, "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb", threads);
}

/// Per-sample cost of the light sampler (issue: the light BVH may cost no scene more than
/// 3 % per sample): the same scenes, one thread, with `bvh` (default) and `power`. The
/// Cornell box has two emissive triangles (a two-leaf BVH), DamagedHelmet one default sun
/// (the one-light path), fogfield a sun and sky in fog (infinite lights only).
#[divan::bench(args = ["bvh", "power"], sample_count = 7, sample_size = 1)]
fn light_sampler_cornell_box(b: Bencher, sampler: &str) {
    bench_sampler(b, "obj/cornell-box/CornellBox-Original.obj", sampler);
}

#[divan::bench(args = ["bvh", "power"], sample_count = 7, sample_size = 1)]
fn light_sampler_damaged_helmet(b: Bencher, sampler: &str) {
    bench_sampler(b, "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb", sampler);
}

#[divan::bench(args = ["bvh", "power"], sample_count = 7, sample_size = 1)]
fn light_sampler_fogfield(b: Bencher, sampler: &str) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/peers/scenes/fogfield.glb");
    if !p.exists() {
        eprintln!("skipping: fogfield.glb not found (needs ../shared/peers)");
        return;
    }
    bench_sampler_path(b, &p, sampler, 64, 36);
}

fn bench_sampler(b: Bencher, rel: &str, sampler: &str) {
    let Some(path) = shared(rel) else {
        eprintln!("skipping: {rel} not found (needs ../shared/assets)");
        return;
    };
    bench_sampler_path(b, &path, sampler, 128, 128);
}

fn bench_sampler_path(b: Bencher, path: &std::path::Path, sampler: &str, w: u32, h: u32) {
    let light_sampler = brume::lights::LightSampler::from_name(sampler).expect("sampler name");
    bench_path(b, path, w, h, 1, light_sampler);
}
