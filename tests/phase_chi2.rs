//! Statistical and quadrature checks of `brume::media` phase functions: χ² goodness of fit of
//! `sample` against `pdf`, normalisation, sample/eval/pdf consistency and the mean cosine.

mod common;

use std::f64::consts::{PI, TAU};

use brume::math::Frame;
use brume::media::{PhaseFunction, sample_henyey_greenstein};
use brume::sampling::Pcg32;
use common::chi2::{
    Chi2Config, Domain, check_normalised_sphere, check_sample_pdf_consistency, chi2_sphere,
    run_chi2,
};
use glam::{Vec2, Vec3};

/// Size of the χ² family for the Šidák correction: world-frame tests (isotropic 3, Rayleigh
/// 3, HG ×4 g × 3 wo = 12) plus axis-aligned tests (HG ×3 g × 3 wo = 9, Mie ×4 d × 3 wo = 12,
/// pure Draine ×3 = 3): 42 in all.
const N_TESTS: usize = 42;

/// Outgoing directions used throughout: two generic ones and an axis (not only ±Z).
fn wos() -> [Vec3; 3] {
    [Vec3::new(0.3, -0.5, 0.81).normalize(), Vec3::new(-0.72, 0.1, -0.69).normalize(), Vec3::X]
}

/// Directions binned in (x, φ) about an arbitrary `axis`, with θ = π(e^{kx} − 1)/(e^k − 1):
/// cells are geometrically graded towards θ = 0 (first cell ≈ 3·10⁻⁴ rad for k = 7, 64 cells),
/// so a lobe of width 1 − g ≈ 2·10⁻³ (Mie at 50 µm) spans many cells. The harness'
/// uniform (θ, φ) sphere cannot resolve such lobes (cells of 0.06 rad) and its cap domain
/// would reject HG's long tails as "outside".
struct AxisDomain {
    frame: Frame,
    n_x: usize,
    n_phi: usize,
    k: f64,
}

impl AxisDomain {
    fn new(axis: Vec3) -> Self {
        Self { frame: Frame::from_z(axis), n_x: 64, n_phi: 31, k: 7.0 }
    }
    fn theta(&self, x: f64) -> f64 {
        PI * (self.k * x).exp_m1() / self.k.exp_m1()
    }
    fn x_of(&self, theta: f64) -> f64 {
        (theta * self.k.exp_m1() / PI).ln_1p() / self.k
    }
    fn dtheta_dx(&self, x: f64) -> f64 {
        PI * self.k * (self.k * x).exp() / self.k.exp_m1()
    }
}

/// 3-point Gauss–Legendre nodes and weights on [0, 1].
const GL3: [(f64, f64); 3] = [
    (0.5 - 0.387_298_334_620_741_7, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.5 + 0.387_298_334_620_741_7, 5.0 / 18.0),
];

impl Domain for AxisDomain {
    type Point = Vec3;
    fn n_cells(&self) -> usize {
        self.n_x * self.n_phi
    }
    fn is_valid(&self, p: &Vec3) -> bool {
        // Same criterion as the harness' SphereDomain.
        p.is_finite() && (p.length() - 1.0).abs() < 1e-3
    }
    fn cell_of(&self, p: &Vec3) -> Option<usize> {
        let l = self.frame.to_local(*p);
        let (x, y, z) = (l.x as f64, l.y as f64, l.z as f64);
        let theta = x.hypot(y).atan2(z);
        let phi = y.atan2(x).rem_euclid(TAU);
        let ix = ((self.x_of(theta) * self.n_x as f64) as usize).min(self.n_x - 1);
        let ip = ((phi / TAU * self.n_phi as f64) as usize).min(self.n_phi - 1);
        Some(ix * self.n_phi + ip)
    }
    fn integrate_cells<F: Fn(&Vec3) -> f64>(&self, pdf: &F, ires: usize) -> Vec<f64> {
        let (dx, dp) = (1.0 / self.n_x as f64, TAU / self.n_phi as f64);
        let (sx, sp) = (dx / ires as f64, dp / ires as f64);
        let mut out = Vec::with_capacity(self.n_cells());
        for ix in 0..self.n_x {
            for ip in 0..self.n_phi {
                let mut sum = 0.0;
                for a in 0..ires {
                    for (na, wa) in GL3 {
                        let x = ix as f64 * dx + (a as f64 + na) * sx;
                        let (theta, jac) = (self.theta(x), self.dtheta_dx(x));
                        for b in 0..ires {
                            for (nb, wb) in GL3 {
                                let phi = ip as f64 * dp + (b as f64 + nb) * sp;
                                let local = Vec3::new(
                                    (theta.sin() * phi.cos()) as f32,
                                    (theta.sin() * phi.sin()) as f32,
                                    theta.cos() as f32,
                                );
                                let w = self.frame.from_local(local);
                                sum += wa * wb * pdf(&w) * theta.sin() * jac;
                            }
                        }
                    }
                }
                out.push(sum * sx * sp);
            }
        }
        out
    }
    fn cell_label(&self, i: usize) -> String {
        let (ix, ip) = (i / self.n_phi, i % self.n_phi);
        let dx = 1.0 / self.n_x as f64;
        format!(
            "theta=[{:.6};{:.6}] phi_cell={ip}",
            self.theta(ix as f64 * dx),
            self.theta((ix + 1) as f64 * dx)
        )
    }
}

fn cfg(seed: u64) -> Chi2Config {
    Chi2Config { n_tests: N_TESTS, seed, ..Chi2Config::default() }
}

/// χ² in the harness' world-frame (θ, φ) sphere for lobes it resolves (|g| ≤ 0.7).
fn chi2_world(name: &str, phase: PhaseFunction, wo: Vec3, seed: u64) {
    let c = cfg(seed);
    let r = run_chi2(
        name,
        &c,
        &common::chi2::SphereDomain::new(51),
        |u, _| phase.sample(wo, u).map(|s| s.wi),
        |wi| phase.pdf(wo, *wi),
    );
    r.assert_ok();
}

/// χ² in an `AxisDomain` graded towards `axis` (the lobe's peak), for peaked lobes.
fn chi2_axis(name: &str, phase: PhaseFunction, wo: Vec3, axis: Vec3, seed: u64) {
    let r = run_chi2(
        name,
        &cfg(seed),
        &AxisDomain::new(axis),
        |u, _| phase.sample(wo, u).map(|s| s.wi),
        |wi| phase.pdf(wo, *wi),
    );
    r.assert_ok();
}

#[test]
fn isotropic_and_rayleigh_chi2() {
    for (i, wo) in wos().into_iter().enumerate() {
        chi2_world(&format!("isotropic_wo{i}"), PhaseFunction::Isotropic, wo, 10 + i as u64);
        chi2_world(&format!("rayleigh_wo{i}"), PhaseFunction::rayleigh(), wo, 20 + i as u64);
    }
    // The harness' convenience wrapper agrees on one case (default config, 1 test).
    let wo = wos()[0];
    let p = PhaseFunction::rayleigh();
    chi2_sphere(
        "rayleigh_default",
        100_000,
        |u, _| p.sample(wo, u).map(|s| s.wi),
        |wi| p.pdf(wo, wi),
    )
    .assert_ok();
}

#[test]
fn hg_chi2() {
    for (i, wo) in wos().into_iter().enumerate() {
        for (j, g) in [-0.3f32, 0.0, 0.3, 0.7].into_iter().enumerate() {
            let p = PhaseFunction::henyey_greenstein(g);
            chi2_world(&format!("hg_g{g}_wo{i}"), p, wo, 100 + 10 * i as u64 + j as u64);
        }
        for (j, g) in [-0.9f32, 0.9, 0.99].into_iter().enumerate() {
            let p = PhaseFunction::henyey_greenstein(g);
            // Peak at −wo (forward) for g > 0 and at +wo (backward) for g < 0.
            let axis = if g > 0.0 { -wo } else { wo };
            chi2_axis(&format!("hg_g{g}_wo{i}"), p, wo, axis, 200 + 10 * i as u64 + j as u64);
        }
    }
}

#[test]
fn mie_and_draine_chi2() {
    for (i, wo) in wos().into_iter().enumerate() {
        for (j, d) in [5.0f32, 10.0, 20.0, 50.0].into_iter().enumerate() {
            let p = PhaseFunction::mie_droplets(d);
            chi2_axis(&format!("mie_{d}um_wo{i}"), p, wo, -wo, 300 + 10 * i as u64 + j as u64);
        }
    }
    // Pure Draine lobes (w_d = 1), including a backward one and the Rayleigh limit.
    for (j, (g, alpha)) in [(0.5f32, 20.0f32), (-0.4, 5.0), (0.0, 1.0)].into_iter().enumerate() {
        let p = PhaseFunction::DraineHg { g_hg: 0.0, g_d: g, alpha, w_d: 1.0 };
        let wo = wos()[j];
        let axis = if g >= 0.0 { -wo } else { wo };
        chi2_axis(&format!("draine_g{g}_a{alpha}"), p, wo, axis, 400 + j as u64);
    }
}

/// `∫ p dω` about the lobe axis by a 1-D quadrature in log θ over each hemisphere, with
/// `wo = −Z` so that `wi = (sin θ, 0, ±cos θ)` is exact in f32 and `|wo ± wi|` resolves
/// θ down to 1e-12 rad. A (θ, φ) sphere quadrature cannot integrate the g = ±0.9999 peak
/// (half-width 1e-4 rad); in log θ the integrand `2π p(θ) sin θ · θ` is a smooth bump.
/// Integrating in θ rather than in cos θ is deliberate: f32 cannot represent `1 − cos θ`
/// at the peak scale, but it can represent θ.
fn integrate_axisymmetric(phase: PhaseFunction) -> f64 {
    let wo = -Vec3::Z;
    let (y0, y1) = ((1e-12f64).ln(), (PI / 2.0).ln());
    let n = 2000;
    let h = (y1 - y0) / n as f64;
    let mut sum = 0.0;
    for back in [false, true] {
        for i in 0..n {
            for (node, w) in GL3 {
                let t = (y0 + (i as f64 + node) * h).exp();
                // Forward hemisphere: wi near −wo = +Z; backward: wi near wo = −Z.
                let z = if back { -t.cos() } else { t.cos() };
                let wi = Vec3::new(t.sin() as f32, 0.0, z as f32);
                sum += w * TAU * phase.eval(wo, wi) as f64 * t.sin() * t;
            }
        }
    }
    // The caps θ < 1e-12 hold < p_max·π·1e-24 ≈ 1e-16 and are neglected.
    sum * h
}

#[test]
fn phase_functions_integrate_to_one() {
    let mut phases = vec![
        ("isotropic", PhaseFunction::Isotropic),
        ("rayleigh", PhaseFunction::Rayleigh),
        ("draine_0.5_20", PhaseFunction::DraineHg { g_hg: 0.0, g_d: 0.5, alpha: 20.0, w_d: 1.0 }),
    ];
    for g in [-0.9999f32, -0.99, -0.9, -0.3, -1e-6, 0.0, 1e-6, 0.3, 0.7, 0.9, 0.99, 0.9999] {
        phases.push(("hg", PhaseFunction::henyey_greenstein(g)));
    }
    for d in [5.0f32, 10.0, 20.0, 50.0] {
        phases.push(("mie", PhaseFunction::mie_droplets(d)));
    }
    for (name, phase) in phases {
        let i = integrate_axisymmetric(phase);
        // 2000 GL3 panels over 28 log-units converge to < 1e-9; the f32 eval adds ~1e-7
        // relative noise, so 1e-5 is a safe margin that still catches any normalisation slip.
        assert!((i - 1.0).abs() < 1e-5, "{name} {phase:?}: ∫p dω = {i}");
    }
    // Independent 2-D check with the harness for lobes a (θ, φ) grid resolves; its 101-cell,
    // 4²-subcell GL3 rule is accurate to ~1e-6 for these smooth lobes, so 1e-4 is generous.
    let wo = wos()[0];
    for phase in [
        PhaseFunction::Isotropic,
        PhaseFunction::Rayleigh,
        PhaseFunction::henyey_greenstein(-0.3),
        PhaseFunction::henyey_greenstein(0.7),
        PhaseFunction::DraineHg { g_hg: 0.2, g_d: 0.4, alpha: 3.0, w_d: 0.5 },
    ] {
        check_normalised_sphere(&format!("{phase:?}"), |wi| phase.pdf(wo, wi), 1.0, 1e-4);
    }
}

#[test]
fn sample_matches_eval_and_pdf() {
    let mut phases = vec![PhaseFunction::Isotropic, PhaseFunction::Rayleigh];
    for g in [-0.9999f32, -0.9, -1e-6, 0.0, 0.5, 0.99, 0.9999] {
        phases.push(PhaseFunction::henyey_greenstein(g));
    }
    for d in [5.0f32, 10.0, 20.0, 50.0] {
        phases.push(PhaseFunction::mie_droplets(d));
    }
    for phase in phases {
        for wo in wos() {
            let name = format!("{phase:?} wo = {wo}");
            // `sample` evaluates p and pdf at the returned wi itself, so they agree to the bit;
            // 1e-6 relative only absorbs a hypothetical future fused implementation.
            check_sample_pdf_consistency(
                &name,
                2000,
                99,
                |u, _| phase.sample(wo, u).map(|s| (s.wi, s.pdf)),
                |wi| phase.pdf(wo, *wi),
                1e-6,
            );
            let mut rng = Pcg32::new(5, 6);
            for _ in 0..2000 {
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                let s = phase.sample(wo, u).expect("unit wo must always sample");
                assert_eq!(s.p, phase.eval(wo, s.wi), "{name}: sample p != eval at u = {u}");
                assert_eq!(s.p, s.pdf, "{name}: p != pdf for an exact sampler at u = {u}");
            }
        }
    }
    // The free HG sampler draws the same directions as the enum method.
    let wo = wos()[1];
    let u = Vec2::new(0.37, 0.81);
    let a = sample_henyey_greenstein(wo, 0.6, u);
    let b = PhaseFunction::henyey_greenstein(0.6).sample(wo, u).map(|s| s.wi);
    assert_eq!(Some(a), b, "free and method HG samplers differ");
}

#[test]
fn sampled_mean_cosine_matches_mean_cosine() {
    let mut cases: Vec<(PhaseFunction, Option<f32>)> =
        vec![(PhaseFunction::Isotropic, Some(0.0)), (PhaseFunction::Rayleigh, Some(0.0))];
    for g in [-0.9f32, -0.3, 0.0, 0.3, 0.7, 0.9, 0.99] {
        cases.push((PhaseFunction::henyey_greenstein(g), Some(g)));
    }
    for d in [5.0f32, 10.0, 20.0, 50.0] {
        cases.push((PhaseFunction::mie_droplets(d), None));
    }
    cases.push((PhaseFunction::DraineHg { g_hg: 0.0, g_d: 0.5, alpha: 20.0, w_d: 1.0 }, None));
    let n = 200_000usize;
    for (k, (phase, expected_g)) in cases.into_iter().enumerate() {
        let wo = wos()[k % 3];
        let mut rng = Pcg32::new(1234, k as u64);
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let s = phase.sample(wo, u).expect("unit wo must always sample");
            let c = -(wo.dot(s.wi)) as f64;
            s1 += c;
            s2 += c * c;
        }
        let mean = s1 / n as f64;
        let se = ((s2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
        let m = phase.mean_cosine() as f64;
        // 5 standard errors: a false alarm has probability 6e-7 per case with fixed seeds;
        // 1e-6 covers f32 round-off of the closed-form mean.
        let tol = 5.0 * se + 1e-6;
        assert!((mean - m).abs() <= tol, "{phase:?}: MC mean {mean} ± {se} vs mean_cosine {m}");
        if let Some(g) = expected_g {
            assert!((mean - g as f64).abs() <= tol, "{phase:?}: MC mean {mean} ± {se} vs g {g}");
        }
    }
}
