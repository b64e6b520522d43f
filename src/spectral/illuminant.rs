//! CIE standard illuminant D65 on [360, 830] nm, normalised to unit luminance.
//!
//! 360–780 nm is the CIE 15:2004 5 nm table; 785–830 nm is rebuilt from the daylight basis
//! S0 + M1·S1 + M2·S2 (M1 = −0.2897, M2 = −0.6668; CIE 15:2004 §3.1), see
//! [`super::tables::d65_relative_1nm`]. The table is interpolated linearly and scaled so that
//! `∫ D65 ȳ dλ / ∫ ȳ dλ = 1` (1 nm sums): a surface of radiance `d65(λ)` W·m⁻²·sr⁻¹·nm⁻¹
//! has film luminance Y = 1.

use std::sync::LazyLock;

use super::cie::lerp_1nm;
use super::tables::{self, N_1NM};

static D65: LazyLock<[[f32; 1]; N_1NM]> = LazyLock::new(|| {
    let (cmf, _) = tables::cmf_1nm();
    tables::d65_normalised_1nm(&cmf).map(|v| [v as f32])
});

/// Relative spectral power of D65 at `lambda_nm` (nm), normalised to luminance Y = 1
/// (dimensionless scale factor; ≈ 0.0095 per unit of the CIE "100 at 560 nm" table).
/// Zero outside [360, 830] nm.
#[inline]
pub fn d65(lambda_nm: f32) -> f32 {
    lerp_1nm(&D65, lambda_nm).map_or(0.0, |[v]| v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::integrate_xyz_1nm;

    #[test]
    fn d65_table_is_complete() {
        let (rel, nodes) = tables::d65_relative_1nm();
        assert_eq!(nodes, 95, "5 nm D65 nodes on 360..=830 found");
        // CIE defines D65(560) = 100 exactly.
        assert_eq!(rel[200], 100.0, "relative D65 at 560 nm");
        assert!(rel.iter().all(|v| *v > 0.0), "D65 positive everywhere on 360–830 nm");
    }

    #[test]
    fn d65_has_unit_luminance_and_standard_chromaticity() {
        let xyz = integrate_xyz_1nm(d65);
        // Y normalisation is exact up to f32 storage (~1e-7 per entry).
        assert!((xyz.y - 1.0).abs() < 1e-5, "Y(D65) = {}", xyz.y);
        let s = xyz.x + xyz.y + xyz.z;
        let (x, y) = (xyz.x / s, xyz.y / s);
        // CIE 15:2004 D65 white (0.3127, 0.3290) to 4 decimals; the data README measures
        // (0.31271, 0.32901) from the 5 nm table: 1e-3 is the brief's bound.
        assert!((x - 0.3127).abs() < 1e-3 && (y - 0.3290).abs() < 1e-3, "D65 x, y = {x}, {y}");
        // Tighter check that catches a broken table or extension (different illuminants
        // differ by > 1e-2 in x): within 2e-4 of the README's measured value.
        assert!((x - 0.31271).abs() < 2e-4 && (y - 0.32901).abs() < 2e-4, "D65 x, y = {x}, {y}");
    }

    #[test]
    fn d65_extension_is_continuous_at_780() {
        // Seam between the table (≤ 780 nm) and the S0/S1/S2 rebuild (≥ 785 nm): the rebuilt
        // 780 nm value is 0.15 % above the table, so neighbouring 1 nm steps must not jump
        // by more than the local slope allows (≤ 2 % per nm here).
        let (a, b, c) = (d65(779.0), d65(780.0), d65(781.0));
        assert!(
            ((b - a) / b).abs() < 0.02 && ((c - b) / b).abs() < 0.02,
            "D65 779/780/781 = {a} {b} {c}"
        );
        assert_eq!(d65(359.0), 0.0, "zero below range");
        assert_eq!(d65(831.0), 0.0, "zero above range");
    }
}
