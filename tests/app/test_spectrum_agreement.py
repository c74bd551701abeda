"""The CLI's ``spectrum`` document and the dashboard's whirl table and spectrum plot show the same
engine product (ModalResult.spectrum): the same whirl letters and amplitudes, for isotropic and
anisotropic rotors and harmonics at positive and negative response frequencies."""
import json

import numpy as np
import pytest

from app import plots, tables
from engine.cli.main import main
from engine.methods.registry import analyze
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
        wt = tables.whirl_table(result, system, k, MAX_HARMONIC)
        assert doc["harmonics"] == wt["j"].tolist() == sp.harmonics.tolist()
        np.testing.assert_allclose(doc["response_frequency_hz"], wt["response frequency (Hz)"], rtol=1e-12)
        assert set(doc.get("whirl", {})) == {c[:-len(" whirl")] for c in wt.columns if c.endswith(" whirl")}
        for local, letters in doc.get("whirl", {}).items():
            assert letters == wt[f"{local} whirl"].tolist() == list(sp.whirl[local])
            negative_letters += sum(1 for s, f in zip(letters, doc["response_frequency_hz"]) if s and f < 0)
        # amplitudes: CLI == dashboard spectrum plot rows (both coordinate sets) == engine
        for frame in ("physical", "multi-blade"):
            rows = plots.spectrum_data(result, k, frame, "harmonic j", MAX_HARMONIC, floor=0.0)["rows"]
            for name, j, amp in zip(rows["coordinate"], rows["j"], rows["amplitude"]):
                r = doc["harmonics"].index(j)
                assert amp == pytest.approx(doc["coordinates"][name]["amplitude"][r], rel=1e-12, abs=1e-15)
    if speed == 3.0:
        assert negative_letters >= 1  # the -0.159 Hz kind of harmonic is in the comparison
