//! Procedural textures: the seed paper's "wood-textured floor".
//!
//! Own noise implementation (integer hash → value noise with quintic interpolation, summed
//! in octaves); deterministic for a given seed on every platform (integer hashing, no
//! platform RNG). Knows nothing about files.

use super::types::{Filter, Texture, Wrap};
use glam::{Vec2, Vec3};

/// Hash of a lattice point and seed → [0, 1). A small integer mixer (xorshift-multiply
/// rounds in the style of the "lowbias32" hash), written for this module.
#[inline]
fn hash2(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// Value noise in [0, 1) at `p`, C² smooth (quintic fade).
fn value_noise(p: Vec2, seed: u32) -> f32 {
    let i = p.floor();
    let f = p - i;
    let (x, y) = (i.x as i32, i.y as i32);
    let fade = |t: f32| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let (u, v) = (fade(f.x), fade(f.y));
    let a = hash2(x, y, seed);
    let b = hash2(x.wrapping_add(1), y, seed);
    let c = hash2(x, y.wrapping_add(1), seed);
    let d = hash2(x.wrapping_add(1), y.wrapping_add(1), seed);
    let top = a + (b - a) * u;
    let bottom = c + (d - c) * u;
    top + (bottom - top) * v
}

/// Fractal sum of `octaves` value-noise layers (lacunarity 2, gain 0.5), in [0, 1).
fn fbm(p: Vec2, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut freq, mut norm) = (0.0, 0.5, 1.0, 0.0);
    for o in 0..octaves {
        sum += amp * value_noise(p * freq, seed.wrapping_add(o.wrapping_mul(101)));
        norm += amp;
        amp *= 0.5;
        freq *= 2.0;
    }
    if norm > 0.0 { sum / norm } else { 0.0 }
}

/// Light early-wood colour, linear RGB (reflectance ≈ 0.45 red, a pale oak).
const LIGHT_WOOD: Vec3 = Vec3::new(0.45, 0.26, 0.12);
/// Dark late-wood ring colour, linear RGB.
const DARK_WOOD: Vec3 = Vec3::new(0.20, 0.09, 0.035);

/// A procedural wood texture of `width`×`height` texels (each clamped to ≥ 1), linear RGB,
/// alpha 1, wrap = repeat, bilinear.
///
/// Model: a plank cut along a log whose axis runs along the texture's u direction. The
/// distance from that axis grows with v (plus an offset), so the rings appear as stretched
/// bands; low-frequency noise perturbs the ring radius (knots, wobble) and anisotropic
/// high-frequency noise adds the fibre grain. Ring value r → colour =
/// lerp(light, dark, smoothstep profile of fract(r)). Reflectances stay below 0.5, as real
/// wood does. Same `seed` → identical texels.
pub fn wood_texture(width: u32, height: u32, seed: u32) -> Texture {
    let (w, h) = (width.max(1), height.max(1));
    let mut texels = Vec::with_capacity(w as usize * h as usize);
    // Texture covers a 1 m × 1 m board: 8 ring periods across v, 2 boards' worth of wobble.
    let rings_per_unit = 8.0;
    for y in 0..h {
        for x in 0..w {
            let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            // Radius from the log axis: mostly v, with a little u tilt and noise wobble.
            let wobble = fbm(Vec2::new(uv.x * 3.0, uv.y * 1.5), 4, seed) - 0.5;
            let r = (uv.y + 0.05 * uv.x + 0.35 * wobble) * rings_per_unit;
            let ring = r - r.floor();
            // Late wood is a narrow dark band: sharp rise, slow fall.
            let profile = smoothstep(0.0, 0.15, ring) * (1.0 - smoothstep(0.35, 1.0, ring));
            // Fibre grain: stretched along u (fibres run along the plank).
            let grain = fbm(Vec2::new(uv.x * 6.0, uv.y * 180.0), 3, seed ^ 0x5bd1_e995);
            let t = (0.75 * profile + 0.35 * (grain - 0.5)).clamp(0.0, 1.0);
            let c = LIGHT_WOOD.lerp(DARK_WOOD, t);
            texels.push(c.extend(1.0));
        }
    }
    Texture {
        name: format!("wood(seed {seed})"),
        width: w,
        height: h,
        texels: texels.into(),
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::Repeat,
        filter: Filter::Linear,
    }
}

#[inline]
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_in_range_and_deterministic() {
        for i in 0..1000 {
            let p = Vec2::new(i as f32 * 0.37 - 100.0, i as f32 * 0.11 + 3.0);
            let n = value_noise(p, 7);
            assert!((0.0..1.0).contains(&n), "value noise range at {p}: {n}");
            assert_eq!(n, value_noise(p, 7), "deterministic at {p}");
        }
    }

    #[test]
    fn wood_texture_is_plausible() {
        let t = wood_texture(64, 64, 3);
        assert_eq!(t.texels.len(), 64 * 64, "size");
        let mut min = Vec3::splat(f32::MAX);
        let mut max = Vec3::ZERO;
        for c in t.texels.iter() {
            assert!(c.is_finite() && c.w == 1.0, "finite opaque texel {c}");
            min = min.min(c.truncate());
            max = max.max(c.truncate());
            // Brown: red ≥ green ≥ blue, reflectance below 0.5.
            assert!(c.x >= c.y && c.y >= c.z && c.x < 0.5, "brown-ish texel {c}");
        }
        // Rings must actually show: red channel spans at least 0.1 (light 0.45 vs dark 0.2).
        assert!(max.x - min.x > 0.1, "ring contrast {min} .. {max}");
        let same = wood_texture(64, 64, 3);
        assert!(t.texels == same.texels, "same seed, same texture");
        let other = wood_texture(64, 64, 4);
        assert!(t.texels != other.texels, "seed changes the texture");
        let tiny = wood_texture(0, 0, 0);
        assert_eq!((tiny.width, tiny.height), (1, 1), "clamped to 1×1");
    }
}
