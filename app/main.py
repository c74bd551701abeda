"""Entry point: ``panel serve app/main.py`` (one :class:`app.views.Dashboard` per browser session).

Each session gets its own :class:`app.state.AppState` with a :class:`app.runners.ProcessRunner`:
single points and the points of Campbell sweeps run in the server's worker processes
(:mod:`app.pool`, :mod:`app.scheduler`: shared by all sessions, round-robin between them, single
points first; ``ROTORMODES_WORKERS=0`` runs them in the session's threads instead), and newer
requests cancel older ones. Settings are synchronised with the page URL (shareable links), which
is written once a change has settled (:func:`app.url_sync.write_when_settled`).
"""
import os
import sys

import panel as pn

if __package__ in (None, ""):  # `panel serve app/main.py` runs this file as a script
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from app.curdoc_guard import install as install_curdoc_guard  # noqa: E402
from app.page_order import install as install_page_order  # noqa: E402
from app.pool import sweep_in_flight  # noqa: E402
from app.session import is_served, serve_stylesheets_locally, session_runner, sweep_executor  # noqa: E402
from app.state import AppState  # noqa: E402
from app.url_sync import sync_url, write_when_settled  # noqa: E402
from app.views import Dashboard  # noqa: E402

install_curdoc_guard()
install_page_order()
# sliders change their setting when released (or per arrow key press), not at every drag step
pn.extension("tabulator", notifications=False, sizing_mode="stretch_width", throttled=True)


def create_app():
    served = is_served()
    serve_stylesheets_locally(pn.state.curdoc)
    runner = session_runner()
    # served: sweep points in the worker processes, one more in flight than there are processes for them
    state = AppState(runner=runner, autorun=False, sweep_executor=sweep_executor(runner),
                     sweep_in_flight=sweep_in_flight())
    if served and pn.state.location is not None:
        doc = pn.state.curdoc
        write_when_settled(pn.state.location, lambda write, s: doc.add_timeout_callback(write, int(1000 * s)))
        sync_url(pn.state.location, state)
        pn.state.on_session_destroyed(lambda ctx: state.shutdown())
    dashboard = Dashboard(state)
    state.request_point()
    state.request_sweep()
    return dashboard


from app.map_view import MapView  # noqa: E402
from app.response_view import ResponseView  # noqa: E402
from app.sysid_view import SysIdView  # noqa: E402
from app.lessons_view import LessonsView, connect_tabs, link_notes, lessons_page, synced_view  # noqa: E402

# the frequency-response, identification, map and lessons tabs are only built when they are first opened
dashboard = create_app()
lessons = lessons_page(dashboard.state, served=is_served())
tabs = pn.Tabs(("Modal analysis", dashboard),
        ("Frequency response", pn.param.ParamFunction(lambda: synced_view(ResponseView(dashboard.state, autorun=False),
                                                                          "response", lessons),
                                                      lazy=True, sizing_mode="stretch_width")),
        ("System identification", pn.param.ParamFunction(lambda: synced_view(SysIdView(), "identification", lessons),
                                                         lazy=True, sizing_mode="stretch_width")),
        ("Stability map", pn.param.ParamFunction(lambda: synced_view(MapView(dashboard.state), "map", lessons),
                                                 lazy=True, sizing_mode="stretch_width")),
        ("Lessons", pn.param.ParamFunction(lambda: LessonsView(lessons), lazy=True, sizing_mode="stretch_width")),
        dynamic=True, sizing_mode="stretch_width")
connect_tabs(tabs, lessons)  # the URL's view opens its tab (a lesson's link)
if is_served() and pn.state.location is not None:
    # link values the page could not apply, above the tabs (app.url_sync)
    pn.Column(link_notes(pn.state.location), tabs, sizing_mode="stretch_width").servable(title="Rotor modes dashboard")
else:
    tabs.servable(title="Rotor modes dashboard")
