"""Plausibility gates on recordings and sidecars: numbers a UR arm cannot report are refused.

Each property runs over many generated cases (hypothesis): a scaled position cell, an implausible
sidecar number, an unknown robot, a payload set on the controller, joints that do not match the
poses, an outlying pose in a fit, rotation vectors in degrees, and what the writers refuse.
"""

from __future__ import annotations

import io as _stdio
import json
import re
import shutil
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from labkit import __main__ as cli
from labkit import calibration as cal
from labkit import datasets
from labkit import io as lkio
from labkit.transforms import matrix_from_rotvec
from tests.tools.sidecars import tcp_sidecar

PENDANT_SESSIONS = ("tcp_good", "tcp_poor", "plane_good", "plane_poor", "payload_good")
FIXTURE = settings(
    max_examples=25, suppress_health_check=[HealthCheck.function_scoped_fixture], deadline=None
)


def copy_session(tmp_path, name: str, *, csv_edit=None, meta_edit=None):
    """A shipped session copied to tmp_path, its CSV lines and sidecar edited (hash dropped)."""
    src = lkio.DATA_DIR / f"{name}.csv"
    tmp_path.mkdir(parents=True, exist_ok=True)
    dst = tmp_path / f"{name}.csv"
    shutil.copyfile(src, dst)
    meta = json.loads(lkio.sidecar_path(src).read_text())
    meta.pop("csv_sha256", None)  # an edited CSV: the hash would (rightly) refuse it
    if meta_edit is not None:
        meta_edit(meta)
    lkio.sidecar_path(dst).write_text(json.dumps(meta))
    if csv_edit is not None:
        lines = dst.read_text().splitlines()
        csv_edit(lines)
        dst.write_text("\n".join(lines) + "\n")
    return dst


def run(*argv):
    out, err = _stdio.StringIO(), _stdio.StringIO()
    code = cli.main(list(argv), stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("name", [n for n in lkio.list_sessions()["name"]])
def test_every_shipped_session_passes_the_gates(name):
    lkio.load_session(name)  # raises on any gate


# ---- positions: reach, and the joints through FK ----------------------------------------------


@FIXTURE
@given(
    name=st.sampled_from(PENDANT_SESSIONS),
    row=st.integers(0, 20),
    col=st.sampled_from(("x_mm", "y_mm", "z_mm")),
    factor=st.sampled_from((100.0, 1000.0, 10.0)),
)
def test_one_scaled_position_cell_is_refused_naming_row_and_column(
    tmp_path, name, row, col, factor
):
    lines = (lkio.DATA_DIR / f"{name}.csv").read_text().splitlines()
    header = lines[0].split(",")
    assume(row < len(lines) - 1)
    j = header.index(col)
    value = float(lines[row + 1].split(",")[j])
    assume(abs(value) >= 5.0)  # a cell near 0 mm scaled stays within the joints' tolerance

    def edit(ls):
        cells = ls[row + 1].split(",")
        cells[j] = f"{value * factor:.2f}"
        ls[row + 1] = ",".join(cells)

    path = copy_session(tmp_path / f"{name}{row}{col}{factor:g}", name, csv_edit=edit)
    with pytest.raises(lkio.RecordingError) as info:
        lkio.load_recording(path)
    assert info.value.row == row + 1
    assert info.value.column == col
    assert re.search(rf"row {row + 1} \(line {row + 2}\), column '{col}'", str(info.value))
    code, _, err = run("calibrate", lkio.load_session(name).procedure, str(path))
    assert code == 1 and f"row {row + 1}" in err


@FIXTURE
@given(
    name=st.sampled_from(PENDANT_SESSIONS),
    row=st.integers(0, 3),
    joint=st.integers(1, 6),
    delta=st.floats(3.0, 90.0) | st.floats(-90.0, -3.0),
)
def test_joints_that_do_not_give_the_pose_through_fk_are_refused(tmp_path, name, row, joint, delta):
    def edit(ls):
        header = ls[0].split(",")
        cells = ls[row + 1].split(",")
        j = header.index(f"q{joint}_deg")
        cells[j] = f"{float(cells[j]) + delta:.2f}"
        ls[row + 1] = ",".join(cells)

    path = copy_session(tmp_path / f"{name}{row}{joint}{delta:.3f}", name, csv_edit=edit)
    with pytest.raises(lkio.RecordingError, match="forward kinematics") as info:
        lkio.load_recording(path)
    assert info.value.row == row + 1


def test_a_1e300_cell_is_a_recording_error_without_numpy_warnings(tmp_path):
    def edit(ls):
        cells = ls[2].split(",")
        cells[1] = "1e300"
        ls[2] = ",".join(cells)

    path = copy_session(tmp_path, "tcp_good", csv_edit=edit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(lkio.RecordingError, match=r"row 2 \(line 3\), column 'y_mm'"):
            lkio.load_recording(path)


def test_rtde_flange_beyond_the_named_robots_reach_is_refused(tmp_path):
    # the shipped UR5e session, 0.54 m from the shoulder, is out of a UR3e's 0.55 m - margin?
    # no: use a position 1.3 m out, within any UR's 3 m but beyond the UR5e's 1.08 m + 0.05 m
    def edit(ls):
        header = ls[0].split(" ")
        for k in range(1, len(ls)):
            cells = ls[k].split(" ")
            j = header.index("actual_TCP_pose_0")
            cells[j] = f"{float(cells[j]) - 1.0:.9f}"
            ls[k] = " ".join(cells)

    path = copy_session(tmp_path, "tcp_good_rtde", csv_edit=edit)
    with pytest.raises(lkio.RecordingError, match="beyond the ur5e's reach") as info:
        lkio.load_recording(path)
    assert info.value.column == "actual_TCP_pose_0" and info.value.row == 1


# ---- sidecar numbers ---------------------------------------------------------------------------


@FIXTURE
@given(g=st.floats(0.01, 1000.0).filter(lambda g: not 9.7 <= g <= 9.9))
def test_gravity_outside_9_7_to_9_9_is_refused(tmp_path, g):
    path = copy_session(
        tmp_path / f"{g!r}", "payload_good", meta_edit=lambda m: m.update(gravity_m_s2=g)
    )
    with pytest.raises(lkio.RecordingError, match=r"key 'gravity_m_s2': expected 9\.7-9\.9"):
        lkio.load_recording(path)


@FIXTURE
@given(g=st.floats(9.7, 9.9))
def test_gravity_within_9_7_to_9_9_is_accepted(tmp_path, g):
    path = copy_session(
        tmp_path / f"{g!r}", "payload_good", meta_edit=lambda m: m.update(gravity_m_s2=g)
    )
    assert lkio.load_recording(path).gravity == g


@FIXTURE
@given(
    tcp=st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3).filter(
        lambda t: np.linalg.norm(t) >= 0.01
    )
)
def test_tcp_in_use_typed_in_mm_is_refused(tmp_path, tcp):
    mm = [v * 1000.0 for v in tcp] + [0.0, 0.0, 0.0]
    path = copy_session(
        tmp_path / f"{hash(tuple(tcp))}", "tcp_good", meta_edit=lambda m: m.update(tcp_in_use=mm)
    )
    with pytest.raises(lkio.RecordingError, match=r"key 'tcp_in_use'.*looks like mm"):
        lkio.load_recording(path)


@FIXTURE
@given(deg=st.floats(6.3, 180.0))
def test_tcp_in_use_rotation_in_degrees_is_refused(tmp_path, deg):
    path = copy_session(
        tmp_path / f"{deg!r}",
        "tcp_good",
        meta_edit=lambda m: m.update(tcp_in_use=[0, 0, 0.1, 0, deg, 0]),
    )
    with pytest.raises(lkio.RecordingError, match=r"key 'tcp_in_use'.*looks like degrees"):
        lkio.load_recording(path)


@FIXTURE
@given(
    robot=st.sampled_from(("kuka_kr6", "ur5x", "UR-6e", "", "abb")),
    name=st.sampled_from(("tcp_good", "payload_good_rtde", "accuracy_repeat")),
)
def test_an_unknown_robot_is_refused(tmp_path, robot, name):
    path = copy_session(
        tmp_path / f"{robot}{name}", name, meta_edit=lambda m: m.update(robot=robot)
    )
    with pytest.raises(lkio.RecordingError, match=r"key 'robot': unknown robot"):
        lkio.load_recording(path)


@FIXTURE
@given(
    robot=st.sampled_from(("ur3e", "ur5e", "ur10e", "ur16e", "ur20", "ur30", "ur3", "ur5")),
    factor=st.floats(3.001, 1000.0) | st.floats(-1000.0, -0.001),
)
def test_payload_in_use_outside_0_to_3_ratings_is_refused(tmp_path, robot, factor):
    from labkit.robots import get_model

    mass = factor * get_model(robot).payload_max
    path = copy_session(
        tmp_path / f"{robot}{factor!r}",
        "tcp_good",
        meta_edit=lambda m: m.update(
            robot=robot,
            payload_in_use={"mass_kg": mass, "cog_m": [0, 0, 0]},
            # a UR5e session under another name: skip the joint and reach gates by keeping
            # the sidecar the first thing that fails
        ),
    )
    with pytest.raises(lkio.RecordingError, match=r"key 'payload_in_use\.mass_kg'"):
        lkio.read_sidecar(path)


def test_units_that_contradict_the_header_are_refused(tmp_path):
    p1 = copy_session(tmp_path / "a", "tcp_good", meta_edit=lambda m: m["units"].update(x_mm="m"))
    with pytest.raises(lkio.RecordingError, match=r"key 'units\.x_mm': expected 'mm'"):
        lkio.load_recording(p1)
    p2 = copy_session(tmp_path / "b", "tcp_good", meta_edit=lambda m: m["units"].update(fx_N="N"))
    with pytest.raises(lkio.RecordingError, match=r"key 'units\.fx_N': column 'fx_N' is not in"):
        lkio.load_recording(p2)


# ---- the robot picks the rating; payload_in_use is applied -------------------------------------


def _payload_file(tmp_path, robot: str, mass: float):
    s = datasets.simulate_payload_session(mass=mass, cog=[0.0, 0.0, 0.03], rng=3)
    poses = np.array(s.tcp_poses, dtype=np.float64)
    poses[:, :3] = [0.3, 0.0, 0.3]  # within every model's reach; the fit uses orientations only
    meta = {
        "labkit_sidecar": 1,
        "procedure": "payload",
        "format": "pendant",
        "robot": robot,
        "date": "2024-05-14",
        "recorded_how": "test",
        "frames": {"wrench": "flange"},
        "units": {},
        "simulated": False,
    }
    return lkio.write_pendant_csv(
        tmp_path / f"{robot}.csv", lkio.pendant_frame(poses, wrenches=s.wrenches), meta
    )


@pytest.mark.parametrize(
    "robot, mass, warned",
    [("ur3e", 3.5, True), ("ur10e", 5.4, False), ("ur5e", 5.4, True), ("ur3e", 2.0, False)],
)
def test_the_sidecars_robot_picks_the_payload_rating(tmp_path, robot, mass, warned):
    code, out, err = run("calibrate", "payload", str(_payload_file(tmp_path, robot, mass)))
    assert code == 0
    assert ("rated payload" in err) is warned


@FIXTURE
@given(
    m0=st.floats(0.1, 5.0),
    cog=st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3),
    name=st.sampled_from(("payload_good_rtde", "payload_poor_rtde")),
)
def test_payload_in_use_is_added_back_to_rtde_forces(tmp_path, m0, cog, name):
    """actual_TCP_force has the active payload's gravity taken off; the loader adds it back."""
    ref = lkio.load_session(name)
    stream = ref.stream.copy()
    R = matrix_from_rotvec(stream[list(lkio.RTDE_POSE_COLUMNS[3:])].to_numpy())
    f0 = np.array([0.0, 0.0, -m0 * ref.gravity])
    F = stream[list(lkio.RTDE_FORCE_COLUMNS)].to_numpy().copy()
    F[:, :3] -= f0
    F[:, 3:] -= np.cross(R @ np.asarray(cog), f0)
    stream[list(lkio.RTDE_FORCE_COLUMNS)] = F
    meta = {k: v for k, v in ref.meta.items() if k != "csv_sha256"}
    meta["payload_in_use"] = {"mass_kg": m0, "cog_m": cog}
    sub = tmp_path / f"{m0!r}{hash(tuple(cog))}"
    sub.mkdir(exist_ok=True)
    path = lkio.write_rtde_csv(sub / "p.csv", stream, meta)
    rec = lkio.load_recording(path)
    np.testing.assert_allclose(rec.wrenches(), ref.wrenches(), atol=1e-5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = cal.payload(rec.flange_poses(), rec.wrenches(), wrench_frame="base")
        b = cal.payload(ref.flange_poses(), ref.wrenches(), wrench_frame="base")
    assert abs(a.mass - b.mass) < 1e-6


# ---- the CLI refuses outlying poses -------------------------------------------------------------


@FIXTURE
@given(
    k=st.integers(0, 7),
    shift=st.floats(10.0, 20.0),
    direction=st.sampled_from(([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, -1, 1])),
)
def test_a_pose_beyond_20x_the_noise_is_refused_unless_accepted(tmp_path, k, shift, direction):
    s = datasets.simulate_tcp_session(n_poses=8, rng=11)
    poses = np.array(s.tcp_poses, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    poses[k, :3] += shift * 1e-3 * d / np.linalg.norm(d)
    meta = tcp_sidecar(frames={})
    sub = tmp_path / f"{k}{shift!r}{direction}"
    sub.mkdir(exist_ok=True)
    path = lkio.write_pendant_csv(sub / "t.csv", lkio.pendant_frame(poses), meta)
    code, out, err = run("calibrate", "tcp", str(path))
    assert code == 1, out
    assert re.search(r"pose \d+ has a position residual of .* mm, more than 20 x", err)
    assert "--accept-outliers" in err and "set_tcp" not in out
    code, out, err = run("calibrate", "tcp", str(path), "--accept-outliers")
    assert code == 0 and "accepted (--accept-outliers)" in err and "set_tcp" in out


def test_shipped_sessions_have_no_outliers():
    for name in lkio.list_sessions()["name"]:
        rec = lkio.load_session(name)
        if rec.procedure in ("tcp", "plane", "payload"):
            code, _, err = run("calibrate", rec.procedure, str(rec.path))
            assert code == 0, err


# ---- the library warns on degrees; the writers refuse what the reader refuses -----------------


@FIXTURE
@given(seed=st.integers(0, 10_000), n=st.integers(4, 8))
def test_tcp_position_warns_on_rotation_vectors_in_degrees(seed, n):
    s = datasets.simulate_tcp_session(n_poses=n, tilt_deg=40.0, rng=seed)
    P = np.array(s.flange_poses, dtype=np.float64)
    P[:, 3:] = np.rad2deg(P[:, 3:])
    assume(np.linalg.norm(P[:, 3:], axis=1).max() > 2 * np.pi * 1.01)
    with pytest.warns(UserWarning, match="LOOK LIKE DEGREES"):
        try:
            cal.tcp_position(P)
        except ValueError:
            pass  # may also be refused as ill-conditioned; the warning came first


@FIXTURE
@given(
    row=st.integers(0, 4),
    col=st.sampled_from(("x_mm", "rz_rad", "q3_deg", "fy_N")),
    bad=st.sampled_from((np.nan, np.inf, -np.inf)),
)
def test_writers_refuse_non_finite_numbers(tmp_path, row, col, bad):
    s = datasets.simulate_payload_session(n_poses=5, rng=1)
    df = lkio.pendant_frame(s.tcp_poses, q=s.q, wrenches=s.wrenches)
    df.loc[row, col] = bad
    with pytest.raises(ValueError, match=rf"row {row + 1}, column '{col}': expected a finite"):
        lkio.write_pendant_csv(tmp_path / "w.csv", df, {})
    assert not (tmp_path / "w.csv").exists() and not (tmp_path / "w.json").exists()


@FIXTURE
@given(
    row=st.integers(0, 4),
    label=st.sampled_from(("extra,1", "ex\ntra", "x\r", ' "origin"', "origin ")),
)
def test_writers_refuse_labels_the_reader_would_split(tmp_path, row, label):
    rec = lkio.load_session("plane_good")
    df = lkio.pendant_frame(rec.tcp_poses(), labels=rec.labels())
    assume(row < len(df))
    df.loc[row, "point"] = label
    with pytest.raises(ValueError, match=rf"row {row + 1}, column 'point': label"):
        lkio.write_pendant_csv(tmp_path / "w.csv", df, {})
