"""Unit conversions at the interfaces (engine/core/units.py): rpm, rad/s, Hz; JSON-safe numbers."""
import math

import numpy as np
import pytest

from engine.core.units import RAD_S_PER_RPM, finite_or_none, hz_to_rpm, rad_s_to_rpm, rpm_to_hz, rpm_to_rad_s


def test_rotor_speed_conversions():
    assert RAD_S_PER_RPM == pytest.approx(2 * math.pi / 60, rel=1e-15)
    assert rpm_to_rad_s(60.0) == pytest.approx(2 * math.pi)
    assert rad_s_to_rpm(math.pi) == pytest.approx(30.0)
    assert isinstance(rpm_to_rad_s(12), float) and isinstance(rad_s_to_rpm(1), float)
    speeds = np.array([0.0, 6.9, 12.1])
    np.testing.assert_allclose(rad_s_to_rpm(rpm_to_rad_s(speeds)), speeds, rtol=1e-15)
    # 12.1 rpm, the NREL 5-MW rated speed: 1.2671 rad/s, 0.20167 Hz (1P)
    assert rpm_to_rad_s(12.1) == pytest.approx(1.26711, abs=1e-5)
    np.testing.assert_allclose(rpm_to_hz(np.array([60.0, 12.1])), [1.0, 12.1 / 60])
    assert hz_to_rpm(0.2) == pytest.approx(12.0)
    assert hz_to_rpm(rpm_to_hz(7.5)) == pytest.approx(7.5, rel=1e-15)


def test_finite_or_none():
    assert finite_or_none(np.float64(2.5)) == 2.5 and isinstance(finite_or_none(np.float64(2.5)), float)
    assert finite_or_none(float("nan")) is None and finite_or_none(-np.inf) is None


def test_convert_between_rotor_speed_units():
    import numpy as np
    import pytest

    from engine.core.units import RAD_S_PER_RPM, convert
    np.testing.assert_allclose(convert(np.array([6.0, 12.0]), "rpm", "rad/s"), np.array([6.0, 12.0]) * RAD_S_PER_RPM,
                               rtol=1e-15)
    assert convert(1.0, "rad/s", "rpm") == pytest.approx(1 / RAD_S_PER_RPM, rel=1e-15)
    assert convert(3.0, "m/s", "m/s") == 3.0
    with pytest.raises(ValueError, match="cannot convert 'm/s' to 'rpm'"):
        convert(3.0, "m/s", "rpm")
