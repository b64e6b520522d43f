//! What the tests of the `brume` binary share: running it, paths in the repository, a
//! fresh scratch directory, and its output as text. Included by those tests alone
//! (`#[path = "common/cli.rs"] mod cli;`), not through `common/mod.rs`: it needs the binary,
//! which a build without the `accuracy` feature does not have.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `brume` binary Cargo built for these tests with `args`; panics only if it
/// cannot be started.
pub fn brume(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brume")).args(args).output().expect("run brume")
}

/// The repository-relative path `rel` as an absolute path string.
pub fn repo(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel).to_string_lossy().into_owned()
}

/// An empty directory under the system's temp dir for one test, named after the test
/// binary, this process and `name` (so concurrent test binaries and tests do not clash).
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "brume-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// The process's standard error as text (lossy UTF-8).
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The process's standard output as text (lossy UTF-8).
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}
