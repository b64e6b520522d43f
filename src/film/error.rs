//! The film's error estimate: one number a render can stop on (`--target-error`).
//!
//! # Definition
//!
//! For pixel p with mean luminance `m_p` and estimated variance of that mean `v_p`
//! ([`Pixel::mean_y_variance`]):
//!
//! ```text
//! E² = mean over lit pixels of  v_p / (m_p² + k²),     k = exp(mean over lit pixels of ln m_p)
//! ```
//!
//! *Lit* pixels are those that received any light (some non-zero sample); an empty
//! background is certain and does not dilute the mean. `k` is the image's log-average
//! ("key") luminance, the level automatic exposure maps to mid-grey. So a pixel brighter
//! than the key counts its error relative to itself (a sun disc or a specular highlight is
//! judged relative to its own brightness, as the tone map will show it), and a pixel darker
//! than the key counts its error relative to the key (noise in a shadow is judged as it
//! shows on the display, not relative to a near-zero value).
//!
//! Robustness: for non-negative samples `v_p ≤ m_p² · n/(n−1)`, so no pixel contributes
//! more than about 1 (times its share of the lit pixels) however bright it is. The previous
//! estimate, `sqrt(mean v_p) / mean m_p`, let a few sun-disc pixels (whose variance is
//! 10⁸× the rest) decide the number: 96 for a clean sky.
//!
//! [`measured_relative_error`] is the same quantity measured from two renders with
//! independent seeds (`(A_p − B_p)²/2` is an unbiased estimate of `v_p`); the validation
//! table in the README compares the two.

use super::film::{Film, Pixel};

/// The error estimate of `film` (see the module docs). `f64::INFINITY` when it cannot be
/// estimated (no pixels, or a pixel with fewer than 2 samples); 0 for an image without any
/// light.
pub fn relative_error_estimate(film: &Film) -> f64 {
    let pixels = film.pixels();
    if pixels.is_empty() {
        return f64::INFINITY;
    }
    let mut mv = Vec::with_capacity(pixels.len());
    for p in pixels {
        let Some(v) = p.mean_y_variance() else { return f64::INFINITY };
        if lit(p) {
            mv.push((p.mean_y(), v));
        }
    }
    keyed_rms(&mv)
}

/// True when the pixel received a non-zero sample.
fn lit(p: &Pixel) -> bool {
    p.sum_y() > 0.0
}

/// `sqrt(mean v / (m² + k²))` over `(m, v)` pairs, with `k` their log-average `m`.
fn keyed_rms(mv: &[(f64, f64)]) -> f64 {
    if mv.is_empty() {
        return 0.0;
    }
    let (mut ln_sum, mut n_pos) = (0.0, 0u64);
    for &(m, _) in mv {
        if m > 0.0 && m.is_finite() {
            ln_sum += m.ln();
            n_pos += 1;
        }
    }
    if n_pos == 0 {
        // Only non-positive means with variance: nothing to be relative to.
        return if mv.iter().all(|&(_, v)| v == 0.0) { 0.0 } else { f64::INFINITY };
    }
    let k = (ln_sum / n_pos as f64).exp();
    let k2 = k * k;
    let sum: f64 = mv.iter().map(|&(m, v)| v / (m * m + k2)).sum();
    let e = (sum / mv.len() as f64).sqrt();
    if e.is_finite() { e } else { f64::INFINITY }
}

/// The quantity [`relative_error_estimate`] estimates, measured from the mean luminances of
/// two renders `a` and `b` of the same scene and sample count with independent seeds
/// (row-major, same length): per pixel `v_p = (a_p − b_p)²/2` (the variance of one render's
/// pixel) and `m_p = (a_p + b_p)/2`; lit pixels are those where either is positive.
/// `None` when the lengths differ.
pub fn measured_relative_error(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len() != b.len() {
        return None;
    }
    let mv: Vec<(f64, f64)> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| **x > 0.0 || **y > 0.0)
        .map(|(x, y)| (0.5 * (x + y), 0.5 * (x - y) * (x - y)))
        .collect();
    Some(keyed_rms(&mv))
}

/// The previous estimate, `sqrt(mean over pixels of v_p) / mean over pixels of m_p`: the
/// RMS per-pixel standard error relative to the mean luminance. Kept for comparison (the
/// README's validation table); a few very bright pixels dominate it. Same special values as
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
        // Every pixel: Y ∈ {1, 3}, n = 4 → m = 2, v = 1/3; the key k = 2.
        // E² = (1/3) / (4 + 4) = 1/24.
        let f = film(4, |_| vec![1.0, 3.0, 1.0, 3.0]);
        let e = relative_error_estimate(&f);
        // f64 sums of small integers: exact up to round-off (1e-12).
        assert!((e - (1.0f64 / 24.0).sqrt()).abs() < 1e-12, "E = {e}, want sqrt(1/24)");
    }

    #[test]
    fn a_few_very_bright_noisy_pixels_cannot_dominate() {
        // 999 pixels with a 10 % per-sample relative noise, one "sun" pixel 10⁸ times
        // brighter with 100 % noise. The old RMS/mean estimate follows the sun pixel (≫ 1);
        // the keyed estimate stays near the typical pixels' error.
        let f = film(1000, |i| {
            if i == 0 { vec![0.0, 2e8, 0.0, 2e8] } else { vec![0.9, 1.1, 0.9, 1.1] }
        });
        let old = rms_over_mean_error(&f);
        let new = relative_error_estimate(&f);
        // Typical pixels: v = s²/n = (0.04/3)/4 = 1/300, m = 1, k ≈ 1 → E² ≈ 1/600, E ≈ 0.041;
        // the sun pixel adds at most (1/3)/1000 to E². So E < 0.05 (the bound this allows).
        assert!(new < 0.05, "keyed estimate {new} is ruled by the bright pixel");
        // The old estimate is sqrt(v_sun/1000)/(m_sun/1000) ≈ 18: far above 1.
        assert!(old > 10.0, "old estimate {old}: the test scene must show the old problem");
    }

    #[test]
    fn empty_background_does_not_dilute() {
        // Half the pixels never receive light: the estimate is that of the lit half alone.
        let lit = film(2, |_| vec![1.0, 3.0, 1.0, 3.0]);
        let half = film(4, |i| if i < 2 { vec![1.0, 3.0, 1.0, 3.0] } else { vec![0.0; 4] });
        let (a, b) = (relative_error_estimate(&lit), relative_error_estimate(&half));
        // Same lit pixels, same formula: equal up to f64 round-off.
        assert!((a - b).abs() < 1e-12, "lit-only {a} vs with black background {b}");
    }

    #[test]
    fn special_values() {
        assert_eq!(relative_error_estimate(&Film::new(0, 0)), f64::INFINITY, "no pixels");
        assert_eq!(relative_error_estimate(&Film::new(2, 1)), f64::INFINITY, "no samples");
        assert_eq!(relative_error_estimate(&film(3, |_| vec![0.0, 0.0])), 0.0, "black image");
        assert_eq!(measured_relative_error(&[1.0], &[1.0, 2.0]), None, "length mismatch");
    }

    #[test]
    fn measured_matches_estimate_in_expectation() {
        // Two "renders" of a pixel whose one-render variance is exactly v: a = m + d,
        // b = m − d gives (a − b)²/2 = 2d²; with d² = v/2 that is v, and the mean is m.
        let (m, v) = (2.0f64, 1.0 / 3.0);
        let d = (v / 2.0).sqrt();
        let a = vec![m + d; 4];
        let b = vec![m - d; 4];
        let measured = measured_relative_error(&a, &b).unwrap_or(f64::NAN);
        let est = relative_error_estimate(&film(4, |_| vec![1.0, 3.0, 1.0, 3.0]));
        // Same (m, v) per pixel and k = m in both: equal up to round-off.
        assert!((measured - est).abs() < 1e-12, "measured {measured} vs estimate {est}");
    }
}
