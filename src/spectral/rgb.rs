//! RGB → spectrum upsampling with Jakob & Hanika 2019 ("A Low-Dimensional Function Space for
//! Efficient Spectral Upsampling", CGF 38(2)): a reflectance is the sigmoid of a quadratic in
//! wavelength, `r(λ) = s(c0 t² + c1 t + c2)`, `t = (λ − 360 nm) / 470 nm`,
//! `s(x) = ½ + x / (2√(1 + x²))` (paper eq. 3–4; we keep the normalised wavelength `t` of the
//! fit instead of expanding the polynomial in nm, which costs one multiply-add per
//! evaluation and avoids cancellation in f32).
//!
//! The coefficients come from a 3 × 64³ table for linear sRGB (D65) generated at build time by
//! our own optimiser ([`super::rgb2spec_opt`], run from `build.rs`; see that module for why
//! build time), embedded with `include_bytes!` and decoded once into a `LazyLock`. Lookup is
//! trilinear in coefficient space over the paper's max-component parameterisation (§4).
//!
//! Three wrappers, as in pbrt-v4 (`RGBAlbedoSpectrum`, `RGBUnboundedSpectrum`,
//! `RGBIlluminantSpectrum`): albedo (values in [0, 1]), unbounded (any non-negative RGB, e.g.
//! scattering coefficients) and illuminant (unbounded × D65, so linear RGB is emitted radiance
//! relative to the D65 white). Construction does a table lookup (scene-load time); `eval` and
//! `sample` are a few flops and never allocate.

use std::sync::LazyLock;

use glam::Vec3;

use super::rgb2spec_opt::{FIT_LAMBDA_MIN, FIT_LAMBDA_SPAN, decode_table};
use super::{SampledSpectrum, SampledWavelengths, d65};

/// Decoded coefficient table (see [`super::rgb2spec_opt::Table`] for the layout).
struct CoeffTable {
    res: usize,
    z_nodes: Vec<f32>,
    coeffs: Vec<[f32; 3]>,
}

static TABLE: LazyLock<CoeffTable> = LazyLock::new(|| {
    let bytes = include_bytes!(concat!(env!("OUT_DIR"), "/rgb2spec_srgb.bin"));
    match decode_table(bytes) {
        Some((res, z_nodes, coeffs)) => CoeffTable { res, z_nodes, coeffs },
        // Unreachable for a table written by our build.rs; flat 0.5 spectra keep rendering
        // alive and `rgb::tests::table_decodes` fails loudly.
        None => CoeffTable { res: 0, z_nodes: Vec::new(), coeffs: Vec::new() },
    }
});

/// Resolution of the embedded coefficient table (0 if it failed to decode).
#[cfg(test)]
pub(crate) fn table_res() -> usize {
    TABLE.res
}

/// Sigmoid of Jakob & Hanika eq. 3 in f32, saturating for huge or infinite arguments and
/// clamped to [0, 1] against round-off.
#[inline]
fn sigmoid(x: f32) -> f32 {
    if x.is_nan() {
        return 0.0;
    }
    if x.abs() > 1e10 {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    (0.5 + 0.5 * x / (1.0 + x * x).sqrt()).clamp(0.0, 1.0)
}

/// Trilinear table lookup for an RGB with components in [0, 1] and maximum > 0.
fn lookup(rgb: [f32; 3]) -> [f32; 3] {
    let t = &*TABLE;
    let res = t.res;
    if res < 2 || t.coeffs.len() != 3 * res * res * res || t.z_nodes.len() != res {
        return [0.0; 3];
    }
    let l = if rgb[0] >= rgb[1] && rgb[0] >= rgb[2] {
        0
    } else if rgb[1] >= rgb[2] {
        1
    } else {
        2
    };
    let z = rgb[l];
    let scale = (res - 1) as f32;
    let split = |v: f32| {
        let v = (v * scale).clamp(0.0, scale);
        let i = (v as usize).min(res - 2);
        (i, v - i as f32)
    };
    let (xi, dx) = split(rgb[(l + 1) % 3] / z);
    let (yi, dy) = split(rgb[(l + 2) % 3] / z);
    let zi = t.z_nodes.partition_point(|&n| n <= z).saturating_sub(1).min(res - 2);
    let (z0, z1) = (t.z_nodes[zi], t.z_nodes[zi + 1]);
    let dz = if z1 > z0 { ((z - z0) / (z1 - z0)).clamp(0.0, 1.0) } else { 0.0 };
    let at = |zz: usize, yy: usize, xx: usize| {
        t.coeffs[((l * res + zi + zz) * res + yi + yy) * res + xi + xx]
    };
    let mut out = [0.0; 3];
    for (zz, wz) in [(0, 1.0 - dz), (1, dz)] {
        for (yy, wy) in [(0, 1.0 - dy), (1, dy)] {
            for (xx, wx) in [(0, 1.0 - dx), (1, dx)] {
                let w = wz * wy * wx;
                let c = at(zz, yy, xx);
                for k in 0..3 {
                    out[k] += w * c[k];
                }
            }
        }
    }
    out
}

/// Replace NaN by 0 and clamp to `[0, hi]`.
#[inline]
fn sanitize(v: f32, hi: f32) -> f32 {
    if v.is_nan() { 0.0 } else { v.clamp(0.0, hi) }
}

/// A reflectance/albedo spectrum in [0, 1] reproducing a linear sRGB colour under D65.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbAlbedoSpectrum {
    /// Coefficients (c0, c1, c2) in normalised wavelength `t = (λ − 360) / 470`.
    c: [f32; 3],
}

impl RgbAlbedoSpectrum {
    /// Upsample linear sRGB albedo `rgb` (dimensionless; components clamped to [0, 1], NaN
    /// → 0). Exact greys (r = g = b) are spectrally flat with exactly that value, including
    /// black (0) and white (1).
    pub fn new(rgb: Vec3) -> Self {
        let rgb = rgb.to_array().map(|v| sanitize(v, 1.0));
        if rgb[0] == rgb[1] && rgb[1] == rgb[2] {
            // Flat spectrum: s(c2) = v ⇔ c2 = (2v − 1) / √(1 − (2v − 1)²); ±∞ at 0 and 1.
            let u = 2.0 * rgb[0] as f64 - 1.0;
            let c2 = if u >= 1.0 {
                f32::INFINITY
            } else if u <= -1.0 {
                f32::NEG_INFINITY
            } else {
                (u / (1.0 - u * u).sqrt()) as f32
            };
            return Self { c: [0.0, 0.0, c2] };
        }
        Self { c: lookup(rgb) }
    }

    /// Coefficients (c0, c1, c2) of `s(c0 t² + c1 t + c2)`, `t = (λ − 360 nm) / 470 nm`.
    pub fn coefficients(&self) -> [f32; 3] {
        self.c
    }

    /// Reflectance at `lambda_nm` (nm), in [0, 1].
    #[inline]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        let t = (lambda_nm - FIT_LAMBDA_MIN as f32) * (1.0 / FIT_LAMBDA_SPAN as f32);
        if self.c[0] == 0.0 && self.c[1] == 0.0 {
            return sigmoid(self.c[2]); // flat (also keeps ±∞ away from 0·∞)
        }
        sigmoid((self.c[0] * t + self.c[1]) * t + self.c[2])
    }

    /// Reflectance at each sampled wavelength.
    #[inline]
    pub fn sample(&self, l: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::from_fn(|i| self.eval(l.lambda(i)))
    }
}

/// A non-negative spectrum for RGB values that may exceed 1 (e.g. σ_s in m⁻¹, or radiance
/// scale): `2m · albedo(rgb / 2m)` with `m = max(r, g, b)`, so the albedo part sits around
/// 0.5 where the sigmoid fit is best (pbrt-v4 `RGBUnboundedSpectrum`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbUnboundedSpectrum {
    scale: f32,
    rsp: RgbAlbedoSpectrum,
}

impl RgbUnboundedSpectrum {
    /// Upsample linear sRGB `rgb` (same units as the result; negative and NaN components → 0,
    /// components clamped to at most 1e30 so the scale stays finite).
    pub fn new(rgb: Vec3) -> Self {
        let rgb = Vec3::from_array(rgb.to_array().map(|v| sanitize(v, 1e30)));
        let m = rgb.max_element();
        if m <= 0.0 {
            return Self { scale: 0.0, rsp: RgbAlbedoSpectrum::new(Vec3::ZERO) };
        }
        let scale = 2.0 * m;
        Self { scale, rsp: RgbAlbedoSpectrum::new(rgb / scale) }
    }

    /// Scale factor `2·max(r, g, b)` applied to the albedo part.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// Value at `lambda_nm` (nm), in [0, scale].
    #[inline]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        self.scale * self.rsp.eval(lambda_nm)
    }

    /// Values at each sampled wavelength.
    #[inline]
    pub fn sample(&self, l: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::from_fn(|i| self.eval(l.lambda(i)))
    }
}

/// An emission spectrum for linear sRGB radiance: `RgbUnboundedSpectrum(rgb)(λ) · d65(λ)`,
/// where [`d65`] has luminance 1, so RGB (1, 1, 1) is D65 light of luminance Y = 1 and turns
/// back into Rec. 709 (1, 1, 1) on the film (pbrt-v4 `RGBIlluminantSpectrum`). Units: the
/// RGB values are radiance in W·m⁻²·sr⁻¹·nm⁻¹ at the D65 white's normalisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbIlluminantSpectrum {
    rsp: RgbUnboundedSpectrum,
}

impl RgbIlluminantSpectrum {
    /// Upsample linear sRGB radiance `rgb` (negative and NaN components → 0).
    pub fn new(rgb: Vec3) -> Self {
        Self { rsp: RgbUnboundedSpectrum::new(rgb) }
    }

    /// Spectral radiance at `lambda_nm` (nm); 0 outside [360, 830] nm.
    #[inline]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        self.rsp.eval(lambda_nm) * d65(lambda_nm)
    }

    /// Spectral radiance at each sampled wavelength.
    #[inline]
    pub fn sample(&self, l: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::from_fn(|i| self.eval(l.lambda(i)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::{
        color::{linear_srgb_to_xyz, xyz_to_linear_srgb},
        integrate_xyz_1nm, spectrum_to_xyz,
    };

    /// CIE76 ΔE*ab between two XYZ colours, D65 white (Y = 1).
    fn delta_e(a: Vec3, b: Vec3) -> f32 {
        let white = linear_srgb_to_xyz(Vec3::ONE);
        let lab = |xyz: Vec3| {
            let f = |t: f32| {
                let d = 6.0f32 / 29.0;
                if t > d * d * d { t.cbrt() } else { t / (3.0 * d * d) + 4.0 / 29.0 }
            };
            let (fx, fy, fz) = (f(xyz.x / white.x), f(xyz.y / white.y), f(xyz.z / white.z));
            Vec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
        };
        (lab(a) - lab(b)).length()
    }

    /// 1 nm XYZ of an albedo under D65.
    fn reflected_xyz(s: &RgbAlbedoSpectrum) -> Vec3 {
        integrate_xyz_1nm(|l| s.eval(l) * d65(l))
    }

    fn splitmix(state: &mut u64) -> f32 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }

    #[test]
    fn table_decodes() {
        assert_eq!(table_res(), super::super::rgb2spec_opt::TABLE_RES, "embedded table resolution");
    }

    #[test]
    fn white_reflectance_under_d65_gives_d65_xyz() {
        let white = RgbAlbedoSpectrum::new(Vec3::ONE);
        let d65_xyz = integrate_xyz_1nm(d65);
        let xyz = reflected_xyz(&white);
        // Brief: within 0.5 % (here it is exact, the grey path is flat 1).
        let rel = ((xyz - d65_xyz) / d65_xyz).abs().max_element();
        assert!(rel < 5e-3, "white albedo under D65: {xyz} vs D65 {d65_xyz}");
        assert!((xyz.y - 1.0).abs() < 1e-5, "Y = {} (unit-luminance D65)", xyz.y);

        // A near-white that is not an exact grey goes through the table, not the flat path:
        // same 0.5 % bound against its own target XYZ.
        let near = Vec3::new(1.0, 1.0, 0.999);
        let xyz_near = reflected_xyz(&RgbAlbedoSpectrum::new(near));
        let want_near = linear_srgb_to_xyz(near);
        let rel = ((xyz_near - want_near) / want_near).abs().max_element();
        assert!(rel < 5e-3, "near-white {near}: {xyz_near} vs {want_near}");

        // Monte Carlo with the hero-wavelength visible sampler must converge to the same.
        // N = 20 000 random u (fixed seed); the standard error is estimated from the samples
        // and we require agreement within 4 standard errors (a correct estimator fails with
        // probability ≈ 6e-5 per component, by the CLT) and within the brief's 0.5 %.
        let n = 20_000;
        let mut sum = [0.0f64; 3];
        let mut sum2 = [0.0f64; 3];
        let mut state = 7u64;
        for _ in 0..n {
            let l = SampledWavelengths::sample_visible(splitmix(&mut state));
            let s = white.sample(&l) * SampledSpectrum::from_fn(|i| d65(l.lambda(i)));
            let e = spectrum_to_xyz(s, &l);
            for k in 0..3 {
                sum[k] += e[k] as f64;
                sum2[k] += (e[k] as f64).powi(2);
            }
        }
        for k in 0..3 {
            let mean = sum[k] / n as f64;
            let se = ((sum2[k] / n as f64 - mean * mean).max(0.0) / (n - 1) as f64).sqrt();
            let want = d65_xyz[k] as f64;
            assert!(
                (mean - want).abs() < 4.0 * se && ((mean - want) / want).abs() < 5e-3,
                "MC XYZ[{k}] = {mean} ± {se}, 1 nm = {want}"
            );
        }
    }

    #[test]
    fn albedo_spectra_stay_in_unit_interval() {
        // Dense grid (17³ incl. faces/edges/corners) + 2000 random points, each spectrum
        // evaluated every 2 nm and at the range ends.
        let check = |rgb: Vec3| {
            let s = RgbAlbedoSpectrum::new(rgb);
            for k in 0..=236 {
                let l = (360.0 + 2.0 * k as f32).min(830.0);
                let v = s.eval(l);
                assert!((0.0..=1.0).contains(&v), "rgb {rgb}: r({l}) = {v} outside [0, 1]");
            }
        };
        for r in 0..=16 {
            for g in 0..=16 {
                for b in 0..=16 {
                    check(Vec3::new(r as f32, g as f32, b as f32) / 16.0);
                }
            }
        }
        let mut state = 11u64;
        for _ in 0..2000 {
            check(Vec3::new(splitmix(&mut state), splitmix(&mut state), splitmix(&mut state)));
        }
        // Out-of-range input is clamped, not extrapolated.
        check(Vec3::new(2.0, -1.0, f32::NAN));
    }

    #[test]
    fn albedo_round_trips_colours() {
        // Macbeth ColorChecker linear-sRGB values (approximate, BabelColor 2012 averages
        // converted to linear sRGB and clipped to [0, 1]), sRGB primaries/secondaries at
        // full and half strength, and greys.
        let colours: [[f32; 3]; 22] = [
            [0.173, 0.080, 0.057], // dark skin
            [0.559, 0.301, 0.224], // light skin
            [0.117, 0.196, 0.336], // blue sky
            [0.106, 0.151, 0.052], // foliage
            [0.236, 0.219, 0.434], // blue flower
            [0.134, 0.514, 0.408], // bluish green
            [0.682, 0.198, 0.027], // orange
            [0.060, 0.102, 0.391], // purplish blue
            [0.548, 0.083, 0.112], // moderate red
            [0.106, 0.044, 0.140], // purple
            [0.339, 0.503, 0.044], // yellow green
            [0.749, 0.361, 0.022], // orange yellow
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
            [1.0, 0.0, 1.0],
            [0.5, 0.25, 0.1],
            [0.18, 0.18, 0.18],
            [0.9, 0.9, 0.9],
            [0.03, 0.03, 0.03],
        ];
        for c in colours {
            let rgb = Vec3::from_array(c);
            let xyz = reflected_xyz(&RgbAlbedoSpectrum::new(rgb));
            let target = linear_srgb_to_xyz(rgb);
            let de = delta_e(xyz, target);
            // ΔE*ab < 0.25, a quarter of the ~1.0 just-noticeable difference. The optimiser
            // reaches < 1e-2 at table nodes (same 1 nm integral as here); the rest is
            // trilinear interpolation of coefficients between nodes (measured ≤ 0.14, for
            // the orange patch).
            assert!(de < 0.25, "rgb {rgb}: ΔE76 = {de} (got {xyz}, want {target})");
            let back = xyz_to_linear_srgb(xyz);
            // Component error < 2e-3 absolute (half an 8-bit sRGB step at mid grey).
            assert!((back - rgb).abs().max_element() < 2e-3, "rgb {rgb} round-trips to {back}");
        }
        // Random colours anywhere in the cube (not on table nodes).
        let mut state = 5u64;
        let mut worst = (0.0f32, Vec3::ZERO);
        for _ in 0..500 {
            let rgb = Vec3::new(splitmix(&mut state), splitmix(&mut state), splitmix(&mut state));
            let de = delta_e(reflected_xyz(&RgbAlbedoSpectrum::new(rgb)), linear_srgb_to_xyz(rgb));
            if de > worst.0 {
                worst = (de, rgb);
            }
        }
        // Random points land between nodes, including highly saturated ones next to the
        // cube's edges where the coefficients bend fastest (measured worst 0.26 at
        // (0.81, 0.25, 0.005)): 0.35 keeps a margin and stays well below visibility.
        assert!(worst.0 < 0.35, "random rgb {}: ΔE76 = {}", worst.1, worst.0);
    }

    #[test]
    fn greys_are_flat_and_exact() {
        for v in [0.0, 0.03, 0.18, 0.5, 0.9, 1.0] {
            let s = RgbAlbedoSpectrum::new(Vec3::splat(v));
            for l in [360.0, 555.0, 830.0] {
                // Inverse sigmoid round-trip in f32: ~1e-7; 1e-6 allows the f64→f32 cast.
                assert!((s.eval(l) - v).abs() < 1e-6, "grey {v}: r({l}) = {}", s.eval(l));
            }
        }
    }

    #[test]
    fn unbounded_scales_albedo() {
        let rgb = Vec3::new(3.0, 1.5, 0.6);
        let u = RgbUnboundedSpectrum::new(rgb);
        assert_eq!(u.scale(), 6.0, "scale = 2·max for {rgb}");
        let a = RgbAlbedoSpectrum::new(rgb / 6.0);
        for l in [400.0, 550.0, 700.0] {
            assert_eq!(u.eval(l), 6.0 * a.eval(l), "unbounded = 2m·albedo(rgb/2m) at {l}");
        }
        let xyz = integrate_xyz_1nm(|l| u.eval(l) * d65(l));
        let back = xyz_to_linear_srgb(xyz);
        // 1 % relative: albedo round-trip accuracy (ΔE < 0.5 around mid-tones) scaled up.
        assert!(((back - rgb) / rgb).abs().max_element() < 1e-2, "unbounded {rgb} → {back}");
        assert_eq!(
            RgbUnboundedSpectrum::new(Vec3::new(-1.0, f32::NAN, 0.0)).eval(500.0),
            0.0,
            "bad rgb → 0"
        );
    }

    #[test]
    fn illuminant_white_is_rec709_white() {
        let e = RgbIlluminantSpectrum::new(Vec3::ONE);
        let rgb = xyz_to_linear_srgb(integrate_xyz_1nm(|l| e.eval(l)));
        // Brief: 0.5 %.
        assert!((rgb - Vec3::ONE).abs().max_element() < 5e-3, "illuminant (1,1,1) → {rgb}");
        let coloured = Vec3::new(2.0, 0.5, 0.25);
        let e = RgbIlluminantSpectrum::new(coloured);
        let rgb = xyz_to_linear_srgb(integrate_xyz_1nm(|l| e.eval(l)));
        // 2 %: same as the albedo round trip, relative to the smallest component.
        assert!(
            ((rgb - coloured) / coloured).abs().max_element() < 2e-2,
            "illuminant {coloured} → {rgb}"
        );
        assert_eq!(e.eval(300.0), 0.0, "no emission outside 360–830 nm");
    }
}
