"""retarder: a heavy vehicle braking with a hydrodynamic retarder on downhill routes.

The Python face of the ``retarder`` command line, on the same Rust library: a scenario is a
path to a ``.toml``/``.json`` file, TOML text, or a dict (the schema of the files), with
overrides given as ``overrides={"vehicle.mass_kg": 16000}`` or as keyword arguments with
``__`` for the dots (``vehicle__mass_kg=16000``). Runs release the GIL (threads run in
parallel) and a Ctrl-C stops them cleanly with ``KeyboardInterrupt``. Bad input raises
:class:`ScenarioError` with the key path and position of each problem.

>>> import retarder
>>> r = retarder.simulate("examples/paper-bus-descent.toml")
>>> r.summary["speed"]["final_km_h"]              # doctest: +SKIP
>>> r.timeseries["speed_km_h"]                     # a pandas column, or a numpy array
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._errors import ErrorDetail, ScenarioError, SimulationError

__all__ = [
    "simulate",
    "check",
    "study",
    "studies",
    "static",
    "linearize",
    "capability",
    "wss",
    "valve_curve",
    "sweep",
    "Result",
    "Checked",
    "Parameter",
    "Toml",
    "ToolResult",
    "LinearModel",
    "ScenarioError",
    "SimulationError",
    "ErrorDetail",
]

__version__: str = _native.__version__

class Toml(str):
    """TOML text, unmistakably: ``retarder.simulate(retarder.Toml('vehicle.mass_kg = 18000'))``.

    A plain str is a file's path if it names an existing file, TOML text if it holds a newline,
    and otherwise a path (a missing file is then reported as such)."""


#: What a scenario may be: a path, TOML text, or a dict in the schema of the files.
ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any], None]

_zip = zip  # `sweep` has a parameter named zip

try:  # pandas is optional: without it, tables are dicts of numpy arrays.
    import pandas as _pd
except ImportError:  # pragma: no cover - exercised where pandas is absent
    _pd = None


# --- scenarios and overrides ---------------------------------------------------------------


def _source(scenario: ScenarioLike) -> Tuple[str, str]:
    """(kind, value) of a scenario for the native layer.

    A :class:`Toml` is TOML text; a str that names an existing file is that file (sweeps name
    their files ``m=18000.toml``); another str with a newline is TOML text; any other str, and
    any path object, is a file; a mapping is a scenario dict; None is the paper's defaults.
    """
    if scenario is None:
        return ("defaults", "")
    if isinstance(scenario, Mapping):
        return ("json", json.dumps(scenario, allow_nan=True))
    if isinstance(scenario, os.PathLike):
        return ("path", os.fspath(scenario))
    if isinstance(scenario, Toml):
        return ("toml", str(scenario))
    if isinstance(scenario, str):
        if os.path.isfile(scenario) or "\n" not in scenario:
            return ("path", scenario)
        return ("toml", scenario)
    raise TypeError(f"scenario: expected a path, TOML text or a dict, got {type(scenario).__name__}")


def _toml_value(v: Any) -> str:
    """A Python value as the TOML value text of an override."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if x != x:
            return "nan"
        if x in (float("inf"), float("-inf")):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as a scenario value")


def _sets(overrides: Optional[Mapping[str, Any]], kwargs: Mapping[str, Any]) -> List[str]:
    """``key=value`` override texts: the mapping's keys as written, keyword names with ``__``
    for ``.``."""
    out = [f"{k}={_toml_value(v)}" for k, v in (overrides or {}).items()]
    out += [f"{k.replace('__', '.')}={_toml_value(v)}" for k, v in kwargs.items()]
    return out


# --- tables --------------------------------------------------------------------------------


def _frame(columns: Sequence[str], arrays: Sequence[Any]) -> Any:
    """A pandas DataFrame over the arrays (not copied where pandas allows), else a dict."""
    data = dict(zip(columns, arrays))
    if _pd is not None:
        return _pd.DataFrame(data, copy=False)
    return data


def _read_csv(path: Path) -> Any:
    """A result CSV: numeric columns as float arrays (empty cells NaN), others as strings."""
    if _pd is not None:
        return _pd.read_csv(path)
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    out: Dict[str, Any] = {}
    for j, name in enumerate(header):
        col = [r[j] if j < len(r) else "" for r in body]
        try:
            out[name] = np.array([float(x) if x != "" else np.nan for x in col])
        except ValueError:
            out[name] = np.array(col, dtype=object)
    return out


def _tables(folder: Path) -> Dict[str, Any]:
    """Every CSV table of a result folder, by file stem."""
    return {p.stem: _read_csv(p) for p in sorted(folder.glob("*.csv"))}


def _json(folder: Path, name: str) -> Any:
    p = folder / name
    return json.loads(p.read_text(encoding="utf-8")) if p.exists() else None


# --- results -------------------------------------------------------------------------------


@dataclass
class Result:
    """A run: what ``retarder simulate`` writes, in memory."""

    #: The scenario's name.
    name: str
    #: The model level (``vehicle``, ``valve``, ``brake``, ``full``).
    level: str
    #: The output rows (``timeseries.csv``): a pandas DataFrame, or a dict of numpy arrays
    #: without pandas; units in the column names.
    timeseries: Any
    #: The figures of merit (``summary.json``).
    summary: Dict[str, Any]
    #: Every parameter of the run, resolved (``scenario.json``): itself a scenario.
    scenario: Dict[str, Any]
    #: Non-fatal remarks of the loader.
    warnings: List[str]
    #: The summary as ``retarder simulate`` prints it.
    report: str

    @property
    def columns(self) -> List[str]:
        """The output columns."""
        return list(self.timeseries.keys())

    def __repr__(self) -> str:
        first = self.report.splitlines()[0] if self.report else self.name
        return f"<retarder.Result {first}>"


@dataclass(frozen=True)
class Parameter:
    """One resolved parameter: key, value (as text), unit, and whether the scenario set it."""

    key: str
    value: str
    unit: str
    explicit: bool


@dataclass
class Checked:
    """A checked scenario (``retarder check``)."""

    #: Every parameter, resolved: itself a scenario.
    scenario: Dict[str, Any]
    #: Non-fatal remarks of the loader.
    warnings: List[str]
    #: The keys the scenario (or an override) set; the rest are the paper's defaults.
    explicit_keys: List[str]
    #: Every parameter the scenario uses, with its unit.
    parameters: List[Parameter] = field(default_factory=list)


@dataclass
class ToolResult:
    """What a tool (static, capability, valve curve, a study, a sweep) wrote."""

    #: The printed report (for a study: its findings as JSON text).
    report: str
    #: ``summary.json`` of the folder (a study's findings), if any.
    summary: Any
    #: Every CSV table of the folder, by file stem.
    tables: Dict[str, Any]
    #: The folder, if ``out`` was given (else the results were read from a temporary one).
    dir: Optional[Path]


@dataclass
class LinearModel:
    """A linear model ``dx = A·dx + B·du + E·dd``, ``dy = C·dx + D·du`` at an operating point,
    with the names and units of its states, inputs, disturbances and outputs."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray
    #: State names (rows of A).
    states: List[str]
    #: Input names (columns of B and D).
    inputs: List[str]
    #: Disturbance names (columns of E).
    disturbances: List[str]
    #: Output names (rows of C and D).
    outputs: List[str]
    #: Units by signal name.
    units: Dict[str, str]
    #: The operating point: state, input and disturbance values.
    operating_point: Dict[str, float]
    #: Eigenvalues with time constants and damping.
    eigenvalues: List[Dict[str, Any]]
    #: The whole ``linear_model.json`` (margins, PID tuning, steps where the level has them).
    data: Dict[str, Any]
    #: The printed report.
    report: str
    #: Bode data and other tables of the folder.
    tables: Dict[str, Any]
    #: The folder, if ``out`` was given.
    dir: Optional[Path]


# --- functions ----------------------------------------------------------------------------


def simulate(
    scenario: ScenarioLike,
    *,
    overrides: Optional[Mapping[str, Any]] = None,
    rows: bool = True,
    **kw: Any,
) -> Result:
    """Runs a scenario at its model level, as ``retarder simulate`` does (the same numbers).

    ``rows=False`` keeps no output rows (figures of merit only: faster, less memory).
    Raises :class:`ScenarioError` for bad input, :class:`SimulationError` if the run fails,
    ``KeyboardInterrupt`` on Ctrl-C.
    """
    kind, value = _source(scenario)
    d = _native.simulate(kind, value, _sets(overrides, kw), rows)
    return Result(
        name=d["name"],
        level=d["level"],
        timeseries=_frame(d["columns"], d["arrays"]),
        summary=json.loads(d["summary"]),
        scenario=json.loads(d["scenario"]),
        warnings=list(d["warnings"]),
        report=d["report"],
    )


def check(scenario: ScenarioLike, *, overrides: Optional[Mapping[str, Any]] = None, **kw: Any) -> Checked:
    """Loads and checks a scenario without running it (``retarder check``)."""
    kind, value = _source(scenario)
    sets = _sets(overrides, kw)
    text, warnings, explicit = _native.load(kind, value, sets)
    params = [Parameter(*p) for p in _native.parameters(kind, value, sets)]
    return Checked(json.loads(text), list(warnings), list(explicit), params)


def _tool(
    tool: str, scenario: ScenarioLike, out: Any, options: Mapping[str, Any], overrides: Any, kw: Any, extra: Any = None
) -> Tuple[ToolResult, Any]:
    """Runs a tool into ``out``, or into a temporary folder that is read and removed; ``extra``
    reads more of the folder while it exists."""
    kind, value = _source(scenario)
    sets = _sets(overrides, kw)
    opts = json.dumps(dict(options))
    with tempfile.TemporaryDirectory(prefix="retarder-") as tmp:
        folder = Path(out) if out is not None else Path(tmp) / "result"
        report, written = _native.run_tool(tool, kind, value, sets, str(folder), opts)
        folder = Path(written)
        summary = _json(folder, "summary.json")
        if tool == "study":
            summary = json.loads(report)
        more = extra(folder) if extra is not None else None
        return ToolResult(report, summary, _tables(folder), folder if out is not None else None), more


def studies() -> Dict[str, str]:
    """The paper's studies: name → what it shows (``retarder study --list``)."""
    return dict(_native.studies())


def study(name: str, *, out: Optional[Union[str, "os.PathLike[str]"]] = None) -> ToolResult:
    """Runs one of the paper's studies (``retarder study NAME``); ``summary`` holds its
    findings, ``tables`` its time series."""
    return _tool("study", None, out, {"name": name}, None, {})[0]


def static(
    scenario: ScenarioLike = None,
    *,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    **kw: Any,
) -> ToolResult:
    """The brake's static characteristics (``retarder static``): torque over speed and
    filling, the inverse map, the 1 s response check."""
    return _tool("static", scenario, out, {}, overrides, kw)[0]


def capability(
    scenario: ScenarioLike = None,
    *,
    max_speed_km_h: float = 100.0,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    **kw: Any,
) -> ToolResult:
    """The retarding chart (``retarder capability``): the steepest descent held at each speed,
    short term and sustained, per gear; ``tables["capability"]``."""
    return _tool("capability", scenario, out, {"max_speed_km_h": max_speed_km_h}, overrides, kw)[0]


def wss(
    scenario: ScenarioLike = None,
    *,
    grade_percent: Optional[float] = None,
    length_km: Optional[float] = None,
    masses_kg: Optional[Sequence[float]] = None,
    method: str = "vehicle",
    speed_limit_km_h: float = 130.0,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    **kw: Any,
) -> Any:
    """Weight-specific speeds of a descent (``retarder wss``, docs/wss.md): one row per mass
    with ``max_safe_speed_km_h``, ``posted_speed_km_h``, ``posted_speed_mph``,
    ``brake_temperature_c``, ``limit_temperature_c``, ``retarder_share`` and more, as a
    DataFrame (a dict of arrays without pandas). The descent is ``grade_percent`` over
    ``length_km`` (both, or neither: the scenario's route); ``method`` is ``"vehicle"`` (the
    scenario's vehicle and endurance brakes with the GSRS brake law) or ``"gsrs"`` (GSRS's
    published procedure)."""
    options: Dict[str, Any] = {"method": method, "speed_limit_km_h": speed_limit_km_h}
    if grade_percent is not None:
        options["grade_percent"] = float(grade_percent)
    if length_km is not None:
        options["length_km"] = float(length_km)
    if masses_kg is not None:
        options["masses_kg"] = [float(m) for m in masses_kg]
    result = _tool("wss", scenario, out, options, overrides, kw)[0]
    return result.tables["wss"]


def valve_curve(
    scenario: ScenarioLike = None,
    *,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    **kw: Any,
) -> ToolResult:
    """The valve's static curve and port areas (``retarder valve-curve``)."""
    return _tool("valve_curve", scenario, out, {}, overrides, kw)[0]


def _matrix(rows: Sequence[Sequence[float]], n: int, m: int) -> np.ndarray:
    return np.array(rows, dtype=float).reshape(n, m)


def linearize(
    scenario: ScenarioLike = None,
    *,
    at: Optional[Mapping[str, float]] = None,
    tau_c: float = 3.0,
    tolerance: float = 0.05,
    paper_set: bool = False,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    **kw: Any,
) -> Union[LinearModel, ToolResult]:
    """A linear model at an operating point (``retarder linearize``).

    Vehicle level: ``at`` takes two of ``speed_km_h``, ``filling``, ``grade_percent`` (the
    third is the steady state); valve and brake levels: ``at={"time_s": t}`` (the state of the
    run at t; default its end). Returns A, B, C, D, E as numpy arrays with the names of the
    states, inputs, disturbances and outputs. ``paper_set=True`` returns the paper's eight
    models as a :class:`ToolResult`.
    """
    options = {"at": dict(at or {}), "tau_c": tau_c, "tolerance": tolerance, "paper_set": paper_set}
    t, data = _tool("linearize", scenario, out, options, overrides, kw, lambda f: _json(f, "linear_model.json"))
    if paper_set:
        return t
    model = data["model"]
    names = {k: [s["name"] for s in model[k]] for k in ("states", "inputs", "disturbances", "outputs")}
    units = {s["name"]: s["unit"] for k in ("states", "inputs", "disturbances", "outputs") for s in model[k]}
    n, p, q, r = (len(names[k]) for k in ("states", "inputs", "disturbances", "outputs"))
    return LinearModel(
        A=_matrix(model["a"], n, n),
        B=_matrix(model["b"], n, p),
        C=_matrix(model["c"], r, n),
        D=_matrix(model["d"], r, p),
        E=_matrix(model["e"], n, q),
        states=names["states"],
        inputs=names["inputs"],
        disturbances=names["disturbances"],
        outputs=names["outputs"],
        units=units,
        operating_point={k: v for k, v in model["operating_point"]},
        eigenvalues=data.get("eigenvalues", []),
        data=data,
        report=t.report,
        tables=t.tables,
        dir=t.dir,
    )


def _vary_text(key: str, values: Any) -> str:
    """A ``--vary`` text: ``key=start:stop:count`` as given, or the values listed."""
    if isinstance(values, str):
        return f"{key}={values}"
    return f"{key}=" + ",".join(_toml_value(v) for v in values)


def _flatten(prefix: str, v: Any, out: Dict[str, Any]) -> None:
    """The scalar leaves of a summary under dotted keys, in order (lists left out), as the
    columns of ``sweep.csv``."""
    if isinstance(v, dict):
        for k, x in v.items():
            _flatten(f"{prefix}.{k}" if prefix else k, x, out)
    elif not isinstance(v, list):
        out[prefix] = v


def _run_point(kind: str, value: str, base: List[str], sets: List[str]) -> Tuple[Optional[str], Optional[str]]:
    """One run of a sweep (what a Dask worker calls)."""
    return _native.summaries(kind, value, base, [sets], 1)[0]


def sweep(
    scenario: ScenarioLike,
    vary: Mapping[str, Any],
    *,
    zip: bool = False,
    threads: Optional[int] = None,
    client: Any = None,
    overrides: Optional[Mapping[str, Any]] = None,
    **kw: Any,
) -> Any:
    """Runs the scenario over a grid of parameter values (``retarder sweep``): one row per run
    with ``run``, the varied keys, the summary flattened with dots, ``status`` and ``error``.

    ``vary`` maps a key to its values (a list) or to ``"start:stop:count"``; the product of
    the keys is run, or with ``zip=True`` their k-th values together. Runs go to ``threads``
    local threads (default: all cores), or with a Dask ``client`` (``distributed.Client``)
    to its workers, which need this package installed and the scenario's files readable
    (a dict scenario carries everything but route files). A run that fails is a row with its
    error; bad keys or values raise :class:`ValueError` before anything runs.
    """
    kind, value = _source(scenario)
    if kind == "path":
        value = os.path.abspath(value)  # the workers may start elsewhere
    base = _sets(overrides, kw)
    _native.load(kind, value, base)  # the scenario itself must load: ScenarioError
    keys, point_sets, point_values = _native.sweep_plan([_vary_text(k, v) for k, v in vary.items()], zip)
    if client is None:
        outcomes = _native.summaries(kind, value, base, point_sets, threads or 0)
    else:
        n = len(point_sets)
        futures = client.map(_run_point, [kind] * n, [value] * n, [base] * n, point_sets, pure=False)
        outcomes = client.gather(futures)
    rows: List[Dict[str, Any]] = []
    for i, ((summary, error), values) in enumerate(_zip(outcomes, point_values)):
        row: Dict[str, Any] = {"run": i}
        for k, v in _zip(keys, values):
            row[k] = _plain(v)
        if summary is not None:
            _flatten("", json.loads(summary), row)
        row["status"] = "ok" if error is None else "error"
        row["error"] = error or ""
        rows.append(row)
    return _rows_table(rows)


def _plain(text: str) -> Any:
    """A varied value's text as a number where it is one, else without TOML quotes."""
    try:
        return float(text)
    except ValueError:
        return json.loads(text) if text.startswith('"') else text


def _rows_table(rows: List[Dict[str, Any]]) -> Any:
    columns: List[str] = []
    for r in rows:
        for k in r:
            if k not in columns:
                columns.append(k)
    # status and error last, as in sweep.csv.
    columns = [c for c in columns if c not in ("status", "error")] + ["status", "error"]
    if _pd is not None:
        return _pd.DataFrame(rows, columns=columns)
    return {c: [r.get(c) for r in rows] for c in columns}
