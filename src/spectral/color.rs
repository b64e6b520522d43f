//! Colour-space helpers: CIE XYZ ↔ linear sRGB / Rec. 709 (D65 white) and luminance.
//!
//! Matrices: IEC 61966-2-1:1999 (sRGB) primaries (0.64, 0.33), (0.30, 0.60), (0.15, 0.06) and
//! white D65 (0.3127, 0.3290), the same primaries as ITU-R BT.709-6. We use the unrounded
//! matrices derived from those chromaticities ([`super::tables::SRGB_TO_XYZ`] /
//! [`super::tables::XYZ_TO_SRGB`]) rather than the standard's 4-decimal print, so the two
//! are exact inverses and linear RGB (1, 1, 1) is exactly the Y = 1 white. "Linear" means no
//! transfer function (OETF) is applied; that happens in `film::develop`.

use glam::{Mat3, Vec3};

use super::tables::{SRGB_TO_XYZ, XYZ_TO_SRGB};

const fn to_mat3(m: [[f64; 3]; 3]) -> Mat3 {
    // glam is column-major: column c holds m[0][c], m[1][c], m[2][c].
    Mat3::from_cols_array(&[
        m[0][0] as f32,
        m[1][0] as f32,
        m[2][0] as f32,
        m[0][1] as f32,
        m[1][1] as f32,
        m[2][1] as f32,
        m[0][2] as f32,
        m[1][2] as f32,
        m[2][2] as f32,
    ])
}

/// Linear sRGB → XYZ matrix (IEC 61966-2-1 primaries, D65 white, Y(white) = 1).
pub const LINEAR_SRGB_TO_XYZ: Mat3 = to_mat3(SRGB_TO_XYZ);
/// XYZ → linear sRGB matrix (inverse of [`LINEAR_SRGB_TO_XYZ`]).
pub const XYZ_TO_LINEAR_SRGB: Mat3 = to_mat3(XYZ_TO_SRGB);

/// Rec. 709 luminance weights (the Y row of [`LINEAR_SRGB_TO_XYZ`]; ITU-R BT.709-6 item 3.2
/// prints them as 0.2126, 0.7152, 0.0722).
pub const REC709_LUMINANCE: Vec3 =
    Vec3::new(SRGB_TO_XYZ[1][0] as f32, SRGB_TO_XYZ[1][1] as f32, SRGB_TO_XYZ[1][2] as f32);

/// CIE XYZ (film convention, Y = 1 for the reference white) → linear sRGB / Rec. 709.
/// Out-of-gamut colours give negative components; they are not clipped here.
#[inline]
pub fn xyz_to_linear_srgb(xyz: Vec3) -> Vec3 {
    XYZ_TO_LINEAR_SRGB * xyz
}

/// Linear sRGB / Rec. 709 → CIE XYZ; (1, 1, 1) maps to the D65 white with Y = 1.
#[inline]
pub fn linear_srgb_to_xyz(rgb: Vec3) -> Vec3 {
    LINEAR_SRGB_TO_XYZ * rgb
}

/// Relative luminance Y of a linear Rec. 709 colour (same units as the input).
#[inline]
pub fn luminance(rgb: Vec3) -> f32 {
    REC709_LUMINANCE.dot(rgb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_matrix_matches_iec_primaries() {
        // Re-derive RGB→XYZ from the IEC 61966-2-1 chromaticities in f64 (columns =
        // primaries' XYZ scaled so that R + G + B = white with Y = 1).
        let xyz_of = |x: f64, y: f64| [x / y, 1.0, (1.0 - x - y) / y];
        let p = [xyz_of(0.64, 0.33), xyz_of(0.30, 0.60), xyz_of(0.15, 0.06)];
        let w = xyz_of(0.3127, 0.3290);
        // Solve P·S = W for the primaries' scales S by Cramer's rule.
        let det = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let pm: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| p[c][r]));
        let d = det(pm);
        for c in 0..3 {
            let mut mc = pm;
            for r in 0..3 {
                mc[r][c] = w[r];
            }
            let s = det(mc) / d;
            for r in 0..3 {
                let derived = p[c][r] * s;
                // 1e-12: f64 round-off of the derivation; the constants carry 16 digits.
                assert!(
                    (derived - SRGB_TO_XYZ[r][c]).abs() < 1e-12,
                    "M[{r}][{c}]: derived {derived}, constant {}",
                    SRGB_TO_XYZ[r][c]
                );
            }
        }
        // Agreement with the standard's printed 4-decimal matrix (rounding: 5e-5).
        let printed =
            [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
        for r in 0..3 {
            for c in 0..3 {
                assert!((SRGB_TO_XYZ[r][c] - printed[r][c]).abs() < 1e-4, "printed M[{r}][{c}]");
            }
        }
    }

    #[test]
    fn matrices_are_inverse() {
        let id = LINEAR_SRGB_TO_XYZ * XYZ_TO_LINEAR_SRGB;
        // f32 storage of 16-digit constants: products accurate to ~1e-7, sums of 3 → 1e-6.
        let err = (id - Mat3::IDENTITY).to_cols_array().iter().fold(0.0f32, |m, v| m.max(v.abs()));
        assert!(err < 1e-6, "M·M⁻¹ − I max |.| = {err}");
        let white = linear_srgb_to_xyz(Vec3::ONE);
        let s = white.x + white.y + white.z;
        // f32: 1e-6.
        assert!((white.y - 1.0).abs() < 1e-6, "Y of RGB white = {}", white.y);
        assert!(
            (white.x / s - 0.3127).abs() < 1e-6 && (white.y / s - 0.3290).abs() < 1e-6,
            "white xy"
        );
    }

    #[test]
    fn luminance_weights_are_rec709() {
        for (rgb, want) in
            [(Vec3::X, 0.2126), (Vec3::Y, 0.7152), (Vec3::Z, 0.0722), (Vec3::ONE, 1.0)]
        {
            // 5e-5: BT.709 prints the weights to 4 decimals.
            assert!((luminance(rgb) - want).abs() < 5e-5, "luminance({rgb}) = {}", luminance(rgb));
        }
    }
}
