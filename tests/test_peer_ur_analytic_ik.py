"""labkit's FK and IK beside ur-analytic-ik (an independent closed-form UR solver), if installed.

The peer is optional (``benchmarks/requirements.txt``); without it these tests skip.
"""

import numpy as np
import pytest

import labkit as lk

ur_analytic_ik = pytest.importorskip("ur_analytic_ik")


def _wrap(x):
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def test_zero_pose_is_in_ur_base_frame():
    # UR's DH base frame, like labkit (ROS base_link would put the flange at +0.8172, +0.2329)
    T_peer = np.asarray(ur_analytic_ik.ur5e.forward_kinematics(*np.zeros(6)))
    np.testing.assert_allclose(T_peer[:3, 3], [-0.8172, -0.2329, 0.0628], atol=1e-12)
    np.testing.assert_allclose(T_peer, lk.fk(np.zeros(6)), atol=1e-12)


def test_fk_agrees():
    q = np.random.default_rng(1).uniform(-np.pi, np.pi, (200, 6))
    T_peer = np.array([ur_analytic_ik.ur5e.forward_kinematics(*x) for x in q])
    np.testing.assert_allclose(T_peer, lk.fk(q), atol=1e-12)


def test_solution_sets_agree_on_random_poses():
    q = np.random.default_rng(14).uniform(-np.pi, np.pi, (20_000, 6))
    T = lk.fk(q)
    res = lk.ik(T)
    n_lab = res.valid.sum(-1)
    for i, t in enumerate(T):
        P = np.asarray(ur_analytic_ik.ur5e.inverse_kinematics(t), dtype=float).reshape(-1, 6)
        L = res.q[i][res.valid[i]]
        assert len(P) == n_lab[i], f"pose {i} (q = {q[i].tolist()}): {n_lab[i]} != {len(P)}"
        if len(P):
            D = np.abs(_wrap(P[:, None, :] - L[None, :, :])).max(-1)
            assert D.min(0).max() < 1e-6 and D.min(1).max() < 1e-6, f"pose {i}"
