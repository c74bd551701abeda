"""Harmonic spectrum of one identified mode, with the whirl direction of every blade harmonic.

The identified periodic mode shape of mode k (METHODS.md, "Identifying the modal frequency") is

.. math:: x(t) = \\sum_j U_j\\, e^{(\\lambda_k + i j \\Omega) t},

so harmonic j is seen at the response frequency (omega_k + j Omega) / (2 pi) (signed, Hz). The
spectrum reports, for every position coordinate in physical and in multi-blade coordinates, the
amplitude |U_j| relative to the largest amplitude of the mode (over both coordinate sets and all
harmonics) and the phase arg U_j (rad), and for every blade-local coordinate the whirl letter of
each harmonic (:func:`engine.modal.whirl.blade_harmonic_whirl`) where its largest blade amplitude
exceeds :data:`WHIRL_THRESHOLD` of that largest amplitude (blank below: numerical noise).

The CLI's ``spectrum`` document and the dashboard's spectrum plot and whirl table format this
product; they compute nothing themselves.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.core.validation import InputError
from engine.modal.labels import state_label
from engine.modal.whirl import blade_harmonic_whirl

__all__ = ["WHIRL_THRESHOLD", "CoordinateSpectrum", "ModeSpectrum", "mode_spectrum"]

#: a blade harmonic gets a whirl letter when its largest blade amplitude exceeds this fraction of
#: the largest amplitude of the mode's spectrum
WHIRL_THRESHOLD = 1e-3


@dataclass(frozen=True)
class CoordinateSpectrum:
    """Spectrum of one position coordinate over the harmonics of a :class:`ModeSpectrum`.

    ``coefficients`` are the complex U_j (the mode's normalisation), ``amplitude`` = |U_j| / max|U|
    (max over the whole mode spectrum), ``phase`` = arg U_j in rad; ``label`` the coordinate in
    words (:func:`engine.modal.labels.state_label`: ``1st flap collective``, ``1st flap, blade 2``)."""

    name: str
    multiblade: bool
    coefficients: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    label: str = ""


@dataclass(frozen=True)
class ModeSpectrum:
    """Harmonic spectrum of mode ``mode_index`` of a result.

    Attributes
    ----------
    harmonics : ndarray of int (J,)
        Harmonic indices j, |j| <= max_harmonic.
    response_frequency_hz : ndarray (J,)
        (omega_k + j Omega) / (2 pi), Hz, signed.
    physical, multiblade : tuple of CoordinateSpectrum
        Position coordinates in the rotating (physical) and in multi-blade coordinates.
    whirl : dict
        Blade-local coordinate name (e.g. ``flap``) -> tuple of ``S``/``BW``/``FW`` (``S``/``alt``
        for two blades) or "" (below :data:`WHIRL_THRESHOLD`) per harmonic, classified from the
        signed coefficient (:func:`engine.modal.whirl.blade_harmonic_whirl`).
    """

    mode_index: int
    label: str
    frequency_hz: float
    rotor_speed: float
    harmonics: np.ndarray
    response_frequency_hz: np.ndarray
    physical: tuple
    multiblade: tuple
    whirl: dict

    def coordinates(self, multiblade: bool = False) -> tuple:
        """The physical (default) or multi-blade coordinate spectra."""
        return self.multiblade if multiblade else self.physical

    def whirl_of(self, local: str, j: int) -> str:
        """Whirl letter of harmonic ``j`` of blade coordinate ``local`` ("" if blank or not reported)."""
        hits = np.flatnonzero(self.harmonics == j)
        return self.whirl[local][int(hits[0])] if hits.size and local in self.whirl else ""


def mode_spectrum(result, mode_index: int, max_harmonic: int = 12) -> ModeSpectrum:
    """The :class:`ModeSpectrum` of ``result.modes[mode_index]`` (a ModalResult) for |j| <= max_harmonic."""
    n_modes = len(result.modes)
    if not (isinstance(mode_index, (int, np.integer)) and 0 <= mode_index < n_modes):
        raise InputError(f"mode_index must be in [0, {n_modes - 1}] (index into the modes list), got {mode_index}")
    if not (isinstance(max_harmonic, (int, np.integer)) and max_harmonic >= 0):
        raise InputError(f"max_harmonic must be an integer >= 0, got {max_harmonic!r}")
    mode = result.modes[mode_index]
    pos = list(result.position_indices)
    full_phys = mode.physical_spectrum[:, pos]
    full_mb = mode.multiblade_spectrum[:, pos]
    top = max(np.abs(full_phys).max(initial=0.0), np.abs(full_mb).max(initial=0.0))
    top = top if top > 0 else 1.0
    sel = np.abs(mode.harmonics) <= max_harmonic
    phys = mode.physical_spectrum[sel]
    mb = mode.multiblade_spectrum[sel]

    def coordinate(i, values, multiblade):
        c = result.states[i].coordinate
        name = result.multiblade_names[i] if multiblade else result.state_names[i]
        label = (state_label(name, n_blades=n_blades) if multiblade and c.is_blade
                 else state_label(name, c.local, c.blade, n_blades))
        return CoordinateSpectrum(name=name, multiblade=multiblade, coefficients=values,
                                  amplitude=np.abs(values) / top, phase=np.angle(values), label=label)

    n_blades = max([s.coordinate.blade or 0 for s in result.states] + [1])

    whirl = {}
    for local, idx in result.blade_groups().items():
        if len(idx) < 2:
            continue
        rows = phys[:, idx]
        whirl[local] = tuple(blade_harmonic_whirl(row) if np.abs(row).max() > WHIRL_THRESHOLD * top else ""
                             for row in rows)
    return ModeSpectrum(
        mode_index=int(mode_index), label=mode.label, frequency_hz=mode.frequency_hz,
        rotor_speed=float(result.rotor_speed), harmonics=mode.harmonics[sel].astype(int),
        response_frequency_hz=mode.response_frequencies_hz(result.rotor_speed)[sel],
        physical=tuple(coordinate(i, phys[:, i], False) for i in pos),
        multiblade=tuple(coordinate(i, mb[:, i], True) for i in pos),
        whirl=whirl)
