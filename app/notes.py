"""Teaching notes shown next to the views (expandable cards)."""
from __future__ import annotations

import panel as pn

__all__ = ["NOTES"]

_TEXT = {
    "campbell": ("What does the Campbell diagram show?", """
Each coloured line is one **mode** followed from one rotor speed to the next by the similarity of its
shape (modal assurance criterion), so lines may cross without swapping names. The dotted rays are
the **excitation frequencies** n·Ω/2π (1P, 3P, 6P, ...): where a mode line crosses a ray, the
rotor's periodic loads (gravity, shear, tower shadow, unbalance) can drive it into resonance. The
dashed vertical line and black dots mark the current operating point; click a line to select its mode.
With anisotropy switched on, the dashed grey lines are the **isotropic reference** (same mean
properties, anisotropy removed)."""),
    "damping": ("Damping ratio and logarithmic decrement", """
The exponent λ = σ + iω of a mode gives the **damping ratio** ζ = −σ/|λ| and the **logarithmic
decrement** δ = −2πσ/ω (the log of the ratio of two successive amplitude peaks). A mode with σ > 0
(negative damping) grows: the system is **unstable** there, marked in red."""),
    "spectrum": ("Why do Floquet frequencies need identification?", """
A periodic system has solutions x(t) = u(t)·e^{λt} with a periodic shape u(t) = Σ_j U_j e^{ijΩt}.
The exponent λ is only defined up to multiples of iΩ: λ + ijΩ with shape u·e^{−ijΩt} describes the
same motion. Every mode therefore responds at a whole family of **response frequencies**
ω + jΩ. The engine picks the harmonic j with the largest amplitude in the inertial frame
(tower, nacelle, multi-blade coordinates) as "the" frequency, so the result matches what a sensor on
the tower would see. The plot shows all harmonics: amplitude (log scale) and phase per coordinate."""),
    "whirl": ("What is a whirling mode?", """
In a **whirling** mode the three blades move with the same amplitude but shifted in phase by
120°, so the deflection pattern (e.g. the rotor's centre of thrust) travels around the rotor.
Seen from the ground it whirls **backward** (BW, against the rotation; in the rotating frame the
blades vibrate at ω + Ω) or **forward** (FW, with the rotation; blades at |ω − Ω|). In the **symmetric**
(S, collective) mode all
blades move in phase. The table classifies each harmonic j of each blade coordinate as S, BW or FW."""),
    "table": ("Reading the mode table", """
Frequency f in Hz, damping ratio ζ in %, logarithmic decrement δ, and the dominant components of
the mode shape as shares of its kinetic energy ("1st flap BW 92 %": the backward-whirl part of the
first blade flap shape; "tilt": the nacelle tilt). Each mode is named for the component it is made
of, one name per mode: where two modes are made mostly of the same coordinate (e.g. the drivetrain
and the collective edge motion), the names are shared out so that each mode gets a component it
has a large share of. At standstill nothing turns, so there is no backward or forward whirl: the
two cyclic modes of a blade shape are standing patterns, named as in the literature: **tilt** and
**yaw** for flap (the blades up and down, or left and right, flap against each other), **vertical**
and **horizontal** for edge (the rotor centre moves up and down, or sideways); all blades in phase
is **collective**. With an
anisotropic rotor the columns Δf and Δζ give each mode's change of frequency (Hz) and damping ratio
(percentage points) against the isotropic reference. The CSV download has the full column names.
Click a row to select the mode."""),
    "animation": ("About the animation", """
The selected mode is drawn as the rotor turns: x(t) = Re Σ_j U_j e^{i(ω + jΩ)t}, decay left out.
Blade 1 is red. In a backward whirl the blade tips trace a wave that travels against the rotation;
in a symmetric mode all blades flap together. The frames are computed once on the server and played
in the browser."""),
    "methods": ("The four methods", """
- **Coleman**: transforms blade coordinates to multi-blade coordinates; for an isotropic rotor the
  system becomes time-invariant and an ordinary eigenvalue problem gives the exact modes. With
  anisotropy (unequal blades, shear, gravity...) the transformed matrix still varies with azimuth
  and Coleman only gives its azimuth average: an **approximation**.
- **Floquet**: integrates the equations over one rotor period (monodromy matrix); its eigenvalues
  (characteristic multipliers) give the exponents λ = ln(ρ)/T, exact for any periodic system.
- **Implicit Floquet**: the same via a few integrations (Arnoldi), for large models.
- **Hill**: expands the periodic shape in harmonics and solves one large eigenvalue problem."""),
}


class _Notes:
    def card(self, key: str) -> pn.Card:
        title, text = _TEXT[key]
        return pn.Card(pn.pane.Markdown(text.strip(), sizing_mode="stretch_width"), title=title, collapsed=True,
                       sizing_mode="stretch_width", name=f"note_{key}")


NOTES = _Notes()
