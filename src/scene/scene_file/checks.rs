//! Value checks shared by the sections (finite, non-zero, ranges, colours, placements).

use super::assets::Scale;
use crate::scene::error::SceneErrorKind as K;
use glam::Vec3;

pub(super) fn check_finite3(v: [f32; 3], key: &str) -> Result<(), K> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(K::InvalidValue { key: key.into(), message: format!("{v:?} must be finite") })
    }
}

pub(super) fn check_direction(v: [f32; 3], key: &str) -> Result<(), K> {
    check_finite3(v, key)?;
    if Vec3::from_array(v).length_squared() > 0.0 {
        Ok(())
    } else {
        Err(K::InvalidValue { key: key.into(), message: "must not be zero".into() })
    }
}

pub(super) fn check_nonneg(v: Option<f32>, key: &str) -> Result<(), K> {
    match v {
        Some(x) if !(x.is_finite() && x >= 0.0) => Err(K::InvalidValue {
            key: key.into(),
            message: format!("{x} must be finite and ≥ 0"),
        }),
        _ => Ok(()),
    }
}

pub(super) fn check_unit(v: Option<f32>, key: &str) -> Result<(), K> {
    match v {
        Some(x) if !(0.0..=1.0).contains(&x) => {
            Err(K::InvalidValue { key: key.into(), message: format!("{x} not in [0, 1]") })
        }
        _ => Ok(()),
    }
}

/// Colour check: finite, ≥ 0, and ≤ `max` if given.
pub(super) fn check_color(c: Option<[f32; 3]>, key: &str, max: Option<f32>) -> Result<(), K> {
    let Some(c) = c else { return Ok(()) };
    let hi = max.unwrap_or(f32::MAX);
    if c.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= hi) {
        Ok(())
    } else {
        let range = max.map(|m| format!("[0, {m}]")).unwrap_or_else(|| "finite and ≥ 0".into());
        Err(K::InvalidValue {
            key: key.into(),
            message: format!("{c:?}: each component must be {range}"),
        })
    }
}

pub(super) fn check_placement(
    t: Option<[f32; 3]>,
    r: Option<[f32; 3]>,
    s: Option<Scale>,
    key: &str,
) -> Result<(), K> {
    if let Some(t) = t {
        check_finite3(t, &format!("{key}.translation"))?;
    }
    if let Some(r) = r {
        check_finite3(r, &format!("{key}.rotation_deg"))?;
    }
    if let Some(s) = s {
        let v = s.to_vec3();
        if !(v.is_finite() && v.cmpne(Vec3::ZERO).all()) {
            return Err(K::InvalidValue {
                key: format!("{key}.scale"),
                message: format!("{v} must be finite and non-zero"),
            });
        }
    }
    Ok(())
}
