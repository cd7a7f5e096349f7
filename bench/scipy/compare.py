"""The same models in scipy's solve_ivp and in `retarder`, timed side by side.

The models are written out here again from docs/physics.md (§1 the vehicle, §4 the valve,
§4–§5 the brake: the valve into the sump, and the oil circuit),
independently of the Rust code; their parameters are read from the `scenario.json` that
`retarder simulate` writes, so both solve the same problem. Times are in-process and warm,
the fastest of several runs on both sides: scipy's `solve_ivp` call (REPEATS in one process),
and the run time `retarder` reports in `summary.json` with `--repeat` (`wall_time_s`, the
simulation and its summary, without process start-up or writing, the fastest of the runs in
one process); the fastest cold single run in a fresh process is shown as well. Usage:
`bench/scipy/run.sh` (creates the virtual environment), or `python compare.py path/to/retarder`.
"""

import json
import math
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

G = 9.80665
REPEATS = 5


IN_PROCESS_RUNS = 50


def run_retarder(exe, toml_text, sets=(), repeat=IN_PROCESS_RUNS):
    """Runs one scenario `repeat` times in one process; returns (fastest in-process time [s],
    summary, scenario)."""
    with tempfile.TemporaryDirectory() as d:
        src = Path(d) / "case.toml"
        src.write_text(toml_text)
        out = Path(d) / "out"
        args = [exe, "simulate", str(src), "--out", str(out), "--no-plot", "--quiet", "--repeat", str(repeat)]
        for s in sets:
            args += ["--set", s]
        subprocess.run(args, check=True)
        summary = json.loads((out / "summary.json").read_text())
        scenario = json.loads((out / "scenario.json").read_text())
    return summary["wall_time_s"], summary, scenario


def run_retarder_cold(exe, toml_text, sets=()):
    """The fastest of REPEATS cold single runs, each in a fresh process [s]."""
    return min(run_retarder(exe, toml_text, sets, repeat=1)[0] for _ in range(REPEATS))


def best_time(f):
    best, result = math.inf, None
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result = f()
        best = min(best, time.perf_counter() - t0)
    return best, result


# ── the vehicle (physics.md §1, eq V1), filling as input ─────────────────────────────────────


def vehicle_rhs(sc):
    veh, ret, amb = sc["vehicle"], sc["retarder"], sc["ambient"]
    m, r, i_fd, eta = veh["mass_kg"], veh["wheel_radius_m"], veh["final_drive_ratio"], veh["final_drive_efficiency"]
    big_m = m + veh["wheel_inertia_kg_m2"] / r**2
    g = sc["route"]["grade_percent"] / 100.0
    sin_t, cos_t = g / math.sqrt(1 + g * g), 1 / math.sqrt(1 + g * g)
    air = 0.5 * amb["air_density_kg_m3"] * veh["drag_coefficient"] * veh["frontal_area_m2"]
    c0, c2 = veh["rolling_resistance"]["c0"], veh["rolling_resistance"]["c2_s2_m2"]
    assert veh["rolling_resistance_load"] == "all_wheels"
    v_reg = veh["regularisation_speed_m_s"]
    gb = veh["gearbox"]
    assert gb["mode"] == "fixed"
    ratio = gb["ratios"][gb["gear"] - 1]
    w_reg = i_fd * v_reg / r
    scale = ret["oil_density_kg_m3"] * ret["rotor_diameter_m"] ** 5
    l0, l1 = ret["lambda0"], ret["lambda1"]
    t_max = ret["max_torque_nm"]
    p_max_w = math.inf if ret["max_power_w"] == "inf" else ret["max_power_w"]
    u = sc["control"]["filling"]

    def rhs(_t, y):
        v = y[1]
        w = i_fd * v / r
        t_lim = min(t_max, p_max_w / w) if w > 0 else t_max
        p_lim = min(max((t_lim / (scale * w * w) - l0) / l1, 0.0), 1.0) if w > 0 else 1.0
        t_ret = (l0 + l1 * min(u, p_lim)) * scale * w * w
        t_drag = (math.tanh(w / w_reg) * gb["drag_c0_nm"] + w * gb["drag_c1_nm_s_rad"]) * ratio
        f_roll = (c0 + c2 * v * v) * math.tanh(v / v_reg) * m * G * cos_t
        a = (-m * G * sin_t - air * v * abs(v) - (t_drag + t_ret) * i_fd / (eta * r) - f_roll) / big_m
        return [v * cos_t, a]

    return rhs


VEHICLE = """name = "scipy-vehicle"
[route]
grade_percent = -3
[control]
mode = "filling"
filling = 0.5
[simulation]
duration_s = 3600
output_interval_s = {dt}
rtol = {tol}
atol = {tol}
"""


def vehicle_cases(exe):
    rows = []
    for dt, label in [(1.0, "1 s output"), (3600.0, "no output rows")]:
        ours, summary, sc = run_retarder(exe, VEHICLE.format(dt=dt, tol=1e-6))
        cold = run_retarder_cold(exe, VEHICLE.format(dt=dt, tol=1e-6))
        rhs = vehicle_rhs(sc)
        y0 = [0.0, sc["initial"]["speed_m_s"]]
        t_eval = np.arange(0.0, 3600.0 + 1e-9, dt) if dt < 3600 else None
        x_ref = summary["distance_m"]
        line = [f"vehicle, filling 0.5, −3 %, 1 h, rtol 1e-6, {label}", f"{ours * 1e3:.4f} ms ({cold * 1e3:.3f} ms cold)"]
        for method in ["RK45", "LSODA"]:
            t, sol = best_time(lambda: solve_ivp(rhs, (0, 3600), y0, method=method, rtol=1e-6, atol=1e-6, t_eval=t_eval))
            dx = abs(sol.y[0][-1] - x_ref) / x_ref
            line.append(f"{method} {t * 1e3:.2f} ms ({t / ours:.0f}×, Δx {dx:.0e})")
        rows.append(line)
    return rows


# ── the valve (physics.md §4): a current step into a fixed air volume, no Coulomb friction ───


class Valve:
    """The valve and its chamber (physics.md §4) with the parameters of a scenario.json."""

    def __init__(self, sc):
        v, pn, amb = sc["valve"], sc["pneumatic"], sc["ambient"]
        assert v["port_shape"] == "circular" and v["coulomb_friction_n"] == 0.0 and v["coil_time_constant_s"] == 0.0
        self.ms, self.ks, self.cs = v["spool_mass_kg"], v["spring_rate_n_m"], v["viscous_friction_n_s_m"]
        self.kfc, self.afb = v["coil_force_n_a"], v["feedback_area_m2"]
        self.p_atm = amb["pressure_pa"]
        self.p_s = self.p_atm + v["supply_pressure_gauge_pa"]
        self.x_max = v["max_stroke_m"]
        self.cf, self.n, self.rh, self.pw = v["discharge_coefficient"], v["hole_count"], v["hole_radius_m"], v["spool_land_width_m"] / 2
        self.r, k, self.t_s = pn["gas_constant_j_kg_k"], pn["heat_capacity_ratio"], pn["air_temperature_k"]
        self.k = k
        self.a_in, self.a_out, self.a_v = pn["alpha_in"], pn["alpha_out"], pn["alpha_volume"]
        self.ha, self.t_w, self.rl = pn["wall_heat_conductance_w_k"], pn["wall_temperature_k"], pn["laminar_ratio"]
        self.c1 = math.sqrt(k / self.r * (2 / (k + 1)) ** ((k + 1) / (k - 1)))
        self.c2 = math.sqrt(2 * k / (self.r * (k - 1)))
        self.p_cr = (2 / (k + 1)) ** (k / (k - 1))
        self.psi_l = self.c2 * self.rl ** (1 / k) * math.sqrt(1 - self.rl ** ((k - 1) / k))

    def area(self, x):
        pw, rh = self.pw, self.rh
        if x <= pw - rh:
            return 0.0
        if x >= pw + rh:
            return math.pi * self.n * rh * rh
        d = pw - x
        return self.n * (rh * rh * math.acos(d / rh) - d * math.sqrt(rh * rh - d * d))

    def psi(self, q):
        if q > self.rl:
            return (1 - q) * self.psi_l / (1 - self.rl)
        if q <= self.p_cr:
            return self.c1
        k = self.k
        return self.c2 * q ** (1 / k) * math.sqrt(1 - q ** ((k - 1) / k))

    def flow(self, cfa, p1, t1, p2, t2):
        if p1 >= p2:
            return cfa * p1 * self.psi(p2 / p1) / math.sqrt(t1) if p1 > 0 else 0.0
        return -cfa * p2 * self.psi(p1 / p2) / math.sqrt(t2)

    def rates(self, i, x, xd, p, m, vol, dvol):
        """(dx/dt, dẋ/dt, dP/dt, ṁ_in, ṁ_out) at coil current i, chamber air mass m, volume vol
        and its rate dvol."""
        drive = self.kfc * i - 2 * self.ks * x - self.afb * (p - self.p_atm)
        t_c = p * vol / (self.r * m)
        f_in = self.flow(self.cf * self.area(x), self.p_s, self.t_s, p, t_c)
        f_out = self.flow(self.cf * self.area(-x), p, t_c, self.p_atm, self.t_s)
        t_in = self.t_s if f_in >= 0 else t_c
        t_out = t_c if f_out >= 0 else self.t_s
        dp = (
            self.r / vol * (self.a_in * t_in * f_in - self.a_out * t_out * f_out)
            - self.a_v * p / vol * dvol
            + (self.k - 1) * self.ha * (self.t_w - t_c) / vol
        )
        return xd, (drive - self.cs * xd) / self.ms, dp, f_in, f_out


def valve_rhs(sc, i_after, t_step):
    """The valve into its fixed chamber volume; state (x, ẋ, P, ∫ṁ_in, ∫ṁ_out). Returns the
    right-hand side, the initial state and the spool's stroke."""
    va = Valve(sc)
    vol = sc["valve"]["chamber_volume_m3"]
    m0 = va.p_atm * vol / (va.r * va.t_s)

    def rhs(t, y):
        x, xd, p, m_in, m_out = y
        i = i_after if t >= t_step else 0.0
        return list(va.rates(i, x, xd, p, m0 + m_in - m_out, vol, 0.0))

    return rhs, [0.0, 0.0, va.p_atm, 0.0, 0.0], va.x_max


def brake_rhs(sc, i_after, t_step):
    """The valve into the sump above the oil, and the oil circuit (physics.md §5) at a constant
    rotor speed; state (x, ẋ, P, ∫ṁ_in, ∫ṁ_out, filling p). The oil level follows from the
    conserved volume, l·b·h + p·V_wc = V_oil. The empty circuit's clamp (it returns nothing
    while the net flow would empty it) is a mode: returns the free and the clamped right-hand
    sides and the event where the net flow turns positive (the clamp's release). The run
    starts empty and clamped."""
    va = Valve(sc)
    sump, ret = sc["sump"], sc["retarder"]
    lb = sump["length_m"] * sump["width_m"]
    v_wc, v_oil = ret["circuit_volume_m3"], sump["oil_volume_m3"]
    rho, g = ret["oil_density_kg_m3"], G
    h1, h_ret = sump["rotor_inlet_height_m"], sump["return_height_m"]
    w = sc["brake"]["rotor_speed_rad_s"]
    dyn = ret["dynamic_pressure_coefficient"] * rho * (w * ret["rotor_diameter_m"] / 2) ** 2
    cin = ret["entry_discharge_coefficient"] * ret["entry_area_m2"]
    cout = ret["exit_discharge_coefficient"] * ret["exit_area_m2"]
    dp_lam = ret["oil_laminar_pressure_pa"]

    def q(dp):
        if dp <= 0:
            return 0.0
        if dp < dp_lam:
            return math.sqrt(2 * dp_lam / rho) * dp / dp_lam
        return math.sqrt(2 * dp / rho)

    def volume(fill):
        h = (v_oil - fill * v_wc) / lb
        return sump["dead_volume_m3"] + lb * (sump["top_height_m"] - h), h

    vol0, _ = volume(sc["initial"]["filling"])
    p0 = va.p_atm + sc["initial"]["chamber_pressure_gauge_pa"]
    m0 = p0 * vol0 / (va.r * va.t_s)

    def net_flow(y):
        x, xd, p, m_in, m_out, fill = y
        vol, h = volume(fill)
        p_y = p - va.p_atm
        q_in = cin * q(p_y + rho * g * (h - h1)) if h > 0 else 0.0
        q_out = cout * q(dyn * fill + rho * g * (h1 - h_ret) - p_y)
        return q_in - q_out, vol

    def make(clamped):
        def rhs(t, y):
            x, xd, p, m_in, m_out, fill = y
            i = i_after if t >= t_step else 0.0
            net, vol = net_flow(y)
            if clamped:
                net = 0.0
            return list(va.rates(i, x, xd, p, m0 + m_in - m_out, vol, net)) + [net / v_wc]

        return rhs

    def release(_t, y):
        return net_flow(y)[0]

    release.terminal = True
    release.direction = 1
    assert sc["initial"]["filling"] == 0.0
    return make(False), make(True), release, [0.0, 0.0, p0, 0.0, 0.0, 0.0], va.x_max


def step_toml(level, extra=""):
    """A 10 s current step 0 → 0.3 A at 0.5 s at `level`, no Coulomb friction, two rows; the
    tolerance a {tol} field."""
    return f"""name = "scipy-{level}"
[model]
level = "{level}"
[valve]
coulomb_friction_n = 0
{extra}[simulation]
duration_s = 10
output_interval_s = 10
rtol = {{tol}}
atol = {{tol}}
[control]
mode = "current"
current_a = {{{{ kind = "step", time_s = 0.5, before = 0.0, after = 0.3 }}}}
"""


VALVE = step_toml("valve")
BRAKE = step_toml("brake", "[brake]\nrotor_speed_rad_s = 67.8\n")


def valve_scipy(parts, method, tol):
    """The valve run in two pieces at the current step (as `retarder` stops there: the rate
    jumps); the final state."""
    rhs, y0, x_max = parts
    first = solve_ivp(rhs, (0, 0.5), y0, method=method, rtol=tol, atol=tol)
    second = solve_ivp(rhs, (0.5, 10.0), first.y[:, -1], method=method, rtol=tol, atol=tol)
    assert abs(second.y[0]).max() < x_max, "the case must keep the spool off its end stops"
    return second.y[:, -1]


def brake_scipy(parts, method, tol):
    """The brake run: clamped empty until the step, clamped after it until the net oil flow
    turns positive (an event, as in `retarder`), then free to the end; the final state."""
    free, clamped, release, y0, x_max = parts
    first = solve_ivp(clamped, (0, 0.5), y0, method=method, rtol=tol, atol=tol)
    second = solve_ivp(clamped, (0.5, 10.0), first.y[:, -1], method=method, rtol=tol, atol=tol, events=release)
    assert second.status == 1, "the clamp must release"
    t1 = second.t_events[0][0]
    third = solve_ivp(free, (t1, 10.0), second.y_events[0][0], method=method, rtol=tol, atol=tol)
    assert third.y[5].min() > -tol, "the case must not empty the circuit again"
    assert third.y[5].max() < 1.0, "the case must not fill the circuit"
    assert abs(np.concatenate([second.y[0], third.y[0]])).max() < x_max, "the spool must stay off its end stops"
    return third.y[:, -1]


@dataclass
class Case:
    """A stiff case: its TOML (with a {tol} field), make_solve(scenario) → solve(method, tol) →
    the final state, the figures compared (ours_of(summary), scipy_of(final state)) with
    their bounds and names."""

    label: str
    toml: str
    make_solve: object
    ours_of: object
    scipy_of: object
    targets: tuple
    names: tuple

    def reference(self, exe):
        """(reference figures of `retarder` at 1e-12, scipy's Radau at 1e-11, solve)."""
        _, ref_summary, sc = run_retarder(exe, self.toml.format(tol=1e-12))
        solve = self.make_solve(sc)
        return self.ours_of(ref_summary), self.scipy_of(solve("Radau", 1e-11)), solve


SCIPY_STIFF = ["Radau", "LSODA", "BDF"]
TOLS = [m * 10.0**-e for e in range(4, 11) for m in (5, 2, 1)][1:]


def equal_accuracy(exe, case):
    """For `retarder` and each scipy integrator, the loosest tolerance of a 1-2-5 series whose
    final figures are all within the case's bounds of the reference (`retarder` at 1e-12,
    checked against scipy's Radau at 1e-11)."""
    ref, tight, solve = case.reference(exe)
    shown = ", ".join(f"{n} {r:.6f}" for n, r in zip(case.names, ref))
    agree = ", ".join(f"{abs(a - r):.1e}" for a, r in zip(tight, ref))
    rows = [[f"{case.label}: reference {shown}; scipy Radau at 1e-11 differs by {agree}", ""]]

    def error(figures):
        return [abs(f - r) for f, r in zip(figures, ref)]

    def meets(errors):
        return all(e <= t for e, t in zip(errors, case.targets))

    best = {}
    for tol in TOLS:
        if "retarder" not in best:
            t, s, _ = run_retarder(exe, case.toml.format(tol=tol))
            err = error(case.ours_of(s))
            if meets(err):
                best["retarder"] = (t, tol, err)
        for method in SCIPY_STIFF:
            if method in best:
                continue
            tt, y = best_time(lambda: solve(method, tol))
            e = error(case.scipy_of(y))
            if meets(e):
                best[method] = (tt, tol, e)

    def errs(e):
        return ", ".join(f"{x:.1e}" for x in e)

    ours = best["retarder"]
    cold = run_retarder_cold(exe, case.toml.format(tol=ours[1]))
    goal = " and ".join(f"{n} error ≤ {t:g}" for n, t in zip(case.names, case.targets))
    line = [f"{case.label}, final {goal}", f"{ours[0] * 1e3:.3f} ms ({cold * 1e3:.3f} ms cold; rtol {ours[1]:.0e}, {errs(ours[2])})"]
    for method in SCIPY_STIFF:
        if method in best:
            t, tol, e = best[method]
            line.append(f"{method} {t * 1e3:.2f} ms ({t / ours[0]:.0f}×; rtol {tol:.0e}, {errs(e)})")
        else:
            line.append(f"{method}: no tolerance down to 1e-10 meets it")
    rows.append(line)
    return rows


def valve_case():
    def make(sc):
        assert sc["ambient"]["pressure_pa"] == 101325.0
        parts = valve_rhs(sc, 0.3, 0.5)
        return lambda method, tol: valve_scipy(parts, method, tol)

    return Case(
        "valve step 0 → 0.3 A, 10 s",
        VALVE,
        make,
        lambda s: (s["final_pressure_gauge_pa"],),
        lambda y: (y[2] - 101325.0,),
        (0.02,),
        ("pressure [Pa gauge]",),
    )


def brake_case():
    def make(sc):
        assert sc["ambient"]["pressure_pa"] == 101325.0
        parts = brake_rhs(sc, 0.3, 0.5)
        return lambda method, tol: brake_scipy(parts, method, tol)

    return Case(
        "brake step 0 → 0.3 A at 67.8 rad/s, 10 s",
        BRAKE,
        make,
        lambda s: (s["final_pressure_gauge_pa"], s["brake"]["final_filling"]),
        lambda y: (y[2] - 101325.0, y[5]),
        (0.02, 1e-7),
        ("sump pressure [Pa gauge]", "filling"),
    )


def work_precision(exe, path):
    """The work-precision diagram of the valve and brake cases: the final (sump) pressure's
    error against the time of a run, rtol = atol 1e-4 … 1e-10, for `retarder`'s two stiff
    integrators and scipy's three; written to `path` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tols = [10.0**-e for e in range(4, 11)]
    styles = {
        "retarder Radau IIA": ("radau5", "o-", "#1f5fa8"),
        "retarder TR-BDF2": ("trbdf2", "s-", "#5aa0e0"),
        "scipy Radau": ("Radau", "^--", "#c0392b"),
        "scipy LSODA": ("LSODA", "v--", "#e67e22"),
        "scipy BDF": ("BDF", "d--", "#8e44ad"),
    }
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), constrained_layout=True)
    for ax, case in zip(axes, [valve_case(), brake_case()]):
        ref, _, solve = case.reference(exe)
        for label, (method, style, colour) in styles.items():
            times, errors = [], []
            for tol in tols:
                if label.startswith("retarder"):
                    t, s, _ = run_retarder(exe, case.toml.format(tol=tol), sets=[f"simulation.method={method}"])
                    err = abs(case.ours_of(s)[0] - ref[0])
                else:
                    t, y = best_time(lambda: solve(method, tol))
                    err = abs(case.scipy_of(y)[0] - ref[0])
                times.append(t * 1e3)
                errors.append(max(err, 1e-9))
            ax.loglog(times, errors, style, color=colour, label=label, markersize=5)
            print(f"  {case.label}, {label}: " + ", ".join(f"{tol:.0e}: {e:.1e} Pa {t:.3f} ms" for tol, e, t in zip(tols, errors, times)))
        ax.axhline(case.targets[0], color="#777777", linewidth=0.8, linestyle=":")
        ax.set_title(case.label)
        ax.set_xlabel("time per run [ms] (in-process, fastest of several)")
        ax.set_ylabel("error of the final pressure [Pa]")
        ax.grid(True, which="major", linewidth=0.4)
        ax.grid(True, which="minor", linewidth=0.2, alpha=0.35)
    axes[0].legend(loc="lower left", fontsize=8)
    fig.suptitle("Work against precision: rtol = atol 1e-4 … 1e-10 (dotted: the 0.02 Pa bound of the comparison)")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main():
    args = sys.argv[1:]
    diagram = None
    if "--diagram" in args:
        i = args.index("--diagram")
        diagram = args[i + 1]
        del args[i : i + 2]
    exe = args[0] if args else "target/release/retarder"
    import platform

    import scipy

    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}; python {platform.python_version()}, scipy {scipy.__version__}")
    print("case | retarder (in-process) | scipy (in-process; ratio to retarder)")
    for row in vehicle_cases(exe) + equal_accuracy(exe, valve_case()) + equal_accuracy(exe, brake_case()):
        print(" | ".join(row))
    if diagram:
        work_precision(exe, diagram)


if __name__ == "__main__":
    main()
