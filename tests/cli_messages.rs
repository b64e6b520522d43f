//! The `brume` binary's messages and output formats, end to end (issue #13, items 5 and 7):
//! `brume sky` writes what the extension says, flag errors quote what the user typed, TOML
//! errors list every unknown key with a suggestion, and `brume info` speaks in words.

#[path = "common/cli.rs"]
mod cli;

use std::path::Path;
use std::process::Output;

use cli::*;

/// `brume sky --width 32 -o PATH` with the default model.
fn sky_to(path: &Path) -> Output {
    brume(&["sky", "--width", "32", "-o", path.to_str().unwrap()])
}

#[test]
fn sky_writes_an_exr_for_exr() {
    let d = scratch("sky-exr");
    let p = d.join("sky.exr");
    let out = sky_to(&p);
    assert!(out.status.success(), "brume sky: {}", stderr(&out));
    let (w, h, px) = brume::film::read_exr(&p).expect("a real EXR");
    assert_eq!((w, h), (32, 16));
    assert!(px.iter().any(|c| c.max_element() > 0.0), "EXR is black");
}

#[test]
fn sky_writes_radiance_hdr_for_hdr() {
    let d = scratch("sky-hdr");
    let p = d.join("sky.hdr");
    let out = sky_to(&p);
    assert!(out.status.success(), "brume sky: {}", stderr(&out));
    let bytes = std::fs::read(&p).expect("HDR written");
    assert!(bytes.starts_with(b"#?RADIANCE"), "not a Radiance file: {:?}", &bytes[..10]);
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Hdr)
        .expect("HDR decodes")
        .to_rgb32f();
    assert_eq!(img.dimensions(), (32, 16));
    // Linear radiance, not a developed image: the same pixels as the EXR, within RGBE's
    // 8-bit mantissa.
    let q = d.join("sky.exr");
    assert!(sky_to(&q).status.success());
    let (_, _, exr) = brume::film::read_exr(&q).expect("EXR");
    for (a, b) in img.pixels().zip(&exr) {
        let b = [b.x, b.y, b.z];
        for c in 0..3 {
            let tol = 0.02 * b[c].abs().max(1e-3 * b.iter().cloned().fold(0.0, f32::max));
            assert!((a.0[c] - b[c]).abs() <= tol + 1e-6, "HDR {} vs EXR {}", a.0[c], b[c]);
        }
    }
}

#[test]
fn sky_writes_a_tone_mapped_png_for_png() {
    let d = scratch("sky-png");
    let p = d.join("sky.png");
    let out = sky_to(&p);
    assert!(out.status.success(), "brume sky: {}", stderr(&out));
    let bytes = std::fs::read(&p).expect("PNG written");
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG file (an EXR named .png?)");
    let img = image::load_from_memory(&bytes).expect("PNG decodes").to_rgb8();
    assert_eq!(img.dimensions(), (32, 16));
    // Tone-mapped: neither black nor clipped white everywhere.
    let mean = img.as_raw().iter().map(|&v| v as f64).sum::<f64>() / img.as_raw().len() as f64;
    assert!((20.0..235.0).contains(&mean), "PNG mean {mean}");
}

#[test]
fn sky_refuses_an_unknown_extension_and_writes_nothing() {
    let d = scratch("sky-bad");
    for name in ["sky.jpg", "sky"] {
        let p = d.join(name);
        let out = sky_to(&p);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{name}: must fail: {err}");
        assert!(err.contains(&p.display().to_string()), "{name}: names the path: {err}");
        assert!(err.contains(".exr") && err.contains(".hdr") && err.contains(".png"), "{err}");
        if name == "sky.jpg" {
            assert!(err.contains("'.jpg'"), "names the extension: {err}");
        } else {
            assert!(err.contains("no file extension"), "{err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing written in {}", d.display());
}

// ---------------------------------------------------------------- item 7: messages

/// A tiny, fast render of `scene` with extra flags, to `dir/out.exr`.
fn tiny_render(scene: &str, dir: &Path, extra: &[&str]) -> Output {
    let out = dir.join("out.exr");
    let mut args = vec![
        "render",
        scene,
        "--width",
        "16",
        "--height",
        "9",
        "--spp",
        "1",
        "-q",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    brume(&args)
}

/// Asserts `out` failed with exit status 1, one `error:` line, no panic, and returns stderr.
fn failed(out: &Output) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "must fail with status 1: {err}");
    assert!(err.starts_with("error: "), "one error line: {err}");
    assert!(!err.contains("panicked"), "no panic: {err}");
    err
}

#[test]
fn albedo_errors_name_the_flag_as_typed() {
    let d = scratch("albedo");
    // streetlamp.toml has no sky: the flag has nothing to apply to.
    let scene = repo("scenes/streetlamp.toml");
    let err = failed(&tiny_render(&scene, &d, &["--albedo", "0.5"]));
    assert!(err.starts_with("error: --albedo: "), "names --albedo: {err}");
    assert!(!err.contains("--ground-albedo"), "does not name a flag not typed: {err}");
    assert!(
        err.contains("no sky") && err.contains("--sky MODEL"),
        "says why and what to do: {err}"
    );
    // The alias is accepted and named as typed.
    let err = failed(&tiny_render(&scene, &d, &["--ground-albedo", "0.5"]));
    assert!(err.starts_with("error: --ground-albedo: "), "names the alias as typed: {err}");
    let err = failed(&tiny_render(&scene, &d, &["--sky", "hosek", "--albedo", "1.5"]));
    assert!(err.starts_with("error: --albedo: ") && err.contains("1.5"), "range: {err}");
    assert!(!d.join("out.exr").exists(), "nothing written");
}

#[test]
fn fog_error_quotes_what_was_typed() {
    let d = scratch("fog");
    let err = failed(&tiny_render(&repo("scenes/streetlamp.toml"), &d, &["--fog", "g=0.5"]));
    assert!(err.starts_with("error: --fog `g=0.5`: "), "quotes the user's text: {err}");
    assert!(
        !err.contains("--fog `sigma_s`"),
        "does not quote an untyped key as the culprit: {err}"
    );
    assert!(err.contains("visibility"), "says what is missing: {err}");
}

#[test]
fn turbidity_and_albedo_adjust_the_scene_sky_without_sky_flag() {
    let d = scratch("turbidity");
    // platforms.toml has its own [sky]: hosek-wilkie, turbidity 3, ground albedo 0.2.
    let scene = repo("scenes/platforms.toml");
    let exr = |extra: &[&str]| {
        let out = tiny_render(&scene, &d, extra);
        assert!(out.status.success(), "{extra:?}: {}", stderr(&out));
        brume::film::read_exr(&d.join("out.exr")).expect("EXR").2
    };
    let base = exr(&[]);
    assert_eq!(exr(&["--turbidity", "3"]), base, "the file's own turbidity: same image");
    assert_eq!(exr(&["--albedo", "0.2"]), base, "the file's own albedo: same image");
    assert_ne!(exr(&["--turbidity", "8"]), base, "--turbidity 8 changes the scene's sky");
    assert_ne!(exr(&["--albedo", "0.9"]), base, "--albedo 0.9 changes the scene's sky");
    // A scene sky without turbidity: a clear message naming the flag and the model.
    let toml = d.join("uniform.toml");
    std::fs::write(&toml, "[sky]\nmodel = \"uniform\"\ncolor = [0.5, 0.5, 0.5]\n").unwrap();
    let err = failed(&tiny_render(toml.to_str().unwrap(), &d, &["--turbidity", "3"]));
    assert!(err.starts_with("error: --turbidity: "), "{err}");
    assert!(err.contains("uniform sky has no turbidity"), "{err}");
    // With --envmap the map is the sky: the flag is refused, not silently dropped.
    let map = d.join("map.exr");
    assert!(brume(&["sky", "--width", "8", "-o", map.to_str().unwrap()]).status.success());
    let err =
        failed(&tiny_render(&scene, &d, &["--envmap", map.to_str().unwrap(), "--albedo", "0.5"]));
    assert!(err.starts_with("error: --albedo: the --envmap sky has no ground albedo"), "{err}");
}

#[test]
fn background_under_an_analytic_sky_warns() {
    let d = scratch("background");
    let out = tiny_render(&repo("scenes/platforms.toml"), &d, &["--background", "0.5"]);
    let err = stderr(&out);
    assert!(out.status.success(), "still renders: {err}");
    assert!(err.contains("warning: --background `0.5` has no visible effect"), "warns: {err}");
    assert!(err.contains("hosek-wilkie sky"), "says why: {err}");
    assert!(err.contains("--sky none") || err.contains("--sky uniform"), "says what to do: {err}");
    // Without a sky the background shows: no warning.
    let out = tiny_render(&repo("scenes/streetlamp.toml"), &d, &["--background", "0.5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "no warning: {}", stderr(&out));
    // A uniform sky's colour is replaced by the background: no warning either.
    let out = tiny_render(
        &repo("scenes/platforms.toml"),
        &d,
        &["--sky", "uniform:1,1,1", "--background", "0.5"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("--background"), "no warning: {}", stderr(&out));
}

#[test]
fn toml_errors_list_every_unknown_key_with_suggestions() {
    let d = scratch("typos");
    let toml = d.join("typos.toml");
    std::fs::write(
        &toml,
        "[render]\nsppp = 4\nwidth = 32\n\n[sky]\nmodel = \"hosek\"\nturbidty = 3\n\n\
         [[light]]\nkind = \"point\"\ncolr = [1, 1, 1]\nposition = [0, 1, 0]\n",
    )
    .unwrap();
    let err = failed(&tiny_render(toml.to_str().unwrap(), &d, &[]));
    assert!(err.contains(&toml.display().to_string()), "names the file: {err}");
    assert!(err.contains("3 unknown keys"), "all three: {err}");
    for (typo, line, fix) in
        [("sppp", 2, "spp"), ("turbidty", 7, "turbidity"), ("colr", 11, "color")]
    {
        let want = format!("`{typo}` at line {line}, column 1 (did you mean `{fix}`?)");
        assert!(err.contains(&want), "lists {want}: {err}");
    }
    // In file order.
    let (a, b) = (err.find("sppp"), err.find("colr"));
    assert!(a < b, "file order: {err}");
    // One typo alone: one key, with its suggestion.
    std::fs::write(&toml, "[render]\nwidht = 32\n").unwrap();
    let err = failed(&tiny_render(toml.to_str().unwrap(), &d, &[]));
    assert!(
        err.contains("unknown key `widht` at line 2, column 1 (did you mean `width`?)"),
        "{err}"
    );
}

#[test]
fn missing_texture_names_the_resolved_path() {
    let d = scratch("texture");
    let toml = d.join("tex.toml");
    std::fs::write(
        &toml,
        "[[object]]\nkind = \"sphere\"\nradius = 1\n[object.material]\ntexture = \"maps/nope.png\"\n",
    )
    .unwrap();
    let err = failed(&tiny_render(toml.to_str().unwrap(), &d, &[]));
    let resolved = d.join("maps/nope.png");
    assert!(err.contains("\"maps/nope.png\""), "the path as written: {err}");
    assert!(err.contains(&resolved.display().to_string()), "the resolved path: {err}");
    // A glTF's image: resolved against the glTF's folder.
    let gltf = repo("tests/fixtures/bad/missing_texture.gltf");
    let err = failed(&tiny_render(&gltf, &d, &[]));
    let resolved = Path::new(&repo("tests/fixtures/bad")).join("missing_texture.png");
    assert!(err.contains(&resolved.display().to_string()), "the resolved path: {err}");
}

#[test]
fn info_speaks_in_units_and_words() {
    let d = scratch("info");
    let toml = d.join("fog.toml");
    std::fs::write(
        &toml,
        "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 0, 0]\n\n[[medium]]\nname = \"haze\"\n\
         sigma_s = 0.02\nsigma_a = 0.0\ng = 0.0\n",
    )
    .unwrap();
    let out = brume(&["info", toml.to_str().unwrap()]);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        text.contains("haze: homogeneous medium, everywhere: σs 0.02 /m, σa 0 /m, HG g 0.0"),
        "medium in words: {text}"
    );
    for debug in ["Explicit {", "Constant(", "HenyeyGreenstein {", "Some(", "Visibility {"] {
        assert!(!text.contains(debug), "no Debug output `{debug}`: {text}");
    }
    // A glTF camera with an aspect ratio: the number, rounded, not `Some(1.7777)`.
    let cam = d.join("cam.gltf");
    std::fs::write(
        &cam,
        r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
            "nodes": [{"camera": 0, "name": "cam"}],
            "cameras": [{"type": "perspective",
                         "perspective": {"yfov": 0.6, "aspectRatio": 1.7777, "znear": 0.1}}]}"#,
    )
    .unwrap();
    let out = brume(&["info", cam.to_str().unwrap()]);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(text.contains("vertical field of view 34.38°, aspect 1.78"), "camera: {text}");
    assert!(!text.contains("Some("), "no Debug: {text}");
    let glb = repo("tests/fixtures/good/medium_box.gltf");
    let out = brume(&["info", &glb]);
    let text = stdout(&out);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        text.contains("note: node \"fog_box\" became a participating medium"),
        "a note: {text}"
    );
    assert!(!text.contains("warning: node \"fog_box\" became"), "not a warning: {text}");
    assert!(!text.contains("Some("), "no Debug: {text}");
}
