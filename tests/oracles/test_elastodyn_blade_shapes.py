"""ElastoDyn's twisted blade shapes (oracles.elastodyn_blade_shapes) against the model's coupled
beam modes: the same dominant shapes, different cross-components where the blade is twisted."""
from pathlib import Path

import numpy as np
import pytest

from engine.models.turbine.definition import load_turbine
from engine.models.turbine.structure import StructuralBasis, structural_basis
from oracles.elastodyn_blade_shapes import hermite_dofs, read_blade_shapes, twisted_shapes

BLADE = Path(__file__).resolve().parents[2] / "engine" / "data" / "nrel5mw" / "NRELOffshrBsline5MW_Blade.dat"


def test_blade_file_polynomials_reach_one_at_the_tip():
    frac, twist, coef = read_blade_shapes(BLADE)
    assert frac.size == 49 and twist[0] == pytest.approx(np.deg2rad(13.308)) and twist[-1] == 0.0
    for name, c in coef.items():
        assert sum(c) == pytest.approx(1.0, abs=2e-4), name       # phi(1) = 1
    assert coef["BldEdgSh"] == [0.3627, 2.5337, -3.5772, 2.376, -0.6952]


def test_curvature_follows_the_structural_twist():
    r, shapes = twisted_shapes(BLADE, 61.5, n_grid=2001)
    frac, twist, _ = read_blade_shapes(BLADE)
    th = np.interp(r / 61.5, frac, twist)
    for name, (disp, slope) in shapes.items():
        k = np.gradient(slope, r, axis=0)                         # curvature (x, y)
        # the curvature is along the principal axis: flap (cos, -sin), edge (sin, cos)
        axis = np.stack([np.sin(th), np.cos(th)] if name == "BldEdgSh" else [np.cos(th), -np.sin(th)], axis=1)
        cross = k[:, 0] * axis[:, 1] - k[:, 1] * axis[:, 0]
        assert np.max(np.abs(cross[5:-5])) < 1e-3 * np.max(np.abs(k)), name
        assert disp[0] == pytest.approx([0.0, 0.0]) and slope[0] == pytest.approx([0.0, 0.0])


def test_cross_components_differ_from_the_coupled_beam_modes():
    """Tip displacement across the dominant direction (per unit dominant tip displacement):
    ElastoDyn's edge shape +0.170 out of plane (the beam's edge mode +0.202), flap 1 -0.127 in
    plane (-0.114), flap 2 +0.042 (-0.078: the opposite sign, the stiffness coupling of the
    twisted beam that ElastoDyn's kinematic twist leaves out). Both have unit tip deflection in
    the dominant direction and frequencies within 1 % (Rayleigh quotients of ElastoDyn's shapes
    on the same beam: 0.684, 1.097, 1.961 Hz; modes 0.678, 1.087, 1.955 Hz)."""
    turbine = load_turbine()
    fe = structural_basis(turbine)
    shapes = hermite_dofs(BLADE, fe.blade_beam.mesh.nodes)
    ed = StructuralBasis(turbine, blade_shapes=shapes)
    tip = lambda s: s[[-4, -2]]                                                # (u_x, u_y) at the tip
    np.testing.assert_allclose(tip(ed.blade_shapes)[:, [0, 2]][0], [1.0, 1.0])
    assert tip(ed.blade_shapes)[1, 1] == pytest.approx(1.0)
    assert tip(ed.blade_shapes)[0, 1] == pytest.approx(0.170, abs=0.002)
    assert tip(ed.blade_shapes)[1, 0] == pytest.approx(-0.127, abs=0.002)
    assert tip(ed.blade_shapes)[1, 2] == pytest.approx(0.042, abs=0.002)
    assert tip(fe.blade_shapes)[0, 1] == pytest.approx(0.202, abs=0.002)
    assert tip(fe.blade_shapes)[1, 0] == pytest.approx(-0.114, abs=0.002)
    assert tip(fe.blade_shapes)[1, 2] == pytest.approx(-0.078, abs=0.002)
    np.testing.assert_allclose(ed.blade_frequencies_hz, [0.684, 1.097, 1.961], atol=1e-3)
    np.testing.assert_allclose(ed.blade_frequencies_hz / fe.blade_frequencies_hz, 1.0, atol=0.01)
    assert ed.blade_modal_stiffness[0, 2] != 0.0          # not the beam's modes: coupled
