//! The Trowbridge–Reitz (GGX) microfacet distribution with height-correlated Smith masking
//! and visible-normal sampling.
//!
//! References: Trowbridge & Reitz 1975; Walter et al. 2007, "Microfacet Models for Refraction
//! through Rough Surfaces" (EGSR), eq. 33 (D); Heitz 2014, "Understanding the
//! Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2), eq. 86 (anisotropic Λ)
//! and eq. 99 (height-correlated G₂); Heitz 2018, "Sampling the GGX Distribution of Visible
//! Normals", JCGT 7(4), eq. 1 (D_ω); Dupuy & Benyoub 2023, "Sampling Visible GGX Normals with
//! Spherical Caps", CGF 42(8), listing 3 (the sampling routine used here).
//!
//! All directions are in the local shading frame (+Z = normal) and must be unit length.
//! Microfacet normals `wm` always lie in the upper hemisphere; a direction `w` below the
//! surface is handled by symmetry (as if it were `-w`).

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use crate::math::safe_sqrt;

/// Smallest roughness α accepted: below it the lobe is so narrow (D(+Z) = 1/(π·10⁻⁸)) that
/// f32 evaluation breaks down, and a perfect mirror should be a separate delta BSDF. Clamping
/// keeps the distribution a proper (non-delta) density everywhere.
pub const MIN_ALPHA: f32 = 1e-4;

/// Largest α accepted (glTF roughness ≤ 1 ⇒ α ≤ 1; also bounds anisotropic stretching).
pub const MAX_ALPHA: f32 = 1.0;

#[inline]
fn sanitize_alpha(a: f32) -> f32 {
    if a.is_nan() { MIN_ALPHA } else { a.clamp(MIN_ALPHA, MAX_ALPHA) }
}

/// Anisotropic Trowbridge–Reitz / GGX distribution of normals.
///
/// `alpha_x`, `alpha_y` are the roughnesses along the local X and Y axes, in
/// `[MIN_ALPHA, MAX_ALPHA]`; for glTF, `alpha = roughness²`. Construct with [`Self::new`] or
/// [`Self::isotropic`], which clamp; every method also clamps, so out-of-range field values
/// behave like the nearest valid ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrowbridgeReitz {
    /// Roughness α along local X (dimensionless, `[1e-4, 1]`).
    pub alpha_x: f32,
    /// Roughness α along local Y (dimensionless, `[1e-4, 1]`).
    pub alpha_y: f32,
}

impl TrowbridgeReitz {
    /// Anisotropic distribution (each α clamped to `[MIN_ALPHA, MAX_ALPHA]`, NaN → MIN_ALPHA).
    #[inline]
    pub fn new(alpha_x: f32, alpha_y: f32) -> Self {
        Self { alpha_x: sanitize_alpha(alpha_x), alpha_y: sanitize_alpha(alpha_y) }
    }

    /// Isotropic distribution with `α = alpha`.
    #[inline]
    pub fn isotropic(alpha: f32) -> Self {
        Self::new(alpha, alpha)
    }

    /// Isotropic distribution from a perceptual (glTF) roughness, `α = roughness²`.
    #[inline]
    pub fn from_roughness(roughness: f32) -> Self {
        Self::isotropic(roughness * roughness)
    }

    #[inline]
    fn alphas(&self) -> (f32, f32) {
        (sanitize_alpha(self.alpha_x), sanitize_alpha(self.alpha_y))
    }

    /// `α²(φ)·sin²θ` of `w`, i.e. `αx² x² + αy² y²` (the numerator of `α² tan²θ`).
    #[inline]
    fn stretched_xy2(&self, w: Vec3) -> f32 {
        let (ax, ay) = self.alphas();
        (ax * w.x) * (ax * w.x) + (ay * w.y) * (ay * w.y)
    }

    /// Distribution of normals D(wm) (sr⁻¹, projected-area normalised:
    /// `∫ D(wm) cosθm dωm = 1`). Walter 2007 eq. 33 in the Cartesian form
    /// `1 / (π αx αy ((x/αx)² + (y/αy)² + z²)²)`; 0 for `wm.z ≤ 0`.
    #[inline]
    pub fn d(&self, wm: Vec3) -> f32 {
        if !(wm.z > 0.0) {
            return 0.0;
        }
        let (ax, ay) = self.alphas();
        let (x, y) = (wm.x / ax, wm.y / ay);
        let t = x * x + y * y + wm.z * wm.z;
        let d = 1.0 / (PI * ax * ay * t * t);
        if d.is_finite() { d } else { 0.0 }
    }

    /// Smith auxiliary function Λ(w) = (−1 + √(1 + α²(φ) tan²θ)) / 2 (Heitz 2014 eq. 86).
    /// Symmetric in ±w; `+∞` at the horizon.
    #[inline]
    pub fn lambda(&self, w: Vec3) -> f32 {
        let z2 = w.z * w.z;
        if !(z2 > 0.0) {
            return f32::INFINITY;
        }
        let a2t2 = self.stretched_xy2(w) / z2;
        0.5 * (-1.0 + (1.0 + a2t2).sqrt())
    }

    /// Smith masking G₁(w) = 1 / (1 + Λ(w)) ∈ `[0, 1]` (Heitz 2014 eq. 43).
    #[inline]
    pub fn g1(&self, w: Vec3) -> f32 {
        // Written as 2|z| / (|z| + √(z² + α²(φ) sin²θ)): no division by tiny z.
        let z = w.z.abs();
        let den = z + (z * z + self.stretched_xy2(w)).sqrt();
        if den > 0.0 { (2.0 * z / den).min(1.0) } else { 0.0 }
    }

    /// Height-correlated Smith masking-shadowing G₂(wo, wi) = 1 / (1 + Λ(wo) + Λ(wi))
    /// (Heitz 2014 eq. 99, reflection case). In `[0, 1]`.
    #[inline]
    pub fn g(&self, wo: Vec3, wi: Vec3) -> f32 {
        let g = 1.0 / (1.0 + self.lambda(wo) + self.lambda(wi));
        if g.is_finite() { g } else { 0.0 }
    }

    /// `G₂(wo, wi) / (4 |cos θo| |cos θi|)`, the Smith "visibility" factor of the specular
    /// BRDF, computed as `1 / (2 (|zi| √(zo² + a_o) + |zo| √(zi² + a_i)))` with
    /// `a = αx² x² + αy² y²`, which stays finite at grazing angles (it is exactly the
    /// height-correlated form above multiplied out).
    #[inline]
    pub fn visibility(&self, wo: Vec3, wi: Vec3) -> f32 {
        let (zo, zi) = (wo.z.abs(), wi.z.abs());
        let so = (zo * zo + self.stretched_xy2(wo)).sqrt();
        let si = (zi * zi + self.stretched_xy2(wi)).sqrt();
        let den = 2.0 * (zi * so + zo * si);
        let v = 1.0 / den;
        if v.is_finite() { v } else { 0.0 }
    }

    /// Distribution of visible normals D_w(wm) = G₁(w)/|cos θ_w| · D(wm) · max(0, w'·wm)
    /// (Heitz 2018 eq. 1), with `w' = w` flipped into the upper hemisphere. Integrates to 1
    /// over `wm` (sr⁻¹). Zero at the horizon (`w.z == 0`).
    #[inline]
    pub fn d_visible(&self, w: Vec3, wm: Vec3) -> f32 {
        let w = if w.z < 0.0 { -w } else { w };
        let cos_m = w.dot(wm);
        if !(cos_m > 0.0) || !(w.z > 0.0) {
            return 0.0;
        }
        // G₁(w)/|z| = 2 / (|z| + √(z² + a)).
        let g1_over_cos = 2.0 / (w.z + (w.z * w.z + self.stretched_xy2(w)).sqrt());
        let p = g1_over_cos * self.d(wm) * cos_m;
        if p.is_finite() { p } else { 0.0 }
    }

    /// Sample a visible normal wm ~ D_w (Dupuy & Benyoub 2023: stretch `w` to the α = 1
    /// configuration, sample the spherical cap of directions "visible" from it, add `w`,
    /// unstretch). `u ∈ [0,1)²`. If `w` is below the surface it is flipped (symmetry); the
    /// result always has `wm.z ≥ 0` and unit length (+Z for degenerate inputs).
    #[inline]
    pub fn sample_wm(&self, w: Vec3, u: Vec2) -> Vec3 {
        let w = if w.z < 0.0 { -w } else { w };
        let (ax, ay) = self.alphas();
        let Some(wh) = Vec3::new(ax * w.x, ay * w.y, w.z).try_normalize() else {
            return Vec3::Z;
        };
        // Spherical cap of the unit sphere below the plane orthogonal to wh
        // (Dupuy & Benyoub 2023 §3, listing 3): z ∈ (−wh.z, 1].
        let phi = TAU * u.x;
        let z = (1.0 - u.y) * (1.0 + wh.z) - wh.z;
        let sin_theta = safe_sqrt(1.0 - z * z);
        let (s, c) = phi.sin_cos();
        let h = Vec3::new(sin_theta * c, sin_theta * s, z) + wh;
        // Unstretch (the inverse-transpose of the stretch acts on normals).
        match Vec3::new(ax * h.x, ay * h.y, h.z.max(0.0)).try_normalize() {
            Some(wm) if wm.is_finite() => wm,
            _ => Vec3::Z,
        }
    }

    /// Pdf of [`Self::sample_wm`] with respect to solid angle of `wm`: [`Self::d_visible`].
    #[inline]
    pub fn pdf(&self, w: Vec3, wm: Vec3) -> f32 {
        self.d_visible(w, wm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn microfacet_terms_finite_and_in_range(
            x in -1.0f32..1.0, y in -1.0f32..1.0, z_exp in -40i32..1, z_sign in prop::bool::ANY,
            mx in -1.0f32..1.0, my in -1.0f32..1.0, mz_exp in -40i32..1,
            ax in -1.0f32..2.0, ay in -1.0f32..2.0, u0 in 0.0f32..1.0, u1 in 0.0f32..1.0,
        ) {
            // z from 1 down to 1e-40 (denormal), either sign: grazing at every magnitude.
            let z = 10f32.powi(z_exp) * if z_sign { 1.0 } else { -1.0 };
            let w = Vec3::new(x, y, z).normalize_or_zero();
            let wm = Vec3::new(mx, my, 10f32.powi(mz_exp)).normalize_or_zero();
            let tr = TrowbridgeReitz::new(ax, ay);
            let (d, g1, g, dv) = (tr.d(wm), tr.g1(w), tr.g(w, wm), tr.d_visible(w, wm));
            prop_assert!(d.is_finite() && d >= 0.0, "D({:?}) = {} for α = ({}, {})", wm, d, ax, ay);
            prop_assert!((0.0..=1.0).contains(&g1) && (0.0..=1.0).contains(&g), "G1 = {}, G = {} for w = {:?}", g1, g, w);
            prop_assert!(dv.is_finite() && dv >= 0.0, "D_w = {} for w = {:?}, wm = {:?}", dv, w, wm);
            prop_assert!(tr.visibility(w, wm).is_finite(), "V({:?}, {:?})", w, wm);
            let s = tr.sample_wm(w, Vec2::new(u0, u1));
            prop_assert!(s.is_finite() && s.z >= 0.0 && (s.length() - 1.0).abs() < 1e-4, "sample_wm({:?}) = {:?}", w, s);
        }
    }

    /// ∫ f over the upper hemisphere by the midpoint rule in (θ, φ) with `n × 2n` cells.
    fn integrate_hemisphere(n: usize, f: impl Fn(Vec3) -> f64) -> f64 {
        let (dt, dp) =
            (std::f64::consts::FRAC_PI_2 / n as f64, std::f64::consts::TAU / (2 * n) as f64);
        let mut sum = 0.0;
        for i in 0..n {
            let t = (i as f64 + 0.5) * dt;
            for j in 0..2 * n {
                let p = (j as f64 + 0.5) * dp;
                let w = Vec3::new(
                    (t.sin() * p.cos()) as f32,
                    (t.sin() * p.sin()) as f32,
                    t.cos() as f32,
                );
                sum += f(w) * t.sin() * dt * dp;
            }
        }
        sum
    }

    #[test]
    fn ggx_d_projected_area_is_one() {
        for (ax, ay) in [(1.0, 1.0), (0.5, 0.5), (0.2, 0.2), (0.1, 0.4), (0.3, 0.05)] {
            let tr = TrowbridgeReitz::new(ax, ay);
            // 800 θ-cells resolve a lobe of width α ≥ 0.05 rad with ≥ 25 cells; the midpoint
            // rule is then accurate to ≪ 1e-3.
            let i = integrate_hemisphere(800, |wm| tr.d(wm) as f64 * wm.z as f64);
            assert!((i - 1.0).abs() < 2e-3, "∫D cos = {i} for α = ({ax}, {ay})");
        }
    }

    #[test]
    fn smith_g1_matches_projected_area_identity() {
        // ∫ G1(w) max(0, w·wm) D(wm) dwm = cos θw (Heitz 2014 eq. 20), i.e. D_w normalised.
        for (ax, ay) in [(0.6, 0.6), (0.15, 0.4)] {
            let tr = TrowbridgeReitz::new(ax, ay);
            for w in [
                Vec3::Z,
                Vec3::new(0.6, 0.0, 0.8),
                Vec3::new(0.3, -0.9, 0.1).normalize(),
                -Vec3::new(0.3, 0.4, 0.866).normalize(),
            ] {
                let i = integrate_hemisphere(600, |wm| tr.d_visible(w, wm) as f64);
                // Same quadrature accuracy as above; the visible lobe is no narrower than D.
                assert!((i - 1.0).abs() < 3e-3, "∫D_w = {i} for α = ({ax},{ay}), w = {w:?}");
            }
        }
    }

    #[test]
    fn visibility_equals_g_over_four_cos() {
        let tr = TrowbridgeReitz::new(0.3, 0.7);
        let wo = Vec3::new(0.2, 0.5, 0.84).normalize();
        let wi = Vec3::new(-0.7, 0.1, 0.3).normalize();
        let a = tr.visibility(wo, wi);
        let b = tr.g(wo, wi) / (4.0 * wo.z * wi.z);
        // Two algebraically equal f32 expressions: ~1e-6 relative.
        assert!((a / b - 1.0).abs() < 1e-5, "visibility {a} vs G/(4 cos cos) {b}");
        assert!((tr.g1(wo) - 1.0 / (1.0 + tr.lambda(wo))).abs() < 1e-6, "g1 vs lambda");
    }

    #[test]
    fn sampled_normals_are_unit_and_upper() {
        let tr = TrowbridgeReitz::new(0.01, 0.9);
        for k in 0..256 {
            let u = Vec2::new((k % 16) as f32 / 16.0, (k / 16) as f32 / 16.0);
            for w in [Vec3::X, Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.7, 0.0, 0.714)] {
                let wm = tr.sample_wm(w, u);
                assert!(wm.z >= 0.0, "u = {u:?}, w = {w:?}: wm = {wm:?}");
                assert!((wm.length() - 1.0).abs() < 1e-5, "u = {u:?}, w = {w:?}: |wm| ≠ 1");
            }
        }
        let wm = tr.sample_wm(Vec3::ZERO, Vec2::splat(0.5));
        assert!(wm.is_finite(), "zero w gave {wm:?}");
        let nan = tr.sample_wm(Vec3::NAN, Vec2::splat(0.5));
        assert!(nan.is_finite(), "NaN w gave {nan:?}");
    }
}
