"""The dashboard's zipped-deck upload (no browser): the deck becomes the session's turbine with its
own slider ranges and sweep axes, its computations are the engine's, a bad deck gives a message
naming the member file, line and field while the page keeps its turbine, the upload stays in its
session, and the page's file inputs carry their size limits for the browser."""
import io
import zipfile

import numpy as np
import pytest

from app.deck_upload import MAX_DECK_UPLOAD_BYTES, deck_model, parse_deck_upload
from app.models import DECK
from app.state import NO_DECK, AppState
from engine.core.validation import InputError
from engine.io import PACKAGE_DATA
from engine.models.turbine.model import TurbineModel

IEA = PACKAGE_DATA / "iea15mw"
ELASTODYN = "deck/IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile_ElastoDyn.dat"


def iea_files() -> dict:
    return {"deck/" + p.relative_to(IEA).as_posix(): p.read_bytes() for p in sorted(IEA.rglob("*")) if p.is_file()}


def zipped(files: dict) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return buf.getvalue()


def quiet_state(**params) -> AppState:
    s = AppState(autorun=False, **params)
    s.runner.submit = lambda *a, **k: None  # settings and models only, nothing computed
    return s


def test_uploaded_deck_is_the_session_s_turbine_with_its_own_ranges():
    s = quiet_state()
    assert s.model == "turbine"
    assert s.set_deck("iea.zip", zipped(iea_files())) is True
    assert s.model == DECK and s.deck_error == "" and s.deck.filename == "iea.zip"
    model = s.engine_model()
    assert model.turbine == s.deck.key and model.turbine.startswith("zip:")
    assert model.deck.definition.tip_radius == 120.97
    cur = s.current
    assert "turbine" not in cur.setting_names()
    assert cur.param["ice_mass"].bounds == (0.0, 70000.0) and cur.param["rpm"].bounds == (0.0, 20.0)
    # the schedule's wind speeds and the deck's rotor-speed range are the sweep axes
    assert s.entry.axis_names == ("wind_speed", "rotor_speed")
    assert s.entry.axis("wind_speed").default == (0.5, 25.0, 11)     # the schedule's first and last
    assert (s.sweep_axis, s.sweep_min, s.sweep_max) == ("wind_speed", 0.5, 25.0)
    assert "iea\\.zip\\: IEA\\-15\\-240\\-RWT\\-Monopile\\.fst" in s.entry.description  # as text
    assert "tower is clamped at its base height 15 m" in s.entry.description


def test_uploaded_deck_computes_the_engine_s_modes():
    s = AppState(autorun=False, method="coleman", sweep_points=2)
    assert s.set_deck("iea.zip", zipped(iea_files()))
    s.current.param.update(wind_speed=10.0, dynamic_stall=False)
    assert s.point_error == "", s.point_error
    ref = TurbineModel(turbine="iea15mw", wind_speed=10.0, gravity=False, tilt=False,
                       dynamic_stall=False).modes("coleman")
    np.testing.assert_allclose(sorted(m.frequency_hz for m in s.result.modes),
                               sorted(m.frequency_hz for m in ref.modes if m.label != "aero lag"), rtol=1e-12)


def test_a_bad_deck_names_member_line_and_field_and_the_page_keeps_its_turbine():
    s = quiet_state(model="turbine-iea15mw")
    files = iea_files()
    text = files[ELASTODYN].decode()
    files[ELASTODYN] = text.replace("120.97", "12O.97", 1).encode()
    line = next(i for i, t in enumerate(text.splitlines(), start=1) if "120.97" in t)
    assert s.set_deck("bad.zip", zipped(files)) is False
    assert s.deck_error == (f"Invalid input: IEA-15-240-RWT-Monopile_ElastoDyn.dat, line {line}: field TipRad: "
                            f"expected a number, got '12O.97'")
    assert s.model == "turbine-iea15mw" and s.deck is None
    # a good deck afterwards clears the message
    assert s.set_deck("iea.zip", zipped(iea_files()))
    assert s.deck_error == "" and s.model == DECK


@pytest.mark.parametrize("name, data, message", [
    ("deck.tar", b"x", r"deck\.tar: not a \.zip file"),
    ("deck.zip", b"", "the file is empty"),
    ("deck.zip", b"not a zip", r"deck\.zip: not a readable zip archive"),
    ("big.zip", b"0" * (MAX_DECK_UPLOAD_BYTES + 1), r"big\.zip is 10\.0 MB, larger than the limit of 10 MB"),
    ("../../x.zip", zipped({"../evil.fst": b"x"}), r"member '\.\./evil\.fst': '\.\.' in a file name"),
])
def test_refused_uploads(name, data, message):
    with pytest.raises(InputError, match=message):
        parse_deck_upload(name, data)


def test_a_second_upload_replaces_the_first_and_keeps_the_model():
    s = quiet_state()
    s.set_deck("iea.zip", zipped(iea_files()))
    first = s.current
    nocsv = {k: v for k, v in iea_files().items() if not k.endswith(".csv")}
    assert s.set_deck("nocsv.zip", zipped(nocsv))
    assert s.model == DECK and s.current is not first
    # without a schedule: rpm and pitch are set, the only sweep axis is the rotor speed
    assert s.entry.axis_names == ("rotor_speed",) and s.sweep_axis == "rotor_speed"
    m = s.engine_model()
    assert m.rpm == pytest.approx(7.56, abs=0.01) and m.pitch == 0.0
    assert "no operating schedule" in s.entry.description


def test_without_an_upload_the_deck_entry_asks_for_the_file():
    s = quiet_state(model=DECK)
    with pytest.raises(InputError, match="no turbine deck uploaded yet"):
        s.engine_model()
    s.request_point()
    s.request_sweep()
    assert s.point_error == "Invalid input: " + NO_DECK
    assert s.sweep_error == "" and s.campbell is None    # said once, not twice


def test_an_upload_stays_in_its_session():
    a, b = quiet_state(), quiet_state()
    a.set_deck("iea.zip", zipped(iea_files()))
    assert b.deck is None and b.current is b.models["turbine"]
    b.model = DECK
    with pytest.raises(InputError, match="no turbine deck uploaded yet"):
        b.engine_model()


def test_file_names_and_notes_reach_the_description_as_text():
    upload = parse_deck_upload("<img src=x onerror=alert(1)>.zip", zipped(iea_files()))
    text = deck_model(upload).description
    assert "<img" not in text and "&lt;img src\\=x onerror\\=alert\\(1\\)&gt;" in text


def test_the_page_s_file_inputs_carry_their_limits():
    from app.model_openfast import MAX_UPLOAD_FILE_BYTES, MAX_UPLOAD_FILES
    from app.upload_guard import MAX_SENDABLE_BYTES
    from app.views import Dashboard
    s = quiet_state()
    d = Dashboard(s)
    assert f"upload-max-file-{MAX_UPLOAD_FILE_BYTES}" in d.file_input.css_classes
    assert f"upload-max-total-{MAX_SENDABLE_BYTES}" in d.file_input.css_classes
    assert f"upload-max-count-{MAX_UPLOAD_FILES}" in d.file_input.css_classes
    assert f"upload-max-file-{MAX_DECK_UPLOAD_BYTES}" in d.deck_box.file_input.css_classes
    # base64 makes 4 bytes of 3: the largest sendable upload fits Bokeh's 20 MiB message
    assert MAX_SENDABLE_BYTES * 4 / 3 < 20 * 2 ** 20 - 2 ** 20
    # an upload in the page: the deck's own controls are shown
    s.set_deck("iea.zip", zipped(iea_files()))
    controls = d.model_controls[DECK]
    assert d.controls_box.objects == [controls.layout]
    assert (controls.widgets["ice_mass"].start, controls.widgets["ice_mass"].end) == (0.0, 70000.0)
    assert d.deck_box.summary.object.startswith("Loaded: iea\\.zip\\: IEA\\-15\\-240\\-RWT\\-Monopile\\.fst")


def test_the_deck_s_point_and_sweep_run_in_a_worker_process():
    """The jobs of an uploaded deck carry its archive: a worker process (which never saw the
    upload) computes the same modes as the server would."""
    import time

    from app.jobs import PointJob, SweepJob, clear_caches
    from app.runners import ProcessRunner
    from app.scheduler import Scheduler
    scheduler = Scheduler(1, max_queued=4, cancel_grace=0.3, warm_up=None)
    try:
        runner = ProcessRunner(scheduler, deliver=lambda cb: cb())
        s = quiet_state()
        s.set_deck("iea.zip", zipped(iea_files()))
        s.current.param.update(aero=False, rpm_scheduled=False, rpm=5.0, pitch_scheduled=False, pitch=0.0)
        model = s.engine_model()
        clear_caches()
        got = []
        runner.submit("point", PointJob(model, "coleman"), got.append)
        runner.submit("sweep", SweepJob(model, "coleman", "rotor_speed", 4.0, 6.0, 2, max_in_flight=1), got.append)
        deadline = time.monotonic() + 120
        while len(got) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        point, sweep = sorted(got, key=lambda o: type(o).__name__)
        assert point.error == "" and sweep.error == "", (point.error, sweep.error)
        ref = TurbineModel(turbine="iea15mw", aero=False, gravity=False, tilt=False, rpm=5.0,
                           pitch=0.0).modes("coleman")
        # the same modes to round-off: after some other tests in this process the last digits of
        # the two processes' results differ (about 3e-14 relative)
        np.testing.assert_allclose([m.frequency_hz for m in point.result.modes], [m.frequency_hz for m in ref.modes],
                                   rtol=1e-11)
        np.testing.assert_allclose(sweep.campbell.values, [4.0 * np.pi / 30, 6.0 * np.pi / 30])  # rad/s
        assert len(sweep.campbell.labels) == len(ref.modes)
        runner.shutdown()
    finally:
        scheduler.shutdown()


def test_the_model_menu_names_the_uploaded_deck():
    from app.views import Dashboard
    s = quiet_state()
    d = Dashboard(s)
    assert d.model_select.options["Your turbine: zipped OpenFAST deck (upload)"] == DECK
    s.set_deck("myturbine.zip", zipped(iea_files()))
    assert d.model_select.options["Your turbine: myturbine.zip"] == DECK and d.model_select.value == DECK
    assert list(d.model_select.options.values()) == list(s.model_titles().values())
    other = quiet_state()
    assert "Your turbine: zipped OpenFAST deck (upload)" in other.model_titles()   # per session


def test_the_report_names_the_uploaded_deck_as_text():
    from app.report import report_content, report_html
    s = quiet_state()
    hostile = '<img src=x onerror="alert(1)">.zip'
    assert s.set_deck(hostile, zipped(iea_files()))
    content = report_content(s)
    assert content.title == f"Modal analysis: Your turbine: {hostile}"
    settings = dict(content.settings)
    assert settings["Model"] == f"Your turbine: {hostile}" and "Wind speed (m/s)" in settings
    page = report_html(content)
    assert "<img" not in page and "&lt;img src=x onerror=&quot;alert(1)&quot;&gt;.zip" in page


def test_a_deck_without_aerodynamics_starts_structure_only():
    files = iea_files()
    main = "deck/IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile.fst"
    text = files[main].decode()
    assert "2                      CompAero" in text
    files[main] = text.replace("2                      CompAero", "0                      CompAero", 1).encode()
    s = quiet_state()
    assert s.set_deck("structure.zip", zipped(files)), s.deck_error
    assert s.deck.deck.has_aerodynamics is False and s.current.aero is False
    model = s.engine_model()
    assert model.aero is False and model.turbine == s.deck.key
    assert "no aerodynamics in the deck (CompAero = 0): structure only" in s.entry.description.replace("\\", "")
