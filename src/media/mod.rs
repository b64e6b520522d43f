//! Participating media (the seed paper's radiative transfer, eqs. 1–15): coefficient
//! spectra, density fields (homogeneous, exponential height, voxel grids), phase
//! functions, bounds, and the trackers the path tracer uses. Plain Rust, no ECS.

mod build;
pub mod coefficients;
mod fit;
pub mod grid;
pub mod height;
pub mod majorant;
mod medium;
mod phase;
mod segment;
mod tracking;
#[cfg(feature = "vdb")]
pub mod vdb;

pub use build::{build_media, build_medium};
pub use coefficients::{CoefficientSpectrum, CoefficientTable, KOSCHMIEDER};
pub use fit::{SceneMediaRequest, build_scene_media, fit_box, prepare_scene_media};
pub use grid::{
    DensityGrid, GridError, GridErrorKind, grid_optical_depth_reference, unit_cube_overlap,
};
pub use height::HeightFog;
pub use majorant::{DdaIterator, MajorantGrid, MajorantSegment};
pub use medium::{
    Density, HEIGHT_TAIL_OPTICAL_DEPTH, Interval, Intervals, MAX_INTERVALS, Medium, MediumBounds,
    SampledCoefficients,
};
pub use phase::*;
pub use segment::RaySegment;
pub use tracking::{
    MAX_MEDIA, MAX_TRACKING_STEPS, MediaSet, MediumPoint, PathMedia, TrackEnd, Transmittance,
};
#[cfg(feature = "vdb")]
pub use vdb::VdbPlacement;
