//! The `brume` binary end to end: renders write their outputs; every bad input gives one
//! clear error line naming the file, a non-zero exit, no panic and no output file.

#[path = "common/cli.rs"]
mod cli;

use std::path::Path;

use cli::*;

#[test]
fn renders_the_default_scene_to_png_and_exr() {
    let d = scratch("default");
    let (png, exr) = (d.join("p.png"), d.join("p.exr"));
    let out = brume(&[
        "render",
        &repo("scenes/platforms.toml"),
        "--width",
        "48",
        "--height",
        "27",
        "--spp",
        "2",
        "-o",
        png.to_str().unwrap(),
        "--exr",
        exr.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "render failed: {stderr}");
    assert!(
        stderr.contains("samples/s") && stderr.contains("rays/s"),
        "stats line missing: {stderr}"
    );
    assert!(stderr.contains("bad samples: 0"), "bad-sample count missing or non-zero: {stderr}");
    let img = image::open(&png).expect("PNG decodes");
    assert_eq!((img.width(), img.height()), (48, 27));
    let (w, h, px) = brume::film::read_exr(&exr).expect("EXR reads");
    assert_eq!((w, h), (48, 27));
    assert!(px.iter().all(|p| p.is_finite() && p.min_element() >= 0.0), "EXR has bad pixels");
    assert!(px.iter().any(|p| p.max_element() > 0.0), "EXR is black");
    // Nothing else was left in the folder (no temporary files).
    let n = std::fs::read_dir(&d).unwrap().count();
    assert_eq!(n, 2, "unexpected files left in {}", d.display());
}

#[test]
fn quiet_render_prints_nothing() {
    let d = scratch("quiet");
    let png = d.join("q.png");
    let out = brume(&[
        "render",
        &repo("tests/fixtures/good/triangle.gltf"),
        "--width",
        "8",
        "--height",
        "8",
        "--spp",
        "1",
        "-q",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        out.stderr.is_empty(),
        "-q must silence stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(png.exists());
}

#[test]
fn info_lists_contents_and_effects() {
    let out = brume(&["info", &repo("scenes/platforms.toml")]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for want in [
        "meshes:",
        "triangles",
        "materials:",
        "textures:",
        "lights: 0",
        "cameras:",
        "media: 1",
        "effects:",
        "unsupported",
    ] {
        assert!(stdout.contains(want), "`brume info` output lacks {want:?}:\n{stdout}");
    }
    // The effects line names the sky and the medium with its estimator.
    assert!(stdout.contains("hosek-wilkie sky"), "sky not listed:\n{stdout}");
    assert!(
        stdout.contains("medium 'ground fog' (exponential height fog"),
        "medium not listed:\n{stdout}"
    );
}

/// One error line on stderr that names `file`, a failing exit code, and no output file.
fn assert_clean_failure(args: &[&str], file: &str, out_png: &Path) {
    let out = brume(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert_eq!(out.status.code(), Some(1), "{args:?}: exit code (a panic gives 101): {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: expected one error line, got:\n{stderr}");
    assert!(lines[0].starts_with("error: "), "{args:?}: {stderr}");
    assert!(lines[0].contains(file), "{args:?}: error does not name {file}: {stderr}");
    assert!(!out_png.exists(), "{args:?} left an output file");
}

#[test]
fn every_bad_fixture_fails_cleanly() {
    let d = scratch("bad");
    let png = d.join("never.png");
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bad");
    let mut n = 0;
    for e in std::fs::read_dir(&bad).expect("fixtures/bad") {
        let path = e.unwrap().path();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !matches!(ext, "gltf" | "glb" | "obj" | "toml") {
            continue; // side files (MTL, ...)
        }
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let p = path.to_string_lossy().into_owned();
        assert_clean_failure(
            &[
                "render",
                &p,
                "--spp",
                "1",
                "--width",
                "4",
                "--height",
                "4",
                "-o",
                png.to_str().unwrap(),
            ],
            &name,
            &png,
        );
        let out = brume(&["info", &p]);
        assert!(
            !out.status.success() && out.status.code() == Some(1),
            "info {name} should fail cleanly"
        );
        n += 1;
    }
    assert!(n >= 20, "expected the full set of bad fixtures, found {n}");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "bad renders left files behind");
}

#[test]
fn missing_scene_and_unknown_format_fail_cleanly() {
    let d = scratch("missing");
    let png = d.join("x.png");
    assert_clean_failure(
        &["render", "/nonexistent/scene.glb", "-o", png.to_str().unwrap()],
        "scene.glb",
        &png,
    );
    let fbx = d.join("model.fbx");
    std::fs::write(&fbx, b"not a model").unwrap();
    assert_clean_failure(
        &["render", fbx.to_str().unwrap(), "-o", png.to_str().unwrap()],
        "model.fbx",
        &png,
    );
}

#[test]
fn unwritable_output_fails_without_leaving_files() {
    let d = scratch("unwritable");
    let target = d.join("no/such/dir/out.png");
    let out = brume(&[
        "render",
        &repo("tests/fixtures/good/triangle.gltf"),
        "--width",
        "4",
        "--height",
        "4",
        "--spp",
        "1",
        "-o",
        target.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("out.png"), "error must name the output: {stderr}");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}

#[test]
fn unwritable_outputs_fail_before_rendering() {
    let d = scratch("unwritable-early");
    let good = d.join("ok.png");
    // 10⁶ spp of 64×64 would take many minutes: the check must come before the render.
    let long = ["--width", "64", "--height", "64", "--spp", "1000000"];
    let triangle = repo("tests/fixtures/good/triangle.gltf");
    let bad_png = d.join("no/such/dir/x.png");
    let bad_exr = d.join("missing/x.exr");
    for (what, args) in [
        ("-o", vec!["-o", bad_png.to_str().unwrap()]),
        ("--exr", vec!["-o", good.to_str().unwrap(), "--exr", bad_exr.to_str().unwrap()]),
    ] {
        let t = std::time::Instant::now();
        let mut all = vec!["render", triangle.as_str()];
        all.extend(long);
        all.extend(args);
        let out = brume(&all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{what}: {stderr}");
        assert!(
            stderr.contains("cannot write") && stderr.contains("does not exist"),
            "{what}: the message says why: {stderr}"
        );
        // Generous for a loaded machine; the render itself would take minutes.
        assert!(t.elapsed().as_secs() < 60, "{what}: failed only after {:?}", t.elapsed());
    }
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing half-written");
}

#[test]
fn render_prints_loader_warnings_and_notes_once_before_rendering() {
    let d = scratch("warnings");
    let png = d.join("w.png");
    let scene = repo("tests/fixtures/good/unsupported_extensions.gltf");
    let args = ["render", &scene, "--width", "8", "--height", "8", "--spp", "1", "-o"];
    let run = |quiet: bool| {
        let mut a = args.to_vec();
        a.push(png.to_str().unwrap());
        if quiet {
            a.push("-q");
        }
        let out = brume(&a);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let loud = run(false);
    let warning = "warning: glTF extension EXT_imaginary_a is not supported";
    let note = "note: no light and no sky in the scene: added the default daylight sky";
    assert_eq!(loud.matches(warning).count(), 1, "the loader warning once:\n{loud}");
    assert_eq!(loud.matches(note).count(), 1, "the build note once:\n{loud}");
    let stats = loud.find("rendered 8x8").unwrap_or(0);
    assert!(
        loud.find(warning).is_some_and(|w| w < stats) && loud.find(note).is_some_and(|n| n < stats),
        "warnings and notes come before the render:\n{loud}"
    );
    let quiet = run(true);
    assert_eq!(quiet.matches(warning).count(), 1, "-q keeps warnings:\n{quiet}");
    assert!(!quiet.contains("note:"), "-q hides notes:\n{quiet}");
}

#[test]
fn bad_flag_values_are_errors() {
    let d = scratch("flags");
    let png = d.join("x.png");
    let scene = repo("tests/fixtures/good/triangle.gltf");
    for (flag, val, msg) in [
        ("--tone-map", "bogus", "tone"),
        ("--spp", "0", "spp"),
        ("--width", "0", "width"),
        ("--max-depth", "0", "depth"),
        ("--light-sampler", "bogus", "--light-sampler"),
    ] {
        let out = brume(&["render", &scene, flag, val, "-o", png.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{flag} {val}: {stderr}");
        assert!(stderr.contains(msg), "{flag} {val}: message should mention {msg}: {stderr}");
        assert!(!png.exists());
    }
}

/// `--fog` without bounds fills a box around the scene and the camera (an infinite fog
/// would block the sun entirely), says so, and the fogged render is lit.
#[test]
fn fog_flag_fills_the_scene_and_is_lit() {
    let d = scratch("fog");
    let (png, exr) = (d.join("f.png"), d.join("f.exr"));
    let out = brume(&[
        "render",
        &repo("tests/fixtures/good/triangle.gltf"),
        "--fog",
        "visibility=5m",
        "--width",
        "16",
        "--height",
        "12",
        "--spp",
        "8",
        "-o",
        png.to_str().unwrap(),
        "--exr",
        exr.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("fills the box"), "the automatic fog box must be reported: {stderr}");
    let (_, _, px) = brume::film::read_exr(&exr).expect("EXR");
    let mean: f32 =
        px.iter().map(|p| brume::spectral::luminance(*p)).sum::<f32>() / px.len() as f32;
    assert!(mean > 0.0, "a fogged scene under the default sun must not be black");
    let bad = brume(&[
        "render",
        &repo("tests/fixtures/good/triangle.gltf"),
        "--fog",
        "g=1.5",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1), "a bad --fog spec is an error");
}

#[test]
fn envmap_and_camera_flags_end_to_end() {
    let d = scratch("envcam");
    let sky = d.join("sky.exr");
    let out = brume(&["sky", "--width", "64", "--no-sun", "-o", sky.to_str().unwrap()]);
    assert!(out.status.success(), "brume sky: {}", String::from_utf8_lossy(&out.stderr));
    // An equirectangular render under the map: 2:1 by default.
    let pano = d.join("pano.exr");
    let out = brume(&[
        "render",
        &repo("tests/fixtures/good/triangle.gltf"),
        "--envmap",
        sky.to_str().unwrap(),
        "--envmap-rotation",
        "-30",
        "--camera",
        "equirect",
        "--width",
        "32",
        "--spp",
        "2",
        "-q",
        "-o",
        pano.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "envmap render: {}", String::from_utf8_lossy(&out.stderr));
    let (w, h, px) = brume::film::read_exr(&pano).expect("read panorama");
    assert_eq!((w, h), (32, 16), "equirect default size");
    assert!(px.iter().any(|c| c.max_element() > 0.0), "the map lights the panorama");
    // Depth of field flags.
    let dof = d.join("dof.png");
    let out = brume(&[
        "render",
        &repo("tests/fixtures/good/triangle.gltf"),
        "--aperture",
        "f/2",
        "--focus-distance",
        "3m",
        "--width",
        "8",
        "--height",
        "8",
        "--spp",
        "2",
        "-o",
        dof.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "dof render: {stderr}");
    assert!(stderr.contains("depth of field"), "a note reports the lens: {stderr}");
    // Bad inputs: one clear line naming the culprit, exit 1, no output file.
    let png = d.join("never.png");
    let tri = repo("tests/fixtures/good/triangle.gltf");
    let bad_map = repo("tests/fixtures/bad/envmap_not_2to1.exr");
    let cases: [(&[&str], &str); 4] = [
        (&["--envmap", &bad_map], "envmap_not_2to1.exr"),
        (&["--envmap", "/nonexistent/map.hdr"], "map.hdr"),
        (&["--aperture", "f/zero"], "--aperture"),
        (&["--camera", "fisheye"], "--camera"),
    ];
    for (extra, name) in cases {
        let mut args = vec!["render", &tri, "--spp", "1", "--width", "4", "--height", "4"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["-o", png.to_str().unwrap()]);
        assert_clean_failure(&args, name, &png);
    }
}

#[test]
fn info_reports_features_and_emissive_units() {
    let blender = repo("tests/fixtures/good/blender_emitter.gltf");
    let out = brume(&["info", &blender]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("features of"), "features line:\n{stdout}");
    assert!(stdout.contains("emitter.gltf: blender (asset.generator"), "auto units:\n{stdout}");
    let out = brume(&["info", &blender, "--emissive-units", "nits"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("emitter.gltf: nits (set by"), "override:\n{stdout}");
    let fid = brume(&["info", &repo("tests/fixtures/good/fidelity.gltf")]);
    let stdout = String::from_utf8_lossy(&fid.stdout);
    for want in [
        "texture transforms ×2",
        "primitives with vertex colours ×3",
        "texture slots on TEXCOORD_1 ×2",
    ] {
        assert!(stdout.contains(want), "lacks {want:?}:\n{stdout}");
    }
    // Bad values are one-line errors with a non-zero exit.
    for args in [
        vec!["render", blender.as_str(), "--emissive-units", "lux", "-q"],
        vec!["render", blender.as_str(), "--background", "1,2", "-q"],
        vec!["render", blender.as_str(), "--background=-1", "-q"],
    ] {
        let out = brume(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?} must fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--emissive-units") || err.contains("--background"), "{err}");
    }
}

/// An asset placed three times by a scene file is loaded once and drawn as three instances
/// of one stored mesh (`brume info` says so); `[render] instancing = "off"` flattens the
/// copies; a bad value is an error naming the key.
#[test]
fn scene_file_assets_placed_twice_are_instances() {
    let d = scratch("instances");
    let asset = repo("tests/fixtures/good/triangle.gltf");
    let placements = (0..3)
        .map(|i| format!("[[asset]]\npath = {asset:?}\ntranslation = [{}, 0, 0]\n", 2 * i))
        .collect::<String>();
    let write = |name: &str, render: &str| {
        let p = d.join(name);
        std::fs::write(&p, format!("{render}{placements}")).expect("write scene");
        p.to_string_lossy().into_owned()
    };
    let on = brume(&["info", &write("on.toml", "")]);
    let text = String::from_utf8_lossy(&on.stdout);
    assert!(on.status.success(), "{}", String::from_utf8_lossy(&on.stderr));
    assert!(
        text.contains("instancing: 3 instances of 1 shared meshes"),
        "info should report the instances:\n{text}"
    );
    assert!(text.contains("meshes: 3 placements of 1 meshes"), "loaded once:\n{text}");
    let off = brume(&["info", &write("off.toml", "[render]\ninstancing = \"off\"\n")]);
    let text = String::from_utf8_lossy(&off.stdout);
    assert!(off.status.success(), "{}", String::from_utf8_lossy(&off.stderr));
    assert!(!text.contains("instancing:"), "flattened:\n{text}");
    assert!(text.contains("BVH: 3 triangles"), "three copies drawn:\n{text}");
    let bad = brume(&["info", &write("bad.toml", "[render]\ninstancing = \"sometimes\"\n")]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && err.contains("render.instancing"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `brume info` names the light sampler; `[render] light_sampler` picks another; a bad
/// value is an error naming the key.
#[test]
fn light_sampler_is_reported_and_chosen_by_the_scene_file() {
    let d = scratch("light_sampler");
    let asset = repo("tests/fixtures/good/triangle.gltf");
    let lights = "[[light]]\nkind = \"point\"\nposition = [0, 2, 0]\nintensity = 10\n\
                  [[light]]\nkind = \"point\"\nposition = [3, 2, 0]\nintensity = 40\n";
    let write = |name: &str, render: &str| {
        let p = d.join(name);
        std::fs::write(&p, format!("{render}[[asset]]\npath = {asset:?}\n{lights}"))
            .expect("write scene");
        p.to_string_lossy().into_owned()
    };
    let default = brume(&["info", &write("default.toml", "")]);
    let text = String::from_utf8_lossy(&default.stdout);
    assert!(default.status.success(), "{}", String::from_utf8_lossy(&default.stderr));
    assert!(text.contains("light selection: light BVH (2 bounded lights"), "{text}");
    let power = brume(&["info", &write("power.toml", "[render]\nlight_sampler = \"power\"\n")]);
    let text = String::from_utf8_lossy(&power.stdout);
    assert!(text.contains("light selection: by power (2 lights)"), "{text}");
    let bad = brume(&["info", &write("bad.toml", "[render]\nlight_sampler = \"best\"\n")]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && err.contains("render.light_sampler"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
