"""The same models in scipy's solve_ivp and in `retarder`, timed side by side.

The models are written out here again from docs/physics.md (§1 the vehicle, §4 the valve),
independently of the Rust code; their parameters are read from the `scenario.json` that
`retarder simulate` writes, so both solve the same problem. Times are in-process and warm,
the fastest of several runs on both sides: scipy's `solve_ivp` call (REPEATS in one process),
and the run time `retarder` reports in `summary.json` with `--repeat` (`wall_time_s`, the
simulation and its summary, without process start-up or writing, the fastest of the runs in
one process). `COLD` shows the fastest cold single run in a fresh process as well. Usage: `bench/scipy/run.sh` (creates the virtual environment), or
`python compare.py path/to/retarder`.
"""

import json
import math
import subprocess
import sys
import tempfile
import time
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


def valve_rhs(sc, i_after, t_step):
    v, pn, amb = sc["valve"], sc["pneumatic"], sc["ambient"]
    assert v["port_shape"] == "circular" and v["coulomb_friction_n"] == 0.0 and v["coil_time_constant_s"] == 0.0
    ms, ks, cs, kfc, afb = v["spool_mass_kg"], v["spring_rate_n_m"], v["viscous_friction_n_s_m"], v["coil_force_n_a"], v["feedback_area_m2"]
    p_atm = amb["pressure_pa"]
    p_s = p_atm + v["supply_pressure_gauge_pa"]
    cf, n, rh, pw = v["discharge_coefficient"], v["hole_count"], v["hole_radius_m"], v["spool_land_width_m"] / 2
    vol = v["chamber_volume_m3"]
    r, k, t_s = pn["gas_constant_j_kg_k"], pn["heat_capacity_ratio"], pn["air_temperature_k"]
    a_in, a_out = pn["alpha_in"], pn["alpha_out"]
    ha, t_w, rl = pn["wall_heat_conductance_w_k"], pn["wall_temperature_k"], pn["laminar_ratio"]
    c1 = math.sqrt(k / r * (2 / (k + 1)) ** ((k + 1) / (k - 1)))
    c2 = math.sqrt(2 * k / (r * (k - 1)))
    p_cr = (2 / (k + 1)) ** (k / (k - 1))
    psi_l = c2 * rl ** (1 / k) * math.sqrt(1 - rl ** ((k - 1) / k))
    m0 = p_atm * vol / (r * t_s)

    def area(x):
        if x <= pw - rh:
            return 0.0
        if x >= pw + rh:
            return math.pi * n * rh * rh
        d = pw - x
        return n * (rh * rh * math.acos(d / rh) - d * math.sqrt(rh * rh - d * d))

    def psi(q):
        if q > rl:
            return (1 - q) * psi_l / (1 - rl)
        if q <= p_cr:
            return c1
        return c2 * q ** (1 / k) * math.sqrt(1 - q ** ((k - 1) / k))

    def flow(cfa, p1, t1, p2, t2):
        if p1 >= p2:
            return cfa * p1 * psi(p2 / p1) / math.sqrt(t1) if p1 > 0 else 0.0
        return -cfa * p2 * psi(p1 / p2) / math.sqrt(t2)

    def rhs(t, y):
        x, xd, p, m_in, m_out = y
        i = i_after if t >= t_step else 0.0
        drive = kfc * i - 2 * ks * x - afb * (p - p_atm)
        t_c = p * vol / (r * (m0 + m_in - m_out))
        f_in = flow(cf * area(x), p_s, t_s, p, t_c)
        f_out = flow(cf * area(-x), p, t_c, p_atm, t_s)
        t_in = t_s if f_in >= 0 else t_c
        t_out = t_c if f_out >= 0 else t_s
        dp = r / vol * (a_in * t_in * f_in - a_out * t_out * f_out) + (k - 1) * ha * (t_w - t_c) / vol
        return [xd, (drive - cs * xd) / ms, dp, f_in, f_out]

    return rhs, [0.0, 0.0, p_atm, 0.0, 0.0], p_atm


VALVE = """name = "scipy-valve"
[model]
level = "valve"
[valve]
coulomb_friction_n = 0
[simulation]
duration_s = 10
output_interval_s = 10
rtol = {tol}
atol = {tol}
[control]
mode = "current"
current_a = {{ kind = "step", time_s = 0.5, before = 0.0, after = 0.3 }}
"""


def valve_scipy(rhs, y0, method, tol):
    # In two pieces at the step (as `retarder` stops there): the rate jumps.
    first = solve_ivp(rhs, (0, 0.5), y0, method=method, rtol=tol, atol=tol)
    return solve_ivp(rhs, (0.5, 10.0), first.y[:, -1], method=method, rtol=tol, atol=tol)


def valve_cases(exe, target_pa=0.02):
    _, ref_summary, sc = run_retarder(exe, VALVE.format(tol=1e-12))
    p_ref = ref_summary["final_pressure_gauge_pa"]
    rhs, y0, p_atm = valve_rhs(sc, 0.3, 0.5)
    # The models agree: scipy's Radau at a tight tolerance against ours.
    tight = valve_scipy(rhs, y0, "Radau", 1e-11)
    agree = abs(tight.y[2][-1] - p_atm - p_ref)
    rows = [[f"valve step 0 → 0.3 A, 10 s: reference {p_ref:.6f} Pa gauge; scipy Radau at 1e-11 differs by {agree:.1e} Pa", ""]]
    # A 1-2-5 series, the same for every integrator: the loosest that meets the target.
    tols = [m * 10.0**-e for e in range(4, 11) for m in (5, 2, 1)][1:]
    best = {}
    for tol in tols:
        if "retarder" not in best:
            t, s, _ = run_retarder(exe, VALVE.format(tol=tol))
            err = abs(s["final_pressure_gauge_pa"] - p_ref)
            if err <= target_pa:
                best["retarder"] = (t, tol, err)
        for method in ["Radau", "LSODA", "BDF"]:
            if method in best:
                continue
            tt, sol = best_time(lambda: valve_scipy(rhs, y0, method, tol))
            e = abs(sol.y[2][-1] - p_atm - p_ref)
            if e <= target_pa:
                best[method] = (tt, tol, e)
    ours = best["retarder"]
    cold = run_retarder_cold(exe, VALVE.format(tol=ours[1]))
    line = [
        f"valve step, final-pressure error ≤ {target_pa} Pa",
        f"{ours[0] * 1e3:.3f} ms ({cold * 1e3:.3f} ms cold; rtol {ours[1]:.0e}, {ours[2]:.1e} Pa)",
    ]
    for method in ["Radau", "LSODA", "BDF"]:
        if method in best:
            t, tol, e = best[method]
            line.append(f"{method} {t * 1e3:.2f} ms ({t / ours[0]:.0f}×; rtol {tol:.0e}, {e:.1e} Pa)")
    rows.append(line)
    return rows


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "target/release/retarder"
    import platform

    import scipy

    print(f"machine: {platform.machine()}, {platform.processor() or 'cpu'}; python {platform.python_version()}, scipy {scipy.__version__}")
    print("case | retarder (in-process) | scipy (in-process; ratio to retarder)")
    for row in vehicle_cases(exe) + valve_cases(exe):
        print(" | ".join(row))


if __name__ == "__main__":
    main()
