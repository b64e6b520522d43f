//! The physical sky's spectral bands: [`ATMOSPHERE_BANDS`] band wavelengths spaced evenly
//! over 360–830 nm ([`ATMOSPHERE_BAND_NM`]) and the hat functions that reconstruct a
//! spectrum between them. A leaf of `atmosphere`: the tables (`lut`), the sky (`sky`) and
//! the sky model's spectral basis all count in these bands.

/// Number of band wavelengths of the physical sky.
pub const ATMOSPHERE_BANDS: usize = 16;
/// First and last band wavelengths, nm.
const BAND_FIRST_NM: f32 = 360.0;
const BAND_LAST_NM: f32 = 830.0;
/// Band wavelengths, nm: 360 + k·470/15.
pub const ATMOSPHERE_BAND_NM: [f32; ATMOSPHERE_BANDS] = {
    let mut a = [0.0f32; ATMOSPHERE_BANDS];
    let mut k = 0;
    while k < ATMOSPHERE_BANDS {
        a[k] = BAND_FIRST_NM
            + (BAND_LAST_NM - BAND_FIRST_NM) * k as f32 / (ATMOSPHERE_BANDS - 1) as f32;
        k += 1;
    }
    a
};

/// Hat-function position of `lambda_nm` among the bands: `(b0, b1, t)` with
/// `value = (1 − t)·v[b0] + t·v[b1]`; clamped to the end bands (NaN → band 0).
#[inline]
pub(crate) fn band_position(lambda_nm: f32) -> (usize, usize, f32) {
    let x = ((lambda_nm - BAND_FIRST_NM) / (BAND_LAST_NM - BAND_FIRST_NM)
        * (ATMOSPHERE_BANDS - 1) as f32)
        .clamp(0.0, (ATMOSPHERE_BANDS - 1) as f32);
    let x = if x.is_nan() { 0.0 } else { x };
    let b0 = (x as usize).min(ATMOSPHERE_BANDS - 2);
    (b0, b0 + 1, x - b0 as f32)
}

/// Evaluate band values `v` at `lambda_nm` by linear interpolation between band wavelengths.
#[inline]
pub(crate) fn eval_atmosphere_bands(v: &[f32], lambda_nm: f32) -> f32 {
    let (b0, b1, t) = band_position(lambda_nm);
    v[b0] * (1.0 - t) + v[b1] * t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_span_the_visible_range() {
        assert_eq!(ATMOSPHERE_BAND_NM[0], 360.0);
        assert!((ATMOSPHERE_BAND_NM[ATMOSPHERE_BANDS - 1] - 830.0).abs() < 1e-3);
        let v: Vec<f32> = (0..ATMOSPHERE_BANDS).map(|b| b as f32).collect();
        // Hat functions reproduce a linear function exactly (f32 rounding: 1e-4).
        for l in [360.0f32, 401.7, 555.5, 829.9, 830.0] {
            let want = (l - 360.0) / 470.0 * 15.0;
            assert!((eval_atmosphere_bands(&v, l) - want).abs() < 1e-4, "{l}");
        }
    }
}
