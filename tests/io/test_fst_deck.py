"""The OpenFAST main-file reader: module files by relative path, notes on what is not modelled,
errors naming file, line and field, the byte cap."""
import re
import shutil

import pytest

from engine.core.validation import InputError
from engine.io import PACKAGE_DATA
from engine.io.fst_deck import read_fst
from engine.io.openfast_deck import read_openfast_file

IEA = PACKAGE_DATA / "iea15mw"
FST = "IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile.fst"


@pytest.fixture
def deck(tmp_path):
    """A copy of the IEA 15-MW deck (same folder layout) to break."""
    shutil.copytree(IEA, tmp_path / "iea")
    return tmp_path / "iea"


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def _line_of(path, token):
    return next(i for i, line in enumerate(path.read_text().splitlines(), start=1) if token in line)


def test_iea_main_file_resolves_its_module_files():
    d = read_fst(IEA / FST)
    assert d.elastodyn.name == "IEA-15-240-RWT-Monopile_ElastoDyn.dat" and d.elastodyn.is_file()
    assert d.aerodyn.name == "IEA-15-240-RWT-Monopile_AeroDyn15.dat" and d.aerodyn.is_file()
    # relative path into the sibling folder of the published layout
    assert d.inflow.resolve() == (IEA / "IEA-15-240-RWT" / "IEA-15-240-RWT_InflowFile.dat").resolve()
    assert d.title == "IEA 15 MW offshore reference model monopile configuration"
    # HydroDyn/SubDyn/ServoDyn files are named but absent: fine, and said
    notes = " ".join(d.notes)
    assert "HydroDyn, SubDyn not modelled (a fixed-bottom model)" in notes
    assert "ServoDyn" in notes


def test_missing_module_file_names_main_file_line_and_field(deck):
    fst = deck / FST
    (deck / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile_AeroDyn15.dat").unlink()
    line = _line_of(fst, "AeroFile")
    with pytest.raises(InputError, match=rf"IEA-15-240-RWT-Monopile\.fst, line {line}: field AeroFile: "
                                         r"AeroDyn file 'IEA-15-240-RWT-Monopile_AeroDyn15\.dat' not found"):
        read_fst(fst)


def test_unsupported_switch_names_line_and_field(deck):
    fst = deck / FST
    _edit(fst, "2                      CompAero", "1                      CompAero")
    line = _line_of(fst, "CompAero")
    with pytest.raises(InputError, match=rf"\.fst, line {line}: field CompAero: AeroDyn 14"):
        read_fst(fst)
    _edit(fst, "1                      CompAero", "x                      CompAero")
    with pytest.raises(InputError, match=rf"\.fst, line {line}: field CompAero: expected an integer, got 'x'"):
        read_fst(fst)


def test_no_aerodynamics_and_no_inflow_are_notes(deck):
    fst = deck / FST
    _edit(fst, "2                      CompAero", "0                      CompAero")
    _edit(fst, "1                      CompInflow", "0                      CompInflow")
    d = read_fst(fst)
    assert d.aerodyn is None and d.inflow is None
    assert any("structure only" in n for n in d.notes)


def test_files_are_read_with_a_byte_cap(deck):
    path = deck / FST
    size = path.stat().st_size
    assert read_openfast_file(path, max_bytes=size).lines  # exactly at the cap: read
    with pytest.raises(InputError, match=re.escape(f"cannot read turbine input file {str(path)!r}: larger than "
                                                   f"{size - 1} bytes")):
        read_openfast_file(path, max_bytes=size - 1)
