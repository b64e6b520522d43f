//! The built-in systems of each stage. They are thin: each reads resources and
//! components, calls one plain-Rust domain function (in `sky/`, `media/`, `lights/`,
//! `camera/`, `accel/`, `material/`, `film/`, `integrator/`), and stores the result as a
//! resource. Systems that can fail return the stage's error type
//! ([`LoadError`](super::LoadError), [`BuildError`](super::BuildError),
//! [`OutputError`](crate::io::OutputError)).
//!
//! | file         | stage           | systems                                                   |
//! |--------------|-----------------|-----------------------------------------------------------|
//! | `load.rs`    | Load            | `load_scene` ([`spawn_scene`])                            |
//! | `build.rs`   | Build           | geometry, materials, camera, sky, lights, media, film     |
//! | `render.rs`  | Render          | `trace_pass`                                              |
//! | `develop.rs` | Develop, Output | resolve, exposure, tone map; write the files              |

mod build;
mod develop;
mod load;
mod render;

pub use super::pool::WorkerPool;
pub use crate::lights::DEFAULT_SUN_LUX;
pub(super) use build::{
    build_geometry, build_lights, build_materials, build_media, build_sky, choose_camera,
    finish_build,
};
pub(super) use develop::{meter_exposure, resolve_film, tone_map_image, write_outputs};
pub(super) use load::load_scene;
pub use load::spawn_scene;
pub(super) use render::trace_pass;
