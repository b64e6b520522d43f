//! The physical sky's fast table against its brute-force reference (the spectral Monte Carlo
//! path tracer of `brume::sky::atmosphere::reference`), per direction and wavelength.
//!
//! Run: `cargo run --release --example atmosphere_reference [PATHS] [ALBEDO]` (default
//! 400 000 paths per value and ground albedo 0.3; about a minute on 2 cores). Prints a Markdown table: table radiance (the
//! 256×128 `SkyTable` as renders use it), the direct march at the same band wavelength,
//! the reference mean ± standard error, the relative differences, and the share of the
//! direct march's radiance that comes from Hillaire's multiple-scattering term.

use brume::sky::atmosphere::{
    ATMOSPHERE_BAND_NM, Atmosphere, PhysicalSky, ReferenceSettings, reference_radiance,
};
use brume::sky::{SkyModel, SkyTable, sun_direction_from_angles};
use brume::spectral::SampledWavelengths;

fn main() {
    let paths: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(400_000);
    let albedo: f32 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let atm = Atmosphere::earth().with_ground_albedo(albedo);
    println!(
        "| sun elev. | view (elev., azim.) | λ nm | table | direct | reference ± s.e. | table/ref − 1 | direct/ref − 1 | multiple-scattering share |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let base = PhysicalSky::new(&atm, glam::Vec3::Y);
    for sun_e in [45.0f32, 10.0] {
        let sun = sun_direction_from_angles(sun_e, 0.0);
        let sky = base.with_sun(sun);
        let model = SkyModel::Physical(sky.clone());
        let table = SkyTable::new(&model, SkyTable::DEFAULT_WIDTH, SkyTable::DEFAULT_HEIGHT);
        for (ve, va) in [(90.0f32, 0.0f32), (5.0, 90.0), (5.0, 180.0), (30.0, 0.0), (60.0, 180.0)] {
            let w = sun_direction_from_angles(ve, va);
            for b in [3usize, 6, 11] {
                let l = ATMOSPHERE_BAND_NM[b];
                let lam = SampledWavelengths::sample_uniform(((l - 360.0) / 470.0).min(0.999_999));
                let t = table.radiance(w, &lam).0[0] as f64;
                let d = sky.band_radiance(w)[b] as f64;
                let single = sky.band_radiance_single_scattering(w)[b] as f64;
                let settings = ReferenceSettings { paths, seed: 7, ..Default::default() };
                let r = reference_radiance(&atm, sun, w, l, &settings);
                println!(
                    "| {sun_e}° | ({ve}°, {va}°) | {l:.1} | {t:.5} | {d:.5} | {:.5} ± {:.5} | {:+.2} % | {:+.2} % | {:.0} % |",
                    r.mean,
                    r.std_error,
                    100.0 * (t / r.mean - 1.0),
                    100.0 * (d / r.mean - 1.0),
                    100.0 * (1.0 - single / d)
                );
            }
        }
    }
}
