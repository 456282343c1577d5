"""Kernels of :mod:`labkit.collision`: input checks, component-first kernels, result shaping.

Private to the package. Each obstacle kernel takes component-first arrays (a segment ``a0 + s u``
with ``a0`` and ``u`` of shape (3, M), parameters broadcast to M) and returns
``(h, s, pa, pb, n)``: ``h`` the signed distance from the segment to the obstacle, ``s`` the
parameter of the segment point ``pa``, ``pb`` the obstacle's boundary point and ``n`` the unit
outward normal there, with ``pa = pb + h n``. :func:`_evaluate` broadcasts public inputs to that
form and shapes the result (a distance or a :class:`ClosestPoints`).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, product

import numpy as np

from .._checks import as_float_array, check_rotations, freeze

_TINY = 1e-300  # division guard only (never a geometric decision)
_SMALL2 = 1e-200  # squared lengths below this lose digits (subnormal from 2e-308): rescale first
_DEGENERATE = 1e-24  # a segment shorter than 1e-12 x (problem scale) is a point
_PARALLEL = 1e-16  # sin^2 of the angle under which two segments are treated as parallel


# ------------------------------------------------------------------------------------------------
# results and input handling
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ClosestPoints:
    """Clearance between two bodies with its witness points.

    Attributes
    ----------
    distance : ndarray, shape (...)
        Signed clearance [m] (sign convention: :mod:`labkit.collision`).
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


def _positive(x, name: str) -> np.ndarray:
    arr = _points(x, name)
    if np.any(arr <= 0.0):
        raise ValueError(f"{name}: expected values > 0 [m], got {arr[arr <= 0.0].ravel()[0]}")
    return arr


def _rotation(R, name: str) -> np.ndarray:
    """Rotation matrices (..., 3, 3); None is the identity (axis-aligned)."""
    return np.eye(3) if R is None else check_rotations(R, name)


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


def _evaluate(kernel, p1, p2, params, return_points, *, radius=0.0, rname="radius", t_out=False):
    """Check a segment (swept by ``radius``), run a kernel on broadcast, flattened inputs; shape it.

    ``params`` are the kernel's parameters, already checked, as ``(name, array, core_ndim)``;
    ``rname`` names the radius in messages; ``t_out`` returns the kernel's second parameter.
    """
    p1, p2 = _points(p1, "p1"), _points(p2, "p2")
    radius = _nonneg(radius, rname)
    return_points = _check_return_points(return_points)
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
