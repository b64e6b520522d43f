//! How far the analytic skies (Preetham 1999, Hošek–Wilkie 2012) are from the physical
//! atmosphere at the same turbidity (the physical model's aerosols from Preetham's
//! turbidity → Ångström β mapping, `Atmosphere::with_turbidity`), ground albedo 0.3.
//!
//! Run: `cargo run --release --example sky_compare` (a few seconds). Prints Markdown tables
//! of the relative luminance error `L_model/L_physical − 1` at the zenith, near the horizon
//! (elevation 3°, 90° in azimuth from the sun), at 90° from the sun (in the sun's vertical
//! plane, on the far side), and over the hemisphere (the solid-angle-weighted mean of
//! |error| and the ratio of horizontal diffuse illuminance).
//!
//! Luminance is the film's Y (`∫ L ȳ dλ / ∫ ȳ dλ`) of each model's own spectral basis; the
//! physical model is evaluated at its 16 band wavelengths (its direct march, no table).

use brume::sky::{SkyModel, SkyModelKind, SkyParams, sun_direction_from_angles};
use glam::Vec3;

fn luminance(m: &SkyModel, w: Vec3) -> f64 {
    let xyz = m.basis().channel_xyz();
    let wts = m.basis_weights(w);
    (0..m.basis().channels()).map(|c| (wts[c] * xyz[c].y) as f64).sum()
}

fn build(model: SkyModelKind, t: f32, e: f32) -> SkyModel {
    SkyParams {
        model,
        turbidity: t,
        ground_albedo: 0.3,
        sun_elevation_deg: e,
        ..Default::default()
    }
    .build()
    .0
}

fn main() {
    let elevations = [5.0f32, 20.0, 45.0, 70.0];
    // Hemisphere grid: 64 elevation rows × 128 azimuths (cell centres).
    let (nt, np) = (64usize, 128usize);
    for t in [2.0f32, 3.0, 5.0] {
        println!("\nTurbidity {t}, ground albedo 0.3 (error = model / physical − 1):\n");
        println!(
            "| sun elev. | model | zenith | horizon (3°, 90° az.) | 90° from sun | hemisphere mean abs. | diffuse E_h ratio |"
        );
        println!("|---|---|---|---|---|---|---|");
        for &e in &elevations {
            let phys = build(SkyModelKind::Physical { turbidity: Some(t) }, t, e);
            let dirs = [
                Vec3::Y,
                sun_direction_from_angles(3.0, 90.0),
                sun_direction_from_angles(90.0 - e, 180.0),
            ];
            for (name, kind) in
                [("Preetham", SkyModelKind::Preetham), ("Hošek–Wilkie", SkyModelKind::HosekWilkie)]
            {
                let m = build(kind, t, e);
                let errs: Vec<f64> =
                    dirs.iter().map(|&w| luminance(&m, w) / luminance(&phys, w) - 1.0).collect();
                let (mut abs_sum, mut wsum, mut em, mut ep) = (0.0, 0.0, 0.0, 0.0);
                for j in 0..nt {
                    let el = (j as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
                    let (s, c) = el.sin_cos();
                    for i in 0..np {
                        let az = (i as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
                        let w = Vec3::new((c * az.cos()) as f32, s as f32, (c * az.sin()) as f32);
                        let (lm, lp) = (luminance(&m, w), luminance(&phys, w));
                        if lp > 0.0 {
                            abs_sum += (lm / lp - 1.0).abs() * c;
                            wsum += c;
                        }
                        em += lm * c * s;
                        ep += lp * c * s;
                    }
                }
                println!(
                    "| {e}° | {name} | {:+.0} % | {:+.0} % | {:+.0} % | {:.0} % | {:.2} |",
                    100.0 * errs[0],
                    100.0 * errs[1],
                    100.0 * errs[2],
                    100.0 * abs_sum / wsum,
                    em / ep
                );
            }
        }
    }
}
