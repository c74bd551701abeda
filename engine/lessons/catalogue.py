"""The lessons: the project's published and reference results as one-click teaching scenarios.

Published values are only those the project already checks, with their sources:

- NREL 5-MW: Jonkman, Butterfield, Musial, Scott, "Definition of a 5-MW Reference Wind Turbine for
  Offshore System Development", NREL/TP-500-38060, 2009, table 9-1 (FAST): tower 1st fore-aft
  0.324 Hz and side-side 0.312 Hz, blade 1st flap 0.6664, 1st edge 1.0793, 2nd flap 1.9337 Hz
  (tests/models/turbine/test_structure.py, tests/models/turbine/test_beam.py).
- IEA Wind 15-MW: Gaertner et al., "Definition of the IEA Wind 15-Megawatt Offshore Reference Wind
  Turbine", NREL/TP-5000-75698, 2020, table 2.1: blade 1st flap 0.555 Hz; 0.540 Hz for the
  ElastoDyn blade file the model reads (github.com/IEAWindSystems/IEA-15-240-RWT/issues/278)
  (tests/models/turbine/test_iea15mw.py).

The flapwise and edgewise models of MODELS.md come with no published table of results here, so their
lessons compare against the engine's own references, and say so: the Coleman analysis (exact for an
isotropic rotor), closed-form results derived from MODELS.md, the isotropic reference of an
anisotropic rotor, and the linear (Coleman) modes of the edgewise model for identified ones. The
tolerances are those of the project's tests of the same quantities (tests/methods, tests/modal,
tests/sysid, tests/models/turbine).
"""
from __future__ import annotations

import math

from engine.core.validation import InputError
from engine.lessons.lesson import Expected, Lesson

__all__ = ["LESSONS", "lesson", "lesson_ids"]

_COLEMAN = "Coleman analysis of the same rotor (exact for an isotropic rotor, METHODS.md)"
_JONKMAN = "Jonkman et al. 2009, NREL/TP-500-38060, table 9-1 (FAST)"
_ANISO = (1.1, 0.95, 0.95)
_FLAP = {"rotor_speed": 1.4}
_RPM = math.pi / 30  # 1 rpm in rad/s


def _same(key, name, unit, source=_COLEMAN, tol=1e-6, kind="relative"):
    return Expected(key, name, unit, source, None, tol, kind)


def _threshold(key, name, unit, source, relation):
    return Expected(key, name, unit, source, None, 0.0, "absolute", relation)


def _moving_window(d_t: float, d_b: float) -> dict:
    """Identification settings of the moving-window lessons: cubic stiffness (d_t, d_b), no
    damping nonlinearity, one-revolution windows over a 16-revolution decay."""
    return {"method": "pfa-cpp", "rank": 8, "g_t": 0.0, "g_b": 0.0, "d_t": d_t, "d_b": d_b,
            "window_revolutions": 1.0, "decay_revolutions": 16.0}


def _frequency_trend(direction: str, relation: str) -> tuple:
    """Compared values of a moving-window frequency trend: the first window ``direction``
    ("above"/"below") the linear frequency, the last window on it."""
    return (
        _threshold("f_first", "1st BW edge frequency in the first window", "Hz",
                   f"0.3 % {direction} the linear frequency (tests/sysid/test_moving_window.py)", relation),
        _same("f_last", "1st BW edge frequency in the last window", "Hz",
              source="linear modes of the edgewise model (Coleman)", tol=1e-4),
    )


_LESSONS = (
    Lesson(
        id="isotropic-flapwise",
        title="Isotropic rotor: Coleman and Floquet agree",
        question="A rotor with three identical blades is periodic in the rotating frame but time-invariant in "
                 "multi-blade coordinates. Do the Coleman transformation and the exact Floquet analysis then give "
                 "the same frequencies, damping and whirl amplitudes?",
        model="flapwise", parameters=dict(_FLAP), method="floquet", view="modes", selected_mode="1st BW flap",
        display={"spectrum_coordinates": "multi-blade", "spectrum_axis": "response frequency"},
        expected=(
            _same("f_bw", "1st BW flap frequency (Floquet)", "Hz"),
            _same("f_s", "1st S flap frequency (Floquet)", "Hz"),
            _same("f_fw", "1st FW flap frequency (Floquet)", "Hz"),
            _same("f_yaw", "1st yaw frequency (Floquet)", "Hz"),
            _same("f_tilt", "1st tilt frequency (Floquet)", "Hz"),
            _same("zeta_bw", "1st BW flap damping ratio (Floquet)", "-"),
            _same("bw_yaw", "1st BW flap: yaw amplitude (Floquet)", "-", tol=1e-6, kind="absolute"),
            _same("fw_tilt", "1st FW flap: tilt amplitude (Floquet)", "-", tol=1e-6, kind="absolute"),
            _same("fw_bw_part", "1st FW flap: backward-whirl flap amplitude (Floquet)", "-", tol=1e-6,
                  kind="absolute"),
            _same("f_s_hand", "1st S flap frequency against the closed form", "Hz",
                  source="closed form: sqrt((G_b + Omega^2 J_b)/J_b - (c_b/2J_b)^2)/(2 pi) (MODELS.md section 1; "
                         "the symmetric flap motion decouples from tilt and yaw)", tol=1e-9),
        ),
        notice="Every Floquet frequency is the Coleman frequency to round-off, and so are the damping ratios and the "
               "whirl amplitudes: for an isotropic rotor the multi-blade transformation removes the time dependence "
               "exactly. The spectrum of the selected mode has one line (j = 0) in multi-blade coordinates.",
        try_next="Switch the method to Coleman: nothing changes. Then set the stiffness of blade 1 to 1.1 and watch "
                 "the spectrum grow side bands while Coleman becomes an approximation.",
    ),
    Lesson(
        id="floquet-identification",
        title="Why Floquet frequencies need identification",
        question="Floquet theory gives each mode's exponent only up to a multiple of the rotor speed: the principal "
                 "frequency lies within half a rotor frequency of zero. Which multiple is the mode's own frequency, "
                 "and how does the engine choose it?",
        model="flapwise", parameters={"rotor_speed": 3.0}, method="floquet", view="modes",
        selected_mode="1st BW flap",
        display={"spectrum_coordinates": "multi-blade", "spectrum_axis": "harmonic j"},
        expected=(
            _same("fp_bw", "1st BW flap: principal frequency", "Hz",
                  source="the Coleman frequency folded into ]-Omega/4pi, Omega/4pi] (METHODS.md, classical Floquet)",
                  tol=1e-8, kind="absolute"),
            _same("j_bw", "1st BW flap: identified harmonic index j", "-",
                  source="round(f_Coleman 2 pi/Omega)", tol=0.0, kind="absolute"),
            _same("f_bw", "1st BW flap: identified frequency f_p + j Omega/2pi", "Hz"),
            _same("fp_fw", "1st FW flap: principal frequency", "Hz",
                  source="the Coleman frequency folded into ]-Omega/4pi, Omega/4pi] (METHODS.md, classical Floquet)",
                  tol=1e-8, kind="absolute"),
            _same("j_fw", "1st FW flap: identified harmonic index j", "-",
                  source="round(f_Coleman 2 pi/Omega)", tol=0.0, kind="absolute"),
            _same("f_fw", "1st FW flap: identified frequency f_p + j Omega/2pi", "Hz"),
        ),
        notice="The monodromy matrix gives every mode a principal frequency below half the rotor frequency "
               "(0.24 Hz at 3 rad/s). The engine Fourier-expands the periodic mode shape and takes the harmonic that "
               "dominates in the inertial (multi-blade and support) coordinates: with it the frequency equals "
               "Coleman's, and the spectrum plotted against j has its largest line at j = 0.",
        try_next="Show the spectrum in physical (blade) coordinates: the blade sees the mode at j = +1 and -1 "
                 "(backward and forward whirl). Lower the rotor speed and watch the harmonic index j grow.",
    ),
    Lesson(
        id="anisotropic-mode-shapes",
        title="Anisotropic rotor: side bands in the periodic mode shapes",
        question="Make blade 1 ten percent stiffer and blades 2 and 3 five percent softer (the mean is kept). The "
                 "system is then periodic even in multi-blade coordinates: what happens to the mode shapes, and how "
                 "good is Coleman's azimuth average?",
        model="flapwise", parameters={**_FLAP, "blade_stiffness_factors": _ANISO}, method="floquet", view="modes",
        selected_mode="1st FW flap",
        display={"spectrum_coordinates": "multi-blade", "spectrum_axis": "response frequency"},
        expected=(
            _threshold("side_band_fw", "1st FW flap: largest side band over the j = 0 line", "-",
                       "threshold 1e-3 (tests/methods/test_methods_agree.py: every mode of this rotor)", "at_least"),
            _threshold("side_band_iso", "isotropic reference: largest side band over the j = 0 line", "-",
                       "threshold 1e-8: round-off (the same rotor with equal blades)", "at_most"),
            _same("f_bw", "1st BW flap frequency: Floquet against Coleman's average", "Hz",
                  source="Coleman analysis (azimuth-averaged, an approximation here)", tol=0.01),
            _same("f_s", "1st S flap frequency: Floquet against Coleman's average", "Hz",
                  source="Coleman analysis (azimuth-averaged, an approximation here)", tol=0.01),
            _same("f_fw", "1st FW flap frequency: Floquet against Coleman's average", "Hz",
                  source="Coleman analysis (azimuth-averaged, an approximation here)", tol=0.01),
        ),
        notice="The multi-blade spectrum of each mode now has lines at j = +-1 and +-2 (response frequencies "
               "omega_k +- Omega, +- 2 Omega): the stiffness anisotropy enters the Coleman system at 1P and 2P. "
               "Coleman's averaged frequencies stay within a fraction of a percent, but it cannot show these lines.",
        try_next="Switch to Coleman and watch the side bands vanish (it averages them away). Open the frequency "
                 "response: the side bands become resonance peaks.",
    ),
    Lesson(
        id="anisotropic-frequency-response",
        title="Anisotropic rotor: side-band peaks in the frequency response",
        question="A harmonic tilt moment on the anisotropic rotor excites responses at the excitation frequency plus "
                 "multiples of the rotor speed. Where do the extra resonance peaks lie, and does the isotropic rotor "
                 "have them?",
        model="flapwise", parameters={**_FLAP, "blade_stiffness_factors": _ANISO}, method="floquet",
        view="response", selected_mode="1st FW flap",
        view_settings={"input": "tilt", "outputs": ("tilt",), "f_min": 0.2, "f_max": 2.3, "n_points": 1500},
        expected=(
            _same("peak_fw_2p", "peak of the 1st FW flap's -2P side band", "Hz",
                  source="Floquet frequency of the 1st FW flap minus 2 Omega/2pi (METHODS.md, forced response)",
                  tol=3e-3, kind="absolute"),
            _threshold("side_band_peaks", "number of side-band peaks in the tilt response", "-",
                       "at least one", "at_least"),
            _threshold("side_band_peaks_iso", "number of side-band peaks of the isotropic rotor", "-",
                       "none (the same rotor with equal blades)", "at_most"),
        ),
        notice="Besides the four modal peaks the anisotropic rotor answers at omega_k +- n Omega: the 1st FW flap "
               "mode appears a second time at its frequency minus 2P (about 0.41 Hz), the 1st S flap at +-1P. "
               "These are the extra peaks a measured spectrum shows; the isotropic rotor has none.",
        try_next="Set blade 1's stiffness back to 1 and recompute: the side-band peaks disappear. Add the blade "
                 "coordinate theta_1 as an output: the blade sees the modes shifted by 1P.",
    ),
    Lesson(
        id="edgewise-identification",
        title="Identifying modes from free-decay records",
        question="Given only the measured free decay of three blade signals and the tower motion, can the modal "
                 "frequencies and damping be recovered? Partial Floquet analysis with Coleman post-processing "
                 "treats the multi-blade signals as a time-invariant system.",
        model="edgewise", parameters={"rotor_speed": 1.0}, method="coleman", view="identification",
        view_settings={"method": "pfa-cpp", "rank": 8, "g_t": 0.0, "g_b": 0.0, "d_t": 0.0, "d_b": 0.0,
                       "window_revolutions": 1.0, "decay_revolutions": 16.0},
        expected=(
            _same("f_tower", "identified 1st tower frequency", "Hz",
                  source="linear modes of the edgewise model (Coleman, exact: isotropic)", tol=1e-5),
            _same("f_bw", "identified 1st BW edge frequency", "Hz",
                  source="linear modes of the edgewise model (Coleman, exact: isotropic)", tol=1e-5),
            _same("f_s", "identified 1st S edge frequency", "Hz",
                  source="linear modes of the edgewise model (Coleman, exact: isotropic)", tol=1e-5),
            _same("f_fw", "identified 1st FW edge frequency", "Hz",
                  source="linear modes of the edgewise model (Coleman, exact: isotropic)", tol=1e-5),
            _same("zeta_bw", "identified 1st BW edge damping ratio", "-",
                  source="linear modes of the edgewise model (Coleman, exact: isotropic)", tol=1e-3),
            _same("zeta_fw", "identified 1st FW edge damping ratio", "-",
                  source="linear modes of the edgewise model (Coleman, exact: isotropic)", tol=1e-3),
        ),
        notice="From a noise-free decay the identified frequencies and damping ratios match the model's modes to "
               "many digits; the stabilisation diagram shows them stable over the rank. Coleman post-processing "
               "allows one Hankel column per sample, so one revolution of record is enough.",
        try_next="Add measurement noise (a few percent) and watch the damping estimates scatter first; switch the "
                 "method to pfa-lti and see the energy spread over more singular values.",
    ),
    Lesson(
        id="edgewise-damping-trend",
        title="Moving window: damping that depends on amplitude",
        question="Cubic damping (g_t, g_b) = (0.01, 0.04) makes the free decay nonlinear. How does a moving-window "
                 "identification reveal it, and where do its estimates converge?",
        model="edgewise", parameters={"rotor_speed": 1.0}, method="coleman", view="identification",
        view_settings={"method": "pfa-cpp", "rank": 8, "g_t": 0.01, "g_b": 0.04, "d_t": 0.0, "d_b": 0.0,
                       "window_revolutions": 1.0, "decay_revolutions": 16.0},
        expected=(
            _threshold("zeta_first", "1st BW edge damping in the first window", "-",
                       "10 % above the linear damping ratio (tests/sysid/test_moving_window.py)", "at_least"),
            _same("zeta_last", "1st BW edge damping in the last window", "-",
                  source="linear modes of the edgewise model (Coleman)", tol=0.005),
            _threshold("amplitude_ratio", "1st BW edge amplitude, first over last window", "-",
                       "a factor 20 (tests/sysid/test_moving_window.py)", "at_least"),
        ),
        notice="Early in the decay, at large amplitude, the cubic term adds damping; as the amplitude dies out the "
               "window estimates converge to the linear damping ratio. Damping plotted against amplitude is the "
               "signature of the nonlinearity.",
        try_next="Choose the negative damping case (-0.002, -0.01): the damping is lower at large amplitude. "
                 "Shorten the window and watch the estimates get noisier but follow the trend more closely.",
    ),
    Lesson(
        id="edgewise-stiffness-trend",
        title="Moving window: stiffening",
        question="With cubic stiffness the frequency depends on the vibration amplitude. Does the identified "
                 "frequency rise at large amplitude for a stiffening spring, and does it return to the linear value?",
        model="edgewise", parameters={"rotor_speed": 1.0}, method="coleman", view="identification",
        view_settings=_moving_window(0.01, 0.04), expected=_frequency_trend("above", "at_least"),
        notice="Stiffening (d_t, d_b) = (0.01, 0.04) raises the frequency at large amplitude; along the decay the "
               "window estimates fall back onto the linear frequency.",
        try_next="Load the softening lesson (-0.01, -0.03): the frequency starts below the linear value and rises "
                 "towards it.",
    ),
    Lesson(
        id="edgewise-softening-trend",
        title="Moving window: softening",
        question="A softening cubic spring (d_t, d_b) = (-0.01, -0.03) weakens at large amplitude. Does the "
                 "identified frequency start below the linear value, and does it rise back to it as the decay "
                 "dies out?",
        model="edgewise", parameters={"rotor_speed": 1.0}, method="coleman", view="identification",
        view_settings=_moving_window(-0.01, -0.03), expected=_frequency_trend("below", "at_most"),
        notice="Softening lowers the frequency at large amplitude, the mirror image of stiffening; the window "
               "estimates rise back onto the linear frequency as the amplitude decays. Frequency plotted against "
               "amplitude tells a softening from a stiffening nonlinearity.",
        try_next="Compare with the stiffening lesson; lengthen the moving window and watch the trend flatten (each "
                 "window averages over a wider range of amplitudes).",
    ),
    Lesson(
        id="nrel5mw-standstill",
        title="NREL 5-MW at standstill against its published frequencies",
        question="The aeroelastic model builds its blades and tower from the distributed properties of the NREL "
                 "5-MW reference turbine. Parked, without aerodynamics, do its coupled modes reproduce the "
                 "turbine's published natural frequencies?",
        model="turbine", parameters={"aero": False, "rpm": 0.0, "pitch": 0.0, "gravity": False, "tilt": False},
        method="coleman", view="modes", selected_mode="1st tower FA",
        expected=(
            Expected("fa1", "1st tower fore-aft", "Hz", _JONKMAN, 0.324, 0.03, "relative"),
            Expected("ss1", "1st tower side-side", "Hz", _JONKMAN, 0.312, 0.03, "relative"),
            Expected("flap1", "1st blade flap (lowest of the three)", "Hz", _JONKMAN, 0.6664, 0.03, "relative"),
            Expected("edge1", "1st blade edge (lowest of the three)", "Hz", _JONKMAN, 1.0793, 0.03, "relative"),
            Expected("flap2", "2nd blade flap (lowest of the three)", "Hz",
                     _JONKMAN + "; 5 %: ElastoDyn's 2nd flap is one fitted polynomial shape (a Rayleigh-Ritz "
                                "upper bound), the finite-element blade here is not constrained to it",
                     1.9337, 0.05, "relative"),
        ),
        notice="Tower and first blade modes land within a few percent of FAST's values; at standstill the three "
               "blades' first flap modes split into a collective (S) mode and two cyclic ones coupled with tower "
               "tilt and yaw.",
        try_next="Raise the rotor speed and watch the flap modes stiffen (centrifugal) and the cyclic modes split "
                 "into backward and forward whirl, about 1P apart.",
    ),
    Lesson(
        id="nrel5mw-extreme-shear",
        title="NREL 5-MW in extreme wind shear",
        question="An extreme shear exponent of 0.55 at 11 m/s makes each blade see a different wind over the "
                 "revolution: the rotor is aerodynamically anisotropic. How much do the damping of the flap modes "
                 "and of the first tower fore-aft mode change against the isotropic rotor?",
        model="turbine", parameters={"wind_speed": 11.0, "shear_exponent": 0.55, "gravity": False, "tilt": False},
        method="floquet", view="modes", selected_mode="1st tower FA",
        display={"spectrum_coordinates": "multi-blade"},
        expected=(
            _same("zeta_flap_bw", "1st flap BW damping ratio", "-",
                  source="isotropic reference (no shear) of the same operating point", tol=0.05, kind="absolute"),
            _same("zeta_flap_s", "1st flap S damping ratio", "-",
                  source="isotropic reference (no shear) of the same operating point", tol=0.05, kind="absolute"),
            _same("zeta_flap_fw", "1st flap FW damping ratio", "-",
                  source="isotropic reference (no shear) of the same operating point", tol=0.05, kind="absolute"),
            _same("zeta_tower_fa", "1st tower FA damping ratio", "-",
                  source="isotropic reference (no shear) of the same operating point", tol=0.02, kind="absolute"),
            _same("f_tower_fa", "1st tower FA frequency", "Hz",
                  source="isotropic reference (no shear) of the same operating point", tol=0.02),
        ),
        notice="No published value exists for this case: the reference is the same turbine without shear. The flap "
               "modes stay heavily damped and lose a few percent of critical damping; the tower fore-aft mode, "
               "damped mostly by the rotor's thrust, loses less than one percent. The mode shapes gain 3P harmonics "
               "in the tower coordinates.",
        try_next="Move the shear slider and watch the symmetric flap mode pick up forward whirl; switch to Coleman "
                 "to see what the azimuth average keeps.",
    ),
    Lesson(
        id="iced-blade",
        title="An iced blade: every harmonic in the mode shape",
        question="About 500 kg of ice on blade 1 unbalances the rotor's mass. Unlike shear, which only adds "
                 "multiples of 3P in the tower, what harmonics does the mass anisotropy put into the mode shapes?",
        model="turbine", parameters={"wind_speed": 11.0, "ice_mass": 500.0, "gravity": False, "tilt": False},
        method="floquet", view="modes", selected_mode="1st tower SS",
        display={"spectrum_coordinates": "physical", "spectrum_axis": "harmonic j"},
        expected=(
            _threshold("share_1p", "1st tower SS: share of tower energy at j = +-1", "-",
                       "threshold 1e-8 (the isotropic rotor has none)", "at_least"),
            _threshold("share_2p", "1st tower SS: share of tower energy at j = +-2", "-",
                       "threshold 1e-10 (the isotropic rotor has none)", "at_least"),
            _threshold("share_1p_iso", "isotropic reference: share at j = +-1", "-",
                       "threshold 1e-12: round-off", "at_most"),
            _same("f_tower_ss", "1st tower SS frequency", "Hz",
                  source="isotropic reference (no ice) of the same operating point", tol=0.01),
            _same("f_tower_fa", "1st tower FA frequency", "Hz",
                  source="isotropic reference (no ice) of the same operating point", tol=0.01),
        ),
        notice="No published value exists for this case: the reference is the turbine without ice. The frequencies "
               "barely move, but the tower's mode shape now has 1P and 2P components (and all others): a mass "
               "unbalance breaks the rotor's three-fold symmetry, so every harmonic appears, not only multiples of 3P.",
        try_next="Increase the ice mass to a few tonnes and watch the side bands grow; compare with the shear lesson, "
                 "where the tower sees only 3P multiples.",
    ),
    Lesson(
        id="stability-map",
        title="A stability map: rotor speed against blade stiffness",
        question="A Campbell diagram varies one quantity. How does the least-damped mode of the flapwise rotor "
                 "change over rotor speed and the stiffness of blade 1 together, and does the map agree with "
                 "Coleman on the isotropic line?",
        model="flapwise", parameters=dict(_FLAP), method="floquet", view="map",
        # rotor speed 1..30 rpm (in rad/s here) as the page's map of this model, blade 1 with 5 points so
        # that the isotropic rotor (factor 1) is a row of the map
        view_settings={"x_axis": "rotor_speed", "x_min": _RPM, "x_max": 30 * _RPM, "x_points": 6,
                       "y_axis": "blade_stiffness_factors_1", "y_min": 0.9, "y_max": 1.1, "y_points": 5,
                       "reference_x": {"zeta_iso_low": 12.6 * _RPM, "zeta_iso_high": 30 * _RPM}, "reference_y": 1.0},
        expected=(
            _same("zeta_iso_low", "least damping ratio at 12.6 rpm, blade 1 factor 1", "-",
                  source="Coleman analysis of the isotropic rotor at that point (exact)", tol=1e-6),
            _same("zeta_iso_high", "least damping ratio at 30 rpm, blade 1 factor 1", "-",
                  source="Coleman analysis of the isotropic rotor at that point (exact)", tol=1e-6),
            _same("zeta_aniso", "least damping ratio at 30 rpm, blade 1 factor 0.9", "-",
                  source="Floquet analysis of that point on its own", tol=1e-9),
        ),
        notice="On the row with equal blades the map is the isotropic Campbell diagram's damping; away from it the "
               "anisotropy shifts the least damping. Each point is a full Floquet analysis.",
        try_next="Put blade 1's stiffness factor on the horizontal axis and the rotor speed on the vertical one, or "
                 "map the turbine over wind speed and shear exponent.",
    ),
    Lesson(
        id="iea15mw-campbell",
        title="The IEA 15-MW's Campbell diagram",
        question="The IEA Wind 15-MW turbine (direct drive, 240 m rotor) runs at 5 to 7.6 rpm. How do its modes "
                 "move along its operating schedule, and does its blade start from the published frequency?",
        model="turbine", parameters={"turbine": "iea15mw", "wind_speed": 10.0, "gravity": False, "tilt": False},
        method="coleman", view="modes", selected_mode="1st tower FA",
        display={"sweep_axis": "wind_speed", "sweep_min": 4.0, "sweep_max": 24.0, "sweep_points": 11},
        view_settings={"check_wind_speed": 10.0, "campbell_wind_speeds": (4.0, 10.0, 24.0)},
        expected=(
            Expected("flap1_blade_report", "blade 1st flap (blade alone, standstill)", "Hz",
                     "Gaertner et al. 2020, NREL/TP-5000-75698, table 2.1", 0.555, 0.03, "relative"),
            Expected("flap1_blade_deck", "blade 1st flap of the ElastoDyn blade file (blade alone)", "Hz",
                     "independent Euler-Bernoulli beam of the ElastoDyn blade file, "
                     "github.com/IEAWindSystems/IEA-15-240-RWT/issues/278",
                     0.540, 0.01, "relative"),
            _same("f_tower_fa", "1st tower FA at 10 m/s: Floquet against Coleman", "Hz", tol=1e-5),
            _same("f_flap_s", "1st flap S at 10 m/s: Floquet against Coleman", "Hz", tol=1e-5),
            _same("f_edge_bw", "1st edge BW at 10 m/s: Floquet against Coleman", "Hz", tol=1e-5),
            _same("f_tower_fa_campbell", "1st tower FA at 10 m/s on the Campbell diagram (tracked sweep)", "Hz",
                  source="the operating point analysed on its own (Coleman): the diagram's track is that mode",
                  tol=1e-9),
        ),
        notice="No published Campbell diagram is compared here: the check is the blade's published standstill "
               "frequency, Coleman against Floquet at one operating point (the rotor is isotropic, so they "
               "agree), and that the diagram's tower track is that point's mode. The low rotor speed puts 3P close "
               "to the tower modes.",
        try_next="Sweep versus rotor speed instead of wind speed; add shear and switch to Floquet.",
    ),
)

#: every lesson, in teaching order
LESSONS: tuple = _LESSONS


def lesson_ids() -> tuple:
    return tuple(x.id for x in LESSONS)


def lesson(lesson_id: str) -> Lesson:
    """The lesson ``lesson_id`` (InputError naming the known ones otherwise)."""
    for x in LESSONS:
        if x.id == lesson_id:
            return x
    raise InputError(f"unknown lesson {lesson_id!r}; choose one of {', '.join(lesson_ids())}")
