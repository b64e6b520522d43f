//! Materials, texture slots and their UV transforms, KHR_materials_volume, emission units.

use crate::names::name_table;
use glam::Vec2;

/// glTF alpha mode.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AlphaMode {
    /// Fully opaque; alpha ignored.
    #[default]
    Opaque,
    /// Alpha-tested: surfaces with alpha < cutoff are not there.
    Mask(f32),
    /// Alpha blended (rendered as stochastic transparency).
    Blend,
}

/// A reference from a material slot to a texture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into [`LoadedScene::textures`](super::LoadedScene::textures).
    pub texture: u32,
    /// Which UV set: 0 (TEXCOORD_0) or 1 (TEXCOORD_1); already overridden by
    /// KHR_texture_transform's `texCoord` where given.
    pub texcoord: u32,
    /// KHR_texture_transform of this slot (identity when absent).
    pub transform: UvTransform,
}

impl TextureRef {
    /// A slot on UV set `texcoord` without a transform.
    pub fn new(texture: u32, texcoord: u32) -> Self {
        Self { texture, texcoord, transform: UvTransform::IDENTITY }
    }
}

/// An affine map of texture coordinates, uv' = M·(u, v, 1) with the 2×3 matrix
/// `[[m00, m01, m02], [m10, m11, m12]]` (KHR_texture_transform).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Row 0: u' = `m[0]`·u + `m[1]`·v + `m[2]`.
    pub row_u: [f32; 3],
    /// Row 1: v' = `m[0]`·u + `m[1]`·v + `m[2]` (with this row's m).
    pub row_v: [f32; 3],
}

impl Default for UvTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl UvTransform {
    /// uv' = uv.
    pub const IDENTITY: UvTransform =
        UvTransform { row_u: [1.0, 0.0, 0.0], row_v: [0.0, 1.0, 0.0] };

    /// KHR_texture_transform: uv' = T(offset) · R(rotation) · S(scale) · uv, with the
    /// rotation turning the UVs counter-clockwise (the image clockwise) by `rotation`
    /// radians: u' = cos·sᵤu + sin·sᵥv + oᵤ, v' = −sin·sᵤu + cos·sᵥv + oᵥ. (The
    /// extension's README: its example — offset (0, 1), rotation π/2, scale ½ — maps the
    /// unit square onto the lower-left quadrant of the image, which fixes the sign.)
    pub fn from_offset_rotation_scale(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Self {
        let (s, c) = rotation.sin_cos();
        UvTransform {
            row_u: [c * scale[0], s * scale[1], offset[0]],
            row_v: [-s * scale[0], c * scale[1], offset[1]],
        }
    }

    /// True for the identity map.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// Applies the map.
    #[inline]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let (a, b) = (self.row_u, self.row_v);
        Vec2::new(a[0] * uv.x + a[1] * uv.y + a[2], b[0] * uv.x + b[1] * uv.y + b[2])
    }
}

/// glTF metallic-roughness material (glTF 2.0 spec §3.9 and appendix B), linear values.
#[derive(Clone, Debug)]
pub struct Material {
    /// Name from the file.
    pub name: String,
    /// Linear RGBA base colour factor, each in [0, 1].
    pub base_color: [f32; 4],
    /// Base-colour texture (sRGB-decoded to linear at load time).
    pub base_color_texture: Option<TextureRef>,
    /// Metallic factor in [0, 1].
    pub metallic: f32,
    /// Perceptual roughness in [0, 1] (GGX α = roughness²).
    pub roughness: f32,
    /// Metallic (B channel) / roughness (G channel) texture, linear.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// Tangent-space normal map, linear.
    pub normal_texture: Option<TextureRef>,
    /// Normal map scale.
    pub normal_scale: f32,
    /// Linear RGB emission, already multiplied by KHR_materials_emissive_strength.
    /// Units: `emissive_units` (nits, cd/m², for glTF; W·m⁻²·sr⁻¹ for Blender files).
    pub emissive: [f32; 3],
    /// Emissive texture (sRGB-decoded), multiplied with `emissive`.
    pub emissive_texture: Option<TextureRef>,
    /// KHR_materials_specular strength texture (alpha channel, linear; multiplies
    /// `specular_factor`).
    pub specular_texture: Option<TextureRef>,
    /// KHR_materials_specular F0 colour texture (RGB, sRGB-decoded to linear; multiplies
    /// `specular_color`).
    pub specular_color_texture: Option<TextureRef>,
    /// How the file meant `emissive` (nits, or Blender's radiometric strength); the
    /// renderer turns it into nits, unless `--emissive-units` overrides it.
    pub emissive_units: EmissiveUnits,
    /// Alpha mode.
    pub alpha_mode: AlphaMode,
    /// Whether back faces are shaded and emit (glTF doubleSided).
    pub double_sided: bool,
    /// A single-sided (`double_sided` false) back face is culled: rays pass through it, as
    /// glTF 2.0 §3.9.5 says (back-face culling). Set by the glTF loader; OBJ and built-in
    /// materials keep `false` (their back faces scatter, only their emission is one-sided).
    pub cull_back_face: bool,
    /// KHR_materials_specular specularFactor in [0, 1] (default 1; 0 = no dielectric specular).
    pub specular_factor: f32,
    /// KHR_materials_specular specularColorFactor, linear (default 1,1,1).
    pub specular_color: [f32; 3],
    /// KHR_materials_ior (default 1.5).
    pub ior: f32,
    /// KHR_materials_transmission factor in [0, 1] (0 = opaque).
    pub transmission: f32,
    /// KHR_materials_unlit: emit base colour, no lighting.
    pub unlit: bool,
    /// KHR_materials_volume, if present (with transmission: an absorbing interior medium,
    /// and a thick, refracting surface instead of a thin-walled one).
    pub volume: Option<VolumeDesc>,
}

/// KHR_materials_volume parameters (absorption inside a transmissive closed mesh).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeDesc {
    /// Thickness factor, in the mesh's local units (m), ≥ 0 (glTF `thicknessFactor`;
    /// 0 = thin-walled).
    pub thickness_m: f32,
    /// Attenuation distance, m (> 0; +∞ = no absorption) (glTF `attenuationDistance`).
    pub attenuation_distance_m: f32,
    /// Linear RGB colour that white light becomes after `attenuation_distance_m`.
    pub attenuation_color: [f32; 3],
}

impl Material {
    /// Every texture slot, mutable (for rebasing or validating texture indices): base
    /// colour, metallic-roughness, normal, emissive, specular strength, specular colour.
    pub fn texture_slots_mut(&mut self) -> [&mut Option<TextureRef>; 6] {
        [
            &mut self.base_color_texture,
            &mut self.metallic_roughness_texture,
            &mut self.normal_texture,
            &mut self.emissive_texture,
            &mut self.specular_texture,
            &mut self.specular_color_texture,
        ]
    }
}

impl Default for Material {
    /// The glTF default material (white, metallic 1, roughness 1), as the spec mandates
    /// for primitives without a material.
    fn default() -> Self {
        Self {
            name: "default".into(),
            base_color: [1.0; 4],
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            emissive: [0.0; 3],
            emissive_texture: None,
            specular_texture: None,
            specular_color_texture: None,
            emissive_units: EmissiveUnits::Nits,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
            cull_back_face: false,
            specular_factor: 1.0,
            specular_color: [1.0; 3],
            ior: 1.5,
            transmission: 0.0,
            unlit: false,
            volume: None,
        }
    }
}

/// How emissive factors in a file are to be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EmissiveUnits {
    /// Luminance in nits (cd/m²), the glTF reading.
    #[default]
    Nits,
    /// Blender's radiometric emission strength (W·m⁻²·sr⁻¹ in Blender's RGB units). Its glTF
    /// exporter converts lights to photometric units at 683 lm/W ("Standard" lighting mode)
    /// but writes emission strength unconverted, so 1 W·m⁻²·sr⁻¹ here is 683 nits.
    Blender,
}

impl EmissiveUnits {
    /// Luminous efficacy Blender's exporter uses for its "Standard" light units, lm/W
    /// (the SI definition of the candela at 555 nm).
    pub const BLENDER_LUMENS_PER_WATT: f32 = 683.0;

    /// Multiplier from the file's emissive value to nits.
    pub fn to_nits(self) -> f32 {
        match self {
            EmissiveUnits::Nits => 1.0,
            EmissiveUnits::Blender => Self::BLENDER_LUMENS_PER_WATT,
        }
    }
}

// `nits` or `blender`, any case.
name_table!(
    EmissiveUnits { Nits => "nits", Blender => "blender" },
    fold = |s: &str| s.to_ascii_lowercase()
);

impl std::str::FromStr for EmissiveUnits {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        EmissiveUnits::from_name(s).ok_or_else(|| {
            format!("unknown emissive units '{}' (nits, blender)", s.to_ascii_lowercase())
        })
    }
}

/// The `asset.generator` prefix of Blender's glTF exporter (Khronos glTF Blender I/O).
pub const BLENDER_GENERATOR_PREFIX: &str = "Khronos glTF Blender I/O";

/// True when a glTF `asset.generator` says Blender's exporter wrote the file.
pub fn is_blender_generator(generator: Option<&str>) -> bool {
    generator.is_some_and(|g| g.trim_start().starts_with(BLENDER_GENERATOR_PREFIX))
}
