//! The Python package's tests (pytest, `python/tests`), run by `cargo test`: `python/test.sh`
//! builds the package with maturin into `target/pyenv` and compares its results with this
//! command line's (bit for bit).

use std::path::Path;
use std::process::Command;

#[test]
fn the_python_package_passes_its_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new("sh")
        .arg("python/test.sh")
        .current_dir(&root)
        .env("RETARDER_BIN", env!("CARGO_BIN_EXE_retarder"))
        .output()
        .expect("sh runs python/test.sh");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "python/test.sh failed:\n{text}");
    // pytest's last line: "N passed in …s"; nothing skipped silently.
    assert!(text.contains(" passed"), "{text}");
    assert!(!text.contains("skipped"), "a Python test was skipped:\n{text}");
}
