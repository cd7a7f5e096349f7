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


def test_wss_is_the_command_lines_table(cli, tmp_path, examples):
    # GSRS's published example: 80 000 lb (36 287 kg) on 6 % for 5 miles is safe up to 55.55 mph
    # (T(L) + T_e = 500 °F there; by hand in crates/retarder-core/src/wss.rs), posted 55 mph.
    t = retarder.wss(grade_percent=6, length_km=8.04672, masses_kg=[20000, 36287.39], method="gsrs")
    assert isinstance(t, pd.DataFrame)
    assert list(t["mass_kg"]) == [20000, 36287.39]
    heavy = t.iloc[1]
    assert heavy["max_safe_speed_km_h"] / 1.609344 == pytest.approx(55.554, abs=0.01)
    assert heavy["posted_speed_mph"] == 55 and heavy["posted_speed_km_h"] == 80
    assert heavy["brake_temperature_c"] + heavy["emergency_stop_k"] == pytest.approx(heavy["limit_temperature_c"], abs=1e-3)
    cli("wss", "--grade-percent", "6", "--length-km", "8.04672", "--masses-kg", "20000,36287.39", "--method", "gsrs", "--out", tmp_path / "w")
    pd.testing.assert_frame_equal(t, pd.read_csv(tmp_path / "w" / "wss.csv"))
    # The vehicle's own brakes: the retarder never lowers the safe speed.
    v = retarder.wss(examples / "truck-vr3250-oil-heat.toml", grade_percent=7, length_km=10, masses_kg=[30000, 40000])
    assert (v["max_safe_speed_km_h"] >= v["max_safe_speed_without_retarder_km_h"] - 1e-9).all()
    # A mass out of vehicle.mass_kg's range is refused with the key.
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.wss(grade_percent=6, length_km=8, masses_kg=[-5])
    assert "vehicle.mass_kg" in str(e.value)
