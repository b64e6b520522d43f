//! `[medium.bounds]`: the box a scene-file medium fills (glTF media are bounded by their
//! mesh, `--fog` by its `min`/`max`).

use crate::scene::params::ParamError;
use crate::scene::scene_file::transform_from;
use crate::scene::types::*;
use glam::Vec3;
use serde::Deserialize;

fn finite3(v: [f32; 3], key: &str) -> Result<(), ParamError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ParamError::new(key, format!("{v:?} must be finite")))
    }
}

/// `[medium.bounds] kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundsKind {
    /// A box: `min`/`max`, or `size` with optional `center` and `rotation_deg`.
    Box,
    /// Everywhere (same as no `[medium.bounds]`).
    Infinite,
}

/// `[medium.bounds]`: where a medium is.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsSection {
    /// `box` | `infinite` (default box).
    pub kind: Option<BoundsKind>,
    /// Axis-aligned box: lower corner, m (with `max`).
    pub min: Option<[f32; 3]>,
    /// Axis-aligned box: upper corner, m, > `min` on every axis.
    pub max: Option<[f32; 3]>,
    /// Oriented box: centre, m (default 0; with `size`).
    pub center: Option<[f32; 3]>,
    /// Oriented box: full extents, m, each > 0.
    pub size: Option<[f32; 3]>,
    /// Oriented box: Euler angles, degrees, applied X then Y then Z (default 0).
    pub rotation_deg: Option<[f32; 3]>,
}

impl BoundsSection {
    /// The bounds, validated; error keys are `bounds.<key>` (the caller adds the medium's
    /// prefix, `medium[0].`).
    pub fn to_bounds_desc(&self) -> Result<BoundsDesc, ParamError> {
        let key = "bounds";
        let bad =
            |field: &str, message: String| ParamError::new(&format!("{key}.{field}"), message);
        let corners = self.min.is_some() || self.max.is_some();
        let oriented = self.center.is_some() || self.size.is_some() || self.rotation_deg.is_some();
        match self.kind.unwrap_or(BoundsKind::Box) {
            BoundsKind::Infinite => {
                if corners || oriented {
                    let f = if corners { "min" } else { "size" };
                    return Err(bad(f, "not used with kind = \"infinite\"".into()));
                }
                Ok(BoundsDesc::Infinite)
            }
            BoundsKind::Box if corners && oriented => Err(bad(
                if self.center.is_some() { "center" } else { "size" },
                "give either min/max or center/size/rotation_deg, not both".into(),
            )),
            BoundsKind::Box if corners => {
                let lo = self.min.ok_or_else(|| bad("min", "required with max".into()))?;
                let hi = self.max.ok_or_else(|| bad("max", "required with min".into()))?;
                finite3(lo, &format!("{key}.min"))?;
                finite3(hi, &format!("{key}.max"))?;
                let (lo, hi) = (Vec3::from_array(lo), Vec3::from_array(hi));
                if !lo.cmplt(hi).all() {
                    return Err(bad("max", format!("{hi} must exceed min {lo} on every axis")));
                }
                Ok(BoundsDesc::Box {
                    transform: transform_from((lo + hi) * 0.5, Vec3::ZERO, hi - lo),
                })
            }
            BoundsKind::Box => {
                let size = self.size.ok_or_else(|| {
                    bad("min", "a box needs min/max or size (with optional center)".into())
                })?;
                if !size.iter().all(|x| x.is_finite() && *x > 0.0) {
                    return Err(bad("size", format!("{size:?}: each extent must be > 0")));
                }
                let center = self.center.unwrap_or([0.0; 3]);
                let rot = self.rotation_deg.unwrap_or([0.0; 3]);
                finite3(center, &format!("{key}.center"))?;
                finite3(rot, &format!("{key}.rotation_deg"))?;
                Ok(BoundsDesc::Box {
                    transform: transform_from(
                        Vec3::from_array(center),
                        Vec3::from_array(rot),
                        Vec3::from_array(size),
                    ),
                })
            }
        }
    }
}
