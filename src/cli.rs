//! Subcommands of the `brume` binary.

use std::path::{Path, PathBuf};
use std::time::Instant;

use brume::app::{
    ActiveCamera, BuildNotes, CameraOptions, CameraOverride, Effects, Geometry, LoadReport,
    Materials, RenderSettings, Renderer,
};
use brume::camera::{Aperture, Camera};
use brume::film::{Exposure, ToneMap};
use brume::scene::{self, LightKind, LoadedScene, Projection, SceneFile};
use clap::Args;
use glam::Vec3;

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
    /// Meshes placed more than once (glTF nodes sharing a mesh, EXT_mesh_gpu_instancing,
    /// scene-file assets placed twice): `on` (default) stores each once and instances it
    /// through a two-level BVH; `off` flattens every copy into one BVH (faster where many
    /// copies overlap).
    #[arg(long)]
    pub instancing: Option<String>,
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
    /// Sky turbidity (Preetham [1.7, 10], Hošek–Wilkie [1, 10], physical: aerosols; needs
    /// --sky).
    #[arg(long)]
    pub turbidity: Option<f32>,
    /// Ground albedo of the Hošek–Wilkie or physical sky, [0, 1] (needs --sky).
    #[arg(long, alias = "ground-albedo")]
    pub albedo: Option<f32>,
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
    /// Stop between passes once the estimated relative error (RMS per-pixel standard error
    /// of luminance / mean luminance) is at most this, e.g. 0.01. Without --spp or --time
    /// the sample count is capped at 65536.
    #[arg(long = "target-error")]
    pub target_error: Option<f64>,
    /// Wavelengths each path carries: 4 (hero + 3 rotations, default) or 1.
    #[arg(long = "wavelengths")]
    pub wavelengths: Option<u32>,
    /// No progress bar and no stats line.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Arguments of `brume info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Scene: a .toml scene file, or a .gltf, .glb or .obj asset.
    pub scene: PathBuf,
    /// As `brume render --emissive-units`: nits or blender.
    #[arg(long = "emissive-units")]
    pub emissive_units: Option<String>,
}

/// A scene and the settings it brings.
struct Prepared {
    loaded: LoadedScene,
    file: Option<SceneFile>,
}

fn load(path: &Path) -> Result<Prepared, brume::Error> {
    let is_toml = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_toml {
        let (file, loaded) = scene::load_scene_file(path)?;
        Ok(Prepared { loaded, file: Some(file) })
    } else {
        Ok(Prepared { loaded: scene::load_asset(path)?, file: None })
    }
}

/// Settings: defaults ← scene file `[render]` ← command-line flags.
fn settings_for(p: &Prepared, a: Option<&RenderArgs>) -> Result<RenderSettings, brume::Error> {
    let mut s = RenderSettings::default();
    let bad = |m: String| brume::Error::Settings(m);
    // A glTF camera's aspect ratio sets the default height.
    if let Some(c) = p.loaded.cameras.first() {
        if let Projection::Perspective { aspect: Some(ar), .. } = c.projection {
            if ar.is_finite() && ar > 0.0 {
                s.height = ((s.width as f32 / ar).round() as u32).max(1);
            }
        }
    }
    if let Some(f) = &p.file {
        let r = &f.render;
        if let Some(v) = r.width {
            s.width = v;
        }
        if let Some(v) = r.height {
            s.height = v;
        }
        if let Some(v) = r.spp {
            s.spp = v;
        }
        if let Some(v) = r.max_depth {
            s.max_depth = v;
        }
        if let Some(v) = r.seed {
            s.seed = v;
        }
        if let Some(t) = r.tone_map {
            use brume::scene::scene_file::ToneMap as Named;
            s.tone_map = match t {
                Named::Clamp => ToneMap::Clamp,
                Named::Reinhard => ToneMap::Reinhard { white: f32::INFINITY },
                Named::Aces => ToneMap::Aces,
                Named::KhronosNeutral => ToneMap::KhronosPbrNeutral,
            };
        }
        if let Some(ev) = r.exposure {
            s.exposure = Exposure::Manual(ev);
        }
        if let Some(n) = r.max_volume_events {
            s.max_volume_events = n;
        }
        if let Some(b) = r.background {
            s.background = Some(b);
        }
        if let Some(u) = &r.emissive_units {
            s.emissive_units =
                Some(u.parse().map_err(|e| bad(format!("render.emissive_units: {e}")))?);
        }
        if let Some(i) = &r.instancing {
            s.instancing = i.parse().map_err(|e: String| bad(format!("render.instancing: {e}")))?;
        }
    }
    if let Some(a) = a {
        if let Some(v) = a.width {
            s.width = v;
            // Keep the aspect when only the width is given.
            if a.height.is_none() && p.file.as_ref().is_none_or(|f| f.render.height.is_none()) {
                let ar = RenderSettings::default().width as f32
                    / RenderSettings::default().height as f32;
                let ar = p
                    .loaded
                    .cameras
                    .first()
                    .and_then(|c| match c.projection {
                        Projection::Perspective { aspect, .. } => aspect,
                        _ => None,
                    })
                    .filter(|a| a.is_finite() && *a > 0.0)
                    .unwrap_or(ar);
                s.height = ((v as f32 / ar).round() as u32).max(1);
            }
        }
        if let Some(v) = a.height {
            s.height = v;
        }
        if let Some(v) = a.spp {
            s.spp = v;
        }
        if let Some(v) = a.max_depth {
            s.max_depth = v;
        }
        if let Some(v) = a.seed {
            s.seed = v;
        }
        if let Some(v) = a.max_volume_events {
            s.max_volume_events = v;
        }
        if a.no_equiangular {
            s.equiangular = false;
        }
        if let Some(v) = &a.instancing {
            s.instancing = v.parse().map_err(|e: String| bad(format!("--instancing: {e}")))?;
        }
        if let Some(v) = a.threads {
            s.threads = v;
        }
        if let Some(t) = &a.tone_map {
            s.tone_map = t.parse::<ToneMap>().map_err(|e| bad(format!("--tone-map: {e}")))?;
        }
        if let Some(ev) = a.exposure {
            s.exposure = Exposure::Manual(ev);
        }
        if let Some(u) = &a.emissive_units {
            s.emissive_units = Some(u.parse().map_err(|e| bad(format!("--emissive-units: {e}")))?);
        }
        if let Some(b) = &a.background {
            s.background = Some(parse_rgb(b).map_err(|e| bad(format!("--background `{b}`: {e}")))?);
        }
        if let Some(t) = &a.time {
            s.time_budget = Some(parse_duration(t).map_err(|e| bad(format!("--time: {e}")))?);
        }
        if let Some(e) = a.target_error {
            s.target_error = Some(e);
        }
        if let Some(n) = a.wavelengths {
            s.wavelengths_per_path = n;
        }
        // A budget replaces the scene file's sample count; --spp still caps it.
        if a.spp.is_none() {
            if s.time_budget.is_some() {
                s.spp = u32::MAX;
            } else if s.target_error.is_some() {
                s.spp = TARGET_ERROR_SPP_CAP;
            }
        }
    }
    s.validate().map_err(bad)?;
    Ok(s)
}

/// Most samples per pixel a `--target-error` render takes when neither `--spp` nor `--time`
/// bounds it (a target below what the scene can reach must not run forever).
pub const TARGET_ERROR_SPP_CAP: u32 = 65536;

/// A duration: a number with the unit `ms`, `s`, `m` (or `min`) or `h`; a bare number is
/// seconds. Must be finite and positive.
pub fn parse_duration(text: &str) -> Result<std::time::Duration, String> {
    let t = text.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 =
        num.trim().parse().map_err(|_| format!("`{text}` is not a duration (e.g. 30s, 2m)"))?;
    let scale = match unit.trim() {
        "" | "s" | "sec" => 1.0,
        "ms" => 1e-3,
        "m" | "min" => 60.0,
        "h" => 3600.0,
        u => return Err(format!("`{text}`: unknown unit `{u}` (use ms, s, m or h)")),
    };
    let secs = v * scale;
    if !(secs.is_finite() && secs > 0.0 && secs < 1e9) {
        return Err(format!("`{text}` must be a positive, finite duration"));
    }
    Ok(std::time::Duration::from_secs_f64(secs))
}

/// `R,G,B` or a single value `V` (= V,V,V); each finite and ≥ 0.
fn parse_rgb(s: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>().map_err(|_| format!("'{}' is not a number", p.trim())))
        .collect::<Result<_, _>>()?;
    let rgb = match v.as_slice() {
        [x] => [*x; 3],
        [r, g, b] => [*r, *g, *b],
        _ => return Err(format!("expected R,G,B or one value, got {} values", v.len())),
    };
    if !rgb.iter().all(|c| c.is_finite() && *c >= 0.0) {
        return Err("each component must be finite and ≥ 0".into());
    }
    Ok(rgb)
}

/// One line per source file: the emission units used and why.
fn emissive_units_report(i: &brume::scene::SceneInfo, s: &RenderSettings) -> Vec<String> {
    i.emissive_units
        .iter()
        .map(|(path, detected)| {
            let used = s.emissive_units.unwrap_or(*detected);
            let why = match (s.emissive_units, detected) {
                (Some(_), _) => "set by --emissive-units / render.emissive_units".to_string(),
                (None, brume::scene::EmissiveUnits::Blender) => {
                    "asset.generator is Blender's exporter: emission strength is radiometric, W·m⁻²·sr⁻¹ × 683 = nits".to_string()
                }
                (None, brume::scene::EmissiveUnits::Nits) => "the glTF reading".to_string(),
            };
            format!("{}: {} ({why})", path.display(), used.name())
        })
        .collect()
}

fn camera_override(p: &Prepared) -> Option<Camera> {
    let c = p.file.as_ref()?.camera.as_ref()?;
    let up = c.up.map(Vec3::from).unwrap_or(Vec3::Y);
    let yfov = c.yfov_deg.unwrap_or(40.0).to_radians();
    let mut cam = Camera::look_at(Vec3::from(c.position), Vec3::from(c.look_at), up, yfov);
    cam.source = "scene file [camera]".into();
    Some(cam)
}

/// Parses `--aperture`: `f/N` (f-number) or a length (lens radius).
fn parse_aperture(text: &str) -> Result<Aperture, String> {
    let t = text.trim();
    let a = if let Some(n) = t.strip_prefix("f/").or_else(|| t.strip_prefix("F/")) {
        let n: f32 = n
            .trim()
            .parse()
            .map_err(|_| format!("--aperture `{text}`: `{n}` is not an f-number"))?;
        Aperture::FNumber { n, focal_length_m: None }
    } else {
        Aperture::Radius(scene::medium::parse_length(t).map_err(|e| format!("--aperture: {e}"))?)
    };
    a.validate().map_err(|e| format!("--aperture `{text}`: {e}"))?;
    Ok(a)
}

/// Camera options: the scene file's `[camera]` lens keys, overridden by the flags.
fn camera_options(p: &Prepared, a: Option<&RenderArgs>) -> Result<CameraOptions, brume::Error> {
    let bad = brume::Error::Settings;
    let mut o = CameraOptions::default();
    if let Some(c) = p.file.as_ref().and_then(|f| f.camera.as_ref()) {
        let l = c.lens_options();
        o.equirect = l.equirect;
        o.aperture = l.aperture;
        o.focus_distance_m = Some(l.focus_distance_m);
    }
    let Some(a) = a else { return Ok(o) };
    if let Some(kind) = &a.camera {
        o.equirect = scene::scene_file::parse_equirect(kind).ok_or_else(|| {
            bad(format!(
                "--camera: unknown projection \"{kind}\" (expected perspective or equirect)"
            ))
        })?;
    }
    if let Some(text) = &a.aperture {
        o.aperture = Some(parse_aperture(text).map_err(bad)?);
    }
    if let Some(text) = &a.focus_distance {
        let d =
            scene::medium::parse_length(text).map_err(|e| bad(format!("--focus-distance: {e}")))?;
        if d.is_nan() || d <= 0.0 {
            return Err(bad(format!("--focus-distance `{text}` must be > 0")));
        }
        o.focus_distance_m = Some(d);
    }
    Ok(o)
}

fn renderer_for(p: Prepared, settings: RenderSettings, options: CameraOptions) -> Renderer {
    let cam = camera_override(&p);
    let mut r = Renderer::new(settings);
    if let Some(c) = cam {
        r.world_mut().insert_resource(CameraOverride(c));
    }
    if options != CameraOptions::default() {
        r.world_mut().insert_resource(options);
    }
    r.set_scene(p.loaded);
    r
}

/// `brume render`.
pub fn render(a: RenderArgs, stderr_is_tty: bool) -> Result<(), brume::Error> {
    // `--time` counts from here: loading the scene is part of the budget.
    let command_start = Instant::now();
    // Installed first, so a Ctrl-C during loading also stops cleanly.
    let signal = brume::app::StopSignal::default();
    install_ctrlc(&signal);
    let mut prepared = load(&a.scene)?;
    let mut fit = Vec::new();
    for spec in &a.fog {
        let m = scene::parse_fog_spec(spec).map_err(brume::Error::Settings)?;
        if matches!(m.bounds, scene::BoundsDesc::Infinite) {
            fit.push(prepared.loaded.media.len());
        }
        prepared.loaded.media.push(m);
    }
    apply_sky_flags(&mut prepared.loaded, &a)?;
    let mut settings = settings_for(&prepared, Some(&a))?;
    let options = camera_options(&prepared, Some(&a))?;
    // A lat-long panorama is 2:1 unless a height is given.
    if options.equirect
        && a.height.is_none()
        && prepared.file.as_ref().is_none_or(|f| f.render.height.is_none())
    {
        settings.height = (settings.width / 2).max(1);
    }
    let output = a.output.clone().unwrap_or_else(|| crate::default_output(&a.scene));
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
    if !fit.is_empty() {
        r.world_mut().insert_resource(brume::app::FitMediaToScene(fit));
    }
    // The renderer counts its budget from its own start: give it what loading left.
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
        for n in &r.world().resource::<BuildNotes>().0 {
            eprintln!("note: {n}");
        }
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
    if let Some(sky) =
        scene::sky_from_flags(a.sky.as_deref(), a.turbidity, a.albedo).map_err(bad)?
    {
        loaded.sky = Some(sky);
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

/// `brume info`.
pub fn info(a: InfoArgs) -> Result<(), brume::Error> {
    let prepared = load(&a.scene)?;
    let mut settings = settings_for(&prepared, None)?;
    if let Some(u) = &a.emissive_units {
        settings.emissive_units =
            Some(u.parse().map_err(|e| brume::Error::Settings(format!("--emissive-units: {e}")))?);
    }
    let options = camera_options(&prepared, None)?;
    let l = &prepared.loaded;
    let i = &l.info;
    println!("scene: {}", a.scene.display());
    for s in &i.sources {
        println!("  source: {}", s.display());
    }
    if let Some(g) = &i.generator {
        println!("  generator: {g}");
    }
    let unique_meshes = {
        let mut ptrs: Vec<usize> =
            l.meshes.iter().map(|m| std::sync::Arc::as_ptr(&m.mesh) as usize).collect();
        ptrs.sort_unstable();
        ptrs.dedup();
        ptrs.len()
    };
    println!(
        "meshes: {} placements of {} meshes, {} triangles",
        l.meshes.len(),
        unique_meshes,
        l.triangle_count()
    );
    if !l.shapes.is_empty() {
        println!("analytic shapes: {}", l.shapes.len());
    }
    println!("materials: {}", l.materials.len());
    for m in &l.materials {
        let mut tags = Vec::new();
        if m.base_color_texture.is_some() {
            tags.push("base-colour texture");
        }
        if m.metallic_roughness_texture.is_some() {
            tags.push("metal-rough texture");
        }
        if m.normal_texture.is_some() {
            tags.push("normal map");
        }
        if m.emissive.iter().any(|&e| e > 0.0) {
            tags.push("emissive");
        }
        if m.transmission > 0.0 {
            tags.push(if m.volume.is_some_and(|v| v.thickness > 0.0) {
                "transmission (refracting solid)"
            } else {
                "transmission (thin-walled)"
            });
        }
        if m.unlit {
            tags.push("unlit");
        }
        println!(
            "  - {}: base {:?} metallic {} roughness {}{}{}",
            m.name,
            m.base_color,
            m.metallic,
            m.roughness,
            if tags.is_empty() { "" } else { "; " },
            tags.join(", ")
        );
    }
    println!("textures: {}", l.textures.len());
    for t in &l.textures {
        println!("  - {} ({}x{})", t.name, t.width, t.height);
    }
    println!("lights: {}", l.lights.len());
    for li in &l.lights {
        let what = match li.kind {
            LightKind::Directional { illuminance } => format!("directional, {illuminance} lux"),
            LightKind::Point { intensity } => format!("point, {intensity} cd"),
            LightKind::Spot { intensity, inner_cone, outer_cone } => format!(
                "spot, {intensity} cd, cone {:.1}°–{:.1}°",
                inner_cone.to_degrees(),
                outer_cone.to_degrees()
            ),
        };
        println!("  - {}: {what}, colour {:?}", li.name, li.color);
    }
    println!("cameras: {}", l.cameras.len());
    for c in &l.cameras {
        let what = match c.projection {
            Projection::Perspective { yfov, aspect } => {
                format!("perspective, yfov {:.2}°, aspect {:?}", yfov.to_degrees(), aspect)
            }
            Projection::Orthographic { xmag, ymag } => format!("orthographic, {xmag} x {ymag} m"),
        };
        println!("  - {}: {what}", c.name);
    }
    println!("media: {}", l.media.len());
    for m in &l.media {
        println!("  - {}: {:?}, {:?}, {:?}", m.name, m.density, m.coefficients, m.phase);
    }
    let list = |v: &Vec<String>| if v.is_empty() { "none".to_string() } else { v.join(", ") };
    println!("extensions used (supported): {}", list(&i.extensions_supported));
    println!("extensions present but unsupported: {}", list(&i.extensions_unsupported));
    for (path, f) in &i.features {
        println!("features of {}: {}", path.display(), f.summary());
    }
    for line in emissive_units_report(i, &settings) {
        println!("emissive units: {line}");
    }
    if let Some(b) = settings.background {
        println!(
            "background: {b:?} in {} units",
            settings.background_units(&i.emissive_units).name()
        );
    }
    for w in &i.warnings {
        println!("warning: {w}");
    }
    let mut r = renderer_for(prepared, settings, options);
    r.prepare()?;
    let w = r.world();
    println!("camera: {}", w.resource::<ActiveCamera>().0.source);
    let g = &w.resource::<Geometry>().0;
    println!(
        "BVH: {} triangles (after dropping degenerate ones) and {} analytic shapes, built in {:.3} s; {} infinite planes outside it",
        g.triangle_count(),
        g.shape_count() - g.plane_count(),
        g.build_time.as_secs_f64(),
        g.plane_count()
    );
    if g.instance_count() > 0 {
        println!(
            "instancing: {} instances of {} shared meshes (two-level BVH): {} triangles stored for {} drawn, {:.1} MB of geometry",
            g.instance_count(),
            g.prototype_count(),
            g.stored_triangle_count(),
            g.triangle_count(),
            g.memory_bytes() as f64 / 1e6
        );
    }
    let _ = w.resource::<Materials>();
    let _ = w.resource::<LoadReport>();
    for n in &w.resource::<BuildNotes>().0 {
        println!("note: {n}");
    }
    println!("effects: {}", w.resource::<Effects>());
    Ok(())
}

/// Arguments of `brume stats`.
#[derive(Args, Debug)]
pub struct StatsArgs {
    /// A linear EXR written by brume (or any RGB EXR).
    pub image: PathBuf,
    /// Exit non-zero if any pixel is NaN or infinite, or has negative luminance.
    #[arg(long = "require-finite")]
    pub require_finite: bool,
}

/// `brume stats`: summary statistics of an EXR (used by the conformance run).
///
/// Negative *components* with a non-negative luminance are colours outside the Rec.709
/// gamut (a few-wavelength spectral estimate of a saturated colour can land there); they
/// are reported but are not errors. Non-finite values and negative luminance are.
pub fn stats(a: StatsArgs) -> Result<(), brume::Error> {
    let (w, h, px) = brume::film::read_exr(&a.image)?;
    let (mut non_finite, mut negative_luminance, mut out_of_gamut) = (0usize, 0usize, 0usize);
    let (mut sum, mut max, mut min) =
        (Vec3::ZERO, Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY));
    let mut lum_sum = 0.0f64;
    for p in &px {
        if !p.is_finite() {
            non_finite += 1;
            continue;
        }
        let y = brume::spectral::luminance(*p);
        if y < 0.0 {
            negative_luminance += 1;
        } else if p.min_element() < 0.0 {
            out_of_gamut += 1;
        }
        sum += *p;
        max = max.max(*p);
        min = min.min(*p);
        lum_sum += y as f64;
    }
    let n = (px.len() - non_finite).max(1) as f32;
    println!(
        "{}: {w}x{h}, mean RGB {:?}, mean luminance {:.6e}, min {:?}, max {:?}, non-finite pixels: {non_finite}, negative-luminance pixels: {negative_luminance}, out-of-gamut pixels: {out_of_gamut}",
        a.image.display(),
        (sum / n).to_array(),
        lum_sum / n as f64,
        min.to_array(),
        max.to_array()
    );
    if a.require_finite && (non_finite > 0 || negative_luminance > 0) {
        return Err(brume::Error::Settings(format!(
            "{}: {non_finite} non-finite and {negative_luminance} negative-luminance pixels",
            a.image.display()
        )));
    }
    Ok(())
}

/// Arguments of `brume sky`.
#[derive(Args, Debug)]
pub struct SkyArgs {
    /// Sky model: preetham, perez, hosek-wilkie, physical.
    #[arg(long, default_value = "hosek-wilkie")]
    pub model: String,
    /// Turbidity (Preetham [1.7, 10], Hošek–Wilkie [1, 10]; default 3). Physical: sets the
    /// aerosols (default: Bruneton's Earth).
    #[arg(long)]
    pub turbidity: Option<f32>,
    /// Sun elevation above the horizon, degrees.
    #[arg(long = "sun-elevation", default_value_t = 20.0, allow_hyphen_values = true)]
    pub sun_elevation: f32,
    /// Sun azimuth, degrees from +X toward +Z.
    #[arg(long = "sun-azimuth", default_value_t = 0.0, allow_hyphen_values = true)]
    pub sun_azimuth: f32,
    /// Ground albedo (Hošek–Wilkie, physical), [0, 1].
    #[arg(long, default_value_t = 0.3)]
    pub albedo: f32,
    /// Perez sky clearness ε (with --brightness); default: a clear sky.
    #[arg(long)]
    pub clearness: Option<f32>,
    /// Perez sky brightness Δ.
    #[arg(long)]
    pub brightness: Option<f32>,
    /// Leave out the sun disc.
    #[arg(long = "no-sun")]
    pub no_sun: bool,
    /// Image width (the height is half of it).
    #[arg(long, default_value_t = 1024)]
    pub width: u32,
    /// Output lat-long EXR.
    #[arg(short = 'o', long = "output", default_value = "sky.exr")]
    pub output: PathBuf,
}

/// `brume sky`: write a sky model as a lat-long EXR (an HDRI for other renderers), in the
/// film's radiance convention. Lat-long convention: +Y up, column u = (i + 0.5)/W → azimuth
/// 2πu from +X toward +Z, row 0 at the top, θ = πv from +Y.
pub fn sky(a: SkyArgs) -> Result<(), brume::Error> {
    use brume::sky::{PerezInput, SkyModelKind, SkyParams, render_latlong};
    let bad = brume::Error::Settings;
    let model = match a.model.as_str() {
        "preetham" => SkyModelKind::Preetham,
        "hosek-wilkie" | "hosek" => SkyModelKind::HosekWilkie,
        "perez" => SkyModelKind::Perez(PerezInput::ClearnessBrightness {
            epsilon: a.clearness.unwrap_or(6.2),
            delta: a.brightness.unwrap_or(0.12),
        }),
        "physical" => SkyModelKind::Physical { turbidity: a.turbidity },
        other => {
            return Err(bad(format!(
                "--model: unknown sky model '{other}' (preetham, perez, hosek-wilkie, physical)"
            )));
        }
    };
    let turbidity = a.turbidity.unwrap_or(3.0);
    if !(turbidity > 0.0 && turbidity.is_finite()) {
        return Err(bad(format!("--turbidity must be > 0, got {turbidity}")));
    }
    if !(0.0..=1.0).contains(&a.albedo) {
        return Err(bad(format!("--albedo must be in [0, 1], got {}", a.albedo)));
    }
    if !(-90.0..=90.0).contains(&a.sun_elevation) {
        return Err(bad(format!(
            "--sun-elevation must be in [-90, 90] degrees, got {}",
            a.sun_elevation
        )));
    }
    if !(2..=16384).contains(&a.width) {
        return Err(bad(format!("--width must be in 2..=16384, got {}", a.width)));
    }
    let params = SkyParams {
        model,
        turbidity,
        ground_albedo: a.albedo,
        sun_elevation_deg: a.sun_elevation,
        sun_azimuth_deg: a.sun_azimuth,
        ..SkyParams::default()
    };
    let (model, sun) = params.build();
    if model.clamped() {
        eprintln!(
            "warning: sky parameters outside the {} model's valid range were clamped",
            model.name()
        );
    }
    // The lat-long image is 2:1, so the width is made even.
    let w = a.width & !1;
    let image = render_latlong(&model, if a.no_sun { None } else { Some(&sun) }, w);
    brume::film::write_exr(&a.output, w, w / 2, &image)?;
    Ok(())
}

/// Arguments of `brume compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Test image (linear EXR).
    pub a: PathBuf,
    /// Reference image (linear EXR) of the same size.
    pub b: PathBuf,
}

/// Mean-luminance ratio and relative RMSE of luminance between two EXRs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// mean Y(a) / mean Y(b).
    pub ratio: f64,
    /// sqrt(mean((Y_a − Y_b)²)) / mean(Y_b), over all pixels.
    pub rel_rmse: f64,
    /// The same over the top half of the image.
    pub rel_rmse_top: f64,
    /// The same over the bottom half.
    pub rel_rmse_bottom: f64,
}

/// Compare two images of equal size (same metrics as `../shared/peers/compare.py`).
pub fn compare_images(w: u32, h: u32, a: &[Vec3], b: &[Vec3]) -> Comparison {
    let lum = |p: &Vec3| brume::spectral::luminance(*p) as f64;
    let rows = |r0: usize, r1: usize| {
        let (s, e) = (r0 * w as usize, r1 * w as usize);
        let mean_b = b[s..e].iter().map(lum).sum::<f64>() / (e - s).max(1) as f64;
        let mse = a[s..e].iter().zip(&b[s..e]).map(|(x, y)| (lum(x) - lum(y)).powi(2)).sum::<f64>()
            / (e - s).max(1) as f64;
        mse.sqrt() / mean_b.max(1e-12)
    };
    let (ma, mb) = (a.iter().map(lum).sum::<f64>(), b.iter().map(lum).sum::<f64>());
    let hh = h as usize / 2;
    Comparison {
        ratio: ma / mb.max(1e-30),
        rel_rmse: rows(0, h as usize),
        rel_rmse_top: rows(0, hh),
        rel_rmse_bottom: rows(hh, h as usize),
    }
}

/// `brume compare`.
pub fn compare(a: CompareArgs) -> Result<(), brume::Error> {
    let (wa, ha, pa) = brume::film::read_exr(&a.a)?;
    let (wb, hb, pb) = brume::film::read_exr(&a.b)?;
    if (wa, ha) != (wb, hb) {
        return Err(brume::Error::Settings(format!(
            "{} is {wa}x{ha} but {} is {wb}x{hb}",
            a.a.display(),
            a.b.display()
        )));
    }
    let c = compare_images(wa, ha, &pa, &pb);
    println!(
        "mean-luminance ratio A/B = {:.4}; relative RMSE of luminance: all {:.4} | top half {:.4} | bottom half {:.4}",
        c.ratio, c.rel_rmse, c.rel_rmse_top, c.rel_rmse_bottom
    );
    Ok(())
}

/// Arguments of `brume accuracy`.
#[derive(Args, Debug)]
pub struct AccuracyArgs {
    /// Scene: a .toml scene file, or a .gltf, .glb or .obj asset.
    pub scene: PathBuf,
    /// Output folder (results.csv, report.md, accuracy.png and the images).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Reference image (linear EXR of the study's size) instead of rendering one.
    #[arg(long, conflicts_with = "reference_spp")]
    pub reference: Option<PathBuf>,
    /// Samples per pixel of the rendered reference (default: 16 × the largest swept spp,
    /// at least 1024).
    #[arg(long = "reference-spp")]
    pub reference_spp: Option<u32>,
    /// A sweep, `KEY=V1,V2,…`; may be given more than once. Keys: spp, max_depth,
    /// max_volume_events (a number or inf), wavelengths (1 or 4), sky_table (WxH),
    /// sky (as --sky; separate values with `;` if one has commas). Default: spp=1,4,16,64
    /// and max_depth=1,2,4,16.
    #[arg(long = "sweep")]
    pub sweep: Vec<String>,
    /// Image width, px (default 160).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height, px (default: width × 9/16).
    #[arg(long)]
    pub height: Option<u32>,
    /// Base samples per pixel for the sweeps of other keys (default 16).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Independent seeds per setting (standard errors come from their spread), ≥ 1.
    #[arg(long, default_value_t = 3)]
    pub repeats: u32,
    /// Worker threads (0 = all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Base seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// No progress lines.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `brume accuracy`.
pub fn accuracy(a: AccuracyArgs) -> Result<(), brume::Error> {
    use brume::accuracy::{Reference, StudyBase, Sweep, SweepKey, run_study, write_study};
    let bad = brume::Error::Settings;
    let sweep_texts: Vec<String> = if a.sweep.is_empty() {
        vec!["spp=1,4,16,64".into(), "max_depth=1,2,4,16".into()]
    } else {
        a.sweep.clone()
    };
    let sweeps: Vec<Sweep> =
        sweep_texts.iter().map(|s| s.parse::<Sweep>()).collect::<Result<_, _>>().map_err(bad)?;
    if a.repeats == 0 {
        return Err(bad("--repeats must be at least 1".into()));
    }
    let prepared = load(&a.scene)?;
    let mut settings = settings_for(&prepared, None)?;
    settings.width = a.width.unwrap_or(160);
    settings.height =
        a.height.unwrap_or(((settings.width as f32 * 9.0 / 16.0).round() as u32).max(1));
    settings.spp = a.spp.unwrap_or(16);
    if let Some(t) = a.threads {
        settings.threads = t;
    }
    if let Some(s) = a.seed {
        settings.seed = s;
    }
    settings.validate().map_err(bad)?;
    let max_spp = sweeps
        .iter()
        .filter(|s| s.key == SweepKey::Spp)
        .flat_map(|s| s.values.iter().filter_map(|v| v.parse::<u32>().ok()))
        .chain([settings.spp])
        .max()
        .unwrap_or(settings.spp);
    let reference = match &a.reference {
        Some(p) => Reference::File(p.clone()),
        None => Reference::Render {
            spp: a.reference_spp.unwrap_or_else(|| max_spp.saturating_mul(16).max(1024)),
        },
    };
    let tone = settings.tone_map;
    let camera = camera_override(&prepared);
    let base = StudyBase { scene: prepared.loaded, settings, camera, fit_media: Vec::new() };
    let quiet = a.quiet;
    let study = run_study(&base, &reference, &sweeps, a.repeats, |line| {
        if !quiet {
            eprintln!("rendering {line}");
        }
    })?;
    write_study(&study, &a.output, &a.scene.display().to_string(), tone)?;
    if !quiet {
        println!("{}", brume::accuracy::csv(&study));
        eprintln!("wrote {}/{{results.csv, report.md, accuracy.png}}", a.output.display());
    }
    Ok(())
}
