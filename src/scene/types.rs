//! Plain data produced by the loaders (glTF, OBJ, scene files).
//!
//! Loaders know nothing about ECS or rendering: they turn a file into a [`LoadedScene`]
//! and `scene::spawn` turns that into entities. All colours here are *linear* RGB
//! (Rec.709 primaries); sRGB-encoded inputs are decoded by the loader.

use glam::{Mat4, Vec2, Vec3, Vec4};
use std::path::PathBuf;
use std::sync::Arc;

/// Triangle mesh in its local space. Shared (`Arc`) so instances do not copy vertex data.
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    /// Name from the file (mesh name, OBJ object), for `brume info` and errors.
    pub name: String,
    /// Vertex positions, local space, metres (finite: loaders reject NaN/Inf).
    pub positions: Vec<Vec3>,
    /// Per-vertex unit normals, same length as `positions` (generated when absent).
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
    /// Index into [`LoadedScene::materials`].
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
        /// Radius, m.
        radius: f32,
    },
    /// Infinite plane y = 0, normal +Y.
    Plane,
    /// Disc in the XZ plane about the origin, normal +Y, radius in m (> 0).
    Disc {
        /// Radius, m.
        radius: f32,
    },
    /// Box about the origin, full extents in m (each > 0).
    Box {
        /// Full extents, m.
        size: Vec3,
    },
    /// Height field centred on the origin in XZ: `size` (m) is the full extent, heights
    /// are the map's samples times `height_scale` (m per sample unit), along +Y.
    HeightField {
        /// The samples.
        map: Arc<HeightMap>,
        /// Full extents [x, z], m, > 0.
        size: Vec2,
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
    /// Index into [`LoadedScene::materials`].
    pub material: u32,
    /// Texture repeats (planes: per metre).
    pub uv_scale: f32,
    /// Name for `brume info`.
    pub name: String,
}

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
    /// Index into [`LoadedScene::textures`].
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
    /// Row 0: u' = m[0]·u + m[1]·v + m[2].
    pub row_u: [f32; 3],
    /// Row 1: v' = m[0]·u + m[1]·v + m[2] (with this row's m).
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
    /// Thickness factor, in the mesh's local units (m), ≥ 0.
    pub thickness: f32,
    /// Attenuation distance, m (> 0; +∞ = no absorption).
    pub attenuation_distance: f32,
    /// Linear RGB colour that white light becomes after `attenuation_distance`.
    pub attenuation_color: [f32; 3],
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

    /// `nits` or `blender`.
    pub fn name(self) -> &'static str {
        match self {
            EmissiveUnits::Nits => "nits",
            EmissiveUnits::Blender => "blender",
        }
    }
}

impl std::str::FromStr for EmissiveUnits {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "nits" => Ok(EmissiveUnits::Nits),
            "blender" => Ok(EmissiveUnits::Blender),
            other => Err(format!("unknown emissive units '{other}' (nits, blender)")),
        }
    }
}

/// The `asset.generator` prefix of Blender's glTF exporter (Khronos glTF Blender I/O).
pub const BLENDER_GENERATOR_PREFIX: &str = "Khronos glTF Blender I/O";

/// True when a glTF `asset.generator` says Blender's exporter wrote the file.
pub fn is_blender_generator(generator: Option<&str>) -> bool {
    generator.is_some_and(|g| g.trim_start().starts_with(BLENDER_GENERATOR_PREFIX))
}

/// Texture coordinate wrap mode (glTF sampler).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Wrap {
    /// Tile.
    #[default]
    Repeat,
    /// Tile with mirroring.
    MirroredRepeat,
    /// Clamp to edge.
    ClampToEdge,
}

/// Texture magnification filter.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Filter {
    /// Bilinear.
    #[default]
    Linear,
    /// Nearest texel.
    Nearest,
}

/// Texel storage. 8-bit images stay 8-bit (4 bytes a texel; a 2048² texture is 16 MiB, not
/// 64 MiB as floats) and are decoded to linear on lookup through a 256-entry table;
/// 16-bit and float images are stored as linear floats.
#[derive(Clone, Debug, PartialEq)]
pub enum Texels {
    /// 8-bit RGBA; with `srgb` the RGB channels are sRGB-encoded (alpha is always linear).
    Rgba8 {
        /// The texels.
        data: Vec<[u8; 4]>,
        /// RGB channels are sRGB-encoded.
        srgb: bool,
    },
    /// Linear float RGBA.
    Float(Vec<Vec4>),
}

impl Default for Texels {
    fn default() -> Self {
        Texels::Float(Vec::new())
    }
}

impl From<Vec<Vec4>> for Texels {
    fn from(v: Vec<Vec4>) -> Self {
        Texels::Float(v)
    }
}

/// sRGB-encoded 8-bit code → linear value (IEC 61966-2-1), for every code.
static SRGB_TO_LINEAR_U8: std::sync::LazyLock<[f32; 256]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|i| {
        let c = i as f32 / 255.0;
        if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    })
});

impl Texels {
    /// Number of texels.
    pub fn len(&self) -> usize {
        match self {
            Texels::Rgba8 { data, .. } => data.len(),
            Texels::Float(v) => v.len(),
        }
    }

    /// True when there are no texels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Linear value of texel `i` (zero when out of range).
    #[inline]
    pub fn get(&self, i: usize) -> Vec4 {
        match self {
            Texels::Rgba8 { data, srgb } => match data.get(i) {
                Some(&[r, g, b, a]) => {
                    if *srgb {
                        let lut = &*SRGB_TO_LINEAR_U8;
                        Vec4::new(
                            lut[r as usize],
                            lut[g as usize],
                            lut[b as usize],
                            a as f32 / 255.0,
                        )
                    } else {
                        Vec4::new(r as f32, g as f32, b as f32, a as f32) / 255.0
                    }
                }
                None => Vec4::ZERO,
            },
            Texels::Float(v) => v.get(i).copied().unwrap_or(Vec4::ZERO),
        }
    }

    /// All texels, linear.
    pub fn iter(&self) -> impl Iterator<Item = Vec4> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}

/// A decoded texture (sRGB-decoded on lookup where the slot is colour).
#[derive(Clone, Debug, Default)]
pub struct Texture {
    /// Name or file name.
    pub name: String,
    /// Width in texels (≥ 1).
    pub width: u32,
    /// Height in texels (≥ 1).
    pub height: u32,
    /// Row-major texels, row 0 at the top of the image (glTF UV (0,0) = top-left).
    pub texels: Texels,
    /// Wrap in u.
    pub wrap_s: Wrap,
    /// Wrap in v.
    pub wrap_t: Wrap,
    /// Filter.
    pub filter: Filter,
}

/// What kind of punctual light (KHR_lights_punctual units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Directional light; `illuminance` in lux (lm/m²) on a surface facing it.
    Directional {
        /// Illuminance, lux.
        illuminance: f32,
    },
    /// Point light; `intensity` in candela (lm/sr).
    Point {
        /// Luminous intensity, cd.
        intensity: f32,
    },
    /// Spot light; `intensity` in candela; cone angles in radians (0 ≤ inner < outer ≤ π/2).
    Spot {
        /// Luminous intensity on the axis, cd.
        intensity: f32,
        /// Inner cone angle, radians.
        inner_cone: f32,
        /// Outer cone angle, radians.
        outer_cone: f32,
    },
}

/// A punctual light placed in the world.
#[derive(Clone, Debug)]
pub struct Light {
    /// Name.
    pub name: String,
    /// Kind and photometric intensity.
    pub kind: LightKind,
    /// Linear RGB colour (multiplies the intensity; white = (1,1,1)).
    pub color: [f32; 3],
    /// World position (ignored for directional).
    pub position: Vec3,
    /// Unit direction the light *travels* (node −Z in world space); unused for point lights.
    pub direction: Vec3,
    /// Range cut-off in metres, if any (glTF `range`).
    pub range: Option<f32>,
}

/// Camera projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Perspective; vertical field of view in radians, optional aspect (width/height).
    Perspective {
        /// Vertical FOV, radians, in (0, π).
        yfov: f32,
        /// Aspect ratio width/height if the file gives one.
        aspect: Option<f32>,
    },
    /// Orthographic; half-extents in metres.
    Orthographic {
        /// Half width, m.
        xmag: f32,
        /// Half height, m.
        ymag: f32,
    },
}

/// A camera from the file.
#[derive(Clone, Debug)]
pub struct CameraDesc {
    /// Name.
    pub name: String,
    /// Projection.
    pub projection: Projection,
    /// Camera → world (the camera looks down its local −Z, +Y up), no scale.
    pub transform: Mat4,
}

/// A spectrum given in a scene description (a coefficient in m⁻¹, per wavelength).
#[derive(Clone, Debug, PartialEq)]
pub enum SpectrumDesc {
    /// The same value at every wavelength.
    Constant(f32),
    /// Linear Rec.709 RGB, upsampled to a smooth spectrum (values may exceed 1).
    Rgb([f32; 3]),
    /// Tabulated (wavelength nm, value) pairs, linearly interpolated, clamped at the ends.
    Table(Vec<[f32; 2]>),
}

/// How a medium's coefficients are given.
#[derive(Clone, Debug, PartialEq)]
pub enum CoefficientsDesc {
    /// Scattering and absorption coefficients, m⁻¹ (≥ 0).
    Explicit {
        /// σ_s, m⁻¹.
        sigma_s: SpectrumDesc,
        /// σ_a, m⁻¹.
        sigma_a: SpectrumDesc,
    },
    /// Meteorological visibility (Koschmieder: σ_t(550 nm) = 3.912 / V) with an Ångström
    /// exponent for the wavelength dependence σ_t(λ) = σ_t(550) (λ/550)^−α, split by the
    /// single-scattering albedo.
    Visibility {
        /// Visibility, m (> 0).
        visibility_m: f32,
        /// Ångström exponent α (0 = grey fog, ≈1.3 = continental haze).
        angstrom_exponent: f32,
        /// Single-scattering albedo in [0, 1].
        albedo: f32,
    },
    /// Clear air: Rayleigh scattering at sea level (∝ λ⁻⁴), times `scale`; no absorption.
    RayleighAir {
        /// Multiplier (1 = sea-level standard atmosphere).
        scale: f32,
    },
}

/// Where a medium's density comes from (multiplies the coefficients).
#[derive(Clone, Debug, PartialEq)]
pub enum DensityDesc {
    /// Density 1 everywhere inside the bounds.
    Constant,
    /// Exponential height fog: ρ(h) = exp(−(h − base_height) / scale_height), h = world y.
    Height {
        /// Height where ρ = 1, m.
        base_height_m: f32,
        /// Scale height H, m (> 0).
        scale_height_m: f32,
    },
    /// A voxel grid read from a file (documented raw format or OpenVDB), mapped onto the
    /// bounds.
    GridFile(PathBuf),
    /// A procedural noise cloud filling the bounds.
    Noise {
        /// Voxels per side.
        resolution: u32,
        /// Seed.
        seed: u32,
    },
}

/// Where a medium is.
#[derive(Clone, Debug)]
pub enum BoundsDesc {
    /// Everywhere.
    Infinite,
    /// Inside the box [−0.5, 0.5]³ mapped by `transform` (local → world).
    Box {
        /// Unit box → world.
        transform: Mat4,
    },
    /// Inside a closed mesh (e.g. a Blender fog volume); the mesh is not drawn.
    Mesh {
        /// The boundary mesh (local space).
        mesh: Arc<MeshData>,
        /// Local → world.
        transform: Mat4,
    },
}

/// Phase function of a medium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseDesc {
    /// Isotropic.
    Isotropic,
    /// Rayleigh.
    Rayleigh,
    /// Henyey–Greenstein with asymmetry g in (−1, 1).
    HenyeyGreenstein {
        /// Asymmetry.
        g: f32,
    },
    /// Approximate Mie (Jendersie & d'Eon 2023) for water droplets of this diameter.
    Mie {
        /// Droplet diameter, µm (≈ 5–50 for fog and clouds).
        droplet_diameter_um: f32,
    },
}

/// A participating medium as a scene describes it.
#[derive(Clone, Debug)]
pub struct MediumDesc {
    /// Name (node name, `[[medium]]` name).
    pub name: String,
    /// Coefficients (before the density multiplier).
    pub coefficients: CoefficientsDesc,
    /// Density field.
    pub density: DensityDesc,
    /// Extent.
    pub bounds: BoundsDesc,
    /// Phase function.
    pub phase: PhaseDesc,
}

/// Which sky model a scene asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum SkyModelDesc {
    /// Preetham, Shirley & Smits 1999.
    Preetham,
    /// Perez et al. 1993 all-weather, from sky clearness ε and brightness Δ.
    PerezClearness {
        /// Sky clearness ε ≥ 1.
        epsilon: f32,
        /// Sky brightness Δ ≥ 0.
        delta: f32,
    },
    /// Perez et al. 1993 all-weather, from direct-normal and diffuse-horizontal irradiance.
    PerezIrradiance {
        /// Direct normal irradiance, W/m².
        direct_normal_w_m2: f32,
        /// Diffuse horizontal irradiance, W/m².
        diffuse_horizontal_w_m2: f32,
    },
    /// Hošek & Wilkie 2012 (with the 2013 solar model).
    HosekWilkie,
    /// A uniform sky of this linear RGB radiance in film units (RGB (1,1,1) has film
    /// luminance 1).
    Uniform([f32; 3]),
    /// A lat-long HDRI environment map (`.exr` / `.hdr`, the `brume sky` convention; see
    /// `sky::envmap`), loaded in Build.
    EnvMap {
        /// The map file (resolved against the scene file's folder by the scene-file loader).
        path: std::path::PathBuf,
        /// Radiance multiplier, finite and ≥ 0 (default 1).
        scale: f32,
        /// Rotation about +Y, degrees: map azimuth φ appears at φ + rotation (default 0).
        rotation_deg: f32,
    },
    /// No sky.
    None,
    /// The physical atmosphere (spherical planet, Rayleigh + Mie + ozone; `turbidity`, when
    /// given, sets its aerosols, `ground_albedo` its ground).
    Physical,
}

/// The sky of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyDesc {
    /// Model.
    pub model: SkyModelDesc,
    /// Turbidity (Preetham valid [1.7, 10]; Hošek–Wilkie [1, 10]); `None` = model default 3
    /// (physical: `None` = Bruneton's aerosols).
    pub turbidity: Option<f32>,
    /// Ground albedo for Hošek–Wilkie and physical, [0, 1]; `None` = 0.3.
    pub ground_albedo: Option<f32>,
}

/// Where the sun is and how it looks.
#[derive(Clone, Debug, PartialEq)]
pub struct SunDesc {
    /// Position.
    pub position: SunPosition,
    /// Apparent angular diameter, degrees (> 0; default 0.5358).
    pub angular_diameter_deg: Option<f32>,
    /// False: the sky is rendered without its sun disc / sun light.
    pub enabled: bool,
}

/// Sun position in the scene's world frame (+Y up; azimuth from +X toward +Z; north = −Z,
/// east = +X for geographic positions).
#[derive(Clone, Debug, PartialEq)]
pub enum SunPosition {
    /// Elevation above the horizon and azimuth, degrees.
    Angles {
        /// Elevation, degrees in [−90, 90].
        elevation_deg: f32,
        /// Azimuth, degrees.
        azimuth_deg: f32,
    },
    /// Unit direction *towards* the sun.
    Direction([f32; 3]),
    /// Date, UTC time and place (solar-position algorithm).
    Geographic {
        /// Year.
        year: i32,
        /// Month 1–12.
        month: u32,
        /// Day 1–31.
        day: u32,
        /// Hours UTC, [0, 24).
        hour_utc: f64,
        /// Latitude, degrees north.
        latitude_deg: f64,
        /// Longitude, degrees east.
        longitude_deg: f64,
    },
}

/// File format of a loaded scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneFormat {
    /// glTF JSON.
    Gltf,
    /// glTF binary.
    Glb,
    /// Wavefront OBJ.
    Obj,
}

/// What the loader saw, for `brume info` and for the rules that depend on the producer.
#[derive(Clone, Debug, Default)]
pub struct SceneInfo {
    /// Files loaded (for a scene file: every asset).
    pub sources: Vec<PathBuf>,
    /// `asset.generator` of glTF files (e.g. "Khronos glTF Blender I/O v5.2.41").
    pub generator: Option<String>,
    /// Extensions used and supported.
    pub extensions_supported: Vec<String>,
    /// Extensions present but not supported (one warning per file each).
    pub extensions_unsupported: Vec<String>,
    /// Non-fatal problems (skipped primitives, undecodable textures, ...).
    pub warnings: Vec<String>,
    /// glTF `scenes[i].extras` of the loaded scene (Blender scene Custom Properties).
    pub scene_extras: Option<serde_json::Value>,
    /// Per source file: the emission units its producer implies (Blender files: Blender).
    pub emissive_units: Vec<(PathBuf, EmissiveUnits)>,
    /// Per source file: the features it uses, for `brume info`.
    pub features: Vec<(PathBuf, FileFeatures)>,
}

/// What one file uses, as `brume info` lists it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FileFeatures {
    /// Texture slots with a KHR_texture_transform.
    pub texture_transforms: usize,
    /// Texture slots reading TEXCOORD_1.
    pub uv1_slots: usize,
    /// Primitives with TEXCOORD_1 (loaded).
    pub uv1_primitives: usize,
    /// Primitives with COLOR_0.
    pub vertex_color_primitives: usize,
    /// Primitives whose tangents were generated (MikkTSpace).
    pub generated_tangents: usize,
    /// Mesh placements (one per node × primitive × GPU instance).
    pub placements: usize,
    /// Nodes using EXT_mesh_gpu_instancing.
    pub gpu_instanced_nodes: usize,
    /// Cameras.
    pub cameras: usize,
    /// Punctual lights.
    pub lights: usize,
    /// Alpha-blended materials.
    pub blend_materials: usize,
    /// Alpha-masked materials.
    pub mask_materials: usize,
    /// Double-sided materials.
    pub double_sided_materials: usize,
    /// Unlit materials.
    pub unlit_materials: usize,
    /// Emissive materials.
    pub emissive_materials: usize,
    /// Samplers other than the default (repeat, linear): nearest or clamp/mirror.
    pub non_default_samplers: usize,
}

impl FileFeatures {
    /// One line: the features that are present (`none` when nothing notable is).
    pub fn summary(&self) -> String {
        let mut v = Vec::new();
        let mut add = |n: usize, what: &str| {
            if n > 0 {
                v.push(format!("{what} ×{n}"));
            }
        };
        add(self.texture_transforms, "texture transforms");
        add(self.uv1_slots, "texture slots on TEXCOORD_1");
        add(self.uv1_primitives, "primitives with TEXCOORD_1");
        add(self.vertex_color_primitives, "primitives with vertex colours");
        add(self.generated_tangents, "primitives with generated (MikkTSpace) tangents");
        add(self.placements, "mesh placements");
        add(self.gpu_instanced_nodes, "EXT_mesh_gpu_instancing nodes");
        add(self.cameras, "cameras");
        add(self.lights, "punctual lights");
        add(self.blend_materials, "alpha-blend materials");
        add(self.mask_materials, "alpha-mask materials");
        add(self.double_sided_materials, "double-sided materials");
        add(self.unlit_materials, "unlit materials");
        add(self.emissive_materials, "emissive materials");
        add(self.non_default_samplers, "non-default samplers");
        if v.is_empty() { "none".into() } else { v.join(", ") }
    }
}

/// Everything a loader produced. Indices inside (materials, textures) are local to it;
/// [`LoadedScene::append`] merges scenes and rebases them.
#[derive(Clone, Debug, Default)]
pub struct LoadedScene {
    /// Mesh placements.
    pub meshes: Vec<MeshInstance>,
    /// Analytic primitives.
    pub shapes: Vec<ShapeInstance>,
    /// Material table.
    pub materials: Vec<Material>,
    /// Texture table.
    pub textures: Vec<Texture>,
    /// Punctual lights.
    pub lights: Vec<Light>,
    /// Cameras.
    pub cameras: Vec<CameraDesc>,
    /// Participating media.
    pub media: Vec<MediumDesc>,
    /// Sky, if the scene asks for one.
    pub sky: Option<SkyDesc>,
    /// Sun, if the scene places one.
    pub sun: Option<SunDesc>,
    /// Diagnostics.
    pub info: SceneInfo,
}

impl LoadedScene {
    /// Total triangle count over all instances.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.mesh.triangle_count()).sum()
    }

    /// Merge `other` into `self`, applying `transform` to all its placements, lights and
    /// cameras, and rebasing material and texture indices.
    pub fn append(&mut self, other: LoadedScene, transform: Mat4) {
        let placeable = self.absorb(other);
        self.place(&placeable, transform);
    }

    /// Take `other`'s materials, textures, sky, sun and diagnostics into `self`, and return
    /// the rest (meshes, shapes, lights, cameras, media: untransformed) with its material
    /// and texture indices rebased onto `self`, ready for [`LoadedScene::place`] any number
    /// of times. Placing it twice shares every mesh (`Arc`), so the copies are instances.
    pub fn absorb(&mut self, mut other: LoadedScene) -> LoadedScene {
        let mat_base = self.materials.len() as u32;
        let tex_base = self.textures.len() as u32;
        for m in &mut other.materials {
            for slot in [
                &mut m.base_color_texture,
                &mut m.metallic_roughness_texture,
                &mut m.normal_texture,
                &mut m.emissive_texture,
                &mut m.specular_texture,
                &mut m.specular_color_texture,
            ] {
                if let Some(t) = slot {
                    t.texture += tex_base;
                }
            }
        }
        // Rebase each shared mesh once, so instances keep sharing one `Arc`.
        if mat_base != 0 {
            let mut rebased: std::collections::HashMap<*const MeshData, Arc<MeshData>> =
                std::collections::HashMap::new();
            for inst in &mut other.meshes {
                let m = rebased.entry(Arc::as_ptr(&inst.mesh)).or_insert_with(|| {
                    let mut mesh = (*inst.mesh).clone();
                    mesh.material += mat_base;
                    Arc::new(mesh)
                });
                inst.mesh = m.clone();
            }
            for sh in &mut other.shapes {
                sh.material += mat_base;
            }
        }
        if self.sky.is_none() {
            self.sky = other.sky.take();
        }
        if self.sun.is_none() {
            self.sun = other.sun.take();
        }
        self.materials.append(&mut other.materials);
        self.textures.append(&mut other.textures);
        let i = std::mem::take(&mut other.info);
        self.info.sources.extend(i.sources);
        if self.info.generator.is_none() {
            self.info.generator = i.generator;
        }
        self.info.extensions_supported.extend(i.extensions_supported);
        self.info.extensions_unsupported.extend(i.extensions_unsupported);
        self.info.warnings.extend(i.warnings);
        if self.info.scene_extras.is_none() {
            self.info.scene_extras = i.scene_extras;
        }
        self.info.emissive_units.extend(i.emissive_units);
        self.info.features.extend(i.features);
        other
    }

    /// Place a scene returned by [`LoadedScene::absorb`] (its indices already refer to
    /// `self`) with `transform` applied to its placements, lights, cameras and media.
    pub fn place(&mut self, placeable: &LoadedScene, transform: Mat4) {
        self.meshes.extend(
            placeable
                .meshes
                .iter()
                .map(|inst| MeshInstance { transform: transform * inst.transform, ..inst.clone() }),
        );
        self.shapes.extend(
            placeable
                .shapes
                .iter()
                .map(|sh| ShapeInstance { transform: transform * sh.transform, ..sh.clone() }),
        );
        self.lights.extend(placeable.lights.iter().map(|l| Light {
            position: transform.transform_point3(l.position),
            direction: transform.transform_vector3(l.direction).normalize_or(l.direction),
            ..l.clone()
        }));
        self.cameras.extend(
            placeable
                .cameras
                .iter()
                .map(|c| CameraDesc { transform: transform * c.transform, ..c.clone() }),
        );
        self.media.extend(placeable.media.iter().map(|m| {
            let mut m = m.clone();
            match &mut m.bounds {
                BoundsDesc::Infinite => {}
                BoundsDesc::Box { transform: t } | BoundsDesc::Mesh { transform: t, .. } => {
                    *t = transform * *t;
                }
            }
            m
        }));
    }
}
