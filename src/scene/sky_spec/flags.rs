//! The sky and sun from the command-line flags and `--sky` model strings.

use super::kinds::{SKY_FLAG_KEYS, SUN_FLAG_KEYS, SkyKeyNames, SkyModelKind, model_names};
use super::sky::SkyParams;
use super::sun::SunParams;
use crate::scene::types::*;

/// Parses `--sky` model text into parameters: `NAME` or `NAME:ARGS`.
fn model_params(spec: &str) -> Result<SkyParams, String> {
    let (head, args) = match spec.split_once(':') {
        Some((h, a)) => (h.trim(), Some(a.trim())),
        None => (spec.trim(), None),
    };
    let bad = |m: String| format!("--sky `{spec}`: {m}");
    let model = SkyModelKind::from_name(head)
        .ok_or_else(|| bad(format!("unknown sky model \"{head}\" (expected {})", model_names())))?;
    let mut p = SkyParams { model: Some(head.to_string()), ..SkyParams::default() };
    let number = |s: &str| -> Result<f32, String> {
        match s.trim().parse::<f32>() {
            Ok(x) => Ok(x),
            Err(_) => Err(bad(format!("`{}` is not a number", s.trim()))),
        }
    };
    match (model, args) {
        (SkyModelKind::Uniform, None) | (SkyModelKind::Uniform, Some("")) => {
            return Err(bad("a uniform sky needs a colour: uniform:R,G,B (e.g. \
                 uniform:0.5,0.6,0.8) or uniform:V (grey)"
                .into()));
        }
        (SkyModelKind::Uniform, Some(a)) => {
            let parts: Vec<&str> = a.split(',').collect();
            p.color = Some(match parts.as_slice() {
                [v] => [number(v)?; 3],
                [r, g, b] => [number(r)?, number(g)?, number(b)?],
                _ => return Err(bad("expected uniform:R,G,B or uniform:V".into())),
            });
        }
        (SkyModelKind::Perez, None) | (SkyModelKind::Perez, Some("")) => {
            return Err(bad("a perez sky needs perez:CLEARNESS,BRIGHTNESS (e.g. perez:1.8,0.2) \
                 or perez:direct_normal=W,diffuse_horizontal=W"
                .into()));
        }
        (SkyModelKind::Perez, Some(a)) => {
            let parts: Vec<&str> = a.split(',').map(str::trim).collect();
            if parts.iter().all(|s| !s.contains('=')) {
                let [e, d] = parts.as_slice() else {
                    return Err(bad("expected perez:CLEARNESS,BRIGHTNESS".into()));
                };
                p.clearness = Some(number(e)?);
                p.brightness = Some(number(d)?);
            } else {
                for item in parts {
                    let Some((key, v)) = item.split_once('=') else {
                        return Err(bad(format!("`{item}`: expected key=value")));
                    };
                    let slot = match key.trim() {
                        "clearness" => &mut p.clearness,
                        "brightness" => &mut p.brightness,
                        "direct_normal" => &mut p.direct_normal_w_m2,
                        "diffuse_horizontal" => &mut p.diffuse_horizontal_w_m2,
                        other => {
                            return Err(bad(format!(
                                "unknown key `{other}` (clearness, brightness, direct_normal, \
                                 diffuse_horizontal)"
                            )));
                        }
                    };
                    if slot.is_some() {
                        return Err(bad(format!("`{}` given twice", key.trim())));
                    }
                    *slot = Some(number(v)?);
                }
            }
        }
        (SkyModelKind::EnvMap, a) => {
            p.path = a.filter(|a| !a.is_empty()).map(str::to_string);
            if p.path.is_none() {
                return Err(bad("an envmap sky needs a file: envmap:FILE or --envmap FILE".into()));
            }
        }
        (_, Some(a)) if !a.is_empty() => {
            return Err(bad(format!("the {} sky takes no parameters", model.name())));
        }
        _ => {}
    }
    Ok(p)
}

/// Parses a `--sky` value into a model: `preetham`, `hosek-wilkie` (`hosek`,
/// `hosek_wilkie`; case-insensitive), `none`, `uniform:R,G,B` (linear RGB film units, each
/// ≥ 0; `uniform:V` = grey), `perez:CLEARNESS,BRIGHTNESS` (ε ≥ 1, Δ ≥ 0) or
/// `perez:direct_normal=W,diffuse_horizontal=W` (W/m², ≥ 0; also `clearness=`,
/// `brightness=`). Errors are one line naming `--sky` and quoting the value.
pub fn parse_sky_model(name: &str) -> Result<SkyModelDesc, String> {
    let p = model_params(name)?;
    p.build(&SKY_FLAG_KEYS).map(|s| s.model).map_err(|e| format!("--sky `{name}`: {}", e.message))
}

/// The sky the command-line flags ask for: `--sky MODEL` (see [`parse_sky_model`]),
/// `--turbidity T` (Preetham, Hošek–Wilkie, physical; > 0) and `--albedo A` (the ground
/// albedo of Hošek–Wilkie and physical; [0, 1]). `Ok(None)` when no flag is given.
/// `--turbidity` / `--albedo` without `--sky` are an error here (a scene's own sky takes
/// them through [`override_sky_from_flags`]), as is a flag the model does not use. Errors
/// name the flag.
pub fn sky_from_flags(
    model: Option<&str>,
    turbidity: Option<f32>,
    albedo: Option<f32>,
) -> Result<Option<SkyDesc>, String> {
    sky_from_flags_keyed(&SKY_FLAG_KEYS, model, turbidity, albedo)
}

/// [`sky_from_flags`] with the flags spelt as `k` says (e.g. `--ground-albedo` when the
/// user typed that alias of `--albedo`), so errors name what was typed.
pub fn sky_from_flags_keyed(
    k: &SkyKeyNames,
    model: Option<&str>,
    turbidity: Option<f32>,
    albedo: Option<f32>,
) -> Result<Option<SkyDesc>, String> {
    let Some(spec) = model else {
        return match (turbidity, albedo) {
            (None, None) => Ok(None),
            (t, _) => {
                let flag = if t.is_some() { k.turbidity } else { k.ground_albedo };
                Err(format!(
                    "{flag}: the scene has no sky to apply it to; add --sky MODEL (e.g. \
                     --sky hosek-wilkie)"
                ))
            }
        };
    };
    let p = SkyParams { turbidity, ground_albedo: albedo, ..model_params(spec)? };
    p.build(k).map(Some).map_err(|e| {
        if e.key == k.model {
            format!("--sky `{spec}`: {}", e.message)
        } else {
            format!("{}: {}", e.key, e.message)
        }
    })
}

/// `--turbidity T` / `--albedo A` without `--sky`: override those parameters of the
/// scene's own sky `sky` (its model and other parameters kept). `Ok(None)` when neither
/// flag is given. An error names the flag (as `k` spells it) when the value is out of range
/// or the scene's sky model has no such parameter (turbidity: Preetham, Hošek–Wilkie,
/// physical; ground albedo: Hošek–Wilkie, physical).
pub fn override_sky_from_flags(
    k: &SkyKeyNames,
    sky: &SkyDesc,
    turbidity: Option<f32>,
    albedo: Option<f32>,
) -> Result<Option<SkyDesc>, String> {
    if turbidity.is_none() && albedo.is_none() {
        return Ok(None);
    }
    let kind = SkyModelKind::of(&sky.model);
    let p = SkyParams {
        model: Some(kind.name().to_string()),
        turbidity,
        ground_albedo: albedo,
        ..SkyParams::default()
    };
    let has = |flag: &str| -> Result<Option<SkyDesc>, String> {
        let (what, models) = if flag == k.turbidity {
            ("turbidity", "preetham, hosek-wilkie, physical")
        } else {
            ("ground albedo", "hosek-wilkie, physical")
        };
        Err(format!(
            "{flag}: the scene's {} sky has no {what}; choose a model that has one with --sky \
             ({models})",
            kind.name()
        ))
    };
    // Only the parameters themselves are checked: the scene's own model is kept, so the
    // envmap/colour/Perez keys `build` needs are not at issue.
    match kind {
        SkyModelKind::Preetham | SkyModelKind::HosekWilkie | SkyModelKind::Physical => {}
        _ => return has(if turbidity.is_some() { k.turbidity } else { k.ground_albedo }),
    }
    if kind == SkyModelKind::Preetham && albedo.is_some() {
        return has(k.ground_albedo);
    }
    p.build(k).map_err(|e| format!("{}: {}", e.key, e.message))?;
    Ok(Some(SkyDesc {
        model: sky.model.clone(),
        turbidity: turbidity.or(sky.turbidity),
        ground_albedo: albedo.or(sky.ground_albedo),
    }))
}

/// The sun the command-line flags ask for: `--sun-elevation E` (degrees, [−90, 90]),
/// `--sun-azimuth A` (degrees from +X toward +Z, default 0; needs `--sun-elevation`),
/// `--no-sun` (render the sky without its sun; needs `--sun-elevation`, because the sky
/// still needs a sun position — a caller that only wants to switch off a sun it already
/// has should set `SunDesc::enabled = false` itself). `Ok(None)` when no flag is given.
/// Errors name the flag.
pub fn sun_from_flags(
    elevation_deg: Option<f32>,
    azimuth_deg: Option<f32>,
    no_sun: bool,
) -> Result<Option<SunDesc>, String> {
    let k = &SUN_FLAG_KEYS;
    if elevation_deg.is_none() && azimuth_deg.is_none() {
        return if no_sun {
            Err(format!(
                "{}: needs {} (the sky still needs a sun position)",
                k.enabled, k.elevation
            ))
        } else {
            Ok(None)
        };
    }
    let p =
        SunParams { elevation_deg, azimuth_deg, enabled: Some(!no_sun), ..SunParams::default() };
    p.build(k).map(Some).map_err(|e| format!("{}: {}", e.key, e.message))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envmap_flag_names_a_file() {
        // --sky envmap:FILE: the flag form of the scene file's `model = "envmap"`.
        assert_eq!(
            parse_sky_model("envmap:a.hdr"),
            Ok(SkyModelDesc::EnvMap { path: "a.hdr".into(), scale: 1.0, rotation_deg: 0.0 })
        );
        assert!(parse_sky_model("envmap").is_err(), "envmap needs a file");
    }
}
