#!/bin/sh
# Runs the same models in scipy's solve_ivp and in `retarder`, and prints the times side by
# side (bench/scipy/README.md). Creates its own virtual environment under target/ on the first
# run (numpy and scipy from the package index; matplotlib too when `--diagram FILE.png` asks
# for the work-precision diagram); a benchmark, not part of `cargo test`.
set -e
cd "$(dirname "$0")/../.."
cargo build --release --quiet
VENV=target/scipy-venv
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet numpy scipy
fi
case " $* " in
*" --diagram "*)
    "$VENV/bin/python" -c "import matplotlib" 2>/dev/null || "$VENV/bin/pip" install --quiet matplotlib
    ;;
esac
exec "$VENV/bin/python" bench/scipy/compare.py target/release/retarder "$@"
