//! `brume render`: its flags, the sky and envmap overrides, Ctrl-C and the run itself.

use std::time::Instant;

use brume::app::RenderSettings;
use brume::scene::{self, LoadedScene};

use super::load::load;
pub use super::render_args::RenderArgs;
use super::settings::{camera_options, renderer_for, settings_for};

/// `brume render`.
pub fn render(a: RenderArgs, stderr_is_tty: bool) -> Result<(), brume::Error> {
    // `--time` counts from here: loading the scene is part of the budget.
    let command_start = Instant::now();
    // Installed first, so a Ctrl-C during loading also stops cleanly.
    let signal = brume::app::StopSignal::default();
    install_ctrlc(&signal);
    let output = a.output.clone().unwrap_or_else(|| crate::default_output(&a.scene));
    let mut fog = Vec::new();
    for spec in &a.fog {
        fog.push(scene::parse_fog_spec(spec).map_err(brume::Error::Settings)?);
    }
    let mut prepared = load(&a.scene)?;
    apply_sky_flags(&mut prepared.loaded, &a)?;
    if let (Some(b), Some(sky)) = (&a.background, sky_over_background(&prepared.loaded)) {
        eprintln!(
            "warning: --background `{b}` has no visible effect: the scene has a {sky} sky, and a \
             background is only added to the sky's radiance, which outshines it; for a uniform \
             backdrop use --sky uniform:R,G,B, or --sky none to keep only the background"
        );
    }
    let mut settings = settings_for(&prepared, Some(&a))?;
    let options = camera_options(&prepared, Some(&a))?;
    // An output that cannot be written fails now (after the flags are checked), not after
    // the render.
    for p in std::iter::once(&output).chain(&a.exr) {
        brume::film::check_writable(p)?;
    }
    // A lat-long panorama is 2:1 unless a height is given.
    if options.equirect
        && a.height.is_none()
        && prepared.file.as_ref().is_none_or(|f| f.render.height.is_none())
    {
        settings.height = (settings.width / 2).max(1);
    }
    if output.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr")) {
        settings.exr = Some(output);
    } else {
        settings.png = Some(output);
    }
    if let Some(e) = &a.exr {
        settings.exr = Some(e.clone());
    }
    settings.keep_sun_lamp = a.keep_sun_lamp;
    let (w, h, spp) = (settings.width, settings.height, settings.spp);
    let budgeted = settings.time_budget.is_some() || settings.target_error.is_some();
    let mut r = renderer_for(prepared, settings, options);
    r.world_mut().insert_resource(signal.clone());
    for m in fog {
        brume::app::add_fog_medium(r.world_mut(), m);
    }
    // Load and Build now, so their warnings and notes come before the progress bar.
    r.prepare()?;
    let diagnostics = r.diagnostics();
    for w in &diagnostics.warnings {
        eprintln!("warning: {w}");
    }
    if !a.quiet {
        for n in &diagnostics.notes {
            eprintln!("note: {n}");
        }
    }
    // The renderer counts its budget from its own start: give it what loading and
    // building left.
    {
        let mut s = r.world_mut().resource_mut::<RenderSettings>();
        if let Some(b) = s.time_budget {
            let left = b.saturating_sub(command_start.elapsed());
            s.time_budget = Some(left.max(std::time::Duration::from_millis(1)));
        }
    }
    let start = Instant::now();
    let bar = if a.quiet || !stderr_is_tty {
        indicatif::ProgressBar::hidden()
    } else if budgeted && spp == u32::MAX {
        let b = indicatif::ProgressBar::new_spinner();
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{spinner} [{elapsed_precise}] {pos} spp")
        {
            b.set_style(style);
        }
        b
    } else {
        let b = indicatif::ProgressBar::new(spp as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} spp  ETA {eta}",
        ) {
            b.set_style(style);
        }
        b
    };
    let stats = r.run_with_progress(|p| bar.set_position(p.samples_done as u64))?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    if !a.quiet {
        let samples = w as f64 * h as f64 * stats.samples_per_pixel as f64;
        let t = stats.render_seconds.max(1e-9);
        eprintln!(
            "rendered {w}x{h} at {} spp in {:.2} s (wall {:.2} s): {:.3} M samples/s, {:.3} M rays/s, bad samples: {}, estimated relative error: {}, stopped: {}",
            stats.samples_per_pixel,
            stats.render_seconds,
            wall,
            samples / t / 1e6,
            stats.rays as f64 / t / 1e6,
            stats.bad_samples,
            format_error_estimate(stats.error_estimate),
            stats.stop.describe()
        );
    }
    if stats.stop == brume::app::StopReason::Interrupted {
        return Err(brume::Error::Interrupted(format!(
            "{}: interrupted after {} spp; the image so far was written",
            a.scene.display(),
            stats.samples_per_pixel
        )));
    }
    if a.strict && stats.bad_samples > 0 {
        return Err(brume::Error::Settings(format!(
            "{}: {} bad samples were rejected (--strict)",
            a.scene.display(),
            stats.bad_samples
        )));
    }
    Ok(())
}

/// The model of the sky that will be drawn over a uniform background, or `None` where the
/// background shows (no sky, `none`, or a uniform sky, whose colour the background replaces).
/// A sun without a sky gets the default Hošek–Wilkie sky.
fn sky_over_background(loaded: &LoadedScene) -> Option<&'static str> {
    use scene::sky_spec::SkyModelKind;
    match loaded.sky.as_ref().map(|s| &s.model) {
        Some(scene::SkyModelDesc::Uniform(_) | scene::SkyModelDesc::None) => None,
        Some(m) => Some(SkyModelKind::of(m).name()),
        None => loaded.sun.as_ref().map(|_| SkyModelKind::HosekWilkie.name()),
    }
}

/// The error estimate as the stats line prints it (`n/a` before two samples per pixel).
fn format_error_estimate(e: f64) -> String {
    if e.is_finite() { format!("{e:.4}") } else { "n/a".into() }
}

/// Ctrl-C sets `signal` (the render stops after the current pass and writes what it has);
/// a second Ctrl-C exits at once with status 130.
fn install_ctrlc(signal: &brume::app::StopSignal) {
    use std::sync::atomic::Ordering;
    let flag = signal.0.clone();
    let installed = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("\nstopping after this pass (Ctrl-C again to abort without writing)");
    });
    if let Err(e) = installed {
        eprintln!("warning: cannot install the Ctrl-C handler: {e}");
    }
}

/// `--sky`, `--turbidity`, `--albedo`, `--sun-*` override the scene's sky and sun.
fn apply_sky_flags(loaded: &mut LoadedScene, a: &RenderArgs) -> Result<(), brume::Error> {
    let bad = brume::Error::Settings;
    // Messages name the albedo flag as it was typed.
    let keys = scene::sky_spec::SkyKeyNames {
        ground_albedo: if a.ground_albedo.is_some() { "--ground-albedo" } else { "--albedo" },
        ..scene::sky_spec::SKY_FLAG_KEYS
    };
    let albedo = a.albedo.or(a.ground_albedo);
    if a.sky.is_none() && a.envmap.is_some() && (a.turbidity.is_some() || albedo.is_some()) {
        let (flag, what) = if a.turbidity.is_some() {
            (keys.turbidity, "turbidity")
        } else {
            (keys.ground_albedo, "ground albedo")
        };
        return Err(bad(format!(
            "{flag}: the --envmap sky has no {what} (it applies to an analytic sky: --sky \
             hosek-wilkie, preetham or physical)"
        )));
    }
    match (&a.sky, &loaded.sky) {
        // Without --sky, --turbidity and --albedo adjust the scene's own sky.
        (None, Some(own)) => {
            if let Some(sky) =
                scene::sky_spec::override_sky_from_flags(&keys, own, a.turbidity, albedo)
                    .map_err(bad)?
            {
                loaded.sky = Some(sky);
            }
        }
        _ => {
            if let Some(sky) =
                scene::sky_spec::sky_from_flags_keyed(&keys, a.sky.as_deref(), a.turbidity, albedo)
                    .map_err(bad)?
            {
                loaded.sky = Some(sky);
            }
        }
    }
    apply_envmap_flags(loaded, a)?;
    if a.sun_elevation.is_some() || a.sun_azimuth.is_some() {
        loaded.sun =
            scene::sun_from_flags(a.sun_elevation, a.sun_azimuth, a.no_sun).map_err(bad)?;
    } else if a.no_sun {
        // Switch off the scene's sun, keeping its position for the sky model.
        match &mut loaded.sun {
            Some(s) => s.enabled = false,
            None => {
                loaded.sun = Some(scene::SunDesc {
                    position: scene::SunPosition::Angles { elevation_deg: 20.0, azimuth_deg: 0.0 },
                    angular_diameter_deg: None,
                    enabled: false,
                })
            }
        }
    }
    Ok(())
}

/// `--envmap FILE [--envmap-scale S] [--envmap-rotation DEG]`: an envmap sky. The scale and
/// rotation flags alone adjust the scene's own envmap.
fn apply_envmap_flags(loaded: &mut LoadedScene, a: &RenderArgs) -> Result<(), brume::Error> {
    let bad = brume::Error::Settings;
    let Some(path) = &a.envmap else {
        if a.envmap_scale.is_none() && a.envmap_rotation.is_none() {
            return Ok(());
        }
        let Some(scene::SkyDesc {
            model: scene::SkyModelDesc::EnvMap { scale, rotation_deg, .. },
            ..
        }) = &mut loaded.sky
        else {
            let flag =
                if a.envmap_scale.is_some() { "--envmap-scale" } else { "--envmap-rotation" };
            return Err(bad(format!(
                "{flag}: needs --envmap FILE (or a scene with an envmap sky)"
            )));
        };
        brume::sky::envmap::check_envmap_options(
            a.envmap_scale.unwrap_or(*scale),
            a.envmap_rotation.unwrap_or(*rotation_deg),
        )
        .map_err(|m| bad(format!("--envmap-scale/--envmap-rotation: {m}")))?;
        *scale = a.envmap_scale.unwrap_or(*scale);
        *rotation_deg = a.envmap_rotation.unwrap_or(*rotation_deg);
        return Ok(());
    };
    if a.sky.is_some() {
        return Err(bad("--envmap and --sky are exclusive: the map is the sky".into()));
    }
    let params = scene::sky_spec::SkyParams {
        model: Some(scene::sky_spec::SkyModelKind::EnvMap.name().to_string()),
        path: Some(path.display().to_string()),
        scale: a.envmap_scale,
        rotation_deg: a.envmap_rotation,
        ..Default::default()
    };
    let desc = params
        .build(&scene::sky_spec::SKY_FLAG_KEYS)
        .map_err(|e| bad(format!("{}: {}", e.key, e.message)))?;
    loaded.sky = Some(desc);
    // The map carries its own sun: the scene's sun position is not used.
    loaded.sun = None;
    Ok(())
}
