"""Triangle meshes in plain numpy: cylinders, capsules, ellipsoids and boxes, batched.

Each ``*_mesh`` function returns vertices ``(..., V, 3)`` and triangles ``(F, 3)`` (the same for
every item of a batch), so a thousand obstacles become one plotly trace.
"""

from __future__ import annotations

import numpy as np

from .._checks import as_float_array, check_points, check_rotations, check_transforms


def _frame_of_axis(w: np.ndarray):
    """Unit axis and two unit vectors completing a right-handed frame (u, v, w), batched."""
    norm = np.linalg.norm(w, axis=-1, keepdims=True)
    w_hat = np.where(norm > 1e-12, w / np.where(norm > 1e-12, norm, 1.0), [0.0, 0.0, 1.0])
    helper = np.where(np.abs(w_hat[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    u = np.cross(w_hat, helper)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    v = np.cross(w_hat, u)
    return u, v, w_hat


def _radius(r, name: str, shape: tuple) -> np.ndarray:
    arr = as_float_array(r, name)
    if not np.isfinite(arr).all() or np.any(arr <= 0):
        raise ValueError(f"{name}: expected finite values > 0, got {arr}")
    try:
        return np.broadcast_to(arr, shape)
    except ValueError:
        raise ValueError(f"{name}: expected a scalar or shape {shape}, got {arr.shape}") from None


def _ring(n: int) -> np.ndarray:
    t = 2 * np.pi * np.arange(n) / n
    return np.stack([np.cos(t), np.sin(t)], -1)


def _check_sides(n) -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 3:
        raise ValueError(f"n: expected an integer >= 3, got {n!r}")
    return int(n)


def cylinder_mesh(p0, p1, radius, *, n: int = 24, ref=None):
    """Closed cylinders from ``p0`` to ``p1``, as triangle meshes (side plus two flat caps).

    Parameters
    ----------
    p0, p1 : array_like, shape (..., 3)
        Centres of the end faces [m] (broadcast against each other).
    radius : float or array_like, shape (...)
        Radius [m] of each cylinder.
    n : int, optional
        Facets around the circumference.
    ref : array_like, shape (..., 3), optional
        Direction (projected perpendicular to the axis) of the first vertex of each ring. Give a
        direction fixed to the moving body (a link frame's axis) so that the facets move with it
        rather than turn about the axis as it moves.

    Returns
    -------
    vertices : ndarray, shape (..., 4 n + 2, 3)
        Cap vertices are separate from side vertices so shading keeps the edges sharp.
    faces : ndarray of int, shape (4 n, 3)
        Vertex indices of each triangle (the same for every cylinder), ordered so that the
        normals point outwards.

    Examples
    --------
    >>> v, f = cylinder_mesh([0, 0, 0], [0, 0, 2], 0.5, n=8)
    >>> v.shape, f.shape
    ((34, 3), (32, 3))
    >>> float(np.hypot(v[:8, 0], v[:8, 1]).max()), float(v[:, 2].max())
    (0.5, 2.0)
    """
    n = _check_sides(n)
    a, b = np.broadcast_arrays(check_points(p0, "p0"), check_points(p1, "p1"))
    r = _radius(radius, "radius", a.shape[:-1])
    u, v, w = _frame_of_axis(b - a)
    if ref is not None:
        ref_a = np.broadcast_to(check_points(ref, "ref"), a.shape)
        u_ref = ref_a - np.sum(ref_a * w, axis=-1, keepdims=True) * w
        norm = np.linalg.norm(u_ref, axis=-1, keepdims=True)
        ok = norm > 1e-9
        u = np.where(ok, u_ref / np.where(ok, norm, 1.0), u)
        v = np.cross(w, u)
    ring = _ring(n)
    circ = r[..., None, None] * (ring[:, :1] * u[..., None, :] + ring[:, 1:] * v[..., None, :])
    bottom = a[..., None, :] + circ
    top = b[..., None, :] + circ
    verts = np.concatenate([bottom, top, bottom, a[..., None, :], top, b[..., None, :]], axis=-2)
    k = np.arange(n)
    k1 = (k + 1) % n
    side = np.concatenate([np.stack([k, k1, n + k], -1), np.stack([k1, n + k1, n + k], -1)])
    cb = 2 * n + np.zeros(n, int)  # bottom cap ring starts at 2n, centre at 3n
    cap0 = np.stack([np.full(n, 3 * n), cb + k1, cb + k], -1)
    ct = 3 * n + 1  # top cap ring starts at 3n + 1, centre at 4n + 1
    cap1 = np.stack([np.full(n, 4 * n + 1), ct + k, ct + k1], -1)
    return verts, np.concatenate([side, cap0, cap1])


def _stack_faces(n_rings: int, n: int) -> np.ndarray:
    """Triangles of a closed surface: south pole (0), ``n_rings`` rings of ``n``, north pole."""
    k = np.arange(n)
    k1 = (k + 1) % n
    south = np.stack([np.zeros(n, int), 1 + k1, 1 + k], -1)
    quads = []
    for i in range(n_rings - 1):  # loop over rings of one mesh, not over a batch
        a, b = 1 + i * n, 1 + (i + 1) * n
        quads += [np.stack([a + k, a + k1, b + k], -1), np.stack([a + k1, b + k1, b + k], -1)]
    top = 1 + (n_rings - 1) * n
    north = np.stack([np.full(n, 1 + n_rings * n), top + k, top + k1], -1)
    return np.concatenate([south, *quads, north])


def capsule_mesh(p0, p1, radius, *, n: int = 16, n_lat: int = 4):
    """Capsules (cylinders with hemispherical ends) around the segments ``p0``-``p1``.

    A capsule is the set of points within ``radius`` of the segment, the shape the collision
    chapters use for links and needles; with ``p0 == p1`` it is a sphere.

    Parameters
    ----------
    p0, p1 : array_like, shape (..., 3)
        Segment end points [m].
    radius : float or array_like, shape (...)
        Radius [m].
    n : int, optional
        Facets around the circumference.
    n_lat : int, optional
        Latitude rings per hemisphere (besides the pole).

    Returns
    -------
    vertices : ndarray, shape (..., 2 n_lat n + 2, 3)
    faces : ndarray of int, shape (4 n_lat n, 3)

    Examples
    --------
    >>> v, f = capsule_mesh([0, 0, 0], [1, 0, 0], 0.1)
    >>> v.shape, f.shape
    ((130, 3), (256, 3))
    >>> float(v[:, 0].min()), float(v[:, 0].max())
    (-0.1, 1.1)
    """
    n = _check_sides(n)
    if isinstance(n_lat, bool) or not isinstance(n_lat, int | np.integer) or n_lat < 1:
        raise ValueError(f"n_lat: expected an integer >= 1, got {n_lat!r}")
    a, b = np.broadcast_arrays(check_points(p0, "p0"), check_points(p1, "p1"))
    r = _radius(radius, "radius", a.shape[:-1])[..., None, None]
    u, v, w = (x[..., None, :] for x in _frame_of_axis(b - a))
    ring = _ring(n)
    phi = np.concatenate(
        [np.linspace(-np.pi / 2, 0, n_lat + 1)[1:], np.linspace(0, np.pi / 2, n_lat + 1)[:-1]]
    )
    centre = np.concatenate([np.zeros(n_lat, bool), np.ones(n_lat, bool)])
    cphi = np.repeat(np.cos(phi), n)[:, None]
    sphi = np.repeat(np.sin(phi), n)[:, None]
    cu = np.tile(ring[:, 0], 2 * n_lat)[:, None]
    sv = np.tile(ring[:, 1], 2 * n_lat)[:, None]
    c = np.where(np.repeat(centre, n)[:, None], b[..., None, :], a[..., None, :])
    rings = c + r * (cphi * (cu * u + sv * v) + sphi * w)
    verts = np.concatenate([a[..., None, :] - r * w, rings, b[..., None, :] + r * w], axis=-2)
    return verts, _stack_faces(2 * n_lat, n)


def ellipsoid_mesh(center, radii, R=None, *, n: int = 24, n_lat: int = 12):
    """Ellipsoids ``{c + R diag(radii) s : |s| = 1}`` as triangle meshes.

    Parameters
    ----------
    center : array_like, shape (..., 3)
        Centres [m].
    radii : array_like, shape (..., 3) or float
        Semi-axes [m] along the columns of ``R``.
    R : array_like, shape (..., 3, 3), optional
        Orientation (columns are the principal axes); identity by default.
    n, n_lat : int, optional
        Facets around and latitude rings from pole to pole.

    Returns
    -------
    vertices : ndarray, shape (..., (n_lat - 1) n + 2, 3)
    faces : ndarray of int, shape (2 (n_lat - 1) n, 3)

    Examples
    --------
    >>> v, f = ellipsoid_mesh([0, 0, 0], [1, 2, 3])
    >>> v.max(axis=0).round(6)
    array([1., 2., 3.])
    """
    n = _check_sides(n)
    if isinstance(n_lat, bool) or not isinstance(n_lat, int | np.integer) or n_lat < 2:
        raise ValueError(f"n_lat: expected an integer >= 2, got {n_lat!r}")
    c = check_points(center, "center")
    rad = as_float_array(radii, "radii")
    if rad.ndim == 0:
        rad = np.full(3, float(rad))
    rad = check_points(rad, "radii")
    if np.any(rad <= 0):
        raise ValueError(f"radii: expected values > 0, got {rad}")
    Rm = np.eye(3) if R is None else check_rotations(R, "R")
    phi = np.linspace(-np.pi / 2, np.pi / 2, n_lat + 1)[1:-1]
    ring = _ring(n)
    s = np.concatenate(
        [
            [[0.0, 0.0, -1.0]],
            np.stack(
                [
                    np.outer(np.cos(phi), ring[:, 0]).ravel(),
                    np.outer(np.cos(phi), ring[:, 1]).ravel(),
                    np.repeat(np.sin(phi), n),
                ],
                -1,
            ),
            [[0.0, 0.0, 1.0]],
        ]
    )
    scaled = s * rad[..., None, :]  # (..., V, 3)
    verts = c[..., None, :] + scaled @ np.swapaxes(Rm, -1, -2)
    return verts, _stack_faces(n_lat - 1, n)


def box_mesh(lo, hi, T=None):
    """Boxes with corners ``lo`` and ``hi`` in their own frame, optionally placed by ``T``.

    Parameters
    ----------
    lo, hi : array_like, shape (..., 3)
        Minimum and maximum corner [m], ``lo < hi`` per axis.
    T : array_like, shape (..., 4, 4), optional
        Pose of the box frame in the scene frame.

    Returns
    -------
    vertices : ndarray, shape (..., 8, 3)
    faces : ndarray of int, shape (12, 3)

    Examples
    --------
    >>> v, f = box_mesh([0, 0, 0], [1, 2, 3])
    >>> v.max(axis=0), f.shape
    (array([1., 2., 3.]), (12, 3))
    """
    a, b = np.broadcast_arrays(check_points(lo, "lo"), check_points(hi, "hi"))
    if np.any(a >= b):
        raise ValueError(f"lo, hi: expected lo < hi on every axis, got lo={a}, hi={b}")
    bits = np.array([[(i >> k) & 1 for k in range(3)] for i in range(8)], dtype=bool)
    verts = np.where(bits, b[..., None, :], a[..., None, :])
    if T is not None:
        Tm = check_transforms(T, "T")
        verts = verts @ np.swapaxes(Tm[..., :3, :3], -1, -2) + Tm[..., None, :3, 3]
    # corner index = x + 2 y + 4 z; two outward triangles per face
    faces = np.array(
        [
            [[0, 2, 1], [1, 2, 3]],  # z = lo
            [[4, 5, 6], [5, 7, 6]],  # z = hi
            [[0, 1, 4], [1, 5, 4]],  # y = lo
            [[2, 6, 3], [3, 6, 7]],  # y = hi
            [[0, 4, 2], [2, 4, 6]],  # x = lo
            [[1, 3, 5], [3, 7, 5]],  # x = hi
        ]
    ).reshape(12, 3)
    return verts, faces


def _repeat_faces(faces: np.ndarray, nv: int, k: int) -> np.ndarray:
    """The triangles of ``k`` meshes of ``nv`` vertices each, stored one after the other."""
    return (faces[None] + nv * np.arange(k)[:, None, None]).reshape(-1, 3)


def _merge(verts: np.ndarray, faces: np.ndarray):
    """Many meshes with the same topology (leading dims of ``verts``) -> one vertex/face list."""
    nv = verts.shape[-2]
    flat = verts.reshape(-1, nv, 3)
    return flat.reshape(-1, 3), _repeat_faces(faces, nv, flat.shape[0])
