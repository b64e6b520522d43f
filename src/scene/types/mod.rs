//! Plain data produced by the loaders (glTF, OBJ, scene files).
//!
//! Loaders know nothing about ECS or rendering: they turn a file into a [`LoadedScene`]
//! and `scene::spawn` turns that into entities. All colours here are *linear* RGB
//! (Rec.709 primaries); sRGB-encoded inputs are decoded by the loader.
//!
//! Layout: `meshes` has triangle meshes, analytic shapes, height maps and their
//! placements; `materials` the materials, texture slots, UV transforms and emission units;
//! `textures` the decoded textures; `lights` the punctual lights; `cameras` the cameras;
//! `media` the participating-media descriptions (`describe` their words-and-units
//! `Display`); `sky` the sky and sun descriptions; and
//! `loaded` the [`LoadedScene`] container with its diagnostics and merging.

mod cameras;
mod describe;
mod lights;
mod loaded;
mod materials;
mod media;
mod meshes;
mod render;
mod sky;
mod textures;

pub use cameras::{CameraDesc, Projection};
pub use describe::round_sig;
pub use lights::{Light, LightKind};
pub use loaded::{FileFeatures, LoadedScene, SceneFormat, SceneInfo};
pub use materials::{
    AlphaMode, BLENDER_GENERATOR_PREFIX, EmissiveUnits, Material, TextureRef, UvTransform,
    VolumeDesc, is_blender_generator,
};
pub use media::{BoundsDesc, CoefficientsDesc, DensityDesc, MediumDesc, PhaseDesc, SpectrumDesc};
pub use meshes::{HeightMap, MeshData, MeshInstance, ShapeInstance, ShapeKind};
pub use render::{Instancing, LightSampler};
pub use sky::{SkyDesc, SkyModelDesc, SunDesc, SunPosition};
pub use textures::{Filter, Texels, Texture, Wrap};
