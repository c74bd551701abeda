"""Benchmark of the System identification tab: time from Run to results, as ratios
against the bare engine call measured in the same run.

Stages of one Run of the standard case (linear edgewise model, pfa-cpp, rank 8, the whole
16-revolution free decay, 1-revolution moving windows, stabilisation ranks 2..20):

1. ``engine.sysid.edgewise_study(...)`` called directly (cold: simulation included): the baseline.
2. ``app.sysid_state.compute_study`` cold (the tab's computation: the study plus its rank checks)
   and warm (simulation cached: a re-run after changing rank, method, window or noise).
3. ``app.sysid_view.render_figures``: HoloViews elements to Bokeh figures (worker thread).
4. ``SysIdView._refresh_results``: swapping the figures and the table into the page (event loop).

The browser part (transfer and drawing) is measured by tests/app/test_sysid_browser.py (printed
with ``-s``). Run: ``.venv/bin/python benchmarks/bench_sysid_app.py``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from timing import best_of  # noqa: E402

from engine.sysid import edgewise_study  # noqa: E402
from app.sysid_state import SysIdState, clear_simulation_cache, compute_study  # noqa: E402
from app.sysid_view import SysIdView, render_figures  # noqa: E402


def main():
    settings = SysIdState().settings
    t_engine, _ = best_of(lambda: edgewise_study(window_revolutions=1.0))
    t_cold, out = best_of(lambda: compute_study(settings), before=clear_simulation_cache)
    assert out.error == "" and not out.cached_simulation
    t_warm, out = best_of(lambda: compute_study(settings))
    assert out.cached_simulation
    study = out.study
    t_render, figs = best_of(lambda: render_figures(study))
    view = SysIdView()
    view.state.rendered, view.state.study = figs, study  # as the worker would deliver them
    t_refresh, _ = best_of(view._refresh_results)
    total = t_cold + t_render + t_refresh
    rows = {
        "engine edgewise_study (cold, baseline)": (t_engine, 1.0),
        "tab computation, cold": (t_cold, t_cold / t_engine),
        "tab computation, simulation cached": (t_warm, t_warm / t_engine),
        "render figures (worker thread)": (t_render, t_render / t_engine),
        "swap into the page (event loop)": (t_refresh, t_refresh / t_engine),
        "Run to results on the server, cold": (total, total / t_engine),
    }
    for name, (t, ratio) in rows.items():
        print(f"{name:42s} {t:7.3f} s   x{ratio:5.2f}")
    print(json.dumps({k: round(v[0], 4) for k, v in rows.items()}))


if __name__ == "__main__":
    main()
