//! The film: per-pixel CIE XYZ accumulation with error estimates, development into a
//! displayable 8-bit image (exposure → tone map → sRGB OETF), and atomic EXR/PNG output.
//! No ECS types; the application wraps [`Film`] in a resource.
//!
//! Data flow: `Film::pixels_mut` (rayon rows) ← `Pixel::add_sample(xyz)` →
//! [`Film::to_linear_srgb`] (what the EXR stores, before exposure) → [`develop`] → PNG.

mod develop;
pub mod error;
#[allow(clippy::module_inception)]
mod film;
mod output;

pub use develop::{
    Exposure, ParseToneMapError, ToneMap, develop, develop_with_scale, exposure_scale, srgb_oetf,
};
pub use error::{measured_relative_error, relative_error_estimate};
pub use film::{Film, FilmError, NEGATIVE_TOLERANCE, Pixel};
pub use output::{OutputError, check_writable, read_exr, write_bytes, write_exr, write_png};
