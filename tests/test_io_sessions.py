"""labkit.io helpers that find things: the shipped sessions in data/ and the real datasets in
data/real/.

Oracles: the files actually in data/ (listed with pathlib, read with json) and temporary folders
built here.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from labkit import datasets
from labkit import io as lkio

DATA = Path(__file__).resolve().parents[1] / "data"
CALIBRATION = ("tcp", "plane", "payload")


def _sidecars():
    return {
        p.stem: json.loads(p.read_text(encoding="utf-8"))
        for p in DATA.glob("*.json")
        if (DATA / f"{p.stem}.csv").is_file()
    }


def test_data_dir_is_the_projects_data_folder():
    assert lkio.DATA_DIR == DATA and datasets.DATA_DIR == DATA


def test_list_sessions_lists_every_recording_with_its_sidecar():
    side = _sidecars()
    df = lkio.list_sessions()
    assert df["name"].tolist() == sorted(side)
    for row in df.itertuples():
        assert row.procedure == side[row.name]["procedure"]
        assert row.format == side[row.name]["format"]
        assert row.description == side[row.name].get("description", "")
        assert row.path == DATA / f"{row.name}.csv"


@pytest.mark.parametrize("procedure", CALIBRATION)
def test_list_sessions_by_procedure_has_a_good_and_a_poor_session(procedure):
    names = lkio.list_sessions(procedure)["name"].tolist()
    assert names == sorted(n for n, m in _sidecars().items() if m["procedure"] == procedure)
    assert any("good" in n for n in names) and any("poor" in n for n in names)


def test_every_calibration_session_loads_by_name_with_its_ground_truth():
    for procedure in CALIBRATION:
        for name in lkio.list_sessions(procedure)["name"]:
            rec = lkio.load_session(name)
            assert rec.procedure == procedure and rec.path == DATA / f"{name}.csv"
            assert dict(rec.ground_truth) == _sidecars()[name]["ground_truth"]


def test_session_path_accepts_a_name_or_a_file_name():
    assert (
        lkio.session_path("tcp_good") == lkio.session_path("tcp_good.csv") == DATA / "tcp_good.csv"
    )


@pytest.mark.parametrize("name", ["no_such_session", "../data/tcp_good", "data/tcp_good", ""])
def test_session_path_rejects_unknown_names_listing_the_known_ones(name):
    with pytest.raises(ValueError, match=r"name: expected one of .*tcp_good.*, got"):
        lkio.session_path(name)


def test_session_path_type_and_directory_errors(tmp_path):
    with pytest.raises(TypeError, match="name: expected a session name"):
        lkio.session_path(DATA / "tcp_good.csv")
    with pytest.raises(ValueError, match="directory: expected a folder"):
        lkio.list_sessions(directory=tmp_path / "missing")
    with pytest.raises(ValueError, match="procedure: expected one of"):
        lkio.list_sessions("pivot")


def test_sessions_in_another_folder(tmp_path):
    for suffix in (".csv", ".json"):
        shutil.copy(DATA / f"tcp_poor{suffix}", tmp_path / f"mine{suffix}")
    (tmp_path / "orphan.csv").write_text("x_mm\n1\n")  # no sidecar: not a session
    df = lkio.list_sessions(directory=tmp_path)
    assert df["name"].tolist() == ["mine"]
    rec = lkio.load_session("mine", directory=tmp_path)
    np.testing.assert_array_equal(rec.flange_poses(), lkio.load_session("tcp_poor").flange_poses())


def test_ground_truth_only_for_simulated_recordings(tmp_path):
    meta = json.loads((DATA / "tcp_poor.json").read_text(encoding="utf-8"))
    meta.update(simulated=False, recorded_how="pendant readout, by hand")
    shutil.copy(DATA / "tcp_poor.csv", tmp_path / "real.csv")
    lkio.write_sidecar(tmp_path / "real.csv", meta)
    assert lkio.load_recording(tmp_path / "real.csv").ground_truth is None
    truth = lkio.load_session("tcp_poor").ground_truth
    with pytest.raises(TypeError):
        truth["tcp_m"] = None  # read-only


def test_plane_points_and_orientation_pose_follow_the_labels():
    rec = lkio.load_session("plane_good")
    labels = list(rec.labels())
    P = rec.tcp_poses()[:, :3]
    pts = rec.plane_points()
    np.testing.assert_array_equal(
        pts[:3], P[[labels.index(r) for r in ("origin", "x_axis", "y_axis")]]
    )
    np.testing.assert_array_equal(pts[3:], P[[k for k, r in enumerate(labels) if r == "extra"]])
    np.testing.assert_array_equal(
        rec.orientation_pose(), rec.flange_poses()[labels.index("orientation")]
    )
    assert lkio.load_session("plane_poor").plane_points().shape == (3, 3)
    with pytest.raises(lkio.RecordingError, match="plane_points: expected a plane recording"):
        lkio.load_session("tcp_good").plane_points()


def test_plane_recording_without_orientation_row(tmp_path):
    src = (DATA / "plane_poor.csv").read_text(encoding="utf-8").splitlines()
    kept = [ln for ln in src if not ln.endswith(",orientation")]
    assert len(kept) == len(src) - 1
    (tmp_path / "p.csv").write_text("\n".join(kept) + "\n", encoding="utf-8")
    shutil.copy(DATA / "plane_poor.json", tmp_path / "p.json")
    with pytest.raises(lkio.RecordingError, match="csv_sha256"):  # the CSV was edited
        lkio.load_recording(tmp_path / "p.csv")
    meta = {k: v for k, v in lkio.read_sidecar(tmp_path / "p.csv").items() if k != "csv_sha256"}
    lkio.write_sidecar(tmp_path / "p.csv", meta)  # as a hand-edited pair: no hash to check
    assert lkio.load_recording(tmp_path / "p.csv").orientation_pose() is None


# ---------------------------------------------------------------------------- real data


def test_real_data_dir_is_data_real():
    assert lkio.REAL_DATA_DIR == DATA / "real" and lkio.REAL_DATA_DIR.is_dir()
    assert lkio.real_data_path() == lkio.REAL_DATA_DIR


def test_real_data_path_finds_the_shipped_files():
    assert lkio.real_data_path("ur5e_weijieyong") == DATA / "real" / "ur5e_weijieyong"
    path = lkio.real_data_path("ft_sensor_leledeyuan00", "recorded_messages_pose.txt")
    assert path == DATA / "real" / "ft_sensor_leledeyuan00" / "recorded_messages_pose.txt"
    assert path.is_file()
    # one component with a slash is the same as two
    assert lkio.real_data_path("ur5e_weijieyong/calibration.conf") == lkio.real_data_path(
        "ur5e_weijieyong", "calibration.conf"
    )


def test_real_data_path_names_what_exists_when_a_name_is_wrong():
    with pytest.raises(
        ValueError,
        match=r"parts: expected one of .*ft_sensor_leledeyuan00.*"
        r"ur5e_weijieyong in real/, got 'ur5e'",
    ):
        lkio.real_data_path("ur5e")
    with pytest.raises(
        ValueError,
        match=r"expected one of LICENSE, PROVENANCE\.md, "
        r"calibration\.conf, .* in real/ur5e_weijieyong/, got "
        r"'calibration\.yaml'",
    ):
        lkio.real_data_path("ur5e_weijieyong", "calibration.yaml")
    with pytest.raises(ValueError, match=r"real/ur5e_weijieyong/LICENSE is a file, not a folder"):
        lkio.real_data_path("ur5e_weijieyong", "LICENSE", "x")


def test_real_data_path_follows_real_data_dir(tmp_path, monkeypatch):
    (tmp_path / "mine").mkdir()
    (tmp_path / ".hidden").mkdir()
    monkeypatch.setattr(lkio, "REAL_DATA_DIR", tmp_path)
    assert lkio.real_data_path("mine") == tmp_path / "mine"
    with pytest.raises(ValueError, match=r"expected one of mine in real/, got '\.hidden'"):
        lkio.real_data_path(".hidden")


@pytest.mark.parametrize(
    "parts, error",
    [
        (("/etc",), ValueError),
        (("..", "x"), ValueError),
        (("ur5e_weijieyong", "../.."), ValueError),
        (("",), ValueError),
        ((3,), TypeError),
    ],
)
def test_real_data_path_stays_inside(parts, error):
    with pytest.raises(error, match="parts"):
        lkio.real_data_path(*parts)


def test_the_old_reference_data_helpers_are_gone():
    for name in ("refdata_dir", "refdata_path", "REFDATA_ENV"):
        assert not hasattr(lkio, name) and name not in lkio.__all__
