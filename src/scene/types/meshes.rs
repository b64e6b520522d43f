//! Triangle meshes, analytic shapes, height maps and their placements.

use glam::{Mat4, Vec2, Vec3, Vec4};
use std::sync::Arc;

/// Triangle mesh in its local space. Shared (`Arc`) so instances do not copy vertex data.
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    /// Name from the file (mesh name, OBJ object), for `brume info` and errors.
    pub name: String,
    /// Vertex positions, local space, metres (finite: loaders reject NaN/Inf).
    pub positions: Vec<Vec3>,
    /// Per-vertex unit normals, same length as `positions`, or empty: flat shading by the
    /// geometric normal (a glTF primitive without NORMAL).
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates set 0 (empty when absent).
    pub uvs: Vec<Vec2>,
    /// Per-vertex texture coordinates set 1 (glTF TEXCOORD_1; empty when absent).
    pub uvs1: Vec<Vec2>,
    /// Per-vertex linear RGBA colour (glTF COLOR_0), multiplying the base colour; empty
    /// when absent (= white).
    pub colors: Vec<Vec4>,
    /// Per-vertex tangents (xyz unit, w = handedness ±1); empty when absent.
    pub tangents: Vec<Vec4>,
    /// Triangle list, 3 indices per triangle, each `< positions.len()` (validated).
    pub indices: Vec<u32>,
    /// Index into [`LoadedScene::materials`](super::LoadedScene::materials).
    pub material: u32,
}

impl MeshData {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// One placement of a mesh in the world.
#[derive(Clone, Debug)]
pub struct MeshInstance {
    /// The shared mesh.
    pub mesh: Arc<MeshData>,
    /// Local → world transform (may contain negative scale; determinant < 0 flips winding).
    pub transform: Mat4,
    /// Node name (for info and medium-from-extras lookups).
    pub node_name: String,
    /// Raw glTF node `extras` as JSON, if any (Blender Custom Properties).
    pub extras: Option<serde_json::Value>,
}

/// An analytic primitive's shape in its local space (see `geometry::shape`).
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeKind {
    /// Sphere about the origin, radius in m (> 0).
    Sphere {
        /// Radius, m, > 0.
        radius_m: f32,
    },
    /// Infinite plane y = 0, normal +Y.
    Plane,
    /// Disc in the XZ plane about the origin, normal +Y, radius in m (> 0).
    Disc {
        /// Radius, m, > 0.
        radius_m: f32,
    },
    /// Box about the origin, full extents in m (each > 0).
    Box {
        /// Full extents, m, each > 0.
        size_m: Vec3,
    },
    /// Height field centred on the origin in XZ: `size_m` is the full extent, heights
    /// are the map's samples times `height_scale` (m per sample unit), along +Y.
    HeightField {
        /// The samples.
        map: Arc<HeightMap>,
        /// Full extents [x, z], m, > 0.
        size_m: Vec2,
        /// Metres per sample unit.
        height_scale: f32,
    },
}

/// A grid of height samples as read from a file (SRTM: metres; 16-bit PNG: [0, 1]).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct HeightMap {
    /// Samples along x (columns).
    pub nx: u32,
    /// Samples along z (rows; row 0 is the file's first row, the north edge for SRTM).
    pub nz: u32,
    /// Row-major samples, finite.
    pub samples: Vec<f32>,
    /// Voids filled (SRTM −32768 samples).
    pub voids_filled: usize,
}

/// One placement of an analytic primitive.
#[derive(Clone, Debug)]
pub struct ShapeInstance {
    /// Shape in local space.
    pub kind: ShapeKind,
    /// Local → world (rotation, translation, and a scale the shape can take: uniform for
    /// spheres, uniform in XZ for discs, any for boxes, ignored for planes).
    pub transform: Mat4,
    /// Index into [`LoadedScene::materials`](super::LoadedScene::materials).
    pub material: u32,
    /// Texture repeats (planes: per metre).
    pub uv_scale: f32,
    /// Name for `brume info`.
    pub name: String,
}
