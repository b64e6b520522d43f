//! Cameras: perspective and orthographic projections (pinhole or thin lens) and an
//! equirectangular (lat-long) panorama, which turn film positions into world-space rays,
//! plus automatic framing of a scene's bounds.
//!
//! Convention (glTF 2.0 §3.10): the camera looks down its local −Z with +Y up; film
//! coordinates have (0, 0) at the top-left corner and grow right and down.
//!
//! **Thin lens** ([`ThinLens`], PBR 4e §5.2.3): a lens of radius `radius_m` in the camera's
//! z = 0 plane, focused on the plane z = −`focus_distance_m`. The pinhole ray through a film
//! position meets the focus plane at p_f; the thin-lens ray starts at a point p_l of the lens,
//! drawn uniformly over the disc with Shirley–Chiu concentric mapping, and goes through
//! p_f. Points on the focus plane are therefore sharp (every lens point sees them at the
//! pinhole position), and a point at depth z is spread over a disc of radius
//! `radius_m · |1/focus − 1/z|` in units of the pinhole image plane at distance 1 (the
//! thin-lens circle of confusion, PBR 4e eq. 5.3 in image-plane units). A lens of radius 0
//! is exactly the pinhole camera. The field of view is that of the pinhole (the film is
//! scaled with focus, as in pbrt), so focusing does not zoom.
//!
//! **Equirectangular** ([`CameraProjection::Equirectangular`]): a full-sphere lat-long image
//! from the camera's position in exactly the convention of `brume sky` and `--envmap`:
//! film u = x/W → azimuth φ = 2πu from +X towards +Z, v = y/H → polar angle θ = πv from +Y,
//! direction (sin θ cos φ, cos θ, sin θ sin φ) — in *world* axes, whatever way the camera
//! looks, so a render is a lat-long environment map of the scene seen from that point (a
//! 2:1 image gives square texels). It has no lens.
//!
//! **Lens options** (`lens_options.rs`): [`apply_lens_options`] applies the user's
//! projection, aperture and focus choices; [`autofocus_distance`] focuses on the first
//! surface under the centre pixel, given the scene as a ray → hit-distance function.

mod lens_options;

pub use lens_options::{LensOptions, apply_lens_options, autofocus_distance};

use glam::{Mat4, Vec2, Vec3};

use crate::geometry::Ray;
use crate::sampling::{Sampler, sample_uniform_disk_concentric};

/// A thin lens for depth of field (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// Lens (aperture) radius, m, finite and ≥ 0 (0 = pinhole).
    pub radius_m: f32,
    /// Distance from the lens to the plane in focus, m, > 0 (may be +∞: focus at infinity).
    pub focus_distance_m: f32,
}

impl ThinLens {
    /// Full-frame (36 × 24 mm) sensor height, m: the reference for f-numbers when a camera
    /// gives only a field of view (a glTF camera has no focal length).
    pub const SENSOR_HEIGHT_M: f32 = 0.024;

    /// Focal length (m) that a camera of vertical field of view `yfov` (radians) has on a
    /// full-frame sensor: `f = (h/2) / tan(yfov/2)`, h = 24 mm.
    pub fn full_frame_focal_length_m(yfov: f32) -> f32 {
        0.5 * Self::SENSOR_HEIGHT_M / (0.5 * yfov).tan()
    }

    /// Aperture radius of f-number `n` at focal length `focal_length_m`: the entrance pupil
    /// diameter is f/N, so the radius is `f / (2N)`.
    pub fn radius_from_f_number(n: f32, focal_length_m: f32) -> f32 {
        focal_length_m / (2.0 * n)
    }
}

/// How a user gives the aperture: a lens radius, or an f-number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aperture {
    /// Lens radius, m, finite and ≥ 0 (0 = pinhole).
    Radius(f32),
    /// f-number N (> 0, finite), at `focal_length_m` (m, > 0) or, when `None`, at the
    /// full-frame focal length of the camera's vertical field of view
    /// ([`ThinLens::full_frame_focal_length_m`]).
    FNumber {
        /// f-number N.
        n: f32,
        /// Focal length, m.
        focal_length_m: Option<f32>,
    },
}

impl Aperture {
    /// Lens radius in metres for a camera with `projection`; `Err` explains why not (an
    /// f-number on an orthographic camera without a focal length).
    pub fn radius_m(&self, projection: &CameraProjection) -> Result<f32, String> {
        match *self {
            Aperture::Radius(r) => Ok(r),
            Aperture::FNumber { n, focal_length_m: Some(f) } => {
                Ok(ThinLens::radius_from_f_number(n, f))
            }
            Aperture::FNumber { n, focal_length_m: None } => match *projection {
                CameraProjection::Perspective { yfov_rad: yfov } => {
                    Ok(ThinLens::radius_from_f_number(n, ThinLens::full_frame_focal_length_m(yfov)))
                }
                _ => Err(format!(
                    "f/{n} needs a focal length on a camera without a field of view (give \
                     an aperture radius or a focal length)"
                )),
            },
        }
    }

    /// Check the ranges (radius ≥ 0, N > 0, focal length > 0, all finite).
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            Aperture::Radius(r) if !(r.is_finite() && r >= 0.0) => {
                Err(format!("aperture radius {r} m must be finite and ≥ 0"))
            }
            Aperture::FNumber { n, .. } if !(n.is_finite() && n > 0.0) => {
                Err(format!("f-number {n} must be finite and > 0"))
            }
            Aperture::FNumber { focal_length_m: Some(f), .. } if !(f.is_finite() && f > 0.0) => {
                Err(format!("focal length {f} m must be finite and > 0"))
            }
            _ => Ok(()),
        }
    }
}

/// Projection of the active camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraProjection {
    /// Pinhole; vertical field of view in radians, in (0, π).
    Perspective {
        /// Vertical FOV, radians.
        yfov_rad: f32,
    },
    /// Parallel projection; half height of the view in metres (> 0). The half width
    /// follows from the image aspect.
    Orthographic {
        /// Half height, m.
        ymag_m: f32,
    },
    /// Full-sphere lat-long panorama in world axes (the `brume sky` convention; module docs).
    Equirectangular,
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
    /// Thin lens for depth of field; `None` (or radius 0) = pinhole. Ignored by the
    /// equirectangular projection.
    pub lens: Option<ThinLens>,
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
            projection: CameraProjection::Perspective { yfov_rad: yfov },
            source: "look-at".into(),
            lens: None,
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

    /// The active lens: `Some` only for a radius > 0 on a projection that has a lens.
    #[inline]
    fn active_lens(&self) -> Option<ThinLens> {
        match self.projection {
            CameraProjection::Equirectangular => None,
            _ => self.lens.filter(|l| l.radius_m > 0.0),
        }
    }

    /// Ray through film position `film` (pixels, continuous) of a `width × height` image,
    /// drawing the lens sample from `sampler` only when the camera has a lens (so pinhole
    /// renders use exactly the sample dimensions they always did).
    #[inline]
    pub fn generate_ray_sampled(
        &self,
        film: Vec2,
        width: u32,
        height: u32,
        sampler: &mut Sampler,
    ) -> Ray {
        let u_lens = if self.active_lens().is_some() { sampler.next_2d() } else { Vec2::ZERO };
        self.generate_ray_lens(film, width, height, u_lens)
    }

    /// Pinhole ray through film position `film` (pixels, continuous) of a `width × height`
    /// image: the ray through the lens centre.
    #[inline]
    pub fn generate_ray(&self, film: Vec2, width: u32, height: u32) -> Ray {
        self.generate_ray_lens(film, width, height, Vec2::splat(0.5))
    }

    /// Ray through film position `film` and lens sample `u_lens` ∈ [0, 1)² (mapped
    /// concentrically onto the lens disc; (0.5, 0.5) is the lens centre).
    #[inline]
    pub fn generate_ray_lens(&self, film: Vec2, width: u32, height: u32, u_lens: Vec2) -> Ray {
        let (w, h) = (width as f32, height as f32);
        let aspect = w / h;
        // Normalised device coordinates in [-1, 1], +y up.
        let ndc = Vec2::new(2.0 * film.x / w - 1.0, 1.0 - 2.0 * film.y / h);
        let lens = self.active_lens();
        // Lens point (camera space, z = 0) and 1/focus distance.
        let (p_lens, inv_focus) = match lens {
            Some(l) => (
                (l.radius_m * sample_uniform_disk_concentric(u_lens)).extend(0.0),
                1.0 / l.focus_distance_m,
            ),
            None => (Vec3::ZERO, 0.0),
        };
        match self.projection {
            CameraProjection::Perspective { yfov_rad: yfov } => {
                let t = (0.5 * yfov).tan();
                // Pinhole direction scaled to z = −1: its focus-plane point is d·focus, so
                // (p_f − p_lens)/focus = d − p_lens/focus (finite for focus = ∞).
                let d_cam = Vec3::new(ndc.x * t * aspect, ndc.y * t, -1.0);
                let d = if lens.is_some() { d_cam - p_lens * inv_focus } else { d_cam };
                let o = self.transform.transform_point3(p_lens);
                Ray::new(o, self.transform.transform_vector3(d.normalize()).normalize())
            }
            CameraProjection::Orthographic { ymag_m: ymag } => {
                let o_cam = Vec3::new(ndc.x * ymag * aspect, ndc.y * ymag, 0.0);
                if lens.is_none() {
                    let o = self.transform.transform_point3(o_cam);
                    return Ray::new(o, self.forward());
                }
                let d = (Vec3::NEG_Z - p_lens * inv_focus).normalize();
                let o = self.transform.transform_point3(o_cam + p_lens);
                Ray::new(o, self.transform.transform_vector3(d).normalize())
            }
            CameraProjection::Equirectangular => {
                let (u, v) = (film.x / w, film.y / h);
                let (st, ct) = (std::f32::consts::PI * v.clamp(0.0, 1.0)).sin_cos();
                let (sp, cp) = (std::f32::consts::TAU * u).sin_cos();
                Ray::new(self.position(), Vec3::new(st * cp, ct, st * sp))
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
