//! Helpers shared by the loader test files: fixture paths, the shared-asset lookup, and
//! expectations on load results.

use crate::scene::*;
use std::path::{Path, PathBuf};

/// A file under `tests/fixtures`.
pub fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(rel)
}

/// The shared folder (with `assets/`): `$BRUME_SHARED_DIR`, else `<crate>/../shared`.
///
/// Tests that call this are `#[ignore]`d (the harness lists them as ignored, not passed,
/// when the assets are absent) and run by `bash .ci/shared_tests.sh`; reaching here without
/// the folder is therefore a failure, with the path that was looked at.
pub fn shared_dir(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("BRUME_SHARED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared"));
    assert!(
        dir.join("assets").is_dir(),
        "{test}: no shared assets at {} (set BRUME_SHARED_DIR)",
        dir.display()
    );
    Some(dir)
}

/// The shared folder for a test (see [`shared_dir`]: a missing folder fails the test,
/// which is `#[ignore]`d and run by `.ci/shared_tests.sh`).
#[macro_export]
macro_rules! shared_or_skip {
    ($name:expr) => {
        match $crate::testing::loading::shared_dir($name) {
            Some(d) => d,
            None => return,
        }
    };
}

/// A glTF asset under the shared folder's `assets/gltf`.
pub fn gltf_asset(shared: &Path, rel: &str) -> PathBuf {
    shared.join("assets/gltf").join(rel)
}

/// Loads with `f`, expects an error whose message contains the file name, returns it.
pub fn expect_err(path: &Path, f: fn(&Path) -> Result<LoadedScene, SceneError>) -> SceneError {
    match f(path) {
        Ok(s) => {
            panic!("{} loaded ({} triangles) but should fail", path.display(), s.triangle_count())
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(&path.display().to_string()), "message names the file: {msg}");
            assert!(!msg.contains('\n'), "one-line message: {msg}");
            e
        }
    }
}

/// Parses and loads a scene file, expects an error naming the file, returns it.
pub fn expect_scene_err(path: &Path) -> SceneError {
    match parse_scene_file(path).and_then(|_| load_scene_file(path)) {
        Ok(_) => panic!("{} parsed but should fail", path.display()),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(&path.display().to_string()), "message names the file: {msg}");
            e
        }
    }
}

/// Loads an asset or panics with the error.
pub fn load_ok(path: &Path) -> LoadedScene {
    match load_asset(path) {
        Ok(s) => s,
        Err(e) => panic!("{} failed to load: {e}", path.display()),
    }
}

/// Loads a scene file or panics with the error.
pub fn load_scene_ok(path: &Path) -> LoadedScene {
    match load_scene_file(path) {
        Ok((_, s)) => s,
        Err(e) => panic!("{} failed to load: {e}", path.display()),
    }
}
