//! Lat-long HDRI environment maps (OpenEXR `.exr`, Radiance `.hdr`) as a sky: loading,
//! validation, RGB → spectrum, and the importance-sampled [`SkyTable`] they become.
//!
//! **Convention** (exactly that of `brume sky` / [`super::render_latlong`], so a map written
//! by `brume sky` reads back as the same sky): +Y up; column u = (i + 0.5)/W → azimuth
//! φ = 2πu measured from +X towards +Z; row v = (j + 0.5)/H with row 0 at the top → polar
//! angle θ = πv from +Y; direction (sin θ cos φ, cos θ, sin θ sin φ). The map must be 2:1
//! (W = 2H); anything else is an error, since it is most likely a cube map, a cross or a
//! cropped panorama. `rotation_deg` turns the map about +Y so that content at azimuth φ
//! appears at φ + rotation (the sense of `--sun-azimuth`). Maps from software that puts the
//! image centre straight ahead along −Z need a rotation of 90°.
//!
//! **Units.** Texels are linear Rec. 709 radiance in the film's units (the convention of
//! `brume sky` and of brume's own EXR output: RGB (1, 1, 1) has film luminance Y = 1,
//! which is 683 × 106.857 ≈ 73 000 cd/m²), times `scale` (≥ 0, default 1). Maps from
//! elsewhere are usually relative: set `scale` to taste, or to match a known luminance.
//!
//! **Spectra.** Texel RGB becomes radiance through the *linear* illuminant basis of
//! [`crate::spectral::rgb_basis`] (basis [`SpectralBasis::LinearRgb`]): three smooth,
//! non-negative spectra whose film XYZ are the Rec. 709 primaries, so the film reproduces an
//! in-gamut texel's RGB exactly, and bilinear interpolation of texels is interpolation of
//! spectra. **Out-of-gamut texels** (a negative component, from a wider-gamut source or
//! filtering ringing) are desaturated towards their own luminance, `rgb' = Y + t(rgb − Y)`
//! with the largest t ∈ [0, 1] that makes every component ≥ 0: luminance and hue are kept,
//! saturation is lost. Texels with luminance ≤ 0 become black. Radiance is therefore never
//! negative. **Non-finite texels** (NaN, ±∞) are an error naming the texel: they would make
//! the map's power, and so its sampling, meaningless.
//!
//! **Size.** Maps wider than [`MAX_ENVMAP_WIDTH`] are box-filtered by 2 until they fit
//! (energy is kept; reported by [`EnvMapStats`]). Memory: 12 bytes per texel for the RGB
//! weights plus ≈ 8 for the sampling CDFs (a 4096 × 2048 map: ≈ 170 MiB).
//!
//! **Sampling** is the sky's: luminance × sin θ over the lat-long cells with a 2D
//! distribution (see [`super::table`]), so NEE, MIS and `LightSet` treat an envmap exactly as
//! the tabulated analytic sky. The sun of a map is whatever bright texels it has; no
//! separate sun light is added.

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::model::SpectralBasis;
use super::table::SkyTable;
use crate::spectral::luminance;

/// Widest map kept at full resolution (texels); wider maps are halved until they fit.
pub const MAX_ENVMAP_WIDTH: usize = 8192;

/// Why an environment map could not be used; always names the file.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", path.display())]
pub struct EnvMapError {
    /// The map file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub kind: EnvMapErrorKind,
}

/// What is wrong with an environment map.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvMapErrorKind {
    /// The file is missing or unreadable.
    #[error("cannot read environment map: {0}")]
    Io(std::io::Error),
    /// Not `.exr` or `.hdr`.
    #[error("unknown environment map format \"{0}\" (expected .exr or .hdr)")]
    UnknownFormat(String),
    /// The decoder rejected the file (corrupt, truncated, no RGB channels, ...).
    #[error("cannot decode environment map: {0}")]
    Decode(String),
    /// The image is not a 2:1 lat-long map.
    #[error(
        "environment map is {width}×{height}, not a 2:1 lat-long (equirectangular) map \
         (width must be twice the height)"
    )]
    NotLatLong {
        /// Width, texels.
        width: usize,
        /// Height, texels.
        height: usize,
    },
    /// A texel is NaN or infinite.
    #[error("environment map texel ({x}, {y}) is not finite: {value:?}")]
    NonFinite {
        /// Column.
        x: usize,
        /// Row (0 = top).
        y: usize,
        /// The RGB read.
        value: [f32; 3],
    },
    /// `scale` or `rotation` out of range.
    #[error("{0}")]
    InvalidOption(String),
}

/// A decoded lat-long map: linear Rec. 709 RGB, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMapImage {
    /// Width, texels (= 2 × height).
    pub width: usize,
    /// Height, texels.
    pub height: usize,
    /// `rgb[j·width + i]`.
    pub rgb: Vec<Vec3>,
}

/// What [`envmap_table`] did to a map (for `brume info` and the render notes).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMapStats {
    /// Size of the file's image.
    pub source_size: (usize, usize),
    /// Size of the table (smaller when the map was box-filtered).
    pub table_size: (usize, usize),
    /// Texels with a negative component that were desaturated (or zeroed).
    pub desaturated: usize,
}

fn err(path: &Path, kind: EnvMapErrorKind) -> EnvMapError {
    EnvMapError { path: path.to_path_buf(), kind }
}

/// Load and validate a lat-long map (`.exr` or `.hdr`, case-insensitive extension): 2:1,
/// every texel finite. Negative components are kept here (see [`envmap_table`]).
pub fn load_envmap_image(path: &Path) -> Result<EnvMapImage, EnvMapError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "exr" && ext != "hdr" {
        return Err(err(path, EnvMapErrorKind::UnknownFormat(ext)));
    }
    // Existence and readability first, so a missing file is not reported as "corrupt".
    let file = std::fs::File::open(path).map_err(|e| err(path, EnvMapErrorKind::Io(e)))?;
    let (width, height, rgb) = if ext == "exr" {
        drop(file);
        let (w, h, px) = crate::io::read_exr(path).map_err(|e| {
            let msg = match e {
                crate::io::OutputError::Exr { source, .. } => source.to_string(),
                other => other.to_string(),
            };
            err(path, EnvMapErrorKind::Decode(msg))
        })?;
        (w as usize, h as usize, px)
    } else {
        let decoder = image::codecs::hdr::HdrDecoder::new(std::io::BufReader::new(file))
            .map_err(|e| err(path, EnvMapErrorKind::Decode(e.to_string())))?;
        let img = image::DynamicImage::from_decoder(decoder)
            .map_err(|e| err(path, EnvMapErrorKind::Decode(e.to_string())))?
            .into_rgb32f();
        let (w, h) = img.dimensions();
        let px = img.pixels().map(|p| Vec3::from_array(p.0)).collect();
        (w as usize, h as usize, px)
    };
    if height == 0 || width != 2 * height || rgb.len() != width * height {
        return Err(err(path, EnvMapErrorKind::NotLatLong { width, height }));
    }
    if let Some(k) = rgb.iter().position(|c| !c.is_finite()) {
        return Err(err(
            path,
            EnvMapErrorKind::NonFinite { x: k % width, y: k / width, value: rgb[k].to_array() },
        ));
    }
    Ok(EnvMapImage { width, height, rgb })
}

/// Desaturate an RGB with a negative component towards its luminance (see the module docs);
/// returns the colour and whether it changed. Never returns a negative component.
pub fn gamut_map(rgb: Vec3) -> (Vec3, bool) {
    if rgb.min_element() >= 0.0 {
        return (rgb, false);
    }
    let y = luminance(rgb);
    if y.is_nan() || y <= 0.0 {
        return (Vec3::ZERO, true);
    }
    // Largest t with y + t (c − y) ≥ 0 for every component c < 0 (c < 0 < y).
    let t = rgb.to_array().iter().filter(|c| **c < 0.0).fold(1.0f32, |t, &c| t.min(y / (y - c)));
    ((Vec3::splat(y) + (rgb - Vec3::splat(y)) * t).max(Vec3::ZERO), true)
}

/// 2 × 2 box filter (odd trailing rows/columns are averaged over what exists).
fn halve(w: usize, h: usize, rgb: &[Vec3]) -> (usize, usize, Vec<Vec3>) {
    let (nw, nh) = (w.div_ceil(2), h.div_ceil(2));
    let mut out = Vec::with_capacity(nw * nh);
    for j in 0..nh {
        for i in 0..nw {
            let (mut s, mut n) = (Vec3::ZERO, 0.0f32);
            for y in 2 * j..(2 * j + 2).min(h) {
                for x in 2 * i..(2 * i + 2).min(w) {
                    s += rgb[y * w + x];
                    n += 1.0;
                }
            }
            out.push(s / n);
        }
    }
    (nw, nh, out)
}

/// Check the envmap options: `scale` finite and ≥ 0, `rotation_deg` finite.
pub fn check_envmap_options(scale: f32, rotation_deg: f32) -> Result<(), String> {
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(format!("environment map scale {scale} must be finite and ≥ 0"));
    }
    if !rotation_deg.is_finite() {
        return Err(format!("environment map rotation {rotation_deg}° must be finite"));
    }
    Ok(())
}

/// Turn a decoded map into the sky table: gamut mapping, `scale`, box filtering down to
/// [`MAX_ENVMAP_WIDTH`], rotation. `None` if the options are invalid
/// ([`check_envmap_options`]).
pub fn envmap_table(
    img: &EnvMapImage,
    scale: f32,
    rotation_deg: f32,
) -> Option<(SkyTable, EnvMapStats)> {
    check_envmap_options(scale, rotation_deg).ok()?;
    let mut desaturated = 0;
    let mut rgb: Vec<Vec3> = img
        .rgb
        .iter()
        .map(|&c| {
            let (m, changed) = gamut_map(c);
            desaturated += changed as usize;
            m * scale
        })
        .collect();
    let (mut w, mut h) = (img.width, img.height);
    while w > MAX_ENVMAP_WIDTH {
        (w, h, rgb) = halve(w, h, &rgb);
    }
    let weights: Vec<f32> = rgb.iter().flat_map(|c| c.to_array()).collect();
    let table = SkyTable::from_latlong(SpectralBasis::LinearRgb, w, h, weights, rotation_deg)?;
    let stats =
        EnvMapStats { source_size: (img.width, img.height), table_size: (w, h), desaturated };
    Some((table, stats))
}

/// [`load_envmap_image`] then [`envmap_table`].
pub fn load_envmap(
    path: &Path,
    scale: f32,
    rotation_deg: f32,
) -> Result<(SkyTable, EnvMapStats), EnvMapError> {
    check_envmap_options(scale, rotation_deg)
        .map_err(|m| err(path, EnvMapErrorKind::InvalidOption(m)))?;
    let img = load_envmap_image(path)?;
    envmap_table(&img, scale, rotation_deg).ok_or_else(|| {
        err(path, EnvMapErrorKind::InvalidOption("map too large for the sky table".into()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamut_map_keeps_luminance_and_never_goes_negative() {
        for rgb in [
            Vec3::new(1.2, -0.1, 0.3),
            Vec3::new(-0.5, 2.0, -0.01),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(-1.0, -1.0, -1.0),
            Vec3::new(0.3, 0.4, 0.5),
        ] {
            let (m, changed) = gamut_map(rgb);
            assert!(m.min_element() >= 0.0, "{rgb} → {m}");
            assert_eq!(changed, rgb.min_element() < 0.0, "{rgb}: changed flag");
            let (y0, y1) = (luminance(rgb), luminance(m));
            if y0 > 0.0 {
                // Desaturation towards Y keeps Y up to f32 rounding.
                assert!((y1 - y0).abs() <= 1e-6 * y0.max(1.0), "{rgb}: Y {y0} → {y1}");
            } else {
                assert_eq!(m, Vec3::ZERO, "{rgb}: non-positive luminance → black");
            }
        }
    }

    #[test]
    fn halving_keeps_the_mean() {
        let (w, h) = (6usize, 3usize);
        let rgb: Vec<Vec3> = (0..w * h).map(|k| Vec3::splat(k as f32)).collect();
        let (nw, nh, out) = halve(w, h, &rgb);
        assert_eq!((nw, nh), (3, 2), "halved size");
        // Row 1 of the output averages the single odd input row 2.
        assert_eq!(out[3], Vec3::splat((12.0 + 13.0) / 2.0), "odd row average");
        assert_eq!(out[0], Vec3::splat((0.0 + 1.0 + 6.0 + 7.0) / 4.0), "2×2 average");
    }
}
