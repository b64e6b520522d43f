//! Emissive spheres as lights: sampling (χ², pdf consistency with the BSDF-hit MIS pdf),
//! irradiance against closed forms, and NEE vs BSDF-only renders.

mod common;

use brume::accel::SceneGeometry;
use brume::app::{Lights, RenderSettings};
use brume::camera::Camera;
use brume::geometry::{Ray, Shape, Sphere};
use brume::lights::{LightContext, LightSet, sample_sphere, sphere_pdf};
use brume::material::{EmissiveUnits, MaterialTable};
use brume::scene::{LoadedScene, Material, ShapeInstance, ShapeKind};
use brume::spectral::SampledWavelengths;
use brume::testing::render::nee_and_bsdf_only;
use common::chi2::*;
use common::scenes::*;
use glam::{Mat4, Vec2, Vec3};

fn emitter(nits: f32, double_sided: bool) -> Material {
    Material { double_sided, ..lamp(nits) }
}

fn sphere_shape(c: Vec3, r: f32, material: u32) -> ShapeInstance {
    ShapeInstance {
        kind: ShapeKind::Sphere { radius_m: r },
        transform: Mat4::from_translation(c),
        material,
        uv_scale: 1.0,
        name: "lamp".into(),
    }
}

fn the_sphere(g: &SceneGeometry) -> Sphere {
    match g.prim((g.prim_count() - 1) as u32) {
        brume::accel::Prim::Shape(Shape::Sphere(s)) => *s,
        other => panic!("expected the sphere, got {other:?}"),
    }
}

/// Directions from cone sampling (outside) and area sampling (inside) follow the pdf that
/// MIS uses for BSDF-sampled hits, checked by χ² on the sphere of directions.
#[test]
fn sphere_sampling_chi2_outside_and_inside() {
    let g = SceneGeometry::build_scene(&[], &[sphere_shape(Vec3::new(0.3, 0.2, 2.5), 1.0, 0)]);
    let s = the_sphere(&g);
    for (name, p_ref) in [("outside", Vec3::ZERO), ("inside", Vec3::new(0.6, 0.0, 2.3))] {
        let wc = s.frame.origin - p_ref;
        let cos_max = (1.0 - s.radius_m * s.radius_m / wc.length_squared()).max(0.0).sqrt();
        let pdf = |w: Vec3| {
            if name == "outside" {
                // Inside the cone (analytic, so cells cut by the rim integrate correctly).
                if w.dot(wc.normalize()) >= cos_max {
                    sphere_pdf(&s, p_ref, s.frame.origin, -wc.normalize())
                } else {
                    0.0
                }
            } else {
                match g.intersect(&Ray::new(p_ref, w)) {
                    Some(h) => {
                        let sg = g.surface(&h);
                        sphere_pdf(&s, p_ref, sg.p, sg.ng)
                    }
                    None => 0.0,
                }
            }
        };
        // 12² quadrature sub-cells: the cone's rim cuts cells, and thin slivers need
        // sub-cells finer than the default 4² to get a non-zero integral.
        let cfg = Chi2Config { n_samples: 300_000, ires: 12, ..Chi2Config::default() };
        run_chi2(
            &format!("sphere light {name}"),
            &cfg,
            &SphereDomain::new(51),
            |u, _| sample_sphere(&s, p_ref, u).map(|ps| (ps.p - p_ref).normalize()),
            |w| pdf(*w),
        )
        .assert_ok();
    }
}

/// The pdf a light sample reports equals the MIS pdf of the same point found by a ray
/// (what the integrator computes for a BSDF-sampled hit), at distances from 1.01 r to 1e5 r.
#[test]
fn light_sample_pdf_matches_emitter_pdf_of_the_hit() {
    let materials = MaterialTable::new(vec![emitter(1.0, false)], vec![], EmissiveUnits::Nits);
    let lambda = SampledWavelengths::sample_visible(0.5);
    for dist in [1.01f32, 1.5, 10.0, 1e3, 1e5] {
        let c = Vec3::new(0.0, 0.0, dist);
        let g = SceneGeometry::build_scene(&[], &[sphere_shape(c, 1.0, 0)]);
        let lights = LightSet::build(&[], &g, &materials, None, None);
        assert_eq!(lights.emissive_sphere_count(), 1, "the sphere is a light");
        let p = Vec3::ZERO;
        let mut rng = brume::sampling::Pcg32::new(3, 7);
        for k in 0..2000 {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let Some(ls) = lights.sample(&LightContext::medium(p), 0.5, u, &lambda, &g, &materials)
            else {
                continue;
            };
            let Some(h) = g.intersect(&Ray::new(p, ls.wi)) else {
                // Rays at the very rim can round past the silhouette (cone sampling is exact
                // in directions only up to f32 precision); at most a handful.
                continue;
            };
            let sg = g.surface(&h);
            let pdf = lights.emitter_pdf(&h, &g, &LightContext::medium(p), &sg);
            // 1e-3 relative: the same formula evaluated from a slightly different
            // (re-intersected) point.
            assert!(
                ((pdf - ls.pdf) / ls.pdf).abs() < 1e-3,
                "distance {dist}, sample {k}: light pdf {} vs emitter pdf {pdf}",
                ls.pdf
            );
        }
    }
}

/// Monte Carlo irradiance E = mean(Li cos / pdf) from light samples vs the closed forms
/// (PBR 4e §4.8.? / any radiometry text): a sphere of radiance L fully above the horizon
/// gives E = π L sin²θmax cosβ (β: angle between the normal and the centre direction), and
/// any point inside a two-sided emitting sphere sees E = π L.
#[test]
fn sphere_light_irradiance_matches_closed_form() {
    let lambda = SampledWavelengths::sample_visible(0.37);
    let cases: [(f32, f32, bool, &str); 5] = [
        (1.5, 0.0, false, "near, facing"),
        (3.0, 0.6, false, "tilted"),
        (1e4, 0.0, false, "far, tiny cone"),
        (1e4, 1.0, false, "far, tilted"),
        (0.4, 0.3, true, "inside"),
    ];
    for (dist, beta, inside, name) in cases {
        let materials = MaterialTable::new(vec![emitter(2.0, inside)], vec![], EmissiveUnits::Nits);
        let r = 1.0f32;
        let c = Vec3::new(0.0, 0.0, dist);
        let g = SceneGeometry::build_scene(&[], &[sphere_shape(c, r, 0)]);
        let lights = LightSet::build(&[], &g, &materials, None, None);
        let n = Vec3::new(beta.sin(), 0.0, beta.cos());
        let l = materials.emitted_radiance(0, Vec2::ZERO, &lambda).average() as f64;
        let expected = if inside {
            std::f64::consts::PI * l
        } else {
            let sin2 = (r / dist) as f64 * (r / dist) as f64;
            std::f64::consts::PI * l * sin2 * (beta as f64).cos()
        };
        let (mut sum, mut sum2, mut count) = (0.0f64, 0.0f64, 0usize);
        let m = 200usize;
        for i in 0..m {
            for j in 0..m {
                count += 1;
                // Stratified samples on the unit square.
                let u = Vec2::new((i as f32 + 0.5) / m as f32, (j as f32 + 0.5) / m as f32);
                let v = match lights.sample(
                    &LightContext::medium(Vec3::ZERO),
                    0.5,
                    u,
                    &lambda,
                    &g,
                    &materials,
                ) {
                    Some(ls) => {
                        let cos = ls.wi.dot(n).max(0.0) as f64;
                        ls.li.average() as f64 * cos / ls.pdf as f64
                    }
                    None => 0.0,
                };
                sum += v;
                sum2 += v * v;
            }
        }
        let mean = sum / count as f64;
        let se = ((sum2 / count as f64 - mean * mean).max(0.0) / count as f64).sqrt();
        eprintln!("{name}: E = {mean:.6e} (se {se:.1e}), closed form {expected:.6e}");
        // Stratification makes the error far smaller than the iid standard error; 0.3 %
        // bounds f32 rounding in the far cases (sin²θmax = 1e-8 is formed from r²/d²).
        assert!(
            ((mean - expected) / expected).abs() < 3e-3,
            "{name}: irradiance {mean} vs closed form {expected} (se {se})"
        );
    }
}

/// Render a diffuse floor lit only by an emissive sphere with NEE + MIS, then with the
/// sphere removed from the light set (BSDF sampling alone finds it): both estimators are
/// unbiased, so the per-pixel differences average to zero within their standard error.
#[test]
fn emissive_sphere_nee_and_bsdf_only_renders_agree() {
    let mut scene = LoadedScene {
        materials: vec![lambert([0.7, 0.7, 0.7]), emitter(2.0e5, false)],
        ..Default::default()
    };
    scene.shapes.push(floor_plane(0));
    scene.shapes.push(sphere_shape(Vec3::new(0.0, 1.2, 0.0), 0.5, 1));
    // Low camera looking down at the floor under the lamp; the lamp itself is out of view,
    // so every pixel is lit light, not the emitter seen directly.
    let camera = Camera::look_at(Vec3::new(0.0, 0.6, 3.0), Vec3::new(0.0, 0.0, 0.0), Vec3::Y, 0.5);
    let settings = |nee: bool| RenderSettings {
        width: 24,
        height: 24,
        spp: 256,
        max_depth: 2,
        seed: if nee { 1 } else { 2 },
        ..Default::default()
    };
    let (a, b) = nee_and_bsdf_only(&scene, &camera, settings, |r| {
        assert_eq!(r.world().resource::<Lights>().0.emissive_sphere_count(), 1);
    });
    let (mean_a, _) = mean_and_se(&a);
    let (mean_b, _) = mean_and_se(&b);
    let (d, se) = paired_difference(&a, &b);
    eprintln!("NEE {mean_a:.5}, BSDF only {mean_b:.5}, difference {d:.2e} ± {se:.1e}");
    assert!(mean_a > 0.0, "the sphere lights the floor");
    // Pixels are independent (own seeds), so the differences' mean has this standard error;
    // 4 se: a false failure has probability 6e-5, while a missing factor in the cone pdf
    // or the MIS weight shifts one estimator by far more.
    assert!(d.abs() < 4.0 * se, "NEE {mean_a} vs BSDF-only {mean_b}: {:.1} se apart", d.abs() / se);
    assert!(se < 0.01 * mean_a, "noise {se} too large for a 1 % comparison");
}
