//! Hard cases (scenes/hard/*.toml): extreme media, geometry, sky and image shapes. Every
//! render must have no NaN, Inf or negative pixel, no rejected sample and no panic; where
//! a closed form exists, the image matches it. Images are tiny and spp low, so the whole
//! file runs in a few seconds.

use std::path::Path;

use brume::app::{BuildNotes, CameraOverride, FilmBuffer, RenderSettings, RenderStats, Renderer};
use brume::camera::Camera;
use brume::material::NITS_TO_RADIANCE;
use brume::scene::{LoadedScene, SkyDesc, SkyModelDesc, SunDesc, SunPosition};
use glam::{Mat4, Vec3};

struct Case {
    scene: LoadedScene,
    settings: RenderSettings,
    camera: Option<Camera>,
}

fn case(name: &str) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hard").join(name);
    let (file, scene) = brume::scene::load_scene_file(&path)
        .unwrap_or_else(|e| panic!("{name} does not load: {e}"));
    let r = &file.render;
    let d = RenderSettings::default();
    let settings = RenderSettings {
        width: r.width.unwrap_or(d.width),
        height: r.height.unwrap_or(d.height),
        spp: r.spp.unwrap_or(4),
        max_depth: r.max_depth.unwrap_or(d.max_depth),
        max_volume_events: r.max_volume_events.unwrap_or(d.max_volume_events),
        seed: r.seed.unwrap_or(1),
        threads: 2,
        ..d
    };
    let camera = file.camera.as_ref().map(|c| {
        Camera::look_at(
            Vec3::from(c.position),
            Vec3::from(c.look_at),
            c.up.map(Vec3::from).unwrap_or(Vec3::Y),
            c.yfov_deg.unwrap_or(40.0).to_radians(),
        )
    });
    Case { scene, settings, camera }
}

struct Rendered {
    linear: Vec<Vec3>,
    stats: RenderStats,
    notes: Vec<String>,
}

fn render(c: &Case) -> Rendered {
    let mut r = Renderer::new(c.settings.clone());
    if let Some(cam) = &c.camera {
        r.world_mut().insert_resource(CameraOverride(cam.clone()));
    }
    r.set_scene(c.scene.clone());
    let stats = r.run().expect("renders");
    let linear = r.world().resource::<FilmBuffer>().0.to_linear_srgb();
    let notes = r.world().resource::<BuildNotes>().0.clone();
    Rendered { linear, stats, notes }
}

/// Render and check the invariants every hard case shares.
fn clean(name: &str, c: &Case) -> Rendered {
    let out = render(c);
    assert_eq!(out.stats.bad_samples, 0, "{name}: rejected samples");
    let (w, h) = (c.settings.width as usize, c.settings.height as usize);
    assert_eq!(out.linear.len(), w * h, "{name}: pixel count");
    for (i, p) in out.linear.iter().enumerate() {
        assert!(p.is_finite(), "{name}: pixel {i} = {p}");
        // The EXR's RGB can be slightly negative for saturated colours (out of the Rec. 709
        // gamut); luminance (Y of the film's XYZ) cannot.
        assert!(lum(*p) >= 0.0, "{name}: pixel {i} has negative luminance: {p}");
    }
    out
}

fn lum(c: Vec3) -> f64 {
    brume::spectral::luminance(c) as f64
}

fn mean_and_se(img: &[Vec3]) -> (f64, f64) {
    let ys: Vec<f64> = img.iter().map(|&c| lum(c)).collect();
    brume::accuracy::mean_and_se(&ys)
}

/// Lambertian surfaces: no specular lobe (KHR_materials_specular factor 0), for the closed
/// forms below.
fn lambertian(c: &mut Case) {
    for m in &mut c.scene.materials {
        m.specular_factor = 0.0;
    }
}

#[test]
fn dense_absorbing_fog_is_black_beyond() {
    let out = clean("dense fog", &case("dense_fog.toml"));
    // Optical depth ≥ 5000: exp(−5000) is 0 in f32; no light reaches the camera.
    assert!(out.linear.iter().all(|p| *p == Vec3::ZERO), "σ_a = 1e4 fog must be black");
}

#[test]
fn dense_scattering_fog_is_stable() {
    let out = clean("dense scattering fog", &case("dense_scattering_fog.toml"));
    assert!(mean_and_se(&out.linear).0 > 0.0, "the fog's top reflects the sun");
}

#[test]
fn near_vacuum_equals_the_closed_form_and_the_medium_free_render() {
    let mut c = case("near_vacuum.toml");
    lambertian(&mut c);
    let out = clean("near vacuum", &c);
    let (rho, e_lux, el) = (0.5f64, 50_000.0f64, 40f64.to_radians());
    let expected = rho * e_lux * el.sin() / std::f64::consts::PI * NITS_TO_RADIANCE as f64;
    let (mean, _) = mean_and_se(&out.linear);
    eprintln!("near vacuum: {mean} vs {expected}");
    // 0.5 % as in render_physics: the RGB → spectrum round trip of grey 0.5; the medium's
    // own effect (1e-9 m⁻¹ over < 1 km: < 1e-6) is far below it.
    assert!(((mean - expected) / expected).abs() < 0.005, "near vacuum {mean} vs {expected}");
    c.scene.media.clear();
    let (vacuum, _) = mean_and_se(&clean("vacuum", &c).linear);
    assert!(((mean - vacuum) / vacuum).abs() < 0.005, "near vacuum {mean} vs vacuum {vacuum}");
}

#[test]
fn camera_inside_an_absorbing_medium_sees_beer_lambert() {
    let mut c = case("camera_in_medium.toml");
    // Pure absorption is estimated by terminating paths at absorption events (a 0/1
    // estimator with p = e⁻¹), so it needs more samples than the other cases.
    c.settings.spp = 256;
    let (with, se) = mean_and_se(&clean("camera in medium", &c).linear);
    c.scene.media.clear();
    let (without, _) = mean_and_se(&clean("camera in vacuum", &c).linear);
    // The box's front face is 5.0 m away; over the 4° view the path length varies by
    // < 0.1 %, so the radiance is L_e·exp(−0.2·5).
    let want = without * (-1.0f64).exp();
    eprintln!("camera in medium: {with} (se {se}) vs {want}");
    let tol = 4.0 * se + 0.005 * want;
    assert!((with - want).abs() < tol, "inside the medium {with} vs L_e e⁻¹ = {want} (se {se})");
}

#[test]
fn grazing_rays_far_from_the_origin_are_stable() {
    let out = clean("far grazing", &case("far_grazing.toml"));
    assert!(mean_and_se(&out.linear).0 > 0.0, "sky and ground are lit");
}

#[test]
fn a_tenth_of_a_millimetre_scene_renders_like_its_scaled_copy() {
    let tiny = case("tiny_scene.toml");
    let a = clean("1e-4 m scene", &tiny);
    let mut big = case("tiny_scene.toml");
    let s = Mat4::from_scale(Vec3::splat(1e4));
    for m in &mut big.scene.meshes {
        m.transform = s * m.transform;
    }
    // The scene file's boxes are analytic shapes: they scale the same way.
    for sh in &mut big.scene.shapes {
        sh.transform = s * sh.transform;
    }
    let cam = big.camera.as_mut().unwrap();
    cam.transform = Mat4::from_translation(cam.position() * 1e4)
        * Mat4::from_translation(-cam.position())
        * cam.transform;
    let b = clean("scaled ×1e4", &big);
    let (ma, se) = mean_and_se(&a.linear);
    let (mb, _) = mean_and_se(&b.linear);
    eprintln!("tiny {ma} (se {se}) vs scaled {mb}");
    assert!(ma > 0.0, "the tiny scene is lit");
    // Same seed, same geometry up to scale: only f32 rounding of the ray offsets differs.
    // 1 % covers rare shadow-ray decisions that flip between the two.
    assert!(((ma - mb) / mb).abs() < 0.01, "tiny {ma} vs scaled {mb} (se {se})");
}

#[test]
fn degenerate_triangles_are_harmless() {
    let out = clean("degenerate triangles", &case("degenerate.toml"));
    assert!(mean_and_se(&out.linear).0 > 0.0, "the ordinary triangle is lit");
}

#[test]
fn henyey_greenstein_near_delta_is_stable() {
    let out = clean("HG g = ±0.9999", &case("hg_extreme.toml"));
    assert!(mean_and_se(&out.linear).0 > 0.0, "sky and fog are lit");
}

#[test]
fn sun_on_and_below_the_horizon() {
    let mut c = case("sun_horizon.toml");
    let (at0, _) = mean_and_se(&clean("sun at 0°", &c).linear);
    c.scene.sun = Some(SunDesc {
        position: SunPosition::Angles { elevation_deg: -5.0, azimuth_deg: -90.0 },
        angular_diameter_deg: None,
        enabled: true,
    });
    let (below, _) = mean_and_se(&clean("sun at −5°", &c).linear);
    assert!(at0 > 0.0, "the sky at sunset is not black");
    // Below the horizon the sky dims towards night (at −18°), and the sun is gone.
    eprintln!("sun 0°: {at0}, −5°: {below}");
    assert!(below < at0, "sun at −5°: {below} should be darker than at 0°: {at0}");
}

#[test]
fn turbidity_at_and_beyond_its_limits() {
    let mut c = case("turbidity_limits.toml");
    for (model, t, clamped) in [
        (SkyModelDesc::HosekWilkie, 1.0, false),
        (SkyModelDesc::HosekWilkie, 10.0, false),
        (SkyModelDesc::Preetham, 1.7, false),
        (SkyModelDesc::Preetham, 10.0, false),
        (SkyModelDesc::HosekWilkie, 0.5, true),
        (SkyModelDesc::HosekWilkie, 30.0, true),
        (SkyModelDesc::Preetham, 1.0, true),
    ] {
        let ground_albedo = (model == SkyModelDesc::HosekWilkie).then_some(1.0);
        c.scene.sky = Some(SkyDesc { model: model.clone(), turbidity: Some(t), ground_albedo });
        let name = format!("{model:?} turbidity {t}");
        let out = clean(&name, &c);
        assert!(mean_and_se(&out.linear).0 > 0.0, "{name}: black");
        let noted = out.notes.iter().any(|n| n.contains("clamped"));
        assert_eq!(noted, clamped, "{name}: clamping note {:?}", out.notes);
    }
}

#[test]
fn albedo_zero_is_black_except_emission() {
    let mut c = case("albedo_zero.toml");
    lambertian(&mut c);
    let full = clean("albedo 0", &c);
    c.settings.max_depth = 1;
    let emitters_only = clean("albedo 0, emitters only", &c);
    // Every bounce off an albedo-0 Lambertian surface carries exactly 0, so the full render
    // is the emitters-only render (same camera rays and wavelengths, same seed).
    assert_eq!(full.linear, emitters_only.linear, "albedo 0 reflected light");
    assert!(full.linear.contains(&Vec3::ZERO), "the plane is black");
    assert!(full.linear.iter().any(|p| lum(*p) > 0.0), "the emitter shows");
}

#[test]
fn albedo_one_under_a_uniform_sky_reflects_it_all() {
    let mut c = case("albedo_one.toml");
    lambertian(&mut c);
    let (mean, se) = mean_and_se(&clean("albedo 1", &c).linear);
    eprintln!("albedo 1: {mean} (se {se})");
    // A white Lambertian plane under a uniform sky of radiance 1 has radiance ρ·π·1/π = 1
    // (the plane sees only sky; the RGB → spectrum fit of white is 1 within 0.1 %).
    assert!((mean - 1.0).abs() < 4.0 * se + 0.005, "albedo-1 plane {mean} (se {se}), want 1");
}

#[test]
fn a_megawatt_point_light_matches_the_inverse_square_law() {
    let mut c = case("bright_emitter.toml");
    lambertian(&mut c);
    let out = clean("1e6 W emitter", &c);
    let (rho, intensity, h) = (0.5f64, 5.435e7f64, 2.0f64);
    let expected = rho * intensity / (std::f64::consts::PI * h * h) * NITS_TO_RADIANCE as f64;
    let (mean, _) = mean_and_se(&out.linear);
    eprintln!("1e6 W: {mean} vs {expected}");
    // Grey 0.5's spectral round trip (0.5 %) and cos³ over the 1° half-angle (< 0.05 %).
    assert!(
        ((mean - expected) / expected).abs() < 0.006,
        "point light {mean} vs ρI/(πh²) = {expected}"
    );
}

#[test]
fn one_pixel_and_an_8192_pixel_strip() {
    let mut c = case("strip.toml");
    let strip = clean("8192×1", &c);
    assert!(mean_and_se(&strip.linear).0 > 0.0, "strip is black");
    (c.settings.width, c.settings.height, c.settings.spp) = (1, 1, 8);
    let one = clean("1×1", &c);
    assert!(lum(one.linear[0]) > 0.0, "1×1 image is black");
}
