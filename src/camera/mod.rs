//! Cameras: pinhole perspective and orthographic projections that turn film positions
//! into world-space rays, plus automatic framing of a scene's bounds.
//!
//! Convention (glTF 2.0 §3.10): the camera looks down its local −Z with +Y up; film
//! coordinates have (0, 0) at the top-left corner and grow right and down.

use glam::{Mat4, Vec2, Vec3};

use crate::geometry::Ray;

/// Projection of the active camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraProjection {
    /// Pinhole; vertical field of view in radians, in (0, π).
    Perspective {
        /// Vertical FOV, radians.
        yfov: f32,
    },
    /// Parallel projection; half height of the view in metres (> 0). The half width
    /// follows from the image aspect.
    Orthographic {
        /// Half height, m.
        ymag: f32,
    },
}

/// The camera that renders the image.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Camera → world rigid transform (no scale).
    pub transform: Mat4,
    /// Projection.
    pub projection: CameraProjection,
    /// Where it came from, for `brume info` ("glTF camera 'x'", "scene file", "auto").
    pub source: String,
}

impl Camera {
    /// A camera at `eye` looking at `target`.
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3, yfov: f32) -> Self {
        let up = if (target - eye).cross(up).length_squared() < 1e-12 {
            // Looking straight along `up`: pick any perpendicular up.
            if up.y.abs() < 0.9 { Vec3::Y } else { Vec3::Z }
        } else {
            up
        };
        // Camera → world: columns right, up, back (camera looks down −Z), eye.
        let f = (target - eye).normalize_or(-Vec3::Z);
        let r = f.cross(up).normalize_or(Vec3::X);
        let u = r.cross(f);
        Self {
            transform: Mat4::from_cols(
                r.extend(0.0),
                u.extend(0.0),
                (-f).extend(0.0),
                eye.extend(1.0),
            ),
            projection: CameraProjection::Perspective { yfov },
            source: "look-at".into(),
        }
    }

    /// Frame an axis-aligned box (min, max): look at its centre from the front (+Z is
    /// "front" for glTF assets, as in the Khronos samples and Blender's exporter), a little
    /// to the right and above, far enough that its bounding sphere fits.
    pub fn frame_bounds(lo: Vec3, hi: Vec3, aspect: f32) -> Self {
        let yfov = 40f32.to_radians();
        if !(lo.is_finite() && hi.is_finite()) || lo.cmpgt(hi).any() {
            let mut c = Self::look_at(Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, Vec3::Y, yfov);
            c.source = "automatic (empty scene)".into();
            return c;
        }
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(1e-6);
        // The narrower of the two fields of view must contain the sphere.
        let half = (0.5 * yfov).min((aspect * (0.5 * yfov).tan()).atan());
        let dist = radius / half.sin() * 1.05;
        let dir = Vec3::new(0.15, 0.2, 1.0).normalize();
        let mut c = Self::look_at(centre + dir * dist, centre, Vec3::Y, yfov);
        c.source = "automatic (framing the scene bounds)".into();
        c
    }

    /// World position of the eye.
    pub fn position(&self) -> Vec3 {
        self.transform.w_axis.truncate()
    }

    /// Unit viewing direction (camera −Z in world space).
    pub fn forward(&self) -> Vec3 {
        -self.transform.z_axis.truncate().normalize_or(Vec3::Z)
    }

    /// Ray through film position `film` (pixels, continuous) of a `width × height` image.
    #[inline]
    pub fn generate_ray(&self, film: Vec2, width: u32, height: u32) -> Ray {
        let (w, h) = (width as f32, height as f32);
        let aspect = w / h;
        // Normalised device coordinates in [-1, 1], +y up.
        let ndc = Vec2::new(2.0 * film.x / w - 1.0, 1.0 - 2.0 * film.y / h);
        match self.projection {
            CameraProjection::Perspective { yfov } => {
                let t = (0.5 * yfov).tan();
                let d_cam = Vec3::new(ndc.x * t * aspect, ndc.y * t, -1.0).normalize();
                let o = self.transform.transform_point3(Vec3::ZERO);
                Ray::new(o, self.transform.transform_vector3(d_cam).normalize())
            }
            CameraProjection::Orthographic { ymag } => {
                let o_cam = Vec3::new(ndc.x * ymag * aspect, ndc.y * ymag, 0.0);
                let o = self.transform.transform_point3(o_cam);
                Ray::new(o, self.forward())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_ray_looks_at_target() {
        let c = Camera::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y, 0.8);
        let r = c.generate_ray(Vec2::new(50.0, 25.0), 100, 50);
        let want = (-Vec3::new(1.0, 2.0, 3.0)).normalize();
        assert!((r.d - want).length() < 1e-5, "dir {:?} want {want:?}", r.d);
        // Top of the image is up.
        let top = c.generate_ray(Vec2::new(50.0, 0.0), 100, 50);
        assert!(top.d.y > r.d.y, "top ray {:?} should point higher than {:?}", top.d, r.d);
    }

    #[test]
    fn corner_rays_span_the_field_of_view() {
        let yfov = 1.0f32;
        let c = Camera::look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y, yfov);
        let top = c.generate_ray(Vec2::new(50.0, 0.0), 100, 100);
        let angle = top.d.dot(-Vec3::Z).acos();
        assert!((angle - 0.5 * yfov).abs() < 1e-5, "half angle {angle}");
    }

    #[test]
    fn framing_contains_the_bounds() {
        let (lo, hi) = (Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 1.0, 2.0));
        let c = Camera::frame_bounds(lo, hi, 16.0 / 9.0);
        let centre = 0.5 * (lo + hi);
        let to_c = (centre - c.position()).normalize();
        assert!(to_c.dot(c.forward()) > 0.9999, "camera must look at the centre");
        let dist = (centre - c.position()).length();
        assert!(dist > 0.5 * (hi - lo).length(), "camera must be outside the bounding sphere");
    }
}
