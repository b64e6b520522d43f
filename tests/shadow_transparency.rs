//! Shadow rays and see-through surfaces: a culled single-sided back face, an alpha-masked
//! cut-out and an alpha-blended pane let direct light through exactly as much as camera
//! paths see through them (glTF 2.0 §3.9.4 alpha, §3.9.5 doubleSided), and emissive discs
//! are light-sampled without bias.

mod common;

use std::sync::Arc;

use brume::app::{CameraOverride, DevelopedImage, Lights, RenderSettings, Renderer};
use brume::camera::Camera;
use brume::scene::{
    AlphaMode, LoadedScene, Material, MeshData, MeshInstance, ShapeInstance, ShapeKind,
};
use brume::testing::render::nee_and_bsdf_only;
use common::scenes::*;
use glam::{Mat4, Vec3};

/// A square pane at height 1 m over the floor, normal `normal_up ? +Y : −Y`.
fn pane(material: u32, normal_up: bool) -> MeshInstance {
    let mut m: MeshData = ground_quad(0.6, material);
    if !normal_up {
        for n in &mut m.normals {
            *n = -*n;
        }
        for t in m.indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    MeshInstance {
        mesh: Arc::new(m),
        transform: Mat4::from_translation(Vec3::Y),
        node_name: "pane".into(),
        extras: None,
    }
}

/// Mean film luminance of the floor straight under the pane, lit only by a sun from
/// straight above (direct light only: one diffuse bounce, no sky).
fn floor_under(pane_material: Option<(Material, bool)>) -> f64 {
    let mut scene = LoadedScene { materials: vec![lambert([0.5; 3])], ..Default::default() };
    scene.meshes.push(MeshInstance {
        mesh: Arc::new(ground_quad(5.0, 0)),
        transform: Mat4::IDENTITY,
        node_name: "floor".into(),
        extras: None,
    });
    if let Some((m, up)) = pane_material {
        scene.materials.push(m);
        scene.meshes.push(pane(1, up));
    }
    scene.lights.push(sun(1000.0, [1.0; 3], -Vec3::Y));
    // Looking up at the floor's underside would see nothing: look down from below the
    // pane's plane, at a slant, so the pane is out of view and only its shadow shows.
    let camera = Camera::look_at(Vec3::new(0.0, 0.9, 0.9), Vec3::ZERO, Vec3::Y, 0.3);
    let settings =
        RenderSettings { width: 16, height: 16, spp: 16, max_depth: 2, ..Default::default() };
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera));
    r.set_scene(scene);
    r.prepare().expect("prepare");
    assert_eq!(r.world().resource::<Lights>().0.lights().len(), 1, "the sun alone");
    while r.render_pass().expect("pass") {}
    r.finish().expect("finish");
    let (mean, _) = mean_and_se(&luminances(&r.world().resource::<DevelopedImage>().linear));
    mean
}

fn gltf_material(alpha: f32, mode: AlphaMode, double_sided: bool) -> Material {
    Material {
        base_color: [0.8, 0.8, 0.8, alpha],
        alpha_mode: mode,
        double_sided,
        cull_back_face: true,
        ..lambert([0.8; 3])
    }
}

#[test]
fn shadow_rays_see_through_as_camera_rays_do() {
    let open = floor_under(None);
    assert!(open > 0.0, "the sun lights the floor");
    let ratio = |m: Material, up: bool| floor_under(Some((m, up))) / open;

    // An opaque pane casts a full shadow, whichever way it faces when double-sided.
    let opaque = ratio(gltf_material(1.0, AlphaMode::Opaque, true), false);
    assert!(opaque < 1e-6, "opaque pane: {opaque}");
    // Single-sided panes are culled as seen *from the ray*, for shadow rays exactly as for
    // BSDF-sampled rays (both estimate the same light for MIS). Front facing the floor:
    // the floor's rays meet the front, so it shadows.
    let front = ratio(gltf_material(1.0, AlphaMode::Opaque, false), false);
    assert!(front < 1e-6, "single-sided pane facing the floor: {front}");
    // Back facing the floor: culled, no shadow. Exact up to float rounding: the same
    // samples, the same light (the pane is out of view).
    let back = ratio(gltf_material(1.0, AlphaMode::Opaque, false), true);
    assert!((back - 1.0).abs() < 1e-5, "culled back face must not shadow: {back}");
    // Alpha MASK below the cut-off: a hole.
    let masked = ratio(gltf_material(0.2, AlphaMode::Mask(0.5), true), true);
    assert!((masked - 1.0).abs() < 1e-5, "masked-out pane: {masked}");
    let kept = ratio(gltf_material(0.7, AlphaMode::Mask(0.5), true), true);
    assert!(kept < 1e-6, "masked-in pane: {kept}");
    // Alpha BLEND 0.3: 70 % of the sunlight passes (the expected value of the camera
    // path's stochastic choice), exactly.
    let blend = ratio(gltf_material(0.3, AlphaMode::Blend, true), true);
    assert!((blend - 0.7).abs() < 1e-4, "blended pane lets {blend} through, expected 0.7");
}

/// An emissive disc facing down over a floor: NEE (area sampling of the disc) and BSDF
/// sampling alone give the same image, and NEE is far less noisy.
#[test]
fn emissive_disc_nee_and_bsdf_only_agree() {
    let mut scene =
        LoadedScene { materials: vec![lambert([0.7; 3]), lamp(1.0e5)], ..Default::default() };
    scene.shapes.push(floor_plane(0));
    // A disc's normal is local +Y; flip it to face the floor.
    scene.shapes.push(ShapeInstance {
        kind: ShapeKind::Disc { radius_m: 0.5 },
        transform: Mat4::from_translation(Vec3::Y * 1.2)
            * Mat4::from_rotation_x(std::f32::consts::PI),
        material: 1,
        uv_scale: 1.0,
        name: "lamp".into(),
    });
    let camera = Camera::look_at(Vec3::new(0.0, 0.6, 3.0), Vec3::ZERO, Vec3::Y, 0.5);
    let settings = |nee: bool| RenderSettings {
        width: 24,
        height: 24,
        spp: if nee { 64 } else { 1024 },
        max_depth: 2,
        seed: if nee { 1 } else { 2 },
        ..Default::default()
    };
    let (a, b) = nee_and_bsdf_only(&scene, &camera, settings, |r| {
        let lights = &r.world().resource::<Lights>().0;
        assert!(
            lights.lights().iter().any(|l| matches!(l, brume::lights::Light::Disc { .. })),
            "the disc is a light"
        );
    });
    let (mean_a, se_a) = mean_and_se(&a);
    let (mean_b, se_b) = mean_and_se(&b);
    let (d, se) = paired_difference(&a, &b);
    eprintln!(
        "NEE {mean_a:.5} ± {se_a:.1e}, BSDF only {mean_b:.5} ± {se_b:.1e}, difference {d:.2e} ± {se:.1e}"
    );
    assert!(mean_a > 0.0, "the disc lights the floor");
    // Independent pixels: 4 se is a false failure once in 16 000 runs; a wrong area pdf or
    // a missing cosine shifts NEE by tens of percent.
    assert!(d.abs() < 4.0 * se, "NEE {mean_a} vs BSDF-only {mean_b}: {:.1} se apart", d.abs() / se);
    assert!(se < 0.01 * mean_a, "noise {se} too large for a 1 % comparison");
}
