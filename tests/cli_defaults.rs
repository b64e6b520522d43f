//! The defaults for bare assets through the CLI and the library: the default daylight sky
//! and ground (`--ground`, `[ground]`), `--exposure` as an offset from automatic exposure
//! and `--exposure-abs`, and the exposure mask.

#[path = "common/cli.rs"]
mod cli;

use std::path::Path;
use std::process::Output;

use brume::app::{
    DefaultLook, DevelopedImage, Effects, ExposureMask, GroundMode, RenderSettings, Renderer,
};
use brume::film::Exposure;
use cli::*;

const SMALL: [&str; 6] = ["--width", "24", "--height", "16", "--spp", "4"];

fn render(scene: &str, extra: &[&str], out: &Path) -> Output {
    let mut args = vec!["render", scene];
    args.extend(SMALL);
    args.extend(extra);
    args.extend(["-o", out.to_str().unwrap()]);
    brume(&args)
}

fn png_mean(p: &Path) -> f64 {
    let img = image::open(p).expect("PNG").to_rgb8();
    img.pixels().map(|p| p.0.iter().map(|c| *c as f64).sum::<f64>() / 3.0).sum::<f64>()
        / (img.width() * img.height()) as f64
}

/// A bare glTF (no light, no sky) gets the default sky and the ground; `--ground off`
/// removes the ground; `--sky none` falls back to the default sun alone.
#[test]
fn bare_gltf_gets_default_sky_and_ground() {
    let d = scratch("bare");
    let tri = repo("tests/fixtures/good/triangle.gltf");
    let o = render(&tri, &[], &d.join("a.png"));
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("default daylight sky"), "the default sky is reported: {e}");
    assert!(e.contains("added a ground: an infinite grey plane"), "the ground is reported: {e}");
    let o = render(&tri, &["--ground", "off"], &d.join("b.png"));
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("default daylight sky") && !e.contains("added a ground"), "{e}");
    let o = render(&tri, &["--sky", "none"], &d.join("c.png"));
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("default sun") && !e.contains("daylight sky"), "{e}");
    assert!(!e.contains("added a ground"), "no default sky, no automatic ground: {e}");
    // `brume info` shows the defaults.
    let o = brume(&["info", &tri]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    for want in ["defaults", "exposure: automatic", "ground (auto", "default daylight sky"] {
        assert!(out.contains(want), "brume info shows `{want}`: {out}");
    }
}

/// A scene with its own sky keeps it and gets no ground unless `--ground on` (or
/// `shadow-catcher`); bad modes are refused with a message naming the flag.
#[test]
fn ground_flag_modes() {
    let d = scratch("modes");
    let sky = repo("tests/fixtures/good/sky_hosek.toml");
    let o = render(&sky, &[], &d.join("a.png"));
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(!e.contains("added a ground") && !e.contains("default daylight"), "{e}");
    let o = render(&sky, &["--ground", "on"], &d.join("b.png"));
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("added a ground"), "--ground on adds it to any scene: {e}");
    let o = render(&sky, &["--ground", "bogus"], &d.join("c.png"));
    let e = stderr(&o);
    assert!(!o.status.success(), "--ground bogus must be refused");
    assert!(e.contains("--ground") && e.contains("not a ground mode"), "--ground bogus: {e}");
    // The shadow catcher is a ground like `on` (tests/shadow_catcher.rs checks what it shows).
    let o = render(&sky, &["--ground", "shadow-catcher"], &d.join("d.png"));
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("added a ground: an infinite shadow-catcher plane"), "{e}");
}

/// `[ground]` sets mode, height, albedo and size; bad values name the key.
#[test]
fn ground_section_of_the_scene_file() {
    let d = scratch("section");
    let tri = repo("tests/fixtures/good/triangle.gltf").replace('\\', "/");
    let write = |name: &str, ground: &str| {
        let p = d.join(name);
        std::fs::write(&p, format!("[[asset]]\npath = \"{tri}\"\n\n[ground]\n{ground}\n")).unwrap();
        p.to_string_lossy().into_owned()
    };
    let good = write("good.toml", "mode = \"on\"\nheight_m = -2.5\nalbedo = 0.5\nsize_m = 5\n");
    let o = render(&good, &[], &d.join("g.png"));
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("a grey disc 5 m across (albedo 0.5) at height -2.5 m"), "{e}");
    for (name, body, key) in [
        ("albedo.toml", "albedo = 1.5", "ground.albedo"),
        ("size.toml", "size_m = 0", "ground.size_m"),
        ("mode.toml", "mode = \"catcher\"", "ground.mode"),
        ("typo.toml", "albedoo = 0.5", "albedoo"),
    ] {
        let p = write(name, body);
        let o = render(&p, &[], &d.join("x.png"));
        let e = stderr(&o);
        assert!(!o.status.success(), "{name} must be refused");
        assert!(e.contains(key) && e.contains(name), "{name}: the message names {key}: {e}");
    }
}

/// `--exposure` is an offset from automatic exposure: ±1 EV brightens and darkens the PNG
/// around the automatic one; `--exposure-abs` is absolute and excludes `--exposure`.
#[test]
fn exposure_is_an_offset_and_exposure_abs_absolute() {
    let d = scratch("exposure");
    let tri = repo("tests/fixtures/good/triangle.gltf");
    let mean = |extra: &[&str], name: &str| {
        let p = d.join(name);
        let o = render(&tri, extra, &p);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        png_mean(&p)
    };
    let (dark, auto, bright) = (
        mean(&["--exposure", "-1"], "m.png"),
        mean(&[], "0.png"),
        mean(&["--exposure", "1"], "p.png"),
    );
    assert!(dark < auto && auto < bright, "offsets order the means: {dark} {auto} {bright}");
    // The same offset as an absolute EV is a different image (auto ≠ 2^0 here).
    let abs = mean(&["--exposure-abs", "0"], "a.png");
    assert!((abs - auto).abs() > 1.0, "absolute 0 EV is not automatic: {abs} vs {auto}");
    let o = render(&tri, &["--exposure", "1", "--exposure-abs", "1"], &d.join("x.png"));
    assert!(!o.status.success(), "--exposure with --exposure-abs must be refused");
}

fn bare_renderer(exposure: Exposure, ground: GroundMode) -> Renderer {
    let path = repo("tests/fixtures/good/triangle.gltf");
    let mut s = RenderSettings { width: 32, height: 24, spp: 2, exposure, ..Default::default() };
    s.ground.mode = ground;
    let mut r = Renderer::new(s);
    r.set_scene_file(path);
    r.run().expect("renders");
    r
}

/// The library: the default look is recorded, the exposure mask leaves the sky out, and a
/// relative exposure is the automatic scale times 2^EV.
#[test]
fn library_default_look_and_exposure_mask() {
    let auto = bare_renderer(Exposure::Auto, GroundMode::Off);
    let w = auto.world();
    let look = w.resource::<DefaultLook>();
    assert!(look.sky && look.ground.is_none(), "{look:?}");
    assert!(w.resource::<Effects>().default_sky);
    let mask = &w.resource::<ExposureMask>().0;
    let hits = mask.iter().filter(|b| **b).count();
    // The framed triangle covers part of the frame, the sky the rest.
    assert!(hits > 0 && hits < mask.len(), "{hits} of {} pixels see a surface", mask.len());
    let s_auto = w.resource::<DevelopedImage>().exposure_scale;
    let rel = bare_renderer(Exposure::Relative(-2.0), GroundMode::Off);
    let s_rel = rel.world().resource::<DevelopedImage>().exposure_scale;
    // Same seed, same image: the ratio is 2^-2 up to f32 round-off (1e-6 relative).
    assert!((s_rel / s_auto - 0.25).abs() < 1e-6, "{s_rel} / {s_auto}");
    // A scene with its own sky is metered over the whole frame, as before: no mask.
    let mut own =
        Renderer::new(RenderSettings { width: 16, height: 12, spp: 1, ..Default::default() });
    own.set_scene(
        brume::scene::load_asset(Path::new(&repo("tests/fixtures/good/sky_extras.gltf")))
            .expect("loads"),
    );
    own.run().expect("renders");
    assert!(own.world().get_resource::<ExposureMask>().is_none(), "own sky: frame metering");
    assert!(own.world().get_resource::<DefaultLook>().is_none());
    let on = bare_renderer(Exposure::Auto, GroundMode::Auto);
    let g = on.world().resource::<DefaultLook>().ground.expect("auto ground under default sky");
    assert!(g.size_m.is_none() && g.albedo == brume::app::DEFAULT_GROUND_ALBEDO, "{g:?}");
}

fn add_lamp(mut commands: bevy_ecs::system::Commands) {
    commands.spawn(brume::app::PunctualLight(brume::scene::Light {
        name: "user lamp".into(),
        kind: brume::scene::LightKind::Point { intensity_cd: 100.0 },
        color: [1.0; 3],
        position: glam::Vec3::new(0.0, 3.0, 2.0),
        direction: -glam::Vec3::Y,
        range_m: None,
    }));
}

/// A Build system that adds a light after the default look was chosen (ordered only before
/// the Lights set) withdraws it: no default sky, no automatic ground (the geometry is
/// rebuilt without the plane), no notes about them.
#[test]
fn a_light_added_in_build_withdraws_the_default_look() {
    use bevy_ecs::schedule::IntoScheduleConfigs;
    let mut r =
        Renderer::new(RenderSettings { width: 16, height: 12, spp: 2, ..Default::default() });
    r.set_scene_file(repo("tests/fixtures/good/triangle.gltf"));
    r.add_systems(brume::app::Stage::Build, add_lamp.before(brume::app::BuildSystems::Lights));
    r.run().expect("renders");
    let w = r.world();
    // (Absent when the lamp's system happened to run before the look was chosen.)
    let look = w.get_resource::<DefaultLook>();
    assert!(look.is_none_or(|l| !l.sky && l.ground.is_none()), "{look:?}");
    assert_eq!(w.resource::<brume::app::Geometry>().0.plane_count(), 0, "the ground is removed");
    let effects = w.resource::<Effects>();
    assert!(!effects.default_sky && effects.sky.is_none() && effects.punctual_lights == 1);
    assert!(w.resource::<brume::app::BuildNotes>().0.is_empty(), "no default-look notes");
}
