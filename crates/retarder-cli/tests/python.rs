//! The Python package's tests (pytest, `python/tests`), run by `cargo test`: `python/test.sh`
//! runs them in `target/pyenv` on the extension module this test build made (the package
//! `retarder-python` is a dev-dependency, so cargo builds its `lib_native.so` with the same
//! profile and dependencies as the tests) and compares its results with this command line's
//! (bit for bit).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The extension module cargo built for this test run: beside this test binary (in deps/) or
/// one folder up, the newer of the two.
fn extension() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let deps = exe.parent().expect("a folder");
    let name = format!("{}_native{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    [deps.join(&name), deps.join("..").join(&name)]
        .into_iter()
        .filter_map(|p| Some((std::fs::metadata(&p).ok()?.modified().ok()?, p)))
        .max_by_key(|(t, _)| *t)
        .map(|(_, p)| p)
        .unwrap_or_else(|| panic!("{name} is not beside {}: cargo builds it with the tests", deps.display()))
}

#[test]
fn the_python_package_passes_its_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new("sh")
        .arg("python/test.sh")
        .current_dir(&root)
        .env("RETARDER_BIN", env!("CARGO_BIN_EXE_retarder"))
        .env("RETARDER_PY_EXTENSION", extension())
        .output()
        .expect("sh runs python/test.sh");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "python/test.sh failed:\n{text}");
    // pytest's last line: "N passed in …s"; nothing skipped silently.
    assert!(text.contains(" passed"), "{text}");
    assert!(!text.contains("skipped"), "a Python test was skipped:\n{text}");
}
