//! Participating media, tested like physics: transmittance estimators against closed
//! forms, white furnaces, an absorbing slab, the seed paper's scattering budget, and
//! numerical stability across 14 orders of magnitude of extinction.

mod common;

use brume::app::{DevelopedImage, RenderSettings, Renderer};
use brume::camera::Camera;
use brume::media::{MediaSet, build_media};
use brume::sampling::Pcg32;
use brume::scene::{
    BoundsDesc, CoefficientsDesc, DensityDesc, LoadedScene, Material, MediumDesc, PhaseDesc,
    SpectrumDesc,
};
use brume::spectral::SampledWavelengths;
use brume::testing::render::TestRender;
use common::scenes::*;
use glam::{Mat4, Vec3};

fn medium(
    sigma_s: f32,
    sigma_a: f32,
    density: DensityDesc,
    bounds: BoundsDesc,
    phase: PhaseDesc,
) -> MediumDesc {
    MediumDesc {
        name: "test".into(),
        coefficients: CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(sigma_s),
            sigma_a: SpectrumDesc::Constant(sigma_a),
        },
        density,
        bounds,
        phase,
    }
}

fn cube(half: f32) -> BoundsDesc {
    BoundsDesc::Box { transform: Mat4::from_scale(Vec3::splat(2.0 * half)) }
}

fn set(descs: &[MediumDesc]) -> MediaSet {
    build_media(descs, std::path::Path::new(".")).expect("media build")
}

/// Mean and standard error of `n` transmittance estimates at wavelength index `k`.
fn tr_stats(set: &MediaSet, o: Vec3, d: Vec3, t_end: f32, n: u32, k: usize) -> (f64, f64) {
    let lambda = SampledWavelengths::sample_visible(0.3);
    let pm = set.for_path(&lambda);
    let mut rng = Pcg32::new(42, 7);
    let v: Vec<f64> = (0..n)
        .map(|_| {
            let t = pm.transmittance(o, d, t_end, &mut rng);
            // The transmittance estimate of the light-sampling strategy: T_ray / avg(r_l)
            // (r_l carries the ratio-tracking pdf ratios over wavelengths; it is 1 for
            // closed forms and for grey media).
            (t.tr[k] / t.r_l.average()) as f64
        })
        .collect();
    mean_and_se(&v)
}

#[test]
fn homogeneous_transmittance_is_closed_form() {
    let s = set(&[medium(0.3, 0.2, DensityDesc::Constant, cube(5.0), PhaseDesc::Isotropic)]);
    let o = Vec3::new(-10.0, 0.3, 0.1);
    let d = Vec3::X;
    // The ray crosses the box over x ∈ [−5, 5]: 10 m at σ_t = 0.5.
    let (m, se) = tr_stats(&s, o, d, 100.0, 4, 0);
    let want = (-0.5f64 * 10.0).exp();
    assert!(se == 0.0, "closed form must be deterministic");
    // Closed form in f32 against f64: rounding only.
    assert!((m - want).abs() < 1e-5 * want.max(1e-30) + 1e-7, "T = {m}, want {want}");
    // Ending inside the box.
    let (m, _) = tr_stats(&s, o, d, 8.0, 1, 0);
    let want = (-0.5f64 * 3.0).exp();
    // As above: f32 rounding of a closed form.
    assert!((m - want).abs() < 1e-5, "T = {m}, want {want}");
}

#[test]
fn height_fog_transmittance_matches_quadrature_for_near_horizontal_rays() {
    let fog = DensityDesc::Height { base_height_m: 0.0, scale_height_m: 20.0 };
    let s = set(&[medium(0.01, 0.002, fog, BoundsDesc::Infinite, PhaseDesc::Isotropic)]);
    for (o, d, t_end) in [
        (Vec3::new(0.0, 1.7, 0.0), Vec3::new(1.0, 1e-7, 0.0).normalize(), 3000.0f32),
        (Vec3::new(0.0, 1.7, 0.0), Vec3::new(1.0, 0.02, 0.0).normalize(), 5000.0),
        (Vec3::new(0.0, 50.0, 0.0), Vec3::new(0.3, -1.0, 0.0).normalize(), 52.0),
        (Vec3::new(0.0, 1.0, 0.0), Vec3::Y, f32::INFINITY),
    ] {
        // Reference: fine midpoint quadrature of σ_t ρ(h) in f64.
        let n = 400_000;
        let t_q = if t_end.is_finite() { t_end as f64 } else { 2000.0 };
        let dt = t_q / n as f64;
        let mut tau = 0.0f64;
        for i in 0..n {
            let t = (i as f64 + 0.5) * dt;
            let h = o.y as f64 + d.y as f64 * t;
            tau += 0.012 * (-h / 20.0).exp() * dt;
        }
        let want = (-tau).exp();
        let (m, _) = tr_stats(&s, o, d, t_end, 1, 0);
        // The midpoint rule at 4e5 steps is accurate far below 1e-5 relative; 1e-4 allows
        // for the closed form's f32 evaluation over rays thousands of metres long.
        assert!((m - want).abs() <= 1e-4 * want + 1e-9, "o {o} d {d}: T = {m}, quadrature {want}");
    }
}

#[test]
fn ratio_tracking_through_a_constant_grid_matches_closed_form() {
    // A noise grid would not have a closed form; a constant one does. Build it through a
    // raw grid file.
    let dir = std::env::temp_dir().join(format!("brume-media-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("const.brumegrid");
    let grid = brume::media::DensityGrid::from_fn([8, 8, 8], |_| 0.5);
    grid.write_raw_file(&path).expect("write grid");
    let s = set(&[medium(0.6, 0.4, DensityDesc::GridFile(path), cube(2.0), PhaseDesc::Isotropic)]);
    let o = Vec3::new(-5.0, 0.2, -0.3);
    let d = Vec3::new(1.0, 0.05, 0.02).normalize();
    let lambda_k = [0usize, 1, 2, 3];
    for k in lambda_k {
        let (m, se) = tr_stats(&s, o, d, 100.0, 20_000, k);
        // Path length inside the 4 m cube, computed by the slab method here too.
        let inv = Vec3::ONE / d;
        let a = (Vec3::splat(-2.0) - o) * inv;
        let b = (Vec3::splat(2.0) - o) * inv;
        let near = a.min(b).max_element();
        let far = a.max(b).min_element();
        let want = (-(1.0f64 * 0.5) * (far - near) as f64).exp();
        // 3 standard errors (+1e-6 for f32 rounding of the path length): the estimator is
        // unbiased, so a mean further away is a bug.
        assert!((m - want).abs() < 3.0 * se + 1e-6, "λ{k}: ratio tracking {m} ± {se}, want {want}");
        assert!(se > 0.0, "ratio tracking should be stochastic here");
    }
}

fn furnace_scene(sigma_t: f32, g: f32) -> (LoadedScene, Camera) {
    let half = 3.0 / sigma_t;
    let mut scene = LoadedScene::default();
    scene.media.push(medium(
        sigma_t,
        0.0,
        DensityDesc::Constant,
        cube(half),
        PhaseDesc::HenyeyGreenstein { g },
    ));
    let camera = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 0.5);
    (scene, camera)
}

fn render(
    scene: LoadedScene,
    camera: Camera,
    settings: RenderSettings,
    bg: Option<Vec3>,
) -> (DevelopedImage, u64) {
    let out = TestRender { settings, camera: Some(camera), background: bg }.run(scene);
    (out.image, out.stats.bad_samples)
}

/// White furnace: a non-absorbing medium (optical radius 3) around the camera inside a
/// uniform unit environment looks exactly like the environment, for any g and density.
#[test]
fn furnace_albedo_one_medium_returns_one() {
    for sigma_t in [0.01f32, 1.0, 100.0] {
        for g in [-0.9f32, 0.0, 0.9, 0.99] {
            let (scene, camera) = furnace_scene(sigma_t, g);
            let settings = RenderSettings {
                width: 32,
                height: 32,
                spp: 192,
                max_depth: u32::MAX,
                ..Default::default()
            };
            let (img, bad) = render(scene, camera, settings, Some(Vec3::ONE));
            assert_eq!(bad, 0, "σ_t {sigma_t}, g {g}: bad samples");
            let (mean, se) = mean_and_se(&luminances(&img.linear));
            eprintln!("medium furnace σ_t {sigma_t} g {g}: {mean:.5} ± {se:.5}");
            // ±0.5 % as the brief asks; the estimate's noise must be at most a quarter of
            // it so a correct renderer fails with probability < 1e-4 per configuration.
            assert!(
                se < 0.00125,
                "σ_t {sigma_t}, g {g}: standard error {se} too large for the test"
            );
            assert!(
                (mean - 1.0).abs() < 0.005,
                "σ_t {sigma_t}, g {g}: furnace mean {mean} (se {se})"
            );
        }
    }
}

fn emitter_quad(nits: f32) -> (brume::scene::MeshData, Material) {
    // A 4 m square at z = −3 facing +Z (towards the camera at the origin).
    let mut q = ground_quad(2.0, 0);
    for p in &mut q.positions {
        *p = Vec3::new(p.x, p.z, -3.0);
    }
    q.normals = vec![Vec3::Z; 4];
    q.indices = vec![0, 1, 2, 0, 2, 3];
    (q, black_emitter(nits))
}

/// Absorption only: radiance through a slab is L_e · exp(−σ_a d).
#[test]
fn absorbing_slab_attenuates_exponentially() {
    let (q, m) = emitter_quad(1000.0);
    let mut scene = scene(vec![q], vec![m]);
    let sigma_a = 0.7f32;
    // Slab z ∈ [−2.5, −0.5] (2 m thick), wide in x and y.
    scene.media.push(medium(
        0.0,
        sigma_a,
        DensityDesc::Constant,
        BoundsDesc::Box {
            transform: Mat4::from_translation(Vec3::new(0.0, 0.0, -1.5))
                * Mat4::from_scale(Vec3::new(20.0, 20.0, 2.0)),
        },
        PhaseDesc::Isotropic,
    ));
    // A very narrow view: every path crosses the slab at normal incidence to within
    // cos(0.01·√2) = 1 − 1e-4, so the expected value is L_e·exp(−σ_a·2 m) to 1e-4.
    let camera = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 0.02);
    let settings =
        RenderSettings { width: 32, height: 32, spp: 128, max_depth: 4, ..Default::default() };
    let (img, bad) = render(scene, camera, settings, None);
    assert_eq!(bad, 0);
    let (mean, se) = mean_and_se(&luminances(&img.linear));
    let le = 1000.0 * brume::material::NITS_TO_RADIANCE as f64;
    let want = le * (-(sigma_a as f64) * 2.0).exp();
    eprintln!("slab: {mean:.6e} ± {se:.2e}, want {want:.6e}");
    // Delta tracking decides absorption by a coin flip, so the estimate is binomial: its
    // standard error must be small enough to test, then the mean must lie within 3 of them.
    assert!(se / want < 0.01, "relative standard error {} too large", se / want);
    assert!((mean - want).abs() < 3.0 * se + 1e-4 * want, "slab mean {mean} ± {se}, want {want}");
}

fn budget_scene() -> (LoadedScene, Camera) {
    // An emitter seen through a dense scattering slab (optical depth 4).
    let (q, m) = emitter_quad(1000.0);
    let mut scene = scene(vec![q], vec![m]);
    scene.media.push(medium(
        2.0,
        0.0,
        DensityDesc::Constant,
        BoundsDesc::Box {
            transform: Mat4::from_translation(Vec3::new(0.0, 0.0, -1.5))
                * Mat4::from_scale(Vec3::new(20.0, 20.0, 2.0)),
        },
        PhaseDesc::HenyeyGreenstein { g: 0.5 },
    ));
    (scene, Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 0.2))
}

/// The seed paper's budget N: N = 0 is attenuation only (the analytic value), N = 1 adds
/// single scattering, N = ∞ all orders; energy grows with N.
#[test]
fn volume_budget_orders_energy() {
    let run = |n: u32| {
        let (scene, camera) = budget_scene();
        let settings = RenderSettings {
            width: 8,
            height: 8,
            spp: 256,
            max_depth: 256,
            max_volume_events: n,
            ..Default::default()
        };
        let (img, bad) = render(scene, camera, settings, None);
        assert_eq!(bad, 0);
        mean_and_se(&luminances(&img.linear))
    };
    let (n0, se0) = run(0);
    let (n1, se1) = run(1);
    let (ninf, seinf) = run(u32::MAX);
    eprintln!(
        "budget: N=0 {n0:.4e} ± {se0:.1e}, N=1 {n1:.4e} ± {se1:.1e}, N=∞ {ninf:.4e} ± {seinf:.1e}"
    );
    let le = 1000.0 * brume::material::NITS_TO_RADIANCE as f64;
    let hi = le * (-4.0f64).exp();
    let lo = le * (-4.0f64 / (0.1f64 * 2f64.sqrt()).cos()).exp();
    assert!(
        n0 <= hi * 1.01 + 3.0 * se0 && n0 >= lo * 0.99 - 3.0 * se0,
        "N = 0: {n0}, want attenuation in [{lo}, {hi}]"
    );
    assert!(n1 > n0 + 3.0 * (se0 + se1), "N = 1 ({n1}) must add in-scattering to N = 0 ({n0})");
    assert!(
        ninf > n1 + 3.0 * (se1 + seinf),
        "N = ∞ ({ninf}) must exceed single scattering ({n1}) in a dense medium"
    );
}

/// Extinction from 1e-9 to 1e5 m⁻¹, camera inside and outside, grazing entry: no NaN, Inf
/// or negative sample.
#[test]
fn extreme_densities_stay_finite() {
    for sigma in [1e-9f32, 1e-3, 1.0, 1e3, 1e5] {
        for camera_inside in [true, false] {
            let mut s = scene(vec![ground_quad(50.0, 0)], vec![lambert([0.5; 3])]);
            s.media.push(medium(
                sigma * 0.9,
                sigma * 0.1,
                DensityDesc::Constant,
                BoundsDesc::Box {
                    transform: Mat4::from_translation(Vec3::Y * 1.0)
                        * Mat4::from_scale(Vec3::new(20.0, 2.0, 20.0)),
                },
                PhaseDesc::HenyeyGreenstein { g: 0.7 },
            ));
            s.lights.push(brume::scene::Light {
                name: "sun".into(),
                kind: brume::scene::LightKind::Directional { illuminance_lux: 1e5 },
                color: [1.0; 3],
                position: Vec3::ZERO,
                direction: Vec3::new(0.3, -1.0, 0.2).normalize(),
                range_m: None,
            });
            // Grazing: a camera just above the slab's top face looking along it.
            let eye =
                if camera_inside { Vec3::new(0.0, 1.0, 5.0) } else { Vec3::new(0.0, 2.0001, 15.0) };
            let camera = Camera::look_at(eye, eye + Vec3::new(0.0, -1e-4, -1.0), Vec3::Y, 0.6);
            let settings =
                RenderSettings { width: 8, height: 6, spp: 4, max_depth: 64, ..Default::default() };
            let (img, bad) = render(s, camera, settings, Some(Vec3::splat(0.2)));
            assert_eq!(bad, 0, "σ_t {sigma}, inside {camera_inside}: bad samples");
            assert!(img.linear.iter().all(|c| c.is_finite()), "σ_t {sigma}: non-finite pixel");
        }
    }
}

/// A medium bounded by a mesh that is also drawn (KHR_materials_volume glass) cannot be
/// entered while surfaces are opaque: Build skips it and says so, instead of tracking it.
#[test]
fn media_inside_opaque_drawn_meshes_are_skipped() {
    let sphere = std::sync::Arc::new(flat_sphere(1.0, 8, 16, 0));
    let mut s = LoadedScene { materials: vec![lambert([0.5; 3])], ..Default::default() };
    s.meshes.push(brume::scene::MeshInstance {
        mesh: sphere.clone(),
        transform: Mat4::IDENTITY,
        node_name: "glass".into(),
        extras: None,
    });
    s.media.push(medium(
        0.0,
        1.0,
        DensityDesc::Constant,
        BoundsDesc::Mesh { mesh: sphere, transform: Mat4::IDENTITY },
        PhaseDesc::Isotropic,
    ));
    s.media.push(medium(
        0.1,
        0.0,
        DensityDesc::Constant,
        BoundsDesc::Infinite,
        PhaseDesc::Isotropic,
    ));
    let mut r = Renderer::new(RenderSettings { width: 4, height: 4, spp: 1, ..Default::default() });
    r.set_scene(s);
    r.prepare().expect("prepare");
    let effects = r.world().resource::<brume::app::Effects>();
    assert_eq!(effects.media.len(), 1, "only the free medium is tracked: {:?}", effects.media);
    let notes = &r.world().resource::<brume::app::BuildNotes>().0;
    assert!(notes.iter().any(|n| n.contains("skipped")), "the skip is reported: {notes:?}");
}

/// Tracking decisions draw from a stream seeded by each sample's own sequence, so a fogged
/// render is bit-identical whatever the thread count.
#[test]
fn fog_render_is_bit_identical_across_thread_counts() {
    let run = |threads: usize| {
        let mut s = scene(vec![ground_quad(20.0, 0)], vec![lambert([0.5; 3])]);
        s.media.push(medium(
            0.3,
            0.05,
            DensityDesc::Height { base_height_m: 0.0, scale_height_m: 2.0 },
            BoundsDesc::Infinite,
            PhaseDesc::HenyeyGreenstein { g: 0.6 },
        ));
        let camera = Camera::look_at(Vec3::new(0.0, 1.5, 6.0), Vec3::ZERO, Vec3::Y, 0.8);
        let settings = RenderSettings {
            width: 19,
            height: 11,
            spp: 5,
            threads,
            seed: 3,
            ..Default::default()
        };
        render(s, camera, settings, Some(Vec3::splat(0.5))).0.linear
    };
    let (a, b) = (run(1), run(2));
    assert!(a.iter().any(|c| c.max_element() > 0.0));
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x.to_array().map(f32::to_bits), y.to_array().map(f32::to_bits), "pixel {i}");
    }
}
