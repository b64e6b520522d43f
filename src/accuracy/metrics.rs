//! Error metrics of an image against a reference, on luminance Y (film units).
//!
//! With `R̄ = mean_p R_p` the reference's mean luminance, over all pixels p:
//! * relative MSE `relMSE = mean_p (Y_p − R_p)² / R̄²`; its square root is the relative RMSE
//!   that `brume compare` and the render's `--target-error` estimate report, and
//!   `1/(relMSE · t)` is the efficiency (for an unbiased Monte Carlo estimator relMSE ∝ 1/t,
//!   so the efficiency does not depend on the time spent: Veach 1997, §2.5 / PBR 4e §2.1.2);
//! * RMSE of luminance `sqrt(mean_p (Y_p − R_p)²)` (absolute, film units);
//! * relative mean bias `(mean_p Y_p − R̄) / R̄`.
//!
//! Normalising by the image mean instead of per pixel keeps dark pixels from dominating
//! (a per-pixel relative error is unbounded where R_p → 0).

use glam::Vec3;

use crate::spectral::luminance;

/// Errors of one image against the reference.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// mean (Y − R)² / R̄².
    pub rel_mse: f64,
    /// sqrt(mean (Y − R)²), film units.
    pub rmse: f64,
    /// (Ȳ − R̄) / R̄.
    pub rel_bias: f64,
}

/// Luminance of each pixel of a linear Rec. 709 image.
pub fn luminance_image(linear: &[Vec3]) -> Vec<f64> {
    linear.iter().map(|&c| luminance(c) as f64).collect()
}

/// The metrics of `test` against `reference` (equal lengths; luminance per pixel). A
/// reference of zero mean gives relative values of `f64::INFINITY` unless the test matches
/// it exactly.
pub fn metrics(test: &[f64], reference: &[f64]) -> Metrics {
    assert_eq!(test.len(), reference.len(), "metrics: images of different sizes");
    let n = test.len().max(1) as f64;
    let r_mean = reference.iter().sum::<f64>() / n;
    let t_mean = test.iter().sum::<f64>() / n;
    let mse = test.iter().zip(reference).map(|(t, r)| (t - r) * (t - r)).sum::<f64>() / n;
    let rel = |x: f64| {
        if r_mean > 0.0 {
            x / r_mean
        } else if x == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    };
    Metrics { rel_mse: rel(rel(mse)), rmse: mse.sqrt(), rel_bias: rel(t_mean - r_mean) }
}

/// Mean and standard error of the mean (`s/√k`, with the unbiased sample deviation `s`) of
/// `k` independent estimates; the standard error is NaN for k < 2.
pub fn mean_and_se(xs: &[f64]) -> (f64, f64) {
    let k = xs.len() as f64;
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = xs.iter().sum::<f64>() / k;
    if xs.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (k - 1.0);
    (mean, (var / k).sqrt())
}

/// Least-squares slope of `ln y` against `ln x` (points with a non-positive coordinate are
/// skipped); NaN with fewer than two usable points.
pub fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let (mx, my) =
        (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    if sxx > 0.0 { sxy / sxx } else { f64::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_match_hand_computed_values() {
        // Reference mean 2; differences +1, −1, +1, +1 → MSE 1, bias +0.5 / 2.
        let r = [1.0, 2.0, 3.0, 2.0];
        let t = [2.0, 1.0, 4.0, 3.0];
        let m = metrics(&t, &r);
        // Sums of small integers: exact in f64.
        assert_eq!(m.rel_mse, 0.25, "relMSE = 1 / 2²");
        assert_eq!(m.rmse, 1.0, "RMSE");
        assert_eq!(m.rel_bias, 0.25, "bias = (2.5 − 2) / 2");
        assert_eq!(metrics(&r, &r), Metrics::default(), "identical images: all zero");
        assert_eq!(metrics(&[1.0], &[0.0]).rel_mse, f64::INFINITY, "black reference");
    }

    #[test]
    fn mean_se_and_slope() {
        let (m, se) = mean_and_se(&[1.0, 3.0]);
        // s² = 2, SE = sqrt(2/2) = 1; exact.
        assert_eq!((m, se), (2.0, 1.0), "mean and SE of {{1, 3}}");
        assert!(mean_and_se(&[1.0]).1.is_nan(), "one estimate has no SE");
        let pts: Vec<(f64, f64)> =
            (0..5).map(|i| (4f64.powi(i), 3.0 * 4f64.powi(i).powf(-0.5))).collect();
        // An exact power law: the fit recovers the exponent to round-off.
        assert!((log_log_slope(&pts) + 0.5).abs() < 1e-12, "slope {}", log_log_slope(&pts));
    }
}
