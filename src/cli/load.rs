//! Loading a scene with the settings it brings, and parsing flag values.

use std::path::Path;

use brume::camera::Aperture;
use brume::scene::{self, LoadedScene, SceneFile};

/// A scene and the settings it brings.
pub(super) struct Prepared {
    pub(super) loaded: LoadedScene,
    pub(super) file: Option<SceneFile>,
}

pub(super) fn load(path: &Path) -> Result<Prepared, brume::Error> {
    let l = brume::app::load_scene_or_asset(path)?;
    Ok(Prepared { loaded: l.loaded, file: l.file })
}

/// A duration: a number with the unit `ms`, `s`, `m` (or `min`) or `h`; a bare number is
/// seconds. Must be finite and positive.
pub fn parse_duration(text: &str) -> Result<std::time::Duration, String> {
    let t = text.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 =
        num.trim().parse().map_err(|_| format!("`{text}` is not a duration (e.g. 30s, 2m)"))?;
    let scale = match unit.trim() {
        "" | "s" | "sec" => 1.0,
        "ms" => 1e-3,
        "m" | "min" => 60.0,
        "h" => 3600.0,
        u => return Err(format!("`{text}`: unknown unit `{u}` (use ms, s, m or h)")),
    };
    let secs = v * scale;
    if !(secs.is_finite() && secs > 0.0 && secs < 1e9) {
        return Err(format!("`{text}` must be a positive, finite duration"));
    }
    Ok(std::time::Duration::from_secs_f64(secs))
}

/// `R,G,B` or a single value `V` (= V,V,V); each finite and ≥ 0.
pub(super) fn parse_rgb(s: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>().map_err(|_| format!("'{}' is not a number", p.trim())))
        .collect::<Result<_, _>>()?;
    let rgb = match v.as_slice() {
        [x] => [*x; 3],
        [r, g, b] => [*r, *g, *b],
        _ => return Err(format!("expected R,G,B or one value, got {} values", v.len())),
    };
    if !rgb.iter().all(|c| c.is_finite() && *c >= 0.0) {
        return Err("each component must be finite and ≥ 0".into());
    }
    Ok(rgb)
}

/// Parses `--aperture`: `f/N` (f-number) or a length (lens radius).
pub(super) fn parse_aperture(text: &str) -> Result<Aperture, String> {
    let t = text.trim();
    let a = if let Some(n) = t.strip_prefix("f/").or_else(|| t.strip_prefix("F/")) {
        let n: f32 = n
            .trim()
            .parse()
            .map_err(|_| format!("--aperture `{text}`: `{n}` is not an f-number"))?;
        Aperture::FNumber { n, focal_length_m: None }
    } else {
        Aperture::Radius(scene::medium::parse_length(t).map_err(|e| format!("--aperture: {e}"))?)
    };
    a.validate().map_err(|e| format!("--aperture `{text}`: {e}"))?;
    Ok(a)
}
