//! Human-readable descriptions of the media and camera types, in units and words (for
//! `brume info` and messages): `Display` for the medium descriptions, and
//! [`Projection::describe`].
//!
//! Coefficients are m⁻¹ (written `/m`), lengths metres, angles degrees; numbers are printed
//! in their shortest exact form (`0.02`, not `0.019999999`).

use std::fmt;

use super::cameras::Projection;
use super::media::{
    BoundsDesc, CoefficientsDesc, DensityDesc, MediumDesc, PhaseDesc, SpectrumDesc,
};

/// Koschmieder's constant: σ_t(550 nm) = 3.912 / visibility.
const KOSCHMIEDER: f32 = 3.912;

/// A number to at most `digits` significant digits, without trailing zeros
/// (`1.7777` → `1.78` for 3; `0.02` → `0.02`; `40` → `40`).
pub fn round_sig(x: f32, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    let decimals = (digits - 1 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

impl fmt::Display for SpectrumDesc {
    /// `0.02 /m`, `RGB (0.01, 0.02, 0.03) /m`, `tabulated, 5 points 400–700 nm`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpectrumDesc::Constant(v) => write!(f, "{v} /m"),
            SpectrumDesc::Rgb([r, g, b]) => write!(f, "RGB ({r}, {g}, {b}) /m"),
            SpectrumDesc::Table(t) => match (t.first(), t.last()) {
                (Some(a), Some(b)) => {
                    write!(f, "tabulated /m, {} points {}–{} nm", t.len(), a[0], b[0])
                }
                _ => write!(f, "tabulated /m, empty"),
            },
        }
    }
}

impl fmt::Display for CoefficientsDesc {
    /// `σs 0.02 /m, σa 0 /m`, `visibility 40 m (σt 0.0978 /m at 550 nm), albedo 1,
    /// Ångström exponent 0`, `clear air, 1 × sea-level Rayleigh scattering`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CoefficientsDesc::Explicit { sigma_s, sigma_a } => {
                write!(f, "σs {sigma_s}, σa {sigma_a}")
            }
            CoefficientsDesc::Visibility { visibility_m, angstrom_exponent, albedo } => write!(
                f,
                "visibility {visibility_m} m (σt {} /m at 550 nm), albedo {albedo}, Ångström \
                 exponent {angstrom_exponent}",
                round_sig(KOSCHMIEDER / visibility_m, 3)
            ),
            CoefficientsDesc::RayleighAir { scale } => {
                write!(f, "clear air, {scale} × sea-level Rayleigh scattering")
            }
        }
    }
}

impl fmt::Display for DensityDesc {
    /// `homogeneous`, `exponential height fog (base 0 m, scale height 4 m)`, ...
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DensityDesc::Constant => write!(f, "homogeneous"),
            DensityDesc::Height { base_height_m, scale_height_m } => write!(
                f,
                "exponential height fog (base {base_height_m} m, scale height {scale_height_m} m)"
            ),
            DensityDesc::GridFile(p) => write!(f, "voxel grid from {}", p.display()),
            DensityDesc::Noise { resolution, seed } => {
                write!(f, "procedural noise ({resolution}³ voxels, seed {seed})")
            }
        }
    }
}

impl fmt::Display for PhaseDesc {
    /// `isotropic`, `Rayleigh phase`, `HG g 0.75`, `Mie, 10 µm droplets`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PhaseDesc::Isotropic => write!(f, "isotropic phase"),
            PhaseDesc::Rayleigh => write!(f, "Rayleigh phase"),
            PhaseDesc::HenyeyGreenstein { g } => write!(f, "HG g {g:?}"),
            PhaseDesc::Mie { droplet_diameter_um } => {
                write!(f, "Mie phase, {droplet_diameter_um} µm droplets")
            }
        }
    }
}

impl fmt::Display for BoundsDesc {
    /// `everywhere`, `in a box`, `inside mesh "fog_volume"`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BoundsDesc::Infinite => write!(f, "everywhere"),
            BoundsDesc::Box { .. } => write!(f, "in a box"),
            BoundsDesc::Mesh { mesh, .. } => write!(f, "inside mesh \"{}\"", mesh.name),
        }
    }
}

impl fmt::Display for MediumDesc {
    /// `night fog: homogeneous medium, everywhere: visibility 25 m (…), HG g 0.6`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.density {
            DensityDesc::Constant => "homogeneous medium".to_string(),
            ref d @ DensityDesc::Height { .. } => d.to_string(),
            ref d => format!("heterogeneous medium, {d}"),
        };
        write!(f, "{}: {kind}, {}: {}, {}", self.name, self.bounds, self.coefficients, self.phase)
    }
}

impl Projection {
    /// `perspective, vertical field of view 38°, aspect from the image` /
    /// `perspective, vertical field of view 38°, aspect 1.78` / `orthographic, half-extents
    /// 4 × 3 m`.
    pub fn describe(&self) -> String {
        match *self {
            Projection::Perspective { yfov_rad: yfov, aspect } => format!(
                "perspective, vertical field of view {}°, aspect {}",
                round_sig(yfov.to_degrees(), 4),
                aspect.map_or("from the image".to_string(), |a| round_sig(a, 3))
            ),
            Projection::Orthographic { xmag_m: xmag, ymag_m: ymag } => {
                format!("orthographic, half-extents {xmag} × {ymag} m")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn media_read_in_units_and_words() {
        let c = CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.02),
            sigma_a: SpectrumDesc::Constant(0.0),
        };
        assert_eq!(c.to_string(), "σs 0.02 /m, σa 0 /m");
        assert_eq!(PhaseDesc::HenyeyGreenstein { g: 0.0 }.to_string(), "HG g 0.0");
        let m = MediumDesc {
            name: "fog".into(),
            coefficients: c,
            density: DensityDesc::Constant,
            bounds: BoundsDesc::Infinite,
            phase: PhaseDesc::HenyeyGreenstein { g: 0.7 },
        };
        let s = m.to_string();
        assert_eq!(s, "fog: homogeneous medium, everywhere: σs 0.02 /m, σa 0 /m, HG g 0.7");
        let v = CoefficientsDesc::Visibility {
            visibility_m: 40.0,
            angstrom_exponent: 0.0,
            albedo: 1.0,
        };
        assert!(v.to_string().starts_with("visibility 40 m (σt 0.0978 /m at 550 nm)"), "{v}");
    }

    #[test]
    fn projection_and_rounding() {
        let p = Projection::Perspective { yfov_rad: 38f32.to_radians(), aspect: Some(16.0 / 9.0) };
        assert_eq!(p.describe(), "perspective, vertical field of view 38°, aspect 1.78");
        let p = Projection::Perspective { yfov_rad: 0.5, aspect: None };
        assert!(p.describe().ends_with("aspect from the image"), "{}", p.describe());
        assert_eq!(round_sig(1.7777, 3), "1.78");
        assert_eq!(round_sig(40.0, 3), "40");
        assert_eq!(round_sig(0.097_8, 3), "0.0978");
    }
}
