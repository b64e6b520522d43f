//! Render choices a scene file's `[render]` section (and the CLI) can name: how shared
//! meshes are stored ([`Instancing`], built by `accel`) and how next-event estimation
//! picks a light ([`LightSampler`], run by `lights`). Plain data, so that the loaders can
//! validate them without depending on the modules that act on them.

use crate::names::name_table;
use std::fmt;

/// Whether shared meshes become instances of one stored copy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Instancing {
    /// Every mesh placed at least twice is stored once and instanced.
    #[default]
    On,
    /// Every placement is flattened into world space (one BVH over all copies).
    Off,
}

impl std::str::FromStr for Instancing {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "on" => Ok(Self::On),
            "off" => Ok(Self::Off),
            _ => Err(format!("instancing must be on or off (got '{s}')")),
        }
    }
}

/// Which light-selection strategy next-event estimation uses (`--light-sampler`, scene
/// file `[render] light_sampler`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LightSampler {
    /// Light BVH for bounded lights, irradiance-weighted infinite lights (default).
    #[default]
    Bvh,
    /// In proportion to power, independent of the shading point.
    Power,
    /// Uniformly.
    Uniform,
}

// The name the CLI and scene files use; `ALL` is in the order of the CLI help.
name_table!(LightSampler { Bvh => "bvh", Power => "power", Uniform => "uniform" });

impl fmt::Display for LightSampler {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
