"""Frequency response (harmonic transfer function) of the turbine: one diagonalisation plus one
matrix product for all frequencies, against solving the Hill system at every frequency, in the
same run.

Rows (NREL 5-MW at 11 m/s, rpm and pitch from the schedule, one BLAS thread; input the tower-top
fore-aft point force, outputs tower_fa1, flap1_1 and flap1:a1, 2000 frequencies 0.05..2 Hz):

- default (gravity, tilt: harmonics 0 mod 3 couple) and with 500 kg of ice on blade 1 (every
  harmonic couples), the engine's default truncation;
- ours: ``hill_expansion`` (build + eig + inverse) and the pole-residue evaluation at all
  frequencies (``frequency_response`` with the expansion given; labels from the model's Floquet
  analysis, timed separately);
- baseline: the same hypermatrix solved directly, ``solve(i w I - A_hat, b_hat)``, per frequency
  (LU per frequency; timed on 40 frequencies and scaled to 2000), the textbook way;
- accuracy: max difference of the responses of the two at those 40 frequencies, relative to the
  largest.

Run: ``.venv/bin/python benchmarks/bench_frequency_response.py [--repeat N]``.
"""
from __future__ import annotations

import argparse
import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402

from timing import best_of  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from engine.methods.forced_response import hill_expansion
    from engine.methods.frequency_response import frequency_response
    from engine.models.turbine.model import TurbineModel
    from engine.sysid.model_response import model_modes, response_inputs
    f = np.linspace(0.05, 2.0, 2000)
    outputs = ["tower_fa1", "flap1_1", "flap1:a1"]
    print(f"{'case':<22}{'size':>6}{'expand s':>10}{'eval s':>9}{'labels s':>10}{'direct s':>10}"
          f"{'ratio':>8}{'rel diff':>11}")
    for name, kw in (("default (g = 3)", {}), ("500 kg ice (g = 1)", {"ice_mass": 500.0})):
        model = TurbineModel(wind_speed=11.0, **kw)
        system = model.system()
        inputs = response_inputs(model, system, ["tower_top_fa"])
        t_ex, ex = best_of(lambda: hill_expansion(system), args.repeat)
        t_modes, modes = best_of(lambda: model_modes(model), 1)
        t_eval, res = best_of(lambda: frequency_response(system, inputs, outputs, f, modes=modes, expansion=ex),
                              args.repeat)
        # baseline: the class-0 hypermatrix of the same expansion, solved per frequency for every
        # input class (the input is inertial: class 0 only)
        a_hat = ex.eigenvectors @ np.diag(ex.eigenvalues) @ ex.inverse
        b = inputs["tower_top_fa"]
        beta = ex.input_harmonics(b)
        n = ex.n_states
        b_hat = np.zeros(ex.size, complex)
        for c, v in beta.items():
            m = np.flatnonzero(ex.orders == c)
            if m.size:
                b_hat[m[0] * n:(m[0] + 1) * n] += v
        sub = f[::50]
        eye = np.eye(ex.size)

        def direct():
            return [np.linalg.solve(2j * np.pi * fk * eye - a_hat, b_hat) for fk in sub]

        t_direct, z = best_of(direct, args.repeat)
        t_direct *= f.size / sub.size
        centre = int(np.flatnonzero(ex.orders == 0)[0])
        i = ex.multiblade_names.index("tower_fa1") if "tower_fa1" in ex.multiblade_names else 0
        ref = np.array([zk[centre * n + i] for zk in z])
        j0 = int(np.flatnonzero(res.harmonics == 0)[0])
        got = res.output("tower_fa1").coefficients[::50, j0]
        diff = np.abs(got - ref).max() / np.abs(ref).max()
        print(f"{name:<22}{ex.size:>6}{t_ex:>10.3f}{t_eval:>9.3f}{t_modes:>10.3f}{t_direct:>10.2f}"
              f"{t_direct / (t_ex + t_eval):>8.1f}{diff:>11.1e}")


if __name__ == "__main__":
    main()
