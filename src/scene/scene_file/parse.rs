//! Reading and parsing a scene file: TOML syntax, reserved sections, serde errors mapped to
//! the key at fault, and the top-level validation across sections.

use super::camera::validate_camera;
use super::checks::check_placement;
use super::objects::validate_object;
use super::render::validate_render;
use super::span::{backticked_after, line_col};
use super::{RESERVED_SECTIONS, SceneFile};
use crate::scene::error::{SceneError, SceneErrorKind as K};
use std::path::Path;

/// Reads, parses and validates a scene file (no assets are loaded).
pub fn parse_scene_file(path: &Path) -> Result<SceneFile, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::new(path, K::Io(e)))?;
    parse_scene_str(&text).map_err(|kind| SceneError::new(path, kind))
}

/// Parses and validates scene-file text (for tests and embedded scenes).
pub fn parse_scene_str(text: &str) -> Result<SceneFile, K> {
    // Pass 1: syntax and reserved sections.
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        K::SceneFile(format!("{}{}", location(text, e.span()), e.message().replace('\n', " ")))
    })?;
    for &section in RESERVED_SECTIONS {
        if table.contains_key(section) {
            return Err(K::NotYetSupported { section: section.to_string() });
        }
    }
    // Pass 2: the schema. On failure, every unknown key is reported (with suggestions)
    // before any other error: a typo often causes the others.
    let sf: SceneFile = toml::from_str(text).map_err(|e| {
        let mut unknown = super::unknown::unknown_keys::<SceneFile>(text);
        match unknown.len() {
            0 => map_de_error(text, &e),
            1 => {
                let k = unknown.remove(0);
                K::UnknownKey {
                    key: k.key,
                    line: k.line,
                    column: k.column,
                    suggestion: k.suggestion,
                }
            }
            _ => K::UnknownKeys { keys: unknown },
        }
    })?;
    validate(&sf)?;
    Ok(sf)
}

/// "line L, column C: " for a byte span (1-based), or "" if unknown.
fn location(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    match span.and_then(|s| line_col(text, s.start)) {
        Some((l, c)) => format!("line {l}, column {c}: "),
        None => String::new(),
    }
}

/// Maps a toml deserialisation error to UnknownKey / InvalidValue with the key named.
fn map_de_error(text: &str, e: &toml::de::Error) -> K {
    let msg = e.message().replace('\n', " ");
    let span = e.span();
    let (line, column) = span.clone().and_then(|s| line_col(text, s.start)).unwrap_or((0, 0));
    if let Some(key) = backticked_after(&msg, "unknown field ") {
        return K::UnknownKey { key: key.to_string(), line, column, suggestion: None };
    }
    let key = backticked_after(&msg, "missing field ").map(str::to_string).or_else(|| {
        // The key of the `key = value` line the span points at.
        let start = span.as_ref()?.start;
        let line_start = text.get(..start)?.rfind('\n').map(|i| i + 1).unwrap_or(0);
        let line_text = text.get(line_start..)?.lines().next()?;
        let (k, _) = line_text.split_once('=')?;
        Some(k.trim().to_string())
    });
    K::InvalidValue {
        key: key.unwrap_or_else(|| "?".into()),
        message: format!("{}{msg}", location(text, span)),
    }
}

/// Range checks that serde's types cannot express.
fn validate(sf: &SceneFile) -> Result<(), K> {
    validate_render(&sf.render)?;
    if let Some(g) = &sf.ground {
        super::ground::validate_ground(g)?;
    }
    for (i, a) in sf.assets.iter().enumerate() {
        let key = format!("asset[{i}]");
        if a.path.as_os_str().is_empty() {
            return Err(K::InvalidValue {
                key: format!("{key}.path"),
                message: "must not be empty".into(),
            });
        }
        check_placement(a.translation, a.rotation_deg, a.scale, &key)?;
    }
    if let Some(c) = &sf.camera {
        validate_camera(c)?;
    }
    for (i, l) in sf.lights.iter().enumerate() {
        l.validate(&format!("light[{i}]"))?;
    }
    if let Some(sky) = &sf.sky {
        sky.to_sky_desc()?;
    }
    if let Some(sun) = &sf.sun {
        sun.to_sun_desc()?;
    }
    for (i, m) in sf.media.iter().enumerate() {
        m.to_medium_desc(i, Path::new(""))?;
    }
    for (i, o) in sf.objects.iter().enumerate() {
        validate_object(i, o)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::Scale;
    use super::*;

    #[test]
    fn errors_name_keys() {
        let e = parse_scene_str("[render]\nsppp = 4\n").err();
        assert!(
            matches!(&e, Some(K::UnknownKey { key, line: 2, .. }) if key == "sppp"),
            "unknown key: {e:?}"
        );
        let e = parse_scene_str("[render]\nwidth = -3\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "width"),
            "bad width: {e:?}"
        );
        let e = parse_scene_str("[render]\ntone_map = \"bogus\"\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "tone_map"),
            "bad tone map: {e:?}"
        );
        let e = parse_scene_str("[sun]\nelevation_deg = 95\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "sun.elevation_deg"),
            "sun range: {e:?}"
        );
        let e = parse_scene_str("[sky]\nmodel = \"hosek\"\nturbidty = 3\n").err();
        assert!(
            matches!(&e, Some(K::UnknownKey { key, line: 3, .. }) if key == "turbidty"),
            "unknown sky key: {e:?}"
        );
        let e = parse_scene_str("[sky]\nturbidity = 3\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "sky.model"),
            "model required: {e:?}"
        );
        let e = parse_scene_str("[[medium]]\nsigma = 1\n").err();
        assert!(
            matches!(&e, Some(K::UnknownKey { key, line: 2, .. }) if key == "sigma"),
            "unknown medium key: {e:?}"
        );
        let e = parse_scene_str("[[object]]\nkind = \"torus\"\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "kind"),
            "unknown object kind: {e:?}"
        );
        let e = parse_scene_str("[[asset]]\nscale = 2\n").err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "path"),
            "missing path: {e:?}"
        );
        let e = parse_scene_str("[render\n").err();
        assert!(matches!(&e, Some(K::SceneFile(m)) if m.contains("line 1")), "syntax: {e:?}");
        let e = parse_scene_str(
            "[[light]]\nkind = \"point\"\nposition = [0, 1, 0]\nilluminance = 5.0\n",
        )
        .err();
        assert!(
            matches!(&e, Some(K::InvalidValue { key, .. }) if key == "light[0].illuminance"),
            "wrong field for kind: {e:?}"
        );
    }

    #[test]
    fn optional_means_not_given() {
        let sf =
            parse_scene_str("[render]\nspp = 4\n[[asset]]\npath = \"a.glb\"\nscale = [1, 2, 3]\n");
        let sf = sf.unwrap_or_default();
        assert_eq!(sf.render.spp, Some(4), "given");
        assert_eq!(sf.render.width, None, "not given");
        assert_eq!(
            sf.assets.first().and_then(|a| a.scale),
            Some(Scale::PerAxis([1.0, 2.0, 3.0])),
            "per-axis scale"
        );
    }

    #[test]
    fn analytic_object_keys_are_checked() {
        let ok = "[[object]]\nkind = \"sphere\"\nradius = 0.5\nscale = 2\n\n[[object]]\nkind = \"plane\"\n\n[[object]]\nkind = \"disc\"\nradius = 1\nscale = [2, 1, 2]\n";
        assert!(parse_scene_str(ok).is_ok(), "{:?}", parse_scene_str(ok).err());
        let bad = |text: &str, want: &str| {
            let e = parse_scene_str(text).err();
            assert!(
                matches!(&e, Some(K::InvalidValue { key, .. }) if key == want),
                "{text:?}: expected an error on {want}, got {e:?}"
            );
        };
        bad("[[object]]\nkind = \"sphere\"\nscale = [1, 2, 1]\n", "object[0].scale");
        bad("[[object]]\nkind = \"disc\"\nscale = [1, 1, 3]\n", "object[0].scale");
        bad("[[object]]\nkind = \"sphere\"\nradius = 0\n", "object[0].radius");
        bad("[[object]]\nkind = \"box\"\nradius = 1\n", "object[0].radius");
        bad("[[object]]\nkind = \"sphere\"\nsize = [1, 1, 1]\n", "object[0].size");
        bad("[[object]]\nkind = \"heightfield\"\nsize = [1, 1]\n", "object[0].path");
        bad("[[object]]\nkind = \"heightfield\"\npath = \"x.hgt\"\n", "object[0].size");
        bad(
            "[[object]]\nkind = \"heightfield\"\npath = \"x.hgt\"\nsize = [1, 1]\nheight_scale = -1\n",
            "object[0].height_scale",
        );
        bad("[[object]]\nkind = \"plane\"\npath = \"x.hgt\"\n", "object[0].path");
    }
}
