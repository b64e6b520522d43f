//! The many-light sampler: the light BVH's probabilities are exact and normalised, its
//! sampling follows them (χ²), equiangular light choice along segments likewise, and
//! renders with it agree with BSDF-only and power-sampled renders.

mod common;

use std::sync::Arc;

use brume::accel::{Placement, SceneGeometry};
use brume::app::{CameraOverride, DevelopedImage, Lights, RenderSettings, Renderer};
use brume::camera::Camera;
use brume::lights::{LightContext, LightSampler, LightSet, SegmentContext};
use brume::material::{EmissiveUnits, MaterialTable};
use brume::sampling::Pcg32;
use brume::scene::{Light, LightKind, Material, MeshData};
use common::chi2::*;
use common::scenes::*;
use glam::{Mat4, Vec2, Vec3, Vec4};

fn emissive(nits: [f32; 3], double_sided: bool) -> Material {
    Material {
        name: "emitter".into(),
        emissive: nits,
        base_color: [0.0, 0.0, 0.0, 1.0],
        metallic: 0.0,
        specular_factor: 0.0,
        double_sided,
        ..Material::default()
    }
}

/// A square emitter of side `2 half` at `c`, facing down (−Y).
fn lamp_quad(c: Vec3, half: f32, material: u32) -> MeshData {
    MeshData {
        name: "lamp".into(),
        positions: vec![
            c + Vec3::new(-half, 0.0, -half),
            c + Vec3::new(half, 0.0, -half),
            c + Vec3::new(half, 0.0, half),
            c + Vec3::new(-half, 0.0, half),
        ],
        normals: vec![],
        uvs: vec![Vec2::ZERO; 4],
        tangents: vec![],
        uvs1: vec![],
        colors: vec![],
        indices: vec![0, 1, 2, 0, 2, 3],
        material,
    }
}

/// A light set of punctual lights only (no geometry, no sky), with `sampler`.
fn punctual_only(lights: &[Light], sampler: LightSampler) -> LightSet {
    let materials = MaterialTable::new(vec![], vec![], EmissiveUnits::Nits);
    LightSet::build_with_sampler(lights, &SceneGeometry::default(), &materials, None, None, sampler)
}

fn point(intensity: f32, p: Vec3, color: [f32; 3]) -> Light {
    Light {
        name: "p".into(),
        kind: LightKind::Point { intensity_cd: intensity },
        color,
        position: p,
        direction: -Vec3::Y,
        range_m: None,
    }
}

fn spot(intensity: f32, p: Vec3, dir: Vec3, inner: f32, outer: f32) -> Light {
    Light {
        name: "s".into(),
        kind: LightKind::Spot {
            intensity_cd: intensity,
            inner_cone_rad: inner,
            outer_cone_rad: outer,
        },
        color: [1.0; 3],
        position: p,
        direction: dir.normalize(),
        range_m: None,
    }
}

/// Points, spots, a directional light, a background, one-sided, two-sided and instanced
/// emissive triangles.
fn many_lights(sampler: LightSampler) -> (LightSet, SceneGeometry, MaterialTable) {
    let mut rng = Pcg32::new(21, 5);
    let mut r = move || rng.next_f32();
    let shared = Arc::new(lamp_quad(Vec3::ZERO, 0.2, 1));
    let mut placements: Vec<Placement> = (0..6)
        .map(|k| Placement {
            mesh: Arc::new(lamp_quad(
                Vec3::new(k as f32 * 2.0 - 5.0, 3.0, -1.0),
                0.3,
                (k % 2) as u32,
            )),
            transform: Mat4::IDENTITY,
        })
        .collect();
    for k in 0..3 {
        placements.push(Placement {
            mesh: shared.clone(),
            transform: Mat4::from_translation(Vec3::new(k as f32 * 3.0 - 3.0, 2.5, 2.0))
                * Mat4::from_rotation_z(0.3 * k as f32),
        });
    }
    let geometry = SceneGeometry::build(&placements);
    assert!(geometry.instance_count() >= 3, "the shared quad is instanced");
    let materials = MaterialTable::new(
        vec![emissive([40.0, 20.0, 5.0], false), emissive([5.0, 10.0, 60.0], true)],
        vec![],
        EmissiveUnits::Nits,
    );
    let mut punctual: Vec<Light> = (0..20)
        .map(|_| {
            point(
                1.0 + 50.0 * r() * r(),
                Vec3::new(r() * 12.0 - 6.0, 0.5 + r() * 3.0, r() * 8.0 - 4.0),
                [r(), r(), r()],
            )
        })
        .collect();
    punctual.push(spot(80.0, Vec3::new(0.0, 4.0, 0.0), -Vec3::Y, 0.2, 0.4));
    punctual.push(spot(30.0, Vec3::new(4.0, 2.0, 0.0), Vec3::new(-1.0, -1.0, 0.0), 0.1, 0.3));
    punctual.push(spot(30.0, Vec3::new(-4.0, 2.0, 0.0), Vec3::new(0.0, 1.0, 0.0), 0.3, 0.35));
    punctual.push(sun(2.0, [1.0, 0.9, 0.7], Vec3::new(0.3, -1.0, 0.2).normalize()));
    let lights = LightSet::build_with_sampler(
        &punctual,
        &geometry,
        &materials,
        Some(Vec3::splat(0.02)),
        None,
        sampler,
    );
    (lights, geometry, materials)
}

/// Random shading contexts: surfaces (opaque and transmissive, any orientation) and
/// medium points (isotropic and with phase lobes), inside and around the lights.
fn contexts(n: usize, seed: u64) -> Vec<LightContext> {
    let mut rng = Pcg32::new(seed, 9);
    (0..n)
        .map(|k| {
            let p = Vec3::new(
                rng.next_f32() * 16.0 - 8.0,
                rng.next_f32() * 5.0 - 0.5,
                rng.next_f32() * 10.0 - 5.0,
            );
            let n =
                brume::sampling::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            match k % 6 {
                0 => LightContext::medium(p),
                // Medium points in forward- and back-scattering haze (phase lobes).
                4 => LightContext::medium(p).with_phase(n, 0.7),
                5 => LightContext::medium(p).with_phase(n, -0.99),
                1 => LightContext::surface(p, n, n, false, 0.0),
                2 => LightContext::surface(p, n, n, true, 0.3),
                _ => LightContext::surface(p, n, n, false, 1.0),
            }
        })
        .collect()
}

#[test]
fn bvh_pmfs_sum_to_one_and_sampling_returns_the_exact_pmf() {
    let (lights, _, _) = many_lights(LightSampler::Bvh);
    assert_eq!(lights.sampler(), LightSampler::Bvh);
    let n = lights.len();
    assert!(n > 30, "{n} lights");
    let mut rng = Pcg32::new(4, 4);
    let mut zero_contexts = 0;
    for ctx in contexts(600, 1) {
        let sum: f64 = (0..n).map(|i| lights.pmf(&ctx, i) as f64).sum();
        if sum == 0.0 {
            // Nothing can light this point (e.g. an opaque surface facing away from all):
            // then selection must fail too.
            zero_contexts += 1;
            assert!(lights.select(&ctx, 0.5).is_none());
            continue;
        }
        // f32 products over ≤ 7 levels and a sum of ~40 terms: 1e-4 absolute.
        assert!((sum - 1.0).abs() < 1e-4, "pmfs sum to {sum} at {ctx:?}");
        for _ in 0..16 {
            let (i, pmf) = lights.select(&ctx, rng.next_f32()).expect("a light");
            assert!(pmf > 0.0);
            assert_eq!(pmf.to_bits(), lights.pmf(&ctx, i).to_bits(), "pmf of light {i} at {ctx:?}");
        }
    }
    // Downward-facing opaque surfaces still see the background: few or no empty contexts.
    assert!(zero_contexts < 30, "{zero_contexts} contexts with no light");
}

#[test]
fn bvh_selection_chi2() {
    let (lights, _, _) = many_lights(LightSampler::Bvh);
    let ctxs = contexts(6, 77);
    let cfg = Chi2Config { n_samples: 200_000, n_tests: ctxs.len(), ..Chi2Config::default() };
    for (k, ctx) in ctxs.iter().enumerate() {
        chi2_discrete(
            &format!("light_bvh_{k}"),
            &cfg,
            lights.len(),
            |u, _| lights.select(ctx, u.x).map(|(i, _)| i),
            |i| lights.pmf(ctx, i),
        )
        .assert_ok();
    }
}

#[test]
fn bvh_prefers_the_lights_near_the_shading_point() {
    // The point of the BVH: near a weak lamp it outweighs a strong, distant one, which the
    // power sampler cannot see.
    let punctual =
        [point(1.0, Vec3::ZERO, [1.0; 3]), point(100.0, Vec3::new(100.0, 0.0, 0.0), [1.0; 3])];
    let bvh = punctual_only(&punctual, LightSampler::Bvh);
    let power = punctual_only(&punctual, LightSampler::Power);
    // Without the defensive share of the power sampler (tested on its own below).
    let ctx = LightContext { defensive: 0.0, ..LightContext::medium(Vec3::new(0.5, 0.0, 0.0)) };
    // Irradiances 4 and 100/99.5² ≈ 0.0101: the near lamp gets ≈ 99.7 %.
    assert!(bvh.pmf(&ctx, 0) > 0.99, "{}", bvh.pmf(&ctx, 0));
    assert!(power.pmf(&ctx, 0) < 0.01, "{}", power.pmf(&ctx, 0));
    // A spot pointing away from the point gets nothing.
    let spots = [
        spot(50.0, Vec3::new(0.0, 2.0, 0.0), Vec3::Y, 0.2, 0.3),
        spot(50.0, Vec3::new(0.0, 2.0, 0.5), -Vec3::Y, 0.2, 0.3),
    ];
    let bvh = punctual_only(&spots, LightSampler::Bvh);
    let at = LightContext { defensive: 0.0, ..LightContext::medium(Vec3::ZERO) };
    assert_eq!(bvh.pmf(&at, 0), 0.0);
    assert_eq!(bvh.pmf(&at, 1), 1.0);
    // The defensive share d mixes in the power sampler: d × ½ + (1 − d) × 0 for the spot.
    let d = brume::lights::defensive_share(1.0);
    let glossy = LightContext { defensive: d, ..at };
    // A mixture of exact shares 1/2 and 0 in f32: 1e-6 absolute.
    assert!((bvh.pmf(&glossy, 0) - 0.5 * d).abs() < 1e-6);
}

/// In forward-scattering haze the lamp ahead of the ray is worth more than an equal one
/// behind it: by 4π·HG(g, ±1), (1 + g)/(1 − g)² against (1 − g)/(1 + g)².
#[test]
fn phase_lobe_weighs_lights_ahead_of_the_ray() {
    let punctual = [point(5.0, Vec3::X, [1.0; 3]), point(5.0, -Vec3::X, [1.0; 3])];
    let bvh = punctual_only(&punctual, LightSampler::Bvh);
    let plain = LightContext { defensive: 0.0, ..LightContext::medium(Vec3::ZERO) };
    assert!((bvh.pmf(&plain, 0) - 0.5).abs() < 1e-6, "no lobe: equal shares");
    let g = 0.7f32;
    let (ahead, behind) = ((1.0 + g) / (1.0 - g).powi(2), (1.0 - g) / (1.0 + g).powi(2));
    let want = ahead / (ahead + behind);
    let ctx = plain.with_phase(Vec3::X, g);
    // f32 arithmetic on the same formula: 1e-5.
    assert!((bvh.pmf(&ctx, 0) - want).abs() < 1e-5, "{} vs {want}", bvh.pmf(&ctx, 0));
    // Back-scattering flips the preference; a negligible g is no lobe.
    let back = plain.with_phase(Vec3::X, -g);
    assert!((bvh.pmf(&back, 1) - want).abs() < 1e-5, "{}", bvh.pmf(&back, 1));
    assert_eq!(plain.with_phase(Vec3::X, 0.01).phase, None);
    // Bounded by MAX_PHASE_G: a g of 0.9999 weighs as 0.95 does.
    let sharp = plain.with_phase(Vec3::X, 0.9999);
    assert_eq!(sharp.phase.map(|p| p.g), Some(brume::lights::MAX_PHASE_G));
}

#[test]
fn segment_selection_is_normalised_exact_and_chi2() {
    let (lights, _, _) = many_lights(LightSampler::Bvh);
    let mut rng = Pcg32::new(8, 8);
    let segs: Vec<SegmentContext> = (0..40)
        .map(|k| {
            let o = Vec3::new(
                rng.next_f32() * 10.0 - 5.0,
                rng.next_f32() * 3.0,
                rng.next_f32() * 6.0 - 3.0,
            );
            let d =
                brume::sampling::sample_uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            let t1 = if k % 4 == 0 { f32::INFINITY } else { 0.5 + rng.next_f32() * 10.0 };
            SegmentContext { o, d, t0: 0.0, t1 }
        })
        .collect();
    let positional: Vec<usize> =
        (0..lights.len()).filter(|&i| lights.position(i).is_some()).collect();
    assert_eq!(positional.len(), 23);
    for seg in &segs {
        let sum: f64 = (0..lights.len()).map(|i| lights.segment_pmf(seg, i) as f64).sum();
        // f32 products over the tree's levels, summed over 23 lamps: 1e-4 absolute.
        assert!((sum - 1.0).abs() < 1e-4, "segment pmfs sum to {sum}");
        for i in 0..lights.len() {
            if lights.position(i).is_none() {
                assert_eq!(lights.segment_pmf(seg, i), 0.0, "only points and spots");
            }
        }
        for _ in 0..8 {
            let (i, pmf) = lights.select_for_segment(seg, rng.next_f32()).expect("a light");
            assert_eq!(pmf.to_bits(), lights.segment_pmf(seg, i).to_bits());
        }
    }
    let cfg = Chi2Config { n_samples: 200_000, n_tests: 3, ..Chi2Config::default() };
    for (k, seg) in segs.iter().take(3).enumerate() {
        chi2_discrete(
            &format!("segment_light_{k}"),
            &cfg,
            lights.len(),
            |u, _| lights.select_for_segment(seg, u.x).map(|(i, _)| i),
            |i| lights.segment_pmf(seg, i),
        )
        .assert_ok();
    }
}

#[test]
fn light_sample_pdf_is_the_mis_pdf_under_the_bvh() {
    // For area lights picked through the BVH, the pdf of the light sample equals the pdf
    // `emitter_pdf` gives the re-intersected point (what MIS uses for BSDF-sampled hits).
    let (lights, geometry, materials) = many_lights(LightSampler::Bvh);
    let lambda = brume::spectral::SampledWavelengths::sample_visible(0.4);
    let mut rng = Pcg32::new(12, 3);
    let mut checked = 0;
    for ctx in contexts(20000, 5) {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let Some(ls) = lights.sample(&ctx, rng.next_f32(), u, &lambda, &geometry, &materials)
        else {
            continue;
        };
        let brume::lights::ShadowTarget::Surface { p: target, .. } = ls.target else { continue };
        if ls.delta {
            continue;
        }
        let Some(hit) = geometry.intersect(&brume::geometry::Ray::new(ctx.p, ls.wi)) else {
            continue;
        };
        let sg = geometry.surface(&hit);
        if (sg.p - ctx.p).length() < 0.05 || (sg.p - target).length() > 1e-4 {
            // Grazing re-intersections amplify rounding; another emitter in front of the
            // sampled point is a different light.
            continue;
        }
        let pdf = lights.emitter_pdf(&hit, &geometry, &ctx, &sg);
        // Re-intersection moves the point by rounding only: 1e-3 relative.
        assert!((pdf - ls.pdf).abs() <= 1e-3 * ls.pdf, "sample pdf {} vs MIS pdf {pdf}", ls.pdf);
        checked += 1;
    }
    assert!(checked > 100, "only {checked} area-light samples checked");
}

/// A floor under six coloured lamps (one-sided and two-sided quads), a glossy panel and
/// a ball; optionally point and spot lights.
fn lamp_scene(punctual: bool) -> brume::scene::LoadedScene {
    let mut meshes = vec![ground_quad(6.0, 0)];
    let mut materials = vec![lambert([0.6, 0.6, 0.6])];
    for k in 0..6 {
        let c = Vec3::new(k as f32 * 1.8 - 4.5, 1.5 + 0.3 * k as f32, -0.5 + (k % 2) as f32);
        let color = [[30.0, 5.0, 5.0], [5.0, 30.0, 5.0], [5.0, 5.0, 40.0]][k % 3];
        materials.push(emissive(color.map(|c| c * (1 + k) as f32), k % 2 == 1));
        meshes.push(lamp_quad(c, 0.25, materials.len() as u32 - 1));
    }
    materials.push(Material {
        metallic: 1.0,
        roughness: 0.3,
        base_color: [0.9, 0.8, 0.6, 1.0],
        ..Material::default()
    });
    meshes.push(flat_sphere(0.6, 12, 24, materials.len() as u32 - 1));
    let mut s = scene(meshes, materials);
    // Lift the ball off the floor.
    s.meshes.last_mut().unwrap().transform = Mat4::from_translation(Vec3::new(0.5, 0.6, 0.3));
    if punctual {
        s.lights.push(point(3.0, Vec3::new(-2.0, 1.0, 1.0), [1.0, 0.5, 0.2]));
        s.lights.push(point(0.5, Vec3::new(2.0, 0.4, 1.5), [0.2, 0.5, 1.0]));
        s.lights.push(spot(20.0, Vec3::new(0.0, 3.0, 1.0), -Vec3::Y, 0.25, 0.45));
    }
    s
}

fn render(
    scene: &brume::scene::LoadedScene,
    sampler: LightSampler,
    spp: u32,
    seed: u64,
    nee: bool,
) -> Vec<f64> {
    let settings = RenderSettings {
        width: 32,
        height: 24,
        spp,
        max_depth: 3,
        seed,
        light_sampler: sampler,
        ..Default::default()
    };
    let camera = Camera::look_at(Vec3::new(0.0, 2.5, 6.0), Vec3::new(0.0, 0.5, 0.0), Vec3::Y, 0.8);
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera));
    r.set_scene(scene.clone());
    r.prepare().expect("prepare");
    if !nee {
        // No sampled light: emitters are found by BSDF sampling alone, with full weight.
        let m = MaterialTable::new(vec![], vec![], EmissiveUnits::Nits);
        let empty = LightSet::build(&[], &SceneGeometry::default(), &m, None, None);
        r.world_mut().insert_resource(Lights(empty));
    }
    while r.render_pass().expect("pass") {}
    r.finish().expect("finish");
    luminances(&r.world().resource::<DevelopedImage>().linear)
}

fn assert_same_mean(name: &str, a: &[f64], b: &[f64]) {
    let (ma, _) = mean_and_se(a);
    let (mb, _) = mean_and_se(b);
    let diff: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (d, se) = mean_and_se(&diff);
    eprintln!("{name}: {ma:.5} vs {mb:.5}, difference {d:.2e} ± {se:.1e}");
    assert!(ma > 0.0);
    // Independent renders, per-pixel differences: 4 se is a false failure once in 16 000
    // runs; a wrong pmf in the MIS weights biases the image by several percent.
    assert!(d.abs() < 4.0 * se, "{name}: {ma} vs {mb}: {:.1} se apart", d.abs() / se);
    assert!(se < 0.02 * ma, "{name}: noise {se} too large for a 2 % comparison");
}

#[test]
fn bvh_nee_render_agrees_with_bsdf_only() {
    let s = lamp_scene(false);
    let a = render(&s, LightSampler::Bvh, 64, 1, true);
    let b = render(&s, LightSampler::Bvh, 1024, 2, false);
    assert_same_mean("bvh NEE vs BSDF only", &a, &b);
}

#[test]
fn bvh_power_and_uniform_renders_agree() {
    let s = lamp_scene(true);
    let a = render(&s, LightSampler::Bvh, 128, 3, true);
    let b = render(&s, LightSampler::Power, 256, 4, true);
    let c = render(&s, LightSampler::Uniform, 256, 5, true);
    assert_same_mean("bvh vs power", &a, &b);
    assert_same_mean("bvh vs uniform", &a, &c);
}

/// A lamp strip of two quads side by side under one emission texture, 8 × 1 texels: the
/// left half black, the right half bright. The left quad's UVs cover texels 0–1 only.
/// Plus a dim untextured quad lamp.
fn textured_strip() -> brume::scene::LoadedScene {
    use brume::scene::{Texels, Texture, TextureRef, Wrap};
    let quad = |x0: f32, u0: f32, u1: f32| MeshData {
        name: "strip".into(),
        positions: vec![
            Vec3::new(x0, 2.0, -0.5),
            Vec3::new(x0 + 1.0, 2.0, -0.5),
            Vec3::new(x0 + 1.0, 2.0, 0.5),
            Vec3::new(x0, 2.0, 0.5),
        ],
        normals: vec![],
        uvs: vec![Vec2::new(u0, 0.5), Vec2::new(u1, 0.5), Vec2::new(u1, 0.5), Vec2::new(u0, 0.5)],
        tangents: vec![],
        uvs1: vec![],
        colors: vec![],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 1,
    };
    let mut lamp = emissive([20.0, 20.0, 20.0], true);
    lamp.emissive_texture = Some(TextureRef::new(0, 0));
    let texels = (0..8).map(|x| if x < 4 { Vec4::ZERO } else { Vec4::ONE }).collect();
    // A dim plain lamp too: a scene lit only by textured emitters gets the default sun.
    let mut s = scene(
        vec![
            ground_quad(6.0, 0),
            quad(-1.0, 0.0, 0.2),
            quad(0.0, 0.7, 1.0),
            lamp_quad(Vec3::new(3.0, 1.5, -2.0), 0.2, 2),
        ],
        vec![lambert([0.6, 0.6, 0.6]), lamp, emissive([2.0; 3], false)],
    );
    s.textures.push(Texture {
        name: "half".into(),
        width: 8,
        height: 1,
        texels: Texels::Float(texels),
        // Clamped: with repeat, lookups at u = 0 blend in the bright texel 7.
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
        ..Texture::default()
    });
    s
}

/// A quad exported as two triangles is one light (a scene lit by one keeps the one-light
/// path); textured emitters are weighed by the texels they cover, and triangles whose
/// texels are all dark are no lights at all.
#[test]
fn quads_are_one_light_and_dark_textured_triangles_none() {
    let one = scene(vec![ground_quad(6.0, 0), lamp_quad(Vec3::Y * 2.0, 0.5, 1)], {
        vec![lambert([0.5; 3]), emissive([10.0; 3], false)]
    });
    let lights = |s: &brume::scene::LoadedScene| {
        let mut r =
            Renderer::new(RenderSettings { width: 8, height: 8, spp: 1, ..Default::default() });
        r.set_scene(s.clone());
        r.prepare().expect("prepare");
        let l = &r.world().resource::<Lights>().0;
        (l.lights().to_vec(), l.sampler_description())
    };
    let (l, how) = lights(&one);
    assert_eq!(l.len(), 1, "{l:?}");
    assert!(matches!(l[0], brume::lights::Light::TrianglePair { .. }), "{l:?}");
    assert!(how.contains("one light"), "{how}");
    let (l, _) = lights(&textured_strip());
    let triangles: Vec<_> =
        l.iter().filter(|l| matches!(l, brume::lights::Light::Triangle { .. })).collect();
    assert_eq!(triangles.len(), 2, "only the bright quad's two triangles: {l:?}");
}

/// Leaving the dark triangles out of light selection keeps the image: NEE + MIS with the
/// textured strip agrees with BSDF sampling alone.
#[test]
fn textured_emitter_nee_agrees_with_bsdf_only() {
    let s = textured_strip();
    let a = render(&s, LightSampler::Bvh, 64, 11, true);
    let b = render(&s, LightSampler::Bvh, 1024, 12, false);
    assert_same_mean("textured strip: NEE vs BSDF only", &a, &b);
}

/// A 12 × 5 × 12 m box of homogeneous HG fog over the floor: σ_s `sigma_s` m⁻¹, σ_a 0.02 m⁻¹.
fn fog_box(sigma_s: f32, g: f32) -> brume::scene::MediumDesc {
    use brume::scene::{
        BoundsDesc, CoefficientsDesc, DensityDesc, MediumDesc, PhaseDesc, SpectrumDesc,
    };
    MediumDesc {
        name: "fog".into(),
        coefficients: CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(sigma_s),
            sigma_a: SpectrumDesc::Constant(0.02),
        },
        density: DensityDesc::Constant,
        bounds: BoundsDesc::Box {
            transform: Mat4::from_scale_rotation_translation(
                Vec3::new(12.0, 5.0, 12.0),
                glam::Quat::IDENTITY,
                Vec3::new(0.0, 2.5, 0.0),
            ),
        },
        phase: PhaseDesc::HenyeyGreenstein { g },
    }
}

/// Luminances of `s` rendered with `settings` from a camera looking into the fog box, over
/// an optional uniform background.
fn render_fog(
    s: &brume::scene::LoadedScene,
    settings: RenderSettings,
    background: Option<Vec3>,
) -> Vec<f64> {
    let camera = Camera::look_at(Vec3::new(0.0, 1.5, 5.0), Vec3::new(0.0, 1.2, 0.0), Vec3::Y, 0.9);
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera));
    if let Some(b) = background {
        r.world_mut().insert_resource(brume::app::Background(b));
    }
    r.set_scene(s.clone());
    r.prepare().expect("prepare");
    while r.render_pass().expect("pass") {}
    r.finish().expect("finish");
    luminances(&r.world().resource::<DevelopedImage>().linear)
}

/// Steering scattering directions in fog towards the nearest lamp (one-sample MIS with the
/// phase function) changes the noise, not the image: a lamp in a fog box over a floor,
/// rendered with and without it, agrees within the noise, and the steered render is less
/// noisy at equal samples (the double-scattering halo is what it is for).
#[test]
fn lamp_guiding_in_fog_is_unbiased_and_less_noisy() {
    let mut s = scene(vec![ground_quad(6.0, 0)], vec![lambert([0.4, 0.4, 0.4])]);
    s.lights.push(point(30.0, Vec3::new(0.0, 1.5, 0.0), [1.0, 0.9, 0.7]));
    s.media.push(fog_box(0.35, 0.5));
    let render = |guiding: bool, seed: u64| {
        let settings = RenderSettings {
            width: 24,
            height: 16,
            // The phase-sampled render is the noisy one (that is the point): more samples
            // so the mean comparison stays within 2 %.
            spp: if guiding { 256 } else { 1024 },
            max_depth: 4,
            seed,
            lamp_guiding: guiding,
            ..Default::default()
        };
        render_fog(&s, settings, None)
    };
    let (g1, g2) = (render(true, 1), render(true, 2));
    let (n1, n2) = (render(false, 3), render(false, 4));
    assert_same_mean("guided vs phase sampling", &g1, &n1);
    // Two-seed noise of each strategy (E|A − B|² = 2 Var).
    let noise = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
    // At 4× the samples the phase-sampled render's variance is divided by 4: scale back.
    let (vg, vn) = (noise(&g1, &g2), 4.0 * noise(&n1, &n2));
    eprintln!("two-seed squared differences: guided {vg:.3e}, phase only {vn:.3e}");
    assert!(vg < vn, "steering should lower the noise: {vg:.3e} vs {vn:.3e}");
}

/// Phase-lobe light selection in forward-scattering fog changes the noise, not the image:
/// a lamp, a sun and a background in an HG g = 0.8 fog box, the light BVH (which weighs them by the
/// phase lobe at every medium vertex, in equiangular MIS too) against uniform selection.
#[test]
fn phase_lobe_selection_in_fog_is_unbiased() {
    let mut s = scene(vec![ground_quad(6.0, 0)], vec![lambert([0.4, 0.4, 0.4])]);
    s.lights.push(point(20.0, Vec3::new(-1.5, 1.5, 0.0), [1.0, 0.9, 0.7]));
    s.lights.push(sun(3.0, [1.0, 0.95, 0.9], Vec3::new(0.3, -0.5, -1.0).normalize()));
    s.media.push(fog_box(0.3, 0.8));
    let render = |sampler: LightSampler, seed: u64| {
        let settings = RenderSettings {
            width: 32,
            height: 24,
            spp: 512,
            // Single scattering (the estimates the selection steers); deeper orders add
            // the lamp's double-scattering speckle and nothing to this test.
            max_depth: 2,
            seed,
            light_sampler: sampler,
            ..Default::default()
        };
        render_fog(&s, settings, Some(Vec3::new(0.02, 0.03, 0.05)))
    };
    assert_same_mean(
        "bvh (phase lobes) vs uniform in fog",
        &render(LightSampler::Bvh, 1),
        &render(LightSampler::Uniform, 2),
    );
}

/// Steering a share of the scattering directions towards the sun in forward-scattering fog
/// (one-sample MIS with the phase function over the mixture) changes the noise, not the
/// image: a sun over a floor in an HG g = 0.7 fog box, with multiple scattering, rendered
/// with and without it. (The noise it saves is measured on fogfield in the performance
/// docs; on a scene this small the difference is within the two-seed estimate's spread.)
#[test]
fn sun_guiding_in_fog_is_unbiased() {
    let mut s = scene(vec![ground_quad(6.0, 0)], vec![lambert([0.4, 0.4, 0.4])]);
    s.lights.push(sun(3.0, [1.0, 0.95, 0.9], Vec3::new(0.3, -0.5, -1.0).normalize()));
    s.media.push(fog_box(0.3, 0.7));
    let render = |guiding: bool, seed: u64| {
        let settings = RenderSettings {
            width: 32,
            height: 24,
            spp: 512,
            // Several scattering orders: the steering acts from the second on.
            max_depth: 6,
            seed,
            sun_guiding: guiding,
            ..Default::default()
        };
        render_fog(&s, settings, None)
    };
    assert_same_mean("sun-guided vs phase sampling", &render(true, 1), &render(false, 2));
}
