//! The two precomputed tables of Hillaire 2020 ("A Scalable and Production Ready Sky and
//! Atmosphere Rendering Technique", EGSR 2020), built once per atmosphere on the CPU:
//!
//! - [`TransmittanceLut`]: column densities (∫ρ_R, ∫ρ_M, ∫ρ_O dt) from radius r along
//!   direction cosine μ to the top of the atmosphere, for rays that miss the ground, on
//!   Bruneton 2017's (r, μ) parameterisation (x_r = ρ/H, x_μ = (d − d_min)/(d_max − d_min)
//!   with ρ = √(r² − R_b²), H = √(R_t² − R_b²), d the distance to the top). Storing column
//!   densities instead of transmittance makes the table wavelength-independent: any
//!   spectrum's transmittance is `exp(−Σ β_k·col_k)`. 256 × 64 nodes (Hillaire's size).
//! - [`MultipleScatteringLut`]: Hillaire §5.2's Ψ_ms(h, μ_s) per unit solar irradiance, for
//!   each of the [`super::ATMOSPHERE_BANDS`] band wavelengths: second-order radiance
//!   `L_2nd = ∫ L_f(ω) p_u dω` (eq. 6; L_f = sun light scattered once with the isotropic
//!   phase p_u, plus the lit Lambertian ground) and the transfer factor
//!   `f_ms = ∫ p_u ∫ T σ_s dt dω` (eq. 7–8) give `Ψ_ms = L_2nd/(1 − f_ms)` (eq. 9–10, the
//!   geometric series of orders ≥ 2 under the paper's isotropy assumption). 32 × 32 nodes
//!   (μ_s ∈ [−1, 1] and altitude, both linear), 64 directions (as the paper; 32 computed,
//!   mirrored across the sun's vertical plane, which is a symmetry of the integrand),
//!   32 ray-march steps each.
//!
//! Both are bilinear in node coordinates. Built in parallel (rayon) and deterministically.

use rayon::prelude::*;

use glam::DVec3;

use super::bands::ATMOSPHERE_BANDS;
use super::{Atmosphere, Coefficients};

/// Transmittance-table nodes in μ (Hillaire 2020 / Bruneton 2017 size).
pub const TRANSMITTANCE_MU: usize = 256;
/// Transmittance-table nodes in r.
pub const TRANSMITTANCE_R: usize = 64;
/// Quadrature intervals per transmittance node (log-linear rule; see
/// [`Atmosphere::column_densities`]).
const TRANSMITTANCE_STEPS: usize = 160;
/// Multiple-scattering table nodes in μ_s and altitude (Hillaire 2020: 32 × 32).
pub const MS_NODES: usize = 32;
/// Directions per multiple-scattering node: cos θ strata × φ strata over [0, π].
const MS_COS_STRATA: usize = 8;
const MS_PHI_STRATA: usize = 4;
/// Ray-march steps per multiple-scattering direction.
const MS_STEPS: usize = 32;

/// Column densities to the top of the atmosphere (see the module docs).
#[derive(Clone, PartialEq)]
pub struct TransmittanceLut {
    bottom: f64,
    top: f64,
    data: Vec<[f32; 3]>,
}

impl std::fmt::Debug for TransmittanceLut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TransmittanceLut({TRANSMITTANCE_MU}×{TRANSMITTANCE_R})")
    }
}

impl TransmittanceLut {
    /// Tabulate `atm` (assumed sanitised).
    pub fn new(atm: &Atmosphere) -> Self {
        let (bottom, top) = (atm.bottom_radius_m, atm.top_radius_m);
        let mut lut =
            Self { bottom, top, data: vec![[0.0; 3]; TRANSMITTANCE_MU * TRANSMITTANCE_R] };
        let nodes: Vec<[f32; 3]> = (0..TRANSMITTANCE_MU * TRANSMITTANCE_R)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % TRANSMITTANCE_MU, k / TRANSMITTANCE_MU);
                let xm = i as f64 / (TRANSMITTANCE_MU - 1) as f64;
                let xr = j as f64 / (TRANSMITTANCE_R - 1) as f64;
                let (r, mu) = lut.unit_to_r_mu(xm, xr);
                let p = DVec3::new(0.0, r, 0.0);
                let d = DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), mu, 0.0);
                let t = atm.distance_to_top(p, d);
                atm.column_densities(p, d, t, TRANSMITTANCE_STEPS).map(|c| c as f32)
            })
            .collect();
        lut.data = nodes;
        lut
    }

    fn h(&self) -> f64 {
        (self.top * self.top - self.bottom * self.bottom).max(0.0).sqrt()
    }

    /// Node coordinates → (r, μ).
    fn unit_to_r_mu(&self, xm: f64, xr: f64) -> (f64, f64) {
        let h = self.h();
        let rho = h * xr;
        let r = (rho * rho + self.bottom * self.bottom).sqrt();
        let (dmin, dmax) = (self.top - r, rho + h);
        let d = dmin + xm * (dmax - dmin);
        let mu = if d <= 0.0 { 1.0 } else { (h * h - rho * rho - d * d) / (2.0 * r * d) };
        (r, mu.clamp(-1.0, 1.0))
    }

    /// (r, μ) → node coordinates in [0, 1]².
    fn r_mu_to_unit(&self, r: f64, mu: f64) -> (f64, f64) {
        let h = self.h();
        let r = r.clamp(self.bottom, self.top);
        let rho = (r * r - self.bottom * self.bottom).max(0.0).sqrt();
        let disc = r * r * (mu * mu - 1.0) + self.top * self.top;
        let d = (-r * mu + disc.max(0.0).sqrt()).max(0.0);
        let (dmin, dmax) = (self.top - r, rho + h);
        let xm = if dmax > dmin { (d - dmin) / (dmax - dmin) } else { 0.0 };
        (xm.clamp(0.0, 1.0), if h > 0.0 { (rho / h).clamp(0.0, 1.0) } else { 0.0 })
    }

    /// True if a ray from radius `r` with direction cosine `mu` (to the local vertical) hits
    /// the ground.
    #[inline]
    pub fn hits_ground(&self, r: f64, mu: f64) -> bool {
        mu < 0.0 && r * r * (mu * mu - 1.0) + self.bottom * self.bottom >= 0.0
    }

    /// Column densities from (r, μ) to the top (bilinear), or `None` if the ray hits the
    /// ground (the sun is behind the planet: Earth's shadow).
    #[inline]
    pub fn columns(&self, r: f64, mu: f64) -> Option<[f64; 3]> {
        if self.hits_ground(r, mu) {
            return None;
        }
        let (xm, xr) = self.r_mu_to_unit(r, mu);
        let (fx, fy) = (xm * (TRANSMITTANCE_MU - 1) as f64, xr * (TRANSMITTANCE_R - 1) as f64);
        let (i0, j0) =
            ((fx as usize).min(TRANSMITTANCE_MU - 2), (fy as usize).min(TRANSMITTANCE_R - 2));
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let at = |i: usize, j: usize| self.data[j * TRANSMITTANCE_MU + i];
        let (a, b, c, d) = (at(i0, j0), at(i0 + 1, j0), at(i0, j0 + 1), at(i0 + 1, j0 + 1));
        Some(std::array::from_fn(|k| {
            let lo = a[k] as f64 + (b[k] as f64 - a[k] as f64) * tx;
            let hi = c[k] as f64 + (d[k] as f64 - c[k] as f64) * tx;
            lo + (hi - lo) * ty
        }))
    }
}

/// Hillaire's Ψ_ms per band (see the module docs), per unit solar irradiance, sr⁻¹·m⁰ (a
/// radiance per W·m⁻²·nm⁻¹ of TOA irradiance).
#[derive(Clone, PartialEq)]
pub struct MultipleScatteringLut {
    height_m: f64,
    data: Vec<[f32; ATMOSPHERE_BANDS]>,
}

impl std::fmt::Debug for MultipleScatteringLut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MultipleScatteringLut({MS_NODES}×{MS_NODES}×{ATMOSPHERE_BANDS})")
    }
}

impl MultipleScatteringLut {
    /// Tabulate Ψ_ms for `atm` (sanitised) at the band coefficients `bands`.
    pub fn new(
        atm: &Atmosphere,
        tlut: &TransmittanceLut,
        bands: &[Coefficients; ATMOSPHERE_BANDS],
    ) -> Self {
        let height_m = atm.top_radius_m - atm.bottom_radius_m;
        let data = (0..MS_NODES * MS_NODES)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % MS_NODES, k / MS_NODES);
                let mu_s = -1.0 + 2.0 * i as f64 / (MS_NODES - 1) as f64;
                let h = height_m * j as f64 / (MS_NODES - 1) as f64 * (1.0 - 1e-9);
                psi_ms(atm, tlut, bands, h, mu_s)
            })
            .collect();
        Self { height_m, data }
    }

    /// Ψ_ms at altitude `h` (m) and sun cosine `mu_s` (bilinear, clamped), per band.
    #[inline]
    pub fn lookup(&self, h: f64, mu_s: f64) -> [f32; ATMOSPHERE_BANDS] {
        let n = (MS_NODES - 1) as f64;
        let fx = ((mu_s + 1.0) * 0.5).clamp(0.0, 1.0) * n;
        let fy = (h / self.height_m).clamp(0.0, 1.0) * n;
        let (i0, j0) = ((fx as usize).min(MS_NODES - 2), (fy as usize).min(MS_NODES - 2));
        let (tx, ty) = ((fx - i0 as f64) as f32, (fy - j0 as f64) as f32);
        let at = |i: usize, j: usize| &self.data[j * MS_NODES + i];
        let (a, b, c, d) = (at(i0, j0), at(i0 + 1, j0), at(i0, j0 + 1), at(i0 + 1, j0 + 1));
        std::array::from_fn(|k| {
            let lo = a[k] + (b[k] - a[k]) * tx;
            let hi = c[k] + (d[k] - c[k]) * tx;
            lo + (hi - lo) * ty
        })
    }
}

/// The ray march the multiple-scattering table and the sky radiance share: `n` (≥ 1)
/// steps along `p + t w` over `[0, t_end]` (m) with edges `t_k = t_end (k/n)²`, dense near
/// `p` where the air is densest, as `(dt, y)`: the step's length and its sample point at
/// `t_end ((k + ½)/n)²` (Hillaire 2020 §5.3 marches the same way).
#[inline]
pub(crate) fn quadratic_steps(
    p: DVec3,
    w: DVec3,
    t_end: f64,
    n: usize,
) -> impl Iterator<Item = (f64, DVec3)> {
    let mut prev = 0.0;
    (0..n).map(move |k| {
        let x1 = (k + 1) as f64 / n as f64;
        let xm = (k as f64 + 0.5) / n as f64;
        let t1 = t_end * x1 * x1;
        let dt = t1 - prev;
        prev = t1;
        (dt, p + w * (t_end * xm * xm))
    })
}

/// `∫ T·S dt` over one step of length `dt` with constant source and extinction `st`:
/// `(1 − e^{−σ_t dt})/σ_t` (Hillaire 2020 §5.3's energy-conserving step), and `e^{−σ_t dt}`.
#[inline]
pub(crate) fn step_integral(st: f64, dt: f64) -> (f64, f64) {
    let tau = st * dt;
    let tr = (-tau).exp();
    let integ = if tau > 1e-7 { (1.0 - tr) / st } else { dt * (1.0 - 0.5 * tau) };
    (integ, tr)
}

/// Ψ_ms at one node (Hillaire 2020 eqs. 5–10).
fn psi_ms(
    atm: &Atmosphere,
    tlut: &TransmittanceLut,
    bands: &[Coefficients; ATMOSPHERE_BANDS],
    h: f64,
    mu_s: f64,
) -> [f32; ATMOSPHERE_BANDS] {
    let p = DVec3::new(0.0, atm.bottom_radius_m + h, 0.0);
    let s = DVec3::new((1.0 - mu_s * mu_s).max(0.0).sqrt(), mu_s, 0.0);
    let p_u = 0.25 / std::f64::consts::PI;
    let ndir = (MS_COS_STRATA * MS_PHI_STRATA) as f64;
    let mut l2 = [0.0f64; ATMOSPHERE_BANDS];
    let mut fms = [0.0f64; ATMOSPHERE_BANDS];
    for a in 0..MS_COS_STRATA {
        let ct = -1.0 + 2.0 * (a as f64 + 0.5) / MS_COS_STRATA as f64;
        let st_ = (1.0 - ct * ct).max(0.0).sqrt();
        for b in 0..MS_PHI_STRATA {
            let phi = std::f64::consts::PI * (b as f64 + 0.5) / MS_PHI_STRATA as f64;
            let w = DVec3::new(st_ * phi.cos(), ct, st_ * phi.sin());
            let ground = atm.distance_to_ground(p, w);
            let t_end = ground.unwrap_or_else(|| atm.distance_to_top(p, w));
            let mut tv = [1.0f64; ATMOSPHERE_BANDS];
            for (dt, y) in quadratic_steps(p, w, t_end, MS_STEPS) {
                let r = y.length();
                let dens = atm.densities(r - atm.bottom_radius_m);
                let sun_cols = tlut.columns(r, y.dot(s) / r);
                for (c, coef) in bands.iter().enumerate() {
                    let (sr, sm, st) = coef.at(dens);
                    let ss = sr + sm;
                    let (integ, tr) = step_integral(st, dt);
                    let t_sun = sun_cols.map_or(0.0, |col| (-coef.optical_depth(col)).exp());
                    l2[c] += tv[c] * ss * t_sun * p_u * integ;
                    fms[c] += tv[c] * ss * integ;
                    tv[c] *= tr;
                }
            }
            if let Some(tg) = ground {
                let g = p + w * tg;
                let n = g.normalize();
                let mu_g = n.dot(s);
                if mu_g > 0.0 {
                    let cols = tlut.columns(atm.bottom_radius_m, mu_g);
                    for (c, coef) in bands.iter().enumerate() {
                        let t_sun = cols.map_or(0.0, |col| (-coef.optical_depth(col)).exp());
                        l2[c] += tv[c] * atm.ground_albedo / std::f64::consts::PI * mu_g * t_sun;
                    }
                }
            }
        }
    }
    std::array::from_fn(|c| {
        let l = l2[c] / ndir;
        // The geometric series needs f_ms < 1; it is ≤ 1 physically (a fraction of light),
        // the clamp guards extreme user atmospheres (Hillaire's code notes the same risk).
        let f = (fms[c] / ndir).clamp(0.0, 0.999);
        let v = l / (1.0 - f);
        if v.is_finite() && v > 0.0 { v as f32 } else { 0.0 }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transmittance_lut_matches_direct_quadrature() {
        // The table's bilinear reconstruction vs a 2000-interval quadrature, at random-ish
        // (r, μ) including grazing rays: the parameterisation concentrates nodes at the
        // horizon, so the optical depth error stays small where it matters. 1 % relative in
        // optical depth at τ_R(550) (measured max 0.3 %; bilinear error, O(node spacing²)).
        let atm = Atmosphere::earth();
        let lut = TransmittanceLut::new(&atm);
        let coef = atm.coefficients(550.0);
        for &(h, mu) in &[
            (0.0, 1.0),
            (0.0, 0.3),
            (0.0, 0.05),
            (0.0, 0.001),
            (1500.0, -0.01),
            (8000.0, 0.2),
            (30_000.0, -0.05),
            (55_000.0, 0.7),
        ] {
            let r = atm.bottom_radius_m + h;
            let p = DVec3::new(0.0, r, 0.0);
            let d = DVec3::new((1.0f64 - mu * mu).sqrt(), mu, 0.0);
            let exact =
                coef.optical_depth(atm.column_densities(p, d, atm.distance_to_top(p, d), 2000));
            let got = coef.optical_depth(lut.columns(r, mu).expect("above the horizon"));
            assert!((got / exact - 1.0).abs() < 1e-2, "h {h} μ {mu}: {got} vs {exact}");
        }
        assert!(lut.columns(atm.bottom_radius_m, -0.01).is_none(), "below the horizon");
    }
}
