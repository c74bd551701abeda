"""The compared values of every lesson, computed through the engine.

:func:`check_lesson` runs the lesson's computation (one function per lesson, :data:`COMPUTATIONS`,
each the same engine call the page makes for that view: the model's own modal analysis, the
frequency response of :mod:`engine.sysid.model_response`, the identification study of
:mod:`engine.sysid.study`, the stability map of :mod:`engine.sweep.stability_map`) and compares
each computed value with its reference (:class:`engine.lessons.lesson.Expected`): the published
value, or the model reference the computation returns beside it.

Definitions used below (METHODS.md):

- side-band share of a mode shape: the largest multi-blade (inertial-frame) harmonic magnitude
  with j != 0 over the largest with j = 0, over the position coordinates;
- principal frequency of a Floquet exponent: f_p in ]-Omega/4pi, Omega/4pi], the modal frequency
  f = f_p + j Omega/(2 pi); for an isotropic rotor the Coleman frequency f_C folded into that
  interval is f_C - round(f_C 2 pi/Omega) Omega/(2 pi).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from engine.core.validation import InputError
from engine.lessons.lesson import Expected, Lesson

__all__ = ["Computed", "ComparedValue", "LessonCheck", "check_lesson", "compute_values", "COMPUTATIONS",
           "analyse", "side_band_share", "TAKES_RESULT"]


@dataclass(frozen=True)
class Computed:
    """A computed value and, for a model reference, the reference computed beside it."""

    value: float
    reference: Optional[float] = None


@dataclass(frozen=True)
class ComparedValue:
    """One row of a lesson's comparison: reference (published or computed), computed value,
    difference ``computed - reference``, and whether the lesson's stated relation holds."""

    expected: Expected
    reference: float
    computed: float
    difference: float
    passed: bool

    @property
    def relative_difference(self) -> float:
        """difference / |reference| (nan for a zero reference)."""
        return self.difference / abs(self.reference) if self.reference else math.nan

    def to_dict(self) -> dict:
        return {**self.expected.to_dict(), "reference": self.reference, "computed": self.computed,
                "difference": self.difference, "relative_difference": self.relative_difference,
                "passed": self.passed}


@dataclass(frozen=True)
class LessonCheck:
    """All compared values of one lesson."""

    lesson: str
    values: tuple

    @property
    def passed(self) -> bool:
        return all(v.passed for v in self.values)

    def value(self, key: str) -> ComparedValue:
        return next(v for v in self.values if v.expected.key == key)

    def to_dict(self) -> dict:
        return {"id": self.lesson, "passed": self.passed, "values": [v.to_dict() for v in self.values]}


# --------------------------------------------------------------------------------------------------
def analyse(model, method: str, **options):
    """The model's own modal analysis (``model.modes``: the turbine's labels and Floquet step
    count), else ``analyze(model.system(), method)`` with the model's labelling: what the page's
    point job and every sweep point compute (:class:`engine.sweep.points.ModelPoint`)."""
    from engine.methods.registry import analyze
    own = getattr(model, "modes", None)
    if callable(own):
        return own(method, **options)
    labelling = model.labelling() if callable(getattr(model, "labelling", None)) else None
    return analyze(model.system(), method=method, labelling=labelling, **options)


def _mode(result, label: str):
    for m in result.modes:
        if m.label == label:
            return m
    raise InputError(f"no mode labelled {label!r} in the {result.method} result; "
                     f"modes: {', '.join(m.label for m in result.modes)}")


def _lowest(result, prefix: str, exclude: str = ""):
    """The lowest-frequency mode whose label starts with ``prefix`` (and does not contain ``exclude``)."""
    found = [m for m in result.modes if m.label.startswith(prefix) and not (exclude and exclude in m.label)]
    if not found:
        raise InputError(f"no mode labelled {prefix!r}... in the {result.method} result")
    return min(found, key=lambda m: m.frequency_hz)


def side_band_share(result, mode) -> float:
    """Largest |j| != 0 multi-blade harmonic over the largest j = 0 one (position coordinates)."""
    spec = np.abs(mode.multiblade_spectrum[:, result.position_indices])
    centre = spec[mode.harmonics == 0].max()
    return float(spec[mode.harmonics != 0].max() / centre)


def _inertial_share(result, mode, harmonic: int) -> float:
    """Share of the mode's inertial-coordinate (tower, drivetrain) energy in harmonics +-``harmonic``."""
    idx = [i for i, s in enumerate(result.states) if s.is_position and not s.coordinate.is_blade]
    energy = (np.abs(mode.physical_spectrum[:, idx]) ** 2).sum(axis=1)
    return float(energy[np.abs(mode.harmonics) == harmonic].sum() / energy.sum())


def _folded(frequency_hz: float, rotor_speed: float) -> tuple:
    """(principal frequency, harmonic index) of a modal frequency: f_C - j F, j = round(f_C / F)."""
    f_rot = rotor_speed / (2 * math.pi)
    j = round(frequency_hz / f_rot)
    return frequency_hz - j * f_rot, j


# ---- one computation per lesson -------------------------------------------------------------------
_FLAP_LABELS = {"bw": "1st BW flap", "s": "1st S flap", "fw": "1st FW flap", "yaw": "1st yaw", "tilt": "1st tilt"}


def _isotropic_flapwise(lesson: Lesson) -> dict:
    model = lesson.engine_model()
    flo, col = analyse(model, lesson.method), analyse(model, "coleman")
    out = {}
    for key, label in _FLAP_LABELS.items():
        out[f"f_{key}"] = Computed(_mode(flo, label).frequency_hz, _mode(col, label).frequency_hz)
    bw_f, bw_c = _mode(flo, "1st BW flap"), _mode(col, "1st BW flap")
    fw_f, fw_c = _mode(flo, "1st FW flap"), _mode(col, "1st FW flap")
    out["zeta_bw"] = Computed(bw_f.damping_ratio, bw_c.damping_ratio)
    out["bw_yaw"] = Computed(bw_f.amplitudes["yaw"], bw_c.amplitudes["yaw"])
    out["fw_tilt"] = Computed(fw_f.amplitudes["tilt"], fw_c.amplitudes["tilt"])
    out["fw_bw_part"] = Computed(fw_f.amplitudes["flap:BW"], fw_c.amplitudes["flap:BW"])
    # MODELS.md section 1: the symmetric flap motion decouples from tilt and yaw,
    # J_b a0'' + c_b a0' + (G_b + Omega^2 J_b) a0 = 0
    om = model.rotor_speed
    sigma = -model.c_b / (2 * model.J_b)
    hand = math.sqrt((model.G_b + om ** 2 * model.J_b) / model.J_b - sigma ** 2) / (2 * math.pi)
    out["f_s_hand"] = Computed(_mode(flo, "1st S flap").frequency_hz, hand)
    return out


def _floquet_identification(lesson: Lesson) -> dict:
    model = lesson.engine_model()
    flo, col = analyse(model, lesson.method), analyse(model, "coleman")
    out = {}
    for key in ("bw", "fw"):
        label = _FLAP_LABELS[key]
        m, c = _mode(flo, label), _mode(col, label)
        fp, j = _folded(c.frequency_hz, model.rotor_speed)
        out[f"fp_{key}"] = Computed(m.principal_frequency_hz, fp)
        out[f"j_{key}"] = Computed(float(m.harmonic_index), float(j))
        out[f"f_{key}"] = Computed(m.frequency_hz, c.frequency_hz)
    return out


def _anisotropic_shapes(lesson: Lesson) -> dict:
    model = lesson.engine_model()
    flo, col = analyse(model, lesson.method), analyse(model, "coleman")
    iso = analyse(model.isotropic_reference(), lesson.method)
    out = {"side_band_fw": Computed(side_band_share(flo, _mode(flo, "1st FW flap")), 1e-3),
           "side_band_iso": Computed(max(side_band_share(iso, m) for m in iso.modes), 1e-8)}
    for key in ("bw", "s", "fw"):
        label = _FLAP_LABELS[key]
        out[f"f_{key}"] = Computed(_mode(flo, label).frequency_hz, _mode(col, label).frequency_hz)
    return out


def _response(model, settings: dict):
    from engine.sysid.model_response import model_frequency_response
    f = np.linspace(settings["f_min"], settings["f_max"], int(settings["n_points"]))
    return model_frequency_response(model, [settings["input"]], list(settings["outputs"]), f)


def _anisotropic_response(lesson: Lesson, result=None) -> dict:
    model = lesson.engine_model()
    res = result if result is not None else _response(model, lesson.view_settings)
    iso = _response(model.isotropic_reference(), lesson.view_settings)
    modes = analyse(model, "floquet")
    fw = _mode(modes, "1st FW flap")
    peak = [p for p in res.peaks if p.label == "1st FW flap" and p.harmonic == -2 and p.resonance.sign > 0]
    if not peak:
        raise InputError("the frequency response has no peak at the 1st FW flap mode's -2P side band")
    f_rot = model.rotor_speed / (2 * math.pi)
    return {"peak_fw_2p": Computed(peak[0].frequency_hz, fw.frequency_hz - 2 * f_rot),
            "side_band_peaks": Computed(float(sum(p.resonance.is_side_band for p in res.peaks)), 1.0),
            "side_band_peaks_iso": Computed(float(sum(p.resonance.is_side_band for p in iso.peaks)), 0.0)}


def _study(lesson: Lesson, window: bool):
    from engine.sysid.study import edgewise_study
    v = dict(lesson.view_settings)
    rank = int(v.get("rank", 8))
    return edgewise_study(g_t=v.get("g_t", 0.0), g_b=v.get("g_b", 0.0), d_t=v.get("d_t", 0.0),
                          d_b=v.get("d_b", 0.0), rotor_speed=lesson.parameters.get("rotor_speed", 1.0),
                          method=v.get("method", "pfa-cpp"), rank=rank,
                          decay_revolutions=v.get("decay_revolutions", 16.0),
                          window_revolutions=v.get("window_revolutions", 1.0) if window else None,
                          stabilisation_ranks=(rank,))


_EDGE_LABELS = {"tower": "1st tower", "bw": "1st BW edge", "s": "1st S edge", "fw": "1st FW edge"}


def _edgewise_identification(lesson: Lesson, result=None) -> dict:
    study = result if result is not None else _study(lesson, window=False)
    ref, ident = study.reference, study.identification
    out = {}
    for key, label in _EDGE_LABELS.items():
        r = _mode(ref, label)
        m = min(ident.modes, key=lambda x: abs(x.frequency_hz - r.frequency_hz))
        out[f"f_{key}"] = Computed(m.frequency_hz, r.frequency_hz)
        if key in ("bw", "fw"):
            out[f"zeta_{key}"] = Computed(m.damping_ratio, r.damping_ratio)
    return out


def _bw_track(study):
    labels = [m.label for m in study.reference.modes]
    k = labels.index("1st BW edge")
    track = study.moving_window.tracks[k]
    if not track.found[0] or not track.found[-1]:
        raise InputError("the moving window lost the 1st BW edge mode in its first or last window")
    return track, study.reference.modes[k]


def _edgewise_damping_trend(lesson: Lesson, result=None) -> dict:
    study = result if result is not None else _study(lesson, window=True)
    track, lin = _bw_track(study)
    z = lin.damping_ratio
    return {"zeta_first": Computed(float(track.damping_ratio[0]), 1.10 * z),
            "zeta_last": Computed(float(track.damping_ratio[-1]), z),
            "amplitude_ratio": Computed(float(track.amplitude[0] / track.amplitude[-1]), 20.0)}


def _frequency_trend(lesson: Lesson, result, first_factor: float) -> dict:
    """First and last moving-window frequencies of the backward-whirl track, against
    ``first_factor`` times the linear frequency and the linear frequency itself."""
    study = result if result is not None else _study(lesson, window=True)
    track, lin = _bw_track(study)
    f = lin.frequency_hz
    return {"f_first": Computed(float(track.frequency_hz[0]), first_factor * f),
            "f_last": Computed(float(track.frequency_hz[-1]), f)}


def _edgewise_stiffness_trend(lesson: Lesson, result=None) -> dict:
    return _frequency_trend(lesson, result, 1.003)


def _edgewise_softening_trend(lesson: Lesson, result=None) -> dict:
    return _frequency_trend(lesson, result, 0.997)


def _nrel5mw_standstill(lesson: Lesson) -> dict:
    res = analyse(lesson.engine_model(), lesson.method)
    return {"fa1": Computed(_mode(res, "1st tower FA").frequency_hz),
            "ss1": Computed(_mode(res, "1st tower SS").frequency_hz),
            "flap1": Computed(_lowest(res, "1st flap").frequency_hz),
            "edge1": Computed(_lowest(res, "1st edge").frequency_hz),
            "flap2": Computed(_lowest(res, "2nd flap").frequency_hz)}


_SHEAR_MODES = {"flap_bw": "1st flap BW", "flap_s": "1st flap S", "flap_fw": "1st flap FW", "tower_fa": "1st tower FA"}


def _with_reference(lesson: Lesson):
    model = lesson.engine_model()
    return analyse(model, lesson.method), analyse(model.isotropic_reference(), lesson.method)


def _extreme_shear(lesson: Lesson) -> dict:
    res, ref = _with_reference(lesson)
    out = {f"zeta_{k}": Computed(_mode(res, lab).damping_ratio, _mode(ref, lab).damping_ratio)
           for k, lab in _SHEAR_MODES.items()}
    out["f_tower_fa"] = Computed(_mode(res, "1st tower FA").frequency_hz, _mode(ref, "1st tower FA").frequency_hz)
    return out


def _iced_blade(lesson: Lesson) -> dict:
    res, ref = _with_reference(lesson)
    ss, ss_ref = _mode(res, "1st tower SS"), _mode(ref, "1st tower SS")
    return {"share_1p": Computed(_inertial_share(res, ss, 1), 1e-8),
            "share_2p": Computed(_inertial_share(res, ss, 2), 1e-10),
            "share_1p_iso": Computed(_inertial_share(ref, ss_ref, 1), 1e-12),
            "f_tower_ss": Computed(ss.frequency_hz, ss_ref.frequency_hz),
            "f_tower_fa": Computed(_mode(res, "1st tower FA").frequency_hz, _mode(ref, "1st tower FA").frequency_hz)}


def map_axes(lesson: Lesson) -> tuple:
    """The (x, y) :class:`engine.sweep.stability_map.MapAxis` of a map lesson's view settings."""
    from engine.sweep.stability_map import MapAxis
    v = lesson.view_settings
    return tuple(MapAxis(v[f"{a}_axis"], np.linspace(v[f"{a}_min"], v[f"{a}_max"], int(v[f"{a}_points"])))
                 for a in ("x", "y"))


def _stability_map(lesson: Lesson, result=None) -> dict:
    from engine.sweep.stability_map import stability_map
    model = lesson.engine_model()
    if result is not None:
        smap = result
        x, y = smap.x, smap.y
    else:
        x, y = map_axes(lesson)
        smap = stability_map(model, x, y, lesson.method)
    least = smap.least_damped
    out = {}
    iy = int(np.argmin(np.abs(y.values - lesson.view_settings["reference_y"])))
    for key, xv in lesson.view_settings["reference_x"].items():
        ix = int(np.argmin(np.abs(x.values - xv)))
        col = analyse(model.at(x.name, x.values[ix]).at(y.name, y.values[iy]), "coleman")
        out[key] = Computed(float(least.damping_ratio[iy, ix]), min(m.damping_ratio for m in col.modes))
    # off the isotropic row the least-damped mode is the exact (Floquet) one, not the Coleman average
    ix = int(np.argmin(np.abs(x.values - lesson.view_settings["reference_x"]["zeta_iso_high"])))
    iy_far = int(np.argmax(np.abs(y.values - lesson.view_settings["reference_y"])))
    flo = analyse(model.at(x.name, x.values[ix]).at(y.name, y.values[iy_far]), lesson.method)
    out["zeta_aniso"] = Computed(float(least.damping_ratio[iy_far, ix]), min(m.damping_ratio for m in flo.modes))
    return out


def _iea15mw_campbell(lesson: Lesson) -> dict:
    model = lesson.engine_model()
    blade = model.structure.basis.blade_frequencies_hz
    point = model.at("wind_speed", lesson.view_settings["check_wind_speed"])
    col, flo = analyse(point, "coleman"), analyse(point, "floquet")
    out = {"flap1_blade_report": Computed(float(blade[0])), "flap1_blade_deck": Computed(float(blade[0]))}
    for key, label in (("tower_fa", "1st tower FA"), ("flap_s", "1st flap S"), ("edge_bw", "1st edge BW")):
        out[f"f_{key}"] = Computed(_mode(flo, label).frequency_hz, _mode(col, label).frequency_hz)
    # the Campbell diagram: the sweep's tracked 1st tower FA at the checked wind speed is that mode
    from engine.sweep.campbell import model_campbell
    speeds = [float(v) for v in lesson.view_settings["campbell_wind_speeds"]]
    camp = model_campbell(model, speeds, "wind_speed", lesson.method)
    i = speeds.index(float(lesson.view_settings["check_wind_speed"]))
    k = list(camp.labels).index("1st tower FA")
    out["f_tower_fa_campbell"] = Computed(float(camp.frequency_hz[k][i]), _mode(col, "1st tower FA").frequency_hz)
    return out


#: lesson id -> computation (lesson -> key -> Computed; the views computed on request also take
#: ``result``, that view's own result to compare instead of computing it)
COMPUTATIONS: dict = {
    "isotropic-flapwise": _isotropic_flapwise,
    "floquet-identification": _floquet_identification,
    "anisotropic-mode-shapes": _anisotropic_shapes,
    "anisotropic-frequency-response": _anisotropic_response,
    "edgewise-identification": _edgewise_identification,
    "edgewise-damping-trend": _edgewise_damping_trend,
    "edgewise-stiffness-trend": _edgewise_stiffness_trend,
    "edgewise-softening-trend": _edgewise_softening_trend,
    "nrel5mw-standstill": _nrel5mw_standstill,
    "nrel5mw-extreme-shear": _extreme_shear,
    "iced-blade": _iced_blade,
    "stability-map": _stability_map,
    "iea15mw-campbell": _iea15mw_campbell,
}


#: lessons whose compared values can come from their view's own result (the page's run): lesson
#: id -> the type of result it takes (an IdentificationStudy, a StabilityMap, a FrequencyResponse)
TAKES_RESULT = {"anisotropic-frequency-response": "FrequencyResponse", "edgewise-identification": "IdentificationStudy",
                "edgewise-damping-trend": "IdentificationStudy", "edgewise-stiffness-trend": "IdentificationStudy",
                "edgewise-softening-trend": "IdentificationStudy",
                "stability-map": "StabilityMap"}


def compute_values(lesson: Lesson, result=None) -> dict:
    """key -> :class:`Computed` of every expected value of ``lesson``; ``result``: the lesson
    view's own result (the identification study, stability map or frequency response the page
    computed with the lesson's settings; :data:`TAKES_RESULT`) compared instead of recomputing it
    (the references are computed here either way)."""
    fn: Optional[Callable] = COMPUTATIONS.get(lesson.id)
    if fn is None:
        raise InputError(f"lesson {lesson.id!r} has no computation")
    if result is not None:
        wanted = TAKES_RESULT.get(lesson.id)
        if wanted is None or type(result).__name__ != wanted:
            raise InputError(f"lesson {lesson.id!r} compares {wanted or 'no view result'}, "
                             f"got {type(result).__name__}")
        values = fn(lesson, result=result)
    else:
        values = fn(lesson)
    missing = [e.key for e in lesson.expected if e.key not in values]
    if missing:
        raise RuntimeError(f"lesson {lesson.id!r}: the computation did not return {', '.join(missing)}")
    return values


def check_lesson(lesson: Lesson, result=None) -> LessonCheck:
    """Compute the lesson's values through the engine and compare each with its reference
    (``result``: the lesson view's own result, :func:`compute_values`)."""
    values = compute_values(lesson, result)
    rows = []
    for e in lesson.expected:
        c = values[e.key]
        reference = float(e.value) if e.value is not None else c.reference
        if reference is None:
            raise RuntimeError(f"lesson {lesson.id!r}: value {e.key!r} has no published or computed reference")
        computed = float(c.value)
        rows.append(ComparedValue(e, float(reference), computed, computed - float(reference),
                                  e.holds(computed, float(reference))))
    return LessonCheck(lesson.id, tuple(rows))
