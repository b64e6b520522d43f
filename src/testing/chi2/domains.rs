//! The cell partitions a χ² test bins samples into, and their Gauss–Legendre quadrature.

use std::f64::consts::{PI, TAU};
use std::fmt::Debug;

use glam::{Vec2, Vec3};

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
    pub theta_max_rad: f64,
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
        Self { n_theta: res, n_phi: (2 * res).saturating_sub(1).max(1), theta_max_rad: theta_max }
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
        if theta > self.theta_max_rad {
            return None;
        }
        let it =
            ((theta / self.theta_max_rad * self.n_theta as f64) as usize).min(self.n_theta - 1);
        let ip = ((phi / TAU * self.n_phi as f64) as usize).min(self.n_phi - 1);
        Some(it * self.n_phi + ip)
    }
    fn integrate_cells<F: Fn(&Vec3) -> f64>(&self, pdf: &F, ires: usize) -> Vec<f64> {
        let (dt, dp) = (self.theta_max_rad / self.n_theta as f64, TAU / self.n_phi as f64);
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
        let (dt, dp) = (self.theta_max_rad / self.n_theta as f64, TAU / self.n_phi as f64);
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
