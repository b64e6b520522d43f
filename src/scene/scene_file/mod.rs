//! TOML scene files: render settings, assets (glTF/OBJ) with placements, a camera,
//! punctual lights and built-in objects (analytic sphere, plane, disc, box; meshed quad)
//! with simple materials.
//!
//! Parsed with serde, `deny_unknown_fields` everywhere: a misspelt key is an error naming
//! the key, the file, and the line/column ([`SceneErrorKind::UnknownKey`](crate::scene::SceneErrorKind::UnknownKey)); a bad value is
//! [`SceneErrorKind::InvalidValue`](crate::scene::SceneErrorKind::InvalidValue) naming the key. Every `Option` field is `None` when the
//! file does not give it, so the caller can tell "not given" from a default; the documented
//! defaults are applied by the conversion helpers (`to_light`, `to_camera_desc`, ...).
//!
//! Sections named in [`RESERVED_SECTIONS`] (none at present) give
//! [`SceneErrorKind::NotYetSupported`](crate::scene::SceneErrorKind::NotYetSupported). To add one: give [`SceneFile`] a field for it and
//! remove its name from [`RESERVED_SECTIONS`].
//!
//! Relative paths (assets, textures, medium grid files) are relative to the scene file's
//! directory.
//!
//! `[[medium]]` ([`MediumSection`]) describes a participating medium; the defaults and
//! checks are shared with glTF extras and `--fog` (see [`super::medium`]).
//!
//! `[sky]` ([`SkySection`]) and `[sun]` ([`SunSection`]) describe the sky and the sun; the
//! checks are shared with glTF scene extras and the CLI flags (see [`super::sky_spec`]).
//! They supersede the sky / sun of the assets (each section on its own: a scene file with
//! only `[sky]` keeps an asset's sun). `[sun]` without `[sky]` is allowed (the renderer
//! then uses its default Hošek–Wilkie sky).
//!
//! Layout: this file holds [`SceneFile`] and [`load_scene_file`]; each section's schema,
//! defaults and checks live in a submodule named after it (`render`, `assets`, `camera`,
//! `lights`, `objects`, `media`, `sky`), with the shared value checks in `checks` and the
//! TOML parsing and top-level validation in `parse`.

mod assets;
mod camera;
mod checks;
mod ground;
mod lights;
mod media;
mod objects;
mod parse;
mod render;
mod sky;
mod span;
mod unknown;

pub use crate::scene::medium::{BoundsKind, BoundsSection};
pub use assets::{AssetEntry, Scale, transform_from};
pub use camera::{CameraLensOptions, CameraSection, DEFAULT_YFOV_DEG, parse_equirect};
pub use ground::{GROUND_MODES, GroundSection};
pub use lights::{
    DEFAULT_ILLUMINANCE, DEFAULT_INTENSITY, DEFAULT_OUTER_CONE_DEG, LightSection, LightType,
};
pub use media::MediumSection;
pub use objects::{MaterialSection, ObjectKind, ObjectSection};
pub use parse::{parse_scene_file, parse_scene_str};
pub use render::{RenderSection, ToneMap};
pub use sky::{SkySection, SunSection};

use super::error::{SceneError, SceneErrorKind as K};
use super::load_asset;
use super::procedural::wood_texture;
use super::types::*;
use glam::{Mat4, Vec2};
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

/// Top-level sections reserved for later versions; present → "not supported yet".
/// (Empty: `[sky]` and `[sun]`, once reserved, are implemented.)
pub const RESERVED_SECTIONS: &[&str] = &[];

/// Resolution (texels per side) of the procedural wood texture.
pub const WOOD_TEXTURE_SIZE: u32 = 1024;

/// A parsed scene file.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[render]`: image and integrator settings.
    #[serde(default)]
    pub render: RenderSection,
    /// `[[asset]]`: glTF/OBJ files to load and place.
    #[serde(default, rename = "asset")]
    pub assets: Vec<AssetEntry>,
    /// `[camera]`: look-at camera (overrides asset cameras when given).
    #[serde(default)]
    pub camera: Option<CameraSection>,
    /// `[[light]]`: punctual lights.
    #[serde(default, rename = "light")]
    pub lights: Vec<LightSection>,
    /// `[[object]]`: built-in shapes.
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectSection>,
    /// `[[medium]]`: participating media.
    #[serde(default, rename = "medium")]
    pub media: Vec<MediumSection>,
    /// `[sky]`: the sky (overrides an asset's sky).
    #[serde(default)]
    pub sky: Option<SkySection>,
    /// `[sun]`: the sun (overrides an asset's sun).
    #[serde(default)]
    pub sun: Option<SunSection>,
    /// `[ground]`: the ground under a bare asset (a render setting: it is applied by the
    /// renderer, not loaded into the scene).
    #[serde(default)]
    pub ground: Option<GroundSection>,
}

/// Parses a scene file and builds everything in it: loads every asset (placed with its
/// transform), builds objects (meshes, materials, textures), lights and `[[medium]]` media
/// (appended to `LoadedScene::media` after the media of the assets). The scene-file
/// camera, when given, is `cameras[0]` (asset cameras follow). A grid medium's `file` must
/// exist (it is not decoded here). `[sky]` / `[sun]`, when given, replace
/// `LoadedScene::sky` / `LoadedScene::sun` from the assets (each on its own).
///
/// An error inside an asset is wrapped in [`SceneErrorKind::Asset`](crate::scene::SceneErrorKind::Asset), so the message names
/// the scene file and the asset file.
pub fn load_scene_file(path: &Path) -> Result<(SceneFile, LoadedScene), SceneError> {
    let sf = parse_scene_file(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let fail = |kind| SceneError::new(path, kind);
    let mut scene = LoadedScene::default();
    scene.info.sources.push(path.to_path_buf());
    if let Some(c) = &sf.camera {
        scene.cameras.push(c.to_camera_desc());
    }
    // An asset placed several times is loaded once: its materials and textures are taken
    // in once and every placement shares its meshes, so the copies are instances.
    let mut loaded_assets: Vec<(std::path::PathBuf, LoadedScene)> = Vec::new();
    for a in &sf.assets {
        let p = dir.join(&a.path);
        let key = std::fs::canonicalize(&p).unwrap_or_else(|_| p.clone());
        let index = match loaded_assets.iter().position(|(k, _)| *k == key) {
            Some(i) => i,
            None => {
                let loaded = load_asset(&p).map_err(|e| fail(K::Asset { source: Box::new(e) }))?;
                loaded_assets.push((key, scene.absorb(loaded)));
                loaded_assets.len() - 1
            }
        };
        scene.place(&loaded_assets[index].1, a.transform());
    }
    let wood_seed = sf.render.seed.unwrap_or(0) as u32;
    for (i, o) in sf.objects.iter().enumerate() {
        let mut part = LoadedScene::default();
        let section = o.material.clone().unwrap_or_default();
        let mut material = section.to_material(format!("object[{i}]"));
        if let Some(tex) = &section.texture {
            let t = if tex == "wood" {
                wood_texture(WOOD_TEXTURE_SIZE, WOOD_TEXTURE_SIZE, wood_seed)
            } else {
                let p = dir.join(tex);
                let bytes = std::fs::read(&p)
                    .map_err(|e| fail(crate::scene::error::missing_texture(tex, &p, &e)))?;
                Texture::decode(tex.clone(), &bytes, true).map_err(|e| {
                    fail(K::TextureDecode { uri: tex.clone(), message: e.to_string() })
                })?
            };
            part.textures.push(t);
            material.base_color_texture = Some(TextureRef::new(0, 0));
        }
        part.materials.push(material);
        if let Some(mut mesh) = o.mesh() {
            mesh.name = format!("object[{i}] {:?}", o.kind).to_lowercase();
            part.meshes.push(MeshInstance {
                mesh: Arc::new(mesh),
                transform: Mat4::IDENTITY,
                node_name: format!("object[{i}]"),
                extras: None,
            });
        }
        let kind = match (&o.kind, &o.path) {
            (ObjectKind::HeightField, Some(p)) => {
                let map = super::heightmap::load_heightmap(&dir.join(p))?;
                if map.voids_filled > 0 {
                    scene.info.warnings.push(format!(
                        "object[{i}]: {} void samples of {} filled from their neighbours",
                        map.voids_filled,
                        p.display()
                    ));
                }
                let size = match o.size_m.as_deref() {
                    Some([x, z]) => Vec2::new(*x, *z),
                    _ => Vec2::ONE,
                };
                Some(ShapeKind::HeightField {
                    map: Arc::new(map),
                    size_m: size,
                    height_scale: o.height_scale.unwrap_or(1.0),
                })
            }
            _ => o.shape(),
        };
        if let Some(kind) = kind {
            part.shapes.push(ShapeInstance {
                kind,
                transform: Mat4::IDENTITY,
                material: 0,
                uv_scale: o.uv_scale.unwrap_or(1.0),
                name: format!("object[{i}] {:?}", o.kind).to_lowercase(),
            });
        }
        scene.append(part, o.transform());
    }
    for (i, l) in sf.lights.iter().enumerate() {
        scene.lights.push(Light { name: format!("light[{i}]"), ..l.to_light() });
    }
    for (i, m) in sf.media.iter().enumerate() {
        let desc = m.to_medium_desc(i, dir).map_err(fail)?;
        if let DensityDesc::GridFile(f) = &desc.density
            && !f.is_file()
        {
            return Err(fail(K::InvalidValue {
                key: format!("medium[{i}].file"),
                message: format!("grid file {} does not exist", f.display()),
            }));
        }
        scene.media.push(desc);
    }
    // Applied after the assets: the scene file's own sections win over asset extras.
    if let Some(sky) = &sf.sky {
        let mut desc = sky.to_sky_desc().map_err(fail)?;
        // An envmap is relative to the scene file and must exist (it is decoded in Build).
        if let SkyModelDesc::EnvMap { path: map, .. } = &mut desc.model {
            *map = dir.join(&*map);
            if !map.is_file() {
                return Err(fail(K::InvalidValue {
                    key: "sky.path".into(),
                    message: format!("environment map {} does not exist", map.display()),
                }));
            }
        }
        scene.sky = Some(desc);
    }
    if let Some(sun) = &sf.sun {
        scene.sun = Some(sun.to_sun_desc().map_err(fail)?);
    }
    Ok((sf, scene))
}
