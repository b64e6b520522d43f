//! The flags of `brume render` ([`RenderArgs`]), apart from the command, so that the
//! settings (`settings.rs`) and the command (`render.rs`) both read them without importing
//! each other.

use std::path::PathBuf;

use clap::Args;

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
    /// Turn off steering a share of the scattering directions in forward-scattering fog
    /// towards the sun (the phase function alone; for comparisons).
    #[arg(long = "no-sun-guiding")]
    pub no_sun_guiding: bool,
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
    /// Exposure of the PNG: an offset in EV (stops) from automatic exposure (which maps the
    /// log-average luminance of the surfaces, not the sky or background, to 0.18); `-1` is
    /// one stop darker. Default 0.
    #[arg(long, allow_hyphen_values = true)]
    pub exposure: Option<f32>,
    /// Absolute exposure of the PNG in EV: scale 2^EV on the film's units (no automatic
    /// exposure).
    #[arg(long = "exposure-abs", allow_hyphen_values = true, conflicts_with = "exposure")]
    pub exposure_abs: Option<f32>,
    /// A ground under the asset: `auto` (default: only when the default daylight sky is
    /// added, i.e. the scene has no light and no sky), `on` (always), `off`, or
    /// `shadow-catcher` (always, seen by the camera only through the shadows on it, over
    /// what is behind it; under a sky that is black below the horizon, e.g. the default
    /// daylight sky, the film is then transparent unless --transparent=false, so the
    /// catcher is a shadow matte to composite). Its height, albedo and size are in the scene
    /// file's `[ground]`.
    #[arg(long)]
    pub ground: Option<String>,
    /// Transparent film (Cycles' Film ▸ Transparent): the background is left out (colour
    /// 0, alpha 0), the shadow catcher becomes a shadow matte (black, alpha = its shadow),
    /// and the outputs are RGBA: the EXR premultiplied, the PNG straight alpha.
    /// `--transparent=false` keeps an opaque RGB film even with a shadow catcher. Default:
    /// on only for `--ground shadow-catcher` under a sky black below the horizon.
    #[arg(long, num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    pub transparent: Option<bool>,
    /// Add fog to the scene: comma-separated key=value pairs, e.g. `visibility=300m`,
    /// `sigma_s=0.02,sigma_a=0.002,g=0.7`, `visibility=2km,height=50m`, `droplet=10um`,
    /// `min=-10:-1:-10,max=10:5:10` (see docs/media.md). May be given more than once.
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
