//! Approximate Mie scattering by water droplets (Jendersie & d'Eon 2023): the fit from a
//! droplet diameter to the HG + Draine blend [`PhaseFunction::DraineHg`].

use super::PhaseFunction;

/// Smallest droplet diameter (µm) of the Jendersie & d'Eon main fit (their eqs. 7–10).
pub const MIE_MIN_DIAMETER_UM: f32 = 5.0;

/// Largest droplet diameter (µm) of the Jendersie & d'Eon main fit (their eqs. 7–10).
pub const MIE_MAX_DIAMETER_UM: f32 = 50.0;

impl PhaseFunction {
    /// Approximate Mie phase function of water droplets of diameter `diameter_um` (µm),
    /// following Jendersie & d'Eon 2023, "An Approximate Mie Scattering Function for Fog and
    /// Cloud Rendering" (SIGGRAPH 2023 Talks), main fit eqs. 7–10:
    /// `g_HG = exp(−0.0990567/(d − 1.67154))`, `g_D = exp(−2.20679/(d + 3.91029) − 0.428934)`,
    /// `α = exp(3.62489 − 8.29288/(d + 5.52825))`, `w_D = exp(−0.599085/(d − 0.641583) − 0.665888)`.
    ///
    /// Valid range: 5 ≤ d ≤ 50 µm (fog ≈ 5–15 µm, cumulus ≈ 20 µm); the diameter is clamped
    /// into it (NaN → 5 µm). The paper's separate small-particle fits (d < 5 µm) are not
    /// implemented.
    pub fn mie_droplets(diameter_um: f32) -> Self {
        let d = if diameter_um > MIE_MIN_DIAMETER_UM {
            diameter_um.min(MIE_MAX_DIAMETER_UM)
        } else {
            MIE_MIN_DIAMETER_UM
        };
        Self::DraineHg {
            g_hg: (-0.099_056_7 / (d - 1.671_54)).exp(),
            g_d: (-2.206_79 / (d + 3.910_29) - 0.428_934).exp(),
            alpha: (3.624_89 - 8.292_88 / (d + 5.528_25)).exp(),
            w_d: (-0.599_085 / (d - 0.641_583) - 0.665_888).exp(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mie_fit_at_10um_matches_paper_formulas() {
        let PhaseFunction::DraineHg { g_hg, g_d, alpha, w_d } = PhaseFunction::mie_droplets(10.0)
        else {
            panic!("mie_droplets must build a DraineHg blend");
        };
        // Jendersie & d'Eon eqs. 7–10 evaluated in f64 at d = 10 µm (references.md has no
        // table of the paper's values to compare with); 1e-4 relative covers f32 rounding of
        // the fit and the 6-digit expectations.
        for (name, v, expected) in [
            ("g_hg", g_hg, 0.988_177f32),
            ("g_d", g_d, 0.555_671),
            ("alpha", alpha, 21.9955),
            ("w_d", w_d, 0.481_955),
        ] {
            let tol = 1e-4 * expected;
            assert!((v - expected).abs() <= tol, "{name} at 10 µm: {v} vs {expected}");
        }
        let m = PhaseFunction::mie_droplets(10.0).mean_cosine();
        assert!((0.85..=0.9).contains(&m), "10 µm fog mean cosine {m} not strongly forward");
        // Mean cosine grows with droplet size over the fit range.
        let mut last = 0.0;
        for d in [5.0, 10.0, 20.0, 50.0] {
            let m = PhaseFunction::mie_droplets(d).mean_cosine();
            assert!(m > last && m < 1.0, "d = {d} µm: mean cosine {m} after {last}");
            last = m;
        }
    }
}
