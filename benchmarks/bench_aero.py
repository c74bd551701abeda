"""Benchmark of the aerodynamics: steady BEM at one operating point and over the schedule, and the
section-load evaluation the linearisation calls repeatedly.

Baseline (same run): a straightforward BEM that solves each section separately with
``scipy.optimize.brentq`` on Ning's residual (the per-section loop most BEM codes use).
Run: ``.venv/bin/python benchmarks/bench_aero.py [--repeat N]``; prints a table and JSON.
"""
from __future__ import annotations

import argparse
import json

import numpy as np
from scipy.optimize import brentq

from timing import best_of
from engine.models.turbine.aero.bem import induction, steady_bem
from engine.models.turbine.aero.rotor import load_aero_rotor
from engine.models.turbine.aero.section import rigid_section_inputs
from engine.models.turbine.schedule import load_operating_schedule


def scalar_bem_power(rotor, ws, rpm, pitch_deg):
    """Baseline: axisymmetric BEM (one azimuth, no tilt/cone), brentq per section."""
    omega = rpm * np.pi / 30
    pitch = np.deg2rad(pitch_deg)
    torque = 0.0
    for k in range(rotor.n_sections):
        vx, vy, th = ws, omega * rotor.radius[k], rotor.twist[k] + pitch
        args = (np.array([k]), np.array([vx]), np.array([vy]), np.array([th]))
        if rotor.fixed_induction[k]:          # root and tip nodes: a = 1, a' = 0, phi = 0
            phi, a, ap, alpha = 0.0, 1.0, 0.0, np.array([-th])
        else:
            def res(x):
                return float(induction(rotor, np.array([x]), *args)[0][0])
            phi = brentq(res, 1e-6, np.pi / 2, xtol=1e-12)
            _, a, ap, _, alpha = induction(rotor, np.array([phi]), *args)
        cl, cd = rotor.polars[rotor.airfoil_index[k]].static(alpha)[:2]
        w2 = (vx * (1 - a)) ** 2 + (vy * (1 + ap)) ** 2
        ft = 0.5 * rotor.air_density * w2 * rotor.chord[k] * (cl * np.sin(phi) - cd * np.cos(phi))
        torque += float(ft[0]) * rotor.radius[k] * rotor.width[k]
    return rotor.n_blades * torque * omega


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    import dataclasses
    rotor = load_aero_rotor()
    flat = dataclasses.replace(rotor, shaft_tilt=0.0, precone=0.0)
    sched = load_operating_schedule()
    ops = [sched.at(ws) for ws in np.arange(3.0, 25.5, 1.0)]   # 23 operating points
    steady_bem(rotor, 11.4, 12.1, 0.0)   # warm-up

    rows = {}
    t_base, p_base = best_of(lambda: scalar_bem_power(flat, 11.4, 12.1, 0.0), args.repeat)
    t_flat, r_flat = best_of(lambda: steady_bem(flat, 11.4, 12.1, 0.0), args.repeat)
    rows[f"baseline brentq loop, 1 azimuth, {rotor.n_sections} sections"] = t_base
    rows["steady_bem, 1 azimuth (axisymmetric)"] = t_flat
    t_one, _ = best_of(lambda: steady_bem(rotor, 11.4, 12.1, 0.0), args.repeat)
    rows["steady_bem, 12 azimuths (tilt + cone)"] = t_one
    t_sched, res = best_of(lambda: [steady_bem(rotor, o.wind_speed, o.rpm, o.pitch_deg) for o in ops],
                         max(1, args.repeat // 2))
    rows["steady_bem over 23 operating points (12 azimuths each)"] = t_sched
    t_base23, _ = best_of(lambda: [scalar_bem_power(flat, o.wind_speed, o.rpm, o.pitch_deg) for o in ops], 1)
    rows["baseline over 23 operating points (1 azimuth each)"] = t_base23
    bem36 = steady_bem(rotor, 11.4, 12.1, 0.0, n_azimuths=36)
    inp = rigid_section_inputs(rotor, bem36)
    t_sec, _ = best_of(lambda: inp.loads(rotor, separation=bem36.f_static), args.repeat)
    rows[f"section_loads, 36 azimuths x {rotor.n_sections} sections (Oye)"] = t_sec

    assert abs(p_base - r_flat.power) < 1e-6 * abs(p_base), (p_base, r_flat.power)
    width = max(len(k) for k in rows)
    print(f"{'case':<{width}}  time [ms]")
    for k, v in rows.items():
        print(f"{k:<{width}}  {1e3 * v:9.3f}")
    print(f"speed-up of steady_bem over the baseline at one point: {t_base / t_flat:.1f}x")
    print(f"speed-up over 23 points (12 vs 1 azimuths!): {t_base23 / t_sched:.1f}x")
    print("\nwind  rpm    pitch   thrust[kN] torque[kNm] power[MW]  Cp     Ct")
    for o, r in zip(ops, res):
        print(f"{o.wind_speed:4.0f} {o.rpm:6.3f} {o.pitch_deg:7.3f} {r.thrust / 1e3:10.1f} "
              f"{r.torque / 1e3:11.1f} {r.power / 1e6:9.3f} {r.power_coefficient:6.3f} "
              f"{r.thrust_coefficient:6.3f}")
    print(json.dumps({"times_s": rows, "ratio_one_point": t_base / t_flat}, indent=1))


if __name__ == "__main__":
    main()
