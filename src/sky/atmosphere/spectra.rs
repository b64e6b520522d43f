//! The embedded Bruneton 2017 spectra (`assets/sky/bruneton2017_demo_spectra_360_830_10nm.csv`,
//! provenance in `assets/sky/README.md`): TOA solar irradiance (ASTM G-173 ETR, 10 nm bin
//! means) and the ozone absorption cross-section (IUP Bremen, 233 K), 360–830 nm in 10 nm
//! steps. Parsed once; a malformed file (impossible for a correct build, checked by the unit
//! test) gives zeros and `atmosphere_data_ok() == false`, never a panic.

use std::sync::LazyLock;

const SPECTRA_CSV: &str =
    include_str!("../../../assets/sky/bruneton2017_demo_spectra_360_830_10nm.csv");

/// Number of 10 nm nodes, 360..=830 nm.
pub(crate) const NODES: usize = 48;
/// First node, nm.
pub(crate) const FIRST_NM: f64 = 360.0;
/// Node spacing, nm.
pub(crate) const STEP_NM: f64 = 10.0;

struct Spectra {
    solar: [f64; NODES],
    ozone: [f64; NODES],
    valid: bool,
}

static SPECTRA: LazyLock<Spectra> = LazyLock::new(|| {
    let mut s = Spectra { solar: [0.0; NODES], ozone: [0.0; NODES], valid: false };
    let mut n = 0;
    for (i, line) in SPECTRA_CSV.lines().skip(1).filter(|l| !l.trim().is_empty()).enumerate() {
        let f: Vec<f64> = line.split(',').filter_map(|x| x.trim().parse().ok()).collect();
        let ok = f.len() >= 3
            && i < NODES
            && (f[0] - (FIRST_NM + STEP_NM * i as f64)).abs() < 1e-9
            && f[1..3].iter().all(|v| v.is_finite() && *v >= 0.0);
        if !ok {
            return Spectra { solar: [0.0; NODES], ozone: [0.0; NODES], valid: false };
        }
        s.solar[i] = f[1];
        s.ozone[i] = f[2];
        n += 1;
    }
    s.valid = n == NODES;
    s
});

/// Linear interpolation in a 10 nm node table, clamped to the end nodes (NaN → first node).
#[inline]
fn lerp(t: &[f64; NODES], lambda_nm: f64) -> f64 {
    let x = ((lambda_nm - FIRST_NM) / STEP_NM).clamp(0.0, (NODES - 1) as f64);
    let x = if x.is_nan() { 0.0 } else { x };
    let i = (x as usize).min(NODES - 2);
    let f = x - i as f64;
    t[i] + (t[i + 1] - t[i]) * f
}

/// True if the embedded spectra parsed with 48 rows on the 10 nm grid.
pub fn atmosphere_data_ok() -> bool {
    SPECTRA.valid
}

/// Extraterrestrial solar spectral irradiance at `lambda_nm` (clamped to 360–830 nm),
/// W·m⁻²·nm⁻¹.
pub fn solar_irradiance(lambda_nm: f64) -> f64 {
    lerp(&SPECTRA.solar, lambda_nm)
}

/// Ozone absorption cross-section at `lambda_nm` (clamped to 360–830 nm), m².
pub fn ozone_cross_section_m2(lambda_nm: f64) -> f64 {
    lerp(&SPECTRA.ozone, lambda_nm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectra_parse_and_match_the_parameter_file() {
        assert!(atmosphere_data_ok());
        // Spot values of bruneton2017_atmosphere_parameters.json (same numbers, exact).
        assert_eq!(solar_irradiance(360.0), 1.11776);
        assert_eq!(solar_irradiance(830.0), 1.04992);
        assert_eq!(ozone_cross_section_m2(600.0), 5.019e-25);
        // Midway between 550 (1.8504) and 560 (1.8341); 1e-12 for f64 rounding.
        assert!((solar_irradiance(555.0) - 1.84225).abs() < 1e-12);
    }
}
