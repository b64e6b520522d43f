//! Images (read, decoded in parallel) and texture slots (UV set, KHR_texture_transform,
//! sampler) → the scene's texture table.

use super::Loader;
use super::buffers::{decode_data_uri, percent_decode, short_uri};
use crate::scene::error::SceneErrorKind as K;
use crate::scene::types::*;
use rayon::prelude::*;
use std::path::Path;

/// Key of a decoded texture: (image index, sRGB?, wrap s, wrap t, filter).
pub(super) type TexKey = (usize, bool, u8, u8, u8);

/// A texture slot's UV set and KHR_texture_transform, as the file gives them.
pub(super) struct SlotUv {
    texcoord: u32,
    transform: Option<UvTransform>,
}

impl SlotUv {
    /// From the glTF `textureInfo` fields: the extension's `texCoord` overrides the slot's.
    pub(super) fn new(tex_coord: u32, tt: Option<gltf::texture::TextureTransform>) -> Self {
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
    pub(super) fn from_json(tex_coord: u32, ext: Option<&serde_json::Value>) -> Self {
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

impl Loader<'_> {
    /// Reads the encoded bytes of every image that a material uses, then decodes them in
    /// parallel. Missing file → error; undecodable → `None` with a warning.
    pub(super) fn decode_images(
        &mut self,
        dir: &Path,
    ) -> Result<Vec<Option<image::DynamicImage>>, K> {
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
                        let p = dir.join(percent_decode(uri));
                        std::fs::read(&p)
                            .map_err(|e| crate::scene::error::missing_texture(uri, &p, &e))?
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
    pub(super) fn texture_slot(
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
