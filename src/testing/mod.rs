//! The test toolkit: what brume's own unit and integration tests share, and what a
//! downstream crate can use to test its systems and materials the same way.
//!
//! Compiled for the crate's unit tests and behind the `testing` cargo feature (off by
//! default, so `cargo build` leaves it out; the crate's integration tests enable it through
//! a dev-dependency on brume itself). It is test support, not a layer of the renderer:
//! only test code imports it (`docs/architecture.md`).
//!
//! - [`chi2`]: the Pearson χ² goodness-of-fit harness for every sampling routine;
//! - [`moments`]: furnace and moment helpers (luminances, mean and standard error);
//! - [`scenes`]: a builder for tiny analytic test scenes (spheres, quads, Lambert);
//! - [`render`]: one render helper (settings, camera override, background → image, stats)
//!   and a hash of the pixels for bit-identity tests;
//! - [`loading`]: fixture paths, the `../shared` lookup and load expectations;
//! - [`Pcg32`]: the random number generator new tests use (seeded, reproducible);
//! - [`xorshift()`]: the older xorshift64 stream the geometry tests and benches share.

pub mod chi2;
pub mod loading;
pub mod moments;
pub mod render;
pub mod scenes;
mod xorshift;

pub use crate::sampling::Pcg32;
pub use xorshift::xorshift;
