"""The FMU (`retarder fmu`) in FMPy: a valid model description, the command line's results,
independent instances, inputs that drive it, and bad parameters refused with a logged message."""

import numpy as np
import pandas as pd
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

OUTPUTS = {
    "full": ["speed_m_s", "retarder_torque_nm", "filling", "sump_pressure_gauge_pa", "coolant_temperature_c"],
    "brake": ["retarder_torque_nm", "filling", "sump_pressure_gauge_pa"],
    "valve": ["sump_pressure_gauge_pa", "spool_position_m"],
}


@pytest.fixture(scope="module")
def fmus(cli, examples, tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    out = {}
    for level, name in [("full", "coach-full-pass"), ("brake", "brake-step"), ("valve", "valve-step")]:
        f = d / f"{name}.fmu"
        cli("fmu", examples / f"{name}.toml", "--out", f, "--quiet")
        csv = d / name
        cli("simulate", examples / f"{name}.toml", "--out", csv, "--no-plot", "--quiet")
        out[level] = (f, pd.read_csv(csv / "timeseries.csv"))
    return out


@pytest.mark.parametrize("level", ["full", "brake", "valve"])
def test_the_model_description_is_valid(fmus, level):
    f, _ = fmus[level]
    assert validate_fmu(str(f)) == []
    md = read_model_description(str(f))
    assert md.fmiVersion == "2.0" and md.coSimulation.modelIdentifier == "retarder_fmu"
    by_name = {v.name: v for v in md.modelVariables}
    for name in OUTPUTS[level]:
        v = by_name[name]
        assert (v.causality, v.variability) == ("output", "continuous")
    assert by_name["vehicle.mass_kg"].causality == "parameter"
    assert by_name["vehicle.mass_kg"].unit == "kg" and by_name["vehicle.mass_kg"].variability == "fixed"
    if level == "full":
        assert by_name["speed_m_s"].unit == "m/s" and by_name["coolant_temperature_c"].unit == "degC"
        assert {"stage_in", "demand_in", "grade_in_percent"} <= set(by_name)
        assert by_name["stage_in"].type == "Integer" and by_name["stage_in"].causality == "input"
    else:
        assert by_name["current_in_a"].causality == "input" and by_name["current_in_a"].unit == "A"
    # Every output is listed in ModelStructure.
    assert {u.variable.name for u in md.outputs} == {v.name for v in md.modelVariables if v.causality == "output"}


def _compare(result, csv, names, rtol=1e-6):
    """Each output at every common time, within rtol of the column's own scale."""
    t_fmu = result["time"]
    rows = csv.set_index(csv["time_s"].round(9))
    times = [t for t in np.round(t_fmu, 9) if t in rows.index]
    assert len(times) > 100
    idx = {t: i for i, t in enumerate(np.round(t_fmu, 9))}
    for n in names:
        scale = max(np.nanmax(np.abs(csv[n].to_numpy())), 1e-12)
        a = np.array([result[n][idx[t]] for t in times])
        b = rows.loc[times, n].to_numpy()
        err = np.max(np.abs(a - b)) / scale
        assert err <= rtol, (n, err)


@pytest.mark.parametrize("level", ["full", "brake", "valve"])
def test_results_equal_the_command_line_at_the_hosts_step(fmus, level):
    f, csv = fmus[level]
    step = csv["time_s"][1] - csv["time_s"][0]  # the scenario's output interval
    stop = float(csv["time_s"].iloc[-2])  # before the route's end
    r = simulate_fmu(str(f), step_size=step, output_interval=step, stop_time=stop, output=OUTPUTS[level])
    _compare(r, csv, OUTPUTS[level])


@pytest.mark.parametrize("step", [1e-3, 1e-2])
def test_the_valve_at_1_and_10_ms_steps(fmus, step):
    f, csv = fmus["valve"]
    r = simulate_fmu(str(f), step_size=step, output_interval=step, stop_time=9.99, output=OUTPUTS["valve"])
    _compare(r, csv, OUTPUTS["valve"])


def _slave(f, tmp_path, name):
    where = tmp_path / name
    if not where.exists():
        extract(str(f), str(where))
    md = read_model_description(str(f))
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(where), modelIdentifier="retarder_fmu", instanceName=name)
    s.instantiate(loggingOn=True, callbacks=None)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return s, vr


def test_two_instances_do_not_share_state(fmus, tmp_path):
    f, csv = fmus["full"]
    a, vr = _slave(f, tmp_path, "a")
    b, _ = _slave(f, tmp_path, "b")
    for s in (a, b):
        s.setupExperiment(startTime=0.0, stopTime=1500.0)
        s.enterInitializationMode()
    b.setReal([vr["vehicle.mass_kg"]], [22000.0])  # a heavier coach in b only
    for s in (a, b):
        s.exitInitializationMode()
    t, h = 0.0, 0.5
    while t < 100.0 - 1e-9:
        a.doStep(t, h)
        b.doStep(t, h)
        t += h
    va = a.getReal([vr["speed_m_s"]])[0]
    vb = b.getReal([vr["speed_m_s"]])[0]
    # a is the scenario's run: the command line's speed at 100 s.
    ref = csv.loc[np.isclose(csv["time_s"], 100.0), "speed_m_s"].iloc[0]
    assert va == pytest.approx(ref, rel=1e-9)
    assert vb != pytest.approx(va, rel=1e-6)
    for s in (a, b):
        s.terminate()
        s.freeInstance()


def test_a_host_driving_the_current_reproduces_the_scenarios_step(fmus, tmp_path):
    # valve-step: 0 → 0.5 A at 0.5 s. Here the host gives the same step through current_in_a.
    f, csv = fmus["valve"]
    s, vr = _slave(f, tmp_path, "drive")
    s.setupExperiment(startTime=0.0, stopTime=10.0)
    s.enterInitializationMode()
    s.setBoolean([vr["use_current_in"]], [True])
    s.setReal([vr["current_in_a"]], [0.0])
    s.exitInitializationMode()
    t, h, out = 0.0, 0.01, []
    for k in range(1000):
        s.setReal([vr["current_in_a"]], [0.5 if t >= 0.5 - 1e-12 else 0.0])
        s.doStep(t, h)
        t = (k + 1) * h
        out.append((t, s.getReal([vr["sump_pressure_gauge_pa"]])[0]))
    s.terminate()
    s.freeInstance()
    res = {"time": np.array([o[0] for o in out]), "sump_pressure_gauge_pa": np.array([o[1] for o in out])}
    _compare(res, csv, ["sump_pressure_gauge_pa"])


def _logged_slave(f, tmp_path, name):
    """An instance whose logger records messages (FMPy's fmi2CallbackFunctions by hand)."""
    from ctypes import byref

    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )
    from fmpy.logging import addLoggerProxy

    where = tmp_path / name
    extract(str(f), str(where))
    md = read_model_description(str(f))
    messages = []

    def logger(env, instance, status, category, message):
        messages.append((status, message.decode()))

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))  # formats the printf-style message before the Python logger
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(where), modelIdentifier="retarder_fmu", instanceName=name)
    s.instantiate(loggingOn=True, callbacks=cb)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return s, vr, messages, cb


def test_bad_parameters_return_an_error_with_a_logged_message(fmus, tmp_path):
    f, _ = fmus["full"]
    s, vr, messages, _cb = _logged_slave(f, tmp_path, "bad")
    s.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException) as e:
        s.setReal([vr["vehicle.mass_kg"]], [-5.0])
    assert e.value.status == 3  # fmi2Error
    assert any(st == 3 and "vehicle.mass_kg" in m and "expected a number in" in m for st, m in messages), messages
    # The refused value was not kept: the parameter still reads its start value, and the FMU
    # goes on to initialise and step.
    assert s.getReal([vr["vehicle.mass_kg"]])[0] > 0
    # A switch that the scenario cannot honour: refused at initialisation, with the reason.
    s.setBoolean([vr["use_stage_in"]], [True])
    with pytest.raises(FMICallException):
        s.enterInitializationMode()
    assert any("use_stage_in needs control.mode" in m for _, m in messages), messages
    s.setBoolean([vr["use_stage_in"]], [False])
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 1.0)
    # Setting an output, or a fixed parameter while stepping, is an error too.
    with pytest.raises(FMICallException):
        s.setReal([vr["speed_m_s"]], [3.0])
    with pytest.raises(FMICallException):
        s.setReal([vr["vehicle.mass_kg"]], [15000.0])
    assert any("fixed parameter" in m for _, m in messages)
    s.terminate()
    s.freeInstance()


def test_a_wrong_guid_is_refused(fmus, tmp_path):
    f, _ = fmus["valve"]
    where = tmp_path / "guid"
    extract(str(f), str(where))
    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=str(where), modelIdentifier="retarder_fmu", instanceName="g")
    with pytest.raises(Exception):
        s.instantiate()


GRADE_TEST = """
name = "{name}"
[model]
level = "full"
[vehicle]
mass_kg = 18000
final_drive_ratio = 4.1
[vehicle.gearbox]
gear = 4
[route]
grade_percent = -6
length_m = 20000
[control]
mode = "stage"
stage = {stage}
[driver]
service_brakes = false
[initial]
speed_km_h = 60
[simulation]
duration_s = 60
output_interval_s = 0.1
"""


def _drive_full(fmu, tmp_path, name, switches, inputs):
    s, vr = _slave(fmu, tmp_path, name)
    s.setupExperiment(startTime=0.0, stopTime=60.0)
    s.enterInitializationMode()
    for k in switches:
        s.setBoolean([vr[k]], [True])
    for k, v in inputs.items():
        (s.setInteger if k == "stage_in" else s.setReal)([vr[k]], [v])
    s.exitInitializationMode()
    names = OUTPUTS["full"]
    out = {"time": [], **{n: [] for n in names}}
    t, h = 0.0, 0.1
    for k in range(599):
        s.doStep(t, h)
        t = round((k + 1) * h, 10)
        out["time"].append(t)
        for n, v in zip(names, s.getReal([vr[n] for n in names])):
            out[n].append(v)
    s.terminate()
    s.freeInstance()
    return {k: np.array(v) for k, v in out.items()}


def test_host_grade_and_demand_reproduce_the_scenarios_route_and_stage(cli, tmp_path):
    # The scenario: stage 3 of 5 (demand 0.6) down −6 %. The FMU of the same coach on a flat
    # road at stage 0, given the grade and the demand by the host, must run the same.
    (tmp_path / "own.toml").write_text(GRADE_TEST.format(name="own", stage=3))
    (tmp_path / "flat.toml").write_text(GRADE_TEST.format(name="flat", stage=0).replace("grade_percent = -6", "grade_percent = 0"))
    cli("simulate", tmp_path / "own.toml", "--out", tmp_path / "own", "--no-plot", "--quiet")
    csv = pd.read_csv(tmp_path / "own" / "timeseries.csv")
    cli("fmu", tmp_path / "flat.toml", "--out", tmp_path / "flat.fmu", "--quiet")
    for switches, inputs in [
        (["use_grade_in", "use_demand_in"], {"grade_in_percent": -6.0, "demand_in": 0.6}),
        (["use_grade_in", "use_stage_in"], {"grade_in_percent": -6.0, "stage_in": 3}),
    ]:
        r = _drive_full(tmp_path / "flat.fmu", tmp_path, "_".join(switches), switches, inputs)
        assert r["retarder_torque_nm"].max() > 500  # the brake works here
        _compare(r, csv, OUTPUTS["full"])
