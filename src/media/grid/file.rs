//! The raw density grid file: read and write a [`DensityGrid`] as `BRUMEGRID1`.
//!
//! Format:
//! | bytes | content |
//! |---|---|
//! | 11 | ASCII magic `"BRUMEGRID1\n"` |
//! | 12 | little-endian `u32` `nx`, `ny`, `nz` (each ≥ 1, product ≤ [`super::MAX_VOXELS`]) |
//! | 4·nx·ny·nz | little-endian `f32` densities, **x fastest**, then y, then z |
//!
//! The file size must match exactly; every value must be finite and `≥ 0`. Errors name the file.

use std::io::{Read, Write};
use std::path::Path;

use super::DensityGrid;
use super::error::{GridError, GridErrorKind, voxel_count};

/// Magic bytes at the start of a raw density grid file.
pub const RAW_GRID_MAGIC: &[u8; 11] = b"BRUMEGRID1\n";

impl DensityGrid {
    /// Read a raw `BRUMEGRID1` file (format in the module docs). Rejects bad magic, bad
    /// resolution, wrong size, non-finite and negative densities; the error names `path`.
    pub fn from_raw_file(path: impl AsRef<Path>) -> Result<DensityGrid, GridError> {
        let path = path.as_ref();
        let err = |k: GridErrorKind| GridError::new(path, k);
        let file = std::fs::File::open(path).map_err(|e| err(e.into()))?;
        let actual = file.metadata().map_err(|e| err(e.into()))?.len();
        let mut reader = std::io::BufReader::new(file);
        let mut header = [0u8; 23];
        if actual < header.len() as u64 {
            // Distinguish "not our format" from "truncated header".
            let mut head = Vec::new();
            reader.read_to_end(&mut head).map_err(|e| err(e.into()))?;
            if !RAW_GRID_MAGIC.starts_with(&head[..head.len().min(11)]) {
                return Err(err(GridErrorKind::BadMagic));
            }
            return Err(err(GridErrorKind::SizeMismatch { expected: 23, actual }));
        }
        reader.read_exact(&mut header).map_err(|e| err(e.into()))?;
        if &header[..11] != RAW_GRID_MAGIC {
            return Err(err(GridErrorKind::BadMagic));
        }
        let u =
            |o: usize| u32::from_le_bytes([header[o], header[o + 1], header[o + 2], header[o + 3]]);
        let (nx, ny, nz) = (u(11), u(15), u(19));
        let n = voxel_count(nx as u64, ny as u64, nz as u64).map_err(err)?;
        let expected = 23 + 4 * n;
        if actual != expected {
            return Err(err(GridErrorKind::SizeMismatch { expected, actual }));
        }
        let mut bytes = vec![0u8; 4 * n as usize];
        reader.read_exact(&mut bytes).map_err(|e| err(e.into()))?;
        let mut data = Vec::with_capacity(n as usize);
        for (index, c) in bytes.chunks_exact(4).enumerate() {
            let value = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
            let index = index as u64;
            if !value.is_finite() {
                return Err(err(GridErrorKind::NonFinite { index, value }));
            }
            if value < 0.0 {
                return Err(err(GridErrorKind::Negative { index, value }));
            }
            data.push(value);
        }
        Self::new(nx, ny, nz, data).map_err(err)
    }

    /// Write this grid as a raw `BRUMEGRID1` file (format in the module docs).
    pub fn write_raw_file(&self, path: impl AsRef<Path>) -> Result<(), GridError> {
        let path = path.as_ref();
        let err = |e: std::io::Error| GridError::new(path, e);
        let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(err)?);
        w.write_all(RAW_GRID_MAGIC).map_err(err)?;
        for r in self.res {
            w.write_all(&r.to_le_bytes()).map_err(err)?;
        }
        for v in &self.data {
            w.write_all(&v.to_le_bytes()).map_err(err)?;
        }
        w.flush().map_err(err)
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn tmp_path(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("brume-media-grid-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        dir.join(name)
    }

    #[test]
    fn raw_file_round_trip() {
        let g = DensityGrid::procedural_cloud(12, 4);
        let path = tmp_path("roundtrip.brumegrid");
        g.write_raw_file(&path).expect("write");
        let back = DensityGrid::from_raw_file(&path).expect("read");
        assert_eq!(back, g, "round trip is bit-exact");
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn bad_raw_files_are_rejected_with_path() {
        let header = |nx: u32, ny: u32, nz: u32| {
            let mut b = RAW_GRID_MAGIC.to_vec();
            for v in [nx, ny, nz] {
                b.extend_from_slice(&v.to_le_bytes());
            }
            b
        };
        let with_values = |vals: &[f32]| {
            let mut b = header(vals.len() as u32, 1, 1);
            for v in vals {
                b.extend_from_slice(&v.to_le_bytes());
            }
            b
        };
        let mut long = with_values(&[1.0, 2.0]);
        long.push(0);
        type Case = (&'static str, Vec<u8>, fn(&GridErrorKind) -> bool);
        let cases: Vec<Case> = vec![
            ("magic", b"NOTAGRID!!\n\0\0\0\0\0\0\0\0\0\0\0\0".to_vec(), |k| {
                matches!(k, GridErrorKind::BadMagic)
            }),
            ("short", b"BRUMEG".to_vec(), |k| matches!(k, GridErrorKind::SizeMismatch { .. })),
            ("empty", Vec::new(), |k| matches!(k, GridErrorKind::SizeMismatch { .. })),
            ("zero_axis", header(0, 4, 4), |k| matches!(k, GridErrorKind::BadResolution { .. })),
            ("huge", header(u32::MAX, u32::MAX, u32::MAX), |k| {
                matches!(k, GridErrorKind::BadResolution { .. })
            }),
            ("truncated", header(2, 2, 2), |k| matches!(k, GridErrorKind::SizeMismatch { .. })),
            ("trailing", long, |k| matches!(k, GridErrorKind::SizeMismatch { .. })),
            ("nan", with_values(&[1.0, f32::NAN]), |k| {
                matches!(k, GridErrorKind::NonFinite { index: 1, .. })
            }),
            ("inf", with_values(&[f32::INFINITY]), |k| {
                matches!(k, GridErrorKind::NonFinite { index: 0, .. })
            }),
            ("negative", with_values(&[0.0, 0.0, -0.5]), |k| {
                matches!(k, GridErrorKind::Negative { index: 2, .. })
            }),
        ];
        for (name, bytes, want) in cases {
            let path = tmp_path(&format!("bad_{name}.brumegrid"));
            std::fs::write(&path, &bytes).expect("write fixture");
            let e = DensityGrid::from_raw_file(&path).expect_err(name);
            assert!(want(&e.kind), "{name}: wrong error kind {:?}", e.kind);
            assert!(
                e.to_string().contains(&*path.to_string_lossy()),
                "{name}: message lacks path: {e}"
            );
            let _ = std::fs::remove_file(&path);
        }
        let missing =
            DensityGrid::from_raw_file("/nonexistent/brume/grid.raw").expect_err("missing file");
        assert!(matches!(missing.kind, GridErrorKind::Io(_)), "missing file is an I/O error");
        assert!(
            missing.to_string().contains("/nonexistent/brume/grid.raw"),
            "path in message: {missing}"
        );
    }
}
