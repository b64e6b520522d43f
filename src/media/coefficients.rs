//! Wavelength-dependent medium coefficients (σ_a, σ_s, σ_t), in m⁻¹.
//!
//! [`CoefficientSpectrum`] is the closed set of spectral shapes a medium coefficient can take:
//! constant, RGB-upsampled, Ångström power law, tabulated sea-level Rayleigh scattering, and
//! a small inline table. Every variant evaluates at the path's [`SampledWavelengths`] without
//! allocating, always returns finite values in `[0, MAX_COEFFICIENT]`, and reports an upper
//! bound over the visible range (360–830 nm) for majorants.
//!
//! This module knows nothing about densities, geometry or estimators: a medium multiplies a
//! coefficient spectrum by a dimensionless density (see `height.rs`, `grid/`).

use crate::spectral::{
    LAMBDA_MAX, LAMBDA_MIN, RgbUnboundedSpectrum, SampledSpectrum, SampledWavelengths,
};

/// Koschmieder's constant: meteorological visibility `V = KOSCHMIEDER / σ_t` for a 2 %
/// contrast threshold, `−ln(0.02) ≈ 3.912` (Koschmieder 1924; references.md §5.4).
pub const KOSCHMIEDER: f32 = 3.912;

/// Largest coefficient any [`CoefficientSpectrum`] returns, in m⁻¹. Values above it (and +∞)
/// are clamped so products with densities and lengths stay finite.
pub const MAX_COEFFICIENT: f32 = 1e30;

/// Shortest visibility accepted by [`CoefficientSpectrum::from_visibility`], in m (very dense
/// fog is ~10 m; 1 m gives σ_t ≈ 3.9 m⁻¹).
pub const MIN_VISIBILITY_M: f32 = 1.0;

/// Longest visibility accepted by [`CoefficientSpectrum::from_visibility`], in m. Clean air's
/// Rayleigh limit is ≈ 340 km (3.912 / 1.16e-5 m⁻¹); 1000 km leaves room for thin haze layers.
pub const MAX_VISIBILITY_M: f32 = 1.0e6;

/// Range accepted for the Ångström exponent α (dimensionless). Haze and fog lie in [0, 2.5],
/// Rayleigh is 4; negative values (larger particles scattering more in the red) are allowed.
pub const ANGSTROM_ALPHA_RANGE: (f32, f32) = (-4.0, 4.0);

/// Most samples a [`CoefficientTable`] stores inline.
pub const TABLE_CAPACITY: usize = 48;

/// Reference wavelength of the Ångström law and of Koschmieder visibility, in nm.
pub const REFERENCE_WAVELENGTH_NM: f32 = 550.0;

/// First wavelength of [`PENNDORF_RAYLEIGH_15C`], in nm.
pub const PENNDORF_LAMBDA_MIN_NM: f32 = 360.0;
/// Wavelength step of [`PENNDORF_RAYLEIGH_15C`], in nm.
pub const PENNDORF_LAMBDA_STEP_NM: f32 = 10.0;

/// Sea-level Rayleigh scattering coefficient of dry air at 15 °C and 1013.25 hPa, in m⁻¹,
/// at 360, 370, …, 830 nm (48 values). Penndorf 1957, "Tables of the refractive index for
/// standard air and the Rayleigh scattering coefficient for the spectral region between 0.2
/// and 20.0 μ", JOSA 47(2), Table III, via `shared/data/penndorf1957_rayleigh_scattering_360_830_10nm.csv`
/// (column `rayleigh_scattering_15C_1013hPa_per_m`).
///
/// 15 °C is the standard-atmosphere sea level (N ≈ 2.55e25 m⁻³, references.md §5.4). The
/// table includes the dispersion of n − 1 and the King factor, so its slope is ≈ λ^−4.08
/// rather than λ⁻⁴; it is 14 % below Bruneton's λ⁻⁴ fit (13.558e-6 m⁻¹ at 550 nm), which
/// uses a larger refractivity.
pub const PENNDORF_RAYLEIGH_15C: [f32; 48] = [
    6.6783e-05, 5.955e-05, 5.3275e-05, 4.7805e-05, 4.3037e-05, 3.8847e-05, 3.515e-05, 3.1898e-05,
    2.9007e-05, 2.6438e-05, 2.4154e-05, 2.2116e-05, 2.0286e-05, 1.8637e-05, 1.7158e-05, 1.5821e-05,
    1.4617e-05, 1.3518e-05, 1.2522e-05, 1.1622e-05, 1.0797e-05, 1.0048e-05, 9.3619e-06, 8.7325e-06,
    8.1561e-06, 7.6262e-06, 7.139e-06, 6.6897e-06, 6.2754e-06, 5.8934e-06, 5.5398e-06, 5.2118e-06,
    4.9085e-06, 4.6269e-06, 4.3653e-06, 4.1217e-06, 3.8951e-06, 3.6837e-06, 3.4865e-06, 3.3026e-06,
    3.1301e-06, 2.969e-06, 2.8182e-06, 2.677e-06, 2.5443e-06, 2.4485e-06, 2.3519e-06, 2.2561e-06,
];

/// Bruneton's λ⁻⁴ Rayleigh fit, `β_R = 1.24062e-6 · λ[µm]⁻⁴` m⁻¹ (references.md §5.4;
/// 13.558e-6 m⁻¹ at 550 nm). Used only as a cross-check of [`PENNDORF_RAYLEIGH_15C`].
pub const BRUNETON_RAYLEIGH_UM4: f32 = 1.24062e-6;

/// Replace NaN by 0 and clamp to `[0, MAX_COEFFICIENT]`.
#[inline]
fn sanitize_coefficient(v: f32) -> f32 {
    if v.is_nan() { 0.0 } else { v.clamp(0.0, MAX_COEFFICIENT) }
}

/// A tabulated non-negative spectrum on a uniform wavelength grid, stored inline (no heap).
///
/// Sample `i` sits at `lambda_min_nm + i · lambda_step_nm`. Between samples the value is
/// linearly interpolated; outside the table the end values are held constant. Values are
/// sanitised on construction (NaN and negatives → 0, at most [`MAX_COEFFICIENT`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoefficientTable {
    lambda_min_nm: f32,
    lambda_step_nm: f32,
    len: u8,
    values: [f32; TABLE_CAPACITY],
}

impl CoefficientTable {
    /// Build from `values` (m⁻¹ or any unit the caller multiplies through) sampled from
    /// `lambda_min_nm` (nm, any finite value; NaN → 360) every `lambda_step_nm` (nm, clamped to
    /// [1e-3, 1e4]; NaN → 10). At most [`TABLE_CAPACITY`] values are kept (the rest are
    /// ignored); an empty slice gives the zero spectrum.
    pub fn new(lambda_min_nm: f32, lambda_step_nm: f32, values: &[f32]) -> Self {
        let lambda_min_nm = if lambda_min_nm.is_finite() { lambda_min_nm } else { LAMBDA_MIN };
        let lambda_step_nm =
            if lambda_step_nm.is_nan() { 10.0 } else { lambda_step_nm.clamp(1e-3, 1e4) };
        let n = values.len().min(TABLE_CAPACITY);
        let mut stored = [0.0; TABLE_CAPACITY];
        for (dst, &src) in stored.iter_mut().zip(&values[..n]) {
            *dst = sanitize_coefficient(src);
        }
        Self { lambda_min_nm, lambda_step_nm, len: n as u8, values: stored }
    }

    /// The stored samples.
    pub fn values(&self) -> &[f32] {
        &self.values[..self.len as usize]
    }

    /// Wavelength of the first sample, in nm.
    pub fn lambda_min_nm(&self) -> f32 {
        self.lambda_min_nm
    }

    /// Spacing between samples, in nm.
    pub fn lambda_step_nm(&self) -> f32 {
        self.lambda_step_nm
    }

    /// Value at `lambda_nm` (nm): linear interpolation, constant extrapolation, 0 for NaN.
    #[inline]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        let n = self.len as usize;
        if n == 0 || lambda_nm.is_nan() {
            return 0.0;
        }
        let x = (lambda_nm - self.lambda_min_nm) / self.lambda_step_nm;
        if x.is_nan() || x <= 0.0 {
            return self.values[0];
        }
        if x >= (n - 1) as f32 {
            return self.values[n - 1];
        }
        let i = (x as usize).min(n - 2);
        let f = x - i as f32;
        let (a, b) = (self.values[i], self.values[i + 1]);
        // Convex combination of two non-negative values: stays in [min(a, b), max(a, b)].
        ((1.0 - f) * a + f * b).clamp(a.min(b), a.max(b))
    }

    /// Exact maximum over `[lo_nm, hi_nm]` (linear pieces peak at nodes or at the ends).
    fn max_over(&self, lo_nm: f32, hi_nm: f32) -> f32 {
        let mut m = self.eval(lo_nm).max(self.eval(hi_nm));
        for (i, &v) in self.values().iter().enumerate() {
            let l = self.lambda_min_nm + i as f32 * self.lambda_step_nm;
            if l > lo_nm && l < hi_nm {
                m = m.max(v);
            }
        }
        m
    }
}

/// The spectral shape of one medium coefficient (σ_a, σ_s or σ_t), in m⁻¹.
///
/// A closed set: match on it rather than boxing. All variants are `Copy` and evaluate without
/// allocation. Parameters are sanitised at evaluation time (NaN → 0, negative → 0, at most
/// [`MAX_COEFFICIENT`]), so no input produces NaN, ∞ or a negative coefficient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CoefficientSpectrum {
    /// Wavelength-independent value, m⁻¹, valid range [0, 1e30].
    Constant(f32),
    /// Linear-sRGB coefficients (m⁻¹ per channel) upsampled with the Jakob–Hanika sigmoid
    /// (pbrt-v4 `RGBUnboundedSpectrum`).
    Rgb(RgbUnboundedSpectrum),
    /// Ångström power law `β(λ) = β₅₅₀ · (λ / 550 nm)^−α` (Ångström 1929), the usual haze
    /// model. `beta_550`: m⁻¹, valid [0, 1e30]; `alpha`: dimensionless, valid
    /// [`ANGSTROM_ALPHA_RANGE`] (clamped), 0 = grey fog, ≈ 1.3 continental haze.
    Angstrom {
        /// Coefficient at 550 nm, m⁻¹, in [0, 1e30].
        beta_550: f32,
        /// Ångström exponent, dimensionless, in [−4, 4].
        alpha: f32,
    },
    /// Sea-level Rayleigh scattering of dry air at 15 °C, 1013.25 hPa
    /// ([`PENNDORF_RAYLEIGH_15C`], linear interpolation; λ⁻⁴ extrapolation outside
    /// 360–830 nm), times `scale` (dimensionless, e.g. a number-density ratio; valid [0, 1e20]).
    Rayleigh {
        /// Multiplier of the sea-level coefficient, dimensionless, in [0, 1e20].
        scale: f32,
    },
    /// A tabulated spectrum (m⁻¹), see [`CoefficientTable`].
    Table(CoefficientTable),
}

impl CoefficientSpectrum {
    /// Homogeneous haze or fog from a meteorological visibility: `σ_t(550 nm) = 3.912 / V`
    /// (Koschmieder), with Ångström exponent `angstrom` for the wavelength dependence.
    ///
    /// `visibility_m` (m) is clamped to [[`MIN_VISIBILITY_M`], [`MAX_VISIBILITY_M`]] = [1 m,
    /// 1000 km]; NaN means the clearest value. `angstrom` is clamped to
    /// [`ANGSTROM_ALPHA_RANGE`]; NaN → 0 (grey). Koschmieder's relation holds at the eye's
    /// peak sensitivity, hence the 550 nm anchor.
    pub fn from_visibility(visibility_m: f32, angstrom: f32) -> CoefficientSpectrum {
        let v = if visibility_m.is_nan() {
            MAX_VISIBILITY_M
        } else {
            visibility_m.clamp(MIN_VISIBILITY_M, MAX_VISIBILITY_M)
        };
        CoefficientSpectrum::Angstrom { beta_550: KOSCHMIEDER / v, alpha: sanitize_alpha(angstrom) }
    }

    /// Sea-level Rayleigh scattering (scale 1).
    pub const RAYLEIGH_SEA_LEVEL: CoefficientSpectrum =
        CoefficientSpectrum::Rayleigh { scale: 1.0 };

    /// Value at one wavelength `lambda_nm` (nm; meaningful in 360–830), in m⁻¹: finite, ≥ 0.
    #[inline]
    pub fn eval(&self, lambda_nm: f32) -> f32 {
        let v = match *self {
            CoefficientSpectrum::Constant(c) => c,
            CoefficientSpectrum::Rgb(rgb) => rgb.eval(lambda_nm),
            CoefficientSpectrum::Angstrom { beta_550, alpha } => {
                let beta = sanitize_coefficient(beta_550);
                if beta == 0.0 {
                    return 0.0;
                }
                let l = sanitize_lambda(lambda_nm);
                beta * (l / REFERENCE_WAVELENGTH_NM).powf(-sanitize_alpha(alpha))
            }
            CoefficientSpectrum::Rayleigh { scale } => {
                let s = sanitize_scale(scale);
                if s == 0.0 {
                    return 0.0;
                }
                s * rayleigh_sea_level(sanitize_lambda(lambda_nm))
            }
            CoefficientSpectrum::Table(t) => t.eval(lambda_nm),
        };
        sanitize_coefficient(v)
    }

    /// Values at the sampled wavelengths, in m⁻¹: finite, ≥ 0.
    #[inline]
    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        match self {
            // Constant: one sanitise instead of four evaluations.
            CoefficientSpectrum::Constant(c) => SampledSpectrum::splat(sanitize_coefficient(*c)),
            _ => SampledSpectrum::from_fn(|i| self.eval(lambda.lambda(i))),
        }
    }

    /// An upper bound of [`Self::eval`] over 360–830 nm, in m⁻¹ (for majorants).
    ///
    /// Exact for every variant (the maximum itself) up to float rounding, which is covered by
    /// a relative margin of 1e-5 for the RGB variant. O(1) except for `Rgb` (≈ 100
    /// evaluations of a golden-section search) and `Table` (one pass): cache it per medium.
    pub fn max_value(&self) -> f32 {
        match *self {
            CoefficientSpectrum::Constant(c) => sanitize_coefficient(c),
            CoefficientSpectrum::Rgb(rgb) => rgb_max(&rgb),
            CoefficientSpectrum::Angstrom { alpha, .. } => {
                // Monotone in λ: the maximum sits at an end of the range.
                let l = if sanitize_alpha(alpha) >= 0.0 { LAMBDA_MIN } else { LAMBDA_MAX };
                self.eval(l)
            }
            // Rayleigh decreases monotonically with λ.
            CoefficientSpectrum::Rayleigh { .. } => self.eval(LAMBDA_MIN),
            CoefficientSpectrum::Table(t) => t.max_over(LAMBDA_MIN, LAMBDA_MAX),
        }
    }

    /// True when the coefficient does not depend on wavelength (exactly), so a medium whose
    /// σ_t has this shape is not chromatic and one free-flight distance serves all
    /// wavelengths. The zero spectrum of every variant counts as constant.
    pub fn is_constant(&self) -> bool {
        match *self {
            CoefficientSpectrum::Constant(_) => true,
            CoefficientSpectrum::Rgb(rgb) => {
                // A sigmoid of a quadratic equal at three points is flat (quadratic through
                // three equal values is constant); greys are built exactly flat.
                let a = rgb.eval(LAMBDA_MIN);
                a == rgb.eval(0.5 * (LAMBDA_MIN + LAMBDA_MAX)) && a == rgb.eval(LAMBDA_MAX)
            }
            CoefficientSpectrum::Angstrom { beta_550, alpha } => {
                sanitize_coefficient(beta_550) == 0.0 || sanitize_alpha(alpha) == 0.0
            }
            CoefficientSpectrum::Rayleigh { scale } => sanitize_scale(scale) == 0.0,
            CoefficientSpectrum::Table(t) => {
                // Only the part that is sampled (360–830 nm) matters.
                let lo = t.eval(LAMBDA_MIN);
                lo == t.eval(LAMBDA_MAX)
                    && t.values().iter().enumerate().all(|(i, &v)| {
                        let l = t.lambda_min_nm + i as f32 * t.lambda_step_nm;
                        !(l > LAMBDA_MIN && l < LAMBDA_MAX) || v == lo
                    })
            }
        }
    }
}

/// NaN → 0, clamped to [`ANGSTROM_ALPHA_RANGE`].
#[inline]
fn sanitize_alpha(alpha: f32) -> f32 {
    if alpha.is_nan() { 0.0 } else { alpha.clamp(ANGSTROM_ALPHA_RANGE.0, ANGSTROM_ALPHA_RANGE.1) }
}

/// NaN → 0, clamped to [0, 1e20] (a Rayleigh density ratio).
#[inline]
fn sanitize_scale(s: f32) -> f32 {
    if s.is_nan() { 0.0 } else { s.clamp(0.0, 1e20) }
}

/// Keep wavelengths in [1, 1e5] nm so power laws stay finite (NaN → 550 nm).
#[inline]
fn sanitize_lambda(l: f32) -> f32 {
    if l.is_nan() { REFERENCE_WAVELENGTH_NM } else { l.clamp(1.0, 1e5) }
}

/// Penndorf 15 °C sea-level Rayleigh coefficient (m⁻¹) at `lambda_nm` (nm, in [1, 1e5]).
#[inline]
fn rayleigh_sea_level(lambda_nm: f32) -> f32 {
    let n = PENNDORF_RAYLEIGH_15C.len();
    let last_nm = PENNDORF_LAMBDA_MIN_NM + (n - 1) as f32 * PENNDORF_LAMBDA_STEP_NM;
    if lambda_nm <= PENNDORF_LAMBDA_MIN_NM {
        // λ⁻⁴ extrapolation below the table (the wavelength sampler never goes there).
        let r = PENNDORF_LAMBDA_MIN_NM / lambda_nm;
        return PENNDORF_RAYLEIGH_15C[0] * (r * r) * (r * r);
    }
    if lambda_nm >= last_nm {
        let r = last_nm / lambda_nm;
        return PENNDORF_RAYLEIGH_15C[n - 1] * (r * r) * (r * r);
    }
    let x = (lambda_nm - PENNDORF_LAMBDA_MIN_NM) / PENNDORF_LAMBDA_STEP_NM;
    let i = (x as usize).min(n - 2);
    let f = x - i as f32;
    (1.0 - f) * PENNDORF_RAYLEIGH_15C[i] + f * PENNDORF_RAYLEIGH_15C[i + 1]
}

/// Maximum of an RGB-upsampled spectrum over 360–830 nm.
///
/// `RgbUnboundedSpectrum` is `scale · s(q(t))` with `s` a monotone sigmoid and `q` a
/// quadratic, so it is unimodal or monotone on the interval: the maximum is at an end or at
/// the single interior peak, which a golden-section search finds (Kiefer 1953).
fn rgb_max(rgb: &RgbUnboundedSpectrum) -> f32 {
    let f = |l: f32| rgb.eval(l);
    let ends = f(LAMBDA_MIN).max(f(LAMBDA_MAX));
    let (mut a, mut b) = (LAMBDA_MIN, LAMBDA_MAX);
    const INV_PHI: f32 = 0.618_034;
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    let mut best = ends.max(fc).max(fd);
    // 60 iterations shrink 470 nm by 0.618^60 ≈ 3e-13: far below f32 resolution.
    for _ in 0..60 {
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - INV_PHI * (b - a);
            fc = f(c);
            best = best.max(fc);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + INV_PHI * (b - a);
            fd = f(d);
            best = best.max(fd);
        }
        if b - a < 1e-4 {
            break;
        }
    }
    // Margin for rounding between the search's best sample and the true peak; never above the
    // analytic bound `scale` (the sigmoid is < 1).
    sanitize_coefficient((best * (1.0 + 1e-5)).min(rgb.scale()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;
    use glam::Vec3;

    /// Dense 0.1 nm scan of `eval` over 360–830 nm, plus a table's own node wavelengths
    /// (where its peaks are).
    fn scan_max(c: &CoefficientSpectrum) -> f32 {
        let scan = (0..=4700).map(|i| c.eval(LAMBDA_MIN + i as f32 * 0.1)).fold(0.0, f32::max);
        match c {
            CoefficientSpectrum::Table(t) => (0..t.values().len())
                .map(|i| t.lambda_min_nm() + i as f32 * t.lambda_step_nm())
                .filter(|l| (LAMBDA_MIN..=LAMBDA_MAX).contains(l))
                .map(|l| c.eval(l))
                .fold(scan, f32::max),
            _ => scan,
        }
    }

    #[test]
    fn penndorf_table_matches_csv_grid() {
        // The CSV grid: 360..=830 nm every 10 nm; spot values copied from the file.
        let c = CoefficientSpectrum::RAYLEIGH_SEA_LEVEL;
        for (l, want) in [(360.0, 6.6783e-05), (550.0, 1.1622e-05), (830.0, 2.2561e-06)] {
            let got = c.eval(l);
            // Exact node values: only f32 rounding of the interpolation weights (f = 0).
            assert!((got - want).abs() <= 1e-6 * want, "Rayleigh({l}) = {got}, CSV {want}");
        }
    }

    #[test]
    fn rayleigh_penndorf_agrees_with_lambda4_law() {
        // Shape: λ⁻⁴ anchored at Penndorf's own 550 nm value agrees within 6 % over 360–830
        // nm. The residual is the dispersion of n − 1, which grows towards the UV: measured
        // −2.0 % (800 nm) to +5.5 % (360 nm) from the CSV.
        let c = CoefficientSpectrum::RAYLEIGH_SEA_LEVEL;
        let b550 = c.eval(550.0);
        for i in 0..=47 {
            let l = 360.0 + 10.0 * i as f32;
            let law = b550 * (550.0 / l).powi(4);
            let rel = (c.eval(l) / law - 1.0).abs();
            assert!(rel < 0.06, "λ = {l}: Penndorf {} vs λ⁻⁴ {law}, rel {rel}", c.eval(l));
        }
        // Level: Bruneton's fit (references.md §5.4, 13.558e-6 m⁻¹ at 550 nm) is 10–20 %
        // above Penndorf at 15 °C over the range (16.7 % at 550 nm; it corresponds to a
        // larger refractivity, ≈ 0 °C air), so the tolerance on the level is ±20 %.
        for i in 0..=47 {
            let l = 360.0 + 10.0 * i as f32;
            let bruneton = BRUNETON_RAYLEIGH_UM4 * (l / 1000.0).powi(-4);
            let ratio = bruneton / c.eval(l);
            assert!((1.0..1.2).contains(&ratio), "λ = {l}: Bruneton/Penndorf = {ratio}");
        }
        let bruneton_550 = BRUNETON_RAYLEIGH_UM4 * 0.55f32.powi(-4);
        // references.md quotes 13.558e-6; 1e-3 relative covers its 5 significant digits.
        assert!((bruneton_550 / 13.558e-6 - 1.0).abs() < 1e-3, "Bruneton(550) = {bruneton_550}");
    }

    #[test]
    fn angstrom_law_and_max() {
        let c = CoefficientSpectrum::Angstrom { beta_550: 2e-3, alpha: 1.3 };
        // Power-law evaluation in f32: a few ulp.
        assert!((c.eval(550.0) - 2e-3).abs() < 1e-9, "β(550) = {}", c.eval(550.0));
        let want = 2e-3 * (440.0f32 / 550.0).powf(-1.3);
        assert!((c.eval(440.0) / want - 1.0).abs() < 1e-5, "β(440) = {}", c.eval(440.0));
        assert_eq!(c.max_value(), c.eval(LAMBDA_MIN), "α > 0 peaks at 360 nm");
        let neg = CoefficientSpectrum::Angstrom { beta_550: 2e-3, alpha: -0.5 };
        assert_eq!(neg.max_value(), neg.eval(LAMBDA_MAX), "α < 0 peaks at 830 nm");
        assert!(!c.is_constant(), "α = 1.3 is chromatic");
        assert!(CoefficientSpectrum::Angstrom { beta_550: 1.0, alpha: 0.0 }.is_constant(), "α = 0");
    }

    #[test]
    fn koschmieder_visibility() {
        let c = CoefficientSpectrum::from_visibility(1000.0, 0.0);
        // 3.912 / 1000 m in f32: relative rounding only.
        assert!((c.eval(550.0) - 3.912e-3).abs() < 1e-8, "σ_t(550) = {}", c.eval(550.0));
        assert!(c.is_constant(), "α = 0 fog is grey");
        // Clamps: 0 m → 1 m, ∞ → 1000 km, NaN → 1000 km.
        let dense = CoefficientSpectrum::from_visibility(0.0, 1.0).eval(550.0);
        assert!((dense - KOSCHMIEDER).abs() < 1e-6, "V clamped to 1 m: {dense}");
        for v in [f32::INFINITY, f32::NAN, 1e12] {
            let s = CoefficientSpectrum::from_visibility(v, f32::NAN).eval(550.0);
            assert!((s - KOSCHMIEDER / MAX_VISIBILITY_M).abs() < 1e-12, "V = {v}: σ = {s}");
        }
    }

    #[test]
    fn table_interpolates_and_bounds() {
        let t = CoefficientTable::new(400.0, 100.0, &[1.0, 3.0, 2.0, f32::NAN, -1.0]);
        let c = CoefficientSpectrum::Table(t);
        assert_eq!(c.eval(400.0), 1.0, "first node");
        assert_eq!(c.eval(300.0), 1.0, "constant extrapolation below");
        assert_eq!(c.eval(450.0), 2.0, "midpoint of 1 and 3");
        assert_eq!(c.eval(700.0), 0.0, "NaN sanitised to 0");
        assert_eq!(c.eval(900.0), 0.0, "negative sanitised to 0, held beyond the end");
        assert_eq!(c.max_value(), 3.0, "peak node at 500 nm");
        let over = CoefficientTable::new(360.0, 10.0, &[1.0; 100]);
        assert_eq!(over.values().len(), TABLE_CAPACITY, "extra samples are dropped");
        assert!(CoefficientSpectrum::Table(over).is_constant(), "all-ones table is flat");
        assert!(!c.is_constant(), "varying table is chromatic");
        let empty = CoefficientSpectrum::Table(CoefficientTable::new(0.0, 0.0, &[]));
        assert_eq!(empty.eval(500.0), 0.0, "empty table is zero");
        assert!(empty.is_constant(), "empty table is flat zero");
    }

    #[test]
    fn rgb_grey_is_constant_and_max_is_tight() {
        let grey = CoefficientSpectrum::Rgb(RgbUnboundedSpectrum::new(Vec3::splat(0.2)));
        assert!(grey.is_constant(), "grey RGB is flat");
        // Grey upsampling is exact: 2m · s(c2) = 0.2 up to f32 rounding of the sigmoid.
        assert!((grey.max_value() - 0.2).abs() < 1e-5, "grey max {}", grey.max_value());
        let blue = CoefficientSpectrum::Rgb(RgbUnboundedSpectrum::new(Vec3::new(0.1, 0.3, 0.9)));
        assert!(!blue.is_constant(), "blue RGB is chromatic");
    }

    #[test]
    fn max_value_bounds_every_variant() {
        let mut rng = Pcg32::new(7, 1);
        for case in 0..200 {
            let rgb = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
            let cs = [
                CoefficientSpectrum::Constant(rng.next_f32()),
                CoefficientSpectrum::Rgb(RgbUnboundedSpectrum::new(rgb)),
                CoefficientSpectrum::Angstrom {
                    beta_550: rng.next_f32(),
                    alpha: 8.0 * rng.next_f32() - 4.0,
                },
                CoefficientSpectrum::Rayleigh { scale: rng.next_f32() },
                CoefficientSpectrum::Table(CoefficientTable::new(
                    300.0 + 200.0 * rng.next_f32(),
                    5.0 + 20.0 * rng.next_f32(),
                    &std::array::from_fn::<f32, 30, _>(|_| rng.next_f32()),
                )),
            ];
            for c in cs {
                let m = c.max_value();
                let s = scan_max(&c);
                assert!(m >= s, "case {case}: max_value {m} < scanned {s} for {c:?}");
                // Tightness: exact maxima up to the 1e-5 RGB margin and f32 rounding; the
                // 0.1 nm scan can undershoot a smooth RGB peak by ~(0.05 nm)²·f'' ≪ 1e-3.
                assert!(
                    m <= s * (1.0 + 1e-3) + 1e-12,
                    "case {case}: max_value {m} ≫ {s} for {c:?}"
                );
            }
        }
    }

    #[test]
    fn hostile_parameters_give_finite_non_negative_values() {
        let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -1.0, 0.0, 1e38, -1e38, 1e-45];
        let lambdas = SampledWavelengths::sample_uniform(0.37);
        for &a in &bad {
            for &b in &bad {
                let cs = [
                    CoefficientSpectrum::Constant(a),
                    CoefficientSpectrum::Rgb(RgbUnboundedSpectrum::new(Vec3::new(a, b, 1.0))),
                    CoefficientSpectrum::Angstrom { beta_550: a, alpha: b },
                    CoefficientSpectrum::Rayleigh { scale: a },
                    CoefficientSpectrum::Table(CoefficientTable::new(a, b, &[a, b, 1.0])),
                    CoefficientSpectrum::from_visibility(a, b),
                ];
                for c in cs {
                    let s = c.sample(&lambdas);
                    let m = c.max_value();
                    assert!(
                        s.is_finite() && s.min_component() >= 0.0,
                        "{c:?} sampled {s:?} at ({a}, {b})"
                    );
                    assert!(m.is_finite() && m >= 0.0, "{c:?} max {m}");
                    for l in [f32::NAN, -5.0, 0.0, 1e30, 360.0, 830.0] {
                        let v = c.eval(l);
                        assert!(v.is_finite() && v >= 0.0, "{c:?}.eval({l}) = {v}");
                    }
                }
            }
        }
    }
}
