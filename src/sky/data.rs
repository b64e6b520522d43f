//! Embedded sky data (`assets/sky/`, provenance in `assets/sky/README.md`), parsed once.
//!
//! Each table is compiled in with `include_str!` and parsed on first use inside a
//! `LazyLock`. Parsing cannot fail at run time in practice: the text is fixed at compile time
//! and the unit tests below check every table's shape and finiteness. Should a table ever be
//! malformed anyway, the parser still does not panic: it returns zero-filled data with
//! `valid == false`, and every model built from zero data returns zero radiance (never NaN).

use std::sync::LazyLock;

use super::json::Json;
use crate::spectral::tables::DAYLIGHT_BASIS_CSV;

const HOSEK_SKY_JSON: &str = include_str!("../../assets/sky/hosek_wilkie_sky_spectral.json");
const HOSEK_SOLAR_JSON: &str = include_str!("../../assets/sky/hosek_wilkie_solar_radiance.json");
const PREETHAM_JSON: &str = include_str!("../../assets/sky/preetham1999_constants.json");
const PREETHAM_SUN_CSV: &str =
    include_str!("../../assets/sky/preetham1999_sun_spectral_radiance_380_750_10nm.csv");
const PREETHAM_K_CSV: &str =
    include_str!("../../assets/sky/preetham1999_absorption_k_o_k_g_k_wa.csv");
const PEREZ_CSV: &str = include_str!("../../assets/sky/perez1993_sky_luminance_coefficients.csv");
const PEREZ_EFFICACY_JSON: &str =
    include_str!("../../assets/sky/perez1990_luminous_efficacy_coefficients.json");

/// Number of Hošek–Wilkie spectral bands.
pub(crate) const HOSEK_BANDS: usize = 11;
/// Centre wavelengths of the Hošek–Wilkie bands, nm (320, 360, …, 720).
pub(crate) const HOSEK_BAND_NM: [f32; HOSEK_BANDS] =
    [320.0, 360.0, 400.0, 440.0, 480.0, 520.0, 560.0, 600.0, 640.0, 680.0, 720.0];
/// Hošek–Wilkie sky: values per (band, albedo, turbidity, control point).
const HW_CP: usize = 6;
/// Number of Hošek–Wilkie F parameters.
pub(crate) const HW_PARAMS: usize = 9;
/// Number of Hošek–Wilkie 2013 solar elevation segments.
pub(crate) const HW_SOLAR_SEGMENTS: usize = 45;

/// Hošek–Wilkie 2012 sky coefficients and 2013 solar radiance data.
pub(crate) struct HosekData {
    /// `coefficients[band][albedo][turbidity][cp][param]`, flattened (11·2·10·6·9).
    pub coefficients: Vec<f64>,
    /// `radiance[band][albedo][turbidity][cp]`, flattened (11·2·10·6), W·m⁻²·sr⁻¹·nm⁻¹.
    pub radiance: Vec<f64>,
    /// `solar[band][turbidity][segment][k]`, flattened (11·10·45·4), highest power first.
    pub solar: Vec<f64>,
    /// Limb-darkening polynomial coefficients per band (μ⁰ … μ⁵).
    pub limb: [[f64; 6]; HOSEK_BANDS],
    /// True if every array had the expected size and finite values.
    pub valid: bool,
}

impl HosekData {
    /// The 9 parameters of control point `cp` for (band, albedo index, turbidity index).
    pub(crate) fn params(&self, band: usize, albedo: usize, turb: usize, cp: usize) -> [f64; 9] {
        let base = (((band * 2 + albedo) * 10 + turb) * HW_CP + cp) * HW_PARAMS;
        std::array::from_fn(|p| self.coefficients.get(base + p).copied().unwrap_or(0.0))
    }

    /// Radiance scale of control point `cp` for (band, albedo index, turbidity index).
    pub(crate) fn radiance_cp(&self, band: usize, albedo: usize, turb: usize, cp: usize) -> f64 {
        self.radiance.get(((band * 2 + albedo) * 10 + turb) * HW_CP + cp).copied().unwrap_or(0.0)
    }

    /// Solar polynomial coefficients (x³, x², x, 1) of (band, turbidity index, segment).
    pub(crate) fn solar_segment(&self, band: usize, turb: usize, seg: usize) -> [f64; 4] {
        let base = ((band * 10 + turb) * HW_SOLAR_SEGMENTS + seg) * 4;
        std::array::from_fn(|k| self.solar.get(base + k).copied().unwrap_or(0.0))
    }
}

/// Read a numeric array at `path` with exactly `n` finite entries.
fn numbers(doc: &Json, path: &[&str], n: usize) -> Option<Vec<f64>> {
    let v = doc.path(path)?.flat_numbers()?;
    (v.len() == n && v.iter().all(|x| x.is_finite())).then_some(v)
}

fn parse_hosek() -> Option<HosekData> {
    let sky = Json::parse(HOSEK_SKY_JSON)?;
    let sol = Json::parse(HOSEK_SOLAR_JSON)?;
    let coefficients = numbers(&sky, &["coefficients"], HOSEK_BANDS * 2 * 10 * HW_CP * HW_PARAMS)?;
    let radiance = numbers(&sky, &["radiance"], HOSEK_BANDS * 2 * 10 * HW_CP)?;
    let solar = numbers(&sol, &["solar_coefficients"], HOSEK_BANDS * 10 * HW_SOLAR_SEGMENTS * 4)?;
    let ld = numbers(&sol, &["limb_darkening_coefficients"], HOSEK_BANDS * 6)?;
    let wl = numbers(&sky, &["wavelengths_nm"], HOSEK_BANDS)?;
    if wl.iter().zip(HOSEK_BAND_NM).any(|(a, b)| (*a as f32) != b) {
        return None;
    }
    let limb = std::array::from_fn(|b| std::array::from_fn(|i| ld[b * 6 + i]));
    Some(HosekData { coefficients, radiance, solar, limb, valid: true })
}

/// The Hošek–Wilkie data, parsed on first use.
pub(crate) static HOSEK: LazyLock<HosekData> = LazyLock::new(|| {
    parse_hosek().unwrap_or(HosekData {
        coefficients: Vec::new(),
        radiance: Vec::new(),
        solar: Vec::new(),
        limb: [[0.0; 6]; HOSEK_BANDS],
        valid: false,
    })
});

/// Preetham, Shirley & Smits 1999 constants (paper appendix A.2 4-decimal variant) and the
/// sun tables of appendix A.1.
pub(crate) struct PreethamData {
    /// Perez A–E for luminance Y: rows A..E, `[m, q]` with coefficient = m·T + q.
    pub perez_lum: [[f64; 2]; 5],
    /// Perez A–E for chromaticity x.
    pub perez_x: [[f64; 2]; 5],
    /// Perez A–E for chromaticity y.
    pub perez_y: [[f64; 2]; 5],
    /// Zenith luminance constants c0..c3 (kcd/m²).
    pub zenith_c: [f64; 4],
    /// Zenith x: rows T², T, 1; columns θs³, θs², θs, 1.
    pub mx: [[f64; 4]; 3],
    /// Zenith y: same layout as `mx`.
    pub my: [[f64; 4]; 3],
    /// Extraterrestrial solar-disc radiance at 380, 390, …, 750 nm, W·m⁻²·sr⁻¹·nm⁻¹.
    pub sun_radiance: [f64; 38],
    /// Ozone absorption (λ nm, k 1/cm), increasing λ.
    pub k_o: Vec<(f64, f64)>,
    /// Mixed-gas absorption (λ nm, k 1/cm).
    pub k_g: Vec<(f64, f64)>,
    /// Water-vapour absorption (λ nm, k 1/cm).
    pub k_wa: Vec<(f64, f64)>,
    /// True if everything parsed with the expected sizes.
    pub valid: bool,
}

fn rows<const C: usize, const R: usize>(v: &[f64]) -> [[f64; C]; R] {
    std::array::from_fn(|r| std::array::from_fn(|c| v.get(r * C + c).copied().unwrap_or(0.0)))
}

/// CSV rows (header skipped) as a vector of string fields.
fn csv_rows(text: &str) -> impl Iterator<Item = Vec<&str>> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(str::trim).collect())
}

fn parse_preetham() -> Option<PreethamData> {
    let doc = Json::parse(PREETHAM_JSON)?;
    let p = ["perez_vs_turbidity", "paper_appendix_A2"];
    let perez = |k: &str| numbers(&doc, &[p[0], p[1], k], 10).map(|v| rows::<2, 5>(&v));
    let zc = numbers(&doc, &["zenith_luminance", "c"], 4)?;
    let mx = numbers(&doc, &["zenith_chromaticity", "paper", "Mx"], 12)?;
    let my = numbers(&doc, &["zenith_chromaticity", "paper", "My"], 12)?;
    let mut sun_radiance = [0.0; 38];
    let mut n_sun = 0;
    for r in csv_rows(PREETHAM_SUN_CSV) {
        let (Some(Ok(l)), Some(Ok(v))) =
            (r.first().map(|s| s.parse::<f64>()), r.get(1).map(|s| s.parse::<f64>()))
        else {
            return None;
        };
        let i = ((l - 380.0) / 10.0).round();
        if !(0.0..38.0).contains(&i) || (l - 380.0 - 10.0 * i).abs() > 1e-9 || !v.is_finite() {
            return None;
        }
        sun_radiance[i as usize] = v;
        n_sun += 1;
    }
    let (mut k_o, mut k_g, mut k_wa) = (Vec::new(), Vec::new(), Vec::new());
    for r in csv_rows(PREETHAM_K_CSV) {
        let (Some(name), Some(Ok(l)), Some(Ok(k))) =
            (r.first(), r.get(1).map(|s| s.parse::<f64>()), r.get(2).map(|s| s.parse::<f64>()))
        else {
            return None;
        };
        match *name {
            "k_o" => k_o.push((l, k)),
            "k_g" => k_g.push((l, k)),
            "k_wa" => k_wa.push((l, k)),
            _ => return None,
        }
    }
    let sorted = |t: &Vec<(f64, f64)>| t.windows(2).all(|w| w[0].0 < w[1].0);
    if n_sun != 38 || k_o.len() != 64 || k_g.len() != 4 || k_wa.len() != 13 {
        return None;
    }
    if !(sorted(&k_o) && sorted(&k_g) && sorted(&k_wa)) {
        return None;
    }
    Some(PreethamData {
        perez_lum: perez("Y")?,
        perez_x: perez("x")?,
        perez_y: perez("y")?,
        zenith_c: [zc[0], zc[1], zc[2], zc[3]],
        mx: rows::<4, 3>(&mx),
        my: rows::<4, 3>(&my),
        sun_radiance,
        k_o,
        k_g,
        k_wa,
        valid: true,
    })
}

/// The Preetham data, parsed on first use.
pub(crate) static PREETHAM: LazyLock<PreethamData> = LazyLock::new(|| {
    parse_preetham().unwrap_or(PreethamData {
        perez_lum: [[0.0; 2]; 5],
        perez_x: [[0.0; 2]; 5],
        perez_y: [[0.0; 2]; 5],
        zenith_c: [0.0; 4],
        mx: [[0.0; 4]; 3],
        my: [[0.0; 4]; 3],
        sun_radiance: [0.0; 38],
        k_o: Vec::new(),
        k_g: Vec::new(),
        k_wa: Vec::new(),
        valid: false,
    })
});

/// Piecewise-linear interpolation in an increasing `(x, y)` table, zero outside.
pub(crate) fn lerp_table(t: &[(f64, f64)], x: f64) -> f64 {
    let (Some(first), Some(last)) = (t.first(), t.last()) else {
        return 0.0;
    };
    if !(x >= first.0 && x <= last.0) {
        return 0.0;
    }
    let i = t.partition_point(|p| p.0 <= x).clamp(1, t.len().max(2) - 1);
    let (a, b) = (t[i - 1], t.get(i).copied().unwrap_or(t[i - 1]));
    if b.0 > a.0 { a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0) } else { a.1 }
}

/// Perez 1993 Table 1 and Perez 1990 Table 4.
pub(crate) struct PerezData {
    /// Per ε-bin: a1..a4, b1..b4, c1..c4, d1..d4, e1..e4.
    pub bins: [[f64; 20]; 8],
    /// Lower ε edge of each bin (bin 8 is open above).
    pub epsilon_min: [f64; 8],
    /// Diffuse-horizontal luminous efficacy a, b, c, d per bin (lm/W).
    pub efficacy_diffuse: [[f64; 4]; 8],
    /// Direct-normal luminous efficacy a, b, c, d per bin (lm/W).
    pub efficacy_direct: [[f64; 4]; 8],
    /// True if everything parsed with the expected sizes.
    pub valid: bool,
}

fn parse_perez() -> Option<PerezData> {
    let mut bins = [[0.0; 20]; 8];
    let mut epsilon_min = [0.0; 8];
    let mut n = 0;
    for r in csv_rows(PEREZ_CSV) {
        let v: Vec<f64> = r.iter().filter_map(|s| s.parse::<f64>().ok()).collect();
        // bin, ε_min, ε_max (bin 8 has "inf", which Rust parses as +∞), 20 coefficients.
        if v.len() != 23 {
            return None;
        }
        let coeffs = &v[3..];
        let b = (v[0] as usize).checked_sub(1).filter(|&b| b < 8)?;
        bins[b] = std::array::from_fn(|i| coeffs[i]);
        epsilon_min[b] = v[1];
        n += 1;
    }
    let doc = Json::parse(PEREZ_EFFICACY_JSON)?;
    let dif = numbers(&doc, &["diffuse_horizontal_abcd"], 32)?;
    let dir = numbers(&doc, &["direct_normal_abcd"], 32)?;
    (n == 8).then(|| PerezData {
        bins,
        epsilon_min,
        efficacy_diffuse: rows::<4, 8>(&dif),
        efficacy_direct: rows::<4, 8>(&dir),
        valid: true,
    })
}

/// The Perez data, parsed on first use.
pub(crate) static PEREZ: LazyLock<PerezData> = LazyLock::new(|| {
    parse_perez().unwrap_or(PerezData {
        bins: [[0.0; 20]; 8],
        epsilon_min: [1.0, 1.065, 1.23, 1.5, 1.95, 2.8, 4.5, 6.2],
        efficacy_diffuse: [[0.0; 4]; 8],
        efficacy_direct: [[0.0; 4]; 8],
        valid: false,
    })
});

/// Number of 5 nm nodes of the CIE daylight basis on 300..=830 nm.
pub(crate) const DAYLIGHT_NODES: usize = 107;

/// CIE daylight basis S0, S1, S2 at 300, 305, …, 830 nm (relative units).
pub(crate) static DAYLIGHT_BASIS: LazyLock<([[f32; 3]; DAYLIGHT_NODES], bool)> =
    LazyLock::new(|| {
        let mut out = [[0.0f32; 3]; DAYLIGHT_NODES];
        let mut n = 0;
        for r in csv_rows(DAYLIGHT_BASIS_CSV) {
            let v: Vec<f64> = r.iter().filter_map(|s| s.parse::<f64>().ok()).collect();
            if v.len() != 4 {
                continue;
            }
            let k = ((v[0] - 300.0) / 5.0).round();
            if (0.0..DAYLIGHT_NODES as f64).contains(&k) && (v[0] - 300.0 - 5.0 * k).abs() < 1e-9 {
                out[k as usize] = [v[1] as f32, v[2] as f32, v[3] as f32];
                n += 1;
            }
        }
        (out, n == DAYLIGHT_NODES)
    });

/// CIE daylight basis (S0, S1, S2) at `lambda_nm`, linear between 5 nm nodes (CIE 15:2004
/// §3.1 allows linear interpolation to 1 nm); zero outside [300, 830] nm and for NaN.
#[inline]
pub(crate) fn daylight_basis(lambda_nm: f32) -> [f32; 3] {
    let t = (lambda_nm - 300.0) / 5.0;
    if !(0.0..=(DAYLIGHT_NODES - 1) as f32).contains(&t) {
        return [0.0; 3];
    }
    let i = (t as usize).min(DAYLIGHT_NODES - 2);
    let f = t - i as f32;
    let (a, b) = (DAYLIGHT_BASIS.0[i], DAYLIGHT_BASIS.0[i + 1]);
    std::array::from_fn(|c| a[c] + (b[c] - a[c]) * f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hosek_data_has_expected_shape() {
        assert!(HOSEK.valid, "Hošek–Wilkie JSON failed to parse or has wrong sizes");
        // Limb-darkening polynomials sum to 1 at μ = 1 (shared/data/README.md check, quoted
        // to 3 decimals); band 1 (360 nm) sums to 0.99826 in the data itself, so allow 2e-3.
        for (b, ld) in HOSEK.limb.iter().enumerate() {
            let s: f64 = ld.iter().sum();
            assert!((s - 1.0).abs() < 2e-3, "band {b}: limb darkening sum {s}");
        }
        // Spot value from the file itself (first coefficient, band 0, albedo 0, T = 1).
        assert_eq!(HOSEK.params(0, 0, 0, 0)[0], -13.41049, "first spectral coefficient");
    }

    #[test]
    fn preetham_and_perez_data_have_expected_shape() {
        assert!(PREETHAM.valid, "Preetham constants/tables failed to parse");
        assert!(PEREZ.valid, "Perez tables failed to parse");
        assert!(DAYLIGHT_BASIS.1, "daylight basis CSV incomplete");
        // Values quoted in shared/docs/references.md §4.1 (exact decimal transcriptions).
        assert_eq!(PREETHAM.perez_lum[0], [0.1787, -1.463], "Preetham Y row A");
        assert_eq!(PREETHAM.zenith_c, [4.0453, -4.971, -0.2155, 2.4192], "zenith luminance");
        assert_eq!(PEREZ.bins[0][0..4], [1.3525, -0.2576, -0.269, -1.4366], "Perez bin 1 a");
        assert_eq!(PEREZ.epsilon_min, [1.0, 1.065, 1.23, 1.5, 1.95, 2.8, 4.5, 6.2], "ε edges");
        assert_eq!(PREETHAM.sun_radiance[18], 25060.2, "solar radiance at 560 nm");
        // The 1 nm lerp of k_g: 0 at 759, 3 at 760, 1.605 at 765 (halfway to 0.21).
        assert!((lerp_table(&PREETHAM.k_g, 765.0) - 1.605).abs() < 1e-12, "k_g lerp");
        assert_eq!(lerp_table(&PREETHAM.k_g, 800.0), 0.0, "k_g outside table");
        let s = daylight_basis(560.0);
        assert!(s[0] > 99.0 && s[0] < 101.0, "S0(560) ≈ 100, got {}", s[0]);
    }
}
