//! Dense voxel density grids over the unit cube, with trilinear lookup, a raw file format,
//! and a procedural fBm cloud.
//!
//! # Conventions
//! * A [`DensityGrid`] lives in **grid-local coordinates**: the unit cube `[0, 1]³`. A medium
//!   maps world space to it (its own transform); nothing here knows about world space.
//! * Samples are **voxel-centred**: voxel `(i, j, k)` of an `nx × ny × nz` grid holds the
//!   density at `((i + ½)/nx, (j + ½)/ny, (k + ½)/nz)`.
//! * [`DensityGrid::density`] interpolates **trilinearly**; within half a voxel of a face,
//!   where a neighbour sample is missing, indices **clamp to the edge** (the outermost
//!   samples extend to the faces). **Outside `[0, 1]³` the density is 0** (faces included in
//!   the inside). NaN coordinates give 0.
//! * Densities are dimensionless, finite and `≥ 0` (a medium multiplies them by σ in m⁻¹).
//!
//! # Raw file format (`BRUMEGRID1`)
//! | bytes | content |
//! |---|---|
//! | 11 | ASCII magic `"BRUMEGRID1\n"` |
//! | 12 | little-endian `u32` `nx`, `ny`, `nz` (each ≥ 1, product ≤ [`MAX_VOXELS`]) |
//! | 4·nx·ny·nz | little-endian `f32` densities, **x fastest**, then y, then z |
//!
//! The file size must match exactly; every value must be finite and `≥ 0`. Errors name the file.
//!
//! Nothing in the per-sample path (`density`) allocates or panics.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::sampling::hash3;

/// Magic bytes at the start of a raw density grid file.
pub const RAW_GRID_MAGIC: &[u8; 11] = b"BRUMEGRID1\n";

/// Largest number of voxels a grid may hold (2²⁸ = 268 M voxels, 1 GiB of f32).
pub const MAX_VOXELS: u64 = 1 << 28;

/// Largest resolution per axis accepted by [`DensityGrid::procedural_cloud`].
pub const MAX_PROCEDURAL_RESOLUTION: u32 = 512;

/// Why a density grid could not be built (without the file name; see [`GridError`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GridErrorKind {
    /// Reading or writing failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// The file does not start with [`RAW_GRID_MAGIC`].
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
    fn new(path: &Path, kind: impl Into<GridErrorKind>) -> Self {
        Self { path: path.to_path_buf(), kind: kind.into() }
    }
}

/// Check a resolution and return its voxel count.
fn voxel_count(nx: u64, ny: u64, nz: u64) -> Result<u64, GridErrorKind> {
    let n = nx.checked_mul(ny).and_then(|v| v.checked_mul(nz));
    match n {
        Some(n) if nx >= 1 && ny >= 1 && nz >= 1 && n <= MAX_VOXELS => Ok(n),
        _ => Err(GridErrorKind::BadResolution { nx, ny, nz }),
    }
}

/// A dense, voxel-centred, trilinearly interpolated density grid over `[0, 1]³`
/// (see the module docs for the conventions).
#[derive(Clone, Debug, PartialEq)]
pub struct DensityGrid {
    res: [u32; 3],
    data: Vec<f32>,
    max: f32,
}

impl DensityGrid {
    /// Build from densities `data` (dimensionless, x fastest) at resolution `nx × ny × nz`
    /// (each ≥ 1, product ≤ [`MAX_VOXELS`]). Values are sanitised, not rejected: NaN and
    /// negatives become 0, +∞ becomes `f32::MAX`. Errors only for a bad resolution or a
    /// length mismatch.
    pub fn new(nx: u32, ny: u32, nz: u32, mut data: Vec<f32>) -> Result<Self, GridErrorKind> {
        let n = voxel_count(nx as u64, ny as u64, nz as u64)?;
        if data.len() as u64 != n {
            return Err(GridErrorKind::LengthMismatch { expected: n, actual: data.len() as u64 });
        }
        for v in &mut data {
            *v = if v.is_nan() { 0.0 } else { v.clamp(0.0, f32::MAX) };
        }
        let max = data.iter().copied().fold(0.0, f32::max);
        Ok(Self { res: [nx, ny, nz], data, max })
    }

    /// Build by evaluating `f` at every voxel centre (grid-local coordinates); the results
    /// are sanitised as in [`Self::new`]. Each axis of `res` is clamped to `[1, 1024]` and
    /// the product must stay ≤ [`MAX_VOXELS`] (else the grid is 1×1×1).
    pub fn from_fn(res: [u32; 3], mut f: impl FnMut(Vec3) -> f32) -> Self {
        let [nx, ny, nz] = res.map(|r| r.clamp(1, 1024));
        let [nx, ny, nz] = if voxel_count(nx as u64, ny as u64, nz as u64).is_ok() {
            [nx, ny, nz]
        } else {
            [1, 1, 1]
        };
        let mut data = Vec::with_capacity((nx * ny * nz) as usize);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = Vec3::new(
                        (i as f32 + 0.5) / nx as f32,
                        (j as f32 + 0.5) / ny as f32,
                        (k as f32 + 0.5) / nz as f32,
                    );
                    data.push(f(p));
                }
            }
        }
        // Resolution validated above and length matches by construction.
        Self::new(nx, ny, nz, data).unwrap_or_else(|_| Self {
            res: [1, 1, 1],
            data: vec![0.0],
            max: 0.0,
        })
    }

    /// Resolution `[nx, ny, nz]`.
    pub fn resolution(&self) -> [u32; 3] {
        self.res
    }

    /// All voxel densities, x fastest.
    pub fn voxels(&self) -> &[f32] {
        &self.data
    }

    /// Density of voxel `(i, j, k)`, indices clamped to the grid (clamp-to-edge).
    #[inline]
    pub fn voxel(&self, i: i64, j: i64, k: i64) -> f32 {
        let [nx, ny, nz] = self.res.map(|r| r as i64);
        let (i, j, k) = (i.clamp(0, nx - 1), j.clamp(0, ny - 1), k.clamp(0, nz - 1));
        let idx = ((k * ny + j) * nx + i) as usize;
        self.data.get(idx).copied().unwrap_or(0.0)
    }

    /// Largest voxel density (an upper bound of [`Self::density`] everywhere).
    pub fn max_density(&self) -> f32 {
        self.max
    }

    /// Trilinearly interpolated density at `p_local` (grid-local; 0 outside `[0, 1]³` or for
    /// NaN). Never allocates; the result lies between the smallest and largest of the 8
    /// neighbouring samples (up to f32 rounding).
    #[inline]
    pub fn density(&self, p_local: Vec3) -> f32 {
        let inside = |v: f32| (0.0..=1.0).contains(&v);
        if !(inside(p_local.x) && inside(p_local.y) && inside(p_local.z)) {
            return 0.0;
        }
        let [nx, ny, nz] = self.res;
        // Continuous voxel coordinates: sample i sits at i + ½.
        let gx = p_local.x * nx as f32 - 0.5;
        let gy = p_local.y * ny as f32 - 0.5;
        let gz = p_local.z * nz as f32 - 0.5;
        let (fx, fy, fz) = (gx.floor(), gy.floor(), gz.floor());
        let (tx, ty, tz) = (gx - fx, gy - fy, gz - fz);
        let (x0, y0, z0) = (fx as i64, fy as i64, fz as i64);
        let lerp = |a: f32, b: f32, t: f32| a + t * (b - a);
        let v = |di: i64, dj: i64, dk: i64| self.voxel(x0 + di, y0 + dj, z0 + dk);
        let c00 = lerp(v(0, 0, 0), v(1, 0, 0), tx);
        let c10 = lerp(v(0, 1, 0), v(1, 1, 0), tx);
        let c01 = lerp(v(0, 0, 1), v(1, 0, 1), tx);
        let c11 = lerp(v(0, 1, 1), v(1, 1, 1), tx);
        let c0 = lerp(c00, c10, ty);
        let c1 = lerp(c01, c11, ty);
        lerp(c0, c1, tz).max(0.0)
    }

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

    /// A procedural cumulus-like cloud: 5-octave fBm of gradient noise (Perlin 1985/2002
    /// style; own implementation below) modulating a soft sphere of radius ≈ 0.95·½ centred in
    /// the cube, remapped to densities in `[0, 1]` (1 near the core, exactly 0 outside the
    /// sphere and at the cube's faces and corners).
    ///
    /// `resolution` (voxels per axis) is clamped to `[1, MAX_PROCEDURAL_RESOLUTION]`; `seed`
    /// selects the noise lattice. Deterministic.
    pub fn procedural_cloud(resolution: u32, seed: u32) -> DensityGrid {
        let r = resolution.clamp(1, MAX_PROCEDURAL_RESOLUTION);
        Self::from_fn([r; 3], |p| cloud_density(p, seed))
    }
}

/// Cloud density at grid-local `p`, in [0, 1].
fn cloud_density(p: Vec3, seed: u32) -> f32 {
    let r = (p - Vec3::splat(0.5)).length() * 2.0; // 0 at the centre, 1 at a face centre
    let falloff = 1.0 - smoothstep(0.45, 0.95, r);
    if falloff <= 0.0 {
        return 0.0;
    }
    let n = fbm(p * 4.0, seed, 5);
    ((falloff * (1.0 + 1.5 * n) - 0.35) / 0.65).clamp(0.0, 1.0)
}

/// Cubic Hermite step from 0 at `e0` to 1 at `e1`.
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Fractional Brownian motion: `Σ 0.5^o · noise(2^o p)` normalised by `Σ 0.5^o`, in ≈ [−1, 1].
fn fbm(p: Vec3, seed: u32, octaves: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut freq) = (0.0, 1.0, 0.0, 1.0);
    for o in 0..octaves {
        sum += amp * gradient_noise(p * freq, seed.wrapping_add(o.wrapping_mul(0x9E37)));
        norm += amp;
        amp *= 0.5;
        freq *= 2.0;
    }
    sum / norm
}

/// 3D gradient noise: at each lattice corner a pseudo-random gradient from the 12 cube-edge
/// directions (Perlin 2002, "Improving Noise"), dotted with the offset and blended with the
/// quintic fade `6t⁵ − 15t⁴ + 10t³`. Lattice hashing uses [`hash3`]. Range ≈ [−1, 1].
fn gradient_noise(p: Vec3, seed: u32) -> f32 {
    const GRADIENTS: [[f32; 3]; 12] = [
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [-1.0, -1.0, 0.0],
        [1.0, 0.0, 1.0],
        [-1.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
        [-1.0, 0.0, -1.0],
        [0.0, 1.0, 1.0],
        [0.0, -1.0, 1.0],
        [0.0, 1.0, -1.0],
        [0.0, -1.0, -1.0],
    ];
    let cell = p.floor();
    let f = p - cell;
    let fade = |t: f32| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let (u, v, w) = (fade(f.x), fade(f.y), fade(f.z));
    let (ix, iy, iz) = (cell.x as i64, cell.y as i64, cell.z as i64);
    let corner = |dx: i64, dy: i64, dz: i64| {
        let h = hash3((ix + dx) as u64 ^ ((seed as u64) << 32), (iy + dy) as u64, (iz + dz) as u64);
        let g = GRADIENTS[(h % 12) as usize];
        let o = f - Vec3::new(dx as f32, dy as f32, dz as f32);
        g[0] * o.x + g[1] * o.y + g[2] * o.z
    };
    let lerp = |a: f32, b: f32, t: f32| a + t * (b - a);
    let x00 = lerp(corner(0, 0, 0), corner(1, 0, 0), u);
    let x10 = lerp(corner(0, 1, 0), corner(1, 1, 0), u);
    let x01 = lerp(corner(0, 0, 1), corner(1, 0, 1), u);
    let x11 = lerp(corner(0, 1, 1), corner(1, 1, 1), u);
    lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)
}

/// The parameter interval `[t_enter, t_exit]` of `[t0, t1] ∩ {t : o + t d ∈ [0, 1]³}` (slab
/// method, Kay & Kajiya 1986), or `None` when it is empty, has zero length, or inputs are
/// NaN. Axes with `d = ±0` are handled exactly (inside the slab ⇔ `0 ≤ o ≤ 1`). `t1` may be
/// +∞; the result is infinite only when `d = 0` on every axis.
#[inline]
pub fn unit_cube_overlap(o: Vec3, d: Vec3, t0: f32, t1: f32) -> Option<(f32, f32)> {
    if t0.is_nan() || t1.is_nan() {
        return None;
    }
    let (mut lo, mut hi) = (t0, t1);
    for a in 0..3 {
        let (oa, da) = (o[a], d[a]);
        if oa.is_nan() || da.is_nan() {
            return None;
        }
        if da == 0.0 {
            if !(0.0..=1.0).contains(&oa) {
                return None;
            }
            continue;
        }
        let inv = 1.0 / da;
        let (mut ta, mut tb) = ((0.0 - oa) * inv, (1.0 - oa) * inv);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        // NaN-safe: a NaN slab bound (∞·0 cannot occur here, but stay defensive) is ignored.
        if ta > lo {
            lo = ta;
        }
        if tb < hi {
            hi = tb;
        }
    }
    if lo < hi { Some((lo, hi)) } else { None }
}

/// Reference optical depth `∫_{t0}^{t1} grid.density(o + t d) dt` (units of `t`, i.e. `|d|`
/// grid-local lengths) by the midpoint rule with `n_steps` (clamped to [1, 10⁸]) steps over
/// the part of `[t0, t1]` inside the unit cube, accumulated in f64. For tests: accurate to
/// O(h²) (the trilinear density is piecewise smooth), slow, allocation-free.
pub fn grid_optical_depth_reference(
    grid: &DensityGrid,
    o_local: Vec3,
    d_local: Vec3,
    t0: f32,
    t1: f32,
    n_steps: u32,
) -> f64 {
    let Some((lo, hi)) = unit_cube_overlap(o_local, d_local, t0, t1) else { return 0.0 };
    if !(hi - lo).is_finite() {
        // d = 0 and infinite range: constant density over an infinite interval.
        return if grid.density(o_local) > 0.0 { f64::INFINITY } else { 0.0 };
    }
    let n = n_steps.clamp(1, 100_000_000);
    let (lo, hi) = (lo as f64, hi as f64);
    let h = (hi - lo) / n as f64;
    let (o, d) = (o_local.as_dvec3(), d_local.as_dvec3());
    let mut sum = 0.0;
    for i in 0..n {
        let t = lo + (i as f64 + 0.5) * h;
        sum += grid.density((o + t * d).as_vec3()) as f64;
    }
    sum * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    fn tmp_path(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("brume-media-grid-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        dir.join(name)
    }

    #[test]
    fn trilinear_reproduces_voxel_centres_and_linear_fields() {
        // A linear field is reproduced exactly by trilinear interpolation between centres.
        let f = |p: Vec3| 1.0 + 2.0 * p.x + 3.0 * p.y + 4.0 * p.z;
        let g = DensityGrid::from_fn([5, 7, 3], f);
        let mut rng = Pcg32::new(3, 3);
        for _ in 0..1000 {
            // Stay ≥ half a voxel from the faces, where clamp-to-edge flattens the field.
            let p = Vec3::new(
                0.1 + 0.8 * rng.next_f32(),
                1.0 / 14.0 + (1.0 - 1.0 / 7.0) * rng.next_f32(),
                1.0 / 6.0 + (1.0 - 1.0 / 3.0) * rng.next_f32(),
            );
            // f32 interpolation of values ≤ 10: a few ulp.
            assert!((g.density(p) - f(p)).abs() < 1e-5, "p {p}: {} vs {}", g.density(p), f(p));
        }
        assert_eq!(
            g.density(Vec3::new(0.1, 1.0 / 14.0, 1.0 / 6.0)),
            g.voxel(0, 0, 0),
            "centre of voxel 0"
        );
    }

    #[test]
    fn clamp_to_edge_inside_and_zero_outside() {
        let g = DensityGrid::from_fn([4, 4, 4], |p| p.x);
        let v0 = g.voxel(0, 0, 0);
        assert_eq!(g.density(Vec3::new(0.0, 0.5, 0.5)), v0, "face x = 0 holds the edge sample");
        assert_eq!(g.density(Vec3::new(0.05, 0.5, 0.5)), v0, "within half a voxel of the face");
        assert_eq!(g.density(Vec3::new(1.0, 0.5, 0.5)), g.voxel(3, 0, 0), "face x = 1");
        for p in [
            Vec3::new(-1e-7, 0.5, 0.5),
            Vec3::new(1.0 + 1e-6, 0.5, 0.5),
            Vec3::splat(f32::NAN),
            Vec3::splat(f32::INFINITY),
        ] {
            assert_eq!(g.density(p), 0.0, "outside {p}");
        }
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

    #[test]
    fn new_validates_shape_and_sanitises_values() {
        assert!(
            matches!(
                DensityGrid::new(2, 2, 2, vec![0.0; 7]),
                Err(GridErrorKind::LengthMismatch { .. })
            ),
            "length"
        );
        assert!(
            matches!(DensityGrid::new(0, 2, 2, vec![]), Err(GridErrorKind::BadResolution { .. })),
            "zero axis"
        );
        let g =
            DensityGrid::new(3, 1, 1, vec![f32::NAN, -2.0, f32::INFINITY]).expect("valid shape");
        assert_eq!(g.voxels(), &[0.0, 0.0, f32::MAX], "NaN/negative → 0, ∞ → MAX");
        assert_eq!(g.max_density(), f32::MAX, "max after sanitising");
    }

    #[test]
    fn procedural_cloud_is_in_unit_range_and_deterministic() {
        let g = DensityGrid::procedural_cloud(32, 7);
        assert_eq!(g.resolution(), [32, 32, 32], "resolution");
        assert!(g.voxels().iter().all(|&v| (0.0..=1.0).contains(&v)), "values in [0, 1]");
        let filled =
            g.voxels().iter().filter(|&&v| v > 0.0).count() as f32 / g.voxels().len() as f32;
        // A cloud, not a cube or nothing: the sphere of radius 0.475 is 45 % of the cube and
        // noise carves it; accept 5–45 % non-empty voxels.
        assert!((0.05..0.45).contains(&filled), "fill fraction {filled}");
        assert!(g.max_density() > 0.9, "dense core, max {}", g.max_density());
        assert_eq!(g.voxel(0, 0, 0), 0.0, "corners are empty");
        assert_eq!(DensityGrid::procedural_cloud(32, 7), g, "deterministic");
        assert_ne!(DensityGrid::procedural_cloud(32, 8), g, "seed changes the cloud");
        assert_eq!(
            DensityGrid::procedural_cloud(0, 1).resolution(),
            [1, 1, 1],
            "resolution clamped up"
        );
    }

    #[test]
    fn unit_cube_overlap_cases() {
        let hit = unit_cube_overlap(Vec3::new(-1.0, 0.5, 0.5), Vec3::X, 0.0, f32::INFINITY);
        assert_eq!(hit, Some((1.0, 2.0)), "axis-aligned entry/exit");
        assert_eq!(
            unit_cube_overlap(Vec3::new(-1.0, 1.5, 0.5), Vec3::X, 0.0, 10.0),
            None,
            "parallel outside"
        );
        assert_eq!(
            unit_cube_overlap(Vec3::new(0.5, 0.5, 0.5), Vec3::new(-0.0, 0.0, 1.0), 0.0, 10.0),
            Some((0.0, 0.5)),
            "-0 component"
        );
        assert_eq!(
            unit_cube_overlap(Vec3::new(0.5, 1.0, 0.5), Vec3::X, 0.0, 10.0),
            Some((0.0, 0.5)),
            "on a face, parallel"
        );
        assert_eq!(
            unit_cube_overlap(Vec3::splat(0.5), Vec3::ZERO, 0.0, f32::INFINITY),
            Some((0.0, f32::INFINITY)),
            "d = 0 inside"
        );
        assert_eq!(unit_cube_overlap(Vec3::splat(0.5), Vec3::X, f32::NAN, 1.0), None, "NaN t0");
        assert_eq!(
            unit_cube_overlap(Vec3::splat(2.0), Vec3::ONE, 0.0, 10.0),
            None,
            "pointing away"
        );
    }

    #[test]
    fn reference_optical_depth_of_constant_grid() {
        let g = DensityGrid::from_fn([3, 3, 3], |_| 2.0);
        let o = Vec3::new(-0.5, 0.25, 0.75);
        let d = Vec3::new(2.0, 0.0, 0.0); // non-unit: t in units of |d|
        let tau = grid_optical_depth_reference(&g, o, d, 0.0, f32::INFINITY, 100);
        // Constant density 2 over t ∈ [0.25, 0.75]: exact up to f64 summation.
        assert!((tau - 1.0).abs() < 1e-9, "τ = {tau}");
    }
}
