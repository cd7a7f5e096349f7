"""retarder.sweep: the command line's sweep table, locally and on a Dask cluster."""

import math

import numpy as np
import pandas as pd
import pytest

import retarder

VARY = {"vehicle.mass_kg": [12000, 18000], "control.set_speed_km_h": "40:50:3"}


def _absent(x):
    # A figure the run does not have: an empty cell in sweep.csv, None or NaN in the table.
    return x is None or (isinstance(x, (float, np.floating)) and math.isnan(x))


def _close(a, b):
    if _absent(a) or _absent(b):
        return _absent(a) and _absent(b)
    return a == b


def test_rows_equal_single_runs_and_the_cli_table(cli, examples, tmp_path):
    scenario = examples / "coach-pass-constant-speed.toml"
    table = retarder.sweep(scenario, VARY)
    assert len(table) == 6 and list(table["status"]) == ["ok"] * 6
    # The product runs the last key fastest, as the command line's.
    assert list(table["vehicle.mass_kg"]) == [12000.0] * 3 + [18000.0] * 3
    assert list(table["control.set_speed_km_h"]) == [40.0, 45.0, 50.0] * 2
    # Each row is the run of its point alone.
    one = retarder.simulate(scenario, rows=False, vehicle__mass_kg=18000, control__set_speed_km_h=45.0)
    row = table.iloc[4]
    assert row["speed_hold.set_speed_km_h"] == one.summary["speed_hold"]["set_speed_km_h"] == 45.0
    assert row["energy.retarder_j"] == one.summary["energy"]["retarder_j"]
    # And the command line's sweep.csv holds the same numbers.
    out = tmp_path / "sweep"
    cli("sweep", scenario, "--vary", "vehicle.mass_kg=12000,18000", "--vary", "control.set_speed_km_h=40:50:3", "--out", out, "--quiet")
    csv = pd.read_csv(out / "sweep.csv")
    assert list(csv.columns) == list(table.columns)
    for c in csv.columns:
        if c == "error":
            continue
        for a, b in zip(csv[c], table[c]):
            assert _close(a, b) or (isinstance(a, (float, np.floating)) and float(a) == float(b)), (c, a, b)


def test_a_failing_run_is_a_row(examples):
    t = retarder.sweep(examples / "paper-bus-descent.toml", {"vehicle.mass_kg": [12000, -1]})
    assert list(t["status"]) == ["ok", "error"]
    assert "vehicle.mass_kg" in t["error"][1]


def test_zip_pairs_values(examples):
    t = retarder.sweep(examples / "paper-bus-descent.toml", {"vehicle.mass_kg": [12000, 16000], "initial.speed_km_h": [40, 50]}, zip=True)
    assert list(zip(t["vehicle.mass_kg"], t["initial.speed_km_h"])) == [(12000, 40), (16000, 50)]


def test_a_dask_cluster_of_two_worker_processes_gives_the_same_table(examples):
    distributed = pytest.importorskip("distributed")
    scenario = examples / "coach-pass-constant-speed.toml"
    local = retarder.sweep(scenario, VARY, threads=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = retarder.sweep(scenario, VARY, client=client)
            workers = client.run(lambda: __import__("os").getpid())
    assert len(set(workers.values())) == 2
    pd.testing.assert_frame_equal(local, remote)
