#!/usr/bin/env python3
"""The sweep engine measured (bench/sweep/README.md): its parallel speed-up and its per-run
overhead against `simulate`, as whole processes. Run from the repository root after
`cargo build --release`. REPEATS=N sets the timed repetitions (3)."""
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
BIN = os.path.join(ROOT, "target", "release", "retarder")
SCENARIO = os.path.join(ROOT, "examples", "truck-40t-full.toml")
RUNS = 32
MASSES = [30000 + 10000 * k / (RUNS - 1) for k in range(RUNS)]
SHORT = ["--set", "simulation.duration_s=200"]


def timed(args):
    t0 = time.perf_counter()
    subprocess.run(args, check=True)
    return time.perf_counter() - t0


def main():
    if not os.path.exists(BIN):
        sys.exit("build first: cargo build --release")
    repeats = int(os.environ.get("REPEATS", "3"))
    with tempfile.TemporaryDirectory() as tmp:
        vary = ["--vary", f"vehicle.mass_kg=30000:40000:{RUNS}", "--set", "simulation.output_interval_s=200", *SHORT]
        sweep = lambda threads: timed([BIN, "sweep", SCENARIO, *vary, "--threads", str(threads), "--out", os.path.join(tmp, f"s{threads}"), "-q"])
        # The fastest of the repetitions on both sides: this VM's timings are noisy.
        t1 = min(sweep(1) for _ in range(repeats))
        t2 = min(sweep(2) for _ in range(repeats))
        # The same runs as separate `simulate` processes, without output rows or figures:
        # their in-process run time (summary.json's wall_time_s) and their whole-process time.
        inner, whole = [], []
        for m in MASSES:
            out = os.path.join(tmp, "one")
            best_inner, best_whole = float("inf"), float("inf")
            for _ in range(repeats):
                args = [BIN, "simulate", SCENARIO, "--set", f"vehicle.mass_kg={m}", "--out", out, "-q", "--no-plot", *SHORT]
                best_whole = min(best_whole, timed(args + ["--set", "simulation.output_interval_s=200"]))
                best_inner = min(best_inner, json.load(open(os.path.join(out, "summary.json")))["wall_time_s"])
            inner.append(best_inner)
            whole.append(best_whole)
        print(f"{RUNS} full-level runs of truck-40t-full (200 s each): sweep 1 thread {t1:.2f} s, 2 threads {t2:.2f} s: speed-up {t1 / t2:.2f}x")
        print(f"per run: sweep (1 thread) {t1 / RUNS * 1e3:.1f} ms; simulate in-process {sum(inner) / RUNS * 1e3:.1f} ms, "
              f"as a process {sum(whole) / RUNS * 1e3:.1f} ms: sweep overhead {100 * (t1 / sum(inner) - 1):+.1f} % of the runs")


if __name__ == "__main__":
    main()
