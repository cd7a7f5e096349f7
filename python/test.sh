#!/bin/sh
# Runs the Python package's tests (pytest python/tests) against an extension module built by
# cargo. `cargo test --workspace` runs this (crates/retarder-cli/tests/python.rs) with
# RETARDER_PY_EXTENSION set to the extension its own build made (lib_native.so, the test
# profile's, sharing every compiled dependency with the tests) and RETARDER_BIN to the
# command line it compares with. Run by hand, it builds the extension with
# `cargo build -p retarder-python` first. First run: the environment target/pyenv is created
# from python/requirements-test.txt (PyPI); later runs reuse it.
set -eu
cd "$(dirname "$0")/.."
VENV=target/pyenv
mkdir -p target
# One builder of the environment at a time (the FMU tests use it too).
exec 9>target/pyenv.lock
flock 9
if ! cmp -s python/requirements-test.txt "$VENV/.requirements" 2>/dev/null; then
    rm -rf "$VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check -r python/requirements-test.txt
    cp python/requirements-test.txt "$VENV/.requirements"
fi
flock -u 9
if [ "${1:-}" = "--setup-only" ]; then
    exit 0
fi
EXT="${RETARDER_PY_EXTENSION:-}"
if [ -z "$EXT" ]; then
    cargo build -q -p retarder-python
    EXT=target/debug/lib_native.so
fi
# The package as it would be installed: its Python sources and the extension beside them,
# in a folder of this run's own (concurrent runs do not share it).
PKG=$(mktemp -d "$PWD/target/pytest-package.XXXXXX")
trap 'rm -rf "$PKG"' EXIT
mkdir "$PKG/retarder"
cp python/retarder/*.py python/retarder/*.pyi python/retarder/py.typed "$PKG/retarder/"
cp "$EXT" "$PKG/retarder/_native.so"
PYTHONPATH="$PKG" "$VENV/bin/python" -m pytest -q -p no:cacheprovider python/tests "$@"
