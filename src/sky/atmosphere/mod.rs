//! A physical atmosphere: a spherical planet with an exponential Rayleigh layer, an
//! exponential Mie (aerosol) layer and an absorbing ozone tent, lit by the extraterrestrial
//! sun. Two solutions of the same radiative transfer:
//!
//! - [`reference`](mod@reference): a brute-force spectral Monte Carlo volumetric path
//!   tracer (delta / ratio tracking against a per-segment majorant through the spherical
//!   shell, NEE to the sun, unbounded multiple scattering, Lambertian ground). It is the
//!   ground truth, and slow.
//! - [`lut`] + [`sky`]: the fast table of Hillaire 2020 ("A Scalable and Production Ready Sky
//!   and Atmosphere Rendering Technique", EGSR 2020): a transmittance LUT, a multiple-
//!   scattering LUT (§5.2, eqs. 5–10) and a per-direction ray march of single scattering plus
//!   the multiple-scattering term (§5.3). [`sky::PhysicalSky`] is what `SkyModel::Physical`
//!   wraps; its per-direction radiance is tabulated by [`super::SkyTable`] like every model.
//!
//! # Parameters and units ([`Atmosphere`])
//! Defaults are Bruneton's Earth ([`Atmosphere::earth`]; `assets/sky/bruneton2017_*`,
//! Bruneton 2017 demo `Demo::InitModel`):
//!
//! | quantity | default | unit / range |
//! |---|---|---|
//! | planet (ground) radius `bottom_radius_m` | 6 360 000 | m, > 0 |
//! | atmosphere top `top_radius_m` | 6 420 000 | m, > bottom |
//! | Rayleigh `rayleigh_k` (β_R = k·λ_µm⁻⁴ at sea level) | 1.24062e-6 | m⁻¹·µm⁴, ≥ 0 |
//! | Rayleigh scale height | 8000 | m, > 0 |
//! | Mie Ångström α, β (β_M,ext = β/H·(λ/1 µm)^−α) | 0, 5.328e-3 | ≥ 0 |
//! | Mie scale height H | 1200 | m, > 0 |
//! | Mie single-scattering albedo | 0.9 | [0, 1] |
//! | Mie phase: Cornette–Shanks (= Draine α = 1) asymmetry g | 0.8 | (−1, 1) |
//! | ozone column | 300 | Dobson units (2.687e20 molecules/m²), ≥ 0 |
//! | ozone tent | 10–25–40 km | density 0 → 1 → 0, linear |
//! | ozone cross-section σ(λ) | IUP Bremen 233 K, 10 nm | m² |
//! | ground albedo (Lambertian) | 0.3 in brume (Bruneton: 0.1) | [0, 1] |
//! | observer altitude | 0 | m, [0, top − bottom) |
//! | TOA solar irradiance E(λ) | ASTM G-173 ETR, 10 nm means | W·m⁻²·nm⁻¹ |
//!
//! [`Atmosphere::with_turbidity`] replaces the aerosol by Preetham et al. 1999's turbidity
//! mapping (Appendix A.1: Ångström β = 0.04608·T − 0.04586, α = 1.3), so the physical sky
//! can be compared with Preetham and Hošek–Wilkie at the same turbidity.
//!
//! Spectra between the 10 nm nodes are linearly interpolated (clamped at 360 / 830 nm).
//! Geometry: the planet centre is at the origin; the observer sits at
//! `(0, bottom + altitude, 0)`, so the local up is +Y and directions are brume's.

pub mod bands;
pub mod lut;
pub mod reference;
pub mod sky;
mod spectra;

use glam::DVec3;

pub use reference::{ReferenceEstimate, ReferenceSettings, reference_radiance};
pub use sky::{ATMOSPHERE_BAND_NM, ATMOSPHERE_BANDS, PhysicalSky, PhysicalSunSpectrum};
pub use spectra::{atmosphere_data_ok, ozone_cross_section_m2, solar_irradiance};

/// Molecules per m² in one Dobson unit.
pub const DOBSON_UNIT_PER_M2: f64 = 2.687e20;

/// A spherical-shell atmosphere (see the module docs for units and defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Atmosphere {
    /// Planet (ground) radius, m.
    pub bottom_radius_m: f64,
    /// Radius of the top of the atmosphere, m (> bottom).
    pub top_radius_m: f64,
    /// Rayleigh constant k: β_R(λ) = k·(λ/µm)⁻⁴ at sea level, m⁻¹.
    pub rayleigh_k: f64,
    /// Rayleigh scale height, m.
    pub rayleigh_scale_height_m: f64,
    /// Mie Ångström exponent α.
    pub mie_angstrom_alpha: f64,
    /// Mie Ångström turbidity β (aerosol optical depth at 1 µm, vertical).
    pub mie_angstrom_beta: f64,
    /// Mie scale height, m.
    pub mie_scale_height_m: f64,
    /// Mie single-scattering albedo, [0, 1].
    pub mie_single_scattering_albedo: f64,
    /// Cornette–Shanks asymmetry g of the aerosol phase function.
    pub mie_g: f32,
    /// Total ozone column, Dobson units.
    pub ozone_column_du: f64,
    /// Ozone tent: bottom, peak and top altitudes, m.
    pub ozone_tent_m: [f64; 3],
    /// Lambertian ground albedo, [0, 1].
    pub ground_albedo: f64,
    /// Observer altitude above the ground, m.
    pub observer_altitude_m: f64,
}

/// Scattering and absorption coefficients at one wavelength, at unit density (sea level for
/// Rayleigh and Mie, the tent peak for ozone), m⁻¹.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Coefficients {
    /// Rayleigh scattering (no absorption), m⁻¹, ≥ 0.
    pub rayleigh_s_per_m: f64,
    /// Mie scattering, m⁻¹, ≥ 0.
    pub mie_s_per_m: f64,
    /// Mie extinction (scattering + absorption), m⁻¹, ≥ `mie_s_per_m`.
    pub mie_t_per_m: f64,
    /// Ozone absorption, m⁻¹, ≥ 0.
    pub ozone_a_per_m: f64,
}

impl Coefficients {
    /// Scattering σ_s and extinction σ_t at `density` (Rayleigh, Mie, ozone), m⁻¹.
    #[inline]
    pub fn at(&self, density: [f64; 3]) -> (f64, f64, f64) {
        let sr = self.rayleigh_s_per_m * density[0];
        let sm = self.mie_s_per_m * density[1];
        let st = sr + self.mie_t_per_m * density[1] + self.ozone_a_per_m * density[2];
        (sr, sm, st)
    }

    /// Optical depth of column densities `col` (m, from [`Atmosphere::column_densities`]).
    #[inline]
    pub fn optical_depth(&self, col: [f64; 3]) -> f64 {
        self.rayleigh_s_per_m * col[0] + self.mie_t_per_m * col[1] + self.ozone_a_per_m * col[2]
    }
}

impl Default for Atmosphere {
    fn default() -> Self {
        Self::earth()
    }
}

impl Atmosphere {
    /// Bruneton's Earth (module docs) with brume's default ground albedo 0.3.
    pub fn earth() -> Self {
        Self {
            bottom_radius_m: 6_360_000.0,
            top_radius_m: 6_420_000.0,
            rayleigh_k: 1.24062e-6,
            rayleigh_scale_height_m: 8000.0,
            mie_angstrom_alpha: 0.0,
            mie_angstrom_beta: 5.328e-3,
            mie_scale_height_m: 1200.0,
            mie_single_scattering_albedo: 0.9,
            mie_g: 0.8,
            ozone_column_du: 300.0,
            ozone_tent_m: [10_000.0, 25_000.0, 40_000.0],
            ground_albedo: 0.3,
            observer_altitude_m: 0.0,
        }
    }

    /// The same atmosphere with aerosols from a turbidity `t` (Preetham, Shirley & Smits
    /// 1999, Appendix A.1: Ångström β = 0.04608·T − 0.04586, α = 1.3). `t` is clamped to
    /// [1, 10] (NaN → 1); T = 1 leaves almost no aerosol (β = 0.0002).
    pub fn with_turbidity(mut self, t: f32) -> Self {
        let t = if t.is_nan() { 1.0 } else { t.clamp(1.0, 10.0) as f64 };
        self.mie_angstrom_beta = (0.04608 * t - 0.04586).max(0.0);
        self.mie_angstrom_alpha = 1.3;
        self
    }

    /// The same atmosphere with ground albedo `a` (clamped to [0, 1], NaN → 0).
    pub fn with_ground_albedo(mut self, a: f32) -> Self {
        self.ground_albedo = if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) as f64 };
        self
    }

    /// A copy with every parameter forced into its valid range (non-finite → default), so
    /// no input can produce NaN downstream.
    pub fn sanitized(&self) -> Self {
        let d = Self::earth();
        let pos = |v: f64, dv: f64| if v.is_finite() && v > 0.0 { v } else { dv };
        let nonneg = |v: f64, dv: f64| if v.is_finite() && v >= 0.0 { v } else { dv };
        let bottom = pos(self.bottom_radius_m, d.bottom_radius_m);
        let top = if self.top_radius_m.is_finite() && self.top_radius_m > bottom * (1.0 + 1e-6) {
            self.top_radius_m
        } else {
            bottom + (d.top_radius_m - d.bottom_radius_m)
        };
        let mut t = self.ozone_tent_m.map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 });
        if !(t[0] <= t[1] && t[1] <= t[2] && t[2] > t[0]) {
            t = d.ozone_tent_m;
        }
        let g = if self.mie_g.is_finite() { self.mie_g.clamp(-0.999, 0.999) } else { d.mie_g };
        let h_max = (top - bottom) * (1.0 - 1e-6);
        Self {
            bottom_radius_m: bottom,
            top_radius_m: top,
            rayleigh_k: nonneg(self.rayleigh_k, d.rayleigh_k),
            rayleigh_scale_height_m: pos(self.rayleigh_scale_height_m, d.rayleigh_scale_height_m),
            mie_angstrom_alpha: nonneg(self.mie_angstrom_alpha, d.mie_angstrom_alpha).min(4.0),
            mie_angstrom_beta: nonneg(self.mie_angstrom_beta, d.mie_angstrom_beta),
            mie_scale_height_m: pos(self.mie_scale_height_m, d.mie_scale_height_m),
            mie_single_scattering_albedo: nonneg(
                self.mie_single_scattering_albedo,
                d.mie_single_scattering_albedo,
            )
            .min(1.0),
            mie_g: g,
            ozone_column_du: nonneg(self.ozone_column_du, d.ozone_column_du),
            ozone_tent_m: t,
            ground_albedo: nonneg(self.ground_albedo, d.ground_albedo).min(1.0),
            observer_altitude_m: nonneg(self.observer_altitude_m, 0.0).min(h_max),
        }
    }

    /// Peak ozone number density, m⁻³: column / (integral of the tent = half its width).
    pub fn ozone_peak_density_per_m3(&self) -> f64 {
        let w = 0.5 * (self.ozone_tent_m[2] - self.ozone_tent_m[0]);
        if w > 0.0 { self.ozone_column_du * DOBSON_UNIT_PER_M2 / w } else { 0.0 }
    }

    /// Coefficients at `lambda_nm` (nm; spectra clamped to 360–830 nm).
    pub fn coefficients(&self, lambda_nm: f64) -> Coefficients {
        let l_um = (lambda_nm.clamp(300.0, 1000.0)) * 1e-3;
        let rayleigh_s = self.rayleigh_k / l_um.powi(4);
        let mie_t =
            self.mie_angstrom_beta / self.mie_scale_height_m * l_um.powf(-self.mie_angstrom_alpha);
        let mie_s = mie_t * self.mie_single_scattering_albedo;
        let ozone_a = self.ozone_peak_density_per_m3() * ozone_cross_section_m2(lambda_nm);
        Coefficients {
            rayleigh_s_per_m: rayleigh_s,
            mie_s_per_m: mie_s,
            mie_t_per_m: mie_t,
            ozone_a_per_m: ozone_a,
        }
    }

    /// Relative densities (Rayleigh, Mie, ozone), each in [0, 1], at altitude `h` (m; values
    /// below 0 are treated as 0).
    #[inline]
    pub fn densities(&self, h: f64) -> [f64; 3] {
        let h = h.max(0.0);
        let [a, p, b] = self.ozone_tent_m;
        let ozone = if h <= a || h >= b {
            0.0
        } else if h < p {
            (h - a) / (p - a)
        } else {
            (b - h) / (b - p)
        };
        [
            (-h / self.rayleigh_scale_height_m).exp(),
            (-h / self.mie_scale_height_m).exp(),
            ozone.clamp(0.0, 1.0),
        ]
    }

    /// Observer position (planet centre at the origin).
    pub fn observer(&self) -> DVec3 {
        DVec3::new(0.0, self.bottom_radius_m + self.observer_altitude_m, 0.0)
    }

    /// Distance along unit `d` from `p` (inside the top sphere) to where the ray leaves the
    /// atmosphere top.
    #[inline]
    pub fn distance_to_top(&self, p: DVec3, d: DVec3) -> f64 {
        let b = p.dot(d);
        let c = p.length_squared() - self.top_radius_m * self.top_radius_m;
        let disc = (b * b - c).max(0.0);
        (-b + disc.sqrt()).max(0.0)
    }

    /// Distance along unit `d` from `p` (at or above the ground) to the ground, or `None`
    /// if the ray misses the planet. A point on the ground going level or up never hits it.
    #[inline]
    pub fn distance_to_ground(&self, p: DVec3, d: DVec3) -> Option<f64> {
        let b = p.dot(d);
        if b >= 0.0 {
            return None;
        }
        let c = p.length_squared() - self.bottom_radius_m * self.bottom_radius_m;
        if c <= 0.0 {
            return Some(0.0);
        }
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        // Nearer root −b − √disc, written as c/(−b + √disc) (no cancellation).
        Some(c / (-b + disc.sqrt()))
    }

    /// Column densities (∫ρ_R, ∫ρ_M, ∫ρ_O dt, m) along `d` from `p` over `[0, t_end]`, by
    /// `steps` intervals: exact per interval for an exponential of the altitude when the
    /// altitude is linear in t (log-linear rule), trapezoidal for the ozone tent.
    pub fn column_densities(&self, p: DVec3, d: DVec3, t_end: f64, steps: usize) -> [f64; 3] {
        let n = steps.max(1);
        let dt = t_end / n as f64;
        if dt.is_nan() || dt <= 0.0 {
            return [0.0; 3];
        }
        let alt = |t: f64| (p + d * t).length() - self.bottom_radius_m;
        let mut h0 = alt(0.0);
        let mut out = [0.0f64; 3];
        for i in 0..n {
            let h1 = alt((i + 1) as f64 * dt);
            for (k, hs) in
                [self.rayleigh_scale_height_m, self.mie_scale_height_m].into_iter().enumerate()
            {
                let (a, b) = (-h0.max(0.0) / hs, -h1.max(0.0) / hs);
                let diff = b - a;
                out[k] += if diff.abs() < 1e-6 {
                    dt * (0.5 * (a + b)).exp()
                } else {
                    dt * (b.exp() - a.exp()) / diff
                };
            }
            out[2] += 0.5 * dt * (self.densities(h0)[2] + self.densities(h1)[2]);
            h0 = h1;
        }
        out
    }

    /// Transmittance at `lambda_nm` from `p` along unit `d` to the top of the atmosphere
    /// (0 if the ray hits the ground), by [`Self::column_densities`] with `steps` intervals.
    pub fn transmittance_to_top(&self, p: DVec3, d: DVec3, lambda_nm: f64, steps: usize) -> f64 {
        if self.distance_to_ground(p, d).is_some() {
            return 0.0;
        }
        let col = self.column_densities(p, d, self.distance_to_top(p, d), steps);
        (-self.coefficients(lambda_nm).optical_depth(col)).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ozone_peak_density_matches_bruneton() {
        // shared/data/README.md §5: 300 DU in a 15 km tent → 5.374e18 m⁻³ (4 digits quoted).
        let n = Atmosphere::earth().ozone_peak_density_per_m3();
        assert!((n / 5.374e18 - 1.0).abs() < 1e-4, "{n}");
    }

    #[test]
    fn coefficients_match_the_data_file_columns() {
        // Bruneton's derived columns at 550 nm (CSV): Rayleigh 1.355776e-5, Mie scattering
        // 3.996e-6, extinction 4.44e-6, ozone at peak 1.8809e-6 (7 digits printed).
        let c = Atmosphere::earth().coefficients(550.0);
        for (got, want) in [
            (c.rayleigh_s_per_m, 1.355776e-5),
            (c.mie_s_per_m, 3.996e-6),
            (c.mie_t_per_m, 4.44e-6),
            (c.ozone_a_per_m, 1.8809e-6),
        ] {
            assert!((got / want - 1.0).abs() < 1e-4, "{got} vs {want}");
        }
    }

    #[test]
    fn vertical_column_is_the_closed_form() {
        // Straight up from the ground to the top: ∫exp(−h/H) dh = H(1 − e^{−Z/H}); the
        // ozone tent integrates to half its width (15 km). The log-linear rule is exact for
        // the exponentials; the tent's kinks fall on interval ends for 600 intervals
        // (100 m steps), so the trapezoid is exact too: 1e-9 relative (f64 round-off).
        let a = Atmosphere::earth();
        let z = a.top_radius_m - a.bottom_radius_m;
        let col = a.column_densities(a.observer(), DVec3::Y, z, 600);
        let hr = a.rayleigh_scale_height_m * (1.0 - (-z / a.rayleigh_scale_height_m).exp());
        let hm = a.mie_scale_height_m * (1.0 - (-z / a.mie_scale_height_m).exp());
        assert!((col[0] / hr - 1.0).abs() < 1e-9, "rayleigh {} vs {hr}", col[0]);
        assert!((col[1] / hm - 1.0).abs() < 1e-9, "mie {} vs {hm}", col[1]);
        assert!((col[2] / 15_000.0 - 1.0).abs() < 1e-9, "ozone {}", col[2]);
    }

    #[test]
    fn ground_and_top_intersections() {
        let a = Atmosphere::earth();
        let o = a.observer();
        assert_eq!(a.distance_to_ground(o, DVec3::Y), None, "up misses the ground");
        assert_eq!(a.distance_to_ground(o, DVec3::X), None, "level from the ground misses it");
        assert_eq!(a.distance_to_ground(o, -DVec3::Y), Some(0.0), "down from the ground");
        let p = o + DVec3::Y * 1000.0;
        let t = a.distance_to_ground(p, -DVec3::Y).unwrap();
        assert!((t - 1000.0).abs() < 1e-6, "{t}");
        let top = a.distance_to_top(o, DVec3::Y);
        assert!((top - 60_000.0).abs() < 1e-6, "{top}");
        // Horizontal chord from the ground: √(Rt² − Rb²).
        let h = a.distance_to_top(o, DVec3::X);
        let want = (a.top_radius_m.powi(2) - a.bottom_radius_m.powi(2)).sqrt();
        assert!((h / want - 1.0).abs() < 1e-9, "{h} vs {want}");
    }
}
