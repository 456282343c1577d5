r"""Rotations and rigid transforms as UR controllers and ROS use them, batched over leading dims.

Conventions
-----------
* A UR rotation vector ``rotvec = (rx, ry, rz)`` is the axis times the angle [rad] (axis-angle,
  what the teach pendant and RTDE report). Its angle is returned in [0, π].
* A UR ``pose6 = (x, y, z, rx, ry, rz)`` is a position [m] and a rotation vector [rad].
* Roll-pitch-yaw is the URDF ``<origin rpy>`` convention:
  :math:`R = R_z(\text{yaw})\,R_y(\text{pitch})\,R_x(\text{roll})` (fixed axes x, then y, then z).
  (``ur_calibration`` writes its YAML angles with Eigen's ``eulerAngles(0, 1, 2)``, i.e.
  :math:`R_x R_y R_z`; :func:`labkit.factory_calibration.load_calibration` reads them that way.)
* Quaternions are scalar-last ``(x, y, z, w)`` as ROS messages carry them.

Choice at angle π: a rotation by π about ``u`` equals one about ``-u``. ``rotvec_from_matrix``
then returns the vector whose first non-zero component is positive (so results are reproducible).
Away from π the result is unique and continuous; near 0 it is computed without division by the
angle, so tiny rotations keep full relative precision.
"""

from __future__ import annotations

import numpy as np

from ._checks import check_points, check_rotations, check_transforms, check_vectors

__all__ = [
    "matrix_from_rotvec",
    "rotvec_from_matrix",
    "transform_from_pose6",
    "pose6_from_transform",
    "matrix_from_rpy",
    "rpy_from_matrix",
    "transform_from_xyz_rpy",
    "matrix_from_quat_xyzw",
    "quat_xyzw_from_matrix",
    "invert_transform",
    "transform_from_rp",
    "rotation_angle",
    "slerp",
    "rot_x",
    "rot_y",
    "rot_z",
    "wrap_angle",
]


def _skew(v: np.ndarray) -> np.ndarray:
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def matrix_from_rotvec(rotvec) -> np.ndarray:
    r"""Rotation matrix of a UR rotation vector (Rodrigues' formula).

    Parameters
    ----------
    rotvec : array_like, shape (..., 3)
        Axis times angle [rad].

    Returns
    -------
    R : ndarray, shape (..., 3, 3)

    Notes
    -----
    .. math:: R = I + \frac{\sin\theta}{\theta} K + \frac{1 - \cos\theta}{\theta^2} K^2,
              \quad K = [r]_\times,\ \theta = \lVert r \rVert

    with Taylor series for the two coefficients when :math:`\theta < 10^{-4}`.

    Examples
    --------
    >>> np.round(matrix_from_rotvec([0, 0, np.pi / 2]), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    r = check_vectors(rotvec, "rotvec", 3)
    th2 = np.einsum("...i,...i->...", r, r)
    th = np.sqrt(th2)
    small = th < 1e-4
    safe = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th2 / 6.0 + th2 * th2 / 120.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - th2 / 24.0 + th2 * th2 / 720.0, (1.0 - np.cos(safe)) / (safe * safe))
    K = _skew(r)
    return np.eye(3) + a[..., None, None] * K + b[..., None, None] * (K @ K)


def quat_xyzw_from_matrix(R) -> np.ndarray:
    """Unit quaternion (x, y, z, w) with w >= 0 of a rotation matrix (Shepperd's method).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    quat : ndarray, shape (..., 4)
        Scalar-last (x, y, z, w), unit length, ``w >= 0`` (one quaternion per rotation).

    Examples
    --------
    >>> quat_xyzw_from_matrix(np.eye(3))
    array([0., 0., 0., 1.])
    """
    R = check_rotations(R, "R")
    return _quat_from_matrix(R)


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    m00, m11, m22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    tr = m00 + m11 + m22
    cand = np.stack([tr, m00, m11, m22], -1)
    k_max = np.argmax(cand, axis=-1)
    # four candidate formulas, each well conditioned when its pivot is the largest: the trace,
    # or the diagonal entry i; (i, j, k) runs over the axes in cyclic order (not over the batch)
    cyclic = [(i, (i + 1) % 3, (i + 2) % 3) for i in range(3)]
    s = np.sqrt(np.maximum(1.0 + tr, 1e-300)) * 2.0
    q = np.empty(R.shape[:-2] + (4,))
    for i, j, k in cyclic:
        q[..., i] = (R[..., k, j] - R[..., j, k]) / s
    q[..., 3] = 0.25 * s
    cands = [q]
    for i, j, k in cyclic:
        lo, hi = min(j, k), max(j, k)
        s = np.sqrt(np.maximum(1.0 + R[..., i, i] - R[..., lo, lo] - R[..., hi, hi], 1e-300)) * 2.0
        q = np.empty(R.shape[:-2] + (4,))
        q[..., i] = 0.25 * s
        q[..., j] = (R[..., i, j] + R[..., j, i]) / s
        q[..., k] = (R[..., i, k] + R[..., k, i]) / s
        q[..., 3] = (R[..., k, j] - R[..., j, k]) / s
        cands.append(q)
    q = np.choose(k_max[..., None], cands)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)


def matrix_from_quat_xyzw(quat) -> np.ndarray:
    """Rotation matrix of a quaternion (x, y, z, w); the quaternion is normalised first.

    Parameters
    ----------
    quat : array_like, shape (..., 4)
        Scalar-last (x, y, z, w) as ROS messages carry it, of any non-zero length.

    Returns
    -------
    R : ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> matrix_from_quat_xyzw([0, 0, 0, 1])
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    q = check_vectors(quat, "quat", 4)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < 1e-12):
        raise ValueError("quat: expected a non-zero quaternion, got norm 0")
    x, y, z, w = np.moveaxis(q / n, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def rotvec_from_matrix(R, *, check: bool = True) -> np.ndarray:
    r"""UR rotation vector (axis times angle, angle in [0, π]) of a rotation matrix.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
    check : bool, optional
        Check that ``R`` holds rotation matrices (the default). Code that has just made ``R`` as
        a product of rotations may pass ``False`` to skip the check (a float64 array is then
        required and not converted).

    Returns
    -------
    rotvec : ndarray, shape (..., 3)

    Notes
    -----
    Through the quaternion :math:`(v, w)`, :math:`w \ge 0`:
    :math:`r = 2\,\operatorname{atan2}(\lVert v\rVert, w)\, v / \lVert v \rVert`, which is exact
    near 0 (series :math:`r \approx 2 v / w`) and near π. At exactly π the sign is ambiguous;
    the vector with its first non-zero component positive is returned.

    Examples
    --------
    >>> rotvec_from_matrix(matrix_from_rotvec([0.1, -0.2, 0.3])).round(12) + 0.0
    array([ 0.1, -0.2,  0.3])
    """
    if check:
        R = check_rotations(R, "R")
    return _rotvec_from_matrix(R)


def _rotvec_from_matrix(R: np.ndarray) -> np.ndarray:
    q = _quat_from_matrix(R)
    v, w = q[..., :3], q[..., 3]
    s = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(s, w)
    # atan2(s, w) / s keeps full relative precision for tiny s; only s == 0 needs the limit 2 / w
    pos = s > 0
    scale = np.where(pos, angle / np.where(pos, s, 1.0), 2.0 / np.maximum(w, 0.5))
    r = v * scale[..., None]
    # at (numerically) exactly pi, w == 0 and ±v are both valid: make the first non-zero one > 0
    at_pi = w < 1e-15
    if np.any(at_pi):
        first = np.take_along_axis(r, np.argmax(np.abs(r) > 1e-9, axis=-1)[..., None], -1)
        r = np.where(at_pi[..., None] & (first < 0), -r, r)
    return r


def transform_from_rp(R, p, *, check: bool = True) -> np.ndarray:
    """Homogeneous transform from a rotation and a translation.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
    p : array_like, shape (..., 3)
        Translation [m]. The batch shapes of ``R`` and ``p`` broadcast.
    check : bool, optional
        Check that ``R`` holds rotation matrices and ``p`` finite points (the default). Code
        that has just made ``R`` as a product or an interpolation of rotations may pass
        ``False`` to skip the checks (float64 arrays are then required and not converted).

    Returns
    -------
    T : ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> transform_from_rp(np.eye(3), [1, 2, 3])[:3, 3]
    array([1., 2., 3.])
    """
    if check:
        R, p = check_rotations(R, "R"), check_points(p, "p")
    T = np.zeros(np.broadcast_shapes(R.shape[:-2], p.shape[:-1]) + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def transform_from_pose6(pose6) -> np.ndarray:
    """4x4 transform of a UR pose (x, y, z, rx, ry, rz) [m, rad].

    Parameters
    ----------
    pose6 : array_like, shape (..., 6)
        Position [m] and rotation vector [rad], as the pendant and RTDE report them.

    Returns
    -------
    T : ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> T = transform_from_pose6([0.1, 0.2, 0.3, 0, 0, np.pi])
    >>> T[:3, 3], float(T[0, 0])
    (array([0.1, 0.2, 0.3]), -1.0)
    """
    x = check_vectors(pose6, "pose6", 6)
    return transform_from_rp(matrix_from_rotvec(x[..., 3:]), x[..., :3], check=False)


def pose6_from_transform(T) -> np.ndarray:
    """UR pose (x, y, z, rx, ry, rz) [m, rad] of a 4x4 transform.

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)
        Rigid transforms [m].

    Returns
    -------
    pose6 : ndarray, shape (..., 6)
        Position [m] and rotation vector [rad], its angle in [0, π].

    Examples
    --------
    >>> pose6_from_transform(np.eye(4))
    array([0., 0., 0., 0., 0., 0.])
    """
    T = check_transforms(T, "T")
    return np.concatenate([T[..., :3, 3], _rotvec_from_matrix(T[..., :3, :3])], axis=-1)


def rot_x(angle) -> np.ndarray:
    """Rotation about x by ``angle`` [rad], shape (..., 3, 3)."""
    return _rot_axis(angle, 0)


def rot_y(angle) -> np.ndarray:
    """Rotation about y by ``angle`` [rad], shape (..., 3, 3)."""
    return _rot_axis(angle, 1)


def rot_z(angle) -> np.ndarray:
    """Rotation about z by ``angle`` [rad], shape (..., 3, 3)."""
    return _rot_axis(angle, 2)


def _rot_axis(angle, axis: int) -> np.ndarray:
    a = np.asarray(angle, dtype=np.float64)
    if not np.isfinite(a).all():
        raise ValueError("angle: expected finite values")
    c, s = np.cos(a), np.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros(a.shape + (3, 3))
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def matrix_from_rpy(rpy) -> np.ndarray:
    r"""Rotation of ROS roll-pitch-yaw angles: :math:`R_z(y) R_y(p) R_x(r)`.

    Parameters
    ----------
    rpy : array_like, shape (..., 3)
        (roll, pitch, yaw) [rad].

    Returns
    -------
    R : ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> np.allclose(matrix_from_rpy([0, 0, 0.3]), rot_z(0.3))
    True
    """
    a = check_vectors(rpy, "rpy", 3)
    return rot_z(a[..., 2]) @ rot_y(a[..., 1]) @ rot_x(a[..., 0])


def rpy_from_matrix(R) -> np.ndarray:
    """ROS roll-pitch-yaw (rad) of a rotation; pitch in [-π/2, π/2].

    At pitch = ±π/2 (gimbal lock) only roll ∓ yaw is defined; yaw is then set to 0.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    rpy : ndarray, shape (..., 3)

    Examples
    --------
    >>> rpy_from_matrix(matrix_from_rpy([0.1, 0.2, 0.3])).round(12)
    array([0.1, 0.2, 0.3])
    """
    R = check_rotations(R, "R")
    cp = np.hypot(R[..., 0, 0], R[..., 1, 0])
    pitch = np.arctan2(-R[..., 2, 0], cp)
    lock = cp < 1e-12
    yaw = np.where(lock, 0.0, np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    roll = np.where(
        lock,
        np.arctan2(-R[..., 1, 2], R[..., 1, 1]),  # R = Ry(±π/2) Rx(roll) when yaw = 0
        np.arctan2(R[..., 2, 1], R[..., 2, 2]),
    )
    return np.stack([roll, pitch, yaw], -1)


def transform_from_xyz_rpy(xyz, rpy) -> np.ndarray:
    """Transform of a URDF ``<origin xyz rpy>`` (roll-pitch-yaw as URDF reads it).

    Parameters
    ----------
    xyz : array_like, shape (..., 3)
        Translation [m].
    rpy : array_like, shape (..., 3)
        Roll, pitch, yaw [rad].

    Returns
    -------
    T : ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> float(transform_from_xyz_rpy([0, 0, 0.1625], [0, 0, 0])[2, 3])
    0.1625
    """
    return transform_from_rp(matrix_from_rpy(rpy), check_points(xyz, "xyz"))


def invert_transform(T) -> np.ndarray:
    """Inverse of rigid transforms without a general matrix inverse: (Rᵀ, -Rᵀp).

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)

    Returns
    -------
    T_inv : ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> T = transform_from_pose6([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    >>> np.allclose(invert_transform(T) @ T, np.eye(4))
    True
    """
    T = check_transforms(T, "T")
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return transform_from_rp(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]), check=False)


def rotation_angle(R_a, R_b=None) -> np.ndarray:
    """Angle [rad] of the rotation from ``R_a`` to ``R_b`` (or of ``R_a`` itself), in [0, π].

    Parameters
    ----------
    R_a, R_b : array_like, shape (..., 3, 3)

    Returns
    -------
    angle : ndarray, shape (...)

    Examples
    --------
    >>> float(rotation_angle(rot_z(0.25), np.eye(3)).round(12))
    0.25
    """
    Ra = check_rotations(R_a, "R_a")
    R = Ra if R_b is None else np.swapaxes(Ra, -1, -2) @ check_rotations(R_b, "R_b")
    return np.linalg.norm(_rotvec_from_matrix(R), axis=-1)


def slerp(R_0, R_1, s) -> np.ndarray:
    r"""Spherical linear interpolation between rotations: :math:`R_0 \exp(s \log(R_0^T R_1))`.

    Every result is a proper rotation (unlike an element-wise average of matrices).

    Parameters
    ----------
    R_0, R_1 : array_like, shape (..., 3, 3)
    s : array_like, shape (...)
        Fractions; 0 gives ``R_0``, 1 gives ``R_1``. Broadcasts against the rotations' batch.

    Returns
    -------
    R : ndarray, shape (broadcast(...), 3, 3)

    Examples
    --------
    >>> np.allclose(slerp(np.eye(3), rot_z(1.0), 0.5), rot_z(0.5))
    True
    """
    R0 = check_rotations(R_0, "R_0")
    R1 = check_rotations(R_1, "R_1")
    s = np.asarray(s, dtype=np.float64)
    if not np.isfinite(s).all():
        raise ValueError("s: expected finite fractions")
    rel = _rotvec_from_matrix(np.swapaxes(R0, -1, -2) @ R1)
    return R0 @ matrix_from_rotvec(rel * s[..., None])


def wrap_angle(angle, *, out: np.ndarray | None = None) -> np.ndarray:
    r"""Angles wrapped into (-π, π]: :math:`\theta - 2\pi\,\operatorname{rint}(\theta / 2\pi)`.

    Angles already in (-π, π] come back unchanged, bit for bit (no rounding through
    :math:`\theta + \pi`).

    Parameters
    ----------
    angle : array_like, shape (...)
        Angles [rad].
    out : ndarray, optional
        A float64 array of the same shape to write the result into; ``out=angle`` wraps in
        place.

    Returns
    -------
    wrapped : ndarray, shape (...)
        In (-π, π] [rad].

    Examples
    --------
    >>> wrap_angle([np.pi, -np.pi, 3 * np.pi / 2]).round(6)
    array([ 3.141593,  3.141593, -1.570796])
    """
    if out is None:
        x = np.array(angle, dtype=np.float64)
    else:
        if not isinstance(out, np.ndarray) or out.dtype != np.float64:
            raise TypeError("out: expected a float64 ndarray")
        if out is not angle:
            out[...] = angle
        x = out
    two_pi = 2.0 * np.pi
    x -= two_pi * np.rint(x / two_pi)
    x[x <= -np.pi] += two_pi
    x[x > np.pi] -= two_pi
    return x
