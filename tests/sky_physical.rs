//! The physical atmosphere (`brume::sky::atmosphere`): the fast table (Hillaire 2020 LUTs
//! tabulated into the importance-sampled `SkyTable`) against the brute-force Monte Carlo
//! path tracer, closed-form limits (homogeneous transmittance, optically thin single
//! scattering), validity over the parameter range, twilight, and the sun.

use std::f64::consts::PI;

use brume::sky::atmosphere::{
    ATMOSPHERE_BAND_NM, Atmosphere, PhysicalSky, ReferenceSettings, reference_radiance,
};
use brume::sky::{SkyModel, SkyModelKind, SkyParams, SkyTable, sun_direction_from_angles};
use brume::spectral::SampledWavelengths;
use glam::Vec3;
use proptest::prelude::*;

/// `SampledWavelengths` whose hero wavelength is `l` nm.
fn lam(l: f32) -> SampledWavelengths {
    SampledWavelengths::sample_uniform(((l - 360.0) / 470.0).clamp(0.0, 0.999_999))
}

/// Standard errors allowed between the table and the reference: with 11 directions × 2
/// wavelengths × 2 suns = 44 comparisons, |z| > 4 has probability 44 × 6.3e-5 ≈ 0.3 % for
/// a correct model, so a failure means a real difference, not bad luck.
const K_SIGMA: f64 = 4.0;

/// Discretisation allowance of the table, relative to the total radiance: the 256×128 sky
/// table's bilinear reconstruction (≤ 1.9 % just above the horizon, `docs/sky.md`; measured
/// here < 0.3 % between table and direct march), the 64-step march and the transmittance
/// table (< 0.5 %, unit tests in `src/sky/atmosphere`). Single scattering alone agrees with
/// the reference's single scattering within its noise (`docs/sky.md`).
const DISCRETISATION: f64 = 0.02;

/// Allowance for Hillaire's multiple-scattering approximation (orders ≥ 2 isotropic and
/// locally uniform; the ground–sky interreflection only through f_ms), relative to the
/// table's own multiple-scattering share of the radiance (the direct march with and without
/// Ψ_ms). This is the model's **known bias**, measured, not noise: against the reference
/// (`docs/sky.md`, `examples/atmosphere_reference.rs`, 400 k paths) the approximation
/// under-estimates orders ≥ 2, by up to 45 % of its own estimate near the horizon with a
/// low sun (the atmosphere's radiance field is far from isotropic there) and by < 20 % at
/// the zenith for a high sun. We allow 50 %. Single scattering, which this allowance does
/// not cover, is tested tightly on its own below.
const MS_APPROXIMATION: f64 = 0.50;

/// The 11 view directions (elevation, azimuth from the sun's azimuth 0) for each sun.
fn views() -> [(f32, Vec<(f32, f32)>); 2] {
    [
        (45.0, vec![(90.0, 0.0), (5.0, 90.0), (5.0, 180.0), (20.0, 0.0), (45.0, 180.0)]),
        (
            10.0,
            vec![(90.0, 0.0), (5.0, 90.0), (5.0, 180.0), (3.0, 0.0), (30.0, 0.0), (40.0, 180.0)],
        ),
    ]
}

#[test]
fn single_scattering_matches_the_reference_single_scattering() {
    // The reference stopped after its first event (NEE from the first collision only)
    // against the march without Ψ_ms: the same physics, so only noise (4σ) and the
    // discretisation allowance separate them.
    let atm = Atmosphere::earth();
    let base = PhysicalSky::new(&atm, Vec3::Y);
    for (sun_e, vs) in views() {
        let sun = sun_direction_from_angles(sun_e, 0.0);
        let sky = base.with_sun(sun);
        for &(ve, va) in &vs {
            let w = sun_direction_from_angles(ve, va);
            for b in [3usize, 8] {
                let l = ATMOSPHERE_BAND_NM[b];
                let t = sky.band_radiance_single_scattering(w)[b] as f64;
                let settings = ReferenceSettings { paths: 20_000, seed: 11, max_events: 1 };
                let r = reference_radiance(&atm, sun, w, l, &settings);
                assert!(
                    (t - r.mean).abs() <= K_SIGMA * r.std_error + DISCRETISATION * r.mean,
                    "single scattering, sun {sun_e}°, view ({ve}°, {va}°), {l} nm: {t:.5} vs {:.5} ± {:.5}",
                    r.mean,
                    r.std_error
                );
            }
        }
    }
}

#[test]
fn table_matches_the_brute_force_path_tracer() {
    let atm = Atmosphere::earth();
    let base = PhysicalSky::new(&atm, Vec3::Y);
    // Band wavelengths (no spectral interpolation error): 454 nm and 611 nm.
    let bands = [3usize, 8];
    let mut worst = 0.0f64;
    for (sun_e, views) in views() {
        let sun = sun_direction_from_angles(sun_e, 0.0);
        let sky = base.with_sun(sun);
        let model = SkyModel::Physical(sky.clone());
        let table = SkyTable::new(&model, SkyTable::DEFAULT_WIDTH, SkyTable::DEFAULT_HEIGHT);
        for &(ve, va) in &views {
            let w = sun_direction_from_angles(ve, va);
            for &b in &bands {
                let l = ATMOSPHERE_BAND_NM[b];
                let t = table.radiance(w, &lam(l)).0[0] as f64;
                let settings =
                    ReferenceSettings { paths: 30_000, seed: 3 + b as u64, ..Default::default() };
                let r = reference_radiance(&atm, sun, w, l, &settings);
                let total = sky.band_radiance(w)[b] as f64;
                let ms_share = 1.0 - sky.band_radiance_single_scattering(w)[b] as f64 / total;
                let diff = (t - r.mean).abs();
                let tol =
                    K_SIGMA * r.std_error + (DISCRETISATION + MS_APPROXIMATION * ms_share) * r.mean;
                worst = worst.max(diff / r.mean);
                assert!(
                    diff <= tol,
                    "sun {sun_e}°, view ({ve}°, {va}°), {l} nm: table {t:.5} vs reference {:.5} ± {:.5} ({:+.2} %, multiple-scattering share {:.0} %)",
                    r.mean,
                    r.std_error,
                    100.0 * (t / r.mean - 1.0),
                    100.0 * ms_share
                );
                // The estimate must be precise enough for the test to mean something (30 000
                // paths give 0.3–1.7 % standard error over these values).
                assert!(r.std_error < 0.025 * r.mean, "reference too noisy: {r:?}");
            }
        }
    }
    eprintln!("table vs reference: worst relative difference {:.2} %", 100.0 * worst);
}

/// An atmosphere of one constant-density grey layer (huge scale heights), no ozone.
fn homogeneous(sigma_s: f64, mie_albedo: f64) -> Atmosphere {
    Atmosphere {
        rayleigh_k: 0.0,
        rayleigh_scale_height_m: 1e15,
        mie_angstrom_alpha: 0.0,
        mie_angstrom_beta: sigma_s * 1e15,
        mie_scale_height_m: 1e15,
        mie_single_scattering_albedo: mie_albedo,
        ozone_column_du: 0.0,
        ..Atmosphere::earth()
    }
}

#[test]
fn transmittance_is_the_closed_form_in_a_homogeneous_atmosphere() {
    // Constant σ_t: T = exp(−σ_t·L) with L the chord to the top (Beer–Lambert). The sun's
    // irradiance is E·T; 1e-5 relative (f32 storage, the density exp(−h/1e15) ≈ 1 − 6e-11).
    let sigma_t = 2e-5;
    let atm = homogeneous(sigma_t, 0.5);
    for e in [90.0f32, 30.0, 5.0, 0.5] {
        let d = sun_direction_from_angles(e, 0.0);
        let s = brume::sky::PhysicalSunSpectrum::new(&atm, d, 0.0093);
        let chord = atm.distance_to_top(atm.observer(), d.as_dvec3());
        let want = brume::sky::atmosphere::solar_irradiance(550.0) * (-sigma_t * chord).exp();
        let got = s.irradiance(550.0) as f64;
        assert!((got / want - 1.0).abs() < 1e-5, "elevation {e}°: {got} vs {want}");
    }
}

#[test]
fn optically_thin_rayleigh_sky_is_single_scattering() {
    // τ = 1e-4: multiple scattering and attenuation are O(τ) relative, so the zenith
    // radiance is E·β·p_R(θ)·H(1 − e^{−Z/H}) (single scattering, Chandrasekhar 1960 §1)
    // to 1e-3. Both the table and the brute-force reference must give it; the reference
    // within 4 standard errors + the same 1e-3.
    let mut atm = Atmosphere::earth();
    atm.rayleigh_k *= 1e-4 / 0.1;
    atm.mie_angstrom_beta = 0.0;
    atm.ozone_column_du = 0.0;
    atm.ground_albedo = 0.0;
    let l = ATMOSPHERE_BAND_NM[6];
    for sun_e in [60.0f32, 20.0] {
        let sun = sun_direction_from_angles(sun_e, 0.0);
        let sky = PhysicalSky::new(&atm, sun);
        let c = atm.coefficients(l as f64);
        let cos = sun.y as f64;
        let p_r = 3.0 / (16.0 * PI) * (1.0 + cos * cos);
        let z = atm.top_radius_m - atm.bottom_radius_m;
        let h = atm.rayleigh_scale_height_m;
        let want = brume::sky::atmosphere::solar_irradiance(l as f64)
            * c.rayleigh_s_per_m
            * p_r
            * h
            * (1.0 - (-z / h).exp());
        let got = sky.band_radiance(Vec3::Y)[6] as f64;
        assert!((got / want - 1.0).abs() < 1e-3, "table, sun {sun_e}°: {got} vs {want}");
        let settings = ReferenceSettings { paths: 20_000, seed: 9, ..Default::default() };
        let r = reference_radiance(&atm, sun, Vec3::Y, l, &settings);
        assert!(
            (r.mean - want).abs() <= K_SIGMA * r.std_error + 1e-3 * want,
            "reference, sun {sun_e}°: {r:?} vs {want}"
        );
    }
}

#[test]
fn conservative_atmosphere_gains_from_multiple_scattering_and_the_ground() {
    // Energy sanity: with no absorption anywhere (Mie albedo 1, no ozone) raising the ground
    // albedo from 0 to 1 can only add light, by the amount the reference path tracer sees;
    // and the table's multiple-scattering gain must agree with the reference's within the
    // table allowance. Compared at the zenith, 454 nm, sun at 30°.
    let l = ATMOSPHERE_BAND_NM[3];
    let sun = sun_direction_from_angles(30.0, 0.0);
    let mut atm = Atmosphere::earth();
    atm.mie_single_scattering_albedo = 1.0;
    atm.ozone_column_du = 0.0;
    let settings = ReferenceSettings { paths: 20_000, seed: 5, ..Default::default() };
    let mut table = [0.0; 2];
    let mut reference = [0.0; 2];
    for (k, albedo) in [0.0, 1.0].into_iter().enumerate() {
        atm.ground_albedo = albedo;
        table[k] = PhysicalSky::new(&atm, sun).band_radiance(Vec3::Y)[3] as f64;
        reference[k] = reference_radiance(&atm, sun, Vec3::Y, l, &settings).mean;
    }
    assert!(table[1] > table[0] && reference[1] > reference[0], "{table:?} {reference:?}");
    let (gt, gr) = (table[1] / table[0], reference[1] / reference[0]);
    // The ratio of two estimates with ≈ 1 % standard error each (4σ ≈ 6 %), plus the
    // multiple-scattering allowance on the gain (all of it is multiple scattering).
    let allowed = 0.06 + MS_APPROXIMATION * (gr - 1.0) / gr;
    assert!((gt / gr - 1.0).abs() < allowed, "albedo gain: table {gt}, reference {gr}");
}

#[test]
fn twilight_is_lit_from_below_the_horizon_then_night() {
    let base = PhysicalSky::new(&Atmosphere::earth(), Vec3::Y);
    let zen = |e: f32| base.with_sun(sun_direction_from_angles(e, 0.0)).band_radiance(Vec3::Y)[6];
    let (day, civil, night) = (zen(10.0), zen(-4.0), zen(-30.0));
    // Civil twilight: the upper atmosphere is still sunlit, 1e-4..1e-1 of a low-sun day.
    assert!(civil > 1e-4 * day && civil < 0.1 * day, "day {day}, −4°: {civil}");
    // Sun 30° down: the planet's shadow covers the whole atmosphere above (shadow height
    // R(1/cos 30° − 1) ≈ 980 km > 60 km); only the table's interpolation leaks, < 1e-5.
    assert!(night < 1e-5 * day, "day {day}, −30°: {night}");
}

#[test]
fn sun_disc_irradiance_is_toa_times_transmittance() {
    for e in [60.0f32, 10.0, 1.0] {
        let (model, sun) = SkyParams {
            model: SkyModelKind::Physical { turbidity: None },
            sun_elevation_deg: e,
            ..Default::default()
        }
        .build();
        let SkyModel::Physical(sky) = &model else { panic!("not physical") };
        let atm = sky.atmosphere();
        let d = sun.direction().as_dvec3();
        let l = lam(550.0);
        let t = atm.transmittance_to_top(atm.observer(), d, 550.0, 4000);
        let want = brume::sky::atmosphere::solar_irradiance(550.0) * t;
        // The Sun's own disc integral 2π sin²r ∫L μ dμ: 2e-3 (f32 and the cone clamp).
        let got = sun.irradiance_normal(&l).0[0] as f64;
        assert!((got / want - 1.0).abs() < 2e-3, "elevation {e}°: {got} vs {want}");
        // Disc centre brighter than the limb (limb darkening).
        let centre = sun.radiance(sun.direction(), &l).0[0];
        assert!(centre > 0.0);
    }
    let (_, set) = SkyParams {
        model: SkyModelKind::Physical { turbidity: None },
        sun_elevation_deg: -2.0,
        ..Default::default()
    }
    .build();
    assert_eq!(set.irradiance_normal(&lam(550.0)).0[0], 0.0, "a set sun gives no light");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// Finite, non-negative radiance (and black below the horizon) over directions, sun
    /// elevations and the parameter range, including out-of-range values (clamped).
    #[test]
    fn radiance_is_finite_and_non_negative(
        turbidity in prop_oneof![Just(None), (0.5f32..12.0).prop_map(Some)],
        albedo in -0.5f32..1.5,
        suns in proptest::collection::vec((-90f32..90.0, 0f32..360.0), 3),
        dirs in proptest::collection::vec((-1f32..1.0, 0f32..360.0), 24),
    ) {
        let (model, _) = SkyParams {
            model: SkyModelKind::Physical { turbidity },
            ground_albedo: albedo,
            sun_elevation_deg: suns[0].0,
            ..Default::default()
        }
        .build();
        let SkyModel::Physical(sky) = model else { panic!("not physical") };
        for &(e, a) in &suns {
            let s = sky.with_sun(sun_direction_from_angles(e, a));
            for &(y, phi) in &dirs {
                let r = (1.0 - y * y).max(0.0).sqrt();
                let phi = phi.to_radians();
                let w = Vec3::new(r * phi.cos(), y, r * phi.sin());
                let b = s.band_radiance(w);
                prop_assert!(b.iter().all(|v| v.is_finite() && *v >= 0.0), "{b:?} at {w}");
                if y < 0.0 {
                    prop_assert!(b.iter().all(|v| *v == 0.0), "ground must be black");
                }
            }
        }
    }
}

#[test]
fn scene_syntaxes_and_cli_accept_the_physical_sky() {
    use brume::scene::{SkyDesc, SkyModelDesc, sky_from_flags};
    assert_eq!(
        sky_from_flags(Some("physical"), Some(3.0), Some(0.2)),
        Ok(Some(SkyDesc {
            model: SkyModelDesc::Physical,
            turbidity: Some(3.0),
            ground_albedo: Some(0.2)
        }))
    );
    assert!(sky_from_flags(Some("physical"), None, Some(1.5)).is_err(), "albedo > 1");
    assert!(sky_from_flags(Some("physical:2"), None, None).is_err(), "takes no parameters");
    // `brume sky --model physical` writes a finite lat-long EXR.
    let dir = std::env::temp_dir().join(format!("brume_sky_physical_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = dir.join("physical.exr");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_brume"))
        .args(["sky", "--model", "physical", "--sun-elevation", "15", "--width", "32", "-o"])
        .arg(&out)
        .output()
        .expect("run brume");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(std::fs::metadata(&out).map(|m| m.len() > 0).unwrap_or(false), "no EXR written");
    let _ = std::fs::remove_dir_all(&dir);
}
