//! The worker pool of the Render stage (and of other data-parallel systems). A leaf.

use bevy_ecs::prelude::*;

/// The rayon pool the Render stage uses (its size is `--threads`).
#[derive(Resource, Debug, Clone)]
pub struct WorkerPool(pub std::sync::Arc<rayon::ThreadPool>);
