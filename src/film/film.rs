//! [`Film`]: per-pixel accumulation of CIE XYZ samples in `f64`, with the luminance moments
//! Σ Y and Σ Y² for variance / standard-error estimates, and a count of rejected samples.
//!
//! XYZ follows the spectral module's convention (`XYZ = ∫ L x̄ȳz̄ dλ / ∫ ȳ dλ`, units of the
//! radiance, W·m⁻²·sr⁻¹·nm⁻¹). Each sample has weight 1 (box filter per pixel); the pixel
//! value is the sample mean.

use glam::Vec3;
use thiserror::Error;

use crate::spectral::xyz_to_linear_srgb;

/// Relative tolerance for negative XYZ components: a sample whose most negative component
/// is below `−NEGATIVE_TOLERANCE · max(|X|, |Y|, |Z|)` is rejected; smaller negatives are
/// f32 round-off (XYZ of a non-negative spectrum is non-negative because the CMFs are) and
/// are clamped to 0.
pub const NEGATIVE_TOLERANCE: f32 = 1e-6;

/// Accumulated samples of one pixel.
///
/// Rejected samples (non-finite, or negative beyond [`NEGATIVE_TOLERANCE`]) are counted in
/// [`Pixel::bad_samples`] and *still count as a sample of value zero*: the estimator's
/// denominator stays the number of samples drawn, so rejection biases the pixel darker by
/// exactly the rejected fraction instead of silently reweighting the remaining samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pixel {
    /// Σ X, Σ Y, Σ Z (Σ Y is also the first luminance moment).
    sum_xyz: [f64; 3],
    /// Σ Y².
    sum_y2: f64,
    /// Samples drawn (accepted + rejected).
    n: u64,
    /// Rejected samples.
    bad: u64,
    /// Σ Y over the first `split_n / 2` and over the first `split_n` samples: the two
    /// halves of the last power-of-two prefix, for [`Pixel::mean_y_split_variance`].
    split_y: [f64; 2],
    /// Samples in the last power-of-two prefix (the largest power of two ≤ n; 0 before the
    /// first sample; for merged pixels, the sum over the merged ones).
    split_n: u64,
    /// Σ α, the coverage of every sample drawn (rejected ones too: a rejected colour is not
    /// a hole in the geometry). f64 like the colour sums, added in sample order, so it is
    /// bit-identical whatever the thread count. With it a pixel is 80 bytes (72 without).
    sum_alpha: f64,
}

impl Pixel {
    /// Add one sample's XYZ. Non-finite samples, and samples with a component below
    /// `−NEGATIVE_TOLERANCE · max |component|` (in particular any clearly negative Y), are
    /// rejected: counted as bad and as a zero-valued sample.
    #[inline]
    pub fn add_sample(&mut self, xyz: Vec3) {
        self.add_sample_with_alpha(xyz, 1.0);
    }

    /// Add one sample's XYZ (as [`Pixel::add_sample`]) and its coverage α, in [0, 1]
    /// (clamped; a non-finite α counts as 1, opaque).
    #[inline]
    pub fn add_sample_with_alpha(&mut self, xyz: Vec3, alpha: f32) {
        self.sum_alpha += if alpha.is_finite() { alpha.clamp(0.0, 1.0) as f64 } else { 1.0 };
        self.n += 1;
        let max_abs = xyz.abs().max_element();
        if !xyz.is_finite() || xyz.min_element() < -NEGATIVE_TOLERANCE * max_abs {
            self.bad += 1;
        } else {
            let xyz = xyz.max(Vec3::ZERO);
            let y = xyz.y as f64;
            self.sum_xyz[0] += xyz.x as f64;
            self.sum_xyz[1] += y;
            self.sum_xyz[2] += xyz.z as f64;
            self.sum_y2 += y * y;
        }
        if self.n.is_power_of_two() {
            self.split_y = [self.split_y[1], self.sum_xyz[1]];
            self.split_n = self.n;
        }
    }

    /// Add all of `other`'s sums and counts (for merging films rendered separately).
    #[inline]
    pub fn merge(&mut self, other: &Pixel) {
        for k in 0..3 {
            self.sum_xyz[k] += other.sum_xyz[k];
        }
        self.sum_y2 += other.sum_y2;
        self.n += other.n;
        self.bad += other.bad;
        self.split_y[0] += other.split_y[0];
        self.split_y[1] += other.split_y[1];
        self.split_n += other.split_n;
        self.sum_alpha += other.sum_alpha;
    }

    /// Mean coverage α over the samples drawn, in [0, 1] (0 before the first sample).
    #[inline]
    pub fn mean_alpha(&self) -> f32 {
        if self.n == 0 { 0.0 } else { (self.sum_alpha / self.n as f64) as f32 }
    }

    /// Samples drawn, including rejected ones.
    #[inline]
    pub fn sample_count(&self) -> u64 {
        self.n
    }

    /// Rejected samples.
    #[inline]
    pub fn bad_samples(&self) -> u64 {
        self.bad
    }

    /// Mean XYZ (zero before the first sample).
    #[inline]
    pub fn mean_xyz(&self) -> Vec3 {
        if self.n == 0 {
            return Vec3::ZERO;
        }
        let n = self.n as f64;
        Vec3::new(
            (self.sum_xyz[0] / n) as f32,
            (self.sum_xyz[1] / n) as f32,
            (self.sum_xyz[2] / n) as f32,
        )
    }

    /// Σ Y over accepted samples.
    #[inline]
    pub fn sum_y(&self) -> f64 {
        self.sum_xyz[1]
    }

    /// Σ Y² over accepted samples.
    #[inline]
    pub fn sum_y2(&self) -> f64 {
        self.sum_y2
    }

    /// Mean luminance Ȳ = Σ Y / n (0 before the first sample).
    #[inline]
    pub fn mean_y(&self) -> f64 {
        if self.n == 0 { 0.0 } else { self.sum_xyz[1] / self.n as f64 }
    }

    /// Unbiased estimate of Var\[Ȳ\], the variance of the pixel's mean luminance:
    /// `s² / n` with the sample variance `s² = (Σ Y² − n Ȳ²) / (n − 1)`; `None` for n < 2.
    #[inline]
    pub fn mean_y_variance(&self) -> Option<f64> {
        if self.n < 2 {
            return None;
        }
        let n = self.n as f64;
        let mean = self.sum_xyz[1] / n;
        let s2 = ((self.sum_y2 - n * mean * mean) / (n - 1.0)).max(0.0);
        Some(s2 / n)
    }
}

impl Pixel {
    /// Split-half estimate of Var(Ȳ), the variance of the pixel's mean luminance, that
    /// does not assume the samples independent: with `P` the largest power of two ≤ n
    /// and `Ā`, `B̄` the mean luminances of samples `0..P/2` and `P/2..P` (each an aligned
    /// block of the sampler's Owen-scrambled Sobol sequence, so each a randomised net),
    /// `(Ā − B̄)²/4 · P/n`: `(Ā − B̄)²/4` estimates the variance of the P-sample mean, and
    /// `P/n` carries it to n samples at the Monte Carlo rate. `None` for n < 2 (or `P` < 2).
    ///
    /// Unlike [`Pixel::mean_y_variance`] it sees the variance reduction of stratified
    /// points: both halves are nets, so their difference shrinks as fast as the mean's
    /// error does. It errs high by `V(P/2)/V(P) − 1` where the halves' errors are
    /// negatively correlated (`2^α − 1` for an error variance falling as `P^−α`: 1 for
    /// independent samples, 1.8 at α = 1.5), less than the per-sample variance's `n^(α−1)`.
    /// Its own spread is that of one squared difference (χ² with 1 degree of freedom): use
    /// it averaged over many pixels (see [`super::error`]).
    #[inline]
    pub fn mean_y_split_variance(&self) -> Option<f64> {
        if self.split_n < 2 || self.n < self.split_n {
            return None;
        }
        let half = 0.5 * self.split_n as f64;
        let a = self.split_y[0] / half;
        let b = (self.split_y[1] - self.split_y[0]) / half;
        Some(0.25 * (a - b) * (a - b) * self.split_n as f64 / self.n as f64)
    }
}

/// Error from combining films.
#[derive(Debug, Error, Clone, Copy, PartialEq, Eq)]
pub enum FilmError {
    /// The films have different resolutions.
    #[error("film size mismatch: {expected:?} vs {found:?}")]
    SizeMismatch {
        /// (width, height) of the receiving film.
        expected: (u32, u32),
        /// (width, height) of the other film.
        found: (u32, u32),
    },
}

/// A width × height grid of [`Pixel`]s, row-major with row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    pixels: Vec<Pixel>,
}

impl Film {
    /// An empty film of `width` × `height` pixels (either may be 0).
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Self { width, height, pixels: vec![Pixel::default(); n] }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// All pixels, row-major, row 0 = top; `pixels_mut().par_chunks_mut(width)` gives rows.
    pub fn pixels_mut(&mut self) -> &mut [Pixel] {
        &mut self.pixels
    }

    /// All pixels, row-major, row 0 = top.
    pub fn pixels(&self) -> &[Pixel] {
        &self.pixels
    }

    /// The pixel at column `x`, row `y` (row 0 = top); `None` outside the film.
    pub fn pixel(&self, x: u32, y: u32) -> Option<&Pixel> {
        (x < self.width && y < self.height)
            .then(|| &self.pixels[y as usize * self.width as usize + x as usize])
    }

    /// Mean XYZ of pixel (`x`, `y`); zero outside the film or before any sample.
    pub fn xyz(&self, x: u32, y: u32) -> Vec3 {
        self.pixel(x, y).map_or(Vec3::ZERO, Pixel::mean_xyz)
    }

    /// Total rejected samples over all pixels.
    pub fn bad_samples(&self) -> u64 {
        self.pixels.iter().map(|p| p.bad).sum()
    }

    /// Total samples drawn over all pixels.
    pub fn sample_count(&self) -> u64 {
        self.pixels.iter().map(|p| p.n).sum()
    }

    /// Mean of every pixel converted to linear Rec. 709 / sRGB (row-major). This is what the
    /// EXR stores: no exposure, tone mapping or clipping (out-of-gamut colours stay negative).
    pub fn to_linear_srgb(&self) -> Vec<Vec3> {
        self.pixels.iter().map(|p| xyz_to_linear_srgb(p.mean_xyz())).collect()
    }

    /// Mean coverage α of every pixel (row-major), in [0, 1]: the EXR's `A` channel with
    /// `--transparent` (the colour is then premultiplied by it).
    pub fn alpha(&self) -> Vec<f32> {
        self.pixels.iter().map(Pixel::mean_alpha).collect()
    }

    /// Add `other`'s samples to this film; both must have the same size.
    pub fn merge(&mut self, other: &Film) -> Result<(), FilmError> {
        if (self.width, self.height) != (other.width, other.height) {
            return Err(FilmError::SizeMismatch {
                expected: (self.width, self.height),
                found: (other.width, other.height),
            });
        }
        for (a, b) in self.pixels.iter_mut().zip(&other.pixels) {
            a.merge(b);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn film_rejects_bad_samples_and_counts_them() {
        let mut f = Film::new(2, 1);
        let p = &mut f.pixels_mut()[0];
        p.add_sample(Vec3::new(1.0, 2.0, 3.0));
        p.add_sample(Vec3::new(f32::NAN, 1.0, 1.0));
        p.add_sample(Vec3::new(1.0, f32::INFINITY, 1.0));
        p.add_sample(Vec3::new(0.5, -0.1, 0.5));
        p.add_sample(Vec3::new(3.0, 2.0, 1.0));
        // Tiny negative round-off (−1e-8 vs max 1) is accepted and clamped.
        p.add_sample(Vec3::new(1.0, 1.0, -1e-8));
        assert_eq!(p.bad_samples(), 3, "NaN, Inf and negative-Y samples rejected");
        assert_eq!(p.sample_count(), 6, "rejected samples still count in n");
        let mean = f.xyz(0, 0);
        // Rejected samples count as zero: mean = (1+3+1, 2+2+1, 3+1+0)/6, exact in f64.
        let want = Vec3::new(5.0, 5.0, 4.0) / 6.0;
        assert!((mean - want).abs().max_element() < 1e-6, "mean {mean}, want {want}");
        assert_eq!(f.bad_samples(), 3, "film total bad samples");
        assert_eq!(f.xyz(1, 0), Vec3::ZERO, "unsampled pixel is black");
        assert_eq!(f.xyz(5, 5), Vec3::ZERO, "out-of-bounds pixel is black, no panic");
    }

    #[test]
    fn film_is_row_major_top_down_and_converts_to_srgb() {
        let mut f = Film::new(3, 2);
        f.pixels_mut()[3 + 1].add_sample(Vec3::new(0.9505, 1.0, 1.089));
        assert_eq!(f.xyz(1, 1).y, 1.0, "index y·w + x holds pixel (1, 1)");
        let rgb = f.to_linear_srgb();
        assert_eq!(rgb.len(), 6, "one colour per pixel");
        // D65 white XYZ (4-decimal print) → (1, 1, 1) within its rounding (~1e-3).
        assert!((rgb[4] - Vec3::ONE).abs().max_element() < 1e-3, "white → {}", rgb[4]);
        assert_eq!(rgb[0], Vec3::ZERO, "unsampled pixel");
    }

    #[test]
    fn variance_and_relative_error_match_closed_form() {
        // Each pixel gets Y = 1, 1, 3, 3, n = 4: Ȳ = 2, s² = 4/3, Var[Ȳ] = 1/3; split
        // halves' means 1 and 3: split-half variance (1 − 3)²/4 = 1.
        let mut f = Film::new(2, 2);
        for p in f.pixels_mut() {
            for k in 0..4 {
                let y = if k < 2 { 1.0 } else { 3.0 };
                p.add_sample(Vec3::new(y, y, y));
            }
        }
        let v = f.pixels()[0].mean_y_variance();
        // f64 sums of small integers: exact up to 1e-12.
        assert!(v.is_some_and(|v| (v - 1.0 / 3.0).abs() < 1e-12), "Var[Ȳ] = {v:?}, want 1/3");
        let vs = f.pixels()[0].mean_y_split_variance();
        assert!(vs.is_some_and(|v| (v - 1.0).abs() < 1e-12), "split-half {vs:?}, want 1");
        let rel = f.relative_error_estimate();
        // Every pixel has m = 2 = the key k: E² = 1 / (2² + 2²).
        let want = (1.0f64 / 8.0).sqrt();
        assert!((rel - want).abs() < 1e-12, "relative error {rel}, want {want}");
        assert_eq!(Film::new(1, 1).relative_error_estimate(), f64::INFINITY, "no samples → ∞");
    }

    #[test]
    fn alpha_is_the_mean_coverage_and_guards_bad_values() {
        let mut f = Film::new(2, 1);
        let p = &mut f.pixels_mut()[0];
        p.add_sample_with_alpha(Vec3::ONE, 1.0);
        p.add_sample_with_alpha(Vec3::ONE, 0.0);
        p.add_sample_with_alpha(Vec3::ONE, 0.25);
        p.add_sample_with_alpha(Vec3::splat(f32::NAN), 0.75);
        p.add_sample_with_alpha(Vec3::ONE, 2.0);
        p.add_sample_with_alpha(Vec3::ONE, f32::NAN);
        // (1 + 0 + 0.25 + 0.75 + 1 (clamped) + 1 (NaN → opaque)) / 6, exact in f64.
        assert_eq!(f.alpha(), vec![(4.0_f64 / 6.0) as f32, 0.0], "mean α; unsampled pixel 0");
        let mut g = Film::new(1, 1);
        g.pixels_mut()[0].add_sample(Vec3::ONE);
        assert_eq!(g.alpha(), vec![1.0], "add_sample is opaque");
    }

    #[test]
    fn merge_sums_samples_and_checks_size() {
        let mut a = Film::new(1, 1);
        let mut b = Film::new(1, 1);
        a.pixels_mut()[0].add_sample(Vec3::splat(1.0));
        b.pixels_mut()[0].add_sample(Vec3::splat(3.0));
        b.pixels_mut()[0].add_sample(Vec3::splat(f32::NAN));
        assert_eq!(a.merge(&b), Ok(()), "same-size merge");
        assert_eq!(a.sample_count(), 3, "merged sample count");
        assert_eq!(a.bad_samples(), 1, "merged bad count");
        // (1 + 3 + 0) / 3, f32 rounding.
        assert!((a.xyz(0, 0).y - 4.0 / 3.0).abs() < 1e-6, "merged mean {}", a.xyz(0, 0));
        let err = a.merge(&Film::new(2, 1));
        assert_eq!(
            err,
            Err(FilmError::SizeMismatch { expected: (1, 1), found: (2, 1) }),
            "size mismatch"
        );
    }
}
