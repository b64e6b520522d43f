//! Loader tests for participating media: `[[medium]]` in scene files, Blender node
//! extras, KHR_materials_volume and the `--fog` spec.

#[macro_use]
mod common;

use brume::scene::*;
use common::loading::*;
use std::sync::Arc;

// ---------------------------------------------------------------- participating media

/// The world-space axis-aligned bounds of a mesh-bounded medium.
fn medium_world_aabb(m: &MediumDesc) -> Option<(glam::Vec3, glam::Vec3)> {
    let BoundsDesc::Mesh { mesh, transform } = &m.bounds else { return None };
    let pts = mesh.positions.iter().map(|p| transform.transform_point3(*p));
    let lo = pts.clone().fold(glam::Vec3::INFINITY, glam::Vec3::min);
    let hi = pts.fold(glam::Vec3::NEG_INFINITY, glam::Vec3::max);
    Some((lo, hi))
}

/// Unit box [−0.5, 0.5]³ through a `BoundsDesc::Box` transform: world (min, max).
fn box_world_aabb(m: &MediumDesc) -> Option<(glam::Vec3, glam::Vec3)> {
    let BoundsDesc::Box { transform } = &m.bounds else { return None };
    let mut lo = glam::Vec3::INFINITY;
    let mut hi = glam::Vec3::NEG_INFINITY;
    for i in 0..8 {
        let c = glam::Vec3::new(
            if i & 1 == 0 { -0.5 } else { 0.5 },
            if i & 2 == 0 { -0.5 } else { 0.5 },
            if i & 4 == 0 { -0.5 } else { 0.5 },
        );
        let p = transform.transform_point3(c);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    Some((lo, hi))
}

fn close3(a: glam::Vec3, b: glam::Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn fogfield_fog_box_becomes_medium() {
    let d = shared_or_skip!("fogfield_fog_box_becomes_medium");
    let path = d.join("peers/scenes/fogfield.gltf");
    assert!(path.exists(), "shared asset {} is missing", path.display());
    let s = load_ok(&path);
    assert_eq!(s.media.len(), 1, "one medium: {:?}", s.media);
    let m = &s.media[0];
    assert_eq!(m.name, "fog_volume", "named after the node");
    assert_eq!(
        m.coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.02),
            sigma_a: SpectrumDesc::Constant(0.002)
        },
        "sigma_s_per_m / sigma_a_per_m"
    );
    assert_eq!(m.phase, PhaseDesc::HenyeyGreenstein { g: 0.7 }, "hg_g");
    assert_eq!(m.density, DensityDesc::Constant, "homogeneous");
    let BoundsDesc::Mesh { mesh, .. } = &m.bounds else {
        panic!("mesh bounds expected: {:?}", m.bounds)
    };
    assert_eq!(mesh.triangle_count(), 12, "the fog box is the boundary");
    // Blender box x ∈ [−500, 500], y ∈ [−400, 600], z ∈ [−1, 30] → glTF (x, z, −y).
    let aabb = medium_world_aabb(m);
    assert!(
        aabb.is_some_and(|(lo, hi)| close3(lo, glam::Vec3::new(-500.0, -1.0, -600.0), 1e-3)
            && close3(hi, glam::Vec3::new(500.0, 30.0, 400.0), 1e-3)),
        "world bounds {aabb:?}"
    );
    // Triangle count of every mesh node in the file, from the JSON itself.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_default())
            .unwrap_or_default();
    let count = |acc: &serde_json::Value| {
        acc.as_u64().and_then(|i| json["accessors"][i as usize]["count"].as_u64()).unwrap_or(0)
            as usize
    };
    let in_file: usize = json["nodes"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|n| n["mesh"].as_u64())
        .flat_map(|mi| json["meshes"][mi as usize]["primitives"].as_array().cloned())
        .flatten()
        .map(|p| count(&p["indices"]) / 3)
        .sum();
    assert_eq!(s.triangle_count() + 12, in_file, "the fog box's 12 triangles are not drawn");
    assert!(
        s.info.notes.iter().any(|w| w.contains("fog_volume") && w.contains("medium")),
        "note that the node became a medium: {:?}",
        s.info.notes
    );
    assert!(
        !s.info.warnings.iter().any(|w| w.contains("became a participating medium")),
        "the expected conversion is a note, not a warning: {:?}",
        s.info.warnings
    );
    // The .glb export carries the same extras.
    let glb = load_ok(&d.join("peers/scenes/fogfield.glb"));
    assert_eq!(glb.media.len(), 1, "glb: one medium");
    assert_eq!(glb.triangle_count(), s.triangle_count(), "glb: same drawn geometry");
}

#[test]
fn good_medium_extras_every_key_style() {
    let s = load_ok(&fixture("good/medium_box.gltf"));
    assert_eq!(s.triangle_count(), 1, "only the triangle is drawn");
    assert!(s.meshes.iter().all(|m| m.node_name == "tri"), "box removed from meshes");
    assert_eq!(s.media.len(), 1, "one medium");
    let m = &s.media[0];
    assert_eq!(
        m.coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Rgb([0.01, 0.02, 0.03]),
            sigma_a: SpectrumDesc::Constant(0.001)
        },
        "RGB sigma_s_per_m"
    );
    assert_eq!(
        m.density,
        DensityDesc::Height { base_height_m: 1.0, scale_height_m: 20.0 },
        "height fog keys"
    );
    assert_eq!(m.phase, PhaseDesc::Mie { droplet_diameter_um: 8.0 }, "droplet_um → Mie");
    // Unit cube scaled ×2 at (0, 0.5, 0).
    let aabb = medium_world_aabb(m);
    assert!(
        aabb.is_some_and(|(lo, hi)| close3(lo, glam::Vec3::new(-1.0, -0.5, -1.0), 1e-6)
            && close3(hi, glam::Vec3::new(1.0, 1.5, 1.0), 1e-6)),
        "world bounds {aabb:?}"
    );
    let w = &s.info.warnings;
    assert!(w.iter().any(|w| w.contains("blender_note")), "unknown extras key warned: {w:?}");
    assert!(!w.iter().any(|w| w.contains("not closed")), "the cube is closed: {w:?}");
}

#[test]
fn good_medium_extras_placed_by_scene_file() {
    let dir = std::env::temp_dir().join(format!("brume-medium-asset-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let _ = std::fs::copy(fixture("good/medium_box.gltf"), dir.join("medium_box.gltf"));
    let toml = dir.join("placed.toml");
    let _ =
        std::fs::write(&toml, "[[asset]]\npath = \"medium_box.gltf\"\ntranslation = [10, 0, 0]\n");
    let s = load_scene_ok(&toml);
    let _ = std::fs::remove_dir_all(&dir);
    let aabb = s.media.first().and_then(medium_world_aabb);
    assert!(
        aabb.is_some_and(|(lo, _)| close3(lo, glam::Vec3::new(9.0, -0.5, -1.0), 1e-5)),
        "asset placement applies to the medium boundary: {aabb:?}"
    );
}

fn expect_extras_err(rel: &str, key: &str) -> String {
    let path = fixture(rel);
    let e = expect_err(&path, load_gltf);
    let msg = e.to_string();
    assert!(
        matches!(&e.kind, SceneErrorKind::InvalidValue { key: k, .. } if k == key),
        "{rel}: kind/key {msg}"
    );
    assert!(msg.contains("fog_box"), "{rel}: names the node: {msg}");
    msg
}

#[test]
fn bad_medium_extras_negative_sigma() {
    let msg =
        expect_extras_err("bad/medium_extras_negative_sigma.gltf", "nodes[0].extras.sigma_s_per_m");
    assert!(msg.contains("-0.02"), "shows the value: {msg}");
}

#[test]
fn bad_medium_extras_unknown_kind() {
    let msg = expect_extras_err(
        "bad/medium_extras_unknown_kind.gltf",
        "nodes[0].extras.participating_medium",
    );
    assert!(msg.contains("smoke"), "shows the value: {msg}");
}

#[test]
fn bad_medium_extras_wrong_type() {
    let msg = expect_extras_err("bad/medium_extras_wrong_type.gltf", "nodes[0].extras.hg_g");
    assert!(msg.contains("expected a number"), "says what was expected: {msg}");
}

#[test]
fn good_media_toml_every_kind() {
    let path = fixture("good/media.toml");
    let s = load_scene_ok(&path);
    assert_eq!(s.media.len(), 6, "six media: {:?}", s.media);
    let m = &s.media;
    // 0: homogeneous, explicit, HG, axis-aligned box.
    assert_eq!(m[0].name, "valley fog", "name");
    assert_eq!(
        m[0].coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.02),
            sigma_a: SpectrumDesc::Constant(0.002)
        },
        "explicit coefficients"
    );
    assert_eq!(m[0].phase, PhaseDesc::HenyeyGreenstein { g: 0.7 }, "hg");
    let aabb = box_world_aabb(&m[0]);
    assert!(
        aabb.is_some_and(|(lo, hi)| close3(lo, glam::Vec3::new(-500.0, -1.0, -400.0), 1e-3)
            && close3(hi, glam::Vec3::new(500.0, 30.0, 600.0), 1e-3)),
        "min/max box: {aabb:?}"
    );
    // 1: visibility with units, Ångström, albedo, Mie from droplet_um, infinite.
    assert_eq!(
        m[1].coefficients,
        CoefficientsDesc::Visibility { visibility_m: 2000.0, angstrom_exponent: 1.3, albedo: 0.9 },
        "visibility \"2km\""
    );
    assert_eq!(m[1].phase, PhaseDesc::Mie { droplet_diameter_um: 5.0 }, "droplet → mie");
    assert!(matches!(m[1].bounds, BoundsDesc::Infinite), "no bounds = infinite");
    // 2: height fog, visibility_m, default droplet for phase = "mie".
    assert_eq!(
        m[2].density,
        DensityDesc::Height { base_height_m: 2.0, scale_height_m: 50.0 },
        "height density"
    );
    assert_eq!(
        m[2].coefficients,
        CoefficientsDesc::Visibility { visibility_m: 300.0, angstrom_exponent: 0.0, albedo: 1.0 },
        "visibility_m with defaults"
    );
    assert_eq!(m[2].phase, PhaseDesc::Mie { droplet_diameter_um: 10.0 }, "default droplet");
    // 3: Rayleigh air → Rayleigh phase; explicit infinite bounds.
    assert_eq!(m[3].coefficients, CoefficientsDesc::RayleighAir { scale: 1.0 }, "rayleigh");
    assert_eq!(m[3].phase, PhaseDesc::Rayleigh, "rayleigh phase by default");
    assert!(matches!(m[3].bounds, BoundsDesc::Infinite), "kind = infinite");
    // 4: grid, RGB σ_s, file relative to the scene file, oriented box.
    assert_eq!(
        m[4].density,
        DensityDesc::GridFile(fixture("good/cloud.brumegrid")),
        "grid file resolved against the scene file's folder"
    );
    assert_eq!(
        m[4].coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Rgb([0.5, 0.6, 0.7]),
            sigma_a: SpectrumDesc::Constant(0.0)
        },
        "RGB sigma_s, sigma_a defaults to 0"
    );
    assert_eq!(m[4].phase, PhaseDesc::Isotropic, "isotropic");
    let center = match &m[4].bounds {
        BoundsDesc::Box { transform } => transform.transform_point3(glam::Vec3::ZERO),
        other => panic!("box expected: {other:?}"),
    };
    assert!(close3(center, glam::Vec3::new(0.0, 100.0, 0.0), 1e-4), "box centre {center}");
    let x_axis = match &m[4].bounds {
        BoundsDesc::Box { transform } => transform.transform_vector3(glam::Vec3::X),
        _ => glam::Vec3::ZERO,
    };
    let s45 = 200.0 * std::f32::consts::FRAC_1_SQRT_2;
    let want = glam::Vec3::new(s45, 0.0, -s45);
    assert!(close3(x_axis, want, 1e-3), "rotated 45° about Y: {x_axis}");
    // 5: noise, tabulated σ_s, Rayleigh phase, default name.
    assert_eq!(m[5].density, DensityDesc::Noise { resolution: 32, seed: 7 }, "noise");
    assert_eq!(
        m[5].coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Table(vec![[400.0, 0.03], [550.0, 0.02], [700.0, 0.01]]),
            sigma_a: SpectrumDesc::Constant(0.0)
        },
        "tabulated sigma_s"
    );
    assert_eq!(m[5].phase, PhaseDesc::Rayleigh, "rayleigh phase");
    assert_eq!(m[5].name, "medium[5]", "default name");
}

fn expect_medium_err(rel: &str, key: &str) -> String {
    let e = expect_scene_err(&fixture(rel));
    let msg = e.to_string();
    assert!(
        matches!(&e.kind, SceneErrorKind::InvalidValue { key: k, .. } if k == key),
        "{rel}: want InvalidValue for `{key}`, got {msg}"
    );
    assert!(msg.contains(key), "{rel}: message names the key: {msg}");
    msg
}

#[test]
fn bad_medium_negative_sigma() {
    let msg = expect_medium_err("bad/medium_negative_sigma.toml", "medium[0].sigma_s");
    assert!(msg.contains("-0.02"), "shows the value: {msg}");
}

#[test]
fn bad_medium_g_out_of_range() {
    let msg = expect_medium_err("bad/medium_g_out_of_range.toml", "medium[0].g");
    assert!(msg.contains("1.5"), "shows the value: {msg}");
}

#[test]
fn bad_medium_negative_visibility() {
    let msg = expect_medium_err("bad/medium_negative_visibility.toml", "medium[0].visibility");
    assert!(msg.contains("-3"), "shows the value: {msg}");
}

#[test]
fn bad_medium_grid_without_bounds() {
    let msg = expect_medium_err("bad/medium_grid_without_bounds.toml", "medium[0].bounds");
    assert!(msg.contains("grid"), "says why: {msg}");
}

#[test]
fn bad_medium_unknown_kind() {
    let msg = expect_medium_err("bad/medium_unknown_kind.toml", "kind");
    assert!(msg.contains("fluffy"), "shows the value: {msg}");
}

#[test]
fn bad_medium_conflicting_coefficients() {
    let msg =
        expect_medium_err("bad/medium_conflicting_coefficients.toml", "medium[0].visibility_m");
    assert!(msg.contains("sigma_s"), "names the other key: {msg}");
}

#[test]
fn bad_medium_zero_scale_height() {
    expect_medium_err("bad/medium_zero_scale_height.toml", "medium[0].scale_height");
}

#[test]
fn medium_toml_errors_in_memory() {
    // Each row: scene text, expected key.
    let cases = [
        (
            "[[medium]]\nsigma_s = 1\n[medium.bounds]\nmin = [0, 0, 0]\nmax = [1, -1, 1]\n",
            "medium[0].bounds.max",
        ),
        (
            "[[medium]]\nsigma_s = 1\n[medium.bounds]\nkind = \"infinite\"\nsize = [1, 1, 1]\n",
            "medium[0].bounds.size",
        ),
        ("[[medium]]\nsigma_s = 1\n[medium.bounds]\nmin = [0, 0, 0]\n", "medium[0].bounds.max"),
        ("[[medium]]\nsigma_s = 1\n[medium.bounds]\nsize = [1, 0, 1]\n", "medium[0].bounds.size"),
        (
            "[[medium]]\nsigma_s = 1\n[medium.bounds]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\ncenter = [0, 0, 0]\n",
            "medium[0].bounds.center",
        ),
        ("[[medium]]\nvisibility = \"3 furlongs\"\n", "medium[0].visibility"),
        ("[[medium]]\nvisibility = \"300m\"\nvisibility_m = 300\n", "medium[0].visibility_m"),
        ("[[medium]]\nkind = \"noise\"\nsigma_s = 1\n", "medium[0].bounds"),
        ("[[medium]]\nsigma_s = 1\nresolution = 8\n", "medium[0].resolution"),
        ("[[medium]]\nsigma_s = [1, 2]\n", "sigma_s"),
        ("[[medium]]\nsigma_s = 1\nphase = \"blobby\"\n", "phase"),
        ("[[medium]]\nsigma_s = 1\n\n[[medium]]\nsigma_a = -1\n", "medium[1].sigma_a"),
        ("[[medium]]\nname = \"x\"\n", "medium[0].sigma_s"),
    ];
    for (text, key) in cases {
        let e = scene_file::parse_scene_str(text).err();
        assert!(
            matches!(&e, Some(SceneErrorKind::InvalidValue { key: k, .. }) if k == key),
            "{text:?}: want `{key}`, got {e:?}"
        );
    }
    let e =
        scene_file::parse_scene_str("[[medium]]\nsigma_s = 1\n[medium.bounds]\nradius = 3\n").err();
    assert!(
        matches!(&e, Some(SceneErrorKind::UnknownKey { key, .. }) if key == "radius"),
        "deny_unknown_fields in [medium.bounds]: {e:?}"
    );
    // `[sun]` was reserved when this test was written; it is implemented now.
    let sf = scene_file::parse_scene_str("[sun]\nelevation_deg = 10\n");
    assert!(sf.is_ok_and(|sf| sf.sun.is_some()), "[sun] is accepted now");
}

#[test]
fn bad_medium_grid_file_missing() {
    let dir = std::env::temp_dir().join(format!("brume-grid-missing-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let toml = dir.join("grid.toml");
    let _ = std::fs::write(
        &toml,
        "[[medium]]\nkind = \"grid\"\nsigma_s = 1\nfile = \"nope.brumegrid\"\n[medium.bounds]\nsize = [1, 1, 1]\n",
    );
    let r = load_scene_file(&toml);
    let _ = std::fs::remove_dir_all(&dir);
    let e = r.err();
    assert!(
        matches!(&e, Some(SceneError { kind: SceneErrorKind::InvalidValue { key, .. }, .. }) if key == "medium[0].file"),
        "missing grid file: {e:?}"
    );
    assert!(e.is_some_and(|e| e.to_string().contains("nope.brumegrid")), "names the file");
}

// ---------------------------------------------------------------- KHR_materials_volume

#[test]
fn khr_volume_fixture_adds_absorbing_medium() {
    let s = load_ok(&fixture("good/volume_glass.gltf"));
    assert_eq!(s.triangle_count(), 13, "the glass cube stays drawn (12 + 1 triangles)");
    assert_eq!(s.media.len(), 1, "one interior medium: {:?}", s.media);
    let m = &s.media[0];
    let want = [-(0.1f32.ln()) / 0.5, -(0.5f32.ln()) / 0.5, 0.0];
    assert_eq!(
        m.coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.0),
            sigma_a: SpectrumDesc::Rgb(want)
        },
        "σ_a = −ln(attenuationColor)/attenuationDistance"
    );
    assert_eq!(m.phase, PhaseDesc::Isotropic, "isotropic");
    let BoundsDesc::Mesh { mesh, .. } = &m.bounds else { panic!("mesh bounds: {:?}", m.bounds) };
    let drawn = s.meshes.iter().find(|i| i.node_name == "fog_box").map(|i| &i.mesh);
    assert!(drawn.is_some_and(|d| Arc::ptr_eq(d, mesh)), "bounded by the drawn glass mesh");
}

#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn khr_volume_attenuation_test_asset() {
    let d = shared_or_skip!("khr_volume_attenuation_test_asset");
    let path = gltf_asset(&d, "AttenuationTest/glTF/AttenuationTest.gltf");
    assert!(path.exists(), "shared asset {} is missing", path.display());
    let s = load_ok(&path);
    assert!(!s.media.is_empty(), "media from KHR_materials_volume");
    let color = [0.1f32, 0.5, 0.9];
    let mut distances = Vec::new();
    for m in &s.media {
        let CoefficientsDesc::Explicit { sigma_a: SpectrumDesc::Rgb(a), sigma_s } = &m.coefficients
        else {
            panic!("{}: RGB σ_a expected: {:?}", m.name, m.coefficients)
        };
        assert_eq!(*sigma_s, SpectrumDesc::Constant(0.0), "{}: no scattering", m.name);
        // Every material uses attenuationColor (0.1, 0.5, 0.9): σ_a·d = −ln c per channel.
        let d = -(color[0].ln()) / a[0];
        for c in 0..3 {
            let want = -(color[c].ln()) / d;
            assert!((a[c] - want).abs() <= 1e-5 * want, "{}: channel {c}: {a:?}", m.name);
        }
        distances.push(d);
        assert!(matches!(m.bounds, BoundsDesc::Mesh { .. }), "{}: mesh bounds", m.name);
    }
    for want in [0.5, 2.0 / 3.0, 1.0, 2.0, 4.0] {
        assert!(
            distances.iter().any(|d| (d - want).abs() < 1e-4),
            "attenuationDistance {want} present: {distances:?}"
        );
    }
    let r5 = s.media.iter().find(|m| m.name.contains("R5_Attenuation_2.0"));
    assert!(
        r5.is_some_and(|m| matches!(&m.coefficients, CoefficientsDesc::Explicit { sigma_a: SpectrumDesc::Rgb(a), .. } if (a[0] - 2.0 * 10f32.ln()).abs() < 1e-4)),
        "R5_Attenuation_2.0 (distance 0.5): σ_a red = 2 ln 10: {r5:?}"
    );
    // Materials without transmission volume (R1 samples, backdrop) add nothing.
    assert!(!s.media.iter().any(|m| m.name.contains("R1_Sample")), "R1: no volume");
}

// ---------------------------------------------------------------- --fog

fn fog(spec: &str) -> MediumDesc {
    match parse_fog_spec(spec) {
        Ok(m) => m,
        Err(e) => panic!("`{spec}` should parse: {e}"),
    }
}

fn fog_err(spec: &str, needle: &str) {
    match parse_fog_spec(spec) {
        Ok(m) => panic!("`{spec}` should fail, got {m:?}"),
        Err(e) => {
            assert!(e.contains(needle), "`{spec}`: error should contain `{needle}`: {e}");
            assert!(!e.contains('\n'), "`{spec}`: one line: {e}");
        }
    }
}

#[test]
fn fog_spec_every_key() {
    let m = fog("visibility=300m");
    assert_eq!(
        m.coefficients,
        CoefficientsDesc::Visibility { visibility_m: 300.0, angstrom_exponent: 0.0, albedo: 1.0 },
        "visibility default albedo 1, grey"
    );
    assert_eq!(m.phase, PhaseDesc::HenyeyGreenstein { g: 0.8 }, "default HG 0.8");
    assert!(matches!(m.bounds, BoundsDesc::Infinite), "default infinite");
    assert_eq!(m.density, DensityDesc::Constant, "default homogeneous");
    assert_eq!(m.name, "fog", "default name");
    assert!(
        matches!(fog("visibility=2km").coefficients, CoefficientsDesc::Visibility { visibility_m, .. } if visibility_m == 2000.0),
        "km"
    );
    assert!(
        matches!(fog("visibility=450").coefficients, CoefficientsDesc::Visibility { visibility_m, .. } if visibility_m == 450.0),
        "bare = metres"
    );
    let m = fog("visibility=1km, albedo=0.95, angstrom=1.3");
    assert_eq!(
        m.coefficients,
        CoefficientsDesc::Visibility { visibility_m: 1000.0, angstrom_exponent: 1.3, albedo: 0.95 },
        "albedo, angstrom, spaces"
    );
    let m = fog("sigma_s=0.02,sigma_a=0.002,g=0.7");
    assert_eq!(
        m.coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.02),
            sigma_a: SpectrumDesc::Constant(0.002)
        },
        "explicit"
    );
    assert_eq!(m.phase, PhaseDesc::HenyeyGreenstein { g: 0.7 }, "g");
    let m = fog("sigma_s=20/km,sigma_a=0.01:0.02:0.03/m");
    assert_eq!(
        m.coefficients,
        CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.02),
            sigma_a: SpectrumDesc::Rgb([0.01, 0.02, 0.03])
        },
        "/km and r:g:b"
    );
    let m = fog("sigma_s=0.02,droplet=10um");
    assert_eq!(m.phase, PhaseDesc::Mie { droplet_diameter_um: 10.0 }, "droplet um");
    let m = fog("sigma_s=0.02,droplet=0.000012");
    assert!(
        matches!(m.phase, PhaseDesc::Mie { droplet_diameter_um } if (droplet_diameter_um - 12.0).abs() < 1e-3),
        "droplet in bare metres: {:?}",
        m.phase
    );
    assert_eq!(
        fog("sigma_s=1,phase=mie").phase,
        PhaseDesc::Mie { droplet_diameter_um: 10.0 },
        "mie default"
    );
    assert_eq!(
        fog("sigma_s=1,phase=hg").phase,
        PhaseDesc::HenyeyGreenstein { g: 0.8 },
        "hg default"
    );
    assert_eq!(fog("sigma_s=1,phase=isotropic").phase, PhaseDesc::Isotropic, "isotropic");
    assert_eq!(fog("sigma_s=1,phase=rayleigh").phase, PhaseDesc::Rayleigh, "rayleigh phase");
    let m = fog("rayleigh=2");
    assert_eq!(m.coefficients, CoefficientsDesc::RayleighAir { scale: 2.0 }, "rayleigh air");
    assert_eq!(m.phase, PhaseDesc::Rayleigh, "rayleigh air → rayleigh phase");
    let m = fog("visibility=300m,height=50m");
    assert_eq!(
        m.density,
        DensityDesc::Height { base_height_m: 0.0, scale_height_m: 50.0 },
        "height implies height fog"
    );
    let m = fog("visibility=300m,kind=height,height=0.05km,base=-2m");
    assert_eq!(
        m.density,
        DensityDesc::Height { base_height_m: -2.0, scale_height_m: 50.0 },
        "kind=height, base"
    );
    assert_eq!(fog("kind=homogeneous,visibility=1km").density, DensityDesc::Constant, "kind");
    let m = fog("visibility=300m,min=-10:-1:-10,max=10:5:10");
    let aabb = box_world_aabb(&m);
    assert!(
        aabb.is_some_and(|(lo, hi)| close3(lo, glam::Vec3::new(-10.0, -1.0, -10.0), 1e-5)
            && close3(hi, glam::Vec3::new(10.0, 5.0, 10.0), 1e-5)),
        "min/max box: {aabb:?}"
    );
    let m = fog("visibility=300m,min=-1km:0m:-1km,max=1km:30m:1km");
    assert!(
        box_world_aabb(&m).is_some_and(|(lo, _)| close3(
            lo,
            glam::Vec3::new(-1000.0, 0.0, -1000.0),
            1e-3
        )),
        "units inside min/max"
    );
    assert_eq!(fog("visibility=300m,name=valley").name, "valley", "name");
    assert!(parse_fog_spec("visibility=300m,").is_ok(), "trailing comma tolerated");
}

#[test]
fn fog_spec_errors_name_key_and_value() {
    fog_err("", "empty");
    fog_err("visibility", "expected key=value");
    fog_err("visibility=-3m", "visibility=-3m");
    fog_err("visibility=0", "visibility=0");
    fog_err("visibility=3parsecs", "visibility=3parsecs");
    fog_err("visibility=", "empty value");
    fog_err("visibility=300m,visibility=200m", "given twice");
    fog_err("fogginess=3", "unknown key `fogginess`");
    fog_err("sigma_s=-0.02", "sigma_s=-0.02");
    fog_err("sigma_s=abc", "sigma_s=abc");
    fog_err("sigma_a=1:2", "sigma_a=1:2");
    fog_err("sigma_s=0.02,visibility=300m", "visibility=300m");
    fog_err("sigma_s=0.02,g=1.5", "g=1.5");
    fog_err("sigma_s=0.02,g=-1", "g=-1");
    fog_err("sigma_s=0.02,g=nan", "g=nan");
    fog_err("sigma_s=0.02,droplet=10", "write `droplet=10um`");
    fog_err("sigma_s=0.02,droplet=80um", "droplet=80um");
    fog_err("sigma_s=0.02,droplet=10um,g=0.5", "droplet=10um");
    fog_err("sigma_s=0.02,phase=isotropic,g=0.5", "g=0.5");
    fog_err("sigma_s=0.02,phase=blobby", "phase=blobby");
    fog_err("visibility=300m,albedo=1.2", "albedo=1.2");
    fog_err("sigma_s=0.02,albedo=0.9", "albedo=0.9");
    fog_err("visibility=300m,angstrom=7", "angstrom=7");
    fog_err("rayleigh=0", "rayleigh=0");
    fog_err("visibility=300m,height=-5m", "height=-5m");
    fog_err("visibility=300m,kind=height", "`height`");
    fog_err("visibility=300m,base=2m", "base=2m");
    fog_err("visibility=300m,kind=grid", "kind=grid");
    fog_err("visibility=300m,kind=fluffy", "kind=fluffy");
    fog_err("visibility=300m,min=0:0:0", "needs `max`");
    fog_err("visibility=300m,max=1:1:1", "needs `min`");
    fog_err("visibility=300m,min=0:0,max=1:1:1", "min=0:0");
    fog_err("visibility=300m,min=0:0:0,max=1:-1:1", "must be below");
    fog_err("g=0.7", "needs coefficients");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]

    /// `--fog` never panics, on arbitrary text or on plausible key=value soup.
    #[test]
    fn fog_spec_never_panics(
        text in ".{0,40}",
        pairs in proptest::collection::vec(
            (
                proptest::sample::select(vec![
                    "kind", "visibility", "albedo", "angstrom", "sigma_s", "sigma_a", "rayleigh",
                    "phase", "g", "droplet", "height", "base", "min", "max", "name", "x",
                ]),
                "[-0-9.:emkµu/a-z]{0,12}",
            ),
            0..6,
        ),
    ) {
        let _ = parse_fog_spec(&text);
        let spec: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
        if let Ok(m) = parse_fog_spec(&spec.join(",")) {
            proptest::prop_assert!(!m.name.is_empty(), "named: {m:?}");
        }
    }
}
