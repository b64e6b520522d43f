//! The film's error estimate: one number a render can stop on (`--target-error`).
//!
//! # Definition
//!
//! For pixel p with mean luminance `m_p` and estimated variance of that mean `v_p`
//! ([`Pixel::mean_y_split_variance`], the split-half estimate):
//!
//! ```text
//! E² = mean over lit pixels of  min(t_p, t₉₉),   t_p = v_p / (b_p² + k²)
//!   b_p = mean of m over the lit pixels of p's 8×8 block      (BLOCK)
//!   k   = exp(mean over lit pixels of ln m_p)                  (the image's key)
//!   t₉₉ = the 99th percentile of the t_p                        (WINSOR)
//! ```
//!
//! *Lit* pixels are those that received any light (some non-zero sample); an empty
//! background is certain and does not dilute the mean. `k` is the image's log-average
//! luminance, the level automatic exposure maps to mid-grey. So a region brighter than the
//! key counts its error relative to its own brightness (a sun disc or a specular highlight
//! is judged as the tone map will show it, relative to itself), and a region darker than the
//! key counts its error relative to the key (noise in a shadow is judged as it shows on the
//! display, not relative to a near-zero value).
//!
//! The brightness `b_p` is a block mean rather than the pixel's own `m_p`: a pixel's mean
//! and its variance estimate come from the same samples and rise together (one bright
//! sample raises both), so dividing by the pixel's own mean would under-estimate the error
//! of skewed pixels, by a factor of 1.5 on the test room. An 8×8 block mean is 64 pixels of
//! samples, nearly free of that correlation, and still local.
//!
//! Robustness: the terms are winsorised at their 99th percentile ([`WINSOR`]): the noisiest
//! 1 % of lit pixels (sun-disc edges, fireflies, a highlight on glossy metal) count as much
//! as the 99th-percentile pixel, no more. A very bright region also raises its block's `b`
//! with it, so it is judged relative to its own brightness. The previous estimate,
//! `sqrt(mean v_p) / mean m_p` ([`rms_over_mean_error`]), let a few sun-disc pixels decide
//! it: 96 for a clean sky, 29 for a glass candle holder.
//!
//! # Why split halves, not the per-sample variance
//!
//! brume's samples are Owen-scrambled Sobol points, not independent ones: on smooth
//! integrands the error of their mean falls faster than 1/√n. The per-sample variance
//! `s²/n` ([`Pixel::mean_y_variance`]) assumes independence and so over-estimates the error
//! by a factor that grows with n: 1.6× at 16 spp and 1.9× at 64 spp on DamagedHelmet
//! under a sky, whose smooth, sky-lit metal is where stratification pays most. The split-half
//! estimate compares the means of the two halves of the last power-of-two prefix of each
//! pixel's samples; each half is an aligned block of the sequence, a randomised net, so the
//! difference of the halves shrinks with the stratification as the mean's error does. It
//! still errs high where the halves' errors are negatively correlated (see
//! [`Pixel::mean_y_split_variance`]), by a factor that does not grow with n. Its memory
//! cost: 24 bytes per pixel (two partial sums and a count), on top of the 48 of a
//! [`Pixel`]. Each pixel's term is one squared difference, very noisy alone (χ², 1 degree of
//! freedom) but averaged over the image; the measurement from two renders below has the same
//! per-pixel spread. The measured table is in `tests/error_estimate.rs`.
//!
//! [`measured_relative_error`] is the same quantity measured from two renders with
//! independent seeds (`(A_p − B_p)²/2` is an unbiased estimate of `v_p`), and
//! [`relative_error_against`] measures it against a converged reference; the validation
//! table in `docs/budgets.md` compares them.

use super::film::{Film, Pixel};

impl Film {
    /// The error estimate a render can stop on (`--target-error`): the RMS over lit
    /// pixels of each pixel's standard error relative to the larger of its own luminance and
    /// the image's log-average luminance; see this module for the definition and why a
    /// few very bright pixels cannot dominate it. Falls as 1/√spp. Returns `f64::INFINITY`
    /// when it cannot be estimated (no pixels, or a pixel with fewer than 2 samples) and 0
    /// for an image without light.
    pub fn relative_error_estimate(&self) -> f64 {
        relative_error_estimate(self)
    }
}

/// Side of the square blocks whose mean brightness `b_p` each pixel's error is relative to.
pub const BLOCK: usize = 8;

/// The error estimate of `film` (see the module docs). `f64::INFINITY` when it cannot be
/// estimated (no pixels, or a pixel with fewer than 2 samples); 0 for an image without any
/// light.
pub fn relative_error_estimate(film: &Film) -> f64 {
    let pixels = film.pixels();
    if pixels.is_empty() {
        return f64::INFINITY;
    }
    let mut m = Vec::with_capacity(pixels.len());
    let mut v = Vec::with_capacity(pixels.len());
    let mut lit = Vec::with_capacity(pixels.len());
    for p in pixels {
        let Some(var) = p.mean_y_split_variance() else { return f64::INFINITY };
        m.push(p.mean_y());
        v.push(var);
        lit.push(is_lit(p));
    }
    keyed_rms(film.width() as usize, &m, &v, &lit)
}

/// True when the pixel received a non-zero sample.
fn is_lit(p: &Pixel) -> bool {
    p.sum_y() > 0.0
}

/// `sqrt(mean over lit p of v_p / (b_p² + k²))` on a row-major grid `width` wide (see the
/// module docs).
fn keyed_rms(width: usize, m: &[f64], v: &[f64], lit: &[bool]) -> f64 {
    match keyed_terms(width, m, v, lit) {
        Ok(terms) => combine(&terms),
        Err(special) => special,
    }
}

/// Per lit pixel, in order, `v_p / (b_p² + k²)`; `Err(0)` without lit pixels (or without
/// variance), `Err(∞)` when lit pixels have variance but no positive mean.
fn keyed_terms(width: usize, m: &[f64], v: &[f64], lit: &[bool]) -> Result<Vec<f64>, f64> {
    let n_lit = lit.iter().filter(|l| **l).count();
    if n_lit == 0 || width == 0 {
        return Err(0.0);
    }
    let (mut ln_sum, mut n_pos) = (0.0, 0u64);
    for (&mi, _) in m.iter().zip(lit).filter(|(_, l)| **l) {
        if mi > 0.0 && mi.is_finite() {
            ln_sum += mi.ln();
            n_pos += 1;
        }
    }
    if n_pos == 0 {
        // Only non-positive means with variance: nothing to be relative to.
        let none = v.iter().zip(lit).all(|(vi, l)| !*l || *vi == 0.0);
        return Err(if none { 0.0 } else { f64::INFINITY });
    }
    let k = (ln_sum / n_pos as f64).exp();
    let k2 = k * k;
    // Block means over lit pixels.
    let bw = width.div_ceil(BLOCK);
    let height = m.len() / width;
    let bh = height.div_ceil(BLOCK);
    let mut bsum = vec![(0.0f64, 0u32); bw * bh];
    for (i, (&mi, _)) in m.iter().zip(lit).enumerate().filter(|(_, (_, l))| **l) {
        let b = &mut bsum[(i / width / BLOCK) * bw + (i % width) / BLOCK];
        b.0 += mi;
        b.1 += 1;
    }
    let terms = v
        .iter()
        .zip(lit)
        .enumerate()
        .filter(|(_, (_, l))| **l)
        .map(|(i, (&vi, _))| {
            let (s, c) = bsum[(i / width / BLOCK) * bw + (i % width) / BLOCK];
            let b = s / c.max(1) as f64;
            vi / (b * b + k2)
        })
        .collect();
    Ok(terms)
}

/// The quantile at which the terms are winsorised: terms above the `WINSOR` quantile count
/// as that quantile (the noisiest 1 % of lit pixels count as the 99th-percentile one).
pub const WINSOR: f64 = 0.99;

/// `sqrt(mean of the terms winsorised at WINSOR)`, ∞ when not finite.
fn combine(terms: &[f64]) -> f64 {
    if terms.is_empty() {
        return 0.0;
    }
    let mut sorted = terms.to_vec();
    let rank = ((sorted.len() - 1) as f64 * WINSOR).floor() as usize;
    let (_, &mut cut, _) = sorted.select_nth_unstable_by(rank, f64::total_cmp);
    let e = (terms.iter().map(|t| t.min(cut)).sum::<f64>() / terms.len() as f64).sqrt();
    if e.is_finite() { e } else { f64::INFINITY }
}

/// Per-pixel terms of [`relative_error_estimate`] (row-major; 0 for unlit pixels): where
/// the error is, for a heat map or a diagnosis. `None` when the estimate is not a mean of
/// terms (no pixels, a pixel with fewer than 2 samples, no lit pixel).
pub fn relative_error_terms(film: &Film) -> Option<Vec<f64>> {
    let pixels = film.pixels();
    let mut m = Vec::with_capacity(pixels.len());
    let mut v = Vec::with_capacity(pixels.len());
    let mut lit = Vec::with_capacity(pixels.len());
    for p in pixels {
        v.push(p.mean_y_split_variance()?);
        m.push(p.mean_y());
        lit.push(is_lit(p));
    }
    let mut terms = keyed_terms(film.width() as usize, &m, &v, &lit).ok()?.into_iter();
    Some(lit.iter().map(|&l| if l { terms.next().unwrap_or(0.0) } else { 0.0 }).collect())
}

/// The quantity [`relative_error_estimate`] estimates, measured from the mean luminances of
/// two renders `a` and `b` (row-major, `width` wide, same length) of the same scene and
/// sample count with independent seeds: per pixel `v_p = (a_p − b_p)²/2` (the variance of
/// one render's pixel) and `m_p = (a_p + b_p)/2`; lit pixels are those where either is
/// positive. `None` when the lengths differ or `width` does not divide them.
pub fn measured_relative_error(width: u32, a: &[f64], b: &[f64]) -> Option<f64> {
    let w = width as usize;
    if a.len() != b.len() || w == 0 || a.len() % w != 0 {
        return None;
    }
    let m: Vec<f64> = a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect();
    let v: Vec<f64> = a.iter().zip(b).map(|(x, y)| 0.5 * (x - y) * (x - y)).collect();
    let lit: Vec<bool> = a.iter().zip(b).map(|(x, y)| *x > 0.0 || *y > 0.0).collect();
    Some(keyed_rms(w, &m, &v, &lit))
}

/// The quantity [`relative_error_estimate`] estimates, measured against a converged
/// `reference` (mean luminances, row-major, `width` wide, same length): per pixel
/// `v_p = (t_p − r_p)²` and `m_p = r_p`; lit pixels are those where either is positive.
/// `None` when the lengths differ or `width` does not divide them. (The reference's own
/// noise adds to the result in quadrature.)
pub fn relative_error_against(width: u32, test: &[f64], reference: &[f64]) -> Option<f64> {
    let w = width as usize;
    if test.len() != reference.len() || w == 0 || test.len() % w != 0 {
        return None;
    }
    let v: Vec<f64> = test.iter().zip(reference).map(|(t, r)| (t - r) * (t - r)).collect();
    let lit: Vec<bool> = test.iter().zip(reference).map(|(t, r)| *t > 0.0 || *r > 0.0).collect();
    Some(keyed_rms(w, reference, &v, &lit))
}

/// The previous estimate, `sqrt(mean over pixels of v_p) / mean over pixels of m_p`: the
/// RMS per-pixel standard error relative to the mean luminance. Kept for comparison (the
/// `docs/budgets.md`' validation table); a few very bright pixels dominate it. Same special values as
/// [`relative_error_estimate`].
pub fn rms_over_mean_error(film: &Film) -> f64 {
    let pixels = film.pixels();
    if pixels.is_empty() {
        return f64::INFINITY;
    }
    let (mut var_sum, mut mean_sum) = (0.0, 0.0);
    for p in pixels {
        let Some(v) = p.mean_y_variance() else { return f64::INFINITY };
        var_sum += v;
        mean_sum += p.mean_y();
    }
    let n = pixels.len() as f64;
    let (rms, mean) = ((var_sum / n).sqrt(), mean_sum / n);
    if mean > 0.0 {
        rms / mean
    } else if rms == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A film whose pixels get the luminance samples `samples(i)` (pixel i).
    fn film(n_pixels: u32, samples: impl Fn(u32) -> Vec<f32>) -> Film {
        let mut f = Film::new(n_pixels, 1);
        for (i, p) in f.pixels_mut().iter_mut().enumerate() {
            for y in samples(i as u32) {
                p.add_sample(Vec3::splat(y));
            }
        }
        f
    }

    #[test]
    fn closed_form_on_a_uniform_image() {
        // Every pixel: Y = 1, 1, 3, 3 → halves' means 1 and 3, v = (1 − 3)²/4 = 1, m = 2;
        // the key k = 2 and every block mean b = 2. E² = 1 / (4 + 4) = 1/8.
        let f = film(4, |_| vec![1.0, 1.0, 3.0, 3.0]);
        let e = relative_error_estimate(&f);
        // f64 sums of small integers: exact up to round-off (1e-12).
        assert!((e - (1.0f64 / 8.0).sqrt()).abs() < 1e-12, "E = {e}, want sqrt(1/8)");
        // Two more samples: the halves are still those of the first 4 (P = 4), carried to
        // n = 6 at the Monte Carlo rate: v = 1 · 4/6, m = 2, E² = (2/3) / 8 = 1/12.
        let f = film(4, |_| vec![1.0, 1.0, 3.0, 3.0, 2.0, 2.0]);
        let e = relative_error_estimate(&f);
        assert!((e - (1.0f64 / 12.0).sqrt()).abs() < 1e-12, "E = {e}, want sqrt(1/12)");
    }

    #[test]
    fn stratified_halves_have_no_error_the_per_sample_variance_would_see() {
        // Y = 1, 3, 1, 3: both halves are {1, 3}, as two strata of a net would be, so their
        // means agree and the split-half error is 0, where s²/n = 1/3 assumes independence.
        let f = film(4, |_| vec![1.0, 3.0, 1.0, 3.0]);
        assert_eq!(relative_error_estimate(&f), 0.0, "equal halves");
        let v = f.pixels()[0].mean_y_variance().unwrap_or(f64::NAN);
        assert!((v - 1.0 / 3.0).abs() < 1e-12, "per-sample variance of the mean {v}");
    }

    #[test]
    fn a_few_very_bright_noisy_pixels_cannot_dominate() {
        // 999 pixels with a 10 % relative difference between their halves, one "sun"
        // pixel 10⁸ times brighter with a 100 % one. The old RMS/mean estimate follows the
        // sun pixel (≫ 1); the keyed estimate stays near the typical pixels' error.
        let f =
            film(
                1000,
                |i| {
                    if i == 0 { vec![0.0, 0.0, 2e8, 2e8] } else { vec![0.9, 0.9, 1.1, 1.1] }
                },
            );
        let old = rms_over_mean_error(&f);
        let new = relative_error_estimate(&f);
        // Typical pixels: v = 0.2²/4 = 0.01, k ≈ 1 → terms ≈ 0.01/2 = 0.005. The sun's
        // block (pixels 0..8 of the single row) has b ≈ 1.25e7: its 7 other pixels add ~0,
        // and the sun's own term v_sun / b² = 1e16 / 1.56e14 ≈ 64 is the largest, above the
        // 99th percentile (a typical 0.005), so it is winsorised to 0.005. E ≈
        // sqrt(0.005) ≈ 0.071; 0.08 allows for k ≠ 1 (k = e^(ln 1e8 / 1000) ≈ 1.019) and is
        // far below what the sun would give unclamped (sqrt(64/1000) ≈ 0.25).
        assert!(new < 0.08, "keyed estimate {new} is ruled by the bright pixel");
        // The old estimate is sqrt(v_sun/1000)/(m_sun/1000) ≈ 18: far above 1.
        assert!(old > 10.0, "old estimate {old}: the test scene must show the old problem");
    }

    #[test]
    fn empty_background_does_not_dilute() {
        // Half the pixels never receive light: the estimate is that of the lit half alone
        // (block means are over lit pixels, so the dark half does not lower them either).
        let lit = film(2, |_| vec![1.0, 1.0, 3.0, 3.0]);
        let half = film(4, |i| if i < 2 { vec![1.0, 1.0, 3.0, 3.0] } else { vec![0.0; 4] });
        let (a, b) = (relative_error_estimate(&lit), relative_error_estimate(&half));
        // Same lit pixels, same formula: equal up to f64 round-off.
        assert!((a - b).abs() < 1e-12, "lit-only {a} vs with black background {b}");
    }

    #[test]
    fn special_values() {
        assert_eq!(relative_error_estimate(&Film::new(0, 0)), f64::INFINITY, "no pixels");
        assert_eq!(relative_error_estimate(&Film::new(2, 1)), f64::INFINITY, "no samples");
        assert_eq!(relative_error_estimate(&film(3, |_| vec![0.0, 0.0])), 0.0, "black image");
        assert_eq!(measured_relative_error(1, &[1.0], &[1.0, 2.0]), None, "length mismatch");
        assert_eq!(relative_error_against(2, &[1.0; 3], &[1.0; 3]), None, "width must divide");
    }

    #[test]
    fn measured_matches_estimate_in_expectation() {
        // Two "renders" of a pixel whose one-render variance is exactly v: a = m + d,
        // b = m − d gives (a − b)²/2 = 2d²; with d² = v/2 that is v, and the mean is m.
        let (m, v) = (2.0f64, 1.0f64);
        let d = (v / 2.0).sqrt();
        let a = vec![m + d; 4];
        let b = vec![m - d; 4];
        let measured = measured_relative_error(4, &a, &b).unwrap_or(f64::NAN);
        // Split-half variance of Y = 1, 1, 3, 3: (1 − 3)²/4 = 1 = v, mean 2 = m.
        let est = relative_error_estimate(&film(4, |_| vec![1.0, 1.0, 3.0, 3.0]));
        // Same (m, v) per pixel and k = m in both: equal up to round-off.
        assert!((measured - est).abs() < 1e-12, "measured {measured} vs estimate {est}");
    }
}
