r"""A robot's factory calibration: calibrated :class:`~labkit.robots.RobotModel` s, checked.

Every UR arm leaves the factory with its own kinematic calibration. It comes in two public forms:
the controller's ``calibration.conf`` (DH deltas added to the nominal table,
:func:`model_from_dh_deltas`) and ``ur_calibration``'s YAML (one fixed transform before each
joint; :func:`model_from_joint_transforms` turns it into a standard DH table with the same forward
kinematics). :func:`load_calibration` reads either file through
:func:`labkit.io.read_factory_calibration`. Every calibrated model is compared with its nominal
table (:func:`flange_offset`) at :data:`N_CHECK_POSES` configurations spread over the joint space,
not only at the zero pose where deltas can cancel, which rejects broken files.

This module sits above :mod:`labkit.kinematics` (the check runs ``fk``); :mod:`labkit.robots`
holds the published tables and forwards these names for compatibility. The two file forms and the
YAML angle order are discussed in ``docs/design.md`` (factory calibration).
"""

from __future__ import annotations

import os
from dataclasses import replace

import numpy as np

from ._checks import check_positive, check_shape, check_transforms, check_vector
from .io import CALIBRATION_LINKS, read_factory_calibration
from .kinematics import fk
from .robots import UR5E, RobotModel, get_model
from .transforms import matrix_from_rpy, rot_x, rot_y, rot_z, rotation_angle, wrap_angle

__all__ = [
    "CALIBRATION_LINKS",
    "RPY_CONVENTIONS",
    "load_calibration",
    "model_from_dh_deltas",
    "model_from_joint_transforms",
    "flange_offset",
]

#: How ur_calibration YAML angles are composed (see :func:`load_calibration`).
RPY_CONVENTIONS = ("ur_calibration", "urdf")
_ATAN_FIX = (
    "ur_calibration releases before the 2024 atan/atan2 fix (Universal_Robots_ROS_Driver PR 704, "
    "Universal_Robots_ROS2_Driver PR 1017) wrote files whose zero-pose flange is up to ~1 m off; "
    "extract the calibration again with a current driver, or check that `nominal` is this "
    "robot's model"
)


def flange_offset(model, nominal=None, q=None):
    """Distance and rotation angle between a model's flange and its nominal flange.

    Parameters
    ----------
    model : RobotModel or str
        Usually a calibrated model.
    nominal : RobotModel or str, optional
        Reference table; default ``model.nominal`` (or UR5e when that is ``None``).
    q : array_like, shape (..., 6), optional
        Joint angles [rad]; default the zero pose.

    Returns
    -------
    distance : ndarray, shape (...)
        Flange position difference [m].
    angle : ndarray, shape (...)
        Flange orientation difference [rad].

    Examples
    --------
    >>> d, ang = flange_offset(UR5E, UR5E)
    >>> float(d), float(ang)
    (0.0, 0.0)
    """
    model = get_model(model)
    ref = get_model(nominal) if nominal is not None else (model.nominal or UR5E)
    q = np.zeros(6) if q is None else q
    Ta, Tb = fk(q, model), fk(q, ref)
    dist = np.linalg.norm(Ta[..., :3, 3] - Tb[..., :3, 3], axis=-1)
    return dist, rotation_angle(Ta[..., :3, :3], Tb[..., :3, :3])


def _check_configurations() -> np.ndarray:
    """The configurations :func:`load_calibration` compares a calibrated model with its nominal
    table at: the zero pose, then a 6-D Halton set (bases 2, 3, 5, 7, 11, 13; fixed, so every
    run checks the same poses) filling ±180° on every joint, shape (:data:`N_CHECK_POSES`, 6)."""
    n = N_CHECK_POSES - 1
    out = np.zeros((N_CHECK_POSES, 6))
    for j, base in enumerate((2, 3, 5, 7, 11, 13)):
        k = np.arange(1, n + 1)
        f, r = np.ones(n), np.zeros(n)
        while np.any(k > 0):
            f /= base
            r += f * (k % base)
            k //= base
        out[1:, j] = (2.0 * r - 1.0) * np.pi
    out.setflags(write=False)
    return out


#: How many configurations a calibrated model is checked at (:func:`_check_configurations`).
N_CHECK_POSES = 512
_CHECK_Q = None


def _checked_calibrated(
    model: RobotModel, what: str, max_offset_mm: float, max_offset_deg: float
) -> RobotModel:
    """Reject a calibration whose flange is far from nominal at any checked pose (a broken file).

    Deltas can cancel at the zero pose (a2 +100 mm, a3 -100 mm) and still move the flange by
    150 mm at a working pose, so the check runs over :data:`N_CHECK_POSES` configurations spread
    over the joint space, and names the worst.
    """
    global _CHECK_Q
    if _CHECK_Q is None:
        _CHECK_Q = _check_configurations()
    dist, ang = flange_offset(model, model.nominal, _CHECK_Q)
    dist_mm, ang_deg = dist * 1e3, np.rad2deg(ang)
    over = np.maximum(dist_mm / max_offset_mm, ang_deg / max_offset_deg)
    if not np.all(over <= 1.0):  # NaN fails too
        k = int(np.argmax(np.where(np.isnan(over), np.inf, over)))
        q_deg = ", ".join(f"{v:.0f}" for v in np.rad2deg(_CHECK_Q[k]))
        raise ValueError(
            f"{what}: expected the flange within {max_offset_mm:g} mm and {max_offset_deg:g}° of "
            f"nominal {model.nominal.name} at every one of {N_CHECK_POSES} configurations spread "
            f"over ±180° per joint (a factory calibration moves it by a few mm), got "
            f"{dist_mm[k]:.1f} mm and {ang_deg[k]:.2f}° at q = [{q_deg}]° (at the zero pose "
            f"{dist_mm[0]:.1f} mm and {ang_deg[0]:.2f}°). {_ATAN_FIX}"
        )
    return model


def _check_deltas(what: str, dt, da, dd, dal, max_mm: float, max_deg: float) -> None:
    """Per-joint plausibility of DH deltas: within ``max_mm`` and ``max_deg`` where the DH
    parameters are well defined; the error names the joint.

    Joints 2, 3 and 4 are parallel, which makes their d, and a2, a3, theta2 .. theta4, trade off
    against each other: real controller files carry d2 = -204 m, d3 = +203 m, theta3 = 6.5 rad
    (Universal_Robots_ROS_Driver's calibration tests, and data/real/ur5e_weijieyong). Only the
    sums d2 + d3 + d4 and theta2 + theta3 + theta4 (wrapped) are bounded for them; the flange
    check over many configurations (:func:`_checked_calibrated`) covers what they do together.
    """
    deg = np.rad2deg(1.0)
    checks = [("delta_alpha", j, dal[j], max_deg, "°", deg) for j in range(6)]
    checks += [("delta_a", j, da[j], max_mm, "mm", 1e3) for j in (0, 3, 4, 5)]
    checks += [("delta_d", j, dd[j], max_mm, "mm", 1e3) for j in (0, 4, 5)]
    checks += [("delta_theta", j, wrap_angle(dt[j]), max_deg, "°", deg) for j in (0, 4, 5)]
    checks += [
        ("delta_d", "1:4", float(np.sum(dd[1:4])), max_mm, "mm", 1e3),
        ("delta_theta", "1:4", float(wrap_angle(np.sum(dt[1:4]))), max_deg, "°", deg),
    ]
    for key, j, v, bound, unit, scale in checks:
        if not abs(v) * scale <= bound:
            which = (
                f"{key}[{j}] (joint {j + 1})"
                if isinstance(j, int)
                else f"the sum of {key}[1], [2], [3] (parallel joints 2-4)"
            )
            raise ValueError(
                f"{what}: {which}: expected within ±{bound:g} {unit} (a factory calibration "
                f"moves it by a few mm or tenths of a degree), got {v * scale:.6g} {unit}; a "
                "unit slip, a shifted list or another robot's file?"
            )


def _calibrated(nominal: RobotModel, theta, d, a, alpha, source: str) -> RobotModel:
    sources = dict(nominal.sources)
    sources["dh"] = (
        f"factory calibration ({source}) of a {nominal.name}; nominal table: "
        f"{nominal.sources.get('dh', '?')}"
    )
    sources["calibration"] = source
    return replace(
        nominal,
        name=f"{nominal.name}-calibrated",
        a=a,
        d=d,
        alpha=alpha,
        theta_offset=theta,
        sources=sources,
        kind="calibrated",
        nominal=nominal,
    )


def _nominal_arg(nominal) -> RobotModel:
    m = get_model(nominal)
    if m.kind != "nominal":
        raise ValueError(f"nominal: expected a published (nominal) model, got kind {m.kind!r}")
    return m


def model_from_dh_deltas(
    delta_theta,
    delta_a,
    delta_d,
    delta_alpha,
    nominal=UR5E,
    *,
    source: str = "DH deltas",
    max_offset_mm: float = 10.0,
    max_offset_deg: float = 2.0,
) -> RobotModel:
    r"""Calibrated model: a nominal DH table with a robot's factory deltas added.

    Parameters
    ----------
    delta_theta, delta_a, delta_d, delta_alpha : array_like, shape (6,)
        The controller's calibration deltas [rad, m, m, rad] (``calibration.conf``).
    nominal : RobotModel or str, optional
        The published table of this robot type (default UR5e).
    source : str, optional
        Where the deltas come from (kept in ``sources``).
    max_offset_mm, max_offset_deg : float, optional
        Largest accepted distance [mm] and rotation [deg] of the zero-pose flange from nominal.

    Returns
    -------
    RobotModel
        ``kind="calibrated"``, ``nominal`` set; :func:`labkit.kinematics.fk`, ``jacobian`` and
        ``ik`` evaluate it by the plain DH product.

    Raises
    ------
    ValueError
        When the zero-pose flange is farther from nominal than the limits (a broken file).

    Notes
    -----
    .. math:: \theta_i = \theta_i^{nom} + \delta\theta_i,\quad a_i = a_i^{nom} + \delta a_i,\quad
              d_i = d_i^{nom} + \delta d_i,\quad \alpha_i = \alpha_i^{nom} + \delta\alpha_i

    Examples
    --------
    >>> m = model_from_dh_deltas(np.zeros(6), [0, 1e-3, 0, 0, 0, 0], np.zeros(6), np.zeros(6))
    >>> m.kind, m.name, round(float(m.a[1] - UR5E.a[1]), 9)
    ('calibrated', 'ur5e-calibrated', 0.001)
    """
    nom = _nominal_arg(nominal)
    dt, da = check_vector(delta_theta, "delta_theta", 6), check_vector(delta_a, "delta_a", 6)
    dd, dal = check_vector(delta_d, "delta_d", 6), check_vector(delta_alpha, "delta_alpha", 6)
    _check_deltas(source, dt, da, dd, dal, max_offset_mm, max_offset_deg)
    m = _calibrated(nom, nom.theta_offset + dt, nom.d + dd, nom.a + da, nom.alpha + dal, source)
    return _checked_calibrated(m, source, max_offset_mm, max_offset_deg)


def _chain_fk(T_joints: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Flange pose of the URDF-form chain prod_i T_joints[i] Rz(q_i), q shape (n, 6)."""
    T = np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4)).copy()
    Rz = np.zeros(q.shape[:-1] + (4, 4))
    Rz[..., 3, 3] = 1.0
    for i in range(6):
        Rz[..., :3, :3] = rot_z(q[..., i])
        T = T @ T_joints[i] @ Rz
    return T


def _dh_from_axes(J: np.ndarray, nominal: RobotModel, parallel_tol: float):
    """Standard DH (theta, d, a, alpha) of joint frames ``J`` (6, 4, 4) at q = 0.

    ``J[i]`` has its z axis on joint i+1's axis and its origin on that axis; ``J[5]`` is the flange.
    DH frame 0 is the base; row i builds frame i+1 on the common normal of axes i+1 and i+2, the
    sign of x chosen so that (alpha, a) stay closest to the nominal table.
    """
    o, x, z = np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
    out = np.zeros((4, 6))  # theta, d, a, alpha
    for i in range(5):
        pn, zn = J[i + 1, :3, 3], J[i + 1, :3, 2]
        n = np.cross(z, zn)
        s = float(np.linalg.norm(n))
        w = pn - o
        if s > parallel_tol:
            # closest points o + t z and pn + u zn of the two skew lines
            f1 = o + np.dot(np.cross(w, zn), n) / s**2 * z
            f2 = pn + np.dot(np.cross(w, z), n) / s**2 * zn
            xs = n / s
        else:
            # parallel axes: the common normal through o (d = 0), as the UR tables do
            f1 = o
            f2 = pn - np.dot(w, z) / np.dot(zn, z) * zn
            r = f2 - f1
            r = r - np.dot(r, z) * z
            nr = float(np.linalg.norm(r))
            xs = r / nr if nr > 1e-12 else x
        best = None
        for xc in (xs, -xs):
            p = np.array(
                [
                    np.arctan2(np.dot(np.cross(x, xc), z), np.dot(x, xc)),
                    np.dot(f1 - o, z),
                    np.dot(f2 - f1, xc),
                    np.arctan2(np.dot(np.cross(z, zn), xc), np.dot(z, zn)),
                ]
            )
            cost = (
                abs(float(wrap_angle(p[3] - nominal.alpha[i])))
                + abs(p[2] - nominal.a[i])
                + 1e-3 * abs(float(wrap_angle(p[0] - nominal.theta_offset[i])))
            )
            if best is None or cost < best[0]:
                best = (cost, p, xc)
        out[:, i] = best[1]
        o, x, z = f2, best[2], zn
    xm, om = J[5, :3, 0], J[5, :3, 3]
    out[:, 5] = (np.arctan2(np.dot(np.cross(x, xm), z), np.dot(x, xm)), np.dot(om - o, z), 0.0, 0.0)
    return out


def model_from_joint_transforms(
    T_joints,
    nominal=UR5E,
    *,
    source: str = "joint transforms",
    max_offset_mm: float = 10.0,
    max_offset_deg: float = 2.0,
    parallel_tol: float = 1e-9,
) -> RobotModel:
    r"""Calibrated DH model of a URDF-form chain (one fixed transform before each joint).

    Parameters
    ----------
    T_joints : array_like, shape (6, 4, 4)
        ``T_joints[i]`` is the pose of joint i+1's frame in the previous joint's (rotated) frame,
        so that :math:`T_{base,flange}(q) = \prod_i T_i R_z(q_i)`, as in ur_calibration's YAML
        (``base`` = the UR controller base, ROS ``base_link_inertia``; flange = ROS ``tool0``).
    nominal : RobotModel or str, optional
        The published table of this robot type (default UR5e); it picks the DH sign choices and
        is the reference of the sanity check.
    source : str, optional
        Where the chain comes from (kept in ``sources``).
    max_offset_mm, max_offset_deg : float, optional
        Largest accepted distance [mm] and rotation [deg] of the zero-pose flange from nominal.
    parallel_tol : float, optional
        Axes whose directions differ by less than this [rad] are treated as parallel (common
        normal through the previous origin); the error this makes is below parallel_tol times the
        arm length.

    Returns
    -------
    RobotModel
        Standard DH table with the same forward kinematics as the chain (checked to 1e-9 m and
        1e-9 rad on 16 joint vectors), ``kind="calibrated"``.

    Raises
    ------
    ValueError
        When the first joint's axis is not the base z axis (no DH table without a base
        transform can describe it), or when the zero-pose flange is far from nominal.

    Examples
    --------
    >>> from labkit.transforms import transform_from_rp, rot_x
    >>> T = np.stack([transform_from_rp(np.eye(3), [0, 0, 0.1625]),
    ...               transform_from_rp(rot_x(np.pi / 2), [0, 0, 0]),
    ...               transform_from_rp(np.eye(3), [-0.425, 0, 0]),
    ...               transform_from_rp(np.eye(3), [-0.3922, 0, 0.1333]),
    ...               transform_from_rp(rot_x(np.pi / 2), [0, -0.0997, 0]),
    ...               transform_from_rp(rot_x(-np.pi / 2), [0, 0.0996, 0])])
    >>> m = model_from_joint_transforms(T)
    >>> float(flange_offset(m, UR5E, q=[0.1, -1.2, 1.1, -0.9, 1.4, 0.2])[0]) < 1e-12
    True
    """
    nom = _nominal_arg(nominal)
    F = check_transforms(check_shape(T_joints, "T_joints", (6, 4, 4)), "T_joints")
    parallel_tol = check_positive(parallel_tol, "parallel_tol")
    J = np.empty((6, 4, 4))
    J[0] = F[0]
    for i in range(1, 6):
        J[i] = J[i - 1] @ F[i]
    if abs(J[0, 2, 2] - 1.0) > 1e-12 or np.hypot(J[0, 0, 3], J[0, 1, 3]) > 1e-9:
        raise ValueError(
            f"T_joints[0]: expected the first joint's axis on the base z axis (rotation about z "
            f"and translation along z only), got axis {J[0, :3, 2].round(9).tolist()} through "
            f"{J[0, :3, 3].round(9).tolist()}; a DH table cannot describe a base offset"
        )
    theta, d, a, alpha = _dh_from_axes(J, nom, parallel_tol)
    m = _calibrated(nom, wrap_angle(theta), d, a, alpha, source)
    # self-check: same forward kinematics as the chain (guards against non-rigid input)
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (16, 6))
    Tc, Tm = _chain_fk(F, q), fk(q, m)
    dp = float(np.abs(Tc[:, :3, 3] - Tm[:, :3, 3]).max())
    dr = float(rotation_angle(Tc[:, :3, :3], Tm[:, :3, :3]).max())
    if dp > 1e-9 or dr > 1e-9:
        raise ValueError(
            f"T_joints: the DH table reproduces the chain only to {dp:.2g} m and "
            f"{dr:.2g} rad; expected rigid joint transforms"
        )
    return _checked_calibrated(m, source, max_offset_mm, max_offset_deg)


def _joint_transforms(xyz_rpy: np.ndarray, convention: str) -> np.ndarray:
    """Joint transforms (6, 4, 4) of ur_calibration's x, y, z, roll, pitch, yaw rows (6, 6)."""
    T = np.zeros((6, 4, 4))
    for i, (x, y, z, r, p, yw) in enumerate(xyz_rpy):
        if convention == "ur_calibration":
            R = rot_x(r) @ rot_y(p) @ rot_z(yw)
        else:
            R = matrix_from_rpy([r, p, yw])
        T[i, :3, :3], T[i, :3, 3], T[i, 3, 3] = R, (x, y, z), 1.0
    return T


def load_calibration(
    path,
    nominal=UR5E,
    *,
    convention: str = "ur_calibration",
    max_offset_mm: float = 10.0,
    max_offset_deg: float = 2.0,
) -> RobotModel:
    """Load a robot's factory calibration (controller ``calibration.conf`` or ur_calibration YAML).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.conf`` file with ``delta_theta, delta_a, delta_d, delta_alpha`` (the controller's
        ``calibration.conf``, section ``[mounting]``) or a YAML file with a ``kinematics`` mapping
        of x, y, z, roll, pitch, yaw per joint (``ur_calibration``'s ``my_robot_calibration.yaml``).
        The form is recognised from the content (:func:`labkit.io.read_factory_calibration`).
        The file is only read.
    nominal : RobotModel or str, optional
        The published table of this robot type (default UR5e).
    convention : {"ur_calibration", "urdf"}, optional
        How YAML angles are composed: ``"ur_calibration"`` (default) is how the tool writes them,
        R = Rx(roll) Ry(pitch) Rz(yaw) (Eigen ``eulerAngles(0, 1, 2)``); ``"urdf"`` is how
        ur_description reads them, R = Rz(yaw) Ry(pitch) Rx(roll). Ignored for ``.conf`` files.
    max_offset_mm, max_offset_deg : float, optional
        Largest accepted distance [mm] and rotation [deg] of the flange from nominal, at every
        one of :data:`N_CHECK_POSES` configurations (the zero pose and a fixed Halton set over
        ±180° per joint); for a ``.conf`` also the bound of each well-defined DH delta.

    Returns
    -------
    RobotModel
        ``kind="calibrated"``, ``nominal`` set, ``sources["calibration"]`` naming the file (and
        the YAML hash). A ``.conf`` gives the nominal table plus the deltas
        (:func:`model_from_dh_deltas`); a YAML file gives the exact DH equivalent of its chain
        (:func:`model_from_joint_transforms`).

    Raises
    ------
    labkit.io.RecordingError
        (a ``ValueError``) naming the file: missing, of neither form, or malformed.
    ValueError
        When the flange is farther from nominal than the limits at any checked configuration
        (the message names the worst; e.g. files written by ur_calibration before its 2024
        atan/atan2 fix, or deltas that cancel at q = 0), or a ``.conf`` delta out of bounds.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> text = "[mounting]\\n" + "".join(f"{k} = [0, 0, 0, 0, 0, 0]\\n" for k in
    ...     ("delta_theta", "delta_a", "delta_d", "delta_alpha"))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = pathlib.Path(tmp) / "calibration.conf"
    ...     _ = p.write_text(text)
    ...     m = load_calibration(p)
    >>> m.kind, float(flange_offset(m)[0])
    ('calibrated', 0.0)
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"path: expected a str or os.PathLike, got {type(path).__name__}")
    if convention not in RPY_CONVENTIONS:
        raise ValueError(f"convention: expected one of {RPY_CONVENTIONS}, got {convention!r}")
    nom = _nominal_arg(nominal)
    c = read_factory_calibration(path)
    name = c.path.name
    limits = {"max_offset_mm": max_offset_mm, "max_offset_deg": max_offset_deg}
    if c.form == "conf":
        status = f", calibration_status {c.status}" if c.status else ""
        src = f"{name} (controller calibration.conf, [{c.section}]{status})"
        return model_from_dh_deltas(**c.deltas, nominal=nom, source=src, **limits)
    src = f"{name} (ur_calibration YAML{', ' + c.hash if c.hash else ''}, {convention} angles)"
    T = _joint_transforms(c.xyz_rpy, convention)
    return model_from_joint_transforms(T, nom, source=src, **limits)
