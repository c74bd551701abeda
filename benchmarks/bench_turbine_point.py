"""Engine speed of one turbine operating point and of a turbine Campbell sweep, before and after,
in the same run.

"Before" is the engine of a baseline commit (default: the commit before the point-speed work),
"previous" that of a later commit (default: before the second round, the steady-state, exponential
and sweep work), each extracted with ``git archive`` into a temporary directory and measured in a
subprocess with the same code below; "after" is this checkout, measured in-process. Rows (the table of the dashboard
issue, turbine at 11.4 m/s, rpm and pitch from the schedule, one BLAS thread):

- isotropic, Coleman; shear 0.3, Coleman (approximate);
- shear 0.3, Floquet (exact): before = build + the automatic step count, after = ``model.modes()``
  (the turbine's step count); 500 kg ice + gravity + tilt, Floquet;
- the isotropic reference of the shear point (what the page overlays), Floquet;
- shear 0.3, Hill with 12 harmonics;
- the CLI's 11-point Floquet Campbell sweep along the schedule with 2 worker processes (wall
  time of the whole command: start-up, imports and workers included), and its start-up alone
  (a process that imports the command and builds the sweep's template model);
- the phases of the shear point (structure, aerodynamic model, single-azimuth and periodic
  steady state, linearisation, Floquet with labels), CPU seconds, fresh and structure reused.

Every point is built from scratch (a fresh model; the process-wide structure caches of the new
engine are cleared too, row "fresh"), and, for the new engine, also with the structure reused
(row "structure reused": what a change of shear, yaw or wind-independent parameters costs).
Times are best of ``--repeat`` in wall and CPU seconds (the CPU time is steadier on a loaded
machine). Accuracy: eigenvalues of the modes the page shows (all but the aero lag modes) against
the same engine's exact result, classical Floquet with 1024 steps, max relative difference (the
model's physics changed since the first baseline, so the engines are compared on time only).

Run: ``.venv/bin/python benchmarks/bench_turbine_point.py [--repeat N] [--baseline COMMIT]
[--previous COMMIT]``.

``--sweep-only [--sweep-baseline COMMIT_OR_DIRECTORY]``: only the CLI sweep and its start-up, the
baseline engine (default: the commit before the multi-blade Floquet sweep work; or an engine tree,
e.g. this checkout with some commits reverted) and this checkout
alternating, ``--sweep-repeat`` runs each with the BLAS thread variables set to 1 and without them
(the default environment, as a user runs the command), best and median with the load average of
every run, and the CPU seconds of each point of the sweep (one process, warm, the point's own
structure) with its Floquet steps.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "4aed2ab"
PREVIOUS = "4ce5383"
#: rotor speed of the 11.4 m/s rows (NREL 5-MW schedule: 11.964 rpm), rad/s
OMEGA = 11.96398 * np.pi / 30
STARTUP = ("import importlib.util\n"
           "for name in ('engine.cli.main', 'engine.cli.campbell', 'engine.sweep.campbell'):\n"
           "    if importlib.util.find_spec(name):\n"
           "        importlib.import_module(name)\n"
           "from engine.models.turbine.model import TurbineModel\n"
           "TurbineModel(shear_exponent=0.3)\n")
SWEEP = ["-m", "engine", "campbell", "--model", "turbine", "--wind-speeds", "4:24:11", "--shear-exponent", "0.3",
         "--method", "floquet", "--workers", "2", "--json"]
CASES = {"isotropic": {"shear_exponent": 0.0, "gravity": False, "tilt": False},
         "shear": {"shear_exponent": 0.3},
         "ice": {"ice_mass": 500.0, "gravity": True, "tilt": True}}


def _best(fun, repeat):
    wall, cpu, out = np.inf, np.inf, None
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        out = fun()
        wall, cpu = min(wall, time.perf_counter() - w), min(cpu, time.process_time() - c)
    return {"wall": wall, "cpu": cpu}, out


def _clear_caches():
    """Forget what the new engine keeps per process (structures, section kinematics)."""
    import engine.models.turbine.aeroelastic as ae
    import engine.models.turbine.model as tm
    for f in (getattr(tm, "_structure", None), getattr(ae, "_section_kinematics", None)):
        if f is not None:
            f.cache_clear()


def _shown(result):
    """Eigenvalues of the modes the page shows (not the aero lag modes, whatever their detail)."""
    return [[m.eigenvalue.real, m.eigenvalue.imag] for m in result.modes if not m.label.startswith("aero lag")]


def _compact(result):
    """The result as the page keeps it (spectra up to |j| <= 8), where the engine has that."""
    return result.compact(8) if hasattr(result, "compact") else result


def phases(repeat: int, fresh: bool) -> dict | None:
    """CPU seconds of the phases of the shear point (best of ``repeat`` per phase), or None for an
    engine without the model's own ``modes`` (the first baseline)."""
    from engine.models.turbine.model import TurbineModel
    from engine.models.turbine.steady_state import isotropic_steady_state, periodic_steady_state
    base = TurbineModel.operating_point(11.4, **CASES["shear"])
    if not hasattr(base, "modes"):
        return None
    base.modes()
    best = {}
    for _ in range(repeat):
        if fresh:
            _clear_caches()
        m = dataclasses.replace(base)
        times = {}

        def timed(name, fun):
            c = time.process_time()
            out = fun()
            times[name] = time.process_time() - c
            return out

        timed("structure", lambda: m.structure)
        am = timed("aerodynamic model (BEM, section kinematics)", lambda: m.aeroelastic)
        start = timed("single-azimuth steady state", lambda: isotropic_steady_state(am))
        m.__dict__["steady_state"] = timed("periodic steady state", lambda: periodic_steady_state(
            am, n_intervals=m.n_intervals, initial=start))
        timed("linearisation", m.system)
        timed("Floquet, labels, spectra", lambda: _compact(m.modes("floquet")))
        times["total"] = sum(times.values())
        best = {k: min(best.get(k, np.inf), v) for k, v in times.items()}
    return best


def measure(repeat: int, new: bool) -> dict:
    """The rows of one engine (module docstring); runs in the process of that engine."""
    from engine.methods.registry import analyze
    from engine.models.turbine.model import TurbineModel

    models = {k: TurbineModel.operating_point(11.4, **v) for k, v in CASES.items()}
    for m in models.values():
        m.system()  # warm the per-process data (turbine files, beam modes, polars)
    rows, eig = {}, {}

    def point(model, method, **options):
        def run():
            _clear_caches()
            m = dataclasses.replace(model)
            if new:
                return m.modes(method, **options)
            return analyze(m.system(), method=method, **options) if method != "coleman" else m.modes(method)
        return run

    def reused(model, method):
        return lambda: dataclasses.replace(model).modes(method)

    for name, method in (("isotropic", "coleman"), ("shear", "coleman"), ("shear", "floquet"), ("ice", "floquet")):
        rows[f"{name}, {method}"], res = _best(point(models[name], method), repeat)
        if new:
            rows[f"{name}, {method}, structure reused"], res = _best(reused(models[name], method), repeat)
        if method == "floquet":
            eig[name] = _shown(res)
            if new:
                rows[f"{name}, {method}"]["n_steps"] = res.diagnostics.n_steps
    iso = models["shear"].isotropic_reference()
    rows["isotropic reference of the shear point, floquet"], res = _best(point(iso, "floquet"), repeat)
    eig["reference"] = _shown(res)
    rows["shear, hill (12 harmonics)"], res = _best(point(models["shear"], "hill"), 1)
    eig["hill"] = _shown(res)
    # the exact reference of the accuracy columns, in each engine's own physics (the model was
    # corrected since the first baseline, so its eigenvalues are not the reference of the new engine's)
    for name, m in (("shear", models["shear"]), ("ice", models["ice"]), ("reference", iso)):
        eig[f"{name}/1024"] = _shown(analyze(m.system(), method="floquet", n_steps=1024))
    return {"rows": rows, "eigenvalues": eig,
            "phases": {"fresh": phases(max(repeat, 3), True), "reused": phases(max(repeat, 3), False)}}


#: the BLAS thread variables: set to 1 for a measurement, or removed ("default": as a user runs it)
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _env(pythonpath: str, one_thread: bool = True) -> dict:
    """The environment of a measured subprocess of the engine at ``pythonpath``: with
    ``one_thread`` the BLAS thread variables are 1, else they are removed (BLAS then starts a thread
    per core in every process, unless the engine limits it)."""
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    env["PYTHONPATH"] = pythonpath
    if one_thread:
        env.update({k: "1" for k in THREAD_VARIABLES})
    return env


def sweep(pythonpath: str, repeat: int, one_thread: bool = True) -> dict:
    """Wall and CPU (this process's children) seconds of the CLI sweep, best of ``repeat``, in the
    environment of :func:`_env`."""
    env = _env(pythonpath, one_thread)
    best = {"wall": np.inf, "cpu": np.inf}
    for _ in range(repeat):
        c0 = os.times()
        w0 = time.perf_counter()
        out = subprocess.run([sys.executable, *SWEEP], env=env, capture_output=True, text=True, cwd=pythonpath)
        wall = time.perf_counter() - w0
        c1 = os.times()
        if out.returncode != 0:
            raise RuntimeError(out.stderr)
        best = {"wall": min(best["wall"], wall),
                "cpu": min(best["cpu"], (c1.children_user - c0.children_user)
                           + (c1.children_system - c0.children_system))}
    return best


def startup(pythonpath: str, repeat: int) -> dict:
    """Wall and CPU seconds of a process that imports the campbell command and builds its template
    model (what the CLI does before the first point), best of ``repeat``."""
    env = _env(pythonpath)
    best = {"wall": np.inf, "cpu": np.inf}
    for _ in range(repeat):
        c0 = os.times()
        w0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", STARTUP], env=env, check=True, cwd=pythonpath)
        wall = time.perf_counter() - w0
        c1 = os.times()
        best = {"wall": min(best["wall"], wall),
                "cpu": min(best["cpu"], (c1.children_user - c0.children_user)
                           + (c1.children_system - c0.children_system))}
    return best


SWEEP_BASELINE = "791d069"


def sweep_points(repeat: int) -> list:
    """CPU seconds (best of ``repeat``) and Floquet steps of every point of the CLI sweep, in one
    warm process (each point builds its own structure: its rotor speed and pitch differ)."""
    from engine.models.turbine.model import TurbineModel
    from engine.sweep.points import ModelPoint
    point = ModelPoint(TurbineModel(shear_exponent=0.3), "wind_speed", "floquet", {}, 0)
    point(11.4)
    rows = []
    for v in np.linspace(4.0, 24.0, 11):
        best, steps = np.inf, None
        for rep in range(repeat):
            c = time.process_time()
            res = point(float(v) + 1e-9 * rep)  # a fresh model and structure every repetition
            best = min(best, time.process_time() - c)
            steps = res.diagnostics.n_steps
        rows.append({"wind_speed": float(v), "cpu": best, "n_steps": steps})
    return rows


def _points(pythonpath: str, repeat: int) -> list:
    """:func:`sweep_points` of the engine at ``pythonpath``, in a process with one BLAS thread."""
    env = _env(pythonpath)
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", "points", "--repeat",
                          str(repeat)], env=env, capture_output=True, text=True, cwd=pythonpath)
    if out.returncode != 0:
        raise RuntimeError(out.stderr)
    return json.loads(out.stdout)


def sweep_only(baseline: str, repeat: int) -> None:
    """The ``--sweep-only`` rows (module docstring)."""
    with tempfile.TemporaryDirectory() as tmp:
        if Path(baseline).is_dir():  # an engine tree (e.g. this checkout with some commits reverted)
            tmp = baseline
        else:
            archive = subprocess.run(["git", "-C", str(ROOT), "archive", baseline], capture_output=True, check=True)
            subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        envs = (("one BLAS thread", True), ("default environment", False))
        runs = {(name, env): [] for name in ("before", "after") for env, _ in envs}
        for _ in range(repeat):
            for env, one_thread in envs:
                for name, path in (("before", tmp), ("after", str(ROOT))):
                    load = os.getloadavg()[0]
                    runs[(name, env)].append(dict(sweep(path, 1, one_thread), load=load))
        start_up = {name: startup(path, repeat) for name, path in (("before", tmp), ("after", str(ROOT)))}
        points_before, points_after = (_points(path, repeat) for path in (tmp, str(ROOT)))
    print(f"CLI sweep ({' '.join(SWEEP[1:])}), baseline {baseline} vs this checkout, alternating; "
          f"wall / CPU (children) seconds, 1-minute load average before the run; BLAS thread variables "
          f"set to 1, or not set (the default environment)\n")
    print("| run | environment | before wall | before CPU | after wall | after CPU | load |")
    print("|---|---|---|---|---|---|---|")
    for env, _ in envs:
        for i, (b, a) in enumerate(zip(runs[("before", env)], runs[("after", env)])):
            print(f"| {i + 1} | {env} | {b['wall']:.2f} | {b['cpu']:.2f} | {a['wall']:.2f} | {a['cpu']:.2f} "
                  f"| {b['load']:.1f} / {a['load']:.1f} |")
    for env, _ in envs:
        for stat, fn in (("best", np.min), ("median", np.median)):
            b, a = ({x: float(fn([r[x] for r in runs[(name, env)]])) for x in ("wall", "cpu")}
                    for name in ("before", "after"))
            print(f"| {stat} | {env} | {b['wall']:.2f} | {b['cpu']:.2f} | {a['wall']:.2f} | {a['cpu']:.2f} | |")
    b, a = start_up["before"], start_up["after"]
    print(f"| start-up (best) | one BLAS thread | {b['wall']:.2f} | {b['cpu']:.2f} | {a['wall']:.2f} | "
          f"{a['cpu']:.2f} | |")
    print("\n| wind speed, m/s | before CPU, s | before steps | after CPU, s | after steps |")
    print("|---|---|---|---|---|")
    for b, a in zip(points_before, points_after):
        print(f"| {a['wind_speed']:.0f} | {b['cpu']:.3f} | {b['n_steps']} | {a['cpu']:.3f} | {a['n_steps']} |")
    print(f"| sum | {sum(b['cpu'] for b in points_before):.3f} | | {sum(a['cpu'] for a in points_after):.3f} | |")
    print("\n" + json.dumps({"baseline": baseline, "runs": {f"{k[0]}, {k[1]}": v for k, v in runs.items()},
                             "startup": start_up, "points_before": points_before, "points_after": points_after},
                            default=float))


def _rel(a, b, omega: float = OMEGA):
    """Largest relative distance of an eigenvalue of ``a`` to the nearest one of ``b`` on the same
    multiplier (the imaginary difference taken modulo the rotor speed ``omega``, rad/s: the engines
    label, filter and identify their modes differently)."""
    a = np.array([complex(*x) for x in a])
    b = np.array([complex(*x) for x in b])
    if not a.size or not b.size:
        return float("nan")
    d = a[:, None] - b[None, :]
    d = d.real + 1j * ((d.imag + omega / 2) % omega - omega / 2)
    return float(np.max(np.min(np.abs(d), axis=1) / np.abs(a)))


def _engine(commit: str, repeat: int, sweep_repeat: int, tmp: str, mode: str = "old") -> tuple:
    """(rows, sweep, start-up) of the engine of ``commit``, extracted into ``tmp``; ``mode`` "old":
    the paths of the first baseline (and the exact references), "new": the model's own analyses."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit], capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
    env = _env(tmp)
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", mode, "--repeat",
                          str(repeat)], env=env, capture_output=True, text=True, cwd=tmp)
    if out.returncode != 0:
        raise RuntimeError(out.stderr)
    return json.loads(out.stdout), sweep(tmp, sweep_repeat), startup(tmp, sweep_repeat + 1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", default=BASELINE)
    ap.add_argument("--previous", default=PREVIOUS, help="a second, later baseline ('' for none)")
    ap.add_argument("--sweep-repeat", type=int, default=2)
    ap.add_argument("--sweep-only", action="store_true", help="only the CLI sweep, its start-up and its points")
    ap.add_argument("--sweep-baseline", default=SWEEP_BASELINE)
    ap.add_argument("--worker", choices=["old", "new", "points"], help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker == "points":
        print(json.dumps(sweep_points(args.repeat)))
        return
    if args.worker:
        print(json.dumps(measure(args.repeat, new=args.worker == "new")))
        return
    if args.sweep_only:
        sweep_only(args.sweep_baseline, args.sweep_repeat)
        return
    try:
        from threadpoolctl import threadpool_limits
        threadpool_limits(1)
    except ImportError:
        pass
    with tempfile.TemporaryDirectory() as tmp:
        before, sweep_before, start_before = _engine(args.baseline, args.repeat, args.sweep_repeat, tmp)
    prev = None
    if args.previous:
        with tempfile.TemporaryDirectory() as tmp:
            prev = _engine(args.previous, args.repeat, args.sweep_repeat, tmp, mode="new")
    sys.path.insert(0, str(ROOT))
    after = measure(args.repeat, new=True)
    sweep_after = sweep(str(ROOT), args.sweep_repeat)
    start_after = startup(str(ROOT), args.sweep_repeat + 1)
    ref, new_ref = before["eigenvalues"], after["eigenvalues"]
    acc = {"shear, floquet": _rel(new_ref["shear"], new_ref["shear/1024"]),
           "ice, floquet": _rel(new_ref["ice"], new_ref["ice/1024"]),
           "isotropic reference of the shear point, floquet": _rel(new_ref["reference"], new_ref["reference/1024"]),
           "shear, hill (12 harmonics)": _rel(new_ref["hill"], new_ref["shear/1024"])}
    acc_before = {"shear, floquet": _rel(ref["shear"], ref["shear/1024"]),
                  "ice, floquet": _rel(ref["ice"], ref["ice/1024"]),
                  "isotropic reference of the shear point, floquet": _rel(ref["reference"], ref["reference/1024"]),
                  "shear, hill (12 harmonics)": _rel(ref["hill"], ref["shear/1024"])}
    p_rows = prev[0]["rows"] if prev else {}
    fmt = (lambda x: "" if x is None else f"{x:.1e}")
    print(f"baseline {args.baseline}, previous {args.previous or '-'}; best of {args.repeat}; wall / CPU seconds; "
          f"accuracy: max relative eigenvalue difference of the shown modes against the same engine's "
          f"classical Floquet with 1024 steps\n")
    print("| turbine at 11.4 m/s | before wall | before CPU | previous CPU | after wall | after CPU "
          "| ratio to before (CPU) | ratio to previous (CPU) | accuracy before | accuracy after |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    table = []
    for key, a in after["rows"].items():
        base_key = key.replace(", structure reused", "")
        b = before["rows"].get(base_key)
        if b is None:
            continue
        p = p_rows.get(key)
        label = key + (f" ({a['n_steps']} steps)" if a.get("n_steps") else "")
        if key != base_key:
            label += " (before: fresh)"
        ratio = b["cpu"] / a["cpu"]
        ratio_p = p["cpu"] / a["cpu"] if p else None
        ab, aa = acc_before.get(base_key), acc.get(base_key)
        print(f"| {label} | {b['wall']:.3f} | {b['cpu']:.3f} | {p['cpu'] if p else float('nan'):.3f} "
              f"| {a['wall']:.3f} | {a['cpu']:.3f} | {ratio:.1f}x | "
              f"{'' if ratio_p is None else f'{ratio_p:.2f}x'} | {fmt(ab)} | {fmt(aa)} |")
        table.append({"row": label, "before": b, "previous": p, "after": a, "ratio_cpu": ratio,
                      "ratio_cpu_previous": ratio_p, "accuracy_before": ab, "accuracy_after": aa})
    sweeps = [("CLI sweep, 11 points, Floquet, --workers 2", sweep_before, prev[1] if prev else None, sweep_after),
              ("CLI start-up (imports, template model)", start_before, prev[2] if prev else None, start_after)]
    for label, b, p, a in sweeps:
        ratio_p = "" if p is None else f"{p['cpu'] / a['cpu']:.2f}x"
        print(f"| {label} | {b['wall']:.2f} | {b['cpu']:.2f} | {p['cpu'] if p else float('nan'):.2f} "
              f"| {a['wall']:.2f} | {a['cpu']:.2f} | {b['cpu'] / a['cpu']:.1f}x | {ratio_p} | | |")
        table.append({"row": label, "before": b, "previous": p, "after": a})
    ph_prev = prev[0].get("phases") if prev else None
    for mode in ("fresh", "reused"):
        ph = after["phases"][mode]
        pp = (ph_prev or {}).get(mode) or {}
        print(f"\nphases of the shear point, {mode} (CPU ms, best of {max(args.repeat, 3)})\n")
        print("| phase | previous | after | ratio |")
        print("|---|---|---|---|")
        for k, v in ph.items():
            pv = pp.get(k)
            print(f"| {k} | {'' if pv is None else f'{pv * 1e3:.1f}'} | {v * 1e3:.1f} "
                  f"| {'' if pv is None else f'{pv / v:.2f}x'} |")
    print("\n" + json.dumps({"baseline": args.baseline, "previous": args.previous, "rows": table,
                             "phases": after["phases"], "phases_previous": ph_prev}, default=float))


if __name__ == "__main__":
    main()
