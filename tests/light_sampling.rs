//! Sampling routines of the renderer core, through the shared χ² harness: wavelengths,
//! light selection by power, points on emissive triangles; plus pdf consistency of light
//! samples with the pdfs MIS uses.

mod common;

use std::sync::Arc;

use brume::accel::{Placement, SceneGeometry};
use brume::lights::{LightContext, LightSampler, LightSet};
use brume::material::{EmissiveUnits, MaterialTable, NITS_TO_RADIANCE};
use brume::scene::{Light, LightKind, MeshData};
use brume::spectral::{LAMBDA_MAX, LAMBDA_MIN, SampledWavelengths, visible_wavelength_pdf};
use common::chi2::*;
use common::scenes::black_emitter;
use glam::{Mat4, Vec2, Vec3};

// The hero wavelength's χ² is `spectral::wavelengths`' unit test `visible_sampling_chi_square`.

#[test]
fn every_rotated_wavelength_follows_the_visible_pdf() {
    // Each of the 4 carried wavelengths (hero and rotations) must be distributed by the
    // pdf it reports, or the spectral estimator is biased.
    let cfg = Chi2Config { n_tests: 4, n_samples: 200_000, ..Chi2Config::default() };
    for k in 0..4 {
        chi2_interval(
            &format!("rotated_wavelength_{k}"),
            &cfg,
            (LAMBDA_MIN as f64, LAMBDA_MAX as f64),
            61,
            |u, _| Some(SampledWavelengths::sample_visible(u.x).lambda(k)),
            visible_wavelength_pdf,
        )
        .assert_ok();
        let w = SampledWavelengths::sample_visible(0.37);
        let reported = w.pdf()[k];
        let expected = visible_wavelength_pdf(w.lambda(k));
        assert!(
            // Same formula evaluated twice in f32: only rounding may differ.
            (reported - expected).abs() <= 1e-5 * expected,
            "wavelength {k}: reported pdf {reported} vs pdf(λ) {expected}"
        );
    }
}

fn triangle(v: [Vec3; 3], material: u32) -> Arc<MeshData> {
    Arc::new(MeshData {
        name: "tri".into(),
        normals: vec![],
        uvs: vec![Vec2::ZERO; 3],
        tangents: vec![],
        uvs1: vec![],
        colors: vec![],
        indices: vec![0, 1, 2],
        positions: v.to_vec(),
        material,
    })
}

fn point(intensity: f32, p: Vec3) -> Light {
    Light {
        name: "p".into(),
        kind: LightKind::Point { intensity_cd: intensity },
        color: [1.0; 3],
        position: p,
        direction: -Vec3::Y,
        range_m: None,
    }
}

#[test]
fn light_selection_is_proportional_to_power_chi2() {
    // Three point lights and two emissive triangles of different power.
    let geometry = SceneGeometry::build(&[
        Placement {
            mesh: triangle([Vec3::ZERO, Vec3::X, Vec3::Z], 0),
            transform: Mat4::from_translation(Vec3::Y * 2.0),
        },
        Placement {
            mesh: triangle([Vec3::ZERO, Vec3::X * 2.0, Vec3::Z], 1),
            transform: Mat4::from_translation(Vec3::Y * 3.0),
        },
    ]);
    let materials = MaterialTable::new(
        vec![black_emitter(100.0), black_emitter(300.0)],
        vec![],
        EmissiveUnits::Nits,
    );
    let lights = LightSet::build_with_sampler(
        &[point(10.0, Vec3::Y), point(40.0, Vec3::X), point(5.0, Vec3::Z)],
        &geometry,
        &materials,
        None,
        None,
        LightSampler::Power,
    );
    // The power sampler ignores where the shading point is.
    let ctx = LightContext::medium(Vec3::new(3.0, -2.0, 1.0));
    assert_eq!(lights.len(), 5);
    // Power of an isotropic point light: 4π I; of a one-sided Lambertian emitter: π L A.
    let pi = std::f32::consts::PI;
    let lum = NITS_TO_RADIANCE;
    let expected = [
        4.0 * pi * 10.0 * lum,
        4.0 * pi * 40.0 * lum,
        4.0 * pi * 5.0 * lum,
        pi * 100.0 * 0.5 * lum,
        pi * 300.0 * 1.0 * lum,
    ];
    let total: f32 = expected.iter().sum();
    for (i, e) in expected.iter().enumerate() {
        let pmf = lights.pmf(&ctx, i);
        // The triangle order in the light list follows the BVH order, so compare as sets.
        // f32 power sums: shares agree to rounding (1e-5 absolute on shares ≥ 0.02).
        let any = expected.iter().any(|x| ((x / total) - pmf).abs() < 1e-5);
        assert!(any, "light {i}: pmf {pmf} matches no expected power share ({e})");
    }
    let cfg = Chi2Config::default();
    chi2_discrete(
        "light_selection",
        &cfg,
        lights.len(),
        |u, _| lights.select(&ctx, u.x).map(|(i, _)| i),
        |i| lights.pmf(&ctx, i),
    )
    .assert_ok();
}

#[test]
fn emissive_triangle_sample_pdf_matches_mis_pdf_and_is_uniform_in_area() {
    let v = [Vec3::new(-1.0, 2.0, -1.0), Vec3::new(2.0, 2.5, -0.5), Vec3::new(0.0, 2.2, 1.5)];
    // Wound so the normal faces down, towards the shading point at the origin.
    let geometry = SceneGeometry::build(&[Placement {
        mesh: triangle([v[0], v[1], v[2]], 0),
        transform: Mat4::IDENTITY,
    }]);
    let materials = MaterialTable::new(vec![black_emitter(50.0)], vec![], EmissiveUnits::Nits);
    let lights = LightSet::build(&[], &geometry, &materials, None, None);
    let lambda = SampledWavelengths::sample_visible(0.5);
    let p_ref = Vec3::new(0.1, 0.0, 0.2);
    let mut rng = brume::sampling::Pcg32::new(3, 1);
    for k in 0..2000 {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let Some(ls) = lights.sample(
            &LightContext::medium(p_ref),
            rng.next_f32(),
            u,
            &lambda,
            &geometry,
            &materials,
        ) else {
            panic!("sample {k} failed for a light facing the point");
        };
        // Find the sampled point on the triangle along wi and ask for the MIS pdf there.
        let hit = geometry
            .intersect(&brume::geometry::Ray::new(p_ref, ls.wi))
            .expect("wi must hit the emitter");
        let sg = geometry.surface(&hit);
        let pdf = lights.emitter_pdf(&hit, &geometry, &LightContext::medium(p_ref), &sg);
        assert!(
            // The MIS pdf is recomputed at the re-intersected point, whose f32 position
            // differs from the sampled one by rounding; 1e-3 relative covers that.
            (pdf - ls.pdf).abs() <= 1e-3 * ls.pdf,
            "sample {k}: light-sample pdf {} vs emitter_pdf {pdf}",
            ls.pdf
        );
        assert!(!ls.delta);
    }
    // Uniform in area: express each sampled point as p = v0 + a e1 + b e2 and map (a, b) to
    // (s, t) = (a + b, a / (a + b)). Uniform area density on the triangle becomes the smooth
    // density 2 s on the unit square (no discontinuity for the harness's cell quadrature to
    // smear, as the triangle's diagonal edge would).
    let tri = geometry.triangle_positions(brume::accel::NO_INSTANCE, 0);
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let cfg = Chi2Config { n_samples: 200_000, ..Chi2Config::default() };
    chi2_plane(
        "emissive_triangle_area",
        &cfg,
        &PlaneDomain { min: (0.0, 0.0), max: (1.0, 1.0), nx: 21, ny: 21 },
        |u, ul| {
            let ls = lights.sample(
                &LightContext::medium(p_ref),
                ul,
                u,
                &lambda,
                &geometry,
                &materials,
            )?;
            let hit = geometry.intersect(&brume::geometry::Ray::new(p_ref, ls.wi))?;
            let p = geometry.surface(&hit).p - tri[0];
            // Solve p = a e1 + b e2 in the triangle's plane.
            let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
            let (p1, p2) = (p.dot(e1), p.dot(e2));
            let det = d11 * d22 - d12 * d12;
            let a = (d22 * p1 - d12 * p2) / det;
            let b = (d11 * p2 - d12 * p1) / det;
            let s = a + b;
            Some(Vec2::new(s, if s > 0.0 { a / s } else { 0.0 }))
        },
        |q: Vec2| {
            if (0.0..=1.0).contains(&q.x) && (0.0..=1.0).contains(&q.y) { 2.0 * q.x } else { 0.0 }
        },
    )
    .assert_ok();
}

/// KHR_lights_punctual `range`: the light's irradiance follows I/d² times the extension's
/// smooth window clamp(1 − (d/range)⁴, 0, 1)², and nothing reaches past the range; a light
/// without a range is not windowed.
#[test]
fn punctual_range_is_the_smooth_window() {
    use brume::lights::{LightContext, LightSet};
    use brume::material::{EmissiveUnits, MaterialTable};
    use brume::scene::{Light, LightKind};
    let lamp = |range: Option<f32>| Light {
        name: "lamp".into(),
        kind: LightKind::Point { intensity_cd: 10.0 },
        color: [1.0; 3],
        position: glam::Vec3::ZERO,
        direction: -glam::Vec3::Y,
        range_m: range,
    };
    let m = MaterialTable::new(vec![], vec![], EmissiveUnits::Nits);
    let g = brume::accel::SceneGeometry::default();
    let lambda = brume::spectral::SampledWavelengths::sample_visible(0.3);
    let li_at = |range: Option<f32>, d: f32| {
        let set = LightSet::build(&[lamp(range)], &g, &m, None, None);
        let ctx = LightContext::medium(glam::Vec3::new(d, 0.0, 0.0));
        set.sample(&ctx, 0.5, glam::Vec2::splat(0.5), &lambda, &g, &m).map(|s| s.li[0])
    };
    let free = |d: f32| li_at(None, d).expect("a light without range reaches everywhere");
    for d in [0.5f32, 1.0, 2.0, 3.5] {
        let window = (1.0 - (d / 4.0).powi(4)).clamp(0.0, 1.0).powi(2);
        let got = li_at(Some(4.0), d).expect("inside the range");
        // Same f32 operations up to one rounding: 1e-6 relative.
        assert!((got - free(d) * window).abs() <= 1e-6 * free(d), "d = {d}: {got}");
    }
    assert!(li_at(Some(4.0), 4.0).is_none(), "at the range: nothing");
    assert!(li_at(Some(4.0), 10.0).is_none(), "past the range: nothing");
    assert_eq!(brume::lights::range_window(100.0, f32::INFINITY), 1.0);
}
