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

mod domains;
mod gamma;

pub use domains::{DiscreteDomain, Domain, IntervalDomain, PlaneDomain, SphereDomain};
pub use gamma::{chi2_cdf, chi2_sf, gamma_p, gamma_q, ln_gamma};

use std::fmt::Debug;
use std::io::Write;

use crate::sampling::{Pcg32, hash3};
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
    let mut rng = Pcg32::new(cfg.seed, hash3(name.len() as u64, 0, 0));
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
