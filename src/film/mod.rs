//! The film: per-pixel CIE XYZ accumulation with error estimates, development into a
//! displayable 8-bit image (exposure → tone map → sRGB OETF), and atomic EXR/PNG output
//! (the files themselves are [`crate::io`], re-exported here).
//! No ECS types; the application wraps [`Film`] in a resource.
//!
//! Data flow: `Film::pixels_mut` (rayon rows) ← `Pixel::add_sample(xyz)` →
//! [`Film::to_linear_srgb`] (what the EXR stores, before exposure) → [`develop`] → PNG.

mod develop;
pub mod error;
#[allow(clippy::module_inception)]
mod film;

pub use crate::io::{
    OutputError, check_writable, read_exr, write_bytes, write_exr, write_exr_rgba, write_png,
    write_png_rgba,
};
pub use develop::{
    Exposure, MIN_MASKED_FRACTION, ParseToneMapError, ToneMap, develop, develop_scaled,
    develop_with_scale, exposure_scale, exposure_scale_masked, srgb_oetf, unpremultiply,
    with_alpha8,
};
pub use error::{measured_relative_error, relative_error_estimate};
pub use film::{Film, FilmError, NEGATIVE_TOLERANCE, Pixel};
