//! The one error type of the loaders: [`SceneError`] = the file that failed + what went wrong.
//!
//! Every loader (glTF, OBJ, TOML scene files) returns `Result<_, SceneError>`; the CLI alone
//! prints and exits. The message is one line, `"{path}: {kind}"`, so the user always sees
//! which file is at fault. Errors inside an asset referenced by a scene file are wrapped in
//! [`SceneErrorKind::Asset`], so the message names both the scene file and the asset.
//!
//! Policy (what is an error and what is a warning in `SceneInfo::warnings`):
//! - anything that would silently render *wrong geometry* or *wrong colours from a file the
//!   user named* is an error: malformed files, missing buffers, missing texture files,
//!   non-finite positions or UVs, out-of-range indices, required compression extensions;
//! - things we can recover from without lying are warnings: an image we cannot decode
//!   (webp, ktx2, corrupt data; the texture slot is dropped), POINTS/LINES primitives
//!   (skipped), non-finite/zero normals (regenerated), non-finite tangents (dropped),
//!   a missing MTL file (default grey material), unsupported non-geometry extensions.
//! - An empty scene (no geometry) is *not* an error: a scene file may consist of lights only.

use std::fmt;
use std::path::{Path, PathBuf};

/// A loader failure: which file, and what went wrong in it.
#[derive(Debug)]
pub struct SceneError {
    /// The file being loaded when the error happened (for [`SceneErrorKind::Asset`] the
    /// scene file; the asset's own path is inside the wrapped error).
    pub path: PathBuf,
    /// What went wrong.
    pub kind: SceneErrorKind,
}

impl SceneError {
    /// Builds an error for `path`.
    pub fn new(path: impl AsRef<Path>, kind: SceneErrorKind) -> Self {
        Self { path: path.as_ref().to_path_buf(), kind }
    }

    /// The innermost error: follows [`SceneErrorKind::Asset`] wrappers down to the asset
    /// error (returns `self` when not wrapped). Handy for tests and for matching on kinds.
    pub fn innermost(&self) -> &SceneError {
        let mut e = self;
        while let SceneErrorKind::Asset { source } = &e.kind {
            e = source;
        }
        e
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.kind)
    }
}

impl std::error::Error for SceneError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            SceneErrorKind::Io(e) => Some(e),
            SceneErrorKind::Asset { source } => Some(source.as_ref()),
            _ => None,
        }
    }
}

/// What went wrong while loading a file. Messages are single-line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneErrorKind {
    /// The file could not be read (missing, permissions, ...).
    #[error("cannot read file: {0}")]
    Io(#[from] std::io::Error),
    /// Malformed or truncated glTF JSON / GLB container, or a document that fails glTF
    /// validation (bad accessor, bad buffer view, ...).
    #[error("invalid glTF: {0}")]
    Gltf(String),
    /// A glTF buffer file (or data URI) could not be read.
    #[error("buffer {index} (uri \"{uri}\") is missing or unreadable")]
    MissingBuffer {
        /// glTF buffer index.
        index: usize,
        /// The buffer's URI as written in the file (data URIs truncated).
        uri: String,
    },
    /// A texture image file referenced by a material does not exist or cannot be read.
    /// (An image that exists but cannot be *decoded* is only a warning; its slot is dropped.)
    #[error(
        "texture file \"{uri}\" is missing or unreadable (looked for {}: {reason})",
        path.display()
    )]
    MissingTexture {
        /// The image URI / path as written in the file.
        uri: String,
        /// Where it was looked for: `uri` resolved against the referencing file's folder
        /// (absolute where the folder could be made absolute).
        path: PathBuf,
        /// The operating system's reason (e.g. "No such file or directory").
        reason: String,
    },
    /// A texture the user explicitly asked for (scene-file `texture = "x.png"`) could not
    /// be decoded.
    #[error("texture \"{uri}\" cannot be decoded: {message}")]
    TextureDecode {
        /// The path as written.
        uri: String,
        /// Decoder message.
        message: String,
    },
    /// A vertex position is NaN or infinite.
    #[error("mesh \"{mesh}\": vertex {index} has a non-finite position")]
    NonFiniteVertex {
        /// Mesh name.
        mesh: String,
        /// Vertex index within the mesh (primitive).
        index: usize,
    },
    /// A non-position vertex attribute that cannot be repaired (UVs) is NaN or infinite.
    /// (Non-finite normals are regenerated and non-finite tangents dropped, with warnings.)
    #[error("mesh \"{mesh}\": vertex {index} has a non-finite {attribute}")]
    NonFiniteAttribute {
        /// Mesh name.
        mesh: String,
        /// Attribute name ("TEXCOORD_0", ...).
        attribute: String,
        /// Vertex index.
        index: usize,
    },
    /// A triangle index refers to a vertex that does not exist.
    #[error("mesh \"{mesh}\": index {index} is out of range (vertex count {len})")]
    IndexOutOfRange {
        /// Mesh name.
        mesh: String,
        /// The offending index value (for OBJ: the 1-based index as written, resolved).
        index: i64,
        /// Number of vertices available.
        len: usize,
    },
    /// The file needs a glTF extension without which geometry would be wrong
    /// (KHR_draco_mesh_compression, EXT_meshopt_compression, KHR_mesh_quantization).
    #[error("required glTF extension {extension} is not supported")]
    Unsupported {
        /// Extension name.
        extension: String,
    },
    /// Malformed Wavefront OBJ/MTL content.
    #[error("invalid OBJ: {0}")]
    Obj(String),
    /// The file extension is not one we load (.gltf, .glb, .obj, .toml).
    #[error("unknown file format \"{0}\" (expected .gltf, .glb or .obj)")]
    UnknownFormat(String),
    /// TOML syntax error in a scene file (message includes line and column).
    #[error("scene file syntax error: {0}")]
    SceneFile(String),
    /// A key the scene-file schema does not know (typo?), the only one in the file.
    #[error("unknown key `{key}` at line {line}, column {column}{}", did_you_mean(suggestion))]
    UnknownKey {
        /// The unknown key as written.
        key: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The closest key the section knows, when one is close (a likely typo).
        suggestion: Option<String>,
    },
    /// Several keys the scene-file schema does not know, every one of them, in file order.
    #[error("{} unknown keys: {}", keys.len(), list_unknown(keys))]
    UnknownKeys {
        /// The unknown keys.
        keys: Vec<UnknownKeyInfo>,
    },
    /// A scene-file (or glTF camera/light/medium-extras) value that is out of range or of the
    /// wrong type.
    #[error("invalid value for `{key}`: {message}")]
    InvalidValue {
        /// Dotted key path (e.g. `render.width`, `light[0].direction`).
        key: String,
        /// What is wrong, with line/column for scene files where known.
        message: String,
    },
    /// A scene-file section that is reserved but not implemented yet (`[sky]`, `[sun]`).
    #[error("section [{section}] is not supported yet")]
    NotYetSupported {
        /// Section name.
        section: String,
    },
    /// An error inside an asset referenced by a scene file.
    #[error("in asset {source}")]
    Asset {
        /// The asset's error (its `path` is the asset file).
        source: Box<SceneError>,
    },
}

/// One unknown scene-file key: what was written, where, and the closest known key.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownKeyInfo {
    /// The unknown key as written.
    pub key: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// The closest key the section knows, when one is close (a likely typo).
    pub suggestion: Option<String>,
}

impl fmt::Display for UnknownKeyInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` at line {}, column {}{}",
            self.key,
            self.line,
            self.column,
            did_you_mean(&self.suggestion)
        )
    }
}

/// " (did you mean `x`?)", or "" without a suggestion.
fn did_you_mean(s: &Option<String>) -> String {
    s.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default()
}

/// The keys of [`SceneErrorKind::UnknownKeys`], `; `-separated on one line.
fn list_unknown(keys: &[UnknownKeyInfo]) -> String {
    keys.iter().map(|k| k.to_string()).collect::<Vec<_>>().join("; ")
}

/// A [`SceneErrorKind::MissingTexture`] for `uri`, looked for at `path` (made absolute
/// where possible, so the message shows where the file was expected).
pub(crate) fn missing_texture(uri: &str, path: &Path, e: &std::io::Error) -> SceneErrorKind {
    let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    SceneErrorKind::MissingTexture { uri: uri.to_string(), path, reason: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_is_one_line_with_path() {
        let e = SceneError::new("a/b.gltf", SceneErrorKind::Gltf("oops".into()));
        let s = e.to_string();
        assert_eq!(s, "a/b.gltf: invalid glTF: oops", "display format: {s}");
    }

    #[test]
    fn asset_wrapper_names_both_files() {
        let inner = SceneError::new("m/x.glb", SceneErrorKind::UnknownFormat("fbx".into()));
        let e = SceneError::new("s.toml", SceneErrorKind::Asset { source: Box::new(inner) });
        let s = e.to_string();
        assert!(s.contains("s.toml") && s.contains("m/x.glb"), "both paths in: {s}");
        assert!(!s.contains('\n'), "single line: {s}");
        assert!(
            matches!(e.innermost().kind, SceneErrorKind::UnknownFormat(_)),
            "innermost unwraps: {:?}",
            e.innermost()
        );
    }
}
