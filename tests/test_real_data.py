"""The real datasets shipped in data/real/: provenance, licences, and unchanged copies.

Oracles: the folder listing itself, the source's own files in ../shared/refdata (byte-for-byte
comparison; skipped without that folder), and a text search of everything user-facing for
pointers outside the project.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from labkit import io as lkio

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT / "data" / "real"

#: Each shipped folder: its folder in the shared reference data, and the licence file the source
#: has (None: the source has no licence file).
FOLDERS = {
    "ur5e_weijieyong": ("datasets/weijieyong__UR_kinematics_calib", "LICENSE"),
    "ft_sensor_leledeyuan00": ("datasets/leledeyuan00__Gravity-Compensation-F-T-sensor", None),
    "factory_calibrations": ("calibration_examples", "LICENSE.Universal_Robots_ROS_Driver"),
}
#: Files labkit wrote itself (not copies of the source).
OURS = {"PROVENANCE.md", "README.md"}
#: Licence texts that the shared copy does not hold (the source repository's own LICENSE file).
LICENCES_NOT_IN_SHARED = {"LICENSE.Universal_Robots_ROS_Driver"}
#: Shared files deliberately not duplicated, and where labkit ships them instead.
SHIPPED_ELSEWHERE = {
    "calibration_examples/weijieyong__UR_kinematics_calib__configs_calibration.conf": (
        "ur5e_weijieyong/calibration.conf"
    ),
}


def _data_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_file() and p.name not in OURS)


def test_the_real_data_folder_is_the_one_labkit_uses():
    assert lkio.REAL_DATA_DIR.resolve() == REAL.resolve()
    assert sorted(p.name for p in REAL.iterdir() if p.is_dir()) == sorted(FOLDERS)
    assert sorted(p.name for p in REAL.iterdir() if p.is_file()) == ["README.md"]


@pytest.mark.parametrize("name", sorted(FOLDERS))
def test_every_folder_has_provenance_and_its_licence(name):
    folder = REAL / name
    provenance = (folder / "PROVENANCE.md").read_text(encoding="utf-8")
    _, licence = FOLDERS[name]
    for heading in ("licence", "units", "frame", "use"):
        assert heading in provenance.lower(), f"{name}/PROVENANCE.md says nothing on {heading}"
    assert "github.com/" in provenance, f"{name}/PROVENANCE.md: link the source repository"
    for path in _data_files(folder):  # every file is accounted for
        assert f"`{path.name}`" in provenance, f"{name}/PROVENANCE.md does not name {path.name}"
    licences = sorted(p.name for p in folder.iterdir() if p.name.startswith("LICENSE"))
    if licence is None:
        assert licences == [] and "no licence file" in provenance
    else:
        assert licences == [licence] and (folder / licence).stat().st_size > 200
        assert f"`{licence}`" in provenance


def test_the_index_lists_every_folder():
    index = (REAL / "README.md").read_text(encoding="utf-8")
    for name in FOLDERS:
        assert f"({name}/PROVENANCE.md)" in index, f"data/real/README.md does not link {name}"


def test_licence_texts_are_the_sources():
    assert (REAL / "ur5e_weijieyong" / "LICENSE").read_text().startswith("MIT License")
    apache = (REAL / "factory_calibrations" / "LICENSE.Universal_Robots_ROS_Driver").read_text()
    assert "Apache License" in apache and "Version 2.0, January 2004" in apache


@pytest.mark.parametrize("name", sorted(FOLDERS))
def test_files_are_byte_identical_to_the_source(refdata, name):
    source = refdata / FOLDERS[name][0]
    for path in _data_files(REAL / name):
        if path.name in LICENCES_NOT_IN_SHARED:
            continue
        assert path.read_bytes() == (source / path.name).read_bytes(), f"{name}/{path.name}"


def test_every_source_file_is_shipped(refdata):
    for name, (shared, _) in FOLDERS.items():
        for src in sorted((refdata / shared).iterdir()):
            rel = f"{shared}/{src.name}"
            shipped = REAL / SHIPPED_ELSEWHERE.get(rel, f"{name}/{src.name}")
            assert shipped.is_file(), f"{rel} is not in data/real/"
            assert shipped.read_bytes() == src.read_bytes(), rel


def _user_facing_files():
    for top in ("labkit", "notebooks", "data"):
        for path in sorted((ROOT / top).rglob("*")):
            if (
                path.is_file()
                and not {"__pycache__", ".ipynb_checkpoints"} & set(path.parts)
                and path.suffix in {".py", ".ipynb", ".md", ".json", ".csv", ".txt", ".toml"}
            ):
                yield path
    yield ROOT / "README.md"


def test_nothing_user_facing_points_outside_the_project():
    pattern = re.compile(r"shared/refdata|\.\./shared|LABKIT_REFDATA|refdata_path|refdata_dir")
    found = []
    for path in _user_facing_files():
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if pattern.search(line):
                found.append(f"{path.relative_to(ROOT)}:{k}: {line.strip()[:80]}")
    assert found == [], "\n".join(found)
