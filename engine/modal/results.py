"""Modal results shared by every method: identified frequency, harmonic spectra, whirl, labels.

Every modal method ends with characteristic exponents ``lambda_p`` and periodic mode shapes
``u_p(psi)`` sampled on a uniform azimuth grid over one period. :func:`build_modes` then applies
the frequency identification of METHODS.md ("Identifying the modal frequency"): the periodic shape
is transformed to multi-blade coordinates, Fourier expanded,

.. math:: u_{p,ik}(t) = \\sum_j U_{p,j,ik}\\, e^{i j \\Omega t},

the harmonic index ``j_k`` with the largest magnitude in the inertial-frame coordinates (support
and multi-blade) is chosen, and ``omega_k = omega_p,k + j_k Omega``, ``u_k = u_p,k e^{-i j_k Omega t}``
(the mode shape as constant as possible in the inertial frame).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from engine.core.coleman import ColemanTransform, isotropy_check
from engine.core.fourier import fourier_coefficients, harmonic_indices
from engine.core.system import PeriodicSystem
from engine.core.validation import require
from engine.modal.diagnostics import Diagnostics
from engine.modal.labels import Labelling
from engine.modal.spectrum import ModeSpectrum, mode_spectrum
from engine.modal.whirl import whirl_amplitudes

__all__ = ["ExponentProperties", "ModeListProperties", "PrincipalExponent", "participation_factors",
           "first_order_mask", "Mode", "ModalResult", "build_modes", "make_result", "damping_ratio", "log_decrement",
           "reduce_to_principal"]


def damping_ratio(eigenvalue):
    """zeta = -sigma / (|omega| sqrt(1 + sigma^2/omega^2)) = -sigma / |lambda| (METHODS.md); 0 for
    lambda = 0. Scalar or array of exponents (nan stays nan)."""
    lam = np.asarray(eigenvalue, dtype=complex)
    mag = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(mag == 0, 0.0, -lam.real / np.where(mag == 0, 1.0, mag))
    return float(zeta) if zeta.ndim == 0 else zeta


def log_decrement(eigenvalue):
    """delta = -2 pi sigma / |omega| (inf for a non-oscillating mode). Scalar or array (nan stays nan)."""
    lam = np.asarray(eigenvalue, dtype=complex)
    with np.errstate(invalid="ignore", divide="ignore"):
        delta = np.where(lam.imag == 0, np.inf, -2 * np.pi * lam.real / np.abs(lam.imag))
    return float(delta) if delta.ndim == 0 else delta


@dataclass(frozen=True)
class PrincipalExponent:
    """lambda = ``exponent`` + i ``harmonic_index`` Omega with Im(exponent) in ]-Omega/2, Omega/2]."""

    exponent: complex
    harmonic_index: int


def reduce_to_principal(eigenvalue: complex, rotor_speed: float) -> PrincipalExponent:
    """Principal exponent (omega_p in ]-Omega/2, Omega/2]) and the harmonic index j with
    lambda = lambda_p + i j Omega. At standstill the exponent is its own principal value."""
    lam = complex(eigenvalue)
    if rotor_speed == 0:
        return PrincipalExponent(lam, 0)
    j = int(np.ceil(lam.imag / rotor_speed - 0.5))
    return PrincipalExponent(complex(lam.real, lam.imag - j * rotor_speed), j)


class ExponentProperties:
    """Frequency and damping measures of anything with a characteristic exponent ``eigenvalue``
    (lambda = sigma + i omega, 1/s): shared by analysed and identified modes."""

    eigenvalue: complex

    @property
    def sigma(self) -> float:
        """Real part of the exponent, 1/s (negative: damped)."""
        return float(self.eigenvalue.real)

    @property
    def frequency_hz(self) -> float:
        """omega / (2 pi), Hz."""
        return float(self.eigenvalue.imag / (2 * np.pi))

    @property
    def damping_ratio(self) -> float:
        """zeta = -sigma / |lambda| (METHODS.md), dimensionless."""
        return damping_ratio(self.eigenvalue)

    @property
    def log_decrement(self) -> float:
        """delta = -2 pi sigma / |omega| (METHODS.md), per cycle."""
        return log_decrement(self.eigenvalue)


@dataclass(frozen=True)
class Mode(ExponentProperties):
    """One identified mode of a periodic system.

    Attributes
    ----------
    eigenvalue : complex
        Identified characteristic exponent lambda_k = sigma_k + i omega_k, 1/s (omega_k >= 0).
    principal_eigenvalue : complex
        Principal exponent with omega_p in ]-Omega/2, Omega/2], 1/s.
    harmonic_index : int
        j_k with omega_k = omega_p + j_k Omega.
    harmonics : ndarray of int, shape (J,)
        Harmonic indices j of the spectra (relative to the identified frequency).
    physical_spectrum : ndarray, shape (J, N)
        Fourier coefficients U_j of the identified periodic mode shape for every state in the
        rotating (physical) coordinates; x(t) = sum_j U_j exp((lambda_k + i j Omega) t).
    multiblade_spectrum : ndarray, shape (J, N)
        The same in multi-blade coordinates (names in ``ModalResult.multiblade_names``).
    amplitudes : dict
        ``q:S``, ``q:BW``, ``q:FW`` for blade-local position coordinates, ``q`` for inertial ones,
        from the j = 0 multi-blade components, scaled so the largest is 1.
    label : str
        Automatic label, e.g. ``"1st BW flap"``.
    label_shares : dict
        Kinetic-energy share (summing to 1) of each component the label was chosen from
        (:func:`engine.modal.labels.label_shares`: ``q:S``/``q:BW``/``q:FW`` when the rotor
        turns, ``q:collective`` and the cyclic patterns ``q:tilt``/``q:yaw`` (flap) or
        ``q:horizontal``/``q:vertical`` (edge) at standstill; inertial ``tilt``); empty before
        labelling.
    first_order_share : float
        Share of the mode's participation factors (|l_i r_i| normalised to sum 1; independent of
        the states' units) in the genuinely first-order states (e.g. dynamic-stall states): near 1
        for a lag mode of those states, near 0 for a structural mode. 0 for systems without them.
    """

    eigenvalue: complex
    principal_eigenvalue: complex
    harmonic_index: int
    harmonics: np.ndarray
    physical_spectrum: np.ndarray
    multiblade_spectrum: np.ndarray
    amplitudes: dict
    label: str = ""
    first_order_share: float = 0.0
    label_shares: dict = field(default_factory=dict)

    @property
    def principal_frequency_hz(self) -> float:
        """omega_p / (2 pi) of the principal exponent, Hz, in ]-Omega/2, Omega/2] / (2 pi)."""
        return float(self.principal_eigenvalue.imag / (2 * np.pi))

    def response_frequencies_hz(self, rotor_speed: float) -> np.ndarray:
        """Response frequency (omega_k + j Omega)/(2 pi) of every harmonic, Hz."""
        return (self.eigenvalue.imag + self.harmonics * rotor_speed) / (2 * np.pi)

    def time_response(self, t, rotor_speed: float, *, frequency: Optional[float] = None,
                      decay: bool = True) -> np.ndarray:
        """Free response of the mode in the physical coordinates, shape (T, N) for times ``t`` (s):

        x(t) = Re sum_j U_j exp((lambda_k + i j Omega) t) (METHODS.md, identified periodic shape).

        ``decay=False`` leaves out exp(sigma_k t) (the shape stays visible in an animation);
        ``frequency`` (rad/s) replaces omega_k (e.g. the nearby frequency of a seamless loop).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = self.eigenvalue.imag if frequency is None else float(frequency)
        lam = (self.eigenvalue.real if decay else 0.0) + 1j * w
        phase = np.exp((lam + 1j * self.harmonics[:, None] * rotor_speed) * t[None, :])
        return np.real(np.einsum("jn,jt->tn", self.physical_spectrum, phase))

    def mean_shape(self, multiblade: bool = True) -> np.ndarray:
        """The j = 0 component of the identified shape (multi-blade or physical), shape (N,)."""
        spec = self.multiblade_spectrum if multiblade else self.physical_spectrum
        return spec[int(np.flatnonzero(self.harmonics == 0)[0])]


class ModeListProperties:
    """Arrays over ``self.modes`` (analysed or identified modes)."""

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.array([m.frequency_hz for m in self.modes])

    @property
    def damping_ratios(self) -> np.ndarray:
        return np.array([m.damping_ratio for m in self.modes])

    @property
    def eigenvalues(self) -> np.ndarray:
        return np.array([m.eigenvalue for m in self.modes])


@dataclass(frozen=True)
class ModalResult(ModeListProperties):
    """Result of :func:`engine.analyze`.

    Attributes
    ----------
    method : str
        Method name of the registry (``coleman``, ``floquet``, ``implicit-floquet``, ``hill``).
    model : str
    rotor_speed : float
        Omega in rad/s.
    isotropic : bool
        Whether the Coleman system matrix is time-invariant (to round-off) over azimuth.
    modes : tuple of Mode
        Oscillating modes, one per complex-conjugate pair, sorted by frequency.
    state_names, multiblade_names : list of str
    position_indices : ndarray
        Indices of the position states (used for amplitudes and tracking).
    exact : bool
        False when the result is an approximation of the periodic system (Coleman analysis of an
        anisotropic system: azimuth-averaged A_B).
    success : bool
        False on numerical failure (e.g. implicit Floquet not converged); ``message`` says why.
    diagnostics : Diagnostics
        The method's typed diagnostics (:mod:`engine.modal.diagnostics`: steps, integrations,
        harmonics, multipliers, ...), all with ``time_invariance_error``.
    states : tuple of State
        The system's state descriptions (coordinates with blade numbers).
    """

    method: str
    model: str
    rotor_speed: float
    isotropic: bool
    modes: tuple
    state_names: list
    multiblade_names: list
    position_indices: np.ndarray
    exact: bool = True
    success: bool = True
    message: str = ""
    diagnostics: Diagnostics = field(default_factory=Diagnostics)
    states: tuple = ()

    def compact(self, max_harmonic: int) -> "ModalResult":
        """This result with the mode spectra cut to ``|j| <= max(max_harmonic, |harmonic_index|)``
        (``max_harmonic=0`` keeps the mean shape that mode tracking uses). A Floquet result of a
        large system at low rotor speed carries hundreds of harmonics per mode (30 MB for the
        70-state turbine at 2.4 rpm); caches and worker processes keep only what is shown."""
        require(isinstance(max_harmonic, (int, np.integer)) and not isinstance(max_harmonic, bool)
                and max_harmonic >= 0, f"max_harmonic must be an integer >= 0, got {max_harmonic!r}")
        modes = []
        for m in self.modes:
            keep = np.abs(m.harmonics) <= max(int(max_harmonic), abs(int(m.harmonic_index)))
            modes.append(m if keep.all() else
                         replace(m, harmonics=m.harmonics[keep], physical_spectrum=m.physical_spectrum[keep],
                                 multiblade_spectrum=m.multiblade_spectrum[keep]))
        return replace(self, modes=tuple(modes))

    def spectrum(self, mode_index: int, max_harmonic: int = 12) -> ModeSpectrum:
        """Harmonic spectrum of mode ``mode_index`` with the whirl of every blade harmonic
        (:func:`engine.modal.spectrum.mode_spectrum`)."""
        return mode_spectrum(self, mode_index, max_harmonic)

    def blade_groups(self) -> dict:
        """Blade-local position coordinate name -> state indices on blades 1..B."""
        groups = {}
        for i, s in enumerate(self.states):
            if s.is_position and s.coordinate.is_blade:
                groups.setdefault(s.coordinate.local, {})[s.coordinate.blade] = i
        return {q: [g[b] for b in sorted(g)] for q, g in groups.items()}


def _harmonic_weights(system: PeriodicSystem) -> np.ndarray:
    """Weights selecting the inertial-frame position coordinates used for identification."""
    w = np.zeros(system.n_states)
    w[system.position_indices] = 1.0
    if w.sum() == 0:  # purely first-order system: use every state
        w[:] = 1.0
    return w


def participation_factors(right: np.ndarray, left: np.ndarray) -> np.ndarray:
    """Participation factors p_ik = |conj(l_ik) r_ik| / sum_i |conj(l_ik) r_ik| (Perez-Arriaga et
    al. 1982) of eigenvectors ``right`` and ``left`` given as columns (N, K) or stacked blocks
    (..., N, K) summed over the leading axes; shape (K, N)."""
    prod = np.abs(np.conj(left) * right)
    while prod.ndim > 2:
        prod = prod.sum(axis=0)
    return (prod / np.maximum(prod.sum(axis=0, keepdims=True), 1e-300)).T


def first_order_mask(system: PeriodicSystem) -> np.ndarray:
    """True for the genuinely first-order states (order None)."""
    return np.array([s.order is None for s in system.states], dtype=bool)


def build_modes(system: PeriodicSystem, exponents, shape_samples, method: str,
                max_harmonics: Optional[int] = None, multiblade_samples=None,
                participation: Optional[np.ndarray] = None) -> list:
    """Identify frequency and harmonic spectra of each mode from periodic-shape samples.

    Parameters
    ----------
    exponents : array (K,)
        Characteristic exponents lambda_p,k (any representative), 1/s.
    shape_samples : array (K, P, N) or None
        Periodic mode shapes u_p,k(psi_m) at psi_m = 2 pi m / P, m = 0..P-1, physical states;
        None: from ``multiblade_samples`` (u = T(psi) z), for the modes kept only.
    multiblade_samples : array (K, P, N), optional
        The same in multi-blade coordinates, if the method has them already (needed when
        ``shape_samples`` is None).
    participation : array (K, N), optional
        Participation factors of every state (:func:`participation_factors`), for
        ``Mode.first_order_share``.

    Returns the oscillating modes (omega_k > 0), one per conjugate pair, sorted by frequency,
    without labels (see :func:`engine.modal.labels.label_modes`).
    """
    om = system.rotor_speed
    exponents = np.asarray(exponents, dtype=complex)
    tr = ColemanTransform(system)
    require(shape_samples is not None or multiblade_samples is not None,
            "build_modes needs shape_samples or multiblade_samples")
    u = None if shape_samples is None else np.asarray(shape_samples, dtype=complex)
    k_modes, p, n = (u if u is not None else np.asarray(multiblade_samples)).shape
    psi = 2 * np.pi * np.arange(p) / p
    z = tr.to_multiblade(u, psi) if multiblade_samples is None else np.asarray(multiblade_samples, dtype=complex)
    # Fourier coefficients of u(t) = sum_j U_j exp(i j Omega t), t = psi / Omega, in FFT order;
    # ``order`` sorts them by harmonic (only the rows a mode keeps are gathered). The harmonic of
    # every mode is identified from the weighted (position) states alone; the full spectra are
    # transformed only for the modes kept (one of each conjugate pair)
    order = np.argsort(harmonic_indices(p), kind="stable")
    j_all = harmonic_indices(p)[order]
    if max_harmonics is None:
        max_harmonics = p // 2 - 1
    w = _harmonic_weights(system)
    fo = first_order_mask(system)
    shares = (np.zeros(k_modes) if participation is None or not fo.any()
              else np.asarray(participation)[:, fo].sum(axis=1))
    scale = max(abs(exponents).max() if k_modes else 0.0, om, 1e-300)
    weighted = np.flatnonzero(w)
    zw = fourier_coefficients(z[:, :, weighted], axis=1) if om > 0 else None
    kept = []
    for k in range(k_modes):
        if om > 0:
            energy = (np.abs(zw[k]) ** 2 * w[None, weighted]).sum(axis=1)[order]
            # ignore the Nyquist bin (ambiguous sign) when choosing
            energy[np.abs(j_all) >= p // 2] = -1.0
            j_k = int(j_all[int(np.argmax(energy))])
        else:
            j_k = 0
        lam = exponents[k] + 1j * j_k * om
        if lam.imag <= 1e-7 * scale:
            continue  # the conjugate member, or a non-oscillating mode
        kept.append((k, j_k, lam))
    sel_k = [k for k, _, _ in kept]
    u_kept = tr.to_blades(z[sel_k], psi) if u is None else u[sel_k]
    uf_kept, zf_kept = fourier_coefficients(u_kept, axis=1), fourier_coefficients(z[sel_k], axis=1)
    modes = []
    for i, (k, j_k, lam) in enumerate(kept):
        principal = reduce_to_principal(lam, om)
        lam_p, j_total = principal.exponent, principal.harmonic_index
        # shift spectra: identified shape u_k = u_p exp(-i j_k Omega t)  ->  U'_j = U_{j + j_k}
        keep = np.abs(j_all) <= max_harmonics
        hj = j_all[keep] - j_k
        sel = np.abs(hj) <= max_harmonics
        hj = hj[sel]
        rows = order[keep][sel]
        uk = uf_kept[i][rows]
        zk = zf_kept[i][rows]
        # normalise: largest j = 0 multi-blade position component real and 1
        z0 = zk[hj == 0][0] if np.any(hj == 0) else zk[np.argmin(np.abs(hj))]
        idx = int(np.argmax(np.abs(z0) * w))
        norm = z0[idx] if abs(z0[idx]) > 0 else 1.0
        uk, zk = uk / norm, zk / norm
        modes.append(Mode(eigenvalue=complex(lam), principal_eigenvalue=lam_p, harmonic_index=j_total,
                          harmonics=hj, physical_spectrum=uk, multiblade_spectrum=zk,
                          amplitudes=_amplitudes(system, tr, zk[hj == 0][0] if np.any(hj == 0) else z0),
                          first_order_share=float(shares[k])))
    modes.sort(key=lambda m: (m.frequency_hz, m.sigma))
    return modes


def _amplitudes(system: PeriodicSystem, tr: ColemanTransform, z0: np.ndarray) -> dict:
    """Whirl amplitudes of blade-local positions and magnitudes of inertial positions, max = 1."""
    amps = {}
    names = tr.state_names
    for idx in tr.blade_groups:
        s = system.states[idx[0]]
        if not s.is_position:
            continue
        comp = z0[idx]
        q = s.coordinate.local
        # components a0, a1, b1, ... (multiblade_component_names); whirl needs the a1/b1 pair
        # (B >= 3); a two-bladed rotor has a0 and the alternating (teeter) component instead
        if system.n_blades >= 3:
            w = whirl_amplitudes(comp[0], comp[1], comp[2])
            amps[f"{q}:S"], amps[f"{q}:BW"], amps[f"{q}:FW"] = w.symmetric, w.backward, w.forward
        else:
            amps[f"{q}:S"] = abs(comp[0])
            if system.n_blades == 2:
                amps[f"{q}:alt"] = abs(comp[1])
    for i, s in enumerate(system.states):
        if s.is_position and not s.coordinate.is_blade:
            amps[s.coordinate.local if s.coordinate.local else names[i]] = abs(z0[i])
    top = max(amps.values(), default=0.0)
    if top > 0:
        amps = {k: float(v / top) for k, v in amps.items()}
    return amps


def make_result(system: PeriodicSystem, method: str, exponents, shape_samples, *, multiblade_samples=None,
                exact: bool = True, success: bool = True, message: str = "",
                diagnostics: Optional[Diagnostics] = None, labelling: Optional[Labelling] = None,
                isotropy=None, max_harmonics: Optional[int] = None, participation=None) -> ModalResult:
    """Identify and label the modes and wrap them in a :class:`ModalResult` (all methods);
    ``shape_samples`` None: the physical shapes from ``multiblade_samples`` (:func:`build_modes`)."""
    iso = isotropy if isotropy is not None else isotropy_check(system)
    modes = build_modes(system, exponents, shape_samples, method, max_harmonics=max_harmonics,
                        multiblade_samples=multiblade_samples, participation=participation)
    modes = (labelling or Labelling()).label(modes, system)
    diagnostics = replace(diagnostics if diagnostics is not None else Diagnostics(),
                          time_invariance_error=float(iso.variation))
    return ModalResult(method=method, model=system.name, rotor_speed=system.rotor_speed,
                       isotropic=bool(iso.isotropic), modes=tuple(modes), state_names=system.state_names,
                       multiblade_names=ColemanTransform(system).state_names,
                       position_indices=system.position_indices, exact=exact, success=success,
                       message=message, diagnostics=diagnostics, states=tuple(system.states))

