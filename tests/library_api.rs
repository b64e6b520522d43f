//! The library path (issue 13, item 8): scene files through `Renderer`, the diagnostics
//! resource, the output check before rendering, and where exposure is metered.

#[path = "common/cli.rs"]
mod cli;

use std::path::{Path, PathBuf};
use std::process::Command;

use brume::prelude::*;
use cli::scratch;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

#[test]
fn from_scene_file_applies_render_and_camera_sections() {
    let mut r = Renderer::from_scene_file(repo("tests/fixtures/good/scene.toml"))
        .unwrap_or_else(|e| panic!("scene.toml loads: {e}"));
    let s = r.world().resource::<RenderSettings>().clone();
    // The fixture's [render] section, key by key.
    assert_eq!((s.width, s.height, s.spp, s.max_depth, s.seed), (320, 180, 16, 6, 7), "[render]");
    assert_eq!(s.tone_map, ToneMap::KhronosPbrNeutral, "render.tone_map");
    // `[render] exposure` is an offset from automatic exposure (`exposure_abs` is absolute).
    assert_eq!(s.exposure, Exposure::Relative(-1.5), "render.exposure");
    {
        let mut s = r.world_mut().resource_mut::<RenderSettings>();
        (s.width, s.height, s.spp) = (8, 6, 1);
    }
    r.prepare().unwrap_or_else(|e| panic!("prepare: {e}"));
    let cam = &r.world().resource::<ActiveCamera>().0;
    assert_eq!(cam.source, "scene file [camera]", "[camera] is the camera");
    // [camera] position = [0, 1.7, 5].
    assert!((cam.position() - Vec3::new(0.0, 1.7, 5.0)).length() < 1e-5, "at {}", cam.position());
}

#[test]
fn set_scene_file_accepts_a_scene_file() {
    let mut r = Renderer::new(RenderSettings { spp: 1, ..Default::default() });
    r.set_scene_file(repo("tests/fixtures/good/scene.toml"));
    r.prepare().unwrap_or_else(|e| panic!("a .toml through set_scene_file: {e}"));
    let s = r.world().resource::<RenderSettings>();
    assert_eq!((s.width, s.spp, s.seed), (320, 16, 7), "[render] replaces the given settings");
    assert_eq!(r.world().resource::<ActiveCamera>().0.source, "scene file [camera]", "[camera]");
}

#[test]
fn library_render_of_a_scene_file_equals_the_cli() {
    let d = scratch("same");
    let (lib, cli) = (d.join("lib.exr"), d.join("cli.exr"));
    let scene = repo("scenes/platforms.toml");
    let mut r = Renderer::from_scene_file(&scene).expect("platforms loads");
    {
        let mut s = r.world_mut().resource_mut::<RenderSettings>();
        (s.width, s.height, s.spp) = (40, 22, 2);
        s.exr = Some(lib.clone());
    }
    r.run().unwrap_or_else(|e| panic!("library render: {e}"));
    let out = Command::new(env!("CARGO_BIN_EXE_brume"))
        .args(["render", &scene.to_string_lossy(), "--width", "40", "--height", "22"])
        .args(["--spp", "2", "-q", "-o", &cli.to_string_lossy()])
        .output()
        .expect("run brume");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (a, b) = (std::fs::read(&lib).unwrap_or_default(), std::fs::read(&cli).unwrap_or_default());
    assert!(!a.is_empty() && a == b, "the library and the CLI render the scene file identically");
}

#[test]
fn diagnostics_hold_loader_warnings_and_build_notes() {
    let mut r = Renderer::from_scene_file(repo("tests/fixtures/good/unsupported_extensions.gltf"))
        .expect("fixture loads");
    assert!(r.diagnostics().warnings.is_empty(), "nothing before prepare");
    {
        let mut s = r.world_mut().resource_mut::<RenderSettings>();
        (s.width, s.height, s.spp) = (4, 4, 1);
    }
    r.prepare().expect("prepare");
    let d = r.world().resource::<Diagnostics>();
    assert!(
        d.warnings.iter().any(|w| w.contains("EXT_imaginary_a")),
        "loader warnings reach the resource: {d:?}"
    );
    assert!(d.notes.iter().any(|n| n.contains("default sun")), "build notes too: {d:?}");
}

#[test]
fn unwritable_output_fails_before_loading() {
    let mut r = Renderer::new(RenderSettings {
        width: 4,
        height: 4,
        spp: 1,
        png: Some("/nonexistent-brume-dir/x.png".into()),
        ..Default::default()
    });
    r.set_scene_file(repo("tests/fixtures/good/triangle.gltf"));
    let err = r.prepare().map(|_| ()).map_err(|e| e.to_string());
    let msg = err.err().unwrap_or_default();
    assert!(msg.contains("cannot write") && msg.contains("does not exist"), "message: {msg}");
    assert!(!r.world().contains_resource::<brume::app::Geometry>(), "nothing was built");
}

/// The triangle fixture developed with and without a Develop post-process that doubles the
/// linear image.
fn develop_with_doubling(double: bool) -> DevelopedImage {
    let mut r = Renderer::from_scene_file(repo("tests/fixtures/good/triangle.gltf")).expect("load");
    {
        let mut s = r.world_mut().resource_mut::<RenderSettings>();
        (s.width, s.height, s.spp) = (8, 8, 2);
    }
    if double {
        r.add_systems(
            Stage::Develop,
            (|mut img: ResMut<DevelopedImage>| img.linear.iter_mut().for_each(|p| *p *= 2.0))
                .in_set(DevelopSystems::PostProcess),
        );
    }
    r.run().expect("render");
    r.world().resource::<DevelopedImage>().clone()
}

#[test]
fn automatic_exposure_is_metered_before_post_processing() {
    let (plain, doubled) = (develop_with_doubling(false), develop_with_doubling(true));
    assert_eq!(plain.exposure_scale, doubled.exposure_scale, "the same metered exposure");
    // Same seed, so the doubled EXR is exactly twice the plain one.
    assert!(plain.linear.iter().zip(&doubled.linear).all(|(a, b)| *a * 2.0 == *b), "EXR × 2");
    // ... and the PNG shows it: some pixel is brighter, none darker. (Metered after the
    // post-process, automatic exposure would undo the doubling and the PNGs would match.)
    let sum = |d: &DevelopedImage| d.display.iter().flatten().map(|&v| v as u32).sum::<u32>();
    assert!(sum(&doubled) > sum(&plain), "the post-process shows in the PNG");
}

/// The film of platforms.toml at 24×14, 2 spp, with `visibility=50m` fog added either by
/// [`Renderer::add_fog`] or the way `--fog` did before it (the medium pushed onto the loaded
/// scene, its index in `FitMediaToScene`).
fn fogged_film(by_add_fog: bool) -> Vec<Vec3> {
    let l = brume::app::load_scene_or_asset(&repo("scenes/platforms.toml")).expect("load");
    let mut s = brume::app::settings_from_scene(l.file.as_ref(), &l.loaded).expect("settings");
    (s.width, s.height, s.spp) = (24, 14, 2);
    let mut loaded = l.loaded;
    let fog = brume::scene::parse_fog_spec("visibility=50m").expect("fog spec");
    let fit = loaded.media.len();
    if !by_add_fog {
        loaded.media.push(fog.clone());
    }
    let mut r = Renderer::new(s);
    let f = l.file.as_ref().expect("a scene file");
    brume::app::insert_camera_resources(
        r.world_mut(),
        brume::app::camera_from_scene_file(f),
        brume::app::camera_options_from_scene_file(f),
    );
    if by_add_fog {
        brume::app::add_fog_medium(r.world_mut(), fog);
    } else {
        r.world_mut().insert_resource(brume::app::FitMediaToScene(vec![fit]));
    }
    r.set_scene(loaded);
    r.run().expect("render");
    r.world().resource::<FilmBuffer>().0.to_linear_srgb()
}

#[test]
fn add_fog_renders_exactly_what_the_flag_did() {
    // Same media in the same order, the same one fitted: bit-identical images.
    assert_eq!(fogged_film(true), fogged_film(false), "add_fog vs the old --fog path");
}
