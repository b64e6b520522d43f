//! The film's alpha channel and `--transparent` / `[render] transparent` (Cycles' Film ▸
//! Transparent): background α 0, surfaces α 1, the shadow catcher a shadow matte with
//! α = 1 − shadow ratio; RGBA outputs (EXR premultiplied, PNG straight alpha).
//!
//! The catcher scenes are those of `tests/shadow_catcher.rs`: a sun straight overhead, an
//! opaque disc (R = 0.5 m) 0.5 m above the catcher at y = 0, a camera below the disc's rim
//! looking at the ground under its centre.

use brume::app::{GroundMode, RenderSettings};
use brume::camera::Camera;
use brume::material::NITS_TO_RADIANCE;
use brume::scene::{Light, LoadedScene, Material, MeshData};
use brume::testing::moments::mean_and_se;
use brume::testing::render::{Rendered, TestRender};
use brume::testing::scenes::{self, ground_quad, lambert, scene};
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::process::Command;

const W: u32 = 32;
const H: u32 = 32;
/// Background luminance (film units).
const B: f32 = 1.0;

/// The sun straight down, its irradiance on the ground `πB` (as in `shadow_catcher.rs`).
fn sun() -> Light {
    scenes::sun(std::f32::consts::PI * B / NITS_TO_RADIANCE, [1.0; 3], -Vec3::Y)
}

/// An opaque double-sided 256-gon disc of radius `r` at height `h`, normal −Y.
fn disc(r: f32, h: f32) -> MeshData {
    scenes::disc_fan(r, h, 0)
}

fn grey() -> Material {
    Material { double_sided: true, ..lambert([0.5; 3]) }
}

fn disc_scene() -> LoadedScene {
    let mut s = scene(vec![disc(0.5, 0.5)], vec![grey()]);
    s.lights.push(sun());
    s
}

/// A camera at `from` looking at the ground point `at` with a 10° field of view.
fn camera(from: Vec3, at: Vec3) -> Camera {
    Camera::look_at(from, at, Vec3::Y, 10f32.to_radians())
}

/// The camera of `shadow_catcher.rs`: the centre pixels see the ground under the disc.
fn under_disc() -> Camera {
    camera(Vec3::new(0.0, 0.45, 0.9), Vec3::ZERO)
}

fn settings(spp: u32, transparent: Option<bool>) -> RenderSettings {
    RenderSettings { width: W, height: H, spp, seed: 5, transparent, ..Default::default() }
}

fn catcher_settings(spp: u32, transparent: Option<bool>) -> RenderSettings {
    let mut s = settings(spp, transparent);
    s.ground.mode = GroundMode::ShadowCatcher;
    s.ground.height_m = Some(0.0);
    s
}

/// Every pixel's colour and α are finite, non-negative, α ≤ 1.
fn assert_valid(r: &Rendered, what: &str) {
    assert_eq!(r.image.alpha.len(), r.image.linear.len(), "{what}: one α per pixel");
    for (i, (c, a)) in r.image.linear.iter().zip(&r.image.alpha).enumerate() {
        assert!(c.is_finite() && c.min_element() >= 0.0, "{what}: pixel {i} colour {c:?}");
        assert!(a.is_finite() && (0.0..=1.0).contains(a), "{what}: pixel {i} α {a}");
    }
}

/// The 8×8 centre pixels' indices.
fn centre_patch() -> Vec<usize> {
    (H / 2 - 4..H / 2 + 4)
        .flat_map(|y| (W / 2 - 4..W / 2 + 4).map(move |x| (y * W + x) as usize))
        .collect()
}

/// Nothing in front of the background: α is exactly 0 and the colour exactly 0 everywhere
/// (the uniform background is left out), and with `transparent` off the outputs stay RGB
/// (no α) and show the background.
#[test]
fn background_alone_is_fully_transparent() {
    let empty = || scene(vec![], vec![grey()]);
    let r = TestRender::new(settings(4, Some(true))).background(Vec3::splat(B)).run(empty());
    assert_valid(&r, "background");
    assert!(
        r.image.alpha.iter().all(|&a| a == 0.0),
        "α must be exactly 0: {:?}",
        &r.image.alpha[..4]
    );
    assert!(r.image.linear.iter().all(|&c| c == Vec3::ZERO), "background colour must be 0");
    let opaque = TestRender::new(settings(4, None)).background(Vec3::splat(B)).run(empty());
    assert!(opaque.image.alpha.is_empty(), "an opaque film keeps no α (RGB outputs)");
    assert!(opaque.image.linear.iter().all(|c| c.y > 0.5 * B), "opaque film shows the background");
}

/// An opaque surface covers the frame: α is exactly 1 everywhere, and the colour is the
/// opaque film's exactly (premultiplied by 1; the background is never seen).
#[test]
fn an_opaque_surface_covering_the_frame_has_alpha_one() {
    let quad = || {
        let mut s = scene(vec![ground_quad(50.0, 0)], vec![grey()]);
        s.lights.push(sun());
        s
    };
    // Looking straight down from 1 m: the 10° view sees ±9 cm of the 100 m quad.
    let cam = Camera::look_at(Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO, Vec3::Z, 10f32.to_radians());
    let t = TestRender::new(settings(8, Some(true))).camera(cam.clone()).run(quad());
    assert_valid(&t, "quad");
    assert!(
        t.image.alpha.iter().all(|&a| a == 1.0),
        "α must be exactly 1: {:?}",
        &t.image.alpha[..4]
    );
    let o = TestRender::new(settings(8, Some(false))).camera(cam).run(quad());
    assert_eq!(t.film_linear, o.film_linear, "fully covered: transparent colour = opaque colour");
    assert!(t.image.linear.iter().all(|c| c.y > 0.0), "the lit quad is not black");
}

/// Sun only (nothing but the sun lights the scene, so nothing is behind the catcher): the
/// film is transparent automatically; under the disc the sun is blocked, the shadow ratio
/// exactly 0 and α exactly 1 (colour exactly 0, a black matte); on open ground 2 m away the
/// ratio is exactly 1 and α exactly 0.
#[test]
fn the_catcher_is_a_shadow_matte_with_nothing_behind_it() {
    let umbra = TestRender::new(catcher_settings(16, None)).camera(under_disc()).run(disc_scene());
    assert!(
        umbra.notes.iter().any(|n| n.contains("the film is transparent")),
        "the automatic transparency is noted: {:?}",
        umbra.notes
    );
    assert_valid(&umbra, "umbra");
    for i in centre_patch() {
        assert_eq!(umbra.image.alpha[i], 1.0, "umbra pixel {i}: α");
        assert_eq!(umbra.image.linear[i], Vec3::ZERO, "umbra pixel {i}: the matte is black");
    }
    let open = TestRender::new(catcher_settings(16, None))
        .camera(camera(Vec3::new(2.0, 0.45, 0.9), Vec3::new(2.0, 0.0, 0.0)))
        .run(disc_scene());
    assert_valid(&open, "open ground");
    assert!(open.image.alpha.iter().all(|&a| a == 0.0), "unshadowed catcher: α exactly 0");
    assert!(open.image.linear.iter().all(|&c| c == Vec3::ZERO), "unshadowed catcher: colour 0");
}

/// Sun and a uniform background, `transparent` asked for: under the disc's centre the
/// shadow ratio has the closed form 1/4 (`shadow_catcher.rs`: the sun and the sky within
/// 45° of the zenith are blocked), so α = 3/4; the colour is exactly 0 (the background is
/// not behind a matte). The same render with one thread and with two gives bit-identical α.
#[test]
fn a_partial_shadow_matte_has_the_closed_form_alpha() {
    let mut s = catcher_settings(256, Some(true));
    s.threads = 2;
    let r = TestRender::new(s.clone())
        .camera(under_disc())
        .background(Vec3::splat(B))
        .run(disc_scene());
    assert_valid(&r, "partial");
    let patch = centre_patch();
    let alpha: Vec<f64> = patch.iter().map(|&i| r.image.alpha[i] as f64).collect();
    let (mean, se) = mean_and_se(&alpha);
    let want = 0.75;
    // As in shadow_catcher.rs's umbra test: 4 standard errors of the patch mean, plus the
    // ratio estimator's O(1/K) bias with K = 16 light samples (measured −0.2 % on the
    // ratio 1/4 there, −1.2 % in a model); 2 % of the ratio (0.005 in α) allows for it.
    let tol = 4.0 * se + 0.02 * 0.25;
    eprintln!("matte α {mean:.4} ± {se:.4}, closed form {want}");
    assert!((mean - want).abs() < tol, "matte α {mean:.4} ± {se:.4}, want {want} (tol {tol:.4})");
    assert!(patch.iter().all(|&i| r.image.linear[i] == Vec3::ZERO), "the matte is black");
    s.threads = 1;
    let one = TestRender::new(s).camera(under_disc()).background(Vec3::splat(B)).run(disc_scene());
    assert_eq!(one.image.alpha, r.image.alpha, "α must not depend on the thread count");
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("brume-transparent-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// Channel names of an EXR file's first layer.
fn exr_channels(p: &Path) -> Vec<String> {
    let meta = exr::meta::MetaData::read_from_file(p, false).expect("EXR header");
    meta.headers[0].channels.list.iter().map(|c| c.name.to_string()).collect()
}

/// `brume render` of the bare triangle, with `args`, writing `out.exr` and `out.png`.
fn render_cli(d: &Path, args: &[&str]) -> (Vec<String>, image::DynamicImage) {
    let tri = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/good/triangle.gltf");
    let (exr, png) = (d.join("out.exr"), d.join("out.png"));
    let o = Command::new(env!("CARGO_BIN_EXE_brume"))
        .arg("render")
        .arg(&tri)
        .args(["--width", "24", "--height", "16", "--spp", "4", "-q"])
        .args(args)
        .arg("--exr")
        .arg(&exr)
        .arg("-o")
        .arg(&png)
        .output()
        .expect("brume runs");
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    (exr_channels(&exr), image::open(&png).expect("PNG decodes"))
}

/// `--transparent` writes a 4-channel EXR and an RGBA PNG; without it (and with
/// `--transparent=false` under the shadow catcher) 3 channels and RGB; the shadow catcher
/// under the default daylight sky turns it on by itself. The PNG's transparent pixels
/// carry no colour, and its alpha is that of the EXR.
#[test]
fn outputs_are_rgba_exactly_when_transparent() {
    let d = scratch("cli");
    let rgba =
        |c: &[String]| c.iter().map(String::as_str).collect::<Vec<_>>() == ["A", "B", "G", "R"];
    let rgb = |c: &[String]| c.iter().map(String::as_str).collect::<Vec<_>>() == ["B", "G", "R"];
    let (c, png) = render_cli(&d, &[]);
    assert!(rgb(&c), "opaque EXR channels {c:?}");
    assert_eq!(png.color(), image::ColorType::Rgb8, "opaque PNG");
    let (c, png) = render_cli(&d, &["--transparent"]);
    assert!(rgba(&c), "--transparent EXR channels {c:?}");
    assert_eq!(png.color(), image::ColorType::Rgba8, "--transparent PNG");
    let px = png.to_rgba8();
    assert!(px.pixels().any(|p| p[3] == 0), "the sky around the triangle is transparent");
    assert!(px.pixels().any(|p| p[3] == 255), "the triangle is opaque");
    assert!(px.pixels().filter(|p| p[3] == 0).all(|p| p.0 == [0, 0, 0, 0]), "α 0: no colour");
    let (c, png) = render_cli(&d, &["--ground", "shadow-catcher"]);
    assert!(rgba(&c), "shadow catcher under the default sky: EXR channels {c:?}");
    assert_eq!(png.color(), image::ColorType::Rgba8, "shadow catcher PNG");
    let (c, png) = render_cli(&d, &["--ground", "shadow-catcher", "--transparent=false"]);
    assert!(rgb(&c), "--transparent=false EXR channels {c:?}");
    assert_eq!(png.color(), image::ColorType::Rgb8, "--transparent=false PNG");
    let _ = std::fs::remove_dir_all(&d);
}

/// `[render] transparent = true` in a scene file does what the flag does, and `brume info`
/// says the film is transparent.
#[test]
fn the_scene_file_key_and_info() {
    let d = scratch("toml");
    let tri = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/good/triangle.gltf");
    let tri_s = tri.to_string_lossy().replace('\\', "/");
    let toml = d.join("t.toml");
    std::fs::write(
        &toml,
        format!("[[asset]]\npath = \"{tri_s}\"\n\n[render]\ntransparent = true\n"),
    )
    .expect("write");
    let exe = env!("CARGO_BIN_EXE_brume");
    let exr = d.join("t.exr");
    let o = Command::new(exe)
        .arg("render")
        .arg(&toml)
        .args(["--width", "16", "--height", "16", "--spp", "2", "-q", "-o"])
        .arg(&exr)
        .output()
        .expect("brume runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(exr_channels(&exr).len(), 4, "render.transparent: RGBA EXR");
    let o = Command::new(exe).arg("info").arg(&toml).output().expect("brume runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.lines().any(|l| l.starts_with("effects:") && l.contains("transparent film")),
        "effects name the transparent film: {out}"
    );
    assert!(out.contains("film: transparent (--transparent)"), "defaults name the film: {out}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Grey fog (σ_s = 0.5 m⁻¹, no absorption) in a slab 2 m thick, nothing behind it, a
/// transparent film: a camera ray's α is 1 where delta tracking finds a real collision and
/// 0 where it escapes, so its mean is Cycles' volume alpha 1 − T = 1 − e^(−σ·d) = 1 − e^(−1).
#[test]
fn fog_alpha_is_one_minus_the_transmittance() {
    use brume::scene::SpectrumDesc;
    use brume::scene::{BoundsDesc, CoefficientsDesc, DensityDesc, MediumDesc, PhaseDesc};
    let mut s = scene(vec![], vec![grey()]);
    s.lights.push(sun());
    s.media.push(MediumDesc {
        name: "slab".into(),
        coefficients: CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.5),
            sigma_a: SpectrumDesc::Constant(0.0),
        },
        density: DensityDesc::Constant,
        bounds: BoundsDesc::Box { transform: glam::Mat4::from_scale(Vec3::new(200.0, 200.0, 2.0)) },
        phase: PhaseDesc::Isotropic,
    });
    let mut settings = settings(16, Some(true));
    settings.ground.mode = GroundMode::Off;
    // Looking along −Z through the slab z ∈ [−1, 1] with a 2° field of view: the longest
    // path through it is 1/cos(1.4°) = 1.0003 times the thickness (negligible).
    let cam = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 2f32.to_radians());
    let r = TestRender::new(settings).camera(cam).run(s);
    assert_valid(&r, "fog");
    let alpha: Vec<f64> = r.image.alpha.iter().map(|&a| a as f64).collect();
    let (mean, se) = mean_and_se(&alpha);
    let want = 1.0 - (-1.0f64).exp();
    eprintln!("fog α {mean:.4} ± {se:.4}, 1 − T = {want:.4}");
    // Noise only (the estimator is unbiased): 4 standard errors of the mean over pixels.
    assert!((mean - want).abs() < 4.0 * se, "fog α {mean:.4} ± {se:.4}, want {want:.4}");
    assert!(r.image.alpha.iter().any(|&a| a < 1.0), "some rays cross the fog");
}
