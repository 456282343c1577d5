"""labkit.plots meshes: closed, facing outwards, on the surface, batched like a loop.

Oracles: analytic areas and volumes (n-gon prisms, boxes) and point-to-segment distances
computed here.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import labkit as lk
from labkit import plots

# ---------------------------------------------------------------------------- mesh helpers


def signed_volume(v: np.ndarray, f: np.ndarray) -> float:
    """Volume enclosed by a triangle mesh (divergence theorem); > 0 when normals point out."""
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def is_closed(v: np.ndarray, f: np.ndarray) -> bool:
    """Watertight and consistently oriented: after welding coincident vertices (cylinders keep
    separate cap vertices for sharp shading), every edge is used once in each direction."""
    _, weld = np.unique(np.round(v, 9), axis=0, return_inverse=True)
    g = weld.reshape(-1)[f]
    directed = Counter()
    for tri in g:
        if len(set(tri.tolist())) < 3:
            continue  # degenerate (pole) triangle
        for i in range(3):
            directed[(int(tri[i]), int(tri[(i + 1) % 3]))] += 1
    if any(n != 1 for n in directed.values()):
        return False
    return all((b, a) in directed for (a, b) in directed)


def dist_point_segment(p, a, b):
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0) if ab @ ab > 0 else np.zeros(len(p))
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def ngon_area(r, n):
    return 0.5 * n * r * r * np.sin(2 * np.pi / n)


points = st.lists(st.floats(-2, 2, allow_nan=False), min_size=3, max_size=3).map(np.array)


# ---------------------------------------------------------------------------- meshes


@settings(max_examples=60, deadline=None)
@given(points, points, st.floats(0.001, 0.5), st.integers(3, 40))
def test_cylinder_mesh_is_a_closed_prism_of_the_right_volume(a, b, r, n):
    if np.linalg.norm(b - a) < 1e-3:
        b = a + np.array([0.0, 0.0, 0.1])
    v, f = plots.cylinder_mesh(a, b, r, n=n)
    assert v.shape == (4 * n + 2, 3) and f.shape == (4 * n, 3)
    assert is_closed(v, f)
    length = np.linalg.norm(b - a)
    assert signed_volume(v, f) == pytest.approx(ngon_area(r, n) * length, rel=1e-9)
    # ring vertices lie at distance r from the axis line, all within the two end planes
    w = (b - a) / length
    rel = v - a
    along = rel @ w
    radial = np.linalg.norm(rel - along[:, None] * w, axis=1)
    ring = np.r_[0 : 2 * n, 2 * n : 3 * n, 3 * n + 1 : 4 * n + 1]
    np.testing.assert_allclose(radial[ring], r, rtol=1e-9)
    assert along.min() > -1e-9 and along.max() < length + 1e-9


def test_cylinder_mesh_batch_equals_loop():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(2, 3, 3)), rng.normal(size=(2, 3, 3))
    r = rng.uniform(0.01, 0.1, (2, 3))
    vb, fb = plots.cylinder_mesh(a, b, r, n=8)
    assert vb.shape == (2, 3, 34, 3)
    for i in range(2):
        for j in range(3):
            v, f = plots.cylinder_mesh(a[i, j], b[i, j], r[i, j], n=8)
            np.testing.assert_array_equal(vb[i, j], v)
            np.testing.assert_array_equal(fb, f)
    v0, _ = plots.cylinder_mesh(a[0, 0], b[0, 0], r[0, 0], n=8)  # 0 batch dims: (V, 3)
    assert v0.shape == (34, 3)


@settings(max_examples=60, deadline=None)
@given(points, points, st.floats(0.001, 0.5))
def test_capsule_mesh_lies_on_the_capsule_and_is_closed(a, b, r):
    v, f = plots.capsule_mesh(a, b, r, n=24, n_lat=6)
    assert is_closed(v, f)
    np.testing.assert_allclose(dist_point_segment(v, a, b), r, rtol=1e-9, atol=1e-12)
    exact = np.pi * r * r * np.linalg.norm(b - a) + 4.0 / 3.0 * np.pi * r**3
    vol = signed_volume(v, f)
    assert 0.9 * exact < vol <= exact * (1 + 1e-12)  # inscribed polyhedron of a convex body


def test_sphere_is_a_capsule_of_zero_length():
    c = np.array([0.1, -0.2, 0.3])
    v, f = plots.capsule_mesh(c, c, 0.05, n=64, n_lat=16)
    np.testing.assert_allclose(np.linalg.norm(v - c, axis=1), 0.05, rtol=1e-12)
    assert signed_volume(v, f) == pytest.approx(4 / 3 * np.pi * 0.05**3, rel=0.01)


def test_ellipsoid_mesh_satisfies_its_quadric():
    rng = np.random.default_rng(1)
    R = lk.matrix_from_rotvec(rng.normal(size=3))
    c, radii = np.array([0.3, 0.1, -0.2]), np.array([0.1, 0.02, 0.05])
    v, f = plots.ellipsoid_mesh(c, radii, R, n=48, n_lat=24)
    u = (v - c) @ R / radii  # coordinates along the principal axes, scaled
    np.testing.assert_allclose(np.einsum("ij,ij->i", u, u), 1.0, rtol=1e-12)
    assert is_closed(v, f)
    assert signed_volume(v, f) == pytest.approx(4 / 3 * np.pi * radii.prod(), rel=0.01)


def test_box_mesh_volume_with_and_without_pose():
    lo, hi = np.array([-0.1, 0.0, -0.7]), np.array([0.4, 0.85, 0.0])
    v, f = plots.box_mesh(lo, hi)
    assert is_closed(v, f)
    assert signed_volume(v, f) == pytest.approx(np.prod(hi - lo), rel=1e-12)
    T = lk.transform_from_pose6([0.2, -0.3, 0.4, 0.3, -1.0, 2.0])
    vt, _ = plots.box_mesh(lo, hi, T)
    assert signed_volume(vt, f) == pytest.approx(np.prod(hi - lo), rel=1e-12)
    np.testing.assert_allclose(vt, v @ T[:3, :3].T + T[:3, 3], atol=1e-12)  # metres


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda: plots.cylinder_mesh([0, 0, 0], [0, 0, 1], -0.1),
            "radius: expected finite values > 0",
        ),
        (
            lambda: plots.cylinder_mesh([0, 0, 0], [0, 0, 1], 0.1, n=2),
            "n: expected an integer >= 3",
        ),
        (lambda: plots.cylinder_mesh([0, 0], [0, 0, 1], 0.1), r"p0: expected shape \(\.\.\., 3\)"),
        (lambda: plots.cylinder_mesh(np.zeros((2, 3)), np.ones((2, 3)), [0.1, 0.2, 0.3]), "radius"),
        (lambda: plots.capsule_mesh([0, 0, 0], [0, 0, 1], 0.1, n_lat=0), "n_lat"),
        (lambda: plots.box_mesh([0, 0, 0], [1, 0, 1]), "lo < hi"),
        (lambda: plots.ellipsoid_mesh([0, 0, 0], [1, -1, 1]), "radii"),
        (
            lambda: plots.ellipsoid_mesh([0, 0, 0], [1, 1, 1], np.diag([1, 1, -1])),
            "R: expected a rot",
        ),
    ],
)
def test_mesh_input_errors_name_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()
