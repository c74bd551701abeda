"""The CLI's ``spectrum`` document and the dashboard's whirl table and spectrum plot show the same
engine product (ModalResult.spectrum): the same whirl letters and amplitudes, for isotropic and
anisotropic rotors and harmonics at positive and negative response frequencies."""
import json

import numpy as np
import pytest

from app import plots, tables
from engine.cli.main import main
from engine.methods.registry import analyze
from engine.modal.labels import component_label
from engine.models import EdgewiseModel, FlapwiseModel

CASES = {
    "isotropic 3 rad/s": (FlapwiseModel(), 3.0, "floquet", ["--model", "flapwise", "--rotor-speed", "3"]),
    "anisotropic 1.4 rad/s": (FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)), 1.4, "floquet",
                              ["--model", "flapwise", "--rotor-speed", "1.4",
                               "--blade-stiffness-factors", "1.1", "0.95", "0.95"]),
    "anisotropic 3 rad/s": (FlapwiseModel(blade_stiffness_factors=(1.2, 0.9, 1.0)), 3.0, "hill",
                            ["--model", "flapwise", "--rotor-speed", "3",
                             "--blade-stiffness-factors", "1.2", "0.9", "1.0"]),
    "edgewise": (EdgewiseModel(), 1.0, "floquet", ["--model", "edgewise", "--rotor-speed", "1"]),
}
MAX_HARMONIC = 4


@pytest.mark.parametrize("case", list(CASES))
def test_cli_and_dashboard_show_the_same_spectrum(case, capsys):
    model, speed, method, argv = CASES[case]
    system = model.system(speed)
    result = analyze(system, method)
    negative_letters = 0
    for k in range(len(result.modes)):
        code = main(["spectrum", *argv, "--method", method, "--mode", str(k),
                     "--max-harmonic", str(MAX_HARMONIC), "--json"])
        out, _ = capsys.readouterr()
        assert code == 0
        doc = json.loads(out)
        sp = result.spectrum(k, MAX_HARMONIC)
        # whirl letters: CLI == dashboard table == engine
        # (the table shows the harmonics with a letter, its columns name the coordinates in words)
        wt = tables.whirl_table(result, system, k, MAX_HARMONIC)
        assert doc["harmonics"] == sp.harmonics.tolist()
        keep = [r for r in range(len(doc["harmonics"])) if any(v[r] for v in doc.get("whirl", {}).values())]
        assert wt["j"].tolist() == [doc["harmonics"][r] for r in keep]
        np.testing.assert_allclose([doc["response_frequency_hz"][r] for r in keep], wt["response frequency (Hz)"],
                                   rtol=1e-12)
        assert ({f"{component_label(q)} whirl" for q in doc.get("whirl", {})}
                == {c for c in wt.columns if c.endswith(" whirl")})
        for local, letters in doc.get("whirl", {}).items():
            assert letters == list(sp.whirl[local])
            assert wt[f"{component_label(local)} whirl"].tolist() == [letters[r] for r in keep]
            negative_letters += sum(1 for s, f in zip(letters, doc["response_frequency_hz"]) if s and f < 0)
        # amplitudes: CLI == dashboard spectrum plot rows (both coordinate sets) == engine
        for frame in ("physical", "multi-blade"):
            rows = plots.spectrum_data(result, k, frame, "harmonic j", MAX_HARMONIC, floor=0.0)["rows"]
            names = {c.label: c.name for c in sp.coordinates(multiblade=frame == "multi-blade")}
            assert len(names) == len(sp.coordinates())  # one word-name per coordinate
            for label, j, amp in zip(rows["coordinate"], rows["j"], rows["amplitude"]):
                name = names[label]
                r = doc["harmonics"].index(j)
                assert amp == pytest.approx(doc["coordinates"][name]["amplitude"][r], rel=1e-12, abs=1e-15)
    if speed == 3.0:
        assert negative_letters >= 1  # the -0.159 Hz kind of harmonic is in the comparison


@pytest.mark.parametrize("settings", [{}, {"blade_stiffness_factors_1": 1.1, "blade_stiffness_factors_2": 0.95,
                                          "blade_stiffness_factors_3": 0.95}], ids=["isotropic", "anisotropic"])
def test_cli_json_and_the_dashboard_page_agree(settings, capsys):
    """The page itself (state, whirl table widget, spectrum plot source) at 3 rad/s against the CLI
    JSON, every mode; the case once reported as disagreeing is the isotropic 1st BW flap mode at
    j = -1 (-0.159 Hz): its forward-whirling part, FW on both."""
    from app.state import AppState
    from app.views import Dashboard
    from engine.core.units import rad_s_to_rpm
    state = AppState(model="flapwise", sweep_points=2, max_harmonic=MAX_HARMONIC,
                     settings={"rotor_speed_rpm": rad_s_to_rpm(3.0), **settings})
    page = Dashboard(state)
    state.spectrum_axis = "harmonic j"
    factors = [str(settings.get(f"blade_stiffness_factors_{j}", 1.0)) for j in (1, 2, 3)]
    checked_negative = False
    for k, mode in enumerate(state.result.modes):
        state.select_mode(k)
        code = main(["spectrum", "--model", "flapwise", "--rotor-speed", "3", "--blade-stiffness-factors", *factors,
                     "--method", "floquet", "--mode", str(k), "--max-harmonic", str(MAX_HARMONIC), "--json"])
        doc = json.loads(capsys.readouterr()[0])
        assert code == 0 and doc["label"] == mode.label
        table = page.whirl_table.value
        keep = [r for r in range(len(doc["harmonics"])) if any(v[r] for v in doc["whirl"].values())]
        assert table["j"].tolist() == [doc["harmonics"][r] for r in keep]
        for local, letters in doc["whirl"].items():
            assert table[f"{component_label(local)} whirl"].tolist() == [letters[r] for r in keep]
        rows = page.spectrum_figs.source.data
        sp = state.result.spectrum(k, MAX_HARMONIC)
        names = {c.label: c.name for c in sp.coordinates(multiblade=state.spectrum_coordinates == "multi-blade")}
        assert rows["coordinate"] and set(rows["coordinate"]) <= set(names), mode.label
        assert not any(":" in c or "_" in c for c in rows["coordinate"])  # words, not internal names
        for label, j, amp in zip(rows["coordinate"], rows["j"], rows["amplitude"]):
            name = names[label]
            r = doc["harmonics"].index(j)
            assert amp == pytest.approx(doc["coordinates"][name]["amplitude"][r], rel=1e-9)
        if not settings and mode.label == "1st BW flap":
            r = doc["harmonics"].index(-1)
            assert doc["response_frequency_hz"][r] == pytest.approx(-0.159, abs=5e-4)
            row = table["j"].tolist().index(-1)
            assert table["flap whirl"].iloc[row] == doc["whirl"]["flap"][r] == "FW"
            checked_negative = True
    assert checked_negative or settings
