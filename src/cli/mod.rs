//! Subcommands of the `brume` binary.
//!
//! Layout: one file per subcommand — `render` (its flags, the sky and envmap overrides,
//! Ctrl-C), `info`, `stats`, `sky`, `compare` and `accuracy` — plus the helpers they
//! share: `load` (a scene with the settings it brings, and parsing of flag values) and
//! `settings` (render settings and camera options from defaults ← scene file ← flags, and
//! the renderer they configure).

mod accuracy;
mod compare;
mod info;
mod load;
mod render;
mod render_args;
mod settings;
mod sky;
mod stats;

pub use accuracy::{AccuracyArgs, accuracy};
pub use compare::{CompareArgs, compare};
pub use info::{InfoArgs, info};
pub use render::{RenderArgs, render};
pub use sky::{SkyArgs, sky};
pub use stats::{StatsArgs, stats};
