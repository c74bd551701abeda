"""Benchmark of the dashboard: slider change to updated views, and Campbell sweep times.

1. Server side (no browser): a rotor-speed change on :class:`app.state.AppState` with a
   :class:`app.views.Dashboard` attached, until the mode table, Campbell/damping/spectrum data and
   the animation frames are updated (cold cache: every value new). Baseline in the same run: the
   bare engine call ``analyze(model.system(Omega), method)`` at the same points; the ratio is the
   dashboard's overhead.
2. Campbell sweeps (cold cache) per model and method, against a plain loop of ``analyze`` calls
   without tracking.
3. ``--browser``: the served app in headless Chromium: key press on the rotor-speed slider to the
   changed mode table, median of N presses (includes the websocket round trip and rendering).

Run: ``.venv/bin/python benchmarks/bench_app.py [--points 25] [--browser]``; prints a table and JSON.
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

from app.models import MODEL_REGISTRY, RPM  # noqa: E402
from app.state import AppState, clear_caches, compute_sweep  # noqa: E402
from app.views import Dashboard  # noqa: E402
from engine.analysis import analyze  # noqa: E402

METHODS = ("coleman", "floquet", "implicit-floquet", "hill")


def slider_latency(model: str, method: str, n: int = 8):
    """Median seconds from a rotor-speed change to updated views (server side) and of the bare
    engine analysis at the same speeds."""
    state = AppState(model=model, method=method, sweep_points=3, autorun=False)
    Dashboard(state)
    state.request_point()
    rpms = np.linspace(8.0, 16.0, n) + 0.0137  # values never seen before (cold cache)
    app_t, eng_t = [], []
    entry = MODEL_REGISTRY[model]
    factory = entry.factory(state.settings)
    for rpm in rpms:
        clear_caches()
        t0 = time.perf_counter()
        state.rotor_speed_rpm = float(rpm)
        app_t.append(time.perf_counter() - t0)
        assert state.point_error == "", state.point_error
        t0 = time.perf_counter()
        analyze(factory(float(rpm) * RPM), method=method)
        eng_t.append(time.perf_counter() - t0)
    return statistics.median(app_t), statistics.median(eng_t)


def sweep_time(model: str, method: str, points: int, settings=None):
    entry = MODEL_REGISTRY[model]
    state = AppState(model=model, autorun=False)
    settings = settings if settings is not None else state.settings
    clear_caches()
    t0 = time.perf_counter()
    out = compute_sweep(model, method, settings, 1.0, 30.0, points)
    t_app = time.perf_counter() - t0
    assert out.error == "", out.error
    factory = entry.factory(settings)
    speeds = np.linspace(max(1.0, entry.min_rpm), 30.0, points) * RPM
    t0 = time.perf_counter()
    for om in speeds:
        analyze(factory(om), method=method)
    t_base = time.perf_counter() - t0
    if entry.isotropic_settings(settings) is not None:
        t_base *= 2  # the app also sweeps the isotropic reference
    return t_app, t_base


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
            handle = page.locator(".noUi-handle").first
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
    ap.add_argument("--points", type=int, default=25, help="sweep points")
    ap.add_argument("--browser", action="store_true", help="also measure in headless Chromium")
    args = ap.parse_args()
    pn.extension("tabulator")
    out = {"slider": {}, "sweep": {}}
    print("slider change -> updated views (server side, median, cold cache)")
    print(f"{'model':10s} {'method':17s} {'app ms':>8s} {'engine ms':>10s} {'ratio':>6s}")
    for model in MODEL_REGISTRY:
        for method in METHODS:
            app_s, eng_s = slider_latency(model, method)
            out["slider"][f"{model}/{method}"] = {"app_ms": 1000 * app_s, "engine_ms": 1000 * eng_s,
                                                 "ratio": app_s / eng_s}
            print(f"{model:10s} {method:17s} {1000 * app_s:8.1f} {1000 * eng_s:10.1f} {app_s / eng_s:6.2f}")
    print(f"\nCampbell sweep, {args.points} points (cold cache); baseline: analyze() loop without tracking")
    print(f"{'case':32s} {'app s':>7s} {'loop s':>7s} {'ratio':>6s}")
    cases = [(m, meth, None, m) for m in MODEL_REGISTRY for meth in METHODS]
    aniso = {"stiffness_factor_1": 1.1, "stiffness_factor_2": 0.95, "stiffness_factor_3": 0.95}
    cases += [("flapwise", meth, aniso, "flapwise anisotropic") for meth in ("floquet", "coleman")]
    for model, method, settings, name in cases:
        t_app, t_base = sweep_time(model, method, args.points, settings)
        key = f"{name}/{method}"
        out["sweep"][key] = {"app_s": t_app, "loop_s": t_base, "ratio": t_app / t_base}
        print(f"{key:32s} {t_app:7.2f} {t_base:7.2f} {t_app / t_base:6.2f}")
    if args.browser:
        load, lat = browser_latency()
        out["browser"] = {"page_load_s": load, "key_to_table_ms": 1000 * lat}
        print(f"\nbrowser: page load to mode table {load:.2f} s; slider key press to updated table "
              f"{1000 * lat:.0f} ms (median)")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
