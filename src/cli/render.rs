//! `brume render`: its flags, the sky and envmap overrides, Ctrl-C and the run itself.

use std::path::PathBuf;
use std::time::Instant;

use brume::app::RenderSettings;
use brume::scene::{self, LoadedScene};
use clap::Args;

use super::load::load;
use super::settings::{camera_options, renderer_for, settings_for};

/// Arguments of `brume render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene: a .toml scene file, or a .gltf, .glb or .obj asset.
    pub scene: PathBuf,
    /// Output image (PNG, tone-mapped; a path ending in .exr writes the linear EXR instead).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Also write the linear EXR (before exposure and tone mapping) here.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Samples per pixel.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Image width in pixels.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels.
    #[arg(long)]
    pub height: Option<u32>,
    /// Worker threads (0 = all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seed of the per-pixel random sequences.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Longest path depth (1 = emitters only, 2 = direct light, ...).
    #[arg(long = "max-depth")]
    pub max_depth: Option<u32>,
    /// Most volume scattering events between two surface events (the seed paper's N):
    /// 0 = attenuation only, 1 = single scattering; default unbounded.
    #[arg(long = "max-volume-events")]
    pub max_volume_events: Option<u32>,
    /// Turn off equiangular sampling towards point and spot lights in fog (distance
    /// sampling alone; for comparisons).
    #[arg(long = "no-equiangular")]
    pub no_equiangular: bool,
    /// Turn off steering scattering directions in fog towards the nearest lamp (the
    /// phase function alone; for comparisons).
    #[arg(long = "no-lamp-guiding")]
    pub no_lamp_guiding: bool,
    /// Meshes placed more than once (glTF nodes sharing a mesh, EXT_mesh_gpu_instancing,
    /// scene-file assets placed twice): `on` (default) stores each once and instances it
    /// through a two-level BVH; `off` flattens every copy into one BVH (faster where many
    /// copies overlap).
    #[arg(long)]
    pub instancing: Option<String>,
    /// How next-event estimation chooses a light: `bvh` (default: a light BVH that weighs
    /// lights by their bounds seen from the shading point), `power` (by power, anywhere)
    /// or `uniform`.
    #[arg(long = "light-sampler")]
    pub light_sampler: Option<String>,
    /// Tone map for the PNG: clamp, reinhard (or reinhard:WHITE), aces, khronos-neutral.
    #[arg(long = "tone-map")]
    pub tone_map: Option<String>,
    /// Exposure in EV (stops) for the PNG; default: automatic.
    #[arg(long, allow_hyphen_values = true)]
    pub exposure: Option<f32>,
    /// Add fog to the scene: comma-separated key=value pairs, e.g. `visibility=300m`,
    /// `sigma_s=0.02,sigma_a=0.002,g=0.7`, `visibility=2km,height=50m`, `droplet=10um`,
    /// `min=-10:-1:-10,max=10:5:10` (see the README). May be given more than once.
    #[arg(long = "fog")]
    pub fog: Vec<String>,
    /// Sky model: preetham, perez (perez:E,D or perez:direct_normal=W,diffuse_horizontal=W),
    /// hosek-wilkie, physical, uniform:R,G,B, none. Overrides the scene's sky.
    #[arg(long)]
    pub sky: Option<String>,
    /// Sky turbidity (Preetham [1.7, 10], Hošek–Wilkie [1, 10], physical: aerosols) of the
    /// --sky model, or else of the scene's own sky.
    #[arg(long)]
    pub turbidity: Option<f32>,
    /// Ground albedo of the Hošek–Wilkie or physical sky, [0, 1] (also --ground-albedo), of
    /// the --sky model, or else of the scene's own sky.
    #[arg(long)]
    pub albedo: Option<f32>,
    /// `--ground-albedo`: the same as --albedo (kept apart so messages name what was typed).
    #[arg(long = "ground-albedo", hide = true, conflicts_with = "albedo")]
    pub ground_albedo: Option<f32>,
    /// Sun elevation above the horizon, degrees.
    #[arg(long = "sun-elevation", allow_hyphen_values = true)]
    pub sun_elevation: Option<f32>,
    /// Sun azimuth, degrees from +X toward +Z (needs --sun-elevation).
    #[arg(long = "sun-azimuth", allow_hyphen_values = true)]
    pub sun_azimuth: Option<f32>,
    /// Render the sky without its sun.
    #[arg(long = "no-sun")]
    pub no_sun: bool,
    /// Lat-long HDRI environment map (.exr or .hdr, in the `brume sky` convention) as the
    /// sky, replacing the scene's sky and sun.
    #[arg(long)]
    pub envmap: Option<PathBuf>,
    /// Radiance multiplier of the environment map (≥ 0, default 1).
    #[arg(long = "envmap-scale")]
    pub envmap_scale: Option<f32>,
    /// Rotation of the environment map about +Y, degrees (map azimuth φ appears at
    /// φ + rotation, from +X toward +Z; default 0).
    #[arg(long = "envmap-rotation", allow_hyphen_values = true)]
    pub envmap_rotation: Option<f32>,
    /// Camera projection: `equirect` (also `latlong`): a full-sphere lat-long panorama from
    /// the camera's position in world axes (the `brume sky` convention; default image
    /// height = width / 2); `perspective`: the scene's camera as it is.
    #[arg(long)]
    pub camera: Option<String>,
    /// Thin-lens aperture: an f-number `f/2.8`, or a lens radius (`5mm`, `0.005` = metres);
    /// `0` = pinhole. An f-number uses the full-frame focal length of the field of view.
    #[arg(long)]
    pub aperture: Option<String>,
    /// Distance to the plane in focus (`3m`, `2.5` = metres); default: the scene file's
    /// `look_at` distance, else autofocus on the centre pixel.
    #[arg(long = "focus-distance")]
    pub focus_distance: Option<String>,
    /// Keep a glTF directional light as a separate lamp even when the sky has a sun (by
    /// default the first directional light is the sun and sets its direction).
    #[arg(long = "keep-sun-lamp")]
    pub keep_sun_lamp: bool,
    /// How emissive factors are read: nits (glTF) or blender (radiometric W·m⁻²·sr⁻¹,
    /// 683 nits each). Default: blender for files Blender's exporter wrote, else nits.
    #[arg(long = "emissive-units")]
    pub emissive_units: Option<String>,
    /// Uniform background R,G,B (or one value), linear, in the scene's emission units
    /// (nits; W·m⁻²·sr⁻¹ for Blender files). Overrides a uniform sky's colour.
    #[arg(long)]
    pub background: Option<String>,
    /// Exit with an error if the film rejected any (non-finite or negative) sample.
    #[arg(long)]
    pub strict: bool,
    /// Time budget, e.g. `30s`, `2m`, `1.5m`, `500ms`, `1h` (a bare number is seconds): stop
    /// between passes near it. Without --spp the sample count is then unbounded.
    #[arg(long = "time")]
    pub time: Option<String>,
    /// Stop between passes once the estimated relative error is at most this, e.g. 0.05:
    /// the RMS over lit pixels of each pixel's standard error of luminance relative to the
    /// larger of its own luminance and the image's log-average (so a sun disc or a
    /// highlight cannot dominate it). Without --spp or --time the sample count is capped at
    /// 65536.
    #[arg(long = "target-error")]
    pub target_error: Option<f64>,
    /// Wavelengths each path carries: 4 (hero + 3 rotations, default) or 1.
    #[arg(long = "wavelengths")]
    pub wavelengths: Option<u32>,
    /// No progress bar and no stats line.
    #[arg(short, long)]
    pub quiet: bool,
}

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
        model: Some(scene::sky_spec::SkyModelKind::EnvMap),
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
