"""Typed results: per-method diagnostics (engine/modal/diagnostics.py) and the small result types
that replace tuples (principal exponent, whirl amplitudes, Floquet exponents)."""
import numpy as np
import pytest

from engine.methods.floquet import floquet_exponents
from engine.methods.registry import analyze
from engine.modal.diagnostics import (ColemanDiagnostics, FloquetDiagnostics, HillDiagnostics,
                                      ImplicitFloquetDiagnostics)
from engine.modal.results import reduce_to_principal
from engine.models import FlapwiseModel

ISO = FlapwiseModel().system(1.4)
ANISO = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95)).system(1.4)


def test_each_method_reports_its_typed_diagnostics():
    flo = analyze(ANISO, "floquet", n_steps=256)
    d = flo.diagnostics
    assert isinstance(d, FloquetDiagnostics) and d.n_steps == 256 and not d.closed_form
    assert d.step_size == pytest.approx(2 * np.pi / 1.4 / 256)
    assert d.n_integrations == ANISO.n_states and d.multipliers.shape == (ANISO.n_states,)
    # the multipliers are exp(lambda T) of the identified exponents
    period = 2 * np.pi / 1.4
    for m in flo.modes:
        assert np.min(np.abs(d.multipliers - np.exp(m.eigenvalue * period))) < 1e-9
    hill = analyze(ANISO, "hill", n_harmonics=4)
    assert isinstance(hill.diagnostics, HillDiagnostics) and hill.diagnostics.n_harmonics == 4
    assert hill.diagnostics.hypermatrix_size == 9 * ANISO.n_states
    imp = analyze(ANISO, "implicit-floquet")
    assert isinstance(imp.diagnostics, ImplicitFloquetDiagnostics) and imp.diagnostics.converged
    assert 0 < imp.diagnostics.n_integrations <= ANISO.n_states
    col = analyze(ANISO, "coleman")
    assert isinstance(col.diagnostics, ColemanDiagnostics)
    # the common time-invariance measure: round-off when isotropic, the stiffness spread otherwise
    for r in (flo, hill, imp, col):
        assert r.diagnostics.time_invariance_error > 1e-3
    assert analyze(ISO, "coleman").diagnostics.time_invariance_error < 1e-12
    closed = analyze(ISO, "floquet", closed_form=True).diagnostics
    assert closed.closed_form and closed.n_integrations == 0 and closed.n_steps is None


def test_principal_exponent_and_floquet_exponents():
    p = reduce_to_principal(-0.1 + 7.3j, 2.0)
    assert p.harmonic_index == 4 and p.exponent == pytest.approx(-0.1 - 0.7j)
    assert reduce_to_principal(-0.1 + 0.99j, 2.0).harmonic_index == 0
    assert reduce_to_principal(0.3j, 0.0).exponent == 0.3j
    # the principal band is ]-Omega/2, Omega/2]: +Omega/2 stays, -Omega/2 moves up by one harmonic
    top = reduce_to_principal(-0.1 + 1.0j, 2.0)
    assert top.harmonic_index == 0 and top.exponent == pytest.approx(-0.1 + 1.0j)
    bottom = reduce_to_principal(-0.1 - 1.0j, 2.0)
    assert bottom.harmonic_index == -1 and bottom.exponent == pytest.approx(-0.1 + 1.0j)
    below = reduce_to_principal(-0.1 - 5.5j, 2.0)
    assert below.harmonic_index == -3 and below.exponent == pytest.approx(-0.1 + 0.5j)
    c = np.diag([np.exp(-0.2 + 0.5j), np.exp(-0.2 - 0.5j), 0.5])
    fe = floquet_exponents(c, 1.0, left=True)
    np.testing.assert_allclose(np.sort_complex(fe.exponents), np.sort_complex([-0.2 + 0.5j, -0.2 - 0.5j, np.log(0.5)]))
    assert fe.left is not None and floquet_exponents(c, 1.0).left is None
