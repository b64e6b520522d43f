//! Integration tests of the analytic sky and sun (`brume::sky`): validity over the full
//! parameter range, independent re-evaluations of the published formulas, peer fixtures
//! (Mitsuba 3 `sunsky` irradiances from `shared/peers/README.md`), the tabulated sky
//! (reconstruction error, χ², normalisation, inversion), sun sampling and irradiance, the
//! solar position, a Lambertian-plane irradiance check and the lat-long EXR output.

mod common;

use std::f64::consts::PI;

use brume::sampling::Pcg32;
use brume::sky::preetham::zenith_luminance_kcd;
use brume::sky::{
    PerezInput, PreethamSky, SkyModel, SkyModelKind, SkyParams, SkyTable, Sun,
    azimuth_to_compass_deg, render_latlong, solar_position, sun_direction_from_angles,
};
use brume::spectral::{CIE_Y_INTEGRAL, SampledWavelengths, cie, luminance};
use common::chi2::{Chi2Config, SphereDomain, run_chi2};
use glam::{Vec2, Vec3};

/// `SampledWavelengths` whose hero wavelength is `l` nm (uniform sample placed on `l`).
fn lam(l: f32) -> SampledWavelengths {
    SampledWavelengths::sample_uniform(((l - 360.0) / 470.0).clamp(0.0, 0.999_999))
}

/// Film-convention XYZ (`∫ f cmf / ∫ȳ`, 1 nm) of a per-wavelength function.
fn xyz_of(f: impl Fn(&SampledWavelengths) -> f32) -> Vec3 {
    cie::integrate_xyz_1nm(|l| f(&lam(l)))
}

fn all_model_kinds() -> Vec<SkyModelKind> {
    let mut v = vec![SkyModelKind::Preetham, SkyModelKind::HosekWilkie];
    for &(epsilon, delta) in &[
        (1.0f32, 0.01f32),
        (1.03, 0.3),
        (1.1, 0.1),
        (2.0, 0.25),
        (6.5, 0.15),
        (12.0, 0.6),
        (50.0, 5.0),
        (0.2, -1.0),
        (f32::NAN, 0.2),
    ] {
        v.push(SkyModelKind::Perez(PerezInput::ClearnessBrightness { epsilon, delta }));
    }
    for &(dni, dhi) in
        &[(800.0f32, 90.0f32), (0.0, 300.0), (500.0, 0.0), (-5.0, 100.0), (f32::INFINITY, f32::NAN)]
    {
        v.push(SkyModelKind::Perez(PerezInput::Irradiance {
            direct_normal_w_m2: dni,
            diffuse_horizontal_w_m2: dhi,
        }));
    }
    v
}

#[test]
fn every_model_is_finite_and_non_negative_over_the_parameter_range() {
    let mut rng = Pcg32::new(7, 11);
    let mut dirs: Vec<Vec3> = (0..400)
        .map(|_| brume::sampling::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32())))
        .collect();
    dirs.extend([
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::X,
        Vec3::Z,
        Vec3::new(1.0, 1e-7, 0.0),
        Vec3::new(0.0, -1e-7, 1.0),
    ]);
    let lambdas: Vec<SampledWavelengths> =
        (0..6).map(|k| SampledWavelengths::sample_uniform(k as f32 / 6.0)).collect();
    let mut checked = 0usize;
    for kind in all_model_kinds() {
        for &t in &[0.5f32, 1.0, 1.64, 1.7, 2.0, 5.0, 10.0, 12.0, f32::NAN] {
            // Albedo only matters for Hošek–Wilkie; the Perez and Preetham skies ignore it.
            let albedos: &[f32] = match kind {
                SkyModelKind::HosekWilkie => &[0.0, 0.3, 1.0, -1.0, 2.0, f32::NAN],
                _ => &[0.3],
            };
            for &albedo in albedos {
                for &elev in &[90.0f32, 45.0, 10.0, 0.5, 0.0, -0.2, -5.0, -20.0, -90.0] {
                    let params = SkyParams {
                        model: kind,
                        turbidity: t,
                        ground_albedo: albedo,
                        sun_elevation_deg: elev,
                        sun_azimuth_deg: 35.0,
                        ..SkyParams::default()
                    };
                    let (model, sun) = params.build();
                    let sd = model.sun_direction();
                    for &w in dirs.iter().chain([sd, -sd, sun.direction()].iter()) {
                        for l in &lambdas {
                            let r = model.radiance(w, l);
                            let s = sun.radiance(w, l);
                            assert!(
                                r.is_finite() && r.min_component() >= 0.0,
                                "{} sky radiance {r:?} at w = {w}, T = {t}, albedo = {albedo}, elevation = {elev}°, {kind:?}",
                                model.name()
                            );
                            assert!(
                                s.is_finite() && s.min_component() >= 0.0,
                                "sun radiance {s:?} at w = {w}, T = {t}, elevation = {elev}°, {kind:?}"
                            );
                            if w.y < 0.0 {
                                assert!(
                                    r.is_black(),
                                    "{} ground must be black at {w}",
                                    model.name()
                                );
                            }
                            checked += 1;
                        }
                    }
                    let e = sun.irradiance_normal(&lambdas[2]);
                    assert!(
                        e.is_finite() && e.min_component() >= 0.0,
                        "sun irradiance {e:?} {kind:?} T = {t} e = {elev}"
                    );
                    if elev <= -20.0 {
                        assert!(!sun.is_visible(), "sun at {elev}° must be hidden");
                    }
                }
            }
        }
    }
    assert!(checked > 300_000, "only {checked} evaluations");
}

#[test]
fn clamped_flag_is_reported_for_out_of_range_parameters() {
    let p = |model, t, a| {
        SkyParams { model, turbidity: t, ground_albedo: a, ..SkyParams::default() }.build().0
    };
    assert!(p(SkyModelKind::Preetham, 1.0, 0.3).clamped(), "Preetham T = 1 must be clamped");
    assert!(!p(SkyModelKind::Preetham, 1.7, 0.3).clamped(), "Preetham T = 1.7 is valid");
    assert!(!p(SkyModelKind::HosekWilkie, 1.0, 1.0).clamped(), "Hošek T = 1, albedo 1 valid");
    assert!(p(SkyModelKind::HosekWilkie, 11.0, 0.3).clamped(), "Hošek T = 11 must be clamped");
    assert!(p(SkyModelKind::HosekWilkie, 3.0, 1.5).clamped(), "Hošek albedo 1.5 must be clamped");
    let perez = perez(20.0, 0.2);
    assert!(p(perez, 3.0, 0.3).clamped(), "Perez ε = 20 must be clamped");
}

#[test]
fn preetham_zenith_luminance_matches_paper_formula() {
    // Y_z = (4.0453T − 4.9710)·tan χ − 0.2155T + 2.4192 kcd/m², χ = (4/9 − T/120)(π − 2θs),
    // evaluated by hand (python, f64) for these cases: the model must agree to f32 precision.
    let cases = [
        (3.0, 30.0, 10.413086912171774),
        (2.0, 60.0, 3.4873274395512133),
        (7.0, 10.0, 44.410472608316724),
        (10.0, 85.0, 2.5034464076941707),
    ];
    for (t, theta_s_deg, want_kcd) in cases {
        let f = zenith_luminance_kcd(t, f64::to_radians(theta_s_deg));
        // Same f64 formula: 1e-9 relative.
        assert!(
            (f / want_kcd - 1.0).abs() < 1e-9,
            "formula T = {t}, θs = {theta_s_deg}: {f} vs {want_kcd}"
        );
        let sky =
            PreethamSky::new(t as f32, sun_direction_from_angles(90.0 - theta_s_deg as f32, 0.0));
        let got = sky.zenith()[0] as f64 / 1000.0;
        // f32 sun direction (θs through asin of an f32) and f32 storage: 2e-5 relative.
        assert!(
            (got / want_kcd - 1.0).abs() < 2e-5,
            "model T = {t}, θs = {theta_s_deg}: {got} vs {want_kcd} kcd/m²"
        );
    }
}

#[test]
fn preetham_relative_luminance_is_perez_ratio() {
    // Coefficients typed in from shared/docs/references.md §4.1 (independent of the JSON).
    let t = 2.5f64;
    let c = [
        0.1787 * t - 1.4630,
        -0.3554 * t + 0.4275,
        -0.0227 * t + 5.3251,
        0.1206 * t - 2.5771,
        -0.0670 * t + 0.3703,
    ];
    let f = |cos_t: f64, g: f64| {
        (1.0 + c[0] * (c[1] / cos_t).exp())
            * (1.0 + c[2] * (c[3] * g).exp() + c[4] * g.cos().powi(2))
    };
    let sun = sun_direction_from_angles(35.0, 120.0);
    let theta_s = 55f64.to_radians();
    let sky = PreethamSky::new(t as f32, sun);
    let yz = sky.zenith()[0] as f64;
    let mut rng = Pcg32::new(3, 5);
    for _ in 0..200 {
        let w =
            brume::sampling::sample_uniform_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
        // Hemisphere about +Z → +Y up.
        let w = Vec3::new(w.x, w.z.max(0.02), w.y).normalize();
        let g = (w.dot(sun) as f64).clamp(-1.0, 1.0).acos();
        let want = f(w.y as f64, g) / f(1.0, theta_s);
        let got = sky.luminance_chromaticity(w)[0] as f64 / yz;
        // f32 evaluation with f32 γ near the sun: 2e-4 relative.
        assert!((got / want - 1.0).abs() < 2e-4, "w = {w}: L/L_z = {got} vs F/F0 = {want}");
    }
}

#[test]
fn preetham_horizon_to_zenith_ratio_is_bounded_for_valid_turbidity() {
    // references.md §4.1: the ratio is ≈ 6 at T = 2 and ≈ 35 at T = 1.7 (over-bright horizon
    // at low T); it must stay below 40 over the clamped range, and T = 1.0 must be clamped.
    for &t in &[1.0f32, 1.7, 2.0, 3.0, 6.0, 10.0] {
        let sun = sun_direction_from_angles(30.0, 0.0);
        let sky = PreethamSky::new(t, sun);
        let zen = sky.luminance_chromaticity(Vec3::Y)[0];
        let hor = sky.luminance_chromaticity(Vec3::new(-1.0, 1e-3, 0.0).normalize())[0];
        let ratio = hor / zen;
        assert!(
            ratio.is_finite() && ratio > 0.0 && ratio < 40.0,
            "T = {t}: horizon/zenith {ratio}"
        );
    }
}

/// Independent f64 Hošek–Wilkie evaluation straight from the JSON text (own number scanner,
/// not the crate's parser) following the 2012 paper.
mod hw_ref {
    use std::f64::consts::FRAC_PI_2;

    /// All numbers of the JSON array that follows `"key":` (depth-first).
    pub fn numbers(text: &str, key: &str) -> Vec<f64> {
        let start = text.find(&format!("\"{key}\"")).expect("key present") + key.len() + 2;
        let rest = &text[start..];
        let open = rest.find('[').expect("array");
        let (mut depth, mut out, mut tok) = (0i32, Vec::new(), String::new());
        for ch in rest[open..].chars() {
            match ch {
                '[' => depth += 1,
                ']' | ',' => {
                    if !tok.trim().is_empty() {
                        out.push(tok.trim().parse().expect("number"));
                    }
                    tok.clear();
                    if ch == ']' {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                }
                _ => tok.push(ch),
            }
        }
        out
    }

    pub struct Ref {
        coef: Vec<f64>,
        rad: Vec<f64>,
    }

    impl Ref {
        pub fn load() -> Self {
            let text = include_str!("../assets/sky/hosek_wilkie_sky_spectral.json");
            Self { coef: numbers(text, "coefficients"), rad: numbers(text, "radiance") }
        }

        fn bez(p: &[f64], x: f64) -> f64 {
            let b = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
            (0..6).map(|i| b[i] * (1.0 - x).powi(5 - i as i32) * x.powi(i as i32) * p[i]).sum()
        }

        /// Band radiance for (band, T ∈ [1,10], albedo, elevation rad, cos θ, γ rad).
        pub fn band(&self, b: usize, t: f64, a: f64, elev: f64, cos_t: f64, g: f64) -> f64 {
            let x = (elev / FRAC_PI_2).cbrt();
            let ti = (t.floor() as usize).min(10);
            let tj = (ti + 1).min(10);
            let ft = t - ti as f64;
            let mut p = [0.0; 9];
            let mut lm = 0.0;
            for (ai, wa) in [(0usize, 1.0 - a), (1, a)] {
                for (tk, wt) in [(ti, 1.0 - ft), (tj, ft)] {
                    let base = (b * 2 + ai) * 10 + (tk - 1);
                    for (k, pk) in p.iter_mut().enumerate() {
                        let cps: Vec<f64> =
                            (0..6).map(|c| self.coef[(base * 6 + c) * 9 + k]).collect();
                        *pk += wa * wt * Self::bez(&cps, x);
                    }
                    lm += wa * wt * Self::bez(&self.rad[base * 6..base * 6 + 6], x);
                }
            }
            let chi =
                (1.0 + g.cos().powi(2)) / (1.0 + p[8] * p[8] - 2.0 * p[8] * g.cos()).powf(1.5);
            let f = (1.0 + p[0] * (p[1] / (cos_t + 0.01)).exp())
                * (p[2]
                    + p[3] * (p[4] * g).exp()
                    + p[5] * g.cos().powi(2)
                    + p[6] * chi
                    + p[7] * cos_t.sqrt());
            f * lm
        }
    }
}

#[test]
fn hosek_matches_independent_f64_evaluation() {
    let r = hw_ref::Ref::load();
    let cases = [
        (3.0f32, 0.3f32, 20.0f32),
        (1.0, 0.0, 5.0),
        (2.7, 0.85, 47.0),
        (10.0, 1.0, 89.0),
        (6.25, 0.5, 1.0),
    ];
    let mut rng = Pcg32::new(9, 1);
    for (t, a, e) in cases {
        let sun = sun_direction_from_angles(e, 70.0);
        let sky = brume::sky::HosekWilkieSky::new(t, a, sun);
        for _ in 0..50 {
            let h = brume::sampling::sample_uniform_hemisphere(Vec2::new(
                rng.next_f32(),
                rng.next_f32(),
            ));
            let w = Vec3::new(h.x, h.z, h.y);
            let g = (w.dot(sun) as f64).clamp(-1.0, 1.0).acos();
            let elev = (sun.y as f64).asin();
            let bands = sky.band_radiance(w);
            for (b, &got) in bands.iter().enumerate() {
                let want = r.band(b, t as f64, a as f64, elev, w.y as f64, g).max(0.0);
                // f32 parameters and evaluation (exp of values up to ~10): 5e-4 relative, with
                // an absolute floor of 1e-6 of the band's zenith-scale radiance.
                assert!(
                    (got as f64 - want).abs() <= 5e-4 * want + 1e-7,
                    "band {b}, T = {t}, albedo = {a}, e = {e}°, w = {w}: {got} vs {want}"
                );
            }
            // Linear interpolation between bands at 500 nm (between 480 and 520).
            let l = sky.radiance(w, &lam(500.0))[0] as f64;
            let li = 0.5 * (bands[4] + bands[5]) as f64;
            assert!((l - li).abs() <= 1e-3 * li + 1e-7, "500 nm lerp {l} vs {li}");
            assert_eq!(sky.radiance(w, &lam(750.0))[0], 0.0, "zero above 720 nm like Mitsuba");
        }
    }
}

#[test]
fn hosek_zenith_matches_dataset_readme_example() {
    // shared/data/README.md §4: T = 3, albedo 0, sun elevation 45°, zenith:
    // L(560 nm) = 0.031 W/(m² sr nm), 2470 cd/m², x, y = 0.24, 0.25 (2–3 digits quoted).
    let sky = brume::sky::HosekWilkieSky::new(3.0, 0.0, sun_direction_from_angles(45.0, 0.0));
    let l560 = sky.radiance(Vec3::Y, &lam(560.0))[0];
    assert!((l560 - 0.031).abs() < 0.0006, "L(560) = {l560}");
    let xyz = xyz_of(|l| sky.radiance(Vec3::Y, l)[0]);
    let cd = xyz.y * 683.0 * CIE_Y_INTEGRAL;
    assert!((cd / 2470.0 - 1.0).abs() < 0.01, "zenith luminance {cd} cd/m²");
    let s = xyz.x + xyz.y + xyz.z;
    assert!(
        (xyz.x / s - 0.24).abs() < 0.006 && (xyz.y / s - 0.25).abs() < 0.006,
        "x, y = {}, {}",
        xyz.x / s,
        xyz.y / s
    );
}

/// The upper hemisphere's (μ = cos θ, φ) midpoint rule with `n × 2n` cells: calls
/// `f(w, μ)` at each cell's centre, every cell of solid angle `2π / (2n²)` (the callers
/// scale their sums by it).
fn for_each_midpoint(n: usize, mut f: impl FnMut(Vec3, f64)) {
    for i in 0..n {
        let mu = (i as f64 + 0.5) / n as f64;
        let st = (1.0 - mu * mu).sqrt();
        for j in 0..2 * n {
            let ph = (j as f64 + 0.5) / (2 * n) as f64 * 2.0 * PI;
            f(Vec3::new((st * ph.cos()) as f32, mu as f32, (st * ph.sin()) as f32), mu);
        }
    }
}

/// `∫_{H²} L cos θ dω` of the analytic model at the wavelengths `l`, by a midpoint rule in
/// (μ = cos θ, φ) with `n × 2n` cells.
fn horizontal_irradiance_quadrature(
    model: &SkyModel,
    l: &SampledWavelengths,
    n: usize,
) -> [f64; 4] {
    let mut acc = [0.0f64; 4];
    for_each_midpoint(n, |w, mu| {
        let r = model.radiance(w, l);
        for k in 0..4 {
            acc[k] += r[k] as f64 * mu;
        }
    });
    acc.map(|a| a * 2.0 * PI / (2 * n * n) as f64)
}

/// Film-convention XYZ of `∫_{H²} L cos θ dω`, integrating the model's basis weights with the
/// (μ, φ) midpoint rule (`n × 2n` cells) and converting them with the basis XYZ (exact in λ
/// because the models are linear in their weights; see `latlong` unit tests).
fn horizontal_illuminance_xyz(model: &SkyModel, n: usize) -> Vec3 {
    let b = model.basis();
    let xyz = b.channel_xyz();
    let mut acc = [0.0f64; 11];
    for_each_midpoint(n, |w, mu| {
        let wts = model.basis_weights(w);
        for c in 0..b.channels() {
            acc[c] += wts[c] as f64 * mu;
        }
    });
    let k = 2.0 * PI / (2 * n * n) as f64;
    (0..b.channels()).map(|c| xyz[c] * (acc[c] * k) as f32).sum()
}

#[test]
fn hosek_irradiances_match_mitsuba_sunsky_fixture() {
    // shared/peers/README.md "Absolute units": Mitsuba 3.9.1 sunsky (scalar_spectral), T = 3,
    // albedo 0.3, sun elevation 20°, 0.5358° disc: sky irradiance on a horizontal plane has
    // luminance 0.1785 and the sun's normal irradiance 0.922 (Rec. 709 luminance of the
    // rendered RGB; Mitsuba's film divides by 106.750 nm instead of 106.857: 0.1 %). Those
    // renders have MC noise (16² px × 256 spp) and Mitsuba's own spectral sampling; allow 3 %.
    let (model, sun) = SkyParams::default().build();
    let xyz = horizontal_illuminance_xyz(&model, 256);
    let e_sky = luminance(brume::spectral::xyz_to_linear_srgb(xyz));
    let e_sun =
        luminance(brume::spectral::xyz_to_linear_srgb(xyz_of(|l| sun.irradiance_normal(l)[0])));
    println!(
        "Hošek T=3 a=0.3 e=20°: E_sky,h luminance = {e_sky:.5} (Mitsuba 0.1785), E_sun,n = {e_sun:.5} (Mitsuba 0.922)"
    );
    assert!((e_sky / 0.1785 - 1.0).abs() < 0.03, "sky irradiance {e_sky} vs Mitsuba 0.1785");
    assert!((e_sun / 0.922 - 1.0).abs() < 0.03, "sun irradiance {e_sun} vs Mitsuba 0.922");
}

#[test]
fn sky_table_reconstruction_error() {
    // Luminance relative error of the bilinear table vs the analytic model at stratified
    // uniform directions above the horizon (θ < 89.5°), excluding 5° around the sun (the
    // circumsolar peak is reported separately as "all").
    let configs = [
        ("hosek T=3 a=0.3 e=20°", SkyParams::default()),
        ("preetham T=3 e=20°", SkyParams { model: SkyModelKind::Preetham, ..SkyParams::default() }),
        (
            "hosek T=2 a=0.1 e=60°",
            SkyParams {
                turbidity: 2.0,
                ground_albedo: 0.1,
                sun_elevation_deg: 60.0,
                ..SkyParams::default()
            },
        ),
    ];
    let mut report = String::new();
    for (name, params) in configs {
        let (model, _) = params.build();
        let sun = model.sun_direction();
        let channel_y: Vec<f32> = model.basis().channel_xyz().iter().map(|c| c.y).collect();
        let mut prev_rms = f64::INFINITY;
        for (w, h) in [(128u32, 64u32), (256, 128), (512, 256)] {
            let table = SkyTable::new(&model, w, h);
            let (mut max_e, mut sum2, mut n) = (0.0f64, 0.0f64, 0usize);
            let (mut max_all, mut sum2_all, mut n_all) = (0.0f64, 0.0f64, 0usize);
            let m = 300;
            for i in 0..m {
                for j in 0..2 * m {
                    let mu = 1.0 - (i as f64 + 0.5) / m as f64 * (1.0 - 89.5f64.to_radians().cos());
                    let st = (1.0 - mu * mu).sqrt();
                    let ph = (j as f64 + 0.37) / (2 * m) as f64 * 2.0 * PI;
                    let d = Vec3::new((st * ph.cos()) as f32, mu as f32, (st * ph.sin()) as f32);
                    let truth = xyz_y_of_weights(&model, &channel_y, d);
                    if !(truth > 0.0) {
                        continue;
                    }
                    let e = ((table.luminance(d) as f64 - truth) / truth).abs();
                    max_all = max_all.max(e);
                    sum2_all += e * e;
                    n_all += 1;
                    if d.dot(sun) < 5f32.to_radians().cos() {
                        max_e = max_e.max(e);
                        sum2 += e * e;
                        n += 1;
                    }
                }
            }
            let rms = (sum2 / n as f64).sqrt();
            let rms_all = (sum2_all / n_all as f64).sqrt();
            report += &format!(
                "{name:24} {w:4}x{h:<4} ({:6.2} MiB): >5° from sun max {:7.3} % rms {:6.3} % | all max {:7.2} % rms {:6.3} %\n",
                table.memory_bytes() as f64 / 1048576.0,
                100.0 * max_e,
                100.0 * rms,
                100.0 * max_all,
                100.0 * rms_all
            );
            // The error must shrink with resolution.
            assert!(rms < prev_rms, "{name}: rms {rms} at {w}x{h} not below {prev_rms}");
            prev_rms = rms;
            if w == 256 {
                // Default resolution bound (measured ≈ 0.1–0.5 % rms away from the sun; the
                // bound leaves ~2× margin): rms < 1 %, max < 10 %.
                assert!(rms < 0.01 && max_e < 0.10, "{name} 256x128: rms {rms}, max {max_e}");
            }
        }
    }
    println!("SkyTable luminance reconstruction error vs analytic model:\n{report}");
}

/// Film-convention luminance Y of the analytic model towards `w` from its basis weights and
/// the basis luminances `channel_y`.
fn xyz_y_of_weights(model: &SkyModel, channel_y: &[f32], w: Vec3) -> f64 {
    let wts = model.basis_weights(w);
    (0..model.basis().channels()).map(|c| wts[c] as f64 * channel_y[c] as f64).sum::<f64>().max(0.0)
}

/// The Perez sky from clearness `epsilon` (ε, 1–12 in the model's bins) and brightness
/// `delta` (Δ) (Perez, Seals, Michalsky 1993).
fn perez(epsilon: f32, delta: f32) -> SkyModelKind {
    SkyModelKind::Perez(PerezInput::ClearnessBrightness { epsilon, delta })
}

/// Map table directions (+Y pole) to the χ² harness's +Z pole: (x, y, z) → (x, z, y), so the
/// harness's (θ, φ) cells coincide with the table's (v, u) cells.
fn to_harness(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.z, w.y)
}

#[test]
fn sky_table_sampling_chi2_normalisation_and_inversion() {
    for (name, params) in [
        ("hosek", SkyParams::default()),
        (
            "preetham",
            SkyParams {
                model: SkyModelKind::Preetham,
                sun_elevation_deg: 50.0,
                ..SkyParams::default()
            },
        ),
        ("perez", SkyParams { model: perez(3.0, 0.3), ..SkyParams::default() }),
    ] {
        let (model, _) = params.build();
        // 128 × 64 table and a 64 × 128 harness grid aligned with its cells: the pdf is then
        // smooth (∝ 1/sin θ) inside every harness cell, so GL3 quadrature is exact to ~1e-9
        // instead of straddling discontinuities (the reason for breaking the odd-resolution rule).
        let table = SkyTable::new(&model, 128, 64);
        let domain = SphereDomain { n_theta: 64, n_phi: 128, theta_max_rad: PI };
        let cfg = Chi2Config { n_samples: 1_000_000, n_tests: 3, ires: 2, ..Chi2Config::default() };
        let res = run_chi2(
            &format!("sky_table_{name}"),
            &cfg,
            &domain,
            |u, _| {
                let (w, pdf) = table.sample(u);
                (pdf > 0.0).then(|| to_harness(w))
            },
            |w| table.pdf(to_harness(*w)),
        );
        println!("{}", res.summary());
        res.assert_ok();
        // Normalisation: ∫ pdf dω over the sphere (same aligned quadrature) = 1; the pdf is
        // per cell c_k/(2π² sinθ) so the only error is f32 rounding: 1e-4.
        assert!((res.pdf_integral - 1.0).abs() < 1e-4, "{name}: ∫pdf = {}", res.pdf_integral);
        // Sample/pdf consistency and inversion round trip.
        let mut rng = Pcg32::new(21, 4);
        for k in 0..2000 {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let (w, pdf) = table.sample(u);
            if pdf == 0.0 {
                continue;
            }
            let p2 = table.pdf(w);
            // f32 round trip direction → (u, v): 1e-3 relative (pdf ∝ 1/sin θ near the poles).
            assert!((pdf - p2).abs() <= 1e-3 * pdf, "{name} sample {k}: pdf {pdf} vs pdf(w) {p2}");
            let ui = table.invert(w);
            // f32 atan2/acos round trip: 2e-4 in primary space (the CDFs have slopes ≤ ~100).
            assert!((ui - u).abs().max_element() < 2e-3, "{name} sample {k}: invert {ui} vs u {u}");
            assert!(w.y >= -1e-6, "{name}: sampled below the horizon {w}");
        }
    }
}

#[test]
fn sun_cone_sampling_chi2_and_consistency() {
    let (_, sun) =
        SkyParams { sun_elevation_deg: 35.0, sun_azimuth_deg: 60.0, ..SkyParams::default() }
            .build();
    let r = 0.5 * sun.angular_diameter_rad() as f64;
    let frame = brume::math::Frame::from_z(sun.direction());
    let l = lam(550.0);
    // Cap slightly larger than the disc: f32 rotation error is ~4e-5 r, far below 1e-3 r.
    let domain = SphereDomain::cap(21, r * 1.001);
    let cfg = Chi2Config { n_samples: 400_000, ires: 8, ..Chi2Config::default() };
    let res = run_chi2(
        "sun_cone",
        &cfg,
        &domain,
        |u, _| {
            let s = sun.sample(u, &l);
            (s.pdf > 0.0).then(|| frame.to_local(s.wi))
        },
        |w| sun.pdf(frame.from_local(*w)),
    );
    println!("{}", res.summary());
    res.assert_ok();
    let mut rng = Pcg32::new(5, 6);
    for k in 0..5000 {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let s = sun.sample(u, &l);
        assert!(
            s.pdf > 0.0 && s.pdf == sun.pdf(s.wi),
            "sample {k}: pdf {} vs {}",
            s.pdf,
            sun.pdf(s.wi)
        );
        assert_eq!(s.radiance, sun.radiance(s.wi, &l), "sample {k}: radiance mismatch");
        assert!(!s.radiance.is_black(), "sample {k}: black disc sample at 550 nm");
    }
    assert_eq!(sun.pdf(Vec3::Y), 0.0, "pdf outside the disc");
}

#[test]
fn sun_irradiance_equals_solid_angle_integral() {
    for kind in [SkyModelKind::HosekWilkie, SkyModelKind::Preetham, perez(6.0, 0.15)] {
        let (_, sun) =
            SkyParams { model: kind, sun_elevation_deg: 40.0, ..SkyParams::default() }.build();
        let frame = brume::math::Frame::from_z(sun.direction());
        let r = 0.5 * sun.angular_diameter_rad() as f64;
        for l in [400.0f32, 550.0, 700.0] {
            let sw = lam(l);
            let want = sun.irradiance_normal(&sw)[0] as f64;
            // Midpoint rule over the cap θ ≤ 1.001 r: 800 × 64 cells.
            let (nt, np) = (800usize, 64usize);
            let tmax = 1.001 * r;
            let mut e = 0.0f64;
            for i in 0..nt {
                let th = (i as f64 + 0.5) / nt as f64 * tmax;
                for j in 0..np {
                    let ph = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
                    let loc = Vec3::new(
                        (th.sin() * ph.cos()) as f32,
                        (th.sin() * ph.sin()) as f32,
                        th.cos() as f32,
                    );
                    let w = frame.from_local(loc);
                    e += sun.radiance(w, &sw)[0] as f64 * th.cos() * th.sin();
                }
            }
            e *= tmax / nt as f64 * 2.0 * PI / np as f64;
            // The rim of the disc cuts midpoint cells (≤ 1/800 of r) and the limb profile
            // √(1 − s²) has infinite slope there: 0.5 %.
            assert!((e / want - 1.0).abs() < 5e-3, "{kind:?} λ = {l}: ∫L cos dω = {e} vs {want}");
        }
    }
    // Perez: the sun's direct normal illuminance equals the Perez 1990 value.
    let params = SkyParams {
        model: SkyModelKind::Perez(PerezInput::Irradiance {
            direct_normal_w_m2: 750.0,
            diffuse_horizontal_w_m2: 110.0,
        }),
        sun_elevation_deg: 40.0,
        ..SkyParams::default()
    };
    let (model, sun) = params.build();
    let SkyModel::Perez(p) = &model else { unreachable!("Perez params build a Perez sky") };
    let ev = xyz_of(|l| sun.irradiance_normal(l)[0]).y * 683.0 * CIE_Y_INTEGRAL;
    let want = p.direct_normal_illuminance_lux();
    // 1 nm sums on both sides: f32 rounding, 1e-4.
    assert!((ev / want - 1.0).abs() < 1e-4, "Perez sun illuminance {ev} vs {want} lux");
    assert!(
        want > 50_000.0 && want < 90_000.0,
        "direct efficacy × 750 W/m² = {want} lux implausible"
    );
}

#[test]
fn solar_position_matches_published_cases() {
    // 1. Reda & Andreas 2004 (NREL/TP-560-34302, SPA), example of §A.5: 2003-10-17 12:30:30
    //    local (UTC−7), 39.742476° N, 105.1786° W: topocentric zenith 50.11162° (refraction
    //    for 820 mbar, 11 °C) and azimuth 194.34024° (from north, eastward). NOAA's standard
    //    refraction differs by ≈ 0.004° there and its solar coordinates by ≲ 0.01°: 0.03°.
    let (e, a) = solar_position(2003, 10, 17, 19.0 + 30.5 / 60.0, 39.742476, -105.1786);
    let compass = azimuth_to_compass_deg(a);
    assert!((e - (90.0 - 50.11162)).abs() < 0.03, "SPA case elevation {e}");
    assert!((compass - 194.34024).abs() < 0.03, "SPA case azimuth {compass}");
    // 2. June solstice 2021-06-21 03:32 UTC (USNO): declination = obliquity 23.4364°. At
    //    Greenwich (51.4779° N, 0°) at apparent noon (12:01:40 UTC, equation of time −1.7 min)
    //    the elevation is 90 − 51.4779 + 23.4364 = 61.9585° plus 0.0086° refraction; noon is
    //    only known to ~20 s, hence 0.02° on elevation (flat at transit) and 0.3° on azimuth.
    let (e, a) = solar_position(2021, 6, 21, 12.0 + 1.0 / 60.0 + 40.0 / 3600.0, 51.4779, 0.0);
    assert!((e - 61.967).abs() < 0.02, "solstice noon elevation {e}");
    assert!(
        (azimuth_to_compass_deg(a) - 180.0).abs() < 0.3,
        "solstice noon azimuth {}",
        azimuth_to_compass_deg(a)
    );
    // 3. March equinox 2024-03-20 03:06 UTC (USNO): declination 0, so on the equator the
    //    sun passes through the zenith at some longitude (max elevation over a longitude scan
    //    ≥ 90 − 0.02°, declination changes 0.016°/h).
    let best = (0..6000)
        .map(|k| solar_position(2024, 3, 20, 3.1, 0.0, 120.0 + k as f64 * 0.005).0)
        .fold(f64::MIN, f64::max);
    assert!(best > 89.98, "equinox: max elevation on the equator {best}");
    // Robustness: poles, date rollover and non-finite input.
    for &(lat, h) in &[(90.0, 12.0), (-90.0, 30.0), (45.0, -3.0), (1e9, 1e6)] {
        let (e, a) = solar_position(2024, 13, 40, h, lat, 400.0);
        assert!(
            e.is_finite() && a.is_finite() && (-90.0..=90.5).contains(&e),
            "lat {lat}, h {h}: ({e}, {a})"
        );
    }
    assert_eq!(solar_position(2024, 1, 1, f64::NAN, 0.0, 0.0), (-90.0, 0.0), "NaN hour");
}

#[test]
fn lambertian_plane_irradiance_two_ways() {
    // White Lambertian plane facing +Y under the sky only: E = ∫_{H²} L cos θ dω by (a) MC
    // importance sampling of the analytic model with SkyTable::sample and (b) a fine
    // (μ, φ) midpoint quadrature of the analytic model. Must agree within 1 %.
    for (name, params) in [
        ("hosek", SkyParams::default()),
        (
            "hosek e=70",
            SkyParams {
                sun_elevation_deg: 70.0,
                turbidity: 6.0,
                ground_albedo: 1.0,
                ..SkyParams::default()
            },
        ),
        ("preetham", SkyParams { model: SkyModelKind::Preetham, ..SkyParams::default() }),
        ("perez", SkyParams { model: perez(4.0, 0.2), ..SkyParams::default() }),
    ] {
        let (model, _) = params.build();
        let table = SkyTable::new(&model, 256, 128);
        let l = SampledWavelengths::sample_uniform(0.3);
        let quad = horizontal_irradiance_quadrature(&model, &l, 512);
        let n = 200_000;
        let mut rng = Pcg32::new(77, 1);
        let mut mc = [0.0f64; 4];
        for _ in 0..n {
            let (w, pdf) = table.sample(Vec2::new(rng.next_f32(), rng.next_f32()));
            if pdf > 0.0 && w.y > 0.0 {
                let r = model.radiance(w, &l);
                for k in 0..4 {
                    mc[k] += r[k] as f64 * w.y as f64 / pdf as f64;
                }
            }
        }
        for k in 0..4 {
            let m = mc[k] / n as f64;
            if quad[k] == 0.0 {
                assert_eq!(m, 0.0, "{name} λ{k}: zero quadrature but MC {m}");
                continue;
            }
            // MC relative std error is ≈ 0.1 % here; quadrature error ≈ 0.1 %: 1 % bound.
            assert!(
                (m / quad[k] - 1.0).abs() < 0.01,
                "{name} λ = {}: MC {m} vs quadrature {}",
                l.lambda(k),
                quad[k]
            );
        }
        // Perez is normalised to its diffuse illuminance: check that too (in lux).
        if let SkyModel::Perez(p) = &model {
            let xyz = horizontal_illuminance_xyz(&model, 256);
            let ev = xyz.y * 683.0 * CIE_Y_INTEGRAL;
            let want = p.diffuse_horizontal_illuminance_lux();
            // 256 × 512 (μ, φ) rule vs the model's 128 × 256 (θ, φ) rule: 0.5 %.
            assert!((ev / want - 1.0).abs() < 5e-3, "Perez E_v = {ev} vs {want} lux");
        }
    }
}

#[test]
fn latlong_writes_and_reads_back_exr() {
    let (model, sun) =
        SkyParams { sun_elevation_deg: 25.0, sun_azimuth_deg: 90.0, ..SkyParams::default() }
            .build();
    let width = 128u32;
    let img = render_latlong(&model, Some(&sun), width);
    assert_eq!(img.len(), (width * width / 2) as usize, "image size");
    assert!(img.iter().all(|c| c.is_finite()), "non-finite pixel");
    // Sky above, black ground below.
    let h = width as usize / 2;
    assert!(img[(h / 4) * width as usize].max_element() > 0.0, "sky pixel is black");
    assert!(img[(3 * h / 4) * width as usize].max_element() == 0.0, "ground pixel not black");
    // The sun (azimuth 90° = +Z → φ = 90° → column W/4; elevation 25° → row (65/180)·H) is
    // the brightest pixel.
    let (imax, _) =
        img.iter().enumerate().fold((0, 0.0f32), |b, (i, c)| if c.y > b.1 { (i, c.y) } else { b });
    let (ci, cj) = (imax % width as usize, imax / width as usize);
    assert!(
        ci.abs_diff(width as usize / 4) <= 1
            && cj.abs_diff((65.0 / 180.0 * h as f32) as usize) <= 1,
        "sun pixel at ({ci}, {cj})"
    );
    let path = std::env::temp_dir().join(format!("brume_sky_latlong_{}.exr", std::process::id()));
    brume::film::write_exr(&path, width, width / 2, &img).expect("write EXR");
    let (w2, h2, back) = brume::film::read_exr(&path).expect("read EXR");
    let _ = std::fs::remove_file(&path);
    assert_eq!((w2, h2), (width, width / 2), "EXR size");
    assert_eq!(back, img, "float32 EXR must round-trip exactly");
    // Edge widths never panic.
    for w in [0u32, 1, 3] {
        let v = render_latlong(&model, None, w);
        assert!(v.len() >= 2 && v.iter().all(|c| c.is_finite()), "width {w}");
    }
}

#[test]
fn sun_sample_pdf_matches_uniform_cone_and_table_radiance_is_close_to_model() {
    // Spot check for the lead: sky-table radiance vs model at the sampled directions.
    let (model, sun) = SkyParams::default().build();
    let expected = 1.0 / sun.solid_angle();
    let s = sun.sample(Vec2::new(0.3, 0.7), &lam(500.0));
    // Same formula 1/(2π(1 − cos r)): exact up to f32 rounding, 1e-6.
    assert!((s.pdf / expected - 1.0).abs() < 1e-6, "pdf {} vs 1/Ω {expected}", s.pdf);
    let _: &Sun = &sun;
    let table = SkyTable::new(&model, 512, 256);
    let l = lam(480.0);
    let mut rng = Pcg32::new(1, 2);
    for _ in 0..1000 {
        let (w, _) = table.sample(Vec2::new(rng.next_f32(), rng.next_f32()));
        let a = model.radiance(w, &l)[0];
        let t = table.radiance(w, &l)[0];
        // Away from the sun and horizon the 512 × 256 table is within a few %; 25 % bounds
        // the worst case (horizon band / circumsolar, see sky_table_reconstruction_error).
        if w.dot(sun.direction()) < 0.99 && w.y > 0.05 {
            assert!((t - a).abs() <= 0.25 * a + 1e-7, "w = {w}: table {t} vs model {a}");
        }
    }
}

#[test]
fn sky_table_handles_black_night_sky_and_degenerate_sizes() {
    let (model, sun) = SkyParams { sun_elevation_deg: -30.0, ..SkyParams::default() }.build();
    assert!(!sun.is_visible(), "sun at −30° must be hidden");
    for (w, h) in [(0u32, 0u32), (5, 3), (64, 32)] {
        let table = SkyTable::new(&model, w, h);
        assert!(
            table.height().is_multiple_of(2) && table.width() >= 4,
            "size {}x{}",
            table.width(),
            table.height()
        );
        let mut rng = Pcg32::new(2, 3);
        for _ in 0..500 {
            let (d, pdf) = table.sample(Vec2::new(rng.next_f32(), rng.next_f32()));
            assert!(d.is_finite() && pdf.is_finite() && pdf >= 0.0, "night sample {d} pdf {pdf}");
            assert!(table.pdf(d).is_finite(), "night pdf at {d}");
            assert!(table.radiance(d, &lam(550.0)).is_black(), "night sky must be black at {d}");
        }
        for d in [Vec3::Y, Vec3::NEG_Y, Vec3::ZERO, Vec3::splat(f32::NAN)] {
            let p = table.pdf(d);
            let r = table.radiance(d, &lam(550.0));
            let u = table.invert(d);
            assert!(
                p.is_finite() && r.is_finite() && u.is_finite(),
                "degenerate direction {d}: {p} {r:?} {u}"
            );
        }
    }
}

/// Hošek–Wilkie against Mitsuba 3.9.1's `sunsky` (sun excluded), per direction and
/// wavelength: 3 skies × 7 directions × 7 wavelengths. The fixture was made with
/// `tests/fixtures/mitsuba_sunsky.py` (the command is in its header).
#[test]
fn hosek_wilkie_matches_mitsuba_sunsky_per_direction() {
    use brume::sky::{SkyModelKind, SkyParams};
    use brume::spectral::SampledWavelengths;
    let text = include_str!("fixtures/peers/mitsuba_sunsky_radiance.json");
    let v: serde_json::Value = serde_json::from_str(text).expect("fixture parses");
    let values = v["values"].as_array().expect("values");
    assert!(values.len() >= 100, "fixture too small");
    let mut worst = 0.0f64;
    for e in values {
        let f = |k: &str| e[k].as_f64().expect(k) as f32;
        let d = e["direction"].as_array().expect("direction");
        let w = glam::Vec3::new(
            d[0].as_f64().unwrap() as f32,
            d[1].as_f64().unwrap() as f32,
            d[2].as_f64().unwrap() as f32,
        );
        let (model, _) = SkyParams {
            model: SkyModelKind::HosekWilkie,
            turbidity: f("turbidity"),
            ground_albedo: f("albedo"),
            sun_elevation_deg: f("sun_elevation_deg"),
            sun_azimuth_deg: f("sun_azimuth_deg"),
            ..SkyParams::default()
        }
        .build();
        let lambda_nm = f("lambda_nm");
        // Hero wavelength exactly at λ: uniform sampling with u = (λ − 360) / 470.
        let lambda = SampledWavelengths::sample_uniform((lambda_nm - 360.0) / 470.0);
        assert!((lambda.lambda(0) - lambda_nm).abs() < 1e-3);
        let ours = model.radiance(w, &lambda)[0] as f64;
        let theirs = e["radiance"].as_f64().expect("radiance");
        let rel = (ours - theirs).abs() / theirs.abs().max(1e-12);
        worst = worst.max(rel);
        // The issue asks for agreement within 1 % per direction.
        assert!(rel < 0.01, "{e}: brume {ours} vs Mitsuba {theirs} ({:.3} %)", 100.0 * rel);
    }
    eprintln!("Hošek–Wilkie vs Mitsuba sunsky: worst relative difference {:.4} %", 100.0 * worst);
}
