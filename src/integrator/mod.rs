//! Light transport: the spectral path tracer and the progressive passes that drive it.

mod pass;
mod path;

pub use pass::render_pass;
pub use path::{PathSettings, PathStats, RR_START_DEPTH, SceneView, li, li_from};
