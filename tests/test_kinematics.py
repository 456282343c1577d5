"""labkit.kinematics against independent oracles.

Oracles: UR's published zero-pose geometry, a plain per-joint DH product written here, FK∘IK round
trips over random and grid configurations, central finite differences, and the closed-form
determinant of the UR Jacobian.
"""

import dataclasses

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import labkit as lk
from labkit.kinematics import SLOT_LABELS
from labkit.robots import MODEL_NAMES, UR5E, get_model
from labkit.scenarios import Q_HOME_2020
from labkit.transforms import rotvec_from_matrix, transform_from_pose6

HOME = Q_HOME_2020


def dh_reference(q, m):
    """Textbook standard-DH product, one joint at a time, one configuration at a time."""
    T = np.eye(4)
    frames = [T]
    for i in range(6):
        th = q[i] + m.theta_offset[i]
        ct, st_, ca, sa = np.cos(th), np.sin(th), np.cos(m.alpha[i]), np.sin(m.alpha[i])
        A = np.array(
            [
                [ct, -st_ * ca, st_ * sa, m.a[i] * ct],
                [st_, ct * ca, -ct * sa, m.a[i] * st_],
                [0, sa, ca, m.d[i]],
                [0, 0, 0, 1],
            ]
        )
        T = T @ A
        frames.append(T)
    return np.array(frames)


def pose_error(T_a, T_b):
    """Position error [m] and rotation error [rad] between transforms."""
    dp = np.linalg.norm(T_a[..., :3, 3] - T_b[..., :3, 3], axis=-1)
    # ||Ra - Rb||_F = 2 sqrt(2) sin(θ/2): accurate for small θ (arccos of the trace is not)
    chord = np.linalg.norm(T_a[..., :3, :3] - T_b[..., :3, :3], axis=(-2, -1))
    dw = 2 * np.arcsin(np.minimum(chord / (2 * np.sqrt(2)), 1.0))
    return dp, dw


# ---------------------------------------------------------------- published geometry


def test_ur5e_zero_pose_matches_published_geometry():
    T = lk.fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [-0.8172, -0.2329, 0.0628], atol=1e-12)
    np.testing.assert_allclose(rotvec_from_matrix(T[:3, :3]), [np.pi / 2, 0, 0], atol=1e-12)


def test_ur5e_upright_pose():
    T = lk.fk([0, -np.pi / 2, 0, -np.pi / 2, 0, 0])
    np.testing.assert_allclose(T[:3, 3], [0, -0.2329, 1.0794], atol=1e-12)


def test_report_home_pose_and_joint_origins():
    # the home flange and the six DH origins as the 2020 code computed them
    T = lk.fk(HOME)
    np.testing.assert_allclose(T[:3, 3], [-0.4918, -0.1333, 0.4878], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], [[0, 0, -1], [1, 0, 0], [0, -1, 0]], atol=1e-12)
    origins = lk.joint_frames(HOME)[1:, :3, 3]
    np.testing.assert_allclose(
        origins,
        [
            [0, 0, 0.1625],
            [0, 0, 0.5875],
            [-0.3922, 0, 0.5875],
            [-0.3922, -0.1333, 0.5875],
            [-0.3922, -0.1333, 0.4878],
            [-0.4918, -0.1333, 0.4878],
        ],
        atol=1e-12,
    )


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_zero_pose_closed_form_every_model(name):
    m = get_model(name)
    d1, a2, a3, d4, d5, d6 = m.d[0], m.a[1], m.a[2], m.d[3], m.d[4], m.d[5]
    np.testing.assert_allclose(
        lk.fk(np.zeros(6), m)[:3, 3], [a2 + a3, -(d4 + d6), d1 - d5], atol=1e-14
    )


# ---------------------------------------------------------------- FK vs DH product


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_fk_and_frames_equal_dh_product(name):
    m = get_model(name)
    q = np.random.default_rng(1).uniform(-2 * np.pi, 2 * np.pi, (64, 6))
    ref = np.array([dh_reference(qi, m) for qi in q])
    np.testing.assert_allclose(lk.joint_frames(q, m), ref, atol=1e-14)
    np.testing.assert_allclose(lk.fk(q, m), ref[:, 6], atol=1e-14)
    for qi, r in zip(q[:8], ref[:8], strict=True):  # the scalar single-pose path
        np.testing.assert_allclose(lk.fk(qi, m), r[6], atol=1e-14)


def test_fk_general_dh_path_for_non_ur_tables():
    cal = dataclasses.replace(
        UR5E,
        a=UR5E.a + 1e-4,
        alpha=UR5E.alpha + 1e-4,
        theta_offset=np.full(6, 2e-4),
        kind="calibrated",
    )
    assert not cal.ur_structure
    q = np.random.default_rng(2).uniform(-np.pi, np.pi, (20, 6))
    ref = np.array([dh_reference(qi, cal) for qi in q])
    np.testing.assert_allclose(lk.fk(q, cal), ref[:, 6], atol=1e-14)
    np.testing.assert_allclose(lk.joint_frames(q, cal), ref, atol=1e-14)


def test_large_batch_threads_agree_with_reference():
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, (100_000, 6))
    T = lk.fk(q)
    idx = np.random.default_rng(4).choice(len(q), 50, replace=False)
    ref = np.array([dh_reference(q[i], UR5E)[6] for i in idx])
    np.testing.assert_allclose(T[idx], ref, atol=1e-14)


def test_tcp_offset():
    tcp = [0.01, -0.02, 0.15, 0.1, 0.2, -0.3]
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, (10, 6))
    np.testing.assert_allclose(lk.fk(q, tcp=tcp), lk.fk(q) @ transform_from_pose6(tcp), atol=1e-12)
    np.testing.assert_allclose(lk.fk(q, tcp=transform_from_pose6(tcp)), lk.fk(q, tcp=tcp))


# ---------------------------------------------------------------- IK


def _check_all_slots(q, res, T, *, atol=1e-9):
    valid = res.valid
    Tr = lk.fk(np.where(valid[..., None], res.q, 0.0))
    dp, dw = pose_error(Tr, np.broadcast_to(T[:, None], Tr.shape))
    assert np.all(dp[valid] < atol), dp[valid].max()
    assert np.all(dw[valid] < atol), dw[valid].max()
    assert np.all(np.isnan(res.q[~valid]))
    qv = res.q[valid]
    assert np.all((qv > -np.pi) & (qv <= np.pi))
    diff = np.abs(lk.wrap_angle(res.q - q[:, None, :])).max(-1)
    return np.nanmin(np.where(valid, diff, np.inf), axis=1)


def test_ik_random_configurations_complete_and_exact():
    q = np.random.default_rng(6).uniform(-np.pi, np.pi, (10_000, 6))
    T = lk.fk(q)
    res = lk.ik(T)
    best = _check_all_slots(q, res, T)
    assert np.all(best < 1e-9), best.max()
    # the input's own slot is the one its branch labels name
    slot = lk.branch(q)
    diff = np.abs(lk.wrap_angle(res.q[np.arange(len(q)), slot] - q)).max(-1)
    assert np.all(diff < 1e-9)
    # generic poses have 8 solutions often; every count is even (branches come in pairs)
    assert np.all(res.n_solutions % 2 == 0) and (res.n_solutions == 8).mean() > 0.5


def test_ik_on_the_multiples_of_half_pi_grid():
    g = np.array(np.meshgrid(*[np.arange(-2, 3) * np.pi / 2] * 6, indexing="ij")).reshape(6, -1).T
    T = lk.fk(g)
    res = lk.ik(T, q6_ref=g[:, 5])  # wrist-singular poses: q6 taken from the reference
    best = _check_all_slots(g, res, T)
    elbow_stretched = np.abs(np.sin(g[:, 2])) < 1e-12
    # documented exception: at the elbow singularity q3 = acos(c3) keeps only half the digits
    assert np.all(best[~elbow_stretched] < 1e-9)
    assert np.all(best[elbow_stretched] < 1e-7)
    assert np.all(res.n_solutions >= 1)


def test_named_regression_all_eight_solutions():
    # another published UR IK package returns only 4 solutions here
    q = np.deg2rad([0, -90, -90, -90, 90, 0])
    res = lk.ik(lk.fk(q))
    assert res.n_solutions == 8
    assert len({tuple(np.round(r, 9)) for r in res.q}) == 8


def test_slot_labels_and_order():
    assert SLOT_LABELS[0] == ("left", "up", "up") and SLOT_LABELS[7] == ("right", "down", "down")
    assert len(set(SLOT_LABELS)) == 8
    # the 2020 home pose and UR's zero pose are left-shoulder poses
    assert SLOT_LABELS[int(lk.branch(HOME))][0] == "left"
    q = np.array([0.2, -1.3, 1.2, -1.4, 1.3, 0.1])  # a working pose, elbow up, wrist "up"
    assert SLOT_LABELS[int(lk.branch(q))] == ("left", "up", "up")
    # elbow "up" means the elbow is higher than the shoulder-wrist line
    F = lk.joint_frames(q)
    sh, el, wr = F[1, :3, 3], F[2, :3, 3], F[3, :3, 3]
    s = (el - sh) @ (wr - sh) / np.sum((wr - sh) ** 2)
    assert el[2] > (sh + s * (wr - sh))[2]


def test_wrist_singularity_uses_q6_ref():
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.0, 0.0])
    res = lk.ik(lk.fk(q), q6_ref=0.7)
    v = res.q[res.valid]
    assert np.all(np.abs(v[np.abs(np.sin(v[:, 4])) < 1e-9, 5] - 0.7) < 1e-12)


def test_unreachable_pose_has_no_solution():
    T = transform_from_pose6([2.0, 0, 0.3, 0, np.pi, 0])  # 2 m away: beyond reach
    res = lk.ik(T)
    assert res.n_solutions == 0 and np.all(np.isnan(res.q))
    with pytest.raises(ValueError, match="no IK solution"):
        lk.ik_nearest(T, np.zeros(6))
    assert np.all(np.isnan(lk.ik_nearest(T, np.zeros(6), on_fail="nan")))


def test_ik_with_tcp_round_trip():
    tcp = [0.0, 0.05, 0.12, 0, 0, np.pi]
    q = np.random.default_rng(7).uniform(-np.pi, np.pi, (500, 6))
    T = lk.fk(q, tcp=tcp)
    res = lk.ik(T, tcp=tcp)
    Tr = lk.fk(np.where(res.valid[..., None], res.q, 0.0), tcp=tcp)
    dp, dw = pose_error(Tr, np.broadcast_to(T[:, None], Tr.shape))
    assert dp[res.valid].max() < 1e-9 and dw[res.valid].max() < 1e-9


def test_ik_nearest_takes_2pi_shifts_into_account():
    q = np.array([0.1, -1.2, 1.1, -0.9, 1.4, 6.0])  # q6 beyond π: a ±2π representative
    np.testing.assert_allclose(lk.ik_nearest(lk.fk(q), q), q, atol=1e-9)
    q_ref = q + np.array([0.05, -0.05, 0.02, 0.0, 0.03, -0.04])
    np.testing.assert_allclose(lk.ik_nearest(lk.fk(q), q_ref), q, atol=1e-9)


def test_ik_nearest_is_the_brute_force_nearest():
    rng = np.random.default_rng(8)
    q = rng.uniform(-np.pi, np.pi, (300, 6))
    q_ref = rng.uniform(-2 * np.pi, 2 * np.pi, (300, 6))
    got = lk.ik_nearest(lk.fk(q), q_ref)
    res = lk.ik(lk.fk(q))
    for i in range(300):
        best = np.inf
        for sol in res.q[i][res.valid[i]]:
            # every representative of every joint within ±2π, searched exhaustively
            reps = [
                [
                    v + 2 * np.pi * k
                    for k in (-2, -1, 0, 1, 2)
                    if abs(v + 2 * np.pi * k) <= 2 * np.pi
                ]
                for v in sol
            ]
            cand = np.array(
                [min(r, key=lambda x, j=j: abs(x - q_ref[i, j])) for j, r in enumerate(reps)]
            )
            best = min(best, np.linalg.norm(cand - q_ref[i]))
        assert abs(np.linalg.norm(got[i] - q_ref[i]) - best) < 1e-9
        assert np.all(np.abs(got[i]) <= 2 * np.pi + 1e-12)


def test_ik_calibrated_model_refines_to_1e_10():
    m = UR5E
    cal = dataclasses.replace(
        m,
        a=m.a + [1e-4, -2e-4, 3e-4, 1e-5, -2e-5, 0],
        d=m.d + [1e-4, 2e-5, -3e-5, 1e-4, 0, 1e-5],
        alpha=m.alpha + [1e-4, -1e-4, 2e-4, 0, 1e-4, 0],
        theta_offset=np.array([1e-4, 2e-4, -1e-4, 0, 3e-4, -2e-4]),
        kind="calibrated",
    )
    q = np.random.default_rng(9).uniform(-np.pi, np.pi, (300, 6))
    T = lk.fk(q, cal)
    res = lk.ik(T, cal)
    Tr = lk.fk(np.where(res.valid[..., None], res.q, 0.0), cal)
    dp, dw = pose_error(Tr, np.broadcast_to(T[:, None], Tr.shape))
    assert dp[res.valid].max() < 1e-10 and dw[res.valid].max() < 1e-10
    diff = np.abs(lk.wrap_angle(res.q - q[:, None])).max(-1)
    found = np.nanmin(np.where(res.valid, diff, np.inf), axis=1) < 1e-8
    assert found.mean() > 0.98  # misses only right next to a singularity, where branches merge


# ---------------------------------------------------------------- Jacobian


def test_jacobian_matches_central_differences():
    rng = np.random.default_rng(10)
    tcp = [0.01, 0.02, 0.1, 0, 0, 0]
    for q in rng.uniform(-np.pi, np.pi, (20, 6)):
        J = lk.jacobian(q, tcp=tcp)
        h = 1e-6
        Jn = np.empty((6, 6))
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            Tp, Tm = lk.fk(q + dq, tcp=tcp), lk.fk(q - dq, tcp=tcp)
            Jn[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ lk.fk(q, tcp=tcp)[:3, :3].T
            Jn[3:, i] = [dR[2, 1], dR[0, 2], dR[1, 0]]
        np.testing.assert_allclose(J, Jn, atol=1e-8)


def test_jacobian_determinant_closed_form():
    m = UR5E
    a2, a3, d5 = m.a[1], m.a[2], m.d[4]
    q = np.random.default_rng(11).uniform(-np.pi, np.pi, (1000, 6))
    c2, c23, s234 = np.cos(q[:, 1]), np.cos(q[:, 1] + q[:, 2]), np.sin(q[:, 1:4].sum(1))
    det = a2 * a3 * np.sin(q[:, 2]) * np.sin(q[:, 4]) * (a2 * c2 + a3 * c23 + d5 * s234)
    np.testing.assert_allclose(np.linalg.det(lk.jacobian(q)), det, atol=1e-14)
    np.testing.assert_allclose(lk.manipulability(q), np.abs(det), atol=1e-14)
    J = lk.jacobian(q[:5])
    np.testing.assert_allclose(
        lk.manipulability(q[:5]), np.sqrt(np.linalg.det(J @ np.swapaxes(J, -1, -2))), atol=1e-12
    )


# ---------------------------------------------------------------- batching, inputs, errors


@pytest.mark.parametrize("batch", [(), (1,), (3,), (2, 3, 4)])
def test_batch_equals_loop(batch):
    rng = np.random.default_rng(12)
    q = rng.uniform(-np.pi, np.pi, batch + (6,))
    flat = q.reshape(-1, 6)
    for fn, tail in ((lk.fk, (4, 4)), (lk.joint_frames, (7, 4, 4)), (lk.jacobian, (6, 6))):
        out = fn(q)
        assert out.shape == batch + tail
        loop = np.array([fn(x) for x in flat]).reshape(batch + tail)
        np.testing.assert_allclose(out, loop, atol=1e-12)
    T = lk.fk(q)
    res = lk.ik(T)
    assert res.q.shape == batch + (8, 6) and res.valid.shape == batch + (8,)
    loop = np.array([lk.ik(t).q for t in T.reshape(-1, 4, 4)]).reshape(batch + (8, 6))
    np.testing.assert_array_equal(np.isnan(res.q), np.isnan(loop))
    np.testing.assert_allclose(res.q, loop, atol=1e-12)
    near = lk.ik_nearest(T, q)
    assert near.shape == batch + (6,)
    np.testing.assert_allclose(near, q, atol=1e-9)


def test_inputs_are_not_modified_even_when_not_contiguous():
    q = np.asfortranarray(np.random.default_rng(13).uniform(-np.pi, np.pi, (50, 6)))
    keep = q.copy()
    lk.fk(q)
    lk.joint_frames(q)
    lk.jacobian(q)
    T = lk.fk(q)
    T_keep = T.copy()
    lk.ik(T)
    lk.ik_nearest(T, q)
    np.testing.assert_array_equal(q, keep)
    np.testing.assert_array_equal(T, T_keep)
    view = keep.T.copy().T  # another non-contiguous layout (as a meshgrid produces)
    lk.fk(view)
    np.testing.assert_array_equal(view, keep)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: lk.fk(np.zeros(5)), r"q: expected shape \(\.\.\., 6\), got \(5,\)"),
        (lambda: lk.fk([0, 0, np.nan, 0, 0, 0]), r"q: expected finite values, got nan"),
        (lambda: lk.fk(np.zeros(6), "ur7"), r"model: expected one of"),
        (lambda: lk.fk(np.zeros(6), tcp=[0, 0, 1]), r"tcp: expected a pose6"),
        (lambda: lk.ik(np.eye(3)), r"T: expected shape \(\.\.\., 4, 4\), got \(3, 3\)"),
        (
            lambda: lk.ik(np.diag([1.0, 1.0, -1.0, 1.0])),
            r"T\[\.\.\., :3, :3\]: expected a rotation",
        ),
        (lambda: lk.ik(2 * np.eye(4)), r"T: expected the last row"),
        (lambda: lk.ik(np.eye(4), q6_ref=np.nan), r"q6_ref: expected finite"),
        (lambda: lk.ik_nearest(np.eye(4), np.zeros(5)), r"q_ref: expected shape"),
        (lambda: lk.ik_nearest(np.eye(4), np.zeros(6), on_fail="skip"), r"on_fail"),
    ],
)
def test_bad_input_raises_naming_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-2 * np.pi, 2 * np.pi), min_size=6, max_size=6))
@example([1, 0, 0, 5.84375, -1e-9, 0])  # stretched and |sin q5| = 1e-9: once no solution
def test_ik_round_trip_property(q):
    q = np.array(q)
    # q6_ref matters only at the wrist singularity, where q6 is free; when that pose is also on
    # the reach boundary (elbow stretched) only some q6 choices reach, so the test passes q6 itself
    res = lk.ik(lk.fk(q), q6_ref=q[5])
    assert res.n_solutions >= 1
    Tr = lk.fk(res.q[res.valid])
    dp, dw = pose_error(Tr, np.broadcast_to(lk.fk(q), Tr.shape))
    assert dp.max() < 1e-9 and dw.max() < 1e-9


@pytest.mark.parametrize("q6_ref", [0.0, 1.0, 2.5, -3.0])
def test_wrist_singular_pose_on_reach_boundary_found_for_any_q6_ref(q6_ref):
    # the upright pose is stretched (sin q3 = 0) and wrist-singular (sin q5 = 0) at once; the
    # free q6 must be turned so that the elbow reaches, whatever q6_ref says
    for q in (
        np.array([0, -np.pi / 2, 0, -np.pi / 2, 0, 0.4]),
        np.array([-0.3746, 2.8563, -0.0007, -0.4698, np.pi, 3.1108]),
    ):
        T = lk.fk(q)
        res = lk.ik(T, q6_ref=q6_ref)
        assert res.n_solutions >= 2
        dp, dw = pose_error(lk.fk(res.q[res.valid]), np.broadcast_to(T, (res.n_solutions, 4, 4)))
        assert dp.max() < 1e-9 and dw.max() < 1e-9


def test_ik_nearest_broadcasts_q_ref_against_the_poses():
    T = lk.fk(np.full(6, 0.3))
    q_ref = np.random.default_rng(14).uniform(-np.pi, np.pi, (5, 6))
    out = lk.ik_nearest(T, q_ref)
    assert out.shape == (5, 6)
    for i in range(5):
        np.testing.assert_allclose(out[i], lk.ik_nearest(T, q_ref[i]), atol=1e-12)
    with pytest.raises(ValueError, match=r"q_ref: expected a batch shape that broadcasts"):
        lk.ik_nearest(np.broadcast_to(T, (3, 4, 4)), q_ref)
