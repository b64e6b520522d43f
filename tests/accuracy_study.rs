//! The accuracy study on a tiny interreflecting room (tests/fixtures/accuracy/room.toml):
//! the error falls at the Monte Carlo rate 1/√spp, a biased setting (max_depth 2: no
//! interreflection) plateaus, and the study writes its CSV, report and plot.
#![cfg(feature = "accuracy")]

use std::path::Path;

use brume::accuracy::{Reference, Study, StudyBase, Sweep, log_log_slope, run_study, write_study};
use brume::app::RenderSettings;
use brume::testing::render::TestRender;

fn room(max_depth: u32) -> StudyBase {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/accuracy/room.toml");
    // The file's scene and camera; the study sets its own size, samples and depth.
    let (scene, file) = TestRender::from_scene_file(&path, RenderSettings::default());
    let camera = file.camera.expect("room.toml has a camera");
    StudyBase {
        scene,
        settings: RenderSettings {
            width: 16,
            height: 16,
            spp: 16,
            max_depth,
            seed: 7,
            ..Default::default()
        },
        camera: Some(camera),
        fit_media: Vec::new(),
    }
}

fn sweeps(s: &[&str]) -> Vec<Sweep> {
    s.iter().map(|x| x.parse().expect("sweep parses")).collect()
}

fn curve(study: &Study, key: &str) -> Vec<(f64, f64)> {
    study
        .results
        .iter()
        .filter(|r| r.key.name() == key)
        .map(|r| (r.spp as f64, r.rel_rmse()))
        .collect()
}

#[test]
fn error_falls_as_one_over_sqrt_spp_and_a_biased_depth_plateaus() {
    // Reference 4096 spp: its relMSE (≈ 0.16·16/4096 ≈ 6e-4, from the 16-spp error) is
    // ≈ 3 % of the smallest relMSE studied (128 spp, ≈ 0.02), so it barely bends the slope.
    let base = room(16);
    let full = run_study(
        &base,
        &Reference::Render { spp: 4096 },
        &sweeps(&["spp=2,8,32,128", "max_depth=1,2,16"]),
        2,
        |_| {},
    )
    .expect("study runs");
    assert!(full.results.iter().all(|r| r.bad_samples == 0), "bad samples in the study");
    let slope = log_log_slope(&curve(&full, "spp"));
    // ±0.15 is the tolerance: 256 pixels × 2 seeds give each relMSE a relative
    // spread of about 6 %, which moves a 4-point slope over a 64× range by ≲ 0.03; what is
    // left covers the gain of the scrambled-Sobol sampler at low spp.
    assert!((slope + 0.5).abs() <= 0.15, "log-log slope of rel. RMSE vs spp = {slope}, want −0.5");

    // max_depth 1 sees emitters only, and the camera does not see the panel: all the light
    // is missing (bias −1).
    let d1 = full.results.iter().find(|r| r.key.name() == "max_depth" && r.value == "1").unwrap();
    assert!(d1.rel_bias.0 < -0.5, "max_depth 1 bias {:?} should be strongly negative", d1.rel_bias);

    // With max_depth 2 (direct light only: no interreflection between the albedo-0.75
    // walls) the error stops falling with spp: the bias dominates.
    let biased = run_study(
        &room(2),
        &Reference::Image(full.reference.linear.clone()),
        &sweeps(&["spp=2,8,32,128"]),
        2,
        |_| {},
    )
    .expect("biased study runs");
    let flat = log_log_slope(&curve(&biased, "spp"));
    // A plateau: |slope| < 0.1 means a 64× increase in spp changes the error by under 35 %
    // (the unbiased −0.5 divides it by 8); measured ≈ −0.014, the noise part fading under
    // the fixed bias.
    assert!(flat.abs() < 0.1, "max_depth 2: slope {flat}, expected a plateau (≈ 0)");
    let e_hi = curve(&biased, "spp").last().unwrap().1;
    let e_full = curve(&full, "spp").last().unwrap().1;
    assert!(e_hi > 3.0 * e_full, "at 128 spp the biased error {e_hi} should exceed 3× {e_full}");
}

#[test]
fn study_writes_csv_report_and_plot() {
    let base = room(16);
    let study = run_study(
        &StudyBase {
            settings: RenderSettings { width: 8, height: 8, ..base.settings.clone() },
            ..base.clone()
        },
        &Reference::Render { spp: 64 },
        &sweeps(&["spp=2,8", "wavelengths=1,4"]),
        2,
        |_| {},
    )
    .expect("study runs");
    let dir = std::env::temp_dir().join(format!("brume-accuracy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    write_study(&study, &dir, "room", brume::film::ToneMap::Aces).expect("study written");
    let csv = std::fs::read_to_string(dir.join("results.csv")).expect("CSV");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "header + 4 settings:\n{csv}");
    assert!(lines[0].starts_with("sweep,value,spp,seconds"), "header: {}", lines[0]);
    assert!(lines[1].starts_with("spp,2,2,"), "first row: {}", lines[1]);
    let report = std::fs::read_to_string(dir.join("report.md")).expect("report");
    assert!(report.contains("| wavelengths | 1 |"), "report table row missing:\n{report}");
    assert!(report.contains("![](reference.png)"), "report images missing");
    let plot = image::open(dir.join("accuracy.png")).expect("plot decodes");
    assert_eq!((plot.width(), plot.height()), brume::accuracy::plot::PLOT_SIZE, "plot size");
    for name in ["reference.png", "reference.exr", "spp-2.png", "wavelengths-1.png"] {
        assert!(dir.join(name).is_file(), "{name} missing");
    }
    // One wavelength per path has the same mean (it is unbiased) but more noise.
    let (w1, w4) = (&study.results[2], &study.results[3]);
    assert!(w1.rel_mse.0 > w4.rel_mse.0, "1 wavelength should be noisier: {w1:?} vs {w4:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_accuracy_command_end_to_end() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/accuracy/room.toml");
    let dir = std::env::temp_dir().join(format!("brume-accuracy-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_brume"))
            .args(["accuracy", scene.to_str().unwrap(), "-o", dir.to_str().unwrap()])
            .args(["--width", "8", "--height", "8", "--reference-spp", "32", "--repeats", "2"])
            .args(extra)
            .output()
            .expect("run brume")
    };
    let out = run(&["--sweep", "spp=2,4", "--sweep", "max_depth=1,16", "-q"]);
    assert!(out.status.success(), "accuracy failed: {}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("results.csv")).expect("results.csv");
    assert_eq!(csv.lines().count(), 5, "header + 4 settings:\n{csv}");
    for name in ["report.md", "accuracy.png", "reference.png", "max_depth-1.png"] {
        assert!(dir.join(name).is_file(), "{name} missing");
    }
    let bad = run(&["--sweep", "colour=1,2"]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success(), "an unknown sweep key must fail");
    assert!(stderr.contains("unknown sweep key `colour`"), "error names the key: {stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
