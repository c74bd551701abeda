"""OpenFAST linearisation files: import, OpenFAST's azimuth-averaged MBC3, and the periodic model.

- :func:`load_lin_set` reads ``.lin`` files of one operating point (:mod:`.lin_file`, :mod:`.lin_set`).
- :func:`mbc_average_modes` gives OpenFAST's answer (MBC3 per file, averaged over azimuth,
  eigenanalysis; :mod:`.mbc`) as an engine ``ModalResult`` (method ``mbc-average``).
- :func:`periodic_system` fits ``A(psi)`` over azimuth and returns an engine ``PeriodicSystem`` for
  ``engine.analyze(system, method="floquet")`` and the other periodic methods (:mod:`.periodic`).
- :func:`lin_modes` and :func:`lin_campbell` run any method on one set or tracked over operating
  points; :mod:`.writer` writes ``.lin`` files (tests, synthetic cases).

Bad files raise :class:`engine.core.validation.InputError` naming the file and line.
"""
from engine.models.openfast_lin.campbell import group_lin_files, lin_campbell
from engine.io.lin_file import LinFile, VariableTable, parse_lin_text, read_lin_file
from engine.models.openfast_lin.lin_set import LinSet, lin_set_from_files, load_lin_set
from engine.models.openfast_lin.mbc import MBCResult, mbc_average
from engine.models.openfast_lin.modes import LIN_METHODS, lin_labelling, lin_modes, mbc_average_modes
from engine.models.openfast_lin.periodic import (AzimuthSamplingWarning, PeriodicFit, averaging_eigenvalue_shift,
                                                 periodic_fit, periodic_system)
from engine.io.lin_writer import write_lin_file, write_system_lin_files

__all__ = ["LinFile", "VariableTable", "LinSet", "read_lin_file", "parse_lin_text", "load_lin_set",
           "lin_set_from_files", "MBCResult", "mbc_average", "mbc_average_modes", "periodic_system", "periodic_fit",
           "PeriodicFit", "AzimuthSamplingWarning", "averaging_eigenvalue_shift", "lin_modes", "lin_labelling",
           "LIN_METHODS", "lin_campbell", "group_lin_files", "write_lin_file", "write_system_lin_files"]
