//! Pearson chi-square goodness-of-fit harness for every sampling routine in brume
//! (warps, microfacets, BSDFs, light selection, wavelengths, phase functions, sky).
//!
//! Design follows the test described by Mitsuba 3's `chi2.py` and pbrt-v4's
//! `bsdfs_test.cpp` (re-implemented here, not copied):
//! 1. a [`Domain`] partitions the sample space into cells: the unit sphere binned in (θ, φ)
//!    ([`SphereDomain`], optionally restricted to a cap θ ≤ θmax for tiny cones), an interval
//!    ([`IntervalDomain`]), a rectangle ([`PlaneDomain`]) or a finite set
//!    ([`DiscreteDomain`]). Resolutions should be odd so that symmetric features (poles,
//!    centres) never sit exactly on a cell edge where f32 rounding decides the bin;
//! 2. `n` samples are drawn with deterministic PCG32 random numbers (`(Vec2, f32)` per
//!    sample: a 2D point plus a lobe-selection number) and histogrammed;
//! 3. expected counts are `n · ∫_cell pdf`, integrated numerically with composite 3-point
//!    Gauss–Legendre on `ires × ires` sub-cells (exact for cubics, and never evaluating on
//!    cell edges, where discontinuous pdfs jump);
//! 4. cells with expected count < 5 are pooled (smallest first) so Pearson's χ² approximation
//!    holds (Cochran 1954); any sample in a cell whose integrated pdf is zero fails the test
//!    outright, as do invalid samples (NaN, non-unit directions) and samples outside the domain;
//! 5. the p-value is `Q(dof/2, χ²/2)` (regularised upper incomplete gamma, implemented below),
//!    compared with a Šidák-corrected significance `1 − (1 − α)^(1/m)` for `m` tests, α = 0.01;
//! 6. on failure both histograms are written to `target/chi2/<name>.csv`.
//!
//! Samplers returning `None` (e.g. a BSDF reflection below the horizon) are counted in the
//! total `n`; their pdf must then integrate to less than one accordingly.

use std::f64::consts::{PI, TAU};
use std::fmt::Debug;
use std::io::Write;

use brume::sampling::Pcg32;
use glam::{Vec2, Vec3};

/// Default significance level before the Šidák correction (pbrt `CHI2_SLEVEL`).
pub const DEFAULT_ALPHA: f64 = 0.01;

/// Minimum expected count per (pooled) cell for the χ² approximation (Cochran 1954).
pub const MIN_EXPECTED: f64 = 5.0;

/// Settings for one χ² run.
#[derive(Clone, Debug)]
pub struct Chi2Config {
    /// Number of samples drawn (including ones the sampler rejects).
    pub n_samples: usize,
    /// Quadrature sub-cells per cell and dimension (each with 3 Gauss–Legendre nodes).
    pub ires: usize,
    /// Significance level before correction.
    pub alpha: f64,
    /// Number of χ² tests in the family, for the Šidák correction.
    pub n_tests: usize,
    /// Seed of the PCG32 stream feeding the sampler.
    pub seed: u64,
}

impl Default for Chi2Config {
    fn default() -> Self {
        Self { n_samples: 400_000, ires: 4, alpha: DEFAULT_ALPHA, n_tests: 1, seed: 0x00c0_ffee }
    }
}

/// Outcome of a χ² run.
#[derive(Clone, Debug)]
pub struct Chi2Result {
    /// Test name (also the CSV file stem).
    pub name: String,
    /// Pearson statistic over pooled cells.
    pub chi2: f64,
    /// Degrees of freedom (pooled cells − 1).
    pub dof: usize,
    /// P-value `P(X ≥ χ²)` for `X ~ χ²(dof)`.
    pub p_value: f64,
    /// Šidák-corrected significance level the p-value is compared with.
    pub threshold: f64,
    /// Samples in cells whose integrated pdf is zero.
    pub zero_pdf_hits: usize,
    /// Samples that were NaN or otherwise invalid for the domain.
    pub invalid: usize,
    /// Valid samples outside the domain (e.g. beyond a spherical cap).
    pub outside: usize,
    /// Samples for which the sampler returned `None`.
    pub rejected: usize,
    /// Numerical integral of the pdf over the whole domain.
    pub pdf_integral: f64,
    /// Overall verdict.
    pub passed: bool,
}

impl Chi2Result {
    /// Human-readable summary.
    pub fn summary(&self) -> String {
        format!(
            "chi2 test '{}': χ² = {:.2}, dof = {}, p = {:.3e} (threshold {:.3e}), zero-pdf hits = {}, invalid = {}, outside = {}, rejected = {}, ∫pdf = {:.5}",
            self.name,
            self.chi2,
            self.dof,
            self.p_value,
            self.threshold,
            self.zero_pdf_hits,
            self.invalid,
            self.outside,
            self.rejected,
            self.pdf_integral
        )
    }

    /// Panic with the summary (and the CSV location) unless the test passed.
    #[track_caller]
    pub fn assert_ok(&self) {
        assert!(
            self.passed,
            "{} — histograms in target/chi2/{}.csv",
            self.summary(),
            sanitize_name(&self.name)
        );
    }
}

/// A partition of a sample space into cells, with cell quadrature.
pub trait Domain {
    /// A sample (direction, position, index...).
    type Point: Copy + Debug;
    /// Number of cells.
    fn n_cells(&self) -> usize;
    /// Whether a sample is well formed (finite, unit length...).
    fn is_valid(&self, p: &Self::Point) -> bool;
    /// Cell containing `p`, or `None` if `p` is outside the domain.
    fn cell_of(&self, p: &Self::Point) -> Option<usize>;
    /// `∫_cell pdf` for every cell, with `ires` sub-cells per dimension.
    fn integrate_cells<F: Fn(&Self::Point) -> f64>(&self, pdf: &F, ires: usize) -> Vec<f64>;
    /// Short description of cell `i` for the CSV dump.
    fn cell_label(&self, i: usize) -> String;
}

/// 3-point Gauss–Legendre nodes on [0, 1] and weights summing to 1.
const GL3: [(f64, f64); 3] = [
    (0.5 - 0.387_298_334_620_741_7, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.5 + 0.387_298_334_620_741_7, 5.0 / 18.0),
];

/// Integrate `f` over `[a0, a1] × [b0, b1]` with `ires²` GL3 sub-cells.
fn quad2(a0: f64, a1: f64, b0: f64, b1: f64, ires: usize, f: &impl Fn(f64, f64) -> f64) -> f64 {
    let ires = ires.max(1);
    let (da, db) = ((a1 - a0) / ires as f64, (b1 - b0) / ires as f64);
    let mut sum = 0.0;
    for i in 0..ires {
        for &(na, wa) in &GL3 {
            let a = a0 + (i as f64 + na) * da;
            for j in 0..ires {
                for &(nb, wb) in &GL3 {
                    sum += wa * wb * f(a, b0 + (j as f64 + nb) * db);
                }
            }
        }
    }
    sum * da * db
}

/// Integrate `f` over `[a0, a1]` with `ires` GL3 sub-intervals.
fn quad1(a0: f64, a1: f64, ires: usize, f: &impl Fn(f64) -> f64) -> f64 {
    let ires = ires.max(1);
    let da = (a1 - a0) / ires as f64;
    let mut sum = 0.0;
    for i in 0..ires {
        for &(na, wa) in &GL3 {
            sum += wa * f(a0 + (i as f64 + na) * da);
        }
    }
    sum * da
}

/// Unit directions binned in (θ, φ) with θ ∈ [0, θmax], φ ∈ [0, 2π). Cell measure is the
/// solid angle `∫∫ sinθ dθ dφ` (integrated with the pdf, so areas are exact to quadrature).
#[derive(Clone, Debug)]
pub struct SphereDomain {
    /// Cells in θ (odd).
    pub n_theta: usize,
    /// Cells in φ (odd).
    pub n_phi: usize,
    /// Polar extent in radians (π for the whole sphere).
    pub theta_max: f64,
}

impl SphereDomain {
    /// Whole sphere, `res` θ-cells (use an odd number) and `2·res − 1` φ-cells.
    pub fn new(res: usize) -> Self {
        Self::cap(res, PI)
    }

    /// Spherical cap θ ≤ `theta_max` around +Z (for narrow cones); samples beyond it count as
    /// "outside" and fail the test.
    pub fn cap(res: usize, theta_max: f64) -> Self {
        let res = res.max(1);
        Self { n_theta: res, n_phi: (2 * res).saturating_sub(1).max(1), theta_max }
    }

    /// (θ, φ) of a direction in f64, with θ from atan2 (precise for tiny angles).
    pub fn angles(w: Vec3) -> (f64, f64) {
        let (x, y, z) = (w.x as f64, w.y as f64, w.z as f64);
        let theta = x.hypot(y).atan2(z);
        let mut phi = y.atan2(x);
        if phi < 0.0 {
            phi += TAU;
        }
        (theta, phi)
    }

    fn dir(theta: f64, phi: f64) -> Vec3 {
        Vec3::new(
            (theta.sin() * phi.cos()) as f32,
            (theta.sin() * phi.sin()) as f32,
            theta.cos() as f32,
        )
    }
}

impl Domain for SphereDomain {
    type Point = Vec3;
    fn n_cells(&self) -> usize {
        self.n_theta * self.n_phi
    }
    fn is_valid(&self, p: &Vec3) -> bool {
        // f32 directions from the warps are unit to ~1e-6; 1e-3 catches real bugs only.
        p.is_finite() && (p.length() - 1.0).abs() < 1e-3
    }
    fn cell_of(&self, p: &Vec3) -> Option<usize> {
        let (theta, phi) = Self::angles(*p);
        if theta > self.theta_max {
            return None;
        }
        let it = ((theta / self.theta_max * self.n_theta as f64) as usize).min(self.n_theta - 1);
        let ip = ((phi / TAU * self.n_phi as f64) as usize).min(self.n_phi - 1);
        Some(it * self.n_phi + ip)
    }
    fn integrate_cells<F: Fn(&Vec3) -> f64>(&self, pdf: &F, ires: usize) -> Vec<f64> {
        let (dt, dp) = (self.theta_max / self.n_theta as f64, TAU / self.n_phi as f64);
        let mut out = Vec::with_capacity(self.n_cells());
        for it in 0..self.n_theta {
            for ip in 0..self.n_phi {
                let (t0, p0) = (it as f64 * dt, ip as f64 * dp);
                out.push(quad2(t0, t0 + dt, p0, p0 + dp, ires, &|t, p| {
                    pdf(&Self::dir(t, p)) * t.sin()
                }));
            }
        }
        out
    }
    fn cell_label(&self, i: usize) -> String {
        let (it, ip) = (i / self.n_phi, i % self.n_phi);
        let (dt, dp) = (self.theta_max / self.n_theta as f64, TAU / self.n_phi as f64);
        format!(
            "theta=[{:.5};{:.5}] phi=[{:.5};{:.5}]",
            it as f64 * dt,
            (it + 1) as f64 * dt,
            ip as f64 * dp,
            (ip + 1) as f64 * dp
        )
    }
}

/// The interval `[a, b)` split into `res` equal cells (e.g. wavelengths in nm).
#[derive(Clone, Debug)]
pub struct IntervalDomain {
    /// Lower end.
    pub a: f64,
    /// Upper end.
    pub b: f64,
    /// Number of cells.
    pub res: usize,
}

impl Domain for IntervalDomain {
    type Point = f32;
    fn n_cells(&self) -> usize {
        self.res.max(1)
    }
    fn is_valid(&self, p: &f32) -> bool {
        p.is_finite()
    }
    fn cell_of(&self, p: &f32) -> Option<usize> {
        let t = (*p as f64 - self.a) / (self.b - self.a);
        if !(0.0..=1.0).contains(&t) {
            return None;
        }
        Some(((t * self.n_cells() as f64) as usize).min(self.n_cells() - 1))
    }
    fn integrate_cells<F: Fn(&f32) -> f64>(&self, pdf: &F, ires: usize) -> Vec<f64> {
        let d = (self.b - self.a) / self.n_cells() as f64;
        (0..self.n_cells())
            .map(|i| {
                let x0 = self.a + i as f64 * d;
                quad1(x0, x0 + d, ires, &|x| pdf(&(x as f32)))
            })
            .collect()
    }
    fn cell_label(&self, i: usize) -> String {
        let d = (self.b - self.a) / self.n_cells() as f64;
        format!("x=[{:.6};{:.6}]", self.a + i as f64 * d, self.a + (i + 1) as f64 * d)
    }
}

/// The rectangle `[x0, x1) × [y0, y1)` split into `nx × ny` cells (pdf per unit area).
#[derive(Clone, Debug)]
pub struct PlaneDomain {
    /// Lower corner.
    pub min: (f64, f64),
    /// Upper corner.
    pub max: (f64, f64),
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
}

impl Domain for PlaneDomain {
    type Point = Vec2;
    fn n_cells(&self) -> usize {
        self.nx.max(1) * self.ny.max(1)
    }
    fn is_valid(&self, p: &Vec2) -> bool {
        p.is_finite()
    }
    fn cell_of(&self, p: &Vec2) -> Option<usize> {
        let tx = (p.x as f64 - self.min.0) / (self.max.0 - self.min.0);
        let ty = (p.y as f64 - self.min.1) / (self.max.1 - self.min.1);
        if !(0.0..=1.0).contains(&tx) || !(0.0..=1.0).contains(&ty) {
            return None;
        }
        let ix = ((tx * self.nx as f64) as usize).min(self.nx - 1);
        let iy = ((ty * self.ny as f64) as usize).min(self.ny - 1);
        Some(iy * self.nx + ix)
    }
    fn integrate_cells<F: Fn(&Vec2) -> f64>(&self, pdf: &F, ires: usize) -> Vec<f64> {
        let dx = (self.max.0 - self.min.0) / self.nx as f64;
        let dy = (self.max.1 - self.min.1) / self.ny as f64;
        let mut out = Vec::with_capacity(self.n_cells());
        for iy in 0..self.ny {
            for ix in 0..self.nx {
                let (x0, y0) = (self.min.0 + ix as f64 * dx, self.min.1 + iy as f64 * dy);
                out.push(quad2(x0, x0 + dx, y0, y0 + dy, ires, &|x, y| {
                    pdf(&Vec2::new(x as f32, y as f32))
                }));
            }
        }
        out
    }
    fn cell_label(&self, i: usize) -> String {
        format!("ix={} iy={}", i % self.nx, i / self.nx)
    }
}

/// The finite set `{0, …, n − 1}` (light indices, lobes...); "pdf" is the pmf.
#[derive(Clone, Debug)]
pub struct DiscreteDomain {
    /// Number of categories.
    pub n: usize,
}

impl Domain for DiscreteDomain {
    type Point = usize;
    fn n_cells(&self) -> usize {
        self.n
    }
    fn is_valid(&self, _: &usize) -> bool {
        true
    }
    fn cell_of(&self, p: &usize) -> Option<usize> {
        (*p < self.n).then_some(*p)
    }
    fn integrate_cells<F: Fn(&usize) -> f64>(&self, pmf: &F, _ires: usize) -> Vec<f64> {
        (0..self.n).map(|i| pmf(&i)).collect()
    }
    fn cell_label(&self, i: usize) -> String {
        format!("index={i}")
    }
}

/// Run a χ² test of `sample` against `pdf` on `domain`.
pub fn run_chi2<D: Domain>(
    name: &str,
    cfg: &Chi2Config,
    domain: &D,
    mut sample: impl FnMut(Vec2, f32) -> Option<D::Point>,
    pdf: impl Fn(&D::Point) -> f32,
) -> Chi2Result {
    let n_cells = domain.n_cells();
    let mut observed = vec![0u64; n_cells];
    let (mut invalid, mut outside, mut rejected) = (0usize, 0usize, 0usize);
    let mut rng = Pcg32::new(cfg.seed, brume::sampling::hash3(name.len() as u64, 0, 0));
    for _ in 0..cfg.n_samples {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let ul = rng.next_f32();
        match sample(u, ul) {
            None => rejected += 1,
            Some(p) if !domain.is_valid(&p) => invalid += 1,
            Some(p) => match domain.cell_of(&p) {
                Some(c) => observed[c] += 1,
                None => outside += 1,
            },
        }
    }
    let integrals = domain.integrate_cells(
        &|p: &D::Point| {
            let v = pdf(p) as f64;
            if v.is_finite() && v > 0.0 { v } else { 0.0 }
        },
        cfg.ires,
    );
    let n = cfg.n_samples as f64;
    let expected: Vec<f64> = integrals.iter().map(|&i| i * n).collect();
    let pdf_integral: f64 = integrals.iter().sum();

    // Zero-pdf cells that received samples. An expected count below 1e-6 is "zero": a sample
    // landing there by chance has probability ≤ 1e-6.
    let zero_pdf_hits: usize =
        (0..n_cells).filter(|&i| expected[i] < 1e-6).map(|i| observed[i] as usize).sum();

    // Pool cells in ascending order of expected count (Mitsuba/pbrt approach).
    let mut order: Vec<usize> = (0..n_cells).filter(|&i| expected[i] >= 1e-6).collect();
    order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
    let (mut chi2, mut cells) = (0.0f64, 0usize);
    let (mut pool_o, mut pool_e) = (0.0f64, 0.0f64);
    for &i in &order {
        let (o, e) = (observed[i] as f64, expected[i]);
        if e < MIN_EXPECTED || pool_e > 0.0 && pool_e < MIN_EXPECTED {
            pool_o += o;
            pool_e += e;
            if pool_e >= MIN_EXPECTED {
                chi2 += (pool_o - pool_e).powi(2) / pool_e;
                cells += 1;
                pool_o = 0.0;
                pool_e = 0.0;
            }
        } else {
            chi2 += (o - e).powi(2) / e;
            cells += 1;
        }
    }
    if pool_e > 0.0 {
        // A leftover pool (< 5 expected) only happens when every cell is tiny; keep it.
        chi2 += (pool_o - pool_e).powi(2) / pool_e;
        cells += 1;
    }
    let dof = cells.saturating_sub(1);
    let p_value = if dof > 0 { chi2_sf(chi2, dof as f64) } else { 0.0 };
    let threshold = sidak(cfg.alpha, cfg.n_tests);
    let passed =
        dof > 0 && p_value >= threshold && zero_pdf_hits == 0 && invalid == 0 && outside == 0;
    let result = Chi2Result {
        name: name.to_string(),
        chi2,
        dof,
        p_value,
        threshold,
        zero_pdf_hits,
        invalid,
        outside,
        rejected,
        pdf_integral,
        passed,
    };
    if !passed {
        dump_csv(&result, domain, &observed, &expected);
    }
    result
}

/// χ² test of directions on the whole sphere at the default resolution (51 × 101 cells).
pub fn chi2_sphere(
    name: &str,
    n_samples: usize,
    sample: impl FnMut(Vec2, f32) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f32,
) -> Chi2Result {
    let cfg = Chi2Config { n_samples, ..Chi2Config::default() };
    run_chi2(name, &cfg, &SphereDomain::new(51), sample, |w| pdf(*w))
}

/// χ² test of scalars on `[a, b)` with `res` cells (pdf per unit length).
pub fn chi2_interval(
    name: &str,
    cfg: &Chi2Config,
    (a, b): (f64, f64),
    res: usize,
    sample: impl FnMut(Vec2, f32) -> Option<f32>,
    pdf: impl Fn(f32) -> f32,
) -> Chi2Result {
    run_chi2(name, cfg, &IntervalDomain { a, b, res }, sample, |x| pdf(*x))
}

/// χ² test of indices `0..n` against a pmf.
pub fn chi2_discrete(
    name: &str,
    cfg: &Chi2Config,
    n: usize,
    sample: impl FnMut(Vec2, f32) -> Option<usize>,
    pmf: impl Fn(usize) -> f32,
) -> Chi2Result {
    run_chi2(name, cfg, &DiscreteDomain { n }, sample, |i| pmf(*i))
}

/// χ² test of points on a rectangle (pdf per unit area).
pub fn chi2_plane(
    name: &str,
    cfg: &Chi2Config,
    domain: &PlaneDomain,
    sample: impl FnMut(Vec2, f32) -> Option<Vec2>,
    pdf: impl Fn(Vec2) -> f32,
) -> Chi2Result {
    run_chi2(name, cfg, domain, sample, |p| pdf(*p))
}

/// Šidák-corrected per-test significance `1 − (1 − α)^(1/m)`.
pub fn sidak(alpha: f64, n_tests: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / n_tests.max(1) as f64)
}

/// `∫_{S²} pdf dω` by GL3 quadrature on a (θ, φ) grid of `res × (2res − 1)` cells.
pub fn integrate_sphere(pdf: impl Fn(Vec3) -> f32, res: usize, ires: usize) -> f64 {
    SphereDomain::new(res).integrate_cells(&|w: &Vec3| pdf(*w) as f64, ires).iter().sum()
}

/// Assert that `pdf` integrates to `expected` (1 for a proper density, less for a defective
/// one) within `tol` over the sphere (101 θ-cells × 4² GL3 sub-cells: resolves lobes down
/// to ≈ 0.01 rad).
#[track_caller]
pub fn check_normalised_sphere(name: &str, pdf: impl Fn(Vec3) -> f32, expected: f64, tol: f64) {
    let i = integrate_sphere(pdf, 101, 4);
    assert!((i - expected).abs() <= tol, "'{name}': ∫pdf dω = {i:.6}, expected {expected} ± {tol}");
}

/// Draw `n` samples (PCG32, `seed`) and check that each sample's reported pdf equals
/// `pdf(point)` within relative tolerance `rel_tol`.
#[track_caller]
pub fn check_sample_pdf_consistency<P: Debug>(
    name: &str,
    n: usize,
    seed: u64,
    mut sample: impl FnMut(Vec2, f32) -> Option<(P, f32)>,
    pdf: impl Fn(&P) -> f32,
    rel_tol: f32,
) {
    let mut rng = Pcg32::new(seed, 0x5a3c);
    for k in 0..n {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let ul = rng.next_f32();
        if let Some((p, reported)) = sample(u, ul) {
            let actual = pdf(&p);
            assert!(
                reported.is_finite() && reported > 0.0,
                "'{name}' sample {k} (u = {u:?}, u_lobe = {ul}): non-positive pdf {reported} at {p:?}"
            );
            assert!(
                (reported - actual).abs() <= rel_tol * reported.abs().max(actual.abs()),
                "'{name}' sample {k} (u = {u:?}, u_lobe = {ul}): sample pdf {reported} vs pdf() {actual} at {p:?}"
            );
        }
    }
}

fn sanitize_name(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' })
        .collect()
}

fn dump_csv<D: Domain>(r: &Chi2Result, domain: &D, observed: &[u64], expected: &[f64]) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target").join("chi2");
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("{}.csv", sanitize_name(&r.name)));
    if let Ok(mut f) = std::fs::File::create(&path) {
        let _ = writeln!(f, "# {}", r.summary());
        let _ = writeln!(f, "cell,label,observed,expected");
        for i in 0..observed.len() {
            let _ = writeln!(f, "{i},{},{},{:.6}", domain.cell_label(i), observed[i], expected[i]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Special functions
// ---------------------------------------------------------------------------------------------

/// ln Γ(x) for x > 0: shift to x ≥ 10 with Γ(x) = Γ(x + 1)/x, then Stirling's series
/// (Abramowitz & Stegun 6.1.40) through the x⁻⁷ term; truncation error < 1e-12 at x ≥ 10.
pub fn ln_gamma(x: f64) -> f64 {
    if !(x > 0.0) {
        return f64::NAN;
    }
    let (mut x, mut shift) = (x, 0.0);
    while x < 10.0 {
        shift -= x.ln();
        x += 1.0;
    }
    let inv = 1.0 / x;
    let inv2 = inv * inv;
    let series = inv * (1.0 / 12.0 - inv2 * (1.0 / 360.0 - inv2 * (1.0 / 1260.0 - inv2 / 1680.0)));
    shift + (x - 0.5) * x.ln() - x + 0.5 * TAU.ln() + series
}

/// Regularised lower incomplete gamma `P(a, x) = γ(a, x)/Γ(a)`, a > 0, x ≥ 0.
/// Series (A&S 6.5.29) for x < a + 1, else 1 − Q from the continued fraction.
pub fn gamma_p(a: f64, x: f64) -> f64 {
    if !(x > 0.0) {
        return 0.0;
    }
    if x < a + 1.0 { gamma_p_series(a, x) } else { 1.0 - gamma_q_cf(a, x) }
}

/// Regularised upper incomplete gamma `Q(a, x) = 1 − P(a, x)`, computed directly in the tail
/// so tiny p-values keep relative precision.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if !(x > 0.0) {
        return 1.0;
    }
    if x < a + 1.0 { 1.0 - gamma_p_series(a, x) } else { gamma_q_cf(a, x) }
}

/// `P(a,x) = e^{−x} x^a / Γ(a+1) · Σ_{n≥0} x^n / ((a+1)⋯(a+n))` (A&S 6.5.29).
fn gamma_p_series(a: f64, x: f64) -> f64 {
    let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
    for _ in 0..10_000 {
        ap += 1.0;
        term *= x / ap;
        sum += term;
        if term.abs() < sum.abs() * 1e-16 {
            break;
        }
    }
    (sum.ln() - x + a * x.ln() - ln_gamma(a)).exp()
}

/// Legendre's continued fraction for Q(a, x) (A&S 6.5.31), evaluated with the modified Lentz
/// algorithm (Lentz 1976; Thompson & Barnett 1986).
fn gamma_q_cf(a: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    // Even form: Q = e^{-x} x^a / Γ(a) · 1/(b₁ − a₁/(b₂ − a₂/(b₃ − …))),
    // b_k = x + 2k − 1 − a, a_k = k (k − a).
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / TINY;
    let mut d = 1.0 / b;
    let mut h = d;
    for k in 1..10_000 {
        let an = -(k as f64) * (k as f64 - a);
        b += 2.0;
        d = an * d + b;
        if d.abs() < TINY {
            d = TINY;
        }
        c = b + an / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (h.ln() - x + a * x.ln() - ln_gamma(a)).exp()
}

/// CDF of the χ² distribution with `k` degrees of freedom: `P(k/2, x/2)`.
pub fn chi2_cdf(x: f64, k: f64) -> f64 {
    gamma_p(0.5 * k, 0.5 * x)
}

/// Survival function (p-value) of χ²(k): `Q(k/2, x/2)`.
pub fn chi2_sf(x: f64, k: f64) -> f64 {
    gamma_q(0.5 * k, 0.5 * x)
}
