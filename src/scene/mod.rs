//! Scene loading: files → plain data ([`LoadedScene`]).
//!
//! Owns the loaders for glTF 2.0 (`.gltf`, `.glb`), Wavefront OBJ/MTL (`.obj`) and TOML
//! scene files, the descriptions of participating media (scene-file `[[medium]]`, glTF node
//! extras, KHR_materials_volume, the `--fog` spec; see [`medium`] and [`fog_spec`]), the sky
//! and sun (scene-file `[sky]`/`[sun]`, glTF scene extras, CLI flags; see [`sky_spec`]), the
//! built-in meshes (box, quad), the procedural wood texture, and texture decoding/sampling.
//! It knows nothing about ECS, acceleration structures or rendering: `scene::spawn`
//! (elsewhere) turns a [`LoadedScene`] into entities.
//!
//! Every loader returns `Result<_, SceneError>`; malformed input is an error naming the
//! file, never a panic. Non-fatal problems go to `LoadedScene::info.warnings`.

mod types;
pub use types::*;

mod error;
pub use error::{SceneError, SceneErrorKind, UnknownKeyInfo};

pub mod fog_spec;
pub mod gltf;
pub mod heightmap;
pub mod medium;
pub mod obj;
pub mod params;
pub mod primitives;
pub mod procedural;
pub mod scene_file;
pub mod sky_spec;
pub mod tangents;
pub mod texture;

pub use self::gltf::load_gltf;
pub use fog_spec::parse_fog_spec;
pub use obj::load_obj;
pub use params::ParamError;
pub use scene_file::{SceneFile, load_scene_file, parse_scene_file, transform_from};
pub use sky_spec::{parse_sky_model, sky_from_flags, sun_from_flags};

use std::path::Path;

/// Loads a single asset, dispatching on the file extension (case-insensitive):
/// `.gltf` / `.glb` → [`load_gltf`], `.obj` → [`load_obj`]; anything else →
/// [`SceneErrorKind::UnknownFormat`]. (Scene files `.toml` go through [`load_scene_file`].)
pub fn load_asset(path: &Path) -> Result<LoadedScene, SceneError> {
    let ext =
        path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
    match ext.as_str() {
        "gltf" | "glb" => load_gltf(path),
        "obj" => load_obj(path),
        _ => Err(SceneError::new(path, SceneErrorKind::UnknownFormat(format!(".{ext}")))),
    }
}
