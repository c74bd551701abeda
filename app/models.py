"""The dashboard's models: the engine's model classes, each with its generated settings (no panel).

Every entry of :data:`MODELS` is an :class:`AppModel`: an engine model class (with the arguments
fixed for this form of it, e.g. the structure-only turbine ``TurbineModel(aero=False)``), the
settings class generated from its parameter declarations (:func:`app.settings.settings_class`),
and what only the page needs: how the animation draws its coordinates, which mode labels are
hidden by default, its sweep axes. The uploaded OpenFAST ``.lin`` files are a special source
(:mod:`app.model_openfast`): they have no parameters, only files.

Physics (what makes a rotor anisotropic, its isotropic reference, how a model is swept) is the
engine's: :meth:`ModelBase.isotropic_reference`, :meth:`ModelBase.at`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from engine.io.deck_zip import MAX_MEMBER_BYTES, MAX_MEMBERS, MAX_TOTAL_BYTES, MAX_ZIP_BYTES
from engine.models import EdgewiseModel, FlapwiseModel
from engine.models.parameters import SweepAxis
from engine.models.turbine.catalog import BUILT_IN_TURBINES
from engine.models.turbine.model import AERO_LAG_LABEL, TurbineModel

from .model_openfast import MAX_UPLOAD_FILE_BYTES, MAX_UPLOAD_TOTAL_BYTES
from .settings import settings_class

__all__ = ["AppModel", "MODELS", "DEFAULT_MODEL", "OPENFAST", "DECK", "ENGINE_METHODS", "axis_title",
           "TURBINE_GEOMETRY", "TURBINE_PARTS"]

#: the engine's methods (every engine model offers them)
ENGINE_METHODS = ("floquet", "implicit-floquet", "hill", "coleman")

#: key of the uploaded OpenFAST linearisation source
OPENFAST = "openfast"
#: key of the turbine of an uploaded zipped OpenFAST deck (per session: :mod:`app.deck_upload`)
DECK = "turbine-deck"

TURBINE_GEOMETRY = {"flap1": "flap", "flap2": "flap", "edge1": "edge", "tower_fa1": "tower_fa",
                     "tower_fa2": "tower_fa", "tower_ss1": "tower_ss", "tower_ss2": "tower_ss",
                     "drivetrain": "azimuth"}


@dataclass(frozen=True)
class AppModel:
    """A model of the dashboard.

    Attributes
    ----------
    key : str
        URL value of ``model`` (``flapwise``, ``turbine`` (the NREL 5-MW), ``turbine-iea15mw``,
        ``turbine-structure``, ``openfast``).
    model_class : type or None
        Engine model class (None for the uploaded files).
    fixed : dict
        Model arguments fixed for this form (not shown).
    presets : dict
        Page defaults that differ from the engine's (an isotropic first page).
    title, description : str
        Default: the model class's TITLE and DESCRIPTION.
    sweep_axes : tuple of SweepAxis
        Default: the model class's SWEEP_AXES (the first is the default axis).
    methods, default_method
        Method names offered and the one chosen when the model is selected.
    hidden_labels : tuple of str
        Mode labels hidden unless the user asks for them (the turbine's "aero lag" modes).
    geometry : dict
        Local coordinate name -> how the animation draws it (``flap``, ``edge``, ``tilt``, ``yaw``,
        ``tower_ss``, ``tower_fa``, ``azimuth``); names not listed are guessed from their spelling.
    deck : bool
        The turbine of the session's uploaded zipped deck: without an upload the entry has no
        settings (the page asks for the file); each upload gives the session its own model
        (:func:`app.deck_upload.deck_model`).
    """

    key: str
    model_class: Optional[type] = None
    fixed: dict = field(default_factory=dict)
    presets: dict = field(default_factory=dict)
    title: str = ""
    description: str = ""
    sweep_axes: tuple = ()
    methods: tuple = ENGINE_METHODS
    default_method: str = "floquet"
    hidden_labels: tuple = ()
    geometry: dict = field(default_factory=dict)
    deck: bool = False

    def __post_init__(self):
        mc = self.model_class
        if mc is not None:
            object.__setattr__(self, "title", self.title or mc.TITLE)
            object.__setattr__(self, "description", self.description or mc.DESCRIPTION)
            object.__setattr__(self, "sweep_axes", self.sweep_axes or tuple(mc.SWEEP_AXES))
        if self.default_method not in self.methods:
            raise ValueError(f"model {self.key!r}: default method {self.default_method!r} not in {self.methods}")
        settings = (settings_class(mc, self.fixed, self.presets, name=f"Settings_{self.key.replace('-', '_')}")
                    if mc is not None else None)
        object.__setattr__(self, "settings_class", settings)

    @property
    def needs_source(self) -> bool:
        """The model analyses per-session files (the OpenFAST upload)."""
        return self.model_class is None and not self.deck

    @property
    def axis_names(self) -> tuple:
        return tuple(a.name for a in self.sweep_axes)

    def axis(self, name: str) -> SweepAxis:
        return next(a for a in self.sweep_axes if a.name == name)


def axis_title(name: str) -> tuple:
    """(title, unit) of a sweep axis name (rotor speed in rpm on the page)."""
    for m in MODELS.values():
        for a in m.sweep_axes:
            if a.name == name:
                return a.title or name.replace("_", " "), a.unit
    return name.replace("_", " "), ""


TURBINE_PARTS = ("flexible blades (1st/2nd flap, 1st edge), tower fore-aft and side-side bending, drivetrain "
                  "torsion; BEM aerodynamics with Oye dynamic stall about the steady (or, with anisotropy, "
                  "periodic) operating state. Shear, yaw error, gravity, shaft tilt, ice on blade 1, unequal blade "
                  "stiffness and pitch offsets make the rotor anisotropic.")


def _turbine_axes(name: str) -> tuple:
    """Sweep axes of a built-in turbine: the schedule's wind speeds, its own rotor-speed range."""
    return (SweepAxis("wind_speed", "m/s", (4.0, 24.0, 11), "wind speed"),
            SweepAxis("rotor_speed", "rpm", BUILT_IN_TURBINES[name].rotor_speed_sweep, "rotor speed"))


def _models() -> dict:
    models = [
        AppModel("turbine", TurbineModel, presets={"gravity": False, "tilt": False}, default_method="coleman",
                 title="NREL 5-MW aeroelastic turbine", description="NREL 5-MW reference turbine: " + TURBINE_PARTS,
                 hidden_labels=(AERO_LAG_LABEL,), geometry=TURBINE_GEOMETRY),
        AppModel("turbine-iea15mw", TurbineModel, fixed={"turbine": "iea15mw"},
                 presets={"gravity": False, "tilt": False}, default_method="coleman",
                 title="IEA Wind 15-MW aeroelastic turbine",
                 description="IEA Wind 15-MW reference turbine (direct drive, 240 m rotor; its OpenFAST monopile "
                             "deck with the tower clamped at its base 15 m above the sea, no monopile): "
                             + TURBINE_PARTS, sweep_axes=_turbine_axes("iea15mw"),
                 hidden_labels=(AERO_LAG_LABEL,), geometry=TURBINE_GEOMETRY),
        AppModel(DECK, deck=True, title="Your turbine: zipped OpenFAST deck (upload)", default_method="coleman",
                 sweep_axes=(SweepAxis("rotor_speed", "rpm", (2.0, 12.0, 11), "rotor speed"),),
                 hidden_labels=(AERO_LAG_LABEL,), geometry=TURBINE_GEOMETRY,
                 description="Your own turbine: upload its OpenFAST deck as one .zip (the main .fst file, ElastoDyn "
                             "with its blade and tower files, AeroDyn 15 with its blade and airfoil polar files, "
                             "InflowWind; optionally an operating schedule .csv with columns wind_speed_m_s, "
                             "rotor_speed_rpm, pitch_deg). It is read in memory for this browser session only; at "
                             f"most {MAX_ZIP_BYTES // 2 ** 20} MB zipped, {MAX_MEMBERS} files, "
                             f"{MAX_MEMBER_BYTES // 2 ** 20} MB per file, {MAX_TOTAL_BYTES // 2 ** 20} MB unzipped."),
        AppModel("flapwise", FlapwiseModel, geometry={"flap": "flap", "tilt": "tilt", "yaw": "yaw"}),
        AppModel("edgewise", EdgewiseModel, geometry={"edge": "edge", "tower": "tower_ss"}),
        AppModel("turbine-structure", TurbineModel, fixed={"aero": False},
                 presets={"rpm": 12.0, "pitch": 0.0, "gravity": False, "tilt": False},
                 title="NREL 5-MW structure (no aerodynamics)",
                 description="NREL 5-MW reference turbine, structural model only: flexible blades (1st/2nd flap, "
                             "1st edge), tower fore-aft and side-side bending, drivetrain torsion; gravity, ice on "
                             "blade 1, unequal blade stiffness and pitch offsets make it anisotropic.",
                 sweep_axes=(SweepAxis("rotor_speed", "rpm", (1.0, 15.0, 15), "rotor speed"),),
                 default_method="coleman", geometry=TURBINE_GEOMETRY),
        AppModel(OPENFAST, title="OpenFAST linearisation files (upload)",
                 sweep_axes=(SweepAxis("operating_points", "", (0.0, 1.0, 2), "uploaded operating points"),),
                 methods=("mbc-average", "floquet"), default_method="mbc-average",
                 description="Your OpenFAST linearisation: upload the .lin files (all azimuths of one or more "
                             f"operating points; at most {MAX_UPLOAD_FILE_BYTES // 2 ** 20} MB per file, "
                             f"{MAX_UPLOAD_TOTAL_BYTES // 2 ** 20} MB in total). **mbc-average** is OpenFAST's own "
                             "answer (MBC3 averaged over azimuth, which drops the periodic anisotropy); **floquet** "
                             "fits A(psi) over the azimuths and runs the exact periodic analysis. The files stay in "
                             "this browser session only."),
    ]
    return {m.key: m for m in models}


#: every model of the page, in the order of the model menu
MODELS = _models()

#: the model shown when the page opens
DEFAULT_MODEL = "turbine"
