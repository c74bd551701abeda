"""Benchmark of the identification chain, as ratios against baselines in the same run.

Cases
-----
1. Simulation of the edgewise excitation protocol (16 revolutions forced + 16 free decay, 64
   samples per revolution, DOP853 rtol 1e-10): the engine's trigonometric-interpolant right-hand
   side versus the straightforward one that calls the model's ``mck_nondimensional`` at every
   evaluation.
2. Identification of the standard case (``pfa-cpp``, rank 8, half a revolution and the full
   16-revolution decay) versus the textbook estimate of the full transition matrix
   ``Q = H_1 H_0^+`` (pseudo-inverse) followed by a dense eigenvalue problem of Q.
3. Moving-window analysis over the 16-revolution decay (1-revolution windows, quarter-revolution
   step, 61 windows) versus the same windows with the textbook estimate.

4. The effect of the single-threaded BLAS of the identification entry points: the moving-window
   analysis with the library's default BLAS threads versus one thread.

Baselines run with one BLAS thread too (threadpoolctl), so the ratios compare algorithms.
Run: ``.venv/bin/python benchmarks/bench_sysid.py``.
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from timing import best_of  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

from engine.models import EdgewiseModel  # noqa: E402
from engine.sysid import coleman_post_process, identify, moving_window_analysis, simulate_edgewise  # noqa: E402
from engine.sysid.pfa import default_block_rows, hankel_matrices  # noqa: E402


def baseline_simulation(model: EdgewiseModel):
    """Straightforward RHS: rebuild M, C, K with the model function at every evaluation."""
    f0 = np.array([4.0, -1.0, 3.0, 100.0])

    def rhs(psi, x, forced):
        m, c, k = (a[0] for a in model.mck_nondimensional(np.array([psi])))
        f = f0 * np.cos(3 * psi) if forced else 0.0
        return np.concatenate([x[4:], np.linalg.solve(m, f - c @ x[4:] - k @ x[:4])])

    t_forced = 2 * np.pi / 64 * np.arange(16 * 64 + 1)
    a = solve_ivp(rhs, (0, 32 * np.pi), np.zeros(8), "DOP853", t_eval=t_forced, rtol=1e-10, atol=1e-12,
                  args=(True,))
    t_free = 32 * np.pi + 2 * np.pi / 64 * np.arange(16 * 64 + 1)
    b = solve_ivp(rhs, (32 * np.pi, 64 * np.pi), a.y[:, -1], "DOP853", t_eval=t_free, rtol=1e-10,
                  atol=1e-12, args=(False,))
    return b.y[:4]


def baseline_identify(record, rank=8):
    with threadpool_limits(1, user_api="blas"):
        return _baseline_identify(record, rank)


def _baseline_identify(record, rank):
    """Textbook: full least-squares transition matrix Q = H1 pinv(H0), eigenvalues of Q, keep the
    r of largest modulus."""
    rec = coleman_post_process(record)
    m = default_block_rows(rec.n_samples, rec.n_signals, rank, "time-invariant", 64)
    hk = hankel_matrices(rec.values[:, :], m, 1)
    h0, h1 = hk.h0, hk.h1
    q = h1 @ np.linalg.pinv(h0)
    rho = scipy.linalg.eigvals(q)
    rho = rho[np.argsort(-np.abs(rho))][:rank]
    return np.log(rho) / rec.dt


def main():
    report = {"openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS", "default")}
    model = EdgewiseModel()
    t_sim, sim = best_of(lambda: simulate_edgewise(model), repeat=2)
    t_sim_base, y_base = best_of(lambda: baseline_simulation(model), repeat=2)
    diff = np.abs(y_base - sim.free_decay().values).max()
    report["simulation"] = {"engine_s": t_sim, "baseline_s": t_sim_base, "speedup": t_sim_base / t_sim,
                            "max_abs_difference": float(diff), "rhs_evaluations": sim.n_function_evaluations}

    for revs in (0.5, 16.0):
        rec = sim.free_decay(revs)
        t_id, res = best_of(lambda: identify(rec, "pfa-cpp", 8), repeat=5)
        t_b, lam_b = best_of(lambda: baseline_identify(rec), repeat=5)
        report[f"identify_pfa_cpp_{revs:g}rev"] = {
            "engine_s": t_id, "baseline_s": t_b, "speedup": t_b / t_id,
            "hankel": [res.pfa.block_rows * 4, res.pfa.n_columns],
            "frequencies_hz": res.frequencies_hz.tolist()}
    rec = sim.free_decay(16.0)
    t_per, _ = best_of(lambda: identify(rec, "pfa", 8), repeat=3)
    report["identify_pfa_periodic_16rev_s"] = t_per

    t_mw, mw = best_of(lambda: moving_window_analysis(rec, 1.0, step_revolutions=0.25), repeat=2)
    spr = 64

    def baseline_windows():
        return [baseline_identify(rec.slice(i, i + spr)) for i in range(0, rec.n_samples - spr + 1, spr // 4)]

    t_mw_b, _ = best_of(baseline_windows, repeat=2)
    report["moving_window_16rev"] = {"windows": len(mw.windows), "engine_s": t_mw, "baseline_s": t_mw_b,
                                     "speedup": t_mw_b / t_mw, "per_window_ms": 1e3 * t_mw / len(mw.windows)}
    threaded = moving_window_analysis.__wrapped__   # without the single-thread limit
    t_thr, _ = best_of(lambda: threaded(rec, 1.0, step_revolutions=0.25), repeat=2)
    report["moving_window_blas_threads"] = {"default_threads_s": t_thr, "one_thread_s": t_mw,
                                            "speedup_of_one_thread": t_thr / t_mw}
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
