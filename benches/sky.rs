//! Sky benchmarks: radiance per direction from the analytic models against the stored
//! table (the seed's "stored sky data"), table build time per resolution, table sampling,
//! and lookups and table builds of lat-long environment maps. The error each table size
//! costs is measured in `tests/sky.rs` (`sky_table_reconstruction_error`) and tabulated in
//! `docs/sky.md`.
//!
//! The physical atmosphere: building its Hillaire tables (transmittance + multiple
//! scattering, per atmosphere) and the 256×128 sky table (one ray march per cell, per sun).
//!
//! Run: `cargo bench --bench sky`.

use std::sync::LazyLock;

use brume::sky::{Atmosphere, PhysicalSky, SkyModel, SkyModelKind, SkyParams, SkyTable};
use brume::spectral::{SampledSpectrum, SampledWavelengths};
use brume::testing::xorshift;
use divan::{Bencher, black_box, counter::ItemsCount};
use glam::{Vec2, Vec3};

fn main() {
    divan::main();
}

fn model(kind: &str) -> SkyModel {
    let model = match kind {
        "preetham" => SkyModelKind::Preetham,
        "physical" => SkyModelKind::Physical { turbidity: None },
        _ => SkyModelKind::HosekWilkie,
    };
    SkyParams {
        model,
        turbidity: 3.0,
        ground_albedo: 0.3,
        sun_elevation_deg: 20.0,
        ..SkyParams::default()
    }
    .build()
    .0
}

/// 4096 directions over the upper hemisphere and their wavelength sets.
static QUERIES: LazyLock<Vec<(Vec3, SampledWavelengths)>> = LazyLock::new(|| {
    let mut rnd = xorshift(0x2545_f491);
    (0..4096)
        .map(|_| {
            let (z, phi) = (rnd(), rnd() * std::f32::consts::TAU);
            let r = (1.0 - z * z).max(0.0).sqrt();
            (Vec3::new(r * phi.cos(), z, r * phi.sin()), SampledWavelengths::sample_visible(rnd()))
        })
        .collect()
});

/// Times `radiance` over [`QUERIES`], summing the average of each spectrum so that no
/// lookup is optimised away.
fn bench_radiance(
    b: Bencher,
    radiance: impl Fn(Vec3, &SampledWavelengths) -> SampledSpectrum + Sync,
) {
    let q = &*QUERIES;
    b.counter(ItemsCount::new(q.len())).bench(|| {
        let mut acc = 0.0f32;
        for (w, l) in q {
            acc += radiance(*w, l).average();
        }
        acc
    });
}

#[divan::bench(args = ["hosek-wilkie", "preetham"])]
fn analytic_radiance(b: Bencher, kind: &str) {
    let m = model(kind);
    bench_radiance(b, |w, l| m.radiance(w, l));
}

#[divan::bench(args = ["hosek-wilkie", "preetham", "physical"])]
fn table_radiance(b: Bencher, kind: &str) {
    let t = SkyTable::new(&model(kind), SkyTable::DEFAULT_WIDTH, SkyTable::DEFAULT_HEIGHT);
    bench_radiance(b, |w, l| t.radiance(w, l));
}

#[divan::bench(args = [(128, 64), (256, 128), (512, 256)], sample_count = 10)]
fn table_build_hosek(b: Bencher, size: (u32, u32)) {
    let m = model("hosek-wilkie");
    b.bench(|| SkyTable::new(black_box(&m), size.0, size.1));
}

#[divan::bench]
fn table_sample(b: Bencher) {
    let t =
        SkyTable::new(&model("hosek-wilkie"), SkyTable::DEFAULT_WIDTH, SkyTable::DEFAULT_HEIGHT);
    let q = &*QUERIES;
    b.counter(ItemsCount::new(q.len())).bench(|| {
        let mut acc = 0.0f32;
        for (i, (w, _)) in q.iter().enumerate() {
            let (d, pdf) =
                t.sample(Vec2::new(w.x.abs().fract(), (i as f32 + 0.5) / q.len() as f32));
            acc += d.y * pdf;
        }
        acc
    });
}

/// An environment map made from the Hošek–Wilkie sky (`brume sky` at `width`), rotated.
fn envmap(width: u32) -> SkyTable {
    let img = brume::sky::render_latlong(&model("hosek-wilkie"), None, width);
    let map = brume::sky::envmap::EnvMapImage {
        width: width as usize,
        height: width as usize / 2,
        rgb: img,
    };
    brume::sky::envmap::envmap_table(&map, 1.0, 30.0).expect("envmap").0
}

/// Radiance per direction from a lat-long environment map (RGB basis, rotation).
#[divan::bench]
fn envmap_radiance(b: Bencher) {
    let t = envmap(1024);
    bench_radiance(b, |w, l| t.radiance(w, l));
}

/// Building the table (gamut mapping, luminance, sampling CDFs) of a 2048 × 1024 map.
#[divan::bench(sample_count = 5)]
fn envmap_build_2048(b: Bencher) {
    let img = brume::sky::render_latlong(&model("hosek-wilkie"), None, 2048);
    let map = brume::sky::envmap::EnvMapImage { width: 2048, height: 1024, rgb: img };
    b.bench(|| brume::sky::envmap::envmap_table(black_box(&map), 1.0, 0.0));
}

/// The physical atmosphere's Hillaire tables (transmittance 256×64 + multiple scattering
/// 32×32×16 bands), built once per atmosphere.
#[divan::bench(sample_count = 5)]
fn physical_luts_build(b: Bencher) {
    let atm = Atmosphere::earth();
    b.bench(|| PhysicalSky::new(black_box(&atm), Vec3::Y));
}

/// The sky table of the physical sky for a new sun (tables reused): one 64-step march at 16
/// bands per cell above the horizon.
#[divan::bench(args = [(128, 64), (256, 128)], sample_count = 5)]
fn physical_sky_table_build(b: Bencher, size: (u32, u32)) {
    let sky = PhysicalSky::new(&Atmosphere::earth(), Vec3::Y);
    let m = SkyModel::Physical(sky.with_sun(Vec3::new(0.94, 0.34, 0.0)));
    b.bench(|| SkyTable::new(black_box(&m), size.0, size.1));
}
