"""Chapter 1 self-checks: the standard-DH link transform and the flange position at q = 0."""

from __future__ import annotations

import numpy as np

from ..kinematics import fk
from ..robots import UR5E
from ..transforms import rot_x, rot_z
from ._framework import as_answer_array, call, exercise, fail, require_callable


def _rot4(R) -> np.ndarray:
    """The 4x4 transform of a rotation."""
    T = np.eye(4)
    T[:3, :3] = R
    return T


def _trans4(axis: int, dist) -> np.ndarray:
    """The 4x4 transform of a translation by ``dist`` along axis ``axis`` (0: x, 2: z)."""
    T = np.eye(4)
    T[axis, 3] = dist
    return T


def _dh_reference(theta, d, a, alpha) -> np.ndarray:
    """Rz(theta) Tz(d) Tx(a) Rx(alpha), built from elementary matrices (not labkit's FK)."""
    return _rot4(rot_z(theta)) @ _trans4(2, d) @ _trans4(0, a) @ _rot4(rot_x(alpha))


def _dh_modified(theta, d, a, alpha) -> np.ndarray:
    """Craig's modified DH, Rx(alpha) Tx(a) Rz(theta) Tz(d), for diagnosing a common mix-up."""
    return _rot4(rot_x(alpha)) @ _trans4(0, a) @ _rot4(rot_z(theta)) @ _trans4(2, d)


def _dh_cases():
    rng = np.random.default_rng(20200101)  # fixed hidden cases: the same hints every run
    cases = [(0.0, 0.0, 0.0, 0.0), (np.pi / 2, 0.1625, 0.0, np.pi / 2), (0.3, 0.0, -0.425, 0.0)]
    for _ in range(12):
        cases.append(
            (
                float(rng.uniform(-np.pi, np.pi)),
                float(rng.uniform(-0.3, 0.3)),
                float(rng.uniform(-0.5, 0.5)),
                float(rng.choice([np.pi / 2, -np.pi / 2, rng.uniform(-3, 3)])),
            )
        )
    return cases


def _diagnose_dh(got: np.ndarray, theta, d, a, alpha) -> str:
    ref = _dh_reference(theta, d, a, alpha)
    if np.allclose(got, np.eye(4)) and not np.allclose(ref, np.eye(4)):
        return "your matrix is still the identity: fill in the entries"
    if np.allclose(got, _dh_modified(theta, d, a, alpha), atol=1e-9):
        return (
            "that is the modified (Craig) convention Rx(α) Tx(a) Rz(θ) Tz(d); the UR table "
            "uses standard DH: Rz(θ) Tz(d) Tx(a) Rx(α)"
        )
    if np.allclose(got, ref.T, atol=1e-9):
        return "you returned the transpose: rows and columns are swapped"
    deg = _dh_reference(np.deg2rad(theta), d, a, np.deg2rad(alpha))
    if np.allclose(got, deg, atol=1e-9):
        return "your function treats the angles as degrees; numpy's sin and cos take radians"
    if not np.allclose(got[3], [0, 0, 0, 1], atol=1e-9):
        return f"the last row must be (0, 0, 0, 1), got {np.round(got[3], 4).tolist()}"
    if np.allclose(got[:3, :3], ref[:3, :3], atol=1e-9):
        return (
            f"the rotation block is right but the translation column is not: it should be "
            f"(a cos θ, a sin θ, d) = {np.round(ref[:3, 3], 4).tolist()}, got "
            f"{np.round(got[:3, 3], 4).tolist()}"
        )
    if np.allclose(got[:3, 3], ref[:3, 3], atol=1e-9):
        return (
            "the translation column is right but the rotation block is not: check the signs "
            "and the cos α / sin α factors of the second and third columns"
        )
    err = np.abs(got - ref)
    i, j = (int(k) for k in np.unravel_index(np.argmax(err), err.shape))
    return f"entry [{i}, {j}] is {got[i, j]:.6g}, expected {ref[i, j]:.6g}"


@exercise("dh_matrix")
def check_dh_matrix(dh_matrix) -> str:
    """Check a student's standard-DH link transform ``dh_matrix(theta, d, a, alpha)``.

    Compares it with Rz(θ) Tz(d) Tx(a) Rx(α) on fixed hidden cases, then chains it over the UR5e
    table and compares the flange pose with :func:`labkit.fk`. Hints name the usual mistakes
    (modified DH, transposed matrix, degrees, translation column).

    Parameters
    ----------
    dh_matrix : callable
        ``dh_matrix(theta, d, a, alpha) -> (4, 4)`` with angles in rad, lengths in m.

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_dh_matrix(lambda theta, d, a, alpha: np.eye(4)).passed
    False
    """
    f = require_callable(dh_matrix, "dh_matrix")
    cases = _dh_cases()
    for theta, d, a, alpha in cases:
        args = f"dh_matrix(theta={theta:.4g}, d={d:.4g}, a={a:.4g}, alpha={alpha:.4g})"
        got = as_answer_array(call(f, theta, d, a, alpha, name="dh_matrix"), args, (4, 4))
        if not np.allclose(got, _dh_reference(theta, d, a, alpha), atol=1e-9):
            fail(f"{args}: {_diagnose_dh(got, theta, d, a, alpha)}")
    m = UR5E
    rng = np.random.default_rng(7)
    for q in rng.uniform(-np.pi, np.pi, (5, 6)):
        T = np.eye(4)
        for i in range(6):
            T = T @ as_answer_array(
                call(f, q[i] + m.theta_offset[i], m.d[i], m.a[i], m.alpha[i], name="dh_matrix"),
                "dh_matrix(...)",
                (4, 4),
            )
        if not np.allclose(T, fk(q, m), atol=1e-9):
            fail(
                "each link matrix is right, but their product over the UR5e table is not "
                "lk.fk(q): is the function modifying its inputs or keeping state?"
            )
    return (
        f"all {len(cases)} hidden cases match Rz(θ) Tz(d) Tx(a) Rx(α), and the product over "
        "the UR5e table equals lk.fk(q)"
    )


@exercise("zero_pose_flange")
def check_zero_pose_flange(p_flange) -> str:
    """Check the student's flange position at q = 0, worked out by hand from the DH table.

    Parameters
    ----------
    p_flange : array_like, shape (3,)
        Position of the flange origin in the base frame at the zero pose [m].

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_zero_pose_flange([0.0, 0.0, 0.0]).passed
    False
    """
    m = UR5E
    exp = fk(np.zeros(6), m)[:3, 3]
    got = as_answer_array(p_flange, "p_flange", (3,))
    if np.allclose(got, exp, atol=5e-4):
        return (
            f"the flange is at ({exp[0]:.4f}, {exp[1]:.4f}, {exp[2]:.4f}) m = "
            "(a2 + a3, -(d4 + d6), d1 - d5)"
        )
    if np.allclose(got / 1000.0, exp, atol=5e-4):
        fail("these look like millimetres: give metres (divide by 1000)")
    if np.allclose(got * [-1, -1, 1], exp, atol=5e-4):
        fail(
            "x and y have the wrong sign: that is the ROS base_link frame, a half turn about z "
            "from the UR base frame the pendant uses"
        )
    if np.allclose(got, [0.0, 0.0, 0.0]):
        fail("still (0, 0, 0): fill in x, y, z from the table")
    hints = []
    if abs(got[0] - exp[0]) > 5e-4:
        hints.append(
            "x: at q = 0 the upper arm and forearm both lie along the base x axis, so "
            "x = a2 + a3 (both a are negative)"
        )
    if abs(got[1] - exp[1]) > 5e-4:
        hints.append("y: the offsets d4 and d6 both point along -y at q = 0 (d5 does not)")
    if abs(got[2] - exp[2]) > 5e-4:
        hints.append("z: the shoulder is at height d1 and wrist 2 points down by d5")
    fail("; ".join(hints))
