//! Texture decoding (image crate → linear float [`Texture`]) and sampling.
//!
//! Owns the sRGB transfer function, wrap modes and bilinear/nearest lookup. Knows nothing
//! about file formats beyond what `image` decodes (PNG, JPEG, HDR in this build).
//! Sampling never allocates and never panics, whatever the UV.

use super::types::{Filter, Texels, Texture, Wrap};
use glam::{Vec2, Vec4};

/// sRGB electro-optical transfer function: encoded value in [0, 1] → linear [0, 1]
/// (IEC 61966-2-1; <https://www.w3.org/Graphics/Color/srgb>).
#[inline]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

impl Texture {
    /// Builds a texture from a decoded image. With `srgb` the RGB channels are decoded from
    /// the sRGB transfer function to linear (use for base colour and emissive); alpha and
    /// all channels of non-colour textures (normal, metallic-roughness) stay as stored.
    /// Floating-point images (HDR) are taken as linear regardless of `srgb`.
    /// Grey images are replicated to RGB; missing alpha is 1. Wrap = repeat, filter = linear.
    pub fn from_image(name: impl Into<String>, img: &image::DynamicImage, srgb: bool) -> Texture {
        use image::DynamicImage as D;
        let (width, height) = (img.width(), img.height());
        let texels = match img {
            D::ImageRgb32F(_) | D::ImageRgba32F(_) => {
                Texels::Float(img.to_rgba32f().pixels().map(|p| Vec4::from_array(p.0)).collect())
            }
            D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_) => {
                let conv = |c: f32| if srgb { srgb_to_linear(c) } else { c };
                Texels::Float(
                    img.to_rgba32f()
                        .pixels()
                        .map(|p| Vec4::new(conv(p.0[0]), conv(p.0[1]), conv(p.0[2]), p.0[3]))
                        .collect(),
                )
            }
            // 8-bit: kept as bytes, decoded on lookup.
            _ => Texels::Rgba8 { data: img.to_rgba8().pixels().map(|p| p.0).collect(), srgb },
        };
        Texture {
            name: name.into(),
            width,
            height,
            texels,
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            filter: Filter::Linear,
        }
    }

    /// Decodes an encoded image (PNG/JPEG/HDR, format guessed from the bytes).
    pub fn decode(
        name: impl Into<String>,
        bytes: &[u8],
        srgb: bool,
    ) -> Result<Texture, image::ImageError> {
        let img = image::load_from_memory(bytes)?;
        Ok(Self::from_image(name, &img, srgb))
    }

    /// A 1×1 texture of one linear colour.
    pub fn solid(name: impl Into<String>, color: Vec4) -> Texture {
        Texture {
            name: name.into(),
            width: 1,
            height: 1,
            texels: Texels::Float(vec![color]),
            ..Default::default()
        }
    }

    /// Texel at integer coordinates (already wrapped); zero if outside the stored data.
    #[inline]
    fn texel(&self, x: u32, y: u32) -> Vec4 {
        let i = y as usize * self.width as usize + x as usize;
        self.texels.get(i)
    }

    /// Samples the texture at `uv` (glTF convention: (0,0) = top-left of the image, u right,
    /// v down), with the texture's wrap modes and magnification filter.
    ///
    /// Bilinear filtering uses texel centres at (i + 0.5)/width. A non-finite `uv` returns
    /// texel 0 (the renderer should never produce one, but it must not crash). An empty or
    /// inconsistent texture returns zero. No allocation, no panic.
    pub fn sample(&self, uv: Vec2) -> Vec4 {
        if self.width == 0
            || self.height == 0
            || self.texels.len() < self.width as usize * self.height as usize
        {
            return Vec4::ZERO;
        }
        if !uv.is_finite() {
            return self.texels.get(0);
        }
        let (w, h) = (self.width as i64, self.height as i64);
        match self.filter {
            Filter::Nearest => {
                // `as i64` saturates for huge values; wrapping keeps the result in range.
                let x = (uv.x as f64 * w as f64).floor() as i64;
                let y = (uv.y as f64 * h as f64).floor() as i64;
                self.texel(wrap(x, w, self.wrap_s), wrap(y, h, self.wrap_t))
            }
            Filter::Linear => {
                let fx = uv.x as f64 * w as f64 - 0.5;
                let fy = uv.y as f64 * h as f64 - 0.5;
                let (x0f, y0f) = (fx.floor(), fy.floor());
                let (tx, ty) = ((fx - x0f) as f32, (fy - y0f) as f32);
                let (x0, y0) = (x0f as i64, y0f as i64);
                let (x1, y1) = (x0.saturating_add(1), y0.saturating_add(1));
                let (x0, x1) = (wrap(x0, w, self.wrap_s), wrap(x1, w, self.wrap_s));
                let (y0, y1) = (wrap(y0, h, self.wrap_t), wrap(y1, h, self.wrap_t));
                let top = self.texel(x0, y0).lerp(self.texel(x1, y0), tx);
                let bottom = self.texel(x0, y1).lerp(self.texel(x1, y1), tx);
                top.lerp(bottom, ty)
            }
        }
    }
}

/// Texel statistics over a region of a texture ([`Texture::region_stats`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegionStats {
    /// Mean of the texels read.
    pub mean: Vec4,
    /// Componentwise maximum of the texels read.
    pub max: Vec4,
}

/// Most texels [`Texture::region_stats`] reads; larger regions are read on a strided grid.
const MAX_REGION_TEXELS: u64 = 1 << 16;

impl Texture {
    /// Mean and maximum of the texels that lookups anywhere in the UV box `lo`..`hi` can
    /// read: the box's texels and one more on each side (bilinear filtering), with the
    /// texture's wrap modes. A box spanning more than the whole texture reads it all.
    /// Regions over `MAX_REGION_TEXELS` (65 536) texels are read on a regular strided grid, so
    /// `max` is then exact only for smooth content. A non-finite box reads the whole
    /// texture; an empty texture gives zeros.
    pub fn region_stats(&self, lo: Vec2, hi: Vec2) -> RegionStats {
        let zero = RegionStats { mean: Vec4::ZERO, max: Vec4::ZERO };
        let n = self.width as usize * self.height as usize;
        if n == 0 || self.texels.len() < n {
            return zero;
        }
        let (w, h) = (self.width as i64, self.height as i64);
        let finite = lo.is_finite() && hi.is_finite();
        // Texel ranges [x0, x1] × [y0, y1] before wrapping, widened by one texel.
        let range = |lo: f32, hi: f32, size: i64| -> (i64, i64) {
            let (a, b) = (lo as f64 * size as f64 - 1.0, hi as f64 * size as f64 + 1.0);
            if !(a.is_finite() && b.is_finite()) || b - a >= size as f64 {
                return (0, size - 1);
            }
            (a.floor() as i64, b.floor() as i64)
        };
        let (x0, x1) = if finite { range(lo.x.min(hi.x), lo.x.max(hi.x), w) } else { (0, w - 1) };
        let (y0, y1) = if finite { range(lo.y.min(hi.y), lo.y.max(hi.y), h) } else { (0, h - 1) };
        let count = ((x1 - x0 + 1) * (y1 - y0 + 1)) as u64;
        let stride = ((count as f64 / MAX_REGION_TEXELS as f64).sqrt().ceil() as i64).max(1);
        let (mut sum, mut max, mut read) = (Vec4::ZERO, Vec4::splat(f32::NEG_INFINITY), 0u32);
        let mut y = y0;
        while y <= y1 {
            let ty = wrap(y, h, self.wrap_t);
            let mut x = x0;
            while x <= x1 {
                let t = self.texel(wrap(x, w, self.wrap_s), ty);
                sum += t;
                max = max.max(t);
                read += 1;
                x += stride;
            }
            y += stride;
        }
        if read == 0 {
            return zero;
        }
        RegionStats { mean: sum / read as f32, max }
    }
}

/// Maps an integer texel coordinate into [0, n) with the wrap mode. `n` ≥ 1.
#[inline]
fn wrap(i: i64, n: i64, mode: Wrap) -> u32 {
    let r = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
        Wrap::ClampToEdge => i.clamp(0, n - 1),
    };
    r as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4×1 float texture with one bright texel (x = 2).
    fn strip() -> Texture {
        let t = |v: f32| Vec4::splat(v);
        Texture {
            width: 4,
            height: 1,
            texels: Texels::Float(vec![t(0.0), t(0.0), t(8.0), t(0.0)]),
            wrap_s: Wrap::ClampToEdge,
            wrap_t: Wrap::ClampToEdge,
            ..Default::default()
        }
    }

    #[test]
    fn region_stats_find_what_bilinear_lookups_can_read() {
        let tex = strip();
        // Texel 0's box (u in [0, 0.25)) reads texels 0 and 1 (and clamps on the left):
        // no lookup there can see the bright texel.
        let s = tex.region_stats(Vec2::new(0.0, 0.0), Vec2::new(0.1, 1.0));
        assert_eq!(s.max.x, 0.0);
        // Just left of texel 2's box: bilinear lookups there blend it in.
        let s = tex.region_stats(Vec2::new(0.3, 0.0), Vec2::new(0.45, 1.0));
        assert_eq!(s.max.x, 8.0);
        assert!(s.mean.x > 0.0 && s.mean.x < 8.0);
        // And the claim behind it: a lookup in the first box really reads 0.
        assert_eq!(tex.sample(Vec2::new(0.1, 0.5)).x, 0.0);
        // The whole texture (or a non-finite box): mean 2.
        let all = tex.region_stats(Vec2::new(-5.0, 0.0), Vec2::new(5.0, 1.0));
        assert_eq!(all.mean.x, 2.0);
        let nan = tex.region_stats(Vec2::splat(f32::NAN), Vec2::ONE);
        assert_eq!(nan.mean.x, 2.0);
        // Empty textures give zeros, no panic.
        let empty = Texture { width: 0, height: 0, ..Default::default() };
        assert_eq!(empty.region_stats(Vec2::ZERO, Vec2::ONE).max, Vec4::ZERO);
    }

    /// 2×2 texture: texel values 0, 1, 2, 3 (in x) row-major; channel = texel id.
    fn tex2x2(filter: Filter, wrap: Wrap) -> Texture {
        Texture {
            name: "t".into(),
            width: 2,
            height: 2,
            texels: Texels::Float((0..4).map(|i| Vec4::splat(i as f32)).collect()),
            wrap_s: wrap,
            wrap_t: wrap,
            filter,
        }
    }

    // Bilinear results are exact combinations of small integers; 1e-5 absorbs f32 rounding.
    const EPS: f32 = 1e-5;

    #[test]
    fn nearest_picks_texel() {
        let t = tex2x2(Filter::Nearest, Wrap::Repeat);
        for (uv, want) in
            [((0.1, 0.1), 0.0), ((0.9, 0.1), 1.0), ((0.1, 0.9), 2.0), ((0.9, 0.9), 3.0)]
        {
            let got = t.sample(Vec2::new(uv.0, uv.1)).x;
            assert_eq!(got, want, "nearest at {uv:?}");
        }
    }

    #[test]
    fn bilinear_weights_hand_computed() {
        let t = tex2x2(Filter::Linear, Wrap::ClampToEdge);
        // Centre of the texture: equal weights of all four texels → (0+1+2+3)/4 = 1.5.
        let c = t.sample(Vec2::new(0.5, 0.5)).x;
        assert!((c - 1.5).abs() < EPS, "centre: {c}");
        // uv (0.375, 0.25): fx = 0.75-0.5 = 0.25 between texel 0 and 1, fy = 0 → 0.25.
        let a = t.sample(Vec2::new(0.375, 0.25)).x;
        assert!((a - 0.25).abs() < EPS, "u-lerp: {a}");
        // uv (0.25, 0.375): fx = 0 (column 0), fy = 0.25 between rows 0 (0) and 1 (2) → 0.5.
        let b = t.sample(Vec2::new(0.25, 0.375)).x;
        assert!((b - 0.5).abs() < EPS, "v-lerp: {b}");
        // Texel centre reproduces the texel exactly.
        let d = t.sample(Vec2::new(0.75, 0.75)).x;
        assert!((d - 3.0).abs() < EPS, "texel centre: {d}");
    }

    #[test]
    fn wrap_modes() {
        // Index wrapping by hand: n = 2.
        assert_eq!(wrap(-1, 2, Wrap::Repeat), 1, "repeat -1");
        assert_eq!(wrap(2, 2, Wrap::Repeat), 0, "repeat 2");
        assert_eq!(wrap(-1, 2, Wrap::MirroredRepeat), 0, "mirror -1");
        assert_eq!(wrap(2, 2, Wrap::MirroredRepeat), 1, "mirror 2");
        assert_eq!(wrap(3, 2, Wrap::MirroredRepeat), 0, "mirror 3");
        assert_eq!(wrap(4, 2, Wrap::MirroredRepeat), 0, "mirror 4");
        assert_eq!(wrap(-5, 2, Wrap::ClampToEdge), 0, "clamp low");
        assert_eq!(wrap(9, 2, Wrap::ClampToEdge), 1, "clamp high");
        // Sampling: u = 1.1 → repeat lands in texel 0, clamp stays on texel 1, mirror on 1.
        let uv = Vec2::new(1.1, 0.1);
        let r = tex2x2(Filter::Nearest, Wrap::Repeat).sample(uv).x;
        let c = tex2x2(Filter::Nearest, Wrap::ClampToEdge).sample(uv).x;
        let m = tex2x2(Filter::Nearest, Wrap::MirroredRepeat).sample(uv).x;
        assert_eq!((r, c, m), (0.0, 1.0, 1.0), "repeat/clamp/mirror at u=1.1");
        // Bilinear across the repeat seam at u = 0: half texel 1 + half texel 0 = 0.5.
        let s = tex2x2(Filter::Linear, Wrap::Repeat).sample(Vec2::new(0.0, 0.25)).x;
        assert!((s - 0.5).abs() < EPS, "repeat seam: {s}");
    }

    #[test]
    fn hostile_uvs_do_not_panic() {
        let t = tex2x2(Filter::Linear, Wrap::MirroredRepeat);
        for uv in [
            Vec2::NAN,
            Vec2::new(f32::INFINITY, 0.0),
            Vec2::new(-f32::INFINITY, 1.0),
            Vec2::new(1e30, -1e30),
            Vec2::new(f32::MAX, f32::MIN),
        ] {
            let v = t.sample(uv);
            assert!(v.is_finite(), "finite result for {uv:?}: {v:?}");
        }
        assert_eq!(t.sample(Vec2::NAN), Vec4::ZERO, "NaN uv → texel 0 (value 0)");
        let empty = Texture::default();
        assert_eq!(empty.sample(Vec2::ZERO), Vec4::ZERO, "empty texture → 0");
    }

    #[test]
    fn srgb_decoding() {
        assert_eq!(srgb_to_linear(0.0), 0.0, "black");
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6, "white"); // pow rounding only
        // 0.5 encoded → 0.21404 linear (standard table value, 5 significant digits).
        assert!((srgb_to_linear(0.5) - 0.21404).abs() < 1e-4, "mid grey");
        let img = image::DynamicImage::ImageRgba8(image::RgbaImage::from_pixel(
            1,
            1,
            image::Rgba([128, 128, 128, 128]),
        ));
        let lin = Texture::from_image("a", &img, true);
        let raw = Texture::from_image("b", &img, false);
        let want = srgb_to_linear(128.0 / 255.0);
        assert!((lin.texels.get(0).x - want).abs() < 1e-6, "srgb slot decoded");
        assert!((raw.texels.get(0).x - 128.0 / 255.0).abs() < 1e-6, "linear slot untouched");
        assert!((lin.texels.get(0).w - 128.0 / 255.0).abs() < 1e-6, "alpha is never decoded");
    }
}
