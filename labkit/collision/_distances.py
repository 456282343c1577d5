r"""Segment distances of :mod:`labkit.collision`: functions, obstacles and the 2020 measures.

Each body has one kernel (``_kernels``); the ``segment_*_distance`` function and the obstacle
class of a body both call it through ``_evaluate``, so the two always agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import as_float_array, readonly
from ._kernels import (
    _DEGENERATE,
    _TINY,
    ClosestPoints,
    _batch_shape,
    _direction,
    _evaluate,
    _k_box,
    _k_capsule,
    _k_plane,
    _k_sphere,
    _nonneg,
    _points,
    _positive,
    _rotation,
    _scalar,
)

_PERP_TOL = 1e-6  # |cos| tolerance for perpendicular rectangle edges


# ------------------------------------------------------------------------------------------------
# the 2020 measures
# ------------------------------------------------------------------------------------------------


def report_segment_sphere(p1, p2, center, radius, *, miss: str = "endpoint"):
    r"""The 2020 segment-sphere measure (quadratic discriminant), for teaching and comparison.

    Substituting :math:`p = p_1 + u (p_2 - p_1)` into the sphere gives :math:`a u^2 + b u + c = 0`,
    as the 2020 project derived it. The measure is

    * 0 when a root lies in [0, 1] (the segment meets the sphere's surface);
    * when the line meets the sphere but the segment does not, the smallest distance between an
      intersection point and an endpoint of the segment (the 2020 "minimum distance");
    * when the line misses (discriminant < 0): ``miss="endpoint"`` gives the distance from the
      nearer endpoint to the sphere, :math:`\min(|c - p_1|, |c - p_2|) - r`, as the 2020
      ``Collision/cylinder.py`` printed it; ``miss="flag"`` gives -1, as
      ``collision_check_v1/v2.py`` returned it (the 2020 derivation is silent on this case).

    Parameters
    ----------
    p1, p2, center, radius
        Segment and sphere, as in :func:`segment_sphere_distance`.
    miss : {"endpoint", "flag"}, optional
        What the measure returns when the line misses the sphere.

    Returns
    -------
    measure : ndarray, shape (...)
        The 2020 value (not a distance; see Notes).

    Notes
    -----
    .. math:: a = |p_2 - p_1|^2,\quad b = 2 (p_2 - p_1)\cdot(p_1 - c),\quad
              c' = |p_1 - c|^2 - r^2,\quad \Delta = b^2 - 4 a c'

    (:math:`c'` equals the 2020 derivation's constant term, computed without its cancellation.)

    Where it misleads:

    * It is not a clearance. A segment that passes close by the sphere's side is judged by its
      endpoints: segment (-50, 2.6, 4)-(50, 2.6, 4) and sphere (0, 0, 4), r = 1.6 give 48.47 where
      the true clearance is 1.0 (the 2020 code run on this input; :func:`segment_sphere_distance`).
    * When only the line meets the sphere, the value is a distance along the line to the
      intersection, larger than the clearance (for the 2020 test needle (2, 2, 1)-(6, 8, 6),
      r = 1.6, and segment (5, 5, 1)-(9, 9, 1): 1.626 where the chain's clearance is 0.935).
    * A segment wholly inside the sphere has no root in [0, 1] and gets a positive value.
    * At tangency (:math:`\Delta \approx 0`) the answer flips on rounding.
    * A zero-length segment has no line (the 2020 code divides by a = 0): it returns 0 inside the
      sphere and :math:`|p_1 - c| - r` outside.

    Examples
    --------
    >>> round(float(report_segment_sphere([-50, 2.6, 4], [50, 2.6, 4], [0, 0, 4], 1.6)), 2)
    48.47
    >>> round(float(segment_sphere_distance([-50, 2.6, 4], [50, 2.6, 4], [0, 0, 4], 1.6)), 6)
    1.0
    >>> float(report_segment_sphere([-1, 0, 0], [1, 0, 0], [0, 0, 0], 0.5))
    0.0
    """
    if miss not in ("endpoint", "flag"):
        raise ValueError(f"miss: expected 'endpoint' or 'flag', got {miss!r}")
    p1, p2, c = _points(p1, "p1"), _points(p2, "p2"), _points(center, "center")
    r = _nonneg(radius, "radius")
    shape = _batch_shape([("p1", p1, 1), ("p2", p2, 1), ("center", c, 1), ("radius", r, 0)])
    p1, p2, c = (np.broadcast_to(x, shape + (3,)) for x in (p1, p2, c))
    r = np.broadcast_to(r, shape)
    d = p2 - p1
    w = p1 - c
    a = (d * d).sum(-1)
    b = 2.0 * (d * w).sum(-1)
    ww = (w * w).sum(-1)
    cc = ww - r * r
    disc = b * b - 4.0 * a * cc
    point = a <= _DEGENERATE * (ww + r * r + _TINY)
    sa = np.where(point, 1.0, a)
    root = np.sqrt(np.maximum(disc, 0.0))
    u1, u2 = (-b - root) / (2.0 * sa), (-b + root) / (2.0 * sa)
    line = disc >= 0.0
    hit = line & (((u1 >= 0.0) & (u1 <= 1.0)) | ((u2 >= 0.0) & (u2 <= 1.0)))
    gaps = [np.abs(u1), np.abs(u1 - 1.0), np.abs(u2), np.abs(u2 - 1.0)]
    along = np.sqrt(a) * np.minimum.reduce(gaps)
    if miss == "endpoint":
        d1 = np.sqrt(ww)
        d2 = np.sqrt(((p2 - c) ** 2).sum(-1))
        missed = np.minimum(d1, d2) - r
    else:
        missed = np.full(shape, -1.0)
    out = np.where(hit, 0.0, np.where(line, along, missed))
    out = np.where(point, np.maximum(np.sqrt(ww) - r, 0.0), out)
    return _scalar(out)


def report_segment_plane(p1, p2, point, normal, *, parallel_tol: float = 1e-6):
    r"""The 2020 segment-plane measure (line-plane intersection), for teaching and comparison.

    With :math:`u = p_2 - p_1` and :math:`s_I = n\cdot(V_0 - p_1) / n\cdot u` (the 2020
    derivation) the measure is 0 when the segment crosses the plane (:math:`0 \le s_I \le 1`),
    the smallest distance from an endpoint to the intersection point :math:`I = p_1 + s_I u` when
    only the line crosses, and -1 when the segment is parallel to the plane.

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        Segment endpoints [m].
    point : array_like, shape (..., 3)
        A point of the plane (the 2020 :math:`V_0`) [m].
    normal : array_like, shape (..., 3)
        Plane normal (any length > 0).
    parallel_tol : float, optional
        The segment counts as parallel when :math:`|\hat n\cdot\hat u| \le` ``parallel_tol``
        (the 2020 ε = 1e-6 on unit vectors).

    Returns
    -------
    measure : ndarray, shape (...)

    Notes
    -----
    Where it misleads:

    * The value is a distance *along the segment's line* to the intersection, never smaller than
      the true clearance :math:`\min(|h_1|, |h_2|)` and unbounded for near-parallel segments.
    * A parallel segment gets -1 whatever its height: lying in the plane, or below it.
    * A segment wholly below the plane (inside the patient) gets a positive value, i.e. "free"
      (as in the 2020 plane check); :func:`segment_plane_distance` is negative there.
    * A zero-length segment satisfies :math:`n\cdot u = 0` and gets -1.

    Examples
    --------
    >>> float(report_segment_plane([0, 0, 1], [0, 0, -1], [0, 0, 0], [0, 0, 1]))
    0.0
    >>> float(report_segment_plane([0, 0, 2], [0, 0, 1], [0, 0, 0], [0, 0, 1]))
    1.0
    >>> round(float(report_segment_plane([0, 0, -0.01], [1, 0, -0.005], [0, 0, 0], [0, 0, 1])), 4)
    1.0
    >>> float(report_segment_plane([0, 0, 1], [1, 0, 1], [0, 0, 0], [0, 0, 1]))
    -1.0
    """
    p1, p2, v0 = _points(p1, "p1"), _points(p2, "p2"), _points(point, "point")
    n = _direction(normal, "normal")
    tol = float(_nonneg(parallel_tol, "parallel_tol"))
    shape = _batch_shape([("p1", p1, 1), ("p2", p2, 1), ("point", v0, 1), ("normal", n, 1)])
    u = p2 - p1
    length = np.broadcast_to(np.linalg.norm(u, axis=-1), shape)
    nu = np.broadcast_to((n * u).sum(-1), shape)
    parallel = np.abs(nu) <= tol * length
    s = np.broadcast_to((n * (v0 - p1)).sum(-1), shape) / np.where(parallel, 1.0, nu)
    out = np.where((s >= 0.0) & (s <= 1.0), 0.0, np.minimum(np.abs(s), np.abs(s - 1.0)) * length)
    return _scalar(np.where(parallel, -1.0, out))


# ------------------------------------------------------------------------------------------------
# true clearances
# ------------------------------------------------------------------------------------------------


def segment_sphere_distance(p1, p2, center, radius, *, return_points: bool = False):
    r"""True clearance between a segment and a sphere (negative inside).

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        Segment endpoints [m].
    center : array_like, shape (..., 3)
        Sphere centre [m].
    radius : array_like, shape (...)
        Sphere radius [m], >= 0.
    return_points : bool, optional
        Return a :class:`ClosestPoints` instead of the distance.

    Returns
    -------
    distance : ndarray, shape (...)
        :math:`\min_{s \in [0, 1]} |p_1 + s (p_2 - p_1) - c| - r` [m], or a :class:`ClosestPoints`.

    Notes
    -----
    .. math:: s^* = \mathrm{clip}\left(\frac{(c - p_1)\cdot(p_2 - p_1)}{|p_2 - p_1|^2}, 0, 1\right)

    A zero-length segment is a point (any :math:`s` gives the same point).

    Examples
    --------
    >>> float(segment_sphere_distance([-1, 2, 0], [1, 2, 0], [0, 0, 0], 0.5))
    1.5
    >>> cp = segment_sphere_distance([-1, 2, 0], [1, 2, 0], [0, 0, 0], 0.5, return_points=True)
    >>> cp.point_a, cp.point_b
    (array([0., 2., 0.]), array([0. , 0.5, 0. ]))
    """
    c = _points(center, "center")
    r = _nonneg(radius, "radius")
    return _evaluate(_k_sphere, p1, p2, [("center", c, 1), ("radius", r, 0)], return_points)


def segment_plane_distance(p1, p2, point, normal, *, return_points: bool = False):
    r"""Signed clearance between a segment and the half-space below a plane.

    The solid side is the one the normal points away from (below, for ``normal = (0, 0, 1)``),
    so a segment wholly below the plane (a link inside the patient) is negative.

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        Segment endpoints [m].
    point : array_like, shape (..., 3)
        A point of the plane [m].
    normal : array_like, shape (..., 3)
        Outward normal (any length > 0).
    return_points : bool, optional
        Return a :class:`ClosestPoints` (``point_a`` the lowest point of the segment,
        ``point_b`` its foot on the plane).

    Returns
    -------
    distance : ndarray, shape (...)
        :math:`\min(h_1, h_2)` with :math:`h_i = (p_i - V_0)\cdot\hat n` [m].

    Examples
    --------
    >>> float(segment_plane_distance([0, 0, 1], [1, 0, 0.25], [0, 0, 0], [0, 0, 2]))
    0.25
    >>> float(segment_plane_distance([0, 0, -0.01], [1, 0, -0.005], [0, 0, 0], [0, 0, 1]))
    -0.01
    """
    v0 = _points(point, "point")
    n = _direction(normal, "normal")
    return _evaluate(_k_plane, p1, p2, [("point", v0, 1), ("normal", n, 1)], return_points)


def _rect_frame(center, half_u, half_v, names=("center", "half_u", "half_v")):
    c = _points(center, names[0])
    hu, hv = _points(half_u, names[1]), _points(half_v, names[2])
    lu, lv = np.linalg.norm(hu, axis=-1), np.linalg.norm(hv, axis=-1)
    if np.any(lu <= 0.0) or np.any(lv <= 0.0):
        raise ValueError(f"{names[1]}, {names[2]}: expected non-zero half-edge vectors")
    eu, ev = hu / lu[..., None], hv / lv[..., None]
    cosang = np.abs((eu * ev).sum(-1))
    if np.any(cosang > _PERP_TOL):
        raise ValueError(
            f"{names[1]}, {names[2]}: expected perpendicular half-edge vectors, got "
            f"|cos angle| = {cosang.max():.3g}"
        )
    en = np.cross(eu, ev)
    en = en / np.linalg.norm(en, axis=-1, keepdims=True)
    ev = np.cross(en, eu)
    R = np.stack((eu, ev, en), axis=-1)
    half = np.stack(np.broadcast_arrays(lu, lv, np.zeros_like(lu)), axis=-1)
    return c, R, half


def segment_rectangle_distance(p1, p2, center, half_u, half_v, *, return_points: bool = False):
    r"""True clearance between a segment and a bounded rectangle (a thin sheet; >= 0).

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        Segment endpoints [m].
    center : array_like, shape (..., 3)
        Rectangle centre [m].
    half_u, half_v : array_like, shape (..., 3)
        Perpendicular half-edge vectors [m]: the rectangle is
        :math:`c + \alpha\,u + \beta\,v`, :math:`\alpha, \beta \in [-1, 1]`.
    return_points : bool, optional
        Return a :class:`ClosestPoints`.

    Returns
    -------
    distance : ndarray, shape (...)
        0 when the segment crosses or touches the rectangle [m].

    Notes
    -----
    Computed as the distance to a box of zero thickness (see :func:`segment_box_distance`): exact,
    with no equality test on the crossing point. The 2020 ``I[2] == 0`` test missed 1015 of
    10 000 crossings of the 2020 table.

    Examples
    --------
    >>> c, u, v = [-0.525, 0, 0], [0.275, 0, 0], [0, 0.75, 0]  # the 2020 table
    >>> float(segment_rectangle_distance([-0.5, 0, 0.1], [-0.5, 0.2, -0.1], c, u, v))
    0.0
    >>> d = segment_rectangle_distance([0, 0, 0.3], [-0.1, 0, 0.3], c, u, v)
    >>> bool(np.isclose(d, np.hypot(0.15, 0.3)))  # from (-0.1, 0, 0.3) to the edge x = -0.25
    True
    """
    c, R, half = _rect_frame(center, half_u, half_v)
    params = [("center", c, 1), ("rotation", R, 2), ("half", half, 1)]
    return _evaluate(_k_box, p1, p2, params, return_points)


def segment_box_distance(
    p1, p2, center, half_extents, rotation=None, *, return_points: bool = False
):
    r"""Signed clearance between a segment and an oriented box (negative inside).

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        Segment endpoints [m].
    center : array_like, shape (..., 3)
        Box centre [m].
    half_extents : array_like, shape (..., 3)
        Half edge lengths along the box axes [m], > 0.
    rotation : array_like, shape (..., 3, 3), optional
        Box axes as columns in the base frame (default: axis-aligned).
    return_points : bool, optional
        Return a :class:`ClosestPoints`.

    Returns
    -------
    distance : ndarray, shape (...)
        :math:`\min_s \mathrm{sdf}(p_1 + s (p_2 - p_1))` [m]; inside the box, minus the depth of
        the deepest segment point.

    Notes
    -----
    .. math:: \mathrm{sdf}(x) = \lVert\max(|x| - h, 0)\rVert + \min(\max_i(|x_i| - h_i), 0)

    in box coordinates, minimised exactly along the segment: outside the box the squared distance
    is convex with a piecewise-linear derivative, whose zero one interpolation between break
    points finds; inside, the depth is convex and piecewise linear, minimal at one of its kinks.

    Examples
    --------
    >>> float(segment_box_distance([-1, 0, 0.5], [1, 0, 0.5], [0, 0, 0], [0.1, 0.1, 0.1]))
    0.4
    >>> float(segment_box_distance([-1, 0, 0.05], [1, 0, 0.05], [0, 0, 0], [0.1, 0.1, 0.1]))
    -0.05
    """
    c = _points(center, "center")
    h = _positive(half_extents, "half_extents")
    R = _rotation(rotation, "rotation")
    params = [("center", c, 1), ("rotation", R, 2), ("half_extents", h, 1)]
    return _evaluate(_k_box, p1, p2, params, return_points)


def segment_segment_distance(p1, p2, q1, q2, *, return_points: bool = False):
    r"""True distance between segments p1-p2 and q1-q2 (>= 0).

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        First segment [m].
    q1, q2 : array_like, shape (..., 3)
        Second segment [m].
    return_points : bool, optional
        Return a :class:`ClosestPoints` (as :func:`closest_points_segment_segment`).

    Returns
    -------
    distance : ndarray, shape (...)
        :math:`\min_{s,t \in [0,1]} |p_1 + s u - q_1 - t v|` [m].

    Notes
    -----
    With :math:`u = p_2 - p_1`, :math:`v = q_2 - q_1`, :math:`w = p_1 - q_1`, the lines' closest
    points solve

    .. math:: \begin{pmatrix} u\cdot u & -u\cdot v \\ u\cdot v & -v\cdot v \end{pmatrix}
              \begin{pmatrix} s \\ t \end{pmatrix} = \begin{pmatrix} -u\cdot w \\ -v\cdot w
              \end{pmatrix}

    then s is clamped to [0, 1], t recomputed and clamped, and s recomputed once more; parallel
    segments (:math:`\sin^2\theta \le 10^{-16}`) start from s = 0 and zero-length ones are points.

    Examples
    --------
    >>> float(segment_segment_distance([-1, 0, 0], [1, 0, 0], [0, -1, 0.3], [0, 1, 0.3]))
    0.3
    >>> float(segment_segment_distance([0, 0, 0], [1, 0, 0], [2, 0.5, 0], [3, 0.5, 0]))
    1.118033988749895
    """
    q1, q2 = _points(q1, "q1"), _points(q2, "q2")
    params = [("q1", q1, 1), ("q2", q2, 1), ("r2", np.zeros(()), 0)]
    return _evaluate(_k_capsule, p1, p2, params, return_points, t_out=True)


def capsule_distance(p1, p2, r1, q1, q2, r2, *, return_points: bool = False):
    r"""Signed clearance between capsules (p1-p2, r1) and (q1-q2, r2).

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        Axis of the first capsule [m].
    r1 : array_like, shape (...)
        Its radius [m], >= 0.
    q1, q2 : array_like, shape (..., 3)
        Axis of the second capsule [m].
    r2 : array_like, shape (...)
        Its radius [m], >= 0.
    return_points : bool, optional
        Return a :class:`ClosestPoints` (points on the capsule surfaces).

    Returns
    -------
    distance : ndarray, shape (...)
        ``segment_segment_distance(p1, p2, q1, q2) - r1 - r2`` [m]: negative when they overlap.

    Examples
    --------
    >>> d = capsule_distance([-1, 0, 0], [1, 0, 0], 0.1, [0, -1, 0.3], [0, 1, 0.3], 0.05)
    >>> round(float(d), 6)
    0.15
    """
    r1, r2 = _nonneg(r1, "r1"), _nonneg(r2, "r2")
    q1, q2 = _points(q1, "q1"), _points(q2, "q2")
    params = [("q1", q1, 1), ("q2", q2, 1), ("r2", r2, 0)]
    return _evaluate(_k_capsule, p1, p2, params, return_points, radius=r1, rname="r1", t_out=True)


def closest_points_segment_segment(p1, p2, q1, q2) -> ClosestPoints:
    """Witness points of the distance between segments p1-p2 and q1-q2.

    Parameters
    ----------
    p1, p2, q1, q2
        The two segments, as in :func:`segment_segment_distance`.

    Returns
    -------
    ClosestPoints
        ``point_a = p1 + s (p2 - p1)``, ``point_b = q1 + t (q2 - q1)``, ``distance`` and the unit
        ``normal`` from ``point_b`` to ``point_a`` (the common normal when the segments cross).
        For parallel overlapping segments the pair is one of the equally close pairs.

    Examples
    --------
    >>> cp = closest_points_segment_segment([-1, 0, 0], [1, 0, 0], [0.5, -1, 0.3], [0.5, 1, 0.3])
    >>> cp.point_a, cp.point_b, float(cp.s), float(cp.t)
    (array([0.5, 0. , 0. ]), array([0.5, 0. , 0.3]), 0.75, 0.5)
    """
    return segment_segment_distance(p1, p2, q1, q2, return_points=True)


# ------------------------------------------------------------------------------------------------
# obstacles
# ------------------------------------------------------------------------------------------------


def _count(n, name: str) -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"{name}: expected an integer >= 1, got {n!r}")
    return int(n)


class Obstacle:
    """Base of the obstacle family: one mechanism, :meth:`distance`, for every kind.

    A subclass is a frozen dataclass whose array fields may carry leading batch dimensions (a
    :class:`Sphere` with ``center`` of shape (5, 3) is five spheres). It declares

    * ``_kernel``: the distance kernel, called with the segment and the parameters;
    * ``_fields``: ``(name, check, core)`` per field. On construction every field is replaced by
      ``check(value, name)`` (made read-only when it is an array); ``core`` is the number of
      trailing dimensions of one item (0 for a radius, 1 for a point, 2 for a rotation), or
      ``None`` for a field the kernel does not take.

    The kernel's parameters are the fields with a ``core``, in table order (a subclass whose
    parameters are derived from its fields overrides ``_derive`` and ``_params``), and
    :meth:`distance` broadcasts them against the capsules it is given.
    """

    _kernel = None  # set by subclasses
    _fields: tuple = ()

    def __post_init__(self):
        for name, check, _ in self._fields:
            value = check(getattr(self, name), name)
            if isinstance(value, np.ndarray):
                value = readonly(value)
            object.__setattr__(self, name, value)
        self._derive()
        _batch_shape(self._params())  # the fields' batch shapes must broadcast

    def _derive(self) -> None:
        """Compute derived kernel parameters from the checked fields (none by default)."""

    def _params(self) -> list[tuple[str, np.ndarray, int]]:
        if type(self)._kernel is None:
            raise TypeError(
                f"{type(self).__name__} is not a concrete obstacle: it names no kernel parameters"
            )
        return [
            (name, getattr(self, name), core) for name, _, core in self._fields if core is not None
        ]

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Leading dimensions of the obstacle's fields (``()`` for a single obstacle)."""
        return _batch_shape(self._params())

    def distance(self, p1, p2, radius=0.0, *, return_points: bool = False):
        """Signed clearance between capsules (segment p1-p2 swept by ``radius``) and this obstacle.

        Parameters
        ----------
        p1, p2 : array_like, shape (..., 3)
            Capsule axes [m].
        radius : array_like, shape (...), optional
            Capsule radii [m], >= 0 (0: a bare segment).
        return_points : bool, optional
            Return a :class:`ClosestPoints` (``point_a`` on the capsule surface).

        Returns
        -------
        distance : ndarray, shape (...)
            Broadcast over the capsules' and the obstacle's batch dimensions [m].
        """
        return _evaluate(type(self)._kernel, p1, p2, self._params(), return_points, radius=radius)


@dataclass(frozen=True, eq=False)
class Sphere(Obstacle):
    """A ball.

    Attributes
    ----------
    center : ndarray, shape (..., 3)
        Centre [m].
    radius : ndarray, shape (...)
        Radius [m], >= 0.

    Examples
    --------
    >>> float(Sphere([0, 0, 0], 0.5).distance([-1, 2, 0], [1, 2, 0], radius=0.5))
    1.0
    """

    center: np.ndarray
    radius: np.ndarray

    _kernel = staticmethod(_k_sphere)
    _fields = (("center", _points, 1), ("radius", _nonneg, 0))


@dataclass(frozen=True, eq=False)
class Capsule(Obstacle):
    """A segment swept by a ball: the exact shape of a needle or a cylindrical rod with round ends.

    Attributes
    ----------
    p1, p2 : ndarray, shape (..., 3)
        Axis endpoints [m].
    radius : ndarray, shape (...)
        Radius [m], >= 0.

    Examples
    --------
    >>> round(float(Capsule([0, 0, 0], [0, 0, 1], 0.1).distance([1, 0, 0.5], [2, 0, 0.5])), 6)
    0.9
    """

    p1: np.ndarray
    p2: np.ndarray
    radius: np.ndarray

    _kernel = staticmethod(_k_capsule)
    _fields = (("p1", _points, 1), ("p2", _points, 1), ("radius", _nonneg, 0))


@dataclass(frozen=True, eq=False)
class Needle(Capsule):
    r"""A surgical needle from ``p1`` to ``p2``: an exact capsule and the 2020 chain of spheres.

    As an obstacle (:meth:`distance`, :func:`clearance`) it is the capsule. The 2020 view
    places ``n_spheres`` spheres of the same radius along
    :math:`p_1 + \lambda (p_2 - p_1)`; as in the 2020 code :math:`\lambda = k/n`,
    k = 1..n, so the first sphere is not at ``p1`` and, whenever the spacing :math:`L/n` exceeds
    :math:`2r`, the chain leaves gaps that the capsule does not have (a 100 mm needle with
    r = 1.6 mm: centres 14.3 mm apart, 11.1 mm of axis uncovered between neighbours and 12.7 mm
    at the ``p1`` end).

    Attributes
    ----------
    p1, p2 : ndarray, shape (..., 3)
        Needle ends [m]. Vertical needles are fine (the 2020 ellipsoid test gave NaN there).
    radius : ndarray, shape (...)
        Radius [m].
    n_spheres : int, optional
        Spheres in the 2020 chain (the 2020 code used 7).

    Examples
    --------
    >>> needle = Needle([0, 0, 0], [0, 0, 7], 1.6)
    >>> a, b = [-50, 2.6, 4], [50, 2.6, 4]
    >>> round(float(needle.report_distance(a, b)), 2), round(float(needle.distance(a, b)), 6)
    (48.47, 1.0)
    """

    n_spheres: int = 7

    _fields = Capsule._fields + (("n_spheres", _count, None),)

    @property
    def sphere_centers(self) -> np.ndarray:
        """Centres of the 2020 chain, shape (..., n_spheres, 3) [m]."""
        lam = np.arange(1, self.n_spheres + 1) / self.n_spheres
        return self.p1[..., None, :] + lam[:, None] * (self.p2 - self.p1)[..., None, :]

    def report_distance(self, p1, p2, *, miss: str = "endpoint"):
        """The 2020 measure for segment p1-p2: the smallest :func:`report_segment_sphere`.

        Spheres whose line is missed are skipped with ``miss="flag"`` (-1 when all are), as the
        2020 ``collision_check_v2.py`` did.

        Parameters
        ----------
        p1, p2 : array_like, shape (..., 3)
            Segment [m].
        miss : {"endpoint", "flag"}, optional
            See :func:`report_segment_sphere`.

        Returns
        -------
        measure : ndarray, shape (...)

        Examples
        --------
        >>> needle = Needle([2, 2, 1], [6, 8, 6], 1.6)
        >>> round(float(needle.report_distance([5, 5, 1], [9, 9, 1], miss="flag")), 3)
        1.626
        """
        a, b = _points(p1, "p1"), _points(p2, "p2")
        vals = report_segment_sphere(
            a[..., None, :], b[..., None, :], self.sphere_centers, self.radius[..., None], miss=miss
        )
        vals = np.where(vals < 0.0, np.inf, vals)
        best = vals.min(axis=-1)
        return _scalar(np.where(np.isinf(best), -1.0, best))

    def chain_distance(self, p1, p2, radius=0.0):
        """True clearance between capsules p1-p2 (``radius``) and the chain of spheres.

        Parameters
        ----------
        p1, p2 : array_like, shape (..., 3)
            Segment [m].
        radius : array_like, shape (...), optional
            Radius swept around the segment [m].

        Returns
        -------
        distance : ndarray, shape (...)
            Never below :meth:`distance` (the chain lies inside the capsule) [m].

        Examples
        --------
        >>> needle = Needle([2, 2, 1], [6, 8, 6], 1.6)
        >>> round(float(needle.chain_distance([5, 5, 1], [9, 9, 1])), 3)
        0.935
        """
        a, b = _points(p1, "p1"), _points(p2, "p2")
        r = _nonneg(radius, "radius")
        d = segment_sphere_distance(
            a[..., None, :], b[..., None, :], self.sphere_centers, self.radius[..., None]
        )
        return _scalar(np.min(d, axis=-1) - r)


@dataclass(frozen=True, eq=False)
class Plane(Obstacle):
    """The half-space behind a plane (solid on the side the normal points away from).

    Attributes
    ----------
    point : ndarray, shape (..., 3)
        A point of the plane [m].
    normal : ndarray, shape (..., 3)
        Outward unit normal (normalised on construction).

    Examples
    --------
    >>> patient = Plane([0, 0, 0], [0, 0, 1])
    >>> float(patient.distance([0, 0, -0.01], [1, 0, -0.005]))  # wholly below: collision
    -0.01
    """

    point: np.ndarray
    normal: np.ndarray

    _kernel = staticmethod(_k_plane)
    _fields = (("point", _points, 1), ("normal", _direction, 1))


@dataclass(frozen=True, eq=False)
class Rectangle(Obstacle):
    """A bounded rectangular sheet :math:`c + \\alpha u + \\beta v`, α, β in [-1, 1].

    Attributes
    ----------
    center : ndarray, shape (..., 3)
        Centre [m].
    half_u, half_v : ndarray, shape (..., 3)
        Perpendicular half-edge vectors [m].

    Examples
    --------
    >>> REPORT_TABLE.center, REPORT_TABLE.half_u, REPORT_TABLE.half_v
    (array([-0.525,  0.   ,  0.   ]), array([0.275, 0.   , 0.   ]), array([0.  , 0.75, 0.  ]))
    """

    center: np.ndarray
    half_u: np.ndarray
    half_v: np.ndarray

    _kernel = staticmethod(_k_box)
    _fields = (("center", _points, 1), ("half_u", _points, None), ("half_v", _points, None))

    def _derive(self):
        _, R, half = _rect_frame(self.center, self.half_u, self.half_v)
        object.__setattr__(self, "_frame", (readonly(R), readonly(half)))

    @classmethod
    def from_bounds(cls, x, y, z: float = 0.0) -> Rectangle:
        """A horizontal rectangle x in [x0, x1], y in [y0, y1] at height z [m].

        Examples
        --------
        >>> Rectangle.from_bounds((-0.8, -0.25), (-0.75, 0.75)).half_u
        array([0.275, 0.   , 0.   ])
        """
        (x0, x1), (y0, y1) = _bounds(x, "x"), _bounds(y, "y")
        zc = float(as_float_array(z, "z"))
        return cls([(x0 + x1) / 2, (y0 + y1) / 2, zc], [(x1 - x0) / 2, 0, 0], [0, (y1 - y0) / 2, 0])

    def _params(self):
        R, half = self._frame
        return [("center", self.center, 1), ("rotation", R, 2), ("half", half, 1)]


def _bounds(b, name: str) -> tuple[float, float]:
    arr = as_float_array(b, name)
    if arr.shape != (2,) or not np.isfinite(arr).all() or not arr[0] < arr[1]:
        raise ValueError(f"{name}: expected (low, high) with low < high [m], got {b!r}")
    return float(arr[0]), float(arr[1])


@dataclass(frozen=True, eq=False)
class Box(Obstacle):
    """A solid oriented box (e.g. the patient's volume under the table surface).

    Attributes
    ----------
    center : ndarray, shape (..., 3)
        Centre [m].
    half_extents : ndarray, shape (..., 3)
        Half edge lengths along the box axes [m], > 0.
    rotation : ndarray, shape (..., 3, 3), optional
        Box axes as columns (default: axis-aligned).

    Examples
    --------
    >>> box = Box.from_bounds((-0.8, -0.25), (-0.75, 0.75), (-0.3, 0.0))
    >>> round(float(box.distance([-0.5, 0, -0.1], [-0.4, 0, -0.1])), 6)  # inside: negative
    -0.1
    """

    center: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray | None = None

    _kernel = staticmethod(_k_box)
    # table order is the kernel's argument order (centre, rotation, half extents)
    _fields = (("center", _points, 1), ("rotation", _rotation, 2), ("half_extents", _positive, 1))

    @classmethod
    def from_bounds(cls, x, y, z) -> Box:
        """An axis-aligned box x in [x0, x1], y in [y0, y1], z in [z0, z1] [m]."""
        (x0, x1), (y0, y1), (z0, z1) = _bounds(x, "x"), _bounds(y, "y"), _bounds(z, "z")
        return cls(
            [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2],
            [(x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2],
        )


REPORT_TABLE = Rectangle.from_bounds((-0.8, -0.25), (-0.75, 0.75), 0.0)
"""The 2020 patient table: z = 0, x in [-0.8, -0.25], y in [-0.75, 0.75] m (the 2020
``CheckPlaneCollision`` corners (-800, -750, 0) ... (-250, 750, 0) mm; the same sheet as
:data:`labkit.scenarios.TABLE`). A thin sheet: use :class:`Plane` or :class:`Box` for a solid
patient."""
