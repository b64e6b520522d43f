//! The default lighting rules: when a scene is *bare* (it gets the default daylight sky),
//! when it gets the default sun, and where that sun stands. Plain data in, plain data out:
//! the app's Build systems read the world, call these and store the result.
//!
//! * **Default sky** ([`is_bare`]): a scene with no punctual light, no sky and no sun, no
//!   background, and no surface with an *untextured* emission gets the default daylight sky
//!   (and, in `auto` ground mode, a ground). Textured emission (screens, the
//!   DamagedHelmet's visor) decorates an asset; it is not meant to light it.
//! * **Default sun** ([`build_scene_lights`]): a scene without a sky whose light set lights
//!   nothing ([`needs_default_light`]) gets one directional light of [`DEFAULT_SUN_LUX`]
//!   from above, behind and a little right of the camera ([`default_sun_direction`]).

use glam::{Mat4, Vec3};

use super::{Light, LightSampler, LightSet, SkyLight};
use crate::accel::{NO_INSTANCE, Prim, SceneGeometry};
use crate::material::MaterialTable;
use crate::scene::{Light as SceneLight, LightKind, Material};

/// Illuminance of the default sun added to scenes without any light, lux (a clear-sky
/// direct sun is about 100 klux).
pub const DEFAULT_SUN_LUX: f32 = 100_000.0;

/// Name of the default sun light.
pub const DEFAULT_SUN_NAME: &str = "default sun";

/// What lights a scene before Build adds anything: the inputs of [`is_bare`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SceneLighting {
    /// The scene has at least one punctual light.
    pub punctual_lights: bool,
    /// The scene describes a sky or a sun (scene file, glTF extras or flags).
    pub sky_or_sun: bool,
    /// A background is set (`--background`, `[render] background`, or a resource).
    pub background: bool,
    /// Some surface emits without an emission texture ([`has_plain_emission`]).
    pub plain_emission: bool,
}

/// The default-sky rule: a scene is bare (it gets the default daylight sky and sun) when
/// nothing in it lights it (see the module docs).
pub fn is_bare(l: &SceneLighting) -> bool {
    !l.punctual_lights && !l.sky_or_sun && !l.background && !l.plain_emission
}

/// True when one of the materials `ids` (indices into `materials`; out-of-range ids are
/// skipped) emits without an emission texture: such a surface lights the scene.
pub fn has_plain_emission(materials: &[Material], ids: impl IntoIterator<Item = u32>) -> bool {
    ids.into_iter().any(|id| {
        materials
            .get(id as usize)
            .is_some_and(|m| m.emissive_texture.is_none() && m.emissive.iter().any(|c| *c > 0.0))
    })
}

/// Unit direction *towards* the default sun for a camera with this camera-to-world
/// transform: behind the camera (its +Z, the camera looks down −Z), 1.5 up and 0.5 to
/// its right (its +X), normalised; +Y when that sum vanishes.
pub fn default_sun_direction(camera_to_world: Mat4) -> Vec3 {
    let back = camera_to_world.z_axis.truncate().normalize_or(Vec3::Z);
    let right = camera_to_world.x_axis.truncate().normalize_or(Vec3::X);
    (back + Vec3::Y * 1.5 + right * 0.5).normalize_or(Vec3::Y)
}

/// The default sun for a camera with this camera-to-world transform: a white directional
/// light of [`DEFAULT_SUN_LUX`] travelling away from [`default_sun_direction`].
pub fn default_sun(camera_to_world: Mat4) -> SceneLight {
    SceneLight {
        name: DEFAULT_SUN_NAME.into(),
        kind: LightKind::Directional { illuminance_lux: DEFAULT_SUN_LUX },
        color: [1.0; 3],
        position: Vec3::ZERO,
        direction: -default_sun_direction(camera_to_world),
        range_m: None,
    }
}

/// The default sun is needed when nothing lights the scene: no punctual light, no
/// background, and no emitter with an untextured emission. Emission maps decorate an asset;
/// a scene whose only emitters are textured still gets the sun. A scene lit by plain
/// emissive surfaces (a Cornell box's ceiling lamp) does not.
pub fn needs_default_light(
    set: &LightSet,
    geometry: &SceneGeometry,
    materials: &MaterialTable,
) -> bool {
    let lit_by_lights = !set.lights().iter().all(|l| {
        let material = match *l {
            Light::Triangle { inst, tri } if inst != NO_INSTANCE => {
                geometry.prototype_material(geometry.instance_prototype(inst), tri)
            }
            Light::Triangle { tri: prim, .. }
            | Light::TrianglePair { tris: [prim, _], .. }
            | Light::Sphere { prim, .. }
            | Light::Disc { prim, .. } => geometry.prim_material(prim),
            _ => return false,
        };
        materials.get(material).emissive_texture.is_some()
    });
    // Emissive analytic shapes other than spheres (boxes, discs, planes, height fields) are
    // not light-sampled, but they light the scene through BSDF sampling all the same.
    let lit_by_shapes = (0..geometry.prim_count() as u32).any(|i| {
        matches!(geometry.prim(i), Prim::Shape(_)) && {
            let id = geometry.prim_material(i);
            materials.is_emissive(id) && materials.get(id).emissive_texture.is_none()
        }
    });
    !lit_by_lights && !lit_by_shapes
}

/// Everything [`build_scene_lights`] reads.
#[derive(Debug)]
pub struct SceneLightsRequest<'a> {
    /// The scene's punctual lights (world space).
    pub punctual: &'a [SceneLight],
    /// The packed geometry (its emissive triangles and shapes become lights).
    pub geometry: &'a SceneGeometry,
    /// The packed materials.
    pub materials: &'a MaterialTable,
    /// Uniform background radiance, linear Rec.709 in film units; `None`: black.
    pub background: Option<Vec3>,
    /// The sky light, if the render has a sky.
    pub sky: Option<SkyLight>,
    /// How next-event estimation chooses among the lights.
    pub sampler: LightSampler,
    /// The render camera's camera-to-world transform (the default sun follows it).
    pub camera_to_world: Mat4,
}

/// The light sampler of a scene, and the default sun when one was added.
#[derive(Debug)]
pub struct SceneLights {
    /// The lights, ready for next-event estimation.
    pub set: LightSet,
    /// The default sun, when the scene had no sky and nothing lit it (it is in `set`).
    pub default_sun: Option<SceneLight>,
}

/// Gather a scene's lights into the light sampler; add the default sun when the scene has
/// no sky and its lights light nothing ([`needs_default_light`]).
pub fn build_scene_lights(req: SceneLightsRequest<'_>) -> SceneLights {
    let SceneLightsRequest {
        punctual,
        geometry,
        materials,
        background,
        sky,
        sampler,
        camera_to_world,
    } = req;
    let has_sky = sky.is_some();
    let set = LightSet::build_with_sampler(punctual, geometry, materials, background, sky, sampler);
    if has_sky || !needs_default_light(&set, geometry, materials) {
        return SceneLights { set, default_sun: None };
    }
    let sun = default_sun(camera_to_world);
    let mut with_sun = punctual.to_vec();
    with_sun.push(sun.clone());
    let set =
        LightSet::build_with_sampler(&with_sun, geometry, materials, background, None, sampler);
    SceneLights { set, default_sun: Some(sun) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Placement;
    use crate::material::EmissiveUnits;
    use crate::scene::{Instancing, ShapeInstance, ShapeKind, Texels, Texture, TextureRef};
    use crate::sky::{SkyParams, SkyTable};

    fn materials(mats: Vec<Material>) -> MaterialTable {
        MaterialTable::new(mats, Vec::new(), EmissiveUnits::Nits)
    }

    fn sphere(material: u32) -> ShapeInstance {
        ShapeInstance {
            kind: ShapeKind::Sphere { radius_m: 1.0 },
            transform: Mat4::IDENTITY,
            material,
            uv_scale: 1.0,
            name: "ball".into(),
        }
    }

    fn geometry(shapes: &[ShapeInstance]) -> SceneGeometry {
        SceneGeometry::build_with(&[] as &[Placement], shapes, Instancing::On)
    }

    fn lamp() -> SceneLight {
        SceneLight {
            name: "lamp".into(),
            kind: LightKind::Point { intensity_cd: 10.0 },
            color: [1.0; 3],
            position: Vec3::new(0.0, 3.0, 0.0),
            direction: -Vec3::Z,
            range_m: None,
        }
    }

    fn sky() -> SkyLight {
        let (model, sun) = SkyParams::default().build();
        SkyLight { table: SkyTable::new(&model, 16, 8), sun: Some(sun) }
    }

    fn build(punctual: &[SceneLight], sky: Option<SkyLight>, bg: Option<Vec3>) -> SceneLights {
        let g = geometry(&[sphere(0)]);
        let m = materials(vec![Material::default()]);
        build_scene_lights(SceneLightsRequest {
            punctual,
            geometry: &g,
            materials: &m,
            background: bg,
            sky,
            sampler: LightSampler::Power,
            camera_to_world: Mat4::IDENTITY,
        })
    }

    #[test]
    fn default_sun_added_iff_no_light_and_no_sky() {
        let none = build(&[], None, None);
        let sun = none.default_sun.as_ref().expect("a dark scene without sky gets the sun");
        assert_eq!(sun.name, DEFAULT_SUN_NAME);
        assert_eq!(none.set.lights().len(), 1, "the sun is the set's only light");
        assert!(build(&[lamp()], None, None).default_sun.is_none(), "a lamp lights the scene");
        assert!(build(&[], Some(sky()), None).default_sun.is_none(), "the sky lights the scene");
        assert!(
            build(&[], None, Some(Vec3::splat(0.5))).default_sun.is_none(),
            "a background lights the scene"
        );
    }

    #[test]
    fn plain_emitter_lights_the_scene_textured_one_does_not() {
        let plain = Material { emissive: [1.0, 1.0, 1.0], ..Material::default() };
        let textured = Material { emissive_texture: Some(TextureRef::new(0, 0)), ..plain.clone() };
        let white = Texture {
            width: 1,
            height: 1,
            texels: Texels::Rgba8 { data: vec![[255; 4]], srgb: true },
            ..Texture::default()
        };
        for (m, lit) in [(plain, true), (textured, false)] {
            let g = geometry(&[sphere(0)]);
            let table =
                MaterialTable::new(vec![m.clone()], vec![white.clone()], EmissiveUnits::Nits);
            let set =
                LightSet::build_with_sampler(&[], &g, &table, None, None, LightSampler::Power);
            assert_eq!(
                needs_default_light(&set, &g, &table),
                !lit,
                "emissive sphere, textured emission: {}",
                m.emissive_texture.is_some()
            );
            assert_eq!(has_plain_emission(std::slice::from_ref(&m), [0]), lit);
        }
        assert!(!has_plain_emission(&[], [3]), "an out-of-range id is no emitter");
    }

    #[test]
    fn bare_only_when_nothing_lights_the_scene() {
        assert!(is_bare(&SceneLighting::default()));
        for l in [
            SceneLighting { punctual_lights: true, ..Default::default() },
            SceneLighting { sky_or_sun: true, ..Default::default() },
            SceneLighting { background: true, ..Default::default() },
            SceneLighting { plain_emission: true, ..Default::default() },
        ] {
            assert!(!is_bare(&l), "{l:?} is lit");
        }
    }

    #[test]
    fn default_sun_stands_above_behind_and_right_of_the_camera() {
        // A camera at the origin looking down −Z (identity): behind is +Z, right is +X.
        let to_sun = default_sun_direction(Mat4::IDENTITY);
        let expected = Vec3::new(0.5, 1.5, 1.0).normalize();
        // Same float operations in a different order: a few ulps.
        assert!((to_sun - expected).length() < 1e-6, "{to_sun} vs {expected}");
        let yawed = Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let d = default_sun_direction(yawed);
        // Turned 90° left, the camera looks down −X: behind is +X, right is −Z.
        let expected = Vec3::new(1.0, 1.5, -0.5).normalize();
        assert!((d - expected).length() < 1e-6, "{d} vs {expected}");
        assert_eq!(default_sun(yawed).direction, -d, "the light travels away from the sun");
    }
}
