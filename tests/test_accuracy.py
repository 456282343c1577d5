"""labkit.accuracy: registration, statistics, ISO 9283, graph sheet, entry points, comparison.

Oracles: exact synthetic transforms, hand-computed statistics on tiny inputs, the linearised
noise model checked over many seeded sessions, scipy's rotations and the 2020 code's own
construction (``Accuracy_Testing/Rot1.py``) for the entry points, forward kinematics for the
plans, and the real UR5e pendant readings for nominal vs calibrated.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from labkit import accuracy as acc
from labkit.factory_calibration import load_calibration, model_from_dh_deltas
from labkit.io import real_data_path
from labkit.kinematics import fk
from labkit.robots import UR5E
from labkit.singularity import gauges
from labkit.transforms import matrix_from_rotvec, rotvec_from_matrix, transform_from_rp

MM = 1e-3


def _rigid(rng, batch=()):
    R = matrix_from_rotvec(rng.normal(size=batch + (3,)) * 1.2)
    t = rng.uniform(-1, 1, batch + (3,))
    return R, t


def _apply(R, t, p, s=1.0):
    return s * np.einsum("...ij,...nj->...ni", R, p) + t[..., None, :]


# ------------------------------------------------------------------------------------------
# registration
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("with_scale", [False, True])
def test_registration_recovers_random_transform_exactly(rng, with_scale):
    for _ in range(20):
        R, t = _rigid(rng)
        s = rng.uniform(0.5, 2.0) if with_scale else 1.0
        p_meas = rng.uniform(-0.3, 0.3, (int(rng.integers(3, 30)), 3))
        reg = acc.register_points(p_meas, _apply(R, t, p_meas, s), with_scale=with_scale)
        np.testing.assert_allclose(reg.R, R, atol=1e-12)
        np.testing.assert_allclose(reg.t, t, atol=1e-12)
        assert reg.scale == pytest.approx(s, abs=1e-12)
        assert reg.rms < 1e-12 and reg.max < 1e-12 and reg.sigma < 1e-12
        np.testing.assert_allclose(reg.T_base_meas[:3, :3], s * R, atol=1e-12)
        np.testing.assert_allclose(reg.apply(p_meas[0]), s * R @ p_meas[0] + t, atol=1e-12)


def test_registration_of_a_planar_sheet_and_a_mirror_image(rng):
    R, t = _rigid(rng)
    sheet = acc.grid_points(np.eye(4), (4, 5), 0.02).reshape(-1, 3)  # rank 2
    reg = acc.register_points(sheet, _apply(R, t, sheet))
    np.testing.assert_allclose(reg.R, R, atol=1e-12)
    # a mirrored cloud has no rotation that fits: the result is still a proper rotation
    p = rng.uniform(-0.2, 0.2, (10, 3))
    reg = acc.register_points(p, p * [1, 1, -1])
    assert np.linalg.det(reg.R) == pytest.approx(1.0)
    assert reg.rms > 1e-3


def test_registration_batch_equals_loop(rng):
    R, t = _rigid(rng, (2, 3))
    p = rng.uniform(-0.3, 0.3, (2, 3, 8, 3))
    q = _apply(R, t, p) + rng.normal(scale=1e-4, size=p.shape)
    reg = acc.register_points(p, q)
    assert reg.R.shape == (2, 3, 3, 3) and reg.rms.shape == (2, 3)
    for i in np.ndindex(2, 3):
        one = acc.register_points(p[i], q[i])
        np.testing.assert_allclose(reg.R[i], one.R, atol=1e-13)
        np.testing.assert_allclose(reg.residuals[i], one.residuals, atol=1e-13)
        assert reg.rms[i] == pytest.approx(one.rms)
        np.testing.assert_allclose(reg.rotation_sd[i], one.rotation_sd, rtol=1e-10)


def test_registration_errors_within_predicted_noise_bounds():
    """400 seeded sessions, 12 points, 50 µm noise: normalised errors have unit variance."""
    rng = np.random.default_rng(9283)
    n_s, n, sigma = 400, 12, 50e-6
    R, t = _rigid(rng, (n_s,))
    p_meas = rng.uniform(-0.15, 0.15, (n_s, n, 3)) * [1.0, 0.6, 0.3]
    p_base = _apply(R, t, p_meas)
    noisy = p_meas + rng.normal(scale=sigma, size=p_meas.shape)
    reg = acc.register_points(noisy, p_base)
    assert np.mean(reg.sigma) == pytest.approx(sigma, rel=0.05)
    # rotation error about the principal axes of the (noisy) measured points
    dw = rotvec_from_matrix(reg.R @ np.swapaxes(R, -1, -2))
    c = noisy - noisy.mean(-2, keepdims=True)
    _, vec = np.linalg.eigh(np.swapaxes(c, -1, -2) @ c)
    axes = R @ vec[..., ::-1]  # principal axes in the base frame, largest spread first
    z_rot = np.einsum("sik,si->sk", axes, dw) / reg.rotation_sd
    # translation error at the centroid
    cen = noisy.mean(-2)
    z_tr = (reg.apply(cen) - np.einsum("sij,sj->si", R, cen) - t) / reg.translation_sd[:, None]
    for z in (z_rot, z_tr):
        assert 0.75 < np.mean(z**2) < 1.3
        assert np.abs(z).max() < 5.5


def test_registration_geometry_checks(rng):
    line = np.outer(np.linspace(0, 0.3, 6), [1.0, 2.0, 0.5])
    with pytest.raises(ValueError, match="collinear"):
        acc.register_points(line, line + 0.1)
    near = line + rng.normal(scale=1e-4, size=line.shape)
    with pytest.warns(acc.PoorGeometryWarning, match="nearly collinear"):
        acc.register_points(near, near)
    with pytest.raises(ValueError, match="at least 3 points, got 2"):
        acc.register_points(np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"p_base: expected the shape of p_meas \(4, 3\)"):
        acc.register_points(np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"p_meas: expected shape \(\.\.\., 3\)"):
        acc.register_points(np.zeros((4, 2)), np.zeros((4, 2)))


def test_registration_does_not_modify_inputs(rng):
    p = rng.uniform(size=(6, 3))
    q = p + 0.1
    pc, qc = p.copy(), q.copy()
    reg = acc.register_points(p, q)
    assert np.array_equal(p, pc) and np.array_equal(q, qc)
    assert not reg.residuals.flags.writeable


# ------------------------------------------------------------------------------------------
# statistics
# ------------------------------------------------------------------------------------------

_E_MM = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def test_error_stats_hand_computed():
    s = acc.error_stats(np.zeros((4, 3)), _E_MM * MM)
    # lengths 5, 1, 1, 0 mm
    assert s.mean == pytest.approx(1.75 * MM)
    assert s.rms == pytest.approx(np.sqrt(27 / 4) * MM)
    assert s.max == pytest.approx(5 * MM)
    assert s.p95 == pytest.approx(4.4 * MM)  # sorted 0,1,1,5: 1 + 0.85 * (5 - 1)
    np.testing.assert_allclose(s.mean_xyz, np.array([0.5, 1.0, 0.25]) * MM)
    np.testing.assert_allclose(s.rms_xyz, np.sqrt([10 / 4, 16 / 4, 1 / 4]) * MM)
    np.testing.assert_allclose(s.max_abs_xyz, np.array([3.0, 4.0, 1.0]) * MM)
    np.testing.assert_allclose(s.std_xyz[0], np.sqrt(3.0) * MM)  # (6.25+.25+2.25+.25)/3
    assert s.tol == pytest.approx(0.5 * MM)
    assert s.within.tolist() == [False, False, False, True]
    assert s.passed is False
    assert acc.error_stats(np.zeros((4, 3)), _E_MM * MM, tol_mm=5.0).passed is True
    tab = s.table()
    assert tab.loc[0, "p95_mm"] == pytest.approx(4.4)
    assert tab.loc[0, "n_outside"] == 3 and not tab.loc[0, "passed"]


def test_error_stats_batch_equals_loop(rng):
    a = rng.normal(size=(2, 5, 7, 3)) * MM
    b = a + rng.normal(size=a.shape) * 0.3 * MM
    s = acc.error_stats(a, b)
    assert s.mean.shape == (2, 5) and s.mean_xyz.shape == (2, 5, 3)
    for i in np.ndindex(2, 5):
        one = acc.error_stats(a[i], b[i])
        for key in ("mean", "rms", "max", "p95"):
            assert getattr(s, key)[i] == pytest.approx(getattr(one, key))
        assert s.passed[i] == one.passed
    assert len(s.table()) == 10


def test_error_stats_validation():
    with pytest.raises(ValueError, match=r"p_meas: expected the shape of p_cmd"):
        acc.error_stats(np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="tol_mm: expected a finite value > 0"):
        acc.error_stats(np.zeros((3, 3)), np.zeros((3, 3)), tol_mm=0)


def test_iso9283_hand_computed():
    visits = (np.array([[1, 0, 0], [-1, 0, 0], [0, 2, 0], [0, -2, 0]]) + [0.5, 0, 0]) * MM
    r = acc.pose_accuracy([0.0, 0.0, 0.0], visits)
    assert r.ap == pytest.approx(0.5 * MM)
    np.testing.assert_allclose(r.ap_xyz, [0.5 * MM, 0, 0], atol=1e-12 * MM)
    np.testing.assert_allclose(r.distances, np.array([1, 1, 2, 2]) * MM)
    assert r.l_mean == pytest.approx(1.5 * MM)
    assert r.s_l == pytest.approx(np.sqrt(1 / 3) * MM)
    assert r.rp == pytest.approx((1.5 + 3 * np.sqrt(1 / 3)) * MM)
    assert r.table().loc[0, "RP_mm"] == pytest.approx(1.5 + 3 * np.sqrt(1 / 3))


def test_iso9283_batch_and_validation(rng):
    cmd = rng.uniform(size=(5, 3))
    visits = cmd[:, None, :] + rng.normal(scale=1e-4, size=(5, 30, 3))
    r = acc.pose_accuracy(cmd, visits)
    assert r.ap.shape == (5,) and r.n_cycles == 30
    for i in range(5):
        one = acc.pose_accuracy(cmd[i], visits[i])
        assert r.ap[i] == pytest.approx(one.ap) and r.rp[i] == pytest.approx(one.rp)
    with pytest.raises(ValueError, match="at least 2 visits"):
        acc.pose_accuracy(cmd, visits[:, :1])
    with pytest.raises(ValueError, match=r"p_meas: expected shape \(5, 'n', 3\)"):
        acc.pose_accuracy(cmd, visits[:4])


# ------------------------------------------------------------------------------------------
# graph sheet
# ------------------------------------------------------------------------------------------


def test_grid_points_hand_values():
    T = transform_from_rp(Rotation.from_euler("z", 90, degrees=True).as_matrix(), [0.1, 0, 0])
    p = acc.grid_points(T, (3, 2), (0.01, 0.02))
    assert p.shape == (3, 2, 3)
    # column step 0.01 along sheet x = base y; row step 0.02 along sheet y = base -x
    np.testing.assert_allclose(p[0, 1], [0.1, 0.01, 0.0], atol=1e-12)
    np.testing.assert_allclose(p[2, 0], [0.1 - 0.04, 0.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"shape: expected at least \(2, 2\)"):
        acc.grid_points(np.eye(4), (1, 4), 0.01)


def test_graph_sheet_recovers_known_error_field(rng):
    R = Rotation.from_euler("xyz", [20, -35, 70], degrees=True).as_matrix()
    T = transform_from_rp(R, [-0.5, -0.1, 0.05])
    p = acc.grid_points(T, (4, 6), 0.025)
    i, j = np.meshgrid(np.arange(4), np.arange(6), indexing="ij")
    e_sheet = np.stack([0.1 * j, -0.05 * i, 0.02 * (i + j)], -1) * MM  # in the sheet frame
    g = acc.graph_sheet(p, p + e_sheet @ R.T, tol_mm=0.5)
    # differences of coordinates 0.5 m from the base: round-off is about 1e-16 m per step, and the
    # BLAS kernel decides the last bits; 1e-12 m is round-off level and far below the errors (µm)
    np.testing.assert_allclose(g.errors_sheet, e_sheet, atol=1e-12)
    np.testing.assert_allclose(g.heat, np.linalg.norm(e_sheet, axis=-1), atol=1e-12)
    np.testing.assert_allclose(g.T_base_sheet, T, atol=1e-12)
    np.testing.assert_allclose(g.uv, np.stack([0.025 * j, 0.025 * i], -1), atol=1e-14)
    assert g.flatness < 1e-14
    worst = np.linalg.norm([0.5, -0.15, 0.16]) * MM  # point (3, 5)
    assert g.stats.max == pytest.approx(worst)
    assert g.stats.passed is False and worst > 0.5 * MM
    tab = g.table()
    assert len(tab) == 24
    row = tab[(tab.row == 3) & (tab.col == 5)].iloc[0]
    assert row.err_mm == pytest.approx(worst / MM)
    assert row.eu_mm == pytest.approx(0.5) and row.u_mm == pytest.approx(125.0)
    hf = g.heat_frame()
    assert hf.shape == (4, 6) and hf.iloc[3, 5] == pytest.approx(worst / MM)


def test_graph_sheet_validation():
    p = acc.grid_points(np.eye(4), (3, 3), 0.01)
    with pytest.raises(ValueError, match=r"p_cmd: expected a grid of shape \(R, C, 3\)"):
        acc.graph_sheet(p.reshape(-1, 3), p.reshape(-1, 3))
    with pytest.raises(ValueError, match="p_meas: expected the shape of p_cmd"):
        acc.graph_sheet(p, p[:2])
    flat = np.zeros((3, 3, 3))
    with pytest.raises(ValueError, match="distinct grid points"):
        acc.graph_sheet(flat, flat)


# ------------------------------------------------------------------------------------------
# entry points
# ------------------------------------------------------------------------------------------

ORIG_TARGET_MM = np.array([-611.32716628, -139.97226391, -204.29798313])


def test_entry_points_match_scipy_construction(rng):
    tilts, azs = [10.0, 30.0, 45.0, 65.0], [0.0, 60.0, 135.0, 360.0]
    target = rng.uniform(-0.5, 0.5, 3)
    e = acc.entry_points(target, distance=0.02, tilt_deg=tilts, azimuth_deg=azs)
    assert e.shape == (4, 4, 3)
    for a, t in enumerate(tilts):
        for b, z in enumerate(azs):
            v = Rotation.from_euler("ZX", [z, t], degrees=True).apply([0.0, 0.0, 1.0])
            # two trigonometric constructions of points 0.5 m from the base: round-off level
            np.testing.assert_allclose(e[a, b], target + 0.02 * v, atol=1e-12)


def test_entry_points_reproduce_the_original_set():
    """Rot1.py built v = Rz(z) X(x) e_z with X = [[1,0,0],[0,c,s],[0,-s,c]] (a rotation by -x):
    the same 18 points as the intended construction, each at azimuth + 180°."""
    ours = acc.entry_points(ORIG_TARGET_MM * MM) / MM  # defaults: 30/45/65°, 60..360°, 10 mm
    orig = np.empty_like(ours)
    for a, x in enumerate(np.deg2rad(acc.ORIGINAL_TILTS_DEG)):
        X = np.array([[1, 0, 0], [0, np.cos(x), np.sin(x)], [0, -np.sin(x), np.cos(x)]])
        for b, z in enumerate(np.deg2rad(acc.ORIGINAL_AZIMUTHS_DEG)):
            Z = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
            orig[a, b] = ORIG_TARGET_MM + 10.0 * Z @ X @ [0, 0, 1]
    # same set, shifted by three azimuth steps (180°)
    np.testing.assert_allclose(ours, np.roll(orig, 3, axis=1), atol=1e-9)
    # the 2020 code's item (30°, 60°), checked by hand, = our (30°, 240°)
    np.testing.assert_allclose(ours[0, 3], [-615.6572933, -137.47226391, -195.63772909], atol=1e-6)


def test_entry_points_properties_with_general_axis(rng):
    axis = rng.normal(size=(5, 3))
    target = rng.uniform(-0.5, 0.5, (5, 3))
    tilts, azs = [5.0, 30.0, 80.0, 120.0], [20.0, 90.0, 200.0, 330.0]
    e = acc.entry_points(target, axis, 0.03, tilts, azs)
    assert e.shape == (5, 4, 4, 3)
    v = e - target[:, None, None, :]
    np.testing.assert_allclose(np.linalg.norm(v, axis=-1), 0.03, rtol=1e-12)
    u = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    cos = np.einsum("ktai,ki->kta", v, u) / 0.03
    np.testing.assert_allclose(
        np.degrees(np.arccos(cos)), np.broadcast_to(np.array(tilts)[:, None], (5, 4, 4)), atol=1e-9
    )
    # azimuth steps turn the entry about the axis by the same angle
    t, a = acc.entry_angles(e, target[:, None, None, :], axis[:, None, None, :])
    np.testing.assert_allclose(t, np.broadcast_to(np.array(tilts)[:, None], t.shape), atol=1e-9)
    np.testing.assert_allclose(a, np.broadcast_to(np.array(azs), a.shape), atol=1e-9)
    # batch == loop, and the opposite axis (shortest-arc frame is a half turn about x)
    for k in range(5):
        np.testing.assert_allclose(acc.entry_points(target[k], axis[k], 0.03, tilts, azs), e[k])
    down = acc.entry_points([0, 0, 0], [0, 0, -1], 1.0, [30.0], [90.0])[0, 0]
    np.testing.assert_allclose(down, [0.5, 0.0, -np.cos(np.pi / 6)], atol=1e-12)


def test_entry_points_validation():
    with pytest.raises(ValueError, match="axis: expected non-zero vectors"):
        acc.entry_points([0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="distance: expected finite values > 0"):
        acc.entry_points([0, 0, 0], distance=-0.01)
    with pytest.raises(ValueError, match="tilt_deg: expected a finite 1-D list"):
        acc.entry_points([0, 0, 0], tilt_deg=[[30.0]])
    with pytest.raises(ValueError, match=r"target: expected shape \(\.\.\., 3\)"):
        acc.entry_points([0, 0])


# ------------------------------------------------------------------------------------------
# needle poses and entry plans
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "direction", [[0, 0, -1], [0, 0, 1], [1, 0, 0], [0, 1, 0], [1, 1, 1], [-0.3, 0.2, -0.9]]
)
def test_needle_pose_is_a_frame_along_the_needle(direction):
    """Vertical, horizontal and (1,1,1) needles: the 2020 code broke on each."""
    entry = np.array([-0.4, 0.1, 0.3])
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    target = entry + 0.05 * d
    T = acc.needle_pose(entry, target, [0.0, 0.5, 1.0], roll=0.3)
    assert T.shape == (3, 4, 4) and np.isfinite(T).all()
    R = T[:, :3, :3]
    np.testing.assert_allclose(
        R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-14
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0)
    np.testing.assert_allclose(R[:, :, 2], np.broadcast_to(d, (3, 3)), atol=1e-14)
    np.testing.assert_allclose(
        T[:, :3, 3], entry + np.array([0.0, 0.5, 1.0])[:, None] * 0.05 * d, atol=1e-12
    )
    # roll turns the frame about the needle
    T0 = acc.needle_pose(entry, target)
    np.testing.assert_allclose(T[2, :3, 0], T0[:3, :3] @ [np.cos(0.3), np.sin(0.3), 0], atol=1e-14)


TCP = [0.0, 0.0, 0.12, 0.0, 0.0, 0.0]  # a 12 cm straight needle holder


def test_plan_entries_consistent_with_kinematics():
    target = np.array([-0.55, -0.12, 0.15])
    entries = acc.entry_points(
        target, distance=0.08, tilt_deg=[0.0, 30.0, 45.0], azimuth_deg=[90.0, 180.0, 270.0, 360.0]
    )
    plan = acc.plan_entries(entries, target, UR5E, tcp=TCP, n_line=4)
    assert plan.reachable.shape == (3, 4) and plan.reachable.all()
    # every joint sample puts the needle tip on the line with z along the needle
    s = np.linspace(0, 1, 4)
    T_line = acc.needle_pose(entries[..., None, :], target, s)
    np.testing.assert_allclose(fk(plan.q, UR5E, tcp=TCP), T_line, atol=1e-9)
    np.testing.assert_allclose(
        plan.T_target[..., :3, 3], np.broadcast_to(target, (3, 4, 3)), atol=1e-12
    )
    # margins are the gauges' minima along the insertion
    g = gauges(plan.q, UR5E)
    np.testing.assert_allclose(plan.elbow, np.abs(g.elbow).min(-1))
    np.testing.assert_allclose(plan.shoulder, np.abs(g.shoulder).min(-1))
    assert (plan.max_joint_step < 0.5).all() and plan.ok.all()
    assert np.isnan(plan.clearance).all()
    tab = plan.table()
    assert len(tab) == 12
    np.testing.assert_allclose(tab.tilt_deg.to_numpy()[4:], np.repeat([30.0, 45.0], 4), atol=1e-9)
    np.testing.assert_allclose(tab.azimuth_deg.to_numpy()[4:8], [90, 180, 270, 360], atol=1e-9)
    assert tab.loc[5, "q1_deg"] == pytest.approx(np.degrees(plan.q[1, 1, -1, 0]))


def test_plan_entries_unreachable_clearance_and_thresholds():
    target = np.array([[-0.55, -0.12, 0.15], [-2.0, 0.0, 0.2]])  # the second is out of reach
    entries = target + [0.0, 0.0, 0.08]

    def height_above_table(q):  # clearance of the flange to the plane z = 0
        return fk(q, UR5E)[..., 2, 3]

    plan = acc.plan_entries(entries, target, tcp=TCP, clearance=height_above_table, n_line=3)
    assert plan.reachable.tolist() == [True, False]
    assert plan.ok.tolist() == [True, False]
    assert np.isnan(plan.elbow[1]) and np.isnan(plan.clearance[1])
    assert plan.clearance[0] == pytest.approx(fk(plan.q[0], UR5E)[:, 2, 3].min())
    assert plan.clearance[0] == pytest.approx(0.15 + 0.12, abs=1e-9)  # flange above the target
    strict = acc.plan_entries(
        entries[0], target[0], tcp=TCP, clearance=height_above_table, min_clearance=0.5
    )
    assert not strict.ok
    with pytest.raises(ValueError, match=r"clearance: expected the callable to return shape"):
        acc.plan_entries(entries, target, tcp=TCP, clearance=lambda q: np.zeros(2))
    with pytest.raises(ValueError, match="n_line: expected an integer >= 2"):
        acc.plan_entries(entries, target, n_line=1)


def test_plan_entries_with_collision_obstacles():
    from labkit import collision

    target = np.array([-0.55, -0.12, 0.15])
    entries = acc.entry_points(target, distance=0.08, tilt_deg=[30.0], azimuth_deg=[90.0, 270.0])
    table = collision.Plane([0, 0, 0], [0, 0, 1])  # the robot stands on it
    body = collision.Box([-0.55, -0.12, 0.1], [0.1, 0.1, 0.05])  # the needle is meant to enter it
    obstacles, allow = [table, body], [("base", 0), ("tool", 1)]
    plan = acc.plan_entries(
        entries, target, tcp=TCP, n_line=3, obstacles=obstacles, allow=allow, tool_radius=0.002
    )
    ref = collision.clearance(plan.q, obstacles, UR5E, tcp=TCP, tool_radius=0.002, allow=allow)
    np.testing.assert_allclose(plan.clearance, ref.min_clearance.min(-1))
    assert np.isfinite(plan.clearance).all()
    # without the allowance the needle inside the body is a collision
    inside = acc.plan_entries(
        entries,
        target,
        tcp=TCP,
        n_line=3,
        obstacles=obstacles,
        allow=[("base", 0)],
        tool_radius=0.002,
    )
    assert (inside.clearance < 0).all() and not inside.ok.any()
    with pytest.raises(ValueError, match="either obstacles or a clearance callable"):
        acc.plan_entries(entries, target, obstacles=obstacles, clearance=lambda q: q[..., 0])


# ------------------------------------------------------------------------------------------
# nominal vs calibrated
# ------------------------------------------------------------------------------------------


def test_compare_kinematics_synthetic(rng):
    cal = model_from_dh_deltas(
        [0, 1e-3, -2e-3, 1e-3, 0, 0],
        [0, 5e-4, -3e-4, 0, 0, 0],
        [2e-4, 0, 0, -3e-4, 1e-4, 0],
        [1e-3, 0, 2e-3, 0, -1e-3, 0],
    )
    q = rng.uniform(-np.pi, np.pi, (40, 6))
    T = fk(q, cal)
    c = acc.compare_kinematics(q, T[:, :3, 3], cal, R_meas=T[:, :3, :3])
    assert c.stats_calibrated.max < 1e-12 and c.explained == pytest.approx(1.0)
    np.testing.assert_allclose(
        c.distance_nominal, np.linalg.norm(fk(q)[:, :3, 3] - T[:, :3, 3], axis=-1), atol=1e-12
    )
    assert c.angle_calibrated.max() < 1e-12 and c.angle_nominal.min() > 0
    # a device frame: registration absorbs the unknown base pose
    R, t = _rigid(rng)
    p_dev = T[:, :3, 3] @ R.T + t
    cr = acc.compare_kinematics(q, p_dev, cal, register=True)
    assert cr.registered and cr.stats_calibrated.max < 1e-9
    assert 0 < cr.stats_nominal.rms <= c.stats_nominal.rms + 1e-12
    assert np.isnan(cr.angle_nominal).all()
    assert len(c.table()) == 40


def test_compare_kinematics_on_the_real_ur5e():
    import pandas as pd

    base = real_data_path("ur5e_weijieyong")  # shipped in data/real/
    df = pd.read_csv(base / "joint-eef-data.csv")
    q = np.deg2rad(df.iloc[:, :6].to_numpy(float))
    p = df.iloc[:, 6:9].to_numpy(float) * MM
    R = matrix_from_rotvec(df.iloc[:, 9:12].to_numpy(float))
    c = acc.compare_kinematics(q, p, load_calibration(base / "calibration.conf"), R_meas=R)
    assert c.stats_nominal.max > 1.0 * MM and not c.stats_nominal.passed
    assert c.stats_calibrated.max < 0.1 * MM and c.stats_calibrated.passed
    assert np.degrees(c.angle_calibrated).max() < 0.05
    assert c.explained > 0.99


def test_compare_kinematics_validation():
    cal = model_from_dh_deltas(np.zeros(6), [0, 1e-3, 0, 0, 0, 0], np.zeros(6), np.zeros(6))
    with pytest.raises(ValueError, match=r"p_meas: expected shape \(3, 3\)"):
        acc.compare_kinematics(np.zeros((3, 6)), np.zeros((4, 3)), cal)
    with pytest.raises(ValueError, match="nominal: expected a model"):
        acc.compare_kinematics(np.zeros((3, 6)), np.zeros((3, 3)), UR5E)


def _sequential_plan_q(entries, target, model, tcp, n_line, q_ref=acc.HOME_Q):
    """Oracle: the plain per-entry, per-sample loop of ik_nearest, each nearest the previous."""
    from labkit.kinematics import ik_nearest

    e = np.asarray(entries).reshape(-1, 3)
    s = np.linspace(0.0, 1.0, n_line)
    out = np.full((len(e), n_line, 6), np.nan)
    for i in range(len(e)):
        prev = np.asarray(q_ref, float)
        T = acc.needle_pose(e[i], target, s)
        for k in range(n_line):
            qk = ik_nearest(T[k], prev, model, tcp=tcp, on_fail="nan")
            out[i, k] = qk
            prev = np.where(np.isnan(qk), prev, qk)
    return out.reshape(np.shape(entries)[:-1] + (n_line, 6))


NEEDLE_2020 = [-0.00152, 0.14978, 0.11279, 0.0, 0.0, np.pi]  # the 2020 needle holder TCP


@pytest.mark.parametrize("tcp", [TCP, NEEDLE_2020], ids=["straight", "needle-2020"])
def test_plan_entries_picks_what_a_loop_of_ik_nearest_picks(tcp):
    """The batched IK (one call for every sample) keeps the sequential nearest-solution choice."""
    target = np.array([-0.611327, -0.139972, -0.204298])  # the 2020 target
    entries = acc.entry_points(target)
    plan = acc.plan_entries(entries, target, tcp=tcp, n_line=5)
    ref = _sequential_plan_q(entries, target, UR5E, tcp, 5)
    np.testing.assert_array_equal(np.isnan(plan.q), np.isnan(ref))
    np.testing.assert_allclose(plan.q, ref, atol=1e-12)
    from labkit.kinematics import ik

    np.testing.assert_array_equal(plan.n_solutions, ik(plan.T_target, tcp=tcp).n_solutions)
    if tcp is NEEDLE_2020:  # 65° tilt at 300° azimuth cannot follow the line
        assert (~plan.reachable).sum() == 1 and not plan.reachable[2, 4]


def test_plan_entries_on_a_calibrated_model_matches_the_loop():
    cal = model_from_dh_deltas(
        [0, 4e-4, -6e-4, 5e-4, 2e-4, 0],
        [1e-4, 2e-4, -2e-4, 1e-4, 0, 0],
        [2e-4, 0, 0, -1e-4, -1e-4, 0],
        [2e-4, 3e-4, -1e-3, 2e-4, 1e-3, 0],
    )
    target = np.array([-0.5, -0.15, 0.1])
    entries = acc.entry_points(target, distance=0.05, tilt_deg=[30.0, 60.0], azimuth_deg=[90.0])
    plan = acc.plan_entries(entries, target, cal, tcp=TCP, n_line=4)
    np.testing.assert_allclose(plan.q, _sequential_plan_q(entries, target, cal, TCP, 4), atol=1e-10)
    np.testing.assert_allclose(
        fk(plan.q, cal, tcp=TCP),
        acc.needle_pose(entries[..., None, :], target, np.linspace(0, 1, 4)),
        atol=1e-9,
    )
