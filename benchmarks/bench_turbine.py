"""Benchmark of the turbine model: build, one Coleman and one Floquet analysis (structure only).

Baseline (same run): evaluating the structural matrices by the direct point-mass sums at every
azimuth the integrator asks for, instead of the exact Fourier representation the model keeps
(both give the same matrices to round-off; tests/models/turbine/test_structure.py).
Run: ``.venv/bin/python benchmarks/bench_turbine.py [--repeat N]``; prints a table and JSON.
"""
from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from engine.methods.registry import analyze
from engine.models.turbine.definition import load_turbine
from engine.models.turbine.structure import StructuralBasis, StructuralParameters, TurbineStructure


def _best(fun, repeat):
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fun()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    turbine = load_turbine()
    rated = 12.1 * math.pi / 30
    params = StructuralParameters(rotor_speed=rated, pitch=math.radians(5.0), gravity=False)
    t_basis, basis = _best(lambda: StructuralBasis(turbine), args.repeat)
    t_build, model = _best(lambda: TurbineStructure(turbine, params, basis), args.repeat)
    system = model.system()
    t_col, col = _best(lambda: analyze(system, method="coleman"), args.repeat)
    t_flo, flo = _best(lambda: analyze(system, method="floquet"), args.repeat)
    psi = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    t_fourier, _ = _best(lambda: model.mck(psi), args.repeat)
    t_direct, _ = _best(lambda: model.direct_matrices(psi), 1)
    gparams = StructuralParameters(rotor_speed=rated, pitch=math.radians(5.0), gravity=True, ice_mass=500.0)
    gsystem = TurbineStructure(turbine, gparams, basis).system()
    t_flo_aniso, flo_a = _best(lambda: analyze(gsystem, method="floquet"), args.repeat)
    rows = {
        "basis (FE blade + tower modes), s": t_basis,
        "model build at one operating point, s": t_build,
        "coleman analysis (structure only), s": t_col,
        "floquet analysis (structure only, isotropic), s": t_flo,
        "floquet analysis (gravity + 500 kg ice), s": t_flo_aniso,
        "M,C,K at 256 azimuths, Fourier representation, s": t_fourier,
        "M,C,K at 256 azimuths, direct point sums (baseline), s": t_direct,
    }
    width = max(map(len, rows))
    for k, v in rows.items():
        print(f"{k:<{width}}  {v:9.4f}")
    print(f"{'speed-up of the Fourier representation':<{width}}  {t_direct / t_fourier:9.1f}x")
    print(f"states: {system.n_states}; floquet steps: {flo.diagnostics.n_steps}")
    print(json.dumps({"times_s": rows, "fourier_speedup": t_direct / t_fourier, "n_states": system.n_states,
                      "n_modes": len(col.modes), "floquet_isotropic": flo.isotropic,
                      "floquet_anisotropic_isotropic_flag": flo_a.isotropic}))


if __name__ == "__main__":
    main()
