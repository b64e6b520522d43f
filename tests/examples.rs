//! The shipped examples, run through their own code (`examples/*.rs` included as modules)
//! with assertions on what each promises. `cargo test --release --examples` builds them as
//! programs too.

#[allow(dead_code)]
#[path = "../examples/custom_system.rs"]
mod custom_system;

#[allow(dead_code)]
#[path = "../examples/add_fog.rs"]
mod add_fog;

use std::path::{Path, PathBuf};

use brume::prelude::*;

fn platforms() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/platforms.toml")
}

/// A small, quick render of the shipped scene.
fn small(s: &mut RenderSettings) {
    s.width = 32;
    s.height = 18;
    s.spp = 4;
}

#[test]
fn custom_system_adds_a_lamp_logs_passes_and_post_processes() {
    let o = match custom_system::run(&platforms(), small) {
        Ok(o) => o,
        Err(e) => panic!("custom_system example failed: {e}"),
    };
    let w = o.renderer.world();
    // Build system: the lamp is one more punctual light than the scene has.
    let plain = {
        let mut r = Renderer::from_scene_file(platforms()).expect("scene loads");
        small(&mut r.world_mut().resource_mut::<RenderSettings>());
        r.prepare().expect("plain prepare");
        r.world().resource::<Effects>().punctual_lights
    };
    assert_eq!(
        w.resource::<Effects>().punctual_lights,
        plain + 1,
        "the Build system's lamp must reach the light sampler"
    );
    // Render system: one log entry per pass, ending at the sample count.
    let progress = *w.resource::<RenderProgress>();
    assert_eq!(o.passes.len() as u32, progress.passes, "one log line per pass: {:?}", o.passes);
    assert_eq!(o.passes.last().copied(), Some(4), "the last pass ends at 4 spp: {:?}", o.passes);
    // Develop post-process: the developed image is the film times the vignette, and the
    // exposure was metered before it (on the film's image).
    let film = w.resource::<FilmBuffer>().0.to_linear_srgb();
    let img = w.resource::<DevelopedImage>();
    let corner = custom_system::vignette_factor(
        // Pixel (0, 0): centre offset (−15.5, −8.5) px of a half diagonal (16, 9).
        (15.5f32 * 15.5 + 8.5 * 8.5) / (16.0 * 16.0 + 9.0 * 9.0),
    );
    // One f32 multiply of the same values: equal up to one rounding (relative 1e-6).
    let (want, got) = (film[0] * corner, img.linear[0]);
    assert!(
        (want - got).abs().max_element() <= 1e-6 * want.abs().max_element(),
        "corner pixel {got} vs film × vignette {want}"
    );
    let metered = brume::film::exposure_scale(&film, Exposure::Auto);
    assert_eq!(img.exposure_scale, metered, "exposure is metered before post-processing");
}

#[test]
fn add_fog_fills_the_scene_and_changes_the_image() {
    let mut r = match add_fog::run(&platforms(), "visibility=30m,min=-20:0:-20,max=20:10:20", small)
    {
        Ok(r) => r,
        Err(e) => panic!("add_fog example failed: {e}"),
    };
    let bounded = r.world().resource::<Media>().0.media().len();
    // The scene has one medium (its ground fog); the example adds one.
    assert_eq!(bounded, 2, "scene fog + the added fog");
    // An unbounded fog is fitted to the scene (what --fog does), with a note.
    r = add_fog::run(&platforms(), "visibility=30m", small).expect("unbounded fog renders");
    let notes = &r.diagnostics().notes;
    assert!(
        notes.iter().any(|n| n.contains("fills the box")),
        "an unbounded fog is fitted to the scene, with a note: {notes:?}"
    );
    let fogged = r.world().resource::<FilmBuffer>().0.to_linear_srgb();
    let mut plain = Renderer::from_scene_file(platforms()).expect("scene loads");
    small(&mut plain.world_mut().resource_mut::<RenderSettings>());
    plain.run().expect("plain render");
    let clear = plain.world().resource::<FilmBuffer>().0.to_linear_srgb();
    let changed = fogged.iter().zip(&clear).filter(|(a, b)| a != b).count();
    // 30 m of fog in a ~20 m scene changes nearly every pixel; half is a loose floor that a
    // fog which was silently dropped (0 changed) cannot reach.
    assert!(changed > fogged.len() / 2, "fog changed only {changed} of {} pixels", fogged.len());
}
