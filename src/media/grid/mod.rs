//! Dense voxel density grids over the unit cube, with trilinear lookup, a raw file format,
//! and a procedural fBm cloud.
//!
//! Layout: this file holds [`DensityGrid`] and its lookup; `file.rs` the raw `BRUMEGRID1`
//! format (read and write), `cloud.rs` the procedural cloud, `ray.rs` a ray's overlap with
//! the unit cube and a reference optical depth, `error.rs` the errors and size limits.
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
//! Nothing in the per-sample path (`density`) allocates or panics.

mod cloud;
mod error;
mod file;
mod ray;

use glam::Vec3;

pub use cloud::MAX_PROCEDURAL_RESOLUTION;
use error::voxel_count;
pub use error::{GridError, GridErrorKind, MAX_VOXELS};
pub use file::RAW_GRID_MAGIC;
pub use ray::{grid_optical_depth_reference, unit_cube_overlap};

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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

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
}
