r"""Collision geometry: true clearances, obstacles, the arm's capsule model, the 2020 measures.

Batched over leading dimensions like the rest of labkit. Every ``*_distance`` is a signed
clearance [m]: positive when the bodies are apart, 0 when they touch, negative when they overlap
(minus the depth of the deepest segment point for a half-space or a box; the axis distance minus
the radii for round bodies). Degenerate input (zero-length or parallel segments, vertical
needles, touching contacts) gives a finite answer.

Distances
    :func:`segment_sphere_distance`, :func:`segment_plane_distance`,
    :func:`segment_rectangle_distance`, :func:`segment_box_distance`,
    :func:`segment_segment_distance`, :func:`capsule_distance`,
    :func:`closest_points_segment_segment`. With ``return_points=True`` they return a
    :class:`ClosestPoints`, with ``point_a = point_b + distance * normal`` in every case.
Obstacles
    :class:`Sphere`, :class:`Capsule`, :class:`Needle` (a capsule that also has the 2020
    chain-of-spheres view), :class:`Plane` (a half-space), :class:`Rectangle` (a thin sheet, e.g.
    :data:`REPORT_TABLE`) and :class:`Box`, each with ``obstacle.distance(p1, p2, radius=0.0)``.
The arm
    :func:`link_capsules` (nine capsules), :func:`self_collision_pairs` and :func:`clearance`,
    which checks whole trajectories against obstacles and against the arm itself.
The 2020 measures
    :func:`report_segment_sphere` (quadratic discriminant) and :func:`report_segment_plane`
    (line-plane intersection), kept for teaching and comparison. They are *not* distances: the
    2020 code's own example gives 48.47 where the true clearance is 1.0.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, product

import numpy as np

from ._checks import as_float_array, check_joints, check_rotations, freeze, readonly
from .kinematics import joint_frames, tcp_transform
from .robots import UR5E, RobotModel, get_model

__all__ = [
    "ClosestPoints",
    "report_segment_sphere",
    "report_segment_plane",
    "segment_sphere_distance",
    "segment_plane_distance",
    "segment_rectangle_distance",
    "segment_box_distance",
    "segment_segment_distance",
    "capsule_distance",
    "closest_points_segment_segment",
    "Obstacle",
    "Sphere",
    "Capsule",
    "Needle",
    "Plane",
    "Rectangle",
    "Box",
    "REPORT_TABLE",
    "LINK_NAMES",
    "LinkCapsules",
    "link_capsules",
    "self_collision_pairs",
    "Clearance",
    "clearance",
]

LINK_NAMES = (
    "base",
    "shoulder",
    "upper_arm",
    "elbow",
    "forearm",
    "wrist_1",
    "wrist_2",
    "wrist_3",
    "tool",
)

_TINY = 1e-300  # division guard only (never a geometric decision)
_SMALL2 = 1e-200  # squared lengths below this lose digits (subnormal from 2e-308): rescale first
_DEGENERATE = 1e-24  # a segment shorter than 1e-12 x (problem scale) is a point
_PARALLEL = 1e-16  # sin^2 of the angle under which two segments are treated as parallel
_CHUNK_CONFIGS = 1024  # configurations per array call in clearance (cache-sized)
_PERP_TOL = 1e-6  # |cos| tolerance for perpendicular rectangle edges


# ------------------------------------------------------------------------------------------------
# results and input handling
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ClosestPoints:
    """Clearance between two bodies with its witness points.

    Attributes
    ----------
    distance : ndarray, shape (...)
        Signed clearance [m] (module docstring).
    point_a : ndarray, shape (..., 3)
        Closest (or deepest) point on the first body [m].
    point_b : ndarray, shape (..., 3)
        Closest point on the second body [m].
    normal : ndarray, shape (..., 3)
        Unit vector with ``point_a = point_b + distance * normal``; when the bodies touch at a
        point it is any unit vector consistent with the geometry (the segments' common normal,
        the plane's normal).
    s : ndarray, shape (...)
        Parameter of the closest point on the first segment, ``p1 + s (p2 - p1)``, in [0, 1].
    t : ndarray, shape (...) or None
        Parameter on the second segment (segment-segment and capsule-capsule only).
    """

    distance: np.ndarray
    point_a: np.ndarray
    point_b: np.ndarray
    normal: np.ndarray
    s: np.ndarray
    t: np.ndarray | None = None


def _points(x, name: str) -> np.ndarray:
    arr = as_float_array(x, name)
    if arr.ndim < 1 or arr.shape[-1] != 3:
        raise ValueError(f"{name}: expected shape (..., 3), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: expected finite values, got a non-finite entry")
    return arr


def _nonneg(x, name: str) -> np.ndarray:
    arr = as_float_array(x, name)
    if not np.isfinite(arr).all() or np.any(arr < 0):
        bad = arr[~(np.isfinite(arr) & (arr >= 0))].ravel()[0]
        raise ValueError(f"{name}: expected finite values >= 0 [m], got {bad}")
    return arr


def _direction(x, name: str) -> np.ndarray:
    arr = _points(x, name)
    norm = np.linalg.norm(arr, axis=-1, keepdims=True)
    if np.any(norm <= _TINY):
        raise ValueError(f"{name}: expected a non-zero vector, got one of length {norm.min():.3g}")
    return arr / norm


def _batch_shape(items) -> tuple[int, ...]:
    """Broadcast batch shape of ``(name, array, core_ndim)`` items, with a named error."""
    shapes = [a.shape[: a.ndim - core] for _, a, core in items]
    try:
        return np.broadcast_shapes(*shapes)
    except ValueError:
        text = ", ".join(f"{n} {a.shape}" for n, a, _ in items)
        raise ValueError(
            f"{', '.join(n for n, _, _ in items)}: batch shapes do not broadcast (got {text})"
        ) from None


def _flat3(a: np.ndarray, shape) -> np.ndarray:
    """Broadcast (..., 3) to shape + (3,), then component-first (3, M), C-contiguous."""
    return np.ascontiguousarray(np.broadcast_to(a, tuple(shape) + (3,)).reshape(-1, 3).T)


def _flat1(a, shape) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(a, tuple(shape)).ravel())


def _unflat3(a: np.ndarray, shape) -> np.ndarray:
    return a.T.reshape(tuple(shape) + (3,))


def _scalar(x: np.ndarray):
    return x[()] if x.ndim == 0 else x


def _check_return_points(flag) -> bool:
    if not isinstance(flag, bool | np.bool_):
        raise TypeError(f"return_points: expected a bool, got {type(flag).__name__}")
    return bool(flag)


# ------------------------------------------------------------------------------------------------
# kernels: component-first arrays, a0 and u of shape (3, M), parameters broadcast to M
# each obstacle kernel returns (h, s, pa, pb, n): h the signed distance from the segment to the
# obstacle, s the parameter of the segment point pa, pb the obstacle's boundary point and n the unit
# outward normal there, with pa = pb + h n.
# ------------------------------------------------------------------------------------------------


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _cross(u, v):
    return np.stack(
        (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    )


def _perpendicular(u):
    """A unit vector perpendicular to each column of u (3, M); (0, 0, 1) for zero columns."""
    au = np.abs(u)
    axis = np.argmin(au, axis=0)
    e = np.zeros_like(u)
    e[axis, np.arange(u.shape[1])] = 1.0
    p = _cross(u, e)
    n = _norm(p)
    out = np.zeros_like(u)
    out[2] = 1.0
    ok = n > _TINY
    out[:, ok] = p[:, ok] / n[ok]
    return out


def _norm(vec):
    """Euclidean length of each column of vec (3, M), accurate also for tiny vectors.

    The plain ``sqrt(v . v)`` loses digits when the squares are subnormal (lengths below about
    1e-154); such columns are rescaled by their largest component first.
    """
    d2 = _dot(vec, vec)
    d = np.sqrt(d2)
    small = d2 < _SMALL2
    if small.any():
        v = vec[:, small]
        big = np.abs(v).max(axis=0)
        w = v / np.where(big > 0.0, big, 1.0)
        d[small] = big * np.sqrt(_dot(w, w))
    return d


def _unit(vec, norm, fallback):
    """vec / norm, with ``fallback(mask)`` (3, k) where the norm is zero."""
    ok = norm > _TINY
    if ok.all():
        return vec / norm
    out = vec / np.where(ok, norm, 1.0)
    bad = ~ok
    out[:, bad] = fallback(bad)
    return out


def _seg_seg_params(a0, u, b0, v):
    """Parameters (s, t) of the closest points of segments a0 + s u and b0 + t v.

    The clamped line-line solution (Ericson, *Real-Time Collision Detection*, 2005, §5.1.9)
    with the parallel and point cases made explicit and tested by relative thresholds.
    """
    w = a0 - b0
    A, B, C = _dot(u, u), _dot(u, v), _dot(v, v)
    D, E = _dot(u, w), _dot(v, w)
    sA, sC = np.maximum(A, _TINY), np.maximum(C, _TINY)
    denom = A * C - B * B
    ok = denom > _PARALLEL * A * C
    s0 = np.where(ok, np.clip((B * E - C * D) / np.where(ok, denom, 1.0), 0.0, 1.0), 0.0)
    t0 = (B * s0 + E) / sC
    t = np.clip(t0, 0.0, 1.0)
    s = np.where((t0 < 0.0) | (t0 > 1.0), np.clip((B * t - D) / sA, 0.0, 1.0), s0)
    scale = _DEGENERATE * (A + C + _dot(w, w))
    a_pt, c_pt = A <= scale, C <= scale
    if a_pt.any() or c_pt.any():
        s = np.where(c_pt, np.clip(-D / sA, 0.0, 1.0), s)
        t = np.where(c_pt, 0.0, t)
        s = np.where(a_pt, 0.0, s)
        t = np.where(a_pt & ~c_pt, np.clip(E / sC, 0.0, 1.0), t)
    return s, t


def _k_capsule(a0, u, b0, b1, radius):
    v = b1 - b0
    s, t = _seg_seg_params(a0, u, b0, v)
    pa = a0 + s * u
    qb = b0 + t * v
    diff = pa - qb
    dist = _norm(diff)

    def fallback(mask):  # touching or crossing: the common normal, else any perpendicular
        uu, vv = u[:, mask], v[:, mask]
        c = _cross(uu, vv)
        cn = _norm(c)
        uu2, vv2 = _dot(uu, uu), _dot(vv, vv)
        perp = _perpendicular(np.where(uu2 >= vv2, uu, vv))
        ok = cn > 1e-12 * np.sqrt(uu2 * vv2)
        return np.where(ok, c / np.where(ok, cn, 1.0), perp)

    n = _unit(diff, dist, fallback)
    return dist - radius, s, pa, qb + radius * n, n, t


def _k_sphere(a0, u, center, radius):
    A = np.maximum(_dot(u, u), _TINY)
    s = np.clip(_dot(center - a0, u) / A, 0.0, 1.0)
    pa = a0 + s * u
    diff = pa - center
    dist = _norm(diff)
    n = _unit(diff, dist, lambda m: _perpendicular(u[:, m]))
    return dist - radius, s, pa, center + radius * n, n


def _k_plane(a0, u, point, normal):
    h0 = _dot(a0 - point, normal)
    h1 = h0 + _dot(u, normal)
    s = (h1 < h0).astype(np.float64)
    h = np.minimum(h0, h1)
    pa = a0 + s * u
    return h, s, pa, pa - h * normal, np.array(normal, copy=True)


def _to_local(vec, Rf):
    """Coordinates along the box axes: R^T vec, with Rf (9, M) holding R row-major."""
    return np.stack([Rf[j] * vec[0] + Rf[3 + j] * vec[1] + Rf[6 + j] * vec[2] for j in range(3)])


def _to_world(vec, Rf):
    return np.stack(
        [Rf[3 * i] * vec[0] + Rf[3 * i + 1] * vec[1] + Rf[3 * i + 2] * vec[2] for i in range(3)]
    )


def _box_kink_matrices():
    """Coefficients of the kinks of g(t) = max_i(|x_i(t)| - h_i) along x(t) = x0 + t dx.

    t = (Ax x0 + Ah h) / (Ad dx): x_i = 0 for each axis (where |x_i| turns), and
    s_i x_i - h_i = s_j x_j - h_j for each pair of axes and signs (where the maximum changes hands).
    """
    Ax, Ah, Ad = [], [], []
    for i in range(3):
        ax, ah, ad = np.zeros(3), np.zeros(3), np.zeros(3)
        ax[i], ad[i] = -1.0, 1.0
        Ax.append(ax), Ah.append(ah), Ad.append(ad)
    for i, j in combinations(range(3), 2):
        for si, sj in product((1.0, -1.0), repeat=2):
            ax, ah, ad = np.zeros(3), np.zeros(3), np.zeros(3)
            ax[i], ax[j], ah[i], ah[j], ad[i], ad[j] = -si, sj, 1.0, -1.0, si, -sj
            Ax.append(ax), Ah.append(ah), Ad.append(ad)
    return freeze(*(np.array(x) for x in (Ax, Ah, Ad)))


_BOX_AX, _BOX_AH, _BOX_AD = _box_kink_matrices()
_CONTACT = 1e-9  # relative (to the problem's size) outside distance under which a box is entered


def _safe_div(num, den):
    ok = np.abs(den) > _TINY
    return np.where(ok, num / np.where(ok, den, 1.0), 0.0)


def _gap_slope(T, lo, hi, w):
    """f'(t) / 2 at parameters T (K, M) for f(t) = sum_i w_i dist(t, [lo_i, hi_i])^2."""
    out = np.zeros(T.shape)
    A = np.empty(T.shape)
    for i in range(3):  # the three box axes, not a batch; in place: these arrays are large
        np.maximum(T, lo[i], out=A)
        np.minimum(A, hi[i], out=A)
        np.subtract(T, A, out=A)
        A *= w[i]
        out += A
    return out


def _box_outside_param(x0, dx, half):
    r"""Parameter in [0, 1] of the segment point nearest to the box (or one inside it).

    Coordinate i of x(t) = x0 + t dx lies within [-h_i, h_i] for t in an interval
    [lo_i, hi_i] (all t when dx_i = 0), and its distance outside is |dx_i| dist(t, [lo_i, hi_i]).
    The squared distance from x(t) to the box is therefore, up to a constant,

    .. math:: f(t) = \sum_i dx_i^2\, \mathrm{dist}(t, [lo_i, hi_i])^2,

    convex and continuously differentiable: f' is continuous, piecewise linear and
    non-decreasing, with break points lo_i, hi_i. Its zero (the minimiser) lies between the
    largest break point (or 0) with f' <= 0 and the smallest (or 1) with f' > 0, where f' is one
    straight line, so a single linear interpolation finds it exactly. Where f' <= 0 up to t = 1
    the minimiser is t = 1; where f'(0) > 0 it is t = 0.
    """
    m = x0.shape[1]
    t1, t2 = _safe_div(half - x0, dx), _safe_div(-half - x0, dx)
    lo, hi, w = np.minimum(t1, t2), np.maximum(t1, t2), dx * dx
    T = np.empty((8, m))
    T[0], T[1], T[2:5], T[5:8] = 0.0, 1.0, lo, hi
    np.clip(T, 0.0, 1.0, out=T)
    down = _gap_slope(T, lo, hi, w) <= 0.0
    t_lo = np.where(down, T, -1.0).max(axis=0)  # -1: f'(0) > 0
    t_hi = np.where(down, 2.0, T).min(axis=0)  # 2: f'(1) <= 0
    has_lo, has_hi = t_lo >= 0.0, t_hi <= 1.0
    both = has_lo & has_hi
    # f' again at the two brackets (the same arithmetic as above, so the same signs)
    f_lo = _gap_slope(np.where(both, t_lo, 0.0), lo, hi, w)
    f_hi = _gap_slope(np.where(both, t_hi, 1.0), lo, hi, w)
    den = f_hi - f_lo
    ok = both & (den > 0.0)
    t = np.where(ok, t_lo - f_lo * (t_hi - t_lo) / np.where(ok, den, 1.0), t_lo)
    t = np.minimum(np.maximum(t, t_lo), t_hi)
    return np.where(has_lo, np.where(has_hi, t, 1.0), 0.0)


def _face_normal(xs, half):
    """Outward normal (3, M) of the face nearest to each point xs (3, M), in box coordinates."""
    face = np.argmax(np.abs(xs) - half, axis=0)
    col = np.arange(xs.shape[1])
    n = np.zeros_like(xs)
    n[face, col] = np.where(xs[face, col] >= 0.0, 1.0, -1.0)
    return n


def _k_box(a0, u, center, Rf, half):
    """Signed distance from a segment to an oriented box (zero thickness allowed: a rectangle).

    In box coordinates the segment is x(t) = x0 + t dx, t in [0, 1], and the box's signed
    distance is sdf(x) = |x - clip(x, -h, h)| + min(g(x), 0) with g(x) = max_i(|x_i| - h_i).

    * Outside: the minimiser of the squared distance to the box, found exactly from its
      piecewise-linear derivative (:func:`_box_outside_param`): 8 break points, one
      interpolation.
    * Only where that distance is 0 (the segment touches or enters the box) and the box is
      solid: the minimum of g, convex and piecewise linear, over the ends and its 15 kinks
      (:func:`_box_kink_matrices`); negative g is minus the depth of the deepest point.

    Nothing depends on an exact float comparison: "entered" is tested relative to the size of
    the problem, and both branches give a value near 0 at a touching contact.
    """
    x0 = _to_local(a0 - center, Rf)
    dx = _to_local(u, Rf)
    s = _box_outside_param(x0, dx, half)
    xs = x0 + s * dx
    diff = xs - np.clip(xs, -half, half)
    h = _norm(diff)
    pb = xs - diff
    n = _unit(diff, h, lambda k: _face_normal(xs[:, k], half[:, k]))

    solid = half.min(axis=0) > 0.0
    if solid.any():
        scale = np.abs(x0).max(axis=0) + np.abs(dx).max(axis=0) + half.max(axis=0)
        near = solid & (h <= _CONTACT * scale)
        if near.any():  # the segment reaches a solid box: how deep does it go?
            s, h, pb, n = (x.copy() for x in (s, h, pb, n))
            k = np.flatnonzero(near)
            x0k, dxk, hk = x0[:, k], dx[:, k], half[:, k]
            kinks = _safe_div(_BOX_AX @ x0k + _BOX_AH @ hk, _BOX_AD @ dxk)  # (15, k)
            T = np.clip(
                np.concatenate([np.zeros((1, k.size)), np.ones((1, k.size)), kinks]), 0.0, 1.0
            )
            G = np.max([np.abs(x0k[i] + T * dxk[i]) - hk[i] for i in range(3)], axis=0)
            best = np.argmin(G, axis=0)
            g = G[best, np.arange(k.size)]
            inside = g < 0.0
            if inside.any():
                j = k[inside]
                tg = T[best[inside], np.flatnonzero(inside)]
                xg = x0[:, j] + tg * dx[:, j]
                ng = _face_normal(xg, half[:, j])
                s[j], h[j], n[:, j] = tg, g[inside], ng
                pb[:, j] = xg - g[inside] * ng
    return h, s, a0 + s * u, center + _to_world(pb, Rf), _to_world(n, Rf)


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
    p1, p2 : array_like, shape (..., 3)
        Segment endpoints [m].
    center : array_like, shape (..., 3)
        Sphere centre [m].
    radius : array_like, shape (...)
        Sphere radius [m], >= 0.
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


def _evaluate(
    kernel, p1, p2, radius, params, return_points: bool, t_out: bool = False, rname: str = "radius"
):
    """Run an obstacle kernel on broadcast, flattened inputs; shape the result."""
    items = [("p1", p1, 1), ("p2", p2, 1), (rname, radius, 0)] + list(params)
    shape = _batch_shape(items)
    a0, a1 = _flat3(p1, shape), _flat3(p2, shape)
    r = _flat1(radius, shape)
    flat = []
    for _, arr, core in params:
        if core == 0:
            flat.append(_flat1(arr, shape))
        elif core == 1:
            flat.append(_flat3(arr, shape))
        else:  # (..., 3, 3) rotation -> (9, M)
            flat.append(
                np.ascontiguousarray(np.broadcast_to(arr, tuple(shape) + (3, 3)).reshape(-1, 9).T)
            )
    res = kernel(a0, a1 - a0, *flat)
    h, s, pa, pb, n = res[:5]
    dist = (h - r).reshape(shape)
    if not return_points:
        return _scalar(dist)
    t = res[5].reshape(shape) if t_out else None
    return ClosestPoints(
        distance=_scalar(dist),
        point_a=_unflat3(pa - r * n, shape),
        point_b=_unflat3(pb, shape),
        normal=_unflat3(n, shape),
        s=_scalar(s.reshape(shape)),
        t=None if t is None else _scalar(t),
    )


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
    return _evaluate(
        _k_sphere,
        _points(p1, "p1"),
        _points(p2, "p2"),
        np.zeros(()),
        [("center", c, 1), ("radius", r, 0)],
        _check_return_points(return_points),
    )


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
    return _evaluate(
        _k_plane,
        _points(p1, "p1"),
        _points(p2, "p2"),
        np.zeros(()),
        [("point", v0, 1), ("normal", n, 1)],
        _check_return_points(return_points),
    )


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
    return _evaluate(
        _k_box,
        _points(p1, "p1"),
        _points(p2, "p2"),
        np.zeros(()),
        [("center", c, 1), ("rotation", R, 2), ("half", half, 1)],
        _check_return_points(return_points),
    )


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
    h = _points(half_extents, "half_extents")
    if np.any(h <= 0.0):
        raise ValueError(f"half_extents: expected values > 0 [m], got {h[h <= 0.0].ravel()[0]}")
    R = np.eye(3) if rotation is None else check_rotations(rotation, "rotation")
    return _evaluate(
        _k_box,
        _points(p1, "p1"),
        _points(p2, "p2"),
        np.zeros(()),
        [("center", c, 1), ("rotation", R, 2), ("half_extents", h, 1)],
        _check_return_points(return_points),
    )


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
    return _evaluate(
        _k_capsule,
        _points(p1, "p1"),
        _points(p2, "p2"),
        np.zeros(()),
        [("q1", q1, 1), ("q2", q2, 1), ("r2", np.zeros(()), 0)],
        _check_return_points(return_points),
        t_out=True,
    )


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
    return _evaluate(
        _k_capsule,
        _points(p1, "p1"),
        _points(p2, "p2"),
        r1,
        [("q1", q1, 1), ("q2", q2, 1), ("r2", r2, 0)],
        _check_return_points(return_points),
        t_out=True,
        rname="r1",
    )


def closest_points_segment_segment(p1, p2, q1, q2) -> ClosestPoints:
    """Witness points of the distance between segments p1-p2 and q1-q2.

    Parameters
    ----------
    p1, p2 : array_like, shape (..., 3)
        First segment [m].
    q1, q2 : array_like, shape (..., 3)
        Second segment [m].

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


def _positive(x, name: str) -> np.ndarray:
    arr = _points(x, name)
    if np.any(arr <= 0.0):
        raise ValueError(f"{name}: expected values > 0 [m], got {arr[arr <= 0.0].ravel()[0]}")
    return arr


def _rotation(R, name: str) -> np.ndarray:
    return np.eye(3) if R is None else check_rotations(R, name)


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
        return _evaluate(
            type(self)._kernel,
            _points(p1, "p1"),
            _points(p2, "p2"),
            _nonneg(radius, "radius"),
            self._params(),
            _check_return_points(return_points),
        )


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


# ------------------------------------------------------------------------------------------------
# the robot
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LinkCapsules:
    """The arm's capsules for a batch of configurations (:func:`link_capsules` lists them).

    Attributes
    ----------
    p1, p2 : ndarray, shape (..., n_links, 3)
        Capsule axes in the base frame [m].
    radius : ndarray, shape (n_links,)
        Radii [m].
    names : tuple of str
        Capsule names, a prefix of :data:`LINK_NAMES` (``tool`` only with a TCP).
    """

    p1: np.ndarray
    p2: np.ndarray
    radius: np.ndarray
    names: tuple[str, ...]


def _tool_radius(tool_radius, tcp, m: RobotModel) -> float | None:
    if tool_radius is not None and tcp is None:
        raise ValueError(
            "tool_radius: given without tcp; the tool capsule runs from the flange "
            "to the TCP, so pass tcp as well"
        )
    if tcp is None:
        return None
    if tool_radius is None:
        return float(m.radii["wrist"])
    return float(_nonneg(tool_radius, "tool_radius"))


def _joint_points(q2: np.ndarray, m: RobotModel, Ttcp) -> np.ndarray:
    """Chain of capsule end points, component-first (3, N, n_links + 1)."""
    F = joint_frames(q2, m)  # (N, 7, 4, 4)
    o = F[:, :, :3, 3]
    z0, z1 = F[:, 0, :3, 2], F[:, 1, :3, 2]
    so, eo = m.shoulder_offset, m.elbow_offset
    r0 = min(m.radii["shoulder"], float(m.d[0]))
    pts = [
        o[:, 0] + r0 * z0,
        o[:, 1],
        o[:, 1] + so * z1,
        o[:, 2] + so * z1,
        o[:, 2] + eo * z1,
        o[:, 3] + eo * z1,
        o[:, 4],
        o[:, 5],
        o[:, 6],
    ]
    if Ttcp is not None:
        pts.append(o[:, 6] + F[:, 6, :3, :3] @ Ttcp[:3, 3])
    return np.ascontiguousarray(np.stack(pts, axis=0).transpose(2, 1, 0))


def _link_radii(m: RobotModel, tool: float | None) -> np.ndarray:
    r = m.radii
    out = [
        r["shoulder"],
        r["shoulder"],
        r["upper_arm"],
        r["elbow"],
        r["forearm"],
        r["wrist"],
        r["wrist"],
        r["wrist"],
    ]
    if tool is not None:
        out.append(tool)
    return np.array(out, dtype=np.float64)


def _check_tcp(tcp):
    T = tcp_transform(tcp)
    if T is not None and T.shape != (4, 4):
        raise ValueError(f"tcp: expected a single pose6 (6,) or transform (4, 4), got {T.shape}")
    return T


def link_capsules(q, model: RobotModel | str = UR5E, *, tcp=None, tool_radius=None) -> LinkCapsules:
    r"""Capsules covering the arm at joint angles ``q`` (the table under Notes).

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles [rad].
    model : RobotModel or str, optional
        Arm model (default UR5e); its ``radii``, ``shoulder_offset`` and ``elbow_offset`` are used.
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset; adds the ``tool`` capsule from the flange to the TCP.
    tool_radius : float, optional
        Radius of the tool capsule [m] (default: the model's wrist radius, 0.045 m for the UR5e).

    Returns
    -------
    LinkCapsules

    Notes
    -----
    Built from :func:`labkit.kinematics.joint_frames` (DH origins :math:`o_i`, joint-2 axis
    :math:`z_1`; ``so``/``eo`` are the model's ``shoulder_offset``/``elbow_offset``, the sideways
    offsets of the upper-arm and forearm tubes along the joint axes). Radii are the model's
    ``radii``; the tool capsule's is ``tool_radius``.

    =========  =======================================  ============  ==============================
    capsule    segment                                  radius        covers
    =========  =======================================  ============  ==============================
    base       :math:`o_0 + r z_0 \to o_1`              shoulder      base and joint-1 housing
    shoulder   :math:`o_1 \to o_1 + so\,z_1`            shoulder      joint-2 housing
    upper_arm  :math:`o_1 + so\,z_1 \to o_2 + so\,z_1`  upper_arm     upper-arm tube
    elbow      :math:`o_2 + so\,z_1 \to o_2 + eo\,z_1`  elbow         joint-3 housing
    forearm    :math:`o_2 + eo\,z_1 \to o_3 + eo\,z_1`  forearm       forearm tube
    wrist_1    :math:`o_3 + eo\,z_1 \to o_4`            wrist         joint-4 housing (along z1)
    wrist_2    :math:`o_4 \to o_5`                      wrist         joint-5 housing (along z4)
    wrist_3    :math:`o_5 \to o_6`                      wrist         joint-6 housing to the flange
    tool       :math:`o_6 \to p_{tcp}`                  tool_radius   tool, only when ``tcp`` given
    =========  =======================================  ============  ==============================

    The base capsule starts one radius above the mounting face, so it touches the plane z = 0
    without crossing it: pass ``allow=[("base", k)]`` to :func:`clearance` when obstacle ``k``
    is the surface the robot stands on.

    Examples
    --------
    >>> caps = link_capsules(np.zeros(6))
    >>> caps.names[2], caps.p1[2].round(4) + 0.0, caps.p2[2].round(4) + 0.0
    ('upper_arm', array([ 0.    , -0.138 ,  0.1625]), array([-0.425 , -0.138 ,  0.1625]))
    >>> link_capsules(np.zeros((4, 6)), tcp=[0, 0, 0.2, 0, 0, 0]).p1.shape
    (4, 9, 3)
    """
    m = get_model(model)
    qa = check_joints(q, "q")
    Ttcp = _check_tcp(tcp)
    tool = _tool_radius(tool_radius, tcp, m)
    J = _joint_points(qa.reshape(-1, 6), m, Ttcp)  # (3, N, L + 1)
    L = J.shape[2] - 1
    shape = qa.shape[:-1] + (L, 3)
    p1 = J[:, :, :-1].transpose(1, 2, 0).reshape(shape)
    p2 = J[:, :, 1:].transpose(1, 2, 0).reshape(shape)
    radius = readonly(_link_radii(m, tool))
    return LinkCapsules(p1=p1, p2=p2, radius=radius, names=LINK_NAMES[:L])


def self_collision_pairs(n_links: int = 8) -> tuple[tuple[int, int], ...]:
    """Capsule pairs checked for self-collision: those at least three apart in the chain.

    Parameters
    ----------
    n_links : int, optional
        8 (arm only) or 9 (with the tool capsule).

    Returns
    -------
    pairs : tuple of (i, j)
        Indices into :data:`LINK_NAMES` with ``j - i >= 3``. Neighbours share a joint, so their
        capsules always overlap; pairs two apart are separated by a joint housing perpendicular
        to both, so their clearance is a constant of the design (0.0097 m for the UR5e's
        wrist_1-wrist_3, more for the others) and checking them would add nothing.

    Examples
    --------
    >>> len(self_collision_pairs(8)), len(self_collision_pairs(9)), self_collision_pairs(9)[:3]
    (15, 21, ((0, 3), (0, 4), (0, 5)))
    """
    is_int = isinstance(n_links, int | np.integer) and not isinstance(n_links, bool)
    if not is_int or not 2 <= n_links <= len(LINK_NAMES):
        raise ValueError(f"n_links: expected an integer in [2, {len(LINK_NAMES)}], got {n_links!r}")
    return tuple((i, j) for i in range(n_links) for j in range(i + 3, n_links))


@dataclass(frozen=True, eq=False)
class Clearance:
    """Clearances of the arm against obstacles and itself, for a batch of configurations.

    Attributes
    ----------
    distances : ndarray, shape (..., n_links, n_obstacles)
        Signed clearance of each capsule to each obstacle [m].
    self_distances : ndarray, shape (..., n_pairs)
        Signed clearance of each pair in ``self_pairs`` [m].
    link_names : tuple of str
    self_pairs : tuple of (i, j)
        Capsule index pairs (see :func:`self_collision_pairs`); empty when self-collision is off.
    allowed : ndarray of bool, shape (n_links, n_obstacles)
        Pairs excluded from the flag and the minimum (``allow`` argument).
    min_distance : ndarray, shape (...)
        Smallest clearance over the pairs that are not allowed (inf when there are none) [m].
    closest_link, closest_obstacle : ndarray of int, shape (...)
        The pair that attains it (-1 when there is none).
    closest_points : ndarray, shape (..., 2, 3)
        Its witness points: on the capsule surface, then on the obstacle (NaN when none) [m].
    min_self_distance : ndarray, shape (...)
        Smallest self-collision clearance [m] (inf when off).
    closest_self_pair : ndarray of int, shape (...)
        Index into ``self_pairs`` (-1 when off).
    self_closest_points : ndarray, shape (..., 2, 3)
        Witness points on the two capsules of that pair [m].
    collision : ndarray of bool, shape (...)
        Some clearance (obstacle or self) below ``margin``.
    margin : float
        Clearance required [m].
    """

    distances: np.ndarray
    self_distances: np.ndarray
    link_names: tuple[str, ...]
    self_pairs: tuple[tuple[int, int], ...]
    allowed: np.ndarray
    min_distance: np.ndarray
    closest_link: np.ndarray
    closest_obstacle: np.ndarray
    closest_points: np.ndarray
    min_self_distance: np.ndarray
    closest_self_pair: np.ndarray
    self_closest_points: np.ndarray
    collision: np.ndarray
    margin: float

    @property
    def obstacle_collision(self) -> np.ndarray:
        """Per capsule and obstacle: clearance below the margin (allowed pairs False)."""
        return (self.distances < self.margin) & ~self.allowed

    @property
    def self_collision(self) -> np.ndarray:
        """Per self pair: clearance below the margin."""
        return self.self_distances < self.margin

    @property
    def min_clearance(self) -> np.ndarray:
        """Smallest of ``min_distance`` and ``min_self_distance`` [m]."""
        return np.minimum(self.min_distance, self.min_self_distance)


def _check_obstacles(obstacles) -> list[Obstacle]:
    if isinstance(obstacles, Obstacle):
        obstacles = [obstacles]
    try:
        obs = list(obstacles)
    except TypeError:
        raise TypeError(
            f"obstacles: expected a sequence of Obstacle, got {type(obstacles).__name__}"
        ) from None
    for k, o in enumerate(obs):
        if not isinstance(o, Obstacle):
            raise TypeError(
                f"obstacles[{k}]: expected an Obstacle (Sphere, Capsule, Needle, "
                f"Plane, Rectangle, Box), got {type(o).__name__}"
            )
        if o.batch_shape != ():
            raise ValueError(
                f"obstacles[{k}]: expected a single obstacle, got a batch of shape {o.batch_shape}"
            )
    return obs


def _check_allow(allow, names, n_obs) -> np.ndarray:
    mask = np.zeros((len(names), n_obs), dtype=bool)
    for item in allow:
        try:
            link, k = item
        except (TypeError, ValueError):
            msg = f"allow: expected (link, obstacle index) pairs, got {item!r}"
            raise ValueError(msg) from None
        if isinstance(link, str):
            if link not in names:
                raise ValueError(f"allow: expected a link name in {names}, got {link!r}")
            i = names.index(link)
        elif isinstance(link, int | np.integer) and 0 <= link < len(names):
            i = int(link)
        else:
            raise ValueError(f"allow: expected a link name or index < {len(names)}, got {link!r}")
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 0 <= k < n_obs:
            raise ValueError(f"allow: expected an obstacle index in [0, {n_obs}), got {k!r}")
        mask[i, int(k)] = True
    return freeze(mask)


def _flat_param(arr: np.ndarray, core: int, lead: tuple[int, ...]) -> np.ndarray:
    """Stacked obstacle parameters (K, core...) broadcast to lead + (K,), flattened."""
    K = arr.shape[0]
    full = tuple(lead) + (K,)
    if core == 0:
        return np.ascontiguousarray(np.broadcast_to(arr, full).ravel())
    width = 3 if core == 1 else 9
    a = arr.reshape(K, width).T.reshape((width,) + (1,) * len(lead) + (K,))
    return np.ascontiguousarray(np.broadcast_to(a, (width,) + full).reshape(width, -1))


def _clearance_chunk(q2, m, Ttcp, radii, obs, allowed, pairs, mg):
    """:func:`clearance` for configurations q2 (N, 6); flat (N, ...) arrays."""
    N = q2.shape[0]
    L, K = radii.shape[0], len(obs)
    J = _joint_points(q2, m, Ttcp)
    A, B = J[:, :, :-1], J[:, :, 1:]
    U = B - A

    # one array call per obstacle kind; every capsule-capsule job (capsule obstacles and self
    # pairs) goes into a single call
    groups: dict = {}
    for k, o in enumerate(obs):
        groups.setdefault(type(o)._kernel, []).append(k)
    jobs = []  # (obstacle indices, kernel, flat inputs, flat link radii)
    for kernel, idx in groups.items():
        params = [o._params() for o in (obs[k] for k in idx)]
        full = (3, N, L, len(idx))
        a0 = np.broadcast_to(A[..., None], full).reshape(3, -1)
        u = np.broadcast_to(U[..., None], full).reshape(3, -1)
        flat = [
            _flat_param(np.stack([p[j][1] for p in params]), params[0][j][2], (N, L))
            for j in range(len(params[0]))
        ]
        r = np.broadcast_to(radii[None, :, None], (N, L, len(idx))).ravel()
        jobs.append((idx, kernel, [a0, u, *flat], r))
    P = len(pairs)
    if pairs:
        Ia = np.array([i for i, _ in pairs])
        Jn = np.array([j for _, j in pairs])
        self_in = [
            A[:, :, Ia].reshape(3, -1),
            U[:, :, Ia].reshape(3, -1),
            A[:, :, Jn].reshape(3, -1),
            B[:, :, Jn].reshape(3, -1),
            np.broadcast_to(radii[Jn], (N, P)).ravel(),
        ]
        jobs.append((None, _k_capsule, self_in, np.broadcast_to(radii[Ia], (N, P)).ravel()))
    results: list = [None] * len(jobs)
    cap = [n for n, j in enumerate(jobs) if j[1] is _k_capsule]
    if cap:
        merged = [np.concatenate([jobs[n][2][i] for n in cap], axis=-1) for i in range(5)]
        out = _k_capsule(*merged)[:5]
        lo = 0
        for n in cap:
            hi = lo + jobs[n][3].shape[0]
            results[n] = tuple(x[..., lo:hi] for x in out)
            lo = hi
    for n, j in enumerate(jobs):
        if results[n] is None:
            results[n] = j[1](*j[2])[:5]

    rows = np.arange(N)
    dist = np.empty((N, L, K))
    for j, res in zip(jobs, results, strict=True):
        if j[0] is not None:
            dist[:, :, j[0]] = (res[0] - j[3]).reshape(N, L, len(j[0]))
    c_pts = np.full((N, 2, 3), np.nan)
    if K and not allowed.all():
        masked = np.where(allowed, np.inf, dist).reshape(N, L * K)
        flat_best = np.argmin(masked, axis=1)
        min_d = masked[rows, flat_best]
        c_link, c_obs = np.divmod(flat_best, K)
        for j, res in zip(jobs, results, strict=True):  # witness points of the winning pair only
            if j[0] is None:
                continue
            pos = np.full(K, -1)
            pos[j[0]] = np.arange(len(j[0]))
            sel = pos[c_obs] >= 0
            if sel.any():
                f = (rows[sel] * L + c_link[sel]) * len(j[0]) + pos[c_obs[sel]]
                _, _, pa_k, pb_k, n_k = res
                c_pts[sel, 0] = (pa_k[:, f] - j[3][f] * n_k[:, f]).T
                c_pts[sel, 1] = pb_k[:, f].T
    else:
        min_d = np.full(N, np.inf)
        c_link = c_obs = np.full(N, -1)
    collision = min_d < mg

    if pairs:
        h, _, spa, spb, sn = results[-1]
        ri = jobs[-1][3]
        self_d = (h - ri).reshape(N, P)
        best = np.argmin(self_d, axis=1)
        min_self = self_d[rows, best]
        f = rows * P + best
        s_pts = np.stack(((spa[:, f] - ri[f] * sn[:, f]).T, spb[:, f].T), axis=1)
        collision = collision | (min_self < mg)
    else:
        self_d = np.empty((N, 0))
        min_self = np.full(N, np.inf)
        best = np.full(N, -1)
        s_pts = np.full((N, 2, 3), np.nan)

    return dist, self_d, min_d, c_link, c_obs, c_pts, min_self, best, s_pts, collision


def clearance(
    q,
    obstacles,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    tool_radius=None,
    margin: float = 0.0,
    self_collision: bool = True,
    allow=(),
) -> Clearance:
    r"""Clearance of the arm's capsules to obstacles and to itself, for whole trajectories at once.

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles [rad]; any leading dimensions (a trajectory, a grid of candidate paths).
    obstacles : Obstacle or sequence of Obstacle
        Single obstacles (:class:`Needle`, :class:`Capsule`, :class:`Sphere`, :class:`Plane`,
        :class:`Rectangle`, :class:`Box`); may be empty.
    model : RobotModel or str, optional
        Arm model (default UR5e).
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset; adds the ``tool`` capsule.
    tool_radius : float, optional
        Tool capsule radius [m] (default the wrist radius).
    margin : float, optional
        Required clearance [m] (>= 0): a pair closer than this is a collision. 0 flags only
        overlaps; touching (distance 0) is not flagged.
    self_collision : bool, optional
        Check the capsule pairs of :func:`self_collision_pairs`.
    allow : sequence of (link, obstacle index), optional
        Pairs excluded from the flag and the minimum (their distances are still reported), e.g.
        ``[("base", 3)]`` when obstacle 3 is the surface the robot is mounted on.

    Returns
    -------
    Clearance
        ``distances`` of shape (..., n_links, n_obstacles), the closest pair, self-collision
        clearances and the ``collision`` flag of shape (...).

    Notes
    -----
    Capsule :math:`i` against obstacle :math:`k`: :math:`d_{ik} = \delta(S_i, O_k) - r_i` with
    :math:`\delta` the signed segment-obstacle distance; self pairs:
    :math:`d_{ij} = \delta(S_i, S_j) - r_i - r_j`. One array call per obstacle kind and one for
    all self pairs, over every configuration.

    Examples
    --------
    >>> q = np.array([[0, -np.pi / 2, 0, -np.pi / 2, 0, 0], [0, -np.pi / 2, np.pi, 0, 0, 0]])
    >>> needle = Needle([-0.3, -0.14, 0.6], [-0.3, -0.14, 0.0], 0.002)
    >>> res = clearance(q, [needle, REPORT_TABLE])
    >>> res.distances.shape, res.collision.tolist()
    ((2, 8, 2), [False, True])
    >>> res.link_names[res.self_pairs[int(res.closest_self_pair[1])][1]]
    'wrist_1'
    """
    m = get_model(model)
    qa = check_joints(q, "q")
    obs = _check_obstacles(obstacles)
    Ttcp = _check_tcp(tcp)
    tool = _tool_radius(tool_radius, tcp, m)
    mg = float(_nonneg(margin, "margin"))
    if not isinstance(self_collision, bool | np.bool_):
        raise TypeError(f"self_collision: expected a bool, got {type(self_collision).__name__}")
    batch = qa.shape[:-1]
    q2 = qa.reshape(-1, 6)
    radii = _link_radii(m, tool)
    L = radii.shape[0]
    names = LINK_NAMES[:L]
    K = len(obs)
    allowed = _check_allow(allow, names, K)
    pairs = self_collision_pairs(L) if self_collision else ()
    # fixed-size chunks of configurations keep the temporaries cache-sized and bounded
    parts = [
        _clearance_chunk(q2[lo : lo + _CHUNK_CONFIGS], m, Ttcp, radii, obs, allowed, pairs, mg)
        for lo in range(0, max(q2.shape[0], 1), _CHUNK_CONFIGS)
    ]
    (dist, self_d, min_d, c_link, c_obs, c_pts, min_self, best, s_pts, collision) = (
        np.concatenate(x) for x in zip(*parts, strict=True)
    )

    return Clearance(
        distances=dist.reshape(batch + (L, K)),
        self_distances=self_d.reshape(batch + (len(pairs),)),
        link_names=names,
        self_pairs=pairs,
        allowed=allowed,
        min_distance=_scalar(min_d.reshape(batch)),
        closest_link=_scalar(c_link.reshape(batch)),
        closest_obstacle=_scalar(c_obs.reshape(batch)),
        closest_points=c_pts.reshape(batch + (2, 3)),
        min_self_distance=_scalar(min_self.reshape(batch)),
        closest_self_pair=_scalar(best.reshape(batch)),
        self_closest_points=s_pts.reshape(batch + (2, 3)),
        collision=_scalar(collision.reshape(batch)),
        margin=mg,
    )
