//! Embedded CIE data tables (CMFs, D65, daylight basis) and the sRGB matrices, in plain
//! `std` Rust with `f64` values.
//!
//! This file owns the *raw data*: the CSV text compiled in with `include_str!` from
//! `assets/spectral/` (provenance in `assets/spectral/README.md`) and allocation-free parsers
//! that turn it into fixed 1 nm arrays on [360, 830] nm. It depends on nothing but `std` so
//! that `build.rs` can include it with `#[path]` (the Jakob–Hanika table generator needs the
//! same CMFs and illuminant as the renderer). The renderer-facing, `f32`/`glam` views live in
//! `cie.rs`, `illuminant.rs` and `color.rs`, which parse this data once into `LazyLock`s.

/// Number of 1 nm samples on [360, 830] nm (both ends included).
pub const N_1NM: usize = 471;
/// First wavelength of the 1 nm grids, in nm.
pub const FIRST_NM: f64 = 360.0;

/// CIE 1931 2° CMFs, 360–830 nm at 1 nm (`wavelength_nm,x_bar,y_bar,z_bar`).
pub const CMF_CSV: &str = include_str!("../../assets/spectral/cie1931_2deg_cmf_360_830_1nm.csv");
/// CIE illuminant D65 relative SPD, 300–780 nm at 5 nm (`wavelength_nm,relative_spd`).
pub const D65_CSV: &str = include_str!("../../assets/spectral/cie_illuminant_d65_300_780_5nm.csv");
/// CIE daylight basis S0, S1, S2, 300–830 nm at 5 nm (`wavelength_nm,S0,S1,S2`).
pub const DAYLIGHT_BASIS_CSV: &str =
    include_str!("../../assets/spectral/cie_daylight_basis_S0_S1_S2_300_830_5nm.csv");

/// D65 daylight-basis weight M1 (CIE 15:2004 §3.1 formulas at x, y = 0.3127, 0.3290; value
/// as listed in `shared/data/README.md`). Dimensionless.
pub const D65_M1: f64 = -0.2897;
/// D65 daylight-basis weight M2 (same source as [`D65_M1`]). Dimensionless.
pub const D65_M2: f64 = -0.6668;

/// Linear sRGB (Rec. 709 primaries, D65 white) → CIE XYZ, row-major (`xyz[r] = Σ_c M[r][c]·rgb[c]`).
///
/// IEC 61966-2-1:1999 defines sRGB by its primaries (0.64, 0.33), (0.30, 0.60), (0.15, 0.06)
/// and white D65 (0.3127, 0.3290); the standard prints this matrix rounded to 4 decimals
/// (0.4124, 0.3576, 0.1805 / 0.2126, 0.7152, 0.0722 / 0.0193, 0.1192, 0.9505). These are the
/// unrounded values derived from those chromaticities (normalised so white has Y = 1); the
/// unit test `color::tests::srgb_matrix_matches_iec_primaries` re-derives them.
pub const SRGB_TO_XYZ: [[f64; 3]; 3] = [
    [0.412_390_799_265_959_5, 0.357_584_339_383_878, 0.180_480_788_401_834_3],
    [0.212_639_005_871_510_4, 0.715_168_678_767_755_9, 0.072_192_315_360_733_7],
    [0.019_330_818_715_591_85, 0.119_194_779_794_626, 0.950_532_152_249_660_6],
];
/// CIE XYZ → linear sRGB: the inverse of [`SRGB_TO_XYZ`] (IEC 61966-2-1 prints it rounded as
/// 3.2406, −1.5372, −0.4986 / −0.9689, 1.8758, 0.0415 / 0.0557, −0.2040, 1.0570).
pub const XYZ_TO_SRGB: [[f64; 3]; 3] = [
    [3.240_969_941_904_521, -1.537_383_177_570_093_5, -0.498_610_760_293_003_3],
    [-0.969_243_636_280_879_8, 1.875_967_501_507_720_6, 0.041_555_057_407_175_61],
    [0.055_630_079_696_993_61, -0.203_976_958_888_976_57, 1.056_971_514_242_878_6],
];

/// Parse up to `C` numeric columns after the wavelength of each CSV data row and hand
/// `(wavelength_nm, columns)` to `f`. The header and malformed rows are skipped (never
/// panics); callers check completeness by counting.
fn for_each_row<const C: usize>(csv: &str, mut f: impl FnMut(f64, [f64; C])) {
    for line in csv.lines().skip(1) {
        let mut fields = line.split(',').map(|s| s.trim().parse::<f64>());
        let Some(Ok(lambda)) = fields.next() else {
            continue;
        };
        let mut cols = [0.0; C];
        let mut ok = true;
        for c in cols.iter_mut() {
            match fields.next() {
                Some(Ok(v)) => *c = v,
                _ => ok = false,
            }
        }
        if ok {
            f(lambda, cols);
        }
    }
}

/// Index of an integer wavelength on the 1 nm grid, if it lies on [360, 830] nm.
fn index_1nm(lambda: f64) -> Option<usize> {
    let i = (lambda - FIRST_NM).round();
    if (lambda - FIRST_NM - i).abs() < 1e-9 && (0.0..N_1NM as f64).contains(&i) {
        Some(i as usize)
    } else {
        None
    }
}

/// CIE 1931 2° CMFs (x̄, ȳ, z̄) at 360..=830 nm, 1 nm steps, and the number of rows found
/// (471 when the embedded table is intact).
pub fn cmf_1nm() -> ([[f64; 3]; N_1NM], usize) {
    let mut out = [[0.0; 3]; N_1NM];
    let mut found = 0;
    for_each_row::<3>(CMF_CSV, |lambda, v| {
        if let Some(i) = index_1nm(lambda) {
            out[i] = v;
            found += 1;
        }
    });
    (out, found)
}

/// Relative D65 SPD (100 at 560 nm) at 360..=830 nm, 1 nm steps, and the number of 5 nm nodes
/// found (95 when intact).
///
/// 360–780 nm: the CIE 15:2004 5 nm table; 785–830 nm: rebuilt as S0 + M1·S1 + M2·S2 (CIE
/// 15:2004 §3.1, with [`D65_M1`], [`D65_M2`]) because the embedded table stops at 780 nm.
/// Between 5 nm nodes the SPD is interpolated linearly (CIE 15:2004 §7.2.1.1 recommends
/// linear interpolation of D65 when a finer grid is needed).
pub fn d65_relative_1nm() -> ([f64; N_1NM], usize) {
    const N5: usize = 95; // 360..=830 step 5
    let mut nodes = [f64::NAN; N5];
    let node_index = |lambda: f64| -> Option<usize> {
        let k = ((lambda - FIRST_NM) / 5.0).round();
        ((lambda - FIRST_NM - 5.0 * k).abs() < 1e-9 && (0.0..N5 as f64).contains(&k))
            .then_some(k as usize)
    };
    for_each_row::<1>(D65_CSV, |lambda, [v]| {
        if let Some(k) = node_index(lambda) {
            nodes[k] = v;
        }
    });
    for_each_row::<3>(DAYLIGHT_BASIS_CSV, |lambda, [s0, s1, s2]| {
        if let Some(k) = node_index(lambda)
            && lambda > 780.0 + 1e-9
        {
            nodes[k] = s0 + D65_M1 * s1 + D65_M2 * s2;
        }
    });
    let found = nodes.iter().filter(|v| v.is_finite()).count();
    let mut out = [0.0; N_1NM];
    for (i, o) in out.iter_mut().enumerate() {
        let k = i / 5;
        let t = (i % 5) as f64 / 5.0;
        let a = nodes[k];
        let b = if k + 1 < N5 { nodes[k + 1] } else { a };
        let v = a + (b - a) * t;
        *o = if v.is_finite() { v } else { 0.0 };
    }
    (out, found)
}

/// ∫ ȳ dλ over the 1 nm table (rectangle rule, Δλ = 1 nm), in nm.
pub fn y_integral(cmf: &[[f64; 3]; N_1NM]) -> f64 {
    cmf.iter().map(|c| c[1]).sum()
}

/// D65 on the 1 nm grid scaled so that ∫ D65·ȳ dλ / ∫ ȳ dλ = 1 (luminance Y = 1 with the
/// film's XYZ convention), both integrals as 1 nm sums.
pub fn d65_normalised_1nm(cmf: &[[f64; 3]; N_1NM]) -> [f64; N_1NM] {
    let (rel, _) = d65_relative_1nm();
    let num: f64 = rel.iter().zip(cmf).map(|(d, c)| d * c[1]).sum();
    let k = if num > 0.0 { y_integral(cmf) / num } else { 0.0 };
    rel.map(|d| d * k)
}
