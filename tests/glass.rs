//! Dielectrics (KHR_materials_transmission + KHR_materials_ior, with KHR_materials_volume
//! interiors), tested like physics: χ² of rough-dielectric sampling, white furnaces with a
//! smooth and a rough glass sphere, and an absorbing glass slab at normal incidence against
//! its closed form (Fresnel reflection, internal reflections and Beer–Lambert absorption).

mod common;

use std::sync::Arc;

use brume::app::{DevelopedImage, RenderSettings};
use brume::bsdf::{Bsdf, DielectricBsdf, MetalRoughBsdf, TransmissiveBsdf, fresnel_dielectric};
use brume::camera::Camera;
use brume::scene::{
    BoundsDesc, CoefficientsDesc, DensityDesc, LoadedScene, Material, MediumDesc, MeshInstance,
    PhaseDesc, SpectrumDesc, VolumeDesc, primitives::box_mesh,
};
use brume::spectral::SampledSpectrum;
use brume::testing::render::TestRender;
use common::chi2::*;
use common::scenes::*;
use glam::{Mat4, Vec3};

/// How far one energy-compensated interaction with rough glass may be from 1, in
/// importance units: the albedo table's stratified estimates and trilinear lookup
/// (`brume::bsdf::dielectric_albedo`: ~5e-3, ~1e-2 near total internal reflection) plus the
/// quasi-Monte-Carlo noise of 1e5 samples (2e-3). Without the compensation one interaction
/// from inside at θ = 1.45 rad kept 0.872.
const ROUGH_ENERGY_TOL: f64 = 0.02;

/// How far the rough glass sphere's furnace may be from 1: paths meet 2–3 interfaces,
/// nearly all away from grazing where the table is within ~5e-3 (measured: 0.994;
/// 0.960 without compensation).
const ROUGH_SPHERE_TOL: f64 = 0.015;

/// The same at roughness 0.7 (α = 0.49): more interactions at grazing angles, where the
/// table bends fastest and albedo scaling redistributes the lost light least like the
/// real multiple scattering (measured: 0.982 ± 0.002).
const VERY_ROUGH_SPHERE_TOL: f64 = 0.03;

fn dir(theta: f32, phi: f32) -> Vec3 {
    Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
}

#[test]
fn rough_dielectric_sampling_chi2() {
    let tint = SampledSpectrum::splat(0.8);
    let cases: [(&str, Bsdf, Vec3); 5] = [
        (
            "glass_outside",
            Bsdf::Dielectric(DielectricBsdf::new(1.5, 0.3, tint, false)),
            dir(0.6, 0.3),
        ),
        (
            "glass_inside",
            Bsdf::Dielectric(DielectricBsdf::new(1.5, 0.15, tint, false)),
            -dir(0.5, 1.0),
        ),
        (
            "glass_grazing",
            Bsdf::Dielectric(DielectricBsdf::new(1.33, 0.5, tint, false)),
            dir(1.4, 2.0),
        ),
        ("thin_wall", Bsdf::Dielectric(DielectricBsdf::new(1.5, 0.25, tint, true)), dir(0.9, 0.0)),
        (
            "half_transmissive",
            Bsdf::Transmissive(TransmissiveBsdf {
                surface: MetalRoughBsdf::new(SampledSpectrum::splat(0.6), 0.0, 0.5),
                dielectric: DielectricBsdf::new(1.5, 0.25, tint, false),
                weight: 0.5,
            }),
            dir(0.7, 0.4),
        ),
    ];
    for (name, b, wo) in cases {
        chi2_sphere(name, 400_000, |u, ul| b.sample(wo, ul, u).map(|s| s.wi), |wi| b.pdf(wo, wi))
            .assert_ok();
    }
}

fn glass(roughness: f32, thick: bool) -> Material {
    Material {
        name: "glass".into(),
        base_color: [1.0; 4],
        metallic: 0.0,
        roughness,
        transmission: 1.0,
        ior: 1.5,
        volume: thick.then_some(VolumeDesc {
            thickness_m: 1.0,
            attenuation_distance_m: f32::INFINITY,
            attenuation_color: [1.0; 3],
        }),
        ..Material::default()
    }
}

fn render(scene: LoadedScene, camera: Camera, spp: u32, size: u32) -> (DevelopedImage, u64) {
    let settings =
        RenderSettings { width: size, height: size, spp, max_depth: 128, ..Default::default() };
    let out = TestRender::new(settings).camera(camera).background(Vec3::ONE).run(scene);
    (out.image, out.stats.bad_samples)
}

/// A glass sphere in a uniform unit environment is invisible: every path that enters
/// leaves again (refraction's 1/η² radiance scaling in and η² out cancel, total internal
/// reflection keeps energy inside until it escapes).
#[test]
fn glass_sphere_white_furnace() {
    // (roughness, tolerance): the smooth sphere conserves energy exactly, so ±0.5 % is
    // noise only (se < 0.1 %). Rough GGX loses the energy of microfacet inter-reflections
    // (Heitz et al. 2016); the albedo-scaling compensation returns it up to the table's
    // error (ROUGH_SPHERE_TOL).
    let rough_lo = 1.0 - ROUGH_SPHERE_TOL;
    // (roughness, lower bound, largest standard error that keeps the bound meaningful).
    for (roughness, lo, max_se) in
        [(0.0f32, 0.995, 1e-3), (0.3, rough_lo, 5e-3), (0.7, 1.0 - VERY_ROUGH_SPHERE_TOL, 5e-3)]
    {
        let sphere = flat_sphere(1.0, 48, 96, 0);
        let mut s = scene(vec![sphere], vec![glass(roughness, true)]);
        s.materials[0].double_sided = true;
        let camera = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 0.45);
        let (img, bad) = render(s, camera, 96, 40);
        assert_eq!(bad, 0);
        let (mean, se) = mean_and_se(&luminances(&img.linear));
        eprintln!("glass furnace roughness {roughness}: {mean:.5} ± {se:.5}");
        assert!(se < max_se, "roughness {roughness}: se {se} too large for the test");
        assert!(
            mean > lo - 3.0 * se && mean < 1.005 + 3.0 * se,
            "roughness {roughness}: {mean} ± {se}"
        );
    }
}

/// An absorbing glass slab (σ_a inside, KHR_materials_volume) seen at normal incidence
/// against a unit background: L = R + (1 − R)²·T / (1 − R²T²) with R the normal-incidence
/// Fresnel reflectance and T = exp(−σ_a·d) (reflection off the front face, plus the
/// geometric series of internal reflections).
#[test]
fn absorbing_glass_slab_matches_closed_form() {
    let d = 1.0f32;
    let sigma_a = 0.7f32;
    let slab = Arc::new(box_mesh(Vec3::new(4.0, 4.0, d)));
    let mut s = LoadedScene { materials: vec![glass(0.0, true)], ..Default::default() };
    s.meshes.push(MeshInstance {
        mesh: slab.clone(),
        transform: Mat4::IDENTITY,
        node_name: "slab".into(),
        extras: None,
    });
    s.media.push(MediumDesc {
        name: "glass interior".into(),
        coefficients: CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.0),
            sigma_a: SpectrumDesc::Constant(sigma_a),
        },
        density: DensityDesc::Constant,
        bounds: BoundsDesc::Mesh { mesh: slab, transform: Mat4::IDENTITY },
        phase: PhaseDesc::Isotropic,
    });
    // A 0.002 rad field of view: every ray is within 0.06° of the normal.
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 0.002);
    let (img, bad) = render(s, camera, 256, 8);
    assert_eq!(bad, 0);
    let (mean, se) = mean_and_se(&luminances(&img.linear));
    let r = fresnel_dielectric(1.0, 1.5) as f64;
    let t = (-(sigma_a * d) as f64).exp();
    let want = r + (1.0 - r).powi(2) * t / (1.0 - r * r * t * t);
    eprintln!("absorbing slab: {mean:.5} ± {se:.5}, want {want:.5}");
    // 4 standard errors, plus 0.1 % for the f32 film accumulation.
    assert!((mean - want).abs() < 4.0 * se + 1e-3 * want, "slab {mean} ± {se}, want {want}");
    // And the interior medium is tracked, not skipped.
    assert!(want < 0.6 && mean < 0.6, "absorption missing: {mean}");
}

/// Energy kept by one interaction with rough glass (reflection + transmission, importance
/// units: transmitted weights × η'² undo the radiance scaling): 1 up to the compensation
/// table's error, at every angle, from outside and inside.
#[test]
fn rough_glass_keeps_energy() {
    let b = DielectricBsdf::new(1.5, 0.09, SampledSpectrum::ONE, false);
    let mut record = Vec::new();
    for theta in [0.1f32, 0.6, 1.1, 1.45] {
        for wo in [dir(theta, 0.0), -dir(theta, 0.0)] {
            let n = 100_000;
            let mut sum = 0.0f64;
            for i in 0..n {
                let mut sm = brume::sampling::Sampler::new(7, 7, i, 1);
                let (ul, u) = (sm.next_1d(), sm.next_2d());
                let Some(bs) = b.sample(wo, ul, u) else { continue };
                let mut w = (bs.f[0] * bs.wi.z.abs() / bs.pdf) as f64;
                if bs.wi.z * wo.z < 0.0 {
                    let eta_i = if wo.z > 0.0 { 1.5f64 } else { 1.0 / 1.5 };
                    w *= eta_i * eta_i;
                }
                sum += w;
            }
            let e = sum / n as f64;
            eprintln!("rough glass α 0.09 θ {theta} wo.z {:.2}: energy {e:.4}", wo.z);
            assert!((e - 1.0).abs() <= ROUGH_ENERGY_TOL, "θ {theta}, wo.z {}: energy {e}", wo.z);
            record.push(e);
        }
    }
    let worst = record.iter().map(|e| (e - 1.0).abs()).fold(0.0f64, f64::max);
    eprintln!("rough glass α 0.09: largest deviation from 1: {worst:.4}");
}
