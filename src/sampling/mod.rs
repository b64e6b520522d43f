//! Random numbers, sample generation, warps and tabulated distributions.
//!
//! * [`rng`]: PCG32 and integer hashes (independent random numbers, seeding);
//! * [`sampler`]: the deterministic low-discrepancy per-pixel [`Sampler`]
//!   (padded Owen-scrambled Sobol);
//! * [`warp`]: square → disk/hemisphere/sphere/cone/triangle maps with pdfs and inverses;
//! * [`distribution`]: piecewise-constant 1D/2D distributions (light selection, sky).
//!
//! This module knows nothing about scenes, spectra or materials.

pub mod angular;
pub mod distribution;
pub mod equiangular;
pub mod rng;
pub mod sampler;
pub mod warp;

pub use angular::{sample_uniform_angle, uniform_angle_pdf};
pub use distribution::{Distribution1D, Distribution2D};
pub use equiangular::Equiangular;
pub use rng::{Pcg32, hash3, mix_bits, u32_to_unit_f32};
pub use sampler::Sampler;
pub use warp::{
    MIN_CONE_ONE_MINUS_COS, ONE_MINUS_EPSILON, cosine_hemisphere_pdf, invert_cosine_hemisphere,
    invert_uniform_disk_concentric, invert_uniform_hemisphere, invert_uniform_sphere,
    invert_uniform_triangle, one_minus_cos, sample_cosine_hemisphere, sample_uniform_cone,
    sample_uniform_cone_omc, sample_uniform_disk_concentric, sample_uniform_hemisphere,
    sample_uniform_sphere, sample_uniform_triangle, spherical_direction, uniform_cone_pdf,
    uniform_cone_pdf_omc, uniform_disk_pdf, uniform_hemisphere_pdf, uniform_sphere_pdf,
};
