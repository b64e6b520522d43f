//! Validation of the film's error estimate (`--target-error`'s quantity,
//! [`brume::film::error`]) against the error measured from two renders with independent
//! seeds ([`brume::film::measured_relative_error`]): within ×/÷ 1.5 on the shipped scenes
//! (always run) and on three shared assets (`#[ignore]`d: they need `../shared`; run them
//! with `BRUME_SHARED_DIR=/path/to/shared cargo test --release --test error_estimate --
//! --ignored --nocapture`, which also prints the table in `docs/budgets.md`).

use std::path::{Path, PathBuf};

use brume::app::{FilmBuffer, RenderSettings, Renderer, StopReason};
use brume::film::{Film, error::rms_over_mean_error, measured_relative_error};

/// Both ways: estimate / measured must lie in [1/1.5, 1.5] (issue 13's bound).
const RATIO: f64 = 1.5;

/// One row of the validation table.
struct Row {
    name: String,
    estimate: f64,
    measured: f64,
    old_estimate: f64,
}

fn film_of(scene: &Path, sky: Option<&str>, seed: u64, spp: u32, w: u32, h: u32) -> Film {
    let l = brume::app::load_scene_or_asset(scene)
        .unwrap_or_else(|e| panic!("{} loads: {e}", scene.display()));
    let mut loaded = l.loaded;
    if let Some(model) = sky {
        loaded.sky = brume::scene::sky_from_flags(Some(model), None, None)
            .unwrap_or_else(|e| panic!("sky {model}: {e}"));
    }
    let mut s = brume::app::settings_from_scene(l.file.as_ref(), &loaded).expect("settings");
    (s.width, s.height, s.spp, s.seed) = (w, h, spp, seed);
    let mut r = Renderer::new(s);
    if let Some(f) = &l.file {
        let (c, o) =
            (brume::app::camera_from_scene_file(f), brume::app::camera_options_from_scene_file(f));
        brume::app::insert_camera_resources(r.world_mut(), c, o);
    }
    r.set_scene(loaded);
    r.run().unwrap_or_else(|e| panic!("{} renders: {e}", scene.display()));
    r.world_mut().remove_resource::<FilmBuffer>().map(|f| f.0).unwrap_or_else(|| Film::new(0, 0))
}

/// Render `scene` twice (seeds 1 and 2) and compare the estimate (geometric mean of the two
/// renders' own estimates) with the error measured between them.
fn validate(name: &str, scene: &Path, sky: Option<&str>, spp: u32) -> Row {
    let (w, h) = (160, 90);
    let (a, b) = (film_of(scene, sky, 1, spp, w, h), film_of(scene, sky, 2, spp, w, h));
    let y = |f: &Film| f.pixels().iter().map(|p| p.mean_y()).collect::<Vec<f64>>();
    let measured = measured_relative_error(w, &y(&a), &y(&b)).unwrap_or(f64::NAN);
    let estimate = (a.relative_error_estimate() * b.relative_error_estimate()).sqrt();
    let old_estimate = rms_over_mean_error(&a);
    Row { name: format!("{name} ({spp} spp)"), estimate, measured, old_estimate }
}

fn check(rows: &[Row]) {
    println!("| scene | estimate | measured | estimate / measured | previous estimate |");
    println!("|---|---|---|---|---|");
    for r in rows {
        println!(
            "| {} | {:.4} | {:.4} | {:.2} | {:.3} |",
            r.name,
            r.estimate,
            r.measured,
            r.estimate / r.measured,
            r.old_estimate
        );
    }
    for r in rows {
        let q = r.estimate / r.measured;
        assert!(
            q.is_finite() && (1.0 / RATIO..=RATIO).contains(&q),
            "{}: estimate {} vs measured {} (ratio {q:.3}) outside [1/{RATIO}, {RATIO}]",
            r.name,
            r.estimate,
            r.measured,
        );
    }
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn shared() -> PathBuf {
    std::env::var_os("BRUME_SHARED_DIR").map(PathBuf::from).unwrap_or_else(|| repo("../shared"))
}

#[test]
fn estimate_matches_measured_error_on_the_shipped_scenes() {
    let rows = vec![
        validate("platforms.toml", &repo("scenes/platforms.toml"), None, 16),
        validate("streetlamp.toml", &repo("scenes/streetlamp.toml"), None, 16),
        validate("hard/sun_horizon.toml", &repo("scenes/hard/sun_horizon.toml"), None, 16),
    ];
    check(&rows);
}

#[test]
#[ignore = "needs ../shared/assets (or BRUME_SHARED_DIR); see the module docs"]
fn estimate_matches_measured_error_on_shared_assets() {
    let s = shared();
    let gltf = |n: &str| s.join(format!("assets/gltf/{n}/glTF-Binary/{n}.glb"));
    let helmet = gltf("DamagedHelmet");
    let rows = vec![
        // The helmet's smooth, sky-lit metal is where Owen-scrambled Sobol points beat
        // independent samples most: the per-sample-variance estimate erred high by 1.6× at
        // 16 spp and 1.94× at 64 spp, growing with n. The split-half estimate
        // (`Pixel::mean_y_split_variance`) errs high by a factor that does not grow with n,
        // so the helmet is held to the same ×/÷ 1.5 at 16, 64 and 256 spp.
        validate("DamagedHelmet --sky hosek-wilkie", &helmet, Some("hosek-wilkie"), 16),
        validate("DamagedHelmet --sky hosek-wilkie", &helmet, Some("hosek-wilkie"), 64),
        validate("DamagedHelmet --sky hosek-wilkie", &helmet, Some("hosek-wilkie"), 256),
        validate("GlassHurricaneCandleHolder", &gltf("GlassHurricaneCandleHolder"), None, 64),
        validate(
            "CornellBox-Original",
            &s.join("assets/obj/cornell-box/CornellBox-Original.obj"),
            None,
            64,
        ),
    ];
    check(&rows);
}

#[test]
#[ignore = "needs ../shared/assets (or BRUME_SHARED_DIR); see the module docs"]
fn target_error_stops_on_the_helmet_under_a_sky() {
    let helmet = shared().join("assets/gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb");
    let l = brume::app::load_scene_or_asset(&helmet).expect("helmet loads");
    let mut loaded = l.loaded;
    loaded.sky = brume::scene::sky_from_flags(Some("hosek-wilkie"), None, None).expect("sky");
    let s = RenderSettings {
        width: 160,
        height: 90,
        spp: 65536,
        target_error: Some(0.05),
        ..Default::default()
    };
    let mut r = Renderer::new(s);
    r.set_scene(loaded);
    let stats = r.run().expect("render");
    println!("stopped at {} spp, estimate {:.4}", stats.samples_per_pixel, stats.error_estimate);
    assert_eq!(stats.stop, StopReason::TargetError, "{stats:?}");
    // 16 spp measured with the split-half estimate (32 with the per-sample variance, which
    // over-estimated the helmet's error 1.6–1.9×); the RMS/mean estimate before it (2.5 at
    // 16 spp) needed thousands. 1024 is a loose cap that only an estimate ruled by a few
    // pixels again would exceed.
    assert!(stats.samples_per_pixel <= 1024, "took {} spp", stats.samples_per_pixel);
}
