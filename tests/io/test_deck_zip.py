"""A turbine deck read from a zip archive in memory: the IEA 15-MW deck zipped here gives the
built-in turbine; the archive limits (size, member count, per-file and total size, zip bombs),
member names (absolute, ``..``, duplicates) and references leaving the archive are refused with
messages naming the archive, member, line and field; a model of an uploaded deck carries its
archive to another process."""
import gc
import io
import pickle
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import engine.io.deck_zip as deck_zip
from engine.core.validation import InputError
from engine.io import PACKAGE_DATA
from engine.io.archive_path import ArchivePath, archive_by_key
from engine.io.deck_zip import read_deck_zip, read_deck_zip_file
from engine.models.turbine.catalog import load_deck_zip, turbine_deck
from engine.models.turbine.model import TurbineModel

IEA = PACKAGE_DATA / "iea15mw"
MAIN = "IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile.fst"
ELASTODYN = "IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile_ElastoDyn.dat"
AERODYN = "IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile_AeroDyn15.dat"
POLAR_07 = "IEA-15-240-RWT/Airfoils/IEA-15-240-RWT_AeroDyn15_Polar_07.dat"


def iea_files(prefix: str = "deck/") -> dict:
    """Member name -> bytes of the IEA 15-MW deck as shipped (its published folder layout)."""
    return {prefix + p.relative_to(IEA).as_posix(): p.read_bytes() for p in sorted(IEA.rglob("*")) if p.is_file()}


def zipped(files: dict, method=zipfile.ZIP_DEFLATED) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", method) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return buf.getvalue()


def edited(files: dict, member: str, old: str, new: str) -> dict:
    text = files[member].decode()
    assert old in text
    return {**files, member: text.replace(old, new, 1).encode()}


def line_of(data: bytes, token: str) -> int:
    return next(i for i, line in enumerate(data.decode().splitlines(), start=1) if token in line)


# ---- a good deck ---------------------------------------------------------------------------------
def test_zipped_iea_deck_resolves_its_files_inside_the_archive():
    zd = read_deck_zip(zipped(iea_files()), "iea.zip")
    assert isinstance(zd.fst.elastodyn, ArchivePath)
    assert str(zd.fst.elastodyn) == "iea.zip:deck/" + ELASTODYN
    assert str(zd.fst.aerodyn) == "iea.zip:deck/" + AERODYN
    # "../IEA-15-240-RWT/..." of the main file, resolved inside the archive
    assert str(zd.fst.inflow) == "iea.zip:deck/IEA-15-240-RWT/IEA-15-240-RWT_InflowFile.dat"
    assert str(zd.schedule) == "iea.zip:deck/operating_points.csv"
    assert zd.fst.title == "IEA 15 MW offshore reference model monopile configuration"


def test_zipped_iea_deck_is_the_built_in_turbine():
    deck = load_deck_zip(zipped(iea_files()), "iea.zip")
    built_in = turbine_deck("iea15mw")
    assert deck.name.startswith("zip:") and len(deck.name) == 20
    assert deck.title == "iea.zip: IEA-15-240-RWT-Monopile.fst"
    assert deck.archive is not None and turbine_deck(deck.name) is deck
    a, b = deck.definition, built_in.definition
    assert a.tip_radius == b.tip_radius == 120.97 and a.gearbox_ratio == b.gearbox_ratio == 1.0
    assert a.blade_mass == b.blade_mass and a.tower_base_height == b.tower_base_height == 15.0
    np.testing.assert_array_equal(a.blades[0].flap_stiffness, b.blades[0].flap_stiffness)
    np.testing.assert_array_equal(a.tower.fa_stiffness, b.tower.fa_stiffness)
    np.testing.assert_array_equal(deck.schedule.rpm, built_in.schedule.rpm)
    # its own slider ranges, like the built-in deck's
    assert deck.max_ice_mass == built_in.max_ice_mass == 70000.0
    assert deck.max_rotor_speed_rpm == built_in.max_rotor_speed_rpm == 20.0
    # the same structural system at 5 rpm (numbers, not "it runs")
    kw = dict(aero=False, gravity=False, rpm=5.0, pitch=0.0)
    sa = TurbineModel(turbine=deck.name, **kw).modes("coleman")
    sb = TurbineModel(turbine="iea15mw", **kw).modes("coleman")
    assert [m.label for m in sa.modes] == [m.label for m in sb.modes]
    np.testing.assert_allclose([m.frequency_hz for m in sa.modes], [m.frequency_hz for m in sb.modes], rtol=1e-12)


def test_the_same_bytes_are_decompressed_once():
    data = zipped(iea_files())
    first = read_deck_zip(data, "a.zip")
    second = read_deck_zip(data, "b.zip")
    assert second.archive is first.archive


def test_deck_without_schedule_says_rpm_and_pitch_are_set_by_hand():
    files = {k: v for k, v in iea_files().items() if not k.endswith(".csv")}
    deck = load_deck_zip(zipped(files), "nocsv.zip")
    assert deck.schedule is None
    assert any("no operating schedule" in n for n in deck.notes)
    with pytest.raises(InputError, match="has no operating schedule: set the rotor speed and the pitch"):
        TurbineModel(turbine=deck.name, wind_speed=9.0)


def test_cli_reads_a_zipped_deck_by_path(tmp_path, capsys):
    import json

    from engine.cli.main import main
    path = tmp_path / "iea.zip"
    path.write_bytes(zipped(iea_files()))
    assert main(["modes", "--model", "turbine", "--turbine", str(path), "--no-aero", "--no-gravity", "--rpm", "5",
                 "--pitch", "0", "--method", "coleman", "--json"]) == 0
    out, err = capsys.readouterr()
    doc = json.loads(out)
    api = TurbineModel(turbine="iea15mw", aero=False, gravity=False, rpm=5.0, pitch=0.0).modes("coleman")
    assert [m["frequency_hz"] for m in doc["modes"]] == [m.frequency_hz for m in api.modes]
    assert "note: the tower is clamped at its base height 15 m" in err
    assert read_deck_zip_file(path).fst.elastodyn.name == Path(ELASTODYN).name


def test_a_model_of_an_uploaded_deck_carries_its_archive_to_another_process():
    deck = load_deck_zip(zipped(iea_files()), "iea.zip")
    model = TurbineModel(turbine=deck.name, aero=False, gravity=False, rpm=5.0, pitch=0.0)
    expected = [m.frequency_hz for m in model.modes("coleman").modes]
    blob = pickle.dumps(model)
    # the archive once, compressed: the deck's members are 1.2 MB of text
    assert len(blob) < 400_000
    code = ("import pickle, sys; m = pickle.loads(sys.stdin.buffer.read()); "
            "print(repr([x.frequency_hz for x in m.modes('coleman').modes]))")
    done = subprocess.run([sys.executable, "-c", code], input=blob, capture_output=True, timeout=120,
                          cwd=Path(__file__).resolve().parents[2])
    assert done.returncode == 0, done.stderr.decode()
    assert eval(done.stdout.decode()) == expected


def test_unpickled_in_a_process_that_lost_the_archive_the_model_brings_it_back():
    deck = load_deck_zip(zipped(edited(iea_files(), "deck/" + ELASTODYN, "HubMass", "HubMass")), "x.zip")
    key = deck.name
    blob = pickle.dumps(TurbineModel(turbine=key, aero=False, rpm=5.0, pitch=0.0))
    del deck
    from engine.models.turbine import catalog, model as model_module
    catalog._cached.cache_clear()
    for fn in (model_module._turbine, model_module._structure, model_module._aero_rotor):
        fn.cache_clear()
    gc.collect()
    assert archive_by_key(key) is None
    with pytest.raises(InputError, match="no longer loaded"):
        turbine_deck(key)
    restored = pickle.loads(blob)
    assert archive_by_key(key) is not None
    assert restored.deck.definition.tip_radius == 120.97


# ---- errors naming the member, line and field ----------------------------------------------------
def test_missing_member_names_the_main_file_line_and_field():
    files = iea_files()
    del files["deck/" + AERODYN]
    line = line_of(files["deck/" + MAIN], "AeroFile")
    with pytest.raises(InputError, match=rf"^IEA-15-240-RWT-Monopile\.fst, line {line}: field AeroFile: AeroDyn "
                                         r"file 'IEA-15-240-RWT-Monopile_AeroDyn15\.dat' not found \(looked in "
                                         r"'iea\.zip:deck/IEA-15-240-RWT-Monopile'\)"):
        read_deck_zip(zipped(files), "iea.zip")


def test_missing_polar_names_the_aerodyn_file_and_field():
    files = iea_files()
    del files["deck/" + POLAR_07]
    with pytest.raises(InputError, match=r"iea\.zip:deck/IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile_AeroDyn15"
                                         r"\.dat, field AFNames\(8\): airfoil file .*Polar_07\.dat' not found"):
        load_deck_zip(zipped(files), "iea.zip")


def test_malformed_value_names_the_member_line_and_field():
    files = edited(iea_files(), "deck/" + ELASTODYN, "120.97", "12O.97")
    line = line_of(files["deck/" + ELASTODYN], "12O.97")
    with pytest.raises(InputError, match=rf"IEA-15-240-RWT-Monopile_ElastoDyn\.dat, line {line}: field TipRad: "
                                         r"expected a number, got '12O\.97'"):
        load_deck_zip(zipped(files), "bad.zip")


def test_no_main_file_or_two_are_refused():
    files = {k: v for k, v in iea_files().items() if not k.endswith(".fst")}
    with pytest.raises(InputError, match=r"^x\.zip: the archive holds no \.fst file"):
        read_deck_zip(zipped(files), "x.zip")
    files = {**iea_files(), "deck/other.fst": b"x"}
    with pytest.raises(InputError, match=r"^x\.zip: the archive holds 2 \.fst files \(deck/IEA.*, deck/other\.fst\)"):
        read_deck_zip(zipped(files), "x.zip")


def test_not_a_zip_archive():
    with pytest.raises(InputError, match=r"^x\.zip: not a readable zip archive"):
        read_deck_zip(b"PK\x03\x04 not really", "x.zip")
    with pytest.raises(InputError, match="must be bytes"):
        read_deck_zip("text", "x.zip")


# ---- path traversal ------------------------------------------------------------------------------
@pytest.mark.parametrize("member, why", [
    ("../evil.dat", r"'\.\.' in a file name"),
    ("deck/../../evil.dat", r"'\.\.' in a file name"),
    ("/etc/evil.dat", "absolute paths"),
    ("C:/evil.dat", "absolute paths"),
    ("deck\\..\\..\\evil.dat", r"'\.\.' in a file name"),
    ("deck/a\x01b.dat", "control characters"),
])
def test_member_names_outside_the_tree_are_refused(member, why):
    files = {**iea_files(), member: b"x"}
    with pytest.raises(InputError, match=rf"^iea\.zip: member .*: .*{why}"):
        read_deck_zip(zipped(files), "iea.zip")


def test_a_name_twice_is_refused():
    files = {**iea_files(), "DECK/operating_points.csv": b"x"}
    with pytest.raises(InputError, match=r"occurs twice"):
        read_deck_zip(zipped(files), "iea.zip")


def test_references_leaving_the_archive_name_no_file(tmp_path):
    """A deck cannot read the machine's files: an absolute path (of a file that exists) or a
    relative path climbing out of the archive is "not found", with the line and field."""
    outside = tmp_path / "ElastoDyn.dat"
    outside.write_bytes(iea_files()["deck/" + ELASTODYN])
    main = "deck/" + MAIN
    old = '"IEA-15-240-RWT-Monopile_ElastoDyn.dat"'
    for ref in (str(outside), "../../../../../../../.." + str(outside), "../../ElastoDyn.dat"):
        files = edited(iea_files(), main, old, f'"{ref}"')
        files = {k: v for k, v in files.items() if not k.endswith("_ElastoDyn.dat")}
        line = line_of(files[main], "EDFile")
        with pytest.raises(InputError, match=rf"\.fst, line {line}: field EDFile: ElastoDyn file .* not found"):
            read_deck_zip(zipped(files), "iea.zip")


# ---- size limits ---------------------------------------------------------------------------------
def test_zip_bomb_is_refused_before_decompression():
    bomb = {**iea_files(), "deck/zeros.dat": b"0" * (6 * 2 ** 20)}  # 6 MiB of zeros: about 6 KiB compressed
    with pytest.raises(InputError, match=r"^bomb\.zip: member 'deck/zeros\.dat' expands \d+ times .* more than the "
                                         r"limit of 200 \(a zip bomb\?\)"):
        read_deck_zip(zipped(bomb), "bomb.zip")


def test_a_member_above_the_file_limit_is_refused():
    digits = (np.random.default_rng(0).integers(0, 10, 9 * 2 ** 20) + ord("0")).astype(np.uint8).tobytes()
    big = {**iea_files(), "deck/big.dat": digits}  # compresses about 2 times: the archive is within its limit
    with pytest.raises(InputError, match=r"member 'deck/big\.dat' is 9 MiB uncompressed, larger than the limit of "
                                         r"8 MiB per file"):
        read_deck_zip(zipped(big), "big.zip")


def test_total_uncompressed_size_is_limited(monkeypatch):
    monkeypatch.setattr(deck_zip, "MAX_TOTAL_BYTES", 1_000_000)
    # bytes of their own: an equal archive another test zipped in the same two seconds (zip time
    # stamps) and still held by a loaded turbine would be returned without being read again
    files = {**iea_files(), "deck/this_test.txt": b"total size limit"}
    with pytest.raises(InputError, match=r"the files of the archive total more than the limit of 977 KiB"):
        read_deck_zip(zipped(files), "iea.zip")


def test_too_many_members_are_refused():
    files = {**iea_files(), **{f"deck/extra/{k}.txt": b"" for k in range(deck_zip.MAX_MEMBERS)}}
    with pytest.raises(InputError, match=rf"^many\.zip: the archive holds {len(files)} files, more than the limit "
                                         r"of 500"):
        read_deck_zip(zipped(files), "many.zip")


def test_archive_above_the_size_limit_is_refused(monkeypatch):
    monkeypatch.setattr(deck_zip, "MAX_ZIP_BYTES", 100_000)
    with pytest.raises(InputError, match=r"^iea\.zip is \d+ KiB, larger than the limit of 97\.7 KiB for a zipped "
                                         r"deck"):
        read_deck_zip(zipped(iea_files()), "iea.zip")


def test_a_lying_directory_cannot_decompress_more_than_it_declares():
    """A member whose header declares fewer bytes than its data holds: decompression stops at the
    declared size and the CRC check refuses it."""
    data = bytearray(zipped({**iea_files(), "deck/zeros.dat": b"0" * 100_000}))
    # patch the central directory's uncompressed size of the last member to 1000 bytes
    zf = zipfile.ZipFile(io.BytesIO(bytes(data)))
    info = zf.getinfo("deck/zeros.dat")
    cd = bytes(data).rfind(b"PK\x01\x02")  # the central directory entry of the last member
    assert cd > 0 and info.file_size == 100_000
    data[cd + 24:cd + 28] = (1000).to_bytes(4, "little")
    with pytest.raises(InputError, match=r"member 'deck/zeros\.dat' cannot be decompressed"):
        read_deck_zip(bytes(data), "lying.zip")


def test_only_the_files_the_deck_reads_are_kept_and_sent():
    """Anything else in the archive (documents, a wind file) is dropped once the deck is loaded:
    it is neither held in memory nor pickled with the jobs."""
    noise = (np.random.default_rng(1).integers(0, 10, 3 * 2 ** 20) + ord("0")).astype(np.uint8).tobytes()
    files = {**iea_files(), "deck/wind/turbulence.bts": noise}
    deck = load_deck_zip(zipped(files), "noisy.zip")
    kept = set(deck.archive.members)
    assert "deck/wind/turbulence.bts" not in kept and "deck/LICENSE" not in kept
    assert "deck/" + MAIN in kept and "deck/" + POLAR_07 in kept and "deck/operating_points.csv" in kept
    assert len(pickle.dumps(deck.archive)) < 300_000
    # reading the deck again (another process, an evicted cache) reads the same files
    from engine.io.deck_zip import archive_deck
    assert archive_deck(deck.archive).fst.elastodyn.is_file()
