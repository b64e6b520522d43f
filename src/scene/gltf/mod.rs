//! glTF 2.0 loader (.gltf with external or data-URI buffers, and .glb) → [`LoadedScene`].
//!
//! Uses the lazy path of the `gltf` crate (`Gltf::from_slice` + our own buffer and image
//! loading), because `gltf::import` decodes every image eagerly and serially and fails the
//! whole import on a webp/ktx2 image. Images are decoded in parallel (rayon) with `image`.
//!
//! Robustness: the `gltf` accessor reader indexes slices and `unreachable!()`s on unusual
//! component types, so every accessor is checked here first (type, count, stride, bounds)
//! and the node graph is checked for cycles; a malformed file gives a [`SceneError`], never
//! a panic.
//!
//! Decisions (see also `error.rs`):
//! - Missing NORMAL → flat shading, as the glTF spec requires: the mesh stores no normals
//!   and the renderer shades with the geometric normal (a normal-mapped primitive is
//!   un-indexed into per-face normals instead, for its generated tangents). NORMAL present
//!   but with a non-finite or zero vector → smooth area-weighted normals are regenerated for
//!   that primitive, with a warning. Non-finite UVs → error; non-finite tangents → dropped.
//! - TRIANGLE_STRIP / TRIANGLE_FAN are triangulated (spec §3.7.2.1 winding);
//!   POINTS / LINES / LINE_LOOP / LINE_STRIP are skipped with a warning.
//! - TEXCOORD_0 and TEXCOORD_1 are loaded (a slot on a higher set warns and uses set 0).
//!   KHR_texture_transform (offset, rotation, scale, texCoord override) is applied on every
//!   slot. COLOR_0 (RGB or RGBA; float, normalised u8 or u16) multiplies the base colour.
//! - Samplers: wrapS/wrapT (REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT) per axis and the
//!   magnification filter (NEAREST or LINEAR) are honoured. There are no mipmaps: the
//!   minification filter is ignored and every lookup uses the magnification filter (a path
//!   tracer averages many samples per pixel, which filters minified textures by
//!   supersampling, at the cost of more noise on far, high-frequency textures).
//! - A normal-mapped primitive without TANGENT gets MikkTSpace tangents from the UV set of
//!   its normal texture (see [`super::tangents`]).
//! - doubleSided false: back faces are culled (rays pass through them), as the spec says.
//! - Files written by Blender's exporter (`asset.generator` "Khronos glTF Blender I/O …")
//!   have their emission marked [`EmissiveUnits::Blender`] (radiometric strength).
//! - An extension used but not supported gets exactly one warning per file.
//! - A missing image file is an error ([`SceneErrorKind::MissingTexture`](crate::scene::SceneErrorKind::MissingTexture)); an image that
//!   cannot be decoded (webp, ktx2, corrupt) is a warning and its slots are dropped.
//! - Each glTF primitive becomes one [`MeshData`] (one material each); all nodes that use
//!   the same glTF mesh share the same `Arc<MeshData>`.
//! - EXT_mesh_gpu_instancing (float TRANSLATION/ROTATION/SCALE) expands into one
//!   [`MeshInstance`] per instance, all sharing the mesh; quantized attributes are not
//!   supported (warning, the node is placed once).
//! - A mesh node whose `extras` have a `participating_medium` key (Blender Custom
//!   Properties, see [`super::medium::medium_from_extras`] for the keys) becomes a
//!   [`MediumDesc`] bounded by that mesh (all its primitives merged) and is *not* drawn;
//!   a note goes to the warnings. Bad values are
//!   [`super::SceneErrorKind::InvalidValue`] naming `nodes[i].extras.<key>` and the node.
//!   Other extras keys on such a node are warned about.
//! - The loaded scene's `extras` (Blender scene Custom Properties) with a `sky_model` key
//!   give [`LoadedScene::sky`] and, when they place a sun (`sun_direction_yup`, or
//!   `sun_elevation_deg` + optional `sun_azimuth_deg`, or a date/place), [`LoadedScene::sun`]
//!   (see [`super::sky_spec::sky_from_extras`] for the keys). Bad values are
//!   [`super::SceneErrorKind::InvalidValue`] naming `scenes[i].extras.<key>`; sky/sun keys
//!   without `sky_model` are warned about. Directional lights are loaded as lights as
//!   usual (which of them drives the sky's sun is decided downstream).
//! - KHR_materials_volume on a material with transmission > 0 and a finite
//!   attenuationDistance adds an absorbing medium (σ_a = −ln(attenuationColor) /
//!   attenuationDistance per RGB channel, σ_s = 0, isotropic) bounded by each mesh using it;
//!   the mesh stays a drawn surface (the refracting glass boundary).
//!
//! Layout: this file holds the entry point and the per-file loader state; the work is
//! split by concept into `buffers` (buffers, data URIs), `accessors` (bounds checks),
//! `features` (extension lists, `brume info` counts), `textures` and `materials`,
//! `mesh` (primitives → [`MeshData`]), `nodes` (node walk, instancing, cameras, lights)
//! and `media` (media and sky from extras, KHR_materials_volume interiors).

mod accessors;
mod buffers;
mod features;
mod materials;
mod media;
mod mesh;
mod nodes;
mod textures;

pub use features::SUPPORTED_EXTENSIONS;

use super::error::{SceneError, SceneErrorKind as K};
use super::types::*;
use buffers::load_buffers;
use features::{GEOMETRY_EXTENSIONS, list_extensions};
use glam::Mat4;
use media::{parse_extras, scene_sky};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use textures::TexKey;

/// Loads a glTF 2.0 file (.gltf or .glb): the default scene (or the first one), with
/// world transforms, materials, textures, cameras and KHR_lights_punctual lights.
pub fn load_gltf(path: &Path) -> Result<LoadedScene, SceneError> {
    load_inner(path).map_err(|kind| SceneError::new(path, kind))
}

fn load_inner(path: &Path) -> Result<LoadedScene, K> {
    let bytes = std::fs::read(path)?;
    // Parse without validation, then validate ourselves: the crate's validation rejects
    // any *required* extension it does not know, but we only refuse those that change
    // geometry (the others are warnings).
    let g = gltf::Gltf::from_slice_without_validation(&bytes).map_err(map_gltf_error)?;
    // The parse copied the GLB BIN chunk into `g.blob`: free the file's bytes now, not at
    // the end of the load (a 1 M-triangle mesh is ~18 MB of them).
    drop(bytes);
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    let doc = g.document;
    for ext in doc.extensions_required() {
        if GEOMETRY_EXTENSIONS.contains(&ext) {
            return Err(K::Unsupported { extension: ext.to_string() });
        }
    }
    validate(&doc)?;

    let mut info = SceneInfo {
        sources: vec![path.to_path_buf()],
        generator: doc.as_json().asset.generator.clone(),
        ..Default::default()
    };
    list_extensions(&doc, &mut info);
    let units = if is_blender_generator(info.generator.as_deref()) {
        EmissiveUnits::Blender
    } else {
        EmissiveUnits::Nits
    };
    info.emissive_units.push((path.to_path_buf(), units));

    let buffers = load_buffers(&doc, &dir, g.blob)?;
    let mut ld = Loader {
        doc: &doc,
        buffers: &buffers,
        scene: LoadedScene { info, ..Default::default() },
        mesh_cache: HashMap::new(),
        default_material: None,
        texture_cache: HashMap::new(),
        dir: dir.clone(),
        medium_mesh_cache: HashMap::new(),
        emissive_units: units,
        features: FileFeatures::default(),
    };
    let images = ld.decode_images(&dir)?;
    ld.load_materials(&images);
    drop(images);

    let Some(scene) = doc.default_scene().or_else(|| doc.scenes().next()) else {
        ld.scene.info.warnings.push("file has no scenes; nothing loaded".into());
        ld.finish_features(path);
        return Ok(ld.scene);
    };
    ld.scene.info.scene_extras = parse_extras(scene.extras());
    if let Some(extras) = ld.scene.info.scene_extras.clone() {
        scene_sky(&mut ld.scene, &scene, &extras)?;
    }
    let mut stack = Vec::new();
    for node in scene.nodes() {
        ld.walk(node, Mat4::IDENTITY, &mut stack)?;
    }
    ld.finish_features(path);
    Ok(ld.scene)
}

/// glTF schema/reference validation (what `Gltf::from_slice` does), except that unknown
/// entries in `extensionsRequired` are tolerated (handled by the caller).
fn validate(doc: &gltf::Document) -> Result<(), K> {
    use gltf::json::validation::{Error, Validate};
    let root = doc.as_json();
    let mut errors: Vec<String> = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| {
        let p = path();
        let tolerated =
            matches!(error, Error::Unsupported) && p.as_str().starts_with("extensionsRequired");
        if !tolerated && errors.len() < 5 {
            errors.push(format!("{}: {error}", p.as_str()));
        }
    });
    if errors.is_empty() {
        Ok(())
    } else {
        Err(K::Gltf(format!("validation: {}", errors.join("; "))))
    }
}

/// Turns a `gltf::Error` into our kind, with a one-line message.
fn map_gltf_error(e: gltf::Error) -> K {
    match e {
        gltf::Error::Io(e) => K::Io(e),
        gltf::Error::Binary(e) => K::Gltf(format!("GLB container: {e}")),
        gltf::Error::Deserialize(e) => K::Gltf(format!("JSON: {e}")),
        gltf::Error::Validation(v) => {
            let list: Vec<String> =
                v.iter().take(5).map(|(p, e)| format!("{}: {e}", p.as_str())).collect();
            K::Gltf(format!("validation: {}", list.join("; ")))
        }
        other => K::Gltf(other.to_string().replace('\n', " ")),
    }
}

struct Loader<'a> {
    doc: &'a gltf::Document,
    buffers: &'a [Vec<u8>],
    scene: LoadedScene,
    /// glTF mesh index → one MeshData per triangle primitive.
    mesh_cache: HashMap<usize, Vec<Arc<MeshData>>>,
    /// Index of the appended glTF default material, once needed.
    default_material: Option<u32>,
    texture_cache: HashMap<TexKey, u32>,
    /// Folder of the glTF file (relative medium grid files).
    dir: PathBuf,
    /// glTF mesh index → merged boundary mesh of a medium node.
    medium_mesh_cache: HashMap<usize, Arc<MeshData>>,
    /// How this file's emission is meant (Blender's exporter: radiometric).
    emissive_units: EmissiveUnits,
    /// What the file uses, for `brume info`.
    features: FileFeatures,
}
