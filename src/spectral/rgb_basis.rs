//! A *linear* RGB illuminant basis: three smooth, non-negative spectra `B_r`, `B_g`, `B_b`
//! (W·m⁻²·sr⁻¹·nm⁻¹ per unit weight) whose film XYZ are exactly the columns of the linear
//! sRGB / Rec. 709 → XYZ matrix, so the radiance `Σ_c rgb_c·B_c(λ)` of any non-negative
//! linear RGB triple develops back to exactly that RGB on the film.
//!
//! Used for RGB environment maps (`sky::envmap`): unlike the Jakob–Hanika illuminant
//! spectra ([`super::RgbIlluminantSpectrum`]), the map → spectrum step is *linear*, so
//! bilinear interpolation of texels equals interpolation of spectra, the luminance used
//! for importance sampling is exact (`Σ_c rgb_c·Y(B_c)`), and no per-texel coefficients
//! are stored. The price is that a saturated texel gets a broad spectrum (the basis is not
//! the smoothest spectrum of each colour), which is invisible on the film but not in
//! spectrally selective media; maps store only RGB, so no choice is "right" there.
//!
//! **Construction** (the idea of Mallett & Yuksel 2019, "Spectral Primary Decomposition
//! for Rendering with sRGB Reflectance", EGSR, applied to the illuminant; our own fit, no
//! data or code from that paper): `B_c(λ) = k_c·D65(λ)·ρ_c(λ)` with reflectance-like
//! weights `ρ_c = exp(g_c) / Σ_k exp(g_k)` (a softmax, so `ρ_c ≥ 0` and `Σ ρ_c = 1`: the
//! white texel (1, 1, 1) is D65 up to `k_c`), `g_b = 0` and `g_r`, `g_g` quadratics in
//! `t = (λ − 360 nm)/470 nm`. The six polynomial coefficients are solved (Levenberg–
//! Marquardt in f64, from a start found the same way offline) so that the chromaticity of
//! each `D65·ρ_c` equals that of the matrix column; the scale `k_c` then matches its
//! luminance (`k_c` is 1 within 1e-3, because the matrix white and the tabulated D65
//! chromaticity differ by ≈ 1e-5). Six equations, six unknowns: the residual after the
//! solve is < 1e-9. Tabulated at 1 nm on [360, 830] nm, interpolated linearly (like the
//! CMFs), computed once on first use (a small solve; see `benches/README.md`).

use std::sync::LazyLock;

use glam::Vec3;

use super::cie::lerp_1nm;
use super::tables::{self, N_1NM, SRGB_TO_XYZ};

/// Starting coefficients `[r0, r1, r2, g0, g1, g2]` of the exponents (solution of the
/// same problem computed once offline with a 5 nm D65; the solve below polishes it).
const START: [f64; 6] = [
    -0.303_995_736_7,
    -36.264_545_33,
    86.647_726_31,
    -29.904_517_43,
    163.702_464_0,
    -197.073_843_4,
];

/// The fitted basis: per 1 nm sample, `[B_r, B_g, B_b]`, plus the fit residual.
struct Basis {
    table: [[f32; 3]; N_1NM],
    residual: f64,
}

static BASIS: LazyLock<Basis> = LazyLock::new(fit);

/// Softmax weights ρ_r, ρ_g, ρ_b at grid index `i` for coefficients `p`.
fn rho(p: &[f64; 6], i: usize) -> [f64; 3] {
    let t = i as f64 / (N_1NM - 1) as f64;
    let gr = p[0] + t * (p[1] + t * p[2]);
    let gg = p[3] + t * (p[4] + t * p[5]);
    let m = gr.max(gg).max(0.0);
    let e = [(gr - m).exp(), (gg - m).exp(), (-m).exp()];
    let s = e[0] + e[1] + e[2];
    e.map(|v| v / s)
}

/// XYZ (1 nm sums, unnormalised) of `D65·ρ_c` for each channel.
fn channel_xyz(p: &[f64; 6], d65: &[f64; N_1NM], cmf: &[[f64; 3]; N_1NM]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for i in 0..N_1NM {
        let r = rho(p, i);
        for c in 0..3 {
            for k in 0..3 {
                out[c][k] += d65[i] * r[c] * cmf[i][k];
            }
        }
    }
    out
}

/// Chromaticity residuals (x, y per channel) against the sRGB matrix columns.
fn residuals(p: &[f64; 6], d65: &[f64; N_1NM], cmf: &[[f64; 3]; N_1NM]) -> [f64; 6] {
    let xyz = channel_xyz(p, d65, cmf);
    let mut r = [0.0; 6];
    for c in 0..3 {
        let want = [SRGB_TO_XYZ[0][c], SRGB_TO_XYZ[1][c], SRGB_TO_XYZ[2][c]];
        let ws = want[0] + want[1] + want[2];
        let s = xyz[c][0] + xyz[c][1] + xyz[c][2];
        r[2 * c] = xyz[c][0] / s - want[0] / ws;
        r[2 * c + 1] = xyz[c][1] / s - want[1] / ws;
    }
    r
}

/// Solve the 6×6 system `a·x = b` by Gaussian elimination with partial pivoting.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    for i in 0..6 {
        let piv = (i..6).max_by(|&x, &y| a[x][i].abs().total_cmp(&a[y][i].abs()))?;
        a.swap(i, piv);
        b.swap(i, piv);
        if a[i][i].abs() < 1e-300 {
            return None;
        }
        for r in 0..6 {
            if r != i {
                let f = a[r][i] / a[i][i];
                let pivot = a[i];
                for (x, p) in a[r][i..].iter_mut().zip(&pivot[i..]) {
                    *x -= f * p;
                }
                b[r] -= f * b[i];
            }
        }
    }
    Some(std::array::from_fn(|i| b[i] / a[i][i]))
}

fn norm(r: &[f64; 6]) -> f64 {
    r.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn fit() -> Basis {
    let (cmf, _) = tables::cmf_1nm();
    let d65 = tables::d65_normalised_1nm(&cmf);
    let y_int = tables::y_integral(&cmf);
    let mut p = START;
    let mut r = residuals(&p, &d65, &cmf);
    let mut lambda = 1e-6;
    for _ in 0..100 {
        if norm(&r) < 1e-12 {
            break;
        }
        // Forward-difference Jacobian J[i][k] = ∂r_i/∂p_k.
        let mut jac = [[0.0; 6]; 6];
        for k in 0..6 {
            let mut q = p;
            let h = 1e-7 * p[k].abs().max(1.0);
            q[k] += h;
            let rk = residuals(&q, &d65, &cmf);
            for i in 0..6 {
                jac[i][k] = (rk[i] - r[i]) / h;
            }
        }
        let mut a = [[0.0; 6]; 6];
        let mut g = [0.0; 6];
        for x in 0..6 {
            for y in 0..6 {
                a[x][y] = (0..6).map(|i| jac[i][x] * jac[i][y]).sum();
            }
            a[x][x] *= 1.0 + lambda;
            g[x] = -(0..6).map(|i| jac[i][x] * r[i]).sum::<f64>();
        }
        let Some(dp) = solve6(a, g) else { break };
        let q: [f64; 6] = std::array::from_fn(|k| p[k] + dp[k]);
        let rq = residuals(&q, &d65, &cmf);
        if norm(&rq) < norm(&r) {
            p = q;
            r = rq;
            lambda *= 0.1;
        } else {
            lambda *= 10.0;
        }
    }
    let xyz = channel_xyz(&p, &d65, &cmf);
    // Luminance scale per channel: Y(k_c·D65·ρ_c) / ∫ȳ = M[1][c].
    let k: [f64; 3] = std::array::from_fn(|c| SRGB_TO_XYZ[1][c] * y_int / xyz[c][1]);
    let mut table = [[0.0f32; 3]; N_1NM];
    for (i, t) in table.iter_mut().enumerate() {
        let w = rho(&p, i);
        *t = std::array::from_fn(|c| (k[c] * d65[i] * w[c]) as f32);
    }
    Basis { table, residual: norm(&r) }
}

/// The three basis spectra `[B_r, B_g, B_b]` at `lambda_nm` (W·m⁻²·sr⁻¹·nm⁻¹ per unit
/// linear-RGB weight), each ≥ 0; zero outside [360, 830] nm. Allocation-free.
#[inline]
pub fn rgb_illuminant_basis(lambda_nm: f32) -> [f32; 3] {
    lerp_1nm(&BASIS.table, lambda_nm).unwrap_or([0.0; 3])
}

/// Radiance `max(0, Σ_c rgb_c·B_c(λ))` of a linear Rec. 709 triple at `lambda_nm`.
#[inline]
pub fn eval_rgb_illuminant(rgb: [f32; 3], lambda_nm: f32) -> f32 {
    let b = rgb_illuminant_basis(lambda_nm);
    (rgb[0] * b[0] + rgb[1] * b[1] + rgb[2] * b[2]).max(0.0)
}

/// Chromaticity residual of the fit (Euclidean norm over the 6 equations); < 1e-9 when the
/// solve converged.
pub fn rgb_illuminant_basis_residual() -> f64 {
    BASIS.residual
}

/// Film XYZ of basis channel `c` (1 nm sums); equals column `c` of the sRGB → XYZ matrix.
pub fn rgb_illuminant_basis_xyz(c: usize) -> Vec3 {
    super::integrate_xyz_1nm(|l| rgb_illuminant_basis(l).get(c).copied().unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::{linear_srgb_to_xyz, xyz_to_linear_srgb};

    #[test]
    fn fit_converges() {
        let r = rgb_illuminant_basis_residual();
        // Six equations, six unknowns: Levenberg–Marquardt reaches round-off (≈1e-15) in a
        // few steps from START; 1e-9 in chromaticity is far below anything visible.
        assert!(r < 1e-9, "chromaticity residual {r}");
    }

    #[test]
    fn basis_reproduces_the_srgb_matrix() {
        for c in 0..3 {
            let got = rgb_illuminant_basis_xyz(c);
            let mut e = [0.0f32; 3];
            e[c] = 1.0;
            let want = linear_srgb_to_xyz(Vec3::from_array(e));
            // f32 table storage (1e-7 relative) summed over 471 samples: 1e-5 absolute.
            assert!((got - want).abs().max_element() < 1e-5, "channel {c}: {got} vs {want}");
        }
        // Any RGB round-trips through the film convention.
        let rgb = Vec3::new(0.2, 1.7, 0.05);
        let xyz = crate::spectral::integrate_xyz_1nm(|l| eval_rgb_illuminant(rgb.to_array(), l));
        let back = xyz_to_linear_srgb(xyz);
        // Same 1e-5 bound, scaled by the matrix's largest inverse entry (3.24).
        assert!((back - rgb).abs().max_element() < 4e-5, "round trip {rgb} → {back}");
    }

    #[test]
    fn basis_is_non_negative_smooth_and_white_is_d65() {
        let mut prev = rgb_illuminant_basis(360.0);
        for i in 0..N_1NM {
            let l = 360.0 + i as f32;
            let b = rgb_illuminant_basis(l);
            assert!(b.iter().all(|v| v.is_finite() && *v >= 0.0), "B({l}) = {b:?}");
            // Smooth: no channel changes by more than 0.05 per nm, ≈ 4 % of D65's peak
            // (1.17 at unit luminance): the steepest edge (red near 600 nm) rises by
            // ≈ 3 % of D65 per nm, and D65 itself changes by up to 3 %/nm below 420 nm.
            for c in 0..3 {
                assert!((b[c] - prev[c]).abs() < 0.05, "jump in {c} at {l}: {prev:?} → {b:?}");
            }
            prev = b;
            // Σ B_c = D65 up to k_c (1 ± 1e-3, see the module docs): within 0.2 %.
            let s = b[0] + b[1] + b[2];
            let d = crate::spectral::d65(l);
            assert!((s - d).abs() <= 2e-3 * d + 1e-9, "white at {l}: {s} vs D65 {d}");
        }
    }
}
