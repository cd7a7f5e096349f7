"""The tools from Python: the command line's files, read back; the linear model as arrays."""

import json

import numpy as np
import pandas as pd
import pytest

import retarder


def test_linearize_gives_the_matrices_of_the_command_line(cli, examples, tmp_path):
    at = {"speed_km_h": 50, "grade_percent": -1.2}
    lm = retarder.linearize(examples / "paper-bus-descent.toml", at=at)
    cli("linearize", examples / "paper-bus-descent.toml", "--at", "speed_km_h=50", "--at", "grade_percent=-1.2", "--out", tmp_path / "lin")
    model = json.loads((tmp_path / "lin" / "linear_model.json").read_text())["model"]
    assert np.array_equal(lm.A, np.array(model["a"]))
    assert np.array_equal(lm.B, np.array(model["b"]))
    assert lm.states == [s["name"] for s in model["states"]]
    n = len(lm.states)
    assert lm.A.shape == (n, n) and lm.B.shape == (n, len(lm.inputs)) and lm.E.shape == (n, len(lm.disturbances))
    assert lm.C.shape == (len(lm.outputs), n) and lm.D.shape == (len(lm.outputs), len(lm.inputs))
    # A one-state model: its eigenvalue is A itself, stable (a heavier brake slows a faster bus).
    assert lm.A.shape == (1, 1) and lm.A[0, 0] < 0
    assert lm.eigenvalues[0]["re"] == pytest.approx(lm.A[0, 0], rel=1e-12)
    # The DC gain of filling on the outputs, −C·A⁻¹·B + D, is the file's.
    dc = -lm.C @ np.linalg.solve(lm.A, lm.B) + lm.D
    assert np.allclose(dc, np.array(lm.data["dc_gains"]["inputs"]), rtol=1e-12)
    assert lm.units[lm.states[0]] == "rad/s"


def test_linearize_the_valve_at_a_time(examples):
    lm = retarder.linearize(examples / "valve-step.toml", at={"time_s": 5})
    assert lm.A.shape[0] == len(lm.states) >= 3
    # Settled at 5 s, the spool stuck: no mode grows. The stuck spool's states and the air
    # mass counters do not move (eigenvalues zero to rounding); the chamber's mode decays.
    fastest = max(abs(e["re"]) for e in lm.eigenvalues)
    assert fastest > 0
    assert all(e["re"] <= 1e-3 * fastest for e in lm.eigenvalues), lm.eigenvalues
    assert min(e["re"] for e in lm.eigenvalues) == -fastest


def test_static_and_capability_tables_equal_the_files(cli, tmp_path, examples):
    st = retarder.static(out=tmp_path / "py-static")
    cli("static", "--out", tmp_path / "cli-static")
    for name, table in st.tables.items():
        pd.testing.assert_frame_equal(table, pd.read_csv(tmp_path / "cli-static" / f"{name}.csv"))
    assert st.summary == json.loads((tmp_path / "cli-static" / "summary.json").read_text())
    assert st.dir == tmp_path / "py-static"
    cap = retarder.capability(max_speed_km_h=60)
    assert cap.dir is None  # read from a temporary folder, removed
    speeds = cap.tables["capability"]["speed_km_h"]
    assert speeds.iloc[0] == 2.5 and speeds.iloc[-1] == 60
    # Sustained holds no steeper a descent than the short-term brake (the coolant limits it),
    # and on the coach above ~50 km/h a less steep one (its 500 kW retarder against the
    # coolant's 294 kW); the paper's bus at i_fd = 1 is below both limits everywhere.
    for c in (cap.tables["capability"], retarder.capability(str(examples / "coach-full-pass.toml")).tables["capability"]):
        assert (c["sustained_descent_percent"] <= c["one_minute_descent_percent"] + 1e-12).all()
        assert (c["one_minute_descent_percent"] <= c["short_term_descent_percent"] + 1e-12).all()
        assert (c["short_term_descent_percent"] > 0).all()
    assert (c["sustained_descent_percent"] < c["short_term_descent_percent"] - 0.5).any()


def test_a_study_gives_its_findings(cli, tmp_path):
    assert "paper-fig-2.6" in retarder.studies()
    s = retarder.study("paper-fig-2.6")
    cli("study", "paper-fig-2.6", "--out", tmp_path / "study")
    # The findings are the command line study's, to the digit, and they hold the paper's claims
    # of Fig 2.6 (a fuller brake holds a lower speed; the empty bus is slower than the laden).
    assert s.summary == json.loads((tmp_path / "study" / "summary.json").read_text())["findings"]
    assert s.summary["speed_falls_as_filling_rises"] is True
    assert s.summary["empty_bus_slower_than_laden_at_every_filling"] is True
    assert len(s.summary["runs"]) == 3  # the large brake laden and empty, the small one laden
    assert s.tables
