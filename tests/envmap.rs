//! Lat-long environment maps as a sky: the `brume sky` → EXR → envmap round trip (per
//! direction and through a render), rotation, Radiance .hdr input, sampling (χ², pdf and
//! inversion), and one bad file per failure mode.

mod common;

use std::path::{Path, PathBuf};

use brume::app::{CameraOverride, DevelopedImage, RenderSettings, Renderer};
use brume::camera::Camera;
use brume::scene::{SkyDesc, SkyModelDesc, SunDesc, SunPosition};
use brume::sky::envmap::{EnvMapImage, envmap_table, load_envmap_image};
use brume::sky::{
    EnvMapErrorKind, SkyModel, SkyParams, SkyTable, SpectralBasis, load_envmap, render_latlong,
};
use brume::spectral::luminance;
use common::chi2::*;
use common::scenes::*;
use glam::{Vec2, Vec3};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("brume-envmap-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(rel)
}

/// Film luminance of the analytic model towards `w` (exact in λ through its basis).
fn model_luminance(model: &SkyModel, w: Vec3) -> f32 {
    let wts = model.basis_weights(w);
    let xyz = model.basis().channel_xyz();
    (0..model.basis().channels()).map(|c| wts[c] * xyz[c].y).sum::<f32>().max(0.0)
}

/// Write `brume sky`'s image of `params` (no sun) as an EXR; returns its path.
fn sky_exr(dir: &Path, params: &SkyParams, width: u32) -> PathBuf {
    let (model, _) = params.build();
    let img = render_latlong(&model, None, width);
    let path = dir.join("sky.exr");
    brume::film::write_exr(&path, width, width / 2, &img).expect("write sky EXR");
    path
}

/// Stratified directions above the horizon with θ < `theta_max_deg`.
fn upper_directions(n: usize, theta_max_deg: f32) -> Vec<Vec3> {
    let mut out = Vec::new();
    let c_min = theta_max_deg.to_radians().cos();
    for i in 0..n {
        for j in 0..2 * n {
            let cos_t = 1.0 - (1.0 - c_min) * (i as f32 + 0.37) / n as f32;
            let phi = std::f32::consts::TAU * (j as f32 + 0.61) / (2 * n) as f32;
            let s = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            out.push(Vec3::new(s * phi.cos(), cos_t, s * phi.sin()));
        }
    }
    out
}

#[test]
fn exr_round_trip_matches_the_sky_table_and_the_analytic_model() {
    let dir = scratch("roundtrip");
    let params = SkyParams { sun_elevation_deg: 25.0, sun_azimuth_deg: 30.0, ..Default::default() };
    let (model, _) = params.build();
    let path = sky_exr(&dir, &params, 512);
    let (env, stats) = load_envmap(&path, 1.0, 0.0).expect("load envmap");
    assert_eq!(stats.table_size, (512, 256), "table size");
    assert_eq!(env.basis(), SpectralBasis::LinearRgb, "envmap basis");
    // The same cells as the analytic model's own 512 × 256 table: above the last row centre
    // (θ < 89.5°) both interpolate the same pixel-centre values, so they agree up to the
    // RGB → XYZ round trip in f32 (≈ 1e-5 relative; 1e-4 allowed). A flipped or shifted
    // convention would differ by tens of per cent near the sun.
    let table = SkyTable::new(&model, 512, 256);
    let dirs = upper_directions(120, 89.5);
    let mut worst = 0.0f32;
    for &w in &dirs {
        let (a, b) = (env.luminance(w), table.luminance(w));
        let e = (a - b).abs() / b.max(1e-12);
        worst = worst.max(e);
        assert!(e < 1e-4, "direction {w}: envmap Y {a} vs sky table Y {b}");
    }
    // Against the analytic model: the table's documented interpolation error at 512 × 256
    // (max 0.91 %, rms 0.071 % for this class of sky); bounds 1.5 % and 0.15 %.
    let (mut max_e, mut sum2) = (0.0f32, 0.0f64);
    for &w in &dirs {
        let (a, b) = (env.luminance(w), model_luminance(&model, w));
        let e = (a - b).abs() / b.max(1e-12);
        max_e = max_e.max(e);
        sum2 += (e as f64).powi(2);
    }
    let rms = (sum2 / dirs.len() as f64).sqrt();
    eprintln!("envmap vs analytic: max {max_e:.4}, rms {rms:.5}; vs table max {worst:.2e}");
    assert!(max_e < 0.015 && rms < 0.0015, "envmap vs analytic: max {max_e}, rms {rms}");
    // Chromaticity too: the RGB → spectrum basis reproduces the map's XYZ (not only Y).
    let w = Vec3::new(0.3, 0.5, 0.2).normalize();
    let lambda_xyz = |t: &SkyTable| {
        brume::spectral::integrate_xyz_1nm(|l| {
            t.radiance(w, &brume::spectral::SampledWavelengths::sample_uniform((l - 360.0) / 470.0))
                [0]
        })
    };
    let (xa, xb) = (lambda_xyz(&env), lambda_xyz(&table));
    // Both are 1 nm sums of interpolated spectra of the same pixel: 1e-3 relative (the hero
    // wavelength of `sample_uniform` is within 1e-4 nm of the integer nm).
    assert!((xa - xb).abs().max_element() < 1e-3 * xb.max_element(), "XYZ {xa} vs {xb}");
}

#[test]
fn rotation_turns_the_map_like_the_sun_azimuth() {
    let dir = scratch("rotation");
    let params = SkyParams { sun_elevation_deg: 30.0, sun_azimuth_deg: 10.0, ..Default::default() };
    let path = sky_exr(&dir, &params, 512);
    let (env, _) = load_envmap(&path, 2.0, 47.0).expect("load envmap");
    let turned = SkyParams { sun_azimuth_deg: 57.0, ..params };
    let (model, _) = turned.build();
    let dirs = upper_directions(60, 89.0);
    let (mut max_e, mut sum2) = (0.0f32, 0.0f64);
    for &w in &dirs {
        let (a, b) = (0.5 * env.luminance(w), model_luminance(&model, w));
        let e = (a - b).abs() / b.max(1e-12);
        max_e = max_e.max(e);
        sum2 += (e as f64).powi(2);
    }
    let rms = (sum2 / dirs.len() as f64).sqrt();
    // Interpolation error only (the rotated lookups fall between texel centres): same
    // bounds as the unrotated round trip. A rotation in the wrong sense (−47°) puts the
    // brightening around the sun 94° away: errors of 50 % and more.
    assert!(max_e < 0.015 && rms < 0.0015, "rotated envmap: max {max_e}, rms {rms}");
    // Sampling follows the rotation: the pdf of a direction equals the pdf of the unrotated
    // table at the direction turned back by 47° (exact up to f32 rotation round-off).
    let (plain, _) = load_envmap(&path, 1.0, 0.0).expect("load envmap");
    let r = (-47f32).to_radians();
    for &w in dirs.iter().step_by(97) {
        let back = Vec3::new(w.x * r.cos() - w.z * r.sin(), w.y, w.x * r.sin() + w.z * r.cos());
        let (a, b) = (env.pdf(w), plain.pdf(back));
        // Same cell unless the direction sits within f32 round-off of a cell edge: 1e-3.
        assert!((a - b).abs() <= 1e-3 * b.max(1e-6), "pdf at {w}: {a} vs unrotated {b}");
    }
}

#[test]
fn hdr_file_reads_in_the_same_convention() {
    let dir = scratch("hdr");
    let (w, h) = (16u32, 8u32);
    // A map whose colour encodes its own texel: R = column, G = row, B = 1 (+ 0.25 so no
    // texel is black).
    let px: Vec<image::Rgb<f32>> = (0..w * h)
        .map(|k| image::Rgb([(k % w) as f32 + 0.25, (k / w) as f32 + 0.25, 1.0]))
        .collect();
    let path = dir.join("map.hdr");
    {
        let file = std::fs::File::create(&path).expect("create .hdr");
        image::codecs::hdr::HdrEncoder::new(std::io::BufWriter::new(file))
            .encode(&px, w as usize, h as usize)
            .expect("encode .hdr");
    }
    let img = load_envmap_image(&path).expect("load .hdr");
    assert_eq!((img.width, img.height), (16, 8), "size");
    for (k, c) in img.rgb.iter().enumerate() {
        let want = Vec3::new((k % 16) as f32 + 0.25, (k / 16) as f32 + 0.25, 1.0);
        // RGBE keeps 8 mantissa bits of the largest component (≤ 15.25 here): 1/128 of it.
        let tol = want.max_element() / 128.0;
        assert!((*c - want).abs().max_element() <= tol, "texel {k}: {c} vs {want}");
    }
    // Row 0 is the top (zenith): G = row grows downwards, so looking up gives G ≈ 0.25.
    let (table, _) = envmap_table(&img, 1.0, 0.0).expect("table");
    let up = table.luminance(Vec3::Y);
    let down = table.luminance(-Vec3::Y);
    assert!(down > up, "row 0 must be the zenith: Y(up) {up} vs Y(down) {down}");
}

/// A synthetic map with structure everywhere (also below the horizon): a gradient, a
/// bright spot below the horizon and a coloured band.
fn synthetic_map(w: usize, h: usize) -> EnvMapImage {
    let rgb = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            let (u, v) = ((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
            let spot = if (u - 0.7).abs() < 0.05 && (v - 0.75).abs() < 0.06 { 40.0 } else { 0.0 };
            let band = if (v - 0.3).abs() < 0.05 { Vec3::new(2.0, 0.2, 0.1) } else { Vec3::ZERO };
            Vec3::splat(0.2 + u) + band + Vec3::new(spot, spot * 0.8, spot * 0.5)
        })
        .collect();
    EnvMapImage { width: w, height: h, rgb }
}

#[test]
fn envmap_sampling_chi2_pdf_and_inversion() {
    let img = synthetic_map(64, 32);
    let (table, _) = envmap_table(&img, 1.0, 30.0).expect("table");
    chi2_sphere(
        "envmap",
        400_000,
        |u, _| {
            let (w, pdf) = table.sample(u);
            (pdf > 0.0).then_some(w)
        },
        |w| table.pdf(w),
    )
    .assert_ok();
    // The pdf integrates to 1 over the sphere (GL3 quadrature on a grid finer than the
    // map's cells; cell edges cost < 0.2 %).
    check_normalised_sphere("envmap", |w| table.pdf(w), 1.0, 2e-3);
    // `sample`'s pdf is `pdf()` at the sampled direction (f32 round trip through angles).
    check_sample_pdf_consistency(
        "envmap",
        20_000,
        9,
        |u, _| {
            let (w, pdf) = table.sample(u);
            (pdf > 0.0).then_some((w, pdf))
        },
        |w| table.pdf(*w),
        1e-3,
    );
    // invert(sample(u)) = u (away from cell edges the map is a smooth bijection; 1e-3 covers
    // the f32 round trip through atan2/acos).
    let mut rng = brume::sampling::Pcg32::new(4, 2);
    for _ in 0..5000 {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let (w, pdf) = table.sample(u);
        if pdf > 0.0 {
            let back = table.invert(w);
            assert!((back - u).abs().max_element() < 1e-3, "invert(sample({u})) = {back}");
        }
    }
}

#[test]
fn out_of_gamut_texels_never_give_negative_radiance() {
    let mut img = synthetic_map(8, 4);
    img.rgb[5] = Vec3::new(2.0, -0.5, 0.1);
    img.rgb[6] = Vec3::new(-1.0, -1.0, 0.2);
    let (table, stats) = envmap_table(&img, 1.0, 0.0).expect("table");
    assert_eq!(stats.desaturated, 2, "two texels gamut-mapped");
    let mut rng = brume::sampling::Pcg32::new(1, 1);
    for _ in 0..2000 {
        let w = brume::sampling::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
        let l = brume::spectral::SampledWavelengths::sample_visible(rng.next_f32());
        let r = table.radiance(w, &l);
        assert!((0..4).all(|i| r[i].is_finite() && r[i] >= 0.0), "radiance {r:?} at {w}");
    }
    // The desaturated texel keeps its luminance (checked on the texel centre).
    let (u, v) = (5.5 / 8.0, 0.5 / 4.0);
    let (t, p) = (std::f32::consts::PI * v, std::f32::consts::TAU * u);
    let w = Vec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin());
    let want = luminance(Vec3::new(2.0, -0.5, 0.1));
    let got = table.luminance(w);
    // Bilinear weights at the exact centre are (1, 0) up to f32 rounding of the angles.
    assert!((got - want).abs() < 1e-3 * want, "luminance {got} vs {want}");
}

/// Render a white Lambertian plane seen from above under `sky` (no sun light).
fn render_plane(sky: SkyModelDesc) -> (f64, f64) {
    let mut s = scene(vec![ground_quad(1e4, 0)], vec![lambert([1.0; 3])]);
    s.sky = Some(SkyDesc { model: sky, turbidity: Some(3.0), ground_albedo: Some(0.3) });
    s.sun = Some(SunDesc {
        position: SunPosition::Angles { elevation_deg: 25.0, azimuth_deg: 30.0 },
        angular_diameter_deg: None,
        enabled: false,
    });
    let camera =
        Camera::look_at(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 0.0, -0.01), Vec3::Z, 0.3);
    let settings =
        RenderSettings { width: 16, height: 16, spp: 192, max_depth: 2, ..Default::default() };
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera));
    r.set_scene(s);
    let stats = r.run().expect("render");
    assert_eq!(stats.bad_samples, 0, "the film rejected samples");
    let img = r.world().resource::<DevelopedImage>().clone();
    mean_and_se(&luminances(&img.linear))
}

#[test]
fn plane_lit_by_the_envmap_matches_the_plane_lit_by_the_analytic_sky() {
    let dir = scratch("plane");
    let params = SkyParams { sun_elevation_deg: 25.0, sun_azimuth_deg: 30.0, ..Default::default() };
    let path = sky_exr(&dir, &params, 512);
    let (a, sa) = render_plane(SkyModelDesc::HosekWilkie);
    let (b, sb) = render_plane(SkyModelDesc::EnvMap { path, scale: 1.0, rotation_deg: 0.0 });
    eprintln!("plane: analytic sky {a:.6} ± {sa:.1e}, envmap {b:.6} ± {sb:.1e}");
    // Both are table interpolations of the same model (256 × 128 vs 512 × 256), whose
    // irradiance integrals differ by < 0.3 % (rms per-direction errors 0.22 % and 0.07 %);
    // plus 4 combined standard errors of noise.
    let tol = 0.003 * a + 4.0 * (sa * sa + sb * sb).sqrt();
    assert!(sa < 0.005 * a && sb < 0.005 * b, "noise too large for the test: {sa}, {sb}");
    assert!((a - b).abs() < tol, "analytic {a} vs envmap {b} (tolerance {tol})");
}

#[test]
fn bad_envmap_files_are_clear_errors_naming_the_file() {
    type KindCheck = fn(&EnvMapErrorKind) -> bool;
    let cases: [(&str, KindCheck); 4] = [
        ("bad/envmap_not_2to1.exr", |k| {
            matches!(k, EnvMapErrorKind::NotLatLong { width: 6, height: 4 })
        }),
        ("bad/envmap_truncated.exr", |k| matches!(k, EnvMapErrorKind::Decode(_))),
        ("bad/envmap_garbage.hdr", |k| matches!(k, EnvMapErrorKind::Decode(_))),
        ("bad/envmap_nan.exr", |k| matches!(k, EnvMapErrorKind::NonFinite { x: 3, y: 1, .. })),
    ];
    for (rel, want) in cases {
        let path = fixture(rel);
        match load_envmap(&path, 1.0, 0.0) {
            Ok(_) => panic!("{rel} loaded but should fail"),
            Err(e) => {
                let msg = e.to_string();
                assert!(msg.contains(&path.display().to_string()), "names the file: {msg}");
                assert!(!msg.contains('\n'), "one line: {msg}");
                assert!(want(&e.kind), "{rel}: unexpected error kind {:?}", e.kind);
            }
        }
    }
    let missing = fixture("bad/no_such_map.exr");
    let e = load_envmap(&missing, 1.0, 0.0).expect_err("missing file fails");
    assert!(matches!(e.kind, EnvMapErrorKind::Io(_)), "missing: {:?}", e.kind);
    let e = load_envmap(&fixture("bad/garbage.obj"), 1.0, 0.0).expect_err("wrong format");
    assert!(matches!(e.kind, EnvMapErrorKind::UnknownFormat(_)), "format: {:?}", e.kind);
    let ok = fixture("good/envmap_4x2.exr");
    let e = load_envmap(&ok, -1.0, 0.0).expect_err("negative scale fails");
    assert!(matches!(e.kind, EnvMapErrorKind::InvalidOption(_)), "scale: {:?}", e.kind);
    assert!(load_envmap(&ok, 1.0, 0.0).is_ok(), "the good 4×2 fixture loads");
}

/// Regenerates the envmap fixtures (run once, by hand):
/// `cargo test --release --test envmap -- --ignored regenerate_envmap_fixtures`.
#[test]
#[ignore]
fn regenerate_envmap_fixtures() {
    let write = |rel: &str, w: u32, h: u32, px: &[Vec3]| {
        brume::film::write_exr(&fixture(rel), w, h, px).expect("write fixture");
    };
    let grey = |n: u32| vec![Vec3::splat(0.5); n as usize];
    write("good/envmap_4x2.exr", 4, 2, &grey(8));
    write("bad/envmap_not_2to1.exr", 6, 4, &grey(24));
    let mut nan = grey(8);
    nan[7] = Vec3::new(0.5, f32::NAN, 0.5);
    write("bad/envmap_nan.exr", 4, 2, &nan);
    let whole = std::fs::read(fixture("good/envmap_4x2.exr")).expect("read");
    std::fs::write(fixture("bad/envmap_truncated.exr"), &whole[..whole.len() / 2])
        .expect("write truncated");
    std::fs::write(
        fixture("bad/envmap_garbage.hdr"),
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\nthis is not a pixel header\n",
    )
    .expect("write garbage");
}

#[test]
fn scene_file_envmap_resolves_against_the_scene_file() {
    let (_, s) = brume::scene::load_scene_file(&fixture("good/sky_envmap.toml")).expect("load");
    match s.sky.map(|d| d.model) {
        Some(SkyModelDesc::EnvMap { path, scale, rotation_deg }) => {
            assert_eq!(path, fixture("good/envmap_4x2.exr"), "path relative to the scene file");
            assert_eq!((scale, rotation_deg), (0.5, -90.0), "scale and rotation");
        }
        other => panic!("expected an envmap sky, got {other:?}"),
    }
}
