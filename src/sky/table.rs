//! [`SkyTable`]: the sky (without the sun) tabulated once in a lat-long direction grid, with
//! bilinear reconstruction and luminance importance sampling.
//!
//! **What is stored.** Not radiance at fixed wavelengths but, per cell, the model's
//! [`SpectralBasis`] weights: 3 for Preetham (CIE daylight S0/S1/S2), 1 for Perez (D65), 11
//! for Hošek–Wilkie (band radiances). The models' radiance is linear in these weights, so
//! reconstruction is **exact in λ** (a 16–32 bin wavelength grid would add a λ error on top
//! of the direction error and cost 1.5–10× the memory), and interpolating weights is the same
//! as interpolating the spectrum. Memory: `width·height·channels·4` bytes, e.g.
//! 256 × 128 × 11 × 4 = 1.4 MiB for Hošek–Wilkie.
//!
//! **Layout.** Cell (i, j), i < width, j < height, has its centre at
//! `u = (i + 0.5)/W` → `φ = 2πu` (from +X towards +Z), `v = (j + 0.5)/H` → `θ = πv` (from
//! +Y; row 0 at the zenith), the same convention as [`super::render_latlong`]. The height is
//! even, so the horizon is a cell boundary.
//!
//! **Reconstruction.** Bilinear between the 4 nearest cell centres, wrapping in φ and
//! clamping in θ *within the hemisphere of the query* (never across the horizon), so the
//! hard horizon edge of the models is kept. Radiance is clamped to ≥ 0.
//!
//! **Sampling.** `Distribution2D` over `(u, v)` with cell weights = max luminance over the
//! cell's 3 × 3 neighbourhood (same hemisphere) × sin θ(cell centre). The max makes the
//! weight an upper bound of the bilinear interpolant inside the cell, so the pdf is
//! non-zero wherever the reconstructed radiance is. The solid-angle pdf is
//! `p(u, v)/(2π² sin θ)`.
//!
//! **Environment maps** ([`SkyTable::from_latlong`], used by [`super::envmap`]) are the same
//! table with the map's texels as cells (basis [`SpectralBasis::LinearRgb`]), with no horizon
//! edge (the map's ground is part of the map), any height, and an optional rotation about +Y
//! applied to every lookup, sample, pdf and inversion.
//!
//! **Resolution vs error.** Measured by `tests/sky.rs::sky_table_reconstruction_error`
//! (printed with `--nocapture`): luminance relative error of the table vs the analytic model
//! at 180 000 stratified directions above the horizon (θ < 89.5°), excluding 5° around the
//! sun (including it changes the Hošek–Wilkie numbers by < 0.01 %; Preetham's "all" max is
//! 5.1 / 2.2 / 0.56 %):
//!
//! | sky | 128 × 64 max / rms | 256 × 128 max / rms | 512 × 256 max / rms |
//! |---|---|---|---|
//! | Hošek–Wilkie T 3, albedo 0.3, sun 20° | 10.6 % / 0.76 % | 1.9 % / 0.22 % | 0.91 % / 0.071 % |
//! | Preetham T 3, sun 20° | 2.2 % / 0.084 % | 0.29 % / 0.016 % | 0.032 % / 0.004 % |
//! | Hošek–Wilkie T 2, albedo 0.1, sun 60° | 5.1 % / 0.54 % | 1.1 % / 0.16 % | 0.43 % / 0.047 % |
//!
//! The maxima sit in the last row above the horizon (steep gradation, constant
//! extrapolation between the last cell centre and the horizon); rms falls ≈ 3–4× per
//! doubling. Memory for Hošek–Wilkie: 0.34 / 1.4 / 5.5 MiB (weights) plus the sampling CDFs.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::model::{MAX_BASIS_CHANNELS, SkyModel, SpectralBasis};
use crate::sampling::Distribution2D;
use crate::spectral::{SampledSpectrum, SampledWavelengths};

/// A tabulated sky: basis weights on a lat-long grid plus an importance-sampling distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyTable {
    width: usize,
    height: usize,
    basis: SpectralBasis,
    channels: usize,
    /// `data[(j·width + i)·channels + c]`.
    data: Vec<f32>,
    /// Film-convention Y of each basis channel (∫B_c ȳ dλ / ∫ȳ dλ).
    channel_y: [f32; MAX_BASIS_CHANNELS],
    dist: Distribution2D,
    /// Analytic skies: never interpolate across the horizon (see the module docs).
    horizon_edge: bool,
    /// (cos, sin) of the rotation about +Y; `None` = unrotated.
    rotation: Option<(f32, f32)>,
}

/// Lat-long coordinates `(u, v)` ∈ [0, 1]² and sin θ of a unit direction (+Y up).
#[inline]
pub(crate) fn direction_to_uv(w: Vec3) -> (Vec2, f32) {
    let rho = w.x.hypot(w.z);
    let theta = rho.atan2(w.y);
    let mut phi = w.z.atan2(w.x);
    if phi < 0.0 {
        phi += TAU;
    }
    let u = (phi / TAU).clamp(0.0, 1.0);
    let v = (theta / PI).clamp(0.0, 1.0);
    let u = if u.is_finite() { u } else { 0.0 };
    let v = if v.is_finite() { v } else { 0.0 };
    (Vec2::new(u, v), theta.sin().max(0.0))
}

/// Unit direction of lat-long coordinates `(u, v)` and its sin θ.
#[inline]
pub(crate) fn uv_to_direction(p: Vec2) -> (Vec3, f32) {
    let (st, ct) = (PI * p.y).sin_cos();
    let (sp, cp) = (TAU * p.x).sin_cos();
    (Vec3::new(st * cp, ct, st * sp), st.max(0.0))
}

impl SkyTable {
    /// Default table width (cells in φ).
    pub const DEFAULT_WIDTH: u32 = 256;
    /// Default table height (cells in θ).
    pub const DEFAULT_HEIGHT: u32 = 128;

    /// Tabulate `model` on a `width × height` grid (width ≥ 4 and height ≥ 2; height is rounded
    /// up to an even number so the horizon is a cell edge; both capped at 8192). Evaluates the
    /// model `width·height` times.
    pub fn new(model: &SkyModel, width: u32, height: u32) -> Self {
        let w = (width.clamp(4, 8192)) as usize;
        let h = (height.clamp(2, 8192) as usize).next_multiple_of(2);
        let basis = model.basis();
        let channels = basis.channels();
        let mut data = vec![0.0f32; w * h * channels];
        // Rows in parallel (the physical sky ray-marches every cell); deterministic.
        data.par_chunks_mut(w * channels).enumerate().for_each(|(j, drow)| {
            for i in 0..w {
                let p = Vec2::new((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
                let (dir, _) = uv_to_direction(p);
                let wts = model.basis_weights(dir);
                drow[i * channels..(i + 1) * channels].copy_from_slice(&wts[..channels]);
            }
        });
        Self::build(basis, w, h, data, true, 0.0)
    }

    /// A table from given lat-long cells (an environment map): `weights[(j·width + i)·C + c]`
    /// are the `C = basis.channels()` basis weights of cell (i, j), in the layout of the
    /// module docs (row 0 at the zenith). Unlike [`Self::new`] there is no horizon edge:
    /// interpolation and the sampling weights run across the horizon (clamped only at the
    /// poles), and any height ≥ 1 is kept. `rotation_deg` turns the table about +Y: a cell
    /// at azimuth φ appears at azimuth φ + rotation (the sense of `--sun-azimuth`, from +X
    /// towards +Z). Non-finite or negative weights are set to 0. `None` when the sizes do not
    /// match or exceed 8192 × 8192.
    pub fn from_latlong(
        basis: SpectralBasis,
        width: usize,
        height: usize,
        mut weights: Vec<f32>,
        rotation_deg: f32,
    ) -> Option<Self> {
        let ok = (1..=8192).contains(&width)
            && (1..=8192).contains(&height)
            && weights.len() == width * height * basis.channels()
            && rotation_deg.is_finite();
        if !ok {
            return None;
        }
        for v in &mut weights {
            if !(v.is_finite() && *v > 0.0) {
                *v = 0.0;
            }
        }
        Some(Self::build(basis, width, height, weights, false, rotation_deg.to_radians()))
    }

    fn build(
        basis: SpectralBasis,
        w: usize,
        h: usize,
        data: Vec<f32>,
        horizon_edge: bool,
        rotation_rad: f32,
    ) -> Self {
        let channels = basis.channels();
        let xyz = basis.channel_xyz();
        let channel_y = xyz.map(|c| c.y);
        let lum: Vec<f32> = (0..w * h)
            .map(|cell| {
                let y: f32 = (0..channels).map(|c| data[cell * channels + c] * channel_y[c]).sum();
                if y.is_finite() && y > 0.0 { y } else { 0.0 }
            })
            .collect();
        let half = h / 2;
        let mut weights = vec![0.0f32; w * h];
        for j in 0..h {
            let (lo, hi) = match (horizon_edge, j < half) {
                (true, true) => (0, half - 1),
                (true, false) => (half, h - 1),
                (false, _) => (0, h - 1),
            };
            let sin_t = (PI * (j as f32 + 0.5) / h as f32).sin();
            for i in 0..w {
                let mut m = 0.0f32;
                for dj in -1i64..=1 {
                    let jj = (j as i64 + dj).clamp(lo as i64, hi as i64) as usize;
                    for di in -1i64..=1 {
                        let ii = (i as i64 + di).rem_euclid(w as i64) as usize;
                        m = m.max(lum[jj * w + ii]);
                    }
                }
                weights[j * w + i] = m * sin_t;
            }
        }
        let dist = Distribution2D::new(&weights, w, h);
        let (sin_r, cos_r) = rotation_rad.sin_cos();
        Self {
            width: w,
            height: h,
            basis,
            channels,
            data,
            channel_y,
            dist,
            horizon_edge,
            rotation: (rotation_rad != 0.0).then_some((cos_r, sin_r)),
        }
    }

    /// World direction → table direction (undo the rotation about +Y).
    #[inline]
    fn to_table(&self, w: Vec3) -> Vec3 {
        match self.rotation {
            None => w,
            Some((c, s)) => Vec3::new(w.x * c + w.z * s, w.y, -w.x * s + w.z * c),
        }
    }

    /// Table direction → world direction.
    #[inline]
    fn to_world(&self, w: Vec3) -> Vec3 {
        match self.rotation {
            None => w,
            Some((c, s)) => Vec3::new(w.x * c - w.z * s, w.y, w.x * s + w.z * c),
        }
    }

    /// Cells in φ.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Cells in θ (even).
    pub fn height(&self) -> usize {
        self.height
    }

    /// The spectral basis of the stored weights.
    pub fn basis(&self) -> SpectralBasis {
        self.basis
    }

    /// Bytes used by the weight table (excluding the sampling distribution).
    pub fn memory_bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<f32>()
    }

    /// Bilinearly interpolated basis weights towards unit `w` (see the module docs).
    #[inline]
    fn weights(&self, w: Vec3) -> [f32; MAX_BASIS_CHANNELS] {
        let w = self.to_table(w);
        let (p, _) = direction_to_uv(w);
        let (wd, h) = (self.width, self.height);
        let half = h / 2;
        let (lo, hi) = match (self.horizon_edge, w.y >= 0.0) {
            (true, true) => (0, half - 1),
            (true, false) => (half, h - 1),
            (false, _) => (0, h - 1),
        };
        let x = p.x * wd as f32 - 0.5;
        let x0 = x.floor();
        let fx = x - x0;
        let i0 = (x0 as i64).rem_euclid(wd as i64) as usize;
        let i1 = (i0 + 1) % wd;
        let y = (p.y * h as f32 - 0.5).clamp(lo as f32, hi as f32);
        let j0 = (y.floor() as usize).clamp(lo, hi);
        let j1 = (j0 + 1).min(hi);
        let fy = (y - j0 as f32).clamp(0.0, 1.0);
        let c = self.channels;
        let at = |i: usize, j: usize, k: usize| self.data[(j * wd + i) * c + k];
        let mut out = [0.0f32; MAX_BASIS_CHANNELS];
        for (k, o) in out.iter_mut().enumerate().take(c) {
            let a = at(i0, j0, k) + (at(i1, j0, k) - at(i0, j0, k)) * fx;
            let b = at(i0, j1, k) + (at(i1, j1, k) - at(i0, j1, k)) * fx;
            *o = a + (b - a) * fy;
        }
        out
    }

    /// Reconstructed sky radiance (W·m⁻²·sr⁻¹·nm⁻¹, ≥ 0) towards unit `w` at `lambda`.
    /// Allocation-free.
    #[inline]
    pub fn radiance(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let wts = self.weights(w);
        SampledSpectrum::from_fn(|i| self.basis.eval(&wts, lambda.lambda(i)))
    }

    /// Reconstructed film-convention luminance Y (`∫ L ȳ dλ / ∫ȳ dλ`, W·m⁻²·sr⁻¹·nm⁻¹ —
    /// multiply by 683·106.857 for cd/m²) towards unit `w`, ≥ 0.
    pub fn luminance(&self, w: Vec3) -> f32 {
        let wts = self.weights(w);
        let y: f32 = (0..self.channels).map(|c| wts[c] * self.channel_y[c]).sum();
        if y.is_finite() && y > 0.0 { y } else { 0.0 }
    }

    /// Sample a direction from `u` ∈ [0, 1)²; returns `(w, pdf)` with the solid-angle pdf
    /// (sr⁻¹). A pdf of 0 (only at the exact poles, probability 0) means "discard".
    pub fn sample(&self, u: Vec2) -> (Vec3, f32) {
        let (p, pdf_uv) = self.dist.sample(u);
        let (w, sin_t) = uv_to_direction(p);
        let pdf = if sin_t > 0.0 { pdf_uv / (2.0 * PI * PI * sin_t) } else { 0.0 };
        (self.to_world(w), if pdf.is_finite() { pdf } else { 0.0 })
    }

    /// Solid-angle pdf (sr⁻¹) of [`Self::sample`] at unit direction `w`.
    pub fn pdf(&self, w: Vec3) -> f32 {
        let (p, sin_t) = direction_to_uv(self.to_table(w));
        if !(sin_t > 0.0) {
            return 0.0;
        }
        let pdf = self.dist.pdf(p) / (2.0 * PI * PI * sin_t);
        if pdf.is_finite() { pdf } else { 0.0 }
    }

    /// Inverse of [`Self::sample`]: the `u` ∈ [0, 1]² that maps to direction `w`.
    pub fn invert(&self, w: Vec3) -> Vec2 {
        let (p, _) = direction_to_uv(self.to_table(w));
        self.dist.invert(p)
    }
}
