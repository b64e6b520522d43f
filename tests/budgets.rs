//! `brume render --time`, `--target-error` and Ctrl-C: the render stops between passes, the
//! stats line reports the achieved error estimate, and the estimate is honest.

#[path = "common/cli.rs"]
mod cli;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use brume::app::{FilmBuffer, RenderSettings, Renderer, StopReason};
use brume::testing::render::TestRender;
use cli::{repo, scratch};

/// The stats line's `estimated relative error: X`.
fn reported_error(stderr: &str) -> Option<f64> {
    let tail = stderr.split("estimated relative error: ").nth(1)?;
    tail.split(',').next()?.trim().parse().ok()
}

#[test]
fn time_budget_via_the_cli_reports_its_stop_reason() {
    // The CLI wiring only: `--time` reaches the renderer, the stats line names the stop and
    // the image is written. How the budget stops the render is checked in-process below,
    // on `RenderStats`, not by timing processes (a loaded machine makes that flaky).
    let d = scratch("time");
    let png = d.join("t.png");
    let out = Command::new(env!("CARGO_BIN_EXE_brume"))
        .args(["render", &repo("scenes/platforms.toml"), "--width", "64", "--height", "36"])
        .args(["--time", "1s", "--spp", "1000000", "-o", png.to_str().unwrap()])
        .output()
        .expect("run brume");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "render failed: {stderr}");
    assert!(stderr.contains("stopped: time budget reached"), "stop reason: {stderr}");
    assert!(png.is_file(), "image written");
    assert!(reported_error(&stderr).is_some_and(|e| e > 0.0), "error estimate: {stderr}");
}

/// Samples per pass at 64 × 36 px: the pass size rule gives min(262 144 / pixels, 16).
const PASS_SPP_64X36: u32 = 16;

#[test]
fn time_budget_stops_between_whole_passes() {
    let spp = 1 << 20;
    let settings = RenderSettings {
        width: 64,
        height: 36,
        spp,
        max_depth: 8,
        time_budget: Some(Duration::from_millis(300)),
        ..Default::default()
    };
    let stats = room(settings).run().expect("render");
    assert_eq!(stats.stop, StopReason::TimeBudget, "{stats:?}");
    // At least one whole pass runs before the budget is checked, and the render stops
    // between passes, long before the 2²⁰ spp asked for (that would take hours).
    assert!(stats.samples_per_pixel >= PASS_SPP_64X36, "no whole pass: {stats:?}");
    assert_eq!(stats.samples_per_pixel % PASS_SPP_64X36, 0, "stopped mid-pass: {stats:?}");
    assert!(stats.samples_per_pixel < spp, "the budget did not stop it: {stats:?}");
    assert_eq!(stats.bad_samples, 0, "{stats:?}");
    assert!(stats.error_estimate.is_finite() && stats.error_estimate > 0.0, "{stats:?}");
}

#[test]
fn without_a_budget_every_sample_is_rendered() {
    // 40 spp = two 16-spp passes and a last pass of the 8 that remain.
    let settings =
        RenderSettings { width: 64, height: 36, spp: 40, max_depth: 4, ..Default::default() };
    let stats = room(settings).run().expect("render");
    assert_eq!(stats.stop, StopReason::Samples, "{stats:?}");
    assert_eq!(stats.samples_per_pixel, 40, "{stats:?}");
    assert!(stats.rays >= 40 * 64 * 36, "at least one camera ray per sample: {stats:?}");
}

#[test]
fn bad_budgets_are_errors_naming_the_flag() {
    for (args, needle) in [
        (["--time", "0s"], "--time"),
        (["--time", "3 parsecs"], "--time"),
        (["--target-error", "0"], "target error"),
        (["--target-error", "nan"], "target error"),
        (["--wavelengths", "3"], "wavelengths"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_brume"))
            .args(["render", &repo("tests/fixtures/accuracy/room.toml")])
            .args(args)
            .args(["-o", "/nonexistent/never.png"])
            .output()
            .expect("run brume");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        assert!(stderr.contains(needle), "{args:?}: `{stderr}` should name `{needle}`");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
}

fn room(settings: RenderSettings) -> Renderer {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/accuracy/room.toml");
    // The file's scene and camera, with the test's settings rather than its [render].
    let (scene, file) = TestRender::from_scene_file(&path, RenderSettings::default());
    let camera = file.camera.expect("camera");
    TestRender::new(settings).camera(camera).renderer(scene)
}

fn luminance(r: &Renderer) -> Vec<f64> {
    let film = &r.world().resource::<FilmBuffer>().0;
    film.to_linear_srgb().iter().map(|&c| brume::spectral::luminance(c) as f64).collect()
}

#[test]
fn target_error_stops_when_reached_and_the_estimate_is_honest() {
    let base = RenderSettings { width: 16, height: 16, max_depth: 16, ..Default::default() };
    let target = 0.15;
    let mut r =
        room(RenderSettings { spp: 1 << 16, target_error: Some(target), seed: 3, ..base.clone() });
    let stats = r.run().expect("render");
    assert_eq!(stats.stop, StopReason::TargetError, "{stats:?}");
    assert!(stats.error_estimate <= target, "estimate {} above the target", stats.error_estimate);
    // Stopped as soon as reached: one pass (16 spp here) earlier it was still above.
    let per_pass = 16;
    assert!(stats.samples_per_pixel > per_pass, "took only one pass: {stats:?}");
    let mut earlier =
        room(RenderSettings { spp: stats.samples_per_pixel - per_pass, seed: 3, ..base.clone() });
    let e_before = earlier.run().expect("render").error_estimate;
    assert!(e_before > target, "one pass earlier the estimate {e_before} was already ≤ {target}");

    // Honesty: the estimate against the actual error versus a 32× higher-spp reference
    // (whose own error, ≈ target/5.7, adds ≈ 1.5 % to the actual error in quadrature).
    let test = luminance(&r);
    let mut reference =
        room(RenderSettings { spp: stats.samples_per_pixel * 32, seed: 99, ..base.clone() });
    reference.run().expect("reference");
    // The estimate's own quantity (brume::film::error), measured against the reference.
    let actual = brume::film::error::relative_error_against(16, &test, &luminance(&reference))
        .unwrap_or(f64::NAN);
    let ratio = stats.error_estimate / actual;
    eprintln!("estimate {} actual {actual} ratio {ratio}", stats.error_estimate);
    // Stated factor: the estimate is within ×/÷ 1.5 of the actual error. It is the
    // split-half estimate (`Pixel::mean_y_split_variance`), which errs high where the
    // Owen-scrambled halves' errors are negatively correlated (measured 1.00× on this room;
    // the per-sample variance before it gave 1.05–1.1×); 256 pixels give the actual error,
    // and the estimate (one squared difference per pixel), a relative spread of ≈ 6 % each.
    assert!(
        (1.0 / 1.5..=1.5).contains(&ratio),
        "estimate {} vs actual {actual}",
        stats.error_estimate
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_and_still_writes_the_image() {
    let d = scratch("ctrlc");
    let png = d.join("c.png");
    let child = Command::new(env!("CARGO_BIN_EXE_brume"))
        .args(["render", &repo("tests/fixtures/accuracy/room.toml"), "--width", "64"])
        .args(["--height", "64", "--spp", "1000000", "-o", png.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start brume");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
    assert!(killed.is_ok_and(|s| s.success()), "kill -INT failed");
    let start = Instant::now();
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    // 130 = 128 + SIGINT: interrupted, but it handled the signal and wrote the image.
    assert_eq!(out.status.code(), Some(130), "exit status: {stderr}");
    assert!(stderr.contains("interrupted"), "stats line: {stderr}");
    assert!(start.elapsed().as_secs_f64() < 5.0, "took too long to stop after Ctrl-C");
    let img = image::open(&png).expect("the image so far was written and decodes");
    assert_eq!((img.width(), img.height()), (64, 64));
    let files = std::fs::read_dir(&d).unwrap().count();
    assert_eq!(files, 1, "no temporary files left beside the image");
}
