//! Rendering throughput: samples per second on the Cornell box and DamagedHelmet
//! (from ../shared/assets; skipped when absent), and 1- vs 2-thread scaling, at
//! 256×256 and 8 spp per measurement.
//!
//! Run: `cargo bench --bench render`. Results are recorded in the README.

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
    let loaded = brume::scene::load_asset(&path).expect("asset loads");
    // Load and Build happen in the untimed input stage: only the Render passes are timed.
    b.counter(ItemsCount::new((W * H * SPP) as usize))
        .with_inputs(|| {
            let mut r = Renderer::new(RenderSettings {
                width: W,
                height: H,
                spp: SPP,
                threads,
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
