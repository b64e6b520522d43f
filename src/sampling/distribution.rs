//! Tabulated distributions: piecewise-constant 1D ([`Distribution1D`]) and 2D
//! marginal/conditional ([`Distribution2D`]) densities on `[0,1)` and `[0,1)²`, sampled by
//! CDF inversion (PBR 4e §A.4.1 and §A.4.5, "Piecewise-Constant 1D/2D Distributions").
//!
//! Used for light selection by power (discrete sampling) and for importance sampling
//! tabulated environments such as the sky (2D). Construction allocates; sampling, pdf and
//! inversion do not. Weights that are negative, NaN or infinite are treated as 0; an all-zero
//! table samples uniformly (documented per item). No function panics.

use glam::Vec2;

use super::warp::ONE_MINUS_EPSILON;

/// Clamp into `[0, 1)`; NaN → 0.
#[inline]
fn clamp_unit(u: f32) -> f32 {
    if u > 0.0 { u.min(ONE_MINUS_EPSILON) } else { 0.0 }
}

/// Piecewise-constant density on `[0, 1)` with `n` equal cells of width `1/n`, or equivalently
/// a discrete distribution over `n` indices with probabilities ∝ the weights.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1D {
    /// Sanitised weights (≥ 0, finite); all ones if every input weight was zero.
    func: Vec<f32>,
    /// `cdf[i] = Σ_{j<i} func[j] / Σ func`, `cdf[0] = 0`, `cdf[n] = 1`; length `n + 1`.
    cdf: Vec<f32>,
    /// `Σ func / n` for `func` as used for sampling (so `pdf(x) = func[i] / func_int`).
    func_int: f32,
    /// `Σ func` (f32 of the f64 sum) for `pmf`.
    func_sum: f32,
    /// Integral of the *sanitised input* weights over `[0,1)` (0 when all were zero).
    integral: f32,
}

impl Distribution1D {
    /// Build from weights (any length; non-finite or negative entries count as 0). If all are
    /// zero the distribution is uniform (but [`Self::integral`] reports 0). An empty slice
    /// gives an empty distribution: `len() == 0`, every pdf/pmf is 0 and sampling returns
    /// `x = 0`, index 0 with pdf 0 — callers should check [`Self::is_empty`].
    pub fn new(weights: &[f32]) -> Self {
        let n = weights.len();
        let mut func: Vec<f32> =
            weights.iter().map(|&w| if w.is_finite() && w > 0.0 { w } else { 0.0 }).collect();
        // Sum in f64 so the CDF of long tables (sky: 10^5 cells) stays monotone and accurate.
        let mut sum: f64 = func.iter().map(|&w| w as f64).sum();
        let integral = if n > 0 { (sum / n as f64) as f32 } else { 0.0 };
        if n > 0 && !(sum > 0.0 && sum.is_finite()) {
            func.iter_mut().for_each(|w| *w = 1.0);
            sum = n as f64;
        }
        let mut cdf = Vec::with_capacity(n + 1);
        cdf.push(0.0f32);
        let mut acc = 0.0f64;
        for &w in &func {
            acc += w as f64;
            cdf.push((acc / sum) as f32);
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        Self {
            func,
            cdf,
            func_int: if n > 0 { (sum / n as f64) as f32 } else { 0.0 },
            func_sum: sum as f32,
            integral,
        }
    }

    /// Number of cells / indices.
    #[inline]
    pub fn len(&self) -> usize {
        self.func.len()
    }

    /// True when built from an empty slice.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    /// `∫₀¹ f(x) dx` of the sanitised input weights (mean weight); 0 when all were zero.
    #[inline]
    pub fn integral(&self) -> f32 {
        self.integral
    }

    /// Index of the cell containing `u` in CDF space: the `i` with `cdf[i] ≤ u < cdf[i+1]`
    /// (never a zero-width cell, because `u < 1 = cdf[n]`).
    #[inline]
    fn find_cell(&self, u: f32) -> usize {
        let n = self.func.len();
        self.cdf.partition_point(|&c| c <= u).saturating_sub(1).min(n.saturating_sub(1))
    }

    /// Sample the continuous density with `u ∈ [0,1)`: returns `(x, pdf, index)` with `x` in
    /// `[0, 1)`, `pdf(x)` (per unit length) and the cell index containing `x`.
    #[inline]
    pub fn sample_continuous(&self, u: f32) -> (f32, f32, usize) {
        if self.is_empty() {
            return (0.0, 0.0, 0);
        }
        let u = clamp_unit(u);
        let i = self.find_cell(u);
        let (c0, c1) = (self.cdf[i], self.cdf[i + 1]);
        let du = if c1 > c0 { ((u - c0) / (c1 - c0)).clamp(0.0, 1.0) } else { 0.0 };
        let n = self.func.len() as f32;
        let mut x = ((i as f32 + du) / n).min(ONE_MINUS_EPSILON);
        // Rounding in (i + du)/n can push x across a cell edge (possibly into a zero-weight
        // neighbour); nudge it back by ulps so that `pdf(x)` (which recomputes the cell as
        // ⌊x·n⌋) agrees with the chosen cell. Bounded: a few ulps always suffice.
        for _ in 0..8 {
            let cell = (x * n) as usize;
            if cell > i {
                x = x.next_down();
            } else if cell < i {
                x = x.next_up();
            } else {
                break;
            }
        }
        (x, self.pdf_of_cell(i), i)
    }

    /// Sample an index with probability [`Self::pmf`]: returns `(index, pmf, u_remapped)`
    /// where `u_remapped ∈ [0,1)` is the position of `u` within the chosen CDF step, reusable
    /// as a fresh uniform number.
    #[inline]
    pub fn sample_discrete(&self, u: f32) -> (usize, f32, f32) {
        if self.is_empty() {
            return (0, 0.0, 0.0);
        }
        let u = clamp_unit(u);
        let i = self.find_cell(u);
        let (c0, c1) = (self.cdf[i], self.cdf[i + 1]);
        let du = if c1 > c0 { clamp_unit((u - c0) / (c1 - c0)) } else { 0.0 };
        (i, self.pmf(i), du)
    }

    #[inline]
    fn pdf_of_cell(&self, i: usize) -> f32 {
        match self.func.get(i) {
            Some(&f) if self.func_int > 0.0 => f / self.func_int,
            _ => 0.0,
        }
    }

    /// Probability of index `i` (0 when out of range).
    #[inline]
    pub fn pmf(&self, i: usize) -> f32 {
        match self.func.get(i) {
            Some(&f) if self.func_sum > 0.0 => f / self.func_sum,
            _ => 0.0,
        }
    }

    /// Density at `x ∈ [0,1)` per unit length (0 outside `[0, 1)` or for NaN).
    #[inline]
    pub fn pdf(&self, x: f32) -> f32 {
        if !(0.0..1.0).contains(&x) {
            return 0.0;
        }
        let i = ((x * self.func.len() as f32) as usize).min(self.func.len().saturating_sub(1));
        self.pdf_of_cell(i)
    }

    /// Inverse of [`Self::sample_continuous`]: the CDF at `x` (clamped into `[0, 1)`).
    #[inline]
    pub fn invert(&self, x: f32) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let n = self.func.len();
        let xn = clamp_unit(x) * n as f32;
        let i = (xn as usize).min(n - 1);
        let du = (xn - i as f32).clamp(0.0, 1.0);
        clamp_unit(self.cdf[i] + du * (self.cdf[i + 1] - self.cdf[i]))
    }
}

/// Piecewise-constant density on `[0,1)²` over a `width × height` grid, sampled as a marginal
/// over rows (y) and a conditional within the row (x) (PBR 4e §A.4.5). The pdf is per unit
/// area of `[0,1)²`; a caller mapping to the sphere (sky) divides by its Jacobian.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    /// One conditional distribution per row, each over `width` cells.
    conditional: Vec<Distribution1D>,
    /// Marginal over the `height` rows, weights = row integrals.
    marginal: Distribution1D,
}

impl Distribution2D {
    /// Build from row-major `weights[y * width + x]` (y = row index = the `v`/second
    /// coordinate). Missing entries (slice shorter than `width·height`) count as zero; extra
    /// ones are ignored; zero `width` or `height` is treated as 1. Rows that are all zero are
    /// sampled uniformly if they are ever selected (only possible when all rows are zero).
    pub fn new(weights: &[f32], width: usize, height: usize) -> Self {
        let (w, h) = (width.max(1), height.max(1));
        let mut row = vec![0.0f32; w];
        let conditional: Vec<Distribution1D> = (0..h)
            .map(|y| {
                for (x, r) in row.iter_mut().enumerate() {
                    *r = weights.get(y * w + x).copied().unwrap_or(0.0);
                }
                Distribution1D::new(&row)
            })
            .collect();
        let marginal_w: Vec<f32> = conditional.iter().map(|c| c.integral()).collect();
        Self { marginal: Distribution1D::new(&marginal_w), conditional }
    }

    /// Grid width (cells along x).
    #[inline]
    pub fn width(&self) -> usize {
        self.conditional.first().map_or(0, Distribution1D::len)
    }

    /// Grid height (rows along y).
    #[inline]
    pub fn height(&self) -> usize {
        self.conditional.len()
    }

    /// `∬ f` of the sanitised weights over `[0,1)²` (mean weight).
    #[inline]
    pub fn integral(&self) -> f32 {
        self.marginal.integral()
    }

    /// Sample a point of `[0,1)²` from `u ∈ [0,1)²`; returns `(p, pdf(p))`.
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (y, pdf_y, row) = self.marginal.sample_continuous(u.y);
        let (x, pdf_x, _) = self.conditional[row].sample_continuous(u.x);
        (Vec2::new(x, y), pdf_x * pdf_y)
    }

    /// Density at `p` per unit area (0 outside `[0,1)²`).
    #[inline]
    pub fn pdf(&self, p: Vec2) -> f32 {
        if !(0.0..1.0).contains(&p.y) {
            return 0.0;
        }
        let h = self.conditional.len();
        let row = ((p.y * h as f32) as usize).min(h - 1);
        self.marginal.pdf(p.y) * self.conditional[row].pdf(p.x)
    }

    /// Inverse of [`Self::sample`]: the `u` that maps to `p`.
    #[inline]
    pub fn invert(&self, p: Vec2) -> Vec2 {
        let h = self.conditional.len();
        let row = ((clamp_unit(p.y) * h as f32) as usize).min(h - 1);
        Vec2::new(self.conditional[row].invert(p.x), self.marginal.invert(p.y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pmf_matches_weights_and_sums_to_one() {
        let w = [1.0, 0.0, 3.0, f32::NAN, -2.0, 4.0];
        let d = Distribution1D::new(&w);
        let expect = [0.125, 0.0, 0.375, 0.0, 0.0, 0.5];
        for (i, &e) in expect.iter().enumerate() {
            // Exact binary fractions of a sum of 8: only f32 division rounding.
            assert!((d.pmf(i) - e).abs() < 1e-7, "pmf({i}) = {} want {e} for {w:?}", d.pmf(i));
        }
        assert_eq!(d.pmf(99), 0.0, "out-of-range pmf must be 0");
        assert!((d.integral() - 8.0 / 6.0).abs() < 1e-6, "integral {}", d.integral());
        // Zero-weight indices are never selected, even at CDF step edges.
        for k in 0..=1000 {
            let u = k as f32 / 1000.0;
            let (i, pmf, ur) = d.sample_discrete(u);
            assert!(pmf > 0.0, "u = {u} selected zero-weight index {i}");
            assert!((0.0..1.0).contains(&ur), "u = {u}: remapped {ur} not in [0,1)");
        }
    }

    #[test]
    fn all_zero_and_empty_are_safe() {
        let d = Distribution1D::new(&[0.0, 0.0, 0.0, 0.0]);
        assert_eq!(d.integral(), 0.0, "integral of zeros");
        assert!((d.pmf(2) - 0.25).abs() < 1e-7, "all-zero must be uniform, pmf {}", d.pmf(2));
        assert!((d.pdf(0.3) - 1.0).abs() < 1e-6, "all-zero pdf {}", d.pdf(0.3));
        let e = Distribution1D::new(&[]);
        assert!(e.is_empty(), "empty slice → empty distribution");
        assert_eq!(e.sample_continuous(0.5), (0.0, 0.0, 0), "empty continuous sample");
        assert_eq!(e.sample_discrete(0.5), (0, 0.0, 0.0), "empty discrete sample");
        assert_eq!(e.pdf(0.5), 0.0, "empty pdf");
        assert_eq!(e.invert(0.5), 0.0, "empty invert");
        let d2 = Distribution2D::new(&[], 0, 0);
        let (p, pdf) = d2.sample(Vec2::splat(0.5));
        assert!(p.is_finite() && pdf.is_finite(), "empty 2D sample {p:?} {pdf}");
        for u in [f32::NAN, -1.0, 1.0, 2.0] {
            let (x, pdf, i) = d.sample_continuous(u);
            assert!((0.0..1.0).contains(&x) && pdf.is_finite() && i < 4, "u = {u}");
        }
    }

    #[test]
    fn cell_edges_never_select_zero_weight_cells() {
        // u exactly on CDF steps next to zero-weight cells, for several table sizes whose
        // cell edges i/n are not representable in binary.
        for n in [3usize, 7, 10, 33, 1000] {
            let w: Vec<f32> =
                (0..n).map(|i| if i % 2 == 1 { 0.0 } else { 1.0 + i as f32 }).collect();
            let d = Distribution1D::new(&w);
            for i in 0..=n {
                let u = d.cdf[i];
                let (x, pdf, idx) = d.sample_continuous(u);
                assert!(
                    pdf > 0.0 && w[idx] > 0.0,
                    "n = {n}, u = cdf[{i}] = {u}: cell {idx}, pdf {pdf}"
                );
                assert_eq!(pdf, d.pdf(x), "n = {n}, u = {u}: pdf ≠ pdf(x = {x})");
                assert_eq!(
                    idx,
                    (x * n as f32) as usize,
                    "n = {n}, u = {u}: x = {x} not in cell {idx}"
                );
            }
        }
    }

    #[test]
    fn continuous_sample_invert_round_trip_and_pdf() {
        let d = Distribution1D::new(&[0.5, 2.0, 0.0, 1.0, 7.0]);
        for k in 0..997 {
            let u = (k as f32 + 0.5) / 997.0;
            let (x, pdf, i) = d.sample_continuous(u);
            assert!((0.0..1.0).contains(&x), "u = {u}: x = {x}");
            assert_eq!(pdf, d.pdf(x), "u = {u}: returned pdf ≠ pdf(x = {x})");
            assert_eq!(i, (x * 5.0) as usize, "u = {u}: index {i} vs x = {x}");
            assert!(pdf > 0.0, "u = {u} landed in zero cell, x = {x}");
            // f32 CDF arithmetic: a handful of ulps of 1.
            assert!((d.invert(x) - u).abs() < 1e-5, "u = {u} → x = {x} → {}", d.invert(x));
        }
    }

    #[test]
    fn distribution2d_sample_matches_pdf_and_inverts() {
        let (w, h) = (4, 3);
        let weights = [1.0, 2.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 5.0, 1.0, 1.0, 3.0];
        let d = Distribution2D::new(&weights, w, h);
        assert_eq!((d.width(), d.height()), (4, 3), "dimensions");
        for k in 0..400 {
            let u = Vec2::new(((k % 20) as f32 + 0.5) / 20.0, ((k / 20) as f32 + 0.5) / 20.0);
            let (p, pdf) = d.sample(u);
            // pdf products of f32 cell values: a couple of ulps.
            assert!((pdf - d.pdf(p)).abs() <= 1e-5 * pdf, "u = {u:?}: {pdf} vs {}", d.pdf(p));
            assert!(pdf > 0.0, "u = {u:?} sampled zero-pdf point {p:?}");
            let back = d.invert(p);
            // Two chained f32 CDF inversions: ~1e-5.
            assert!((back - u).abs().max_element() < 2e-5, "u = {u:?} → {p:?} → {back:?}");
        }
        // Row 1 is all zero: the pdf there must be exactly 0.
        assert_eq!(d.pdf(Vec2::new(0.5, 0.5)), 0.0, "zero row pdf");
        assert_eq!(d.pdf(Vec2::new(0.5, 1.5)), 0.0, "outside pdf");
    }
}
