//! Thin re-exports of `brume::testing` (the `testing` feature, on for the crate's tests),
//! so test files keep `mod common; use common::chi2::*;`. New tests may use
//! `brume::testing` directly.
#![allow(unused_imports)]

pub use brume::testing::{chi2, moments, render};
#[macro_use]
pub mod loading;

/// The scene builder with the moment helpers beside it, as the test files import them.
pub mod scenes {
    pub use brume::testing::moments::*;
    pub use brume::testing::scenes::*;
}
