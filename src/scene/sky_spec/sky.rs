//! Sky parameters as a syntax gave them, and their validation into a sky description.

use super::kinds::{SkyKeyNames, SkyModelKind, model_names};
use crate::scene::params::ParamError;
use crate::scene::types::*;

/// Sky parameters as a syntax gave them (`None` = not given), before validation. A scene
/// file's `[sky]` deserialises straight into it (its keys are the field names); glTF scene
/// extras and the command-line flags fill it by their own key names
/// ([`SkyKeyNames`]), and [`SkyParams::build`] checks all three alike.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkyParams {
    /// The model's name as typed (required by [`SkyParams::build`], which parses it):
    /// `preetham` | `perez` | `hosek-wilkie` (also `hosek`, `hosek_wilkie`;
    /// case-insensitive) | `uniform` | `envmap` | `none` | `physical`.
    pub model: Option<String>,
    /// Turbidity (Preetham, fitted for [1.7, 10]; Hošek–Wilkie, [1, 10]; physical),
    /// dimensionless, finite and > 0; values outside the fitted range are accepted (the
    /// renderer clamps and warns). Default [`DEFAULT_TURBIDITY`](super::DEFAULT_TURBIDITY).
    pub turbidity: Option<f32>,
    /// Ground albedo (Hošek–Wilkie, physical), dimensionless, [0, 1] (default
    /// [`DEFAULT_GROUND_ALBEDO`](super::DEFAULT_GROUND_ALBEDO)).
    pub ground_albedo: Option<f32>,
    /// Perez sky clearness ε, dimensionless, ≥ 1 (with `brightness`).
    pub clearness: Option<f32>,
    /// Perez sky brightness Δ, dimensionless, ≥ 0 (with `clearness`).
    pub brightness: Option<f32>,
    /// Perez direct normal irradiance, W/m², ≥ 0 (with `diffuse_horizontal`). The key the
    /// user types has no unit suffix (documented syntax).
    #[serde(rename = "direct_normal")]
    pub direct_normal_w_m2: Option<f32>,
    /// Perez diffuse horizontal irradiance, W/m², ≥ 0 (with `direct_normal`).
    #[serde(rename = "diffuse_horizontal")]
    pub diffuse_horizontal_w_m2: Option<f32>,
    /// Uniform sky colour (required there): linear RGB radiance in film units, each
    /// finite and ≥ 0.
    pub color: Option<[f32; 3]>,
    /// Environment map file (required for `envmap`), `.exr` or `.hdr`, as written (a scene
    /// file's is relative to the scene file).
    pub path: Option<String>,
    /// Environment map radiance multiplier, dimensionless, finite and ≥ 0 (default 1).
    pub scale: Option<f32>,
    /// Environment map rotation about +Y, degrees, finite (map azimuth φ appears at
    /// φ + rotation; default 0).
    pub rotation_deg: Option<f32>,
}

fn finite_at_least(key: &str, what: &str, v: f32, min: f32) -> Result<f32, ParamError> {
    if v.is_finite() && v >= min {
        Ok(v)
    } else {
        Err(ParamError::new(key, format!("{what} {v} must be finite and ≥ {min}")))
    }
}

impl SkyParams {
    /// Validates (see the [module docs](super)) and builds the sky. `turbidity` and
    /// `ground_albedo` stay `None` when not given (model defaults apply downstream).
    pub fn build(&self, k: &SkyKeyNames) -> Result<SkyDesc, ParamError> {
        let name = self.model.as_deref().ok_or_else(|| {
            ParamError::new(k.model, format!("a sky needs a model ({})", model_names()))
        })?;
        let model = SkyModelKind::from_name(name).ok_or_else(|| {
            ParamError::new(
                k.model,
                format!("unknown sky model \"{name}\" (expected {})", model_names()),
            )
        })?;
        let unused = |key: &str, given: bool| -> Result<(), ParamError> {
            if given {
                Err(ParamError::new(key, format!("is not used by the {} sky", model.name())))
            } else {
                Ok(())
            }
        };
        let turbid = matches!(
            model,
            SkyModelKind::Preetham | SkyModelKind::HosekWilkie | SkyModelKind::Physical
        );
        if turbid {
            if let Some(t) = self.turbidity
                && !(t.is_finite() && t > 0.0)
            {
                return Err(ParamError::new(
                    k.turbidity,
                    format!("turbidity {t} must be finite and > 0"),
                ));
            }
        } else {
            unused(k.turbidity, self.turbidity.is_some())?;
        }
        if matches!(model, SkyModelKind::HosekWilkie | SkyModelKind::Physical) {
            if let Some(a) = self.ground_albedo
                && !(0.0..=1.0).contains(&a)
            {
                return Err(ParamError::new(
                    k.ground_albedo,
                    format!("ground albedo {a} not in [0, 1]"),
                ));
            }
        } else {
            unused(k.ground_albedo, self.ground_albedo.is_some())?;
        }
        let pair1 = self.clearness.is_some() || self.brightness.is_some();
        let pair2 = self.direct_normal_w_m2.is_some() || self.diffuse_horizontal_w_m2.is_some();
        if model != SkyModelKind::Perez {
            unused(k.clearness, self.clearness.is_some())?;
            unused(k.brightness, self.brightness.is_some())?;
            unused(k.direct_normal, self.direct_normal_w_m2.is_some())?;
            unused(k.diffuse_horizontal, self.diffuse_horizontal_w_m2.is_some())?;
        }
        if model != SkyModelKind::Uniform {
            unused(k.color, self.color.is_some())?;
        }
        if model != SkyModelKind::EnvMap {
            unused(k.path, self.path.is_some())?;
            unused(k.scale, self.scale.is_some())?;
            unused(k.rotation, self.rotation_deg.is_some())?;
        }
        let model = match model {
            SkyModelKind::EnvMap => {
                let path = self.path.clone().filter(|p| !p.trim().is_empty()).ok_or_else(|| {
                    ParamError::new(k.path, "an envmap sky needs the map file (.exr or .hdr)")
                })?;
                let scale = self.scale.unwrap_or(1.0);
                if !(scale.is_finite() && scale >= 0.0) {
                    return Err(ParamError::new(
                        k.scale,
                        format!("scale {scale} must be finite and ≥ 0"),
                    ));
                }
                let rotation_deg = self.rotation_deg.unwrap_or(0.0);
                if !rotation_deg.is_finite() {
                    return Err(ParamError::new(
                        k.rotation,
                        format!("rotation {rotation_deg} must be finite (degrees)"),
                    ));
                }
                SkyModelDesc::EnvMap { path: path.into(), scale, rotation_deg }
            }
            SkyModelKind::Preetham => SkyModelDesc::Preetham,
            SkyModelKind::HosekWilkie => SkyModelDesc::HosekWilkie,
            SkyModelKind::None => SkyModelDesc::None,
            SkyModelKind::Physical => SkyModelDesc::Physical,
            SkyModelKind::Uniform => {
                let c = self.color.ok_or_else(|| {
                    ParamError::new(
                        k.color,
                        "a uniform sky needs a colour (linear RGB, e.g. [0.5, 0.6, 0.8])",
                    )
                })?;
                if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
                    return Err(ParamError::new(
                        k.color,
                        format!("colour {c:?}: each component must be finite and ≥ 0"),
                    ));
                }
                SkyModelDesc::Uniform(c)
            }
            SkyModelKind::Perez => match (pair1, pair2) {
                (true, true) => {
                    let key = if self.direct_normal_w_m2.is_some() {
                        k.direct_normal
                    } else {
                        k.diffuse_horizontal
                    };
                    return Err(ParamError::new(
                        key,
                        "give either clearness + brightness or direct_normal + \
                         diffuse_horizontal, not both",
                    ));
                }
                (false, false) => {
                    return Err(ParamError::new(
                        k.clearness,
                        "a perez sky needs clearness + brightness (ε ≥ 1, Δ ≥ 0) or \
                         direct_normal + diffuse_horizontal (W/m²)",
                    ));
                }
                (true, false) => {
                    let e = self.clearness.ok_or_else(|| {
                        ParamError::new(k.clearness, "clearness ε is required with brightness")
                    })?;
                    let d = self.brightness.ok_or_else(|| {
                        ParamError::new(k.brightness, "brightness Δ is required with clearness")
                    })?;
                    SkyModelDesc::PerezClearness {
                        epsilon: finite_at_least(k.clearness, "clearness ε", e, 1.0)?,
                        delta: finite_at_least(k.brightness, "brightness Δ", d, 0.0)?,
                    }
                }
                (false, true) => {
                    let n = self.direct_normal_w_m2.ok_or_else(|| {
                        ParamError::new(
                            k.direct_normal,
                            "direct_normal is required with diffuse_horizontal",
                        )
                    })?;
                    let h = self.diffuse_horizontal_w_m2.ok_or_else(|| {
                        ParamError::new(
                            k.diffuse_horizontal,
                            "diffuse_horizontal is required with direct_normal",
                        )
                    })?;
                    SkyModelDesc::PerezIrradiance {
                        direct_normal_w_m2: finite_at_least(
                            k.direct_normal,
                            "direct normal irradiance (W/m²)",
                            n,
                            0.0,
                        )?,
                        diffuse_horizontal_w_m2: finite_at_least(
                            k.diffuse_horizontal,
                            "diffuse horizontal irradiance (W/m²)",
                            h,
                            0.0,
                        )?,
                    }
                }
            },
        };
        Ok(SkyDesc { model, turbidity: self.turbidity, ground_albedo: self.ground_albedo })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::sky_spec::SKY_TOML_KEYS;

    #[test]
    fn envmap_rules() {
        let k = &SKY_TOML_KEYS;
        let env = SkyParams {
            model: Some("envmap".into()),
            path: Some("sky.exr".into()),
            ..Default::default()
        };
        assert_eq!(
            env.build(k).map(|d| d.model),
            Ok(SkyModelDesc::EnvMap { path: "sky.exr".into(), scale: 1.0, rotation_deg: 0.0 }),
            "defaults"
        );
        let err = |p: SkyParams| p.build(k).err().map(|e| e.key);
        assert_eq!(err(SkyParams { path: None, ..env.clone() }), Some("path".into()), "path");
        assert_eq!(err(SkyParams { scale: Some(-1.0), ..env.clone() }), Some("scale".into()));
        assert_eq!(
            err(SkyParams { rotation_deg: Some(f32::NAN), ..env.clone() }),
            Some("rotation_deg".into())
        );
        assert_eq!(
            err(SkyParams { turbidity: Some(3.0), ..env.clone() }),
            Some("turbidity".into())
        );
        let pr = SkyParams { model: Some("preetham".into()), ..Default::default() };
        assert_eq!(err(SkyParams { path: Some("x.exr".into()), ..pr }), Some("path".into()));
    }

    #[test]
    fn sky_rules() {
        let k = &SKY_TOML_KEYS;
        let hw = SkyParams { model: Some("hosek-wilkie".into()), ..Default::default() };
        assert_eq!(
            hw.build(k),
            Ok(SkyDesc { model: SkyModelDesc::HosekWilkie, turbidity: None, ground_albedo: None }),
            "defaults stay None"
        );
        let err = |p: SkyParams| p.build(k).err().map(|e| e.key);
        assert_eq!(err(SkyParams::default()), Some("model".into()), "model required");
        assert_eq!(
            err(SkyParams { turbidity: Some(0.0), ..hw.clone() }),
            Some("turbidity".into()),
            "turbidity 0"
        );
        assert_eq!(
            err(SkyParams { turbidity: Some(f32::NAN), ..hw.clone() }),
            Some("turbidity".into()),
            "turbidity NaN"
        );
        assert!(
            SkyParams { turbidity: Some(12.0), ..hw.clone() }.build(k).is_ok(),
            "out of fitted range is accepted"
        );
        let pr = SkyParams { model: Some("preetham".into()), ..Default::default() };
        assert_eq!(
            err(SkyParams { ground_albedo: Some(0.3), ..pr.clone() }),
            Some("ground_albedo".into()),
            "albedo on preetham"
        );
        let pz = SkyParams { model: Some("perez".into()), ..Default::default() };
        assert_eq!(err(pz.clone()), Some("clearness".into()), "perez needs a pair");
        assert_eq!(
            err(SkyParams { clearness: Some(1.5), ..pz.clone() }),
            Some("brightness".into()),
            "half a pair"
        );
        assert_eq!(
            err(SkyParams { clearness: Some(0.5), brightness: Some(0.2), ..pz.clone() }),
            Some("clearness".into()),
            "ε < 1"
        );
        assert_eq!(
            err(SkyParams {
                clearness: Some(1.5),
                brightness: Some(0.2),
                direct_normal_w_m2: Some(1.0),
                ..pz.clone()
            }),
            Some("direct_normal".into()),
            "both pairs"
        );
        assert_eq!(
            err(SkyParams { turbidity: Some(3.0), ..pz.clone() }),
            Some("turbidity".into()),
            "turbidity on perez"
        );
        let un = SkyParams { model: Some("uniform".into()), ..Default::default() };
        assert_eq!(err(un.clone()), Some("color".into()), "uniform needs colour");
        assert_eq!(
            err(SkyParams { color: Some([0.1, -0.1, 0.0]), ..un }),
            Some("color".into()),
            "negative colour"
        );
        assert_eq!(
            err(SkyParams { color: Some([1.0; 3]), ..hw }),
            Some("color".into()),
            "colour on hosek"
        );
    }
}
