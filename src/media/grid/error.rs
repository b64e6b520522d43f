//! Why a density grid could not be built or read ([`GridErrorKind`], and [`GridError`],
//! which names the file), and the size limit every grid obeys ([`MAX_VOXELS`]).

use std::path::{Path, PathBuf};

/// Largest number of voxels a grid may hold (2²⁸ = 268 M voxels, 1 GiB of f32).
pub const MAX_VOXELS: u64 = 1 << 28;

/// Why a density grid could not be built (without the file name; see [`GridError`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GridErrorKind {
    /// Reading or writing failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// The file does not start with [`super::RAW_GRID_MAGIC`].
    #[error("not a BRUMEGRID1 file (bad magic bytes)")]
    BadMagic,
    /// An axis is 0, or the voxel count exceeds [`MAX_VOXELS`].
    #[error(
        "invalid resolution {nx}×{ny}×{nz}: each axis must be ≥ 1 and the product ≤ {MAX_VOXELS}"
    )]
    BadResolution {
        /// Voxels along x.
        nx: u64,
        /// Voxels along y.
        ny: u64,
        /// Voxels along z.
        nz: u64,
    },
    /// The file is shorter or longer than its header implies.
    #[error("file is {actual} bytes, but its header implies {expected}")]
    SizeMismatch {
        /// Size implied by the header, in bytes.
        expected: u64,
        /// Actual size, in bytes.
        actual: u64,
    },
    /// The number of values does not match the resolution.
    #[error("{actual} values given for a grid of {expected} voxels")]
    LengthMismatch {
        /// Voxel count of the resolution.
        expected: u64,
        /// Number of values supplied.
        actual: u64,
    },
    /// A density is NaN or infinite.
    #[error("voxel {index} (x-fastest) is not finite: {value}")]
    NonFinite {
        /// Linear voxel index, x fastest.
        index: u64,
        /// The offending value.
        value: f32,
    },
    /// A density is negative.
    #[error("voxel {index} (x-fastest) is negative: {value}")]
    Negative {
        /// Linear voxel index, x fastest.
        index: u64,
        /// The offending value.
        value: f32,
    },
    /// The OpenVDB reader failed or the file holds no usable float `density` grid.
    #[error("OpenVDB: {0}")]
    Vdb(String),
}

/// A density grid error, naming the file it came from.
#[derive(Debug, thiserror::Error)]
#[error("density grid \"{}\": {kind}", path.display())]
pub struct GridError {
    /// The file being read or written.
    pub path: PathBuf,
    /// What went wrong.
    #[source]
    pub kind: GridErrorKind,
}

impl GridError {
    pub(super) fn new(path: &Path, kind: impl Into<GridErrorKind>) -> Self {
        Self { path: path.to_path_buf(), kind: kind.into() }
    }
}

/// Check a resolution and return its voxel count.
pub(super) fn voxel_count(nx: u64, ny: u64, nz: u64) -> Result<u64, GridErrorKind> {
    let n = nx.checked_mul(ny).and_then(|v| v.checked_mul(nz));
    match n {
        Some(n) if nx >= 1 && ny >= 1 && nz >= 1 && n <= MAX_VOXELS => Ok(n),
        _ => Err(GridErrorKind::BadResolution { nx, ny, nz }),
    }
}
