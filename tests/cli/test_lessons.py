"""``python -m engine lessons``: the listing, a checked lesson, bad input (CLI.md conventions)."""
import json

import pytest

from engine.cli.main import main
from engine.lessons import LESSONS


def _run(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_listing_has_every_lesson_with_its_settings_and_values(capsys):
    code, out, err = _run(capsys, ["lessons", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert [d["id"] for d in doc["lessons"]] == [x.id for x in LESSONS]
    for d in doc["lessons"]:
        for key in ("title", "question", "model", "parameters", "method", "view", "selected_mode", "expected",
                    "notice", "try_next"):
            assert key in d, key
        assert "check" not in d
        for e in d["expected"]:
            assert {"name", "unit", "value", "source", "tolerance", "tolerance_kind", "relation"} <= set(e)
    standstill = next(d for d in doc["lessons"] if d["id"] == "nrel5mw-standstill")
    assert standstill["parameters"] == {"aero": False, "rpm": 0.0, "pitch": 0.0, "gravity": False, "tilt": False}
    fa = next(e for e in standstill["expected"] if e["key"] == "fa1")
    assert fa["value"] == 0.324 and fa["tolerance"] == 0.03 and fa["tolerance_kind"] == "relative"
    aniso = next(d for d in doc["lessons"] if d["id"] == "anisotropic-mode-shapes")
    assert aniso["parameters"]["blade_stiffness_factors"] == [1.1, 0.95, 0.95]


def test_check_reports_reference_computed_difference_and_pass(capsys):
    code, out, err = _run(capsys, ["lessons", "--lesson", "nrel5mw-standstill", "--lesson", "isotropic-flapwise",
                                   "--check", "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["passed"] is True
    assert [d["id"] for d in doc["lessons"]] == ["nrel5mw-standstill", "isotropic-flapwise"]
    rows = {v["key"]: v for v in doc["lessons"][0]["check"]["values"]}
    fa = rows["fa1"]
    assert fa["reference"] == 0.324 and fa["passed"] is True
    assert fa["difference"] == pytest.approx(fa["computed"] - 0.324, abs=1e-15)
    assert abs(fa["relative_difference"]) < 0.03


@pytest.mark.parametrize("argv, word", [
    (["lessons", "--lesson", "nope", "--json"], "unknown lesson 'nope'"),
    (["lessons", "--chek", "--json"], "unrecognized arguments"),
])
def test_bad_input_exit_2_one_line(capsys, argv, word):
    code, out, err = _run(capsys, argv)
    assert code == 2 and out == ""
    assert word in err and len(err.strip().splitlines()) == 1
