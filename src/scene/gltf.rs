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
//! - Missing NORMAL → flat normals (un-indexed), as the glTF spec requires. NORMAL present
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
//! - A missing image file is an error ([`SceneErrorKind::MissingTexture`]); an image that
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

use super::error::{SceneError, SceneErrorKind as K};
use super::medium::{
    medium_from_extras, merge_meshes, open_edge_count, stray_medium_keys, volume_absorption,
    volume_medium,
};
use super::primitives::{flatten_with_face_normals, smooth_normals};
use super::sky_spec::{sky_from_extras, stray_sky_keys};
use super::types::*;
use glam::{Mat4, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::{Mode, Semantic};
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Extensions this loader implements (or parses for later use).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_volume",
    "KHR_texture_transform",
    "EXT_mesh_gpu_instancing",
];

/// Required extensions without which the geometry itself cannot be read correctly.
const GEOMETRY_EXTENSIONS: &[&str] =
    &["KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_mesh_quantization"];

/// Deepest node hierarchy accepted (guards the recursive walk; real files are far below).
const MAX_NODE_DEPTH: usize = 512;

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
    // One warning per unsupported extension and file, whether it is only used or also
    // required (a required one must be listed in extensionsUsed too, but a file may forget).
    let required: Vec<&str> = doc.extensions_required().collect();
    let mut listed: Vec<&str> = doc.extensions_used().collect();
    for ext in &required {
        if !listed.contains(ext) {
            listed.push(ext);
        }
    }
    for ext in listed {
        if SUPPORTED_EXTENSIONS.contains(&ext) {
            info.extensions_supported.push(ext.to_string());
        } else if !info.extensions_unsupported.iter().any(|e| e == ext) {
            info.extensions_unsupported.push(ext.to_string());
            info.warnings.push(if required.contains(&ext) {
                format!("required glTF extension {ext} is not supported; rendering without it")
            } else {
                format!("glTF extension {ext} is not supported; ignored")
            });
        }
    }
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

/// Shortens data URIs for messages.
fn short_uri(uri: &str) -> String {
    if uri.starts_with("data:") {
        let end = uri.find(',').unwrap_or(uri.len()).min(40);
        format!("{}...", uri.get(..end).unwrap_or("data:"))
    } else {
        uri.to_string()
    }
}

/// Reads every buffer: the GLB BIN chunk, a base64 data URI or an external file.
fn load_buffers(
    doc: &gltf::Document,
    dir: &Path,
    blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>, K> {
    let mut blob = blob;
    let mut out = Vec::new();
    for b in doc.buffers() {
        let index = b.index();
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| K::MissingBuffer { index, uri: "<GLB BIN chunk>".into() })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    decode_data_uri(rest).ok_or_else(|| {
                        K::Gltf(format!("buffer {index}: malformed data URI {}", short_uri(uri)))
                    })?
                } else {
                    std::fs::read(dir.join(percent_decode(uri)))
                        .map_err(|_| K::MissingBuffer { index, uri: uri.to_string() })?
                }
            }
        };
        if data.len() < b.length() {
            return Err(K::Gltf(format!(
                "buffer {index}: {} bytes available but byteLength is {} (truncated file?)",
                data.len(),
                b.length()
            )));
        }
        out.push(data);
    }
    Ok(out)
}

/// Decodes the part of a data URI after `data:` (`[mediatype][;base64],payload`).
/// Only base64 payloads are accepted (glTF writes nothing else).
fn decode_data_uri(rest: &str) -> Option<Vec<u8>> {
    let (meta, payload) = rest.split_once(',')?;
    if !meta.ends_with(";base64") {
        return None;
    }
    base64_decode(payload)
}

/// Standard-alphabet base64 (RFC 4648 §4), padding optional, whitespace ignored.
pub(crate) fn base64_decode(s: &str) -> Option<Vec<u8>> {
    fn val(c: u8) -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    }
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0u32);
    for &c in s.as_bytes() {
        if c == b'=' {
            break;
        }
        if c.is_ascii_whitespace() {
            continue;
        }
        acc = (acc << 6) | val(c)?;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// URI percent-decoding (`%20` → space); invalid escapes are kept literally.
fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |k: usize| b.get(k).and_then(|&c| (c as char).to_digit(16));
        match (b.get(i), hex(i + 1), hex(i + 2)) {
            (Some(b'%'), Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (Some(&c), _, _) => {
                out.push(c);
                i += 1;
            }
            (None, _, _) => break,
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Sky and sun from the loaded scene's `extras` (see [`sky_from_extras`]).
fn scene_sky(
    out: &mut LoadedScene,
    scene: &gltf::Scene,
    extras: &serde_json::Value,
) -> Result<(), K> {
    let name = scene.name().unwrap_or("");
    let found = sky_from_extras(extras).map_err(|e| K::InvalidValue {
        key: format!("scenes[{}].extras.{}", scene.index(), e.key),
        message: format!("scene \"{name}\": {}", e.message),
    })?;
    match found {
        Some(found) => {
            out.sky = Some(found.sky);
            out.sun = found.sun;
            out.info
                .warnings
                .extend(found.warnings.into_iter().map(|w| format!("{w} (scene \"{name}\")")));
        }
        None => {
            let stray = stray_sky_keys(extras);
            if !stray.is_empty() {
                out.info.warnings.push(format!(
                    "scene \"{name}\": extras {} look like sky/sun keys but there is no \
                     sky_model; no sky or sun taken from them",
                    stray.join(", ")
                ));
            }
        }
    }
    Ok(())
}

/// Parses glTF `extras` into JSON (absent or unparsable → `None`).
fn parse_extras(extras: &gltf::json::Extras) -> Option<serde_json::Value> {
    extras.as_ref().and_then(|raw| serde_json::from_str(raw.get()).ok())
}

/// Key of a decoded texture: (image index, sRGB?, wrap s, wrap t, filter).
type TexKey = (usize, bool, u8, u8, u8);

/// A texture slot's UV set and KHR_texture_transform, as the file gives them.
struct SlotUv {
    texcoord: u32,
    transform: Option<UvTransform>,
}

impl SlotUv {
    /// From the glTF `textureInfo` fields: the extension's `texCoord` overrides the slot's.
    fn new(tex_coord: u32, tt: Option<gltf::texture::TextureTransform>) -> Self {
        match tt {
            None => SlotUv { texcoord: tex_coord, transform: None },
            Some(t) => SlotUv {
                texcoord: t.tex_coord().unwrap_or(tex_coord),
                transform: Some(UvTransform::from_offset_rotation_scale(
                    t.offset(),
                    t.rotation(),
                    t.scale(),
                )),
            },
        }
    }

    /// From a raw `KHR_texture_transform` object (the gltf crate types the extension only
    /// on plain `textureInfo`, not on `normalTextureInfo`). Missing fields take the
    /// extension's defaults; fields of the wrong type count as missing.
    fn from_json(tex_coord: u32, ext: Option<&serde_json::Value>) -> Self {
        let Some(e) = ext else { return SlotUv { texcoord: tex_coord, transform: None } };
        let pair = |k: &str, d: [f32; 2]| {
            e.get(k)
                .and_then(|v| v.as_array())
                .filter(|a| a.len() == 2)
                .and_then(|a| Some([a[0].as_f64()? as f32, a[1].as_f64()? as f32]))
                .unwrap_or(d)
        };
        let rotation = e.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32;
        SlotUv {
            texcoord: e.get("texCoord").and_then(|v| v.as_u64()).map_or(tex_coord, |t| t as u32),
            transform: Some(UvTransform::from_offset_rotation_scale(
                pair("offset", [0.0, 0.0]),
                rotation,
                pair("scale", [1.0, 1.0]),
            )),
        }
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

impl<'a> Loader<'a> {
    /// Bytes of a buffer view, bounds-checked.
    fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&'a [u8], K> {
        let buf = self
            .buffers
            .get(view.buffer().index())
            .ok_or_else(|| K::Gltf(format!("bufferView {}: no such buffer", view.index())))?;
        let end = view.offset().checked_add(view.length());
        end.and_then(|e| buf.get(view.offset()..e)).ok_or_else(|| {
            K::Gltf(format!(
                "bufferView {}: range {}+{} exceeds buffer {} ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                buf.len()
            ))
        })
    }

    /// Checks that `count` elements of `elem` bytes with `stride`, from `offset`, fit in
    /// `view` (and the view in its buffer), exactly as the gltf reader will slice them.
    fn check_range(
        &self,
        what: &str,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        elem: usize,
    ) -> Result<(), K> {
        let bytes = self.view_bytes(view)?;
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(K::Gltf(format!("{what}: byteStride {stride} < element size {elem}")));
        }
        let last = count.checked_sub(1).ok_or_else(|| K::Gltf(format!("{what}: count is 0")))?;
        let end = stride
            .checked_mul(last)
            .and_then(|x| x.checked_add(elem))
            .and_then(|x| x.checked_add(offset));
        match end {
            Some(e) if e <= bytes.len() => Ok(()),
            _ => Err(K::Gltf(format!(
                "{what}: {count} elements of {elem} bytes (stride {stride}, offset {offset}) \
                 exceed bufferView {} ({} bytes)",
                view.index(),
                bytes.len()
            ))),
        }
    }

    /// Validates an accessor before handing it to the gltf reader (which would panic or
    /// `unreachable!()` on bad data). Returns `Ok(false)` if it has no data at all.
    fn check_accessor(
        &self,
        acc: &gltf::Accessor,
        what: &str,
        types: &[DataType],
        dims: Dimensions,
    ) -> Result<bool, K> {
        let what = format!("{what} (accessor {})", acc.index());
        if !types.contains(&acc.data_type()) || acc.dimensions() != dims {
            return Err(K::Gltf(format!(
                "{what}: type {:?} {:?} not allowed here (expected {dims:?} of {types:?})",
                acc.dimensions(),
                acc.data_type()
            )));
        }
        let elem = acc.size();
        if acc.count() == 0 {
            return Err(K::Gltf(format!("{what}: count is 0")));
        }
        let mut has_data = false;
        if let Some(view) = acc.view() {
            self.check_range(&what, &view, acc.offset(), acc.count(), elem)?;
            has_data = true;
        }
        if let Some(sparse) = acc.sparse() {
            let n = sparse.count();
            let idx = sparse.indices();
            self.check_range(
                &format!("{what} sparse indices"),
                &idx.view(),
                idx.offset(),
                n,
                idx.index_type().size(),
            )?;
            let val = sparse.values();
            self.check_range(&format!("{what} sparse values"), &val.view(), val.offset(), n, elem)?;
            has_data = true;
        }
        Ok(has_data)
    }

    /// Reads the encoded bytes of every image that a material uses, then decodes them in
    /// parallel. Missing file → error; undecodable → `None` with a warning.
    fn decode_images(&mut self, dir: &Path) -> Result<Vec<Option<image::DynamicImage>>, K> {
        let json_images = &self.doc.as_json().images;
        let mut used = vec![false; json_images.len()];
        for m in self.doc.materials() {
            for tex in material_textures(&m) {
                if let Some(u) = used.get_mut(tex.source().index()) {
                    *u = true;
                }
            }
        }
        let mut encoded: Vec<Option<(String, Vec<u8>)>> = Vec::with_capacity(json_images.len());
        for (i, img) in json_images.iter().enumerate() {
            if !used.get(i).copied().unwrap_or(false) {
                encoded.push(None);
                continue;
            }
            // `Image::source()` unwraps these fields, so check them on the JSON first.
            let bytes = match (&img.uri, &img.buffer_view, &img.mime_type) {
                (_, Some(v), Some(_)) => {
                    let view = self.doc.views().nth(v.value()).ok_or_else(|| {
                        K::Gltf(format!("image {i}: no bufferView {}", v.value()))
                    })?;
                    (format!("image {i} (bufferView)"), self.view_bytes(&view)?.to_vec())
                }
                (Some(uri), None, _) => {
                    let data = if let Some(rest) = uri.strip_prefix("data:") {
                        decode_data_uri(rest).ok_or_else(|| {
                            K::Gltf(format!("image {i}: malformed data URI {}", short_uri(uri)))
                        })?
                    } else {
                        std::fs::read(dir.join(percent_decode(uri)))
                            .map_err(|_| K::MissingTexture { uri: uri.clone() })?
                    };
                    (short_uri(uri), data)
                }
                _ => {
                    return Err(K::Gltf(format!(
                        "image {i}: needs a uri, or a bufferView with a mimeType"
                    )));
                }
            };
            encoded.push(Some(bytes));
        }
        let decoded: Vec<Result<Option<image::DynamicImage>, String>> = encoded
            .par_iter()
            .map(|e| match e {
                None => Ok(None),
                Some((name, bytes)) => image::load_from_memory(bytes)
                    .map(Some)
                    .map_err(|err| format!("{name}: cannot decode ({err}); texture slot dropped")),
            })
            .collect();
        Ok(decoded
            .into_iter()
            .map(|r| {
                r.unwrap_or_else(|w| {
                    self.scene.info.warnings.push(w);
                    None
                })
            })
            .collect())
    }

    /// A material slot → texture table index (decoding once per image/colour-space/sampler).
    fn texture_slot(
        &mut self,
        images: &[Option<image::DynamicImage>],
        tex: gltf::Texture,
        uv: SlotUv,
        srgb: bool,
        slot: &str,
    ) -> Option<TextureRef> {
        let image_index = tex.source().index();
        let img = images.get(image_index)?.as_ref()?;
        let mut texcoord = uv.texcoord;
        if texcoord > 1 {
            self.scene.info.warnings.push(format!(
                "{slot} texture uses TEXCOORD_{texcoord}; only sets 0 and 1 are loaded, using 0"
            ));
            texcoord = 0;
        }
        if texcoord == 1 {
            self.features.uv1_slots += 1;
        }
        let mut transform = UvTransform::IDENTITY;
        if let Some(t) = uv.transform {
            self.features.texture_transforms += 1;
            if !t.row_u.iter().chain(&t.row_v).all(|c| c.is_finite()) {
                self.scene
                    .info
                    .warnings
                    .push(format!("{slot} texture: non-finite KHR_texture_transform; ignored"));
            } else {
                transform = t;
            }
        }
        let s = tex.sampler();
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        };
        let (ws, wt) = (wrap(s.wrap_s()), wrap(s.wrap_t()));
        let filter = match s.mag_filter() {
            Some(gltf::texture::MagFilter::Nearest) => Filter::Nearest,
            _ => Filter::Linear,
        };
        if ws != Wrap::Repeat || wt != Wrap::Repeat || filter != Filter::Linear {
            self.features.non_default_samplers += 1;
        }
        let key = (image_index, srgb, ws as u8, wt as u8, filter as u8);
        let index = match self.texture_cache.get(&key) {
            Some(&i) => i,
            None => {
                let name = tex
                    .source()
                    .name()
                    .map(str::to_string)
                    .or_else(|| {
                        self.doc
                            .as_json()
                            .images
                            .get(image_index)
                            .and_then(|j| j.uri.clone())
                            .map(|u| short_uri(&u))
                    })
                    .unwrap_or_else(|| format!("image{image_index}"));
                let mut t = Texture::from_image(name, img, srgb);
                t.wrap_s = ws;
                t.wrap_t = wt;
                t.filter = filter;
                let i = self.scene.textures.len() as u32;
                self.scene.textures.push(t);
                self.texture_cache.insert(key, i);
                i
            }
        };
        Some(TextureRef { texture: index, texcoord, transform })
    }

    fn load_materials(&mut self, images: &[Option<image::DynamicImage>]) {
        for m in self.doc.materials() {
            let pbr = m.pbr_metallic_roughness();
            let name = m
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("material{}", m.index().unwrap_or(0)));
            let mut mat = Material { name: name.clone(), ..Default::default() };
            mat.base_color = pbr.base_color_factor();
            mat.metallic = pbr.metallic_factor();
            mat.roughness = pbr.roughness_factor();
            if let Some(t) = pbr.base_color_texture() {
                let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                mat.base_color_texture =
                    self.texture_slot(images, t.texture(), uv, true, &format!("{name}: baseColor"));
            }
            if let Some(t) = pbr.metallic_roughness_texture() {
                let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                mat.metallic_roughness_texture = self.texture_slot(
                    images,
                    t.texture(),
                    uv,
                    false,
                    &format!("{name}: metallicRoughness"),
                );
            }
            if let Some(t) = m.normal_texture() {
                mat.normal_scale = t.scale();
                let uv =
                    SlotUv::from_json(t.tex_coord(), t.extension_value("KHR_texture_transform"));
                mat.normal_texture =
                    self.texture_slot(images, t.texture(), uv, false, &format!("{name}: normal"));
            }
            let strength = m.emissive_strength().unwrap_or(1.0);
            mat.emissive = m.emissive_factor().map(|c| c * strength);
            mat.emissive_units = self.emissive_units;
            if let Some(t) = m.emissive_texture() {
                let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                mat.emissive_texture =
                    self.texture_slot(images, t.texture(), uv, true, &format!("{name}: emissive"));
            }
            mat.alpha_mode = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask(m.alpha_cutoff().unwrap_or(0.5)),
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            };
            mat.double_sided = m.double_sided();
            mat.cull_back_face = true;
            if let Some(s) = m.specular() {
                mat.specular_factor = s.specular_factor();
                mat.specular_color = s.specular_color_factor();
                // KHR_materials_specular: strength in the alpha channel (linear), F0 colour
                // in RGB (sRGB-encoded).
                if let Some(t) = s.specular_texture() {
                    let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                    mat.specular_texture = self.texture_slot(
                        images,
                        t.texture(),
                        uv,
                        false,
                        &format!("{name}: specular"),
                    );
                }
                if let Some(t) = s.specular_color_texture() {
                    let uv = SlotUv::new(t.tex_coord(), t.texture_transform());
                    mat.specular_color_texture = self.texture_slot(
                        images,
                        t.texture(),
                        uv,
                        true,
                        &format!("{name}: specularColor"),
                    );
                }
            }
            mat.ior = m.ior().unwrap_or(1.5);
            mat.transmission = m.transmission().map(|t| t.transmission_factor()).unwrap_or(0.0);
            mat.unlit = m.unlit();
            mat.volume = m.volume().map(|v| VolumeDesc {
                thickness: v.thickness_factor(),
                attenuation_distance: v.attenuation_distance(),
                attenuation_color: v.attenuation_color(),
            });
            sanitize_material(&mut mat, &mut self.scene.info.warnings);
            self.scene.materials.push(mat);
        }
    }

    fn default_material(&mut self) -> u32 {
        *self.default_material.get_or_insert_with(|| {
            // The glTF default material is single-sided, so its back faces are culled too.
            self.scene.materials.push(Material { cull_back_face: true, ..Material::default() });
            (self.scene.materials.len() - 1) as u32
        })
    }

    fn walk(&mut self, node: gltf::Node, parent: Mat4, stack: &mut Vec<usize>) -> Result<(), K> {
        if stack.contains(&node.index()) {
            return Err(K::Gltf(format!("node {} is its own ancestor (cycle)", node.index())));
        }
        if stack.len() >= MAX_NODE_DEPTH {
            return Err(K::Gltf(format!("node hierarchy deeper than {MAX_NODE_DEPTH}")));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(K::InvalidValue {
                key: format!("nodes[{}].transform", node.index()),
                message: "non-finite transform".into(),
            });
        }
        let node_name =
            node.name().map(str::to_string).unwrap_or_else(|| format!("node{}", node.index()));

        if let Some(mesh) = node.mesh() {
            let prims = self.mesh(&mesh)?;
            let extras = parse_extras(node.extras());
            let transforms: Vec<Mat4> = match self.gpu_instances(&node)? {
                Some(locals) => {
                    self.features.gpu_instanced_nodes += 1;
                    locals.into_iter().map(|m| world * m).collect()
                }
                None => vec![world],
            };
            let is_medium = match &extras {
                Some(ex) => self.medium_node(&node, &node_name, &mesh, &prims, ex, &transforms)?,
                None => false,
            };
            if !is_medium {
                let volumes = self.volume_interiors(&prims);
                for t in transforms {
                    for m in &prims {
                        self.scene.meshes.push(MeshInstance {
                            mesh: Arc::clone(m),
                            transform: t,
                            node_name: node_name.clone(),
                            extras: extras.clone(),
                        });
                    }
                    for (m, sigma_a, name) in &volumes {
                        self.scene.media.push(volume_medium(
                            format!("{node_name}: {name} (KHR_materials_volume)"),
                            *sigma_a,
                            Arc::clone(m),
                            t,
                        ));
                    }
                }
            }
        }
        if node.mesh().is_none()
            && parse_extras(node.extras()).is_some_and(|e| e.get("participating_medium").is_some())
        {
            self.scene.info.warnings.push(format!(
                "node \"{node_name}\" has participating_medium in its extras but no mesh to \
                 bound it; ignored"
            ));
        }
        if let Some(cam) = node.camera() {
            let key = format!("cameras[{}]", cam.index());
            let projection = match cam.projection() {
                gltf::camera::Projection::Perspective(p) => {
                    let yfov = p.yfov();
                    if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                        return Err(K::InvalidValue {
                            key: format!("{key}.yfov"),
                            message: format!("{yfov} not in (0, π)"),
                        });
                    }
                    let aspect = p.aspect_ratio().filter(|a| a.is_finite() && *a > 0.0);
                    Projection::Perspective { yfov, aspect }
                }
                gltf::camera::Projection::Orthographic(o) => {
                    let (xmag, ymag) = (o.xmag(), o.ymag());
                    if !(xmag.is_finite() && ymag.is_finite() && xmag != 0.0 && ymag != 0.0) {
                        return Err(K::InvalidValue {
                            key: format!("{key}.orthographic"),
                            message: format!(
                                "xmag {xmag}, ymag {ymag} must be finite and non-zero"
                            ),
                        });
                    }
                    Projection::Orthographic { xmag: xmag.abs(), ymag: ymag.abs() }
                }
            };
            let (_, rot, trans) = world.to_scale_rotation_translation();
            let rot = if rot.is_finite() { rot.normalize() } else { glam::Quat::IDENTITY };
            self.scene.cameras.push(CameraDesc {
                name: cam.name().map(str::to_string).unwrap_or_else(|| node_name.clone()),
                projection,
                transform: Mat4::from_rotation_translation(rot, trans),
            });
        }
        if let Some(light) = node.light() {
            self.light(&light, world, &node_name)?;
        }
        stack.push(node.index());
        for child in node.children() {
            self.walk(child, world, stack)?;
        }
        stack.pop();
        Ok(())
    }

    /// A mesh node with a `participating_medium` extras key: pushes one medium per placement
    /// and returns `true` (the node is not drawn). `false` for an ordinary node (with a
    /// warning when it has medium-like keys but no `participating_medium`).
    fn medium_node(
        &mut self,
        node: &gltf::Node,
        node_name: &str,
        mesh: &gltf::Mesh,
        prims: &[Arc<MeshData>],
        extras: &serde_json::Value,
        transforms: &[Mat4],
    ) -> Result<bool, K> {
        let key = |k: &str| format!("nodes[{}].extras.{k}", node.index());
        let dir = self.dir.clone();
        let found = medium_from_extras(extras, |f| dir.join(f)).map_err(|e| K::InvalidValue {
            key: key(&e.key),
            message: format!("node \"{node_name}\": {}", e.message),
        })?;
        let Some((parts, unknown)) = found else {
            let stray = stray_medium_keys(extras);
            if !stray.is_empty() {
                self.scene.info.warnings.push(format!(
                    "node \"{node_name}\": extras {} look like medium keys but there is no \
                     participating_medium; drawn as a surface",
                    stray.join(", ")
                ));
            }
            return Ok(false);
        };
        let boundary = match self.medium_mesh_cache.get(&mesh.index()) {
            Some(m) => Arc::clone(m),
            None => {
                let name = mesh.name().unwrap_or(node_name);
                let m = merge_meshes(name, prims).ok_or_else(|| K::InvalidValue {
                    key: format!("nodes[{}].mesh", node.index()),
                    message: format!(
                        "node \"{node_name}\" is a participating medium but its mesh has no \
                         triangles to bound it"
                    ),
                })?;
                let open = open_edge_count(&m);
                if open > 0 {
                    self.scene.info.warnings.push(format!(
                        "node \"{node_name}\": medium boundary mesh is not closed ({open} open \
                         edges); inside/outside may be wrong"
                    ));
                }
                self.medium_mesh_cache.insert(mesh.index(), Arc::clone(&m));
                m
            }
        };
        if let DensityDesc::GridFile(f) = &parts.density
            && !f.is_file()
        {
            return Err(K::InvalidValue {
                key: key("grid_file"),
                message: format!("node \"{node_name}\": grid file {} does not exist", f.display()),
            });
        }
        for &t in transforms {
            self.scene.media.push(parts.clone().into_desc(
                node_name.to_string(),
                BoundsDesc::Mesh { mesh: Arc::clone(&boundary), transform: t },
            ));
        }
        let kind = extras.get("participating_medium").and_then(|v| v.as_str()).unwrap_or("?");
        self.scene.info.warnings.push(format!(
            "node \"{node_name}\" became a participating medium ({kind}, from its extras); \
             its mesh is the medium boundary and is not drawn"
        ));
        if !unknown.is_empty() {
            self.scene.info.warnings.push(format!(
                "node \"{node_name}\": extras {} are not medium keys; ignored",
                unknown.join(", ")
            ));
        }
        Ok(true)
    }

    /// The primitives whose material has transmission > 0 and an absorbing
    /// KHR_materials_volume: (mesh, σ_a RGB m⁻¹, material name). Fixes go to the warnings.
    fn volume_interiors(
        &mut self,
        prims: &[Arc<MeshData>],
    ) -> Vec<(Arc<MeshData>, [f32; 3], String)> {
        let mut out = Vec::new();
        for m in prims {
            let Some(mat) = self.scene.materials.get(m.material as usize) else { continue };
            let Some(volume) = mat.volume.filter(|_| mat.transmission > 0.0) else { continue };
            let name = mat.name.clone();
            let (sigma_a, notes) = volume_absorption(&volume);
            for n in notes {
                self.scene
                    .info
                    .warnings
                    .push(format!("material \"{name}\": KHR_materials_volume {n}"));
            }
            if let Some(s) = sigma_a {
                out.push((Arc::clone(m), s, name));
            }
        }
        out
    }

    /// EXT_mesh_gpu_instancing: per-instance local transforms (T · R · S), if the node has
    /// the extension with float attributes.
    fn gpu_instances(&mut self, node: &gltf::Node) -> Result<Option<Vec<Mat4>>, K> {
        let Some(ext) = node.extension_value("EXT_mesh_gpu_instancing") else {
            return Ok(None);
        };
        let what = format!("node {} EXT_mesh_gpu_instancing", node.index());
        let attrs = ext.get("attributes").and_then(|a| a.as_object());
        let accessor = |name: &str| -> Result<Option<gltf::Accessor<'a>>, K> {
            match attrs.and_then(|a| a.get(name)) {
                None => Ok(None),
                Some(v) => {
                    let i = v
                        .as_u64()
                        .ok_or_else(|| K::Gltf(format!("{what}: {name} is not an index")))?;
                    self.doc.accessors().nth(i as usize).map(Some).ok_or_else(|| {
                        K::Gltf(format!("{what}: {name} accessor {i} does not exist"))
                    })
                }
            }
        };
        let (t, r, s) = (accessor("TRANSLATION")?, accessor("ROTATION")?, accessor("SCALE")?);
        if [&t, &r, &s].iter().any(|a| a.as_ref().is_some_and(|a| a.data_type() != DataType::F32)) {
            self.scene
                .info
                .warnings
                .push(format!("{what}: quantized attributes not supported; instancing ignored"));
            return Ok(None);
        }
        let buffers = self.buffers;
        let get = |b: gltf::Buffer<'a>| buffers.get(b.index()).map(Vec::as_slice);
        let mut count: Option<usize> = None;
        let mut read3 =
            |acc: &Option<gltf::Accessor<'a>>, name: &str| -> Result<Option<Vec<Vec3>>, K> {
                let Some(acc) = acc else { return Ok(None) };
                if !self.check_accessor(
                    acc,
                    &format!("{what} {name}"),
                    &[DataType::F32],
                    Dimensions::Vec3,
                )? {
                    return Ok(None);
                }
                let v: Vec<Vec3> = gltf::accessor::Iter::<[f32; 3]>::new(acc.clone(), get)
                    .map(|it| it.map(Vec3::from_array).collect())
                    .unwrap_or_default();
                count = Some(count.unwrap_or(v.len()).min(v.len()));
                Ok(Some(v))
            };
        let tr = read3(&t, "TRANSLATION")?;
        let sc = read3(&s, "SCALE")?;
        let mut rot: Option<Vec<glam::Quat>> = None;
        if let Some(acc) = &r {
            if self.check_accessor(
                acc,
                &format!("{what} ROTATION"),
                &[DataType::F32],
                Dimensions::Vec4,
            )? {
                let v: Vec<glam::Quat> = gltf::accessor::Iter::<[f32; 4]>::new(acc.clone(), get)
                    .map(|it| it.map(glam::Quat::from_array).collect())
                    .unwrap_or_default();
                count = Some(count.unwrap_or(v.len()).min(v.len()));
                rot = Some(v);
            }
        }
        let Some(n) = count else { return Ok(None) };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let t = tr.as_ref().and_then(|v| v.get(i)).copied().unwrap_or(Vec3::ZERO);
            let s = sc.as_ref().and_then(|v| v.get(i)).copied().unwrap_or(Vec3::ONE);
            let q = rot.as_ref().and_then(|v| v.get(i)).copied().unwrap_or(glam::Quat::IDENTITY);
            let m = Mat4::from_scale_rotation_translation(s, q.normalize(), t);
            if !m.is_finite() {
                return Err(K::InvalidValue {
                    key: format!("{what} instance {i}"),
                    message: "non-finite transform".into(),
                });
            }
            out.push(m);
        }
        Ok(Some(out))
    }

    fn light(
        &mut self,
        light: &gltf::khr_lights_punctual::Light,
        world: Mat4,
        node_name: &str,
    ) -> Result<(), K> {
        use gltf::khr_lights_punctual::Kind;
        let key = format!("KHR_lights_punctual.lights[{}]", light.index());
        let intensity = light.intensity();
        if !(intensity.is_finite() && intensity >= 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.intensity"),
                message: format!("{intensity} must be finite and ≥ 0"),
            });
        }
        let color = light.color();
        if !color.iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.color"),
                message: format!("{color:?} must be finite and ≥ 0"),
            });
        }
        let kind = match light.kind() {
            Kind::Directional => LightKind::Directional { illuminance: intensity },
            Kind::Point => LightKind::Point { intensity },
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                let half_pi = std::f32::consts::FRAC_PI_2;
                if !(inner_cone_angle >= 0.0
                    && inner_cone_angle < outer_cone_angle
                    && outer_cone_angle <= half_pi + 1e-6)
                {
                    return Err(K::InvalidValue {
                        key: format!("{key}.spot"),
                        message: format!(
                            "need 0 ≤ inner ({inner_cone_angle}) < outer ({outer_cone_angle}) ≤ π/2"
                        ),
                    });
                }
                LightKind::Spot {
                    intensity,
                    inner_cone: inner_cone_angle,
                    outer_cone: outer_cone_angle.min(half_pi),
                }
            }
        };
        let range = light.range().filter(|r| r.is_finite() && *r > 0.0);
        self.scene.lights.push(Light {
            name: light.name().map(str::to_string).unwrap_or_else(|| node_name.to_string()),
            kind,
            color,
            position: world.transform_point3(Vec3::ZERO),
            direction: world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
            range,
        });
        Ok(())
    }

    /// All triangle primitives of a glTF mesh, loaded once and shared.
    fn mesh(&mut self, mesh: &gltf::Mesh) -> Result<Vec<Arc<MeshData>>, K> {
        if let Some(v) = self.mesh_cache.get(&mesh.index()) {
            return Ok(v.clone());
        }
        let base =
            mesh.name().map(str::to_string).unwrap_or_else(|| format!("mesh{}", mesh.index()));
        let count = mesh.primitives().len();
        let mut out = Vec::new();
        for prim in mesh.primitives() {
            let name = if count > 1 { format!("{base}#{}", prim.index()) } else { base.clone() };
            if let Some(m) = self.primitive(&prim, name)? {
                out.push(Arc::new(m));
            }
        }
        self.mesh_cache.insert(mesh.index(), out.clone());
        Ok(out)
    }

    fn primitive(&mut self, prim: &gltf::Primitive, name: String) -> Result<Option<MeshData>, K> {
        let mode = prim.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            self.scene.info.warnings.push(format!(
                "mesh \"{name}\": {mode:?} primitive skipped (only triangles are rendered)"
            ));
            return Ok(None);
        }
        let Some(pos_acc) = prim.get(&Semantic::Positions) else {
            self.scene
                .info
                .warnings
                .push(format!("mesh \"{name}\": primitive without POSITION skipped"));
            return Ok(None);
        };
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));

        // Positions.
        if !self.check_accessor(
            &pos_acc,
            &format!("mesh \"{name}\" POSITION"),
            &[DataType::F32],
            Dimensions::Vec3,
        )? {
            self.scene
                .info
                .warnings
                .push(format!("mesh \"{name}\": POSITION has no data; skipped"));
            return Ok(None);
        }
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| K::Gltf(format!("mesh \"{name}\": POSITION unreadable")))?
            .map(Vec3::from_array)
            .collect();
        let n = positions.len();
        if n != pos_acc.count() {
            return Err(K::Gltf(format!(
                "mesh \"{name}\": POSITION yielded {n} of {} vertices",
                pos_acc.count()
            )));
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(K::NonFiniteVertex { mesh: name, index: i });
        }

        // Indices (validated against the vertex count before any use).
        let raw: Vec<u32> = match prim.indices() {
            Some(acc) => {
                self.check_accessor(
                    &acc,
                    &format!("mesh \"{name}\" indices"),
                    &[DataType::U8, DataType::U16, DataType::U32],
                    Dimensions::Scalar,
                )?;
                reader
                    .read_indices()
                    .ok_or_else(|| K::Gltf(format!("mesh \"{name}\": indices unreadable")))?
                    .into_u32()
                    .collect()
            }
            None => (0..n as u32).collect(),
        };
        if let Some(&bad) = raw.iter().find(|&&i| i as usize >= n) {
            return Err(K::IndexOutOfRange { mesh: name, index: bad as i64, len: n });
        }
        let indices = triangulate(mode, &raw);
        if mode == Mode::Triangles && !raw.len().is_multiple_of(3) {
            self.scene
                .info
                .warnings
                .push(format!("mesh \"{name}\": {} trailing indices ignored", raw.len() % 3));
        }

        // Optional attributes.
        let mut normals = Vec::new();
        if let Some(acc) = prim.get(&Semantic::Normals) {
            if self.check_accessor(
                &acc,
                &format!("mesh \"{name}\" NORMAL"),
                &[DataType::F32],
                Dimensions::Vec3,
            )? {
                normals = reader
                    .read_normals()
                    .map(|it| it.map(Vec3::from_array).collect())
                    .unwrap_or_default();
                if normals.len() != n {
                    return Err(K::Gltf(format!(
                        "mesh \"{name}\": NORMAL has {} entries for {n} vertices",
                        normals.len()
                    )));
                }
            }
        }
        let uvs = self.uv_set(prim, 0, &name, n)?;
        let uvs1 = self.uv_set(prim, 1, &name, n)?;
        let colors = self.vertex_colors(prim, &name, n)?;
        let mut tangents: Vec<Vec4> = Vec::new();
        if let Some(acc) = prim.get(&Semantic::Tangents) {
            if self.check_accessor(
                &acc,
                &format!("mesh \"{name}\" TANGENT"),
                &[DataType::F32],
                Dimensions::Vec4,
            )? {
                tangents = reader
                    .read_tangents()
                    .map(|it| it.map(Vec4::from_array).collect())
                    .unwrap_or_default();
                if tangents.len() != n || tangents.iter().any(|t| !t.is_finite()) {
                    self.scene
                        .info
                        .warnings
                        .push(format!("mesh \"{name}\": invalid TANGENT data dropped"));
                    tangents.clear();
                }
            }
        }

        let material = match prim.material().index() {
            Some(i) if i < self.scene.materials.len() => i as u32,
            _ => self.default_material(),
        };
        if !uvs1.is_empty() {
            self.features.uv1_primitives += 1;
        }
        if !colors.is_empty() {
            self.features.vertex_color_primitives += 1;
        }
        let mut m = MeshData {
            name,
            positions,
            normals: Vec::new(),
            uvs,
            uvs1,
            colors,
            tangents,
            indices,
            material,
        };
        if normals.is_empty() {
            flatten_with_face_normals(&mut m);
        } else {
            let ok = normals.iter().all(|v| v.is_finite() && v.length_squared() > 1e-12);
            if ok {
                m.normals = normals.into_iter().map(|v| v.normalize()).collect();
            } else {
                self.scene
                    .info
                    .warnings
                    .push(format!("mesh \"{}\": non-finite or zero normals; regenerated", m.name));
                m.normals = smooth_normals(&m.positions, &m.indices);
            }
        }
        if m.indices.is_empty() {
            self.scene.info.warnings.push(format!("mesh \"{}\": no triangles; skipped", m.name));
            return Ok(None);
        }
        // Normal map without tangents: MikkTSpace from the normal texture's UV set.
        let normal_set = self
            .scene
            .materials
            .get(m.material as usize)
            .and_then(|mat| mat.normal_texture)
            .map(|t| t.texcoord);
        if let Some(set) = normal_set
            && m.tangents.is_empty()
        {
            if super::tangents::generate_tangents(&mut m, set) {
                self.features.generated_tangents += 1;
            } else {
                self.scene.info.warnings.push(format!(
                    "mesh \"{}\": normal map but no TANGENT, and no MikkTSpace tangents could \
                     be made (no TEXCOORD_{set}?); the UV gradient is used instead",
                    m.name
                ));
            }
        }
        Ok(Some(m))
    }

    /// TEXCOORD_`set` of a primitive (float, or normalised u8/u16), or empty when absent.
    fn uv_set(
        &mut self,
        prim: &gltf::Primitive,
        set: u32,
        name: &str,
        n: usize,
    ) -> Result<Vec<Vec2>, K> {
        let attr = format!("TEXCOORD_{set}");
        let Some(acc) = prim.get(&Semantic::TexCoords(set)) else { return Ok(Vec::new()) };
        if !self.check_accessor(
            &acc,
            &format!("mesh \"{name}\" {attr}"),
            &[DataType::F32, DataType::U8, DataType::U16],
            Dimensions::Vec2,
        )? {
            return Ok(Vec::new());
        }
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let uvs: Vec<Vec2> = reader
            .read_tex_coords(set)
            .map(|t| t.into_f32().map(Vec2::from_array).collect())
            .unwrap_or_default();
        if uvs.len() != n {
            return Err(K::Gltf(format!(
                "mesh \"{name}\": {attr} has {} entries for {n} vertices",
                uvs.len()
            )));
        }
        if let Some(i) = uvs.iter().position(|uv| !uv.is_finite()) {
            return Err(K::NonFiniteAttribute {
                mesh: name.to_string(),
                attribute: attr,
                index: i,
            });
        }
        Ok(uvs)
    }

    /// COLOR_0 (RGB or RGBA; float, normalised u8 or u16) as linear RGBA, or empty.
    fn vertex_colors(
        &mut self,
        prim: &gltf::Primitive,
        name: &str,
        n: usize,
    ) -> Result<Vec<Vec4>, K> {
        let Some(acc) = prim.get(&Semantic::Colors(0)) else { return Ok(Vec::new()) };
        let dims =
            if acc.dimensions() == Dimensions::Vec3 { Dimensions::Vec3 } else { Dimensions::Vec4 };
        if !self.check_accessor(
            &acc,
            &format!("mesh \"{name}\" COLOR_0"),
            &[DataType::F32, DataType::U8, DataType::U16],
            dims,
        )? {
            return Ok(Vec::new());
        }
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let colors: Vec<Vec4> = reader
            .read_colors(0)
            .map(|c| c.into_rgba_f32().map(Vec4::from_array).collect())
            .unwrap_or_default();
        if colors.len() != n {
            return Err(K::Gltf(format!(
                "mesh \"{name}\": COLOR_0 has {} entries for {n} vertices",
                colors.len()
            )));
        }
        if let Some(i) = colors.iter().position(|c| !c.is_finite()) {
            return Err(K::NonFiniteAttribute {
                mesh: name.to_string(),
                attribute: "COLOR_0".into(),
                index: i,
            });
        }
        // glTF colours are in [0, 1]; clamp what a careless writer puts outside.
        Ok(colors.into_iter().map(|c| c.clamp(Vec4::ZERO, Vec4::ONE)).collect())
    }

    /// Counts the materials' features and files the summary in the scene info.
    fn finish_features(&mut self, path: &Path) {
        let f = &mut self.features;
        for m in &self.scene.materials {
            f.blend_materials += (m.alpha_mode == AlphaMode::Blend) as usize;
            f.mask_materials += matches!(m.alpha_mode, AlphaMode::Mask(_)) as usize;
            f.double_sided_materials += m.double_sided as usize;
            f.unlit_materials += m.unlit as usize;
            f.emissive_materials += m.emissive.iter().any(|&c| c > 0.0) as usize;
        }
        f.placements = self.scene.meshes.len();
        f.cameras = self.scene.cameras.len();
        f.lights = self.scene.lights.len();
        self.scene.info.features.push((path.to_path_buf(), std::mem::take(f)));
    }
}

/// Converts an index list of `mode` to a triangle list (glTF 2.0 §3.7.2.1 orderings).
fn triangulate(mode: Mode, idx: &[u32]) -> Vec<u32> {
    let mut out = Vec::new();
    match mode {
        Mode::TriangleStrip => {
            // p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
            for (i, w) in idx.windows(3).enumerate() {
                if i % 2 == 0 {
                    out.extend_from_slice(&[w[0], w[1], w[2]]);
                } else {
                    out.extend_from_slice(&[w[0], w[2], w[1]]);
                }
            }
        }
        Mode::TriangleFan => {
            // p_i = {v_{i+1}, v_{i+2}, v_0}
            if let Some(&first) = idx.first() {
                for w in idx.get(1..).unwrap_or(&[]).windows(2) {
                    out.extend_from_slice(&[w[0], w[1], first]);
                }
            }
        }
        _ => {
            let whole = idx.len() / 3 * 3;
            out.extend_from_slice(idx.get(..whole).unwrap_or(&[]));
        }
    }
    out
}

/// Every texture a material references in the slots we load.
fn material_textures<'a>(m: &gltf::Material<'a>) -> Vec<gltf::Texture<'a>> {
    let pbr = m.pbr_metallic_roughness();
    let mut v = Vec::new();
    if let Some(t) = pbr.base_color_texture() {
        v.push(t.texture());
    }
    if let Some(t) = pbr.metallic_roughness_texture() {
        v.push(t.texture());
    }
    if let Some(t) = m.normal_texture() {
        v.push(t.texture());
    }
    if let Some(t) = m.emissive_texture() {
        v.push(t.texture());
    }
    if let Some(s) = m.specular() {
        v.extend(s.specular_texture().map(|t| t.texture()));
        v.extend(s.specular_color_texture().map(|t| t.texture()));
    }
    v
}

/// Clamps material factors to their valid ranges (non-finite → glTF default), with a
/// warning per fix: recoverable, so not an error (style §E).
fn sanitize_material(m: &mut Material, warnings: &mut Vec<String>) {
    let mut fix = |what: &str, v: &mut f32, lo: f32, hi: f32, default: f32| {
        let new = if v.is_finite() { v.clamp(lo, hi) } else { default };
        if new != *v {
            warnings
                .push(format!("material \"{}\": {what} {} out of range; using {new}", m.name, v));
            *v = new;
        }
    };
    for c in &mut m.base_color {
        fix("baseColorFactor", c, 0.0, 1.0, 1.0);
    }
    fix("metallicFactor", &mut m.metallic, 0.0, 1.0, 1.0);
    fix("roughnessFactor", &mut m.roughness, 0.0, 1.0, 1.0);
    for c in &mut m.emissive {
        fix("emissive", c, 0.0, f32::MAX, 0.0);
    }
    fix("specularFactor", &mut m.specular_factor, 0.0, 1.0, 1.0);
    for c in &mut m.specular_color {
        fix("specularColorFactor", c, 0.0, f32::MAX, 1.0);
    }
    fix("ior", &mut m.ior, 1.0, 10.0, 1.5);
    fix("transmissionFactor", &mut m.transmission, 0.0, 1.0, 0.0);
    fix("normalTexture.scale", &mut m.normal_scale, -f32::MAX, f32::MAX, 1.0);
    if let AlphaMode::Mask(c) = &mut m.alpha_mode {
        fix("alphaCutoff", c, 0.0, 1.0, 0.5);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trip() {
        assert_eq!(base64_decode("TWFu").as_deref(), Some(&b"Man"[..]), "no padding");
        assert_eq!(base64_decode("TWE=").as_deref(), Some(&b"Ma"[..]), "one pad");
        assert_eq!(base64_decode("TQ==").as_deref(), Some(&b"M"[..]), "two pads");
        assert_eq!(base64_decode("T*Q="), None, "bad char");
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("Normal%20Map.png"), "Normal Map.png", "space");
        assert_eq!(percent_decode("a%2"), "a%2", "truncated escape kept");
        assert_eq!(percent_decode("100%zz"), "100%zz", "invalid escape kept");
    }

    #[test]
    fn strip_and_fan_triangulation() {
        let idx = [0, 1, 2, 3, 4];
        assert_eq!(
            triangulate(Mode::TriangleStrip, &idx),
            vec![0, 1, 2, 1, 3, 2, 2, 3, 4],
            "strip"
        );
        assert_eq!(triangulate(Mode::TriangleFan, &idx), vec![1, 2, 0, 2, 3, 0, 3, 4, 0], "fan");
        assert_eq!(triangulate(Mode::Triangles, &idx), vec![0, 1, 2], "list, trailing dropped");
        assert!(triangulate(Mode::TriangleFan, &[]).is_empty(), "empty fan");
        assert!(triangulate(Mode::TriangleStrip, &[0, 1]).is_empty(), "short strip");
    }
}
