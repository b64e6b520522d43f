//! Cameras: the thin lens (pinhole limit, sharp focus plane, circle of confusion — exactly
//! on rays and measured in renders), the equirectangular camera against `brume sky`'s
//! lat-long image (the convention test), and glTF aspect-ratio handling.

mod common;

use brume::app::{
    ActiveCamera, BuildNotes, CameraOptions, CameraOverride, DevelopedImage, RenderSettings,
    Renderer,
};
use brume::camera::{Aperture, Camera, CameraProjection, ThinLens};
use brume::sampling::{Pcg32, Sampler};
use brume::scene::{
    CameraDesc, LoadedScene, MeshData, Projection, SkyDesc, SkyModelDesc, SunDesc, SunPosition,
};
use brume::sky::{SkyParams, render_latlong};
use common::scenes::*;
use glam::{Mat4, Vec2, Vec3};

fn lens_camera(radius: f32, focus: f32) -> Camera {
    let mut c = Camera::look_at(Vec3::new(0.3, 1.0, 2.0), Vec3::new(0.0, 0.2, -3.0), Vec3::Y, 0.7);
    c.lens = Some(ThinLens { radius_m: radius, focus_distance_m: focus });
    c
}

#[test]
fn zero_aperture_is_exactly_the_pinhole_camera() {
    let pinhole = {
        let mut c = lens_camera(0.0, 1.0);
        c.lens = None;
        c
    };
    let zero = lens_camera(0.0, 3.0);
    let mut rng = Pcg32::new(3, 7);
    for _ in 0..1000 {
        let film = Vec2::new(rng.next_f32() * 64.0, rng.next_f32() * 48.0);
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let (a, b) = (pinhole.generate_ray(film, 64, 48), zero.generate_ray_lens(film, 64, 48, u));
        assert_eq!((a.o, a.d), (b.o, b.d), "film {film}, lens sample {u}: rays differ");
        // A pinhole draws no lens sample: the sampler continues exactly as before.
        let mut s1 = Sampler::new(3, 4, 5, 6);
        let mut s2 = s1.clone();
        let c = zero.generate_ray_sampled(film, 64, 48, &mut s1);
        assert_eq!((c.o, c.d), (a.o, a.d), "sampled pinhole ray differs");
        assert_eq!(s1.next_1d(), s2.next_1d(), "the pinhole consumed a sample dimension");
    }
}

#[test]
fn points_on_the_focus_plane_are_sharp_and_defocus_follows_the_thin_lens_formula() {
    let (radius, focus) = (0.05f32, 4.0f32);
    let cam = lens_camera(radius, focus);
    let fwd = cam.forward();
    let (w, h) = (64u32, 48u32);
    let mut rng = Pcg32::new(11, 5);
    for _ in 0..2000 {
        let film = Vec2::new(rng.next_f32() * w as f32, rng.next_f32() * h as f32);
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let pin = cam.generate_ray(film, w, h);
        // Where the pinhole ray meets the focus plane (depth = focus along the axis).
        let p = pin.o + pin.d * (focus / pin.d.dot(fwd));
        let r = cam.generate_ray_lens(film, w, h, u);
        let miss = (p - r.o).cross(r.d).length();
        // f32 geometry at ≈ 4 m: 1e-5 relative.
        assert!(miss < 4e-5 * (p - r.o).length(), "focus-plane point {p} missed by {miss}");
        assert!((r.o - pin.o).length() <= radius * 1.0001, "ray starts off the lens: {}", r.o);
    }
    // Out of focus: the lens ray through lens point p_l that reaches a point X at depth z
    // on the pinhole ray of film position f0 leaves from film position
    // f0 + p_l (1/focus − 1/z) in image-plane units (the circle of confusion; its radius is
    // R |1/focus − 1/z|). Check that this ray passes through X.
    let t = (0.5f32 * 0.7).tan();
    let px_per_unit = 0.5 * h as f32 / t;
    for &z in &[1.0f32, 2.5, 9.0, 40.0] {
        for k in 0..64 {
            let f0 = Vec2::new(20.0 + k as f32 * 0.3, 30.0 - k as f32 * 0.2);
            let pin = cam.generate_ray(f0, w, h);
            let x = pin.o + pin.d * (z / pin.d.dot(fwd));
            let u = Vec2::new((k as f32 + 0.5) / 64.0, ((k * 37) % 64) as f32 / 64.0 + 0.004);
            let p_l = radius * brume::sampling::sample_uniform_disk_concentric(u);
            // Film y grows downwards while camera y grows upwards.
            let shift = p_l * (1.0 / focus - 1.0 / z) * px_per_unit;
            let f = f0 + Vec2::new(shift.x, -shift.y);
            let r = cam.generate_ray_lens(f, w, h, u);
            let miss = (x - r.o).cross(r.d).length();
            assert!(miss < 1e-4 * z, "z {z}: defocused ray misses X by {miss} m");
        }
    }
}

/// A small emissive square facing the camera at depth `z` (side `side` m), seen from the
/// origin down −Z.
fn emitter_at(z: f32, side: f32) -> LoadedScene {
    let s = 0.5 * side;
    let quad = MeshData {
        name: "emitter".into(),
        positions: vec![
            Vec3::new(-s, -s, -z),
            Vec3::new(s, -s, -z),
            Vec3::new(s, s, -z),
            Vec3::new(-s, s, -z),
        ],
        normals: vec![Vec3::Z; 4],
        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        tangents: vec![],
        indices: vec![0, 1, 2, 0, 2, 3],
        material: 0,
        ..Default::default()
    };
    let mut m = lambert([0.0; 3]);
    m.emissive = [1.0; 3];
    scene(vec![quad], vec![m])
}

/// Render it; returns (centroid, mean squared distance from the centroid), in pixels.
fn spot_moments(z: f32, side: f32, lens: Option<ThinLens>, size: u32, t: f32) -> (Vec2, f64) {
    let mut camera = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, 2.0 * t.atan());
    camera.lens = lens;
    let settings =
        RenderSettings { width: size, height: size, spp: 512, max_depth: 1, ..Default::default() };
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera));
    r.set_scene(emitter_at(z, side));
    r.run().expect("render");
    let img = &r.world().resource::<DevelopedImage>().linear;
    let lum: Vec<f64> = luminances(img);
    let total: f64 = lum.iter().sum();
    let mut c = (0.0f64, 0.0f64);
    for (k, v) in lum.iter().enumerate() {
        c.0 += v * ((k as u32 % size) as f64 + 0.5);
        c.1 += v * ((k as u32 / size) as f64 + 0.5);
    }
    let c = (c.0 / total, c.1 / total);
    let mut m2 = 0.0f64;
    for (k, v) in lum.iter().enumerate() {
        let dx = (k as u32 % size) as f64 + 0.5 - c.0;
        let dy = (k as u32 / size) as f64 + 0.5 - c.1;
        m2 += v * (dx * dx + dy * dy);
    }
    (Vec2::new(c.0 as f32, c.1 as f32), m2 / total)
}

#[test]
fn rendered_blur_disc_has_the_thin_lens_radius() {
    // 48 px over tan(half fov) = 0.015: 1600 px per image-plane unit.
    let (size, t) = (48u32, 0.015f32);
    let px = 0.5 * size as f32 / t;
    let (radius, focus, z) = (0.02f32, 4.0f32, 2.0f32);
    // The square spans 3 px in the pinhole image.
    let side = 3.0 / px * z;
    let lens = Some(ThinLens { radius_m: radius, focus_distance_m: focus });
    let (c_pin, m_pin) = spot_moments(z, side, None, size, t);
    let (c_dof, m_dof) = spot_moments(z, side, lens, size, t);
    // The blur kernel is a uniform disc of radius b = R |1/f − 1/z| (image-plane units), so
    // the mean squared radius grows by b²/2 over the pinhole image's.
    let b = (radius * (1.0 / focus - 1.0 / z)).abs() * px;
    let measured = (2.0 * (m_dof - m_pin)).sqrt();
    eprintln!("blur radius: thin-lens {b:.3} px, measured {measured:.3} px");
    // ≈ 6000 emitter hits: the second moment has ≈ 1 % relative noise, the radius ≈ 0.5 %;
    // 3 % also covers the 1 px border the disc's edge pixels spill into.
    assert!((measured / b as f64 - 1.0).abs() < 0.03, "blur radius {measured} vs {b}");
    assert!((c_dof - c_pin).length() < 0.2, "the blurred spot is centred on the pinhole image");
    // On the focus plane the image is the pinhole image: same centre and spread.
    let side_f = 3.0 / px * focus;
    let (c_pin_f, m_pin_f) = spot_moments(focus, side_f, None, size, t);
    let (c_f, m_f) = spot_moments(focus, side_f, lens, size, t);
    assert!((c_f - c_pin_f).length() < 0.05, "in-focus centre {c_f} vs pinhole {c_pin_f}");
    // Pinhole spread: s²/6 + 1/6 px² ≈ 1.67; noise of a few per cent.
    assert!((m_f / m_pin_f - 1.0).abs() < 0.05, "in-focus spread {m_f} vs pinhole {m_pin_f}");
}

#[test]
fn equirect_render_of_an_empty_scene_matches_brume_sky() {
    let (w, h) = (64u32, 32u32);
    let params = SkyParams { sun_elevation_deg: 30.0, sun_azimuth_deg: 70.0, ..Default::default() };
    let (model, _) = params.build();
    let want = render_latlong(&model, None, w);
    let s = LoadedScene {
        sky: Some(SkyDesc {
            model: SkyModelDesc::HosekWilkie,
            turbidity: Some(3.0),
            ground_albedo: Some(0.3),
        }),
        sun: Some(SunDesc {
            position: SunPosition::Angles { elevation_deg: 30.0, azimuth_deg: 70.0 },
            angular_diameter_deg: None,
            enabled: false,
        }),
        ..Default::default()
    };
    // A camera looking somewhere arbitrary: the panorama is in world axes regardless.
    let mut camera =
        Camera::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 1.0, -2.0), Vec3::Y, 0.5);
    camera.projection = CameraProjection::Equirectangular;
    let settings =
        RenderSettings { width: w, height: h, spp: 128, max_depth: 2, ..Default::default() };
    let mut r = Renderer::new(settings);
    r.world_mut().insert_resource(CameraOverride(camera));
    r.set_scene(s);
    r.run().expect("render");
    let got = r.world().resource::<DevelopedImage>().linear.clone();
    let (lg, lw) = (luminances(&got), luminances(&want));
    // Sky rows only (the ground is black in both); compare luminance per pixel.
    let sky_px = (w * h / 2) as usize;
    let (mut se, mut sw, mut sg) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..sky_px {
        se += (lg[k] - lw[k]).powi(2);
        sw += lw[k];
        sg += lg[k];
    }
    let mean = sw / sky_px as f64;
    let rel_rmse = (se / sky_px as f64).sqrt() / mean;
    eprintln!("equirect vs brume sky: mean ratio {:.4}, rel. RMSE {rel_rmse:.4}", sg / sw);
    // 128 spp of 4 wavelengths on a smooth spectrum: ≈ 1–2 % noise per pixel; the pixel
    // footprint vs the centre sample adds < 0.5 %. A mirrored or shifted panorama moves the
    // sun-side brightening (2–3× the opposite side) and fails by > 20 %.
    assert!(rel_rmse < 0.05, "relative RMSE {rel_rmse}");
    assert!((sg / sw - 1.0).abs() < 0.01, "mean ratio {}", sg / sw);
    assert!(lg[sky_px..].iter().all(|v| *v == 0.0), "below the horizon must be black");
}

#[test]
fn gltf_aspect_ratio_keeps_the_vertical_fov_and_notes_a_mismatch() {
    let yfov = 0.8f32;
    let mut s = scene(vec![ground_quad(5.0, 0)], vec![lambert([0.5; 3])]);
    s.cameras.push(CameraDesc {
        name: "cam".into(),
        projection: Projection::Perspective { yfov_rad: yfov, aspect: Some(2.0) },
        transform: Mat4::from_translation(Vec3::new(0.0, 1.0, 5.0)),
    });
    let settings = RenderSettings { width: 60, height: 40, spp: 1, ..Default::default() };
    let mut r = Renderer::new(settings);
    r.set_scene(s);
    r.prepare().expect("prepare");
    let notes = &r.world().resource::<BuildNotes>().0;
    assert!(notes.iter().any(|n| n.contains("aspect ratio 2.0000")), "notes: {notes:?}");
    let cam = &r.world().resource::<ActiveCamera>().0;
    assert_eq!(cam.projection, CameraProjection::Perspective { yfov_rad: yfov }, "yfov kept");
    // Top-centre and right-centre rays: vertical half-angle yfov/2, horizontal
    // atan(1.5 · tan(yfov/2)) for the 60 × 40 image.
    let fwd = cam.forward();
    let top = cam.generate_ray(Vec2::new(30.0, 0.0), 60, 40).d.dot(fwd).acos();
    let right = cam.generate_ray(Vec2::new(60.0, 20.0), 60, 40).d.dot(fwd).acos();
    assert!((top - 0.5 * yfov).abs() < 1e-4, "vertical half angle {top}");
    let want = (1.5 * (0.5 * yfov).tan()).atan();
    assert!((right - want).abs() < 1e-4, "horizontal half angle {right} vs {want}");
}

#[test]
fn camera_options_set_the_lens_and_autofocus() {
    // f/2 at the full-frame focal length of a 40° view, autofocus on the plane 3 m below.
    let s = scene(vec![ground_quad(50.0, 0)], vec![lambert([0.5; 3])]);
    let yfov = 40f32.to_radians();
    let camera =
        Camera::look_at(Vec3::new(0.0, 3.0, 0.0), Vec3::new(0.0, 0.0, -1e-3), Vec3::Z, yfov);
    let mut r = Renderer::new(RenderSettings { width: 8, height: 8, spp: 1, ..Default::default() });
    r.world_mut().insert_resource(CameraOverride(camera));
    r.world_mut().insert_resource(CameraOptions {
        aperture: Some(Aperture::FNumber { n: 2.0, focal_length_m: None }),
        ..Default::default()
    });
    r.set_scene(s);
    r.prepare().expect("prepare");
    let lens = r.world().resource::<ActiveCamera>().0.lens.expect("a lens");
    let f = 0.012 / (0.5 * yfov).tan();
    assert!((lens.radius_m - f / 4.0).abs() < 1e-6, "radius {} vs f/2N {}", lens.radius_m, f / 4.0);
    // The centre ray hits the plane at 3 m (f32 intersection: 1e-4).
    assert!((lens.focus_distance_m - 3.0).abs() < 1e-4, "autofocus {}", lens.focus_distance_m);
}
