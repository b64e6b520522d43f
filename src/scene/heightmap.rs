//! Height maps for height fields: SRTM `.hgt` tiles and 16-bit grayscale PNGs.
//!
//! SRTM (NASA Shuttle Radar Topography Mission) `.hgt` files are square grids of
//! big-endian signed 16-bit heights in metres above the geoid, 1201 × 1201 samples for
//! 3-arc-second tiles (3601 × 3601 for 1″), rows from north to south, columns from west to
//! east; −32768 marks a void (no data). Voids are filled here by repeatedly averaging their
//! valid 8-neighbours (a diffusion fill from the rim of each hole inwards).
//!
//! A PNG must be single-channel (grey, 8 or 16 bit); samples map to [0, 1].

use std::path::Path;

use super::error::{SceneError, SceneErrorKind as K};
use super::types::HeightMap;

/// SRTM void marker.
const SRTM_VOID: i16 = -32768;

/// Load a height map by extension (`.hgt` or `.png`, case-insensitive).
pub fn load_heightmap(path: &Path) -> Result<HeightMap, SceneError> {
    let fail =
        |message: String| SceneError::new(path, K::InvalidValue { key: "path".into(), message });
    let ext =
        path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
    let bytes = std::fs::read(path).map_err(|e| SceneError::new(path, K::Io(e)))?;
    match ext.as_str() {
        "hgt" => parse_hgt(&bytes).map_err(fail),
        "png" => parse_png(&bytes).map_err(fail),
        _ => Err(fail(format!("height map .{ext}: expected .hgt (SRTM) or .png (16-bit grey)"))),
    }
}

/// Parse an SRTM tile; the side is inferred from the size (it must be a square).
pub fn parse_hgt(bytes: &[u8]) -> Result<HeightMap, String> {
    if bytes.len() % 2 != 0 {
        return Err(format!("{} bytes: not a grid of 16-bit samples", bytes.len()));
    }
    let n = bytes.len() / 2;
    let side = (n as f64).sqrt().round() as usize;
    if side * side != n || side < 2 {
        return Err(format!("{n} samples: an SRTM tile is a square grid (1201² or 3601²)"));
    }
    let raw: Vec<i16> = bytes.chunks_exact(2).map(|c| i16::from_be_bytes([c[0], c[1]])).collect();
    let mut samples: Vec<f32> = raw.iter().map(|&v| v as f32).collect();
    let void: Vec<bool> = raw.iter().map(|&v| v == SRTM_VOID).collect();
    let voids = void.iter().filter(|&&v| v).count();
    if voids == n {
        return Err("every sample is void (−32768)".into());
    }
    fill_voids(&mut samples, void, side, side);
    Ok(HeightMap { nx: side as u32, nz: side as u32, samples, voids_filled: voids })
}

/// Replace void samples by the mean of their valid 8-neighbours, sweeping until none is left
/// (each sweep fills the voids next to valid data, so a hole closes from its rim inwards).
fn fill_voids(samples: &mut [f32], mut void: Vec<bool>, w: usize, h: usize) {
    let mut left: Vec<usize> = (0..w * h).filter(|&i| void[i]).collect();
    while !left.is_empty() {
        let mut filled = Vec::new();
        for &idx in &left {
            let (x, y) = ((idx % w) as isize, (idx / w) as isize);
            let (mut sum, mut cnt) = (0.0f64, 0u32);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (nx, ny) = (x + dx, y + dy);
                    if (dx, dy) == (0, 0)
                        || nx < 0
                        || ny < 0
                        || nx >= w as isize
                        || ny >= h as isize
                    {
                        continue;
                    }
                    let j = ny as usize * w + nx as usize;
                    if !void[j] {
                        sum += samples[j] as f64;
                        cnt += 1;
                    }
                }
            }
            if cnt > 0 {
                filled.push((idx, (sum / cnt as f64) as f32));
            }
        }
        // Apply after the sweep so the result does not depend on the visiting order.
        for &(idx, v) in &filled {
            samples[idx] = v;
            void[idx] = false;
        }
        left.retain(|&i| void[i]);
        if filled.is_empty() {
            break; // unreachable while a valid sample exists; guards against a loop
        }
    }
}

/// Parse a grey PNG (8- or 16-bit) into samples in [0, 1].
pub fn parse_png(bytes: &[u8]) -> Result<HeightMap, String> {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map_err(|e| format!("PNG: {e}"))?;
    let color = img.color();
    if !matches!(color, image::ColorType::L16 | image::ColorType::L8) {
        return Err(format!("PNG colour type {color:?}: a height map must be greyscale"));
    }
    let g = img.into_luma16();
    let (nx, nz) = g.dimensions();
    if nx < 2 || nz < 2 {
        return Err(format!("{nx}×{nz} PNG: a height field needs at least 2×2 samples"));
    }
    let samples = g.as_raw().iter().map(|&v| v as f32 / 65535.0).collect();
    Ok(HeightMap { nx, nz, samples, voids_filled: 0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hgt(side: usize, f: impl Fn(usize, usize) -> i16) -> Vec<u8> {
        let mut b = Vec::with_capacity(side * side * 2);
        for y in 0..side {
            for x in 0..side {
                b.extend_from_slice(&f(x, y).to_be_bytes());
            }
        }
        b
    }

    #[test]
    fn hgt_is_big_endian_and_voids_are_filled_from_neighbours() {
        let b =
            hgt(
                5,
                |x, y| {
                    if (x, y) == (2, 2) || (x, y) == (3, 2) { SRTM_VOID } else { 300 + x as i16 }
                },
            );
        let m = parse_hgt(&b).expect("valid tile");
        assert_eq!((m.nx, m.nz, m.voids_filled), (5, 5, 2));
        assert_eq!(m.samples[0], 300.0, "big-endian decode");
        assert_eq!(m.samples[4], 304.0);
        let v = m.samples[2 * 5 + 2];
        // Neighbours of (2,2) are columns 1..3 of the rows around it: values 301..303.
        assert!((301.0..=303.0).contains(&v), "filled void {v}");
        assert!(m.samples.iter().all(|s| s.is_finite() && *s > 250.0), "no void left");
    }

    #[test]
    fn bad_hgt_sizes_and_all_void_are_errors() {
        assert!(parse_hgt(&[0u8; 7]).is_err(), "odd byte count");
        assert!(parse_hgt(&[0u8; 12]).is_err(), "6 samples: not square");
        assert!(parse_hgt(&hgt(3, |_, _| SRTM_VOID)).is_err(), "all void");
    }
}
