"""Benchmark of the aeroelastic turbine: what the dashboard can do live.

Timed (best of ``--repeat``): building the model at one operating point (structure, BEM, steady
state, linearisation), one Coleman analysis with aerodynamics, one Floquet analysis in shear
(periodic steady state + linearisation + Floquet; automatic and fixed step counts), a Campbell
sweep over 23 wind speeds along the schedule (Coleman, serial).

Baselines measured in the same run:

- linearisation: the chained local-input differences (10 section inputs, vectorised over all
  sections) against brute-force central differences of the full nonlinear right-hand side in
  each of the N states (2N evaluations); both give the same matrix (tests).
- periodic steady state: finite differences + Newton against a time simulation
  (scipy.integrate.solve_ivp, LSODA) from the single-azimuth state over ``--revolutions``
  revolutions; reported with the remaining distance to the periodic solution.

Run: ``.venv/bin/python benchmarks/bench_turbine_aeroelastic.py [--repeat N]``; prints a table and
JSON.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np
import scipy.integrate

from engine.methods.registry import analyze
from engine.sweep.campbell import model_campbell
from engine.models.turbine.model import TurbineModel, label_aerodynamic_modes
from engine.models.turbine.steady_state import isotropic_steady_state, periodic_steady_state


def _best(fun, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fun()
        times.append(time.perf_counter() - t0)
    return min(times), out


def _fresh(model):
    """A copy without cached structure/steady state (cached_property lives in __dict__)."""
    return dataclasses.replace(model)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--revolutions", type=int, default=10)
    ap.add_argument("--sweep-points", type=int, default=23)
    args = ap.parse_args()
    rows = {}

    # --- one operating point, isotropic and realistic (tilt, gravity)
    iso = TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False, tilt=False)
    iso.system()   # warm the caches (turbine files, structural basis)
    t_build_iso, sys_iso = _best(lambda: _fresh(iso).system(), args.repeat)
    t_col_iso, col = _best(lambda: analyze(sys_iso, method="coleman"), args.repeat)
    real = TurbineModel.operating_point(11.4)
    t_build_real, sys_real = _best(lambda: _fresh(real).system(), args.repeat)
    t_col_real, _ = _best(lambda: analyze(sys_real, method="coleman"), args.repeat)
    rows["build isotropic (structure, BEM, steady, linearise)"] = t_build_iso
    rows["Coleman with aero, isotropic"] = t_col_iso
    rows["build realistic (tilt, gravity: periodic steady state)"] = t_build_real
    rows["Coleman with aero, realistic (azimuth average)"] = t_col_real

    # --- Floquet in shear
    shear = TurbineModel(wind_speed=11.4, rpm=12.1, pitch=0.0, gravity=False, shear_exponent=0.2)
    t_build_shear, sys_shear = _best(lambda: _fresh(shear).system(), args.repeat)
    t_flo_auto, flo_auto = _best(lambda: analyze(sys_shear, method="floquet"), 1)
    t_flo_256, flo_256 = _best(lambda: analyze(sys_shear, method="floquet", n_steps=256), args.repeat)
    rows["build in shear (periodic steady state + linearise)"] = t_build_shear
    rows[f"Floquet in shear, automatic steps ({flo_auto.diagnostics.n_steps})"] = t_flo_auto
    rows["Floquet in shear, 256 steps"] = t_flo_256
    fa = np.array([m.eigenvalue for m in label_aerodynamic_modes(flo_auto).modes if m.label != "aero lag"])
    fb = np.array([m.eigenvalue for m in label_aerodynamic_modes(flo_256).modes if m.label != "aero lag"])
    k = min(fa.size, fb.size)
    step_err = float(np.max(np.abs(fa[:k] - fb[:k]) / np.abs(fa[:k]))) if k else float("nan")

    # --- baseline: brute-force linearisation
    am = shear.aeroelastic
    st = shear.steady_state
    psi = st.azimuths
    y = st.states
    t_lin, a_fast = _best(lambda: am.jacobian(psi, y), args.repeat)

    def brute():
        n_st = am.n_states
        h = np.r_[np.full(am.n, 1e-5), np.full(am.n, 1e-4), np.full(am.nf, 1e-4)]
        out = np.empty((psi.size, n_st, n_st))
        for i in range(n_st):
            e = np.zeros(n_st)
            e[i] = h[i]
            out[:, :, i] = (am.derivative(psi, y + e) - am.derivative(psi, y - e)) / (2 * h[i])
        return out

    t_brute, a_brute = _best(brute, 1)
    lin_diff = float(np.abs(a_fast - a_brute).max() / np.abs(a_brute).max())
    rows[f"linearisation at {psi.size} azimuths (chained local inputs)"] = t_lin
    rows["  baseline: brute-force differences in all states"] = t_brute

    # --- baseline: periodic steady state by time simulation
    t_fd, st_fd = _best(lambda: periodic_steady_state(am, n_intervals=shear.n_intervals), args.repeat)
    start = isotropic_steady_state(am)
    om = am.rotor_speed

    def simulate():
        rhs = lambda t, x: am.derivative(np.array([om * t]), x[None])[0]
        sol = scipy.integrate.solve_ivp(rhs, (0.0, args.revolutions * 2 * np.pi / om), start.states[0],
                                        method="LSODA", rtol=1e-8, atol=1e-10)
        return sol.y[:, -1]

    t_sim, y_end = _best(simulate, 1)
    sim_err = float(np.abs(y_end[:am.n] - st_fd.states[0, :am.n]).max())
    rows["periodic steady state, FD + Newton"] = t_fd
    rows[f"  baseline: time simulation, {args.revolutions} revolutions (LSODA)"] = t_sim

    # --- Campbell over wind speed along the schedule
    ws = np.linspace(3.0, 25.0, args.sweep_points)
    # along the schedule: rpm and pitch from the schedule at every wind speed
    sched_iso = dataclasses.replace(iso, rpm=None, pitch=None)
    t_camp, camp = _best(lambda: model_campbell(sched_iso, ws, "wind_speed", "coleman"), 1)
    rows[f"Campbell {ws.size} wind speeds, Coleman, isotropic (serial)"] = t_camp
    sched_real = dataclasses.replace(real, rpm=None, pitch=None)
    t_camp_r, _ = _best(lambda: model_campbell(sched_real, ws, "wind_speed", "coleman"), 1)
    rows[f"Campbell {ws.size} wind speeds, Coleman, realistic (serial)"] = t_camp_r

    width = max(len(k) for k in rows)
    print(f"{'case':{width}s}  time [s]")
    for key, val in rows.items():
        print(f"{key:{width}s}  {val:8.3f}")
    print(f"linearisation speed-up vs brute force: {t_brute / t_lin:.1f}x (max rel. difference {lin_diff:.1e})")
    print(f"periodic steady state speed-up vs {args.revolutions}-revolution simulation: {t_sim / t_fd:.1f}x "
          f"(simulation still {sim_err:.2e} m from the periodic state)")
    print(f"Floquet 256 steps vs automatic: max relative eigenvalue difference {step_err:.1e}")
    print(f"states: {sys_shear.n_states} ({am.nf} separation states)")
    print(json.dumps({"times_s": rows, "linearisation_speedup": t_brute / t_lin, "linearisation_rel_diff": lin_diff,
                      "steady_speedup": t_sim / t_fd, "simulation_distance_m": sim_err,
                      "floquet_step_rel_diff": step_err, "n_states": sys_shear.n_states}))


if __name__ == "__main__":
    main()
