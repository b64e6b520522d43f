//! Emissive triangles as lights: how much each emits on average over the texels its UVs
//! cover, and which coplanar neighbours pair up into one quad light.
//!
//! Both only steer light selection. A triangle's weight in the power and BVH samplers is its
//! mean emission, not its emissive factor, so a mostly dark emission texture no longer
//! draws shadow rays to its dark parts (pbrt-v4 integrates an image area light's power the
//! same way; Cycles estimates each emissive triangle's emission for its light tree). A
//! quad exported as two triangles becomes one light sampled by area over both, so a scene
//! lit by one quad lamp keeps the one-light path of the selection.

use std::collections::HashMap;

use glam::Vec3;

use crate::accel::SceneGeometry;
use crate::material::MaterialTable;

/// An emissive triangle that emits somewhere.
#[derive(Clone, Debug)]
pub(super) struct Emitter {
    /// Triangle index (world set or prototype).
    pub tri: u32,
    /// Its material.
    pub material: u32,
    /// Area, m².
    pub area: f32,
    /// Mean emission, linear RGB in nits, over the texels its UV box covers.
    pub nits: Vec3,
    /// Emission varies over it (an emissive texture).
    pub textured: bool,
    /// Emits on both sides.
    pub double_sided: bool,
    /// Box of its corners, m.
    pub lo: Vec3,
    /// Upper corner, m.
    pub hi: Vec3,
    /// Geometric normals at the corners (on the shading normals' side).
    pub normals: [Vec3; 3],
    /// Corner positions, m.
    pub positions: [Vec3; 3],
}

/// Barycentric coordinates of the corners.
const CORNERS: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

impl Emitter {
    /// Triangle `tri` of instance `inst` (or the world set) with emissive `material`;
    /// `None` when it has no area or every texel it can read is dark.
    pub fn of(
        geometry: &SceneGeometry,
        materials: &MaterialTable,
        inst: u32,
        tri: u32,
        material: u32,
    ) -> Option<Self> {
        let positions = geometry.triangle_positions(inst, tri);
        let [p0, p1, p2] = positions;
        let area = 0.5 * (p1 - p0).cross(p2 - p0).length();
        if !(area > 0.0 && area.is_finite()) {
            return None;
        }
        let sgs = CORNERS.map(|b| geometry.surface_at(inst, tri, b));
        let (mean, max) = materials.emission_over(material, sgs.map(|sg| [sg.uv, sg.uv1]));
        if !(max.max_element() > 0.0) {
            return None;
        }
        let m = materials.get(material);
        Some(Self {
            tri,
            material,
            area,
            nits: mean.max(Vec3::ZERO),
            textured: m.emissive_texture.is_some(),
            double_sided: m.double_sided,
            lo: p0.min(p1).min(p2),
            hi: p0.max(p1).max(p2),
            normals: sgs.map(|sg| sg.ng),
            positions,
        })
    }
}

/// Cosine above which two flat triangles sharing an edge count as coplanar.
const COPLANAR_COS: f32 = 0.99999;

/// Group `emitters` into lights: pairs `(i, Some(j))` of coplanar triangles that share an
/// edge and an untextured material (uniform emission, so area sampling over both is
/// sampling by power), and the rest alone `(i, None)`; in the order of their first member.
pub(super) fn pair_emitters(emitters: &[Emitter]) -> Vec<(usize, Option<usize>)> {
    let key = |a: Vec3, b: Vec3| {
        let (a, b) = (a.to_array().map(f32::to_bits), b.to_array().map(f32::to_bits));
        if a <= b { (a, b) } else { (b, a) }
    };
    let flat = |e: &Emitter| e.normals.iter().all(|n| n.dot(e.normals[0]) > COPLANAR_COS);
    let can_pair = |a: &Emitter, b: &Emitter| {
        !a.textured
            && !b.textured
            && a.material == b.material
            && flat(a)
            && flat(b)
            && a.normals[0].dot(b.normals[0]) > COPLANAR_COS
    };
    let mut partner = vec![None; emitters.len()];
    let mut open_edges: HashMap<_, usize> = HashMap::new();
    for (i, e) in emitters.iter().enumerate() {
        let [p0, p1, p2] = e.positions;
        for (a, b) in [(p0, p1), (p1, p2), (p2, p0)] {
            let k = key(a, b);
            if partner[i].is_none() {
                if let Some(&j) = open_edges.get(&k) {
                    if partner[j].is_none() && can_pair(&emitters[j], e) {
                        partner[i] = Some(j);
                        partner[j] = Some(i);
                        continue;
                    }
                }
            }
            open_edges.entry(k).or_insert(i);
        }
    }
    (0..emitters.len())
        .filter_map(|i| match partner[i] {
            Some(j) if j < i => None,
            p => Some((i, p)),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(material: u32, textured: bool, positions: [Vec3; 3]) -> Emitter {
        let [p0, p1, p2] = positions;
        let n = (p1 - p0).cross(p2 - p0).normalize();
        Emitter {
            tri: 0,
            material,
            area: 0.5 * (p1 - p0).cross(p2 - p0).length(),
            nits: Vec3::ONE,
            textured,
            double_sided: false,
            lo: p0.min(p1).min(p2),
            hi: p0.max(p1).max(p2),
            normals: [n; 3],
            positions,
        }
    }

    const A: Vec3 = Vec3::new(0.0, 0.0, 0.0);
    const B: Vec3 = Vec3::new(1.0, 0.0, 0.0);
    const C: Vec3 = Vec3::new(1.0, 0.0, 1.0);
    const D: Vec3 = Vec3::new(0.0, 0.0, 1.0);

    #[test]
    fn a_quads_two_triangles_pair_up() {
        let quad = [tri(0, false, [A, B, C]), tri(0, false, [A, C, D])];
        assert_eq!(pair_emitters(&quad), vec![(0, Some(1))]);
    }

    #[test]
    fn only_coplanar_untextured_neighbours_of_one_material_pair() {
        let folded = [tri(0, false, [A, B, C]), tri(0, false, [A, C, Vec3::new(0.0, 1.0, 1.0)])];
        assert_eq!(pair_emitters(&folded), vec![(0, None), (1, None)]);
        let textured = [tri(0, true, [A, B, C]), tri(0, true, [A, C, D])];
        assert_eq!(pair_emitters(&textured), vec![(0, None), (1, None)]);
        let two_materials = [tri(0, false, [A, B, C]), tri(1, false, [A, C, D])];
        assert_eq!(pair_emitters(&two_materials), vec![(0, None), (1, None)]);
        // Apart: no shared edge.
        let shifted = D + Vec3::X * 5.0;
        let apart = [tri(0, false, [A, B, C]), tri(0, false, [A + Vec3::X * 5.0, C, shifted])];
        assert_eq!(pair_emitters(&apart), vec![(0, None), (1, None)]);
    }

    #[test]
    fn a_fan_pairs_each_triangle_at_most_once() {
        let e = Vec3::new(-1.0, 0.0, 0.5);
        let fan = [tri(0, false, [A, B, C]), tri(0, false, [A, C, D]), tri(0, false, [A, D, e])];
        let groups = pair_emitters(&fan);
        assert_eq!(groups, vec![(0, Some(1)), (2, None)]);
    }
}
