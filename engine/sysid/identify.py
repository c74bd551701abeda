"""One entry point for identification from signals: ``identify(record, method=..., rank=...)``.

Methods (registry ``IDENTIFICATION_METHODS``):

- ``pfa-cpp``: Coleman post-processing of the blade signals, then partial Floquet analysis with one
  Hankel column per sample (time-invariant); the standard choice for an isotropic rotor.
- ``pfa``: partial Floquet analysis of the raw signals with one column per rotor period (periodic
  system); needs several revolutions; frequencies resolved by the harmonic index.
- ``pfa-lti``: raw signals, one column per sample, treating the periodic system as time-invariant
  (a deliberately naive variant: shows how the energy spreads over more singular values).

Each identification ends with a signal synthesis (:mod:`.synthesis`) giving the amplitudes of every
mode in every analysed signal and the fit error.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from engine.core.coleman import multiblade_inverse, multiblade_matrix
from engine.modal.labels import default_label, dominant_component
from engine.modal.results import ExponentProperties, ModeListProperties
from engine.modal.whirl import whirl_amplitudes
from engine.core.units import finite_or_none
from engine.core.validation import check_choice
from engine.sysid.cpp import coleman_post_process
from engine.sysid.pfa import PFAResult, oscillating_modes, partial_floquet_analysis
from engine.sysid.signals import SignalRecord
from engine.sysid.synthesis import SynthesisResult, synthesize
from engine.core.blas_threads import single_threaded_blas

__all__ = ["IdentifiedMode", "IdentificationResult", "identify", "IDENTIFICATION_METHODS"]

#: method -> (Coleman post-processing?, Hankel sampling, synthesis harmonics J)
IDENTIFICATION_METHODS = {
    "pfa-cpp": (True, "time-invariant", 0),
    "pfa": (False, "periodic", 2),
    "pfa-lti": (False, "time-invariant", 0),
}


@dataclass(frozen=True)
class IdentifiedMode(ExponentProperties):
    """One identified mode (one of a complex-conjugate pair).

    Attributes
    ----------
    eigenvalue : complex
        lambda = sigma + i omega, 1/s (omega >= 0).
    harmonic_index : int
        j with omega = omega_p + j Omega (periodic sampling; 0 otherwise).
    amplitudes : dict
        Analysed signal name -> amplitude at the start of the record (synthesis).
    whirl_amplitudes : dict
        ``q:S``, ``q:BW``, ``q:FW`` of the blade coordinate q (``SignalRecord.blade_coordinate``) and
        every inertial signal, from the mean (j = 0) multi-blade components of the mode's
        synthesised contribution (METHODS.md whirl amplitudes, B = 3); scaled so the largest is 1.
        Empty when the record has no three blade signals.
    label : str
        ``1st BW edge``, ``1st tower``... from the dominant whirl amplitude (engine.modal.results wording).
    """

    eigenvalue: complex
    harmonic_index: int
    amplitudes: dict
    whirl_amplitudes: dict = field(default_factory=dict)
    label: str = ""

    @property
    def amplitude(self) -> float:
        """Overall amplitude sqrt(sum over signals of amplitude^2)."""
        return float(np.sqrt(sum(a * a for a in self.amplitudes.values())))

    def to_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "damping_ratio": self.damping_ratio,
                "sigma": self.sigma, "log_decrement": finite_or_none(self.log_decrement),
                "harmonic_index": int(self.harmonic_index), "amplitude": self.amplitude,
                "amplitudes": dict(self.amplitudes), "label": self.label,
                "whirl_amplitudes": dict(self.whirl_amplitudes)}


@dataclass(frozen=True)
class IdentificationResult(ModeListProperties):
    """Result of :func:`identify`.

    Attributes
    ----------
    method : str
    modes : tuple of IdentifiedMode
        One per conjugate pair (omega >= 0), sorted by frequency.
    pfa : PFAResult
        The partial Floquet analysis (all eigenvalues, singular values, Hankel sizes).
    synthesis : SynthesisResult
        Amplitudes, reconstructed signals, fit error (in the analysed signals).
    analysed : SignalRecord
        The signals actually analysed (Coleman post-processed for ``pfa-cpp``).
    record : SignalRecord
        The input record (blade signals in the rotating frame).
    """

    method: str
    modes: tuple
    pfa: PFAResult
    synthesis: SynthesisResult
    analysed: SignalRecord
    record: SignalRecord

    def reconstruction(self) -> SignalRecord:
        """The synthesised signals in the input's signal names (for ``pfa-cpp`` the fitted
        multi-blade signals are transformed back to the blades, ``u = B(psi) [a0, a1, b1]``)."""
        fitted = self.analysed.with_values(self.synthesis.reconstructed)
        if self.analysed.names == self.record.names:
            return self.record.with_values(fitted.values)
        n_b = len(self.record.blade_names)
        b = multiblade_matrix(self.record.psi, n_b)                               # (N, B, B)
        blades = np.einsum("nij,jn->in", b, fitted.values[:n_b])
        values = np.array([blades[self.record.blade_names.index(n)] if n in self.record.blade_names
                           else fitted.signal(n) for n in self.record.names])
        return self.record.with_values(values)

    @property
    def singular_values(self) -> np.ndarray:
        return self.pfa.singular_values


    @property
    def fit_error(self) -> float:
        return self.synthesis.fit_error

    def to_dict(self) -> dict:
        """JSON-ready summary: modes and singular values (CLI ``identify`` contract)."""
        return {"method": self.method, "rank": self.pfa.rank,
                "modes": [m.to_dict() for m in self.modes],
                "singular_values": [float(s) for s in self.pfa.singular_values],
                "fit_error": self.fit_error}


@single_threaded_blas
def identify(record: SignalRecord, method: str = "pfa-cpp", rank: int = 8,
             block_rows: Optional[int] = None, harmonics: Optional[int] = None) -> IdentificationResult:
    """Identify the modes of the free response ``record``.

    Parameters
    ----------
    record : SignalRecord
        Free response; blade signals named in ``record.blade_names``.
    method : {"pfa-cpp", "pfa", "pfa-lti"}
        See the module docstring.
    rank : int
        Rank r of the projected transition matrix (2 per oscillating mode).
    block_rows : int, optional
        Samples per Hankel column (default chosen by :func:`partial_floquet_analysis`).
    harmonics : int, optional
        Harmonics J of the synthesis basis (default 0, or 2 for ``pfa``).
    """
    check_choice("method", method, IDENTIFICATION_METHODS)
    use_cpp, sampling, default_j = IDENTIFICATION_METHODS[method]
    analysed = coleman_post_process(record) if use_cpp else record
    result = partial_floquet_analysis(analysed, rank, sampling, block_rows)
    keep = oscillating_modes(result.eigenvalues)
    lam = result.eigenvalues[keep]
    syn = synthesize(analysed, lam, default_j if harmonics is None else harmonics)
    whirl = [_whirl(record, analysed, syn, i) for i in range(lam.size)]
    modes = [IdentifiedMode(complex(lam[i]), int(result.harmonic_indices[k]), syn.amplitude_dict(i), whirl[i])
             for i, k in enumerate(keep)]
    modes = tuple(_labelled(modes))
    return IdentificationResult(method, modes, result, syn, analysed, record)


def _whirl(record: SignalRecord, analysed: SignalRecord, syn: SynthesisResult, mode: int) -> dict:
    """Whirl amplitudes of one mode from the mean multi-blade components of its contribution.

    The complex contribution ``x_k(t)`` of the mode (non-conjugated terms) is put into multi-blade
    coordinates (already so after CPP; otherwise ``a = B(psi)^-1 u`` per sample), multiplied by
    ``exp(-lambda_k (t - t_0))`` and averaged over whole revolutions (the j = 0 component; constant
    for a time-invariant fit), then ``A_S = |a_0|``, ``A_BW = |a_1 - i b_1|/2``,
    ``A_FW = |a_1 + i b_1|/2`` (engine.modal.whirl.whirl_amplitudes)."""
    blades = record.blade_names
    if not blades or len(blades) != 3:
        return {}
    spr = int(round(record.samples_per_revolution))
    n_use = (analysed.n_samples // spr) * spr if analysed.n_samples >= spr else analysed.n_samples
    t = analysed.time[:n_use]
    with np.errstate(over="ignore", invalid="ignore"):  # growing spurious poles at high rank
        x = syn.complex_contribution(mode, t) * np.exp(-syn.eigenvalues[mode] * (t - syn.start_time))[None, :]
    if not np.all(np.isfinite(x)):
        return {}
    names = analysed.names
    if names[:3] == ("a0", "a1", "b1"):
        mb = x[:3]
        inertial = {n: x[i] for i, n in enumerate(names) if i >= 3}
    else:
        idx = [names.index(n) for n in blades]
        binv = multiblade_inverse(analysed.psi[:n_use], len(idx))                 # (N, B, B)
        mb = np.einsum("nab,bn->an", binv, x[idx])                                # a0, a1, b1, ...
        inertial = {n: x[i] for i, n in enumerate(names) if n not in blades}
    a0, a1, b1 = mb[:3].mean(axis=1)  # a0, a1, b1 (B >= 3)
    w = whirl_amplitudes(a0, a1, b1)
    q = record.blade_coordinate
    out = {f"{q}:S": w.symmetric, f"{q}:BW": w.backward, f"{q}:FW": w.forward}
    out.update({n: float(np.abs(v.mean())) for n, v in inertial.items()})
    top = max(out.values())
    return {k: float(v / top) if top > 0 else 0.0 for k, v in out.items()}


def _labelled(modes):
    """Labels ``1st BW edge``... by the dominant whirl component, counted in frequency order."""
    counts = {}
    out = []
    for m in modes:
        comp = dominant_component(m.whirl_amplitudes)
        if not comp:
            out.append(m)
            continue
        counts[comp] = counts.get(comp, 0) + 1
        out.append(replace(m, label=default_label(comp, counts[comp])))
    return out
