//! [`render_latlong`]: a deterministic lat-long (equirectangular) image of a sky model and
//! optional sun, for `brume sky`.
//!
//! Pixel (i, j) of a `W × W/2` image looks along `u = (i + 0.5)/W` → `φ = 2πu` (from +X
//! towards +Z), `v = (j + 0.5)/H` → `θ = πv` (from +Y, row 0 at the top), direction
//! `(sin θ cos φ, cos θ, sin θ sin φ)`.
//!
//! Values are linear Rec. 709 in the film's radiance convention (`XYZ = ∫ L cmf dλ / ∫ȳ dλ`,
//! 1 nm sums over 360–830 nm, W·m⁻²·sr⁻¹·nm⁻¹). The spectral integral is exact and cheap:
//! every model is a linear combination of basis spectra ([`super::SpectralBasis`]), so a
//! pixel's XYZ is `Σ_c w_c·XYZ(B_c)` with the basis XYZ integrated once. (This equals
//! integrating the clamped spectrum whenever the spectrum is non-negative, which holds for
//! every daylight chromaticity the models produce; checked by the unit test.)
//!
//! The sky is sampled at the pixel centre. The sun (if given) is **averaged over each pixel**
//! that its disc may touch, with 16 × 16 sub-pixel samples (limb darkening included), so the
//! disc keeps its energy at any resolution (±1/256-pixel quantisation) instead of vanishing
//! when it falls between pixel centres.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use super::data::HOSEK_BANDS;
use super::model::{SkyModel, SpectralBasis};
use super::sun::{Sun, SunSpectrum};
use super::table::uv_to_direction;
use crate::spectral::{cie, xyz_to_linear_srgb};

/// Sub-pixel samples per axis for the sun disc.
const SUN_SUPERSAMPLING: usize = 16;

/// XYZ of the sun's radiance at disc position `mu` (film convention).
fn sun_xyz(sun: &Sun, mu: f32, preetham_xyz: Vec3, band_xyz: &[Vec3; HOSEK_BANDS]) -> Vec3 {
    match sun.spectrum() {
        SunSpectrum::Preetham { scale, .. } => preetham_xyz * *scale,
        SunSpectrum::HosekWilkie(s) => {
            (0..HOSEK_BANDS).map(|b| band_xyz[b] * (s.centre[b] * s.limb_darkening(b, mu))).sum()
        }
        // 1 nm sums per sub-sample: only the few pixels under the disc get here.
        SunSpectrum::Physical(s) => cie::integrate_xyz_1nm(|l| s.eval(l, mu)),
    }
}

/// Render `model` (and `sun`, if any) into a `width × (width/2)` linear Rec. 709 image,
/// row-major, row 0 at the top (zenith). `width` is clamped to [2, 16384] (even); the height is
/// `width/2`. Deterministic; single-threaded (the lead may parallelise over rows).
pub fn render_latlong(model: &SkyModel, sun: Option<&Sun>, width: u32) -> Vec<Vec3> {
    let w = (width.clamp(2, 16384) as usize) & !1;
    let h = w / 2;
    let basis = model.basis();
    let channels = basis.channels();
    let xyz_c = basis.channel_xyz();
    let mut img = Vec::with_capacity(w * h);
    for j in 0..h {
        for i in 0..w {
            let p = Vec2::new((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
            let (dir, _) = uv_to_direction(p);
            let wts = model.basis_weights(dir);
            let xyz: Vec3 = (0..channels).map(|c| xyz_c[c] * wts[c]).sum();
            img.push(xyz.max(Vec3::ZERO));
        }
    }
    if let Some(sun) = sun.filter(|s| s.is_visible()) {
        // Basis XYZ for the sun spectra.
        let preetham_xyz = match sun.spectrum() {
            SunSpectrum::Preetham { spectrum, .. } => cie::integrate_xyz_1nm(|l| spectrum.eval(l)),
            SunSpectrum::HosekWilkie(_) | SunSpectrum::Physical(_) => Vec3::ZERO,
        };
        let band_xyz_all = SpectralBasis::HosekBands.channel_xyz();
        let band_xyz: [Vec3; HOSEK_BANDS] = std::array::from_fn(|b| band_xyz_all[b]);
        // Pixels whose centre lies within r + (pixel diagonal) of the sun centre.
        let r = 0.5 * sun.angular_diameter_rad();
        let d = sun.direction();
        for j in 0..h {
            let theta_c = PI * (j as f32 + 0.5) / h as f32;
            let sin_c = theta_c.sin().max(1e-6);
            let half_diag = 0.5 * (PI / h as f32).hypot(TAU / w as f32 * sin_c.max(PI / h as f32));
            // Quick reject by polar angle.
            let theta_sun = d.x.hypot(d.z).atan2(d.y);
            if (theta_c - theta_sun).abs() > r + PI / h as f32 {
                continue;
            }
            for i in 0..w {
                let p = Vec2::new((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
                let (dir, _) = uv_to_direction(p);
                if super::angle_between(dir, d) > r + 2.0 * half_diag {
                    continue;
                }
                let mut acc = Vec3::ZERO;
                let n = SUN_SUPERSAMPLING;
                for sj in 0..n {
                    for si in 0..n {
                        let q = Vec2::new(
                            (i as f32 + (si as f32 + 0.5) / n as f32) / w as f32,
                            (j as f32 + (sj as f32 + 0.5) / n as f32) / h as f32,
                        );
                        let (sd, _) = uv_to_direction(q);
                        if let Some(mu) = sun.disc_mu_visible(sd) {
                            acc += sun_xyz(sun, mu, preetham_xyz, &band_xyz);
                        }
                    }
                }
                img[j * w + i] += acc / (n * n) as f32;
            }
        }
    }
    img.into_iter().map(xyz_to_linear_srgb).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sky::{SkyModelKind, SkyParams};
    use crate::spectral::SampledWavelengths;

    /// Radiance of `model` at one wavelength (hero of a uniform sample placed on `l`).
    fn radiance_at(model: &SkyModel, w: Vec3, l: f32) -> f32 {
        let sw = SampledWavelengths::sample_uniform((l - 360.0) / 470.0);
        model.radiance(w, &sw)[0]
    }

    #[test]
    fn pixels_equal_direct_spectral_integration() {
        for kind in [SkyModelKind::Preetham, SkyModelKind::HosekWilkie] {
            let params = SkyParams { model: kind, sun_elevation_deg: 35.0, ..SkyParams::default() };
            let (model, _) = params.build();
            let img = render_latlong(&model, None, 64);
            for &(i, j) in &[(0usize, 0usize), (10, 5), (40, 12), (63, 15)] {
                let p = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 32.0);
                let (dir, _) = uv_to_direction(p);
                let xyz = cie::integrate_xyz_1nm(|l| radiance_at(&model, dir, l));
                let want = xyz_to_linear_srgb(xyz);
                let got = img[j * 64 + i];
                // Same 1 nm quadrature; differences come from f32 rounding of the hero
                // wavelength (≤ 1e-4 nm) and summation order: 1e-3 relative.
                let err = (got - want).abs().max_element() / want.max_element().max(1e-12);
                assert!(err < 1e-3, "{kind:?} pixel ({i},{j}): {got} vs {want}");
            }
        }
    }

    #[test]
    fn sun_disc_energy_is_preserved_at_low_resolution() {
        let params =
            SkyParams { sun_elevation_deg: 30.0, sun_azimuth_deg: 100.0, ..SkyParams::default() };
        let (model, sun) = params.build();
        for width in [256u32, 1024] {
            let sky = render_latlong(&model, None, width);
            let both = render_latlong(&model, Some(&sun), width);
            let (w, h) = (width as usize, width as usize / 2);
            // Σ (pixel radiance × pixel solid angle) of the sun-only image = ∫ L_sun dω.
            let mut power = Vec3::ZERO;
            for j in 0..h {
                let t0 = PI * j as f32 / h as f32;
                let t1 = PI * (j + 1) as f32 / h as f32;
                let d_omega = TAU / w as f32 * (t0.cos() - t1.cos());
                for i in 0..w {
                    power += (both[j * w + i] - sky[j * w + i]) * d_omega;
                }
            }
            // Expected: ∫ L dω ≈ E_normal / cos(≈0) over the tiny disc (cos γ ≥ 0.99999).
            let want = {
                let xyz = cie::integrate_xyz_1nm(|l| {
                    let sw = SampledWavelengths::sample_uniform((l - 360.0) / 470.0);
                    sun.irradiance_normal(&sw)[0]
                });
                xyz_to_linear_srgb(xyz)
            };
            // 16² sub-samples per pixel over a disc of ~100–1500 sub-samples: ≤ 3 % quantisation.
            let err = ((power - want).abs() / want).max_element();
            assert!(err < 0.03, "width {width}: disc power {power} vs {want}");
        }
    }
}
