//! Equiangular sampling towards point lights in fog (Kulla & Fajardo 2012), tested like
//! physics: χ² of the distance warp, and single scattering of a point light seen through
//! infinite media against a numerical quadrature of the closed-form integral — with and
//! without equiangular sampling (both must be unbiased), for a grey medium, two overlapping
//! chromatic media with different phase functions, and exponential height fog (where delta
//! tracking takes null collisions). The variance reduction equiangular sampling exists for
//! is asserted too.

mod common;

use brume::accel::SceneGeometry;
use brume::geometry::Ray;
use brume::integrator::{PathSettings, PathStats, SceneView, li};
use brume::lights::{Light, LightSet};
use brume::material::{EmissiveUnits, MaterialTable};
use brume::media::{MediaSet, build_media};
use brume::sampling::{Equiangular, Pcg32, Sampler};
use brume::scene::{
    BoundsDesc, CoefficientsDesc, DensityDesc, Light as SceneLight, LightKind, MediumDesc,
    PhaseDesc, SpectrumDesc,
};
use brume::spectral::SampledWavelengths;
use common::chi2::*;
use common::scenes::mean_and_se;
use glam::Vec3;

#[test]
fn equiangular_chi2_finite_segments() {
    let cfg = Chi2Config { n_samples: 400_000, ..Chi2Config::default() };
    // (light, segment): the light beside the segment's middle, near its start, and beyond
    // its end (the density then decreases monotonically).
    let cases = [
        (Vec3::new(3.0, 0.4, 0.0), (0.5f32, 8.0f32)),
        (Vec3::new(0.6, 0.05, 0.0), (0.5, 8.0)),
        (Vec3::new(12.0, 2.0, 1.0), (0.0, 8.0)),
    ];
    for (i, (q, (t0, t1))) in cases.into_iter().enumerate() {
        let e = Equiangular::new(Vec3::ZERO, Vec3::X, q, t0, t1).expect("valid segment");
        chi2_interval(
            &format!("equiangular_{i}"),
            &cfg,
            (t0 as f64, t1 as f64),
            200,
            |u, _| Some(e.sample(u.x).0),
            |t| e.pdf(t),
        )
        .assert_ok();
        // sample's pdf equals pdf() at the sampled point.
        for k in 0..100 {
            let (t, p) = e.sample((k as f32 + 0.5) / 100.0);
            assert!((p - e.pdf(t)).abs() <= 1e-5 * p, "case {i}: pdf mismatch at {t}");
        }
    }
}

fn medium(
    sigma_s: SpectrumDesc,
    sigma_a: f32,
    density: DensityDesc,
    phase: PhaseDesc,
) -> MediumDesc {
    MediumDesc {
        name: "m".into(),
        coefficients: CoefficientsDesc::Explicit {
            sigma_s,
            sigma_a: SpectrumDesc::Constant(sigma_a),
        },
        density,
        bounds: BoundsDesc::Infinite,
        phase,
    }
}

struct Setup {
    geometry: SceneGeometry,
    materials: MaterialTable,
    lights: LightSet,
    media: MediaSet,
    q: Vec3,
}

fn setup(media: &[MediumDesc], q: Vec3) -> Setup {
    let geometry = SceneGeometry::build(&[]);
    let materials = MaterialTable::new(vec![], vec![], EmissiveUnits::Nits);
    let light = SceneLight {
        name: "lamp".into(),
        kind: LightKind::Point { intensity_cd: 100.0 },
        color: [1.0, 1.0, 1.0],
        position: q,
        direction: -Vec3::Y,
        range_m: None,
    };
    let lights = LightSet::build(&[light], &geometry, &materials, None, None);
    let media = build_media(media, std::path::Path::new(".")).expect("media");
    Setup { geometry, materials, lights, media, q }
}

/// The four wavelengths (one rotation set) every sample uses, hero rotated through them.
const U0: f32 = 0.37;

fn rotation(k: usize) -> SampledWavelengths {
    SampledWavelengths::sample_visible((U0 + k as f32 / 4.0).fract())
}

/// Single scattering along the camera ray `o + t·d` (t ≥ 0) of the point light, per unit
/// intensity, at the four wavelengths of `rotation(0)`: ∫ Σ_k σ_s,k f_k T(0,t) T(p,q)/r² dt
/// by the midpoint rule in θ (t = Δ + D tan θ, dt/r² = dθ/D), where the integrand is smooth.
fn expected(s: &Setup, o: Vec3, d: Vec3) -> [f64; 4] {
    let lambda = rotation(0);
    let pm = s.media.for_path(&lambda);
    let mut rng = Pcg32::new(1, 1);
    let v = s.q - o;
    let delta = v.dot(d);
    let dist = v.cross(d).length();
    let theta0 = (-delta / dist).atan();
    let n = 40_000;
    let h = (std::f32::consts::FRAC_PI_2 - theta0) / n as f32;
    let mut acc = [0.0f64; 4];
    for i in 0..n {
        let theta = theta0 + (i as f32 + 0.5) * h;
        let t = delta + dist * theta.tan();
        let p = o + d * t;
        let to_light = s.q - p;
        let r = to_light.length();
        let wi = to_light / r;
        let t_cam = pm.transmittance(o, d, t, &mut rng).tr;
        let t_light = pm.transmittance(p, wi, r, &mut rng).tr;
        for (k, m) in s.media.media().iter().enumerate() {
            let sigma_s = pm.coefficients(k).sigma_s * m.density_at(p);
            let f = m.phase.eval(-d, wi);
            for j in 0..4 {
                acc[j] += (sigma_s[j] * f * t_cam[j] * t_light[j]) as f64 * (h / dist) as f64;
            }
        }
    }
    acc
}

/// Mean and standard error, per wavelength of `rotation(0)`, of `n` single-scattering
/// estimates from the path tracer, divided by the light's spectral intensity.
fn estimate(s: &Setup, o: Vec3, d: Vec3, equiangular: bool, n: u32) -> [(f64, f64); 4] {
    let view = SceneView {
        geometry: &s.geometry,
        materials: &s.materials,
        lights: &s.lights,
        media: &s.media,
    };
    // max_depth 2: the camera ray's scattering vertex sees the light; no higher orders.
    let settings = PathSettings {
        max_depth: 2,
        max_volume_events: u32::MAX,
        equiangular,
        lamp_guiding: false,
        sun_guiding: false,
    };
    let Light::Point { intensity, .. } = s.lights.lights()[0] else { panic!("point light") };
    let mut stats = PathStats::default();
    let mut per: [Vec<f64>; 4] = Default::default();
    for i in 0..n {
        let k = (i % 4) as usize;
        let lambda = rotation(k);
        let mut sampler = Sampler::new(i % 512, i / 512, 0, 11);
        let l = li::<true>(&view, Ray::new(o, d), &lambda, &mut sampler, &settings, &mut stats);
        let intensity = intensity.sample(&lambda);
        for j in 0..4 {
            // Lane j of rotation k is wavelength (j + k) mod 4 of rotation 0.
            per[(j + k) % 4].push((l[j] / intensity[j]) as f64);
        }
    }
    per.map(|v| mean_and_se(&v))
}

fn check(name: &str, s: &Setup, n: u32) -> ([(f64, f64); 4], [(f64, f64); 4]) {
    let (o, d) = (Vec3::ZERO, -Vec3::Z);
    let want = expected(s, o, d);
    let on = estimate(s, o, d, true, n);
    let off = estimate(s, o, d, false, n);
    for j in 0..4 {
        eprintln!(
            "{name} λ{j}: want {:.5e}, equiangular {:.5e} ± {:.1e}, distance {:.5e} ± {:.1e}",
            want[j], on[j].0, on[j].1, off[j].0, off[j].1
        );
        // 4.5 standard errors: 16 comparisons per run with a false-failure rate < 1e-4; the
        // 0.2 % term covers the midpoint quadrature and f32 accumulation.
        for (what, (m, se)) in [("equiangular", on[j]), ("distance", off[j])] {
            assert!(
                (m - want[j]).abs() <= 4.5 * se + 2e-3 * want[j],
                "{name} λ{j} {what}: {m} ± {se}, want {}",
                want[j]
            );
        }
    }
    (on, off)
}

#[test]
fn grey_fog_single_scattering_matches_quadrature_and_equiangular_cuts_noise() {
    // The light 0.1 m beside the ray, 3 m ahead, in σ_s = 0.3, σ_a = 0.05 m⁻¹: distance
    // sampling rarely lands near the 1/r² peak.
    let s = setup(
        &[medium(SpectrumDesc::Constant(0.3), 0.05, DensityDesc::Constant, PhaseDesc::Isotropic)],
        Vec3::new(0.0, 0.1, -3.0),
    );
    let (on, off) = check("grey", &s, 60_000);
    for j in 0..4 {
        // Equiangular sampling exists to remove this variance: the measured standard error
        // ratio is ≈ 0.1; 0.35 leaves room for sampling noise in the SE estimates.
        assert!(on[j].1 < 0.35 * off[j].1, "λ{j}: se {} vs distance-only {}", on[j].1, off[j].1);
    }
}

#[test]
fn overlapping_chromatic_media_scatter_with_their_own_phase() {
    // Medium A scatters long wavelengths isotropically, B short ones forward (HG 0.7):
    // their shares of σ_s differ by wavelength, so the scattering medium must be picked
    // per event and weighted with its own σ_s spectrum (seed eq. 15).
    let a = medium(
        SpectrumDesc::Table(vec![[360.0, 0.02], [830.0, 0.5]]),
        0.03,
        DensityDesc::Constant,
        PhaseDesc::Isotropic,
    );
    let b = medium(
        SpectrumDesc::Table(vec![[360.0, 0.5], [830.0, 0.02]]),
        0.0,
        DensityDesc::Constant,
        PhaseDesc::HenyeyGreenstein { g: 0.7 },
    );
    let s = setup(&[a, b], Vec3::new(0.5, 0.8, -4.0));
    check("chromatic mix", &s, 40_000);
}

#[test]
fn height_fog_single_scattering_matches_quadrature() {
    // Delta tracking takes null collisions in height fog; the MIS weights use the marginal
    // density T·σ_s, which must keep the combination unbiased.
    let s = setup(
        &[medium(
            SpectrumDesc::Constant(0.4),
            0.05,
            DensityDesc::Height { base_height_m: 0.0, scale_height_m: 0.7 },
            PhaseDesc::HenyeyGreenstein { g: 0.3 },
        )],
        Vec3::new(0.3, 0.5, -2.5),
    );
    check("height fog", &s, 40_000);
}
