//! ECS pipeline wiring: custom systems plug into any stage, and renders are deterministic
//! whatever the thread count.

mod common;

use bevy_ecs::prelude::*;
use brume::app::{
    BuildNotes, BuildSystems, CameraOverride, DevelopSystems, DevelopedImage, Effects, FilmBuffer,
    Geometry, PunctualLight, RenderSettings, Renderer, Stage,
};
use brume::camera::Camera;
use brume::scene::{Light, LightKind};
use common::scenes::*;
use glam::Vec3;

fn small_scene() -> brume::scene::LoadedScene {
    let mut s = scene(
        vec![ground_quad(5.0, 0), flat_sphere(0.7, 12, 24, 1)],
        vec![lambert([0.6, 0.5, 0.4]), lambert([0.2, 0.4, 0.8])],
    );
    s.meshes[1].transform = glam::Mat4::from_translation(Vec3::new(0.0, 0.7, 0.0));
    s
}

fn camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 2.0, 4.0), Vec3::new(0.0, 0.5, 0.0), Vec3::Y, 0.9)
}

/// A Build-stage system that adds a light before the light sampler is built.
fn add_user_light(mut commands: Commands) {
    commands.spawn(PunctualLight(Light {
        name: "user light".into(),
        kind: LightKind::Point { intensity_cd: 500.0 },
        color: [1.0, 0.9, 0.8],
        position: Vec3::new(1.0, 3.0, 1.0),
        direction: -Vec3::Y,
        range_m: None,
    }));
}

#[test]
fn build_system_can_add_a_light() {
    let settings = RenderSettings { width: 16, height: 12, spp: 4, ..Default::default() };
    // Without the system the scene has no light: the default sun is added.
    let mut plain = Renderer::new(settings.clone());
    plain.world_mut().insert_resource(CameraOverride(camera()));
    plain.set_scene(small_scene());
    plain.run().unwrap();
    assert!(
        plain.world().resource::<Effects>().default_light,
        "default sun expected without user light"
    );

    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera()));
    r.set_scene(small_scene());
    r.add_systems(Stage::Build, add_user_light.before(BuildSystems::Lights));
    r.run().unwrap();
    let effects = r.world().resource::<Effects>();
    assert_eq!(effects.punctual_lights, 1, "the user's point light must be the only light");
    assert!(!effects.default_light, "no default sun once the user added a light");
    assert!(r.world().resource::<BuildNotes>().0.is_empty());
    let img = r.world().resource::<DevelopedImage>();
    assert!(
        img.linear.iter().any(|c| c.max_element() > 0.0),
        "the user light must light the scene"
    );
}

#[derive(Resource, Default)]
struct Seen(usize);

/// A Develop post-process that inverts nothing but records and scales the image.
fn halve_image(mut image: ResMut<DevelopedImage>, mut seen: ResMut<Seen>) {
    seen.0 = image.linear.len();
    for p in &mut image.linear {
        *p *= 0.5;
    }
}

#[test]
fn develop_system_post_processes_the_film() {
    let settings = RenderSettings { width: 10, height: 6, spp: 2, ..Default::default() };
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera()));
    r.world_mut().init_resource::<Seen>();
    r.set_scene(small_scene());
    r.add_systems(
        Stage::Develop,
        halve_image.after(DevelopSystems::Resolve).in_set(DevelopSystems::PostProcess),
    );
    r.run().unwrap();
    assert_eq!(r.world().resource::<Seen>().0, 60, "post-process must see every pixel");
    let film = r.world().resource::<FilmBuffer>().0.to_linear_srgb();
    let img = r.world().resource::<DevelopedImage>();
    for (a, b) in film.iter().zip(&img.linear) {
        // Halving is exact in floating point, and the film is resolved the same way
        // twice, so the post-processed image must equal half the film bit for bit.
        assert_eq!(*a * 0.5, *b, "post-process result differs from half the film");
    }
}

#[test]
fn build_stage_packs_every_triangle() {
    let mut r = Renderer::new(RenderSettings { width: 4, height: 4, spp: 1, ..Default::default() });
    let s = small_scene();
    let n = s.triangle_count();
    r.set_scene(s);
    r.prepare().unwrap();
    assert_eq!(r.world().resource::<Geometry>().0.triangle_count(), n);
}

fn render_with_threads(threads: usize) -> Vec<Vec3> {
    let settings =
        RenderSettings { width: 23, height: 17, spp: 6, threads, seed: 7, ..Default::default() };
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera()));
    r.set_scene(small_scene());
    r.add_systems(Stage::Build, add_user_light.before(BuildSystems::Lights));
    r.run().unwrap();
    r.world().resource::<DevelopedImage>().linear.clone()
}

#[test]
fn image_is_bit_identical_across_thread_counts() {
    let one = render_with_threads(1);
    let two = render_with_threads(2);
    let three = render_with_threads(3);
    assert!(one.iter().any(|c| c.max_element() > 0.0), "image must not be black");
    for (i, ((a, b), c)) in one.iter().zip(&two).zip(&three).enumerate() {
        assert_eq!(
            a.to_array().map(f32::to_bits),
            b.to_array().map(f32::to_bits),
            "pixel {i}: 1 vs 2 threads"
        );
        assert_eq!(
            a.to_array().map(f32::to_bits),
            c.to_array().map(f32::to_bits),
            "pixel {i}: 1 vs 3 threads"
        );
    }
}

#[test]
fn different_seeds_give_different_noise() {
    let settings =
        |seed| RenderSettings { width: 8, height: 8, spp: 2, seed, ..Default::default() };
    let run = |seed| {
        let mut r = Renderer::new(settings(seed));
        r.world_mut().insert_resource(CameraOverride(camera()));
        r.set_scene(small_scene());
        r.run().unwrap();
        r.world().resource::<DevelopedImage>().linear.clone()
    };
    assert_ne!(run(1), run(2), "the seed must change the sample sequences");
}

/// A Build system's error (here the sky's environment map cannot be read) stops the render
/// before any pass; the message is the error's own, one line naming the file, and the typed
/// stage error is reachable.
#[test]
fn build_error_stops_the_render_with_its_message() {
    use brume::scene::{SkyDesc, SkyModelDesc};
    let mut s = small_scene();
    s.sky = Some(SkyDesc {
        model: SkyModelDesc::EnvMap {
            path: "/nonexistent/sky_map.exr".into(),
            scale: 1.0,
            rotation_deg: 0.0,
        },
        turbidity: None,
        ground_albedo: None,
    });
    let mut r = Renderer::new(RenderSettings { width: 8, height: 8, spp: 1, ..Default::default() });
    r.set_scene(s);
    let e = r.run().expect_err("a missing environment map fails the render");
    let msg = e.to_string();
    assert!(msg.contains("/nonexistent/sky_map.exr") && !msg.contains('\n'), "{msg:?}");
    let brume::Error::System(inner) = &e else { panic!("a stage error, got {e:?}") };
    assert!(
        matches!(
            inner.downcast_ref::<brume::app::BuildError>(),
            Some(brume::app::BuildError::EnvMap(_))
        ),
        "{inner:?}"
    );
    assert!(r.world().get_resource::<brume::app::RenderProgress>().is_none_or(|p| p.passes == 0));
}

/// A user system that returns an error stops the render the same way.
#[test]
fn failing_user_system_stops_the_render() {
    fn refuse() -> bevy_ecs::error::Result {
        Err("the user system refused".into())
    }
    let mut r = Renderer::new(RenderSettings { width: 8, height: 8, spp: 1, ..Default::default() });
    r.set_scene(small_scene());
    r.add_systems(Stage::Build, refuse.before(BuildSystems::Lights));
    let e = r.run().expect_err("the user system's error is the render's");
    assert_eq!(e.to_string(), "the user system refused");
    // The next stage did not run: no pass was traced.
    assert_eq!(r.world().resource::<brume::app::RenderProgress>().passes, 0);
}

/// A Load error (a scene file that does not exist) is returned with the loader's message.
#[test]
fn load_error_names_the_file() {
    let mut r = Renderer::new(RenderSettings { width: 8, height: 8, spp: 1, ..Default::default() });
    r.set_scene_file("/nonexistent/model.glb");
    let e = r.run().expect_err("a missing file fails Load");
    assert!(e.to_string().contains("model.glb"), "{e}");
    let brume::Error::System(inner) = &e else { panic!("a stage error, got {e:?}") };
    let load = inner.downcast_ref::<brume::app::LoadError>().expect("Load's error type");
    assert!(matches!(load, brume::app::LoadError::Scene(brume::Error::Scene(_))), "{load:?}");
}
