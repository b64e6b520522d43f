//! CIE 1931 2° standard observer colour-matching functions x̄, ȳ, z̄ and the conversion of
//! sampled spectra to CIE XYZ.
//!
//! Data: `assets/spectral/cie1931_2deg_cmf_360_830_1nm.csv` (CVRL / CIE 015, via
//! colour-science 0.4.7; see `assets/spectral/README.md`), embedded with `include_str!` in
//! [`super::tables`] and parsed once into a static 1 nm `f32` table (`LazyLock`) on first use.
//! Between 1 nm samples the CMFs are interpolated linearly; outside [360, 830] nm they are 0.

use std::sync::LazyLock;

use glam::Vec3;

use super::tables::{self, N_1NM};
use super::{CIE_Y_INTEGRAL, LAMBDA_MAX, LAMBDA_MIN, SampledSpectrum, SampledWavelengths};

/// Number of samples in the 1 nm CMF table (360..=830 nm).
pub const N_CMF_SAMPLES: usize = N_1NM;

static CMF: LazyLock<[[f32; 3]; N_1NM]> =
    LazyLock::new(|| tables::cmf_1nm().0.map(|c| c.map(|v| v as f32)));

/// The 1 nm CMF table: entry `i` is (x̄, ȳ, z̄) at `360 + i` nm.
pub fn cmf_table() -> &'static [[f32; 3]; N_1NM] {
    &CMF
}

/// Linear interpolation of a 1 nm table on [360, 830] nm; `None` outside (and for NaN).
#[inline]
pub(crate) fn lerp_1nm<const C: usize>(
    table: &[[f32; C]; N_1NM],
    lambda_nm: f32,
) -> Option<[f32; C]> {
    if !(LAMBDA_MIN..=LAMBDA_MAX).contains(&lambda_nm) {
        return None;
    }
    let x = lambda_nm - LAMBDA_MIN;
    let i = (x as usize).min(N_1NM - 2);
    let t = x - i as f32;
    let (a, b) = (table[i], table[i + 1]);
    Some(std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t))
}

/// CIE 1931 2° colour-matching functions (x̄, ȳ, z̄) at `lambda_nm` (nm), dimensionless
/// (ȳ = V(λ), peak 1 at 555 nm); linear between 1 nm samples, zero outside [360, 830] nm.
#[inline]
pub fn cmf(lambda_nm: f32) -> Vec3 {
    lerp_1nm(&CMF, lambda_nm).map_or(Vec3::ZERO, Vec3::from_array)
}

/// Monte Carlo estimate of the CIE XYZ of a spectrum sampled at `l` (pbrt-v4
/// `SampledSpectrum::ToXYZ`; the hero-wavelength estimator of Wilkie et al. 2014, §4):
/// `XYZ ≈ (1/4) Σ_i cmf(λ_i) s_i / pdf_i / ∫ȳ dλ`, skipping terminated wavelengths
/// (pdf 0). With `s` a spectral radiance in W·m⁻²·sr⁻¹·nm⁻¹ the result uses the film
/// convention `XYZ = ∫ L {x̄,ȳ,z̄} dλ / ∫ ȳ dλ` (same units as `L`).
#[inline]
pub fn spectrum_to_xyz(s: SampledSpectrum, l: &SampledWavelengths) -> Vec3 {
    let pdf = l.pdf();
    let mut xyz = Vec3::ZERO;
    for i in 0..super::N_WAVELENGTHS {
        if pdf[i] > 0.0 {
            xyz += cmf(l.lambda(i)) * (s[i] / pdf[i]);
        }
    }
    xyz / (super::N_WAVELENGTHS as f32 * CIE_Y_INTEGRAL)
}

/// Deterministic XYZ of a spectral function (values per nm), `Σ_{λ=360}^{830} f(λ) cmf(λ) /
/// ∫ȳ dλ` on the 1 nm grid (rectangle rule, the same rule that defines [`CIE_Y_INTEGRAL`]).
/// Reference integrator for tests and studies; not for per-sample use.
pub fn integrate_xyz_1nm(f: impl Fn(f32) -> f32) -> Vec3 {
    let mut acc = [0.0f64; 3];
    for (i, c) in CMF.iter().enumerate() {
        let v = f(LAMBDA_MIN + i as f32) as f64;
        for k in 0..3 {
            acc[k] += v * c[k] as f64;
        }
    }
    Vec3::from_array(acc.map(|a| (a / CIE_Y_INTEGRAL as f64) as f32))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cmf_table_is_complete() {
        let (_, found) = tables::cmf_1nm();
        assert_eq!(found, N_1NM, "rows parsed from the embedded CMF CSV");
    }

    #[test]
    fn y_bar_peaks_at_one_at_555() {
        let c = cmf(555.0);
        assert_eq!(c.y, 1.0, "ȳ(555 nm) = {} must be exactly 1 (CIE table value)", c.y);
        for l in [554.0, 556.0, 500.0, 600.0] {
            assert!(cmf(l).y < 1.0, "ȳ({l}) = {} must be below the 555 nm peak", cmf(l).y);
        }
    }

    #[test]
    fn y_sum_matches_cie_y_integral() {
        let sum: f64 = CMF.iter().map(|c| c[1] as f64).sum();
        // The sum of our table is 106.856917; pbrt-v4's constant 106.856895 (which the brief
        // fixes) was summed from a copy whose last digits differ. 5e-5 absolute (5e-7
        // relative, ~6 f32 ulps) accepts that and f32 storage, but catches any lost or
        // mis-parsed row (the smallest interior ȳ entry is 4e-6, the typical one 0.2).
        assert!(
            (sum - CIE_Y_INTEGRAL as f64).abs() < 5e-5,
            "Σȳ·1 nm = {sum}, CIE_Y_INTEGRAL = {CIE_Y_INTEGRAL}"
        );
    }

    #[test]
    fn cmf_interpolates_and_vanishes_outside() {
        let (a, b) = (cmf(600.0), cmf(601.0));
        let m = cmf(600.5);
        // Linear interpolation in f32: errors ~1e-7.
        assert!((m - (a + b) * 0.5).abs().max_element() < 1e-6, "cmf(600.5) = {m}, ends {a} {b}");
        assert_eq!(cmf(359.0), Vec3::ZERO, "below range");
        assert_eq!(cmf(831.0), Vec3::ZERO, "above range");
        assert_eq!(cmf(f32::NAN), Vec3::ZERO, "NaN");
        // Table value at 830 nm is tiny but non-zero: the last entry must be reachable.
        assert!(cmf(830.0).x > 0.0, "cmf(830) = {}", cmf(830.0));
    }

    #[test]
    fn equal_energy_spectrum_has_equal_energy_chromaticity() {
        // Data README: an equal-energy spectrum gives x, y = 0.33331, 0.33329 with this table.
        let xyz = integrate_xyz_1nm(|_| 1.0);
        let s = xyz.x + xyz.y + xyz.z;
        // 2e-5: the README values are printed to 5 decimals.
        assert!((xyz.x / s - 0.33331).abs() < 2e-5, "x = {}", xyz.x / s);
        assert!((xyz.y / s - 0.33329).abs() < 2e-5, "y = {}", xyz.y / s);
        // Y of a unit spectrum is 1 by the normalisation convention (f32 round-off).
        assert!((xyz.y - 1.0).abs() < 1e-6, "Y = {}", xyz.y);
    }

    #[test]
    fn spectrum_to_xyz_skips_terminated_wavelengths() {
        let mut l = SampledWavelengths::sample_uniform(0.1);
        let s = SampledSpectrum([1.0, f32::NAN, f32::NAN, f32::NAN]);
        l.terminate_secondary();
        let xyz = spectrum_to_xyz(s, &l);
        let want = cmf(l.lambda(0)) * (1.0 / (l.pdf()[0] * 4.0 * CIE_Y_INTEGRAL));
        // f32 round-off of a handful of products.
        assert!(
            xyz.is_finite() && (xyz - want).abs().max_element() < 1e-5 * want.max_element(),
            "xyz = {xyz}, want {want} (λ0 = {})",
            l.lambda(0)
        );
    }
}
