//! Exponential height fog: density `ρ(p) = exp(−(p.y − h₀)/H)` with closed-form optical
//! depth, its exact inverse (analytic free-flight sampling) and exact segment maxima.
//!
//! The density is dimensionless (1 at the base height); a medium multiplies it by a
//! [`super::CoefficientSpectrum`] in m⁻¹. World space is y-up, lengths in metres.
//!
//! Conventions shared by every function here, for the ray `x(t) = o + t·d`:
//! * `d` need not be unit length, and `t` is the ray parameter, in units of `|d|` metres.
//!   [`HeightFog::optical_depth`] returns `∫ ρ(o + t d) dt` in those same units, so the
//!   physical optical depth of `σ(p) = σ₀ ρ(p)` is `σ₀ · |d| · optical_depth(..)`; with a
//!   unit `d` it is simply `σ₀ · optical_depth(..)`.
//! * All internal arithmetic is f64, so rays of any length (up to `f32::MAX`) and any
//!   direction, including `d.y = ±1e-30`, stay accurate; results are clamped to finite f32.
//! * To keep everything finite the exponent is capped at [`MAX_FOG_EXPONENT`] = 80: below
//!   `h₀ − 80 H` the density is the constant `e^80 ≈ 5.5e34`. Every function (density,
//!   optical depth, inverse, maximum) uses the same capped density, so they stay consistent.
//!
//! The closed form is the standard one (references.md §5.4): for `e(t) = a + k t` with
//! `a = −(o_y − h₀)/H` and `k = −d_y/H`, `∫ e^{e(t)} dt = e^{e_max}·(1 − e^{−|k|Δ})/|k|`,
//! written with the larger end exponent factored out and `expm1`, so nothing overflows and the
//! horizontal limit `ρ·Δ` is reached smoothly as `k → 0`.

use glam::Vec3;

/// Largest exponent of the fog density; `exp(80) ≈ 5.5e34` leaves four decades of f32
/// headroom for products with coefficients and lengths.
pub const MAX_FOG_EXPONENT: f32 = 80.0;

/// Smallest accepted scale height, in m (smaller values, zero, negatives and NaN are raised
/// to it).
pub const MIN_SCALE_HEIGHT_M: f32 = 1e-3;

/// Largest accepted scale height, in m (larger values and +∞ are lowered to it; at 1e9 m the
/// fog is homogeneous over any terrestrial scene).
pub const MAX_SCALE_HEIGHT_M: f32 = 1e9;

/// Exponentially decreasing fog: `ρ(p) = exp(−(p.y − base_height) / scale_height)`.
///
/// Parameters are sanitised when used, never rejected: `base_height` (m, any finite value;
/// NaN → 0, ±∞ → ±f32::MAX) and `scale_height` (m, valid [[`MIN_SCALE_HEIGHT_M`],
/// [`MAX_SCALE_HEIGHT_M`]], clamped; NaN → the minimum). Typical ground fog: H = 10–100 m;
/// aerosol haze H ≈ 1200 m; Rayleigh air H ≈ 8000 m (references.md §5.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightFog {
    /// Height h₀ at which the density is 1, in m.
    pub base_height_m: f32,
    /// Scale height H (e-folding length), in m, in [1e-3, 1e9].
    pub scale_height_m: f32,
}

/// One piece of the capped density along a ray segment, in a local parameter `s ≥ 0`.
#[derive(Clone, Copy, Debug)]
enum Piece {
    /// Constant density `e^cap` over `len`.
    Capped { len: f64 },
    /// Density `exp(e_start + k s)` over `s ∈ [0, len]`, with `e_start, e_start + k·len ≤ cap`.
    Exp { e_start: f64, k: f64, len: f64 },
}

/// `(1 − e^{−m L}) / m` for `m ≥ 0`, `L ≥ 0` (L may be ∞): `∫_0^L e^{−m s} ds`.
///
/// f64 `expm1` is accurate to an ulp for all arguments, so no series branch is needed: for
/// tiny `x = mL` it returns `−x` exactly and the result is `L`.
#[inline]
fn decay_integral(m: f64, len: f64) -> f64 {
    if m == 0.0 {
        return len;
    }
    let x = m * len;
    if x == 0.0 {
        return len;
    }
    -f64::exp_m1(-x) / m
}

impl Piece {
    /// `∫ density ds` over the piece (may be +∞ for infinite pieces).
    #[inline]
    fn integral(self, cap: f64) -> f64 {
        match self {
            Piece::Capped { len } => {
                if len == 0.0 {
                    0.0
                } else {
                    cap.exp() * len
                }
            }
            Piece::Exp { e_start, k, len } => {
                if len == 0.0 {
                    return 0.0;
                }
                // Factor out the larger end: the start for k ≤ 0, the end for k > 0 (len is
                // finite then, by construction in `pieces`).
                let e_max = if k > 0.0 { e_start + k * len } else { e_start };
                let rho_max = e_max.min(cap).exp();
                if rho_max == 0.0 {
                    return 0.0; // below f64 range: density underflows everywhere here
                }
                rho_max * decay_integral(k.abs(), len)
            }
        }
    }

    /// Smallest `s ∈ [0, len]` with `∫_0^s density = tau`, given `0 ≤ tau ≤ integral`.
    #[inline]
    fn invert(self, cap: f64, tau: f64) -> f64 {
        if tau <= 0.0 {
            return 0.0;
        }
        match self {
            Piece::Capped { len } => (tau / cap.exp()).min(len),
            Piece::Exp { e_start, k, len } => {
                // Solve e^{e_start}·expm1(k s)/k = tau ⇒ s = ln(1 + r)/k, r = tau·k·e^{−e_start},
                // with |r| computed in log space so e^{−e_start} never overflows.
                let s = if k == 0.0 {
                    tau / e_start.exp()
                } else {
                    let ln_r = tau.ln() + k.abs().ln() - e_start;
                    if k > 0.0 {
                        if ln_r > 700.0 {
                            // ln(1 + r) = ln r + ln(1 + 1/r), r > e^700.
                            (ln_r + f64::ln_1p((-ln_r).exp())) / k
                        } else {
                            f64::ln_1p(ln_r.exp()) / k
                        }
                    } else if ln_r >= 0.0 {
                        // |r| ≥ 1: beyond the asymptotic total; only rounding gets here.
                        len
                    } else {
                        f64::ln_1p(-ln_r.exp()) / k
                    }
                };
                if s.is_nan() { len } else { s.clamp(0.0, len) }
            }
        }
    }
}

impl HeightFog {
    /// Fog with density 1 at `base_height_m` (m) and e-folding height `scale_height_m` (m).
    pub fn new(base_height_m: f32, scale_height_m: f32) -> Self {
        Self { base_height_m, scale_height_m }
    }

    /// Sanitised `(h₀, H)` in f64.
    #[inline]
    fn params(&self) -> (f64, f64) {
        let h0 = if self.base_height_m.is_nan() {
            0.0
        } else {
            self.base_height_m.clamp(-f32::MAX, f32::MAX)
        };
        let h = if self.scale_height_m.is_nan() {
            MIN_SCALE_HEIGHT_M
        } else {
            self.scale_height_m.clamp(MIN_SCALE_HEIGHT_M, MAX_SCALE_HEIGHT_M)
        };
        (h0 as f64, h as f64)
    }

    /// Density at `p` (m, world space): `exp(min(−(p.y − h₀)/H, 80))`, dimensionless, in
    /// `[0, e^80]`; 0 for NaN `p.y`.
    #[inline]
    pub fn density(&self, p: Vec3) -> f32 {
        if p.y.is_nan() {
            return 0.0;
        }
        let (h0, h) = self.params();
        let e = -(p.y as f64 - h0) / h;
        e.min(MAX_FOG_EXPONENT as f64).exp() as f32
    }

    /// Exponent at `t0` and rate `k` per unit `t`; `None` for NaN inputs.
    #[inline]
    fn exponent_line(&self, o: Vec3, d: Vec3, t0: f64) -> Option<(f64, f64)> {
        if o.y.is_nan() || d.y.is_nan() {
            return None;
        }
        let (h0, h) = self.params();
        let k = -(d.y.clamp(-f32::MAX, f32::MAX) as f64) / h;
        let a = -(o.y.clamp(-f32::MAX, f32::MAX) as f64 - h0) / h;
        let e0 = if k == 0.0 { a } else { a + k * t0 };
        Some((e0, k))
    }

    /// Sanitised `[t0, t1]` in f64: NaN → empty, `t0 ≥ −f32::MAX`, `t1 ≤ +∞`.
    #[inline]
    fn range(t0: f32, t1: f32) -> Option<(f64, f64)> {
        if t0.is_nan() || t1.is_nan() {
            return None;
        }
        let t0 = t0.max(-f32::MAX) as f64;
        let t1 = t1 as f64;
        if t1 > t0 { Some((t0, t1)) } else { None }
    }

    /// Split `s ∈ [0, len]` (exponent `e0 + k s`) into at most two pieces at the cap.
    #[inline]
    fn pieces(e0: f64, k: f64, len: f64) -> [Option<Piece>; 2] {
        let cap = MAX_FOG_EXPONENT as f64;
        if e0 >= cap {
            if k >= 0.0 {
                return [Some(Piece::Capped { len }), None];
            }
            let s_c = (e0 - cap) / -k; // time until the exponent drops below the cap
            if s_c >= len {
                return [Some(Piece::Capped { len }), None];
            }
            return [
                Some(Piece::Capped { len: s_c }),
                Some(Piece::Exp { e_start: cap, k, len: len - s_c }),
            ];
        }
        if k > 0.0 {
            let s_c = (cap - e0) / k;
            if s_c < len {
                return [
                    Some(Piece::Exp { e_start: e0, k, len: s_c }),
                    Some(Piece::Capped { len: len - s_c }),
                ];
            }
        }
        [Some(Piece::Exp { e_start: e0, k, len }), None]
    }

    /// `∫_{t0}^{t1} ρ(o + t d) dt` in closed form (units of `t`, i.e. `|d|` metres; see the
    /// module docs). `o` in m; `d` any vector (not necessarily unit); `t0 ≥ −f32::MAX`, `t1`
    /// may be +∞. Returns a finite value in `[0, f32::MAX]` (an infinite optical depth, e.g. a
    /// horizontal infinite ray, saturates at `f32::MAX`); 0 for empty or NaN ranges.
    pub fn optical_depth(&self, o: Vec3, d: Vec3, t0: f32, t1: f32) -> f32 {
        self.optical_depth_f64(o, d, t0, t1) as f32
    }

    /// [`Self::optical_depth`] in f64 (same clamping), for long planet-scale accumulations.
    pub fn optical_depth_f64(&self, o: Vec3, d: Vec3, t0: f32, t1: f32) -> f64 {
        let Some((t0, t1)) = Self::range(t0, t1) else { return 0.0 };
        let Some((e0, k)) = self.exponent_line(o, d, t0) else { return 0.0 };
        let cap = MAX_FOG_EXPONENT as f64;
        let total: f64 =
            Self::pieces(e0, k, t1 - t0).iter().flatten().map(|p| p.integral(cap)).sum();
        if total.is_nan() { 0.0 } else { total.clamp(0.0, f32::MAX as f64) }
    }

    /// Exact maximum of [`Self::density`] on the segment `[t0, t1]` (the density is monotone
    /// along a ray, so it is the larger end value, or `e^80` where the cap is reached; for
    /// `t1 = ∞` the limit). 0 for empty or NaN ranges.
    pub fn max_density(&self, o: Vec3, d: Vec3, t0: f32, t1: f32) -> f32 {
        let Some((t0, t1)) = Self::range(t0, t1) else { return 0.0 };
        let Some((e0, k)) = self.exponent_line(o, d, t0) else { return 0.0 };
        let e1 = if k == 0.0 {
            e0
        } else if t1.is_infinite() {
            if k > 0.0 { f64::INFINITY } else { f64::NEG_INFINITY }
        } else {
            e0 + k * (t1 - t0)
        };
        e0.max(e1).min(MAX_FOG_EXPONENT as f64).exp() as f32
    }

    /// The `t ∈ [t0, t1]` at which the optical depth from `t0` reaches `tau` (same units as
    /// [`Self::optical_depth`]: divide a physical optical depth by `σ₀·|d|`), by exact
    /// closed-form inversion; `None` when the whole segment has less than `tau` (the sample
    /// escapes), or `tau` is NaN. Negative `tau` counts as 0 (returns `t0`).
    ///
    /// Free-flight sampling: `tau = −ln(1 − u) / (σ₀ |d|)`.
    pub fn sample_optical_depth(
        &self,
        o: Vec3,
        d: Vec3,
        t0: f32,
        t1: f32,
        tau: f32,
    ) -> Option<f32> {
        if tau.is_nan() {
            return None;
        }
        let (t0f, t1f) = Self::range(t0, t1)?;
        let (e0, k) = self.exponent_line(o, d, t0f)?;
        let cap = MAX_FOG_EXPONENT as f64;
        let mut remaining = tau.max(0.0) as f64;
        if remaining == 0.0 {
            return Some(t0f as f32);
        }
        let mut start = 0.0f64;
        for piece in Self::pieces(e0, k, t1f - t0f).into_iter().flatten() {
            let total = piece.integral(cap);
            let len = match piece {
                Piece::Capped { len } | Piece::Exp { len, .. } => len,
            };
            if remaining <= total {
                let s = start + piece.invert(cap, remaining);
                let t = (t0f + s).min(t1f);
                return Some((t as f32).clamp(t0f as f32, t1f as f32));
            }
            remaining -= total;
            start += len;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    /// Adaptive Simpson quadrature of `f` on `[a, b]` in f64 (Kuncir 1962) with a fixed
    /// absolute per-panel tolerance `eps` (not halved per level, so f64 rounding noise can
    /// never force runaway recursion) and at most `depth` levels.
    fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, eps: f64) -> f64 {
        #[allow(clippy::too_many_arguments)]
        fn rec(
            f: &dyn Fn(f64) -> f64,
            a: f64,
            b: f64,
            fa: f64,
            fm: f64,
            fb: f64,
            whole: f64,
            eps: f64,
            depth: u32,
        ) -> f64 {
            let m = 0.5 * (a + b);
            let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
            let (flm, frm) = (f(lm), f(rm));
            let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
            let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
            if depth == 0 || (left + right - whole).abs() <= 15.0 * eps {
                return left + right + (left + right - whole) / 15.0;
            }
            rec(f, a, m, fa, flm, fm, left, eps, depth - 1)
                + rec(f, m, b, fm, frm, fb, right, eps, depth - 1)
        }
        let (fa, fm, fb) = (f(a), f(0.5 * (a + b)), f(b));
        let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
        rec(f, a, b, fa, fm, fb, whole, eps, 48)
    }

    /// Reference density in f64 along the ray (same cap).
    fn rho64(fog: &HeightFog, o: Vec3, d: Vec3, t: f64) -> f64 {
        let (h0, h) = fog.params();
        let y = o.y as f64 + t * d.y as f64;
        (-(y - h0) / h).min(MAX_FOG_EXPONENT as f64).exp()
    }

    fn random_ray(rng: &mut Pcg32) -> (HeightFog, Vec3, Vec3, f32, f32) {
        let fog = HeightFog::new(200.0 * rng.next_f32() - 100.0, 10f32.powf(4.0 * rng.next_f32()));
        let o = Vec3::new(rng.next_f32(), 400.0 * rng.next_f32() - 200.0, rng.next_f32())
            * Vec3::new(100.0, 1.0, 100.0);
        let dir = match rng.next_u32() % 4 {
            0 => Vec3::new(1.0, (2.0 * rng.next_f32() - 1.0) * 1e-6, 0.3), // near-horizontal
            1 => Vec3::new(0.0, if rng.next_u32().is_multiple_of(2) { 1.0 } else { -1.0 }, 0.0), // vertical
            2 => Vec3::new(1.0, 0.0, 0.0), // exactly horizontal
            _ => Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5),
        };
        let scale = 10f32.powf(3.0 * rng.next_f32() - 1.0); // non-unit |d|
        let t0 = 50.0 * rng.next_f32();
        let t1 = t0 + 10f32.powf(4.0 * rng.next_f32() - 1.0);
        (fog, o, dir * scale, t0, t1)
    }

    #[test]
    fn closed_form_matches_adaptive_quadrature() {
        let mut rng = Pcg32::new(11, 3);
        for case in 0..2000 {
            let (fog, o, d, t0, t1) = random_ray(&mut rng);
            let closed = fog.optical_depth_f64(o, d, t0, t1);
            // Per-panel tolerance 1e-13 of the expected size (the closed form only sets the
            // tolerance scale; the quadrature value is independent). Far below f64 noise of
            // the panel sums (≈ 1e-16 relative), so the recursion always terminates early.
            let f = |t: f64| rho64(&fog, o, d, t);
            let num = adaptive_simpson(&f, t0 as f64, t1 as f64, 1e-13 * closed.max(1e-300));
            // 1e-6 relative: the closed form is f64 and the quadrature converged to 1e-10;
            // the slack covers the f32 → f64 conversion of the cap crossing.
            assert!(
                (closed - num).abs() <= 1e-6 * num.abs() + 1e-300,
                "case {case}: closed {closed} vs quadrature {num}; fog {fog:?} o {o} d {d} t [{t0}, {t1}]"
            );
        }
    }

    #[test]
    fn near_horizontal_limit_is_smooth() {
        let fog = HeightFog::new(0.0, 50.0);
        let o = Vec3::new(0.0, 20.0, 0.0);
        let flat = fog.density(o) as f64 * 1e6;
        for dy in [1e-30f32, -1e-30, 1e-20, -1e-20, 1e-12, -1e-12, 0.0, -0.0] {
            let d = Vec3::new(1.0, dy, 0.0);
            let tau = fog.optical_depth_f64(o, d, 0.0, 1e6);
            // |Δexponent| ≤ 1e6 · 1e-12 / 50 = 2e-8 ⇒ relative change ≤ 2e-8 (+ f32 density
            // rounding 6e-8 in `flat`).
            assert!((tau / flat - 1.0).abs() < 2e-7, "dy = {dy}: τ = {tau}, ρΔ = {flat}");
        }
        // Huge t with tiny slope: finite, non-NaN, and the escape total for upward rays.
        for dy in [1e-30f32, -1e-30, 1e-6, -1e-6] {
            let d = Vec3::new(1.0, dy, 0.0);
            for t1 in [1e30f32, f32::MAX, f32::INFINITY] {
                let tau = fog.optical_depth(o, d, 0.0, t1);
                assert!(tau.is_finite() && tau >= 0.0, "dy {dy} t1 {t1}: τ = {tau}");
            }
        }
    }

    #[test]
    fn upward_infinite_ray_has_finite_escape_total() {
        // ∫_0^∞ ρ(o) e^{−t d_y/H} dt = ρ(o) H / d_y: a finite optical depth, so photons escape
        // with probability exp(−σ₀ ρ H / d_y) (references.md §5.4).
        let fog = HeightFog::new(10.0, 100.0);
        let o = Vec3::new(0.0, 30.0, 0.0);
        for dy in [1.0f32, 0.5, 0.01] {
            let d = Vec3::new((1.0 - dy * dy).sqrt(), dy, 0.0);
            let want = fog.density(o) as f64 * 100.0 / dy as f64;
            let got = fog.optical_depth_f64(o, d, 0.0, f32::INFINITY);
            // f32 density rounding (6e-8) dominates.
            assert!((got / want - 1.0).abs() < 1e-6, "dy {dy}: τ∞ = {got}, want {want}");
            assert!(
                fog.sample_optical_depth(o, d, 0.0, f32::INFINITY, (want * 1.001) as f32).is_none(),
                "escape"
            );
            assert!(
                fog.sample_optical_depth(o, d, 0.0, f32::INFINITY, (want * 0.999) as f32).is_some(),
                "no escape"
            );
        }
        // Downward infinite rays saturate at f32::MAX (the capped region is infinitely long).
        let down = fog.optical_depth(o, Vec3::NEG_Y, 0.0, f32::INFINITY);
        assert_eq!(down, f32::MAX, "downward infinite ray saturates");
        assert!(
            fog.sample_optical_depth(o, Vec3::NEG_Y, 0.0, f32::INFINITY, 1e30).is_some(),
            "always collides"
        );
    }

    #[test]
    fn inverse_round_trip_and_monotonicity() {
        let mut rng = Pcg32::new(5, 9);
        for case in 0..3000 {
            let (fog, o, d, t0, t1) = random_ray(&mut rng);
            let total = fog.optical_depth_f64(o, d, t0, t1);
            if total.is_nan() || total <= 0.0 {
                continue;
            }
            let frac = rng.next_f32() as f64;
            let tau = (frac * total) as f32;
            let t =
                fog.sample_optical_depth(o, d, t0, t1, tau).expect("tau below total must collide");
            assert!((t0..=t1).contains(&t), "case {case}: t {t} outside [{t0}, {t1}]");
            let back = fog.optical_depth_f64(o, d, t0, t);
            // Tolerance: t is rounded to f32 (relative 6e-8 of |t|), which moves τ by at most
            // ρ_max·ulp(t); plus 1e-6 relative for f32 tau.
            let slack =
                fog.max_density(o, d, t0, t1) as f64 * (t.abs().max(t0.abs()) as f64) * 1.2e-7
                    + 1e-6 * tau as f64;
            assert!(
                (back - tau as f64).abs() <= slack + 1e-30,
                "case {case}: τ(t0, {t}) = {back} vs {tau}; {fog:?} {o} {d} [{t0}, {t1}]"
            );
            // Monotone: more τ ⇒ later t.
            let tau2 = (tau as f64 * 0.5) as f32;
            let t2 = fog.sample_optical_depth(o, d, t0, t1, tau2).expect("half tau collides");
            assert!(t2 <= t, "case {case}: inverse not monotone {t2} > {t}");
            assert!(
                fog.sample_optical_depth(o, d, t0, t1, (total * 1.0001) as f32 + 1e-30).is_none(),
                "case {case}: beyond total must escape"
            );
            // Optical depth is monotone in t1.
            let mid = t0 + 0.5 * (t1 - t0);
            assert!(
                fog.optical_depth_f64(o, d, t0, mid) <= total,
                "case {case}: τ not monotone in t1"
            );
        }
    }

    #[test]
    fn max_density_is_exact_segment_max() {
        let mut rng = Pcg32::new(21, 4);
        for case in 0..500 {
            let (fog, o, d, t0, t1) = random_ray(&mut rng);
            let m = fog.max_density(o, d, t0, t1) as f64;
            let mut seen = 0.0f64;
            for i in 0..=64 {
                let t = t0 as f64 + (t1 as f64 - t0 as f64) * i as f64 / 64.0;
                // Compare in f32, the precision of the result (4e-54 underflows to 0 in both).
                let r = rho64(&fog, o, d, t) as f32 as f64;
                seen = seen.max(r);
                // f32 rounding of the returned maximum: 1e-6 relative.
                assert!(r <= m * (1.0 + 1e-6), "case {case}: ρ({t}) = {r} > max {m}");
            }
            // The max is attained at an end (both ends are sampled): f32 rounding again.
            assert!((seen - m).abs() <= 1e-6 * m, "case {case}: max {m} vs attained {seen}");
        }
    }

    #[test]
    fn exponent_cap_is_consistent() {
        let fog = HeightFog::new(0.0, 1.0);
        let cap = (MAX_FOG_EXPONENT as f64).exp() as f32;
        assert_eq!(fog.density(Vec3::new(0.0, -1e6, 0.0)), cap, "deep below: capped");
        assert_eq!(fog.density(Vec3::new(0.0, f32::NEG_INFINITY, 0.0)), cap, "-∞: capped");
        assert_eq!(fog.density(Vec3::new(0.0, 1e6, 0.0)), 0.0, "far above: 0");
        // A vertical ray crossing the cap at y = −80: τ = e^80·20 (below) + (e^80 − e^0) above.
        let o = Vec3::new(0.0, -100.0, 0.0);
        let got = fog.optical_depth_f64(o, Vec3::Y, 0.0, 100.0);
        let want = (80f64).exp() * 20.0 + ((80f64).exp() - 1.0);
        assert!((got / want - 1.0).abs() < 1e-12, "capped crossing τ = {got}, want {want}");
        let t = fog
            .sample_optical_depth(o, Vec3::Y, 0.0, 100.0, ((80f64).exp() * 10.0) as f32)
            .unwrap();
        // Inside the capped piece: t = τ / e^80 = 10 up to f32 rounding of tau.
        assert!((t - 10.0).abs() < 1e-5, "capped inverse t = {t}");
    }

    #[test]
    fn hostile_inputs_never_nan_or_inf() {
        let vals = [
            0.0f32,
            -0.0,
            1e-30,
            -1e-30,
            1.0,
            -1.0,
            1e30,
            -1e30,
            f32::MAX,
            -f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1e-45,
        ];
        let mut rng = Pcg32::new(1, 1);
        for i in 0..20000 {
            let mut pick = || {
                vals[(rng.next_u32() as usize) % vals.len()]
                    * if rng.next_u32().is_multiple_of(3) { rng.next_f32() } else { 1.0 }
            };
            let fog = HeightFog::new(pick(), pick());
            let o = Vec3::new(pick(), pick(), pick());
            let d = Vec3::new(pick(), pick(), pick());
            let (t0, t1, tau) = (pick(), pick(), pick());
            let od = fog.optical_depth(o, d, t0, t1);
            assert!(
                od.is_finite() && od >= 0.0,
                "iter {i}: τ = {od} for {fog:?} {o} {d} [{t0}, {t1}]"
            );
            let m = fog.max_density(o, d, t0, t1);
            assert!(m.is_finite() && m >= 0.0, "iter {i}: max = {m}");
            let rho = fog.density(o);
            assert!(rho.is_finite() && rho >= 0.0, "iter {i}: ρ = {rho}");
            if let Some(t) = fog.sample_optical_depth(o, d, t0, t1, tau) {
                assert!(
                    !t.is_nan() && t >= t0.max(-f32::MAX) && t <= t1,
                    "iter {i}: t = {t} outside [{t0}, {t1}]"
                );
            }
        }
    }
}
