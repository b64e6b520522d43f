//! Shared helpers for integration tests. Each test binary uses a subset, hence the
//! `dead_code` allowance.
#![allow(dead_code)]

pub mod chi2;
pub mod scenes;
#[macro_use]
pub mod loading;
