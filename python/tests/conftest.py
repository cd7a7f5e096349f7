"""Shared fixtures: the repository's examples and the command-line binary to compare with."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def _binary():
    env = os.environ.get("RETARDER_BIN")
    if env:
        return env
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "retarder"
        if p.exists():
            return str(p)
    return shutil.which("retarder")


@pytest.fixture(scope="session")
def cli():
    """Runs the command line: cli("simulate", path, "--out", dir) → CompletedProcess."""
    exe = _binary()
    if exe is None:
        pytest.fail("no retarder binary: set RETARDER_BIN or run `cargo build --release`")

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=ROOT)
        if check and p.returncode != 0:
            raise AssertionError(f"retarder {' '.join(map(str, args))} failed ({p.returncode}):\n{p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def examples():
    return EXAMPLES
