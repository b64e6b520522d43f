//! Decoded textures: texels, wrap modes and filters.

use glam::Vec4;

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
