//! `--ground shadow-catcher` (`[ground] mode = "shadow-catcher"`): camera rays see what is
//! behind the ground times the shadow ratio of its direct lighting (`integrator/catcher.rs`).
//!
//! The scenes: a uniform background of radiance `B` (an environment light too) and a sun
//! straight overhead whose irradiance on the ground equals the background's, `E = πB`; the
//! catcher at y = 0. A camera below a floating opaque disc (radius R = 0.5 m, height
//! h = 0.5 m, centred above the origin) looks at the ground point under the disc's centre.

use brume::app::{GroundMode, RenderSettings};
use brume::camera::Camera;
use brume::material::NITS_TO_RADIANCE;
use brume::scene::{Light, LoadedScene, Material, MeshData};
use brume::testing::moments::{luminances, mean_and_se};
use brume::testing::render::TestRender;
use brume::testing::scenes::{self, lambert, scene};
use glam::Vec3;
use std::process::Command;

const W: u32 = 32;
const H: u32 = 32;
/// Background luminance (film units).
const B: f32 = 1.0;

/// The sun: straight down, white, illuminance chosen so its irradiance on the ground in
/// film units equals the uniform background's `πB` (lux × NITS_TO_RADIANCE = film units).
fn sun() -> Light {
    scenes::sun(std::f32::consts::PI * B / NITS_TO_RADIANCE, [1.0; 3], -Vec3::Y)
}

/// An opaque, double-sided disc (a 256-gon, whose area is the circle's to 1e-4) of radius
/// `r` at height `h`, normal −Y.
fn disc(r: f32, h: f32, material: u32) -> MeshData {
    scenes::disc_fan(r, h, material)
}

fn occluder_material() -> Material {
    Material { double_sided: true, ..lambert([0.5; 3]) }
}

/// A scene with the sun and, if `occluder`, the disc.
fn scene_with(occluder: bool) -> LoadedScene {
    let mut s = if occluder {
        scene(vec![disc(0.5, 0.5, 0)], vec![occluder_material()])
    } else {
        scene(vec![], vec![occluder_material()])
    };
    s.lights.push(sun());
    s
}

/// Below the disc's rim (its line of sight to the origin passes 0.25 m under the disc),
/// looking at the origin with a narrow field of view: the centre pixels see a patch of
/// ground a few cm across around the origin.
fn camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.45, 0.9), Vec3::ZERO, Vec3::Y, 10f32.to_radians())
}

fn render(occluder: bool, mode: GroundMode, spp: u32) -> Vec<Vec3> {
    let mut settings = RenderSettings { width: W, height: H, spp, seed: 5, ..Default::default() };
    settings.ground.mode = mode;
    settings.ground.height_m = Some(0.0);
    let r = TestRender::new(settings).camera(camera()).background(Vec3::splat(B));
    r.run(scene_with(occluder)).film_linear
}

/// No object casts a shadow: every catcher pixel is exactly the background (the ratio is
/// exactly 1 where no light sample is occluded), the same as without any ground.
#[test]
fn without_occluders_the_catcher_shows_the_background_exactly() {
    let catcher = render(false, GroundMode::ShadowCatcher, 8);
    let none = render(false, GroundMode::Off, 8);
    let lit = render(false, GroundMode::On, 8);
    assert_eq!(catcher, none, "the catcher with nothing to catch must be invisible");
    // And the ground is there to be caught: with `on` it is a lit grey ground, not B.
    let centre = (H / 2 * W + W / 2) as usize;
    assert!((lit[centre] - none[centre]).abs().max_element() > 0.05, "{:?}", lit[centre]);
}

/// Under the disc's centre the sun is blocked and so is the cone of sky within 45° of the
/// zenith (tan θ = R/h = 1), which carries sin²θ = 1/2 of the sky's cosine-weighted
/// irradiance: the ratio is (πB/2) / (πB + E) = 1/4 with E = πB, and the pixel B/4.
#[test]
fn the_umbra_of_a_disc_has_the_closed_form_fraction() {
    let img = render(true, GroundMode::ShadowCatcher, 256);
    for (i, c) in img.iter().enumerate() {
        assert!(c.is_finite() && c.min_element() >= 0.0, "pixel {i}: {c:?}");
    }
    // The 8×8 centre pixels: ground within ±3 cm of the origin, where the blocked share of
    // the sky differs from the axis value by < (0.03/0.5)² ≈ 0.4 %.
    let patch: Vec<Vec3> = (H / 2 - 4..H / 2 + 4)
        .flat_map(|y| (W / 2 - 4..W / 2 + 4).map(move |x| (y * W + x) as usize))
        .map(|i| img[i])
        .collect();
    let (mean, se) = mean_and_se(&luminances(&patch));
    let want = 0.25 * B as f64;
    // Noise: 4 standard errors of the patch mean (pixels are independent). Bias: the ratio
    // of sums over CATCHER_LIGHT_SAMPLES = 16 light samples is biased in a partial shadow:
    // measured −0.2 % here (0.2494 ± 0.0005), −1.2 % in a model of this scene
    // (`catcher.rs`); 2 % allows for it, while K = 4's −9 % (0.228) or any visibility bug
    // fails.
    let tol = 4.0 * se + 0.02 * want;
    eprintln!("umbra {mean:.4} ± {se:.4}, closed form {want:.4}");
    assert!(
        (mean - want).abs() < tol,
        "umbra luminance {mean:.4} ± {se:.4}, closed form {want:.4} (tolerance {tol:.4})"
    );
}

/// Every ray but the camera's sees the catcher as the diffuse ground it is: the disc's
/// underside, lit only by what the ground bounces up (and by the background from below
/// without a ground), is bit-identical with the catcher and with `--ground on` (the paths
/// that start on the disc never meet the catcher first), and differs without a ground.
#[test]
fn other_rays_see_the_catcher_as_the_ground() {
    let underside = |mode: GroundMode| {
        let mut settings =
            RenderSettings { width: W, height: H, spp: 16, seed: 5, ..Default::default() };
        settings.ground.mode = mode;
        settings.ground.height_m = Some(0.0);
        // The centre ray passes under the rim (y 0.37 at z = 0.5) and meets the underside
        // at z = −0.3; the centre 4×4 pixels all see the underside.
        let cam =
            Camera::look_at(Vec3::new(0.0, 0.2, 1.5), Vec3::new(0.0, 0.45, 0.0), Vec3::Y, 0.2);
        let img = TestRender::new(settings)
            .camera(cam)
            .background(Vec3::splat(B))
            .run(scene_with(true))
            .film_linear;
        (H / 2 - 2..H / 2 + 2)
            .flat_map(|y| (W / 2 - 2..W / 2 + 2).map(move |x| (y * W + x) as usize))
            .map(|i| img[i])
            .collect::<Vec<Vec3>>()
    };
    let (on, catcher, off) = (
        underside(GroundMode::On),
        underside(GroundMode::ShadowCatcher),
        underside(GroundMode::Off),
    );
    assert_eq!(catcher, on, "the disc's underside must see the catcher as the ground");
    let (y_on, y_off) = (luminances(&on), luminances(&off));
    let (m_on, m_off) = (mean_and_se(&y_on).0, mean_and_se(&y_off).0);
    // Without a ground the underside (albedo 0.5) sees the background B from below: 0.5·B.
    // With it, it sees the 0.3-albedo ground, about half of it (the 45° cone under the
    // disc) in the disc's shadow at B/4 · 0.3 and the rest lit at up to 2B · 0.3: about a
    // third of that. 0.9 only asks for "clearly darker", far from both.
    assert!(m_on < 0.9 * m_off, "underside with a ground {m_on} vs without {m_off}");
}

/// `brume render --ground shadow-catcher` and `[ground] mode = "shadow-catcher"` are
/// accepted, reported in the notes and in `brume info`'s effects.
#[test]
fn cli_accepts_the_shadow_catcher() {
    let d = std::env::temp_dir().join(format!("brume-catcher-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    let repo = |rel: &str| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    let tri = repo("tests/fixtures/good/triangle.gltf");
    let exe = env!("CARGO_BIN_EXE_brume");
    let o = Command::new(exe)
        .arg("render")
        .arg(&tri)
        .args(["--width", "24", "--height", "16", "--spp", "4", "--ground", "shadow-catcher"])
        .arg("-o")
        .arg(d.join("a.png"))
        .output()
        .expect("brume runs");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("added a ground: an infinite shadow-catcher plane"), "{e}");
    let toml = d.join("catcher.toml");
    let tri_s = tri.to_string_lossy().replace('\\', "/");
    std::fs::write(
        &toml,
        format!("[[asset]]\npath = \"{tri_s}\"\n\n[ground]\nmode = \"shadow-catcher\"\n"),
    )
    .expect("write");
    let o = Command::new(exe).arg("info").arg(&toml).output().expect("brume runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("ground (shadow-catcher"), "info names the mode: {out}");
    assert!(
        out.lines().any(|l| l.starts_with("effects:") && l.contains("shadow-catcher plane")),
        "the effects list names the catcher: {out}"
    );
}
