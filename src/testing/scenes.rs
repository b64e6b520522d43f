//! A builder for tiny analytic test scenes: Lambert materials, flat-shaded spheres,
//! ground quads, and a scene from meshes and materials.

use std::sync::Arc;

use crate::scene::{
    Light, LightKind, LoadedScene, Material, MeshData, MeshInstance, ShapeInstance, ShapeKind,
};
use glam::{Mat4, Vec2, Vec3};

/// A Lambertian material (no specular lobe: KHR_materials_specular factor 0).
pub fn lambert(rgb: [f32; 3]) -> Material {
    Material {
        name: "lambert".into(),
        base_color: [rgb[0], rgb[1], rgb[2], 1.0],
        metallic: 0.0,
        roughness: 1.0,
        specular_factor: 0.0,
        ..Material::default()
    }
}

/// A black, non-metallic, non-specular emitter: `nits` cd/m² (≥ 0) in each RGB channel.
pub fn black_emitter(nits: f32) -> Material {
    Material {
        name: "emitter".into(),
        emissive: [nits; 3],
        base_color: [0.0, 0.0, 0.0, 1.0],
        metallic: 0.0,
        specular_factor: 0.0,
        ..Material::default()
    }
}

/// A lamp: emission `nits` cd/m² (≥ 0) in each RGB channel over a black base colour, the
/// rest glTF's defaults (so no diffuse response; unlike [`black_emitter`], not forced
/// non-metallic and non-specular).
pub fn lamp(nits: f32) -> Material {
    Material {
        name: "lamp".into(),
        base_color: [0.0, 0.0, 0.0, 1.0],
        emissive: [nits; 3],
        ..Material::default()
    }
}

/// A closed, convex, flat-shaded UV sphere (un-indexed so every triangle has its own
/// face normal; shading and geometric normals agree exactly).
pub fn flat_sphere(radius: f32, rings: u32, segments: u32, material: u32) -> MeshData {
    let p = |i: u32, j: u32| {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        let phi = 2.0 * std::f32::consts::PI * j as f32 / segments as f32;
        Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()) * radius
    };
    let mut positions = Vec::new();
    let tri = |a: Vec3, b: Vec3, c: Vec3, positions: &mut Vec<Vec3>| {
        if (b - a).cross(c - a).length_squared() > 0.0 {
            positions.extend([a, b, c]);
        }
    };
    for i in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            // Counter-clockwise seen from outside.
            tri(a, d, c, &mut positions);
            tri(a, c, b, &mut positions);
        }
    }
    let mut normals = Vec::with_capacity(positions.len());
    for t in positions.chunks_exact(3) {
        let mut n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        // Make sure the normal points outwards.
        if n.dot(t[0] + t[1] + t[2]) < 0.0 {
            n = -n;
        }
        normals.extend([n; 3]);
    }
    let indices = (0..positions.len() as u32).collect();
    MeshData {
        name: "sphere".into(),
        uvs: vec![Vec2::ZERO; positions.len()],
        positions,
        normals,
        tangents: vec![],
        uvs1: vec![],
        colors: vec![],
        indices,
        material,
    }
}

/// A square in the XZ plane at y = 0, normal +Y, side `2 * half`.
pub fn ground_quad(half: f32, material: u32) -> MeshData {
    MeshData {
        name: "ground".into(),
        positions: vec![
            Vec3::new(-half, 0.0, -half),
            Vec3::new(half, 0.0, -half),
            Vec3::new(half, 0.0, half),
            Vec3::new(-half, 0.0, half),
        ],
        normals: vec![Vec3::Y; 4],
        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        tangents: vec![],
        uvs1: vec![],
        colors: vec![],
        indices: vec![0, 2, 1, 0, 3, 2],
        material,
    }
}

/// The infinite plane y = 0 (normal +Y) as a shape named "floor", UV scale 1.
pub fn floor_plane(material: u32) -> ShapeInstance {
    ShapeInstance {
        kind: ShapeKind::Plane,
        transform: Mat4::IDENTITY,
        material,
        uv_scale: 1.0,
        name: "floor".into(),
    }
}

/// A directional light named "sun": `illuminance` in lux (≥ 0) on a surface facing it,
/// linear RGB `color`, shining along the unit vector `direction` (from the sun towards the
/// scene; taken as given, so a caller's exact floats reach the light).
pub fn sun(illuminance: f32, color: [f32; 3], direction: Vec3) -> Light {
    Light {
        name: "sun".into(),
        kind: LightKind::Directional { illuminance_lux: illuminance },
        color,
        position: Vec3::ZERO,
        direction,
        range_m: None,
    }
}

/// A horizontal disc of radius `r` (m) at height `h` (m), facing −Y: a fan of 256
/// triangles around its centre (its area is the circle's to 1e-4), of `material`. An
/// occluder under a sun straight above casts an umbra of exactly its own size.
pub fn disc_fan(r: f32, h: f32, material: u32) -> MeshData {
    let n = 256;
    let mut positions = Vec::new();
    for i in 0..n {
        let a = |k: u32| 2.0 * std::f32::consts::PI * k as f32 / n as f32;
        let p = |t: f32| Vec3::new(r * t.cos(), h, r * t.sin());
        positions.extend([Vec3::new(0.0, h, 0.0), p(a(i)), p(a(i + 1))]);
    }
    let count = positions.len();
    MeshData {
        name: "disc".into(),
        positions,
        normals: vec![-Vec3::Y; count],
        uvs: vec![glam::Vec2::ZERO; count],
        indices: (0..count as u32).collect(),
        material,
        ..MeshData::default()
    }
}

/// A scene from meshes (identity transforms) and materials.
pub fn scene(meshes: Vec<MeshData>, materials: Vec<Material>) -> LoadedScene {
    LoadedScene {
        meshes: meshes
            .into_iter()
            .map(|m| MeshInstance {
                mesh: Arc::new(m),
                transform: Mat4::IDENTITY,
                node_name: "node".into(),
                extras: None,
            })
            .collect(),
        materials,
        ..Default::default()
    }
}
