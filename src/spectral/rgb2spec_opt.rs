//! Our own Gauss–Newton optimiser for the Jakob & Hanika 2019 RGB → spectrum coefficient
//! table (linear sRGB / Rec. 709 primaries, D65 white), in plain `std` Rust.
//!
//! This file owns the *fit*: given a target linear-sRGB albedo it finds the three coefficients
//! `c = (c0, c1, c2)` of the reflectance `r(λ) = s(c0·t² + c1·t + c2)` with the normalised
//! wavelength `t = (λ − 360 nm) / 470 nm` and the sigmoid `s(x) = ½ + x / (2√(1 + x²))`
//! (Jakob & Hanika 2019, "A Low-Dimensional Function Space for Efficient Spectral
//! Upsampling", §3, eq. 3–4), and it tabulates those coefficients over the paper's
//! max-component parameterisation (§4: for each largest channel `l`, a regular grid over the
//! two other channels divided by the maximum, and a non-uniform grid over the maximum `z`).
//!
//! **Where it runs.** `build.rs` includes this file (and `tables.rs`) with `#[path]` and calls
//! [`generate_table`] at build time, writing the binary table to `OUT_DIR`; the renderer then
//! `include_bytes!`es it (`rgb.rs`). Build time was chosen over a first-use `LazyLock` because
//! the build script is always compiled with `opt-level = 3` (Cargo.toml `build-override`), so
//! debug test runs do not pay a slow unoptimised fit on first use, and the cost is paid once
//! per change to this file or the data (seconds; the build script prints the time to
//! `$OUT_DIR/rgb2spec_srgb.txt`, and `benches/README.md` has a recorded one). The table is not downloaded or copied from anywhere.
//!
//! **The objective** (paper §3.2): the CIE 1976 L*a*b* distance (ΔE*ab, CIE 15:2004 §8.2.1)
//! between the reflectance's colour under D65 and the target colour, both with D65 as the
//! reference white. The colour of `r` is `XYZ = ∫ r(λ) D65(λ) x̄ȳz̄(λ) dλ / ∫ D65(λ) ȳ(λ) dλ`,
//! summed on nodes every [`NODE_STEP_NM`] = 1 nm whose weights are the 1 nm CMF·D65 products
//! (spread with hat weights if the node spacing is coarser, which makes the sum the exact
//! integral of the piecewise-linear interpolant of `r`). At 1 nm the fit's colour is exactly
//! the 1 nm rectangle rule of `cie::integrate_xyz_1nm`, so no discretisation error is left
//! (5 nm nodes were faster but left up to ΔE 0.25 for saturated primaries). The 3
//! residuals against 3 unknowns are solved by Gauss–Newton (here the square Newton step
//! `J Δc = −r`) with an analytic Jacobian and a backtracking line search; each table entry is warm-started from its neighbour along `z`, as the paper suggests (§4).

use super::tables;

/// Resolution of the coefficient table along each of its three axes (x, y and z).
pub const TABLE_RES: usize = 64;
/// Spacing of the integration nodes used by the fit, in nm.
pub const NODE_STEP_NM: f64 = 1.0;
/// Number of integration nodes on [360, 830] nm at [`NODE_STEP_NM`].
pub const N_NODES: usize = (FIT_LAMBDA_SPAN / NODE_STEP_NM) as usize + 1;
/// Shortest wavelength of the fit domain, in nm (the normalised wavelength `t` is 0 here).
pub const FIT_LAMBDA_MIN: f64 = 360.0;
/// Width of the fit domain, in nm (`t = 1` at 830 nm).
pub const FIT_LAMBDA_SPAN: f64 = 470.0;
/// Magic tag at the start of the encoded table (`"JHS1"`, little-endian u32).
pub const TABLE_MAGIC: u32 = u32::from_le_bytes(*b"JHS1");

/// The sigmoid `s(x) = ½ + x / (2√(1 + x²))` of Jakob & Hanika 2019, eq. 3 (maps ℝ → (0, 1)).
pub fn sigmoid(x: f64) -> f64 {
    if x.is_nan() {
        return 0.0;
    }
    if x.abs() > 1e150 {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 + 0.5 * x / (1.0 + x * x).sqrt()
}

/// d s / d x = ½ (1 + x²)^(−3/2).
fn sigmoid_derivative(x: f64) -> f64 {
    if x.abs() > 1e100 {
        return 0.0;
    }
    let q = 1.0 + x * x;
    0.5 / (q * q.sqrt())
}

/// The `k`-th of `res` nodes along the table's `z` (maximum component) axis:
/// `smoothstep(smoothstep(k / (res − 1)))`, which packs nodes near black and white where the
/// coefficients change fastest (Jakob & Hanika 2019, §4).
pub fn z_node(k: usize, res: usize) -> f64 {
    let smoothstep = |t: f64| t * t * (3.0 - 2.0 * t);
    let t = if res > 1 { k as f64 / (res - 1) as f64 } else { 0.0 };
    smoothstep(smoothstep(t.clamp(0.0, 1.0)))
}

/// Linear sRGB → XYZ with the IEC 61966-2-1 matrix ([`tables::SRGB_TO_XYZ`]).
pub fn srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    let m = &tables::SRGB_TO_XYZ;
    std::array::from_fn(|r| m[r][0] * rgb[0] + m[r][1] * rgb[1] + m[r][2] * rgb[2])
}

/// CIE 1976 f(t) (CIE 15:2004 eq. 8.3) and its derivative.
fn lab_f(t: f64) -> (f64, f64) {
    const D: f64 = 6.0 / 29.0;
    if t > D * D * D {
        let c = t.cbrt();
        (c, 1.0 / (3.0 * c * c))
    } else {
        (t / (3.0 * D * D) + 4.0 / 29.0, 1.0 / (3.0 * D * D))
    }
}

/// Result of one fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitResult {
    /// Coefficients (c0, c1, c2) of `s(c0 t² + c1 t + c2)`, `t = (λ − 360) / 470`.
    pub coeffs: [f64; 3],
    /// Remaining CIE76 ΔE*ab between the fitted and the target colour (under D65).
    pub delta_e: f64,
    /// Gauss–Newton iterations used.
    pub iterations: u32,
}

/// Precomputed integration weights for the fit (colour of a sigmoid spectrum under D65).
#[derive(Clone, Debug)]
pub struct Fitter {
    /// Normalised wavelength of each node, t ∈ [0, 1].
    t: [f64; N_NODES],
    /// Hat-filtered `x̄ȳz̄·D65·Δλ / ∫D65 ȳ dλ` per node; Σ of the ȳ weights is 1.
    w: [[f64; 3]; N_NODES],
    /// XYZ of the perfect reflector (r ≡ 1): the L*a*b* reference white.
    white: [f64; 3],
}

impl Default for Fitter {
    fn default() -> Self {
        Self::new()
    }
}

impl Fitter {
    /// Build the integration weights from the embedded 1 nm CMFs and D65.
    pub fn new() -> Self {
        let (cmf, _) = tables::cmf_1nm();
        let d65 = tables::d65_normalised_1nm(&cmf);
        let y_int = tables::y_integral(&cmf);
        let mut w = [[0.0; 3]; N_NODES];
        for i in 0..tables::N_1NM {
            // 1 nm sample i sits at node position i / 5: split it between the two nodes.
            let pos = i as f64 / NODE_STEP_NM;
            let k = (pos.floor() as usize).min(N_NODES - 1);
            let frac = pos - k as f64;
            for c in 0..3 {
                let v = cmf[i][c] * d65[i] / y_int;
                w[k][c] += (1.0 - frac) * v;
                if k + 1 < N_NODES {
                    w[k + 1][c] += frac * v;
                }
            }
        }
        let t = std::array::from_fn(|k| k as f64 * NODE_STEP_NM / FIT_LAMBDA_SPAN);
        let mut white = [0.0; 3];
        for wk in &w {
            for c in 0..3 {
                white[c] += wk[c];
            }
        }
        Self { t, w, white }
    }

    /// XYZ (Y = 1 for a perfect reflector) of the sigmoid spectrum with coefficients `c` under D65.
    pub fn xyz(&self, c: [f64; 3]) -> [f64; 3] {
        let mut xyz = [0.0; 3];
        for (t, w) in self.t.iter().zip(&self.w) {
            let s = sigmoid((c[0] * t + c[1]) * t + c[2]);
            for k in 0..3 {
                xyz[k] += w[k] * s;
            }
        }
        xyz
    }

    /// XYZ and ∂XYZ/∂c (row = X, Y, Z; column = c0, c1, c2).
    fn xyz_and_jacobian(&self, c: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut xyz = [0.0; 3];
        let mut jac = [[0.0; 3]; 3];
        for (&t, w) in self.t.iter().zip(&self.w) {
            let x = (c[0] * t + c[1]) * t + c[2];
            // One square root for both s and s' (the hot loop of the table build).
            let (s, ds) = if x.abs() < 1e100 {
                let r = 1.0 / (1.0 + x * x).sqrt();
                (0.5 + 0.5 * x * r, 0.5 * r * r * r)
            } else {
                (sigmoid(x), sigmoid_derivative(x))
            };
            let basis = [t * t, t, 1.0];
            for k in 0..3 {
                xyz[k] += w[k] * s;
                for j in 0..3 {
                    jac[k][j] += w[k] * ds * basis[j];
                }
            }
        }
        (xyz, jac)
    }

    /// CIE L*a*b* of `xyz` relative to the D65 perfect reflector, with ∂Lab/∂XYZ.
    fn lab_and_jacobian(&self, xyz: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let (fx, dx) = lab_f(xyz[0] / self.white[0]);
        let (fy, dy) = lab_f(xyz[1] / self.white[1]);
        let (fz, dz) = lab_f(xyz[2] / self.white[2]);
        let (dx, dy, dz) = (dx / self.white[0], dy / self.white[1], dz / self.white[2]);
        let lab = [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)];
        let jac = [
            [0.0, 116.0 * dy, 0.0],
            [500.0 * dx, -500.0 * dy, 0.0],
            [0.0, 200.0 * dy, -200.0 * dz],
        ];
        (lab, jac)
    }

    /// CIE L*a*b* (D65 reference white) of an XYZ colour.
    pub fn lab(&self, xyz: [f64; 3]) -> [f64; 3] {
        self.lab_and_jacobian(xyz).0
    }

    /// Residual `Lab(c) − target` and its Jacobian with respect to `c`.
    fn residual(&self, c: [f64; 3], target: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let (xyz, jx) = self.xyz_and_jacobian(c);
        let (lab, jl) = self.lab_and_jacobian(xyz);
        let r = std::array::from_fn(|k| lab[k] - target[k]);
        let j = std::array::from_fn(|a| {
            std::array::from_fn(|b| (0..3).map(|m| jl[a][m] * jx[m][b]).sum())
        });
        (r, j)
    }

    /// Fit the coefficients reproducing linear-sRGB albedo `rgb` (components in [0, 1]),
    /// starting from `start`. Stops when ΔE < 1e-5, when no step improves, or after 64
    /// iterations.
    pub fn fit(&self, rgb: [f64; 3], start: [f64; 3]) -> FitResult {
        let target = self.lab(srgb_to_xyz(rgb));
        let mut c = start;
        let (mut r, mut j) = self.residual(c, target);
        let mut norm = norm3(r);
        let mut iterations = 0;
        while iterations < 64 && norm > 1e-5 {
            iterations += 1;
            let Some(step) = solve3(j, [-r[0], -r[1], -r[2]]) else {
                break;
            };
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let trial = std::array::from_fn(|k| c[k] + alpha * step[k]);
                let (r2, j2) = self.residual(trial, target);
                let n2 = norm3(r2);
                if n2 < norm {
                    (c, r, j, norm) = (trial, r2, j2, n2);
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        FitResult { coeffs: c, delta_e: norm, iterations }
    }
}

fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Solve the 3×3 system `a x = b` by Gaussian elimination with partial pivoting; `None` when
/// (numerically) singular.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale.is_nan() || scale <= 0.0 || scale.is_infinite() {
        return None;
    }
    for col in 0..3 {
        let piv = (col..3).max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))?;
        if a[piv][col].abs() <= 1e-14 * scale {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..3 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (dst, src) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *dst -= f * src;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let s: f64 = (row + 1..3).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// A generated coefficient table.
#[derive(Clone, Debug)]
pub struct Table {
    /// Resolution along each axis.
    pub res: usize,
    /// The `res` nodes along `z` ([`z_node`]).
    pub z_nodes: Vec<f32>,
    /// Coefficients, `3 · res³` triples, index `((l·res + zi)·res + yi)·res + xi` where `l` is
    /// the largest channel, `z = rgb[l]`, `x = rgb[(l+1)%3]/z`, `y = rgb[(l+2)%3]/z` and x, y
    /// are on the regular grid `i / (res − 1)`.
    pub coeffs: Vec<[f32; 3]>,
    /// Largest remaining ΔE*ab over all entries (excluding the black `z = 0` row).
    pub max_delta_e: f64,
}

/// Fit every table entry (three threads, one per largest channel).
///
/// The `z = 0` row (black, unreachable by a sigmoid) is fitted at `z = 1e-6` with the same
/// chromaticity instead; lookups only use it below the first non-zero node.
pub fn generate_table(res: usize) -> Table {
    let res = res.max(2);
    let fitter = Fitter::new();
    let z_nodes: Vec<f64> = (0..res).map(|k| z_node(k, res)).collect();
    let start_k = res / 5;
    let per_l = res * res * res;
    let slices: Vec<(Vec<[f32; 3]>, f64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..3)
            .map(|l| {
                let (fitter, z_nodes) = (&fitter, &z_nodes);
                scope.spawn(move || {
                    let mut out = vec![[0.0f32; 3]; per_l];
                    let mut worst = 0.0f64;
                    for yi in 0..res {
                        for xi in 0..res {
                            let x = xi as f64 / (res - 1) as f64;
                            let y = yi as f64 / (res - 1) as f64;
                            let mut fit_at = |zi: usize, start: [f64; 3]| {
                                let z = z_nodes[zi].max(1e-6);
                                let mut rgb = [0.0; 3];
                                rgb[l] = z;
                                rgb[(l + 1) % 3] = x * z;
                                rgb[(l + 2) % 3] = y * z;
                                let f = fitter.fit(rgb, start);
                                if zi > 0 {
                                    worst = worst.max(f.delta_e);
                                }
                                out[(zi * res + yi) * res + xi] = f.coeffs.map(|v| v as f32);
                                f.coeffs
                            };
                            let mut c = [0.0; 3];
                            let mut c_start = c;
                            for zi in start_k..res {
                                c = fit_at(zi, c);
                                if zi == start_k {
                                    c_start = c;
                                }
                            }
                            c = c_start;
                            for zi in (0..start_k).rev() {
                                c = fit_at(zi, c);
                            }
                        }
                    }
                    (out, worst)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| (vec![[0.0; 3]; per_l], f64::INFINITY)))
            .collect()
    });
    let max_delta_e = slices.iter().map(|s| s.1).fold(0.0, f64::max);
    let coeffs = slices.into_iter().flat_map(|s| s.0).collect();
    Table { res, z_nodes: z_nodes.iter().map(|&z| z as f32).collect(), coeffs, max_delta_e }
}

/// Serialise a table: magic, `res` (u32), the `res` z nodes, then the coefficients, all
/// little-endian (f32 for values).
pub fn encode_table(table: &Table) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + 4 * (table.z_nodes.len() + 3 * table.coeffs.len()));
    out.extend_from_slice(&TABLE_MAGIC.to_le_bytes());
    out.extend_from_slice(&(table.res as u32).to_le_bytes());
    for z in &table.z_nodes {
        out.extend_from_slice(&z.to_le_bytes());
    }
    for c in table.coeffs.iter().flatten() {
        out.extend_from_slice(&c.to_le_bytes());
    }
    out
}

/// Parse [`encode_table`]'s output; `None` when the bytes are not a consistent table.
pub fn decode_table(bytes: &[u8]) -> Option<(usize, Vec<f32>, Vec<[f32; 3]>)> {
    let word = |i: usize| -> Option<[u8; 4]> { bytes.get(4 * i..4 * i + 4)?.try_into().ok() };
    if u32::from_le_bytes(word(0)?) != TABLE_MAGIC {
        return None;
    }
    let res = u32::from_le_bytes(word(1)?) as usize;
    if !(2..=256).contains(&res) || bytes.len() != 4 * (2 + res + 9 * res * res * res) {
        return None;
    }
    let f = |i: usize| word(i).map(f32::from_le_bytes);
    let z_nodes = (0..res).map(|k| f(2 + k)).collect::<Option<Vec<_>>>()?;
    let base = 2 + res;
    let coeffs = (0..3 * res * res * res)
        .map(|e| Some([f(base + 3 * e)?, f(base + 3 * e + 1)?, f(base + 3 * e + 2)?]))
        .collect::<Option<Vec<_>>>()?;
    Some((res, z_nodes, coeffs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        let f = Fitter::new();
        let target = f.lab(srgb_to_xyz([0.3, 0.5, 0.2]));
        let c = [1.5, -2.0, 0.3];
        let (r0, j) = f.residual(c, target);
        for b in 0..3 {
            let h = 1e-6;
            let mut cp = c;
            cp[b] += h;
            let mut cm = c;
            cm[b] -= h;
            let (rp, _) = f.residual(cp, target);
            let (rm, _) = f.residual(cm, target);
            for a in 0..3 {
                let fd = (rp[a] - rm[a]) / (2.0 * h);
                // Central differences: truncation ~h² and cancellation ~1e-16·|r|/h ≈ 1e-8.
                assert!(
                    (fd - j[a][b]).abs() < 1e-5 * (1.0 + fd.abs()),
                    "∂r{a}/∂c{b}: analytic {} vs FD {fd} at c = {c:?} (r = {r0:?})",
                    j[a][b]
                );
            }
        }
    }

    #[test]
    fn perfect_reflector_is_unit_white() {
        let f = Fitter::new();
        let white = f.xyz([0.0, 0.0, 1e300]);
        // Weights are normalised so Σ w_Y = 1 exactly (f64 round-off).
        assert!((white[1] - 1.0).abs() < 1e-12, "Y of r ≡ 1: {white:?}");
        let m = srgb_to_xyz([1.0, 1.0, 1.0]);
        // Spectral D65 white vs the IEC matrix white: x, y differ by ~1e-5 → XYZ by < 5e-4.
        for k in 0..3 {
            assert!(
                (white[k] - m[k]).abs() < 5e-4,
                "white[{k}] spectral {} vs matrix {}",
                white[k],
                m[k]
            );
        }
    }

    #[test]
    fn cold_start_fit_converges() {
        let f = Fitter::new();
        for rgb in
            [[0.8, 0.1, 0.1], [0.1, 0.6, 0.2], [0.05, 0.1, 0.7], [0.5, 0.5, 0.4], [0.9, 0.8, 0.05]]
        {
            let r = f.fit(rgb, [0.0; 3]);
            // 1e-3 ΔE: three orders below visibility; the solver stops at 1e-5 when it can.
            assert!(
                r.delta_e < 1e-3,
                "rgb {rgb:?}: ΔE {} after {} its, c = {:?}",
                r.delta_e,
                r.iterations,
                r.coeffs
            );
        }
    }

    #[test]
    fn solve3_solves() {
        let a = [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]];
        let x = [1.0, -2.0, 0.5];
        let b = std::array::from_fn(|r| (0..3).map(|c| a[r][c] * x[c]).sum());
        let got = solve3(a, b);
        // f64 elimination on a well-conditioned matrix: 1e-12.
        assert!(
            got.is_some_and(|g| (0..3).all(|k| (g[k] - x[k]).abs() < 1e-12)),
            "solve3 → {got:?}"
        );
        assert_eq!(
            solve3([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]], [1.0; 3]),
            None,
            "singular"
        );
    }

    #[test]
    fn table_encoding_round_trips() {
        let t = Table {
            res: 2,
            z_nodes: vec![0.0, 1.0],
            coeffs: (0..24).map(|i| [i as f32, -(i as f32), 0.5 * i as f32]).collect(),
            max_delta_e: 0.0,
        };
        let bytes = encode_table(&t);
        let decoded = decode_table(&bytes);
        assert_eq!(decoded, Some((2, t.z_nodes.clone(), t.coeffs.clone())), "decode(encode(t))");
        assert_eq!(decode_table(&bytes[..bytes.len() - 1]), None, "truncated table is rejected");
    }
}
