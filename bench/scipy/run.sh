#!/bin/sh
# Runs the same models in scipy's solve_ivp and in `retarder`, and prints the times side by
# side (bench/scipy/README.md). Creates its own virtual environment under target/ on the first
# run (numpy and scipy from the package index); a benchmark, not part of `cargo test`.
set -e
cd "$(dirname "$0")/../.."
cargo build --release --quiet
VENV=target/scipy-venv
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet numpy scipy
fi
exec "$VENV/bin/python" bench/scipy/compare.py target/release/retarder "$@"
