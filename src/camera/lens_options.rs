//! The user's lens choices applied to a camera: the equirectangular panorama, a thin-lens
//! aperture, and its focus distance, given or found by autofocus on the centre pixel.
//!
//! The camera knows nothing of the scene, so autofocus takes the scene as a function from a
//! ray to the distance of its first surface hit.

use glam::Vec2;

use super::{Aperture, Camera, CameraProjection, ThinLens};
use crate::geometry::Ray;

/// Lens choices (`--camera`, `--aperture`, `--focus-distance` and their scene-file keys).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LensOptions {
    /// Replace the projection by the equirectangular panorama (same position; world axes).
    pub equirect: bool,
    /// Thin-lens aperture; `None` = pinhole.
    pub aperture: Option<Aperture>,
    /// Focus distance, m, > 0 (may be +∞); `None` = autofocus ([`autofocus_distance`]).
    pub focus_distance_m: Option<f32>,
}

/// Autofocus: the distance (m) to the first surface along the camera's centre ray through
/// the lens centre, or `None` when it hits nothing. `first_hit` gives the ray parameter
/// of the nearest hit (the ray direction is unit, so it is a distance). The centre ray of
/// a perspective or orthographic camera runs along its axis, so this is also the distance
/// of the focus plane.
pub fn autofocus_distance(camera: &Camera, first_hit: impl Fn(&Ray) -> Option<f32>) -> Option<f32> {
    let mut pinhole = camera.clone();
    pinhole.lens = None;
    let ray = pinhole.generate_ray(Vec2::new(500.0, 500.0), 1000, 1000);
    first_hit(&ray).filter(|t| t.is_finite() && *t > 0.0)
}

/// Apply `options` to `camera` and return the notes for the user (depth of field on or
/// off, and why). An f-number the projection cannot turn into a radius turns depth of
/// field off with a note; a radius that is 0 or NaN leaves the pinhole. Autofocus uses
/// `first_hit` (see [`autofocus_distance`]); without a hit the focus is at infinity.
pub fn apply_lens_options(
    camera: &mut Camera,
    options: &LensOptions,
    first_hit: impl Fn(&Ray) -> Option<f32>,
) -> Vec<String> {
    let mut notes = Vec::new();
    if options.equirect {
        camera.projection = CameraProjection::Equirectangular;
        camera.source.push_str(", equirectangular (lat-long, world axes)");
        if options.aperture.is_some() {
            notes.push("the equirectangular camera has no lens: --aperture is ignored".into());
        }
        return notes;
    }
    let Some(aperture) = options.aperture else { return notes };
    let radius = match aperture.radius_m(&camera.projection) {
        Ok(r) => r,
        Err(m) => {
            notes.push(format!("depth of field off: {m}"));
            return notes;
        }
    };
    if radius.is_nan() || radius <= 0.0 {
        return notes;
    }
    let (focus, how) = match options.focus_distance_m {
        Some(d) => (d, "given"),
        None => match autofocus_distance(camera, first_hit) {
            Some(t) => (t, "autofocus on the centre pixel"),
            None => (f32::INFINITY, "autofocus: nothing under the centre pixel"),
        },
    };
    camera.lens = Some(ThinLens { radius_m: radius, focus_distance_m: focus });
    notes.push(format!(
        "depth of field: aperture radius {:.2} mm, focus distance {focus:.3} m ({how})",
        radius * 1e3
    ));
    notes
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// The plane z = 0, seen from +Z: the ray parameter of its hit.
    fn plane_z0(ray: &Ray) -> Option<f32> {
        let t = -ray.o.z / ray.d.z;
        (t > 0.0).then_some(t)
    }

    fn camera_at(eye: Vec3) -> Camera {
        Camera::look_at(eye, eye - Vec3::Z, Vec3::Y, 0.7)
    }

    #[test]
    fn autofocus_finds_the_plane_in_front() {
        let c = camera_at(Vec3::new(0.3, -0.2, 5.0));
        let d = autofocus_distance(&c, plane_z0).expect("the plane is in front of the camera");
        // The centre ray is the camera axis, 5 m to the plane; a rounding in the direction.
        assert!((d - 5.0).abs() < 1e-5, "focus {d}");
        assert_eq!(autofocus_distance(&c, |_| None), None, "nothing hit");
        assert_eq!(autofocus_distance(&c, |_| Some(-1.0)), None, "behind the camera is no hit");
    }

    #[test]
    fn aperture_with_autofocus_sets_a_thin_lens_on_the_plane() {
        let mut c = camera_at(Vec3::new(0.0, 0.0, 2.5));
        let o = LensOptions { aperture: Some(Aperture::Radius(0.01)), ..Default::default() };
        let notes = apply_lens_options(&mut c, &o, plane_z0);
        let lens = c.lens.expect("a lens of radius 1 cm");
        assert_eq!(lens.radius_m, 0.01);
        // As above: the axis distance, 2.5 m, up to a rounding.
        assert!((lens.focus_distance_m - 2.5).abs() < 1e-5, "{lens:?}");
        assert!(notes[0].contains("autofocus on the centre pixel"), "{notes:?}");
        let mut c = camera_at(Vec3::ZERO);
        let given = LensOptions { focus_distance_m: Some(7.0), ..o };
        apply_lens_options(&mut c, &given, |_| panic!("a given focus needs no autofocus"));
        assert_eq!(c.lens.map(|l| l.focus_distance_m), Some(7.0));
        let mut c = camera_at(Vec3::ZERO);
        apply_lens_options(&mut c, &o, |_| None);
        assert_eq!(c.lens.map(|l| l.focus_distance_m), Some(f32::INFINITY), "nothing to focus on");
    }

    #[test]
    fn equirect_has_no_lens_and_no_options_change_nothing() {
        let mut c = camera_at(Vec3::ZERO);
        let o = LensOptions {
            equirect: true,
            aperture: Some(Aperture::Radius(0.01)),
            focus_distance_m: None,
        };
        let notes = apply_lens_options(&mut c, &o, plane_z0);
        assert_eq!(c.projection, CameraProjection::Equirectangular);
        assert!(c.lens.is_none() && notes[0].contains("no lens"), "{notes:?}");
        let mut c = camera_at(Vec3::ZERO);
        let before = c.clone();
        assert!(apply_lens_options(&mut c, &LensOptions::default(), plane_z0).is_empty());
        assert_eq!(c.transform, before.transform);
        assert!(c.lens.is_none());
    }
}
