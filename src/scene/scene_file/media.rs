//! `[[medium]]` and `[medium.bounds]`: participating media. The section deserialises
//! straight into the shared [`MediumParams`] (defaults and checks shared with glTF extras
//! and `--fog`, see [`crate::scene::medium`]).

use crate::scene::error::SceneErrorKind as K;
use crate::scene::medium::{MediumParams, TOML_KEYS};
use crate::scene::params::ParamError;
use crate::scene::types::*;
use std::path::Path;

/// `[[medium]]`: a participating medium, the shared [`MediumParams`] (whose fields document
/// each key's range and default).
pub type MediumSection = MediumParams;

impl MediumParams {
    /// The `[[medium]]` section, validated, with defaults applied. `index` names it
    /// (`medium[i]`) and prefixes error keys; a grid `file` is joined to `dir` (the scene
    /// file's folder).
    pub fn to_medium_desc(&self, index: usize, dir: &Path) -> Result<MediumDesc, K> {
        let key = format!("medium[{index}]");
        let named =
            |e: ParamError| K::InvalidValue { key: format!("{key}.{}", e.key), message: e.message };
        let bounds = match &self.bounds {
            Some(b) => b.to_bounds_desc().map_err(named)?,
            None => BoundsDesc::Infinite,
        };
        let file = self
            .file
            .as_ref()
            .map(|f| if f.as_os_str().is_empty() { f.clone() } else { dir.join(f) });
        let parts = MediumParams { file, ..self.clone() }
            .build(&TOML_KEYS, !matches!(bounds, BoundsDesc::Infinite))
            .map_err(named)?;
        Ok(parts.into_desc(self.name.clone().unwrap_or(key), bounds))
    }
}
