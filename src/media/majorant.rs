//! Majorant grids and the 3D DDA that walks them.
//!
//! A [`MajorantGrid`] is a coarse grid over the unit cube (grid-local space, as for
//! [`DensityGrid`]) whose cells hold a **proven upper bound** of the density anywhere in the
//! cell, so delta/ratio tracking can sample tentative collisions with a piecewise-constant
//! majorant (pbrt-v4 `MajorantGrid`, references.md §1.2 and §7). [`DdaIterator`] walks a ray
//! through the cells (Amanatides & Woo 1987, "A Fast Voxel Traversal Algorithm for Ray
//! Tracing", Eurographics) and yields [`MajorantSegment`]s that cover exactly
//! `[t0, t1] ∩ [0, 1]³`, in order, contiguously.
//!
//! The segments carry *density* majorants (dimensionless); the medium multiplies them by its
//! σ_t upper bound (e.g. [`super::CoefficientSpectrum::max_value`]). A segment may have a
//! zero majorant (empty region): estimators must skip it rather than form `0·∞`
//! (references.md §7, hazard 1). Nothing here allocates per ray.

use glam::Vec3;

use super::grid::{DensityGrid, GridErrorKind, unit_cube_overlap};

/// Default majorant resolution per axis (pbrt-v4 uses 16³ for its grid media).
pub const DEFAULT_MAJORANT_RESOLUTION: u32 = 16;

/// Largest majorant resolution per axis.
pub const MAX_MAJORANT_RESOLUTION: u32 = 256;

/// Relative inflation applied to every cell bound so that f32 rounding in the trilinear
/// lookup (7 lerps, a few ulp each) can never make a density exceed its majorant.
pub const MAJORANT_MARGIN: f32 = 1e-6;

/// A coarse grid of per-cell density upper bounds over the unit cube.
#[derive(Clone, Debug, PartialEq)]
pub struct MajorantGrid {
    res: [u32; 3],
    values: Vec<f32>,
    max: f32,
}

/// One piece of a ray with a constant majorant: for `t ∈ [t_min, t_max]` the density along
/// the ray is at most `max_density` (dimensionless). `t` is the ray parameter (units of
/// `|d|`), as passed to [`MajorantGrid::segments`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MajorantSegment {
    /// Start of the segment (ray parameter).
    pub t_min: f32,
    /// End of the segment (ray parameter), `> t_min`.
    pub t_max: f32,
    /// Upper bound of the density on the segment, `≥ 0`, finite.
    pub max_density: f32,
}

/// Inclusive range of voxel sample indices that influence trilinear lookups anywhere in the
/// grid-local interval `[lo, hi]` along one axis with `n` voxels: samples `floor(x)` and
/// `floor(x) + 1` for `x = p·n − ½`. Where a cell face falls (within 1e-3 voxel) on a sample
/// position, the range is widened by one so that points an ulp outside the cell are covered too.
fn footprint(lo: f64, hi: f64, n: u32) -> (i64, i64) {
    let (xl, xh) = (lo * n as f64 - 0.5, hi * n as f64 - 0.5);
    let near_int = |x: f64| (x - x.round()).abs() < 1e-3;
    let mut a = xl.floor() as i64;
    let mut b = xh.floor() as i64 + 1;
    if near_int(xl) {
        a = xl.round() as i64 - 1;
    }
    if near_int(xh) {
        b = xh.round() as i64 + 1;
    }
    let last = n as i64 - 1;
    (a.clamp(0, last), b.clamp(0, last))
}

impl MajorantGrid {
    /// Majorants for `grid` at the default resolution: `min(16, n)` cells per axis (never
    /// finer than the density grid).
    pub fn from_grid(grid: &DensityGrid) -> Self {
        let res = grid.resolution().map(|n| n.min(DEFAULT_MAJORANT_RESOLUTION));
        Self::build(grid, res)
    }

    /// Majorants for `grid` with `res` cells per axis (each clamped to
    /// `[1, MAX_MAJORANT_RESOLUTION]`). Each cell holds the maximum voxel sample within the
    /// trilinear footprint of the cell's closed box (so neighbouring voxels whose samples are
    /// interpolated into the cell are included), inflated by [`MAJORANT_MARGIN`]: a true
    /// upper bound of [`DensityGrid::density`] over the cell.
    pub fn build(grid: &DensityGrid, res: [u32; 3]) -> Self {
        let m = res.map(|r| r.clamp(1, MAX_MAJORANT_RESOLUTION));
        let n = grid.resolution();
        let ranges = |axis: usize| {
            (0..m[axis])
                .map(|c| {
                    let lo = c as f64 / m[axis] as f64;
                    let hi = (c + 1) as f64 / m[axis] as f64;
                    footprint(lo, hi, n[axis])
                })
                .collect::<Vec<_>>()
        };
        let (rx, ry, rz) = (ranges(0), ranges(1), ranges(2));
        let mut values = Vec::with_capacity((m[0] * m[1] * m[2]) as usize);
        for &(z0, z1) in &rz {
            for &(y0, y1) in &ry {
                for &(x0, x1) in &rx {
                    let mut v = 0.0f32;
                    for k in z0..=z1 {
                        for j in y0..=y1 {
                            for i in x0..=x1 {
                                v = v.max(grid.voxel(i, j, k));
                            }
                        }
                    }
                    values.push(inflate(v));
                }
            }
        }
        let max = values.iter().copied().fold(0.0, f32::max);
        Self { res: m, values, max }
    }

    /// A majorant grid from explicit cell values (x fastest), e.g. a hand-proven bound for a
    /// procedural medium. Each axis in `[1, MAX_MAJORANT_RESOLUTION]`; values are sanitised
    /// (NaN/negative → 0, +∞ → `f32::MAX`) and used as given (no margin added).
    pub fn from_cells(res: [u32; 3], mut values: Vec<f32>) -> Result<Self, GridErrorKind> {
        let [nx, ny, nz] = res.map(|r| r as u64);
        if res.iter().any(|&r| r == 0 || r > MAX_MAJORANT_RESOLUTION) {
            return Err(GridErrorKind::BadResolution { nx, ny, nz });
        }
        let n = nx * ny * nz;
        if values.len() as u64 != n {
            return Err(GridErrorKind::LengthMismatch { expected: n, actual: values.len() as u64 });
        }
        for v in &mut values {
            *v = if v.is_nan() { 0.0 } else { v.clamp(0.0, f32::MAX) };
        }
        let max = values.iter().copied().fold(0.0, f32::max);
        Ok(Self { res, values, max })
    }

    /// Cells per axis.
    pub fn resolution(&self) -> [u32; 3] {
        self.res
    }

    /// Bound of cell `(i, j, k)` (indices clamped to the grid).
    #[inline]
    pub fn cell(&self, i: i64, j: i64, k: i64) -> f32 {
        let [mx, my, mz] = self.res.map(|r| r as i64);
        let (i, j, k) = (i.clamp(0, mx - 1), j.clamp(0, my - 1), k.clamp(0, mz - 1));
        self.values.get(((k * my + j) * mx + i) as usize).copied().unwrap_or(self.max)
    }

    /// Largest cell bound (a single global majorant).
    pub fn max_value(&self) -> f32 {
        self.max
    }

    /// Walk the ray `o_local + t·d_local` (grid-local; `d_local` need not be unit, any
    /// component may be ±0) over `[t0, t1]` (`t1` may be +∞). The segments cover exactly
    /// `[t0, t1] ∩ [0, 1]³` as computed by [`unit_cube_overlap`], in increasing `t`, each
    /// starting where the previous ended; none if the ray misses the cube or inputs are NaN.
    pub fn segments(&self, o_local: Vec3, d_local: Vec3, t0: f32, t1: f32) -> DdaIterator<'_> {
        let mut it = DdaIterator {
            grid: self,
            o: o_local,
            d: d_local,
            cell: [0; 3],
            step: [0; 3],
            t: 0.0,
            t_end: 0.0,
            steps_left: 0,
            done: true,
        };
        let Some((lo, hi)) = unit_cube_overlap(o_local, d_local, t0, t1) else { return it };
        let p = if lo.is_finite() { o_local + lo * d_local } else { o_local };
        for a in 0..3 {
            let m = self.res[a] as i64;
            let c = (p[a] * m as f32).floor();
            it.cell[a] = if c.is_nan() { 0 } else { (c as i64).clamp(0, m - 1) as i32 };
            it.step[a] = if d_local[a] > 0.0 {
                1
            } else if d_local[a] < 0.0 {
                -1
            } else {
                0
            };
        }
        it.t = lo;
        it.t_end = hi;
        // Each step advances one cell along one axis, so a monotone walk takes at most
        // Σ m_a steps; +4 for the start cell and rounding slack.
        it.steps_left = self.res.iter().sum::<u32>() + 4;
        it.done = false;
        it
    }
}

/// `v · (1 + MAJORANT_MARGIN)`, rounded up to stay ≥ v even for subnormals.
#[inline]
fn inflate(v: f32) -> f32 {
    if v <= 0.0 {
        return 0.0;
    }
    let w = v * (1.0 + MAJORANT_MARGIN);
    if w > v { w } else { f32::from_bits(v.to_bits() + 1).min(f32::MAX) }
}

/// A 3D DDA walk through a [`MajorantGrid`] (Amanatides & Woo 1987): `Copy`, no allocation,
/// at most `Σ m_a + 4` iterations. Crossing distances are recomputed from the cell index each
/// step (`t = (plane − o)/d`) instead of accumulated, so they do not drift on long walks.
#[derive(Clone, Copy, Debug)]
pub struct DdaIterator<'a> {
    grid: &'a MajorantGrid,
    o: Vec3,
    d: Vec3,
    cell: [i32; 3],
    step: [i32; 3],
    t: f32,
    t_end: f32,
    steps_left: u32,
    done: bool,
}

impl Iterator for DdaIterator<'_> {
    type Item = MajorantSegment;

    fn next(&mut self) -> Option<MajorantSegment> {
        while !self.done {
            let t_start = self.t;
            if self.steps_left == 0 {
                // Safety net (unreachable for sane rays): cover the rest with the global bound.
                self.done = true;
                let seg = MajorantSegment {
                    t_min: t_start,
                    t_max: self.t_end,
                    max_density: self.grid.max,
                };
                return (self.t_end > t_start).then_some(seg);
            }
            self.steps_left -= 1;
            let value =
                self.grid.cell(self.cell[0] as i64, self.cell[1] as i64, self.cell[2] as i64);
            // Find the nearest cell face ahead.
            let mut t_next = self.t_end;
            let mut axis = None;
            for a in 0..3 {
                if self.step[a] == 0 {
                    continue;
                }
                let m = self.grid.res[a] as f32;
                let face = (self.cell[a] + (self.step[a] > 0) as i32) as f32 / m;
                let tc = (face - self.o[a]) / self.d[a];
                if tc < t_next {
                    t_next = tc;
                    axis = Some(a);
                }
            }
            let mut t_stop = t_next.max(t_start);
            match axis {
                None => self.done = true, // the segment reaches t_end
                Some(a) => {
                    self.cell[a] += self.step[a];
                    if self.cell[a] < 0 || self.cell[a] >= self.grid.res[a] as i32 {
                        // Left the grid: rounding aside, this is t_end. Extend so the
                        // segments cover the overlap exactly.
                        self.done = true;
                        t_stop = self.t_end;
                    }
                }
            }
            self.t = t_stop;
            if t_stop > t_start {
                return Some(MajorantSegment { t_min: t_start, t_max: t_stop, max_density: value });
            }
            // Zero-length piece (edge/corner crossing or a start cell off by rounding): skip.
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::media::grid::grid_optical_depth_reference;
    use crate::sampling::Pcg32;
    use proptest::prelude::*;

    /// A density grid of i.i.d. uniform voxels: the worst case for footprint bounds.
    fn noise_grid(res: [u32; 3], seed: u64) -> DensityGrid {
        let mut rng = Pcg32::new(seed, 2);
        let n = (res[0] * res[1] * res[2]) as usize;
        DensityGrid::new(res[0], res[1], res[2], (0..n).map(|_| rng.next_f32()).collect())
            .expect("valid")
    }

    /// Random rays of every kind: inside/outside/on-face origins, axis-parallel directions with
    /// ±0 components, non-unit lengths, finite or infinite ranges.
    fn random_ray(rng: &mut Pcg32) -> (Vec3, Vec3, f32, f32) {
        let mut o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 3.0 - Vec3::ONE;
        match rng.next_u32() % 4 {
            0 => o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()), // inside
            1 => o[(rng.next_u32() % 3) as usize] = (rng.next_u32() % 2) as f32, // on a face
            2 => o[(rng.next_u32() % 3) as usize] = (rng.next_u32() % 9) as f32 / 8.0, // on cell planes
            _ => {}
        }
        let mut d = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5);
        for a in 0..3 {
            match rng.next_u32() % 5 {
                0 => d[a] = 0.0,
                1 => d[a] = -0.0,
                _ => {}
            }
        }
        d *= 10f32.powf(2.0 * rng.next_f32() - 1.0);
        let t0 = if rng.next_u32().is_multiple_of(2) { 0.0 } else { 5.0 * rng.next_f32() - 2.5 };
        let t1 = if rng.next_u32().is_multiple_of(3) {
            f32::INFINITY
        } else {
            t0 + 5.0 * rng.next_f32()
        };
        (o, d, t0, t1)
    }

    fn check_cover(segs: &[MajorantSegment], o: Vec3, d: Vec3, t0: f32, t1: f32, ctx: &str) {
        match unit_cube_overlap(o, d, t0, t1) {
            None => assert!(segs.is_empty(), "{ctx}: segments for a missed cube: {segs:?}"),
            Some((lo, hi)) => {
                assert!(!segs.is_empty(), "{ctx}: no segments for overlap [{lo}, {hi}]");
                assert_eq!(segs[0].t_min, lo, "{ctx}: first segment starts at entry");
                assert_eq!(segs[segs.len() - 1].t_max, hi, "{ctx}: last segment ends at exit");
                for w in segs.windows(2) {
                    assert_eq!(w[0].t_max, w[1].t_min, "{ctx}: gap/overlap between {w:?}");
                }
                for s in segs {
                    assert!(s.t_min < s.t_max, "{ctx}: empty segment {s:?}");
                    assert!(
                        s.max_density.is_finite() && s.max_density >= 0.0,
                        "{ctx}: bad majorant {s:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn segments_cover_exactly_the_cube_overlap() {
        let grid = MajorantGrid::build(&noise_grid([8, 8, 8], 1), [8, 5, 3]);
        let mut rng = Pcg32::new(99, 7);
        for case in 0..20000 {
            let (o, d, t0, t1) = random_ray(&mut rng);
            let segs: Vec<_> = grid.segments(o, d, t0, t1).collect();
            check_cover(&segs, o, d, t0, t1, &format!("case {case}: o {o} d {d} [{t0}, {t1}]"));
            assert!(
                segs.len() <= 8 + 5 + 3 + 4,
                "case {case}: {} segments exceed the cap",
                segs.len()
            );
        }
    }

    #[test]
    fn majorant_cells_bound_density_in_their_box() {
        // Resolutions that do not divide each other put cell faces at arbitrary voxel
        // offsets, including exactly on voxel centres (20 voxels / 8 cells: face at 2.5·k).
        for (res, mres) in
            [([20, 20, 20], [8, 8, 8]), ([7, 13, 5], [3, 16, 5]), ([1, 1, 1], [4, 4, 4])]
        {
            let g = noise_grid(res, 5);
            let maj = MajorantGrid::build(&g, mres);
            let mut rng = Pcg32::new(3, 1);
            for _ in 0..200_000 {
                let c = [0, 1, 2].map(|a| (rng.next_u32() % mres[a]) as i64);
                // Points inside the closed cell box, biased towards faces.
                let p = Vec3::from_array([0, 1, 2].map(|a| {
                    let u = match rng.next_u32() % 4 {
                        0 => 0.0,
                        1 => 1.0,
                        _ => rng.next_f32(),
                    };
                    ((c[a] as f32 + u) / mres[a] as f32).min(1.0)
                }));
                let v = g.density(p);
                let bound = maj.cell(c[0], c[1], c[2]);
                assert!(
                    v <= bound,
                    "res {res:?}/{mres:?}: density {v} at {p} > cell {c:?} bound {bound}"
                );
            }
        }
    }

    #[test]
    fn densities_along_segments_stay_below_majorant() {
        let cloud = DensityGrid::procedural_cloud(40, 3);
        let noise = noise_grid([24, 17, 9], 8);
        for g in [&cloud, &noise] {
            for maj in [MajorantGrid::from_grid(g), MajorantGrid::build(g, [5, 7, 11])] {
                let mut rng = Pcg32::new(17, 5);
                for case in 0..3000 {
                    let (o, d, t0, t1) = random_ray(&mut rng);
                    for s in maj.segments(o, d, t0, t1) {
                        let n = 32;
                        for i in 0..=n + 1 {
                            // Both ends exactly, plus n interior midpoints.
                            let t = match i {
                                0 => s.t_min,
                                1 => s.t_max,
                                _ => {
                                    s.t_min
                                        + (s.t_max - s.t_min) * ((i - 2) as f32 + 0.5) / n as f32
                                }
                            };
                            if !t.is_finite() {
                                continue;
                            }
                            let v = g.density(o + t * d);
                            assert!(
                                v <= s.max_density,
                                "case {case}: density {v} at t {t} > majorant {s:?}; o {o} d {d}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn dda_cells_match_brute_force_sampling() {
        // Unique value per cell identifies which cell a segment belongs to.
        let m = [6u32, 4, 5];
        let values: Vec<f32> = (0..m[0] * m[1] * m[2]).map(|i| i as f32 + 1.0).collect();
        let maj = MajorantGrid::from_cells(m, values).expect("valid cells");
        let cell_of = |p: Vec3| {
            let c =
                [0, 1, 2].map(|a| ((p[a] * m[a] as f32).floor() as i64).clamp(0, m[a] as i64 - 1));
            maj.cell(c[0], c[1], c[2])
        };
        // Distance (in cell units) from p to the nearest interior cell face on any axis.
        let face_dist = |p: Vec3| {
            (0..3)
                .map(|a| {
                    let x = p[a] * m[a] as f32;
                    (x - x.round()).abs()
                })
                .fold(f32::INFINITY, f32::min)
        };
        let mut rng = Pcg32::new(4242, 1);
        let mut checked = 0usize;
        for case in 0..5000 {
            let (o, d, t0, t1) = random_ray(&mut rng);
            let segs: Vec<_> = maj.segments(o, d, t0, t1).collect();
            let Some((lo, hi)) = unit_cube_overlap(o, d, t0, t1) else { continue };
            if !hi.is_finite() {
                continue; // d = 0: a single segment, checked by the cover test
            }
            // Brute force: 2000 points along the overlap; each must lie in its segment's cell,
            // unless it is within 1e-4 cell of a face, where rounding may pick either side.
            for i in 0..2000 {
                let t = lo + (hi - lo) * (i as f32 + 0.5) / 2000.0;
                let p = o + t * d;
                if face_dist(p) < 1e-4 {
                    continue;
                }
                let seg = segs.iter().find(|s| s.t_min <= t && t <= s.t_max).expect("t covered");
                assert_eq!(
                    seg.max_density,
                    cell_of(p),
                    "case {case}: t {t} p {p} in wrong cell; o {o} d {d}"
                );
                checked += 1;
            }
            // No segment is mislabelled either (catches extra cells brute force jumps over).
            for s in &segs {
                let tm = 0.5 * (s.t_min + s.t_max);
                let p = o + tm * d;
                if face_dist(p) >= 1e-4 {
                    assert_eq!(s.max_density, cell_of(p), "case {case}: segment {s:?} mislabelled");
                }
            }
        }
        assert!(checked > 1_000_000, "brute force covered too few points: {checked}");
    }

    #[test]
    fn axis_parallel_rays_on_faces_and_edges() {
        let maj = MajorantGrid::build(&noise_grid([8, 8, 8], 2), [4, 4, 4]);
        let cases = [
            (Vec3::new(0.25, 0.5, -1.0), Vec3::new(0.0, 0.0, 1.0)), // on a cell plane
            (Vec3::new(0.25, 0.5, 2.0), Vec3::new(-0.0, 0.0, -1.0)), // -0 component
            (Vec3::new(0.0, 0.0, -1.0), Vec3::Z),                   // along a cube edge
            (Vec3::new(1.0, 1.0, 0.5), Vec3::new(0.0, -0.0, -3.0)), // on the far edge, inside
            (Vec3::new(-1.0, -1.0, -1.0), Vec3::ONE),               // through the diagonal
            (Vec3::new(0.5, 0.5, 0.5), Vec3::ZERO),                 // zero direction
        ];
        for (o, d) in cases {
            for (t0, t1) in [(0.0, f32::INFINITY), (0.0, 1.7), (-10.0, 10.0)] {
                let segs: Vec<_> = maj.segments(o, d, t0, t1).collect();
                check_cover(&segs, o, d, t0, t1, &format!("o {o} d {d} [{t0}, {t1}]"));
            }
        }
        let segs: Vec<_> =
            maj.segments(Vec3::new(0.25, 0.5, -1.0), Vec3::Z, 0.0, f32::INFINITY).collect();
        assert_eq!(segs.len(), 4, "four cells along z: {segs:?}");
        let miss: Vec<_> =
            maj.segments(Vec3::new(1.5, 0.5, 0.5), Vec3::Y, 0.0, f32::INFINITY).collect();
        assert!(miss.is_empty(), "parallel outside misses");
    }

    #[test]
    fn majorant_optical_depth_bounds_reference() {
        let g = DensityGrid::procedural_cloud(32, 11);
        let maj = MajorantGrid::from_grid(&g);
        let mut rng = Pcg32::new(8, 8);
        for case in 0..300 {
            let (o, d, t0, t1) = random_ray(&mut rng);
            // Zero-majorant segments contribute 0 even when infinite (never form 0·∞, §7 hazard 1).
            let bound: f64 = maj
                .segments(o, d, t0, t1)
                .filter(|s| s.max_density > 0.0)
                .map(|s| s.max_density as f64 * (s.t_max - s.t_min) as f64)
                .sum();
            let reference = grid_optical_depth_reference(&g, o, d, t0, t1, 4000);
            // The bound holds pointwise, so it holds for the midpoint sum exactly (up to the
            // f64 sum order: 1e-9 relative).
            assert!(
                reference <= bound * (1.0 + 1e-9) + 1e-12,
                "case {case}: τ {reference} > majorant τ {bound}"
            );
        }
    }

    #[test]
    fn from_cells_validates() {
        assert!(MajorantGrid::from_cells([0, 1, 1], vec![]).is_err(), "zero axis");
        assert!(MajorantGrid::from_cells([2, 1, 1], vec![1.0]).is_err(), "length");
        let m = MajorantGrid::from_cells([2, 1, 1], vec![f32::NAN, f32::INFINITY]).expect("valid");
        assert_eq!((m.cell(0, 0, 0), m.cell(1, 0, 0)), (0.0, f32::MAX), "sanitised");
        assert_eq!(
            MajorantGrid::from_grid(&noise_grid([40, 3, 16], 1)).resolution(),
            [16, 3, 16],
            "default res"
        );
    }

    fn wild_f32() -> impl Strategy<Value = f32> {
        prop_oneof![
            proptest::num::f32::ANY,
            -2.0f32..3.0,
            Just(0.0f32),
            Just(-0.0f32),
            Just(1.0f32),
            Just(f32::INFINITY),
            Just(f32::NEG_INFINITY),
            Just(1e-30f32),
            Just(1e30f32),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]
        #[test]
        fn dda_terminates_on_any_input(
            o in proptest::array::uniform3(wild_f32()),
            d in proptest::array::uniform3(wild_f32()),
            t0 in wild_f32(),
            t1 in wild_f32(),
        ) {
            let maj = MajorantGrid::build(&noise_grid([4, 4, 4], 3), [4, 3, 2]);
            let (o, d) = (Vec3::from_array(o), Vec3::from_array(d));
            let mut last = f32::NEG_INFINITY;
            let mut n = 0;
            // take() guards the test itself; the iterator's own cap is Σm + 4 = 13.
            for s in maj.segments(o, d, t0, t1).take(100) {
                n += 1;
                prop_assert!(s.t_min < s.t_max, "empty segment {:?}", s);
                prop_assert!(s.t_min >= last, "out of order {:?} after {}", s, last);
                prop_assert!(s.max_density.is_finite() && s.max_density >= 0.0, "bad majorant {:?}", s);
                last = s.t_max;
            }
            prop_assert!(n <= 13, "{} segments exceed the step cap", n);
        }
    }
}
