"""Benchmark of the dashboard: slider change to updated views, and Campbell sweep times.

1. Server side (no browser): a rotor-speed change (reference models) or wind-speed change (the
   aeroelastic turbine, rotor speed and pitch from the schedule; also with shear, which adds the
   periodic steady state and the isotropic reference) on :class:`app.state.AppState` with a
   :class:`app.views.Dashboard` attached, until the mode table, Campbell/damping/spectrum data, the
   steady loads and the animation frames are updated (cold cache: every value new). Baseline in the
   same run: the bare engine call (``analyze(system, method)``) at the same points; the ratio is the
   dashboard's overhead.
2. Campbell sweeps (cold cache) per model and method, against a plain loop over the same point
   function without tracking; the turbine along its schedule (Coleman, Floquet) and versus rotor
   speed, and once on the shared process pool of :mod:`app.pool`.
3. ``--browser``: the served app in headless Chromium: key press on the wind-speed slider of the
   default turbine to the changed mode table, median of N presses (websocket round trip, rendering).

Run: ``.venv/bin/python benchmarks/bench_app.py [--points 25] [--turbine-points 11] [--quick] [--browser]``;
prints a table and JSON. The machines are shared: compare ratios within one run.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import panel as pn  # noqa: E402

from app.jobs import model_sweep_plan  # noqa: E402
from app.state import AppState, clear_caches, compute_point, compute_sweep  # noqa: E402
from app.sweep import analyze_model  # noqa: E402
from app.views import Dashboard  # noqa: E402

METHODS = ("coleman", "floquet", "implicit-floquet", "hill")


def slider_latency(model: str, method: str, n: int = 8, control: str = "rotor_speed_rpm", values=None,
                   settings=None):
    """Median seconds from a control change to updated views (server side, cold cache) and of the
    bare engine analysis at the same values (``model.modes(method)`` or ``analyze(model.system())``)."""
    state = AppState(model=model, method=method, sweep_points=2, autorun=False, settings=settings)
    state.runner.submit = _no_sweep(state.runner.submit)
    Dashboard(state)
    state.request_point()
    values = values if values is not None else np.linspace(8.0, 16.0, n) + 0.0137  # never seen before
    app_t, eng_t = [], []
    for v in values:
        clear_caches()
        t0 = time.perf_counter()
        setattr(state.current, control, float(v))
        app_t.append(time.perf_counter() - t0)
        assert state.point_error == "", state.point_error
        engine_model = state.engine_model()
        t0 = time.perf_counter()
        analyze_model(engine_model, method)
        eng_t.append(time.perf_counter() - t0)
    return statistics.median(app_t), statistics.median(eng_t)


def _no_sweep(submit):
    """Runner submit that skips sweeps (slider latency only)."""
    def f(kind, *a, **k):
        if kind != "sweep":
            submit(kind, *a, **k)
    return f


def sweep_time(model: str, method: str, points: int, settings=None, axis=None, lo=1.0, hi=30.0, executor=None,
               in_flight=2):
    state = AppState(model=model, autorun=False, settings=settings)
    engine_model = state.engine_model()
    axis = axis or state.entry.sweep_axes[0].name
    clear_caches()
    t0 = time.perf_counter()
    out = compute_sweep(engine_model, method, axis, lo, hi, points, executor=executor, max_in_flight=in_flight)
    t_app = time.perf_counter() - t0
    assert out.error == "", out.error
    plan = model_sweep_plan(engine_model, axis, lo, hi, points, method)
    t0 = time.perf_counter()
    for x in plan.inputs:
        plan.point_fn(x)
    t_base = time.perf_counter() - t0
    if engine_model.isotropic_reference() is not None:
        t_base *= 2  # the app also sweeps the isotropic reference
    return t_app, t_base


def concurrent_latency(repeats: int = 2):
    """Median single-point latency (turbine, Coleman, cold) while two sessions run Floquet sweeps,
    with the sweeps in threads (no pool) or on the shared process pool; and the sweep times."""
    import threading
    import dataclasses
    from app.pool import shared_sweep_pool
    base = AppState(autorun=False).engine_model()
    compute_point(base, "coleman")
    pool = shared_sweep_pool()
    if pool is None:
        return None
    list(pool.map(abs, [1]))
    time.sleep(5)
    lat = {"idle": [], "threads": [], "pool": []}
    sweeps = {"threads": [], "pool": []}
    ws = 7.0
    for rep in range(repeats):
        for name, ex in (("idle", None), ("threads", None), ("pool", pool)):
            clear_caches()
            jobs = []
            if name != "idle":
                def sweep(extra, ex=ex, name=name):
                    t0 = time.perf_counter()
                    compute_sweep(dataclasses.replace(base, **extra), "floquet", "wind_speed", 6.0, 16.0, 3,
                                  executor=ex, max_in_flight=1, with_reference=False)
                    sweeps[name].append(time.perf_counter() - t0)
                jobs = [threading.Thread(target=sweep, args=(e,)) for e in ({}, {"ice_mass": 10.0 * rep + 1})]
                for j in jobs:
                    j.start()
                time.sleep(0.3)
            for _ in range(4):
                ws += 0.0131
                t0 = time.perf_counter()
                compute_point(dataclasses.replace(base, wind_speed=ws), "coleman")
                lat[name].append(time.perf_counter() - t0)
            for j in jobs:
                j.join()
    return ({k: statistics.median(v) for k, v in lat.items()}, {k: statistics.median(v) for k, v in sweeps.items()})


def browser_latency(presses: int = 10):
    """Median key press -> changed mode table in the served app (headless Chromium)."""
    import os
    import signal
    import socket
    import subprocess
    import urllib.request
    from playwright.sync_api import sync_playwright

    root = Path(__file__).resolve().parents[1]
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "panel", "serve", "app/main.py", "--address", "127.0.0.1",
                             "--port", str(port), f"--allow-websocket-origin=127.0.0.1:{port}", "--liveness"],
                            cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 60
        while True:
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/liveness", timeout=2)
                break
            except OSError:
                if time.time() > deadline:
                    raise
                time.sleep(0.3)
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True,
                                  args=["--headless", "--no-sandbox", "--disable-gpu"])
            page = b.new_page(viewport={"width": 1600, "height": 1300})
            t0 = time.time()
            page.goto(f"http://127.0.0.1:{port}/main")
            cells = page.locator(".tabulator-cell[tabulator-field='frequency (Hz)']")
            cells.first.wait_for(timeout=60000)
            load = time.time() - t0
            handle = page.locator(".noUi-handle").nth(0)  # the wind speed of the default turbine
            handle.focus()
            lat = []
            for _ in range(presses):
                before = cells.first.inner_text()
                t0 = time.perf_counter()
                handle.press("ArrowRight")
                while cells.first.inner_text() == before:
                    page.wait_for_timeout(5)
                lat.append(time.perf_counter() - t0)
                page.wait_for_timeout(100)
            b.close()
        return load, statistics.median(lat)
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=10)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", type=int, default=25, help="sweep points of the reference models")
    ap.add_argument("--turbine-points", type=int, default=11, help="sweep points of the turbine (4 to 24 m/s)")
    ap.add_argument("--quick", action="store_true", help="turbine only, Coleman and Floquet")
    ap.add_argument("--browser", action="store_true", help="also measure in headless Chromium")
    args = ap.parse_args()
    pn.extension("tabulator")
    out = {"slider": {}, "sweep": {}}
    print("control change -> updated views (server side, median, cold cache)")
    print(f"{'case':40s} {'app ms':>8s} {'engine ms':>10s} {'ratio':>6s}")
    cases = []
    if not args.quick:
        cases += [(m, meth, "rotor_speed_rpm", None, None, f"{m}/{meth}") for m in ("flapwise", "edgewise")
                  for meth in METHODS]
    ws = np.array([9.37, 10.53, 13.71, 15.29, 17.13])
    cases += [("turbine", meth, "wind_speed", ws, None, f"turbine wind speed/{meth}")
              for meth in ("coleman", "floquet")]
    cases += [("turbine", "coleman", "wind_speed", ws, {"shear_exponent": 0.2},
               "turbine shear 0.2 (+ isotropic ref)/coleman")]
    for model, method, control, values, settings, name in cases:
        n = 3 if method == "floquet" and model == "turbine" else 8
        app_s, eng_s = slider_latency(model, method, n=n, control=control,
                                      values=None if values is None else values[:n], settings=settings)
        out["slider"][name] = {"app_ms": 1000 * app_s, "engine_ms": 1000 * eng_s, "ratio": app_s / eng_s}
        print(f"{name:40s} {1000 * app_s:8.1f} {1000 * eng_s:10.1f} {app_s / eng_s:6.2f}")
    print("\nCampbell sweeps (cold cache); baseline: a loop over the same point function without tracking")
    print(f"{'case':44s} {'app s':>7s} {'loop s':>7s} {'ratio':>6s}")
    sweeps = []
    if not args.quick:
        sweeps += [(m, meth, None, None, 1.0, 30.0, args.points, f"{m}/{meth}") for m in ("flapwise", "edgewise")
                   for meth in METHODS]
        aniso = {"blade_stiffness_factors_1": 1.1, "blade_stiffness_factors_2": 0.95, "blade_stiffness_factors_3": 0.95}
        sweeps += [("flapwise", meth, aniso, None, 1.0, 30.0, args.points, f"flapwise anisotropic/{meth}")
                   for meth in ("floquet", "coleman")]
    tp = args.turbine_points
    sweeps += [("turbine", meth, None, "wind_speed", 4.0, 24.0, tp, f"turbine wind 4-24 m/s x{tp}/{meth}")
               for meth in ("coleman", "floquet")]
    sweeps += [("turbine", "coleman", None, "rotor_speed", 4.0, 14.0, tp, f"turbine rpm 4-14 x{tp}/coleman")]
    for model, method, settings, axis, lo, hi, pts, name in sweeps:
        t_app, t_base = sweep_time(model, method, pts, settings, axis, lo, hi)
        out["sweep"][name] = {"app_s": t_app, "loop_s": t_base, "ratio": t_app / t_base}
        print(f"{name:44s} {t_app:7.2f} {t_base:7.2f} {t_app / t_base:6.2f}")
    from app.pool import pool_workers, shared_sweep_pool
    pool = shared_sweep_pool()
    if pool is not None:
        list(pool.map(abs, range(pool_workers())))
        time.sleep(5)  # warm-up of the workers (engine import, turbine data)
        name = f"turbine wind x{tp}/coleman, pool of {pool_workers()}"
        t_app, t_base = sweep_time("turbine", "coleman", tp, None, "wind_speed", 4.0, 24.0, executor=pool,
                                   in_flight=pool_workers())
        out["sweep"][name] = {"app_s": t_app, "loop_s": t_base, "ratio": t_app / t_base}
        print(f"{name:44s} {t_app:7.2f} {t_base:7.2f} {t_app / t_base:6.2f}")
    conc = concurrent_latency()
    if conc is not None:
        lat, sw = conc
        out["concurrent"] = {"point_ms": {k: 1000 * v for k, v in lat.items()}, "sweep_s": sw}
        print("\nturbine point (Coleman) while two sessions sweep (Floquet, 3 points each): median "
              + ", ".join(f"{k} {1000 * v:.0f} ms" for k, v in lat.items())
              + "; sweep " + ", ".join(f"{k} {v:.1f} s" for k, v in sw.items()))
    if args.browser:
        load, lat = browser_latency()
        out["browser"] = {"page_load_s": load, "key_to_table_ms": 1000 * lat}
        print(f"\nbrowser (turbine, wind-speed slider): page load to mode table {load:.2f} s; key press to updated "
              f"table {1000 * lat:.0f} ms (median)")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
