"""Frequency response of a periodic system: inputs and outputs by name, RMS curves, attributed peaks.

METHODS.md, "Forced response of a periodic system". A unit harmonic generalised force
``f cos(w t)`` on the named input coordinates (N for a coordinate in m, N m for one in rad; several
inputs are summed) produces the steady multi-harmonic response of every output coordinate

.. math:: y(t) = \\mathrm{Re} \\sum_j Y_j(w)\\, e^{i (w + j\\Omega) t},

computed from the diagonalised Hill hypermatrix in pole-residue form
(:mod:`engine.methods.forced_response`): one eigen-decomposition per operating point, then all
excitation frequencies by one matrix product. The RMS over time is
``sqrt(sum_j |Y_j|^2 / 2)`` (exact when no two response frequencies |w + j Omega| coincide, i.e.
w not a multiple of Omega/2). Its local maxima are the peaks, each attributed to a mode and
harmonic (:mod:`engine.methods.response_peaks`): "0.41 Hz = 1st FW - 2P".

Outputs are any state of the system (positions ``theta_1``, ``tilt``; velocities ``tilt_dot``) or a
multi-blade coordinate (``flap:a0``, ``flap:a1``, ``flap:b1``; engine.core.coleman).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Optional, Sequence, Union

import numpy as np

from engine.core.system import PeriodicSystem
from engine.core.validation import InputError, require
from engine.methods.forced_response import (HillExpansion, PoleResidues, force_input, hill_expansion, response_rms,
                                            output_specs, pole_residues)
from engine.methods.response_peaks import Attribution, Resonance, ResponsePeak, find_peaks, resonances

__all__ = ["OutputResponse", "FrequencyResponse", "frequency_response", "input_names", "output_names", "check_outputs",
           "check_inputs", "check_frequencies", "frequency_grid", "MAX_FREQUENCIES", "MAX_OUTPUTS", "CONDITION_WARNING"]

#: most excitation frequencies of one response (the CLI's ``--frequencies`` COUNT, the dashboard's
#: "Frequencies")
MAX_FREQUENCIES = 10000
#: highest excitation frequency (Hz): far above any structural mode of a rotor, and low enough that
#: the harmonics w + jW of the expansion stay finite
MAX_FREQUENCY_HZ = 1.0e4
#: most outputs of one response
MAX_OUTPUTS = 64
#: eigenvector condition number above which a result carries a warning
CONDITION_WARNING = 1e8


@dataclass(frozen=True)
class OutputResponse:
    """Steady response of one output coordinate.

    Attributes
    ----------
    coordinate : str
    harmonics : ndarray of int (J,)
        j: harmonic j is at the response frequency w + j Omega.
    coefficients : ndarray (F, J) complex
        Y_j per unit input (m or rad per N or N m; per second for velocity states).
    """

    coordinate: str
    harmonics: np.ndarray
    coefficients: np.ndarray
    #: excitation frequencies w (rad/s, (F,)) and Omega (rad/s): where response frequencies coincide
    excitation: np.ndarray = None
    rotor_speed: float = 0.0

    @property
    def amplitude(self) -> np.ndarray:
        """|Y_j|, (F, J): amplitude of the real response at |w + j Omega|."""
        return np.abs(self.coefficients)

    @property
    def phase_deg(self) -> np.ndarray:
        """arg Y_j in degrees relative to the input cos(w t) (blade 1 at azimuth 0 at t = 0), (F, J)."""
        return np.degrees(np.angle(self.coefficients))

    @property
    def rms(self) -> np.ndarray:
        """RMS over time of the real response, (F,): sqrt(sum_j |Y_j|^2 / 2) where the response
        frequencies |w + j Omega| are distinct, exact where they coincide (:func:`response_rms`)."""
        if self.excitation is None:
            return np.sqrt(0.5 * (np.abs(self.coefficients) ** 2).sum(axis=1))
        return response_rms(self.coefficients, self.excitation, self.rotor_speed, self.harmonics)


@dataclass(frozen=True)
class FrequencyResponse:
    """Result of :func:`frequency_response`.

    Attributes
    ----------
    frequencies_hz : ndarray (F,)
        Excitation frequencies, Hz.
    rotor_speed : float
        Omega, rad/s.
    inputs : dict
        Input name -> amplitude (generalised force in N or N m, or 1.0 for an input vector).
    outputs : tuple of OutputResponse
    harmonics : ndarray of int (J,)
    peaks : tuple of ResponsePeak
        Local maxima of every output's RMS, by output then frequency.
    resonances : tuple of Resonance
        Every excited pole resonating in the frequency range (modal frequencies and side bands),
        sorted by frequency: the markers of a plot.
    n_harmonics : int
        Truncation of the expansion.
    hypermatrix_size : int
    coleman : bool
        Expanded in multi-blade coordinates.
    model : str
    method : str
        The modal method of the peak labels ("" without).
    isotropic : bool or None
        The modal result's isotropy (None without a modal result).
    condition : float
        Condition number of the hypermatrix's eigenvector matrix (the modal sum loses about
        log10 of it in digits).
    message : str
        A warning when that condition is above :data:`CONDITION_WARNING` (a nearly defective
        hypermatrix: repeated, coupled modes), else "".
    """

    frequencies_hz: np.ndarray
    rotor_speed: float
    inputs: dict
    outputs: tuple
    harmonics: np.ndarray
    peaks: tuple
    resonances: tuple
    n_harmonics: int
    hypermatrix_size: int
    coleman: bool
    model: str = ""
    method: str = ""
    isotropic: Optional[bool] = None
    condition: float = 1.0
    message: str = ""

    def output(self, name: str) -> OutputResponse:
        for o in self.outputs:
            if o.coordinate == name:
                return o
        raise InputError(f"no output {name!r}; outputs: {', '.join(o.coordinate for o in self.outputs)}")

    def response_frequencies_hz(self) -> np.ndarray:
        """(w + j Omega) / (2 pi) for every (frequency, harmonic), Hz (signed), (F, J)."""
        return self.frequencies_hz[:, None] + self.harmonics[None, :] * self.rotor_speed / (2 * np.pi)

    def peaks_of(self, name: str) -> tuple:
        return tuple(p for p in self.peaks if p.coordinate == name)


def input_names(system: PeriodicSystem) -> list:
    """Names accepted as generalised-force inputs: the position coordinates."""
    return [c.name for c in system.coordinates]


def output_names(system: PeriodicSystem) -> list:
    """Names accepted as outputs: every state, then the multi-blade coordinates."""
    from engine.core.coleman import ColemanTransform
    names = list(system.state_names)
    try:
        names += [m for m in ColemanTransform(system).state_names if m not in names]
    except InputError:
        pass
    return names


def check_inputs(names: Sequence[str], valid: Sequence[str]) -> list:
    """The input names, checked: at least one, each one of ``valid`` (InputError listing them). The
    one check of input names: here for the coordinates of a system, in
    :func:`engine.sysid.model_response.response_inputs` for a model's coordinates and point forces."""
    require(not isinstance(names, str), "inputs must be a list of names or a mapping name -> amplitude")
    names = list(names)
    require(len(names) > 0, "give at least one input")
    for name in names:
        if name not in valid:
            raise InputError(f"unknown input coordinate {name!r}; choose one of {', '.join(valid)}")
    return names


def check_outputs(system: PeriodicSystem, outputs: Sequence[str]) -> list:
    """The output names, checked (count, known names: InputError listing the valid ones)."""
    outputs = list(outputs)
    require(1 <= len(outputs) <= MAX_OUTPUTS, f"outputs: give 1 to {MAX_OUTPUTS} output coordinates, "
                                              f"got {len(outputs)}")
    valid = output_names(system)
    for name in outputs:
        if name not in valid:
            raise InputError(f"unknown output coordinate {name!r}; choose one of {', '.join(valid)}")
    return outputs


InputSpec = Union[Mapping[str, Union[float, Callable]], Sequence[str]]


def _input_vector(system: PeriodicSystem, inputs: InputSpec):
    """One b(psi) for all inputs (summed) and the {name: amplitude} record."""
    if isinstance(inputs, Mapping):
        items = list(inputs.items())
        require(len(items) > 0, "give at least one input")
        named = [name for name, value in items if not callable(value)]
        if named:
            check_inputs(named, input_names(system))
    else:
        items = [(name, 1.0) for name in check_inputs(inputs, input_names(system))]
    forces, vectors, record = {}, [], {}
    for name, value in items:
        if callable(value):
            vectors.append(value)
            record[name] = 1.0
            continue
        forces[name] = forces.get(name, 0.0) + float(value)
        record[name] = forces[name]
    parts = ([force_input(system, forces)] if forces else []) + vectors

    def b(psi):
        return sum(np.asarray(p(psi), dtype=float) for p in parts)

    return b, record


def _check_count(count: int) -> None:
    require(1 <= count <= MAX_FREQUENCIES,
            f"frequencies: give 1 to {MAX_FREQUENCIES} excitation frequencies, got {count}")


def check_frequencies(frequencies_hz) -> np.ndarray:
    """The excitation frequencies (Hz) as an array; InputError when empty, too many, negative or
    not finite (checked before anything is built)."""
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    require(f.ndim == 1, f"frequencies must be a list of values, got an array of shape {f.shape}")
    _check_count(f.size)
    require(bool(np.isfinite(f).all()) and bool((f >= 0).all()) and bool((f <= MAX_FREQUENCY_HZ).all()),
            f"frequencies must be finite and in [0, {MAX_FREQUENCY_HZ:g}] Hz")
    return f


def frequency_grid(start_hz, stop_hz, count) -> np.ndarray:
    """``count`` evenly spaced excitation frequencies from ``start_hz`` to ``stop_hz`` (Hz): the
    range of the CLI's ``--frequencies START:STOP:COUNT`` and of the dashboard's From/To/Frequencies,
    checked here for both (count in [1, :data:`MAX_FREQUENCIES`], finite, >= 0 Hz, start < stop
    unless a single frequency), before anything is built."""
    if isinstance(count, (bool, np.bool_)) or not isinstance(count, (int, np.integer)):
        raise InputError(f"frequencies: the count must be an integer, got {count!r}")
    _check_count(int(count))
    lo, hi = float(start_hz), float(stop_hz)
    require(np.isfinite(lo) and np.isfinite(hi) and 0 <= lo <= MAX_FREQUENCY_HZ and 0 <= hi <= MAX_FREQUENCY_HZ,
            f"frequencies must be finite and in [0, {MAX_FREQUENCY_HZ:g}] Hz, got {lo:g} to {hi:g} Hz")
    require(lo < hi or (lo == hi and count == 1),
            f"frequencies: the range needs from < to (from = to for a single frequency), got {lo:g} to {hi:g} Hz")
    return np.linspace(lo, hi, int(count))


def frequency_response(system: PeriodicSystem, inputs: InputSpec, outputs: Sequence[str], frequencies_hz, *,
                       n_harmonics: Optional[int] = None, modes=None,
                       expansion: Optional[HillExpansion] = None) -> FrequencyResponse:
    """Frequency response of ``outputs`` to a unit harmonic input on ``inputs`` (module docstring).

    Parameters
    ----------
    system : PeriodicSystem
    inputs : list of str or mapping
        Input coordinates (unit generalised force each, summed; a name given twice counts twice),
        or name -> amplitude (N or N m), or name -> callable ``psi -> b`` (P, N) for an input vector
        of the caller's own (e.g. a point force).
    outputs : list of str
        States or multi-blade coordinates (:func:`output_names`), at most :data:`MAX_OUTPUTS`.
    frequencies_hz : array
        Excitation frequencies >= 0, Hz (at most :data:`MAX_FREQUENCIES`).
    n_harmonics : int, optional
        Truncation of the expansion (default: :func:`~engine.methods.forced_response.hill_expansion`'s).
    modes : ModalResult, optional
        Modal result of the same system for the peak labels (default: Floquet analysis).
    expansion : HillExpansion, optional
        A diagonalisation of the same system to reuse (e.g. for several inputs).
    """
    f = check_frequencies(frequencies_hz)
    outputs = check_outputs(system, outputs)
    b, record = _input_vector(system, inputs)
    ex = expansion if expansion is not None else hill_expansion(system, n_harmonics)
    specs = output_specs(ex, outputs)
    pr: PoleResidues = pole_residues(ex, b, specs)
    y = pr.evaluate(2 * np.pi * f)  # (F, O, J)
    w = 2 * np.pi * np.asarray(f, dtype=float)
    outs = tuple(OutputResponse(coordinate=name, harmonics=pr.harmonics, coefficients=y[:, i, :], excitation=w,
                                rotor_speed=float(system.rotor_speed))
                 for i, name in enumerate(outputs))
    if modes is None:
        from engine.methods.registry import analyze
        modes = analyze(system, "floquet")
    mode_list = tuple(modes.modes) if hasattr(modes, "modes") else tuple(modes)
    every = resonances(pr, mode_list)
    peaks = []
    for i, o in enumerate(outs):
        peaks += find_peaks(pr, o.rms, f, i, every)
    in_range = tuple(r for r in every if f.min() <= r.frequency_hz <= f.max())
    message = ""
    if ex.condition > CONDITION_WARNING:
        message = (f"the harmonic expansion is nearly defective (eigenvector condition {ex.condition:.1e}): "
                   f"the response may lose about {int(np.log10(ex.condition))} digits")
    return FrequencyResponse(frequencies_hz=f, rotor_speed=ex.rotor_speed, inputs=record, outputs=outs,
                             harmonics=pr.harmonics, peaks=tuple(peaks), resonances=in_range,
                             n_harmonics=ex.n_harmonics, hypermatrix_size=ex.size, coleman=ex.coleman,
                             model=system.name, method=str(getattr(modes, "method", "")),
                             isotropic=None if getattr(modes, "isotropic", None) is None else bool(modes.isotropic),
                             condition=ex.condition, message=message)


__all__ += ["Resonance", "ResponsePeak", "Attribution"]
