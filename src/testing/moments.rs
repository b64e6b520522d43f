//! Furnace and moment helpers: image luminances, the mean with its standard error.

use glam::Vec3;

/// Luminance (film Y) of every pixel of a linear Rec.709 image.
pub fn luminances(linear: &[Vec3]) -> Vec<f64> {
    linear.iter().map(|c| (0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z) as f64).collect()
}

/// Mean and standard error of the mean (unbiased sample variance; `n = 1` gives 0).
pub fn mean_and_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

/// Mean and standard error of the per-pixel differences `a[i] − b[i]` of two renders of
/// one scene (pixels beyond the shorter image are ignored). With independent pixel
/// estimates this is the paired test two unbiased estimators must pass: the mean
/// difference within a few standard errors of zero.
pub fn paired_difference(a: &[f64], b: &[f64]) -> (f64, f64) {
    let diff: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    mean_and_se(&diff)
}

/// Asserts that a Monte Carlo `mean` with standard error `se` agrees with the closed form
/// `expected`: within `k` standard errors (the statistical part) plus `bias` (a stated,
/// deterministic error of the estimator, e.g. quadrature or table error).
#[track_caller]
pub fn assert_close_to(what: &str, mean: f64, se: f64, expected: f64, k: f64, bias: f64) {
    let tol = k * se + bias;
    assert!(
        (mean - expected).abs() <= tol,
        "{what}: {mean} ± {se} (se) but expected {expected} within {k}σ + {bias} = {tol}"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_se_of_a_known_sample() {
        // {1, 2, 3, 4}: mean 2.5, sample variance 5/3, se = sqrt(5/12); exact in f64 up to
        // rounding (1e-12).
        let (m, se) = mean_and_se(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-12 && (se - (5.0f64 / 12.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn luminance_of_white_is_one() {
        // Rec.709 Y weights sum to 1 (rounded to 4 digits: exactly 1.0000 in f32 ± 1e-6).
        assert!((luminances(&[Vec3::ONE])[0] - 1.0).abs() < 1e-6);
    }

    #[test]
    #[should_panic(expected = "expected 1")]
    fn assert_close_to_fails_outside_the_band() {
        assert_close_to("x", 1.5, 0.1, 1.0, 4.0, 0.0);
    }
}
