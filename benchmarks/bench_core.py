"""Benchmarks of the modal engine core, as ratios against baselines measured in the same run.

Run:  .venv/bin/python benchmarks/bench_core.py [--quick] [--profile]

(i)   Floquet analysis of the isotropic flapwise model at Omega = 1.4 rad/s versus a textbook
      scipy.integrate.solve_ivp RK45 integration of the N = 10 unit initial conditions over one
      period (monodromy, then eig). The RK45 tolerance is tightened (rtol = 10^(-k/2), atol =
      rtol/100) until its multipliers are at least as accurate as ours; the error of both is
      max_k min_j |rho_k - rho_exact,j| against the exact multipliers exp(lambda T) of the
      Coleman analysis (exact for the isotropic rotor).
(ii)  Floquet Campbell sweep of the flapwise model, 64 rotor speeds 0.5..3 rad/s, in-process.
(iii) Coleman Campbell sweep of the flapwise model, 100 rotor speeds 0.5..3 rad/s.

Times are the best of several repeats (time.perf_counter). BLAS is limited to one thread when
threadpoolctl is available: the matrices are tiny (10 x 10) and on a shared machine extra BLAS
threads only oversubscribe the cores. ``--profile`` prints a cProfile summary of sweep (ii).
"""
from __future__ import annotations

import argparse
import contextlib
import cProfile
import io
import pstats
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from timing import best_of  # noqa: E402

from engine.methods.registry import analyze  # noqa: E402
from engine.sweep.campbell import campbell_sweep  # noqa: E402
from engine.models import FlapwiseModel  # noqa: E402
from engine.core.propagator import Propagator, step_count  # noqa: E402


def multiplier_error(rho: np.ndarray, exact: np.ndarray) -> float:
    return float(np.max(np.min(np.abs(rho[:, None] - exact[None, :]), axis=1)))


def rk45_monodromy(system, rtol: float, atol: float):
    """Textbook baseline: one adaptive RK45 integration per unit initial condition."""
    period = system.period

    def rhs(t, x):
        return system.state_matrix_at_time(t) @ x

    n = system.n_states
    cols, nfev = [], 0
    for i in range(n):
        sol = solve_ivp(rhs, (0.0, period), np.eye(n)[i], method="RK45", rtol=rtol, atol=atol)
        cols.append(sol.y[:, -1])
        nfev += sol.nfev
    return np.array(cols).T, nfev


def rk45_matrix_monodromy(system, rtol: float, atol: float):
    """Stronger baseline (for reference): one RK45 integration of the matrix ODE Phi' = A Phi
    (N^2 states), A evaluated once per stage for all columns."""
    n = system.n_states

    def rhs(t, y):
        return (system.state_matrix_at_time(t) @ y.reshape(n, n)).ravel()

    sol = solve_ivp(rhs, (0.0, system.period), np.eye(n).ravel(), method="RK45", rtol=rtol, atol=atol)
    return sol.y[:, -1].reshape(n, n), sol.nfev


def bench_floquet_vs_rk45(quick: bool) -> list:
    om = 1.4
    system = FlapwiseModel().system(om)
    period = system.period
    lam = analyze(system, "coleman").eigenvalues
    exact = np.exp(np.concatenate([lam, lam.conj()]) * period)

    res = analyze(system, "floquet")
    ours_err = multiplier_error(res.diagnostics.multipliers, exact)
    t_ours = best_of(lambda: analyze(system, "floquet"), 10 if quick else 30)[0]
    n_steps = step_count(system)

    def core():
        _, mono = Propagator(system, n_steps).fundamental_solution(1)
        np.linalg.eigvals(mono)

    t_core = best_of(core, 10 if quick else 30)[0]

    rows = [("ours: floquet analysis (full, with identification)", f"{n_steps} Magnus steps", ours_err, t_ours),
            ("ours: monodromy + eig only", f"{n_steps} Magnus steps", ours_err, t_core)]
    rk_row = None
    for k in range(12, 27):  # rtol = 1e-6 ... 1e-13
        rtol = 10.0 ** (-k / 2)
        t0 = time.perf_counter()
        mono, nfev = rk45_monodromy(system, rtol, rtol / 100)
        t_rk = time.perf_counter() - t0
        err = multiplier_error(np.linalg.eigvals(mono), exact)
        rk_row = (f"RK45 rtol={rtol:.1e} atol={rtol / 100:.1e}", f"{nfev} RHS evaluations", err, t_rk)
        rows.append(rk_row)
        if err <= ours_err:
            # re-time the accepted tolerance once more (best of two: the scan runs are single shots)
            t_rk = min(t_rk, best_of(lambda: rk45_monodromy(system, rtol, rtol / 100), 1)[0])
            rk_row = rk_row[:3] + (t_rk,)
            rows[-1] = rk_row
            break
    # the matrix-ODE variant at the same tolerance (fewer, larger right-hand sides)
    t0 = time.perf_counter()
    mono, nfev = rk45_matrix_monodromy(system, rtol, rtol / 100)
    t_mat = time.perf_counter() - t0
    mat_row = (f"RK45 matrix ODE (100 states), rtol={rtol:.1e}", f"{nfev} RHS evaluations",
               multiplier_error(np.linalg.eigvals(mono), exact), t_mat)
    rows.append(mat_row)
    return rows, ours_err, t_ours, t_core, rk_row, mat_row


def bench_sweeps(quick: bool):
    model = FlapwiseModel()
    f_speeds = np.linspace(0.5, 3.0, 64)
    c_speeds = np.linspace(0.5, 3.0, 100)
    campbell_sweep(model.system, f_speeds[:2], method="floquet")  # warm-up
    t_f = best_of(lambda: campbell_sweep(model.system, f_speeds, method="floquet"), 2 if quick else 5)[0]
    t_c = best_of(lambda: campbell_sweep(model.system, c_speeds, method="coleman"), 3 if quick else 10)[0]
    n_steps = sum(step_count(model.system(o)) for o in f_speeds)
    return t_f, t_c, n_steps


def profile_sweep(limit: int = 25) -> str:
    model = FlapwiseModel()
    speeds = np.linspace(0.5, 3.0, 64)
    prof = cProfile.Profile()
    prof.enable()
    campbell_sweep(model.system, speeds, method="floquet")
    prof.disable()
    out = io.StringIO()
    stats = pstats.Stats(prof, stream=out)
    stats.sort_stats("tottime").print_stats(limit)
    stats.sort_stats("cumulative").print_stats(limit)
    return out.getvalue()


def _blas_single_thread():
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return contextlib.nullcontext(), "BLAS threads: library default (threadpoolctl not installed)"
    return threadpool_limits(limits=1, user_api="blas"), "BLAS threads: 1 (threadpoolctl)"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--profile", action="store_true", help="cProfile the 64-speed Floquet sweep")
    args = parser.parse_args(argv)
    ctx, blas_note = _blas_single_thread()
    with ctx:
        print(blas_note)
        rows, ours_err, t_ours, t_core, rk, mat = bench_floquet_vs_rk45(args.quick)
        print("\n(i) Floquet of the flapwise model (Omega = 1.4 rad/s) vs RK45 of N = 10 initial conditions")
        print(f"{'method':<52} {'work':>24} {'multiplier error':>17} {'time [s]':>10}")
        for name, work, err, t in rows:
            print(f"{name:<52} {work:>24} {err:>17.2e} {t:>10.4f}")
        if rk is not None and rk[2] <= ours_err:
            print(f"RK45 at equal or better accuracy ({rk[2]:.2e} <= {ours_err:.2e}): "
                  f"{rk[3] / t_ours:.0f}x slower than the full Floquet analysis, "
                  f"{rk[3] / t_core:.0f}x slower than monodromy + eig (target > 500x)")
        else:
            print("RK45 did not reach our accuracy within the tolerance range")
        print(f"(for reference, the matrix-ODE RK45 variant at that tolerance: error {mat[2]:.2e}, "
              f"{mat[3] / t_ours:.0f}x slower than the full Floquet analysis)")

        t_f, t_c, n_steps = bench_sweeps(args.quick)
        print("\n(ii)/(iii) Campbell sweeps of the flapwise model (in-process, serial)")
        print(f"{'sweep':<52} {'work':>24} {'time [s]':>10} {'per point [ms]':>15}")
        print(f"{'Floquet, 64 speeds 0.5..3 rad/s (target well < 1 s)':<52} {f'{n_steps} Magnus steps':>24} "
              f"{t_f:>10.4f} {1e3 * t_f / 64:>15.2f}")
        print(f"{'Coleman, 100 speeds 0.5..3 rad/s':<52} {'100 eigenproblems':>24} "
              f"{t_c:>10.4f} {1e3 * t_c / 100:>15.2f}")
        if args.profile:
            print("\ncProfile of the 64-speed Floquet sweep")
            print(profile_sweep())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
