//! End-to-end physics tests: scenes with known answers, rendered through the whole
//! pipeline (Load → Build → Render → Develop).

mod common;

use brume::app::{DevelopedImage, RenderSettings};
use brume::camera::Camera;
use brume::material::NITS_TO_RADIANCE;
use brume::testing::render::TestRender;
use common::scenes::*;
use glam::Vec3;

fn render(
    scene: brume::scene::LoadedScene,
    settings: RenderSettings,
    camera: Camera,
    bg: Option<Vec3>,
) -> DevelopedImage {
    let out = TestRender { settings, camera: Some(camera), background: bg }.run(scene);
    assert_eq!(out.stats.bad_samples, 0, "the film rejected samples");
    out.image
}

/// White furnace: an albedo-1 Lambertian sphere inside a uniform unit environment must
/// look exactly like the environment (film luminance 1). The sphere is convex, so one
/// bounce suffices, but any energy loss or gain in NEE, BSDF sampling or their MIS
/// weights shows up here.
#[test]
fn furnace_white_lambertian_sphere_returns_one() {
    let scene = scene(vec![flat_sphere(1.0, 24, 48, 0)], vec![lambert([1.0, 1.0, 1.0])]);
    // Narrow view from 4 m: the sphere fills the whole image.
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 0.2);
    let settings =
        RenderSettings { width: 24, height: 24, spp: 96, max_depth: 8, ..Default::default() };
    let img = render(scene, settings, camera, Some(Vec3::ONE));
    let (mean, se) = mean_and_se(&luminances(&img.linear));
    eprintln!("white furnace: mean {mean:.6}, standard error {se:.2e}");
    // The brief's tolerance is ±0.5 %; the estimate's own standard error must be well
    // below that for the test to mean anything.
    assert!(se < 0.0015, "standard error {se} too large to test a 0.5 % tolerance");
    assert!((mean - 1.0).abs() < 0.005, "furnace mean {mean} (se {se}) should be 1 ± 0.5 %");
}

/// A grey furnace scales linearly: albedo 0.5 on a convex object gives 0.5 (one bounce).
#[test]
fn furnace_grey_sphere_returns_its_albedo() {
    let scene = scene(vec![flat_sphere(1.0, 24, 48, 0)], vec![lambert([0.5, 0.5, 0.5])]);
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 0.2);
    let settings =
        RenderSettings { width: 16, height: 16, spp: 96, max_depth: 8, ..Default::default() };
    let img = render(scene, settings, camera, Some(Vec3::ONE));
    let (mean, se) = mean_and_se(&luminances(&img.linear));
    eprintln!("grey furnace: mean {mean:.6}, standard error {se:.2e}");
    // Upsampled grey 0.5 is a flat spectrum within the table's accuracy; 1 % covers it and
    // the noise (se is checked to be several times smaller).
    assert!(se < 0.002, "standard error {se}");
    assert!((mean - 0.5).abs() < 0.01, "grey furnace mean {mean} (se {se}) should be 0.5");
}

/// A Lambertian plane of albedo ρ under a directional light of illuminance E (lux) at
/// incidence θ has luminance ρ E cos θ / π; in film units divide by 683 ∫ȳ.
#[test]
fn lambertian_plane_under_directional_light_matches_e_rho_over_pi() {
    let rho = 0.5f32;
    let e_lux = 50_000.0f32;
    let elevation = 40f32.to_radians();
    let mut scene = scene(vec![ground_quad(50.0, 0)], vec![lambert([rho; 3])]);
    let to_light = Vec3::new(elevation.cos(), elevation.sin(), 0.0);
    scene.lights.push(sun(e_lux, [1.0; 3], -to_light));
    let camera = Camera::look_at(Vec3::new(0.0, 3.0, 3.0), Vec3::ZERO, Vec3::Y, 0.3);
    let settings =
        RenderSettings { width: 16, height: 16, spp: 32, max_depth: 2, ..Default::default() };
    let img = render(scene, settings, camera, None);
    let expected = (rho * e_lux * elevation.sin() / std::f32::consts::PI * NITS_TO_RADIANCE) as f64;
    let (mean, se) = mean_and_se(&luminances(&img.linear));
    eprintln!("plane: mean {mean:.6e}, expected {expected:.6e}, standard error {se:.2e}");
    // Only the wavelength sampling is random here (the light sample is deterministic), so
    // the noise is tiny; 0.5 % covers the RGB→spectrum round trip of grey 0.5.
    assert!(se / expected < 0.001, "relative standard error {}", se / expected);
    assert!(
        ((mean - expected) / expected).abs() < 0.005,
        "plane luminance {mean} vs E ρ cosθ / π = {expected}"
    );
}

/// Depth 1 sees only emitters: a lit plane with no emitter renders black.
#[test]
fn max_depth_one_shows_only_emitters() {
    let mut scene = scene(vec![ground_quad(50.0, 0)], vec![lambert([0.8; 3])]);
    scene.lights.push(sun(1e5, [1.0; 3], -Vec3::Y));
    let camera = Camera::look_at(Vec3::new(0.0, 3.0, 3.0), Vec3::ZERO, Vec3::Y, 0.3);
    let settings =
        RenderSettings { width: 8, height: 8, spp: 4, max_depth: 1, ..Default::default() };
    let img = render(scene, settings, camera, None);
    assert!(img.linear.iter().all(|c| *c == Vec3::ZERO), "depth 1 must not light the plane");
}

/// A white Lambertian plane under the Hošek–Wilkie sky and sun: its radiance is
/// (1/π)·(E_sky + E_sun), with both irradiances integrated independently of the renderer
/// (fine quadrature of the analytic model, and the sun's normal irradiance × cos θ_s).
#[test]
fn white_plane_under_sky_and_sun_matches_hemispherical_integral() {
    use brume::scene::{SkyDesc, SkyModelDesc, SunDesc, SunPosition};
    use brume::sky::{SkyModelKind, SkyParams};
    use brume::spectral::{SampledWavelengths, luminance, spectrum_to_xyz, xyz_to_linear_srgb};
    let elevation = 35.0f32;
    let mut scene = scene(vec![ground_quad(1e4, 0)], vec![lambert([1.0; 3])]);
    scene.sky = Some(SkyDesc {
        model: SkyModelDesc::HosekWilkie,
        turbidity: Some(3.0),
        ground_albedo: Some(0.3),
    });
    scene.sun = Some(SunDesc {
        position: SunPosition::Angles { elevation_deg: elevation, azimuth_deg: 40.0 },
        angular_diameter_deg: None,
        enabled: true,
    });
    let camera =
        Camera::look_at(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 0.0, -0.01), Vec3::Z, 0.3);
    let settings =
        RenderSettings { width: 16, height: 16, spp: 256, max_depth: 2, ..Default::default() };
    let img = render(scene, settings, camera, None);
    let (mean, se) = mean_and_se(&luminances(&img.linear));

    // Independent reference from the analytic model.
    let params = SkyParams {
        model: SkyModelKind::HosekWilkie,
        turbidity: 3.0,
        ground_albedo: 0.3,
        sun_elevation_deg: elevation,
        sun_azimuth_deg: 40.0,
        ..SkyParams::default()
    };
    let (model, sun) = params.build();
    let lum = |f: &dyn Fn(&SampledWavelengths) -> brume::spectral::SampledSpectrum| {
        let n = 64;
        (0..n)
            .map(|k| {
                let l = SampledWavelengths::sample_visible((k as f32 + 0.5) / n as f32);
                luminance(xyz_to_linear_srgb(spectrum_to_xyz(f(&l), &l))) as f64
            })
            .sum::<f64>()
            / n as f64
    };
    let (nt, np) = (90usize, 180usize);
    let mut e_sky = 0.0f64;
    for i in 0..nt {
        let theta = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
        let dw = (std::f64::consts::FRAC_PI_2 / nt as f64)
            * (std::f64::consts::TAU / np as f64)
            * theta.sin();
        for j in 0..np {
            let phi = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
            let w = Vec3::new(
                (theta.sin() * phi.cos()) as f32,
                theta.cos() as f32,
                (theta.sin() * phi.sin()) as f32,
            );
            e_sky += lum(&|l| model.radiance(w, l)) * theta.cos() * dw;
        }
    }
    let e_sun = lum(&|l| sun.irradiance_normal(l)) * (elevation as f64).to_radians().sin();
    let want = (e_sky + e_sun) / std::f64::consts::PI;
    eprintln!(
        "plane under sky: {mean:.6} ± {se:.2e}; reference {want:.6} (sky {e_sky:.4}, sun {e_sun:.4})"
    );
    // 1 % as the brief asks: it covers the sky table's reconstruction error (0.2 % rms at
    // 256×128) and the noise, which must itself be small.
    assert!(se / want < 0.002, "relative standard error {}", se / want);
    assert!(((mean - want) / want).abs() < 0.01, "plane {mean} vs (E_sky + E_sun)/π = {want}");
}
