//! Development of linear Rec. 709 images into 8-bit sRGB: exposure → tone map → clamp →
//! sRGB OETF → 8-bit rounding.
//!
//! Order of operations in [`develop`], per pixel:
//! 1. Negative (out-of-gamut) and NaN components are clipped to 0. This is pbrt's default
//!    (no `--preservecolors`): it keeps the tone maps' domain [0, ∞) and may shift the hue of
//!    colours outside the Rec. 709 gamut (e.g. a saturated sun), but never produces NaN.
//! 2. Multiply by the exposure scale ([`exposure_scale`]).
//! 3. Tone map ([`ToneMap`]), then clamp to [0, 1].
//! 4. sRGB OETF ([`srgb_oetf`], IEC 61966-2-1 piecewise curve), then `round(255 v)`.

use std::fmt;
use std::str::FromStr;

use glam::Vec3;
use thiserror::Error;

use crate::spectral::luminance;

/// Log-average "key" luminance that [`Exposure::Auto`] maps the image to (Reinhard, Stark,
/// Shirley & Ferwerda 2002, "Photographic Tone Reproduction for Digital Images", §3.1: the
/// "normal key" a = 0.18).
pub const AUTO_EXPOSURE_KEY: f32 = 0.18;

/// How bright to develop the image.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Exposure {
    /// Scale so the log-average luminance `exp(mean ln Y)` becomes 0.18 (Reinhard et al.
    /// 2002, eq. 1–2). Pixels with zero, negative or non-finite luminance are ignored; an
    /// image without any valid pixel uses scale 1. With a mask
    /// ([`exposure_scale_masked`]: for scenes with the default look the renderer masks out
    /// pixels whose camera ray sees the background, the sky or the sun disc) only the
    /// masked-in pixels count.
    #[default]
    Auto,
    /// [`Exposure::Auto`] offset by `ev` stops (`--exposure`): scale `auto · 2^ev`
    /// (finite; non-finite → 0 EV).
    Relative(f32),
    /// Absolute: scale by `2^ev` on film units (`--exposure-abs`; photographic exposure
    /// value in stops; finite, non-finite → 0 EV).
    Manual(f32),
}

/// Fewest masked-in pixels (as a fraction of the image) for [`exposure_scale_masked`] to
/// use the mask: below 0.1 % (a few stray pixels of a distant asset) the estimate would be
/// noise, and the whole image is used instead.
pub const MIN_MASKED_FRACTION: f64 = 0.001;

/// Scale factor that [`develop`] applies to the linear image for exposure `e`.
pub fn exposure_scale(linear: &[Vec3], e: Exposure) -> f32 {
    exposure_scale_masked(linear, None, e)
}

/// As [`exposure_scale`], with automatic exposure measured only over the pixels whose
/// `mask` entry is `true` (the mask has one entry per pixel; a mask of another length, or
/// with fewer than [`MIN_MASKED_FRACTION`] of the pixels in, is not used).
pub fn exposure_scale_masked(linear: &[Vec3], mask: Option<&[bool]>, e: Exposure) -> f32 {
    let stops = |ev: f32| if ev.is_finite() { ev.exp2() } else { 1.0 };
    match e {
        Exposure::Manual(ev) => stops(ev),
        Exposure::Auto => auto_scale(linear, mask),
        Exposure::Relative(ev) => auto_scale(linear, mask) * stops(ev),
    }
}

fn auto_scale(linear: &[Vec3], mask: Option<&[bool]>) -> f32 {
    let mask = mask.filter(|m| {
        m.len() == linear.len()
            && m.iter().filter(|b| **b).count() as f64 >= MIN_MASKED_FRACTION * m.len() as f64
    });
    let (mut sum_ln, mut n) = (0.0f64, 0u64);
    for (i, &c) in linear.iter().enumerate() {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        let y = luminance(c);
        if y.is_finite() && y > 0.0 {
            sum_ln += (y as f64).ln();
            n += 1;
        }
    }
    if n == 0 {
        return if mask.is_some() { auto_scale(linear, None) } else { 1.0 };
    }
    let log_avg = (sum_ln / n as f64).exp();
    let s = AUTO_EXPOSURE_KEY as f64 / log_avg;
    if s.is_finite() && s > 0.0 { s as f32 } else { 1.0 }
}

/// Tone-mapping operator applied after exposure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ToneMap {
    /// Clamp each channel to [0, 1].
    Clamp,
    /// Extended Reinhard on luminance (Reinhard et al. 2002, eq. 4):
    /// `L_d = L (1 + L / L_white²) / (1 + L)`, colour scaled by `L_d / L`. `white` is the
    /// smallest luminance mapped to 1 (> 0; `f32::INFINITY` gives the simple `L / (1 + L)`,
    /// eq. 3). Written `reinhard` (white = ∞) or `reinhard:<white>`.
    Reinhard {
        /// White point luminance (same units as the exposed image, > 0).
        white: f32,
    },
    /// Narkowicz 2015 ("ACES Filmic Tone Mapping Curve", blog post, 2016-01-06) rational fit
    /// of the ACES RRT+ODT: `x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)` per channel.
    Aces,
    /// Khronos PBR Neutral tone mapper (Khronos Group 2024, "PBR Neutral" specification,
    /// github.com/KhronosGroup/ToneMapping): colour preserving up to 0.76, then a rational
    /// highlight compression of the peak channel with desaturation 0.15.
    KhronosPbrNeutral,
}

/// Error for an unknown tone-map name.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("unknown tone map {0:?} (expected clamp, reinhard[:white], aces, khronos-neutral/neutral)")]
pub struct ParseToneMapError(pub String);

impl FromStr for ToneMap {
    type Err = ParseToneMapError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        match lower.as_str() {
            "clamp" => return Ok(Self::Clamp),
            "reinhard" => {
                return Ok(Self::Reinhard { white: f32::INFINITY });
            }
            "aces" => return Ok(Self::Aces),
            "khronos-neutral" | "neutral" | "khronos-pbr-neutral" => {
                return Ok(Self::KhronosPbrNeutral);
            }
            _ => {}
        }
        if let Some(w) = lower.strip_prefix("reinhard:").or_else(|| lower.strip_prefix("reinhard="))
            && let Ok(white) = w.trim().parse::<f32>()
            && white > 0.0
        {
            return Ok(Self::Reinhard { white });
        }
        Err(ParseToneMapError(s.to_string()))
    }
}

impl fmt::Display for ToneMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Clamp => f.write_str("clamp"),
            Self::Reinhard { white } if white.is_infinite() => f.write_str("reinhard"),
            Self::Reinhard { white } => write!(f, "reinhard:{white}"),
            Self::Aces => f.write_str("aces"),
            Self::KhronosPbrNeutral => f.write_str("khronos-neutral"),
        }
    }
}

impl ToneMap {
    /// Tone map one exposed linear Rec. 709 colour (components ≥ 0) to [0, 1]³.
    #[inline]
    pub fn apply(&self, c: Vec3) -> Vec3 {
        let c = c.max(Vec3::ZERO);
        let out = match *self {
            Self::Clamp => c,
            Self::Reinhard { white } => {
                let l = luminance(c);
                if l > 0.0 && l.is_finite() {
                    let inv_w2 = if white > 0.0 { 1.0 / (white * white) } else { 0.0 };
                    let ld = l * (1.0 + l * inv_w2) / (1.0 + l);
                    c * (ld / l)
                } else if l.is_infinite() {
                    Vec3::ONE
                } else {
                    Vec3::ZERO
                }
            }
            Self::Aces => {
                let f = |x: f32| (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
                // The rational saturates at 2.51/2.43 > 1; guard ∞/∞ for infinite input.
                Vec3::new(f(c.x.min(1e6)), f(c.y.min(1e6)), f(c.z.min(1e6)))
            }
            Self::KhronosPbrNeutral => khronos_pbr_neutral(c),
        };
        out.clamp(Vec3::ZERO, Vec3::ONE)
    }
}

/// Khronos PBR Neutral (spec §"Implementation"): with `x = min(r, g, b)`, subtract the
/// offset `x − 6.25 x²` (x < 0.08) or 0.04; if the peak `p = max` is below
/// `s = 0.8 − 0.04`, done; else scale to `p_n = 1 − d² / (p + d − s)` with `d = 1 − s`, and
/// blend towards white `p_n` by `g = 1 − 1 / (0.15 (p − p_n) + 1)`.
fn khronos_pbr_neutral(c: Vec3) -> Vec3 {
    const START_COMPRESSION: f32 = 0.8 - 0.04;
    const DESATURATION: f32 = 0.15;
    let x = c.min_element();
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = c - Vec3::splat(offset);
    let peak = c.max_element();
    if peak < START_COMPRESSION {
        return c;
    }
    if !peak.is_finite() {
        return Vec3::ONE;
    }
    let d = 1.0 - START_COMPRESSION;
    let new_peak = 1.0 - d * d / (peak + d - START_COMPRESSION);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    c + (Vec3::splat(new_peak) - c) * g
}

/// sRGB opto-electronic transfer function (IEC 61966-2-1:1999 §5.2, "linear → non-linear"):
/// `12.92 v` for `v ≤ 0.0031308`, else `1.055 v^(1/2.4) − 0.055`. Input clamped to [0, 1].
#[inline]
pub fn srgb_oetf(v: f32) -> f32 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    if v <= 0.003_130_8 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

/// Develop a linear Rec. 709 image (row-major, as from `Film::to_linear_srgb`) into 8-bit
/// sRGB: clip negatives → exposure → tone map → clamp → OETF → `round(255 v)`.
pub fn develop(linear_srgb: &[Vec3], exposure: Exposure, tone: ToneMap) -> Vec<[u8; 3]> {
    develop_scaled(linear_srgb, exposure_scale(linear_srgb, exposure), tone)
}

/// [`develop`] with the exposure multiplier given (as [`exposure_scale`] or
/// [`exposure_scale_masked`] compute it): the pipeline meters exposure once, before Develop
/// post-processing, and develops with it.
pub fn develop_with_scale(linear_srgb: &[Vec3], scale: f32, tone: ToneMap) -> Vec<[u8; 3]> {
    develop_scaled(linear_srgb, scale, tone)
}

/// As [`develop`], with the exposure scale already chosen (see [`exposure_scale_masked`]).
pub fn develop_scaled(linear_srgb: &[Vec3], scale: f32, tone: ToneMap) -> Vec<[u8; 3]> {
    linear_srgb
        .iter()
        .map(|&c| {
            let c = Vec3::new(
                if c.x.is_nan() { 0.0 } else { c.x.max(0.0) },
                if c.y.is_nan() { 0.0 } else { c.y.max(0.0) },
                if c.z.is_nan() { 0.0 } else { c.z.max(0.0) },
            );
            let t = tone.apply(c * scale);
            t.to_array().map(|v| (srgb_oetf(v) * 255.0).round().clamp(0.0, 255.0) as u8)
        })
        .collect()
}

/// Straight (un-premultiplied) colour of a premultiplied image: `c / α` where α > 0, and 0
/// where α = 0 (nothing covers the pixel: any colour there, e.g. light a fog adds in front
/// of a transparent background, has no straight value). What a transparent film tone maps
/// for its RGBA PNG, which stores straight alpha.
pub fn unpremultiply(premultiplied: &[Vec3], alpha: &[f32]) -> Vec<Vec3> {
    premultiplied
        .iter()
        .zip(alpha)
        .map(|(&c, &a)| if a > 0.0 && a.is_finite() { c / a } else { Vec3::ZERO })
        .collect()
}

/// 8-bit RGBA pixels of an RGBA PNG (straight alpha): the developed colour with
/// `round(255 α)` (α clamped to [0, 1]; NaN → 0); a pixel whose 8-bit alpha is 0 gets colour
/// 0 too, so fully transparent pixels carry no stray colour.
pub fn with_alpha8(display: &[[u8; 3]], alpha: &[f32]) -> Vec<[u8; 4]> {
    display
        .iter()
        .zip(alpha)
        .map(|(&[r, g, b], &a)| {
            let a = if a.is_nan() { 0.0 } else { a.clamp(0.0, 1.0) };
            let a8 = (a * 255.0).round() as u8;
            if a8 == 0 { [0, 0, 0, 0] } else { [r, g, b, a8] }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masked_auto_exposure_ignores_masked_out_pixels() {
        // Half the pixels at Y = 0.02 (the asset), half at Y = 50 (a bright sky).
        let img: Vec<Vec3> =
            (0..1000).map(|i| Vec3::splat(if i % 2 == 0 { 0.02 } else { 50.0 })).collect();
        let mask: Vec<bool> = (0..1000).map(|i| i % 2 == 0).collect();
        let s = exposure_scale_masked(&img, Some(&mask), Exposure::Auto);
        // Only the asset counts: 0.18 / 0.02 = 9 (f32 round-off of ln/exp: 1e-4 relative).
        assert!((s / 9.0 - 1.0).abs() < 1e-4, "masked scale {s}");
        let all = exposure_scale(&img, Exposure::Auto);
        assert!(all < 1.0, "unmasked, the sky dominates: {all}");
        // An offset multiplies the automatic scale by 2^ev (exact in f32 for 2^-1).
        let rel = exposure_scale_masked(&img, Some(&mask), Exposure::Relative(-1.0));
        assert!((rel / s - 0.5).abs() < 1e-6, "relative: {rel} vs {s}");
        // Absolute ignores the image.
        assert_eq!(exposure_scale_masked(&img, Some(&mask), Exposure::Manual(2.0)), 4.0);
        // An empty mask, or a mask of the wrong size, falls back to every pixel.
        let none = vec![false; 1000];
        assert_eq!(exposure_scale_masked(&img, Some(&none), Exposure::Auto), all);
        assert_eq!(exposure_scale_masked(&img, Some(&mask[..10]), Exposure::Auto), all);
    }

    const ALL: [ToneMap; 5] = [
        ToneMap::Clamp,
        ToneMap::Reinhard { white: f32::INFINITY },
        ToneMap::Reinhard { white: 4.0 },
        ToneMap::Aces,
        ToneMap::KhronosPbrNeutral,
    ];

    #[test]
    fn tone_maps_are_monotonic_bounded_and_fix_zero() {
        for tm in ALL {
            assert_eq!(tm.apply(Vec3::ZERO), Vec3::ZERO, "{tm}: 0 must map to 0");
            let mut prev = 0.0f32;
            for k in 1..=4000 {
                // Log-spaced greys 1e-4 … 1e4.
                let x = 10f32.powf(-4.0 + 8.0 * k as f32 / 4000.0);
                let y = tm.apply(Vec3::splat(x));
                assert!(
                    y.cmpge(Vec3::ZERO).all() && y.cmple(Vec3::ONE).all(),
                    "{tm}: apply({x}) = {y} outside [0, 1]"
                );
                // Non-decreasing up to f32 round-off (1e-6).
                assert!(y.x >= prev - 1e-6, "{tm}: not monotonic at {x}: {} < {prev}", y.x);
                prev = y.x;
            }
            let big = tm.apply(Vec3::splat(f32::INFINITY));
            assert!(big.is_finite(), "{tm}: apply(∞) = {big}");
            // Saturated colours also stay in range.
            let sat = tm.apply(Vec3::new(50.0, 0.01, 0.0));
            assert!(sat.cmpge(Vec3::ZERO).all() && sat.cmple(Vec3::ONE).all(), "{tm}: {sat}");
        }
    }

    #[test]
    fn reinhard_white_point_maps_to_one() {
        for white in [1.0f32, 2.5, 11.2] {
            let y = ToneMap::Reinhard { white }.apply(Vec3::splat(white));
            // L(1 + L/L²)/(1 + L) = 1 exactly; f32 round-off ~1e-7.
            assert!((y - Vec3::ONE).abs().max_element() < 1e-6, "white {white} → {y}");
            let below = ToneMap::Reinhard { white }.apply(Vec3::splat(0.9 * white));
            assert!(below.x < 1.0, "white {white}: 0.9·white → {below} must stay below 1");
        }
        // Simple Reinhard: 1 → 1/2.
        let half = ToneMap::Reinhard { white: f32::INFINITY }.apply(Vec3::ONE);
        assert!((half.x - 0.5).abs() < 1e-6, "simple Reinhard(1) = {half}");
    }

    #[test]
    fn khronos_neutral_matches_spec_formula() {
        // Hand-evaluated from the spec formula (see khronos_pbr_neutral docs):
        // 0.5 grey: offset 0.04 → 0.46 (below 0.76: no compression).
        // 0.05 grey: offset 0.05 − 6.25·0.05² = 0.034375 → 0.015625.
        // 2.0 grey: → 1.96; p_n = 1 − 0.0576/1.44 = 0.96; grey stays grey → 0.96.
        // (2, 1, 0.5): → (1.96, 0.96, 0.46)·(0.96/1.96), g = 1 − 1/1.15,
        //   → (0.96, 0.534091, 0.321135).
        let cases = [
            (Vec3::splat(0.5), Vec3::splat(0.46)),
            (Vec3::splat(0.05), Vec3::splat(0.015625)),
            (Vec3::splat(2.0), Vec3::splat(0.96)),
            (Vec3::new(2.0, 1.0, 0.5), Vec3::new(0.96, 0.534_091, 0.321_135)),
        ];
        for (input, want) in cases {
            let got = ToneMap::KhronosPbrNeutral.apply(input);
            // 2e-6: hand values are rounded to 6 decimals; f32 arithmetic adds ~1e-7.
            assert!(
                (got - want).abs().max_element() < 2e-6,
                "neutral({input}) = {got}, want {want}"
            );
        }
        // Continuity at the compression start (peak 0.76 ↔ input 0.8).
        let a = ToneMap::KhronosPbrNeutral.apply(Vec3::splat(0.8 - 1e-4));
        let b = ToneMap::KhronosPbrNeutral.apply(Vec3::splat(0.8 + 1e-4));
        // Slope ≤ 1 on both sides, so a 2e-4 step moves ≤ 2e-4 (+ round-off).
        assert!((b.x - a.x).abs() < 2.5e-4, "neutral discontinuous at 0.8: {a} vs {b}");
    }

    #[test]
    fn aces_matches_narkowicz_values() {
        // x = 1: 2.54 / 3.16; x = 0.18: 0.086724 / 0.324932 (hand-evaluated).
        for (x, want) in [(1.0f32, 2.54f32 / 3.16), (0.18, 0.086_724 / 0.324_932)] {
            let got = ToneMap::Aces.apply(Vec3::splat(x)).x;
            // f32 rational evaluation: 1e-6.
            assert!((got - want).abs() < 1e-6, "aces({x}) = {got}, want {want}");
        }
    }

    #[test]
    fn srgb_oetf_is_continuous_at_knee() {
        let knee = 0.003_130_8f32;
        let lin = 12.92 * knee;
        let pow = 1.055 * knee.powf(1.0 / 2.4) - 0.055;
        // The standard's rounded constants leave a jump of ≈ 1e-7 (far below one 8-bit step,
        // 3.9e-3); 1e-6 allows that plus f32 powf error.
        assert!((lin - pow).abs() < 1e-6, "OETF pieces at knee: {lin} vs {pow}");
        let (a, b) = (srgb_oetf(knee * (1.0 - 1e-4)), srgb_oetf(knee * (1.0 + 1e-4)));
        // Slope there is 12.92: a ±1e-4 relative step moves ~8e-6.
        assert!((b - a).abs() < 2e-5, "OETF around knee: {a} → {b}");
        assert_eq!(srgb_oetf(0.0), 0.0, "OETF(0)");
        assert!((srgb_oetf(1.0) - 1.0).abs() < 1e-6, "OETF(1) = {}", srgb_oetf(1.0));
        // Mid-grey 0.18 → 0.4613561 (IEC formula evaluated in f64).
        assert!((srgb_oetf(0.18) - 0.461_356_1).abs() < 1e-6, "OETF(0.18) = {}", srgb_oetf(0.18));
    }

    #[test]
    fn auto_exposure_maps_uniform_image_to_key() {
        for l in [1e-3f32, 0.5, 7.0, 2e4] {
            let img = vec![Vec3::splat(l); 64];
            let s = exposure_scale(&img, Exposure::Auto);
            // Grey (l, l, l) has luminance l·(sum of weights = 1 ± 1e-7): 1e-5 relative.
            assert!(
                ((s * l / 0.18) - 1.0).abs() < 1e-5,
                "uniform L = {l}: scale {s}, want {}",
                0.18 / l
            );
        }
        // Zero / non-finite pixels are ignored.
        let img = [Vec3::splat(2.0), Vec3::ZERO, Vec3::splat(f32::NAN), Vec3::splat(f32::INFINITY)];
        let s = exposure_scale(&img, Exposure::Auto);
        assert!((s - 0.09).abs() < 1e-6, "ignoring bad pixels: scale {s}, want 0.09");
        assert_eq!(exposure_scale(&[Vec3::ZERO], Exposure::Auto), 1.0, "black image → 1");
        assert_eq!(exposure_scale(&img, Exposure::Manual(-2.0)), 0.25, "manual −2 EV");
    }

    #[test]
    fn unpremultiply_and_alpha8_guard_empty_pixels() {
        let c = [Vec3::new(0.25, 0.5, 0.125), Vec3::splat(0.3), Vec3::ONE, Vec3::ONE];
        let a = [0.5, 0.0, f32::NAN, 1.0];
        let s = unpremultiply(&c, &a);
        // Halving and doubling are exact in f32.
        assert_eq!(s[0], Vec3::new(0.5, 1.0, 0.25), "c / α");
        assert_eq!(s[1], Vec3::ZERO, "α = 0: no straight colour (no division by 0)");
        assert_eq!(s[2], Vec3::ZERO, "α NaN: guarded");
        assert_eq!(s[3], Vec3::ONE, "α = 1 unchanged");
        let d = [[10, 20, 30], [40, 50, 60], [70, 80, 90], [1, 2, 3]];
        let rgba = with_alpha8(&d, &[0.5, 0.001, f32::NAN, 2.0]);
        assert_eq!(rgba[0], [10, 20, 30, 128], "round(127.5) = 128");
        assert_eq!(rgba[1], [0, 0, 0, 0], "α8 = 0: colour cleared");
        assert_eq!(rgba[2], [0, 0, 0, 0], "NaN α → transparent");
        assert_eq!(rgba[3], [1, 2, 3, 255], "α clamped to 1");
    }

    #[test]
    fn develop_clips_negatives_and_rounds() {
        let img = [Vec3::new(-1.0, 0.5, 2.0), Vec3::splat(f32::NAN), Vec3::splat(0.18)];
        let out = develop(&img, Exposure::Manual(0.0), ToneMap::Clamp);
        // OETF(0.5) = 0.735357 → 187.52 → 188; OETF(0.18) → 117.65 → 118.
        assert_eq!(out, vec![[0, 188, 255], [0, 0, 0], [118, 118, 118]], "develop {img:?}");
    }

    #[test]
    fn tone_map_names_round_trip() {
        for tm in ALL {
            let name = tm.to_string();
            assert_eq!(name.parse::<ToneMap>(), Ok(tm), "parse(display({tm:?})) via {name:?}");
        }
        assert_eq!("neutral".parse::<ToneMap>(), Ok(ToneMap::KhronosPbrNeutral), "alias neutral");
        assert_eq!(
            "Reinhard:2".parse::<ToneMap>(),
            Ok(ToneMap::Reinhard { white: 2.0 }),
            "white arg"
        );
        assert!("filmic".parse::<ToneMap>().is_err(), "unknown name rejected");
        assert!("reinhard:-1".parse::<ToneMap>().is_err(), "negative white rejected");
    }
}
