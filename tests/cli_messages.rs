//! The `brume` binary's messages and output formats, end to end (issue #13, items 5 and 7):
//! `brume sky` writes what the extension says, flag errors quote what the user typed, TOML
//! errors list every unknown key with a suggestion, and `brume info` speaks in words.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn brume(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brume")).args(args).output().expect("run brume")
}

fn repo(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel).to_string_lossy().into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("brume-msg-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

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
    // Linear radiance, not a [0, 1] display image: the sky is far brighter than 1.
    let max = img.pixels().flat_map(|p| p.0).fold(0.0f32, f32::max);
    assert!(max > 1.0, "HDR holds linear radiance, max {max}");
    // Same pixels as the EXR, within RGBE's 8-bit mantissa.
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
