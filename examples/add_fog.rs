//! `brume render SCENE --fog visibility=…` from the library: load a scene file with all its
//! sections, add fog with [`Renderer::add_fog`] (an unbounded fog fills a box around the
//! scene and the camera, as the flag does), render, and read the warnings and notes.
//!
//! ```text
//! cargo run --release --example add_fog -- [SCENE] [FOG] [OUT.png]
//! ```
//! (default: `scenes/platforms.toml`, `visibility=60m`, `add_fog.png`).

use std::path::Path;

use brume::prelude::*;

/// Render `scene` with the fog `spec` added; `adjust` changes the settings first.
pub fn run(
    scene: &Path,
    spec: &str,
    adjust: impl FnOnce(&mut RenderSettings),
) -> Result<Renderer, Error> {
    let mut r = Renderer::from_scene_file(scene)?;
    adjust(&mut r.world_mut().resource_mut::<RenderSettings>());
    r.add_fog(spec)?;
    r.run()?;
    Ok(r)
}

fn main() -> Result<(), Error> {
    let mut args = std::env::args().skip(1);
    let scene = args.next().unwrap_or_else(|| "scenes/platforms.toml".into());
    let fog = args.next().unwrap_or_else(|| "visibility=60m".into());
    let out = args.next().unwrap_or_else(|| "add_fog.png".into());
    let r = run(Path::new(&scene), &fog, |s| {
        s.width = 320;
        s.height = 180;
        s.spp = 16;
        s.png = Some(out.clone().into());
    })?;
    let d = r.diagnostics();
    for w in &d.warnings {
        eprintln!("warning: {w}");
    }
    for n in &d.notes {
        eprintln!("note: {n}");
    }
    let media = &r.world().resource::<Media>().0;
    println!("{} media; wrote {out}", media.media().len());
    Ok(())
}
