//! Helpers shared by the binary's tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `retarder` binary.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_retarder"))
}

/// The bundled examples.
pub fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// Runs the binary with `args` in `dir`.
pub fn run(args: &[&str], dir: &Path) -> Output {
    bin().args(args).current_dir(dir).output().expect("run retarder")
}

/// Its standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `args` in `dir` and checks that they are refused as bad input: exit code 2, `says` in
/// the error, and the folder `out` (below `dir`) not written.
pub fn assert_refused(args: &[&str], dir: &Path, says: &str, out: &str) {
    let o = run(args, dir);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    assert!(!dir.join(out).exists(), "{args:?} wrote {out}");
}
