#!/usr/bin/env python3
"""Streaming output, measured as whole processes (bench/streaming/README.md).

- Writing: the median wall time of `simulate rows.toml` (360 000 rows) minus the same run
  with 2 rows, per row; for `timeseries.csv` (the default), `timeseries.arrow` and both.
- Memory: the peak resident set of `simulate long.toml` for 1 h and for 100 h (CSV; and the
  Arrow file).

Run from the repository root after `cargo build --release`.
"""
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.path.join(HERE, "..", "..", "target", "release", "retarder")


def run(scenario, out, extra):
    args = [BIN, "simulate", os.path.join(HERE, scenario), "--out", out, "--quiet"] + extra
    t0 = time.perf_counter()
    subprocess.run(args, check=True)
    return time.perf_counter() - t0


def peak_rss_kib(scenario, out, extra):
    """The peak resident set of one run in a fresh child (ru_maxrss of that child alone)."""
    code = (
        "import resource,subprocess,sys;subprocess.run(sys.argv[1:],check=True);"
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
    )
    args = [BIN, "simulate", os.path.join(HERE, scenario), "--out", out, "--quiet"] + extra
    r = subprocess.run([sys.executable, "-c", code] + args, check=True, capture_output=True, text=True)
    return int(r.stdout.split()[-1])


def main():
    if not os.path.exists(BIN):
        sys.exit("build first: cargo build --release")
    repeats = int(os.environ.get("REPEATS", "11"))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "res")
        for fmt in ("csv", "arrow", "csv,arrow"):
            flags = ["--no-plot", "--format", fmt]
            many = statistics.median(run("rows.toml", out, flags) for _ in range(repeats))
            two = statistics.median(
                run("rows.toml", out, flags + ["--set", "simulation.output_interval_s=1800"]) for _ in range(repeats)
            )
            print(f"writing {fmt}: 360 000 rows {many * 1e3:.0f} ms, 2 rows {two * 1e3:.1f} ms: "
                  f"{(many - two) / 360000 * 1e6:.2f} us a row")
        for what, flags in (("without figures", ["--no-plot"]), ("with figures", []), ("arrow, without figures", ["--no-plot", "--format", "arrow"])):
            one = peak_rss_kib("long.toml", out, flags)
            hundred = peak_rss_kib("long.toml", out, flags + ["--set", "simulation.duration_s=360000"])
            print(f"peak memory {what}: 1 h {one / 1024:.1f} MiB, 100 h {hundred / 1024:.1f} MiB "
                  f"({100 * (hundred - one) / one:+.1f} %)")


if __name__ == "__main__":
    main()
