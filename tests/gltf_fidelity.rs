//! glTF fidelity: KHR_texture_transform, UV sets, samplers, vertex colours, MikkTSpace
//! tangents, back-face culling, unsupported-extension warnings, Blender's emission units
//! and the `--background` colour. Fixtures: tests/fixtures/good/{fidelity,emitter,
//! blender_emitter,unsupported_extensions}.gltf (made by tests/fixtures/generate.py), and
//! the Khronos TextureTransformTest from ../shared when it is there.

#[macro_use]
mod common;

use brume::accel::{Placement, SceneGeometry, SurfaceGeometry};
use brume::app::{CameraOverride, DevelopedImage, Materials, RenderSettings, Renderer};
use brume::camera::Camera;
use brume::material::{EmissiveUnits, MaterialTable, NITS_TO_RADIANCE};
use brume::scene::texture::srgb_to_linear;
use brume::scene::*;
use common::loading::*;
use common::scenes::{luminances, mean_and_se};
use glam::{Vec2, Vec3, Vec4};

fn fidelity() -> LoadedScene {
    load_ok(&fixture("good/fidelity.gltf"))
}

fn material_index(s: &LoadedScene, name: &str) -> u32 {
    s.materials.iter().position(|m| m.name == name).unwrap_or_else(|| panic!("material {name}"))
        as u32
}

/// A surface point of material `material` with the given UV sets and vertex colour; the
/// geometry is irrelevant to the base-colour lookup.
fn point(material: u32, uv: Vec2, uv1: Vec2, color: Vec4) -> SurfaceGeometry {
    SurfaceGeometry {
        p: Vec3::ZERO,
        p_error: Vec3::ZERO,
        ng: Vec3::Y,
        ns: Vec3::Y,
        tangent: Vec4::ZERO,
        uv,
        uv1,
        color,
        dpdu: Vec3::X,
        area: 1.0,
        material,
    }
}

/// The material named `name` and its base-colour texture's (wrap s, wrap t, filter).
fn textured(s: &LoadedScene, name: &str) -> (u32, (Wrap, Wrap, Filter)) {
    let m = material_index(s, name);
    let texture = s.materials[m as usize].base_color_texture.expect("a base-colour texture");
    let tex = &s.textures[texture.texture as usize];
    (m, (tex.wrap_s, tex.wrap_t, tex.filter))
}

fn table(s: &LoadedScene) -> MaterialTable {
    MaterialTable::new(s.materials.clone(), s.textures.clone(), EmissiveUnits::Nits)
}

/// Linear value of texel (x, y) of the fixture's 4×4 texture (generate.py `fidelity_texel`).
fn texel(x: u32, y: u32) -> Vec4 {
    let c = |v: u32| srgb_to_linear(v as f32 / 255.0);
    Vec4::new(c(16 + 64 * x), c(16 + 64 * y), c(200), 1.0)
}

// Nearest lookups of 8-bit texels go through a 256-entry table of the same sRGB formula:
// equal to 1e-6 (f32 rounding of the product with the white factor).
const EXACT: f32 = 1e-6;

fn assert_close(got: Vec4, want: Vec4, tol: f32, what: &str) {
    assert!((got - want).abs().max_element() <= tol, "{what}: got {got:?}, want {want:?}");
}

#[test]
fn texture_transform_samples_the_transformed_texel() {
    let s = fidelity();
    let t = table(&s);
    let m = material_index(&s, "transformed");
    // offset (0.25, 0.5), rotation π/2, scale 0.5: uv (0.3, 0.1) → scaled (0.15, 0.05) →
    // rotated counter-clockwise in UV (u' = cos·u + sin·v, v' = −sin·u + cos·v) = (0.05,
    // −0.15) → offset (0.30, 0.35): texel (1, 1). The opposite rotation would give
    // (0.20, 0.65): texel (0, 2); no transform: texel (1, 0).
    let got = t.base_color_at(&point(m, Vec2::new(0.3, 0.1), Vec2::ZERO, Vec4::ONE));
    assert_close(got, texel(1, 1), EXACT, "transformed lookup");
    // Clamp-to-edge on both axes: far outside lands on the edge texels.
    let got = t.base_color_at(&point(m, Vec2::new(-3.0, 7.0), Vec2::ZERO, Vec4::ONE));
    // (−3, 7) → scaled (−1.5, 3.5) → rotated (3.5, 1.5) → offset (3.75, 2.0) → clamp (3, 3).
    assert_close(got, texel(3, 3), EXACT, "clamped lookup");
    let slot = s.materials[m as usize].base_color_texture.expect("slot");
    assert!(!slot.transform.is_identity(), "transform kept on the slot");
    assert!(
        !s.info.warnings.iter().any(|w| w.contains("KHR_texture_transform")),
        "no 'transform ignored' warning: {:?}",
        s.info.warnings
    );
}

#[test]
fn uv_set_one_is_used_when_texcoord_is_one() {
    let s = fidelity();
    let t = table(&s);
    // Loaded: TEXCOORD_1 = (1 − x, 1 − z) next to TEXCOORD_0 = (x, z).
    let quad = s.meshes.iter().map(|i| &i.mesh).find(|m| !m.uvs1.is_empty()).expect("uv1 mesh");
    for (i, (a, b)) in quad.uvs.iter().zip(&quad.uvs1).enumerate() {
        assert_eq!(*b, Vec2::ONE - *a, "vertex {i}: TEXCOORD_1 loaded");
    }
    for name in ["uv1", "uv1_override"] {
        let m = material_index(&s, name);
        assert_eq!(
            s.materials[m as usize].base_color_texture.map(|r| r.texcoord),
            Some(1),
            "{name}"
        );
        // Set 0 points at texel (0, 0), set 1 at texel (3, 2): the lookup must use set 1.
        let sg = point(m, Vec2::new(0.1, 0.1), Vec2::new(0.9, 0.6), Vec4::ONE);
        assert_close(t.base_color_at(&sg), texel(3, 2), EXACT, name);
    }
}

#[test]
fn sampler_wrap_modes_and_filters_per_texel() {
    let s = fidelity();
    let t = table(&s);
    let (mirror, sampler) = textured(&s, "mirror");
    assert_eq!(sampler, (Wrap::MirroredRepeat, Wrap::Repeat, Filter::Nearest));
    // u = 1.1 → texel coordinate 4.4 → mirrored back onto column 3; v = 1.1 → repeat → row 0.
    let got = t.base_color_at(&point(mirror, Vec2::new(1.1, 1.1), Vec2::ZERO, Vec4::ONE));
    assert_close(got, texel(3, 0), EXACT, "mirror u / repeat v");
    // u = −0.1 → −0.4 → mirrored onto column 0; v = −0.1 → repeat → row 3.
    let got = t.base_color_at(&point(mirror, Vec2::new(-0.1, -0.1), Vec2::ZERO, Vec4::ONE));
    assert_close(got, texel(0, 3), EXACT, "mirror u / repeat v below 0");

    let (linear, sampler) = textured(&s, "linear");
    assert_eq!(sampler, (Wrap::ClampToEdge, Wrap::ClampToEdge, Filter::Linear));
    // Half-way between the centres of texels (0, 0) and (1, 0): their linear mean.
    let got = t.base_color_at(&point(linear, Vec2::new(0.25, 0.125), Vec2::ZERO, Vec4::ONE));
    // Linear interpolation of two texels: a few f32 roundings.
    assert_close(got, 0.5 * (texel(0, 0) + texel(1, 0)), 1e-5, "bilinear mid-point");
    // At a texel centre the bilinear filter returns that texel.
    let got = t.base_color_at(&point(linear, Vec2::new(0.625, 0.875), Vec2::ZERO, Vec4::ONE));
    assert_close(got, texel(2, 3), 1e-5, "bilinear at a centre");
}

#[test]
fn vertex_colours_multiply_the_base_colour() {
    let s = fidelity();
    // Loaded colours: u8 RGBA (255, 128, 0, 255), float RGB (0.5, 0.25, 1), u16 RGBA.
    let by_material = |name: &str| {
        let m = material_index(&s, name);
        s.meshes.iter().find(|i| i.mesh.material == m).map(|i| i.mesh.clone()).expect(name)
    };
    let u8c = by_material("transformed").colors[0];
    assert_close(u8c, Vec4::new(1.0, 128.0 / 255.0, 0.0, 1.0), 1e-6, "u8 normalised RGBA");
    let fc = by_material("uv1").colors[0];
    assert_close(fc, Vec4::new(0.5, 0.25, 1.0, 1.0), 0.0, "float RGB gets alpha 1");
    let u16c = by_material("normal_map").colors[0];
    assert_close(u16c, Vec4::new(1.0, 32768.0 / 65535.0, 16384.0 / 65535.0, 1.0), 1e-6, "u16");
    assert!(by_material("mirror").colors.is_empty(), "no COLOR_0 → none stored");

    // Through the packed geometry: the interpolated colour times the texture.
    let placements: Vec<Placement> = s
        .meshes
        .iter()
        .map(|i| Placement { mesh: i.mesh.clone(), transform: i.transform })
        .collect();
    let g = SceneGeometry::build(&placements);
    let t = table(&s);
    let m = material_index(&s, "uv1");
    let tri = (0..g.triangle_count() as u32).find(|&i| g.prim_material(i) == m).expect("tri");
    let sg = g.surface_at(brume::accel::NO_INSTANCE, tri, [1.0 / 3.0; 3]);
    assert_close(sg.color, fc, 1e-6, "interpolated constant colour");
    let mut plain = sg;
    plain.color = Vec4::ONE;
    let want = t.base_color_at(&plain) * fc;
    assert_close(t.base_color_at(&sg), want, 1e-6, "colour × texture");
    // Untextured geometry without COLOR_0 is white.
    let mirror = material_index(&s, "mirror");
    let tri = (0..g.triangle_count() as u32).find(|&i| g.prim_material(i) == mirror).unwrap();
    assert_eq!(
        g.surface_at(brume::accel::NO_INSTANCE, tri, [1.0 / 3.0; 3]).color,
        Vec4::ONE,
        "no COLOR_0 → white"
    );
}

#[test]
fn mikktspace_tangents_are_orthogonal_and_follow_the_uvs() {
    let s = fidelity();
    let m = material_index(&s, "normal_map");
    let mesh = s.meshes.iter().find(|i| i.mesh.material == m).map(|i| i.mesh.clone()).unwrap();
    assert_eq!(mesh.tangents.len(), mesh.positions.len(), "a tangent per vertex");
    assert!(
        s.info.features.iter().any(|(_, f)| f.generated_tangents == 1),
        "reported: {:?}",
        s.info.features
    );
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
        let (p0, p1, p2) = (mesh.positions[a], mesh.positions[b], mesh.positions[c]);
        let (t0, t1, t2) = (mesh.uvs[a], mesh.uvs[b], mesh.uvs[c]);
        // ∂p/∂u and ∂p/∂v of this triangle, solved from its edges (PBR 4e §6.5.3),
        // independently of the generator.
        let (e1, e2, d1, d2) = (p1 - p0, p2 - p0, t1 - t0, t2 - t0);
        let det = d1.x * d2.y - d1.y * d2.x;
        let dpdu = ((e1 * d2.y - e2 * d1.y) / det).normalize();
        let dpdv = ((e2 * d1.x - e1 * d2.x) / det).normalize();
        for &v in &[a, b, c] {
            let t = mesh.tangents[v];
            let n = mesh.normals[v];
            // Float noise of the generator on unit vectors.
            assert!(t.truncate().dot(n).abs() < 1e-5, "vertex {v}: tangent ⟂ normal");
            assert!((t.truncate().length() - 1.0).abs() < 1e-5, "unit tangent");
            assert!(
                t.truncate().dot(dpdu) > 0.999,
                "vertex {v}: tangent {t:?} along ∂p/∂u {dpdu:?}"
            );
            let bitangent = n.cross(t.truncate()) * t.w;
            assert!(
                bitangent.dot(dpdv) > 0.999,
                "vertex {v}: bitangent {bitangent:?} along ∂p/∂v {dpdv:?}"
            );
        }
    }
}

#[test]
fn single_sided_back_faces_are_culled_double_sided_are_not() {
    let s = fidelity();
    let mut mats = s.materials.clone();
    let m = material_index(&s, "mirror") as usize;
    assert!(mats[m].cull_back_face && !mats[m].double_sided, "glTF single-sided material");
    mats.push(Material { double_sided: true, ..mats[m].clone() });
    let t = MaterialTable::new(mats, s.textures.clone(), EmissiveUnits::Nits);
    let lambda = brume::spectral::SampledWavelengths::sample_visible(0.5);
    let below = Vec3::new(0.0, -1.0, 0.2).normalize();
    let sg = point(m as u32, Vec2::splat(0.5), Vec2::ZERO, Vec4::ONE);
    let culled = t.shade(&sg, below, &lambda, 0.5);
    assert!(matches!(culled, brume::material::SurfaceResponse::PassThrough), "back face culled");
    let front = t.shade(&sg, Vec3::new(0.0, 1.0, 0.2).normalize(), &lambda, 0.5);
    assert!(matches!(front, brume::material::SurfaceResponse::Scatter(_)), "front face scatters");
    let two = point(t.materials.len() as u32 - 1, Vec2::splat(0.5), Vec2::ZERO, Vec4::ONE);
    let back = t.shade(&two, below, &lambda, 0.5);
    assert!(
        matches!(back, brume::material::SurfaceResponse::Scatter(_)),
        "double-sided back scatters"
    );
}

#[test]
fn unsupported_extension_gives_exactly_one_warning_each() {
    let s = load_ok(&fixture("good/unsupported_extensions.gltf"));
    for ext in ["EXT_imaginary_a", "EXT_imaginary_b"] {
        let n = s.info.warnings.iter().filter(|w| w.contains(ext)).count();
        assert_eq!(n, 1, "{ext}: warnings {:?}", s.info.warnings);
        assert_eq!(
            s.info.extensions_unsupported.iter().filter(|e| *e == ext).count(),
            1,
            "{ext} listed once"
        );
    }
    assert!(s.info.extensions_supported.iter().any(|e| e == "KHR_texture_transform"), "supported");
    assert!(!s.info.warnings.iter().any(|w| w.contains("KHR_texture_transform")), "no warning");
}

/// Renders `path` with the camera at (0, 0, 2) looking at `target`; emission only.
fn render_emitter(
    path: &str,
    units: Option<EmissiveUnits>,
    background: Option<[f32; 3]>,
    target: Vec3,
) -> (DevelopedImage, MaterialTable) {
    let settings = RenderSettings {
        width: 12,
        height: 12,
        spp: 32,
        max_depth: 1,
        emissive_units: units,
        background,
        ..Default::default()
    };
    let mut r = Renderer::new(settings);
    let camera = Camera::look_at(Vec3::new(0.0, 0.0, 2.0), target, Vec3::Y, 0.2);
    r.world_mut().insert_resource(CameraOverride(camera));
    r.set_scene(load_ok(&fixture(path)));
    let stats = r.run().expect("render");
    assert_eq!(stats.bad_samples, 0, "bad samples");
    let w = r.world_mut();
    let img = w.resource::<DevelopedImage>().clone();
    let mats = w.remove_resource::<Materials>().expect("materials").0;
    (img, mats)
}

/// Film luminance → nits (film RGB (1,1,1) is luminance 1 = 1 / NITS_TO_RADIANCE nits).
fn mean_nits(img: &DevelopedImage) -> (f64, f64) {
    let (mean, se) = mean_and_se(&luminances(&img.linear));
    let k = 1.0 / NITS_TO_RADIANCE as f64;
    (mean * k, se * k)
}

// Only the wavelength sampling of a white illuminant spectrum is random at depth 1; the
// RGB → spectrum → Y round trip of white is within 0.5 % (as in render_physics), so 1 %
// covers it with the standard error checked to be far below.
const EMISSION_TOL: f64 = 0.01;

#[test]
fn blender_emission_strength_is_radiometric() {
    let s = load_ok(&fixture("good/blender_emitter.gltf"));
    assert_eq!(
        s.materials[0].emissive_units,
        EmissiveUnits::Blender,
        "detected from asset.generator"
    );
    assert_eq!(s.materials[0].emissive, [5.0; 3], "strength S = 5 kept in file units");
    let strength = 5.0f64;
    // Blender file, automatic: S W·m⁻²·sr⁻¹ = 683 S nits.
    let (img, mats) = render_emitter("good/blender_emitter.gltf", None, None, Vec3::ZERO);
    assert!(
        (mats.emission_nits(0, Vec2::ZERO) - Vec3::splat(683.0 * 5.0)).abs().max_element() < 1e-2
    );
    let (nits, se) = mean_nits(&img);
    eprintln!("blender: {nits:.3} nits (se {se:.2e})");
    assert!(se / nits < 1e-3, "noise {se}");
    assert!((nits / (683.0 * strength) - 1.0).abs() < EMISSION_TOL, "{nits} nits vs 683·S");
    // Overridden to nits: S nits.
    let (img, _) =
        render_emitter("good/blender_emitter.gltf", Some(EmissiveUnits::Nits), None, Vec3::ZERO);
    let (nits, _) = mean_nits(&img);
    assert!(
        (nits / strength - 1.0).abs() < EMISSION_TOL,
        "{nits} nits vs S with --emissive-units nits"
    );
    // The same file without Blender's generator string is read as nits…
    let (img, _) = render_emitter("good/emitter.gltf", None, None, Vec3::ZERO);
    let (nits, _) = mean_nits(&img);
    assert!((nits / strength - 1.0).abs() < EMISSION_TOL, "{nits} nits vs S for a plain glTF");
    // …unless told otherwise.
    let (img, _) =
        render_emitter("good/emitter.gltf", Some(EmissiveUnits::Blender), None, Vec3::ZERO);
    let (nits, _) = mean_nits(&img);
    assert!(
        (nits / (683.0 * strength) - 1.0).abs() < EMISSION_TOL,
        "{nits} with --emissive-units blender"
    );
}

#[test]
fn background_colour_seen_by_camera_rays_is_the_given_value() {
    // Looking away from the emitter: only the background.
    let away = Vec3::new(0.0, 0.0, 4.0);
    for (path, per_unit) in [("good/blender_emitter.gltf", 683.0), ("good/emitter.gltf", 1.0)] {
        let (img, _) = render_emitter(path, None, Some([2.0, 2.0, 2.0]), away);
        let (nits, _) = mean_nits(&img);
        let want = 2.0 * per_unit;
        assert!(
            (nits / want - 1.0).abs() < EMISSION_TOL,
            "{path}: background {nits} nits, want 2 in the file's emission units = {want} nits"
        );
    }
    // A coloured background keeps its chromaticity: film RGB ∝ the given RGB.
    let rgb = [1.0f32, 0.5, 0.25];
    let (img, _) = render_emitter("good/emitter.gltf", None, Some(rgb), away);
    let n = img.linear.len() as f32;
    let mean = img.linear.iter().fold(Vec3::ZERO, |a, c| a + *c) / n / NITS_TO_RADIANCE;
    eprintln!("coloured background: {mean:?} (given {rgb:?} nits)");
    for (k, (&got, &want)) in mean.to_array().iter().zip(&rgb).enumerate() {
        // RGB → smooth illuminant spectrum → XYZ → RGB is not an exact round trip for a
        // saturated colour; 3 % of the brightest channel bounds it for this orange.
        assert!((got - want).abs() < 0.03, "channel {k}: {got} vs {want}");
    }
}

/// The Khronos TextureTransformTest: its markers are placed where the arrow tip must land.
/// With T the slot's transform and P(x) the quad's position → UV map, the texel under the
/// "Correct" marker must be the one the untransformed arrow tip ("Not supported" marker)
/// shows: T(P(correct)) = P(not supported); the "Error" marker (opposite rotation) must not.
#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn khronos_texture_transform_test_markers() {
    let shared = shared_or_skip!("khronos_texture_transform_test_markers");
    let s = load_ok(&gltf_asset(&shared, "TextureTransformTest/glTF/TextureTransformTest.gltf"));
    assert!(s.info.extensions_unsupported.is_empty(), "{:?}", s.info.extensions_unsupported);
    let doc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(gltf_asset(
            &shared,
            "TextureTransformTest/glTF/TextureTransformTest.gltf",
        ))
        .unwrap(),
    )
    .unwrap();
    let nodes = doc["nodes"].as_array().unwrap();
    let xy = |name: &str| {
        let n = nodes.iter().find(|n| n["name"] == name).unwrap_or_else(|| panic!("{name}"));
        let t = &n["translation"];
        Vec2::new(t[0].as_f64().unwrap() as f32, t[1].as_f64().unwrap() as f32)
    };
    let slot_of = |name: &str| {
        let m = material_index(&s, name);
        s.materials[m as usize].base_color_texture.expect(name)
    };
    // Position (local x, y) → UV from three vertices of the arrow quad (mesh "Rotation").
    let quad = s.meshes.iter().find(|i| i.node_name == "Rotation").map(|i| i.mesh.clone()).unwrap();
    let (p, t) = (&quad.positions, &quad.uvs);
    let (a, b, c) = (p[0].truncate(), p[1].truncate(), p[2].truncate());
    let (e1, e2) = (b - a, c - a);
    let det = e1.x * e2.y - e1.y * e2.x;
    let to_uv = |q: Vec2| {
        let d = q - a;
        let (s1, s2) = ((d.x * e2.y - d.y * e2.x) / det, (e1.x * d.y - e1.y * d.x) / det);
        t[0] + (t[1] - t[0]) * s1 + (t[2] - t[0]) * s2
    };
    let tip = to_uv(xy("Rotation - Not Supported"));
    let rot = slot_of("Rotation").transform;
    let hit = rot.apply(to_uv(xy("Rotation - Correct")));
    let miss = rot.apply(to_uv(xy("Rotation - Error")));
    // The marker positions are given to 1e-16: the relation holds to float rounding.
    assert!((hit - tip).length() < 1e-4, "rotation: correct marker → {hit:?}, tip at {tip:?}");
    assert!((miss - tip).length() > 0.1, "rotation: error marker must not map onto the tip");
    let scale = slot_of("Scale").transform;
    let hit = scale.apply(to_uv(xy("Scale - Correct")));
    assert!((hit - to_uv(xy("Scale - Not Supported"))).length() < 1e-4, "scale: {hit:?}");
    let all = slot_of("All").transform;
    let hit = all.apply(to_uv(xy("All - Correct")));
    // That marker is placed by eye (2 decimals, 0.03 off in UV): the arrow tip only has to
    // land on it, a disc of half-size 0.05 m (the unit marker quad scaled by 0.1), which is
    // 0.075 in UV after the slot's ×1.5 scale. The opposite rotation misses it by 0.5.
    assert!((hit - tip).length() < 0.075, "all: {hit:?} vs tip {tip:?}");
    let wrong = UvTransform::from_offset_rotation_scale([-0.2, -0.1], -0.3, [1.5, 1.5]);
    let miss = wrong.apply(to_uv(xy("All - Correct")));
    assert!((miss - tip).length() > 0.3, "all, opposite rotation: {miss:?}");
    assert_eq!(
        all,
        UvTransform::from_offset_rotation_scale([-0.2, -0.1], 0.3, [1.5, 1.5]),
        "parsed"
    );

    // Offsets through the material table: UV (0.1, 0.1) of an offset quad samples UV.png
    // at (0.1, 0.1) + offset, in its green, blue or cyan quadrant, not in the yellow one the
    // untransformed lookup gives.
    let t = table(&s);
    for (name, off) in
        [("Offset U", [0.5, 0.0]), ("Offset V", [0.0, 0.5]), ("Offset UV", [0.5, 0.5])]
    {
        let m = material_index(&s, name);
        let slot = slot_of(name);
        let tex = &s.textures[slot.texture as usize];
        let uv = Vec2::splat(0.1);
        let got = t.base_color_at(&point(m, uv, Vec2::ZERO, Vec4::ONE));
        let want =
            tex.sample(uv + Vec2::from(off)) * Vec4::from(s.materials[m as usize].base_color);
        assert_close(got, want, 1e-6, name);
        assert!(
            (got - tex.sample(uv)).abs().max_element() > 0.05,
            "{name}: offset changes the texel"
        );
    }
}

/// KHR_materials_specular textures: the strength texture's alpha multiplies
/// `specularFactor` (alpha 0 on the left half turns the specular lobe off: a Lambertian
/// surface), and the colour texture (sRGB) multiplies `specularColorFactor` (red on the
/// right half: the lobe's F0 colour is red there).
#[test]
fn specular_textures_modulate_strength_and_colour() {
    use brume::bsdf::Bsdf;
    use brume::material::SurfaceResponse;
    use brume::spectral::SampledWavelengths;
    let s = load_ok(&fixture("good/specular_textures.gltf"));
    let m = material_index(&s, "specular_textures");
    let mat = &s.materials[m as usize];
    assert!(mat.specular_texture.is_some(), "specularTexture read");
    assert!(mat.specular_color_texture.is_some(), "specularColorTexture read");
    let t = table(&s);
    // Hero wavelength with rotations: 0.3 puts one of the four in 420–500 nm and one above
    // 610 nm (asserted below).
    let lambda = SampledWavelengths::sample_visible(0.3);
    let shade = |u: f32| match t.shade(
        &point(m, Vec2::new(u, 0.5), Vec2::ZERO, Vec4::ONE),
        Vec3::Y,
        &lambda,
        0.0,
    ) {
        SurfaceResponse::Scatter(sp) => sp.bsdf,
        other => panic!("expected a scattering surface, got {other:?}"),
    };
    assert!(matches!(shade(0.25), Bsdf::Diffuse(_)), "strength alpha 0: no specular lobe");
    let Bsdf::MetalRough(b) = shade(0.75) else { panic!("strength alpha 1: a specular lobe") };
    assert_eq!(b.specular, 1.0);
    // Red F0: the reflectance spectrum of sRGB red is high at long wavelengths and near 0 in
    // the blue-green (the RGB → spectrum upsampling is smooth, so 0.2 / 0.7 leave room; below
    // ~400 nm the sigmoid upsampling of saturated red rises again, so the band starts at 420).
    for i in 0..4 {
        let (l, v) = (lambda.lambda(i), b.specular_color.0[i]);
        if (420.0..500.0).contains(&l) {
            assert!(v < 0.2, "specular colour {v} at {l} nm should be dark (red texel)");
        } else if l > 610.0 {
            assert!(v > 0.7, "specular colour {v} at {l} nm should be bright (red texel)");
        }
    }
    let ls: Vec<f32> = (0..4).map(|i| lambda.lambda(i)).collect();
    assert!(
        ls.iter().any(|l| (420.0..500.0).contains(l)) && ls.iter().any(|&l| l > 610.0),
        "{ls:?}"
    );
}
