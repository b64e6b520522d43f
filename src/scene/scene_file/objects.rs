//! `[[object]]`: the built-in shapes (box, quad, sphere, plane, disc, height field), their
//! materials and checks.

use super::assets::{Scale, placement};
use super::checks::{check_color, check_placement, check_unit};
use crate::scene::error::SceneErrorKind as K;
use crate::scene::primitives::{box_mesh, quad_mesh, scale_uvs};
use crate::scene::types::*;
use glam::{Mat4, Vec2, Vec3};
use serde::Deserialize;
use std::path::PathBuf;

/// Built-in object shapes of `[[object]] kind`. Unknown kinds are an `InvalidValue`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObjectKind {
    /// Box (analytic), `size` = full extents [x, y, z], m.
    Box,
    /// Finite plane in XZ at y = 0, `size` = [x, z] extents, m, normal +Y (two triangles).
    Quad,
    /// Sphere (analytic) about the origin, `radius` in m; needs a uniform scale.
    Sphere,
    /// Infinite plane y = 0, normal +Y (analytic; left out of the scene bounds).
    Plane,
    /// Disc (analytic) in the XZ plane, normal +Y, `radius` in m; needs equal x and z scale.
    Disc,
    /// Height field from `path` (SRTM `.hgt` or 16-bit grey PNG) centred on the origin,
    /// `size` = [x, z] extents in m, heights × `height_scale` along local +Y; any rotation.
    #[serde(rename = "heightfield")]
    HeightField,
}

/// `[[object]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSection {
    /// Required.
    pub kind: ObjectKind,
    /// Box: [x, y, z] full extents (default [1, 1, 1]); quad and height field: [x, z]
    /// (default [1, 1]); m, each > 0. TOML key `size`.
    #[serde(rename = "size")]
    pub size_m: Option<Vec<f32>>,
    /// Sphere and disc radius, m, > 0 (default 1). TOML key `radius`.
    #[serde(rename = "radius")]
    pub radius_m: Option<f32>,
    /// Height field: the height map (relative to the scene file).
    pub path: Option<PathBuf>,
    /// Height field: metres per sample unit (SRTM: metres → 1; PNG: [0, 1] → the relief),
    /// > 0 (default 1).
    pub height_scale: Option<f32>,
    /// Translation, m.
    pub translation: Option<[f32; 3]>,
    /// Euler angles, degrees, applied X then Y then Z.
    pub rotation_deg: Option<[f32; 3]>,
    /// Scale.
    pub scale: Option<Scale>,
    /// Texture repeats across the object (> 0, default 1).
    pub uv_scale: Option<f32>,
    /// `[object.material]`.
    pub material: Option<MaterialSection>,
}

impl ObjectSection {
    /// Local → world transform.
    pub fn transform(&self) -> Mat4 {
        placement(self.translation, self.rotation_deg, self.scale)
    }

    /// True when the object's material emits (an emissive factor above 0).
    fn emits(&self) -> bool {
        self.material.as_ref().and_then(|m| m.emissive).is_some_and(|e| e.iter().any(|&v| v > 0.0))
    }

    /// The object's mesh (material index 0), UVs already scaled by `uv_scale`; `None` for
    /// the analytic kinds (see [`ObjectSection::shape`]). An *emissive* box is meshed: its
    /// 12 triangles are light-sampled in next-event estimation (analytic boxes are not), so
    /// a lamp panel lights the scene with little noise.
    pub fn mesh(&self) -> Option<MeshData> {
        let s = self.size_m.as_deref();
        let mut m = match self.kind {
            ObjectKind::Quad => quad_mesh(match s {
                Some([x, z]) => Vec2::new(*x, *z),
                _ => Vec2::ONE,
            }),
            ObjectKind::Box if self.emits() => box_mesh(match s {
                Some([x, y, z]) => Vec3::new(*x, *y, *z),
                _ => Vec3::ONE,
            }),
            _ => return None,
        };
        scale_uvs(&mut m, self.uv_scale.unwrap_or(1.0));
        Some(m)
    }

    /// The object's analytic shape in local space, or `None` for meshed kinds.
    pub fn shape(&self) -> Option<ShapeKind> {
        let radius = self.radius_m.unwrap_or(1.0);
        Some(match self.kind {
            ObjectKind::Box if self.emits() => return None,
            ObjectKind::Box => ShapeKind::Box {
                size_m: match self.size_m.as_deref() {
                    Some([x, y, z]) => Vec3::new(*x, *y, *z),
                    _ => Vec3::ONE,
                },
            },
            ObjectKind::Sphere => ShapeKind::Sphere { radius_m: radius },
            ObjectKind::Disc => ShapeKind::Disc { radius_m: radius },
            ObjectKind::Plane => ShapeKind::Plane,
            ObjectKind::Quad | ObjectKind::HeightField => return None,
        })
    }
}

/// `[object.material]`: a simple metallic-roughness material.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// Linear RGB in [0, 1] (default 0.8 grey).
    pub base_color: Option<[f32; 3]>,
    /// [0, 1] (default 0).
    pub metallic: Option<f32>,
    /// Perceptual roughness [0, 1] (default 1).
    pub roughness: Option<f32>,
    /// Linear RGB emission, nits, ≥ 0 (default 0).
    pub emissive: Option<[f32; 3]>,
    /// `"wood"` (procedural) or a PNG/JPEG path (sRGB), relative to the scene file.
    pub texture: Option<String>,
}

impl MaterialSection {
    /// As a material (no texture; see [`load_scene_file`](super::load_scene_file) for textures).
    pub fn to_material(&self, name: impl Into<String>) -> Material {
        let c = self.base_color.unwrap_or([0.8; 3]);
        Material {
            name: name.into(),
            base_color: [c[0], c[1], c[2], 1.0],
            metallic: self.metallic.unwrap_or(0.0),
            roughness: self.roughness.unwrap_or(1.0),
            emissive: self.emissive.unwrap_or([0.0; 3]),
            ..Material::default()
        }
    }
}

/// Checks on `object[i]` that serde's types cannot express.
pub(super) fn validate_object(i: usize, o: &ObjectSection) -> Result<(), K> {
    let key = format!("object[{i}]");
    check_placement(o.translation, o.rotation_deg, o.scale, &key)?;
    let kind_name = format!("{:?}", o.kind).to_lowercase();
    if let Some(s) = &o.size_m {
        let want = match o.kind {
            ObjectKind::Box => 3,
            ObjectKind::Quad | ObjectKind::HeightField => 2,
            _ => {
                return Err(K::InvalidValue {
                    key: format!("{key}.size"),
                    message: format!("a {kind_name} has no size (use radius or scale)"),
                });
            }
        };
        if s.len() != want || !s.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.size"),
                message: format!("{s:?}: need {want} positive extents for a {:?}", o.kind)
                    .to_lowercase(),
            });
        }
    }
    let hf = o.kind == ObjectKind::HeightField;
    if hf != o.path.is_some() {
        return Err(K::InvalidValue {
            key: format!("{key}.path"),
            message: if hf {
                "a heightfield needs path (an SRTM .hgt or a 16-bit grey .png)".into()
            } else {
                format!("a {kind_name} has no path")
            },
        });
    }
    if let Some(h) = o.height_scale {
        if !(hf && h.is_finite() && h > 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.height_scale"),
                message: if hf {
                    format!("{h} must be finite and > 0")
                } else {
                    format!("a {kind_name} has no height_scale")
                },
            });
        }
    }
    if hf && o.size_m.is_none() {
        return Err(K::InvalidValue {
            key: format!("{key}.size"),
            message: "a heightfield needs size = [x, z] (m)".into(),
        });
    }
    if let Some(r) = o.radius_m {
        if !matches!(o.kind, ObjectKind::Sphere | ObjectKind::Disc) {
            return Err(K::InvalidValue {
                key: format!("{key}.radius"),
                message: format!("a {kind_name} has no radius"),
            });
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.radius"),
                message: format!("{r} must be finite and > 0"),
            });
        }
    }
    // Analytic spheres and discs stay round: their scale must not distort them.
    let sc = match o.scale {
        Some(Scale::Uniform(s)) => Vec3::splat(s),
        Some(Scale::PerAxis(v)) => Vec3::from(v),
        None => Vec3::ONE,
    }
    .abs();
    let uneven = |a: f32, b: f32| (a - b).abs() > 1e-5 * a.max(b);
    let bad_scale = match o.kind {
        ObjectKind::Sphere => uneven(sc.x, sc.y) || uneven(sc.y, sc.z),
        ObjectKind::Disc => uneven(sc.x, sc.z),
        _ => false,
    };
    if bad_scale {
        return Err(K::InvalidValue {
            key: format!("{key}.scale"),
            message: format!(
                "{:?}: a {kind_name} needs a uniform scale{} (give radius instead)",
                sc.to_array(),
                if o.kind == ObjectKind::Disc { " in x and z" } else { "" }
            ),
        });
    }
    if let Some(u) = o.uv_scale {
        if !(u.is_finite() && u > 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.uv_scale"),
                message: format!("{u} must be > 0"),
            });
        }
    }
    if let Some(m) = &o.material {
        check_color(m.base_color, &format!("{key}.material.base_color"), Some(1.0))?;
        check_color(m.emissive, &format!("{key}.material.emissive"), None)?;
        check_unit(m.metallic, &format!("{key}.material.metallic"))?;
        check_unit(m.roughness, &format!("{key}.material.roughness"))?;
        if m.texture.as_deref() == Some("") {
            return Err(K::InvalidValue {
                key: format!("{key}.material.texture"),
                message: "must not be empty".into(),
            });
        }
    }
    Ok(())
}
