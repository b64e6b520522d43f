//! One validator behind three syntaxes (issue #12 item 3, "parse once"): the same mistake
//! made in a scene file (TOML), in glTF extras and on the command line gives the same
//! message from the one `build` of `SkyParams` / `SunParams` / `MediumParams`, each naming
//! the key as the user typed it in that syntax.

use brume::scene::medium::medium_from_extras;
use brume::scene::scene_file::parse_scene_str;
use brume::scene::sky_spec::{sky_from_extras, sky_from_flags};
use brume::scene::*;
use serde_json::json;
use std::path::PathBuf;

/// The (key, message) of a scene-file value error; panics (a test failure) otherwise.
fn toml_err(text: &str) -> (String, String) {
    match parse_scene_str(text) {
        Err(SceneErrorKind::InvalidValue { key, message }) => (key, message),
        other => panic!("{text:?}: expected an InvalidValue, got {other:?}"),
    }
}

fn medium_extras_err(v: serde_json::Value) -> ParamError {
    match medium_from_extras(&v, |f: &str| PathBuf::from(f)) {
        Err(e) => e,
        Ok(found) => panic!("{v}: expected an error, got {found:?}"),
    }
}

fn sky_extras_err(v: serde_json::Value) -> ParamError {
    match sky_from_extras(&v) {
        Err(e) => e,
        Ok(found) => panic!("{v}: expected an error, got {found:?}"),
    }
}

/// `err` is `"<prefix><message>"`: the flag syntax quotes the key, the other two carry
/// the same message.
fn assert_flag_err(err: Result<impl std::fmt::Debug, String>, prefix: &str, message: &str) {
    let err = match err {
        Err(e) => e,
        Ok(v) => panic!("expected an error starting {prefix:?}, got {v:?}"),
    };
    assert_eq!(err, format!("{prefix}{message}"), "flag error names the flag, same message");
}

#[test]
fn hg_asymmetry_out_of_range() {
    let (key, message) = toml_err("[[medium]]\nsigma_s = 0.1\ng = 1.5\n");
    assert_eq!(key, "medium[0].g", "TOML key");
    let e = medium_extras_err(json!({"participating_medium": "homogeneous",
        "sigma_s_per_m": 0.1, "hg_g": 1.5}));
    assert_eq!((e.key.as_str(), &e.message), ("hg_g", &message), "extras key, same message");
    assert_flag_err(parse_fog_spec("sigma_s=0.1,g=1.5"), "--fog `g=1.5`: ", &message);
}

#[test]
fn g_with_a_droplet_size_quotes_g_not_an_internal_name() {
    let (key, message) = toml_err("[[medium]]\nsigma_s = 0.1\ng = 0.5\ndroplet_um = 10\n");
    assert_eq!(key, "medium[0].droplet_um", "TOML key");
    assert!(message.contains("`g`"), "names the TOML key g: {message}");
    let e = medium_extras_err(json!({"participating_medium": "homogeneous",
        "sigma_s_per_m": 0.1, "hg_g": 0.5, "droplet_um": 10}));
    assert_eq!(e.key, "droplet_um", "extras key");
    assert!(e.message.contains("`hg_g`") && !e.message.contains("`g`"), "{}", e.message);
    let fog = parse_fog_spec("sigma_s=0.1,g=0.5,droplet=10um").err().unwrap_or_default();
    assert!(
        fog.starts_with("--fog `droplet=10um`: ") && fog.contains("`g`"),
        "fog quotes what was typed: {fog}"
    );
    assert!(!fog.contains("sigma_s_per_m") && !fog.contains("hg_g"), "{fog}");
}

#[test]
fn visibility_must_be_positive() {
    let (key, message) = toml_err("[[medium]]\nvisibility_m = -3\n");
    assert_eq!(key, "medium[0].visibility_m", "TOML key as typed");
    let e = medium_extras_err(json!({"participating_medium": "homogeneous", "visibility_m": -3}));
    assert_eq!((e.key.as_str(), &e.message), ("visibility_m", &message), "extras");
    assert_flag_err(parse_fog_spec("visibility=-3m"), "--fog `visibility=-3m`: ", &message);
    let (key, with_unit) = toml_err("[[medium]]\nvisibility = \"-3m\"\n");
    assert_eq!((key.as_str(), &with_unit), ("medium[0].visibility", &message), "unit form");
}

#[test]
fn no_coefficients_names_each_syntax_keys() {
    let (_, message) = toml_err("[[medium]]\nname = \"x\"\n");
    assert!(message.contains("`sigma_s`") && message.contains("`visibility`"), "{message}");
    let e = medium_extras_err(json!({"participating_medium": "homogeneous"}));
    assert!(
        e.message.contains("`sigma_s_per_m`") && e.message.contains("`visibility_m`"),
        "extras spelling: {}",
        e.message
    );
}

#[test]
fn turbidity_must_be_positive() {
    let (key, message) = toml_err("[sky]\nmodel = \"hosek\"\nturbidity = -1\n");
    assert_eq!(key, "sky.turbidity", "TOML key");
    let e = sky_extras_err(json!({"sky_model": "hosek", "turbidity": -1}));
    assert_eq!((e.key.as_str(), &e.message), ("turbidity", &message), "extras");
    assert_flag_err(sky_from_flags(Some("hosek"), Some(-1.0), None), "--turbidity: ", &message);
}

#[test]
fn a_key_the_model_does_not_use() {
    let (key, message) = toml_err("[sky]\nmodel = \"preetham\"\nground_albedo = 0.3\n");
    assert_eq!(key, "sky.ground_albedo", "TOML key");
    let e = sky_extras_err(json!({"sky_model": "preetham", "ground_albedo": 0.3}));
    assert_eq!((e.key.as_str(), &e.message), ("ground_albedo", &message), "extras");
    assert_flag_err(sky_from_flags(Some("preetham"), None, Some(0.3)), "--albedo: ", &message);
}

#[test]
fn unknown_sky_model() {
    let (key, message) = toml_err("[sky]\nmodel = \"nishita\"\n");
    assert_eq!(key, "sky.model", "TOML key");
    assert!(message.starts_with("unknown sky model \"nishita\""), "{message}");
    let e = sky_extras_err(json!({"sky_model": "nishita"}));
    assert_eq!((e.key.as_str(), &e.message), ("sky_model", &message), "extras");
    assert_flag_err(sky_from_flags(Some("nishita"), None, None), "--sky `nishita`: ", &message);
}

#[test]
fn sun_elevation_out_of_range() {
    let (key, message) = toml_err("[sun]\nelevation_deg = 95\n");
    assert_eq!(key, "sun.elevation_deg", "TOML key");
    let e = sky_extras_err(json!({"sky_model": "hosek", "sun_elevation_deg": 95}));
    assert_eq!((e.key.as_str(), &e.message), ("sun_elevation_deg", &message), "extras");
    assert_flag_err(
        brume::scene::sun_from_flags(Some(95.0), None, false),
        "--sun-elevation: ",
        &message,
    );
}

#[test]
fn toml_lists_every_unknown_key_of_the_shared_structs() {
    // Keys renamed for the user (`base_height`, `direct_normal`) are what the suggestions
    // offer, not the field names behind them.
    let text = "[sky]\nmodel = \"perez\"\ndirect_normall = 700\n\n[[medium]]\nsigma_s = 1\n\
                scale_heigth = 20\nbase_height_m = 1\n";
    let keys = match parse_scene_str(text) {
        Err(SceneErrorKind::UnknownKeys { keys }) => keys,
        other => panic!("expected UnknownKeys, got {other:?}"),
    };
    let found: Vec<(&str, Option<&str>)> =
        keys.iter().map(|k| (k.key.as_str(), k.suggestion.as_deref())).collect();
    assert_eq!(
        found,
        [
            ("direct_normall", Some("direct_normal")),
            ("scale_heigth", Some("scale_height")),
            ("base_height_m", Some("base_height")),
        ],
        "every unknown key, in file order, with the user-facing suggestion"
    );
}

#[test]
fn unknown_medium_kind_and_phase_read_the_one_name_table() {
    // TOML reads the names through serde (its message carries the line and column first).
    let (key, message) = toml_err("[[medium]]\nkind = \"fluffy\"\nsigma_s = 1\n");
    assert_eq!(key, "kind", "TOML key");
    let e = medium_extras_err(json!({"participating_medium": "fluffy", "sigma_s_per_m": 1}));
    assert_eq!(e.key, "participating_medium", "extras key");
    assert!(message.ends_with(&e.message), "same message: {message:?} vs {:?}", e.message);
    let (key, message) = toml_err("[[medium]]\nsigma_s = 1\nphase = \"blobby\"\n");
    assert_eq!(key, "phase", "TOML key");
    let e = medium_extras_err(json!({"participating_medium": "homogeneous",
        "sigma_s_per_m": 1, "phase": "blobby"}));
    assert!(message.ends_with(&e.message), "same message: {message:?} vs {:?}", e.message);
    let sf = parse_scene_str("[[medium]]\nsigma_s = 1\nphase = \"henyey-greenstein\"\n");
    assert!(sf.is_ok(), "the alias still reads: {:?}", sf.err());
}
