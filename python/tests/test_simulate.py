"""retarder.simulate gives the command line's numbers, bit for bit, for every bundled example."""

import json
import math

import numpy as np
import pandas as pd
import pytest

import retarder

EXAMPLES = [
    "paper-bus-descent.toml",
    "coach-pass-constant-speed.toml",
    "coach-gpx-stage.toml",
    "coach-full-pass.toml",
    "truck-40t-full.toml",
    "valve-step.toml",
    "valve-apply.toml",
    "valve-release.toml",
    "valve-staircase.toml",
    "brake-step.toml",
]

# Bookkeeping of the run itself, not results: differ between any two runs.
TIMING = {"wall_time_s", "real_time_factor"}


def _same_json(a, b, path=""):
    """Equal JSON trees, floats compared exactly (NaN equal to NaN), timing keys skipped."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) - TIMING == set(b) - TIMING, path
        for k in a:
            if k not in TIMING:
                _same_json(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _same_json(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        assert math.isnan(b), path
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


@pytest.mark.parametrize("name", EXAMPLES)
def test_results_equal_the_command_lines(name, cli, examples, tmp_path):
    out = tmp_path / "cli"
    cli("simulate", examples / name, "--out", out, "--no-plot", "--quiet")
    r = retarder.simulate(examples / name)
    csv = pd.read_csv(out / "timeseries.csv")
    # The same columns in the same order; every value the same double (the CSV holds the
    # shortest text that reads back to it; an empty field is the absent set speed, NaN).
    assert list(csv.columns) == r.columns
    assert len(csv) == len(r.timeseries) > 1
    for c in csv.columns:
        a, b = csv[c].to_numpy(dtype=float), r.timeseries[c].to_numpy()
        assert np.array_equal(a, b, equal_nan=True), c
    _same_json(json.loads((out / "summary.json").read_text()), r.summary)
    _same_json(json.loads((out / "scenario.json").read_text()), r.scenario)


def test_rows_false_keeps_no_rows_and_the_same_figures(examples):
    full = retarder.simulate(examples / "paper-bus-descent.toml")
    bare = retarder.simulate(examples / "paper-bus-descent.toml", rows=False)
    assert len(bare.timeseries) == 0
    _same_json(full.summary, bare.summary)


def test_overrides_as_mapping_and_keywords_agree(examples):
    a = retarder.simulate(examples / "paper-bus-descent.toml", overrides={"vehicle.mass_kg": 14000})
    b = retarder.simulate(examples / "paper-bus-descent.toml", vehicle__mass_kg=14000)
    assert a.scenario["vehicle"]["mass_kg"] == 14000
    _same_json(a.summary, b.summary)
    # A heavier bus on the same descent: more gravity work for the same drop (W = m·g·Δh).
    base = retarder.simulate(examples / "paper-bus-descent.toml")
    m0 = base.scenario["vehicle"]["mass_kg"]
    w0, w1 = base.summary["energy"]["gravity_j"], a.summary["energy"]["gravity_j"]
    assert w1 / w0 == pytest.approx(14000 / m0, rel=1e-9)


def test_dict_scenario_round_trips(examples):
    first = retarder.simulate(examples / "coach-full-pass.toml")
    again = retarder.simulate(first.scenario)  # the resolved parameters are a scenario
    assert again.scenario == first.scenario
    for c in first.columns:
        assert np.array_equal(first.timeseries[c].to_numpy(), again.timeseries[c].to_numpy(), equal_nan=True), c
    _same_json(first.summary, again.summary)
    assert retarder.check(first.scenario).scenario == first.scenario


def test_toml_text_is_a_scenario():
    text = 'name = "flat"\n[route]\ngrade_percent = -4\nlength_m = 2000\n'
    r = retarder.simulate(text)
    assert r.name == "flat"
    assert r.timeseries["grade_percent"].iloc[0] == -4


def test_energy_closes_on_a_descent(examples):
    # Conservation: the gravity work is m·g·Δh of the route (computed here from the scenario),
    # and it goes into kinetic energy and the brakes and resistances to the tolerance.
    r = retarder.simulate(examples / "paper-bus-descent.toml")
    e, m = r.summary["energy"], r.scenario["vehicle"]["mass_kg"]
    g = 9.80665  # standard gravity [m/s²], the program's constant
    drop = r.timeseries["elevation_m"].iloc[0] - r.timeseries["elevation_m"].iloc[-1]
    assert e["gravity_j"] == pytest.approx(m * g * drop, rel=1e-6)
    out = e["kinetic_change_j"] + e["retarder_j"] + e["service_j"] + e["air_j"] + e["rolling_j"] + e["drag_j"] + e["final_drive_j"]
    assert out == pytest.approx(e["gravity_j"], rel=1e-8)


def test_check_lists_every_parameter_with_its_unit(examples):
    c = retarder.check(examples / "paper-bus-descent.toml")
    keys = {p.key: p for p in c.parameters}
    assert keys["vehicle.mass_kg"].unit == "kg"
    assert "name" in c.explicit_keys
    # A parameter is explicit exactly when the file (or an override) sets it.
    assert {k for k, p in keys.items() if p.explicit} == set(c.explicit_keys) & set(keys)
    heavy = retarder.check(examples / "paper-bus-descent.toml", vehicle__mass_kg=30000)
    assert {p.key: p for p in heavy.parameters}["vehicle.mass_kg"].explicit
    assert not keys["vehicle.wheel_radius_m"].explicit and "vehicle.wheel_radius_m" not in c.explicit_keys


@pytest.mark.parametrize("name", ["coach-full-pass.toml", "brake-step.toml"])
def test_arrow_file_reads_back_in_pandas_and_pyarrow(name, cli, examples, tmp_path):
    """`simulate --format csv,arrow`: pandas.read_feather and pyarrow read timeseries.arrow;
    it holds the CSV's columns and values bit for bit, each column's unit in its field's
    metadata and the scenario in the file's."""
    import pyarrow.feather

    out = tmp_path / "res"
    cli("simulate", examples / name, "--out", out, "--no-plot", "--quiet", "--format", "csv,arrow")
    csv = pd.read_csv(out / "timeseries.csv")
    arrow = pd.read_feather(out / "timeseries.arrow")
    assert list(arrow.columns) == list(csv.columns)
    assert len(arrow) == len(csv) > 1
    for c in csv.columns:
        assert np.array_equal(arrow[c].to_numpy(), csv[c].to_numpy(dtype=float), equal_nan=True), c
    table = pyarrow.feather.read_table(out / "timeseries.arrow")
    assert table.schema.metadata[b"scenario"] == name.removesuffix(".toml").encode()
    assert table.schema.field("time_s").metadata[b"unit"] == b"s"
    assert all(str(t) == "double" for t in table.schema.types)
