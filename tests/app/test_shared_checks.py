"""One check in the engine, the same limit and message in the CLI and the dashboard.

Each bound of the frequency response and of the stability map is checked once, in the engine;
the CLI prints its message (``error: ...``, exit 2) and the dashboard shows it (``Invalid input:
...``). These tests give both interfaces the same bad input and compare the messages."""
import pytest

from app.response_jobs import ResponseJob
from app.response_state import ResponseState
from app.state import AppState
from engine.cli.main import main
from engine.methods.forced_response import MAX_HARMONICS
from engine.methods.frequency_response import MAX_FREQUENCIES
from engine.models.flapwise import FlapwiseModel

PREFIX = "Invalid input: "


def cli_error(capsys, *argv) -> str:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith("error: ")
    return err[len("error: "):].strip()


def app_response_error(f_min, f_max, n_points, n_harmonics=None) -> str:
    outcome = ResponseJob(FlapwiseModel(), ("tilt",), ("tilt",), f_min, f_max, n_points, n_harmonics)()
    assert outcome.result is None and outcome.error.startswith(PREFIX), outcome.error
    return outcome.error[len(PREFIX):]


def response_cli(capsys, frequencies, *extra) -> str:
    return cli_error(capsys, "response", "--model", "flapwise", "--input", "tilt", "--output", "tilt",
                     f"--frequencies={frequencies}", *extra, "--json")


@pytest.mark.parametrize("lo, hi, n, message", [
    (0.2, 2.0, MAX_FREQUENCIES + 1, f"frequencies: give 1 to {MAX_FREQUENCIES} excitation frequencies, got "
                                    f"{MAX_FREQUENCIES + 1}"),
    (0.2, 2.0, 0, f"frequencies: give 1 to {MAX_FREQUENCIES} excitation frequencies, got 0"),
    (-1.0, 2.0, 10, "frequencies must be finite and >= 0 Hz, got -1 to 2 Hz"),
    (2.0, 1.0, 10, "frequencies: the range needs from < to (from = to for a single frequency), got 2 to 1 Hz"),
    (1.0, 1.0, 10, "frequencies: the range needs from < to (from = to for a single frequency), got 1 to 1 Hz"),
])
def test_frequency_range_same_limit_and_message(capsys, lo, hi, n, message):
    assert response_cli(capsys, f"{lo:g}:{hi:g}:{n}") == message
    assert app_response_error(lo, hi, n) == message


def test_the_page_offers_the_engine_frequency_count_and_harmonics_bounds():
    s = ResponseState(AppState(model="flapwise", autorun=False))
    assert s.param.n_points.bounds == (1, MAX_FREQUENCIES)
    assert s.param.n_harmonics.bounds == (0, MAX_HARMONICS)
    s.f_min, s.f_max = 2.0, 1.0
    s.request()
    assert s.error == PREFIX + "frequencies: the range needs from < to (from = to for a single frequency), " \
                               "got 2 to 1 Hz"


def test_harmonics_same_limit_and_message(capsys):
    message = f"harmonics must be an integer in [0, {MAX_HARMONICS}], got {MAX_HARMONICS + 1}"
    assert response_cli(capsys, "0.2:2:10", "--harmonics", str(MAX_HARMONICS + 1)) == message
    assert app_response_error(0.2, 2.0, 10, MAX_HARMONICS + 1) == message


def test_the_page_harmonics_reach_the_engine():
    s = ResponseState(AppState(model="flapwise", autorun=False))
    s.n_harmonics = 3
    s.request()
    assert s.error == "" and s.result.n_harmonics == 3
    assert list(s.result.harmonics) == [-3, -2, -1, 0, 1, 2, 3]
    s.n_harmonics = None
    s.request()
    assert s.result.n_harmonics == 12   # the engine's default
