#!/bin/sh
# Builds the Python package into a virtual environment under target/ and runs its tests
# (pytest python/tests). `cargo test --workspace` runs this (crates/retarder-cli/tests/python.rs)
# with RETARDER_BIN set to the command line it compares with. First run: the environment is
# created from python/requirements-test.txt (PyPI); later runs reuse it.
set -eu
cd "$(dirname "$0")/.."
VENV=target/pyenv
mkdir -p target
# One builder at a time (the FMU tests use the same environment).
exec 9>target/pyenv.lock
flock 9
if ! cmp -s python/requirements-test.txt "$VENV/.requirements" 2>/dev/null; then
    rm -rf "$VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check -r python/requirements-test.txt
    cp python/requirements-test.txt "$VENV/.requirements"
fi
# The extension in release mode, in its own target folder (the outer cargo holds target/'s lock).
VIRTUAL_ENV="$PWD/$VENV" PATH="$PWD/$VENV/bin:$PATH" CARGO_TARGET_DIR=target/python \
    "$VENV/bin/maturin" develop --release --quiet -m python/Cargo.toml >/dev/null
flock -u 9
if [ "${1:-}" = "--setup-only" ]; then
    exit 0
fi
exec "$VENV/bin/python" -m pytest -q -p no:cacheprovider python/tests "$@"
