"""Resonances and peaks of a frequency response, attributed to modes and harmonics.

Every pole of the harmonic transfer function (engine.methods.forced_response) is a copy of a mode,
exponent ``mu = sigma_k +/- i omega_k`` (the identified exponent or its conjugate), shifted by
``n Omega``: it resonates at the excitation frequency

.. math:: w = s\\,\\omega_k + n\\,\\Omega, \\qquad s = \\pm 1,

written "1st FW - 2P" (s = +1, n = -2) or "2P - 1st FW" (s = -1, n = 2); n = 0 is the mode
itself, n != 0 a side band (only an anisotropic rotor, or a rotating-frame input or output, has
them). A pole is matched to the mode of a :class:`~engine.modal.results.ModalResult` (for its label)
by the exponent; a pole that matches no reported mode (a non-oscillating or unreported one) is
named by its frequency. A peak (a local maximum of an output's RMS over excitation frequency) is
attributed to a pole in resonance there: its candidates are the poles whose term matters at the
peak, each at a distance ``|w - Im p| / |Re p|`` in half-bandwidths (``|Re p|`` is the half-width
of the resonance at half power). Each output's peaks are attributed one-to-one (an optimal
assignment, :func:`scipy.optimize.linear_sum_assignment`, of least total distance), so two close
peaks share a label only when no distinct candidate remains (more maxima than resonances there);
such a peak names both its candidates with their distances, and every peak keeps its other
candidates (:attr:`ResponsePeak.alternatives`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["Resonance", "Attribution", "ResponsePeak", "resonances", "find_peaks", "assign_one_to_one",
           "MIN_RELATIVE_HEIGHT", "MAX_ALTERNATIVES"]

#: resonances and peaks below this fraction of the largest are not reported (round-off level terms)
MIN_RELATIVE_HEIGHT = 1e-8
#: other candidate attributions kept per peak
MAX_ALTERNATIVES = 2


@dataclass(frozen=True)
class Resonance:
    """One excited pole: the excitation frequency at which a mode (or a side band of it) resonates.

    Attributes
    ----------
    frequency_hz : float
        Resonant excitation frequency Im p / (2 pi), Hz.
    damping_ratio : float
        -Re p / |p| of the pole.
    mode_index : int or None
        Index into the modal result's modes (None: no reported mode matches).
    label : str
        The mode's label (or "mode at X Hz").
    sign : int
        s = +1 (w = omega_k + n Omega) or -1 (w = n Omega - omega_k).
    harmonic : int
        n.
    expression : str
        "1st FW - 2P", "2P - 1st FW", "1st FW" (n = 0).
    weight : float
        Peak height estimate |residue| / |Re p| over the outputs, relative to the largest.
    pole : int
        Index of the pole in the pole-residue form.
    """

    frequency_hz: float
    damping_ratio: float
    mode_index: Optional[int]
    label: str
    sign: int
    harmonic: int
    expression: str
    weight: float
    pole: int

    @property
    def is_side_band(self) -> bool:
        return self.harmonic != 0 or self.sign < 0

    @property
    def text(self) -> str:
        return f"{self.frequency_hz:.3g} Hz = {self.expression}"


@dataclass(frozen=True)
class Attribution:
    """A candidate resonance of a peak and its distance ``|w - Im p| / |Re p|`` from the peak in
    half-bandwidths of the resonance (``|Re p|``, rad/s: the half-width at half power)."""

    resonance: Resonance
    detuning_half_bandwidths: float

    @property
    def label(self) -> str:
        return self.resonance.label

    @property
    def text(self) -> str:
        return f"{self.resonance.expression} ({self.detuning_half_bandwidths:.3g} half-bandwidths off)"


@dataclass(frozen=True)
class ResponsePeak:
    """A local maximum of one output's RMS over excitation frequency, attributed to a resonance.

    Attributes
    ----------
    coordinate : str
        The output.
    frequency_hz : float
        Excitation frequency of the maximum (grid point), Hz.
    rms : float
        RMS response there.
    resonance : Resonance
        The pole attributed to the maximum (one-to-one among the output's peaks, module docstring).
    text : str
        "0.41 Hz = 1st FW - 2P".
    detuning_half_bandwidths : float
        |peak - resonance frequency| in half-bandwidths |Re p| of the resonance (half-width at half
        power): below about 1 the peak is that resonance; larger, it is a maximum shaped by several
        (e.g. a broad peak split by a lightly damped mode nearby).
    alternatives : tuple of Attribution
        The other candidate resonances of the peak, nearest first (at most :data:`MAX_ALTERNATIVES`).
    unique : bool
        No nearer peak of the output has the same resonance. A peak that shares its resonance
        (more maxima than resonances there, e.g. a shoulder beside a lightly damped mode) reads
        "0.397 Hz ≈ 1st FW - 2P (8.7 half-bandwidths off) or 1st BW (30.8 half-bandwidths off)".
    """

    coordinate: str
    frequency_hz: float
    rms: float
    resonance: Resonance
    text: str
    detuning_half_bandwidths: float = 0.0
    alternatives: tuple = ()
    unique: bool = True

    @property
    def label(self) -> str:
        return self.resonance.label

    @property
    def harmonic(self) -> int:
        return self.resonance.harmonic

    @property
    def mode_index(self) -> Optional[int]:
        return self.resonance.mode_index


def _expression(label: str, sign: int, n: int) -> str:
    if sign > 0:
        return label if n == 0 else f"{label} {'+' if n > 0 else '-'} {abs(n)}P"
    return f"{n}P - {label}" if n != 0 else f"-{label}"


def _match(mu: complex, n: int, modes, rotor_speed: float):
    """(mode index, sign, harmonic) of exponent ``mu`` shifted by ``n``; None if no mode matches."""
    best = None
    tol = 1e-3 * (abs(mu) + rotor_speed) + 1e-9
    for k, m in enumerate(modes):
        lam = complex(m.eigenvalue)
        for s in (1, -1):
            target = complex(lam.real, s * lam.imag)
            shift = 0 if rotor_speed == 0 else int(round((mu.imag - target.imag) / rotor_speed))
            for q in {0, shift}:  # the same copy first, then a copy shifted by whole rotor speeds
                d = abs(mu - (target + 1j * q * rotor_speed)) + (0.0 if q == 0 else tol * 1e-3)
                if d < tol and (best is None or d < best[0]):
                    best = (d, k, s, n + q)
    return None if best is None else best[1:]


def resonances(poles, modes, f_min_hz: float = -np.inf, f_max_hz: float = np.inf) -> tuple:
    """The excited poles of a :class:`~engine.methods.forced_response.PoleResidues` resonating in
    [f_min_hz, f_max_hz], attributed to ``modes`` (a sequence of Mode, may be empty), sorted by
    frequency."""
    if poles.poles.size == 0:
        return ()
    om = poles.rotor_speed
    size = np.sqrt((np.abs(poles.residues) ** 2).sum(axis=(1, 2)))
    height = size / np.maximum(np.abs(poles.poles.real), 1e-12 * (np.abs(poles.poles) + om + 1e-300))
    top = float(height.max()) or 1.0
    out = []
    for q in np.flatnonzero(height > MIN_RELATIVE_HEIGHT * top):
        f = float(poles.poles[q].imag / (2 * np.pi))
        if not (f_min_hz <= f <= f_max_hz) or f < 0:
            continue
        mu = complex(poles.exponents[q])
        n = int(poles.shifts[q])
        hit = _match(mu, n, modes, om)
        if hit is None:
            label, k, s, n_k = f"mode at {abs(mu.imag) / (2 * np.pi):.3g} Hz", None, 1 if mu.imag >= 0 else -1, n
        else:
            k, s, n_k = hit
            label = modes[k].label or f"mode {k}"
        p = complex(poles.poles[q])
        out.append(Resonance(frequency_hz=f, damping_ratio=float(-p.real / abs(p)) if p else 0.0,
                             mode_index=k, label=label, sign=int(s), harmonic=int(n_k),
                             expression=_expression(label, s, n_k), weight=float(height[q] / top), pole=int(q)))
    return tuple(sorted(out, key=lambda r: r.frequency_hz))


#: poles whose term at a peak is below this fraction of the largest term do not compete for it
_MIN_SHARE = 1e-3
#: assignment cost of a pole that is no candidate of a peak
_NOT_A_CANDIDATE = 1e12


def _candidates(poles, w: float, output: int, by_pole: dict) -> dict:
    """Pole -> distance from w in half-bandwidths |Re p|, of the poles whose term matters at w
    (at least :data:`_MIN_SHARE` of the largest; a small resonance on the skirt of a large one is
    still its own peak)."""
    contrib = poles.contributions(w, output)
    qs = [int(q) for q in np.flatnonzero(contrib >= _MIN_SHARE * contrib.max()) if int(q) in by_pole]
    if not qs:
        return {}
    p = poles.poles[qs]
    detuning = np.abs(p.imag - w) / np.maximum(np.abs(p.real), 1e-12 * (np.abs(p) + 1e-300))
    return dict(zip(qs, (float(d) for d in detuning)))


def assign_one_to_one(candidates: list) -> list:
    """One pole per peak (``candidates[i]``: pole -> distance): the one-to-one assignment of least
    total distance; a peak left without a distinct candidate takes its nearest."""
    from scipy.optimize import linear_sum_assignment
    pole_list = sorted({q for c in candidates for q in c})
    cost = np.array([[c.get(q, _NOT_A_CANDIDATE) for q in pole_list] for c in candidates])
    chosen = [min(c, key=c.get) for c in candidates]
    rows, cols = linear_sum_assignment(cost)
    for i, k in zip(rows, cols):
        if cost[i, k] < _NOT_A_CANDIDATE:
            chosen[i] = pole_list[k]
    return chosen


def find_peaks(poles, rms: np.ndarray, frequencies_hz: np.ndarray, output: int, resonance_list) -> tuple:
    """Local maxima of ``rms`` (F,) of output ``output`` over ``frequencies_hz``, attributed
    one-to-one to the resonances in resonance there (module docstring)."""
    rms = np.asarray(rms, dtype=float)
    if rms.size < 3 or not np.isfinite(rms).all() or rms.max() <= 0:
        return ()
    import scipy.signal  # only here: its import costs more than the rest of a response
    idx, _ = scipy.signal.find_peaks(rms, height=MIN_RELATIVE_HEIGHT * float(rms.max()))
    by_pole = {r.pole: r for r in resonance_list}
    name = poles.output_names[output]
    found = [(int(i), c) for i in idx if (c := _candidates(poles, 2 * np.pi * float(frequencies_hz[i]), output,
                                                             by_pole))]
    if not found:
        return ()
    chosen = assign_one_to_one([c for _, c in found])
    nearest = {}  # pole -> index of its nearest peak among those it is attributed to
    for n, ((_, cand), q) in enumerate(zip(found, chosen)):
        if q not in nearest or cand[q] < found[nearest[q]][1][q]:
            nearest[q] = n
    out = []
    for n, ((i, cand), q) in enumerate(zip(found, chosen)):
        f = float(frequencies_hz[i])
        res = by_pole[q]
        others = tuple(Attribution(by_pole[r], d) for d, r in sorted((d, r) for r, d in cand.items() if r != q))
        unique = nearest[q] == n
        if unique:
            text = f"{f:.3g} Hz = {res.expression}"
        else:  # more maxima than resonances here: both candidates with their distances
            text = " or ".join([f"{f:.3g} Hz ≈ {Attribution(res, cand[q]).text}"]
                               + [a.text for a in others[:1]])
        out.append(ResponsePeak(coordinate=name, frequency_hz=f, rms=float(rms[i]), resonance=res, text=text,
                                detuning_half_bandwidths=cand[q], alternatives=others[:MAX_ALTERNATIVES],
                                unique=unique))
    return tuple(out)
