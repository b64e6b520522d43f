//! Extending brume with your own ECS systems, one per stage:
//!
//! * a **Build** system that adds a lamp at the camera (a "head lamp"), after the camera is
//!   chosen and before the light sampler is built;
//! * a **Render** system that logs every pass;
//! * a **Develop** post-process (a vignette). Exposure is metered before post-processing,
//!   so the vignette darkens the corners of the PNG as it does those of the EXR.
//!
//! ```text
//! cargo run --release --example custom_system -- [SCENE] [OUT.png]
//! ```
//! (default: `scenes/platforms.toml`, `custom_system.png`). Only `brume` is needed as a
//! dependency: `brume::prelude` re-exports `bevy_ecs` and `glam`. No `#[derive(Resource)]`
//! is used here, so nothing else is needed; the systems share state through closures.

use std::path::Path;
use std::sync::{Arc, Mutex};

use brume::prelude::*;

/// What [`run`] did, for the caller (and the test in `tests/examples.rs`) to check.
#[derive(Debug)]
pub struct Outcome {
    /// The render's summary.
    pub stats: RenderStats,
    /// `samples_done` after each pass, as the Render system logged it.
    pub passes: Vec<u32>,
    /// The renderer, to inspect its world (lights, film, developed image).
    pub renderer: Renderer,
}

/// Vignette strength: the corners get `1 − VIGNETTE` of their light.
pub const VIGNETTE: f32 = 0.5;

/// Name of the lamp the Build system adds.
pub const LAMP: &str = "head lamp";

/// Build: a point lamp 0.5 m above the camera (runs after the camera is chosen, before the
/// light sampler is built, so the lamp is sampled like any scene light).
fn add_head_lamp(mut commands: Commands, camera: Res<ActiveCamera>) {
    commands.spawn(PunctualLight(Light {
        name: LAMP.into(),
        kind: LightKind::Point { intensity_cd: 200.0 },
        color: [1.0, 0.85, 0.7],
        position: camera.0.position() + Vec3::Y * 0.5,
        direction: Vec3::NEG_Z,
        range_m: None,
    }));
}

/// Develop post-process: `1 − VIGNETTE · r²`, with r the distance from the centre in units of
/// the half diagonal (1 in the corners).
fn vignette(mut image: ResMut<DevelopedImage>) {
    let w = image.width as usize;
    let (cx, cy) = (0.5 * image.width as f32, 0.5 * image.height as f32);
    let r2_max = cx * cx + cy * cy;
    for (i, p) in image.linear.iter_mut().enumerate() {
        let (x, y) = ((i % w) as f32 + 0.5 - cx, (i / w) as f32 + 0.5 - cy);
        *p *= vignette_factor((x * x + y * y) / r2_max);
    }
}

/// The vignette's multiplier at squared normalised radius `r2` (0 centre, 1 corner).
pub fn vignette_factor(r2: f32) -> f32 {
    1.0 - VIGNETTE * r2.clamp(0.0, 1.0)
}

/// Render `scene` with the three systems; `adjust` changes the settings first (size, spp,
/// outputs).
pub fn run(scene: &Path, adjust: impl FnOnce(&mut RenderSettings)) -> Result<Outcome, Error> {
    let mut r = Renderer::from_scene_file(scene)?;
    adjust(&mut r.world_mut().resource_mut::<RenderSettings>());
    let log = Arc::new(Mutex::new(Vec::new()));
    let pass_log = log.clone();
    r.add_systems(
        Stage::Build,
        add_head_lamp.after(BuildSystems::Camera).before(BuildSystems::Lights),
    );
    r.add_systems(
        Stage::Render,
        (move |p: Res<RenderProgress>| {
            println!("pass {}: {} spp", p.passes, p.samples_done);
            if let Ok(mut v) = pass_log.lock() {
                v.push(p.samples_done);
            }
        })
        .in_set(RenderSystems::AfterTrace),
    );
    r.add_systems(Stage::Develop, vignette.in_set(DevelopSystems::PostProcess));
    let stats = r.run()?;
    let passes = log.lock().map(|v| v.clone()).unwrap_or_default();
    Ok(Outcome { stats, passes, renderer: r })
}

fn main() -> Result<(), Error> {
    let mut args = std::env::args().skip(1);
    let scene = args.next().unwrap_or_else(|| "scenes/platforms.toml".into());
    let out = args.next().unwrap_or_else(|| "custom_system.png".into());
    let o = run(Path::new(&scene), |s| {
        s.width = 320;
        s.height = 180;
        s.spp = 16;
        s.png = Some(out.clone().into());
    })?;
    for w in &o.renderer.diagnostics().warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "{} passes, {} spp, estimated relative error {:.3}; wrote {out}",
        o.passes.len(),
        o.stats.samples_per_pixel,
        o.stats.error_estimate
    );
    Ok(())
}
