//! Loader tests for the sky and the sun: `[sky]`/`[sun]`, glTF scene extras, and the
//! command-line flag helpers.

#[macro_use]
mod common;

use brume::scene::*;
use common::loading::*;

// ---------------------------------------------------------------- sky and sun

/// Asserts `f` gives an InvalidValue for `key`; returns the message.
fn expect_sky_err(rel: &str, key: &str) -> String {
    let e = expect_scene_err(&fixture(rel));
    let msg = e.to_string();
    let inner = e.innermost();
    assert!(
        matches!(&inner.kind, SceneErrorKind::InvalidValue { key: k, .. } if k == key),
        "{rel}: want InvalidValue for {key}, got {msg}"
    );
    msg
}

fn angles_of(sun: Option<&SunDesc>) -> Option<(f32, f32)> {
    match sun.map(|s| &s.position) {
        Some(SunPosition::Direction(d)) => Some(sky_spec::sun_angles(glam::Vec3::from_array(*d))),
        Some(SunPosition::Angles { elevation_deg, azimuth_deg }) => {
            Some((*elevation_deg, *azimuth_deg))
        }
        _ => None,
    }
}

#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn fogfield_scene_extras_sky_and_sun() {
    let d = shared_or_skip!("fogfield_scene_extras_sky_and_sun");
    let path = d.join("peers/scenes/fogfield.gltf");
    assert!(path.is_file(), "shared asset {} is missing", path.display());
    let s = load_ok(&path);
    assert_eq!(
        s.sky,
        Some(SkyDesc {
            model: SkyModelDesc::HosekWilkie,
            turbidity: Some(3.0),
            ground_albedo: Some(0.3)
        }),
        "sky from extras"
    );
    // sun_direction_yup = (0.538986, 0.342020, -0.769751): elevation 20°, azimuth −55°
    // (35° right of the camera's −Z view).
    let want = glam::Vec3::new(0.538_985_55, 0.342_020_15, -0.769_751_1).normalize();
    let got = match s.sun.as_ref().map(|s| &s.position) {
        Some(SunPosition::Direction(d)) => glam::Vec3::from_array(*d),
        other => panic!("sun position from sun_direction_yup: {other:?}"),
    };
    assert!((got - want).length() < 1e-6, "sun direction {got}");
    let (e, a) = angles_of(s.sun.as_ref()).unwrap_or((f32::NAN, f32::NAN));
    assert!((e - 20.0).abs() < 1e-3 && (a + 55.0).abs() < 1e-3, "angles ({e}, {a})"); // f32 trig
    assert!(s.sun.as_ref().is_some_and(|s| s.enabled && s.angular_diameter_deg.is_none()), "sun");
    assert!(
        !s.info.warnings.iter().any(|w| w.contains("disagree") || w.contains("sky_model")),
        "sun_elevation_deg agrees with the direction: {:?}",
        s.info.warnings
    );
    // The Blender sun lamp is still a light here (the renderer decides; see docs-sky.md).
    assert!(s.lights.iter().any(|l| matches!(l.kind, LightKind::Directional { .. })), "lamp");
}

#[test]
fn good_sky_extras_fixture() {
    let s = load_ok(&fixture("good/sky_extras.gltf"));
    assert_eq!(
        s.sky,
        Some(SkyDesc {
            model: SkyModelDesc::HosekWilkie,
            turbidity: Some(5.0),
            ground_albedo: Some(0.1)
        }),
        "sky"
    );
    let (e, a) = angles_of(s.sun.as_ref()).unwrap_or((f32::NAN, f32::NAN));
    assert!((e - 30.0).abs() < 1e-3 && (a + 90.0).abs() < 1e-3, "sun ({e}, {a})"); // f32 trig
    assert!(s.info.warnings.is_empty(), "Blender's own keys are ignored: {:?}", s.info.warnings);
}

#[test]
fn sky_keys_without_sky_model_warn() {
    let s = load_ok(&fixture("good/sky_extras_no_model.gltf"));
    assert!(s.sky.is_none() && s.sun.is_none(), "no sky without sky_model");
    let w = s.info.warnings.join(" | ");
    assert!(w.contains("sky_model") && w.contains("turbidity"), "warned: {w}");
}

#[test]
fn bad_sky_extras_negative_turbidity() {
    let e = expect_err(&fixture("bad/sky_extras_negative_turbidity.gltf"), load_gltf);
    let msg = e.to_string();
    assert!(
        matches!(&e.kind, SceneErrorKind::InvalidValue { key, .. } if key == "scenes[0].extras.turbidity"),
        "key: {msg}"
    );
    assert!(msg.contains("-1") && msg.contains("sky_scene"), "value and scene: {msg}");
}

#[test]
fn good_sky_toml_every_model_and_sun_form() {
    let sky = |rel: &str| -> (Option<SkyDesc>, Option<SunDesc>) {
        let s = load_scene_ok(&fixture(rel));
        (s.sky, s.sun)
    };
    let (k, u) = sky("good/sky_hosek.toml");
    assert_eq!(
        k,
        Some(SkyDesc {
            model: SkyModelDesc::HosekWilkie,
            turbidity: Some(3.0),
            ground_albedo: Some(0.3)
        }),
        "hosek"
    );
    assert_eq!(
        u,
        Some(SunDesc {
            position: SunPosition::Angles { elevation_deg: 20.0, azimuth_deg: 35.0 },
            angular_diameter_deg: Some(0.5358),
            enabled: true
        }),
        "angles"
    );
    let (k, u) = sky("good/sky_preetham.toml");
    assert_eq!(
        k,
        Some(SkyDesc { model: SkyModelDesc::Preetham, turbidity: Some(12.0), ground_albedo: None }),
        "preetham, turbidity outside the fitted range accepted"
    );
    let want = glam::Vec3::new(0.3, 0.5, 0.8).normalize();
    assert!(
        matches!(u.map(|u| u.position), Some(SunPosition::Direction(d)) if (glam::Vec3::from_array(d) - want).length() < 1e-6),
        "direction normalised"
    );
    let (k, u) = sky("good/sky_perez_clearness.toml");
    assert_eq!(
        k.map(|k| k.model),
        Some(SkyModelDesc::PerezClearness { epsilon: 1.8, delta: 0.2 }),
        "perez ε/Δ"
    );
    assert_eq!(
        u.map(|u| u.position),
        Some(SunPosition::Geographic {
            year: 2024,
            month: 6,
            day: 21,
            hour_utc: 12.5,
            latitude_deg: 48.1,
            longitude_deg: 11.6
        }),
        "geographic with time_utc"
    );
    let (k, u) = sky("good/sky_perez_irradiance.toml");
    assert_eq!(
        k.map(|k| k.model),
        Some(SkyModelDesc::PerezIrradiance {
            direct_normal_w_m2: 700.0,
            diffuse_horizontal_w_m2: 120.0
        }),
        "perez irradiance"
    );
    assert!(
        matches!(u.map(|u| u.position), Some(SunPosition::Geographic { month: 2, day: 29, hour_utc, .. }) if hour_utc == 6.25),
        "geographic with hour_utc"
    );
    let (k, u) = sky("good/sky_uniform.toml");
    assert_eq!(k.map(|k| k.model), Some(SkyModelDesc::Uniform([0.5, 0.6, 0.8])), "uniform");
    assert!(u.is_none(), "no sun");
    let (k, u) = sky("good/sky_none.toml");
    assert_eq!(k.map(|k| k.model), Some(SkyModelDesc::None), "none");
    assert!(u.is_some_and(|u| !u.enabled), "disabled sun");
    let (k, u) = sky("good/sun_only.toml");
    assert!(k.is_none(), "[sun] without [sky]: no SkyDesc (renderer default)");
    assert_eq!(
        u.map(|u| u.position),
        Some(SunPosition::Angles { elevation_deg: 10.0, azimuth_deg: 0.0 }),
        "default azimuth 0"
    );
}

#[test]
fn scene_file_sky_overrides_asset_extras() {
    let s = load_scene_ok(&fixture("good/sky_override.toml"));
    assert_eq!(
        s.sky,
        Some(SkyDesc { model: SkyModelDesc::Preetham, turbidity: Some(4.0), ground_albedo: None }),
        "scene file [sky] wins over the asset's sky_model"
    );
    let (e, _) = angles_of(s.sun.as_ref()).unwrap_or((f32::NAN, 0.0));
    assert!((e - 30.0).abs() < 1e-3, "no [sun]: the asset's sun is kept ({e})"); // f32 trig
}

#[test]
fn bad_sky_toml_fixtures_name_the_key() {
    let m = expect_sky_err("bad/sky_unknown_model.toml", "sky.model");
    assert!(m.contains("nishita"), "shows the value: {m}");
    let m = expect_sky_err("bad/sky_negative_turbidity.toml", "sky.turbidity");
    assert!(m.contains("-1"), "shows the value: {m}");
    let m = expect_sky_err("bad/sky_albedo_out_of_range.toml", "sky.ground_albedo");
    assert!(m.contains("1.5"), "shows the value: {m}");
    let m = expect_sky_err("bad/sky_albedo_on_preetham.toml", "sky.ground_albedo");
    assert!(m.contains("preetham"), "says which model: {m}");
    let m = expect_sky_err("bad/sky_perez_no_pair.toml", "sky.clearness");
    assert!(m.contains("direct_normal"), "names both forms: {m}");
    let m = expect_sky_err("bad/sun_two_positions.toml", "sun.direction");
    assert!(m.contains("elevation_deg"), "names the other form: {m}");
    let m = expect_sky_err("bad/sun_elevation_95.toml", "sun.elevation_deg");
    assert!(m.contains("95"), "shows the value: {m}");
    let m = expect_sky_err("bad/sun_bad_date.toml", "sun.date");
    assert!(m.contains("2024-13-01") && m.contains("month"), "shows the value: {m}");
    let m = expect_sky_err("bad/sky_envmap_missing.toml", "sky.path");
    assert!(m.contains("no_such_sky.exr"), "names the map: {m}");
    let m = expect_sky_err("bad/sky_envmap_negative_scale.toml", "sky.scale");
    assert!(m.contains("-2"), "shows the value: {m}");
    let m = expect_sky_err("bad/sky_envmap_no_path.toml", "sky.path");
    assert!(m.contains(".exr or .hdr"), "says what is needed: {m}");
}

#[test]
fn sky_flag_helpers() {
    assert_eq!(sky_from_flags(None, None, None), Ok(None), "no flags");
    assert_eq!(
        sky_from_flags(Some("hosek"), Some(4.0), Some(0.2)),
        Ok(Some(SkyDesc {
            model: SkyModelDesc::HosekWilkie,
            turbidity: Some(4.0),
            ground_albedo: Some(0.2)
        })),
        "hosek"
    );
    let err = |r: Result<Option<SkyDesc>, String>| r.err().unwrap_or_default();
    for (r, flag, what) in [
        (sky_from_flags(None, Some(3.0), None), "--turbidity", "add --sky MODEL"),
        (sky_from_flags(None, None, Some(0.3)), "--albedo", "add --sky MODEL"),
        (sky_from_flags(Some("nishita"), None, None), "--sky `nishita`", "unknown sky model"),
        (sky_from_flags(Some("hosek"), Some(-1.0), None), "--turbidity", "-1"),
        (sky_from_flags(Some("hosek"), Some(f32::INFINITY), None), "--turbidity", "finite"),
        (sky_from_flags(Some("hosek"), None, Some(1.5)), "--albedo", "1.5"),
        (sky_from_flags(Some("preetham"), None, Some(0.3)), "--albedo", "preetham"),
        (sky_from_flags(Some("uniform:1,1,1"), Some(3.0), None), "--turbidity", "uniform"),
        (sky_from_flags(Some("uniform"), None, None), "--sky `uniform`", "colour"),
        (sky_from_flags(Some("uniform:1,x,1"), None, None), "--sky", "not a number"),
        (sky_from_flags(Some("uniform:1,2"), None, None), "--sky", "R,G,B"),
        (sky_from_flags(Some("uniform:-1,0,0"), None, None), "--sky", "≥ 0"),
        (sky_from_flags(Some("perez"), None, None), "--sky `perez`", "CLEARNESS"),
        (sky_from_flags(Some("perez:0.5,0.2"), None, None), "--sky", "clearness"),
        (sky_from_flags(Some("perez:1.5"), None, None), "--sky", "CLEARNESS,BRIGHTNESS"),
        (sky_from_flags(Some("perez:foo=1"), None, None), "--sky", "unknown key `foo`"),
        (sky_from_flags(Some("perez:clearness=2,clearness=3"), None, None), "--sky", "twice"),
        (sky_from_flags(Some("perez:clearness=2,1"), None, None), "--sky", "key=value"),
        (sky_from_flags(Some("perez:clearness=2"), None, None), "--sky", "brightness"),
        (sky_from_flags(Some("preetham:3"), None, None), "--sky", "no parameters"),
    ] {
        let e = err(r);
        assert!(e.starts_with(flag) && e.contains(what), "want `{flag}` … `{what}`: {e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
    assert_eq!(
        parse_sky_model("uniform:0.5,0.6,0.8"),
        Ok(SkyModelDesc::Uniform([0.5, 0.6, 0.8])),
        "uniform colour"
    );
    assert_eq!(parse_sky_model("uniform:0.5"), Ok(SkyModelDesc::Uniform([0.5; 3])), "grey");
    assert_eq!(
        parse_sky_model("perez:1.8,0.2"),
        Ok(SkyModelDesc::PerezClearness { epsilon: 1.8, delta: 0.2 }),
        "perez positional"
    );
    assert_eq!(
        parse_sky_model("perez:direct_normal=700,diffuse_horizontal=120"),
        Ok(SkyModelDesc::PerezIrradiance {
            direct_normal_w_m2: 700.0,
            diffuse_horizontal_w_m2: 120.0
        }),
        "perez irradiance"
    );
    assert_eq!(parse_sky_model("HOSEK_WILKIE"), Ok(SkyModelDesc::HosekWilkie), "Blender name");
    assert_eq!(parse_sky_model("none"), Ok(SkyModelDesc::None), "none");
    assert!(parse_sky_model("").is_err_and(|e| e.contains("--sky")), "empty");
}

#[test]
fn sun_flag_helpers() {
    assert_eq!(sun_from_flags(None, None, false), Ok(None), "no flags");
    assert_eq!(
        sun_from_flags(Some(20.0), Some(35.0), false),
        Ok(Some(SunDesc {
            position: SunPosition::Angles { elevation_deg: 20.0, azimuth_deg: 35.0 },
            angular_diameter_deg: None,
            enabled: true
        })),
        "angles"
    );
    assert!(
        sun_from_flags(Some(20.0), None, true).is_ok_and(|s| s.is_some_and(|s| !s.enabled
            && s.position == SunPosition::Angles { elevation_deg: 20.0, azimuth_deg: 0.0 })),
        "--no-sun with a position"
    );
    let err = |r: Result<Option<SunDesc>, String>| r.err().unwrap_or_default();
    for (r, flag, what) in [
        (sun_from_flags(Some(95.0), None, false), "--sun-elevation", "95"),
        (sun_from_flags(Some(-90.5), None, false), "--sun-elevation", "-90.5"),
        (sun_from_flags(Some(f32::NAN), None, false), "--sun-elevation", "NaN"),
        (sun_from_flags(None, Some(35.0), false), "--sun-elevation", "--sun-azimuth"),
        (sun_from_flags(Some(20.0), Some(f32::INFINITY), false), "--sun-azimuth", "finite"),
        (sun_from_flags(None, None, true), "--no-sun", "--sun-elevation"),
    ] {
        let e = err(r);
        assert!(e.starts_with(flag) && e.contains(what), "want `{flag}` … `{what}`: {e}");
    }
}
