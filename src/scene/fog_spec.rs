//! The `--fog` command-line spec: a participating medium in one argument, for adding fog to
//! a bare asset (`brume render model.glb --fog visibility=300m,g=0.7`).
//!
//! Syntax: comma-separated `key=value` pairs (spaces around keys and values are ignored; each
//! key at most once). Lengths take a unit suffix `km`, `m`, `cm`, `mm`, `um` (or `µm`), `nm`;
//! a bare number is SI (metres). Coefficients are m⁻¹, optionally written `/m` or `/km`.
//! Vectors and RGB triples use `:` between components (`min=-10:-1:-10`, `sigma_s=0.02:0.03:0.05`).
//!
//! | key | value | meaning |
//! |---|---|---|
//! | `kind` | `homogeneous` \| `height` | medium kind (default homogeneous; `height=` implies height) |
//! | `visibility` | length > 0 | meteorological visibility (Koschmieder σ_t(550 nm) = 3.912/V) |
//! | `albedo` | [0, 1] | single-scattering albedo with `visibility` (default 1) |
//! | `angstrom` | [0, 4] | Ångström exponent with `visibility` (default 0, grey) |
//! | `sigma_s`, `sigma_a` | ≥ 0 m⁻¹, or `r:g:b` | explicit coefficients (the missing one is 0) |
//! | `rayleigh` | > 0 | clear air: multiple of sea-level Rayleigh scattering |
//! | `phase` | `hg` \| `mie` \| `isotropic` \| `rayleigh` | phase function |
//! | `g` | (−1, 1) | HG asymmetry (implies `phase=hg`; default 0.8) |
//! | `droplet` | length in (0, 50 µm] | Mie droplet diameter, e.g. `10um` (implies `phase=mie`) |
//! | `height` | length > 0 | scale height H of exponential height fog |
//! | `base` | length | height fog base (world y where density = 1; default 0) |
//! | `min`, `max` | `x:y:z` lengths | axis-aligned box bounds (both or neither; default infinite) |
//! | `name` | text | medium name (default `fog`) |
//!
//! Exactly one of visibility, sigma_s/sigma_a or rayleigh. With only `visibility` the medium
//! is homogeneous, infinite, albedo 1 (water fog barely absorbs), grey, HG g = 0.8.

use super::medium::*;
use super::types::*;
use glam::{Mat4, Quat, Vec3};

/// Default name of a `--fog` medium.
pub const FOG_NAME: &str = "fog";

/// Every key `--fog` accepts.
pub const FOG_SPEC_KEYS: &[&str] = &[
    "kind",
    "visibility",
    "albedo",
    "angstrom",
    "sigma_s",
    "sigma_a",
    "rayleigh",
    "phase",
    "g",
    "droplet",
    "height",
    "base",
    "min",
    "max",
    "name",
];

/// Parses a `--fog` spec (see the module docs) into a medium description.
///
/// Errors are one line, name the key and quote the bad `key=value`, e.g.
/// ``--fog `visibility=-3m`: -3 must be finite and > 0 m``.
pub fn parse_fog_spec(spec: &str) -> Result<MediumDesc, String> {
    let mut given: Vec<(String, String)> = Vec::new();
    let mut p = MediumParams::default();
    let mut min: Option<Vec3> = None;
    let mut max: Option<Vec3> = None;
    for item in spec.split(',') {
        let item = item.trim();
        if item.is_empty() {
            continue;
        }
        let Some((k, v)) = item.split_once('=') else {
            return Err(format!("--fog `{item}`: expected key=value (keys: {})", keys()));
        };
        let (k, v) = (k.trim(), v.trim());
        let bad = |m: String| format!("--fog `{k}={v}`: {m}");
        if !FOG_SPEC_KEYS.contains(&k) {
            return Err(format!("--fog `{k}={v}`: unknown key `{k}` (keys: {})", keys()));
        }
        if given.iter().any(|(g, _)| g == k) {
            return Err(bad(format!("`{k}` given twice")));
        }
        if v.is_empty() {
            return Err(bad("empty value".into()));
        }
        given.push((k.to_string(), v.to_string()));
        match k {
            "kind" => {
                p.kind = Some(match MediumKind::from_name(v) {
                    Some(kind @ (MediumKind::Homogeneous | MediumKind::Height)) => kind,
                    Some(other) => {
                        return Err(bad(format!(
                            "{} media are not available from --fog; use a [[medium]] in a \
                             scene file",
                            other.name()
                        )));
                    }
                    None => {
                        return Err(bad("unknown kind (expected homogeneous or height)".into()));
                    }
                })
            }
            "visibility" => p.visibility_m = Some(parse_length(v).map_err(bad)?),
            "albedo" => p.albedo = Some(number(v).map_err(bad)?),
            "angstrom" => p.angstrom = Some(number(v).map_err(bad)?),
            "rayleigh" => p.rayleigh = Some(number(v).map_err(bad)?),
            "g" => p.g = Some(number(v).map_err(bad)?),
            "sigma_s" => p.sigma_s = Some(coefficient(v).map_err(bad)?),
            "sigma_a" => p.sigma_a = Some(coefficient(v).map_err(bad)?),
            "phase" => {
                p.phase = Some(PhaseKind::from_name(v).ok_or_else(|| {
                    bad("unknown phase (expected hg, mie, isotropic or rayleigh)".into())
                })?)
            }
            "droplet" => {
                let m = parse_length(v).map_err(bad)?;
                let bare = v
                    .trim_start_matches(['+', '-'])
                    .chars()
                    .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'));
                if bare && m.abs() > 1e-3 {
                    return Err(bad(format!(
                        "a bare number is metres ({m} m is no droplet); write `droplet={v}um`"
                    )));
                }
                p.droplet_um = Some(m * 1e6);
            }
            "height" => p.scale_height_m = Some(parse_length(v).map_err(bad)?),
            "base" => p.base_height_m = Some(parse_length(v).map_err(bad)?),
            "min" => min = Some(vec3(v).map_err(bad)?),
            "max" => max = Some(vec3(v).map_err(bad)?),
            _ => p.name = Some(v.to_string()),
        }
    }
    if given.is_empty() {
        return Err(format!("--fog: empty spec (e.g. `--fog visibility=300m`; keys: {})", keys()));
    }
    let raw = |k: &str| given.iter().find(|(g, _)| g == k).map(|(_, v)| v.clone());
    let bounds = match (min, max) {
        (None, None) => BoundsDesc::Infinite,
        (Some(lo), Some(hi)) => {
            if !lo.cmplt(hi).all() {
                return Err(format!(
                    "--fog `min={}`: must be below `max={}` on every axis",
                    raw("min").unwrap_or_default(),
                    raw("max").unwrap_or_default()
                ));
            }
            BoundsDesc::Box {
                transform: Mat4::from_scale_rotation_translation(
                    hi - lo,
                    Quat::IDENTITY,
                    (lo + hi) * 0.5,
                ),
            }
        }
        (Some(_), None) => return Err("--fog `min`: needs `max` too".into()),
        (None, Some(_)) => return Err("--fog `max`: needs `min` too".into()),
    };
    let bounded = !matches!(bounds, BoundsDesc::Infinite);
    let parts = p.build(&FOG_KEYS, bounded).map_err(|e| match raw(&e.key) {
        Some(v) => format!("--fog `{}={v}`: {}", e.key, e.message),
        // The key the message is about was not typed (a missing coefficient): quote the
        // spec as the user wrote it, not a key they never wrote.
        None if e.message.contains(&format!("`{}`", e.key)) => {
            format!("--fog `{}`: {}", spec.trim(), e.message)
        }
        None => format!("--fog `{}`: `{}`: {}", spec.trim(), e.key, e.message),
    })?;
    Ok(parts.into_desc(p.name.unwrap_or_else(|| FOG_NAME.to_string()), bounds))
}

fn keys() -> String {
    FOG_SPEC_KEYS.join(", ")
}

/// A finite number.
fn number(v: &str) -> Result<f32, String> {
    match v.parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(format!("`{v}` is not a finite number")),
    }
}

/// A coefficient in m⁻¹: `0.02`, `0.02/m`, `20/km`, or `r:g:b` (each with the same suffixes).
fn coefficient(v: &str) -> Result<SpectrumDesc, String> {
    let one = |s: &str| -> Result<f32, String> {
        let s = s.trim();
        let (num, f) = if let Some(n) = s.strip_suffix("/km") {
            (n, 1e-3)
        } else if let Some(n) = s.strip_suffix("/m") {
            (n, 1.0)
        } else {
            (s, 1.0)
        };
        // f64, so "20/km" is exactly the f32 nearest 0.02.
        match num.trim().parse::<f64>().map(|x| (x * f) as f32) {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("`{s}` is not a coefficient (m⁻¹, e.g. 0.02, 0.02/m, 20/km)")),
        }
    };
    let parts: Vec<&str> = v.split(':').collect();
    match parts.as_slice() {
        [s] => Ok(SpectrumDesc::Constant(one(s)?)),
        [r, g, b] => Ok(SpectrumDesc::Rgb([one(r)?, one(g)?, one(b)?])),
        _ => Err("expected one value or r:g:b".into()),
    }
}

/// `x:y:z`, each a length.
fn vec3(v: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = v.split(':').collect();
    match parts.as_slice() {
        [x, y, z] => Ok(Vec3::new(parse_length(x)?, parse_length(y)?, parse_length(z)?)),
        _ => Err("expected x:y:z (three lengths separated by `:`)".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visibility_only_defaults() {
        let m = parse_fog_spec("visibility=300m");
        let m = m.as_ref();
        assert!(
            m.is_ok_and(|m| m.coefficients
                == CoefficientsDesc::Visibility {
                    visibility_m: 300.0,
                    angstrom_exponent: 0.0,
                    albedo: 1.0
                }),
            "visibility: {m:?}"
        );
        assert!(m.is_ok_and(|m| matches!(m.bounds, BoundsDesc::Infinite)), "infinite: {m:?}");
        assert!(
            m.is_ok_and(|m| m.phase == PhaseDesc::HenyeyGreenstein { g: 0.8 }
                && m.density == DensityDesc::Constant
                && m.name == "fog"),
            "defaults: {m:?}"
        );
    }

    #[test]
    fn errors_quote_key_and_value() {
        let e = parse_fog_spec("visibility=-3m").err().unwrap_or_default();
        assert!(e.contains("visibility=-3m"), "quotes the pair: {e}");
        let e = parse_fog_spec("fogginess=3").err().unwrap_or_default();
        assert!(e.contains("unknown key `fogginess`"), "unknown key: {e}");
        let e = parse_fog_spec("").err().unwrap_or_default();
        assert!(e.contains("empty"), "empty spec: {e}");
        // A missing coefficient quotes what was typed, not the key that is missing.
        let e = parse_fog_spec("g=0.5").err().unwrap_or_default();
        assert!(e.starts_with("--fog `g=0.5`: "), "quotes the user's text: {e}");
        assert!(!e.starts_with("--fog `sigma_s`"), "does not quote an untyped key: {e}");
    }
}
