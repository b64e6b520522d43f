//! Medium parameters as a syntax gave them: defaults and validation.

use super::bounds::BoundsSection;
use super::kinds::{KeyNames, MediumKind, PhaseKind, SpectrumValue};
use super::length::LengthValue;
use super::{
    DEFAULT_ALBEDO, DEFAULT_ANGSTROM, DEFAULT_BASE_HEIGHT_M, DEFAULT_DROPLET_UM, DEFAULT_HG_G,
    DEFAULT_NOISE_RESOLUTION, DEFAULT_NOISE_SEED, MAX_ANGSTROM, MAX_DROPLET_UM,
    MAX_NOISE_RESOLUTION,
};
use crate::scene::params::ParamError;
use crate::scene::types::*;
use serde::Deserialize;
use std::path::PathBuf;

/// Medium parameters as a syntax gave them (`None` = not given), before defaults and
/// validation. A scene file's `[[medium]]` deserialises straight into it (its keys are the
/// field names, but `base_height` / `scale_height`); glTF node extras and `--fog` fill it
/// by their own key names ([`KeyNames`]), and [`MediumParams::build`] checks all three
/// alike. A medium needs coefficients: exactly one of `sigma_s`/`sigma_a`, a visibility, or
/// `rayleigh`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MediumParams {
    /// Name for `brume info` and errors (default: `medium[i]`, the glTF node's name, `fog`).
    pub name: Option<String>,
    /// `homogeneous` | `height` | `grid` | `noise` (`None` → height if a scale height is
    /// given, else homogeneous).
    pub kind: Option<MediumKind>,
    /// Scattering coefficient σ_s, m⁻¹, ≥ 0: a number, `[r, g, b]` (linear Rec.709,
    /// upsampled) or `[[nm, value], ...]`. Default 0 when only `sigma_a` is given.
    #[serde(default, deserialize_with = "spectrum")]
    pub sigma_s: Option<SpectrumDesc>,
    /// Absorption coefficient σ_a, m⁻¹, ≥ 0, same forms. Default 0 when only `sigma_s` is
    /// given.
    #[serde(default, deserialize_with = "spectrum")]
    pub sigma_a: Option<SpectrumDesc>,
    /// Meteorological visibility, > 0, with a unit: a number of metres or a string
    /// (`"300m"`, `"2km"`); σ_t(550 nm) = 3.912 / V (Koschmieder). Not with `visibility_m`.
    pub visibility: Option<LengthValue>,
    /// Meteorological visibility, m, > 0 (the spelling of a syntax whose visibility is a
    /// plain number of metres; not with `visibility`).
    pub visibility_m: Option<f32>,
    /// Ångström exponent α, dimensionless, in [0, 4] (with a visibility only; default 0 =
    /// grey fog; ≈ 1.3 haze).
    pub angstrom: Option<f32>,
    /// Single-scattering albedo, dimensionless, in [0, 1] (with a visibility only; default
    /// 1 = water fog).
    pub albedo: Option<f32>,
    /// Clear air: multiple of sea-level Rayleigh scattering, dimensionless, > 0 (phase
    /// defaults to Rayleigh).
    pub rayleigh: Option<f32>,
    /// `isotropic` | `rayleigh` | `hg` | `mie` (default: hg with `g`, mie with a droplet
    /// diameter, rayleigh for `rayleigh` air, else hg with g = 0.8).
    pub phase: Option<PhaseKind>,
    /// Henyey–Greenstein asymmetry, dimensionless, in (−1, 1) (default 0.8).
    pub g: Option<f32>,
    /// Approximate-Mie droplet diameter, µm, in (0, 50] (default 10).
    pub droplet_um: Option<f32>,
    /// Height fog: world y where the density is 1, m (default 0).
    #[serde(rename = "base_height")]
    pub base_height_m: Option<f32>,
    /// Height fog: scale height H, m, > 0 (required for `kind = "height"`).
    #[serde(rename = "scale_height")]
    pub scale_height_m: Option<f32>,
    /// Grid: density grid file (required for `kind = "grid"`). [`MediumParams::build`]
    /// takes it as it is: the caller resolves it against the referring file's folder.
    pub file: Option<PathBuf>,
    /// Noise: voxels per side, 1..=512 (default 64).
    pub resolution: Option<u32>,
    /// Noise: seed (default 0).
    pub seed: Option<u32>,
    /// Scene file only, `[medium.bounds]` (absent = infinite; grid and noise media need a
    /// box). glTF media are bounded by their mesh and `--fog` by `min`/`max`, which their
    /// readers turn into the `bounded` argument of [`MediumParams::build`].
    pub bounds: Option<BoundsSection>,
}

/// A coefficient in any of [`SpectrumValue`]'s forms.
fn spectrum<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<SpectrumDesc>, D::Error> {
    Ok(Option::<SpectrumValue>::deserialize(d)?.map(Into::into))
}

/// What [`MediumParams::build`] produces (everything of a [`MediumDesc`] but name and bounds).
#[derive(Clone, Debug, PartialEq)]
pub struct MediumParts {
    /// Coefficients.
    pub coefficients: CoefficientsDesc,
    /// Density.
    pub density: DensityDesc,
    /// Phase function.
    pub phase: PhaseDesc,
}

impl MediumParts {
    /// Assembles the full description.
    pub fn into_desc(self, name: String, bounds: BoundsDesc) -> MediumDesc {
        MediumDesc {
            name,
            coefficients: self.coefficients,
            density: self.density,
            bounds,
            phase: self.phase,
        }
    }
}

fn finite_in(
    key: &str,
    v: Option<f32>,
    ok: impl Fn(f32) -> bool,
    range: &str,
) -> Result<(), ParamError> {
    match v {
        Some(x) if !(x.is_finite() && ok(x)) => {
            Err(ParamError::new(key, format!("{x} must be finite and {range}")))
        }
        _ => Ok(()),
    }
}

/// Checks a coefficient spectrum: finite, ≥ 0; tables non-empty with strictly increasing
/// positive wavelengths.
pub fn check_spectrum(key: &str, s: &SpectrumDesc) -> Result<(), ParamError> {
    let bad = |m: String| Err(ParamError::new(key, m));
    match s {
        SpectrumDesc::Constant(c) => {
            if !(c.is_finite() && *c >= 0.0) {
                return bad(format!("{c} m⁻¹ must be finite and ≥ 0"));
            }
        }
        SpectrumDesc::Rgb(c) => {
            if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return bad(format!("{c:?} m⁻¹: each component must be finite and ≥ 0"));
            }
        }
        SpectrumDesc::Table(t) => {
            if t.is_empty() {
                return bad("a [[nm, value], ...] table needs at least one entry".into());
            }
            for (i, [nm, v]) in t.iter().enumerate() {
                if !(nm.is_finite() && *nm > 0.0) {
                    return bad(format!("entry {i}: wavelength {nm} nm must be finite and > 0"));
                }
                if !(v.is_finite() && *v >= 0.0) {
                    return bad(format!("entry {i}: value {v} m⁻¹ must be finite and ≥ 0"));
                }
            }
            if let Some((i, [a, b])) = t.windows(2).enumerate().find_map(|(i, w)| match w {
                [a, b] if b[0] <= a[0] => Some((i, [a[0], b[0]])),
                _ => None,
            }) {
                return bad(format!(
                    "wavelengths must increase strictly ({a} nm then {b} nm at entry {})",
                    i + 1
                ));
            }
        }
    }
    Ok(())
}

impl MediumParams {
    /// Applies defaults and validates. `bounded`: the medium has finite bounds (a box or a
    /// mesh); grid and noise media need them.
    pub fn build(&self, k: &KeyNames, bounded: bool) -> Result<MediumParts, ParamError> {
        let kind = self.kind.unwrap_or(if self.scale_height_m.is_some() {
            MediumKind::Height
        } else {
            MediumKind::Homogeneous
        });
        let only_for = |key: &str, given: bool, what: &str| -> Result<(), ParamError> {
            if given { Err(ParamError::new(key, format!("is only used {what}"))) } else { Ok(()) }
        };

        // A visibility, with its unit or in metres, and the key it was given by.
        let (vk, visibility_m) = match (&self.visibility, self.visibility_m) {
            (Some(_), Some(_)) => {
                return Err(ParamError::new(
                    k.visibility_m,
                    format!("conflicts with `{}`: give one of them", k.visibility),
                ));
            }
            (Some(v), None) => {
                (k.visibility, Some(v.metres().map_err(|m| ParamError::new(k.visibility, m))?))
            }
            (None, Some(v)) => (k.visibility_m, Some(v)),
            (None, None) => (k.visibility, None),
        };

        // Coefficients: exactly one group.
        let explicit = self.sigma_s.is_some() || self.sigma_a.is_some();
        let groups: Vec<&str> = [
            (explicit, if self.sigma_s.is_some() { k.sigma_s } else { k.sigma_a }),
            (visibility_m.is_some(), vk),
            (self.rayleigh.is_some(), k.rayleigh),
        ]
        .into_iter()
        .filter_map(|(given, key)| given.then_some(key))
        .collect();
        if let [first, second, ..] = groups.as_slice() {
            return Err(ParamError::new(
                second,
                format!(
                    "conflicts with `{first}`: give exactly one of {}/{}, {} or {}",
                    k.sigma_s, k.sigma_a, vk, k.rayleigh
                ),
            ));
        }
        if visibility_m.is_none() {
            only_for(k.angstrom, self.angstrom.is_some(), &format!("with `{}`", vk))?;
            only_for(k.albedo, self.albedo.is_some(), &format!("with `{}`", vk))?;
        }
        let coefficients = if explicit {
            let zero = SpectrumDesc::Constant(0.0);
            let sigma_s = self.sigma_s.clone().unwrap_or(zero.clone());
            let sigma_a = self.sigma_a.clone().unwrap_or(zero);
            check_spectrum(k.sigma_s, &sigma_s)?;
            check_spectrum(k.sigma_a, &sigma_a)?;
            CoefficientsDesc::Explicit { sigma_s, sigma_a }
        } else if let Some(v) = visibility_m {
            finite_in(vk, Some(v), |x| x > 0.0, "> 0 m")?;
            finite_in(
                k.angstrom,
                self.angstrom,
                |x| (0.0..=MAX_ANGSTROM).contains(&x),
                &format!("in [0, {MAX_ANGSTROM}]"),
            )?;
            finite_in(k.albedo, self.albedo, |x| (0.0..=1.0).contains(&x), "in [0, 1]")?;
            CoefficientsDesc::Visibility {
                visibility_m: v,
                angstrom_exponent: self.angstrom.unwrap_or(DEFAULT_ANGSTROM),
                albedo: self.albedo.unwrap_or(DEFAULT_ALBEDO),
            }
        } else if let Some(s) = self.rayleigh {
            finite_in(k.rayleigh, Some(s), |x| x > 0.0, "> 0 (1 = sea-level air)")?;
            CoefficientsDesc::RayleighAir { scale: s }
        } else {
            return Err(ParamError::new(
                k.sigma_s,
                format!(
                    "a medium needs coefficients: `{}` (and/or `{}`), `{}` or `{}`",
                    k.sigma_s, k.sigma_a, vk, k.rayleigh
                ),
            ));
        };

        // Density.
        let for_kind = |key: &str, given: bool, need: MediumKind| -> Result<(), ParamError> {
            if given && kind != need {
                Err(ParamError::new(
                    key,
                    format!(
                        "is only used by {} media (this one is {}; set `{}`)",
                        need.name(),
                        kind.name(),
                        k.kind
                    ),
                ))
            } else {
                Ok(())
            }
        };
        for_kind(k.base_height, self.base_height_m.is_some(), MediumKind::Height)?;
        for_kind(k.scale_height, self.scale_height_m.is_some(), MediumKind::Height)?;
        for_kind(k.file, self.file.is_some(), MediumKind::Grid)?;
        for_kind(k.resolution, self.resolution.is_some(), MediumKind::Noise)?;
        for_kind(k.seed, self.seed.is_some(), MediumKind::Noise)?;
        let density = match kind {
            MediumKind::Homogeneous => DensityDesc::Constant,
            MediumKind::Height => {
                let h = self.scale_height_m.ok_or_else(|| {
                    ParamError::new(k.scale_height, "required for height media (m, > 0)")
                })?;
                finite_in(k.scale_height, Some(h), |x| x > 0.0, "> 0 m")?;
                finite_in(k.base_height, self.base_height_m, |_| true, "in m")?;
                DensityDesc::Height {
                    base_height_m: self.base_height_m.unwrap_or(DEFAULT_BASE_HEIGHT_M),
                    scale_height_m: h,
                }
            }
            MediumKind::Grid => {
                let f = self
                    .file
                    .clone()
                    .ok_or_else(|| ParamError::new(k.file, "required for grid media"))?;
                if f.as_os_str().is_empty() {
                    return Err(ParamError::new(k.file, "must not be empty"));
                }
                DensityDesc::GridFile(f)
            }
            MediumKind::Noise => {
                let resolution = self.resolution.unwrap_or(DEFAULT_NOISE_RESOLUTION);
                if !(1..=MAX_NOISE_RESOLUTION).contains(&resolution) {
                    return Err(ParamError::new(
                        k.resolution,
                        format!("{resolution} not in 1..={MAX_NOISE_RESOLUTION}"),
                    ));
                }
                DensityDesc::Noise { resolution, seed: self.seed.unwrap_or(DEFAULT_NOISE_SEED) }
            }
        };
        if matches!(kind, MediumKind::Grid | MediumKind::Noise) && !bounded {
            return Err(ParamError::new(
                k.bounds,
                format!("a {} medium needs finite (box) bounds", kind.name()),
            ));
        }

        // Phase.
        finite_in(k.g, self.g, |x| x > -1.0 && x < 1.0, "in (−1, 1)")?;
        finite_in(
            k.droplet,
            self.droplet_um,
            |x| x > 0.0 && x <= MAX_DROPLET_UM,
            &format!("in (0, {MAX_DROPLET_UM}] µm (range of the approximate-Mie fit)"),
        )?;
        let phase_for = |p: PhaseKind| format!("with `{} = {}`", k.phase, p.name());
        let phase = match self.phase {
            Some(p @ (PhaseKind::Isotropic | PhaseKind::Rayleigh)) => {
                only_for(k.g, self.g.is_some(), &phase_for(PhaseKind::Hg))?;
                only_for(k.droplet, self.droplet_um.is_some(), &phase_for(PhaseKind::Mie))?;
                if p == PhaseKind::Isotropic { PhaseDesc::Isotropic } else { PhaseDesc::Rayleigh }
            }
            Some(PhaseKind::Hg) => {
                only_for(k.droplet, self.droplet_um.is_some(), &phase_for(PhaseKind::Mie))?;
                PhaseDesc::HenyeyGreenstein { g: self.g.unwrap_or(DEFAULT_HG_G) }
            }
            Some(PhaseKind::Mie) => {
                only_for(k.g, self.g.is_some(), &phase_for(PhaseKind::Hg))?;
                PhaseDesc::Mie {
                    droplet_diameter_um: self.droplet_um.unwrap_or(DEFAULT_DROPLET_UM),
                }
            }
            None => match (self.g, self.droplet_um) {
                (Some(_), Some(_)) => {
                    return Err(ParamError::new(
                        k.droplet,
                        format!(
                            "conflicts with `{}`: an HG asymmetry or a Mie droplet size, not both",
                            k.g
                        ),
                    ));
                }
                (Some(g), None) => PhaseDesc::HenyeyGreenstein { g },
                (None, Some(d)) => PhaseDesc::Mie { droplet_diameter_um: d },
                (None, None) if matches!(coefficients, CoefficientsDesc::RayleighAir { .. }) => {
                    PhaseDesc::Rayleigh
                }
                (None, None) => PhaseDesc::HenyeyGreenstein { g: DEFAULT_HG_G },
            },
        };
        Ok(MediumParts { coefficients, density, phase })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::medium::TOML_KEYS;

    fn sigma(s: f32, a: f32) -> MediumParams {
        MediumParams {
            sigma_s: Some(SpectrumDesc::Constant(s)),
            sigma_a: Some(SpectrumDesc::Constant(a)),
            ..Default::default()
        }
    }

    fn err_key(p: &MediumParams, bounded: bool) -> String {
        match p.build(&TOML_KEYS, bounded) {
            Ok(parts) => format!("built {parts:?}"),
            Err(e) => e.key,
        }
    }

    #[test]
    fn defaults_fog_is_forward_hg() {
        let parts = sigma(0.02, 0.0).build(&TOML_KEYS, false);
        assert_eq!(
            parts.map(|p| (p.density, p.phase)),
            Ok((DensityDesc::Constant, PhaseDesc::HenyeyGreenstein { g: DEFAULT_HG_G })),
            "homogeneous HG 0.8 by default"
        );
        let p = MediumParams { rayleigh: Some(1.0), ..Default::default() };
        assert_eq!(
            p.build(&TOML_KEYS, false).map(|p| p.phase),
            Ok(PhaseDesc::Rayleigh),
            "Rayleigh air gets the Rayleigh phase"
        );
        let p = MediumParams { visibility_m: Some(300.0), ..Default::default() };
        assert_eq!(
            p.build(&TOML_KEYS, false).map(|p| p.coefficients),
            Ok(CoefficientsDesc::Visibility {
                visibility_m: 300.0,
                angstrom_exponent: DEFAULT_ANGSTROM,
                albedo: DEFAULT_ALBEDO
            }),
            "visibility defaults"
        );
        let p = MediumParams { sigma_s: Some(SpectrumDesc::Constant(0.1)), ..Default::default() };
        assert!(
            matches!(
                p.build(&TOML_KEYS, false).map(|p| p.coefficients),
                Ok(CoefficientsDesc::Explicit { sigma_a: SpectrumDesc::Constant(0.0), .. })
            ),
            "sigma_a defaults to 0"
        );
        let p = MediumParams { scale_height_m: Some(50.0), ..sigma(0.01, 0.0) };
        assert_eq!(
            p.build(&TOML_KEYS, false).map(|p| p.density),
            Ok(DensityDesc::Height { base_height_m: 0.0, scale_height_m: 50.0 }),
            "scale height implies height fog"
        );
    }

    #[test]
    fn validation_names_keys() {
        let neg = sigma(-1.0, 0.0);
        assert_eq!(err_key(&neg, false), "sigma_s", "negative sigma_s");
        let g = MediumParams { g: Some(1.5), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&g, false), "g", "g out of range");
        let g = MediumParams { g: Some(-1.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&g, false), "g", "g = −1 excluded");
        let both = MediumParams { visibility_m: Some(100.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&both, false), "visibility_m", "conflicting coefficient groups");
        let text = |t: &str| Some(LengthValue::Text(t.into()));
        let both = MediumParams { visibility: text("300m"), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&both, false), "visibility", "the key that was typed");
        let twice = MediumParams {
            visibility: text("300m"),
            visibility_m: Some(300.0),
            ..Default::default()
        };
        assert_eq!(err_key(&twice, false), "visibility_m", "visibility given twice");
        let unit = MediumParams { visibility: text("3 furlongs"), ..Default::default() };
        assert_eq!(err_key(&unit, false), "visibility", "unknown unit");
        let km = MediumParams { visibility: text("2km"), ..Default::default() };
        assert!(
            matches!(
                km.build(&TOML_KEYS, false).map(|p| p.coefficients),
                Ok(CoefficientsDesc::Visibility { visibility_m, .. }) if visibility_m == 2000.0
            ),
            "2km is 2000 m"
        );
        let none = MediumParams::default();
        assert_eq!(err_key(&none, false), "sigma_s", "no coefficients");
        let vis = MediumParams { visibility_m: Some(0.0), ..Default::default() };
        assert_eq!(err_key(&vis, false), "visibility_m", "zero visibility");
        let alb = MediumParams { albedo: Some(0.5), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&alb, false), "albedo", "albedo without visibility");
        let h = MediumParams {
            kind: Some(MediumKind::Height),
            scale_height_m: Some(0.0),
            ..sigma(0.1, 0.0)
        };
        assert_eq!(err_key(&h, false), "scale_height", "scale height 0");
        let h = MediumParams { kind: Some(MediumKind::Height), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&h, false), "scale_height", "height fog without scale height");
        let grid = MediumParams {
            kind: Some(MediumKind::Grid),
            file: Some("a.brumegrid".into()),
            ..sigma(0.1, 0.0)
        };
        assert_eq!(err_key(&grid, false), "bounds", "grid without bounds");
        assert!(grid.build(&TOML_KEYS, true).is_ok(), "grid with bounds");
        let noise = MediumParams { kind: Some(MediumKind::Noise), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&noise, false), "bounds", "noise without bounds");
        let seed = MediumParams { seed: Some(3), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&seed, false), "seed", "seed on a homogeneous medium");
        let mix = MediumParams { g: Some(0.5), droplet_um: Some(10.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&mix, false), "droplet_um", "g and droplet together");
        let iso =
            MediumParams { phase: Some(PhaseKind::Isotropic), g: Some(0.5), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&iso, false), "g", "g with isotropic phase");
        let d = MediumParams { droplet_um: Some(80.0), ..sigma(0.1, 0.0) };
        assert_eq!(err_key(&d, false), "droplet_um", "droplet beyond the fit");
        let nan = MediumParams {
            sigma_a: Some(SpectrumDesc::Rgb([0.1, f32::NAN, 0.0])),
            ..sigma(0.1, 0.0)
        };
        assert_eq!(err_key(&nan, false), "sigma_a", "NaN component");
        let table = MediumParams {
            sigma_s: Some(SpectrumDesc::Table(vec![[500.0, 0.1], [400.0, 0.1]])),
            ..Default::default()
        };
        assert_eq!(err_key(&table, false), "sigma_s", "decreasing wavelengths");
    }
}
