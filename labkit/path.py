r"""Paths for the arm: the 2020 sine arc, a collision-aware arc search, joint and Cartesian moves.

The sine arc from ``a`` to ``b`` with height ``h`` and plane angle :math:`\varphi` is

.. math:: c(t) = a + \frac{t}{\pi}(b - a) + h \sin t \; u(\varphi), \qquad t \in [0, \pi],

with :math:`u(\varphi)` the hump direction, perpendicular to the chord (:func:`arc_direction`;
:math:`\varphi = 0` humps up). :func:`sine_arc` samples it, :func:`arc_poses` adds slerped
rotations, :func:`distance_to_arc` is the true closest-point distance and
:func:`report_arc_distance` the 2020 code's measure (kept for comparison: it is not a distance).
:func:`search_arc` finds the lowest arc whose clearance (:func:`labkit.collision.clearance`)
exceeds a margin.

:func:`joint_trajectory` (linear or quintic segments within ``model.qd_max``),
:func:`cartesian_line` (straight TCP line) and :func:`trajectory_from_samples` return a
:class:`JointTrajectory`: time stamps, joint velocities, TCP poses, singularity gauges and, with
obstacles, the clearance at every sample. :func:`ik_along_path` solves sampled poses with branch
continuity; :func:`describe_closest` names the closest pair of a clearance result in words.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import collision
from ._checks import (
    as_float_array,
    check_joints,
    check_points,
    check_shape,
    check_transforms,
    check_vectors,
    freeze,
)
from .kinematics import branch, fk, ik, ik_nearest, tcp_transform
from .robots import UR5E, RobotModel, get_model
from .singularity import gauges, singular_tolerances
from .transforms import rotvec_from_matrix, slerp, transform_from_rp

__all__ = [
    "arc_direction",
    "sine_arc",
    "arc_poses",
    "ArcDistance",
    "distance_to_arc",
    "report_arc_distance",
    "ik_along_path",
    "JointTrajectory",
    "trajectory_from_samples",
    "describe_closest",
    "joint_trajectory",
    "cartesian_line",
    "trapezoid_profile",
    "ArcSearch",
    "search_arc",
    "QUINTIC_PEAK",
]

#: Peak of ds/dτ of the quintic rest-to-rest profile s = 10τ³ - 15τ⁴ + 6τ⁵ (at τ = 1/2).
QUINTIC_PEAK = 15.0 / 8.0


def _float(x, name: str, *, minimum=None, strict=False) -> float:
    if isinstance(x, bool | np.bool_):
        raise TypeError(f"{name}: expected a number, got a bool")
    arr = as_float_array(x, name)
    if arr.ndim != 0:
        raise ValueError(f"{name}: expected a scalar, got shape {arr.shape}")
    v = float(arr)
    if not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {v}")
    if minimum is not None and (v < minimum or (strict and v <= minimum)):
        op = ">" if strict else ">="
        raise ValueError(f"{name}: expected a value {op} {minimum:g}, got {v:g}")
    return v


# --------------------------------------------------------------------------------------------
# the sine arc
# --------------------------------------------------------------------------------------------


def _chord(a, b):
    a = check_points(a, "a")
    b = check_points(b, "b")
    d = b - a
    L = np.linalg.norm(d, axis=-1)
    if np.any(L < 1e-9):
        raise ValueError("a, b: expected distinct points (the arc needs a chord), got a == b")
    return a, b, d, L


def arc_direction(a, b, angle=0.0) -> np.ndarray:
    r"""Unit hump direction :math:`u(\varphi)` of the arc from ``a`` to ``b`` ⟂ b - a.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        End points [m].
    angle : array_like, shape (...)
        Plane angle :math:`\varphi` [rad] about the chord; 0 puts the hump up (+z), π down.

    Returns
    -------
    u : ndarray, shape (broadcast(...), 3)

    Notes
    -----
    :math:`u(\varphi) = \cos\varphi\, u_0 + \sin\varphi\, (e \times u_0)`, with :math:`e` the unit
    chord and :math:`u_0` the base z axis made perpendicular to :math:`e` (for a vertical chord
    the base x axis instead, where the 2020 code divided by zero).

    Examples
    --------
    >>> arc_direction([0, 0, 0], [1, 0, 0]).round(12) + 0.0
    array([0., 0., 1.])
    >>> arc_direction([0, 0, 0], [1, 0, 0], np.pi / 2).round(12) + 0.0  # e x u0 = x x z = -y
    array([ 0., -1.,  0.])
    """
    a, b, d, L = _chord(a, b)
    phi = as_float_array(angle, "angle")
    if not np.isfinite(phi).all():
        raise ValueError("angle: expected finite values")
    e = d / L[..., None]
    # u0 = e x (z x e) / |z x e|: the base z axis made perpendicular to e. z x e = (-e_y, e_x, 0)
    # is exact, so u0 is perpendicular to e to rounding even for an almost vertical chord.
    zxe = np.stack([-e[..., 1], e[..., 0], np.zeros_like(e[..., 0])], -1)
    xxe = np.stack([np.zeros_like(e[..., 0]), -e[..., 2], e[..., 1]], -1)  # x x e (fallback)
    nz = np.linalg.norm(zxe, axis=-1, keepdims=True)
    vertical = nz < 1e-6
    w0 = np.where(vertical, xxe, zxe)
    w0 = w0 / np.linalg.norm(w0, axis=-1, keepdims=True)
    u0 = np.cross(e, w0)
    u0 = u0 / np.linalg.norm(u0, axis=-1, keepdims=True)
    w = np.cross(e, u0)
    c, s = np.cos(phi)[..., None], np.sin(phi)[..., None]
    return c * u0 + s * w


def sine_arc(a, b, h, angle=0.0, *, n: int = 50, t=None) -> np.ndarray:
    r"""Points of the 2020 sine arc :math:`c(t) = a + (t/\pi)(b - a) + h \sin t\, u(\varphi)`.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        End points [m].
    h : array_like, shape (...)
        Height [m] (>= 0): the largest distance from the chord, reached at t = π/2.
    angle : array_like, shape (...)
        Plane angle [rad] (:func:`arc_direction`).
    n : int
        Number of samples, t = linspace(0, π, n) (ignored when ``t`` is given).
    t : array_like, shape (m,), optional
        Curve parameters in [0, π].

    Returns
    -------
    points : ndarray, shape (broadcast(...), n, 3)
        ``points[..., 0, :] == a`` and ``points[..., -1, :] == b``.

    Examples
    --------
    >>> p = sine_arc([0, 0, 0], [0.2, 0, 0], 0.05, n=5)
    >>> p[2].round(6) + 0.0
    array([0.1 , 0.  , 0.05])
    >>> sine_arc([0, 0, 0], [1, 0, 0], np.linspace(0, 0.3, 30)[:, None],
    ...          np.linspace(0, 6.2, 63), n=17).shape
    (30, 63, 17, 3)
    """
    a, b, d, L = _chord(a, b)
    hh = as_float_array(h, "h")
    if not np.isfinite(hh).all() or np.any(hh < 0):
        raise ValueError("h: expected finite heights >= 0")
    if t is None:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
            raise ValueError(f"n: expected an integer >= 2, got {n!r}")
        tt = np.linspace(0.0, np.pi, int(n))
    else:
        tt = as_float_array(t, "t")
        if tt.ndim != 1 or not np.isfinite(tt).all() or tt.min() < 0 or tt.max() > np.pi:
            raise ValueError("t: expected a 1-D array of parameters in [0, π]")
    u = arc_direction(a, b, angle)
    batch = np.broadcast_shapes(a.shape[:-1], b.shape[:-1], hh.shape, u.shape[:-1])
    s = tt / np.pi
    pts = (
        a[..., None, :]
        + s[:, None] * d[..., None, :]
        + (hh[..., None, None] * np.sin(tt)[:, None]) * u[..., None, :]
    )
    pts = np.broadcast_to(pts, batch + (tt.size, 3)).copy()
    pts[..., 0, :] = np.broadcast_to(a, batch + (3,)) if tt[0] == 0 else pts[..., 0, :]
    if tt[-1] == np.pi:
        pts[..., -1, :] = np.broadcast_to(b, batch + (3,))
    return pts


def arc_poses(T_start, T_goal, h, angle=0.0, *, n: int = 17, t=None) -> np.ndarray:
    r"""Poses along a sine arc: position :func:`sine_arc`, rotation slerped from start to goal.

    What :func:`search_arc` follows for each candidate: the position moves on the arc from the
    start's to the goal's position, the rotation turns by
    :math:`R(t) = R_0 \exp\big((t/\pi) \log(R_0^T R_1)\big)` (:func:`labkit.transforms.slerp`),
    a rotation at every sample.

    Parameters
    ----------
    T_start, T_goal : array_like, shape (4, 4)
        Start and goal poses (``T_base_tcp``, or ``T_base_flange`` without a TCP).
    h : array_like, shape (...)
        Height [m], >= 0.
    angle : array_like, shape (...)
        Plane angle [rad] (:func:`arc_direction`).
    n : int
        Samples, t = linspace(0, π, n) (ignored when ``t`` is given).
    t : array_like, shape (m,), optional
        Curve parameters in [0, π].

    Returns
    -------
    T : ndarray, shape (broadcast(h, angle), n, 4, 4)

    Examples
    --------
    >>> T0 = fk(np.array([0.0, -1.2, 1.1, -0.9, 1.4, 0.0]))
    >>> T1 = T0.copy(); T1[:3, 3] += [0.0, 0.2, 0.0]
    >>> T = arc_poses(T0, T1, 0.05, n=5)
    >>> T.shape, bool(np.allclose(T[0], T0) and np.allclose(T[-1], T1))
    ((5, 4, 4), True)
    >>> arc_poses(T0, T1, [0.05, 0.1], [[0.0], [3.1]], n=9).shape
    (2, 2, 9, 4, 4)
    """
    T0 = check_transforms(check_shape(T_start, "T_start", (4, 4)), "T_start")
    T1 = check_transforms(check_shape(T_goal, "T_goal", (4, 4)), "T_goal")
    P = sine_arc(T0[:3, 3], T1[:3, 3], h, angle, n=n, t=t)
    tt = np.linspace(0.0, np.pi, P.shape[-2]) if t is None else as_float_array(t, "t")
    return transform_from_rp(slerp(T0[:3, :3], T1[:3, :3], tt / np.pi), P, check=False)


@dataclass(frozen=True, eq=False)
class ArcDistance:
    """Closest point of a sine arc to query points.

    Attributes
    ----------
    distance : ndarray, shape (...)
        Euclidean distance [m] from each query point to the arc.
    t : ndarray, shape (...)
        Curve parameter in [0, π] of the closest point.
    point : ndarray, shape (..., 3)
        The closest point [m].
    """

    distance: np.ndarray
    t: np.ndarray
    point: np.ndarray


def distance_to_arc(p, a, b, h, angle=0.0, *, grid: int = 256) -> ArcDistance:
    r"""True distance from points to the sine arc (closest point on the curve, endpoints included).

    Parameters
    ----------
    p : array_like, shape (..., 3)
        Query points [m].
    a, b, h, angle
        The arc (:func:`sine_arc`), broadcast against ``p``.
    grid : int
        Coarse samples of t before Newton refinement (the squared distance has at most a few
        minima on [0, π]; 256 samples separate them for any practical h / |b - a|).

    Returns
    -------
    ArcDistance

    Notes
    -----
    With :math:`L = |b - a|`, :math:`\alpha = (p - a)\cdot e`, :math:`\beta = (p - a)\cdot u` and
    :math:`\gamma = (p - a)\cdot(e \times u)` the part of :math:`p - a` out of the arc's plane,

    .. math:: |c(t) - p|^2 = (L t/\pi - \alpha)^2 + (h \sin t - \beta)^2 + \gamma^2,

    minimised over :math:`t \in [0, \pi]`: the best of the grid, then safeguarded Newton steps on
    the derivative inside the neighbouring grid cells.

    Examples
    --------
    >>> r = distance_to_arc([0.1, 0.0, 0.08], [0, 0, 0], [0.2, 0, 0], 0.05)
    >>> round(float(r.distance), 12), round(float(r.t), 12)
    (0.03, 1.570796326795)
    """
    pq = check_points(p, "p")
    a, b, d, L = _chord(a, b)
    hh = as_float_array(h, "h")
    if not np.isfinite(hh).all() or np.any(hh < 0):
        raise ValueError("h: expected finite heights >= 0")
    if isinstance(grid, bool) or not isinstance(grid, int | np.integer) or grid < 8:
        raise ValueError(f"grid: expected an integer >= 8, got {grid!r}")
    u = arc_direction(a, b, angle)
    e = d / L[..., None]
    w = pq - a
    alpha = np.sum(w * e, -1)
    beta = np.sum(w * u, -1)
    gamma2 = np.sum(w * np.cross(e, u), -1) ** 2  # out of the arc's plane (no cancellation)
    Lb, hb, al, be, g2 = np.broadcast_arrays(L, hh, alpha, beta, gamma2)
    k = Lb / np.pi

    def f(t):
        return (k * t - al) ** 2 + (hb * np.sin(t) - be) ** 2

    def df(t):
        return 2 * k * (k * t - al) + 2 * hb * np.cos(t) * (hb * np.sin(t) - be)

    def d2f(t):
        return 2 * k**2 + 2 * hb**2 * np.cos(2 * t) + 2 * hb * be * np.sin(t)

    tg = np.linspace(0.0, np.pi, int(grid))
    vals = f(tg.reshape((-1,) + (1,) * Lb.ndim))  # (grid, ...)
    i = np.argmin(vals, axis=0)
    step = tg[1] - tg[0]
    lo = np.maximum(tg[i] - step, 0.0)
    hi = np.minimum(tg[i] + step, np.pi)
    t = tg[i].astype(np.float64)
    for _ in range(30):
        g, h2 = df(t), d2f(t)
        newton = t - g / np.where(h2 > 0, h2, np.inf)
        ok = (h2 > 0) & (newton > lo) & (newton < hi)
        # keep a bracket on the derivative's sign where it has one; else bisect towards descent
        lo = np.where(g < 0, t, lo)
        hi = np.where(g > 0, t, hi)
        t = np.where(ok, newton, 0.5 * (lo + hi))
    # the endpoints are candidates too (a minimum of the distance may sit on them)
    cands = np.stack([t, np.zeros_like(t), np.full_like(t, np.pi)])
    fv = f(cands)
    j = np.argmin(fv, axis=0)
    t = np.take_along_axis(cands, j[None], 0)[0]
    dist = np.sqrt(np.maximum(np.take_along_axis(fv, j[None], 0)[0], 0.0) + g2)
    pt = a + (t / np.pi)[..., None] * d + (hb * np.sin(t))[..., None] * u
    freeze(dist, t, pt)
    return ArcDistance(distance=dist, t=t, point=pt)


def report_arc_distance(p, a, b, h, *, n: int = 50, return_point: bool = False):
    r"""The 2020 code's "distance" from 2-D points to its sine curve, kept as it was defined.

    Kept for teaching and comparison, like :func:`labkit.collision.report_segment_sphere`: it is
    not a distance (it adds a ratio to a length), so compare it with :func:`distance_to_arc`.

    Parameters
    ----------
    p : array_like, shape (..., 2)
        Query points (x, y), in the unit of ``a`` and ``b``.
    a, b : array_like, shape (2,)
        End points of the curve.
    h : float
        Height of the curve (>= 0).
    n : int
        Samples of the curve, >= 2 (the 2020 ``path_v1`` used ``5 |b - a|`` with lengths in mm).
    return_point : bool
        Also return the 2020 code's "point of intersection" :math:`l`.

    Returns
    -------
    measure : ndarray, shape (...)
        :math:`|q - l|`; NaN where no sample cell holds the point's x (every point when
        :math:`b_x < a_x`: the construction assumes x increasing from a to b).
    point : ndarray, shape (..., 2)
        :math:`l` (only with ``return_point``).

    Notes
    -----
    As the 2020 write-up and its ``Path Planning/path_v1.py`` define it: sample :math:`C_k` from
    :math:`a_x` to :math:`b_x`, :math:`t_k` from 0 to π and
    :math:`B_k` from :math:`a_y` to :math:`b_y` (n values each, evenly), curve points
    :math:`c_k = (C_k,\ h \sin t_k + B_k)`. For a query :math:`q` in the first cell with
    :math:`C_k \le q_x \le C_{k+1}`:

    .. math:: \rho = |(C_k, B_k) - q|, \quad v = c_{k+1} - c_k, \quad
              l = c_k + \left(\frac{\rho}{|v|} + \rho\right) v, \quad \text{measure} = |q - l|

    with :math:`l = b` when :math:`q = b` exactly. The step :math:`\rho/|v| + \rho` is a
    dimensionless ratio plus a length, multiplied by a vector that is not a unit vector.

    Examples
    --------
    >>> m = report_arc_distance([[8.0, 0.0], [-1.0, 0.0]], [0, 0], [15, 0], 50.0, n=75)
    >>> m.round(2)                                  # the true distance of (8, 0) is 6.97
    array([49.73,   nan])
    """
    q = check_vectors(p, "p", 2)
    a2, b2 = check_shape(a, "a", (2,)), check_shape(b, "b", (2,))
    hh = _float(h, "h", minimum=0.0)
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise ValueError(f"n: expected an integer >= 2, got {n!r}")
    if not isinstance(return_point, bool | np.bool_):
        raise TypeError(f"return_point: expected a bool, got {type(return_point).__name__}")
    C = np.linspace(a2[0], b2[0], int(n))
    B = np.linspace(a2[1], b2[1], int(n))
    y = hh * np.sin(np.linspace(0.0, np.pi, int(n))) + B
    qx, qy = q[..., 0], q[..., 1]
    inside = (C[:-1] <= qx[..., None]) & (C[1:] >= qx[..., None])  # (..., n - 1)
    found = inside.any(axis=-1)
    k = np.argmax(inside, axis=-1)
    rho = np.hypot(C[k] - qx, B[k] - qy)
    vx, vy = C[k + 1] - C[k], y[k + 1] - y[k]
    seg = np.hypot(vx, vy)
    with np.errstate(divide="ignore", invalid="ignore"):
        step = rho / seg + rho
    lx, ly = C[k] + step * vx, y[k] + step * vy
    at_b = (qx == b2[0]) & (qy == b2[1])
    lx, ly = np.where(at_b, b2[0], lx), np.where(at_b, b2[1], ly)
    point = np.stack([np.where(found, lx, np.nan), np.where(found, ly, np.nan)], axis=-1)
    measure = np.hypot(qx - point[..., 0], qy - point[..., 1])
    freeze(measure, point)
    return (measure, point) if return_point else measure


# --------------------------------------------------------------------------------------------
# IK along a path
# --------------------------------------------------------------------------------------------


#: |sin q5| of the predicted sample below which ik_along_path solves it again from the prediction
_PATH_NEAR_NOM = 1e-4  # nominal tables: where q6_ref can matter (kinematics._blend_q6)
_PATH_NEAR_CAL = 0.3  # calibrated tables: also where the branch seeds can miss (Newton)


def _nearest_representatives(Q, q_ref, m: RobotModel):
    """Shift each joint of Q by 2πk to lie nearest q_ref inside the limits; NaN if none is."""
    two = 2.0 * np.pi
    c = Q + two * np.round((q_ref - Q) / two)
    c = np.where(c > m.q_max, c - two, c)
    c = np.where(c < m.q_min, c + two, c)
    ok = (c >= m.q_min - 1e-12) & (c <= m.q_max + 1e-12)
    return np.where(ok, c, np.nan)


def ik_along_path(T, q_start, model: RobotModel | str = UR5E, *, tcp=None) -> np.ndarray:
    r"""Joints along a sampled pose path, each sample the IK solution nearest the previous one.

    One batched :func:`labkit.kinematics.ik` call solves every pose; the walk along the path then
    picks, sample by sample, the valid slot (with ±2π shifts inside the joint limits) nearest the
    joints predicted from the previous two samples (linear extrapolation; the previous sample
    after a step of more than 0.5 rad). Samples whose prediction is near the wrist singularity
    (|sin q5| < 1e-4, or < 0.3 on a calibrated table) are solved again by
    :func:`labkit.kinematics.ik_nearest` from the prediction (q6_ref from it, and Newton from it
    on a calibrated table), so a smooth joint path through q5 = 0 is followed, the q4/q6 split
    included. A path that passes another singularity may change branch there, which shows as a
    joint step (check it).

    Parameters
    ----------
    T : array_like, shape (..., n, 4, 4)
        Poses ``T_base_flange`` (or ``T_base_tcp`` with ``tcp``) along each path.
    q_start : array_like, shape (..., 6)
        Joints the path starts from [rad] (the first sample is solved nearest to them).
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional

    Returns
    -------
    q : ndarray, shape (..., n, 6)
        NaN from the first unreachable sample on (continuity is lost there).

    Examples
    --------
    >>> q0 = np.array([0.1, -1.2, 1.1, -0.9, 1.4, 0.2])
    >>> qs = q0 + np.linspace(0, 0.3, 5)[:, None]
    >>> bool(np.allclose(ik_along_path(fk(qs), q0), qs))
    True
    """
    m = get_model(model)
    Ta = check_transforms(T, "T")
    if Ta.ndim < 3:
        raise ValueError(f"T: expected shape (..., n, 4, 4), got {Ta.shape}")
    qs = check_joints(q_start, "q_start")
    batch = np.broadcast_shapes(Ta.shape[:-3], qs.shape[:-1])
    n = Ta.shape[-3]
    Ta = np.broadcast_to(Ta, batch + (n, 4, 4))
    q_prev = np.broadcast_to(qs, batch + (6,)).reshape(-1, 6)
    q6r = np.broadcast_to(q_prev[:, 5].reshape(batch + (1,)), batch + (n,))
    res = ik(Ta, m, tcp=tcp, q6_ref=q6r)
    Q = res.q.reshape((-1, n, 8, 6))
    V = res.valid.reshape((-1, n, 8))
    Tk_all = Ta.reshape((-1, n, 4, 4))
    near_h = _PATH_NEAR_NOM if m.ur_structure else _PATH_NEAR_CAL
    out = np.empty((Q.shape[0], n, 6))
    q_prev2 = q_prev.copy()
    for k in range(n):
        # the sample predicted from the last two (a smooth path continues); q_prev after a jump
        step = q_prev - q_prev2
        lin = np.isfinite(step).all(-1) & (np.abs(step).max(-1) < 0.5)
        pred = np.where(lin[:, None], q_prev + step, q_prev)
        Qk, Vk = Q[:, k], V[:, k]
        # near the wrist singularity the answer depends on q6_ref (q6 is free at it) and, on a
        # calibrated table, on the Newton seed: solve those samples again from the prediction
        redo = ~Vk.any(-1) | (np.abs(np.sin(pred[:, 4] + m.theta_offset[4])) < near_h)
        redo &= np.isfinite(pred).all(-1)
        c = _nearest_representatives(Qk, pred[:, None, :], m)
        ok = Vk & ~np.isnan(c).any(-1)
        dist = np.where(ok, np.sum((c - pred[:, None, :]) ** 2, -1), np.inf)
        best = np.argmin(dist, -1)
        q_k = np.take_along_axis(c, best[:, None, None], 1)[:, 0]
        q_k[~np.isfinite(np.min(dist, -1))] = np.nan
        if redo.any():  # ik_nearest: q6_ref from the prediction, and Newton from it if calibrated
            r = np.nonzero(redo)[0]
            q_k[r] = ik_nearest(Tk_all[r, k], pred[r], m, tcp=tcp, on_fail="nan")
        out[:, k] = q_k
        q_prev2, q_prev = q_prev, q_k
    return out.reshape(batch + (n, 6))


# --------------------------------------------------------------------------------------------
# trajectories
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """A time-stamped joint trajectory with what happens along it (all arrays read-only).

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time stamps [s], increasing from 0.
    q : ndarray, shape (n, 6)
        Joints [rad].
    qd : ndarray, shape (n, 6)
        Joint velocities [rad/s] (exact for :func:`joint_trajectory`, central differences
        otherwise).
    T_tcp : ndarray, shape (n, 4, 4)
        TCP (or flange) poses in the base frame.
    gauges : ndarray, shape (n, 3)
        Singularity gauges (sin q3, sin q5, shoulder [m]) of :func:`labkit.singularity.gauges`.
    singular : ndarray of bool, shape (n,)
        Some ``|gauge|`` within ``singular_tol``.
    singular_tol : tuple of 3 float
    branch : ndarray of int, shape (n,)
        IK slot of each sample (:func:`labkit.kinematics.branch`).
    speed_ratio : ndarray, shape (n,)
        max over joints of ``|qd| / model.qd_max``; <= 1 within the speed limits.
    clearance : ndarray, shape (n,) or None
        Smallest distance [m] between the arm's capsules (links and tool) and the obstacles at
        each sample, when obstacles were given (:func:`labkit.collision.clearance`); <= 0 is a
        collision.
    self_clearance : ndarray, shape (n,) or None
        Smallest distance [m] between non-adjacent capsules of the arm; <= 0 is a collision.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    T_tcp: np.ndarray
    gauges: np.ndarray
    singular: np.ndarray
    singular_tol: tuple
    branch: np.ndarray
    speed_ratio: np.ndarray
    clearance: np.ndarray | None = None
    self_clearance: np.ndarray | None = None

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    @property
    def max_step(self) -> float:
        """Largest joint change between consecutive samples [rad]."""
        return float(np.abs(np.diff(self.q, axis=0)).max()) if len(self.t) > 1 else 0.0

    @property
    def branch_changes(self) -> np.ndarray:
        """Sample indices where the IK branch differs from the previous sample's."""
        return np.flatnonzero(np.diff(self.branch) != 0) + 1

    @property
    def collision(self) -> np.ndarray | None:
        """``clearance <= 0`` or ``self_clearance <= 0`` per sample (None without obstacles)."""
        if self.clearance is None:
            return None
        return (self.clearance <= 0) | (self.self_clearance <= 0)

    def with_clearance(self, clearance, self_clearance) -> JointTrajectory:
        """A copy that carries the given clearances (e.g. computed with a TCP that changes).

        Parameters
        ----------
        clearance, self_clearance : array_like, shape (n,)
            Smallest obstacle and self clearance [m] at each sample.

        Returns
        -------
        JointTrajectory

        Examples
        --------
        >>> tr = trajectory_from_samples([0, 1], np.zeros((2, 6)) + [0, -1.2, 1.1, -0.9, 1.4, 0])
        >>> tr.with_clearance([0.1, -0.01], [0.2, 0.2]).collision.tolist()
        [False, True]
        """
        n = self.t.shape
        cl = check_shape(clearance, "clearance", n, finite=False)
        sc = check_shape(self_clearance, "self_clearance", n, finite=False)
        return replace(self, clearance=freeze(cl.copy()), self_clearance=freeze(sc.copy()))


def _trajectory(t, q, T_tcp, m: RobotModel, tol, qd=None, clearance=None) -> JointTrajectory:
    t = np.array(t, dtype=np.float64)
    q = np.array(q, dtype=np.float64)
    if qd is None:
        qd = np.gradient(q, t, axis=0) if len(t) > 1 else np.zeros_like(q)
    qd = np.array(qd, dtype=np.float64)
    g = gauges(q, m).stack()
    sing = np.any(np.abs(g) <= np.asarray(tol), axis=-1)
    br = branch(q, m)
    ratio = np.max(np.abs(qd) / m.qd_max, axis=-1)
    T_tcp = np.array(T_tcp, dtype=np.float64)
    cl = None if clearance is None else np.array(clearance, dtype=np.float64)
    freeze(t, q, qd, T_tcp, g, sing, br, ratio, cl)
    return JointTrajectory(
        t=t,
        q=q,
        qd=qd,
        T_tcp=T_tcp,
        gauges=g,
        singular=sing,
        singular_tol=tuple(tol),
        branch=br,
        speed_ratio=ratio,
        clearance=cl,
    )


def _obstacle_name(obstacles, k: int) -> str:
    return f"{type(obstacles[k]).__name__} obstacles[{k}]"


def describe_closest(res, k, obstacles, which: str = "auto") -> str:
    """Which pair is closest at configuration ``k`` of a clearance result, in words.

    Parameters
    ----------
    res : labkit.collision.Clearance
        A :func:`labkit.collision.clearance` result, any batch shape.
    k : int
        Flat index of the configuration (into ``res.min_distance.ravel()``).
    obstacles : sequence of labkit.collision.Obstacle
        The obstacles ``res`` was computed for (their types name them).
    which : {"auto", "obstacle", "self"}
        The closest obstacle pair, the closest self-collision pair, or whichever is closer.

    Returns
    -------
    text : str
        E.g. ``"wrist_3 to Needle obstacles[0]"`` or ``"self-collision pair base-wrist_1"``.

    Examples
    --------
    >>> from labkit.collision import Needle, clearance
    >>> needle = [Needle([-0.3, -0.14, 0.6], [-0.3, -0.14, 0.0], 0.002)]
    >>> describe_closest(clearance(np.zeros(6), needle), 0, needle, "obstacle")
    'upper_arm to Needle obstacles[0]'
    """
    if which not in ("auto", "obstacle", "self"):
        raise ValueError(f"which: expected 'auto', 'obstacle' or 'self', got {which!r}")
    d = np.asarray(res.min_distance).reshape(-1)
    ds = np.asarray(res.min_self_distance).reshape(-1)
    names = res.link_names
    if which == "self" or (which == "auto" and ds[k] < d[k]):
        i, j = res.self_pairs[int(np.asarray(res.closest_self_pair).reshape(-1)[k])]
        return f"self-collision pair {names[i]}-{names[j]}"
    link = names[int(np.asarray(res.closest_link).reshape(-1)[k])]
    obs = int(np.asarray(res.closest_obstacle).reshape(-1)[k])
    return f"{link} to {_obstacle_name(obstacles, obs)}"


def _annotate_clearance(traj, q, obstacles, m, Ttcp, allow):
    if obstacles is None:
        return traj
    res = collision.clearance(q, list(obstacles), m, tcp=Ttcp, allow=allow)
    return traj.with_clearance(res.min_distance, res.min_self_distance)


def trajectory_from_samples(
    t,
    q,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    obstacles=None,
    allow=(),
    singular_tol=None,
    T_tcp=None,
) -> JointTrajectory:
    """Annotate sampled joints with velocities, TCP poses, singularity gauges and clearance.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times [s].
    q : array_like, shape (n, 6)
        Joints [rad].
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional
    obstacles : sequence of labkit.collision.Obstacle, optional
        Obstacles for :func:`labkit.collision.clearance` (needles, the patient plane or table,
        boxes); the trajectory then carries ``clearance`` and ``self_clearance``.
    allow : sequence of (link, obstacle index), optional
        Pairs :func:`labkit.collision.clearance` ignores (e.g. the base on its mounting plane).
    singular_tol : tuple of 3 float, optional
        (|sin q3|, |sin q5|, shoulder [m]); default the tolerances of :mod:`labkit.singularity`
        (:func:`labkit.singularity.singular_tolerances`).
    T_tcp : array_like, shape (n, 4, 4), optional
        TCP poses to record instead of ``fk(q, model, tcp=tcp)``, e.g. when the TCP changes along
        the samples (a program's ``set_tcp``). Clearance still uses ``tcp`` for the tool capsule.

    Returns
    -------
    JointTrajectory

    Examples
    --------
    >>> tr = trajectory_from_samples([0, 1, 2], np.zeros((3, 6)) + [0, -1.2, 1.1, -0.9, 1.4, 0])
    >>> tr.duration, tr.max_step, bool(tr.singular.any())
    (2.0, 0.0, False)
    """
    m = get_model(model)
    tt = as_float_array(t, "t")
    qa = check_joints(q, "q")
    if tt.ndim != 1 or qa.shape != (tt.size, 6) or tt.size < 1:
        raise ValueError(f"t, q: expected shapes (n,) and (n, 6), got {tt.shape} and {qa.shape}")
    if not np.isfinite(tt).all() or np.any(np.diff(tt) <= 0):
        raise ValueError("t: expected finite, strictly increasing times")
    tol = singular_tolerances(singular_tol)
    Ttcp = tcp_transform(tcp)
    if T_tcp is None:
        T = fk(qa, m, tcp=Ttcp)
    else:
        T = check_transforms(check_shape(T_tcp, "T_tcp", (tt.size, 4, 4)), "T_tcp")
    traj = _trajectory(tt, qa, T, m, tol)
    return _annotate_clearance(traj, qa, obstacles, m, Ttcp, allow)


def joint_trajectory(
    q_waypoints,
    model: RobotModel | str = UR5E,
    *,
    profile: str = "quintic",
    dt: float = 0.01,
    durations=None,
    speed_scale: float = 1.0,
    tcp=None,
    obstacles=None,
    allow=(),
    singular_tol=None,
) -> JointTrajectory:
    r"""Time-stamped joint-space path through waypoints, rest to rest on every segment.

    Each segment :math:`q_k \to q_{k+1}` follows :math:`q = q_k + s(\tau)\,\Delta q_k`,
    :math:`\tau = (t - t_k)/T_k`, with :math:`s = \tau` (``"linear"``, constant speed) or
    :math:`s = 10\tau^3 - 15\tau^4 + 6\tau^5` (``"quintic"``: zero speed and acceleration at both
    ends, peak :math:`\dot s = 15/(8 T_k)`). Without ``durations`` each :math:`T_k` is the shortest
    for which no joint exceeds ``speed_scale * model.qd_max``:

    .. math:: T_k = \max_j \frac{c\, |\Delta q_{kj}|}{\text{speed\_scale}\; \dot q_{\max,j}},
              \qquad c = 1 \text{ (linear)},\ 15/8 \text{ (quintic)}.

    Parameters
    ----------
    q_waypoints : array_like, shape (n, 6)
        Waypoints [rad], n >= 2 (repeated waypoints are skipped).
    model : RobotModel or str, optional
    profile : {"quintic", "linear"}
    dt : float
        Largest sample spacing [s]; every waypoint is also a sample.
    durations : array_like, shape (n - 1,), optional
        Segment durations [s]; ValueError when one would exceed a speed limit.
    speed_scale : float
        Fraction (0, 1] of the joint speed limits to use.
    tcp, obstacles, allow, singular_tol
        As in :func:`trajectory_from_samples`.

    Returns
    -------
    JointTrajectory
        Samples at most ``dt`` apart, through every (distinct) waypoint.

    Examples
    --------
    >>> q0 = np.array([0.0, -1.2, 1.1, -0.9, 1.4, 0.0])
    >>> tr = joint_trajectory([q0, q0 + [np.pi, 0, 0, 0, 0, 0]])
    >>> round(tr.duration, 6)  # 15/8 * π / π(rad/s)
    1.875
    >>> bool(tr.speed_ratio.max() <= 1 + 1e-12)
    True
    """
    m = get_model(model)
    W = check_joints(q_waypoints, "q_waypoints")
    if W.ndim != 2 or W.shape[0] < 2:
        raise ValueError(f"q_waypoints: expected shape (n, 6) with n >= 2, got {W.shape}")
    if profile not in ("quintic", "linear"):
        raise ValueError(f"profile: expected 'quintic' or 'linear', got {profile!r}")
    dt = _float(dt, "dt", minimum=0.0, strict=True)
    speed_scale = _float(speed_scale, "speed_scale", minimum=0.0, strict=True)
    if speed_scale > 1:
        raise ValueError(f"speed_scale: expected a value in (0, 1], got {speed_scale:g}")
    out = (W < m.q_min) | (W > m.q_max)
    if out.any():
        k, j = np.argwhere(out)[0]
        raise ValueError(
            f"q_waypoints: waypoint {k} joint {j + 1} = {W[k, j]:.4f} rad is outside "
            f"[{m.q_min[j]:.4f}, {m.q_max[j]:.4f}]"
        )
    c = QUINTIC_PEAK if profile == "quintic" else 1.0
    dQ = np.diff(W, axis=0)
    need = np.max(c * np.abs(dQ) / (speed_scale * m.qd_max), axis=-1)
    if durations is None:
        Tk = need
    else:
        Tk = as_float_array(durations, "durations")
        if Tk.shape != (W.shape[0] - 1,) or not np.isfinite(Tk).all() or np.any(Tk < 0):
            raise ValueError(
                f"durations: expected {W.shape[0] - 1} finite values >= 0, got shape {Tk.shape}"
            )
        short = Tk < need * (1 - 1e-12)
        if short.any():
            k = int(np.argmax(short))
            j = int(np.argmax(c * np.abs(dQ[k]) / m.qd_max))
            raise ValueError(
                f"durations: segment {k} in {Tk[k]:g} s needs joint {j + 1} at "
                f"{c * abs(dQ[k, j]) / max(Tk[k], 1e-300):.3f} rad/s, above "
                f"{speed_scale * m.qd_max[j]:.3f} rad/s; use at least {need[k]:.4f} s"
            )
    keep = Tk > 0
    if not keep.any():
        raise ValueError("q_waypoints: every waypoint is the same; nothing to move")
    if np.any(~keep & (np.abs(dQ).max(-1) > 0)):
        k = int(np.argmax(~keep & (np.abs(dQ).max(-1) > 0)))
        raise ValueError(f"durations: segment {k} moves but has duration 0")
    q0, dQ, Tk = W[:-1][keep], dQ[keep], Tk[keep]
    knots = np.concatenate([[0.0], np.cumsum(Tk)])
    total = float(knots[-1])
    grid = np.linspace(0.0, total, max(2, int(math.ceil(total / dt - 1e-9)) + 1))
    t = np.unique(np.concatenate([grid, knots]))
    t = t[np.concatenate([[True], np.diff(t) > 1e-12 * max(total, 1.0)])]
    t[-1] = total
    seg = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(Tk) - 1)
    tau = np.clip((t - knots[seg]) / Tk[seg], 0.0, 1.0)
    if profile == "quintic":
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        sd = 30 * tau**2 * (1 - tau) ** 2 / Tk[seg]
    else:
        s, sd = tau, 1.0 / Tk[seg]
    q = q0[seg] + s[:, None] * dQ[seg]
    qd = sd[:, None] * dQ[seg]
    if profile == "quintic":
        qd[-1] = 0.0
    Ttcp = tcp_transform(tcp)
    traj = _trajectory(t, q, fk(q, m, tcp=Ttcp), m, singular_tolerances(singular_tol), qd=qd)
    return _annotate_clearance(traj, q, obstacles, m, Ttcp, allow)


def trapezoid_profile(dist: float, v: float, a: float, *, duration: float | None = None):
    r"""Duration and progress of a symmetric trapezoidal (or triangular) speed profile.

    Used for straight TCP lines (:func:`cartesian_line`) and for every move of a URScript dry
    run (:func:`labkit.urscript.dry_run`), as the controller times them.

    Parameters
    ----------
    dist : float
        Path length [m] (or angle [rad]), >= 0.
    v, a : float
        Peak speed and acceleration, > 0, in the units of ``dist`` per s and per s².
    duration : float, optional
        Stretch the profile to this duration [s] (a move's ``t``): the same acceleration with a
        lower peak speed, or, when even a triangle at ``a`` cannot cover ``dist`` in time, a
        triangle with a larger acceleration. Default: as fast as ``v`` and ``a`` allow.

    Returns
    -------
    T : float
        Duration [s] (0 for ``dist = 0`` without ``duration``).
    frac : callable
        ``frac(t)``: the fraction of ``dist`` covered at times ``t`` [s], array_like -> ndarray
        in [0, 1] (all ones when there is nothing to cover).

    Notes
    -----
    With acceleration :math:`a`, peak speed :math:`v_p` and ramp time :math:`t_a = v_p / a`:

    .. math:: s(t) = \begin{cases} a t^2 / 2 & t < t_a \\
              a t_a^2 / 2 + v_p (t - t_a) & t \le T - t_a \\
              d - a (T - t)^2 / 2 & \text{else} \end{cases}

    Speed-limited: :math:`T = d / v + v / a` when :math:`d \ge v^2 / a`, else the triangle
    :math:`T = 2 \sqrt{d / a}`. With a duration: :math:`v_p` solves
    :math:`v_p^2 / a - v_p T + d = 0`.

    Examples
    --------
    >>> T, frac = trapezoid_profile(0.5, 0.25, 1.2)
    >>> round(T, 4), frac([0.0, T / 2, T]).round(3).tolist()
    (2.2083, [0.0, 0.5, 1.0])
    >>> T, frac = trapezoid_profile(0.5, 0.25, 1.2, duration=4.0)
    >>> T, round(float(frac(2.0)), 3)
    (4.0, 0.5)
    """
    if duration is None:
        if dist <= 0:
            return 0.0, lambda t: np.ones_like(t)
        if dist >= v * v / a:
            T, vp = dist / v + v / a, v
        else:
            T = 2.0 * math.sqrt(dist / a)
            vp = a * T / 2
        acc = a
    else:
        T = duration
        if dist <= 0 or T <= 0:
            return T, lambda t: np.ones_like(t)
        # peak speed that covers dist in T with acceleration a: vp^2/a - vp T + dist = 0
        disc = (a * T) ** 2 - 4 * a * dist
        vp = (a * T - math.sqrt(disc)) / 2 if disc >= 0 else 2 * dist / T
        acc = a if disc >= 0 else 4 * dist / T**2
        vp = min(vp, 2 * dist / T) if disc >= 0 else vp
    ta = vp / acc

    def frac(t):
        t = np.clip(t, 0.0, T)
        s = np.where(
            t < ta,
            0.5 * acc * t**2,
            np.where(
                t <= T - ta, 0.5 * acc * ta**2 + vp * (t - ta), dist - 0.5 * acc * (T - t) ** 2
            ),
        )
        return np.clip(s / dist, 0.0, 1.0)

    return T, frac


def cartesian_line(
    q_start,
    T_goal,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    v: float = 0.25,
    a: float = 1.2,
    dt: float = 0.01,
    retime: bool = True,
    obstacles=None,
    allow=(),
    singular_tol=None,
) -> JointTrajectory:
    r"""Straight TCP line from where the arm is to ``T_goal``, rotation by slerp, joints by IK.

    The position moves along the segment with a trapezoidal speed profile (tool speed ``v``,
    acceleration ``a``, like ``movel``); the rotation is :math:`R_0 \exp(s \log(R_0^T R_1))`
    (:func:`labkit.transforms.slerp`, a rotation at every sample, never an average of matrices).
    A pure rotation uses the same numbers as [rad/s] and [rad/s²]. Joints follow by
    :func:`ik_along_path` from ``q_start``. With ``retime`` the time axis is stretched uniformly
    when a joint would exceed ``model.qd_max`` (near a singularity).

    Parameters
    ----------
    q_start : array_like, shape (6,)
        Joints at the start of the line [rad]; the IK keeps their branch.
    T_goal : array_like, shape (4, 4)
        Goal ``T_base_tcp`` (``T_base_flange`` without ``tcp``).
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional
    v, a : float
        Tool speed [m/s] and acceleration [m/s²] (the ``movel`` defaults).
    dt : float
        Sample spacing [s].
    retime : bool
    obstacles, allow, singular_tol
        As in :func:`trajectory_from_samples`.

    Returns
    -------
    JointTrajectory
        Check ``branch_changes``, ``max_step`` and ``singular`` before using it.

    Raises
    ------
    ValueError
        When the line leaves the reachable workspace (the message says where).

    Examples
    --------
    >>> q0 = np.array([0.0, -1.2, 1.1, -0.9, 1.4, 0.0])
    >>> T1 = fk(q0); T1[:3, 3] += [0.0, 0.1, 0.0]
    >>> tr = cartesian_line(q0, T1, v=0.1)
    >>> bool(np.allclose(tr.T_tcp[-1], T1)), len(tr.branch_changes)
    (True, 0)
    """
    m = get_model(model)
    q0 = check_shape(q_start, "q_start", (6,))
    T1 = check_transforms(check_shape(T_goal, "T_goal", (4, 4)), "T_goal")
    v = _float(v, "v", minimum=0.0, strict=True)
    a = _float(a, "a", minimum=0.0, strict=True)
    dt = _float(dt, "dt", minimum=0.0, strict=True)
    Ttcp = tcp_transform(tcp)
    T0 = fk(q0, m, tcp=Ttcp)
    p0, p1 = T0[:3, 3], T1[:3, 3]
    length = float(np.linalg.norm(p1 - p0))
    rot = float(np.linalg.norm(rotvec_from_matrix(T0[:3, :3].T @ T1[:3, :3])))
    dist = length if length > 1e-9 else rot
    T, frac = trapezoid_profile(dist, v, a)
    if T <= 0:
        raise ValueError("T_goal: equals the start pose; nothing to move")
    t = np.linspace(0.0, T, max(2, int(math.ceil(T / dt - 1e-9)) + 1))
    s = frac(t)
    P = transform_from_rp(
        slerp(T0[:3, :3], T1[:3, :3], s), p0 + s[:, None] * (p1 - p0), check=False
    )
    P[-1] = T1
    q = ik_along_path(P, q0, m, tcp=Ttcp)
    q[0] = q0
    bad = np.isnan(q).any(-1)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(
            f"T_goal: the straight line leaves the reachable workspace at s = "
            f"{s[k]:.3f} (TCP {np.round(P[k, :3, 3], 4).tolist()} m); choose a "
            "nearer goal or go around with joint moves"
        )
    tol = singular_tolerances(singular_tol)
    traj = _trajectory(t, q, fk(q, m, tcp=Ttcp), m, tol)
    if retime and traj.speed_ratio.max() > 1:
        t = t * float(traj.speed_ratio.max()) * (1 + 1e-9)
        traj = _trajectory(t, q, traj.T_tcp, m, tol)
    return _annotate_clearance(traj, q, obstacles, m, Ttcp, allow)


# --------------------------------------------------------------------------------------------
# collision-aware arc search
# --------------------------------------------------------------------------------------------

#: Status codes of :attr:`ArcSearch.grid_status`.
ARC_STATUS = ("free", "obstacle", "self", "unreachable", "jump", "not_evaluated", "dense_failed")
_FREE, _OBST, _SELF, _UNREACH, _JUMP, _NOT_EVAL, _DENSE = range(len(ARC_STATUS))

#: Default heights [m]: 10, 20, ... 300 mm, the 2020 ``PathPlanner`` loop (h = ICD + 10, + 20, ...
#: up to its threshold WST = 300 mm).
DEFAULT_HEIGHTS = freeze(np.arange(1, 31) * 0.01)
#: Default plane angles [rad]: 0, 0.1, ... 6.2, the 2020 planner's 63 tries in 0.1-rad steps
#: around the chord, with the unrotated plane first.
DEFAULT_ANGLES = freeze(np.arange(63) * 0.1)

__all__ += ["ARC_STATUS", "DEFAULT_HEIGHTS", "DEFAULT_ANGLES"]


@dataclass(frozen=True, eq=False)
class ArcSearch:
    """Result of :func:`search_arc` (arrays read-only).

    Attributes
    ----------
    found : bool
        A collision-free arc with the clearance margin exists among the candidates.
    height, angle : float
        The chosen arc (NaN when none): the lowest such height, and at that height the plane
        angle with the largest clearance.
    clearance, self_clearance : float
        Smallest clearance [m] of the chosen arc to the obstacles and between the arm's own
        capsules, over the densely sampled arc (when not found: of the best candidate screened).
    t : ndarray, shape (n,) or None
        Curve parameters of the dense samples of the chosen arc.
    points : ndarray, shape (n, 3) or None
        TCP positions [m].
    q : ndarray, shape (n, 6) or None
        Joints [rad] (IK with branch continuity from ``q_start``). Time them with
        ``joint_trajectory(res.q, profile="linear")`` or turn them into a blended program with
        :func:`labkit.urscript.movej_program`.
    T_tcp : ndarray, shape (n, 4, 4) or None
        TCP poses (rotation by slerp from the start to the goal orientation).
    heights, angles : ndarray
        The candidate grid.
    grid_clearance, grid_self_clearance : ndarray, shape (n_heights, n_angles)
        Smallest clearance [m] found for each candidate by the screen (over all its samples when
        the candidate passed or with ``exhaustive``; else up to the sample that rejected it, an
        upper bound); for ``dense_failed`` the dense check's value; NaN where not evaluated.
    grid_status : ndarray of int, shape (n_heights, n_angles)
        Index into :data:`ARC_STATUS`: ``free`` (passed), ``obstacle`` / ``self`` (clearance
        below the margin), ``unreachable`` (a sample has no IK solution), ``jump`` (a joint step
        larger than ``max_step``: a branch flip), ``not_evaluated`` (the search stopped before it)
        or ``dense_failed`` (passed the screen, failed the dense check).
    grid_blocker : ndarray of int, shape (n_heights, n_angles)
        Obstacle index closest on each candidate (-1 where none).
    blocking_obstacle : int or None
        When nothing was found: the obstacle that rejected the most candidates (-1: the arm's own
        links); None when found or when no obstacle is to blame (unreachable, jumps).
    margin : float
        Required clearance to obstacles [m].
    message : str
        One sentence for people: what was chosen, or why nothing was.
    n_checked : int
        Configurations whose clearance was evaluated.
    """

    found: bool
    height: float
    angle: float
    clearance: float
    self_clearance: float
    t: np.ndarray | None
    points: np.ndarray | None
    q: np.ndarray | None
    T_tcp: np.ndarray | None
    heights: np.ndarray
    angles: np.ndarray
    grid_clearance: np.ndarray
    grid_self_clearance: np.ndarray
    grid_status: np.ndarray
    grid_blocker: np.ndarray
    blocking_obstacle: int | None
    margin: float
    message: str
    n_checked: int

    @property
    def status_names(self) -> np.ndarray:
        """``grid_status`` as names from :data:`ARC_STATUS`, shape (n_heights, n_angles)."""
        return np.asarray(ARC_STATUS, dtype=object)[self.grid_status]


def _levels(n: int) -> list[np.ndarray]:
    """Sample indices 1..n-1 grouped coarse to fine: the goal, the middle, the quarters, ..."""
    remaining = set(range(1, n))
    out, L = [], 0
    while remaining:
        pts = {int(round(k * (n - 1) / 2**L)) for k in range(2**L + 1)} & remaining
        if pts:
            out.append(np.array(sorted(pts)))
            remaining -= pts
        L += 1
    return out


def _grid_values(x, name: str, default) -> np.ndarray:
    if x is None:
        return np.array(default, dtype=np.float64)
    arr = as_float_array(x, name)
    if arr.ndim == 0:
        arr = arr[None]
    if arr.ndim != 1 or arr.size == 0 or not np.isfinite(arr).all():
        raise ValueError(
            f"{name}: expected a non-empty 1-D array of finite values, got shape {arr.shape}"
        )
    return arr.copy()


def search_arc(
    q_start,
    T_goal,
    obstacles=(),
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    heights=None,
    angles=None,
    n_samples: int = 17,
    margin: float = 0.01,
    self_margin: float = 0.0,
    allow=(),
    max_step: float = 0.5,
    verify: int = 4,
    exhaustive: bool = False,
) -> ArcSearch:
    r"""The lowest collision-free sine arc from where the arm is to a goal pose.

    Candidates are sine arcs (:func:`sine_arc`) from the TCP position at ``q_start`` to the goal
    position, for every height in ``heights`` and plane angle in ``angles``; the orientation
    turns from the start's to the goal's by slerp along the arc. For each candidate:

    1. IK along the arc with branch continuity (:func:`ik_along_path`, one batched
       :func:`labkit.kinematics.ik` call for all candidates); a candidate with an unreachable
       sample or a joint step above ``max_step`` (a branch or wrist flip) is rejected;
    2. clearance of the arm's capsules (and the tool's, with ``tcp``) to the obstacles and
       between its own non-adjacent capsules (:func:`labkit.collision.clearance`, batched over
       all candidates and samples); a candidate is free when every sample keeps more than
       ``margin`` from the obstacles and more than ``self_margin`` between its own capsules.

    Samples are screened coarse to fine (goal, middle, quarters, ...): a candidate is rejected
    at the first sample that fails, so blocked candidates cost one or two samples. Heights are
    screened lowest first in growing groups (1, 2, 4, ... heights, every angle at once), and the
    search stops after the first group with a free candidate. With ``exhaustive=True`` every
    candidate is screened at every sample in one batch, for a complete ``grid_*``. The chosen
    arc -- at the lowest free height, the angle with the largest clearance -- is checked again
    with ``verify`` times as many samples; if that fails the next candidate is tried.

    Parameters
    ----------
    q_start : array_like, shape (6,)
        Joints where the arc starts [rad]; its branch is kept along the arc.
    T_goal : array_like, shape (4, 4)
        Goal ``T_base_tcp`` (``T_base_flange`` without ``tcp``), e.g. above the needle entry.
    obstacles : sequence of labkit.collision.Obstacle
        Needles (:class:`labkit.collision.Needle`), the patient (:class:`~labkit.collision.Plane`,
        :class:`~labkit.collision.Rectangle` such as :data:`~labkit.collision.REPORT_TABLE`,
        :class:`~labkit.collision.Box`), ...
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset (adds the tool capsule).
    heights : array_like, shape (n_h,), optional
        Candidate heights [m], increasing, >= 0; default :data:`DEFAULT_HEIGHTS`.
    angles : array_like, shape (n_a,), optional
        Candidate plane angles [rad]; default :data:`DEFAULT_ANGLES`.
    n_samples : int
        Samples per arc for the screen (>= 3; the original used 17 points).
    margin : float
        Required clearance to obstacles [m].
    self_margin : float
        Required clearance between the arm's own capsules [m] (see which pairs are checked,
        :func:`labkit.collision.self_collision_pairs`, before raising it).
    allow : sequence of (link, obstacle index)
        Pairs to ignore, e.g. the base on its mounting plane.
    max_step : float
        Largest joint change between two screen samples [rad].
    verify : int
        Dense-check factor (>= 1): the chosen arc is checked at ``(n_samples - 1) * verify + 1``
        samples.
    exhaustive : bool
        Screen every candidate (the full grid) instead of stopping at the lowest free height.

    Returns
    -------
    ArcSearch
        The chosen arc, densely sampled, or a ``message`` saying what blocks every candidate;
        ``grid_*`` show the screen of the whole candidate grid.

    Examples
    --------
    >>> from labkit.collision import Needle
    >>> q0 = np.array([0.0, -1.2, 1.1, -0.9, 1.4, 0.0])
    >>> T1 = fk(q0); T1[:3, 3] += [0.0, 0.25, 0.0]
    >>> mid = (fk(q0)[:3, 3] + T1[:3, 3]) / 2
    >>> wall = Needle(mid - [0.0, 0.0, 0.3], mid + [0.0, 0.0, 0.05], 0.01)
    >>> res = search_arc(q0, T1, [wall], angles=[0.0])
    >>> res.found, round(res.height, 2), bool(res.clearance > 0.01)
    (True, 0.19, True)
    """
    m = get_model(model)
    q0 = check_shape(q_start, "q_start", (6,))
    out = (q0 < m.q_min) | (q0 > m.q_max)
    if out.any():
        j = int(np.argmax(out))
        raise ValueError(f"q_start: joint {j + 1} = {q0[j]:.4f} rad is outside the limits")
    T1 = check_transforms(check_shape(T_goal, "T_goal", (4, 4)), "T_goal")
    obs = [obstacles] if isinstance(obstacles, collision.Obstacle) else list(obstacles)
    H = _grid_values(heights, "heights", DEFAULT_HEIGHTS)
    if np.any(H < 0) or np.any(np.diff(H) <= 0):
        raise ValueError("heights: expected increasing heights >= 0 [m]")
    A = _grid_values(angles, "angles", DEFAULT_ANGLES)
    for name, v in (("n_samples", n_samples), ("verify", verify)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer):
            raise TypeError(f"{name}: expected an integer, got {type(v).__name__}")
    if n_samples < 3:
        raise ValueError(f"n_samples: expected an integer >= 3, got {n_samples}")
    if verify < 1:
        raise ValueError(f"verify: expected an integer >= 1, got {verify}")
    margin = _float(margin, "margin", minimum=0.0)
    self_margin = _float(self_margin, "self_margin", minimum=0.0)
    max_step = _float(max_step, "max_step", minimum=0.0, strict=True)
    Ttcp = tcp_transform(tcp)
    T0 = fk(q0, m, tcp=Ttcp)
    p_a, p_b = T0[:3, 3], T1[:3, 3]
    if np.linalg.norm(p_b - p_a) < 1e-6:
        raise ValueError("T_goal: its position is the start's; there is no arc to plan")
    nh, na, ns = H.size, A.size, int(n_samples)
    t = np.linspace(0.0, np.pi, ns)
    R = slerp(T0[:3, :3], T1[:3, :3], t / np.pi)

    g_clear = np.full((nh, na), np.nan)
    g_self = np.full((nh, na), np.nan)
    g_status = np.full((nh, na), _NOT_EVAL, dtype=np.int8)
    g_block = np.full((nh, na), -1, dtype=np.int64)
    n_checked = 0

    def clear(qq):
        nonlocal n_checked
        res = collision.clearance(qq, obs, m, tcp=Ttcp, allow=allow)
        n_checked += int(np.prod(qq.shape[:-1]))
        return res

    def finish(found, h=np.nan, ang=np.nan, dense=None, blocking=None, message=""):
        arrays = [H, A, g_clear, g_self, g_status, g_block]
        if dense is not None:
            arrays += [dense[k] for k in ("t", "points", "q", "T")]
        freeze(*arrays)
        d = dense or {}
        return ArcSearch(
            found=found,
            height=float(h),
            angle=float(ang),
            clearance=float(d.get("clearance", np.nan)),
            self_clearance=float(d.get("self_clearance", np.nan)),
            t=d.get("t"),
            points=d.get("points"),
            q=d.get("q"),
            T_tcp=d.get("T"),
            heights=H,
            angles=A,
            grid_clearance=g_clear,
            grid_self_clearance=g_self,
            grid_status=g_status,
            grid_blocker=g_block,
            blocking_obstacle=blocking,
            margin=margin,
            message=message,
            n_checked=n_checked,
        )

    # the start itself must be clear, or no arc can be
    r0 = clear(q0)
    d0, s0 = float(r0.min_distance), float(r0.min_self_distance)
    if d0 <= margin or s0 <= self_margin:
        who = describe_closest(r0, 0, obs, "obstacle" if d0 <= margin else "self")
        blk = int(r0.closest_obstacle) if d0 <= margin else -1
        return finish(
            False,
            blocking=blk,
            message=(
                f"no arc: the start configuration already has clearance "
                f"{min(d0, s0) * 1000:.1f} mm ({who}), below the margin"
            ),
        )

    def arcs_q(hs, angs, tt):
        """Joints (k, len(tt), 6) along the arcs (hs[i], angs[i]) at parameters tt."""
        P = sine_arc(p_a, p_b, hs, angs, t=tt)
        Rs = R if tt is t else slerp(T0[:3, :3], T1[:3, :3], tt / np.pi)
        Tp = transform_from_rp(Rs, P, check=False)
        q = np.empty(P.shape[:-1] + (6,))
        q[..., 0, :] = q0
        q[..., 1:, :] = ik_along_path(Tp[..., 1:, :, :], q0, m, tcp=Ttcp)
        return q, P, Tp

    def verify_arc(ih, ia):
        td = np.linspace(0.0, np.pi, (ns - 1) * verify + 1)
        q, P, Tp = arcs_q(H[ih], A[ia], td)
        if np.isnan(q).any():
            return None, _UNREACH
        if np.abs(np.diff(q, axis=0)).max() > max_step:
            return None, _JUMP
        res = clear(q)
        d, ds = np.asarray(res.min_distance), np.asarray(res.min_self_distance)
        k = int(np.argmin(d))
        if d.min() <= margin or ds.min() <= self_margin:
            g_clear[ih, ia], g_self[ih, ia] = d.min(), ds.min()
            g_block[ih, ia] = int(np.asarray(res.closest_obstacle)[k])
            return None, _DENSE
        return dict(
            t=td,
            points=P,
            q=q,
            T=Tp,
            clearance=float(d.min()),
            self_clearance=float(ds.min()),
            who=describe_closest(res, k, obs, "obstacle") if obs else "no obstacles",
        ), _FREE

    levels = _levels(ns)
    # heights lowest first in growing groups (1, 2, 4, ... heights): a free scene is decided by
    # the first group, a cluttered one costs a few clearance calls per group
    if exhaustive:
        groups = [np.arange(nh)]
    else:
        groups, lo, size = [], 0, 1
        while lo < nh:
            groups.append(np.arange(lo, min(lo + size, nh)))
            lo, size = lo + size, 2 * size
    chosen = None
    goal_res, goal_ok = [None], [False]  # clearance at the goal sample; some arc passes it
    for ih in groups:
        h_lo = int(ih[0])
        hh = np.repeat(H[ih], na)
        aa = np.tile(A, ih.size)
        q, _, _ = arcs_q(hh, aa, t)  # (k, ns, 6)
        reach = ~np.isnan(q).any(axis=(1, 2))
        steps = np.where(
            reach, np.nan_to_num(np.abs(np.diff(q, axis=1)), nan=0.0).max(axis=(1, 2)), 0.0
        )
        ok = reach & (steps <= max_step)
        k_all = hh.size
        run_d = np.full(k_all, d0)  # the start sample is shared by every arc
        run_s = np.full(k_all, s0)
        blk = np.full(k_all, int(r0.closest_obstacle))
        active = ok.copy()
        for n_lev, lev in enumerate(levels):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            res = clear(q[idx][:, lev])
            if n_lev == 0:
                goal_res[0] = res
            d = np.asarray(res.min_distance).reshape(idx.size, lev.size)
            ds = np.asarray(res.min_self_distance).reshape(idx.size, lev.size)
            j = np.argmin(d, axis=1)
            dm = d[np.arange(idx.size), j]
            better = dm < run_d[idx]
            if obs:
                ob = np.asarray(res.closest_obstacle).reshape(idx.size, lev.size)
                blk[idx] = np.where(better, ob[np.arange(idx.size), j], blk[idx])
            run_d[idx] = np.minimum(run_d[idx], dm)
            run_s[idx] = np.minimum(run_s[idx], ds.min(axis=1))
            if not exhaustive or n_lev == 0:
                still = (run_d[idx] > margin) & (run_s[idx] > self_margin)
                if n_lev == 0:
                    goal_ok[0] |= bool(still.any())
                if not exhaustive:
                    active[idx] &= still
        st_ = np.where(
            ~reach,
            _UNREACH,
            np.where(
                ~ok,
                _JUMP,
                np.where(run_d <= margin, _OBST, np.where(run_s <= self_margin, _SELF, _FREE)),
            ),
        )
        sl = (slice(h_lo, h_lo + ih.size), slice(None))
        g_status[sl] = st_.reshape(ih.size, na)
        g_clear[sl] = np.where(ok, run_d, np.nan).reshape(ih.size, na)
        g_self[sl] = np.where(ok, run_s, np.nan).reshape(ih.size, na)
        g_block[sl] = blk.reshape(ih.size, na)
        if exhaustive:
            continue
        chosen = _pick(g_status, g_clear, verify_arc)
        if chosen is not None:
            break
    if exhaustive:
        chosen = _pick(g_status, g_clear, verify_arc)

    if chosen is not None:
        (ih, ia), dense = chosen
        msg = (
            f"lowest collision-free arc: h = {H[ih]:.3f} m, plane angle {A[ia]:.2f} rad, "
            f"clearance {dense['clearance'] * 1000:.1f} mm ({dense['who']}) with a "
            f"{margin * 1000:.1f} mm margin"
        )
        return finish(True, H[ih], A[ia], dense, None, msg)

    # nothing: say what blocks
    st_flat = g_status.ravel()
    counts = {name: int(np.sum(st_flat == code)) for code, name in enumerate(ARC_STATUS)}
    blocked = (st_flat == _OBST) | (st_flat == _DENSE)
    blocking = None
    parts = []
    if blocked.any() and obs:
        ids, cnt = np.unique(g_block.ravel()[blocked], return_counts=True)
        good = ids >= 0
        if good.any():
            blocking = int(ids[good][np.argmax(cnt[good])])
            parts.append(
                f"{_obstacle_name(obs, blocking)} is the closest obstacle on "
                f"{int(cnt[good].max())} of {blocked.sum()} blocked arcs"
            )
    if counts["self"] and (blocking is None or counts["self"] > blocked.sum()):
        blocking = -1
        parts.append(f"self-collision rejects {counts['self']} arcs")
    if counts["unreachable"]:
        parts.append(f"{counts['unreachable']} arcs leave the reachable workspace")
    if counts["jump"]:
        parts.append(f"{counts['jump']} arcs need a branch flip (joint step > {max_step:g} rad)")
    best = np.where(np.isfinite(g_clear), g_clear, -np.inf)
    if np.isfinite(best).any() and best.max() > -np.inf:
        bh, ba = np.unravel_index(int(np.argmax(best)), best.shape)
        parts.append(
            f"the best arc (h = {H[bh]:.3f} m, angle {A[ba]:.2f} rad) clears by "
            f"{best[bh, ba] * 1000:.1f} mm"
        )
    if goal_res[0] is not None and not goal_ok[0]:
        gr = goal_res[0]
        k = int(
            np.argmin(
                np.minimum(
                    np.asarray(gr.min_distance).ravel(), np.asarray(gr.min_self_distance).ravel()
                )
            )
        )
        parts.insert(
            0,
            f"every arc ends in a configuration within the margin at the goal "
            f"({describe_closest(gr, k, obs)}): move the goal or the obstacle",
        )
    msg = (
        f"no collision-free arc among {nh} heights x {na} angles with a {margin * 1000:.1f} mm "
        "margin: " + "; ".join(parts)
    )
    return finish(False, blocking=blocking, message=msg)


def _pick(g_status, g_clear, verify_arc):
    """First screened-free candidate (lowest height, then largest clearance) that verifies."""
    free = g_status == _FREE
    while free.any():
        ih = int(np.argmax(free.any(axis=1)))
        row = np.where(free[ih], g_clear[ih], -np.inf)
        ia = int(np.argmax(row))
        dense, code = verify_arc(ih, ia)
        if dense is not None:
            return (ih, ia), dense
        g_status[ih, ia] = code if code != _FREE else _DENSE
        free[ih, ia] = False
    return None
