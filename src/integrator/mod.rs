//! Light transport: the spectral path tracer (surfaces and media) and the progressive
//! passes that drive it.

mod catcher;
mod direct;
mod pass;
mod path;
mod tracer;
mod volume;

pub use catcher::CATCHER_LIGHT_SAMPLES;
pub use pass::render_pass;
pub use path::{
    CameraSample, LAMP_GUIDE_SHARE, PathSettings, PathStats, RR_START_DEPTH, SUN_GUIDE_MIN_G,
    SUN_GUIDE_SHARE, SceneView, li, li_with_alpha,
};
