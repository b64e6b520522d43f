//! `brume info`: what a scene contains and which effects a render would simulate.

use std::path::PathBuf;

use brume::app::{
    ActiveCamera, BuildNotes, Effects, Geometry, LoadReport, Materials, RenderSettings,
};
use brume::scene::{LightKind, round_sig};
use clap::Args;

use super::load::load;
use super::settings::{camera_options, renderer_for, settings_for};

/// Arguments of `brume info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Scene: a .toml scene file, or a .gltf, .glb or .obj asset.
    pub scene: PathBuf,
    /// As `brume render --emissive-units`: nits or blender.
    #[arg(long = "emissive-units")]
    pub emissive_units: Option<String>,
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
            tags.push(if m.volume.is_some_and(|v| v.thickness_m > 0.0) {
                "transmission (refracting solid)"
            } else {
                "transmission (thin-walled)"
            });
        }
        if m.unlit {
            tags.push("unlit");
        }
        let [r, g, b, alpha] = m.base_color.map(|c| round_sig(c, 3));
        let alpha = if m.base_color[3] < 1.0 { format!(", alpha {alpha}") } else { String::new() };
        println!(
            "  - {}: base colour RGB ({r}, {g}, {b}){alpha}, metallic {}, roughness {}{}{}",
            m.name,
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
            LightKind::Directional { illuminance_lux: illuminance } => {
                format!("directional, {illuminance} lux")
            }
            LightKind::Point { intensity_cd: intensity } => format!("point, {intensity} cd"),
            LightKind::Spot {
                intensity_cd: intensity,
                inner_cone_rad: inner_cone,
                outer_cone_rad: outer_cone,
            } => format!(
                "spot, {intensity} cd, cone {:.1}°–{:.1}°",
                inner_cone.to_degrees(),
                outer_cone.to_degrees()
            ),
        };
        let [r, g, b] = li.color.map(|c| round_sig(c, 3));
        println!("  - {}: {what}, colour RGB ({r}, {g}, {b})", li.name);
    }
    println!("cameras: {}", l.cameras.len());
    for c in &l.cameras {
        println!("  - {}: {}", c.name, c.projection.describe());
    }
    println!("media: {}", l.media.len());
    for m in &l.media {
        println!("  - {m}");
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
    if let Some(bg) = settings.background {
        let [r, g, b] = bg.map(|c| round_sig(c, 3));
        println!(
            "background: RGB ({r}, {g}, {b}) in {} units",
            settings.background_units(&i.emissive_units).name()
        );
    }
    for w in &i.warnings {
        println!("warning: {w}");
    }
    for n in &i.notes {
        println!("note: {n}");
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
    print_defaults(w);
    Ok(())
}

/// The defaults a render of this scene with no flags would use (`docs/scene-files.md`, "Defaults for bare assets").
fn print_defaults(w: &bevy_ecs::world::World) {
    let s = w.resource::<RenderSettings>();
    let look = w.get_resource::<brume::app::DefaultLook>();
    println!("defaults (flags and the scene file override them):");
    println!(
        "  image: {}×{} px, {} spp, max depth {}, tone map {}",
        s.width, s.height, s.spp, s.max_depth, s.tone_map
    );
    let exposure = match s.exposure {
        brume::film::Exposure::Auto => "automatic: the log-average luminance → 0.18".to_string(),
        brume::film::Exposure::Relative(ev) => format!("automatic {ev:+} EV (--exposure)"),
        brume::film::Exposure::Manual(ev) => {
            format!("absolute {ev} EV, scale 2^EV on film units (--exposure-abs)")
        }
    };
    let metered = if look.is_some() {
        "over the pixels that see a surface (not the sky, the sun or the background)"
    } else {
        "over the whole frame"
    };
    println!("  exposure: {exposure}, metered {metered}");
    let sky = if look.is_some_and(|l| l.sky) {
        "the default daylight sky and sun (the scene has no light and no sky; --sky none: the default sun alone)"
    } else {
        "the scene's own lights / sky"
    };
    println!("  lighting: {sky}");
    let e = w.resource::<Effects>();
    let film = match (e.transparent, e.transparent_auto) {
        (true, true) => {
            "transparent, automatically (a shadow catcher under a sky black below the horizon; --transparent=false: opaque RGB): RGBA EXR (premultiplied) and PNG (straight alpha)"
        }
        (true, false) => {
            "transparent (--transparent): RGBA EXR (premultiplied) and PNG (straight alpha), background α 0"
        }
        (false, _) => "opaque: RGB EXR and PNG (--transparent: RGBA, background α 0)",
    };
    println!("  film: {film}");
    let mode = match s.ground.mode {
        brume::app::GroundMode::Auto => "auto, only under the default sky",
        brume::app::GroundMode::On => "on",
        brume::app::GroundMode::Off => "off",
        brume::app::GroundMode::ShadowCatcher => {
            "shadow-catcher (the camera sees only the shadows on it, over what is behind it)"
        }
    };
    match look.and_then(|l| l.ground) {
        Some(g) => println!(
            "  ground ({mode}): {}, albedo {}, at height {} m",
            g.describe_shape(),
            g.albedo,
            round_sig(g.height_m, 4)
        ),
        None => println!("  ground ({mode}): none"),
    }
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
