//! Chi-square goodness-of-fit, normalisation and sample/pdf consistency tests for the
//! `sampling` warps and distributions and the `bsdf` samplers, using the shared harness in
//! `tests/common/chi2.rs`.

mod common;

use brume::bsdf::{MetalRoughBsdf, TrowbridgeReitz};
use brume::sampling::*;
use brume::spectral::SampledSpectrum;
use common::chi2::*;
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

fn dir(theta: f32, phi: f32) -> Vec3 {
    Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
}

// Normalisation tolerances: the GL3 quadrature on 101 × 201 cells × 4² sub-cells is exact to
// ~1e-6 for smooth pdfs; discontinuous ones (hemisphere edge at θ = π/2, a cone rim) lose up to
// one sub-cell's share on the edge row, ≈ 1e-3.

#[test]
fn cosine_hemisphere_chi2() {
    chi2_sphere(
        "cosine_hemisphere",
        400_000,
        |u, _| Some(sample_cosine_hemisphere(u)),
        |w| cosine_hemisphere_pdf(w.z),
    )
    .assert_ok();
    check_normalised_sphere("cosine_hemisphere", |w| cosine_hemisphere_pdf(w.z), 1.0, 1e-3);
}

#[test]
fn uniform_sphere_and_hemisphere_chi2() {
    chi2_sphere(
        "uniform_sphere",
        400_000,
        |u, _| Some(sample_uniform_sphere(u)),
        |_| uniform_sphere_pdf(),
    )
    .assert_ok();
    let hemi = |w: Vec3| {
        if w.z >= 0.0 { uniform_hemisphere_pdf() } else { 0.0 }
    };
    chi2_sphere("uniform_hemisphere", 400_000, |u, _| Some(sample_uniform_hemisphere(u)), hemi)
        .assert_ok();
    check_normalised_sphere("uniform_sphere", |_| uniform_sphere_pdf(), 1.0, 1e-6);
    check_normalised_sphere("uniform_hemisphere", hemi, 1.0, 1e-3);
}

#[test]
fn uniform_cone_chi2_wide_and_narrow() {
    // (name, θmax): a wide 72.5° cone and the sun's 0.2665° angular radius.
    let cones = [("cone_wide", 0.3f32.acos()), ("cone_sun", 0.2665f32.to_radians())];
    for (name, theta_max) in cones {
        let omc = one_minus_cos(theta_max);
        let inside = move |w: Vec3| SphereDomain::angles(w).0 <= theta_max as f64;
        let pdf = move |w: &Vec3| {
            if inside(*w) { uniform_cone_pdf_omc(omc) } else { 0.0 }
        };
        let cfg = Chi2Config { n_tests: cones.len(), ..Chi2Config::default() };
        // Bin only the cap θ ≤ 1.001 θmax so the sun's 4.7 mrad cone spans all 51 θ-rows;
        // samples beyond the cap fail the test (they would be outside the cone).
        let domain = SphereDomain::cap(51, theta_max as f64 * 1.001);
        run_chi2(name, &cfg, &domain, |u, _| Some(sample_uniform_cone_omc(u, omc)), pdf)
            .assert_ok();
        let integral: f64 = domain.integrate_cells(&|w: &Vec3| pdf(w) as f64, 8).iter().sum();
        // The rim lies inside the last θ-row (1.001 θmax cap): GL3 with 8 sub-cells leaves
        // < 1e-4 of that row's mass unresolved.
        assert!((integral - 1.0).abs() < 1e-3, "{name}: ∫pdf = {integral}");
    }
    // The cos-parameterised entry point agrees with the omc one (1 − 0.3 = 0.7).
    let w = sample_uniform_cone(Vec2::new(0.3, 0.6), 0.3);
    let w2 = sample_uniform_cone_omc(Vec2::new(0.3, 0.6), 0.7);
    assert!((w - w2).length() < 1e-6, "cone(cos=0.3) {w:?} ≠ cone_omc(0.7) {w2:?}");
}

#[test]
fn ggx_visible_normals_chi2() {
    let alphas = [(0.05f32, 0.05f32), (0.3, 0.3), (0.8, 0.8), (0.1, 0.5), (0.6, 0.15)];
    let wos = [
        Vec3::Z,
        dir(0.8, 0.4),
        dir(1.5, 2.0),  // grazing: cos θ = 0.07
        -dir(0.6, 1.0), // below the surface: handled by symmetry
    ];
    let cfg = Chi2Config { n_tests: alphas.len() * wos.len(), ..Chi2Config::default() };
    for &(ax, ay) in &alphas {
        let tr = TrowbridgeReitz::new(ax, ay);
        for (k, &wo) in wos.iter().enumerate() {
            let name = format!("ggx_vndf_ax{ax}_ay{ay}_wo{k}");
            run_chi2(
                &name,
                &cfg,
                &SphereDomain::new(51),
                |u, _| Some(tr.sample_wm(wo, u)),
                |wm| tr.pdf(wo, *wm),
            )
            .assert_ok();
            // The visible-normal density is a proper density over wm for every wo.
            check_normalised_sphere(&name, |wm| tr.pdf(wo, wm), 1.0, 2e-3);
        }
    }
}

#[test]
fn ggx_d_projected_area_normalised() {
    // ∫ D(wm) cosθm dωm = 1 (Walter 2007 eq. 4), isotropic and anisotropic.
    for (ax, ay) in [(0.05f32, 0.05f32), (0.3, 0.3), (1.0, 1.0), (0.1, 0.6)] {
        let tr = TrowbridgeReitz::new(ax, ay);
        check_normalised_sphere(
            &format!("ggx_d_ax{ax}_ay{ay}"),
            |wm| tr.d(wm) * wm.z.max(0.0),
            1.0,
            2e-3,
        );
    }
}

fn metal_rough_cases() -> Vec<(&'static str, MetalRoughBsdf, Vec3)> {
    let coloured = SampledSpectrum([0.9, 0.2, 0.5, 0.05]);
    vec![
        ("dielectric_r05", MetalRoughBsdf::new(coloured, 0.0, 0.5), dir(0.5, 0.3)),
        ("dielectric_r025_grazing", MetalRoughBsdf::new(coloured, 0.0, 0.25), dir(1.45, 1.0)),
        ("metal_r04", MetalRoughBsdf::new(coloured, 1.0, 0.4), dir(0.9, 2.0)),
        ("metal_r09_normal", MetalRoughBsdf::new(SampledSpectrum::ONE, 1.0, 0.9), Vec3::Z),
        ("half_metal_r03", MetalRoughBsdf::new(coloured, 0.5, 0.3), dir(1.2, 4.0)),
        (
            "spec_coloured_ior",
            MetalRoughBsdf {
                specular: 0.6,
                specular_color: SampledSpectrum([1.0, 0.3, 2.0, 0.8]),
                ior: 1.8,
                ..MetalRoughBsdf::new(coloured, 0.2, 0.6)
            },
            dir(0.3, 5.0),
        ),
        (
            "black_dielectric_r07",
            MetalRoughBsdf::new(SampledSpectrum::ZERO, 0.0, 0.7),
            dir(0.7, 0.0),
        ),
    ]
}

#[test]
fn metal_rough_sample_chi2() {
    let cases = metal_rough_cases();
    let cfg = Chi2Config { n_tests: cases.len(), ..Chi2Config::default() };
    for (name, b, wo) in &cases {
        let name = format!("metal_rough_{name}");
        // The pdf is one scalar for all wavelengths: test it directly.
        let r = run_chi2(
            &name,
            &cfg,
            &SphereDomain::new(51),
            |u, ul| b.sample(*wo, ul, u).map(|s| s.wi),
            |wi| b.pdf(*wo, *wi),
        );
        r.assert_ok();
        // Defective density: samples reflected below the horizon are rejected, so
        // ∫pdf = 1 − P(rejected). Binomial std error of the rejection rate ≤ 0.0008 at
        // 400k samples; 4σ plus 1e-3 quadrature.
        let reject = r.rejected as f64 / cfg.n_samples as f64;
        assert!(
            (r.pdf_integral - (1.0 - reject)).abs() < 4.2e-3,
            "{name}: ∫pdf = {} but rejection rate {reject}",
            r.pdf_integral
        );
    }
}

#[test]
fn metal_rough_sample_pdf_eval_consistency() {
    for (name, b, wo) in metal_rough_cases() {
        check_sample_pdf_consistency(
            name,
            20_000,
            7,
            |u, ul| b.sample(wo, ul, u).map(|s| (s.wi, s.pdf)),
            |wi| b.pdf(wo, *wi),
            0.0,
        );
        // And f equals eval, and the pdf equals pdf(), exactly: at the case's wo and, every
        // other sample, at a random wo over the upper hemisphere.
        let mut rng = Pcg32::new(5, 6);
        for k in 0..5_000 {
            let wo = if k % 2 == 0 {
                wo
            } else {
                dir(rng.next_f32() * std::f32::consts::FRAC_PI_2, rng.next_f32() * TAU)
            };
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            if let Some(s) = b.sample(wo, rng.next_f32(), u) {
                assert_eq!(
                    s.f,
                    b.eval(wo, s.wi),
                    "{name} sample {k}: f ≠ eval({wo:?}, {:?})",
                    s.wi
                );
                assert_eq!(s.pdf, b.pdf(wo, s.wi), "{name} sample {k}: pdf at {wo:?}");
                assert!(s.pdf > 0.0 && s.wi.z > 0.0, "{name} sample {k}: bad sample {s:?}");
            }
        }
    }
}

#[test]
fn distribution1d_discrete_chi2() {
    let weights = [3.0f32, 0.0, 1.0, 0.5, 7.0, 0.0, 0.25, 2.0, f32::NAN, 1.0, 4.0];
    let d = Distribution1D::new(&weights);
    let cfg = Chi2Config { n_tests: 2, ..Chi2Config::default() };
    chi2_discrete(
        "distribution1d_discrete",
        &cfg,
        weights.len(),
        |u, _| Some(d.sample_discrete(u.x).0),
        |i| d.pmf(i),
    )
    .assert_ok();
    // Continuous sampling: 11 cells × 5 chi² bins each (55, odd), so every pdf jump falls on
    // a bin edge and GL3 integrates the piecewise-constant pdf exactly.
    chi2_interval(
        "distribution1d_continuous",
        &cfg,
        (0.0, 1.0),
        55,
        |u, _| Some(d.sample_continuous(u.x).0),
        |x| d.pdf(x),
    )
    .assert_ok();
    // Remapped u from sample_discrete is itself uniform (it is reused as a fresh number).
    chi2_interval(
        "distribution1d_remapped_u",
        &Chi2Config::default(),
        (0.0, 1.0),
        51,
        |u, _| Some(d.sample_discrete(u.x).2),
        |x| if (0.0..1.0).contains(&x) { 1.0 } else { 0.0 },
    )
    .assert_ok();
}

#[test]
fn distribution2d_chi2() {
    // 7 × 5 grid with a zero row segment and a strong peak; chi² bins 35 × 25 align with it.
    let (w, h) = (7usize, 5usize);
    let weights: Vec<f32> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            if y == 1 && x < 4 {
                0.0
            } else {
                1.0 + ((x * 3 + y * 5) % 7) as f32 + if (x, y) == (5, 3) { 20.0 } else { 0.0 }
            }
        })
        .collect();
    let d = Distribution2D::new(&weights, w, h);
    let domain = PlaneDomain { min: (0.0, 0.0), max: (1.0, 1.0), nx: 35, ny: 25 };
    chi2_plane(
        "distribution2d",
        &Chi2Config::default(),
        &domain,
        |u, _| Some(d.sample(u).0),
        |p| d.pdf(p),
    )
    .assert_ok();
    let integral: f64 = domain.integrate_cells(&|p: &Vec2| d.pdf(*p) as f64, 2).iter().sum();
    // Piecewise-constant pdf on aligned cells: exact up to f32 pdf rounding (~1e-6).
    assert!((integral - 1.0).abs() < 1e-5, "Distribution2D ∫pdf = {integral}");
    check_sample_pdf_consistency(
        "distribution2d",
        20_000,
        3,
        |u, _| Some(d.sample(u)),
        |p| d.pdf(*p),
        1e-6,
    );
}

/// Directions uniform in the polar angle about an axis (steering towards a lamp in fog):
/// density 1/(2π² sin θ), singular but integrable at the axis.
#[test]
fn uniform_angle_about_an_axis_chi2() {
    use brume::sampling::{sample_uniform_angle, uniform_angle_pdf};
    let axis = glam::Vec3::new(0.2, 0.9, -0.3).normalize();
    chi2_sphere(
        "uniform_angle",
        400_000,
        |u, _| Some(sample_uniform_angle(axis, u)),
        |w| uniform_angle_pdf(axis, w),
    )
    .assert_ok();
}
