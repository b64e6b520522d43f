//! How a failing system stops the pipeline. Built-in systems that can fail return a
//! `bevy_ecs` [`Result`](bevy_ecs::error::Result) with one error type per stage:
//! [`LoadError`] (Load), [`BuildError`] (Build) and
//! [`OutputError`](crate::io::OutputError) (Output). User systems may return any error.
//!
//! The [`Renderer`](super::Renderer) installs [`record_first_error`] as the world's
//! [`FallbackErrorHandler`](bevy_ecs::error::FallbackErrorHandler): it keeps the first error
//! of a stage, and the Renderer returns it as [`Error::System`](crate::Error::System) once
//! the stage has run (the rest of the stage still runs, as before). Its message is the
//! error's own, so `brume` prints what the failing system said and exits non-zero.
//!
//! The handler is a plain `fn` (bevy_ecs takes no closure), so the error waits in a
//! thread-local slot: the stages run on the [`SingleThreadedExecutor`](bevy_ecs::schedule::SingleThreadedExecutor),
//! on the thread that called [`Renderer::run`](super::Renderer::run), which reads the slot
//! right after the stage.

use std::cell::RefCell;

use bevy_ecs::error::{BevyError, ErrorContext};

use crate::sky::EnvMapError;

/// Why the Load stage failed.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The scene file or asset could not be loaded, or its `[render]` section is invalid.
    #[error(transparent)]
    Scene(#[from] crate::Error),
}

/// Why the Build stage failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A participating medium could not be built (the message names it).
    #[error("{0}")]
    Media(String),
    /// The environment map of the sky could not be loaded.
    #[error(transparent)]
    EnvMap(#[from] EnvMapError),
}

thread_local! {
    /// The first error of the stage running on this thread.
    static FIRST_ERROR: RefCell<Option<BevyError>> = const { RefCell::new(None) };
}

/// The world's error handler while a [`Renderer`](super::Renderer) runs it: keep the first
/// error (later ones, often consequences of the first, are dropped).
pub fn record_first_error(error: BevyError, _context: ErrorContext) {
    FIRST_ERROR.with(|slot| {
        slot.borrow_mut().get_or_insert(error);
    });
}

/// Take the error recorded on this thread since the last call, if any.
pub(super) fn take_first_error() -> Option<BevyError> {
    FIRST_ERROR.with(|slot| slot.borrow_mut().take())
}
