"""Engine speed of one turbine operating point and of a turbine Campbell sweep, before and after,
in the same run.

"Before" is the engine of a baseline commit (default: the commit before the point-speed work),
extracted with ``git archive`` into a temporary directory and measured in a subprocess with the
same code below; "after" is this checkout, measured in-process. Rows (the table of the dashboard
issue, turbine at 11.4 m/s, rpm and pitch from the schedule, one BLAS thread):

- isotropic, Coleman; shear 0.3, Coleman (approximate);
- shear 0.3, Floquet (exact): before = build + the automatic step count, after = ``model.modes()``
  (the turbine's step count); 500 kg ice + gravity + tilt, Floquet;
- the isotropic reference of the shear point (what the page overlays), Floquet;
- shear 0.3, Hill with 12 harmonics;
- the CLI's 11-point Floquet Campbell sweep along the schedule with 2 worker processes (wall
  time of the whole command: start-up, imports and workers included).

Every point is built from scratch (a fresh model; the process-wide structure caches of the new
engine are cleared too, row "fresh"), and, for the new engine, also with the structure reused
(row "structure reused": what a change of shear, yaw or wind-independent parameters costs).
Times are best of ``--repeat`` in wall and CPU seconds (the CPU time is steadier on a loaded
machine). Accuracy: eigenvalues of the modes the page shows (all but the aero lag modes) against
the baseline's exact result, Floquet with 1024 steps, max relative difference.

Run: ``.venv/bin/python benchmarks/bench_turbine_point.py [--repeat N] [--baseline COMMIT]``.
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
    return [[m.eigenvalue.real, m.eigenvalue.imag] for m in result.modes if m.label != "aero lag"]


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
    if not new:  # the exact reference of the accuracy columns
        for name, m in (("shear", models["shear"]), ("ice", models["ice"]), ("reference", iso)):
            eig[f"{name}/1024"] = _shown(analyze(m.system(), method="floquet", n_steps=1024))
    return {"rows": rows, "eigenvalues": eig}


def sweep(pythonpath: str, repeat: int) -> dict:
    """Wall and CPU (this process's children) seconds of the CLI sweep, best of ``repeat``."""
    env = dict(os.environ, PYTHONPATH=pythonpath, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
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


def _rel(a, b):
    a = np.array([complex(*x) for x in a])
    b = np.array([complex(*x) for x in b])
    if a.shape != b.shape:
        return float("nan")
    return float(np.max(np.abs(a - b) / np.abs(b)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", default=BASELINE)
    ap.add_argument("--sweep-repeat", type=int, default=2)
    ap.add_argument("--worker", choices=["old"], help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(measure(args.repeat, new=False)))
        return
    try:
        from threadpoolctl import threadpool_limits
        threadpool_limits(1)
    except ImportError:
        pass
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.baseline], capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        env = dict(os.environ, PYTHONPATH=tmp, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
        old = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", "old", "--repeat",
                              str(args.repeat)], env=env, capture_output=True, text=True, cwd=tmp)
        if old.returncode != 0:
            raise RuntimeError(old.stderr)
        before = json.loads(old.stdout)
        sweep_before = sweep(tmp, args.sweep_repeat)
    sys.path.insert(0, str(ROOT))
    after = measure(args.repeat, new=True)
    sweep_after = sweep(str(ROOT), args.sweep_repeat)
    ref = before["eigenvalues"]
    acc = {"shear, floquet": _rel(after["eigenvalues"]["shear"], ref["shear/1024"]),
           "ice, floquet": _rel(after["eigenvalues"]["ice"], ref["ice/1024"]),
           "isotropic reference of the shear point, floquet": _rel(after["eigenvalues"]["reference"],
                                                                   ref["reference/1024"]),
           "shear, hill (12 harmonics)": _rel(after["eigenvalues"]["hill"], ref["shear/1024"])}
    acc_before = {"shear, floquet": _rel(ref["shear"], ref["shear/1024"]),
                  "ice, floquet": _rel(ref["ice"], ref["ice/1024"]),
                  "isotropic reference of the shear point, floquet": _rel(ref["reference"], ref["reference/1024"]),
                  "shear, hill (12 harmonics)": _rel(ref["hill"], ref["shear/1024"])}
    print(f"baseline {args.baseline}; best of {args.repeat}; wall / CPU seconds; accuracy: max relative "
          f"eigenvalue difference of the shown modes against the baseline's Floquet with 1024 steps\n")
    print("| turbine at 11.4 m/s | before wall | before CPU | after wall | after CPU | ratio (CPU) "
          "| accuracy before | accuracy after |")
    print("|---|---|---|---|---|---|---|---|")
    table = []
    for key, a in after["rows"].items():
        base_key = key.replace(", structure reused", "")
        b = before["rows"].get(base_key)
        if b is None:
            continue
        label = key + (f" ({a['n_steps']} steps)" if a.get("n_steps") else "")
        if key != base_key:
            label += " (before: fresh)"
        ratio = b["cpu"] / a["cpu"]
        ab, aa = acc_before.get(base_key), acc.get(base_key)
        fmt = (lambda x: "" if x is None else f"{x:.1e}")
        print(f"| {label} | {b['wall']:.3f} | {b['cpu']:.3f} | {a['wall']:.3f} | {a['cpu']:.3f} | {ratio:.1f}x "
              f"| {fmt(ab)} | {fmt(aa)} |")
        table.append({"row": label, "before": b, "after": a, "ratio_cpu": ratio, "accuracy_before": ab,
                      "accuracy_after": aa})
    print(f"| CLI sweep, 11 points, Floquet, --workers 2 | {sweep_before['wall']:.2f} "
          f"| {sweep_before['cpu']:.2f} | {sweep_after['wall']:.2f} | {sweep_after['cpu']:.2f} "
          f"| {sweep_before['cpu'] / sweep_after['cpu']:.1f}x | | |")
    table.append({"row": "CLI sweep", "before": sweep_before, "after": sweep_after})
    print("\n" + json.dumps({"baseline": args.baseline, "rows": table}, default=float))


if __name__ == "__main__":
    main()
